"""Compiled wing kernels: the acceleration of Eq. (2), the hot loop of every simulation.

``wing_acceleration(q, qd, tau, wind, prm, gl_x, gl_w, variant, out)`` follows
``docs/architecture.md``: it writes

.. math:: \\ddot q = M(q)^{-1} \\left(\\tau + \\tau_v - C(q, \\dot q)\\,\\dot q - N(q)\\right)

(paper Eq. (1)-(2)) into ``out`` without allocating.  ``M``, ``C qd`` and
``N`` come from the generated module :mod:`mpadrc_gouvea2023.plant._generated`
(one common-subexpression pass ``terms_*``), ``tau_v`` from
:func:`mpadrc_gouvea2023.plant.aero.aero_torque_kernel` when ``prm[6] != 0``, and the
3x3 symmetric system is solved by an explicit LDL^T factorisation.

:func:`wing_acceleration_reference` is the same function in plain numpy
(pure-Python generated terms, :func:`mpadrc_gouvea2023.plant.aero.aero_torque_reference`,
``numpy.linalg.solve``).  It is the benchmark baseline and, because every
operation in it is complex-analytic, the function that
:meth:`mpadrc_gouvea2023.plant.wing.WingModel.linearize` differentiates by complex step.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mpadrc_gouvea2023.plant import _generated as gen
from mpadrc_gouvea2023.plant.aero import aero_torque_core, aero_torque_reference

__all__ = [
    "PRM_HEADER",
    "VARIANT_INDEX",
    "pack_wing_params",
    "solve_sym3",
    "wing_accel",
    "wing_computed_torque",
    "wing_acceleration",
    "wing_acceleration_reference",
    "wing_terms_reference",
]

#: Kernel index of each variant name (``variant`` argument of the kernels).
VARIANT_INDEX: dict[str, int] = {"derived": 0, "appendix-a": 1}

# The aerodynamic kernel (``aero_torque_core``: ``aero_torque_kernel`` with the
# sines/cosines of q given, shared with the inertia terms), compiled from the
# very same Python source as in ``mpadrc_gouvea2023.plant.aero`` but inlined at the
# numba IR level into ``wing_acceleration``.  A plain call passes arrays across
# a function boundary and costs ~100 ns of reference counting per call even
# when the branch is not taken (measured, benchmarks/README.md); the inlined
# copy cannot drift from the original because it is the original's ``py_func``.
_aero_inline = njit(inline="always")(aero_torque_core.py_func)


@njit(cache=True, inline="always")
def solve_sym3(m11, m12, m13, m22, m23, m33, r1, r2, r3):
    """Solve the symmetric 3x3 system ``M x = r`` by LDL^T (no pivoting, no allocation).

    Valid for symmetric positive definite ``M`` (the inertia matrix of Eq. (1)
    on the working envelope); returns ``(x1, x2, x3)``.  A singular ``M``
    gives inf/nan, which the caller's envelope check must exclude.
    """
    d1 = m11
    l21 = m12 / d1
    l31 = m13 / d1
    d2 = m22 - l21 * m12
    l32 = (m23 - l31 * m12) / d2
    d3 = m33 - l31 * m13 - l32 * l32 * d2
    y2 = r2 - l21 * r1
    y3 = r3 - l31 * r1 - l32 * y2
    x3 = y3 / d3
    x2 = y2 / d2 - l32 * x3
    x1 = r1 / d1 - l21 * x2 - l31 * x3
    return x1, x2, x3


@njit(cache=True, inline="always")
def wing_acceleration(q, qd, tau, wind, prm, gl_x, gl_w, variant, out):
    """Joint acceleration of the wing, paper Eq. (2), written into ``out``.

    ``qdd = M(q)^-1 (tau + tau_v - C(q, qd) qd - N(q))`` (Eq. (1) solved for
    ``qdd``), with the terms of Appendix A (``variant = 1``) or of the
    derivation (``variant = 0``), see :mod:`mpadrc_gouvea2023.plant.derivation`.

    Parameters
    ----------
    q, qd : float64[3]
        Joint angles ``[alpha, beta, gamma]`` (rad) and rates (rad/s).
    tau : float64[3]
        Actuator torque (N m).
    wind : float64[3]
        Wind velocity in world axes (m/s); used only by the aerodynamics.
    prm : float64[7]
        ``[m, C, l, g, rho, C_N, aero_on]`` (``docs/architecture.md``).
    gl_x, gl_w : float64[n]
        Span quadrature nodes and weights on ``[0, l]``.
    variant : int
        0 = derived, 1 = appendix-a.
    out : float64[3]
        Receives ``qdd`` (rad/s^2).  It is also used as scratch for ``tau_v``,
        so it must not alias the inputs.

    Notes
    -----
    Declared ``inline="always"``: numba-compiled callers (the simulation
    engine) get the body inlined, which removes the per-call array reference
    counting; from Python it is an ordinary compiled function.  numba's cache
    does not track other files: after editing ``aero.py`` or the generated
    terms, clear the ``__pycache__`` numba cache files (``*.nbi``/``*.nbc``).

    No validation is done here (hot path); :class:`mpadrc_gouvea2023.plant.wing.WingModel`
    validates at the boundary.  ``M`` is singular at ``cos(beta) = 0``.
    """
    m = prm[0]
    c = prm[1]
    span = prm[2]
    g = prm[3]
    sa = np.sin(q[0])
    ca = np.cos(q[0])
    sb = np.sin(q[1])
    cb = np.cos(q[1])
    sg = np.sin(q[2])
    cg = np.cos(q[2])
    t1 = tau[0]
    t2 = tau[1]
    t3 = tau[2]
    if prm[6] != 0.0:
        _aero_inline(sa, ca, sb, cb, sg, cg, qd, wind, prm, gl_x, gl_w, out)
        t1 += out[0]
        t2 += out[1]
        t3 += out[2]
    if variant == 0:
        m11, m12, m13, m22, m23, m33, f1, f2, f3 = gen.terms_trig_derived(
            sa, ca, sb, cb, sg, cg, qd[0], qd[1], qd[2], m, c, span, g
        )
    else:
        m11, m12, m13, m22, m23, m33, f1, f2, f3 = gen.terms_trig_appendix(
            sa, ca, sb, cb, sg, cg, qd[0], qd[1], qd[2], m, c, span, g
        )
    x1, x2, x3 = solve_sym3(m11, m12, m13, m22, m23, m33, t1 - f1, t2 - f2, t3 - f3)
    out[0] = x1
    out[1] = x2
    out[2] = x3


_TERMS_PY = {0: gen.terms_derived.py_func, 1: gen.terms_appendix.py_func}


def wing_terms_reference(q, qd, prm, variant: int) -> tuple[np.ndarray, np.ndarray]:
    """``M(q)`` (3x3) and ``C(q, qd) qd + N(q)`` (3,) in plain numpy (complex-safe).

    Uses the pure-Python form of the generated ``terms_*`` function, so real
    or complex ``q``, ``qd`` are accepted.
    """
    terms = _TERMS_PY[int(variant)](q[0], q[1], q[2], qd[0], qd[1], qd[2], prm[0], prm[1], prm[2], prm[3])
    m11, m12, m13, m22, m23, m33, f1, f2, f3 = terms
    M = np.array([[m11, m12, m13], [m12, m22, m23], [m13, m23, m33]])
    return M, np.array([f1, f2, f3])


def wing_acceleration_reference(q, qd, tau, wind, prm, gl_x, gl_w, variant: int) -> np.ndarray:
    """Plain-numpy evaluation of :func:`wing_acceleration` (Eq. (2)); returns ``qdd``.

    Every operation is complex-analytic in ``q``, ``qd``, ``tau`` and ``wind``
    (the aerodynamics writes ``v|v|`` as ``v sqrt(v v)``), so complex-step
    differentiation of this function gives exact Jacobians.
    """
    q = np.asarray(q)
    qd = np.asarray(qd)
    tau = np.asarray(tau)
    M, f = wing_terms_reference(q, qd, prm, variant)
    rhs = tau - f
    if prm[6] != 0.0:
        rhs = rhs + aero_torque_reference(q, qd, wind, prm, gl_x, gl_w)
    return np.linalg.solve(M, rhs)


# ---------------------------------------------------------------------------- the plant contract
#: Length of the fixed head of the packed contract ``prm`` (``[m, C, l, g, rho, C_N, aero_on, variant, n_span]``).
PRM_HEADER = 9

_COS_SINGULAR = 1e-6


def pack_wing_params(prm7: np.ndarray, gl_x: np.ndarray, gl_w: np.ndarray, variant: int) -> np.ndarray:
    """One float64 array for the contract kernels (``docs/architecture.md``, kernel table).

    ``[m, C, l, g, rho, C_N, aero_on, variant, n_span, gl_x (n_span), gl_w (n_span)]``: the first
    seven entries are the ``prm`` of :func:`wing_acceleration`, unchanged.
    """
    prm7 = np.asarray(prm7, dtype=np.float64)
    gl_x = np.asarray(gl_x, dtype=np.float64)
    gl_w = np.asarray(gl_w, dtype=np.float64)
    if prm7.shape != (7,) or gl_x.shape != gl_w.shape or gl_x.ndim != 1:
        raise ValueError("pack_wing_params: prm7 must have 7 entries and gl_x, gl_w the same length")
    return np.concatenate([prm7, [float(variant), float(gl_x.size)], gl_x, gl_w])


@njit(cache=True)
def wing_accel(q, qd, tau, t, wind, prm, out):
    """Contract kernel of the wing (:mod:`mpadrc.plants.protocol`): Eq. (2) into ``out``.

    The same arithmetic as :func:`wing_acceleration` (it is called), with the
    packed ``prm`` of :func:`pack_wing_params`; ``t`` is unused (the wing is
    time-invariant), ``wind`` is float64[3] in world axes.  Returns 0, or 3
    when ``|cos(beta)| < 1e-6`` (``M`` singular; ``out`` untouched).
    """
    if abs(np.cos(q[1])) < _COS_SINGULAR:
        return 3
    ns = int(prm[8])
    wing_acceleration(
        q,
        qd,
        tau,
        wind,
        prm,
        prm[PRM_HEADER : PRM_HEADER + ns],
        prm[PRM_HEADER + ns : PRM_HEADER + 2 * ns],
        int(prm[7]),
        out,
    )
    return 0


@njit(cache=True)
def wing_computed_torque(q, qd, qdd, t, prm, out):
    """Contract computed torque of the wing, Eq. (76): ``M(q) qdd + C(q, qd) qd + N(q)`` (no aerodynamics)."""
    if int(prm[7]) == 0:
        m11, m12, m13, m22, m23, m33, f1, f2, f3 = gen.terms_derived(
            q[0], q[1], q[2], qd[0], qd[1], qd[2], prm[0], prm[1], prm[2], prm[3]
        )
    else:
        m11, m12, m13, m22, m23, m33, f1, f2, f3 = gen.terms_appendix(
            q[0], q[1], q[2], qd[0], qd[1], qd[2], prm[0], prm[1], prm[2], prm[3]
        )
    out[0] = m11 * qdd[0] + m12 * qdd[1] + m13 * qdd[2] + f1
    out[1] = m12 * qdd[0] + m22 * qdd[1] + m23 * qdd[2] + f2
    out[2] = m13 * qdd[0] + m23 * qdd[1] + m33 * qdd[2] + f3
