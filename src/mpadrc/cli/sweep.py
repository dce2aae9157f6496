"""``mpadrc sweep``: run a robustness campaign (study file) locally or on a Dask cluster.

Examples
--------
``mpadrc sweep --study quick`` (a bundled ``campaign-NAME.toml`` by NAME; or a path)
``mpadrc sweep --study quick --workers 2 --runs 5 --out /tmp/quick --json``
``mpadrc sweep --study my-campaign.toml --scheduler tcp://10.0.0.5:8786 --resume``

Every argument and the whole study file are validated before any run; the
output folder is created only then.  Without ``--out`` the output goes to
``sweeps/NAME/`` under the working directory (``NAME``: the study's
``[campaign] name``); the first line on stderr says where.

Stopping: SIGINT (Ctrl-C) and SIGTERM (``kill``, ``timeout``, schedulers)
start no new run, keep every finished run in the journal, stop the workers,
print one line saying how to continue and exit with 130 (SIGINT) or 143
(SIGTERM); a second signal stops at once.  Exit codes: 0 finished, 2 bad
input (one line, before any run: also an output folder that cannot be
written, one in use by another campaign, a journal that does not match the
plan), 3 the campaign cannot go on (a worker or the scheduler lost, a Dask
cluster without workers for ``MPADRC_WORKER_WAIT`` seconds, a full disk: one
line saying how many runs are kept and the command that continues), 130 /
143 stopped (finished runs are kept: rerun with ``--resume``).
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
from pathlib import Path

from mpadrc.cli._format import num
from mpadrc.errors import InputError

__all__ = ["add_parser", "run", "DEFAULT_ROOT"]

#: Where ``mpadrc sweep`` writes without ``--out``: ``sweeps/NAME`` under the working directory.
DEFAULT_ROOT = Path("sweeps")


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``sweep`` on the ``mpadrc`` subparsers."""
    p = subparsers.add_parser(
        "sweep",
        help="run a robustness campaign (Monte Carlo over plant parameters, seeds and gain grids)",
        description="Run every case of a campaign study file: the nonlinear simulation and the exact linear "
        "verdict at the scenario's hold point, on a local process pool or a Dask cluster. Writes the journal "
        "runs.jsonl (append-only, resumable), results.csv (and results.parquet with pyarrow), summary.json and "
        "figures into --out. See docs/campaigns.md.",
    )
    p.add_argument(
        "--study", required=True, help="study TOML file, or a bundled name (campaign-NAME.toml: e.g. two-link-arm)"
    )
    p.add_argument(
        "--plant",
        help="replace the scenario's plant: a NAME of mpadrc.plants.available(), "
        "FILE.py:FUNCTION (relative to the current folder) or MODULE:FUNCTION",
    )
    p.add_argument("--params", help="the plant's parameter set (with --plant, or replacing the scenario's own)")
    p.add_argument("--workers", help="local worker processes (int >= 1; default: all cores)")
    p.add_argument("--scheduler", help="run on an existing Dask cluster: tcp://host:port of its scheduler")
    p.add_argument("--runs", help="Monte Carlo samples, overriding the study's (int >= 1)")
    p.add_argument("--out", help="output folder (default ./sweeps/NAME, NAME the study's campaign name)")
    p.add_argument("--resume", action="store_true", help="continue the journal in --out, skipping finished runs")
    p.add_argument("--no-plots", dest="no_plots", action="store_true", help="do not draw figures")
    p.add_argument("--no-progress", dest="no_progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--json", action="store_true", help="print summary.json to stdout")
    return p


def _int(text: str | None, name: str, low: int, high: int) -> int | None:
    if text is None:
        return None
    try:
        value = int(text.strip())
    except (ValueError, AttributeError):
        raise InputError(f"{name} must be an integer, got {text!r}") from None
    if not low <= value <= high:
        raise InputError(f"{name} must be between {low} and {high}, got {value}")
    return value


