"""The disk cache of from_functions kernels: keyed by the functions' code and captured values, loaded by a new
process without compiling, bit-identical to the in-memory kernel, and falling back (saying why) when a value
cannot be captured."""

from __future__ import annotations

import importlib.util
import json
import os
import pickle
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

from mpadrc.plants import PythonFallbackWarning
from mpadrc.plants.mechanical import MechanicalPlant

sys.path.insert(0, str(Path(__file__).parent))
import _arm_functions as af  # noqa: E402

EMPTY = np.zeros(0)

# A 3-axis plant with module globals of every captured kind (float, tuple, array, numpy, a numba helper), a
# closure (make_gravity) and a velocity-dependent external force.
_PLANT = '''
import numpy as np
from numba import njit

MASS = np.array([3.0, 4.0, 0.5])
DRAG = (0.8, 1.2, 0.1)
K = 2.0


@njit
def quad(v, c):
    return -c * abs(v) * v


def inertia(q):
    m = np.zeros((3, 3))
    m[0, 0] = MASS[0] + 0.1 * np.cos(q[2]) ** 2
    m[0, 1] = 0.05 * np.sin(q[2])
    m[1, 0] = m[0, 1]
    m[1, 1] = MASS[1]
    m[2, 2] = MASS[2]
    return m


def coriolis(q, qd):
    s = -0.1 * np.sin(2.0 * q[2]) * qd[2]
    return np.array([[0.5 * s, 0.0, 0.5 * s * qd[0]], [0.0, 0.0, 0.0], [-0.5 * s * qd[0], 0.0, 0.0]])


def make_gravity(k):
    def gravity(q):
        return np.array([0.0, K * q[1], k * np.sin(q[2])])

    return gravity


def gravity_top(q):
    return np.array([0.0, K * q[1], 0.7 * np.sin(q[2])])


def drag(q, qd, t):
    return np.array([quad(qd[0], DRAG[0]), quad(qd[1], DRAG[1]), quad(qd[2], DRAG[2]) + 0.1 * np.sin(t)])


def make(k=0.7, cache=True):
    from mpadrc.plants.mechanical import MechanicalPlant

    return MechanicalPlant.from_functions(
        3, inertia=inertia, coriolis=coriolis, gravity=make_gravity(k), external=drag, name="cached", cache=cache
    )


def make_lambdas(cache=True):
    from mpadrc.plants.mechanical import MechanicalPlant

    return MechanicalPlant.from_functions(
        3, inertia=inertia, coriolis=lambda q, qd: np.zeros((3, 3)), gravity=lambda q: np.array([0.0, K * q[1], 0.0]),
        name="lambdas", cache=cache
    )


def make_top(cache=True):
    """The same plant with k = 0.7 and module-level functions only (picklable by reference)."""
    from mpadrc.plants.mechanical import MechanicalPlant

    return MechanicalPlant.from_functions(
        3, inertia=inertia, coriolis=coriolis, gravity=gravity_top, external=drag, name="cached", cache=cache
    )
'''


