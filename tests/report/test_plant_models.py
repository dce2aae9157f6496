"""A plant's models side by side (issue 20): any plant that offers alternative models of itself
(:func:`mpadrc.plants.protocol.plant_models`) gets the Theorem 1 section's ``theorem_models`` findings, worded with
its own labels and units; the wing is not asked for.  The plant here is a one-axis motor of this test's own whose
two models differ only in the rotor's inertia, the heavy one putting the loop gain below K's window."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from mpadrc.linear import verdict
from mpadrc.report import load_report_study
from mpadrc.report.results import StudyContext
from mpadrc.report.sections import theorem as th
from mpadrc.report.sections.common import tuning

MOTOR_PY = """
import numpy as np
import sympy as sp
from mpadrc import MechanicalPlant
from mpadrc.plants.protocol import PlantModel, WorkingRange

INERTIA = {"light": 2.0e-3, "heavy": 5.0e-2}  # kg m^2
LABELS = {"light": ("light rotor", "the catalogue's rotor"), "heavy": ("heavy rotor", "with the flywheel")}


def _motor(J):
    q = sp.Symbol("shaft", real=True)
    Js = sp.Symbol("J", positive=True)
    return MechanicalPlant.from_symbolic(
        [q], sp.Matrix([[Js]]), 0, params={Js: J}, name="two-rotor-motor", axis_units=["rad"],
        working_range=WorkingRange(np.array([-np.pi / 4]), np.array([np.pi / 4])),
    )


class OneRotorMotor:
    def __init__(self, rotor="light"):
        self._plant = _motor(INERTIA[rotor])
        self.rotor = rotor

    def __getattr__(self, name):
        return getattr(self._plant, name)


class TwoRotorMotor(OneRotorMotor):
    def models(self):
        return tuple(
            PlantModel(k, *LABELS[k][:1], self if k == self.rotor else TwoRotorMotor(k), LABELS[k][1])
            for k in INERTIA
        )


def make_plant(params=None):
    return TwoRotorMotor()


def make_single(params=None):
    return OneRotorMotor()
"""
SIM = """
[plant]
factory = "motor.py:{factory}"

[scenario]
name = "motor"
duration = 1.0
Ts = 2.5e-4
transient_s = 0.3
noise_cutoff_hz = 50.0
q0 = [0.0]

[actuator]
tau_max = 0.5

[reference]
kind = "constant"
value = [0.3]

[controllers.mp-adrc]
type = "mp-adrc"
p = 20.0
omega0 = 400.0
beta0 = [0.2]        # loop gain beta0 / J: 100 rad/s (light, inside K), 4 rad/s (heavy, below p/2)
"""
STUDY = """
[study]
title = "A motor with two rotors"
scenarios = ["motor-sim.toml"]
[tuning]
propose = false
[quick]
theorem = { envelope_grid = 3, trajectory_points = 5 }
"""
#: Words of the wing and the paper (as tests/report/test_generic_report.py).
WING = re.compile(r"\b(wings?|flap\w*|pitch|beta|alpha|gamma|ornithopter|Table [12]|Appendix A)\b", re.IGNORECASE)


def _study(folder: Path, factory: str):
    (folder / "motor.py").write_text(MOTOR_PY)
    (folder / "motor-sim.toml").write_text(SIM.format(factory=factory))
    (folder / "motor.toml").write_text(STUDY)
    return load_report_study(folder / "motor.toml")


@pytest.fixture(scope="module")
def two(tmp_path_factory):
    st = _study(tmp_path_factory.mktemp("two-rotors"), "make_plant")
    cfg = st.config(True)
    return st, cfg, th.compute(st, cfg, StudyContext())


def _max_re(plant, q, tun):
    lin = plant.linearize(np.asarray(q, dtype=float))
    return verdict(lin.B, tun.p, tun.omega0, tun.beta0_value, A1=lin.A1, A0=lin.A0, c0=1.0).exact.max_real_part


def test_a_plant_with_two_models_gets_them_side_by_side(two):
    st, cfg, res = two
    table = next(t for t in res.tables if t.id == "theorem_models")
    assert table.column("model") == ["light rotor", "heavy rotor"]
    assert "The plant's models side by side (light rotor (the scenarios' model): the catalogue's rotor; heavy " in (
        table.caption
    )
    scen = st.scenario("motor")
    tun = tuning(scen, "mp-adrc")
    offered = {m.name: m.plant for m in scen.plant().models()}
    found = {k: res.data.models[("motor", "mp-adrc", k)] for k in ("light", "heavy")}
    for k, m in found.items():
        assert m.max_real_q0 == pytest.approx(_max_re(offered[k], scen.q0, tun), rel=1e-6)
        Q = offered[k].working_range.grid(3)
        assert m.envelope_points == len(Q) == 3
        assert m.envelope_stable == sum(_max_re(offered[k], q, tun) < 0 for q in Q)
    light, heavy = found["light"], found["heavy"]
    assert light.own and not heavy.own
    assert light.envelope_stable == 3 and light.certificate == "certified"
    assert heavy.max_real_q0 > 0 and heavy.envelope_stable == 0 and heavy.certificate == "counterexample"
    # the failing point in the plant's own axis and unit (rad shown in degrees), not in the wing's angles
    cell = table.rows[1][table.columns.index("failing cell centre")]
    assert cell.startswith("shaft=") and cell.endswith(" deg")
    para = next(p for p in res.paragraphs if "table theorem_models" in p)
    assert para.startswith("The model-dependent findings under both models of the plant (table theorem_models).")
    assert "motor, mp-adrc: light rotor: stable at 3 of 3 envelope points" in para
    assert "heavy rotor: stable at 0 of 3 envelope points, certificate counterexample at shaft=" in para
    # the single-model tables name the model they use
    caps = {t.id: t.caption for t in res.tables}
    assert "at the hold point q0 (light rotor):" in caps["theorem_conditions"]


def test_the_section_speaks_of_the_plant(two):
    _, _, res = two
    texts = [res.title, *res.paragraphs] + [t.caption for t in res.tables] + [f.caption for f in res.figures]
    assert res.title == "Theorem 1"
    assert not [t for t in texts if WING.search(t)]


def test_a_plant_with_one_model_has_no_models_table(tmp_path):
    st = _study(tmp_path, "make_single")
    cfg = st.config(True)
    res = th.compute(st, cfg, StudyContext())
    assert "theorem_models" not in {t.id for t in res.tables}
    assert not res.data.models
    assert "(light rotor)" not in next(t for t in res.tables if t.id == "theorem_conditions").caption


def test_an_unknown_model_is_refused(two):
    st, cfg, _ = two
    scen = st.scenario("motor")
    with pytest.raises(Exception, match="the plant has no model 'derived'; valid: light, heavy"):
        th.model_findings(scen, tuning(scen, "mp-adrc"), cfg, "derived")
