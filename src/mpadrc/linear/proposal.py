"""A tuning helper for MP-ADRC: propose a diagonal beta0, p and omega0, and say why.

Criterion (stated, and returned with the result): **maximise the decay rate
of the slowest closed-loop pole**, ``sigma = -max Re(poles)`` of the exact
continuous loop over every given operating point, subject to

1. *gain margin*: the exact loop is stable at every operating point for
   every simultaneous actuator gain ``g`` in ``[1/gm, gm]`` (checked at
   ``g = 1/gm, 1, gm``; with per-axis loops each in its own
   window this is the range that matters, and the window scan of
   :mod:`mpadrc.linear.tuning` is exact in g);
2. *sampling*: the sampled-data loop at ``Ts`` (ZOH controller, exact plant
   discretization, :mod:`mpadrc.linear.sampled`) is stable at every point
   for the same gains;
3. *noise* (optional): the peak singular value of the torque-from-noise map
   (:func:`mpadrc.linear.frequency.loop_frequency_response`) at the nominal
   point does not exceed ``noise_limit`` (N m per rad of sensor noise).

Search space: ``beta0 = k diag(1/B_ii)`` of the nominal point (the same
per-axis loop gain ``k = B_ii beta0_i``, rad/s, on every axis, which
compensates the 25x lighter gamma axis), ``(p, omega0)`` on log grids, and
for each pair ``k`` on a log grid inside the SISO window
``(k_- gm, k_+ / gm)`` of :func:`mpadrc.linear.tuning.siso_window` (outside
it the decoupled loop already violates constraint 1).  All MP-ADRC poles
include the two filter modes at ``-p`` per axis (hidden in Eq. 53 but
modes of the realization), so ``sigma <= p``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mpadrc.controllers import mp_adrc
from mpadrc.controllers.realization import LAMBDA_TS_MAX
from mpadrc.errors import InputError
from mpadrc.linear._checks import frozen, positive
from mpadrc.linear.batch import closed_loop_batch
from mpadrc.linear.decision import Decision, all_of
from mpadrc.linear.frequency import loop_frequency_response
from mpadrc.linear.plant import as_linearization
from mpadrc.linear.sampled import _discrete_matrix
from mpadrc.linear.tuning import siso_window
from mpadrc.plants.protocol import Linearization
from mpadrc.plants.units import MIXED_GAIN_UNIT

__all__ = [
    "CRITERION",
    "LAMBDA_TS_MAX",
    "RATE_CRITERION",
    "RateProposal",
    "TuningCandidate",
    "TuningProposal",
    "box_points",
    "plant_points",
    "propose_at_rate",
    "propose_front",
    "propose_tuning",
    "sampled_noise_gain",
    "working_points",
]

CRITERION = (
    "maximise sigma = -max Re(pole) of the exact loop over all operating points, subject to stability "
    "at the actuator gains 1/gm, 1 and gm (continuous and sampled at Ts; floating point, the gains between them "
    "not checked) and, if given, the peak "
    "torque-from-noise gain <= noise_limit"
)


@dataclass(frozen=True)
class TuningCandidate:
    """One evaluated (p, omega0, k) with its figures."""

    p: float
    omega0: float
    k: float
    decay_rate: float
    stable_gain_range: bool
    sampled_stable: bool
    sampled_radius: float
    noise_peak: float | None


@dataclass(frozen=True, eq=False)
class TuningProposal:
    """The proposed tuning and why.

    Attributes
    ----------
    beta0 : ndarray (n,)
        Diagonal of beta0.
    p, omega0, k : float
        Filter pole, ESO bandwidth (rad/s) and per-axis loop gain ``B_ii beta0_i``.
    decay_rate : float
        ``-max Re`` over the points at nominal gain (rad/s).
    sampled_radius : float
        Largest spectral radius of the sampled loop over points and gains.
    noise_peak : float or None
        Peak torque-from-noise singular value at the nominal point, N m/rad.
    reason : str
        What the criterion chose and which constraint binds.
    candidates : tuple of TuningCandidate
        Everything evaluated.
    """

    beta0: np.ndarray
    p: float
    omega0: float
    k: float
    decay_rate: float
    sampled_radius: float
    noise_peak: float | None
    gain_margin: float
    Ts: float
    noise_limit: float | None
    n_points: int
    criterion: str
    reason: str
    candidates: tuple[TuningCandidate, ...]

    def as_dict(self) -> dict:
        """The proposal as plain JSON values, its candidates counted (not listed)."""
        return {
            "beta0": [float(x) for x in self.beta0],
            "p": self.p,
            "omega0": self.omega0,
            "k": self.k,
            "decay_rate": self.decay_rate,
            "sampled_radius": self.sampled_radius,
            "noise_peak": self.noise_peak,
            "gain_margin": self.gain_margin,
            "Ts": self.Ts,
            "noise_limit": self.noise_limit,
            "n_points": self.n_points,
            "criterion": self.criterion,
            "reason": self.reason,
            "n_candidates": len(self.candidates),
            "n_feasible": sum(c.stable_gain_range and c.sampled_stable for c in self.candidates),
        }


def _k_grid(p: float, w0: float, gm: float, n_k: int):
    """``n_k`` loop gains on a log grid inside the SISO window shrunk by ``gm`` (None when it is empty)."""
    klo, khi = siso_window(p, w0)
    if not (math.isfinite(klo) and math.isfinite(khi)):
        return None
    a, b = klo * gm * 1.001, khi / (gm * 1.001)
    return np.geomspace(a, b, int(n_k)) if b > a else None


def _sampled_radii(pl, p: float, w0: float, d: np.ndarray, fac: np.ndarray, Ts: float) -> np.ndarray:
    """Spectral radii (len(fac), len(pl)) of the sampled loops at ``beta0 = f diag(d)``: affine in f
    (:mod:`mpadrc.linear.tuning`), one batched eigenvalue call per point."""
    n = d.shape[0]
    ctrl0, ctrl1 = mp_adrc(p, w0, 0.0 * d, n=n), mp_adrc(p, w0, d, n=n)
    rad = np.zeros((fac.size, len(pl)))
    for j, P in enumerate(pl):
        M0 = _discrete_matrix(P, ctrl0, Ts)
        M1 = _discrete_matrix(P, ctrl1, Ts) - M0
        rad[:, j] = np.max(np.abs(np.linalg.eigvals(M0[None] + fac[:, None, None] * M1[None])), axis=1)
    return rad


def _one_plant(x) -> bool:
    return isinstance(x, Linearization) or callable(getattr(x, "linearize", None))


def _as_plants(plant) -> tuple[Linearization, ...]:
    """One plant (:func:`mpadrc.linear.as_linearization`) or a non-empty sequence of Plants/Linearizations."""
    if isinstance(plant, Sequence) and not isinstance(plant, str) and all(_one_plant(x) for x in plant):
        if not plant:
            raise InputError("plant must be a plant, a Linearization, a B matrix or a non-empty sequence of them")
        return tuple(as_linearization(x) for x in plant)
    return (as_linearization(plant),)


def propose_tuning(
    plant,
    *,
    Ts: float,
    gain_margin: float = 2.0,
    noise_limit: float | None = None,
    p_values=None,
    omega0_values=None,
    n_k: int = 7,
    nominal: int = 0,
    omega_noise=None,
    units: tuple[str, str] | None = None,
) -> TuningProposal:
    """Search ``(p, omega0, k)`` for the tuning that maximises the slowest pole's decay (see module docstring).

    Parameters
    ----------
    plant : plant, Linearization, B, or a sequence of plants/Linearizations
        Operating points (e.g. :func:`mpadrc.linear.linearize_points` over an envelope or along
        a reference trajectory); the point ``nominal`` sets ``diag(1/B_ii)``.
        One plant as in :func:`mpadrc.linear.as_linearization`.
    Ts : float
        Controller sample period, s.
    gain_margin : float
        Required simultaneous gain margin ``gm > 1`` (2 = 6 dB).
    noise_limit : float, optional
        Limit on the peak effort-from-noise gain (N m/rad on angle axes, N/m on metre axes).
    units : (str, str), optional
        The plant's position and effort units (``("rad", "N m")``; a plant that mixes them: ``"rad / m"``,
        :func:`mpadrc.plants.units.units_text`, said to be in the axes' own units), which the criterion's text
        gives the noise peak in; without them it is said per unit of sensor noise.
    p_values, omega0_values : array, optional
        Search grids (defaults: p in 10..640 rad/s with ``p Ts <= LAMBDA_TS_MAX``, omega0 from 1e3 (or
        ``0.01/Ts`` when ``0.3/Ts`` is below 1e3) to ``0.3/Ts`` rad/s, log spaced: every default candidate is
        inside the sampling rule the engine warns about, :class:`~mpadrc.controllers.SampledESOWarning`).
    n_k : int
        Loop gains per (p, omega0).
    nominal : int
        Index of the operating point that sets ``diag(1/B_ii)``.
    omega_noise : array, optional
        Frequencies (rad/s) on which the torque-from-noise peak is taken (default a grid up to the
        Nyquist frequency ``pi / Ts``).
    """
    pl = _as_plants(plant)
    Ts = positive(Ts, "Ts")
    gm = positive(gain_margin, "gain_margin")
    if gm < 1.0:
        raise InputError(f"gain_margin must be >= 1, got {gain_margin!r}")
    if noise_limit is not None:
        noise_limit = positive(noise_limit, "noise_limit")
    if not 0 <= int(nominal) < len(pl):
        raise InputError(f"nominal must index plants (0..{len(pl) - 1}), got {nominal!r}")
    n = pl[0].n
    if any(P.n != n for P in pl):
        raise InputError("every plant must have the same size")
    Bn = pl[int(nominal)].B
    dB = np.diag(Bn)
    if np.any(dB == 0.0):
        raise InputError("the nominal B needs a nonzero diagonal (beta0_i = k / B_ii)")
    d = 1.0 / dB
    if p_values is None:  # the default grid within the sampling rule (p is a controller mode: p Ts <= 0.5)
        ps = np.geomspace(10.0, 640.0, 7)
        ps = ps[ps * Ts <= LAMBDA_TS_MAX] if np.any(ps * Ts <= LAMBDA_TS_MAX) else np.array([LAMBDA_TS_MAX / Ts])
    else:
        ps = np.asarray(p_values, dtype=float).ravel()
    w_hi = 0.3 / Ts  # the ESO's poles at -omega0: omega0 Ts <= 0.3, inside the sampling rule
    ws = (
        np.geomspace(1e3 if w_hi > 1e3 else w_hi / 30.0, w_hi, 6)
        if omega0_values is None
        else np.asarray(omega0_values, dtype=float).ravel()
    )
    for name, arr in (("p_values", ps), ("omega0_values", ws)):
        if arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
            raise InputError(f"{name} must be a non-empty list of finite numbers > 0")
    Bs = np.stack([P.B for P in pl])
    A1s = np.stack([P.A1 for P in pl])
    A0s = np.stack([P.A0 for P in pl])
    gains = np.array([1.0 / gm, 1.0, gm]) if gm > 1.0 else np.array([1.0])
    om = np.geomspace(1.0, 0.9 * math.pi / Ts, 300) if omega_noise is None else omega_noise
    cands: list[TuningCandidate] = []
    for p in ps:
        for w0 in ws:
            ks = _k_grid(p, w0, gm, n_k)
            if ks is None:
                continue
            ctrl = mp_adrc(p, w0, d, n=n)
            # continuous: stack over (k, gain, point)
            fac = (ks[:, None] * gains[None, :]).ravel()
            stack = (fac[:, None, None, None] * Bs[None]).reshape(-1, n, n)
            rep = fac.size
            mr, _ = closed_loop_batch(stack, ctrl, A1=np.tile(A1s, (rep, 1, 1)), A0=np.tile(A0s, (rep, 1, 1)))
            mr = mr.reshape(ks.size, gains.size, len(pl))
            ig = int(np.argmin(np.abs(gains - 1.0)))
            decay = -mr[:, ig, :].max(axis=1)
            okc = np.all(mr < 0.0, axis=(1, 2))
            # sampled: affine in the scale of beta0
            rad = _sampled_radii(pl, p, w0, d, fac, Ts).reshape(ks.size, gains.size, len(pl))
            for i, k in enumerate(ks):
                cands.append(
                    TuningCandidate(
                        p=float(p),
                        omega0=float(w0),
                        k=float(k),
                        decay_rate=float(decay[i]),
                        stable_gain_range=bool(okc[i]),
                        sampled_stable=bool(np.all(rad[i] < 1.0)),
                        sampled_radius=float(rad[i].max()),
                        noise_peak=None,
                    )
                )
    if not cands:
        raise InputError("no (p, omega0) on the grids has a SISO window wider than the required gain margin")
    order = sorted(range(len(cands)), key=lambda i: -cands[i].decay_rate)
    feasible = [i for i in order if cands[i].stable_gain_range and cands[i].sampled_stable]
    chosen = None
    rejected_noise = 0
    for i in feasible:
        c = cands[i]
        fr = loop_frequency_response(pl[int(nominal)], mp_adrc(c.p, c.omega0, c.k * d, n=n), omega=om)
        peak = fr["torque_from_noise"].peak
        cands[i] = TuningCandidate(**{**c.__dict__, "noise_peak": float(peak)})
        if noise_limit is None or peak <= noise_limit:
            chosen = i
            break
        rejected_noise += 1
    if chosen is None:
        raise InputError("no candidate meets the constraints: relax gain_margin, noise_limit or Ts, or widen the grids")
    c = cands[chosen]
    better = [cands[i] for i in order if cands[i].decay_rate > c.decay_rate]
    why = []
    n_gain = sum(not x.stable_gain_range for x in better)
    n_samp = sum(x.stable_gain_range and not x.sampled_stable for x in better)
    if n_gain:
        why.append(f"{n_gain} faster candidates lose stability at a gain of 1/{gm:g}, 1 or {gm:g} somewhere")
    if n_samp:
        why.append(f"{n_samp} faster candidates are unstable when sampled at Ts = {Ts:g} s")
    if rejected_noise:
        why.append(f"{rejected_noise} faster feasible candidates exceed the noise limit {noise_limit:g}")
    if c.decay_rate >= 0.95 * c.p:
        why.append(f"the decay is capped by the filter modes at -p = -{c.p:g} rad/s")
    reason = (
        f"p = {c.p:.4g}, omega0 = {c.omega0:.4g} rad/s, per-axis loop gain k = {c.k:.4g} rad/s "
        f"(beta0_i = k/B_ii) gives the slowest pole at -{c.decay_rate:.4g} rad/s over {len(pl)} point(s), "
        f"stable at the gains 1/{gm:g}, 1, {gm:g} continuous and sampled (floating point; max spectral radius "
        f"{c.sampled_radius:.6f}); noise-to-effort peak {c.noise_peak:.4g} "
        + (
            f"{units[1]}/{units[0]}. "
            if units is not None and "/" not in units[0]
            else f"per unit of sensor noise ({MIXED_GAIN_UNIT}). "
            if units is not None
            else "per unit of sensor noise. "
        )
        + ("; ".join(why) if why else "it is the fastest candidate on the grid")
    )
    return TuningProposal(
        beta0=frozen(c.k * d),
        p=c.p,
        omega0=c.omega0,
        k=c.k,
        decay_rate=c.decay_rate,
        sampled_radius=c.sampled_radius,
        noise_peak=c.noise_peak,
        gain_margin=gm,
        Ts=Ts,
        noise_limit=noise_limit,
        n_points=len(pl),
        criterion=CRITERION,
        reason=reason,
        candidates=tuple(cands),
    )


# ============================================================================ design at the rate you have
#: The proposal rule on the sample period is the controllers' one (``LAMBDA_TS_MAX`` of the realization module,
#: the rule of :class:`~mpadrc.controllers.SampledESOWarning`): a design this module proposes at a rate never
#: warns when it is sampled at that rate.

RATE_CRITERION = (
    "maximise the sampled loop's slowest decay -ln(rho)/Ts over the working points at nominal gain, subject to "
    "|lambda_max| Ts <= lambda_Ts_max for the controller, the sampled loop stable (rho < 1) at every point for "
    "the actuator gains 1/gm, 1 and gm (the gains between them not checked), and, if given, the rms torque per "
    "rad rms of white sensor noise <= "
    "noise_limit (exact sampled H2)"
)


def box_points(lo, hi) -> np.ndarray:
    """The centre (``q = 0`` when the box contains it) and the ``2^n`` vertices of the box ``[lo, hi]``."""
    lo, hi = np.asarray(lo, dtype=float).ravel(), np.asarray(hi, dtype=float).ravel()
    if lo.shape != hi.shape or not np.all(np.isfinite(lo)) or not np.all(np.isfinite(hi)) or np.any(hi < lo):
        raise InputError("box bounds must be finite with hi >= lo on every axis")
    axes = [np.array([a, b]) for a, b in zip(lo, hi, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, lo.size)
    centre = np.zeros(lo.size) if np.all((lo <= 0) & (hi >= 0)) else 0.5 * (lo + hi)
    return np.vstack([centre, np.unique(grid, axis=0)])


def working_points(plant, fraction: float = 1.0) -> np.ndarray:
    """:func:`box_points` of a plant's working range scaled by ``fraction`` about its centre."""
    wr = plant.working_range
    lo, hi = np.asarray(wr.q_lo, dtype=float), np.asarray(wr.q_hi, dtype=float)
    f = positive(fraction, "fraction")
    if f > 1.0:
        raise InputError(f"fraction must be in (0, 1], got {fraction!r}")
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo) * f
    return box_points(mid - half, mid + half)


