"""The [plant] table and the plant resolver: any plant by name, factory or matrices; every bad value names its key."""

from __future__ import annotations

import copy
import re
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mpadrc
from mpadrc.config import analysis_dir, bundled_file, bundled_names, study_dirs
from mpadrc.config.plant_spec import PLANT_KEYS, parse_plant, plant_from_spec
from mpadrc.errors import ConfigError, InputError
from mpadrc.sim.scenario import Scenario, load_scenario, with_plant

ARM_FACTORY = """
import mpadrc


def make_plant(params=None):
    return mpadrc.plant("two-link-arm", params)


def not_a_plant(params=None):
    return 42
"""

LINEAR = {"kind": "linear", "B": [[2.0, 0.3], [0.1, 1.5]], "A1": [[1.0, 0.0], [0.0, 1.0]]}


def _arm_scenario() -> dict:
    return tomllib.loads((analysis_dir() / "two-link-arm-sim.toml").read_text())


def _one_line(exc: BaseException) -> str:
    msg = str(exc)
    assert "\n" not in msg, msg
    return msg


# ------------------------------------------------------------------ the bundled files
def test_bundled_files_are_package_data_one_copy_each():
    names = bundled_names()
    for n in (
        "sim1",
        "sim2",
        "paper",
        "paper-campaign",
        "campaign-quick",
        "campaign-sim1",
        "two-link-arm",
        "two-link-arm-sim",
        "two-link-arm-campaign",
    ):
        assert n in names
        path = bundled_file(n)
        # the core's examples in mpadrc/analysis, the paper's files in its study package (entry point)
        home = analysis_dir() if n.startswith("two-link-arm") else study_dirs()[1]
        assert path is not None and path.parent == home
    assert analysis_dir().parts[-2:] == ("mpadrc", "analysis")  # inside the package, not beside src/
    assert study_dirs()[1].parts[-2:] == ("mpadrc_gouvea2023", "study")
    assert not any(analysis_dir().glob("sim*.toml")) and not any(analysis_dir().glob("paper*.toml"))
    assert bundled_file("no-such-file") is None and bundled_file("sim1.toml") is None and bundled_file("a/b") is None


# ------------------------------------------------------------------ the resolver
def test_builtin_names_and_sets_resolve():
    assert plant_from_spec("wing", "sim2").params_name == "gouvea2023-sim2"
    arm = plant_from_spec("two-link-arm")
    assert arm.n == 2 and tuple(arm.axis_names) == ("shoulder", "elbow")
    assert (
        plant_from_spec({"name": "wing", "params": "gouvea2023-sim1", "variant": "appendix-a"}).variant == "appendix-a"
    )


def test_factory_from_a_file_relative_to_the_toml_file_and_from_a_module(tmp_path):
    (tmp_path / "arm.py").write_text(ARM_FACTORY)
    spec = parse_plant({"factory": "arm.py:make_plant", "params": "kelly2005-pelican"}, base_dir=tmp_path)
    plant = spec.build()
    ref = mpadrc.plant("two-link-arm")
    q = np.array([0.3, -0.7])
    np.testing.assert_array_equal(plant.inertia(q), ref.inertia(q))
    # MODULE:FUNCTION (an importable module): the registry's own factory
    assert plant_from_spec("mpadrc.plants.arm:two_link_arm").n == 2
    with pytest.raises(ConfigError, match=r"\[plant\] factory: returned a int, not a plant"):
        parse_plant({"factory": "arm.py:not_a_plant"}, base_dir=tmp_path).build()
    with pytest.raises(ConfigError, match=r"\[plant\] factory: file not found: 'nope.py'"):
        parse_plant({"factory": "nope.py:make_plant"}, base_dir=tmp_path).build()
    with pytest.raises(ConfigError, match=r"has no function 'missing'"):
        parse_plant({"factory": "arm.py:missing"}, base_dir=tmp_path).build()


def test_linear_plant_by_matrices_is_eq21():
    plant = plant_from_spec(LINEAR)
    B = np.array(LINEAR["B"])
    q, qd, tau = np.array([0.1, -0.2]), np.array([0.5, 0.0]), np.array([1.0, 2.0])
    # Eq. (21): x'' = -A1 x' - A0 x + G + B tau, with A0 = G = 0 here
    np.testing.assert_allclose(plant.acceleration(q, qd, tau), -qd + B @ tau, rtol=1e-14)


