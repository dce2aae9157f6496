"""Benchmark: campaign throughput with 1 and 2 local workers, and the per-run overhead of the Dask path.

Run: ``python benchmarks/bench_campaign.py [--repeats 3] [--runs 30]``.

1. Throughput: ``analysis/campaign-sim1.toml`` (20 ms runs of the full nonlinear loop, Ts = 0.2 us, plus
   the exact and sampled linear verdicts) with ``--runs`` samples x 2 controllers, on a warmed-up local
   process pool of 1 and of 2 workers (pool start-up and numba cache loads are excluded: they are paid
   once per campaign, not per run).  Median of ``--repeats``.  Target (issue 7): >= 1.7x from 1 to 2.
2. Dask overhead: near-empty runs (10 controller periods) of ``analysis/campaign-quick.toml``, called
   directly in this process (the baseline) and through a Dask ``LocalCluster`` on loopback (one worker
   process, one thread, warmed up).  Overhead per run = Dask wall time per run minus the direct call's;
   both the pipelined figure (what a campaign sees) and one-at-a-time round-trip latency.  Target: < 20 ms.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # as in the pool's workers
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

from mpadrc.campaign import LocalBackend, load_campaign_study, run_campaign  # noqa: E402
from mpadrc.campaign.execute import context_for, run_one  # noqa: E402
from mpadrc.campaign.plan import plan_runs  # noqa: E402
from mpadrc.config import analysis_dir, bundled_file  # noqa: E402

ROOT = analysis_dir()  # the bundled files (package data)


def throughput(runs: int, repeats: int) -> tuple[float, float]:
    """Median runs/s with 1 and with 2 workers; the two pools alternate so both see the same machine load."""
    study = load_campaign_study(bundled_file("campaign-sim1")).with_runs(runs)
    warm = load_campaign_study(bundled_file("campaign-quick"))
    rates: dict[int, list[float]] = {1: [], 2: []}
    with LocalBackend(1) as be1, LocalBackend(2) as be2:
        for be in (be1, be2):
            run_campaign(warm.with_runs(2 * be.workers), backend=be)  # start-up, imports, numba cache
        for _ in range(repeats):
            for be in (be1, be2):
                t = time.perf_counter()
                res = run_campaign(study, backend=be)
                rates[be.workers].append(len(res.records) / (time.perf_counter() - t))
    return statistics.median(rates[1]), statistics.median(rates[2])


def dask_overhead(n: int, repeats: int) -> tuple[float, float, float]:
    """Per-run seconds: direct call, Dask pipelined, Dask one at a time (alternating, medians)."""
    from dataclasses import replace

    from distributed import Client, LocalCluster

    from mpadrc.campaign import DaskBackend

    quick = load_campaign_study(bundled_file("campaign-quick"))
    study = replace(quick, duration=10 * quick.Ts).with_runs(max(1, n // quick.configurations_per_sample))
    ctx, specs = context_for(study), plan_runs(study)
    direct, piped, lat = [], [], []
    with (
        LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1"
        ) as cluster,
        Client(cluster, set_as_default=False) as client,
    ):
        be = DaskBackend(client)
        list(be.run(ctx, specs[:6]))  # warm up the worker (imports, numba cache)
        for s in specs[:6]:
            run_one(ctx, s)
        for _ in range(repeats):
            t = time.perf_counter()
            for s in specs:
                run_one(ctx, s)
            direct.append((time.perf_counter() - t) / len(specs))
            t = time.perf_counter()
            res = run_campaign(study, backend=be)
            piped.append((time.perf_counter() - t) / len(res.records))
            for s in specs[:20]:
                t = time.perf_counter()
                client.submit(run_one, ctx, s, pure=False).result()
                lat.append(time.perf_counter() - t)
    return statistics.median(direct), statistics.median(piped), statistics.median(lat)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--runs", type=int, default=15, help="Monte Carlo samples (x 2 controllers) per timing")
    ap.add_argument("--dask-runs", type=int, default=150)
    a = ap.parse_args()
    print(
        f"machine: {platform.machine()}, python {platform.python_version()}, "
        f"{len(os.sched_getaffinity(0))} cores, load average {os.getloadavg()[0]:.1f} at start "
        "(other jobs on the machine lower every figure)"
    )
    r1, r2 = throughput(a.runs, a.repeats)
    st = load_campaign_study(bundled_file("campaign-sim1"))
    print(
        f"\nthroughput, campaign-sim1 ({2 * a.runs} runs of {st.duration * 1e3:g} ms at Ts = {st.Ts * 1e6:g} us), "
        f"median of {a.repeats}"
    )
    print(f"{'':22}{'runs/s':>10}{'speed-up':>10}{'target':>10}")
    print(f"{'1 worker (baseline)':22}{r1:10.2f}{1.0:10.2f}{'':>10}")
    print(f"{'2 workers':22}{r2:10.2f}{r2 / r1:10.2f}{'>= 1.70':>10}")
    d, p, lat = dask_overhead(a.dask_runs, a.repeats)
    print(f"\nDask per-run overhead, near-empty runs (10 periods), median of {a.repeats}")
    print(f"{'':34}{'ms/run':>10}{'overhead':>10}{'target':>10}")
    print(f"{'direct call (baseline)':34}{1e3 * d:10.2f}{'':>10}{'':>10}")
    print(f"{'Dask LocalCluster, pipelined':34}{1e3 * p:10.2f}{1e3 * (p - d):10.2f}{'< 20':>10}")
    print(f"{'Dask LocalCluster, one at a time':34}{1e3 * lat:10.2f}{1e3 * (lat - d):10.2f}{'':>10}")
    print(f"load average at the end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
