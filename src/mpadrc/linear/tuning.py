r"""The SISO window in closed form, the windows' dependence on omega0 and p, and the beta0 direction of the maps.

The window itself (every stable interval of ``b`` along ``beta0 = b diag(d)``, continuous and sampled) is
:func:`mpadrc.linear.window.stability_window`; its conventions are stated there.

:func:`beta0_direction` is the direction of the stability maps and root loci (:mod:`mpadrc.linear.maps`,
:mod:`mpadrc.linear.rootlocus`): ``d = 1`` for a scalar beta0 there, whatever the sign of B.

SISO closed form (:func:`siso_window`; tests/linear/test_windows.py).  For ``n = 1``, ``A1 = A0 = 0``,
``B = b_p`` and ``k = b_p beta0``, the loop's poles are ``-p`` (twice, the
filter modes cancelled in Eq. 53) and the roots of

.. math::  s^3 (s + \omega_0)^3 + k \omega_0^3 (s + p)^2 = 0 .

With ``s = omega0 x``, ``kappa = k/omega0``, ``pi = p/omega0``:
``x^6 + 3x^5 + 3x^4 + x^3 + kappa x^2 + 2 pi kappa x + pi^2 kappa``, i.e.
``a0..a6 = (1, 3, 3, 1, kappa, 2 pi kappa, pi^2 kappa)``.  All coefficients
are positive for ``kappa > 0``; by Liénard-Chipart it is Hurwitz iff the
Hurwitz determinants ``Delta_1, Delta_3, Delta_5`` are positive.  The
Hurwitz matrix has rows ``(a1 a3 a5 0 0 0), (a0 a2 a4 a6 0 0),
(0 a1 a3 a5 0 0), (0 a0 a2 a4 a6 0), (0 0 a1 a3 a5 0), ...``; its leading
minors expand to ``Delta_1 = 3``,
``Delta_3 = det [[3, 1, 2 pi kappa], [1, 3, kappa], [0, 3, 1]]
= 8 - 9 kappa + 6 pi kappa`` (positive iff ``kappa < 8 / (9 - 6 pi)``) and
``Delta_5 = -pi kappa Q(kappa)``,
so ``Delta_5 > 0`` iff ``Q(kappa) = 2(3-2pi)^2 kappa^2 + (27 pi^3 - 90 pi^2
+ 87 pi - 16) kappa + 8 pi < 0``: ``kappa`` strictly between the two roots
of Q.  The window is therefore ``(kappa_-, min(kappa_+, 8/(9 - 6 pi)))``
with ``kappa_+-`` the roots of Q, and for Table 2 (``pi = 80/3e4``)
``40.6 < k < 2.63e4`` rad/s.  (The same result as docs/theorem1.md; the
tests compare it with the scan to 1e-8.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mpadrc.errors import InputError
from mpadrc.linear._checks import as_input_matrix, as_matrix, frozen, positive
from mpadrc.linear._scan import scan_intervals
from mpadrc.linear.window import SCAN_RANGE, StabilityWindow, stability_window

__all__ = [
    "WindowSweep",
    "window_sweep",
    "siso_window",
    "scan_intervals",
    "beta0_direction",
]


def beta0_direction(B, direction=None) -> np.ndarray:
    """The vector ``d`` of ``beta0 = b diag(d)`` for the ``direction`` given, on the plant's ``B``.

    ``None`` or ``"scalar"``: ones (beta0 = b I).  ``"per-axis"``:
    ``d_i = 1 / B_ii`` (the same per-axis gain ``b_i beta0_i = b`` on every
    axis).  Otherwise a length-n vector of nonzero finite numbers.
    """
    Bm = as_input_matrix(B)
    n = Bm.shape[0]
    if direction is None or (isinstance(direction, str) and direction == "scalar"):
        return np.ones(n)
    if isinstance(direction, str):
        if direction == "per-axis":
            d = np.diag(Bm)
            if np.any(d == 0.0):
                raise InputError("direction 'per-axis' needs a nonzero diagonal of B")
            return 1.0 / d
        raise InputError(f"direction must be 'scalar', 'per-axis' or a list of {n} numbers, got {direction!r}")
    d = np.asarray(direction, dtype=float).ravel()
    if d.shape != (n,) or not np.all(np.isfinite(d)) or np.any(d == 0.0):
        raise InputError(f"direction must be {n} finite nonzero numbers, got {direction!r}")
    return d


def _plant(B, A1, A0):
    Bm = as_input_matrix(B)
    n = Bm.shape[0]
    A1m = np.zeros((n, n)) if A1 is None else as_matrix(A1, "A1", n)
    A0m = np.zeros((n, n)) if A0 is None else as_matrix(A0, "A0", n)
    return Bm, A1m, A0m, n


def siso_window(p: float, omega0: float) -> tuple[float, float]:
    """The closed-form window ``(k_-, k_+)`` of the SISO loop gain ``k = b beta0`` (module docstring) for the
    filter pole ``p`` and ESO bandwidth ``omega0`` (rad/s); ``(nan, nan)`` when there is none."""
    p, omega0 = positive(p, "p"), positive(omega0, "omega0")
    pi = p / omega0
    a = 2.0 * (3.0 - 2.0 * pi) ** 2
    bq = 27.0 * pi**3 - 90.0 * pi**2 + 87.0 * pi - 16.0
    c = 8.0 * pi
    disc = bq * bq - 4.0 * a * c
    if disc <= 0.0:
        return (math.nan, math.nan)
    r1 = (-bq - math.sqrt(disc)) / (2.0 * a)
    r2 = (-bq + math.sqrt(disc)) / (2.0 * a)
    lo, hi = min(r1, r2), max(r1, r2)
    if 9.0 - 6.0 * pi > 0:
        hi = min(hi, 8.0 / (9.0 - 6.0 * pi))
    if hi <= lo or hi <= 0:
        return (math.nan, math.nan)
    return (max(lo, 0.0) * omega0, hi * omega0)


@dataclass(frozen=True, eq=False)
class WindowSweep:
    """Beta0 windows as a function of ``omega0`` or ``p``.

    ``windows[k]`` is the :class:`~mpadrc.linear.window.StabilityWindow` at ``values[k]`` of
    ``parameter`` (``"omega0"`` or ``"p"``); :meth:`edges` flattens them.
    """

    parameter: str
    values: np.ndarray
    windows: tuple[StabilityWindow, ...]

    def edges(self, *, sampled: bool = False) -> list[tuple[float, float, float]]:
        """``(value, low, high)`` for every interval at every value (of the sampled loop when ``sampled``)."""
        out = []
        for v, w in zip(self.values, self.windows, strict=True):
            ivs = w.intervals_sampled if sampled else w.intervals
            for lo, hi in ivs or ():
                out.append((float(v), lo, hi))
        return out


def window_sweep(
    plant,
    p: float | None = None,
    omega0: float | None = None,
    *,
    values,
    parameter: str,
    q=None,
    A1=None,
    A0=None,
    direction=None,
    Ts: float | None = None,
    scan: tuple[float, float] = SCAN_RANGE,
    n_grid: int = 161,
    rtol: float = 1e-8,
) -> WindowSweep:
    """:func:`~mpadrc.linear.window.stability_window` at each of ``values`` of ``parameter``.

    ``"omega0"``: p fixed; ``"p"``: omega0 fixed.

    Parameters
    ----------
    plant : Plant, Linearization or array_like (n, n)
        Plant of Eq. (21) (:func:`mpadrc.linear.as_linearization`; ``q``, ``A1``, ``A0`` likewise).
    p, omega0 : float, optional
        MP-ADRC tuning (rad/s): the one not swept is required, the swept one is ignored.
    values : array_like
        The values (> 0, rad/s) of ``parameter``.
    parameter : {"omega0", "p"}
        Which tuning parameter ``values`` sets.
    q : array_like, optional
        Operating point at which a Plant is linearized.
    A1, A0 : array_like (n, n), optional
        Velocity and position matrices of Eq. (21) with a bare B (default zero).
    direction, Ts, scan, n_grid, rtol
        As in :func:`~mpadrc.linear.window.stability_window` (``Ts`` in s).
    """
    if parameter not in ("omega0", "p"):
        raise InputError(f"parameter must be 'omega0' or 'p', got {parameter!r}")
    vals = np.asarray(values, dtype=float).ravel()
    if vals.size == 0 or not np.all(np.isfinite(vals)) or np.any(vals <= 0):
        raise InputError("values must be a non-empty list of finite numbers > 0")
    fixed = positive(p if parameter == "omega0" else omega0, "p" if parameter == "omega0" else "omega0")
    wins = []
    for v in vals:
        pp, ww = (fixed, v) if parameter == "omega0" else (v, fixed)
        wins.append(
            stability_window(
                plant, pp, ww, q=q, A1=A1, A0=A0, direction=direction, Ts=Ts, scan=scan, n_grid=n_grid, rtol=rtol
            )
        )
    return WindowSweep(parameter=parameter, values=frozen(vals), windows=tuple(wins))
