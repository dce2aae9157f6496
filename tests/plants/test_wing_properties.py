"""Physics invariants of both wing variants (Eq. (1), Appendix A) on the working envelope."""

from __future__ import annotations

import numpy as np
import pytest
from _wing_helpers import BETA_MAX, VARIANTS, mass_matrix, prm_tuple, py, random_states
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from mpadrc_gouvea2023.plant.kernels import wing_acceleration
from mpadrc_gouvea2023.plant.params import get_parameter_set
from mpadrc_gouvea2023.plant.wing import WingModel

SETS = ("gouvea2023-sim1", "gouvea2023-sim2")
angle = st.floats(-np.pi, np.pi, allow_nan=False)
beta = st.floats(-BETA_MAX, BETA_MAX, allow_nan=False)
rate = st.floats(-20.0, 20.0, allow_nan=False)


@pytest.mark.parametrize("name", SETS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_inertia_symmetric_positive_definite_on_dense_grid(variant, name):
    p = prm_tuple(get_parameter_set(name))
    a = np.linspace(-np.pi, np.pi, 37)
    b = np.linspace(-BETA_MAX, BETA_MAX, 33)
    g = np.linspace(-np.pi, np.pi, 9)
    q = np.stack(np.meshgrid(a, b, g, indexing="ij")).reshape(3, -1)
    M = mass_matrix(variant, q, p)
    np.testing.assert_array_equal(M, np.swapaxes(M, -1, -2))
    eig = np.linalg.eigvalsh(M)
    # positive and bounded away from 0: cond(M) < 1e4 on the envelope (~3.4e3 at 80 deg)
    ratio = eig[:, 0] / eig[:, -1]
    assert ratio.min() > 1e-4
    np.linalg.cholesky(M)  # raises if any is not positive definite


@pytest.mark.parametrize("variant", VARIANTS)
def test_inertia_singular_at_gimbal_lock(variant):
    p = prm_tuple(get_parameter_set("gouvea2023-sim1"))
    M = mass_matrix(variant, np.array([[0.3], [np.pi / 2], [0.2]]), p)[0]
    eig = np.linalg.eigvalsh(M)
    assert abs(eig[0]) < 1e-15 * eig[-1]


def _mdot_fd(variant, q, qd, p, h=1e-6):
    qp = (q + h * qd)[:, None]
    qm = (q - h * qd)[:, None]
    return (mass_matrix(variant, qp, p)[0] - mass_matrix(variant, qm, p)[0]) / (2 * h)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    a=angle, b=beta, g=angle, ad=rate, bd=rate, gd=rate, variant=st.sampled_from(VARIANTS), name=st.sampled_from(SETS)
)
def test_mdot_minus_2c_skew_symmetric(a, b, g, ad, bd, gd, variant, name):
    wing = WingModel.from_set(name, variant=variant)
    q, qd = np.array([a, b, g]), np.array([ad, bd, gd])
    p = prm_tuple(wing.params)
    S = _mdot_fd(variant, q, qd, p) - 2 * wing.coriolis(q, qd)
    scale = np.abs(wing.inertia(q)).max() * (np.abs(qd).max() + 1e-3)
    np.testing.assert_allclose(S + S.T, 0.0, atol=1e-8 * scale)
    # and C qd is the Coriolis vector
    np.testing.assert_allclose(
        wing.coriolis(q, qd) @ qd, wing.coriolis_vector(q, qd), rtol=1e-12, atol=1e-14 * scale * np.abs(qd).max()
    )


@pytest.mark.parametrize("variant", VARIANTS)
def test_gravity_is_finite_difference_gradient_and_curl_free(variant):
    wing = WingModel.from_set("gouvea2023-sim1", variant=variant)
    p = prm_tuple(wing.params)
    pot = py("potential", variant)
    grav = py("gravity", variant)
    rng = np.random.default_rng(7)
    q_all, _ = random_states(rng, 50)
    h = 1e-5
    scale = wing.params.wing_mass_kg * wing.params.gravity_m_s2 * wing.params.span_m / 2
    for q in q_all:
        grad = np.empty(3)
        jac = np.empty((3, 3))
        for k in range(3):
            e = np.zeros(3)
            e[k] = h
            grad[k] = (pot(*(q + e), *p) - pot(*(q - e), *p)) / (2 * h)
            jac[:, k] = (np.array(grav(*(q + e), *p)) - np.array(grav(*(q - e), *p))) / (2 * h)
        np.testing.assert_allclose(wing.gravity(q), grad, atol=1e-9 * scale)
        np.testing.assert_allclose(jac, jac.T, atol=1e-9 * scale)  # curl-free


