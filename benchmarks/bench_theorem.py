"""Benchmark: Theorem 1 conditions plus exact MP-ADRC closed-loop poles for 10^4 matrices B.

Run ``python benchmarks/bench_theorem.py``.  The matrices are B(q) = M(q)^-1 of
the Sim 1 wing on a 10 x 40 x 25 grid of its working envelope (alpha in
[-pi, pi], |beta| <= 80 deg, gamma in [-pi/2, pi/2]; A1 = A0 = 0, Table 2
gains).  Built once, not timed.  Timed (median of REPEATS runs, one core):

* batched: :func:`mpadrc.linear.batch.theorem1_batch` (stacked SVD and eig of
  c0 B beta0, one ``np.linalg.eigvals`` on the (N, 24, 24) loop stack);
* naive loop, same math: a Python loop over the matrices doing the same
  per-matrix numpy calls (svd, eigvals of c0 B beta0, assembly and eigvals
  of the 24 x 24 loop);
* API loop: :func:`mpadrc.linear.theorem1` + :func:`mpadrc.linear.closed_loop`
  per matrix (validation, balancing, left/right eigenvectors for condition
  numbers), on N_API matrices and scaled to N.

Target (issue 4): <= 2 s for 10^4 matrices.
"""

from __future__ import annotations

import os
import platform
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from mpadrc.controllers import mp_adrc  # noqa: E402
from mpadrc.linear import as_linearization, closed_loop, theorem1  # noqa: E402
from mpadrc.linear.batch import theorem1_batch  # noqa: E402
from mpadrc_gouvea2023.wing import wing_model  # noqa: E402

P, W0, BETA0 = 80.0, 3e4, 5000.0
REPEATS = 5
N_API = 300
TARGET_S = 2.0


def envelope_B() -> np.ndarray:
    wing = wing_model("sim1")
    a = np.linspace(-np.pi, np.pi, 10)
    b = np.deg2rad(np.linspace(-80.0, 80.0, 40))
    g = np.linspace(-np.pi / 2, np.pi / 2, 25)
    Q = np.stack(np.meshgrid(a, b, g, indexing="ij"), axis=-1).reshape(-1, 3)
    return np.stack([wing.input_matrix(q) for q in Q])


def naive(B: np.ndarray) -> np.ndarray:
    n = 3
    base = closed_loop(as_linearization(np.eye(n)), mp_adrc(P, W0, BETA0, n=n))
    A = np.array(base.A)
    Cu = base.C[n : 2 * n, 2 * n :]
    out = np.empty(B.shape[0])
    for i in range(B.shape[0]):
        K = B[i] * BETA0
        np.linalg.svd(K, compute_uv=False)
        np.linalg.eigvals(K)
        A[n : 2 * n, 2 * n :] = B[i] @ Cu
        out[i] = np.linalg.eigvals(A).real.max()
    return out


def api(B: np.ndarray) -> np.ndarray:
    out = np.empty(B.shape[0])
    ctrl = mp_adrc(P, W0, BETA0, n=3)
    for i in range(B.shape[0]):
        theorem1(B[i], P, W0, BETA0)
        out[i] = closed_loop(as_linearization(B[i]), ctrl).max_real_part
    return out


def median_time(fn, *args) -> tuple[float, object]:
    ts, res = [], None
    for _ in range(REPEATS):
        t = time.perf_counter()
        res = fn(*args)
        ts.append(time.perf_counter() - t)
    return float(np.median(ts)), res


def main() -> None:
    B = envelope_B()
    N = B.shape[0]
    theorem1_batch(B[:10], P, W0, BETA0)  # warm up
    t_batch, res = median_time(lambda b: theorem1_batch(b, P, W0, BETA0), B)
    t_naive, mr = median_time(naive, B)
    t_api, mr_api = median_time(api, B[:N_API])
    t_api_N = t_api * N / N_API
    agree = float(np.max(np.abs(mr - res.max_real_part) / np.abs(res.max_real_part)))
    agree_api = float(np.max(np.abs(mr_api - res.max_real_part[:N_API]) / np.abs(res.max_real_part[:N_API])))
    print(
        f"machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
        f"numpy {np.__version__}, {os.cpu_count()} CPUs visible, BLAS threads 1"
    )
    print(f"N = {N} matrices B(q) (Sim 1 wing envelope), Table 2 gains, 24-state exact loop")
    print(
        f"batched  theorem1_batch          : {t_batch:8.3f} s  (target <= {TARGET_S} s: "
        f"{'met' if t_batch <= TARGET_S else 'MISSED'})"
    )
    print(f"naive loop, same numpy calls     : {t_naive:8.3f} s  ratio {t_naive / t_batch:5.1f}x")
    print(
        f"API loop theorem1 + closed_loop  : {t_api_N:8.3f} s  ratio {t_api_N / t_batch:5.1f}x "
        f"(timed on {N_API}, scaled)"
    )
    print(f"max relative difference of max Re(pole): naive {agree:.1e}, API {agree_api:.1e}")
    print(
        f"theorem holds on {res.theorem_holds.mean():.0%} of the grid, exact loop stable on "
        f"{res.stable.mean():.0%}; worst max Re(pole) {res.max_real_part.max():.4g} rad/s"
    )


if __name__ == "__main__":
    main()
