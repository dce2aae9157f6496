"""A study's grids and a plant's size are bounded up front by what they would cost.

Every grid key of :data:`mpadrc.report.study.GRID_CAPS` over its cap is refused when the study is loaded (an
:class:`InputError` naming the key, the estimate and the limit; exit 2 and one line at the command line), the
value just inside is accepted, and the bundled studies (full and quick) are far inside every cap.  The dense
linear analysis refuses a plant of more than :data:`mpadrc.linear.plant.MAX_ANALYSIS_N` axes.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import mpadrc
from mpadrc.cli import main
from mpadrc.errors import InputError
from mpadrc.linear import as_linearization, theorem1
from mpadrc.linear.plant import MAX_ANALYSIS_N
from mpadrc.report import load_report_study
from mpadrc.report import study as st

ANALYSIS = Path(mpadrc.__file__).parent / "analysis"
SECTIONS = ("plant", "eso", "theorem", "closed_loop", "frequency", "simulation")


def arm_study(tmp_path: Path, *replace: tuple[str, str]) -> Path:
    """The bundled two-link-arm study with its files named by absolute path and each ``(old, new)`` line replaced."""
    text = (ANALYSIS / "two-link-arm.toml").read_text()
    for name in ("two-link-arm-sim.toml", "two-link-arm-campaign.toml"):
        text = text.replace(f'"{name}"', json.dumps(str(ANALYSIS / name)))
    for old, new in replace:
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / "study.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("name", ["paper", "two-link-arm"])
def test_bundled_studies_are_far_inside_every_cap(name):
    study = load_report_study(name)
    for quick in (False, True):
        cfg = study.config(quick)
        for scen in study.scenarios:
            sizes = st.grid_sizes({s: dict(cfg[s]) for s in SECTIONS}, scen.n)
            assert sizes.keys() == st.GRID_CAPS.keys()
            for key, (size, _) in sizes.items():
                assert size * 50 <= st.GRID_CAPS[key][0], (name, quick, key, size)


@pytest.mark.parametrize(
    "old, new, match",
    [
        ("map_points = 25", "map_points = 5000", r"\[closed_loop\] map_points: 37 x 5000 = 1.85e\+05 closed-loop"),
        ("n_omega = 300", "n_omega = 300000000", r"\[eso\] n_omega: 300000000 = 3e\+08 frequencies .* cap 1e\+06"),
        ("Ts_grid = 97", "Ts_grid = 10001", r"\[closed_loop\] Ts_grid: 10001 = 1e\+04 sampled-loop"),
        ("mu_points = 100", "mu_points = 20000", r"\[frequency\] mu_points: 20000 .* over the cap 1e\+04"),
        ("trajectory_points = 41", "trajectory_points = 100001", r"\[theorem\] trajectory_points"),
        (
            "closed_loop = { window_grid = 81",
            "closed_loop = { window_grid = 100001",
            r"\[quick\] closed_loop.window_grid: 100001",
        ),
    ],
)
def test_a_grid_over_its_cap_is_refused_naming_the_key(tmp_path, old, new, match):
    with pytest.raises(InputError, match=match):
        load_report_study(arm_study(tmp_path, (old, new)))


def test_the_map_cap_counts_both_axes_and_just_inside_loads(tmp_path):
    inside = arm_study(tmp_path, ("map_b_points = 37", "map_b_points = 100"), ("map_points = 25", "map_points = 1000"))
    assert load_report_study(inside).config(False).get("closed_loop", "map_points") == 1000
    outside = arm_study(tmp_path, ("map_b_points = 37", "map_b_points = 100"), ("map_points = 25", "map_points = 1001"))
    with pytest.raises(InputError, match=r"100 x 1001 = 1e\+05 .* over the cap 1e\+05"):
        load_report_study(outside)


def test_the_range_grid_counts_every_axis(tmp_path):
    # range_points ** n for the arm (n = 2): 1000 ** 2 = 1e6 is the cap, 1001 ** 2 over it
    load_report_study(arm_study(tmp_path, ("range_points = 5", "range_points = 1000")))
    with pytest.raises(InputError, match=r"\[quick\] plant.range_points: 1001 \*\* 2"):
        load_report_study(arm_study(tmp_path, ("range_points = 5", "range_points = 1001")))


def test_cli_report_refuses_a_huge_grid_with_exit_2_and_one_line(tmp_path, capsys):
    path = arm_study(tmp_path, ("map_points = 25", "map_points = 5000"))
    rc = main(["report", "--study", str(path), "--out", str(tmp_path / "out"), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and "[closed_loop] map_points: 37 x 5000" in err[0], err
    assert not (tmp_path / "out").exists()


def test_dense_analysis_refuses_a_plant_over_the_cap_and_takes_the_cap():
    n = MAX_ANALYSIS_N + 1
    with pytest.raises(InputError, match=rf"B: the plant has n = {n} axes; .* over the cap n <= {MAX_ANALYSIS_N}"):
        theorem1(1000.0 * np.eye(n), 80.0, 3e4, 5.0)
    assert as_linearization(1000.0 * np.eye(MAX_ANALYSIS_N)).n == MAX_ANALYSIS_N  # just inside


def test_cli_theorem_refuses_n_1000_at_once_with_one_line(capsys):
    B = json.dumps((1000.0 * np.eye(1000)).tolist())
    rc = main(["theorem", "--B", B, "--p", "80", "--omega0", "3e4", "--beta0", "5"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and "the plant has n = 1000 axes" in err[0] and "GB" in err[0], err


def test_a_study_simulation_duration_is_checked_against_the_run_caps(tmp_path):
    # the arm's Ts = 1e-4 s: 1e5 s is 1e9 periods (the cap), 1.1e5 s over it
    inside = arm_study(tmp_path, ("[simulation]\n", "[simulation]\nduration = 1e5\n"))
    assert load_report_study(inside).config(False).get("simulation", "duration") == 1e5
    outside = arm_study(tmp_path, ("[simulation]\n", "[simulation]\nduration = 1.1e5\n"))
    with pytest.raises(InputError, match=r"\[simulation\] duration: 1.1e\+09 periods, over the cap 1e\+09"):
        load_report_study(outside)