def _import(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("MPADRC_CACHE_DIR", str(folder))
    return folder


@pytest.fixture
def plant_module(tmp_path):
    path = tmp_path / "cached_plant_fns.py"
    path.write_text(_PLANT)
    mod = _import(path, "cached_plant_fns")
    yield mod
    sys.modules.pop("cached_plant_fns", None)


def _accel(plant, q, qd, tau, t):
    k = plant.kernel()
    out = np.empty(plant.n)
    return k.accel(q, qd, tau, t, EMPTY, k.prm, out), out


def _ct(plant, q, qd, qdd):
    k = plant.kernel()
    out = np.empty(plant.n)
    k.computed_torque(q, qd, qdd, 0.0, k.prm, out)
    return out


def _states(seed, n, k=40):
    rng = np.random.default_rng(seed)
    for _ in range(k):
        yield rng.uniform(-np.pi, np.pi, n), rng.normal(0, 3, n), rng.normal(0, 2, n), float(rng.uniform(0, 5))


def test_cached_kernel_is_bit_identical_to_the_in_memory_one(cache, plant_module):
    cached = plant_module.make()
    memory = plant_module.make(cache=False)
    assert cached.compiled and memory.compiled
    assert (
        cached.cache_reason == "" and cached.module_path is not None and cached.module_path.parent == cache / "plants"
    )
    assert memory.module_path is None and memory.cache_reason == "not cached: cache=False"
    for q, qd, tau, t in _states(5, 3):
        s1, a1 = _accel(cached, q, qd, tau, t)
        s2, a2 = _accel(memory, q, qd, tau, t)
        assert s1 == s2 == 0
        np.testing.assert_array_equal(a1, a2)
        np.testing.assert_array_equal(_ct(cached, q, qd, tau), _ct(memory, q, qd, tau))
    # and both are the plant's equations (the numpy side), to round-off
    q, qd, tau, t = next(_states(6, 3))
    np.testing.assert_allclose(_accel(cached, q, qd, tau, t)[1], cached.acceleration(q, qd, tau, t), rtol=1e-12)


def test_the_unrolled_and_the_looped_kernels_are_bit_identical(cache):
    """n = 13 is above the unrolled solve (chol_solve on a stack scratch): the same text either way."""
    n = 13
    d = np.linspace(1.0, 2.2, n)

    def inertia(q):
        m = np.zeros((13, 13))
        for i in range(13):
            m[i, i] = d[i] + 0.1 * np.cos(q[i]) ** 2
        for i in range(12):
            m[i, i + 1] = 0.05 * np.sin(q[i])
            m[i + 1, i] = m[i, i + 1]
        return m

    def coriolis(q, qd):
        return np.diag(0.01 * qd)

    def gravity(q):
        return np.sin(q)

    plants = [
        MechanicalPlant.from_functions(n, inertia=inertia, coriolis=coriolis, gravity=gravity, name="n13", cache=c)
        for c in (True, False)
    ]
    assert plants[0].module_path is not None and plants[1].module_path is None
    for q, qd, tau, t in _states(7, n, 10):
        np.testing.assert_array_equal(_accel(plants[0], q, qd, tau, t)[1], _accel(plants[1], q, qd, tau, t)[1])
        np.testing.assert_array_equal(_ct(plants[0], q, qd, tau), _ct(plants[1], q, qd, tau))


def test_a_changed_closure_value_or_global_gives_another_module_and_other_results(cache, plant_module):
    q, qd, tau = np.array([0.1, 0.4, 0.9]), np.array([0.2, -0.1, 0.3]), np.zeros(3)
    base = plant_module.make(0.7)
    again = plant_module.make(0.7)
    assert again.module_path == base.module_path and again.cache_hit
    other_k = plant_module.make(0.8)  # a closure value
    assert other_k.module_path != base.module_path and not other_k.cache_hit
    plant_module.K = 2.5  # a module global
    other_g = plant_module.make(0.7)
    plant_module.MASS[0] = 3.5  # a global array, changed in place: captured by value when built
    other_a = plant_module.make(0.7)
    paths = {p.module_path for p in (base, other_k, other_g, other_a)}
    assert len(paths) == 4
    results = [_accel(p, q, qd, tau, 0.2)[1] for p in (base, other_k, other_g, other_a)]
    for i in range(4):
        for j in range(i):
            assert not np.array_equal(results[i], results[j])
    # each cached kernel is the in-memory kernel of the values it was built with
    np.testing.assert_array_equal(results[3], _accel(plant_module.make(0.7, cache=False), q, qd, tau, 0.2)[1])
    assert "K = 2.5" in other_g.module_path.read_text() and "K = 2.0" in base.module_path.read_text()


def test_the_same_file_imported_by_another_name_shares_the_module(cache, plant_module):
    """A factory file loaded by ``--plant FILE.py:FACTORY`` and imported by a script gets two module names."""
    other = _import(Path(plant_module.__file__), "cached_plant_fns_again")
    try:
        first, second = plant_module.make(), other.make()
    finally:
        sys.modules.pop("cached_plant_fns_again", None)
    assert second.module_path == first.module_path and second.cache_hit


def test_a_numba_helper_is_captured_with_its_options(cache, plant_module):
    plant = plant_module.make()
    text = plant.module_path.read_text()
    assert "__mpadrc_njit(boundscheck=None)(__mpadrc_make_" in text and "def quad(v, c):" in text


def test_lambdas_in_a_file_are_captured(cache, plant_module):
    cached, memory = plant_module.make_lambdas(), plant_module.make_lambdas(cache=False)
    assert cached.cache_reason == "" and "def __mpadrc_lambda(q, qd):" in cached.module_path.read_text()
    for q, qd, tau, t in _states(9, 3, 10):
        np.testing.assert_array_equal(_accel(cached, q, qd, tau, t)[1], _accel(memory, q, qd, tau, t)[1])


def test_a_module_that_disagrees_is_marked_failed_and_not_used(cache, plant_module, monkeypatch):
    """The generated module's kernel is compared with the Python kernel like the in-memory one: a wrong copy (here
    its def made to return 2 M) loses, is marked .failed, and the functions as written are cached instead."""
    import ast
    import copy

    from mpadrc.plants import _stack, mechanical

    def wrong(fn):
        got = _stack.stackify_source(fn)
        if fn is plant_module.inertia:
            fn_copy, fdef = got
            fdef = copy.deepcopy(fdef)
            ret = fdef.body[-1]
            ret.value = ast.BinOp(left=ast.Constant(2.0), op=ast.Mult(), right=ret.value)
            return fn_copy, fdef
        return got

    monkeypatch.setattr(mechanical, "stackify_source", wrong)
    plant = plant_module.make()
    failed = list(cache.glob("plants/mpadrc_fplant_*.failed"))
    assert len(failed) == 1 and "compiled accel differs from Python" in failed[0].read_text()
    assert plant.compiled and plant.cache_reason == "" and plant.module_path.with_suffix(".failed") != failed[0]
    text = plant.module_path.read_text()  # the functions as written: numpy itself, not the stand-ins
    assert "np = __mpadrc_import('numpy')" in text and "_SHIM" not in text
    memory = plant_module.make(cache=False)
    for q, qd, tau, t in _states(10, 3, 10):
        np.testing.assert_array_equal(_accel(plant, q, qd, tau, t)[1], _accel(memory, q, qd, tau, t)[1])
    again = plant_module.make()  # the failed module is skipped, the other found
    assert again.cache_hit and again.module_path == plant.module_path


def test_an_uncapturable_value_compiles_in_memory_and_says_why(cache):
    """A lambda (no source of its own) and a numba function with an explicit signature are compiled in memory as
    before; the plant says why it is not cached."""
    from numba import njit

    half = njit("float64(float64)")(lambda x: 0.5 * x)

    def gravity(q):
        return np.array([half(q[0]), 0.0])

    coriolis = eval("lambda q, qd: np.zeros((2, 2))", {"np": np})  # noqa: S307 - a function without source
    for kw, needle in (
        ({"coriolis": coriolis, "gravity": af.gravity}, "coriolis has no source of its own"),
        (
            {"coriolis": af.coriolis, "gravity": gravity},
            "closure variable 'half' is a numba function compiled for explicit",
        ),
    ):
        plant = MechanicalPlant.from_functions(2, inertia=af.inertia, name="mem", **kw)
        assert plant.compiled and plant.module_path is None and not plant.cache_hit
        assert plant.cache_reason.startswith("not cached: ") and needle in plant.cache_reason, plant.cache_reason
    assert not list(cache.glob("plants/mpadrc_fplant_*.py"))


def test_a_cache_folder_that_cannot_be_written_falls_back_then_compiles_in_memory(tmp_path, monkeypatch):
    import tempfile

    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")
    monkeypatch.setenv("MPADRC_CACHE_DIR", str(blocker))
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    plant = MechanicalPlant.from_functions(2, inertia=af.inertia, coriolis=af.coriolis, gravity=af.gravity, name="ro")
    # the one cache's rule: the temporary folder when the root cannot be written
    assert plant.compiled and plant.module_path is not None
    assert plant.module_path.parent.parent.name.startswith("mpadrc-") and plant.module_path.parent.name == "plants"
    (tmp_path / "tmp2").write_text("")  # and when that cannot be made either: compiled in memory, saying why
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp2"))
    plant = MechanicalPlant.from_functions(2, inertia=af.inertia, coriolis=af.coriolis, gravity=af.gravity, name="ro2")
    assert plant.compiled and plant.module_path is None
    assert plant.cache_reason.startswith("not cached: cannot write"), plant.cache_reason


def test_the_python_fallback_is_unchanged(cache):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        slow = MechanicalPlant.from_functions(
            2, inertia=af.inertia, coriolis=af.coriolis, gravity=af.gravity_opaque, name="arm-python"
        )
    falls = [w for w in caught if issubclass(w.category, PythonFallbackWarning)]
    assert len(falls) == 1 and not slow.compiled and slow.module_path is None
    msg = str(falls[0].message)
    assert "gravity" in msg and "_TABLE" in msg and "slower" in msg and "us per acceleration call" in msg
    assert "gravity: global '_TABLE' is a _arm_functions._Table" in slow.cache_reason


def test_pickle_round_trip_gives_identical_accelerations(cache, plant_module):
    plant = plant_module.make_top()
    twin = pickle.loads(pickle.dumps(plant))
    assert twin.module_path == plant.module_path and twin.cache_hit
    for q, qd, tau, t in _states(8, 3, 10):
        np.testing.assert_array_equal(_accel(twin, q, qd, tau, t)[1], _accel(plant, q, qd, tau, t)[1])
    memory = pickle.loads(pickle.dumps(plant_module.make_top(cache=False)))
    assert memory.module_path is None and memory.cache_reason == "not cached: cache=False"


_CHILD = textwrap.dedent("""
    import json, pickle, sys
    import numpy as np
    import mpadrc
    from mpadrc.controllers import mp_adrc
    from mpadrc.sim import _compile
    from mpadrc.sim.references import ConstantReference
    if sys.argv[1] == "pickle":
        plant = pickle.loads(sys.stdin.buffer.read())
    else:
        import cached_plant_fns
        plant = cached_plant_fns.make()
    k = plant.kernel()
    q, qd, tau = np.array([0.1, 0.4, 0.9]), np.array([0.2, -0.1, 0.3]), np.array([0.5, -0.2, 0.1])
    out, ct = np.empty(3), np.empty(3)
    k.accel(q, qd, tau, 0.3, np.zeros(0), k.prm, out)
    k.computed_torque(q, qd, tau, 0.3, k.prm, ct)
    numba_hits = sum(k.accel.stats.cache_hits.values()) + sum(k.computed_torque.stats.cache_hits.values())
    misses = sum(k.accel.stats.cache_misses.values()) + sum(k.computed_torque.stats.cache_misses.values())
    loop_hits = None
    if sys.argv[1] == "simulate":
        res = mpadrc.simulate(plant, mp_adrc(5.0, 200.0, [0.2, 0.2, 0.05]), ConstantReference((0.1, 0.0, 0.2)),
                              Ts=1e-3, duration=0.01)
        loop_hits = sum(sum(getattr(m, f).stats.cache_hits.values()) for m in _compile._MODULES.values()
                        for f in ("run_sampled", "run_continuous"))
    print(json.dumps({"hit": plant.cache_hit, "path": str(plant.module_path), "reason": plant.cache_reason,
                      "mtime": plant.module_path.stat().st_mtime_ns, "numba_hits": numba_hits, "misses": misses,
                      "loop_hits": loop_hits, "out": out.tolist(), "ct": ct.tolist()}))
""")


def _child(tmp_path, cache, mode, stdin=None):
    env = dict(os.environ, MPADRC_CACHE_DIR=str(cache), PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))
    run = subprocess.run(
        [sys.executable, "-c", _CHILD, mode],
        input=stdin,
        env=env,
        check=True,
        capture_output=True,
        timeout=900,
    )
    return json.loads(run.stdout.decode().strip().splitlines()[-1])


