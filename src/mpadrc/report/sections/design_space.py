"""Section "From analysis to hardware: the design space": what each sample rate buys (:mod:`mpadrc.design.space`).

Self-contained: a study extension may give the section's grid (full and quick,
:attr:`mpadrc.report.extension.ReportExtension.design_space`); any other study's is derived from its first scenario
by :func:`settings` (the sample-time grid around the scenario's Ts, the run length from its
reference); the plant, reference, actuator and sensor noise are those of the study's first scenario.  For each Ts
of the grid, the fastest MP-ADRC proposal at that rate (:func:`mpadrc.linear.proposal.propose_front`: certified by
the exact sampled loop over the reference's box) and a noise-limited one, each run in the nonlinear loop from rest;
float32 against double for each proposal and for the scenario's fixed MP-ADRC entries; and the rate needed for
:data:`TARGET` (1 mrad, or 1 mm on a prismatic axis).  Every trend the text states is the sign of a fitted
log-log slope (:func:`trend`) of the numbers in its table.
"""

from __future__ import annotations

from typing import TypedDict

import numpy as np

from mpadrc.controllers import controller_type
from mpadrc.plants.units import effort_unit
from mpadrc.report.extension import study_extension, wording
from mpadrc.report.results import FigureData, SectionResult, Table, WorkUnits, fmt
from mpadrc.sim.engine import default_transient

__all__ = ["NOISE_FRACTIONS", "compute", "plan", "settings"]


class _Setting(TypedDict):
    """One grid of the section: the sample times, run length and transient (s), the noise fractions."""

    Ts: tuple[float, ...]
    duration: float
    transient_s: float
    noise_fractions: tuple[float, ...]


#: The noise levels of the noise-limited proposals, as fractions of the scenario's (by mode).
NOISE_FRACTIONS: dict[str, tuple[float, ...]] = {"full": (0.3, 0.1), "quick": (0.1,)}
#: The tracking target the section answers for (rms, worst axis, in the axes' unit: 1 mrad, or 1 mm).
TARGET = 1e-3
#: The derived sample-time grids, relative to the scenario's Ts.
TS_FACTORS = {"full": (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 10.0, 100.0), "quick": (0.01, 0.1, 1.0)}
#: The longest run a derived grid allows, in samples (the smallest Ts is dropped below ``duration / MAX_STEPS``).
MAX_STEPS = 5_000_000
#: Samples per period of the fastest reference component a derived grid keeps at least.
MIN_SAMPLES_PER_PERIOD = 20


def settings(study, cfg, quick: bool = False) -> _Setting:
    """The section's grid: the study extension's (``design_space``) when it gives one; else derived from the study's
    first scenario.

    Derived: ``Ts`` the scenario's ``Ts`` times :data:`TS_FACTORS` (two decades below to two above), without the
    periods that sample the fastest reference component fewer than :data:`MIN_SAMPLES_PER_PERIOD` times or that
    would need more than :data:`MAX_STEPS` samples per run; ``duration`` the scenario's transient plus one period of
    its slowest reference component (a constant reference: the scenario's duration), at most the study's run length
    (``[simulation] duration``, else the scenario's); ``transient_s`` the scenario's, at most half the run;
    ``noise_fractions`` those of :data:`NOISE_FRACTIONS`.
    """
    mode = "quick" if quick else "full"
    own = study_extension(study, cfg).design_space
    if own is not None:
        g = own[mode]
        return {
            "Ts": tuple(float(t) for t in g["Ts"]),
            "duration": float(g["duration"]),
            "transient_s": float(g["transient_s"]),
            "noise_fractions": tuple(float(f) for f in g.get("noise_fractions", NOISE_FRACTIONS[mode])),
        }
    scen = study.scenarios[0]
    freqs = np.atleast_1d(np.asarray(getattr(scen.reference, "frequency_hz", ()), dtype=float))
    freqs = freqs[freqs > 0]
    cap = cfg.get("simulation", "duration") or scen.duration
    t0 = scen.transient_s if scen.transient_s is not None else default_transient(scen.duration)
    duration = float(min(cap, t0 + 1.0 / freqs.min()) if freqs.size else cap)
    transient = float(min(t0, 0.5 * duration))
    hi = 1.0 / (MIN_SAMPLES_PER_PERIOD * freqs.max()) if freqs.size else duration / MIN_SAMPLES_PER_PERIOD
    lo = duration / MAX_STEPS
    grid = tuple(float(f"{scen.Ts * f:.6g}") for f in TS_FACTORS[mode] if lo <= scen.Ts * f <= hi)
    return {
        "Ts": grid or (float(scen.Ts),),
        "duration": duration,
        "transient_s": transient,
        "noise_fractions": NOISE_FRACTIONS[mode],
    }


