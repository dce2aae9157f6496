"""The linear second-order plant of Eq. (21), any n, as a plant of the protocol.

Eq. (21) of the paper writes the class of plants MP-ADRC is designed for as

.. math:: \\ddot x = -A_1 \\dot x - A_0 x + G(t) + B \\tau ,

with ``x`` in R^n.  :class:`LinearPlant` implements it (``G`` constant, a
function of time, or zero) and the plant protocol of
:mod:`mpadrc.plants.protocol`.  Read as a mechanical plant (square,
invertible ``B``): ``M = B^-1``, ``C = B^-1 A1`` (constant), ``N(x) = B^-1 A0 x``
and ``tau_ext(t) = B^-1 G(t)``, so that ``M x'' + C x' + N = tau + tau_ext`` is
Eq. (21).

Kernel ``prm`` layout (``n`` from the length of ``q``), all row-major::

    prm = [A1 (n*n), A0 (n*n), B (n*n), B^-1 (n*n, zeros if B is singular), G (n)]

with ``G`` zero when it is a function of time (the kernel then calls it).
``kernel().transition`` holds the continuous-time pieces ``(A, Bc, g)`` of
``d/dt [x, x'] = A [x, x'] + Bc tau + g`` for a constant ``G`` (``g`` None when
``G = 0``); :func:`zoh` turns them into the exact zero-order-hold step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from numba import njit

from mpadrc import _validate as _v
from mpadrc.errors import InputError
from mpadrc.plants._compile import fallback_warning, ns_per_call, try_njit
from mpadrc.plants.protocol import STATUS_OK, Linearization, PlantKernel, WorkingRange, state_matrix

__all__ = ["LinearPlant", "zoh"]

_COND_MAX = 1e14


@njit(cache=True, inline="always")
def _accel_core(q, qd, tau, g, prm, out):
    n = q.shape[0]
    nn = n * n
    for i in range(n):
        s = g[i]
        for j in range(n):
            s += -prm[i * n + j] * qd[j] - prm[nn + i * n + j] * q[j] + prm[2 * nn + i * n + j] * tau[j]
        out[i] = s


@njit(cache=True, inline="always")
def _ctorque_core(q, qd, qdd, g, prm, out):
    n = q.shape[0]
    nn = n * n
    for i in range(n):
        s = 0.0
        for j in range(n):
            inner = qdd[j] - g[j]
            for k in range(n):
                inner += prm[j * n + k] * qd[k] + prm[nn + j * n + k] * q[k]
            s += prm[3 * nn + i * n + j] * inner
        out[i] = s


@njit(cache=True)
def linear_accel(q, qd, tau, t, wind, prm, out):
    """Eq. (21) with constant ``G``: ``out = -A1 qd - A0 q + G + B tau`` (contract kernel)."""
    n = q.shape[0]
    _accel_core(q, qd, tau, prm[4 * n * n : 4 * n * n + n], prm, out)
    return STATUS_OK


@njit(cache=True)
def linear_computed_torque(q, qd, qdd, t, prm, out):
    """``out = B^-1 (qdd + A1 qd + A0 q - G)`` (Eq. (76) for Eq. (21), constant ``G``)."""
    n = q.shape[0]
    _ctorque_core(q, qd, qdd, prm[4 * n * n : 4 * n * n + n], prm, out)


def _time_varying_kernels(g_fun):
    """Compiled kernels calling a compiled ``G(t)`` (a numba dispatcher)."""

    @njit
    def accel(q, qd, tau, t, wind, prm, out):
        _accel_core(q, qd, tau, g_fun(t), prm, out)
        return STATUS_OK

    @njit
    def ctorque(q, qd, qdd, t, prm, out):
        _ctorque_core(q, qd, qdd, g_fun(t), prm, out)

    return accel, ctorque


def _python_kernels(g_fun, n):
    """Plain-Python kernels (same arithmetic) for a ``G(t)`` numba cannot compile."""
    acc_core = _accel_core.py_func
    ct_core = _ctorque_core.py_func

    def accel(q, qd, tau, t, wind, prm, out):
        acc_core(q, qd, tau, np.asarray(g_fun(t), dtype=float).reshape(n), prm, out)
        return STATUS_OK

    def ctorque(q, qd, qdd, t, prm, out):
        ct_core(q, qd, qdd, np.asarray(g_fun(t), dtype=float).reshape(n), prm, out)

    return accel, ctorque


def zoh(transition: tuple, Ts: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact zero-order-hold step of ``d/dt z = A z + Bc tau + g`` over ``Ts``.

    Returns ``(Phi, Gamma, gamma)`` with ``z[k+1] = Phi z[k] + Gamma tau[k] + gamma``
    (``gamma`` zeros when ``g`` is None), from one matrix exponential of the
    augmented matrix ``[[A, Bc, g], [0, 0, 0]]`` (Van Loan).

    Parameters
    ----------
    transition : tuple
        ``(A, Bc, g)`` of :attr:`PlantKernel.transition`.
    Ts : float
        Step (s), > 0.
    """
    A, Bc, g = transition
    Ts = _v.real(Ts, "Ts")
    if Ts <= 0:
        raise InputError(f"Ts must be > 0, got {Ts}")
    m, p = Bc.shape
    aug = np.zeros((m + p + 1, m + p + 1))
    aug[:m, :m] = A
    aug[:m, m : m + p] = Bc
    if g is not None:
        aug[:m, m + p] = g
    E = scipy.linalg.expm(aug * Ts)
    return E[:m, :m], E[:m, m : m + p], E[:m, m + p].copy()


