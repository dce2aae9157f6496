"""Tracking error and control noise against the sample period: the best MP-ADRC at each rate, validated.

For each ``Ts`` the study asks :func:`mpadrc.linear.proposal.propose_front` for the fastest design at that
rate (and the ones with the noise gain limited to fractions of it: the trade-off at one rate), each certified
by the exact sampled loop over the working points, then runs each in the nonlinear loop
(:func:`mpadrc.sim.engine.simulate`: from rest, the actuator limit, sensor noise) and records

* the tracking error (rms per axis after the transient, and the largest error from the start, against the
  initial error: a start-up must not swing an axis beyond it),
* the control noise (the engine's high-passed torque metric),
* float32: the sampled loop's pole shift with the controller's matrices rounded to float32 in the direct
  form, the delta form and the innovation form the C export uses for MP-ADRC
  (:func:`mpadrc.export.wordlength.quantization_shift`).

:func:`rate_needed` answers "which rate reaches a tracking target": the longest ``Ts`` of the grid whose best
design meets it, and the log-log interpolation between the grid's neighbours.  The same is computed for
fixed designs over ``Ts`` (``fixed``, e.g. the paper's gains) to show where float32 stops being enough.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from mpadrc import _validate as _v
from mpadrc.controllers import Actuator, SampledESOWarning, mp_adrc
from mpadrc.design.validate import SWING_FACTOR
from mpadrc.errors import InputError
from mpadrc.export.wordlength import quantization_shift
from mpadrc.linear.proposal import box_points, plant_points, propose_front
from mpadrc.sim.result import Metrics

__all__ = ["DesignPoint", "DesignSpace", "design_space", "rate_needed", "FixedDesignPoint"]

#: Budget of the delay-margin scan of each design (delay-line states; beyond it the labelled estimate).
DELAY_STATES = 96


def _delay_margin(plant, ctrl, Ts: float) -> tuple[float | None, str]:
    """How many samples of computational delay the design's sampled loop at the nominal point tolerates
    (:func:`mpadrc.linear.sampled.delay_margin_summary`), and how that was found."""
    from mpadrc.linear.sampled import delay_margin_summary

    m = delay_margin_summary(plant, ctrl, Ts=Ts, n_grid=21, max_states=DELAY_STATES)
    if not m["scanned"]:
        return m.get("estimate_samples"), "estimate (continuous margin less one sample)"
    below = m.get("below")
    return m["delay_max_samples"], "scanned" + (f", proved {below['status']} just below" if below else "")


@dataclass(frozen=True)
class DesignPoint:
    """One validated proposal at one rate.

    ``metrics`` is its nonlinear run's :class:`~mpadrc.sim.result.Metrics` (rms error and control noise after
    the transient, divergence); ``max_error`` is the largest error per axis over the whole run, from the start
    (what :attr:`swing_ok` compares with ``initial_error``), which the metrics' window leaves out.
    """

    Ts: float
    rank: int  # 0: the unconstrained proposal; 1.. with a noise limit
    p: float
    omega0: float
    beta0: tuple[float, ...]
    radius_worst: float
    decay_rate: float
    noise_gain: float
    metrics: Metrics
    max_error: tuple[float, ...]
    initial_error: tuple[float, ...]
    shift_direct: float
    shift_delta: float
    stable_direct: bool
    stable_delta: bool
    decay_shift_direct: float = math.nan
    decay_shift_delta: float = math.nan
    shift_innovation: float = math.nan
    decay_shift_innovation: float = math.nan
    stable_innovation: bool = True
    delay_margin_samples: float | None = None
    delay_margin_how: str = ""

    @property
    def tracking(self) -> float:
        """The worst axis' rms tracking error after the transient, rad."""
        return max(self.metrics.rms_error)

    @property
    def noise(self) -> float:
        """The worst axis' control noise, N m."""
        return max(self.metrics.control_noise)

    @property
    def diverged(self) -> bool:
        """The nonlinear run diverged (:attr:`metrics`)."""
        return self.metrics.diverged

    @property
    def swing_ok(self) -> bool:
        """No axis beyond :data:`~mpadrc.design.validate.SWING_FACTOR` times its initial error plus 20 mrad (an
        axis starting on the reference still starts with the reference's rate as its velocity error)."""
        return all(m <= SWING_FACTOR * e0 + 0.02 for m, e0 in zip(self.max_error, self.initial_error, strict=True))


