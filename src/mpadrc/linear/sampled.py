"""The sampled-data loop: exactly discretized plant, ZOH-discretized controller, sampling at k Ts.

At the instants ``t_k = k Ts`` the controller reads ``y[k] = X(t_k)``, steps
its ZOH discretization (:meth:`LinearController.discretize`, inputs held over
the period) and outputs ``u[k]``, which a zero-order hold applies to the
plant over ``[t_k, t_k+1)``; the applied torque fed back to the controller is
that same held ``u[k]`` (no saturation).  The plant of Eq. (21) is
discretized exactly for a held torque: ``Phi = e^(Ap Ts)``,
``Gamma = int_0^Ts e^(Ap t) dt Bp`` (matrix exponential of the augmented
matrix).  Closed loop, states ``[x_p, x_c]``::

    x_p[k+1] = (Phi + Gamma Du_y Cp) x_p[k] + Gamma Cu x_c[k]
    x_c[k+1] = (Bd_y + Bd_ua Du_y) Cp x_p[k] + (Ad + Bd_ua Cu) x_c[k]

Stability: spectral radius < 1.  :func:`max_stable_Ts` does not assume the
stable set of Ts is an interval: it scans a logarithmic grid, bisects every
stable/unstable transition, and reports them all; ``Ts_max`` is the first
loss of stability from small Ts.

Computational delay (``delay = d`` samples, ``d >= 0`` real): the output
``u[k]``, computed from ``y[k] = X(t_k)``, is applied by the hold from
``t_k + d Ts`` to ``t_k+1 + d Ts``; the controller's own ``u_applied`` is the
``u[k]`` it computed (it does not know the delay).  With ``d = m + f``
(``m`` integer, ``0 <= f < 1``) the plant sees ``u[k-m-1]`` for ``f Ts`` and
then ``u[k-m]`` for ``(1 - f) Ts`` of ``[t_k, t_k+1)``, so (the modified
z-transform: K. J. Astrom and B. Wittenmark, *Computer-Controlled Systems*,
3rd ed., Prentice Hall 1997, Sec. 2.3, "Systems with time delay")::

    x_p[k+1] = Phi x_p[k] + Gamma0 u[k-m] + Gamma1 u[k-m-1]
    Gamma0 = int_0^((1-f) Ts) e^(Ap s) ds Bp
    Gamma1 = e^(Ap (1-f) Ts) int_0^(f Ts) e^(Ap s) ds Bp

and the past outputs ``u[k-1] .. u[k-ceil(d)]`` join the state as a delay
line.  :func:`max_stable_delay` scans ``d`` as :func:`max_stable_Ts` scans
``Ts``.  ``d = 0`` is the loop above, matrix for matrix.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from mpadrc.controllers import LinearController, SampledESOWarning
from mpadrc.errors import InputError
from mpadrc.linear._checks import frozen, positive
from mpadrc.linear._scan import scan_intervals
from mpadrc.linear.decision import Decision
from mpadrc.linear.lyapunov import stability_decision
from mpadrc.linear.plant import as_linearization
from mpadrc.plants.protocol import Linearization

__all__ = [
    "SampledLoop",
    "sampled_loop",
    "SampledLimit",
    "max_stable_Ts",
    "DelayLimit",
    "max_stable_delay",
    "delayed_hold",
    "delayed_pieces",
    "MAX_DELAY_STATES",
    "SCAN_DELAY_STATES",
    "delay_margin_summary",
]


@dataclass(frozen=True, eq=False)
class SampledLoop:
    """The sampled-data closed loop at period ``Ts``, with a computational delay of ``delay`` samples.

    Attributes
    ----------
    Ts : float
        Sample period, s.
    A : ndarray
        The loop matrix; states ``[x_p, x_c]`` and, with a delay, the delay line ``u[k-1] .. u[k-ceil(d)]``
        (each scaled by the same power of two, see :func:`sampled_loop`).
    eigenvalues : ndarray of complex
    spectral_radius : float
    delay : float
        The computational delay, samples (module docstring); 0: the output applied at the sample.
    """

    Ts: float
    A: np.ndarray
    eigenvalues: np.ndarray
    spectral_radius: float
    delay: float = 0.0

    @property
    def delay_s(self) -> float:
        """The computational delay in seconds, ``delay * Ts``."""
        return self.delay * self.Ts

    @property
    def stable(self) -> bool:
        """The floating-point estimate: spectral radius < 1 (the verdict is :attr:`stability`)."""
        return bool(self.spectral_radius < 1.0)

    @functools.cached_property
    def stability(self) -> Decision:
        """Schur stability of the loop matrix proved or refuted by a Stein certificate with its rounding bounded
        (:func:`mpadrc.linear.lyapunov.stability_decision`; its 160-bit refinement only up to
        :data:`EXTENDED_STATES` states, a long delay line beyond).  What it covers (``covers``): the loop matrix built
        from the ZOH matrices as computed by ``scipy.linalg.expm``, whose own rounding (estimated at
        ``100 eps ||A||``) is not bounded; the margin is the perturbation of the loop matrix the proof tolerates,
        to be read against that estimate."""
        where = f"Ts = {self.Ts:g} s" + (f", delay {self.delay:g} samples" if self.delay else "")
        d = stability_decision(
            self.A,
            discrete=True,
            condition=f"every pole of the sampled loop ({where}) inside the unit circle",
            extended=self.A.shape[0] <= EXTENDED_STATES,
        )
        est = 100 * np.finfo(float).eps * float(np.linalg.norm(self.A))
        covers = (
            "the loop matrix built from the computed ZOH matrices (scipy.linalg.expm; their rounding, "
            f"estimated at {est:.2g}, is not bounded)"
        )
        if d.holds and d.margin is not None and d.margin <= est:
            covers += f"; the proof tolerates perturbations up to {d.margin:.2g} only, below that estimate"
        return Decision(
            d.condition,
            d.status,
            margin=d.margin,
            margin_unit=d.margin_unit,
            witness=d.witness,
            reason=d.reason,
            estimate=d.estimate,
            covers=covers,
        )


#: Largest loop matrix (states) whose undecided Stein certificate is refined at 160 bits (mpmath, whose cost
#: grows as the cube of the size: tenths of a second at 24 states, minutes beyond a few hundred).
EXTENDED_STATES = 120


#: Smallest |lambda_fastest| Ts at which the sampled loop's spectral radius is trusted.  Below it every
#: eigenvalue of the ZOH loop matrix crowds at 1 and the triple ESO root's eigenvalue error (~ eps^(1/3)
#: of the cluster's spread) exceeds the distance to the unit circle: measured on the SISO MP-ADRC loop, the
#: radius is right to 1 % down to omega0 Ts = 3e-8 and wrong in sign at 3e-9.  Two decades of margin.
RESOLVABLE_LAMBDA_TS = 1e-7


def check_resolvable(Ts: float, fastest: float) -> None:
    """ValueError if ``Ts`` is too short for the sampled loop's spectral radius to mean anything."""
    if fastest > 0.0 and fastest * Ts < RESOLVABLE_LAMBDA_TS:
        raise InputError(
            f"Ts = {Ts:g} s is too small to decide sampled stability: the fastest controller mode "
            f"|lambda| = {fastest:.4g} rad/s gives |lambda| Ts = {fastest * Ts:.2g} < "
            f"{RESOLVABLE_LAMBDA_TS:g}, where the loop matrix's eigenvalues are not resolved from 1"
        )


