r"""The stability window of MP-ADRC in beta0: one function for every direction, continuous and sampled.

beta0 is scanned along a *direction* ``d``: ``beta0 = b diag(d)`` with the
scale ``b > 0``.  :func:`stability_window` returns every open interval of
``b`` on which the exact loop (plant Eq. 21 + the MP-ADRC realization,
Eq. 25-43) is stable, and with ``Ts`` the same for the sampled-data loop.
One convention everywhere: intervals of the positive ``b``, ``beta0 = b
diag(direction)``, open at both ends, empty when there is none.

Directions.  ``"scalar"`` (the default): ``d = s 1`` with ``s`` the sign of
diag B (paper Assumption 3 asks beta0 to carry the sign of B), so the window
of ``B = -1000`` equals that of ``B = +1000``.  ``"per-axis"``: ``d_i = 1 /
B_ii``, the same per-axis gain ``b_i beta0_i = b`` on every axis (the natural
diagonal tuning for a plant whose B differs much from axis to axis).  Or any
vector of ``n`` nonzero numbers.  When diag B has entries of both signs (or
a zero), no sign of the scalar follows Assumption 3: both ``s = +1`` and
``s = -1`` are scanned and the first with a stable interval is kept (``+1``
when neither has one; for a diagonal B neither can: ``B beta0`` then has
eigenvalues of both signs), and :attr:`StabilityWindow.alternative` names
``"per-axis"``, whose direction carries the sign of each axis.

Continuous loop.  The loop with plant ``(A1, A0, B)`` and ``beta0 = c D``
(``c`` any real scalar) is similar to the loop with plant ``(A1, A0, c B)``
and ``beta0 = D``: the controller's input matrix is linear in beta0, so its
states scale by ``c``, which moves ``c`` onto the plant's input matrix.  For
a direction of one sign ``s`` the scan runs ``c = s b`` with ``D = |d|``;
otherwise ``c = b``, ``D = diag(d)``.  One batched eigenvalue call
(:func:`mpadrc.linear.batch.closed_loop_batch`) over the stack ``c_k B``
scans the whole grid.

Sampled loop.  The loop matrix of :mod:`mpadrc.linear.sampled` is affine in
``b``: ``Phi``, ``Gamma`` and the controller's ``Ad`` do not depend on
beta0, and ``Bd = int_0^Ts e^(A t) dt B`` is linear in the controller's
``B``, where beta0 enters linearly (Eq. 27, ``Z = beta0 E + tau_f``).  So
``A_d(b) = A_d(0) + b (A_d(1) - A_d(0))`` exactly, and the scan is one
batched eigenvalue call again; stable iff the spectral radius is < 1.

Every grid transition is bisected (:func:`mpadrc.linear._scan.scan_intervals`);
nothing assumes the stable set is one interval.  The closed form of the
SISO window is :func:`mpadrc.linear.tuning.siso_window` (derivation there
and in docs/theorem1.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mpadrc.controllers import mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear._checks import as_input_matrix, frozen, positive
from mpadrc.linear._scan import scan_intervals
from mpadrc.linear.batch import closed_loop_batch
from mpadrc.linear.plant import as_linearization

__all__ = ["SCAN_RANGE", "StabilityWindow", "stability_window", "window_direction"]

#: The default scan range ``(lo, hi)`` of the scale ``b`` (``beta0 = b diag(d)``), log grid.
SCAN_RANGE: tuple[float, float] = (1e-6, 1e8)


@dataclass(frozen=True, eq=False)
class StabilityWindow:
    """Where the MP-ADRC loop is stable along ``beta0 = b diag(direction)``, ``b > 0``.

    Attributes
    ----------
    kind : str
        ``"scalar"`` (also for a direction given as ``+-ones(n)``), ``"per-axis"`` or
        ``"vector"`` (a direction given as other numbers).
    direction : ndarray (n,)
        ``d``; for ``"scalar"``, ``s * ones(n)`` with ``s = +-1``.
    intervals : tuple of (float, float)
        The open intervals ``(lo, hi)``, ``0 < lo < hi``, of ``b`` with the
        exact continuous loop stable; empty when there is none in the scan.
    intervals_sampled : tuple of (float, float) or None
        The same for the sampled loop at ``Ts`` (None without ``Ts``), with its output applied
        ``delay`` samples late.
    grid, max_real_part : ndarray
        The scan of ``b`` and the continuous loop's largest real part there.
    spectral_radius : ndarray or None
        The sampled loop's spectral radius on the same grid.
    p, omega0, Ts : float
    scan : (float, float)
        The scanned range of ``b``.  An interval ending at ``scan[1]`` may go on above it.
    sign : float or None
        The common sign of ``direction`` (+1 or -1; for ``"scalar"`` the sign
        of beta0 = sign b I), None when it has both.
    alternative : str or None
        ``"per-axis"`` for a scalar window of a B whose diagonal has entries
        of both signs: no scalar sign follows Assumption 3; the per-axis
        direction carries the sign of each axis.  None otherwise.
    delay : float
        Samples between the sample and the output of the sampled loop (0: none).
    """

    kind: str
    direction: np.ndarray
    intervals: tuple[tuple[float, float], ...]
    intervals_sampled: tuple[tuple[float, float], ...] | None
    grid: np.ndarray
    max_real_part: np.ndarray
    spectral_radius: np.ndarray | None
    p: float
    omega0: float
    Ts: float | None
    scan: tuple[float, float]
    sign: float | None
    alternative: str | None = None
    delay: float = 0.0

    def contains(self, b: float, *, sampled: bool = False) -> bool:
        """Whether the scale ``b`` lies in an (open) interval (of the sampled loop when ``sampled``)."""
        ivs = self.intervals_sampled if sampled else self.intervals
        if ivs is None:
            raise InputError("no sampled window: give Ts")
        return any(lo < float(b) < hi for lo, hi in ivs)

    def beta0(self, b: float) -> np.ndarray:
        """The diagonal of beta0 at the scale ``b``: ``b * direction``."""
        return float(b) * self.direction


def _matrices(plant, q, A1, A0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(B, A1, A0)`` of the first argument: a Plant (at ``q``, default rest), a Linearization, or B
    (:func:`mpadrc.linear.as_linearization`)."""
    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    return lin.B, lin.A1, lin.A0


