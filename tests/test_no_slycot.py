"""The project never imports slycot, and its numerics are the same whether slycot can be imported or not.

python-control probes for slycot when it is imported (``try: from slycot import ...``) and reaches
it later only through optional paths (``slycot_check()`` in Lyapunov/Riccati solvers, ``minreal``,
``balred``, MIMO ``ss2tf``...).  A subprocess installs a meta-path finder on ``slycot``: during the
imports it only counts and answers ImportError (the probe); then it turns strict -- every later
attempt is recorded with its stack and raises -- and the key computations run (Theorem 1 verdict,
exact and interconnected loops, sampled loop, a nonlinear simulation, a campaign run).  The digest
of their numbers must equal the digest of the same script with ``sys.modules['slycot'] = None`` and
with nothing blocked, and no strict-phase attempt may occur.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

SCRIPT = textwrap.dedent(r"""
    import hashlib, importlib.abc, json, sys, traceback, warnings
    mode = sys.argv[1]
    attempts = {"probe": 0, "strict": []}

    class Block(importlib.abc.MetaPathFinder):
        strict = False
        def find_spec(self, name, path=None, target=None):
            if name == "slycot" or name.startswith("slycot."):
                if self.strict:
                    attempts["strict"].append("".join(traceback.format_stack(limit=8)))
                    raise RuntimeError(f"slycot imported after start-up: {name}")
                attempts["probe"] += 1
                raise ImportError(f"blocked: {name}")
            return None

    block = Block()
    if mode == "finder":
        sys.meta_path.insert(0, block)
    elif mode == "none":
        sys.modules["slycot"] = None

    import numpy as np
    import control
    import mpadrc.linear as lin
    from mpadrc.controllers import mp_adrc
    from mpadrc.campaign import load_campaign_study
    from mpadrc.campaign.execute import context_for, run_one
    from mpadrc.campaign.plan import plan_runs
    from mpadrc.sim.scenario import load_scenario

    if mode == "finder":
        import control.exception
        control.exception.slycot_installed = None   # any later slycot_check() must import again
        block.strict = True

    h = hashlib.sha256()
    def add(*arrays):
        for a in arrays:
            h.update(np.ascontiguousarray(np.asarray(a, dtype=complex)).tobytes())

    warnings.simplefilter("ignore")
    B = [[1352.0, 0, 0], [0, 1407.0, 0], [0, 0, 34914.0]]
    v = lin.verdict(B, 80.0, 3e4, [7.4, 7.1, 0.29], Ts=1e-6, A0=np.diag([1.0, -2.0, 3.0]))
    add(v.exact.poles, v.sampled.eigenvalues, *[m.roots for m in v.polynomials.values()])
    plant = lin.as_linearization(B)
    ic = lin.loop.closed_loop_interconnect(plant, mp_adrc(80.0, 3e4, 5000.0, n=3))
    add(ic.A, ic.B, ic.C, ic.D)
    ctrl = mp_adrc(80.0, 3e4, 5000.0, n=3)
    d = ctrl.discretize(1e-6, "zoh")
    add(d.Ad, d.Bd, ctrl.ss().A)
    scen = load_scenario("sim1")
    res = scen.run("mp-adrc-workbench", duration=2e-3)
    add(res.q, res.tau)
    study = load_campaign_study("quick")
    rec = run_one(context_for(study), plan_runs(study)[0])
    h.update(json.dumps(rec.as_dict(), sort_keys=True).encode())
    print(json.dumps({"digest": h.hexdigest(), "status": rec.status, "probe": attempts["probe"],
                      "strict": attempts["strict"], "slycot_check": bool(control.slycot_check())
                      if mode == "plain" else None}))
""")


def _run(mode: str) -> dict:
    proc = subprocess.run([sys.executable, "-c", SCRIPT, mode], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_source_never_imports_slycot():
    pattern = re.compile(r"^\s*(import\s+slycot|from\s+slycot\b)|importlib\.import_module\(\s*['\"]slycot", re.M)
    offenders = [str(p) for p in SRC.rglob("*.py") if pattern.search(p.read_text(encoding="utf-8"))]
    assert offenders == []


@pytest.fixture(scope="module")
def runs():
    return {mode: _run(mode) for mode in ("finder", "none", "plain")}


def test_no_slycot_path_is_reached_after_start_up(runs):
    finder = runs["finder"]
    assert finder["strict"] == [], finder["strict"][0] if finder["strict"] else ""
    assert finder["probe"] >= 1  # python-control did probe at import time: the finder was active
    assert finder["status"] == "ok"


def test_numerics_identical_with_slycot_blocked_absent_or_left_alone(runs):
    assert runs["finder"]["digest"] == runs["none"]["digest"] == runs["plain"]["digest"]
    # slycot is not installed here; if it ever is, the digests above still have to agree
    assert isinstance(runs["plain"]["slycot_check"], bool)
