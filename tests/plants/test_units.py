"""The units of a plant's axes and of its effort (mpadrc.plants.units), the words every printed number uses."""

from __future__ import annotations

import pytest

import mpadrc
from mpadrc.plants.units import angle_unit, effort_unit, plant_units, units_text


@pytest.mark.parametrize(
    ("units", "text"),
    [
        (("rad", "rad"), ("rad", "N m")),
        (("m",), ("m", "N")),
        (("rad", "m", "m"), ("rad / m", "N m / N")),
        (("deg",), ("deg", "N m")),
        (("mm",), ("mm", "effort for mm")),
    ],
)
def test_units_text(units, text):
    assert units_text(units) == text


def test_angle_and_effort_units():
    assert all(angle_unit(u) for u in ("rad", "Radian", " radians "))
    assert not any(angle_unit(u) for u in ("m", "deg", "mrad"))
    assert [effort_unit(u) for u in ("rad", "m", "deg")] == ["N m", "N", "N m"]


def test_plant_units_are_the_plants_or_rad():
    assert plant_units(mpadrc.plant("two-link-arm")) == ("rad", "rad")

    class Bare:
        n = 2

    assert plant_units(Bare()) == ("rad", "rad")
    assert plant_units(Bare(), 3) == ("rad",) * 3


def test_gain_unit_one_phrase_for_every_output():
    """The noise-to-effort gain's unit: effort per position on one kind of axis, the one mixed-unit phrase
    (used by the report, tune and the proposal's text) on a plant with both."""
    from mpadrc.plants.units import MIXED_GAIN_UNIT, gain_unit

    assert gain_unit(("rad", "rad")) == "N m/rad"
    assert gain_unit(("m",), per=" per ") == "N per m"
    assert gain_unit(("m", "rad")) == MIXED_GAIN_UNIT == "effort_i/unit_j, the axes' own units"
