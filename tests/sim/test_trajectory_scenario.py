"""``[reference] kind = "quintic" | "waypoints" | "minimum-jerk"`` in scenario files (mpadrc.sim.scenario)."""

from __future__ import annotations

import math
import tomllib

import pytest

from mpadrc.config import analysis_dir
from mpadrc.errors import ConfigError, InputError
from mpadrc.sim.references import QuinticReference, TrajectoryLimits, WaypointReference, minimum_jerk
from mpadrc.sim.scenario import Scenario


def arm(reference: dict) -> dict:
    """The bundled two-link-arm scenario (n = 2) with ``reference`` as its [reference] table."""
    data = tomllib.loads((analysis_dir() / "two-link-arm-sim.toml").read_text())
    data["reference"] = reference
    return data


def test_quintic_from_a_file():
    ref = Scenario.from_dict(
        arm({"kind": "quintic", "start": 0.0, "goal": [0.5, -0.3], "duration_s": [1.0, 2.0], "t0_s": 0.5})
    ).reference
    assert ref == QuinticReference((0.0,), (0.5, -0.3), (1.0, 2.0), (0.5,))


def test_waypoints_from_a_file():
    table = {
        "kind": "waypoints",
        "points": [0.0, [0.5, 0.2], [0.5, -0.2]],
        "start_times_s": [0.5, 2.0],
        "durations_s": [1.0, [0.0, 1.5]],
    }
    ref = Scenario.from_dict(arm(table)).reference
    assert ref == WaypointReference([0.0, (0.5, 0.2), (0.5, -0.2)], [0.5, 2.0], [1.0, (0.0, 1.5)])


def test_minimum_jerk_from_a_file_is_the_library_call():
    table = {"kind": "minimum-jerk", "points": [0.0, [0.8, 0.4], 0.0], "a_max": 20.0, "v_max": [2.0, 1.0]}
    table |= {"dwell_s": 0.3, "t0_s": 0.25, "synchronise": False}
    ref = Scenario.from_dict(arm(table)).reference
    want = minimum_jerk(
        [0.0, (0.8, 0.4), 0.0], TrajectoryLimits(v_max=(2.0, 1.0), a_max=20.0), 0.25, 0.3, synchronise=False
    )
    assert ref == want


def test_check_working_range_uses_the_plants_range_and_qd_max():
    # the arm: |q| <= pi, |q'| <= 4 pi; a 4 rad move leaves the range, a quick 1 rad move exceeds qd_max
    far = {"kind": "quintic", "start": 0.0, "goal": [4.0, 0.0], "duration_s": 10.0}
    Scenario.from_dict(arm(far))  # unchecked unless asked
    with pytest.raises(InputError, match=r"\[reference\] QuinticReference leaves the limits: axis 0 \(shoulder\)"):
        Scenario.from_dict(arm(far | {"check_working_range": True}))
    quick = {"kind": "quintic", "start": 0.0, "goal": 1.0, "duration_s": 0.1, "check_working_range": True}
    with pytest.raises(InputError, match=r"peak velocity 18.75, above v_max = 12.56"):
        Scenario.from_dict(arm(quick))
    # minimum-jerk with check_working_range: v_max defaults to qd_max, so only a_max needs giving
    mj = {"kind": "minimum-jerk", "points": [0.0, 3.0], "a_max": 1e4, "check_working_range": True}
    ref = Scenario.from_dict(arm(mj)).reference
    assert ref.envelope(2).v_peak.max() == pytest.approx(4 * math.pi, rel=1e-15)


