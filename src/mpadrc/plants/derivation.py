"""Symbolic mechanics shared by every symbolic plant: the Coriolis terms of an inertia matrix.

:class:`~mpadrc.plants.mechanical.MechanicalPlant` builds ``C(q, qd)`` and ``h = C qd`` of
``M(q) qdd + C(q, qd) qd + N(q) = tau + tau_ext`` from a symbolic ``M(q)`` with these two functions
(Christoffel symbols of the first kind; Spong, Hutchinson and Vidyasagar, *Robot Modeling and Control*,
2006, Sec. 7.3).
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

__all__ = ["christoffel_coriolis", "coriolis_vector"]


def _christoffel(dM: list[sp.Matrix], k: int, j: int, i: int) -> sp.Expr:
    """``c_ijk = 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k)``."""
    return sp.Rational(1, 2) * (dM[i][k, j] + dM[j][k, i] - dM[k][i, j])


def christoffel_coriolis(M: sp.Matrix, q: Sequence[sp.Symbol], qd: Sequence[sp.Symbol]) -> sp.Matrix:
    """Coriolis matrix of ``M`` from the Christoffel symbols of the first kind.

    ``C_kj = sum_i c_ijk qd_i`` with ``c_ijk = 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k)``.  With this choice
    ``Mdot - 2C`` is skew-symmetric for any symmetric ``M(q)`` (the passivity property).  ``q``, ``qd``: the
    coordinates and their rates (``n`` symbols each, ``n`` the size of ``M``).
    """
    q, qd = tuple(q), tuple(qd)
    n = M.shape[0]
    dM = [M.diff(qi) for qi in q]
    Cm = sp.zeros(n, n)
    for k in range(n):
        for j in range(n):
            Cm[k, j] = sum(_christoffel(dM, k, j, i) * qd[i] for i in range(n))
    return Cm


def coriolis_vector(M: sp.Matrix, q: Sequence[sp.Symbol], qd: Sequence[sp.Symbol]) -> sp.Matrix:
    """``h = C(q, qd) qd`` for the Christoffel ``C`` of ``M`` (quadratic in ``qd``; :func:`christoffel_coriolis`)."""
    q, qd = tuple(q), tuple(qd)
    n = M.shape[0]
    dM = [M.diff(qi) for qi in q]
    h = sp.zeros(n, 1)
    for k in range(n):
        h[k] = sum(_christoffel(dM, k, j, i) * qd[i] * qd[j] for i in range(n) for j in range(n))
    return h
