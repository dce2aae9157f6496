"""The new user's plants through the command line, as a user would run it (issue 23, "Tests").

Three plants written in a file of the user's own (``_newuser.PLANTS_PY``: n = 1 in metres, n = 3 in radians, n = 4
mixed, from sympy and from functions, viscous and quadratic drag) taken through ``mpadrc theorem``, ``mpadrc tune
--propose``, ``mpadrc simulate`` and a campaign (``mpadrc sweep``) that varies one of the plant's parameters.  Each
command's numbers are checked against the API on the same plant (a differential test of the command against the
library), its text for the wing's words, and every unit it prints against the plant's axes.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json

import numpy as np
import pytest
from _newuser import CASES, load_plant, unit_slips, wing_words, write_user_folder

from mpadrc.cli import main

IDS = list(CASES)


@pytest.fixture(scope="module")
def user(tmp_path_factory):
    """The user's folder: ``plants.py`` and one scenario file per plant."""
    return write_user_folder(tmp_path_factory.mktemp("newuser"))


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def _clean(text: str, case) -> None:
    """No wing word, and no unit the plant's axes do not have."""
    assert wing_words(text) == [], (case.name, wing_words(text), text)
    assert unit_slips(text, case.units) == [], (case.name, unit_slips(text, case.units))
    if set(case.units) == {"m", "rad"}:  # mixed: each entry in its unit, never a joined "m / rad" after a vector
        assert "m / rad" not in text and "rad / m" not in text, text


# --------------------------------------------------------------------------- theorem


def test_theorem_without_q_holds_the_plant_at_its_working_ranges_centre(user, capsys) -> None:
    """The rail's range is [0, 0.4] m: without ``--q`` the hold point is its centre, 0.2 m (zeros would be its
    edge), said so; a point outside the range is analysed and said to be outside."""
    argv = ["theorem", "--plant", f"{user / 'plants.py'}:slide", "--p", "10", "--omega0", "200", "--beta0", "5"]
    rc, js, err = _run(capsys, *argv, "--json")
    assert rc == 0, err
    src = json.loads(js)["source"]
    assert src["q"] == pytest.approx([0.2]) and src["q_source"] == "the centre of the plant's working range"
    assert src["q_in_working_range"] is True
    rc, out, err = _run(capsys, *argv, "--q", "0.9")
    assert rc == 0, err
    assert "q = [0.9]   (outside the plant's working range)" in out


@pytest.mark.parametrize("name", IDS)
def test_theorem_at_the_start_agrees_with_the_library(user, capsys, name) -> None:
    """``mpadrc theorem --plant plants.py:FACTORY --q q0 --Ts``: exit 0, the exact and sampled verdicts and the
    rightmost pole those of :func:`mpadrc.linear.closed_loop` / :func:`sampled_loop` on the plant linearized at
    q0 (the same numbers to round-off), the text free of the wing and in the plant's units."""
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear import closed_loop
    from mpadrc.linear.sampled import sampled_loop

    case = CASES[name]
    argv = ["theorem", "--plant", f"{user / 'plants.py'}:{case.factory}", "--q", ",".join(map(str, case.q0))]
    argv += ["--p", str(case.p), "--omega0", str(case.omega0), "--beta0", json.dumps(list(case.beta0))]
    argv += ["--Ts", str(case.Ts)]
    rc, out, err = _run(capsys, *argv)
    assert rc == 0, err
    assert f"n = {case.n}," in out and "wing" not in out.lower()
    assert wing_words(out) == [], wing_words(out)
    rc, js, err = _run(capsys, *argv, "--json")
    assert rc == 0, err
    d = json.loads(js)
    plant = load_plant(user, case.factory)
    lin = plant.linearize(np.array(case.q0))
    ctrl = mp_adrc(case.p, case.omega0, list(case.beta0), n=case.n)
    poles = closed_loop(lin, ctrl).poles
    assert d["n"] == case.n
    assert d["exact"]["max_real_part"] == pytest.approx(float(np.max(poles.real)), rel=1e-8, abs=1e-9)
    rho = sampled_loop(lin, ctrl, Ts=case.Ts).spectral_radius
    assert d["sampled"]["spectral_radius"] == pytest.approx(rho, rel=1e-10)
    assert d["exact"]["stable"] is True and d["sampled"]["stable"] is True  # the designs of _newuser are stable
    assert d["exact"]["stable_estimate"] == bool(np.max(poles.real) < 0)


