"""MechanicalPlant: from_symbolic and from_functions agree, the contract kernel, the disk cache."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import mpadrc
from mpadrc.errors import InputError
from mpadrc.plants import PythonFallbackWarning
from mpadrc.plants.mechanical import MechanicalPlant

sys.path.insert(0, str(Path(__file__).parent))
import _arm_functions as af  # noqa: E402

EMPTY = np.zeros(0)


# arm_symbolic: the built-in two-link arm (tests/conftest.py)


@pytest.fixture(scope="module")
def arm_functions():
    return MechanicalPlant.from_functions(
        2,
        inertia=af.inertia,
        coriolis=af.coriolis,
        gravity=af.gravity,
        potential=af.potential,
        name="arm-by-hand",
        axis_names=("shoulder", "elbow"),
    )


def _states(rng, n, k=20):
    for _ in range(k):
        yield rng.uniform(-np.pi, np.pi, n), rng.normal(0, 3, n), rng.normal(0, 2, n)


def _kernel_accel(plant, q, qd, tau, t=0.0):
    k = plant.kernel()
    out = np.empty(plant.n)
    status = k.accel(q, qd, tau, t, EMPTY, k.prm, out)
    return status, out


def test_symbolic_and_functions_agree_to_round_off(arm_symbolic, arm_functions):
    assert arm_functions.compiled and arm_symbolic.compiled
    rng = np.random.default_rng(11)
    for q, qd, tau in _states(rng, 2):
        np.testing.assert_allclose(arm_symbolic.inertia(q), arm_functions.inertia(q), rtol=1e-14)
        np.testing.assert_allclose(arm_symbolic.coriolis(q, qd), arm_functions.coriolis(q, qd), rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(arm_symbolic.gravity(q), arm_functions.gravity(q), rtol=1e-13, atol=1e-14)
        a_sym = arm_symbolic.acceleration(q, qd, tau)
        np.testing.assert_allclose(arm_functions.acceleration(q, qd, tau), a_sym, rtol=1e-12, atol=1e-12)
        for plant in (arm_symbolic, arm_functions):
            status, out = _kernel_accel(plant, q, qd, tau)
            assert status == 0
            np.testing.assert_allclose(out, a_sym, rtol=1e-12, atol=1e-12)
        e1, e2 = arm_symbolic.energy(q, qd), arm_functions.energy(q, qd)
        assert e1.total == pytest.approx(e2.total, rel=1e-13, abs=1e-13)


def test_linearizations_agree_and_are_exact_jacobians(arm_symbolic, arm_functions):
    q, qd = np.array([0.4, -1.1]), np.array([0.7, -0.3])
    a, b = arm_symbolic.linearize(q, qd), arm_functions.linearize(q, qd)
    assert a.method == b.method == "complex-step"
    for key in ("A0", "A1", "B", "G", "tau0"):
        np.testing.assert_allclose(getattr(a, key), getattr(b, key), rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(a.xdd0, 0.0, atol=1e-12)  # tau=None holds the point
    np.testing.assert_allclose(a.B, np.linalg.inv(arm_symbolic.inertia(q)), rtol=1e-14)
    # A0 against central differences of the kernel
    h = 1e-6
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = h
        fd = _kernel_accel(arm_symbolic, q + dq, qd, a.tau0)[1] - _kernel_accel(arm_symbolic, q - dq, qd, a.tau0)[1]
        np.testing.assert_allclose(-a.A0[:, k], fd / (2 * h), rtol=1e-6, atol=1e-6)
    assert a.axis_names == ("shoulder", "elbow")


def test_computed_torque_inverts_the_acceleration(arm_symbolic):
    rng = np.random.default_rng(5)
    k = arm_symbolic.kernel()
    for q, qd, tau in _states(rng, 2, 10):
        _, qdd = _kernel_accel(arm_symbolic, q, qd, tau)
        out = np.empty(2)
        k.computed_torque(q, qd, qdd, 0.0, k.prm, out)
        np.testing.assert_allclose(out, tau, rtol=1e-11, atol=1e-11)
        np.testing.assert_allclose(arm_symbolic.computed_torque(q, qd, qdd), tau, rtol=1e-11, atol=1e-11)


def test_fallback_warns_once_and_gives_the_same_results(arm_functions):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        slow = MechanicalPlant.from_functions(
            2, inertia=af.inertia, coriolis=af.coriolis, gravity=af.gravity_opaque, name="arm-python"
        )
    falls = [w for w in caught if issubclass(w.category, PythonFallbackWarning)]
    assert len(falls) == 1 and not slow.compiled
    msg = str(falls[0].message)
    assert "gravity" in msg and "_TABLE" in msg and "slower" in msg and "us per acceleration call" in msg
    rng = np.random.default_rng(2)
    for q, qd, tau in _states(rng, 2, 5):
        np.testing.assert_allclose(
            _kernel_accel(slow, q, qd, tau)[1], _kernel_accel(arm_functions, q, qd, tau)[1], rtol=1e-12, atol=1e-12
        )


def test_singular_inertia_gives_status_3():
    body = mpadrc.plant("rigid-body")
    q = np.array([0.2, np.pi / 2, 0.1])  # gimbal lock: det M = det J cos^2(theta)
    status, _ = _kernel_accel(body, q, np.zeros(3), np.zeros(3))
    assert status == 3
    with pytest.raises(InputError, match="not positive definite"):
        body.acceleration(q, np.zeros(3), np.zeros(3))
    # a from_functions plant with an indefinite M
    bad = MechanicalPlant.from_functions(
        2,
        inertia=lambda q: np.array([[1.0, 2.0], [2.0, 1.0]]),
        coriolis=lambda q, qd: np.zeros((2, 2)),
        gravity=lambda q: np.zeros(2),
        name="indefinite",
    )
    assert _kernel_accel(bad, np.zeros(2), np.zeros(2), np.ones(2))[0] == 3


def test_pendulum_n1_with_external_torque():
    th, m, l, g, c = sp.symbols("theta m l g c", real=True)
    plant = MechanicalPlant.from_symbolic(
        [th],
        sp.Matrix([[m * l**2]]),
        -m * g * l * sp.cos(th),
        params={m: 0.5, l: 0.3, g: 9.81, c: 0.05},
        name="pendulum",
        external=lambda q, qd, t: [-c * qd[0] + sp.sin(t)],
    )
    q, qd, tau, t = np.array([0.3]), np.array([-0.4]), np.array([0.1]), 0.7
    expect = (tau[0] - 0.5 * 9.81 * 0.3 * np.sin(0.3) - 0.05 * qd[0] + np.sin(t)) / (0.5 * 0.09)
    np.testing.assert_allclose(plant.acceleration(q, qd, tau, t), [expect], rtol=1e-14)
    np.testing.assert_allclose(_kernel_accel(plant, q, qd, tau, t)[1], [expect], rtol=1e-14)
    np.testing.assert_allclose(plant.external(q, qd, t), [-0.05 * qd[0] + np.sin(t)], rtol=1e-14)
    lin = plant.linearize([0.0])
    np.testing.assert_allclose(lin.A0, [[9.81 / 0.3]], rtol=1e-13)
    np.testing.assert_allclose(lin.A1, [[0.05 / (0.5 * 0.09)]], rtol=1e-13)
    assert plant.axis_names == ("theta",)


def test_with_params_reuses_the_code(arm_symbolic):
    heavy = arm_symbolic.with_params(m2=3.0)
    assert heavy.module_path == arm_symbolic.module_path
    assert heavy.params["m2"] == 3.0 and arm_symbolic.params["m2"] == pytest.approx(2.0458)
    assert heavy.params_name == "kelly2005-pelican+modified"
    q = np.array([0.3, 0.2])
    assert heavy.inertia(q)[1, 1] > arm_symbolic.inertia(q)[1, 1]
    with pytest.raises(InputError, match="unknown parameter"):
        arm_symbolic.with_params(mass=1.0)


def test_bad_symbolic_input():
    x, y, k = sp.symbols("x y k", real=True)
    with pytest.raises(InputError, match="symmetric"):
        MechanicalPlant.from_symbolic([x, y], sp.Matrix([[1, x], [0, 1]]), 0, params={}, name="asym")
    with pytest.raises(InputError, match=r"neither q nor in params: \['k'\]"):
        MechanicalPlant.from_symbolic([x], sp.Matrix([[k]]), 0, params={}, name="missing")
    with pytest.raises(InputError, match="2x2"):
        MechanicalPlant.from_symbolic([x, y], sp.Matrix([[1]]), 0, params={}, name="shape")
    with pytest.raises(InputError, match="must return shape"):
        MechanicalPlant.from_functions(
            2,
            inertia=lambda q: np.eye(3),
            coriolis=lambda q, qd: np.zeros((2, 2)),
            gravity=lambda q: np.zeros(2),
            name="wrong",
        )


_CHILD = textwrap.dedent("""
    import json, time
    t0 = time.perf_counter()
    import mpadrc
    import numpy as np
    arm = mpadrc.plant("two-link-arm")
    k = arm.kernel()
    out = np.empty(2)
    k.accel(np.array([0.1, 0.2]), np.zeros(2), np.zeros(2), 0.0, np.zeros(0), k.prm, out)
    hits = sum(k.accel.stats.cache_hits.values())
    print(json.dumps({"hit": arm.cache_hit, "numba_hits": hits, "path": str(arm.module_path),
                      "mtime": arm.module_path.stat().st_mtime_ns, "out": out.tolist()}))