def test_a_new_process_loads_the_compiled_kernel_and_loop_from_the_cache(tmp_path, cache, plant_module):
    first = _child(tmp_path, cache, "simulate")
    second = _child(tmp_path, cache, "simulate")
    assert not first["hit"] and second["hit"] and first["reason"] == second["reason"] == ""
    assert first["path"] == second["path"] and Path(first["path"]).parent == cache / "plants"
    assert first["mtime"] == second["mtime"]  # found, not rewritten
    assert second["numba_hits"] >= 2 and second["misses"] == 0  # accel and computed_torque loaded by numba
    assert second["loop_hits"] >= 1  # the engine's loop, bound to the cached kernel, loaded too
    assert first["out"] == second["out"] and first["ct"] == second["ct"]
    # the same numbers as the in-memory kernel of this process
    q, qd, tau = np.array([0.1, 0.4, 0.9]), np.array([0.2, -0.1, 0.3]), np.array([0.5, -0.2, 0.1])
    memory = plant_module.make(cache=False)
    np.testing.assert_array_equal(first["out"], _accel(memory, q, qd, tau, 0.3)[1])
    # a pickled plant lands in another process as a cache hit with the same numbers
    top = plant_module.make_top()  # written into the cache by this process
    third = _child(tmp_path, cache, "pickle", pickle.dumps(top))
    assert third["hit"] and third["path"] == str(top.module_path) and third["numba_hits"] >= 2 and third["misses"] == 0
    np.testing.assert_array_equal(third["out"], _accel(top, q, qd, tau, 0.3)[1])
