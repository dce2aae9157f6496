"""The exact closed loop: a SISO loop derived by hand, two assemblies, scaled vs unscaled.

SISO derivation (B = b, A1 = A0 = 0).  The realization satisfies
U = -H(s) beta0 (s+p)^2/s (Y - R) with H = w0^3/(s+w0)^3 (tests/sim/test_controllers.py), and the
plant is s^2 Y = b U.  So with k = b beta0,

    s^3 (s + w0)^3 + k w0^3 (s + p)^2 = 0,

plus the 2 filter modes at -p that Eq. (53) cancels (hidden).  With sigma = s/w0, kappa = k/w0,
pi = p/w0 the polynomial is sigma^6 + 3 sigma^5 + 3 sigma^4 + sigma^3 + kappa sigma^2 + 2 pi kappa
sigma + pi^2 kappa, all coefficients positive for kappa > 0.  Lienard-Chipart: stable iff
Delta_3 > 0 and Delta_5 > 0 (Hurwitz determinants, computed with sympy):

    Delta_3 = 8 - kappa (9 - 6 pi)
    Delta_5 = -kappa pi Q(kappa),  Q = 2 (3 - 2 pi)^2 kappa^2 + (27 pi^3 - 90 pi^2 + 87 pi - 16) kappa + 8 pi

so stable iff Q(kappa) < 0 (between its two roots) and kappa < 8/(9 - 6 pi).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mpadrc.controllers import augmented_pd, ladrc, mp_adrc
from mpadrc.linear import as_linearization, closed_loop
from mpadrc.linear.loop import closed_loop_interconnect, transfer_matrices
from mpadrc.linear.polynomial import matrix_polynomial
from mpadrc.plants.protocol import Linearization

P_, W0 = 80.0, 3e4


def siso_roots(k: float, p: float, w0: float) -> np.ndarray:
    pi, kap = p / w0, k / w0
    return np.roots([1, 3, 3, 1, kap, 2 * pi * kap, pi * pi * kap]) * w0


def match(a: np.ndarray, b: np.ndarray, tol: float) -> None:
    """Every element of a has a distinct partner in b within tol (greedy)."""
    b = list(b)
    for z in a:
        j = int(np.argmin([abs(z - w) for w in b]))
        assert abs(z - b[j]) <= tol, (z, b[j])
        b.pop(j)


@pytest.mark.parametrize("k", [1.0, 300.0, 2e4, 7e6])
def test_siso_poles_are_roots_of_hand_polynomial(k):
    b = 1400.0
    loop = closed_loop(as_linearization([[b]]), mp_adrc(P_, W0, k / b, n=1))
    assert loop.n_states == 8
    want = siso_roots(k, P_, W0)
    # six roots of the hand polynomial, to relative 1e-7 of their size ...
    got = loop.poles
    b_list = list(got)
    for z in want:
        j = int(np.argmin(np.abs(np.array(b_list) - z)))
        assert abs(b_list[j] - z) <= 1e-7 * max(abs(z), P_)
        b_list.pop(j)
    # ... and the two hidden filter modes at -p (a double root: accuracy ~ sqrt(eps))
    np.testing.assert_allclose(np.array(b_list), -P_, atol=1e-3 * P_)
    assert loop.eig.residual < 1e-12


def test_mimo_exact_poles_are_exact_polynomial_roots_plus_filter_modes():
    """8n poles = 6n roots of (s+w0)^3 (s^3 + A1 s^2 + A0 s) + w0^3 B beta0 (s+p)^2, and 2n at -p."""
    B = np.array([[1300.0, 60.0, -20.0], [40.0, 1500.0, 30.0], [-10.0, 25.0, 2000.0]])
    A1 = np.array([[3.0, 0.5, 0.0], [0.1, 2.0, 0.0], [0.0, 0.3, 1.0]])
    A0 = np.array([[0.0, 5.0, -50.0], [1.0, 10.0, 0.0], [-52.0, 0.0, 3.0]])
    beta0 = np.diag([8.0, 7.0, 5.0])
    loop = closed_loop(as_linearization(B, A1=A1, A0=A0), mp_adrc(P_, W0, beta0))
    assert loop.n_states == 24
    poly = matrix_polynomial(B, P_, W0, beta0, form="exact", A1=A1, A0=A0)
    rest = list(loop.poles)
    for z in poly.roots:
        j = int(np.argmin(np.abs(np.array(rest) - z)))
        assert abs(rest[j] - z) <= 1e-6 * max(abs(z), P_)
        rest.pop(j)
    np.testing.assert_allclose(np.array(rest), -P_, atol=1e-2 * P_)
    assert np.max(poly.backward_error) < 1e-12


CONTROLLERS = {
    "mp-adrc": lambda: mp_adrc(P_, W0, np.diag([8.0, 7.0, 5.0])),
    "ladrc": lambda: ladrc(np.diag([1200.0, 1400.0, 1900.0]), 3e3, omega_c=200.0),
    "pd": lambda: augmented_pd(4096.0, 89.6, 1e-3, n=3),
}
PLANT = dict(
    B=np.array([[1300.0, 60.0, -20.0], [40.0, 1500.0, 30.0], [-10.0, 25.0, 2000.0]]),
    A1=np.array([[3.0, 0.5, 0.0], [0.1, 2.0, 0.0], [0.0, 0.3, 1.0]]),
    A0=np.array([[0.0, 5.0, -50.0], [1.0, 10.0, 0.0], [-52.0, 0.0, 3.0]]),
)


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_interconnect_and_direct_assembly_agree(name):
    plant = Linearization.from_matrices(**PLANT)
    ctrl = CONTROLLERS[name]()
    direct = closed_loop(plant, ctrl)
    ic = closed_loop_interconnect(plant, ctrl)
    assert list(ic.input_labels) == list(direct.input_names)
    assert list(ic.output_labels) == list(direct.output_names)
    scale = np.max(np.abs(direct.poles))
    match(np.linalg.eigvals(ic.A), direct.poles, 1e-6 * scale)
    w = np.array([0.5, 30.0, 500.0, 2e4, 3e5])
    a = direct.transfer_matrices(w)
    b = transfer_matrices(ic.A, ic.B, ic.C, ic.D, w)
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12 * np.abs(a).max())


def test_scaled_and_unscaled_controller_give_the_same_loop():
    plant = Linearization.from_matrices(**PLANT)
    ctrl = mp_adrc(P_, W0, np.diag([8.0, 7.0, 5.0]))
    phys = ctrl.ss(physical=True)
    raw = dataclasses.replace(
        ctrl, A=np.array(phys.A), B=np.array(phys.B), C=np.array(phys.C), state_scale=np.ones(ctrl.n_states)
    )
    a, b = closed_loop(plant, ctrl), closed_loop(plant, raw)
    w = np.array([1.0, 80.0, 1e3, 3e4, 1e6])
    Fa, Fb = a.transfer_matrices(w), b.transfer_matrices(w)
    np.testing.assert_allclose(Fa, Fb, rtol=1e-7, atol=1e-9 * np.abs(Fa).max())
    match(b.poles, a.poles, 1e-5 * np.max(np.abs(a.poles)))
    # the scaled loop is better conditioned
    assert np.linalg.cond(a.A - np.eye(a.n_states)) < np.linalg.cond(b.A - np.eye(b.n_states))


def test_closed_loop_rejects_mismatched_controller():
    with pytest.raises(ValueError, match="axes"):
        closed_loop(as_linearization(np.eye(2)), mp_adrc(P_, W0, 1.0, n=3))
    with pytest.raises(ValueError, match="A1 must be 2x2"):
        as_linearization(np.eye(2), A1=np.eye(3))
    with pytest.raises(ValueError, match="nonsingular"):
        as_linearization(np.zeros((3, 3)))
