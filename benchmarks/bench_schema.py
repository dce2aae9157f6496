"""Benchmark: the schema engine (``mpadrc.config.schema``) beside jsonschema (Draft 2020-12).

Run ``python benchmarks/bench_schema.py [--repeats 7] [--large 1000]``; needs jsonschema (``pip install
jsonschema``, or the ``bench`` extra: ``pip install -e '.[bench]'``); without it the script says so and exits 0.

Issue 20 asks that home-made machinery be kept only where a benchmark or a missing feature says why.  The
standard tool for checking a parsed document against a declared schema is JSON Schema; its reference validator
for Python is jsonschema.  This script:

1. translates each of the project's three schemas (``scenario_schema``, ``campaign_schema``, ``report_schema``
   with the study extension the file names) into a Draft 2020-12 schema, keyword by keyword as far as JSON Schema
   reaches (what it cannot say is listed in part 3), and checks that jsonschema accepts every bundled file;
2. times, per bundled file (found through :func:`mpadrc.config.study_dirs`, as the loaders find them) and on a
   large generated scenario and campaign: our ``Schema.check`` as the loaders call it (the schema rebuilt from the
   controller registry at each call) and with a prebuilt schema, beside jsonschema's ``iter_errors`` with a
   prebuilt ``Draft202012Validator`` and the build of that validator; median and range of ``--repeats`` repeats,
   each long enough (>= 20 ms) to time;
3. lists what each can express, with a document that shows it;
4. prints, for the same bad inputs, our one-line message beside jsonschema's ``best_match`` error (its JSON path
   and message);
5. times ``import jsonschema`` in fresh processes beside ``python -c pass`` (what a file load would add).

The load average is printed before and after (2 shared cores: compare only figures of the same run).
"""

from __future__ import annotations

import argparse
import copy
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from _child import per_call

from mpadrc import _validate as _v
from mpadrc.config import read_toml, study_dirs
from mpadrc.config import schema as sc
from mpadrc.errors import ConfigError, InputError

DIALECT = "https://json-schema.org/draft/2020-12/schema"


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _spread(values: list[float], scale: float = 1e6, fmt: str = ",.1f") -> str:
    v = [x * scale for x in values]
    return f"{statistics.median(v):{fmt}} ({min(v):{fmt}}-{max(v):{fmt}})"


# ---------------------------------------------------------------------------- the translation
def field_js(f: sc.Field) -> dict[str, Any]:
    """A Field as JSON Schema (the closest it reaches; part 3 lists what is lost)."""
    out: dict[str, Any]
    if f.kind == "any":
        out = {}
    elif f.kind == "string":
        out = {"type": "string"}
        if f.choices:
            out["enum"] = list(f.choices)
        if f.nonempty:
            out["minLength"] = 1
    elif f.kind == "bool":
        out = {"type": "boolean"}
    elif f.kind in ("integer", "number"):
        out = {"type": f.kind}
        lo_open, hi_open = f.open in ("low", "both"), f.open in ("high", "both")
        if f.low is not None:
            out["exclusiveMinimum" if lo_open else "minimum"] = f.low
        if f.high is not None:
            out["exclusiveMaximum" if hi_open else "maximum"] = f.high
        if f.window:  # positive(): low = 0 open, so the window is [1e-19, 1e19]
            out["minimum"] = _v.MAGNITUDE_MIN
            out["maximum"] = min(f.high, _v.MAGNITUDE_MAX) if f.high is not None else _v.MAGNITUDE_MAX
    elif f.kind == "array":  # a number, a list or a matrix of numbers, each 0 or of magnitude in the window
        num = {
            "anyOf": [
                {"const": 0},
                {"type": "number", "minimum": _v.MAGNITUDE_MIN, "maximum": _v.MAGNITUDE_MAX},
                {"type": "number", "minimum": -_v.MAGNITUDE_MAX, "maximum": -_v.MAGNITUDE_MIN},
            ]
        }
        row = {"type": "array", "minItems": 1, "items": num}
        alts: list[dict[str, Any]] = [num, row, {"type": "array", "minItems": 1, "items": row}]
        if f.choices:
            alts.insert(0, {"enum": list(f.choices)})
        out = {"anyOf": alts}
    else:  # list
        lst: dict[str, Any] = {"type": "array"}
        if f.item is not None:
            lst["items"] = field_js(f.item)
        if f.nonempty:
            lst["minItems"] = 1
        if f.length is not None:
            lst["minItems"] = lst["maxItems"] = f.length
        if f.distinct:
            lst["uniqueItems"] = True
        out = {"anyOf": [field_js(f.item), lst]} if f.scalar and f.item is not None else lst
        if f.scalar and f.item is None:
            out = {}
    if f.default is not None:
        out["default"] = list(f.default) if isinstance(f.default, tuple) else f.default
    return out


