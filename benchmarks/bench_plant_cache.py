"""Benchmark: start-up of a fresh process with a ``from_functions`` plant (first, second run), beside ``from_symbolic``.

Run ``python benchmarks/bench_plant_cache.py [--runs 3] [--duration 0.2]``.

Issue 23 (item 9): a plant built with ``MechanicalPlant.from_functions`` was compiled by numba again in every
process (40-50 s per command for a 4-DOF underwater vehicle), while a ``from_symbolic`` plant is generated into
a module in :func:`mpadrc.plants.mechanical.cache_dir` and loaded from numba's cache by later processes.

The plant is a small underwater vehicle, four degrees of freedom ``q = (x, y, z, psi)`` (earth-fixed surge and
sway position, depth, yaw), written in a plant file with a factory, the user route of ``mpadrc simulate --plant
FILE.py:FACTORY`` (:func:`mpadrc.config.plant_spec.plant_from_spec`):

* rigid-body mass plus added mass in the body frame, ``M_b = diag(m - X_udot, m - Y_vdot, m - Z_wdot, I_z -
  N_rdot)`` (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, Wiley 2011, Sec. 6.3 and
  Eq. (6.48)), seen in earth coordinates as ``M(q) = J(psi) M_b J(psi)^T`` with ``J`` the yaw rotation of the
  horizontal plane (Fossen 2011, Sec. 7.5: ``M* = J^-T M J^-1`` with ``J`` orthogonal);
* ``C(q, qd)`` from the Christoffel symbols of that ``M(q)`` (only ``dM/dpsi`` is non-zero: ``C_kj = d_kj
  psi'/2``, ``C_k3 = sum_i d_ki q'_i/2``, ``C_3j = -sum_i d_ij q'_i/2`` for ``k, j`` in the plane, ``d =
  dM/dpsi``), so ``Mdot - 2C`` is skew-symmetric;
* ``N = (0, 0, W - B, 0)`` (net weight);
* the external force: linear plus quadratic drag in the body frame, ``-D_l nu - D_q |nu| nu`` with ``nu = J^T
  q'``, turned back into earth coordinates (Fossen 2011, Sec. 6.4, Eq. (6.59)-(6.60)), velocity-dependent.

The same plant is written twice: with numpy functions (``from_functions``) and in sympy (``from_symbolic``, the
baseline of what caching achieves). Each round, for each form, two fresh processes run one after the other with
an empty cache folder (``MPADRC_CACHE_DIR``): the first fills the cache, the second finds it. Each process
imports mpadrc, builds the plant through ``plant_from_spec("FILE.py:make")`` and runs a short
``mpadrc.simulate`` (MP-ADRC, Ts = 1 ms); the parent measures the wall time of the whole process; the child
reports the split (import, build, simulate) and ``plant.cache_hit``. A third row, ``from_functions`` with
``cache=False`` (the in-memory compile of every process), is measured where the installed mpadrc has that option.
The median and range over the rounds, and the load average before and after, are printed (the machine may be
shared: compare only figures of the same run).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import textwrap
from pathlib import Path

from _child import load as _load
from _child import run_json_child

_COMMON = '''\
"""A 4-DOF underwater vehicle (benchmarks/bench_plant_cache.py docstring)."""
import os

import numpy as np

MASS = 30.0  # kg
XUD, YVD, ZWD, NRD = -6.0, -24.0, -30.0, -2.0  # added mass (kg, kg, kg, kg m^2)
IZ = 3.5  # kg m^2
A, B, H, R = MASS - XUD, MASS - YVD, MASS - ZWD, IZ - NRD
DL = (8.0, 12.0, 15.0, 2.0)  # linear drag
DQ = (20.0, 45.0, 50.0, 4.0)  # quadratic drag
NET = 2.0  # W - B (N)


def _range():
    """The working box: 5 m either way in x and y, 0 to 10 m deep, a turn in yaw (metre axes have no default)."""
    from mpadrc.plants import WorkingRange

    return WorkingRange(np.array([-5.0, -5.0, 0.0, -np.pi]), np.array([5.0, 5.0, 10.0, np.pi]))
'''

_FUNCTIONS = (
    _COMMON
    + """

