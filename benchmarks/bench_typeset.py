"""Benchmark: the report's maths typesetting beside the standard tools it stands in for.

Run ``python benchmarks/bench_typeset.py [--repeats 7] [--figures 7] [--fresh 3]``.

Issue 20 asks that home-made machinery be kept only where a benchmark or a missing feature says why.  Two
pieces typeset the report's mathematics:

* :func:`mpadrc.report.writer.typeset`: the plain-text mathematics of the sections (``s^3 I + c0 B beta0
  (sI + pI)^2``, ``1.082e+09``, ``beta0_i = k/B_ii``), written inside prose, table cells and captions, set as
  HTML (Greek letters, ``<sub>``/``<sup>``, operators) for ``index.html``; ``report.md`` keeps the plain text.
  The standard route would be LaTeX from sympy (``sympy.latex`` of ``parse_expr``), drawn by matplotlib's
  mathtext as one image per formula (or by MathJax in the page, which then carries MathJax: the page needs no
  network).
* :class:`mpadrc.plotting.style.UnicodeLogFormatter`: log-axis tick labels as Unicode text (``10⁵``,
  ``2×10³``) instead of matplotlib's default ``LogFormatterSciNotation``, whose labels are mathtext
  (``$\\mathdefault{10^{5}}$``).

1. The corpus: every string ``index.html`` typesets (paragraphs, captions, column heads, cells, notes) of the
   committed reports ``reports/*/report.json``; how many ``typeset`` changes; its cost per report beside
   ``html.escape`` of the same strings (the floor: a page without typesetting).  Median and range of
   ``--repeats`` repeats.
2. The forms the sections write (the cases of ``tests/report/test_typeset.py``, each looked up in the corpus):
   ``typeset``'s output beside sympy's LaTeX (``parse_expr`` with implicit multiplication, ``^`` as power,
   ``=`` as an equation, every name a plain Symbol: the most favourable setup) and the cost of each route, with
   the mathtext drawing of sympy's LaTeX to SVG; and the size of the offline MathJax the ``docs`` extra ships.
3. Figures: a Bode-like figure (two log-log axes) drawn to PNG and SVG with the default mathtext tick labels
   and with ``UnicodeLogFormatter``, **alternating**, ``--figures`` repeats each in this process (mathtext's
   parser warm) and, ``--fresh`` rounds, as the first figure of a fresh process (cold, as in each of the
   report's figure processes); and the labels of both formatters for a range of ticks beside an independent
   spelling of the same number.

The load average is printed before and after (2 shared cores: compare only figures of the same run).
"""

from __future__ import annotations

import argparse
import html
import io
import json
import os
import platform
import re
import statistics
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from _child import per_call

ROOT = Path(__file__).resolve().parents[1]

#: The forms of tests/report/test_typeset.py (what the sections write), with the HTML they must become.
FORMS: tuple[tuple[str, str], ...] = (
    ("s^3 I + c0 B beta0 (sI + pI)^2", "s<sup>3</sup> I + c<sub>0</sub> B β<sub>0</sub> (sI + pI)<sup>2</sup>"),
    ("c0 = (1 + (omega/omega0)^2)^(-3/2)", "c<sub>0</sub> = (1 + (ω/ω<sub>0</sub>)<sup>2</sup>)<sup>−3/2</sup>"),
    ("sigma_m(c0 B beta0) >> M0", "σ<sub>m</sub>(c<sub>0</sub> B β<sub>0</sub>) ≫ M<sub>0</sub>"),
    ("B = M^-1, J_u^T", "B = M<sup>−1</sup>, J<sub>u</sub><sup>T</sup>"),
    ("beta0_i = k/B_ii", "β<sub>0,i</sub> = k/B<sub>ii</sub>"),
    ("1.082e+09, 7.02e-16, -0.861, -Lambda", "1.082×10<sup>9</sup>, 7.02×10<sup>−16</sup>, −0.861, −Λ"),
    ("Ts = 2e-07 s, 3 x 3, a <= b", "T<sub>s</sub> = 2×10<sup>−7</sup> s, 3 × 3, a ≤ b"),
    ("l**2*m*cos(beta)**2/4", "l<sup>2</sup>·m·cos(β)<sup>2</sup>/4"),
)


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _spread(values: list[float], scale: float = 1e3, fmt: str = ".2f") -> str:
    v = [x * scale for x in values]
    return f"{statistics.median(v):{fmt}} ({min(v):{fmt}}-{max(v):{fmt}})"


# ---------------------------------------------------------------------------- 1. the corpus
def _strings(node: dict[str, Any]) -> Iterator[str]:
    from mpadrc.report.results import fmt

    yield from node.get("paragraphs", ())
    for t in node.get("tables", ()):
        yield t["caption"]
        yield from t["columns"]
        for row in t["rows"]:
            for v in row:
                if not (isinstance(v, str) and v.startswith("#")):  # an anchor: a link, not typeset
                    yield fmt(v)
        if t.get("note"):
            yield t["note"]
    for f in node.get("figures", ()):
        yield f["caption"]
    for sub in node.get("subsections", ()):
        yield from _strings(sub)