def _table_js(t: sc.Table, tag: tuple[str, str] | None = None) -> dict[str, Any]:
    props = {k: field_js(f) for k, f in t.fields.items()}
    if tag is not None:
        props[tag[0]] = {"const": tag[1]}
    out: dict[str, Any] = {"type": "object", "properties": props, "additionalProperties": False}
    req = [k for k, f in t.fields.items() if f.required]
    if req:
        out["required"] = req
    return out


def _one_of_js(node: sc.OneOf, default: str | None) -> dict[str, Any]:
    """A tagged table: the tag's enum, then one if/then per variant (and one for the absent tag's default)."""
    branches: list[dict[str, Any]] = [
        {
            "if": {"properties": {node.tag: {"const": v}}, "required": [node.tag]},
            "then": _table_js(t, (node.tag, v)),
        }
        for v, t in node.variants.items()
    ]
    out: dict[str, Any] = {"type": "object", "properties": {node.tag: {"enum": list(node.variants)}}}
    if default is None:
        out["required"] = [node.tag]
    else:
        branches.append({"if": {"not": {"required": [node.tag]}}, "then": _table_js(node.variants[default])})
    out["allOf"] = branches
    return out


def node_js(node: Any, name: str = "") -> dict[str, Any]:
    if isinstance(node, sc.Table):
        return _table_js(node)
    if isinstance(node, sc.OneOf):
        default = node.default(name) if callable(node.default) else node.default
        return _one_of_js(node, default)
    if isinstance(node, sc.TableOf):
        if node.tables is not None:
            return {
                "type": "object",
                "properties": {k: node_js(v, k) for k, v in node.tables.items()},
                "additionalProperties": False,
            }
        each = node.each
        if isinstance(each, sc.OneOf) and callable(each.default):
            # a tag defaulting to the entry's name ([controllers.pd]): one rule per such name, the rest need it
            named = {v: _one_of_js(each, v) for v in each.variants if each.default(v) == v}
            return {"type": "object", "properties": named, "additionalProperties": _one_of_js(each, None)}
        return {"type": "object", "additionalProperties": node_js(each)}
    if isinstance(node, sc.ArrayOf):
        out = {"type": "array", "items": node_js(node.table)}
        if node.nonempty:
            out["minItems"] = 1
        return out
    raise TypeError(node)


def schema_js(schema: sc.Schema, extra: tuple[str, ...] = (), quick: bool = False) -> dict[str, Any]:
    props = {k: node_js(v, k) for k, v in schema.sections.items()}
    for k in extra:
        props[k] = {}
    if quick:  # a report study's [quick.SECTION] tables take the same keys
        props["quick"] = {"type": "object", "properties": dict(props), "additionalProperties": False}
        props["quick"]["properties"].pop("quick", None)
    out: dict[str, Any] = {"$schema": DIALECT, "type": "object", "properties": props, "additionalProperties": False}
    req = [k for k, v in schema.sections.items() if v.required]
    if req:
        out["required"] = req
    return out


