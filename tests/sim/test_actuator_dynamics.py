"""The loop elements of the sampled engine: delay, output and sensor quantisation, slew-rate limit, lag.

Closed forms: a first-order lag's step response ``u (1 - e^(-w t))`` (its exact discretization, Astrom &
Wittenmark, *Computer-Controlled Systems*, 3rd ed., Sec. 2.3); a rate limiter's ramp of slope ``R``; the
position- and rate-saturated actuator ``tau' = clip(w (u - tau), -R, R)`` (a ramp while ``w |e| > R``, then
the lag's exponential); a uniform mid-tread quantiser (levels at multiples of the step, error at most half a
step; Widrow & Kollar, *Quantization Noise*, 2008).  Differential tests: with every element off the
run is bit-identical to a run without the keywords; a delayed run on a frozen plant is the undelayed one
shifted; the closed loop with a delay line (and a lag) equals a linear sampled simulation built here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

import mpadrc
from mpadrc.controllers import Actuator, Sensor, augmented_pd, mp_adrc
from mpadrc.controllers.actuator import quantize
from mpadrc.errors import InputError
from mpadrc.sim.engine import simulate, simulate_continuous
from mpadrc.sim.references import ConstantReference, SinusoidReference
from mpadrc.sim.signals import WhiteNoise
from mpadrc_gouvea2023.plant import WingModel
from mpadrc_gouvea2023.plant.params import AeroParams

INF = math.inf


def frozen_plant(n: int = 3):
    """B = 0: the plant never moves, so the controller's output is open loop (a function of y = q0 + w)."""
    z = np.zeros((n, n))
    return mpadrc.LinearPlant(A1=z, A0=z, B=z)


def step_pd(n: int = 1):
    """On a frozen plant at q = 0 with a constant reference r, ``u = Kp r`` from the first period: a step."""
    return augmented_pd(2.0, 0.0, 1.0, n=n, feedforward=False)


def two_axis_plant():
    A1 = np.array([[3.0, 0.4], [0.2, 2.0]])
    A0 = np.array([[40.0, 2.0], [1.0, 25.0]])
    B = np.array([[900.0, 40.0], [-30.0, 1100.0]])
    return mpadrc.LinearPlant(A1=A1, A0=A0, B=B)


REF2 = SinusoidReference(amplitude=(0.1, 0.05), frequency_hz=(3.0, 5.0), phase_rad=(0.0, 1.0))