def plant_points(plant, points) -> tuple[Linearization, ...]:
    """The local Eq. (21) models of any plant (``plant.linearize``, hold points) at the rows of ``points``."""
    return tuple(as_linearization(plant, q=q) for q in np.atleast_2d(np.asarray(points, dtype=float)))


@dataclass(frozen=True, eq=False)
class RateProposal:
    """An MP-ADRC design for a given sample period, with its sampled-loop verdict.

    Attributes
    ----------
    p, omega0, k : float
        Filter pole, ESO bandwidth (rad/s), per-axis loop gain ``k = B_ii beta0_i`` (rad/s).
    beta0 : ndarray (n,) or (n, n)
        Diagonal of beta0 (``structure="diagonal"``), or the full matrix ``k B(q_nom)^-1``
        (``structure="decoupled"``).
    Ts : float
    lambda_Ts : float
        Fastest controller mode times Ts (<= ``lambda_Ts_max``).
    decay_rate : float
        ``-ln(rho)/Ts`` of the sampled loop at nominal gain, worst point (rad/s).
    radius_nominal, radius_worst : float
        Spectral radius at nominal gain / over the gains ``{1/gm, 1, gm}`` and points (floating point).
    noise_gain : float
        Rms torque (N m, worst axis) per rad rms of white sensor noise on every axis, nominal point.
    points : tuple of Linearization
        The working points the design was checked at (what :attr:`stability` proves it on).
    stable : bool
        True only when :attr:`stability` holds (proved); :attr:`radius_worst` < 1 is the estimate.
    """

    p: float
    omega0: float
    k: float
    beta0: np.ndarray
    Ts: float
    lambda_Ts: float
    lambda_Ts_max: float
    decay_rate: float
    radius_nominal: float
    radius_worst: float
    noise_gain: float
    noise_limit: float | None
    gain_margin: float
    n_points: int
    n_candidates: int
    n_feasible: int
    criterion: str
    reason: str
    structure: str = "diagonal"
    points: tuple[Linearization, ...] = ()

    @functools.cached_property
    def stability(self) -> Decision:
        """The sampled loop's Schur stability proved (or refuted) at every point of :attr:`points` and each
        actuator gain ``1/gm, 1, gm`` (the gains the scan checked: the interval between them is not covered), by
        :attr:`mpadrc.linear.sampled.SampledLoop.stability` (a Stein certificate with its rounding bounded)."""
        from mpadrc.linear.sampled import sampled_loop

        gm = self.gain_margin
        gains = (1.0 / gm, 1.0, gm) if gm > 1.0 else (1.0,)
        d = np.asarray(self.beta0, dtype=float) / self.k
        n = d.shape[0]
        parts = [
            sampled_loop(P, mp_adrc(self.p, self.omega0, self.k * g * d, n=n), Ts=self.Ts).stability
            for P in self.points
            for g in gains
        ]
        return all_of(
            f"the sampled loop (Ts = {self.Ts:g} s) stable at the {len(self.points)} point(s) for the actuator gains "
            + ", ".join(f"{g:g}" for g in gains),
            parts,
            covers="the gains listed, not the interval between them; the points given, not the range between them",
        )

    @property
    def stable(self) -> bool:
        """Proved stable (:attr:`stability` holds)."""
        return self.stability.holds

    def controller(self, **kwargs):
        """The proposed :func:`~mpadrc.controllers.mp_adrc` realization (``kwargs`` passed on to it)."""
        return mp_adrc(self.p, self.omega0, self.beta0, n=self.beta0.shape[0], **kwargs)

    def as_dict(self) -> dict:
        """The proposal as plain numbers, lists and strings (the JSON of ``mpadrc tune``)."""
        return {
            "p": self.p,
            "omega0": self.omega0,
            "beta0": np.asarray(self.beta0, dtype=float).tolist(),
            "k": self.k,
            "structure": self.structure,
            "Ts": self.Ts,
            "omega0_Ts": self.omega0 * self.Ts,
            "lambda_Ts": self.lambda_Ts,
            "lambda_Ts_max": self.lambda_Ts_max,
            "sampled": {
                "stable": self.stable,
                "status": self.stability.status,
                "decision": self.stability.as_dict(),
                "radius_nominal": self.radius_nominal,
                "radius_worst": self.radius_worst,
                "decay_rate": self.decay_rate,
                "gain_margin": self.gain_margin,
                "n_points": self.n_points,
                "verdict": (
                    f"{self.stability.status}: stable at the {self.n_points} point(s) for the actuator gains "
                    f"1/{self.gain_margin:g}, 1, {self.gain_margin:g} (max spectral radius "
                    f"{self.radius_worst:.6f}; the gains between them are not checked)"
                ),
            },
            "noise_gain": self.noise_gain,
            "noise_limit": self.noise_limit,
            "n_candidates": self.n_candidates,
            "n_feasible": self.n_feasible,
            "criterion": self.criterion,
            "reason": self.reason,
        }


