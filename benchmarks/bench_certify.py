"""Benchmark: the certificate of the workbench tuning over the Sim 1 wing with |beta| <= 45 deg, baseline vs this tree.

Run ``python benchmarks/bench_certify.py [--baseline REF]``.  The case of docs/theorem1.md ("Certified over the
working range"): :func:`mpadrc.linear.certify` of the workbench tuning (``analysis/sim1.toml``,
``[controllers.mp-adrc-workbench]``: p = 80, omega0 = 3e5, beta0 = diag(2.42, 2.32, 0.094)) on the nominal
Sim 1 wing (:func:`mpadrc_gouvea2023.wing.wing_inertia_enclosure`), alpha in [-pi, pi], |beta| <= 45 deg,
gamma in [-pi/2, pi/2], budget 100 000 cells.

Both runs happen here, one after the other, each in a fresh interpreter: the baseline is the ``src`` tree of
git ref ``REF`` (default ``main``, extracted with ``git archive`` into a temporary directory), the other is this
working tree's ``src``.  Each prints its wall time, its cells and its verdict.  Target (issue 19): this tree no
slower than the baseline.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from io import BytesIO
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASE = r"""
import json, math, time
import numpy as np
from mpadrc.linear import certify
from mpadrc_gouvea2023.wing import wing_inertia_enclosure
enc = wing_inertia_enclosure("sim1")
b = math.radians(45.0)
t0 = time.perf_counter()
c = certify(enc, 80.0, 3e5, [2.42, 2.32, 0.094], q_lo=[-math.pi, -b, -math.pi / 2], q_hi=[math.pi, b, math.pi / 2],
            max_cells=100000)
dt = time.perf_counter() - t0
dec = getattr(c, "decision", None)
print(json.dumps({"seconds": dt, "cells": c.n_cells, "certified": c.certified, "proved_by": c.proved_by,
                  "decision": None if dec is None else dec.status}))
"""


def run(src: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", CASE], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="main", help="git ref of the baseline (default main)")
    args = ap.parse_args()
    blob = subprocess.run(
        ["git", "-C", str(ROOT), "archive", args.baseline, "src"], capture_output=True, check=True
    ).stdout
    with tempfile.TemporaryDirectory() as tmp:
        with tarfile.open(fileobj=BytesIO(blob)) as tar:
            tar.extractall(tmp, filter="data")
        base = run(Path(tmp) / "src")
    this = run(ROOT / "src")
    print(f"workbench tuning, Sim 1 wing, |beta| <= 45 deg (machine load: {os.getloadavg()[0]:.1f}):")
    for label, r in ((f"baseline ({args.baseline})", base), ("this tree", this)):
        print(
            f"  {label:<18} {r['seconds']:7.1f} s  {r['cells']:>6} cells  certified {r['certified']}  "
            f"decision {r['decision']}  by test {r['proved_by']}"
        )
    print(f"  ratio this / baseline: {this['seconds'] / base['seconds']:.2f}")


if __name__ == "__main__":
    main()
