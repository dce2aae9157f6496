"""Gershgorin discs and the diagonal beta0 helper."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mpadrc.linear.discs import diagonal_beta0, gershgorin, gershgorin_c0Bbeta0

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)

#: Entries at every scale: exact zeros, subnormals, tiny normals, ordinary values and huge ones, either sign.
any_scale = st.one_of(
    st.just(0.0),
    st.floats(-1e-300, 1e-300, allow_nan=False, allow_subnormal=True),
    st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False, allow_subnormal=True),
    st.floats(-1e300, 1e300, allow_nan=False, allow_infinity=False),
)

#: Found by Hypothesis on a fresh machine (issue 25): column discs in the open RHP, while eigvals returns the
#: second eigenvalue (about 1.1e-308) as 0.
SUBNORMAL_CASE = np.array([[2.0, 2.22507386e-313], [1.0, 1.11253693e-308]])


def _charpoly(M):
    """Coefficients (leading first) of det(s I - M), M's float entries taken as exact rationals (Berkowitz's
    division-free recursion would do; for n <= 4 the Faddeev-LeVerrier recursion in Fractions is exact)."""
    n = len(M)
    A = [[Fraction(float(x)) for x in row] for row in np.asarray(M)]
    coeffs = [Fraction(1)]
    Mk = [[Fraction(0)] * n for _ in range(n)]
    for k in range(1, n + 1):
        # M_k = A M_{k-1} + c_{k-1} I ; c_k = -tr(A M_k) / k
        Mk = [
            [sum(A[i][m] * Mk[m][j] for m in range(n)) + (coeffs[-1] if i == j else 0) for j in range(n)]
            for i in range(n)
        ]
        AM = [[sum(A[i][m] * Mk[m][j] for m in range(n)) for j in range(n)] for i in range(n)]
        coeffs.append(-sum(AM[i][i] for i in range(n)) / k)
    return coeffs


def _all_roots_in_open_rhp(M, shift=0.0) -> bool:
    """Exact reference: every eigenvalue of ``M - shift I`` in the open RHP, i.e. det(-s I + M - shift I) ...
    Hurwitz: the Hurwitz determinants of q(s) = (-1)^n chi(-s), chi the characteristic polynomial of
    M - shift I, are all positive (Routh-Hurwitz; Gantmacher, *Theory of Matrices* II, Ch. XV), in Fractions."""
    n = len(M)
    Ms = np.asarray(M, dtype=float).tolist()
    c = _charpoly(Ms)  # chi(s) = sum c_k s^(n-k)
    if shift:
        # chi_shift(s) = chi(s + shift), exactly (Taylor shift in Fractions)
        sh = Fraction(float(shift))
        poly = c[:]
        for i in range(n):
            for j in range(1, n - i + 1):
                poly[j] += sh * poly[j - 1]
        c = poly
    q = [ck * (-1) ** (n - k) * (-1) ** n for k, ck in enumerate(c)]  # (-1)^n chi(-s), leading 1
    a = q  # a[0] s^n + a[1] s^(n-1) + ... + a[n]
    H = [[(a[2 * j - i + 1] if 0 <= 2 * j - i + 1 <= n else Fraction(0)) for j in range(n)] for i in range(n)]
    for k in range(1, n + 1):
        if _det([row[:k] for row in H[:k]]) <= 0:
            return False
    return True


def _det(A):
    n = len(A)
    A = [row[:] for row in A]
    det = Fraction(1)
    for i in range(n):
        piv = next((r for r in range(i, n) if A[r][i] != 0), None)
        if piv is None:
            return Fraction(0)
        if piv != i:
            A[i], A[piv] = A[piv], A[i]
            det = -det
        det *= A[i][i]
        for r in range(i + 1, n):
            f = A[r][i] / A[i][i]
            for cc in range(i, n):
                A[r][cc] -= f * A[i][cc]
    return det


def test_exact_reference_on_closed_forms():
    assert _all_roots_in_open_rhp([[2.0, 0.0], [0.0, 3.0]])
    assert not _all_roots_in_open_rhp([[2.0, 0.0], [0.0, 0.0]])  # an eigenvalue on the axis
    assert _all_roots_in_open_rhp([[1.0, -5.0], [5.0, 1.0]])  # 1 +- 5j
    assert not _all_roots_in_open_rhp([[1.0, 2.0], [3.0, 1.0]])  # 1 +- sqrt(6)
    assert _all_roots_in_open_rhp([[3.0, 1.0], [0.0, 3.0]], shift=2.999)  # Jordan block at 3
    assert not _all_roots_in_open_rhp([[3.0, 1.0], [0.0, 3.0]], shift=3.0)
    assert _all_roots_in_open_rhp(SUBNORMAL_CASE)


@settings(max_examples=150, deadline=None)
@example(M=SUBNORMAL_CASE)
@given(M=st.integers(1, 6).flatmap(lambda n: arrays(float, (n, n), elements=finite)))
def test_discs_contain_every_eigenvalue(M):
    """Gershgorin circle theorem, both families; the disc verdict and the eigenvalue verdict never disagree."""
    g = gershgorin(M)
    for lam in g.eigenvalues:
        assert g.contains(lam, "rows", rtol=1e-9)
        assert g.contains(lam, "columns", rtol=1e-9)
    d = g.rhp_decision
    if g.in_open_rhp:
        assert d.holds and g.eigenvalues_in_open_rhp
    if d.fails:
        assert not g.in_open_rhp


@settings(max_examples=200, deadline=None)
@example(M=SUBNORMAL_CASE)
@example(M=np.array([[0.0, 0.0], [0.0, 5e-324]]))
@example(M=np.array([[1e300, -1e300], [1e-300, 5e-324]]))
@given(M=st.integers(1, 4).flatmap(lambda n: arrays(float, (n, n), elements=any_scale)))
def test_rhp_decision_at_every_scale_against_mpmath(M):
    """At every scale (subnormals, exact zeros, 1e300), a proved verdict agrees with the eigenvalues computed in
    60-digit arithmetic: holds => every Re lambda > 0; fails => some Re lambda <= 0."""
    g = gershgorin(M)
    d = g.rhp_decision
    if d.inconclusive:
        assert d.reason
        return
    if d.holds:
        assert _all_roots_in_open_rhp(M), M.tolist()
        assert d.margin is not None and d.margin > 0
        # the margin is a lower bound of min Re lambda: M - m I still has its spectrum in the open RHP
        m = d.margin * (1 - 1e-9)
        if m > 0 and abs(m) > 1e-290 and np.max(np.abs(M)) < 1e150:
            assert _all_roots_in_open_rhp(M, shift=m), (M.tolist(), d.margin)
    else:
        assert not _all_roots_in_open_rhp(M), M.tolist()
        assert "eigenvalue" in d.witness


def test_rhp_decision_subnormal_case():
    """The issue-25 matrix: the discs prove both eigenvalues in the RHP although eigvals returns 0 for one."""
    g = gershgorin(SUBNORMAL_CASE)
    assert g.cols_in_open_rhp and not g.rows_in_open_rhp
    assert g.rhp_decision.holds and g.eigenvalues_in_open_rhp
    assert g.eigenvalues.real.min() == 0.0  # what floating point says; the exact reference says > 0
    assert _all_roots_in_open_rhp(SUBNORMAL_CASE)


def test_rhp_decision_refutes_with_an_isolated_disc_and_leaves_the_rest_open():
    fails = gershgorin([[-1.0, 0.1], [0.2, 3.0]]).rhp_decision
    assert fails.fails and fails.witness["eigenvalue"].real < 0
    open_ = gershgorin([[1.0, 2.0], [3.0, 1.0]]).rhp_decision  # eigenvalues 1 +- sqrt(6): discs straddle
    assert open_.inconclusive and "straddle" in open_.reason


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
