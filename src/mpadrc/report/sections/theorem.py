"""Section 3, Theorem 1 for the wing: every condition with its margin, at the hold point, over the envelope,
along the reference trajectory and over the Table 1 parameter box; the Gershgorin picture of c0 B beta0;
Theorem 1 corrected (the stability region K of eig(B beta0), :func:`mpadrc.linear.corrected_theorem1`), its
figure (K with the eigenvalues and discs, log-polar) and its certificate over the working envelope and the
study's parameter box (:func:`mpadrc.linear.certify`; the box and its enclosure come from the study's extension,
:mod:`mpadrc.report.extension`, which may also attach subsections such as the paper study's 3.1).

The wing has two models (docs/wing-model.md): our derivation (``"derived"``, the scenarios' default) and the printed
Appendix A (``"appendix-a"``).  Every table but ``theorem_models`` uses the scenario's model and its caption names
it; ``theorem_models`` (:func:`model_findings`) puts the model-dependent findings of each tuning side by side under
both: Theorem 1 as printed and corrected at q0, the exact loop at q0 and over the envelope grid, and the
certificate over the working envelope at the set's parameters.

Conditions (signs restored, docs/theorem1.md): -Lambda and -c0 B beta0 Hurwitz, sigma_m(c0 B beta0) >> M1,
sigma_m(Lambda1 c0 B beta0) >> M0, sigma_m(c0 B beta0) >> sigma_M(Lambda), ">>" meaning ratio >= kappa.
Computed by :func:`mpadrc.linear.theorem1` and :func:`mpadrc.linear.sweep_points` (which also gives the exact
loop's rightmost pole at every point).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from mpadrc.errors import InputError
from mpadrc.linear import certify, corrected_theorem1, theorem1
from mpadrc.linear import sweep as lw
from mpadrc.linear.batch import CONDITION_IDS
from mpadrc.linear.certificate import plant_enclosure
from mpadrc.linear.region import region_picture
from mpadrc.plants.wing import WingModel
from mpadrc.report.results import FigureData, SectionResult, Table, WorkUnits, fmt
from mpadrc.report.sections.common import (
    _linearized,
    axis_units,
    beta0_text,
    hold_model,
    n_tunings,
    plant_sweeps,
    point_text,
    range_grid,
    tunings,
)

__all__ = [
    "compute",
    "plan",
    "sweeps",
    "TheoremSummary",
    "TheoremData",
    "ModelFindings",
    "model_findings",
    "MODELS",
    "model_name",
]

#: The wing's two models, in the order the report shows them (docs/wing-model.md).
MODELS = ("derived", "appendix-a")
_MODEL_NAMES = {"derived": "derived M", "appendix-a": "Appendix A M (as printed)"}


def model_name(variant) -> str:
    """How the report names a wing model (``variant``: ``"derived"``, ``"appendix-a"``, or None for a plant that
    is not the wing) in captions and column heads."""
    return _MODEL_NAMES.get(variant, "the plant's model") if variant is not None else "the plant's model"


@dataclass(frozen=True)
class TheoremSummary:
    """Theorem 1 for one tuning on one scenario's plant: what the claims (section 8) read.

    Attributes
    ----------
    hold_theorem_holds : bool
        Every printed condition holds at the hold point q0.
    theorem_holds_everywhere : bool
        ... at every point of every sweep (envelope, trajectory, parameter box).
    stable_everywhere, stable_somewhere : bool
        The exact loop is stable at every / at some point of the sweeps.
    worst_max_real : float
        Largest real part of the exact loop's poles over the sweeps (rad/s).
    n_points : int
        Points of all sweeps.
    corrected_holds, eigenvalues_in_region : bool
        Theorem 1 corrected at q0, and its eigenvalue condition alone.
    certified, certificate_counterexample : bool
        The certificate over the working range, and whether it found a counterexample.
    """

    hold_theorem_holds: bool
    theorem_holds_everywhere: bool
    stable_everywhere: bool
    stable_somewhere: bool
    worst_max_real: float
    n_points: int
    corrected_holds: bool
    eigenvalues_in_region: bool
    certified: bool
    certificate_counterexample: bool


@dataclass(frozen=True)
class ModelFindings:
    """The model-dependent findings of one tuning on one scenario's wing under one model (:func:`model_findings`).

    Attributes
    ----------
    model : str
        The wing's variant (``"derived"`` or ``"appendix-a"``).
    printed_holds_q0, corrected_holds_q0 : bool
        Theorem 1 as printed (signs restored, ratio >= kappa) and corrected, at the hold point q0.
    max_real_q0 : float
        Rightmost pole of the exact loop at q0 (rad/s; < 0 stable).
    envelope_points, envelope_stable : int
        Hold points of the ``[theorem] envelope_grid`` and how many have the exact loop stable.
    envelope_worst : float
        Largest rightmost pole over them (rad/s).
    certificate : str
        ``"certified"``, ``"counterexample"`` or ``"not proved"`` (the refinement budget ran out): the corrected
        condition over the working envelope at the set's parameters (:func:`mpadrc.linear.certify`, interval
        enclosure of this model's symbolic M).
    certificate_cells : int
        Cells proved (certified) or examined.
    failing_point : tuple of float or None
        Centre ``(alpha, beta, gamma)`` of the failing cell (rad), None when certified.
    failing_max_real : float or None
        Exact loop (B only) at that centre, rad/s.
    """

    model: str
    printed_holds_q0: bool
    corrected_holds_q0: bool
    max_real_q0: float
    envelope_points: int
    envelope_stable: int
    envelope_worst: float
    certificate: str
    certificate_cells: int
    failing_point: tuple[float, ...] | None
    failing_max_real: float | None


@dataclass(frozen=True)
class TheoremData:
    """What section 3 hands later sections: one :class:`TheoremSummary` per ``(scenario, tuning entry)`` (the
    scenario's model), and for the wing one :class:`ModelFindings` per ``(scenario, tuning entry, model)``."""

    summary: Mapping[tuple[str, str], TheoremSummary]
    models: Mapping[tuple[str, str, str], ModelFindings] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "summary", MappingProxyType(dict(self.summary)))
        object.__setattr__(self, "models", MappingProxyType(dict(self.models)))


