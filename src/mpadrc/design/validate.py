"""A design validated in the nonlinear loop: a step from rest at a hold point, with the actuator limit.

The linear certificates of :mod:`mpadrc.linear.proposal` hold for the local models of Eq. (21) at hold points,
without saturation.  :func:`validate_nonlinear` runs the proposal on the plant itself
(:func:`mpadrc.sim.engine.simulate`, any plant of the protocol): the plant at rest at a hold point ``q_hold``
(``q = q_hold``, ``q' = 0``, the controller's states zero), the reference a constant step
``q_hold + step`` and the actuator limit ``tau_max``, no sensor noise.  It records per axis

* ``max |e(t)|`` over the run against the initial error ``|e(0)| = |step|``,
* whether the run settled: ``max |e|`` over the last :data:`SETTLE_WINDOW` of the run within
  :data:`SETTLE_FRACTION` of ``|step|``,
* whether the engine flagged a divergence.

The design rule the bound comes from: MP-ADRC with an exact observer turns each axis into the first-order
error dynamics ``e' = -k e`` (Eq. 26 with the filter, Eq. 37-39), whose response to a step from rest is
monotone: ``|e(t)| <= |e(0)|``.  An ideal design never swings beyond the initial error; the observer's
transient, the filter's start and the saturation (with the clamp anti-windup) add an overshoot, which the
validation allows up to :data:`SWING_FACTOR` (5 %) of the initial error and no more.  A proposal beyond that,
not settled or diverged is reported as *not validated* (``validated`` False), never hidden.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from mpadrc import _validate as _v
from mpadrc.errors import InputError

__all__ = ["NonlinearValidation", "SETTLE_FRACTION", "SETTLE_WINDOW", "SWING_FACTOR", "validate_nonlinear",
           "default_step"]

#: Largest ``max |e| / |e(0)|`` accepted per axis (the first-order target loop is monotone: 1; 5 % allowance).
SWING_FACTOR = 1.05
#: Settled: ``max |e|`` over the last part of the run within this fraction of the step.
SETTLE_FRACTION = 0.02
#: The last fraction of the run in which the settling is checked.
SETTLE_WINDOW = 0.2
#: Default step: this fraction of the half-width of the box the proposal was certified over.
STEP_FRACTION = 0.5


@dataclass(frozen=True)
class NonlinearValidation:
    """The outcome of :func:`validate_nonlinear` (angles in the plant's axis units)."""

    q_hold: tuple[float, ...]
    step: tuple[float, ...]
    tau_max: tuple[float, ...]
    Ts: float
    duration: float
    max_error: tuple[float, ...]
    initial_error: tuple[float, ...]
    final_error: tuple[float, ...]
    saturated_fraction: tuple[float, ...]
    diverged: bool
    diverged_reason: str | None
    swing_factor: float = SWING_FACTOR
    settle_fraction: float = SETTLE_FRACTION
    truncated: bool = False      # the run was cut to ``max_periods``: "not settled" may mean "not yet"

    @property
    def swing(self) -> tuple[float, ...]:
        """``max |e| / |e(0)|`` per axis."""
        return tuple(m / e0 for m, e0 in zip(self.max_error, self.initial_error, strict=True))

    @property
    def within_swing(self) -> bool:
        """Every axis within :attr:`swing_factor` times its initial error."""
        return all(s <= self.swing_factor for s in self.swing)

    @property
    def settled(self) -> bool:
        """Every axis' error over the last part of the run within :attr:`settle_fraction` of its step."""
        return all(f <= self.settle_fraction * e0 for f, e0 in zip(self.final_error, self.initial_error, strict=True))

    @property
    def validated(self) -> bool:
        """Not diverged, within the swing bound and settled."""
        return (not self.diverged) and self.within_swing and self.settled

    def as_dict(self) -> dict:
        """A JSON-ready dict of the check, with the rule it applied in words."""
        return {"validated": self.validated, "diverged": self.diverged, "diverged_reason": self.diverged_reason,
                "within_swing": self.within_swing, "settled": self.settled,
                "swing": list(self.swing), "swing_factor": self.swing_factor,
                "max_error": list(self.max_error), "initial_error": list(self.initial_error),
                "final_error": list(self.final_error), "settle_fraction": self.settle_fraction,
                "saturated_fraction": list(self.saturated_fraction),
                "q_hold": list(self.q_hold), "step": list(self.step), "tau_max": list(self.tau_max),
                "Ts": self.Ts, "duration": self.duration, "truncated": self.truncated,
                "rule": (f"from rest at q_hold, step reference: max|e| <= {self.swing_factor:g} |e(0)| per axis, "
                         f"|e| <= {self.settle_fraction:g} |e(0)| over the last {SETTLE_WINDOW:g} of the run, "
                         "no divergence")}


def default_step(q_lo, q_hi, fraction: float = STEP_FRACTION) -> tuple[np.ndarray, np.ndarray]:
    """The hold point (the box's centre) and the step (``fraction`` of the box's half-width, every axis)."""
    lo, hi = np.asarray(q_lo, dtype=float), np.asarray(q_hi, dtype=float)
    return 0.5 * (lo + hi), fraction * 0.5 * (hi - lo)


def _saturated_time(plant, q_hold, step, tau_max) -> float:
    """Twice the rest-to-rest bang-bang time ``2 sqrt(|step_i| / a_i)`` of the slowest axis, ``a_i = tau_max_i
    B_ii`` with ``B = M(q_hold)^-1`` (Eq. 21 at the hold point): the shortest time a saturated actuator moves
    the axis by its step without gravity or coupling, doubled for them.  Zero without a limit."""
    tm = np.broadcast_to(np.asarray(tau_max, dtype=float), step.shape)
    if not np.any(np.isfinite(tm)):
        return 0.0
    b = np.abs(np.diag(np.asarray(plant.linearize(q_hold).B, dtype=float)))
    with np.errstate(divide="ignore"):
        t = np.where(np.isfinite(tm) & (b > 0), 2.0 * np.sqrt(np.abs(step) / (tm * b)), 0.0)
    return float(2.0 * np.max(t))


def validate_nonlinear(
    plant,
    controller,
    Ts: float,
    *,
    q_hold,
    step,
    tau_max,
    decay_rate: float | None = None,
    duration: float | None = None,
    max_periods: int = 200_000,
) -> NonlinearValidation:
    """Run a design on the nonlinear plant from rest and check the start-up (module docstring).

    Parameters
    ----------
    plant : plant of the plant protocol
        Simulated by :func:`mpadrc.sim.engine.simulate`.
    controller : LinearController
        The design (e.g. :meth:`~mpadrc.linear.proposal.RateProposal.controller`).
    Ts : float
        Sample period, s.
    q_hold : sequence of float (n,)
        The hold point the run starts at, at rest.
    step : float or sequence of float (n,)
        The step of the reference from ``q_hold``; nonzero on every axis (the metric divides by it).
    tau_max : float or sequence of float
        Actuator limit per axis (``inf``: none).
    decay_rate : float, optional
        The design's slowest decay (rad/s, e.g. ``RateProposal.decay_rate``): when ``duration`` is not given
        it is ten time constants plus :func:`_saturated_time` (a saturated start-up moves no faster than the
        actuator allows, whatever the linear design's decay).
    duration : float, optional
        Run length, s.  One of ``duration``, ``decay_rate`` is needed.
    max_periods : int
        Cap on ``duration / Ts`` (a longer run is cut to it; the settling verdict then says what it saw).
    """
    from mpadrc.controllers import Actuator, SampledESOWarning
    from mpadrc.sim.engine import simulate
    from mpadrc.sim.references import ConstantReference

    n = plant.n
    q_hold = np.asarray(q_hold, dtype=float).ravel()
    step = np.broadcast_to(np.asarray(step, dtype=float), (n,)).copy()
    if q_hold.shape != (n,) or not np.all(np.isfinite(q_hold)):
        raise InputError(f"q_hold must be {n} finite numbers, got {q_hold.tolist()}")
    if not np.all(np.isfinite(step)) or np.any(step == 0.0):
        raise InputError(f"step must be finite and nonzero on every axis, got {step.tolist()}")
    Ts = _v.positive(Ts, "Ts")
    if duration is None:
        if decay_rate is None or not (math.isfinite(decay_rate) and decay_rate > 0):
            raise InputError("give duration or a positive decay_rate")
        duration = 10.0 / decay_rate + _saturated_time(plant, q_hold, step, tau_max)
    truncated = float(duration) > max_periods * Ts
    duration = min(float(duration), max_periods * Ts)
    duration = max(duration, 50 * Ts)
    act = Actuator(tau_max)
    tm = np.broadcast_to(np.asarray(act.tau_max, dtype=float), (n,))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SampledESOWarning)
        res = simulate(plant, controller, ConstantReference(tuple(q_hold + step)), Ts=Ts, duration=duration,
                       actuator=act, q0=q_hold, qd0=np.zeros(n))
    err = np.abs(res.q - res.q_ref)
    tail = res.t >= res.t[-1] * (1.0 - SETTLE_WINDOW)
    with np.errstate(invalid="ignore"):
        sat = np.mean(np.abs(res.tau) >= tm * (1 - 1e-12), axis=0)
    m = res.metrics
    reason = m.divergence_reason if m.diverged else None
    return NonlinearValidation(
        q_hold=tuple(map(float, q_hold)), step=tuple(map(float, step)), tau_max=tuple(map(float, tm)), Ts=float(Ts),
        duration=float(res.t[-1]), max_error=tuple(map(float, err.max(axis=0))),
        initial_error=tuple(map(float, np.abs(step))), final_error=tuple(map(float, err[tail].max(axis=0))),
        saturated_fraction=tuple(map(float, sat)), diverged=bool(m.diverged),
        diverged_reason=None if reason is None else str(reason), truncated=truncated)
