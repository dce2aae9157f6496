"""The compiled engine against independent computations of the same loop."""

from __future__ import annotations

import control
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import mpadrc
from mpadrc.controllers import Actuator, augmented_pd, ladrc, mp_adrc
from mpadrc.sim.engine import DEFAULT_RECORD_SAMPLES, simulate, simulate_continuous
from mpadrc.sim.references import ConstantReference, SinusoidReference
from mpadrc.sim.result import SimulationResult
from mpadrc.sim.signals import ConstantWind, WhiteNoise
from mpadrc_gouvea2023.plant import WingModel
from mpadrc_gouvea2023.plant.params import AeroParams

NOSAT = Actuator(tau_max=float("inf"))


def wing_noaero():
    return WingModel.from_set("gouvea2023-sim1", aero=AeroParams(enabled=False))


def generic_plant():
    A1 = np.array([[2.0, 0.3, 0.0], [0.1, 1.5, 0.2], [0.0, 0.4, 1.0]])
    A0 = np.array([[9.0, 1.0, 0.0], [0.5, 4.0, 0.3], [0.0, 0.2, 6.0]])
    B = np.array([[1300.0, 50.0, -20.0], [40.0, 1400.0, 30.0], [-10.0, 30.0, 1100.0]])
    return mpadrc.LinearPlant(A1=A1, A0=A0, B=B)


def discrete_loop(plant, dctrl, Ts):
    """The sampled closed loop assembled by hand (plant ZOH + controller ZOH), input r."""
    c = dctrl.continuous
    n = c.n
    sysp = control.c2d(
        control.ss(
            np.block([[np.zeros((n, n)), np.eye(n)], [-plant.A0, -plant.A1]]),
            np.vstack([np.zeros((n, n)), plant.B]),
            np.hstack([np.eye(n), np.zeros((n, n))]),
            np.zeros((n, n)),
        ),
        Ts,
        "zoh",
    )
    Y, R, UA = c.input_slice("y"), c.input_slice("r"), c.input_slice("u_applied")
    Cu, Duy, Dur = c.C[:n], c.D[:n, Y], c.D[:n, R]
    Bd_y = dctrl.Bd[:, Y] + dctrl.Bd[:, UA] @ Duy
    Bd_r = dctrl.Bd[:, R] + dctrl.Bd[:, UA] @ Dur
    Ac = dctrl.Ad + dctrl.Bd[:, UA] @ Cu
    Cp = sysp.C
    A = np.block([[sysp.A + sysp.B @ Duy @ Cp, sysp.B @ Cu], [Bd_y @ Cp, Ac]])
    B = np.vstack([sysp.B @ Dur, Bd_r])
    C = np.hstack([Cp, np.zeros((n, c.n_states))])
    return control.ss(A, B, C, np.zeros((n, n)), Ts)


@pytest.mark.parametrize(
    "make",
    [
        lambda: mp_adrc(20.0, 3000.0, np.diag([0.05, 0.04, 0.03])),
        lambda: augmented_pd(40.0, 0.9, 1e-3, n=3, feedforward=False),
        lambda: ladrc(np.diag([1300.0, 1400.0, 1100.0]), 3000.0, omega_c=50.0),
    ],
)
def test_engine_matches_discrete_linear_loop(make):
    """On Eq. (21) with saturation inactive, the engine is the exact sampled loop (round-off)."""
    plant = generic_plant()
    Ts = 2e-5
    ctrl = make()
    ref = SinusoidReference(
        amplitude=(0.1, 0.05, 0.08),
        frequency_hz=(2.0, 3.0, 5.0),
        phase_rad=(0.0, 1.0, 2.0),
        offset=(0.0, 0.01, -0.02),
    )
    if ctrl.name == "ladrc":  # feeds r_dot, r_ddot too; use a constant reference
        ref = ConstantReference((0.1, -0.05, 0.02))
    res = simulate(plant, ctrl, ref, Ts=Ts, duration=0.2, actuator=NOSAT, transient_s=0.0)
    loop = discrete_loop(plant, ctrl.discretize(Ts), Ts)
    k = np.arange(res.t.size)
    r = ref.evaluate(k * Ts).r
    out = control.forced_response(loop, T=k * Ts, U=r.T)
    scale = np.max(np.abs(res.q))
    assert scale > 1e-3  # the loop moved
    np.testing.assert_allclose(res.q, out.outputs.T, atol=1e-10 * scale)


