"""A report study for a plant other than the wing (the bundled two-link-arm study, quick mode): every
plant-generic section is built through the plant protocol, the paper's own sections are not, and the numbers
equal the library's."""

from __future__ import annotations

import copy
import csv
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

import mpadrc
from mpadrc.config import analysis_dir
from mpadrc.errors import ConfigError
from mpadrc.report import build_report, load_report_study
from mpadrc.report.study import ReportStudy, default_out


@pytest.fixture(scope="module")
def arm_report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("arm") / "report"
    build_report("two-link-arm", out, quick=True, progress=False)
    return out


def _csv(folder: Path, name: str) -> list[dict[str, str]]:
    with open(folder / "data" / f"{name}.csv", newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_every_generic_section_and_none_of_the_paper(arm_report: Path) -> None:
    rep = json.loads((arm_report / "report.json").read_text())
    keys = [s["key"] for s in rep["sections"]]
    assert keys == [
        "plant",
        "eso",
        "theorem",
        "closed_loop",
        "frequency",
        "simulations",
        "validation",
        "campaign",
        "design_space",
    ]
    assert [s["number"] for s in rep["sections"]] == list(range(1, 10))
    text = (arm_report / "report.md").read_text()
    assert "Appendix A" not in text and "claims" not in keys and "for the wing" not in text


@pytest.mark.slow
def test_the_text_names_the_plant_not_the_paper(arm_report: Path) -> None:
    """A non-paper study's report says nothing of the wing or the paper's tables (the paper study's text keeps them:
    ``tests/report/test_report.py::test_paper_text_keeps_the_paper``)."""
    text = (arm_report / "report.md").read_text()
    for word in ("wing", "Table 2", "Table 1", "Appendix"):
        hits = [line for line in text.splitlines() if word.lower() in line.lower()]
        assert not hits, (word, hits[:3])
    assert "designed on the arm plant at" in text
    head = _csv(arm_report, "closed_loop_window")[0]
    assert "mp-adrc beta0 inside" in head  # the first tuning by name, not "Table 2"


@pytest.mark.slow
def test_numbers_are_the_plants(arm_report: Path) -> None:
    arm = mpadrc.plant("two-link-arm")
    lin = arm.linearize(np.zeros(2))
    row = _csv(arm_report, "plant_hold_point")[0]
    np.testing.assert_allclose([float(row["B11"]), float(row["B22"])], np.diag(lin.B), rtol=1e-12)
    rng = _csv(arm_report, "plant_working_range")[0]
    assert int(rng["points"]) == 5 * 5  # [quick.plant] range_points = 5 per joint
    conds = [np.linalg.cond(arm.linearize(q).B) for q in arm.working_range.grid(5)]
    np.testing.assert_allclose(float(rng["max cond B"]), max(conds), rtol=1e-12)
    sim = _csv(arm_report, "sim_metrics")
    assert {"RMS error (rad) shoulder", "RMS error (rad) elbow"} <= set(sim[0])
    camp = _csv(arm_report, "campaign_summary")
    assert any(c.startswith("rms_error.elbow") for c in camp[0])


@pytest.mark.slow
def test_linear_against_nonlinear_is_the_arms(arm_report: Path) -> None:
    from mpadrc.sim.validation import validate_step

    v = _arm_study()["validation"]
    rows = _csv(arm_report, "validation_sinusoids")
    assert {r["driven axis"] for r in rows} == {"shoulder", "elbow"}
    assert all(r["within tolerance"] == "True" and float(r["error rel."]) < v["tolerance"] for r in rows)
    step = _csv(arm_report, "validation_step")[0]
    st = validate_step(
        plant=mpadrc.plant("two-link-arm"),
        q0=(0.0, np.deg2rad(v["hold"][0])),
        step=v["step"],
        k=v["k"],
        p=v["p"],
        omega0=v["omega0"],
        Ts=v["Ts"],
        fit_window=tuple(v["step_fit_window"]),
        tolerance=v["step_tolerance"],
    )
    assert float(step["decay fitted"]) == st.decay_sim  # the CSV keeps every digit
    assert step["within tolerance"] == "True" and st.passed
    assert _csv(arm_report, "validation_stability")[0]["agree"] == "True"


def test_default_output_folder_is_named_after_the_study() -> None:
    assert default_out(load_report_study()) == Path("reports") / "paper"
    assert default_out(load_report_study("two-link-arm")) == Path("reports") / "two-link-arm"


def _arm_study() -> dict:
    return tomllib.loads((analysis_dir() / "two-link-arm.toml").read_text())


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda d: d["theorem"].update(envelope_grid=[5, 5, 5]), r"^\[theorem\] envelope_grid: needs 2 counts"),
        (
            lambda d: d["closed_loop"].update(window_hold=[0.0, 200.0]),
            r"^\[closed_loop\] window_hold: 200 deg is outside the working range of scenario 'arm'",
        ),
        (lambda d: d["study"].update(kappa="yes"), r"^\[study\] kappa: must be a number"),
        (lambda d: d["study"].update(paper=True), r"^\[study\] paper: unknown key; valid: "),  # the core has no paper
        (lambda d: d["plant"].update(range_points=1), r"^\[plant\] range_points: must be >= 2"),
        (lambda d: d["validation"].update(step=[1e-3]), r"^\[validation\] step: needs 2 entries"),
        (
            lambda d: d["validation"].update(plant="arm"),
            r"^\[validation\] plant: unknown 'arm'; valid: scenarios, study",
        ),
        (
            lambda d: (d["validation"].update(plant="study"), d["validation"].pop("frequencies_hz")),
            r'^\[validation\] frequencies_hz: required when plant = "study" \(nothing is derived for it\)',
        ),
        (
            lambda d: d["validation"].update(hold=[200.0]),
            r"^\[validation\] hold: 200 deg is outside the working range",
        ),
    ],
)
def test_bad_generic_study_values_name_the_key(edit, match) -> None:
    d = copy.deepcopy(_arm_study())
    edit(d)
    with pytest.raises(ConfigError, match=match):
        ReportStudy.from_dict(d, source=str(analysis_dir() / "two-link-arm.toml"))


