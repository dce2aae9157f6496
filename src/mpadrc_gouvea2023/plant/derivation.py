"""Symbolic derivation of the wing's rigid-body dynamics (paper Eq. (1), Appendix A).

The wing is a uniform rigid flat plate of mass ``m``, span ``l`` and chord
``C`` hinged at its root on a 3-DOF spherical joint, with joint angles
``q = [alpha, beta, gamma]`` about Z, Y and X.  This module derives, with
sympy, the terms of the paper's Eq. (1)

.. math::  M(q)\\,\\ddot q + C(q, \\dot q)\\,\\dot q + N(q) = \\tau + \\tau_v

for two variants that share one interface (:class:`Dynamics`):

``"derived"``
    Lagrange's equations of the plate under the convention fixed in
    ``docs/architecture.md``: ``R(q) = Rx(gamma) Ry(beta) Rz(alpha)``, body
    axes x = span, y = chord, z = normal, hinge inertia
    ``I = diag(m C^2/12, m l^2/3, m (C^2 + 4 l^2)/12)``, kinetic energy
    ``T = 1/2 omega_b^T I omega_b`` with ``omega_b = J_b(q) qd``, so
    ``M = J_b^T I J_b``; gravity along world +Z, ``V = -m g (R [l/2, 0, 0])_z``
    and ``N = dV/dq``; the Coriolis matrix from the Christoffel symbols of the
    first kind of ``M``.

``"appendix-a"``
    The inertia matrix and gravity vector exactly as printed in the paper's
    Appendix A (minus signs restored as in ``paper/NOTES.md``), with the
    Coriolis matrix computed from that printed ``M`` by the same Christoffel
    formula (so ``Mdot - 2C`` is skew-symmetric), and the potential whose
    gradient is the printed ``N`` (``V = m g (l/2) sin(beta)``; the printed
    ``4.9 l m cos(beta)`` is ``m g (l/2) cos(beta)`` with ``g = 9.8``).

:func:`appendix_findings` compares the two entry by entry and answers whether
any constant rigid-body inertia can produce the printed ``M``.  The findings
are summarised in ``docs/wing-model.md``.

This module is imported only by the code generator
(``python -m mpadrc_gouvea2023.plant.generate``) and by tests; the simulation uses the
generated numeric code in :mod:`mpadrc_gouvea2023.plant._generated`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from mpadrc.errors import InputError
from mpadrc.plants.derivation import christoffel_coriolis, coriolis_vector

__all__ = [
    "AppendixFindings",
    "Dynamics",
    "VARIANTS",
    "appendix_a_model",
    "appendix_findings",
    "body_jacobian",
    "derived_model",
    "hinge_inertia",
    "model",
    "printed_inertia",
    "rotation",
    "symbols",
]

#: Variant names, in kernel order (``variant`` index 0 and 1 of the kernels).
VARIANTS: tuple[str, ...] = ("derived", "appendix-a")


@dataclass(frozen=True)
class Symbols:
    """The sympy symbols every expression of this module is written in."""

    q: tuple[sp.Symbol, sp.Symbol, sp.Symbol]
    qd: tuple[sp.Symbol, sp.Symbol, sp.Symbol]
    m: sp.Symbol
    C: sp.Symbol
    l: sp.Symbol
    g: sp.Symbol


@lru_cache(maxsize=1)
def symbols() -> Symbols:
    """Joint angles, rates and parameters (m, C, l, g) as real sympy symbols."""
    q = sp.symbols("alpha beta gamma", real=True)
    qd = sp.symbols("alpha_d beta_d gamma_d", real=True)
    m, C, l, g = sp.symbols("m C l g", positive=True)
    return Symbols(q=tuple(q), qd=tuple(qd), m=m, C=C, l=l, g=g)


def _rx(x: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[1, 0, 0], [0, sp.cos(x), -sp.sin(x)], [0, sp.sin(x), sp.cos(x)]])


def _ry(x: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[sp.cos(x), 0, sp.sin(x)], [0, 1, 0], [-sp.sin(x), 0, sp.cos(x)]])


def _rz(x: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[sp.cos(x), -sp.sin(x), 0], [sp.sin(x), sp.cos(x), 0], [0, 0, 1]])


def rotation() -> sp.Matrix:
    """Body-to-world rotation ``R(q) = Rx(gamma) Ry(beta) Rz(alpha)`` (docs/architecture.md)."""
    a, b, c = symbols().q
    return _rx(c) * _ry(b) * _rz(a)


def body_jacobian() -> sp.Matrix:
    """``J_b(q)`` with ``omega_b = J_b qd`` (body-axis angular velocity).

    World angular velocity ``omega_w = J_w qd`` with
    ``J_w = [Rx Ry e_z, Rx e_y, e_x]`` and ``omega_b = R^T omega_w``; the
    result is ``[[0, sin a, cos a cos b], [0, cos a, -sin a cos b], [1, 0, sin b]]``,
    singular exactly where ``cos(beta) = 0`` (gimbal lock).
    """
    a, b, c = symbols().q
    ex, ey, ez = sp.Matrix([1, 0, 0]), sp.Matrix([0, 1, 0]), sp.Matrix([0, 0, 1])
    jw = sp.Matrix.hstack(_rx(c) * _ry(b) * ez, _rx(c) * ey, ex)
    return sp.simplify(rotation().T * jw)


def hinge_inertia() -> sp.Matrix:
    """Inertia of the plate about the hinge in body axes (x span, y chord, z normal).

    A uniform plate ``[0, l] x [-C/2, C/2]``: ``I_xx = m C^2/12`` (about the
    span axis), ``I_yy = m l^2/3`` (about the chord axis through the root),
    ``I_zz = I_xx + I_yy = m (C^2 + 4 l^2)/12``; products of inertia vanish by
    symmetry about the span axis.
    """
    s = symbols()
    m, C, l = s.m, s.C, s.l
    return sp.diag(m * C**2 / 12, m * l**2 / 3, m * (C**2 + 4 * l**2) / 12)


def printed_inertia() -> sp.Matrix:
    """The inertia matrix of Appendix A as printed (minus signs restored, NOTES.md).

    ``m11 = m (C^2 + 3 l^2 cos^2 b + 4 l^2)/12``, ``m12 = 0``,
    ``m13 = m sin b (C^2 + 4 l^2)/12``,
    ``m22 = m (-C^2 cos^2 a + C^2 + 4 l^2 cos^2 a + 3 l^2)/12``,
    ``m23 = m cos a cos b sin a (C^2 - 4 l^2)/12``,
    ``m33 = m (C^2 cos^2 a cos^2 b + C^2 sin^2 b + 4 l^2 cos^2 b sin^2 a + 4 l^2 sin^2 b)/12``.
    """
    s = symbols()
    a, b, _ = s.q
    m, C, l = s.m, s.C, s.l
    ca, sa, cb, sb = sp.cos(a), sp.sin(a), sp.cos(b), sp.sin(b)
    m11 = m * (C**2 + 3 * l**2 * cb**2 + 4 * l**2) / 12
    m13 = m * sb * (C**2 + 4 * l**2) / 12
    m22 = m * (-(C**2) * ca**2 + C**2 + 4 * l**2 * ca**2 + 3 * l**2) / 12
    m23 = m * ca * cb * sa * (C**2 - 4 * l**2) / 12
    m33 = m * (C**2 * ca**2 * cb**2 + C**2 * sb**2 + 4 * l**2 * cb**2 * sa**2 + 4 * l**2 * sb**2) / 12
    return sp.Matrix([[m11, 0, m13], [0, m22, m23], [m13, m23, m33]])


@dataclass(frozen=True)
class Dynamics:
    """Symbolic terms of Eq. (1) for one variant.

    Attributes
    ----------
    variant : str
        ``"derived"`` or ``"appendix-a"``.
    M : sympy.Matrix
        Inertia matrix ``M(q)`` (3x3, symmetric).
    C : sympy.Matrix
        Christoffel Coriolis matrix ``C(q, qd)`` (3x3).
    h : sympy.Matrix
        Coriolis/centrifugal vector ``C(q, qd) qd`` (3,).
    N : sympy.Matrix
        Gravity vector ``N(q)`` (3,).
    V : sympy.Expr
        Potential energy with ``N = dV/dq``.
    T : sympy.Expr
        Kinetic energy ``1/2 qd^T M qd``.
    """

    variant: str
    M: sp.Matrix
    C: sp.Matrix
    h: sp.Matrix
    N: sp.Matrix
    V: sp.Expr
    T: sp.Expr


def _kinetic(M: sp.Matrix) -> sp.Expr:
    qd = sp.Matrix(symbols().qd)
    return sp.expand((qd.T * M * qd)[0, 0] / 2)


@lru_cache(maxsize=1)
def derived_model() -> Dynamics:
    """Lagrangian dynamics of the plate under the architecture convention (Eq. (1)).

    ``M = J_b^T I J_b`` (:func:`body_jacobian`, :func:`hinge_inertia`),
    ``V = -m g (R(q) [l/2, 0, 0])_z`` (gravity along world +Z, world Z down),
    ``N = grad V``; ``C`` by :func:`mpadrc.plants.derivation.christoffel_coriolis`.
    """
    s = symbols()
    jb = body_jacobian()
    M = (jb.T * hinge_inertia() * jb).applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
    r_cm = rotation() * sp.Matrix([s.l / 2, 0, 0])
    V = sp.expand(-s.m * s.g * r_cm[2])
    N = sp.Matrix([V.diff(qi) for qi in s.q])
    return Dynamics(
        variant="derived",
        M=M,
        C=christoffel_coriolis(M, s.q, s.qd),
        h=coriolis_vector(M, s.q, s.qd),
        N=N,
        V=V,
        T=_kinetic(M),
    )


@lru_cache(maxsize=1)
def appendix_a_model() -> Dynamics:
    """Appendix A's printed ``M`` and ``N``, with ``C`` from the printed ``M``.

    The printed gravity vector ``N = [0, 4.9 l m cos(beta), 0]`` is written
    ``m g (l/2) cos(beta)`` (``g = 9.8`` reproduces the printed 4.9).  It is
    the gradient of ``V = m g (l/2) sin(beta)``, which is therefore used as
    this variant's potential energy.
    """
    s = symbols()
    M = printed_inertia()
    V = s.m * s.g * s.l / 2 * sp.sin(s.q[1])
    N = sp.Matrix([0, s.m * s.g * s.l / 2 * sp.cos(s.q[1]), 0])
    return Dynamics(
        variant="appendix-a",
        M=M,
        C=christoffel_coriolis(M, s.q, s.qd),
        h=coriolis_vector(M, s.q, s.qd),
        N=N,
        V=V,
        T=_kinetic(M),
    )


def model(variant: str) -> Dynamics:
    """The :class:`Dynamics` of ``variant`` (``"derived"`` or ``"appendix-a"``)."""
    if variant == "derived":
        return derived_model()
    if variant == "appendix-a":
        return appendix_a_model()
    raise InputError(f"unknown variant {variant!r}; valid: {', '.join(VARIANTS)}")


@dataclass(frozen=True)
class AppendixFindings:
    """How the printed Appendix A relates to the derived model (all proved symbolically).

    Attributes
    ----------
    entry_matches : dict
        ``"m11"`` ... ``"m33"`` -> True where printed and derived entries are
        identical as functions of q.
    difference : sympy.Matrix
        ``M_printed - M_derived``; equals
        ``(m l^2 / 4) diag(cos^2 beta, 1, 0)``.
    implied_body_inertia : sympy.Matrix
        ``J_b^{-T} M_printed J_b^{-1}``: the only body-axis inertia that could
        produce the printed ``M`` under this convention.
    implied_inertia_constant : bool
        Whether that matrix is constant in q (it is not: it depends on alpha
        and beta), i.e. whether any rigid body can produce the printed ``M``.
    extras_are_com_translation_zyx : bool
        Whether the difference is exactly ``m (l/2)^2 J_u^T J_u`` with
        ``u = Rz(alpha) Ry(beta) e_x`` (the span direction under the
        yaw-pitch-roll order), i.e. the translational kinetic energy
        ``1/2 m |v_G|^2`` of the centre of mass at ``l/2`` along ``u``.
    printed_n_is_gradient : bool
        Whether the printed ``N`` is curl-free (it is the gradient of
        ``m g (l/2) sin(beta)``).
    printed_n_equals_derived_at_zero_alpha_gamma : bool
        Whether printed and derived ``N`` agree at ``alpha = gamma = 0``.
    printed_n_equals_derived : bool
        Whether they agree everywhere (they do not).
    printed_n_is_zyx_com_gradient : bool
        Whether the printed ``N`` is the gradient of ``-m g (l/2) u_z`` with
        the same ``u`` as above.
    """

    entry_matches: dict[str, bool]
    difference: sp.Matrix
    implied_body_inertia: sp.Matrix
    implied_inertia_constant: bool
    extras_are_com_translation_zyx: bool
    printed_n_is_gradient: bool
    printed_n_equals_derived_at_zero_alpha_gamma: bool
    printed_n_equals_derived: bool
    printed_n_is_zyx_com_gradient: bool


def _is_zero(e: sp.Expr) -> bool:
    return sp.simplify(sp.expand_trig(sp.expand(e))) == 0


@lru_cache(maxsize=1)
def appendix_findings() -> AppendixFindings:
    """Compare Appendix A with the derived model symbolically (see :class:`AppendixFindings`).

    Takes a few seconds (sympy simplification).
    """
    s = symbols()
    a, b, c = s.q
    m, l, g = s.m, s.l, s.g
    der, app = derived_model(), appendix_a_model()
    diff = (app.M - der.M).applyfunc(lambda e: sp.simplify(sp.expand_trig(e)))
    names = {(0, 0): "m11", (0, 1): "m12", (0, 2): "m13", (1, 1): "m22", (1, 2): "m23", (2, 2): "m33"}
    matches = {name: _is_zero(diff[i, j]) for (i, j), name in names.items()}

    jb = body_jacobian()
    jbi = jb.inv()
    implied = (jbi.T * app.M * jbi).applyfunc(sp.simplify)
    constant = all(implied.diff(v).applyfunc(sp.simplify) == sp.zeros(3, 3) for v in s.q)

    # span direction under the yaw-pitch-roll order: [ca cb, sa cb, -sb]
    u = _rz(a) * _ry(b) * sp.Matrix([1, 0, 0])
    ju = u.jacobian(s.q)
    extras = m * (l / 2) ** 2 * ju.T * ju
    extras_ok = all(_is_zero(e) for e in (extras - diff))

    nq = app.N
    curl = [nq[1].diff(a) - nq[0].diff(b), nq[2].diff(b) - nq[1].diff(c), nq[0].diff(c) - nq[2].diff(a)]
    grad_ok = all(_is_zero(e) for e in curl)
    at0 = (app.N - der.N).subs({a: 0, c: 0})
    eq0 = all(_is_zero(e) for e in at0)
    eq_all = all(_is_zero(e) for e in (app.N - der.N))
    v_zyx = -m * g * (l / 2) * u[2]
    zyx_ok = all(_is_zero(v_zyx.diff(qi) - ni) for qi, ni in zip(s.q, nq, strict=True))
    return AppendixFindings(
        entry_matches=matches,
        difference=diff,
        implied_body_inertia=implied,
        implied_inertia_constant=constant,
        extras_are_com_translation_zyx=extras_ok,
        printed_n_is_gradient=grad_ok,
        printed_n_equals_derived_at_zero_alpha_gamma=eq0,
        printed_n_equals_derived=eq_all,
        printed_n_is_zyx_com_gradient=zyx_ok,
    )


if __name__ == "__main__":  # pragma: no cover
    f = appendix_findings()
    print("entry matches:", f.entry_matches)
    print("M_printed - M_derived =", f.difference)
    print("implied body inertia constant in q:", f.implied_inertia_constant)
    print("implied body inertia:", f.implied_body_inertia)
    print("extras = CoM translational KE (ZYX span direction):", f.extras_are_com_translation_zyx)
    print("printed N is a gradient:", f.printed_n_is_gradient)
    print("printed N = derived N at alpha=gamma=0:", f.printed_n_equals_derived_at_zero_alpha_gamma)
    print("printed N = derived N everywhere:", f.printed_n_equals_derived)
    print("printed N = grad of ZYX CoM potential:", f.printed_n_is_zyx_com_gradient)
