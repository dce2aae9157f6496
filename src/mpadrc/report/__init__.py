"""Reports: a study file (TOML) in, a folder with ``index.html``, ``report.md``, figures and data out.

* :func:`load_report_study` validates a study file (default :func:`mpadrc.config.default_study`);
* :func:`compute_study` computes every section into a frozen :class:`StudyResults` (no drawing);
* :func:`write_report` turns results into files; :func:`build_report` does all three atomically;
* :class:`ReportExtension` is what a study package adds: its own sections (``[study] extension``), and the
  :class:`ValidationPlan` of :class:`ValidationCase` its validation hook returns, and the :class:`Wording` of
  the generic sections; a section's :class:`WorkUnits` and :class:`SectionResult` (its tables and figures,
  ``Table`` and ``FigureData``, with the rest of a section's parts: :mod:`mpadrc.report.results`).

``mpadrc report`` is the command line over :func:`build_report`.
"""

from mpadrc.report.build import BuildResult, build_report
from mpadrc.report.compute import compute_study
from mpadrc.report.extension import ReportExtension, ValidationCase, ValidationPlan, Wording
from mpadrc.report.results import SectionResult, StudyResults, WorkUnits
from mpadrc.report.study import ReportStudy, StudyConfig, load_report_study
from mpadrc.report.writer import write_report

__all__ = [
    "BuildResult",
    "ReportExtension",
    "ReportStudy",
    "SectionResult",
    "StudyConfig",
    "StudyResults",
    "ValidationCase",
    "ValidationPlan",
    "WorkUnits",
    "Wording",
    "build_report",
    "compute_study",
    "load_report_study",
    "write_report",
]
