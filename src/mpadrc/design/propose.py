"""A rate proposal that is validated in the nonlinear loop, or an honest "no valid design at this rate".

:func:`mpadrc.linear.proposal.propose_at_rate` certifies the *linear* sampled loop over the working points;
it knows neither the actuator limit nor how far the plant is asked to move.  Run from rest with the limit
(:func:`mpadrc.design.validate.validate_nonlinear`), its fastest design can fail in two ways, both measured
(docs/hardware.md, "Why a linear proposal fails from rest"):

* **authority**: the design asks far more torque than the actuator has.  MP-ADRC with an exact observer is
  the PID ``tau = -beta0 (s + 2p + p^2/s) E`` (Eq. 26-27 with ``Z -> 0``); for a step ``E(0)`` the
  proportional part alone asks ``2 p beta0 E(0)``, 10^4 times the rigid body's 1 kN m at Ts = 1 ms.  The
  actuator then saturates for the whole run and the loop ends in a slow saturated oscillation instead of
  settling (rigid body, Ts < 10 ms; two-link arm, Ts = 10 us);
* **coupling**: the diagonal rule ``beta0 = k diag(1/B_ii)`` makes ``B beta0`` diagonal only where ``B`` is.
  The arm's ``B`` at its hold point has ``|B_12| / B_11 = 2``: the shoulder's loop drives the elbow, whose
  observer at Ts = 10 ms (omega0 <= 40 rad/s) is too slow to reject it, and the elbow swings to twice its
  initial error without ever saturating.

The rule here: keep the linear proposal when it validates (nothing changes for a plant whose proposal does).  Otherwise
search the candidates of the same sampled scan, over a wider omega0 grid (a fast rate may run a slow design)
and over both structures of beta0 (``diagonal`` and ``decoupled`` ``k B(q_nom)^-1``, which makes
``B beta0 = k I`` at the nominal point), with the nonlinear run as the final filter.  The search starts at
the fastest candidate whose slowest decay is within :data:`AUTHORITY_START` times the *authority bandwidth*

    omega_a = min_i sqrt((tau_max_i - |tau0_i|) / (|M(q_hold)| |step|)_i)

(the bandwidth at which a first-order target ``e' = -omega e`` from the step, whose largest acceleration is
``omega^2 |step|``, asks through the inertia ``M = B^-1`` of Eq. (3) exactly the torque the actuator has left
over the holding torque ``tau0``), goes down by factors of :data:`DESCENT` in decay until a candidate
validates and bisects back up between the last failure and the first success.  A candidate whose run would
not fit in ``max_periods`` is not tried (it could only be "not settled yet").  When nothing validates the
answer says so, with the failures, and proposes nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mpadrc.controllers import mp_adrc
from mpadrc.design.validate import NonlinearValidation, _saturated_time, default_step, validate_nonlinear
from mpadrc.errors import InputError
from mpadrc.linear._checks import positive
from mpadrc.linear.proposal import (
    LAMBDA_TS_MAX,
    RateProposal,
    _rate_proposal,
    _rate_scan,
    _select,
    plant_points,
    sampled_noise_gain,
)

__all__ = [
    "AUTHORITY_START",
    "COUPLING",
    "DESCENT",
    "Attempt",
    "ValidatedProposal",
    "authority_bandwidth",
    "propose_validated",
]

#: The search starts at the fastest candidate whose decay is at most this many authority bandwidths (the
#: validated designs measured on the arm and the rigid body sit at 0.25-3.1 omega_a, the failures at >= 10).
AUTHORITY_START = 2.0
#: Off-diagonal Gershgorin row sum of the nominal B, relative to its diagonal, above which the decoupled
#: structure ``beta0 = k B^-1`` is searched too.
COUPLING = 0.01
#: The descent's factor in decay between tries, before the bisection back up.
DESCENT = 3.0
#: The default omega0 Ts grid of the linear rule, and the wider grid's extension (halvings, down to
#: omega0 = 10 omega_a).
_C_GRID = (0.4, 0.25, 0.15, 0.1, 0.06, 0.03, 0.015)
_P_RATIOS = (0.3, 0.1, 0.03, 0.01, 0.003)


@dataclass(frozen=True)
class Attempt:
    """One candidate run in the nonlinear loop."""

    p: float
    omega0: float
    k: float
    structure: str
    decay_rate: float
    validated: bool
    summary: str

    def as_dict(self) -> dict:
        """The attempt's fields, by name."""
        return dict(self.__dict__)


