"""Figures of the study report (:mod:`mpadrc.report`), drawn from the numbers a section computed.

Each function takes the ``data`` mapping of a :class:`mpadrc.report.results.FigureData` (the numbers saved
beside the figure) and an optional :class:`~matplotlib.figure.Figure`, draws, and returns the figure; none
touches pyplot's global state (the report draws in worker processes).  :data:`FIGURES` maps a figure ``kind``
to its function.  Dense time series are drawn ``rasterized`` so that the SVG files stay small (axes and text
stay vector).  Every figure is at most :data:`~mpadrc.plotting.style.MAX_WIDTH_IN` inches wide, so that it is
shown at its natural size in the report and its 9 pt tick labels stay legible; panels of several tunings go in
a two-column grid with one shared legend.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

from mpadrc.errors import InputError
from mpadrc.plants.units import angle_unit, effort_unit, effort_word
from mpadrc.plotting.base import label_crossings, symlog
from mpadrc.plotting.linear import eso_bode_plot as _eso_bode
from mpadrc.plotting.linear import gershgorin_plot as _gershgorin
from mpadrc.plotting.linear import poles_plot as _poles
from mpadrc.plotting.style import MAX_WIDTH_IN, OKABE_ITO, line_style, styled

__all__ = [
    "FIGURES",
    "draw",
    "appendix_difference",
    "eso_bode_figure",
    "gershgorin_panels",
    "poles_panels",
    "stability_window",
    "sampled_radius",
    "approx_vs_exact",
    "sim_run",
    "sim_compare",
    "stability_maps",
    "gain_locus_panels",
    "error_maps",
    "sigma_maps",
]


def _fig(fig: Figure | None, size: tuple[float, float]) -> Figure:
    w, h = size
    if w > MAX_WIDTH_IN:  # keep the aspect, shown at natural size
        w, h = MAX_WIDTH_IN, h * MAX_WIDTH_IN / w
    return fig if fig is not None else Figure(figsize=(w, h), layout="constrained")


#: unstable (0) / stable (1): two Okabe-Ito colours apart in lightness (readable in greyscale and by colour-blind
#: readers, unlike red/green)
_STABLE_CMAP = ListedColormap([OKABE_ITO[1], OKABE_ITO[5]])


def _grid(fig: Figure | None, n: int, panel: tuple[float, float] = (5.0, 4.2)) -> tuple[Figure, list[Any]]:
    """``n`` panels in a grid of at most two columns (a figure of at most 10 in), in reading order."""
    ncols = 1 if n == 1 else 2
    nrows = -(-n // ncols)
    fig = _fig(fig, (panel[0] * ncols, panel[1] * nrows))
    axs = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    for ax in axs[n:]:
        ax.set_visible(False)
    return fig, list(axs[:n])


def _shared_legend(fig: Figure, ax: Any, ncols: int = 3) -> None:
    """One legend for the whole figure, below the panels, from the handles of ``ax``."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncols=ncols)