# ---------------------------------------------------------------------------- the files and their checks
class Case:
    """One document, our check of it (as its loader calls the schema) and the JSON Schema of that check."""

    def __init__(self, kind: str, name: str, data: Mapping[str, Any], folder: Path | None = None) -> None:
        from mpadrc.campaign.study import campaign_schema
        from mpadrc.report.extension import load_extension
        from mpadrc.report.study import report_schema
        from mpadrc.sim.scenario import scenario_schema

        self.kind, self.name, self.data = kind, name, data
        build: Callable[[], sc.Schema]
        if kind == "scenario":
            build, extra, quick = scenario_schema, ("plant",), False  # [plant]: config.plant_spec's own checks
        elif kind == "campaign":
            build, extra, quick = campaign_schema, (), False
        else:
            study = data.get("study", {})
            ext = load_extension(study.get("extension", ""), folder)
            build, extra, quick = (lambda: report_schema(ext)), ("quick",), True
        self.build, self.extra, self.quick = build, extra, quick
        self.schema = build()
        self.js = schema_js(self.schema, extra, quick)

    def ours(self, schema: sc.Schema, data: Mapping[str, Any]) -> None:
        schema.check(data, extra=self.extra)
        if self.quick:
            schema.check(data.get("quick", {}), prefix="quick.")

    def ours_as_loader(self, data: Mapping[str, Any]) -> None:
        self.ours(self.build(), data)


def bundled_cases() -> list[Case]:
    cases = []
    for folder in study_dirs():
        for path in sorted(folder.glob("*.toml")):
            data, _ = read_toml(path)
            kind = "report study" if "study" in data else "campaign" if "campaign" in data else "scenario"
            cases.append(Case(kind, path.name, data, folder))
    return cases


def large_cases(n: int) -> list[Case]:
    """A scenario with ``n`` more controller entries (each bundled entry copied, ``type`` given) and a waypoint
    reference of ``n`` moves; a campaign with ``[grid.mp-adrc]`` lists of ``n`` distinct values."""
    from mpadrc.config import analysis_dir, bundled_file

    scen, _ = read_toml(analysis_dir() / "two-link-arm-sim.toml")
    entries = list(scen["controllers"].items())
    for i in range(n):
        name, cfg = entries[i % len(entries)]
        scen["controllers"][f"{name}-{i}"] = {"type": cfg.get("type", name), **cfg}
    scen["reference"] = {
        "kind": "waypoints",
        "points": [[0.01 * k, -0.01 * k] for k in range(n + 1)],
        "start_times_s": [0.5 * k for k in range(n)],
        "durations_s": [0.4] * n,
    }
    path = bundled_file("campaign-quick")
    assert path is not None
    camp, _ = read_toml(path)
    camp["grid"] = {"mp-adrc": {"beta0_scale": [0.5 + k / n for k in range(n)], "p": [10.0 + k for k in range(n)]}}
    return [
        Case("scenario", f"generated: {n} more controllers, {n} waypoints", scen),
        Case("campaign", f"generated: 2 grid lists of {n}", camp, path.parent),
    ]


def timings(cases: list[Case], repeats: int, js: Any) -> None:
    print(
        f"{'file':48} {'kind':12} {'ours as loader':>22} {'ours, built':>22} {'jsonschema':>22} "
        f"{'validator build':>22} {'js / ours':>9}"
    )
    ratios = []
    for c in cases:
        validator = js.Draft202012Validator(c.js)
        errors = list(validator.iter_errors(c.data))
        assert not errors, (c.name, js.exceptions.best_match(errors))  # the translation accepts every real file
        loader = per_call(lambda c=c: c.ours_as_loader(c.data), repeats)
        built = per_call(lambda c=c: c.ours(c.schema, c.data), repeats)
        theirs = per_call(lambda c=c, v=validator: list(v.iter_errors(c.data)), repeats)
        make = per_call(lambda c=c: js.Draft202012Validator(c.js).is_valid({}), repeats)
        ratio = statistics.median(theirs) / statistics.median(built)
        ratios.append(ratio)
        print(
            f"{c.name[:48]:48} {c.kind:12} {_spread(loader):>22} {_spread(built):>22} {_spread(theirs):>22} "
            f"{_spread(make):>22} {ratio:8.1f}x",
            flush=True,
        )
    print(
        f"(us per call, median (min-max) of {repeats}; jsonschema / ours-built of the medians: "
        f"{min(ratios):.1f}x - {max(ratios):.1f}x)"
    )


