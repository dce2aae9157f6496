"""Quintic trajectories (mpadrc.sim.references): QuinticReference, WaypointReference, minimum_jerk,
quintic_duration and TrajectoryLimits.

Closed forms (module docstring of mpadrc.sim.references; Siciliano et al. 2009 Sec. 4.2.1, Lynch & Park 2017
Sec. 9.2.2.1, Flash & Hogan 1985): s = 10 tau^3 - 15 tau^4 + 6 tau^5, peak velocity 15/8 |dq|/T at tau = 1/2,
peak acceleration 10/sqrt(3) |dq|/T^2 at tau = 1/2 -/+ 1/(2 sqrt 3).
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

import mpadrc
from mpadrc.errors import InputError
from mpadrc.sim.references import (
    REF_SEGMENTS,
    ConstantReference,
    QuinticReference,
    SinusoidReference,
    TrajectoryLimits,
    WaypointReference,
    minimum_jerk,
    quintic_duration,
    reference_kernel,
)


@njit
def _kernel_series(kind, params, t, n):
    out = np.empty((3, t.size, n))
    a, b, c = np.empty(n), np.empty(n), np.empty(n)
    for k in range(t.size):
        reference_kernel(kind, params, t[k], a, b, c)
        out[0, k], out[1, k], out[2, k] = a, b, c
    return out


def kernel_series(ref, t, n):
    kind, params = ref.kernel_spec(n=n)
    return _kernel_series(kind, params, np.asarray(t, dtype=float), n)


def python_quintic(q0, q1, t0, T, t):
    """Scalar pure-Python form, written independently: the expanded polynomial and its term-wise derivatives."""
    if t < t0:
        return q0, 0.0, 0.0
    if t >= t0 + T:
        return q1, 0.0, 0.0
    x = (t - t0) / T
    d = q1 - q0
    s = 10 * x**3 - 15 * x**4 + 6 * x**5
    sd = 30 * x**2 - 60 * x**3 + 30 * x**4
    sdd = 60 * x - 180 * x**2 + 120 * x**3
    return q0 + d * s, d * sd / T, d * sdd / T**2


def central_fd(fn, t, h):
    """Fourth-order central difference (error h^4 |f^(5)| / 30)."""
    return (fn(t - 2 * h) - 8 * fn(t - h) + 8 * fn(t + h) - fn(t + 2 * h)) / (12 * h)


# ------------------------------------------------------------------ boundary conditions
def test_boundary_values_are_exact_at_dyadic_times():
    ref = QuinticReference((0.3, -1.7), (1.1, 2.5), (2.0, 0.5), t0_s=(0.25, 1.0))
    for sig in (ref.evaluate([0.25, 2.25, 1.0, 1.5], n=2), kernel_series(ref, [0.25, 2.25, 1.0, 1.5], 2)):
        r, rd, rdd = sig
        assert r[0, 0] == 0.3 and r[1, 0] == 1.1 and r[2, 1] == -1.7 and r[3, 1] == 2.5
        assert rd[[0, 1], 0].tolist() == [0.0, 0.0] and rdd[[0, 1], 0].tolist() == [0.0, 0.0]
        assert rd[[2, 3], 1].tolist() == [0.0, 0.0] and rdd[[2, 3], 1].tolist() == [0.0, 0.0]


@settings(deadline=None, max_examples=60)
@given(
    q0=st.floats(-3, 3),
    dq=st.floats(-3, 3),
    t0=st.floats(-1, 5),
    T=st.floats(1e-3, 10),
)
def test_boundary_values_at_any_start_and_end(q0, dq, t0, T):
    q1 = q0 + dq
    ref = QuinticReference(q0, q1, T, t0_s=t0)
    r, rd, rdd = ref.evaluate([t0, t0 + T, t0 - 1.0, t0 + T + 1.0])
    assert r[0, 0] == q0 and rd[0, 0] == 0.0 and rdd[0, 0] == 0.0  # tau = 0 exactly
    assert r[2, 0] == q0 and r[3, 0] == q1 and rd[2:, 0].tolist() == [0.0, 0.0] and rdd[2:, 0].tolist() == [0.0, 0.0]
    # t0 + T rounds: tau is 1 within an ulp, so r is q1 to rounding and r_dot, r_ddot vanish to rounding
    scale = abs(dq) + abs(q0) + 1.0
    assert abs(r[1, 0] - q1) <= 8 * np.finfo(float).eps * scale * (1 + abs(t0) / T)
    assert abs(rd[1, 0]) <= 1e-12 * scale / T and abs(rdd[1, 0]) <= 1e-12 * scale / T**2 * (1 + abs(t0) / T)


# ------------------------------------------------------------------ derivatives
def test_derivatives_equal_finite_differences_inside_the_moves_and_holds():
    ref = WaypointReference([[0.0, 0.5], [1.2, -0.4], [-0.3, -0.4]], [0.5, 2.5], [[1.5, 0.8], [1.0, 1.0]])
    h = 1e-4
    # sample away from the knots (r is C^2 there, its third derivative jumps, which a 4th-order FD would see)
    knots = np.array([0.5, 2.0, 1.3, 2.5, 3.5])
    t = np.linspace(0.0, 4.0, 801)
    t = t[np.min(np.abs(t[:, None] - knots[None, :]), axis=1) > 3 * h]
    sig = ref.evaluate(t)
    rd_fd = central_fd(lambda x: ref.evaluate(x).r, t, h)
    rdd_fd = central_fd(lambda x: ref.evaluate(x).r_dot, t, h)
    # truncation h^4 * 720 |dq| / T^5 / 30 <= 1e-16 * 720 * 1.5 / 0.8^5 / 30 ~ 1e-14; round-off ~ eps |r| / h ~ 1e-11
    np.testing.assert_allclose(sig.r_dot, rd_fd, rtol=0, atol=1e-9)
    np.testing.assert_allclose(sig.r_ddot, rdd_fd, rtol=0, atol=1e-8)
    assert np.abs(sig.r_dot).max() > 1.0  # the samples do cover the moves


def test_derivatives_equal_sympy_differentiation_of_the_closed_form():
    t, q0, q1, t0, T = sympy.symbols("t q0 q1 t0 T", real=True)
    tau = (t - t0) / T
    r = q0 + (q1 - q0) * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    fns = [sympy.lambdify((t, q0, q1, t0, T), e, "mpmath") for e in (r, sympy.diff(r, t), sympy.diff(r, t, 2))]
    rng = np.random.default_rng(7)
    mpmath.mp.dps = 40
    for _ in range(50):
        a, b, start, dur = rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1), rng.uniform(0.1, 3)
        x = start + dur * rng.uniform(0.0, 1.0)
        sig = QuinticReference(a, b, dur, t0_s=start).evaluate([x])
        ker = kernel_series(QuinticReference(a, b, dur, t0_s=start), [x], 1)
        for got, fn, scale in zip(sig, fns, (1.0, 1.0 / dur, 1.0 / dur**2), strict=True):
            want = float(fn(mpmath.mpf(x), mpmath.mpf(a), mpmath.mpf(b), mpmath.mpf(start), mpmath.mpf(dur)))
            assert abs(got[0, 0] - want) <= 1e-13 * (abs(a) + abs(b) + 1) * scale
        np.testing.assert_array_equal(np.stack(sig), ker)


def test_derivatives_are_consistent_by_integration():
    """r_dot integrates to r and r_ddot to r_dot (trapezoid on a fine grid: error T^3/12 max|f''| / N^2)."""
    ref = QuinticReference((0.0, 2.0), (1.0, -1.0), (1.0, 2.0), t0_s=(0.0, 0.5))
    t = np.linspace(-0.5, 3.0, 70001)
    r, rd, rdd = ref.evaluate(t, n=2)
    dt = t[1] - t[0]
    r_int = r[0] + np.concatenate([[np.zeros(2)], np.cumsum(0.5 * (rd[1:] + rd[:-1]) * dt, axis=0)])
    rd_int = rd[0] + np.concatenate([[np.zeros(2)], np.cumsum(0.5 * (rdd[1:] + rdd[:-1]) * dt, axis=0)])
    np.testing.assert_allclose(r_int, r, atol=1e-8)
    np.testing.assert_allclose(rd_int, rd, atol=1e-7)


# ------------------------------------------------------------------ peaks
def test_peak_closed_forms_against_mpmath():
    s1 = lambda x: 30 * x**2 * (1 - x) ** 2  # noqa: E731
    s2 = lambda x: 60 * x * (1 - x) * (1 - 2 * x)  # noqa: E731
    mpmath.mp.dps = 50
    x_v = mpmath.findroot(s2, mpmath.mpf("0.4"))
    x_a = mpmath.findroot(lambda x: 60 - 360 * x + 360 * x**2, mpmath.mpf("0.2"))
    assert abs(x_v - mpmath.mpf(1) / 2) < mpmath.mpf(10) ** -45
    assert abs(s1(x_v) - mpmath.mpf(15) / 8) < mpmath.mpf(10) ** -45
    assert abs(s2(x_a) - 10 / mpmath.sqrt(3)) < mpmath.mpf(10) ** -45
    assert abs(x_a - (mpmath.mpf(1) / 2 - 1 / (2 * mpmath.sqrt(3)))) < mpmath.mpf(10) ** -45


@settings(deadline=None, max_examples=60)
@given(q0=st.floats(-3, 3), dq=st.floats(-3, 3).filter(lambda x: abs(x) > 1e-6), T=st.floats(1e-2, 10))
def test_peaks_are_attained_where_the_closed_form_says_and_not_exceeded(q0, dq, T):
    ref = QuinticReference(q0, q0 + dq, T)
    v_pk, a_pk = 15 / 8 * abs(dq) / T, 10 / math.sqrt(3) * abs(dq) / T**2
    at = np.array([0.5, 0.5 - 1 / (2 * math.sqrt(3)), 0.5 + 1 / (2 * math.sqrt(3))]) * T
    sig = ref.evaluate(at)
    assert abs(abs(sig.r_dot[0, 0]) - v_pk) <= 1e-14 * v_pk
    assert abs(abs(sig.r_ddot[1, 0]) - a_pk) <= 1e-13 * a_pk and abs(abs(sig.r_ddot[2, 0]) - a_pk) <= 1e-13 * a_pk
    grid = ref.evaluate(np.linspace(-0.1 * T, 1.1 * T, 2001))
    assert np.abs(grid.r_dot).max() <= v_pk * (1 + 1e-14) and np.abs(grid.r_ddot).max() <= a_pk * (1 + 1e-13)
    env = ref.envelope()
    assert env.v_peak[0] == pytest.approx(v_pk, rel=1e-15) and env.a_peak[0] == pytest.approx(a_pk, rel=1e-15)
    assert env.lo[0] == min(q0, q0 + dq) and env.hi[0] == max(q0, q0 + dq)
    # monotone: the move never leaves [q0, q1] (to rounding) and r_dot never changes sign
    assert np.all(np.sign(grid.r_dot[:, 0]) * np.sign(dq) >= 0)
    lo, hi = min(q0, q0 + dq), max(q0, q0 + dq)
    assert np.all(grid.r >= lo - 4e-16 * (abs(lo) + 1)) and np.all(grid.r <= hi + 4e-16 * (abs(hi) + 1))


# ------------------------------------------------------------------ durations from limits
@settings(deadline=None, max_examples=100)
@given(
    d=st.floats(1e-4, 10) | st.floats(-10, -1e-4),
    v=st.floats(1e-2, 100) | st.none(),
    a=st.floats(1e-2, 1000) | st.none(),
)
def test_the_limits_derived_duration_is_the_shortest_feasible(d, v, a):
    if v is None and a is None:
        with pytest.raises(InputError, match="needs v_max or a_max"):
            quintic_duration(d, v, a)
        return
    T = quintic_duration(d, v, a)
    v_pk, a_pk = 15 / 8 * abs(d) / T, 10 / math.sqrt(3) * abs(d) / T**2
    # the binding limit is met to rounding, the other one is not exceeded
    rel_v = math.inf if v is None else (v - v_pk) / v
    rel_a = math.inf if a is None else (a - a_pk) / a
    assert min(rel_v, rel_a) <= 1e-14 and rel_v >= -1e-15 and rel_a >= -1e-15
    limits = TrajectoryLimits(v_max=v, a_max=a)
    limits.check(QuinticReference(0.0, d, T))  # feasible exactly (TrajectoryLimits' own arithmetic)
    with pytest.raises(InputError, match="leaves the limits: axis 0 has peak (velocity|acceleration)"):
        limits.check(QuinticReference(0.0, d, T * (1 - 1e-9)))


def test_duration_by_hand():
    assert quintic_duration(1.0, v_max=1.875) == 1.0  # 15/8 * 1 / 1.875
    assert quintic_duration(-2.0, a_max=10 / math.sqrt(3) * 2 / 4.0) == pytest.approx(2.0, rel=1e-15)
    assert quintic_duration(0.0, v_max=1.0) == 0.0
    # both given: the larger; velocity binds for a long move, acceleration for a short one
    assert quintic_duration(10.0, 1.0, 100.0) == pytest.approx(18.75, rel=1e-15)
    assert quintic_duration(0.01, 1.0, 1.0) == pytest.approx(math.sqrt(0.1 / math.sqrt(3)), rel=1e-15)
    with pytest.raises(InputError, match="v_max must be > 0"):
        quintic_duration(1.0, v_max=0.0)


def test_from_limits_synchronised_and_per_axis():
    limits = TrajectoryLimits(v_max=(1.0, 2.0), a_max=(50.0, 50.0))
    sync = QuinticReference.from_limits((0.0, 0.0), (1.0, 1.0), limits, t0_s=0.5)
    own = QuinticReference.from_limits((0.0, 0.0), (1.0, 1.0), limits, t0_s=0.5, synchronise=False)
    assert sync.duration_s == (1.875, 1.875) and own.duration_s == (1.875, 0.9375)
    assert sync.t0_s == (0.5,)
    with pytest.raises(InputError, match="axis 1 goes up to 4.0, above q_hi = 3.0"):
        QuinticReference.from_limits(0.0, (1.0, 4.0), TrajectoryLimits(q_hi=3.0, v_max=1.0))


# ------------------------------------------------------------------ kernel against Python
@settings(deadline=None, max_examples=40)
@given(
    pts=st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=2, max_size=5),
    durs=st.lists(st.tuples(st.floats(0.05, 2), st.floats(0.05, 2)), min_size=4, max_size=4),
    gaps=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4),
    start=st.floats(-1, 1),
)
def test_the_compiled_kernel_agrees_with_python(pts, durs, gaps, start):
    K = len(pts) - 1
    starts, t = [], start
    for k in range(K):
        starts.append(t)
        t += max(durs[k]) + gaps[k] + 1e-3
    ref = WaypointReference(pts, starts, durs[:K])
    times = np.concatenate(
        [np.linspace(start - 0.5, t + 0.5, 301), starts, [s + max(d) for s, d in zip(starts, durs[:K], strict=True)]]
    )
    ker = kernel_series(ref, times, 2)
    np.testing.assert_array_equal(ker, np.stack(ref.evaluate(times)))  # the same formulas, bit for bit
    for j, x in enumerate(times):
        for i in range(2):
            k = max([k for k in range(K) if x >= starts[k]], default=None)
            if k is None:
                want = (pts[0][i], 0.0, 0.0)
            else:
                want = python_quintic(pts[k][i], pts[k + 1][i], starts[k], durs[k][i], x)
            got = ker[:, j, i]
            for g, w, scale in zip(got, want, (1.0, 1 / durs[0][i], 1 / min(d[i] for d in durs) ** 2), strict=True):
                assert abs(g - w) <= 1e-13 * 4 * (1 + scale)


def test_kernel_spec_layout():
    ref = WaypointReference([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]], [0.0, 10.0], [[1.0, 2.0], 3.0])
    kind, prm = ref.kernel_spec(n=2)
    assert kind == REF_SEGMENTS == 3 and prm.flags.c_contiguous and prm.dtype == np.float64
    assert prm.tolist() == [2.0, 0.0, 0.0, 10.0, 10.0, 1.0, 2.0, 3.0, 3.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    kind, prm = QuinticReference(0.0, 1.0, 2.0, t0_s=0.5).kernel_spec(n=2)
    assert prm.tolist() == [1.0, 0.5, 0.5, 2.0, 2.0, 0.0, 0.0, 1.0, 1.0]


# ------------------------------------------------------------------ waypoints and minimum jerk
def test_waypoints_hold_and_dwell():
    ref = WaypointReference([0.0, 1.0, -1.0], start_times_s=[1.0, 4.0], durations_s=[2.0, 2.0])
    r, rd, rdd = ref.evaluate([0.0, 1.0, 2.0, 3.0, 3.5, 4.0, 5.0, 6.0, 9.0])
    assert r[:, 0].tolist() == [0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 0.0, -1.0, -1.0]
    assert rd[[0, 1, 3, 4, 5, 7, 8], 0].tolist() == [0.0] * 7 and rdd[[0, 1, 3, 4, 5, 7, 8], 0].tolist() == [0.0] * 7
    assert rd[2, 0] == 15 / 16 and rd[6, 0] == -15 / 8  # mid-moves: 15/8 dq / T


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"start_times_s": [0.0, 0.0]}, "strictly increasing"),
        ({"start_times_s": [1.0, 0.5]}, "strictly increasing"),
        ({"start_times_s": [0.0, 1.5]}, "segment 0 of axis 0 ends at 2 s, after segment 1 starts"),
        ({"start_times_s": [0.0]}, "points has 3 waypoints; 1 start times need 2"),
        ({"durations_s": [2.0]}, "durations_s has 1 entries; 2 start times need 2"),
        ({"durations_s": [0.0, 1.0]}, "segment 0 moves axis 0 by 1 in zero time"),
        ({"durations_s": [-1.0, 1.0]}, "durations must be >= 0"),
        ({"points": [[0.0, 1.0], [1.0, 2.0, 3.0], 0.0]}, "different lengths"),
        ({"points": []}, "non-empty list"),
        ({"points": [0.0, float("nan"), 1.0]}, "finite"),
    ],
)
def test_bad_waypoints_are_input_errors(kwargs, match):
    base = {"points": [0.0, 1.0, -1.0], "start_times_s": [0.0, 3.0], "durations_s": [2.0, 2.0]}
    with pytest.raises(InputError, match=match):
        WaypointReference(**(base | kwargs))


def test_quintic_rejects_bad_fields():
    with pytest.raises(InputError, match="zero time"):
        QuinticReference(0.0, 1.0, 0.0)
    QuinticReference((0.0, 1.0), (0.5, 1.0), (1.0, 0.0))  # zero duration on the axis that stays
    with pytest.raises(InputError, match="duration_s must be >= 0"):
        QuinticReference(0.0, 1.0, -1.0)
    with pytest.raises(InputError, match="different lengths"):
        QuinticReference((0.0, 1.0), (0.0, 1.0, 2.0), 1.0)
    with pytest.raises(InputError, match="QuinticReference has 2 axes, the plant has 3"):
        QuinticReference((0.0, 1.0), 1.0, 1.0).kernel_spec(n=3)


def test_minimum_jerk_durations_dwell_and_binding_limits():
    limits = TrajectoryLimits(v_max=(1.0, 0.5), a_max=(4.0, 4.0))
    pts = [[0.0, 0.0], [1.0, 0.2], [1.0, -0.8]]
    sync = minimum_jerk(pts, limits, t0_s=0.5, dwell_s=0.25)
    own = minimum_jerk(pts, limits, t0_s=0.5, dwell_s=0.25, synchronise=False)
    T0 = [quintic_duration(1.0, 1.0, 4.0), quintic_duration(0.2, 0.5, 4.0)]
    T1 = [0.0, quintic_duration(1.0, 0.5, 4.0)]
    assert own.durations_s == (tuple(T0), tuple(T1))
    assert sync.durations_s == ((max(T0),) * 2, (max(T1),) * 2)
    for ref in (sync, own):
        assert ref.start_times_s == (0.5, 0.5 + max(T0) + 0.25)
        env = ref.envelope()
        assert np.all(env.v_peak <= limits.v_max) and np.all(env.a_peak <= limits.a_max)
    # per axis, each axis' binding limit is met: axis 0 of move 0 by velocity (15/8 / 1 > sqrt(10/sqrt3 / 4))
    assert own.envelope().v_peak[0] == pytest.approx(1.0, rel=1e-15)
    assert own.envelope().v_peak[1] == pytest.approx(0.5, rel=1e-15)


def test_minimum_jerk_needs_rate_limits_and_two_points():
    with pytest.raises(InputError, match="needs v_max or a_max"):
        minimum_jerk([0.0, 1.0], TrajectoryLimits(q_lo=-1.0, q_hi=1.0))
    with pytest.raises(InputError, match="at least 2 waypoints"):
        minimum_jerk([0.0], TrajectoryLimits(v_max=1.0))
    with pytest.raises(InputError, match="goes up to 2.0, above q_hi = 1.5"):
        minimum_jerk([0.0, 2.0], TrajectoryLimits(q_hi=1.5, v_max=1.0))
    with pytest.raises(InputError, match="limits must be a TrajectoryLimits"):
        minimum_jerk([0.0, 2.0], {"v_max": 1.0})


# ------------------------------------------------------------------ the plant's limits
def test_limits_from_the_arm_working_range():
    arm = mpadrc.plant("two-link-arm")
    limits = TrajectoryLimits.from_plant(arm, a_max=20.0)
    wr = arm.working_range
    assert limits.q_lo == tuple(wr.q_lo) and limits.q_hi == tuple(wr.q_hi) and limits.v_max == tuple(wr.qd_max)
    assert limits.axis_names == tuple(arm.axis_names)
    # just inside and just outside the position bound pi
    limits.check(QuinticReference(0.0, (math.pi, 0.0), 10.0))
    with pytest.raises(InputError, match=r"axis 0 \(shoulder\) goes up to 3.1415926535897936, above q_hi"):
        limits.check(QuinticReference(0.0, (math.nextafter(math.pi, 4.0), 0.0), 10.0))
    # the velocity bound qd_max = 4 pi: T = 15/8 * 1 / (4 pi) is the edge
    T = 15 / 8 / (4 * math.pi)
    ok = QuinticReference(0.0, 1.0, T * (1 + 1e-12))
    TrajectoryLimits.from_plant(arm).check(ok, 2)
    with pytest.raises(InputError, match="peak velocity"):
        TrajectoryLimits.from_plant(arm).check(QuinticReference(0.0, 1.0, T * (1 - 1e-9)), 2)
    with pytest.raises(InputError, match="peak acceleration"):
        limits.check(QuinticReference(0.0, 1.0, math.sqrt(10 / math.sqrt(3) / 20.0) * (1 - 1e-9)), 2)


def test_limits_check_other_references_and_refuse_callables():
    limits = TrajectoryLimits(q_lo=-1.0, q_hi=1.0, v_max=10.0, a_max=100.0)
    limits.check(ConstantReference(0.5), 2)
    limits.check(SinusoidReference(0.5, 1.0), 2)  # 0.5 * 2 pi < 10, 0.5 (2 pi)^2 < 100
    with pytest.raises(InputError, match="peak acceleration"):
        limits.check(SinusoidReference(0.5, 3.0), 2)  # 0.5 (6 pi)^2 = 177
    with pytest.raises(InputError, match="goes down to -1.5"):
        limits.check(SinusoidReference(1.0, 0.1, offset=-0.5))
    from mpadrc.sim.references import CallableReference

    with pytest.raises(InputError, match="no closed-form envelope"):
        limits.check(CallableReference(lambda t: t), 1)
    with pytest.raises(InputError, match="q_lo must be <= q_hi"):
        TrajectoryLimits(q_lo=1.0, q_hi=0.0)
    with pytest.raises(InputError, match="a_max must be > 0"):
        TrajectoryLimits(a_max=0.0)


def test_a_linear_plant_default_range_is_one_point():
    """LinearPlant's default working range is the point q = 0: any move leaves it (give explicit limits)."""
    plant = mpadrc.LinearPlant(A1=[[1.0]], A0=[[4.0]], B=[[2.0]])
    with pytest.raises(InputError, match="goes up to 0.1, above q_hi = 0.0"):
        TrajectoryLimits.from_plant(plant).check(QuinticReference(0.0, 0.1, 1.0))
    with pytest.raises(InputError, match="has no working_range"):
        TrajectoryLimits.from_plant(object())


