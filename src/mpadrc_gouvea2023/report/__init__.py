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

from mpadrc.config import schema as sc_
from mpadrc.report import ReportExtension, Wording
from mpadrc.report.sections.common import hold_points, hold_values
from mpadrc_gouvea2023 import wing as _wing
from mpadrc_gouvea2023.plant import parameter_sets
from mpadrc_gouvea2023.plant.derivation import appendix_findings
from mpadrc_gouvea2023.plant.wing import WingModel
from mpadrc_gouvea2023.report import claims, plant, readings
from mpadrc_gouvea2023.validation import validation_plan

__all__ = ["DESIGN_SPACE", "EXTENSION", "PAPER_FIGURES", "SETTINGS", "enclosure", "grid_sizes", "parameter_box"]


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
        The wing model (``"derived"``, ``"appendix-a"``: :meth:`WingModel.models`).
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

#: The study file's own tables (``paper.toml``): ``[wing]`` the sets and the (alpha, beta) map of section 1,
#: ``[claims]`` the criteria of the claims table.
SETTINGS = {
    "wing": {
        "sets": sc_.list_of(
            sc_.string(choices=(*parameter_sets(), *_wing.WING_SETS)),
            ["gouvea2023-sim1", "gouvea2023-sim2"],
            distinct=True,
            doc="the Table 1 sets of section 1 (full names, or sim1 / sim2)",
        ),
        "grid_alpha": sc_.integer(37, low=2, doc="alpha points of the plant map over [-pi, pi]"),
        "grid_beta": sc_.integer(33, low=2, doc="beta points of the plant map over the working envelope"),
    },
    "claims": {
        "similar_tracking_ratio": sc_.number(2.0, low=1.0),
        "saturation_max": sc_.positive(0.05, high=1.0),
        "robustness_ratio": sc_.number(2.0, low=1.0),
        "robustness_fraction": sc_.positive(
            0.01, high=1.0, doc="C9/C10: RMS error on the changed wing <= this x the reference amplitude, every axis"
        ),
        "error_gains": sc_.list_of(
            sc_.positive(), [1e3, 1e4, 1e5, 1e6], increasing=True, doc="C3: per-axis loop gains k (1/s), at least two"
        ),
        "eso_bandwidth_per_gain": sc_.positive(30.0, doc="C3: omega0 / k when omega0 grows with the gain"),
    },
}


def grid_sizes(mode):
    """The plant map's size, ``grid_alpha x grid_beta`` points (each a model evaluation, about 2e-5 s), capped at
    10^6 as the core's grids are (:data:`mpadrc.report.study.GRID_CAPS`).

    Parameters
    ----------
    mode : mapping
        One mode's resolved configuration, section to keys (its ``[wing]`` table is read).
    """
    w = mode["wing"]
    size = w["grid_alpha"] * w["grid_beta"]
    what = "points of the plant map (grid_alpha x grid_beta)"
    return {("wing", "grid_alpha"): (size, f"{w['grid_alpha']} x {w['grid_beta']}", 10**6, what, 2e-5)}


#: The design-space section's grid (the sample times around the paper's 1e-4 s, the run and its transient).
DESIGN_SPACE = {
    "full": {
        "Ts": (1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 1e-3, 1e-2),
        "duration": 0.5,
        "transient_s": 0.25,
        "noise_fractions": (0.3, 0.1),
    },
    "quick": {"Ts": (1e-6, 1e-5, 1e-4), "duration": 0.3, "transient_s": 0.15, "noise_fractions": (0.1,)},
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
        simulations_title="Simulations 1 and 2",
        proposal_note="; not the paper's",
    ),
    settings=SETTINGS,
    grid_sizes=grid_sizes,
    design_space=DESIGN_SPACE,
    numbered=True,
    own_plant="the paper study judges the paper's wing",
)
