"""The proved H-infinity upper bound (mpadrc.linear.hinf) and the small-gain decision of the corrected Theorem 1.

References: closed forms (first order b/(s + a): peak b/a at w = 0; second order 1/(s^2 + 2 zeta w s + w^2):
resonant peak 1/(2 zeta sqrt(1 - zeta^2) w^2) at w sqrt(1 - 2 zeta^2), K. Ogata, Modern Control Engineering,
5th ed., Sec. 7-2), and mpmath evaluations of sigma_max(G(j w)) at 30-50 digits with the peak refined by a
golden-section search in mpmath.  python-control's ``linfnorm`` needs slycot, which the project does not use
(tests/test_no_slycot.py), so the MIMO reference is a dense mpmath sweep.
"""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from mpmath import mp

import mpadrc.linear.hinf as H
from mpadrc.controllers import mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear import as_linearization, closed_loop, hinf_bound, small_gain_decision, stability_region
from mpadrc.linear.theorem import hinf_norm, nominal_disturbance_gain


# --------------------------------------------------------------------------------------------- mpmath reference
def mp_sigma(A, B, C, w, dps=40):
    """sigma_max(C (j w I - A)^-1 B) in mpmath at ``dps`` digits (the float matrices taken as exact)."""
    with mp.workdps(dps):
        n = A.shape[0]
        M = mp.matrix(n, n)
        for i in range(n):
            for j in range(n):
                M[i, j] = -mp.mpf(float(A[i, j]))
            M[i, i] += mp.mpc(0, w)
        B = np.asarray(B, float)
        X = mp.matrix(n, B.shape[1])
        for k in range(B.shape[1]):
            x = mp.lu_solve(M, mp.matrix(B[:, k].tolist()))
            for i in range(n):
                X[i, k] = x[i]
        G = mp.matrix(np.asarray(C, float).tolist()) * X
        if G.rows == 1 and G.cols == 1:
            return abs(G[0, 0])
        return max(mp.svd_c(G, compute_uv=False))


def mp_peak(A, B, C, w0, dps=40, width=0.1, iters=60):
    """The maximum of mp_sigma near ``w0`` (golden section in log w over ``w0 e^(+-width)``), and where."""
    if w0 == 0.0:
        return mp_sigma(A, B, C, 0, dps), 0.0
    with mp.workdps(dps):
        f = lambda t: mp_sigma(A, B, C, mp.e**t, dps)  # noqa: E731
        a, b = mp.log(w0) - width, mp.log(w0) + width
        g = (mp.sqrt(5) - 1) / 2
        c, d = b - g * (b - a), a + g * (b - a)
        fc, fd = f(c), f(d)
        for _ in range(iters):
            if fc > fd:
                b, d, fd = d, c, fc
                c = b - g * (b - a)
                fc = f(c)
            else:
                a, c, fc = c, d, fd
                d = a + g * (b - a)
                fd = f(d)
        top = max(fc, fd, f(mp.log(w0)))
        return top, float(mp.e ** ((a + b) / 2))


def reference_norm(A, B, C, n_grid=2000, dps=30, also=()):
    """An mpmath reference of ||C (sI - A)^-1 B||_inf: the 2000-point logarithmic sweep in floating point
    locates the local maxima, mpmath evaluates each of the five largest and refines the largest peak; the
    frequencies ``also`` (a peak the sweep may step over) are refined in mpmath too."""
    A, B, C = (np.asarray(x, float) for x in (A, B, C))
    ev = np.linalg.eigvals(A)
    mags = np.abs(ev)
    w = np.concatenate([[0.0], np.geomspace(mags.min() / 100, mags.max() * 100, n_grid)])
    s = np.linalg.svd(
        C[None]
        @ np.linalg.solve(
            1j * w[:, None, None] * np.eye(A.shape[0]) - A[None], np.broadcast_to(B.astype(complex), (w.size, *B.shape))
        ),
        compute_uv=False,
    )[:, 0]
    peaks = [k for k in range(w.size) if (k == 0 or s[k] >= s[k - 1]) and (k == w.size - 1 or s[k] >= s[k + 1])]
    peaks = sorted(peaks, key=lambda k: -s[k])[:5]
    vals = [(mp_sigma(A, B, C, w[k], dps), w[k]) for k in peaks]
    top, wk = max(vals, key=lambda t: t[0])
    refined, wr = mp_peak(A, B, C, wk, dps, width=0.05 if wk > 0 else 0.0)
    more = [mp_peak(A, B, C, w_, dps, width=1e-3)[0] for w_ in also if 0 < w_ < math.inf]
    return max([top, refined, *more]), s