def appendix_difference(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Relative size of Appendix A's m11, m22 extras and of the B difference over (alpha, beta) (Appendix A)."""
    fig = _fig(fig, (12, 3.6))
    axs = fig.subplots(1, 3)
    a, b = np.degrees(data["alpha"]), np.degrees(data["beta"])
    for ax, key, title in zip(
        axs, ("rel_m11", "rel_m22", "rel_B"), ("|dm11| / m11", "|dm22| / m22", "||dB||_2 / ||B||_2"), strict=True
    ):
        im = ax.pcolormesh(b, a, np.asarray(data[key]), shading="nearest", cmap="viridis", rasterized=True)
        fig.colorbar(im, ax=ax)
        ax.set_title(title)
        ax.set_xlabel("beta (deg)")
    axs[0].set_ylabel("alpha (deg)")
    fig.suptitle(f"Appendix A minus derived model, {data['set']}")
    return fig


def eso_bode_figure(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """H(j omega) and 1 - H (Eq. 47-48) via :func:`mpadrc.plotting.eso_bode_plot`."""
    fig = _fig(fig, (7, 5))
    am = fig.add_subplot(2, 1, 1)
    ap = fig.add_subplot(2, 1, 2, sharex=am)
    _eso_bode(data["result"], (am, ap))
    am.set_title(f"ESO, omega0 = {data['result'].omega0:g} rad/s")
    return fig


def gershgorin_panels(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """One :func:`mpadrc.plotting.gershgorin_plot` panel per tuning (symmetric-log where the discs differ in
    size by orders of magnitude), one legend."""
    res = data["results"]
    fig, axs = _grid(fig, len(res), (5.0, 4.4))
    for ax, (name, g) in zip(axs, res.items(), strict=True):
        _gershgorin(g, ax, legend=False)
        ax.set_title(f"{name}: β0 = {data['labels'][name]}", fontsize=9)
    _shared_legend(fig, axs[0])
    return fig


def poles_panels(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """One :func:`mpadrc.plotting.poles_plot` panel per tuning, one legend."""
    res = data["verdicts"]
    fig, axs = _grid(fig, len(res), (5.0, 4.2))
    for ax, (name, v) in zip(axs, res.items(), strict=True):
        _poles(v, ax, legend=False)
        ax.set_title(f"{name}: β0 = {data['labels'][name]}", fontsize=9)
    _shared_legend(fig, axs[0])
    return fig


def _slog(ax, axis: str = "y", linthresh: float = 1.0) -> None:
    symlog(ax, axis, linthresh)


def stability_window(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Rightmost exact pole against scalar beta0 (:class:`~mpadrc.linear.window.StabilityWindow`), one line per hold
    point (``data["axis"]``, ``data["unit"]``: the hold axis's name and unit; default q and no unit)."""
    fig = _fig(fig, (7.5, 4.5))
    ax = fig.add_subplot()
    axis, unit = data.get("axis", "q"), data.get("unit", "")  # the hold axis and its unit
    for k, (bdeg, w) in enumerate(data["windows"].items()):
        ax.plot(w.grid, w.max_real_part, label=f"{axis} = {bdeg:.4g} {unit}", **line_style(k))
    first = next(iter(data["windows"].values()))
    for i, (lo, hi) in enumerate(first.intervals):
        ax.axvspan(lo, hi, color=OKABE_ITO[2], alpha=0.15, label=f"stable (first {axis})" if i == 0 else None)
    for name, b0 in data["marks"].items():
        arr = np.asarray(b0, dtype=float)
        marks = np.diag(arr) if arr.ndim == 2 else np.atleast_1d(arr)  # a full matrix: its diagonal on this axis
        scalar = bool(np.all(marks == marks[0])) and (arr.ndim < 2 or np.count_nonzero(arr - np.diag(marks)) == 0)
        for v in marks:
            ax.axvline(float(v), color="k" if scalar else "0.55", ls=":", lw=0.8)
        # a design that is not a scalar beta0 has no point on this axis: its entries are marked, labelled so
        tag = f" {name}" if scalar else f" {name} (entries of its beta0, not a scalar)"
        ax.text(float(np.max(marks)), 0.0, tag, rotation=90, va="bottom", fontsize=8)
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_xscale("log")
    _slog(ax)
    ax.set_xlabel("scalar β0")
    ax.set_ylabel("max Re of the exact loop's poles (rad/s)")
    ax.legend(loc="best")
    return fig


def sampled_radius(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Spectral radius of the sampled loop against Ts (:class:`~mpadrc.linear.sampled.SampledLimit`)."""
    fig = _fig(fig, (7.5, 4.5))
    ax = fig.add_subplot()
    for k, (name, lim) in enumerate(data["limits"].items()):
        ax.loglog(lim.grid, lim.radius, label=name, **line_style(k))
    ax.axhline(1.0, color="0.4", lw=0.8)
    ax.axvline(float(data["Ts"]), color="k", ls=":", lw=0.8, label="scenario Ts")
    ax.set_xlabel("Ts (s)")
    ax.set_ylabel("spectral radius")
    ax.legend(loc="best")
    return fig


def approx_vs_exact(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Rightmost root of each form of det P(s) (Eq. 54-57, exact) and of the state-space loop against beta0."""
    fig = _fig(fig, (7.5, 4.5))
    ax = fig.add_subplot()
    for k, (name, mr) in enumerate(data["max_real_part"].items()):
        st = {"color": "k", "ls": "-", "lw": 2.4} if name == "state space" else {**line_style(k), "lw": 1.3}
        ax.plot(data["beta0"], mr, label=name, **st)
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_xscale("log")
    _slog(ax)
    ax.set_xlabel("scalar β0")
    ax.set_ylabel("max Re (rad/s)")
    ax.legend(loc="best")
    return fig


def _axes(run) -> tuple[str, ...]:
    """The run's axis names (q1, q2, ... for runs that do not carry them)."""
    names = tuple(getattr(run, "axis_names", ()) or ())
    return names if len(names) == run.q_lo.shape[1] else tuple(f"q{i + 1}" for i in range(run.q_lo.shape[1]))


def _run_units(run, n: int) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The run's axis units and effort units (``rad`` and ``N m`` on each axis of a run that names none)."""
    units = tuple(getattr(run, "axis_units", None) or ("rad",) * n)
    return units, tuple(effort_unit(u) for u in units)


def _shared(label: str, units: tuple[str, ...]) -> str:
    """``label (unit)`` when every axis has one unit, else ``label`` (each panel's title names its own)."""
    return f"{label} ({units[0]})" if len(set(units)) == 1 else label


def sim_run(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Angles against references, tracking errors and torques of one run (3 x 3; counterparts of Figs. 11-26)."""
    run = data["run"]
    names = _axes(run)
    fig = _fig(fig, (10 * len(names) / 3 if len(names) > 3 else 10, 6.5))
    axs = fig.subplots(3, len(names), sharex=True, squeeze=False)
    units, efforts = _run_units(run, len(names))
    mixed = len(set(units)) > 1
    for i, name in enumerate(names):
        c0, c1 = OKABE_ITO[0], OKABE_ITO[1]
        axs[0, i].fill_between(run.t, run.q_lo[:, i], run.q_hi[:, i], color=c0, lw=0.8, label=name, rasterized=True)
        axs[0, i].plot(run.t, run.q_ref[:, i], "--", color=c1, lw=1.0, label=f"{name}*", rasterized=True)
        axs[0, i].set_title(f"{name} ({units[i]}; {efforts[i]})" if mixed else name)
        axs[0, i].legend(loc="upper right")
        axs[1, i].fill_between(run.t, run.error_lo[:, i], run.error_hi[:, i], color=c0, lw=0.8, rasterized=True)
        axs[2, i].fill_between(run.t, run.tau_lo[:, i], run.tau_hi[:, i], color=c0, lw=0.8, rasterized=True)
        axs[2, i].set_xlabel("t (s)")
    axs[0, 0].set_ylabel(_shared("angle" if all(angle_unit(u) for u in units) else "position", units))
    axs[1, 0].set_ylabel(_shared("error", units))
    axs[2, 0].set_ylabel(_shared(effort_word(units), efforts))
    s = run.summary
    title = f"{run.scenario}: {run.label}  (saturated {100 * s['saturation_fraction']:.1f} % of periods)"
    if s["diverged"]:
        title += f"  DIVERGED at t = {s['divergence_time']:.4g} s"
    fig.suptitle(title)
    return fig


def sim_compare(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Errors or torques of several runs overlaid, one panel per axis (symmetric-log for errors)."""
    first = next(iter(data["runs"].values()))
    names = _axes(first)
    units, efforts = _run_units(first, len(names))
    fig = _fig(fig, (10, 4.2))
    axs = fig.subplots(1, len(names), sharex=True, squeeze=False)[0]
    sig = data["signal"]
    for k, (name, run) in enumerate(data["runs"].items()):
        lo, hi = (run.error_lo, run.error_hi) if sig == "error" else (run.tau_lo, run.tau_hi)
        st = line_style(k)
        for i in range(len(names)):
            axs[i].fill_between(
                run.t,
                lo[:, i],
                hi[:, i],
                facecolor=st["color"],
                edgecolor=st["color"],
                linestyle=st["ls"],
                alpha=0.45,
                lw=0.8,
                label=name,
                rasterized=True,
            )
    shown = units if sig == "error" else efforts
    for i, name in enumerate(names):
        axs[i].set_title(f"{name} ({shown[i]})" if len(set(shown)) > 1 else name)
        axs[i].set_xlabel("t (s)")
        if sig == "error":
            _slog(axs[i], "y", 1e-4)
    axs[0].set_ylabel(_shared("error", units) if sig == "error" else _shared(effort_word(units), efforts))
    handles, labels = axs[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 4))
    return fig


def stability_maps(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Sign of the exact loop's rightmost pole over (b, omega0) and (b, p)
    (:class:`~mpadrc.linear.maps.StabilityMap`), Theorem 1's region hatched, tunings marked (stable sky blue,
    unstable vermillion)."""
    maps = data["maps"]
    fig, axs = _grid(fig, len(maps), (5.0, 4.4))
    for ax, (par, sm) in zip(axs, maps.items(), strict=True):
        mr = np.asarray(sm.max_real_part)
        ax.pcolormesh(
            sm.b,
            sm.values,
            np.where(mr < 0, 1.0, 0.0),
            shading="nearest",
            cmap=_STABLE_CMAP,
            vmin=0.0,
            vmax=1.0,
            rasterized=True,
        )
        ax.contourf(
            sm.b,
            sm.values,
            np.asarray(sm.theorem_holds, dtype=float),
            levels=[0.5, 1.5],
            colors="none",
            hatches=["///"],
        )
        ax.contour(sm.b, sm.values, np.asarray(sm.theorem_holds, dtype=float), levels=[0.5], colors="k", linewidths=0.8)
        for k, (name, (b, w0, p)) in enumerate(data["marks"].items()):
            y = w0 if par == "omega0" else p
            ax.plot(
                [b],
                [y],
                marker="os^Dv"[k % 5],
                color="k",
                mfc="w",
                ms=7,
                ls="none",
                label=name,
                clip_on=False,
                zorder=5,
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("b (β0 = b I)")
        ax.set_ylabel(("ω0" if par == "omega0" else par) + " (rad/s)")
        ax.set_title(f"{'p' if par == 'omega0' else 'ω0'} = {sm.fixed:g}", fontsize=9.5)
        ax.legend(loc="lower left")
    fig.suptitle("sky blue: exact loop stable, vermillion: unstable; hatched: Theorem 1 holds", fontsize=10)
    return fig


def gain_locus_panels(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Figure kind ``"root_locus"``: the tracked branches of a :class:`~mpadrc.linear.rootlocus.RootLocus`
    (:func:`mpadrc.linear.gain_locus`) on symmetric-log axes."""
    rl = data["locus"]
    fig = _fig(fig, (8.0, 5.8))
    ax = fig.add_subplot()
    br = np.asarray(rl.branches)
    c = np.log10(np.asarray(rl.values))
    for j in range(br.shape[1]):
        sc = ax.scatter(br[:, j].real, br[:, j].imag, c=c, s=3, cmap="viridis", rasterized=True)
    fig.colorbar(sc, ax=ax, label=f"log10 {rl.parameter}")
    for cr in rl.crossings:
        ax.plot(
            [0.0, 0.0],
            [cr.omega, -cr.omega],
            "D",
            color=OKABE_ITO[1] if cr.direction > 0 else OKABE_ITO[2],
            ms=6,
            ls="none",
            clip_on=False,
            zorder=5,
        )
    ax.axvline(0.0, color="0.4", lw=0.8)
    ax.margins(0.05)
    _slog(ax, "both")
    label_crossings(ax, rl.crossings, rl.parameter)
    ax.set_xlabel("Re (rad/s)")
    ax.set_ylabel("Im (rad/s)")
    ax.set_title("crossings: vermillion into the RHP, green into the LHP", fontsize=9)
    return fig


def error_maps(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Largest singular value of E/X* (Eq. 58-60) per form, one panel per tuning (``label``, ``omega``, ``sigma``
    of each :class:`~mpadrc.linear.frequency.FrequencyMap`)."""
    maps = data["maps"]
    fig, axs = _grid(fig, len(maps), (5.0, 3.8))
    for ax, (name, forms) in zip(axs, maps.items(), strict=True):
        for k, (form, fm) in enumerate(forms.items()):
            st = {"color": "k", "ls": "-", "lw": 2.4} if form == "exact" else {**line_style(k), "lw": 1.4}
            ax.loglog(fm["omega"], np.asarray(fm["sigma"])[:, 0], label=fm["label"], **st)
        ax.set_title(name, fontsize=9.5)
        ax.set_xlabel("ω (rad/s)")
        ax.set_ylabel("σmax(E/X*)")
        ax.grid(True, which="major")
    _shared_legend(fig, axs[0], ncols=2)
    return fig


def sigma_maps(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Largest and smallest singular values of one channel per controller (dashed where the loop is unstable);
    ``data`` may name its own ``title`` and ``ylabel`` and a ``nyquist`` frequency to mark (dotted)."""
    fig = _fig(fig, (8, 4.8))
    ax = fig.add_subplot()
    for k, (name, fm) in enumerate(data["maps"].items()):
        ls = "-" if data["stable"][name] else "--"
        sig = np.asarray(fm["sigma"])
        c = OKABE_ITO[k % len(OKABE_ITO)]
        ax.loglog(
            fm["omega"], sig[:, 0], ls=ls, color=c, lw=1.8, label=name + ("" if data["stable"][name] else " (unstable)")
        )
        ax.loglog(fm["omega"], sig[:, -1], ls=ls, color=c, lw=0.8, alpha=0.7)
    if data.get("nyquist"):
        ax.axvline(float(data["nyquist"]), color="k", lw=0.8, ls=":")
    ax.set_xlabel("ω (rad/s)")
    ax.set_ylabel(data.get("ylabel", "singular values (N m/rad)"))
    ax.set_title(data.get("title", "noise to torque: σmax (thick), σmin (thin); dashed: unstable loop"), fontsize=9.5)
    ax.grid(True, which="major")
    ax.legend(loc="best")
    return fig


#: Figure kind (``FigureData.kind``) -> drawing function.
FIGURES: dict[str, Callable[..., Figure]] = {
    "appendix_difference": appendix_difference,
    "eso_bode": eso_bode_figure,
    "gershgorin_panels": gershgorin_panels,
    "poles_panels": poles_panels,
    "stability_window": stability_window,
    "sampled_radius": sampled_radius,
    "approx_vs_exact": approx_vs_exact,
    "sim_run": sim_run,
    "sim_compare": sim_compare,
    "stability_maps": stability_maps,
    "root_locus": gain_locus_panels,
    "error_maps": error_maps,
    "sigma_maps": sigma_maps,
}


def draw(kind: str, data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Draw a figure of ``kind`` (a key of :data:`FIGURES`) in the shared style (:mod:`mpadrc.plotting.style`).

    Parameters
    ----------
    kind : str
        A key of :data:`FIGURES`.
    data : Mapping
        The numbers of the figure (``FigureData.data``).
    fig : Figure, optional
        Draw on this figure (default: a new :class:`~matplotlib.figure.Figure`, no pyplot).
    """
    if kind not in FIGURES:
        raise InputError(f"unknown figure kind {kind!r}; valid: {', '.join(FIGURES)}")
    return styled(FIGURES[kind])(data, fig)


def campaign_distributions(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """The campaign's metric distributions (delegates to :func:`mpadrc.plotting.campaign.distributions_plot`)."""
    from mpadrc.plotting.campaign import distributions_plot, distributions_size

    if fig is None:
        fig = Figure(figsize=distributions_size(data["result"]), layout="constrained")
    return distributions_plot(data["result"], fig=fig, units=data.get("units")).figure


FIGURES["campaign_distributions"] = campaign_distributions


def validation(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """The three validations of :mod:`mpadrc.sim.validation` side by side (delegates to
    :func:`mpadrc.plotting.frequency.validation_plot`, ``step_validation_plot``, ``stability_validation_plot``)."""
    from mpadrc.plotting.frequency import stability_validation_plot, step_validation_plot, validation_plot

    fig = _fig(fig, (10, 8.4))
    sub = fig.subfigures(2, 1)
    assert isinstance(sub, np.ndarray)  # 2 x 1 subfigures come as an array of them
    validation_plot(data["sinusoids"], ax=sub[0].subplots(1, 2))
    ax_step, ax_stab = sub[1].subplots(1, 2)
    units = tuple(getattr(data["sinusoids"], "axis_units", ()) or ()) or None  # the plant's, on the sinusoids
    step_validation_plot(data["step"], ax_step, units=units)
    stability_validation_plot(data["stability"], ax_stab, units=units)
    for ax in ax_step, ax_stab:
        for line in ax.get_lines():
            line.set_rasterized(True)
    return fig


FIGURES["validation"] = validation


def design_space(data: Mapping[str, Any], fig: Figure | None = None) -> Figure:
    """Figure kind ``"design_space"`` (report section: design against the sample time)."""
    from mpadrc.plotting.design_space import report_figure

    return report_figure(data, Figure(figsize=(10, 3.4)) if fig is None else fig)


FIGURES["design_space"] = design_space