def window_direction(B, direction=None) -> tuple[str, tuple[np.ndarray, ...], str | None]:
    """``(kind, candidates, alternative)`` of a direction argument ``direction`` of :func:`stability_window`, on
    the plant's ``B``.

    ``candidates`` are the directions to scan in order (two for a scalar
    beta0 on a diagonal of mixed sign: ``+1`` then ``-1``).
    """
    Bm = as_input_matrix(B)
    n = Bm.shape[0]
    diag = np.diag(Bm)
    if direction is None or (isinstance(direction, str) and direction == "scalar"):
        if np.all(diag > 0):
            return "scalar", (np.ones(n),), None
        if np.all(diag < 0):
            return "scalar", (-np.ones(n),), None
        alt = "per-axis" if np.all(diag != 0) else None
        return "scalar", (np.ones(n), -np.ones(n)), alt
    if isinstance(direction, str):
        if direction == "per-axis":
            if np.any(diag == 0.0):
                raise InputError("direction 'per-axis' needs a nonzero diagonal of B")
            return "per-axis", (1.0 / diag,), None
        raise InputError(f"direction must be 'scalar', 'per-axis' or a list of {n} numbers, got {direction!r}")
    try:
        d = np.asarray(direction, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"direction must be {n} finite nonzero numbers, got {direction!r}") from None
    if d.shape != (n,) or not np.all(np.isfinite(d)) or np.any(d == 0.0):
        raise InputError(f"direction must be {n} finite nonzero numbers, got {direction!r}")
    return ("scalar" if np.all(np.abs(d) == 1.0) and np.all(d == d[0]) else "vector"), (d,), None


def continuous_margin(B, p: float, omega0: float, direction, *, A1=None, A0=None):
    """``f(b)`` = largest real part of the exact loop at ``beta0 = b diag(direction)`` (vectorized).

    A direction of one sign ``s`` runs as plant ``s b B`` with ``beta0 = |d|`` (module docstring), so that
    ``B`` and ``-B`` scan the same numbers.
    """
    Bm, A1m, A0m = _matrices(B, None, A1, A0)
    n = Bm.shape[0]
    d = np.asarray(direction, dtype=float)
    s = 1.0 if np.all(d > 0) else (-1.0 if np.all(d < 0) else None)
    if s is not None:
        ctrl = mp_adrc(p, omega0, 1.0 if np.all(np.abs(d) == 1.0) else np.abs(d), n=n)
    else:
        s, ctrl = 1.0, mp_adrc(p, omega0, d, n=n)

    def f(bs: np.ndarray) -> np.ndarray:
        bs = np.asarray(bs, dtype=float)
        return closed_loop_batch((s * bs)[:, None, None] * Bm[None], ctrl, A1=A1m, A0=A0m)[0]

    return f


def sampled_margin(B, p: float, omega0: float, direction, Ts: float, *, A1=None, A0=None, delay: float = 0.0):
    """``f(b)`` = spectral radius - 1 of the sampled loop at ``beta0 = b diag(direction)`` (vectorized), with the
    controller's output applied ``delay`` samples late (:func:`mpadrc.linear.sampled_loop`).

    Uses the exact affine dependence of the loop matrix on b (module docstring): with a delay too, since every
    row that the torque enters (the plant's, the ESO's and the delay line's) is linear in ``u``, and ``u`` in
    ``beta0``; the delay line's scale depends on the plant's hold only, the same at every b.
    """
    from mpadrc.linear.sampled import _discrete_matrix, sampled_loop

    P = as_linearization(B, A1=A1, A0=A0)
    n = P.n
    d = np.asarray(direction, dtype=float)
    if delay:
        M0 = sampled_loop(P, mp_adrc(p, omega0, 0.0 * d, n=n), Ts=Ts, delay=delay).A
        M1 = sampled_loop(P, mp_adrc(p, omega0, d, n=n), Ts=Ts, delay=delay).A - M0
    else:
        M0 = _discrete_matrix(P, mp_adrc(p, omega0, 0.0 * d, n=n), Ts)
        M1 = _discrete_matrix(P, mp_adrc(p, omega0, d, n=n), Ts) - M0

    def f(bs: np.ndarray) -> np.ndarray:
        bs = np.asarray(bs, dtype=float)
        ev = np.linalg.eigvals(M0[None] + bs[:, None, None] * M1[None])
        return np.max(np.abs(ev), axis=1) - 1.0

    return f


