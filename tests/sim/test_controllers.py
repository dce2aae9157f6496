"""Controllers: each realization against closed forms derived from the paper.

Sources: MP-ADRC Eq. (25)-(43) and (53); expanded ESO Eq. (68)-(70); standard
ADRC Eq. (11)-(15); augmented PD Eq. (76)-(77).
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mpadrc.controllers import Actuator, SampledESOWarning, augmented_pd, ladrc, mp_adrc
from mpadrc.controllers.modified_plant import expanded_observer_polynomial, observer_matrix


def freqresp(A, B, C, D, s):
    """Transfer matrix C (sI - A)^-1 B + D at complex s (batched solve)."""
    n = A.shape[0]
    return C @ np.linalg.solve(s * np.eye(n) - A, B) + D


def close_applied(ctrl):
    """Close u_applied = u (no saturation): the controller as seen by a linear loop."""
    n = ctrl.n
    ua = ctrl.input_slice("u_applied")
    A = ctrl.A + ctrl.B[:, ua] @ ctrl.C[:n]
    B = ctrl.B + ctrl.B[:, ua] @ ctrl.D[:n]
    C = ctrl.C + ctrl.D[:, ua] @ ctrl.C[:n]
    D = ctrl.D + ctrl.D[:, ua] @ ctrl.D[:n]
    return A, B, C, D


@settings(max_examples=40, deadline=None)
@given(p=st.floats(1.0, 500.0), w0=st.floats(100.0, 1e5))
def test_canonical_eso_polynomial_is_triple_root(p, w0):
    """Eq. (39)-(42): det(sI - (A_o - L C_o)) = (s + omega0)^3 exactly."""
    coeffs = np.poly(observer_matrix(p, w0, "canonical"))
    expected = np.array([1.0, 3 * w0, 3 * w0**2, w0**3])
    np.testing.assert_allclose(coeffs, expected, rtol=1e-9)


@settings(max_examples=40, deadline=None)
@given(p=st.floats(1.0, 500.0), w0=st.floats(100.0, 1e5))
def test_expanded_eso_polynomial_closed_form(p, w0):
    """Eq. (68): (s + w0)^3 + a1 (3 w0 - a1) s, derived by hand in mp_adrc."""
    coeffs = np.poly(observer_matrix(p, w0, "expanded"))
    a1 = 2 * p
    expected = np.array([1.0, 3 * w0, 3 * w0**2 + a1 * (3 * w0 - a1), w0**3])
    np.testing.assert_allclose(coeffs, expected, rtol=1e-9)
    np.testing.assert_allclose(expanded_observer_polynomial(p, w0), expected, rtol=1e-12)


def test_expanded_form_poles_leave_minus_omega0_for_table2():
    """Table 2 (p=80, w0=3e4): the triple root splits by about (d w0)^(1/3) ~ 7.5e3 rad/s."""
    w0 = 3e4
    poles = np.roots(expanded_observer_polynomial(80.0, w0))
    spread = np.max(np.abs(poles + w0))
    d = 160.0 * (3 * w0 - 160.0)
    assert spread == pytest.approx((d * w0) ** (1 / 3), rel=0.1)
    assert spread > 5e3


@pytest.mark.parametrize("form", ["canonical", "expanded"])
def test_controller_eso_poles(form):
    """The realization's observer modes are those of its per-axis observer matrix."""
    p, w0 = 80.0, 3e4
    ctrl = mp_adrc(p, w0, np.diag([5000.0, 4000.0, 3000.0]), form=form)
    A, *_ = close_applied(ctrl)
    ev = np.linalg.eigvals(A)
    fast = np.sort_complex(ev[np.abs(ev) > 1000])
    want = np.sort_complex(np.tile(np.roots(np.poly(observer_matrix(p, w0, form))), 3))
    # triple roots: eigenvalues are accurate to about eps^(1/3) relative
    assert fast.shape == want.shape
    assert np.max(np.abs(np.sort(fast.real) - np.sort(want.real))) < 1e-3 * w0


