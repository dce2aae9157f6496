"""Robustness campaigns: many runs over uncertain plants, seeds and gain grids, locally or on Dask.

A study file (:mod:`~mpadrc.campaign.study`), or :meth:`CampaignStudy.create` in Python (with a plant
object: :mod:`~mpadrc.campaign.given`), names a scenario, controllers,
a distribution of the plant's parameters around a parameter set,
wind and noise seeds per run and grids over the gains.  Each run
(:func:`~mpadrc.campaign.execute.run_one`) yields its metrics and the exact
linear verdict at the scenario's hold point; :func:`run_campaign` runs them
on a local process pool or a Dask cluster, journals each as it finishes
(resumable), and writes ``results.csv`` (+ Parquet) and ``summary.json``.
Figures: :mod:`mpadrc.plotting.campaign`.  See docs/campaigns.md.

Examples
--------
>>> from mpadrc.campaign import run_campaign
>>> res = run_campaign("quick", workers=0, runs=1)
>>> sorted(res.summary.groups) == sorted({r.configuration for r in res.records})
True
"""

from mpadrc.campaign.backends import (
    Backend,
    DaskBackend,
    InlineBackend,
    LocalBackend,
    WorkerLost,
    default_workers,
)
from mpadrc.campaign.execute import RunContext, context_for, run_one
from mpadrc.campaign.plan import RunSpec, Sample, draw_sample, plan_runs
from mpadrc.campaign.records import STATUSES, RunRecord, metric_columns
from mpadrc.campaign.runner import CampaignResult, load_campaign, run_campaign
from mpadrc.campaign.store import read_journal
from mpadrc.campaign.study import CampaignStudy, grid_keys, load_campaign_study, study_path
from mpadrc.campaign.summary import QUANTILES, CampaignSummary, GroupSummary, MetricSummary, summarize

__all__ = [
    "Backend",
    "CampaignResult",
    "CampaignSummary",
    "DaskBackend",
    "GroupSummary",
    "InlineBackend",
    "LocalBackend",
    "MetricSummary",
    "QUANTILES",
    "RunContext",
    "RunRecord",
    "RunSpec",
    "STATUSES",
    "Sample",
    "CampaignStudy",
    "WorkerLost",
    "context_for",
    "default_workers",
    "draw_sample",
    "load_campaign",
    "grid_keys",
    "load_campaign_study",
    "metric_columns",
    "plan_runs",
    "read_journal",
    "run_campaign",
    "run_one",
    "study_path",
    "summarize",
]