# ---------------------------------------------------------------------------- what each expresses, and says
def _ours_message(case: Case, data: Mapping[str, Any]) -> str:
    try:
        case.ours(case.schema, data)
    except ConfigError as exc:
        return str(exc)
    return "(accepted)"


def _loader_message(data: Mapping[str, Any]) -> str:
    from mpadrc.sim.scenario import Scenario

    try:
        Scenario.from_dict(copy.deepcopy(dict(data)))
    except (ConfigError, InputError) as exc:
        return str(exc)
    return "(accepted)"


def _js_message(js: Any, case: Case, data: Mapping[str, Any]) -> str:
    errors = list(js.Draft202012Validator(case.js).iter_errors(data))
    if not errors:
        return "(accepted)"
    best = js.exceptions.best_match(errors)
    return f"{best.json_path}: {best.message}  [{len(errors)} error(s)]"


def _bad(base: Mapping[str, Any], section: str, key: str, value: Any) -> dict[str, Any]:
    d = copy.deepcopy(dict(base))
    d.setdefault(section, {})[key] = value
    return d


#: What each can say: (rule, ours, JSON Schema 2020-12 as jsonschema checks it); part 4 shows each with a document.
EXPRESSES: tuple[tuple[str, str, str], ...] = (
    ("unknown key refused", "yes, naming the valid keys", "yes (additionalProperties: false); names the key only"),
    ("dispatch by a tag (kind, type)", "OneOf", "yes: the tag's enum and one if/then per variant"),
    ("absent tag = the entry's name", "OneOf default", "yes: one properties rule per name (generated)"),
    ("defaults", "annotation; the loaders read it", "annotation only (default); jsonschema fills nothing"),
    ("finite numbers (TOML has nan, inf)", "yes", "no: JSON has no NaN; nan passes minimum/maximum"),
    ("integer, not 2.0", "yes", "no: 2.0 is an integer in JSON Schema"),
    ("bounds, choices, list length", "yes", "yes"),
    ("distinct entries", "yes", "yes (uniqueItems)"),
    ("increasing entries", "yes", "no"),
    ("magnitude window of numbers", "yes", "yes (anyOf of ranges); message names no rule"),
    ("number, list or rectangular matrix", "yes", "number/list/list of lists; not rectangular"),
    ("values returned normalised (float, tuple)", "yes", "no: validation only, a second pass needed"),
    ("one line naming the key path", "yes", "path of the table, not the key, for unknown keys"),
    ("every error at once", "no: the first", "yes (iter_errors)"),
    ("cross-key: Ts < duration, K+1 points", "in the loader", "no comparison of two values in 2020-12"),
    ("n-vectors of the plant's n", "in the loader", "no: n comes from another section (the plant)"),
    ("key reference in docs/files.md", "reference(), test-pinned", "none built in"),
)


def expresses() -> None:
    w = max(len(r[0]) for r in EXPRESSES)
    v = max(len(r[1]) for r in EXPRESSES)
    print(f"  {'rule':{w}}  {'ours':{v}}  JSON Schema 2020-12 (jsonschema)")
    for rule, ours, theirs in EXPRESSES:
        print(f"  {rule:{w}}  {ours:{v}}  {theirs}")