""")


def test_second_process_reuses_the_disk_cache(tmp_path):
    import json

    env = dict(os.environ, MPADRC_CACHE_DIR=str(tmp_path), PYTHONPATH=os.pathsep.join(sys.path))
    runs = [
        json.loads(
            subprocess.run(
                [sys.executable, "-c", _CHILD], env=env, check=True, capture_output=True, text=True, timeout=600
            )
            .stdout.strip()
            .splitlines()[-1]
        )
        for _ in range(2)
    ]
    first, second = runs
    assert not first["hit"] and second["hit"]
    assert first["path"] == second["path"] and Path(first["path"]).parent == tmp_path / "plants"
    assert first["mtime"] == second["mtime"]  # not rewritten
    assert second["numba_hits"] >= 1  # compiled code loaded from numba's cache
    assert first["out"] == second["out"]


_UNPICKLE_CHILD = textwrap.dedent("""
    import pickle, sys, json
    import numpy as np
    plant = pickle.loads(sys.stdin.buffer.read())
    k = plant.kernel()
    out = np.empty(plant.n)
    k.accel(np.array([0.1, 0.2]), np.array([0.3, -0.1]), np.array([0.5, 0.2]), 0.0, np.zeros(0), k.prm, out)
    print(json.dumps({"out": out.tolist(), "hit": plant.cache_hit, "m2": plant.params["m2"]}))
