"""The units of a plant's axes and of the effort that drives them, for every text that prints a plant's numbers.

A plant names the unit of each coordinate (``axis_units``, :class:`~mpadrc.plants.protocol.Plant`): ``"rad"``
for a revolute axis, ``"m"`` for a prismatic one.  The effort of Eq. (1), ``tau``, is then a torque (N m) on an
angle and a force (N) on a length (the generalized force dual to the coordinate: its product with the
coordinate's rate is a power, Lagrange's equations, e.g. Siciliano et al., *Robotics: Modelling, Planning and
Control*, 2009, Sec. 7.1).  The report, the C export and the command line take their words from here.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["MIXED_GAIN_UNIT", "angle_unit", "effort_unit", "effort_word", "gain_unit", "plant_units", "units_text"]

#: The unit of an effort-per-position gain (a noise-to-effort map) on a plant that mixes angles and lengths: its
#: entries carry different units, and its singular values are those of the matrix in the axes' own units.
MIXED_GAIN_UNIT = "effort_i/unit_j, the axes' own units"

#: Spellings of the radian, the unit of an angle axis.
_RADIAN = ("rad", "radian", "radians")


def angle_unit(unit: str) -> bool:
    """Whether an axis unit is an angle in radians (``rad``, ``radian``, ``radians``, any case)."""
    return unit.strip().lower() in _RADIAN


def effort_unit(unit: str) -> str:
    """The unit of the effort on an axis of unit ``unit``: ``N m`` on an angle (``rad`` or ``deg``), ``N`` on a
    length in metres, else ``effort for <unit>``."""
    u = unit.strip()
    if angle_unit(u) or u.lower() == "deg":
        return "N m"
    return "N" if u == "m" else f"effort for {u}"


def effort_word(units: Sequence[str]) -> str:
    """What the effort on axes of units ``units`` is called in a sentence: ``"torque"`` when every axis is an
    angle, ``"force"`` when every axis is a length in metres, else ``"effort"`` (the generalized force)."""
    kinds = {effort_unit(u) for u in units}
    if kinds == {"N m"}:
        return "torque"
    return "force" if kinds == {"N"} else "effort"


def plant_units(plant: Any, n: int | None = None) -> tuple[str, ...]:
    """The units of ``plant``'s axes (``rad`` on each when it names none; ``n`` axes, default ``plant.n``)."""
    count = int(plant.n if n is None else n)
    return tuple(getattr(plant, "axis_units", None) or ("rad",) * count)


def units_text(units: Sequence[str]) -> tuple[str, str]:
    """The coordinates' unit and the effort's, as printed: ``("rad", "N m")`` when every axis is in rad,
    ``("m", "N")`` when every axis is in m, else each distinct one joined by `` / `` (``"rad / m"``,
    ``"N m / N"``)."""
    units = tuple(units)
    efforts = tuple(effort_unit(u) for u in units)
    if len(set(units)) == 1:
        return units[0], efforts[0]
    return " / ".join(dict.fromkeys(units)), " / ".join(dict.fromkeys(efforts))


def gain_unit(units: Sequence[str], per: str = "/") -> str:
    """The unit of an effort-per-position gain on axes of units ``units``: ``N m/rad`` (every axis an angle),
    ``N/m`` (every axis in m), joined by ``per`` (``" per "``: ``N m per rad``); :data:`MIXED_GAIN_UNIT` on a
    plant that mixes them."""
    unit, effort = units_text(units)
    return MIXED_GAIN_UNIT if "/" in unit else f"{effort}{per}{unit}"
