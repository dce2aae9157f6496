"""Figures of time-domain runs (the counterparts of the paper's Figs. 11-26).

``comparison_plot`` draws on ``ax=`` (one Axes per plant axis) and ``result_plot`` on ``fig=`` (its docstring says
why); either draws on pyplot's current figure when not given where (a new one when it holds axes) and returns a
:class:`~mpadrc.plotting.base.Plot` (its ``figure`` is the Figure).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from mpadrc.errors import InputError
from mpadrc.plants.units import angle_unit, effort_unit, effort_word
from mpadrc.plotting.base import Plot, current_figure, plot_of
from mpadrc.plotting.style import line_style, styled

__all__ = ["result_plot", "comparison_plot", "save_result_figure"]

#: Axis names of results that carry none (their first three).
AXES = ("q1", "q2", "q3")


def _axes(result: Any) -> tuple[str, ...]:
    names = getattr(result, "axis_names", None)
    return tuple(names) if names else AXES[: result.q.shape[1]]


def _labels(result: Any, n: int) -> tuple[tuple[str, ...], dict[str, str]]:
    """Each panel's title suffix (its units, on a plant that mixes them) and the rows' labels (``q``, ``error``,
    ``tau``) with the units when every axis shares them; the units from ``meta["axis_units"]`` (a result that
    carries none: no units)."""
    units = tuple(getattr(result, "meta", {}).get("axis_units") or ())
    if len(units) != n:
        return ("",) * n, {"q": "q", "error": "error", "tau": "torque / force"}
    efforts = tuple(effort_unit(u) for u in units)
    word = effort_word(units)
    if len(set(units)) == 1:
        pos = "angle" if angle_unit(units[0]) else "position"
        rows = {"q": f"{pos} ({units[0]})", "error": f"error ({units[0]})", "tau": f"{word} ({efforts[0]})"}
        return ("",) * n, rows
    return tuple(f" ({u}; {e})" for u, e in zip(units, efforts, strict=True)), {
        "q": "position",
        "error": "error",
        "tau": word,
    }


@styled
def result_plot(result: Any, fig: Figure | None = None, *, title: str | None = None) -> Plot:
    """Coordinates against references, tracking errors and applied efforts (3 x n panels, named by axis, labelled
    in the plant's units).

    Parameters
    ----------
    result : SimResult
    fig : Figure, optional
        Default: pyplot's current figure (a new one when it already holds axes).  A figure, not axes: the grid
        is 3 rows by one column per axis of the run (known only from ``result``), and the title is the
        figure's suptitle.
    title : str, optional
        Suptitle (default: scenario and controller).

    Returns
    -------
    Plot
        Artists ``"q"``, ``"q_ref"``, ``"error"``, ``"tau"`` (one line per axis each).
    """
    names = _axes(result)
    suffix, rows = _labels(result, len(names))
    fig = current_figure(fig, (min(10.0, max(4.0, 3.4 * len(names))), 7.0))
    axs = fig.subplots(3, len(names), sharex=True, squeeze=False)
    t = result.t
    art: dict = {"q": [], "q_ref": [], "error": [], "tau": []}
    for i, name in enumerate(names):
        ax = axs[0, i]
        art["q"].append(ax.plot(t, result.q[:, i], label=name, **line_style(0))[0])
        art["q_ref"].append(ax.plot(t, result.q_ref[:, i], label=f"{name}*", **line_style(1))[0])
        ax.set_title(name + suffix[i])
        ax.legend(loc="upper right")
        art["error"].append(axs[1, i].plot(t, result.error[:, i], lw=1.0, color=line_style(0)["color"])[0])
        art["tau"].append(axs[2, i].plot(t, result.tau[:, i], lw=0.7, color=line_style(0)["color"])[0])
        axs[2, i].set_xlabel("t [s]")
    axs[0, 0].set_ylabel(rows["q"])
    axs[1, 0].set_ylabel(rows["error"])
    axs[2, 0].set_ylabel(rows["tau"])
    who = result.meta.get("controller_entry", result.meta.get("controller", ""))
    label = title or f"{result.meta.get('scenario') or result.meta.get('plant') or ''} {who}"
    if result.diverged:
        label += f"  (DIVERGED at t={result.metrics.divergence_time:.4g} s: {result.metrics.divergence_reason})"
    fig.suptitle(label.strip())
    return plot_of(art, tuple(axs.ravel()))


@styled
def comparison_plot(results: dict[str, Any], signal: str = "error", ax: Sequence[Axes] | None = None) -> Plot:
    """One panel per axis with ``signal`` (``error`` or ``tau``) of several runs overlaid.

    Parameters
    ----------
    results : dict of str to SimResult
        Label to run.
    signal : str
        ``"error"`` or ``"tau"`` (or another (N, n) attribute of the runs).
    ax : sequence of Axes, optional
        One Axes per axis of the runs; default a row of them (shared t) on pyplot's current figure (a new one
        when it already holds axes).

    Returns
    -------
    Plot
        Artists: one list of lines per label.
    """
    names = _axes(next(iter(results.values())))
    suffix, rows = _labels(next(iter(results.values())), len(names))
    if ax is None:
        fig = current_figure(None, (min(10.0, max(4.0, 3.4 * len(names))), 3.8))
        axs = list(fig.subplots(1, len(names), sharex=True, squeeze=False)[0])
    else:
        axs = list(ax)
        if len(axs) != len(names):
            raise InputError(f"ax: {len(axs)} axes given for runs with {len(names)} axes")
    art: dict = {}
    for k, (label, res) in enumerate(results.items()):
        data = res.error if signal == "error" else getattr(res, signal)
        art[label] = [
            axs[i].plot(res.t, data[:, i], lw=1.0, label=label, **line_style(k))[0] for i in range(len(names))
        ]
    for i, name in enumerate(names):
        axs[i].set_title(name + (suffix[i] if signal in rows else ""))
        axs[i].set_xlabel("t [s]")
    axs[0].set_ylabel(rows.get(signal, signal))
    axs[0].legend()
    return plot_of(art, tuple(axs))


def save_result_figure(result: Any, path: str | Path, **kwargs: Any) -> Path:
    """Draw :func:`result_plot` of the run ``result`` on a new figure (not pyplot's) and save it to ``path``
    (format from the suffix); ``**kwargs`` go to :func:`result_plot` (``title=``).  Returns ``path``."""
    path = Path(path)
    fig = result_plot(result, Figure(figsize=(10, 7.0), layout="constrained"), **kwargs).figure
    fig.savefig(path, dpi=120)
    return path
