"""The progress bars of ``mpadrc simulate`` and ``mpadrc tune``: drawn on a terminal only, totals fixed from the start.

stderr is replaced by a fake terminal (a StringIO whose ``isatty()`` is True); tqdm redraws the line in place
(``\\r`` before each frame), so each frame is one piece between those.
"""

from __future__ import annotations

import io
import sys

from _progress_helpers import frames as parse_frames

from mpadrc.cli import main


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def _run_tty(monkeypatch, capsys, argv: list[str]) -> tuple[str, list]:
    tty = _Tty()
    with monkeypatch.context() as m:
        m.setattr(sys, "stderr", tty)
        assert main(argv) == 0
    return capsys.readouterr().out, parse_frames(tty.getvalue())


def _check_bar(frames, phase: str) -> int:
    """One phase, one total throughout, the count never decreasing and ending on the total; returns the total."""
    assert frames, "no bar drawn"
    assert {f[0] for f in frames} == {phase}
    totals = {f[2] for f in frames}
    assert len(totals) == 1, totals
    counts = [f[1] for f in frames]
    assert counts == sorted(counts) and counts[-1] == frames[-1][2]
    return frames[-1][2]


SIM = ["simulate", "--scenario", "sim1", "--controller", "mp-adrc", "--duration", "0.03", "--json"]


def test_simulate_bar_counts_periods_to_the_total(monkeypatch, capsys):
    import json

    out, frames = _run_tty(monkeypatch, capsys, SIM)
    total = _check_bar(frames, "simulate")
    assert total == json.loads(out)["steps"] == 150000  # 0.03 s at Ts = 0.2 us: three engine chunks
    assert frames[-1][3] == "done"


def test_simulate_no_progress_and_no_terminal_draw_nothing(monkeypatch, capsys):
    out, frames = _run_tty(monkeypatch, capsys, SIM + ["--no-progress"])
    assert frames == [] and out
    assert main(SIM) == 0  # captured stderr (not a terminal): nothing
    assert capsys.readouterr().err == ""


TUNE = ["tune", "--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--beta0-range", "1e-3,100", "--beta0", "1"]


def test_tune_plot_dir_stages_counted_up_front(monkeypatch, capsys, tmp_path):
    _, frames = _run_tty(monkeypatch, capsys, TUNE + ["--plot-dir", str(tmp_path / "f")])
    total = _check_bar(frames, "tune")
    assert total == 1 + 1 + 8  # windows, margins at --beta0, eight figure stages
    assert frames[0][1:] == (0, total, None)  # the bar as it starts, before the first stage
    assert [f[1] for f in frames[1:]] == list(range(total + 1))  # every stage drawn once, then the end
    assert frames[1][3] == "beta0 windows" and frames[-1][3] == "done"
    assert len(list((tmp_path / "f").iterdir())) >= 8


def test_tune_rate_proposal_stage_and_no_bar_without_plots(monkeypatch, capsys):
    _, frames = _run_tty(monkeypatch, capsys, ["tune", "--B", "[[1000]]", "--Ts", "1e-4", "--propose", "--json"])
    assert _check_bar(frames, "tune") == 1
    _, frames = _run_tty(monkeypatch, capsys, TUNE)  # no --plot-dir, no --propose: quick, no bar
    assert frames == []
    _, frames = _run_tty(monkeypatch, capsys, ["tune", "--B", "[[1000]]", "--Ts", "1e-4", "--propose", "--no-progress"])
    assert frames == []


def test_an_error_after_the_bar_started_is_a_line_of_its_own(monkeypatch, capsys):
    """The bar is ended (its line closed) before the one error line, not overwritten by a later redraw."""
    tty = _Tty()
    with monkeypatch.context() as m:
        m.setattr(sys, "stderr", tty)
        assert main(["tune", "--B", "[[1000]]", "--propose"]) == 2  # the proposal's inputs are read in its stage
    *bar, last = tty.getvalue().split("\n")[:-1]
    assert last == "mpadrc tune: error: --propose needs --Ts"
    assert parse_frames("\n".join(bar))[-1][1:3] == (0, 1)  # stopped before its one stage (--B: no nonlinear check)
