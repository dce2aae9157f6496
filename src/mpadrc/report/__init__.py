"""Reports: a study file (TOML) in, a folder with ``index.html``, ``report.md``, figures and data out.

* :func:`load_report_study` validates a study file (default :func:`mpadrc.config.default_study`);
* :func:`compute_study` computes every section into a frozen :class:`StudyResults` (no drawing);
* :func:`write_report` turns results into files; :func:`build_report` does all three atomically;
* :class:`ReportExtension` is what a study package adds: its own sections (``[study] extension``), and the
  :class:`ValidationPlan` of :class:`ValidationCase` its validation hook returns, and the :class:`Wording` of
  the generic sections.

``mpadrc report`` is the command line over :func:`build_report`.
"""

from mpadrc.report.build import BuildResult, build_report
from mpadrc.report.compute import compute_study
from mpadrc.report.extension import ReportExtension, ValidationCase, ValidationPlan, Wording
from mpadrc.report.results import FigureData, SectionResult, StudyResults, Table, WorkUnits
from mpadrc.report.study import ReportStudy, StudyConfig, load_report_study
from mpadrc.report.writer import REPORT_FILES, write_report

__all__ = [
    "BuildResult",
    "FigureData",
    "REPORT_FILES",
    "ReportExtension",
    "SectionResult",
    "ReportStudy",
    "StudyConfig",
    "StudyResults",
    "Table",
    "WorkUnits",
    "ValidationCase",
    "ValidationPlan",
    "Wording",
    "build_report",
    "compute_study",
    "load_report_study",
    "write_report",
]