# ------------------------------------------------------------------ everything off
def test_every_element_off_is_bit_identical_to_a_run_without_the_keywords():
    wing = WingModel.from_set("gouvea2023-sim1", aero=AeroParams(enabled=False))
    ctrl = mp_adrc(80.0, 3e4, 0.5, n=3)
    kw = dict(Ts=2e-6, duration=5e-3, noise=WhiteNoise(1e-4, seed=5))
    from mpadrc_gouvea2023.plant import default_flapping

    a = simulate(wing, ctrl, default_flapping(), actuator=Actuator(5.0), **kw)
    off = Actuator(5.0, bandwidth=INF, rate_limit=None, delay=0, bits=None, resolution=None)
    b = simulate(wing, ctrl, default_flapping(), actuator=off, sensor=Sensor(), **kw)
    assert not off.has_loop_elements
    for name in ("t", "q", "qd", "tau"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.signals.keys() == b.signals.keys() and "tau_out" not in b.signals
    assert np.array_equal(a.signals["tau_cmd"], b.signals["tau_cmd"])
    assert a.metrics.saturation_fraction == b.metrics.saturation_fraction > 0.0  # the saturation was exercised
    assert "actuator" not in b.meta


# ------------------------------------------------------------------ delay
@pytest.mark.parametrize("delay", [1, 3, (2, 0, 1)])
def test_delay_shifts_the_applied_torque_and_feeds_the_controller_its_own_output(delay):
    """Frozen plant: the controller's output depends only on y = w[k], so the delayed run's applied torque is the
    undelayed one shifted by d periods (zero before), and its command (fed back undelayed) is unchanged."""
    plant = frozen_plant()
    ctrl = mp_adrc(80.0, 3e4, 5000.0, n=3)
    kw = dict(Ts=1e-6, duration=3e-4, noise=WhiteNoise(1e-3, seed=7))
    a = simulate(plant, ctrl, actuator=Actuator(INF), **kw)
    b = simulate(plant, ctrl, actuator=Actuator(INF, delay=delay), **kw)
    assert np.array_equal(a.signals["tau_cmd"], b.signals["tau_cmd"])
    assert np.array_equal(b.signals["tau_out"], a.tau)
    d = np.broadcast_to(np.array(delay), (3,))
    assert np.abs(a.tau).max() > 0.0
    for i, di in enumerate(d):
        assert np.array_equal(b.tau[di:, i], a.tau[: a.tau.shape[0] - di, i])
        assert np.all(b.tau[:di, i] == 0.0)


def _linear_loop(plant, ctrl, ref, Ts, steps, delay, bandwidth=None, q0=None):
    """The sampled loop built here: the plant (and a lag ``tau' = w (o - tau)``) advanced by its exact ZOH
    (``scipy.linalg.expm`` of the augmented matrix), the controller by its ZOH realization, a delay line of
    ``delay`` periods between the controller's output and the plant; returns q[k], the torque at t_k and u[k]."""
    n = plant.n
    dc = ctrl.discretize(Ts)
    c = dc.continuous
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-plant.A0, -plant.A1]])
    B = np.vstack([np.zeros((n, n)), plant.B])
    if bandwidth is None:
        Aa, Ba = A, B
    else:
        Aa = np.block([[A, B], [np.zeros((n, 2 * n)), -bandwidth * np.eye(n)]])
        Ba = np.vstack([np.zeros((2 * n, n)), bandwidth * np.eye(n)])
    m = Aa.shape[0]
    E = expm(np.block([[Aa, Ba], [np.zeros((n, m + n))]]) * Ts)
    Phi, Gam = E[:m, :m], E[:m, m:]
    x = np.zeros(m)
    if q0 is not None:
        x[:n] = q0
    xc = np.zeros(c.n_states)
    line = [np.zeros(n) for _ in range(delay)]
    qs, taus, us = [], [], []
    for k in range(steps):
        ev = ref.evaluate(np.array([k * Ts]))
        w = np.concatenate([x[:n], ev.r[0], ev.r_dot[0], ev.r_ddot[0], np.zeros(n)])
        u = c.C[:n] @ xc + c.D[:n] @ w
        w[4 * n :] = u
        line.append(u)
        o = line.pop(0)
        qs.append(x[:n].copy())
        taus.append(x[2 * n :].copy() if bandwidth is not None else o)
        us.append(u)
        xc = dc.Ad @ xc + dc.Bd @ w
        x = Phi @ x + Gam @ o
    return np.array(qs), np.array(taus), np.array(us)


