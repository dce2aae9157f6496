r"""Reference trajectories ``q*(t)`` with their first two derivatives.

The controllers need ``r = q*``, ``r_dot`` and ``r_ddot``: the ADRC laws use
the reference and its derivatives (Eq. (15), Eq. (43) through ``E``), and the
augmented PD's computed-torque feed-forward ``M(q_d) q_d'' + C q_d' + N``
(Eq. (76)) needs ``q_d'`` and ``q_d''``.

Every reference has ``evaluate(t) -> ReferenceSignals(r, r_dot, r_ddot)``,
each ``(N, n)`` for ``N`` times and ``n`` axes (a named tuple, so it also unpacks as
``r, r_dot, r_ddot = ref.evaluate(t)``).

Compiled form
-------------
``ref.kernel_spec(t_end=None, dt=None, n=None)`` returns ``(kind, params)``
(``int``, C-contiguous float64 1-D array) for ``n`` axes (scalar fields
broadcast) for the numba function ``reference_kernel(kind, params, t, r, rd,
rdd)``, which writes the three n-vectors at time ``t`` without allocating:

=====  ============================  ===================================================
kind   reference                     ``params``
=====  ============================  ===================================================
0      :class:`ConstantReference`    ``[r0 (n)]``
1      :class:`SinusoidReference`    ``[A (n), f (n), phi (n), offset (n)]``
2      table                         ``[t0, dt, N, r (N x n), rd (N x n), rdd (N x n)]``
3      quintic segments              ``[K, t0 (K x n), T (K x n), q (K+1 x n)]``
=====  ============================  ===================================================

Kinds 0, 1 and 3 are exact; kind 2 (used by :class:`CallableReference`, which
needs ``t_end`` and ``dt``) interpolates each of ``r``, ``rd``, ``rdd``
linearly on its grid (held outside it), an ``O(dt^2)`` approximation.
Kind 3 (:class:`QuinticReference`, :class:`WaypointReference`,
:func:`minimum_jerk`) is ``K`` rest-to-rest quintic moves per axis, row-major
(segment ``k``, axis ``i`` at ``k n + i``): axis ``i`` holds ``q[0, i]``
before ``t0[0, i]``, moves from ``q[k, i]`` to ``q[k+1, i]`` over
``[t0[k, i], t0[k, i] + T[k, i])`` and holds ``q[k+1, i]`` until
``t0[k+1, i]``.  An unknown kind writes NaN.

Trajectories
------------
The quintic point-to-point move with zero velocity and acceleration at both
ends (Siciliano, Sciavicco, Villani & Oriolo, *Robotics: Modelling, Planning
and Control*, Springer 2009, Sec. 4.2.1; Lynch & Park, *Modern Robotics*,
Cambridge 2017, Sec. 9.2.2.1, fifth-order polynomial time scaling) is

.. math::
    q(t) = q_0 + (q_1 - q_0)\, s(\tau), \quad \tau = (t - t_0)/T, \quad
    s(\tau) = 10\tau^3 - 15\tau^4 + 6\tau^5,

with :math:`s' = 30\tau^2(1-\tau)^2` and :math:`s'' = 60\tau(1-\tau)(1-2\tau)`
(the factored forms, used here, are exactly zero at both ends), so
:math:`\dot q = \Delta q\, s'/T` and :math:`\ddot q = \Delta q\, s''/T^2`.
It is also the minimum-jerk point-to-point profile: the unique minimiser of
:math:`\int_0^T \dddot q^2\,dt` with rest at both ends (Flash & Hogan,
J. Neurosci. 5(7), 1688-1703, 1985: their solution for a movement without
via points).  Its peaks (derived here, not quoted from the books):
:math:`s'` is largest at :math:`\tau = 1/2`, :math:`s'(1/2) = 15/8`, and
:math:`|s''|` where :math:`s''' = 60 - 360\tau + 360\tau^2 = 0`, i.e.
:math:`\tau = 1/2 \mp 1/(2\sqrt3)`, where :math:`\tau(1-\tau) = 1/6` and
:math:`|1 - 2\tau| = 1/\sqrt3`: :math:`|s''|_{max} = 10/\sqrt3`.  Hence

.. math::
    |\dot q|_{max} = \frac{15}{8}\frac{|\Delta q|}{T}, \qquad
    |\ddot q|_{max} = \frac{10}{\sqrt3}\frac{|\Delta q|}{T^2},

and the shortest duration within ``v_max`` and ``a_max``
(:func:`quintic_duration`) is
:math:`T = \max(15|\Delta q|/(8 v_{max}),\ \sqrt{10|\Delta q|/(\sqrt3\, a_{max})})`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from mpadrc import _validate as _v
from mpadrc.errors import InputError

__all__ = [
    "REF_CONSTANT",
    "REF_SEGMENTS",
    "REF_SINUSOID",
    "REF_TABLE",
    "CallableReference",
    "ConstantReference",
    "QuinticReference",
    "ReferenceEnvelope",
    "ReferenceSignals",
    "SinusoidReference",
    "TrajectoryLimits",
    "WaypointReference",
    "minimum_jerk",
    "quintic_duration",
    "reference_kernel",
]

REF_CONSTANT = 0
REF_SINUSOID = 1
REF_TABLE = 2
REF_SEGMENTS = 3

_MAX_TABLE = 5_000_000


class ReferenceSignals(NamedTuple):
    """Reference and derivatives at ``N`` times, each ``(N, n)`` (plant units, per s, per s^2)."""

    r: np.ndarray
    r_dot: np.ndarray
    r_ddot: np.ndarray


class ReferenceEnvelope(NamedTuple):
    """Exact bounds of a reference over all time, each ``(n,)``: ``lo <= r <= hi``, ``|r_dot| <= v_peak``,
    ``|r_ddot| <= a_peak`` (plant units, per s, per s^2); every bound is attained."""

    lo: np.ndarray
    hi: np.ndarray
    v_peak: np.ndarray
    a_peak: np.ndarray


@njit(cache=True)
def reference_kernel(kind, params, t, r, rd, rdd):  # noqa: D417
    """Reference and derivatives at time ``t`` from a ``(kind, params)`` spec (compiled).

    Parameters
    ----------
    kind : int
        Reference kind (module docstring table).
    params : float64[:]
        From ``ref.kernel_spec(..., n=n)``.
    t : float
        Time, s.
    r, rd, rdd : float64[n]
        Receive ``q*``, ``q*'`` and ``q*''``; their length ``n`` is the
        number of axes the spec was built for.
    """
    n = r.shape[0]
    if kind == 0:
        for i in range(n):
            r[i] = params[i]
            rd[i] = 0.0
            rdd[i] = 0.0
    elif kind == 1:
        for i in range(n):
            amp = params[i]
            w = 2.0 * math.pi * params[n + i]
            arg = w * t + params[2 * n + i]
            s = math.sin(arg)
            c = math.cos(arg)
            r[i] = params[3 * n + i] + amp * s
            rd[i] = amp * w * c
            rdd[i] = -amp * w * w * s
    elif kind == 2:
        t0 = params[0]
        dt = params[1]
        m = int(params[2])
        x = (t - t0) / dt
        if x <= 0.0:
            j = 0
            frac = 0.0
        elif x >= m - 1:
            j = m - 2
            frac = 1.0
        else:
            j = int(math.floor(x))
            frac = x - j
        for i in range(n):
            lo = 3 + n * j + i
            hi = lo + n
            r[i] = params[lo] + frac * (params[hi] - params[lo])
            lo += n * m
            hi += n * m
            rd[i] = params[lo] + frac * (params[hi] - params[lo])
            lo += n * m
            hi += n * m
            rdd[i] = params[lo] + frac * (params[hi] - params[lo])
    elif kind == 3:
        m = int(params[0])
        base_t = 1
        base_T = 1 + m * n
        base_q = 1 + 2 * m * n
        for i in range(n):
            k = m - 1
            while k >= 0 and t < params[base_t + k * n + i]:
                k -= 1
            rd[i] = 0.0
            rdd[i] = 0.0
            if k < 0:
                r[i] = params[base_q + i]
                continue
            t0 = params[base_t + k * n + i]
            dur = params[base_T + k * n + i]
            qa = params[base_q + k * n + i]
            qb = params[base_q + (k + 1) * n + i]
            if t >= t0 + dur:  # arrived (also a zero-length segment of an axis that does not move)
                r[i] = qb
                continue
            tau = (t - t0) / dur
            u = 1.0 - tau
            dq = qb - qa
            r[i] = qa + dq * (tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau)))
            rd[i] = dq * (30.0 * tau * tau * u * u) / dur
            rdd[i] = dq * (60.0 * tau * u * (1.0 - 2.0 * tau)) / (dur * dur)
    else:
        for i in range(n):
            r[i] = np.nan
            rd[i] = np.nan
            rdd[i] = np.nan


def _spec(kind: int, values) -> tuple[int, np.ndarray]:
    return kind, np.ascontiguousarray(np.asarray(values, dtype=np.float64).ravel())


def _axes(n_fields: int, n: int | None, name: str) -> int:
    """The number of axes to produce: ``n`` if given (fields must have 1 or n entries), else the fields'."""
    if n is None:
        return n_fields
    n = _v.integer(n, "n", low=1)
    if n_fields not in (1, n):
        raise InputError(f"{name} has {n_fields} axes, the plant has {n}")
    return n


