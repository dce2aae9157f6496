"""Tests of the reference trajectories (mpadrc.sim.references)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from mpadrc.sim.references import (
    REF_SINUSOID,
    CallableReference,
    ConstantReference,
    SinusoidReference,
    reference_kernel,
)
from mpadrc_gouvea2023.plant import default_flapping


@njit
def _kernel_series(kind, params, t):
    r = np.empty((t.size, 3))
    rd = np.empty((t.size, 3))
    rdd = np.empty((t.size, 3))
    a = np.empty(3)
    b = np.empty(3)
    c = np.empty(3)
    for k in range(t.size):
        reference_kernel(kind, params, t[k], a, b, c)
        r[k] = a
        rd[k] = b
        rdd[k] = c
    return r, rd, rdd


def kernel_series(kind, params, t):
    return _kernel_series(kind, params, np.asarray(t, dtype=float))


def central_fd(fn, t, h):
    """Fourth-order central difference, written independently of the module."""
    return (fn(t - 2 * h) - 8 * fn(t - h) + 8 * fn(t + h) - fn(t + 2 * h)) / (12 * h)


small = st.floats(-1.0, 1.0, allow_nan=False)
freq = st.floats(0.0, 10.0, allow_nan=False)
vec = st.tuples(small, small, small)


@settings(deadline=None)
@given(amp=vec, f=st.tuples(freq, freq, freq), phase=vec, off=vec)
def test_sinusoid_derivatives_equal_finite_differences(amp, f, phase, off):
    ref = SinusoidReference(amp, f, phase, off)
    t = np.linspace(0.0, 2.0, 41)
    sig = ref.evaluate(t)
    h = 1e-4
    rd_fd = central_fd(lambda x: ref.evaluate(x).r, t, h)
    rdd_fd = central_fd(lambda x: ref.evaluate(x).r_dot, t, h)
    w = 2 * np.pi * np.array(f)
    # truncation (2 pi f h)^4 / 30 relative, round-off ~ 1e-16 / h
    np.testing.assert_allclose(sig.r_dot, rd_fd, atol=1e-9 * (1 + np.max(np.abs(amp) * w)))
    np.testing.assert_allclose(sig.r_ddot, rdd_fd, atol=1e-8 * (1 + np.max(np.abs(amp) * w**2)))
    # exact identity of the sinusoid
    np.testing.assert_allclose(sig.r_ddot, -(w**2) * (sig.r - np.array(off)), atol=1e-12 * (1 + w.max() ** 2))


def test_sinusoid_values_by_hand():
    ref = SinusoidReference((0.1, 0.5, 0.3), (8.0, 4.0, 4.0), (0.0, 0.0, math.pi / 2), 0.2)
    sig = ref.evaluate(1.0 / 16.0)  # a quarter period of the 4 Hz axes
    np.testing.assert_allclose(
        sig.r[0], [0.2 + 0.1 * math.sin(math.pi), 0.7, 0.2 + 0.3 * math.cos(math.pi / 2)], atol=1e-15
    )
    np.testing.assert_allclose(sig.r_dot[0, 1], 0.0, atol=1e-14)
    np.testing.assert_allclose(sig.r_ddot[0, 1], -0.5 * (8 * math.pi) ** 2, rtol=1e-14)
    r, r_dot, r_ddot = sig  # named tuple unpacks
    assert r.shape == r_dot.shape == r_ddot.shape == (1, 3)


def test_sinusoid_and_constant_kernels_equal_numpy():
    t = np.linspace(-0.5, 3.0, 2001)
    for ref in (
        default_flapping(),
        SinusoidReference((0.2, -0.4, 0.6), (0.0, 1.5, 7.0), (1.0, 2.0, 3.0), (0.1, 0.0, -0.1)),
        ConstantReference((0.1, 0.2, 0.3)),
    ):
        kind, params = ref.kernel_spec()
        got = kernel_series(kind, params, t)
        exp = ref.evaluate(t)
        for g, e in zip(got, exp, strict=True):
            assert np.max(np.abs(g - e)) <= 1e-12 * (1 + np.max(np.abs(e)))
    assert default_flapping().kernel_spec()[0] == REF_SINUSOID


def test_constant_reference():
    sig = ConstantReference(0.25).evaluate([0.0, 1.0], n=3)
    assert np.array_equal(sig.r, np.full((2, 3), 0.25))
    assert ConstantReference(0.25).evaluate([0.0]).r.shape == (1, 1)  # a scalar is one axis until broadcast
    kind, prm = ConstantReference((0.1, 0.2, 0.3, 0.4, 0.5, 0.6)).kernel_spec(n=6)
    assert prm.tolist() == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    assert not sig.r_dot.any() and not sig.r_ddot.any()


def _sine(t):
    t = np.asarray(t)
    return np.stack([0.3 * np.sin(2 * np.pi * 2 * t), 0.5 * np.cos(2 * np.pi * 3 * t), 0.1 + 0 * t], 1)


def _sine_d(t):
    t = np.asarray(t)
    w1, w2 = 2 * np.pi * 2, 2 * np.pi * 3
    return np.stack([0.3 * w1 * np.cos(w1 * t), -0.5 * w2 * np.sin(w2 * t), 0 * t], 1)


def _sine_dd(t):
    t = np.asarray(t)
    w1, w2 = 2 * np.pi * 2, 2 * np.pi * 3
    return np.stack([-0.3 * w1**2 * np.sin(w1 * t), -0.5 * w2**2 * np.cos(w2 * t), 0 * t], 1)


def test_callable_reference_with_r_only_meets_its_documented_accuracy():
    """Docstring bound: relative errors ~ (2 pi h / P)^4 / 30 and / 90; P = 1/3 s, h = 1e-3
    gives 1e-8 and 3e-9; round-off eps/h^2 ~ 2e-10 relative.  Checked at 1e-7."""
    t = np.linspace(0.0, 1.0, 101)
    sig = CallableReference(_sine).evaluate(t)
    np.testing.assert_array_equal(sig.r, _sine(t))
    np.testing.assert_allclose(sig.r_dot, _sine_d(t), atol=1e-7 * np.abs(_sine_d(t)).max())
    np.testing.assert_allclose(sig.r_ddot, _sine_dd(t), atol=1e-7 * np.abs(_sine_dd(t)).max())


def test_callable_reference_uses_given_derivatives():
    t = np.linspace(0.0, 1.0, 11)
    full = CallableReference(_sine, _sine_d, _sine_dd).evaluate(t)
    np.testing.assert_array_equal(full.r_dot, _sine_d(t))
    np.testing.assert_array_equal(full.r_ddot, _sine_dd(t))
    partial = CallableReference(_sine, r_dot=_sine_d).evaluate(t)
    np.testing.assert_array_equal(partial.r_dot, _sine_d(t))
    np.testing.assert_allclose(partial.r_ddot, _sine_dd(t), atol=1e-7 * np.abs(_sine_dd(t)).max())


def test_callable_reference_table_kernel():
    ref = CallableReference(_sine, _sine_d, _sine_dd)
    dt = 1e-3
    kind, params = ref.kernel_spec(t_end=1.0, dt=dt)
    grid = dt * np.arange(1001)
    got = kernel_series(kind, params, grid)
    exp = ref.evaluate(grid)
    for g, e in zip(got, exp, strict=True):
        assert np.max(np.abs(g - e)) <= 1e-13 * (1 + np.abs(e).max())  # exact at the nodes
    mid = grid[:-1] + 0.5 * dt
    got = kernel_series(kind, params, mid)
    exp = ref.evaluate(mid)
    w = 6 * np.pi  # the fastest component; amplitudes <= 0.5
    for k, (g, e) in enumerate(zip(got, exp, strict=True)):
        # linear interpolation error <= dt^2/8 max|f''|, and |f''| <= 0.5 w^(k+2)
        bound = dt**2 / 8 * 0.5 * w ** (k + 2)
        err = np.max(np.abs(g - e))
        assert 1e-3 * bound < err <= bound
    held = kernel_series(kind, params, np.array([-1.0, 5.0]))
    np.testing.assert_allclose(held[0][0], _sine(np.array([0.0]))[0])
    np.testing.assert_allclose(held[0][1], _sine(np.array([1.0]))[0], atol=1e-14)


def test_default_flapping_is_as_documented():
    ref = default_flapping()
    assert max(abs(a) for a in ref.amplitude) <= 0.6
    assert ref.frequency_hz == (8.0, 4.0, 4.0)
    sig = ref.evaluate(0.0)
    np.testing.assert_allclose(sig.r[0], [0.0, 0.0, 0.3], atol=1e-15)
    # feathering leads flapping by a quarter period: gamma is zero at the stroke reversals
    reversal = ref.evaluate(1.0 / 16.0)
    assert abs(reversal.r_dot[0, 1]) < 1e-12 and abs(reversal.r[0, 2]) < 1e-12
    assert default_flapping(2.0).frequency_hz == (4.0, 2.0, 2.0)


@pytest.mark.parametrize(
    ("factory", "name"),
    [
        (lambda: SinusoidReference((0.1, 0.2), 1.0).kernel_spec(n=3), "SinusoidReference has 2 axes"),
        (lambda: SinusoidReference(0.1, -1.0), "frequency_hz"),
        (lambda: SinusoidReference(np.nan, 1.0), "amplitude"),
        (lambda: SinusoidReference(0.1, 1.0, phase_rad=np.inf), "phase_rad"),
        (lambda: SinusoidReference(0.1, 1.0, offset=[[0.0] * 3]), "offset"),
        (lambda: SinusoidReference((0.1, 0.2), (1.0, 1.0, 1.0)), "different lengths"),
        (lambda: ConstantReference((0.0, 0.0)).kernel_spec(n=3), "ConstantReference has 2 axes"),
        (lambda: ConstantReference(()), "value"),
        (lambda: CallableReference(3.0), "r"),
        (lambda: CallableReference(_sine, r_dot=1.0), "r_dot"),
        (lambda: CallableReference(_sine, fd_step_s=0.0), "fd_step_s"),
        (lambda: CallableReference(_sine).kernel_spec(), "t_end"),
        (lambda: CallableReference(_sine).kernel_spec(t_end=1.0, dt=-1.0), "dt"),
        (lambda: CallableReference(lambda t: np.zeros(len(t))).evaluate([0.0, 1.0], n=3), "r"),
        (lambda: CallableReference(lambda t: np.full((len(t), 3), np.nan)).evaluate([0.0]), "r"),
        (lambda: default_flapping(0.0), "frequency_hz"),
        (lambda: SinusoidReference(0.1, 1.0).evaluate([[0.0, 1.0]]), "t must"),
        (lambda: SinusoidReference(0.1, 1.0).evaluate([np.nan]), "t must"),
    ],
)
def test_bad_input_is_rejected_by_name(factory, name):
    with pytest.raises(ValueError, match=name):
        factory()
