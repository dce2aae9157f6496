"""Rate proposals checked in the nonlinear loop (mpadrc.design.validate): from rest, a step, the actuator limit.

The bound is the design rule's (module docstring of mpadrc.design.validate): the target error dynamics
e' = -k e is monotone from rest, so no axis may swing beyond SWING_FACTOR = 1.05 times its initial error,
and the run must settle within SETTLE_FRACTION = 2 % of the step.  Proposals that fail it are findings,
kept as strict xfails (a strict xfail fails the suite when the design rule is fixed and they start passing).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import mpadrc
from mpadrc.cli import main
from mpadrc.design.validate import SWING_FACTOR, default_step, validate_nonlinear
from mpadrc.errors import InputError
from mpadrc.linear.proposal import plant_points, propose_at_rate, working_points

#: The arm's limits: its bundled scenario (two-link-arm-sim.toml, the Pelican's motors).
ARM_TAU = (150.0, 15.0)
#: The rigid body (Apollo capsule inertia) has no bundled scenario: an assumed 1 kN m per axis, stated here.
RB_TAU = 1000.0


def _check(name, Ts, tau):
    plant = mpadrc.plant(name)
    Q = working_points(plant, 0.25)
    pr = propose_at_rate(plant_points(plant, Q), Ts=Ts)
    hold, step = default_step(Q.min(axis=0), Q.max(axis=0))
    return pr, validate_nonlinear(plant, pr.controller(), Ts, q_hold=hold, step=step, tau_max=tau,
                                  decay_rate=pr.decay_rate)


@pytest.mark.slow
@pytest.mark.parametrize("name, Ts, tau", [
    ("two-link-arm", 1e-4, ARM_TAU),
    ("two-link-arm", 1e-3, ARM_TAU),
    ("rigid-body", 1e-2, RB_TAU),
])
def test_proposal_starts_up_within_the_bound(name, Ts, tau):
    pr, v = _check(name, Ts, tau)
    assert not v.diverged
    assert max(v.swing) <= SWING_FACTOR, v.swing
    assert v.settled, (v.final_error, v.initial_error)
    assert v.validated
    # not vacuous: the run starts a full step away and the actuator limit is reached on some axis
    assert np.allclose(v.initial_error, np.abs(v.step)) and min(v.initial_error) > 0.1
    assert max(v.saturated_fraction) > 0


@pytest.mark.slow
@pytest.mark.parametrize("name, Ts, tau", [
    pytest.param("two-link-arm", 1e-5, ARM_TAU, marks=pytest.mark.xfail(
        strict=True, reason="finding: k = 6964 rad/s saturates both joints for the whole run, not settled")),
    pytest.param("two-link-arm", 1e-2, ARM_TAU, marks=pytest.mark.xfail(
        strict=True, reason="finding: the elbow swings to 2.0 times its initial error, unsaturated")),
    pytest.param("rigid-body", 1e-3, RB_TAU, marks=pytest.mark.xfail(
        strict=True, reason="finding: saturated slow overshoot oscillation, not settled")),
    pytest.param("rigid-body", 3e-3, RB_TAU, marks=pytest.mark.xfail(
        strict=True, reason="finding: saturated slow overshoot oscillation, not settled")),
])
def test_proposals_that_fail_the_start_up(name, Ts, tau):
    _, v = _check(name, Ts, tau)
    assert v.validated


def test_swing_metric_is_the_run_itself():
    """Differential: the validation's max error is the engine's, and an unlimited actuator never saturates."""
    from mpadrc.sim.engine import simulate
    from mpadrc.sim.references import ConstantReference

    plant = mpadrc.plant("two-link-arm")
    Q = working_points(plant, 0.25)
    pr = propose_at_rate(plant_points(plant, Q), Ts=1e-3)
    v = validate_nonlinear(plant, pr.controller(), 1e-3, q_hold=[0.0, 0.0], step=[0.1, -0.05],
                           tau_max=float("inf"), duration=0.5)
    res = simulate(plant, pr.controller(), ConstantReference((0.1, -0.05)), Ts=1e-3, duration=0.5)
    assert np.allclose(v.max_error, np.abs(res.q - res.q_ref).max(axis=0), rtol=1e-12, atol=0)
    assert v.saturated_fraction == (0.0, 0.0)
    assert not v.truncated


def test_a_cut_run_says_so():
    """The period cap: a run shorter than asked is flagged (the settling verdict is then 'not yet')."""
    plant = mpadrc.plant("two-link-arm")
    ctrl = mpadrc.controllers.mp_adrc(12.0, 400.0, [20.0, 1.0], n=2)
    v = validate_nonlinear(plant, ctrl, 1e-3, q_hold=[0.0, 0.0], step=0.1, tau_max=float("inf"), duration=1.0,
                           max_periods=100)
    assert v.truncated and v.duration == pytest.approx(0.099, abs=1.5e-3)


@pytest.mark.parametrize("kw, word", [
    (dict(step=[0.1, 0.0]), "step"),
    (dict(step=0.1, q_hold=[0.0]), "q_hold"),
    (dict(step=0.1, decay_rate=None), "duration"),
])
def test_bad_arguments(kw, word):
    plant = mpadrc.plant("two-link-arm")
    args = dict(q_hold=[0.0, 0.0], tau_max=10.0, decay_rate=1.0) | kw
    ctrl = mpadrc.controllers.mp_adrc(10.0, 100.0, [1.0, 1.0], n=2)
    with pytest.raises(InputError, match=word):
        validate_nonlinear(plant, ctrl, 1e-3, **args)


def test_cli_reports_the_nonlinear_check(capsys, tmp_path):
    assert main(["tune", "--plant", "two-link-arm", "--Ts", "1e-3", "--propose", "--range-fraction", "0.25",
                 "--json"]) == 0
    nl = json.loads(capsys.readouterr().out)["proposal"]["nonlinear"]
    assert nl["validated"] is True and nl["tau_max"] == list(ARM_TAU)
    assert "two-link-arm-sim.toml" in nl["tau_max_source"]
    # the rigid body's limit comes from its bundled scenario (rigid-body-sim.toml, 1 kN m assumed)
    assert main(["tune", "--plant", "rigid-body", "--Ts", "1e-3", "--propose", "--range-fraction", "0.25",
                 "--json"]) == 0
    nl = json.loads(capsys.readouterr().out)["proposal"]["nonlinear"]
    assert nl["tau_max"] == [1000.0] * 3 and "rigid-body-sim.toml" in nl["tau_max_source"]
    # a plant of one's own with no scenario and no --tau-max: the check is not run, and the output says why
    (tmp_path / "mine.py").write_text("import mpadrc\n\ndef make():\n"
                                      "    return mpadrc.LinearPlant(A1=[[1.0]], A0=[[4.0]], B=[[1000.0]])\n")
    assert main(["tune", "--plant", f"{tmp_path / 'mine.py'}:make", "--Ts", "1e-3", "--propose"]) == 0
    assert "nonlinear check: not run: no actuator limit" in capsys.readouterr().out
    assert main(["tune", "--B", "[[1000]]", "--Ts", "1e-3", "--propose"]) == 0
    assert "not run: --B gives no nonlinear plant" in capsys.readouterr().out
    assert main(["tune", "--B", "[[1000]]", "--Ts", "1e-3", "--propose", "--tau-max", "5"]) == 2
    assert "--tau-max needs --wing or --plant" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_says_not_validated(capsys):
    assert main(["tune", "--plant", "rigid-body", "--Ts", "1e-3", "--propose", "--range-fraction", "0.25",
                 "--tau-max", "1000"]) == 0
    out = capsys.readouterr().out
    assert "nonlinear check (NOT VALIDATED: not settled)" in out