@pytest.mark.parametrize(
    "make", [lambda: mp_adrc(80.0, 3e4, 5000.0, n=3), lambda: augmented_pd(4096.0, 89.6, 1e-4, n=3)]
)
def test_sampled_controller_is_its_zoh_discretization(make):
    """Frozen plant (B = 0): the engine's torque for input y = noise equals forced_response of
    the ZOH-discretized controller, so both have the same frequency response."""
    plant = mpadrc.LinearPlant(A1=np.zeros((3, 3)), A0=np.zeros((3, 3)), B=np.zeros((3, 3)))
    ctrl = make()
    if ctrl.feedforward:
        ctrl = augmented_pd(4096.0, 89.6, 1e-4, n=3, feedforward=False)
    Ts = 1e-6
    noise = WhiteNoise(1e-3, seed=7)
    res = simulate(plant, ctrl, Ts=Ts, duration=2e-3, noise=noise, actuator=NOSAT)
    y = noise.samples(res.t.size, n=3)
    d = ctrl.discretize(Ts).ss()
    U = np.zeros((d.ninputs, y.shape[0]))
    U[ctrl.input_slice("y")] = y.T
    U[ctrl.input_slice("u_applied")] = res.tau.T  # the applied torque fed back (= command)
    out = control.forced_response(d, T=res.t, U=U)
    np.testing.assert_allclose(res.signals["tau_cmd"], out.outputs[:3].T, rtol=1e-9, atol=1e-9 * np.abs(res.tau).max())


def _numpy_closed_loop(wing, ctrl, ref):
    n = 3

    def rhs(t, x):
        q, qd, xc = x[:n], x[n : 2 * n], x[2 * n :]
        r = ref.evaluate(np.array([t]))
        w = np.concatenate([q, r.r[0], r.r_dot[0], r.r_ddot[0], np.zeros(n)])
        u = ctrl.C[:n] @ xc + ctrl.D[:n] @ w
        w[4 * n :] = u
        dxc = ctrl.A @ xc + ctrl.B @ w
        return np.concatenate([qd, wing.acceleration(q, qd, u), dxc])

    return rhs


def test_continuous_engine_matches_solve_ivp_on_the_wing():
    """Noise off, saturation inactive: RK4 engine vs LSODA (tight) within 1e-6 rad."""
    wing = wing_noaero()
    ctrl = mp_adrc(20.0, 3000.0, 0.05, n=3)
    ref = SinusoidReference(
        amplitude=(0.05, 0.1, 0.05),
        frequency_hz=(4.0, 4.0, 4.0),
        phase_rad=(0.0, 0.5, 1.0),
        offset=(0.0, 0.0, 0.0),
    )
    T = 0.05
    run = simulate_continuous(wing, ctrl, ref, h=2e-5, duration=T, actuator=NOSAT, record_every=50)
    sol = solve_ivp(
        _numpy_closed_loop(wing, ctrl, ref),
        (0.0, T),
        np.zeros(6 + ctrl.n_states),
        method="LSODA",
        rtol=1e-11,
        atol=1e-13,
        t_eval=run.t,
    )
    assert sol.success
    assert np.max(np.abs(run.q)) > 1e-3
    np.testing.assert_allclose(run.q, sol.y[:3].T, atol=1e-6)


def test_rk4_converges_at_fourth_order():
    wing = wing_noaero()
    ctrl = mp_adrc(20.0, 3000.0, 0.05, n=3)
    ref = SinusoidReference(
        amplitude=(0.05, 0.1, 0.05),
        frequency_hz=(4.0, 4.0, 4.0),
        phase_rad=(0.0, 0.5, 1.0),
        offset=(0.0, 0.0, 0.0),
    )
    T = 0.02
    runs = {
        h: simulate_continuous(wing, ctrl, ref, h=h, duration=T, actuator=NOSAT, record_every=int(round(4e-4 / h)))
        for h in (4e-5, 2e-5, 1e-5, 2.5e-6)
    }
    best = runs[2.5e-6].q
    errs = [np.max(np.abs(runs[h].q - best)) for h in (4e-5, 2e-5, 1e-5)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.6) and np.all(orders < 4.5), orders


