"""The campaign summary: per configuration, the fraction stable and quantiles of every metric.

Quantiles are ``numpy.quantile`` (default linear interpolation) at
:data:`QUANTILES` over the runs of a configuration that ran to the end
(status ``ok`` or ``ill-conditioned``) and whose value is finite; the counts
used and left out are stated beside them (``n_finite``, ``n_excluded``), so
a quantile is never silently taken over fewer runs than it seems.  With no
finite value the quantiles are ``None`` (``null`` in JSON).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mpadrc.campaign.records import RunRecord, axes_of, metric_columns

__all__ = ["QUANTILES", "MetricSummary", "GroupSummary", "CampaignSummary", "summarize"]

QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
_COMPLETED = ("ok", "ill-conditioned")


@dataclass(frozen=True)
class MetricSummary:
    """Quantiles of one metric over one configuration (``None`` without finite values)."""

    quantiles: tuple[float, ...] | None
    mean: float | None
    n_finite: int
    n_excluded: int

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready dict: the quantiles as ``q05``..., the mean and the counts."""
        q = dict.fromkeys((f"q{int(round(p * 100)):02d}" for p in QUANTILES), None)
        if self.quantiles is not None:
            q = {f"q{int(round(p * 100)):02d}": v for p, v in zip(QUANTILES, self.quantiles, strict=True)}
        return {**q, "mean": self.mean, "n_finite": self.n_finite, "n_excluded": self.n_excluded}


