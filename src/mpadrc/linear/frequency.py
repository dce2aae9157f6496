"""Frequency responses of the exact closed loop, beside the paper's error map (Eq. 58-60).

Everything is evaluated in state space by batched complex linear solves,
``C (j omega I - A)^-1 B + D`` for a vector of frequencies
(:func:`mpadrc.linear.loop.transfer_matrices`); no MIMO transfer
function is ever formed.  :func:`transfer_matrices_mp`
evaluates the same expression in multiprecision (mpmath, 40 digits by
default) at a few points, so a double-precision map can be checked.

Channels of the loop (plant Eq. 21 with measurement noise ``w``: the
controller reads ``y = X + w``):

* ``error_from_reference``: ``E = X - X*`` from ``X*``, where the reference
  enters with its derivatives ``r_dot = s X*``, ``r_ddot = s^2 X*``, so the
  map is ``T_r(s) + s T_rd(s) + s^2 T_rdd(s) - I``;
* ``error_from_disturbance``: ``E`` from the disturbance ``G`` of Eq. (21);
* ``torque_from_reference`` and ``torque_from_noise``: the commanded torque
  ``tau`` from ``X*`` and from ``w``.  ``torque_from_noise`` is the quantity
  behind the paper's claim (Sec. 7) that the PD's control signal is
  noisier: its singular values are the gains from sensor noise to torque.

The paper's error map, signs restored (``E = X - X*``, ``tau = -c0 beta0
(s+p)^2/s E``, Eq. 53):

* Eq. (58): ``X = P(s)^-1 s G + P(s)^-1 c0 B beta0 (sI + pI)^2 X*`` with
  P(s) of Eq. (54);
* Eq. (59)-(60), P(s) replaced by Eq. (57): ``E = P(s)^-1 s G +
  [(sI + c0 B beta0)^-1 c0 B beta0 - I] X*``.

:func:`paper_error_maps` evaluates the exact map (c0 replaced by the ESO's
H(s) = omega0^3/(s+omega0)^3, Eq. 48, which the realization implements
exactly) from the n x n matrix polynomial ``P_H(s) = s^3 I + A1 s^2 + A0 s +
H(s) B beta0 (s+p)^2`` -- a second, independent route to the state-space map
-- beside the approximations: ``"eq54"`` (c0 constant, full P of Eq. 54) and
``"eq60"`` (the printed Eq. 60, with P of Eq. 57 in the G term).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mpadrc.controllers import LinearController
from mpadrc.errors import InputError
from mpadrc.linear._checks import as_beta0, frozen, positive
from mpadrc.linear.loop import (
    closed_controller,
    closed_loop,
    transfer_matrices,
)
from mpadrc.linear.plant import as_linearization
from mpadrc.linear.sampled import sampled_pieces
from mpadrc.plants.units import plant_units, units_text

__all__ = [
    "CHANNELS",
    "FrequencyMap",
    "LoopFrequencyResponse",
    "loop_state_space",
    "loop_frequency_response",
    "sampled_frequency_response",
    "PaperErrorMaps",
    "paper_error_maps",
    "transfer_matrices_mp",
    "default_omega",
]

#: Channels of :func:`loop_frequency_response`.
CHANNELS: tuple[str, ...] = (
    "error_from_reference",
    "error_from_disturbance",
    "torque_from_reference",
    "torque_from_noise",
)


@dataclass(frozen=True, eq=False)
class FrequencyMap:
    """One n x n frequency response and its singular values.

    Attributes
    ----------
    name : str
        Channel id (one of :data:`CHANNELS`, or a form of :func:`paper_error_maps`).
    label : str
        Human-readable description (controller, form).
    omega : ndarray (N,)
        Frequencies, rad/s.
    response : ndarray (N, n, n) complex
        The transfer matrix at ``j omega`` (rows: outputs, columns: inputs).
    sigma : ndarray (N, n)
        Singular values, descending.
    units : str
        Units of the gain (e.g. ``"rad/rad"``, ``"N m/rad"``).
    """

    name: str
    label: str
    omega: np.ndarray
    response: np.ndarray
    sigma: np.ndarray
    units: str = ""

    @property
    def peak(self) -> float:
        """Largest singular value over the grid (the H-infinity norm on the grid)."""
        return float(np.max(self.sigma[:, 0]))

    @property
    def peak_omega(self) -> float:
        return float(self.omega[int(np.argmax(self.sigma[:, 0]))])

    def at(self, omega: float) -> np.ndarray:
        """The response at the grid point nearest ``omega``."""
        return self.response[int(np.argmin(np.abs(np.log(self.omega / float(omega)))))]


def _map(name: str, label: str, omega: np.ndarray, H: np.ndarray, units: str) -> FrequencyMap:
    return FrequencyMap(
        name=name,
        label=label,
        omega=frozen(omega),
        response=frozen(H, complex),
        sigma=frozen(np.linalg.svd(H, compute_uv=False)),
        units=units,
    )


@dataclass(frozen=True, eq=False)
class LoopStateSpace:
    """The exact loop with the noise input added (see :func:`loop_state_space`)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    n: int
    controller: str


