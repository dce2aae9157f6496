"""What every figure function shares: the :class:`Plot` it returns, where it draws when no ``ax`` is given,
symmetric-log axes with labels that do not overlap, and de-duplicated imaginary-axis crossing labels.

The convention (python-control's ``root_locus_plot``): ``<thing>_plot(result, ax=None, ...)`` draws on the
given axes, or on pyplot's current figure when ``ax`` is None (a new pyplot figure when the current one already
holds axes and the plot needs several), so ``plt.show()`` and Jupyter's inline backend display it; it returns a
:class:`Plot` holding the figure, its axes and the artists by name.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, overload

import numpy as np
from matplotlib.axes import Axes
from matplotlib.axis import Axis
from matplotlib.figure import Figure, SubFigure
from matplotlib.ticker import Locator, NullFormatter

__all__ = [
    "Plot",
    "current_axes",
    "current_figure",
    "symlog",
    "SparseSymLogLocator",
    "label_crossings",
    "group_crossings",
]


@dataclass(frozen=True, eq=False)
class Plot(Mapping):
    """A drawn figure: ``figure``, its ``axes`` (tuple) and ``artists`` by name.

    Reads as the mapping of its artists by name (``plot["branches"]``).
    """

    figure: Figure
    axes: tuple[Axes, ...]
    artists: Mapping[str, Any] = field(default_factory=dict)

    def __getitem__(self, key: str) -> Any:
        return self.artists[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.artists)

    def __len__(self) -> int:
        return len(self.artists)

    def __repr__(self) -> str:
        return f"Plot(figure={self.figure!r}, axes={len(self.axes)}, artists={list(self.artists)})"

    def savefig(self, *args: Any, **kwargs: Any) -> None:
        """``figure.savefig(*args, **kwargs)`` (the figure's own, not pyplot's)."""
        self.figure.savefig(*args, **kwargs)


def _root_figure(fig: Figure | SubFigure) -> Figure:
    while isinstance(fig, SubFigure):
        fig = fig.figure
    return fig


def plot_of(artists: Mapping[str, Any], axes: Sequence[Axes] | Axes) -> Plot:
    """A :class:`Plot` from the artists drawn on ``axes``."""
    axs = (axes,) if isinstance(axes, Axes) else tuple(axes)
    return Plot(_root_figure(axs[0].figure), axs, dict(artists))


def current_axes(ax: Axes | None, size: tuple[float, float] = (6.4, 4.8)) -> Axes:
    """``ax``, or pyplot's current axes (on a current figure of ``size`` when it is new and empty)."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    fig = plt.gcf()
    if fig.get_axes():
        return fig.gca()
    fig.set_size_inches(size)
    fig.set_layout_engine("constrained")
    return fig.add_subplot()


@overload
def current_figure(fig: SubFigure, size: tuple[float, float]) -> SubFigure: ...
@overload
def current_figure(fig: Figure | None, size: tuple[float, float]) -> Figure: ...
def current_figure(fig: Figure | SubFigure | None, size: tuple[float, float]) -> Figure | SubFigure:
    """``fig``, or pyplot's current figure when it is empty (resized to ``size``), else a new pyplot figure."""
    if fig is not None:
        return fig
    import matplotlib.pyplot as plt

    cur = plt.gcf()
    if not cur.get_axes():
        cur.set_size_inches(size)
        cur.set_layout_engine("constrained")
        return cur
    return plt.figure(figsize=size, layout="constrained")


class SparseSymLogLocator(Locator):
    """Major ticks of a symmetric-log axis at 0 and at every ``stride``-th decade on each side, the stride
    chosen from the axis' length so that tick labels never overlap (``minor=True``: the decades skipped)."""

    def __init__(self, linthresh: float = 1.0, *, minor: bool = False, label_in: float | None = None) -> None:
        self.linthresh = float(linthresh)
        self.minor = minor
        self.label_in = label_in

    def _length_in(self) -> float:
        axis = self.axis
        assert isinstance(axis, Axis)  # set_axis attached the locator to an Axes' axis before ticks are asked for
        ax = axis.axes
        fig = ax.figure
        dpi = getattr(_root_figure(fig), "dpi", 72.0) or 72.0
        bb = ax.get_window_extent() if hasattr(ax, "get_window_extent") else ax.bbox
        is_x = getattr(axis, "axis_name", "") == "x"  # XAxis and YAxis name themselves; the base class does not
        return max((bb.width if is_x else bb.height) / dpi, 0.5)

    def __call__(self) -> Sequence[float]:
        assert self.axis is not None  # matplotlib asks a locator for ticks once set_axis attached it
        vmin, vmax = self.axis.get_view_interval()
        return self.tick_values(vmin, vmax)

    def tick_values(self, vmin: float, vmax: float) -> Sequence[float]:
        lo, hi = min(vmin, vmax), max(vmin, vmax)
        k0 = math.ceil(math.log10(self.linthresh))
        top = max(abs(lo), abs(hi), self.linthresh)
        k1 = max(k0, math.floor(math.log10(top)))
        decades = list(range(k0, k1 + 1))
        is_x = getattr(self.axis, "axis_name", "y") == "x"
        per = self.label_in if self.label_in is not None else (0.62 if is_x else 0.3)
        try:
            allowed = max(3, int(self._length_in() / per))
        except (AttributeError, TypeError):
            allowed = 9
        stride = 1
        while True:
            keep = [k for k in decades if (k1 - k) % stride == 0]
            ticks = [0.0] + [s * 10.0**k for k in keep for s in (-1.0, 1.0)]
            inside = [t for t in ticks if lo <= t <= hi]
            if len(inside) <= allowed or stride > len(decades):
                break
            stride += 1
        if not self.minor:
            return sorted(inside)
        skipped = [k for k in decades if k not in keep]
        return sorted(t for t in (s * 10.0**k for k in skipped for s in (-1.0, 1.0)) if lo <= t <= hi)


