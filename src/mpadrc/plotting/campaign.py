"""Figures of robustness campaigns (:mod:`mpadrc.campaign`): metric distributions and stability regions.

``distributions_plot`` and ``campaign_stability_plot`` take a :class:`~mpadrc.campaign.CampaignResult`, draw
on pyplot's current figure when not given where (a new one when it holds axes) and return a
:class:`~mpadrc.plotting.base.Plot` (its ``figure`` is the Figure).  ``campaign_stability_plot`` takes ``ax=``;
``distributions_plot`` takes ``fig=`` (its docstring says why).  None calls ``plt.show()``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from mpadrc.errors import InputError
from mpadrc.plants.units import effort_unit
from mpadrc.plotting.base import Plot, current_figure, plot_of
from mpadrc.plotting.style import OKABE_ITO, styled

__all__ = [
    "distributions_plot",
    "campaign_stability_plot",
    "distributions_size",
    "save_campaign_figures",
    "default_metrics",
]

#: The unit of each metric in terms of its axis's unit ``u`` and effort unit ``e`` (:mod:`mpadrc.plants.units`).
_UNITS = {
    "rms_error": "{u}",
    "max_abs_error": "{u}",
    "max_abs_torque": "{e}",
    "control_noise": "{e}",
    "total_variation_per_s": "{e}/s",
    "saturation_fraction": "",
}


def default_metrics(axes: tuple[str, ...]) -> tuple[str, ...]:
    """The metrics :func:`distributions_plot` draws by default for a plant with axes ``axes``: the RMS error of
    every axis and the control noise of the second (of the only one for one axis)."""
    from mpadrc.campaign.records import metric_column

    return (
        *(metric_column("rms_error", a) for a in axes),
        metric_column("control_noise", axes[min(1, len(axes) - 1)]),
    )


def _unit(metric: str, units: Mapping[str, str] | None) -> str:
    """The unit of the metric column ``metric`` (``METRIC.AXIS``) given the axes' units (empty when they are not
    given: a campaign read back from its folder does not know its plant's units)."""
    base, _, axis = metric.partition(".")
    pattern = _UNITS.get(base, "")
    if "{" not in pattern:
        return pattern
    if not units or axis not in units:
        return ""
    return pattern.format(u=units[axis], e=effort_unit(units[axis]))


def distributions_size(result: Any, metrics: tuple[str, ...] | None = None) -> tuple[float, float]:
    """The figure size (inches) :func:`distributions_plot` uses for ``result`` (and its ``metrics``)."""
    n = len(result.summary.groups)
    k = len(metrics) if metrics is not None else len(default_metrics(_axes_of(result)))
    return min(10.0, max(6.0, 1.2 * n + 3)), 2.4 * k + 0.6


def _axes_of(result: Any) -> tuple[str, ...]:
    from mpadrc.campaign.records import axes_of

    return tuple(axes_of(result.records))