def test_saturation_never_exceeded_and_counted():
    wing = WingModel.from_set("gouvea2023-sim1")
    res = simulate(
        wing,
        augmented_pd(4096.0, 89.6, 1e-4, n=3),
        ref_flap(),
        noise=WhiteNoise(1e-3, seed=3),
        Ts=1e-5,
        duration=0.02,
        actuator=Actuator(5.0),
    )
    assert np.max(np.abs(res.tau)) <= 5.0
    assert res.metrics.saturation_fraction > 0.5  # 1e-3 rad noise x Kv/tau_d = 900 N m
    assert np.max(np.abs(res.signals["tau_cmd"])) > 5.0


def ref_flap():
    from mpadrc_gouvea2023.plant import default_flapping

    return default_flapping()


def test_same_seed_is_bit_identical_and_seeds_differ():
    wing = WingModel.from_set("gouvea2023-sim1")
    kw = dict(wind=ConstantWind((2.0, 0.0, 1.0)), Ts=1e-6, duration=3e-3)
    ctrl = mp_adrc(80.0, 3e4, 0.5, n=3)
    a = simulate(wing, ctrl, ref_flap(), noise=WhiteNoise(1e-4, seed=11), **kw)
    b = simulate(wing, ctrl, ref_flap(), noise=WhiteNoise(1e-4, seed=11), **kw)
    c = simulate(wing, ctrl, ref_flap(), noise=WhiteNoise(1e-4, seed=12), **kw)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)
    assert not np.array_equal(a.tau, c.tau)


def test_unstable_tuning_is_reported_not_raised():
    plant = generic_plant()
    # beta0 = 5000 on B ~ 1e3 with omega0 = 3e4 is far outside the stability window
    res = simulate(
        plant,
        mp_adrc(80.0, 3e4, 5000.0, n=3),
        ConstantReference((0.01, 0.0, 0.0)),
        Ts=1e-6,
        duration=0.05,
        actuator=NOSAT,
        q_bound=1.0,
    )
    assert res.diverged
    assert res.metrics.divergence_reason in ("state bound exceeded", "non-finite state")
    assert 0.0 < res.metrics.divergence_time < 0.05
    assert res.t.size > 0 and np.all(np.isfinite(res.q))


def test_decimated_recording_keeps_a_million_steps_small(tmp_path):
    plant = generic_plant()
    res = simulate(
        plant,
        mp_adrc(20.0, 3000.0, 0.05, n=3),
        ConstantReference((0.01, 0.0, 0.0)),
        Ts=1e-6,
        duration=1.0,
        actuator=NOSAT,
    )
    assert res.meta["steps"] == 1_000_000
    assert res.t.size <= DEFAULT_RECORD_SAMPLES
    nbytes = sum(a.nbytes for a in (res.t, res.q, res.qd, res.q_ref, res.qd_ref, res.tau))
    nbytes += sum(a.nbytes for a in res.signals.values())
    assert nbytes < 200e6
    assert np.all(np.diff(res.t) > 0)


def test_result_roundtrip_and_conversions(tmp_path):
    wing = WingModel.from_set("gouvea2023-sim1")
    res = simulate(
        wing, mp_adrc(80.0, 3e4, 0.5, n=3), ref_flap(), Ts=1e-6, duration=5e-3, noise=WhiteNoise(1e-4, seed=1)
    )
    back = SimulationResult.load(res.save(tmp_path / "run.npz"))
    assert np.array_equal(back.q, res.q) and back.metrics == res.metrics
    assert set(back.signals) == set(res.signals) and "omega_hat" in res.signals
    res.save(tmp_path / "run.csv")
    header = (tmp_path / "run.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t" and "tau[gamma]" in header and "omega_hat[alpha]" in header  # the plant's axis names
    tr = res.to_timeresponse()
    assert isinstance(tr, control.TimeResponseData)
    np.testing.assert_array_equal(tr.outputs, res.q.T)
    with pytest.raises(ValueError, match=".npz or .csv"):
        res.save(tmp_path / "run.txt")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(Ts=0.0, duration=0.01), "Ts must be"),
        (dict(Ts=1e-5, duration=-1.0), "duration must be"),
        (dict(Ts=1e-5, duration=0.01, substeps=0), "substeps"),
        (dict(Ts=1e-5, duration=0.01, q0=[0.0, np.nan, 0.0]), "q0"),
        (dict(Ts=1e-5, duration=0.01, record_every=0), "record_every"),
        (dict(Ts=1e-5, duration=0.01, actuator=30.0), "actuator must be an Actuator"),
    ],
)
def test_bad_arguments_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate(generic_plant(), mp_adrc(20.0, 3000.0, 0.05, n=3), **kwargs)


