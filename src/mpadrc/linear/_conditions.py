"""Theorem 1's conditions (after Eq. 60, signs restored) for a stack of plants, each decided three-valued.

One table serves :func:`mpadrc.linear.theorem1` (a stack of one) and :func:`mpadrc.linear.batch.theorem1_batch`.
Every side of every condition is enclosed in an interval that contains the exact value for the floats given:

* ``K = c0 B beta0`` is computed in floating point; the exact product differs by at most
  ``dK = gamma_{n+1} |c0| |B| |beta0|`` entrywise (Higham, *Accuracy and Stability*, Eq. 3.13), so
  ``||K - fl(K)||_2 <= ||dK||_F =: e_K``, and every singular value moves by at most ``e_K`` (Weyl).
* ``sigma_m(fl(K))``: lower bound ``sqrt(lambda_lo(fl(K)^T fl(K)) - e_G)`` with ``lambda_lo`` proved by
  :func:`mpadrc.linear.lyapunov.lambda_min_lower_bound` and ``e_G = ||gamma_n |K|^T |K| ||_F``; upper bound
  ``||K v|| / ||v||`` for the computed right singular vector ``v`` (any vector gives an upper bound).
* ``sigma_M(A)`` (the default ``M0``, ``M1``): lower bound ``||A v|| / ||v||``; upper bound
  ``min(||A||_F, sqrt(||A||_1 ||A||_inf))``; each evaluation's rounding inflated by ``(2n + 4) u``.
* ``min Re eig(K) > 0``: proved by Gershgorin (row or column discs of ``fl(K)`` inflated by ``dK``), or by
  the field of values (``Re lambda >= lambda_min((K + K^T)/2)``, proved as above, minus ``e_K``), or by a
  Lyapunov certificate of ``-fl(K)`` whose perturbation radius exceeds ``e_K``
  (:func:`mpadrc.linear.lyapunov.certificate`); refuted by that certificate likewise.

A ``">>"`` condition (``lhs / rhs >= kappa``) holds when ``lhs_lo >= kappa rhs_hi``, fails when
``lhs_hi < kappa rhs_lo`` and is inconclusive in between; a strict one likewise with ``kappa = 1`` and ``>``.
The reported ``lhs``, ``rhs``, ``ratio`` and ``margin`` are the floating-point values (what the tables show).
"""

from __future__ import annotations

import numpy as np

from mpadrc.linear.lyapunov import certificate, lambda_min_lower_bound_stack

__all__ = ["CONDITIONS", "condition_table", "sigma_max_bounds", "sigma_min_bounds"]

_U = np.finfo(float).eps / 2.0

#: (id, text, relation) of Theorem 1's conditions, in the order of the paper.
CONDITIONS: tuple[tuple[str, str, str], ...] = (
    ("lambda_lhp", "eigenvalues of -Lambda (Lambda = pI) in the open LHP: min Re eig(Lambda) > 0", ">"),
    ("c0Bbeta0_lhp", "eigenvalues of -c0 B beta0 in the open LHP: min Re eig(c0 B beta0) > 0", ">"),
    ("sigma_c0Bbeta0_M1", "sigma_m(c0 B beta0) >> M1 (M1 bounds sigma_M(A1))", ">>"),
    ("sigma_Lambda1c0Bbeta0_M0", "sigma_m(Lambda1 c0 B beta0) >> M0 (M0 bounds sigma_M(A0))", ">>"),
    ("sigma_c0Bbeta0_Lambda", "sigma_m(c0 B beta0) >> sigma_M(Lambda) = p", ">>"),
)


def _gamma(k: int) -> float:
    return k * _U / (1.0 - k * _U) * (1.0 + 1e-12)


def _down(x):
    return np.nextafter(np.asarray(x, dtype=float), -np.inf)


def _up(x):
    return np.nextafter(np.asarray(x, dtype=float), np.inf)


