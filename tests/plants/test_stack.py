"""A compiled from_functions kernel keeps the user's arrays on its stack, and computes the same thing.

The kernel's own machine code (numba's LLVM IR of ``accel``, without its
CPython wrapper) must call no heap allocator when the user's functions build
their arrays with ``np.empty`` / ``np.zeros`` / ``np.array`` of nested lists
of a fixed shape; where the shape is known only at run time it must still
allocate (the stand-ins hand over to numpy) and give the same numbers.  Each
kernel is compared with the ``from_symbolic`` arm (Christoffel symbols
derived by sympy) to round-off.
"""

from __future__ import annotations

import dis
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from mpadrc.plants import _stack
from mpadrc.plants.mechanical import MechanicalPlant

sys.path.insert(0, str(Path(__file__).parent))
import _arm_functions as af  # noqa: E402

EMPTY = np.zeros(0)
L1, LC1, LC2, M1, M2, I1, I2, G = af.L1, af.LC1, af.LC2, af.M1, af.M2, af.I1, af.I2, af.G


def _native_ir(dispatcher) -> str:
    """LLVM IR of the compiled function itself (not its CPython wrapper or cfunc)."""
    own = []
    for ir in dispatcher.inspect_llvm().values():  # one module per compiled signature
        blocks = re.split(r"\ndefine ", ir)[1:]
        own += [b for b in blocks if re.match(r"[^@]*@_ZN(?!7cpython)\S*5accel", b)]
    assert own, "no compiled accel found"
    return "\n".join(own)


def _allocates(plant) -> bool:
    return "NRT_MemInfo_alloc" in _native_ir(plant.kernel().accel) or "NRT_MemInfo_new" in _native_ir(
        plant.kernel().accel
    )


# arm_symbolic: the built-in two-link arm (tests/conftest.py)


@pytest.fixture(autouse=True)
def _fresh_plant_cache(tmp_path, monkeypatch):
    """An empty cache folder per test: the kernels compile here, so numba lets :func:`_native_ir` inspect them
    (it disables inspection of code loaded from its cache)."""
    monkeypatch.setenv("MPADRC_CACHE_DIR", str(tmp_path / "cache"))


def _assert_same_as(plant, reference):
    rng = np.random.default_rng(7)
    k, kr = plant.kernel(), reference.kernel()
    for _ in range(20):
        q, qd, tau = rng.uniform(-np.pi, np.pi, 2), rng.normal(0, 3, 2), rng.normal(0, 2, 2)
        out, want = np.empty(2), np.empty(2)
        assert k.accel(q, qd, tau, 0.0, EMPTY, k.prm, out) == 0
        assert kr.accel(q, qd, tau, 0.0, EMPTY, kr.prm, want) == 0
        np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-12)
        qdd = rng.normal(0, 5, 2)
        k.computed_torque(q, qd, qdd, 0.0, k.prm, out)
        kr.computed_torque(q, qd, qdd, 0.0, kr.prm, want)
        np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-12)


def inertia_filled(q):
    c2 = np.cos(q[1])
    M = np.empty((2, 2))
    M[0, 0] = M1 * LC1**2 + M2 * (L1**2 + LC2**2 + 2 * L1 * LC2 * c2) + I1 + I2
    M[0, 1] = M[1, 0] = M2 * (LC2**2 + L1 * LC2 * c2) + I2
    M[1, 1] = M2 * LC2**2 + I2
    return M


def coriolis_zeros(q, qd):
    h = M2 * L1 * LC2 * np.sin(q[1])
    C = np.zeros((2, 2))  # C[1, 1] stays 0: a stand-in that did not clear its stack buffer would show here
    C[0, 0] = -h * qd[1]
    C[0, 1] = -h * (qd[0] + qd[1])
    C[1, 0] = h * qd[0]
    return C


def gravity_runtime_shape(q):
    N = np.empty(q.shape[0])  # size known only at run time: numpy's own allocation
    g2 = M2 * LC2 * G * np.sin(q[0] + q[1])
    N[0] = (M1 * LC1 + M2 * L1) * G * np.sin(q[0]) + g2
    N[1] = g2
    return N


def test_nested_lists_and_fixed_shapes_allocate_nothing(arm_symbolic):
    lists = MechanicalPlant.from_functions(
        2, inertia=af.inertia, coriolis=af.coriolis, gravity=af.gravity, name="arm lists"
    )
    filled = MechanicalPlant.from_functions(
        2, inertia=inertia_filled, coriolis=coriolis_zeros, gravity=af.gravity, name="arm filled"
    )
    for plant in (lists, filled):
        assert plant.compiled
        assert not _allocates(plant), plant.name
        _assert_same_as(plant, arm_symbolic)


def test_runtime_shapes_and_lambdas_fall_back_to_numpy(arm_symbolic):
    # a lambda has no source of its own to rewrite: its nested list stays a list (heap), results unchanged
    inertia = lambda q: np.array(  # noqa: E731
        [
            [
                M1 * LC1**2 + M2 * (L1**2 + LC2**2 + 2 * L1 * LC2 * np.cos(q[1])) + I1 + I2,
                M2 * (LC2**2 + L1 * LC2 * np.cos(q[1])) + I2,
            ],
            [M2 * (LC2**2 + L1 * LC2 * np.cos(q[1])) + I2, M2 * LC2**2 + I2],
        ]
    )
    plant = MechanicalPlant.from_functions(
        2, inertia=inertia, coriolis=coriolis_zeros, gravity=gravity_runtime_shape, name="arm mixed"
    )
    assert plant.compiled
    assert _allocates(plant)
    _assert_same_as(plant, arm_symbolic)