def _grid(half: float, n: int) -> np.ndarray:
    return np.linspace(-half, half, n) if n > 1 else np.zeros(1)


def sweeps(scen, tun, cfg, ctx=None) -> dict[str, lw.PointSweep]:
    """Working-range (envelope), trajectory and parameter-box sweeps of one tuning on one scenario's plant
    (:func:`mpadrc.report.sections.common.plant_sweeps`: through the plant protocol, any plant)."""
    return plant_sweeps(scen, tun, cfg, ctx)


#: Refinement budget of the report's certificate (cells examined per tuning and wing).
CERTIFICATE_CELLS = 3000

PRINTED = (
    "Theorem 1 as printed (signs restored): -Lambda and -c0 B beta0 Hurwitz, sigma_m(c0 B beta0) >> M1, "
    "sigma_m(Lambda1 c0 B beta0) >> M0 and sigma_m(c0 B beta0) >> p. It omits a premise: with the ESO's "
    "H(s) = omega0^3/(s+omega0)^3 in place of the constant c0, the A1 = A0 = 0 loop is "
    "det(s^3 (s+omega0)^3 I + omega0^3 (s+p)^2 B beta0), stable iff every eigenvalue of B beta0 lies in the "
    "region K(p, omega0), whose real section is about (p/2, 0.878 omega0) for p << omega0 (8/9 omega0 in "
    "the limit). 'omega0 chosen conveniently' must mean c0 B beta0 << omega0; for Table 2 the loop gain "
    "exceeds 0.878 omega0 by a factor of hundreds to thousands."
)
#: :data:`PRINTED` for a study of another plant: the same premise, without the paper's Table 2.
PRINTED_GENERIC = PRINTED.replace(
    "; for Table 2 the loop gain exceeds 0.878 omega0 by a factor of hundreds to thousands.", "."
)
CORRECTED = (
    "Theorem 1 corrected (docs/theorem1.md): (i) every Gershgorin disc of B beta0 (rows, or columns) "
    "inside K(p, omega0) and (ii) ||[A0 A1] T||_inf < 1, T the nominal loop's transfer from a disturbance "
    "acceleration to [x, x'], imply that the exact loop is stable. Proof: Schur triangularization of "
    "B beta0 factors the A1 = A0 = 0 polynomial into one scalar polynomial per eigenvalue, so (i) makes the "
    "nominal loop stable (Gershgorin puts every eigenvalue in the discs, K contains the discs); the exact "
    "loop is the nominal one closed through w = -[A0 A1][x; x'], and (ii) keeps det(I + t [A0 A1] T(j w)) "
    "nonzero for every t in [0, 1] and w, so no pole crosses the imaginary axis on the way from the nominal "
    "loop (t = 0) to the exact one (t = 1)."
)