# --------------------------------------------------------------------------------------------- closed forms
@pytest.mark.parametrize("a, b", [(7.0, 1.0), (1e-3, 2.0), (3e5, 4e5), (2.0, 1e-6)])
def test_first_order_closed_form(a, b):
    """b/(s + a): |G(j w)| = b / sqrt(w^2 + a^2), largest at w = 0: b/a."""
    r = hinf_bound([[-a]], [[b]], [[1.0]])
    assert r.certified and r.lower_frequency == 0.0
    assert r.lower <= b / a * (1 + 1e-14) and r.upper >= b / a
    assert r.upper <= b / a * (1 + 1e-3) * (1 + 1e-9)


@pytest.mark.parametrize("zeta, w", [(0.05, 3.0), (0.3, 2e4), (0.01, 1e6), (0.002, 80.0), (0.6, 1e-2)])
def test_second_order_resonant_peak(zeta, w):
    """1/(s^2 + 2 zeta w s + w^2), zeta < 1/sqrt2: peak 1/(2 zeta sqrt(1 - zeta^2) w^2) at w sqrt(1 - 2 zeta^2)
    (Ogata, Sec. 7-2)."""
    A = np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]])
    r = hinf_bound(A, [[0.0], [1.0]], [[1.0, 0.0]])
    exact = 1 / (2 * zeta * math.sqrt(1 - zeta * zeta) * w * w)
    assert r.certified
    assert r.lower <= exact * (1 + 1e-9) and r.upper >= exact * (1 + 1e-12)
    assert r.upper <= exact * (1 + 1e-3) * (1 + 1e-8)
    assert r.lower_frequency == pytest.approx(w * math.sqrt(1 - 2 * zeta * zeta), rel=1e-4)


def test_feedthrough_closed_form():
    """b/(s + a) + d with b, d > 0: |G|^2 = ((b + d a)^2 + d^2 w^2)/(w^2 + a^2) decreases in w: b/a + d."""
    a, b, d = 2.0, 3.0, 0.5
    r = hinf_bound([[-a]], [[b]], [[1.0]], [[d]])
    assert r.certified and r.lower_frequency == 0.0
    assert r.lower <= b / a + d <= r.upper <= (b / a + d) * (1 + 1e-3) * (1 + 1e-9)
    # a feedthrough larger than the dynamic part: the norm is |d| at w -> inf
    r = hinf_bound([[-a]], [[b]], [[1.0]], [[-4.0]])
    assert r.lower_frequency == math.inf and r.lower == pytest.approx(4.0, rel=1e-12) and r.certified
    assert r.upper >= 4.0


def test_mimo_against_a_dense_mpmath_sweep():
    """A 4-state 2 x 2 system with two lightly damped modes of different directions: the bounds bracket the
    mpmath norm (a 400-point mpmath sweep at 40 digits and the refined peak)."""
    A = np.array([[-0.02, 5.0, 0.3, 0.0], [-5.0, -0.02, 0.0, 0.1], [0.0, 0.0, -0.5, 40.0], [0.0, 0.0, -40.0, -0.5]])
    B = np.array([[1.0, 0.2], [0.0, 1.0], [0.5, 0.0], [1.0, -1.0]])
    C = np.array([[1.0, 0.0, 0.3, 0.0], [0.0, 0.5, 0.0, 1.0]])
    r = hinf_bound(A, B, C)
    ws = np.geomspace(0.1, 400, 400)
    sweep = [mp_sigma(A, B, C, x) for x in ws]
    k = int(np.argmax([float(x) for x in sweep]))
    peak, _ = mp_peak(A, B, C, ws[k], width=0.02)
    assert max(sweep) <= peak
    assert r.certified and r.upper >= peak
    assert r.lower <= peak * (1 + 1e-10)
    assert r.upper <= peak * (1 + 1e-3) * (1 + 1e-8)
    assert r.lower_frequency == pytest.approx(ws[k], rel=0.02)