def inertia(q):
    c, s = np.cos(q[3]), np.sin(q[3])
    m = np.zeros((4, 4))
    m[0, 0] = A * c * c + B * s * s
    m[0, 1] = (A - B) * c * s
    m[1, 0] = m[0, 1]
    m[1, 1] = A * s * s + B * c * c
    m[2, 2] = H
    m[3, 3] = R
    return m


def coriolis(q, qd):
    c2, s2 = np.cos(2.0 * q[3]), np.sin(2.0 * q[3])
    d00, d01, d11 = -(A - B) * s2, (A - B) * c2, (A - B) * s2
    r = qd[3]
    cm = np.zeros((4, 4))
    cm[0, 0] = 0.5 * d00 * r
    cm[0, 1] = 0.5 * d01 * r
    cm[1, 0] = 0.5 * d01 * r
    cm[1, 1] = 0.5 * d11 * r
    cm[0, 3] = 0.5 * (d00 * qd[0] + d01 * qd[1])
    cm[1, 3] = 0.5 * (d01 * qd[0] + d11 * qd[1])
    cm[3, 0] = -0.5 * (d00 * qd[0] + d01 * qd[1])
    cm[3, 1] = -0.5 * (d01 * qd[0] + d11 * qd[1])
    return cm


def gravity(q):
    return np.array([0.0, 0.0, NET, 0.0])


def drag(q, qd, t):
    c, s = np.cos(q[3]), np.sin(q[3])
    u = c * qd[0] + s * qd[1]
    v = -s * qd[0] + c * qd[1]
    fu = -DL[0] * u - DQ[0] * abs(u) * u
    fv = -DL[1] * v - DQ[1] * abs(v) * v
    fw = -DL[2] * qd[2] - DQ[2] * abs(qd[2]) * qd[2]
    fr = -DL[3] * qd[3] - DQ[3] * abs(qd[3]) * qd[3]
    return np.array([c * fu - s * fv, s * fu + c * fv, fw, fr])


def make():
    from mpadrc.plants.mechanical import MechanicalPlant

    options = {"cache": False} if os.environ.get("BENCH_NO_CACHE") else {}
    return MechanicalPlant.from_functions(
        4, inertia=inertia, coriolis=coriolis, gravity=gravity, external=drag, name="auv",
        axis_names=("x", "y", "z", "psi"), axis_units=("m", "m", "m", "rad"), working_range=_range(), **options
    )
"""
)

_SYMBOLIC = (
    _COMMON
    + """

def make():
    import sympy as sp

    from mpadrc.plants.mechanical import MechanicalPlant

    x, y, z, psi = q = sp.symbols("x y z psi", real=True)
    c, s = sp.cos(psi), sp.sin(psi)
    a, b, h, r = sp.symbols("a b h r", positive=True)
    net = sp.Symbol("net", real=True)
    M = sp.Matrix([[a * c**2 + b * s**2, (a - b) * c * s, 0, 0], [(a - b) * c * s, a * s**2 + b * c**2, 0, 0],
                   [0, 0, h, 0], [0, 0, 0, r]])

    def drag(q, qd, t):
        u = c * qd[0] + s * qd[1]
        v = -s * qd[0] + c * qd[1]
        fu = -DL[0] * u - DQ[0] * sp.Abs(u) * u
        fv = -DL[1] * v - DQ[1] * sp.Abs(v) * v
        return [c * fu - s * fv, s * fu + c * fv, -DL[2] * qd[2] - DQ[2] * sp.Abs(qd[2]) * qd[2],
                -DL[3] * qd[3] - DQ[3] * sp.Abs(qd[3]) * qd[3]]

    return MechanicalPlant.from_symbolic(q, M, net * z, params={a: A, b: B, h: H, r: R, net: NET}, external=drag,
                                         name="auv", axis_units=("m", "m", "m", "rad"), working_range=_range())
