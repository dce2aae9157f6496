"""A campaign built in Python from plant objects: the same records on every backend and as its study file.

The plant is the tests' own (:mod:`_pendulums`, a ``MechanicalPlant.from_functions`` pendulum pair), given to
``CampaignStudy.create`` as an object with no ``[plant]`` table anywhere; the workers receive it pickled.
"""

from __future__ import annotations

import json
import threading
import tomllib

import _pendulums as P
import numpy as np
import pytest

from mpadrc.campaign import CampaignStudy, InlineBackend, LocalBackend, load_campaign_study, run_campaign
from mpadrc.errors import InputError
from mpadrc.sim.scenario import Scenario


def bits(records) -> list[str]:
    """Exact, NaN-safe identity of records (JSON floats are repr: every bit)."""
    return [json.dumps(r.as_dict(), sort_keys=True) for r in records]


def scenario_doc() -> dict:
    return tomllib.loads(P.SCENARIO_TOML)


@pytest.fixture(scope="module")
def plant():
    return P.pendulum_pair()


@pytest.fixture(scope="module")
def study(plant):
    return CampaignStudy.create(scenario_doc(), ["ladrc", "pd"], plant=plant, **P.STUDY)


@pytest.fixture(scope="module")
def inline(study):
    return run_campaign(study, backend=InlineBackend())


def test_the_study_runs_the_given_plant(study, plant, inline):
    assert study.scenario.built_plant is plant and study.scenario.axis_names == ("left", "right")
    assert study.total_runs == 3 * 3 and inline.complete
    assert {r.status for r in inline.records} == {"ok"}, [r.note for r in inline.records]
    assert all(np.isfinite(r.metric("rms_error.left")) for r in inline.records)
    d = study.as_dict()  # no [plant] table: the plant is identified by its recipe
    assert "plant" not in d["scenario_data"] and d["plant"]["name"] == "pendulum-pair"
    assert d["plant"]["code"] is not None


def test_local_pool_gives_the_same_records(study, inline):
    with LocalBackend(2) as be:
        pooled = run_campaign(study, backend=be)
    assert bits(pooled.records) == bits(inline.records)


def test_the_study_file_with_a_factory_gives_the_same_records(tmp_path, inline):
    (tmp_path / "pend.py").write_text("from _pendulums import pendulum_pair\n")
    (tmp_path / "scenario.toml").write_text('[plant]\nfactory = "pend.py:pendulum_pair"\n' + P.SCENARIO_TOML)
    grid = "".join(
        f"[grid.{t}]\n" + "".join(f"{k} = {list(v)}\n" for k, v in g.items()) for t, g in P.STUDY["grid"].items()
    )
    (tmp_path / "study.toml").write_text(
        f'[campaign]\nname = "{P.STUDY["name"]}"\nscenario = "scenario.toml"\ncontrollers = ["ladrc", "pd"]\n'
        f"runs = {P.STUDY['runs']}\nseed = {P.STUDY['seed']}\n"
        f'[parameters]\ndistribution = "{P.STUDY["distribution"]}"\n{grid}'
    )
    from_file = load_campaign_study(tmp_path / "study.toml")
    assert from_file.scenario.plant_spec.kind == "factory"
    assert bits(run_campaign(from_file, workers=0).records) == bits(inline.records)


def test_a_scenario_object_and_controller_gains(plant, inline):
    scen = Scenario.from_dict({"plant": {"kind": "linear", "B": [[1.0, 0.0], [0.0, 1.0]]}, **scenario_doc()})
    gains = dict(scenario_doc()["controllers"]["ladrc"])
    study = CampaignStudy.create(
        scen, {"ladrc": gains, "pd": scenario_doc()["controllers"]["pd"]}, plant=plant, **P.STUDY
    )
    assert study.scenario.built_plant is plant
    assert bits(run_campaign(study, workers=0).records) == bits(inline.records)


def test_resume_checks_the_plant(tmp_path, plant, study, inline):
    out = tmp_path / "out"
    first = run_campaign(study, workers=0, out=out, max_new_runs=4)
    assert not first.complete
    again = CampaignStudy.create(scenario_doc(), ["ladrc", "pd"], plant=P.pendulum_pair(), **P.STUDY)
    assert again.fingerprint() == study.fingerprint()  # another object, the same recipe
    with LocalBackend(2) as be:
        done = run_campaign(again, backend=be, out=out, resume=True)
    assert done.resumed == 4 and bits(done.records) == bits(inline.records)
    other = P.pendulum_pair().__class__.from_functions(
        2,
        inertia=lambda q: np.eye(2),
        coriolis=P.coriolis,
        gravity=P.gravity,
        name="pendulum-pair",
        axis_names=("left", "right"),
    )
    changed = CampaignStudy.create(scenario_doc(), ["ladrc", "pd"], plant=other, **P.STUDY)
    assert changed.fingerprint() != study.fingerprint()
    with pytest.raises(InputError, match="holds a different campaign"):
        run_campaign(changed, workers=0, out=out, resume=True)


def test_a_plant_that_does_not_pickle_is_refused_before_any_run(tmp_path):
    lock = threading.Lock()  # neither pickle nor cloudpickle can send it

    def gravity(q):
        assert lock is not None
        return P.gravity(q)

    with pytest.warns(Warning):  # numba cannot compile the closure: the Python fallback says so
        plant = P.pendulum_pair().__class__.from_functions(
            2, inertia=P.inertia, coriolis=P.coriolis, gravity=gravity, name="locked", cache=False
        )
    study = CampaignStudy.create(scenario_doc(), ["pd"], plant=plant, name="locked", runs=1, distribution="nominal")
    with LocalBackend(1) as be, pytest.raises(InputError, match=r"'locked'.*does not pickle.*workers=0"):
        run_campaign(study, backend=be, out=tmp_path / "out")
    assert not (tmp_path / "out" / "runs.jsonl").exists()  # refused before the journal is begun
    assert run_campaign(study, workers=0).complete  # in this process it runs


