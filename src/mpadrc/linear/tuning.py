r"""Stability windows of MP-ADRC in beta0 (continuous and sampled), their dependence on omega0 and p.

beta0 is scanned along a *direction*: ``beta0 = b diag(d)`` with ``b > 0``
and a fixed vector ``d`` (``d = 1``: the scalar ``b I`` of Table 2; ``d_i =
1/B_ii``: a per-axis gain ``b`` in rad/s on every axis, the natural
diagonal tuning for the wing, whose B is 25x lighter on gamma).

Continuous loop.  The exact loop with plant ``(A1, A0, B)`` and
``beta0 = b D`` is similar to the loop with plant ``(A1, A0, b B)`` and
``beta0 = D``: the controller's input matrix is linear in beta0, so its
states scale by ``b`` (``x_c = b x~``), which moves ``b`` onto the plant's
input matrix.  One batched eigenvalue call over the stack ``b_k B``
(:func:`mpadrc.linear.batch.closed_loop_batch`) scans the grid.

Sampled loop.  The loop matrix of :mod:`mpadrc.linear.sampled` is affine in
``b``: ``Phi``, ``Gamma`` and the controller's ``Ad`` do not depend on
beta0, and ``Bd = int_0^Ts e^(A t) dt B`` is linear in the controller's
``B``, where beta0 enters linearly (Eq. 27, ``Z = beta0 E + tau_f``).  So
``A_d(b) = A_d(0) + b (A_d(1) - A_d(0))`` exactly, and the scan is one
batched eigenvalue call again; stable iff the spectral radius is < 1.

Every grid transition is bisected; nothing assumes one interval.

SISO check (tests/test_tuning.py).  For ``n = 1``, ``A1 = A0 = 0``,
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

from mpadrc.controllers import mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear._checks import as_input_matrix, as_matrix, frozen, positive
from mpadrc.linear._scan import scan_intervals
from mpadrc.linear.batch import closed_loop_batch
from mpadrc.linear.closed_loop import as_linearization
from mpadrc.linear.sampled import _discrete_matrix, check_resolvable

__all__ = [
    "Beta0Window",
    "beta0_window",
    "WindowSweep",
    "window_sweep",
    "siso_window",
    "scan_intervals",
    "beta0_direction",
]


def beta0_direction(B, direction=None) -> np.ndarray:
    """The vector ``d`` of ``beta0 = b diag(d)``.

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


@dataclass(frozen=True, eq=False)
class Beta0Window:
    """Where the MP-ADRC loop is stable along ``beta0 = b diag(direction)``.

    Attributes
    ----------
    intervals : tuple of (float, float)
        Maximal intervals of ``b`` with the exact continuous loop stable.
    intervals_sampled : tuple of (float, float) or None
        The same for the sampled loop at ``Ts`` (None without ``Ts``).
    direction : ndarray
        ``d`` (ones for a scalar beta0).
    grid, max_real_part : ndarray
        The scan of ``b`` and the continuous loop's largest real part.
    spectral_radius : ndarray or None
        The sampled loop's spectral radius on the same grid.
    p, omega0, Ts : float
    """

    intervals: tuple[tuple[float, float], ...]
    intervals_sampled: tuple[tuple[float, float], ...] | None
    direction: np.ndarray
    grid: np.ndarray
    max_real_part: np.ndarray
    spectral_radius: np.ndarray | None
    p: float
    omega0: float
    Ts: float | None

    def contains(self, b: float, *, sampled: bool = False) -> bool:
        ivs = self.intervals_sampled if sampled else self.intervals
        if ivs is None:
            raise InputError("no sampled window: give Ts")
        return any(lo < float(b) < hi for lo, hi in ivs)

    def beta0(self, b: float) -> np.ndarray:
        """The diagonal of beta0 at ``b``."""
        return float(b) * self.direction


def _plant(B, A1, A0):
    Bm = as_input_matrix(B)
    n = Bm.shape[0]
    A1m = np.zeros((n, n)) if A1 is None else as_matrix(A1, "A1", n)
    A0m = np.zeros((n, n)) if A0 is None else as_matrix(A0, "A0", n)
    return Bm, A1m, A0m, n


def continuous_margin(B, p: float, omega0: float, direction: np.ndarray, *, A1=None, A0=None):
    """``f(b)`` = largest real part of the exact loop at ``beta0 = b diag(direction)`` (vectorized)."""
    Bm, A1m, A0m, n = _plant(B, A1, A0)
    ctrl = mp_adrc(p, omega0, np.asarray(direction, dtype=float), n=n)

    def f(bs: np.ndarray) -> np.ndarray:
        bs = np.asarray(bs, dtype=float)
        return closed_loop_batch(bs[:, None, None] * Bm[None], ctrl, A1=A1m, A0=A0m)[0]

    return f


