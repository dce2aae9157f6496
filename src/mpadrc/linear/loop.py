"""The exact continuous closed loop of the plant class Eq. (21) with any controller realization.

Plant (Eq. 21), states ``[X, X']``::

    X'' = -A1 X' - A0 X + G + B tau,     Y = X

Controller: a :class:`mpadrc.controllers.LinearController` with input blocks
``y, r, r_dot, r_ddot, u_applied`` and first outputs ``u``; the linear loop
closes ``u_applied = u`` (no saturation) and ``tau = u``.  The computed-torque
feed-forward of the augmented PD depends on the reference only and does not
move the poles; it is left out (``ClosedLoop.notes`` says so).

The loop's inputs are ``r, r_dot, r_ddot`` (blocks of n) and ``g`` (the
disturbance G of Eq. 21); its outputs ``y`` and ``u``.  For MP-ADRC it has
``2n + 6n = 8n`` states.  Two assemblies are provided and must agree (a
differential test): :func:`closed_loop` builds the matrices directly,
:func:`closed_loop_interconnect` lets ``control.interconnect`` wire named
plant and controller blocks.

Why not transfer functions: the MIMO loop's polynomial coefficients span
tens of orders of magnitude at omega0 = 3e4.  The
controller's ESO states are already scaled by omega0^(k-1); the eigenvalues
are computed after balancing, with condition numbers and a residual
(:class:`mpadrc.linear._checks.EigenCheck`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import control
import numpy as np

from mpadrc.controllers import LinearController
from mpadrc.errors import InputError
from mpadrc.linear._checks import EigenCheck, checked_eigvals, frozen
from mpadrc.linear.decision import Decision
from mpadrc.linear.lyapunov import stability_decision
from mpadrc.linear.plant import as_linearization

__all__ = [
    "as_linearization",
    "plant_ss",
    "closed_controller",
    "ClosedLoop",
    "closed_loop",
    "closed_loop_interconnect",
    "transfer_matrices",
]


def plant_ss(plant, name: str = "plant", *, q=None, A1=None, A0=None) -> control.StateSpace:
    """The plant of Eq. (21) as a named StateSpace: inputs ``tau[i], g[i]``, outputs ``y[i]``.

    ``plant`` as in :func:`as_linearization` (``q``, ``A1``, ``A0`` likewise); the matrices are
    :meth:`Linearization.ss(labels="indexed", disturbance=True)
    <mpadrc.plants.protocol.Linearization.ss>`; ``name`` is the system's name (what
    ``control.interconnect`` shows).
    """
    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    return lin.ss(labels="indexed", disturbance=True, name=name)


def closed_controller(ctrl: LinearController) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The controller ``ctrl`` with ``u_applied = u`` closed: ``(A, B, C, D)`` with inputs y, r, r_dot, r_ddot.

    ``D`` has no ``u_applied`` columns into ``u`` (architecture contract), so
    the substitution is explicit: ``A + B_ua C_u``, ``B + B_ua D_u`` ...
    """
    n = ctrl.n
    ua = ctrl.input_slice("u_applied")
    Bua, Dua = ctrl.B[:, ua], ctrl.D[:, ua]
    A = ctrl.A + Bua @ ctrl.C[:n]
    B = ctrl.B + Bua @ ctrl.D[:n]
    C = ctrl.C + Dua @ ctrl.C[:n]
    D = ctrl.D + Dua @ ctrl.D[:n]
    keep = slice(0, 4 * n)
    return A, B[:, keep], C, D[:, keep]


