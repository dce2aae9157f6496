"""Campaign files: the append-only journal, and the tables and summary written from it.

An output folder holds

* ``runs.jsonl`` -- the journal: a header line (study fingerprint and
  contents), then one JSON line per finished run, appended and flushed as
  each run finishes, in completion order.  Floats are written with
  ``repr`` (exact round trip; NaN and Infinity as JSON extensions).  A run
  is in the campaign once its line is complete, so Ctrl-C, a lost worker or
  a killed process keep every finished run; ``resume`` reads the journal
  (dropping a torn last line, one without its newline) and skips them.  The
  header is written whole or not at all (a temporary file renamed into
  place); a record that fails to write (a full disk) is cut off again, so the
  journal always ends with a complete line.  Every record is checked on
  reading: UTF-8, JSON without repeated keys, the field types of
  :meth:`~mpadrc.campaign.records.RunRecord.from_dict`, one line per run
  index; anything else is refused naming the line (:func:`read_journal`).
* ``runs.lock`` -- an advisory lock (``fcntl.flock``) held by the process
  writing the folder, its pid inside (:func:`lock_folder`): a second
  campaign into the same folder is refused, naming that pid.  It exists
  only while a campaign writes: removed when the campaign ends, finished
  or interrupted (a killed process leaves it, unlocked, and the next
  campaign takes it over).
* ``results.csv`` (always) and ``results.parquet`` (when pyarrow is
  importable) -- the finished runs in campaign order, one flat row each;
* ``summary.json`` -- :class:`~mpadrc.campaign.summary.CampaignSummary`
  plus the study.

Tables and summary are written to a temporary name (``.results.csv.tmp-PID``)
and renamed, so they are never seen half-written; the temporary files of a
killed process (whose PID is no longer alive) are removed when the journal is
next opened.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

from mpadrc._procs import remove_stale, temp_name
from mpadrc.campaign.records import RunRecord, axes_of, columns, parameters_of
from mpadrc.errors import InputError

__all__ = [
    "JOURNAL",
    "LOCK_FILE",
    "CSV_FILE",
    "PARQUET_FILE",
    "SUMMARY_FILE",
    "Journal",
    "read_journal",
    "write_tables",
    "write_json",
    "json_clean",
    "pyarrow_available",
    "remove_stale_temps",
    "lock_folder",
    "count_records",
]

JOURNAL = "runs.jsonl"
LOCK_FILE = "runs.lock"
CSV_FILE = "results.csv"
PARQUET_FILE = "results.parquet"
SUMMARY_FILE = "summary.json"
_MAGIC = "mpadrc-campaign-journal"
_VERSION = 1
_HEADER_START = b'{"fingerprint": "'  # how every header line begins (its keys are sorted)


def pyarrow_available() -> bool:
    """True when ``pyarrow`` can be imported (Parquet output is then written too)."""
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def _no_repeated_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise InputError(f"the key {k!r} is given twice")
        out[k] = v
    return out


def _damaged(path: Path, line: int, what: str) -> InputError:
    return InputError(
        f"{path} line {line}: {what}; the journal was changed or damaged: delete that line to run "
        f"that run again, or use another folder"
    )


def _bad_header(path: Path, what: str) -> InputError:
    return InputError(
        f"{path}: {what}; its runs cannot be checked without it: move the file away (or use "
        f"another folder) and run the campaign again"
    )


class _Scan:
    """A journal file read and checked: ``header`` (None: no complete header line), ``records`` as
    ``(line number, record)``, and ``end``, the length of its valid part (a torn last line excluded)."""

    def __init__(
        self, path: Path, check: Callable[[RunRecord], str | None] | None = None, fingerprint: str | None = None
    ) -> None:
        data = path.read_bytes()
        self.path, self.header, self.records = path, None, []
        nl = data.find(b"\n")
        if nl < 0:
            if data and not (data.startswith(_HEADER_START) or _HEADER_START.startswith(data)):
                raise _bad_header(path, "line 1 is not a campaign journal header")
            self.end = 0  # empty, or a header whose write was cut short: nothing was ever journaled after it
            return
        try:
            header = json.loads(data[:nl].decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            raise _bad_header(path, "line 1 is not a campaign journal header (unreadable)") from None
        if not isinstance(header, dict) or header.get("journal") != _MAGIC:
            raise _bad_header(path, "line 1 is not a campaign journal header")
        self.header = header
        if fingerprint is not None and header.get("fingerprint") != fingerprint:
            raise InputError(
                f"{path} holds a different campaign ({header.get('name')!r}, other settings, another "
                "plant or another version of its factory); use another --out folder"
            )
        body = data[nl + 1 :].split(b"\n")
        self.end = len(data) - len(body[-1])  # the last piece has no newline: a torn write, dropped
        seen: dict[int, int] = {}
        for i, raw in enumerate(body[:-1]):
            line = i + 2
            if not raw.strip():
                continue
            try:
                text = raw.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise _damaged(path, line, f"not UTF-8 text (byte {exc.start + 1})") from None
            try:
                obj = json.loads(text, object_pairs_hook=_no_repeated_keys)
            except json.JSONDecodeError as exc:
                raise _damaged(path, line, f"not JSON ({exc.msg}, column {exc.colno})") from None
            except InputError as exc:
                raise _damaged(path, line, str(exc)) from None
            if not isinstance(obj, dict):
                raise _damaged(path, line, "not a run record")
            try:
                rec = RunRecord.from_dict(obj)
            except InputError as exc:
                raise _damaged(path, line, f"not a run record ({exc})") from None
            if rec.index in seen:
                raise _damaged(path, line, f"run {rec.index} is also on line {seen[rec.index]}")
            why = check(rec) if check is not None else None
            if why:
                raise _damaged(path, line, why)
            seen[rec.index] = line
            self.records.append((line, rec))


def read_journal(
    path: str | Path,
    check: Callable[[RunRecord], str | None] | None = None,
) -> tuple[dict[str, Any], list[RunRecord]]:
    """The header and the records of the journal file ``path``, in file order (a torn last line is dropped).

    Parameters
    ----------
    path : str or Path
        The journal.
    check : callable, optional
        ``check(record)`` returns why a record does not belong to the campaign (``None``: it does); the
        campaign passes one that compares each record with its plan.

    Raises
    ------
    InputError
        One line naming the file and line: no complete header line, a header that is not a campaign
        journal's, a record line that is not UTF-8, not JSON, repeats a key, fails
        :meth:`RunRecord.from_dict`'s checks, repeats a run index or fails ``check``; the message says how
        to recover.
    """
    path = Path(path)
    scan = _Scan(path, check)
    if scan.header is None:
        raise _bad_header(path, "no complete header line (its write was cut short)")
    return scan.header, [r for _, r in scan.records]


def count_records(path: str | Path) -> int:
    """How many complete run lines the journal ``path`` holds (0 when it cannot be read): what a message
    reports as kept after a failure."""
    try:
        return len(_Scan(Path(path)).records)
    except (OSError, InputError):
        return 0


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


class Journal:
    """The append-only journal of a campaign folder (see the module docstring).

    Parameters
    ----------
    folder : Path
        The output folder (created by :meth:`open`).
    fingerprint : str
        The study's :meth:`~mpadrc.campaign.study.CampaignStudy.fingerprint`.
    study : dict
        The normalized study (stored in the header).
    check : callable, optional
        Passed to :func:`read_journal` by :meth:`existing`.
    """

    def __init__(
        self,
        folder: Path,
        fingerprint: str,
        study: dict[str, Any],
        check: Callable[[RunRecord], str | None] | None = None,
    ) -> None:
        self.folder = Path(folder)
        self.path = self.folder / JOURNAL
        self.fingerprint = fingerprint
        self.study = study
        self.check = check
        self._fd: int | None = None
        self._end = 0
        self._new: bool | None = None  # None: not read yet

    def existing(self) -> list[RunRecord]:
        """Records already in the journal (``[]`` if there is none, or only a header cut short); InputError
        if it is another campaign's or damaged (:func:`read_journal`)."""
        if not self.path.exists():
            self._new = True
            return []
        scan = _Scan(self.path, self.check, self.fingerprint)
        self._new, self._end = scan.header is None, scan.end
        return [r for _, r in scan.records]

    def open(self) -> None:
        """Create the folder and the header if needed (after :meth:`existing`), then open for appending."""
        self.folder.mkdir(parents=True, exist_ok=True)
        remove_stale_temps(self.folder)
        if self._new is None or not self.path.exists():
            self.existing()  # never a new header over a journal that was not read
        if self._new:
            header = {
                "journal": _MAGIC,
                "version": _VERSION,
                "name": self.study.get("name"),
                "fingerprint": self.fingerprint,
                "study": self.study,
            }
            text = json.dumps(header, sort_keys=True) + "\n"

            def write(p: Path) -> None:
                with p.open("w", encoding="utf-8") as fh:
                    fh.write(text)
                    fh.flush()
                    os.fsync(fh.fileno())

            _atomic_write(self.path, write)
            self._end = len(text.encode())
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        if os.fstat(self._fd).st_size != self._end:  # a torn last line: cut so the next record starts a line
            os.ftruncate(self._fd, self._end)

    def append(self, record: RunRecord) -> None:
        """Append one record (one ``write`` to the operating system); on failure (a full disk) the part
        written is cut off again, so the journal keeps only complete lines, and the OSError is raised."""
        if self._fd is None:
            raise RuntimeError("journal is not open")
        data = (json.dumps(record.as_dict()) + "\n").encode()
        try:
            _write_all(self._fd, data)
        except OSError:
            with contextlib.suppress(OSError):
                os.ftruncate(self._fd, self._end)
            raise
        self._end += len(data)

    def close(self) -> None:
        """Sync and close (errors of a disk that has failed already are not raised again)."""
        fd, self._fd = self._fd, None
        if fd is not None:
            with contextlib.suppress(OSError):
                os.fsync(fd)
            os.close(fd)


