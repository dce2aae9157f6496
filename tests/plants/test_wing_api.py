"""The public WingModel API: values, linearization, boundary validation."""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import pytest
from _wing_helpers import VARIANTS, random_states
from hypothesis import given, settings
from hypothesis import strategies as st

from mpadrc_gouvea2023.plant.aero import aero_torque, aero_torque_reference
from mpadrc_gouvea2023.plant.kernels import wing_acceleration_reference
from mpadrc_gouvea2023.plant.params import AeroParams, WingParams
from mpadrc_gouvea2023.plant.wing import WingModel

Q = np.array([0.1, 0.2, 0.3])
QD = np.array([1.0, -2.0, 0.5])
TAU = np.array([0.01, -0.02, 0.005])
WIND = np.array([1.0, -2.0, 3.0])


@pytest.fixture(params=VARIANTS)
def wing(request) -> WingModel:
    return WingModel.from_set("gouvea2023-sim1", variant=request.param)


def test_defaults_and_shapes(wing):
    assert WingModel.from_set("sim1").variant == "derived"
    assert wing.inertia(Q).shape == (3, 3)
    assert wing.coriolis(Q, QD).shape == (3, 3)
    assert wing.gravity(Q).shape == (3,)
    assert wing.aero_torque(Q, QD).shape == (3,)
    assert wing.acceleration(Q, QD, TAU).shape == (3,)
    assert wing.input_matrix(Q).shape == (3, 3)
    assert isinstance(wing.linearize(Q, QD, TAU, wind=WIND).ss(), control.StateSpace)
    e = wing.energy(Q, QD)
    assert e.total == pytest.approx(e.kinetic + e.potential)
    assert e.kinetic == pytest.approx(0.5 * QD @ wing.inertia(Q) @ QD, rel=1e-13)


def test_acceleration_solves_equation_1(wing):
    """M qdd + C qd + N = tau + tau_v (Eq. (1)) with aerodynamics and wind."""
    qdd = wing.acceleration(Q, QD, TAU, wind=WIND)
    lhs = wing.inertia(Q) @ qdd + wing.coriolis(Q, QD) @ QD + wing.gravity(Q)
    rhs = TAU + wing.aero_torque(Q, QD, wind=WIND)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-12, atol=1e-15)
    assert np.abs(wing.aero_torque(Q, QD, wind=WIND)).max() > 1e-4  # aero really on


def test_kernel_matches_plain_numpy_reference(wing):
    rng = np.random.default_rng(21)
    qs, qds = random_states(rng, 200)
    args = wing.kernel_args()
    for q, qd in zip(qs, qds, strict=True):
        tau = rng.normal(0.0, 0.05, 3)
        wind = rng.normal(0.0, 3.0, 3)
        fast = wing.acceleration(q, qd, tau, wind)
        ref = wing_acceleration_reference(q, qd, tau, wind, args.prm, args.gl_x, args.gl_w, args.variant)
        np.testing.assert_allclose(fast, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())
        np.testing.assert_allclose(wing.acceleration_reference(q, qd, tau, wind), ref)


def test_aero_torque_is_the_aero_module(wing):
    expect = aero_torque(Q, QD, WIND, wing=wing.params, aero=wing.aero)
    np.testing.assert_allclose(wing.aero_torque(Q, QD, WIND), expect, rtol=1e-15)
    args = wing.kernel_args()
    ref = aero_torque_reference(Q, QD, WIND, args.prm, args.gl_x, args.gl_w)
    np.testing.assert_allclose(wing.aero_torque(Q, QD, WIND), ref, rtol=1e-12, atol=1e-14 * np.abs(ref).max())
    off = wing.without_aero()
    np.testing.assert_array_equal(off.aero_torque(Q, QD, WIND), 0.0)
    assert off.kernel_params()[6] == 0.0 and wing.kernel_params()[6] == 1.0


def test_input_matrix_is_inverse_inertia(wing):
    np.testing.assert_allclose(wing.input_matrix(Q) @ wing.inertia(Q), np.eye(3), atol=1e-11)