@pytest.mark.parametrize("name", IDS)
def test_model_names_the_plant_in_its_units(user, capsys, name) -> None:
    """``mpadrc model --plant plants.py:FACTORY --q q0``: the plant's own name (no parameter set: no "None"), its
    axes, M and N as the plant's functions give them, and SI units of the axes' kind (kg and N on lengths)."""
    case = CASES[name]
    argv = ["model", "--plant", f"{user / 'plants.py'}:{case.factory}", "--q", ",".join(map(str, case.q0))]
    rc, out, err = _run(capsys, *argv)
    assert rc == 0, err
    plant = load_plant(user, case.factory)
    assert out.splitlines()[0] == f"{plant.name} model" and "None" not in out
    # each axis with its own unit ("surge (m), ..., yaw (rad)": never "m/rad", which reads as metres per radian)
    assert out.splitlines()[1] == "axes " + ", ".join(f"{a} ({u})" for a, u in zip(case.axes, case.units, strict=True))
    assert wing_words(out) == [] and unit_slips(out, case.units) == [], out
    if set(case.units) == {"m"}:
        assert "M (kg) =" in out and "N (N) =" in out and "B = dq''/dtau (1/kg) =" in out
    rc, js, err = _run(capsys, *argv, "--json")
    assert rc == 0, err
    d = json.loads(js)
    np.testing.assert_allclose(d["M"], plant.inertia(np.array(case.q0)), rtol=1e-15)
    np.testing.assert_allclose(d["N"], plant.gravity(np.array(case.q0)), rtol=1e-15)
    assert d["axis_units"] == list(case.units)


# --------------------------------------------------------------------------- tune --propose


@pytest.fixture(scope="module")
def proposals(user):
    """``mpadrc tune --plant plants.py:FACTORY --propose --Ts --tau-max --noise-std`` per plant: (text, JSON), run
    in the user's folder (``plants.py`` relative to it) by the CLI's ``main``."""
    out = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(user)
        for case in CASES.values():
            argv = ["tune", "--plant", case.plant_arg, "--propose", "--Ts", str(case.Ts), "--no-progress"]
            argv += ["--tau-max", ",".join(map(str, case.tau_max)), "--noise-std", "1e-5"]
            runs = []
            for extra in ([], ["--json"]):
                buf, err = io.StringIO(), io.StringIO()
                with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
                    rc = main([*argv, *extra])
                assert rc == 0, err.getvalue()
                runs.append(buf.getvalue())
            out[case.name] = (runs[0], json.loads(runs[1]))
    return out


@pytest.mark.parametrize("name", IDS)
def test_tune_proposal_is_validated_by_its_own_criteria(proposals, name) -> None:
    """The proposal says "validated" only with every criterion of its nonlinear check inside its bound
    (swing, overshoot, settling, saturation share, saturation at the end with the sensor noise given)."""
    case = CASES[name]
    _, d = proposals[name]
    pr = d["proposal"]
    assert d["source"]["axis_names"] == list(case.axes) and d["source"]["axis_units"] == list(case.units)
    assert pr["validated"] is True, pr.get("reason")
    nl = pr["nonlinear"]
    assert nl["validated"] is True and nl["failures"] == [] and not nl["diverged"]
    assert max(nl["swing"]) <= nl["swing_factor"]
    assert max(nl["overshoot"]) <= nl["overshoot_max"]
    e0 = np.abs(np.asarray(nl["initial_error"]))
    assert np.all(np.asarray(nl["final_error"]) <= nl["settle_fraction"] * e0)
    assert max(nl["saturated_fraction"]) <= nl["saturation_max"]
    assert max(nl["noise_tail_saturated_fraction"]) <= nl["saturation_tail_max"]
    assert nl["noise_std"] == [1e-5] * case.n and not nl["noise_diverged"]
    assert nl["tau_max"] == list(case.tau_max)


@pytest.mark.parametrize("name", IDS)
def test_tune_proposal_is_stable_by_theorem(user, proposals, capsys, name) -> None:
    """The proposed gains, checked independently by ``mpadrc theorem --Ts`` at the check's hold point: the
    sampled loop is proved stable there (tune claimed it at every design point)."""
    case = CASES[name]
    pr = proposals[name][1]["proposal"]
    q = pr["nonlinear"]["q_hold"]
    argv = ["theorem", "--plant", f"{user / 'plants.py'}:{case.factory}", "--q", json.dumps(q)]
    argv += ["--p", repr(pr["p"]), "--omega0", repr(pr["omega0"]), "--beta0", json.dumps(pr["beta0"])]
    rc, out, err = _run(capsys, *argv, "--Ts", repr(case.Ts), "--json")
    assert rc == 0, err
    s = json.loads(out)["sampled"]
    assert s["status"] == "holds" and s["spectral_radius"] < 1.0


