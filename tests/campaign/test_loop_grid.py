"""A campaign grid sweeps the loop elements of the scenario (``[grid.TYPE] actuator_bandwidth = [...]``): each
point runs with the scenario's actuator (or sensor) field replaced, and the records carry the point."""

from __future__ import annotations

import copy
import math
import tomllib

import pytest

from mpadrc.campaign import CampaignStudy, run_campaign
from mpadrc.campaign.plan import plan_runs
from mpadrc.campaign.study import LOOP_GRID_KEYS, campaign_schema, grid_keys, scenario_at
from mpadrc.config import analysis_dir
from mpadrc.errors import InputError


def _study(grid: dict, runs: int = 1) -> CampaignStudy:
    d = tomllib.loads((analysis_dir() / "two-link-arm-campaign.toml").read_text())
    d["campaign"].update(runs=runs, duration=5.0e-3, controllers=["mp-adrc"])
    d["grid"] = {"mp-adrc": grid}
    return CampaignStudy.from_dict(copy.deepcopy(d), base_dir=analysis_dir())


def test_a_grid_over_the_drive_bandwidth_runs_each_point_with_its_actuator():
    study = _study({"actuator_bandwidth": [50.0, 5000.0]})
    specs = plan_runs(study)
    assert [s.gains for s in specs] == [(("actuator_bandwidth", 50.0),), (("actuator_bandwidth", 5000.0),)]
    assert scenario_at(study.scenario, specs[0].gains).actuator.bandwidth == 50.0
    assert study.scenario.actuator.bandwidth is None  # the study's own scenario is unchanged
    res = run_campaign(study, workers=0)
    recs = res.records
    assert all(r.status in ("ok", "ill-conditioned") for r in recs), [r.note for r in recs]
    # no linear verdict for a loop the linear analysis does not model (a new user read 'stable 100 %' for a lag
    # that destabilises the loop): None, said in the note, and the summary's fraction is over runs with a verdict
    assert all("no linear verdict" in r.note for r in recs)
    assert all(r.linear_stable is None and r.sampled_stable is None for r in recs)
    assert all(
        math.isnan(g.fraction_stable) and math.isnan(g.fraction_sampled_stable) for g in res.summary.groups.values()
    )
    assert recs[0].metrics.rms_error != recs[1].metrics.rms_error  # the two bandwidths gave two runs
    row = recs[0].row(res.grid_keys)
    assert row["gain.actuator_bandwidth"] == 50.0


def test_loop_grid_keys_are_in_every_grid_table_and_checked():
    for table in ("mp-adrc", "ladrc", "pd"):
        assert set(LOOP_GRID_KEYS) <= set(grid_keys(table))
    assert "actuator_delay" in campaign_schema().sections["grid"].tables["pd"].fields
    with pytest.raises(InputError, match="actuator_delay"):
        _study({"actuator_delay": [-1]})
    with pytest.raises(InputError, match="bits"):
        _study({"actuator_bits": [0]})