@dataclass(frozen=True)
class ConstantReference:
    """A constant set point ``q* = value`` (zero derivatives).

    Attributes
    ----------
    value : float or tuple of floats
        The set point, one entry per axis (rad, or m for a prismatic axis);
        a scalar is stored as a 1-tuple and applies to every axis of the
        plant it is run on.
    """

    value: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _v.floats(self.value, "value"))

    @property
    def n(self) -> int:
        """Number of axes given (1 for a scalar, which broadcasts)."""
        return len(self.value)

    def evaluate(self, t, n: int | None = None) -> ReferenceSignals:
        """``(r, 0, 0)`` at the times ``t``, each ``(N, n)`` (``n`` defaults to :attr:`n`)."""
        n = _axes(self.n, n, "ConstantReference")
        m = _v.times(t).size
        zeros = np.zeros((m, n))
        value = _v.broadcast(self.value, "value", n)
        return ReferenceSignals(np.tile(value, (m, 1)), zeros, zeros.copy())

    def kernel_spec(self, t_end: float | None = None, dt: float | None = None, n: int | None = None):
        """``(REF_CONSTANT, value)`` for ``n`` axes; ``t_end`` and ``dt`` are ignored."""
        n = _axes(self.n, n, "ConstantReference")
        return _spec(REF_CONSTANT, _v.broadcast(self.value, "value", n))

    def envelope(self, n: int | None = None) -> ReferenceEnvelope:
        """``(value, value, 0, 0)`` per axis, for ``n`` axes (default :attr:`n`)."""
        n = _axes(self.n, n, "ConstantReference")
        value = _v.broadcast(self.value, "value", n)
        return ReferenceEnvelope(value, value.copy(), np.zeros(n), np.zeros(n))


