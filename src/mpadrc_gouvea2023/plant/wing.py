"""The ornithopter wing of the paper, Eq. (1)-(3) and Appendix A, as one immutable object.

.. math:: M(q)\\,\\ddot q + C(q, \\dot q)\\,\\dot q + N(q) = \\tau + \\tau_v
   \\qquad \\ddot q = F(q, \\dot q, \\tau_v) + B(q)\\,\\tau,\\quad B = M^{-1}

Two variants share the interface (see ``docs/wing-model.md``):

* ``"derived"`` (default): Lagrange's equations of a uniform flat plate hinged
  at its root, under the convention of ``docs/architecture.md``
  (``R = Rx(gamma) Ry(beta) Rz(alpha)``); it reproduces the printed
  ``m12, m13, m23, m33`` of Appendix A exactly and ``N`` at
  ``alpha = gamma = 0``.
* ``"appendix-a"``: ``M`` and ``N`` exactly as printed in Appendix A, with the
  Christoffel ``C`` of that ``M``.  Its ``m11``, ``m22`` carry the extra
  ``3 l^2 cos^2(beta)`` and ``3 l^2`` (inside ``m (...)/12``), which no rigid
  body produces under this convention.

Working envelope: ``|beta| <= 80 deg`` (:data:`BETA_MAX_RAD`); ``alpha`` and
``gamma`` are unrestricted.  Both inertia matrices are singular at
``cos(beta) = 0`` (gimbal lock: ``det M`` is proportional to
``cos^2(beta)``) and their condition number grows like ``1/cos^2(beta)``.  The
properties (positive definiteness, ``Mdot - 2C`` skew, energy balance) are
tested on the envelope; methods that need ``M^-1`` raise :class:`ValueError`
when ``|cos(beta)| < 1e-6``; elsewhere outside the envelope they compute, but
:meth:`WingModel.in_envelope` returns False.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mpadrc.errors import InputError
from mpadrc.plants.protocol import Energy, Linearization, PlantKernel, PlantModel, WorkingRange
from mpadrc_gouvea2023.plant import _checks as _v
from mpadrc_gouvea2023.plant import _generated as gen
from mpadrc_gouvea2023.plant.aero import aero_kernel_params, aero_torque_kernel, span_quadrature
from mpadrc_gouvea2023.plant.kernels import (
    VARIANT_INDEX,
    pack_wing_params,
    wing_accel,
    wing_acceleration,
    wing_acceleration_reference,
    wing_computed_torque,
)
from mpadrc_gouvea2023.plant.params import AeroParams, WingParams, get_parameter_set

__all__ = ["AXIS_NAMES", "BETA_MAX_RAD", "KernelArgs", "VARIANTS", "VARIANT_LABELS", "WORKING_RANGE", "WingModel"]

#: Variant names accepted by :class:`WingModel`.
VARIANTS: tuple[str, ...] = tuple(VARIANT_INDEX)

#: How reports name each variant, and what it is (:meth:`WingModel.models`).
VARIANT_LABELS: dict[str, tuple[str, str]] = {
    "derived": ("derived M", "our derivation, docs/wing-model.md"),
    "appendix-a": ("Appendix A M (as printed)", "the paper's printed inertia"),
}

#: Edge of the working envelope, ``|beta| <= 80 deg``.
BETA_MAX_RAD: float = math.radians(80.0)

#: The wing's axes (paper Eq. (1)): flapping ``alpha``, feathering ``beta``, lead-lag ``gamma``.
AXIS_NAMES: tuple[str, ...] = ("alpha", "beta", "gamma")

#: The working range the analysis sweeps (the default grid of the paper study's envelope sweep):
#: alpha in [-pi, pi], beta in [-80, 80] deg (the envelope edge), gamma in [-pi/2, pi/2].
WORKING_RANGE = WorkingRange(
    q_lo=np.array([-math.pi, -BETA_MAX_RAD, -math.pi / 2]), q_hi=np.array([math.pi, BETA_MAX_RAD, math.pi / 2])
)

_COS_SINGULAR = 1e-6
_COMPLEX_STEP = 1e-20

_FUNCS = {
    "derived": (
        gen.mass_derived,
        gen.coriolis_matrix_derived,
        gen.coriolis_vector_derived,
        gen.gravity_derived,
        gen.potential_derived,
        gen.kinetic_derived,
    ),
    "appendix-a": (
        gen.mass_appendix,
        gen.coriolis_matrix_appendix,
        gen.coriolis_vector_appendix,
        gen.gravity_appendix,
        gen.potential_appendix,
        gen.kinetic_appendix,
    ),
}


@dataclass(frozen=True)
class KernelArgs:
    """Everything :func:`mpadrc_gouvea2023.plant.kernels.wing_acceleration` needs besides the state.

    Attributes
    ----------
    prm : numpy.ndarray (7,)
        ``[m, C, l, g, rho, C_N, aero_on]`` (``docs/architecture.md``).
    gl_x, gl_w : numpy.ndarray (n,)
        Gauss-Legendre span nodes on ``[0, l]`` and scaled weights.
    variant : int
        Kernel variant index (0 derived, 1 appendix-a).
    """

    prm: np.ndarray
    gl_x: np.ndarray
    gl_w: np.ndarray
    variant: int


@dataclass(frozen=True)
class WingModel:
    """Wing dynamics of Eq. (1)-(3) with the terms of Appendix A or of the derivation.

    Parameters
    ----------
    params : WingParams
        Mass ``m``, chord ``C``, span ``l``, gravity ``g`` (paper Table 1).
    variant : {"derived", "appendix-a"}
        Which inertia matrix and gravity vector to use (module docstring).
    aero : AeroParams
        Quasi-steady aerodynamics (``tau_v``, :mod:`mpadrc_gouvea2023.plant.aero`);
        ``AeroParams(enabled=False)`` switches it off.

    Notes
    -----
    A plant of the protocol (:mod:`mpadrc.plants.protocol`): ``n = 3``, axes
    ``alpha, beta, gamma`` (rad), its aerodynamics are its external torque
    and the wind (world axes, m/s) its extra input (``n_wind = 3``).

    Examples
    --------
    >>> import mpadrc
    >>> wing = mpadrc.plant("wing", "gouvea2023-sim1")  # or WingModel.from_set("gouvea2023-sim1")
    >>> M = wing.inertia([0.1, 0.2, 0.3])
    >>> bool(np.allclose(M, M.T))
    True
    """

    params: WingParams
    variant: str = "derived"
    aero: AeroParams = field(default_factory=AeroParams)
    _prm: np.ndarray = field(init=False, repr=False, compare=False)
    _gl_x: np.ndarray = field(init=False, repr=False, compare=False)
    _gl_w: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.params, WingParams):
            raise InputError(f"params must be a WingParams, got {type(self.params).__name__}")
        if self.variant not in VARIANT_INDEX:
            raise InputError(f"unknown variant {self.variant!r}; valid: {', '.join(VARIANTS)}")
        if not isinstance(self.aero, AeroParams):
            raise InputError(f"aero must be an AeroParams, got {type(self.aero).__name__}")
        prm = _v.frozen(aero_kernel_params(self.params, self.aero))
        gl_x, gl_w = (_v.frozen(a) for a in span_quadrature(self.params.span_m, self.aero.span_points))
        object.__setattr__(self, "_prm", prm)
        object.__setattr__(self, "_gl_x", gl_x)
        object.__setattr__(self, "_gl_w", gl_w)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_set(cls, name: str, variant: str = "derived", aero: AeroParams | None = None) -> WingModel:
        """Wing of the parameter set ``name`` (``"gouvea2023-sim1"``, ``"gouvea2023-sim2"``); ``variant`` is
        ``"derived"`` or ``"appendix-a"`` (the paper's printed equations), ``aero`` the aerodynamic parameters
        (default :class:`~mpadrc_gouvea2023.plant.params.AeroParams`).

        Unknown names raise :class:`ValueError` listing the valid ones
        (:func:`mpadrc.params.get_parameter_set`).
        """
        return cls(get_parameter_set(name), variant=variant, aero=AeroParams() if aero is None else aero)

    def parameter_values(self) -> dict[str, float]:
        """``{name: value}`` of the physical parameters (:class:`WingParams` fields), for parameter boxes."""
        p = self.params
        return {
            "wing_mass_kg": p.wing_mass_kg,
            "chord_m": p.chord_m,
            "span_m": p.span_m,
            "gravity_m_s2": p.gravity_m_s2,
        }

    def with_params(self, changes: dict | None = None, **values: float) -> WingModel:
        """The same wing with some :meth:`parameter_values` changed (``WingParams.with_changes``): the mapping
        ``changes`` and/or keyword ``values``."""
        new = dict(changes or {}) | values
        unknown = sorted(set(new) - set(self.parameter_values()))
        if unknown:
            raise InputError(f"unknown parameter(s) {unknown}; valid: {list(self.parameter_values())}")
        return WingModel(self.params.with_changes(**new), variant=self.variant, aero=self.aero)

    def with_variant(self, variant: str) -> WingModel:
        """The same wing with another variant."""
        return WingModel(self.params, variant=variant, aero=self.aero)

    def models(self) -> tuple[PlantModel, ...]:
        """The wing's two models of itself, derived then Appendix A (:func:`mpadrc.plants.protocol.plant_models`):
        this wing for its own variant, :meth:`with_variant` for the other."""
        return tuple(
            PlantModel(v, label, self if v == self.variant else self.with_variant(v), description)
            for v, (label, description) in VARIANT_LABELS.items()
        )

    def without_aero(self) -> WingModel:
        """The same wing with aerodynamics switched off (``tau_v = 0``)."""
        a = self.aero
        return WingModel(
            self.params,
            variant=self.variant,
            aero=AeroParams(a.air_density_kg_m3, a.normal_force_coefficient, a.span_points, enabled=False),
        )

    # ------------------------------------------------------------------ helpers
    @property
    def variant_index(self) -> int:
        """Kernel index of the variant (0 derived, 1 appendix-a)."""
        return VARIANT_INDEX[self.variant]

    def symbolic_model(self):
        """``M``, ``C``, ``N`` of this variant in sympy (:class:`~mpadrc.plants.protocol.SymbolicModel`), from
        :func:`mpadrc_gouvea2023.plant.derivation.model` (the expressions the numeric code is generated from), with the
        parameter set's mass, chord, span and gravity; the aerodynamic torque is external (not part of it)."""
        from mpadrc.plants.protocol import SymbolicModel
        from mpadrc_gouvea2023.plant import derivation as d

        s = d.symbols()
        dyn = d.model(self.variant)
        p = self.params
        values = {s.m: p.wing_mass_kg, s.C: p.chord_m, s.l: p.span_m, s.g: p.gravity_m_s2}
        return SymbolicModel(
            q=tuple(s.q),
            qd=tuple(s.qd),
            M=dyn.M,
            C=dyn.C,
            N=dyn.N,
            values=values,
            label=f"wing {p.name} ({self.variant}), mpadrc_gouvea2023.plant.derivation",
        )

    # ------------------------------------------------------------------ protocol attributes
    @property
    def name(self) -> str:
        """``"wing"``."""
        return "wing"

    @property
    def n(self) -> int:
        """Number of axes, 3."""
        return 3

    @property
    def n_wind(self) -> int:
        """Length of the wind input, 3 (world axes)."""
        return 3

    @property
    def axis_names(self) -> tuple[str, ...]:
        """``("alpha", "beta", "gamma")``."""
        return AXIS_NAMES

    @property
    def axis_units(self) -> tuple[str, ...]:
        """``("rad", "rad", "rad")``."""
        return ("rad", "rad", "rad")

    @property
    def params_name(self) -> str:
        """Name of the wing parameter set (``params.name``)."""
        return self.params.name

    @property
    def working_range(self) -> WorkingRange:
        """:data:`WORKING_RANGE` (the envelope the analysis sweeps)."""
        return WORKING_RANGE

    @staticmethod
    def _t_wind(t, wind):
        """Accept the former positional ``wind`` (4th argument) as well as ``t``, ``wind=``.

        Before the plant protocol the 4th positional argument was ``wind``; a
        3-vector there is still read as the wind (``t`` is a scalar, so the
        two cannot be confused).
        """
        if np.ndim(t) != 0:
            if wind is not None:
                raise InputError("give the wind once: as wind=, not also as the 4th argument")
            return 0.0, t
        return t, (0.0, 0.0, 0.0) if wind is None else wind

    def _p(self) -> tuple[float, float, float, float]:
        p = self.params
        return p.wing_mass_kg, p.chord_m, p.span_m, p.gravity_m_s2

    def _f(self, i: int):
        return _FUNCS[self.variant][i]

    @staticmethod
    def _check_regular(q: np.ndarray) -> None:
        if abs(math.cos(q[1])) < _COS_SINGULAR:
            raise InputError(
                f"q[1] (beta) = {float(q[1])!r} is at the singularity cos(beta) = 0 where M(q) is "
                f"singular; the working envelope is |beta| <= 80 deg"
            )

    def in_envelope(self, q) -> bool:
        """Whether ``q`` lies in the working envelope ``|beta| <= 80 deg``.

        ``beta`` is taken modulo ``2 pi`` into ``(-pi, pi]``.
        """
        q = _v.vector(q, "q", 3)
        beta = math.remainder(float(q[1]), 2.0 * math.pi)
        return abs(beta) <= BETA_MAX_RAD

    # ------------------------------------------------------------------ terms of Eq. (1)
    def inertia(self, q) -> np.ndarray:
        """Inertia matrix ``M(q)`` (3, 3), Eq. (1) / Appendix A (symmetric)."""
        q = _v.vector(q, "q", 3)
        m11, m12, m13, m22, m23, m33 = self._f(0)(q[0], q[1], q[2], *self._p())
        return np.array([[m11, m12, m13], [m12, m22, m23], [m13, m23, m33]])

    def coriolis(self, q, qd) -> np.ndarray:
        """Coriolis matrix ``C(q, qd)`` (3, 3) from the Christoffel symbols of ``M``.

        ``C_kj = sum_i 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k) qd_i``, so that
        ``Mdot - 2C`` is skew-symmetric.  The paper's printed ``C`` (Appendix A)
        is too damaged to transcribe and is not used.
        """
        q = _v.vector(q, "q", 3)
        qd = _v.vector(qd, "qd", 3)
        c = self._f(1)(q[0], q[1], q[2], qd[0], qd[1], qd[2], *self._p())
        return np.array(c).reshape(3, 3)

    def coriolis_vector(self, q, qd) -> np.ndarray:
        """``C(q, qd) qd`` (3,)."""
        q = _v.vector(q, "q", 3)
        qd = _v.vector(qd, "qd", 3)
        return np.array(self._f(2)(q[0], q[1], q[2], qd[0], qd[1], qd[2], *self._p()))

    def gravity(self, q) -> np.ndarray:
        """Gravity vector ``N(q) = dV/dq`` (3,), Eq. (1) / Appendix A."""
        q = _v.vector(q, "q", 3)
        return np.array(self._f(3)(q[0], q[1], q[2], *self._p()))

    def aero_torque(self, q, qd, wind=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Aerodynamic torque ``tau_v`` (3,) of :mod:`mpadrc_gouvea2023.plant.aero` (zero if off) at ``(q, qd)`` in the
        ``wind`` (m/s, world axes)."""
        q = _v.vector(q, "q", 3)
        qd = _v.vector(qd, "qd", 3)
        wind = _v.vector(wind, "wind", 3)
        out = np.empty(3)
        aero_torque_kernel(q, qd, wind, self._prm, self._gl_x, self._gl_w, out)
        return out

    def external(self, q, qd, t: float = 0.0, wind=None) -> np.ndarray:
        """External torque of the protocol: the aerodynamic torque ``tau_v`` at ``(q, qd)`` in the ``wind``
        (:meth:`aero_torque`; None is still air); ``t`` is unused (time-invariant)."""
        t, wind = self._t_wind(t, wind)
        return self.aero_torque(q, qd, wind)

    def acceleration(self, q, qd, tau, t: float = 0.0, wind=None) -> np.ndarray:
        """``qdd = M^-1 (tau + tau_v - C qd - N)`` (Eq. (2)) at ``(q, qd, tau)``, through the compiled kernel.

        ``t`` is unused (time-invariant); ``wind`` (m/s, world axes) defaults to still air.
        """
        t, wind = self._t_wind(t, wind)
        q = _v.vector(q, "q", 3)
        qd = _v.vector(qd, "qd", 3)
        tau = _v.vector(tau, "tau", 3)
        wind = _v.vector(wind, "wind", 3)
        self._check_regular(q)
        out = np.empty(3)
        wing_acceleration(q, qd, tau, wind, self._prm, self._gl_x, self._gl_w, self.variant_index, out)
        return out

    def acceleration_reference(self, q, qd, tau, wind=(0.0, 0.0, 0.0)) -> np.ndarray:
        """The same as :meth:`acceleration` at ``(q, qd, tau, wind)``, evaluated in plain numpy (benchmark
        baseline)."""
        q = _v.vector(q, "q", 3)
        qd = _v.vector(qd, "qd", 3)
        tau = _v.vector(tau, "tau", 3)
        wind = _v.vector(wind, "wind", 3)
        self._check_regular(q)
        return wing_acceleration_reference(q, qd, tau, wind, self._prm, self._gl_x, self._gl_w, self.variant_index)

    def input_matrix(self, q) -> np.ndarray:
        """``B(q) = M(q)^-1`` (3, 3), the input matrix of Eq. (3)."""
        q = _v.vector(q, "q", 3)
        self._check_regular(q)
        return np.linalg.inv(self.inertia(q))

    # ------------------------------------------------------------------ energy
    def energy(self, q, qd) -> Energy:
        """Kinetic ``1/2 qd^T M(q) qd`` and potential ``V(q)`` (``N = dV/dq``) energy, J."""
        q = _v.vector(q, "q", 3)
        qd = _v.vector(qd, "qd", 3)
        t = self._f(5)(q[0], q[1], q[2], qd[0], qd[1], qd[2], *self._p())
        v = self._f(4)(q[0], q[1], q[2], *self._p())
        return Energy(kinetic=float(t), potential=float(v))

    # ------------------------------------------------------------------ linearization
    def linearization(self, q, qd, tau, wind=(0.0, 0.0, 0.0)) -> Linearization:
        """Local model ``qdd ~ -A1 qd - A0 q + G + B tau + E wind`` about a point.

        ``A0 = -d(qdd)/dq``, ``A1 = -d(qdd)/d(qd)`` and the wind Jacobian ``E``
        are computed by complex-step differentiation (step 1e-20, exact to
        round-off, no subtractive cancellation) of the plain-numpy
        :func:`mpadrc_gouvea2023.plant.kernels.wing_acceleration_reference`, which is
        analytic in its arguments; ``B = M(q)^-1`` exactly (Eq. (3)).  ``G``
        makes the affine model exact at the point (Eq. (21) with constant
        ``G``).

        Raises
        ------
        ValueError
            For bad shapes, non-finite values, or ``cos(beta) ~ 0``.
        """
        q = _v.vector(q, "q", 3)
        qd = _v.vector(qd, "qd", 3)
        tau = _v.vector(tau, "tau", 3)
        wind = _v.vector(wind, "wind", 3)
        self._check_regular(q)
        args = (self._prm, self._gl_x, self._gl_w, self.variant_index)
        h = _COMPLEX_STEP

        def jac(which: int) -> np.ndarray:
            J = np.empty((3, 3))
            for k in range(3):
                x = (q.astype(complex), qd.astype(complex), tau.astype(complex), wind.astype(complex))
                x[which][k] += 1j * h
                J[:, k] = wing_acceleration_reference(*x, *args).imag / h
            return J

        A0 = -jac(0)
        A1 = -jac(1)
        E = jac(3)
        B = self.input_matrix(q)
        qdd0 = wing_acceleration_reference(q, qd, tau, wind, *args)
        G = qdd0 + A1 @ qd + A0 @ q - B @ tau - E @ wind
        return Linearization(
            A1=A1,
            A0=A0,
            B=B,
            G=G,
            x0=q,
            xd0=qd,
            tau0=tau,
            xdd0=qdd0,
            E=E,
            wind0=wind,
            method="complex-step",
            axis_names=AXIS_NAMES,
        )

    def hold_torque(self, q, qd=None, t: float = 0.0, wind=None) -> np.ndarray:
        """The torque making ``qdd = 0`` at ``(q, qd)``: ``C qd + N - tau_v`` (exact: affine in tau, Eq. (3));
        ``t`` is unused, ``wind`` (m/s, world axes) defaults to still air."""
        t, wind = self._t_wind(t, wind)
        q = _v.vector(q, "q", 3)
        qd = np.zeros(3) if qd is None else _v.vector(qd, "qd", 3)
        free = self.acceleration(q, qd, np.zeros(3), wind=wind)
        return -self.inertia(q) @ free

    def linearize(self, q, qd=None, tau=None, t: float = 0.0, wind=None) -> Linearization:
        """The protocol's linearization about ``q``: :meth:`linearization` with ``qd=None`` zero, ``tau=None``
        holding.

        ``t`` is unused (time-invariant); ``wind`` defaults to still air.
        """
        t, wind = self._t_wind(t, wind)
        qd = (0.0, 0.0, 0.0) if qd is None else qd
        tau = self.hold_torque(q, qd, wind=wind) if tau is None else tau
        return self.linearization(q, qd, tau, wind)

    # ------------------------------------------------------------------ kernels
    def kernel_params(self) -> np.ndarray:
        """The float64 parameter array ``prm`` of ``docs/architecture.md`` (a copy).

        ``[m, C, l, g, rho, C_N, aero_on]``; the span quadrature is in
        :meth:`kernel_args`.
        """
        return self._prm.copy()

    def kernel_args(self) -> KernelArgs:
        """``prm``, span quadrature ``gl_x``, ``gl_w`` and the variant index, for kernels."""
        return KernelArgs(
            prm=self._prm.copy(), gl_x=self._gl_x.copy(), gl_w=self._gl_w.copy(), variant=self.variant_index
        )

    def kernel(self) -> PlantKernel:
        """The contract kernel: :func:`~mpadrc_gouvea2023.plant.kernels.wing_accel` and
        :func:`~mpadrc_gouvea2023.plant.kernels.wing_computed_torque` with the packed ``prm`` of
        :func:`~mpadrc_gouvea2023.plant.kernels.pack_wing_params` (``docs/architecture.md``).
        """
        prm = pack_wing_params(self._prm, self._gl_x, self._gl_w, self.variant_index)
        return PlantKernel(
            accel=wing_accel,
            computed_torque=wing_computed_torque,
            prm=prm,
            n=3,
            n_wind=3,
            compiled=True,
            transition=None,
            label=f"wing {self.params.name} ({self.variant})",
        )

    def computed_torque(self, q, qd, qdd) -> np.ndarray:
        """Eq. (76): ``M(q) qdd + C(q, qd) qd + N(q)`` (no aerodynamic term, as the paper's PD)."""
        q = _v.vector(q, "q", 3)
        qd = _v.vector(qd, "qd", 3)
        qdd = _v.vector(qdd, "qdd", 3)
        return self.inertia(q) @ qdd + self.coriolis_vector(q, qd) + self.gravity(q)
