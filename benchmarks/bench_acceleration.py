"""Benchmark of the wing acceleration kernel (paper Eq. (2), aerodynamics on, 8 span points).

Run ``python benchmarks/bench_acceleration.py``.  Prints the median time per
call of :func:`mpadrc_gouvea2023.plant.kernels.wing_acceleration` called from a
numba-compiled loop (the way the simulation engine calls it), beside the
plain-numpy evaluation of the same function
(:func:`mpadrc_gouvea2023.plant.kernels.wing_acceleration_reference`), their ratio and
the 0.5 us target of issue 2.  Each numba figure is the median over
``REPEATS`` timed batches of ``N_CALLS`` calls on varying states (so nothing
is hoisted out of the loop); the result is accumulated and printed so that the
work cannot be optimised away.
"""

from __future__ import annotations

import platform
import time

import numba
import numpy as np

import mpadrc
from mpadrc_gouvea2023.plant import WingModel
from mpadrc_gouvea2023.plant.kernels import VARIANT_INDEX, wing_acceleration, wing_acceleration_reference

N_CALLS = 200_000
REPEATS = 15
N_NUMPY = 2_000
TARGET_NS = 500.0


@numba.njit(cache=True)
def _loop(states, prm, gl_x, gl_w, variant, out):
    # like a fixed-step engine: preallocated state buffers updated in place
    q = np.empty(3)
    qd = np.empty(3)
    tau = np.empty(3)
    wind = np.empty(3)
    acc = 0.0
    for k in range(states.shape[0]):
        for i in range(3):
            q[i] = states[k, i]
            qd[i] = states[k, 3 + i]
            tau[i] = states[k, 6 + i]
            wind[i] = states[k, 9 + i]
        wing_acceleration(q, qd, tau, wind, prm, gl_x, gl_w, variant, out)
        acc += out[0] + out[1] + out[2]
    return acc


