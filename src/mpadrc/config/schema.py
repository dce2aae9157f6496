"""One declarative schema engine for every TOML file (scenario, report study, campaign study).

A file's schema is data: a :class:`Schema` of sections, each a :class:`Table` of :class:`Field` s, a
:class:`TableOf` (``[controllers.NAME]``, ``[grid.TYPE]``: one sub-table per name) or a :class:`OneOf` (a table
whose keys depend on a tag such as ``kind`` or ``type``); :class:`ArrayOf` is an array of tables.  Checking a
parsed document raises :class:`~mpadrc.errors.ConfigError` with one line in one style for every file::

    [section] key: problem; valid: a, b, c      (an unknown key, name or choice)
    [section] key: must be finite and > 0, got -1.0
    [section] key[2]: must be a number, got 'x'  (an entry of a list)
    [section]: unknown section; valid: ...

Only the per-key rules live here (type, bounds, choices, unknown and required keys); what depends on several
keys or on the plant (an n-vector's length, a controller entry a scenario must have) stays with the file's loader,
which raises in the same style (:func:`fail`).  :func:`reference` prints the keys of a schema (``docs/files.md``
holds that reference; a test checks every key is there).

Why not jsonschema (issue 20; measured in ``benchmarks/bench_schema.py``, figures in ``benchmarks/README.md``):
translated keyword by keyword into Draft 2020-12, the three schemas lose four rules JSON Schema cannot state
(finite numbers: TOML has nan, which passes its bounds; an integer that is not 2.0; increasing lists;
rectangular matrices), and its messages name the enclosing table instead of an unknown key, never the valid
keys, and not the entry of a number-or-list (``$.scenario: Additional properties are not allowed ('Tss' was
unexpected)`` beside ``[scenario] Tss: unknown key; valid: Ts, ...``): the messages tests/config pins would need
an adapter per keyword.  jsonschema also takes 7-22x our time on the bundled files (0.2-5 ms against
0.02-0.65 ms a check, both small beside a load).  What it does that this does not: report every error at once.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Union

import numpy as np

from mpadrc import _validate as _v
from mpadrc.errors import ConfigError

__all__ = [
    "Field",
    "Table",
    "TableOf",
    "OneOf",
    "ArrayOf",
    "Schema",
    "fail",
    "where",
    "reference",
    "string",
    "boolean",
    "integer",
    "number",
    "positive",
    "list_of",
    "array",
    "anything",
    "keys",
    "file_reference",
]

_KINDS = ("string", "bool", "integer", "number", "list", "array", "any")


def where(section: str, key: str | None = None) -> str:
    """The label of a key in messages: ``[section] key`` (or ``[section]``)."""
    return f"[{section}]" if key is None else f"[{section}] {key}"


def fail(label: str, problem: str) -> ConfigError:
    """The error of a bad value: ``label: problem`` on one line (raise the result)."""
    return ConfigError(f"{label}: {problem}")


def _valid(names: Sequence[str]) -> str:
    return ", ".join(names)


@dataclass(frozen=True)
class Field:
    """One key: its kind, default and rule.

    Attributes
    ----------
    kind : {"string", "bool", "integer", "number", "list", "array", "any"}
        ``array``: a number, a list or a matrix of finite numbers (or a string of ``choices``); ``any``: passed
        on unchecked (the class it is given to checks it).
    default : object
        The value when the key is absent (None: none; the loader decides).
    required : bool
    low, high : float, optional
        Bounds of a number or an integer (included unless named in ``open``).
    open : {"", "low", "high", "both"}
        Which bounds are excluded.
    choices : tuple of str
        The allowed strings (a string field, or the strings an ``array`` field takes).
    item : Field, optional
        The rule of each entry of a list.
    length : int, optional
        The exact number of entries of a list.
    nonempty : bool
        A list (or a string) must not be empty.
    distinct, increasing : bool
        A list's entries must be distinct / strictly increasing.
    scalar : bool
        A lone value stands for a list (broadcast by the loader); it is returned as the checked item.
    window : bool
        A number (every ``positive`` field) must also be of magnitude in ``[MAGNITUDE_MIN, MAGNITUDE_MAX]`` =
        [1e-19, 1e19] (:func:`mpadrc._validate.magnitude`: products of up to 16 such values stay finite, normal
        floats).  An ``array`` field's entries are always 0 or of magnitude in that window.
    doc : str
        What the key means (the reference of :func:`reference`).
    """

    kind: str
    default: Any = None
    required: bool = False
    low: float | None = None
    high: float | None = None
    open: str = ""
    choices: tuple[str, ...] = ()
    item: Field | None = None
    length: int | None = None
    nonempty: bool = False
    distinct: bool = False
    increasing: bool = False
    scalar: bool = False
    doc: str = ""
    window: bool = False

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ValueError(f"Field kind must be one of {', '.join(_KINDS)}, got {self.kind!r}")  # a schema bug
        if self.open not in ("", "low", "high", "both"):
            raise ValueError(f"Field open must be '', 'low', 'high' or 'both', got {self.open!r}")

    # ------------------------------------------------------------------ rules in words
    def bounds(self) -> str:
        """The bounds in words: ``> 0``, ``>= 2``, ``in (0, 1]`` (empty without bounds)."""
        lo_open = self.open in ("low", "both")
        hi_open = self.open in ("high", "both")
        if self.low is not None and self.high is not None:
            return f"in {'(' if lo_open else '['}{_num(self.low)}, {_num(self.high)}{')' if hi_open else ']'}"
        if self.low is not None:
            return f"{'>' if lo_open else '>='} {_num(self.low)}"
        if self.high is not None:
            return f"{'<' if hi_open else '<='} {_num(self.high)}"
        return ""

    def describe(self) -> str:
        """The rule in words (the reference's column)."""
        b = self.bounds()
        if self.kind == "string":
            return "one of " + ", ".join(f'"{c}"' for c in self.choices) if self.choices else "string"
        if self.kind == "bool":
            return "true or false"
        if self.kind == "integer":
            return f"integer {b}".strip()
        if self.kind == "number":
            return f"number {b}".strip()
        if self.kind == "list":
            what = self.item.plural() if self.item is not None else "values"
            n = f"{self.length} " if self.length else ""
            text = f"list of {n}{what}"
            one = self.item.describe() if self.item is not None else "a value"
            return f"{one} or {text}" if self.scalar else text
        if self.kind == "array":
            alt = "".join(f' or "{c}"' for c in self.choices)
            return f"number, list or matrix{alt}"
        return "checked by its class"

    def plural(self) -> str:
        """The rule of several values (a list's entries): ``numbers > 0``, ``strings``."""
        if self.kind == "list" and self.item is not None:
            lists = f"lists of {self.item.plural()}"
            return f"{self.item.plural()} or {lists}" if self.scalar else lists
        text = self.describe()
        for one, many in (
            ("string", "strings"),
            ("number", "numbers"),
            ("integer", "integers"),
            ("true or false", "booleans"),
            ("list of", "lists of"),
        ):
            if text.startswith(one):
                return many + text[len(one) :]
        if text.startswith("one of"):
            return "names, " + text
        return text

    def _in_bounds(self, x: float) -> bool:
        lo_open = self.open in ("low", "both")
        hi_open = self.open in ("high", "both")
        if self.low is not None and (x <= self.low if lo_open else x < self.low):
            return False
        return not (self.high is not None and (x >= self.high if hi_open else x > self.high))

    # ------------------------------------------------------------------ checking
    def check(self, value: Any, label: str) -> Any:
        """The checked value (numbers as float, lists as tuples); raises ConfigError naming ``label``."""
        k = self.kind
        if k == "any":
            return value
        if k == "string":
            if not isinstance(value, str):
                raise fail(label, f"must be a string, got {_v.shown(value)}")
            if self.nonempty and not value:
                raise fail(label, "must be a non-empty string")
            if self.choices and value not in self.choices:
                raise fail(label, f"unknown {_v.shown(value)}; valid: {_valid(self.choices)}")
            return value
        if k == "bool":
            if not isinstance(value, bool):
                raise fail(label, f"must be true or false, got {_v.shown(value)}")
            return value
        if k == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                raise fail(label, f"must be an integer, got {_v.shown(value)}")
            if not self._in_bounds(value):
                raise fail(label, f"must be {self.bounds()}, got {_v.shown(value)}")
            return value
        if k == "number":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise fail(label, f"must be a number, got {_v.shown(value)}")
            x = float(value)
            if not math.isfinite(x) or not self._in_bounds(x):
                b = self.bounds()
                raise fail(label, f"must be finite{' and ' + b if b else ''}, got {_v.shown(value)}")
            if self.window and x != 0.0 and not _v.MAGNITUDE_MIN <= abs(x) <= _v.MAGNITUDE_MAX:
                raise fail(label, f"must be of magnitude in {_WINDOW}, got {_v.shown(value)}")
            return x
        if k == "array":
            if isinstance(value, str) and self.choices:
                if value not in self.choices:
                    raise fail(label, f"unknown {_v.shown(value)}; valid: {_valid(self.choices)}")
                return value
            arr = _v._float_array(value) if not _holds_bool(value) else None
            if arr is None:
                raise fail(label, "must be a number, a list or a matrix of numbers")
            if arr.size == 0 or not np.all(np.isfinite(arr)):
                raise fail(label, f"must be finite numbers, got {_v.shown(value)}")
            a = np.abs(arr)
            if np.any((a != 0.0) & ((a < _v.MAGNITUDE_MIN) | (a > _v.MAGNITUDE_MAX))):
                raise fail(label, f"entries must be 0 or of magnitude in {_WINDOW}, got {_v.shown(value)}")
            return value
        return self._check_list(value, label)

    def _check_list(self, value: Any, label: str) -> Any:
        item = self.item
        if self.scalar and not isinstance(value, list):
            if item is None:
                return value
            return item.check(value, label)
        if not isinstance(value, list) or (self.nonempty and not value):
            what = f" of {item.plural()}" if item is not None and item.kind != "any" else ""
            lead = f"{item.describe()} or a " if self.scalar and item is not None else ""
            raise fail(
                label, f"must be a {lead}{'non-empty ' if self.nonempty else ''}list{what}, got {_v.shown(value)}"
            )
        if self.length is not None and len(value) != self.length:
            raise fail(label, f"must have {self.length} entries, got {_v.shown(value)}")
        out = tuple(value) if item is None else tuple(item.check(v, f"{label}[{i}]") for i, v in enumerate(value))
        if self.distinct and len({_hashable(v) for v in out}) != len(out):
            raise fail(label, f"entries must be distinct, got {_v.shown(value)}")
        if self.increasing and any(b <= a for a, b in zip(out, out[1:], strict=False)):
            raise fail(label, f"entries must be increasing, got {_v.shown(value)}")
        return out


#: The magnitude window of numbers in words (:data:`mpadrc._validate.MAGNITUDE_MAX`).
_WINDOW = (
    f"[{_v.MAGNITUDE_MIN:g}, {_v.MAGNITUDE_MAX:g}] (products of up to {_v.PRODUCT_DEGREE} such values stay "
    "finite floats)"
)


def _holds_bool(value: Any) -> bool:
    """Whether ``value`` is a bool or a (nested) list holding one (TOML's true/false are not numbers)."""
    if isinstance(value, (list, tuple)):
        return any(_holds_bool(v) for v in value)
    return isinstance(value, (bool, np.bool_))


def _num(x: float) -> str:
    return str(x) if isinstance(x, int) else f"{x:g}"


def _hashable(v: Any) -> Any:
    return tuple(_hashable(x) for x in v) if isinstance(v, (list, tuple)) else v


# ---------------------------------------------------------------------------- field constructors
def string(
    default: Any = None, *, choices: Sequence[str] = (), nonempty: bool = False, required: bool = False, doc: str = ""
) -> Field:
    return Field("string", default, required, choices=tuple(choices), nonempty=nonempty, doc=doc)


def boolean(default: Any = None, *, required: bool = False, doc: str = "") -> Field:
    return Field("bool", default, required, doc=doc)


def integer(
    default: Any = None, *, low: int | None = None, high: int | None = None, required: bool = False, doc: str = ""
) -> Field:
    return Field("integer", default, required, low=low, high=high, doc=doc)


def number(
    default: Any = None,
    *,
    low: float | None = None,
    high: float | None = None,
    open: str = "",
    required: bool = False,
    doc: str = "",
) -> Field:
    return Field("number", default, required, low=low, high=high, open=open, doc=doc)


def positive(
    default: Any = None, *, high: float | None = None, high_open: bool = False, required: bool = False, doc: str = ""
) -> Field:
    """A finite number > 0 (optionally bounded above) of magnitude in [1e-19, 1e19] (``window``)."""
    return Field(
        "number", default, required, low=0.0, high=high, open="both" if high_open else "low", doc=doc, window=True
    )


def list_of(
    item: Field | None,
    default: Any = None,
    *,
    nonempty: bool = True,
    length: int | None = None,
    distinct: bool = False,
    increasing: bool = False,
    scalar: bool = False,
    required: bool = False,
    doc: str = "",
) -> Field:
    return Field(
        "list",
        default,
        required,
        item=item,
        nonempty=nonempty,
        length=length,
        distinct=distinct,
        increasing=increasing,
        scalar=scalar,
        doc=doc,
    )


def array(default: Any = None, *, choices: Sequence[str] = (), required: bool = False, doc: str = "") -> Field:
    return Field("array", default, required, choices=tuple(choices), doc=doc)


def anything(default: Any = None, *, doc: str = "") -> Field:
    return Field("any", default, doc=doc)


# ---------------------------------------------------------------------------- tables
Node = Union["Table", "TableOf", "OneOf", "ArrayOf"]


def _as_table(raw: Any, label: str) -> Mapping[str, Any]:
    if not isinstance(raw, Mapping):
        raise fail(where(label), "must be a table")
    return raw


@dataclass(frozen=True, eq=False)
class Table:
    """A table of keys (a section, or one ``[controllers.NAME]`` entry).

    ``fields`` maps each key to its :class:`Field`; ``required`` makes the table itself required in its
    parent.
    """

    fields: Mapping[str, Field]
    doc: str = ""
    required: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "fields", MappingProxyType(dict(self.fields)))

    def check(self, raw: Any, label: str) -> dict[str, Any]:
        """The given keys, checked (defaults are not filled in: :meth:`defaults`)."""
        raw = _as_table(raw, label)
        out: dict[str, Any] = {}
        for key, value in raw.items():
            f = self.fields.get(key)
            if f is None:
                raise fail(where(label, key), f"unknown key; valid: {_valid(sorted(self.fields))}")
            out[key] = f.check(value, where(label, key))
        for key, f in self.fields.items():
            if f.required and key not in raw:
                raise fail(where(label, key), "required" + (f" ({f.doc})" if f.doc else ""))
        return out

    def defaults(self) -> dict[str, Any]:
        return {k: f.default for k, f in self.fields.items()}

    def keys(self) -> tuple[str, ...]:
        return tuple(self.fields)


