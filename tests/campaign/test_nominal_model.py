"""Campaigns on any plant: the PD's computed torque keeps the scenario's (nominal) model on sampled wings, records
carry the plant's axis names, and a plant without a Table 1-type box samples only the seeds."""

from __future__ import annotations

import copy
import dataclasses
import tomllib

import numpy as np
import pytest

from mpadrc.campaign import CampaignStudy, load_campaign_study
from mpadrc.campaign.execute import context_for, run_one, sampled_plant
from mpadrc.campaign.plan import plan_runs
from mpadrc.config import analysis_dir, bundled_file
from mpadrc.errors import ConfigError


def _quick() -> dict:
    return tomllib.loads((bundled_file("campaign-quick")).read_text())


def test_pd_on_a_sampled_wing_uses_the_nominal_model():
    d = _quick()
    d["campaign"].update(runs=1, duration=4.0e-5)
    study = CampaignStudy.from_dict(d, base_dir=bundled_file("campaign-quick").parent)
    spec = next(s for s in plan_runs(study) if s.controller == "pd-1e-4")
    assert [k for k, _ in spec.parameters] == ["span_m", "chord_m", "wing_mass_kg"]
    rec = run_one(context_for(study), spec)
    assert rec.status in ("ok", "ill-conditioned"), rec.note
    scen = study.scenario
    wing = sampled_plant(scen.plant(study.params_set), spec)
    assert wing.params.span_m == dict(spec.parameters)["span_m"] and wing.params != scen.plant().params
    changes = {}
    if spec.wind_seed is not None:
        changes["wind"] = dataclasses.replace(scen.wind, seed=spec.wind_seed)
    if spec.noise_seed is not None:
        changes["noise"] = dataclasses.replace(scen.noise, seed=spec.noise_seed)
    run_scen = dataclasses.replace(scen, **changes)
    nominal = run_scen.run("pd-1e-4", plant=wing, Ts=study.Ts, duration=study.duration)
    assert nominal.meta["feedforward_params"] == "gouvea2023-sim1"
    np.testing.assert_array_equal(rec.metrics.rms_error, nominal.metrics.rms_error)  # the campaign ran exactly this
    from mpadrc.sim.engine import simulate

    exact = simulate(
        wing,
        run_scen.controller("pd-1e-4"),
        run_scen.reference,
        wind=run_scen.wind,
        noise=run_scen.noise,
        Ts=study.Ts,
        duration=study.duration,
        actuator=run_scen.actuator,
        q0=run_scen.q0,
        qd0=run_scen.qd0,
        feedforward_plant=wing,
    )
    assert not np.array_equal(exact.tau, nominal.tau)  # the model matters: the sampled wing's is not used


def test_arm_campaign_samples_seeds_only_and_names_its_axes():
    study = load_campaign_study("two-link-arm-campaign")
    assert study.vary == () and set(study.nominal_parameters()) >= {"m1", "l1"}
    specs = plan_runs(study.with_runs(2))
    assert all(s.parameters == () for s in specs)  # distribution = "nominal": only the seeds vary
    assert len({s.noise_seed for s in specs}) == 2  # one fresh seed per sample
    d = tomllib.loads((analysis_dir() / "two-link-arm-campaign.toml").read_text())
    bad = copy.deepcopy(d)
    bad["parameters"] = {"distribution": "box", "percent": 10.0}
    with pytest.raises(
        ConfigError,
        match=r"^\[parameters\] vary: name the parameters of the plant 'two-link-arm kelly2005-pelican' to vary",
    ):
        CampaignStudy.from_dict(bad, base_dir=analysis_dir())
    bad = copy.deepcopy(d)
    bad["grid"]["mp-adrc"] = {"beta0": [[1.0, 2.0, 3.0]]}
    with pytest.raises(ConfigError, match=r"^\[grid.mp-adrc\] beta0\[0\]: a beta0 list must have 2 entries"):
        CampaignStudy.from_dict(bad, base_dir=analysis_dir())
    d["campaign"].update(runs=1, duration=2.0e-3)
    short = CampaignStudy.from_dict(d, base_dir=analysis_dir())
    rec = run_one(context_for(short), plan_runs(short)[0])
    assert rec.axes == ("shoulder", "elbow") and len(rec.metrics.rms_error) == 2
    assert set(rec.row()) >= {"rms_error.shoulder", "rms_error.elbow"}
    assert rec.metric("rms_error.elbow") == rec.metrics.rms_error[1]
