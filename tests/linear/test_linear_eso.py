"""ESO transfers and c0 against their closed forms (paper Eq. 44-49)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mpadrc.linear import eso_frequency_response
from mpadrc.linear.eso import DEFAULT_C0, c0_from_omega, eso_error_ss, eso_estimation_ss
from mpadrc.linear.loop import transfer_matrices
from mpadrc.linear.polynomial import polynomial_roots


@pytest.mark.parametrize("w0", [10.0, 3e4, 1e6])
def test_H_poles_dc_gain_and_closed_form(w0):
    """Eq. (48): H(s) = w0^3/(s+w0)^3: poles at -w0, H(0) = 1."""
    H = eso_estimation_ss(w0)
    np.testing.assert_allclose(np.linalg.eigvals(H.A), -w0, rtol=1e-14)
    assert abs(complex(H(0)) - 1.0) < 1e-14
    for w in (0.0, 0.1 * w0, w0, 30 * w0):
        s = 1j * w
        got = transfer_matrices(H.A, H.B, H.C, H.D, [w])[0, 0, 0]
        assert got == pytest.approx(w0**3 / (s + w0) ** 3, rel=1e-12, abs=1e-15)


def test_error_transfer_is_eq47():
    """Eq. (47): E_Omega/Omega = (s^3 + 3 w0 s^2 + 3 w0^2 s)/(s + w0)^3 = 1 - H."""
    w0 = 3e4
    E = eso_error_ss(w0)
    for w in (1.0, 1e3, 3e4, 1e6):
        s = 1j * w
        want = (s**3 + 3 * w0 * s**2 + 3 * w0**2 * s) / (s + w0) ** 3
        got = transfer_matrices(E.A, E.B, E.C, E.D, [w])[0, 0, 0]
        assert got == pytest.approx(want, rel=1e-10)
    assert abs(complex(E(0))) < 1e-14


def test_triple_eso_root_by_companion_to_triple_root_accuracy():
    """(s + w0)^3 = 0 from the companion linearization: each root within ~eps^(1/3) w0 (a triple
    root amplifies a perturbation eps to eps^(1/3)), their mean within ~eps w0."""
    w0 = 3e4
    roots, berr, _ = polynomial_roots([np.array([[w0**3]]), np.array([[3 * w0**2]]), np.array([[3 * w0]]), np.eye(1)])
    eps = np.finfo(float).eps
    assert np.max(np.abs(roots + w0)) < 10 * eps ** (1 / 3) * w0
    assert abs(np.mean(roots) + w0) < 100 * eps * w0
    assert np.max(berr) < 1e-14


@settings(max_examples=50, deadline=None)
@given(w=st.floats(0.0, 1e7), w0=st.floats(1.0, 1e6))
def test_c0_formula(w, w0):
    """Eq. (49): c0 = |H(j w)| = (1 + (w/w0)^2)^(-3/2), in (0, 1]."""
    c = c0_from_omega(w, w0)
    assert c == pytest.approx(abs(w0**3 / (1j * w + w0) ** 3), rel=1e-12)
    assert 0.0 < c <= 1.0


def test_frequency_response_result_and_default_c0():
    r = eso_frequency_response(3e4, np.array([0.0, 3e4]))
    np.testing.assert_allclose(r.c0, [1.0, 2**-1.5], rtol=1e-12)
    np.testing.assert_allclose(r.H + r.E, 1.0, rtol=1e-14)
    assert DEFAULT_C0 == 1.0


@pytest.mark.parametrize(
    "args, match", [((-1.0, 3e4), "omega must"), ((1.0, 0.0), "omega0 must"), ((float("nan"), 3e4), "omega must")]
)
def test_c0_rejects_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        c0_from_omega(*args)
