"""Section 6, the simulations of the study's scenarios (on the nonlinear
plant): positions against references, tracking errors and torques for every controller entry (each run's caption
names what it is the counterpart of when the study's extension says, :attr:`mpadrc.report.Wording.figures`), a
metrics table and the saturated limit cycles.

Every run is :meth:`mpadrc.sim.scenario.Scenario.run` (the compiled sampled-data engine); the metrics are
:class:`mpadrc.sim.result.Metrics`.  Only a min/max envelope of each signal (``plot_points`` bins) is kept for
the figures, so that every drawn point is saved beside the figure.

The saturation table sets each run's measured limit cycle (:func:`mpadrc.linear.saturation.measure_cycle`)
beside the describing-function prediction of the sampled loop opened at the saturations
(:func:`mpadrc.linear.limit_cycle`, MIMO harmonic balance at the scenario's hold model, and its quasi-static mean
along the reference over the run's window) and the circle criterion of the sector ``[0, 1]``
(:func:`mpadrc.linear.circle_criterion`) with the smallest sector ``[kappa, 1]`` proved
(:func:`mpadrc.linear.saturation.smallest_sector`).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from mpadrc.plants.units import effort_unit
from mpadrc.report.extension import wording
from mpadrc.report.results import FigureData, SectionResult, Table, WorkUnits, fmt
from mpadrc.report.sections.common import (
    PROPOSAL,
    axis_units,
    effort_name,
    effort_units,
    label,
    position_word,
    run_entry,
)

__all__ = [
    "compute",
    "plan",
    "entries",
    "envelope",
    "SimRun",
    "SimulationMetrics",
    "SimulationsData",
    "SaturationRow",
    "saturation_row",
]


def envelope(t: np.ndarray, x: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Min/max envelope of ``x`` (N, k) over ``bins`` equal chunks: ``(t_mid, lo, hi)``, each ``(bins, ...)``.

    Keeps the band a noisy signal fills (plain decimation would alias it).  With fewer than ``bins``
    samples every sample is its own chunk (``lo == hi``).
    """
    n = t.size
    bins = min(int(bins), n)
    edges = np.linspace(0, n, bins + 1).astype(int)
    tm = np.array([0.5 * (t[a] + t[b - 1]) for a, b in zip(edges[:-1], edges[1:], strict=True)])
    lo = np.minimum.reduceat(x, edges[:-1], axis=0)
    hi = np.maximum.reduceat(x, edges[:-1], axis=0)
    return tm, lo, hi


@dataclass(frozen=True)
class SimulationMetrics:
    """The metrics of one run (:class:`mpadrc.sim.result.Metrics`), per axis where a tuple: a row of the metrics
    table, and what the claims and the Table 2 readings read of a run.

    Built from the run's ``Metrics`` for the table (:meth:`from_metrics`) or from its JSON summary
    (:meth:`from_summary`, :attr:`SimRun.metrics`: non-finite values there are None, as the summary has them).
    """

    scenario: str
    entry: str
    rms_error: tuple[Any, ...]
    max_abs_error: tuple[Any, ...]
    control_noise: tuple[Any, ...]
    total_variation_per_s: tuple[Any, ...]
    saturation_fraction: Any
    diverged: bool
    transient_s: Any = None
    feedforward_params: str | None = None

    @classmethod
    def from_metrics(cls, scenario: str, entry: str, m) -> SimulationMetrics:
        return cls(
            scenario,
            entry,
            tuple(m.rms_error),
            tuple(m.max_abs_error),
            tuple(m.control_noise),
            tuple(m.total_variation_per_s),
            m.saturation_fraction,
            m.diverged,
            m.transient_s,
        )

    @classmethod
    def from_summary(cls, scenario: str, entry: str, s: Mapping[str, Any]) -> SimulationMetrics:
        return cls(
            scenario,
            entry,
            tuple(s["rms_error"]),
            tuple(s["max_abs_error"]),
            tuple(s["control_noise"]),
            tuple(s["total_variation_per_s"]),
            s["saturation_fraction"],
            s["diverged"],
            s["transient_s"],
            s.get("feedforward_params"),
        )

    def row(self) -> tuple:
        """The metrics table's row (columns of :func:`compute`'s ``sim_metrics``)."""
        return (
            self.scenario,
            self.entry,
            *self.rms_error,
            *self.max_abs_error,
            *self.control_noise,
            *self.total_variation_per_s,
            self.saturation_fraction,
            self.diverged,
        )