def sampled_pieces(plant, ctrl: LinearController, Ts: float):
    """The two halves of the sampled-data loop at ``Ts``.

    Returns ``(Phi, Gam, Cp, d)``: the plant of Eq. (21) discretized exactly with the torque held
    (``expm`` of ``[[A_p, B_p], [0, 0]] Ts``), its output matrix, and the controller's ZOH
    discretization ``d`` (its coarse-sampling warning silenced: callers report stability instead).
    ``plant`` as in :func:`mpadrc.linear.as_linearization`.
    """
    lin = as_linearization(plant)
    n = lin.n
    Ap, Bp, _, Cp = lin.blocks()
    ns = Ap.shape[0]
    M = np.zeros((ns + n, ns + n))
    M[:ns, :ns] = Ap * Ts
    M[:ns, ns:] = Bp * Ts
    E = scipy.linalg.expm(M)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SampledESOWarning)
        d = ctrl.discretize(Ts, "zoh", warn=False)
    return E[:ns, :ns], E[:ns, ns:], Cp, d


def _discrete_matrix(plant: Linearization, ctrl: LinearController, Ts: float, delay: float = 0.0) -> np.ndarray:
    if delay:
        return _delayed_matrix(plant, ctrl, Ts, delay)
    n = plant.n
    Phi, Gam, Cp, d = sampled_pieces(plant, ctrl, Ts)
    Y, UA = ctrl.input_slice("y"), ctrl.input_slice("u_applied")
    Cu = ctrl.C[:n]
    Du_y = ctrl.D[:n, Y]
    Bd_y, Bd_ua = d.Bd[:, Y], d.Bd[:, UA]
    return np.block(
        [
            [Phi + Gam @ Du_y @ Cp, Gam @ Cu],
            [(Bd_y + Bd_ua @ Du_y) @ Cp, d.Ad + Bd_ua @ Cu],
        ]
    )