@pytest.mark.parametrize("anti_windup", ["clamp", "none"])
def test_mp_adrc_transfer_is_eq53_with_H(anti_windup):
    """Eq. (43)-(53): with u_applied = u, U = -H(s) beta0 (s+p)^2 / s (Y - R).

    The derivation: the ESO estimates Omega = (s+p)^2 Z - s U through H(s)
    (Eq. 47-48), and (s+p)^2 Z - s U = beta0 (s+p)^2 E because Z = beta0 E +
    s/(s+p)^2 U (Eq. 27, 29).  So the paper's Eq. (53) holds exactly with c0
    replaced by H(s).
    """
    p, w0 = 80.0, 3e4
    beta0 = np.array([[5000.0, 300.0, 0.0], [-200.0, 4000.0, 100.0], [0.0, 50.0, 3000.0]])
    ctrl = mp_adrc(p, w0, beta0, anti_windup=anti_windup)
    A, B, C, D = close_applied(ctrl)
    for w in (0.3, 10.0, 80.0, 1e3, 3e4, 2e5):
        s = 1j * w
        G = freqresp(A, B, C, D, s)
        H = w0**3 / (s + w0) ** 3
        want = -H * beta0 * (s + p) ** 2 / s
        np.testing.assert_allclose(G[:3, ctrl.input_slice("y")], want, rtol=1e-7)
        np.testing.assert_allclose(G[:3, ctrl.input_slice("r")], -want, rtol=1e-7)
        np.testing.assert_allclose(G[:3, ctrl.input_slice("r_dot")], 0.0, atol=1e-9)


def test_scaled_and_physical_realizations_agree():
    ctrl = mp_adrc(80.0, 3e4, 5000.0, n=3)
    sys_s, sys_p = ctrl.ss(), ctrl.ss(physical=True)
    assert np.linalg.cond(sys_s.A + np.eye(18)) < np.linalg.cond(sys_p.A + np.eye(18))
    for w in (1.0, 100.0, 1e4, 1e5):
        a = freqresp(sys_s.A, sys_s.B, sys_s.C, sys_s.D, 1j * w)
        b = freqresp(sys_p.A, sys_p.B, sys_p.C, sys_p.D, 1j * w)
        np.testing.assert_allclose(a, b, rtol=1e-8, atol=1e-8 * np.abs(b).max())


def test_ladrc_with_exact_b_gives_designed_poles():
    """Eq. (19): with B_hat = B on x'' = B u the loop poles are -omega0 (x3n) and those of
    s^2 + K2 s + K1 (a double pole at -omega_c for the bandwidth parametrization)."""
    Bm = np.array([[1300.0, 40.0, -10.0], [40.0, 900.0, 30.0], [-10.0, 30.0, 1100.0]])
    w0, wc = 2000.0, 150.0
    ctrl = ladrc(Bm, w0, omega_c=wc)
    n = 3
    Ac, Bc, Cc, Dc = close_applied(ctrl)
    Y = ctrl.input_slice("y")
    # plant x'' = B u, states [x, x'], y = x
    Ap = np.block([[np.zeros((n, n)), np.eye(n)], [np.zeros((n, n)), np.zeros((n, n))]])
    Bp = np.vstack([np.zeros((n, n)), Bm])
    Cp = np.hstack([np.eye(n), np.zeros((n, n))])
    Acl = np.block([[Ap + Bp @ Dc[:n, Y] @ Cp, Bp @ Cc[:n]], [Bc[:, Y] @ Cp, Ac]])
    ev = np.linalg.eigvals(Acl)
    near_c = ev[np.abs(ev + wc) < 0.2 * wc]
    near_o = ev[np.abs(ev + w0) < 0.2 * w0]
    assert len(near_c) == 2 * n and len(near_o) == 3 * n
    np.testing.assert_allclose(np.poly(near_c)[:3], np.poly([-wc] * 6)[:3], rtol=1e-4)


def test_ladrc_rejects_singular_b_hat():
    with pytest.raises(ValueError, match="invertible"):
        ladrc(np.zeros((3, 3)), 1e3, omega_c=10.0)
    with pytest.raises(ValueError, match="omega_c"):
        ladrc(np.eye(3), 1e3)


