"""Augmented PD with computed-torque feed-forward, paper Eq. (76)-(77).

``tau = M(q_d) q_d'' + C(q_d, q_d') q_d' + N(q_d) - K_v (q' - q_d') - K_p (q - q_d)``
(Eq. 76), where the derivatives in the feedback term are obtained with the
filter ``s / (tau_d s + 1)`` of Eq. (77) applied to the measured output and
to the reference.  Since the filter is linear, filtering ``q`` and ``q_d``
separately and subtracting equals filtering ``e = q - q_d`` once; the
realization uses the single filter (n states instead of 2n, the same
transfer from every input).  The feed-forward uses the reference's exact
derivatives and is marked ``feedforward="computed-torque"``: it is a
function of the reference only, evaluated with the plant model by whoever
closes the loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpadrc import _validate as _v
from mpadrc.controllers.realization import (
    LinearController,
    as_gain_matrix,
    gain_axes,
)

__all__ = ["PDGains", "augmented_pd"]


@dataclass(frozen=True, eq=False)
class PDGains:
    """K_p, K_v (n x n) and the derivative-filter time constant tau_d (s)."""

    Kp: np.ndarray
    Kv: np.ndarray
    tau_d: float


def augmented_pd(Kp, Kv, tau_d: float, *, n: int | None = None, feedforward: bool = True) -> LinearController:
    """Build the augmented-PD realization (Eq. 76-77).

    Parameters
    ----------
    Kp, Kv : scalar, list (diagonal, one gain per axis) or n x n matrix
        The paper's Table 2 uses K_p = 4096, K_v = 89.6 (scalars: the
        paper does not give the matrix form; a scalar means times I).  A
        list or matrix fixes the number of axes ``n``.  Entries 0 or of
        magnitude in [1e-19, 1e19] (:func:`mpadrc._validate.magnitudes`).
    tau_d : float
        Time constant of the derivative filter (Eq. 77), s, in [1e-19, 1e19]
        (the realization holds ``Kv / tau_d``); the paper uses 1e-4, 1e-3 and 1e-2.
    n : int, optional
        Number of axes; needed only when both gains are scalars.
    feedforward : bool
        Include the computed-torque feed-forward (default True); the engine
        takes it from ``simulate(..., feedforward_plant=...)``.

    States: the filter state ``x_f`` with ``x_f' = (e - x_f)/tau_d`` and
    filtered derivative ``e_dot_f = (e - x_f)/tau_d``.  Outputs: ``u`` and
    the recorded ``e_dot_f``.
    """
    tau_d = _v.rate(tau_d, "tau_d", unit="s")
    n = gain_axes(n, Kp=Kp, Kv=Kv)
    Kpm = as_gain_matrix(Kp, n, "Kp")
    Kvm = as_gain_matrix(Kv, n, "Kv")
    g = PDGains(Kp=Kpm, Kv=Kvm, tau_d=tau_d)
    I = np.eye(n)
    blk = lambda i: slice(i * n, (i + 1) * n)  # noqa: E731
    Y, R = blk(0), blk(1)
    A = -I / tau_d
    B = np.zeros((n, 5 * n))
    B[:, Y] = I / tau_d
    B[:, R] = -I / tau_d
    C = np.zeros((2 * n, n))
    D = np.zeros((2 * n, 5 * n))
    # u = -Kp e - Kv (e - x_f)/tau_d
    C[blk(0), :] = Kvm / tau_d
    D[blk(0), Y] = -(Kpm + Kvm / tau_d)
    D[blk(0), R] = Kpm + Kvm / tau_d
    C[blk(1), :] = -I / tau_d
    D[blk(1), Y] = I / tau_d
    D[blk(1), R] = -I / tau_d
    axes = range(n)
    return LinearController(
        name="pd",
        n=n,
        A=_v.frozen(A),
        B=_v.frozen(B),
        C=_v.frozen(C),
        D=_v.frozen(D),
        state_names=tuple(f"x_f[{i}]" for i in axes),
        output_names=tuple(f"{nm}[{i}]" for nm in ("u", "e_dot_f") for i in axes),
        state_scale=_v.frozen(np.ones(n)),
        feedforward="computed-torque" if feedforward else None,
        clamp_states=(),
        design=g,
        notes=f"tau_d={tau_d}",
    )
