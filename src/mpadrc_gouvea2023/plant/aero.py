r"""Quasi-steady blade-element aerodynamics of the flat-plate wing (``tau_v``).

The paper writes the wing dynamics as ``M q'' + C q' + N = tau + tau_v``
(Eq. (1)) and prints the aerodynamic torque ``tau_v`` in Appendix A as a
quasi-steady drag model driven by the wind ``V_i = [V_ix, V_iy, V_iz]``.  In
the available text that expression is too damaged to transcribe (minus signs,
fraction bars and sub-scripts are lost), so this module implements a
quasi-steady blade-element model of the same flat plate instead, derived from
first principles and verified by the tests in ``tests/plants/test_aero.py``.

Model
-----
Conventions are those of ``docs/architecture.md``: ``q = [alpha, beta, gamma]``,
body-to-world rotation ``R(q) = Rx(gamma) Ry(beta) Rz(alpha)``, body x along
the span (hinge at r = 0, tip at r = l), body y along the chord, body z normal
to the plate, world angular velocity ``omega_w = J_w(q) q'`` with
``J_w = [Rx Ry e_z, Rx e_y, e_x]`` and ``omega_b = R^T omega_w``.  Wind
``V`` is in world axes (m/s).

1. Plate normal ``n = R e_z``; span line ``p(r) = r R e_x``, ``0 <= r <= l``;
   its velocity ``v(r) = omega_w x p(r)``; relative air velocity
   ``v_rel(r) = V - v(r)``.
2. Normal component of the relative air velocity

   .. math:: v_n(r) = v_{rel}(r)\cdot n = V\cdot n + r\,\omega_{b,y},

   because ``(omega_w x R e_x) . R e_z = omega_b . (e_x x e_z) = -omega_b,y``.
   With the convention above ``V . n = V_x s_b - V_y s_g c_b + V_z c_g c_b``
   and ``omega_b,y = c_a beta' - s_a c_b gamma'``.
3. Normal force per unit span, acting on the span line along the normal in
   the direction of the normal relative flow:

   .. math:: dF(r) = \tfrac12 \rho\, C_N\, C\; v_n |v_n|\; n\, dr.

4. Torque about the hinge, ``T = \int_0^l p \times dF`` =
   ``-(1/2 rho C_N C S) R e_y`` with

   .. math:: S = \int_0^l r\, v_n(r) |v_n(r)|\, dr .

5. Generalized torque (virtual work), ``tau_v = J_w^T T`` =
   ``-(1/2 rho C_N C S) g`` with ``g = J_b^T e_y = [0, c_a, -s_a c_b]`` the
   row of the body Jacobian ``J_b = R^T J_w`` that gives ``omega_b,y = g . q'``.

``S`` is evaluated by Gauss-Legendre quadrature on ``[0, l]``
(:func:`span_quadrature`).  ``v_n`` is affine in ``r``, so the integrand is
piecewise cubic: the rule is exact (from 2 points) whenever ``v_n`` keeps its
sign on the span, in particular in still air, and converges where the flow
reverses along the span (a kink at ``r = -V.n / omega_b,y``).

Properties (tested): ``tau_v = 0`` when ``V . n = 0`` and ``q' = 0``; in still
air the aerodynamic power is ``tau_v . q' = -1/2 rho C_N C |omega_b,y|^3 l^4/4
<= 0``; ``tau_v`` is linear in ``rho`` and ``C_N``; ``tau_v,1 = 0`` identically,
because a force along the plate normal has no moment about the normal axis
through the hinge, which is the alpha (lead-lag) axis ``J_w e_1 = R e_z``.

What the model ignores
----------------------
* The chord-wise distribution of the load: the force acts on the span line
  (mid-chord), taken as the centre of pressure of a flat plate near normal
  incidence.  Consequently rotation about the span axis (``omega_b,x``, which
  feathering ``gamma`` produces) is not damped.  :func:`aero_torque_chordwise_kernel`
  adds an optional chord-wise Gauss-Legendre quadrature
  (``v_n(r, y) = V.n + r omega_b,y - y omega_b,x``) that damps it; it is off
  by default and reduces exactly to the span-line model with one chord point.
* Tangential (skin-friction) forces, so lead-lag sweep is not damped.
* Added mass, circulation, wake and other unsteady effects, and the
  dependence of ``C_N`` on the angle of attack.
* The paper's own ``tau_v`` (Appendix A), which cannot be transcribed.

Parameters enter through the kernel parameter array ``prm`` of
``docs/architecture.md``: indices 1 (C, chord), 2 (l, span), 4 (rho), 5 (C_N)
and 6 (aerodynamics on = 1.0 / off = 0.0; off writes zeros).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mpadrc.errors import InputError
from mpadrc_gouvea2023.plant import _checks as _v
from mpadrc_gouvea2023.plant.params import AeroParams, WingParams

__all__ = [
    "aero_kernel_params",
    "aero_torque",
    "aero_torque_chordwise_kernel",
    "aero_torque_core",
    "aero_torque_kernel",
    "aero_torque_reference",
    "chord_quadrature",
    "span_quadrature",
]

_MAX_POINTS = 64


def span_quadrature(span_m: float, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on the span ``[0, l]``.

    Parameters
    ----------
    span_m : float
        Span ``l`` (m), > 0.
    n_points : int
        Number of points, 1 to 64.  The rule integrates polynomials of degree
        ``2 n_points - 1`` exactly.

    Returns
    -------
    gl_x, gl_w : numpy.ndarray
        Nodes ``r_i`` in ``(0, l)`` and weights already scaled to the interval
        (they sum to ``l``), float64, C-contiguous, shape ``(n_points,)``.

    Examples
    --------
    >>> x, w = span_quadrature(0.279, 8)
    >>> float(w.sum())  # doctest: +ELLIPSIS
    0.279...
    """
    span = _v.positive(span_m, "span_m")
    n = _v.integer(n_points, "n_points", low=1, high=_MAX_POINTS)
    xi, wi = np.polynomial.legendre.leggauss(n)
    gl_x = np.ascontiguousarray(0.5 * span * (xi + 1.0))
    gl_w = np.ascontiguousarray(0.5 * span * wi)
    return gl_x, gl_w