@dataclass(frozen=True, eq=False)
class ClosedLoop:
    """The exact continuous closed loop and its poles.

    Attributes
    ----------
    A, B, C, D : ndarray
        Inputs ``r, r_dot, r_ddot, g`` (blocks of n), outputs ``y, u``.
        States: plant ``[X, X']`` then the controller's (scaled) states.
    eig : EigenCheck
        Poles with condition numbers, error bounds and residual.
    controller : str
        The controller's name.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    n: int
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    eig: EigenCheck
    controller: str
    notes: str = ""

    @property
    def poles(self) -> np.ndarray:
        return self.eig.values

    @property
    def max_real_part(self) -> float:
        return self.eig.max_real_part

    @property
    def stable(self) -> bool:
        """The floating-point estimate: every computed pole strictly in the open left half-plane (used by scans
        and maps; the verdict is :attr:`stability`)."""
        return bool(self.max_real_part < 0.0)

    @functools.cached_property
    def stability(self) -> Decision:
        """Whether the loop is stable, proved or refuted by a Lyapunov certificate with its rounding bounded
        (:func:`mpadrc.linear.lyapunov.stability_decision`), or inconclusive with the reason."""
        return stability_decision(self.A, condition=f"every pole of the exact {self.controller} loop in the open LHP")

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    def ss(self) -> control.StateSpace:
        """The loop as a python-control StateSpace, with its input, output and state names."""
        return control.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            inputs=list(self.input_names),
            outputs=list(self.output_names),
            states=list(self.state_names),
            name=f"loop-{self.controller}",
        )

    def transfer_matrices(self, omega: np.ndarray) -> np.ndarray:
        """Transfer matrices at ``j omega`` (shape ``(len(omega), 2n, 4n)``), batched solves."""
        return transfer_matrices(self.A, self.B, self.C, self.D, omega)


def transfer_matrices(A, B, C, D, omega) -> np.ndarray:
    """The transfer matrices ``C (j omega I - A)^-1 B + D`` at every omega, by batched linear solves.

    Returns the array of shape ``(len(omega), n_outputs, n_inputs)``; python-control's
    ``frequency_response`` wraps the same values in a ``FrequencyResponseData``.
    """
    A = np.asarray(A, dtype=float)
    w = np.asarray(omega, dtype=float).ravel()
    ns = A.shape[0]
    M = 1j * w[:, None, None] * np.eye(ns)[None] - A[None]
    X = np.linalg.solve(M, np.broadcast_to(np.asarray(B, dtype=complex), (w.size, *np.shape(B))))
    return np.asarray(C)[None] @ X + np.asarray(D)[None]


def _names(n: int, blocks: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(f"{b}[{i}]" for b in blocks for i in range(n))


def _checked_ctrl(ctrl, n: int) -> None:
    if not isinstance(ctrl, LinearController):
        raise InputError(f"ctrl must be a LinearController, got {type(ctrl).__name__}")
    if ctrl.n != n:
        raise InputError(f"ctrl has {ctrl.n} axes but the plant has {n}")


def closed_loop(plant, ctrl: LinearController, *, q=None, A1=None, A0=None) -> ClosedLoop:
    """Assemble the exact closed loop directly (plant Eq. 21, controller realization).

    Parameters
    ----------
    plant : Plant, Linearization or array_like B
        See :func:`as_linearization` (``q``, ``A1``, ``A0`` likewise).
    ctrl : LinearController
        ``mp_adrc(...)``, ``ladrc(...)`` or ``augmented_pd(...)`` with
        ``ctrl.n == plant.n``.

    Examples
    --------
    >>> from mpadrc.controllers import mp_adrc
    >>> loop = closed_loop([[1000.0]], mp_adrc(80.0, 3e4, 1.0, n=1))
    >>> loop.n_states, loop.stable
    (8, True)
    """
    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    n = lin.n
    _checked_ctrl(ctrl, n)
    Ap, Bp, Bg, Cp = lin.blocks()
    Ac, Bc, Cc, Dc = closed_controller(ctrl)
    Y = slice(0, n)
    REF = slice(n, 4 * n)
    Cu, Du_y, Du_ref = Cc[:n], Dc[:n, Y], Dc[:n, REF]
    nc = Ac.shape[0]
    A = np.block([[Ap + Bp @ Du_y @ Cp, Bp @ Cu], [Bc[:, Y] @ Cp, Ac]])
    B = np.block(
        [
            [Bp @ Du_ref, Bg],
            [Bc[:, REF], np.zeros((nc, n))],
        ]
    )
    C = np.block([[Cp, np.zeros((n, nc))], [Du_y @ Cp, Cu]])
    D = np.block([[np.zeros((n, 3 * n)), np.zeros((n, n))], [Du_ref, np.zeros((n, n))]])
    notes = ""
    if ctrl.feedforward is not None:
        notes = f"feed-forward {ctrl.feedforward!r} left out (reference-only, does not move poles)"
    return ClosedLoop(
        A=frozen(A),
        B=frozen(B),
        C=frozen(C),
        D=frozen(D),
        n=n,
        state_names=_names(n, ("x", "x_dot")) + tuple(ctrl.state_names),
        input_names=_names(n, ("r", "r_dot", "r_ddot", "g")),
        output_names=_names(n, ("y", "u")),
        eig=checked_eigvals(A),
        controller=ctrl.name,
        notes=notes,
    )


def closed_loop_interconnect(plant, ctrl: LinearController, *, q=None, A1=None, A0=None) -> control.StateSpace:
    """The same loop wired by ``control.interconnect`` from named blocks (a differential check).

    Blocks: ``plant`` (inputs ``tau[i], g[i]``, output ``y[i]``) and ``ctrl``
    (the controller's own named realization).  Connections:
    ``plant.tau = ctrl.u``, ``ctrl.u_applied = ctrl.u``, ``ctrl.y = plant.y``.
    Inputs ``r, r_dot, r_ddot, g``; outputs ``y, u``.  ``plant`` (and ``q``,
    ``A1``, ``A0``) as in :func:`as_linearization`.
    """
    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    n = lin.n
    _checked_ctrl(ctrl, n)
    P = plant_ss(lin, "plant")
    K = ctrl.ss()
    K = control.ss(
        K.A, K.B, K.C, K.D, inputs=K.input_labels, outputs=K.output_labels, states=K.state_labels, name="ctrl"
    )
    conns = []
    for i in range(n):
        conns.append([f"plant.tau[{i}]", f"ctrl.u[{i}]"])
        conns.append([f"ctrl.u_applied[{i}]", f"ctrl.u[{i}]"])
        conns.append([f"ctrl.y[{i}]", f"plant.y[{i}]"])
    inplist = [f"ctrl.{b}[{i}]" for b in ("r", "r_dot", "r_ddot") for i in range(n)]
    inplist += [f"plant.g[{i}]" for i in range(n)]
    outlist = [f"plant.y[{i}]" for i in range(n)] + [f"ctrl.u[{i}]" for i in range(n)]
    return control.interconnect(
        [P, K],
        connections=conns,
        inplist=inplist,
        outlist=outlist,
        inputs=list(_names(n, ("r", "r_dot", "r_ddot", "g"))),
        outputs=list(_names(n, ("y", "u"))),
        name=f"loop-{ctrl.name}-ic",
        check_unused=False,
    )