@styled
def distributions_plot(
    result: Any,
    metrics: tuple[str, ...] | None = None,
    fig: Figure | None = None,
    *,
    units: Mapping[str, str] | None = None,
) -> Plot:
    """Box plots of each metric per configuration, over the runs that ran to the end.

    Diverged and failed runs are not drawn; their count is written under
    each box (``div k``), so they are never hidden.

    Parameters
    ----------
    result : CampaignResult
    metrics : tuple of str, optional
        Metric columns (:func:`mpadrc.campaign.records.metric_columns` of the plant's axes: ``METRIC.AXIS``);
        default :func:`default_metrics`, the RMS error of every axis and the control noise of the second.
    fig : Figure, optional
        Default: pyplot's current figure (a new one when it already holds axes), sized by
        :func:`distributions_size`.  A figure, not axes: the number of panels follows ``metrics`` and the plant's
        axes (one row per metric, known only once they are resolved here), and the campaign's title is the
        figure's suptitle.
    units : mapping of str to str, optional
        The unit of each axis by name (``{"x": "m", "psi": "rad"}``, :func:`mpadrc.plants.units.plant_units`):
        the panels' labels give each metric its unit (the effort's from the axis's).  Default none: the labels
        carry no unit.

    Returns
    -------
    Plot
        Artists ``"boxes"`` (one boxplot dict per metric).
    """
    from mpadrc.campaign.records import axes_of, metric_columns

    axes = axes_of(result.records)
    if metrics is None:
        metrics = default_metrics(axes)
    valid = metric_columns(axes)
    for m in metrics:
        if m not in valid:
            raise InputError(f"unknown metric {m!r}; valid: {', '.join(valid)}")
    groups = list(result.summary.groups.values())
    fig = current_figure(fig, distributions_size(result, metrics))
    axs = fig.subplots(len(metrics), 1, squeeze=False)[:, 0]
    boxes = []
    by_group: dict[str, list[Any]] = {g.configuration: [] for g in groups}
    for r in result.records:
        by_group[r.configuration].append(r)
    labels = [g.configuration.replace(" ", "\n") for g in groups]
    for ax, metric in zip(axs, metrics, strict=True):
        data = []
        for g in groups:
            vals = [r.metric(metric) for r in by_group[g.configuration] if r.status in ("ok", "ill-conditioned")]
            data.append([v for v in vals if math.isfinite(v)])
        pos = np.arange(1, len(groups) + 1)
        nonempty = [i for i, d in enumerate(data) if d]
        if nonempty:
            boxes.append(
                ax.boxplot(
                    [data[i] for i in nonempty],
                    positions=pos[nonempty],
                    widths=0.6,
                    showfliers=True,
                    medianprops={"color": OKABE_ITO[1], "lw": 1.8},
                )
            )
        for i, g in enumerate(groups):
            if g.n_diverged or g.n_error:
                ax.annotate(
                    f"div {g.n_diverged}" + (f", err {g.n_error}" if g.n_error else ""),
                    (pos[i], 0.0),
                    xycoords=("data", "axes fraction"),
                    xytext=(0, 2),
                    textcoords="offset points",
                    ha="center",
                    va="bottom",
                    fontsize=8,
                    color=OKABE_ITO[1],
                )
        ax.set_xticks(pos, labels if ax is axs[-1] else [""] * len(groups))
        unit = _unit(metric, units)
        ax.set_ylabel(f"{metric}" + (f" [{unit}]" if unit else ""), fontsize=9)
        ax.set_xlim(0.4, len(groups) + 0.6)
        ax.grid(True, axis="y")
    fig.suptitle(f"campaign {result.name}: {len(result.records)} of {result.runs_total} runs")
    return plot_of({"boxes": boxes}, tuple(axs))


def _fmt(v: Any) -> str:
    if isinstance(v, tuple):
        return "[" + ",".join(f"{x:g}" for x in v) + "]"
    return f"{v:g}"


def _stability_grid(result: Any, controller: str | None, x: str | None, y: str | None) -> dict[str, Any]:
    """The cells of :func:`campaign_stability_plot`: the entry, the two grid keys, their values, the fractions
    stable and diverged per cell, the run counts and the figure size fitted to the grid."""
    groups = [g for g in result.summary.groups.values() if g.gains]
    entries = list(dict.fromkeys(g.controller for g in groups))
    if not entries:
        raise InputError("the campaign has no gain grid")
    controller = entries[0] if controller is None else controller
    if controller not in entries:
        raise InputError(f"controller {controller!r} has no gain grid; valid: {', '.join(entries)}")
    mine = [r for r in result.records if r.controller == controller]
    keys = list(dict.fromkeys(k for r in mine for k, _ in r.gains))
    x = keys[0] if x is None else x
    if y is None:
        y = next((k for k in keys if k != x), None)
    for name, key in (("x", x), ("y", y)):
        if key is not None and key not in keys:
            raise InputError(f"{name}: {key!r} is not a grid key of {controller!r}; valid: {', '.join(keys)}")
    xs = list(dict.fromkeys(dict(r.gains)[x] for r in mine))
    ys = list(dict.fromkeys(dict(r.gains)[y] for r in mine)) if y is not None else [None]
    stable = np.zeros((len(ys), len(xs)))
    diverged = np.zeros((len(ys), len(xs)))
    count = np.zeros((len(ys), len(xs)))
    for r in mine:
        g = dict(r.gains)
        i, j = ys.index(g[y]) if y is not None else 0, xs.index(g[x])
        count[i, j] += 1
        stable[i, j] += r.linear_stable is True
        diverged[i, j] += r.status == "diverged"
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(count > 0, stable / count, np.nan)
        fdiv = np.where(count > 0, diverged / count, np.nan)
    size = (min(10.0, 1.1 * len(xs) + 3.0), 0.8 * len(ys) + 2.2)
    return {
        "controller": controller,
        "x": x,
        "y": y,
        "xs": xs,
        "ys": ys,
        "frac": frac,
        "fdiv": fdiv,
        "count": count,
        "size": size,
    }


