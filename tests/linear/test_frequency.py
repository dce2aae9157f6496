"""Frequency maps of the exact loop (mpadrc.linear.frequency): state space vs polynomial vs multiprecision."""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc.controllers import augmented_pd, ladrc, mp_adrc
from mpadrc.linear import loop_frequency_response, paper_error_maps, sampled_frequency_response
from mpadrc.linear.frequency import loop_state_space, transfer_matrices_mp
from mpadrc.linear.loop import transfer_matrices

# wing_plant: the Sim 1 wing held at (0.1, 0.2, 0.05) rad and its plant matrices (tests/conftest.py)


def test_state_space_equals_exact_polynomial_eq58(wing_plant):
    lin, P = wing_plant
    b0 = 300.0 / np.diag(lin.B)
    om = np.geomspace(1.0, 1e6, 200)
    fr = loop_frequency_response(P, mp_adrc(80.0, 3e4, b0), omega=om)
    pe = paper_error_maps(lin.B, 80.0, 3e4, b0, omega=om, A1=lin.A1, A0=lin.A0)
    for ch, form in (("error_from_reference", pe.reference), ("error_from_disturbance", pe.disturbance)):
        a, b = fr[ch].response, form["exact"].response
        assert np.max(np.abs(a - b)) <= 1e-8 * np.max(np.abs(b))


def test_batched_solves_equal_multiprecision(wing_plant):
    lin, P = wing_plant
    rng = np.random.default_rng(11)
    om = 10.0 ** rng.uniform(0, 6, 3)
    for ctrl in (mp_adrc(80.0, 3e4, 300.0 / np.diag(lin.B)), augmented_pd(4096.0, 89.6, 1e-4, n=3)):
        ls = loop_state_space(P, ctrl)
        H = transfer_matrices(ls.A, ls.B, ls.C, ls.D, om)
        Hm = transfer_matrices_mp(ls.A, ls.B, ls.C, ls.D, om, dps=40)
        assert np.max(np.abs(H - Hm)) <= 1e-9 * np.max(np.abs(Hm))


def test_paper_approximation_forms_closed_form():
    # n = 1, A1 = A0 = 0: Eq. (60) is -s/(s + K); Eq. (54) with A = 0 is Eq. (56), -s^3/(s^3 + K (s+p)^2)
    B, b0, p, w0 = 1000.0, 0.3, 80.0, 3e4
    om = np.array([1.0, 50.0, 2e3])
    pe = paper_error_maps([[B]], p, w0, b0, omega=om)
    s = 1j * om
    K = B * b0
    assert np.allclose(pe.reference["eq60"].response[:, 0, 0], -s / (s + K), rtol=1e-12)
    assert np.allclose(pe.reference["eq54"].response[:, 0, 0], -(s**3) / (s**3 + K * (s + p) ** 2), rtol=1e-9)
    assert np.allclose(pe.disturbance["eq60"].response[:, 0, 0], s / ((s + K) * (s + p) ** 2), rtol=1e-12)
    # far below omega0, H(s) ~ c0 = 1: the exact map is Eq. (54)'s; Eq. (60) is not (K = 300 is not >> p = 80)
    ex = pe.reference["exact"].response[:, 0, 0]
    assert abs(ex[0] / pe.reference["eq54"].response[0, 0, 0] - 1) < 1e-3
    assert abs(ex[0] / pe.reference["eq60"].response[0, 0, 0] - 1) > 0.5


def test_integral_action_and_noise_ordering(wing_plant):
    lin, P = wing_plant
    om = np.geomspace(0.1, 1e6, 300)
    fr = loop_frequency_response(P, mp_adrc(80.0, 3e4, 300.0 / np.diag(lin.B)), omega=om)
    # integral action: error from a constant reference and from a constant disturbance vanish (slope +1)
    e0 = fr["error_from_reference"].sigma[:2, 0]
    assert e0[0] < 1e-2 and e0[1] / e0[0] == pytest.approx(om[1] / om[0], rel=0.05)
    assert fr["error_from_disturbance"].sigma[0, 0] < 1e-6
    peaks = {
        tau: loop_frequency_response(P, augmented_pd(4096.0, 89.6, tau, n=3), omega=om)["torque_from_noise"].peak
        for tau in (1e-4, 1e-3, 1e-2)
    }
    assert peaks[1e-4] > peaks[1e-3] > peaks[1e-2] > fr["torque_from_noise"].peak
    ad = loop_frequency_response(P, ladrc(lin.B, 3e4, omega_c=60.0), omega=om)
    assert ad.stable and ad["torque_from_noise"].peak > fr["torque_from_noise"].peak


def test_sampled_response_tends_to_continuous(wing_plant):
    lin, P = wing_plant
    c = mp_adrc(80.0, 3e4, 300.0 / np.diag(lin.B))
    om = np.array([5.0, 50.0, 500.0])
    cont = loop_frequency_response(P, c, omega=om)["error_from_reference"].response
    errs = []
    for Ts in (4e-6, 1e-6):
        s = sampled_frequency_response(P, c, Ts=Ts, omega=om)["error_from_reference"].response
        errs.append(np.max(np.abs(s - cont)) / np.max(np.abs(cont)))
    assert errs[1] < errs[0] < 0.05
    with pytest.raises(ValueError, match="Nyquist"):
        sampled_frequency_response(P, c, Ts=1e-3, omega=[1e4])