def sampled_noise_gain(plant, ctrl, *, Ts: float) -> float:
    """Rms torque (worst axis, N m) per rad rms of white sensor noise, one sample per period ``Ts``, exact, of the
    loop of ``plant`` and ``ctrl``.

    The sampled loop of :mod:`mpadrc.linear.sampled` driven by ``y[k] = X(kTs) + w[k]``, ``w`` white with unit
    variance on every axis: ``x+ = M x + N w``, ``u = H x + Du_y w``; the stationary covariance solves
    ``P = M P M^T + N N^T`` (discrete Lyapunov), and ``var(u) = diag(H P H^T + Du_y Du_y^T)``.
    """

    from mpadrc.linear.sampled import sampled_pieces

    plant = as_linearization(plant)
    n = plant.n
    Phi, Gam, Cp, d = sampled_pieces(plant, ctrl, Ts)
    M = _discrete_matrix(plant, ctrl, Ts)
    Y, UA = ctrl.input_slice("y"), ctrl.input_slice("u_applied")
    Du_y = ctrl.D[:n, Y]
    Cu = ctrl.C[:n]
    Nw = np.vstack([Gam @ Du_y, d.Bd[:, Y] + d.Bd[:, UA] @ Du_y])
    H = np.hstack([Du_y @ Cp, Cu])
    P = _stationary_covariance(M, Nw @ Nw.T)
    var = np.diag(H @ P @ H.T + Du_y @ Du_y.T)
    return float(np.sqrt(np.max(np.maximum(var, 0.0))))