# --------------------------------------------------------------------------------------------- random systems
def _random_stable(seed: int, n: int, m: int, p: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A random stable system: real and lightly damped complex poles spanning five decades, a random
    (well-conditioned) change of basis."""
    rng = np.random.default_rng(seed)
    A = np.zeros((n, n))
    k = 0
    while k < n:
        if k + 1 < n and rng.random() < 0.5:
            w = 10 ** rng.uniform(-2, 3)
            z = 10 ** rng.uniform(-3, -0.3)
            A[k : k + 2, k : k + 2] = [[-z * w, w], [-w, -z * w]]
            k += 2
        else:
            A[k, k] = -(10 ** rng.uniform(-2, 3))
            k += 1
    Q = rng.normal(size=(n, n)) + 2 * np.eye(n)
    A = Q @ A @ np.linalg.inv(Q)
    return A, rng.normal(size=(n, m)), rng.normal(size=(p, n))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(2, 12), m=st.integers(1, 3), p=st.integers(1, 3))
@example(seed=24413331, n=8, m=1, p=1)  # a peak between two of the sweep's 2000 points
def test_upper_is_never_below_the_mpmath_norm(seed, n, m, p):
    A, B, C = _random_stable(seed, n, m, p)
    if np.max(np.linalg.eigvals(A).real) >= -1e-9:
        return
    r = hinf_bound(A, B, C)
    ref, sweep = reference_norm(A, B, C, also=(r.lower_frequency,))
    assert r.lower <= r.upper
    assert r.upper >= ref  # never below the mpmath value (inf when not certified)
    assert r.upper >= float(np.max(sweep)) * (1 - 1e-9)  # nor below the float sweep (up to its own rounding)
    assert r.lower <= ref * (1 + 1e-8)
    if r.certified:
        assert r.upper <= r.lower * (1 + 1e-3 * 4 ** (H._GAMMA_STEPS - 1)) * (1 + 1e-12)


def test_random_systems_are_mostly_certified_tightly():
    """The certificate is not vacuous: over 30 seeded random systems almost all are certified at the first
    gamma, lower (1 + rtol)."""
    tight = 0
    for seed in range(30):
        A, B, C = _random_stable(1000 + seed, 2 + seed % 11, 1 + seed % 3, 1 + (seed // 3) % 3)
        r = hinf_bound(A, B, C)
        if r.certified and r.upper <= r.lower * (1 + 1e-3) * (1 + 1e-12):
            tight += 1
    assert tight >= 27


def test_gamma_below_the_norm_is_never_certified():
    """The certificate cannot prove a gamma below the true norm: Riccati solutions from gammas just above
    the peak, checked at a gamma just below it, are refused."""
    zeta, w = 0.05, 3.0
    A = np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]])
    sysn = H._normalised(A, np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]), np.zeros((1, 1)), None)
    exact = 1 / (2 * zeta * math.sqrt(1 - zeta * zeta) * w * w)
    peak = w * math.sqrt(1 - 2 * zeta * zeta) / sysn.omega_ref
    assert H._certify(sysn, exact * (1 - 1e-7), exact * (1 - 1e-6), peak) is None
    assert H._certify(sysn, exact * (1 + 1e-4), exact, peak) is not None
    for rel in (1e-3, 1e-6):
        X = H._riccati(sysn, (exact * (1 + rel)) ** 2, 1e-9)
        assert X is not None
        assert not H._verify_brl(sysn, X, (exact * (1 - 1e-9)) ** 2)


# --------------------------------------------------------------------------------------------- the primitives
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), k=st.integers(1, 40), spread=st.integers(0, 30))
def test_dot2_error_bound_holds_exactly(seed, k, spread):
    """_dot2's result is within its bound of the exact dot product (rational arithmetic), even under heavy
    cancellation."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=k) * 2.0 ** rng.integers(-spread, spread + 1, k)
    y = rng.normal(size=k) * 2.0 ** rng.integers(-spread, spread + 1, k)
    if k > 1:
        y[-1] = -float(np.dot(x[:-1], y[:-1])) / x[-1]  # near-total cancellation
    res, bound = H._dot2(x[None, None, :], y[None, None, :])
    exact = sum(Fraction(float(a)) * Fraction(float(b)) for a, b in zip(x, y, strict=True))
    assert abs(Fraction(float(res[0, 0])) - exact) <= Fraction(float(bound[0, 0]))


def test_proved_pd_accepts_definite_and_refuses_indefinite():
    """Matrices whose definiteness is known exactly (integer v v^T plus or minus a power of two times I, all
    entries exact in floating point): the criterion accepts the definite one and refuses the singular and
    the indefinite ones."""
    v = np.array([3.0, -1.0, 4.0, 1.0, -5.0, 9.0, 2.0, -6.0])
    V = np.outer(v, v)  # rank one, PSD, exactly singular
    assert not H._proved_pd(V)
    assert not H._proved_pd(V - 2.0**-40 * np.eye(8))  # indefinite
    assert H._proved_pd(V + 2.0**-20 * np.eye(8))  # definite, lambda_min = 2^-20 against a trace of 173
    assert not H._proved_pd(V + 2.0**-60 * np.eye(8))  # definite, but inside the rounding of a Cholesky
    assert not H._proved_pd(np.array([[1.0, 1.0 + 2.0**-52], [1.0 + 2.0**-52, 1.0]]))
    # an entrywise perturbation bound as large as the smallest eigenvalue is refused, a small one accepted
    S = np.diag([1e-6, 1, 1, 1, 1, 1, 1, 1.0])
    assert H._proved_pd(S, np.full((8, 8), 1e-8))
    assert not H._proved_pd(S, np.full((8, 8), 1e-6))


def test_verified_point_gain_brackets_the_mpmath_value():
    A = np.array([[0.0, 1.0], [-9.0, -0.3]])
    B, C = np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]])
    g = H._proved_gain_below(A, B, C, None, 3.0)
    ref = mp_sigma(A, B, C, 3.0, 50)
    assert g <= ref and g >= float(ref) * (1 - 1e-14)