# ------------------------------------------------------------------ scenarios with [plant]
def test_scenario_for_the_arm_has_n_vectors():
    s = load_scenario("two-link-arm-sim")
    assert s.n == 2 and s.params_name == "kelly2005-pelican" and s.q0 == (0.0, 0.0)
    assert s.actuator.tau_max == (150.0, 15.0) or np.array_equal(s.actuator.tau_max, [150.0, 15.0])
    assert s.variant is None


def test_a_scenario_without_its_plant_is_refused():
    """No plant is the default: a file without ``[plant]`` is refused naming the three ways, and the keys that
    once named a plant inside ``[scenario]`` are unknown keys."""
    data = tomllib.loads((bundled_file("two-link-arm-sim")).read_text())
    table = data.pop("plant")
    with pytest.raises(ConfigError, match=r"^\[plant\]: required section \(name = .*factory = .*kind = \"linear\""):
        Scenario.from_dict(data)
    data["plant"] = table
    data["scenario"]["params"] = table["params"]
    with pytest.raises(ConfigError, match=r"^\[scenario\] params: unknown key; valid: "):
        Scenario.from_dict(data)


def test_pd_feedforward_model_is_the_nominal_one_and_recorded():
    s2 = load_scenario("sim2")
    assert s2.feedforward_params("pd-1e-4") == "gouvea2023-sim1"  # Sim 2's PD keeps the nominal model
    assert s2.feedforward_params("pd-exact-model") == "gouvea2023-sim2"  # the labelled upper bound
    assert "upper bound" in s2.label("pd-exact-model")
    assert s2.feedforward_plant("pd-1e-4").params_name == "gouvea2023-sim1"
    assert s2.feedforward_plant("pd-exact-model") is s2.plant()
    assert s2.feedforward_params("mp-adrc") is None and s2.feedforward_plant("mp-adrc") is None
    s1 = load_scenario("sim1")
    assert s1.feedforward_plant("pd-1e-4") is s1.plant()  # Sim 1: the nominal model is the run's own
    res = s2.run("pd-1e-4", duration=4e-6)
    assert res.summary()["feedforward_params"] == "gouvea2023-sim1"


def test_with_plant_replaces_the_plant_and_keeps_the_rest(tmp_path):
    (tmp_path / "arm.py").write_text(ARM_FACTORY)
    data = _arm_scenario()
    out = with_plant(data, str(tmp_path / "arm.py") + ":make_plant")
    assert out["plant"]["factory"].endswith("arm.py:make_plant")
    assert Scenario.from_dict(out).n == 2
    assert (
        Scenario.from_dict(with_plant(tomllib.loads((bundled_file("sim1")).read_text()), params="sim2")).params_name
        == "gouvea2023-sim2"
    )
    wing_file = tomllib.loads((bundled_file("sim1")).read_text())
    with pytest.raises(ConfigError, match=r"^\[wind\] kind: the plant 'linear n=2' has no wind input"):
        Scenario.from_dict(with_plant(wing_file, LINEAR))
    wing_file.pop("wind")
    with pytest.raises(ConfigError, match=r"^\[controllers.pd-1e-4\] feedforward_params: a linear plant"):
        Scenario.from_dict(with_plant(wing_file, LINEAR))
    for entry in wing_file["controllers"].values():
        entry.pop("feedforward_params", None)
    with pytest.raises(ConfigError, match=r"^\[scenario\] q0: must have 2 entries"):
        Scenario.from_dict(with_plant(wing_file, LINEAR))


BAD_PLANT = [
    ({"name": "wnig"}, r"^\[plant\] name: unknown plant 'wnig'; valid: .*two-link-arm"),
    ({"name": "wing", "params": "sim3"}, r"^\[plant\] params: .*'sim3'"),
    ({"name": "wing", "variant": "printed"}, r"^\[plant\] variant: "),
    ({"name": "wing", "parms": "sim1"}, r"^\[plant\] parms: unknown key; valid: name, params, variant, options"),
    ({"name": "wing", "B": [[1.0]]}, r"^\[plant\] B: does not apply to a plant given by name"),
    ({"name": 3}, r"^\[plant\] name: must be a non-empty string"),
    ({}, r"^\[plant\]: give exactly one of name"),
    ({"name": "wing", "factory": "a.py:f"}, r"^\[plant\]: give exactly one of name"),
    ({"factory": "arm.py"}, r"^\[plant\] factory: must be 'FILE.py:FUNCTION' or 'MODULE:FUNCTION'"),
    ({"factory": "no_such_module_xyz:f"}, r"^\[plant\] factory: module not found"),
    ({"kind": "nonlinear"}, r"^\[plant\] kind: must be \"linear\""),
    ({"kind": "linear"}, r"^\[plant\] B: required"),
    ({"kind": "linear", "B": [[1.0, 2.0]]}, r"^\[plant\] B: must be a square"),
    ({"kind": "linear", "B": [[1.0, 2.0], [2.0, 4.0]]}, r"^\[plant\] B: must be invertible"),
    ({"kind": "linear", "B": [[1.0]], "A1": [[1.0, 0.0], [0.0, 1.0]]}, r"^\[plant\] A1: must be a square 1 x 1"),
    ({"kind": "linear", "B": [[1.0]], "G": [1.0, 2.0]}, r"^\[plant\] G: must be a list of 1 finite numbers"),
    ({"kind": "linear", "B": [[float("nan")]]}, r"^\[plant\] B: entries must be finite numbers"),
    ({"kind": "linear", "B": [[1.0]], "params": "x"}, r"^\[plant\] params: does not apply"),
]


