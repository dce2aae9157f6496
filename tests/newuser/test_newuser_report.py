"""A quick report for each of the new user's plants (issue 23, "Tests"): ``mpadrc report --study FILE --quick``.

One small study per plant (``_newuser``'s scenario, no tuning proposal, no validation section, the quick sizes of
``tests/report/test_generic_report.py``, two design-space rates, figures not drawn: the text, tables and figure data
are what is checked).  Checked in every paragraph, caption, column and note: no word of the wing (wing, flapping,
alpha/beta/gamma, Table 1/2, ornithopter, Simulations 1/2), no empty caption, the plant's units only (metres and N
for the rail, rad and N m for the arm, both for the vehicle); and the sentences against the tables they sit above:
the design space's trends (the helper of the generic-report tests), the rate that reaches 1 mm, the simulations'
RMS errors and saturation shares, the peak noise gains, and the exact loop's rightmost pole against the library.
"""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest
from _newuser import CASES, RAD_UNIT, load_plant, unit_slips, wing_words, write_user_folder
from report.test_generic_report import QUICK, _direction, _expected, _slope, _texts

from mpadrc.cli import main

STUDY = '[study]\ntitle = "{title}"\nscenarios = ["{name}-sim.toml"]\n[tuning]\npropose = false\n'
STUDY += "[validation]\nenabled = false\n"


@pytest.fixture(scope="module", params=list(CASES))
def report(request, tmp_path_factory):
    """``(case, folder)``: the quick report of one plant's study, built by the CLI's ``main``."""
    from mpadrc.report import writer as wr
    from mpadrc.report.sections import design_space as ds

    case = CASES[request.param]
    folder = write_user_folder(tmp_path_factory.mktemp(f"report-{case.name}"))
    study = folder / f"{case.name}.toml"
    study.write_text(STUDY.format(title=case.description, name=case.name) + QUICK)
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(ds.TS_FACTORS, "quick", (0.1, 1.0))
        mp.setattr(wr, "_figures", lambda figs, *a, **k: {f.id: f"figures/{f.id}" for f in figs})
        rc = main(["report", "--study", str(study), "--quick", "--out", str(folder / "out"), "--no-progress"])
    assert rc == 0
    return case, folder / "out"


