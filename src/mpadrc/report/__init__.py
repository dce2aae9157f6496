"""Reports: a study file (TOML) in, a folder with ``index.html``, ``report.md``, figures and data out.

* :func:`load_study` validates a study file (``analysis/paper.toml`` is the paper study);
* :func:`compute_study` computes every section into a frozen :class:`StudyResults` (no drawing);
* :func:`write_report` turns results into files; :func:`build_report` does all three atomically.

``mpadrc report`` is the command line over :func:`build_report`.
"""

from mpadrc.report.build import DEFAULT_OUT, BuildResult, build_report, check_out_dir
from mpadrc.report.compute import compute_study
from mpadrc.report.results import FigureData, SectionResult, StudyResults, Table
from mpadrc.report.study import DEFAULT_STUDY, Study, StudyConfig, load_study
from mpadrc.report.writer import REPORT_FILES, write_report

__all__ = [
    "BuildResult",
    "DEFAULT_OUT",
    "DEFAULT_STUDY",
    "FigureData",
    "REPORT_FILES",
    "SectionResult",
    "Study",
    "StudyConfig",
    "StudyResults",
    "Table",
    "build_report",
    "check_out_dir",
    "compute_study",
    "load_study",
    "write_report",
]