def test_derived_gravity_differs_from_printed_away_from_zero_alpha_gamma():
    der = WingModel.from_set("gouvea2023-sim1")
    app = der.with_variant("appendix-a")
    q0 = np.array([0.0, 0.4, 0.0])
    np.testing.assert_allclose(der.gravity(q0), app.gravity(q0), atol=1e-17)
    q1 = np.array([0.5, 0.4, 0.3])
    assert np.abs(der.gravity(q1) - app.gravity(q1)).max() > 1e-3


def _free_motion(wing: WingModel, x0: np.ndarray):
    args = wing.kernel_args()
    zero = np.zeros(3)
    out = np.empty(3)

    def rhs(_t, x):
        wing_acceleration(
            np.ascontiguousarray(x[:3]),
            np.ascontiguousarray(x[3:]),
            zero,
            zero,
            args.prm,
            args.gl_x,
            args.gl_w,
            args.variant,
            out,
        )
        return np.concatenate([x[3:], out])

    sol = solve_ivp(rhs, (0.0, 2.0), x0, method="DOP853", rtol=1e-13, atol=1e-13, t_eval=np.linspace(0.0, 2.0, 201))
    assert sol.status == 0
    return sol


ENERGY_CASES = [
    ("derived", "gouvea2023-sim1", [0.1, 0.0, 0.0, 40.0, 0.0, 0.0]),
    ("derived", "gouvea2023-sim1", [0.15, -0.1, 0.2, 40.0, 0.3, -0.4]),
    ("derived", "gouvea2023-sim2", [-0.1, 0.05, -0.2, 40.0, -0.5, 0.2]),
    ("appendix-a", "gouvea2023-sim1", [0.1, 0.0, 0.0, 40.0, 0.0, 0.0]),
    ("appendix-a", "gouvea2023-sim1", [0.1, 0.0, 0.1, 40.0, 0.0, 0.0]),
]


@pytest.mark.parametrize(("variant", "name", "x0"), ENERGY_CASES)
def test_free_motion_conserves_energy(variant, name, x0):
    """Spinning about alpha (gyroscopic) keeps beta in the envelope under gravity, 2 s."""
    wing = WingModel.from_set(name, variant=variant).without_aero()
    sol = _free_motion(wing, np.array(x0))
    assert np.abs(sol.y[1]).max() < BETA_MAX  # the test only means something inside
    E = np.array([wing.energy(x[:3], x[3:]).total for x in sol.y.T])
    ek = np.array([wing.energy(x[:3], x[3:]).kinetic for x in sol.y.T])
    drift = np.abs(E - E[0]).max() / abs(E[0])
    assert drift < 1e-8
    # the check is not vacuous: kinetic energy is exchanged with potential energy
    assert np.ptp(ek) > 1e3 * drift * abs(E[0])


def test_energy_test_detects_a_non_conservative_model():
    """Control: drop C qd (wrong dynamics) and the same check fails."""
    wing = WingModel.from_set("gouvea2023-sim1").without_aero()
    x0 = np.array([0.15, -0.1, 0.2, 40.0, 0.3, -0.4])

    def rhs(_t, x):
        q, qd = x[:3], x[3:]
        rhs_v = -wing.gravity(q)
        return np.concatenate([qd, np.linalg.solve(wing.inertia(q), rhs_v)])

    sol = solve_ivp(rhs, (0.0, 0.5), x0, method="DOP853", rtol=1e-12, atol=1e-12)
    E = np.array([wing.energy(x[:3], x[3:]).total for x in sol.y.T])
    assert np.abs(E - E[0]).max() / abs(E[0]) > 1e-4