@dataclass(frozen=True, eq=False)
class ValidatedProposal:
    """The outcome of :func:`propose_validated`.

    ``proposal`` is the validated design (None when no candidate validated); ``validation`` its nonlinear
    run (or, with no design, the linear rule's failing run); ``linear`` the linear rule's proposal;
    ``attempts`` every nonlinear run, in order; ``reason`` what was chosen and why.
    """

    proposal: RateProposal | None
    validation: NonlinearValidation
    linear: RateProposal
    authority_bandwidth: float
    attempts: tuple[Attempt, ...]
    n_pool: int
    reason: str

    @property
    def validated(self) -> bool:
        return self.proposal is not None

    def search_dict(self) -> dict:
        """The search as a JSON-ready dict (verdict, authority bandwidth, linear rule, attempts, reason)."""
        return {
            "validated": self.validated,
            "authority_bandwidth": self.authority_bandwidth,
            "authority_start": AUTHORITY_START,
            "n_pool": self.n_pool,
            "linear_rule": {
                "p": self.linear.p,
                "omega0": self.linear.omega0,
                "k": self.linear.k,
                "structure": self.linear.structure,
                "decay_rate": self.linear.decay_rate,
            },
            "attempts": [a.as_dict() for a in self.attempts],
            "reason": self.reason,
        }


def authority_bandwidth(plant, q_hold, step, tau_max) -> float:
    """``omega_a`` of the module docstring (rad/s; ``inf`` without a limit, 0 when the limit cannot even hold
    the plant at ``q_hold``).

    Parameters
    ----------
    plant : Plant
        The plant (its inertia and hold torque at ``q_hold``).
    q_hold : array_like (n,)
        The hold attitude (rad, or the plant's units).
    step : array_like (n,)
        The reference step from ``q_hold``, per axis.
    tau_max : array_like (n,) or None
        The actuator limit per axis (N m); None for no limit.
    """
    n = plant.n
    tm = np.broadcast_to(np.asarray(tau_max, dtype=float), (n,))
    if not np.any(np.isfinite(tm)):
        return math.inf
    lin = plant.linearize(np.asarray(q_hold, dtype=float))
    M = np.linalg.inv(np.asarray(lin.B, dtype=float))
    tau0 = np.abs(np.asarray(lin.tau0, dtype=float)).ravel()
    ask = np.abs(M) @ np.abs(np.broadcast_to(np.asarray(step, dtype=float), (n,)))
    left = tm - tau0
    if np.any(left <= 0.0):
        return 0.0
    with np.errstate(divide="ignore"):
        w = np.where(ask > 0, np.sqrt(left / ask), math.inf)
    return float(np.min(w))


def _summary(v: NonlinearValidation) -> str:
    if v.validated:
        return (
            f"validated: max|e|/|e(0)| = {max(v.swing):.3g}, overshoot {max(v.overshoot):.1%}, at the limit "
            f"{max(v.saturated_fraction):.0%} of the run"
            + ("" if v.noise_std is None else f", off the limit with {max(v.noise_std):.3g} of noise")
        )
    return "; ".join(v.failures)


