"""Section 3, Theorem 1 for the scenarios' plants: every condition with its margin, at the hold point, over the
envelope, along the reference trajectory and over the study's parameter box; the Gershgorin picture of c0 B beta0;
Theorem 1 corrected (the stability region K of eig(B beta0), :func:`mpadrc.linear.corrected_theorem1`), its
figure (K with the eigenvalues and discs, log-polar) and its certificate over the working envelope and the
study's parameter box (:func:`mpadrc.linear.certify`; the box and its enclosure come from the study's extension,
:mod:`mpadrc.report.extension`, which may also attach subsections of its own).

A plant may offer alternative models of itself (:func:`mpadrc.plants.protocol.plant_models`, docs/plants.md).
Every table but ``theorem_models`` uses the scenario plant's own model, and when a plant offers several its caption
names it; ``theorem_models`` (:func:`model_findings`) puts the model-dependent findings of each tuning side by side
under every model of a plant that offers more than one: Theorem 1 as printed and corrected at q0, the exact loop at
q0 and over the envelope grid, and the certificate over the working envelope at the set's parameters.  The study's
words (what its plant is called, its parameter box) come from its extension's
:class:`~mpadrc.report.extension.Wording`; units from the plant's axes.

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
from mpadrc.plants.protocol import own_model, plant_models
from mpadrc.report.extension import wording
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
]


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
    """The model-dependent findings of one tuning on one scenario's plant under one of its models
    (:func:`model_findings`).

    Attributes
    ----------
    model : str
        The model's name (:attr:`mpadrc.plants.protocol.PlantModel.name`).
    label : str
        How the report names it (:attr:`mpadrc.plants.protocol.PlantModel.label`).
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
        Centre of the failing cell in the plant's coordinates (one per axis, in ``axis_units``), None when
        certified.
    failing_max_real : float or None
        Exact loop (B only) at that centre, rad/s.
    axis_names, axis_units : tuple of str
        The plant's axes and their units (:mod:`mpadrc.plants.units`), for the failing point's text.
    description : str
        What the model is (:attr:`mpadrc.plants.protocol.PlantModel.description`).
    own : bool
        The model is the scenario plant's own (the one the other tables use).
    certificate_rigorous : bool
        The certificate's enclosure is rigorous (interval arithmetic on a symbolic M).
    """

    model: str
    label: str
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
    axis_names: tuple[str, ...] = ()
    axis_units: tuple[str, ...] = ()
    description: str = ""
    own: bool = False
    certificate_rigorous: bool = True


@dataclass(frozen=True)
class TheoremData:
    """What section 3 hands later sections: one :class:`TheoremSummary` per ``(scenario, tuning entry)`` (the
    scenario plant's own model), and for a plant offering several models one :class:`ModelFindings` per
    ``(scenario, tuning entry, model name)``, in the plant's order of its models."""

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


#: Refinement budget of the report's certificate (cells examined per tuning and plant model).
CERTIFICATE_CELLS = 3000

PRINTED = (
    "Theorem 1 as printed (signs restored): -Lambda and -c0 B beta0 Hurwitz, sigma_m(c0 B beta0) >> M1, "
    "sigma_m(Lambda1 c0 B beta0) >> M0 and sigma_m(c0 B beta0) >> p. It omits a premise: with the ESO's "
    "H(s) = omega0^3/(s+omega0)^3 in place of the constant c0, the A1 = A0 = 0 loop is "
    "det(s^3 (s+omega0)^3 I + omega0^3 (s+p)^2 B beta0), stable iff every eigenvalue of B beta0 lies in the "
    "region K(p, omega0), whose real section is about (p/2, 0.878 omega0) for p << omega0 (8/9 omega0 in "
    "the limit). 'omega0 chosen conveniently' must mean c0 B beta0 << omega0."
)


def printed_text(premise: str = "") -> str:
    """:data:`PRINTED`, with the study's clause on the premise (:attr:`mpadrc.report.extension.Wording.premise`)
    after ``c0 B beta0 << omega0`` when given."""
    return PRINTED[:-1] + f"; {premise}." if premise else PRINTED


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
    when its extension encloses the plant's M, :mod:`mpadrc.report.extension`), and whether it is over that box
    (the extension's enclosure, with ``[theorem] box_percent`` given)."""

    plant = scen.plant()
    percent = cfg.get("theorem", "box_percent")
    enc = _enclosure(ctx, scen, percent, own_model(plant).name)
    boxed = enc is not None and percent is not None
    if enc is None:  # the best enclosure the protocol gives (flagged when it is not rigorous)
        enc = plant_enclosure(plant)
    wr = plant.working_range
    cert = certify(enc, tun.p, tun.omega0, tun.beta0_value, q_lo=wr.q_lo, q_hi=wr.q_hi, max_cells=CERTIFICATE_CELLS)
    return cert, boxed


_ENCLOSURES: dict = {}


def _enclosure(ctx, scen, percent, model):
    """The study extension's enclosure of the scenario plant's M under its model ``model`` (None without one), once
    per set and model."""
    ext = None if ctx is None else ctx.extension
    if ext is None or ext.enclosure is None:
        return None
    key = (scen.params_name, None if percent is None else float(percent), model)
    if key not in _ENCLOSURES:
        _ENCLOSURES[key] = ext.enclosure(scen, percent, model)
    return _ENCLOSURES[key]


def model_findings(scen, tun, cfg, model: str, ctx=None) -> ModelFindings:
    """The model-dependent findings of one tuning on the scenario's plant under its model ``model``.

    The plant is the scenario's under that model (:func:`mpadrc.plants.protocol.plant_models`: same parameter set
    and options otherwise); q0 and the envelope grid (``[theorem] envelope_grid`` over the working range) are the
    scenario's and the study's, so the models are compared on the same points.  The exact loop's poles are those of
    :func:`mpadrc.linear.sweep_points` (the same batched computation as the ``theorem_sweeps`` table).  The
    certificate is :func:`mpadrc.linear.certify` of the model's symbolic M (the study extension's ``enclosure``,
    interval arithmetic; without one the protocol's, flagged when not rigorous) over the working envelope at the
    set's parameters, with the budget :data:`CERTIFICATE_CELLS`: "certified" is a proof over the whole envelope,
    "counterexample" a cell whose centre has an eigenvalue of B beta0 outside K (the A1 = A0 = 0 loop unstable
    there), "not proved" the budget ran out without either.

    Parameters
    ----------
    scen : Scenario
        The scenario.
    tun : Tuning
        The MP-ADRC tuning.
    cfg : the study's configuration
        ``[study] kappa, c0`` and ``[theorem] envelope_grid``.
    model : str
        A name of the scenario plant's models (:func:`mpadrc.plants.protocol.plant_models`); InputError for
        another.
    """
    base = scen.plant()
    offered = plant_models(base)
    if model not in offered:
        raise InputError(f"scenario {scen.name!r}: the plant has no model {model!r}; valid: {', '.join(offered)}")
    chosen = offered[model]
    model_plant = chosen.plant
    kappa, c0 = cfg.get("study", "kappa"), cfg.get("study", "c0")
    q0 = np.asarray(scen.q0, dtype=float)
    lin = model_plant.linearize(q0)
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
    Q = range_grid(model_plant, grid if np.isscalar(grid) else tuple(grid))
    A1, A0, B = _linearized(model_plant, Q)
    env = lw.sweep_points(
        B, tun.p, tun.omega0, tun.beta0_value, A1=A1, A0=A0, points=Q, point_names=names, c0=c0, kappa=kappa
    )
    mr = np.asarray(env.batch.max_real_part)
    wr = model_plant.working_range
    cert = certify(
        _enclosure(ctx, scen, None, model) or plant_enclosure(model_plant),
        tun.p,
        tun.omega0,
        tun.beta0_value,
        q_lo=wr.q_lo,
        q_hi=wr.q_hi,
        max_cells=CERTIFICATE_CELLS,
    )
    f = cert.failing
    status = "certified" if cert.certified else ("counterexample" if cert.counterexample else "not proved")
    n = len(names)
    return ModelFindings(
        model=model,
        label=chosen.label,
        printed_holds_q0=th.holds,
        corrected_holds_q0=cr.holds,
        max_real_q0=float(hold.batch.max_real_part[0]),
        envelope_points=int(mr.size),
        envelope_stable=int(np.count_nonzero(mr < 0)),
        envelope_worst=float(mr.max()),
        certificate=status,
        certificate_cells=int(cert.n_cells),
        failing_point=None if f is None else tuple(0.5 * (a + b) for a, b in zip(f.lo[:n], f.hi[:n], strict=True)),
        failing_max_real=None if f is None else cert.centre_max_real_part,
        axis_names=names,
        axis_units=tuple(axis_units(scen)),
        description=chosen.description,
        own=chosen.plant is base,
        certificate_rigorous=bool(cert.rigorous),
    )


def models_table(models: Mapping[tuple[str, str, str], ModelFindings], plant: str = "plant") -> Table:
    """The ``theorem_models`` table: every finding of :class:`ModelFindings`, a row per scenario, tuning and model
    (``models``: :attr:`TheoremData.models`; ``plant``: what the study calls its plant,
    :attr:`mpadrc.report.extension.Wording.plant`)."""
    rows = []
    for (sname, entry, _), m in models.items():
        rows.append(
            (
                sname,
                entry,
                m.label,
                m.printed_holds_q0,
                m.corrected_holds_q0,
                m.max_real_q0,
                f"{m.envelope_stable}/{m.envelope_points}",
                m.envelope_worst,
                m.certificate,
                m.certificate_cells,
                "-" if m.failing_point is None else point_text(m.axis_names, m.failing_point, m.axis_units),
                m.failing_max_real,
            )
        )
    by_label: dict[str, list[ModelFindings]] = {}
    for m in models.values():
        by_label.setdefault(m.label, []).append(m)
    described = []
    for label, ms in by_label.items():
        own = sum(m.own for m in ms)
        whose = "" if not own else (" (the scenarios' model)" if own == len(ms) else " (some scenarios' model)")
        text = ms[0].description
        described.append(f"{label}{whose}" + (f": {text}" if text else ""))
    enclosure = (
        "interval enclosure of that model's symbolic M"
        if all(m.certificate_rigorous for m in models.values())
        else "the best enclosure of that model's M: a sampled Lipschitz bound, not rigorous, where the study gives "
        "no symbolic M"
    )
    return Table(
        "theorem_models",
        f"The {plant}'s models side by side ({'; '.join(described)}): Theorem 1 as printed and corrected at the "
        "hold point q0, the exact loop at q0 and at the hold points of the envelope grid, and the certificate "
        f"(mpadrc.linear.certify, {enclosure}) over the working envelope at the "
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


def models_paragraph(models: Mapping[tuple[str, str, str], ModelFindings], plant: str = "plant") -> str:
    """One sentence per scenario and tuning whose findings differ between the models (``models``:
    :attr:`TheoremData.models`; ``plant`` as in :func:`models_table`), naming each."""
    by_key: dict[tuple[str, str], list[ModelFindings]] = {}
    for (s, e, _), m in models.items():
        by_key.setdefault((s, e), []).append(m)
    parts = []
    for (s, e), ms in by_key.items():
        if len({(m.certificate, m.envelope_stable, m.max_real_q0 < 0) for m in ms}) == 1:
            continue
        parts.append(
            f"{s}, {e}: "
            + "; ".join(
                f"{m.label}: stable at {m.envelope_stable} of {m.envelope_points} envelope points, "
                f"certificate {_cert_text(m)}"
                for m in ms
            )
        )
    counts = {len(ms) for ms in by_key.values()}
    each = "both" if counts == {2} else "each"
    same = "" if parts else f" Every tuning has the same findings under {each}."
    return (
        f"The model-dependent findings under {each} model{'s' if each == 'both' else ''} of the {plant} "
        "(table theorem_models)." + same + (" Where they differ: " + ". ".join(parts) + "." if parts else "")
    )


def _cert_text(m: ModelFindings) -> str:
    if m.certificate == "certified":
        return f"proved over the envelope ({m.certificate_cells} cells)"
    if m.certificate == "counterexample":
        return (
            f"counterexample at {point_text(m.axis_names, m.failing_point, m.axis_units)} "
            f"(max Re {fmt(m.failing_max_real)} rad/s)"
        )
    return f"not proved within {m.certificate_cells} cells"


def _units(names, scen):
    """The units :func:`~mpadrc.report.sections.common.point_text` shows for ``names``: the scenario plant's axis
    units (:mod:`mpadrc.plants.units`), ``t`` in s, none for another name (a parameter of a box)."""
    by_name = dict(zip(scen.axis_names, axis_units(scen), strict=True))
    return tuple("s" if n == "t" else by_name.get(n, "") for n in names)


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    kappa, c0 = cfg.get("study", "kappa"), cfg.get("study", "c0")
    words = wording(ctx)
    thing = words.plant
    cond_rows, sweep_rows, figs, summary = [], [], [], {}
    corr_rows, cert_rows = [], []
    sweeps_seen: list[dict] = []
    models: dict[tuple[str, str, str], ModelFindings] = {}
    several = any(len(plant_models(sc.plant())) > 1 for sc in study.scenarios)
    own = {own_model(sc.plant()).label for sc in study.scenarios}
    # the model the single-model tables use, named in their captions when a plant offers several
    mname = "" if not several else f" ({next(iter(own)) if len(own) == 1 else 'each scenario model'})"
    boxed_all = True  # every certificate is over the study's parameter box (the extension's enclosure)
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
            cert, boxed = _certificate(scen, tun, cfg, ctx)
            boxed_all = boxed_all and boxed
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
                        _units(cert.names, scen),
                    ),
                    cert.centre_max_real_part if cert.centre_max_real_part is not None else float("nan"),
                    cert.reason,
                )
            )  # no run time here: the report's data change only with results
            for c in th.conditions:
                margin = (c.lhs - c.rhs) if c.relation == ">" else (c.ratio / kappa - 1.0)
                cond_rows.append((scen.name, entry, c.id, c.text, c.lhs, c.rhs, c.ratio, margin, c.holds))
            gdata[entry] = th.gershgorin
            offered = plant_models(scen.plant())
            if len(offered) > 1:
                for name in offered:
                    models[(scen.name, entry, name)] = model_findings(scen, tun, cfg, name, ctx)
            sw = sweeps(scen, tun, cfg, ctx)
            sweeps_seen.append(sw)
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
                            point_text(s.point_names, w.point, _units(s.point_names, scen)),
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
    swept_box = any("parameter box" in s for s in sweeps_seen)
    t_sweep = Table(
        "theorem_sweeps",
        f"Worst margin of every condition, and of exact stability (-max Re of the exact "
        f"loop's poles, rad/s){mname}, over the envelope, along the reference trajectory"
        + (f" and over {words.parameter_box}." if swept_box else "."),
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
            f" and {words.parameter_box} (mpadrc.linear.certify; interval enclosure of the symbolic M"
            if boxed_all and cert_rows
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
    paras.insert(0, printed_text(words.premise))
    tables = [t_cond, t_corr, t_cert, t_sweep]
    if models:
        tables.append(models_table(models, thing))
        paras.append(models_paragraph(models, thing))
    prop = ctx.proposal
    if prop is not None:
        d = prop.as_dict()
        tables.insert(
            0,
            Table(
                "theorem_tunings",
                "The MP-ADRC tunings analysed: "
                + words.tunings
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
            f"points: {d['reason'].rstrip('.')}. Criterion: {d['criterion']}."
        )
    return SectionResult(
        3,
        "theorem",
        "Theorem 1" + ("" if thing == "plant" else f" for the {thing}"),
        tuple(paras),
        tuple(tables),
        tuple(figs),
        data=TheoremData(summary, models),
    )


def plan(study, cfg) -> WorkUnits:
    """One stage per scenario and tuning; a region and a Gershgorin figure per scenario."""
    return WorkUnits("theorem", len(study.scenarios) * n_tunings(cfg), 2 * len(study.scenarios))
