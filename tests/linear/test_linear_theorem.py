"""Theorem 1's conditions as implemented (signs restored; see mpadrc.linear.theorem)."""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc.linear import theorem1
from mpadrc.linear.eso import c0_from_omega

B = np.diag([1000.0, 2000.0, 4000.0])
A0 = np.array([[0.0, 0.0, -30.0], [0.0, 0.0, 0.0], [-40.0, 0.0, 0.0]])
A1 = np.diag([2.0, 1.0, 0.5])


def test_condition_values_closed_form():
    r = theorem1(B, 80.0, 3e4, 3.0, A1=A1, A0=A0, c0=0.5)
    s = 0.5 * 3.0 * 1000.0  # sigma_m(c0 B beta0) for diagonal B
    got = {c.id: c for c in r.conditions}
    assert got["lambda_lhp"].lhs == 80.0 and got["lambda_lhp"].holds
    assert got["c0Bbeta0_lhp"].lhs == pytest.approx(s)
    assert got["sigma_c0Bbeta0_M1"].lhs == pytest.approx(s)
    assert got["sigma_c0Bbeta0_M1"].rhs == pytest.approx(2.0)
    assert got["sigma_Lambda1c0Bbeta0_M0"].lhs == pytest.approx(160.0 * s)
    assert got["sigma_Lambda1c0Bbeta0_M0"].rhs == pytest.approx(40.0)
    assert got["sigma_c0Bbeta0_Lambda"].ratio == pytest.approx(s / 80.0)
    assert r.holds
    np.testing.assert_allclose(np.sort(r.eigenvalues.real), [1500.0, 3000.0, 6000.0])


def test_much_greater_threshold_is_kappa():
    """sigma_m(c0 B beta0) / p >= kappa: proved 1e-9 above the threshold, refuted 1e-9 below, and at the
    threshold itself (within rounding of it) never refuted."""
    p, kappa = 80.0, 10.0
    beta0 = kappa * p / 1000.0
    at = theorem1(B, p, 3e4, beta0, kappa=kappa).condition("sigma_c0Bbeta0_Lambda")
    assert at.status in ("holds", "inconclusive")
    above = theorem1(B, p, 3e4, beta0 * (1 + 1e-9), kappa=kappa).condition("sigma_c0Bbeta0_Lambda")
    assert above.status == "holds" and above.holds
    lo, hi = above.lhs_bounds
    assert lo <= above.lhs <= hi and (hi - lo) <= 1e-10 * above.lhs  # tight: a few (n + 2) u ||K||_F
    r = theorem1(B, p, 3e4, beta0 * (1 - 1e-9), kappa=kappa)
    assert r.condition("sigma_c0Bbeta0_Lambda").status == "fails"
    assert not r.condition("sigma_c0Bbeta0_Lambda").holds
    assert not r.holds


def test_wrong_sign_fails_the_lhp_condition():
    r = theorem1(-B, 80.0, 3e4, 3.0)
    assert not r.condition("c0Bbeta0_lhp").holds and not r.holds
    assert not r.gershgorin.in_open_rhp


def test_bounds_given_and_M1_reading():
    r = theorem1(B, 80.0, 3e4, 3.0, A1=A1, A0=A0, M0=1e9, M1=5.0, Mb=10.0)
    assert r.condition("sigma_Lambda1c0Bbeta0_M0").rhs == 1e9
    assert not r.condition("sigma_Lambda1c0Bbeta0_M0").holds
    assert r.condition("sigma_c0Bbeta0_M1").rhs == 5.0
    assert r.condition("A2_Mb").holds and r.condition("A2_M1").holds
    assert "not defined" in r.condition("A2_M1").text


def test_c0_default_given_and_from_omega():
    assert theorem1(B, 80.0, 3e4, 1.0).c0 == 1.0
    assert theorem1(B, 80.0, 3e4, 1.0, omega=3e4).c0 == pytest.approx(c0_from_omega(3e4, 3e4))
    assert theorem1(B, 80.0, 3e4, 1.0, c0=0.3).c0 == 0.3
    with pytest.raises(ValueError, match="either c0 or omega"):
        theorem1(B, 80.0, 3e4, 1.0, c0=0.3, omega=1.0)
    with pytest.raises(ValueError, match=r"c0 must be in \(0, 1\]"):
        theorem1(B, 80.0, 3e4, 1.0, c0=2.0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(B=np.ones((2, 3))), "B must be a non-empty square"),
        (dict(B=np.ones((3, 3))), "B must be nonsingular"),
        (dict(B=np.diag([1.0, np.nan, 1.0])), "B must be finite"),
        (dict(beta0=[1.0, 2.0]), "beta0 as a list must have 3"),
        (dict(p=-1.0), "p must be"),
        (dict(omega0=0.0), "omega0 must be"),
        (dict(A0=np.eye(2)), "A0 must be 3x3"),
        (dict(kappa=0.0), "kappa must be"),
    ],
)
def test_bad_input_names_the_argument(kwargs, match):
    args = dict(B=B, beta0=1.0, p=80.0, omega0=3e4)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        theorem1(args.pop("B"), args.pop("p"), args.pop("omega0"), args.pop("beta0"), **args)
