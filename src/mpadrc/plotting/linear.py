"""Figures of :mod:`mpadrc.linear`: Gershgorin discs, exact poles beside det P roots, ESO Bode plot.

Each ``<thing>_plot(result, ax=None, ...)`` follows :mod:`mpadrc.plotting.base` (pyplot's current figure when
no ``ax``, a :class:`~mpadrc.plotting.base.Plot` returned).
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Polygon

from mpadrc.errors import InputError
from mpadrc.plotting.base import Plot, current_axes, current_figure, plot_of, symlog
from mpadrc.plotting.style import line_style, marker_style, styled

__all__ = ["gershgorin_plot", "poles_plot", "eso_bode_plot"]

_FAMILY = {"rows": 0, "columns": 1}


def _disc(c: complex, r: float, n: int = 721) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, n)
    return np.column_stack([c.real + r * np.cos(t), c.imag + r * np.sin(t)])


def _gershgorin_scale(cs: np.ndarray, rs: np.ndarray) -> str:
    """``"symlog"`` when some disc is below 1 % of the largest extent and the centres span more than a decade
    (log axes then separate them), else ``"linear"``."""
    extent = float(np.max(np.abs(cs) + rs))
    mods = np.abs(cs)[np.abs(cs) > 0]
    if extent <= 0 or mods.size == 0 or float(np.min(rs)) >= 0.01 * extent:
        return "linear"
    return "symlog" if float(np.max(mods)) > 10.0 * float(np.min(mods)) else "linear"


def _decade_below(x: float) -> float:
    return float(10.0 ** np.floor(np.log10(x)))


#: a disc smaller than this fraction of its centre's modulus (log axes: about 0.04 decades, under 3 pt on a 5 in
#: axes spanning 10 decades) or of the largest extent (linear axes) cannot be seen: it is drawn as a point
_POINT_DISC_LOG = 0.1
_POINT_DISC_LIN = 2e-3


@styled
def gershgorin_plot(
    result,
    ax: Axes | None = None,
    *,
    families: tuple[str, ...] = ("rows", "columns"),
    scale: str = "auto",
    legend: bool = True,
) -> Plot:
    """Draw the Gershgorin discs (rows and/or columns) and eigenvalues of a
    :class:`~mpadrc.linear.discs.GershgorinResult` (or a ``Theorem1Result``).

    Parameters
    ----------
    result : GershgorinResult or Theorem1Result
    ax : Axes, optional
        Default: pyplot's current axes.
    families : tuple of str
        ``"rows"`` and/or ``"columns"``.
    scale : {"auto", "linear", "symlog"}
        ``"auto"`` draws on symmetric-log axes when a disc would be smaller than 2 % of the largest extent (one
        eigenvalue of 1e8 beside discs of 1e3): each disc is then drawn as its exact boundary mapped through
        the scale, so a point is inside the drawn curve exactly when it is inside the disc, and the imaginary
        axis stays the line Re = 0.  A disc whose radius is below 10 % of its centre's modulus would be a
        sliver there (or, on linear axes, below 0.2 % of the largest extent); it is drawn as a hollow point at its
        centre as well (and said so in the legend).
    legend : bool
        Draw the legend.

    Returns
    -------
    Plot
        Artists ``"rows"``, ``"columns"`` (lists of patches), ``"eigenvalues"``, ``"axis"``; ``scale`` the one
        used.
    """
    g = getattr(result, "gershgorin", result)
    for fam in families:
        if fam not in _FAMILY:
            raise InputError(f"families must be drawn from ('rows', 'columns'), got {fam!r}")
    if scale not in ("auto", "linear", "symlog"):
        raise InputError(f"scale must be 'auto', 'linear' or 'symlog', got {scale!r}")
    ax = current_axes(ax, (5.5, 4.5))
    out: dict = {"rows": [], "columns": []}
    cs = np.concatenate([np.asarray(g.row_centers), np.asarray(g.col_centers)])
    rs = np.maximum(np.concatenate([np.asarray(g.row_radii), np.asarray(g.col_radii)]), 0.0)
    used = _gershgorin_scale(cs, rs) if scale == "auto" else scale
    extent = max(float(np.max(np.abs(cs) + rs)), 1e-300)
    out["points"] = []
    for fam in families:
        c = g.row_centers if fam == "rows" else g.col_centers
        r = g.row_radii if fam == "rows" else g.col_radii
        st = line_style(_FAMILY[fam])
        first_point = True
        for i, (ci, ri) in enumerate(zip(c, r, strict=True)):
            ci, ri = complex(ci), max(float(ri), 0.0)
            patch = Polygon(
                _disc(ci, ri),
                closed=True,
                fill=False,
                lw=1.4,
                edgecolor=st["color"],
                ls=st["ls"],
                label=f"{fam} discs" if i == 0 else None,
            )
            ax.add_patch(patch)
            out[fam].append(patch)
            if ri < (_POINT_DISC_LOG * max(abs(ci), 1e-300) if used == "symlog" else _POINT_DISC_LIN * extent):
                out["points"].append(
                    ax.plot(
                        ci.real,
                        ci.imag,
                        "o",
                        mfc="none",
                        mec=st["color"],
                        ms=11 + 4 * _FAMILY[fam],
                        mew=1.4,
                        ls="none",
                        clip_on=False,
                        zorder=4,
                        label=f"{fam} discs too small to see (as points)" if first_point else None,
                    )[0]
                )
                first_point = False
    ev = np.asarray(g.eigenvalues)
    out["eigenvalues"] = ax.plot(
        ev.real, ev.imag, "x", color="k", ms=7, mew=1.5, label="eigenvalues", clip_on=False, zorder=5
    )[0]
    out["axis"] = ax.axvline(0.0, color="0.45", lw=0.9, zorder=0)
    lo, hi = float(np.min(cs.real - rs)), float(np.max(cs.real + rs))
    span = max(hi - lo, 1e-12)
    hy = float(np.max(np.abs(cs.imag) + rs))
    if used == "linear":
        ax.set_xlim(min(lo, 0.0) - 0.05 * span, max(hi, 0.0) + 0.05 * span)
        ax.set_ylim(-(hy + 0.05 * span), hy + 0.05 * span)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("Re")
        ax.set_ylabel("Im")
    else:  # x: linear only well below the nearest centre; y: linear below a tenth of the largest radius
        lin_x = _decade_below(max(float(np.min(np.abs(cs))), 1e-12 * extent) / 100.0)
        lin_y = _decade_below(max(float(np.max(rs)), 1e-6 * extent) / 10.0)
        symlog(ax, "x", lin_x)
        symlog(ax, "y", lin_y)
        ax.set_xlim(min(lo, 0.0) * 1.3 - lin_x, max(hi, 0.0) * 1.3 + lin_x)
        hy = max(1.3 * hy, 10.0 * lin_y)
        ax.set_ylim(-hy, hy)
        ax.set_xlabel(f"Re (symmetric log, linear below {lin_x:.0e})")
        ax.set_ylabel(f"Im (symmetric log, linear below {lin_y:.0e})")
    ax.set_title("Gershgorin discs of c0 B beta0")
    if legend:
        ax.legend(loc="best")
    return plot_of({**out, "scale": used}, ax)


_FORMS = ("eq54", "eq55", "eq56", "eq57", "exact")


@styled
def poles_plot(
    result,
    ax: Axes | None = None,
    *,
    forms: tuple[str, ...] | None = None,
    symlog_axes: bool = True,
    legend: bool = True,
    **kwargs,
) -> Plot:
    """Exact closed-loop poles beside the roots of det P(s) of each approximation (Eq. 54-57 and the exact
    determinant).

    Parameters
    ----------
    result : Verdict
        A :class:`~mpadrc.linear.summary.Verdict`.
    ax : Axes, optional
        Default: pyplot's current axes.
    forms : tuple of str, optional
        Which det P forms to draw (default all).
    symlog_axes : bool
        Symmetric-log axes (default): the poles span from ``p`` to beyond ``omega0``.
    **kwargs
        Only ``symlog=``, the earlier name of ``symlog_axes``; anything else raises InputError.
    legend : bool
        Draw the legend.

    Returns
    -------
    Plot
        Artists ``"exact_loop"``, one per form name, ``"axis"``.
    """
    symlog_axes = kwargs.pop("symlog", symlog_axes)
    if kwargs:
        raise InputError(f"poles_plot: unknown arguments {sorted(kwargs)}")
    ax = current_axes(ax, (6.0, 4.8))
    out = {}
    ex = result.exact.poles
    out["exact_loop"] = ax.plot(
        ex.real, ex.imag, "*", color="k", ms=10, ls="none", label="exact loop (state space)", clip_on=False, zorder=4
    )[0]
    for k, (name, m) in enumerate(result.polynomials.items()):
        if forms is not None and name not in forms:
            continue
        idx = _FORMS.index(name) if name in _FORMS else k
        st = marker_style(idx)
        out[name] = ax.plot(
            m.roots.real,
            m.roots.imag,
            ms=7 - 0.6 * idx,
            mew=1.2,
            clip_on=False,
            zorder=3,
            label=f"det P roots, {name}",
            **st,
        )[0]
    out["axis"] = ax.axvline(0.0, color="0.45", lw=0.9, zorder=0)
    ax.margins(0.08)
    if symlog_axes:
        symlog(ax, "both", 1.0)
    ax.set_xlabel("Re (rad/s)")
    ax.set_ylabel("Im (rad/s)")
    ax.set_title("exact poles and the paper's approximations")
    if legend:
        ax.legend(loc="best")
    return plot_of(out, ax)


@styled
def eso_bode_plot(result, ax: tuple[Axes, Axes] | None = None) -> Plot:
    """Bode plot of H(j omega) and 1 - H(j omega) (Eq. 47-48) from an
    :class:`~mpadrc.linear.eso.ESOFrequencyResponse`.

    Parameters
    ----------
    result : ESOFrequencyResponse
    ax : (Axes, Axes), optional
        Magnitude and phase axes; default two on pyplot's current figure.

    Returns
    -------
    Plot
        Artists ``"H_mag"``, ``"E_mag"``, ``"H_phase"``, ``"E_phase"``, ``"omega0"``.
    """
    if ax is None:
        fig = current_figure(None, (6.4, 5.0))
        am = fig.add_subplot(2, 1, 1)
        ax = (am, fig.add_subplot(2, 1, 2, sharex=am))
    am, ap = ax
    w = result.omega
    s0, s1 = line_style(0), line_style(1)
    out = {
        "H_mag": am.loglog(w, np.abs(result.H), label="H (Eq. 48)", **s0)[0],
        "E_mag": am.loglog(w, np.abs(result.E), label="1 − H (Eq. 47)", **s1)[0],
        "H_phase": ap.semilogx(w, np.degrees(np.unwrap(np.angle(result.H))), label="H", **s0)[0],
        "E_phase": ap.semilogx(w, np.degrees(np.unwrap(np.angle(result.E))), label="1 − H", **s1)[0],
        "omega0": am.axvline(result.omega0, color="0.5", lw=0.8),
    }
    ap.axvline(result.omega0, color="0.5", lw=0.8)
    am.set_ylabel("magnitude")
    ap.set_ylabel("phase (deg)")
    ap.set_xlabel("ω (rad/s)")
    for a in (am, ap):
        a.grid(True, which="major")
    am.legend(loc="best")
    return plot_of(out, (am, ap))