@dataclass(frozen=True, eq=False)
class SimRun:
    """One run as kept by the report: its metrics summary and the plotted min/max envelopes (``*_lo``, ``*_hi``,
    shape (bins, n), over the bin centres ``t``), and the plant's axis names."""

    scenario: str
    entry: str
    label: str
    summary: dict
    t: np.ndarray
    q_lo: np.ndarray
    q_hi: np.ndarray
    q_ref: np.ndarray
    error_lo: np.ndarray
    error_hi: np.ndarray
    tau_lo: np.ndarray
    tau_hi: np.ndarray
    axis_names: tuple[str, ...] = ()
    axis_units: tuple[str, ...] | None = None

    @property
    def metrics(self) -> SimulationMetrics:
        """The run's metrics, read from its summary."""
        return SimulationMetrics.from_summary(self.scenario, self.entry, self.summary)


@dataclass(frozen=True, eq=False)
class SimulationsData:
    """What section 6 hands later sections: every run by ``(scenario, entry)``, the entries in order and the
    duration (None: each scenario's own)."""

    runs: Mapping[tuple[str, str], SimRun]
    entries: tuple[str, ...]
    duration: float | None

    def __post_init__(self) -> None:
        object.__setattr__(self, "runs", MappingProxyType(dict(self.runs)))


@dataclass(frozen=True)
class SaturationRow:
    """A row of the saturation table: one run's limit cycle, predicted and measured, and the circle criterion.

    Attributes
    ----------
    scenario, entry : str
    predicted : LimitCyclePrediction or None
        At the scenario's hold model (None when the controller's anti-windup rule is outside the analysis).
    along_reference : tuple of (float or None)
        Per axis, the mean predicted amplitude of ``u`` over the hold models along the reference in the run's
        metrics window (quasi-static: the cycle is much faster than the reference), None where no cycle.
    measured : tuple of MeasuredCycle
    circle : Decision or None
        The circle criterion of the sector ``[0, 1]``.
    sector : SectorBound or None
        The smallest sector ``[kappa, 1]`` proved (computed when the linear loop is stable).
    note : str
    """

    scenario: str
    entry: str
    predicted: Any
    along_reference: tuple[float | None, ...]
    measured: tuple[Any, ...]
    circle: Any
    sector: Any
    note: str = ""

    def row(self) -> tuple:
        """The saturation table's row (columns of :func:`compute`'s ``sim_saturation``)."""
        pred = self.predicted
        cyc = () if pred is None else tuple(c for c in pred.axes if c is not None and c.stable_estimate)
        hz = cyc[0].frequency_hz if cyc else None
        amp = []
        for k in range(len(self.measured)):
            c = None if pred is None else pred.axes[k]
            amp.append(c.amplitude if c is not None and c.stable_estimate else None)
        present = [m for m in self.measured if m.present]
        m_hz = float(np.median([m.frequency_hz for m in present])) if present else None
        m_amp = [m.amplitude if m.present else None for m in self.measured]
        kappa = None if self.sector is None else self.sector.kappa
        return (
            self.scenario,
            self.entry,
            hz,
            *amp,
            *self.along_reference,
            m_hz,
            *m_amp,
            "-" if self.circle is None else self.circle.status,
            kappa,
        )


def saturation_row(scen, entry: str, ctrl, res, *, along_points: int = 8) -> SaturationRow:
    """The saturation table's row of one run ``res`` of ``ctrl`` on scenario ``scen`` (entry name ``entry``).

    The prediction is :func:`mpadrc.linear.limit_cycle` (``method="mimo"``, from the SISO seeds) of the sampled
    loop at the scenario's hold model (:func:`mpadrc.report.sections.common.hold_model`) with the scenario's
    actuator and ``Ts``; when it predicts a cycle, the same at ``along_points`` points of the reference in the
    run's metrics window (the plant linearized at ``r, r', r''``), averaged per axis.  The measured cycle is
    :func:`mpadrc.linear.saturation.measure_cycle` of the run after its transient.
    """
    from mpadrc.errors import InputError
    from mpadrc.linear import circle_criterion, limit_cycle, saturation_loop
    from mpadrc.linear.saturation import measure_cycle, smallest_sector
    from mpadrc.linear.sweep import linearize_points
    from mpadrc.report.sections.common import hold_model

    n = scen.n
    limits = scen.actuator.limits(n)
    measured = measure_cycle(res, limits)
    try:
        loop = saturation_loop(hold_model(scen), ctrl, tau_max=scen.actuator, Ts=scen.Ts)
    except InputError as exc:
        return SaturationRow(scen.name, entry, None, (None,) * n, measured, None, None, str(exc))
    pred = limit_cycle(loop, method="mimo")
    along: list[float | None] = [None] * n
    if pred.predicted:
        t0 = float(res.metrics.transient_s)
        tt = np.linspace(t0, float(res.t[-1]), int(along_points))
        sig = scen.reference.evaluate(tt)
        A1, A0, B = linearize_points(scen.plant(), np.asarray(sig.r), np.asarray(sig.r_dot), np.asarray(sig.r_ddot))
        amps: list[list[float]] = [[] for _ in range(n)]
        for k in range(tt.size):
            lp = saturation_loop(B[k], ctrl, tau_max=scen.actuator, Ts=scen.Ts, A1=A1[k], A0=A0[k])
            pk = limit_cycle(lp, method="mimo")
            for i, c in enumerate(pk.axes):
                if c is not None and c.stable_estimate:
                    amps[i].append(c.amplitude)
        along = [float(np.mean(a)) if a else None for a in amps]
    circle = circle_criterion(loop)
    sector = None
    if not (circle.fails and (circle.witness or {}).get("gain") == 1.0):
        sector = smallest_sector(loop)
    return SaturationRow(scen.name, entry, pred, tuple(along), measured, circle, sector)