""")


def test_plants_pickle_by_recipe(tmp_path, arm_symbolic, arm_functions):
    import json
    import pickle

    q, qd, tau = np.array([0.1, 0.2]), np.array([0.3, -0.1]), np.array([0.5, 0.2])
    heavy = arm_symbolic.with_params(m2=3.0)
    for plant in (heavy, arm_functions):
        twin = pickle.loads(pickle.dumps(plant))
        assert twin.axis_names == plant.axis_names and twin.params == plant.params
        np.testing.assert_array_equal(_kernel_accel(twin, q, qd, tau)[1], _kernel_accel(plant, q, qd, tau)[1])
    # another process with an empty cache writes the module from the pickle and gets the same numbers
    env = dict(os.environ, MPADRC_CACHE_DIR=str(tmp_path), PYTHONPATH=os.pathsep.join(sys.path))
    run = subprocess.run(
        [sys.executable, "-c", _UNPICKLE_CHILD],
        input=pickle.dumps(heavy),
        env=env,
        check=True,
        capture_output=True,
        timeout=600,
    )
    got = json.loads(run.stdout.decode().strip().splitlines()[-1])
    assert not got["hit"] and got["m2"] == 3.0
    np.testing.assert_array_equal(got["out"], _kernel_accel(heavy, q, qd, tau)[1])
    assert list((tmp_path / "plants").glob("mpadrc_plant_*.py"))


def _slide(**kw):
    """A revolute and a prismatic axis (r), unit masses, no forces."""
    return MechanicalPlant.from_functions(
        2,
        inertia=lambda q: np.eye(2),
        coriolis=lambda q, qd: np.zeros((2, 2)),
        gravity=lambda q: np.zeros(2),
        name="rp",
        axis_names=("theta", "r"),
        **kw,
    )


def test_a_metre_axis_needs_its_working_range():
    """The default [-pi, pi] is a turn: kept when every axis is in rad, refused (naming the argument and the
    axis) for an axis in m, for both constructors; a given range is kept as it is."""
    with pytest.raises(InputError, match=r"^working_range: required, axis 1 \(r\) is in 'm', not an angle"):
        _slide(axis_units=("rad", "m"))
    with pytest.raises(InputError, match=r"^working_range: required, axis 0 \(theta\) is in 'deg'"):
        _slide(axis_units="deg")
    x = sp.symbols("x", real=True)
    with pytest.raises(InputError, match=r"^working_range: required, axis 0 \(x\) is in 'm'"):
        MechanicalPlant.from_symbolic([x], sp.Matrix([[2]]), 0, params={}, name="slide", axis_units=("m",))
    wr = mpadrc.plants.WorkingRange(np.array([-1.0, 0.2]), np.array([1.0, 0.8]))
    plant = _slide(axis_units=("rad", "m"), working_range=wr)
    assert plant.working_range is wr and plant.axis_units == ("rad", "m")
    rev = _slide()  # every axis in rad: the stated default, a full turn on each
    np.testing.assert_array_equal(rev.working_range.q_lo, [-np.pi, -np.pi])
    np.testing.assert_array_equal(rev.working_range.q_hi, [np.pi, np.pi])
    sym = MechanicalPlant.from_symbolic([x], sp.Matrix([[2]]), 0, params={}, name="turn")
    np.testing.assert_array_equal(sym.working_range.q_hi, [np.pi])
