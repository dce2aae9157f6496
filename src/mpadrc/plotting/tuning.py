"""Figures of the tuning analyses: root loci, stability maps with Theorem 1's region, beta0 windows.

Each function takes a result of :mod:`mpadrc.linear` (``RootLocus``,
``StabilityMap``, ``StabilityWindow``, ``WindowSweep``) and an optional
``ax`` (default: pyplot's current axes), draws, and returns a
:class:`~mpadrc.plotting.base.Plot`; none calls ``show``.
The gain-locus plot (:func:`gain_locus_plot`, the poles of the loop against one MP-ADRC gain,
:func:`mpadrc.linear.gain_locus`) follows python-control's ``root_locus_plot`` look
(branches as lines, start points ``x``, end points ``o``, the imaginary axis
drawn) but draws the tracked MIMO branches itself, and marks every
imaginary-axis crossing, with one label per group of crossings at nearly the
same parameter value.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import TwoSlopeNorm

from mpadrc.plotting.base import Plot, current_axes, label_crossings, plot_of
from mpadrc.plotting.base import symlog as _symlog_axes
from mpadrc.plotting.style import OKABE_ITO, line_style, styled

__all__ = ["gain_locus_plot", "stability_map_plot", "stability_window_plot", "window_sweep_plot"]


def _axes(ax: Axes | None) -> Axes:
    return current_axes(ax, (6.4, 4.8))


def _symlog(x: np.ndarray) -> np.ndarray:
    return np.sign(x) * np.log10(1.0 + np.abs(x))


@styled
def gain_locus_plot(
    result, ax: Axes | None = None, *, xlim=None, ylim=None, symlog: bool = True, max_branches: int | None = None
) -> Plot:
    """Draw the tracked branches of a :class:`~mpadrc.linear.rootlocus.RootLocus` (from
    :func:`mpadrc.linear.gain_locus`).

    Parameters
    ----------
    result : RootLocus
    ax : Axes, optional
        Default: pyplot's current axes.
    xlim, ylim : (float, float), optional
        Axis limits in rad/s.
    symlog : bool
        Symmetric-log axes (default), so poles from 10 to 10^5 rad/s are visible together; decade labels
        are thinned so they never overlap.
    max_branches : int, optional
        Draw only the branches that reach furthest right.

    Returns
    -------
    Plot
        Artists ``"branches"``, ``"start"``, ``"end"``, ``"crossings"`` (markers), ``"labels"`` (one per
        group of crossings at nearly the same parameter value), ``"axis"``.
    """
    ax = _axes(ax)
    br = np.asarray(result.branches)
    if max_branches is not None:
        order = np.argsort(-br.real.max(axis=0))[: int(max_branches)]
        br = br[:, order]
    lines = []
    for j in range(br.shape[1]):
        (ln,) = ax.plot(br[:, j].real, br[:, j].imag, lw=1.2, color=OKABE_ITO[j % len(OKABE_ITO)], ls="-")
        lines.append(ln)
    start = ax.plot(
        br[0].real,
        br[0].imag,
        "x",
        color="k",
        ms=6,
        ls="none",
        clip_on=False,
        zorder=4,
        label=f"{result.parameter} = {result.values[0]:.3g}",
    )[0]
    end = ax.plot(
        br[-1].real,
        br[-1].imag,
        "o",
        mfc="none",
        color="k",
        ms=6,
        ls="none",
        clip_on=False,
        zorder=4,
        label=f"{result.parameter} = {result.values[-1]:.3g}",
    )[0]
    cr = []
    for c in result.crossings:
        col = OKABE_ITO[1] if c.direction > 0 else OKABE_ITO[2]
        for sgn in (1.0, -1.0):
            cr.append(ax.plot(0.0, sgn * c.omega, "D", color=col, ms=6, ls="none", clip_on=False, zorder=5)[0])
    axis = ax.axvline(0.0, color="0.4", lw=0.8)
    ax.axhline(0.0, color="0.8", lw=0.5)
    ax.margins(0.05)
    if symlog:
        _symlog_axes(ax, "both", 1.0)
    if xlim is not None:
        ax.set_xlim(xlim)
    if ylim is not None:
        ax.set_ylim(ylim)
    labels = label_crossings(ax, result.crossings, result.parameter)
    ax.set_xlabel("Re s (rad/s)")
    ax.set_ylabel("Im s (rad/s)")
    ax.set_title(
        f"Root locus of the exact loop vs {result.parameter}\n(vermillion: into the RHP, green: into the LHP)",
        fontsize=9.5,
    )
    ax.legend(loc="best")
    return plot_of({"branches": lines, "start": start, "end": end, "crossings": cr, "labels": labels, "axis": axis}, ax)


@styled
def stability_map_plot(result, ax: Axes | None = None, *, colorbar: bool = True) -> Plot:
    """Largest real part of a :class:`~mpadrc.linear.maps.StabilityMap` with Theorem 1's region over it.

    Colour: ``sign(max Re) log10(1 + |max Re|)`` (blue stable, red unstable);
    black line: the exact stability boundary (max Re = 0); hatched: where
    every Theorem 1 condition holds.  ``result``: the map; ``ax``: the axes to draw on (default pyplot's
    current figure); ``colorbar``: add a colour bar.
    """
    ax = _axes(ax)
    X, Y = np.meshgrid(result.b, result.values)
    Z = _symlog(np.asarray(result.max_real_part))
    vmax = max(float(np.max(np.abs(Z))), 1e-9)
    mesh = ax.pcolormesh(X, Y, Z, cmap="RdBu_r", norm=TwoSlopeNorm(0.0, -vmax, vmax), shading="auto")
    out: dict = {"mesh": mesh}
    if np.any(Z < 0) and np.any(Z > 0):
        out["boundary"] = ax.contour(X, Y, np.asarray(result.max_real_part), levels=[0.0], colors="k", linewidths=1.2)
    th = np.asarray(result.theorem_holds, dtype=float)
    if np.any(th > 0):
        out["theorem"] = ax.contourf(X, Y, th, levels=[0.5, 1.5], colors="none", hatches=["//"])
        out["theorem_edge"] = ax.contour(X, Y, th, levels=[0.5], colors="m", linewidths=1.0, linestyles="--")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("b  (beta0 = b diag(d))")
    ax.set_ylabel(result.parameter + " (rad/s)")
    other = "p" if result.parameter == "omega0" else "omega0"
    ax.set_title(
        f"max Re(pole), {other} = {result.fixed:g}\nhatched: Theorem 1 holds; black: exact boundary", fontsize=9.5
    )
    if colorbar:
        out["colorbar"] = ax.figure.colorbar(mesh, ax=ax, label="sign * log10(1 + |max Re|)")
    return plot_of(out, ax)


@styled
def stability_window_plot(result, ax: Axes | None = None) -> Plot:
    """The scan of a :class:`~mpadrc.linear.window.StabilityWindow`: max Re vs b, stable intervals shaded.

    With a sampled window, ``log10(spectral radius) / Ts`` (the equivalent
    continuous rate) is drawn too and its intervals shaded in a second colour.  ``result``: the window;
    ``ax``: the axes to draw on (default pyplot's current figure).
    """
    ax = _axes(ax)
    b = np.asarray(result.grid)
    out: dict = {
        "continuous": ax.plot(b, np.asarray(result.max_real_part), label="continuous: max Re", **line_style(0))[0]
    }
    out["bands"] = [ax.axvspan(lo, hi, color=OKABE_ITO[0], alpha=0.15) for lo, hi in result.intervals]
    if result.spectral_radius is not None:
        rate = np.log(np.asarray(result.spectral_radius)) / result.Ts
        out["sampled"] = ax.plot(b, rate, label=f"sampled Ts={result.Ts:g}: ln(ρ)/Ts", **line_style(1))[0]
        out["bands_sampled"] = [
            ax.axvspan(lo, hi, color=OKABE_ITO[1], alpha=0.15) for lo, hi in result.intervals_sampled
        ]
    out["zero"] = ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xscale("log")
    _symlog_axes(ax, "y", 1.0)
    ax.set_xlabel("b  (β0 = b diag(d))")
    ax.set_ylabel("rate (rad/s, symmetric log)")
    iv = ", ".join(f"({lo:.4g}, {hi:.4g})" for lo, hi in result.intervals) or "none"
    ax.set_title(f"Stable window(s) in b: {iv}", fontsize=9.5)
    ax.legend(loc="best")
    return plot_of(out, ax)


@styled
def window_sweep_plot(result, ax: Axes | None = None) -> Plot:
    """Stable intervals of b against omega0 or p (``result``, a :class:`~mpadrc.linear.tuning.WindowSweep`) on
    ``ax`` (default pyplot's current figure)."""
    ax = _axes(ax)
    out: dict = {"continuous": [], "sampled": []}
    for v, w in zip(result.values, result.windows, strict=True):
        for lo, hi in w.intervals:
            out["continuous"].append(ax.plot([lo, hi], [v, v], "-", color=OKABE_ITO[0], lw=3, solid_capstyle="butt")[0])
        for lo, hi in w.intervals_sampled or ():
            out["sampled"].append(ax.plot([lo, hi], [v * 1.03, v * 1.03], "--", color=OKABE_ITO[1], lw=1.5)[0])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("b  (beta0 = b diag(d))")
    ax.set_ylabel(result.parameter + " (rad/s)")
    ax.set_title("Stable intervals of b (blue, solid: continuous; vermillion, dashed: sampled)", fontsize=9.5)
    return plot_of(out, ax)
