"""The one progress bar (``mpadrc._progress`` on tqdm): its total fixed from the start, phases that keep the
count, resumed work counted from the start, redraws on a terminal and plain lines (or nothing) elsewhere."""

from __future__ import annotations

import io

import pytest
from _progress_helpers import frames

from mpadrc._progress import Progress, SimulationBar


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_stages_off_a_terminal_are_one_plain_line_each_and_a_phase_keeps_the_count():
    out = io.StringIO()
    prog = Progress(4, phase="compute", stream=out)
    prog.stage("a")
    prog.stage("b")
    prog.phase("figures")
    prog.stage("f1")
    prog.stage("f2")
    prog.finish("written")
    assert "\r" not in out.getvalue()  # a log: no redraws
    assert frames(out.getvalue()) == [
        ("compute", 0, 4, "a"),
        ("compute", 1, 4, "b"),
        ("figures", 2, 4, "f1"),
        ("figures", 3, 4, "f2"),
        ("figures", 4, 4, "written"),
    ]


def test_counts_off_a_terminal_are_a_line_per_tenth():
    out = io.StringIO()
    bar = Progress(300, phase="campaign", unit="run", stream=out)
    for _ in range(300):
        bar.update()
    bar.close()
    got = frames(out.getvalue())
    assert [d for _, d, _, _ in got] == [1, *range(30, 301, 30)]  # the first run, then each tenth
    assert {t for _, _, t, _ in got} == {300}
    assert out.getvalue().splitlines()[-1].startswith("campaign: 100%|##########| 300/300 [")


def test_resumed_work_is_counted_from_the_start():
    out = io.StringIO()
    bar = Progress(300, done=120, phase="campaign", unit="run", stream=out)
    for _ in range(90):
        bar.update()
    bar.close()  # stopped at 210: the last line says so
    assert [d for _, d, _, _ in frames(out.getvalue())] == [121, 150, 180, 210]


def test_disabled_or_terminal_only_draws_nothing_off_a_terminal():
    quiet = io.StringIO()
    for prog in (Progress(5, stream=quiet, enabled=False), Progress(5, stream=quiet, log=False)):
        prog.stage("a")
        prog.update(5)
        prog.finish()
        assert prog.done == 0
    assert quiet.getvalue() == ""


def test_a_terminal_gets_throttled_redraws_and_the_end():
    tty = _Tty()
    bar = Progress(1000, phase="simulate", unit="period", stream=tty, log=False)
    for _ in range(1000):
        bar.update()
    bar.finish()
    got = frames(tty.getvalue())
    assert len(got) < 100  # at most ten redraws a second (and the first and the last)
    assert got[-1] == ("simulate", 1000, 1000, "done") and tty.getvalue().endswith("\n")


def test_an_error_inside_with_ends_the_line_where_it_stopped():
    tty = _Tty()
    with pytest.raises(RuntimeError), Progress(3, phase="tune", stream=tty) as prog:
        prog.stage("a")
        prog.stage("b")
        raise RuntimeError
    assert frames(tty.getvalue())[-1][1:3] == (1, 3) and tty.getvalue().endswith("\n")


def test_simulation_bar_keeps_the_engine_total(monkeypatch):
    tty = _Tty()
    monkeypatch.setattr("sys.stderr", tty)
    bar = SimulationBar(True)
    for k in (3, 6, 12):  # 12: clipped to the total
        bar(k, 10)
    with pytest.raises(ValueError, match="from 10 to 11"):
        bar(5, 11)
    bar.finish()
    got = frames(tty.getvalue())
    assert {(p, t) for p, _, t, _ in got} == {("simulate", 10)} and got[-1][1:] == (10, 10, "done")


def test_a_terminal_of_width_zero_still_gets_the_bar():
    """A pseudo-terminal nobody sized reports 0 columns; the bar is drawn 80 wide there, not trimmed to nothing."""
    import os
    import pty
    import select

    master, slave = pty.openpty()
    with os.fdopen(slave, "w") as tty:
        assert os.get_terminal_size(tty.fileno()).columns == 0
        prog = Progress(2, phase="tune", stream=tty)
        prog.stage("a")
        prog.finish()
    text = ""
    while select.select([master], [], [], 0.5)[0]:  # everything written (the pty may hand it over in pieces)
        try:
            text += os.read(master, 65536).decode()
        except OSError:  # the other end is closed and read
            break
    os.close(master)
    got = frames(text)
    assert got[-1] == ("tune", 2, 2, "done") and all(len(line) <= 80 for line in text.replace("\r", "\n").split("\n"))