def test_kernel_params_layout():
    w = WingModel.from_set(
        "gouvea2023-sim2", aero=AeroParams(air_density_kg_m3=1.1, normal_force_coefficient=1.5, span_points=5)
    )
    p = w.params
    np.testing.assert_array_equal(
        w.kernel_params(), [p.wing_mass_kg, p.chord_m, p.span_m, p.gravity_m_s2, 1.1, 1.5, 1.0]
    )
    args = w.kernel_args()
    assert args.gl_x.shape == (5,) and args.gl_w.sum() == pytest.approx(p.span_m)
    assert args.variant == 0 and w.with_variant("appendix-a").kernel_args().variant == 1
    w.kernel_params()[0] = 99.0  # a copy: the model is unaffected
    assert w.kernel_params()[0] == p.wing_mass_kg


def _fd_jacobians(wing, q, qd, tau, wind, h=1e-6):
    f = lambda *x: wing.acceleration(*x)  # noqa: E731
    jq, jqd, jt, jw = (np.empty((3, 3)) for _ in range(4))
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        jq[:, k] = (f(q + e, qd, tau, wind) - f(q - e, qd, tau, wind)) / (2 * h)
        jqd[:, k] = (f(q, qd + e, tau, wind) - f(q, qd - e, tau, wind)) / (2 * h)
        jt[:, k] = (f(q, qd, tau + e, wind) - f(q, qd, tau - e, wind)) / (2 * h)
        jw[:, k] = (f(q, qd, tau, wind + e) - f(q, qd, tau, wind - e)) / (2 * h)
    return jq, jqd, jt, jw