def _certificate(scen, tun, cfg, ctx=None):
    """The certificate of one tuning over the scenario plant's working range (over the study's parameter box too
    when its extension encloses the plant's M, :mod:`mpadrc.report.extension`)."""

    plant = scen.plant()
    enc = _enclosure(ctx, scen, cfg.get("theorem", "box_percent"), scen.variant)
    if enc is None:  # the best enclosure the protocol gives (flagged when it is not rigorous)
        enc = plant_enclosure(plant)
    wr = plant.working_range
    return (
        certify(enc, tun.p, tun.omega0, tun.beta0_value, q_lo=wr.q_lo, q_hi=wr.q_hi, max_cells=CERTIFICATE_CELLS)
        if enc is not None
        else None
    )


_ENCLOSURES: dict = {}


def _enclosure(ctx, scen, percent, variant):
    """The study extension's enclosure of the scenario plant's M (None without one), once per set and model."""
    ext = None if ctx is None else ctx.extension
    if ext is None or ext.enclosure is None:
        return None
    key = (scen.params_name, None if percent is None else float(percent), variant)
    if key not in _ENCLOSURES:
        _ENCLOSURES[key] = ext.enclosure(scen, percent, variant)
    return _ENCLOSURES[key]


def model_findings(scen, tun, cfg, variant: str, ctx=None) -> ModelFindings:
    """The model-dependent findings of one tuning on the scenario's wing under the model ``variant``.

    The wing is the scenario's (same parameter set, aerodynamics) with :meth:`mpadrc.WingModel.with_variant`;
    q0 and the envelope grid (``[theorem] envelope_grid`` over the working range) are the scenario's and the
    study's, so the two models are compared on the same points.  The exact loop's poles are those of
    :func:`mpadrc.linear.sweep_points` (the same batched computation as the ``theorem_sweeps`` table).  The
    certificate is :func:`mpadrc.linear.certify` of the model's symbolic M (the study extension's ``enclosure``,
    interval arithmetic; without one the protocol's, flagged when not rigorous) over the working envelope at the
    set's parameters, with the
    budget :data:`CERTIFICATE_CELLS`: "certified" is a proof over the whole envelope, "counterexample" a cell
    whose centre has an eigenvalue of B beta0 outside K (the A1 = A0 = 0 loop unstable there), "not proved" the
    budget ran out without either.

    Parameters
    ----------
    scen : Scenario
        A scenario whose plant is the wing.
    tun : Tuning
        The MP-ADRC tuning.
    cfg : the study's configuration
        ``[study] kappa, c0`` and ``[theorem] envelope_grid``.
    variant : str
        ``"derived"`` or ``"appendix-a"``.
    """
    plant = scen.plant()
    if not isinstance(plant, WingModel):
        raise InputError(f"scenario {scen.name!r}: model_findings needs the wing, got {type(plant).__name__}")
    wing = plant.with_variant(variant)
    kappa, c0 = cfg.get("study", "kappa"), cfg.get("study", "c0")
    q0 = np.asarray(scen.q0, dtype=float)
    lin = wing.linearize(q0)
    th = theorem1(lin.B, tun.p, tun.omega0, tun.beta0_value, A1=lin.A1, A0=lin.A0, c0=c0, kappa=kappa)
    cr = corrected_theorem1(lin.B, tun.p, tun.omega0, tun.beta0_value, A1=lin.A1, A0=lin.A0)
    names = tuple(scen.axis_names)
    hold = lw.sweep_points(
        lin.B[None],
        tun.p,
        tun.omega0,
        tun.beta0_value,
        A1=lin.A1[None],
        A0=lin.A0[None],
        points=q0[None],
        point_names=names,
        c0=c0,
        kappa=kappa,
    )
    grid = cfg.get("theorem", "envelope_grid")
    Q = range_grid(wing, grid if np.isscalar(grid) else tuple(grid))
    A1, A0, B = _linearized(wing, Q)
    env = lw.sweep_points(
        B, tun.p, tun.omega0, tun.beta0_value, A1=A1, A0=A0, points=Q, point_names=names, c0=c0, kappa=kappa
    )
    mr = np.asarray(env.batch.max_real_part)
    wr = wing.working_range
    cert = certify(
        _enclosure(ctx, scen, None, variant) or plant_enclosure(wing),
        tun.p,
        tun.omega0,
        tun.beta0_value,
        q_lo=wr.q_lo,
        q_hi=wr.q_hi,
        max_cells=CERTIFICATE_CELLS,
    )
    f = cert.failing
    status = "certified" if cert.certified else ("counterexample" if cert.counterexample else "not proved")
    return ModelFindings(
        model=variant,
        printed_holds_q0=th.holds,
        corrected_holds_q0=cr.holds,
        max_real_q0=float(hold.batch.max_real_part[0]),
        envelope_points=int(mr.size),
        envelope_stable=int(np.count_nonzero(mr < 0)),
        envelope_worst=float(mr.max()),
        certificate=status,
        certificate_cells=int(cert.n_cells),
        failing_point=None if f is None else tuple(0.5 * (a + b) for a, b in zip(f.lo[:3], f.hi[:3], strict=True)),
        failing_max_real=None if f is None else cert.centre_max_real_part,
    )


