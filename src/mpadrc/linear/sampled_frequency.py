"""The sampled-data loop broken at the plant input, in the frequency domain up to the Nyquist frequency.

The loop of :mod:`mpadrc.linear.sampled` (ZOH plant, ZOH-discretized controller, a computational delay of
``d`` samples) broken where :mod:`mpadrc.linear.margins` breaks the continuous one: between the controller's
output ``u[k]`` (its own copy ``u_applied = u[k]`` kept inside it) and what enters the delay line and the
hold, ``v[k]``.  States ``[x_p, x_c, z_1 .. z_L]`` as in :func:`mpadrc.linear.sampled.delayed_loop_matrix`::

    x[k+1] = A x[k] + B v[k],   u[k] = C x[k],   loop closed by v = u

with ``L(z) = -C (z I - A)^-1 B`` so that the loop is ``I + L`` (the sign of :class:`BrokenLoop`), evaluated
at ``z = e^(j omega Ts)``, ``0 < omega < pi / Ts``.  ``A + B C`` is the sampled loop matrix.

Loop-at-a-time margins (:func:`sampled_margins`): the bilinear map ``s = (2/Ts)(z - 1)/(z + 1)`` takes the
unit circle onto the imaginary axis (``nu = (2/Ts) tan(omega Ts / 2)``) and leaves every value of ``L``
where it is (G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*, 3rd ed., Sec.
6.3.2, the bilinear transform), so the gain and phase margins of the discrete loop are those of the
continuous-time system ``(2/Ts)(A - I)(A + I)^-1, ...`` computed by :func:`mpadrc.linear.margins.siso_margins`, its
crossover frequencies mapped back by ``omega = (2/Ts) atan(nu Ts / 2)``.  The delay margin in samples,
``phase / (omega Ts)``, is that of an integer delay ``z^-d`` added at the break point; a fractional delay
is not ``e^(-j omega f Ts)`` for a sampled plant (the modified z-transform), so the exact margin in delay
is :func:`mpadrc.linear.max_stable_delay`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mpadrc.controllers import LinearController
from mpadrc.errors import InputError
from mpadrc.linear._checks import frozen, positive
from mpadrc.linear.margins import SisoMargins, siso_margins
from mpadrc.linear.plant import as_linearization
from mpadrc.linear.sampled import _checked_delay, _pow2_near_inverse, check_resolvable, delayed_pieces, loop_pieces

__all__ = ["SampledBrokenLoop", "sampled_broken_loop", "broken_from_pieces", "SampledMargins", "sampled_margins"]


@dataclass(frozen=True, eq=False)
class SampledBrokenLoop:
    """The sampled loop broken at the plant input: ``x+ = A x + B v``, ``u = C x``; ``L = -C (zI - A)^-1 B``.

    Attributes
    ----------
    A, B, C : ndarray
    n : int
        Actuators.
    Ts : float
        Sample period, s.
    delay : float
        Computational delay, samples.
    name : str
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    n: int
    Ts: float
    delay: float = 0.0
    name: str = ""

    @property
    def nyquist(self) -> float:
        """``pi / Ts``, rad/s."""
        return math.pi / self.Ts

    def L(self, omega) -> np.ndarray:
        """``L(e^(j omega Ts))``, shape ``(len(omega), n, n)``, by batched solves; ``omega`` in rad/s."""
        w = np.asarray(omega, dtype=float).ravel()
        z = np.exp(1j * w * self.Ts)
        M = z[:, None, None] * np.eye(self.A.shape[0])[None] - self.A[None]
        X = np.linalg.solve(M, np.broadcast_to(self.B.astype(complex), (w.size, *self.B.shape)))
        return -(self.C[None] @ X)

    def sigma(self, omega) -> np.ndarray:
        """Singular values of ``L(e^(j omega Ts))``, shape ``(len(omega), n)``, largest first."""
        return np.linalg.svd(self.L(omega), compute_uv=False)

    def frequency_map(self, omega=None):
        """``L(e^(j omega Ts))`` as a :class:`~mpadrc.linear.frequency.FrequencyMap` up to Nyquist (default
        :meth:`default_omega`), for ``sigma_plot`` and ``frequency_map_plot`` beside the continuous loop's."""
        from mpadrc.linear.frequency import _map

        w = self.default_omega() if omega is None else np.asarray(omega, dtype=float).ravel()
        if np.any(w <= 0) or np.any(w >= self.nyquist):
            raise InputError(f"omega must lie in (0, pi/Ts) = (0, {self.nyquist:.4g}) rad/s")
        late = f", output {self.delay:g} samples late" if self.delay else ""
        return _map("loop_sampled", f"{self.name} loop, sampled at Ts = {self.Ts:g} s{late}", w, self.L(w), "")

    def closed(self) -> np.ndarray:
        """The loop matrix ``A + B C`` (``v = u``)."""
        return self.A + self.B @ self.C

    def one_open(self, i: int) -> SampledBrokenLoop:
        """Channel ``i`` broken, every other channel closed (``v_o = u_o``)."""
        o = [k for k in range(self.n) if k != i]
        return SampledBrokenLoop(
            A=frozen(self.A + self.B[:, o] @ self.C[o, :]),
            B=frozen(self.B[:, [i]]),
            C=frozen(self.C[[i], :]),
            n=1,
            Ts=self.Ts,
            delay=self.delay,
            name=f"{self.name} loop {i}",
        )

    def default_omega(self, n_points: int = 2000) -> np.ndarray:
        """A log grid of ``n_points`` from three decades below the slowest mode (``|ln z| / Ts``) to just below
        Nyquist."""
        ev = np.linalg.eigvals(self.closed())
        rates = np.abs(np.log(ev[np.abs(ev) > 0])) / self.Ts
        rates = rates[rates > 0]
        lo = float(rates.min()) * 1e-3 if rates.size else self.nyquist * 1e-6
        return np.geomspace(min(lo, self.nyquist * 1e-3), self.nyquist * (1.0 - 1e-6), int(n_points))


