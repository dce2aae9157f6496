"""A small text progress bar on stderr (no dependency): one line per stage, redrawn in place on a terminal."""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Progress"]


class Progress:
    """Stage counter drawn as ``[#####.....]  5/14  12.3 s  stage name``.

    Parameters
    ----------
    total : int
        Number of stages (it may be raised later with :meth:`add`).
    stream : text stream, optional
        Default ``sys.stderr``.  On a terminal the bar is redrawn in place;
        otherwise each stage is one line.
    enabled : bool
        False draws nothing.
    """

    def __init__(self, total: int, stream: TextIO | None = None, *, enabled: bool = True, width: int = 24) -> None:
        self.total = max(int(total), 1)
        self.done = 0
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.width = width
        self.t0 = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.stages: list[tuple[str, float]] = []
        self._last = self.t0

    def add(self, n: int) -> None:
        """Announce ``n`` more stages."""
        self.total += int(n)

    def stage(self, name: str) -> None:
        """Mark the start of a stage (and the end of the previous one)."""
        now = time.perf_counter()
        if self.stages:
            prev, _ = self.stages[-1]
            self.stages[-1] = (prev, now - self._last)
        self._last = now
        self.stages.append((name, 0.0))
        self._draw(name, self.done)
        self.done += 1

    def finish(self, message: str = "done") -> None:
        now = time.perf_counter()
        if self.stages:
            prev, _ = self.stages[-1]
            self.stages[-1] = (prev, now - self._last)
        self.done = self.total
        self._draw(message, self.total)
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def _draw(self, name: str, done: int) -> None:
        if not self.enabled:
            return
        frac = min(done / self.total, 1.0)
        fill = int(round(frac * self.width))
        bar = "#" * fill + "." * (self.width - fill)
        line = f"[{bar}] {done:>3}/{self.total:<3} {self.elapsed:7.1f} s  {name}"
        if self.tty:
            self.stream.write("\r\x1b[2K" + line[:160])
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