#: Most delay-line states (axes times ``ceil(delay)``) :func:`sampled_loop` builds: the loop matrix's
#: eigenvalues cost the cube of its size (2000 extra states: seconds).
MAX_DELAY_STATES = 2000

#: Most delay-line states of the default range of :func:`max_stable_delay` (its scan evaluates some hundred
#: loop matrices: 512 extra states take about 0.1 s each).
SCAN_DELAY_STATES = 512


def _zoh_pair(Ap: np.ndarray, Bp: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """``(e^(Ap h), int_0^h e^(Ap s) ds Bp)`` from one matrix exponential of ``[[Ap, Bp], [0, 0]] h``
    (C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE Trans. Automat. Control 23
    (1978) 395-404, Thm. 1), the form :func:`sampled_pieces` uses."""
    ns, nu = Bp.shape
    M = np.zeros((ns + nu, ns + nu))
    M[:ns, :ns] = Ap * h
    M[:ns, ns:] = Bp * h
    E = scipy.linalg.expm(M)
    return E[:ns, :ns], E[:ns, ns:]


def delayed_hold(Ap, Bp, Ts: float, delay: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, float]:
    """The plant ``x' = Ap x + Bp u`` sampled at ``Ts`` with its held input delayed by ``delay`` samples.

    Returns ``(Phi, Gamma0, Gamma1, m, f)``, ``delay = m + f`` (``m`` integer, ``0 <= f < 1``), with
    ``x[k+1] = Phi x[k] + Gamma0 u[k-m] + Gamma1 u[k-m-1]`` (the modified z-transform of the module docstring;
    Astrom and Wittenmark, *Computer-Controlled Systems*, 3rd ed., Sec. 2.3).  Each integral is the corner of
    one augmented matrix exponential (Van Loan 1978, Thm. 1) over its own sub-interval:
    ``Gamma0`` over ``(1-f) Ts``, ``Gamma1 = e^(Ap (1-f) Ts)`` times the integral over ``f Ts`` (not the
    difference ``Gamma - Gamma0``, which cancels for small ``f``).  ``f = 0``: ``Gamma0 = Gamma`` of the
    undelayed hold and ``Gamma1 = 0``.

    Parameters
    ----------
    Ap, Bp : ndarray
        The continuous plant.
    Ts : float
        Sample period, s.
    delay : float
        Samples, >= 0.

    Examples
    --------
    >>> Phi, G0, G1, m, f = delayed_hold([[0.0]], [[1.0]], 0.1, 1.25)
    >>> m, f, round(float(G0[0, 0]), 12), round(float(G1[0, 0]), 12)
    (1, 0.25, 0.075, 0.025)
    """
    Ap = np.atleast_2d(np.asarray(Ap, dtype=float))
    Bp = np.asarray(Bp, dtype=float).reshape(Ap.shape[0], -1)
    Ts = positive(Ts, "Ts")
    delay = _delay(delay)
    m = int(math.floor(delay))
    f = delay - m
    Phi, Gam = _zoh_pair(Ap, Bp, Ts)
    if f == 0.0:
        return Phi, Gam, np.zeros_like(Gam), m, 0.0
    E1, G0 = _zoh_pair(Ap, Bp, (1.0 - f) * Ts)
    _, Gf = _zoh_pair(Ap, Bp, f * Ts)
    return Phi, G0, E1 @ Gf, m, f


def _delay(delay) -> float:
    """A computational delay in samples: a finite real >= 0 (InputError otherwise)."""
    try:
        d = float(delay)
    except (TypeError, ValueError):
        raise InputError(f"delay must be a real number of samples >= 0, got {delay!r}") from None
    if not (math.isfinite(d) and d >= 0.0):
        raise InputError(f"delay must be a real number of samples >= 0, got {delay!r}")
    return d


def _pow2_near_inverse(x: float) -> float:
    """A power of two near ``1 / x`` (1 for ``x`` zero or not finite); scaling by it is exact."""
    if not (x > 0.0 and math.isfinite(x)):
        return 1.0
    return math.ldexp(1.0, -math.frexp(x)[1])


def loop_pieces(Phi, Gam0, Gam1, Cp, Ad, Bd_y, Bd_ua, Cu, Du_y) -> tuple[np.ndarray, ...]:
    """The pieces of a delayed sampled loop (:func:`delayed_loop_matrix`) as float arrays of consistent shapes:
    ``Phi, Gam0, Gam1`` (ns x ns, ns x n, ns x n), ``Cp`` (ny x ns), ``Ad`` (nc x nc, empty for a static
    controller), ``Bd_y`` (nc x ny), ``Bd_ua`` (nc x n), ``Cu`` (n x nc), ``Du_y`` (n x ny)."""
    Phi, Gam0, Gam1 = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (Phi, Gam0, Gam1))
    ns, n = Gam0.shape
    Cp = np.asarray(Cp, dtype=float).reshape(-1, ns)
    ny = Cp.shape[0]
    Ad = np.atleast_2d(np.asarray(Ad, dtype=float)) if np.size(Ad) else np.zeros((0, 0))
    nc = Ad.shape[0]
    return (
        Phi,
        Gam0,
        Gam1,
        Cp,
        Ad,
        np.asarray(Bd_y, dtype=float).reshape(nc, ny),
        np.asarray(Bd_ua, dtype=float).reshape(nc, n),
        np.asarray(Cu, dtype=float).reshape(n, nc),
        np.asarray(Du_y, dtype=float).reshape(n, ny),
    )


