"""LinearPlant: the plant class of Eq. (21), x'' = -A1 x' - A0 x + G(t) + B tau."""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mpadrc
from mpadrc.plants.linear import LinearPlant
from mpadrc.plants.protocol import Linearization
from mpadrc_gouvea2023.plant import WingModel


def _random_plant(rng, n, p, g="const"):
    A1 = rng.normal(size=(n, n))
    A0 = rng.normal(size=(n, n))
    B = rng.normal(size=(n, p))
    G = rng.normal(size=n) if g == "const" else (lambda t: np.sin(t) * np.arange(1.0, n + 1))
    return LinearPlant(A1=A1, A0=A0, B=B, G=G)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(n=st.integers(1, 6), p=st.integers(1, 6), seed=st.integers(0, 2**31))
def test_linearization_reproduces_matrices_exactly(n, p, seed):
    rng = np.random.default_rng(seed)
    plant = _random_plant(rng, n, p)
    x, xd, tau = rng.normal(size=n), rng.normal(size=n), rng.normal(size=p)
    lin = plant.linearize(x, xd, tau)
    np.testing.assert_array_equal(lin.A1, plant.A1)
    np.testing.assert_array_equal(lin.A0, plant.A0)
    np.testing.assert_array_equal(lin.B, plant.B)
    np.testing.assert_array_equal(lin.G, plant.disturbance())
    sys = plant.linearize(x, xd, tau).ss()
    assert isinstance(sys, control.StateSpace)
    np.testing.assert_array_equal(sys.A, np.block([[np.zeros((n, n)), np.eye(n)], [-plant.A0, -plant.A1]]))
    np.testing.assert_array_equal(sys.B, np.vstack([np.zeros((n, p)), plant.B]))
    np.testing.assert_array_equal(sys.C, np.hstack([np.eye(n), np.zeros((n, n))]))
    np.testing.assert_array_equal(sys.D, np.zeros((n, p)))


def test_acceleration_is_equation_21_and_linear():
    rng = np.random.default_rng(4)
    plant = _random_plant(rng, 3, 2, g="fun")
    x, xd, tau = rng.normal(size=3), rng.normal(size=3), rng.normal(size=2)
    t = 0.7
    expect = -plant.A1 @ xd - plant.A0 @ x + np.sin(t) * np.arange(1.0, 4.0) + plant.B @ tau
    np.testing.assert_allclose(plant.acceleration(x, xd, tau, t), expect, rtol=1e-15)
    lin = plant.linearize(x, xd, tau, t)
    np.testing.assert_allclose(lin.xdd0, expect, rtol=1e-15)
    # affine model exact everywhere (not only at the point)
    x2, xd2, tau2 = rng.normal(size=3), rng.normal(size=3), rng.normal(size=2)
    np.testing.assert_allclose(
        -lin.A1 @ xd2 - lin.A0 @ x2 + lin.G + lin.B @ tau2, plant.acceleration(x2, xd2, tau2, t), rtol=1e-13, atol=1e-14
    )