def trend(x, y) -> float | None:
    """The least-squares slope of ``log10 y`` against ``log10 x`` over the finite positive pairs (None with fewer
    than two distinct ``x``): ``y ~ x^slope``."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    if np.unique(x[ok]).size < 2:
        return None
    return float(np.polyfit(np.log10(x[ok]), np.log10(y[ok]), 1)[0])


def trend_words(slope: float | None, rises: str, falls: str, flat: str) -> str:
    """``rises`` / ``falls`` / ``flat`` by the sign of a log-log ``slope`` (flat: ``|slope| < 0.1``, under 26 % per
    decade), each followed by the slope; empty for None."""
    if slope is None:
        return ""
    word = flat if abs(slope) < 0.1 else (rises if slope > 0 else falls)
    return f"{word} (log-log slope {slope:.2g})"


def _box(reference, q0=None, duration: float = 1.0) -> tuple[list[float], list[float]]:
    """The box the runs visit: the reference's (from its samples, 2000 a second, over the longest of 1 s, the runs'
    ``duration`` and one period of its slowest component) and the scenario's start ``q0`` (a constant reference
    away from q0 is a step the design must hold too)."""
    freqs = np.atleast_1d(np.asarray(getattr(reference, "frequency_hz", ()), dtype=float))
    freqs = freqs[freqs > 0]
    span = max(1.0, float(duration), float(1.0 / freqs.min()) if freqs.size else 0.0)
    t = np.linspace(0.0, span, min(int(round(2000 * span)) + 1, 200_001))
    r = reference.evaluate(t).r
    if q0 is not None:
        r = np.vstack([r, np.asarray(q0, dtype=float)[None, :]])
    return r.min(axis=0).tolist(), r.max(axis=0).tolist()


def _limits(tau_max, effort: str = "N m", efforts: tuple[str, ...] = ()) -> str:
    """``30 N m`` for one limit, ``(150, 15) N m`` for one per axis (``effort``: the unit); with ``efforts`` of
    more than one unit (a plant that mixes angles and lengths), each limit with its own: ``(80 N, 10 N m)``."""
    t = np.atleast_1d(np.asarray(tau_max, dtype=float))
    if len(set(efforts)) > 1:
        t = np.broadcast_to(t, (len(efforts),))
        return "(" + ", ".join(f"{v:g} {e}" for v, e in zip(t, efforts, strict=True)) + ")"
    return f"{t[0]:g} {effort}" if np.all(t == t[0]) else "(" + ", ".join(f"{v:g}" for v in t) + f") {effort}"


def compute(study, cfg, ctx, progress=None, number: int = 10, quick: bool = False) -> SectionResult:
    """Compute the section (``number``: its place in the report; ``quick``: the small grid)."""
    from mpadrc.design import design_space
    from mpadrc.design.space import rate_needed

    s = settings(study, cfg, quick)
    words = wording(ctx)
    scen = study.scenarios[0]
    from mpadrc.report.sections.common import axis_units, effort_units

    unit, effort = effort_units(scen)
    fixed = {}
    for name, c in scen.controllers.items():
        if controller_type(c["type"]).modified_plant:
            fixed[name] = (float(c["p"]), float(c["omega0"]), c["beta0"])
    box = _box(scen.reference, scen.q0, s["duration"])

    class _P:
        def __call__(self, text):
            if progress is not None:
                progress.stage(f"design space: {text}")

    space = design_space(
        scen.plant(),
        s["Ts"],
        box=box,
        reference=scen.reference,
        duration=s["duration"],
        transient_s=s["transient_s"],
        noise=scen.noise,
        tau_max=scen.actuator.tau_max,
        noise_fractions=s["noise_fractions"],
        fixed=fixed,
        progress=_P(),
        q0=scen.q0,
    )
    need = rate_needed(space, TARGET)
    rows = tuple(
        (
            p.Ts,
            p.rank,
            p.p,
            p.omega0,
            ", ".join(f"{b:.4g}" for b in p.beta0),
            p.radius_worst,
            p.decay_rate,
            p.tracking,
            max(p.max_error),
            p.noise,
            p.swing_ok,
            p.decay_shift_direct,
            p.decay_shift_delta,
            p.stable_delta,
            p.delay_margin_samples,
        )
        for p in space.points
    )
    tables = []
    if rows:
        tables.append(
            Table(
                "design_space",
                f"The proposals per Ts on {space.plant} (rank 0: the fastest certified design; 1..: "
                "noise-limited), each run from rest in the nonlinear loop.",
                (
                    "Ts (s)",
                    "rank",
                    "p",
                    "omega0",
                    "beta0",
                    "radius (worst)",
                    "decay (1/s)",
                    f"rms error ({unit})",
                    f"max error ({unit})",
                    f"control noise ({effort})",
                    "start-up within initial error",
                    "float32 decay shift, Ad",
                    "float32 decay shift, delta",
                    "float32 delta stable",
                    "delay margin (samples)",
                ),
                rows,
                note=f"Box {[[round(x, 3) for x in v] for v in box]} {unit}; gain margin "
                f"{space.settings['gain_margin']}; {s['duration']:.6g} s runs, metrics after {s['transient_s']:.6g} s. "
                "Delay margin: the computational delay (samples) the sampled loop at q0 tolerates "
                "(mpadrc.linear.sampled.delay_margin_summary: scanned, or the labelled estimate).",
            )
        )
    if space.fixed:
        tables.append(
            Table(
                "design_space_fixed",
                "The scenario's fixed MP-ADRC designs at each Ts: sampled spectral radius at the runs' start q0 "
                "and float32 against double.",
                (
                    "design",
                    "Ts (s)",
                    "radius",
                    "float32 decay shift, Ad",
                    "float32 decay shift, delta",
                    "stable (Ad)",
                    "stable (delta)",
                ),
                tuple(
                    (f.name, f.Ts, f.radius, f.decay_shift_direct, f.decay_shift_delta, f.stable_direct, f.stable_delta)
                    for f in space.fixed
                ),
            )
        )
    if space.infeasible:
        tables.append(
            Table(
                "design_space_infeasible",
                "Rates without a certified MP-ADRC design, and why.",
                ("Ts (s)", "reason"),
                tuple(space.infeasible),
            )
        )
    answer = (
        "no rate of the grid reaches it"
        if need["Ts_grid"] is None
        else f"the longest sample period of the grid that reaches it is {fmt(need['Ts_grid'], 3)} s"
        + (
            f" (interpolated: {fmt(need['Ts_interpolated'], 3)} s, {fmt(1.0 / need['Ts_interpolated'], 3)} Hz)"
            if need["Ts_interpolated"]
            else ""
        )
    )
    best = sorted(space.best(), key=lambda p: p.Ts)
    slope = trend([p.Ts for p in best], [p.tracking for p in best])
    decay = trend([p.Ts for p in space.points if p.rank == 0], [p.decay_rate for p in space.points if p.rank == 0])
    gm = space.settings["gain_margin"]
    text = (
        "Each design is MP-ADRC proposed for its rate alone (no p or omega0 given): |lambda| Ts <= 0.5, the exact "
        f"sampled loop stable at every point of the reference's box for actuator gains in [1/{gm:g}, {gm:g}]."
    )
    if decay is not None:
        text += (
            " The certified loop's slowest decay rate "
            + trend_words(
                decay,
                "grows with Ts",
                "falls as Ts grows: the faster the rate, the faster the certified loop",
                "hardly changes with Ts",
            )
            + "."
        )
    if slope is not None:
        text += (
            f" Over the {len(best)} rates with a non-diverged design, the best one's rms tracking error "
            + trend_words(slope, "rises with Ts", "falls as Ts grows", "hardly changes with Ts")
            + "."
        )
    swing = sum(1 for p in best if p.swing_ok)
    reach = sum(1 for p in best if p.swing_ok and p.tracking <= TARGET)
    goal = {"rad": f"{TARGET * 1e3:g} mrad", "m": f"{TARGET * 1e3:g} mm"}.get(unit, f"{TARGET:g} {unit}")
    if "/" in unit:  # a plant that mixes angles and lengths: the target on each axis in its own unit
        goal = f"{TARGET * 1e3:g} mrad on its angle axes and {TARGET * 1e3:g} mm on its length axes"
    paras = (
        f"What rate does this {words.plant} need for {goal} rms tracking of the "
        f"{words.reference} ({'worst axis' if '/' not in unit else 'every axis'}, with the scenario's sensor "
        f"noise and {_limits(scen.actuator.tau_max, effort, tuple(effort_unit(u) for u in axis_units(scen)))} "
        f"actuators)? {answer[:1].upper()}{answer[1:]}.",
        text,
    )
    figs = (
        FigureData(
            "design_space",
            f"The least rms tracking error (worst axis) of the non-diverged designs at each rate, and its control "
            f"noise, against Ts ({len(best)} rates; {swing} of those designs start within their initial error, "
            f"{reach} of them also {'reaches' if reach == 1 else 'reach'} {goal}); the trade-off at each rate; "
            "float32's shift of the slowest decay (direct Ad and the exported delta form).",
            "design_space",
            {"space": space, "target": TARGET, "units": (unit, effort)},
        ),
    )
    return SectionResult(
        number,
        "design_space",
        "The design space: what a sample rate buys",
        paras,
        tuple(tables),
        figs,
        data={"rate_needed": need},
    )


def plan(study, cfg, quick: bool = False) -> WorkUnits:
    """One stage per sample time of the grid (:func:`settings`) and the section's figure."""
    return WorkUnits("design_space", len(settings(study, cfg, quick)["Ts"]), 1)
