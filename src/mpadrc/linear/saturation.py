"""What the actuator saturation does to a loop: describing-function limit cycles and the circle criterion.

The loop opened at the saturations
----------------------------------
The engine (:func:`mpadrc.sim.simulate`, docs/simulation.md) commands ``u[k] = C_u x_c[k] + D_u w[k]``, applies
``v[k] = sat(u[k])`` (per axis, ``|v_i| <= a_i``), feeds ``v`` back to the controller (the ESO's and filter's
``u_applied`` input) and, under the back-calculation rule, adds ``K (v - u)`` to the integrator
(:meth:`~mpadrc.controllers.LinearController.fold_windup`, folded into the sampled ``Ad, Bd``).  Every piece but
the clip is linear in ``v``, so with the reference held (``r = 0``) the loop is the Lur'e system

``u = G v``,  ``v = sat(u)``,

``G`` the linear map from the applied torque ``v`` to the commanded torque ``u``, with the controller's actual
realization: plant ``x_p[k+1] = Phi x_p + Gamma v`` (Eq. 21 discretized exactly for a held torque),
controller ``x_c[k+1] = Ad' x_c + Bd'_y C_p x_p + Bd'_ua v`` (``Ad', Bd'`` the folded ZOH matrices the engine
runs), ``u = D_uy C_p x_p + C_u x_c``.  ``G`` has no feedthrough (the realization's contract: no ``u_applied`` in
``D_u``).  Closing ``v = u`` gives back the linear loop of :func:`mpadrc.linear.sampled_loop` (the back-calculation
term vanishes); the continuous form (``Ts=None``) folds the continuous rate (as ``simulate_continuous`` does) and
closes to :func:`mpadrc.linear.closed_loop`.  :class:`mpadrc.linear.margins.BrokenLoop` is the same cut seen by the
margins, with ``u_applied = u`` inside the controller, which is the loop only while nothing saturates.  What the
loop leaves out: the plant's constant disturbance ``G`` of Eq. (21) and the PD's computed-torque feed-forward
(Eq. 76, a function of the reference) enter ``u`` as a constant bias while the reference is held; the cycle is
analysed about zero, with the symmetric describing function (a biased cycle needs the dual-input describing
function, Gelb & Vander Velde Ch. 6).

Describing function (Gelb & Vander Velde, *Multiple-Input Describing Functions and Nonlinear System Design*,
McGraw-Hill 1968, Ch. 2; Khalil, *Nonlinear Systems*, 3rd ed., Sec. 7.2; Slotine & Li, *Applied Nonlinear
Control*, Ch. 5).  A sinusoid ``A sin(theta)`` through ``sat`` at level ``a`` has the fundamental ``N(A) A sin``,

``N(A) = 1`` for ``A <= a``,  ``N(A) = (2/pi) (asin(a/A) + (a/A) sqrt(1 - (a/A)^2))`` for ``A > a``

(Gelb & Vander Velde Ch. 2, the saturation's DF; Slotine & Li Sec. 5.3).  For the sampled loop the samples
``A sin(omega k Ts + phi)`` have equidistributed phases when ``omega Ts / 2 pi`` is irrational (Weyl), so the
fundamental of the clipped samples converges to the same ``N(A)``: the sampled describing function is the
continuous one evaluated on the sampled ``G(e^{j omega Ts})``.

Harmonic balance.  A cycle ``u_i = Re(U_i e^{j omega t})`` needs ``(I - G(e^{j omega Ts}) N) U = 0`` with
``N = diag(N(|U_i|))``.  *Loop-at-a-time* (:func:`limit_cycle`, ``method="siso"``): axis ``i`` saturates, the other
axes closed linearly (``v_j = u_j``); its SISO ``g_i`` needs ``N(A) g_i(omega) = 1``: ``g_i`` real and ``>= 1``
(``-1/N`` in the usual ``1 + N L`` form with ``L = -g``); each phase crossover with ``Re g_i > 1`` gives
``A = N^-1(1/g_i)``, and a Nyquist curve that does not meet the locus gives "none predicted".  *MIMO*
(``method="mimo"``): the ``2n`` real equations of ``(I - G N) U = 0`` in ``omega``, the ``n`` amplitudes and
``n - 1`` relative phases, solved by damped Gauss-Newton (``scipy.optimize.least_squares``) from the SISO seeds.

Loeb's criterion (Gelb & Vander Velde Ch. 3, the stability of limit cycles; Slotine & Li Sec. 5.4; J. M. Loeb,
"Advances in nonlinear servo theory", 1956): with ``F(A, omega) = U + jV`` the harmonic-balance function, the
cycle is stable when ``dU/dA dV/domega - dU/domega dV/dA > 0``.  Derivation: an oscillation
``A e^{(sigma + j omega) t}`` near the cycle satisfies ``F_A dA + F_s (sigma + j d omega) = 0`` with
``F_s = -j F_omega`` (``F`` analytic in ``s``; in ``z = e^{s Ts}`` for the sampled loop), so
``sigma = -Re(F_A / F_s) dA = -(U_A V_omega - U_omega V_A) dA / |F_omega|^2``: a larger amplitude decays exactly
when the expression is positive.  For the SISO ``F = 1 - N(A) g(omega)`` it reduces to ``d Im g / d omega < 0``
at the crossing (``N' < 0``).  For the MIMO cycle the criterion is applied to ``det(I - G N(rho A*))`` along the
cycle's amplitude ray ``rho`` (a one-parameter reduction: an estimate).  The describing function is an
approximation (the harmonics of the clipped wave are dropped), so every cycle and its ``stable_estimate`` are
estimates, never verdicts.

Circle criterion (Khalil Sec. 7.1, Theorem 7.1; discrete time: M. Vidyasagar, *Nonlinear Systems Analysis*,
2nd ed., SIAM 2002, Ch. 6, and the loop-transformation argument below, which is the same in both).  Each
``sat_i`` lies in the sector ``[kappa, 1]`` while ``|u_i| <= a_i / kappa`` (``[0, 1]`` everywhere).  With
``L = -G`` (negative feedback, ``v = psi(u)``, Khalil's form ``x' = A x + B (-v')``, ``v' = -psi``), the loop is
absolutely stable for every diagonal ``psi`` in the sector if ``Z = (I + L)(I + kappa L)^-1`` is strictly
positive real.  Cayley transform: ``Z`` is SPR if ``S = (Z - I)(Z + I)^-1`` is stable with ``||S||_inf < 1``
(then ``Z = (I - S)^-1 (I + S)`` and ``Z + Z^H = 2 (I - S)^-H (I - S^H S)(I - S)^-1``, positive definite
uniformly in frequency), and here ``S = r L (I + m L)^-1`` with the sector's midpoint ``m = (1 + kappa)/2`` and
radius ``r = (1 - kappa)/2`` (Zames' loop transformation: the loop closed at the midpoint gain, the rest a
perturbation of relative size ``r``: ``v = m u + r delta`` with ``|delta_i| <= |u_i|``, ``u = -S delta``, and the
small-gain theorem).  In state space ``S = (A + m B C, -B, r C, 0)``, so the Hurwitz (Schur) premise is the
stability of the loop closed at gain ``m``.  A sampled ``S`` is mapped to continuous time by the bilinear
transform ``z = (1 + s)/(1 - s)``, which preserves stability and the peak gain
(``S_d(e^{j theta}) = S_c(j tan(theta/2))``), and :func:`mpadrc.linear.hinf_bound` proves ``||S||_inf < 1``.
A loop unstable at any gain of the sector (the linear loop, gain 1, or gain ``kappa``) fails the criterion: an SPR
``Z`` would make every gain of the sector stable.  With a double integrator in the plant the global sector
``[0, 1]`` always fails (gain 0 leaves the plant open); the useful bound is the smallest ``kappa`` proved
(:func:`smallest_sector`), valid while ``|u_i| <= a_i / kappa``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.optimize

from mpadrc.controllers import LinearController
from mpadrc.errors import InputError
from mpadrc.linear._checks import frozen
from mpadrc.linear.decision import Decision
from mpadrc.linear.hinf import _proved_gain_below, hinf_bound
from mpadrc.linear.loop import _checked_ctrl
from mpadrc.linear.lyapunov import stability_decision
from mpadrc.linear.plant import as_linearization

__all__ = [
    "describing_function",
    "inverse_describing_function",
    "SaturationLoop",
    "saturation_loop",
    "AxisCycle",
    "LimitCyclePrediction",
    "limit_cycle",
    "MeasuredCycle",
    "measure_cycle",
    "circle_criterion",
    "SectorBound",
    "smallest_sector",
]


# ---------------------------------------------------------------------------------------------- N(A)
def describing_function(A, a) -> np.ndarray:
    """The describing function of the saturation at level ``a`` for the amplitude ``A`` (Gelb & Vander Velde
    1968, Ch. 2; Slotine & Li Sec. 5.3): 1 for ``A <= a``, ``(2/pi)(asin(a/A) + (a/A) sqrt(1 - (a/A)^2))`` above.

    Parameters
    ----------
    A, a : float or array_like
        Amplitude (>= 0) and saturation level (> 0), broadcast together.
    """
    A = np.asarray(A, dtype=float)
    a = np.asarray(a, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = np.where(A > a, a / np.where(A > 0, A, 1.0), 1.0)
        out = (2.0 / math.pi) * (np.arcsin(rho) + rho * np.sqrt(np.clip(1.0 - rho * rho, 0.0, None)))
    return np.where(A > a, out, 1.0)


def inverse_describing_function(N: float, a: float) -> float:
    """The amplitude ``A > a`` with ``describing_function(A, a) = N`` for ``0 < N < 1`` (``a`` for ``N = 1``).

    ``N`` decreases strictly from 1 at ``A = a`` to 0; solved in ``rho = a/A`` by Brent's method on ``log rho``
    (``N ~ 4 rho / pi`` for small ``rho``).
    """
    N = float(N)
    if not (0.0 < N <= 1.0):
        raise InputError(f"N must be in (0, 1], got {N!r}")
    if N == 1.0:
        return float(a)
    lo = math.log(max(N * math.pi / 4.0 * 0.5, 1e-300))

    def f(t: float) -> float:
        return float(describing_function(a / math.exp(t), a)) - N

    t = scipy.optimize.brentq(f, lo, 0.0, xtol=1e-15, rtol=1e-14, maxiter=300)
    return float(a / math.exp(t))


# ---------------------------------------------------------------------------------------------- the loop
@dataclass(frozen=True, eq=False)
class SaturationLoop:
    """The loop opened at the saturations: ``x+ = A x + B v`` (``x' = ...`` when ``Ts`` is None), ``u = C x``.

    Attributes
    ----------
    A, B, C : ndarray
        States ``[X, X', x_c]`` (plant coordinates and rates, then the controller's states); input the applied
        torque ``v`` (n), output the commanded torque ``u`` (n).
    Cq : ndarray (n, n_states)
        The plant coordinates ``q = Cq x`` (the tracking error's oscillation with the reference held).
    n : int
    Ts : float or None
        Sample period (s) of the sampled loop; None for the continuous one.
    limits : ndarray (n,)
        The symmetric saturation levels ``a_i`` seen around the operating point: ``tau_max_i - |tau0_i|``.  With a
        hold torque ``tau0`` the deviation ``v`` is clipped to ``[-tau_max - tau0, tau_max - tau0]``; that shifted
        saturation has slope 1 on ``|v| <= a_i`` and ``|phi(v)| >= min(|v|, a_i)``, so it lies in the sector
        ``[kappa, 1]`` on ``|v| <= a_i / kappa``: the regional statements use ``a_i`` and are sound.  The
        describing function is that of the symmetric saturation at ``a_i`` (the biased one is not modelled): an
        estimate that grows poor as ``|tau0|`` nears ``tau_max``.
    controller : str
    tau_max : ndarray (n,)
        The actuator's limits (what a run's saturation is measured against).
    offset : ndarray (n,)
        The hold torque ``tau0`` of the operating point (zeros for a plant given by its matrices).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Cq: np.ndarray
    n: int
    Ts: float | None
    limits: np.ndarray
    controller: str = ""
    tau_max: np.ndarray | None = None
    offset: np.ndarray | None = None

    @property
    def sampled(self) -> bool:
        return self.Ts is not None

    def _points(self, omega) -> np.ndarray:
        w = np.asarray(omega, dtype=float).ravel()
        return np.exp(1j * w * self.Ts) if self.Ts is not None else 1j * w

    def response(self, omega, A=None, B=None, C=None) -> np.ndarray:
        """``C (p I - A)^-1 B`` at ``p = e^{j omega Ts}`` (sampled) or ``j omega``, shape ``(len(omega), ., .)``."""
        A = self.A if A is None else A
        B = self.B if B is None else B
        C = self.C if C is None else C
        p = self._points(omega)
        ns = A.shape[0]
        M = p[:, None, None] * np.eye(ns)[None] - A[None]
        X = np.linalg.solve(M, np.broadcast_to(np.asarray(B, dtype=complex), (p.size, *B.shape)))
        return np.asarray(C)[None] @ X

    def G(self, omega) -> np.ndarray:
        """``G`` (``v -> u``) at the frequencies ``omega`` (rad/s), shape ``(len(omega), n, n)``."""
        return self.response(omega)

    def Gq(self, omega) -> np.ndarray:
        """The map ``v -> q`` at ``omega`` (rad/s), shape ``(len(omega), n, n)``."""
        return self.response(omega, C=self.Cq)

    def closed(self, gains=None) -> np.ndarray:
        """The loop matrix with the saturations replaced by the gains ``v = diag(gains) u`` (default 1: linear)."""
        g = np.ones(self.n) if gains is None else np.broadcast_to(np.asarray(gains, dtype=float), (self.n,))
        return self.A + self.B @ np.diag(g) @ self.C

    def siso(self, axis: int, gains=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A_i, b_i, c_i)``: axis ``axis`` opened, the others closed at ``gains`` (default 1, linear)."""
        o = [k for k in range(self.n) if k != axis]
        g = np.ones(self.n) if gains is None else np.asarray(gains, dtype=float)
        A = self.A + self.B[:, o] @ np.diag(g[o]) @ self.C[o, :]
        return A, self.B[:, [axis]], self.C[[axis], :]

    def nyquist_omega(self) -> float:
        """The highest frequency of the analysis: ``pi / Ts`` sampled; continuous, 1000 times the fastest mode."""
        if self.Ts is not None:
            return math.pi / self.Ts
        ev = np.abs(np.linalg.eigvals(self.closed()))
        return 1e3 * float(max(ev.max(), 1.0))

    def grid(self, points: int = 4000) -> np.ndarray:
        """A log grid of ``points`` frequencies (rad/s) from 1e-3 of the slowest nonzero mode to
        :meth:`nyquist_omega`."""
        ev = np.linalg.eigvals(self.closed())
        if self.Ts is not None:
            ev = np.log(ev.astype(complex)) / self.Ts
        mags = np.abs(ev)
        mags = mags[mags > 1e-9]
        lo = 1e-3 * float(mags.min()) if mags.size else 1e-3
        hi = self.nyquist_omega()
        return np.geomspace(lo, hi * (1.0 - 1e-12), int(points))

    def measure(self, result, **kwargs: Any) -> tuple[MeasuredCycle, ...]:
        """The simulated cycle of ``result`` (a run of this loop's controller), per axis: :func:`measure_cycle`
        with this loop's actuator limits (``kwargs`` passed on)."""
        return measure_cycle(result, self.limits if self.tau_max is None else self.tau_max, **kwargs)


def _continuous_K(ctrl: LinearController) -> np.ndarray:
    K = np.zeros((ctrl.n_states, ctrl.n))
    for j, a in ctrl.windup_tracking:
        K[j, a] = ctrl.windup_rate
    return K


def saturation_loop(
    plant, ctrl: LinearController, *, tau_max, Ts: float | None = None, q=None, A1=None, A0=None
) -> SaturationLoop:
    """The loop ``u = G v`` opened at the saturations, with the controller as the engine runs it.

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        See :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise): the plant of Eq. (21), at
        its operating point.
    ctrl : LinearController
        The controller; its ``u_applied`` input receives ``v`` and its back-calculation gain
        (:meth:`~mpadrc.controllers.LinearController.windup_gain`) is folded in as the engine folds it.  The
        ``"clamp"`` anti-windup rule is a second nonlinearity and is refused.
    tau_max : float or sequence of float or Actuator
        Saturation level per axis (a scalar for all).  An :class:`~mpadrc.controllers.Actuator` with anything
        beyond the saturation (a delay, a lag, a rate limit, a quantisation) is refused: this loop models a
        memoryless saturation only, and dropping those elements would analyse another loop.
    Ts : float, optional
        Sample period (s): the ZOH loop of the engine (plant discretized exactly, controller by
        :meth:`~mpadrc.controllers.LinearController.discretize`).  None: the continuous loop.
    """
    from mpadrc.controllers import Actuator
    from mpadrc.linear.sampled import sampled_pieces

    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    n = lin.n
    _checked_ctrl(ctrl, n)
    if ctrl.clamp_states:
        raise InputError(
            f"{ctrl.name}: the 'clamp' anti-windup rule clips controller states (a second nonlinearity); the "
            "describing-function analysis takes the 'back-calculation' or 'none' rule"
        )
    act = tau_max if isinstance(tau_max, Actuator) else Actuator(tau_max if np.ndim(tau_max) == 0 else tuple(tau_max))
    if act.has_loop_elements:
        raise InputError(
            "the saturation analysis models a memoryless saturation only; this actuator also has a delay, a lag, a "
            "rate limit or a quantisation, which it would drop: analyse Actuator(tau_max) and check the delay with "
            "mpadrc.linear.sampled_loop(..., delay=) or the run itself"
        )
    full = act.limits(n)
    if not np.all(np.isfinite(full)):
        raise InputError("tau_max must be finite on every axis (an unlimited axis does not saturate)")
    tau0 = np.asarray(getattr(lin, "tau0", np.zeros(n)), dtype=float).reshape(n)
    limits = full - np.abs(tau0)
    if np.any(limits <= 0.0):
        i = int(np.argmin(limits))
        raise InputError(
            f"the hold torque {tau0[i]:.4g} of axis {i} is at or beyond its limit {full[i]:.4g}: the actuator cannot "
            "hold this operating point"
        )
    Y, UA = ctrl.input_slice("y"), ctrl.input_slice("u_applied")
    Cu, Duy = ctrl.C[:n], ctrl.D[:n, Y]
    if Ts is None:
        Ap, Bp, _, Cp = lin.blocks()
        Ac, Bc = ctrl.fold_windup(np.array(ctrl.A), np.array(ctrl.B), _continuous_K(ctrl))
        Phi, Gam = Ap, Bp
    else:
        if not (isinstance(Ts, (int, float)) and math.isfinite(Ts) and Ts > 0):
            raise InputError(f"Ts must be a finite number > 0 or None, got {Ts!r}")
        Phi, Gam, Cp, d = sampled_pieces(lin, ctrl, float(Ts))
        Ac, Bc = np.array(d.Ad), np.array(d.Bd)
    nc = Ac.shape[0]
    npl = Phi.shape[0]
    A = np.block([[Phi, np.zeros((npl, nc))], [Bc[:, Y] @ Cp, Ac]])
    B = np.vstack([Gam, Bc[:, UA]])
    C = np.hstack([Duy @ Cp, Cu])
    Cq = np.hstack([Cp, np.zeros((n, nc))])
    return SaturationLoop(
        A=frozen(A),
        B=frozen(B),
        C=frozen(C),
        Cq=frozen(Cq),
        n=n,
        Ts=None if Ts is None else float(Ts),
        limits=frozen(np.asarray(limits, dtype=float)),
        controller=ctrl.name,
        tau_max=frozen(np.asarray(full, dtype=float)),
        offset=frozen(tau0),
    )


# ---------------------------------------------------------------------------------------------- harmonic balance
@dataclass(frozen=True)
class AxisCycle:
    """One predicted cycle seen at one axis (a harmonic-balance solution: an estimate).

    Attributes
    ----------
    axis : int
    amplitude : float
        Amplitude of the commanded torque ``u_i`` (the saturation's input), in the torque's unit.
    omega : float
        Frequency, rad/s.
    amplitude_q : float
        Amplitude of the coordinate ``q_i`` (of the tracking error, the reference held), from ``v -> q``.
    gain : float
        ``1 / N(amplitude)``: the loop gain the harmonic balance needs.
    stable_estimate : bool
        Loeb's criterion on the describing-function approximation (an estimate, not a proof).
    """

    axis: int
    amplitude: float
    omega: float
    amplitude_q: float
    gain: float
    stable_estimate: bool

    @property
    def frequency_hz(self) -> float:
        return self.omega / (2.0 * math.pi)

    def as_dict(self) -> dict[str, Any]:
        """The predicted cycle of the axis as plain numbers (the report's JSON)."""
        return {
            "axis": self.axis,
            "amplitude": self.amplitude,
            "omega": self.omega,
            "frequency_hz": self.frequency_hz,
            "amplitude_q": self.amplitude_q,
            "gain": self.gain,
            "stable_estimate": self.stable_estimate,
        }


@dataclass(frozen=True)
class LimitCyclePrediction:
    """The describing-function prediction of a saturated loop's limit cycle.

    Attributes
    ----------
    method : str
        ``"siso"`` (loop-at-a-time, the other axes linear) or ``"mimo"`` (one frequency, every axis).
    sampled : bool
        Evaluated on the sampled loop (``G(e^{j omega Ts})``) or the continuous one.
    axes : tuple of (AxisCycle or None)
        Per axis, the predicted cycle: for ``"siso"`` the stable (Loeb) crossing of largest amplitude, None when
        the Nyquist curve does not meet ``-1/N``'s locus ("none predicted") or meets it only in unstable cycles;
        for ``"mimo"`` every axis of the solution (its amplitude may be below the limit: that axis stays linear).
    candidates : tuple of AxisCycle
        Every harmonic-balance solution found (stable and unstable).
    residual : float
        ``||(I - G N) U|| / ||U||`` of the MIMO solution (0 for SISO).
    note : str
        What was assumed or why nothing was found.
    """

    method: str
    sampled: bool
    axes: tuple[AxisCycle | None, ...]
    candidates: tuple[AxisCycle, ...] = ()
    residual: float = 0.0
    note: str = ""

    @property
    def predicted(self) -> bool:
        """Whether a stable cycle is predicted on some axis (an estimate)."""
        return any(c is not None and c.stable_estimate for c in self.axes)

    def as_dict(self) -> dict[str, Any]:
        """The prediction as plain numbers, lists and strings (the report's JSON)."""
        return {
            "method": self.method,
            "sampled": self.sampled,
            "predicted": self.predicted,
            "axes": [None if c is None else c.as_dict() for c in self.axes],
            "candidates": [c.as_dict() for c in self.candidates],
            "residual": self.residual,
            "note": self.note,
        }


def _siso_value(loop: SaturationLoop, As, b, c, w: float) -> complex:
    return complex(loop.response(np.array([w]), As, b, c)[0, 0, 0])


def _siso_cycles(loop: SaturationLoop, axis: int, grid: np.ndarray) -> list[AxisCycle]:
    As, b, c = loop.siso(axis)
    g = loop.response(grid, As, b, c)[:, 0, 0]
    a = float(loop.limits[axis])
    out: list[AxisCycle] = []
    im = g.imag
    cands: list[float] = []
    for k in range(grid.size - 1):
        if im[k] == 0.0 or im[k] * im[k + 1] < 0.0:
            try:
                x = scipy.optimize.brentq(
                    lambda t: _siso_value(loop, As, b, c, math.exp(t)).imag,
                    math.log(grid[k]),
                    math.log(grid[k + 1]),
                    xtol=1e-14,
                    rtol=1e-14,
                    maxiter=200,
                )
                cands.append(math.exp(x))
            except ValueError:
                cands.append(float(grid[k]))
    if loop.Ts is not None:  # z = -1: G real, a period-2 cycle if it is above 1
        wn = math.pi / loop.Ts
        if _siso_value(loop, As, b, c, wn).real > 1.0:
            cands.append(wn)
    uniq: list[float] = []
    for w in sorted(cands):  # a crossing found twice (a grid point on it, or next to z = -1) counts once
        if not uniq or w > uniq[-1] * (1 + 1e-9):
            uniq.append(w)
    for w in uniq:
        gw = _siso_value(loop, As, b, c, w)
        if not gw.real > 1.0:
            continue
        A = inverse_describing_function(1.0 / gw.real, a)
        h = 1e-6 * w
        lo_w = w - h
        hi_w = min(w + h, loop.nyquist_omega())
        dim = (_siso_value(loop, As, b, c, hi_w).imag - _siso_value(loop, As, b, c, lo_w).imag) / (hi_w - lo_w)
        stable = bool(dim < 0.0)
        Nv = float(describing_function(A, a))
        qa = abs(complex(loop.response(np.array([w]), As, b, loop.Cq[[axis], :])[0, 0, 0])) * Nv * A
        out.append(AxisCycle(axis, float(A), float(w), float(qa), float(gw.real), stable))
    return out


def _mimo(loop: SaturationLoop, seed: list[AxisCycle | None]) -> tuple[tuple[AxisCycle, ...], float, str]:
    """Solve ``(I - G N) U = 0`` from the SISO seeds (the largest-amplitude seed fixes the reference phase)."""
    n = loop.n
    lim = loop.limits
    present = [s for s in seed if s is not None]
    lead = max(present, key=lambda s: s.amplitude)
    i0 = lead.axis
    w0 = lead.omega
    # the other axes: their SISO amplitudes when they have one, else half their limit (a linear axis); the
    # phases of the lead axis's column of G
    A_init = np.array([s.amplitude if s is not None else 0.5 * lim[k] for k, s in enumerate(seed)])
    Gw = loop.G([w0])[0]
    v_lead = float(describing_function(lead.amplitude, lim[i0])) * lead.amplitude
    ph = np.angle(Gw[:, i0] * v_lead)
    ph = ph - ph[i0]
    others = [k for k in range(n) if k != i0]
    scale = float(np.max(A_init))

    def unpack(x):
        w = math.exp(x[0])
        A = np.exp(x[1 : n + 1])
        phi = np.zeros(n)
        phi[others] = x[n + 1 :]
        return w, A, phi

    def resid(x):
        w, A, phi = unpack(x)
        if loop.Ts is not None and w >= math.pi / loop.Ts:
            w = math.pi / loop.Ts * (1 - 1e-12)
        U = A * np.exp(1j * phi)
        Nd = describing_function(A, lim)
        r = U - loop.G([w])[0] @ (Nd * U)
        r = r / scale
        return np.concatenate([r.real, r.imag])

    x0 = np.concatenate([[math.log(w0)], np.log(A_init), ph[others]])
    sol = scipy.optimize.least_squares(resid, x0, method="lm", xtol=1e-14, ftol=1e-14, max_nfev=4000)
    w, A, phi = unpack(sol.x)
    res = float(np.linalg.norm(resid(sol.x)) * scale / np.linalg.norm(A))
    U = A * np.exp(1j * phi)
    Nd = describing_function(A, lim)
    qa = np.abs(loop.Gq([w])[0] @ (Nd * U))

    # Loeb along the amplitude ray: F(rho, omega) = det(I - G(omega) N(rho A))
    def F(rho: float, om: float) -> complex:
        return complex(np.linalg.det(np.eye(n) - loop.G([om])[0] @ np.diag(describing_function(rho * A, lim))))

    hA, hw = 1e-6, 1e-6 * w
    FA = (F(1 + hA, w) - F(1 - hA, w)) / (2 * hA)
    Fw = (F(1.0, w + hw) - F(1.0, w - hw)) / (2 * hw)
    stable = bool(FA.real * Fw.imag - Fw.real * FA.imag > 0.0)
    gains = [1.0 / float(x) if x > 0 else math.inf for x in Nd]
    cyc = tuple(AxisCycle(k, float(A[k]), float(w), float(qa[k]), gains[k], stable) for k in range(n))
    note = f"from the axis-{i0} SISO seed ({lead.omega:.6g} rad/s); least_squares: {sol.message}"
    return cyc, res, note


def limit_cycle(loop: SaturationLoop, *, method: str = "siso", points: int = 4000) -> LimitCyclePrediction:
    """The describing-function prediction of the saturated loop's limit cycle (see the module docstring).

    Parameters
    ----------
    loop : SaturationLoop
        From :func:`saturation_loop` (sampled: the engine's loop; continuous: its approximation).
    method : {"siso", "mimo"}
        Loop-at-a-time harmonic balance (the other axes linear) or the MIMO harmonic balance
        ``(I - G N) U = 0``, solved from the SISO seeds (falls back to the SISO result when no axis has one).
    points : int
        Frequencies of the log grid on which phase crossovers are bracketed (then refined by Brent's method).
    """
    if not isinstance(loop, SaturationLoop):
        raise InputError(f"loop must be a SaturationLoop, got {type(loop).__name__}")
    if method not in ("siso", "mimo"):
        raise InputError(f"method must be 'siso' or 'mimo', got {method!r}")
    grid = loop.grid(points)
    allc: list[AxisCycle] = []
    per: list[AxisCycle | None] = []
    for i in range(loop.n):
        cs = _siso_cycles(loop, i, grid)
        allc += cs
        st = [c for c in cs if c.stable_estimate]
        per.append(max(st, key=lambda c: c.amplitude) if st else None)
    where = "the sampled loop G(e^{j omega Ts})" if loop.sampled else "the continuous loop G(j omega)"
    if method == "siso" or not any(c is not None for c in per):
        note = f"loop-at-a-time on {where}, the other axes linear"
        if not allc:
            note += "; none predicted: no axis's Nyquist curve meets the -1/N locus"
        elif not any(c is not None for c in per):
            note += "; only unstable (Loeb) crossings"
        return LimitCyclePrediction("siso", loop.sampled, tuple(per), tuple(allc), 0.0, note)
    cyc, res, note = _mimo(loop, per)
    return LimitCyclePrediction("mimo", loop.sampled, cyc, cyc, res, f"MIMO harmonic balance on {where}, {note}")


# ---------------------------------------------------------------------------------------------- measurement
@dataclass(frozen=True)
class MeasuredCycle:
    """The oscillation of one axis in a simulated run, after the transient.

    Attributes
    ----------
    axis : int
    present : bool
        A sustained saturating oscillation: at least 6 crossings of ``u - mean(u)`` and the fundamental of ``u``
        at their frequency above the limit (what a describing-function cycle needs, ``A > a``; measurement noise
        through a high-gain controller crosses often and clips now and then, with a negligible fundamental).
    omega : float
        ``2 pi / period``, the period from the first and last crossings of ``u - mean(u)`` (rad/s; nan if none).
    amplitude : float
        The fundamental of ``u`` at ``omega`` (its Fourier coefficient over whole periods): what the describing
        function predicts.
    half_peak_to_peak : float
        Half the peak-to-peak of ``u``.
    amplitude_q : float
        The fundamental of the tracking error at ``omega``.
    saturated_fraction : float
        Fraction of the window's samples with ``|v_i|`` at the limit.
    """

    axis: int
    present: bool
    omega: float
    amplitude: float
    half_peak_to_peak: float
    amplitude_q: float
    saturated_fraction: float

    @property
    def frequency_hz(self) -> float:
        return self.omega / (2.0 * math.pi)

    def as_dict(self) -> dict[str, Any]:
        """The measured cycle of the axis as plain numbers (the report's JSON)."""
        return {
            "axis": self.axis,
            "present": self.present,
            "omega": self.omega,
            "frequency_hz": self.frequency_hz,
            "amplitude": self.amplitude,
            "half_peak_to_peak": self.half_peak_to_peak,
            "amplitude_q": self.amplitude_q,
            "saturated_fraction": self.saturated_fraction,
        }


def _fundamental(t: np.ndarray, x: np.ndarray, w: float) -> float:
    """``|2/T int x e^{-j w t} dt|`` over the whole periods of ``t`` (trapezoidal rule on the samples)."""
    per = 2 * math.pi / w
    k = int((t[-1] - t[0]) // per)
    if k < 1:
        return math.nan
    m = t <= t[0] + k * per
    tt, xx = t[m], x[m] - np.mean(x[m])
    return float(abs(2.0 * np.trapezoid(xx * np.exp(-1j * w * tt), tt) / (tt[-1] - tt[0])))


def measure_cycle(result, limits, *, after: float | None = None) -> tuple[MeasuredCycle, ...]:
    """Measure the cycle of each axis of a :class:`~mpadrc.sim.SimulationResult` after the transient.

    Parameters
    ----------
    result : SimulationResult
        A run; its ``signals["tau_cmd"]`` is the commanded torque ``u``, ``tau`` the applied ``v``.
    limits : float or array_like
        The saturation levels per axis.
    after : float, optional
        Start of the window, s (default: the run's metrics window, ``result.metrics.transient_s``).

    The frequency is ``2 pi (c - 1) / (2 (t_last - t_first))`` from the ``c`` crossings of ``u - mean(u)`` (half
    periods between them); the amplitude the fundamental of ``u`` at that frequency, over whole periods.
    """
    t = np.asarray(result.t, dtype=float)
    u = np.asarray(result.signals["tau_cmd"], dtype=float)
    v = np.asarray(result.tau, dtype=float)
    e = np.asarray(result.error, dtype=float)
    n = u.shape[1]
    lim = np.broadcast_to(np.asarray(limits, dtype=float), (n,))
    t0 = float(result.metrics.transient_s) if after is None else float(after)
    m = t >= t0
    if np.count_nonzero(m) < 8:
        raise InputError(f"the run has fewer than 8 samples after t = {t0:g} s")
    tt = t[m]
    out = []
    for i in range(n):
        x = u[m, i]
        sat = float(np.mean(np.abs(v[m, i]) >= lim[i] * (1 - 1e-12)))
        hp = 0.5 * float(np.ptp(x))
        s = np.signbit(x - np.mean(x))
        zc = np.flatnonzero(s[1:] != s[:-1])
        if zc.size >= 2:
            # crossing times by linear interpolation between the samples around each sign change
            xm = x - np.mean(x)
            tz = tt[zc] - xm[zc] * (tt[zc + 1] - tt[zc]) / (xm[zc + 1] - xm[zc])
            w = math.pi * (zc.size - 1) / float(tz[-1] - tz[0])
            amp = _fundamental(tt, x, w)
            aq = _fundamental(tt, e[m, i], w)
        else:
            w, amp, aq = math.nan, math.nan, math.nan
        present = bool(zc.size >= 6 and amp > lim[i])
        out.append(MeasuredCycle(i, present, float(w), float(amp), hp, float(aq), sat))
    return tuple(out)


# ---------------------------------------------------------------------------------------------- circle criterion
def _bilinear(A, B, C, D):
    """The continuous-time system of ``z = (1 + s)/(1 - s)``: same stability, ``S_d(e^{j th}) = S_c(j tan(th/2))``."""
    n = A.shape[0]
    Ai = np.linalg.inv(A + np.eye(n))
    Ac = Ai @ (A - np.eye(n))
    Bc = math.sqrt(2.0) * Ai @ B
    Cc = math.sqrt(2.0) * C @ Ai
    Dc = D - C @ Ai @ B
    return Ac, Bc, Cc, Dc


def _sector_text(loop: SaturationLoop, kappa: float) -> str:
    lim = ", ".join(f"{a / kappa:.4g}" for a in loop.limits) if kappa > 0 else ""
    return f"sector [{kappa:g}, 1] of each saturation" + (
        f" (holds while |u_i| <= a_i/kappa = {lim}; a regional result)" if kappa > 0 else " (global)"
    )


def circle_criterion(loop: SaturationLoop, kappa: float = 0.0) -> Decision:
    """Decide the circle criterion for every diagonal nonlinearity in the sector ``[kappa, 1]`` (see the module
    docstring): ``Z = (I + L)(I + kappa L)^-1`` SPR, ``L = -G``, through ``S = r L (I + m L)^-1``.

    * fails when a gain of the sector is proved to give an unstable loop (the linear loop, gain 1; gain
      ``kappa``; the midpoint ``m``: :func:`mpadrc.linear.lyapunov.stability_decision`), witness the gain and the
      pole, or when ``sigma_max(S) > 1`` is proved at a frequency by interval arithmetic (witness the frequency,
      rad/s, and the proved gain);
    * holds when :func:`mpadrc.linear.hinf_bound` proves ``||S||_inf <= upper < 1`` (its certificate proves ``S``'s
      realization, the loop at gain ``m``, stable); margin ``1 - upper``;
    * inconclusive otherwise.

    A sampled loop is decided on the bilinear transform of ``S``; the proof covers the matrices as computed (the
    ZOH matrices of ``scipy.linalg.expm`` and the transform's inverse, whose rounding is not bounded).

    Parameters
    ----------
    loop : SaturationLoop
    kappa : float
        Lower end of the sector, ``0 <= kappa < 1`` (``0``: the saturation's global sector).
    """
    if not isinstance(loop, SaturationLoop):
        raise InputError(f"loop must be a SaturationLoop, got {type(loop).__name__}")
    kappa = float(kappa)
    if not (0.0 <= kappa < 1.0):
        raise InputError(f"kappa must be in [0, 1), got {kappa!r}")
    cond = f"circle criterion: Z = (I + L)(I + kappa L)^-1 strictly positive real, {_sector_text(loop, kappa)}"
    disc = loop.sampled
    covers = (
        "the sampled loop (ZOH matrices as computed by scipy.linalg.expm; the bilinear transform's rounding not "
        "bounded)"
        if disc
        else "the continuous loop"
    )
    m, r = 0.5 * (1.0 + kappa), 0.5 * (1.0 - kappa)
    checks = [(1.0, "the linear loop (gain 1)"), (m, f"the loop at the sector's midpoint gain {m:g}")]
    if kappa > 0:
        checks.insert(1, (kappa, f"the loop at gain kappa = {kappa:g}"))
    for gain, what in checks:
        d = stability_decision(loop.closed(gain), discrete=disc, condition=f"{what} stable")
        if d.fails:
            return Decision.refuted(
                cond,
                {"gain": gain, **dict(d.witness or {})},
                reason=f"{what} is unstable (proved): an SPR Z would make every gain of the sector stable",
                covers=covers,
            )
    A = np.array(loop.closed(m))
    B = -np.array(loop.B)
    C = r * np.array(loop.C)
    D = np.zeros((loop.n, loop.n))
    if disc:
        try:
            A, B, C, D = _bilinear(A, B, C, D)
        except np.linalg.LinAlgError:
            return Decision.undecided(cond, "the loop at the midpoint gain has a pole at z = -1", covers=covers)
    b = hinf_bound(A, B, C, D, rtol=1e-4)

    def to_omega(x: float) -> float:
        if not disc:
            return x
        assert loop.Ts is not None
        return 2.0 * math.atan(x) / loop.Ts

    if b.certified and b.upper < 1.0:
        return Decision.proved(
            cond,
            float(np.nextafter(1.0 - b.upper, -math.inf)),
            "1 - ||S||_inf (dimensionless)",
            reason=f"||r L (I + m L)^-1||_inf <= {b.upper:.9g} < 1 by the strict bounded real lemma (hinf_bound), "
            f"which also proves the loop at gain {m:g} stable; peak estimate {b.lower:.6g} at "
            f"{to_omega(b.lower_frequency):.6g} rad/s",
            covers=covers,
        )
    if b.lower > 1.0 and math.isfinite(b.lower_frequency):
        g = _proved_gain_below(A, B, C, D, b.lower_frequency)
        if g > 1.0:
            w = to_omega(b.lower_frequency)
            return Decision.refuted(
                cond,
                {"omega": w, "frequency_hz": w / (2 * math.pi), "gain": g},
                reason="sigma_max(S) > 1 at omega, proved by interval arithmetic: Z + Z^H is not positive definite "
                "there (the criterion fails; the loop may still be stable)",
                covers=covers,
            )
    return Decision.undecided(
        cond,
        f"||S||_inf neither proved below 1 nor a gain above 1 proved ({b.reason or 'the bounds straddle 1'})",
        estimate=f"||S||_inf ~ {b.lower:.9g} at {to_omega(b.lower_frequency):.6g} rad/s",
        covers=covers,
    )


@dataclass(frozen=True)
class SectorBound:
    """The smallest sector ``[kappa, 1]`` found for which the circle criterion is proved, and its decision.

    ``kappa`` is None when no ``kappa < 1`` was proved; ``estimate`` is the floating-point smallest kappa.
    """

    kappa: float | None
    decision: Decision
    estimate: float | None
    region: tuple[float, ...] = field(default=())


def _sector_ok(loop: SaturationLoop, kappa: float, grid: np.ndarray) -> bool:
    m, r = 0.5 * (1 + kappa), 0.5 * (1 - kappa)
    for gain in (kappa, m, 1.0):
        ev = np.linalg.eigvals(loop.closed(gain))
        if (np.max(np.abs(ev)) >= 1.0) if loop.sampled else (np.max(ev.real) >= 0.0):
            return False
    Ls = -loop.G(grid)
    Id = np.eye(loop.n)[None]
    S = r * Ls @ np.linalg.inv(Id + m * Ls)
    return bool(np.max(np.linalg.svd(S, compute_uv=False)[:, 0]) < 1.0)


def smallest_sector(loop: SaturationLoop, *, tol: float = 1e-3) -> SectorBound:
    """Bisect (floating point, on a frequency grid) the smallest ``kappa`` whose sector passes for ``loop``, then
    prove the circle criterion at ``kappa (1 + 10 tol)`` (:func:`circle_criterion`): the saturation then stays in
    the proved sector while ``|u_i| <= a_i / kappa`` (``region``)."""
    grid = loop.grid(2000)
    if _sector_ok(loop, 0.0, grid):
        d = circle_criterion(loop, 0.0)
        return SectorBound(0.0 if d.holds else None, d, 0.0, ())
    hi = 1.0 - 1e-9
    if not _sector_ok(loop, hi, grid):
        return SectorBound(None, circle_criterion(loop, 0.0), None, ())
    lo = 0.0
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        if _sector_ok(loop, mid, grid):
            hi = mid
        else:
            lo = mid
    k = min(hi * (1 + 10 * tol), 1.0 - 1e-9)
    d = circle_criterion(loop, k)
    return SectorBound(k if d.holds else None, d, hi, tuple(float(a / k) for a in loop.limits) if d.holds else ())
