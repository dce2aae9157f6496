"""P(s) of Eq. (54) and its approximations (55)-(57): roots by block companion."""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc.linear import closed_loop_polynomials
from mpadrc.linear.polynomial import matrix_polynomial

B = np.array([[1300.0, 60.0, -20.0], [40.0, 1500.0, 30.0], [-10.0, 25.0, 2000.0]])
A1 = np.array([[3.0, 0.5, 0.0], [0.1, 2.0, 0.0], [0.0, 0.3, 1.0]])
A0 = np.array([[0.0, 5.0, -50.0], [1.0, 10.0, 0.0], [-52.0, 0.0, 3.0]])


def test_roots_make_P_singular():
    """Each root is an exact root of a nearby polynomial: sigma_min(P(lambda)) small relative to
    sum |lambda|^k ||P_k|| (the backward error; P(lambda) itself suffers cancellation)."""
    polys = closed_loop_polynomials(B, 80.0, 3e4, 5000.0, A1=A1, A0=A0, c0=0.9)
    for m in polys.values():
        assert m.roots.size == m.degree * 3
        assert np.max(m.backward_error) < 1e-11, m.form
        lam = m.roots[np.argmax(np.abs(m.roots))]
        denom = sum(abs(lam) ** k * np.linalg.norm(P, 2) for k, P in enumerate(m.coefficients))
        assert np.linalg.svd(m(lam), compute_uv=False)[-1] / denom < 1e-11


def test_eq57_roots_are_eig_and_minus_p():
    c0, beta0, p = 0.8, np.diag([2.0, 3.0, 1.0]), 80.0
    m = matrix_polynomial(B, p, None, beta0, form="eq57", c0=c0)
    want = np.concatenate([np.linalg.eigvals(-c0 * B @ beta0), [-p] * 6])
    np.testing.assert_allclose(np.sort_complex(m.roots), np.sort_complex(want), rtol=1e-6, atol=1e-3)


def test_eq55_equals_eq56_and_eq54_with_zero_A_equals_eq55():
    a = matrix_polynomial(B, 80.0, None, 7.0, form="eq55", c0=0.9)
    b = matrix_polynomial(B, 80.0, None, 7.0, form="eq56", c0=0.9)
    c = matrix_polynomial(B, 80.0, None, 7.0, form="eq54", c0=0.9)
    for P, Q, R in zip(a.coefficients, b.coefficients, c.coefficients, strict=True):
        np.testing.assert_array_equal(P, Q)
        np.testing.assert_array_equal(P, R)


def test_eq54_is_plant_times_s_plus_c0_law():
    """Eq. (54) at any s equals (s^3 + A1 s^2 + A0 s) + c0 B beta0 (s+p)^2 (the derivation)."""
    c0, p, beta0 = 0.7, 80.0, np.diag([2.0, 3.0, 1.0])
    m = matrix_polynomial(B, p, None, beta0, form="eq54", A1=A1, A0=A0, c0=c0)
    for s in (1.0, 3j, -5 + 40j):
        want = s**3 * np.eye(3) + A1 * s**2 + A0 * s + c0 * B @ beta0 * (s + p) ** 2
        np.testing.assert_allclose(m(s), want, rtol=1e-13)


def test_exact_polynomial_is_H_times_law():
    """(s+w0)^3 (s^3 I + A1 s^2 + A0 s) + w0^3 B beta0 (s+p)^2."""
    w0, p, beta0 = 3e4, 80.0, 5.0
    m = matrix_polynomial(B, p, w0, beta0, form="exact", A1=A1, A0=A0)
    for s in (1.0, 3e4j, -2e3 + 1e5j):
        want = (s + w0) ** 3 * (s**3 * np.eye(3) + A1 * s**2 + A0 * s) + w0**3 * beta0 * B * (s + p) ** 2
        np.testing.assert_allclose(m(s), want, rtol=1e-12)


def test_bad_form_and_missing_omega0():
    with pytest.raises(ValueError, match="form"):
        matrix_polynomial(B, 80.0, None, 1.0, form="eq99")
    with pytest.raises(ValueError, match="omega0"):
        matrix_polynomial(B, 80.0, None, 1.0, form="exact")
    with pytest.raises(ValueError, match="p must"):
        matrix_polynomial(B, 0.0, None, 1.0, form="eq54")
