"""The report's campaign section reads the records' columns by the plant's axis names (``METRIC.AXIS``): each
median and upper quantile of its table is the summary's, for the wing and for the two-link arm."""

from __future__ import annotations

import math

import pytest

from mpadrc.campaign import load_campaign_study, run_campaign
from mpadrc.campaign.summary import QUANTILES
from mpadrc.report.sections import campaign as section
from mpadrc.report.study import load_report_study


class _Cfg:
    def __init__(self, **values) -> None:
        self.values = values

    def get(self, table: str, key: str):
        assert table == "campaign"
        return self.values[key]


@pytest.mark.parametrize(
    ("study", "file", "duration", "axes"),
    [
        ("paper", "campaign-quick.toml", None, ("alpha", "beta", "gamma")),
        ("two-link-arm", "two-link-arm-campaign.toml", 0.01, ("shoulder", "elbow")),
    ],
)
def test_the_table_is_the_summary_by_the_plants_axis_names(study, file, duration, axes):
    st = load_report_study(study)
    cfg = _Cfg(file=file, duration=duration, workers=0, runs=1)
    res = section.compute(st, cfg, None)
    (table,) = res.tables
    shown = (*(f"rms_error.{a}" for a in axes), f"control_noise.{axes[-1]}", "saturation_fraction")
    hi = f"q{round(100 * QUANTILES[-1])}"
    assert table.columns[5:] == tuple(c for m in shown for c in (f"{m} median", f"{m} {hi}"))
    # the same campaign through the library: the table's cells are its summary's quantiles
    cst = load_campaign_study(section.campaign_path(st, cfg))
    if duration is not None:
        import dataclasses

        cst = dataclasses.replace(cst, duration=duration)
    summary = run_campaign(cst, workers=0, runs=1).summary
    assert [row[0] for row in table.rows] == list(summary.groups)
    for row, g in zip(table.rows, summary.groups.values(), strict=True):
        assert row[1:5] == (g.n, g.fraction_stable, g.fraction_sampled_stable, g.fraction_diverged) or (
            math.isnan(g.fraction_stable) and math.isnan(row[2])
        )
        for k, m in enumerate(shown):
            q = g.metrics[m].quantiles
            assert row[5 + 2 * k : 7 + 2 * k] == ((q[len(q) // 2], q[-1]) if q else (None, None))
