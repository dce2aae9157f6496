"""Stability margins at the actuators: loop-at-a-time gain/phase margins and MIMO disk margins.

All margins are computed from frequency data of state-space models by
batched linear solves, refined by root finding on the same exact
evaluation; no transfer function is formed and slycot is not used.

The loop is broken at the plant input (the actuators).  With the
controller's ``u_applied = u`` closed inside it (the linear analysis does not
saturate; the perturbation sits *after* the controller's own copy of the
applied torque, i.e. it models an actuator whose gain/phase the controller
does not know), the broken loop has input ``tau`` (applied torque) and
output ``u`` (commanded torque):

``x' = A_ol x + B_ol tau``, ``u = C_ol x``, loop closed by ``tau = u``.

We write ``L(s) = -C_ol (sI - A_ol)^-1 B_ol`` so that the loop is the
standard negative-feedback ``I + L`` (``L = K P`` with the controller's
sign absorbed), input sensitivity ``S = (I + L)^-1``, ``T = I - S``.

Definitions implemented
-----------------------
* **Loop-at-a-time** (classical) margins of actuator i: break loop i only,
  all others closed; ``l_i(s)`` is the SISO loop seen there
  (``l_i = L_ii - L_io (I + L_oo)^-1 L_oi``, computed in state space by
  closing the other channels).  The gain margins are the factors ``k``
  with ``1 + k l_i(j w) = 0`` for a real ``k > 0``, i.e. ``k = -1/l_i``
  where ``l_i`` is real and negative (phase crossover); the *upper* margin
  is the smallest such ``k > 1`` (infinite if none), the *lower* the
  largest ``k < 1`` (0 if none).  With the nominal loop stable, the loop is
  stable for every gain strictly between them (the closed-loop poles move
  continuously with k and can only cross the imaginary axis at those k).
  Phase margin: at each gain crossover ``|l_i| = 1``, ``phi = angle(l_i)
  + 180 deg`` wrapped to (-180, 180]; the margin is the smallest ``|phi|``;
  the delay margin is ``phi / omega_c`` (rad over rad/s) at the critical
  crossover.
* **Disk margins** (P. Seiler, A. Packard, P. Gahinet, "An introduction to
  disk margins", IEEE Control Systems Magazine 40(5):78-95, 2020), skew
  ``sigma = 0`` (symmetric, the "balanced" sensitivity):
  SISO ``alpha = 1 / max_w |S(jw) - 1/2|`` ``= 2 / ||S - T||_inf``; the
  loop tolerates simultaneous gain and phase variations ``f`` in the disk
  ``D(alpha) = {(1 + delta/2)/(1 - delta/2): |delta| < alpha}``, which
  contains the real gains ``[(2 - alpha)/(2 + alpha), (2 + alpha)/(2 - alpha)]``
  and phases ``+/- 2 atan(alpha/2)``.
  **Multiloop** (independent perturbation ``diag(f_1..f_n)`` at all
  actuators at once): ``alpha = 1 / max_w mu_Delta(S(jw) - I/2)`` with
  ``Delta`` complex diagonal.  We compute the D-scaled upper bound
  ``min_D sigma_max(D (S - I/2) D^-1)``, which equals ``mu`` for n <= 3
  complex scalar blocks (Doyle 1982, since 2S + F <= 3) and bounds it above
  beyond.  The search over frequency is sound on the grid: every grid point
  carries a cheap upper bound, and points are optimised until none of the
  remaining bounds exceeds the best value found (see
  :func:`multiloop_disk_margin` for what is exact and what is a bound).  The
  unstructured ``1 / max_w sigma_max(S - I/2)`` (full-block perturbation) is
  smaller still.
  Since ``mu >= |M_ii|`` and ``M_ii = 1/(1 + l_i) - 1/2``, the multiloop
  disk margin never exceeds any loop-at-a-time disk margin, and a disk
  margin's gain range never exceeds the classical gain margins.
* **Common delay margin** (the same delay ``tau`` on every actuator at once,
  the controller's own copy of the torque undelayed): the smallest
  ``tau >= 0`` with ``det(I + e^(-j w tau) L(j w)) = 0`` for some ``w > 0``.
  That needs an eigenvalue ``lambda_i`` of ``L(j w)`` on the unit circle,
  and then ``w tau = (angle(lambda_i) + pi) mod 2 pi`` (the MIMO
  generalisation of the loop-at-a-time ``phi / omega_c``, to which it
  reduces for n = 1; the characteristic-locus argument of A. G. J.
  MacFarlane and I. Postlethwaite, "The generalized Nyquist stability
  criterion and multivariable root loci", Int. J. Control 25 (1977) 81-127:
  with the nominal loop stable, the loop stays stable as ``tau`` grows from
  0 until a closed-loop pole first reaches the imaginary axis, at such a
  ``(w, tau)``).  :func:`common_delay_margin`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from mpadrc.controllers import LinearController
from mpadrc.errors import InputError
from mpadrc.linear._checks import frozen
from mpadrc.linear.loop import _checked_ctrl, closed_controller
from mpadrc.linear.plant import as_linearization

__all__ = [
    "BrokenLoop",
    "broken_loop",
    "SisoMargins",
    "siso_margins",
    "DiskMargin",
    "disk_margin_from_alpha",
    "MultiloopDiskMargin",
    "multiloop_disk_margin",
    "ActuatorMargins",
    "actuator_margins",
    "loop_margins",
    "margin_omega",
    "CommonDelayMargin",
    "common_delay_margin",
    "loop_delay_margin",
]


@dataclass(frozen=True, eq=False)
class BrokenLoop:
    """The loop broken at the plant input: ``x' = A x + B tau``, ``u = C x``; ``L = -C (sI - A)^-1 B``."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    n: int
    name: str = ""

    def L(self, omega) -> np.ndarray:
        """``L(j omega)``, shape ``(len(omega), n, n)``, by batched solves."""
        return _L(self.A, self.B, self.C, np.asarray(omega, dtype=float).ravel())

    def closed(self, gains=None) -> np.ndarray:
        """The closed-loop matrix with real actuator gains ``tau = diag(gains) u`` (default 1)."""
        g = np.ones(self.n) if gains is None else np.asarray(gains, dtype=float).ravel()
        return self.A + self.B @ np.diag(g) @ self.C

    def frequency_map(self, omega):
        """``L(j omega)`` as a :class:`~mpadrc.linear.frequency.FrequencyMap` (for ``sigma_plot``,
        ``frequency_map_plot``)."""
        from mpadrc.linear.frequency import _map

        w = np.asarray(omega, dtype=float).ravel()
        return _map("loop", f"{self.name} loop, continuous", w, self.L(w), "")

    def one_open(self, i: int) -> BrokenLoop:
        """Channel i broken, every other channel closed (``tau_o = u_o``)."""
        o = [k for k in range(self.n) if k != i]
        A = self.A + self.B[:, o] @ self.C[o, :]
        return BrokenLoop(
            A=frozen(A), B=frozen(self.B[:, [i]]), C=frozen(self.C[[i], :]), n=1, name=f"{self.name} loop {i}"
        )


