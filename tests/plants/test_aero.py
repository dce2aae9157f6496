"""Tests of the quasi-steady blade-element aerodynamics (mpadrc_gouvea2023.plant.aero).

Notation: K = rho C_N C / 2, g = [0, cos a, -sin a cos b] (so that
omega_b,y = g . qd), l the span.  In still air v_n(r) = r omega_b,y and
S = int_0^l r v_n |v_n| dr = omega_b,y |omega_b,y| l^4 / 4, tau_v = -K S g.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mpadrc_gouvea2023.plant.aero import (
    aero_kernel_params,
    aero_torque,
    aero_torque_chordwise_kernel,
    aero_torque_core,
    aero_torque_kernel,
    aero_torque_reference,
    chord_quadrature,
    span_quadrature,
)
from mpadrc_gouvea2023.plant.params import AeroParams, get_parameter_set

WING = get_parameter_set("gouvea2023-sim1")
PRM = aero_kernel_params(WING)
L = WING.span_m
C = WING.chord_m
K = 0.5 * PRM[4] * PRM[5] * PRM[1]

angle = st.floats(-math.pi, math.pi, allow_nan=False)
rate = st.floats(-50.0, 50.0, allow_nan=False)
speed = st.floats(-20.0, 20.0, allow_nan=False)
vec_angle = st.tuples(angle, angle, angle).map(np.array)
vec_rate = st.tuples(rate, rate, rate).map(np.array)
vec_wind = st.tuples(speed, speed, speed).map(np.array)


def kernel(q, qd, wind, prm=PRM, n=8):
    x, w = span_quadrature(L, n)
    out = np.full(3, np.nan)
    aero_torque_kernel(np.asarray(q, float), np.asarray(qd, float), np.asarray(wind, float), prm, x, w, out)
    return out


def chordwise(q, qd, wind, prm=PRM, n=8, m=4):
    x, w = span_quadrature(L, n)
    y, wy = chord_quadrature(C, m)
    out = np.full(3, np.nan)
    aero_torque_chordwise_kernel(
        np.asarray(q, float), np.asarray(qd, float), np.asarray(wind, float), prm, x, w, y, wy, out
    )
    return out


def rotation(q):
    """R = Rx(gamma) Ry(beta) Rz(alpha), written out independently of the module."""
    a, b, g = q
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    rx = np.array([[1, 0, 0], [0, np.cos(g), -np.sin(g)], [0, np.sin(g), np.cos(g)]])
    return rx @ ry @ rz


def omega_by(q, qd):
    return math.cos(q[0]) * qd[1] - math.sin(q[0]) * math.cos(q[1]) * qd[2]


def g_vec(q):
    return np.array([0.0, math.cos(q[0]), -math.sin(q[0]) * math.cos(q[1])])


def exact_S(a, b, span):
    """Closed form of S = int_0^l r (a + b r)|a + b r| dr, split where v_n changes sign."""

    def F(r):  # antiderivative of r (a + b r)^2
        return a * a * r * r / 2 + 2 * a * b * r**3 / 3 + b * b * r**4 / 4

    cuts = [0.0, span]
    if a * (a + b * span) < 0.0:  # v_n changes sign inside (0, l)
        cuts.insert(1, -a / b)
    total = 0.0
    for lo, hi in zip(cuts[:-1], cuts[1:], strict=True):
        mid = 0.5 * (lo + hi)
        total += math.copysign(1.0, a + b * mid) * (F(hi) - F(lo))
    return total


# --- zero relative air velocity -------------------------------------------------------


@settings(deadline=None)
@given(q=vec_angle)
def test_zero_torque_in_still_air_at_rest(q):
    assert np.array_equal(kernel(q, np.zeros(3), np.zeros(3)), np.zeros(3))
    assert np.array_equal(chordwise(q, np.zeros(3), np.zeros(3)), np.zeros(3))


@settings(deadline=None)
@given(q=vec_angle, wind=vec_wind)
def test_zero_torque_for_uniform_wind_parallel_to_plate(q, wind):
    """A wind in the plane of the plate (V . n = 0) at rest produces no normal force."""
    n = rotation(q)[:, 2]
    v_par = wind - (wind @ n) * n
    scale = K * (1.0 + v_par @ v_par) * L**2
    assert np.max(np.abs(kernel(q, np.zeros(3), v_par))) <= 1e-12 * scale
    assert np.max(np.abs(chordwise(q, np.zeros(3), v_par))) <= 1e-12 * scale


# --- passivity in still air -------------------------------------------------------------


@settings(max_examples=200, deadline=None)
@given(q=vec_angle, qd=vec_rate)
def test_still_air_power_is_never_positive_and_matches_closed_form(q, qd):
    """tau_v . qd = -K S g . qd = -K |omega_b,y|^3 l^4 / 4 <= 0 (span-line model).

    The dot product cancels when omega_b,y is small beside qd, so its rounding error is bounded by the
    size of its terms, sum |tau_i qd_i| (Higham, Accuracy and Stability of Numerical Algorithms, 2002,
    Eq. 3.5: |fl(x.y) - x.y| <= gamma_n |x|.|y|), not by the result: the tolerance is 1e-12 of that sum
    (tau itself carries the kernel's own few-ulp error in every entry).
    """
    tau = kernel(q, qd, np.zeros(3))
    power = tau @ qd
    w = omega_by(q, qd)
    expected = -K * abs(w) ** 3 * L**4 / 4
    assert power <= 0.0
    terms = float(np.abs(tau) @ np.abs(qd))
    assert power == pytest.approx(expected, rel=1e-12, abs=1e-12 * terms + 1e-300)


@settings(max_examples=200, deadline=None)
@given(q=vec_angle, qd=vec_rate)
def test_still_air_power_is_never_positive_chordwise(q, qd):
    assert chordwise(q, qd, np.zeros(3)) @ qd <= 1e-15 * (1.0 + qd @ qd) ** 1.5


def test_alpha_component_is_identically_zero():
    """A normal force has no moment about the normal axis through the hinge (the alpha axis)."""
    rng = np.random.default_rng(7)
    for _ in range(50):
        q, qd, v = rng.normal(size=3), 10 * rng.normal(size=3), 5 * rng.normal(size=3)
        assert kernel(q, qd, v)[0] == 0.0
        assert chordwise(q, qd, v)[0] == 0.0
        ref = aero_torque_reference(q, qd, v, PRM, *span_quadrature(L, 8))
        assert abs(ref[0]) <= 1e-14 * np.max(np.abs(ref))


# --- quadrature -------------------------------------------------------------------------


@settings(deadline=None)
@given(q=vec_angle, qd=vec_rate)
def test_still_air_is_exact_from_two_span_points(q, qd):
    """In still air the integrand r v_n |v_n| = sign(w) w^2 r^3 is a cubic: 2 points are exact."""
    w = omega_by(q, qd)
    exact = -K * w * abs(w) * L**4 / 4 * g_vec(q)
    scale = K * w * w * L**4 + 1e-300
    for n in (2, 3, 8, 17):
        assert np.max(np.abs(kernel(q, qd, np.zeros(3), n=n) - exact)) <= 1e-13 * scale


def test_one_span_point_is_not_exact():
    """The midpoint rule cannot integrate the cubic: guards against a vacuous exactness test."""
    q, qd = np.zeros(3), np.array([0.0, 3.0, 0.0])
    exact = -K * 9.0 * L**4 / 4
    assert abs(kernel(q, qd, np.zeros(3), n=1)[1] - exact) > 0.1 * abs(exact)


def test_converges_in_span_points_when_flow_reverses_on_the_span():
    """With wind, v_n = a + b r changes sign at r0 = -a/b inside the span; S has a kink.

    Compared with the piecewise closed form of S, the error must fall as the
    number of Gauss points grows (it is not exact at any n), and be small at 8.
    """
    q = np.array([0.2, 0.3, -0.1])
    qd = np.array([1.0, -8.0, 2.0])
    n_vec = rotation(q)[:, 2]
    b = omega_by(q, qd)
    a = -b * 0.37 * L  # v_n vanishes at 37 % of the span
    wind = a * n_vec
    exact = -K * exact_S(a, b, L) * g_vec(q)
    errs = [np.max(np.abs(kernel(q, qd, wind, n=n) - exact)) for n in (2, 4, 8, 16, 32, 64)]
    scale = np.max(np.abs(exact))
    assert all(e2 < e1 for e1, e2 in zip(errs[:-1], errs[1:], strict=True)), errs
    assert errs[2] < 1e-2 * scale
    assert errs[-1] < 1e-4 * scale
    assert errs[0] > 1e-6 * scale  # the kink really is there


@settings(deadline=None)
@given(q=vec_angle, qd=vec_rate, wind=vec_wind)
def test_matches_closed_form_without_sign_change(q, qd, wind):
    """If v_n keeps one sign over [0, l] the integrand is a cubic and 2+ points are exact."""
    a = wind @ rotation(q)[:, 2]
    b = omega_by(q, qd)
    if (a * (a + b * L)) <= 0.0:
        return  # sign change: covered by the convergence test
    exact = -K * exact_S(a, b, L) * g_vec(q)
    scale = K * (abs(a) + abs(b) * L) ** 2 * L**2
    assert np.max(np.abs(kernel(q, qd, wind, n=2) - exact)) <= 1e-12 * scale


def test_span_quadrature_nodes_and_weights():
    x, w = span_quadrature(0.279, 8)
    assert x.shape == w.shape == (8,)
    assert np.all((x > 0) & (x < 0.279)) and np.all(np.diff(x) > 0)
    for k in range(16):  # exact for degree <= 15
        assert w @ x**k == pytest.approx(0.279 ** (k + 1) / (k + 1), rel=1e-13)
    y, wy = chord_quadrature(0.112, 1)
    assert y.tolist() == [0.0] and wy.tolist() == pytest.approx([0.112], rel=1e-15)


# --- parameters -------------------------------------------------------------------------


@settings(deadline=None)
@given(q=vec_angle, qd=vec_rate, wind=vec_wind, factor=st.floats(0.01, 100.0))
def test_linear_in_air_density_and_normal_force_coefficient(q, qd, wind, factor):
    base = kernel(q, qd, wind)
    scale = np.max(np.abs(base)) + 1e-300
    for idx in (4, 5):
        prm = PRM.copy()
        prm[idx] *= factor
        scaled = kernel(q, qd, wind, prm=prm)
        assert np.max(np.abs(scaled - factor * base)) <= 1e-13 * factor * scale
        scaled_c = chordwise(q, qd, wind, prm=prm)
        base_c = chordwise(q, qd, wind)
        assert np.max(np.abs(scaled_c - factor * base_c)) <= 1e-13 * factor * (np.max(np.abs(base_c)) + 1e-300)


def test_switched_off_writes_zeros():
    prm = aero_kernel_params(WING, AeroParams(enabled=False))
    assert prm[6] == 0.0
    args = (np.array([0.1, 0.2, 0.3]), np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0]))
    assert np.array_equal(kernel(*args, prm=prm), np.zeros(3))
    assert np.array_equal(chordwise(*args, prm=prm), np.zeros(3))
    assert np.array_equal(aero_torque_reference(*args, prm, *span_quadrature(L, 8)), np.zeros(3))


def test_kernel_params_match_wing_model_if_available():
    wing_mod = pytest.importorskip("mpadrc_gouvea2023.plant.wing")
    model = wing_mod.WingModel.from_set("gouvea2023-sim1")
    np.testing.assert_array_equal(model.kernel_params(), PRM)


# --- kernel against the direct numpy reference ------------------------------------------


@settings(max_examples=200, deadline=None)
@given(q=vec_angle, qd=vec_rate, wind=vec_wind, n=st.integers(1, 16))
def test_kernel_equals_reference(q, qd, wind, n):
    """The kernel's simplified algebra equals the vector-by-vector definition to round-off."""
    x, w = span_quadrature(L, n)
    ref = aero_torque_reference(q, qd, wind, PRM, x, w)
    scale = K * (np.abs(wind).sum() + np.abs(qd).sum() * L + 1.0) ** 2 * L**2
    assert np.max(np.abs(kernel(q, qd, wind, n=n) - ref)) <= 1e-13 * scale
    out = np.empty(3)
    sc = [f(v) for v in q for f in (math.sin, math.cos)]
    aero_torque_core(*sc, qd, wind, PRM, x, w, out)
    assert np.max(np.abs(out - ref)) <= 1e-13 * scale


@settings(max_examples=100, deadline=None)
@given(q=vec_angle, qd=vec_rate, wind=vec_wind, m=st.integers(1, 8))
def test_chordwise_kernel_equals_reference(q, qd, wind, m):
    x, w = span_quadrature(L, 6)
    y, wy = chord_quadrature(C, m)
    ref = aero_torque_reference(q, qd, wind, PRM, x, w, y, wy)
    scale = K * (np.abs(wind).sum() + np.abs(qd).sum() * (L + C) + 1.0) ** 2 * L**2
    assert np.max(np.abs(chordwise(q, qd, wind, n=6, m=m) - ref)) <= 1e-13 * scale


def test_chordwise_with_one_chord_point_is_the_span_line_model():
    rng = np.random.default_rng(3)
    for _ in range(50):
        q, qd, v = rng.normal(size=3), 10 * rng.normal(size=3), 5 * rng.normal(size=3)
        np.testing.assert_allclose(chordwise(q, qd, v, m=1), kernel(q, qd, v), rtol=1e-13, atol=0)


# --- closed forms -----------------------------------------------------------------------


@pytest.mark.parametrize("alpha", [0.0, 0.4, -1.1, 2.5])
@pytest.mark.parametrize("w", [3.0, -7.0])
def test_pure_flapping_rate_closed_form(alpha, w):
    """Pure beta rate w in still air at q = (alpha, beta, gamma).

    omega_w = w Rx(gamma) e_y, so omega_b = w Rz(alpha)^T e_y = w (sin a, cos a, 0) and
    omega_b,y = w cos a.  Along the span v_n(r) = r w cos a, the line force per unit
    span is K (r w cos a)|r w cos a| n, and its moment about the hinge,
    int_0^l r R e_x x (...) n dr, is -K (w cos a)|w cos a| (l^4/4) R e_y.
    Projected by J_w^T (J_w^T R e_y = g = (0, cos a, -sin a cos b)):

        tau_v = -K (w cos a)|w cos a| l^4/4 * (0, cos a, -sin a cos b).

    At alpha = 0 this is the textbook -K w|w| l^4/4 about the flapping axis alone.
    """
    beta, gamma = 0.3, -0.7
    q = np.array([alpha, beta, gamma])
    qd = np.array([0.0, w, 0.0])
    wy = w * math.cos(alpha)
    expected = -K * wy * abs(wy) * L**4 / 4 * np.array([0.0, math.cos(alpha), -math.sin(alpha) * math.cos(beta)])
    np.testing.assert_allclose(kernel(q, qd, np.zeros(3)), expected, rtol=1e-13, atol=1e-18)
    x, wt = span_quadrature(L, 8)
    np.testing.assert_allclose(aero_torque_reference(q, qd, np.zeros(3), PRM, x, wt), expected, rtol=1e-12, atol=1e-18)


def test_pure_lead_lag_and_feathering_rates_have_no_span_line_torque():
    """At q = 0: alpha rate rotates the plate in its plane (omega_b = w e_z) and gamma rate
    about the span (omega_b = w e_x); neither moves the span line along the normal."""
    for qd in ([5.0, 0, 0], [0, 0, 5.0]):
        assert np.array_equal(kernel(np.zeros(3), np.array(qd), np.zeros(3)), np.zeros(3))


def test_feathering_rate_closed_form_chordwise():
    """Pure gamma rate w at q = 0 in the chord-wise model.

    omega_b = w e_x, v_n(r, y) = -y w, pressure (rho C_N/2) v_n|v_n|, body torque
    density f (y, -r, 0); h = J_b^T e_x = (0, 0, 1) at q = 0, so

        tau_gamma = (rho C_N/2) int_0^l dr int_{-C/2}^{C/2} y (-y w)|y w| dy
                  = -(rho C_N/2) w|w| l 2 (C/2)^4/4 = -(rho C_N/2) w|w| l C^4/32.

    The integrand |y|^3 has a kink at y = 0, so Gauss-Legendre converges but is not exact.
    """
    w = 6.0
    expected = -0.5 * PRM[4] * PRM[5] * w * abs(w) * L * C**4 / 32
    q, qd = np.zeros(3), np.array([0.0, 0.0, w])
    errs = [abs(chordwise(q, qd, np.zeros(3), m=m)[2] - expected) for m in (2, 4, 8, 16)]
    assert all(e2 < e1 for e1, e2 in zip(errs[:-1], errs[1:], strict=True))
    assert errs[-1] < 1e-3 * abs(expected)
    assert chordwise(q, qd, np.zeros(3), m=16)[1] == pytest.approx(0.0, abs=1e-15)


# --- complex step -----------------------------------------------------------------------


def test_reference_is_complex_step_differentiable():
    """d tau / d qd by complex step equals the analytic derivative in still air,
    d tau_v / d qd_j = -K 2 |omega_b,y| g_j l^4/4 g, and matches central differences in wind."""
    x, w = span_quadrature(L, 8)
    q = np.array([0.3, -0.2, 0.5])
    qd = np.array([0.7, 2.0, -1.5])
    h = 1e-30
    g = g_vec(q)
    jac_cs = np.empty((3, 3))
    for j in range(3):
        dq = qd.astype(complex)
        dq[j] += 1j * h
        jac_cs[:, j] = aero_torque_reference(q, dq, np.zeros(3), PRM, x, w).imag / h
    jac_exact = -K * 2 * abs(omega_by(q, qd)) * L**4 / 4 * np.outer(g, g)
    np.testing.assert_allclose(jac_cs, jac_exact, rtol=1e-12, atol=1e-18)

    wind = np.array([3.0, -1.0, 2.0])
    for j in range(3):
        zq = q.astype(complex)
        zq[j] += 1j * h
        d_cs = aero_torque_reference(zq, qd, wind, PRM, x, w).imag / h
        e = np.zeros(3)
        e[j] = 1e-6
        d_fd = (kernel(q + e, qd, wind) - kernel(q - e, qd, wind)) / 2e-6
        np.testing.assert_allclose(d_cs, d_fd, rtol=1e-6, atol=1e-12)


# --- validated API ----------------------------------------------------------------------


def test_aero_torque_api_matches_kernel():
    q, qd, v = [0.1, 0.2, 0.3], [1.0, -2.0, 3.0], [2.0, 0.5, -0.3]
    np.testing.assert_array_equal(aero_torque(q, qd, v, wing=WING), kernel(q, qd, v))
    np.testing.assert_array_equal(aero_torque(q, qd, v, wing=WING, chord_points=4), chordwise(q, qd, v))


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"q": [0.0, 0.0]}, "q"),
        ({"qd": [[0.0, 0.0, 0.0]]}, "qd"),
        ({"wind": [0.0, np.nan, 0.0]}, "wind"),
        ({"q": [0.0, np.inf, 0.0]}, "q"),
        ({"chord_points": -1}, "chord_points"),
        ({"chord_points": 1.5}, "chord_points"),
        ({"wing": "sim1"}, "wing"),
    ],
)
def test_aero_torque_rejects_bad_input(kwargs, name):
    args = {"q": [0.0] * 3, "qd": [0.0] * 3, "wind": [0.0] * 3, "wing": WING} | kwargs
    with pytest.raises(ValueError, match=name):
        aero_torque(args.pop("q"), args.pop("qd"), args.pop("wind"), **args)


@pytest.mark.parametrize(
    ("args", "name"),
    [((-0.2, 8), "span_m"), ((np.nan, 8), "span_m"), ((0.2, 0), "n_points"), ((0.2, 65), "n_points")],
)
def test_quadrature_rejects_bad_input(args, name):
    with pytest.raises(ValueError, match=name):
        span_quadrature(*args)
    with pytest.raises(ValueError, match=name.replace("span", "chord")):
        chord_quadrature(*args)