def models_table(models: Mapping[tuple[str, str, str], ModelFindings]) -> Table:
    """The ``theorem_models`` table: every finding of :class:`ModelFindings`, a row per scenario, tuning and model
    (``models``: :attr:`TheoremData.models`)."""
    rows = []
    for (sname, entry, _), m in models.items():
        rows.append(
            (
                sname,
                entry,
                model_name(m.model),
                m.printed_holds_q0,
                m.corrected_holds_q0,
                m.max_real_q0,
                f"{m.envelope_stable}/{m.envelope_points}",
                m.envelope_worst,
                m.certificate,
                m.certificate_cells,
                "-" if m.failing_point is None else point_text(("alpha", "beta", "gamma"), m.failing_point),
                m.failing_max_real,
            )
        )
    return Table(
        "theorem_models",
        "The wing's two models side by side (derived M: our derivation, the scenarios' model; "
        "Appendix A M: the paper's printed inertia; docs/wing-model.md): Theorem 1 as printed and corrected at the "
        "hold point q0, the exact loop at q0 and at the hold points of the envelope grid, and the certificate "
        "(mpadrc.linear.certify, interval enclosure of that model's symbolic M) over the working envelope at the "
        f"set's parameters (refinement budget {CERTIFICATE_CELLS} cells).",
        (
            "scenario",
            "tuning",
            "model",
            "printed holds at q0",
            "corrected holds at q0",
            "max Re at q0 (rad/s)",
            "envelope stable",
            "envelope worst max Re (rad/s)",
            "certificate",
            "cells",
            "failing cell centre",
            "max Re there (rad/s)",
        ),
        tuple(rows),
        note="'not proved': the refinement budget ran out with neither a proof nor a counterexample. The other "
        "tables of this section use the scenario's model only (their captions say which).",
    )


