"""The paper study's own report sections, added to the core's through ``[study] extension`` (``paper.toml``):

* :mod:`~mpadrc_gouvea2023.report.plant` -- section 1, the wing's Table 1 sets, the derived model and Appendix A
  entry by entry (in place of the core's plant section; the symbolic comparison runs beside the numerics);
* :mod:`~mpadrc_gouvea2023.report.readings` -- subsection 3.1, what Table 2 most likely meant;
* :mod:`~mpadrc_gouvea2023.report.claims` -- the paper's claims, each with its criterion, evidence and verdict;

and the cases of the core's linear-versus-nonlinear section (``[validation] plant = "study"``): the Table 1 wings
of ``[validation] cases`` with the wing's set-up (:func:`mpadrc_gouvea2023.validation.validation_plan`); and the
study's words in the core's generic sections (:class:`mpadrc.report.Wording`: the wing, the Table 1 parameter box,
Table 2).
"""

from __future__ import annotations

from mpadrc.plants.derivation import appendix_findings
from mpadrc.plants.wing import WingModel
from mpadrc.report import ReportExtension, Wording
from mpadrc.report.sections.common import hold_points, hold_values
from mpadrc_gouvea2023 import wing as _wing
from mpadrc_gouvea2023.report import claims, plant, readings
from mpadrc_gouvea2023.validation import validation_plan

__all__ = ["EXTENSION", "PAPER_FIGURES", "enclosure", "parameter_box"]


def enclosure(scen, percent, model):
    """The rigorous enclosure of the scenario wing's M (:func:`mpadrc_gouvea2023.wing.wing_inertia_enclosure`);
    None for a plant that is not the wing.

    Parameters
    ----------
    scen : Scenario
        The scenario whose plant is enclosed.
    percent : float or None
        The Table 1 box of +/- ``percent`` %, or None for the set's values.
    model : str
        The wing model (``"derived"``, ``"appendix-a"``: :meth:`mpadrc.WingModel.models`).
    """
    if not isinstance(scen.plant(), WingModel):
        return None
    return _wing.wing_inertia_enclosure(scen.params_name, percent, model)


def parameter_box(scen, tun, cfg):
    """Theorem 1 and the exact loop over the wing's Table 1 parameter box; None for a plant that is not the wing.

    The box is ``[theorem] box_percent`` wide with ``box_random`` samples, at the hold points ``q0`` with beta at
    each of ``[theorem] box_hold`` (:func:`mpadrc_gouvea2023.wing.sweep_parameter_box`).

    Parameters
    ----------
    scen : Scenario
        The scenario (its wing, parameter set, model and hold point).
    tun : Tuning
        The MP-ADRC tuning.
    cfg : StudyConfig
        The study's configuration (``[theorem]`` and ``[study]`` keys above).
    """
    if not isinstance(scen.plant(), WingModel) or scen.params_name is None:
        return None
    return _wing.sweep_parameter_box(
        scen.params_name,
        tun.p,
        tun.omega0,
        tun.beta0_value,
        percent=cfg.get("theorem", "box_percent"),
        q_points=hold_points(scen, hold_values(scen, cfg.get("theorem", "box_hold"))),
        n_random=cfg.get("theorem", "box_random"),
        seed=0,
        c0=cfg.get("study", "c0"),
        kappa=cfg.get("study", "kappa"),
        variant=scen.variant,
    )


#: The paper's figures each simulation run corresponds to (Sec. 7; Sim 2 repeats Sim 1's set as Figs. 21-26).
PAPER_FIGURES: dict[tuple[str, str], str] = {
    ("sim1", "mp-adrc"): "Figs. 11, 13, 15",
    ("sim1", "pd-1e-4"): "Figs. 12, 14, 16",
    ("sim1", "pd-1e-3"): "Figs. 17, 18",
    ("sim1", "pd-1e-2"): "Figs. 19, 20",
    ("sim2", "mp-adrc"): "Figs. 21-26 (MP-ADRC)",
    ("sim2", "pd-1e-4"): "Figs. 21-26 (PD)",
}

#: What the paper study adds to the core report (:mod:`mpadrc.report.extension`).
EXTENSION = ReportExtension(
    plant=plant,
    plant_stage="plant: Table 1, derived model, Appendix A (symbolic)",
    theorem_subsections=(("readings", readings),),
    sections=(("claims", claims),),
    prefetch=appendix_findings,
    enclosure=enclosure,
    parameter_box=parameter_box,
    validation=validation_plan,
    wording=Wording(
        plant="wing",
        parameter_box="the Table 1 parameter box",
        tunings="Table 2 as printed, the scenario's other entries",
        premise="for Table 2 the loop gain exceeds 0.878 omega0 by a factor of hundreds to thousands",
        tuning_names={"mp-adrc": "Table 2"},
        reference="flapping reference",
        figures={key: f"the paper's {figs}" for key, figs in PAPER_FIGURES.items()},
    ),
)
