"""``mpadrc report``: build a study report (default: the bundled paper study into ``./reports/paper/``).

Stopping: SIGINT (Ctrl-C) and SIGTERM stop the build, remove its temporary folder, leave the previous report
(if any) as it was, and exit with 130 (SIGINT) or 143 (SIGTERM); a second signal stops at once.  What a killed
build leaves (SIGKILL) is removed by the next build to the same folder.
"""

from __future__ import annotations

import argparse
import signal
import sys

from mpadrc.errors import InputError

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "report",
        help="build a report (HTML, Markdown, figures, data) from a study file",
        description="Compute every section of a study (plant, ESO, Theorem 1, exact loop, simulations, the "
        "paper's claims) and write index.html, report.md, PNG/SVG figures and CSV/JSON data into a folder. "
        "Without arguments: the bundled paper study into ./reports/paper/ (under the current directory).",
    )
    p.add_argument("--study", help="study TOML file or a bundled study name (paper, two-link-arm); default: paper")
    p.add_argument(
        "--out", help="output folder (default ./reports/NAME, NAME the study file's stem); replaced atomically"
    )
    p.add_argument(
        "--plant",
        help="replace every scenario's plant: a NAME of mpadrc.plants.available(), "
        "FILE.py:FUNCTION (relative to the current folder) or MODULE:FUNCTION",
    )
    p.add_argument("--params", help="the plant's parameter set (with --plant, or replacing the scenarios' own)")
    p.add_argument("--quick", action="store_true", help="use the study's [quick] sizes (tests, CI)")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar on stderr")
    return p


def run(args: argparse.Namespace) -> int:
    from mpadrc.config import check_out_dir
    from mpadrc.report import build_report, load_report_study
    from mpadrc.report.build import REPORT_MARKER
    from mpadrc.report.study import default_out

    try:
        study = load_report_study(args.study, plant=args.plant, params=args.params)  # every key validated first
    except InputError as exc:  # the library names its arguments; the command names its flags
        msg = str(exc)
        if msg.startswith("study file not found"):
            raise InputError(f"--study: {msg}") from None
        for arg in ("plant", "params"):
            if msg.startswith(f"{arg}: "):
                raise InputError(f"--{msg}") from None
        raise
    if args.out:
        out = check_out_dir(args.out, replaces=REPORT_MARKER, name="--out")
    else:
        out = default_out(study)
        out.parent.mkdir(exist_ok=True)  # ./reports: the default's parent is made, a given --out's never
        out = check_out_dir(out, replaces=REPORT_MARKER, name="--out")
    from mpadrc._procs import exit_code, stop_children, stop_signals

    with stop_signals():
        try:
            res = build_report(study, out, quick=args.quick, progress=args.progress)
        except KeyboardInterrupt as exc:  # SIGINT or SIGTERM (mpadrc._procs.Interrupted)
            name = signal.Signals(getattr(exc, "signum", signal.SIGINT)).name
            kept = (
                f"the previous report in {out} is unchanged"
                if (out / "report.json").is_file()
                else f"nothing was written to {out}"
            )
            print(  # (build_report has ended the progress bar's line)
                f"mpadrc report: stopped by {name}; {kept}; run the same command again to build it",
                file=sys.stderr,
                flush=True,
            )
            return exit_code(exc)
        finally:
            stop_children()  # the figure and prefetch processes: nothing this command started outlives it
    print(
        f"report: {res.folder / 'index.html'}  (and report.md; compute {res.compute_s:.1f} s, "
        f"write {res.write_s:.1f} s)"
    )
    return 0