@pytest.mark.parametrize("delay", [1, 4])
def test_delayed_closed_loop_is_the_linear_loop_with_a_delay_line(delay):
    plant = two_axis_plant()
    ctrl = mp_adrc(20.0, 80.0, np.diag([1.0 / 900.0, 1.0 / 1100.0]))
    Ts, steps = 1e-3, 400
    res = simulate(plant, ctrl, REF2, Ts=Ts, duration=steps * Ts, actuator=Actuator(INF, delay=delay), transient_s=0.0)
    assert res.meta["integration"] == "exact transition"
    q, tau, u = _linear_loop(plant, ctrl, REF2, Ts, steps, delay)
    scale = np.abs(q).max()
    assert scale > 1e-2
    np.testing.assert_allclose(res.q, q, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(res.tau, tau, rtol=0, atol=1e-10 * np.abs(tau).max())
    np.testing.assert_allclose(res.signals["tau_cmd"], u, rtol=0, atol=1e-10 * np.abs(u).max())
    undelayed = simulate(plant, ctrl, REF2, Ts=Ts, duration=steps * Ts, actuator=Actuator(INF), transient_s=0.0)
    assert np.abs(undelayed.q - res.q).max() > 1e-3 * scale  # the delay changed the loop


def test_lagged_delayed_closed_loop_is_the_augmented_linear_loop():
    """The drive's lag is integrated exactly and read by the plant's RK4 at every stage: against the exact ZOH of
    the plant augmented with the lag state, the difference is RK4's (8 substeps of 1/8 ms; w h = 0.0375)."""
    plant = two_axis_plant()
    ctrl = mp_adrc(20.0, 80.0, np.diag([1.0 / 900.0, 1.0 / 1100.0]))
    Ts, steps, w = 1e-3, 400, 300.0
    act = Actuator(INF, delay=2, bandwidth=w)
    res = simulate(plant, ctrl, REF2, Ts=Ts, duration=steps * Ts, actuator=act, substeps=8, transient_s=0.0)
    assert res.meta["integration"] == "RK4, 8 substep(s)"
    q, tau, u = _linear_loop(plant, ctrl, REF2, Ts, steps, 2, bandwidth=w)
    scale = np.abs(q).max()
    assert scale > 1e-2
    np.testing.assert_allclose(res.q, q, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(res.tau, tau, rtol=0, atol=1e-7 * np.abs(tau).max())


# ------------------------------------------------------------------ the drive: lag and rate limit
def test_first_order_lag_step_response_is_one_minus_exp():
    Ts, w, u = 1e-3, 100.0, 2.0
    res = simulate(
        frozen_plant(1),
        step_pd(1),
        ConstantReference((1.0,)),
        Ts=Ts,
        duration=0.05,
        actuator=Actuator(INF, bandwidth=w),
    )
    assert np.all(res.signals["tau_out"] == u)
    np.testing.assert_allclose(res.tau[:, 0], u * (1.0 - np.exp(-w * res.t)), rtol=1e-13, atol=1e-15)


def test_per_axis_drive_leaves_an_axis_without_one_untouched():
    res = simulate(
        frozen_plant(2),
        step_pd(2),
        ConstantReference((1.0, -1.0)),
        Ts=1e-3,
        duration=0.03,
        actuator=Actuator(INF, bandwidth=(100.0, INF), rate_limit=(INF, 30.0)),
    )
    np.testing.assert_allclose(res.tau[:, 0], 2.0 * (1.0 - np.exp(-100.0 * res.t)), rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(res.tau[:, 1], -np.minimum(30.0 * res.t, 2.0), rtol=1e-13, atol=1e-13)


def test_lag_follows_its_zoh_recurrence_in_a_closed_loop():
    """tau[k+1] = e^(-w Ts) tau[k] + (1 - e^(-w Ts)) o[k - d] on a moving loop with noise and a delay."""
    plant = two_axis_plant()
    ctrl = mp_adrc(20.0, 80.0, np.diag([1.0 / 900.0, 1.0 / 1100.0]))
    Ts, w, d = 1e-3, (200.0, 50.0), 1
    res = simulate(
        plant,
        ctrl,
        REF2,
        Ts=Ts,
        duration=0.2,
        actuator=Actuator(INF, bandwidth=w, delay=d),
        noise=WhiteNoise(1e-4, seed=3),
        transient_s=0.0,
    )
    a = np.exp(-np.array(w) * Ts)
    o = res.signals["tau_out"]
    pred = a * res.tau[d:-1] + (1.0 - a) * o[: -1 - d]
    np.testing.assert_allclose(res.tau[d + 1 :], pred, rtol=1e-12, atol=1e-12 * np.abs(res.tau).max())


def test_rate_limit_ramps_at_its_slope_then_holds():
    Ts, R, u = 1e-3, 50.0, 2.0  # reaches 2 N m after 40 ms
    res = simulate(
        frozen_plant(1),
        step_pd(1),
        ConstantReference((1.0,)),
        Ts=Ts,
        duration=0.08,
        actuator=Actuator(INF, rate_limit=R),
    )
    np.testing.assert_allclose(res.tau[:, 0], np.minimum(R * res.t, u), rtol=1e-13, atol=1e-13)
    slope = np.diff(res.tau[:30, 0]) / Ts
    np.testing.assert_allclose(slope, R, rtol=1e-10)


def test_rate_limited_lag_ramps_then_decays_exponentially():
    """tau' = clip(w (u - tau), -R, R) from 0: a ramp R t until |u - tau| = R / w at t1 = (u - R/w) / R, then
    u - (R/w) e^(-w (t - t1))."""
    Ts, R, w, u = 1e-3, 40.0, 100.0, 2.0
    res = simulate(
        frozen_plant(1),
        step_pd(1),
        ConstantReference((1.0,)),
        Ts=Ts,
        duration=0.1,
        actuator=Actuator(INF, rate_limit=R, bandwidth=w),
    )
    t1 = (u - R / w) / R
    t = res.t
    expect = np.where(t <= t1, R * t, u - R / w * np.exp(-w * (t - t1)))
    np.testing.assert_allclose(res.tau[:, 0], expect, rtol=1e-12, atol=1e-13)
    assert t1 > 5 * Ts and t[-1] > t1 + 5 * Ts  # both phases covered


def test_drive_follows_the_saturated_command():
    """Saturation acts first: the drive's target is sat(u), so a lag never exceeds tau_max."""
    res = simulate(
        frozen_plant(1),
        step_pd(1),
        ConstantReference((1.0,)),
        Ts=1e-3,
        duration=0.05,
        actuator=Actuator(1.5, bandwidth=100.0),
    )
    np.testing.assert_allclose(res.tau[:, 0], 1.5 * (1.0 - np.exp(-100.0 * res.t)), rtol=1e-13, atol=1e-15)
    assert np.all(res.signals["tau_cmd"] == 2.0)


# ------------------------------------------------------------------ quantisation
@settings(max_examples=200, deadline=None)
@given(
    x=st.floats(-1e6, 1e6, allow_nan=False),
    e=st.integers(-20, 5),
)
def test_quantize_is_a_level_within_half_a_step(x, e):
    res = 2.0**e
    qx = quantize(x, res)
    assert qx / res == math.floor(qx / res)
    assert abs(x - qx) <= res / 2


@pytest.mark.parametrize("kw", [dict(resolution=2.0**-12), dict(bits=8)])
def test_output_is_quantised_to_levels_within_half_a_step(kw):
    plant = two_axis_plant()
    ctrl = mp_adrc(20.0, 80.0, np.diag([1.0 / 900.0, 1.0 / 1100.0]))
    act = Actuator(0.0625, **kw)  # dyadic: every level and step exact
    res = simulate(
        plant, ctrl, REF2, Ts=1e-3, duration=0.3, actuator=act, noise=WhiteNoise(1e-4, seed=1), transient_s=0.0
    )
    step = act.output_resolutions(2)
    if "bits" in kw:
        assert step[0] == 2 * 0.0625 / 2**8
    out = res.signals["tau_out"]
    levels = out / step
    assert np.array_equal(levels, np.round(levels))
    assert np.all(np.abs(out) <= 0.0625)
    sat = np.clip(res.signals["tau_cmd"], -0.0625, 0.0625)
    assert np.all(np.abs(out - sat) <= step / 2)
    assert np.array_equal(res.tau, out)  # no delay, no drive: the plant gets the converter's output
    assert len(np.unique(out[:, 0])) > 5  # the loop moved through several levels


def test_output_levels_are_clipped_to_the_range():
    """A resolution that does not divide tau_max: the top level is the largest multiple within +/- tau_max."""
    res = simulate(
        frozen_plant(1),
        step_pd(1),
        ConstantReference((1.0,)),
        Ts=1e-3,
        duration=0.01,
        actuator=Actuator(1.0, resolution=0.4),
    )
    assert np.allclose(res.tau[:, 0], 0.8, rtol=0, atol=1e-15)


def test_sensor_quantisation_is_the_run_from_the_quantised_reading():
    """Frozen plant at q0: y = Q(q0) every period, so the torque equals that of a run measured at Q(q0) exactly."""
    q0 = (0.3, -0.123456, 0.05)
    res = 2 * math.pi / 4096
    ctrl = mp_adrc(80.0, 3e4, 5000.0, n=3)
    kw = dict(Ts=2e-6, duration=4e-4, actuator=Actuator(INF))
    a = simulate(frozen_plant(), ctrl, q0=q0, sensor=Sensor(res), **kw)
    qq = [quantize(v, res) for v in q0]
    b = simulate(frozen_plant(), ctrl, q0=qq, **kw)
    assert np.array_equal(a.tau, b.tau)
    assert np.abs(a.tau).max() > 0.0
    assert max(abs(x - y) for x, y in zip(q0, qq, strict=True)) > res / 10  # the quantiser changed the reading
    assert a.meta["sensor_resolution"] == [res] * 3


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(bandwidth=-1.0), "bandwidth must be"),
        (dict(bandwidth=0.0), "bandwidth must be"),
        (dict(bandwidth=math.nan), "bandwidth must be"),
        (dict(rate_limit=-2.0), "rate_limit must be"),
        (dict(delay=-1), "delay must be"),
        (dict(delay=1.5), "delay must be"),
        (dict(delay=True), "delay must be"),
        (dict(bits=0), "bits must be"),
        (dict(bits=8.0), "bits must be"),
        (dict(bits=53), "bits must be"),
        (dict(resolution=0.0), "resolution must be"),
        (dict(resolution=math.inf), "resolution must be"),
        (dict(bits=8, resolution=0.1), "not both"),
        (dict(delay=(1, 2), bandwidth=(1.0, 2.0, 3.0)), "different lengths"),
    ],
)
def test_bad_actuator_fields_raise(kw, match):
    with pytest.raises(InputError, match=match):
        Actuator(30.0, **kw)