@pytest.mark.parametrize("variant", ["derived", "appendix-a"])
def test_pd_feedforward_is_the_computed_torque_of_eq76(variant):
    """With zero feedback gains the PD's command is M(q_d) q_d'' + C(q_d, q_d') q_d' + N(q_d) (Eq. 76)."""
    wing = WingModel.from_set("gouvea2023-sim1", variant=variant)
    ref = ref_flap()
    res = simulate(
        wing, augmented_pd(0.0, 0.0, 1e-3, n=3), ref, Ts=1e-5, duration=0.05, actuator=NOSAT, record_every=500
    )
    sig = ref.evaluate(res.t)
    want = np.array(
        [
            wing.inertia(r) @ a + wing.coriolis(r, v) @ v + wing.gravity(r)
            for r, v, a in zip(sig.r, sig.r_dot, sig.r_ddot, strict=True)
        ]
    )
    assert np.max(np.abs(want)) > 1e-3
    np.testing.assert_allclose(res.signals["tau_cmd"], want, rtol=1e-10, atol=1e-12)


def test_continuous_loop_clamps_like_the_sampled_loop():
    """Saturated run: the continuous reference applies the same anti-windup clamp (integrator within +/- tau_max)."""
    wing = wing_noaero()
    ctrl = mp_adrc(20.0, 3000.0, 0.05, n=3, anti_windup="clamp")
    run = simulate_continuous(
        wing, ctrl, ConstantReference((0.5, 0.0, 0.0)), h=2e-5, duration=0.02, actuator=Actuator(0.01), record_every=10
    )
    tau = run.xc[:, list(ctrl.clamp_states)]
    assert np.max(np.abs(tau)) == pytest.approx(0.01)  # reached the limit and stayed on it


def _two_axis_plant():
    return mpadrc.LinearPlant(A1=np.diag([1.0, 2.0]), A0=np.diag([4.0, 1.0]), B=[[2.0, 0.3], [0.1, 1.5]])


def test_continuous_back_calculation_is_the_sampled_rule_as_Ts_goes_to_zero():
    """Differential, saturation active: the sampled engine's back-calculation (gain 1 - e^(-p Ts) per period)
    converges at first order in Ts to the continuous loop's x' += p (u_applied - u); the continuous loop
    without the term is a different loop (0.9 rad apart), so the agreement is not vacuous."""
    import dataclasses

    plant, ref, act = _two_axis_plant(), ConstantReference((0.5, -0.3)), Actuator(3.0)
    ctrl = mp_adrc(20.0, 300.0, [2.0, 2.0], n=2)
    T = 1.0
    run = simulate_continuous(plant, ctrl, ref, h=2.5e-6, duration=T, actuator=act, record_every=400)
    plain = dataclasses.replace(ctrl, windup_tracking=(), windup_rate=0.0)
    old = simulate_continuous(plant, plain, ref, h=2.5e-6, duration=T, actuator=act, record_every=400)
    assert np.abs(old.q - run.q).max() > 0.5
    gaps = {}
    for Ts in (1e-4, 1e-5):
        res = simulate(plant, ctrl, ref, Ts=Ts, duration=T, actuator=act, record_every=int(round(1e-3 / Ts)))
        m = res.q.shape[0]
        np.testing.assert_allclose(res.t, run.t[:m], rtol=0, atol=1e-9)
        assert np.mean(np.abs(res.tau) >= 3.0 * (1 - 1e-12)) > 0.5  # saturated most of the run
        gaps[Ts] = np.abs(res.q - run.q[:m]).max()
    assert gaps[1e-5] < 1e-4
    assert 5.0 < gaps[1e-4] / gaps[1e-5] < 20.0  # first order in Ts (ZOH of the controller)


