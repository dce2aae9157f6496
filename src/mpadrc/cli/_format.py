"""Numbers in the CLI's text output, as an engineer's tool prints them: 4 significant digits and a unit on every
number (``--json`` keeps full precision).

``num(0.04153154598865842)`` is ``0.04153``, ``num(30000.0, "rad/s")`` is ``30000 rad/s``, ``num(1.5e-07, "s")``
is ``1.5e-07 s``; fixed-point between 1e-3 and 1e5, scientific outside, trailing zeros dropped.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

__all__ = ["num", "vec", "span", "matrix_lines", "DIGITS"]

#: significant digits of every number in text output
DIGITS = 4


def num(x: float | int | None, unit: str = "", digits: int = DIGITS) -> str:
    """``x`` to ``digits`` significant digits, followed by ``unit`` (if any).

    Parameters
    ----------
    x : float, int or None
        None prints as ``-``; booleans as ``yes``/``no``; non-finite as ``inf``, ``-inf``, ``nan``.
    unit : str
        Appended after a space (nothing for ``""``).
    digits : int
        Significant digits (at least 1).
    """
    if x is None:
        text = "-"
    elif isinstance(x, bool):
        text = "yes" if x else "no"
    else:
        v = float(x)
        if not math.isfinite(v):
            text = "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
        elif v == 0.0:
            text = "0"
        else:
            d = max(1, int(digits))
            e = int(f"{v:.{d - 1}e}".split("e")[1])  # the exponent after rounding
            if -3 <= e < 5:
                text = f"{round(v, d - 1 - e):.{max(0, d - 1 - e)}f}"
                if "." in text:
                    text = text.rstrip("0").rstrip(".")
            else:
                mant, exp = f"{v:.{d - 1}e}".split("e")
                if "." in mant:
                    mant = mant.rstrip("0").rstrip(".")
                text = f"{mant}e{int(exp):+03d}"
    return f"{text} {unit}" if unit else text


def vec(xs: Iterable[float], unit: str | Sequence[str] = "", digits: int = DIGITS) -> str:
    """``[a, b, c] unit`` with each entry to ``digits`` significant digits.

    ``unit`` is one unit for every entry, or one per entry (the axes' units): entries that share one print as
    ``[a, b] m``, entries of a plant that mixes units each with its own, ``[a m, b rad]``.
    """
    xs = list(xs)
    if not isinstance(unit, str):
        units = [str(u) for u in unit]
        if len(set(units)) > 1 and len(units) == len(xs):
            return "[" + ", ".join(num(x, u, digits=digits) for x, u in zip(xs, units, strict=True)) + "]"
        unit = units[0] if units else ""
    body = "[" + ", ".join(num(x, digits=digits) for x in xs) + "]"
    return f"{body} {unit}" if unit else body


def span(lo: float | None, hi: float | None, unit: str = "", digits: int = DIGITS) -> str:
    """An interval ``lo .. hi unit``."""
    body = f"{num(lo, digits=digits)} .. {num(hi, digits=digits)}"
    return f"{body} {unit}" if unit else body


def matrix_lines(name: str, rows: Sequence[Sequence[float]], unit: str = "", digits: int = DIGITS) -> list[str]:
    """``name (unit) =`` then one line per row, columns right-aligned."""
    cells = [[num(v, digits=digits) for v in row] for row in rows]
    width = max((len(c) for row in cells for c in row), default=1)
    head = f"{name} ({unit}) =" if unit else f"{name} ="
    return [head] + ["  [" + "  ".join(c.rjust(width) for c in row) + "]" for row in cells]
