"""A nonlinear plant against the linear predictions: sinusoid amplitudes, step decay, stable vs unstable.

``plant`` is any plant of the plant protocol (:mod:`mpadrc.plants.protocol`): its
``linearize(q0)`` (``tau=None``: the holding torque) gives ``B, A1, A0`` at the
hold point and ``n`` and the axis names come from it.  The plant is used as
given (a plant with aerodynamics keeps them; a study that wants them off passes
a plant without them) and every set-up value is a parameter, with no default:
the hold point ``q0``, the gains, the sample time, the amplitudes, the
frequencies and the time windows (an n-vector where a vector is asked for; a
scalar broadcasts).  The sinusoid and step runs take an optional actuator
limit (``actuator``, none by default); the stability runs never have one (see
:func:`validate_stability`).

The set-up the functions implement (stated):

* no noise, no wind beyond what the plant itself has;
* held about a fixed attitude ``q0`` by the controller's own integral action
  (MP-ADRC's ``1/s`` in ``U = -H beta0 (s+p)^2/s E``, Eq. 53): the reference is
  ``q0`` plus small sinusoids, the plant starts at rest at ``q0`` and the
  gravity torque is picked up by the integrator during a settling time
  that the fit excludes;
* a stable MP-ADRC tuning ``beta0_i = k / B_ii(q0)`` with a per-axis loop
  gain ``k`` (rad/s), filter pole ``p`` and ESO bandwidth ``omega0``;
* sampled at ``Ts`` and compared with the **sampled-data** linear prediction
  at the sampling instants
  (:func:`mpadrc.linear.frequency.sampled_frequency_response`), which is
  what the engine computes on a linear plant; the continuous prediction is
  reported beside it.

A study's own set-up (a plant with its aerodynamics switched off, a hold
point, gains, an actuator limit, its notes) lives in the study and calls these
functions with it.

Sinusoids: the frequencies are taken n at a time,
axis j driven at the j-th frequency of a group (one run per group, each run
identifying one column of the n x n maps per frequency).  The steady state is fitted by least
squares on ``1, cos/sin(w_j t), cos/sin(2 w_j t)`` for every frequency of the
run; the complex amplitudes of the tracking error ``q - q*`` and of the
applied torque at each drive frequency are compared with
``T(e^{j w Ts}) R_j`` column j: relative error of the complex vector
``||x_sim - x_lin|| / ||x_lin||`` and of every per-axis amplitude above 10 %
of the largest.

Step: a small initial offset from ``q0``; in a window after the faster
modes have died, the tracking error of all n axes is fitted by a
linear recurrence of order ``order`` shared by the axes (Prony's method,
least squares); its roots ``z`` give the dominant poles ``ln(z)/dt`` and the
decay rate is ``-max Re`` of them, compared with the slowest pole of the
exact loop (``-max Re``; sampled: ``-ln(rho)/Ts``).  (At a coupled attitude
the slowest pole is a lightly damped complex pair, so the slope of
``log |e|`` would be biased by the oscillation; it is reported as
``decay_envelope``.)

Stable vs unstable: the per-axis gain just above and just below the upper
edge of the sampled stability window in k at ``q0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from mpadrc import _validate as _v
from mpadrc.controllers import Actuator, mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear.frequency import loop_frequency_response, sampled_frequency_response
from mpadrc.linear.loop import as_linearization, closed_loop
from mpadrc.linear.sampled import sampled_loop
from mpadrc.linear.window import stability_window
from mpadrc.plants.protocol import Linearization, default_axis_names
from mpadrc.plants.units import plant_units
from mpadrc.sim.engine import simulate
from mpadrc.sim.references import ConstantReference, SinusoidReference

__all__ = [
    "SinusoidPoint",
    "SinusoidValidation",
    "validate_sinusoids",
    "StepValidation",
    "validate_step",
    "StabilityValidation",
    "validate_stability",
    "fit_sinusoids",
    "prony_poles",
]

#: Drive phases of the axes of a group (rad), axis j at entry j (cyclically).
_PHASES: tuple[float, ...] = (0.0, 0.7, 1.9, 2.6, 4.0, 5.1)


@dataclass(frozen=True, eq=False)
class _Setup:
    """The plant to simulate, its hold point and local model, and the per-axis gain direction ``1/B_ii(q0)``."""

    name: str
    plant: Any  # the plant to simulate (the plant protocol)
    q0: np.ndarray
    lin: Linearization  # the plant's own local model at q0 (Linearization by the plant protocol)
    P: Linearization
    d: np.ndarray
    axis_names: tuple[str, ...]

    @property
    def n(self) -> int:
        return self.q0.size


def _vector(name: str, v, n: int) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be a finite scalar or {n}-vector (one entry per axis), got {v!r}")
    return a


def _positive(name: str, v) -> float:
    return _v.real(v, name, positive=True)


def _actuator(actuator) -> Actuator | None:
    if actuator is not None and not isinstance(actuator, Actuator):
        raise InputError(f"actuator must be None or a mpadrc.controllers.Actuator, got {type(actuator).__name__}")
    return actuator


def _plant(plant, q0) -> _Setup:
    """The plant and its local model at ``q0``."""
    if not hasattr(plant, "linearize") or not hasattr(plant, "n"):
        raise InputError(
            f"plant must be a plant of the plant protocol (n, axis_names, linearize), got {type(plant).__name__}"
        )
    n = int(plant.n)
    q0 = _vector("q0", q0, n)
    lin = plant.linearize(q0)
    B = np.asarray(lin.B, dtype=float)
    if B.shape != (n, n) or np.any(np.diag(B) <= 0):
        raise InputError(f"plant: B(q0) must be n x n with a positive diagonal (B = M^-1), got diag {np.diag(B)}")
    names = tuple(getattr(plant, "axis_names", None) or default_axis_names(n))
    return _Setup(
        str(getattr(plant, "name", type(plant).__name__)),
        plant,
        q0,
        lin,
        as_linearization(lin),
        1.0 / np.diag(B),
        names,
    )


def _setup(plant, q0, k: float, p: float, omega0: float):
    s = _plant(plant, q0)
    return s, mp_adrc(p, omega0, k * s.d)


def fit_sinusoids(t: np.ndarray, x: np.ndarray, omegas) -> np.ndarray:
    """Least-squares complex amplitudes ``X_j`` with ``x(t) ~ c + sum Re(X_j e^{j w_j t}) + 2nd harmonics``.

    ``x`` is ``(N, m)``; returns ``(len(omegas), m)`` complex.
    """
    t = np.asarray(t, dtype=float)
    cols = [np.ones_like(t)]
    for w in omegas:
        cols += [np.cos(w * t), np.sin(w * t), np.cos(2 * w * t), np.sin(2 * w * t)]
    A = np.stack(cols, axis=1)
    coef, *_ = np.linalg.lstsq(A, np.asarray(x, dtype=float), rcond=None)
    out = []
    for j in range(len(omegas)):
        a, b = coef[1 + 4 * j], coef[2 + 4 * j]
        out.append(a - 1j * b)
    return np.array(out)


@dataclass(frozen=True, eq=False)
class SinusoidPoint:
    """One drive frequency: simulated and predicted complex amplitudes (per output axis)."""

    frequency_hz: float
    axis: int
    amplitude: float
    error_sim: np.ndarray
    error_lin: np.ndarray
    error_lin_continuous: np.ndarray
    torque_sim: np.ndarray
    torque_lin: np.ndarray
    torque_lin_continuous: np.ndarray

    @staticmethod
    def _rel(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.linalg.norm(a - b) / np.linalg.norm(b))

    @staticmethod
    def _rel_axes(a: np.ndarray, b: np.ndarray) -> float:
        big = np.abs(b) >= 0.1 * np.max(np.abs(b))
        return float(np.max(np.abs(np.abs(a[big]) - np.abs(b[big])) / np.abs(b[big])))

    @property
    def error_rel(self) -> float:
        """``||E_sim - E_lin|| / ||E_lin||`` (complex vector over the output axes)."""
        return self._rel(self.error_sim, self.error_lin)

    @property
    def torque_rel(self) -> float:
        return self._rel(self.torque_sim, self.torque_lin)

    @property
    def amplitude_rel(self) -> float:
        """Largest relative error of the per-axis amplitudes ``|E_i|``, ``|tau_i|`` (those above 10 % of the
        largest)."""
        return max(self._rel_axes(self.error_sim, self.error_lin), self._rel_axes(self.torque_sim, self.torque_lin))

    @property
    def continuous_rel(self) -> float:
        """The same complex-vector errors against the *continuous* prediction (the larger of E and tau)."""
        return max(
            self._rel(self.error_sim, self.error_lin_continuous), self._rel(self.torque_sim, self.torque_lin_continuous)
        )


@dataclass(frozen=True, eq=False)
class SinusoidValidation:
    """Sinusoid runs on the nonlinear plant against the sampled linear maps.

    ``plant`` is the plant's name; ``axis_names`` and ``axis_units`` are the plant's (``points[i].axis`` indexes
    them; ``axis_units`` empty: ``rad`` on each axis).
    """

    points: tuple[SinusoidPoint, ...]
    q0: np.ndarray
    beta0: np.ndarray
    p: float
    omega0: float
    Ts: float
    plant: str
    settle_s: float
    tolerance: float
    notes: str
    axis_names: tuple[str, ...] = ()
    axis_units: tuple[str, ...] = ()

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.array([pt.frequency_hz for pt in self.points])

    @property
    def max_rel_error(self) -> float:
        return max(max(pt.error_rel, pt.torque_rel, pt.amplitude_rel) for pt in self.points)

    @property
    def max_rel_error_continuous(self) -> float:
        return max(pt.continuous_rel for pt in self.points)

    @property
    def passed(self) -> bool:
        return self.max_rel_error <= self.tolerance


def validate_sinusoids(
    *,
    plant,
    q0,
    frequencies_hz,
    amplitude,
    k: float,
    p: float,
    omega0: float,
    Ts: float,
    settle_s: float,
    min_window_s: float,
    tolerance: float = 0.05,
    actuator: Actuator | None = None,
    notes: str | None = None,
) -> SinusoidValidation:
    """Drive small sinusoids about ``q0`` and compare the fitted amplitudes with the linear maps.

    Parameters
    ----------
    plant : Plant
        A plant of the plant protocol, simulated as given.
    q0 : array_like (n,)
        Hold point (rad or m, as the axes); the reference is ``q0`` plus the sinusoids.
    frequencies_hz : sequence of float
        Distinct drive frequencies (Hz), taken n at a time.
    amplitude : float or array_like (n,)
        Drive amplitude of each axis (a scalar for all).
    k : float
        Per-axis loop gain (rad/s): ``beta0 = k / diag(B(q0))``.
    p, omega0 : float
        MP-ADRC filter pole and ESO bandwidth (rad/s).
    Ts : float
        Sample time (s).
    settle_s : float
        Settling time excluded from the fit (s).
    min_window_s : float
        Shortest fit window (s); at least two periods of the slowest frequency of a run.
    tolerance : float
        Largest relative error that passes.
    actuator : Actuator or None
        The actuator limit of the runs (:class:`mpadrc.controllers.Actuator`); None: none.  A limit that is
        reached makes the runs nonlinear in a way the linear maps do not predict.
    notes : str or None
        The result's ``notes`` (what was simulated); None: the plant as given, no noise, and the limit.
    """
    act = _actuator(actuator)
    k, p, omega0, Ts = _positive("k", k), _positive("p", p), _positive("omega0", omega0), _positive("Ts", Ts)
    settle_s, min_window_s = _positive("settle_s", settle_s), _positive("min_window_s", min_window_s)
    freqs = [float(f) for f in frequencies_hz]
    if len(freqs) < 1 or any(not math.isfinite(f) or f <= 0 for f in freqs):
        raise InputError("frequencies_hz must be positive finite numbers")
    if len(set(freqs)) != len(freqs):
        raise InputError("frequencies_hz must be distinct")
    s, ctrl = _setup(plant, q0, k, p, omega0)
    n, q0 = s.n, s.q0
    for g in range(0, len(freqs), n):  # the fit's 2nd-harmonic columns must not repeat a drive frequency of a run
        group = freqs[g : g + n]
        clash = [(f, h) for f in group for h in group if math.isclose(f, 2.0 * h, rel_tol=1e-9)]
        if clash:
            raise InputError(
                f"frequencies_hz: {clash[0][0]:g} Hz is the second harmonic of {clash[0][1]:g} Hz in "
                f"the same run (frequencies are taken {n} at a time); reorder or change them"
            )
    amp = _vector("amplitude", amplitude, n)
    if np.any(amp <= 0):
        raise InputError(f"amplitude must be > 0, got {amplitude!r}")
    om = 2 * np.pi * np.array(freqs)
    sfr = sampled_frequency_response(s.P, ctrl, Ts=Ts, omega=om)
    cfr = loop_frequency_response(s.P, ctrl, omega=om)
    pts = []
    phases = tuple(_PHASES[j % len(_PHASES)] for j in range(n))
    for g in range(0, len(freqs), n):
        group = freqs[g : g + n]
        m = len(group)
        fz = list(group) + [0.0] * (n - m)
        drive = [float(amp[j]) if j < m else 0.0 for j in range(n)]
        ref = SinusoidReference(tuple(drive), tuple(fz), phases, tuple(q0))
        window = max(min_window_s, 2.0 / min(group))
        duration = settle_s + window
        rec = max(1, int(round(1e-5 / Ts)))
        res = simulate(
            s.plant,
            ctrl,
            ref,
            Ts=Ts,
            duration=duration,
            q0=q0,
            record_every=rec,
            actuator=act,
            transient_s=min(settle_s, duration / 2),
        )
        if res.metrics.diverged:
            raise RuntimeError(f"the stable tuning diverged in simulation ({res.metrics.divergence_reason})")
        sel = res.t >= settle_s
        t = res.t[sel]
        e = (res.q - res.q_ref)[sel]
        tau = res.tau[sel]
        ws = [2 * np.pi * f for f in group]
        E = fit_sinusoids(t, e, ws)
        U = fit_sinusoids(t, tau, ws)
        for j, f in enumerate(group):
            i = freqs.index(f)
            Rj = drive[j] * np.exp(1j * (phases[j] - np.pi / 2))
            pts.append(
                SinusoidPoint(
                    frequency_hz=f,
                    axis=j,
                    amplitude=drive[j],
                    error_sim=E[j],
                    error_lin=sfr["error_from_reference"].response[i][:, j] * Rj,
                    error_lin_continuous=cfr["error_from_reference"].response[i][:, j] * Rj,
                    torque_sim=U[j],
                    torque_lin=sfr["torque_from_reference"].response[i][:, j] * Rj,
                    torque_lin_continuous=cfr["torque_from_reference"].response[i][:, j] * Rj,
                )
            )
    pts.sort(key=lambda x: x.frequency_hz)
    if notes is None:
        limit = "no actuator limit" if act is None else f"the actuator {act}"
        notes = (
            f"the plant as given, no noise, {limit}; gravity held by MP-ADRC's integral action; "
            "prediction: sampled-data loop at the sampling instants"
        )
    return SinusoidValidation(
        points=tuple(pts),
        q0=q0,
        beta0=k * s.d,
        p=p,
        omega0=omega0,
        Ts=Ts,
        plant=s.name,
        settle_s=settle_s,
        tolerance=tolerance,
        notes=notes,
        axis_names=s.axis_names,
        axis_units=plant_units(s.plant, s.n),
    )


def prony_poles(t: np.ndarray, x: np.ndarray, t0: float, t1: float, *, order: int = 4, dt: float = 1e-3) -> np.ndarray:
    """Dominant poles of ``x(t)`` (``(N, m)``) on ``[t0, t1]`` by Prony's method of ``order``, resampled at ``dt``.

    Fits ``x[k] = sum_i a_i x[k - i]`` (coefficients shared by the m
    channels) by least squares and returns ``ln(roots)/dt``.
    """
    tt = np.arange(t0, t1, dt)
    X = np.stack([np.interp(tt, t, x[:, j]) for j in range(x.shape[1])], axis=1)
    r = int(order)
    rows, rhs = [], []
    for j in range(X.shape[1]):
        col = X[:, j]
        H = np.stack([col[r - i - 1 : col.size - i - 1] for i in range(r)], axis=1)
        rows.append(H)
        rhs.append(col[r:])
    a, *_ = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)
    z = np.roots(np.concatenate([[1.0], -a]))
    z = z[np.abs(z) > 0]
    return np.log(z.astype(complex)) / dt


@dataclass(frozen=True, eq=False)
class StepValidation:
    """A small step about ``q0``: fitted decay rate against the slowest exact pole."""

    t: np.ndarray
    error_norm: np.ndarray
    fit_window: tuple[float, float]
    decay_sim: float
    decay_envelope: float
    poles_fitted: np.ndarray
    decay_continuous: float
    decay_sampled: float
    slowest_pole: complex
    tolerance: float

    @property
    def rel_error(self) -> float:
        return abs(self.decay_sim - self.decay_continuous) / self.decay_continuous

    @property
    def passed(self) -> bool:
        return self.rel_error <= self.tolerance


def validate_step(
    *,
    plant,
    q0,
    step,
    k: float,
    p: float,
    omega0: float,
    Ts: float,
    fit_window: tuple[float, float],
    order: int = 4,
    dt_fit: float = 1e-3,
    tolerance: float = 0.10,
    actuator: Actuator | None = None,
) -> StepValidation:
    """Start at ``q0 + step`` with the reference at ``q0``; fit the decay of the tracking error.

    Parameters
    ----------
    plant : Plant
        A plant of the plant protocol, simulated as given.
    q0 : array_like (n,)
        Hold point.
    step : float or array_like (n,)
        Initial offset from ``q0``.
    k, p, omega0 : float
        Per-axis loop gain (``beta0 = k / diag(B(q0))``), filter pole, ESO bandwidth (rad/s).
    Ts : float
        Sample time (s).
    fit_window : (float, float)
        ``(start, end)`` of Prony's fit (s), after the faster modes have died.
    order : int
        Order of the shared linear recurrence.
    dt_fit : float
        Resampling step of the fit (s).
    tolerance : float
        Largest relative error of the decay rate that passes.
    actuator : Actuator or None
        The actuator limit of the run (:class:`mpadrc.controllers.Actuator`); None: none.
    """
    act = _actuator(actuator)
    k, p, omega0, Ts = _positive("k", k), _positive("p", p), _positive("omega0", omega0), _positive("Ts", Ts)
    s, ctrl = _setup(plant, q0, k, p, omega0)
    q0 = s.q0
    step = _vector("step", step, s.n)
    if np.ndim(fit_window) != 1 or len(fit_window) != 2:
        raise InputError(f"fit_window must be (start, end), got {fit_window!r}")
    t0, t1 = (float(x) for x in fit_window)
    if not 0 < t0 < t1:
        raise InputError(f"fit_window must be 0 < start < end, got {fit_window!r}")
    loop = closed_loop(s.P, ctrl)
    ev = loop.poles
    slow = ev[int(np.argmax(ev.real))]
    sl = sampled_loop(s.P, ctrl, Ts=Ts)
    rec = max(1, int(round(1e-5 / Ts)))
    res = simulate(
        s.plant,
        ctrl,
        ConstantReference(tuple(q0)),
        Ts=Ts,
        duration=t1 * 1.02,
        actuator=act,
        q0=q0 + step,
        record_every=rec,
        transient_s=0.0,
    )
    err = res.q - res.q_ref
    e = np.max(np.abs(err), axis=1)
    sel = (res.t >= t0) & (res.t <= t1) & (e > 0)
    slope = np.polyfit(res.t[sel], np.log(e[sel]), 1)[0]
    lam = prony_poles(res.t, err, t0, t1, order=order, dt=dt_fit)
    return StepValidation(
        t=res.t,
        error_norm=e,
        fit_window=(t0, t1),
        decay_sim=float(-np.max(lam.real)),
        decay_envelope=float(-slope),
        poles_fitted=lam,
        decay_continuous=float(-slow.real),
        decay_sampled=float(-math.log(sl.spectral_radius) / Ts),
        slowest_pole=complex(slow),
        tolerance=tolerance,
    )


@dataclass(frozen=True, eq=False)
class StabilityValidation:
    """Two gains either side of the upper window edge: predicted and simulated (in)stability."""

    k_edge: float
    k_stable: float
    k_unstable: float
    predicted_stable: tuple[bool, bool]
    spectral_radius: tuple[float, float]
    diverged: tuple[bool, bool]
    growth: tuple[float, float]
    t: tuple[np.ndarray, np.ndarray]
    error_norm: tuple[np.ndarray, np.ndarray]

    @property
    def passed(self) -> bool:
        return (self.predicted_stable == (True, False)) and (self.diverged == (False, True))


#: The most periods a run of :func:`validate_stability` takes (a loop that grows more slowly is not judged by a
#: longer run: the run's growth is reported, and ``diverged`` is then False).
STABILITY_MAX_PERIODS = 2_000_000


def validate_stability(
    *,
    plant,
    q0,
    p: float,
    omega0: float,
    Ts: float,
    step,
    factor: float = 1.15,
    duration: float | None = None,
) -> StabilityValidation:
    """Per-axis gains ``k_edge / factor`` and ``k_edge * factor`` around the sampled window's upper edge at q0.

    "Diverged" means the engine stopped on its divergence bounds, or the
    last tenth of the run has ``max |e|`` above 100 times the initial offset.
    The runs have no actuator limit: this validates the *linear* prediction,
    and with a limit the linearly unstable loop settles, under the
    back-calculation anti-windup, into a bounded saturated limit cycle
    (about 30 times the initial offset) instead of diverging.

    Parameters
    ----------
    plant : Plant
        A plant of the plant protocol, simulated as given.
    q0 : array_like (n,)
        Hold point.
    p, omega0 : float
        MP-ADRC filter pole and ESO bandwidth (rad/s).
    Ts : float
        Sample time (s).
    step : float or array_like (n,)
        Initial offset from ``q0``.
    factor : float
        The two gains are ``k_edge / factor`` and ``k_edge * factor`` (> 1).
    duration : float, optional
        Run length (s); default ``30`` time constants of the spectral radius, at least 0.01 s, at most the time
        the outside gain's loop needs to grow by 10^4 (at least 0.2 s; at most :data:`STABILITY_MAX_PERIODS`
        periods), so that a slow plant's unstable side has the time to diverge.
    """
    p, omega0, Ts = _positive("p", p), _positive("omega0", omega0), _positive("Ts", Ts)
    if not (math.isfinite(factor) and factor > 1):
        raise InputError(f"factor must be > 1, got {factor!r}")
    s = _plant(plant, q0)
    q0, lin, P = s.q0, s.lin, s.P
    step = _vector("step", step, s.n)
    win = stability_window(
        lin.B, p, omega0, A1=lin.A1, A0=lin.A0, direction="per-axis", Ts=Ts, scan=(1.0, 1e6), n_grid=121
    )
    if not win.intervals_sampled:
        raise InputError("no stable per-axis gain at this q0 / Ts")
    k_edge = max(hi for _, hi in win.intervals_sampled)
    ks = (k_edge / factor, k_edge * factor)
    d = win.direction
    s0 = float(np.max(np.abs(step)))
    preds, rads, divs, grows, ts, es = [], [], [], [], [], []
    ctrls = [mp_adrc(p, omega0, kk * d) for kk in ks]
    loops = [sampled_loop(P, c, Ts=Ts) for c in ctrls]
    # long enough for the outside gain's growth (rate ln(rho)/Ts) to pass 10^4, 100 times the divergence
    # threshold below: at least 0.2 s, at most STABILITY_MAX_PERIODS periods
    grow_rate = max(math.log(max(loops[1].spectral_radius, 1.0 + 1e-12)) / Ts, 1e-300)
    cap = min(max(0.2, math.log(1e4) / grow_rate), STABILITY_MAX_PERIODS * Ts)
    for ctrl, sl in zip(ctrls, loops, strict=True):
        rads.append(sl.spectral_radius)
        preds.append(sl.stable)
        rate = abs(math.log(sl.spectral_radius)) / Ts
        dur = duration if duration is not None else min(cap, max(0.01, 30.0 / max(rate, 1.0)))
        # No actuator limit: the linear stability edge itself is checked (with a limit and the
        # back-calculation rule the unstable side settles into a bounded limit cycle).
        res = simulate(
            s.plant,
            ctrl,
            ConstantReference(tuple(q0)),
            Ts=Ts,
            duration=dur,
            actuator=None,
            q0=q0 + step,
            transient_s=0.0,
            record_every=max(1, int(round(1e-6 / Ts))),
        )
        e = np.max(np.abs(res.q - res.q_ref), axis=1)
        tail = e[int(0.9 * e.size) :]
        grow = float(np.max(tail) / s0) if tail.size else math.inf
        divs.append(bool(res.metrics.diverged or not np.all(np.isfinite(tail)) or grow > 100.0))
        grows.append(grow)
        ts.append(res.t)
        es.append(e)
    return StabilityValidation(
        k_edge=float(k_edge),
        k_stable=float(ks[0]),
        k_unstable=float(ks[1]),
        predicted_stable=(bool(preds[0]), bool(preds[1])),
        spectral_radius=(rads[0], rads[1]),
        diverged=(divs[0], divs[1]),
        growth=(grows[0], grows[1]),
        t=(ts[0], ts[1]),
        error_norm=(es[0], es[1]),
    )
