"""The generated C against the Python discretized controller: one step to a derived bound, and in closed loop."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from _ccompile import CController, assert_plant_c_matches, compile_shared

from mpadrc.controllers import augmented_pd, ladrc, mp_adrc
from mpadrc.export import delta_form, generate_c, innovation_form, plant_model_c
from mpadrc.export.wordlength import (
    UNIT_ROUNDOFF,
    abs_expression,
    expression_error_terms,
    gamma,
    reference_step,
    step_error_bound,
)
from mpadrc_gouvea2023.plant.wing import WingModel

WING = WingModel.from_set("gouvea2023-sim1")
TAU_MAX = np.array([30.0, 25.0, 5.0])


def _controllers():
    return {
        "mp-adrc": mp_adrc(80.0, 3e3, [2.42, 2.32, 0.094]),
        "ladrc": ladrc(WING.input_matrix(np.zeros(3)), 3e3, omega_c=60.0),
        "pd": augmented_pd(4096.0, 89.6, 1e-3, n=3),
    }


@pytest.fixture(
    scope="module",
    params=[(c, p) for c in ("mp-adrc", "ladrc", "pd") for p in ("double", "float")],
    ids=lambda x: f"{x[0]}-{x[1]}",
)
def compiled(request, tmp_path_factory):
    name, prec = request.param
    ctrl = _controllers()[name]
    pc = plant_model_c(WING, prefix="t", rname="t_real", precision=prec) if name == "pd" else None
    gen = generate_c(ctrl, 2e-4, TAU_MAX, precision=prec, prefix="t", plant_c=pc, source="tests")
    lib = compile_shared(gen, tmp_path_factory.mktemp(f"{name}-{prec}"))
    return ctrl, gen, CController(lib, gen), pc


def _ff_reference(pc, q, qd, qdd, precision):
    """The computed torque in double and its bound (module docstring of mpadrc.export.wordlength)."""
    syms = pc.ff_symbols
    vals = [*q, *qd, *qdd]
    f = sp.lambdify(syms, list(pc.ff_exprs), "numpy")
    fa = sp.lambdify(syms, [abs_expression(e) for e in pc.ff_exprs], "numpy")
    ks = [expression_error_terms(e) for e in pc.ff_exprs]
    ref = np.array(f(*vals), dtype=float)
    absval = np.array(fa(*vals), dtype=float)
    u, ud = UNIT_ROUNDOFF[precision], UNIT_ROUNDOFF["double"]
    bound = np.array([(gamma(k, u) + gamma(k, ud)) * a for k, a in zip(ks, absval, strict=True)])
    return ref, bound


def _representable(a, dtype):
    return np.asarray(a, dtype=dtype).astype(float)


def test_api_and_reset(compiled):
    ctrl, gen, c, _ = compiled
    assert c.state_size() == ctrl.n_states + ctrl.n == gen.state_size  # the states, then the held torque
    c.state[:] = 1.0
    c.reset()
    assert np.all(c.state == 0.0)


def test_one_step_within_derived_bound(compiled):
    """Random and saturating states and inputs: tau and x+ within the a-priori bound of the C type."""
    ctrl, gen, c, pc = compiled
    assert gen.realization == ("innovation" if ctrl.name == "mp-adrc" else "delta")
    df = delta_form(ctrl, gen.Ts) if gen.realization == "delta" else innovation_form(ctrl, gen.Ts)
    rng = np.random.default_rng(13)
    n, ns = ctrl.n, ctrl.n_states
    dt = c.dtype
    worst = 0.0
    for trial in range(200):
        scale = 10.0 ** rng.uniform(-3, 1)
        x = _representable(rng.normal(size=ns) * scale * 10, dt)
        y, r = (_representable(rng.normal(size=n) * scale, dt) for _ in range(2))
        rd, rdd = _representable(rng.normal(size=n) * 5, dt), _representable(rng.normal(size=n) * 50, dt)
        ff, ffb = (None, None)
        if pc is not None:
            ff, ffb = _ff_reference(pc, r, rd, rdd, gen.precision)
        x_ref, tau_ref = reference_step(df, x, y, r, rd, rdd, TAU_MAX, ff=ff)
        e_u, e_x = step_error_bound(df, x, y, r, rd, rdd, gen.precision, ff_bound=ffb)
        c.state[:ns] = x
        tau = c.step(y, r, rd, rdd).astype(float)
        assert c.status == 0 and np.all(c.state[ns:] == tau)  # the applied torque is kept as the held one
        err_u = np.abs(tau - tau_ref)
        err_x = np.abs(c.state[:ns].astype(float) - x_ref)
        assert np.all(err_u <= e_u), (trial, err_u, e_u)
        assert np.all(err_x <= e_x), (trial, err_x, e_x)
        worst = max(
            worst, float(np.max(err_u / np.maximum(e_u, 1e-300))), float(np.max(err_x / np.maximum(e_x, 1e-300)))
        )
    print(f"{ctrl.name} {gen.precision}: worst observed error / derived bound = {worst:.3g}")
    # the bound is not vacuous: the observed error uses a visible part of it in float
    if gen.precision == "float":
        assert worst > 1e-3


def test_delta_form_is_the_engines_discretization():
    """Delta + I and Bd equal LinearController.discretize's Ad, Bd to expm's accuracy."""
    for ctrl in _controllers().values():
        for Ts in (1e-6, 2e-4, 1e-2):
            d = ctrl.discretize(Ts, warn=False)
            df = delta_form(ctrl, Ts)
            eps = np.finfo(float).eps
            nA = 1.0 + np.linalg.norm(ctrl.A * Ts, 1)
            assert np.max(np.abs(np.eye(ctrl.n_states) + df.Delta - d.Ad)) <= 1e3 * eps * nA
            assert np.max(np.abs(df.Bd - d.Bd)) <= 1e3 * eps * nA * max(1.0, np.max(np.abs(d.Bd)))


def test_feedforward_matches_engine():
    """The exported computed torque (double) equals the engine's (the wing kernel's computed_torque) to the
    derived bound."""
    pc = plant_model_c(WING, prefix="t", rname="t_real", precision="double")
    rng = np.random.default_rng(5)
    k = WING.kernel()
    for _ in range(50):
        q, qd, qdd = rng.normal(size=3), rng.normal(size=3) * 10, rng.normal(size=3) * 100
        out = np.zeros(3)
        k.computed_torque(q, qd, qdd, 0.0, k.prm, out)
        ref, bound = _ff_reference(pc, q, qd, qdd, "double")
        assert np.all(np.abs(out - ref) <= 2 * bound + 1e-300)


def test_plant_functions_match_wing(tmp_path):
    """M, C, N exported for the wing equal WingModel.inertia / coriolis / gravity."""
    import ctypes

    pc = plant_model_c(WING, prefix="pl", rname="pl_real", precision="double")
    gen = generate_c(augmented_pd(1.0, 1.0, 1e-3, n=3), 1e-3, 30.0, prefix="pl", plant_c=pc)
    lib = compile_shared(gen, tmp_path)
    P = ctypes.POINTER(ctypes.c_double)
    rng = np.random.default_rng(2)
    for _ in range(20):
        q, qd = rng.normal(size=3), rng.normal(size=3)
        M, C, N = np.zeros(9), np.zeros(9), np.zeros(3)
        lib.pl_plant_inertia(q.ctypes.data_as(P), M.ctypes.data_as(P))
        lib.pl_plant_coriolis(q.ctypes.data_as(P), qd.ctypes.data_as(P), C.ctypes.data_as(P))
        lib.pl_plant_gravity(q.ctypes.data_as(P), N.ctypes.data_as(P))
        np.testing.assert_allclose(M.reshape(3, 3), WING.inertia(q), rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(C.reshape(3, 3), WING.coriolis(q, qd), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(N, WING.gravity(q), rtol=1e-13, atol=1e-14)


def _closed_loop_c(c, ref, Ts, steps, plant=WING):
    """The nonlinear plant (the wing by default; RK4, one step per period, still air) with the C controller
    stepping every Ts."""
    q, qd = np.zeros(plant.n), np.zeros(plant.n)
    qs, taus = [], []
    c.reset()
    for k in range(steps):
        rs = ref.evaluate(np.array([k * Ts]))
        tau = c.step(q, rs.r[0], rs.r_dot[0], rs.r_ddot[0]).astype(float)
        qs.append(q.copy())
        taus.append(tau)
        h = Ts

        def f(qq, vv, tau=tau):
            return plant.acceleration(qq, vv, tau)

        a1 = f(q, qd)
        a2 = f(q + 0.5 * h * qd, qd + 0.5 * h * a1)
        v2 = qd + 0.5 * h * a1
        a3 = f(q + 0.5 * h * v2, qd + 0.5 * h * a2)
        v3 = qd + 0.5 * h * a2
        a4 = f(q + h * v3, qd + h * a3)
        v4 = qd + h * a3
        q = q + h / 6.0 * (qd + 2 * v2 + 2 * v3 + v4)
        qd = qd + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
    return np.array(qs), np.array(taus)


@pytest.mark.parametrize("name", ["mp-adrc", "pd"])
def test_closed_loop_matches_engine(tmp_path, name):
    """A nonlinear run with the C controller in the loop equals mpadrc.sim.engine.simulate (no noise).

    From rest with the flapping reference (gamma starts 0.3 rad away: the start saturates), 0.1 s at
    Ts = 2e-4 s, RK4 with one step per period on both sides.  Double: max |q_C - q_engine| <= 1e-9 rad
    (round-off carried through 500 periods).  Float: the loop amplifies a per-period perturbation by the
    same factor whatever its source, and the double run measures that factor for perturbations of size
    u_double (plant- and controller-side round-off); float32's are u_float / u_double = 2^29 times larger,
    so the float run must stay within 2^29 times the double run's discrepancy (floored at 1e-15 rad).
    """
    from mpadrc.controllers import Actuator
    from mpadrc.sim.engine import simulate
    from mpadrc_gouvea2023.plant import default_flapping

    Ts, steps = 2e-4, 500
    d = np.diag(WING.input_matrix(np.zeros(3)))
    wc = 100.0  # PD: the same closed-loop bandwidth on every axis (K = wc^2 / B_ii, 2 wc / B_ii)
    ctrl = mp_adrc(80.0, 3e3, 800.0 / d) if name == "mp-adrc" else augmented_pd(wc**2 / d, 2 * wc / d, 1e-3)
    ref = default_flapping()
    res = simulate(WING, ctrl, ref, Ts=Ts, duration=steps * Ts, substeps=1, actuator=Actuator(30.0), record_every=1)
    assert not res.metrics.diverged
    assert np.max(np.abs(res.tau)) > 0.1  # the loop did something
    err = {}
    for precision in ("double", "float"):
        pc = plant_model_c(WING, prefix="cl", rname="cl_real", precision=precision) if name == "pd" else None
        gen = generate_c(ctrl, Ts, 30.0, precision=precision, prefix="cl", plant_c=pc)
        c = CController(compile_shared(gen, tmp_path / precision), gen)
        q_c, _ = _closed_loop_c(c, ref, Ts, steps)
        assert q_c.shape == res.q.shape
        err[precision] = float(np.max(np.abs(q_c - res.q)))
    print(f"{name}: max |q_C - q_engine| = {err['double']:.3g} rad (double), {err['float']:.3g} rad (float)")
    assert err["double"] <= 1e-9
    ratio = UNIT_ROUNDOFF["float"] / UNIT_ROUNDOFF["double"]
    assert err["float"] <= ratio * max(err["double"], 1e-15)


@pytest.mark.parametrize("name", ["two-link-arm", "rigid-body"])
def test_builtin_mechanical_plants_export(tmp_path, name):
    """M, C, N of the arm and the rigid body (MechanicalPlant.from_symbolic) exported as C equal the plant's."""
    import mpadrc

    assert_plant_c_matches(mpadrc.plant(name), tmp_path, seed=4)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_holds_the_last_torque(compiled, bad):
    """A NaN or infinite measurement or reference: status 1, the last valid torque again, the state unchanged;
    the next finite sample continues from that state (no NaN enters the controller), on every controller."""
    ctrl, gen, c, _ = compiled
    n = ctrl.n
    rng = np.random.default_rng(21)
    c.reset()
    ys = [rng.normal(size=n) * 0.1 for _ in range(6)]
    r, rd, rdd = np.full(n, 0.05), np.zeros(n), np.zeros(n)
    for y in ys[:3]:
        tau = c.step(y, r, rd, rdd)
        assert c.status == 0
    held, state = tau.copy(), c.state.copy()
    assert np.any(held != 0.0)
    for which in range(2):  # y, then r
        for axis in range(n):
            args = [ys[3].copy(), r.copy(), rd, rdd]
            args[which][axis] = bad
            out = c.step(*args)
            assert c.status == 1
            np.testing.assert_array_equal(out, held)
            np.testing.assert_array_equal(c.state, state)
    # the run goes on as if the bad samples had not come
    ref = CController.__new__(CController)
    ref.__dict__.update(c.__dict__)
    ref.state = state.copy()
    for y in ys[3:]:
        a, b = c.step(y, r, rd, rdd), ref.step(y, r, rd, rdd)
        assert c.status == 0 and np.all(np.isfinite(a))
        np.testing.assert_array_equal(a, b)


