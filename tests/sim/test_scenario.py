"""Scenario files: strict validation before computation, and runs that use the file's values."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from mpadrc.config import analysis_dir, bundled_file
from mpadrc.sim.scenario import Scenario, load_scenario

ANALYSIS = analysis_dir()  # the bundled files (package data)


def raw(name: str = "sim1") -> dict:
    return tomllib.loads(bundled_file(name).read_text())


@pytest.mark.parametrize("name, params", [("sim1", "gouvea2023-sim1"), ("sim2", "gouvea2023-sim2")])
def test_paper_scenarios_load_with_table_values(name, params):
    s = load_scenario(name)
    assert s.params_name == params
    mp = s.controllers["mp-adrc"]
    assert (mp["p"], mp["omega0"], mp["beta0"]) == (80.0, 3.0e4, 5000.0)  # Table 2 as printed
    assert {s.controllers[f"pd-{t}"]["tau_d"] for t in ("1e-4", "1e-3", "1e-2")} == {1e-4, 1e-3, 1e-2}
    for k in ("pd-1e-4", "pd-1e-3", "pd-1e-2"):
        assert (s.controllers[k]["Kp"], s.controllers[k]["Kv"]) == (4096.0, 89.6)
    assert s.actuator.tau_max == 30.0
    assert s.assumptions, "what the paper only shows in figures must be listed"
    wing = s.plant()
    assert wing.params.span_m == {"sim1": 0.279, "sim2": 0.140}[name]


def test_ladrc_nominal_b_comes_from_sim1_in_both_scenarios():
    b1 = load_scenario("sim1").controller("ladrc").design.B_hat
    b2 = load_scenario("sim2").controller("ladrc").design.B_hat
    np.testing.assert_allclose(b1, b2)  # designed on the Sim 1 wing: Sim 2 is the parameter change


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda d: d["wind"].update(amplitde_m_s=[1.0, 0.0, 0.0]), r"\[wind\] amplitde_m_s: unknown key"),
        (lambda d: d["plant"].update(params="sim3"), r"\[plant\] params: .*'sim3'"),
        (lambda d: d["scenario"].update(Ts=-1e-6), r"\[scenario\] Ts: must be finite and > 0"),
        (lambda d: d["scenario"].update(duration=float("nan")), r"\[scenario\] duration"),
        (lambda d: d["controllers"]["mp-adrc"].update(p=0.0), r"\[controllers.mp-adrc\] p: must be finite and > 0"),
        (lambda d: d["controllers"]["mp-adrc"].update(bet0=1.0), r"\[controllers.mp-adrc\] bet0: unknown key"),
        (lambda d: d["controllers"]["mp-adrc"].update(beta0=[1.0, 2.0]), r"beta0"),
        (lambda d: d.update(extra={}), r"\[extra\]: unknown section"),
        (lambda d: d["noise"].update(std=-1.0), r"\[noise\] std: must be finite and >= 0"),
        (lambda d: d["reference"].update(kind="square"), r"\[reference\] kind: unknown 'square'"),
        (lambda d: d["plant"]["options"]["aero"].update(span_points=0), r"^\[plant\] options: .*span_points"),
        (lambda d: d["actuator"].update(anti_windup="maybe"), r"\[actuator\] anti_windup"),
        (lambda d: d["scenario"].update(transient_s=5.0), r"transient_s: must be < duration"),
    ],
)
def test_bad_files_are_rejected_naming_the_key(edit, match):
    data = raw()
    edit(data)
    with pytest.raises(ValueError, match=match):
        Scenario.from_dict(data)


OLD_UNIT_KEYS = [
    ("noise", {}, "std_rad", 1e-5),
    ("reference", {"kind": "constant"}, "value_rad", 0.0),
    ("reference", {"kind": "sinusoid", "frequency_hz": 1.0}, "amplitude_rad", 0.1),
    ("reference", {"kind": "sinusoid", "frequency_hz": 1.0, "amplitude": 0.1}, "offset_rad", 0.0),
    ("reference", {"kind": "quintic", "goal": 0.1, "duration_s": 0.1}, "start_rad", 0.0),
    ("reference", {"kind": "quintic", "start": 0.0, "duration_s": 0.1}, "goal_rad", 0.1),
    ("reference", {"kind": "minimum-jerk", "v_max": 1.0}, "points_rad", [0.0, 0.1]),
    ("reference", {"kind": "waypoints", "start_times_s": [0.0], "durations_s": [0.1]}, "points_rad", [0.0, 0.1]),
]


@pytest.mark.parametrize("section, base, old, value", OLD_UNIT_KEYS)
def test_the_unit_named_keys_are_unknown_keys(section, base, old, value):
    """The position keys carry no unit (they are in each axis' own: rad or m): ``std_rad``, ``value_rad``, ...
    are unknown keys, the schema's usual error with the valid ones listed (no alias)."""
    data = raw()
    data[section] = {**base, old: value}
    new = old.removesuffix("_rad")
    with pytest.raises(ValueError, match=rf"^\[{section}\] {old}: unknown key; valid: .*\b{new}\b"):
        Scenario.from_dict(data)


def test_bundled_scenarios_keep_their_values_under_the_unit_neutral_keys():
    """The bundled files' references and noise, read through the renamed keys: the values of the study."""
    arm = load_scenario("two-link-arm-sim")
    assert arm.reference.amplitude == (0.8, 0.6) and arm.reference.offset == (0.0, 0.0)
    assert arm.reference.phase_rad == (0.0, 1.5707963267948966)
    assert load_scenario("rigid-body-sim").reference.value == (0.3925, 0.175, 0.3925)
    for name in ("sim1", "sim2", "two-link-arm-sim", "rigid-body-sim"):
        s = load_scenario(name)
        assert s.noise.std == (1e-5,) * s.n, name


def test_run_uses_scenario_values_and_overrides():
    s = load_scenario("sim1")
    res = s.run("mp-adrc", duration=2e-4, beta0=0.3)
    assert res.meta["gains"]["beta0"] == 0.3 and res.meta["scenario"] == "sim1"
    assert res.meta["Ts"] == s.Ts and res.meta["steps"] == round(2e-4 / s.Ts)
    with pytest.raises(ValueError, match="tau_d does not apply"):
        s.controller("mp-adrc", tau_d=1e-3)
    with pytest.raises(ValueError, match="no controller 'foo'"):
        s.controller("foo")


def test_the_plant_is_reached_by_one_name():
    """``Scenario.plant()`` and ``run(plant=)``: the paper's scenarios have no wing-named second route."""
    import inspect

    assert not hasattr(Scenario, "wing")
    assert "wing" not in inspect.signature(Scenario.run).parameters


def test_missing_file_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        load_scenario(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[scenario\nname=")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_scenario(bad)