def delayed_loop_matrix(Phi, Gam0, Gam1, m: int, Cp, Ad, Bd_y, Bd_ua, Cu, Du_y, *, scale: float = 1.0) -> np.ndarray:
    """The loop matrix of a sampled plant ``(Phi, Gam0, Gam1, m)`` (:func:`delayed_hold`, output ``Cp``) under
    the sampled controller ``x_c+ = Ad x_c + Bd_y y + Bd_ua u``, ``u = Cu x_c + Du_y y``.

    States ``[x_p, x_c, z_1 .. z_L]`` with ``z_i[k] = u[k-i] / scale`` and ``L = m + 1`` when ``Gam1`` is
    nonzero, else ``m``::

        x_p+ = Phi x_p + Gam0 u[k-m] + Gam1 u[k-m-1]      (u[k] = Du_y Cp x_p + Cu x_c)
        x_c+ = Bd_y Cp x_p + Ad x_c + Bd_ua u[k]          (the controller's own output, undelayed)
        z_1+ = u[k] / scale,  z_i+ = z_(i-1)

    ``scale`` (a power of two: the similarity is exact) keeps the delay line's entries in the range of the
    plant's, as the controller's realization scales its ESO states.
    """
    Phi, Gam0, Gam1, Cp, Ad, Bd_y, Bd_ua, Cu, Du_y = loop_pieces(Phi, Gam0, Gam1, Cp, Ad, Bd_y, Bd_ua, Cu, Du_y)
    ns, n = Gam0.shape
    nc = Ad.shape[0]
    two = bool(np.any(Gam1 != 0.0))
    L = int(m) + (1 if two else 0)
    N = ns + nc + L * n
    Ux = np.zeros((n, N))
    Ux[:, :ns] = Du_y @ Cp
    Ux[:, ns : ns + nc] = Cu

    def past(j: int) -> np.ndarray:
        """``u[k-j]`` as a row block of the state."""
        if j == 0:
            return Ux
        S = np.zeros((n, N))
        z = ns + nc + (j - 1) * n
        S[:, z : z + n] = scale * np.eye(n)
        return S

    A = np.zeros((N, N))
    A[:ns, :ns] = Phi
    A[:ns] += Gam0 @ past(int(m))
    if two:
        A[:ns] += Gam1 @ past(int(m) + 1)
    A[ns : ns + nc, :ns] = Bd_y @ Cp
    A[ns : ns + nc, ns : ns + nc] = Ad
    A[ns : ns + nc] += Bd_ua @ Ux
    if L:
        z0 = ns + nc
        A[z0 : z0 + n] = Ux / scale
        for i in range(1, L):
            A[z0 + i * n : z0 + (i + 1) * n, z0 + (i - 1) * n : z0 + i * n] = np.eye(n)
    return A