@dataclass(frozen=True)
class LinearPlant:
    """The plant class of Eq. (21): ``x'' = -A1 x' - A0 x + G(t) + B tau``.

    Parameters
    ----------
    A1, A0 : array_like (n, n)
        Damping-like and stiffness-like matrices, n >= 1.
    B : array_like (n, p)
        Input matrix (square and nonsingular in the paper's Assumption 1;
        any shape of full rank, condition number at most
        :data:`mpadrc.plants.protocol.COND_LIMIT`, is accepted for the analysis;
        the kernel and the mechanical view need it square and invertible).

    The entries of A1, A0 and B are 0 or of magnitude in [1e-19, 1e19]
    (:func:`mpadrc._validate.magnitudes`): the loop's analysis multiplies them
    by the controller's rates, and those products must stay finite floats.
    G : callable or array_like (n,) or None
        Disturbance ``G(t)``: a function of time returning shape ``(n,)``, a
        constant vector, or None for zero.
    name : str
        Plant name (default ``"linear"``).
    axis_names, axis_units : sequence of str or None
        Default ``q0, q1, ...`` and ``"rad"``.
    params_name : str or None
        Name of the set the matrices come from, for records.
    working_range : WorkingRange or None
        Default: the single point ``q = 0`` (the model is the same everywhere).

    Examples
    --------
    >>> plant = LinearPlant(A1=[[1.0]], A0=[[4.0]], B=[[2.0]])
    >>> plant.acceleration([1.0], [0.0], [0.5]).tolist()
    [-3.0]
    """

    A1: np.ndarray
    A0: np.ndarray
    B: np.ndarray
    G: Callable[[float], np.ndarray] | np.ndarray | None = None
    name: str = "linear"
    axis_names: tuple[str, ...] | None = None
    axis_units: tuple[str, ...] | None = None
    params_name: str | None = None
    working_range: WorkingRange | None = None
    _g_const: np.ndarray | None = field(init=False, repr=False, compare=False)
    _kernel: PlantKernel | None = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self) -> None:
        a1 = _v.matrix(self.A1, "A1", (None, None))
        n = a1.shape[0]
        if a1.shape != (n, n) or n == 0:
            raise InputError(f"A1 must be square and non-empty, got shape {a1.shape}")
        a0 = _v.matrix(self.A0, "A0", (n, n))
        b = _v.matrix(self.B, "B", (n, None))
        if b.shape[1] == 0:
            raise InputError(f"B must have at least one column (an actuator), got shape {b.shape}")
        for key, val in (("A1", a1), ("A0", a0), ("B", b)):
            _v.magnitudes(val, key)
        # A rank-deficient B (a direction the actuators cannot push, B = 0: a plant that cannot move) is a plant the
        # engine can run; every analysis refuses it at its own boundary (Assumption 3: B nonsingular,
        # mpadrc.plants.protocol.input_matrix), naming the assumption.
        for key, val in (("A1", a1), ("A0", a0), ("B", b)):
            object.__setattr__(self, key, val)
        g = self.G
        if g is None:
            gc = _v.frozen(np.zeros(n))
        elif callable(g):
            gc = None
        else:
            gc = _v.vector(g, "G", n)
            object.__setattr__(self, "G", gc)
        object.__setattr__(self, "_g_const", gc)
        object.__setattr__(
            self, "axis_names", _v.names(self.axis_names, "axis_names", n, tuple(f"q{i}" for i in range(n)))
        )
        object.__setattr__(self, "axis_units", _v.units(self.axis_units, "axis_units", n))
        if self.working_range is None:
            object.__setattr__(self, "working_range", WorkingRange(np.zeros(n), np.zeros(n)))
        elif not isinstance(self.working_range, WorkingRange) or self.working_range.n != n:
            raise InputError(f"working_range must be a WorkingRange over {n} axes")

    def __getstate__(self) -> dict:
        """Pickle without the built kernel (compiled closures); it is rebuilt where it lands."""
        return self.__dict__ | {"_kernel": None}

    # ------------------------------------------------------------------ sizes
    @property
    def n(self) -> int:
        """Number of degrees of freedom ``n``."""
        return self.A1.shape[0]

    @property
    def p(self) -> int:
        """Number of inputs."""
        return self.B.shape[1]

    @property
    def n_wind(self) -> int:
        """0: the plant has no wind input."""
        return 0

    # ------------------------------------------------------------------ Eq. (21)
    def disturbance(self, t: float = 0.0) -> np.ndarray:
        """``G(t)`` (Eq. (21)), shape ``(n,)``."""
        if self._g_const is not None:
            return self._g_const.copy()
        t = _v.real(t, "t")
        assert callable(self.G)  # __post_init__ leaves _g_const None only for a callable G
        return _v.vector(self.G(t), "G(t)", self.n)

    def acceleration(self, q, qd, tau, t: float = 0.0, wind=None) -> np.ndarray:
        """``x'' = -A1 x' - A0 x + G(t) + B tau`` (Eq. (21)) at ``x = q``, ``x' = qd``, time ``t``; ``wind``
        must be None or empty."""
        q = _v.vector(q, "q", self.n)
        qd = _v.vector(qd, "qd", self.n)
        tau = _v.vector(tau, "tau", self.p)
        self._no_wind(wind)
        return -self.A1 @ qd - self.A0 @ q + self.disturbance(t) + self.B @ tau

    def _no_wind(self, wind) -> None:
        if wind is not None and np.size(wind) != 0:
            raise InputError(f"{self.name} has no wind input (n_wind = 0); pass wind=None")

    # ------------------------------------------------------------------ mechanical view
    def _b_inv(self) -> np.ndarray:
        if self.B.shape != (self.n, self.n):
            raise InputError(f"the mechanical terms need a square B, got shape {self.B.shape}")
        cond = np.linalg.cond(self.B)
        if not np.isfinite(cond) or cond > _COND_MAX:
            raise InputError(f"the mechanical terms need an invertible B (cond(B) = {cond:.3g})")
        return np.linalg.inv(self.B)

    def inertia(self, q=None) -> np.ndarray:
        """``M = B^-1`` (constant; ``q`` is ignored)."""
        return self._b_inv()

    def coriolis(self, q=None, qd=None) -> np.ndarray:
        """``C = B^-1 A1`` (constant: ``q`` and ``qd`` are accepted and ignored)."""
        return self._b_inv() @ self.A1

    def gravity(self, q) -> np.ndarray:
        """``N(q) = B^-1 A0 q``."""
        return self._b_inv() @ self.A0 @ _v.vector(q, "q", self.n)

    def external(self, q=None, qd=None, t: float = 0.0, wind=None) -> np.ndarray:
        """``tau_ext(t) = B^-1 G(t)`` (``q``, ``qd`` ignored; ``wind`` must be None or empty)."""
        self._no_wind(wind)
        return self._b_inv() @ self.disturbance(t)

    # ------------------------------------------------------------------ linearization
    def hold_torque(self, q, qd=None, t: float = 0.0, wind=None) -> np.ndarray:
        """The torque making ``x'' = 0`` at ``(q, qd, t)``: least squares of ``B tau = A1 qd + A0 q - G(t)``
        (``wind`` must be None or empty)."""
        self._no_wind(wind)
        q = _v.vector(q, "q", self.n)
        qd = np.zeros(self.n) if qd is None else _v.vector(qd, "qd", self.n)
        rhs = self.A1 @ qd + self.A0 @ q - self.disturbance(t)
        return np.linalg.lstsq(self.B, rhs, rcond=None)[0]

    def linearize(self, q, qd=None, tau=None, t: float = 0.0, wind=None) -> Linearization:
        """Exact :class:`Linearization` at ``(q, qd, tau, t)`` (the class is linear; ``G`` is ``G(t)``).

        ``qd=None`` is zero; ``tau=None`` is :meth:`hold_torque`; ``wind`` must be None or empty.
        """
        q = _v.vector(q, "q", self.n)
        qd = np.zeros(self.n) if qd is None else _v.vector(qd, "qd", self.n)
        tau = self.hold_torque(q, qd, t) if tau is None else _v.vector(tau, "tau", self.p)
        self._no_wind(wind)
        return Linearization(
            A1=self.A1,
            A0=self.A0,
            B=self.B,
            G=self.disturbance(t),
            x0=q,
            xd0=qd,
            tau0=tau,
            xdd0=self.acceleration(q, qd, tau, t),
            method="exact",
            axis_names=self.axis_names,
            axis_units=self.axis_units,
        )

    # ------------------------------------------------------------------ kernel
    def kernel_params(self) -> np.ndarray:
        """``prm`` of the module docstring (a new array)."""
        n = self.n
        if self.B.shape != (n, n):
            raise InputError(f"the kernel needs a square B (n x n), got shape {self.B.shape}")
        cond = np.linalg.cond(self.B)
        b_inv = np.linalg.inv(self.B) if np.isfinite(cond) and cond < _COND_MAX else np.zeros((n, n))
        g = self._g_const if self._g_const is not None else np.zeros(n)
        return np.concatenate([self.A1.ravel(), self.A0.ravel(), self.B.ravel(), b_inv.ravel(), g])

    def kernel(self) -> PlantKernel:
        """The contract kernel (module docstring).

        Constant ``G``: the compiled, cached :func:`linear_accel` and
        :func:`linear_computed_torque`, and the exact ZOH ``transition``.
        ``G`` a function of time: compiled with numba when it can be
        (``transition`` None: the engine integrates), else plain Python with
        one :class:`~mpadrc.plants._compile.PythonFallbackWarning`.
        ``computed_torque`` is None when ``B`` is singular.
        """
        kernel = self._kernel
        if kernel is None:  # built once per plant: a G(t) kernel compiles (and may warn) only once
            kernel = self._build_kernel()
            object.__setattr__(self, "_kernel", kernel)
        return kernel

    def _build_kernel(self) -> PlantKernel:
        n = self.n
        prm = self.kernel_params()
        invertible = bool(np.any(prm[3 * n * n : 4 * n * n]))
        label = f"{self.name} (n={n})" + (f" {self.params_name}" if self.params_name else "")
        if self._g_const is not None:
            g = None if not np.any(self._g_const) else np.concatenate([np.zeros(n), self._g_const])
            Bc = np.vstack([np.zeros((n, n)), self.B])
            return PlantKernel(
                accel=linear_accel,
                computed_torque=linear_computed_torque if invertible else None,
                prm=prm,
                n=n,
                n_wind=0,
                compiled=True,
                transition=(state_matrix(self.A1, self.A0), Bc, g),
                label=label,
            )
        assert callable(self.G)  # __post_init__ leaves _g_const None only for a callable G
        g_jit, reason = try_njit(self.G, (0.0,))
        if g_jit is not None:
            try:
                ok = np.shape(g_jit(0.0)) == (n,)
            except Exception:  # noqa: BLE001 - any failure means: not usable compiled
                ok = False
            if not ok:
                g_jit, reason = None, f"G(t) compiled but does not return shape ({n},)"
        if g_jit is not None:
            accel, ctorque = _time_varying_kernels(g_jit)
            compiled = True
        else:
            accel, ctorque = _python_kernels(self.G, n)
            compiled = False
            z = np.zeros(n)
            fallback_warning(
                f"{self.name}: G(t)", reason, ns_per_call(accel, (z, z, z, 0.0, np.zeros(0), prm, np.empty(n)), 50), n
            )
        return PlantKernel(
            accel=accel,
            computed_torque=ctorque if invertible else None,
            prm=prm,
            n=n,
            n_wind=0,
            compiled=compiled,
            transition=None,
            label=label + " G(t)",
        )
