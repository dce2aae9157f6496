"""The stability region K(p, omega0): the factorization derived from the realization (sympy), the
D-decomposition membership against the exact loop's poles, the closed-form real section and its
p << omega0 limit, and the sampled region against the sampled loop's eigenvalues."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from mpadrc.controllers import mp_adrc
from mpadrc.linear import as_linearization, closed_loop, sampled_loop
from mpadrc.linear.loop import closed_controller
from mpadrc.linear.region import (
    stability_region,
    upper_edge_limit,
    upper_edge_series,
)


def _rational(M) -> sp.Matrix:
    return sp.Matrix(np.asarray(M)).applyfunc(lambda v: sp.nsimplify(float(v), rational=True, tolerance=1e-12))


def _symbolic_loop(Bmat: sp.Matrix, p: int, w0: int) -> sp.Matrix:
    """The 8n-state loop of the realization (A1 = A0 = 0, beta0 = I) with a symbolic/rational B."""
    n = Bmat.shape[0]
    Ac, Bc, Cc, Dc = closed_controller(mp_adrc(float(p), float(w0), 1.0, n=n))
    assert np.all(Dc[:n, :n] == 0)  # no feed-through from y to u
    Ac, Bcy, Cu = _rational(Ac), _rational(Bc[:, :n]), _rational(Cc[:n])
    I, Z = sp.eye(n), sp.zeros(n)
    Ap = sp.BlockMatrix([[Z, I], [Z, Z]]).as_explicit()
    Bp = sp.BlockMatrix([[Z], [Bmat]]).as_explicit()
    Cp = sp.BlockMatrix([[I, Z]]).as_explicit()
    return sp.BlockMatrix([[Ap, Bp * Cu], [Bcy * Cp, Ac]]).as_explicit()


def _chi(s, lam, p, w0):
    return s**3 * (s + w0) ** 3 + lam * w0**3 * (s + p) ** 2


def test_siso_polynomial_derived_from_the_realization():
    s, lam = sp.symbols("s lambda")
    p, w0 = 2, 3
    A = _symbolic_loop(sp.Matrix([[lam]]), p, w0)
    cp = sp.expand((s * sp.eye(8) - A).det(method="berkowitz"))
    assert sp.expand(cp - (s + p) ** 2 * _chi(s, lam, p, w0)) == 0


@pytest.mark.parametrize("case", ["jordan", "non-normal"])
def test_mimo_polynomial_factors_over_the_eigenvalues(case):
    """det(sI - A_loop) = (s+p)^(2n) prod_i chi(s, lambda_i), also for a defective (Jordan) B beta0."""
    s = sp.symbols("s")
    p, w0 = 2, 3
    if case == "jordan":
        B = sp.Matrix([[5, 1], [0, 5]])  # one eigenvalue 5, one Jordan block: not diagonalizable
        lams = [5, 5]
    else:
        T = sp.Matrix([[1, 2], [1, 3]])  # non-orthogonal (unimodular) similarity of diag(4, 9)
        B = T * sp.diag(4, 9) * T.inv()
        lams = [4, 9]
    assert case != "jordan" or not B.is_diagonalizable()
    A = _symbolic_loop(B, p, w0)
    from sympy.polys.matrices import DomainMatrix

    coeffs = DomainMatrix.from_Matrix(A).convert_to(sp.QQ).charpoly()  # exact rational arithmetic
    cp = sum(sp.Rational(int(c.numerator), int(c.denominator)) * s ** (16 - k) for k, c in enumerate(coeffs))
    expected = (s + p) ** 4 * sp.prod([_chi(s, lam, p, w0) for lam in lams])
    assert sp.expand(cp - expected) == 0


def test_schur_triangularization_of_the_matrix_polynomial():
    """Q^H P(s) Q is upper triangular with chi(s, t_ii) on its diagonal (numeric, complex Schur form)."""
    rng = np.random.default_rng(4)
    K = rng.normal(size=(3, 3)) * 1e3 + np.array([[0, 1e3, 0], [0, 0, 1e3], [0, 0, 0]])
    T, Q = __import__("scipy").linalg.schur(K, output="complex")
    p, w0 = 80.0, 3e4
    for s in (1j * 1e3, 2e3 + 5e4j, -1e4 + 3e2j):
        P = s**3 * (s + w0) ** 3 * np.eye(3) + w0**3 * (s + p) ** 2 * K
        Pt = Q.conj().T @ P @ Q
        assert np.allclose(np.tril(Pt, -1), 0, atol=1e-9 * np.abs(Pt).max())
        assert np.allclose(np.diag(Pt), [_chi(s, t, p, w0) for t in np.diag(T)], rtol=1e-9)


def test_real_window_equals_the_existing_window():
    K = stability_region(80.0, 3e4)
    ((lo, hi),) = K.real_window()
    from mpadrc.linear.tuning import siso_window

    assert lo == pytest.approx(40.6, abs=0.05) and hi == pytest.approx(2.63e4, rel=2e-3)
    lo2, hi2 = siso_window(80.0, 3e4)  # the closed form of the one-axis window
    assert lo == pytest.approx(lo2, rel=1e-9) and hi == pytest.approx(hi2, rel=1e-9)
    # and against the bisected window of the exact loop (linear/window.py)
    from mpadrc.linear import stability_window

    w = stability_window([[1.0]], 80.0, 3e4, scan=(1.0, 1e6))
    ((a, b),) = w.intervals
    assert a == pytest.approx(lo, rel=1e-6) and b == pytest.approx(hi, rel=1e-6)


def test_upper_edge_constant_and_its_series():
    """The 8/9 limit and the first-order term, derived here with sympy from the Lienard-Chipart quadratic."""
    k, pi = sp.symbols("kappa pi", positive=True)
    Q = 2 * (3 - 2 * pi) ** 2 * k**2 + (27 * pi**3 - 90 * pi**2 + 87 * pi - 16) * k + 8 * pi
    upper = max(sp.solve(Q, k), key=lambda r: float(r.subs(pi, sp.Rational(1, 1000))))
    ser = sp.series(upper, pi, 0, 2).removeO()
    assert sp.simplify(ser - (sp.Rational(8, 9) - sp.Rational(112, 27) * pi)) == 0
    assert upper_edge_limit() == pytest.approx(8 / 9)
    # the quartic at p = 0: sigma (sigma+1)^3 + kappa, Hurwitz iff kappa < 8/9 (Routh)
    for kap, ok in ((0.88, True), (0.89, False)):
        r = np.roots([1, 3, 3, 1, kap])
        assert bool(np.all(r.real < 0)) is ok
    # the region reproduces: 0.8778 omega0 at Table 2's p/omega0, -> 8/9 as p/omega0 -> 0
    hi = stability_region(80.0, 3e4).real_window()[0][1] / 3e4
    assert hi == pytest.approx(0.8778, abs=5e-5)
    assert hi == pytest.approx(upper_edge_series(80 / 3e4), abs=2e-4)
    hi_small = stability_region(1.0, 1e5).real_window()[0][1] / 1e5
    assert hi_small == pytest.approx(8 / 9, abs=1e-4)
    # the lower edge ~ p/2
    lo = stability_region(1.0, 1e5).real_window()[0][0]
    assert lo == pytest.approx(0.5, rel=1e-3)


def test_membership_against_the_exact_loop_poles():
    """A real 2x2 B with eigenvalues a +- jb: the MIMO loop is stable iff a + jb is in K."""
    rng = np.random.default_rng(7)
    p, w0 = 80.0, 3e4
    K = stability_region(p, w0)
    ctrl = mp_adrc(p, w0, 1.0, n=2)
    checked = 0
    for _ in range(60):
        r = 10 ** rng.uniform(0.5, 5.5)
        th = rng.uniform(-math.pi, math.pi)
        a, b = r * math.cos(th), abs(r * math.sin(th))
        T = rng.normal(size=(2, 2)) + 2 * np.eye(2)
        B = T @ np.array([[a, b], [-b, a]]) @ np.linalg.inv(T)
        m = K.membership(a + 1j * b)
        loop = closed_loop(as_linearization(B), ctrl)
        if m.undecided[0] or abs(loop.max_real_part) < 1e-6 * w0:
            continue
        assert bool(m.inside[0]) == loop.stable, (a, b, loop.max_real_part, m.margin[0])
        checked += 1
    assert checked >= 50


def test_table2_is_outside_and_the_workbench_tuning_inside():
    diagB = np.array([1352.1, 1406.6, 34913.6])
    assert not np.any(stability_region(80.0, 3e4).contains(5000 * diagB))
    assert np.all(stability_region(80.0, 3e5).contains(diagB * np.array([2.42, 2.32, 0.094])))


def test_ray_scales_and_discs():
    K = stability_region(80.0, 3e4)
    lo, hi = K.real_window()[0]
    t0, t1 = K.scale_interval([1000.0, 2000.0])
    assert t0 == pytest.approx(lo / 1000, rel=1e-6) and t1 == pytest.approx(hi / 2000, rel=1e-6)
    assert K.scale_interval([1e6]) is None
    ((a, b),) = K.admissible_scales([1e6, 2e6])
    assert a == pytest.approx(lo / 1e6, rel=1e-6) and b == pytest.approx(hi / 2e6, rel=1e-6)
    # a disc on the real axis that crosses the window's edge is not inside; near lambda = 0 the curve
    # bulges to |lambda - 1000| = 882.6 (at w = 249.8 rad/s), so radius 870 is inside and 890 is not
    assert K.disc_inside(1000.0, 870.0) and not K.disc_inside(1000.0, 890.0)
    assert not K.disc_inside(1000.0, 1000.0 - lo + 1.0) and not K.disc_inside(hi - 10.0, 20.0)
    # disc clearance agrees with a brute-force sample of the curve
    w = np.concatenate([np.geomspace(1e-3, 1e8, 200001), -np.geomspace(1e-3, 1e8, 200001)])
    c, r = 5000.0 + 8000j, 1000.0
    brute = (np.min(np.abs(K.boundary_at(w) - c)) - r) / (abs(c) + r)
    assert K.disc_clearance(c, r) == pytest.approx(brute, abs=1e-6)
    s0, s1 = K.disc_scale_interval([1000.0], [500.0])
    assert s0 < 1 < s1 <= hi / 1500 and s0 >= lo / 500
    for t, ok in ((s1 * (1 - 1e-3), True), (s1 * (1 + 1e-2), False), (s0 * (1 + 1e-3), True), (s0 * (1 - 1e-2), False)):
        assert K.disc_inside(1000.0 * t, 500.0 * t) is ok


@pytest.mark.parametrize("Ts", [1e-6, 1e-5])
def test_sampled_region_against_the_sampled_loop(Ts):
    rng = np.random.default_rng(11)
    p, w0 = 80.0, 3e4
    Ks = stability_region(p, w0, Ts)
    ctrl = mp_adrc(p, w0, 1.0, n=2)
    checked = 0
    for _ in range(30):
        B = rng.normal(size=(2, 2)) * 10 ** rng.uniform(1, 4.5)
        ev = np.linalg.eigvals(B)
        m = Ks.membership(ev)
        loop = sampled_loop(as_linearization(B), ctrl, Ts=Ts)
        if np.any(m.undecided) or abs(loop.spectral_radius - 1) < 1e-9:
            continue
        assert bool(np.all(m.inside)) == loop.stable
        checked += 1
    assert checked >= 25
    # the sampled real window sits inside the continuous one and tends to it as Ts -> 0
    ((lo_s, hi_s),) = Ks.real_window()
    ((lo_c, hi_c),) = stability_region(p, w0).real_window()
    assert hi_s < hi_c and lo_s == pytest.approx(lo_c, rel=0.05)
    assert loop_window_edge(Ks, hi_s)


def loop_window_edge(Ks, hi_s) -> bool:
    """Just inside / just outside the sampled upper edge, the one-axis sampled loop agrees."""
    ctrl = mp_adrc(Ks.p, Ks.omega0, 1.0, n=1)
    inside = sampled_loop(as_linearization([[hi_s * (1 - 1e-4)]]), ctrl, Ts=Ks.Ts).stable
    outside = sampled_loop(as_linearization([[hi_s * (1 + 1e-4)]]), ctrl, Ts=Ks.Ts).stable
    return inside and not outside


def test_negative_and_complex_directions():
    """A negative real lambda is never in K (the loop's integrator gain has the wrong sign); rays through
    complex points give finite intervals that agree with membership."""
    K = stability_region(80.0, 3e4)
    assert K.ray_intervals(-1.0) == () and K.scale_interval([-1000.0]) is None
    for d in (1 + 0.3j, 1 - 1j, 1j):
        for a, b in K.ray_intervals(d):
            assert np.all(K.contains(np.geomspace(a * 1.001, b / 1.001, 7) * d))