def delayed_pieces(plant: Linearization, ctrl: LinearController, Ts: float, delay: float) -> tuple:
    """The pieces of the sampled loop of ``plant`` and ``ctrl`` at ``Ts`` with a computational delay of ``delay``
    samples: the plant's held
    transition (:func:`delayed_hold`) and the controller sampled with a zero-order hold, as
    ``(Phi, G0, G1, m, Cp, Ad, Bd_y, Bd_ua, Cu, Du_y)``, the arguments :func:`delayed_loop_matrix` (the closed
    loop) and :func:`mpadrc.linear.sampled_frequency.broken_from_pieces` (the loop broken at the plant input)
    take."""
    n = plant.n
    Ap, Bp, _, Cp = plant.blocks()
    Phi, G0, G1, m, _f = delayed_hold(Ap, Bp, Ts, delay)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SampledESOWarning)
        d = ctrl.discretize(Ts, "zoh", warn=False)
    Y, UA = ctrl.input_slice("y"), ctrl.input_slice("u_applied")
    return Phi, G0, G1, m, Cp, d.Ad, d.Bd[:, Y], d.Bd[:, UA], ctrl.C[:n], ctrl.D[:n, Y]


def _delayed_matrix(plant: Linearization, ctrl: LinearController, Ts: float, delay: float) -> np.ndarray:
    """The loop matrix with a computational delay of ``delay`` samples (:func:`delayed_loop_matrix`)."""
    pieces = delayed_pieces(plant, ctrl, Ts, delay)
    G0, G1 = pieces[1], pieces[2]
    scale = _pow2_near_inverse(float(np.max(np.abs(G0 + G1))))  # z = u[k-i] max|Gamma|: Gamma z ~ x_p
    return delayed_loop_matrix(*pieces, scale=scale)


def sampled_loop(
    plant, ctrl: LinearController, *, Ts: float, delay: float = 0.0, q=None, A1=None, A0=None
) -> SampledLoop:
    """The sampled-data loop at ``Ts`` (s), with a computational delay of ``delay`` samples, and its spectral
    radius.

    ``plant`` as in :func:`mpadrc.linear.as_linearization` (``q``, ``A1``,
    ``A0`` likewise); ``ctrl`` the controller (a LinearController), sampled with a zero-order hold.
    ``delay`` (samples, real, >= 0; module docstring): the output computed from ``y[k]`` is held from
    ``t_k + delay Ts`` to ``t_k+1 + delay Ts``; the delay line of past outputs joins the state, scaled by a
    power of two near ``1 / max|Gamma|`` (exact) so its entries stay in the range of the plant's
    (:func:`delayed_loop_matrix`).  ``delay = 0`` is the undelayed loop, matrix for matrix.

    Examples
    --------
    >>> from mpadrc.controllers import mp_adrc
    >>> sampled_loop([[1000.0]], mp_adrc(80.0, 3e4, 1.0, n=1), Ts=1e-6).stable
    True
    """
    plant = as_linearization(plant, q=q, A1=A1, A0=A0)
    Ts = positive(Ts, "Ts")
    if ctrl.n != plant.n:
        raise InputError(f"ctrl has {ctrl.n} axes but the plant has {plant.n}")
    delay = _checked_delay(delay, plant.n)
    check_resolvable(Ts, float(np.max(np.abs(np.linalg.eigvals(ctrl.A)))) if ctrl.n_states else 0.0)
    A = _discrete_matrix(plant, ctrl, Ts, delay)
    ev = np.linalg.eigvals(A)
    rho = float(np.max(np.abs(ev)))
    return SampledLoop(Ts=Ts, A=frozen(A), eigenvalues=frozen(ev, complex), spectral_radius=rho, delay=delay)