def broken_from_pieces(
    Phi, Gam0, Gam1, m: int, Cp, Ad, Bd_y, Bd_ua, Cu, Du_y, *, Ts: float, delay: float, scale: float = 1.0, name=""
) -> SampledBrokenLoop:
    """The broken loop of the pieces of :func:`mpadrc.linear.sampled.delayed_loop_matrix` (same states, same
    ``scale`` of the delay line): ``v[k]`` replaces ``u[k]`` where it enters the plant and the delay line,
    the controller keeps its own ``u[k]``.

    ``Phi, Gam0, Gam1, m, Cp, Ad, Bd_y, Bd_ua, Cu, Du_y`` are the pieces
    :func:`mpadrc.linear.sampled.delayed_pieces` returns (for ``Ts`` and ``delay``); ``name`` labels the loop."""
    Phi, Gam0, Gam1, Cp, Ad, Bd_y, Bd_ua, Cu, Du_y = loop_pieces(Phi, Gam0, Gam1, Cp, Ad, Bd_y, Bd_ua, Cu, Du_y)
    ns, n = Gam0.shape
    nc = Ad.shape[0]
    two = bool(np.any(Gam1 != 0.0))
    m = int(m)
    L = m + (1 if two else 0)
    N = ns + nc + L * n
    z0 = ns + nc
    C = np.zeros((n, N))
    C[:, :ns] = Du_y @ Cp
    C[:, ns:z0] = Cu
    A = np.zeros((N, N))
    B = np.zeros((N, n))
    A[:ns, :ns] = Phi
    for j, G in ((m, Gam0), (m + 1, Gam1 if two else None)):
        if G is None:
            continue
        if j == 0:
            B[:ns] += G
        else:
            A[:ns, z0 + (j - 1) * n : z0 + j * n] += scale * G
    A[ns:z0, :ns] = Bd_y @ Cp
    A[ns:z0, ns:z0] = Ad
    A[ns:z0] += Bd_ua @ C
    if L:
        B[z0 : z0 + n] = np.eye(n) / scale
        for i in range(1, L):
            A[z0 + i * n : z0 + (i + 1) * n, z0 + (i - 1) * n : z0 + i * n] = np.eye(n)
    return SampledBrokenLoop(
        A=frozen(A), B=frozen(B), C=frozen(C), n=n, Ts=positive(Ts, "Ts"), delay=float(delay), name=name
    )


def sampled_broken_loop(
    plant, ctrl: LinearController, *, Ts: float, delay: float = 0.0, q=None, A1=None, A0=None
) -> SampledBrokenLoop:
    """Break the sampled loop of :func:`mpadrc.linear.sampled_loop` (``Ts``, ``delay``) at the plant input.

    ``closed()`` has the spectrum of ``sampled_loop(...).A`` (the same matrix, state for state).  ``plant`` as in
    :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise), ``ctrl`` any controller.
    """
    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    Ts = positive(Ts, "Ts")
    if ctrl.n != lin.n:
        raise InputError(f"ctrl has {ctrl.n} axes but the plant has {lin.n}")
    delay = _checked_delay(delay, lin.n)
    check_resolvable(Ts, float(np.max(np.abs(np.linalg.eigvals(ctrl.A)))) if ctrl.n_states else 0.0)
    pieces = delayed_pieces(lin, ctrl, Ts, delay)
    G0, G1 = pieces[1], pieces[2]
    scale = _pow2_near_inverse(float(np.max(np.abs(G0 + G1)))) if delay else 1.0
    return broken_from_pieces(
        *pieces,
        Ts=Ts,
        delay=delay,
        scale=scale,
        name=ctrl.name,
    )


