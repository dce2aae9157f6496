"""Figures of the frequency-domain analyses and of the nonlinear validation.

Inputs are results of :mod:`mpadrc.linear.frequency`,
:mod:`mpadrc.linear.margins` and :mod:`mpadrc.sim.validation`; each function
takes ``ax=``: one Axes for a one-panel figure, a pair ``(Axes, Axes)`` for a two-panel one (the panels are
named in each docstring); with ``ax=None`` it draws on pyplot's current figure (a new one when that already
holds axes).  Each returns a :class:`~mpadrc.plotting.base.Plot`; none calls ``show``.
"""

from __future__ import annotations

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.patches import Circle

from mpadrc.plants.units import effort_unit, effort_word
from mpadrc.plotting.base import Plot, current_axes, current_figure, plot_of
from mpadrc.plotting.style import OKABE_ITO, line_style, marker_style, styled

__all__ = [
    "sigma_plot",
    "frequency_map_plot",
    "error_map_plot",
    "margins_plot",
    "validation_plot",
    "step_validation_plot",
    "stability_validation_plot",
]


def _axes(ax: Axes | None) -> Axes:
    return current_axes(ax, (6.4, 4.8))


def _pair(ax, size: tuple[float, float], rows: int, cols: int, **kw) -> tuple[Axes, Axes]:
    """The two axes ``ax`` names, or two new ones (``rows x cols``) on pyplot's current figure of ``size``."""
    if ax is None:
        a, b = current_figure(None, size).subplots(rows, cols, **kw)
        return a, b
    a, b = ax
    return a, b


def _c(i: int) -> str:
    return OKABE_ITO[i % len(OKABE_ITO)]


@styled
def sigma_plot(maps, ax: Axes | None = None, *, all_sigma: bool = False, labels=None) -> Plot:
    """Largest (or, with ``all_sigma``, all) singular values of one or more :class:`FrequencyMap` ``maps`` over
    frequency (log-log), on ``ax`` (default: pyplot's current axes); ``labels`` name the maps in the legend
    (default: each map's ``label``)."""
    ax = _axes(ax)
    maps = [maps] if hasattr(maps, "sigma") else list(maps)
    lines = []
    for i, m in enumerate(maps):
        lab = labels[i] if labels is not None else m.label
        s = np.asarray(m.sigma)
        (ln,) = ax.loglog(m.omega, s[:, 0], label=lab, **line_style(i))
        lines.append(ln)
        if all_sigma:
            for j in range(1, s.shape[1]):
                lines.append(ax.loglog(m.omega, s[:, j], color=_c(i), lw=0.8, ls=":")[0])
    ax.set_xlabel("ω (rad/s)")
    ax.set_ylabel(f"singular values ({maps[0].units})" if maps and maps[0].units else "singular values")
    ax.grid(True, which="major")
    ax.legend(loc="best")
    return plot_of({"lines": lines}, ax)


@styled
def frequency_map_plot(fmap, ax: tuple[Axes, Axes] | None = None, *, entries=None) -> Plot:
    """Magnitude and phase of the entries ``(i, j)`` of a :class:`~mpadrc.linear.frequency.FrequencyMap`.

    Parameters
    ----------
    fmap : FrequencyMap
        Sampled transfer matrices of one channel (for instance
        ``loop_frequency_response(...)["error_from_reference"]``).
    ax : (Axes, Axes), optional
        Magnitude and phase axes; default two (stacked, shared ω) on pyplot's current figure.
    entries : sequence of (int, int), optional
        The entries drawn (default: the diagonal).

    Returns
    -------
    Plot
        Artists ``"magnitude"``, ``"phase"`` (one line per entry each) and ``"axes"``.
    """
    axm, axp = _pair(ax, (6.4, 5.6), 2, 1, sharex=True)
    H = np.asarray(fmap.response)
    n = H.shape[1]
    entries = [(i, i) for i in range(min(n, H.shape[2]))] if entries is None else entries
    mags, phs = [], []
    for k, (i, j) in enumerate(entries):
        h = H[:, i, j]
        mags.append(axm.loglog(fmap.omega, np.abs(h), label=f"[{i},{j}]", **line_style(k))[0])
        phs.append(axp.semilogx(fmap.omega, np.degrees(np.unwrap(np.angle(h))), **line_style(k))[0])
    axm.set_ylabel(f"|H| ({fmap.units})")
    axp.set_ylabel("phase (deg)")
    axp.set_xlabel("ω (rad/s)")
    axm.set_title(fmap.label, fontsize=9.5)
    axm.legend(loc="best")
    for a in (axm, axp):
        a.grid(True, which="major")
    return plot_of({"magnitude": mags, "phase": phs, "axes": (axm, axp)}, (axm, axp))


