"""Benchmark: ``from_functions`` kernels with the user's arrays on the stack (``plants/_stack.py``) beside plain numba.

Run ``python benchmarks/bench_stack.py [--rounds 7] [--periods 200000] [--fresh 3]``.

Issue 20 asks that each piece of machinery be justified by a measurement
against the standard tool it replaces.  :mod:`mpadrc.plants._stack` rewrites
copies of a ``from_functions`` plant's ``inertia``/``coriolis``/``gravity``/
``external`` so that numba puts their fixed-shape float64 ``np.empty``/
``np.zeros``/``np.array`` results in the kernel's stack frame; the standard
tool it replaces is numba compiling the same functions as written (each call
heap-allocates its result).  The benchmark-only switch
``mpadrc.plants.mechanical._STACKIFY = False`` gives that plain-numba kernel
(same kernel text, same inlining, same engine loop).

Plants, all through :func:`mpadrc.sim.engine.simulate`:

* the two-link arm (Pelican set) from numpy functions filling ``np.empty``
  arrays and from ``np.array`` of nested lists (the functions of
  ``benchmarks/bench_engines.py``), MP-ADRC with 12 states, RK4,
  Ts = 10 us, sinusoidal reference, seeded noise;
* the 4-DOF underwater vehicle of ``benchmarks/bench_plant_cache.py``
  (``np.zeros`` filled, ``np.array`` of a list, a velocity-dependent
  ``external`` drag), MP-ADRC with 24 states, Ts = 1 ms, sinusoidal reference.

1. Throughput, in this process: each plant built twice (``cache=False``, so
   the build is the in-memory compile of its kernel), rewrite ON and OFF;
   all six run in **alternating** rounds of ``--periods`` periods (a plant's
   ON and OFF runs back to back, the order reversed every other round);
   median and range of periods/s, the ratio ON/OFF of the medians, the
   median and range of the per-round ratios, and the largest difference of
   the final ``q`` between ON and OFF.  The in-process build
   time (kernel compile and check) and first ``simulate`` (the engine loop's
   compile) of each are printed too.
2. Compile and cached start, ``--fresh`` rounds of fresh processes: per plant
   and per switch, a first process with an empty mpadrc cache (it compiles
   and writes the kernel module and the loop) and a second one with the same
   cache (it loads them); each reports its build and first-``simulate`` time.
   numba's cache of mpadrc's own functions is shared and warmed first, so the
   rows differ only by what the plant costs.

The load average is printed before and after each part (2 cores shared with
other jobs: only figures of the same run compare).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _child import load as _load  # noqa: E402  (benchmarks/ on the path first)
from _child import run_json_child  # noqa: E402

PLANTS = ("arm filled", "arm lists", "auv 4-dof")


def _spread(values: list[float], fmt: str = ",.0f") -> str:
    return f"{statistics.median(values):{fmt}} ({min(values):{fmt}} - {max(values):{fmt}})"


def _build(kind: str, stack: bool, auv_file: Path, cache: bool):
    """The plant ``kind`` (PLANTS) from functions, with the _stack rewrite ``stack`` ON or OFF."""
    from mpadrc.plants import mechanical

    mechanical._STACKIFY = stack
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if kind.startswith("arm"):
                from bench_engines import _arm_functions

                plant = _arm_functions(kind.split()[1], cache=cache)
            else:
                import importlib.util

                spec = importlib.util.spec_from_file_location(f"bench_stack_auv_{int(stack)}", auv_file)
                assert spec is not None and spec.loader is not None
                mod = importlib.util.module_from_spec(spec)
                spec.loader.exec_module(mod)
                os.environ.pop("BENCH_NO_CACHE", None)
                if not cache:
                    os.environ["BENCH_NO_CACHE"] = "1"
                plant = mod.make()
    finally:
        mechanical._STACKIFY = True
    return plant


def _case(kind: str):
    """``(controller, reference, Ts, simulate keywords)`` of the plant ``kind``."""
    import numpy as np

    from mpadrc.controllers import Actuator, mp_adrc
    from mpadrc.sim.references import SinusoidReference
    from mpadrc.sim.signals import WhiteNoise

    if kind.startswith("arm"):
        import mpadrc

        ref = SinusoidReference((0.3, 0.2), (0.5, 0.8), (0.0, 0.0), (0.5, 0.3))
        r0 = ref.evaluate(np.array([0.0]))
        ctrl = mp_adrc(20.0, 2000.0, 200.0 * np.diag(mpadrc.plant("two-link-arm").inertia(r0.r[0])))
        Ts, act = 1e-5, Actuator(50.0)
    else:
        ref = SinusoidReference((0.5, 0.4, 0.3, 0.4), (0.2, 0.15, 0.1, 0.05), (0.0,) * 4, (0.0, 0.0, 2.0, 0.0))
        r0 = ref.evaluate(np.array([0.0]))
        ctrl = mp_adrc(10.0, 400.0, 0.5 * np.array([36.0, 54.0, 60.0, 5.5]))  # 0.5 diag(M) at psi = 0
        Ts, act = 1e-3, Actuator(200.0)
    kw = dict(noise=WhiteNoise(1e-6, seed=1), Ts=Ts, actuator=act, q0=r0.r[0], qd0=r0.r_dot[0], record_every=1000)
    return ctrl, ref, Ts, kw


def throughput(rounds: int, periods: int, auv_file: Path) -> None:
    import numpy as np

    from mpadrc.sim.engine import simulate

    runs, build, first = {}, {}, {}
    for kind in PLANTS:
        ctrl, ref, Ts, kw = _case(kind)
        for stack in (True, False):
            name = f"{kind}, stack {'ON' if stack else 'OFF'}"
            t = time.perf_counter()
            plant = _build(kind, stack, auv_file, cache=False)
            build[name] = time.perf_counter() - t
            assert plant.compiled, name
            t = time.perf_counter()
            simulate(plant, ctrl, ref, duration=100 * Ts, **kw)
            first[name] = time.perf_counter() - t
            runs[name] = (plant, ctrl, ref, Ts, kw)
    rates: dict[str, list[float]] = {k: [] for k in runs}
    q_end = {}
    print(f"\n1. throughput: {rounds} alternating rounds of {periods:,} periods; load before: {_load()}")
    for r in range(rounds):
        order = list(runs) if r % 2 == 0 else list(reversed(runs))
        for name in order:
            plant, ctrl, ref, Ts, kw = runs[name]
            t = time.perf_counter()
            res = simulate(plant, ctrl, ref, duration=periods * Ts, **kw)
            rates[name].append(res.meta["steps"] / (time.perf_counter() - t))
            assert not res.diverged, name
            q_end[name] = res.q[-1]
    print(f"load after: {_load()}")
    print(f"{'':24}{'median periods/s (range)':>34}   build (compile)   first simulate")
    for name, r in rates.items():
        print(f"{name:24}{_spread(r):>34}   {build[name]:8.2f} s        {first[name]:6.2f} s")
    for kind in PLANTS:
        on, off = rates[f"{kind}, stack ON"], rates[f"{kind}, stack OFF"]
        dq = float(np.max(np.abs(q_end[f"{kind}, stack ON"] - q_end[f"{kind}, stack OFF"])))
        paired = [a / b for a, b in zip(on, off, strict=True)]  # the two runs of a round are back to back
        print(
            f"{kind}: ON / OFF = {statistics.median(on) / statistics.median(off):.2f}x of the medians "
            f"(slowest ON / fastest OFF {min(on) / max(off):.2f}x, "
            f"fastest ON / slowest OFF {max(on) / min(off):.2f}x); "
            f"per round {_spread(paired, '.2f')}x; final q differs by {dq:.1e}"
        )


def _child(kind: str, stack: bool, auv_file: Path) -> None:
    """One fresh process: build the plant (disk cache in $MPADRC_CACHE_DIR), simulate 100 periods, print times."""
    t0 = time.perf_counter()
    import mpadrc  # noqa: F401  (imports apart from the build)
    from mpadrc.sim.engine import simulate

    ctrl, ref, Ts, kw = _case(kind)
    t1 = time.perf_counter()
    plant = _build(kind, stack, auv_file, cache=True)
    t2 = time.perf_counter()
    res = simulate(plant, ctrl, ref, duration=100 * Ts, **kw)
    t3 = time.perf_counter()
    print(
        json.dumps(
            {
                "import": t1 - t0,
                "build": t2 - t1,
                "simulate": t3 - t2,
                "hit": bool(plant.cache_hit),
                "compiled": bool(plant.compiled),
                "diverged": bool(res.diverged),
            }
        )
    )


def _process(kind: str, stack: bool, auv_file: Path, cache: Path, numba_cache: Path) -> dict:
    env = dict(os.environ, MPADRC_CACHE_DIR=str(cache), NUMBA_CACHE_DIR=str(numba_cache), PYTHONWARNINGS="ignore")
    return run_json_child([__file__, "--child", kind, str(int(stack)), str(auv_file)], env)


def fresh(rounds: int, auv_file: Path, root: Path) -> None:
    numba_cache = root / "numba-shared"
    print(f"\n2. fresh processes, {rounds} rounds; load before: {_load()}")
    _process("arm filled", True, auv_file, root / "warm-up", numba_cache)  # mpadrc's own numba cache, shared
    rows: dict[str, list[dict]] = {}
    for r in range(rounds):
        for kind in PLANTS:
            for stack in (True, False) if r % 2 == 0 else (False, True):
                cache = root / f"cache-{r}-{kind.replace(' ', '_')}-{int(stack)}"
                for which in ("first", "second"):
                    got = _process(kind, stack, auv_file, cache, numba_cache)
                    assert got["compiled"] and not got["diverged"] and got["hit"] == (which == "second"), got
                    rows.setdefault(f"{kind}, stack {'ON' if stack else 'OFF'}, {which}", []).append(got)
                    print(
                        f"  round {r + 1} {kind:11} stack {'ON ' if stack else 'OFF'} {which:6}: build "
                        f"{got['build']:5.2f} s, first simulate {got['simulate']:5.2f} s, process {got['wall']:5.1f} s"
                        f" (import {got['import']:.1f}); load {_load()}",
                        flush=True,
                    )
    print(f"load after: {_load()}")
    print(f"{'':34}{'build median (range)':>24}  {'first simulate':>22}  {'process wall':>20}")
    for key, got in rows.items():
        print(
            f"{key:34}{_spread([g['build'] for g in got], '.2f'):>24}  "
            f"{_spread([g['simulate'] for g in got], '.2f'):>22}  {_spread([g['wall'] for g in got], '.1f'):>20}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7, help="alternating throughput rounds")
    ap.add_argument("--periods", type=int, default=200_000, help="controller periods per throughput run")
    ap.add_argument("--fresh", type=int, default=3, help="rounds of fresh processes (0: skip)")
    ap.add_argument("--child", nargs=3, metavar=("KIND", "STACK", "AUV_FILE"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child[0], bool(int(args.child[1])), Path(args.child[2]))
        return
    import numba
    import numpy as np
    from bench_plant_cache import _FUNCTIONS

    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}, "
        f"numba {numba.__version__}, numpy {np.__version__}"
    )
    with tempfile.TemporaryDirectory(prefix="bench-stack-") as tmp:
        root = Path(tmp)
        auv_file = root / "auv_functions.py"
        auv_file.write_text(_FUNCTIONS)
        os.environ["MPADRC_CACHE_DIR"] = str(root / "in-process")  # the engine's loops compiled here, not reused
        throughput(args.rounds, args.periods, auv_file)
        if args.fresh:
            fresh(args.fresh, auv_file, root)


if __name__ == "__main__":
    main()