def _study_cases(**extra) -> ReportStudy:
    d = copy.deepcopy(_arm_study())
    d["validation"].update(
        plant="study", frequencies_hz=[7.0], settle_s=1.0, min_window_s=0.3, step_fit_window=[0.2, 0.5], **extra
    )
    return ReportStudy.from_dict(d, source=str(analysis_dir() / "two-link-arm.toml"))


def test_study_cases_need_the_extensions_validation_hook() -> None:
    from mpadrc.report.sections import validation

    st = _study_cases()
    with pytest.raises(
        ConfigError, match=r'^\[validation\] plant = "study": the study\'s extension .* no validation hook'
    ):
        validation.plan(st, st.config(False))


def test_the_validation_section_runs_the_extensions_cases() -> None:
    """``plant = "study"``: the section runs the hook's cases (here one Eq. (21) plant, n = 1, with an actuator
    limit far above its torque and notes of its own) with the study's shared ``[validation]`` keys, and takes the
    tables' wording and the driven-axis labels from the plan."""
    from functools import partial
    from types import SimpleNamespace

    from mpadrc.controllers import Actuator
    from mpadrc.plants.linear import LinearPlant
    from mpadrc.report.extension import ReportExtension, ValidationCase, ValidationPlan
    from mpadrc.report.sections import validation
    from mpadrc.sim.validation import validate_sinusoids, validate_stability, validate_step

    plant = LinearPlant(A1=np.array([[0.1]]), A0=np.array([[2.0]]), B=np.array([[0.8]]))
    common = {"plant": plant, "q0": (0.0,), "p": 50.0, "omega0": 2000.0, "Ts": 1e-5}
    seen = []

    def hook(study, cfg):
        seen.append(list(cfg.get("validation", "cases")))
        case = ValidationCase(
            label="own",
            key="own_0",
            where="its own plant",
            at="q0 = 0",
            sinusoids=partial(
                validate_sinusoids, **common, k=100.0, amplitude=1e-3, actuator=Actuator(1e3), notes="mine"
            ),
            step=partial(validate_step, **common, k=100.0, step=1e-3),
            stability=partial(validate_stability, **common, step=1e-4),
            axis_labels=("x",),
        )
        return ValidationPlan((case,), column="case", amplitude="a tiny one", note="set up by the study")

    st = _study_cases(cases=["own"])
    cfg = st.config(False)
    res = validation.compute(st, cfg, SimpleNamespace(extension=ReportExtension(validation=hook)))
    assert seen == [["own"]]
    sin, step, stab = res.tables
    assert sin.columns[0] == step.columns[0] == stab.columns[0] == "case"
    assert sin.note == "set up by the study" and "(a tiny one)" in sin.caption
    assert [r[:3] for r in sin.rows] == [("own", 7.0, "x")]
    (fig,) = res.figures
    assert fig.id == "validation_own_0" and "on its own plant at q0 = 0:" in fig.caption
    sv = fig.data["sinusoids"]
    assert sv.notes == "mine" and sv.tolerance == cfg.get("validation", "tolerance")
    assert sv.max_rel_error < 1e-5  # a linear plant is its own prediction; the limit is never reached
    assert fig.data["step"].fit_window == (0.2, 0.5)
    assert res.data["summary"]["own"]["stability_passed"]


