"""Rate proposals checked in the nonlinear loop (mpadrc.design.validate): from rest, a step, the actuator limit.

The criteria are the design rule's (module docstring of mpadrc.design.validate, and their witnesses in
test_validate_criteria.py): no axis may swing beyond SWING_FACTOR = 1.05 times its initial error nor pass its
reference by more than OVERSHOOT_MAX = 5 % of the step, the run must settle within SETTLE_FRACTION = 2 % of the
step, stay at the limit at most half the run and off it at the end, also with the plant's stated noise.
Proposals that fail them are findings: the linear rule fails for the arm at Ts = 10 us, 0.1 ms, 1 ms and 10 ms and
the rigid body at every rate up to 10 ms (the overshoot of 25-54 % that the swing bound alone let pass, measured
below); the validated search of mpadrc.design.propose fixes them (tests below).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import mpadrc
from mpadrc.cli import main
from mpadrc.controllers import mp_adrc
from mpadrc.design.validate import SWING_FACTOR, default_step, validate_nonlinear
from mpadrc.errors import InputError
from mpadrc.linear.proposal import LAMBDA_TS_MAX, plant_points, propose_at_rate, working_points
from mpadrc.linear.sampled import sampled_loop

#: The arm's limits: its bundled scenario (two-link-arm-sim.toml, the Pelican's motors).
ARM_TAU = (150.0, 15.0)
#: The rigid body (Apollo capsule inertia) has no bundled scenario: an assumed 1 kN m per axis, stated here.
RB_TAU = 1000.0


def _check(name, Ts, tau):
    plant = mpadrc.plant(name)
    Q = working_points(plant, 0.25)
    pr = propose_at_rate(plant_points(plant, Q), Ts=Ts)
    hold, step = default_step(Q.min(axis=0), Q.max(axis=0))
    return pr, validate_nonlinear(
        plant, pr.controller(), Ts, q_hold=hold, step=step, tau_max=tau, decay_rate=pr.decay_rate
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    "name, Ts, tau, axis, overshoot",
    [
        ("two-link-arm", 1e-4, ARM_TAU, 0, 0.467),
        ("two-link-arm", 1e-3, ARM_TAU, 1, 0.256),
        ("rigid-body", 1e-2, RB_TAU, 0, 0.535),
    ],
)
def test_linear_designs_within_the_swing_overshoot(name, Ts, tau, axis, overshoot):
    """The linear rule's designs the swing bound alone accepted (max|e| = |e(0)|): they cross the reference by
    a quarter to a half of the step (measured: arm 0.1 ms 46.7 % on the shoulder, saturated 62 % of the run;
    arm 1 ms 25.6 % on the elbow, saturated 1 %; rigid body 10 ms 53.5 % on roll), and are not validated."""
    pr, v = _check(name, Ts, tau)
    assert not v.diverged and v.settled
    assert max(v.swing) <= SWING_FACTOR, v.swing  # what the swing-only rule checked: passed
    assert abs(v.overshoot[axis] - overshoot) < 0.01, v.overshoot
    assert not v.within_overshoot and not v.validated
    assert any(f.startswith(f"overshoot: axis {axis}") for f in v.failures)
    # not vacuous: the run starts a full step away and the actuator limit is reached on some axis
    assert np.allclose(v.initial_error, np.abs(v.step)) and min(v.initial_error) > 0.1
    assert max(v.saturated_fraction) > 0


@pytest.mark.slow
@pytest.mark.parametrize(
    "name, Ts, tau, linear_failure",
    [
        ("two-link-arm", 1e-5, ARM_TAU, "saturation: "),  # authority: k = 6964 rad/s
        ("rigid-body", 1e-3, RB_TAU, "saturation: "),  # authority: 0.03 rad/s^2 per axis
        ("rigid-body", 3e-3, RB_TAU, "saturation: "),
    ],
)
def test_validated_search_fixes_the_linear_rule(name, Ts, tau, linear_failure):
    """The linear rule's design fails from rest with the limit (the finding, reproduced), and the validated search
    (mpadrc.design.propose) returns a design that passes an independent rerun of the check, is certified by the
    sampled loop (|lambda| Ts <= 0.5, stable over the points for gains [1/2, 2]) and slower than the linear rule's
    (the actuator's authority is the cause; the coupled arm at 10 ms has no valid design: the test below)."""
    from mpadrc.design.propose import propose_validated

    pr, v = _check(name, Ts, tau)
    assert not v.validated
    plant = mpadrc.plant(name)
    Q = working_points(plant, 0.25)
    vp = propose_validated(plant, Ts, points=Q, tau_max=tau)
    assert linear_failure in vp.attempts[0].summary and not vp.attempts[0].validated
    assert (vp.linear.p, vp.linear.omega0, vp.linear.k) == (pr.p, pr.omega0, pr.k)  # same linear rule
    assert vp.validated and vp.validation.validated
    got = vp.proposal
    assert got.stable and got.lambda_Ts <= LAMBDA_TS_MAX + 1e-12
    assert got.decay_rate < pr.decay_rate  # authority: a slower design
    assert max(vp.validation.overshoot) <= 0.05 and max(vp.validation.saturated_fraction) <= 0.5
    hold, step = default_step(Q.min(axis=0), Q.max(axis=0))
    again = validate_nonlinear(
        plant,
        got.controller(),
        Ts,
        q_hold=hold,
        step=step,
        tau_max=tau,
        decay_rate=got.decay_rate,
        max_periods=4_000_000,
    )
    assert again.validated and again.max_error == vp.validation.max_error
    for P in plant_points(plant, Q):
        for g in (0.5, 1.0, 2.0):
            assert sampled_loop(P, mp_adrc(got.p, got.omega0, g * got.beta0, n=plant.n), Ts=Ts).spectral_radius < 1


def test_linear_rule_kept_where_it_validates():
    """x'' = 1000 tau at 0.1 ms over q in [-0.2, 0.2] with 5 N m: the linear rule's design (p = 120, omega0 = 4000,
    k = 1029 rad/s) validates (no overshoot, at the limit 2 % of the run), and the search returns it unchanged
    (one run)."""
    from mpadrc.design.propose import propose_validated

    plant = mpadrc.LinearPlant(A1=[[0.0]], A0=[[0.0]], B=[[1000.0]])
    Q = np.array([[-0.2], [0.2]])
    pr = propose_at_rate(plant_points(plant, Q), Ts=1e-4)
    vp = propose_validated(plant, 1e-4, points=Q, tau_max=5.0)
    assert vp.validated and len(vp.attempts) == 1 and vp.proposal is vp.linear
    assert (vp.proposal.p, vp.proposal.omega0, vp.proposal.k) == (pr.p, pr.omega0, pr.k)
    np.testing.assert_array_equal(vp.proposal.beta0, pr.beta0)
    assert vp.validation.failures == () and max(vp.validation.overshoot) <= 0.05


@pytest.mark.slow
def test_arm_at_10_ms_has_no_valid_design():
    """The arm at 10 ms: the linear rule's elbow swings 2.02 times its initial error (coupling); the decoupled
    beta0 at the same (p, omega0, k) stops the swing but crosses the reference by 24.3 %, and no slower candidate
    of the search validates either: the answer says so and proposes nothing."""
    from mpadrc.design.propose import propose_validated

    plant = mpadrc.plant("two-link-arm")
    vp = propose_validated(plant, 1e-2, points=working_points(plant, 0.25), tau_max=ARM_TAU)
    assert not vp.validated and vp.proposal is None
    assert vp.attempts[0].summary.startswith("swing: axis 1 reaches 2.02 times")
    assert (
        vp.attempts[1].structure == "decoupled"
        and "overshoot: axis 1 passes the reference by 24.3%" in vp.attempts[1].summary
    )
    assert "no valid MP-ADRC design at Ts = 0.01 s" in vp.reason


def test_no_valid_design_is_said_honestly(capsys):
    """A limit below the holding torque (the arm held at 0.8 rad needs 8.5 N m at the shoulder): nothing can
    hold it, the answer proposes nothing and says why; the CLI prints it."""
    from mpadrc.design.propose import authority_bandwidth, propose_validated
    from mpadrc.linear.proposal import box_points

    plant = mpadrc.plant("two-link-arm")
    Q = box_points([0.6, -0.2], [1.0, 0.2])
    assert authority_bandwidth(plant, [0.8, 0.0], [0.1, 0.1], (5.0, 1.0)) == 0.0
    vp = propose_validated(plant, 1e-3, points=Q, tau_max=(5.0, 1.0))
    assert not vp.validated and vp.proposal is None and not vp.validation.validated
    assert "no valid MP-ADRC design at Ts = 0.001 s" in vp.reason and "holding torque" in vp.reason
    assert (
        main(
            [
                "tune",
                "--plant",
                "two-link-arm",
                "--Ts",
                "1e-3",
                "--propose",
                "--q-lo",
                "0.6,-0.2",
                "--q-hi",
                "1.0,0.2",
                "--tau-max",
                "5,1",
                "--json",
            ]
        )
        == 0
    )
    d = json.loads(capsys.readouterr().out)["proposal"]
    assert d["validated"] is False and d["p"] is None and "holding torque" in d["reason"]


def test_authority_bandwidth_closed_form():
    """omega_a = sqrt(tau_max / (|M| |step|)) on a decoupled linear plant (M = 1/B), per axis, the smaller one."""
    from mpadrc.design.propose import authority_bandwidth

    plant = mpadrc.LinearPlant(A1=np.zeros((2, 2)), A0=np.zeros((2, 2)), B=np.diag([4.0, 0.5]))
    w = authority_bandwidth(plant, [0.0, 0.0], [0.1, 0.2], [2.0, 3.0])
    assert w == pytest.approx(min(np.sqrt(2.0 * 4.0 / 0.1), np.sqrt(3.0 * 0.5 / 0.2)), rel=1e-12)
    assert authority_bandwidth(plant, [0.0, 0.0], [0.1, 0.2], float("inf")) == float("inf")


def test_swing_metric_is_the_run_itself():
    """Differential: the validation's max error is the engine's, and an unlimited actuator never saturates."""
    from mpadrc.sim.engine import simulate
    from mpadrc.sim.references import ConstantReference

    plant = mpadrc.plant("two-link-arm")
    Q = working_points(plant, 0.25)
    pr = propose_at_rate(plant_points(plant, Q), Ts=1e-3)
    v = validate_nonlinear(
        plant, pr.controller(), 1e-3, q_hold=[0.0, 0.0], step=[0.1, -0.05], tau_max=float("inf"), duration=0.5
    )
    res = simulate(plant, pr.controller(), ConstantReference((0.1, -0.05)), Ts=1e-3, duration=0.5)
    assert np.allclose(v.max_error, np.abs(res.q - res.q_ref).max(axis=0), rtol=1e-12, atol=0)
    assert v.saturated_fraction == (0.0, 0.0)
    assert not v.truncated


def test_a_cut_run_says_so():
    """The period cap: a run shorter than asked is flagged (the settling verdict is then 'not yet')."""
    plant = mpadrc.plant("two-link-arm")
    ctrl = mpadrc.controllers.mp_adrc(12.0, 400.0, [20.0, 1.0], n=2)
    v = validate_nonlinear(
        plant, ctrl, 1e-3, q_hold=[0.0, 0.0], step=0.1, tau_max=float("inf"), duration=1.0, max_periods=100
    )
    assert v.truncated and v.duration == pytest.approx(0.099, abs=1.5e-3)


@pytest.mark.parametrize(
    "kw, word",
    [
        (dict(step=[0.1, 0.0]), "step"),
        (dict(step=0.1, q_hold=[0.0]), "q_hold"),
        (dict(step=0.1, decay_rate=None), "duration"),
    ],
)
def test_bad_arguments(kw, word):
    plant = mpadrc.plant("two-link-arm")
    args = dict(q_hold=[0.0, 0.0], tau_max=10.0, decay_rate=1.0) | kw
    ctrl = mpadrc.controllers.mp_adrc(10.0, 100.0, [1.0, 1.0], n=2)
    with pytest.raises(InputError, match=word):
        validate_nonlinear(plant, ctrl, 1e-3, **args)


def test_cli_reports_the_nonlinear_check(capsys, tmp_path):
    assert (
        main(["tune", "--plant", "two-link-arm", "--Ts", "1e-3", "--propose", "--range-fraction", "0.25", "--json"])
        == 0
    )
    d = json.loads(capsys.readouterr().out)["proposal"]
    nl = d["nonlinear"]
    assert nl["validated"] is True and nl["tau_max"] == list(ARM_TAU) and nl["failures"] == []
    assert "two-link-arm-sim.toml" in nl["tau_max_source"]
    # the noise level is the scenario's too (1e-5 rad), and the noisy run is judged
    assert nl["noise_std"] == [1e-5, 1e-5] and "two-link-arm-sim.toml" in nl["noise_source"] and nl["noise_ok"]
    # the linear rule's design overshoots the elbow by 25.6 % (coupling): the search's decoupled beta0 does not
    assert d["search"]["attempts"][0]["summary"].startswith("overshoot: axis 1 passes the reference by 25.6%")
    assert d["structure"] == "decoupled" and max(nl["overshoot"]) <= 0.05
    # the rigid body's limit comes from its bundled scenario (rigid-body-sim.toml, 1 kN m assumed)
    assert (
        main(["tune", "--plant", "rigid-body", "--Ts", "1e-3", "--propose", "--range-fraction", "0.25", "--json"]) == 0
    )
    nl = json.loads(capsys.readouterr().out)["proposal"]["nonlinear"]
    assert nl["tau_max"] == [1000.0] * 3 and "rigid-body-sim.toml" in nl["tau_max_source"]
    # a plant of one's own with no scenario and no --tau-max: the check is not run, and the output says why
    (tmp_path / "mine.py").write_text(
        "import mpadrc\n\ndef make():\n    return mpadrc.LinearPlant(A1=[[1.0]], A0=[[4.0]], B=[[1000.0]])\n"
    )
    assert main(["tune", "--plant", f"{tmp_path / 'mine.py'}:make", "--Ts", "1e-3", "--propose"]) == 0
    assert "nonlinear check: not run: no actuator limit" in capsys.readouterr().out
    assert main(["tune", "--B", "[[1000]]", "--Ts", "1e-3", "--propose"]) == 0
    assert "not run: --B gives no nonlinear plant" in capsys.readouterr().out
    assert main(["tune", "--B", "[[1000]]", "--Ts", "1e-3", "--propose", "--tau-max", "5"]) == 2
    assert "--tau-max needs --plant" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_reports_the_search(capsys):
    """Rigid body at 1 ms: the CLI says the linear rule's design failed and prints the validated one."""
    assert (
        main(
            [
                "tune",
                "--plant",
                "rigid-body",
                "--Ts",
                "1e-3",
                "--propose",
                "--range-fraction",
                "0.25",
                "--tau-max",
                "1000",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "the linear rule's fastest design fails from rest with the actuator limit (overshoot" in out
    assert "nonlinear check (validated)" in out