@dataclass(frozen=True, eq=False)
class SampledMargins:
    """Loop-at-a-time margins of one actuator of a sampled loop (module docstring).

    Attributes
    ----------
    gain_margin_upper, gain_margin_lower : float
        As :class:`mpadrc.linear.margins.SisoMargins` (the values of ``L`` are the bilinear image's).
    phase_margin_deg : float
    omega_phase_margin : float
        The critical gain crossover, rad/s (below ``pi / Ts``).
    gain_crossovers, phase_crossovers : tuple of float
        rad/s.
    delay_margin_samples : float
        The smallest integer-delay-equivalent ``(phase mod 2 pi) / (omega Ts)`` over the gain crossovers.
    continuous_equivalent : SisoMargins
        The bilinear image's margins (its frequencies are the warped ``nu``).
    """

    gain_margin_upper: float
    gain_margin_lower: float
    phase_margin_deg: float
    omega_phase_margin: float
    gain_crossovers: tuple[float, ...]
    phase_crossovers: tuple[float, ...]
    delay_margin_samples: float
    continuous_equivalent: SisoMargins


def _unwarp(nu: float, Ts: float) -> float:
    return 2.0 / Ts * math.atan(nu * Ts / 2.0) if math.isfinite(nu) else nu


def _siso_sampled_margins(lp: SampledBrokenLoop, n_points: int) -> SampledMargins:
    """Margins of a one-channel :class:`SampledBrokenLoop` through its bilinear image (module docstring)."""
    Ts = lp.Ts
    N = lp.A.shape[0]
    I = np.eye(N)
    P = lp.A + I
    if np.linalg.cond(P) > 1e12:
        raise InputError("the sampled loop has a mode at z = -1: the bilinear image is not defined")
    Pi = np.linalg.inv(P)
    # z = (1 + s h)/(1 - s h), h = Ts/2: C (zI - A)^-1 B = Cc (sI - Ac)^-1 Bc + Dc with P = I + A,
    # Ac = (2/Ts) P^-1 (A - I), Bc = (2/sqrt(Ts)) P^-1 B, Cc = (2/sqrt(Ts)) C P^-1, Dc = -C P^-1 B
    Ac = 2.0 / Ts * Pi @ (lp.A - I)
    Bc = 2.0 / math.sqrt(Ts) * Pi @ lp.B
    Cc = 2.0 / math.sqrt(Ts) * lp.C @ Pi
    Dc = -float((lp.C @ Pi @ lp.B)[0, 0])
    nu = 2.0 / Ts * np.tan(lp.default_omega(n_points) * Ts / 2.0)
    ce = siso_margins(Ac, Bc, Cc, Dc, omega=nu, sign=-1.0)

    def lval(nu_x: float) -> complex:
        x = np.linalg.solve(1j * nu_x * np.eye(N) - Ac, Bc)
        return complex(-((Cc @ x)[0, 0] + Dc))

    dms = []
    for x in ce.gain_crossovers:
        phi = (float(np.angle(lval(x))) + math.pi) % (2.0 * math.pi)
        dms.append(phi / (_unwarp(x, Ts) * Ts))
    return SampledMargins(
        gain_margin_upper=ce.gain_margin_upper,
        gain_margin_lower=ce.gain_margin_lower,
        phase_margin_deg=ce.phase_margin_deg,
        omega_phase_margin=_unwarp(ce.omega_phase_margin, Ts),
        gain_crossovers=tuple(_unwarp(x, Ts) for x in ce.gain_crossovers),
        phase_crossovers=tuple(_unwarp(x, Ts) for x in ce.phase_crossovers),
        delay_margin_samples=min(dms) if dms else math.inf,
        continuous_equivalent=ce,
    )


def sampled_margins(loop: SampledBrokenLoop, *, n_points: int = 3000) -> tuple[SampledMargins, ...]:
    """Loop-at-a-time margins at each actuator of a :class:`SampledBrokenLoop` (others closed).

    Parameters
    ----------
    loop : SampledBrokenLoop
        From :func:`sampled_broken_loop`.
    n_points : int
        Grid points up to Nyquist (mapped to the bilinear image's frequencies).
    """
    return tuple(_siso_sampled_margins(loop.one_open(i), int(n_points)) for i in range(loop.n))