@dataclass(frozen=True)
class SinusoidReference:
    r"""Per-axis sinusoids ``q*_i(t) = o_i + A_i sin(2 pi f_i t + phi_i)``.

    Derivatives are exact: ``q*_i' = A_i w_i cos(.)`` and
    ``q*_i'' = -A_i w_i^2 sin(.)`` with ``w_i = 2 pi f_i``.

    Attributes
    ----------
    amplitude, frequency_hz, phase_rad, offset : float or tuple of floats
        One entry per axis, or a scalar used for every axis; the fields given
        as vectors must have the same length.  ``frequency_hz >= 0``.

    Examples
    --------
    >>> ref = SinusoidReference(0.5, 4.0, 0.0, 0.0)
    >>> float(ref.evaluate([0.0], n=2).r_dot[0, 1])  # A * 2 pi f
    12.566370614359172
    """

    amplitude: tuple[float, ...]
    frequency_hz: tuple[float, ...]
    phase_rad: tuple[float, ...] = (0.0,)
    offset: tuple[float, ...] = (0.0,)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "amplitude", _v.floats(self.amplitude, "amplitude"))
        set_(self, "frequency_hz", _v.floats(self.frequency_hz, "frequency_hz", nonnegative=True))
        set_(self, "phase_rad", _v.floats(self.phase_rad, "phase_rad"))
        set_(self, "offset", _v.floats(self.offset, "offset"))
        _v.common_length(self._fields(), "SinusoidReference")

    def _fields(self) -> tuple[tuple[float, ...], ...]:
        return (self.amplitude, self.frequency_hz, self.phase_rad, self.offset)

    @property
    def n(self) -> int:
        """Number of axes given (1 if every field is a scalar, which broadcasts)."""
        return _v.common_length(self._fields(), "SinusoidReference")

    def _arrays(self, n: int | None) -> tuple[np.ndarray, ...]:
        n = _axes(self.n, n, "SinusoidReference")
        names = ("amplitude", "frequency_hz", "phase_rad", "offset")
        return tuple(_v.broadcast(v, k, n) for k, v in zip(names, self._fields(), strict=True))

    def evaluate(self, t, n: int | None = None) -> ReferenceSignals:
        """Exact ``(r, r_dot, r_ddot)`` at the times ``t``, each ``(N, n)``."""
        t = _v.times(t)
        amp, f, phase, offset = self._arrays(n)
        w = 2.0 * np.pi * f
        arg = t[:, None] * w + phase
        s, c = np.sin(arg), np.cos(arg)
        return ReferenceSignals(offset + amp * s, amp * w * c, -amp * w * w * s)

    def kernel_spec(self, t_end: float | None = None, dt: float | None = None, n: int | None = None):
        """``(REF_SINUSOID, [A, f, phi, offset])`` for ``n`` axes; ``t_end`` and ``dt`` are ignored."""
        return _spec(REF_SINUSOID, np.concatenate(self._arrays(n)))

    def envelope(self, n: int | None = None) -> ReferenceEnvelope:
        """``o -/+ |A|``, ``|A| w``, ``|A| w^2`` for each of ``n`` axes (``f = 0``: ``o + A sin phi``)."""
        amp, f, phase, offset = self._arrays(n)
        w = 2.0 * np.pi * f
        still = f == 0.0
        a = np.abs(amp)
        lo = np.where(still, offset + amp * np.sin(phase), offset - a)
        hi = np.where(still, offset + amp * np.sin(phase), offset + a)
        return ReferenceEnvelope(lo, hi, a * w, a * w * w)


def _d1(f, t, h):
    # fourth-order central difference, error h^4 f^(5) / 30
    return (f(t - 2 * h) - 8.0 * f(t - h) + 8.0 * f(t + h) - f(t + 2 * h)) / (12.0 * h)


def _d2(f, t, h):
    # fourth-order central difference, error h^4 f^(6) / 90
    return (-f(t - 2 * h) + 16.0 * f(t - h) - 30.0 * f(t) + 16.0 * f(t + h) - f(t + 2 * h)) / (12.0 * h * h)


