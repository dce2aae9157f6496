"""Lyapunov/Stein certificates of stability: proved verdicts judged against 50-digit eigenvalues."""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from mpadrc.linear.lyapunov import lambda_min_lower_bound, stability_decision
from mpadrc_gouvea2023.plant import WingModel


def _mp_spectrum(A, dps=50):
    with mpmath.workdps(dps):
        ev = mpmath.eig(mpmath.matrix(np.asarray(A).tolist()), left=False, right=False)
        return [complex(z) for z in ev]


def _matrix(seed: int, m: int, real_parts, discrete=False):
    """A real m x m matrix with eigenvalues of the given real parts (continuous) or moduli (discrete), made
    non-normal by a random similarity (condition number about 10-100)."""
    rng = np.random.default_rng(seed)
    D = np.zeros((m, m))
    k = 0
    for x in real_parts:
        if k + 1 < m and rng.random() < 0.5:  # a complex pair x +- j y
            y = rng.uniform(0.5, 5.0)
            if discrete:
                th = rng.uniform(0.1, 3.0)
                D[k : k + 2, k : k + 2] = x * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
            else:
                D[k : k + 2, k : k + 2] = [[x, -y], [y, x]]
            k += 2
        elif k < m:
            D[k, k] = x
            k += 1
        if k >= m:
            break
    while k < m:
        D[k, k] = 0.5 if discrete else -1.0
        k += 1
    V = rng.normal(size=(m, m)) + 3 * np.eye(m)
    return np.linalg.solve(V, D @ V)


def test_lambda_min_lower_bound_closed_forms():
    assert 0.99 <= lambda_min_lower_bound(np.diag([1.0, 2.0, 3.0])) <= 1.0
    assert lambda_min_lower_bound(np.diag([1.0, -1e-300])) is None
    S = np.array([[2.0, 1.0], [1.0, 2.0]])  # eigenvalues 1, 3
    lo = lambda_min_lower_bound(S)
    assert 0 < lo <= 1.0
    assert lambda_min_lower_bound(np.array([[1.0, 2.0], [2.0, 1.0]])) is None  # indefinite
    assert lambda_min_lower_bound(np.array([[1.0, 0.5], [0.4, 1.0]])) is None  # not symmetric


@pytest.mark.parametrize("x, expect", [(-1e-3, "holds"), (1e-3, "fails"), (-1.0, "holds"), (2.0, "fails")])
def test_diagonal_closed_forms(x, expect):
    A = np.diag([x, -5.0, -40.0])
    d = stability_decision(A)
    assert d.status == expect
    if d.holds:
        assert 0 < d.margin <= -x * (1 + 1e-12)  # max Re <= -margin


def test_jordan_block_and_ill_conditioned_companion():
    J = np.array([[-1e-2, 1.0, 0.0], [0.0, -1e-2, 1.0], [0.0, 0.0, -1e-2]])  # defective at -0.01
    assert stability_decision(J).holds
    # companion matrix of (s + 1)^6: a sixfold root, eigenvalue condition ~ 1/eps^(5/6)
    c = np.poly(-np.ones(6))
    C = np.zeros((6, 6))
    C[0, :] = -c[1:]
    C[np.arange(1, 6), np.arange(5)] = 1.0
    assert not stability_decision(C).fails
    Cu = C.copy()
    Cu[0, -1] -= 10.0  # (s+1)^6 + 10: Re s = -1 + 10^(1/6) cos(pi/6) = 0.27 > 0
    ref = max(z.real for z in _mp_spectrum(Cu))
    assert ref > 0
    assert not stability_decision(Cu).holds


@settings(max_examples=60, deadline=None)
@example(seed=0, m=6, exponent=3, sign=-1)
@example(seed=1, m=8, exponent=6, sign=1)
@given(seed=st.integers(0, 10_000), m=st.integers(2, 8), exponent=st.integers(0, 8), sign=st.sampled_from([-1, 1]))
def test_continuous_verdict_never_contradicts_the_reference(seed, m, exponent, sign):
    """A pole at sign * 10^-exponent from the imaginary axis: holds => stable, fails => unstable (50 digits)."""
    A = _matrix(seed, m, [sign * 10.0**-exponent, -2.0, -30.0])
    d = stability_decision(A)
    ref = max(z.real for z in _mp_spectrum(A))
    if d.holds:
        assert ref < 0, (seed, m, exponent, sign, ref)
        assert ref <= -d.margin * (1 - 1e-9)
    elif d.fails:
        assert ref > 0, (seed, m, exponent, sign, ref)
    else:
        assert d.reason
    if exponent <= 3:  # far from the boundary relative to ||A||: the verdict must be decided
        assert not d.inconclusive, (seed, m, exponent, sign, d.reason)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), m=st.integers(2, 8), exponent=st.integers(1, 8), sign=st.sampled_from([-1, 1]))
def test_discrete_verdict_never_contradicts_the_reference(seed, m, exponent, sign):
    A = _matrix(seed, m, [1.0 + sign * 10.0**-exponent, 0.3, 0.9], discrete=True)
    d = stability_decision(A, discrete=True)
    ref = max(abs(z) for z in _mp_spectrum(A))
    if d.holds:
        assert ref < 1, (seed, m, exponent, sign, ref)
    elif d.fails:
        assert ref > 1, (seed, m, exponent, sign, ref)
    if exponent <= 2:
        assert not d.inconclusive, (seed, m, exponent, sign, d.reason)


def test_wing_loop_at_the_window_edges():
    """Sim 1 at rest, Table 2's p, omega0: stable for 0.0301 < beta0 < 0.754 (closed form of the window);
    just inside both edges the certificate holds, Table 2's beta0 = 5000 and beta0 = 0.7545 fail."""
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear import closed_loop

    lin = WingModel.from_set("gouvea2023-sim1").linearize([0.0, 0.0, 0.0])
    verdicts = {
        b: stability_decision(closed_loop(lin, mp_adrc(80, 3e4, b, n=3)).A).status
        for b in (0.0302, 0.15, 0.75, 0.7545, 5000.0)
    }
    assert verdicts == {0.0302: "holds", 0.15: "holds", 0.75: "holds", 0.7545: "fails", 5000.0: "fails"}
