"""Figures of the tuning analyses: root loci, stability maps with Theorem 1's region, beta0 windows.

Each function takes a result of :mod:`mpadrc.linear` (``RootLocus``,
``StabilityMap``, ``Beta0Window``, ``WindowSweep``) and an optional
``ax``, draws, and returns a dict of its artists; none calls ``show``.
The root-locus plot follows python-control's ``root_locus_plot`` look
(branches as lines, start points ``x``, end points ``o``, the imaginary axis
drawn) but draws the tracked MIMO branches itself, and marks every
imaginary-axis crossing.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import TwoSlopeNorm
from matplotlib.figure import Figure

__all__ = ["root_locus_plot", "stability_map_plot", "beta0_window_plot", "window_sweep_plot"]


def _axes(ax: Axes | None) -> Axes:
    if ax is None:
        ax = Figure(figsize=(6.4, 4.8)).add_subplot()
    return ax


def _symlog(x: np.ndarray) -> np.ndarray:
    return np.sign(x) * np.log10(1.0 + np.abs(x))


def root_locus_plot(result, ax: Axes | None = None, *, xlim=None, ylim=None, symlog: bool = True,
                    max_branches: int | None = None) -> dict:
    """Draw the tracked branches of a :class:`~mpadrc.linear.rootlocus.RootLocus`.

    ``symlog=True`` (default) maps both axes through ``sign(x) log10(1 + |x|)``
    so poles from 10 to 10^5 rad/s are visible together (ticks are labelled
    in rad/s).  Returns ``{"branches", "start", "end", "crossings", "axis"}``.
    """
    ax = _axes(ax)
    br = np.asarray(result.branches)
    if max_branches is not None:
        order = np.argsort(-br.real.max(axis=0))[: int(max_branches)]
        br = br[:, order]
    f = _symlog if symlog else (lambda x: x)
    lines = []
    for j in range(br.shape[1]):
        (ln,) = ax.plot(f(br[:, j].real), f(br[:, j].imag), lw=1.0, color=f"C{j % 10}")
        lines.append(ln)
    start = ax.plot(f(br[0].real), f(br[0].imag), "x", color="k", ms=5,
                    label=f"{result.parameter} = {result.values[0]:.3g}")[0]
    end = ax.plot(f(br[-1].real), f(br[-1].imag), "o", mfc="none", color="k", ms=5,
                  label=f"{result.parameter} = {result.values[-1]:.3g}")[0]
    cr = []
    for c in result.crossings:
        for sgn in (1, -1):
            cr.append(ax.plot(0.0, f(np.array(sgn * c.omega)), "D", color="r" if c.direction > 0 else "g", ms=6)[0])
        ax.annotate(f"{result.parameter}={c.value:.4g}\n|w|={c.omega:.4g}", (0.0, float(f(np.array(c.omega)))),
                    textcoords="offset points", xytext=(6, 4), fontsize=7)
    axis = ax.axvline(0.0, color="0.4", lw=0.8)
    ax.axhline(0.0, color="0.8", lw=0.5)
    if xlim is not None:
        ax.set_xlim(xlim)
    if ylim is not None:
        ax.set_ylim(ylim)
    lab = "sign * log10(1 + |.|)" if symlog else "rad/s"
    ax.set_xlabel(f"Re s ({lab})")
    ax.set_ylabel(f"Im s ({lab})")
    ax.set_title(f"Root locus of the exact loop vs {result.parameter} (red: into RHP, green: into LHP)")
    ax.legend(loc="best", fontsize=7)
    return {"branches": lines, "start": start, "end": end, "crossings": cr, "axis": axis}


def stability_map_plot(result, ax: Axes | None = None, *, colorbar: bool = True) -> dict:
    """Largest real part of a :class:`~mpadrc.linear.maps.StabilityMap` with Theorem 1's region over it.

    Colour: ``sign(max Re) log10(1 + |max Re|)`` (blue stable, red unstable);
    black line: the exact stability boundary (max Re = 0); hatched: where
    every Theorem 1 condition holds.
    """
    ax = _axes(ax)
    X, Y = np.meshgrid(result.b, result.values)
    Z = _symlog(np.asarray(result.max_real_part))
    vmax = max(float(np.max(np.abs(Z))), 1e-9)
    mesh = ax.pcolormesh(X, Y, Z, cmap="RdBu_r", norm=TwoSlopeNorm(0.0, -vmax, vmax), shading="auto")
    out: dict = {"mesh": mesh}
    if np.any(Z < 0) and np.any(Z > 0):
        out["boundary"] = ax.contour(X, Y, np.asarray(result.max_real_part), levels=[0.0], colors="k",
                                     linewidths=1.2)
    th = np.asarray(result.theorem_holds, dtype=float)
    if np.any(th > 0):
        out["theorem"] = ax.contourf(X, Y, th, levels=[0.5, 1.5], colors="none", hatches=["//"])
        out["theorem_edge"] = ax.contour(X, Y, th, levels=[0.5], colors="m", linewidths=1.0, linestyles="--")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("b  (beta0 = b diag(d))")
    ax.set_ylabel(result.parameter + " (rad/s)")
    other = "p" if result.parameter == "omega0" else "omega0"
    ax.set_title(f"max Re(pole), {other} = {result.fixed:g}; hatched: Theorem 1 holds; black: exact boundary",
                 fontsize=8)
    if colorbar:
        out["colorbar"] = ax.figure.colorbar(mesh, ax=ax, label="sign * log10(1 + |max Re|)")
    return out


def beta0_window_plot(result, ax: Axes | None = None) -> dict:
    """The scan of a :class:`~mpadrc.linear.tuning.Beta0Window`: max Re vs b, stable intervals shaded.

    With a sampled window, ``log10(spectral radius) / Ts`` (the equivalent
    continuous rate) is drawn too and its intervals shaded in a second colour.
    """
    ax = _axes(ax)
    b = np.asarray(result.grid)
    out: dict = {"continuous": ax.plot(b, _symlog(np.asarray(result.max_real_part)), "C0-",
                                       label="continuous: max Re")[0]}
    out["bands"] = [ax.axvspan(lo, hi, color="C0", alpha=0.15) for lo, hi in result.intervals]
    if result.spectral_radius is not None:
        rate = np.log(np.asarray(result.spectral_radius)) / result.Ts
        out["sampled"] = ax.plot(b, _symlog(rate), "C1--", label=f"sampled Ts={result.Ts:g}: ln(rho)/Ts")[0]
        out["bands_sampled"] = [ax.axvspan(lo, hi, color="C1", alpha=0.15) for lo, hi in result.intervals_sampled]
    out["zero"] = ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("b  (beta0 = b diag(d))")
    ax.set_ylabel("sign * log10(1 + |rate|), rate in rad/s")
    iv = ", ".join(f"({lo:.4g}, {hi:.4g})" for lo, hi in result.intervals) or "none"
    ax.set_title(f"Stable window(s) in b: {iv}", fontsize=9)
    ax.legend(loc="best", fontsize=8)
    return out


def window_sweep_plot(result, ax: Axes | None = None) -> dict:
    """Stable intervals of b against omega0 or p (a :class:`~mpadrc.linear.tuning.WindowSweep`)."""
    ax = _axes(ax)
    out: dict = {"continuous": [], "sampled": []}
    for v, w in zip(result.values, result.windows, strict=True):
        for lo, hi in w.intervals:
            out["continuous"].append(ax.plot([lo, hi], [v, v], "C0-", lw=3, solid_capstyle="butt")[0])
        for lo, hi in w.intervals_sampled or ():
            out["sampled"].append(ax.plot([lo, hi], [v * 1.03, v * 1.03], "C1-", lw=1.5)[0])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("b  (beta0 = b diag(d))")
    ax.set_ylabel(result.parameter + " (rad/s)")
    ax.set_title("Stable intervals of b (blue: continuous, orange: sampled)", fontsize=9)
    return out
