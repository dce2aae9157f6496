"""Extreme values in every key of a valid bundled file (issue 24): the loader either loads the file or raises
an InputError (ConfigError) on one line that names the key, never another exception.

The keys are those of the bundled scenario ``sim1``, campaign study ``campaign-quick`` and report study
``paper`` (the schemas of :mod:`mpadrc.config.schema`): each numeric leaf (a number or a list of numbers) is
replaced, one at a time, by an extreme value, the file is written back as TOML and loaded.
"""

from __future__ import annotations

import math
import shutil
import tomllib
import warnings
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mpadrc.config import bundled_file, study_dirs
from mpadrc.errors import InputError

EXTREMES = [1e-320, 5e-324, 1e300, 1.7e308, -0.0, -1e300, 0.0, -1.0, True, "x" * 10_000, "a\x00b", [], [1e300, 1e300]]


def _load(kind: str, path: Path):
    if kind == "scenario":
        from mpadrc.sim.scenario import load_scenario

        sc = load_scenario(path)
        for name in sc.controllers if hasattr(sc, "controllers") else ():
            sc.controller(name)
        return sc
    if kind == "campaign":
        from mpadrc.campaign.study import load_campaign_study

        return load_campaign_study(path)
    from mpadrc.report.study import load_report_study

    return load_report_study(path)


FILES = {"scenario": "sim1.toml", "campaign": "campaign-quick.toml", "report": "paper.toml"}


def _leaves(data, path=()):
    """The paths of the numeric leaves (numbers, and lists of numbers) of a parsed TOML document."""
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(data, list) and data and all(isinstance(x, dict) for x in data):
        for i, v in enumerate(data):
            yield from _leaves(v, (*path, i))
    elif isinstance(data, bool):
        return
    elif isinstance(data, (int, float)) or (isinstance(data, list) and all(isinstance(x, (int, float)) for x in data)):
        yield path


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\x00", "\\u0000").replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f'"{k}" = {_toml(x)}' for k, x in v.items()) + "}"
    raise TypeError(type(v))


def _dump(data: dict) -> str:
    """A TOML text of ``data`` (top-level tables of key = value; nested tables inline)."""
    out = []
    for section, body in data.items():
        if isinstance(body, dict):
            out.append(f'["{section}"]')
            for k, v in body.items():
                out.append(f'"{k}" = {_toml(v)}')
        else:
            out.insert(0, f'"{section}" = {_toml(body)}')
    return "\n".join(out) + "\n"


def _set(data, path, value):
    node = data
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value


CASES = []
for _kind, _name in FILES.items():
    _data = tomllib.loads(bundled_file(Path(_name).stem).read_text())
    CASES += [(_kind, p) for p in _leaves(_data)]


def test_every_file_has_numeric_keys():
    assert {k for k, _ in CASES} == set(FILES)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture]
)
@given(case=st.sampled_from(CASES), value=st.sampled_from(EXTREMES))
def test_an_extreme_value_in_a_key_loads_or_names_the_key(case, value, tmp_path_factory):
    kind, path = case
    data = tomllib.loads(bundled_file(Path(FILES[kind]).stem).read_text())
    _set(data, path, value)
    folder = tmp_path_factory.mktemp("f")
    for other in (f for d in study_dirs() for f in d.glob("*.toml")):  # the files a study names beside it
        shutil.copy(other, folder / other.name)
    f = folder / FILES[kind]
    f.write_text(_dump(data))
    key = next(str(k) for k in reversed(path) if isinstance(k, str))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            _load(kind, f)
        except InputError as exc:
            msg = str(exc)
            assert "\n" not in msg.strip(), msg[:300]
            assert len(msg) < 500, msg[:300]
            assert key in msg, f"{kind} {path} = {str(value)[:40]}: {msg[:300]}"