def _L(A, B, C, w) -> np.ndarray:
    ns = A.shape[0]
    M = 1j * w[:, None, None] * np.eye(ns)[None] - A[None]
    X = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (w.size, *B.shape)))
    return -(C[None] @ X)


def broken_loop(plant, ctrl: LinearController, *, q=None, A1=None, A0=None) -> BrokenLoop:
    """Break the exact loop of :func:`mpadrc.linear.closed_loop` at the plant input.

    States ``[X, X', x_c]``; ``A = [[Ap, 0], [Bc_y Cp, Ac]]``, ``B = [Bp; 0]``,
    ``C = [Du_y Cp, Cu]`` (controller with ``u_applied = u``).  ``closed()``
    reproduces :attr:`ClosedLoop.A` exactly.  ``plant`` as in
    :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise); ``ctrl`` the controller
    (a LinearController).
    """
    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    n = lin.n
    _checked_ctrl(ctrl, n)
    Ap, Bp, _, Cp = lin.blocks()
    Ac, Bc, Cc, Dc = closed_controller(ctrl)
    nc = Ac.shape[0]
    Y = slice(0, n)
    A = np.block([[Ap, np.zeros((2 * n, nc))], [Bc[:, Y] @ Cp, Ac]])
    B = np.vstack([Bp, np.zeros((nc, n))])
    C = np.hstack([Dc[:n, Y] @ Cp, Cc[:n]])
    return BrokenLoop(A=frozen(A), B=frozen(B), C=frozen(C), n=n, name=ctrl.name)


def margin_omega(A, n_points: int = 3000, decades: float = 3.0) -> np.ndarray:
    """A log grid of ``n_points`` spanning the moduli of the eigenvalues of ``A`` and ``decades`` beyond each end."""
    ev = np.abs(np.linalg.eigvals(np.asarray(A, dtype=float)))
    ev = ev[ev > 1e-9]
    lo = float(ev.min()) if ev.size else 1.0
    hi = float(ev.max()) if ev.size else 1.0
    return np.geomspace(lo * 10.0**-decades, hi * 10.0**decades, int(n_points))


