"""Section 4, the exact closed loop: poles against the roots of det P(s) of Eq. (54)-(57), the stability window
in a scalar beta0, the sampled-data limit on Ts, and how each approximation of P(s) fares against the exact
loop over a range of beta0.

Library: :func:`mpadrc.linear.verdict`, :func:`~mpadrc.linear.stability_window`,
:func:`~mpadrc.linear.max_stable_Ts`, :func:`~mpadrc.linear.closed_loop_polynomials`,
:func:`~mpadrc.linear.batch.closed_loop_batch`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from mpadrc.controllers import mp_adrc
from mpadrc.linear import as_linearization, closed_loop_polynomials, max_stable_Ts, stability_window, verdict
from mpadrc.linear.batch import closed_loop_batch
from mpadrc.linear.maps import stability_map
from mpadrc.linear.polynomial import FORMS
from mpadrc.linear.rootlocus import gain_locus
from mpadrc.report.extension import wording
from mpadrc.report.results import FigureData, SectionResult, Table, WorkUnits, fmt
from mpadrc.report.sections.common import (
    beta0_text,
    hold_axis,
    hold_model,
    hold_points,
    hold_unit,
    hold_values,
    tunings,
)

__all__ = ["compute", "plan", "ClosedLoopSummary", "WindowRow", "ClosedLoopData"]


@dataclass(frozen=True)
class ClosedLoopSummary:
    """The exact and sampled loops of one tuning on one scenario's plant at q0 (what the claims read).

    ``max_real`` is the exact loop's rightmost pole (rad/s), ``spectral_radius`` the sampled loop's at the
    scenario's Ts, ``Ts_max`` the largest stable sample time of the scan (None: unstable on the whole range).
    """

    exact_stable: bool
    max_real: float
    sampled_stable: bool
    spectral_radius: float
    theorem_holds: bool
    eq57_stable: bool
    Ts_max: float | None = None


@dataclass(frozen=True)
class WindowRow:
    """One row of the stability window in a scalar beta0: the scenario, the hold-axis value (``hold_deg``: degrees
    on an angle axis, the axis's unit otherwise), cond B, the
    stable intervals as text, their lowest and highest edges (None: no stable beta0), whether the first tuning's
    scalar beta0 lies inside."""

    scenario: str
    hold_deg: float
    cond_B: float
    stable_beta0: str
    lower_edge: float | None
    upper_edge: float | None
    inside: bool

    def row(self) -> tuple:
        return (
            self.scenario,
            self.hold_deg,
            self.cond_B,
            self.stable_beta0,
            self.lower_edge,
            self.upper_edge,
            self.inside,
        )


@dataclass(frozen=True)
class ClosedLoopData:
    """What section 4 hands later sections: a :class:`ClosedLoopSummary` per ``(scenario, tuning entry)`` and
    the stability window's rows."""

    summary: Mapping[tuple[str, str], ClosedLoopSummary]
    windows: tuple[WindowRow, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "summary", MappingProxyType(dict(self.summary)))


def _intervals_text(w) -> str:
    if not w.intervals:
        return "none"
    return " U ".join(f"({lo:.4g}, {hi:.4g})" for lo, hi in w.intervals)


def _geom(cfg, key: str, num: int) -> np.ndarray:
    """``num`` log-spaced values over the ``[low, high]`` setting ``key`` of ``[closed_loop]``."""
    low, high = cfg.get("closed_loop", key)
    return np.geomspace(low, high, num)


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    c0, kappa = cfg.get("study", "c0"), cfg.get("study", "kappa")
    lo_b, hi_b = cfg.get("closed_loop", "approx_beta0_range")
    Ts_lo, Ts_hi = cfg.get("closed_loop", "Ts_range")
    form_rows, win_rows, ts_rows, agree_rows, figs = [], [], [], [], []
    map_rows, locus_rows = [], []
    summary: dict = {}
    for scen in study.scenarios:
        if progress is not None:
            progress.stage(f"exact loop: {scen.name}")
        lin = hold_model(scen)
        plant = as_linearization(lin)
        verdicts = {}
        tuns = tunings(scen, cfg, ctx)
        for tun in tuns:
            entry = tun.entry
            v = verdict(lin.B, tun.p, tun.omega0, tun.beta0_value, A1=lin.A1, A0=lin.A0, c0=c0, kappa=kappa, Ts=scen.Ts)
            verdicts[entry] = v
            assert v.sampled is not None  # a verdict with Ts (the scenario's) has its sampled loop
            for k, m in v.polynomials.items():
                form_rows.append((scen.name, entry, k, m.equation, m.degree * v.exact.n, m.stable, m.max_real_part))
            form_rows.append(
                (
                    scen.name,
                    entry,
                    "state space",
                    "exact loop, plant Eq. (21) + MP-ADRC realization",
                    v.exact.n_states,
                    v.exact.stable,
                    v.exact.max_real_part,
                )
            )
            form_rows.append(
                (
                    scen.name,
                    entry,
                    f"sampled, Ts = {scen.Ts:g} s",
                    "spectral radius of the ZOH loop",
                    v.exact.n_states,
                    v.sampled.stable,
                    v.sampled.spectral_radius,
                )
            )
            summary[(scen.name, entry)] = ClosedLoopSummary(
                exact_stable=v.exact.stable,
                max_real=v.exact.max_real_part,
                sampled_stable=v.sampled.stable,
                spectral_radius=v.sampled.spectral_radius,
                theorem_holds=v.theorem_holds,
                eq57_stable=v.polynomials["eq57"].stable,
            )
        figs.append(
            FigureData(
                f"poles_{scen.name}",
                "Exact closed-loop poles (state space) beside the roots of det P(s) of Eq. (54)-(57) "
                f"and the exact polynomial, at q0, {scen.name} plant, for each tuning (symmetric-log axes).",
                "poles_panels",
                {"verdicts": verdicts, "labels": {t.entry: beta0_text(t.beta0) for t in tuns}},
            )
        )
        # stability window in a scalar beta0 along the hold axis (the first tuning's p and omega0; the paper's: Table 2)
        t0 = tuns[0]
        windows = {}
        degs = cfg.get("closed_loop", "window_hold")
        for bdeg, q in zip(degs, hold_points(scen, hold_values(scen, degs)), strict=True):
            lq = hold_model(scen, q)
            w = stability_window(
                lq.B,
                t0.p,
                t0.omega0,
                A1=lq.A1,
                A0=lq.A0,
                direction=np.ones(lq.B.shape[0]),
                n_grid=cfg.get("closed_loop", "window_grid"),
            )  # beta0 = b I, as captioned
            windows[bdeg] = w
            win_rows.append(
                WindowRow(
                    scen.name,
                    bdeg,
                    float(np.linalg.cond(lq.B)),
                    _intervals_text(w),
                    w.intervals[0][0] if w.intervals else None,
                    w.intervals[-1][1] if w.intervals else None,
                    isinstance(t0.beta0, float) and w.contains(t0.beta0),
                )
            )
        figs.append(
            FigureData(
                f"window_{scen.name}",
                f"Rightmost exact pole against a scalar beta0 = b I (p = {t0.p:g}, omega0 = "
                f"{t0.omega0:g}), {scen.name} plant at q = q0 with {hold_axis(scen)} varied; stable where max Re < 0.",
                "stability_window",
                {"windows": windows, "marks": {t.entry: t.beta0 for t in tuns}}
                | {"axis": hold_axis(scen), "unit": hold_unit(scen)},
            )
        )
        # maps over (beta0, omega0) and (beta0, p), with Theorem 1's region; root locus in beta0
        bs = _geom(cfg, "map_b_range", cfg.get("closed_loop", "map_b_points"))
        npts = cfg.get("closed_loop", "map_points")
        smaps = {
            "omega0": stability_map(
                plant,
                t0.p,
                b_values=bs,
                parameter="omega0",
                c0=c0,
                kappa=kappa,
                values=_geom(cfg, "map_omega0_range", npts),
            ),
            "p": stability_map(
                plant,
                omega0=t0.omega0,
                b_values=bs,
                parameter="p",
                c0=c0,
                kappa=kappa,
                values=_geom(cfg, "map_p_range", npts),
            ),
        }
        for par, sm in smaps.items():
            ag = sm.agreement
            map_rows.append(
                (
                    scen.name,
                    par,
                    f"{sm.fixed:g}",
                    sm.b.size * sm.values.size,
                    ag["theorem_and_stable"],
                    ag["theorem_but_unstable"],
                    ag["stable_without_theorem"],
                    ag["neither"],
                )
            )
        figs.append(
            FigureData(
                f"maps_{scen.name}",
                f"Sign of the exact loop's rightmost pole over (beta0 = b I, omega0) with p = {t0.p:g} "
                f"and over (b, p) with omega0 = {t0.omega0:g}, {scen.name} plant at q0; hatched: "
                "every Theorem 1 condition "
                "holds; markers: the analysed tunings (scalar part).",
                "stability_maps",
                {"maps": smaps, "marks": {t.entry: (float(np.max(t.beta0_value)), t.omega0, t.p) for t in tuns}},
            )
        )
        rl = gain_locus(
            plant,
            t0.p,
            t0.omega0,
            parameter="beta0",
            values=_geom(cfg, "rootlocus_range", cfg.get("closed_loop", "rootlocus_points")),
        )
        for c in rl.crossings:
            locus_rows.append((scen.name, c.value, c.omega, "into the RHP" if c.direction > 0 else "into the LHP"))
        figs.append(
            FigureData(
                f"root_locus_{scen.name}",
                f"Root locus of the exact loop in beta0 = b I (p = {t0.p:g}, omega0 = "
                f"{t0.omega0:g}), {scen.name} plant at q0, tracked branches coloured by "
                "log10 b; crosses: axis crossings.",
                "root_locus",
                {"locus": rl},
            )
        )
        # sampled-data limit on Ts
        cases = {t.entry: t.beta0_value for t in tuns}
        lim0 = windows[cfg.get("closed_loop", "window_hold")[0]]
        if lim0.intervals:
            lo, hi = lim0.intervals[0]
            cases["window centre"] = float(np.sqrt(lo * hi))
        limits = {}
        gains = {t.entry: (t.p, t.omega0) for t in tuns}
        for name, b0 in cases.items():
            ctrl = mp_adrc(*gains.get(name, (t0.p, t0.omega0)), b0, n=scen.n)
            lim = max_stable_Ts(plant, ctrl, Ts_lo=Ts_lo, Ts_hi=Ts_hi, n_grid=cfg.get("closed_loop", "Ts_grid"))
            limits[name] = lim
            ts_rows.append(
                (
                    scen.name,
                    name,
                    beta0_text(b0 if isinstance(b0, float) else tuple(np.ravel(b0))),
                    lim.Ts_max,
                    scen.Ts,
                    any(a <= scen.Ts <= b for a, b in lim.stable_intervals),
                    float(np.min(lim.radius)),
                )
            )
            if (scen.name, name) in summary:
                summary[(scen.name, name)] = dataclasses.replace(summary[(scen.name, name)], Ts_max=lim.Ts_max)
        figs.append(
            FigureData(
                f"sampled_{scen.name}",
                f"Spectral radius of the sampled (ZOH) loop against Ts at q0, {scen.name} plant; stable below 1.",
                "sampled_radius",
                {"limits": limits, "Ts": scen.Ts},
            )
        )
        # approximations of P(s) against the exact loop over beta0
        grid = np.geomspace(lo_b, hi_b, cfg.get("closed_loop", "approx_points"))
        mr = {f: np.empty(grid.size) for f in FORMS}
        for i, b in enumerate(grid):
            for f, m in closed_loop_polynomials(lin.B, t0.p, t0.omega0, b, A1=lin.A1, A0=lin.A0, c0=c0).items():
                mr[f][i] = m.max_real_part
        ex, _ = closed_loop_batch(
            grid[:, None, None] * lin.B[None], mp_adrc(t0.p, t0.omega0, 1.0, n=scen.n), A1=lin.A1, A0=lin.A0
        )
        mr["state space"] = np.asarray(ex)
        st_exact = mr["state space"] < 0
        for f in (*FORMS, "state space"):
            st = mr[f] < 0
            agree_rows.append(
                (
                    scen.name,
                    f,
                    float(np.mean(st)),
                    float(np.mean(st == st_exact)),
                    float(grid[st].min()) if st.any() else None,
                    float(grid[st].max()) if st.any() else None,
                )
            )
        figs.append(
            FigureData(
                f"approx_{scen.name}",
                f"Rightmost root of det P(s) for each approximation and of the exact loop against a "
                f"scalar beta0, {scen.name} plant at q0 (sign-preserving log scale).",
                "approx_vs_exact",
                {"beta0": grid, "max_real_part": mr},
            )
        )
    t_forms = Table(
        "closed_loop_forms",
        "At the hold point q0: stability by each form of P(s) (Eq. 54-57, exact "
        "polynomial), by the exact state-space loop and by the sampled loop at the scenario's Ts.",
        ("scenario", "tuning", "form", "equation", "poles", "stable", "max Re (rad/s) / radius"),
        tuple(form_rows),
    )
    t_first = cfg.get("theorem", "tunings")[0]  # the window's p, omega0 and marked beta0 (the paper's: Table 2)
    t_win = Table(
        "closed_loop_window",
        "Stability window of the exact loop in a scalar beta0 at q = q0 with "
        f"{hold_axis(study.scenarios[0])} varied "
        f"(p and omega0 of {t_first}).",
        (
            "scenario",
            f"{hold_axis(study.scenarios[0])} ({hold_unit(study.scenarios[0])})",
            "cond B",
            "stable beta0",
            "lower edge",
            "upper edge",
            wording(ctx).tuning_names.get(t_first, t_first) + " beta0 inside",
        ),
        tuple(w.row() for w in win_rows),
    )
    t_ts = Table(
        "closed_loop_Ts",
        f"Largest stable sample time of the sampled loop at q0, scanned on "
        f"[{Ts_lo:g}, {Ts_hi:g}] s ('-': unstable at every Ts of the range).",
        (
            "scenario",
            "tuning",
            "beta0",
            "Ts_max (s)",
            "scenario Ts (s)",
            "stable at scenario Ts",
            "min spectral radius",
        ),
        tuple(ts_rows),
    )
    t_agree = Table(
        "closed_loop_approximations",
        f"Each form of P(s) against the exact loop over {grid.size} scalar "
        f"beta0 in [{lo_b:g}, {hi_b:g}] at q0: fraction predicted stable, fraction agreeing with the "
        "exact loop, and the range predicted stable.",
        ("scenario", "form", "fraction stable", "agreement with exact", "stable from", "stable to"),
        tuple(agree_rows),
    )
    t_maps = Table(
        "closed_loop_maps",
        "Maps over (b, omega0) and (b, p), beta0 = b I: how many grid points fall in "
        "each combination of 'every Theorem 1 condition holds' and 'the exact loop is stable'.",
        (
            "scenario",
            "map over",
            "fixed",
            "points",
            "theorem and stable",
            "theorem but unstable",
            "stable without theorem",
            "neither",
        ),
        tuple(map_rows),
    )
    t_locus = Table(
        "closed_loop_root_locus",
        "Imaginary-axis crossings of the root locus in b (beta0 = b I) at q0: "
        "value of b, crossing frequency and direction.",
        ("scenario", "b", "omega (rad/s)", "direction"),
        tuple(locus_rows) or (("-", None, None, "no crossing"),),
    )
    paras = []
    for (sname, entry), v in summary.items():
        paras.append(
            f"{sname}, {entry}: Eq. (57) predicts {'stable' if v.eq57_stable else 'unstable'}; the exact "
            f"loop is {'stable' if v.exact_stable else 'unstable'} (max Re = {fmt(v.max_real)} rad/s), "
            f"the sampled loop at Ts is {'stable' if v.sampled_stable else 'unstable'} "
            f"(spectral radius {fmt(v.spectral_radius, 6)})."
        )
    tables = (t_forms, t_win, t_ts, t_agree, t_maps, t_locus)
    return SectionResult(
        4,
        "closed_loop",
        "The exact closed loop",
        tuple(paras),
        tables,
        tuple(figs),
        data=ClosedLoopData(summary, tuple(win_rows)),
    )


def plan(study, cfg) -> WorkUnits:
    """One stage per scenario; poles, window, maps, root locus, sampled and approximation figures per scenario."""
    return WorkUnits("closed_loop", len(study.scenarios), 6 * len(study.scenarios))
