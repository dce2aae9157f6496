"""Run a campaign: plan, skip what the journal already has, execute, journal, summarize, write.

:func:`run_campaign` is what ``mpadrc sweep`` calls.  The records, sorted
by run index, depend only on the study (and its seed): not on the backend,
the number of workers, the order of completion, nor on how many times the
campaign was interrupted and resumed.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from mpadrc._progress import Progress
from mpadrc.campaign.backends import Backend, DaskBackend, InlineBackend, LocalBackend, WorkerLost
from mpadrc.campaign.execute import context_for
from mpadrc.campaign.plan import RunSpec, plan_runs
from mpadrc.campaign.records import RunRecord, axes_of, columns, parameters_of
from mpadrc.campaign.store import (
    JOURNAL,
    SUMMARY_FILE,
    Journal,
    csv_text,
    grid_keys_of,
    lock_folder,
    read_journal,
    write_json,
    write_tables,
)
from mpadrc.campaign.study import MAX_RUNS, CampaignStudy, load_campaign_study
from mpadrc.campaign.summary import CampaignSummary, summarize
from mpadrc.config import check_out_dir
from mpadrc.errors import InputError

__all__ = ["CampaignResult", "run_campaign", "load_campaign"]


@dataclass(frozen=True, eq=False)
class CampaignResult:
    """The finished runs of a campaign, in campaign order, and their summary.

    Attributes
    ----------
    name : str
    study : dict
        The normalized study (:meth:`CampaignStudy.as_dict`).
    records : tuple of RunRecord
        Finished runs sorted by index (all of them when :attr:`complete`).
    runs_total : int
    summary : CampaignSummary
    out_dir : Path or None
    files : tuple of Path
        Files written (tables, summary).
    resumed : int
        Runs taken from an existing journal.
    backend : str
        Where the new runs ran.
    """

    name: str
    study: dict[str, Any]
    records: tuple[RunRecord, ...]
    runs_total: int
    summary: CampaignSummary
    out_dir: Path | None = None
    files: tuple[Path, ...] = ()
    resumed: int = 0
    backend: str = ""

    @property
    def complete(self) -> bool:
        return len(self.records) == self.runs_total

    @property
    def grid_keys(self) -> tuple[str, ...]:
        return grid_keys_of(self.records, self.study.get("grid"))

    def column_names(self) -> tuple[str, ...]:
        """The names of the table's columns, in the order of :meth:`rows` and :meth:`columns`."""
        return columns(self.grid_keys, axes_of(self.records), parameters_of(self.records))

    def rows(self) -> list[dict[str, Any]]:
        """One flat dict per run (the CSV's columns)."""
        return [r.row(self.grid_keys) for r in self.records]

    def columns(self) -> dict[str, list[Any]]:
        """Column name -> values (``pandas.DataFrame(result.columns())`` gives the table)."""
        rows = self.rows()
        return {c: [row[c] for row in rows] for c in self.column_names()}

    def csv(self) -> str:
        """The CSV table as text (floats exact)."""
        return csv_text(self.records, self.grid_keys)

    def summary_dict(self) -> dict[str, Any]:
        """What ``summary.json`` holds."""
        return {
            "campaign": self.name,
            "complete": self.complete,
            "runs_done": len(self.records),
            "runs_total": self.runs_total,
            "resumed": self.resumed,
            "backend": self.backend,
            "study": {k: v for k, v in self.study.items() if k != "scenario_data"},
            **{k: v for k, v in self.summary.as_dict().items() if k not in ("runs_done", "runs_total", "complete")},
        }


def _backend(workers: int | None, scheduler: Any) -> Backend:
    if scheduler is not None:
        if workers is not None:
            raise InputError("workers does not apply with a Dask scheduler (the cluster has its own)")
        return DaskBackend(scheduler)
    if workers == 0:
        return InlineBackend()
    return LocalBackend(workers)


def _same(a: object, b: object) -> bool:
    """Equal values, NaN equal to NaN, tuples element by element (the journal's floats round-trip exactly)."""
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, bool) or isinstance(b, bool):
        return type(a) is type(b) and a == b
    return a == b


