"""Both models of the wing side by side (issue 19): the Theorem 1 section's theorem_models findings and the Table 2
readings under the derived M and the printed Appendix A M, each checked against a direct computation with the
public API (the exact loop's poles point by point through :func:`mpadrc.linear.verdict`, not the batched sweep the
section uses)."""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc.linear import verdict
from mpadrc.report import load_report_study
from mpadrc.report.results import StudyContext
from mpadrc.report.sections import theorem as th
from mpadrc.report.sections.common import tuning
from mpadrc_gouvea2023.plant import WingModel
from mpadrc_gouvea2023.readings import table2_readings
from mpadrc_gouvea2023.report import EXTENSION
from mpadrc_gouvea2023.report import readings as rd
from mpadrc_gouvea2023.wing import model_name

VARIANTS = ("derived", "appendix-a")


@pytest.fixture(scope="module")
def study():
    return load_report_study()


def _max_re(wing, q, p, omega0, beta0, *, b_only=False):
    lin = wing.linearize(np.asarray(q, dtype=float))
    A1, A0 = (np.zeros((3, 3)), np.zeros((3, 3))) if b_only else (lin.A1, lin.A0)
    return verdict(lin.B, p, omega0, beta0, A1=A1, A0=A0, c0=1.0).exact.max_real_part


def test_theorem_models_match_a_direct_computation(study):
    cfg = study.config(quick=True)
    scen = study.scenario("sim1")
    tun = tuning(scen, "mp-adrc-workbench")
    ctx = StudyContext(extension=EXTENSION)  # the paper study's extension encloses the wing's M
    found = {v: th.model_findings(scen, tun, cfg, v, ctx) for v in VARIANTS}
    for v, m in found.items():
        wing = WingModel.from_set("gouvea2023-sim1", variant=v)
        Q = wing.working_range.grid(tuple(cfg.get("theorem", "envelope_grid")))
        re = [_max_re(wing, q, tun.p, tun.omega0, tun.beta0_value) for q in Q]
        assert m.model == v and m.envelope_points == len(Q)
        assert m.envelope_stable == sum(r < 0 for r in re)
        assert m.max_real_q0 == pytest.approx(_max_re(wing, scen.q0, tun.p, tun.omega0, tun.beta0_value), rel=1e-6)
    d, a = found["derived"], found["appendix-a"]
    # the workbench tuning's counterexample exists only for the derived M (README, "Theorem 1, corrected") ...
    assert d.certificate == "counterexample" and a.certificate == "certified" and a.failing_point is None
    assert np.degrees(d.failing_point[1]) == pytest.approx(-70.0, abs=1.0)
    assert np.degrees(d.failing_point[0]) == pytest.approx(-157.5, abs=1.0)
    # ... and is a real one: the B-only loop is unstable there under the derived M, stable under the printed one
    pt = d.failing_point
    wd, wa = (WingModel.from_set("gouvea2023-sim1", variant=v) for v in VARIANTS)
    assert _max_re(wd, pt, tun.p, tun.omega0, tun.beta0_value, b_only=True) > 0
    assert _max_re(wa, pt, tun.p, tun.omega0, tun.beta0_value, b_only=True) < 0
    table = th.models_table({("sim1", tun.entry, v): m for v, m in found.items()})
    assert table.column("model") == ["derived M", "Appendix A M (as printed)"] == [m.label for m in found.values()]
    assert table.column("envelope stable") == [f"{m.envelope_stable}/{m.envelope_points}" for m in found.values()]


def test_readings_under_both_models_match_a_direct_count(study):
    cfg = study.config(quick=True)
    by_model = rd.compute_readings_models(study, cfg)
    assert tuple(by_model) == VARIANTS
    n = cfg.get("theorem", "envelope_grid")
    env = [np.linspace(-h, h, k) for h, k in zip((np.pi, np.deg2rad(80.0), np.pi / 2), n, strict=True)]
    Q = np.stack(np.meshgrid(*env, indexing="ij"), -1).reshape(-1, 3)
    for v in VARIANTS:
        wing = WingModel.from_set("gouvea2023-sim1", variant=v)
        unit = next(r for r in by_model[v] if r.reading.id == "unit-gain-plant")
        b0 = 5000.0 * wing.inertia(np.zeros(3))  # beta0 = 5000 M(q0) of this model's design wing
        direct = sum(_max_re(wing, q, 80.0, 3e4, b0) < 0 for q in Q)
        w = unit.wings[0]
        assert w.wing == "sim1" and w.envelope_points == len(Q) and w.envelope_stable == direct
        printed = next(r for r in by_model[v] if r.reading.id == "printed")
        assert printed.wings[0].envelope_stable == sum(_max_re(wing, q, 80.0, 3e4, 5000.0) < 0 for q in Q) == 0
    t = rd.readings_models_table(by_model)
    row = dict(zip(t.columns, next(r for r in t.rows if r[0] == "unit-gain-plant"), strict=True))
    for v in VARIANTS:
        u = next(r for r in by_model[v] if r.reading.id == "unit-gain-plant").wings[0]
        assert row[f"sim1, {model_name(v)}: envelope stable"] == f"{u.envelope_stable}/{u.envelope_points}"
    assert "differ for unit-gain-plant" in rd.models_paragraph(by_model)


def test_unit_gain_reading_on_the_full_envelope_depends_on_the_model():
    """The figures docs/table2-readings.md and the README quote (full study grid, 9 x 9 x 9 hold points, Sim 1):
    the unit-gain reading is stable at 27 of 729 points with the derived M and at 441 with the printed one."""
    env = (
        np.linspace(-np.pi, np.pi, 9),
        np.deg2rad(np.linspace(-80.0, 80.0, 9)),
        np.linspace(-np.pi / 2, np.pi / 2, 9),
    )
    counts = {}
    for v in VARIANTS:
        res = table2_readings({"sim1": WingModel.from_set("gouvea2023-sim1", variant=v)}, "sim1", envelope=env)
        counts[v] = next(r for r in res if r.reading.id == "unit-gain-plant").wings[0].envelope_stable
    assert counts == {"derived": 27, "appendix-a": 441}