def _range(scan) -> tuple[float, float]:
    try:
        lo, hi = scan
    except (TypeError, ValueError):
        raise InputError(f"scan must be a pair (lo, hi), got {scan!r}") from None
    lo, hi = positive(lo, "scan lo"), positive(hi, "scan hi")
    if hi <= lo:
        raise InputError(f"scan must have hi > lo, got {scan!r}")
    return lo, hi


def stability_window(
    plant,
    p: float,
    omega0: float,
    *,
    A1=None,
    A0=None,
    q=None,
    direction=None,
    Ts: float | None = None,
    scan: tuple[float, float] = SCAN_RANGE,
    n_grid: int = 241,
    rtol: float = 1e-10,
    delay: float = 0.0,
) -> StabilityWindow:
    """Every open interval of ``b > 0`` (``beta0 = b diag(direction)``) where the exact loop is stable.

    Parameters
    ----------
    plant : Plant, Linearization or array_like (n, n)
        A plant (linearized at ``q``, default ``zeros(n)``, holding torque),
        its Eq. (21) model, or the input matrix ``B`` (then ``A1``, ``A0``,
        default zero).
    p, omega0 : float
        Filter pole (Eq. 26) and ESO bandwidth (Eq. 39), rad/s.
    direction : None, "scalar", "per-axis" or (n,)
        ``d`` of ``beta0 = b diag(d)``: None/"scalar" is ``sign(diag B) * 1``
        (both signs tried on a diagonal of mixed sign; module docstring),
        "per-axis" ``1 / diag(B)``, or ``n`` nonzero numbers.
    Ts : float, optional
        Also the window of the sampled loop (ZOH controller, exact plant
        discretization) at this period, s.
    delay : float
        With ``Ts``: the sampled window of the loop whose output is applied ``delay`` samples late (>= 0;
        :func:`mpadrc.linear.sampled_loop`); default 0.
    scan : (float, float)
        Log-grid range of ``b`` (default :data:`SCAN_RANGE`).
    n_grid, rtol
        Grid points and the bisection's relative tolerance.

    Returns
    -------
    StabilityWindow
        Open intervals of ``b``; empty when there is none in ``scan``.

    Examples
    --------
    >>> w = stability_window([[1000.0]], 80.0, 3e4)
    >>> [round(x, 4) for x in w.intervals[0]], w.sign
    ([0.0406, 26.3341], 1.0)
    >>> stability_window([[-1000.0]], 80.0, 3e4).intervals == w.intervals
    True
    """
    Bm, A1m, A0m = _matrices(plant, q, A1, A0)
    p, omega0 = positive(p, "p"), positive(omega0, "omega0")
    lo, hi = _range(scan)
    if int(n_grid) < 2:
        raise InputError(f"n_grid must be >= 2, got {n_grid!r}")
    delay = float(delay)
    if not (math.isfinite(delay) and delay >= 0.0):
        raise InputError(f"delay must be a number of samples >= 0, got {delay!r}")
    if delay and Ts is None:
        raise InputError("delay needs Ts (a delay of samples is a sampled loop's)")
    if Ts is not None:
        from mpadrc.linear.sampled import check_resolvable

        Ts = positive(Ts, "Ts")
        check_resolvable(Ts, omega0)
    kind, candidates, alternative = window_direction(Bm, direction)
    first = None
    for d in candidates:
        f = continuous_margin(Bm, p, omega0, d, A1=A1m, A0=A0m)
        ivs, _, grid, mr = scan_intervals(f, lo, hi, n_grid=n_grid, rtol=rtol)
        if first is None:
            first = (d, ivs, grid, mr)
        if ivs:
            break
    else:
        assert first is not None  # window_direction returns one candidate direction or more
        d, ivs, grid, mr = first
    ivs_s, rho = None, None
    if Ts is not None:
        fs = sampled_margin(Bm, p, omega0, d, Ts, A1=A1m, A0=A0m, delay=delay)
        ivs_s, _, _, r = scan_intervals(fs, lo, hi, n_grid=n_grid, rtol=rtol)
        rho = frozen(r + 1.0)
    sign = 1.0 if np.all(d > 0) else (-1.0 if np.all(d < 0) else None)
    return StabilityWindow(
        kind=kind,
        direction=frozen(d),
        intervals=ivs,
        intervals_sampled=ivs_s,
        grid=frozen(grid),
        max_real_part=frozen(mr),
        spectral_radius=rho,
        p=p,
        omega0=omega0,
        Ts=Ts,
        scan=(lo, hi),
        sign=sign,
        alternative=alternative,
        delay=delay,
    )