def plan_check(study: CampaignStudy, specs: Sequence[RunSpec]) -> Callable[[RunRecord], str | None]:
    """``check(record)``: why a journaled record is not run ``record.index`` of ``study``'s plan (``None``
    when it is).  Compared: the index (within the study's largest plan), the sample, the controller entry
    and type, the grid point, the sample's parameters and seeds, and the plant's axes; ``specs`` is the plan
    of the study's ``runs`` (a record beyond it, from a campaign that had more samples, is compared with the
    larger plan)."""
    plans: dict[int, RunSpec] = {s.index: s for s in specs}
    per = study.configurations_per_sample
    axes = tuple(study.scenario.axis_names)

    def check(rec: RunRecord) -> str | None:
        spec = plans.get(rec.index)
        if spec is None:
            samples = rec.index // per + 1
            if samples > MAX_RUNS or samples * per > MAX_RUNS:
                return f"run index {rec.index} is beyond any plan of this study"
            plans.update({s.index: s for s in plan_runs(study.with_runs(samples))})
            spec = plans[rec.index]
        for f in dataclasses.fields(spec):  # the record's plan (RunRecord.spec) is the study's
            name, want = f.name, getattr(spec, f.name)
            if _same(getattr(rec.spec, name), want):
                continue
            if name == "parameters":  # name the parameter, by the plant's own name
                got, plan = rec.params, dict(spec.parameters)
                if set(got) != set(plan):
                    return f"run {rec.index} has the parameters {sorted(got)}, its plan {sorted(plan)}"
                k = next(k for k in plan if not _same(got[k], plan[k]))
                return f"run {rec.index} has parameter {k} = {got[k]!r}, its plan {plan[k]!r}"
            return f"run {rec.index} has {name} = {getattr(rec.spec, name)!r}, its plan {want!r}"
        if tuple(rec.axes) != axes:
            return f"run {rec.index} has axes {list(rec.axes)}, the plant's are {list(axes)}"
        return None

    return check


def _write(out: Path, result: CampaignResult) -> tuple[Path, ...]:
    files = write_tables(out, result.records, result.grid_keys)
    files.append(write_json(out / SUMMARY_FILE, result.summary_dict()))
    return tuple(files)


