"""``mpadrc.sim.bench``: the benchmark runs a scenario's loop, and refuses a loop its python-control baseline
cannot be the same as (a wind that varies, an actuator drive, a delay, a sensor, a saturating loop)."""

from __future__ import annotations

import pytest

from mpadrc.errors import InputError
from mpadrc.sim.bench import run_benchmark


def test_the_default_loop_runs_and_equals_its_python_control_baseline():
    """The core's two-link arm under its MP-ADRC entry: the engine and python-control compute the same q."""
    r = run_benchmark(duration=0.01, repeats=1, pc_steps=50)
    assert r.scenario == "two-link-arm-sim" and r.controller == "mp-adrc" and r.Ts == 1e-4
    assert r.engine_steps == 100 and r.python_control_steps == 50
    assert r.max_abs_q_difference < 1e-12 and r.steps_per_second > 0 and r.python_control_steps_per_second > 0


def _scenario(tmp_path, extra: str) -> str:
    from mpadrc.config import bundled_file

    text = bundled_file("two-link-arm-sim").read_text()
    path = tmp_path / "arm.toml"
    path.write_text(text.replace('anti_windup = "clamp"', 'anti_windup = "clamp"\n' + extra))
    return str(path)


@pytest.mark.parametrize(
    "extra, match",
    [
        ("delay = 1", r"plain saturation; .* \(delay or sensor\)"),
        ("bandwidth = 100.0", r"plain saturation; .* \(bandwidth\)"),
    ],
)
def test_a_loop_the_baseline_cannot_run_is_refused(tmp_path, extra, match):
    with pytest.raises(InputError, match=match):
        run_benchmark(scenario=_scenario(tmp_path, extra), duration=0.01, repeats=1, pc_steps=10)


def test_a_varying_wind_is_refused():
    with pytest.raises(InputError, match=r"takes a constant wind; scenario 'sim1' has GustyWind"):
        run_benchmark(scenario="sim1", duration=1e-4, repeats=1, pc_steps=10)


def test_an_unknown_controller_entry_is_named():
    with pytest.raises(InputError, match="lqr"):
        run_benchmark(controller="lqr", duration=0.01, repeats=1, pc_steps=10)