@pytest.mark.parametrize("name", IDS)
def test_tune_text_speaks_in_the_plants_units(proposals, name) -> None:
    case = CASES[name]
    text, d = proposals[name]
    _clean(text, case)
    eff = {"m": "N", "rad": "N m"}
    check = next(line for line in text.splitlines() if "nonlinear check" in line)
    noise = next(line for line in text.splitlines() if line.strip().startswith("noise:"))
    limits = ", ".join(f"{t:g}" for t in case.tau_max)
    if len(set(case.units)) == 1:  # one unit: after each vector, and the noise gain in effort per unit
        u, e = case.units[0], eff[case.units[0]]
        assert f"] {u}, step" in check and f"tau_max [{limits}] {e}" in check, check
        assert f"{e} rms per {u} rms" in noise, noise
    else:  # mixed: each entry with its own unit, and the noise gain said to be in the axes' own units
        each = ", ".join(f"{t:g} {eff[u]}" for t, u in zip(case.tau_max, case.units, strict=True))
        assert f"tau_max [{each}]" in check and " m, " in check and " rad]" in check, check
        assert "the axes' own units" in noise and "rad / m" not in noise, noise


# --------------------------------------------------------------------------- simulate


@pytest.mark.parametrize("name", IDS)
@pytest.mark.parametrize("controller", ["mp-adrc", "ladrc", "pd"])
def test_simulate_scenario_equals_the_library(user, capsys, name, controller) -> None:
    """``mpadrc simulate --scenario NAME-sim.toml --controller C --json`` gives the metrics of
    ``load_scenario(...).run(C)`` (the same deterministic run: no noise), the loop brings the plant from q0 toward
    the reference (RMS error below |q0|), and the text names the plant's axes in their units."""
    from mpadrc.sim.scenario import load_scenario

    case = CASES[name]
    path = user / f"{name}-sim.toml"
    rc, out, err = _run(capsys, "simulate", "--scenario", str(path), "--controller", controller, "--json")
    assert rc == 0, err
    d = json.loads(out)
    res = load_scenario(path).run(controller)
    assert d["axis_names"] == list(case.axes) and not d["diverged"]
    np.testing.assert_allclose(d["rms_error"], res.metrics.rms_error, rtol=1e-12)
    np.testing.assert_allclose(d["max_abs_torque"], res.metrics.max_abs_torque, rtol=1e-12)
    assert np.all(np.asarray(d["rms_error"]) < np.abs(case.q0) + 1e-12)
    assert np.all(np.asarray(d["max_abs_torque"]) <= np.asarray(case.tau_max) * (1 + 1e-12))
    rc, text, err = _run(capsys, "simulate", "--scenario", str(path), "--controller", controller)
    assert rc == 0, err
    assert wing_words(text) == [] and unit_slips(text, case.units) == [], text
    line = next(line for line in text.splitlines() if "rms_error" in line)
    if len(set(case.units)) == 1:
        assert line.rstrip().endswith(f"] {case.units[0]}"), line
    else:  # mixed axes: each value with its own unit
        assert [w.rstrip(",]") for w in line.split()[2::2]] == list(case.units), line


def test_simulate_refuses_an_inertia_that_is_not_positive_definite(user, capsys) -> None:
    """A user's sign slip (M = -1): exit 2 with one line naming q0, before any output is written."""
    out = user / "bad.npz"
    argv = ["simulate", "--plant", f"{user / 'plants.py'}:bad_inertia", "--controller", "mp-adrc", "--p", "10"]
    argv += ["--omega0", "100", "--beta0", "1", "--Ts", "1e-3", "--duration", "0.1", "--tau-max", "1"]
    rc, _, err = _run(capsys, *argv, "--out", str(out))
    assert rc == 2 and err.count("\n") == 1, err
    assert "q0" in err and "not positive definite" in err and "Traceback" not in err
    assert not out.exists()


# --------------------------------------------------------------------------- sweep

CAMPAIGN = """
[campaign]
name = "{name}-campaign"
description = "The {name} plant: {what}"
scenario = "{name}-sim.toml"
controllers = ["mp-adrc", "pd"]
runs = 2
seed = 11
duration = 0.3
transient_s = 0.1

[parameters]
{parameters}
"""


def _campaign(user, case, parameters: str) -> str:
    path = user / f"{case.name}-campaign.toml"
    path.write_text(CAMPAIGN.format(name=case.name, what="a campaign", parameters=parameters))
    return str(path)