def entries(cfg) -> list[str]:
    """The entries every scenario runs: ``[simulation] controllers``, then the proposal when the study asks for one."""
    return list(cfg.get("simulation", "controllers")) + ([PROPOSAL] if cfg.get("tuning", "propose") else [])


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    duration = cfg.get("simulation", "duration")  # None: each scenario's own
    bins = cfg.get("simulation", "plot_points")
    runs: dict[tuple[str, str], SimRun] = {}
    metrics: list[SimulationMetrics] = []
    figs = []
    names = list(cfg.get("simulation", "controllers")) + ([PROPOSAL] if ctx.proposal is not None else [])
    warned: dict[str, str] = {}
    sat_rows: list[SaturationRow] = []
    for scen in study.scenarios:
        for entry in names:
            dur = scen.duration if duration is None else duration
            if progress is not None:
                progress.stage(f"simulation: {scen.name} {entry} ({dur:g} s, Ts = {scen.Ts:g} s)")
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                res = run_entry(scen, entry, ctx, dur)
            for w in caught:
                warned.setdefault(f"{entry}: {w.message}", scen.name)
            s = res.summary()
            ctrl = scen.controller("mp-adrc", **_proposal_gains(ctx)) if entry == PROPOSAL else scen.controller(entry)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sat_rows.append(saturation_row(scen, entry, ctrl, res))
            t, q_lo, q_hi = envelope(res.t, res.q, bins)
            _, r_lo, r_hi = envelope(res.t, res.q_ref, bins)
            _, e_lo, e_hi = envelope(res.t, res.error, bins)
            _, u_lo, u_hi = envelope(res.t, res.tau, bins)
            run = SimRun(
                scen.name,
                entry,
                label(scen, entry, ctx),
                s,
                t,
                q_lo,
                q_hi,
                0.5 * (r_lo + r_hi),
                e_lo,
                e_hi,
                u_lo,
                u_hi,
                tuple(scen.axis_names),
                axis_units(scen),
            )
            runs[(scen.name, entry)] = run
            metrics.append(SimulationMetrics.from_metrics(scen.name, entry, res.metrics))
            counterpart = wording(ctx).figures.get((scen.name, entry), "")
            figs.append(
                FigureData(
                    f"sim_{scen.name}_{entry}",
                    f"{scen.name}, {run.label}: {position_word(scen)} against references, tracking errors and applied "
                    f"{effort_name(scen)}s" + (f" (counterpart of {counterpart})" if counterpart else "") + ".",
                    "sim_run",
                    {"run": run},
                )
            )
        scen_runs = {e: r for (sn, e), r in runs.items() if sn == scen.name}
        for signal in ("error", "tau"):
            figs.append(
                FigureData(
                    f"sim_{scen.name}_compare_{signal}",
                    f"{scen.name}: {'tracking errors' if signal == 'error' else f'applied {effort_name(scen)}s'} "
                    "of every controller overlaid (min/max envelopes).",
                    "sim_compare",
                    {"runs": scen_runs, "signal": signal},
                    data_refs={"runs": {e: f"sim_{scen.name}_{e}" for e in scen_runs}},
                )
            )
    cols = ["scenario", "controller"]
    # each axis's column in that axis's unit (a plant may mix angles and lengths)
    qu = axis_units(study.scenarios[0])
    eu = tuple(effort_unit(u) for u in qu)
    names0 = study.scenarios[0].axis_names
    kinds = (("RMS error", qu, ""), ("max |error|", qu, ""), ("control noise", eu, ""), ("TV", eu, "/s"))
    for what, units, suffix in kinds:
        cols += [f"{what} ({u}{suffix}) {a}" for a, u in zip(names0, units, strict=True)]
    cols += ["saturation fraction", "diverged"]
    sc0 = study.scenarios[0]
    table = Table(
        "sim_metrics",
        f"Metrics of every run ({sc0.duration if duration is None else duration:g} s, Ts = {sc0.Ts:g} s): "
        "RMS and max tracking error after "
        f"the transient, control noise (RMS of the {effort_name(sc0)} above {sc0.noise_cutoff_hz:g} Hz), total "
        "variation per second, fraction of periods with an axis saturated.",
        tuple(cols),
        tuple(m.row() for m in metrics),
        note="Definitions: mpadrc.sim.metrics. Scenario assumptions (reference, wind, noise level, Ts) are listed "
        "in the scenario files and in the report's front matter.",
    )
    axes = tuple(study.scenarios[0].axis_names)
    sat_cols = ["scenario", "controller", "predicted cycle (Hz)"]
    sat_cols += [f"predicted |u| {a} ({e})" for a, e in zip(axes, eu, strict=True)]
    sat_cols += [f"along reference |u| {a} ({e})" for a, e in zip(axes, eu, strict=True)]
    sat_cols += ["measured cycle (Hz)"] + [f"measured |u| {a} ({e})" for a, e in zip(axes, eu, strict=True)]
    sat_cols += ["circle criterion [0, 1]", "smallest proved kappa"]
    sat_table = Table(
        "sim_saturation",
        "Saturated limit cycles: the describing-function prediction (MIMO harmonic balance of the sampled loop "
        "opened at the saturations, at the hold model q0, and its mean over the hold models along the reference in "
        "the metrics window) against the cycle measured in each run (frequency from the crossings of the "
        f"commanded {effort_name(sc0)} u, amplitude its fundamental), and the circle criterion (sector [0, 1]; "
        "smallest sector [kappa, 1] proved, valid while |u_i| <= tau_max / kappa).",
        tuple(sat_cols),
        tuple(r.row() for r in sat_rows),
        note="mpadrc.linear.saturation; '-' where no stable cycle is predicted or measured. The prediction is an "
        "estimate (the describing function drops the harmonics); the circle criterion's 'holds' is proved, its "
        "'fails' refutes the criterion (a sector gain unstable, or sigma_max(S) > 1 proved), not the loop.",
    )
    paras = []
    for r in sat_rows:
        if r.predicted is not None and r.predicted.predicted:
            c = next(x for x in r.predicted.axes if x is not None and x.stable_estimate)
            meas = [m for m in r.measured if m.present]
            paras.append(
                f"{r.scenario} {r.entry}: a saturated limit cycle is predicted at {c.frequency_hz:.4g} Hz"
                + (f", measured at {np.median([m.frequency_hz for m in meas]):.4g} Hz" if meas else ", none measured")
                + f"; circle criterion {r.circle.status if r.circle is not None else 'not applied'}."
            )
    for scen in study.scenarios:
        parts = []
        units = axis_units(scen)
        for entry in names:
            m = runs[(scen.name, entry)].metrics
            # one unit on every axis: the largest number is the worst axis; mixed units: every axis in its own
            # unit (the largest of metres and radians together means nothing)
            worst = (
                f"{fmt(max(m.rms_error), 3)} {effort_units(scen)[0]} (worst axis)"
                if len(set(units)) == 1
                else ", ".join(
                    f"{fmt(v, 3)} {u} ({a})" for v, u, a in zip(m.rms_error, units, scen.axis_names, strict=True)
                )
            )
            parts.append(
                f"{entry}: RMS error {worst}, saturated "
                f"{100 * m.saturation_fraction:.0f} % of the time" + (", DIVERGED" if m.diverged else "")
            )
        paras.append(f"{scen.name}{f' ({scen.description})' if scen.description else ''}: " + "; ".join(parts) + ".")
        if scen.assumptions:
            paras.append(f"{scen.name} assumptions: " + "; ".join(scen.assumptions) + ".")
    for msg in warned:
        paras.append(f"Engine warning ({msg})")
    title = wording(ctx).simulations_title
    return SectionResult(
        6,
        "simulations",
        title,
        tuple(paras),
        (table, sat_table),
        tuple(figs),
        data=SimulationsData(runs, tuple(names), duration),
    )


def _proposal_gains(ctx) -> dict[str, Any]:
    t = ctx.proposal_tuning
    return {"p": t.p, "omega0": t.omega0, "beta0": list(t.beta0)}


def plan(study, cfg) -> WorkUnits:
    """One stage and one figure per scenario and entry, and two comparison figures per scenario."""
    n_s, n_e = len(study.scenarios), len(entries(cfg))
    return WorkUnits("simulations", n_s * n_e, n_s * (n_e + 2))