# --------------------------------------------------------------------------------------------- robustness
def test_hinf_norm_keeps_its_contract():
    lo, up = hinf_norm([[-7.0]], [[1.0]], [[1.0]])
    assert lo <= 1 / 7 <= up <= lo * (1 + 1e-4) * (1 + 1e-12)
    with pytest.raises(InputError, match="Hurwitz"):
        hinf_norm([[1.0]], [[1.0]], [[1.0]])


@pytest.mark.parametrize("zeta", [1e-6, 1e-8, 1e-9])
def test_lightly_damped_mode_does_not_stall_the_iteration(zeta):
    """A mode with damping ratio 1e-8 keeps Hamiltonian eigenvalues within any relative tolerance of the axis
    at every gamma: the iteration must still end (no AssertionError) with bounds around the mpmath peak
    (G = (s + z)/((s + z)^2 + 1), peak ~ 1/(2 z) at w ~ 1)."""
    A = np.array([[-zeta, 1.0], [-1.0, -zeta]])
    B, C = np.array([[1.0], [0.0]]), np.array([[1.0, 0.0]])
    lo, up = hinf_norm(A, B, C)
    ref, _ = mp_peak(A, B, C, 1.0, dps=40, width=1e-3, iters=80)
    assert lo <= ref * (1 + 1e-9) and up >= ref and up <= ref * (1 + 1e-4) * (1 + 1e-9)


def test_not_hurwitz_is_not_certified_and_bad_shapes_are_refused():
    r = hinf_bound([[0.5, 0.0], [0.0, -1.0]], [[1.0], [1.0]], [[1.0, 1.0]])
    assert not r.certified and r.upper == math.inf and "Hurwitz" in r.reason
    r = hinf_bound([[0.0, 1.0], [-1.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]])  # poles on the axis
    assert not r.certified and r.upper == math.inf
    with pytest.raises(InputError, match="B must have 2 rows"):
        hinf_bound(np.eye(2) * -1, [[1.0]], [[1.0, 0.0]])
    with pytest.raises(InputError, match="C must have 2 columns"):
        hinf_bound(np.eye(2) * -1, [[1.0], [0.0]], [[1.0]])
    with pytest.raises(InputError, match="D must have shape"):
        hinf_bound([[-1.0]], [[1.0]], [[1.0]], [[1.0, 2.0]])
    with pytest.raises(InputError, match="rtol"):
        hinf_bound([[-1.0]], [[1.0]], [[1.0]], rtol=0.0)
    with pytest.raises(InputError, match="A must be finite"):
        hinf_bound([[math.nan]], [[1.0]], [[1.0]])