def models_paragraph(models: Mapping[tuple[str, str, str], ModelFindings]) -> str:
    """One sentence per scenario and tuning whose findings differ between the models (``models``:
    :attr:`TheoremData.models`), naming both."""
    order = list(models)
    keys = sorted({(s, e) for s, e, _ in models}, key=lambda k: order.index((k[0], k[1], MODELS[0])))
    parts = []
    for s, e in keys:
        a, b = (models[(s, e, v)] for v in MODELS)
        if (a.certificate, a.envelope_stable, a.max_real_q0 < 0) == (
            b.certificate,
            b.envelope_stable,
            b.max_real_q0 < 0,
        ):
            continue
        parts.append(
            f"{s}, {e}: "
            + "; ".join(
                f"{model_name(m.model)}: stable at {m.envelope_stable} of {m.envelope_points} envelope points, "
                f"certificate {_cert_text(m)}"
                for m in (a, b)
            )
        )
    same = "" if parts else " Every tuning has the same findings under both."
    return (
        "The model-dependent findings under both models of the wing (table theorem_models)."
        + same
        + (" Where they differ: " + ". ".join(parts) + "." if parts else "")
    )


def _cert_text(m: ModelFindings) -> str:
    if m.certificate == "certified":
        return f"proved over the envelope ({m.certificate_cells} cells)"
    if m.certificate == "counterexample":
        return (
            f"counterexample at {point_text(('alpha', 'beta', 'gamma'), m.failing_point)} "
            f"(max Re {fmt(m.failing_max_real)} rad/s)"
        )
    return f"not proved within {m.certificate_cells} cells"