def corpus() -> dict[str, list[str]]:
    """Every string ``index.html`` typesets, per committed report."""
    out = {}
    for path in sorted(ROOT.glob("reports/*/report.json")):
        doc = json.loads(path.read_text())
        desc = doc["meta"].get("config", {}).get("study", {}).get("description", "")
        out[path.parent.name] = [desc, *(s for sec in doc["sections"] for s in _strings(sec))]
    return out


def part1(texts: dict[str, list[str]], repeats: int) -> dict[str, int]:
    """Prints the table; returns the number of strings typeset changes, per report."""
    from mpadrc.report.writer import typeset

    counts = {}
    print(f"{'report':14} {'strings':>8} {'changed':>8} {'chars':>9}  {'typeset, ms':>22}  {'html.escape, ms':>20}")
    for name, strings in texts.items():
        changed = counts[name] = sum(typeset(s) != html.escape(s, quote=False) for s in strings)
        ours = per_call(lambda s=strings: [typeset(x) for x in s], repeats)
        floor = per_call(lambda s=strings: [html.escape(x, quote=False) for x in s], repeats)
        print(
            f"{name:14} {len(strings):8} {changed:8} {sum(map(len, strings)):9,}  {_spread(ours):>22}  "
            f"{_spread(floor):>20}"
        )
    return counts


# ---------------------------------------------------------------------------- 2. the forms, three routes
def _sympy_latex(text: str) -> str:
    """sympy's LaTeX of ``text`` parsed as favourably as sympy allows (every name a Symbol, written order kept)."""
    import sympy as sp
    from sympy.parsing.sympy_parser import (
        convert_equals_signs,
        convert_xor,
        implicit_multiplication,
        parse_expr,
        standard_transformations,
    )

    names = {n: sp.Symbol(n) for n in re.findall(r"\b[A-Za-z_]\w*\b", text) if n not in ("cos", "sin")}
    rules = (*standard_transformations, implicit_multiplication, convert_xor, convert_equals_signs)
    expr = parse_expr(text, local_dict=names, transformations=rules, evaluate=False)
    return sp.latex(expr, order="none")


def _mathtext_svg(latex: str) -> None:
    from matplotlib import mathtext

    mathtext.math_to_image(f"${latex}$", io.BytesIO(), format="svg")