def run_campaign(
    study: CampaignStudy | str | Path,
    *,
    workers: int | None = None,
    scheduler: Any = None,
    backend: Backend | None = None,
    runs: int | None = None,
    out: str | Path | None = None,
    resume: bool = False,
    progress: bool | IO[str] = False,
    max_new_runs: int | None = None,
    announce: Callable[[int, int], None] | None = None,
) -> CampaignResult:
    """Run (or resume) a campaign.

    Parameters
    ----------
    study : CampaignStudy or str or Path
        A study, or a study file for :func:`load_campaign_study`.
    workers : int, optional
        Local process pool size (default all cores); ``0`` runs in this process.
    scheduler : str or distributed.Client, optional
        Run on a Dask cluster instead (``tcp://host:port`` or a client).
    backend : Backend, optional
        A backend to use (and leave open), e.g. to run several campaigns on one pool.
    runs : int, optional
        Override the number of Monte Carlo samples (sample ``i`` keeps its seeds).
    out : str or Path, optional
        Output folder: journal, ``results.csv`` (+ ``.parquet``), ``summary.json``.
        Without it nothing is written and nothing can be resumed.
    resume : bool
        Continue the journal in ``out``: finished runs are read back, not rerun.
    progress : bool or file
        Draw a progress bar (on stderr, or on the given stream): redrawn in place on a terminal, elsewhere a line
        per tenth of the runs; resumed runs are counted from the start.
    max_new_runs : int, optional
        Stop after this many new runs (the result is then incomplete; resume continues).
    announce : callable, optional
        ``announce(resumed, total)`` once the folder is locked and its journal read and checked, before any
        run starts (``mpadrc sweep`` prints its first line there, so that a refused journal is its only line).

    Returns
    -------
    CampaignResult

    Raises
    ------
    ValueError
        Bad arguments, or an ``out`` folder holding another campaign (before any run).
    WorkerLost
        A worker died; finished runs are journaled and the tables written
        (``exc.partial_result``).
    KeyboardInterrupt
        The same, on Ctrl-C (or SIGTERM under :func:`mpadrc._procs.stop_signals`,
        as ``mpadrc sweep`` runs it); runs in flight are cancelled.

    Examples
    --------
    >>> res = run_campaign("quick", workers=0, runs=1)
    >>> res.complete, len(res.records) == res.runs_total
    (True, True)
    """
    if not isinstance(study, CampaignStudy):
        study = load_campaign_study(study)
    if runs is not None:
        study = study.with_runs(runs)
    if max_new_runs is not None and (
        isinstance(max_new_runs, bool) or not isinstance(max_new_runs, int) or max_new_runs < 0
    ):
        raise InputError(f"max_new_runs must be an integer >= 0, got {max_new_runs!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
        raise InputError(f"workers must be an integer >= 0, got {workers!r}")
    specs = plan_runs(study)
    ctx = context_for(study)
    study_dict = study.as_dict()
    out_path = None
    if out is not None:
        out_path = check_out_dir(out, journal=JOURNAL, resume=resume, name="out")
    with lock_folder(out_path) if out_path is not None else contextlib.nullcontext():
        return _run(
            study, specs, ctx, study_dict, out_path, workers, scheduler, backend, progress, max_new_runs, announce
        )


def _run(
    study: CampaignStudy,
    specs: Sequence[RunSpec],
    ctx,
    study_dict: dict[str, Any],
    out_path: Path | None,
    workers: int | None,
    scheduler: Any,
    backend: Backend | None,
    progress: bool | IO[str],
    max_new_runs: int | None,
    announce: Callable[[int, int], None] | None,
) -> CampaignResult:
    """:func:`run_campaign` once its arguments are checked and its folder locked."""
    total = len(specs)
    journal = None
    existing: list[RunRecord] = []
    if out_path is not None:
        journal = Journal(out_path, ctx.key, study_dict, check=plan_check(study, specs))
        existing = [r for r in journal.existing() if r.index < total]
    done = {r.index for r in existing}
    if announce is not None:
        announce(len(done), total)
    todo: Sequence = [s for s in specs if s.index not in done]
    if max_new_runs is not None:
        todo = todo[:max_new_runs]
    own = backend is None and bool(todo)
    be = _backend(workers, scheduler) if own else backend
    new: list[RunRecord] = []
    bar = Progress(
        total,
        done=len(done),
        phase="campaign",
        unit="run",
        stream=None if isinstance(progress, bool) else progress,
        enabled=bool(progress),
    )
    described = be.describe() if be is not None else "none (all runs resumed)"

    def result() -> CampaignResult:
        recs = tuple(sorted(existing + new, key=lambda r: r.index))
        res = CampaignResult(
            name=study.name,
            study=study_dict,
            records=recs,
            runs_total=total,
            summary=summarize(recs, total),
            out_dir=out_path,
            resumed=len(existing),
            backend=described,
        )
        if out_path is not None:
            files = _write(out_path, res)
            object.__setattr__(res, "files", files)
        return res

    if todo and be is not None:
        try:  # the plants reach the workers (before the journal is begun)
            be.check(ctx)
        except BaseException:
            if own:
                be.close()
            raise
    try:
        if journal is not None:
            journal.open()
        if todo:
            assert be is not None  # with runs to do, be is the given backend or the one made here (own)
            runs = be.run(ctx, todo)
            try:
                for rec in runs:
                    if journal is not None:
                        journal.append(rec)
                    new.append(rec)
                    bar.update()
            finally:
                runs.close()  # now, not at garbage collection: the backend cancels what is still in flight
    except (KeyboardInterrupt, WorkerLost) as exc:
        bar.close()
        if journal is not None:
            journal.close()
        vars(exc)["partial_result"] = result()  # an attribute of the re-raised exception (documented)
        raise
    finally:
        if journal is not None:
            journal.close()
        if own and be is not None:
            be.close()
    bar.close()
    return result()


def load_campaign(folder: str | Path) -> CampaignResult:
    """Read a campaign folder back from its journal (exact values), complete or not.

    The number of runs planned is the study's at the time of the journal's
    creation or last ``resume`` (from ``summary.json`` when present).
    """
    import json

    folder = Path(folder)
    path = folder / JOURNAL
    if not path.is_file():
        raise InputError(f"no campaign journal in {folder}")
    header, records = read_journal(path)
    total = len(records)
    backend = ""
    summ = folder / SUMMARY_FILE
    if summ.is_file():
        try:
            d = json.loads(summ.read_text())
            total = max(int(d.get("runs_total", total)), 0)
            backend = str(d.get("backend", ""))
        except (json.JSONDecodeError, ValueError, TypeError):
            pass
    recs = tuple(sorted((r for r in records if r.index < total), key=lambda r: r.index))
    study = header.get("study", {})
    return CampaignResult(
        name=str(header.get("name", folder.name)),
        study=study,
        records=recs,
        runs_total=total,
        summary=summarize(recs, total),
        out_dir=folder,
        resumed=len(recs),
        backend=backend,
    )