def _fmt(x) -> str:
    """A number of the text table: 4 significant digits (:func:`mpadrc.cli._format.num`), ``-`` for None."""
    return num(x)


def _table(res, units: tuple[str, ...] | None = None) -> str:
    """The text summary of a campaign (``units``: the plant's axis units, default rad on every axis)."""
    lines = [
        f"campaign {res.name}: {len(res.records)} of {res.runs_total} runs ({res.resumed} resumed) on {res.backend}"
    ]
    from mpadrc.campaign.records import axes_of, metric_column

    axes = axes_of(res.records)  # every axis of the study's plant, in the plant's order
    units = units if units is not None and len(units) == len(axes) else ("rad",) * len(axes)
    cols = [
        (axis, f"rms {axis} median ({unit})", f"{axis} q95 ({unit})") for axis, unit in zip(axes, units, strict=True)
    ]
    head = f"{'configuration':<36} {'n':>5} {'stable':>7} {'diverged':>8}"
    head += "".join(f" {a:>11} {b:>11}" for _, a, b in cols)
    lines.append(head)
    for name, g in res.summary.groups.items():
        stable = "    n/a" if math.isnan(g.fraction_stable) else f"{100 * g.fraction_stable:>6.0f}%"
        row = f"{name:<36} {g.n:>5} {stable} {100 * g.fraction_diverged:>7.0f}%"
        for axis, a, b in cols:
            q = g.metrics[metric_column("rms_error", axis)].quantiles
            row += f" {_fmt(q[2] if q else None):>{max(len(a), 11)}} {_fmt(q[4] if q else None):>{max(len(b), 11)}}"
        lines.append(row)
        if g.n_diverged:
            lines.append(f"  {g.n_diverged} diverged (first at t = {num(g.first_divergence_time, 's')})")
        if g.n_ill_conditioned or g.n_error:
            lines.append(f"  {g.n_ill_conditioned} ill-conditioned verdicts, {g.n_error} failed runs (see note column)")
    if res.files:
        lines.append("files: " + ", ".join(str(p) for p in res.files))
    return "\n".join(lines)


def _resume_command(args, out: Path) -> str:
    cmd = ["mpadrc", "sweep", "--study", args.study, "--out", str(out)]
    for flag, value in (("--runs", args.runs), ("--workers", args.workers), ("--scheduler", args.scheduler)):
        if value is not None:
            cmd += [flag, str(value)]
    return " ".join(shlex.quote(c) for c in cmd + ["--resume"])