def _units(names, scen, paper: bool):
    """The units :func:`~mpadrc.report.sections.common.point_text` shows for ``names`` (the scenario plant's axes,
    ``t`` in s); None for the paper study (its wing's angles in degrees, as always)."""
    if paper:
        return None
    by_name = dict(zip(scen.axis_names, axis_units(scen), strict=True))
    return tuple("s" if n == "t" else by_name.get(n, "") for n in names)


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    kappa, c0 = cfg.get("study", "kappa"), cfg.get("study", "c0")
    paper = bool(cfg.get("study", "paper"))
    thing = "wing" if paper else "plant"  # the paper study's wording stays; any other study's is the plant's
    cond_rows, sweep_rows, figs, summary = [], [], [], {}
    corr_rows, cert_rows = [], []
    models: dict[tuple[str, str, str], ModelFindings] = {}
    wing_study = all(isinstance(sc.plant(), WingModel) for sc in study.scenarios)
    own = {sc.variant for sc in study.scenarios} if wing_study else {None}
    # the model the single-model tables use, named in their captions (the wing's: a plant has one model)
    mname = "" if not wing_study else f" ({model_name(next(iter(own))) if len(own) == 1 else 'each scenario model'})"
    for scen in study.scenarios:
        lin = hold_model(scen)
        gdata = {}
        pictures = []
        for tun in tunings(scen, cfg, ctx):
            entry = tun.entry
            if progress is not None:
                progress.stage(f"Theorem 1: {scen.name} {entry}")
            th = theorem1(lin.B, tun.p, tun.omega0, tun.beta0_value, A1=lin.A1, A0=lin.A0, c0=c0, kappa=kappa)
            cr = corrected_theorem1(lin.B, tun.p, tun.omega0, tun.beta0_value, A1=lin.A1, A0=lin.A0)
            (wlo, whi), *_ = cr.real_window or ((float("nan"), float("nan")),)
            esc = cr.eigenvalue_scale
            adm = cr.admissible_eigenvalue_scales
            corr_rows.append(
                (
                    scen.name,
                    entry,
                    th.holds,
                    cr.eigenvalues_in_region,
                    cr.discs_in_region,
                    cr.small_gain_holds,
                    cr.holds,
                    wlo,
                    whi,
                    esc[1] if esc is not None else float("nan"),
                    adm[0][1] if (esc is None and adm) else float("nan"),
                )
            )
            pictures.append(
                region_picture(
                    cr.K,
                    cr.region,
                    f"{scen.name}, {entry}\np = {tun.p:g}, omega0 = {tun.omega0:g}, beta0 = {beta0_text(tun.beta0)}",
                )
            )
            cert = _certificate(scen, tun, cfg, ctx)
            f = cert.failing
            cert_rows.append(
                (
                    scen.name,
                    entry,
                    cert.certified,
                    cert.rigorous,
                    cert.n_cells,
                    cert.counterexample,
                    "-"
                    if f is None
                    else point_text(
                        cert.names,
                        tuple(0.5 * (a + b) for a, b in zip(f.lo, f.hi, strict=True)),
                        _units(cert.names, scen, paper),
                    ),
                    cert.centre_max_real_part if cert.centre_max_real_part is not None else float("nan"),
                    cert.reason,
                )
            )  # no run time here: the report's data change only with results
            for c in th.conditions:
                margin = (c.lhs - c.rhs) if c.relation == ">" else (c.ratio / kappa - 1.0)
                cond_rows.append((scen.name, entry, c.id, c.text, c.lhs, c.rhs, c.ratio, margin, c.holds))
            gdata[entry] = th.gershgorin
            if wing_study:
                for variant in MODELS:
                    models[(scen.name, entry, variant)] = model_findings(scen, tun, cfg, variant, ctx)
            sw = sweeps(scen, tun, cfg, ctx)
            for where, s in sw.items():
                for cid in (*CONDITION_IDS, "exact_stability"):
                    w = s.worst[cid]
                    sweep_rows.append(
                        (
                            scen.name,
                            entry,
                            where,
                            s.batch.N,
                            cid,
                            w.margin,
                            w.holds_everywhere,
                            point_text(s.point_names, w.point, _units(s.point_names, scen, paper)),
                        )
                    )
            summary[(scen.name, entry)] = TheoremSummary(
                hold_theorem_holds=th.holds,
                theorem_holds_everywhere=all(s.theorem_holds_everywhere for s in sw.values()),
                stable_everywhere=all(s.stable_everywhere for s in sw.values()),
                stable_somewhere=any(bool(np.any(s.batch.stable)) for s in sw.values()),
                worst_max_real=max(-s.worst["exact_stability"].margin for s in sw.values()),
                n_points=sum(s.batch.N for s in sw.values()),
                corrected_holds=cr.holds,
                eigenvalues_in_region=cr.eigenvalues_in_region,
                certified=cert.certified,
                certificate_counterexample=cert.counterexample,
            )
        figs.append(
            FigureData(
                f"region_{scen.name}",
                f"The stability region K(p, omega0) of the eigenvalues of B beta0 (shaded; boundary from the "
                f"D-decomposition), with the eigenvalues (x) and Gershgorin discs of B beta0 at the hold point "
                f"q0 = {list(scen.q0)}, {scen.name} {thing}, log-polar scale (circles: decades).",
                "region_panels",
                {"pictures": pictures},
            )
        )
        figs.append(
            FigureData(
                f"gershgorin_{scen.name}",
                f"Gershgorin discs (rows, columns) and eigenvalues of c0 B beta0 at the hold point "
                f"q0 = {list(scen.q0)}, "
                f"{scen.name} {thing}, c0 = {c0:g}, for each tuning.",
                "gershgorin_panels",
                {"results": gdata, "labels": {t.entry: beta0_text(t.beta0) for t in tunings(scen, cfg, ctx)}},
            )
        )
    t_cond = Table(
        "theorem_conditions",
        f"Theorem 1 at the hold point q0{mname}: every condition, its two sides and its margin "
        f"(strict conditions: lhs - rhs; '>>': ratio / kappa - 1, kappa = {kappa:g}); >= 0 means it holds.",
        ("scenario", "tuning", "condition", "text", "lhs", "rhs", "ratio", "margin", "holds"),
        tuple(cond_rows),
        note="M1 is never defined in the paper; it is read as sigma_M(A1) (docs/theorem1.md). M0 = sigma_M(A0).",
    )
    t_sweep = Table(
        "theorem_sweeps",
        f"Worst margin of every condition, and of exact stability (-max Re of the exact "
        f"loop's poles, rad/s){mname}, over the envelope, along the reference trajectory"
        + (" and over the Table 1 box." if paper else "."),
        ("scenario", "tuning", "set", "points", "quantity", "worst margin", "holds everywhere", "worst at"),
        tuple(sweep_rows),
    )
    paras = []
    for (sname, entry), v in summary.items():
        paras.append(
            f"{sname}, {entry}: Theorem 1 "
            + ("holds at all" if v.theorem_holds_everywhere else "fails at some")
            + f" of the {v.n_points} points; the exact loop is "
            + (
                "stable everywhere"
                if v.stable_everywhere
                else f"unstable {'somewhere' if v.stable_somewhere else 'everywhere'} "
                f"(worst max Re = {fmt(v.worst_max_real)} rad/s)"
            )
            + "."
        )
    t_corr = Table(
        "theorem_corrected",
        f"Theorem 1 corrected at the hold point q0{mname}: eigenvalues and Gershgorin discs of "
        "B beta0 "
        "in the stability region K(p, omega0), the small-gain condition for A1, A0, and the scale margin (the "
        "largest factor by which B beta0 may grow with every eigenvalue still in K; for a loop outside K, the "
        "largest factor that would bring it inside).",
        (
            "scenario",
            "tuning",
            "printed holds",
            "eigenvalues in K",
            "discs in K",
            "small gain",
            "corrected holds",
            "K window lo (rad/s)",
            "K window hi (rad/s)",
            "scale margin",
            "scale needed",
        ),
        tuple(corr_rows),
        note=CORRECTED,
    )
    t_cert = Table(
        "theorem_certificate",
        f"The corrected condition certified cell by cell{mname} over the plant's working "
        "range"
        + (
            " and the Table 1 parameter box (mpadrc.linear.certify; interval enclosure of the symbolic M"
            if cfg.get("study", "paper")
            else " (mpadrc.linear.certify; the plant's best enclosure of M: a sampled "
            "Lipschitz bound, not rigorous, where the plant gives no symbolic M: column 'rigorous')"
        )
        + f"; refinement budget {CERTIFICATE_CELLS} cells): certified, or the failing cell and whether the exact "
        "loop is unstable at its centre.",
        (
            "scenario",
            "tuning",
            "certified",
            "rigorous",
            "cells",
            "counterexample",
            "failing cell centre",
            "max Re there (rad/s)",
            "reason",
        ),
        tuple(cert_rows),
    )
    paras.insert(0, CORRECTED)
    paras.insert(0, PRINTED if paper else PRINTED_GENERIC)
    tables = [t_cond, t_corr, t_cert, t_sweep]
    if models:
        tables.append(models_table(models))
        paras.append(models_paragraph(models))
    prop = ctx.proposal
    if prop is not None:
        d = prop.as_dict()
        tables.insert(
            0,
            Table(
                "theorem_tunings",
                "The MP-ADRC tunings analysed: "
                + ("Table 2 as printed, the scenario's other entries" if paper else "the scenario's entries")
                + ", and the workbench's proposal (mpadrc.linear.proposal.propose_tuning).",
                ("tuning", "p (rad/s)", "omega0 (rad/s)", "beta0", "label"),
                tuple(
                    (t.entry, t.p, t.omega0, beta0_text(t.beta0), t.label)
                    for t in tunings(study.scenarios[0], cfg, ctx)
                ),
            ),
        )
        paras.append(
            f"Workbench proposal, designed on the {ctx.proposal_scenario} {thing} at {d['n_points']} hold "
            f"points: {d['reason']} Criterion: {d['criterion']}."
        )
    return SectionResult(
        3,
        "theorem",
        "Theorem 1 for the wing",
        tuple(paras),
        tuple(tables),
        tuple(figs),
        data=TheoremData(summary, models),
    )


def plan(study, cfg) -> WorkUnits:
    """One stage per scenario and tuning; a region and a Gershgorin figure per scenario."""
    return WorkUnits("theorem", len(study.scenarios) * n_tunings(cfg), 2 * len(study.scenarios))