def part2(texts: dict[str, list[str]], repeats: int, changed: dict[str, int]) -> None:
    from mpadrc.report.writer import typeset

    everything = "\n".join(s for v in texts.values() for s in v)
    t_ours, t_sympy, t_draw = [], [], []
    for plain, want in FORMS:
        got = typeset(plain)
        t_ours.append(statistics.median(per_call(lambda p=plain: typeset(p), repeats)))
        try:
            latex = _sympy_latex(plain)
        except Exception as exc:  # noqa: BLE001  (sympy's parse errors are of many types: each is the finding)
            latex = f"FAILS: {type(exc).__name__}: {str(exc).splitlines()[0][:70]}"
        else:
            t_sympy.append(statistics.median(per_call(lambda p=plain: _sympy_latex(p), repeats)))
            try:
                t_draw.append(statistics.median(per_call(lambda x=latex: _mathtext_svg(x), max(3, repeats // 2))))
            except ValueError as exc:  # mathtext refuses what it cannot parse
                latex += f"  [mathtext FAILS: {str(exc).splitlines()[0][:50]}]"
        found = "in the reports" if plain in everything else "not verbatim in the reports"
        print(f"* {plain!r} ({found})\n    typeset:  {got}  [{'as pinned' if got == want else 'DIFFERS'}]")
        print(f"    sympy:    {latex}")
    print(
        f"cost per form: typeset {_spread(t_ours, 1e6, '.1f')} us; sympy parse + latex {_spread(t_sympy, 1e3)} ms "
        f"({len(t_sympy)} of {len(FORMS)} forms parse); mathtext to SVG {_spread(t_draw, 1e3)} ms a formula"
    )
    draw = statistics.median(t_draw)
    print(
        "  one mathtext image per changed string (at least one formula each) would cost about "
        + ", ".join(f"{n * draw:.0f} s for {name} ({n} strings)" for name, n in changed.items())
    )
    try:
        from importlib.metadata import distribution

        js = Path(str(distribution("sphinx-mathjax-offline").locate_file("sphinx-mathjax-offline/static/mathjax")))
        size = sum(p.stat().st_size for p in js.rglob("*") if p.is_file())
        one = (js / "tex-svg.js").stat().st_size
        print(
            f"offline MathJax (sphinx-mathjax-offline, the docs extra): {size / 2**20:.1f} MiB in all, "
            f"tex-svg.js alone {one / 2**20:.2f} MiB (beside index.html's own size: see reports/*/index.html)"
        )
    except Exception:  # noqa: BLE001  (not installed: nothing to report)
        print("offline MathJax: sphinx-mathjax-offline not installed (the docs extra)")
    for p in sorted(ROOT.glob("reports/*/index.html")):
        print(f"  {p.parent.name}/index.html: {p.stat().st_size / 2**10:.0f} KiB")


# ---------------------------------------------------------------------------- 3. log-axis labels in figures
def _figure(unicode_labels: bool) -> Any:
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from mpadrc.plotting import style

    w = np.logspace(-1, 6, 400)
    with style.context():
        fig = Figure(figsize=(8, 5))
        FigureCanvasAgg(fig)
        a1, a2 = fig.subplots(2, 1, sharex=True)
        for k in range(3):
            a1.loglog(w, 1e3 / (1 + (w / 10 ** (k + 1)) ** 2), **style.line_style(k))
            a2.loglog(w, 1e-4 * w ** (0.5 + k / 4), **style.line_style(k))
        a1.set_ylabel("gain")
        a2.set_xlabel("omega, rad/s")
        if unicode_labels:
            style.finish(fig)
        else:  # finish() without the formatter swap: the tick sizes only
            for ax in fig.get_axes():
                ax.tick_params(which="major", labelsize=style.TICK_PT)
                ax.tick_params(which="minor", labelsize=style.TICK_PT - 1)
    return fig


def _draw(unicode_labels: bool, fmt: str) -> float:
    """Seconds to build and save the figure, SVG text as text as the report writes it (``svg.fonttype``)."""
    from matplotlib import rc_context

    t = time.perf_counter()
    with rc_context({"svg.fonttype": "none"}):
        fig = _figure(unicode_labels)
        fig.savefig(io.BytesIO(), format=fmt, dpi=100)
    return time.perf_counter() - t


def _expected(x: float) -> str:
    """An independent spelling of a log tick: mantissa×10 to the exponent, in Unicode."""
    sup = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
    sign = "−" if x < 0 else ""
    m, e = f"{abs(x):.0e}".split("e")
    exp = str(int(e)).translate(sup)
    return f"{sign}10{exp}" if m == "1" else f"{sign}{m}×10{exp}"


def part3(rounds: int) -> None:
    from matplotlib.ticker import LogFormatterSciNotation

    from mpadrc.plotting.style import UnicodeLogFormatter

    for fmt in ("png", "svg"):
        _draw(True, fmt), _draw(False, fmt)  # warm-up: fonts, mathtext's parser
        on, off = [], []
        for r in range(rounds):
            for uni in (True, False) if r % 2 == 0 else (False, True):
                (on if uni else off).append(_draw(uni, fmt))
        print(
            f"  {fmt}: Unicode labels {_spread(on, 1e3, '.0f')} ms, mathtext labels {_spread(off, 1e3, '.0f')} ms; "
            f"mathtext / Unicode {statistics.median(off) / statistics.median(on):.2f}x"
        )
    ticks = [1e-3, 1e-1, 1.0, 10.0, 1e5, 2e3, 5e-4, -1e-3, -1e2]
    uni, std = UnicodeLogFormatter(labelOnlyBase=False), LogFormatterSciNotation(labelOnlyBase=False)
    bad = [x for x in ticks if uni(x) != _expected(x)]
    print(
        "  labels (Unicode | mathtext | expected): " + "; ".join(f"{uni(x)} | {std(x)} | {_expected(x)}" for x in ticks)
    )
    print(f"  Unicode labels that differ from the expected spelling: {bad or 'none'}")


def fresh(rounds: int) -> None:
    """The first figure of a fresh process (the report draws in worker processes): mathtext's parser starts cold."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from _child import run_json_child

    got: dict[bool, list[float]] = {True: [], False: []}
    for r in range(rounds):
        for uni in (True, False) if r % 2 == 0 else (False, True):
            env = dict(os.environ, PYTHONWARNINGS="ignore")
            got[uni].append(run_json_child([__file__, "--child-figure", str(int(uni))], env)["first"])
    on, off = got[True], got[False]
    print(
        f"  first png of a fresh process: Unicode labels {_spread(on, 1e3, '.0f')} ms, mathtext labels "
        f"{_spread(off, 1e3, '.0f')} ms; mathtext / Unicode {statistics.median(off) / statistics.median(on):.2f}x"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--figures", type=int, default=7, help="alternating figure drawings per label kind and format")
    ap.add_argument("--fresh", type=int, default=3, help="rounds of fresh processes drawing one figure (0: skip)")
    ap.add_argument("--child-figure", type=int, choices=(0, 1), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child_figure is not None:
        print(json.dumps({"first": _draw(bool(args.child_figure), "png")}))
        return
    import matplotlib
    import sympy

    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}, "
        f"sympy {sympy.__version__}, matplotlib {matplotlib.__version__}"
    )
    print(f"load before: {_load()}")
    texts = corpus()
    print("\n1. the strings index.html typesets (reports/*/report.json):")
    changed = part1(texts, args.repeats)
    print(f"\n2. the forms the sections write, three routes (load {_load()}):")
    part2(texts, args.repeats, changed)
    print(f"\n3. log-axis tick labels, a 2-axes log-log figure drawn {args.figures} times each (load {_load()}):")
    part3(args.figures)
    if args.fresh:
        fresh(args.fresh)
    print(f"load after: {_load()}")


if __name__ == "__main__":
    main()
