"""The report's progress bar: each phase's total is known when it starts and never changes under the reader."""

from __future__ import annotations

import io
import re

from mpadrc.report.progress import Progress

LINE = re.compile(r"\[[#.]+\] (\w+)\s+(\d+)/(\d+)\s")


def _lines(stream: io.StringIO) -> list[tuple[str, int, int]]:
    return [(m.group(1), int(m.group(2)), int(m.group(3)))
            for m in (LINE.match(line) for line in stream.getvalue().splitlines()) if m]


def test_phases_keep_their_totals():
    out = io.StringIO()
    prog = Progress(3, out)
    for name in ("a", "b", "c"):
        prog.stage(name)
    prog.phase("figures", 2)
    prog.stage("f1")
    prog.stage("f2")
    prog.finish()
    lines = _lines(out)
    assert [(p, t) for p, _, t in lines] == [("compute", 3)] * 4 + [("figures", 2)] * 3
    assert [d for _, d, _ in lines] == [0, 1, 2, 3, 0, 1, 2]
    assert all(d <= t for _, d, t in lines)


def test_quick_report_bar_never_rescales(tmp_path):
    """A real quick build: within each phase the total is constant and the count never passes it."""
    from mpadrc.report import build_report
    from mpadrc.report.compute import n_stages
    from mpadrc.report.study import load_report_study

    out = io.StringIO()
    study = load_report_study("two-link-arm")
    prog = Progress(n_stages(study, True), out)
    build_report(study, tmp_path / "rep", quick=True, progress=prog)
    lines = _lines(out)
    phases = [p for p, _, _ in lines]
    assert phases[0] == "compute" and "figures" in phases
    for name in ("compute", "figures"):
        totals = {t for p, _, t in lines if p == name}
        assert len(totals) == 1, (name, totals)
        assert all(d <= t for p, d, t in lines if p == name)
    for name in ("compute", "figures"):  # each phase ends on its own total: the stage count was right
        assert max(d for p, d, _ in lines if p == name) == next(t for p, _, t in lines if p == name)


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_update_counts_keep_the_total_and_throttle_on_a_terminal():
    """Count mode: off a terminal one line per call; a changed total is a bug; on a terminal the end is drawn."""
    out = io.StringIO()
    prog = Progress(10, out, phase="simulate")
    for k in (3, 6, 12):  # 12: clipped to the total
        prog.update(k, 10, "periods")
    assert [(p, d, t) for p, d, t in _lines(out)] == [("simulate", 3, 10), ("simulate", 6, 10),
                                                      ("simulate", 10, 10)]
    try:
        prog.update(5, 11)
    except ValueError as exc:
        assert "11" in str(exc)
    else:
        raise AssertionError("a changed total must raise")
    tty = _Tty()
    bar = Progress(1000, tty, phase="simulate")
    for k in range(1, 1001):
        bar.update(k, 1000)
    frames = [f for f in tty.getvalue().split("\r\x1b[2K") if f]
    assert len(frames) < 1000  # throttled: at most ten redraws a second (and the last one)
    assert LINE.match(frames[-1]).groups()[1:] == ("1000", "1000")
