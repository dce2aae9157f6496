"""Result types of a study: tables, figure data, sections and the whole study (all frozen).

Compute and drawing are apart: :func:`mpadrc.report.compute_study`
returns a :class:`StudyResults` holding only numbers and text; the writer
(:mod:`mpadrc.report.writer`) turns it into files and draws every
:class:`FigureData` through :mod:`mpadrc.plotting.report`.  The numbers a
figure is drawn from are exactly the ones saved beside it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from mpadrc.errors import InputError

__all__ = [
    "Table",
    "FigureData",
    "Subsection",
    "SectionResult",
    "StudyResults",
    "StudyContext",
    "WorkUnits",
    "handoff",
    "slug",
    "fmt",
]


def slug(text: str) -> str:
    """The anchor a code-hosting site gives a Markdown heading ``text`` (lower case, spaces to '-')."""
    s = text.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def fmt(x: Any, digits: int = 4) -> str:
    """A table cell of ``x``: numbers to ``digits`` significant figures, booleans as yes/no, None as '-'."""
    if x is None:
        return "-"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        v = float(x)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return f"{v:.{digits}g}"
    if isinstance(x, complex):
        return f"{x.real:.{digits}g}{x.imag:+.{digits}g}j"
    return str(x)


@dataclass(frozen=True)
class Table:
    """A table of the report: an id (its CSV file name), a caption, column names and rows of plain values.

    Cells are numbers, strings, booleans or None; :func:`fmt` renders them.
    """

    id: str
    caption: str
    columns: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]
    note: str = ""

    def __post_init__(self) -> None:
        if not self.rows:
            raise InputError(f"table {self.id!r} has no rows")
        for r in self.rows:
            if len(r) != len(self.columns):
                raise InputError(f"table {self.id!r}: a row has {len(r)} cells for {len(self.columns)} columns")

    def column(self, name: str) -> list[Any]:
        """The values of the column called ``name``, one per row."""
        i = self.columns.index(name)
        return [r[i] for r in self.rows]

    def as_dict(self) -> dict[str, Any]:
        """The table as plain values: id, caption, columns, rows (lists), note."""
        return {
            "id": self.id,
            "caption": self.caption,
            "columns": list(self.columns),
            "rows": [list(r) for r in self.rows],
            "note": self.note,
        }


@dataclass(frozen=True, eq=False)
class FigureData:
    """A figure to draw: ``kind`` names a function of :mod:`mpadrc.plotting.report`, ``data`` its numbers.

    ``data`` maps names to arrays, numbers, strings or frozen library result
    objects (e.g. a :class:`~mpadrc.linear.discs.GershgorinResult`); the writer saves
    it as JSON beside the figure (:meth:`saved_data`: numbers already saved with
    another figure are referenced, not repeated).
    """

    id: str
    caption: str
    kind: str
    data: Mapping[str, Any]
    #: keys of ``data`` whose numbers are already saved with other figures: key -> {name: figure id}
    data_refs: Mapping[str, Mapping[str, str]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "data", MappingProxyType(dict(self.data)))
        object.__setattr__(self, "data_refs", MappingProxyType(dict(self.data_refs)))

    def saved_data(self) -> dict[str, Any]:
        """``data`` with the referenced keys replaced by the data files that hold their numbers."""
        out = dict(self.data)
        for key, refs in self.data_refs.items():
            out[key] = {name: f"data/{fid}.json" for name, fid in refs.items()}
        return out


@dataclass(frozen=True)
class StudyContext:
    """What :func:`mpadrc.report.compute_study` computes before the sections and hands every one of them.

    Attributes
    ----------
    proposal : TuningProposal or None
        The workbench's own tuning (:func:`mpadrc.linear.proposal.propose_tuning`) when ``[tuning] propose``.
    proposal_tuning : Tuning or None
        That proposal as a :class:`~mpadrc.report.sections.common.Tuning` (entry ``"workbench-proposal"``).
    proposal_scenario : str or None
        The scenario it was designed on.
    extension : ReportExtension or None
        The study's extension (:mod:`mpadrc.report.extension`), None for a study without one.
    prefetched : concurrent.futures.Future or None
        The study extension's ``prefetch`` running beside the numerics (:mod:`mpadrc.report.extension`), or
        None (the section computes it in place).
    """

    proposal: Any = None
    proposal_tuning: Any = None
    proposal_scenario: str | None = None
    extension: Any = None
    prefetched: Any = None


@dataclass(frozen=True)
class WorkUnits:
    """A section's share of a build's progress: ``stages`` computed, ``figures`` drawn (known before the build)."""

    key: str
    stages: int
    figures: int


def handoff(section: SectionResult, kind: type):
    """``section.data``, the typed record a section hands the others, checked to be a ``kind`` (a frozen dataclass
    of the producing module)."""
    if not isinstance(section.data, kind):
        raise TypeError(f"section {section.key!r} hands over {type(section.data).__name__}, not {kind.__name__}")
    return section.data


@dataclass(frozen=True)
class Subsection:
    """A titled part of a section, shown after the section's own text, tables and figures.

    Its heading is numbered by the section that holds it (:meth:`SectionResult.subsection_heading`).
    """

    key: str
    title: str
    paragraphs: tuple[str, ...]
    tables: tuple[Table, ...]
    figures: tuple[FigureData, ...]
    data: Mapping[str, Any] = field(default_factory=dict, repr=False)


@dataclass(frozen=True)
class SectionResult:
    """One section: its number and title, computed paragraphs, tables and figures, and its subsections.

    ``data`` is what the section hands later sections (a frozen dataclass of its module, read by attribute
    through :func:`handoff`), or a read-only mapping of figures of its own that no section reads.
    """

    number: int
    key: str
    title: str
    paragraphs: tuple[str, ...]
    tables: tuple[Table, ...]
    figures: tuple[FigureData, ...]
    data: Any = field(default_factory=dict, repr=False)
    subsections: tuple[Subsection, ...] = ()

    @property
    def heading(self) -> str:
        return f"{self.number}. {self.title}"

    @property
    def anchor(self) -> str:
        return slug(self.heading)

    def subsection_heading(self, sub: Subsection) -> str:
        """``"<number>.<i> <title>"`` of the subsection ``sub``, ``i`` counting this section's subsections from 1."""
        return f"{self.number}.{self.subsections.index(sub) + 1} {sub.title}"

    @property
    def all_tables(self) -> tuple[Table, ...]:
        """The section's tables, then its subsections' (report order)."""
        return self.tables + tuple(t for sub in self.subsections for t in sub.tables)

    @property
    def all_figures(self) -> tuple[FigureData, ...]:
        """The section's figures, then its subsections' (report order)."""
        return self.figures + tuple(f for sub in self.subsections for f in sub.figures)

    def subsection(self, key: str) -> Subsection:
        """The subsection with key ``key`` (KeyError naming the keys there are)."""
        for sub in self.subsections:
            if sub.key == key:
                return sub
        raise KeyError(f"section {self.key!r} has no subsection {key!r}; has {[s.key for s in self.subsections]}")

    def table(self, table_id: str) -> Table:
        """The table with id ``table_id``, in this section or its subsections (KeyError if none)."""
        for t in self.all_tables:
            if t.id == table_id:
                return t
        raise KeyError(f"section {self.key!r} has no table {table_id!r}; has {[t.id for t in self.all_tables]}")


@dataclass(frozen=True)
class StudyResults:
    """Everything a report shows: metadata and the sections in report order."""

    title: str
    meta: Mapping[str, Any]
    sections: tuple[SectionResult, ...]

    def section(self, key: str) -> SectionResult:
        """The section with key ``key`` (KeyError naming the keys there are)."""
        for s in self.sections:
            if s.key == key:
                return s
        raise KeyError(f"no section {key!r}; have {[s.key for s in self.sections]}")

    def table(self, table_id: str) -> Table:
        """The table with id ``table_id`` in any section (KeyError if none)."""
        for s in self.sections:
            for t in s.all_tables:
                if t.id == table_id:
                    return t
        raise KeyError(f"no table {table_id!r}")
