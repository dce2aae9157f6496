"""A report study for plants of one's own (issue 23): a one-axis motor with viscous friction and a +-45 deg working
range, and a revolute-prismatic arm with an axis in metres, each written here as a plant factory file, a scenario
and a study, built in quick mode.  Checked: every derived default from the plant and the design (the omega0 map
around the design's omega0, the frequency range ending at or below pi/Ts, hold points inside the working range in
the axis's own unit), no wing words and no empty caption in the text, every trend sentence agreeing with the table
it sits above, and the paper study's resolved configuration unchanged by the derived defaults.
"""

from __future__ import annotations

import csv
import json
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mpadrc.errors import ConfigError
from mpadrc.report import load_report_study
from mpadrc.report.study import DERIVED, ReportStudy

MOTOR_PY = """
import numpy as np
from mpadrc import MechanicalPlant
from mpadrc.plants.protocol import WorkingRange

J, b = 2.0e-3, 1.0e-2  # kg m^2, N m s/rad


def make_plant(params=None):
    return MechanicalPlant.from_functions(
        1,
        inertia=lambda q: np.array([[J]]),
        coriolis=lambda q, qd: np.array([[0.0]]),
        gravity=lambda q: np.array([0.0]),
        external=lambda q, qd, t: np.array([-b * qd[0]]),
        name="dc-motor",
        axis_names=["shaft"],
        axis_units=["rad"],
        working_range=WorkingRange(np.array([-np.pi / 4]), np.array([np.pi / 4])),
    )
"""
MOTOR_SIM = """
[plant]
factory = "motor.py:make_plant"

[scenario]
name = "motor"
description = "A DC motor with viscous friction stepping to 0.3 rad"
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

[noise]
std = 1.0e-5
seed = 1

[controllers.mp-adrc]
type = "mp-adrc"
p = 20.0
omega0 = 400.0
beta0 = [0.2]        # loop gain k = beta0 B = 100 rad/s, inside (p/2, 0.878 omega0)

[controllers.pd]
type = "pd"
Kp = [0.2]
Kv = [0.02]
tau_d = 1.0e-3
"""
RP_PY = """
import numpy as np
from mpadrc import MechanicalPlant
from mpadrc.plants.protocol import WorkingRange

J, m = 0.05, 2.0  # kg m^2 (the hub), kg (the slider)


def inertia(q):
    return np.array([[J + m * q[1] ** 2, 0.0], [0.0, m]])


def coriolis(q, qd):
    return np.array([[m * q[1] * qd[1], m * q[1] * qd[0]], [-m * q[1] * qd[0], 0.0]])


def make_plant(params=None):
    return MechanicalPlant.from_functions(
        2,
        inertia=inertia,
        coriolis=coriolis,
        gravity=lambda q: np.zeros(2),
        name="rp-arm",
        axis_names=["swing", "reach"],
        axis_units=["rad", "m"],
        working_range=WorkingRange(np.array([-np.pi / 2, 0.2]), np.array([np.pi / 2, 0.8])),
    )
"""
RP_SIM = """
[plant]
factory = "rp.py:make_plant"

[scenario]
name = "rp"
description = "A revolute-prismatic arm in a horizontal plane"
duration = 1.0
Ts = 2.5e-4
transient_s = 0.3
noise_cutoff_hz = 50.0
q0 = [0.0, 0.5]

[actuator]
tau_max = [20.0, 50.0]

[reference]
kind = "sinusoid"
amplitude = [0.3, 0.1]
frequency_hz = [1.0, 2.0]
phase_rad = [0.0, 0.0]
offset = [0.0, 0.5]

[noise]
std = 1.0e-5
seed = 1

[controllers.mp-adrc]
type = "mp-adrc"
p = 20.0
omega0 = 400.0
beta0 = [100.0, 200.0]

[controllers.pd]
type = "pd"
Kp = [10.0, 40.0]
Kv = [1.0, 4.0]
tau_d = 1.0e-3
"""
#: The quick sizes of both studies (small grids: each build well under a minute).
QUICK = """
[quick]
eso = { n_omega = 40 }
theorem = { envelope_grid = 3, trajectory_points = 5 }
frequency = { n_omega = 40, mu_points = 10, margin_points = 100 }
simulation = { duration = 0.4, plot_points = 100 }

[quick.closed_loop]
window_grid = 61
Ts_grid = 13
approx_points = 9
map_b_points = 7
map_points = 5
rootlocus_points = 12
"""
STUDIES = {
    "motor": (
        "motor.py",
        MOTOR_PY,
        MOTOR_SIM,
        '[study]\ntitle = "A DC motor"\nscenarios = ["motor-sim.toml"]\n[tuning]\npropose = false\n',
    ),
    "rp": (
        "rp.py",
        RP_PY,
        RP_SIM,
        '[study]\ntitle = "A revolute-prismatic arm"\nscenarios = ["rp-sim.toml"]\n'
        "[tuning]\npropose = false\n[validation]\nenabled = false\n",
    ),
}
#: Words of the wing and the paper that a generic section must not write (the disk margin's alpha, Seiler et al.
#: 2020, is not the wing's: :data:`NOT_WING` is removed first).
WING = re.compile(r"\b(wings?|flap\w*|pitch|beta|alpha|gamma|ornithopter|Table [12]|Appendix A)\b", re.IGNORECASE)
NOT_WING = re.compile(r"disk alpha|disk margin \(alpha")


