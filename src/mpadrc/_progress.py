"""The one progress bar of the package (campaigns, reports, ``mpadrc simulate`` and ``mpadrc tune``), on tqdm.

A :class:`Progress` has its total before the work starts and keeps it.  It counts stages (:meth:`Progress.stage`,
the report and ``tune``: each line names the stage that starts, after the stages already done) or units
(:meth:`Progress.update`, a campaign's runs and a simulation's periods), and may start counted (``done``: a
resumed campaign's runs).  :meth:`Progress.phase` renames the bar and keeps the count and the total (the report:
``compute``, then ``figures``, on one plan of stages).

Where it draws (``stream``, default ``sys.stderr``):

* on a terminal, tqdm redraws one line in place, at most ten times a second (``mininterval``), and every stage;
* off a terminal (a pipe, a file, a captured stream), with ``log=True``, one plain line (tqdm's own text of the
  bar) at every stage and at every tenth of the count, and the last state on :meth:`Progress.close`; with
  ``log=False`` (the CLI commands that keep stderr for the one error line) nothing.

Why the plain-line mode is ours (the missing feature): tqdm writes ``\\r`` redraws to any file and has no mode of
a line per stage or per tenth (tqdm issue #750, "Disable carriage return or simplified output when redirected
to file", open).  tqdm-loggable logs through :mod:`logging` every few seconds, not per stage, and would be a
second dependency.  So off a terminal the tqdm bar writes nowhere and this module writes ``str(bar)`` as a line
when a stage starts or a tenth is passed.
"""

from __future__ import annotations

import os
import sys
import threading
from typing import IO, Any

from tqdm import tqdm

__all__ = ["Progress", "SimulationBar"]


class _Bar(tqdm):
    """tqdm without its monitor thread (a thread in a process that forks workers) and with a thread lock only (tqdm
    otherwise makes a multiprocessing lock, a semaphore, at its first bar; these bars draw in one process)."""

    monitor_interval = 0


_Bar.set_lock(threading.RLock())


class _Nowhere:
    """The file of an off-terminal bar: this module writes its lines, tqdm writes nothing."""

    def write(self, s: str) -> int:
        return len(s)

    def flush(self) -> None:
        pass


def _is_terminal(stream: IO[str]) -> bool:
    """Whether ``stream`` is a terminal (False for a stream without ``isatty`` or a closed one)."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def _unsized(stream: IO[str]) -> bool:
    """Whether ``stream`` is a terminal of width 0 (a pseudo-terminal nobody sized): tqdm takes its bar's width and
    its rows from that size and draws nothing."""
    try:
        return os.get_terminal_size(stream.fileno()).columns == 0
    except (AttributeError, OSError, ValueError):
        return False


class Progress:
    """A progress bar of a fixed ``total``: ``compute:  36%|###6      | 5/14 [00:12<00:20,  2.40s/stage, ESO]``.

    Parameters
    ----------
    total : int
        Stages or units of the whole work, known before it starts (at least 1).
    done : int
        Already done (a resumed campaign's runs): counted from the start, not in the rate.
    phase : str
        The bar's name (``compute``, ``tune``, ``campaign``).
    unit : str
        What is counted (``stage``, ``run``, ``period``).
    stream : text stream, optional
        Default ``sys.stderr``.
    enabled : bool
        False draws nothing.
    log : bool
        Off a terminal: True writes a plain line per stage and per tenth of the count, False nothing.
    """

    def __init__(
        self,
        total: int,
        *,
        done: int = 0,
        phase: str = "",
        unit: str = "stage",
        stream: IO[str] | None = None,
        enabled: bool = True,
        log: bool = True,
    ) -> None:
        self.total = max(int(total), 1)
        stream = sys.stderr if stream is None else stream
        tty = _is_terminal(stream)
        self._lines: IO[str] | None = stream if (enabled and log and not tty) else None
        self._tenth = -1  # the last tenth of the count written as a line
        self._written = -1  # the count of the last line written
        self._open = False  # a stage has started and is not yet counted done
        self.bar: tqdm | None = None
        if enabled and (tty or log):
            size = {"ncols": 80, "nrows": 24} if tty and _unsized(stream) else {}  # {}: tqdm reads the terminal
            self.bar = _Bar(
                total=self.total,
                initial=min(max(int(done), 0), self.total),
                desc=phase,
                unit=unit,
                file=stream if tty else _Nowhere(),
                ascii=None if tty else True,
                **size,
                leave=True,
            )

    @property
    def done(self) -> int:
        """Stages or units counted so far (0 when nothing is drawn)."""
        return 0 if self.bar is None else int(self.bar.n)

    def phase(self, name: str) -> None:
        """Go on under the name ``name`` (the count and the total are kept)."""
        if self.bar is not None:
            self.bar.set_description_str(name, refresh=False)

    def stage(self, name: str) -> None:
        """Start the stage ``name``: the previous stage is counted done and the bar drawn with this one's name."""
        if self.bar is None:
            return
        if self._open:
            self.bar.n = min(self.bar.n + 1, self.total)
        self._open = True
        self.bar.set_postfix_str(name, refresh=False)
        self._draw(line=True)

    def update(self, n: int = 1) -> None:
        """Count ``n`` more units; drawn when due (on a terminal tqdm's rate limit, off one every tenth)."""
        if self.bar is None:
            return
        if self._lines is None:
            self.bar.update(n)
            return
        self.bar.n = min(self.bar.n + n, self.total)
        self._draw(line=False)

    def finish(self, message: str = "done") -> None:
        """Count everything done, draw the bar complete with ``message`` and end it."""
        if self.bar is None:
            return
        self.bar.n = self.total
        self._open = False
        self.bar.set_postfix_str(message, refresh=False)
        self.close()

    def close(self) -> None:
        """End the bar where it is (on a terminal its line; off one, a last line if the count moved)."""
        if self.bar is None:
            return
        if self._lines is not None and self.bar.n != self._written:
            self._write()
        self.bar.close()
        self.bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()  # an error or an interrupt ends the line before its message

    def _draw(self, line: bool) -> None:
        assert self.bar is not None
        if self._lines is None:
            self.bar.refresh()
            return
        tenth = 10 * self.bar.n // self.total
        if line or tenth > self._tenth:
            self._tenth = tenth
            self._write()

    def _write(self) -> None:
        assert self.bar is not None and self._lines is not None
        self._written = self.bar.n
        self._lines.write(str(self.bar) + "\n")
        self._lines.flush()


class SimulationBar:
    """The engine's ``progress(done, total)`` callback drawn as periods done of the run's total, on a terminal only.

    The engine gives the total (its number of periods) with its first call and the same one after every chunk, so
    the bar is made then; a call with another total raises ValueError (a bar never re-scales under the reader).

    Parameters
    ----------
    wanted : bool
        False (``--no-progress``) draws nothing.
    """

    def __init__(self, wanted: bool) -> None:
        self.wanted = wanted
        self.bar: Progress | None = None

    def __call__(self, done: int, total: int) -> None:
        if self.bar is None:
            self.bar = Progress(total, phase="simulate", unit="period", enabled=self.wanted, log=False)
        elif max(int(total), 1) != self.bar.total:
            raise ValueError(f"progress total changed from {self.bar.total} to {total}")
        self.bar.update(min(max(int(done), 0), self.bar.total) - self.bar.done)

    def finish(self, message: str = "done") -> None:
        """Draw the run complete and end the line; nothing if the engine never called back."""
        if self.bar is not None:
            self.bar.finish(message)

    def __enter__(self) -> SimulationBar:
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.bar is not None:
            self.bar.close()