def test_python_arguments_are_checked_like_the_file_keys(plant):
    with pytest.raises(InputError, match=r"\[campaign\] runs"):
        CampaignStudy.create(scenario_doc(), ["pd"], plant=plant, runs=0, distribution="nominal")
    with pytest.raises(InputError, match=r"\[parameters\] distribution.*no numeric parameters"):
        CampaignStudy.create(scenario_doc(), ["pd"], plant=plant)
    with pytest.raises(InputError, match=r"\[parameters\] set: the plant was given as an object"):
        CampaignStudy.create(scenario_doc(), ["pd"], plant=plant, params_set="other", distribution="nominal")
    with pytest.raises(InputError, match="params: a plant given as an object"):
        CampaignStudy.create(scenario_doc(), ["pd"], plant=plant, params="other", distribution="nominal")
    with pytest.raises(InputError, match="scenario: must be a Scenario"):
        CampaignStudy.create(42, ["pd"], plant=plant, distribution="nominal")


def test_a_study_file_takes_a_plant_object(tmp_path, inline):
    """``load_campaign_study(..., plant=obj)``: the file's scenario with its [plant] replaced by the object."""
    (tmp_path / "scenario.toml").write_text(
        '[plant]\nkind = "linear"\nB = [[1.0, 0.0], [0.0, 1.0]]\n' + P.SCENARIO_TOML
    )
    grid = "".join(
        f"[grid.{t}]\n" + "".join(f"{k} = {list(v)}\n" for k, v in g.items()) for t, g in P.STUDY["grid"].items()
    )
    (tmp_path / "study.toml").write_text(
        f'[campaign]\nname = "{P.STUDY["name"]}"\nscenario = "scenario.toml"\ncontrollers = ["ladrc", "pd"]\n'
        f"runs = {P.STUDY['runs']}\nseed = {P.STUDY['seed']}\n"
        f'[parameters]\ndistribution = "{P.STUDY["distribution"]}"\n{grid}'
    )
    study = load_campaign_study(tmp_path / "study.toml", plant=P.pendulum_pair())
    assert study.scenario.plant_spec.label == "pendulum-pair"
    assert bits(run_campaign(study, workers=0).records) == bits(inline.records)


def test_a_report_study_takes_a_plant_object():
    """``ReportStudy.create`` is what the study file is read into; a plant object replaces every scenario's."""
    from mpadrc.config import bundled_file
    from mpadrc.report.study import ReportStudy, load_report_study

    path = bundled_file("two-link-arm")
    data = tomllib.loads(path.read_text())
    plant = P.pendulum_pair()
    from_file = load_report_study(path, plant=plant)
    built = ReportStudy.create(
        settings={k: v for k, v in data.items() if k != "quick"}, quick=data["quick"], plant=plant, source=str(path)
    )
    for st in (from_file, built):
        (scen,) = st.scenarios
        assert scen.built_plant is plant and scen.plant_spec.label == "pendulum-pair"
    for quick in (False, True):
        assert built.config(quick).as_dict() == from_file.config(quick).as_dict()
    doc = scenario_doc()
    doc["controllers"]["mp-adrc"] = {"type": "mp-adrc", "p": 40.0, "omega0": 300.0, "beta0": [50.0, 19.2]}
    own = ReportStudy.create(
        [doc],
        settings={"study": {"title": "Pendulums"}, "theorem": {"tunings": ["mp-adrc"]}, "campaign": {"file": ""}},
        plant=plant,
    )
    assert own.scenarios[0].name == "pendulums" and own.scenarios[0].built_plant is plant
    with pytest.raises(InputError, match=r"\[study\] scenarios.*must be a Scenario"):
        ReportStudy.create([42], settings={"study": {"title": "x"}, "theorem": {"tunings": ["mp-adrc"]}})


def test_a_plant_the_workers_cannot_rebuild_is_refused_before_any_run(tmp_path, monkeypatch):
    """Functions of a module that exists only in this process (as a script's ``__main__`` or a notebook's cells to
    the workers): they pickle by reference here, and a worker cannot import them."""
    import sys
    import types

    mod = types.ModuleType("mpadrc_test_only_here")
    exec(
        "import numpy as np\n"
        "def inertia(q):\n    return np.array([[0.25, 0.0], [0.0, 0.096]])\n"
        "def coriolis(q, qd):\n    return np.zeros((2, 2))\n"
        "def gravity(q):\n    return np.array([4.9 * np.sin(q[0]), 2.35 * np.sin(q[1])])\n",
        mod.__dict__,
    )
    monkeypatch.setitem(sys.modules, mod.__name__, mod)
    plant = P.pendulum_pair().__class__.from_functions(
        2, inertia=mod.inertia, coriolis=mod.coriolis, gravity=mod.gravity, name="only-here"
    )
    study = CampaignStudy.create(scenario_doc(), ["pd"], plant=plant, name="here", runs=1, distribution="nominal")
    with (
        LocalBackend(1) as be,
        pytest.raises(InputError, match=r"'only-here' cannot be rebuilt in a worker.*workers=0"),
    ):
        run_campaign(study, backend=be, out=tmp_path / "out")
    assert not (tmp_path / "out" / "runs.jsonl").exists()
