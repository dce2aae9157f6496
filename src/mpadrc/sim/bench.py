"""Throughput of the engine beside the same loop run by python-control (benchmarks, ``mpadrc bench``).

The benchmark loop is a scenario's (:func:`~mpadrc.sim.scenario.load_scenario`): its plant, reference,
measurement noise, a constant wind (for a plant with a wind input), its actuator limits and one of its
controller entries (by default its first MP-ADRC), RK4 with one substep, started on the reference so that
the run does not saturate.  The default scenario is the core's ``two-link-arm-sim``; a study package offers its
own bench scenarios by name like any scenario.

The baseline is the *same sampled-data loop* built the python-control way: an ``interconnect`` of a
discrete-time ``nlsys`` plant (one RK4 step of the same compiled acceleration per period), the controller's
ZOH ``ss``, a saturation block and a summing junction for the noise, run by
``control.input_output_response``.  Both compute the same numbers (the benchmark reports the largest
difference in q), so the speed ratio compares equal accuracy.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass

import control
import numpy as np

from mpadrc.errors import InputError

__all__ = ["BenchResult", "run_benchmark"]

#: The scenario :func:`run_benchmark` runs when none is named.
DEFAULT_SCENARIO = "two-link-arm-sim"

#: Controller periods of each engine run when no duration is given.
DEFAULT_PERIODS = 200_000


@dataclass(frozen=True)
class BenchResult:
    """What ``mpadrc bench`` measured (:func:`run_benchmark`): the engine's steps per second (median and each
    run), its first-call compile time (s), python-control's, their ratio and the largest difference of ``q``
    between the two (in the axes' units), the step counts, ``Ts`` (s), the scenario and the controller entry."""

    steps_per_second: float
    steps_per_second_runs: tuple[float, ...]
    compile_s: float
    python_control_steps_per_second: float
    python_control_steps_per_second_runs: tuple[float, ...]
    speedup_vs_python_control: float
    max_abs_q_difference: float
    engine_steps: int
    python_control_steps: int
    Ts: float
    scenario: str = DEFAULT_SCENARIO
    controller: str = ""

    def as_dict(self) -> dict:
        """The fields as a JSON-ready dict (``mpadrc bench --json``)."""
        from dataclasses import asdict

        return asdict(self)


def _start(ref):
    """Start on the reference (q0 = q*(0), qd0 = q*'(0)) so that the benchmark never saturates."""
    r0 = ref.evaluate(np.array([0.0]))
    return r0.r[0], r0.r_dot[0]


def _setup(scenario: str, controller: str | None):
    """The scenario's plant, the controller entry, reference, constant wind velocity, noise and actuator."""
    from mpadrc.sim import signals as sig
    from mpadrc.sim.scenario import load_scenario

    scen = load_scenario(scenario)
    if controller is None:
        entries = [k for k, cfg in scen.controllers.items() if cfg["type"] == "mp-adrc"] or list(scen.controllers)
        if not entries:
            raise InputError(f"scenario {scenario!r} has no [controllers.NAME] entry")
        controller = entries[0]
    ctrl = scen.controller(controller)
    plant = scen.plant()
    n_wind = int(getattr(plant.kernel(), "n_wind", 0))
    wind = scen.wind if n_wind else None
    if wind is not None and not isinstance(wind, (sig.ConstantWind, sig.NoWind)):
        raise InputError(
            f"the python-control baseline takes a constant wind; scenario {scenario!r} has {type(wind).__name__}"
        )
    wind_velocity = np.zeros(n_wind)
    if isinstance(wind, sig.ConstantWind):
        wind_velocity = np.asarray(wind.velocity(np.array([0.0]))[0], dtype=float)
    act = scen.actuator
    drive = {k: getattr(act, k) for k in ("bandwidth", "rate_limit", "bits", "resolution") if getattr(act, k)}
    if drive or np.any(np.asarray(act.delay) != 0) or scen.sensor is not None:
        raise InputError(
            f"the python-control baseline is a plain saturation; scenario {scenario!r} has an actuator "
            f"drive or a sensor ({', '.join(drive) or 'delay or sensor'})"
        )
    return plant, controller, ctrl, scen.reference, wind, wind_velocity, scen.noise, act, scen.Ts


def _python_control_loop(plant, ctrl, ref, wind_velocity, noise, tau_max, Ts, n_steps):
    n = int(plant.n)
    kern = plant.kernel()
    prm = np.asarray(kern.prm, dtype=np.float64)
    out = np.zeros(n)
    lo, hi = -np.broadcast_to(tau_max, (n,)), np.broadcast_to(tau_max, (n,))

    def acc(q, qd, tau, t):
        kern.accel(q, qd, tau, t, wind_velocity, prm, out)
        return out.copy()

    def plant_update(t, x, u, params):
        q, qd = x[:n], x[n:]
        h = Ts
        k1q, k1v = qd, acc(q, qd, u, t)
        k2q, k2v = qd + 0.5 * h * k1v, acc(q + 0.5 * h * k1q, qd + 0.5 * h * k1v, u, t + 0.5 * h)
        k3q, k3v = qd + 0.5 * h * k2v, acc(q + 0.5 * h * k2q, qd + 0.5 * h * k2v, u, t + 0.5 * h)
        k4q, k4v = qd + h * k3v, acc(q + h * k3q, qd + h * k3v, u, t + h)
        return np.concatenate(
            [q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q), qd + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)]
        )

    names = [f"q{i}" for i in range(n)]
    nl_plant = control.nlsys(
        plant_update,
        lambda t, x, u, p: x[:n],
        dt=Ts,
        name="plant",
        inputs=[f"tau[{i}]" for i in range(n)],
        outputs=[f"q[{i}]" for i in range(n)],
        states=names + [nm + "_d" for nm in names],
    )
    d = ctrl.discretize(Ts).ss()
    d.name = "ctrl"
    sat = control.nlsys(
        None,
        lambda t, x, u, p: np.clip(u, lo, hi),
        dt=Ts,
        name="sat",
        inputs=[f"u[{i}]" for i in range(n)],
        outputs=[f"tau[{i}]" for i in range(n)],
    )
    meas = control.summing_junction(inputs=["q", "n"], outputs="y", dimension=n, name="meas", dt=Ts)
    conn = []
    for i in range(n):
        conn += [
            [f"sat.u[{i}]", f"ctrl.u[{i}]"],
            [f"plant.tau[{i}]", f"sat.tau[{i}]"],
            [f"ctrl.u_applied[{i}]", f"sat.tau[{i}]"],
            [f"meas.q[{i}]", f"plant.q[{i}]"],
            [f"ctrl.y[{i}]", f"meas.y[{i}]"],
        ]
    inplist = (
        [[f"ctrl.r[{i}]"] for i in range(n)]
        + [[f"ctrl.r_dot[{i}]"] for i in range(n)]
        + [[f"ctrl.r_ddot[{i}]"] for i in range(n)]
        + [[f"meas.n[{i}]"] for i in range(n)]
    )
    sys_ = control.interconnect(  # the controller's extra outputs (ESO states, ...) are read by nobody: no warning
        [nl_plant, d, sat, meas],
        check_unused=False,
        connections=conn,
        inplist=inplist,
        inputs=[f"r[{i}]" for i in range(n)]
        + [f"rd[{i}]" for i in range(n)]
        + [f"rdd[{i}]" for i in range(n)]
        + [f"n[{i}]" for i in range(n)],
        outlist=[f"plant.q[{i}]" for i in range(n)],
        outputs=[f"q[{i}]" for i in range(n)],
        dt=Ts,
    )
    t = np.arange(n_steps) * Ts
    sig = ref.evaluate(t)
    noise_samples = noise.samples(n_steps, n) if noise is not None else np.zeros((n_steps, n))
    U = np.vstack([sig.r.T, sig.r_dot.T, sig.r_ddot.T, noise_samples.T])
    r0 = ref.evaluate(np.array([0.0]))
    X0 = np.zeros(sys_.nstates)
    labels = list(sys_.state_labels)
    for i, nm in enumerate(names):
        X0[labels.index(f"plant_{nm}")] = r0.r[0, i]
        X0[labels.index(f"plant_{nm}_d")] = r0.r_dot[0, i]
    t0 = time.perf_counter()
    resp = control.input_output_response(sys_, T=t, U=U, X0=X0)
    wall = time.perf_counter() - t0
    return resp.outputs.T, wall