#: Relative residual ``||M P M^T + Q - P|| / ||P||`` a stationary covariance is accepted with.
COVARIANCE_RTOL = 1e-6


def _doubling(M: np.ndarray, Q: np.ndarray, max_steps: int = 64) -> np.ndarray:
    """``P = sum_k M^k Q M^kT`` by doubling (Smith's method: ``P <- P + A P A^T``, ``A <- A^2``), to the step
    where the added term falls below rounding of ``P`` (for a Schur-stable ``M``: ``log2`` of the slowest mode's
    time constant in steps).  Every term is a sum of positive semidefinite matrices, so its rounding stays
    relative to ``P``."""
    P, A = np.array(Q, dtype=float), np.array(M, dtype=float)
    for _ in range(max_steps):
        step = A @ P @ A.T
        P = P + step
        A = A @ A
        if np.linalg.norm(step) <= np.finfo(float).eps * np.linalg.norm(P):
            break
    return 0.5 * (P + P.T)


def _stationary_covariance(M: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """``P = M P M^T + Q`` for a Schur-stable ``M``, judged by its residual rather than by LAPACK's warning.

    SciPy's direct method solves the Kronecker system ``(I - M (x) M) vec P = vec Q``, whose reciprocal
    condition number LAPACK reports as ~1e-17 for a sampled loop with a slow and a fast mode (its
    ``LinAlgWarning``), although the covariance comes out accurate: against a 50-digit doubling sum the rms torque
    agrees to 1e-11 (``tests/linear/test_proposal_rate.py``).  So the warning is not shown; the residual is
    checked instead, and when it exceeds :data:`COVARIANCE_RTOL` the bilinear (Schur, Bartels-Stewart) method and
    the doubling sum (:func:`_doubling`) are tried, the smallest residual kept; if all fail a ``RuntimeWarning``
    says the noise figure is inaccurate and by how much.
    """
    import warnings

    import scipy.linalg

    def residual(P: np.ndarray) -> float:
        return float(np.linalg.norm(M @ P @ M.T + Q - P) / max(np.linalg.norm(P), np.finfo(float).tiny))

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
        P = scipy.linalg.solve_discrete_lyapunov(M, Q)
        r = residual(P)
        if r > COVARIANCE_RTOL:
            for P2 in (scipy.linalg.solve_discrete_lyapunov(M, Q, method="bilinear"), _doubling(M, Q)):
                r2 = residual(P2)
                P, r = (P2, r2) if r2 < r else (P, r)
    if r > COVARIANCE_RTOL:
        warnings.warn(
            f"the sampled loop's noise covariance has a relative residual of {r:.1e}: its noise figure is "
            "inaccurate to about that much",
            RuntimeWarning,
            stacklevel=3,
        )
    return P


def propose_at_rate(
    plant,
    *,
    Ts: float,
    gain_margin: float = 2.0,
    noise_limit: float | None = None,
    lambda_Ts_max: float = LAMBDA_TS_MAX,
    nominal: int = 0,
    omega0_Ts_values=(0.4, 0.25, 0.15, 0.1, 0.06, 0.03, 0.015),
    p_ratios=(0.3, 0.1, 0.03, 0.01, 0.003),
    n_k: int = 7,
    structure: str = "diagonal",
) -> RateProposal:
    """Propose p, omega0 and beta0 for MP-ADRC at sample period ``Ts`` (no p or omega0 given).

    Criterion: :data:`RATE_CRITERION`.  Search: ``omega0 = c / Ts`` for ``c`` in ``omega0_Ts_values``,
    ``p = r omega0`` for ``r`` in ``p_ratios``, ``beta0 = k diag(1/B_ii)`` of the nominal point with ``k``
    on a log grid inside the SISO window ``(k_- gm, k_+ / gm)`` of :func:`siso_window`.  Every candidate's
    realized fastest mode must satisfy ``|lambda| Ts <= lambda_Ts_max`` (:data:`LAMBDA_TS_MAX`).

    Parameters
    ----------
    plant : plant, Linearization, B, or a sequence of plants/Linearizations
        The working points (:func:`plant_points` of :func:`working_points`).
    Ts : float
        Sample period, s.
    gain_margin : float
        Simultaneous actuator gain range ``[1/gm, gm]`` the sampled loop must be stable over.
    noise_limit : float, optional
        Limit on :func:`sampled_noise_gain` (N m rms per rad rms).
    lambda_Ts_max : float
        The rule on ``|lambda| Ts`` (at most 0.5).
    nominal : int
        Index of the point that sets ``diag(1/B_ii)`` and the noise gain.
    omega0_Ts_values, p_ratios, n_k
        The search grids.
    structure : {"diagonal", "decoupled"}
        ``beta0 = k diag(1/B_ii)`` (default), or ``beta0 = k B^-1`` of the nominal point: then
        ``B beta0 = k I`` there and the loop gain (Eq. 27's ``beta0 E`` through ``B``) has no coupling at the
        nominal point, which the diagonal rule leaves to the observer.
    """
    if noise_limit is not None:
        noise_limit = positive(noise_limit, "noise_limit")
    ctx = _rate_scan(plant, Ts, gain_margin, lambda_Ts_max, nominal, omega0_Ts_values, p_ratios, n_k, structure)
    return _select(*ctx, noise_limit)


def propose_front(plant, *, Ts: float, noise_fractions=(0.3, 0.1), **kwargs) -> tuple[RateProposal, ...]:
    """The unconstrained proposal for ``plant`` at ``Ts`` and those with ``noise_limit = f * its noise gain``, for
    each ``f`` of ``noise_fractions`` (one scan).

    The tracking/noise trade-off at one rate (the design-space study's Pareto front); a fraction that admits
    no candidate is left out.  ``kwargs`` as :func:`propose_at_rate` (without ``noise_limit``).
    """
    keys = ("gain_margin", "lambda_Ts_max", "nominal", "omega0_Ts_values", "p_ratios", "n_k")
    bad = set(kwargs) - set(keys)
    if bad:
        raise InputError(f"unknown argument(s) {sorted(bad)}")
    defaults = dict(
        gain_margin=2.0,
        lambda_Ts_max=LAMBDA_TS_MAX,
        nominal=0,
        omega0_Ts_values=(0.4, 0.25, 0.15, 0.1, 0.06, 0.03, 0.015),
        p_ratios=(0.3, 0.1, 0.03, 0.01, 0.003),
        n_k=7,
    )
    defaults.update(kwargs)
    ctx = _rate_scan(plant, Ts, *(defaults[k] for k in keys))
    first = _select(*ctx, None)
    out = [first]
    for f in noise_fractions:
        try:
            out.append(_select(*ctx, positive(f, "noise fraction") * first.noise_gain))
        except InputError:
            continue
    return tuple(out)


#: one scanned candidate: (decay, p, w0, k, rad_nom, rad_worst, lambda_Ts, feasible)
_Row = tuple[float, float, float, float, float, float, float, bool]
#: what :func:`_rate_scan` hands to :func:`_select`: (rows, plants, nominal, d, Ts, gain margin, lambda_Ts_max)
_Scan = tuple[list[_Row], tuple[Linearization, ...], int, np.ndarray, float, float, float]


def _rate_scan(
    plants, Ts, gain_margin, lambda_Ts_max, nominal, omega0_Ts_values, p_ratios, n_k, structure="diagonal"
) -> _Scan:
    from mpadrc import _validate as _v

    pl = _as_plants(plants)
    Ts = positive(Ts, "Ts")
    for c in omega0_Ts_values:  # the candidates' omega0 = c / Ts must be a rate the controllers take
        w = float(c) / Ts
        if not _v.MAGNITUDE_MIN <= w <= _v.MAGNITUDE_MAX:
            raise InputError(
                f"Ts = {Ts:g} s gives candidate bandwidths omega0 = {float(c):g}/Ts = {w:.3g} rad/s outside "
                f"[{_v.MAGNITUDE_MIN:g}, {_v.MAGNITUDE_MAX:g}]: Ts must be in "
                f"[{max(omega0_Ts_values) / _v.MAGNITUDE_MAX:.3g}, {min(omega0_Ts_values) / _v.MAGNITUDE_MIN:.3g}] s"
            )
    gm = positive(gain_margin, "gain_margin")
    if gm < 1.0:
        raise InputError(f"gain_margin must be >= 1, got {gain_margin!r}")
    lts = positive(lambda_Ts_max, "lambda_Ts_max")
    if lts > LAMBDA_TS_MAX:
        raise InputError(f"lambda_Ts_max must be <= {LAMBDA_TS_MAX} (the proposal rule), got {lambda_Ts_max!r}")
    if not 0 <= int(nominal) < len(pl):
        raise InputError(f"nominal must index plants (0..{len(pl) - 1}), got {nominal!r}")
    n = pl[0].n
    if any(P.n != n for P in pl):
        raise InputError("every plant must have the same size")
    dB = np.diag(pl[int(nominal)].B)
    if np.any(dB == 0.0):
        raise InputError("the nominal B needs a nonzero diagonal (beta0_i = k / B_ii)")
    if structure == "diagonal":
        d = 1.0 / dB
    elif structure == "decoupled":
        try:
            d = np.linalg.inv(pl[int(nominal)].B)
        except np.linalg.LinAlgError:
            raise InputError("structure='decoupled' needs an invertible nominal B") from None
    else:
        raise InputError(f"structure must be 'diagonal' or 'decoupled', got {structure!r}")
    gains = np.array([1.0 / gm, 1.0, gm]) if gm > 1.0 else np.array([1.0])
    ig = int(np.argmin(np.abs(gains - 1.0)))
    rows: list[_Row] = []  # (decay, p, w0, k, rad_nom, rad_worst, lambda_Ts, feasible)
    for c in omega0_Ts_values:
        w0 = float(c) / Ts
        for ratio in p_ratios:
            p = float(ratio) * w0
            ks = _k_grid(p, w0, gm, n_k)
            if ks is None:
                continue
            ctrl1 = mp_adrc(p, w0, d, n=n)
            lam = float(np.max(np.abs(np.linalg.eigvals(ctrl1.A)))) * Ts
            if lam > lts:
                continue
            fac = (ks[:, None] * gains[None, :]).ravel()
            rad = _sampled_radii(pl, p, w0, d, fac, Ts).reshape(ks.size, gains.size, len(pl))
            for i, k in enumerate(ks):
                rn = float(rad[i, ig].max())
                rw = float(rad[i].max())
                decay = -math.log(rn) / Ts if 0.0 < rn < 1.0 else -math.inf
                rows.append((decay, p, w0, float(k), rn, rw, lam, rw < 1.0))
    if not rows:
        raise InputError(
            f"no (p, omega0) on the grids satisfies |lambda| Ts <= {lts:g} at Ts = {Ts:g} s with a SISO "
            f"window wider than the gain margin {gm:g}"
        )
    return rows, pl, int(nominal), d, Ts, gm, lts


def _select(rows, pl, nominal, d, Ts, gm, lts, noise_limit) -> RateProposal:
    n = d.shape[0]
    rows = sorted(rows, key=lambda r: -r[0])
    feasible = [r for r in rows if r[7]]
    chosen, noise, rejected = None, math.nan, 0
    Pn = pl[nominal]
    for r in feasible:
        ng = sampled_noise_gain(Pn, mp_adrc(r[1], r[2], r[3] * d, n=n), Ts=Ts)
        if noise_limit is None or ng <= noise_limit:
            chosen, noise = r, ng
            break
        rejected += 1
    if chosen is None:
        why = (
            f"{len(feasible)} stable candidates all exceed the noise limit {noise_limit:g}"
            if feasible
            else f"none of {len(rows)} candidates is stable at every point for the gains 1/{gm:g}, 1, {gm:g}"
        )
        raise InputError(
            f"no MP-ADRC proposal at Ts = {Ts:g} s: {why}; relax gain_margin or noise_limit, or sample faster"
        )
    decay, p, w0, k, rn, rw, lam, _ = chosen
    faster = [r for r in rows if r[0] > decay]
    notes = []
    n_unst = sum(not r[7] for r in faster)
    if n_unst:
        notes.append(f"{n_unst} faster candidates are unstable at some point for a gain of 1/{gm:g}, 1 or {gm:g}")
    if rejected:
        notes.append(f"{rejected} faster stable candidates exceed the noise limit")
    reason = (
        f"p = {p:.4g}, omega0 = {w0:.4g} rad/s (omega0 Ts = {w0 * Ts:.3g}, |lambda| Ts = {lam:.3g}), "
        f"k = {k:.4g} rad/s: the sampled loop's slowest mode decays at {decay:.4g} rad/s over {len(pl)} "
        f"point(s), spectral radius below 1 at the gains 1/{gm:g}, 1, {gm:g} (max {rw:.6f}; floating point, the "
        f"proof is the proposal's stability); noise gain {noise:.4g} rms effort per unit rms of sensor noise. "
        + ("; ".join(notes) if notes else "the fastest candidate on the grid")
    )
    return _rate_proposal(
        chosen, d, Ts, gm, lts, noise, noise_limit, len(pl), len(rows), len(feasible), reason, points=pl
    )


def _rate_proposal(
    row, d, Ts, gm, lts, noise, noise_limit, n_points, n_rows, n_feasible, reason, points=()
) -> RateProposal:
    """The :class:`RateProposal` of one scanned row (``d`` a vector: diagonal structure; a matrix: decoupled),
    checked at ``points``."""
    decay, p, w0, k, rn, rw, lam, _ = row
    return RateProposal(
        p=p,
        omega0=w0,
        k=k,
        beta0=frozen(k * d),
        Ts=Ts,
        lambda_Ts=lam,
        lambda_Ts_max=lts,
        decay_rate=decay,
        radius_nominal=rn,
        radius_worst=rw,
        noise_gain=noise,
        noise_limit=noise_limit,
        gain_margin=gm,
        n_points=n_points,
        n_candidates=n_rows,
        n_feasible=n_feasible,
        criterion=RATE_CRITERION,
        reason=reason,
        structure="diagonal" if d.ndim == 1 else "decoupled",
        points=tuple(points),
    )