def propose_validated(
    plant,
    Ts: float,
    *,
    points,
    tau_max,
    step=None,
    q_hold=None,
    gain_margin: float = 2.0,
    noise_limit: float | None = None,
    max_runs: int = 10,
    max_periods: int = 4_000_000,
    noise_std=None,
    noise_source: str = "",
) -> ValidatedProposal:
    """The fastest MP-ADRC design at ``Ts`` that passes :func:`validate_nonlinear` (module docstring).

    Parameters
    ----------
    plant : plant of the plant protocol
    Ts : float
        Sample period, s.
    points : array (m, n)
        The working points the sampled loop is certified over (e.g.
        :func:`~mpadrc.linear.proposal.working_points`); the first is the nominal one.
    tau_max : float or sequence of float
        Actuator limit per axis.
    step, q_hold : optional
        The nonlinear check's step and hold point (default :func:`default_step` of the points' box).
    gain_margin, noise_limit
        As :func:`~mpadrc.linear.proposal.propose_at_rate`.
    max_runs : int
        Nonlinear runs at most, the linear rule's included.
    max_periods : int
        A candidate whose run (ten time constants of its decay plus the saturated move) needs more periods
        is not tried.
    noise_std : float or sequence of float, optional
        The plant's sensor noise level, judged by :func:`validate_nonlinear` (None: "no noise level given").
    noise_source : str
        Where that level comes from (for the report).

    Raises
    ------
    InputError
        When the linear rule has no stable candidate at ``Ts`` (as :func:`propose_at_rate`).
    """
    Q = np.atleast_2d(np.asarray(points, dtype=float))
    if Q.shape[1] != plant.n:
        raise InputError(f"points must be rows of {plant.n} coordinates, got shape {Q.shape}")
    hold0, step0 = default_step(Q.min(axis=0), Q.max(axis=0))
    hold = hold0 if q_hold is None else np.asarray(q_hold, dtype=float)
    step = step0 if step is None else np.broadcast_to(np.asarray(step, dtype=float), (plant.n,)).copy()
    if noise_limit is not None:
        noise_limit = positive(noise_limit, "noise_limit")
    if int(max_runs) < 1:
        raise InputError(f"max_runs must be >= 1, got {max_runs!r}")
    pl = plant_points(plant, Q)
    wa = authority_bandwidth(plant, hold, step, tau_max)
    # the wider omega0 grid (halvings of the linear rule's smallest omega0 Ts, down to omega0 = 10 omega_a)
    cs = list(_C_GRID)
    c = _C_GRID[-1] / 2.0
    while math.isfinite(wa) and c >= 10.0 * wa * Ts and len(cs) < len(_C_GRID) + 12:
        cs.append(c)
        c /= 2.0
    # the linear rule is propose_at_rate's: the same scan of its grid, the same selection
    ctx = _rate_scan(pl, Ts, gain_margin, LAMBDA_TS_MAX, 0, _C_GRID, _P_RATIOS, 7, "diagonal")
    rows, _, _, d_diag, _, gm, lts = ctx
    linear = _select(rows, *ctx[1:], noise_limit)
    attempts: list[Attempt] = []

    def scan(grid, structure):
        try:
            return _rate_scan(pl, Ts, gain_margin, LAMBDA_TS_MAX, 0, tuple(grid), _P_RATIOS, 7, structure)[0]
        except InputError:  # no candidate on this part of the grid
            return []

    def run(pr: RateProposal) -> NonlinearValidation:
        v = validate_nonlinear(
            plant,
            pr.controller(),
            Ts,
            q_hold=hold,
            step=step,
            tau_max=tau_max,
            decay_rate=pr.decay_rate,
            max_periods=max_periods,
            noise_std=noise_std,
            noise_source=noise_source,
        )
        attempts.append(
            Attempt(
                p=pr.p,
                omega0=pr.omega0,
                k=pr.k,
                structure=pr.structure,
                decay_rate=pr.decay_rate,
                validated=v.validated,
                summary=_summary(v),
            )
        )
        return v

    v_lin = run(linear)
    if v_lin.validated:
        return ValidatedProposal(
            proposal=linear,
            validation=v_lin,
            linear=linear,
            authority_bandwidth=wa,
            attempts=tuple(attempts),
            n_pool=1,
            reason="the linear rule's proposal validates in the nonlinear loop",
        )
    if wa == 0.0:
        return ValidatedProposal(
            proposal=None,
            validation=v_lin,
            linear=linear,
            authority_bandwidth=wa,
            attempts=tuple(attempts),
            n_pool=0,
            reason=(
                f"no valid MP-ADRC design at Ts = {Ts:g} s: the actuator limit is below the holding "
                f"torque at q_hold on some axis (authority bandwidth 0), so no design can hold the "
                f"plant there; the linear rule's design: {attempts[0].summary}"
            ),
        )
    # the pool: both structures of beta0 (the decoupled one only where B couples the axes: a Gershgorin row
    # sum of the nominal B's off-diagonal above COUPLING of its diagonal)
    pool = [(r[0], "diagonal", r, d_diag) for r in rows + scan(cs[len(_C_GRID) :], "diagonal") if r[7]]
    B0 = pl[0].B
    off = np.abs(B0 - np.diag(np.diag(B0))).sum(axis=1) / np.abs(np.diag(B0))
    if np.max(off) > COUPLING:
        d_dec = np.linalg.inv(B0)
        pool += [(r[0], "decoupled", r, d_dec) for r in scan(cs, "decoupled") if r[7]]
    pool.sort(key=lambda x: -x[0])
    t_sat = _saturated_time(plant, hold, step, tau_max)
    runnable = [x for x in pool if 10.0 / x[0] + t_sat <= max_periods * Ts]
    n_pool = len(runnable)
    cache: dict[int, tuple[RateProposal, NonlinearValidation] | None] = {}

    def probe(i: int):
        if i in cache:
            return cache[i]
        decay, st, r, d = runnable[i]
        n = plant.n
        ng = sampled_noise_gain(pl[0], mp_adrc(r[1], r[2], r[3] * d, n=n), Ts=Ts)
        if noise_limit is not None and ng > noise_limit:
            cache[i] = None
            return None
        pr = _rate_proposal(
            r, d, Ts, gm, lts, ng, noise_limit, len(pl), len(pool), len(pool), "validated search", points=pl
        )
        if (pr.p, pr.omega0, pr.k, pr.structure) == (linear.p, linear.omega0, linear.k, linear.structure):
            cache[i] = (pr, v_lin)
        else:
            cache[i] = (pr, run(pr))
        return cache[i]

    def ok(i):
        res = probe(i)
        return res is not None and res[1].validated

    best = None
    if runnable:
        start = next((i for i, x in enumerate(runnable) if x[0] <= AUTHORITY_START * wa), len(runnable) - 1)
        i, fail = start, None
        while len(attempts) < max_runs:  # descent
            if ok(i):
                best = i
                break
            fail = i
            target = runnable[i][0] / DESCENT
            nxt = next((j for j in range(i + 1, len(runnable)) if runnable[j][0] <= target), None)
            if nxt is None:
                nxt = len(runnable) - 1 if i < len(runnable) - 1 else None
            if nxt is None:
                break
            i = nxt
        if best is not None:  # bisection back up: lo fails (or is above the top), best validates
            lo = -1 if fail is None else fail
            while best - lo > 1 and len(attempts) < max_runs:
                mid = (lo + best) // 2
                if ok(mid):
                    best = mid
                else:
                    lo = mid
    fails = "; ".join(
        f"p = {a.p:.3g}, omega0 = {a.omega0:.3g}, k = {a.k:.3g} ({a.structure}, decay "
        f"{a.decay_rate:.3g} rad/s): {a.summary}"
        for a in attempts
        if not a.validated
    )
    if best is None:
        why = (
            f"no valid MP-ADRC design at Ts = {Ts:g} s: {len(attempts)} candidate(s) of {n_pool} runnable "
            f"were run from rest with the actuator limit and none validated ({fails}); the authority "
            f"bandwidth is omega_a = {wa:.3g} rad/s"
        )
        return ValidatedProposal(
            proposal=None,
            validation=v_lin,
            linear=linear,
            authority_bandwidth=wa,
            attempts=tuple(attempts),
            n_pool=n_pool,
            reason=why,
        )
    found = cache[best]
    assert found is not None  # best is only ever an index where ok() held, i.e. probe() ran a validation
    pr, v = found
    reason = (
        f"the linear rule's fastest design fails from rest with the actuator limit ({attempts[0].summary}); "
        f"the fastest validated of {len(attempts)} run(s) over {n_pool} stable candidates "
        f"(both beta0 structures, omega0 Ts down to {min(cs):.3g}; authority bandwidth omega_a = "
        f"{wa:.3g} rad/s) is p = {pr.p:.4g}, omega0 = {pr.omega0:.4g} rad/s, k = {pr.k:.4g} rad/s "
        f"({pr.structure} beta0), slowest decay {pr.decay_rate:.4g} rad/s"
    )
    pr = _with_reason(pr, reason)
    return ValidatedProposal(
        proposal=pr,
        validation=v,
        linear=linear,
        authority_bandwidth=wa,
        attempts=tuple(attempts),
        n_pool=n_pool,
        reason=reason,
    )


def _with_reason(pr: RateProposal, reason: str) -> RateProposal:
    from dataclasses import replace

    return replace(pr, reason=reason)
