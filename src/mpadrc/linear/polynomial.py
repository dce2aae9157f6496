"""The closed-loop matrix polynomial P(s) of Eq. (54), its approximations (55)-(57), and the exact one.

With the control law in the form of Eq. (53), ``tau = -c0 beta0 (s+p)^2/s E``,
and the plant class of Eq. (21), ``s^2 X = -A1 s X - A0 X + G + B tau``,
multiplying by ``s`` gives ``P(s) X = s G + c0 B beta0 (s+p)^2 X*`` with
(signs restored; the extracted text lost every minus)

* Eq. (54): ``P(s) = s^3 I + (A1 + c0 B beta0) s^2 + (A0 + c0 B beta0 Lambda1) s + c0 B beta0 Lambda0``,
  ``Lambda1 = 2p I``, ``Lambda0 = p^2 I``;
* Eq. (55): ``A1`` and ``A0`` dropped, ``s^3 I + c0 B beta0 s^2 + c0 B beta0 Lambda1 s + c0 B beta0 Lambda0``;
* Eq. (56): the same with Lambda1, Lambda0 written out, ``s^3 I + c0 B beta0 (sI + pI)^2``
  (identical to Eq. (55) here, since Lambda1 = 2pI and Lambda0 = p^2 I always);
* Eq. (57): ``(sI + c0 B beta0)(sI + pI)^2``, roots ``eig(-c0 B beta0)`` and ``-p`` (2n times).

The *exact* polynomial replaces c0 by the ESO's H(s) = omega0^3/(s+omega0)^3,
which is what the realization implements (tests/sim/test_controllers.py pins
``U = -H(s) beta0 (s+p)^2/s (Y - R)``); multiplying by (s+omega0)^3:

``P_exact(s) = (s + omega0)^3 (s^3 I + A1 s^2 + A0 s) + omega0^3 B beta0 (s + p)^2`` (degree 6).

Its 6n roots are the closed-loop poles of the 8n-state realization except the
2n filter modes at ``-p`` that Eq. (53) cancels (see :mod:`closed_loop`).

Roots are computed as eigenvalues of the block-companion linearization of
the monic matrix polynomial after the change of variable ``s = gamma sigma``
(``gamma = max_k ||P_k||^(1/(d-k))``), which keeps the blocks of order one,
never from the scalar coefficients of det P(s): with omega0 = 3e4 those span
tens of orders of magnitude.  Each root carries its backward error
``sigma_min(P(lambda)) / sum_k |lambda|^k ||P_k||``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpadrc.errors import InputError
from mpadrc.linear._checks import (
    as_beta0,
    checked_eigvals,
    frozen,
    positive,
)
from mpadrc.linear.plant import as_linearization

__all__ = ["FORMS", "MatrixPolynomial", "matrix_polynomial", "closed_loop_polynomials", "polynomial_roots"]

#: Forms of P(s): the paper's Eq. (54)-(57) and the exact one (c0 -> H(s)).
FORMS: tuple[str, ...] = ("eq54", "eq55", "eq56", "eq57", "exact")

_EQUATION = {
    "eq54": "Eq. (54): s^3 I + (A1 + c0 B beta0) s^2 + (A0 + c0 B beta0 Lambda1) s + c0 B beta0 Lambda0",
    "eq55": "Eq. (55): s^3 I + c0 B beta0 s^2 + c0 B beta0 Lambda1 s + c0 B beta0 Lambda0",
    "eq56": "Eq. (56): s^3 I + c0 B beta0 (sI + pI)^2",
    "eq57": "Eq. (57): (sI + c0 B beta0)(sI + pI)^2",
    "exact": "exact: (s + omega0)^3 (s^3 I + A1 s^2 + A0 s) + omega0^3 B beta0 (s + p)^2",
}


@dataclass(frozen=True, eq=False)
class MatrixPolynomial:
    """A monic matrix polynomial ``sum_k coefficients[k] s^k`` and its roots.

    Attributes
    ----------
    form : str
        One of :data:`FORMS`.
    equation : str
        The formula, signs restored.
    coefficients : tuple of ndarray
        ``P_0, ..., P_d`` (ascending; ``P_d = I``).
    roots : ndarray of complex
        The ``d n`` roots of det P(s) (block-companion eigenvalues), sorted by
        decreasing real part.
    backward_error : ndarray
        Relative backward error of every root (~1e-16 means exact to
        rounding for a nearby polynomial).
    scale : float
        The ``gamma`` of ``s = gamma sigma`` used for the companion matrix.
    """

    form: str
    equation: str
    coefficients: tuple[np.ndarray, ...]
    roots: np.ndarray
    backward_error: np.ndarray
    scale: float

    @property
    def degree(self) -> int:
        return len(self.coefficients) - 1

    @property
    def max_real_part(self) -> float:
        return float(np.max(self.roots.real))

    @property
    def stable(self) -> bool:
        return bool(self.max_real_part < 0.0)

    def __call__(self, s: complex) -> np.ndarray:
        """Evaluate P(s) (Horner)."""
        out = np.zeros_like(self.coefficients[0], dtype=complex)
        for P in reversed(self.coefficients):
            out = out * s + P
        return out


def polynomial_roots(coefficients: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, float]:
    """Roots of det P(s) for a monic matrix polynomial (ascending coefficients).

    Returns ``(roots, backward_error, gamma)``.
    """
    coeffs = [np.asarray(P, dtype=float) for P in coefficients]
    d = len(coeffs) - 1
    n = coeffs[0].shape[0]
    if d < 1 or not np.allclose(coeffs[-1], np.eye(n), rtol=0, atol=0):
        raise InputError("coefficients must describe a monic matrix polynomial of degree >= 1")
    norms = [np.linalg.norm(P, 2) for P in coeffs]
    gamma = max([norms[k] ** (1.0 / (d - k)) for k in range(d) if norms[k] > 0] or [1.0])
    Q = [coeffs[k] * gamma ** (k - d) for k in range(d)]
    Cm = np.zeros((d * n, d * n))
    for k in range(d - 1):
        Cm[k * n : (k + 1) * n, (k + 1) * n : (k + 2) * n] = np.eye(n)
    for k in range(d):
        Cm[(d - 1) * n :, k * n : (k + 1) * n] = -Q[k]
    ev = checked_eigvals(Cm).values * gamma
    berr = np.empty(ev.size)
    for i, lam in enumerate(ev):
        val = np.zeros((n, n), dtype=complex)
        for P in reversed(coeffs):
            val = val * lam + P
        denom = sum(abs(lam) ** k * norms[k] for k in range(d + 1))
        berr[i] = np.linalg.svd(val, compute_uv=False)[-1] / denom
    return ev, berr, float(gamma)


def matrix_polynomial(
    plant,
    p: float,
    omega0: float | None,
    beta0,
    *,
    form: str,
    q=None,
    A1=None,
    A0=None,
    c0: float = 1.0,
) -> MatrixPolynomial:
    """Build one form of P(s) (Eq. 54-57 or the exact one) and its roots.

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        The plant of Eq. (21) (:func:`mpadrc.linear.as_linearization`; ``q``,
        ``A1``, ``A0`` likewise).
    p : float
        Filter pole (Eq. 26), > 0.
    omega0 : float or None
        ESO bandwidth; required for ``"exact"`` (the approximations (54)-(57)
        do not depend on it: None is accepted for them).
    beta0 : scalar, length-n list (diagonal) or (n, n)
    form : {"eq54", "eq55", "eq56", "eq57", "exact"}
    c0 : float
        The ESO gain of Eq. (49) (ignored by ``"exact"``), in (0, 1].
    """
    if form not in FORMS:
        raise InputError(f"form must be one of {FORMS}, got {form!r}")
    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    Bm, A1m, A0m = lin.B, lin.A1, lin.A0
    n = lin.n
    b0 = as_beta0(beta0, n)
    p = positive(p, "p")
    c0 = positive(c0, "c0")
    I = np.eye(n)
    K = c0 * Bm @ b0
    if form == "eq54":
        coeffs = [p * p * K, A0m + 2 * p * K, A1m + K, I]
    elif form in ("eq55", "eq56"):
        coeffs = [p * p * K, 2 * p * K, K, I]
    elif form == "eq57":
        # (sI + K)(s^2 I + 2p s I + p^2 I)
        coeffs = [p * p * K, p * p * I + 2 * p * K, 2 * p * I + K, I]
    else:
        if omega0 is None:
            raise InputError("omega0 is required for the exact polynomial")
        w = positive(omega0, "omega0")
        Kx = Bm @ b0
        w3 = w**3
        coeffs = [
            p * p * w3 * Kx,
            w3 * A0m + 2 * p * w3 * Kx,
            3 * w * w * A0m + w3 * A1m + w3 * Kx,
            3 * w * A0m + 3 * w * w * A1m + w3 * I,
            A0m + 3 * w * A1m + 3 * w * w * I,
            A1m + 3 * w * I,
            I,
        ]
    roots, berr, gamma = polynomial_roots(coeffs)
    return MatrixPolynomial(
        form=form,
        equation=_EQUATION[form],
        coefficients=tuple(frozen(P) for P in coeffs),
        roots=frozen(roots, complex),
        backward_error=frozen(berr),
        scale=gamma,
    )


def closed_loop_polynomials(
    plant, p: float, omega0: float, beta0, *, q=None, A1=None, A0=None, c0: float = 1.0
) -> dict[str, MatrixPolynomial]:
    """Every form of :data:`FORMS`, keyed by form name (Eq. 54-57 and the exact one).

    ``plant``, ``p``, ``omega0``, ``beta0``, ``q``, ``A1``, ``A0`` and ``c0`` are the arguments of
    :func:`matrix_polynomial`, the same for every form.
    """
    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    return {f: matrix_polynomial(lin, p, omega0, beta0, form=f, c0=c0) for f in FORMS}
