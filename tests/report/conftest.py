"""Fixtures shared by the report tests: one quick report built once per test session."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import pytest

from mpadrc.cli import main


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory) -> Path:
    """``mpadrc report --quick`` into a temporary folder, built once per session, with its progress bar (off a
    terminal: one line per stage) kept in ``progress.txt`` beside the report folder."""
    out = tmp_path_factory.mktemp("quick-report") / "paper"
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert main(["report", "--quick", "--out", str(out)]) == 0
    (out.parent / "progress.txt").write_text(err.getvalue())
    return out