def test_pd_transfer_is_eq76_77():
    """Eq. (76)-(77): U = -(Kp + Kv s/(tau_d s + 1)) (Y - R) (feedback part)."""
    Kp = np.diag([4096.0, 3000.0, 2000.0])
    Kv = 89.6
    tau_d = 1e-3
    ctrl = augmented_pd(Kp, Kv, tau_d)
    assert ctrl.feedforward == "computed-torque"
    for w in (0.1, 10.0, 1e3, 1e5):
        s = 1j * w
        G = freqresp(ctrl.A, ctrl.B, ctrl.C, ctrl.D, s)
        want = -(Kp + Kv * np.eye(3) * s / (tau_d * s + 1))
        np.testing.assert_allclose(G[:3, ctrl.input_slice("y")], want, rtol=1e-10)
        np.testing.assert_allclose(G[:3, ctrl.input_slice("r")], -want, rtol=1e-10)


@pytest.mark.parametrize(
    "make",
    [
        lambda: mp_adrc(80.0, 3e4, 5000.0, n=3, anti_windup="clamp"),
        lambda: ladrc(np.eye(3) * 1300.0, 3e4, omega_c=300.0),
        lambda: augmented_pd(4096.0, 89.6, 1e-4, n=3),
    ],
)
def test_zoh_matches_python_control_c2d(make):
    """Differential test: our expm ZOH against control.c2d(..., 'zoh') (scipy).

    (MP-ADRC with the clamp rule: the back-calculation rule folds a gain into Ad, Bd; its own test is
    tests/controllers/test_anti_windup.py.)"""
    ctrl = make()
    Ts = 1e-6
    d = ctrl.discretize(Ts)
    ref = control.c2d(ctrl.ss(), Ts, method="zoh")
    np.testing.assert_allclose(d.Ad, ref.A, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(d.Bd, ref.B, rtol=1e-9, atol=1e-12 * np.abs(ref.B).max())
    for w in (10.0, 1e3, 1e5):
        z = np.exp(1j * w * Ts)
        np.testing.assert_allclose(
            freqresp(d.Ad, d.Bd, d.C, d.D, z),
            freqresp(ref.A, ref.B, ref.C, ref.D, z),
            rtol=1e-7,
            atol=1e-9,
        )


def test_euler_option_and_warning():
    ctrl = mp_adrc(80.0, 3e4, 5000.0, n=3, anti_windup="clamp")
    d = ctrl.discretize(1e-6, method="euler")
    np.testing.assert_allclose(d.Ad, np.eye(18) + 1e-6 * ctrl.A)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ctrl.discretize(1e-6)  # omega0 Ts = 0.03: quiet
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ctrl.discretize(1e-5)  # 0.3 <= 0.5: the exact sampled analysis describes the loop, quiet
    with pytest.warns(SampledESOWarning, match="Ts = 3e-05"):
        ctrl.discretize(3e-5)  # 0.9 > 0.5


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(p=0.0, omega0=3e4, beta0=1.0, n=3), "p must be"),
        (dict(p=80.0, omega0=float("nan"), beta0=1.0, n=3), "omega0 must be"),
        (dict(p=80.0, omega0=3e4, beta0=[1.0, 2.0], n=3), "beta0 has 2 axes but n=3"),
        (dict(p=80.0, omega0=3e4, beta0=np.ones((2, 3))), "beta0"),
        (dict(p=80.0, omega0=3e4, beta0=5000.0), "give n="),
        (dict(p=80.0, omega0=3e4, beta0=[1.0, np.inf, 1.0]), "beta0 must be finite"),
    ],
)
def test_bad_gains_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        mp_adrc(**kwargs)


def test_bad_options_raise():
    with pytest.raises(ValueError, match="form"):
        mp_adrc(80.0, 3e4, 1.0, n=3, form="weird")
    with pytest.raises(ValueError, match="anti_windup"):
        mp_adrc(80.0, 3e4, 1.0, n=3, anti_windup="maybe")
    with pytest.raises(ValueError, match="Ts must be"):
        mp_adrc(80.0, 3e4, 1.0, n=3).discretize(-1.0)
    with pytest.raises(ValueError, match="tau_max"):
        Actuator(tau_max=-1.0)


