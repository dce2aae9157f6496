"""What the benchmarks share: the fresh-process runner of those that time whole processes (``bench_plant_cache.py``,
``bench_stack.py``: run a child, time its wall clock, read the JSON object its last line prints), the calibrated
per-call timer of those that time one call (``bench_schema.py``, ``bench_typeset.py``) and the load line."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any


def load() -> str:
    """The 1, 5 and 15 minute load averages, as printed beside every figure (the machine may be shared)."""
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def run_json_child(args: Sequence[str], env: Mapping[str, str], timeout: float = 1800) -> dict[str, Any]:
    """Run ``python ARGS...`` with ``env``; the dict its last stdout line prints (JSON), with ``wall`` (s) added.

    Raises RuntimeError with the end of the child's stderr when it exits non-zero.
    """
    t = time.perf_counter()
    run = subprocess.run([sys.executable, *args], env=dict(env), capture_output=True, text=True, timeout=timeout)
    wall = time.perf_counter() - t
    if run.returncode != 0:
        raise RuntimeError(f"child failed:\n{run.stderr[-3000:]}")
    out = json.loads(run.stdout.strip().splitlines()[-1])
    out["wall"] = wall
    return out


def per_call(fn: Callable[[], Any], repeats: int) -> list[float]:
    """Seconds per call of ``fn``: ``repeats`` repeats of a loop calibrated to >= 20 ms."""
    fn()
    number = 1
    while True:
        t = time.perf_counter()
        for _ in range(number):
            fn()
        dt = time.perf_counter() - t
        if dt >= 0.02 or number >= 1 << 16:
            break
        number *= 4
    out = [dt / number]
    for _ in range(repeats - 1):
        t = time.perf_counter()
        for _ in range(number):
            fn()
        out.append((time.perf_counter() - t) / number)
    return out