def test_source_that_is_not_the_function_is_not_rewritten():
    # compiled with this file's name at line 1: inspect.getsource finds the module docstring, not this def
    ns: dict = {"np": np}
    exec(compile("def inertia(q):\n    return np.array([[2.0, 0.0], [0.0, 1.0]])\n", __file__, "exec"), ns)
    assert _stack._source_def(ns["inertia"]) is None
    copy = _stack.stackify(ns["inertia"])
    assert copy is not None and copy.__code__ is ns["inertia"].__code__  # the stand-ins only
    # a function defined in a file is rewritten: its list displays become tuples
    assert "BUILD_LIST" in {i.opname for i in dis.get_instructions(af.inertia)}
    rewritten = _stack.stackify(af.inertia)
    assert "BUILD_LIST" not in {i.opname for i in dis.get_instructions(rewritten)}


N13 = 13
D13 = 1.0 + 0.1 * np.arange(N13)


def inertia13(q):
    M = np.zeros((N13, N13))  # a shape from a global name: still fixed at compile time
    for i in range(N13):
        M[i, i] = D13[i] + 0.1 * np.cos(q[i])
        if i > 0:
            M[i, i - 1] = 0.05 * np.sin(q[i])
            M[i - 1, i] = M[i, i - 1]
    return M


def coriolis13(q, qd):
    return np.zeros((13, 13))


def gravity13(q):
    N = np.empty(13)
    for i in range(13):
        N[i] = np.sin(q[i])
    return N


def friction13(q, qd, t):
    E = np.empty(13)
    for i in range(13):
        E[i] = -0.2 * qd[i] + 0.01 * t
    return E


def test_thirteen_axes_solve_on_the_stack():
    # n > 12: the kernel's Cholesky runs in loops with its (n, n) scratch on the stack
    plant = MechanicalPlant.from_functions(
        N13, inertia=inertia13, coriolis=coriolis13, gravity=gravity13, external=friction13, name="13 axes"
    )
    assert plant.compiled
    assert not _allocates(plant)
    k = plant.kernel()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd, tau = rng.uniform(-2, 2, N13), rng.normal(0, 1, N13), rng.normal(0, 1, N13)
        out = np.empty(N13)
        assert k.accel(q, qd, tau, 0.7, EMPTY, k.prm, out) == 0
        want = np.linalg.solve(inertia13(q), tau - gravity13(q) + friction13(q, qd, 0.7))
        np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-13)


def gravity_in_loop(q):
    N = np.zeros(2)
    prev = np.zeros(2)
    for i in range(2):
        cur = np.empty(2)  # one call site in a loop: one stack buffer would alias prev and cur
        cur[0] = prev[1] + np.sin(q[i])
        cur[1] = prev[0] + 1.0
        N[i] = cur[0] + cur[1]
        prev = cur
    return N


def test_functions_that_allocate_in_a_loop_are_left_alone():
    assert _stack.stackify(gravity_in_loop) is None
    ns: dict = {"np": np}  # no source: any loop leaves it alone
    exec(
        compile(
            "def g(q):\n    s = 0.0\n    for x in q:\n        s += x\n    return np.array([s, s])\n",
            "<no source>",
            "exec",
        ),
        ns,
    )
    assert _stack.stackify(ns["g"]) is None
    exec(compile("def h(q):\n    return np.array([sum([x for x in q]), 0.0])\n", "<no source>", "exec"), ns)
    assert _stack.stackify(ns["h"]) is None  # the loop of a comprehension counts
    assert _stack.stackify(gravity13) is not None  # its np.empty is outside the loop


def test_a_copy_that_disagrees_is_not_used(monkeypatch, arm_symbolic):
    # the kernel built on the copies is compared with the Python kernel first: a wrong copy must lose
    from mpadrc.plants import mechanical

    def wrong_copy(fn):
        if fn is inertia_filled:

            def doubled(q):
                M = np.empty((2, 2))
                M[0, 0] = 2.0 * inertia_filled(q)[0, 0]  # not the user's function
                M[0, 1] = M[1, 0] = inertia_filled(q)[0, 1]
                M[1, 1] = inertia_filled(q)[1, 1]
                return M

            return doubled
        return _stack.stackify(fn)

    monkeypatch.setattr(mechanical, "stackify", wrong_copy)
    plant = MechanicalPlant.from_functions(  # the in-memory route (the cached one: test_functions_cache.py)
        2, inertia=inertia_filled, coriolis=coriolis_zeros, gravity=af.gravity, name="arm guarded", cache=False
    )
    assert plant.compiled
    _assert_same_as(plant, arm_symbolic)
    assert _allocates(plant)  # the functions as written: heap arrays again


@pytest.mark.parametrize("cache", [True, False])
def test_the_benchmark_switch_compiles_the_functions_as_written(monkeypatch, arm_symbolic, cache):
    # benchmarks/bench_stack.py times plain numba with mechanical._STACKIFY = False: on both routes (the disk
    # cache and in memory) that kernel must be the functions as written (heap arrays), with the same results
    from mpadrc.plants import mechanical

    monkeypatch.setattr(mechanical, "_STACKIFY", False)
    plant = MechanicalPlant.from_functions(
        2, inertia=af.inertia, coriolis=af.coriolis, gravity=af.gravity, name="arm plain numba", cache=cache
    )
    assert plant.compiled
    assert plant.cache_hit is False
    assert _allocates(plant)
    _assert_same_as(plant, arm_symbolic)