@dataclass(frozen=True)
class FixedDesignPoint:
    """A fixed design evaluated at one rate: sampled stability and the float32 shifts."""

    name: str
    Ts: float
    radius: float
    shift_direct: float
    shift_delta: float
    stable_direct: bool
    stable_delta: bool
    decay_shift_direct: float = math.nan
    decay_shift_delta: float = math.nan
    shift_innovation: float = math.nan
    decay_shift_innovation: float = math.nan
    stable_innovation: bool = True


@dataclass(frozen=True, eq=False)
class DesignSpace:
    """The study: points per rate, rates without a proposal (and why), the fixed designs."""

    plant: str
    Ts_values: tuple[float, ...]
    points: tuple[DesignPoint, ...]
    infeasible: tuple[tuple[float, str], ...]
    fixed: tuple[FixedDesignPoint, ...]
    settings: dict = field(default_factory=dict)

    def best(self) -> list[DesignPoint]:
        """At each feasible rate, the validated point with the least tracking error."""
        out = []
        for Ts in self.Ts_values:
            pts = [p for p in self.points if p.Ts == Ts and not p.diverged]
            if pts:
                out.append(min(pts, key=lambda p: p.tracking))
        return out


def rate_needed(space: DesignSpace, target: float) -> dict:
    """The longest sample period of ``space`` whose best validated design tracks within ``target`` (rad rms,
    worst axis).

    Returns ``{"Ts_grid": longest grid Ts meeting it or None, "Ts_interpolated": log-log interpolation to the
    next grid Ts (or None), "target": target}``.
    """
    best = sorted(space.best(), key=lambda p: p.Ts)
    ok = [p for p in best if p.tracking <= target]
    if not ok:
        return {"target": target, "Ts_grid": None, "Ts_interpolated": None}
    last = max(ok, key=lambda p: p.Ts)
    nxt = [p for p in best if p.Ts > last.Ts]
    interp = None
    if nxt:
        b = nxt[0]
        if b.tracking > target > 0 and last.tracking > 0:
            x0, x1 = math.log(last.Ts), math.log(b.Ts)
            y0, y1 = math.log(last.tracking), math.log(b.tracking)
            interp = math.exp(x0 + (math.log(target) - y0) * (x1 - x0) / (y1 - y0))
    return {"target": target, "Ts_grid": last.Ts, "Ts_interpolated": interp}