_HELD: dict[str, list[Any]] = {}


@contextlib.contextmanager
def lock_folder(folder: str | Path, name: str = "out") -> Iterator[Path]:
    """Hold the advisory lock of a campaign folder for the block (creating the folder and ``runs.lock``).

    ``fcntl.flock`` on ``runs.lock``, which holds the owner's pid; the kernel releases the lock when its
    process ends, however it ends, so a killed campaign leaves no stale lock.  The file is removed when the
    block ends (returns or raises: a finished or an interrupted campaign leaves no ``runs.lock``), before the
    lock is released; a killed process leaves it, unlocked, and the next campaign takes it.  Re-entrant within
    one process (``mpadrc sweep`` takes it before its first line, :func:`~mpadrc.campaign.runner.run_campaign`
    again).
    Without ``fcntl`` (not POSIX) the block runs unlocked.

    Parameters
    ----------
    folder : str or Path
        The campaign folder.
    name : str
        How messages name the folder (``"--out"`` on the command line).

    Raises
    ------
    InputError
        The folder or the lock file cannot be created (the system's reason), or another process holds the
        lock (its pid named).
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        key = str(folder.resolve())
    except OSError as exc:
        raise InputError(f"{name}: cannot create the folder {folder}: {exc.strerror or exc}") from None
    held = _HELD.get(key)
    if held is not None:
        held[1] += 1
        try:
            yield folder
        finally:
            held[1] -= 1
        return
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield folder
        return
    path = folder / LOCK_FILE
    fd = _acquire(fcntl, path, folder, name)
    try:
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except OSError as exc:
            raise InputError(f"{name}: cannot write in {folder}: {exc.strerror or exc}") from None
        _HELD[key] = [fd, 1]
        try:
            yield folder
        finally:
            del _HELD[key]
            # removed while still locked: a process waiting on this file sees, once it holds the lock, that the
            # path names no file or another one, and opens the path again (_acquire)
            with contextlib.suppress(OSError):
                path.unlink()
            with contextlib.suppress(OSError):
                fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


#: Attempts of :func:`_acquire` at a lock file that its holder removes between our open and our lock.
_LOCK_ATTEMPTS = 20


def _acquire(fcntl: Any, path: Path, folder: Path, name: str) -> int:
    """Open ``path`` (created if missing) and take its ``flock`` without waiting; the descriptor.

    The holder removes the file when it lets go (:func:`lock_folder`), so the lock taken here counts only if
    ``path`` still names the file locked (same device and inode): a file unlinked between our ``open`` and our
    ``flock`` is dropped and the path opened again.  A lock held by a live process is refused at once, naming
    its pid."""
    for _ in range(_LOCK_ATTEMPTS):
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise InputError(f"{name}: cannot write in {folder}: {exc.strerror or exc}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
            os.close(fd)
            who = f"pid {owner}" if owner.isdigit() else "another process"
            raise InputError(
                f"{name}: {folder} is in use by another campaign ({who} holds {path}); wait for it "
                "to end or use another folder"
            ) from None
        except OSError as exc:  # a file system without locks (ENOLCK)
            os.close(fd)
            raise InputError(f"{name}: cannot lock {path}: {exc.strerror or exc}") from None
        mine = os.fstat(fd)
        try:
            now = os.stat(path)
        except FileNotFoundError:
            now = None
        if now is not None and (now.st_dev, now.st_ino) == (mine.st_dev, mine.st_ino):
            return fd
        os.close(fd)  # the holder removed it as we locked it: the lock of a file no one else will see
    raise InputError(f"{name}: cannot lock {path}: it was removed and created again {_LOCK_ATTEMPTS} times")


def remove_stale_temps(folder: Path) -> list[Path]:
    """Remove the journal header's, tables' and summary's temporary files left in ``folder`` by a killed
    process."""
    return [
        p
        for name in (JOURNAL, CSV_FILE, PARQUET_FILE, SUMMARY_FILE)
        for p in remove_stale(Path(folder) / name, kinds=("tmp",))
    ]


def _atomic_write(path: Path, write) -> Path:
    tmp = path.with_name(temp_name(path.name))
    try:
        write(tmp)
        tmp.replace(path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
    return str(v)


def csv_text(records: Sequence[RunRecord], grid_keys: tuple[str, ...]) -> str:
    """The CSV table of ``records`` (floats as ``repr``: exact)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    cols = columns(grid_keys, axes_of(records), parameters_of(records))
    w.writerow(cols)
    for r in records:
        row = r.row(grid_keys)
        w.writerow([_cell(row[c]) for c in cols])
    return buf.getvalue()