@settings(max_examples=25, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31), variant=st.sampled_from(VARIANTS))
def test_linearization_matches_finite_differences(seed, variant):
    rng = np.random.default_rng(seed)
    wing = WingModel.from_set("gouvea2023-sim1", variant=variant)
    qs, qds = random_states(rng, 1, beta_max=np.deg2rad(70))
    q, qd = qs[0], qds[0]
    tau = rng.normal(0.0, 0.05, 3)
    wind = rng.normal(0.0, 3.0, 3)
    lin = wing.linearization(q, qd, tau, wind)
    jq, jqd, jt, jw = _fd_jacobians(wing, q, qd, tau, wind)
    for got, fd in ((-lin.A0, jq), (-lin.A1, jqd), (lin.B, jt), (lin.E, jw)):
        np.testing.assert_allclose(got, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
    # the affine model is exact at the point (Eq. (21) with constant G)
    qdd = -lin.A1 @ qd - lin.A0 @ q + lin.G + lin.B @ tau + lin.E @ wind
    np.testing.assert_allclose(qdd, wing.acceleration(q, qd, tau, wind), rtol=1e-9, atol=1e-9 * np.abs(qdd).max())


def test_linearize_statespace_structure(wing):
    lin = wing.linearization(Q, QD, TAU, WIND)
    sys = wing.linearize(Q, QD, TAU, wind=WIND).ss()
    assert sys.nstates == 6 and sys.ninputs == 3 and sys.noutputs == 3
    np.testing.assert_array_equal(sys.A[:3, 3:], np.eye(3))
    np.testing.assert_array_equal(sys.A[3:, :3], -lin.A0)
    np.testing.assert_array_equal(sys.A[3:, 3:], -lin.A1)
    np.testing.assert_array_equal(sys.B[3:], lin.B)
    np.testing.assert_array_equal(sys.C, np.hstack([np.eye(3), np.zeros((3, 3))]))
    np.testing.assert_allclose(lin.B, wing.input_matrix(Q))
    assert not lin.A0.flags.writeable
    with pytest.raises(dataclasses.FrozenInstanceError):
        lin.A1 = None  # type: ignore[misc]


def test_at_rest_in_still_air_there_is_no_damping(wing):
    """h = C qd is quadratic and v|v| has zero slope at v = 0: A1 = 0 at rest in still air."""
    q0 = np.array([0.2, 0.3, -0.1])
    lin = wing.linearization(q0, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(lin.A1, 0.0, atol=1e-12)
    np.testing.assert_allclose(lin.xdd0, -np.linalg.solve(wing.inertia(q0), wing.gravity(q0)), rtol=1e-12)
    # with wind, the aerodynamics damps: A1 no longer vanishes
    windy = wing.linearization(q0, np.zeros(3), np.zeros(3), wind=[0.0, 0.0, 3.0])
    assert np.abs(windy.A1).max() > 1.0


def test_envelope():
    w = WingModel.from_set("sim1")
    assert w.in_envelope([3.0, np.deg2rad(79.9), -3.0])
    assert not w.in_envelope([0.0, np.deg2rad(80.1), 0.0])
    assert w.in_envelope([0.0, 2 * np.pi + 0.1, 0.0])


# ---------------------------------------------------------------- boundary validation
@pytest.mark.parametrize(
    ("method", "args", "name"),
    [
        ("inertia", ([0.1, 0.2],), "q"),
        ("inertia", ([[0.1, 0.2, 0.3]],), "q"),
        ("inertia", ([0.1, np.nan, 0.3],), "q"),
        ("inertia", (["a", "b", "c"],), "q"),
        ("coriolis", (Q, [1.0, np.inf, 0.0]), "qd"),
        ("gravity", ("0.1",), "q"),
        ("aero_torque", (Q, QD, [0.0, 0.0]), "wind"),
        ("acceleration", (Q, QD, [0.0, 0.0, np.nan]), "tau"),
        ("acceleration", (Q, QD, TAU, [np.nan, 0, 0]), "wind"),
        ("input_matrix", ([0, 0, 0, 0],), "q"),
        ("linearize", (Q, QD[:2], TAU), "qd"),
        ("energy", (Q, None), "qd"),
    ],
)
def test_bad_input_names_the_argument(method, args, name):
    w = WingModel.from_set("sim1")
    with pytest.raises(ValueError, match=rf"^{name} must"):
        getattr(w, method)(*args)


def test_singular_configuration_is_rejected():
    w = WingModel.from_set("sim1")
    with pytest.raises(ValueError, match=r"q\[1\] \(beta\).*singular"):
        w.acceleration([0.0, np.pi / 2, 0.0], QD, TAU)
    with pytest.raises(ValueError, match="singular"):
        w.input_matrix([0.0, -np.pi / 2, 0.0])
    w.inertia([0.0, np.pi / 2, 0.0])  # M itself can be evaluated


def test_unknown_variant_and_set():
    with pytest.raises(ValueError, match="valid: derived, appendix-a"):
        WingModel.from_set("sim1", variant="printed")
    with pytest.raises(ValueError, match="unknown parameter set 'sim3'.*gouvea2023-sim1"):
        WingModel.from_set("sim3")
    with pytest.raises(ValueError, match="wing_mass_kg"):
        WingModel(WingParams(span_m=0.2, chord_m=0.1, wing_mass_kg=-1.0))
    with pytest.raises(ValueError, match="params must be a WingParams"):
        WingModel("sim1")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="aero must be an AeroParams"):
        WingModel.from_set("sim1", aero={"enabled": False})  # type: ignore[arg-type]


def test_model_is_immutable():
    w = WingModel.from_set("sim1")
    with pytest.raises(dataclasses.FrozenInstanceError):
        w.variant = "appendix-a"  # type: ignore[misc]
    args = w.kernel_args()
    args.prm[0] = 1.0  # a copy
    assert w.kernel_params()[0] == w.params.wing_mass_kg


def test_the_study_scenarios_write_out_the_flapping_reference():
    """sim1 and sim2 write the flapping profile as a sinusoid table: it is default_flapping(4 Hz), bit for bit."""
    import numpy as np

    from mpadrc.sim.scenario import load_scenario
    from mpadrc_gouvea2023.plant import default_flapping

    t = np.linspace(0.0, 0.5, 1001)
    want = default_flapping(4.0).evaluate(t)
    for name in ("sim1", "sim2", "wing-bench"):
        got = load_scenario(name).reference.evaluate(t)
        for a, b in zip(got, want, strict=True):
            assert np.array_equal(a, b), name


def test_the_wing_is_offered_by_name_with_its_aerodynamics_as_an_option():
    import mpadrc
    from mpadrc.errors import InputError
    from mpadrc_gouvea2023.plant import AeroParams

    assert mpadrc.plants.available()["wing"] == ("gouvea2023-sim1", "gouvea2023-sim2")
    w = mpadrc.plant("wing", "sim2", aero={"span_points": 4, "enabled": False})
    assert w.params.name == "gouvea2023-sim2" and w.aero == AeroParams(span_points=4, enabled=False)
    with pytest.raises(InputError, match=r"^option aero: unknown key\(s\) \['rho'\]; valid: air_density_kg_m3"):
        mpadrc.plant("wing", aero={"rho": 1.2})