@pytest.mark.parametrize("table, match", BAD_PLANT)
def test_bad_plant_tables_name_the_key(table, match):
    with pytest.raises(ConfigError, match=match) as exc:
        parse_plant(table).build()
    _one_line(exc.value)


BAD_ARM_SCENARIO = [
    (lambda d: d["scenario"].update(q0=[0.0, 0.0, 0.0]), r"^\[scenario\] q0: must have 2 entries"),
    (lambda d: d["actuator"].update(tau_max=[1.0, 2.0, 3.0]), r"^\[actuator\] tau_max: must have 2 entries"),
    (lambda d: d["actuator"].update(tau_max=[1.0, -2.0]), r"^\[actuator\] tau_max\[1\]: must be finite and > 0"),
    (lambda d: d["actuator"].pop("tau_max"), r"^\[actuator\] tau_max: required"),
    (lambda d: d["noise"].update(std=[1e-5, 1e-5, 1e-5]), r"^\[noise\] std: must have 2 entries"),
    (lambda d: d["reference"].update(amplitude=[0.1]), r"^\[reference\] amplitude: must have 2 entries"),
    (lambda d: d.update(reference={"kind": "flapping"}), r"^\[reference\] kind: unknown 'flapping'; valid: sinusoid"),
    (
        lambda d: d.update(wind={"kind": "constant", "velocity_m_s": [1.0, 0.0, 0.0]}),
        r"^\[wind\] kind: the plant .* has no wind input",
    ),
    (lambda d: d.update(aero={"span_points": 4}), r"^\[aero\]: unknown section; valid: actuator, controllers"),
    (lambda d: d["plant"].update(options={"aero": {}}), r"^\[plant\] options: unknown option\(s\) \['aero'\]"),
    (
        lambda d: d["controllers"]["pd"].update(feedforward_params="nope"),
        r"^\[controllers.pd\] feedforward_params: .*'nope'",
    ),
    (lambda d: d["controllers"]["mp-adrc"].update(beta0=[1.0, 2.0, 3.0]), r"beta0"),
]


@pytest.mark.parametrize("edit, match", BAD_ARM_SCENARIO)
def test_bad_arm_scenarios_name_the_key(edit, match):
    data = _arm_scenario()
    edit(data)
    with pytest.raises(ConfigError, match=match) as exc:
        Scenario.from_dict(data)
    _one_line(exc.value)


# ------------------------------------------------------------------ generated bad values
_BAD_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-5, 5),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=6),
    st.lists(st.floats(allow_nan=True), max_size=3),
    st.lists(st.lists(st.one_of(st.floats(allow_nan=True), st.text(max_size=2)), max_size=3), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
)
_KEYS = st.sampled_from(
    sorted(
        {(kind, key) for kind, keys in PLANT_KEYS.items() for key in keys}
        | {("builtin", "nmae"), ("linear", "b"), ("factory", "param")}
    )
)
_BASE = {
    "builtin": {"name": "two-link-arm"},
    "factory": {"factory": "mpadrc.plants.arm:two_link_arm"},
    "linear": {"kind": "linear", "B": [[2.0, 0.0], [0.0, 3.0]]},
}


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(where=_KEYS, value=_BAD_VALUES)
def test_generated_plant_values_are_rejected_naming_the_key_or_accepted(where, value):
    """Any value in any key of a [plant] table: either a valid plant of the table's n, or a one-line ConfigError
    that names a key of the table (never another exception)."""
    kind, key = where
    table = copy.deepcopy(_BASE[kind])
    table[key] = value
    try:
        plant = parse_plant(table).build()
    except ConfigError as exc:
        msg = _one_line(exc)
        assert msg.startswith("[plant]"), msg
        named = msg.split(":", 1)[0].removeprefix("[plant]").strip()
        assert named == "" or named in table, msg  # the key named is one of the table's
        return
    assert plant.n >= 1


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(key=st.sampled_from(["q0", "qd0"]), value=_BAD_VALUES)
def test_generated_hold_points_name_the_key(key, value):
    data = _arm_scenario()
    data["scenario"][key] = value
    try:
        s = Scenario.from_dict(data)
    except ConfigError as exc:
        assert re.match(rf"\[scenario\] {key}(\[\d+\])*: ", _one_line(exc)), str(exc)  # the key or its entry
        return
    assert len(getattr(s, key)) == 2 and all(np.isfinite(getattr(s, key)))


