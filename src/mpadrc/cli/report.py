"""``mpadrc report``: build a study report (default: the paper study ``analysis/paper.toml`` into
``reports/paper/``)."""

from __future__ import annotations

import argparse

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "report",
        help="build a report (HTML, Markdown, figures, data) from a study file",
        description="Compute every section of a study (plant, ESO, Theorem 1, exact loop, simulations, the "
        "paper's claims) and write index.html, report.md, PNG/SVG figures and CSV/JSON data into a folder. "
        "Without arguments: analysis/paper.toml into reports/paper/.",
    )
    p.add_argument("--study", help="study TOML file (default: the paper study analysis/paper.toml)")
    p.add_argument("--out", help="output folder (default reports/paper); replaced atomically")
    p.add_argument("--quick", action="store_true", help="use the study's [quick] sizes (tests, CI)")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar on stderr")
    return p


def run(args: argparse.Namespace) -> int:
    from mpadrc.report import DEFAULT_OUT, build_report, check_out_dir, load_study

    study = load_study(args.study)  # validates every key before anything is computed
    out = check_out_dir(args.out if args.out else DEFAULT_OUT)
    res = build_report(study, out, quick=args.quick, progress=args.progress)
    print(f"report: {res.folder / 'index.html'}  (and report.md; compute {res.compute_s:.1f} s, "
          f"write {res.write_s:.1f} s)")
    return 0
