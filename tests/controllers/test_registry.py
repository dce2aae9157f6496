"""The controller registry: each type registered once, the built-in factories are the constructors, and a fourth
type registered by a test is accepted by the scenario loader, the campaign grid and ``simulate --plant`` with no
other edit."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest

from mpadrc.campaign import CampaignStudy
from mpadrc.cli import main
from mpadrc.config import analysis_dir
from mpadrc.config import schema as sc
from mpadrc.controllers import BuildSetting, augmented_pd, controller_type, controller_types, ladrc, mp_adrc
from mpadrc.controllers.registry import ControllerType, register_controller_type, unregister_controller_type
from mpadrc.errors import ConfigError, InputError
from mpadrc.sim.scenario import Scenario, load_scenario

TOY = "pd-no-ff"


def _same(a, b) -> None:
    for m in ("A", "B", "C", "D"):
        np.testing.assert_array_equal(getattr(a, m), getattr(b, m))
    assert a.feedforward == b.feedforward and a.name == b.name


def test_the_built_in_types_and_an_unknown_name():
    assert controller_types()[:3] == ("mp-adrc", "ladrc", "pd")
    with pytest.raises(InputError, match=r"^unknown controller type 'lqr'; valid: mp-adrc, ladrc, pd"):
        controller_type("lqr")
    with pytest.raises(InputError, match="already registered"):
        register_controller_type(controller_type("pd"))
    with pytest.raises(InputError, match="built-in"):
        unregister_controller_type("pd")
    assert [controller_type(t).modified_plant for t in ("mp-adrc", "ladrc", "pd")] == [True, False, False]
    assert [controller_type(t).observer for t in ("mp-adrc", "ladrc", "pd")] == [True, True, False]
    for t in controller_types():  # the grid keys and flags are gains (or X_scale of a gain)
        e = controller_type(t)
        assert all(k in e.gains or k.removesuffix("_scale") in e.gains for k in e.grid_keys)
        assert all(k in e.gains for k in e.flags) and all(k in e.gains for ks in e.needs.values() for k in ks)


def test_the_registered_factories_are_the_constructors():
    """Differential: the registry builds exactly what the constructors build (Table 2 gains, the sim1 entries)."""
    scen = load_scenario("sim1")
    B = scen.plant().linearize(np.array(scen.q0), np.array(scen.qd0)).B
    s = BuildSetting(n=3, anti_windup="clamp", nominal_B=lambda params: B)
    _same(
        controller_type("mp-adrc").build({"p": 80.0, "omega0": 3e4, "beta0": 5000.0}, s),
        mp_adrc(80.0, 3e4, 5000.0, n=3, anti_windup="clamp"),
    )
    _same(
        controller_type("ladrc").build({"omega0": 3e4, "omega_c": 60.0}, s),
        ladrc(B, 3e4, omega_c=60.0, anti_windup="clamp"),
    )
    _same(
        controller_type("pd").build({"Kp": 4096.0, "Kv": 89.6, "tau_d": 1e-4, "feedforward": False}, s),
        augmented_pd(4096.0, 89.6, 1e-4, n=3, feedforward=False),
    )
    for entry in ("mp-adrc", "ladrc", "pd-1e-4"):  # and the scenario asks the registry
        cfg = scen.controllers[entry]
        _same(
            scen.controller(entry),
            controller_type(cfg["type"]).build(
                cfg, BuildSetting(n=3, anti_windup=scen.anti_windup, nominal_B=lambda params: B)
            ),
        )
    with pytest.raises(InputError, match="B_hat: required"):
        controller_type("ladrc").build({"omega0": 3e4, "omega_c": 60.0}, BuildSetting(n=3))


@pytest.fixture
def toy():
    """A fourth controller type: the augmented PD without its computed torque, registered for one test."""
    entry = register_controller_type(
        ControllerType(
            name=TOY,
            label="PD without feed-forward",
            build=lambda g, s: augmented_pd(g["Kp"], g["Kv"], g["tau_d"], n=s.n, feedforward=False),
            gains={"Kp": sc.array(), "Kv": sc.array(), "tau_d": sc.positive()},
            grid_keys={"tau_d": sc.positive(), "Kp": sc.positive()},
            flags={"Kp": "--Kp", "Kv": "--Kv", "tau_d": "--tau-d"},
            needs={"simulate": ("Kp", "Kv", "tau_d")},
        )
    )
    try:
        yield entry
    finally:
        unregister_controller_type(TOY)
    assert TOY not in controller_types()


def _arm_with_toy() -> dict:
    d = tomllib.loads((analysis_dir() / "two-link-arm-sim.toml").read_text())
    pd = d["controllers"]["pd"]
    d["controllers"]["toy"] = {"type": TOY, "label": "toy", "Kp": pd["Kp"], "Kv": pd["Kv"], "tau_d": pd["tau_d"]}
    d["controllers"]["pd-plain"] = {**pd, "feedforward": False}
    return d


def test_a_registered_type_is_accepted_by_the_scenario_loader(toy):
    scen = Scenario.from_dict(_arm_with_toy())
    assert scen.controllers["toy"]["type"] == TOY and scen.entry(TOY) == "toy"
    _same(scen.controller("toy"), scen.controller("pd-plain"))
    a, b = scen.run("toy", duration=0.02, noise=None), scen.run("pd-plain", duration=0.02, noise=None)
    np.testing.assert_array_equal(a.q, b.q)  # the same loop, bit for bit
    np.testing.assert_array_equal(a.tau, b.tau)
    bad = _arm_with_toy()
    bad["controllers"]["toy"]["feedforward"] = True  # not a key of the toy type
    with pytest.raises(
        ConfigError,
        match=r"^\[controllers.toy\] feedforward: unknown key; valid: Kp, Kv, label, "
        r"tau_d, type$",
    ):
        Scenario.from_dict(bad)
    with pytest.raises(InputError, match="already registered"):
        register_controller_type(toy)


def test_a_registered_type_has_its_campaign_grid(toy, tmp_path):
    path = tmp_path / "arm.toml"
    text = (analysis_dir() / "two-link-arm-sim.toml").read_text()
    path.write_text(text + f'\n[controllers.toy]\ntype = "{TOY}"\nKp = [80.0, 8.0]\nKv = [6.0, 0.5]\ntau_d = 1.0e-3\n')
    d = {
        "campaign": {"scenario": str(path), "controllers": ["toy"], "runs": 1, "duration": 0.01},
        "parameters": {"distribution": "nominal"},
        "grid": {TOY: {"tau_d": [1e-3, 2e-3], "Kp": [100.0]}},
    }
    study = CampaignStudy.from_dict(d)
    assert study.grid_points("toy") == ((("tau_d", 1e-3), ("Kp", 100.0)), (("tau_d", 2e-3), ("Kp", 100.0)))
    d["grid"][TOY] = {"Kv": [1.0]}
    from mpadrc.campaign.study import LOOP_GRID_KEYS

    valid = ", ".join(sorted(("Kp", "tau_d", *LOOP_GRID_KEYS)))  # its gains and the scenario's loop elements
    with pytest.raises(ConfigError, match=rf"^\[grid.{TOY}\] Kv: unknown key; valid: {valid}$"):
        CampaignStudy.from_dict(d)


def test_a_registered_type_runs_from_the_command_line(toy, capsys):
    """``simulate --plant --controller pd-no-ff`` takes the toy's flags from the registry; the run is the
    library's run of the same realization (differential)."""
    import mpadrc
    from mpadrc.controllers import Actuator
    from mpadrc.sim.references import ConstantReference

    argv = [
        "simulate",
        "--plant",
        "two-link-arm",
        "--Ts",
        "1e-4",
        "--duration",
        "0.02",
        "--tau-max",
        "[150, 15]",
        "--r",
        "[0.1, 0.05]",
        "--Kp",
        "[400, 40]",
        "--Kv",
        "[40, 4]",
        "--tau-d",
        "1e-3",
    ]
    assert main([*argv, "--controller", TOY, "--json", "--no-progress"]) == 0
    cli = json.loads(capsys.readouterr().out)
    lib = mpadrc.simulate(
        mpadrc.plant("two-link-arm"),
        augmented_pd([400, 40], [40, 4], 1e-3, n=2, feedforward=False),
        ConstantReference((0.1, 0.05)),
        Ts=1e-4,
        duration=0.02,
        actuator=Actuator([150.0, 15.0]),
    )
    assert cli["rms_error"] == list(lib.metrics.rms_error) and max(cli["rms_error"]) > 0
    without_tau_d = argv[:-2]
    assert main([*without_tau_d, "--controller", TOY, "--no-progress"]) == 2
    assert "needs --tau-d" in capsys.readouterr().err


def test_after_unregistering_the_type_is_unknown_again(toy):
    unregister_controller_type(TOY)
    try:
        with pytest.raises(
            ConfigError, match=rf"^\[controllers.toy\] type: unknown '{TOY}'; valid: mp-adrc, ladrc, pd$"
        ):
            Scenario.from_dict(_arm_with_toy())
    finally:
        register_controller_type(toy)