def test_wing_linearization_has_the_same_result_type():
    wing = WingModel.from_set("sim1")
    lin = wing.linearization([0.1, 0.2, 0.3], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert isinstance(lin, Linearization) and lin.n == 3 and lin.method == "complex-step"
    # the wing's local model can be wrapped in the generic class
    plant = LinearPlant(A1=lin.A1, A0=lin.A0, B=lin.B, G=lin.G)
    np.testing.assert_allclose(plant.acceleration(lin.x0, lin.xd0, lin.tau0), lin.xdd0, rtol=1e-10, atol=1e-10)


def test_zero_disturbance_by_default_and_immutable():
    plant = LinearPlant(A1=[[1.0]], A0=[[4.0]], B=[[2.0]])
    assert plant.n == 1 and plant.p == 1
    np.testing.assert_array_equal(plant.disturbance(3.0), [0.0])
    assert plant.acceleration([1.0], [0.0], [0.5]).tolist() == [-3.0]
    assert not plant.A1.flags.writeable
    with pytest.raises(AttributeError):
        plant.A1 = np.eye(1)  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"A1": [[1.0, 0.0]], "A0": [[1.0]], "B": [[1.0]]}, "A1 must be square"),
        ({"A1": [[1.0]], "A0": [[1.0, 2.0]], "B": [[1.0]]}, "A0 must be a 1x1"),
        ({"A1": [[1.0]], "A0": [[1.0]], "B": [1.0]}, "B must be a 1xn"),
        ({"A1": [[np.nan]], "A0": [[1.0]], "B": [[1.0]]}, "A1 must be finite"),
        ({"A1": [[1.0]], "A0": [[1.0]], "B": [[1.0]], "G": [1.0, 2.0]}, "G must have shape"),
    ],
)
def test_bad_construction(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LinearPlant(**kwargs)


def test_bad_call_arguments():
    plant = LinearPlant(A1=np.eye(2), A0=np.eye(2), B=np.ones((2, 1)), G=lambda t: np.array([t, np.nan]))
    with pytest.raises(ValueError, match="^q must have shape"):
        plant.acceleration([1.0], [0.0, 0.0], [0.0])
    with pytest.raises(ValueError, match="^tau must have shape"):
        plant.acceleration([1.0, 0.0], [0.0, 0.0], [0.0, 1.0])
    with pytest.raises(ValueError, match=r"^G\(t\) must be finite"):
        plant.acceleration([1.0, 0.0], [0.0, 0.0], [0.0])
    with pytest.raises(ValueError, match="^t must be finite"):
        plant.disturbance(np.inf)


# ---------------------------------------------------------------------- the contract kernel
class _Opaque:
    """A plain Python object: numba cannot type attribute access on it."""

    amp = 0.5


def _g_numba(t):
    return np.array([np.sin(t), 0.5 * np.cos(2.0 * t), -1.0])


_OPAQUE = _Opaque()


def _g_python(t):
    return _OPAQUE.amp * np.array([2.0 * np.sin(t), np.cos(2.0 * t), -2.0])


def _square_plant(seed, G):
    rng = np.random.default_rng(seed)
    return mpadrc.LinearPlant(
        A1=rng.normal(size=(3, 3)),
        A0=rng.normal(size=(3, 3)),
        B=rng.normal(size=(3, 3)) + 3 * np.eye(3),
        G=G,
        axis_names=("x", "y", "z"),
    )


def _kernel_accel(k, q, qd, tau, t):
    out = np.empty(k.n)
    status = k.accel(q, qd, tau, t, np.zeros(k.n_wind), k.prm, out)
    return status, out


@pytest.mark.parametrize("G", [None, [1.0, -2.0, 0.5], _g_numba, _g_python], ids=["zero", "const", "numba", "python"])
def test_kernel_accel_and_computed_torque_are_equation_21(G):
    import warnings

    plant = _square_plant(5, G)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        k = plant.kernel()
    fallbacks = [w for w in caught if issubclass(w.category, mpadrc.plants.PythonFallbackWarning)]
    if G is _g_python:
        assert not k.compiled and len(fallbacks) == 1
        msg = str(fallbacks[0].message)
        assert "numba cannot compile" in msg and "slower" in msg and "us per acceleration call" in msg
    else:
        assert k.compiled and not fallbacks
    assert k.n == 3 and k.n_wind == 0
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, qd, tau, t = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3), float(rng.uniform(0, 5))
        status, out = _kernel_accel(k, q, qd, tau, t)
        assert status == 0
        np.testing.assert_allclose(out, plant.acceleration(q, qd, tau, t), rtol=1e-13, atol=1e-13)
        torque = np.empty(3)
        k.computed_torque(q, qd, out, t, k.prm, torque)
        np.testing.assert_allclose(torque, tau, rtol=1e-10, atol=1e-12)


def test_transition_is_the_exact_zoh_step():
    plant = _square_plant(2, [0.3, -0.1, 0.2])
    k = plant.kernel()
    A, Bc, g = k.transition
    Ts = 0.05
    Phi, Gam, gam = mpadrc.plants.linear.zoh(k.transition, Ts)
    # python-control's ZOH of the same system with the constant g as a unit input
    sysd = control.c2d(control.ss(A, np.hstack([Bc, g[:, None]]), np.eye(6), np.zeros((6, 4))), Ts, "zoh")
    np.testing.assert_allclose(Phi, sysd.A, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(Gam, sysd.B[:, :3], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(gam, sysd.B[:, 3], rtol=1e-12, atol=1e-14)
    assert _square_plant(2, None).kernel().transition[2] is None
    assert _square_plant(2, _g_numba).kernel().transition is None


def test_mechanical_view_reproduces_equation_21():
    plant = _square_plant(3, [0.3, -0.1, 0.2])
    rng = np.random.default_rng(1)
    q, qd, tau = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    M = plant.inertia(q)
    lhs = M @ plant.acceleration(q, qd, tau) + plant.coriolis(q, qd) @ qd + plant.gravity(q)
    np.testing.assert_allclose(lhs, tau + plant.external(q, qd, 0.0), rtol=1e-12, atol=1e-12)


def test_hold_torque_and_axis_names():
    plant = _square_plant(4, [0.3, -0.1, 0.2])
    lin = plant.linearize([0.1, 0.2, 0.3])
    np.testing.assert_allclose(lin.xdd0, 0.0, atol=1e-12)
    assert lin.axis_names == ("x", "y", "z") and lin.ss().output_labels == ["x", "y", "z"]
    with pytest.raises(ValueError, match="no wind input"):
        plant.acceleration(np.zeros(3), np.zeros(3), np.zeros(3), wind=[1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="kernel needs a square B"):
        mpadrc.LinearPlant(A1=np.eye(2), A0=np.eye(2), B=np.ones((2, 1))).kernel()


def test_kernel_is_built_once_and_warns_once():
    import warnings

    plant = _square_plant(6, _g_python)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        k1, k2 = plant.kernel(), plant.kernel()
    assert k1 is k2
    assert sum(issubclass(w.category, mpadrc.plants.PythonFallbackWarning) for w in caught) == 1


def test_pickles_without_its_kernel():
    import pickle

    plant = _square_plant(6, [0.1, 0.2, 0.3])
    plant.kernel()
    twin = pickle.loads(pickle.dumps(plant))
    np.testing.assert_array_equal(twin.A1, plant.A1)
    q = np.array([0.1, -0.2, 0.3])
    np.testing.assert_array_equal(
        _kernel_accel(twin.kernel(), q, q, q, 0.0)[1], _kernel_accel(plant.kernel(), q, q, q, 0.0)[1]
    )