def _checked_delay(delay, n: int) -> float:
    d = _delay(delay)
    if n * math.ceil(d) > MAX_DELAY_STATES:
        raise InputError(
            f"delay = {d:g} samples needs {n * math.ceil(d)} delay-line states for {n} axes, more than "
            f"MAX_DELAY_STATES = {MAX_DELAY_STATES}"
        )
    return d


@dataclass(frozen=True, eq=False)
class SampledLimit:
    """Where the sampled loop is stable in Ts, on ``[Ts_lo, Ts_hi]``.

    Attributes
    ----------
    Ts_max : float or None
        The first loss of stability from small Ts (the supremum of T with
        the loop stable on the whole grid below T), bisected to ``rtol``;
        None if the loop is unstable already at ``Ts_lo``; ``Ts_hi`` if it
        never loses stability on the range.
    transitions : tuple of (float, bool)
        Every bisected transition ``(Ts, stable_above)``.
    stable_intervals : tuple of (float, float)
        Maximal stable intervals found (to grid resolution then bisected).
    grid, radius : ndarray
        The scan and its spectral radii.
    """

    Ts_lo: float
    Ts_hi: float
    Ts_max: float | None
    transitions: tuple[tuple[float, bool], ...]
    stable_intervals: tuple[tuple[float, float], ...]
    grid: np.ndarray
    radius: np.ndarray


def max_stable_Ts(
    plant,
    ctrl: LinearController,
    *,
    q=None,
    A1=None,
    A0=None,
    Ts_lo: float = 1e-8,
    Ts_hi: float = 1e-2,
    n_grid: int = 121,
    rtol: float = 1e-6,
) -> SampledLimit:
    """Scan ``Ts`` on a log grid over ``[Ts_lo, Ts_hi]`` and bisect every stability transition (``scan_intervals``).

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        See :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise).
    ctrl : LinearController
        The controller, sampled with a zero-order hold.
    Ts_lo, Ts_hi : float
        The range of sample periods scanned, s.
    n_grid : int
        Points of the log grid.
    rtol : float
        Relative width to which each transition is bisected.
    """
    plant = as_linearization(plant, q=q, A1=A1, A0=A0)
    lo, hi = positive(Ts_lo, "Ts_lo"), positive(Ts_hi, "Ts_hi")
    if hi <= lo:
        raise InputError(f"Ts_hi must exceed Ts_lo, got {Ts_lo!r}, {Ts_hi!r}")
    if int(n_grid) < 2:
        raise InputError(f"n_grid must be >= 2, got {n_grid!r}")
    rtol = positive(rtol, "rtol")

    def margin(Ts: np.ndarray) -> np.ndarray:
        return np.array([np.max(np.abs(np.linalg.eigvals(_discrete_matrix(plant, ctrl, T)))) for T in Ts]) - 1.0

    intervals, transitions, grid, m = scan_intervals(margin, lo, hi, n_grid=n_grid, rtol=rtol)
    radius = m + 1.0
    if not m[0] < 0.0:
        Ts_max = None
    else:
        Ts_max = next((T for T, up in transitions if not up), hi)
    return SampledLimit(
        Ts_lo=lo,
        Ts_hi=hi,
        Ts_max=Ts_max,
        transitions=tuple(transitions),
        stable_intervals=tuple(intervals),
        grid=frozen(grid),
        radius=frozen(radius),
    )


