"""Campaign files: the append-only journal, and the tables and summary written from it.

An output folder holds

* ``runs.jsonl`` -- the journal: a header line (study fingerprint and
  contents), then one JSON line per finished run, appended and flushed as
  each run finishes, in completion order.  Floats are written with
  ``repr`` (exact round trip; NaN and Infinity as JSON extensions).  A run
  is in the campaign once its line is complete, so Ctrl-C, a lost worker or
  a killed process keep every finished run; ``resume`` reads the journal
  (ignoring a torn last line) and skips them.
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

import csv
import io
import json
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import IO, Any

from mpadrc._procs import remove_stale, temp_name
from mpadrc.campaign.records import RunRecord, axes_of, columns, parameters_of
from mpadrc.errors import InputError

__all__ = ["JOURNAL", "CSV_FILE", "PARQUET_FILE", "SUMMARY_FILE", "Journal", "read_journal", "write_tables",
           "write_json", "json_clean", "pyarrow_available", "remove_stale_temps"]

JOURNAL = "runs.jsonl"
CSV_FILE = "results.csv"
PARQUET_FILE = "results.parquet"
SUMMARY_FILE = "summary.json"
_MAGIC = "mpadrc-campaign-journal"
_VERSION = 1


def pyarrow_available() -> bool:
    """True when ``pyarrow`` can be imported (Parquet output is then written too)."""
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def read_journal(path: str | Path) -> tuple[dict[str, Any], list[RunRecord]]:
    """The header and the records of the journal file ``path`` (a torn last line is ignored; duplicates keep
    the first).

    Raises
    ------
    ValueError
        If the file is not a campaign journal.
    """
    path = Path(path)
    with path.open("r", encoding="utf-8") as fh:
        lines = fh.read().split("\n")
    try:
        header = json.loads(lines[0])
    except (json.JSONDecodeError, IndexError):
        raise InputError(f"{path}: not a campaign journal (bad header line)") from None
    if not isinstance(header, dict) or header.get("journal") != _MAGIC:
        raise InputError(f"{path}: not a campaign journal")
    records: list[RunRecord] = []
    seen: set[int] = set()
    body = lines[1:]
    for i, line in enumerate(body):
        if not line.strip():
            continue
        try:
            rec = RunRecord.from_dict(json.loads(line))
        except (json.JSONDecodeError, ValueError, TypeError):
            if i >= len(body) - 2:  # the torn last line of an interrupted write
                break
            raise InputError(f"{path}: line {i + 2} is not a run record") from None
        if rec.index not in seen:
            seen.add(rec.index)
            records.append(rec)
    return header, records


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
    """

    def __init__(self, folder: Path, fingerprint: str, study: dict[str, Any]) -> None:
        self.folder = Path(folder)
        self.path = self.folder / JOURNAL
        self.fingerprint = fingerprint
        self.study = study
        self._fh: IO[str] | None = None

    def existing(self) -> list[RunRecord]:
        """Records already in the journal (``[]`` if there is none); ValueError if it is another campaign's."""
        if not self.path.exists():
            return []
        header, records = read_journal(self.path)
        if header.get("fingerprint") != self.fingerprint:
            raise InputError(f"{self.path} holds a different campaign ({header.get('name')!r}, other settings); "
                             f"use another --out folder")
        return records

    def open(self) -> None:
        """Create the folder and the header if needed, then open for appending."""
        self.folder.mkdir(parents=True, exist_ok=True)
        remove_stale_temps(self.folder)
        new = not self.path.exists() or self.path.stat().st_size == 0
        if not new:
            self._repair_tail()
        self._fh = self.path.open("a", encoding="utf-8")
        if new:
            header = {"journal": _MAGIC, "version": _VERSION, "name": self.study.get("name"),
                      "fingerprint": self.fingerprint, "study": self.study}
            self._fh.write(json.dumps(header, sort_keys=True) + "\n")
            self._fh.flush()

    def _repair_tail(self) -> None:
        """Drop a torn last line so that appended records start on a line of their own."""
        with self.path.open("rb+") as fh:
            data = fh.read()
            if data.endswith(b"\n"):
                return
            cut = data.rfind(b"\n") + 1
            fh.truncate(cut)

    def append(self, record: RunRecord) -> None:
        """Append one record and flush it to the operating system."""
        if self._fh is None:
            raise RuntimeError("journal is not open")
        self._fh.write(json.dumps(record.as_dict()) + "\n")
        self._fh.flush()

    def close(self) -> None:
        if self._fh is not None:
            self._fh.flush()
            os.fsync(self._fh.fileno())
            self._fh.close()
            self._fh = None


def remove_stale_temps(folder: Path) -> list[Path]:
    """Remove the tables' and summary's temporary files left in ``folder`` by a killed process."""
    return [p for name in (CSV_FILE, PARQUET_FILE, SUMMARY_FILE)
            for p in remove_stale(Path(folder) / name, kinds=("tmp",))]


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