def _states(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    s = np.empty((n, 12))
    s[:, 0:3] = rng.uniform(-0.8, 0.8, (n, 3))  # q (rad), inside the envelope
    s[:, 3:6] = rng.normal(0.0, 5.0, (n, 3))  # qd (rad/s)
    s[:, 6:9] = rng.normal(0.0, 0.05, (n, 3))  # tau (N m)
    s[:, 9:12] = rng.normal(0.0, 3.0, (n, 3))  # wind (m/s)
    return s


def bench(variant: str, aero: bool = True) -> tuple[float, float, float]:
    wing = WingModel.from_set("gouvea2023-sim1", variant=variant)
    if not aero:
        wing = wing.without_aero()
    args = wing.kernel_args()
    if args.prm[6] != float(aero) or args.gl_x.size != 8:
        raise RuntimeError("benchmark expects 8 span points and the requested aero switch")
    v = VARIANT_INDEX[variant]
    out = np.empty(3)
    states = _states(N_CALLS, seed=1)
    _loop(states[:10], args.prm, args.gl_x, args.gl_w, v, out)  # compile / load cache
    times = []
    sink = 0.0
    for _ in range(REPEATS):
        t0 = time.perf_counter_ns()
        sink += _loop(states, args.prm, args.gl_x, args.gl_w, v, out)
        times.append((time.perf_counter_ns() - t0) / N_CALLS)
    # the loop's own overhead (copying 12 numbers) is ~7 ns; now the numpy baseline
    small = states[:N_NUMPY]
    np_times = []
    for _ in range(3):
        t0 = time.perf_counter_ns()
        for s in small:
            sink += float(
                wing_acceleration_reference(s[0:3], s[3:6], s[6:9], s[9:12], args.prm, args.gl_x, args.gl_w, v).sum()
            )
        np_times.append((time.perf_counter_ns() - t0) / N_NUMPY)
    if not np.isfinite(sink):
        raise RuntimeError("non-finite benchmark result")
    return float(np.median(times)), float(np.min(times)), float(np.median(np_times))


@numba.njit
def _contract_loop(accel, states, n, n_wind, prm, out):
    # the plant contract: accel(q, qd, tau, t, wind, prm, out) -> status, passed as a first-class function
    q = np.empty(n)
    qd = np.empty(n)
    tau = np.empty(n)
    wind = np.zeros(n_wind)
    acc = 0.0
    for k in range(states.shape[0]):
        for i in range(n):
            q[i] = states[k, i]
            qd[i] = states[k, 3 + i]
            tau[i] = states[k, 6 + i]
        for i in range(n_wind):
            wind[i] = states[k, 9 + i]
        acc += accel(q, qd, tau, 0.0, wind, prm, out)
        for i in range(n):
            acc += out[i]
    return acc


def bench_contract(plant) -> tuple[float, float]:
    """Median and best ns per ``plant.kernel().accel`` call from a compiled loop (the engine's way)."""
    k = plant.kernel()
    out = np.empty(k.n)
    states = _states(N_CALLS, seed=1)
    _contract_loop(k.accel, states[:10], k.n, k.n_wind, k.prm, out)  # compile
    times = []
    sink = 0.0
    for _ in range(REPEATS):
        t0 = time.perf_counter_ns()
        sink += _contract_loop(k.accel, states, k.n, k.n_wind, k.prm, out)
        times.append((time.perf_counter_ns() - t0) / N_CALLS)
    if not np.isfinite(sink):
        raise RuntimeError("non-finite benchmark result")
    return float(np.median(times)), float(np.min(times))


def _arm_from_functions():
    """The two-link arm written as plain numpy functions (numba compiles them)."""
    p = mpadrc.params.PELICAN
    l1, lc1, lc2, m1, m2, i1, i2, g = p.l1_m, p.lc1_m, p.lc2_m, p.m1_kg, p.m2_kg, p.I1_kg_m2, p.I2_kg_m2, p.g_m_s2

    # arrays built with np.empty and filled: in numba, np.array of nested lists costs ~200 ns more per call
    def inertia(q):
        c2 = np.cos(q[1])
        M = np.empty((2, 2))
        M[0, 0] = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + i1 + i2
        M[0, 1] = M[1, 0] = m2 * (lc2**2 + l1 * lc2 * c2) + i2
        M[1, 1] = m2 * lc2**2 + i2
        return M

    def coriolis(q, qd):
        h = m2 * l1 * lc2 * np.sin(q[1])
        C = np.empty((2, 2))
        C[0, 0] = -h * qd[1]
        C[0, 1] = -h * (qd[0] + qd[1])
        C[1, 0] = h * qd[0]
        C[1, 1] = 0.0
        return C

    def gravity(q):
        g2 = m2 * lc2 * g * np.sin(q[0] + q[1])
        N = np.empty(2)
        N[0] = (m1 * lc1 + m2 * l1) * g * np.sin(q[0]) + g2
        N[1] = g2
        return N

    return mpadrc.MechanicalPlant.from_functions(
        2, inertia=inertia, coriolis=coriolis, gravity=gravity, name="arm (from_functions)"
    )


def main() -> None:
    print(
        f"machine: {platform.processor() or platform.machine()}, "
        f"python {platform.python_version()}, numba {numba.__version__}, "
        f"numpy {np.__version__}, one core"
    )
    print("wing_acceleration, 8 span points, gouvea2023-sim1 (target applies with aero on)")
    print()
    header = (
        f"{'variant':<22} {'numba ns/call':>14} {'(best)':>8} {'numpy ns/call':>14} "
        f"{'ratio':>8} {'target ns':>10} {'meets':>6}"
    )
    print(header)
    print("-" * len(header))
    for variant, aero in (("derived", True), ("appendix-a", True), ("derived", False)):
        t_nb, t_best, t_np = bench(variant, aero)
        label = variant + ("" if aero else " (aero off)")
        print(
            f"{label:<22} {t_nb:>14.1f} {t_best:>8.1f} {t_np:>14.0f} {t_np / t_nb:>7.0f}x "
            f"{TARGET_NS:>10.0f} {'yes' if t_nb <= TARGET_NS else 'NO':>6}"
        )

    print()
    print("numba: median (best) over batches of calls from a compiled loop; numpy: median of")
    print("wing_acceleration_reference (generated terms in pure Python, numpy aero, linalg.solve)")
    print()
    print("plant contract kernels (plant.kernel().accel passed to a compiled loop), same run:")
    rows = [
        ("wing sim1 derived", mpadrc.plant("wing")),
        ("two-link arm (from_symbolic)", mpadrc.plant("two-link-arm")),
        ("two-link arm (from_functions)", _arm_from_functions()),
        ("rigid body (from_symbolic)", mpadrc.plant("rigid-body")),
    ]
    header = f"{'plant':<32} {'ns/call':>10} {'(best)':>8}"
    print(header)
    print("-" * len(header))
    for label, plant in rows:
        med, best = bench_contract(plant)
        print(f"{label:<32} {med:>10.1f} {best:>8.1f}")


if __name__ == "__main__":
    main()