"""
)

_CHILD = textwrap.dedent("""
    import json, sys, time
    t0 = time.perf_counter()
    import numpy as np
    import mpadrc
    from mpadrc.config.plant_spec import plant_from_spec
    from mpadrc.controllers import Actuator, mp_adrc
    from mpadrc.sim.references import ConstantReference
    t1 = time.perf_counter()
    plant = plant_from_spec(sys.argv[1] + ":make")
    t2 = time.perf_counter()
    q0 = np.zeros(4)
    ctrl = mp_adrc(10.0, 400.0, 0.5 * np.diag(plant.inertia(q0)))
    res = mpadrc.simulate(plant, ctrl, ConstantReference((0.5, -0.3, 0.2, 0.4)), Ts=1e-3,
                          duration=float(sys.argv[2]), actuator=Actuator(200.0), q0=q0)
    t3 = time.perf_counter()
    print(json.dumps({"import": t1 - t0, "build": t2 - t1, "simulate": t3 - t2, "hit": bool(plant.cache_hit),
                      "compiled": bool(plant.compiled), "q_end": res.q[-1].tolist(), "diverged": bool(res.diverged)}))
""")


def _process(plant_file: Path, cache: Path, duration: float, no_cache: bool) -> dict:
    env = dict(os.environ, MPADRC_CACHE_DIR=str(cache), PYTHONWARNINGS="ignore")
    env.pop("BENCH_NO_CACHE", None)
    if no_cache:
        env["BENCH_NO_CACHE"] = "1"
    return run_json_child(["-c", _CHILD, str(plant_file), str(duration)], env)


def _no_cache_supported() -> bool:
    import inspect

    from mpadrc.plants.mechanical import MechanicalPlant

    return "cache" in inspect.signature(MechanicalPlant.from_functions).parameters


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3, help="rounds (each: fresh cache, first and second process)")
    ap.add_argument("--duration", type=float, default=0.2, help="simulated seconds per process")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}")
    print(f"load before: {_load()}")
    rows: dict[str, list[dict]] = {}
    forms = [("from_functions", _FUNCTIONS, False), ("from_symbolic", _SYMBOLIC, False)]
    if _no_cache_supported():
        forms.append(("from_functions cache=False", _FUNCTIONS, True))
    q_end: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory(prefix="bench-plant-cache-") as tmp:
        root = Path(tmp)
        files = {}
        for name, text, _ in forms:
            path = root / ("auv_symbolic.py" if "symbolic" in name else "auv_functions.py")
            path.write_text(text)
            files[name] = path
        for r in range(args.runs):
            for name, _, no_cache in forms:
                cache = root / f"cache-{r}-{name.replace(' ', '_').replace('=', '')}"
                for which in ("first", "second"):
                    got = _process(files[name], cache, args.duration, no_cache)
                    rows.setdefault(f"{name} {which}", []).append(got)
                    q_end[name] = got["q_end"]
                    print(
                        f"  round {r + 1} {name:28} {which:6}: {got['wall']:6.1f} s (import {got['import']:.1f}, "
                        f"build {got['build']:.1f}, simulate {got['simulate']:.1f}; cache_hit={got['hit']}, "
                        f"compiled={got['compiled']}, diverged={got['diverged']}); load {_load()}",
                        flush=True,
                    )
    print(f"\n{args.runs} rounds; wall time of a fresh process (import + build + {args.duration} s simulated):")
    print(f"{'':38}{'median':>8}  (range)          build median   cache_hit")
    for key, runs in rows.items():
        w = [g["wall"] for g in runs]
        b = [g["build"] for g in runs]
        hits = sorted({g["hit"] for g in runs})
        print(
            f"{key:38}{statistics.median(w):7.1f} s  ({min(w):.1f} - {max(w):.1f})   "
            f"{statistics.median(b):7.1f} s      {hits}"
        )
    if "from_functions second" in rows and "from_symbolic second" in rows:
        ff = statistics.median(g["wall"] for g in rows["from_functions second"])
        fs = statistics.median(g["wall"] for g in rows["from_symbolic second"])
        f1 = statistics.median(g["wall"] for g in rows["from_functions first"])
        print(
            f"from_functions second / first: {ff / f1:.2f}; from_functions second / from_symbolic second: {ff / fs:.2f}"
        )
    if len(q_end) > 1:
        import numpy as np

        ref = np.array(q_end["from_symbolic"])
        for name, q in q_end.items():
            if name != "from_symbolic":
                print(f"final q of {name} differs from from_symbolic by {float(np.max(np.abs(np.array(q) - ref))):.1e}")
    print(f"load after: {_load()}")


if __name__ == "__main__":
    main()