@dataclass(frozen=True, eq=False)
class OneOf:
    """A table whose keys depend on its ``tag`` key (``kind = "sinusoid"``, ``type = "pd"``).

    ``variants`` maps each tag value to its :class:`Table` (the tag key itself is implied); ``default`` is the
    tag when the key is absent (a string, or a function of the entry's name; None: the tag is required).
    """

    tag: str
    variants: Mapping[str, Table]
    default: str | Callable[[str], str | None] | None = None
    doc: str = ""
    required: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "variants", MappingProxyType(dict(self.variants)))

    def choose(self, raw: Mapping[str, Any], label: str) -> str:
        name = label.rpartition(".")[2]
        default = self.default(name) if callable(self.default) else self.default
        tag = raw.get(self.tag, default)
        if tag not in self.variants:
            got = "required" if tag is None else f"unknown {_v.shown(tag)}"
            raise fail(where(label, self.tag), f"{got}; valid: {_valid(tuple(self.variants))}")
        return tag

    def check(self, raw: Any, label: str) -> dict[str, Any]:
        """The checked keys, with the tag."""
        raw = _as_table(raw, label)
        tag = self.choose(raw, label)
        table = self.variants[tag]
        body = {k: v for k, v in raw.items() if k != self.tag}
        valid = sorted({*table.fields, self.tag})
        for key in body:
            if key not in table.fields:
                raise fail(where(label, key), f"unknown key; valid: {_valid(valid)}")
        return {self.tag: tag, **table.check(body, label)}