@dataclass(frozen=True)
class DiskMargin:
    """A symmetric (sigma = 0) disk margin and what it guarantees."""

    alpha: float
    gain_low: float
    gain_high: float
    phase_deg: float
    omega: float

    @property
    def gain_db(self) -> float:
        return 20.0 * math.log10(self.gain_high) if math.isfinite(self.gain_high) else math.inf


def disk_margin_from_alpha(alpha: float, omega: float = math.nan) -> DiskMargin:
    """Gain range ``[(2-a)/(2+a), (2+a)/(2-a)]`` and phase ``2 atan(a/2)`` of a symmetric disk of size
    ``a = alpha`` (Seiler et al. 2020), reached at the frequency ``omega`` (rad/s, NaN when not known)."""
    a = float(alpha)
    if a >= 2.0:
        lo, hi = 0.0, math.inf
    else:
        lo, hi = (2.0 - a) / (2.0 + a), (2.0 + a) / (2.0 - a)
    return DiskMargin(
        alpha=a, gain_low=lo, gain_high=hi, phase_deg=math.degrees(2.0 * math.atan(a / 2.0)), omega=float(omega)
    )


@dataclass(frozen=True, eq=False)
class SisoMargins:
    """Classical and disk margins of one SISO loop ``l(s)`` (negative feedback ``1 + l``).

    Attributes
    ----------
    gain_margin_upper, gain_margin_lower : float
        Smallest crossing gain above 1 (``inf`` if none), largest below 1
        (0 if none); the loop is stable for gains strictly between them.
    phase_margin_deg : float
        Smallest ``|angle(l) + 180|`` over the gain crossovers (``inf`` if
        ``|l|`` never crosses 1).
    delay_margin_s : float
        ``phase margin / crossover frequency`` at the critical crossover.
    phase_crossovers, gain_crossovers : tuple of float
        Every refined crossover frequency (rad/s).
    crossing_gains : tuple of float
        ``k = -1/l`` at every phase crossover with ``l < 0``.
    disk : DiskMargin
        Symmetric disk margin of this loop.
    omega, l : ndarray
        The grid and ``l(j omega)`` on it.
    """

    gain_margin_upper: float
    gain_margin_lower: float
    omega_gain_margin_upper: float
    omega_gain_margin_lower: float
    phase_margin_deg: float
    omega_phase_margin: float
    delay_margin_s: float
    phase_crossovers: tuple[float, ...]
    gain_crossovers: tuple[float, ...]
    crossing_gains: tuple[float, ...]
    disk: DiskMargin
    omega: np.ndarray
    l: np.ndarray

    @property
    def gain_margin_upper_db(self) -> float:
        g = self.gain_margin_upper
        return 20.0 * math.log10(g) if math.isfinite(g) else math.inf

    @property
    def gain_margin_lower_db(self) -> float:
        g = self.gain_margin_lower
        return 20.0 * math.log10(g) if g > 0 else -math.inf