def _write(folder: Path, name: str) -> Path:
    py, plant, sim, study = STUDIES[name]
    (folder / py).write_text(plant)
    (folder / f"{name}-sim.toml").write_text(sim)
    (folder / f"{name}.toml").write_text(study + QUICK)
    return folder / f"{name}.toml"


def _study(folder: Path, name: str) -> ReportStudy:
    return load_report_study(_write(folder, name))


def _build(tmp_path_factory, name: str) -> tuple[Path, object]:
    """The quick report of study ``name``, its figures not drawn (the text, tables and figure data are what is
    checked; one figure is drawn by :func:`test_window_legend_names_the_plants_axis`), and a two-rate design space."""
    from mpadrc.report import compute_study, write_report
    from mpadrc.report import writer as wr
    from mpadrc.report.sections import design_space as ds

    folder = tmp_path_factory.mktemp(name)
    st = _study(folder, name)
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(ds.TS_FACTORS, "quick", (0.1, 1.0))
        mp.setattr(wr, "_figures", lambda figs, *a, **k: {f.id: f"figures/{f.id}" for f in figs})
        res = compute_study(st, quick=True)
        write_report(res, folder / "report")
    return folder / "report", res


@pytest.fixture(scope="module")
def motor(tmp_path_factory):
    return _build(tmp_path_factory, "motor")


@pytest.fixture(scope="module")
def rp(tmp_path_factory):
    return _build(tmp_path_factory, "rp")