@dataclass(frozen=True, eq=False)
class TableOf:
    """Sub-tables named by the user (``[controllers.NAME]``) or by a fixed list (``[grid.TYPE]``).

    ``each`` checks every sub-table; or ``tables`` maps each allowed name to its own rule (then an unknown
    name is an error, ``noun`` naming what the names are).
    """

    each: Table | OneOf | None = None
    tables: Mapping[str, Table | OneOf] | None = None
    noun: str = "name"
    doc: str = ""
    required: bool = False

    def check(self, raw: Any, label: str) -> dict[str, dict[str, Any]]:
        raw = _as_table(raw, label)
        out: dict[str, dict[str, Any]] = {}
        for name, sub in raw.items():
            sub_label = f"{label}.{name}"
            rule = self.each
            if self.tables is not None:
                rule = self.tables.get(name)
                if rule is None:
                    raise fail(where(sub_label), f"unknown {self.noun}; valid: {_valid(tuple(self.tables))}")
            assert rule is not None, "a TableOf rule sets each or tables"  # the schema's own definition
            out[name] = rule.check(sub, sub_label)
        return out


@dataclass(frozen=True, eq=False)
class ArrayOf:
    """An array of tables (``[[section]]``), each checked by ``table``; the label of entry i is ``section[i]``."""

    table: Table | OneOf
    nonempty: bool = False
    doc: str = ""
    required: bool = False

    def check(self, raw: Any, label: str) -> tuple[dict[str, Any], ...]:
        if not isinstance(raw, list) or not all(isinstance(t, Mapping) for t in raw):
            raise fail(where(label), "must be an array of tables ([[" + label + "]])")
        if self.nonempty and not raw:
            raise fail(where(label), "must have at least one table")
        return tuple(self.table.check(t, f"{label}[{i}]") for i, t in enumerate(raw))


