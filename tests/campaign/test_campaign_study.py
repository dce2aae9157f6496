"""Campaign study files: the bundled ones load; every kind of bad value is rejected naming its key, before any run."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _campaign_helpers import ANALYSIS, quick_dict
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mpadrc.campaign import CampaignStudy, load_campaign_study
from mpadrc.campaign.plan import draw_sample, plan_runs
from mpadrc.config import bundled_file


def _reject(d, *needles):
    with pytest.raises(ValueError) as exc:
        CampaignStudy.from_dict(d, base_dir=ANALYSIS)
    msg = str(exc.value)
    for n in needles:
        assert n in msg, msg
    assert "\n" not in msg
    return msg


def test_bundled_studies_load():
    q = load_campaign_study("quick")
    assert q.controllers == ("mp-adrc-workbench", "pd-1e-4")
    assert q.total_runs == 3 * 3
    s = load_campaign_study(bundled_file("campaign-sim1"))
    assert s.percent == 10.0 and s.distribution == "box" and 200 <= s.total_runs <= 500
    assert s.duration < s.scenario.duration  # short runs


def _set(d, section, key, value):
    d.setdefault(section, {})[key] = value
    return d


BAD = [
    # (section, key, value, words the message must contain)
    ("campaign", "runs", 0, ["[campaign] runs", "in [1, 1000000]"]),
    ("campaign", "runs", -3, ["[campaign] runs"]),
    ("campaign", "runs", 2.5, ["[campaign] runs", "integer"]),
    ("campaign", "runs", True, ["[campaign] runs", "integer"]),
    ("campaign", "seed", -1, ["[campaign] seed"]),
    ("campaign", "seed", "7", ["[campaign] seed", "integer"]),
    ("campaign", "duration", math.nan, ["[campaign] duration", "finite"]),
    ("campaign", "duration", math.inf, ["[campaign] duration", "finite"]),
    ("campaign", "duration", 0.0, ["[campaign] duration", "> 0"]),
    ("campaign", "Ts", -1e-6, ["[campaign] Ts", "> 0"]),
    ("campaign", "Ts", 1.0, ["[campaign] Ts", "shorter than duration"]),
    ("campaign", "Ts", "1e-6", ["[campaign] Ts", "number"]),
    ("campaign", "scenario", "sim3", ["[campaign] scenario", "not found"]),
    ("campaign", "scenario", 1, ["[campaign] scenario", "string"]),
    ("campaign", "controllers", [], ["[campaign] controllers", "non-empty"]),
    ("campaign", "controllers", "pd", ["[campaign] controllers"]),
    ("campaign", "controllers", ["nope"], ["[campaign] controllers[0]", "nope"]),
    ("campaign", "controllers", ["pd-1e-4", "pd-1e-4"], ["[campaign] controllers[1]", "twice"]),
    ("campaign", "controllers", ["pd-1e-4", 3], ["[campaign] controllers[1]", "string"]),
    ("campaign", "name", "a/b", ["[campaign] name"]),
    ("campaign", "colour", "red", ["[campaign] colour", "unknown key"]),
    ("parameters", "percent", 0.0, ["[parameters] percent", "in (0, 100)"]),
    ("parameters", "percent", 100.0, ["[parameters] percent", "in (0, 100)"]),
    ("parameters", "percent", math.nan, ["[parameters] percent", "finite"]),
    ("parameters", "std_percent", 5.0, ["[parameters] std_percent", "normal"]),
    ("parameters", "distribution", "cauchy", ["[parameters] distribution", "cauchy"]),
    ("parameters", "set", "sim9", ["[parameters] set", "sim9"]),
    ("parameters", "vary", ["span", "colour"], ["[parameters] vary[1]", "colour"]),
    ("parameters", "vary", [], ["[parameters] vary", "non-empty"]),
    ("parameters", "vary", ["span", "span"], ["[parameters] vary", "distinct"]),
    ("parameters", "percnt", 10.0, ["[parameters] percnt", "unknown key"]),
    ("seeds", "wind", "sometimes", ["[seeds] wind", "sometimes"]),
    ("seeds", "noise", 1, ["[seeds] noise", "string"]),
    ("seeds", "turbulence", "per-run", ["[seeds] turbulence", "unknown key"]),
]


@pytest.mark.parametrize(("section", "key", "value", "needles"), BAD, ids=[f"{s}.{k}={v!r}" for s, k, v, _ in BAD])
def test_bad_values_name_the_key(section, key, value, needles):
    _reject(_set(quick_dict(), section, key, value), *needles)


@pytest.mark.parametrize(
    ("grid", "needles"),
    [
        ({"beta0_scale": [0.5, math.nan]}, ["[grid.mp-adrc] beta0_scale[1]", "finite"]),
        ({"beta0_scale": [0.5, -1.0]}, ["[grid.mp-adrc] beta0_scale[1]", "> 0"]),
        ({"beta0_scale": []}, ["[grid.mp-adrc] beta0_scale", "non-empty"]),
        ({"beta0_scale": 0.5}, ["[grid.mp-adrc] beta0_scale", "list"]),
        ({"beta0_scale": [1.0, 1.0]}, ["[grid.mp-adrc] beta0_scale", "distinct"]),
        ({"beta0": [[1.0, 2.0]]}, ["[grid.mp-adrc] beta0[0]", "3 entries"]),
        ({"beta0": [[1.0, 2.0, math.inf]]}, ["[grid.mp-adrc] beta0[0][2]", "finite"]),
        ({"beta0": [1.0], "beta0_scale": [1.0]}, ["[grid.mp-adrc] beta0_scale", "not both"]),
        ({"tau_d": [1e-3]}, ["[grid.mp-adrc] tau_d", "unknown key"]),
        ({"p": ["80"]}, ["[grid.mp-adrc] p[0]", "number"]),
    ],
)
def test_bad_grids_name_the_key(grid, needles):
    d = quick_dict()
    d["grid"]["mp-adrc"] = grid
    _reject(d, *needles)


def test_grid_for_a_type_not_in_the_campaign_and_unknown_type():
    d = quick_dict()
    d["grid"]["ladrc"] = {"omega0": [1e4]}
    _reject(d, "[grid.ladrc]", "no controller of type ladrc")
    d = quick_dict()
    d["grid"]["lqr"] = {"q": [1.0]}
    _reject(d, "[grid.lqr]", "unknown controller type")


def test_unknown_and_missing_sections():
    d = quick_dict()
    d["extras"] = {}
    _reject(d, "[extras]", "unknown section")
    d = quick_dict()
    del d["campaign"]
    _reject(d, "[campaign]", "required section")
    d = quick_dict()
    del d["campaign"]["controllers"]
    _reject(d, "[campaign] controllers", "required")
    d = quick_dict()
    d["parameters"] = 3
    _reject(d, "[parameters]", "table")


def test_per_run_seeds_need_a_seeded_profile(tmp_path):
    src = bundled_file("sim1").read_text()
    start, end = src.index("[noise]"), src.index("[controllers.mp-adrc]")
    (tmp_path / "quiet.toml").write_text(src[:start] + src[end:])
    d = quick_dict()
    d["campaign"]["scenario"] = str(tmp_path / "quiet.toml")
    d["seeds"] = {"noise": "per-run"}
    _reject(d, "[seeds] noise", "no measurement noise")


def test_files_missing_not_toml_and_bad_scenario(tmp_path):
    with pytest.raises(ValueError, match="study file not found"):
        load_campaign_study(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[campaign\nruns = 1")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_campaign_study(bad)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(ValueError):
        load_campaign_study(binary)
    scen = tmp_path / "scen.toml"
    scen.write_text("[scenario]\nduration = -1\n")
    d = quick_dict()
    d["campaign"]["scenario"] = str(scen)
    _reject(d, "[campaign] scenario", "duration")


def test_gains_that_cannot_build_a_controller_fail_at_load():
    d = quick_dict()
    d["grid"]["mp-adrc"] = {"beta0": [[1.0, 2.0, 3.0]], "p": [1e-19]}
    CampaignStudy.from_dict(d, base_dir=ANALYSIS)  # tiny but inside the magnitude window: fine
    d["grid"]["mp-adrc"] = {"beta0": [[1.0, 2.0, 3.0]], "p": [1e-300]}
    _reject(d, "[grid.mp-adrc] p[0]")  # below it: refused, naming the key
    d["grid"]["mp-adrc"] = {"beta0": [[1.0, 2.0, 3.0]], "p": [1e-19]}
    d["campaign"]["controllers"] = ["ladrc"]
    d["grid"] = {"ladrc": {"omega_c": [60.0], "omega0": [3e4]}}
    CampaignStudy.from_dict(d, base_dir=ANALYSIS)


def test_seeds_per_sample_do_not_depend_on_the_number_of_samples():
    d = quick_dict()
    s3 = CampaignStudy.from_dict(d, base_dir=ANALYSIS)
    s9 = s3.with_runs(9)
    assert plan_runs(s9)[: s3.total_runs] == plan_runs(s3)
    assert s3.fingerprint() == s9.fingerprint()
    d["campaign"]["seed"] = 8
    assert CampaignStudy.from_dict(d, base_dir=ANALYSIS).fingerprint() != s3.fingerprint()
    # the i-th sample is SeedSequence(seed).spawn(...)[i]
    child = np.random.SeedSequence(s3.seed).spawn(3)[2]
    rng = np.random.default_rng(child)
    u = rng.uniform(-1.0, 1.0, 3)
    smp = draw_sample(s3, 2)
    assert smp.parameters[0][0] == "span_m"
    assert smp.parameters[0][1] == pytest.approx(0.279 * (1 + 0.1 * u[0]), rel=1e-15)


def test_box_and_normal_draws_stay_in_their_bounds():
    d = quick_dict()
    d["campaign"]["runs"] = 200
    s = CampaignStudy.from_dict(d, base_dir=ANALYSIS)
    spans = np.array([dict(draw_sample(s, i).parameters)["span_m"] for i in range(200)])
    assert np.all(np.abs(spans / 0.279 - 1) <= 0.1 + 1e-15)
    d["parameters"] = {"distribution": "normal", "std_percent": 5.0, "vary": ["wing_mass"]}
    s = CampaignStudy.from_dict(d, base_dir=ANALYSIS)
    masses = np.array([dict(draw_sample(s, i).parameters)["wing_mass_kg"] for i in range(200)])
    assert np.all(np.abs(masses / 0.0274 - 1) <= 0.15 + 1e-12)
    assert 0.03 < np.std(masses / 0.0274) < 0.07
    assert all([k for k, _ in draw_sample(s, i).parameters] == ["wing_mass_kg"] for i in range(5))  # not varied


_VALUES = st.one_of(
    st.just(math.nan),
    st.just(math.inf),
    st.just(-math.inf),
    st.just(0),
    st.just(-1),
    st.just(-0.5),
    st.just("x"),
    st.just(""),
    st.just([]),
    st.just([math.nan]),
    st.just(True),
    st.just({"a": 1}),
    st.just(10**30),
)
_KEYS = st.sampled_from(
    [
        ("campaign", "runs"),
        ("campaign", "seed"),
        ("campaign", "duration"),
        ("campaign", "Ts"),
        ("campaign", "scenario"),
        ("campaign", "controllers"),
        ("parameters", "percent"),
        ("parameters", "distribution"),
        ("parameters", "set"),
        ("parameters", "vary"),
        ("seeds", "wind"),
        ("seeds", "noise"),
        ("grid", "mp-adrc"),
    ]
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(where=_KEYS, value=_VALUES)
def test_generated_bad_values_are_rejected_naming_the_key(where, value):
    section, key = where
    d = quick_dict()
    d[section][key] = value
    if section == "campaign" and key == "seed" and value == 0:
        return  # 0 is a valid seed
    if (
        section == "campaign"
        and key == "runs"
        and isinstance(value, int)
        and not isinstance(value, bool)
        and 1 <= value
    ):
        value = 10**30  # too many
    msg = _reject(d)
    head = f"[{section}.{key}]" if section == "grid" else f"[{section}] {key}"
    assert head in msg or f"[{section}] {key}[" in msg or f"[{section}.{key}]" in msg, msg


# --- the metrics window of a campaign (issue 23 item 6: a shortened window is said, or chosen) -----------------
def test_a_campaign_shorter_than_the_transient_says_where_its_metrics_start():
    from _campaign_helpers import study

    s = study()  # 2 ms runs of sim1, whose transient_s is 0.1 s
    start, note = s.metrics_window
    assert s.scenario.transient_s == 0.1 and s.duration == 0.002
    assert start == pytest.approx(0.002 / 5, rel=0, abs=0)
    assert "0.002 s" in note and "transient_s = 0.1 s" in note and "[campaign] transient_s" in note
    longer = study(duration=0.2)  # longer than the transient: the scenario's own window, nothing to say
    assert longer.metrics_window == (0.1, "")


def test_campaign_transient_s_chooses_the_window_and_enters_the_fingerprint():
    from _campaign_helpers import study

    default, chosen = study(), study(transient_s=0.001)
    assert chosen.metrics_window == (0.001, "")
    assert chosen.fingerprint() != default.fingerprint()
    assert "transient_s" not in default.as_dict()  # studies without the key keep the fingerprint they had
    _reject(_set(quick_dict(), "campaign", "transient_s", 0.002), "[campaign] transient_s", "shorter than duration")
    _reject(_set(quick_dict(), "campaign", "transient_s", -1.0), "[campaign] transient_s")


def test_the_chosen_window_is_the_one_the_runs_use():
    """A campaign run's RMS is that of the same run (its sampled plant, its seeds) measured from the chosen start,
    and differs from the one measured from the default duration/5."""
    from _campaign_helpers import study

    from mpadrc.campaign.execute import _overrides, context_for, run_one, sampled_plant
    from mpadrc.campaign.plan import plan_runs

    s = study(transient_s=0.001)
    spec = plan_runs(s)[0]
    ctx = context_for(s)
    assert ctx.transient_s == 0.001
    rec = run_one(ctx, spec)
    default = run_one(context_for(study()), spec)
    scen = s.scenario
    if spec.wind_seed is not None:
        from dataclasses import replace

        scen = replace(
            scen, wind=replace(scen.wind, seed=spec.wind_seed), noise=replace(scen.noise, seed=spec.noise_seed)
        )
    plant = sampled_plant(scen.plant(s.params_set), spec)
    res = scen.run(
        spec.controller, plant=plant, Ts=s.Ts, duration=s.duration, transient_s=0.001, **_overrides(scen, spec)
    )
    assert res.metrics.transient_s == 0.001
    assert rec.metrics.rms_error == tuple(float(x) for x in res.metrics.rms_error)
    assert rec.metrics.transient_s == 0.001
    assert rec.metrics.rms_error != default.metrics.rms_error