@pytest.mark.parametrize(
    "A, B, C",
    [
        ([[-1e-300]], [[1.0]], [[1.0]]),  # a norm of 1e300: gamma^2 overflows
        ([[-1e300]], [[1e300]], [[1.0]]),
        ([[-1e200, 0.0], [0.0, -1e-200]], [[1.0], [1.0]], [[1.0, 1e-200]]),
        ([[-1e-150]], [[1.0]], [[1.0]]),
    ],
)
def test_extreme_scales_never_raise(A, B, C):
    """Valid input at the ends of the floating-point range: a result (certified or with its reason), never
    an exception; a certified upper bound is never below the closed form b/a."""
    r = hinf_bound(A, B, C)
    assert r.certified or (r.upper == math.inf and r.reason)
    if len(A) == 1:
        exact = B[0][0] * C[0][0] / -A[0][0]
        assert r.upper >= exact


def test_zero_transfer_is_exact():
    r = hinf_bound(-np.eye(3), np.zeros((3, 1)), np.ones((1, 3)))
    assert r.certified and r.lower == 0.0 and r.upper == 0.0


# --------------------------------------------------------------------------------------------- the decision
P, W0, B1 = 80.0, 3e5, 104.397
DIR_A1, DIR_A0 = -56.56, -2699.95  # the direction of (A1, A0) for n = 1


def _edge(target: float) -> tuple[float, float, mpmath.mpf]:
    """(A1, A0) along the issue's direction scaled so that the 50-digit ||[A0 A1] T||_inf equals ``target``
    (the norm is linear in the scale), and that norm."""
    loop, Bg, Cx, E, _ = H._disturbance_system([[B1]], P, W0, 1.0, None, [[DIR_A1]], [[DIR_A0]])
    C = E @ Cx
    b = hinf_bound(loop.A, Bg, C, omega_ref=W0)
    base, _ = mp_peak(np.array(loop.A), Bg, C, b.lower_frequency, dps=50, width=0.02, iters=80)
    k = target / float(base)
    A1, A0 = DIR_A1 * k, DIR_A0 * k
    loop, Bg, Cx, E, _ = H._disturbance_system([[B1]], P, W0, 1.0, None, [[A1]], [[A0]])
    C = E @ Cx
    b = hinf_bound(loop.A, Bg, C, omega_ref=W0)
    ref, _ = mp_peak(np.array(loop.A), Bg, C, b.lower_frequency, dps=50, width=0.02, iters=80)
    return A1, A0, ref


def test_small_gain_edge_case_above_one_is_refuted():
    """n = 1, the issue's case: 50-digit ||[A0 A1] T||_inf = 1.0003 and the exact loop unstable; the
    decision must not hold, and here it fails with a proved witness."""
    A1, A0, ref = _edge(1.0003)
    assert abs(ref - mpmath.mpf("1.0003")) < mpmath.mpf("1e-9")
    exact = closed_loop(as_linearization([[B1]], A1=[[A1]], A0=[[A0]]), mp_adrc(P, W0, 1.0, n=1))
    assert exact.max_real_part > 1e-3  # unstable: a "holds" here would be a wrong proof
    d = small_gain_decision([[B1]], P, W0, 1.0, A1=[[A1]], A0=[[A0]])
    assert not d.holds
    assert d.fails and 1.0 < d.witness["gain"] <= ref
    # the witness frequency really has a gain above 1 (mpmath, 50 digits)
    loop, Bg, Cx, E, _ = H._disturbance_system([[B1]], P, W0, 1.0, None, [[A1]], [[A0]])
    assert mp_sigma(np.array(loop.A), Bg, E @ Cx, d.witness["omega"], 50) > 1
    assert "not the loop's stability" in d.reason
    # the bound itself: upper never below the reference
    assert nominal_disturbance_gain([[B1]], P, W0, 1.0, A1=[[A1]], A0=[[A0]])[2] >= ref


def test_small_gain_edge_case_just_inside_holds():
    """The same direction scaled to a 50-digit norm of 0.999: holds (the loop is then stable)."""
    A1, A0, ref = _edge(0.999)
    d = small_gain_decision([[B1]], P, W0, 1.0, A1=[[A1]], A0=[[A0]])
    assert not d.fails
    assert d.holds and 0 < d.margin <= 1 - ref
    assert closed_loop(as_linearization([[B1]], A1=[[A1]], A0=[[A0]]), mp_adrc(P, W0, 1.0, n=1)).stable