@dataclass(frozen=True)
class CallableReference:
    r"""A user-given reference; missing derivatives by finite differences.

    Each callable takes a 1-D float64 array of ``N`` times (s) and returns an
    ``(N, n)`` array, ``n`` the plant's number of axes (an ``(N,)`` array is
    one axis).  If ``r_dot`` is omitted it is computed from ``r``, and
    if ``r_ddot`` is omitted it is computed from ``r_dot`` when that was
    given, else from ``r``, by fourth-order central differences with step
    ``h = fd_step_s``:

    .. math::
        f' \approx \frac{f_{-2} - 8 f_{-1} + 8 f_{1} - f_{2}}{12 h}, \qquad
        f'' \approx \frac{-f_{-2} + 16 f_{-1} - 30 f_0 + 16 f_1 - f_2}{12 h^2},

    with truncation errors ``h^4 |f^(5)|/30`` and ``h^4 |f^(6)|/90`` and
    round-off about ``eps |f| / h`` and ``eps |f| / h^2``.  For a sinusoid of
    amplitude A and period P the relative errors are about ``(2 pi h/P)^4/30``
    and ``(2 pi h/P)^4/90``: the default ``h = 1e-3`` s gives below ``1e-7``
    for periods of 0.1 s and longer.  Take ``h`` about ``P_min/100`` for
    faster signals.  ``r`` must accept times ``2 h`` outside the range asked
    for.

    Attributes
    ----------
    r : callable
        ``r(t) -> (N, n)``, in the plant's units.
    r_dot, r_ddot : callable, optional
        Exact derivatives if known.
    fd_step_s : float
        Finite-difference step ``h`` (> 0), s.
    """

    r: Callable[[np.ndarray], np.ndarray]
    r_dot: Callable[[np.ndarray], np.ndarray] | None = None
    r_ddot: Callable[[np.ndarray], np.ndarray] | None = None
    fd_step_s: float = 1e-3

    def __post_init__(self) -> None:
        if not callable(self.r):
            raise InputError(f"r must be callable, got {self.r!r}")
        for name in ("r_dot", "r_ddot"):
            value = getattr(self, name)
            if value is not None and not callable(value):
                raise InputError(f"{name} must be callable or None, got {value!r}")
        object.__setattr__(self, "fd_step_s", _v.real(self.fd_step_s, "fd_step_s", positive=True))

    @staticmethod
    def _checked(name: str, fn, t: np.ndarray, n: int | None) -> np.ndarray:
        try:
            out = np.asarray(fn(t), dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"{name}(t) must return a real array of shape ({t.size}, n)") from None
        if out.ndim == 1 and out.shape[0] == t.size:
            out = out[:, None]
        if out.ndim != 2 or out.shape[0] != t.size or (n is not None and out.shape[1] != n):
            want = "n" if n is None else str(n)
            raise InputError(f"{name}(t) must return shape ({t.size}, {want}), got {out.shape}")
        if not np.all(np.isfinite(out)):
            raise InputError(f"{name}(t) returned NaN or inf")
        return out

    def evaluate(self, t, n: int | None = None) -> ReferenceSignals:
        """``(r, r_dot, r_ddot)`` at the times ``t``, each ``(N, n)`` (``n`` checked if given)."""
        t = _v.times(t)
        h = self.fd_step_s

        def r_fn(x):
            return self._checked("r", self.r, x, n)

        r = r_fn(t)
        rd_fn: Callable[[np.ndarray], np.ndarray] | None
        if self.r_dot is not None:

            def rd_fn(x: np.ndarray) -> np.ndarray:
                return self._checked("r_dot", self.r_dot, x, n)

            rd = rd_fn(t)
        else:
            rd_fn = None
            rd = _d1(r_fn, t, h)
        if self.r_ddot is not None:
            rdd = self._checked("r_ddot", self.r_ddot, t, n)
        elif rd_fn is not None:
            rdd = _d1(rd_fn, t, h)
        else:
            rdd = _d2(r_fn, t, h)
        return ReferenceSignals(r, rd, rdd)

    def kernel_spec(self, t_end: float | None = None, dt: float | None = None, n: int | None = None):
        """``(REF_TABLE, table)`` on the grid ``0, dt, ..., >= t_end``.

        Parameters
        ----------
        t_end : float
            Last time needed (> 0), s.
        dt : float
            Table spacing (> 0), s; the interpolation error is ``O(dt^2)``.
        n : int, optional
            Number of axes the callables must return.
        """
        if t_end is None or dt is None:
            raise InputError("CallableReference.kernel_spec needs t_end and dt (a table grid)")
        t_end = _v.real(t_end, "t_end", positive=True)
        dt = _v.real(dt, "dt", positive=True)
        m = int(math.ceil(t_end / dt - 1e-9)) + 1
        if m > _MAX_TABLE:
            raise InputError(f"t_end/dt = {t_end}/{dt} needs {m} samples, more than {_MAX_TABLE}")
        m = max(m, 2)
        grid = dt * np.arange(m)
        sig = self.evaluate(grid, n)
        return _spec(REF_TABLE, np.concatenate([[0.0, dt, m], sig.r.ravel(), sig.r_dot.ravel(), sig.r_ddot.ravel()]))


# ---------------------------------------------------------------------------- quintic trajectories
#: ``|s'|_max = 15/8`` and ``|s''|_max = 10/sqrt(3)`` of the quintic ``s(tau)`` (module docstring).
_V_PEAK = 15.0 / 8.0
_A_PEAK = 10.0 / math.sqrt(3.0)


def _peak_velocity(distance: np.ndarray, duration: np.ndarray) -> np.ndarray:
    """``15/8 |dq| / T`` (0 for a segment of zero length, which does not move)."""
    d = np.abs(distance)
    return np.where(duration > 0.0, _V_PEAK * d / np.where(duration > 0.0, duration, 1.0), 0.0)


def _peak_acceleration(distance: np.ndarray, duration: np.ndarray) -> np.ndarray:
    """``10/sqrt(3) |dq| / T^2`` (0 for a segment of zero length)."""
    d = np.abs(distance)
    safe = np.where(duration > 0.0, duration, 1.0)
    return np.where(duration > 0.0, _A_PEAK * d / (safe * safe), 0.0)


