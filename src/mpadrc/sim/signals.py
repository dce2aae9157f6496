r"""Wind profiles and measurement noise for the simulations (paper Sec. 7).

In both of the paper's simulations "a wind velocity is considered as an input
disturbance (see Figure 9), and white noise is introduced as a measurement
noise (Figure 10)".  Both are shown only as figures, so every profile below
is an assumption, documented as such, with its parameters exposed.

Wind profiles
-------------
Each profile is a small frozen dataclass and a deterministic function of
time: ``profile(t)`` (or ``profile.velocity(t)``) takes a scalar or an array
of ``N`` times (s) and returns the wind in **world axes** (m/s) as an
``(N, 3)`` float64 array (the ``V_i = [V_ix, V_iy, V_iz]`` of Appendix A,
world Z pointing down):

* :class:`NoWind` -- still air;
* :class:`ConstantWind` -- a steady velocity;
* :class:`OneMinusCosineGust` -- a discrete ``1 - cos`` gust on a base;
* :class:`GustyWind` -- a smooth mean-plus-sinusoids profile in the spirit
  of Figure 9;
* :class:`TurbulentWind` -- seeded Dryden-like turbulence, tabulated;
* :class:`TabulatedWind` -- any sampled record, linearly interpolated.

Compiled form (one mechanism for every profile)
-----------------------------------------------
``profile.kernel_spec()`` returns ``(kind, params)``: an ``int`` and a
C-contiguous ``float64`` 1-D array.  The numba function
``wind_kernel(kind, params, t, out)`` writes the wind at time ``t`` (float)
into ``out`` (float64[3]) without allocating, and equals ``profile(t)`` to
round-off.  Kinds and parameter layouts:

=====  ==========================  =================================================
kind   profile                     ``params``
=====  ==========================  =================================================
0      :class:`NoWind`             ``[]`` (any array; ignored)
1      :class:`ConstantWind`       ``[vx, vy, vz]``
2      :class:`OneMinusCosineGust` ``[ax, ay, az, start, duration, bx, by, bz]``
3      :class:`GustyWind`          ``[mx, my, mz, K, f_1..f_K, A (K x 3), phi (K x 3)]``
4      table (turbulence, record)  ``[t0, dt, N, v (N x 3, row-major)]``
=====  ==========================  =================================================

An unknown ``kind`` writes NaN, which the engine's divergence check catches.
A table is held at its first/last sample outside ``[t0, t0 + (N-1) dt]``.

Measurement noise
-----------------
:class:`WhiteNoise` draws independent Gaussian samples, ``(count, n)`` for a
plant with ``n`` axes, from ``numpy.random.default_rng(seed)``; ``std`` (a
scalar or one per axis) is the standard deviation of the noise added to each
measured coordinate once per controller sample (see the class).  The engine
pre-draws the samples it needs, so runs are bit-identical for a seed
whatever the compiled code does.  Wind profiles are world-axis 3-vectors and
apply only to plants with aerodynamics (``PlantKernel.n_wind``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy.signal import lfilter

from mpadrc import _validate as _v
from mpadrc.errors import InputError

__all__ = [
    "WIND_CONSTANT",
    "WIND_NONE",
    "WIND_ONE_MINUS_COSINE",
    "WIND_SINES",
    "WIND_TABLE",
    "ConstantWind",
    "GustyWind",
    "NoWind",
    "OneMinusCosineGust",
    "TabulatedWind",
    "TurbulentWind",
    "WhiteNoise",
    "WindProfile",
    "wind_kernel",
]

WIND_NONE = 0
WIND_CONSTANT = 1
WIND_ONE_MINUS_COSINE = 2
WIND_SINES = 3
WIND_TABLE = 4

_MAX_TABLE = 20_000_000  # samples; 480 MB of float64 at 3 axes, a typo guard


@njit(cache=True)
def wind_kernel(kind, params, t, out):  # noqa: D417
    """Wind at time ``t`` from a ``(kind, params)`` spec (compiled, no allocation).

    Parameters
    ----------
    kind : int
        Profile kind (module docstring table).
    params : float64[:]
        Parameter array of that kind, from ``profile.kernel_spec()``.
    t : float
        Time, s.
    out : float64[3]
        Receives the world-axis wind, m/s.
    """
    if kind == 0:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
    elif kind == 1:
        out[0] = params[0]
        out[1] = params[1]
        out[2] = params[2]
    elif kind == 2:
        start = params[3]
        duration = params[4]
        shape = 0.0
        if start <= t <= start + duration:
            shape = 0.5 * (1.0 - math.cos(2.0 * math.pi * (t - start) / duration))
        for i in range(3):
            out[i] = params[5 + i] + params[i] * shape
    elif kind == 3:
        n = int(params[3])
        out[0] = params[0]
        out[1] = params[1]
        out[2] = params[2]
        for k in range(n):
            phase = 2.0 * math.pi * params[4 + k] * t
            for i in range(3):
                amp = params[4 + n + 3 * k + i]
                phi = params[4 + 4 * n + 3 * k + i]
                out[i] += amp * math.sin(phase + phi)
    elif kind == 4:
        t0 = params[0]
        dt = params[1]
        n = int(params[2])
        s = (t - t0) / dt
        if s <= 0.0:
            for i in range(3):
                out[i] = params[3 + i]
        elif s >= n - 1:
            for i in range(3):
                out[i] = params[3 + 3 * (n - 1) + i]
        else:
            j = int(math.floor(s))
            frac = s - j
            for i in range(3):
                lo = params[3 + 3 * j + i]
                hi = params[3 + 3 * (j + 1) + i]
                out[i] = lo + frac * (hi - lo)
    else:
        out[0] = np.nan
        out[1] = np.nan
        out[2] = np.nan


class WindProfile:
    """Common interface of the wind profiles (not instantiated directly)."""

    def velocity(self, t) -> np.ndarray:  # pragma: no cover - overridden
        """World-axis wind (m/s), shape ``(N, 3)``, at the times ``t`` (s)."""
        raise NotImplementedError

    def kernel_spec(self) -> tuple[int, np.ndarray]:  # pragma: no cover - overridden
        """``(kind, params)`` for :func:`wind_kernel`."""
        raise NotImplementedError

    def __call__(self, t) -> np.ndarray:
        """Same as :meth:`velocity`."""
        return self.velocity(t)


def _spec(kind: int, values) -> tuple[int, np.ndarray]:
    return kind, np.ascontiguousarray(np.asarray(values, dtype=np.float64).ravel())


@dataclass(frozen=True)
class NoWind(WindProfile):
    """Still air: ``V_i(t) = 0``.

    Examples
    --------
    >>> NoWind()([0.0, 1.0]).shape
    (2, 3)
    """

    def velocity(self, t) -> np.ndarray:
        """Zeros at the ``N`` times ``t`` (s), shape ``(N, 3)``."""
        return np.zeros((_v.times(t).size, 3))

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        """``(WIND_NONE, [])``."""
        return _spec(WIND_NONE, [])


@dataclass(frozen=True)
class ConstantWind(WindProfile):
    """A steady wind ``V_i(t) = velocity``.

    Attributes
    ----------
    velocity_m_s : tuple of 3 floats
        World-axis velocity, m/s.
    """

    velocity_m_s: tuple[float, float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "velocity_m_s", _v.floats(self.velocity_m_s, "velocity_m_s", 3))

    def velocity(self, t) -> np.ndarray:
        """``velocity_m_s`` repeated at the ``N`` times ``t`` (s), shape ``(N, 3)``."""
        n = _v.times(t).size
        return np.tile(np.array(self.velocity_m_s), (n, 1))

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        """``(WIND_CONSTANT, [vx, vy, vz])``."""
        return _spec(WIND_CONSTANT, self.velocity_m_s)


@dataclass(frozen=True)
class OneMinusCosineGust(WindProfile):
    r"""A discrete ``1 - cos`` gust on a base wind.

    .. math::
        V_i(t) = b + a\,\tfrac12\bigl(1 - \cos(2\pi (t - t_0)/T)\bigr)
        \quad (t_0 \le t \le t_0 + T), \qquad V_i(t) = b \text{ otherwise},

    so the gust starts and ends at the base with zero slope and peaks at
    ``b + a`` at mid-duration ``t_0 + T/2`` (the classic discrete-gust shape
    of the airworthiness codes, e.g. CS-25.341).

    Attributes
    ----------
    amplitude_m_s : tuple of 3 floats
        Peak gust velocity ``a`` above the base, world axes, m/s.
    start_s : float
        Gust start ``t_0``, s.
    duration_s : float
        Gust length ``T`` (> 0), s.
    base_m_s : tuple of 3 floats
        Base wind ``b``, m/s (default still air).
    """

    amplitude_m_s: tuple[float, float, float]
    start_s: float
    duration_s: float
    base_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude_m_s", _v.floats(self.amplitude_m_s, "amplitude_m_s", 3))
        object.__setattr__(self, "start_s", _v.real(self.start_s, "start_s"))
        object.__setattr__(self, "duration_s", _v.real(self.duration_s, "duration_s", positive=True))
        object.__setattr__(self, "base_m_s", _v.floats(self.base_m_s, "base_m_s", 3))

    def velocity(self, t) -> np.ndarray:
        """The gust at the times ``t``, shape ``(N, 3)``."""
        t = _v.times(t)
        inside = (t >= self.start_s) & (t <= self.start_s + self.duration_s)
        shape = np.where(inside, 0.5 * (1.0 - np.cos(2.0 * np.pi * (t - self.start_s) / self.duration_s)), 0.0)
        return np.array(self.base_m_s) + shape[:, None] * np.array(self.amplitude_m_s)

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        """``(WIND_ONE_MINUS_COSINE, [a, t0, T, b])``."""
        return _spec(
            WIND_ONE_MINUS_COSINE,
            [*self.amplitude_m_s, self.start_s, self.duration_s, *self.base_m_s],
        )


@dataclass(frozen=True)
class GustyWind(WindProfile):
    r"""A smooth gusty wind: a mean plus a few seeded sinusoids (assumption).

    The paper's Figure 9 ("Wind velocity profile used in simulations") is
    only a figure; its data are not given.  This profile is an assumption in
    its spirit -- a slowly varying, smooth wind about a mean:

    .. math::
        V_{i}(t) = m_i + \sum_{k=1}^{K} A_{ik} \sin(2\pi f_k t + \phi_{ik}),

    with the frequencies ``f_k`` drawn log-uniformly between
    ``1/max_period_s`` and ``1/min_period_s``, phases uniform on
    ``[0, 2 pi)``, and positive weights (uniform on ``[0.5, 1.5]`` times
    ``sqrt(f_1/f_k)``, so slower components are larger) normalised so that
    ``sum_k A_ik = amplitude_i``.  Hence ``|V_i - m_i| <= amplitude_i`` for
    all ``t``, with near-equality where the phases align, and
    ``|dV_i/dt| <= 2 pi f_max amplitude_i``.  Everything is drawn once from
    ``numpy.random.default_rng(seed)``.

    Attributes
    ----------
    mean_m_s : tuple of 3 floats
        Mean wind ``m``, world axes (default ``(2, 0, 0)`` m/s, a light
        breeze along world X; an assumption).
    amplitude_m_s : float or tuple of 3 floats
        Bound on the deviation from the mean per axis (>= 0), default
        ``(1.0, 0.5, 0.5)`` m/s.
    n_components : int
        Number of sinusoids ``K``, 1 to 32 (default 4).
    min_period_s, max_period_s : float
        Period range, s (defaults 0.5 and 4).
    seed : int
        Seed (>= 0).
    """

    mean_m_s: tuple[float, float, float] = (2.0, 0.0, 0.0)
    amplitude_m_s: tuple[float, float, float] = (1.0, 0.5, 0.5)
    n_components: int = 4
    min_period_s: float = 0.5
    max_period_s: float = 4.0
    seed: int = 0
    frequencies_hz: tuple[float, ...] = field(init=False, repr=False)
    component_amplitudes: tuple[tuple[float, float, float], ...] = field(init=False, repr=False)
    component_phases: tuple[tuple[float, float, float], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "mean_m_s", _v.floats(self.mean_m_s, "mean_m_s", 3))
        set_(
            self,
            "amplitude_m_s",
            _v.floats(self.amplitude_m_s, "amplitude_m_s", 3, broadcast=True, nonnegative=True),
        )
        set_(self, "n_components", _v.integer(self.n_components, "n_components", low=1, high=32))
        lo = _v.real(self.min_period_s, "min_period_s", positive=True)
        hi = _v.real(self.max_period_s, "max_period_s", positive=True)
        if hi < lo:
            raise InputError(f"max_period_s must be >= min_period_s, got {hi} < {lo}")
        set_(self, "min_period_s", lo)
        set_(self, "max_period_s", hi)
        set_(self, "seed", _v.integer(self.seed, "seed", low=0))
        rng = np.random.default_rng(self.seed)
        k = self.n_components
        freqs = np.sort(np.exp(rng.uniform(np.log(1.0 / hi), np.log(1.0 / lo), size=k)))
        phases = rng.uniform(0.0, 2.0 * np.pi, size=(k, 3))
        weights = rng.uniform(0.5, 1.5, size=(k, 3)) * np.sqrt(freqs[0] / freqs)[:, None]
        weights /= weights.sum(axis=0, keepdims=True)
        amps = weights * np.array(self.amplitude_m_s)[None, :]
        set_(self, "frequencies_hz", tuple(float(f) for f in freqs))
        set_(self, "component_amplitudes", tuple(tuple(map(float, row)) for row in amps))
        set_(self, "component_phases", tuple(tuple(map(float, row)) for row in phases))

    def velocity(self, t) -> np.ndarray:
        """The wind at the times ``t``, shape ``(N, 3)``."""
        t = _v.times(t)
        f = np.array(self.frequencies_hz)
        amps = np.array(self.component_amplitudes)
        phases = np.array(self.component_phases)
        arg = 2.0 * np.pi * t[:, None, None] * f[None, :, None] + phases[None, :, :]
        return np.array(self.mean_m_s) + (amps[None, :, :] * np.sin(arg)).sum(axis=1)

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        """``(WIND_SINES, [m, K, f, A, phi])``."""
        return _spec(
            WIND_SINES,
            np.concatenate(
                [
                    self.mean_m_s,
                    [self.n_components],
                    self.frequencies_hz,
                    np.ravel(self.component_amplitudes),
                    np.ravel(self.component_phases),
                ]
            ),
        )


@dataclass(frozen=True, eq=False)
class TabulatedWind(WindProfile):
    """A sampled wind record on a uniform grid, linearly interpolated.

    ``V_i(t)`` interpolates linearly between ``values[k]`` at
    ``t0 + k dt`` and is held at the first/last sample outside the record.

    Attributes
    ----------
    t0_s : float
        Time of the first sample, s.
    dt_s : float
        Sample spacing (> 0), s.
    values_m_s : numpy.ndarray (N, 3)
        World-axis wind samples, m/s, N >= 2 (stored read-only).
    """

    t0_s: float
    dt_s: float
    values_m_s: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "t0_s", _v.real(self.t0_s, "t0_s"))
        object.__setattr__(self, "dt_s", _v.real(self.dt_s, "dt_s", positive=True))
        try:
            values = np.array(self.values_m_s, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError("values_m_s must be a real array of shape (N, 3)") from None
        if values.ndim != 2 or values.shape[1] != 3 or values.shape[0] < 2:
            raise InputError(f"values_m_s must have shape (N, 3) with N >= 2, got {values.shape}")
        if not np.all(np.isfinite(values)):
            raise InputError("values_m_s must be finite (found NaN or inf)")
        values.flags.writeable = False
        object.__setattr__(self, "values_m_s", values)

    @property
    def times_s(self) -> np.ndarray:
        """The sample times ``t0 + k dt``."""
        return self.t0_s + self.dt_s * np.arange(self.values_m_s.shape[0])

    def velocity(self, t) -> np.ndarray:
        """Linear interpolation of the record at the times ``t``, shape ``(N, 3)``."""
        t = _v.times(t)
        grid = self.times_s
        return np.stack([np.interp(t, grid, self.values_m_s[:, i]) for i in range(3)], axis=1)

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        """``(WIND_TABLE, [t0, dt, N, values])``."""
        v = self.values_m_s
        return _spec(WIND_TABLE, np.concatenate([[self.t0_s, self.dt_s, v.shape[0]], v.ravel()]))


@dataclass(frozen=True)
class TurbulentWind(WindProfile):
    r"""Seeded Dryden-like turbulence about a mean wind, tabulated.

    Each world axis ``i`` carries an independent Ornstein-Uhlenbeck process
    (first-order low-pass filtered white noise)

    .. math::
        \dot u_i = -u_i/\tau_i + \sigma_i \sqrt{2/\tau_i}\;\xi_i(t),

    stationary with standard deviation ``sigma_i`` (the turbulence
    intensity) and autocorrelation ``exp(-|lag|/tau_i)``.  Under Taylor's
    frozen-turbulence hypothesis ``tau = L/U`` (length scale over mean
    airspeed) and the spectrum is exactly Dryden's longitudinal one
    (MIL-F-8785C); the lateral and vertical Dryden spectra are second order,
    so this is "Dryden-like" for those axes.  The process is sampled
    exactly (``u_{k+1} = e u_k + sigma sqrt(1 - e^2) z_k``, ``e =
    exp(-dt/tau)``, ``u_0 ~ N(0, sigma^2)``) on a grid of spacing ``dt_s``
    over ``[0, duration_s]`` from ``numpy.random.default_rng(seed)``, and
    linearly interpolated between samples (held after ``duration_s``), so it
    is a deterministic, continuous function of time for a given seed.
    Interpolation lowers the variance between samples by at most about
    ``dt/(3 tau)`` relative, 1.7 % at the default ``dt = tau/20``.

    Attributes
    ----------
    intensity_m_s : float or tuple of 3 floats
        ``sigma`` per axis, m/s (>= 0).
    correlation_time_s : float or tuple of 3 floats
        ``tau`` per axis, s (> 0).
    mean_m_s : tuple of 3 floats
        Mean wind, m/s (default still air).
    duration_s : float
        Length of the record, s (> 0, default 10).
    dt_s : float or None
        Grid spacing, s; default ``min(tau)/20`` (capped at ``duration/2``).
    seed : int
        Seed (>= 0).
    """

    intensity_m_s: tuple[float, float, float]
    correlation_time_s: tuple[float, float, float]
    mean_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    duration_s: float = 10.0
    dt_s: float | None = None
    seed: int = 0
    table: TabulatedWind = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        sigma = _v.floats(self.intensity_m_s, "intensity_m_s", 3, broadcast=True, nonnegative=True)
        tau = _v.floats(self.correlation_time_s, "correlation_time_s", 3, broadcast=True, positive=True)
        set_(self, "intensity_m_s", sigma)
        set_(self, "correlation_time_s", tau)
        set_(self, "mean_m_s", _v.floats(self.mean_m_s, "mean_m_s", 3))
        duration = _v.real(self.duration_s, "duration_s", positive=True)
        set_(self, "duration_s", duration)
        if self.dt_s is None:
            dt = min(min(tau) / 20.0, duration / 2.0)
        else:
            dt = _v.real(self.dt_s, "dt_s", positive=True)
        set_(self, "dt_s", dt)
        set_(self, "seed", _v.integer(self.seed, "seed", low=0))
        n = int(math.ceil(duration / dt - 1e-9)) + 1
        if n > _MAX_TABLE:
            raise InputError(f"duration_s/dt_s = {duration}/{dt} needs {n} samples, more than {_MAX_TABLE}")
        rng = np.random.default_rng(self.seed)
        z = rng.standard_normal((n, 3))
        values = np.empty((n, 3))
        for i in range(3):
            e = math.exp(-dt / tau[i])
            drive = sigma[i] * math.sqrt(1.0 - e * e) * z[:, i]
            drive[0] = sigma[i] * z[0, i]
            values[:, i] = lfilter([1.0], [1.0, -e], drive) + self.mean_m_s[i]
        set_(self, "table", TabulatedWind(0.0, dt, values))

    @classmethod
    def from_length_scale(
        cls,
        intensity_m_s,
        length_scale_m,
        airspeed_m_s: float,
        **kwargs,
    ) -> TurbulentWind:
        """Build from Dryden length scales: ``tau = L / U`` (Taylor's hypothesis).

        Parameters
        ----------
        intensity_m_s : float or 3 floats
            Turbulence intensity ``sigma`` per axis, m/s.
        length_scale_m : float or 3 floats
            Turbulence length scale ``L`` per axis, m (> 0).
        airspeed_m_s : float
            Mean airspeed ``U`` through the turbulence, m/s (> 0).
        **kwargs
            Further fields (``mean_m_s``, ``duration_s``, ``dt_s``, ``seed``).
        """
        lengths = np.array(_v.floats(length_scale_m, "length_scale_m", 3, broadcast=True, positive=True))
        speed = _v.real(airspeed_m_s, "airspeed_m_s", positive=True)
        tau = lengths / speed
        return cls(intensity_m_s, (float(tau[0]), float(tau[1]), float(tau[2])), **kwargs)

    def velocity(self, t) -> np.ndarray:
        """The turbulent wind at the times ``t``, shape ``(N, 3)``."""
        return self.table.velocity(t)

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        """``(WIND_TABLE, [0, dt, N, values])`` (the mean is included in the values)."""
        return self.table.kernel_spec()


@dataclass(frozen=True)
class WhiteNoise:
    """Seeded Gaussian white measurement noise (paper Sec. 7, Figure 10).

    Row ``k`` is the noise added to the ``n`` measured coordinates
    ``y = q + w_k`` at the ``k``-th controller sample (period ``Ts``).  The
    samples are independent across samples and axes, zero-mean, with
    standard deviation ``std`` **per controller sample**, in the plant's
    units (rad, or m for a prismatic axis): this is a discrete-time
    sequence, not a spectral density, so the same ``std`` is a different
    noise power at a different ``Ts`` (its two-sided density equivalent is
    ``std**2 * Ts`` per Hz).  The paper's level is shown only in Figure 10;
    choose ``std`` as an assumption and record it.

    Attributes
    ----------
    std : float or tuple of floats
        Standard deviation, one per axis or one for all (>= 0; 0 gives
        zeros).  A scalar is stored as a 1-tuple and broadcast to the
        plant's ``n`` (:meth:`std_for`).
    seed : int
        Seed for ``numpy.random.default_rng`` (>= 0).

    Examples
    --------
    >>> w = WhiteNoise(1e-3, seed=1)
    >>> w.samples(4, n=3).shape
    (4, 3)
    """

    std: tuple[float, ...]
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "std", _v.floats(self.std, "std", nonnegative=True))
        object.__setattr__(self, "seed", _v.integer(self.seed, "seed", low=0))

    def std_for(self, n: int) -> np.ndarray:
        """The standard deviations of ``n`` axes, float64[n] (a scalar broadcast)."""
        return _v.broadcast(self.std, "std", n)

    def samples(self, count: int, n: int | None = None) -> np.ndarray:
        """The first ``count`` noise samples, shape ``(count, n)``.

        ``n`` defaults to the length of ``std`` (give it for a scalar
        ``std``).  Deterministic for a seed; ``samples(m)[:k] == samples(k)``
        for ``m >= k`` (the generator fills row by row), so a longer run sees
        the same noise over its common prefix, and the engine, which draws
        the same rows chunk by chunk, sees exactly these samples.
        """
        count = _v.integer(count, "count", low=0)
        n = len(self.std) if n is None else _v.integer(n, "n", low=1)
        rng = np.random.default_rng(self.seed)
        return rng.standard_normal((count, n)) * self.std_for(n)