def test_realization_arrays_are_read_only():
    ctrl = mp_adrc(80.0, 3e4, 5000.0, n=3)
    with pytest.raises(ValueError):
        ctrl.A[0, 0] = 1.0


def test_coarse_sampling_message_is_the_warning_rule():
    ctrl = mp_adrc(80.0, 3e4, 5000.0, n=3)
    assert ctrl.coarse_sampling(1e-6) == ""  # omega0 Ts = 0.03 <= 0.5
    assert ctrl.coarse_sampling(1e-5) == ""  # 0.3 <= 0.5
    msg = ctrl.coarse_sampling(2e-5)
    assert "0.6 > 0.5 (zoh)" in msg and "mpadrc theorem --Ts 2e-05" in msg  # the number and what to do
    assert ctrl.coarse_sampling(2e-5, "euler") == ""  # Euler's limit is 1
    assert "1.2 > 1.0 (euler)" in ctrl.coarse_sampling(4e-5, "euler")
    with pytest.warns(SampledESOWarning) as rec:
        ctrl.discretize(2e-5)
    assert str(rec[0].message) == ctrl.coarse_sampling(2e-5)
    # the edge: the triple ESO pole's eigvals error (~eps^(1/3)) does not make omega0 Ts = 0.5 exactly warn
    assert ctrl.coarse_sampling(0.5 / 3e4) == "" and ctrl.coarse_sampling(0.5001 / 3e4 * 1.001) != ""


def test_a_design_proposed_at_a_rate_does_not_warn_at_that_rate():
    """One rule for ``tune --propose`` and the warning: what the proposal returns for Ts is quiet at Ts."""
    from mpadrc.controllers.realization import LAMBDA_TS_MAX
    from mpadrc.linear import proposal

    assert proposal.LAMBDA_TS_MAX == LAMBDA_TS_MAX
    import mpadrc

    pr = proposal.propose_at_rate(proposal.plant_points(mpadrc.plant("two-link-arm"), [[0.0, 0.0]]), Ts=1e-3)
    ctrl = pr.controller()
    assert float(np.max(np.abs(np.linalg.eigvals(ctrl.A)))) * 1e-3 <= LAMBDA_TS_MAX * (1 + 1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ctrl.discretize(1e-3)


@pytest.mark.parametrize("n", [1, 2, 6])
def test_controllers_infer_n_from_their_gains(n):
    """Every controller takes its axis count from a vector or matrix gain; a scalar needs n=."""
    d = np.linspace(1.0, 2.0, n)
    assert mp_adrc(20.0, 3000.0, d).n == n
    assert mp_adrc(20.0, 3000.0, np.diag(d)).n == n
    assert mp_adrc(20.0, 3000.0, 0.5, n=n).n == n
    np.testing.assert_array_equal(mp_adrc(20.0, 3000.0, 0.5, n=n).D, mp_adrc(20.0, 3000.0, np.full(n, 0.5)).D)
    assert augmented_pd(np.full(n, 40.0), 0.9, 1e-3).n == n
    assert augmented_pd(40.0, np.diag(np.full(n, 0.9)), 1e-3).n == n
    with pytest.raises(ValueError, match="Kp has 2, Kv has 3"):
        augmented_pd([1.0, 2.0], [1.0, 2.0, 3.0], 1e-3)
    with pytest.raises(ValueError, match="give n="):
        augmented_pd(40.0, 0.9, 1e-3)


def test_actuator_is_scalar_or_per_axis_without_default():
    with pytest.raises(TypeError):
        Actuator()  # no default: the paper's 30 N m is given by its scenarios
    np.testing.assert_array_equal(Actuator(2.0).limits(4), [2.0] * 4)
    np.testing.assert_array_equal(Actuator([1.0, 2.0]).saturate(np.array([5.0, -5.0])), [1.0, -2.0])
    with pytest.raises(ValueError, match="tau_max has 2 entries, the plant has 3"):
        Actuator([1.0, 2.0]).limits(3)
    assert Actuator(float("inf")).unlimited
