"""Named parameter sets of the built-in plants: the two-link arm and the rigid body.

All values are SI.  Every dataclass here is frozen and validates itself: a
non-finite or non-positive physical value raises :class:`ValueError` naming
the field, so that a typo in a study file never reaches the physics.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TypeVar

from mpadrc import _validate as _v
from mpadrc.errors import InputError

__all__ = [
    "RigidBodyParams",
    "TwoLinkArmParams",
    "resolve_named",
]


def _check_positive_finite(obj: object, names: tuple[str, ...]) -> None:
    for name in names:
        _v.positive(getattr(obj, name), f"{type(obj).__name__}.{name}")


_P = TypeVar("_P")  # the parameter class of resolve_named


# ---------------------------------------------------------------------------- two-link arm
@dataclass(frozen=True)
class TwoLinkArmParams:
    """Two-link planar arm moving in a vertical plane (revolute joints, gravity in the plane).

    Angles are measured from the downward vertical (``q = 0``: hanging);
    ``q2`` is the elbow angle relative to link 1.  With these parameters
    (Kelly, Santibáñez & Loría, 2005, Sec. 5.3; the model is also Spong,
    Hutchinson & Vidyasagar, *Robot Modeling and Control*, Wiley 2006,
    Sec. 7.4.2, with angles from the horizontal):

    .. math::
        M = \\begin{bmatrix} m_1 l_{c1}^2 + m_2 (l_1^2 + l_{c2}^2 + 2 l_1 l_{c2} \\cos q_2) + I_1 + I_2 &
            m_2 (l_{c2}^2 + l_1 l_{c2} \\cos q_2) + I_2 \\\\ \\cdot & m_2 l_{c2}^2 + I_2 \\end{bmatrix},
        \\quad V = -(m_1 l_{c1} + m_2 l_1) g \\cos q_1 - m_2 l_{c2} g \\cos(q_1 + q_2).

    Attributes
    ----------
    l1_m : float
        Length of link 1 (m).
    lc1_m, lc2_m : float
        Distance from each joint to its link's centre of mass (m).
    m1_kg, m2_kg : float
        Link masses (kg).
    I1_kg_m2, I2_kg_m2 : float
        Link inertias about their centres of mass, normal to the plane (kg m^2).
    g_m_s2 : float
        Gravitational acceleration (m/s^2).
    l2_m : float
        Length of link 2 (m); only for drawing (no term of the dynamics uses it).
    name, source : str
        Set name and its reference.
    """

    l1_m: float
    lc1_m: float
    lc2_m: float
    m1_kg: float
    m2_kg: float
    I1_kg_m2: float
    I2_kg_m2: float
    g_m_s2: float = 9.81
    l2_m: float = 0.26
    name: str = "custom"
    source: str = ""

    def __post_init__(self) -> None:
        _check_positive_finite(
            self, ("l1_m", "lc1_m", "lc2_m", "m1_kg", "m2_kg", "I1_kg_m2", "I2_kg_m2", "g_m_s2", "l2_m")
        )


# ---------------------------------------------------------------------------- rigid body
@dataclass(frozen=True)
class RigidBodyParams:
    """Inertia tensor of a rigid body about its centre of mass, in body axes (kg m^2).

    ``J = [[Jxx, Jxy, Jxz], [Jxy, Jyy, Jyz], [Jxz, Jyz, Jzz]]``: the entries
    of the tensor itself, so the off-diagonal entries are minus the products
    of inertia ``I_xy = int x y dm`` (``Jxy = -I_xy``).  Must be positive
    definite.

    Attributes
    ----------
    Jxx, Jyy, Jzz : float
        Moments of inertia (kg m^2).
    Jxy, Jxz, Jyz : float
        Off-diagonal tensor entries (kg m^2).
    name, source : str
        Set name and its reference.
    """

    Jxx: float
    Jyy: float
    Jzz: float
    Jxy: float = 0.0
    Jxz: float = 0.0
    Jyz: float = 0.0
    name: str = "custom"
    source: str = ""

    def __post_init__(self) -> None:
        _check_positive_finite(self, ("Jxx", "Jyy", "Jzz"))
        for key in ("Jxy", "Jxz", "Jyz"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"RigidBodyParams.{key} must be a finite real number, got {v!r}")
        # positive definite: leading principal minors (Sylvester)
        a, b, c = self.Jxx, self.Jyy, self.Jzz
        d, e, f = self.Jxy, self.Jxz, self.Jyz
        minor2 = a * b - d * d
        det = a * (b * c - f * f) - d * (d * c - f * e) + e * (d * f - b * e)
        if minor2 <= 0 or det <= 0:
            raise InputError(
                f"RigidBodyParams: the inertia tensor must be positive definite (minors {minor2:.6g}, {det:.6g})"
            )

    @property
    def tensor(self) -> tuple[tuple[float, float, float], ...]:
        """``J`` as nested tuples (row-major)."""
        return ((self.Jxx, self.Jxy, self.Jxz), (self.Jxy, self.Jyy, self.Jyz), (self.Jxz, self.Jyz, self.Jzz))


#: Pelican prototype arm (CICESE): R. Kelly, V. Santibáñez and A. Loría, *Control of Robot
#: Manipulators in Joint Space*, Springer, London 2005, Table 5.1 (physical parameters).
PELICAN = TwoLinkArmParams(
    l1_m=0.26,
    lc1_m=0.0983,
    lc2_m=0.0229,
    m1_kg=6.5225,
    m2_kg=2.0458,
    I1_kg_m2=0.1213,
    I2_kg_m2=0.0116,
    g_m_s2=9.81,
    l2_m=0.26,
    name="kelly2005-pelican",
    source="R. Kelly, V. Santibanez, A. Loria, Control of Robot Manipulators in Joint Space, "
    "Springer 2005, Table 5.1 (Pelican prototype robot)",
)

#: Apollo capsule model of the NASA Engineering and Safety Center's flight-simulation check
#: cases (https://nescacademy.nasa.gov/flightsim/bodies, "Apollo Model": Ixx 36,502.7,
#: Iyy 38,372.4, Izz 36,514.9, Ixy -27.1, Iyz 1,152.4, Izx 233.2 kg m^2 about the centre of
#: gravity, m = 16,642 kg).  The tabulated Ixy, Iyz, Izx are read as products of inertia
#: (int x y dm), so the tensor entries are their negatives.
APOLLO = RigidBodyParams(
    Jxx=36502.7,
    Jyy=38372.4,
    Jzz=36514.9,
    Jxy=27.1,
    Jxz=-233.2,
    Jyz=-1152.4,
    name="nesc-apollo",
    source="NASA NESC flight simulation check cases, Apollo model mass properties "
    "(nescacademy.nasa.gov/flightsim/bodies)",
)


def resolve_named(plant: str, value: object, sets: Mapping[str, _P], cls: type[_P]) -> _P:
    """A parameter object of ``cls`` from ``value``: None (the first of ``sets``), a set name, or an instance.

    Raises :class:`~mpadrc.errors.InputError` naming the valid sets for an unknown name.
    """
    if value is None:
        return next(iter(sets.values()))
    if isinstance(value, str):
        if value not in sets:
            raise InputError(f"unknown {plant} parameter set {value!r}; valid: {', '.join(sets)}")
        return sets[value]
    if not isinstance(value, cls):
        raise InputError(f"params must be a {cls.__name__} or a set name, got {type(value).__name__}")
    return value