def quintic_duration(distance: float, v_max: float | None = None, a_max: float | None = None) -> float:
    r"""The shortest duration ``T`` of a quintic rest-to-rest move of ``distance`` within ``v_max`` and ``a_max``.

    From the peaks derived in the module docstring (of the quintic of
    Lynch & Park, *Modern Robotics*, Sec. 9.2.2.1): ``15/8 |dq|/T <= v_max`` and
    ``10/sqrt(3) |dq|/T^2 <= a_max`` give

    .. math:: T = \max\left(\frac{15 |\Delta q|}{8 v_{max}},\
              \sqrt{\frac{10 |\Delta q|}{\sqrt3\, a_{max}}}\right),

    and one bound binds (equality) at that ``T``.  The returned value is
    rounded up to the next floats until the peaks, computed as
    :class:`TrajectoryLimits` computes them, do not exceed the limits, so
    ``T`` is feasible exactly and ``T (1 - 1e-9)`` is not.

    Parameters
    ----------
    distance : float
        ``q1 - q0`` (either sign), plant units.
    v_max, a_max : float, optional
        Velocity and acceleration limits (> 0); at least one.

    Returns
    -------
    float
        ``T`` in s; 0 for ``distance = 0``.

    Examples
    --------
    >>> quintic_duration(1.0, v_max=1.875)  # the velocity bound binds: T = 15/8 / 1.875
    1.0
    """
    d = abs(_v.real(distance, "distance"))
    if v_max is None and a_max is None:
        raise InputError("quintic_duration needs v_max or a_max (or both)")
    v = None if v_max is None else _v.real(v_max, "v_max", positive=True)
    a = None if a_max is None else _v.real(a_max, "a_max", positive=True)
    if d == 0.0:
        return 0.0
    T = 0.0
    if v is not None:
        T = max(T, _V_PEAK * d / v)
    if a is not None:
        T = max(T, math.sqrt(_A_PEAK * d / a))
    if not math.isfinite(T) or T <= 0.0:
        raise InputError(f"no finite duration moves {d} within v_max = {v_max}, a_max = {a_max}")
    for _ in range(64):  # a few ulps at most
        dd, TT = np.array([d]), np.array([T])
        if (v is None or _peak_velocity(dd, TT)[0] <= v) and (a is None or _peak_acceleration(dd, TT)[0] <= a):
            return T
        T = math.nextafter(T, math.inf)
    raise AssertionError(f"quintic_duration did not converge for d={d}, v={v}, a={a}")  # pragma: no cover


class _Segments(NamedTuple):
    """``K`` quintic moves per axis: starts ``t0 (K, n)``, durations ``T (K, n)``, points ``q (K+1, n)``."""

    t0: np.ndarray
    T: np.ndarray
    q: np.ndarray


def _check_segments(seg: _Segments, name: str) -> None:
    """Durations >= 0 (0 only where the axis does not move) and each move ending before the next starts."""
    dq = np.diff(seg.q, axis=0)
    if np.any(seg.T < 0.0):
        raise InputError(f"{name}: durations must be >= 0, got {seg.T.tolist()}")
    still = (seg.T == 0.0) & (dq != 0.0)
    if np.any(still):
        k, i = (int(x) for x in np.argwhere(still)[0])
        raise InputError(f"{name}: segment {k} moves axis {i} by {dq[k, i]:g} in zero time (a duration must be > 0)")
    end = seg.t0[:-1] + seg.T[:-1]
    late = end > seg.t0[1:]
    if np.any(late):
        k, i = (int(x) for x in np.argwhere(late)[0])
        raise InputError(
            f"{name}: segment {k} of axis {i} ends at {end[k, i]:g} s, after segment {k + 1} starts "
            f"({seg.t0[k + 1, i]:g} s): start times must increase by at least the durations"
        )


def _evaluate_segments(seg: _Segments, t: np.ndarray) -> ReferenceSignals:
    """The segments at the times ``t`` (NumPy; the same formulas as kind 3 of :func:`reference_kernel`)."""
    tt = t[:, None]
    r = np.tile(seg.q[0], (t.size, 1))
    rd = np.zeros_like(r)
    rdd = np.zeros_like(r)
    for k in range(seg.t0.shape[0]):
        t0, dur, qa, qb = seg.t0[k], seg.T[k], seg.q[k], seg.q[k + 1]
        started = tt >= t0
        arrived = started & (tt >= t0 + dur)
        moving = started & ~arrived
        safe = np.where(dur > 0.0, dur, 1.0)
        tau = np.where(moving, (tt - t0) / safe, 0.0)
        u = 1.0 - tau
        dq = qb - qa
        s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
        r = np.where(arrived, qb, np.where(moving, qa + dq * s, r))
        rd = np.where(started, np.where(moving, dq * (30.0 * tau * tau * u * u) / safe, 0.0), rd)
        rdd = np.where(started, np.where(moving, dq * (60.0 * tau * u * (1.0 - 2.0 * tau)) / (safe * safe), 0.0), rdd)
    return ReferenceSignals(r, rd, rdd)


def _segments_spec(seg: _Segments) -> tuple[int, np.ndarray]:
    K = seg.t0.shape[0]
    return _spec(REF_SEGMENTS, np.concatenate([[float(K)], seg.t0.ravel(), seg.T.ravel(), seg.q.ravel()]))


def _segments_envelope(seg: _Segments) -> ReferenceEnvelope:
    """Exact: ``s`` is monotone on ``[0, 1]``, so each move stays between its end points."""
    dq = np.diff(seg.q, axis=0)
    return ReferenceEnvelope(
        seg.q.min(axis=0),
        seg.q.max(axis=0),
        _peak_velocity(dq, seg.T).max(axis=0),
        _peak_acceleration(dq, seg.T).max(axis=0),
    )