@dataclass(frozen=True)
class GroupSummary:
    """One configuration (controller entry and grid point) over its Monte Carlo samples.

    Attributes
    ----------
    configuration, controller, controller_type : str
    gains : tuple of (str, value)
    n : int
        Runs finished.
    n_stable, n_linear_undecided : int
        Exact linear verdict stable; verdict not formed or not decided by its error bound.
    n_diverged, n_ill_conditioned, n_error : int
        By status.
    fraction_stable : float
        Over the runs with a linear verdict (a run whose loop has actuator or sensor elements the linear analysis
        does not model has none); NaN when no run has one.
    fraction_diverged : float
        Over ``n``.
    fraction_sampled_stable : float
        Sampled linear loop at the campaign's Ts stable, over the runs with a sampled verdict (NaN: none).
    metrics : mapping of str to MetricSummary
        Per :func:`~mpadrc.campaign.records.metric_columns` column (``METRIC.AXIS`` by the plant's axis names,
        and ``saturation_fraction``).
    first_divergence_time : float or None
        Earliest divergence among the runs, s.
    """

    configuration: str
    controller: str
    controller_type: str
    gains: tuple[tuple[str, Any], ...]
    n: int
    n_stable: int
    n_linear_undecided: int
    n_diverged: int
    n_ill_conditioned: int
    n_error: int
    fraction_stable: float
    fraction_diverged: float
    fraction_sampled_stable: float
    metrics: Mapping[str, MetricSummary]
    first_divergence_time: float | None

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (one entry of ``summary.json``'s ``groups``)."""
        return {
            "controller": self.controller,
            "controller_type": self.controller_type,
            "gains": {k: list(v) if isinstance(v, tuple) else v for k, v in self.gains},
            "n": self.n,
            "n_stable": self.n_stable,
            "n_linear_undecided": self.n_linear_undecided,
            "n_diverged": self.n_diverged,
            "n_ill_conditioned": self.n_ill_conditioned,
            "n_error": self.n_error,
            "fraction_stable": self.fraction_stable,
            "fraction_diverged": self.fraction_diverged,
            "fraction_sampled_stable": self.fraction_sampled_stable,
            "first_divergence_time": self.first_divergence_time,
            "metrics": {k: m.as_dict() for k, m in self.metrics.items()},
        }


@dataclass(frozen=True)
class CampaignSummary:
    """Every configuration's :class:`GroupSummary`, in campaign order.

    ``parameters``: for each varied plant parameter the records carry (:attr:`RunRecord.parameters`, by the
    plant's own names), ``(min, mean, max, n_samples)`` over the Monte Carlo samples run; empty (and left out of
    :meth:`as_dict`) for a study whose samples vary only the seeds.
    """

    groups: Mapping[str, GroupSummary]
    runs_done: int
    runs_total: int
    parameters: Mapping[str, tuple[float, float, float, int]] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return self.runs_done == self.runs_total

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (``summary.json``)."""
        return {
            "runs_done": self.runs_done,
            "runs_total": self.runs_total,
            "complete": self.complete,
            "quantiles": list(QUANTILES),
            "groups": {k: g.as_dict() for k, g in self.groups.items()},
        } | (
            {
                "parameters": {
                    k: dict(zip(("min", "mean", "max", "n_samples"), v, strict=True))
                    for k, v in self.parameters.items()
                }
            }
            if self.parameters
            else {}
        )


def _metric(values: list[float], excluded: int) -> MetricSummary:
    arr = np.asarray(values, dtype=float)
    fin = arr[np.isfinite(arr)]
    n_bad = int(arr.size - fin.size) + excluded
    if fin.size == 0:
        return MetricSummary(None, None, 0, n_bad)
    q = np.quantile(fin, QUANTILES)
    return MetricSummary(tuple(float(v) for v in q), float(np.mean(fin)), int(fin.size), n_bad)


def _fraction(k: int, n: int) -> float:
    """``k / n``, NaN when no run has a verdict (``n = 0``)."""
    return k / n if n else math.nan


def summarize(records: Iterable[RunRecord], runs_total: int | None = None) -> CampaignSummary:
    """Group ``records`` by configuration (first appearance order) and summarize each; ``runs_total`` is the
    campaign's planned number of runs (default: as many as there are records).

    Examples
    --------
    >>> summarize([]).as_dict()["groups"]
    {}
    """
    recs = sorted(records, key=lambda r: r.index)
    groups: dict[str, list[RunRecord]] = {}
    for r in recs:
        groups.setdefault(r.configuration, []).append(r)
    out: dict[str, GroupSummary] = {}
    for name, rs in groups.items():
        done = [r for r in rs if r.status in _COMPLETED]
        excluded = len(rs) - len(done)
        metrics = {c: _metric([r.metric(c) for r in done], excluded) for c in metric_columns(axes_of(rs))}
        n = len(rs)
        n_stable = sum(1 for r in rs if r.linear_stable is True)
        n_div = sum(1 for r in rs if r.status == "diverged")
        times = [t for t in (r.metrics.divergence_time for r in rs) if t is not None and math.isfinite(t)]
        out[name] = GroupSummary(
            configuration=name,
            controller=rs[0].controller,
            controller_type=rs[0].controller_type,
            gains=rs[0].gains,
            n=n,
            n_stable=n_stable,
            n_linear_undecided=sum(1 for r in rs if not r.linear_trusted),
            n_diverged=n_div,
            n_ill_conditioned=sum(1 for r in rs if r.status == "ill-conditioned"),
            n_error=sum(1 for r in rs if r.status == "error"),
            # over the runs that have a verdict (None: no linear verdict for the run's loop); NaN when none has
            fraction_stable=_fraction(n_stable, sum(1 for r in rs if r.linear_stable is not None)),
            fraction_diverged=n_div / n,
            fraction_sampled_stable=_fraction(
                sum(1 for r in rs if r.sampled_stable is True), sum(1 for r in rs if r.sampled_stable is not None)
            ),
            metrics=metrics,
            first_divergence_time=min(times) if times else None,
        )
    per_sample: dict[int, tuple[tuple[str, float], ...]] = {r.sample: r.parameters for r in recs if r.parameters}
    values: dict[str, list[float]] = {}
    for prm in per_sample.values():
        for k, x in prm:
            values.setdefault(k, []).append(float(x))
    parameters = {k: (min(v), float(np.mean(v)), max(v), len(v)) for k, v in values.items()}
    return CampaignSummary(
        groups=out,
        runs_done=len(recs),
        runs_total=len(recs) if runs_total is None else runs_total,
        parameters=parameters,
    )