def sampled_margin(B, p: float, omega0: float, direction: np.ndarray, Ts: float, *, A1=None, A0=None):
    """``f(b)`` = spectral radius - 1 of the sampled loop at ``beta0 = b diag(direction)`` (vectorized).

    Uses the exact affine dependence of the loop matrix on b (module docstring).
    """
    Bm, A1m, A0m, n = _plant(B, A1, A0)
    P = as_linearization(Bm, A1=A1m, A0=A0m)
    d = np.asarray(direction, dtype=float)
    M0 = _discrete_matrix(P, mp_adrc(p, omega0, 0.0 * d, n=n), Ts)
    M1 = _discrete_matrix(P, mp_adrc(p, omega0, d, n=n), Ts) - M0

    def f(bs: np.ndarray) -> np.ndarray:
        bs = np.asarray(bs, dtype=float)
        ev = np.linalg.eigvals(M0[None] + bs[:, None, None] * M1[None])
        return np.max(np.abs(ev), axis=1) - 1.0

    return f


def beta0_window(
    B,
    p: float,
    omega0: float,
    *,
    A1=None,
    A0=None,
    direction=None,
    Ts: float | None = None,
    b_lo: float = 1e-6,
    b_hi: float = 1e8,
    n_grid: int = 241,
    rtol: float = 1e-10,
) -> Beta0Window:
    """Every interval of ``b`` (``beta0 = b diag(direction)``) where the exact loop is stable.

    Parameters
    ----------
    B, A1, A0 : (n, n)
        Plant of Eq. (21).
    p, omega0 : float
        Filter pole (Eq. 26) and ESO bandwidth (Eq. 39), rad/s.
    direction : None, "scalar", "per-axis" or (n,)
        See :func:`beta0_direction`.  A negative entry gives that axis a
        negative gain (Assumption 3 asks for the sign of diag B).
    Ts : float, optional
        Also the window of the sampled loop (ZOH controller, exact plant
        discretization) at this period, s.
    b_lo, b_hi, n_grid, rtol
        Log-grid scan range of ``b`` and bisection tolerance.

    Examples
    --------
    >>> w = beta0_window([[1000.0]], 80.0, 3e4)
    >>> [round(x, 4) for x in w.intervals[0]]
    [0.0406, 26.3338]
    """
    Bm, A1m, A0m, n = _plant(B, A1, A0)
    p, omega0 = positive(p, "p"), positive(omega0, "omega0")
    d = beta0_direction(Bm, direction)
    f = continuous_margin(Bm, p, omega0, d, A1=A1m, A0=A0m)
    ivs, _, grid, mr = scan_intervals(f, b_lo, b_hi, n_grid=n_grid, rtol=rtol)
    ivs_s, rho = None, None
    if Ts is not None:
        Ts = positive(Ts, "Ts")
        check_resolvable(Ts, omega0)
        fs = sampled_margin(Bm, p, omega0, d, Ts, A1=A1m, A0=A0m)
        ivs_s, _, _, r = scan_intervals(fs, b_lo, b_hi, n_grid=n_grid, rtol=rtol)
        rho = frozen(r + 1.0)
    return Beta0Window(intervals=ivs, intervals_sampled=ivs_s, direction=frozen(d), grid=frozen(grid),
                       max_real_part=frozen(mr), spectral_radius=rho, p=p, omega0=omega0, Ts=Ts)


def siso_window(p: float, omega0: float) -> tuple[float, float]:
    """The closed-form window ``(k_-, k_+)`` of the SISO loop gain ``k = b beta0`` (module docstring)."""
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

    ``windows[k]`` is the :class:`Beta0Window` at ``values[k]`` of
    ``parameter`` (``"omega0"`` or ``"p"``); :meth:`edges` flattens them.
    """

    parameter: str
    values: np.ndarray
    windows: tuple[Beta0Window, ...]

    def edges(self, *, sampled: bool = False) -> list[tuple[float, float, float]]:
        """``(value, low, high)`` for every interval at every value."""
        out = []
        for v, w in zip(self.values, self.windows, strict=True):
            ivs = w.intervals_sampled if sampled else w.intervals
            for lo, hi in ivs or ():
                out.append((float(v), lo, hi))
        return out


def window_sweep(
    B,
    *,
    p: float | None = None,
    omega0: float | None = None,
    values,
    parameter: str,
    A1=None,
    A0=None,
    direction=None,
    Ts: float | None = None,
    b_lo: float = 1e-6,
    b_hi: float = 1e8,
    n_grid: int = 161,
    rtol: float = 1e-8,
) -> WindowSweep:
    """:func:`beta0_window` at each of ``values`` of ``parameter`` (``"omega0"``: p fixed; ``"p"``: omega0 fixed)."""
    if parameter not in ("omega0", "p"):
        raise InputError(f"parameter must be 'omega0' or 'p', got {parameter!r}")
    vals = np.asarray(values, dtype=float).ravel()
    if vals.size == 0 or not np.all(np.isfinite(vals)) or np.any(vals <= 0):
        raise InputError("values must be a non-empty list of finite numbers > 0")
    fixed = p if parameter == "omega0" else omega0
    positive(fixed, "p" if parameter == "omega0" else "omega0")
    wins = []
    for v in vals:
        pp, ww = (fixed, v) if parameter == "omega0" else (v, fixed)
        wins.append(beta0_window(B, pp, ww, A1=A1, A0=A0, direction=direction, Ts=Ts, b_lo=b_lo, b_hi=b_hi,
                                 n_grid=n_grid, rtol=rtol))
    return WindowSweep(parameter=parameter, values=frozen(vals), windows=tuple(wins))