@pytest.mark.parametrize("name", [n for n in IDS if CASES[n].symbolic])
def test_sweep_varies_a_parameter_of_a_symbolic_plant(user, capsys, name) -> None:
    """``mpadrc sweep`` over a +-10 % box of one parameter of a ``from_symbolic`` plant: each sample's value in its
    ``param.NAME`` column, inside the box and not all equal, the per-axis columns named after the plant's axes, and
    the verdicts of the runs the exact loops of that sample's plant."""
    case = CASES[name]
    plant = load_plant(user, case.factory)
    nominal = plant.parameter_values()[case.vary]
    study = _campaign(user, case, f'distribution = "box"\npercent = 10.0\nvary = ["{case.vary}"]')
    out = user / f"sweep-{name}"
    argv = ["sweep", "--study", study, "--workers", "1", "--out", str(out), "--no-plots", "--no-progress", "--json"]
    rc, js, err = _run(capsys, *argv)
    assert rc == 0, err
    assert wing_words(err) == [], err
    with (out / "results.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * 2
    values = [float(r[f"param.{case.vary}"]) for r in rows]
    assert all(0.9 * nominal <= v <= 1.1 * nominal for v in values) and len(set(values)) == 2
    for axis in case.axes:
        assert all(np.isfinite(float(r[f"rms_error.{axis}"])) for r in rows)
    assert all(r["diverged"] in ("False", "false", "0") for r in rows)
    # the run's linear verdict is the exact loop of its own sample of the plant
    from mpadrc.linear import closed_loop
    from mpadrc.sim.scenario import load_scenario

    scen = load_scenario(user / f"{name}-sim.toml")
    row = next(r for r in rows if r["controller"] == "mp-adrc")
    sample = plant.with_params(**{case.vary: float(row[f"param.{case.vary}"])})
    poles = closed_loop(sample.linearize(np.array(case.q0)), scen.controller("mp-adrc")).poles
    assert float(row["linear_max_real_part"]) == pytest.approx(float(np.max(poles.real)), rel=1e-8)
    summary = json.loads(js)
    groups = summary["groups"]
    groups = list(groups.values()) if isinstance(groups, dict) else groups
    assert {g["controller"] for g in groups} == {"mp-adrc", "pd"} and sum(g["n"] for g in groups) == 4
    assert all(g["n_diverged"] == 0 for g in groups)
    assert summary["metrics_window"]["start_s"] == pytest.approx(0.1)  # the study's transient_s


def test_sweep_of_a_functions_plant_refuses_to_vary_in_one_line(user, capsys) -> None:
    """A ``from_functions`` plant carries no parameters: varying one exits 2 with one line that says so, and the
    nominal campaign of the same plant runs, its columns named after the vehicle's axes."""
    case = CASES["rov"]
    out = user / "sweep-rov"
    base = ["--workers", "1", "--out", str(out), "--no-plots", "--no-progress"]
    study = _campaign(user, case, 'distribution = "box"\npercent = 10.0\nvary = ["MU"]')
    rc, _, err = _run(capsys, "sweep", "--study", study, *base)
    assert rc == 2 and err.count("\n") == 1, err
    assert "no numeric parameters" in err and 'distribution = "nominal"' in err and "Traceback" not in err
    assert not (out / "results.csv").exists()
    study = _campaign(user, case, 'distribution = "nominal"')
    rc, _, err = _run(capsys, "sweep", "--study", study, *base)
    assert rc == 0, err
    with (out / "results.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 4 and {f"rms_error.{a}" for a in case.axes} <= set(rows[0])


def test_a_three_axis_scenario_without_reference_does_not_flap(user) -> None:
    """Leaving ``[reference]`` out gives the same kind of reference for every n: one constant in time."""
    from mpadrc.sim.scenario import load_scenario

    text = CASES["arm3"].scenario_text().replace('[reference]\nkind = "constant"\n', "")
    assert "[reference]" not in text
    path = user / "arm3-noref-sim.toml"
    path.write_text(text)
    ref = load_scenario(path).reference.evaluate(np.array([0.0, 0.05, 0.1]))
    assert np.all(ref.r == ref.r[0]) and np.all(ref.r_dot == 0.0)


def test_a_scenarios_plant_replaced_by_a_bad_inertia_is_named_as_the_plant(user, capsys) -> None:
    """``--scenario FILE --plant FACTORY`` with M = -1: the plant is named, at the scenario's q0, never a
    controller entry (whose build merely read the plant first)."""
    argv = ["simulate", "--scenario", str(user / "slide-sim.toml"), "--plant", f"{user / 'plants.py'}:bad_inertia"]
    rc, _, err = _run(capsys, *argv, "--duration", "0.01", "--no-progress")
    assert rc == 2 and err.count("\n") == 1, err
    assert err.startswith("mpadrc simulate: error: [plant] at [scenario] q0 = ") and "not positive definite" in err
    assert "[controllers." not in err
