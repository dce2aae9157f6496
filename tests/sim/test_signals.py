"""Tests of the wind profiles and measurement noise (mpadrc.sim.signals)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from mpadrc.sim.signals import (
    WIND_TABLE,
    ConstantWind,
    GustyWind,
    NoWind,
    OneMinusCosineGust,
    TabulatedWind,
    TurbulentWind,
    WhiteNoise,
    wind_kernel,
)


@njit
def _kernel_series(kind, params, t):
    out = np.empty((t.size, 3))
    buf = np.empty(3)
    for k in range(t.size):
        wind_kernel(kind, params, t[k], buf)
        out[k] = buf
    return out


def kernel_series(profile, t):
    kind, params = profile.kernel_spec()
    return _kernel_series(kind, params, np.asarray(t, dtype=float))


finite = st.floats(-30.0, 30.0, allow_nan=False)
vec3 = st.tuples(finite, finite, finite)

PROFILES = [
    NoWind(),
    ConstantWind((1.5, -0.5, 0.25)),
    OneMinusCosineGust((3.0, 0.0, -1.0), start_s=0.5, duration_s=1.5, base_m_s=(1.0, 0.2, 0.0)),
    GustyWind(),
    GustyWind(mean_m_s=(0.0, 1.0, 0.0), amplitude_m_s=2.0, n_components=7, seed=11),
    TurbulentWind(0.8, (0.2, 0.1, 0.3), mean_m_s=(2.0, 0.0, 0.0), duration_s=5.0, seed=4),
    TabulatedWind(0.3, 0.1, np.arange(30.0).reshape(10, 3)),
]


# --- compiled form --------------------------------------------------------------------------


@pytest.mark.parametrize("profile", PROFILES, ids=lambda p: type(p).__name__)
def test_kernel_equals_numpy_evaluation(profile):
    t = np.concatenate([np.linspace(-1.0, 7.0, 1601), [0.5, 2.0, 5.0]])
    expected = profile(t)
    assert expected.shape == (t.size, 3)
    got = kernel_series(profile, t)
    scale = 1.0 + np.max(np.abs(expected))
    assert np.max(np.abs(got - expected)) <= 1e-13 * scale


def test_kernel_spec_is_contiguous_float64():
    for profile in PROFILES:
        kind, params = profile.kernel_spec()
        assert isinstance(kind, int)
        assert params.dtype == np.float64 and params.ndim == 1 and params.flags.c_contiguous


def test_unknown_kind_writes_nan():
    out = np.zeros(3)
    wind_kernel(99, np.zeros(3), 0.0, out)
    assert np.all(np.isnan(out))


# --- simple profiles ------------------------------------------------------------------------


def test_no_wind_and_constant_wind():
    t = np.linspace(0, 1, 5)
    assert np.array_equal(NoWind()(t), np.zeros((5, 3)))
    v = ConstantWind((1.0, 2.0, 3.0))
    assert np.array_equal(v(t), np.tile([1.0, 2.0, 3.0], (5, 1)))
    assert v(0.3).shape == (1, 3)


@settings(deadline=None)
@given(
    amp=vec3,
    base=vec3,
    start=st.floats(-5.0, 5.0),
    duration=st.floats(0.01, 10.0),
)
def test_one_minus_cosine_gust_shape(amp, base, start, duration):
    """Starts and ends at the base, peaks at base + a at mid-duration, base outside."""
    g = OneMinusCosineGust(amp, start, duration, base)
    a, b = np.array(amp), np.array(base)
    tol = 1e-12 * (1.0 + np.abs(a).max() + np.abs(b).max())
    ends = g([start, start + duration])
    assert np.max(np.abs(ends - b)) <= tol
    assert np.max(np.abs(g(start + 0.5 * duration)[0] - (b + a))) <= tol
    outside = g([start - 1.0, start - 1e-9 * duration, start + duration * (1 + 1e-9), start + 20])
    assert np.array_equal(outside, np.tile(b, (4, 1)))
    t = np.linspace(start, start + duration, 1001)
    dev = g(t) - b  # between 0 and a on every axis
    assert np.all(dev >= np.minimum(a, 0.0) - tol) and np.all(dev <= np.maximum(a, 0.0) + tol)


def test_one_minus_cosine_gust_is_smooth_at_its_ends():
    """Zero slope at both ends: one-sided differences shrink like h (C^1 joins)."""
    g = OneMinusCosineGust((2.0, 0.0, 0.0), 1.0, 0.5)
    for h in (1e-3, 1e-4):
        for t_end in (1.0, 1.5):
            slope = (g(t_end + h)[0, 0] - g(t_end - h)[0, 0]) / (2 * h)
            assert abs(slope) < 2.0 * (2 * np.pi / 0.5) ** 2 * h


# --- gusty wind -----------------------------------------------------------------------------


def test_gusty_wind_is_seeded():
    t = np.linspace(0, 10, 501)
    assert np.array_equal(GustyWind(seed=5)(t), GustyWind(seed=5)(t))
    assert GustyWind(seed=5) == GustyWind(seed=5)
    assert not np.allclose(GustyWind(seed=5)(t), GustyWind(seed=6)(t))


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_gusty_wind_bounds_and_smoothness(seed):
    """|V - m| <= amplitude (sum of component amplitudes); |dV/dt| <= 2 pi f_max amplitude;
    over a long record the deviation comes within a factor 2 of the bound."""
    g = GustyWind(mean_m_s=(2.0, 0.0, -1.0), amplitude_m_s=(1.0, 0.5, 0.25), seed=seed)
    t = np.linspace(0.0, 200.0, 200_001)
    dev = np.abs(g(t) - np.array(g.mean_m_s))
    amp = np.array(g.amplitude_m_s)
    assert np.all(dev <= amp * (1 + 1e-12))
    assert np.all(dev.max(axis=0) >= 0.5 * amp)
    assert np.allclose(np.sum(g.component_amplitudes, axis=0), amp, rtol=1e-14)
    f = np.array(g.frequencies_hz)
    assert np.all((f >= 1 / g.max_period_s) & (f <= 1 / g.min_period_s))
    slope = np.abs(np.diff(g(t), axis=0)) / (t[1] - t[0])
    assert np.all(slope <= 2 * np.pi * f.max() * amp * (1 + 1e-6))


# --- turbulence -----------------------------------------------------------------------------


def test_turbulence_is_seeded_and_deterministic():
    a = TurbulentWind(0.5, 0.2, duration_s=5.0, seed=3)
    b = TurbulentWind(0.5, 0.2, duration_s=5.0, seed=3)
    c = TurbulentWind(0.5, 0.2, duration_s=5.0, seed=4)
    t = np.linspace(0, 5, 777)
    assert np.array_equal(a(t), b(t))
    assert np.array_equal(a.kernel_spec()[1], b.kernel_spec()[1])
    assert not np.allclose(a(t), c(t))
    assert np.array_equal(a(t), a(t))  # a function of time, not a stream


def test_turbulence_statistics_over_a_long_record():
    """Std within 8 % of the intensity, lag-tau autocorrelation within 0.08 of 1/e.

    The record is T = 2000 tau long.  For an Ornstein-Uhlenbeck process the sample
    std has a relative standard error of about sqrt(tau / (2 T)) = 1.6 %, so 8 % is
    5 standard errors; the autocorrelation estimate has a standard error of about
    sqrt(tau/T) = 2.2 %, so 0.08 is more than 3.5 of them.  The seed is fixed.
    """
    sigma = np.array([0.5, 1.0, 2.0])
    tau = 0.05
    tw = TurbulentWind(tuple(sigma), tau, mean_m_s=(3.0, 0.0, -1.0), duration_s=2000 * tau, seed=7)
    v = tw.table.values_m_s - np.array(tw.mean_m_s)
    np.testing.assert_allclose(v.std(axis=0), sigma, rtol=0.08)
    assert np.all(np.abs(v.mean(axis=0)) < 5 * sigma * math.sqrt(2 * tau / tw.duration_s))
    lag = round(tau / tw.dt_s)
    for i in range(3):
        x = v[:, i]
        rho = np.corrcoef(x[:-lag], x[lag:])[0, 1]
        assert abs(rho - math.exp(-1.0)) < 0.08
    # also through the continuous (interpolated) function at off-grid times
    t = np.random.default_rng(0).uniform(0, tw.duration_s, 50_000)
    np.testing.assert_allclose(tw(t).std(axis=0), sigma, rtol=0.1)


def test_turbulence_zero_intensity_is_the_mean():
    tw = TurbulentWind(0.0, 0.1, mean_m_s=(1.0, 2.0, 3.0), duration_s=1.0)
    assert np.array_equal(tw(np.linspace(0, 2, 11)), np.tile([1.0, 2.0, 3.0], (11, 1)))


def test_turbulence_grid_and_hold():
    tw = TurbulentWind(1.0, 0.2, duration_s=1.0, seed=2)
    assert tw.dt_s == pytest.approx(0.01)
    values = tw.table.values_m_s
    assert values.shape == (101, 3)
    np.testing.assert_array_equal(tw(tw.table.times_s), values)
    np.testing.assert_array_equal(tw([1.0, 1.5, 100.0]), np.tile(values[-1], (3, 1)))
    assert tw.kernel_spec()[0] == WIND_TABLE


def test_turbulence_from_length_scale():
    tw = TurbulentWind.from_length_scale(1.0, (10.0, 5.0, 2.5), 10.0, duration_s=1.0)
    assert tw.correlation_time_s == (1.0, 0.5, 0.25)


def test_tabulated_wind_interpolates_linearly_and_holds():
    vals = np.array([[0.0, 1.0, 2.0], [2.0, 3.0, 4.0], [4.0, 1.0, 0.0]])
    tab = TabulatedWind(1.0, 0.5, vals)
    np.testing.assert_allclose(tab([1.25, 1.75]), [[1.0, 2.0, 3.0], [3.0, 2.0, 2.0]], rtol=1e-15)
    np.testing.assert_array_equal(tab([0.0, 1.0, 2.0, 9.0]), vals[[0, 0, 2, 2]])
    with pytest.raises(ValueError):
        tab.values_m_s[0, 0] = 5.0  # read-only


# --- measurement noise ----------------------------------------------------------------------


def test_white_noise_reproducible_and_seeded():
    a = WhiteNoise(0.01, seed=1).samples(1000, n=3)
    assert a.shape == (1000, 3)
    assert np.array_equal(a, WhiteNoise(0.01, seed=1).samples(1000, n=3))
    assert not np.allclose(a, WhiteNoise(0.01, seed=2).samples(1000, n=3))
    assert np.array_equal(WhiteNoise(0.01, seed=1).samples(1500, n=3)[:1000], a)  # prefix property
    assert WhiteNoise((0.01,) * 6, seed=1).samples(10).shape == (10, 6)  # n from the per-axis std


def test_white_noise_statistics():
    """n = 200 000 samples: the std's relative standard error is 1/sqrt(2n) = 0.16 %, so 1 %
    is 6 of them; the mean's standard error is std/sqrt(n); correlations ~ 1/sqrt(n)."""
    std = np.array([1e-3, 2e-3, 5e-4])
    n = 200_000
    x = WhiteNoise(tuple(std), seed=9).samples(n)
    np.testing.assert_allclose(x.std(axis=0), std, rtol=0.01)
    assert np.all(np.abs(x.mean(axis=0)) < 5 * std / math.sqrt(n))
    corr = np.corrcoef(x.T)
    assert np.max(np.abs(corr - np.eye(3))) < 5 / math.sqrt(n)
    lag1 = [np.corrcoef(x[:-1, i], x[1:, i])[0, 1] for i in range(3)]
    assert np.max(np.abs(lag1)) < 5 / math.sqrt(n)


