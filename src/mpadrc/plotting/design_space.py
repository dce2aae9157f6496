"""Figures of the design-space study (:mod:`mpadrc.design.space`): tracking and noise against Ts, and float32."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from mpadrc.plotting.base import plot_of

__all__ = ["design_space_plot", "report_figure"]


def design_space_plot(
    space,
    ax: tuple[Axes, Axes, Axes] | None = None,
    target: float | None = 1e-3,
    units: tuple[str, str] = ("rad", "N m"),
) -> Figure:
    """Three panels: best rms tracking error against Ts, the tracking/noise trade-off per Ts, float32 shifts.

    Parameters
    ----------
    space : DesignSpace
    ax : (Axes, Axes, Axes), optional
        The three panels (default: a row of three on pyplot's current figure, so notebooks display it, laid
        out tight).
    target : float, optional
        A tracking target (in the error's unit) drawn as a line.
    units : (str, str)
        The units of the tracking error and of the control effort (e.g. rad, N m).

    Returns
    -------
    Figure
        The figure of the panels.
    """
    new = ax is None
    if ax is None:
        import matplotlib.pyplot as plt

        fig = plt.gcf()
        fig.set_size_inches(14, 4.2)
        ax = fig.subplots(1, 3)
    qu, eu = units
    ax1, ax2, ax3 = ax
    best = sorted(space.best(), key=lambda p: p.Ts)
    if best:
        Ts = np.array([p.Ts for p in best])
        ax1.loglog(Ts, [p.tracking for p in best], "o-", label="best non-diverged design (worst axis)")
        ax1.loglog(Ts, [p.noise for p in best], "s--", label=f"its control noise ({eu})")
    for Ts_bad, _ in space.infeasible:
        ax1.axvline(Ts_bad, color="0.8", lw=6, alpha=0.6)
    if target is not None:
        ax1.axhline(target, color="k", lw=0.8, ls=":", label=f"target {target:g} {qu}")
    ax1.set_xlabel("Ts (s)")
    ax1.set_ylabel(f"rms tracking error ({qu}) / noise ({eu})")
    ax1.set_title("best design against the sample period\n(grey: no certified design)", fontsize=9)
    ax1.legend(fontsize=7)
    for Ts in space.Ts_values:
        pts = sorted([p for p in space.points if p.Ts == Ts and not p.diverged], key=lambda p: p.noise)
        if pts:
            ax2.loglog([p.noise for p in pts], [p.tracking for p in pts], "o-", label=f"Ts = {Ts:g} s")
    ax2.set_xlabel(f"control noise ({eu}, worst axis)")
    ax2.set_ylabel(f"rms tracking error ({qu})")
    ax2.set_title("trade-off at each rate (noise-limited proposals)", fontsize=9)
    if space.points:
        ax2.legend(fontsize=7)
    rows = [(p.Ts, p.decay_shift_direct, p.decay_shift_delta, "proposal") for p in space.points if p.rank == 0]
    rows += [(f.Ts, f.decay_shift_direct, f.decay_shift_delta, f.name) for f in space.fixed]
    for name in sorted({r[3] for r in rows}):
        rr = sorted([r for r in rows if r[3] == name])
        T = [r[0] for r in rr]
        ax3.loglog(T, [max(r[1], 1e-12) for r in rr], "o-", label=f"{name}: direct Ad")
        ax3.loglog(T, [max(r[2], 1e-12) for r in rr], "s--", label=f"{name}: delta form")
    ax3.set_xlabel("Ts (s)")
    ax3.set_ylabel("relative shift of the slowest decay, float32")
    ax3.set_title("word length: float32 against double", fontsize=9)
    if rows:
        ax3.legend(fontsize=6)
    fig = plot_of({}, ax1).figure
    if new:
        fig.tight_layout()
    return fig


def report_figure(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """The report's figure kind ``"design_space"``: ``data["space"]`` drawn by :func:`design_space_plot`
    (``data["units"]``: the error's and the effort's units, default rad and N m)."""
    if fig is None:
        fig = Figure(figsize=(14, 4.2))
    units = tuple(data.get("units") or ("rad", "N m"))
    ax1, ax2, ax3 = fig.subplots(1, 3)
    design_space_plot(data["space"], ax=(ax1, ax2, ax3), target=data.get("target"), units=(units[0], units[1]))
    fig.tight_layout()
    return fig