def write_tables(folder: Path, records: Sequence[RunRecord], grid_keys: tuple[str, ...]) -> list[Path]:
    """Write ``results.csv`` and, with pyarrow, ``results.parquet``; returns the paths written."""
    folder = Path(folder)
    text = csv_text(records, grid_keys)
    out = [_atomic_write(folder / CSV_FILE, lambda p: p.write_text(text, encoding="utf-8"))]
    if pyarrow_available():
        import pyarrow as pa
        import pyarrow.parquet as pq

        cols = columns(grid_keys, axes_of(records), parameters_of(records))
        rows = [r.row(grid_keys) for r in records]
        table = pa.table({c: [row[c] for row in rows] for c in cols})
        out.append(_atomic_write(folder / PARQUET_FILE, lambda p: pq.write_table(table, p)))
    return out


def json_clean(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: json_clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_clean(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_json(path: Path, data: dict[str, Any]) -> Path:
    """Write strict JSON (non-finite floats become null) atomically."""
    text = json.dumps(json_clean(data), indent=2, allow_nan=False) + "\n"
    return _atomic_write(Path(path), lambda p: p.write_text(text, encoding="utf-8"))


def grid_keys_of(records: Iterable[RunRecord], study_grid: dict[str, Any] | None = None) -> tuple[str, ...]:
    """Union of grid keys, in first-seen order."""
    keys: list[str] = []
    if study_grid:
        for axes in study_grid.values():
            keys += [k for k in axes if k not in keys]
    for r in records:
        keys += [k for k, _ in r.gains if k not in keys]
    return tuple(keys)