def loop_state_space(plant, ctrl: LinearController, *, q=None, A1=None, A0=None) -> LoopStateSpace:
    """The exact continuous loop of :func:`closed_loop` with a noise input block.

    Inputs (blocks of n): ``r, r_dot, r_ddot, g, w``; outputs ``y, u``.  The
    noise ``w`` enters wherever the measured ``y`` enters the controller
    (``y_meas = X + w``): state columns ``[Bp Du_y ; Bc_y]`` and the
    feed-through ``Du_y`` into ``u``.  ``plant`` as in :func:`mpadrc.linear.as_linearization` (``q``, ``A1``,
    ``A0`` likewise), ``ctrl`` any controller.
    """
    plant = as_linearization(plant, q=q, A1=A1, A0=A0)
    loop = closed_loop(plant, ctrl)
    n = plant.n
    _, Bp, _, _ = plant.blocks()
    _, Bc, _, Dc = closed_controller(ctrl)
    Y = slice(0, n)
    Du_y = Dc[:n, Y]
    Bw = np.vstack([Bp @ Du_y, Bc[:, Y]])
    Dw = np.vstack([np.zeros((n, n)), Du_y])
    B = np.hstack([loop.B, Bw])
    D = np.hstack([loop.D, Dw])
    return LoopStateSpace(A=loop.A, B=frozen(B), C=loop.C, D=frozen(D), n=n, controller=ctrl.name)


def default_omega(lo: float = 1e-1, hi: float = 1e7, n: int = 600) -> np.ndarray:
    """A logarithmic frequency grid of ``n`` points from ``lo`` to ``hi``, rad/s."""
    return np.geomspace(positive(lo, "lo"), positive(hi, "hi"), int(n))


def _omega(omega) -> np.ndarray:
    w = np.asarray(default_omega() if omega is None else omega, dtype=float).ravel()
    if w.size == 0 or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise InputError("omega must be a non-empty array of finite frequencies >= 0 (rad/s)")
    return w


@dataclass(frozen=True, eq=False)
class LoopFrequencyResponse:
    """The four channel maps of one controller on one plant.

    ``maps`` holds a :class:`FrequencyMap` per id of :data:`CHANNELS`.
    """

    controller: str
    label: str
    omega: np.ndarray
    maps: dict[str, FrequencyMap]
    stable: bool

    def __getitem__(self, key: str) -> FrequencyMap:
        if key not in self.maps:
            raise KeyError(f"unknown channel {key!r}; valid: {tuple(self.maps)}")
        return self.maps[key]


def _channel_blocks(H: np.ndarray, s: np.ndarray, n: int) -> dict[str, np.ndarray]:
    Y, U = slice(0, n), slice(n, 2 * n)
    R, RD, RDD, G, W = (slice(k * n, (k + 1) * n) for k in range(5))
    s = s[:, None, None]
    Tr = H[:, :, R] + s * H[:, :, RD] + s * s * H[:, :, RDD]
    eye = np.eye(n)[None]
    return {
        "error_from_reference": Tr[:, Y] - eye,
        "error_from_disturbance": H[:, Y, G],
        "torque_from_reference": Tr[:, U],
        "torque_from_noise": H[:, U, W],
    }