def run(args) -> int:
    """Run ``mpadrc sweep``; bad input raises InputError (exit 2 in the frame)."""
    from mpadrc._procs import stop_children, stop_signals
    from mpadrc.campaign import WorkerLost, load_campaign_study, run_campaign
    from mpadrc.campaign.backends import check_scheduler_address
    from mpadrc.campaign.store import JOURNAL, count_records, lock_folder
    from mpadrc.campaign.study import MAX_RUNS
    from mpadrc.config import check_out_dir

    workers = _int(args.workers, "--workers", 1, 1024)
    runs = _int(args.runs, "--runs", 1, MAX_RUNS)
    scheduler = check_scheduler_address(args.scheduler, "--scheduler") if args.scheduler is not None else None
    if scheduler is not None and workers is not None:
        raise InputError("--workers does not apply with --scheduler (the cluster has its own workers)")
    study = load_campaign_study(args.study, plant=args.plant, params=args.params)
    if runs is not None:
        study = study.with_runs(runs)
    if args.out is not None:
        out = check_out_dir(args.out, journal=JOURNAL, resume=args.resume, name="--out", resume_name="--resume")
    else:
        out = check_out_dir(
            DEFAULT_ROOT / study.name,
            journal=JOURNAL,
            resume=args.resume,
            parents=True,
            name="--out",
            resume_name="--resume",
        )
    window_start, window_note = study.metrics_window
    backend = None
    res = None
    with stop_signals() as received:
        try:
            if scheduler is not None:
                from mpadrc.campaign import DaskBackend

                backend = DaskBackend(scheduler)  # connect (or fail with one line) before creating any file

            # create the folder and take its lock (another campaign in it, or a folder that cannot be written,
            # is one line and exit 2, before the first line of a campaign)
            def announce(resumed: int, total: int) -> None:  # the journal is read and checked: the first line
                # one line, whatever follows: the metrics window is said on it when it is not the scenario's
                window = (
                    f"; metrics from {window_start:g} s = duration/5 (the runs are not longer than the scenario's "
                    f"transient_s = {study.scenario.transient_s:g} s)"
                    if window_note
                    else ""
                )
                print(
                    f"mpadrc sweep: {'resuming' if args.resume else 'writing'} campaign {study.name!r} in {out}/"
                    + window,
                    file=sys.stderr,
                    flush=True,
                )

            with lock_folder(out, name="--out"):
                res = run_campaign(
                    study,
                    workers=workers,
                    backend=backend,
                    out=out,
                    resume=args.resume,
                    progress=not args.no_progress,
                    announce=announce,
                )
                files = list(res.files)
                if not args.no_plots and res.records:
                    from mpadrc.plants.units import plant_units
                    from mpadrc.plotting.campaign import save_campaign_figures

                    scen = study.scenario
                    units = dict(zip(scen.axis_names, plant_units(scen.built_plant, scen.n), strict=True))
                    files += save_campaign_figures(res, Path(out), units=units)
                    object.__setattr__(res, "files", tuple(files))
        except KeyboardInterrupt as exc:  # SIGINT or SIGTERM (mpadrc._procs.Interrupted)
            return _stopped(exc, res, out, args)
        except WorkerLost as exc:
            if received:  # a stop signal killed the workers first (sent to the whole process group)
                return _stopped(exc, res, out, args, signum=received[0])
            part = getattr(exc, "partial_result", None)
            kept = len(part.records) if part is not None else count_records(out / JOURNAL)
            return _failed(str(exc), kept, study.total_runs, out, args)
        except OSError as exc:  # a full disk, an I/O error: the journal keeps complete lines only
            where = f" ({exc.filename})" if exc.filename else ""
            return _failed(f"{exc.strerror or exc}{where}", count_records(out / JOURNAL), study.total_runs, out, args)
        finally:
            if backend is not None:
                backend.close()
            stop_children()  # nothing this command started outlives it
    if args.json:
        d = res.summary_dict()
        d["files"] = [str(p) for p in files]
        d["metrics_window"] = {"start_s": window_start, "note": window_note}
        from mpadrc.campaign.store import json_clean

        print(json.dumps(json_clean(d), allow_nan=False))
    else:
        plant = study.scenario.plant()
        print(_table(res, units=getattr(plant, "axis_units", None)))
    return 0


def _failed(why: str, kept: int, total: int, out: Path, args) -> int:
    """The one line of a campaign that cannot go on (a lost worker or scheduler, a full disk): exit 3."""
    print(
        f"mpadrc sweep: error: {why}; {kept} of {total} runs are kept in {out}/; continue with: "
        f"{_resume_command(args, out)}",
        file=sys.stderr,
        flush=True,
    )
    return 3


def _stopped(exc: BaseException, res, out: Path, args, signum: int | None = None) -> int:
    """The one line of a stopped sweep and its exit code (128 + the signal)."""
    import signal

    part = getattr(exc, "partial_result", None) or res
    done = f"{len(part.records)} of {part.runs_total} runs are" if part is not None else "every finished run is"
    signum = getattr(exc, "signum", signal.SIGINT) if signum is None else signum
    print(
        f"mpadrc sweep: stopped by {signal.Signals(signum).name}; {done} kept in {out}/; "
        f"continue with: {_resume_command(args, out)}",
        file=sys.stderr,
        flush=True,
    )
    return 128 + signum
