"""Benchmark: the any-n engine beside the previous (wing-only) engine, and the two-link arm beside the wing.

Run::

    python benchmarks/bench_engines.py [--baseline-src DIR] [--rounds 7]

``--baseline-src`` is the ``src`` folder of another checkout (e.g. an export of
the commit before the any-n engine: ``git archive fb7c7ed src | tar -x -C /tmp/base``).
Both engines run the ``mpadrc bench --scenario wing-bench`` loop (Sim 1 wing, aerodynamics, constant
wind, seeded noise, MP-ADRC, RK4 with one substep, Ts = 1 us, 2e5 periods per
run) in two warmed-up worker processes, **alternating** run by run so both see
the same machine load; the script prints medians, ranges and the load average.

Then, in this process and also alternating: the wing loop, the built-in
two-link arm (``MechanicalPlant.from_symbolic``), the same arm from plain
numpy functions (``from_functions``, compiled by numba) and, briefly, a
``from_functions`` arm that numba cannot compile (plain-Python fallback).
The arm runs MP-ADRC (12 states) at Ts = 10 us with a sinusoidal reference
and seeded noise; ``from_functions`` is timed with functions that fill
``np.empty`` arrays and with functions that build ``np.array`` from nested
lists. Last, the first-call time of a fresh process with empty caches
(``MPADRC_CACHE_DIR`` and ``NUMBA_CACHE_DIR`` in a temporary folder) and of
the next process, which loads the compiled loop from disk.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src"

WORKER = r"""
import sys, time, warnings
warnings.simplefilter("ignore")
import numpy as np
import mpadrc
from mpadrc.controllers import Actuator, mp_adrc
from mpadrc.sim.engine import simulate
from mpadrc.sim.signals import ConstantWind, WhiteNoise
try:
    from mpadrc_gouvea2023.plant import WingModel, default_flapping
except ImportError:  # a tree from before the wing moved into the study package
    from mpadrc import WingModel
    from mpadrc.sim.references import default_flapping
wing = WingModel.from_set("gouvea2023-sim1")
ctrl = mp_adrc(80.0, 3e4, [7.4, 7.1, 0.29])
ref = default_flapping(); r0 = ref.evaluate(np.array([0.0]))
kw = dict(wind=ConstantWind((2.0, 0.0, 0.0)), noise=WhiteNoise(1e-5, seed=1), Ts=1e-6, actuator=Actuator(30.0),
          q0=r0.r[0], qd0=r0.r_dot[0], record_every=1000)
simulate(wing, ctrl, ref, duration=1e-4, **kw)
print("ready", flush=True)
for line in sys.stdin:
    t = time.perf_counter()
    res = simulate(wing, ctrl, ref, duration=0.2, **kw)
    print(res.meta["steps"] / (time.perf_counter() - t), flush=True)
