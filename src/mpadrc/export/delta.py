"""The exported realization: the controller's ZOH discretization in delta form.

The engine steps ``x+ = Ad x + Bd w`` (:meth:`LinearController.discretize`).  At high sample rates
``Ad = e^(A Ts)`` crowds near ``I``: stored in float32, ``Ad``'s entries keep only
``eps32 / (|lambda| Ts)`` of the relative information about the dynamics, and the observer's
(nearly triple) poles move by ``(eps32 / (|lambda| Ts))^(1/3)`` of their distance to 1.  The delta
form stores ``Delta = (Ad - I)`` instead (a matrix of size ``|lambda| Ts`` whose entries float32 holds
to ``eps32`` relative), and steps ``x+ = x + (Delta x + Bd w)`` (Middleton & Goodwin, *Digital
Control and Estimation: A Unified Approach*, 1990, Ch. 2: the delta operator ``(q - 1)/Ts``; here
``Ts`` is folded into the matrices).  It is the same linear map; only its rounding differs.

``Delta`` is computed without the cancellation of ``Ad - I``: with ``Gamma = int_0^Ts e^(A s) ds``
(the upper-right block of ``expm([[A, I], [0, 0]] Ts)``), ``Delta = A Gamma`` and ``Bd = Gamma B``
(exact identities of the ZOH discretization).  The back-calculation anti-windup gain is folded in
exactly as :meth:`LinearController.discretize` folds it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from mpadrc import _validate as _v
from mpadrc.controllers import LinearController

__all__ = ["DeltaForm", "delta_form"]


@dataclass(frozen=True, eq=False)
class DeltaForm:
    """``x+ = x + Delta x + Bd w``, ``u = Cu x + Du w`` (first ``n`` outputs of the controller).

    Attributes
    ----------
    Delta, Bd : ndarray
        ``Ad - I`` and the ZOH input matrix (inputs in the order of ``INPUT_BLOCKS``).
    Cu, Du : ndarray
        The commanded torque's rows of ``C``, ``D``.
    Ts : float
    controller : LinearController
    """

    Delta: np.ndarray
    Bd: np.ndarray
    Cu: np.ndarray
    Du: np.ndarray
    Ts: float
    controller: LinearController

    @property
    def Ad(self) -> np.ndarray:
        return np.eye(self.Delta.shape[0]) + self.Delta


def delta_form(ctrl: LinearController, Ts: float) -> DeltaForm:
    """The delta form of ``ctrl``'s exact ZOH discretization at ``Ts`` (module docstring).

    Parameters
    ----------
    ctrl : LinearController
        Any controller realization.
    Ts : float
        Sample period, s.
    """
    Ts = _v.positive(Ts, "Ts")
    ns = ctrl.n_states
    blk = np.zeros((2 * ns, 2 * ns))
    blk[:ns, :ns] = ctrl.A * Ts
    blk[:ns, ns:] = np.eye(ns) * Ts
    Gamma = scipy.linalg.expm(blk)[:ns, ns:]
    n = ctrl.n
    Delta, Bd = ctrl.A @ Gamma, Gamma @ ctrl.B
    if ctrl.windup_tracking:  # the back-calculation rule, folded in as LinearController.discretize does
        K = ctrl.windup_gain(Ts)
        Delta = Delta - K @ ctrl.C[:n]
        Bd = Bd - K @ ctrl.D[:n]
        Bd[:, 4 * n:] += K
    return DeltaForm(Delta=_v.frozen(Delta), Bd=_v.frozen(Bd),
                     Cu=_v.frozen(ctrl.C[:n]), Du=_v.frozen(ctrl.D[:n]), Ts=Ts, controller=ctrl)