@dataclass(frozen=True)
class QuinticReference:
    r"""Per-axis quintic rest-to-rest move ``start -> goal`` over ``[t0, t0 + T]`` (the minimum-jerk profile).

    ``q*(t) = q0 + (q1 - q0) s((t - t0)/T)``, ``s = 10 tau^3 - 15 tau^4 + 6 tau^5``
    (Siciliano et al. 2009, Sec. 4.2.1; Lynch & Park 2017, Sec. 9.2.2.1;
    Flash & Hogan 1985: the minimum-jerk point-to-point move), with exact
    derivatives (module docstring): velocity and acceleration are zero at
    ``t0`` and ``t0 + T``; ``q0`` is held before ``t0`` and ``q1`` after
    ``t0 + T``.  Compiled as kind 3 (one segment).

    Attributes
    ----------
    start, goal : float or tuple of floats
        ``q0`` and ``q1`` per axis (rad, or m for a prismatic axis).
    duration_s : float or tuple of floats
        ``T`` per axis, s: > 0, or 0 on an axis that does not move.
    t0_s : float or tuple of floats
        Start time per axis, s.

    All fields are one entry per axis or a scalar used for every axis; the
    fields given as vectors have the same length.  :meth:`from_limits` picks
    the shortest ``T`` within velocity and acceleration limits.

    Examples
    --------
    >>> ref = QuinticReference(0.0, 1.0, 2.0, t0_s=1.0)
    >>> sig = ref.evaluate([1.0, 2.0, 3.0])
    >>> sig.r[:, 0].tolist(), float(sig.r_dot[1, 0])  # mid-move: 15/8 * 1/2
    ([0.0, 0.5, 1.0], 0.9375)
    """

    start: tuple[float, ...]
    goal: tuple[float, ...]
    duration_s: tuple[float, ...]
    t0_s: tuple[float, ...] = (0.0,)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "start", _v.floats(self.start, "start"))
        set_(self, "goal", _v.floats(self.goal, "goal"))
        set_(self, "duration_s", _v.floats(self.duration_s, "duration_s", nonnegative=True))
        set_(self, "t0_s", _v.floats(self.t0_s, "t0_s"))
        _check_segments(self._segments(self.n), "QuinticReference")

    def _fields(self) -> tuple[tuple[float, ...], ...]:
        return (self.start, self.goal, self.duration_s, self.t0_s)

    @property
    def n(self) -> int:
        """Number of axes given (1 if every field is a scalar, which broadcasts)."""
        return _v.common_length(self._fields(), "QuinticReference")

    def _segments(self, n: int | None) -> _Segments:
        n = _axes(self.n, n, "QuinticReference")
        q0 = _v.broadcast(self.start, "start", n)
        q1 = _v.broadcast(self.goal, "goal", n)
        T = _v.broadcast(self.duration_s, "duration_s", n)
        t0 = _v.broadcast(self.t0_s, "t0_s", n)
        return _Segments(t0[None, :], T[None, :], np.stack([q0, q1]))

    @classmethod
    def from_limits(
        cls,
        start,
        goal,
        limits: TrajectoryLimits,
        t0_s=0.0,
        synchronise: bool = True,
    ) -> QuinticReference:
        """The quickest quintic move within ``limits`` (:func:`quintic_duration` per axis).

        Parameters
        ----------
        start, goal : float or sequence of floats
            ``q0`` and ``q1`` (a scalar broadcasts to the limits' or the other field's axes).
        limits : TrajectoryLimits
            ``v_max`` and/or ``a_max`` set the durations; the move is then
            checked against all the limits (:meth:`TrajectoryLimits.check`).
        t0_s : float or sequence of floats
            Start time(s), s.
        synchronise : bool
            True: every axis takes the longest axis' ``T`` (all arrive
            together); False: each axis its own shortest ``T``.
        """
        if not isinstance(limits, TrajectoryLimits):
            raise InputError(f"limits must be a TrajectoryLimits, got {type(limits).__name__}")
        q0 = _v.floats(start, "start")
        q1 = _v.floats(goal, "goal")
        t0 = _v.floats(t0_s, "t0_s")
        n = _v.common_length((q0, q1, t0, *limits._fields()), "QuinticReference.from_limits")
        a, b = _v.broadcast(q0, "start", n), _v.broadcast(q1, "goal", n)
        T = limits._durations(b - a, n)
        if synchronise:
            T = np.full(n, T.max())
        ref = cls(tuple(a), tuple(b), tuple(T), t0)
        limits.check(ref, n)
        return ref

    def evaluate(self, t, n: int | None = None) -> ReferenceSignals:
        """Exact ``(r, r_dot, r_ddot)`` at the times ``t``, each ``(N, n)``."""
        return _evaluate_segments(self._segments(n), _v.times(t))

    def kernel_spec(self, t_end: float | None = None, dt: float | None = None, n: int | None = None):
        """``(REF_SEGMENTS, [1, t0, T, q0, q1])`` for ``n`` axes; ``t_end`` and ``dt`` are ignored."""
        return _segments_spec(self._segments(n))

    def envelope(self, n: int | None = None) -> ReferenceEnvelope:
        """The end points and the peaks ``15/8 |dq|/T``, ``10/sqrt(3) |dq|/T^2`` for each of ``n`` axes."""
        return _segments_envelope(self._segments(n))