def chord_quadrature(chord_m: float, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights across the chord ``[-C/2, C/2]``.

    Used only by the optional chord-wise model
    (:func:`aero_torque_chordwise_kernel`).  With ``n_points = 1`` the single
    node is ``y = 0`` with weight ``C``, which reproduces the span-line model.

    Parameters
    ----------
    chord_m : float
        Chord ``C`` (m), > 0.
    n_points : int
        Number of points, 1 to 64.

    Returns
    -------
    gc_y, gc_w : numpy.ndarray
        Nodes and weights (summing to ``C``), float64, shape ``(n_points,)``.
    """
    chord = _v.positive(chord_m, "chord_m")
    n = _v.integer(n_points, "n_points", low=1, high=_MAX_POINTS)
    xi, wi = np.polynomial.legendre.leggauss(n)
    return np.ascontiguousarray(0.5 * chord * xi), np.ascontiguousarray(0.5 * chord * wi)


@njit(cache=True, fastmath=False)
def aero_torque_kernel(q, qd, wind, prm, gl_x, gl_w, out):  # noqa: D417
    """Generalized aerodynamic torque ``tau_v`` of the span-line model (compiled).

    Implements the model of the module docstring (the stand-in for the
    paper's ``tau_v`` of Eq. (1) / Appendix A): ``v_n(r) = V.n + r omega_b,y``,
    ``S = sum_i w_i r_i v_n(r_i) |v_n(r_i)|``,
    ``tau_v = -(1/2) rho C_N C S [0, cos a, -sin a cos b]``.

    Parameters
    ----------
    q, qd : float64[3]
        Joint angles ``[alpha, beta, gamma]`` (rad) and their rates (rad/s).
    wind : float64[3]
        Wind velocity in world axes (m/s).
    prm : float64[7]
        Kernel parameter array (``docs/architecture.md``); uses indices
        1 (C), 2 (l, only through the nodes), 4 (rho), 5 (C_N), 6 (on/off).
    gl_x, gl_w : float64[n]
        Span nodes and weights from :func:`span_quadrature`.
    out : float64[3]
        Receives ``tau_v`` (N m).  Nothing is allocated.
    """
    aero_torque_core(
        np.sin(q[0]),
        np.cos(q[0]),
        np.sin(q[1]),
        np.cos(q[1]),
        np.sin(q[2]),
        np.cos(q[2]),
        qd,
        wind,
        prm,
        gl_x,
        gl_w,
        out,
    )


@njit(cache=True, fastmath=False)
def aero_torque_core(sa, ca, sb, cb, sg, cg, qd, wind, prm, gl_x, gl_w, out):  # noqa: D417
    """:func:`aero_torque_kernel` with the sines and cosines of ``q`` given.

    The trigonometric functions cost most of the kernel (about 7 ns each);
    a caller that already has ``sin``/``cos`` of ``alpha, beta, gamma``
    (the wing's inertia terms need them) passes them here to share them.

    Parameters
    ----------
    sa, ca, sb, cb, sg, cg : float
        ``sin``/``cos`` of ``alpha``, ``beta``, ``gamma``.
    qd, wind, prm, gl_x, gl_w, out
        As in :func:`aero_torque_kernel`.
    """
    if prm[6] == 0.0:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
        return
    # V . n with n = R e_z = [sb, -sg cb, cg cb]
    a = wind[0] * sb - wind[1] * sg * cb + wind[2] * cg * cb
    # omega_b,y = g . qd, g = J_b^T e_y = [0, ca, -sa cb]
    g1 = ca
    g2 = -sa * cb
    b = g1 * qd[1] + g2 * qd[2]
    s = 0.0
    for i in range(gl_x.shape[0]):
        r = gl_x[i]
        v = a + b * r
        s += gl_w[i] * r * v * abs(v)
    k = -0.5 * prm[4] * prm[5] * prm[1] * s
    out[0] = 0.0
    out[1] = k * g1
    out[2] = k * g2


@njit(cache=True, fastmath=False)
def aero_torque_chordwise_kernel(q, qd, wind, prm, gl_x, gl_w, gc_y, gc_w, out):  # noqa: D417
    """``tau_v`` with an additional chord-wise quadrature (optional model, compiled).

    The load is integrated over the plate area instead of the span line:
    ``v_n(r, y) = V.n + r omega_b,y - y omega_b,x``, pressure
    ``1/2 rho C_N v_n |v_n|`` along ``n``, body torque density
    ``f (y, -r, 0)``, generalized torque ``J_b^T`` of it, i.e.
    ``tau_v = 1/2 rho C_N (S_y h - S_r g)`` with ``h = J_b^T e_x =
    [0, sin a, cos a cos b]``, ``g = J_b^T e_y``,
    ``S_y = sum w y v_n|v_n|`` and ``S_r = sum w r v_n|v_n|`` over the
    tensor grid.  Rotation about the span axis (feathering) is then damped.

    Parameters
    ----------
    q, qd, wind, prm, gl_x, gl_w, out
        As in :func:`aero_torque_kernel` (``prm[1]`` is not used: the chord
        enters through ``gc_y, gc_w``).
    gc_y, gc_w : float64[m]
        Chord nodes and weights from :func:`chord_quadrature`.
    """
    if prm[6] == 0.0:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
        return
    sa = np.sin(q[0])
    ca = np.cos(q[0])
    sb = np.sin(q[1])
    cb = np.cos(q[1])
    sg = np.sin(q[2])
    cg = np.cos(q[2])
    a = wind[0] * sb - wind[1] * sg * cb + wind[2] * cg * cb
    g1 = ca
    g2 = -sa * cb
    h1 = sa
    h2 = ca * cb
    wy = g1 * qd[1] + g2 * qd[2]
    wx = h1 * qd[1] + h2 * qd[2]
    sy = 0.0
    sr = 0.0
    for i in range(gl_x.shape[0]):
        r = gl_x[i]
        ai = a + wy * r
        fy = 0.0
        fr = 0.0
        for j in range(gc_y.shape[0]):
            y = gc_y[j]
            v = ai - wx * y
            f = gc_w[j] * v * abs(v)
            fy += f * y
            fr += f
        sy += gl_w[i] * fy
        sr += gl_w[i] * r * fr
    k = 0.5 * prm[4] * prm[5]
    out[0] = 0.0
    out[1] = k * (sy * h1 - sr * g1)
    out[2] = k * (sy * h2 - sr * g2)


def _rx(t):
    c, s = np.cos(t), np.sin(t)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.array([[one, zero, zero], [zero, c, -s], [zero, s, c]])


def _ry(t):
    c, s = np.cos(t), np.sin(t)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.array([[c, zero, s], [zero, one, zero], [-s, zero, c]])


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.array([[c, -s, zero], [s, c, zero], [zero, zero, one]])


def aero_torque_reference(q, qd, wind, prm, gl_x, gl_w, gc_y=None, gc_w=None) -> np.ndarray:
    """Plain-numpy reference of the same model, written directly from its definition.

    Unlike the kernels it does not use the simplified ``v_n`` formula: it
    builds ``R(q)`` and ``J_w(q)`` from the elementary rotations, forms the
    points ``p = R (r e_x + y e_y)``, their velocities ``omega_w x p``, the
    relative air velocity, the normal force and ``J_w^T sum p x dF``.  It is
    therefore an independent check of the kernels' algebra.

    It is complex-step friendly: every operation is analytic in ``q``, ``qd``
    and ``wind`` (``v|v|`` is written ``v * sqrt(v * v)``, whose principal
    square root gives ``d(v|v|)/dv = 2|v|`` under the complex step for
    ``v != 0``), so ``imag(f(x + i h e_k)) / h`` is the exact derivative.
    No ``abs`` or comparison is applied to a possibly complex quantity.

    Parameters
    ----------
    q, qd, wind : array_like (3,)
        As in :func:`aero_torque_kernel`; may be complex.
    prm : array_like (7,)
        Kernel parameter array (real).
    gl_x, gl_w : array_like (n,)
        Span nodes and weights.
    gc_y, gc_w : array_like (m,), optional
        Chord nodes and weights.  If omitted the force acts on the span line
        (one chord node ``y = 0`` of weight ``C = prm[1]``), the default model.

    Returns
    -------
    numpy.ndarray (3,)
        ``tau_v``, of the common dtype of the inputs (float64 or complex128).
    """
    q = np.asarray(q)
    qd = np.asarray(qd)
    wind = np.asarray(wind)
    prm = np.asarray(prm, dtype=float)
    dtype = np.result_type(q, qd, wind, np.float64)
    if prm[6] == 0.0:
        return np.zeros(3, dtype=dtype)
    gl_x = np.asarray(gl_x, dtype=float)
    gl_w = np.asarray(gl_w, dtype=float)
    if gc_y is None:
        gc_y = np.zeros(1)
        gc_w = np.array([prm[1]])
    gc_y = np.asarray(gc_y, dtype=float)
    gc_w = np.asarray(gc_w, dtype=float)
    alpha, beta, gamma = q[0], q[1], q[2]
    rx, ry, rz = _rx(gamma), _ry(beta), _rz(alpha)
    rot = rx @ ry @ rz
    e_x, e_y, e_z = np.eye(3)
    jw = np.stack([rx @ ry @ e_z, rx @ e_y, e_x], axis=1)
    omega_w = jw @ qd
    normal = rot[:, 2]
    rr, yy = np.meshgrid(gl_x, gc_y, indexing="ij")
    weights = np.outer(gl_w, gc_w).ravel()
    body_pts = np.stack([rr.ravel(), yy.ravel(), np.zeros(rr.size)], axis=1)
    pts = body_pts @ rot.T  # world positions, (K, 3)
    v_plate = np.cross(omega_w, pts)
    v_rel = wind - v_plate
    v_n = v_rel @ normal
    pressure = 0.5 * prm[4] * prm[5] * v_n * np.sqrt(v_n * v_n)
    forces = (weights * pressure)[:, None] * normal[None, :]
    torque_w = np.cross(pts, forces).sum(axis=0)
    return jw.T @ torque_w


def aero_kernel_params(wing: WingParams, aero: AeroParams | None = None) -> np.ndarray:
    """The kernel parameter array ``prm`` (layout of ``docs/architecture.md``).

    Equal to ``WingModel.kernel_params()``; provided here so that the
    aerodynamics can be used and tested on its own.
    """
    if not isinstance(wing, WingParams):
        raise InputError(f"wing must be a WingParams, got {type(wing).__name__}")
    aero = AeroParams() if aero is None else aero
    if not isinstance(aero, AeroParams):
        raise InputError(f"aero must be an AeroParams, got {type(aero).__name__}")
    return np.array(
        [
            wing.wing_mass_kg,
            wing.chord_m,
            wing.span_m,
            wing.gravity_m_s2,
            aero.air_density_kg_m3,
            aero.normal_force_coefficient,
            1.0 if aero.enabled else 0.0,
        ],
        dtype=np.float64,
    )


def aero_torque(
    q,
    qd,
    wind=(0.0, 0.0, 0.0),
    *,
    wing: WingParams,
    aero: AeroParams | None = None,
    chord_points: int = 0,
) -> np.ndarray:
    """Validated convenience evaluation of ``tau_v`` (paper Eq. (1), model above).

    Parameters
    ----------
    q, qd : array_like (3,)
        Joint angles (rad) and rates (rad/s), finite.
    wind : array_like (3,)
        Wind in world axes (m/s), finite.
    wing : WingParams
        Plate geometry (chord, span).
    aero : AeroParams, optional
        Density, ``C_N``, number of span points, on/off.  Default
        ``AeroParams()``.
    chord_points : int
        0 (default) for the span-line model; ``>= 1`` for the chord-wise
        model with that many chord points.

    Returns
    -------
    numpy.ndarray (3,)
        ``tau_v`` in N m.

    Raises
    ------
    ValueError
        For a wrong shape, a non-finite entry or a bad ``chord_points``; the
        message names the argument.

    Examples
    --------
    >>> from mpadrc_gouvea2023.plant.params import get_parameter_set
    >>> tau = aero_torque([0, 0, 0], [0, 1.0, 0], wing=get_parameter_set("sim1"))
    >>> bool(tau[1] < 0)  # still air resists the flapping rate
    True
    """
    q = _v.vector(q, "q", 3)
    qd = _v.vector(qd, "qd", 3)
    wind = _v.vector(wind, "wind", 3)
    prm = aero_kernel_params(wing, aero)
    n_span = (AeroParams() if aero is None else aero).span_points
    gl_x, gl_w = span_quadrature(wing.span_m, n_span)
    chord_points = _v.integer(chord_points, "chord_points", low=0, high=_MAX_POINTS)
    out = np.empty(3)
    if chord_points == 0:
        aero_torque_kernel(q, qd, wind, prm, gl_x, gl_w, out)
    else:
        gc_y, gc_w = chord_quadrature(wing.chord_m, chord_points)
        aero_torque_chordwise_kernel(q, qd, wind, prm, gl_x, gl_w, gc_y, gc_w, out)
    return out