def messages(js: Any, scen: Case, camp: Case) -> None:
    base = scen.data
    ctrl = next(iter(base["controllers"]))  # the MP-ADRC entry of two-link-arm-sim.toml

    def gains(**kw: Any) -> dict[str, Any]:
        return _bad(base, "controllers", ctrl, {**base["controllers"][ctrl], **kw})

    def waypoints(starts: list[float]) -> dict[str, Any]:
        ref = {
            "kind": "waypoints",
            "points": [[0, 0], [1, 1], [2, 2]],
            "start_times_s": starts,
            "durations_s": [0.2] * 2,
        }
        return {**copy.deepcopy(dict(base)), "reference": ref}

    cases: list[tuple[str, Case, dict[str, Any]]] = [
        ("unknown key", scen, _bad(base, "scenario", "Tss", 1e-6)),
        ("unknown key in a tagged variant", scen, _bad(base, "reference", "amplitud", [0.1, 0.2])),
        ("unknown tag (OneOf by `type`)", scen, _bad({**base, "controllers": {}}, "controllers", "x", {"type": "pdd"})),
        ("tag absent, name not a type", scen, _bad({**base, "controllers": {}}, "controllers", "mine", {"p": 1.0})),
        ("unknown section", scen, {**copy.deepcopy(dict(base)), "extras": {"k": 1}}),
        ("list entry out of bounds", scen, _bad(base, "actuator", "tau_max", [1.0, -2.0])),
        ("NaN where a finite number > 0 is due", scen, _bad(base, "scenario", "duration", math.nan)),
        ("a float where an integer is due", scen, _bad(base, "scenario", "substeps", 2.0)),
        ("unknown choice", camp, _bad(camp.data, "parameters", "distribution", "cauchy")),
        ("repeated grid value (distinct)", camp, _bad(camp.data, "grid", "mp-adrc", {"beta0_scale": [0.5, 0.5]})),
        ("increasing list (waypoints start_times_s)", scen, waypoints([1.0, 0.5])),
        ("gain matrix entry 1e-30 (magnitude window)", scen, gains(beta0=[1e-30, 1.0])),
        ("bad value inside a tagged variant", scen, gains(beta0="x")),
        ("ragged matrix", scen, gains(beta0=[[1.0, 2.0], [3.0]])),
    ]
    for what, case, data in cases:
        print(f"* {what}\n    ours:       {_ours_message(case, data)}\n    jsonschema: {_js_message(js, case, data)}")
    print("\nrules across keys (in the loader for ours; JSON Schema 2020-12 has no comparison of two values):")
    for what, data in (
        ("Ts >= duration", _bad(base, "scenario", "Ts", 5.0)),
        ("3 waypoints, 1 start time", waypoints([0.0])),
        ("an n-vector of the wrong length (n from [plant])", _bad(base, "actuator", "tau_max", [1.0, 2.0, 3.0])),
    ):
        print(f"* {what}\n    ours (loader): {_loader_message(data)}\n    jsonschema:    {_js_message(js, scen, data)}")


def import_cost(rounds: int) -> None:
    cmds = {
        "python -c pass": "pass",
        "import jsonschema": "import jsonschema",
        "import numpy": "import numpy",
        "import mpadrc.config.schema": "import mpadrc.config.schema",
    }
    got: dict[str, list[float]] = {k: [] for k in cmds}
    for _ in range(rounds):
        for k, code in cmds.items():
            t = time.perf_counter()
            subprocess.run([sys.executable, "-c", code], check=True, env=dict(os.environ))
            got[k].append(time.perf_counter() - t)
    for k, v in got.items():
        print(f"  {k:30} {_spread(v, 1e3, '.0f')} ms")
    print("  (mpadrc.config.schema imports numpy, which every loader has imported already)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--large", type=int, default=1000, help="size of the generated documents")
    ap.add_argument("--import-rounds", type=int, default=5)
    args = ap.parse_args()
    try:
        import jsonschema
    except ImportError:
        print("skipped: jsonschema is not installed (pip install jsonschema, or pip install -e '.[bench]')")
        return
    from importlib.metadata import version

    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}, "
        f"jsonschema {version('jsonschema')} (Draft 2020-12)"
    )
    print(f"load before: {_load()}")
    cases = bundled_cases()
    print(f"\n1-2. the {len(cases)} bundled files and 2 generated ones (every one accepted by both):")
    timings([*cases, *large_cases(args.large)], args.repeats, jsonschema)
    print(f"load: {_load()}")
    scen = next(c for c in cases if c.name == "two-link-arm-sim.toml")
    camp = next(c for c in cases if c.name == "campaign-quick.toml")
    print("\n3. what each can express:")
    expresses()
    print("\n4. the same bad inputs (best_match: jsonschema's own pick of the most relevant error):")
    messages(jsonschema, scen, camp)
    print(f"\n5. fresh processes, {args.import_rounds} alternating rounds:")
    import_cost(args.import_rounds)
    print(f"load after: {_load()}")


if __name__ == "__main__":
    main()
