"""``build_report``: validate the study and the output folder, compute, write into a temporary sibling folder,
then swap it into place, so that a failed or interrupted build never leaves a half-written report.

The temporary folder is ``.NAME.tmp-PID`` beside the output (and ``.NAME.old-PID`` holds the previous report
during the swap).  An interrupted build (Ctrl-C, SIGTERM) removes its own; those of a killed build (SIGKILL,
a power cut) are removed by the next build to the same folder -- only names of that pattern whose process is no
longer alive, and a previous report caught mid-swap is put back first."""

from __future__ import annotations

import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from mpadrc._procs import remove_stale, temp_name
from mpadrc._progress import Progress
from mpadrc.config import check_out_dir
from mpadrc.report.compute import compute_study, plan_stages
from mpadrc.report.results import StudyResults
from mpadrc.report.study import ReportStudy, default_out, load_report_study
from mpadrc.report.writer import write_report

__all__ = ["BuildResult", "build_report", "REPORT_MARKER"]

#: The file that marks a folder as a report (a folder holding it may be replaced by a new build).
REPORT_MARKER = "report.json"


@dataclass(frozen=True, eq=False)
class BuildResult:
    """What a build produced: the folder, the results and the wall times (s)."""

    folder: Path
    results: StudyResults
    compute_s: float
    write_s: float


def build_report(
    study: str | Path | ReportStudy | None = None,
    out: str | Path | None = None,
    *,
    quick: bool = False,
    progress: bool | IO[str] = True,
) -> BuildResult:
    """Build a report: ``study`` (a path or bundled name, or None for :func:`mpadrc.config.default_study`) into
    ``out`` (default ``reports/NAME``, :func:`mpadrc.report.study.default_out`).

    ``quick``: the study's ``[quick]`` settings (smaller grids and shorter runs, for a fast check).

    ``progress``: True draws a bar on stderr, a text stream draws it there, False draws none.  Its total is the
    study's plan of stages (:func:`~mpadrc.report.compute.plan_stages`: computing and drawing), fixed before the
    first stage; the bar is named ``compute``, then ``figures``.  On a terminal it is redrawn in place, elsewhere
    each stage is one line.

    Raises ValueError (naming the key or argument) before computing anything when the study file or the output
    folder is invalid.
    """
    st = study if isinstance(study, ReportStudy) else load_report_study(study)
    target = Path(default_out(st) if out is None else out)
    remove_stale(target.resolve())  # what a killed build left (a swapped-out previous report is put back)
    folder = check_out_dir(target, replaces=REPORT_MARKER, name="out")
    prog = Progress(  # one total for the whole build, computing and drawing, known before either starts
        plan_stages(st, quick).total if progress else 1,
        phase="compute",
        stream=None if isinstance(progress, bool) else progress,
        enabled=bool(progress),
    )
    try:
        t0 = time.perf_counter()
        results = compute_study(st, quick=quick, progress=prog)
        t1 = time.perf_counter()
        prog.phase("figures")
        tmp = folder.resolve().parent / temp_name(folder.resolve().name, "tmp")
        old = folder.resolve().parent / temp_name(folder.resolve().name, "old")
        try:
            if tmp.exists():
                shutil.rmtree(tmp)
            write_report(results, tmp, progress=prog)
            if folder.exists():
                folder.rename(old)
            tmp.rename(folder)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            if old.exists() and not folder.exists():
                old.rename(folder)
            raise
        shutil.rmtree(old, ignore_errors=True)
        t2 = time.perf_counter()
        prog.finish(f"report written to {folder}")
    finally:
        prog.close()  # an interrupted build ends the bar's line where it stopped (finish() already closed it)
    return BuildResult(folder=folder, results=results, compute_s=t1 - t0, write_s=t2 - t1)