def test_validation_gain_left_out_is_derived_from_the_design() -> None:
    """Without ``[validation] k``, the per-axis loop gain of the study's first design at the hold point: the
    geometric mean of diag(B(q) beta0), q = (0, 45 deg)."""
    from mpadrc.report.sections.common import hold_model

    d = copy.deepcopy(_arm_study())
    d["validation"].pop("k")
    st = ReportStudy.from_dict(d, source=str(analysis_dir() / "two-link-arm.toml"))
    scen = st.scenarios[0]
    B = hold_model(scen, (0.0, np.deg2rad(45.0))).B
    gains = np.diag(B) * np.asarray(scen.controllers["mp-adrc"]["beta0"], dtype=float)
    assert st.config(False).get("validation", "k") == pytest.approx(float(np.sqrt(gains[0] * gains[1])), rel=1e-3)


def test_plant_override_reaches_the_scenarios_and_the_campaign() -> None:
    st = load_report_study("two-link-arm", params="kelly2005-pelican")
    assert st.scenarios[0].params_name == "kelly2005-pelican"
    with pytest.raises(ConfigError, match=r"params: unknown two-link-arm parameter set 'nope'"):
        load_report_study("two-link-arm", params="nope")


def test_generic_sweeps_equal_the_wing_sweeps_to_the_bit() -> None:
    """The core's plant-generic local models (working range, trajectory) give the wing exactly those of the
    paper study's wing module, the hold torque M (q'' - q''_free) at every point (its numbers do not move)."""
    from mpadrc.linear import linearize_points
    from mpadrc.report.sections.common import range_grid, trajectory
    from mpadrc.sim.scenario import load_scenario
    from mpadrc_gouvea2023.wing import wing_linearization

    scen = load_scenario("sim2")
    wing = scen.plant()
    t, q, qd, qdd = trajectory(scen, 9)
    A1, A0, B = linearize_points(wing, q, qd, qdd)
    for i in range(q.shape[0]):
        lin = wing_linearization(wing, q[i], qd[i], qdd[i])
        for a, b in zip((A1[i], A0[i], B[i]), (lin.A1, lin.A0, lin.B), strict=True):
            np.testing.assert_array_equal(a, b)
    Q = range_grid(wing, (3, 3, 3))
    grids = (
        np.linspace(-np.pi, np.pi, 3),
        np.deg2rad(np.linspace(-80.0, 80.0, 3)),
        np.linspace(-np.pi / 2, np.pi / 2, 3),
    )
    np.testing.assert_array_equal(Q, np.stack(np.meshgrid(*grids, indexing="ij"), axis=-1).reshape(-1, 3))


def test_plant_override_of_the_paper_study_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"^plant: the paper study"):
        load_report_study("paper", plant="two-link-arm")


def test_envelope_grid_defaults_to_one_count_for_every_axis() -> None:
    """Left out, ``[theorem] envelope_grid`` is 9 points on every axis of whatever plant the study has (not the
    wing's three counts); one integer means the same as a list of n equal counts."""
    from mpadrc.report.sections.common import range_grid

    d = copy.deepcopy(_arm_study())
    d["theorem"].pop("envelope_grid")
    d.get("quick", {}).get("theorem", {}).pop("envelope_grid", None)
    st = ReportStudy.from_dict(d, source=str(analysis_dir() / "two-link-arm.toml"))
    plant = st.scenarios[0].plant()
    assert st.base["theorem"]["envelope_grid"] == 9
    Q = range_grid(plant, 9)
    assert Q.shape == (81, 2)
    np.testing.assert_array_equal(Q, range_grid(plant, (9, 9)))
    d["theorem"]["envelope_grid"] = 5
    assert (
        ReportStudy.from_dict(d, source=str(analysis_dir() / "two-link-arm.toml")).base["theorem"]["envelope_grid"] == 5
    )


def test_the_default_study_is_an_installed_study_packages_own(monkeypatch):
    """Without --study: the study a study package names by its entry point, else the core's two-link-arm."""
    import importlib.metadata as md

    from mpadrc.config import CORE_STUDY, default_study

    assert default_study() == "paper"  # this checkout's study package offers paper.toml as "paper"
    # a study package whose folder holds no study file of its entry point's name
    eps = md.EntryPoints([md.EntryPoint("nostudy", "mpadrc_gouvea2023:STUDY_DIR", "mpadrc.studies")])
    monkeypatch.setattr(md, "entry_points", lambda group=None: eps if group == "mpadrc.studies" else md.EntryPoints())
    assert default_study() == CORE_STUDY == "two-link-arm"


def test_a_point_is_written_in_its_axes_units_whatever_their_names():
    """Degrees for an angle unit, the unit itself otherwise, no unit when none is given: by unit, never by name."""
    import numpy as np

    from mpadrc.report.sections.common import point_text

    q = np.array([np.pi / 2, 0.25])
    assert point_text(("alpha", "x"), q, ("rad", "m")) == "alpha=90 deg, x=0.25 m"
    assert point_text(("shoulder", "elbow"), q, ("rad", "rad")) == "shoulder=90 deg, elbow=14.3 deg"
    assert point_text(("alpha", "beta"), q) == "alpha=1.571, beta=0.25"