_UNITS = {
    "error_from_reference": "{u}/{u}",
    "error_from_disturbance": "{u}/({u}/s^2)",
    "torque_from_reference": "{e}/{u}",
    "torque_from_noise": "{e}/{u}",
}


def _units(plant: Any) -> dict[str, str]:
    """The unit of each channel map on ``plant``'s axes (:func:`mpadrc.plants.units.units_text`: ``rad`` and
    ``N m`` on angles, ``m`` and ``N`` on lengths); a plant that mixes them: "the axes' own units" (entry i, j
    in output_i per input_j)."""
    n = int(plant.n) if hasattr(plant, "n") else int(np.asarray(plant, dtype=float).shape[0])  # a plant or a B
    unit, effort = units_text(plant_units(plant, n))
    if "/" in unit:
        return dict.fromkeys(_UNITS, "the axes' own units")
    return {k: v.format(u=unit, e=effort) for k, v in _UNITS.items()}


def loop_frequency_response(
    plant, ctrl: LinearController, *, omega=None, label: str | None = None, q=None, A1=None, A0=None
) -> LoopFrequencyResponse:
    """Every channel map of the exact continuous loop, by batched solves.

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        See :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise).
    ctrl : LinearController
        ``mp_adrc``, ``ladrc`` or ``augmented_pd`` (the PD's computed-torque
        feed-forward is left out, as in :func:`closed_loop`: it would cancel
        the nominal plant's part of ``error_from_reference``).
    omega : array, optional
        Frequencies in rad/s (default :func:`default_omega`).
    label : str, optional
        Legend label of the maps (default the controller's name).

    Examples
    --------
    >>> from mpadrc.controllers import mp_adrc
    >>> fr = loop_frequency_response([[1000.0]], mp_adrc(80.0, 3e4, 1.0, n=1), omega=[1.0])
    >>> bool(abs(fr["error_from_reference"].response[0, 0, 0]) < 0.01)
    True
    """
    w = _omega(omega)
    ls = loop_state_space(plant, ctrl, q=q, A1=A1, A0=A0)
    H = transfer_matrices(ls.A, ls.B, ls.C, ls.D, w)
    blocks = _channel_blocks(H, 1j * w, ls.n)
    lab = label or ctrl.name
    units = _units(plant)
    maps = {k: _map(k, f"{lab}: {k.replace('_', ' ')}", w, v, units[k]) for k, v in blocks.items()}
    stable = bool(np.max(np.linalg.eigvals(ls.A).real) < 0.0)
    return LoopFrequencyResponse(controller=ctrl.name, label=lab, omega=frozen(w), maps=maps, stable=stable)


def _sampled_loop_io(plant, ctrl: LinearController, Ts: float):
    """Discrete loop ``x[k+1] = Ad x + Bd v``, outputs ``[y; u] = C x + D v``, ``v = [r, rd, rdd, w]``."""
    n = plant.n
    Phi, Gam, Cp, d = sampled_pieces(plant, ctrl, Ts)
    ns = Phi.shape[0]
    Y, R, RD, RDD, UA = (ctrl.input_slice(b) for b in ("y", "r", "r_dot", "r_ddot", "u_applied"))
    Cu = ctrl.C[:n]
    Du = ctrl.D[:n]
    # u[k] = Cu xc + Du_y (Cp xp + w) + Du_r r + ...   (u_applied = u, no algebraic loop: Du_ua = 0)
    Dref = np.hstack([Du[:, R], Du[:, RD], Du[:, RDD], Du[:, Y]])  # inputs [r, rd, rdd, w]
    Cux = np.hstack([Du[:, Y] @ Cp, Cu])
    Bd = d.Bd
    Bref = np.hstack([Bd[:, R], Bd[:, RD], Bd[:, RDD], Bd[:, Y]])
    Ad = np.block(
        [
            [Phi, np.zeros((ns, d.Ad.shape[0]))],
            [Bd[:, Y] @ Cp, d.Ad],
        ]
    )
    Ad = Ad + np.vstack([Gam, Bd[:, UA]]) @ Cux
    Bv = np.vstack([Gam @ Dref, Bref + Bd[:, UA] @ Dref])
    Cy = np.hstack([Cp, np.zeros((n, d.Ad.shape[0]))])
    C = np.vstack([Cy, Cux])
    D = np.vstack([np.zeros((n, 4 * n)), Dref])
    return Ad, Bv, C, D