def _vnorm(X: np.ndarray) -> np.ndarray:
    """Euclidean norms of the rows of ``X``, each row scaled by a power of two first (exact), so that squares of
    tiny entries do not underflow (``numpy.linalg.norm([0, 1e-300])`` is 0)."""
    big = np.max(np.abs(X), axis=1)
    e = np.zeros(X.shape[0], dtype=int)
    ok = np.isfinite(big) & (big > 0)
    e[ok] = np.frexp(big[ok])[1]
    return np.ldexp(np.linalg.norm(np.ldexp(X, -e[:, None]), axis=1), e)  # ldexp scales exactly, even subnormals


def _pow2(A: np.ndarray) -> np.ndarray:
    """Per matrix of the stack, a power of two near ``1 / max|A|`` (1 for a zero, tiny or non-finite matrix):
    scaling by it is exact and keeps the bounds' arithmetic clear of underflow and overflow."""
    big = np.max(np.abs(A), axis=(1, 2))
    ok = np.isfinite(big) & (big > 1e-290)
    out = np.ones(A.shape[0])
    out[ok] = np.ldexp(1.0, -np.frexp(big[ok])[1])
    return out


def sigma_max_bounds(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(estimate, lower, upper) of sigma_max of each matrix of the stack ``A`` (N, n, n), floats exact."""
    sc = _pow2(A)
    est, lo, hi = _sigma_max_scaled(A * sc[:, None, None])
    # + 0.0: LAPACK may return -0.0 for a zero singular value
    return est / sc + 0.0, lo / sc + 0.0, np.where(_tiny(A), _crude_upper(A), hi / sc)


def _tiny(A: np.ndarray) -> np.ndarray:
    """Matrices too small to scale exactly (entries below 1e-290: products underflow): bounded crudely."""
    big = np.max(np.abs(A), axis=(1, 2))
    return (big > 0) & (big <= 1e-290)


def _crude_upper(A: np.ndarray) -> np.ndarray:
    """``sum |a_ij|`` rounded up, an upper bound of sigma_max (>= ||A||_F); sums of subnormals are exact."""
    return _up(np.abs(A).sum(axis=(1, 2)) * (1.0 + 4 * A.shape[1] ** 2 * _U))


def _sigma_max_scaled(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = A.shape[1]
    infl = (2 * n + 4) * _U
    _, s, vt = np.linalg.svd(A)
    v = vt[:, 0, :]
    Av = np.einsum("nij,nj->ni", A, v)
    lo = _down(_vnorm(Av) / _vnorm(v) * (1.0 - infl))
    fro = np.linalg.norm(A, axis=(1, 2))
    one = np.abs(A).sum(axis=1).max(axis=1)
    inf = np.abs(A).sum(axis=2).max(axis=1)
    hi = _up(np.minimum(fro, np.sqrt(one * inf)) * (1.0 + infl))
    # tighter where it can be proved: c I - fl(A^T A) > 0 with c just above the estimate gives
    # sigma_max^2 < c + e_G + u max|c - G_ii| (e_G: the Gram matrix's rounding; the last term: the shifted diagonal's)
    G = np.einsum("nki,nkj->nij", A, A)
    G = 0.5 * (G + np.swapaxes(G, 1, 2))
    eG = np.linalg.norm(_gamma(n + 1) * np.einsum("nki,nkj->nij", np.abs(A), np.abs(A)), axis=(1, 2))
    c = _up(s[:, 0] ** 2 * (1.0 + 1e-9) + eG)
    S = c[:, None, None] * np.eye(n) - G
    proved = lambda_min_lower_bound_stack(S) > 0
    diag_round = _U * np.max(np.abs(c[:, None] - np.einsum("nii->ni", G)), axis=1)
    tight = _up(np.sqrt(_up((c + eG + diag_round) * (1.0 + infl))))
    normal = s[:, 0] > 1e-140  # squares in the normal range (the scaled stacks are of order one)
    hi = np.where(proved & normal & (tight < hi), tight, hi)
    zero = ~np.any(A != 0.0, axis=(1, 2))
    lo = np.where(zero, 0.0, np.maximum(lo, 0.0))
    hi = np.where(zero, 0.0, hi)
    return s[:, 0], lo, hi


def sigma_min_bounds(K: np.ndarray, eK: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(estimate, lower, upper) of sigma_min of the exact matrices within ``eK`` (N,) (spectral norm) of the
    computed stack ``K`` (N, n, n)."""
    sc = _pow2(K)
    est, lo, hi = _sigma_min_scaled(K * sc[:, None, None], np.asarray(eK) * sc)
    tiny = _tiny(K)
    return est / sc, np.where(tiny, 0.0, lo / sc), np.where(tiny, _up(_crude_upper(K) + np.asarray(eK)), hi / sc)


def _sigma_min_scaled(K: np.ndarray, eK: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = K.shape[1]
    infl = (2 * n + 4) * _U
    _, s, vt = np.linalg.svd(K)
    v = vt[:, -1, :]
    Kv = np.einsum("nij,nj->ni", K, v)
    hi = _up(_vnorm(Kv) / _vnorm(v) * (1.0 + infl) + eK * (1.0 + infl))
    G = np.einsum("nki,nkj->nij", K, K)
    G = 0.5 * (G + np.swapaxes(G, 1, 2))
    eG = np.linalg.norm(_gamma(n + 1) * np.einsum("nki,nkj->nij", np.abs(K), np.abs(K)), axis=(1, 2))
    lam = lambda_min_lower_bound_stack(G) - eG * (1.0 + infl)
    lo = np.where(np.isfinite(lam) & (lam > 0), np.sqrt(np.maximum(lam, 0.0)) * (1.0 - infl), 0.0) - eK * (1.0 + infl)
    return s[:, -1], _down(np.maximum(lo, 0.0)), hi


def _rhp(K: np.ndarray, dK: np.ndarray, eK: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Status (0 holds, 1 fails, 2 inconclusive) and a proved lower bound of min Re eig(K) where it holds."""
    N, n = K.shape[0], K.shape[1]
    infl = (2 * n + 4) * _U
    d = np.einsum("nii->ni", K)
    absK = np.abs(K)
    off = absK - np.einsum("ni,ij->nij", np.einsum("nii->ni", absK), np.eye(n))
    lower = np.full(N, -np.inf)
    for axis in (2, 1):  # rows, columns
        r = off.sum(axis=axis) * (1.0 + infl) + dK.sum(axis=axis) * (1.0 + infl)
        lower = np.maximum(lower, _down(np.min(d - _up(r), axis=1)))
    H = 0.5 * (K + np.swapaxes(K, 1, 2))
    status = np.where(lower > 0, 0, 2)
    todo = np.nonzero(status != 0)[0]
    if todo.size:
        fov = lambda_min_lower_bound_stack(H[todo]) - eK[todo] * (1.0 + infl)
        ok = np.isfinite(fov) & (fov > 0)
        status[todo[ok]] = 0
        lower[todo[ok]] = np.maximum(lower[todo[ok]], fov[ok])
    for i in np.nonzero(status != 0)[0]:
        # a Lyapunov certificate of -fl(K) with radius r: every -K' with ||K' - fl(K)|| < r has the same inertia,
        # and min Re eig(K') >= r - ||K' - fl(K)|| (the certificate's decay bound)
        st, radius, _ = certificate(-K[i], False)
        if st == "holds" and radius > eK[i]:
            status[i], lower[i] = 0, radius - eK[i]
        elif st == "fails" and radius > eK[i]:
            status[i] = 1
    return status, np.where(status == 0, lower, np.nan)


def condition_table(
    B: np.ndarray,
    beta0: np.ndarray,
    A1: np.ndarray,
    A0: np.ndarray,
    *,
    p: float,
    c0: float,
    kappa: float,
    M0: float | None,
    M1: float | None,
) -> dict[str, dict[str, np.ndarray]]:
    """Theorem 1's conditions for the stack ``B`` (N, n, n) with one ``beta0`` (n, n): for each id of
    :data:`CONDITIONS` the arrays ``lhs``, ``rhs``, ``ratio``, ``margin`` (floating point), ``status`` (str:
    "holds", "fails", "inconclusive"), ``holds`` (bool: proved) and ``lhs_lo``, ``lhs_hi``, ``rhs_lo``,
    ``rhs_hi`` (the enclosures).

    Parameters
    ----------
    B : ndarray (N, n, n)
        Input matrices of Eq. (21).
    beta0 : ndarray (n, n)
        Output gain of Eq. (27).
    A1, A0 : ndarray (N, n, n)
        Velocity and position matrices of Eq. (21).
    p, c0, kappa : float
        Filter pole (Eq. 26), ESO gain (Eq. 49), and what "much greater than" means.
    M0, M1 : float or None
        Bounds of Assumption 2 (exact when given); None: ``sigma_M(A0)``, ``sigma_M(A1)`` per plant.
    """
    N, n = B.shape[0], B.shape[1]
    K = c0 * B @ beta0[None]
    dK = _gamma(n + 2) * np.einsum("nij,jk->nik", np.abs(c0 * B), np.abs(beta0)) * (1.0 + 4 * _U)
    eK = np.linalg.norm(dK, axis=(1, 2))
    sK, sK_lo, sK_hi = sigma_min_bounds(K, eK)
    if M1 is None:
        M1v, M1_lo, M1_hi = sigma_max_bounds(A1)
    else:
        M1v = M1_lo = M1_hi = np.full(N, float(M1))
    if M0 is None:
        M0v, M0_lo, M0_hi = sigma_max_bounds(A0)
    else:
        M0v = M0_lo = M0_hi = np.full(N, float(M0))
    rhp_status, rhp_lower = _rhp(K, dK, eK)
    eK_min = np.linalg.eigvals(K).real.min(axis=1)
    two_p = 2.0 * p
    sides = {
        "lambda_lhp": (np.full(N, p), np.full(N, p), np.full(N, p), np.zeros(N), np.zeros(N), np.zeros(N)),
        "c0Bbeta0_lhp": (eK_min, rhp_lower, eK_min, np.zeros(N), np.zeros(N), np.zeros(N)),
        "sigma_c0Bbeta0_M1": (sK, sK_lo, sK_hi, M1v, M1_lo, M1_hi),
        "sigma_Lambda1c0Bbeta0_M0": (
            two_p * sK,
            _down(two_p * sK_lo * (1 - _U)),
            _up(two_p * sK_hi * (1 + _U)),
            M0v,
            M0_lo,
            M0_hi,
        ),
        "sigma_c0Bbeta0_Lambda": (sK, sK_lo, sK_hi, np.full(N, p), np.full(N, p), np.full(N, p)),
    }
    names = np.array(["holds", "fails", "inconclusive"])
    out: dict[str, dict[str, np.ndarray]] = {}
    for cid, _text, rel in CONDITIONS:
        a, a_lo, a_hi, b, b_lo, b_hi = sides[cid]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(b == 0.0, np.where(a > 0, np.inf, 0.0), a / np.where(b == 0.0, 1.0, b))
        if cid == "c0Bbeta0_lhp":
            code = rhp_status
            margin = a - b
        elif rel == ">":
            code = np.where(a_lo > b_hi, 0, np.where(a_hi <= b_lo, 1, 2))
            margin = a - b
        else:
            k_hi = _up(kappa * b_hi * (1 + _U))
            k_lo = _down(kappa * b_lo * (1 - _U))
            code = np.where((a_lo >= k_hi) & ((b_hi > 0) | (a_lo > 0)), 0, np.where(a_hi < k_lo, 1, 2))
            margin = ratio / kappa - 1.0
        status = names[code]
        out[cid] = {
            "lhs": a,
            "rhs": b,
            "ratio": ratio,
            "margin": margin,
            "status": status,
            "holds": code == 0,
            "lhs_lo": np.asarray(a_lo, float),
            "lhs_hi": np.asarray(a_hi, float),
            "rhs_lo": np.asarray(b_lo, float),
            "rhs_hi": np.asarray(b_hi, float),
        }
    return out