@dataclass(frozen=True, eq=False)
class DelayLimit:
    """Where the sampled loop at ``Ts`` is stable in the computational delay ``d`` (samples), on ``[0, d_hi]``.

    Attributes
    ----------
    Ts : float
        Sample period, s.
    d_hi : float
        The end of the scanned range, samples.
    delay_max : float or None
        The first loss of stability from ``d = 0`` (the supremum of ``d`` with the loop stable on the whole
        grid below it), bisected to ``atol`` samples; None if the loop is unstable at ``d = 0``; ``d_hi`` if it
        never loses stability on the range.  A floating-point estimate (spectral radius < 1); the proof is
        :attr:`below`.
    transitions : tuple of (float, bool)
        Every bisected transition ``(d, stable_above)``: the stable set need not be an interval.
    stable_intervals : tuple of (float, float)
        Maximal stable intervals found (to grid resolution, then bisected).
    grid, radius : ndarray
        The scan and its spectral radii.
    d_below : float or None
        The point just below ``delay_max`` at which stability is decided (None with ``delay_max`` None).
    below : Decision or None
        Schur stability of the loop at ``d_below`` proved, refuted or left open
        (:attr:`SampledLoop.stability`).
    """

    Ts: float
    d_hi: float
    delay_max: float | None
    transitions: tuple[tuple[float, bool], ...]
    stable_intervals: tuple[tuple[float, float], ...]
    grid: np.ndarray
    radius: np.ndarray
    d_below: float | None
    below: Decision | None

    @property
    def delay_max_s(self) -> float | None:
        """:attr:`delay_max` in seconds (``delay_max * Ts``)."""
        return None if self.delay_max is None else self.delay_max * self.Ts

    def as_dict(self) -> dict:
        """Plain JSON values (samples and seconds; the decision at :attr:`d_below`)."""
        return {
            "Ts": self.Ts,
            "d_hi": self.d_hi,
            "delay_max_samples": self.delay_max,
            "delay_max_s": self.delay_max_s,
            "reaches_d_hi": self.delay_max is not None and self.delay_max >= self.d_hi,
            "transitions": [[d, up] for d, up in self.transitions],
            "stable_intervals": [list(iv) for iv in self.stable_intervals],
            "d_below": self.d_below,
            "below": None if self.below is None else self.below.as_dict(),
        }