@styled
def error_map_plot(paper, ax: tuple[Axes, Axes] | None = None, *, exact_ss=None) -> Plot:
    """sigma_max of E/X* and E/G for the forms of the :class:`PaperErrorMaps` ``paper`` (exact vs Eq. 54 /
    Eq. 60), on the axes pair ``ax`` (reference, disturbance; default two side by side on pyplot's current
    figure).

    ``exact_ss``: optionally a :class:`LoopFrequencyResponse` of the same loop,
    drawn as markers (the state-space route to the exact map).
    """
    ax1, ax2 = _pair(ax, (10, 4.2), 1, 2)
    styles = {"exact": dict(color="k", lw=2.2), "eq54": line_style(1), "eq60": line_style(2)}
    out: dict = {"reference": [], "disturbance": []}
    for panel, key in ((ax1, "reference"), (ax2, "disturbance")):
        for form, m in getattr(paper, key).items():
            out[key].append(panel.loglog(m.omega, m.sigma[:, 0], label=m.label, **styles.get(form, {}))[0])
        panel.set_xlabel("ω (rad/s)")
        panel.grid(True, which="major")
    if exact_ss is not None:
        for panel, ch in ((ax1, "error_from_reference"), (ax2, "error_from_disturbance")):
            m = exact_ss[ch]
            sl = slice(None, None, max(1, m.omega.size // 40))
            out.setdefault("state_space", []).append(
                panel.loglog(
                    m.omega[sl], m.sigma[sl, 0], "o", mfc="none", ms=5, color=_c(2), label="state space (exact)"
                )[0]
            )
    ax1.set_ylabel("σmax(E / X*)")
    ax2.set_ylabel("σmax(E / G)  (rad per rad/s²)")
    ax1.set_title("error from reference, Eq. (58)-(60)", fontsize=9.5)
    ax2.set_title("error from disturbance G", fontsize=9.5)
    ax1.legend(loc="best")
    return plot_of(out, (ax1, ax2))


@styled
def margins_plot(margins, ax: tuple[Axes, Axes] | None = None) -> Plot:
    """Disk margin vs frequency (multiloop mu-based, unstructured, per loop) and the loops' Nyquist near -1,
    of the :class:`ActuatorMargins` ``margins``, on the axes pair ``ax`` (disk margins, Nyquist; default two
    side by side on pyplot's current figure)."""
    ax1, ax2 = _pair(ax, (10, 4.4), 1, 2)
    ml = margins.multiloop
    out: dict = {}
    out["multiloop"] = ax1.loglog(
        ml.omega, 1.0 / ml.mu, "k-", lw=2, label=f"multiloop (alpha={ml.structured.alpha:.3g})"
    )[0]
    out["unstructured"] = ax1.loglog(ml.omega, 1.0 / ml.sigma, "k:", label=f"full block ({ml.unstructured.alpha:.3g})")[
        0
    ]
    out["loops"] = []
    out["nyquist"] = []
    for i, lp in enumerate(margins.loops):
        S = 1.0 / (1.0 + lp.l) - 0.5
        out["loops"].append(
            ax1.loglog(
                lp.omega,
                1.0 / np.abs(S),
                **line_style(i),
                label=f"loop {i} alone (alpha={lp.disk.alpha:.3g}, "
                f"GM {lp.gain_margin_lower:.3g}..{lp.gain_margin_upper:.3g}, "
                f"PM {lp.phase_margin_deg:.3g} deg)",
            )[0]
        )
        out["nyquist"].append(ax2.plot(lp.l.real, lp.l.imag, **line_style(i))[0])
    ax1.set_xlabel("ω (rad/s)")
    ax1.set_ylabel("disk margin α(ω) = 1/|S − 1/2|")
    ax1.legend(loc="best", fontsize=7.5)
    ax1.grid(True, which="major")
    a = ml.structured.alpha
    # the multiloop symmetric disk, mapped to the Nyquist plane: l must avoid -1/f for f in D(alpha)
    if a < 2:
        lo, hi = -(2 + a) / (2 - a), -(2 - a) / (2 + a)
        c, r = 0.5 * (lo + hi), 0.5 * (hi - lo)
        out["disk"] = ax2.add_patch(Circle((c, 0.0), r, color=_c(1), alpha=0.2, label="exclusion disk (multiloop)"))
    out["critical"] = ax2.plot(-1.0, 0.0, "+", color=_c(1), ms=10, mew=1.5)[0]
    ax2.set_xlim(-3, 1)
    ax2.set_ylim(-2, 2)
    ax2.set_aspect("equal", adjustable="box")
    ax2.set_xlabel("Re l_i")
    ax2.set_ylabel("Im l_i")
    ax2.set_title(f"{margins.controller}: loops at the actuators", fontsize=9.5)
    ax2.grid(True)
    return plot_of(out, (ax1, ax2))


@styled
def validation_plot(result, ax: tuple[Axes, Axes] | None = None) -> Plot:
    """Simulated vs predicted amplitudes of the :class:`SinusoidValidation` ``result`` (error and effort, per
    axis, in the plant's units), on the axes pair ``ax`` (error, effort; default two side by side on pyplot's
    current figure)."""
    ax1, ax2 = _pair(ax, (10, 4.2), 1, 2)
    out: dict = {"error": [], "torque": []}
    f = result.frequencies_hz
    n = len(result.points[0].error_sim)
    names = tuple(getattr(result, "axis_names", ())) or tuple(f"axis {i}" for i in range(n))
    for panel, key in ((ax1, "error"), (ax2, "torque")):
        for i in range(n):
            sim = np.array([abs(getattr(pt, f"{key}_sim")[i]) for pt in result.points])
            lin = np.array([abs(getattr(pt, f"{key}_lin")[i]) for pt in result.points])
            out[key].append(panel.loglog(f, lin, label=f"{names[i]} linear (sampled)", **line_style(i))[0])
            out[key].append(panel.loglog(f, sim, ms=6, label=f"{names[i]} nonlinear sim", **marker_style(i))[0])
        panel.set_xlabel("drive frequency (Hz)")
        panel.grid(True, which="major")
    units = tuple(getattr(result, "axis_units", ()) or ("rad",) * n)
    efforts = tuple(effort_unit(u) for u in units)
    ax1.set_ylabel("|tracking error|" + (f" ({units[0]})" if len(set(units)) == 1 else " (each axis its unit)"))
    ax2.set_ylabel(
        f"|{effort_word(units)}|" + (f" ({efforts[0]})" if len(set(efforts)) == 1 else " (each axis its unit)")
    )
    ax1.set_title(
        f"max relative difference {result.max_rel_error:.2%} (tolerance {result.tolerance:.0%})", fontsize=9.5
    )
    ax1.legend(loc="best", fontsize=7.5, ncols=2)
    return plot_of(out, (ax1, ax2))


@styled
def _error_label(units) -> str:
    """The y label of ``max_i |e_i|``: with the axes' one unit, or said to mix them."""
    units = tuple(units or ())
    if len(set(units)) > 1:
        return "max_i |q_i - q*_i| (each axis in its unit)"
    return f"max_i |q_i - q*_i| ({units[0]})" if units else "max_i |q_i - q*_i|"


def step_validation_plot(result, ax: Axes | None = None, *, units=None) -> Plot:
    """``max |e(t)|`` of the :class:`StepValidation` ``result`` with the slowest exact pole's decay drawn
    through the fit window, on ``ax`` (default: pyplot's current axes); ``units``: the plant's axis units for
    the y label (default none)."""
    ax = _axes(ax)
    out: dict[str, Artist] = {
        "error": ax.semilogy(result.t, result.error_norm, label="nonlinear sim max|e|", **line_style(0))[0]
    }
    t0, t1 = result.fit_window
    sel = (result.t >= t0) & (result.t <= t1)
    if np.any(sel):
        tt = result.t[sel]
        e0 = float(np.max(result.error_norm[sel][: max(1, sel.sum() // 10)]))
        out["pole"] = ax.semilogy(
            tt,
            e0 * np.exp(-result.decay_continuous * (tt - tt[0])),
            "k--",
            label=f"exp(-{result.decay_continuous:.4g} t) (slowest exact pole)",
        )[0]
    out["window"] = ax.axvspan(t0, t1, color="0.9")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(_error_label(units))
    ax.set_title(
        f"step: fitted decay {result.decay_sim:.4g} vs pole {result.decay_continuous:.4g} rad/s "
        f"({result.rel_error:.2%})",
        fontsize=9,
    )
    ax.legend(loc="best", fontsize=7.5)
    return plot_of(out, ax)


@styled
def stability_validation_plot(result, ax: Axes | None = None, *, units=None) -> Plot:
    """The two runs of the :class:`StabilityValidation` ``result`` (just inside / outside the window edge), on
    ``ax`` (default: pyplot's current axes); ``units``: the plant's axis units for the y label (default none)."""
    ax = _axes(ax)
    out = {
        "stable": ax.semilogy(
            result.t[0],
            result.error_norm[0],
            **line_style(0),
            label=f"k = {result.k_stable:.4g} (predicted stable, rho={result.spectral_radius[0]:.6f})",
        )[0],
        "unstable": ax.semilogy(
            result.t[1],
            result.error_norm[1],
            **line_style(1),
            label=f"k = {result.k_unstable:.4g} (predicted unstable, rho={result.spectral_radius[1]:.6f})",
        )[0],
    }
    ax.set_xlabel("t (s)")
    ax.set_ylabel(_error_label(units))
    ax.set_title(f"either side of the sampled window edge k = {result.k_edge:.5g} rad/s", fontsize=9)
    ax.legend(loc="best", fontsize=7.5)
    return plot_of(out, ax)