def test_bits_need_a_finite_range():
    with pytest.raises(InputError, match="finite"):
        Actuator(INF, bits=10)
    with pytest.raises(InputError, match="finite"):
        Actuator((30.0, INF), bits=10)


@pytest.mark.parametrize("value", [-0.1, 0.0, math.nan, math.inf, "a", [0.1, -0.1]])
def test_bad_sensor_resolution_raises(value):
    with pytest.raises(InputError, match="resolution"):
        Sensor(value)


def test_simulate_rejects_a_wrong_sensor_or_axis_count():
    plant, ctrl = two_axis_plant(), mp_adrc(20.0, 80.0, np.diag([1.0 / 900.0, 1.0 / 1100.0]))
    with pytest.raises(InputError, match="sensor must be a Sensor"):
        simulate(plant, ctrl, Ts=1e-3, duration=0.01, sensor=0.01)
    with pytest.raises(InputError, match="3 entries, the plant has 2"):
        simulate(plant, ctrl, Ts=1e-3, duration=0.01, actuator=Actuator(INF, delay=(1, 2, 3)))
    with pytest.raises(InputError, match="3 entries, the plant has 2"):
        simulate(plant, ctrl, Ts=1e-3, duration=0.01, sensor=Sensor((0.1, 0.1, 0.1)))
    with pytest.raises(InputError, match="continuous loop"):
        simulate_continuous(plant, ctrl, h=1e-3, duration=0.01, actuator=Actuator(INF, delay=1))