"""


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _spread(rates: list[float]) -> str:
    return f"{statistics.median(rates):11,.0f}  ({min(rates):,.0f} - {max(rates):,.0f})"


def compare_engines(baseline_src: Path, rounds: int) -> None:
    workers = {}
    for name, src in (("previous engine", baseline_src), ("this engine", SRC)):
        env = dict(os.environ, PYTHONPATH=str(src))
        p = subprocess.Popen(
            [sys.executable, "-c", WORKER], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env
        )
        workers[name] = p
    for p in workers.values():
        assert p.stdout.readline().strip() == "ready"
    rates: dict[str, list[float]] = {k: [] for k in workers}
    print(f"\nwing loop, previous vs this engine, {rounds} alternating runs of 2e5 periods; load before: {_load()}")
    for _ in range(rounds):
        for name, p in workers.items():
            p.stdin.write("run\n")
            p.stdin.flush()
            rates[name].append(float(p.stdout.readline()))
    for p in workers.values():
        p.stdin.close()
        p.wait()
    print(f"{'':18}{'median periods/s':>17}  (range)")
    for name, r in rates.items():
        print(f"{name:18}{_spread(r)}")
    ratio = statistics.median(rates["this engine"]) / statistics.median(rates["previous engine"])
    print(f"ratio this/previous: {ratio:.3f}; load after: {_load()}")


def _arm_functions(style: str, **options):
    """The two-link arm of mpadrc.plants.arm written as numpy functions (Spong et al. 2006, Sec. 7.4.2).

    ``style``: ``"filled"`` (arrays from ``np.empty`` filled entry by entry), ``"lists"`` (``np.array`` of
    nested lists, the way one writes it on paper) or ``"python"`` (reads a dict global: numba cannot compile it).
    ``options``: more keywords of ``MechanicalPlant.from_functions`` (``cache=False``).
    """
    from mpadrc.params import PELICAN as P
    from mpadrc.plants.mechanical import MechanicalPlant

    l1, lc1, lc2, m1, m2, I1, I2, g = (P.l1_m, P.lc1_m, P.lc2_m, P.m1_kg, P.m2_kg, P.I1_kg_m2, P.I2_kg_m2, P.g_m_s2)
    table = {"m2": m2}

    def inertia_filled(q):
        M = np.empty((2, 2))
        c2 = np.cos(q[1])
        M[0, 0] = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
        M[0, 1] = m2 * (lc2**2 + l1 * lc2 * c2) + I2
        M[1, 0] = M[0, 1]
        M[1, 1] = m2 * lc2**2 + I2
        return M

    def coriolis_filled(q, qd):
        C = np.empty((2, 2))
        h = -m2 * l1 * lc2 * np.sin(q[1])
        C[0, 0] = h * qd[1]
        C[0, 1] = h * (qd[0] + qd[1])
        C[1, 0] = -h * qd[0]
        C[1, 1] = 0.0
        return C

    def gravity_filled(q):
        N = np.empty(2)
        s12 = np.sin(q[0] + q[1])
        N[0] = (m1 * lc1 + m2 * l1) * g * np.sin(q[0]) + m2 * lc2 * g * s12
        N[1] = m2 * lc2 * g * s12
        return N

    def inertia(q):
        c2 = np.cos(q[1])
        m12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
        return np.array(
            [[m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2, m12], [m12, m2 * lc2**2 + I2]]
        )

    def coriolis(q, qd):
        h = -m2 * l1 * lc2 * np.sin(q[1])
        return np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])

    def gravity(q):
        a = (m1 * lc1 + m2 * l1) * g * np.sin(q[0]) + m2 * lc2 * g * np.sin(q[0] + q[1])
        return np.array([a, m2 * lc2 * g * np.sin(q[0] + q[1])])

    def gravity_py(q):
        mm = table["m2"]
        a = (m1 * lc1 + mm * l1) * g * np.sin(q[0]) + mm * lc2 * g * np.sin(q[0] + q[1])
        return np.array([a, mm * lc2 * g * np.sin(q[0] + q[1])])

    fns = {
        "filled": (inertia_filled, coriolis_filled, gravity_filled),
        "lists": (inertia, coriolis, gravity),
        "python": (inertia, coriolis, gravity_py),
    }[style]
    return MechanicalPlant.from_functions(
        2,
        inertia=fns[0],
        coriolis=fns[1],
        gravity=fns[2],
        name=f"two-link-arm (functions, {style})",
        axis_names=("shoulder", "elbow"),
        **options,
    )


def compare_plants(rounds: int) -> None:
    import mpadrc
    from mpadrc.controllers import Actuator, mp_adrc
    from mpadrc.sim.engine import simulate
    from mpadrc.sim.references import SinusoidReference
    from mpadrc.sim.signals import ConstantWind, WhiteNoise
    from mpadrc_gouvea2023.plant import WingModel, default_flapping

    wing = WingModel.from_set("gouvea2023-sim1")
    wref = default_flapping()
    w0 = wref.evaluate(np.array([0.0]))
    wkw = dict(
        wind=ConstantWind((2.0, 0.0, 0.0)),
        noise=WhiteNoise(1e-5, seed=1),
        Ts=1e-6,
        actuator=Actuator(30.0),
        q0=w0.r[0],
        qd0=w0.r_dot[0],
        record_every=1000,
    )
    wctrl = mp_adrc(80.0, 3e4, [7.4, 7.1, 0.29])
    arm_sym = mpadrc.plant("two-link-arm")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        arm_fill = _arm_functions("filled")
        arm_lists = _arm_functions("lists")
        arm_py = _arm_functions("python")
    aref = SinusoidReference((0.3, 0.2), (0.5, 0.8), (0.0, 0.0), (0.5, 0.3))
    a0 = aref.evaluate(np.array([0.0]))
    M0 = arm_sym.inertia(a0.r[0])
    actrl = mp_adrc(20.0, 2000.0, 200.0 * np.diag(M0))  # per-axis loop gain ~200 rad/s
    akw = dict(
        noise=WhiteNoise(1e-6, seed=1), Ts=1e-5, actuator=Actuator(50.0), q0=a0.r[0], qd0=a0.r_dot[0], record_every=1000
    )
    runs = {
        "wing (derived, aero)": lambda d: simulate(wing, wctrl, wref, duration=d * 1e-6, **wkw),
        "arm from_symbolic": lambda d: simulate(arm_sym, actrl, aref, duration=d * 1e-5, **akw),
        "arm from_functions": lambda d: simulate(arm_fill, actrl, aref, duration=d * 1e-5, **akw),
        "arm from_functions lists": lambda d: simulate(arm_lists, actrl, aref, duration=d * 1e-5, **akw),
    }
    first = {}
    for name, fn in runs.items():
        t = time.perf_counter()
        fn(100)
        first[name] = time.perf_counter() - t
    rates: dict[str, list[float]] = {k: [] for k in runs}
    print(f"\nplants in this engine, {rounds} alternating runs of 2e5 periods; load before: {_load()}")
    for _ in range(rounds):
        for name, fn in runs.items():
            t = time.perf_counter()
            res = fn(200_000)
            assert not res.diverged, name
            rates[name].append(res.meta["steps"] / (time.perf_counter() - t))
    print(f"{'':26}{'median periods/s':>17}  (range)   first call in this process")
    for name, r in rates.items():
        print(f"{name:26}{_spread(r)}   {first[name]:.2f} s")
    wing_med = statistics.median(rates["wing (derived, aero)"])
    sym_med = statistics.median(rates["arm from_symbolic"])
    fun_med = statistics.median(rates["arm from_functions"])
    lists_med = statistics.median(rates["arm from_functions lists"])
    print(
        f"arm from_symbolic / wing: {sym_med / wing_med:.2f}   from_symbolic / from_functions: "
        f"{sym_med / fun_med:.2f} (np.empty filled), {sym_med / lists_med:.2f} (np.array of lists)"
    )
    t = time.perf_counter()
    res = simulate(arm_py, actrl, aref, duration=2000 * 1e-5, **akw)
    slow = res.meta["steps"] / (time.perf_counter() - t)
    print(
        f"arm from_functions, Python fallback (compiled={res.meta['compiled']}): {slow:,.0f} periods/s "
        f"({sym_med / slow:,.0f}x slower than from_symbolic); load after: {_load()}"
    )


FRESH = r"""
import time, warnings, sys
warnings.simplefilter("ignore")
t = time.perf_counter()
import numpy as np, mpadrc
from mpadrc.controllers import Actuator, mp_adrc
from mpadrc.sim.engine import simulate
from mpadrc_gouvea2023.plant import WingModel
which = sys.argv[1]
if which == "wing":
    plant, ctrl = WingModel.from_set("gouvea2023-sim1"), mp_adrc(80.0, 3e4, [7.4, 7.1, 0.29])