@styled
def campaign_stability_plot(
    result: Any, controller: str | None = None, x: str | None = None, y: str | None = None, ax: Axes | None = None
) -> Plot:
    """Fraction of samples whose exact linear loop is stable, over a controller's gain grid.

    Each cell is one grid point, coloured by the fraction linearly stable
    (cividis, 0 dark blue to 1 yellow: colour-blind and greyscale safe) and labelled ``stable% / diverged%`` of the
    nonlinear runs.  One grid key gives a single row.

    Parameters
    ----------
    result : CampaignResult
    controller : str, optional
        A controller entry with a grid (default the first one).
    x, y : str, optional
        Grid keys for the columns and rows (default the first two); other keys
        are pooled.
    ax : Axes, optional
        Default: new axes on pyplot's current figure (a new figure when it already holds axes), sized to the
        grid.  The colorbar takes its room from ``ax``.

    Returns
    -------
    Plot
        Artists ``"image"`` and ``"colorbar"``.
    """
    cells = _stability_grid(result, controller, x, y)
    controller, x, y = cells["controller"], cells["x"], cells["y"]
    xs, ys, frac, fdiv, count = cells["xs"], cells["ys"], cells["frac"], cells["fdiv"], cells["count"]
    if ax is None:
        ax = current_figure(None, cells["size"]).subplots()
    fig = ax.figure
    im = ax.imshow(frac, origin="lower", cmap="cividis", vmin=0.0, vmax=1.0, aspect="auto")
    for i in range(len(ys)):
        for j in range(len(xs)):
            if count[i, j]:
                ax.text(
                    j,
                    i,
                    f"{100 * frac[i, j]:.0f}% / {100 * fdiv[i, j]:.0f}%",
                    ha="center",
                    va="center",
                    fontsize=8,
                    color="w" if frac[i, j] < 0.5 else "k",
                )
    ax.set_xticks(range(len(xs)), [_fmt(v) for v in xs])
    ax.set_xlabel(x)
    if y is not None:
        ax.set_yticks(range(len(ys)), [_fmt(v) for v in ys])
        ax.set_ylabel(y)
    else:
        ax.set_yticks([])
    cb = fig.colorbar(im, ax=ax, label="fraction linearly stable")
    ax.set_title(
        f"{controller}: exact linear stability\n(cell: linearly stable % / nonlinear runs diverged %)", fontsize=9.5
    )
    return plot_of({"image": im, "colorbar": cb}, ax)


def save_campaign_figures(
    result: Any, folder: str | Path, fmt: str = "png", *, units: Mapping[str, str] | None = None
) -> tuple[Path, ...]:
    """Write the figures of the campaign ``result`` into ``folder``: ``distributions.FMT`` and one
    ``stability-ENTRY.FMT`` per controller with a grid (``fmt``: a matplotlib format, ``"png"``, ``"svg"``...;
    ``units``: the axes' units, as :func:`distributions_plot` takes them); return the paths written."""
    folder = Path(folder)
    out = []
    if result.records:
        fig = Figure(figsize=distributions_size(result), layout="constrained")
        distributions_plot(result, fig=fig, units=units)
        path = folder / f"distributions.{fmt}"
        fig.savefig(path, dpi=110)
        out.append(path)
    for entry in dict.fromkeys(g.controller for g in result.summary.groups.values() if g.gains):
        fig = Figure(figsize=_stability_grid(result, entry, None, None)["size"], layout="constrained")
        campaign_stability_plot(result, controller=entry, ax=fig.add_subplot())
        path = folder / f"stability-{entry}.{fmt}"
        fig.savefig(path, dpi=110)
        out.append(path)
    return tuple(out)
