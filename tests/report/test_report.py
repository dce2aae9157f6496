"""mpadrc report: a quick build produces every file, heading and non-empty table, its numbers equal the library's,
bad study files are rejected (naming the key) before any computation, and a failed build leaves nothing behind."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from mpadrc.cli import main
from mpadrc.report import load_report_study
from mpadrc.report.writer import REPORT_FILES

HEADINGS = [
    "1. The plant",
    "2. The ESO",
    "3. Theorem 1 for the wing",
    "4. The exact closed loop",
    "5. Frequency domain",
    "6. Simulations 1 and 2",
    "7. Linear against nonlinear",
    "8. The paper's claims",
    "9. Robustness campaign",
    "10. The design space: what a sample rate buys",
]
#: Subsection headings (``### ``), in report order: the paper study's Table 2 readings sit inside Theorem 1.
SUBHEADINGS = ["3.1 What Table 2 most likely meant"]


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("rep") / "paper"
    assert main(["report", "--quick", "--out", str(out), "--no-progress"]) == 0
    return out


def _csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _row(rows, **match) -> dict[str, str]:
    hits = [r for r in rows if all(r[k] == v for k, v in match.items())]
    assert len(hits) == 1, (match, len(hits))
    return hits[0]


def test_every_file(report: Path) -> None:
    for name in REPORT_FILES:
        assert (report / name).is_file(), name
    doc = json.loads((report / "report.json").read_text())
    meta = doc["meta"]
    assert meta["version"] and meta["date"] and meta["study_file"].endswith("paper.toml") and meta["quick"]
    assert "git_commit" in meta
    n_fig = 0
    for sec in [p for s in doc["sections"] for p in (s, *s["subsections"])]:
        for t in sec["tables"]:
            assert (report / "data" / f"{t['id']}.csv").is_file()
        for f in sec["figures"]:
            n_fig += 1
            for rel in f["files"]:
                assert (report / rel).stat().st_size > 1000, rel
            assert {Path(p).suffix for p in f["files"]} == {".png", ".svg"}
            assert json.loads((report / f["data"]).read_text())["id"] == f["id"]
    assert n_fig >= 20
    assert not list(report.parent.glob(".paper.*")), "temporary build folders left behind"


def test_headings_in_order_and_tables_not_empty(report: Path) -> None:
    md = (report / "report.md").read_text()
    html = (report / "index.html").read_text()
    heads = [line[3:] for line in md.splitlines() if line.startswith("## ") and line != "## Contents"]
    assert heads == HEADINGS
    for h in HEADINGS:
        assert f">{h.replace(chr(39), '&#x27;')}</h2>" in html
    assert [line[4:] for line in md.splitlines() if line.startswith("### ")] == SUBHEADINGS
    for h in SUBHEADINGS:
        assert f">{h}</h3>" in html
    for path in (report / "data").glob("*.csv"):
        rows = _csv(path)
        assert rows, f"{path.name} is empty"
    for line_no, line in enumerate(md.splitlines()):
        if line.startswith("|---"):
            nxt = md.splitlines()[line_no + 1]
            assert nxt.startswith("| "), f"a Markdown table without rows at line {line_no}"
    for name in ("index.html", "report.md"):  # figures are referenced, and exist
        text = (report / name).read_text()
        for ref in set(__import__("re").findall(r"figures/[\w.\-]+\.(?:png|svg)", text)):
            assert (report / ref).is_file(), ref


def test_paper_text_keeps_the_paper(report: Path) -> None:
    """The paper study keeps its wording of the wing and Tables 1-2 (a study of another plant drops it:
    tests/report/test_generic_study.py::test_the_text_names_the_plant_not_the_paper)."""
    md = (report / "report.md").read_text()
    for phrase in (
        "for Table 2 the loop gain exceeds 0.878 omega0",
        "over the Table 1 parameter box.",
        "Table 2 as printed, the scenario's other entries, and the workbench's proposal",
        "| Table 2 beta0 inside |",
        " wing, c0 = 1, for each tuning",
        " wing, log-polar scale",
        "The wing's models side by side (derived M (the scenarios' model): our derivation",
        "What rate does this wing need for 1 mrad rms tracking of the flapping reference",
        "(counterpart of the paper's Figs. 11, 13, 15)",
    ):
        assert phrase in md, phrase
    assert __import__("re").search(r"designed on the \w+ wing at \d+ hold points", md)


def test_table2_readings_sit_inside_theorem_1(report: Path) -> None:
    """The readings of Table 2 are subsection 3.1: between the headings of sections 3 and 4, with their tables and
    figures (the most plausible reading beside Table 2 as printed) under section 3 in report.json."""
    lines = (report / "report.md").read_text().splitlines()
    at = {
        h: lines.index(h)
        for h in (
            "## 3. Theorem 1 for the wing",
            "### 3.1 What Table 2 most likely meant",
            "## 4. The exact closed loop",
        )
    }
    assert list(at.values()) == sorted(at.values())
    doc = json.loads((report / "report.json").read_text())
    assert "readings" not in [s["key"] for s in doc["sections"]]
    (sec,) = [s for s in doc["sections"] if s["key"] == "theorem"]
    (sub,) = sec["subsections"]
    assert sub["key"] == "readings" and sub["heading"] == SUBHEADINGS[0]
    assert {"table2_readings", "table2_readings_evidence", "table2_readings_simulation"} <= {
        t["id"] for t in sub["tables"]
    }
    figs = {f["id"] for f in sub["figures"]}
    assert {"readings_sim_sim1", "readings_sim_sim1_compare_error", "readings_sim_sim1_compare_tau"} <= figs
    sim = {r["entry"] for r in _csv(report / "data" / "table2_readings_simulation.csv")}
    assert sim == {"mp-adrc", "reading-unit-gain-plant"}


def test_numbers_equal_the_library(report: Path) -> None:
    from mpadrc.linear import stability_window, theorem1, verdict
    from mpadrc.sim.scenario import load_scenario
    from mpadrc_gouvea2023.plant import WingModel
    from mpadrc_gouvea2023.wing import wing_linearization

    cfg = load_report_study().config(quick=True)
    data = report / "data"
    wing = WingModel.from_set("gouvea2023-sim1")
    lin = wing_linearization(wing, np.zeros(3))
    # plant: B at the hold point
    row = _row(_csv(data / "plant_hold_point.csv"), set="gouvea2023-sim1")
    assert float(row["B33"]) == wing.input_matrix(np.zeros(3))[2, 2]
    # Theorem 1 at q0 and the exact loop, Table 2
    th = theorem1(lin.B, 80.0, 3e4, 5000.0, A1=lin.A1, A0=lin.A0, c0=cfg.get("study", "c0"))
    rows = _csv(data / "theorem_conditions.csv")
    for c in th.conditions:
        r = _row(rows, scenario="sim1", tuning="mp-adrc", condition=c.id)
        assert float(r["lhs"]) == c.lhs and (r["holds"] == "True") == c.holds
    v = verdict(lin.B, 80.0, 3e4, 5000.0, A1=lin.A1, A0=lin.A0, c0=1.0, Ts=1e-6)
    r = _row(_csv(data / "closed_loop_forms.csv"), scenario="sim1", tuning="mp-adrc", form="state space")
    assert float(r["max Re (rad/s) / radius"]) == v.exact.max_real_part > 1e5
    # stability window at q0
    w = stability_window(lin.B, 80.0, 3e4, A1=lin.A1, A0=lin.A0, n_grid=cfg.get("closed_loop", "window_grid"))
    r = _row(_csv(data / "closed_loop_window.csv"), scenario="sim1", **{"beta (deg)": "0.0"})
    assert (float(r["lower edge"]), float(r["upper edge"])) == (w.intervals[0][0], w.intervals[-1][1])
    # a nonlinear run: metrics equal to a fresh run of the same scenario entry and duration
    res = load_scenario("sim1").run("pd-1e-3", duration=cfg.get("simulation", "duration"))
    r = _row(_csv(data / "sim_metrics.csv"), scenario="sim1", controller="pd-1e-3")
    for i, ax in enumerate(("alpha", "beta", "gamma")):
        assert float(r[f"RMS error (rad) {ax}"]) == res.metrics.rms_error[i]
        assert float(r[f"control noise (N m) {ax}"]) == res.metrics.control_noise[i]
    assert float(r["saturation fraction"]) == res.metrics.saturation_fraction
    # the figures' numbers: the ESO Bode data are H(j omega) of the library
    from mpadrc.linear import eso_frequency_response

    fd = json.loads((data / "eso_bode_30000.json").read_text())["data"]["result"]
    fr = eso_frequency_response(3e4, np.asarray(fd["omega"]))
    assert np.allclose(fd["H"]["re"], fr.H.real, rtol=1e-4, atol=1e-5)  # saved at 6 digits, as drawn


def test_claims_table(report: Path) -> None:
    rows = _csv(report / "data" / "claims.csv")
    from mpadrc_gouvea2023.report.claims import NOT_JUDGED_QUICK as VERDICTS_QUICK
    from mpadrc_gouvea2023.report.claims import VERDICTS

    assert {r["verdict"] for r in rows} <= set(VERDICTS)
    assert {r["id"] for r in rows} >= {"C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8", "C9", "C10"}
    md = (report / "report.md").read_text()
    for r in rows:
        assert r["criterion"] and r["evidence"]
        assert r["evidence section"].startswith("#") and f"]({r['evidence section']})" in md
    c2 = _row(rows, id="C2")  # Table 2 meets every condition yet the exact loop is unstable
    assert c2["verdict"] == "does not hold"
    # quick mode never contradicts the full study: the linear claims are judged on the same criteria (and agree
    # with the committed full report), the simulation claims abstain
    committed = Path(__file__).parents[2] / "reports" / "paper" / "data" / "claims.csv"
    full = {r["id"]: r["verdict"] for r in _csv(committed)}
    for r in rows:
        if r["id"] in ("C1", "C2", "C3"):
            assert r["verdict"] == full[r["id"]], r["id"]
        else:
            assert r["verdict"] == VERDICTS_QUICK, r["id"]


BAD = [
    ("[simulation]\nduratoin = 1.0\n", "[simulation] duratoin: unknown key"),
    ('[plant]\nsets = ["sim3"]\n', "[plant] sets"),
    ("[theorem]\nbox_percent = 150.0\n", "[theorem] box_percent"),
    ("[simulation]\nduration = -1.0\n", "[simulation] duration"),
    ('[simulation]\ncontrollers = ["mp-adrc", "pid"]\n', "[simulation] controllers"),
    ("[closed_loop]\nTs_range = [1e-2, 1e-8]\n", "[closed_loop] Ts_range"),
    ("[quick.eso]\nn_omega = 3\n", "[quick.eso] n_omega"),
    ("[frequencies]\nn_omega = 30\n", "[frequencies]: unknown section"),
]


@pytest.mark.parametrize(("extra", "message"), BAD)
def test_bad_study_rejected_before_computing(tmp_path, monkeypatch, capsys, extra, message) -> None:
    import mpadrc.report.build as build

    def boom(*a, **k):  # pragma: no cover - must not be reached
        raise AssertionError("computation started")

    monkeypatch.setattr(build, "compute_study", boom)
    study = tmp_path / "bad.toml"
    study.write_text('[study]\nscenarios = ["sim1", "sim2"]\n' + extra)
    assert main(["report", "--study", str(study), "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_cli_rejects_bad_paths(tmp_path, capsys) -> None:
    assert main(["report", "--study", str(tmp_path / "missing.toml")]) == 2
    assert "--study" in capsys.readouterr().err
    assert main(["report", "--quick", "--out", str(tmp_path / "no" / "such" / "dir")]) == 2
    assert "--out" in capsys.readouterr().err
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "precious.txt").write_text("keep me")
    assert main(["report", "--quick", "--out", str(busy)]) == 2
    assert "refusing" in capsys.readouterr().err
    assert (busy / "precious.txt").read_text() == "keep me"


def test_failed_build_leaves_nothing(tmp_path, monkeypatch) -> None:
    import mpadrc.report.build as build
    from mpadrc.report.results import SectionResult, StudyResults, Table

    tiny = StudyResults(
        "t",
        {
            "study_text": "",
            "version": "x",
            "date": "d",
            "study_file": "s",
            "quick": True,
            "compute_s": 0.0,
            "machine": "m",
            "python": "3",
        },
        (SectionResult(1, "plant", "The plant", ("p",), (Table("t", "c", ("a",), ((1.0,),)),), ()),),
    )
    monkeypatch.setattr(build, "compute_study", lambda *a, **k: tiny)
    original = build.write_report

    def broken(results, folder, progress=None):
        Path(folder).mkdir(parents=True)
        (Path(folder) / "half.md").write_text("half")
        raise RuntimeError("disk full")

    monkeypatch.setattr(build, "write_report", broken)
    out = tmp_path / "rep"
    with pytest.raises(RuntimeError):
        build.build_report(None, out, quick=True, progress=False)
    assert not out.exists() and not list(tmp_path.iterdir())
    # a previous report survives a failed rebuild
    monkeypatch.setattr(build, "write_report", original)
    build.build_report(None, out, quick=True, progress=False)
    assert (out / "report.md").is_file()
    monkeypatch.setattr(build, "write_report", broken)
    with pytest.raises(RuntimeError):
        build.build_report(None, out, quick=True, progress=False)
    assert (out / "report.md").is_file() and sorted(p.name for p in tmp_path.iterdir()) == ["rep"]


def test_an_extension_adds_tables_of_its_own_never_the_cores() -> None:
    """A study extension's keys are tables of its own: one naming a core section is refused; the paper study's
    ``[wing]`` and ``[claims]`` are in its schema and in no other study's."""
    from mpadrc.config import schema as sc_
    from mpadrc.errors import InputError
    from mpadrc.report import ReportExtension
    from mpadrc.report.study import report_schema
    from mpadrc_gouvea2023.report import EXTENSION

    with pytest.raises(InputError, match=r"its settings name the core's section\(s\) \['plant'\]"):
        report_schema(ReportExtension(settings={"plant": {"grid": sc_.integer(3)}}))
    assert {"wing", "claims"} <= set(report_schema(EXTENSION).sections)
    assert not {"wing", "claims"} & set(report_schema().sections)