def symlog(ax: Axes, which: str = "both", linthresh: float = 1.0) -> None:
    """Symmetric-log scale on ``which`` (``"x"``, ``"y"`` or ``"both"``) of ``ax`` with non-overlapping decade
    labels (:class:`SparseSymLogLocator`)."""
    for name in ("x", "y") if which == "both" else (which,):
        axis = ax.xaxis if name == "x" else ax.yaxis
        (ax.set_xscale if name == "x" else ax.set_yscale)("symlog", linthresh=linthresh)
        axis.set_major_locator(SparseSymLogLocator(linthresh))
        axis.set_minor_locator(SparseSymLogLocator(linthresh, minor=True))
        axis.set_minor_formatter(NullFormatter())


def group_crossings(crossings: Sequence[Any], rel: float = 0.05) -> list[list[list[Any]]]:
    """Imaginary-axis crossings (objects with ``value``, ``omega``, ``direction``) grouped for labelling.

    Crossings at nearly the same frequency (``|omega|`` within ``rel``) share one label; inside it, crossings
    in the same direction whose parameter values are each within ``rel`` of the previous one (several axes
    crossing together) are one entry.  Returns a list of labels, each a list of entries, each a list of crossings.
    """
    by_omega: list[list[Any]] = []
    for c in sorted(crossings, key=lambda c: abs(c.omega)):
        if by_omega and abs(abs(c.omega) - abs(by_omega[-1][0].omega)) <= rel * abs(by_omega[-1][0].omega):
            by_omega[-1].append(c)
        else:
            by_omega.append([c])
    out = []
    for grp in by_omega:
        entries: list[list[Any]] = []
        for c in sorted(grp, key=lambda c: c.value):
            last = entries[-1][-1] if entries else None
            near = last is not None and abs(c.value - last.value) <= rel * abs(last.value)
            if near and last is not None and last.direction == c.direction:
                entries[-1].append(c)
            else:
                entries.append([c])
        out.append(entries)
    return out


def _crossing_text(parameter: str, entries: Sequence[Sequence[Any]]) -> str:
    om = sorted(abs(c.omega) for e in entries for c in e)
    w = f"{om[0]:.4g}" if om[-1] <= om[0] * 1.0005 else f"{om[0]:.3g}..{om[-1]:.3g}"
    parts = []
    for e in entries:
        vals = [c.value for c in e]
        v = f"{vals[0]:.4g}" if len(e) == 1 else f"{min(vals):.3g}..{max(vals):.3g} ({len(e)}×)"
        parts.append(v + (" →RHP" if e[0].direction > 0 else " →LHP"))
    lines = [", ".join(parts[i : i + 2]) for i in range(0, len(parts), 2)]
    return f"|ω| = {w} rad/s\n{parameter} = " + ",\n".join(lines)


def label_crossings(
    ax: Axes, crossings: Sequence[Any], parameter: str, transform=None, fontsize: float = 7.5
) -> list[Any]:
    """One label per frequency of crossings (:func:`group_crossings`: the parameter values crossing there,
    several axes crossing at nearly the same value counted once), beside the upper crossing point, spread
    apart vertically so that labels never overlap.  ``transform`` maps omega to the plotted y (default
    identity).  Returns the annotation artists."""
    f = transform if transform is not None else (lambda x: x)
    groups = group_crossings(crossings)
    if not groups:
        return []
    ax.autoscale_view()
    y = np.array([float(f(np.array(np.mean([abs(c.omega) for e in g for c in e])))) for g in groups])
    tr = ax.yaxis.get_transform()
    y0, y1 = (tr.transform(np.array([v]))[0] for v in ax.get_ylim())
    height_pt = max(ax.get_position().height * _root_figure(ax.figure).get_figheight() * 72.0, 72.0)
    ypt = (tr.transform(y) - y0) / (y1 - y0) * height_pt
    texts = [_crossing_text(parameter, g) for g in groups]
    heights = np.array([(t.count("\n") + 1) * 1.25 * fontsize for t in texts])
    order = np.argsort(ypt)
    pos = ypt[order].copy()  # stack upwards: each label clear of the one below by half their heights
    for i in range(1, pos.size):
        pos[i] = max(pos[i], pos[i - 1] + 0.5 * (heights[order][i] + heights[order][i - 1]))
    pos -= max(0.0, pos[-1] + 0.5 * heights[order][-1] - height_pt)  # keep the top label inside the axes
    moved = np.empty_like(pos)
    moved[order] = pos
    out = []
    for text, yy, dy in zip(texts, y, moved - ypt, strict=True):
        out.append(
            ax.annotate(
                text,
                (0.0, yy),
                textcoords="offset points",
                xytext=(7, dy),
                fontsize=fontsize,
                va="center",
                arrowprops={"arrowstyle": "-", "lw": 0.5, "color": "0.4"} if abs(dy) > 3 else None,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
            )
        )
        out[-1].set_in_layout(False)  # labels never shrink the axes
    return out
