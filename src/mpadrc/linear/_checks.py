"""Boundary validation and trustworthy eigenvalues shared by :mod:`mpadrc.linear`.

Every public function of the package validates its arguments with the
checks of :mod:`mpadrc._validate` (re-exported here as ``positive``,
``nonnegative``, ``frozen`` and ``as_matrix``), so the messages (which name
the argument and the rule) are the same everywhere (docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

# The scalar and matrix checks are those of mpadrc._validate, re-exported under the names the linear
# modules import (as_matrix is _validate.square).
from mpadrc._validate import frozen, nonnegative, positive
from mpadrc._validate import square as as_matrix
from mpadrc.controllers.realization import as_gain_matrix
from mpadrc.plants.protocol import COND_LIMIT, input_matrix

__all__ = [
    "as_matrix",
    "as_input_matrix",
    "as_beta0",
    "positive",
    "nonnegative",
    "frozen",
    "EigenCheck",
    "checked_eigvals",
    "complex_pairs",
]

#: B is called singular when its condition number exceeds this (:data:`mpadrc.plants.protocol.COND_LIMIT`).
COND_LIMIT = COND_LIMIT

#: The plant input matrix B of Eq. (21): square, finite, nonsingular (Assumption 3); the plants' validator.
as_input_matrix = input_matrix


def as_beta0(value: Any, n: int, name: str = "beta0") -> np.ndarray:
    """beta0 of Eq. (27): a scalar (times I), a length-n list (diagonal) or an n x n matrix.

    The one rule shared with the controllers (:func:`mpadrc.controllers.as_gain_matrix`).
    """
    return as_gain_matrix(value, n, name)


@dataclass(frozen=True, eq=False)
class EigenCheck:
    """Eigenvalues with the figures that say whether to trust them.

    Attributes
    ----------
    values : ndarray of complex
        Eigenvalues, sorted by decreasing real part.
    condition : ndarray
        Eigenvalue condition numbers ``1/|y^H x|`` (unit left/right
        eigenvectors) of the balanced matrix; ``inf`` for a defective
        eigenvalue (a triple ESO root is nearly so: expect ~1e4-1e6 there).
    error_bound : ndarray
        First-order error estimate ``eps * ||A_bal||_2 * condition`` (rad/s).
    residual : float
        ``max ||A v - lambda v|| / (||A|| ||v||)`` on the original matrix.
    """

    values: np.ndarray
    condition: np.ndarray
    error_bound: np.ndarray
    residual: float

    @property
    def max_real_part(self) -> float:
        return float(np.max(self.values.real))

    @property
    def max_real_part_error(self) -> float:
        """Error bound of the eigenvalue with the largest real part."""
        return float(self.error_bound[0])


def checked_eigvals(A: np.ndarray) -> EigenCheck:
    """Eigenvalues of ``A`` after balancing, with condition numbers and a residual.

    The matrix is balanced (``scipy.linalg.matrix_balance``, a diagonal
    similarity) before the QR algorithm; the condition numbers come from the
    left and right eigenvectors of the balanced matrix.
    """
    A = np.asarray(A, dtype=float)
    if A.size == 0:
        empty = frozen(np.zeros(0, dtype=complex), complex)
        return EigenCheck(empty, frozen(np.zeros(0)), frozen(np.zeros(0)), 0.0)
    Ab, T = scipy.linalg.matrix_balance(A, permute=False)
    w, vl, vr = scipy.linalg.eig(Ab, left=True, right=True)
    vl = vl / np.linalg.norm(vl, axis=0)
    vr = vr / np.linalg.norm(vr, axis=0)
    dots = np.abs(np.sum(vl.conj() * vr, axis=0))
    with np.errstate(divide="ignore"):
        cond = np.where(dots > 0, 1.0 / dots, np.inf)
    nrm = np.linalg.norm(Ab, 2)
    err = np.finfo(float).eps * nrm * cond
    # residual on the original matrix: v = T vr
    v = T @ vr
    res = np.linalg.norm(A @ v - v * w[None, :], axis=0) / (np.linalg.norm(A, 2) * np.linalg.norm(v, axis=0))
    order = np.lexsort((w.imag, -w.real))
    return EigenCheck(
        values=frozen(w[order], complex),
        condition=frozen(cond[order]),
        error_bound=frozen(err[order]),
        residual=float(np.max(res)) if res.size else 0.0,
    )


def complex_pairs(values: np.ndarray) -> list[list[float]]:
    """Complex numbers as ``[re, im]`` lists (the JSON convention of the CLI)."""
    return [[float(z.real), float(z.imag)] for z in np.asarray(values, dtype=complex).ravel()]
