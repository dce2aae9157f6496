"""The schema engine: one message style for every fault, the same fault worded the same in the three file types,
and every key of the three schemas documented in docs/files.md."""

from __future__ import annotations

import copy
import math
import re
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mpadrc.campaign.study import CampaignStudy, campaign_schema
from mpadrc.config import analysis_dir, bundled_file
from mpadrc.config import schema as sc
from mpadrc.errors import ConfigError
from mpadrc.report.study import ReportStudy, report_schema
from mpadrc.sim.scenario import Scenario, scenario_schema

ANALYSIS = analysis_dir()
DOCS = Path(__file__).parents[2] / "docs" / "files.md"


def _msg(fn, *args) -> str:
    with pytest.raises(ConfigError) as exc:
        fn(*args)
    text = str(exc.value)
    assert "\n" not in text, text
    return text


# ------------------------------------------------------------------ fields
@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        (sc.string(), 3, "[s] k: must be a string, got 3"),
        (sc.string(choices=("a", "b")), "c", "[s] k: unknown 'c'; valid: a, b"),
        (sc.string(nonempty=True), "", "[s] k: must be a non-empty string"),
        (sc.boolean(), "yes", "[s] k: must be true or false, got 'yes'"),
        (sc.integer(low=1), 2.5, "[s] k: must be an integer, got 2.5"),
        (sc.integer(low=1), True, "[s] k: must be an integer, got True"),
        (sc.integer(low=2), 1, "[s] k: must be >= 2, got 1"),
        (sc.integer(low=1, high=10), 11, "[s] k: must be in [1, 10], got 11"),
        (sc.number(), "1", "[s] k: must be a number, got '1'"),
        (sc.number(), math.nan, "[s] k: must be finite, got nan"),
        (sc.positive(), -1.0, "[s] k: must be finite and > 0, got -1.0"),
        (sc.positive(), math.inf, "[s] k: must be finite and > 0, got inf"),
        (sc.positive(high=1.0), 2.0, "[s] k: must be finite and in (0, 1], got 2.0"),
        (sc.positive(high=100.0, high_open=True), 100.0, "[s] k: must be finite and in (0, 100), got 100.0"),
        (sc.number(low=0.0), -0.5, "[s] k: must be finite and >= 0, got -0.5"),
        (sc.list_of(sc.positive()), [], "[s] k: must be a non-empty list of numbers > 0, got []"),
        (sc.list_of(sc.positive()), 3.0, "[s] k: must be a non-empty list of numbers > 0, got 3.0"),
        (sc.list_of(sc.positive()), [1.0, -2.0], "[s] k[1]: must be finite and > 0, got -2.0"),
        (sc.list_of(sc.list_of(sc.number())), [[1.0], [2.0, "x"]], "[s] k[1][1]: must be a number, got 'x'"),
        (sc.list_of(sc.number(), distinct=True), [1.0, 1.0], "[s] k: entries must be distinct, got [1.0, 1.0]"),
        (
            sc.list_of(sc.positive(), length=2, increasing=True),
            [2.0, 1.0],
            "[s] k: entries must be increasing, got [2.0, 1.0]",
        ),
        (sc.list_of(sc.positive(), length=2), [1.0], "[s] k: must have 2 entries, got [1.0]"),
        (sc.array(), [[1.0, math.nan]], "[s] k: must be finite numbers, got [[1.0, nan]]"),
        (sc.array(), "x", "[s] k: must be a number, a list or a matrix of numbers"),
        (sc.array(choices=("nominal",)), "nominl", "[s] k: unknown 'nominl'; valid: nominal"),
    ],
)
def test_a_bad_value_is_one_line_naming_the_key(field, value, message):
    assert _msg(field.check, value, "[s] k") == message


@pytest.mark.parametrize(
    ("field", "value", "out"),
    [
        (sc.positive(), 3, 3.0),
        (sc.integer(low=0), 0, 0),
        (sc.list_of(sc.positive(), scalar=True), 2, 2.0),  # a lone number stands for the list
        (sc.list_of(sc.positive(), scalar=True), [1, 2], (1.0, 2.0)),
        (sc.list_of(sc.string(), nonempty=False), [], ()),
        (sc.array(choices=("nominal",)), "nominal", "nominal"),
        (sc.array(), [[1, 0], [0, 1]], [[1, 0], [0, 1]]),
        (sc.anything(), {"x": 1}, {"x": 1}),
    ],
)
def test_a_good_value_is_returned_normalized(field, value, out):
    got = field.check(value, "[s] k")
    assert got == out and type(got) is type(out)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    value=st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-(10**6), 10**6),
        st.booleans(),
        st.text(max_size=3),
        st.none(),
    ),
    low=st.floats(-10, 10),
    width=st.floats(0.1, 10),
    open_=st.sampled_from(["", "low", "high", "both"]),
)
def test_a_number_is_accepted_exactly_when_finite_and_inside_its_bounds(value, low, width, open_):
    f = sc.number(low=low, high=low + width, open=open_)
    is_num = isinstance(value, (int, float)) and not isinstance(value, bool)
    inside = (
        is_num
        and math.isfinite(value)
        and (low < value if open_ in ("low", "both") else low <= value)
        and (value < low + width if open_ in ("high", "both") else value <= low + width)
    )
    if inside:
        assert f.check(value, "[s] k") == float(value)
    else:
        msg = _msg(f.check, value, "[s] k")
        assert msg.startswith("[s] k: must be ") and msg.endswith(f"got {value!r}")


