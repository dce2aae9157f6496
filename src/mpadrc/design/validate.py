"""A design validated in the nonlinear loop: a step from rest at a hold point, with the actuator limit and the noise.

The linear certificates of :mod:`mpadrc.linear.proposal` hold for the local models of Eq. (21) at hold points,
without saturation.  :func:`validate_nonlinear` runs the proposal on the plant itself
(:func:`mpadrc.sim.engine.simulate`, any plant of the protocol): the plant at rest at a hold point ``q_hold``
(``q = q_hold``, ``q' = 0``, the controller's states zero), the reference a constant step
``q_hold + step`` and the actuator limit ``tau_max``, once without sensor noise and, when the plant's noise
level is given (a scenario's ``[noise] std``), once more with it.  The design rule the criteria come from:
MP-ADRC with an exact observer turns each axis into the first-order error dynamics ``e' = -k e`` (Eq. 26 with
the filter, Eq. 37-39), whose response to a step from rest is monotone and never crosses the reference; the
observer's transient, the filter's start and the saturation (with the clamp anti-windup) add to it, within
these allowances per axis, each judged and reported by name:

* **swing**: ``max |e(t)| <= SWING_FACTOR |e(0)|`` (:data:`SWING_FACTOR`, 5 %): the error never grows;
* **overshoot**: ``max_t (q - r) sign(step) <= OVERSHOOT_MAX |step|`` (:data:`OVERSHOOT_MAX`, 5 %): the
  response never passes the reference by more (a monotone target does not pass it at all); the swing alone
  lets a response cross to the other side by up to 105 % of the step;
* **settling**: ``max |e|`` over the last :data:`SETTLE_WINDOW` of the run within :data:`SETTLE_FRACTION`
  of ``|step|`` (the settling time, the last time ``|e| > SETTLE_FRACTION |step|``, is reported);
* **saturation share**: the actuator at its limit at most :data:`SATURATION_MAX` of the run (the start-up may
  saturate; a run spent mostly at the limit is bang-bang control, not the design's loop) and at most
  :data:`SATURATION_TAIL_MAX` of the last :data:`SETTLE_WINDOW` (a settled loop holds the plant off the limit);
* **noise**: with the stated noise the run does not diverge and stays off the limit in its last
  :data:`SETTLE_WINDOW` (at most :data:`SATURATION_TAIL_MAX`): a noise gain that drives the actuator to its
  limit makes the loop chatter there;
* no divergence.

A proposal that fails any of them is *not validated* (``validated`` False; :attr:`NonlinearValidation.failures`
says which, with the numbers), never hidden.  Without a noise level the noise criterion is not judged, and the
result says so (``"no noise level given"``).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from mpadrc import _validate as _v
from mpadrc.errors import InputError

__all__ = [
    "NonlinearValidation",
    "OVERSHOOT_MAX",
    "SATURATION_MAX",
    "SATURATION_TAIL_MAX",
    "SETTLE_FRACTION",
    "SETTLE_WINDOW",
    "SWING_FACTOR",
    "validate_nonlinear",
    "default_step",
]

#: Largest ``max |e| / |e(0)|`` accepted per axis (the first-order target loop is monotone: 1; 5 % allowance).
SWING_FACTOR = 1.05
#: Largest excursion past the reference, as a fraction of the step (the target never crosses: 0; 5 % allowance).
OVERSHOOT_MAX = 0.05
#: Settled: ``max |e|`` over the last part of the run within this fraction of the step.
SETTLE_FRACTION = 0.02
#: The last fraction of the run in which the settling (and the tail's saturation) is checked.
SETTLE_WINDOW = 0.2
#: Largest share of the run with an axis at its limit (the start-up's saturated move is a part, not the whole).
SATURATION_MAX = 0.5
#: Largest share of the run's last SETTLE_WINDOW with an axis at its limit, with and without noise.
SATURATION_TAIL_MAX = 0.05
#: Default step: this fraction of the half-width of the box the proposal was certified over.
STEP_FRACTION = 0.5


@dataclass(frozen=True)
class NonlinearValidation:
    """The outcome of :func:`validate_nonlinear` (angles in the plant's axis units).

    Per axis: ``max_error``, ``initial_error`` (``|step|``), ``final_error`` (max over the last
    :data:`SETTLE_WINDOW`), ``overshoot`` (past the reference, fraction of the step), ``settling_time`` (s;
    ``inf`` when not settled by the end), ``saturated_fraction`` and ``tail_saturated_fraction`` (shares of
    the run and of its last window at the limit).  ``noise_std`` is the noise level of the noisy run (None:
    none given, not run), ``noise_*`` its outcome.
    """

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
    overshoot: tuple[float, ...] = ()
    settling_time: tuple[float, ...] = ()
    tail_saturated_fraction: tuple[float, ...] = ()
    noise_std: tuple[float, ...] | None = None
    noise_source: str = "no noise level given"
    noise_diverged: bool = False
    noise_tail_saturated_fraction: tuple[float, ...] = ()
    noise_final_error: tuple[float, ...] = ()
    swing_factor: float = SWING_FACTOR
    settle_fraction: float = SETTLE_FRACTION
    overshoot_max: float = OVERSHOOT_MAX
    saturation_max: float = SATURATION_MAX
    saturation_tail_max: float = SATURATION_TAIL_MAX
    truncated: bool = False  # the run was cut to ``max_periods``: "not settled" may mean "not yet"

    @property
    def swing(self) -> tuple[float, ...]:
        """``max |e| / |e(0)|`` per axis."""
        return tuple(m / e0 for m, e0 in zip(self.max_error, self.initial_error, strict=True))

    @property
    def within_swing(self) -> bool:
        """Every axis within :attr:`swing_factor` times its initial error."""
        return all(s <= self.swing_factor for s in self.swing)

    @property
    def within_overshoot(self) -> bool:
        """Every axis passes its reference by at most :attr:`overshoot_max` of its step."""
        return all(o <= self.overshoot_max for o in self.overshoot)

    @property
    def settled(self) -> bool:
        """Every axis' error over the last part of the run within :attr:`settle_fraction` of its step."""
        return all(f <= self.settle_fraction * e0 for f, e0 in zip(self.final_error, self.initial_error, strict=True))

    @property
    def within_saturation(self) -> bool:
        """At the limit at most :attr:`saturation_max` of the run and :attr:`saturation_tail_max` of its tail."""
        return all(f <= self.saturation_max for f in self.saturated_fraction) and all(
            f <= self.saturation_tail_max for f in self.tail_saturated_fraction
        )

    @property
    def noise_ok(self) -> bool | None:
        """The noisy run neither diverged nor ended at the limit (None: no noise level given, not judged)."""
        if self.noise_std is None:
            return None
        return (not self.noise_diverged) and all(
            f <= self.saturation_tail_max for f in self.noise_tail_saturated_fraction
        )

    @property
    def failures(self) -> tuple[str, ...]:
        """Each failed criterion in words, with the worst axis and its number (empty when validated)."""
        out = []
        if self.diverged:
            out.append(f"diverged ({self.diverged_reason})")
        if not self.within_swing:
            ax = int(np.argmax(self.swing))
            out.append(
                f"swing: axis {ax} reaches {self.swing[ax]:.3g} times its initial error (bound {self.swing_factor:g})"
            )
        if not self.within_overshoot:
            ax = int(np.argmax(self.overshoot))
            out.append(
                f"overshoot: axis {ax} passes the reference by {self.overshoot[ax]:.1%} of its step "
                f"(bound {self.overshoot_max:.0%})"
            )
        if not self.settled:
            fe = [f / e for f, e in zip(self.final_error, self.initial_error, strict=True)]
            ax = int(np.argmax(fe))
            out.append(
                f"settling: axis {ax} ends at {fe[ax]:.3g} of its initial error (bound "
                f"{self.settle_fraction:g})" + (" (run cut at the period cap)" if self.truncated else "")
            )
        if not self.within_saturation:
            ax = int(np.argmax(self.saturated_fraction))
            tx = int(np.argmax(self.tail_saturated_fraction))
            parts = []
            if self.saturated_fraction[ax] > self.saturation_max:
                parts.append(
                    f"axis {ax} at the limit {self.saturated_fraction[ax]:.0%} of the run (bound "
                    f"{self.saturation_max:.0%})"
                )
            if self.tail_saturated_fraction[tx] > self.saturation_tail_max:
                parts.append(
                    f"axis {tx} at the limit {self.tail_saturated_fraction[tx]:.0%} of the last "
                    f"{SETTLE_WINDOW:.0%} (bound {self.saturation_tail_max:.0%})"
                )
            out.append("saturation: " + ", ".join(parts))
        if self.noise_ok is False:
            assert self.noise_std is not None  # noise_ok judges only with a noise level
            ax = int(np.argmax(self.noise_tail_saturated_fraction)) if self.noise_tail_saturated_fraction else 0
            share = self.noise_tail_saturated_fraction[ax] if self.noise_tail_saturated_fraction else float("nan")
            out.append(
                f"noise: with {max(self.noise_std):.3g} of sensor noise ({self.noise_source}) "
                + (
                    "the run diverges"
                    if self.noise_diverged
                    else f"axis {ax} is at the limit {share:.0%} of the last {SETTLE_WINDOW:.0%} "
                    f"(bound {self.saturation_tail_max:.0%})"
                )
            )
        return tuple(out)

    @property
    def validated(self) -> bool:
        """No divergence, within the swing, overshoot and saturation bounds, settled, and (with a noise level)
        off the limit with the noise."""
        return not self.failures

    def as_dict(self) -> dict:
        """A JSON-ready dict of the check, with the rules it applied in words."""
        return {
            "validated": self.validated,
            "failures": list(self.failures),
            "diverged": self.diverged,
            "diverged_reason": self.diverged_reason,
            "within_swing": self.within_swing,
            "within_overshoot": self.within_overshoot,
            "settled": self.settled,
            "within_saturation": self.within_saturation,
            "noise_ok": self.noise_ok,
            "swing": list(self.swing),
            "swing_factor": self.swing_factor,
            "overshoot": list(self.overshoot),
            "overshoot_max": self.overshoot_max,
            "max_error": list(self.max_error),
            "initial_error": list(self.initial_error),
            "final_error": list(self.final_error),
            "settle_fraction": self.settle_fraction,
            "settling_time": [t if math.isfinite(t) else None for t in self.settling_time],
            "saturated_fraction": list(self.saturated_fraction),
            "saturation_max": self.saturation_max,
            "tail_saturated_fraction": list(self.tail_saturated_fraction),
            "saturation_tail_max": self.saturation_tail_max,
            "noise_std": None if self.noise_std is None else list(self.noise_std),
            "noise_source": self.noise_source,
            "noise_diverged": self.noise_diverged,
            "noise_tail_saturated_fraction": list(self.noise_tail_saturated_fraction),
            "noise_final_error": list(self.noise_final_error),
            "q_hold": list(self.q_hold),
            "step": list(self.step),
            "tau_max": list(self.tau_max),
            "Ts": self.Ts,
            "duration": self.duration,
            "truncated": self.truncated,
            "rule": (
                f"from rest at q_hold, step reference, per axis: max|e| <= {self.swing_factor:g} |e(0)|, "
                f"overshoot past the reference <= {self.overshoot_max:g} |step|, |e| <= "
                f"{self.settle_fraction:g} |e(0)| over the last {SETTLE_WINDOW:g} of the run, at the "
                f"limit <= {self.saturation_max:g} of the run and <= {self.saturation_tail_max:g} of its "
                f"last {SETTLE_WINDOW:g} (also with the stated sensor noise), no divergence"
            ),
        }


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
    noise_std=None,
    noise_source: str = "",
    noise_seed: int = 1,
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
    noise_std : float or sequence of float, optional
        The plant's sensor noise level (standard deviation per sample, the plant's units; a scenario's
        ``[noise] std``): a second run with that white noise is judged (module docstring).  None: not run,
        and the result says ``"no noise level given"``.
    noise_source : str
        Where the noise level comes from (for the report).
    noise_seed : int
        Seed of the noise.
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
    if noise_std is not None:
        noise_std = np.broadcast_to(np.asarray(noise_std, dtype=float), (n,)).copy()
        if not np.all(np.isfinite(noise_std)) or np.any(noise_std < 0):
            raise InputError(f"noise_std must be finite and >= 0, got {noise_std.tolist()}")

    def run(noise):
        from mpadrc.sim.signals import WhiteNoise

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SampledESOWarning)
            return simulate(
                plant,
                controller,
                ConstantReference(tuple(q_hold + step)),
                Ts=Ts,
                duration=duration,
                actuator=act,
                q0=q_hold,
                qd0=np.zeros(n),
                noise=None if noise is None else WhiteNoise(tuple(noise), seed=noise_seed),
            )

    def at_limit(res):
        with np.errstate(invalid="ignore"):
            return np.abs(res.tau) >= tm * (1 - 1e-12)

    res = run(None)
    e = res.q - res.q_ref
    err = np.abs(e)
    tail = res.t >= res.t[-1] * (1.0 - SETTLE_WINDOW)
    sat = at_limit(res)
    over = np.maximum(0.0, np.max(e * np.sign(step), axis=0)) / np.abs(step)
    outside = err > SETTLE_FRACTION * np.abs(step)
    settle = []
    for i in range(n):
        idx = np.flatnonzero(outside[:, i])
        if idx.size == 0:
            settle.append(0.0)
        elif idx[-1] == len(res.t) - 1:
            settle.append(math.inf)
        else:
            settle.append(float(res.t[idx[-1] + 1] - res.t[0]))
    m = res.metrics
    reason = m.divergence_reason if m.diverged else None
    noise_kw: dict = {}
    if noise_std is not None and np.any(noise_std > 0):
        rn = run(noise_std)
        tail_n = rn.t >= rn.t[-1] * (1.0 - SETTLE_WINDOW)
        noise_kw = dict(
            noise_std=tuple(map(float, noise_std)),
            noise_source=noise_source or "given",
            noise_diverged=bool(rn.metrics.diverged),
            noise_tail_saturated_fraction=tuple(map(float, np.mean(at_limit(rn)[tail_n], axis=0))),
            noise_final_error=tuple(map(float, np.abs(rn.q - rn.q_ref)[tail_n].max(axis=0))),
        )
    elif noise_std is not None:
        noise_kw = dict(noise_source=f"zero noise level ({noise_source or 'given'}): not run")
    return NonlinearValidation(
        q_hold=tuple(map(float, q_hold)),
        step=tuple(map(float, step)),
        tau_max=tuple(map(float, tm)),
        Ts=float(Ts),
        duration=float(res.t[-1]),
        max_error=tuple(map(float, err.max(axis=0))),
        initial_error=tuple(map(float, np.abs(step))),
        final_error=tuple(map(float, err[tail].max(axis=0))),
        saturated_fraction=tuple(map(float, np.mean(sat, axis=0))),
        diverged=bool(m.diverged),
        diverged_reason=None if reason is None else str(reason),
        truncated=truncated,
        overshoot=tuple(map(float, over)),
        settling_time=tuple(settle),
        tail_saturated_fraction=tuple(map(float, np.mean(sat[tail], axis=0))),
        **noise_kw,
    )