# --- a user's factory that fails: one line naming their file and line; a failure inside mpadrc stays a bug ----
def test_a_syntax_error_in_a_plant_file_names_the_file_not_importlib(tmp_path):
    (tmp_path / "bad.py").write_text("def make(:\n    pass\n")
    with pytest.raises(ConfigError) as exc:
        parse_plant({"factory": "bad.py:make"}, base_dir=tmp_path).build()
    msg = str(exc.value)
    assert "SyntaxError" in msg and "bad.py, line 1" in msg and "frozen" not in msg and "\n" not in msg


def test_an_exception_in_the_users_factory_is_one_line_with_its_place(tmp_path):
    (tmp_path / "boom.py").write_text("import numpy as np\n\n\ndef make():\n    return np.ones(2) @ np.ones(3)\n")
    with pytest.raises(ConfigError) as exc:
        parse_plant({"factory": "boom.py:make"}, base_dir=tmp_path).build()
    msg = str(exc.value)
    assert msg.startswith("[plant] factory: ") and "raised ValueError" in msg and "(boom.py line 5)" in msg


def test_an_exception_inside_mpadrc_called_by_a_factory_is_not_disguised_as_input(tmp_path, monkeypatch):
    """The factory is fine; mpadrc code it calls fails (simulated here): a bug of ours propagates unchanged."""
    import mpadrc.plants.mechanical as mech

    def broken(*args, **kwargs):
        raise ZeroDivisionError("a bug inside mpadrc")

    monkeypatch.setattr(mech, "_functions_backend", broken)  # called by MechanicalPlant.from_functions
    (tmp_path / "ok.py").write_text(
        "import numpy as np\nfrom mpadrc.plants import MechanicalPlant\n\n\ndef make():\n"
        "    return MechanicalPlant.from_functions(n=1, inertia=lambda q: np.eye(1),\n"
        "        coriolis=lambda q, qd: np.zeros((1, 1)), gravity=lambda q: np.zeros(1), name='x')\n"
    )
    with pytest.raises(ZeroDivisionError, match="a bug inside mpadrc"):
        parse_plant({"factory": "ok.py:make"}, base_dir=tmp_path).build()


def test_a_bundled_name_offered_twice_is_refused_naming_both(tmp_path, monkeypatch):
    """A name in two study folders (a second study package, or a stale copy of the paper's files left in an old
    build's mpadrc/analysis) is never taken silently from the first folder: InputError naming both files."""
    import mpadrc.config as c

    own = tmp_path / "own"
    own.mkdir()
    (own / "sim1.toml").write_text("")
    (own / "only-mine.toml").write_text("")
    paper = bundled_file("sim1").parent
    monkeypatch.setattr(c, "study_dirs", lambda: (c.analysis_dir(), own, paper))
    with pytest.raises(
        InputError, match=r"^bundled name 'sim1' is offered by more than one folder: .*own/sim1\.toml, "
    ):
        c.bundled_file("sim1")
    assert c.bundled_file("only-mine") == own / "only-mine.toml"
    assert c.bundled_file("two-link-arm") == c.analysis_dir() / "two-link-arm.toml"


@pytest.mark.parametrize(
    "factory, is_file",
    [("arm.py:make_plant", True), ("plants/arm:make", True), ("mypkg.plants:make_plant", False)],
)
def test_a_factory_in_a_file_is_told_from_one_in_a_module(factory, is_file):
    """What decides whether a campaign's workers load the factory's file (``given.shipment_for``)."""
    assert parse_plant({"factory": factory}).factory_file is is_file
    assert parse_plant({"name": "two-link-arm"}).factory_file is False