def design_space(
    plant,
    Ts_values,
    *,
    box,
    reference,
    duration: float = 0.5,
    transient_s: float = 0.25,
    noise=None,
    tau_max,
    noise_fractions=(0.1,),
    gain_margin: float = 2.0,
    fixed: dict | None = None,
    progress=None,
    q0=None,
) -> DesignSpace:
    """Run the study (module docstring).

    Parameters
    ----------
    plant : Plant
        Any plant of the protocol (a built-in one, one a package offers, yours), simulated (and linearized at
        :func:`~mpadrc.linear.proposal.box_points` of ``box``).
    Ts_values : sequence of float
        Sample periods, s.
    box : (lo, hi)
        The working box the proposals are certified over (rad per axis).
    reference : reference object
        What the nonlinear runs track (from rest).
    duration, transient_s : float
        Run length and start of the metrics window, s.
    noise : WhiteNoise, optional
        Sensor noise of the runs.
    tau_max : float or array_like
        Actuator limit (N m, or N for a linear axis; scalar or per axis); no default.
    noise_fractions : sequence of float
        Extra proposals per rate with the noise gain limited to these fractions of the fastest one's.
    gain_margin : float
    fixed : dict, optional
        ``{name: (p, omega0, beta0)}`` fixed designs to evaluate (sampled radius, float32) at every rate.
    progress : callable(str), optional
    q0 : array_like (n,), optional
        Where the runs start, at rest (default the origin); the initial error is ``|r(0) - q0|``.
    """
    from mpadrc.linear.loop import as_linearization
    from mpadrc.linear.sampled import sampled_loop
    from mpadrc.sim.engine import simulate

    Ts_values = _v.floats(Ts_values, "Ts_values", positive=True)
    lo, hi = box
    Q = box_points(lo, hi)
    plants = plant_points(plant, Q)
    start = np.zeros(plant.n) if q0 is None else _v.floats(q0, "q0", n=plant.n)
    lin0 = plant.linearize(start)  # the plant held where the runs start
    P0 = as_linearization(lin0)
    e0 = tuple(float(x) for x in np.abs(reference.evaluate(np.array([0.0])).r[0] - start))
    points, infeasible, fixed_pts = [], [], []
    act = Actuator(tau_max)
    for Ts in Ts_values:
        if progress:
            progress(f"Ts = {Ts:g} s: proposals")
        try:
            props = propose_front(plants, Ts=Ts, noise_fractions=noise_fractions, gain_margin=gain_margin)
        except InputError as exc:
            infeasible.append((Ts, str(exc)))
            props = ()
        for rank, pr in enumerate(props):
            ctrl = pr.controller()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SampledESOWarning)
                res = simulate(
                    plant,
                    ctrl,
                    reference,
                    Ts=Ts,
                    duration=duration,
                    actuator=act,
                    noise=noise,
                    transient_s=transient_s,
                    q0=start,
                )
                qd, qf = quantization_shift(P0, ctrl, Ts, "direct"), quantization_shift(P0, ctrl, Ts, "delta")
                qi = quantization_shift(P0, ctrl, Ts, "innovation")
            m = res.metrics
            err = np.abs(res.q - res.q_ref)
            dm, how = _delay_margin(P0, ctrl, Ts)
            points.append(
                DesignPoint(
                    Ts=Ts,
                    rank=rank,
                    p=pr.p,
                    omega0=pr.omega0,
                    beta0=tuple(float(b) for b in pr.beta0),
                    radius_worst=pr.radius_worst,
                    decay_rate=pr.decay_rate,
                    noise_gain=pr.noise_gain,
                    metrics=m,
                    max_error=tuple(float(x) for x in err.max(axis=0)),
                    initial_error=e0,
                    shift_direct=qd.rel_shift,
                    shift_delta=qf.rel_shift,
                    stable_direct=qd.stable_float,
                    stable_delta=qf.stable_float,
                    decay_shift_direct=qd.decay_shift,
                    decay_shift_delta=qf.decay_shift,
                    shift_innovation=qi.rel_shift,
                    decay_shift_innovation=qi.decay_shift,
                    stable_innovation=qi.stable_float,
                    delay_margin_samples=dm,
                    delay_margin_how=how,
                )
            )
        for name, (p, w0, b0) in (fixed or {}).items():
            ctrl = mp_adrc(p, w0, b0, n=plant.n)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SampledESOWarning)
                try:
                    rho = sampled_loop(P0, ctrl, Ts=Ts).spectral_radius
                except InputError:
                    continue
                qd, qf = quantization_shift(P0, ctrl, Ts, "direct"), quantization_shift(P0, ctrl, Ts, "delta")
                qi = quantization_shift(P0, ctrl, Ts, "innovation")
            fixed_pts.append(
                FixedDesignPoint(
                    name=name,
                    Ts=Ts,
                    radius=rho,
                    shift_direct=qd.rel_shift,
                    shift_delta=qf.rel_shift,
                    stable_direct=qd.stable_float,
                    stable_delta=qf.stable_float,
                    decay_shift_direct=qd.decay_shift,
                    decay_shift_delta=qf.decay_shift,
                    shift_innovation=qi.rel_shift,
                    decay_shift_innovation=qi.decay_shift,
                    stable_innovation=qi.stable_float,
                )
            )
    settings = {
        "box": [list(map(float, lo)), list(map(float, hi))],
        "duration": duration,
        "transient_s": transient_s,
        "tau_max": tau_max,
        "gain_margin": gain_margin,
        "noise_std": None if noise is None else list(noise.std),
        "noise_fractions": list(noise_fractions),
    }
    label = f"{plant.name} {getattr(plant, 'params_name', '') or ''}".strip()
    if getattr(plant, "variant", None):
        label += f" ({plant.variant})"
    return DesignSpace(
        plant=label,
        Ts_values=Ts_values,
        points=tuple(points),
        infeasible=tuple(infeasible),
        fixed=tuple(fixed_pts),
        settings=settings,
    )