@dataclass(frozen=True, eq=False)
class Schema:
    """A whole file: its sections (each a Table, TableOf, OneOf or ArrayOf)."""

    sections: Mapping[str, Node]
    doc: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "sections", MappingProxyType(dict(self.sections)))

    def check(self, data: Any, prefix: str = "", extra: Sequence[str] = ()) -> dict[str, Any]:
        """The document's sections, checked (absent sections are left out).

        ``prefix`` labels nested documents (``quick.`` for a report study's ``[quick.SECTION]`` tables);
        ``extra`` names further sections the caller checks itself (they are passed through).
        """
        if not isinstance(data, Mapping):
            raise ConfigError(f"{prefix.rstrip('.') or 'the file'}: must be a table")
        valid = sorted({*self.sections, *extra})
        out: dict[str, Any] = {}
        for name, raw in data.items():
            if name in extra:
                out[name] = raw
                continue
            node = self.sections.get(name)
            if node is None:
                raise fail(where(f"{prefix}{name}"), f"unknown section; valid: {_valid(valid)}")
            out[name] = node.check(raw, f"{prefix}{name}")
        for name, node in self.sections.items():
            if node.required and name not in data:
                raise fail(where(f"{prefix}{name}"), "required section" + (f" ({node.doc})" if node.doc else ""))
        return out