def sampled_frequency_response(
    plant, ctrl: LinearController, *, Ts: float, omega=None, label: str | None = None, q=None, A1=None, A0=None
) -> LoopFrequencyResponse:
    """The maps of the sampled-data loop at the sampling instants (ZOH controller and torque).

    A sinusoidal reference sampled at ``t_k = k Ts`` (with its derivatives, as
    the simulation engine reads them) gives, at the instants ``t_k``,
    ``X(t_k)`` and the held torque ``u[k]`` through the discrete loop of
    :mod:`mpadrc.linear.sampled` evaluated at ``z = exp(j omega Ts)``; this is
    what :func:`mpadrc.sim.simulate` on the linear plant reproduces exactly,
    and the honest linear prediction for a sampled run.  ``omega`` must stay
    below the Nyquist frequency ``pi / Ts``.  ``error_from_disturbance`` is
    not defined here (G is not sampled) and is left out.

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        See :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise).
    ctrl : LinearController
        The controller, sampled with a zero-order hold at ``Ts``.
    Ts : float
        Sample period, s.
    omega : array, optional
        Frequencies in rad/s, below ``pi / Ts`` (default :func:`default_omega`).
    label : str, optional
        Legend label of the maps (default the controller's name).
    """
    plant = as_linearization(plant, q=q, A1=A1, A0=A0)
    Ts = positive(Ts, "Ts")
    w = _omega(omega)
    if np.any(w >= np.pi / Ts):
        raise InputError(f"omega must stay below the Nyquist frequency pi/Ts = {np.pi / Ts:.6g} rad/s")
    Ad, Bv, C, D = _sampled_loop_io(plant, ctrl, Ts)
    n = plant.n
    z = np.exp(1j * w * Ts)
    Mz = z[:, None, None] * np.eye(Ad.shape[0])[None] - Ad[None]
    X = np.linalg.solve(Mz, np.broadcast_to(Bv.astype(complex), (w.size, *Bv.shape)))
    H = C[None] @ X + D[None]
    R, RD, RDD, W = (slice(k * n, (k + 1) * n) for k in range(4))
    s = (1j * w)[:, None, None]
    Tr = H[:, :, R] + s * H[:, :, RD] + s * s * H[:, :, RDD]
    Yo, Uo = slice(0, n), slice(n, 2 * n)
    lab = label or f"{ctrl.name}, sampled Ts = {Ts:g} s"
    blocks = {
        "error_from_reference": Tr[:, Yo] - np.eye(n)[None],
        "torque_from_reference": Tr[:, Uo],
        "torque_from_noise": H[:, Uo, W],
    }
    units = _units(plant)
    maps = {k: _map(k, f"{lab}: {k.replace('_', ' ')}", w, v, units[k]) for k, v in blocks.items()}
    stable = bool(np.max(np.abs(np.linalg.eigvals(Ad))) < 1.0)
    return LoopFrequencyResponse(controller=ctrl.name, label=lab, omega=frozen(w), maps=maps, stable=stable)


@dataclass(frozen=True, eq=False)
class PaperErrorMaps:
    """The error map of Eq. (58)-(60), exact and as approximated.

    ``reference[form]`` and ``disturbance[form]`` are :class:`FrequencyMap`
    objects for ``form`` in ``("exact", "eq54", "eq60")``: E from X* and E
    from G.
    """

    omega: np.ndarray
    c0: float
    reference: dict[str, FrequencyMap]
    disturbance: dict[str, FrequencyMap]


