"""Write a :class:`~mpadrc.report.results.StudyResults` into a folder: ``index.html`` (opens offline, figures as
files beside it), ``report.md`` (renders on a code-hosting site), every figure as PNG and SVG under
``figures/``, the numbers behind every table (CSV) and figure (JSON) under ``data/``, ``report.json`` (metadata
and every table) and ``study.toml`` (the study file as used).

Figures are drawn by :func:`mpadrc.plotting.report.draw` on :class:`matplotlib.figure.Figure` objects (no
pyplot state).

The HTML page is typeset for reading and needs no network: the plain-text mathematics of the sections
(``s^3 I + c0 B beta0 (sI + pI)^2``) is set with Greek letters, sub- and superscripts and proper operators
(:func:`typeset`); every table sits in a horizontal-scroll wrapper with a sticky first column, so a wide table
never widens the page.  ``report.md`` keeps the plain form, which reads as it is on a code-hosting site.

Why :func:`typeset` and not LaTeX from sympy drawn by matplotlib's mathtext or by MathJax (issue 20; measured in
``benchmarks/bench_typeset.py``, figures in ``benchmarks/README.md``): the sections write mathematics as plain
text inside prose, without delimiters; even given each formula alone, every name a plain symbol, sympy's parser
refuses 3 of the 8 forms of ``tests/report/test_typeset.py`` and sets ``pI`` as π and ``1.082e+09`` as
1082000000.0; a mathtext image costs 30-60 ms a formula (30-65 s for the paper's report, whose every string
:func:`typeset` sets in 0.1-0.2 s); MathJax would add 2 MiB of script to every offline report folder.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import csv
import dataclasses
import html
import json
import logging
import math
import multiprocessing
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from mpadrc.errors import InputError
from mpadrc.report.results import FigureData, SectionResult, StudyResults, Subsection, Table, fmt, slug

__all__ = ["write_report", "to_jsonable", "typeset", "REPORT_FILES"]

#: Files every report folder holds (besides figures/ and data/).
REPORT_FILES: tuple[str, ...] = ("index.html", "report.md", "report.json", "study.toml")

#: PNG resolution: 96 dpi shows a PNG at the size its SVG is shown (1 pt = 4/3 CSS px)
PNG_DPI = 96
#: significant digits of the numbers saved behind figures (tables keep full precision)
FIGURE_DIGITS = 6


def to_jsonable(obj: Any, digits: int | None = None) -> Any:
    """Numbers, arrays (complex as ``{"re": [...], "im": [...]}``), mappings, dataclasses (or their
    ``as_dict()``) as JSON-ready values; non-finite floats become None; with ``digits``, floats are rounded
    to that many significant digits (figure data: the precision they are drawn at)."""

    def rec(o: Any) -> Any:
        return to_jsonable(o, digits)

    if hasattr(obj, "as_dict") and callable(obj.as_dict):
        return rec(obj.as_dict())
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: rec(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, Mapping):
        return {(k if isinstance(k, str) else str(k)): rec(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        if np.iscomplexobj(obj):
            return {"re": rec(obj.real), "im": rec(obj.imag)}
        return rec(obj.tolist())
    if isinstance(obj, (list, tuple)):
        return [rec(v) for v in obj]
    if isinstance(obj, (complex, np.complexfloating)):
        return {"re": rec(obj.real), "im": rec(obj.imag)}
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        if not math.isfinite(x):
            return None
        return float(f"{x:.{digits}g}") if digits else x
    if obj is None or isinstance(obj, str):
        return obj
    return str(obj)


def _csv(table: Table, path: Path) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(table.columns)
        for r in table.rows:
            w.writerow(["" if v is None else (repr(float(v)) if isinstance(v, (float, np.floating)) else v) for v in r])


def _md_cell(v: Any, anchors: Mapping[str, str]) -> str:
    if isinstance(v, str) and v.startswith("#") and v[1:] in anchors:
        return f"[{anchors[v[1:]]}]({v})"
    return fmt(v).replace("|", "\\|").replace("\n", " ")


def _md_head(c: str) -> str:
    """A column head as a Markdown table cell: ``|`` escaped (``max |error|``), so the head row has one cell per
    column."""
    return c.replace("|", "\\|").replace("\n", " ")


def _html_cell(v: Any, anchors: Mapping[str, str]) -> str:
    if isinstance(v, str) and v.startswith("#") and v[1:] in anchors:
        return f'<a href="{html.escape(v)}">{html.escape(anchors[v[1:]])}</a>'
    return typeset(fmt(v))


_GREEK = {
    "alpha": "α",
    "beta": "β",
    "gamma": "γ",
    "delta": "δ",
    "epsilon": "ε",
    "zeta": "ζ",
    "theta": "θ",
    "lambda": "λ",
    "Lambda": "Λ",
    "mu": "μ",
    "pi": "π",
    "rho": "ρ",
    "sigma": "σ",
    "tau": "τ",
    "phi": "φ",
    "omega": "ω",
    "Omega": "Ω",
    "Delta": "Δ",
}
_G = "|".join(_GREEK)
#: (pattern, replacement) applied in order to HTML-escaped text outside code spans
_RULES: tuple[tuple[re.Pattern[str], Any], ...] = (
    # operators (on escaped text: > is &gt;)
    (re.compile(r"&gt;&gt;"), "≫"),
    (re.compile(r"&lt;&lt;"), "≪"),
    (re.compile(r"&lt;="), "≤"),
    (re.compile(r"&gt;="), "≥"),
    (re.compile(r"!="), "≠"),
    (re.compile(r"\+/?-"), "±"),
    (re.compile(r"-&gt;"), "→"),
    (re.compile(r"(?<=\d) x (?=\d)"), " × "),
    # 1.082e+09 -> 1.082×10^9 (numbers as fmt writes them: a sign in the exponent)
    # (not inside a name such as the controller entry pd-1e-4)
    (
        re.compile(r"(?<![\w.])(?<!\w-)(\d+(?:\.\d+)?)e([+-])0*(\d+)\b"),
        lambda m: f"{m[1]}×10<sup>{'−' if m[2] == '-' else ''}{m[3]}</sup>",
    ),
    # Python/sympy powers and products as printed by sympy: l**2*m/4 -> l²·m/4
    (re.compile(r"(?<=[\w)])\*\*(\d+|\w)\b"), r"^\1"),
    (re.compile(r"(?<=[\w)])\*(?=[\w(])"), "·"),
    # superscripts: x^(a/b), x^-1, s^3, J^T
    (re.compile(r"(?<=[\w)])\^\(([^()]{1,12})\)"), lambda m: f"<sup>{m[1].replace('-', '−')}</sup>"),
    (re.compile(r"(?<=[\w)])\^(-?\w{1,3})\b"), lambda m: f"<sup>{m[1].replace('-', '−')}</sup>"),
    # sigma_max, sigma_m, N_beta, J_u: one-letter (or Greek) symbols with a short subscript
    (
        re.compile(rf"\b({_G}|[A-Za-z])_({_G}|max|min|[A-Za-z0-9]{{1,2}})\b"),
        lambda m: f"{_GREEK.get(m[1], m[1])}<sub>{_GREEK.get(m[2], m[2])}</sub>",
    ),
    # beta0_i: a Greek name with a numeric and an index subscript
    (re.compile(rf"(?<!\.)\b({_G})(\d)_([A-Za-z0-9]{{1,2}})\b"), lambda m: f"{_GREEK[m[1]]}<sub>{m[2]},{m[3]}</sub>"),
    # Greek names, with a numeric subscript: beta0, omega0, Lambda1
    (re.compile(rf"(?<!\.)\b({_G})(\d{{0,2}})\b"), lambda m: _GREEK[m[1]] + (f"<sub>{m[2]}</sub>" if m[2] else "")),
    # one-letter symbols with a numeric subscript (c0, A1, q0, m11) and the sample time Ts
    (re.compile(r"(?<!\.)\b([A-Za-z])(\d{1,2})\b"), r"\1<sub>\2</sub>"),
    (re.compile(r"\bTs\b"), "T<sub>s</sub>"),
    # a minus sign before a number
    (re.compile(r"(?<![\w.)\]])-(?=\d)"), "−"),
    (re.compile(r"(?<=[\s(=])-(?=[(A-Za-zα-ωΛΩΔ])"), "−"),
)


def typeset(text: str) -> str:
    """``text`` as HTML, its plain-text mathematics set in Unicode and ``<sub>``/``<sup>``.

    ``s^3 I + c0 B beta0 (sI + pI)^2`` becomes s<sup>3</sup> I + c<sub>0</sub> B β<sub>0</sub>
    (sI + pI)<sup>2</sup>; ``>>`` becomes ≫, ``1.5e+08`` becomes 1.5×10<sup>8</sup>, a leading ``-`` on a
    number a minus sign.  Identifiers joined by underscores (``sigma_Lambda1c0Bbeta0_M0``), dotted names and
    text in backticks (set as ``<code>``) are left as they are.

    Parameters
    ----------
    text : str
        Plain text (not yet HTML-escaped).

    Returns
    -------
    str
        Escaped HTML.
    """
    if text.count("`") % 2:  # an unpaired backtick opens no code span
        text = text.replace("`", "\u2018")
    out = []
    for k, part in enumerate(text.split("`")):
        if k % 2:
            out.append(f"<code>{html.escape(part)}</code>")
            continue
        part = html.escape(part, quote=False)
        for pat, rep in _RULES:
            part = pat.sub(rep, part)
        out.append(part)
    return "".join(out)


#: Keys of figure data that measure the machine, not the result (kept in report.json's meta instead).
_TIMING_KEYS = frozenset({"wall_s", "compile_s"})


def _checkout_root(folder: Path) -> str | None:
    """The git checkout that holds the report folder, as a path prefix (None outside one)."""
    import subprocess

    try:
        out = subprocess.run(
            ["git", "rev-parse", "--show-toplevel"], cwd=folder, capture_output=True, text=True, timeout=10
        )
    except (OSError, subprocess.SubprocessError):
        return None
    top = out.stdout.strip()
    return str(Path(top).resolve()) + os.sep if out.returncode == 0 and top else None


def _reproducible(obj: Any, root: str | None) -> Any:
    """Figure data without wall-clock timings and with checkout paths made relative.

    So that rebuilding the committed report on another machine changes a data file only when a
    result changed.
    """
    if isinstance(obj, dict):
        return {k: _reproducible(v, root) for k, v in obj.items() if k not in _TIMING_KEYS}
    if isinstance(obj, list):
        return [_reproducible(v, root) for v in obj]
    if root and isinstance(obj, str) and obj.startswith(root):
        return obj[len(root) :]
    return obj


def _front(results: StudyResults) -> list[tuple[str, str]]:
    m = results.meta
    rows = [
        ("package", f"mpadrc {m['version']}"),
        ("git commit", m.get("git_commit") or "none (not a git checkout)"),
        ("study file", f"{m['study_file']} (copied as study.toml)"),
        ("date", m["date"]),
        ("mode", "quick ([quick] sizes)" if m["quick"] else "full"),
        ("compute time", f"{m['compute_s']:.1f} s on {m['machine']}, Python {m['python']}"),
    ]
    if m.get("not_included"):
        rows.append(
            ("not in this build", ", ".join(m["not_included"]) + " (their library modules are not installed yet)")
        )
    return rows


def _markdown(results: StudyResults, figure_files: dict[str, str]) -> str:
    anchors = {s.anchor: s.heading for s in results.sections}
    out = [f"# {results.title}", ""]
    desc = results.meta.get("config", {}).get("study", {}).get("description", "")
    if desc:
        out += [desc, ""]
    out += ["| | |", "|---|---|"] + [f"| {k} | {v} |" for k, v in _front(results)] + [""]
    out += ["## Contents", ""]
    for s in results.sections:
        out += [f"- [{s.heading}](#{s.anchor})"]
        out += [f"  - [{s.subsection_heading(sub)}](#{slug(s.subsection_heading(sub))})" for sub in s.subsections]
    out += [""]
    for s in results.sections:
        out += [f"## {s.heading}", ""] + _md_body(s, anchors, figure_files)
        for sub in s.subsections:
            out += [f"### {s.subsection_heading(sub)}", ""] + _md_body(sub, anchors, figure_files)
    return "\n".join(out) + "\n"


def _md_body(s: SectionResult | Subsection, anchors: Mapping[str, str], figure_files: dict[str, str]) -> list[str]:
    """A section's or subsection's paragraphs, tables and figures as Markdown lines."""
    out: list[str] = []
    for p in s.paragraphs:
        out += [p, ""]
    for t in s.tables:
        out += [f"**Table `{t.id}`.** {t.caption} ([CSV](data/{t.id}.csv))", ""]
        out += ["| " + " | ".join(_md_head(c) for c in t.columns) + " |", "|" + "---|" * len(t.columns)]
        out += ["| " + " | ".join(_md_cell(v, anchors) for v in r) + " |" for r in t.rows]
        out += [""] + ([f"*{t.note}*", ""] if t.note else [])
    for f in s.figures:
        out += [
            f"![{f.id}]({figure_files[f.id]}.png)",
            "",
            f"*Figure `{f.id}`.* {f.caption} ([SVG]({figure_files[f.id]}.svg), [data](data/{f.id}.json))",
            "",
        ]
    return out


_CSS = """body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;line-height:1.45;
color:#111}h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc}
.table-scroll{overflow-x:auto;max-width:100%;margin:.2em 0 1em}
table{border-collapse:separate;border-spacing:0;font-size:.82em;font-variant-numeric:tabular-nums}
td,th{border-right:1px solid #bbb;border-bottom:1px solid #bbb;padding:2px 6px;vertical-align:top;background:#fff}
tr:first-child>*{border-top:1px solid #bbb}tr>:first-child{border-left:1px solid #bbb;position:sticky;left:0;
z-index:1}th{background:#eee;text-align:left}tr>td:first-child{background:#f7f7f7}
.caption{font-weight:600;font-size:.9em;margin-top:1em}figure{margin:1.2em 0}img{max-width:100%;height:auto}
figcaption{font-size:.9em;color:#333}.note{font-size:.85em;color:#444}sub,sup{font-size:.72em;line-height:0}
code{font-size:.92em;background:#f3f3f3;padding:0 .2em}"""


def _html(results: StudyResults, figure_files: dict[str, str]) -> str:
    anchors = {s.anchor: s.heading for s in results.sections}
    e = html.escape
    out = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{e(results.title)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>{e(results.title)}</h1>",
    ]
    desc = results.meta.get("config", {}).get("study", {}).get("description", "")
    if desc:
        out.append(f"<p>{typeset(desc)}</p>")
    out += ['<div class="table-scroll"><table id="table-front">']
    out += [f"<tr><th>{e(k)}</th><td>{e(v)}</td></tr>" for k, v in _front(results)]
    out += ["</table></div>", "<h2>Contents</h2><ul>"]
    for s in results.sections:
        subs = [s.subsection_heading(sub) for sub in s.subsections]
        inner = ("<ul>" + "".join(f'<li><a href="#{slug(h)}">{e(h)}</a></li>' for h in subs) + "</ul>") if subs else ""
        out.append(f'<li><a href="#{s.anchor}">{e(s.heading)}</a>{inner}</li>')
    out += ["</ul>"]
    for s in results.sections:
        out.append(f'<h2 id="{s.anchor}">{e(s.heading)}</h2>')
        out += _html_body(s, anchors, figure_files)
        for sub in s.subsections:
            head = s.subsection_heading(sub)
            out.append(f'<h3 id="{slug(head)}">{e(head)}</h3>')
            out += _html_body(sub, anchors, figure_files)
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def _html_body(s: SectionResult | Subsection, anchors: Mapping[str, str], figure_files: dict[str, str]) -> list[str]:
    """A section's or subsection's paragraphs, tables and figures as HTML lines (typeset; every table in a
    horizontal-scroll wrapper with its caption above it, outside the scroll)."""
    e = html.escape
    out = [f"<p>{typeset(p)}</p>" for p in s.paragraphs]
    for t in s.tables:
        out.append(
            f'<div class="caption" id="caption-{e(t.id)}">Table <code>{e(t.id)}</code>. '
            f'{typeset(t.caption)} (<a href="data/{e(t.id)}.csv">CSV</a>)</div>'
        )
        out.append(f'<div class="table-scroll"><table id="table-{e(t.id)}" aria-describedby="caption-{e(t.id)}">')
        out.append("<tr>" + "".join(f"<th>{typeset(c)}</th>" for c in t.columns) + "</tr>")
        out += ["<tr>" + "".join(f"<td>{_html_cell(v, anchors)}</td>" for v in r) + "</tr>" for r in t.rows]
        out.append("</table></div>")
        if t.note:
            out.append(f'<p class="note">{typeset(t.note)}</p>')
    for f in s.figures:
        base = figure_files[f.id]
        out.append(
            f'<figure id="figure-{e(f.id)}"><img src="{e(base)}.svg" alt="{e(f.id)}">'
            f"<figcaption>Figure <code>{e(f.id)}</code>. {typeset(f.caption)} "
            f'(<a href="{e(base)}.png">PNG</a>, '
            f'<a href="data/{e(f.id)}.json">data</a>)</figcaption></figure>'
        )
    return out


def _draw_files(kind: str, data: Mapping[str, Any], folder: str, fid: str) -> str:
    """Draw one figure and save it as PNG and SVG (runs in a worker process too)."""
    from matplotlib import rc_context

    from mpadrc.plotting.report import draw

    with _quiet_matplotlib(), rc_context({"svg.fonttype": "none", "svg.hashsalt": fid}):
        fig = draw(kind, data)
        base = f"figures/{fid}"
        fig.savefig(Path(folder) / f"{base}.png", dpi=PNG_DPI, metadata={"Software": None})
        fig.set_layout_engine("none")  # keep the layout just computed: the SVG does not redo it
        fig.savefig(Path(folder) / f"{base}.svg", dpi=PNG_DPI, metadata={"Date": None})
    return base


def _figures(figs: list[FigureData], folder: Path, progress: Any, workers: int) -> dict[str, str]:
    """Draw every figure, in ``workers`` processes when more than one (figures are independent)."""
    out: dict[str, str] = {}
    if workers > 1 and len(figs) > 1:
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        from mpadrc._procs import child_init  # ignores SIGINT, dies with this process however it dies

        pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=workers, mp_context=ctx, initializer=child_init, initargs=(os.getpid(),)
        )
        try:
            futs = {pool.submit(_draw_files, f.kind, dict(f.data), str(folder), f.id): f for f in figs}
            for fut in concurrent.futures.as_completed(futs):
                f = futs[fut]
                out[f.id] = fut.result()
                if progress is not None:
                    progress.stage(f"figure {f.id}")
        except BaseException:  # interrupted or failed: draw no more figures, do not wait for the ones in hand
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown()
        return out
    for f in figs:
        if progress is not None:
            progress.stage(f"figure {f.id}")
        out[f.id] = _draw_files(f.kind, f.data, str(folder), f.id)
    return out


@contextlib.contextmanager
def _quiet_matplotlib():
    """Silence matplotlib's log notes (e.g. equal-aspect limit adjustments) while drawing."""
    log = logging.getLogger("matplotlib")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(level)


def write_report(results: StudyResults, folder: str | Path, progress: Any = None, workers: int | None = None) -> Path:
    """Write every file of the report of ``results`` (:func:`compute_study`) into ``folder`` (created; must
    not exist or be empty); ``progress``, if given, is told each stage (``progress.stage(label)``).

    ``workers`` processes draw the figures (default: up to 2, the CPU count permitting; 1 draws in-process).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if any(folder.iterdir()):
        raise InputError(f"report folder is not empty: {folder}")
    (folder / "figures").mkdir()
    (folder / "data").mkdir()
    workers = min(2, os.cpu_count() or 1) if workers is None else max(1, int(workers))
    figs = [f for s in results.sections for f in s.all_figures]
    figure_files = _figures(figs, folder, progress, workers)
    root = _checkout_root(folder)
    for s in results.sections:
        for t in s.all_tables:
            _csv(t, folder / "data" / f"{t.id}.csv")
        for f in s.all_figures:
            (folder / "data" / f"{f.id}.json").write_text(
                json.dumps(
                    {
                        "id": f.id,
                        "caption": f.caption,
                        "kind": f.kind,
                        "data": _reproducible(to_jsonable(f.saved_data(), FIGURE_DIGITS), root),
                    },
                    allow_nan=False,
                    separators=(",", ":"),
                )
            )
    meta = {k: v for k, v in results.meta.items() if k != "study_text"}

    def body(s: SectionResult | Subsection) -> dict[str, Any]:
        return {
            "paragraphs": list(s.paragraphs),
            "tables": [to_jsonable(t.as_dict()) for t in s.tables],
            "figures": [
                {
                    "id": f.id,
                    "caption": f.caption,
                    "files": [f"{figure_files[f.id]}.png", f"{figure_files[f.id]}.svg"],
                    "data": f"data/{f.id}.json",
                }
                for f in s.figures
            ],
        }

    doc = {
        "title": results.title,
        "meta": to_jsonable(meta),
        "sections": [
            {
                "number": s.number,
                "key": s.key,
                "heading": s.heading,
                "anchor": s.anchor,
                **body(s),
                "subsections": [
                    {
                        "key": sub.key,
                        "heading": s.subsection_heading(sub),
                        "anchor": slug(s.subsection_heading(sub)),
                        **body(sub),
                    }
                    for sub in s.subsections
                ],
            }
            for s in results.sections
        ],
    }
    (folder / "report.json").write_text(json.dumps(doc, indent=1, allow_nan=False))
    (folder / "study.toml").write_text(results.meta.get("study_text", ""))
    (folder / "report.md").write_text(_markdown(results, figure_files))
    (folder / "index.html").write_text(_html(results, figure_files))
    return folder
