"""``[parameters] vary`` names any numeric parameter of the plant: the two-link arm's masses and lengths are drawn
per sample, reproducibly from the seed, recorded in the records and the summary; the wing's draws are unchanged."""

from __future__ import annotations

import copy
import tomllib

import pytest

from mpadrc.campaign import CampaignStudy, load_campaign_study
from mpadrc.campaign.execute import context_for, run_one, sampled_plant
from mpadrc.campaign.plan import draw_sample, plan_runs, plant_parameters
from mpadrc.campaign.records import RunRecord, columns, parameters_of
from mpadrc.campaign.summary import summarize
from mpadrc.config import analysis_dir, bundled_file
from mpadrc.errors import ConfigError


def _arm(vary=("m1", "l1"), runs=4, **prm) -> CampaignStudy:
    d = tomllib.loads((analysis_dir() / "two-link-arm-campaign.toml").read_text())
    d["parameters"] = {"distribution": "box", "percent": 10.0, "vary": list(vary)} | prm
    d["campaign"].update(runs=runs, duration=2.0e-3)
    return CampaignStudy.from_dict(copy.deepcopy(d), base_dir=analysis_dir())


def test_arm_samples_draw_different_plants_reproducibly():
    study = _arm()
    assert study.vary == ("l1", "m1")  # the plant's order (param_names)
    nominal = study.scenario.plant(study.params_set)
    base = nominal.params
    draws = [draw_sample(study, i) for i in range(study.runs)]
    values = [dict(s.parameters) for s in draws]
    assert all(set(v) == {"l1", "m1"} for v in values)
    assert len({(v["l1"], v["m1"]) for v in values}) == study.runs  # a different arm per sample
    for v in values:  # inside the +/- 10 % box, and different from the nominal
        for k in ("l1", "m1"):
            assert abs(v[k] / base[k] - 1.0) <= 0.1 and v[k] != base[k]
    # reproducible: the same study loaded again, and the same sample of a longer campaign
    assert [draw_sample(_arm(runs=9), i) for i in range(study.runs)] == draws
    # the slot of a parameter does not depend on which others are varied; the seeds stay those of a nominal study
    more = _arm(vary=("m1", "l1", "m2"))
    assert [dict(draw_sample(more, i).parameters)["m1"] for i in range(study.runs)] == [v["m1"] for v in values]
    nominal_study = load_campaign_study("two-link-arm-campaign")
    assert [draw_sample(nominal_study, i).noise_seed for i in range(4)] == [s.noise_seed for s in draws]
    # the sampled plant carries the drawn values (and only those change)
    spec = plan_runs(study)[0]
    plant = sampled_plant(nominal, spec)
    assert plant.params == base | dict(spec.parameters)
    assert plant.kernel().accel is nominal.kernel().accel  # the same compiled kernel, other prm


def test_arm_parameters_in_records_tables_and_summary():
    study = _arm(runs=2)
    specs = [s for s in plan_runs(study) if s.controller == "mp-adrc" and s.gains == (("beta0_scale", 1.0),)]
    ctx = context_for(study)
    recs = [run_one(ctx, s) for s in specs]
    assert all(r.status in ("ok", "ill-conditioned") for r in recs), [r.note for r in recs]
    assert [r.parameters for r in recs] == [s.parameters for s in specs]
    assert recs[0].metrics.rms_error != recs[1].metrics.rms_error  # two different arms
    row = recs[0].row()
    assert row["param.l1"] == recs[0].params["l1"] == dict(specs[0].parameters)["l1"]
    assert parameters_of(recs) == ("l1", "m1")
    cols = columns(axes=recs[0].axes, parameters=parameters_of(recs))
    assert cols[cols.index("configuration") + 1 :][:2] == ("param.l1", "param.m1")  # no grid keys given
    assert tuple(row) == cols
    assert RunRecord.from_dict(recs[0].as_dict()) == recs[0]
    summ = summarize(recs).as_dict()["parameters"]
    m1 = [dict(r.parameters)["m1"] for r in recs]
    assert summ["m1"] == {"min": min(m1), "mean": pytest.approx(sum(m1) / 2), "max": max(m1), "n_samples": 2}