def test_white_noise_zero_std_is_zero():
    assert np.array_equal(WhiteNoise(0.0).samples(10, n=3), np.zeros((10, 3)))
    assert WhiteNoise(0.0).samples(0, n=2).shape == (0, 2)


# --- validation -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("factory", "name"),
    [
        (lambda: ConstantWind((1.0, 2.0)), "velocity_m_s"),
        (lambda: ConstantWind((1.0, np.nan, 0.0)), "velocity_m_s"),
        (lambda: ConstantWind(1.0), "velocity_m_s"),
        (lambda: OneMinusCosineGust((1, 0, 0), 0.0, -1.0), "duration_s"),
        (lambda: OneMinusCosineGust((1, 0, 0), 0.0, 0.0), "duration_s"),
        (lambda: OneMinusCosineGust((1, 0, 0), np.inf, 1.0), "start_s"),
        (lambda: OneMinusCosineGust((1, 0, np.inf), 0.0, 1.0), "amplitude_m_s"),
        (lambda: OneMinusCosineGust((1, 0, 0), 0.0, 1.0, (0, 0)), "base_m_s"),
        (lambda: GustyWind(amplitude_m_s=-1.0), "amplitude_m_s"),
        (lambda: GustyWind(n_components=0), "n_components"),
        (lambda: GustyWind(min_period_s=2.0, max_period_s=1.0), "max_period_s"),
        (lambda: GustyWind(seed=-1), "seed"),
        (lambda: TurbulentWind(-0.1, 0.2), "intensity_m_s"),
        (lambda: TurbulentWind((0.1, np.nan, 0.1), 0.2), "intensity_m_s"),
        (lambda: TurbulentWind(0.1, 0.0), "correlation_time_s"),
        (lambda: TurbulentWind(0.1, 0.2, duration_s=-1.0), "duration_s"),
        (lambda: TurbulentWind(0.1, 0.2, dt_s=0.0), "dt_s"),
        (lambda: TurbulentWind(0.1, 1e-6, duration_s=1e3), "duration_s"),
        (lambda: TurbulentWind.from_length_scale(0.1, 1.0, 0.0), "airspeed_m_s"),
        (lambda: TabulatedWind(0.0, 0.1, np.zeros((1, 3))), "values_m_s"),
        (lambda: TabulatedWind(0.0, 0.1, np.zeros((4, 2))), "values_m_s"),
        (lambda: TabulatedWind(0.0, -0.1, np.zeros((4, 3))), "dt_s"),
        (lambda: WhiteNoise(-1e-3), "std"),
        (lambda: WhiteNoise((1e-3, np.nan, 0.0)), "std"),
        (lambda: WhiteNoise((1e-3, 1e-3)).std_for(3), "std has 2 entries"),
        (lambda: WhiteNoise(1e-3, seed=1.5), "seed"),
        (lambda: WhiteNoise(1e-3).samples(-1), "count"),
    ],
)
def test_bad_parameters_are_rejected_by_name(factory, name):
    with pytest.raises(ValueError, match=name):
        factory()


@pytest.mark.parametrize("bad_t", [np.zeros((2, 2)), [0.0, np.nan], [np.inf], "abc"])
def test_bad_times_are_rejected(bad_t):
    for profile in PROFILES:
        with pytest.raises(ValueError, match="t must"):
            profile(bad_t)