# ------------------------------------------------------------------ closed loop
def test_a_linear_plant_follows_a_quintic_far_better_than_a_step():
    """MP-ADRC on a 2-axis Eq. (21) plant: the quintic is tracked within 2 % of the move, the step's error is the
    whole move at t = 0 and saturates the actuator; the engine's recorded reference is the kernel's."""
    plant = mpadrc.LinearPlant(A1=[[1.0, 0.0], [0.0, 2.0]], A0=[[4.0, 0.0], [0.0, 1.0]], B=[[2.0, 0.0], [0.0, 1.0]])
    ctrl = mpadrc.mp_adrc(20.0, 400.0, [50.0, 25.0])
    goal = np.array([0.1, -0.2])
    quintic = QuinticReference(0.0, tuple(goal), (0.5, 0.8), t0_s=0.2)
    runs = {}
    for name, ref in (("quintic", quintic), ("step", ConstantReference(tuple(goal)))):
        runs[name] = mpadrc.simulate(
            plant, ctrl, ref, Ts=1e-4, duration=2.0, actuator=mpadrc.Actuator(50.0), transient_s=0.0
        )
    q, s = runs["quintic"], runs["step"]
    assert not q.metrics.diverged and not s.metrics.diverged
    np.testing.assert_array_equal(q.q_ref, quintic.evaluate(q.t, n=2).r)
    np.testing.assert_array_equal(q.qd_ref, quintic.evaluate(q.t, n=2).r_dot)
    err_q, err_s = np.asarray(q.metrics.max_abs_error), np.asarray(s.metrics.max_abs_error)
    assert np.all(err_q < 0.02 * np.abs(goal))
    assert np.all(err_s >= 0.999 * np.abs(goal))  # the step starts a whole move away
    assert np.all(err_q < 0.05 * err_s)
    assert q.metrics.saturation_fraction == 0.0 and s.metrics.saturation_fraction > 0.0
    assert abs(q.q[-1] - goal).max() < 1e-3


def test_minimum_jerk_through_a_repeated_waypoint_without_dwell():
    """A move of zero length takes no time: the next move starts at once (the next float, start times increase)."""
    ref = minimum_jerk([0.0, 0.0, 1.0], TrajectoryLimits(v_max=1.0))
    assert ref.durations_s == ((0.0,), (1.875,)) and ref.start_times_s == (0.0, math.nextafter(0.0, 1.0))
    assert ref.evaluate([0.0, 0.9375, 1.875]).r[:, 0].tolist() == [0.0, 0.5, 1.0]
