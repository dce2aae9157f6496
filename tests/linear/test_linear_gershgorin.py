"""Gershgorin discs and the diagonal beta0 helper."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mpadrc.linear import diagonal_beta0, gershgorin, gershgorin_c0Bbeta0

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=150, deadline=None)
@given(M=st.integers(1, 6).flatmap(lambda n: arrays(float, (n, n), elements=finite)))
def test_discs_contain_every_eigenvalue(M):
    """Gershgorin circle theorem, both families."""
    g = gershgorin(M)
    for lam in g.eigenvalues:
        assert g.contains(lam, "rows", rtol=1e-9)
        assert g.contains(lam, "columns", rtol=1e-9)
    if g.in_open_rhp:
        assert g.eigenvalues_in_open_rhp


def test_disc_values_closed_form():
    M = np.array([[5.0, -1.0, 2.0], [0.5, -4.0, 0.0], [1.0, 1.0, 3.0]])
    g = gershgorin(M)
    np.testing.assert_allclose(g.row_centers.real, [5.0, -4.0, 3.0])
    np.testing.assert_allclose(g.row_radii, [3.0, 0.5, 2.0])
    np.testing.assert_allclose(g.col_radii, [1.5, 2.0, 2.0])
    assert g.row_margin == pytest.approx(-4.5)
    assert not g.in_open_rhp


def dominant(rng, n, signs):
    B = rng.normal(0.0, 1.0, (n, n))
    np.fill_diagonal(B, 0.0)
    d = np.abs(B).sum(axis=0) + np.abs(B).sum(axis=1) + rng.uniform(0.5, 2.0, n)
    return B + np.diag(signs * d) * 1e3 / d.max()


@pytest.mark.parametrize("family", ["rows", "columns"])
@pytest.mark.parametrize("seed", range(5))
def test_beta0_helper_passes_its_own_check(family, seed):
    rng = np.random.default_rng(seed)
    n = 3 + seed % 3
    signs = rng.choice([-1.0, 1.0], n)
    B = dominant(rng, n, signs)
    margin, c0 = 1e4, 0.9
    res = diagonal_beta0(B, margin=margin, c0=c0, family=family)
    assert res.feasible, res.reason
    beta0 = res.beta0
    assert np.count_nonzero(beta0 - np.diag(np.diag(beta0))) == 0
    np.testing.assert_array_equal(np.sign(np.diag(beta0)), signs)  # Assumption 3 signs
    g = gershgorin_c0Bbeta0(B, beta0, c0=c0)
    got = g.row_margin if family == "rows" else g.col_margin
    assert got >= margin * (1 - 1e-9)
    assert res.achieved_margin == pytest.approx(got)
    assert g.eigenvalues_in_open_rhp


def test_row_lp_uses_generalized_dominance():
    """Not row-dominant as given, but D-scaling makes it so: the LP finds it; columns cannot."""
    B = np.array([[1.0, 3.0], [0.1, 1.0]])  # row 0 not dominant; comparison matrix det = 1 - 0.3 > 0
    rows = diagonal_beta0(B, margin=1.0, family="rows")
    assert rows.feasible
    assert gershgorin(B @ rows.beta0).row_margin >= 1.0 - 1e-9
    cols = diagonal_beta0(B, margin=1.0, family="columns")
    assert not cols.feasible and "column(s) [1]" in cols.reason


def test_infeasible_cases_say_why():
    B = np.array([[1.0, 2.0], [2.0, 1.0]])  # comparison matrix singular-indefinite
    r = diagonal_beta0(B, margin=1.0, family="rows")
    assert not r.feasible and r.beta0 is None and "generalized" in r.reason
    z = diagonal_beta0(np.array([[0.0, 1.0], [1.0, 1.0]]), margin=1.0)
    assert not z.feasible and "zero diagonal" in z.reason


def test_beta0_helper_validates():
    with pytest.raises(ValueError, match="margin"):
        diagonal_beta0(np.eye(2), margin=-1.0)
    with pytest.raises(ValueError, match="family"):
        diagonal_beta0(np.eye(2), margin=1.0, family="diag")
    with pytest.raises(ValueError, match="B must be nonsingular"):
        diagonal_beta0(np.ones((2, 2)), margin=1.0)