def paper_error_maps(
    plant, p: float, omega0: float, beta0, *, omega=None, q=None, A1=None, A0=None, c0: float = 1.0
) -> PaperErrorMaps:
    """E from X* and from G per Eq. (58)-(60): exact (H(s)) and the paper's approximations.

    Forms (``K = c0 B beta0``, ``s = j omega``):

    * ``"exact"``: ``P_H = s^3 I + A1 s^2 + A0 s + H(s) B beta0 (s+p)^2``,
      ``E/X* = -P_H^-1 (s^3 I + A1 s^2 + A0 s)``, ``E/G = P_H^-1 s``.
      (Eq. 58 with c0 -> H(s); equal to the state-space map of
      :func:`loop_frequency_response` for MP-ADRC, a differential test.)
    * ``"eq54"``: Eq. (58) with P(s) of Eq. (54) and constant c0.
    * ``"eq60"``: the printed Eq. (60): ``E/X* = (sI + K)^-1 K - I``,
      ``E/G = P_57(s)^-1 s`` with ``P_57 = (sI + K)(sI + pI)^2`` (Eq. 57).

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        See :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise).
    p, omega0 : float
        Filter pole (Eq. 26) and ESO bandwidth (Eq. 39), rad/s.
    beta0 : scalar, list of n, or (n, n)
        Output gain of Eq. (27).
    omega : array, optional
        Frequencies in rad/s (default :func:`default_omega`).
    c0 : float
        The ESO gain of Eq. (49) in the approximate forms.
    """
    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    Bm, A1m, A0m = lin.B, lin.A1, lin.A0
    n = lin.n
    b0 = as_beta0(beta0, n)
    p = positive(p, "p")
    omega0 = positive(omega0, "omega0")
    c0 = positive(c0, "c0")
    w = _omega(omega)
    s = (1j * w)[:, None, None]
    eye = np.eye(n)[None]
    Bb = (Bm @ b0)[None]
    K = c0 * Bb
    H = omega0**3 / (s + omega0) ** 3
    open_ = s**3 * eye + s * s * A1m[None] + s * A0m[None]
    PH = open_ + H * Bb * (s + p) ** 2
    P54 = s**3 * eye + s * s * (A1m[None] + K) + s * (A0m[None] + 2.0 * p * K) + p * p * K
    P57 = (s * eye + K) * (s + p) ** 2
    ref = {
        "exact": -np.linalg.solve(PH, open_),
        "eq54": np.linalg.solve(P54, K * (s + p) ** 2) - eye,
        "eq60": np.linalg.solve(s * eye + K, np.broadcast_to(K, (w.size, n, n))) - eye,
    }
    dist = {
        "exact": np.linalg.solve(PH, s * np.broadcast_to(eye, (w.size, n, n))),
        "eq54": np.linalg.solve(P54, s * np.broadcast_to(eye, (w.size, n, n))),
        "eq60": np.linalg.solve(P57, s * np.broadcast_to(eye, (w.size, n, n))),
    }
    lab = {
        "exact": "exact (H(s), Eq. 58)",
        "eq54": "Eq. (58) with P of Eq. (54), c0 const",
        "eq60": "Eq. (60) as printed",
    }
    return PaperErrorMaps(
        omega=frozen(w),
        c0=c0,
        reference={k: _map(f"error_from_reference/{k}", lab[k], w, v, "rad/rad") for k, v in ref.items()},
        disturbance={k: _map(f"error_from_disturbance/{k}", lab[k], w, v, "rad/(rad/s^2)") for k, v in dist.items()},
    )


def transfer_matrices_mp(A, B, C, D, omega, *, dps: int = 40) -> np.ndarray:
    """``C (j omega I - A)^-1 B + D`` in multiprecision (mpmath, ``dps`` digits), rounded to complex128.

    For checking the batched double-precision solves at a few points; cost
    grows as ``len(omega) * ns^3`` in software arithmetic, so keep it to a
    handful of frequencies.
    """
    import mpmath

    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    C = np.asarray(C, dtype=float)
    D = np.asarray(D, dtype=float)
    w = _omega(omega)
    ns = A.shape[0]
    out = np.zeros((w.size, C.shape[0], B.shape[1]), dtype=complex)
    with mpmath.workdps(int(dps)):
        Am = mpmath.matrix(A.tolist())
        Bm = mpmath.matrix(B.tolist())
        Cm = mpmath.matrix(C.tolist())
        for k, wk in enumerate(w):
            M = mpmath.mpc(0, float(wk)) * mpmath.eye(ns) - Am
            Y = Cm * (mpmath.inverse(M) * Bm)
            for i in range(C.shape[0]):
                for j in range(B.shape[1]):
                    out[k, i, j] = complex(Y[i, j]) + D[i, j]
    return out