# ---------------------------------------------------------------------------- the reference
def _rows(node: Node, label: str) -> list[tuple[str, str, str, str, str]]:
    rows: list[tuple[str, str, str, str, str]] = []
    if isinstance(node, Table):
        for key, f in node.fields.items():
            default = "" if f.default is None else _toml(f.default)
            rows.append((f"[{label}]", key, f.describe() + (" (required)" if f.required else ""), default, f.doc))
    elif isinstance(node, OneOf):
        tags = "one of " + ", ".join(f'"{v}"' for v in node.variants)
        rows.append(
            (f"[{label}]", node.tag, tags, _toml(node.default) if isinstance(node.default, str) else "", node.doc)
        )
        for tag, table in node.variants.items():
            rows += [(f'[{label}] {node.tag} = "{tag}"', *r[1:]) for r in _rows(table, label)]
    elif isinstance(node, TableOf):
        if node.tables is not None:
            for name, sub in node.tables.items():
                rows += _rows(sub, f"{label}.{name}")
        elif node.each is not None:
            rows += _rows(node.each, f"{label}.NAME")
    elif isinstance(node, ArrayOf):
        rows += _rows(node.table, f"[{label}]")
    return rows


def _toml(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return f"{v:g}" if isinstance(v, float) else str(v)


def reference(schema: Schema, title: str = "") -> str:
    """The keys of a schema as a Markdown table (section, key, value, default, meaning)."""
    lines = [f"### {title}", ""] if title else []
    lines += ["| section | key | value | default | meaning |", "|---|---|---|---|---|"]
    for name, node in schema.sections.items():
        for sec, key, rule, default, doc in _rows(node, name):
            cells = (f"`{sec}`", f"`{key}`", rule, f"`{default}`" if default else "", doc)
            lines.append("| " + " | ".join(c.replace("|", "/") for c in cells) + " |")
    return "\n".join(lines) + "\n"


def keys(schema: Schema) -> set[str]:
    """Every key name of a schema (for the documentation check)."""
    return {row[1] for name, node in schema.sections.items() for row in _rows(node, name)}


def file_reference() -> str:
    """The key reference of the three file types (``docs/files.md``, section "Key reference")."""
    from mpadrc.campaign.study import campaign_schema
    from mpadrc.report.study import report_schema
    from mpadrc.sim.scenario import scenario_schema

    parts = [
        reference(scenario_schema(), "Scenario files"),
        reference(report_schema(), "Report study files"),
        reference(campaign_schema(), "Campaign study files"),
    ]
    return "\n".join(parts)


if __name__ == "__main__":  # python -m mpadrc.config.schema: the key reference of docs/files.md
    from mpadrc.config.schema import file_reference as _reference  # the package's classes, not __main__'s

    print(_reference(), end="")
