"""The report's progress bar: the build's total is planned before any work and never changes under the reader."""

from __future__ import annotations

import io
import json

from _progress_helpers import frames


def _lines(text: str) -> list[tuple[str, int, int]]:
    return [(p, d, t) for p, d, t, _ in frames(text)]


def assert_one_total(lines: list[tuple[str, int, int]], total: int) -> None:
    """A whole build on one bar: the total never changes from the first tick, the count goes up by one per stage
    through computing and drawing, and the last stage's count plus one is the total (the plan was exact)."""
    assert lines, "no progress line"
    assert {t for _, _, t in lines} == {total}, {t for _, _, t in lines}
    counts = [d for _, d, _ in lines]
    assert counts == list(range(total + 1)), counts  # stages 0..total-1, then finish() at the total
    phases = [p for p, _, _ in lines]
    assert phases[0] == "compute" and phases[-1] == "figures"
    assert phases == sorted(phases, key=("compute", "figures").index)  # compute, then figures, never back


def test_quick_report_total_is_planned_and_fixed(tmp_path):
    """A real quick build (a generic study) drawing on a stream: the plan of stages, made from the study before
    any work, is the bar's one total from the first tick to the last, and each part of the plan matches what was
    built."""
    from mpadrc.report import build_report
    from mpadrc.report.compute import plan_stages
    from mpadrc.report.study import load_report_study

    out = io.StringIO()
    study = load_report_study("two-link-arm")
    plan = plan_stages(study, True)
    res = build_report(study, tmp_path / "rep", quick=True, progress=out)
    assert "\r" not in out.getvalue()  # not a terminal: a plain line per stage
    assert_one_total(_lines(out.getvalue()), plan.total)
    assert sum(1 for p, _, _ in _lines(out.getvalue()) if p == "figures") == plan.figures + 1  # + the finish line
    assert frames(out.getvalue())[-1][3] == f"report written to {res.folder}"
    for s in res.results.sections:
        assert len(s.all_figures) == plan.part(s.key).figures + sum(
            plan.part(sub.key).figures for sub in s.subsections
        ), s.key


def test_paper_quick_report_follows_its_plan(quick_report):
    """``mpadrc report --quick`` of the paper study: the bar's total, planned from the study before any work, never
    changes and is reached stage by stage; every section drew the figures its plan counted."""
    from mpadrc.report.compute import plan_stages
    from mpadrc.report.study import load_report_study

    plan = plan_stages(load_report_study(None), True)
    assert_one_total(_lines((quick_report.parent / "progress.txt").read_text()), plan.total)
    doc = json.loads((quick_report / "report.json").read_text())
    for sec in doc["sections"]:
        drawn = len(sec["figures"]) + sum(len(sub["figures"]) for sub in sec["subsections"])
        planned = plan.part(sec["key"]).figures + sum(plan.part(sub["key"]).figures for sub in sec["subsections"])
        assert drawn == planned, sec["key"]