@pytest.mark.parametrize(
    "table, match",
    [
        ({"kind": "quintic", "goal": 1.0, "duration_s": 1.0}, r"\[reference\] start: required"),
        (
            {"kind": "quintic", "start": 0.0, "goal": 1.0, "duration_s": 1.0, "durations_s": [1.0]},
            r"\[reference\] durations_s: unknown key; valid: a_max, check_working_range, duration_s",
        ),
        (
            {"kind": "quintic", "start": 0.0, "goal": [1.0, 2.0, 3.0], "duration_s": 1.0},
            r"\[reference\] goal: must have 2 entries \(one per axis of the plant\), got 3",
        ),
        (
            {"kind": "quintic", "start": 0.0, "goal": 1.0, "duration_s": -1.0},
            r"\[reference\] duration_s: must be finite and >= 0, got -1.0",
        ),
        (
            {"kind": "quintic", "start": 0.0, "goal": 1.0, "duration_s": 0.0},
            r"\[reference\] QuinticReference: segment 0 moves axis 0 by 1 in zero time",
        ),
        (
            {"kind": "quintic", "start": 0.0, "goal": 1.0, "duration_s": 1.0, "v_max": 1.0},
            r"\[reference\] QuinticReference leaves the limits: axis 0 \(shoulder\) has peak velocity 1.875",
        ),
        (
            {"kind": "waypoints", "points": [0.0, 1.0, 0.0], "start_times_s": [0.0, 0.0], "durations_s": [1, 1]},
            r"\[reference\] start_times_s: entries must be increasing",
        ),
        (
            {"kind": "waypoints", "points": [0.0, 1.0, 0.0], "start_times_s": [2.0, 1.0], "durations_s": [1, 1]},
            r"\[reference\] start_times_s: entries must be increasing",
        ),
        (
            {"kind": "waypoints", "points": [0.0, 1.0, 0.0], "start_times_s": [0.0, 0.5], "durations_s": [1, 1]},
            r"\[reference\] WaypointReference: segment 0 of axis 0 ends at 1 s, after segment 1 starts",
        ),
        (
            {"kind": "waypoints", "points": [0.0, 1.0], "start_times_s": [0.0, 2.0], "durations_s": [1, 1]},
            r"\[reference\] points: 2 waypoints; 2 start times need one more",
        ),
        (
            {"kind": "waypoints", "points": [0.0, [1.0, 2.0, 3.0]], "start_times_s": [0.0], "durations_s": [1]},
            r"\[reference\] points\[1\]: must have 2 entries",
        ),
        (
            {"kind": "waypoints", "points": [0.0, "x"], "start_times_s": [0.0], "durations_s": [1]},
            r"\[reference\] points\[1\]: must be a number",
        ),
        (
            {"kind": "waypoints", "points": [0.0, 1.0], "start_times_s": [0.0], "durations_s": [1, 2]},
            r"\[reference\] durations_s has 2 entries; 1 start times need 1",
        ),
        ({"kind": "minimum-jerk", "points": [0.0, 1.0]}, r"\[reference\] v_max: minimum-jerk needs v_max or a_max"),
        (
            {"kind": "minimum-jerk", "points": [0.0], "v_max": 1.0},
            r"\[reference\] points needs at least 2 waypoints",
        ),
        (
            {"kind": "minimum-jerk", "points": [0.0, 1.0], "v_max": 0.0},
            r"\[reference\] v_max: must be finite and > 0",
        ),
        (
            {"kind": "minimum-jerk", "points": [0.0, 1.0], "v_max": 1.0, "dwell_s": -1.0},
            r"\[reference\] dwell_s: must be finite and >= 0",
        ),
        (
            {"kind": "minimum-jerk", "points": [0.0, 1.0], "v_max": 1.0, "synchronise": "yes"},
            r"\[reference\] synchronise: must be true or false",
        ),
        (
            {"kind": "minimum-jerk", "points": [0.0, 1.0], "v_max": 1.0, "duration_s": 1.0},
            r"\[reference\] duration_s: unknown key",
        ),
    ],
)
def test_bad_trajectory_tables_name_the_key(table, match):
    with pytest.raises(InputError, match=match):
        Scenario.from_dict(arm(table))


def test_schema_errors_are_config_errors():
    with pytest.raises(ConfigError):
        Scenario.from_dict(arm({"kind": "waypoints", "points": [0.0, 1.0], "start_times_s": [0.0]}))