def test_study_validation_messages() -> None:
    from mpadrc.report.study import ReportStudy

    with pytest.raises(ValueError, match=r"\[study\] scenarios: required"):
        ReportStudy.from_dict({"study": {"title": "x"}})
    with pytest.raises(ValueError, match=r"\[theorem\] tunings: 'pd-1e-4' is a pd entry"):
        ReportStudy.from_dict({"study": {"scenarios": ["sim1"]}, "theorem": {"tunings": ["pd-1e-4"]}})
    paper_ext = {"scenarios": ["sim1"], "extension": "mpadrc_gouvea2023.report"}
    with pytest.raises(ValueError, match=r"\[claims\] saturation_max: must be finite and in \(0, 1\]"):
        ReportStudy.from_dict({"study": paper_ext, "claims": {"saturation_max": 2.0}})  # the extension's own keys
    with pytest.raises(ValueError, match=r"^\[claims\]: unknown section; valid: .*\bvalidation\b"):
        ReportStudy.from_dict({"study": {"scenarios": ["sim1"]}, "claims": {"saturation_max": 0.5}})  # none
    with pytest.raises(ValueError, match=r"^\[quick\.wing\] grid_alpha: "):
        ReportStudy.from_dict({"study": paper_ext, "quick": {"wing": {"grid_alpha": 1}}})
    with pytest.raises(ValueError, match=r"^\[wing\] grid_alpha: 2000 x 2000 = 4e\+06 points of the plant map"):
        ReportStudy.from_dict({"study": paper_ext, "wing": {"grid_alpha": 2000, "grid_beta": 2000}})  # its cap
    st = ReportStudy.from_dict({"study": {"scenarios": ["sim1"]}, "quick": {"simulation": {"duration": 0.05}}})
    assert st.config(quick=True).get("simulation", "duration") == 0.05
    assert st.config().get("simulation", "duration") is None  # default: each scenario's own duration
