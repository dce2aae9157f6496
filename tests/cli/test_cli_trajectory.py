"""``mpadrc simulate --scenario file.toml`` with a trajectory reference: runs, and bad tables exit 2 with one line."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mpadrc.cli import main
from mpadrc.sim.references import QuinticReference
from mpadrc.sim.scenario import load_scenario

HEAD = """
[plant]
kind = "linear"
A1 = [[1.0, 0.0], [0.0, 2.0]]
A0 = [[4.0, 0.0], [0.0, 1.0]]
B = [[2.0, 0.0], [0.0, 1.0]]

[scenario]
duration = 1.5
Ts = 1.0e-4
transient_s = 0.0

[actuator]
tau_max = 50.0

[controllers.mp-adrc]
type = "mp-adrc"
p = 20.0
omega0 = 400.0
beta0 = [50.0, 25.0]
"""

GOOD = """
[reference]
kind = "quintic"
start = 0.0
goal = [0.1, -0.2]
duration_s = [0.5, 0.8]
t0_s = 0.2
v_max = 1.0
"""


def write(tmp_path, reference: str):
    path = tmp_path / "traj.toml"
    path.write_text(HEAD + reference)
    return path


def test_a_quintic_scenario_runs_and_tracks(tmp_path, capsys):
    path = write(tmp_path, GOOD)
    assert load_scenario(path).reference == QuinticReference(0.0, (0.1, -0.2), (0.5, 0.8), 0.2)
    rc = main(["simulate", "--scenario", str(path), "--controller", "mp-adrc", "--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    data = json.loads(out)
    assert not data["diverged"] and data["saturation_fraction"] == 0.0
    assert np.all(np.asarray(data["max_abs_error"]) < 0.02 * np.array([0.1, 0.2]))


@pytest.mark.parametrize(
    "reference, needle",
    [
        (GOOD.replace("duration_s", "duraton_s"), "[reference] duraton_s: unknown key"),
        (GOOD.replace("[0.1, -0.2]", "[0.1, -0.2, 0.3]"), "[reference] goal: must have 2 entries"),
        (GOOD.replace("v_max = 1.0", "v_max = 0.1"), "[reference] QuinticReference leaves the limits: axis 0"),
        (GOOD + "check_working_range = true\n", "above q_hi = 0.0"),  # a LinearPlant's range is the point 0
        (
            '[reference]\nkind = "waypoints"\npoints = [0.0, 1.0, 0.0]\nstart_times_s = [1.0, 0.5]\n'
            "durations_s = [0.4, 0.4]\n",
            "[reference] start_times_s: entries must be increasing",
        ),
        (
            '[reference]\nkind = "waypoints"\npoints = [0.0, [1.0, 2.0]]\nstart_times_s = [0.0]\n'
            "durations_s = [[0.4, 0.4, 0.4]]\n",
            "[reference] durations_s[0]: must have 2 entries",
        ),
        ('[reference]\nkind = "minimum-jerk"\npoints = [0.0, 1.0]\n', "minimum-jerk needs v_max or a_max"),
        ('[reference]\nkind = "minimum-jerk"\npoints = 1.0\na_max = 2.0\n', "[reference] points: must be"),
    ],
)
def test_bad_trajectory_files_exit_2_with_one_line(tmp_path, capsys, reference, needle):
    path = write(tmp_path, reference)
    assert main(["simulate", "--scenario", str(path), "--controller", "mp-adrc"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and needle in err, err