def test_unknown_or_missing_names_list_the_valid_ones():
    with pytest.raises(
        ConfigError,
        match=r"^\[parameters\] vary\[1\]: unknown parameter 'mass'; valid: I1, I2, g, "
        r"l1, lc1, lc2, m1, m2$",
    ):
        _arm(vary=("m1", "mass"))
    with pytest.raises(ConfigError, match=r"^\[parameters\] vary: entries must be distinct"):
        _arm(vary=("m1", "m1"))
    d = tomllib.loads((analysis_dir() / "two-link-arm-campaign.toml").read_text())
    d["parameters"] = {"distribution": "box", "percent": 10.0}  # no default: the names are the plant's
    with pytest.raises(
        ConfigError,
        match=r"^\[parameters\] vary: name the parameters of the plant 'two-link-arm kelly2005-pelican' "
        r"to vary, of: I1, I2, g",
    ):
        CampaignStudy.from_dict(d, base_dir=analysis_dir())


def test_the_wing_draws_what_it_drew_before():
    """Sample 0 of the bundled quick study, pinned from the draws before ``vary`` took other parameters."""
    study = load_campaign_study("quick")
    assert study.vary == ("span_m", "chord_m", "wing_mass_kg")  # the file's "span", ... read by their stems
    s = draw_sample(study, 0)
    assert s.parameters == (
        ("span_m", 0.29562054262585935),
        ("chord_m", 0.10198930298494345),
        ("wing_mass_kg", 0.027900604123515832),
    )
    assert (s.wind_seed, s.noise_seed) == (1919706881, 189606501)
    wing = study.scenario.plant(study.params_set)
    assert list(plant_parameters(wing)) == ["span_m", "chord_m", "wing_mass_kg", "ornithopter_mass_kg", "gravity_m_s2"]
    d = tomllib.loads((bundled_file("campaign-quick")).read_text())
    d["parameters"]["vary"] = ["wing_mass_kg", "span_m", "chord"]  # full names and stems name the same
    same = CampaignStudy.from_dict(d, base_dir=bundled_file("campaign-quick").parent)
    assert same.vary == study.vary and same.fingerprint() == study.fingerprint()
    d["parameters"]["vary"] = ["span", "gravity_m_s2"]
    g = CampaignStudy.from_dict(d, base_dir=bundled_file("campaign-quick").parent)
    s2 = draw_sample(g, 0)
    # span keeps its draw (its slot), chord is not varied (not recorded), gravity draws from its own slot
    assert s2.parameters[0] == s.parameters[0] and [k for k, _ in s2.parameters] == ["span_m", "gravity_m_s2"]
    name, value = s2.parameters[1]
    assert value != wing.params.gravity_m_s2
    assert sampled_plant(wing, plan_runs(g)[0]).params.gravity_m_s2 == value


def test_a_stem_names_a_parameter_only_when_no_other_shares_it():
    """``mass`` reads as ``mass_kg`` while it is the only ``mass_*``; beside ``mass_g`` it is ambiguous (refused,
    listing the full names), and a parameter named like a stem is never taken for another."""
    from types import SimpleNamespace

    from mpadrc.campaign.plan import resolve_vary
    from mpadrc.errors import InputError

    one = SimpleNamespace(params={"mass_kg": 1.0, "arm_length_m": 0.3, "g": 9.8})
    assert resolve_vary(["arm_length", "mass"], one) == ("mass_kg", "arm_length_m")  # slot order
    two = SimpleNamespace(params={"mass_kg": 1.0, "mass_g": 1000.0})
    with pytest.raises(
        InputError, match=r"^\[parameters\] vary\[0\]: unknown parameter 'mass'; valid: mass_kg, mass_g$"
    ):
        resolve_vary(["mass"], two)
    own = SimpleNamespace(params={"mass": 1.0, "mass_kg": 2.0})
    assert resolve_vary(["mass"], own) == ("mass",)
    with pytest.raises(InputError, match="distinct"):
        resolve_vary(["mass_kg", "mass"], one)