def _rows(value: Any, name: str) -> tuple[tuple[float, ...], ...]:
    """A sequence of per-axis rows (each a number or a vector) as a tuple of float tuples."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) == 0:
        raise InputError(f"{name} must be a non-empty list (one entry per point or segment), got {value!r}")
    return tuple(_v.floats(row, f"{name}[{k}]") for k, row in enumerate(value))


@dataclass(frozen=True)
class WaypointReference:
    """A sequence of quintic rest-to-rest moves through waypoints, with holds (dwell) between them.

    Move ``k`` goes from ``points[k]`` to ``points[k+1]`` starting at
    ``start_times_s[k]`` and taking ``durations_s[k]`` (each move the quintic
    of :class:`QuinticReference`: zero velocity and acceleration at every
    waypoint); the reference holds ``points[0]`` before the first start,
    and each waypoint from its arrival to the next start.  Compiled as kind 3
    (``K`` segments).

    Attributes
    ----------
    points : sequence of (float or tuple of floats)
        ``K + 1`` waypoints, each an n-vector or a scalar used for every axis.
    start_times_s : sequence of floats
        ``K`` start times, s, strictly increasing.
    durations_s : sequence of (float or tuple of floats)
        ``K`` durations, each a number or one per axis (s, > 0; 0 on an axis
        that does not move); each move ends no later than the next starts.

    Examples
    --------
    >>> ref = WaypointReference([0.0, 1.0, -1.0], start_times_s=[0.0, 3.0], durations_s=[2.0, 2.0])
    >>> ref.evaluate([2.5, 4.0, 9.0]).r[:, 0].tolist()  # dwell at 1, mid-move, arrived
    [1.0, 0.0, -1.0]
    """

    points: tuple[tuple[float, ...], ...]
    start_times_s: tuple[float, ...]
    durations_s: tuple[tuple[float, ...], ...]

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "points", _rows(self.points, "points"))
        set_(self, "start_times_s", _v.floats(self.start_times_s, "start_times_s"))
        set_(self, "durations_s", _rows(self.durations_s, "durations_s"))
        K = len(self.start_times_s)
        if len(self.points) != K + 1:
            raise InputError(f"points has {len(self.points)} waypoints; {K} start times need {K + 1} (one more)")
        if len(self.durations_s) != K:
            raise InputError(f"durations_s has {len(self.durations_s)} entries; {K} start times need {K}")
        if any(b <= a for a, b in zip(self.start_times_s, self.start_times_s[1:], strict=False)):
            raise InputError(f"start_times_s must be strictly increasing, got {list(self.start_times_s)}")
        _check_segments(self._segments(self.n), "WaypointReference")

    @property
    def n(self) -> int:
        """Number of axes given (1 if every row is a scalar, which broadcasts)."""
        return _v.common_length((*self.points, *self.durations_s), "WaypointReference")

    @property
    def n_moves(self) -> int:
        """Number of moves ``K``."""
        return len(self.start_times_s)

    def _segments(self, n: int | None) -> _Segments:
        n = _axes(self.n, n, "WaypointReference")
        q = np.stack([_v.broadcast(p, f"points[{k}]", n) for k, p in enumerate(self.points)])
        T = np.stack([_v.broadcast(d, f"durations_s[{k}]", n) for k, d in enumerate(self.durations_s)])
        t0 = np.repeat(np.asarray(self.start_times_s, dtype=float)[:, None], n, axis=1)
        return _Segments(t0, T, q)

    def evaluate(self, t, n: int | None = None) -> ReferenceSignals:
        """Exact ``(r, r_dot, r_ddot)`` at the times ``t``, each ``(N, n)``."""
        return _evaluate_segments(self._segments(n), _v.times(t))

    def kernel_spec(self, t_end: float | None = None, dt: float | None = None, n: int | None = None):
        """``(REF_SEGMENTS, [K, t0, T, q])`` for ``n`` axes; ``t_end`` and ``dt`` are ignored."""
        return _segments_spec(self._segments(n))

    def envelope(self, n: int | None = None) -> ReferenceEnvelope:
        """The waypoints' range and the moves' largest peak velocity and acceleration, for each of ``n`` axes."""
        return _segments_envelope(self._segments(n))


def minimum_jerk(
    points,
    limits: TrajectoryLimits,
    t0_s: float = 0.0,
    dwell_s: float = 0.0,
    synchronise: bool = True,
) -> WaypointReference:
    """Minimum-jerk rest-to-rest moves through waypoints, each as quick as ``limits`` allow.

    Each move is the minimum-jerk point-to-point profile, the quintic
    (Flash & Hogan 1985; module docstring), with the shortest duration of
    :func:`quintic_duration` for its distance on each axis.  The waypoints
    are stops (zero velocity), not the via points of Flash & Hogan's
    multi-point solution, which pass through them moving.

    Parameters
    ----------
    points : sequence of (float or sequence of floats)
        ``K + 1 >= 2`` waypoints (n-vectors, or scalars used for every axis).
    limits : TrajectoryLimits
        ``v_max`` and/or ``a_max`` (at least one) set the durations; the
        result is checked against all the limits (positions too).
    t0_s : float
        Start of the first move, s.
    dwell_s : float
        Hold at each intermediate waypoint, s (>= 0).
    synchronise : bool
        True: in each move every axis takes the longest axis' ``T`` (all
        arrive together, the path is a straight line in joint space); False:
        each axis its own shortest ``T``, the next move starting when the
        slowest has arrived (plus ``dwell_s``).

    Returns
    -------
    WaypointReference
    """
    if not isinstance(limits, TrajectoryLimits):
        raise InputError(f"limits must be a TrajectoryLimits, got {type(limits).__name__}")
    rows = _rows(points, "points")
    if len(rows) < 2:
        raise InputError(f"points needs at least 2 waypoints, got {len(rows)}")
    start = _v.real(t0_s, "t0_s")
    dwell = _v.real(dwell_s, "dwell_s", nonnegative=True)
    n = _v.common_length((*rows, *limits._fields()), "minimum_jerk")
    q = np.stack([_v.broadcast(p, f"points[{k}]", n) for k, p in enumerate(rows)])
    starts, durations = [], []
    for k in range(len(rows) - 1):
        T = limits._durations(q[k + 1] - q[k], n)
        if synchronise:
            T = np.full(n, T.max())
        starts.append(start)
        durations.append(tuple(float(x) for x in T))
        start = start + float(T.max()) + dwell
        if k + 1 < len(rows) - 1 and start <= starts[-1]:  # a move of zero length and no dwell
            start = math.nextafter(starts[-1], math.inf)
    ref = WaypointReference(tuple(tuple(float(x) for x in row) for row in q), tuple(starts), tuple(durations))
    limits.check(ref, n)
    return ref


@dataclass(frozen=True)
class TrajectoryLimits:
    """Per-axis bounds a reference must keep: positions, peak velocity, peak acceleration.

    :meth:`check` compares a reference's exact :class:`ReferenceEnvelope`
    (its ``envelope(n)``) with the bounds and raises
    :class:`~mpadrc.errors.InputError` naming the axis and the bound;
    :meth:`from_plant` takes the positions (and ``qd_max`` if given) from the
    plant's working range (:class:`mpadrc.plants.protocol.WorkingRange`: the
    box the analysis sweeps and certifies).  No plant declares an
    acceleration limit, so ``a_max`` is always explicit.

    Attributes
    ----------
    q_lo, q_hi : tuple of floats or None
        Position bounds per axis (a scalar broadcasts); None: unbounded.
    v_max, a_max : tuple of floats or None
        Bounds on ``|r_dot|`` and ``|r_ddot|`` (> 0); None: unbounded.
    axis_names : tuple of str or None
        For messages (:meth:`from_plant` takes the plant's).
    """

    q_lo: tuple[float, ...] | None = None
    q_hi: tuple[float, ...] | None = None
    v_max: tuple[float, ...] | None = None
    a_max: tuple[float, ...] | None = None
    axis_names: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name in ("q_lo", "q_hi"):
            value = getattr(self, name)
            if value is not None:
                set_(self, name, _v.floats(value, name))
        for name in ("v_max", "a_max"):
            value = getattr(self, name)
            if value is not None:
                set_(self, name, _v.floats(value, name, positive=True))
        n = _v.common_length(self._fields(), "TrajectoryLimits")
        if self.q_lo is not None and self.q_hi is not None:
            lo, hi = _v.broadcast(self.q_lo, "q_lo", n), _v.broadcast(self.q_hi, "q_hi", n)
            if np.any(lo > hi):
                raise InputError(f"TrajectoryLimits: q_lo must be <= q_hi, got {lo.tolist()} > {hi.tolist()}")
        if self.axis_names is not None:
            set_(self, "axis_names", tuple(str(x) for x in self.axis_names))

    def _fields(self) -> tuple[tuple[float, ...], ...]:
        return tuple(f for f in (self.q_lo, self.q_hi, self.v_max, self.a_max) if f is not None)

    @classmethod
    def from_plant(cls, plant: Any, v_max=None, a_max=None) -> TrajectoryLimits:
        """The plant's working range (``q_lo``, ``q_hi``, and ``qd_max`` unless ``v_max`` is given) and ``a_max``.

        Parameters
        ----------
        plant : Plant
            Any plant of the protocol (its ``working_range`` and ``axis_names``).
        v_max, a_max : float or sequence of floats, optional
            Velocity and acceleration bounds (> 0); ``v_max`` defaults to the
            working range's ``qd_max`` (None if it has none).
        """
        wr = getattr(plant, "working_range", None)
        if wr is None or not hasattr(wr, "q_lo"):
            raise InputError(f"the plant {type(plant).__name__} has no working_range: give the limits explicitly")
        if v_max is None and wr.qd_max is not None:
            v_max = tuple(float(x) for x in wr.qd_max)
        names = getattr(plant, "axis_names", None)
        return cls(
            q_lo=tuple(float(x) for x in wr.q_lo),
            q_hi=tuple(float(x) for x in wr.q_hi),
            v_max=v_max,
            a_max=a_max,
            axis_names=None if names is None else tuple(names),
        )

    def _axis(self, i: int) -> str:
        if self.axis_names is not None and i < len(self.axis_names):
            return f"axis {i} ({self.axis_names[i]})"
        return f"axis {i}"

    def _durations(self, distance: np.ndarray, n: int) -> np.ndarray:
        """:func:`quintic_duration` per axis with this ``v_max`` / ``a_max``."""
        if self.v_max is None and self.a_max is None:
            raise InputError("TrajectoryLimits: choosing durations needs v_max or a_max (or both)")
        v = None if self.v_max is None else _v.broadcast(self.v_max, "v_max", n)
        a = None if self.a_max is None else _v.broadcast(self.a_max, "a_max", n)
        return np.array(
            [quintic_duration(distance[i], None if v is None else v[i], None if a is None else a[i]) for i in range(n)]
        )

    def check(self, reference: Any, n: int | None = None) -> None:
        """Raise InputError unless ``reference`` stays within every bound on every axis (exact comparison).

        Parameters
        ----------
        reference : reference with ``envelope(n)``
            :class:`ConstantReference`, :class:`SinusoidReference`,
            :class:`QuinticReference`, :class:`WaypointReference` (a
            :class:`CallableReference` has no closed-form envelope: an InputError).
        n : int, optional
            Number of axes (default: the reference's and the limits' common length).
        """
        envelope = getattr(reference, "envelope", None)
        if envelope is None:
            raise InputError(
                f"{type(reference).__name__} has no closed-form envelope to check against limits; "
                "check its samples yourself"
            )
        if n is None:
            n = _v.common_length((tuple(range(reference.n)), *self._fields()), "TrajectoryLimits.check")
        env = envelope(n)
        what = type(reference).__name__
        checks = (
            ("q_lo", env.lo, lambda x, b: x < b, "goes down to", "below"),
            ("q_hi", env.hi, lambda x, b: x > b, "goes up to", "above"),
            ("v_max", env.v_peak, lambda x, b: x > b, "has peak velocity", "above"),
            ("a_max", env.a_peak, lambda x, b: x > b, "has peak acceleration", "above"),
        )
        bounds = {name: _v.broadcast(getattr(self, name), name, n) for name, *_ in checks if getattr(self, name)}
        for i in range(n):  # the first axis out of its limits, positions before rates
            for name, got, bad, verb, side in checks:
                bound = bounds.get(name)
                if bound is not None and bad(got[i], bound[i]):
                    raise InputError(
                        f"{what} leaves the limits: {self._axis(i)} {verb} {float(got[i])!r}, "
                        f"{side} {name} = {float(bound[i])!r}"
                    )