def siso_margins(A, B, C, D=None, omega=None, *, sign: float = 1.0) -> SisoMargins:
    """Margins of ``l(s) = sign * (C (sI - A)^-1 B + D)`` in negative feedback ``1 + l``.

    Grid values are refined by Brent's method on the exact evaluation
    (each a linear solve) from the grid ``omega`` (rad/s; default :func:`margin_omega` of ``A``).  Use
    ``sign=-1`` for a :class:`BrokenLoop` (``l = -C (sI - A)^-1 B``).
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], 1)
    C = np.asarray(C, dtype=float).reshape(1, A.shape[0])
    d = 0.0 if D is None else float(np.asarray(D, dtype=float).ravel()[0])
    w = margin_omega(A) if omega is None else np.asarray(omega, dtype=float).ravel()
    if w.size < 2 or np.any(w <= 0) or not np.all(np.isfinite(w)):
        raise InputError("omega must hold at least 2 finite frequencies > 0")
    ns = A.shape[0]

    def lv(x: np.ndarray) -> np.ndarray:
        x = np.atleast_1d(x)
        M = 1j * x[:, None, None] * np.eye(ns)[None] - A[None]
        X = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (x.size, ns, 1)))
        return sign * ((C[None] @ X)[:, 0, 0] + d)

    def l1(x: float) -> complex:
        return complex(lv(np.array([x]))[0])

    def refine(f, a: float, b: float) -> float:
        try:
            return float(
                scipy.optimize.brentq(
                    lambda lx: f(math.exp(lx)), math.log(a), math.log(b), xtol=1e-13, rtol=1e-13, maxiter=200
                )
            )
        except ValueError:
            return 0.5 * (math.log(a) + math.log(b))

    lw = lv(w)
    # phase crossovers: Im l changes sign
    pcs, kgains = [], []
    im = lw.imag
    for k in range(w.size - 1):
        if im[k] == 0.0 or im[k] * im[k + 1] < 0.0:
            x = math.exp(refine(lambda t: l1(t).imag, w[k], w[k + 1]))
            lx = l1(x)
            pcs.append(x)
            if lx.real < 0.0:
                kgains.append((-1.0 / lx.real, x))
    gcs, phis = [], []
    mag = np.abs(lw) - 1.0
    for k in range(w.size - 1):
        if mag[k] == 0.0 or mag[k] * mag[k + 1] < 0.0:
            x = math.exp(refine(lambda t: abs(l1(t)) - 1.0, w[k], w[k + 1]))
            phi = math.degrees(np.angle(l1(x))) + 180.0
            phi = (phi + 180.0) % 360.0 - 180.0
            gcs.append(x)
            phis.append((abs(phi), x, phi))
    up = [(g, x) for g, x in kgains if g > 1.0]
    lo = [(g, x) for g, x in kgains if g < 1.0]
    gmu, wu = min(up) if up else (math.inf, math.nan)
    gml, wl = max(lo) if lo else (0.0, math.nan)
    if phis:
        pm, wp, _ = min(phis)
        # a delay tau lags the phase by omega tau: the loop first reaches -1 at the crossover where
        # (signed phase margin mod 2 pi) / omega is least, not necessarily at the smallest |phase margin|
        dm = min((math.radians(ph) % (2.0 * math.pi)) / x for _, x, ph in phis)
    else:
        pm, wp, dm = math.inf, math.nan, math.inf
    Sm = np.abs(1.0 / (1.0 + lw) - 0.5)
    j = int(np.argmax(Sm))
    # refine the peak of |S - 1/2| by a bounded search around the grid maximum
    a, b = w[max(j - 1, 0)], w[min(j + 1, w.size - 1)]
    if b > a:
        res = scipy.optimize.minimize_scalar(
            lambda t: -abs(1.0 / (1.0 + l1(math.exp(t))) - 0.5),
            bounds=(math.log(a), math.log(b)),
            method="bounded",
            options={"xatol": 1e-10},
        )
        peak, wpk = max((float(Sm[j]), float(w[j])), (-float(res.fun), math.exp(res.x)))
    else:
        peak, wpk = float(Sm[j]), float(w[j])
    disk = disk_margin_from_alpha(1.0 / peak if peak > 0 else math.inf, wpk)
    return SisoMargins(
        gain_margin_upper=float(gmu),
        gain_margin_lower=float(gml),
        omega_gain_margin_upper=float(wu),
        omega_gain_margin_lower=float(wl),
        phase_margin_deg=float(pm),
        omega_phase_margin=float(wp),
        delay_margin_s=float(dm),
        phase_crossovers=tuple(pcs),
        gain_crossovers=tuple(gcs),
        crossing_gains=tuple(g for g, _ in kgains),
        disk=disk,
        omega=frozen(w),
        l=frozen(lw, complex),
    )


def _perron_bound(M: np.ndarray) -> np.ndarray:
    """Batched cheap upper bounds on ``mu``: ``sigma_max(D M D^-1)`` with Perron (Osborne-type) scalings.

    ``M`` has shape ``(N, n, n)``.  ``D = diag(sqrt(u / v))`` from the right and left Perron vectors
    ``v``, ``u`` of ``|M|`` (Safonov 1982; Packard & Doyle 1993, section 9); any positive diagonal ``D`` gives an
    upper bound, so the result bounds ``mu`` whatever the quality of the scaling.  Never above ``sigma_max(M)``.
    """
    N, n = M.shape[0], M.shape[1]
    sig = np.linalg.svd(M, compute_uv=False)[:, 0]
    if n == 1:
        return sig
    absM = np.abs(M)
    absM = absM + 1e-12 * np.max(absM, axis=(1, 2), keepdims=True) + 1e-300
    out = sig.copy()
    try:
        ev, V = np.linalg.eig(absM)
        evl, U = np.linalg.eig(np.swapaxes(absM, 1, 2))
    except np.linalg.LinAlgError:
        return out
    idx = np.arange(N)
    v = np.abs(V[idx, :, np.argmax(ev.real, axis=1)])
    u = np.abs(U[idx, :, np.argmax(evl.real, axis=1)])
    ok = np.all(v > 0, axis=1) & np.all(u > 0, axis=1) & np.all(np.isfinite(v), axis=1) & np.all(np.isfinite(u), axis=1)
    if np.any(ok):
        d = np.sqrt(u[ok] / v[ok])
        d = d / d[:, :1]
        Ms = d[:, :, None] * M[ok] / d[:, None, :]
        out[ok] = np.minimum(sig[ok], np.linalg.svd(Ms, compute_uv=False)[:, 0])
    return out


def _mu_upper(M: np.ndarray) -> float:
    """``min_D sigma_max(D M D^-1)`` over positive diagonal ``D`` (complex scalar blocks).

    ``log sigma_max(e^X M e^-X)`` is convex in the diagonal ``X`` (Sezginer & Overton 1990), so a local
    search finds the global minimum; the search starts from the Perron scaling and the identity, and
    whatever it returns is an upper bound on ``mu`` (it is attained by some ``D``).  For ``n = 2`` the
    one-dimensional problem is solved by a bounded scalar search; for ``n >= 3`` by Nelder-Mead.
    """
    n = M.shape[0]
    if n == 1:
        return float(abs(M[0, 0]))
    absM = np.abs(M)
    # Perron start: D from the Perron vectors of |M| (Osborne-type scaling)
    x0 = np.zeros(n - 1)
    try:
        ev, V = np.linalg.eig(absM + 1e-300)
        v = np.abs(V[:, int(np.argmax(ev.real))])
        evl, U = np.linalg.eig(absM.T + 1e-300)
        u = np.abs(U[:, int(np.argmax(evl.real))])
        if np.all(v > 0) and np.all(u > 0):
            dd = np.sqrt(u / v)
            x0 = np.log(dd[1:] / dd[0])
    except np.linalg.LinAlgError:
        pass

    def f(x: np.ndarray) -> float:
        dd = np.exp(np.concatenate([[0.0], np.atleast_1d(x)]))
        return float(np.linalg.norm(dd[:, None] * M / dd[None, :], 2))

    best = min(f(x0), f(np.zeros(n - 1)))
    if n == 2:
        c = float(x0[0])
        r = scipy.optimize.minimize_scalar(
            lambda t: f(np.array([t])), bounds=(c - 30.0, c + 30.0), method="bounded", options={"xatol": 1e-10}
        )
        return float(min(best, r.fun))
    res = scipy.optimize.minimize(
        f, x0, method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-12 * max(best, 1e-300), "maxiter": 2000}
    )
    return float(min(best, res.fun))


@dataclass(frozen=True, eq=False)
class MultiloopDiskMargin:
    """Multiloop (simultaneous, independent) and unstructured disk margins of a MIMO loop.

    Attributes
    ----------
    structured : DiskMargin
        ``alpha = 1 / max_w mu_upper(S - I/2)`` (D-scaled bound; equal to ``mu`` for n <= 3).
    unstructured : DiskMargin
        ``alpha = 1 / max_w sigma_max(S - I/2)``.
    omega, mu, sigma : ndarray
        Grid; per frequency an upper bound on ``mu`` (the optimised D-scaled bound where the search
        refined it, the cheap Perron-scaled bound elsewhere: no larger than the structured peak there)
        and ``sigma_max``.
    refined : int
        How many grid frequencies the search had to optimise before no unrefined bound exceeded the
        best ``mu`` found.
    """

    structured: DiskMargin
    unstructured: DiskMargin
    omega: np.ndarray
    mu: np.ndarray
    sigma: np.ndarray
    refined: int = 0


def _M_of(L: np.ndarray) -> np.ndarray:
    n = L.shape[-1]
    eye = np.eye(n)
    return np.linalg.solve(eye + L, eye.astype(complex)) - 0.5 * eye


def multiloop_disk_margin(L: np.ndarray, omega: np.ndarray, *, mu_points: int = 200, L_fn=None) -> MultiloopDiskMargin:
    """Disk margins from ``L(j omega)`` (shape ``(N, n, n)``) on a grid (Seiler, Packard & Gahinet 2020).

    The structured value is ``max_w mu(S - I/2)`` over the grid, found by a branch-and-bound search
    that is sound on the grid:

    1. every frequency gets a cheap upper bound ``b_k`` on ``mu`` (``sigma_max`` and the Perron-scaled
       ``sigma_max``, batched) and a lower bound ``max_i |M_ii|``;
    2. frequencies are optimised (``min_D sigma_max(D M D^-1)``), ``mu_points`` at a time in
       decreasing order of ``b_k``, until no unoptimised ``b_k`` exceeds the largest optimised value.

    Hence the returned peak equals the largest optimised D-scaled bound over *all* grid frequencies,
    as if every one had been optimised (a frequency left out cannot raise it: its own bound is lower).

    What is exact and what is a bound:

    * at each grid frequency, for ``n <= 3`` the D-scaled bound *is* ``mu`` for complex scalar blocks
      (Doyle 1982; Packard & Doyle 1993, ``2S + F <= 3``); its minimisation is convex, so the value is
      exact to the optimiser's tolerance (about 1e-9 relative).  For ``n > 3`` it is an upper bound on
      ``mu``, so the structured margin is a guaranteed *lower* bound on the true multiloop margin;
    * over frequency, the peak is the grid maximum, refined between the neighbouring grid points by a
      bounded scalar search when ``L_fn`` is given.  A peak narrower than the grid spacing elsewhere can
      be missed: the grid is not a certificate, so use a grid fine enough for the loop's resonances.

    Parameters
    ----------
    L : ndarray
        ``L(j omega)``, shape ``(N, n, n)``.
    omega : ndarray
        The ``N`` grid frequencies (rad/s), increasing.
    mu_points : int
        Frequencies optimised per round of the search (a batch size; the search continues until it is
        sound whatever this is).
    L_fn : callable, optional
        ``omega array -> L(j omega)``, for refining the peaks of ``mu`` and ``sigma_max`` off the grid.

    Returns
    -------
    MultiloopDiskMargin
    """
    L = np.asarray(L, dtype=complex)
    w = np.asarray(omega, dtype=float).ravel()
    if L.ndim != 3 or L.shape[0] != w.size or L.shape[1] != L.shape[2]:
        raise InputError(f"L must have shape (len(omega), n, n), got {L.shape} for {w.size} frequencies")
    if int(mu_points) < 1:
        raise InputError(f"mu_points must be >= 1, got {mu_points}")
    n = L.shape[1]
    eye = np.eye(n)[None]
    S = np.linalg.solve(eye + L, np.broadcast_to(eye, L.shape).astype(complex))
    M = S - 0.5 * eye
    sig = np.linalg.svd(M, compute_uv=False)[:, 0]
    diag_max = np.max(np.abs(np.diagonal(M, axis1=1, axis2=2)), axis=1)
    mu = np.maximum(_perron_bound(M), diag_max)  # upper bound on mu everywhere (diag_max <= mu <= it)
    done = np.zeros(w.size, dtype=bool)
    best, kbest = float(np.max(diag_max)), int(np.argmax(diag_max))  # lower bound: mu >= |M_ii|
    order = np.argsort(-mu, kind="stable")
    pos = 0
    batch = int(mu_points)
    while pos < order.size and mu[order[pos]] > best * (1.0 + 1e-12):
        for k in order[pos : pos + batch]:
            k = int(k)
            if mu[k] <= best:
                continue
            v = min(float(mu[k]), max(_mu_upper(M[k]), float(diag_max[k])))
            mu[k] = v
            done[k] = True
            if v > best:
                best, kbest = v, k
        pos += batch
    ks, ku = kbest, int(np.argmax(sig))
    mu_pk, w_mu = float(mu[ks]), float(w[ks])
    sg_pk, w_sg = float(sig[ku]), float(w[ku])
    if L_fn is not None:

        def mu_at(x: float) -> float:
            Mx = _M_of(np.asarray(L_fn(np.array([x])))[0])
            return max(_mu_upper(Mx), float(np.max(np.abs(np.diag(Mx)))))

        def sg_at(x: float) -> float:
            return float(np.linalg.norm(_M_of(np.asarray(L_fn(np.array([x])))[0]), 2))

        for fn, k in ((mu_at, ks), (sg_at, ku)):
            a, b = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
            if b > a:
                r = scipy.optimize.minimize_scalar(
                    lambda t, fn=fn: -fn(math.exp(t)),
                    bounds=(math.log(a), math.log(b)),
                    method="bounded",
                    options={"xatol": 1e-10},
                )
                if fn is mu_at and -r.fun > mu_pk:
                    mu_pk, w_mu = float(-r.fun), math.exp(r.x)
                if fn is sg_at and -r.fun > sg_pk:
                    sg_pk, w_sg = float(-r.fun), math.exp(r.x)
    return MultiloopDiskMargin(
        structured=disk_margin_from_alpha(1.0 / mu_pk, w_mu),
        unstructured=disk_margin_from_alpha(1.0 / max(sg_pk, mu_pk), w_sg),
        omega=frozen(w),
        mu=frozen(mu),
        sigma=frozen(sig),
        refined=int(np.count_nonzero(done)),
    )


@dataclass(frozen=True, eq=False)
class ActuatorMargins:
    """Loop-at-a-time margins at each actuator and the multiloop disk margin.

    Attributes
    ----------
    loops : tuple of SisoMargins
        One per actuator (others closed).
    multiloop : MultiloopDiskMargin
    stable : bool
        The nominal closed loop is stable (margins are meaningless otherwise).
    max_real_part : float
        Of the nominal closed loop.
    controller : str
    """

    loops: tuple[SisoMargins, ...]
    multiloop: MultiloopDiskMargin
    stable: bool
    max_real_part: float
    controller: str

    def summary(self) -> dict:
        """Plain numbers (JSON-ready; ``inf`` kept as float)."""
        return {
            "stable": self.stable,
            "max_real_part": self.max_real_part,
            "loops": [
                {
                    "gain_margin_upper": m.gain_margin_upper,
                    "gain_margin_lower": m.gain_margin_lower,
                    "phase_margin_deg": m.phase_margin_deg,
                    "omega_phase_margin": m.omega_phase_margin,
                    "delay_margin_s": m.delay_margin_s,
                    "disk_alpha": m.disk.alpha,
                    "disk_gain_low": m.disk.gain_low,
                    "disk_gain_high": m.disk.gain_high,
                    "disk_phase_deg": m.disk.phase_deg,
                }
                for m in self.loops
            ],
            "multiloop_disk_alpha": self.multiloop.structured.alpha,
            "multiloop_disk_gain": [self.multiloop.structured.gain_low, self.multiloop.structured.gain_high],
            "multiloop_disk_phase_deg": self.multiloop.structured.phase_deg,
            "unstructured_disk_alpha": self.multiloop.unstructured.alpha,
        }


def loop_margins(loop: BrokenLoop, omega=None, *, mu_points: int = 200) -> ActuatorMargins:
    """Margins of a :class:`BrokenLoop` (any negative-feedback loop ``I + L`` in state space).

    ``omega``: frequencies in rad/s (default :func:`margin_omega` of the closed loop); ``mu_points`` as in
    :func:`multiloop_disk_margin`.
    """
    w = margin_omega(loop.closed()) if omega is None else np.asarray(omega, dtype=float).ravel()
    loops = tuple(
        siso_margins(lp.A, lp.B, lp.C, omega=w, sign=-1.0) for lp in (loop.one_open(i) for i in range(loop.n))
    )
    ml = multiloop_disk_margin(loop.L(w), w, mu_points=mu_points, L_fn=loop.L)
    # mu >= |M_ii| at every frequency, so the multiloop margin never exceeds a loop-at-a-time
    # disk margin; enforce it against the loops' refined (off-grid) peaks as well.
    a_loop = min(lp.disk.alpha for lp in loops)
    if ml.structured.alpha > a_loop:
        j = int(np.argmin([lp.disk.alpha for lp in loops]))
        ml = MultiloopDiskMargin(
            structured=disk_margin_from_alpha(a_loop, loops[j].disk.omega),
            unstructured=ml.unstructured
            if ml.unstructured.alpha <= a_loop
            else disk_margin_from_alpha(a_loop, loops[j].disk.omega),
            omega=ml.omega,
            mu=ml.mu,
            sigma=ml.sigma,
            refined=ml.refined,
        )
    mr = float(np.max(np.linalg.eigvals(loop.closed()).real))
    return ActuatorMargins(loops=loops, multiloop=ml, stable=bool(mr < 0.0), max_real_part=mr, controller=loop.name)


def actuator_margins(
    plant, ctrl: LinearController, *, omega=None, mu_points: int = 200, q=None, A1=None, A0=None
) -> ActuatorMargins:
    """Loop-at-a-time and multiloop disk margins of the exact loop at the plant input.

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        See :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise).
    ctrl : LinearController
        The controller.
    omega : array, optional
        Frequencies in rad/s (default :func:`margin_omega` of the loop).
    mu_points : int
        As in :func:`multiloop_disk_margin`.

    Examples
    --------
    >>> from mpadrc.controllers import mp_adrc
    >>> m = actuator_margins([[1000.0]], mp_adrc(80.0, 3e4, 0.3, n=1))
    >>> m.stable, m.loops[0].gain_margin_upper > 1.0
    (True, True)
    """
    return loop_margins(broken_loop(plant, ctrl, q=q, A1=A1, A0=A0), omega, mu_points=mu_points)


@dataclass(frozen=True, eq=False)
class CommonDelayMargin:
    """The delay margin of a loop for one delay common to every actuator (module docstring).

    Attributes
    ----------
    tau_s : float
        The smallest destabilising common delay, s (``inf`` if no eigenvalue of ``L(j w)`` reaches modulus 1
        on the grid; 0 if the nominal loop is not stable: no delay is tolerated).
    omega : float
        The frequency (rad/s) at which the loop reaches ``-1`` at ``tau_s`` (nan if none).
    crossings : tuple of (float, float)
        Every ``(w, tau)`` found: a refined frequency where an eigenvalue of ``L(j w)`` has modulus 1 and the
        smallest delay that puts it at ``-1``.
    stable : bool
        The nominal (undelayed) loop's floating-point estimate: every pole in the open LHP.
    """

    tau_s: float
    omega: float
    crossings: tuple[tuple[float, float], ...]
    stable: bool


def loop_delay_margin(loop: BrokenLoop, omega=None) -> CommonDelayMargin:
    """The common delay margin of a :class:`BrokenLoop` (module docstring).

    The unit-modulus crossings are found on the grid ``omega`` (rad/s; default :func:`margin_omega` of the closed
    loop) for each order statistic of the eigenvalue moduli: ``s_k(w)``, the k-th smallest ``|lambda_i(L(j w))|``,
    is a continuous function of ``w`` whatever the eigenvalues' order (no tracking of which is which), and an
    eigenvalue crosses the unit circle exactly where some ``s_k`` crosses 1.  Each sign change of ``s_k - 1`` is
    refined by Brent's method on the exact evaluation.  So two eigenvalues crossing in the same direction within
    one grid step are both found (the product of ``|lambda_i| - 1`` would cancel them: a loop whose axes are
    nearly alike, as ``beta0_i = k / B_ii`` makes them, did); crossings of opposite directions within one step,
    or a tangency, can still escape the grid, as the loop-at-a-time crossovers of :func:`siso_margins` can.  A
    floating-point estimate, not a proved bound: :func:`mpadrc.linear.max_stable_delay` proves the sampled
    loop's.
    """
    w = margin_omega(loop.closed()) if omega is None else np.asarray(omega, dtype=float).ravel()
    if w.size < 2 or np.any(w <= 0) or not np.all(np.isfinite(w)):
        raise InputError("omega must hold at least 2 finite frequencies > 0")
    stable = bool(np.max(np.linalg.eigvals(loop.closed()).real) < 0.0) if loop.A.size else True

    def lam(x: np.ndarray) -> np.ndarray:
        return np.linalg.eigvals(loop.L(np.atleast_1d(x)))

    def s_k(x: float, k: int) -> float:
        return float(np.sort(np.abs(lam(np.array([x]))[0]))[k] - 1.0)

    vals = np.sort(np.abs(lam(w)), axis=1) - 1.0  # (len(w), n): the order statistics less 1
    crossings: list[tuple[float, float]] = []
    for k in range(vals.shape[1]):
        for i in range(w.size - 1):
            if vals[i, k] == 0.0 or vals[i, k] * vals[i + 1, k] < 0.0:
                try:
                    lx = scipy.optimize.brentq(
                        lambda t, k=k: s_k(math.exp(t), k), math.log(w[i]), math.log(w[i + 1]), xtol=1e-13, rtol=1e-13
                    )
                except ValueError:
                    lx = math.log(w[i])
                x = math.exp(lx)
                ev = lam(np.array([x]))[0]
                z = ev[np.argmin(np.abs(np.abs(ev) - 1.0))]
                crossings.append((x, (float(np.angle(z)) + math.pi) % (2.0 * math.pi) / x))
    crossings.sort()
    if not stable:
        return CommonDelayMargin(tau_s=0.0, omega=math.nan, crossings=tuple(crossings), stable=False)
    if not crossings:
        return CommonDelayMargin(tau_s=math.inf, omega=math.nan, crossings=(), stable=True)
    wc, tau = min(crossings, key=lambda c: c[1])
    return CommonDelayMargin(tau_s=float(tau), omega=float(wc), crossings=tuple(crossings), stable=True)


def common_delay_margin(plant, ctrl: LinearController, *, omega=None, q=None, A1=None, A0=None) -> CommonDelayMargin:
    """The delay margin of the exact loop for one delay common to every actuator (module docstring), s.

    The continuous counterpart of :func:`mpadrc.linear.max_stable_delay` (which is the sampled loop's, in
    samples): ``max_stable_delay(...).delay_max * Ts`` tends to it as ``Ts`` goes to 0.

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        See :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise).
    ctrl : LinearController
        The controller; its own copy of the applied torque is not delayed (:func:`broken_loop`).
    omega : array, optional
        Frequencies in rad/s (default :func:`margin_omega` of the loop).

    Examples
    --------
    >>> from mpadrc.controllers import mp_adrc
    >>> m = common_delay_margin([[1400.0]], mp_adrc(80.0, 3e4, 10.0, n=1))
    >>> m.stable, 2e-5 < m.tau_s < 5e-5
    (True, True)
    """
    return loop_delay_margin(broken_loop(plant, ctrl, q=q, A1=A1, A0=A0), omega)