else:
    plant = mpadrc.plant("two-link-arm")
    ctrl = mp_adrc(20.0, 2000.0, 200.0 * np.diag(plant.inertia(np.zeros(2))))
simulate(plant, ctrl, Ts=1e-5, duration=1e-4, actuator=Actuator(30.0))
print(time.perf_counter() - t)
"""


def fresh_processes(baseline_src: Path | None) -> None:
    print(f"\nfresh processes (imports + plant + compile or cache load); load before: {_load()}")
    cases = [("wing", SRC, "wing"), ("arm", SRC, "arm")]
    if baseline_src is not None:
        cases.insert(0, ("wing, previous engine", baseline_src, "wing"))
    for label, src, which in cases:
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, PYTHONPATH=str(src), MPADRC_CACHE_DIR=cache, NUMBA_CACHE_DIR=cache)
            out = []
            for _ in range(2):
                r = subprocess.run(
                    [sys.executable, "-c", FRESH, which], capture_output=True, text=True, check=True, env=env
                )
                out.append(float(r.stdout.strip().splitlines()[-1]))
        print(f"{label:22} empty caches: {out[0]:6.2f} s   next process (caches on disk): {out[1]:5.2f} s")
    print(f"load after: {_load()}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline-src", type=Path, help="src folder of the engine to compare with")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--skip-fresh", action="store_true", help="skip the fresh-process compile timings")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}")
    if args.baseline_src is not None:
        compare_engines(args.baseline_src, args.rounds)
    compare_plants(max(args.rounds, 5))
    if not args.skip_fresh:
        fresh_processes(args.baseline_src)


if __name__ == "__main__":
    main()
