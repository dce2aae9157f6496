"""The one look of every mpadrc figure: font sizes legible at the size a figure is shown, line widths, and a
colour cycle that survives greyscale printing and colour-blindness.

Colours are Okabe and Ito's palette (Okabe & Ito, "Color Universal Design", 2008; the palette recommended by
Wong, Nature Methods 8:441, 2011), in an order whose neighbours differ in lightness; each colour is paired with
its own line style (and, where points are drawn, a marker), so that lines stay distinguishable in greyscale.

Sizes are chosen for the report: a figure at most :data:`MAX_WIDTH_IN` inches wide is shown at its natural size
(1 pt = 4/3 CSS px in an SVG) in a 1200 px page, so a 9 pt tick label is 12 CSS px; at an 800 px window it is
scaled by about 0.8.  :func:`styled` applies the style to a drawing function; :func:`context` to a block.

Log-axis tick labels are Unicode text (:class:`UnicodeLogFormatter`), not matplotlib's default mathtext
labels: the same labels, and a two-axes log-log figure drawn 1.3-1.7x faster in a process that draws several
(issue 20; measured in ``benchmarks/bench_typeset.py``, figures in ``benchmarks/README.md``).
"""

from __future__ import annotations

import contextlib
import functools
import re
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, Any, ParamSpec, TypeVar

from cycler import cycler
from matplotlib import rc_context
from matplotlib.figure import Figure
from matplotlib.ticker import LogFormatterSciNotation

if TYPE_CHECKING:
    from matplotlib.typing import RcKeyType

__all__ = [
    "OKABE_ITO",
    "LINESTYLES",
    "MARKERS",
    "RC",
    "MAX_WIDTH_IN",
    "context",
    "styled",
    "line_style",
    "marker_style",
    "finish",
    "UnicodeLogFormatter",
]

#: Okabe-Ito colours: blue, vermillion, bluish green, orange, reddish purple, sky blue, black, yellow.
OKABE_ITO: tuple[str, ...] = ("#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#000000", "#F0E442")
#: One line style per colour (greyscale keeps lines apart).
LINESTYLES: tuple[Any, ...] = (
    "-",
    "--",
    "-.",
    ":",
    (0, (5, 1.5)),
    (0, (3, 1, 1, 1, 1, 1)),
    (0, (1, 1)),
    (0, (7, 2, 2, 2)),
)
#: One marker per colour, for points.
MARKERS: tuple[str, ...] = ("o", "s", "^", "D", "v", "P", "X", "*")
#: Widest figure (inches) the report shows at its natural size.
MAX_WIDTH_IN = 10.0

TICK_PT = 9.0
LABEL_PT = 10.0

RC: dict[RcKeyType, Any] = {
    "font.size": LABEL_PT,
    "axes.titlesize": 10.5,
    "axes.labelsize": LABEL_PT,
    "xtick.labelsize": TICK_PT,
    "ytick.labelsize": TICK_PT,
    "legend.fontsize": 8.5,
    "legend.title_fontsize": 9.0,
    "figure.titlesize": 11.5,
    "lines.linewidth": 1.5,
    "lines.markersize": 6.0,
    "axes.linewidth": 0.8,
    "axes.prop_cycle": cycler(color=list(OKABE_ITO)) + cycler(linestyle=list(LINESTYLES)),
    "axes.xmargin": 0.04,
    "axes.ymargin": 0.06,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.6,
    "legend.framealpha": 0.85,
    "image.cmap": "viridis",
    "figure.constrained_layout.use": False,
}


def line_style(k: int) -> dict[str, Any]:
    """Colour and line style of the ``k``-th line (the style's cycle)."""
    return {"color": OKABE_ITO[k % len(OKABE_ITO)], "ls": LINESTYLES[k % len(LINESTYLES)]}


def marker_style(k: int) -> dict[str, Any]:
    """Colour and marker of the ``k``-th set of points (hollow markers, so overlapping points stay visible)."""
    return {"color": OKABE_ITO[k % len(OKABE_ITO)], "marker": MARKERS[k % len(MARKERS)], "mfc": "none", "ls": "none"}


@contextlib.contextmanager
def context() -> Iterator[None]:
    """The style's rc parameters for the block (artists read them when they are created)."""
    with rc_context(RC):
        yield


_SUP = str.maketrans("0123456789-+.", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺·")
_MATH = re.compile(r"^\$\\mathdefault\{(.*)\}\$$")
_POW = re.compile(r"\^\{([^}]*)\}")


class UnicodeLogFormatter(LogFormatterSciNotation):
    """Log-axis labels as plain Unicode text (``10⁵``, ``−10⁻³``, ``2×10³``) instead of mathtext: the same
    labels, typeset by the font (and as text in SVG files) without matplotlib's mathtext parser, which was the
    largest single cost of drawing the report's figures."""

    def __call__(self, x: float, pos: int | None = None) -> str:
        s = super().__call__(x, pos)
        m = _MATH.match(s)
        if not m:
            return s
        body = m.group(1).replace("\\times", "×").replace("\\cdot", "·")
        body = _POW.sub(lambda g: g.group(1).translate(_SUP), body)
        return body.replace("-", "−").replace("{", "").replace("}", "")


def _plain_log_labels(axis: Any) -> None:
    for get, put in (
        (axis.get_major_formatter, axis.set_major_formatter),
        (axis.get_minor_formatter, axis.set_minor_formatter),
    ):
        f = get()
        if type(f) is LogFormatterSciNotation:
            # _base, _linthresh: LogFormatter's own attributes (its constructor's base, linthresh), private in
            # matplotlib's stubs
            put(
                UnicodeLogFormatter(
                    base=f._base,  # type: ignore[attr-defined]  # matplotlib: private, not in stubs
                    labelOnlyBase=f.labelOnlyBase,
                    minor_thresholds=f.minor_thresholds,
                    linthresh=f._linthresh,  # type: ignore[attr-defined]  # matplotlib: as _base
                )
            )


def finish(fig: Figure) -> Figure:
    """Fix the style's tick sizes on every axes of ``fig`` and give log axes plain-text labels
    (:class:`UnicodeLogFormatter`).

    Tick labels are created lazily at draw time, which may be outside :func:`context`; setting them explicitly
    keeps the figure's look wherever it is drawn.
    """
    for ax in fig.get_axes():
        ax.tick_params(which="major", labelsize=TICK_PT)
        ax.tick_params(which="minor", labelsize=TICK_PT - 1)
        _plain_log_labels(ax.xaxis)
        _plain_log_labels(ax.yaxis)
    return fig


_P = ParamSpec("_P")
_R = TypeVar("_R")


def styled(func: Callable[_P, _R]) -> Callable[_P, _R]:
    """Run a drawing function inside :func:`context` and :func:`finish` the figure it returns (a
    :class:`~matplotlib.figure.Figure` or an object with a ``figure`` attribute)."""

    @functools.wraps(func)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        with context():
            out = func(*args, **kwargs)
            fig = out if isinstance(out, Figure) else getattr(out, "figure", None)
            if isinstance(fig, Figure):
                finish(fig)
        return out

    return wrapper