# ------------------------------------------------------------------ scenario files
def _arm_doc():
    import tomllib

    from mpadrc.config import analysis_dir

    return tomllib.loads((analysis_dir() / "two-link-arm-sim.toml").read_text())


def test_scenario_keys_build_the_actuator_and_sensor_and_reach_the_run():
    from mpadrc.sim.scenario import Scenario

    d = _arm_doc()
    d["actuator"].update(delay=[2, 1], bits=12, rate_limit=[1e4, 1e3], bandwidth=400.0)
    d["sensor"] = {"resolution": 2 * math.pi / 4096}
    scen = Scenario.from_dict(d)
    assert scen.actuator == Actuator((150.0, 15.0), delay=(2, 1), bits=12, rate_limit=(1e4, 1e3), bandwidth=400.0)
    assert scen.sensor == Sensor(2 * math.pi / 4096)
    res = scen.run("pd", duration=0.01)
    assert res.meta["actuator"] == {"bandwidth": 400.0, "rate_limit": [1e4, 1e3], "bits": 12, "delay": [2, 1]}
    assert res.meta["sensor_resolution"] == [2 * math.pi / 4096] * 2
    step = 2 * np.array([150.0, 15.0]) / 2**12
    assert np.array_equal(res.signals["tau_out"] / step, np.round(res.signals["tau_out"] / step))
    plain = Scenario.from_dict(_arm_doc())
    assert plain.sensor is None and not plain.actuator.has_loop_elements


