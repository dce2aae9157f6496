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
from mpadrc.plotting.base import Plot, current_figure, plot_of
from mpadrc.plotting.style import line_style, styled

__all__ = ["result_plot", "comparison_plot", "save_result_figure"]

#: The wing's axes (results without axis names).
AXES = ("alpha", "beta", "gamma")


def _axes(result: Any) -> tuple[str, ...]:
    names = getattr(result, "axis_names", None)
    return tuple(names) if names else AXES[: result.q.shape[1]]


@styled
def result_plot(result: Any, fig: Figure | None = None, *, title: str | None = None) -> Plot:
    """Coordinates against references, tracking errors and applied torques (3 x n panels, named by axis).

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
    fig = current_figure(fig, (min(10.0, max(4.0, 3.4 * len(names))), 7.0))
    axs = fig.subplots(3, len(names), sharex=True, squeeze=False)
    t = result.t
    art: dict = {"q": [], "q_ref": [], "error": [], "tau": []}
    for i, name in enumerate(names):
        ax = axs[0, i]
        art["q"].append(ax.plot(t, result.q[:, i], label=name, **line_style(0))[0])
        art["q_ref"].append(ax.plot(t, result.q_ref[:, i], label=f"{name}*", **line_style(1))[0])
        ax.set_title(name)
        ax.legend(loc="upper right")
        art["error"].append(axs[1, i].plot(t, result.error[:, i], lw=1.0, color=line_style(0)["color"])[0])
        art["tau"].append(axs[2, i].plot(t, result.tau[:, i], lw=0.7, color=line_style(0)["color"])[0])
        axs[2, i].set_xlabel("t [s]")
    axs[0, 0].set_ylabel("q")
    axs[1, 0].set_ylabel("error")
    axs[2, 0].set_ylabel("torque / force")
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
        axs[i].set_title(name)
        axs[i].set_xlabel("t [s]")
    axs[0].set_ylabel({"error": "error", "tau": "torque / force"}.get(signal, signal))
    axs[0].legend()
    return plot_of(art, tuple(axs))


def save_result_figure(result: Any, path: str | Path, **kwargs: Any) -> Path:
    """Draw :func:`result_plot` of the run ``result`` on a new figure (not pyplot's) and save it to ``path``
    (format from the suffix); ``**kwargs`` go to :func:`result_plot` (``title=``).  Returns ``path``."""
    path = Path(path)
    fig = result_plot(result, Figure(figsize=(10, 7.0), layout="constrained"), **kwargs).figure
    fig.savefig(path, dpi=120)
    return path