@pytest.mark.parametrize("rule", ["clamp", "none"])
def test_continuous_back_calculation_changes_nothing_without_saturation(rule):
    """u_applied = u when the actuator never saturates: the term is zero and the run is the other rules'."""
    plant, ref = _two_axis_plant(), ConstantReference((0.5, -0.3))
    runs = [
        simulate_continuous(
            plant,
            mp_adrc(20.0, 300.0, [2.0, 2.0], n=2, anti_windup=a),
            ref,
            h=1e-5,
            duration=0.5,
            actuator=NOSAT,
            record_every=100,
        )
        for a in ("back-calculation", rule)
    ]
    assert np.abs(runs[0].q).max() > 0.3
    np.testing.assert_allclose(runs[0].q, runs[1].q, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(Ts=1.0, duration=1e-3), "shorter than one period"),
        (dict(Ts=1e-9, duration=10.0), "more than 1e\\+09"),
        (dict(Ts=1e-5, duration=0.01, q_bound=float("nan")), "q_bound"),
        (dict(Ts=1e-5, duration=0.01, qd_bound=-1.0), "qd_bound"),
    ],
)
def test_run_length_and_bounds_are_checked_before_anything(kwargs, match, recwarn):
    with pytest.raises(ValueError, match=match):
        simulate(generic_plant(), mp_adrc(20.0, 3000.0, 0.05, n=3), **kwargs)
    assert not [w for w in recwarn if "SampledESO" in type(w.message).__name__]


def test_generic_plant_of_two_axes_runs_exactly():
    """n = 2 on Eq. (21): the engine is the exact sampled loop (round-off), as for n = 3."""
    plant = mpadrc.LinearPlant(A1=np.diag([1.0, 2.0]), A0=np.diag([4.0, 1.0]), B=[[2.0, 0.3], [0.1, 1.5]])
    Ts = 1e-4
    ctrl = augmented_pd([40.0, 30.0], [4.0, 3.0], 1e-2, feedforward=False)
    ref = ConstantReference((0.1, -0.05))
    res = simulate(plant, ctrl, ref, Ts=Ts, duration=0.05, actuator=NOSAT, transient_s=0.0)
    loop = discrete_loop(plant, ctrl.discretize(Ts), Ts)
    out = control.forced_response(loop, T=res.t, U=ref.evaluate(res.t).r.T)
    np.testing.assert_allclose(res.q, out.outputs.T, rtol=0, atol=1e-12 * np.max(np.abs(res.q)))


def test_undefined_metrics_say_why():
    res = simulate(
        generic_plant(), mp_adrc(20.0, 3000.0, 0.05, n=3), Ts=1e-6, duration=1.4e-6, actuator=NOSAT, transient_s=1.0e-6
    )
    assert all(np.isnan(res.metrics.rms_error))
    notes = res.summary()["notes"]
    assert any(n.startswith("rms_error") for n in notes) and any(n.startswith("control_noise") for n in notes)
    full = simulate(generic_plant(), mp_adrc(20.0, 3000.0, 0.05, n=3), Ts=1e-5, duration=0.05, actuator=NOSAT)
    assert "notes" not in full.summary() and full.undefined_metrics() == []


def test_linear_plant_feedforward_tracks_exactly_with_known_g():
    """On Eq. (21) with a constant G, the computed torque B^-1 (r'' + A1 r' + A0 r - G) alone holds x = r:
    started on a constant reference, the PD with zero feedback gains keeps the error at round-off (without
    the -G term the plant drifts away at once)."""
    base = generic_plant()
    plant = mpadrc.LinearPlant(A1=base.A1, A0=base.A0, B=base.B, G=[3.0, -2.0, 1.0])
    ref = ConstantReference((0.1, -0.05, 0.02))
    res = simulate(
        plant, augmented_pd(0.0, 0.0, 1e-3, n=3), ref, Ts=1e-5, duration=0.05, actuator=NOSAT, q0=[0.1, -0.05, 0.02]
    )
    assert np.max(np.abs(res.error)) < 1e-12
