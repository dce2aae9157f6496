"""Robustness campaigns: many runs over uncertain plants, seeds and gain grids, locally or on Dask.

A study file (:mod:`~mpadrc.campaign.study`), or :meth:`CampaignStudy.create` in Python (with a plant
object: :mod:`~mpadrc.campaign.given`), names a scenario, controllers,
a distribution of the plant's parameters around a parameter set,
wind and noise seeds per run and grids over the gains.  Each run
(:func:`~mpadrc.campaign.execute.run_one`) yields its metrics and the exact
linear verdict at the scenario's hold point; :func:`run_campaign` runs them
on a local process pool or a Dask cluster, journals each as it finishes
(resumable), and writes ``results.csv`` (+ Parquet) and ``summary.json``.
The result (:class:`CampaignResult`) holds a :class:`RunRecord` per run and the :class:`CampaignSummary`
(its groups and metrics: :mod:`mpadrc.campaign.summary`); :func:`load_campaign` reads a finished campaign's
folder back.  :class:`LocalBackend`, :class:`InlineBackend` and :class:`DaskBackend` are the
:class:`Backend` choices (a lost Dask worker: :class:`WorkerLost`).  Planning, one run and the journal are the
submodules' (:mod:`~mpadrc.campaign.plan`, :mod:`~mpadrc.campaign.execute`, :mod:`~mpadrc.campaign.store`).
Figures: :mod:`mpadrc.plotting.campaign`.  See docs/campaigns.md.

Examples
--------
>>> from mpadrc.campaign import run_campaign
>>> res = run_campaign("quick", workers=0, runs=1)
>>> sorted(res.summary.groups) == sorted({r.configuration for r in res.records})
True
"""

from mpadrc.campaign.backends import Backend, DaskBackend, InlineBackend, LocalBackend, WorkerLost
from mpadrc.campaign.records import RunRecord
from mpadrc.campaign.runner import CampaignResult, load_campaign, run_campaign
from mpadrc.campaign.study import CampaignStudy, load_campaign_study
from mpadrc.campaign.summary import CampaignSummary

__all__ = [
    "Backend",
    "CampaignResult",
    "CampaignStudy",
    "CampaignSummary",
    "DaskBackend",
    "InlineBackend",
    "LocalBackend",
    "RunRecord",
    "WorkerLost",
    "load_campaign",
    "load_campaign_study",
    "run_campaign",
]