# ------------------------------------------------------------------ tables
def test_tables_name_unknown_and_required_keys_and_sections():
    t = sc.Table({"b": sc.integer(), "a": sc.string(required=True, doc="its name")})
    assert _msg(t.check, {"a": "x", "c": 1}, "sec") == "[sec] c: unknown key; valid: a, b"
    assert _msg(t.check, {}, "sec") == "[sec] a: required (its name)"
    assert _msg(t.check, 3, "sec") == "[sec]: must be a table"
    assert t.check({"a": "x"}, "sec") == {"a": "x"} and t.defaults() == {"b": None, "a": None}
    one = sc.OneOf("kind", {"p": sc.Table({"x": sc.number()}), "q": sc.Table({})}, default="p")
    assert one.check({"x": 1}, "o") == {"kind": "p", "x": 1.0}
    assert _msg(one.check, {"kind": "r"}, "o") == "[o] kind: unknown 'r'; valid: p, q"
    assert _msg(one.check, {"kind": "q", "x": 1}, "o") == "[o] x: unknown key; valid: kind"
    named = sc.TableOf(tables={"p": sc.Table({"x": sc.number()})}, noun="controller type")
    assert _msg(named.check, {"z": {}}, "grid") == "[grid.z]: unknown controller type; valid: p"
    assert _msg(named.check, {"p": {"x": "1"}}, "grid") == "[grid.p] x: must be a number, got '1'"
    arr = sc.ArrayOf(sc.Table({"x": sc.number()}))
    assert arr.check([{"x": 1}, {}], "runs") == ({"x": 1.0}, {})
    assert _msg(arr.check, [{"x": "a"}], "runs") == "[runs[0]] x: must be a number, got 'a'"
    doc = sc.Schema({"a": sc.Table({}, required=True), "b": sc.Table({})})
    assert _msg(doc.check, {"c": {}}) == "[c]: unknown section; valid: a, b"
    assert _msg(doc.check, {"c": {}}, "quick.") == "[quick.c]: unknown section; valid: a, b"
    assert _msg(doc.check, {"b": {}}) == "[a]: required section"


# ------------------------------------------------------------------ the same fault, the same words
def _scenario(section, key, value):
    d = tomllib.loads((ANALYSIS / "two-link-arm-sim.toml").read_text())
    d.setdefault(section, {})[key] = value
    return lambda: Scenario.from_dict(d)


def _campaign(section, key, value):
    d = tomllib.loads(bundled_file("campaign-quick").read_text())
    d.setdefault(section, {})[key] = value
    return lambda: CampaignStudy.from_dict(d, base_dir=ANALYSIS)


def _report(section, key, value):
    d = {"study": {"scenarios": ["sim1"]}}
    d.setdefault(section, {})[key] = value
    return lambda: ReportStudy.from_dict(copy.deepcopy(d))


@pytest.mark.parametrize(
    ("value", "problem"),
    [
        (-1.0, "must be finite and > 0, got -1.0"),
        (math.nan, "must be finite and > 0, got nan"),
        ("1", "must be a number, got '1'"),
        (True, "must be a number, got True"),
    ],
)
def test_a_bad_positive_number_reads_the_same_in_every_file(value, problem):
    assert _msg(_scenario("scenario", "duration", value)) == f"[scenario] duration: {problem}"
    assert _msg(_campaign("campaign", "duration", value)) == f"[campaign] duration: {problem}"
    assert _msg(_report("simulation", "duration", value)) == f"[simulation] duration: {problem}"


def test_unknown_keys_sections_and_choices_read_the_same_in_every_file():
    for make, section in ((_scenario, "noise"), (_campaign, "seeds"), (_report, "simulation")):
        assert re.fullmatch(rf"\[{section}\] colour: unknown key; valid: [a-z_, ]+", _msg(make(section, "colour", 1)))
    for make in (_scenario, _campaign, _report):
        assert re.fullmatch(r"\[extras\]: unknown section; valid: [a-z_, ]+", _msg(make("extras", "k", 1)))
    assert _msg(_scenario("actuator", "anti_windup", "maybe")).startswith(
        "[actuator] anti_windup: unknown 'maybe'; valid: "
    )
    assert _msg(_campaign("parameters", "distribution", "cauchy")) == (
        "[parameters] distribution: unknown 'cauchy'; valid: box, normal, nominal"
    )
    assert _msg(_report("validation", "plant", "arm")) == "[validation] plant: unknown 'arm'; valid: scenarios, study"
    # an entry of a list is named by its index in every file
    assert _msg(_scenario("actuator", "tau_max", [1.0, -2.0])).startswith("[actuator] tau_max[1]: must be finite")
    assert _msg(_campaign("campaign", "controllers", ["pd-1e-4", 3])) == (
        "[campaign] controllers[1]: must be a string, got 3"
    )
    assert _msg(_report("frequency", "marks_hz", [4.0, -8.0])) == (
        "[frequency] marks_hz[1]: must be finite and > 0, got -8.0"
    )


# ------------------------------------------------------------------ the documented keys
SCHEMAS = {"scenario": scenario_schema, "campaign study": campaign_schema, "report study": report_schema}


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_every_key_of_every_schema_is_in_docs_files_md(name):
    text = DOCS.read_text()
    keys = sc.keys(SCHEMAS[name]())
    assert keys, name
    missing = sorted(k for k in keys if f"`{k}`" not in text)
    assert not missing, f"{name} keys not documented in docs/files.md: {missing} (see mpadrc.config.schema.reference)"
    sections = sorted(SCHEMAS[name]().sections)
    assert all(f"[{s}" in text for s in sections)


def test_the_reference_of_docs_files_md_is_the_generated_one():
    """docs/files.md carries the tables :func:`mpadrc.config.schema.file_reference` prints (regenerate them when a
    key changes: ``python -m mpadrc.config.schema``)."""
    assert sc.file_reference() in DOCS.read_text()