@pytest.mark.parametrize(
    "section, change, match",
    [
        ("actuator", {"delay": -1}, r"\[actuator\] delay"),
        ("actuator", {"delay": 0.5}, r"\[actuator\] delay"),
        ("actuator", {"bits": [8, 8, 8]}, r"\[actuator\] bits: must have 2 entries"),
        ("actuator", {"bits": 8, "resolution": 0.1}, r"\[actuator\] .*not both"),
        ("actuator", {"bandwidth": 0.0}, r"\[actuator\] bandwidth"),
        ("actuator", {"rate_limit": -5.0}, r"\[actuator\] rate_limit"),
        ("sensor", {"resolution": -1e-3}, r"\[sensor\] resolution"),
        ("sensor", {"counts": 4096}, r"\[sensor\] counts: unknown key"),
    ],
)
def test_bad_scenario_keys_name_their_key(section, change, match):
    from mpadrc.errors import ConfigError
    from mpadrc.sim.scenario import Scenario

    d = _arm_doc()
    d.setdefault(section, {}).update(change)
    with pytest.raises(ConfigError, match=match):
        Scenario.from_dict(d)


@pytest.mark.parametrize("seed", range(6))
def test_drive_solution_matches_a_numerical_solution_of_its_ode(seed):
    """_drive against solve_ivp of tau' = clip(w (u - tau), -R, R) (tight tolerances; the ODE is Lipschitz)."""
    from scipy.integrate import solve_ivp

    from mpadrc.sim._loop import _drive

    rng = np.random.default_rng(seed)
    tau0, u = rng.uniform(-3.0, 3.0, 2)
    w = float(rng.choice([INF, rng.uniform(10.0, 500.0)]))
    R = float(rng.choice([INF, rng.uniform(20.0, 400.0)])) if math.isfinite(w) else float(rng.uniform(20.0, 400.0))
    s = np.linspace(0.0, 0.05, 26)
    if math.isinf(w):  # the pure rate limiter: tau' = R sign(u - tau) until it arrives
        expect = u - np.sign(u - tau0) * np.maximum(abs(u - tau0) - R * s, 0.0)
    else:
        sol = solve_ivp(
            lambda t, x: [min(max(w * (u - x[0]), -R), R)], (0.0, 0.05), [tau0], t_eval=s, rtol=1e-11, atol=1e-13
        )
        expect = sol.y[0]
    got = np.array([_drive(tau0, u, w, R, t) for t in s])
    np.testing.assert_allclose(got, expect, rtol=0, atol=1e-8)
