"""Benchmark: one redraw of notebook 07's dashboard (:class:`mpadrc.plotting.interactive.TuningDashboard`)
per slider move, as the notebook's sliders do it (``update`` then ``render``: the new values' computation and
artist updates, then one PNG), on the Sim 1 wing at rest with the notebook's starting values.

Run ``python benchmarks/dashboard_redraw.py [--moves N]``.  Each slider (beta0, Ts, omega0, p) is moved N
times to fresh values around its start (seeded), alternating up and down, so every move really recomputes
what that slider affects (the root-locus cache never hits: each p/omega0 value is new).  Printed per slider:
the median and the spread (min-max) of the wall time of compute, draw and their sum, and the CPU time of the
sum (the machine is shared: wall time follows the load, CPU time much less), with the load average before and
after.  Target (issue 14): a redraw within a second.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

from mpadrc.plotting.interactive import TuningDashboard  # noqa: E402
from mpadrc_gouvea2023.wing import wing_linearization, wing_model  # noqa: E402

START = {"p": 80.0, "omega0": 3e4, "beta0": 1.0, "Ts": 1e-6}
TARGET_S = 1.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--moves", type=int, default=7, help="moves per slider (default 7)")
    args = ap.parse_args()
    rng = np.random.default_rng(14)
    load0 = os.getloadavg()
    lin = wing_linearization(wing_model("sim1"), np.zeros(3))
    t = time.perf_counter()
    dash = TuningDashboard(lin.B, lin.A1, lin.A0, b_range=(1e-3, 1e4), n_locus=16, **START)
    dash.render()
    t_init = time.perf_counter() - t
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"load average before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}")
    print(f"first build (layout, root locus, K) + first PNG: {t_init:.2f} s")
    print(
        f"{'slider':>7} | {'compute median (min-max) s':>27} | {'draw median (min-max) s':>24} | "
        f"{'total median (min-max) s':>25} | CPU median s | recomputed"
    )
    worst = 0.0
    for name in ("beta0", "Ts", "omega0", "p"):
        comp, draw, cpu, what = [], [], [], ""
        for k in range(args.moves):
            factor = 10.0 ** ((0.15 + 0.35 * rng.random()) * (1 if k % 2 == 0 else -1))
            value = START[name] * factor
            c0, w0 = time.process_time(), time.perf_counter()
            dash.update(**{name: value})
            w1 = time.perf_counter()
            dash.render()
            w2, c2 = time.perf_counter(), time.process_time()
            comp.append(w1 - w0)
            draw.append(w2 - w1)
            cpu.append(c2 - c0)
            what = ", ".join(dash.recomputed)
        tot = np.add(comp, draw)
        worst = max(worst, float(np.median(tot)))

        def fmt(x) -> str:
            return f"{np.median(x):.3f} ({np.min(x):.3f}-{np.max(x):.3f})"

        print(f"{name:>7} | {fmt(comp):>27} | {fmt(draw):>24} | {fmt(tot):>25} | {np.median(cpu):12.3f} | {what}")
        dash.update(**{name: START[name]})
    load1 = os.getloadavg()
    print(f"load average after: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")
    print(f"slowest slider's median redraw {worst:.2f} s (target {TARGET_S:.0f} s)")


if __name__ == "__main__":
    main()
