"""Theorem 1 and exact stability over a set of operating points of any plant (Eq. 21 models, one per point).

:func:`linearize_points` stacks the local models ``(A1, A0, B)`` of a plant at rows of ``q`` (with ``q'`` and the
torque giving ``q''``); :func:`sweep_points` evaluates every Theorem 1 condition and the exact MP-ADRC poles over
the stack in one batch (:func:`mpadrc.linear.batch.theorem1_batch`) and reports the worst case of each (its
signed margin, see :class:`~mpadrc.linear.batch.BatchResult`) and where it is attained.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpadrc.linear._checks import frozen
from mpadrc.linear.batch import CONDITION_IDS, BatchResult, theorem1_batch
from mpadrc.linear.theorem import DEFAULT_KAPPA

__all__ = ["WorstCase", "PointSweep", "linearize_points", "sweep_points"]


@dataclass(frozen=True)
class WorstCase:
    """The worst value of one quantity over a set and where it is attained."""

    id: str
    margin: float
    index: int
    point: tuple[float, ...]
    holds_everywhere: bool


@dataclass(frozen=True, eq=False)
class PointSweep:
    """Theorem 1 and exact stability over a set of operating points (or parameter sets).

    Attributes
    ----------
    points : ndarray (N, k)
        The set (``q`` over a working range, ``(t, q)`` along a trajectory, parameters and ``q`` over a
        parameter box).
    point_names : tuple of str
        Column names of ``points``.
    batch : BatchResult
        All conditions and exact stability per point.
    worst : dict of WorstCase
        Per condition id (smallest margin) and ``"exact_stability"``
        (margin ``-max_real_part``: negative means unstable somewhere).
    """

    points: np.ndarray
    point_names: tuple[str, ...]
    batch: BatchResult
    worst: dict[str, WorstCase]

    @property
    def theorem_holds_everywhere(self) -> bool:
        return bool(np.all(self.batch.theorem_holds))

    @property
    def stable_everywhere(self) -> bool:
        return bool(np.all(self.batch.stable))


def _worst(points: np.ndarray, batch: BatchResult) -> dict[str, WorstCase]:
    out = {}
    for k in CONDITION_IDS:
        m = np.asarray(batch.margin[k])
        i = int(np.argmin(m))
        out[k] = WorstCase(k, float(m[i]), i, tuple(float(v) for v in points[i]), bool(np.all(batch.holds[k])))
    m = -np.asarray(batch.max_real_part)
    i = int(np.argmin(m))
    out["exact_stability"] = WorstCase(
        "exact_stability", float(m[i]), i, tuple(float(v) for v in points[i]), bool(np.all(m > 0))
    )
    return out


def linearize_points(plant, q, qd=None, qdd=None):
    """Stacks ``(A1, A0, B)`` of the plant's local models at each row of ``q`` (N, n), with ``q'`` = ``qd`` and
    the torque that gives ``q''`` = ``qdd`` (default zeros: hold points).

    The torque is ``tau = M(q) (qdd - qdd_free)`` with ``qdd_free`` the acceleration at zero torque: exact,
    since ``q''`` is affine in ``tau`` with slope ``B = M^-1`` (Eq. (3); a linear plant's ``M`` is ``B^-1``).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    N, n = q.shape
    qd = np.zeros((N, n)) if qd is None else np.atleast_2d(np.asarray(qd, dtype=float))
    qdd = None if qdd is None else np.atleast_2d(np.asarray(qdd, dtype=float))
    A1 = np.empty((N, n, n))
    A0 = np.empty((N, n, n))
    B = np.empty((N, n, n))
    for i in range(N):
        if qdd is not None and np.any(qdd[i] != 0.0):
            free = plant.acceleration(q[i], qd[i], np.zeros(n))
            lin = plant.linearize(q[i], qd[i], np.asarray(plant.inertia(q[i])) @ (qdd[i] - free))
        else:
            lin = plant.linearize(q[i], qd[i])
        A1[i], A0[i], B[i] = lin.A1, lin.A0, lin.B
    return A1, A0, B


def sweep_points(
    B: np.ndarray,
    p: float,
    omega0: float,
    beta0,
    *,
    A1: np.ndarray | None = None,
    A0: np.ndarray | None = None,
    points: np.ndarray,
    point_names: tuple[str, ...],
    c0: float = 1.0,
    kappa: float = DEFAULT_KAPPA,
) -> PointSweep:
    """Evaluate stacks of local models (already computed) and find the worst cases.

    Parameters
    ----------
    B : ndarray (N, n, n)
        Input matrices of the local models of Eq. (21), one per point.
    p, omega0 : float
        MP-ADRC tuning (rad/s): controller pole ``p`` and observer bandwidth ``omega0``.
    beta0 : float or ndarray (n,) or (n, n)
        The input-gain estimate of MP-ADRC (a scalar is ``beta0 I``).
    A1, A0 : ndarray (N, n, n), optional
        Velocity and position matrices of Eq. (21) at each point (default zero).
    points : ndarray (N, k)
        The coordinates of each point (they only label the worst cases).
    point_names : tuple of str
        Names of the ``k`` columns of ``points``.
    c0 : float
        ``c0`` of Eq. (49) in Theorem 1's conditions.
    kappa : float
        The factor of Theorem 1's "much greater than" conditions (:data:`~mpadrc.linear.theorem.DEFAULT_KAPPA`).
    """
    batch = theorem1_batch(B, p, omega0, beta0, A1=A1, A0=A0, c0=c0, kappa=kappa)
    pts = frozen(np.atleast_2d(points))
    return PointSweep(points=pts, point_names=tuple(point_names), batch=batch, worst=_worst(pts, batch))