def test_non_finite_command_is_flagged(compiled):
    """An overflowed state (the command inf or NaN) raises status 2 and holds the last torque too."""
    ctrl, gen, c, _ = compiled
    n, ns = ctrl.n, ctrl.n_states
    c.reset()
    tau = c.step(np.full(n, 0.01), np.zeros(n), np.zeros(n), np.zeros(n))
    assert c.status == 0
    c.state[:ns] = np.inf  # an overflowed state: the command is inf or NaN (inf - inf)
    before = c.state.copy()
    out = c.step(np.full(n, 0.01), np.zeros(n), np.zeros(n), np.zeros(n))
    assert c.status == 2
    np.testing.assert_array_equal(out, tau)
    np.testing.assert_array_equal(c.state, before)


def test_header_documents_the_state_layout(compiled):
    """Every state entry is named with its scale, and the held torque after them."""
    ctrl, gen, c, _ = compiled
    h = gen.header
    n, ns = ctrl.n, ctrl.n_states
    assert f"state[{ns}..{ns + n - 1}]" in h and "last applied torque" in h
    assert f"_STATE_SIZE {ns + n}" in h and "STATUS_INPUT_NOT_FINITE 1" in h
    if ctrl.name == "mp-adrc":
        assert "xi/omega0 of axes 0..2, physical = stored * 3000" in h
