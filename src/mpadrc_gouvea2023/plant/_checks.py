"""The argument checks of the wing's functions (an argument of the wrong kind raises :class:`InputError`).

The core's own checks are private to it; a plant of another package states its own, as any user's plant does.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from mpadrc.errors import InputError

_SHOWN = 200


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= _SHOWN else text[: _SHOWN - 3] + "..."


def frozen(value: Any) -> np.ndarray:
    """A read-only float64 copy of ``value``."""
    arr: np.ndarray = np.array(value, dtype=float, copy=True)
    arr.setflags(write=False)
    return arr


def vector(value: Any, name: str, n: int) -> np.ndarray:
    """A finite float64 array of shape ``(n,)``, read-only."""
    if isinstance(value, (str, bytes, bool, np.bool_)) or value is None:
        raise InputError(f"{name} must be a real array of shape ({n},), got {_shown(value)}")
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a real array of shape ({n},), got {_shown(value)}") from None
    if arr.shape != (n,):
        raise InputError(f"{name} must have shape ({n},), got shape {np.shape(value)}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite, got {_shown(arr.tolist())}")
    arr.setflags(write=False)
    return arr


def positive(value: Any, name: str) -> float:
    """``value`` as a float, finite and > 0."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a number, got {_shown(value)}")
    x = float(value)
    if not (np.isfinite(x) and x > 0.0):
        raise InputError(f"{name} must be finite and > 0, got {_shown(value)}")
    return x


def integer(value: Any, name: str, *, low: int, high: int) -> int:
    """An int (a Python or numpy integer, not a bool) in ``[low, high]``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise InputError(f"{name} must be an int, got {_shown(value)}")
    if not low <= int(value) <= high:
        raise InputError(f"{name} must be between {low} and {high}, got {int(value)}")
    return int(value)
