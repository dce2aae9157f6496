"""Benchmark: the full nonlinear closed loop, engine vs python-control (issue: engine speed).

Run: ``python benchmarks/bench_simulation.py``.  Prints the engine's median
controller periods per second on the paper study's ``wing-bench`` scenario (Sim 1 wing with aerodynamics, constant wind,
seeded noise, MP-ADRC, RK4 with one substep, Ts = 1 us), the same loop run by
``control.input_output_response`` in the same process, their ratio, and the
largest difference in q between the two (they compute the same numbers).
The first-call (compile or cache-load) time is reported apart; the loop is
compiled once per plant kernel into a generated module cached on disk
(docs/simulation.md), so a second process loads it.  The previous engine's
figures beside this one, alternating: ``bench_engines.py``.
"""

import json
import os
import platform
import subprocess
import sys
import tempfile
import warnings

from mpadrc.sim.bench import run_benchmark


def main() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        r = run_benchmark(scenario="wing-bench", duration=0.2, repeats=7, pc_steps=3000)
    print(f"machine: {platform.machine()}, python {platform.python_version()}, one core")
    print(f"{'':28}{'periods/s':>14}{'target':>12}")
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"{'engine (median of 7)':28}{r.steps_per_second:14,.0f}{500_000:12,}")
    print(f"{'python-control interconnect':28}{r.python_control_steps_per_second:14,.0f}")
    print(
        f"speedup {r.speedup_vs_python_control:.0f}x (target >= 150x); "
        f"max |q| difference {r.max_abs_q_difference:.1e} rad over {r.python_control_steps} periods"
    )
    print(f"first call in this process: {r.compile_s:.2f} s")
    # a fresh process loads the cached compilation
    code = (
        "import time; t=time.perf_counter(); from mpadrc.sim.bench import _setup, _start; "
        "from mpadrc.sim.engine import simulate; w,_,c,ref,wi,_,n,act,Ts=_setup('wing-bench', None); "
        "q0,qd0=_start(ref); "
        "simulate(w,c,ref,wind=wi,noise=n,Ts=Ts,duration=10*Ts,q0=q0,qd0=qd0,actuator=act); "
        "print(time.perf_counter()-t)"
    )
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, MPADRC_CACHE_DIR=cache)
        cold = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
        warm = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    print(f"fresh process, empty caches (imports + compile):      {float(cold.stdout):.2f} s")
    print(f"fresh process, cache filled by the previous one:      {float(warm.stdout):.2f} s")
    print(json.dumps({"runs": r.steps_per_second_runs}))


if __name__ == "__main__":
    main()
