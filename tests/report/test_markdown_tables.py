"""The Markdown report's tables are tables: every row, the head included, has one cell per column.

A ``|`` inside a cell (``max |error| (rad)``, ``c0 = |H|``) must be escaped, or GitHub-flavoured Markdown splits
the cell and the table is not rendered.  Judged on the writer's own output and on the committed reports.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from mpadrc.report.results import SectionResult, Table
from mpadrc.report.writer import _md_body

ROOT = Path(__file__).resolve().parents[2]


def _cells(line: str) -> int:
    """Cells of a Markdown table row (pipes not escaped by a backslash separate them)."""
    return len(re.split(r"(?<!\\)\|", line.strip())) - 2


def _tables(lines: list[str]) -> list[list[str]]:
    out, cur = [], []
    for ln in lines:
        if ln.startswith("|"):
            cur.append(ln)
        elif cur:
            out.append(cur)
            cur = []
    return out + ([cur] if cur else [])


def test_a_pipe_in_a_head_or_a_cell_is_escaped():
    t = Table("t", "caption", ("max |error| (rad) x", "c0 = |H|", "plain"), (("a|b", 1.0, None),))
    sec = SectionResult(1, "k", "K", (), (t,), ())
    (table,) = _tables(_md_body(sec, {}, {}))
    assert [_cells(ln) for ln in table] == [3, 3, 3]
    assert "max \\|error\\| (rad) x" in table[0]


@pytest.mark.parametrize("study", ["paper", "two-link-arm"])
def test_committed_reports_tables_have_one_cell_per_column(study):
    md = ROOT / "reports" / study / "report.md"
    if not md.is_file():
        pytest.skip(f"{md} is not built in this checkout")
    tables = _tables(md.read_text().splitlines())
    assert len(tables) > 10
    for table in tables:
        counts = {_cells(ln) for ln in table}
        assert len(counts) == 1, (table[0][:120], [_cells(ln) for ln in table[:3]])
