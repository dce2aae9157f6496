"""The plant protocol: what every plant (mechanical, linear Eq. (21), yours) offers.

One protocol for every plant (``docs/plants.md``):

* :class:`Plant`: ``n``, axis names and units, the terms of

  .. math:: M(q)\\,\\ddot q + C(q, \\dot q)\\,\\dot q + N(q) = \\tau + \\tau_{ext}(q, \\dot q, t)

  (paper Eq. (1)), ``acceleration``, one ``linearize`` returning
  one result type, the parameter set it was built from, its working range and
  the compiled kernel it hands the engine;
* :class:`Linearization`: the one linear-analysis result type, the local
  model of Eq. (21) ``x'' ~ -A1 x' - A0 x + G + B tau`` about a point;
* :class:`PlantKernel`: the compiled functions and the float64 parameter
  array the simulation engine calls (it never asks which plant it has);
* :class:`WorkingRange`: the box of ``q`` the analysis sweeps and certifies;
* :class:`PlantModel` and :func:`plant_models`: the alternative models a plant
  may offer of itself (optional ``models()``; e.g. a derived inertia and
  the printed Appendix A one), the plant itself by default.

Kernel calling convention (binding for every plant)::

    accel(q, qd, tau, t, wind, prm, out) -> int      # writes q'' (n,) into out
    computed_torque(q, qd, qdd, t, prm, out) -> None # writes tau (n,) into out

``q, qd, tau, qdd, out`` are float64[n], ``t`` a float, ``wind`` float64[n_wind]
(an empty array for plants without aerodynamics), ``prm`` float64 1-D.  The
status returned by ``accel`` is :data:`STATUS_OK` (0) or
:data:`STATUS_SINGULAR_INERTIA` (3: ``M(q)`` singular or not positive
definite; ``out`` is then undefined).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Protocol, cast, runtime_checkable

import numpy as np

from mpadrc import _validate as _v
from mpadrc.errors import InputError

if TYPE_CHECKING:  # python-control is imported only when a StateSpace is asked for (slow import)
    import control

__all__ = [
    "Energy",
    "Linearization",
    "Plant",
    "PlantKernel",
    "PlantModel",
    "OWN_MODEL",
    "STATUS_OK",
    "STATUS_SINGULAR_INERTIA",
    "SymbolicModel",
    "WorkingRange",
    "COND_LIMIT",
    "default_axis_names",
    "input_matrix",
    "plant_models",
    "own_model",
    "state_matrix",
]

#: ``accel`` status: the acceleration was written into ``out``.
STATUS_OK: int = 0
#: ``accel`` status: ``M(q)`` is singular or not positive definite at ``q``.
STATUS_SINGULAR_INERTIA: int = 3


#: B is called singular when its condition number exceeds this.
COND_LIMIT = 1e12


def input_matrix(value: Any, name: str = "B") -> np.ndarray:
    """The plant input matrix B of Eq. (21): square, finite and nonsingular (paper Assumption 3).

    Square and finite by :func:`mpadrc._validate.square`; nonsingular means a
    condition number at most :data:`COND_LIMIT`.
    """
    B = _v.magnitudes(_v.square(value, name), name, tiny=True)  # B = M^-1 of a plant: round-off entries are zeros
    cond = np.linalg.cond(B)
    if not np.isfinite(cond) or cond > COND_LIMIT:
        raise InputError(f"{name} must be nonsingular (Assumption 3); condition number {cond:.3g}")
    return B


def default_axis_names(n: int) -> tuple[str, ...]:
    """``("q0", ..., "q{n-1}")``: the axis names of a plant that gives none."""
    return tuple(f"q{i}" for i in range(n))


def state_matrix(A1: np.ndarray, A0: np.ndarray) -> np.ndarray:
    """First-order state matrix ``[[0, I], [-A0, -A1]]`` of Eq. (21) for states ``[x, x']``.

    The one place this block is built.

    Parameters
    ----------
    A1, A0 : array_like (n, n)
        Damping-like and stiffness-like matrices of ``x'' = -A1 x' - A0 x + ...``.
    """
    A1 = np.asarray(A1, dtype=float)
    A0 = np.asarray(A0, dtype=float)
    n = A1.shape[0]
    return np.block([[np.zeros((n, n)), np.eye(n)], [-A0, -A1]])


@dataclass(frozen=True)
class Energy:
    """Kinetic ``1/2 q'^T M q'`` and potential ``V`` (``N = dV/dq``) energy of a plant, J."""

    kinetic: float
    potential: float

    @property
    def total(self) -> float:
        """``kinetic + potential`` (J)."""
        return self.kinetic + self.potential


@dataclass(frozen=True)
class SymbolicModel:
    """``M(q)``, ``C(q, q')`` and ``N(q)`` of ``M q'' + C q' + N = tau`` (Eq. (1)) in sympy, with the numbers of the
    plant's parameter set: what the plant's own numeric code is generated from (``symbolic_model()`` of a plant
    built from expressions), and what :func:`mpadrc.export.plant_model_c` prints as C.

    Attributes
    ----------
    q, qd : tuple of sympy.Symbol
        The coordinates and their rates, ``n`` each.
    M, C : sympy.Matrix (n, n)
        Inertia and Coriolis matrices.
    N : sympy.Matrix (n, 1)
        The gravity (potential) torque ``N(q)``.
    values : dict
        ``{sympy.Symbol: float}`` for every other symbol of ``M``, ``C``, ``N``.
    label : str
        Which model and parameter set (for generated files).
    """

    q: tuple
    qd: tuple
    M: Any
    C: Any
    N: Any
    values: dict
    label: str

    @property
    def n(self) -> int:
        """Number of axes."""
        return len(self.q)


@dataclass(frozen=True)
class Linearization:
    """Local second-order linear model ``x'' ~ -A1 x' - A0 x + G + B tau (+ E wind)`` (Eq. (21)).

    Attributes
    ----------
    A1, A0 : numpy.ndarray (n, n)
        ``A1 = -d(x'')/d(x')``, ``A0 = -d(x'')/dx`` at the operating point.
    B : numpy.ndarray (n, p)
        ``d(x'')/d(tau)``; ``B(q) = M(q)^-1`` for mechanical plants (Eq. (3)).
    G : numpy.ndarray (n,)
        Constant term making the affine model exact at the point:
        ``G = xdd0 + A1 xd0 + A0 x0 - B tau0 - E wind0``.
    x0, xd0, tau0 : numpy.ndarray
        Operating point.
    xdd0 : numpy.ndarray (n,)
        Acceleration at the operating point (zero only at an equilibrium).
    E : numpy.ndarray (n, n_wind) or None
        ``d(x'')/d(wind)`` for plants with aerodynamics; None otherwise.
    wind0 : numpy.ndarray (n_wind,) or None
        Wind at the operating point (plants with aerodynamics only).
    method : str
        How the Jacobians were obtained (``"exact"``, ``"complex-step"``).
    axis_names : tuple of str
        Names of the ``n`` axes, from the plant (default ``q0, q1, ...``).
    axis_units : tuple of str or None
        Units of the ``n`` axes, from the plant (``"rad"``, ``"m"``; None: not given, read as ``rad``,
        :func:`mpadrc.plants.units.plant_units`).
    """

    A1: np.ndarray
    A0: np.ndarray
    B: np.ndarray
    G: np.ndarray
    x0: np.ndarray
    xd0: np.ndarray
    tau0: np.ndarray
    xdd0: np.ndarray
    E: np.ndarray | None = None
    wind0: np.ndarray | None = None
    method: str = "exact"
    axis_names: tuple[str, ...] | None = None
    axis_units: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        for name in ("A1", "A0", "B", "G", "x0", "xd0", "tau0", "xdd0", "E", "wind0"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _v.frozen(value))
        n = self.A1.shape[0]
        if self.axis_names is None:
            object.__setattr__(self, "axis_names", default_axis_names(n))
        else:
            names = tuple(str(a) for a in self.axis_names)
            if len(names) != n:
                raise InputError(f"axis_names must have {n} entries, got {len(names)}")
            object.__setattr__(self, "axis_names", names)
        if self.axis_units is not None:
            units = tuple(str(u) for u in self.axis_units)
            if len(units) != n:
                raise InputError(f"axis_units must have {n} entries, got {len(units)}")
            object.__setattr__(self, "axis_units", units)

    @property
    def n(self) -> int:
        """Number of degrees of freedom."""
        return self.A1.shape[0]

    @classmethod
    def from_matrices(cls, B, A1=None, A0=None, axis_names=None) -> Linearization:
        """The Eq. (21) model given by its matrices, at the origin with ``G = 0``.

        ``B`` must be square, finite and nonsingular (Assumption 3;
        :func:`input_matrix`); ``A1``, ``A0`` default to zero.  The operating
        point is ``x0 = xd0 = tau0 = xdd0 = 0`` (an equilibrium), ``method``
        is ``"matrices"``.

        Examples
        --------
        >>> lin = Linearization.from_matrices([[1000.0]])
        >>> lin.n, float(lin.A0[0, 0]), lin.axis_names
        (1, 0.0, ('q0',))
        """
        Bm = input_matrix(B, "B")
        n = Bm.shape[0]
        # a linearization's round-off entries (1e-58) are zeros: only the upper bound of the window is checked
        A1m = np.zeros((n, n)) if A1 is None else _v.magnitudes(_v.square(A1, "A1", n), "A1", tiny=True)
        A0m = np.zeros((n, n)) if A0 is None else _v.magnitudes(_v.square(A0, "A0", n), "A0", tiny=True)
        z = np.zeros(n)
        return cls(A1=A1m, A0=A0m, B=Bm, G=z, x0=z, xd0=z, tau0=z, xdd0=z, method="matrices", axis_names=axis_names)

    @property
    def A(self) -> np.ndarray:
        """First-order state matrix ``[[0, I], [-A0, -A1]]`` for states ``[x, x']``."""
        return state_matrix(self.A1, self.A0)

    def blocks(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B_tau, B_g, C)`` of the first-order model, states ``[x, x']``:

        ``A = [[0, I], [-A0, -A1]]`` (:func:`state_matrix`), ``B_tau = [0; B]``,
        ``B_g = [0; I]`` (the disturbance ``G`` of Eq. (21) as an input),
        ``C = [I, 0]``.  The one builder behind :meth:`ss` and every loop of
        :mod:`mpadrc.linear`.
        """
        n, p = self.B.shape
        Bt = np.vstack([np.zeros((n, p)), self.B])
        Bg = np.vstack([np.zeros((n, n)), np.eye(n)])
        C = np.hstack([np.eye(n), np.zeros((n, n))])
        return self.A, Bt, Bg, C

    def ss(self, *, labels: str = "axes", disturbance: bool = False, name: str | None = None) -> control.StateSpace:
        """``control.StateSpace`` of the deviations about the point (matrices from :meth:`blocks`).

        Parameters
        ----------
        labels : {"axes", "indexed"}
            ``"axes"``: states ``<axis>``, ``<axis>_d``, inputs ``tau_<axis>``
            (``tau0, tau1, ...`` when ``B`` is not square), outputs named after
            the axes.  ``"indexed"``: the names the loops of
            :mod:`mpadrc.linear` wire by (``control.interconnect``): states
            ``x[i]``, ``x_dot[i]``, inputs ``tau[i]`` (and ``g[i]``), outputs
            ``y[i]``.
        disturbance : bool
            Also take the disturbance ``G`` of Eq. (21) as inputs (``g[i]`` or
            ``g_<axis>``), after the torques.
        name : str or None
            The system's name.

        Unless ``xdd0 == 0`` the point is not an equilibrium; the drift is in
        ``G``, not in this model.
        """
        import control

        if labels not in ("axes", "indexed"):
            raise InputError(f"labels must be 'axes' or 'indexed', got {labels!r}")
        n, p = self.B.shape
        A, Bt, Bg, C = self.blocks()
        if labels == "axes":
            assert self.axis_names is not None  # __post_init__ fills in the default names
            ax = list(self.axis_names)
            states = ax + [a + "_d" for a in ax]
            inputs = ["tau_" + a for a in ax] if p == n else [f"tau{i}" for i in range(p)]
            g_names = ["g_" + a for a in ax]
            outputs = ax
        else:
            states = [f"x[{i}]" for i in range(n)] + [f"x_dot[{i}]" for i in range(n)]
            inputs = [f"tau[{i}]" for i in range(p)]
            g_names = [f"g[{i}]" for i in range(n)]
            outputs = [f"y[{i}]" for i in range(n)]
        Bs = Bt
        if disturbance:
            Bs = np.hstack([Bt, Bg])
            inputs = inputs + g_names
        kw = {} if name is None else {"name": name}
        return control.ss(A, Bs, C, np.zeros((n, Bs.shape[1])), states=states, inputs=inputs, outputs=outputs, **kw)


@dataclass(frozen=True, eq=False)
class PlantKernel:
    """What a plant hands the compiled engine (module docstring: calling convention).

    Attributes
    ----------
    accel : numba dispatcher or callable
        ``accel(q, qd, tau, t, wind, prm, out) -> int``: writes ``q''`` into
        ``out``; returns :data:`STATUS_OK` or :data:`STATUS_SINGULAR_INERTIA`.
    computed_torque : numba dispatcher, callable or None
        ``computed_torque(q, qd, qdd, t, prm, out) -> None``: the torque of the
        known model giving ``qdd`` at ``(q, qd, t)`` with no wind,
        ``M(q) qdd + C(q, qd) qd + N(q) - tau_ext`` (Eq. (76)); for Eq. (21)
        ``B^-1 (qdd + A1 qd + A0 q - G(t))``.  None if the plant has none.
    prm : numpy.ndarray
        float64 1-D: everything the kernel needs (parameters, quadrature,
        variant flags); its layout is the plant's (``docs/architecture.md``).
    n : int
        Number of axes.
    n_wind : int
        Length of the ``wind`` argument (e.g. 3 for a wind velocity in world axes, 0 without aerodynamics).
    compiled : bool
        False when ``accel``/``computed_torque`` are plain Python (slow path).
    transition : tuple or None
        Exact zero-order-hold pieces for linear plants: ``(A, B, g)`` with
        ``A`` (2n, 2n), ``B`` (2n, n) and ``g`` (2n,) or None, so that
        ``[x, x'](t) = expm(A t) [x0, x0'] + ...`` (see the plant's docs).
    label : str
        Human-readable description (``"two-link-arm spong2006"``).
    """

    accel: Any
    computed_torque: Any
    prm: np.ndarray
    n: int
    n_wind: int = 0
    compiled: bool = True
    transition: tuple | None = None
    label: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "prm", _v.frozen(np.ravel(self.prm), np.float64))
        if not isinstance(self.n, (int, np.integer)) or self.n < 1:
            raise InputError(f"PlantKernel.n must be an int >= 1, got {self.n!r}")
        if not isinstance(self.n_wind, (int, np.integer)) or self.n_wind < 0:
            raise InputError(f"PlantKernel.n_wind must be an int >= 0, got {self.n_wind!r}")
        object.__setattr__(self, "n", int(self.n))
        object.__setattr__(self, "n_wind", int(self.n_wind))


@dataclass(frozen=True)
class WorkingRange:
    """The box of ``q`` a plant's analysis sweeps and certifies (and optionally more).

    Attributes
    ----------
    q_lo, q_hi : numpy.ndarray (n,)
        Per-axis bounds, in the axis units (rad or m); ``q_lo <= q_hi``.
    qd_max : numpy.ndarray (n,) or None
        Optional bound on ``|q'|`` per axis.
    param_box : dict or None
        Optional parameter box ``{name: (lo, hi)}`` (names of the plant's
        parameter set) for certificates over parameter uncertainty.
    """

    q_lo: np.ndarray
    q_hi: np.ndarray
    qd_max: np.ndarray | None = None
    param_box: dict[str, tuple[float, float]] | None = None

    def __post_init__(self) -> None:
        lo = np.atleast_1d(np.asarray(self.q_lo, dtype=float))
        hi = np.atleast_1d(np.asarray(self.q_hi, dtype=float))
        if lo.ndim != 1 or lo.shape != hi.shape or lo.size == 0:
            raise InputError(f"q_lo and q_hi must be 1-D of the same length, got {lo.shape}, {hi.shape}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise InputError("q_lo and q_hi must be finite")
        if np.any(lo > hi):
            raise InputError(f"q_lo must be <= q_hi on every axis, got {lo.tolist()} > {hi.tolist()}")
        object.__setattr__(self, "q_lo", _v.frozen(lo))
        object.__setattr__(self, "q_hi", _v.frozen(hi))
        if self.qd_max is not None:
            qd = np.broadcast_to(np.asarray(self.qd_max, dtype=float), lo.shape)
            if not np.all(np.isfinite(qd)) or np.any(qd < 0):
                raise InputError("qd_max must be finite and >= 0")
            object.__setattr__(self, "qd_max", _v.frozen(qd))
        if self.param_box is not None:
            box = {}
            for k, v in dict(self.param_box).items():
                a, b = (float(x) for x in v)
                if not (np.isfinite(a) and np.isfinite(b)) or a > b:
                    raise InputError(f"param_box[{k!r}] must be a finite (lo, hi) with lo <= hi, got {v!r}")
                box[str(k)] = (a, b)
            object.__setattr__(self, "param_box", box)

    @property
    def n(self) -> int:
        """Number of axes."""
        return self.q_lo.shape[0]

    def contains(self, q) -> bool:
        """Whether ``q`` lies in the box (bounds included)."""
        q = np.asarray(q, dtype=float)
        return bool(q.shape == self.q_lo.shape and np.all(q >= self.q_lo) and np.all(q <= self.q_hi))

    def grid(self, points: int | tuple[int, ...] = 9) -> np.ndarray:
        """Full-factorial grid of the box, shape ``(N, n)`` (``points`` per axis, or one count each).

        An axis with ``q_lo == q_hi`` gets one point.
        """
        # np.isscalar false: ``points`` is the sequence form of its annotation
        counts: tuple[Any, ...] = (points,) * self.n if np.isscalar(points) else tuple(cast("tuple[int, ...]", points))
        if len(counts) != self.n or any(int(c) < 1 for c in counts):
            raise InputError(f"points must be an int >= 1 or {self.n} of them, got {points!r}")
        axes = [
            np.array([lo]) if lo == hi else np.linspace(lo, hi, int(c))
            for lo, hi, c in zip(self.q_lo, self.q_hi, counts, strict=True)
        ]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)


@runtime_checkable
class Plant(Protocol):
    """Every plant: :class:`~mpadrc.plants.mechanical.MechanicalPlant`,
    :class:`~mpadrc.plants.linear.LinearPlant` (Eq. (21)).

    Methods take and return numpy arrays of shape ``(n,)`` / ``(n, n)``; bad
    input raises :class:`~mpadrc.errors.InputError`.
    """

    name: str
    n: int
    axis_names: tuple[str, ...]
    axis_units: tuple[str, ...]
    params_name: str | None
    working_range: WorkingRange

    def inertia(self, q) -> np.ndarray:
        """``M(q)``, shape (n, n)."""
        ...

    def coriolis(self, q, qd) -> np.ndarray:
        """``C(q, qd)``, shape (n, n) (Christoffel form: ``Mdot - 2C`` skew)."""
        ...

    def gravity(self, q) -> np.ndarray:
        """``N(q) = dV/dq``, shape (n,)."""
        ...

    def external(self, q, qd, t: float = 0.0, wind=None) -> np.ndarray:
        """External torque ``tau_ext(q, qd, t)`` (e.g. aerodynamics); zeros if none.  ``wind``: the
        plant's wind input (``n_wind`` values, e.g. m/s), None for still air or none."""
        ...

    def acceleration(self, q, qd, tau, t: float = 0.0, wind=None) -> np.ndarray:
        """``q''`` from the plant's equations of motion at position ``q``, velocity ``qd``, torque ``tau``,
        time ``t`` and ``wind`` (as in :meth:`external`)."""
        ...

    def linearize(self, q, qd=None, tau=None, t: float = 0.0, wind=None) -> Linearization:
        """Local Eq. (21) model about ``(q, qd, tau)`` at time ``t`` and ``wind`` (as in :meth:`external`);
        ``qd=None`` is zero, ``tau=None`` the holding torque (``q'' = 0`` at ``(q, qd)``)."""
        ...

    def kernel(self) -> PlantKernel:
        """The compiled kernel for the engine."""
        ...


#: Name of the one model of a plant that offers no ``models()`` (:func:`plant_models`).
OWN_MODEL = "own"


@dataclass(frozen=True)
class PlantModel:
    """One model a plant offers of itself (:func:`plant_models`).

    Attributes
    ----------
    name : str
        Its key (e.g. ``"derived"``, ``"printed"``); :data:`OWN_MODEL` for a plant with one model.
    label : str
        How reports name it in captions and column heads (``"derived M"``).
    plant : Plant
        The plant under this model (same parameters and options otherwise); the plant itself for its own model.
    description : str
        What the model is, for captions (``"our derivation"``); may be empty.
    """

    name: str
    label: str
    plant: Any
    description: str = ""


def plant_models(plant: Any) -> Mapping[str, PlantModel]:
    """The models ``plant`` offers of itself, by name in the plant's order (an optional capability).

    A plant with alternative models of itself has ``models()``, returning a sequence of :class:`PlantModel` with
    distinct names, one of whose ``plant`` is ``plant`` itself (the same object: its own model,
    :func:`own_model`).  A plant without it has one model, ``{OWN_MODEL: PlantModel(OWN_MODEL, "the plant's
    model", plant)}``.  InputError when ``models()`` breaks these rules.
    """
    get = getattr(plant, "models", None)
    if get is None:
        return MappingProxyType({OWN_MODEL: PlantModel(OWN_MODEL, "the plant's model", plant)})
    found = tuple(get())
    where = f"{type(plant).__name__}.models()"
    if not found or not all(isinstance(m, PlantModel) for m in found):
        raise InputError(f"{where} must return one or more PlantModel, got {found!r}")
    by_name = {m.name: m for m in found}
    if len(by_name) != len(found):
        raise InputError(f"{where}: model names must be distinct, got {[m.name for m in found]}")
    if sum(m.plant is plant for m in found) != 1:
        raise InputError(f"{where} must list the plant itself (the same object) exactly once, as its own model")
    return MappingProxyType(by_name)


def own_model(plant: Any) -> PlantModel:
    """The model ``plant`` is, among :func:`plant_models` (the entry whose ``plant`` is ``plant``)."""
    return next(m for m in plant_models(plant).values() if m.plant is plant)
