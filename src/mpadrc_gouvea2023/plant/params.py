"""The wing's parameters: its geometry and mass (paper Table 1) and its aerodynamics.

All values are SI.  Every dataclass here is frozen and validates itself: a non-finite or non-positive physical
value raises :class:`~mpadrc.errors.InputError` naming the field, so that a typo in a study file never reaches
the physics.

Source
------
J. A. Gouvêa et al., "Attitude Control of Ornithopter Wing by Using a MIMO Active Disturbance Rejection
Strategy", *Sensors* 23(14), 6602 (2023), doi:10.3390/s23146602, Table 1.  In the paper's Appendix A ``m`` is
the wing mass, ``C`` the chord and ``l`` the span; the ornithopter mass ``M_p`` appears in no equation and is kept
only as a record.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

from mpadrc.errors import InputError
from mpadrc_gouvea2023.plant._checks import positive

__all__ = ["AeroParams", "WingParams", "get_parameter_set", "parameter_sets", "resolve_set_name"]


def _check_positive_finite(obj: object, names: tuple[str, ...]) -> None:
    for name in names:
        positive(getattr(obj, name), f"{type(obj).__name__}.{name}")


@dataclass(frozen=True)
class WingParams:
    """Geometry and mass of the flat-plate wing (paper Table 1, Appendix A).

    Attributes
    ----------
    span_m : float
        Wing span ``l`` (``L_a``), m.  The plate extends from the hinge
        (r = 0) to the tip (r = l) along its span axis.
    chord_m : float
        Wing chord ``C`` (``C_a``), m, centred on the span axis.
    wing_mass_kg : float
        Wing mass ``m`` (``M_a``), kg, uniformly distributed.
    ornithopter_mass_kg : float
        Ornithopter mass ``M_p``, kg.  Recorded from Table 1; it appears in no
        equation of the paper.
    gravity_m_s2 : float
        Gravitational acceleration.  The paper's ``N_2 = 4.9 l m cos(beta)``
        is ``m g (l/2) cos(beta)`` with ``g = 9.8``, so 9.8 is the default.
    name : str
        The set's name, for records.
    """

    span_m: float
    chord_m: float
    wing_mass_kg: float
    ornithopter_mass_kg: float = 1.0
    gravity_m_s2: float = 9.8
    name: str = "custom"

    def __post_init__(self) -> None:
        _check_positive_finite(self, ("span_m", "chord_m", "wing_mass_kg", "ornithopter_mass_kg", "gravity_m_s2"))

    def with_changes(self, **changes: Any) -> WingParams:
        """Return a copy with the fields named in ``changes`` replaced (validated again)."""
        valid = {f.name for f in fields(self)}
        unknown = sorted(set(changes) - valid)
        if unknown:
            raise InputError(f"unknown WingParams field(s) {unknown}; valid: {sorted(valid)}")
        return replace(self, **changes)


@dataclass(frozen=True)
class AeroParams:
    """Quasi-steady blade-element aerodynamics of the flat plate.

    The paper's ``tau_v`` (Appendix A) is too damaged in the available text to
    transcribe; :mod:`mpadrc_gouvea2023.plant.aero` documents the model used instead.

    Attributes
    ----------
    air_density_kg_m3 : float
        Air density rho; default 1.225 kg/m^3, the ISA sea-level value
        (ISO 2533:1975).
    normal_force_coefficient : float
        Normal-force coefficient ``C_N`` of the plate at normal incidence.
        Default 1.2: rectangular flat plates normal to the flow have a drag
        coefficient of about 1.17 (square) to about 1.2 for aspect ratios up
        to about 5, rising to 1.98 only in the two-dimensional limit
        (S. F. Hoerner, *Fluid-Dynamic Drag*, 1965, ch. 3).  The Sim 1 wing
        has aspect ratio 0.279/0.112 = 2.5.
    span_points : int
        Number of Gauss-Legendre points along the span (default 8).
    enabled : bool
        Set False to switch aerodynamics off (free or vacuum motion).
    """

    air_density_kg_m3: float = 1.225
    normal_force_coefficient: float = 1.2
    span_points: int = 8
    enabled: bool = True

    def __post_init__(self) -> None:
        _check_positive_finite(self, ("air_density_kg_m3", "normal_force_coefficient"))
        if isinstance(self.span_points, bool) or not isinstance(self.span_points, int):
            raise InputError(f"AeroParams.span_points must be an int, got {self.span_points!r}")
        if not 1 <= self.span_points <= 64:
            raise InputError(f"AeroParams.span_points must be between 1 and 64, got {self.span_points}")
        if not isinstance(self.enabled, bool):
            raise InputError(f"AeroParams.enabled must be a bool, got {self.enabled!r}")


# Paper Table 1.  Keys are the public names; aliases are accepted by the CLI.
_SETS: dict[str, WingParams] = {
    "gouvea2023-sim1": WingParams(
        span_m=0.279,
        chord_m=0.112,
        wing_mass_kg=0.0274,
        ornithopter_mass_kg=0.316,
        name="gouvea2023-sim1",
    ),
    "gouvea2023-sim2": WingParams(
        span_m=0.140,
        chord_m=0.056,
        wing_mass_kg=0.0823,
        ornithopter_mass_kg=0.858,
        name="gouvea2023-sim2",
    ),
}
_ALIASES = {"sim1": "gouvea2023-sim1", "sim2": "gouvea2023-sim2"}


def parameter_sets() -> tuple[str, ...]:
    """Names of the built-in wing parameter sets (paper Table 1)."""
    return tuple(_SETS)


def resolve_set_name(name: str) -> str:
    """Map a set name or alias (``sim1``, ``sim2``) to its full name.

    Raises
    ------
    ValueError
        For an unknown name; the message lists the valid names.
    """
    if not isinstance(name, str):
        raise InputError(f"parameter set name must be a string, got {name!r}")
    key = _ALIASES.get(name, name)
    if key not in _SETS:
        valid = ", ".join(list(_SETS) + list(_ALIASES))
        raise InputError(f"unknown parameter set {name!r}; valid names: {valid}")
    return key


def get_parameter_set(name: str) -> WingParams:
    """The :class:`WingParams` of the set ``name`` (``gouvea2023-sim1`` or ``sim1``...)."""
    return _SETS[resolve_set_name(name)]