def run_benchmark(
    *,
    scenario: str = DEFAULT_SCENARIO,
    controller: str | None = None,
    duration: float | None = None,
    repeats: int = 5,
    pc_steps: int = 2000,
    Ts: float | None = None,
) -> BenchResult:
    """Median engine throughput over ``repeats`` runs, and the ratio to the median of as many python-control runs
    alternating with them (under a varying machine load the ratio of single runs swings by 3x).

    Parameters
    ----------
    scenario : str
        A bundled scenario name or a scenario file (module docstring): its plant, reference, noise, constant
        wind, actuator limits (a plain saturation: no drive dynamics, delay or sensor) and controller entries.
    controller : str or None
        The controller entry of the scenario (default: its first ``mp-adrc`` entry, else its first).
    duration : float or None
        Simulated seconds of each engine run (default :data:`DEFAULT_PERIODS` periods).
    repeats : int
        Runs of each side.
    pc_steps : int
        Periods of each python-control run (it is slow; throughput is per period).
    Ts : float or None
        Sample period, s (default the scenario's).
    """
    from mpadrc.sim.engine import simulate

    plant, entry, ctrl, ref, wind, wind_velocity, noise, actuator, scen_Ts = _setup(scenario, controller)
    Ts = scen_Ts if Ts is None else Ts
    duration = DEFAULT_PERIODS * Ts if duration is None else duration
    q0, qd0 = _start(ref)
    kw = {"wind": wind, "noise": noise, "actuator": actuator, "Ts": Ts, "q0": q0, "qd0": qd0}
    t0 = time.perf_counter()
    simulate(plant, ctrl, ref, duration=10 * Ts, **kw)
    compile_s = time.perf_counter() - t0
    rates, pc_rates = [], []
    steps = 0
    for _ in range(repeats):  # alternating, so that both see the same machine load
        t0 = time.perf_counter()
        res = simulate(plant, ctrl, ref, duration=duration, record_every=1000, **kw)
        rates.append(res.meta["steps"] / (time.perf_counter() - t0))
        steps = res.meta["steps"]
        pc_q, pc_wall = _python_control_loop(plant, ctrl, ref, wind_velocity, noise, actuator.tau_max, Ts, pc_steps)
        pc_rates.append(pc_steps / pc_wall)
    short = simulate(plant, ctrl, ref, duration=pc_steps * Ts, record_every=1, **kw)
    if short.metrics.saturation_fraction > 0:
        raise InputError(
            f"the loop of scenario {scenario!r} saturates; the python-control baseline has no anti-windup "
            "(choose a scenario or controller that does not saturate)"
        )
    # python-control's output at t_k is the state at t_k, as recorded by the engine
    diff = float(np.max(np.abs(short.q - pc_q[: short.q.shape[0]])))
    pc_rate = statistics.median(pc_rates)
    med = statistics.median(rates)
    return BenchResult(
        steps_per_second=med,
        steps_per_second_runs=tuple(rates),
        compile_s=compile_s,
        python_control_steps_per_second=pc_rate,
        python_control_steps_per_second_runs=tuple(pc_rates),
        speedup_vs_python_control=med / pc_rate,
        max_abs_q_difference=diff,
        engine_steps=steps,
        python_control_steps=pc_steps,
        Ts=Ts,
        scenario=str(scenario),
        controller=entry,
    )
