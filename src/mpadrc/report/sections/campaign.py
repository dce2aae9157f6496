"""Section 9, a robustness campaign (issue 7, :mod:`mpadrc.campaign`): many runs over plants drawn around a
parameter set, with per-run wind and noise seeds, each with its nonlinear metrics and exact
linear verdict; the report shows the summary per configuration and the campaign's own figures
(:mod:`mpadrc.plotting.campaign`)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from mpadrc.report.results import FigureData, SectionResult, Table, WorkUnits
from mpadrc.report.sections.common import axis_units

__all__ = ["compute", "plan", "campaign_path"]


def _show(axes: tuple[str, ...]) -> tuple[str, ...]:
    """The metric columns shown (:func:`mpadrc.campaign.records.metric_column`, by the plant's axis names): RMS
    error per axis, control noise of the last axis, saturation."""
    from mpadrc.campaign.records import metric_column

    return (
        *(metric_column("rms_error", a) for a in axes),
        metric_column("control_noise", axes[-1]),
        "saturation_fraction",
    )


def campaign_path(study, cfg) -> Path:
    """The campaign study file, relative to the report's study file (or a bundled name)."""
    from mpadrc.config import bundled_file

    ref = Path(cfg.get("campaign", "file"))
    path = ref if ref.is_absolute() else (Path(study.path).parent / ref)
    return path if path.is_file() else (bundled_file(str(ref)) or path)


def _window_sentence(cst) -> str:
    """The campaign's metrics window, said when it is not the scenario's (:attr:`CampaignStudy.metrics_window`)."""
    start, note = cst.metrics_window
    return f" Metrics from {start:g} s: {note}." if note else ""


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    from mpadrc.campaign import load_campaign_study, run_campaign

    if progress is not None:
        progress.stage("robustness campaign")
    plant, params = study.plant_override
    cst = load_campaign_study(campaign_path(study, cfg), plant=plant, params=params)
    if cfg.get("campaign", "duration") is not None:
        cst = dataclasses.replace(cst, duration=float(cfg.get("campaign", "duration")))
    res = run_campaign(cst, workers=cfg.get("campaign", "workers"), runs=cfg.get("campaign", "runs"), progress=False)
    from mpadrc.campaign.records import axes_of

    _SHOW = _show(axes_of(res.records))
    rows = []
    for name, g in res.summary.groups.items():
        med = []
        for m in _SHOW:
            ms = g.metrics[m]
            med += [
                ms.quantiles[len(ms.quantiles) // 2] if ms.quantiles else None,
                ms.quantiles[-1] if ms.quantiles else None,
            ]
        rows.append((name, g.n, g.fraction_stable, g.fraction_sampled_stable, g.fraction_diverged, *med))
    cols = ["configuration", "runs", "linear stable", "sampled stable", "diverged"]
    for m in _SHOW:
        cols += [f"{m} median", f"{m} q{int(round(100 * _q_hi()))}"]
    d = res.study
    n_samples = res.runs_total // max(len(res.summary.groups), 1)
    if d.get("distribution") == "nominal":
        drawn = f"the nominal plant {d.get('params_set') or ''}, per-run seeds".replace("  ", " ")
    else:  # the parameters the study varies ([parameters] vary), not a fixed list: any plant's own names
        varied = ", ".join(d.get("vary") or ())
        whose = f"{d['params_set']}'s" if d.get("params_set") else "the plant's"  # a factory plant has no set name
        if d.get("distribution") == "normal":
            drawn = f"normal, {d.get('std_percent')} % std of {whose} {varied}"
        else:
            drawn = f"{d.get('distribution')} +/- {d.get('percent')} % of {whose} {varied}"
    table = Table(
        "campaign_summary",
        f"Campaign {res.name!r}: {n_samples} Monte Carlo samples per configuration "
        f"({drawn}; {d.get('duration')} s runs, Ts = {d.get('Ts')} s): fractions and the median / upper "
        f"quantile of the metrics.{_window_sentence(cst)}",
        tuple(cols),
        tuple(rows),
        note=f"Campaign file: {campaign_path(study, cfg).name}; mpadrc.campaign.run_campaign.",
    )
    figs = [
        FigureData(
            "campaign_distributions",
            "Distributions of the metrics per configuration over the campaign's "
            "runs (mpadrc.plotting.distributions_plot; diverged runs counted under each box).",
            "campaign_distributions",
            {"result": res, "units": dict(zip(cst.scenario.axis_names, axis_units(cst.scenario), strict=True))},
        )
    ]
    desc = str(d.get("description") or "").strip().rstrip(".")
    paras = (
        f"{res.name}: {desc}."
        if desc
        else f"{res.name}: {res.runs_total} runs of {study.scenarios[0].plant().name} ({drawn}), "
        f"{len(res.summary.groups)} configurations.",
    )
    return SectionResult(
        9, "campaign", "Robustness campaign", paras, (table,), tuple(figs), data={"summary": res.summary}
    )


def _q_hi() -> float:
    from mpadrc.campaign.summary import QUANTILES

    return QUANTILES[-1]


def plan(study, cfg) -> WorkUnits:
    """One stage and the distributions figure when the study names a campaign file (else none)."""
    return WorkUnits("campaign", 1, 1) if cfg.get("campaign", "file") else WorkUnits("campaign", 0, 0)