def _csv(folder: Path, table: str) -> list[dict[str, str]]:
    with (folder / "data" / f"{table}.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def _section(folder: Path, key: str) -> dict:
    doc = json.loads((folder / "report.json").read_text())
    return next(s for s in doc["sections"] if s["key"] == key)


def test_no_wing_words_no_empty_caption(report) -> None:
    case, folder = report
    texts = _texts(folder)
    assert len(texts) > 20
    for where, text in texts:
        assert text.strip(), (where, "empty")
        assert not re.search(r":\s*\.|\(\s*\)", text), (where, text)
        assert wing_words(text) == [], (where, wing_words(text), text)
    md = (folder / "report.md").read_text()
    assert [w for line in md.splitlines() for w in wing_words(line)] == []


def test_units_are_the_plants(report) -> None:
    """Every text and every table column in the plant's units: a metre axis is never in rad or N m."""
    case, folder = report
    texts = [t for _, t in _texts(folder)]
    for table in (folder / "data").glob("*.csv"):
        with table.open(newline="") as fh:
            texts += next(csv.reader(fh))
    for text in texts:
        assert unit_slips(text, case.units) == [], (case.name, text)
    ds = _csv(folder, "design_space")[0]
    units = " / ".join(dict.fromkeys(case.units))
    efforts = " / ".join(dict.fromkeys({"m": "N", "rad": "N m"}[u] for u in case.units))
    assert f"rms error ({units})" in ds and f"control noise ({efforts})" in ds
    sim = _csv(folder, "sim_metrics")[0]
    # each axis's column in its own unit, the effort's from it (N on a metre axis, N m on an angle)
    for a, u in zip(case.axes, case.units, strict=True):
        e = {"m": "N", "rad": "N m"}[u]
        assert {f"RMS error ({u}) {a}", f"control noise ({e}) {a}", f"TV ({e}/s) {a}"} <= set(sim), list(sim)
    if "rad" not in case.units:
        assert not any(RAD_UNIT.search(k) for k in sim)


def test_effort_is_named_for_the_plants_axes(report) -> None:
    """A force on metre axes, a torque on angles, an effort on a plant with both: never a torque on a rail (the
    computed torque of Eq. (76) keeps its name, a method's)."""
    case, folder = report
    word = {frozenset({"m"}): "force", frozenset({"rad"}): "torque"}.get(frozenset(case.units), "effort")
    texts = [t for _, t in _texts(folder)]
    if word != "torque":
        slips = [t for t in texts if re.search(r"(?<!computed[ -])torque", t, re.IGNORECASE)]
        assert slips == [], slips[:3]
    captions = {where.removeprefix("figure "): t for where, t in _texts(folder) if where.startswith("figure ")}
    noise = [c for k, c in captions.items() if k.startswith("noise_to_torque_")]
    assert noise and all(f"noise-to-{word} map" in c for c in noise), noise
    sims = [c for k, c in captions.items() if k.startswith("sim_") and k.endswith("_compare_tau")]
    assert sims and all(f"applied {word}s" in c for c in sims), sims


def test_eso_says_c0_is_exactly_one_for_a_constant_reference(report) -> None:
    _, folder = report
    text = _section(folder, "eso")["paragraphs"][0]
    assert "The reference is constant, so c0 = H(0) = 1 exactly" in text and "to within" not in text


def _design_space_trends(folder: Path) -> None:
    """Each trend sentence has the sign of the table's log-log slope (the words of the generic-report tests); the
    rms error's trend is left out exactly when a best error is zero (no logarithm, no slope)."""
    para = _section(folder, "design_space")["paragraphs"][1]
    rows = _csv(folder, "design_space")
    col = next(c for c in rows[0] if c.startswith("rms error"))
    ts = sorted({float(r["Ts (s)"]) for r in rows})
    assert len(ts) == 2
    best = [min(float(r[col]) for r in rows if float(r["Ts (s)"]) == t) for t in ts]
    decay = [float(r["decay (1/s)"]) for t in ts for r in rows if float(r["Ts (s)"]) == t and r["rank"] == "0"]
    assert _direction(para, "slowest decay rate") == _expected(_slope(ts, decay)), (para, ts, decay)
    if min(best) > 0:
        assert _direction(para, "rms tracking error") == _expected(_slope(ts, best)), (para, ts, best)
    else:
        assert "rms tracking error" not in para, (para, best)


def test_design_space_sentences_agree_with_its_table(report) -> None:
    """The trends (rms error, decay rate) have the sign of the table's log-log slope, and the rate said to reach
    1 mm (or 1 mrad) is the longest Ts whose best design's rms error in the table is at most that."""
    _, folder = report
    _design_space_trends(folder)
    para = " ".join(_section(folder, "design_space")["paragraphs"])
    rows = _csv(folder, "design_space")
    col = next(c for c in rows[0] if c.startswith("rms error"))
    m = re.search(
        r"for (1 mm|1 mrad|1 mrad on its angle axes and 1 mm on its length axes) rms tracking.*?(The longest sample "
        r"period of the grid that reaches it "
        r"is ([\d.e+-]+?) s\.|No rate of the grid reaches it)",
        para,
    )
    assert m, para
    reached = [float(r["Ts (s)"]) for r in rows if float(r[col]) <= 1e-3]
    if m[3] is None:
        assert reached == [], (para, reached)
    else:
        assert reached and float(m[3]) == pytest.approx(max(reached), rel=1e-9), (para, reached)
    cap = _section(folder, "design_space")["figures"][0]["caption"]
    assert "validated" not in cap


def test_design_space_box_covers_the_scenarios_start(report) -> None:
    import ast

    case, folder = report
    sec = _section(folder, "design_space")
    table = next(t for part in (sec, *sec["subsections"]) for t in part["tables"] if t["id"] == "design_space")
    box = ast.literal_eval(re.match(r"Box (\[\[.*?\]\])", table["note"])[1])
    lo, hi = np.asarray(box[0]), np.asarray(box[1])
    assert np.all(lo <= np.asarray(case.q0)) and np.all(np.asarray(case.q0) <= hi), (box, case.q0)


def test_simulation_sentence_agrees_with_its_table(report) -> None:
    """'NAME: RMS error X UNIT (worst axis), saturated Y % of the time' per controller (one unit on every axis: X
    the worst of the table's RMS errors to its 3 printed digits), or 'NAME: RMS error X1 U1 (AXIS1), X2 U2
    (AXIS2), ...' on a plant that mixes units (each axis in its own: the largest of metres and radians together
    means nothing); Y its saturation fraction (to the printed percent)."""
    case, folder = report
    para = _section(folder, "simulations")["paragraphs"][0]
    rows = {r["controller"]: r for r in _csv(folder, "sim_metrics")}
    found = re.findall(r"([\w-]+): RMS error (.+?), saturated (\d+) %", para)
    assert {f[0] for f in found} == set(rows), (para, list(rows))
    for name, text, sat in found:
        row = rows[name]
        assert int(sat) == round(100 * float(row["saturation fraction"])), (name, sat, row["saturation fraction"])
        if len(set(case.units)) == 1:
            m = re.fullmatch(r"([\d.e+-]+) (\S+) \(worst axis\)", text)
            assert m and m[2] == case.units[0], text
            worst = max(float(v) for k, v in row.items() if k.startswith("RMS error"))
            assert float(m[1]) == pytest.approx(worst, rel=6e-3), (name, m[1], worst)
        else:
            got = re.findall(r"([\d.e+-]+) (\S+) \(([\w-]+)\)", text)
            assert [(u, a) for _, u, a in got] == list(zip(case.units, case.axes, strict=True)), text
            for v, u, a in got:
                assert float(v) == pytest.approx(float(row[f"RMS error ({u}) {a}"]), rel=6e-3), (a, v)


def test_frequency_sentence_agrees_with_its_table(report) -> None:
    case, folder = report
    para = _section(folder, "frequency")["paragraphs"][0]
    rows = _csv(folder, "frequency_noise_to_torque")
    col = next(c for c in rows[0] if c.startswith("peak sigma_max"))
    for r in rows:
        m = re.search(re.escape(r["controller"]) + r": ([\d.e+-]+)", para)
        assert m, (r["controller"], para)
        assert float(m[1].rstrip(".")) == pytest.approx(float(r[col]), rel=6e-3)
    if set(case.units) == {"m"}:
        assert "(N/m)" in para and "(N/m)" in col


def test_exact_loop_sentence_is_the_librarys(report) -> None:
    """'the exact loop is stable (max Re = X rad/s)': X the rightmost pole of mpadrc.linear.closed_loop at q0."""
    from mpadrc.linear import closed_loop
    from mpadrc.sim.scenario import load_scenario

    case, folder = report
    para = " ".join(_section(folder, "closed_loop")["paragraphs"])
    m = re.search(r"mp-adrc: .*?the exact loop is (stable|UNSTABLE|unstable) \(max Re = ([\d.e+-]+) rad/s\)", para)
    assert m, para
    scen = load_scenario(folder.parent / f"{case.name}-sim.toml")
    plant = load_plant(folder.parent, case.factory)
    worst = float(np.max(closed_loop(plant.linearize(np.array(case.q0)), scen.controller("mp-adrc")).poles.real))
    assert float(m[2]) == pytest.approx(worst, rel=1e-3) and (m[1] == "stable") == (worst < 0)


def test_no_unformatted_numbers(report) -> None:
    """Numbers in sentences and captions are written for a reader (at most 6 significant digits), not repr'd."""
    _, folder = report
    for where, text in _texts(folder):
        long = re.findall(r"\d\.\d{8,}", text)
        assert not long, (where, long, text)


def test_mixed_axes_are_never_compared_across_units(report) -> None:
    """On a plant that mixes metres and radians no sentence picks a 'worst axis' of the simulations."""
    case, folder = report
    if len(set(case.units)) == 1:
        pytest.skip("one unit on every axis: the worst axis is the largest number (test_simulation_sentence_...)")
    para = _section(folder, "simulations")["paragraphs"][0]
    assert "RMS error" in para and "worst axis" not in para, para