@pytest.mark.parametrize("ratio", [10.0, 1e2, 1e3, 1e4, 1e5, 1e6])
def test_small_gain_over_omega0_over_p(ratio):
    """omega0/p from 10 to 1e6: the bound is certified, never below the mpmath norm, and the decision agrees
    with the reference (holds below 1, never holds above)."""
    p = 80.0
    w0 = ratio * p
    region = stability_region(p, w0)
    lo_k, hi_k = region.real_window()[0]
    K = math.sqrt(max(lo_k, 1e-3 * hi_k) * hi_k) if math.isfinite(hi_k) else 10 * max(lo_k, 1.0)
    Bv = 1000.0
    beta0 = K / Bv
    loop, Bg, Cx, _, _ = H._disturbance_system([[Bv]], p, w0, beta0, None, None, None)
    assert loop.stable
    E = np.array([[-50.0, 2.0]])  # [A0 A1]
    b0 = hinf_bound(loop.A, Bg, E @ Cx, omega_ref=w0)
    scale = 0.5 / b0.lower  # aim at a norm of 0.5
    A0, A1 = E[0, 0] * scale, E[0, 1] * scale
    C = np.array([[A0, A1]]) @ Cx
    b = hinf_bound(loop.A, Bg, C, omega_ref=w0)
    ref, _ = mp_peak(np.array(loop.A), Bg, C, b.lower_frequency, dps=30, width=0.02, iters=50)
    ref = max(ref, reference_norm(loop.A, Bg, C, n_grid=400)[0])
    assert b.certified and b.upper >= ref
    d = small_gain_decision([[Bv]], p, w0, beta0, A1=[[A1]], A0=[[A0]])
    assert d.holds and d.margin <= 1 - ref
    # three times larger: a norm of 1.5, refuted
    d3 = small_gain_decision([[Bv]], p, w0, beta0, A1=[[3 * A1]], A0=[[3 * A0]])
    assert d3.fails and d3.witness["gain"] > 1


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 2), ratio=st.sampled_from([30.0, 1e3, 3e4]))
def test_small_gain_verdicts_are_sound(seed, n, ratio):
    """Random plants and tunings: a "holds" implies the exact loop (with A1, A0) is stable (the corrected
    theorem), and a "fails" has a witness frequency whose gain mpmath confirms above 1."""
    rng = np.random.default_rng(seed)
    p = 80.0
    w0 = ratio * p
    Bm = np.diag(10 ** rng.uniform(2, 4, n)) + (rng.uniform(-50, 50, (n, n)) if n > 1 else 0.0)
    lo_k, hi_k = stability_region(p, w0).real_window()[0]
    hi = hi_k if math.isfinite(hi_k) else 1e3 * max(lo_k, 1.0)
    beta0 = 10 ** rng.uniform(math.log10(max(lo_k, 1e-6 * hi)), math.log10(hi)) / np.diag(Bm)
    A0 = 10 ** rng.uniform(0, 4) * rng.normal(size=(n, n))
    A1 = 10 ** rng.uniform(-1, 2) * rng.normal(size=(n, n))
    d = small_gain_decision(Bm, p, w0, list(beta0), A1=A1, A0=A0)
    if d.holds:
        exact = closed_loop(as_linearization(Bm, A1=A1, A0=A0), mp_adrc(p, w0, np.diag(beta0), n=n))
        assert exact.stable
    if d.fails:
        loop, Bg, Cx, E, _ = H._disturbance_system(Bm, p, w0, list(beta0), None, A1, A0)
        assert mp_sigma(np.array(loop.A), Bg, E @ Cx, d.witness["omega"], 40) > 1


def test_small_gain_trivial_and_unstable_nominal():
    d = small_gain_decision([[1000.0]], 80.0, 3e4, 1.0)
    assert d.holds and d.margin == math.inf and d.reason == "A1 = A0 = 0: nothing to bound"
    # Table 2's gain: the nominal loop is unstable, so the condition is not decided
    d = small_gain_decision([[34913.6]], 80.0, 3e4, 5000.0, A0=[[10.0]])
    assert d.inconclusive and "nominal loop" in d.reason
    assert set(d.as_dict()) >= {"condition", "status", "holds", "reason"}