def max_stable_delay(
    plant,
    ctrl: LinearController,
    *,
    Ts: float,
    q=None,
    A1=None,
    A0=None,
    d_hi: float | None = None,
    n_grid: int = 81,
    atol: float = 1e-6,
) -> DelayLimit:
    """The largest computational delay (samples, and seconds) the sampled loop at ``Ts`` tolerates.

    Scans ``d`` on a uniform grid over ``[0, d_hi]`` and bisects every stable/unstable transition of the
    spectral radius of :func:`sampled_loop` (``delay = d``) to ``atol`` samples, as :func:`max_stable_Ts`
    scans ``Ts``; nothing assumes the stable set is an interval.  The verdict at a point just below the edge
    (``d_below = delay_max - max(1e-3 delay_max, 10 atol)``) is proved by :attr:`SampledLoop.stability`.

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        See :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise).
    ctrl : LinearController
        The controller, sampled with a zero-order hold.
    Ts : float
        Sample period, s.
    d_hi : float, optional
        End of the scan, samples.  Default: the first of ``d = 1, 2, 4, 8, ...`` at which the loop is unstable,
        times 2, at most :data:`SCAN_DELAY_STATES` delay-line states (then ``delay_max = d_hi`` says only
        that the loop is stable on the range: ``reaches_d_hi`` in :meth:`DelayLimit.as_dict`).
    n_grid : int
        Points of the grid.
    atol : float
        Width, in samples, to which each transition is bisected.

    Examples
    --------
    >>> from mpadrc.controllers import mp_adrc
    >>> lim = max_stable_delay([[1400.0]], mp_adrc(80.0, 3e4, 10.0, n=1), Ts=1e-5)
    >>> 3.0 < lim.delay_max < 3.2, lim.below.status
    (True, 'holds')
    """
    plant = as_linearization(plant, q=q, A1=A1, A0=A0)
    Ts = positive(Ts, "Ts")
    if ctrl.n != plant.n:
        raise InputError(f"ctrl has {ctrl.n} axes but the plant has {plant.n}")
    check_resolvable(Ts, float(np.max(np.abs(np.linalg.eigvals(ctrl.A)))) if ctrl.n_states else 0.0)
    if int(n_grid) < 2:
        raise InputError(f"n_grid must be >= 2, got {n_grid!r}")
    atol = positive(atol, "atol")
    cap = float(max(1, SCAN_DELAY_STATES // plant.n))

    def rho(d: float) -> float:
        return float(np.max(np.abs(np.linalg.eigvals(_discrete_matrix(plant, ctrl, Ts, d)))))

    if d_hi is None:
        d = 1.0
        while d < cap and rho(d) < 1.0:
            d *= 2.0
        hi = min(2.0 * d, cap)
    else:
        hi = positive(d_hi, "d_hi")
        _checked_delay(hi, plant.n)
    intervals, transitions, grid, vals = scan_intervals(
        lambda ds: np.array([rho(float(d)) for d in ds]) - 1.0, 0.0, hi, n_grid=int(n_grid), linear=True, atol=atol
    )
    radius = vals + 1.0
    st = vals < 0.0
    if not st[0]:
        dmax, d_below, below = None, None, None
    else:
        dmax = next((x for x, up in transitions if not up), hi)
        d_below = max(0.0, dmax - max(1e-3 * dmax, 10.0 * atol))
        below = sampled_loop(plant, ctrl, Ts=Ts, delay=d_below).stability
    return DelayLimit(
        Ts=Ts,
        d_hi=hi,
        delay_max=dmax,
        transitions=tuple(transitions),
        stable_intervals=tuple(intervals),
        grid=frozen(grid),
        radius=frozen(radius),
        d_below=d_below,
        below=below,
    )


#: Most delay-line states (axes times samples) :func:`delay_margin_summary` scans; beyond, it reports the
#: continuous common delay margin less one sample as the labelled estimate.
SUMMARY_DELAY_STATES = 192


def delay_margin_summary(
    plant, ctrl: LinearController, *, Ts: float, n_grid: int = 41, max_states: int = SUMMARY_DELAY_STATES
) -> dict:
    """The delay margin of the sampled loop at ``Ts`` within a budget, as plain JSON values.

    The continuous common delay margin ``tau`` (:func:`mpadrc.linear.margins.common_delay_margin`) sets the
    range, ``d_hi = 2 tau / Ts + 2`` samples (8 without one); when ``n ceil(d_hi) <= max_states`` the range is
    scanned by :func:`max_stable_delay` (``"scanned": true`` and the keys of :meth:`DelayLimit.as_dict`),
    otherwise ``"scanned": false`` with ``"estimate_samples" = tau / Ts - 1``: as ``Ts`` goes to 0 the sampled
    margin tends to ``tau`` less one sample (the plant's hold and the controller's ZOH discretization lag half
    a sample each; tests/linear/test_sampled_delay.py measures it), an estimate, not a scan.
    ``"continuous_s"``: ``tau`` (None if the continuous loop is not stable).

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        See :func:`mpadrc.linear.as_linearization`.
    ctrl : LinearController
    Ts : float
        Sample period, s.
    n_grid : int
        Grid of the scan.
    max_states : int
        Budget of delay-line states.
    """
    from mpadrc.linear.margins import common_delay_margin

    lin = as_linearization(plant)
    Ts = positive(Ts, "Ts")
    cont = common_delay_margin(lin, ctrl)
    tau = cont.tau_s if cont.stable else None
    d_hi = 2.0 * tau / Ts + 2.0 if tau is not None and math.isfinite(tau) else 8.0
    out: dict
    if lin.n * math.ceil(d_hi) <= int(max_states):
        out = {"scanned": True, **max_stable_delay(lin, ctrl, Ts=Ts, d_hi=d_hi, n_grid=n_grid).as_dict()}
    else:
        out = {
            "scanned": False,
            "reason": f"a scan to {d_hi:.4g} samples needs more than {int(max_states)} delay-line states",
            "estimate_samples": tau / Ts - 1.0 if tau is not None else None,
        }
    out["continuous_s"] = tau
    return out
