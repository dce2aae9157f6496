"""``mpadrc simulate`` and ``mpadrc bench`` from the command line (in-process)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mpadrc.cli import main
from mpadrc.sim.result import SimulationResult
from mpadrc.sim.scenario import load_scenario


def run_json(capsys, argv):
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)


def test_simulate_json_keys_and_values_equal_the_library(capsys):
    data = run_json(
        capsys, ["simulate", "--scenario", "sim1", "--controller", "pd-1e-3", "--duration", "0.002", "--json"]
    )
    for key in ("rms_error", "max_abs_error", "max_abs_torque", "control_noise"):
        assert len(data[key]) == 3
    for key in ("saturation_fraction", "diverged", "steps", "wall_s"):
        assert key in data
    assert data["steps"] == round(0.002 / load_scenario("sim1").Ts)
    lib = load_scenario("sim1").run("pd-1e-3", duration=0.002)
    np.testing.assert_allclose(data["rms_error"], lib.metrics.rms_error, rtol=0, atol=0)


def test_simulate_writes_outputs(tmp_path, capsys):
    out, fig = tmp_path / "run.npz", tmp_path / "run.png"
    main(
        [
            "simulate",
            "--scenario",
            "sim1",
            "--duration",
            "0.001",
            "--beta0",
            "[7.4, 7.1, 0.29]",
            "--out",
            str(out),
            "--plot",
            str(fig),
        ]
    )
    capsys.readouterr()
    res = SimulationResult.load(out)
    assert res.meta["gains"]["beta0"] == [7.4, 7.1, 0.29]
    assert res.t.size == round(0.001 / load_scenario("sim1").Ts) and res.meta["controller"] == "mp-adrc"
    assert fig.stat().st_size > 1000


def test_table2_gains_saturate_without_divergence_exit_zero(capsys):
    data = run_json(
        capsys,
        [
            "simulate",
            "--scenario",
            "sim1",
            "--controller",
            "mp-adrc",
            "--beta0",
            "5000",
            "--duration",
            "0.01",
            "--noise-std",
            "0",
            "--json",
        ],
    )
    # Table 2's beta0 is exactly unstable but the +/-30 N m clamp keeps the state bounded:
    # a saturated limit cycle, reported as such, not as divergence.
    assert data["diverged"] is False and data["saturation_fraction"] > 0.9


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["simulate", "--scenario", "sim1", "--p", "0"], "--p must be > 0"),
        (["simulate", "--scenario", "sim1", "--omega0", "-3"], "--omega0 must be > 0"),
        (["simulate", "--scenario", "sim1", "--beta0", "[1, 2]"], "beta0"),
        (["simulate", "--scenario", "sim1", "--beta0", "nan"], "--beta0"),
        (["simulate", "--scenario", "sim1", "--Ts", "0"], "--Ts must be > 0"),
        (["simulate", "--scenario", "nowhere.toml"], "scenario file not found"),
        (["simulate"], "--scenario: give a scenario (a bundled name or a TOML file), or --plant"),
        (["simulate", "--scenario", "sim1", "--params", "sim9"], "unknown parameter set"),
        (["simulate", "--scenario", "sim1", "--out", "x.txt"], "--out must end in"),
        (["simulate", "--scenario", "sim1", "--seed", "-1"], "--seed must be >= 0"),
        (["simulate", "--scenario", "sim1", "--controller", "lqr"], "no controller 'lqr'"),
        (["simulate", "--scenario", "sim1", "--tau-d", "1e-3"], "tau_d does not apply"),
        (["bench", "--repeats", "0"], "--repeats must be >= 1"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(argv, needle, capsys):
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and needle in err


_ELEMENTS = """
[actuator]
tau_max = [150.0, 15.0]
anti_windup = "clamp"
delay = [1, 0]
bandwidth = 800.0
rate_limit = [2.0e4, 3.0e3]
bits = 12

[sensor]
resolution = 1.0e-4
"""


def test_simulate_echoes_the_actuator_and_sensor_it_ran_with(capsys, tmp_path):
    """The JSON names every actuator and sensor element of the run (None: off), equal to the scenario's
    Actuator/Sensor (and to the engine's record of the elements that are on); ``--tau-max`` replaces the limit
    only; the text lists the elements that are on, in the plant's units."""
    import re
    import tomllib

    from mpadrc.config import analysis_dir

    doc = (analysis_dir() / "two-link-arm-sim.toml").read_text()
    assert "actuator" in tomllib.loads(doc)
    path = tmp_path / "arm.toml"
    body = re.sub(r"(?ms)^\[actuator\].*?(?=^\[)", "", doc)  # the bundled file without its [actuator]
    path.write_text(body + _ELEMENTS)
    argv = ["simulate", "--scenario", str(path), "--controller", "mp-adrc", "--duration", "0.01", "--no-progress"]
    d = run_json(capsys, [*argv, "--json"])
    assert d["actuator"] == {
        "tau_max": [150.0, 15.0],
        "anti_windup": "clamp",
        "delay": [1, 0],
        "bandwidth": 800.0,
        "rate_limit": [2.0e4, 3.0e3],
        "bits": 12,
        "resolution": None,
    }
    assert d["sensor"] == {"resolution": 1e-4}
    scen = load_scenario(path)
    on = {k: v for k, v in d["actuator"].items() if k not in ("tau_max", "anti_windup") and v is not None}
    assert on == scen.actuator.loop_elements() == scen.run("mp-adrc", duration=0.01).meta["actuator"]
    d = run_json(capsys, [*argv, "--json", "--tau-max", "[100, 10]"])
    assert d["actuator"]["tau_max"] == [100.0, 10.0] and d["actuator"]["delay"] == [1, 0]
    assert d["actuator"]["bits"] == 12 and d["sensor"]["resolution"] == 1e-4
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert (
        "actuator               tau_max [150, 15] N m, anti-windup clamp, delay [1, 0] periods, converter 12 bits"
        in out
    )
    assert "rate limit [20000, 3000] N m/s, lag bandwidth 800 rad/s" in out
    assert "sensor                 resolution 1e-04 rad" in out


def test_simulate_without_loop_elements_echoes_them_off(capsys):
    d = run_json(capsys, ["simulate", "--scenario", "sim1", "--controller", "pd-1e-3", "--duration", "0.002", "--json"])
    assert d["actuator"] == {
        "tau_max": 30.0,
        "anti_windup": "back-calculation",
        "delay": 0,
        "bandwidth": None,
        "rate_limit": None,
        "bits": None,
        "resolution": None,
    }
    assert d["sensor"] == {"resolution": None}
    argv = ["simulate", "--plant", "two-link-arm", "--controller", "pd", "--Kp", "[400,300]", "--Kv", "[40,30]"]
    d = run_json(capsys, [*argv, "--tau-d", "5e-3", "--Ts", "1e-4", "--duration", "0.01", "--tau-max", "50", "--json"])
    assert d["actuator"]["tau_max"] == 50.0 and d["actuator"]["anti_windup"] is None and d["actuator"]["delay"] == 0
    assert d["sensor"] == {"resolution": None}