def _csv(folder: Path, table: str) -> list[dict[str, str]]:
    with (folder / "data" / f"{table}.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def _texts(folder: Path) -> list[tuple[str, str]]:
    """``(where, text)`` of every paragraph, table caption, column, note and figure caption of report.json."""
    doc = json.loads((folder / "report.json").read_text())
    out = []
    for s in doc["sections"]:
        for part in (s, *s["subsections"]):
            out += [(f"{s['key']} paragraph", p) for p in part["paragraphs"]]
            for t in part["tables"]:
                out += [(f"table {t['id']}", t["caption"]), (f"table {t['id']} note", t.get("note") or "-")]
                out += [(f"table {t['id']} column", c) for c in t["columns"]]
            out += [(f"figure {f['id']}", f["caption"]) for f in part["figures"]]
    return out


# --------------------------------------------------------------------------- the paper's configuration


#: The paper study's resolved configuration (full and quick) with the defaults before they were derived (the wing's
#: values), recorded from that version: the derived defaults must leave every value of the paper study as it was.
PAPER_CONFIG = {
    "full": {
        "campaign": {"duration": None, "file": "paper-campaign.toml", "runs": 30, "workers": 2},
        "claims": {
            "error_gains": [1000.0, 10000.0, 100000.0, 1000000.0],
            "eso_bandwidth_per_gain": 30.0,
            "robustness_fraction": 0.01,
            "robustness_ratio": 2.0,
            "saturation_max": 0.05,
            "similar_tracking_ratio": 2.0,
        },
        "closed_loop": {
            "Ts_grid": 121,
            "Ts_range": [1e-08, 0.01],
            "approx_beta0_range": [0.001, 100000.0],
            "approx_points": 49,
            "map_b_points": 49,
            "map_b_range": [0.001, 100000.0],
            "map_omega0_range": [1000.0, 1000000.0],
            "map_p_range": [1.0, 10000.0],
            "map_points": 31,
            "rootlocus_points": 80,
            "rootlocus_range": [0.001, 10000.0],
            "window_hold": [0.0, 40.0, 60.0, 70.0, 80.0],
            "window_grid": 481,
        },
        "eso": {"n_omega": 400, "omega_range": [0.001, 1000.0]},
        "frequency": {
            "margin_points": 3000,
            "margins": True,
            "marks_hz": [4.0, 8.0],
            "mu_points": 200,
            "n_omega": 300,
            "noise_hz": [100.0, 1000.0, 10000.0],
            "omega_range": [0.1, 10000000.0],
        },
        "plant": {"range_points": 9},
        "wing": {"grid_alpha": 37, "grid_beta": 33, "sets": ["gouvea2023-sim1", "gouvea2023-sim2"]},
        "simulation": {
            "controllers": ["mp-adrc", "pd-1e-4", "pd-1e-3", "pd-1e-2", "ladrc", "mp-adrc-workbench"],
            "duration": None,
            "plot_points": 300,
        },
        "study": {
            "c0": 1.0,
            "description": "Plant, ESO, Theorem 1, the exact loop and Simulations 1-2 of the paper, with "
            "the workbench's verdict on each claim.",
            "kappa": 10.0,
            "scenarios": ["sim1.toml", "sim2.toml"],
            "title": "MIMO MP-ADRC for an ornithopter wing: the paper's claims, checked",
        },
        "theorem": {
            "box_hold": [0.0, 80.0, -80.0],
            "box_percent": 10.0,
            "box_random": 16,
            "envelope_grid": [9, 9, 9],
            "trajectory_points": 41,
            "tunings": ["mp-adrc", "mp-adrc-workbench"],
        },
        "tuning": {
            "design_scenario": "sim1",
            "gain_margin": 2.0,
            "noise_limit": 100000.0,
            "points_hold": [0.0, 30.0, -30.0],
            "propose": True,
        },
        "validation": {
            "Ts": None,
            "amplitude": 0.001,
            "enabled": True,
            "frequencies_hz": [2.0, 5.0, 11.0, 23.0, 47.0, 97.0],
            "hold": [0.0],
            "k": None,
            "min_window_s": 0.2,
            "omega0": None,
            "p": None,
            "plant": "study",
            "settle_s": 0.3,
            "step_fit_window": [0.1, 0.3],
            "step": None,
            "step_tolerance": 0.1,
            "tolerance": 0.05,
            "cases": ["sim1", "sim2"],
        },
    },
    "quick": {
        "campaign": {"duration": 0.02, "file": "paper-campaign.toml", "runs": 2, "workers": 2},
        "claims": {
            "error_gains": [1000.0, 10000.0, 100000.0, 1000000.0],
            "eso_bandwidth_per_gain": 30.0,
            "robustness_fraction": 0.01,
            "robustness_ratio": 2.0,
            "saturation_max": 0.05,
            "similar_tracking_ratio": 2.0,
        },
        "closed_loop": {
            "Ts_grid": 25,
            "Ts_range": [1e-08, 0.01],
            "approx_beta0_range": [0.001, 100000.0],
            "approx_points": 13,
            "map_b_points": 13,
            "map_b_range": [0.001, 100000.0],
            "map_omega0_range": [1000.0, 1000000.0],
            "map_p_range": [1.0, 10000.0],
            "map_points": 7,
            "rootlocus_points": 30,
            "rootlocus_range": [0.001, 10000.0],
            "window_hold": [0.0, 60.0, 80.0],
            "window_grid": 121,
        },
        "eso": {"n_omega": 100, "omega_range": [0.001, 1000.0]},
        "frequency": {
            "margin_points": 300,
            "margins": True,
            "marks_hz": [4.0, 8.0],
            "mu_points": 20,
            "n_omega": 80,
            "noise_hz": [100.0, 1000.0, 10000.0],
            "omega_range": [0.1, 10000000.0],
        },
        "plant": {"range_points": 9},
        "wing": {"grid_alpha": 9, "grid_beta": 9, "sets": ["gouvea2023-sim1", "gouvea2023-sim2"]},
        "simulation": {"controllers": ["mp-adrc", "pd-1e-4", "pd-1e-3"], "duration": 0.04, "plot_points": 200},
        "study": {
            "c0": 1.0,
            "description": "Plant, ESO, Theorem 1, the exact loop and Simulations 1-2 of the paper, with "
            "the workbench's verdict on each claim.",
            "kappa": 10.0,
            "scenarios": ["sim1.toml", "sim2.toml"],
            "title": "MIMO MP-ADRC for an ornithopter wing: the paper's claims, checked",
        },
        "theorem": {
            "box_hold": [0.0, 80.0, -80.0],
            "box_percent": 10.0,
            "box_random": 0,
            "envelope_grid": [3, 3, 3],
            "trajectory_points": 9,
            "tunings": ["mp-adrc", "mp-adrc-workbench"],
        },
        "tuning": {
            "design_scenario": "sim1",
            "gain_margin": 2.0,
            "noise_limit": 100000.0,
            "points_hold": [0.0],
            "propose": True,
        },
        "validation": {
            "Ts": None,
            "amplitude": 0.001,
            "enabled": True,
            "frequencies_hz": [5.0, 23.0, 97.0],
            "hold": [0.0],
            "k": None,
            "min_window_s": 0.1,
            "omega0": None,
            "p": None,
            "plant": "study",
            "settle_s": 0.15,
            "step_fit_window": [0.08, 0.16],
            "step": None,
            "step_tolerance": 0.1,
            "tolerance": 0.05,
            "cases": ["sim1"],
        },
    },
}


def test_paper_study_configuration_is_unchanged() -> None:
    st = load_report_study("paper")
    for mode, quick in (("full", False), ("quick", True)):
        got = json.loads(json.dumps(st.config(quick).as_dict()))
        for section, keys in PAPER_CONFIG[mode].items():
            for key, value in keys.items():
                assert got[section][key] == value, (mode, section, key, got[section][key], value)


#: The two-link arm study's derived keys before they were derived; only ``box_hold`` (the wing's +-80 deg
#: parameter-box hold points, which the arm, without a Table 1 box, never used) moves, to the arm's own range.
ARM_DERIVED = {
    "eso": {"omega_range": [1e-3, 1e3]},
    "closed_loop": {
        "window_hold": [0.0, 45.0, 90.0, 135.0],
        "Ts_range": [1e-07, 0.1],
        "map_p_range": [1.0, 1e4],
        "approx_beta0_range": [0.01, 1e5],
        "map_b_range": [0.01, 1e5],
        "map_omega0_range": [100.0, 1e5],
        "rootlocus_range": [0.01, 1e5],
    },
    "tuning": {"points_hold": [0.0, 45.0, -45.0]},
    "frequency": {"omega_range": [0.01, 1e5], "marks_hz": [0.5, 1.0], "noise_hz": [10.0, 100.0, 1000.0]},
    "simulation": {"controllers": ["mp-adrc", "pd", "ladrc"]},
    "validation": {
        "hold": [45.0],
        "k": 479.0,
        "p": 160.0,
        "omega0": 3000.0,
        "Ts": 1e-05,
        "step": [0.001, -0.001],
        "frequencies_hz": [1.0, 3.0, 7.0, 13.0, 29.0, 53.0],
        "settle_s": 0.15,
        "min_window_s": 0.2,
        "step_fit_window": [0.08, 0.2],
    },
}


def test_arm_study_moves_only_the_wing_box() -> None:
    cfg = load_report_study("two-link-arm").config(False)
    assert {(s, k) for s, keys in ARM_DERIVED.items() for k in keys} | {("theorem", "box_hold")} == set(DERIVED)
    for section, keys in ARM_DERIVED.items():
        for key, value in keys.items():
            assert json.loads(json.dumps(cfg.as_dict()[section][key])) == value, (section, key)
    assert list(cfg.get("theorem", "box_hold")) == [0.0, 180.0, -180.0]  # q0 and the ends of [-pi, pi]
    assert cfg.get("validation", "plant") == "scenarios"  # the schema's default (a study's own cases: "study")


# --------------------------------------------------------------------------- derived defaults


def test_a_45_deg_working_range_is_accepted_and_bounds_the_hold_points(tmp_path) -> None:
    st = _study(tmp_path, "motor")
    for quick in (False, True):
        cfg = st.config(quick)
        assert list(cfg.get("theorem", "box_hold")) == [0.0, 45.0, -45.0]
        assert list(cfg.get("closed_loop", "window_hold")) == [0.0, 22.5, 45.0, -22.5, -45.0]
        assert list(cfg.get("tuning", "points_hold")) == [0.0, 22.5, -22.5]
    d = tomllib.loads((tmp_path / "motor.toml").read_text())
    d.setdefault("theorem", {})["box_hold"] = [0.0, 80.0]  # the wing's value: outside this plant's range
    with pytest.raises(
        ConfigError,
        match=r"^\[theorem\] box_hold: 80 deg is outside the working range of "
        r"scenario 'motor' on its axis 'shaft': \[-45, 45\] deg",
    ):
        ReportStudy.from_dict(d, source=str(tmp_path / "motor.toml"))


def test_derived_ranges_contain_the_design_and_stop_at_nyquist(tmp_path) -> None:
    """omega0 map, p map and the b ranges around the design (p = 20, omega0 = 400, loop gains k = beta0 B); the
    sampled scan around Ts; the frequency range past the loop's slowest pole and at most pi/Ts."""
    from mpadrc.report.sections.common import hold_model

    for name in ("motor", "rp"):
        st = _study(tmp_path, name)
        scen = st.scenarios[0]
        cfg = st.config(True)
        lo, hi = cfg.get("closed_loop", "map_omega0_range")
        assert lo <= 400.0 / 10 and hi >= 400.0 * 10 and hi / lo <= 1e3  # a decade either side, not 1e3-1e6
        lo, hi = cfg.get("closed_loop", "map_p_range")
        assert lo <= 20.0 <= hi
        sv = np.linalg.svd(hold_model(scen).B, compute_uv=False)
        b = np.asarray(scen.controllers["mp-adrc"]["beta0"], dtype=float)
        for key in ("approx_beta0_range", "map_b_range", "rootlocus_range"):
            lo, hi = cfg.get("closed_loop", key)
            assert lo < b.min() and hi > b.max()
            assert lo * sv.max() <= 20.0 / 2 and hi * sv.min() >= 0.878 * 400.0  # K's real section inside
        lo, hi = cfg.get("closed_loop", "Ts_range")
        assert lo <= scen.Ts / 100 and hi >= 10.0 / 400.0
        w_lo, w_hi = cfg.get("frequency", "omega_range")
        assert w_hi <= math.pi / scen.Ts
        assert cfg.get("eso", "omega_range")[1] * 400.0 <= math.pi / scen.Ts  # the ESO's Bode too
        assert w_lo <= 2 * math.pi * 1.0 / 10 if name == "rp" else w_lo <= 20.0 / 10
        assert all(f <= w_hi / (2 * math.pi) for f in cfg.get("frequency", "noise_hz"))
        assert list(cfg.get("frequency", "marks_hz")) == ([1.0, 2.0] if name == "rp" else [])  # the references'
        assert list(cfg.get("simulation", "controllers")) == ["mp-adrc", "pd"]


def test_hold_points_of_a_prismatic_axis_are_in_its_unit(tmp_path) -> None:
    st = _study(tmp_path, "rp")
    cfg = st.config(False)
    assert list(cfg.get("closed_loop", "window_hold")) == pytest.approx([0.5, 0.65, 0.8, 0.35, 0.2])
    assert list(cfg.get("theorem", "box_hold")) == pytest.approx([0.5, 0.8, 0.2])
    d = tomllib.loads((tmp_path / "rp.toml").read_text())
    d.setdefault("closed_loop", {})["window_hold"] = [0.5, 1.0]
    with pytest.raises(
        ConfigError,
        match=r"window_hold: 1 m is outside the working range of scenario 'rp' on its "
        r"axis 'reach': \[0.2, 0.8\] m",
    ):
        ReportStudy.from_dict(d, source=str(tmp_path / "rp.toml"))


def test_validation_gains_derived_from_the_design(tmp_path) -> None:
    """The validated loop: the design's p, omega0 and loop gain; its run lengths from its slowest pole sigma."""
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear import as_linearization
    from mpadrc.linear.loop import closed_loop
    from mpadrc.report.sections.common import hold_model

    st = _study(tmp_path, "motor")
    v = st.config(True)["validation"]
    assert v["plant"] == "scenarios" and v["p"] == 20.0 and v["omega0"] == 400.0
    assert v["k"] == pytest.approx(0.2 / 2.0e-3)  # beta0 B = 0.2 / J
    assert v["Ts"] <= 0.03 / 400.0 and v["step"] == [1e-3]
    lin = hold_model(st.scenarios[0])
    poles = closed_loop(as_linearization(lin), mp_adrc(20.0, 400.0, 0.2, n=1)).poles
    sigma = -float(np.max(poles.real))
    assert v["settle_s"] == pytest.approx(10.0 / sigma, rel=1e-2)
    assert v["step_fit_window"] == pytest.approx([4.0 / sigma, 12.0 / sigma], rel=1e-2)
    f = v["frequencies_hz"]
    assert len(f) == 6 and f == sorted(f) and f[0] == pytest.approx(sigma / 5 / (2 * math.pi), rel=0.06)
    assert f[-1] <= 1.0 / (20 * v["Ts"]) and not any(math.isclose(a, 2 * b) for a in f for b in f)


# --------------------------------------------------------------------------- the built reports


def _check_text(folder: Path) -> None:
    texts = _texts(folder)
    assert texts
    for where, text in texts:
        assert text.strip(), (where, "empty")
        assert not re.search(r":\s*\.|\(\s*\)", text), (where, text)  # "quad-inertia: ." or "motor ()"
        hit = WING.search(NOT_WING.sub("", text))
        assert hit is None, (where, hit[0] if hit else None, text)
    md = (folder / "report.md").read_text()
    hits = [line for line in md.splitlines() if WING.search(NOT_WING.sub("", line))]
    assert not hits, hits[:3]


def _direction(sentence: str, what: str) -> str:
    """``rises`` / ``falls`` / ``flat`` as a sentence states it for ``what``."""
    m = re.search(
        re.escape(what) + r" (rises with Ts|grows with Ts|falls as Ts grows|hardly changes with Ts)"
        r"[^(]*\(log-log slope (-?[\d.e+-]+)\)",
        sentence,
    )
    assert m, (what, sentence)
    word = m[1]
    return "flat" if word.startswith("hardly") else ("rises" if "with Ts" in word else "falls")


def _slope(x, y) -> float:
    x, y = np.log10(np.asarray(x, dtype=float)), np.log10(np.asarray(y, dtype=float))
    return float(np.polyfit(x, y, 1)[0])


def _expected(slope: float) -> str:
    return "flat" if abs(slope) < 0.1 else ("rises" if slope > 0 else "falls")


def _check_design_space_trends(folder: Path) -> None:
    doc = json.loads((folder / "report.json").read_text())
    sec = next(s for s in doc["sections"] if s["key"] == "design_space")
    rows = _csv(folder, "design_space")
    unit = next(c for c in rows[0] if c.startswith("rms error"))
    ts = sorted({float(r["Ts (s)"]) for r in rows})
    assert len(ts) >= 2
    best = [min(float(r[unit]) for r in rows if float(r["Ts (s)"]) == t) for t in ts]
    decay = [float(r["decay (1/s)"]) for t in ts for r in rows if float(r["Ts (s)"]) == t and r["rank"] == "0"]
    text = sec["paragraphs"][1]
    space = json.loads((folder / "data" / "design_space.json").read_text())["data"]["space"]
    if not any(p["metrics"]["diverged"] for p in space["points"]):  # the table's rows are the figure's candidates
        assert _direction(text, "rms tracking error") == _expected(_slope(ts, best)), (text, ts, best)
    assert _direction(text, "slowest decay rate") == _expected(_slope(ts, decay)), (text, ts, decay)
    cap = sec["figures"][0]["caption"]
    n_ok = sum(1 for p in space["points"] if not p["metrics"]["diverged"])
    assert "validated" not in cap and ("non-diverged" in cap or n_ok == 0)


@pytest.mark.parametrize(
    "y, word",
    [
        ([1e-6, 1e-5, 1e-4], "rises with Ts (log-log slope 1)"),
        ([1e-4, 1e-5, 1e-6], "falls as Ts grows (log-log slope -1)"),
        ([1e-4, 1.05e-4, 1.1e-4], "hardly changes with Ts (log-log slope 0.021)"),
    ],
)
def test_trend_words_follow_the_fitted_slope(y, word) -> None:
    """The design space's words for a trend: the sign of the least-squares log-log slope (here exactly 1, -1 and
    log10(1.1)/2 = 0.0207 over Ts = 1e-6, 1e-5, 1e-4), flat under 0.1."""
    from mpadrc.report.sections.design_space import trend, trend_words

    slope = trend([1e-6, 1e-5, 1e-4], y)
    assert trend_words(slope, "rises with Ts", "falls as Ts grows", "hardly changes with Ts") == word
    assert trend([1e-5, 1e-5], [1.0, 2.0]) is None  # one rate: no trend, no sentence
    assert trend_words(None, "a", "b", "c") == ""


@pytest.mark.slow
def test_motor_report_speaks_of_the_motor(motor) -> None:
    folder, _ = motor
    _check_text(folder)
    _check_design_space_trends(folder)
    eso = json.loads((folder / "report.json").read_text())["sections"][1]
    assert eso["key"] == "eso"
    assert "The reference is constant, so c0 = H(0) = 1 exactly" in eso["paragraphs"][0]
    assert "to within" not in eso["paragraphs"][0]
    head = _csv(folder, "closed_loop_window")[0]
    assert "shaft (deg)" in head
    assert {float(r["shaft (deg)"]) for r in _csv(folder, "closed_loop_window")} <= {0.0, 22.5, 45.0, -22.5, -45.0}
    for f in (folder / "data").glob("noise_to_torque_*.json"):
        omega = json.loads(f.read_text())["data"]["maps"]["mp-adrc"]["omega"]
        assert max(omega) <= math.pi / 2.5e-4 * (1 + 1e-6)


@pytest.mark.slow
def test_rp_report_speaks_of_the_arm_in_its_units(rp) -> None:
    folder, _ = rp
    _check_text(folder)
    _check_design_space_trends(folder)
    eso = json.loads((folder / "report.json").read_text())["sections"][1]["paragraphs"][0]
    gap = 1.0 - (1.0 + (2 * math.pi * 2.0 / 400.0) ** 2) ** -1.5  # Eq. (49) at 2 Hz, omega0 = 400
    assert f"Over the reference band (up to 2 Hz) c0 is 1 to within {gap:.2g}" in eso
    rows = _csv(folder, "closed_loop_window")
    assert "reach (m)" in rows[0]
    assert sorted(float(r["reach (m)"]) for r in rows) == pytest.approx([0.2, 0.35, 0.5, 0.65, 0.8])
    ds = _csv(folder, "design_space")
    assert {"rms error (rad / m)", "control noise (N m / N)"} <= set(ds[0])
    # the frequency and simulation sections name the same mixed units, not the wing's rad and N m alone
    # (a noise gain of mixed units is said to be in the axes' own units, entry by entry)
    assert "peak sigma_max (effort_i/unit_j, the axes' own units)" in _csv(folder, "frequency_noise_to_torque")[0]
    sim = _csv(folder, "sim_metrics")[0]
    # each axis's columns in that axis's unit: the angle's in rad and N m, the reach's in m and N
    assert {"RMS error (m) reach", "control noise (N) reach", "TV (N/s) reach"} <= set(sim), list(sim)
    assert sum(k.startswith("RMS error (rad) ") for k in sim) == 1 and not any("rad / m" in k for k in sim)


@pytest.mark.slow
def test_window_legend_names_the_plants_axis(rp) -> None:
    from matplotlib.figure import Figure

    from mpadrc.plotting.report import draw

    _, res = rp
    fig_data = next(f for s in res.sections for f in s.figures if f.id == "window_rp")
    fig = draw(fig_data.kind, fig_data.data, Figure())
    labels = [t.get_text() for ax in fig.axes for t in (ax.get_legend().get_texts() if ax.get_legend() else [])]
    assert "reach = 0.5 m" in labels and not any("β" in t or "deg" in t for t in labels), labels
