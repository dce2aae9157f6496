"""Design at the rate you have: propose_at_rate, its noise gain, and ``mpadrc tune --propose`` without p, omega0."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from mpadrc.cli import main
from mpadrc.controllers import Actuator, SampledESOWarning, mp_adrc
from mpadrc.linear.loop import as_linearization
from mpadrc.linear.proposal import (
    LAMBDA_TS_MAX,
    box_points,
    propose_at_rate,
    sampled_noise_gain,
)
from mpadrc.linear.sampled import _discrete_matrix, sampled_loop, sampled_pieces
from mpadrc_gouvea2023.plant import WingModel

B_WING0 = np.diag([1352.1, 1406.6, 34913.6])  # the wing's B at q = 0 (a linear plant of Eq. (21))


@pytest.mark.parametrize("Ts, unstable_mode", [(1e-5, True), (1e-4, True), (1e-3, True), (1e-3, False), (1e-2, False)])
def test_proposal_is_valid_at_its_rate(Ts, unstable_mode):
    """The rule on |lambda| Ts, and stability for gains 1/gm, 1, gm rechecked by sampled_loop (not the affine scan).

    ``unstable_mode``: the wing's hold point A0 at q = 0 (an unstable 16 rad/s gravity mode), else a double
    integrator."""
    P = as_linearization(B_WING0, A0=np.diag([-257.0, 257.0, 0.0]) if unstable_mode else None)
    pr = propose_at_rate(P, Ts=Ts)
    assert pr.stable and pr.omega0 * pr.Ts <= LAMBDA_TS_MAX
    ctrl = pr.controller()
    lam = np.max(np.abs(np.linalg.eigvals(ctrl.A))) * Ts
    assert lam <= LAMBDA_TS_MAX + 1e-12 and lam == pytest.approx(pr.lambda_Ts)
    for g in (1 / pr.gain_margin, 1.0, pr.gain_margin):
        rho = sampled_loop(P, mp_adrc(pr.p, pr.omega0, g * pr.beta0), Ts=Ts).spectral_radius
        assert rho < 1.0
        if g == 1.0:
            assert rho == pytest.approx(pr.radius_nominal, rel=1e-9)
    assert pr.decay_rate == pytest.approx(-np.log(pr.radius_nominal) / Ts)


def test_no_proposal_when_the_rate_cannot_stabilize():
    """At Ts = 10 ms, omega0 <= 50 rad/s cannot hold the 16 rad/s unstable mode with gain margin 2: a clear error."""
    P = as_linearization(B_WING0, A0=np.diag([-257.0, 257.0, 0.0]))
    with pytest.raises(ValueError, match="no MP-ADRC proposal at Ts = 0.01 s: none of .* is stable"):
        propose_at_rate(P, Ts=1e-2)


def test_proposal_decay_scales_with_rate():
    """Sampling ten times faster buys (about) ten times the decay rate on a double integrator (time scaling)."""
    P = as_linearization(B_WING0)
    a, b = propose_at_rate(P, Ts=1e-3), propose_at_rate(P, Ts=1e-4)
    assert b.decay_rate / a.decay_rate == pytest.approx(10.0, rel=1e-6)


def test_noise_gain_matches_frequency_integral():
    """Lyapunov H2 against (1/2pi) int |H(e^jt)|^2 dt on a dense grid (a differential test)."""
    P = as_linearization([[1000.0]])
    Ts = 1e-3
    ctrl = propose_at_rate(P, Ts=Ts).controller()
    M = _discrete_matrix(P, ctrl, Ts)
    assert np.max(np.abs(np.linalg.eigvals(M))) < 0.995
    Phi, Gam, Cp, d = sampled_pieces(P, ctrl, Ts)
    Y, UA = ctrl.input_slice("y"), ctrl.input_slice("u_applied")
    Du = ctrl.D[:1, Y]
    N = np.vstack([Gam @ Du, d.Bd[:, Y] + d.Bd[:, UA] @ Du])
    H = np.hstack([Du @ Cp, ctrl.C[:1]])
    th = np.linspace(0, 2 * np.pi, 40001)[:-1]
    I = np.eye(M.shape[0])
    vals = np.array([abs((H @ np.linalg.solve(np.exp(1j * t) * I - M, N) + Du)[0, 0]) ** 2 for t in th])
    assert sampled_noise_gain(P, ctrl, Ts=Ts) == pytest.approx(np.sqrt(vals.mean()), rel=1e-6)


def test_noise_limit_binds():
    P = as_linearization(B_WING0)
    free = propose_at_rate(P, Ts=1e-4)
    lim = propose_at_rate(P, Ts=1e-4, noise_limit=0.5 * free.noise_gain)
    assert lim.noise_gain <= 0.5 * free.noise_gain
    with pytest.raises(ValueError, match="noise limit"):
        propose_at_rate(P, Ts=1e-4, noise_limit=1e-9)


def test_bad_arguments():
    P = as_linearization(B_WING0)
    with pytest.raises(ValueError, match="lambda_Ts_max must be <= 0.5"):
        propose_at_rate(P, Ts=1e-3, lambda_Ts_max=0.8)
    with pytest.raises(ValueError, match="Ts"):
        propose_at_rate(P, Ts=-1.0)
    with pytest.raises(ValueError, match="hi >= lo"):
        box_points([0, 0], [1, -1])


@pytest.mark.slow
def test_wing_proposal_from_rest_does_not_swing():
    """The wing at Ts = 1e-5 s over the flapping reference's box: from rest, the 30 N m actuator, no axis beyond
    its initial error (gamma starts 0.3 rad away), and the clamp rule on the same gains swings gamma by radians."""
    import mpadrc
    from mpadrc.linear.proposal import plant_points
    from mpadrc.sim.engine import simulate
    from mpadrc_gouvea2023.plant import default_flapping

    wing = mpadrc.plant("wing")
    pr = propose_at_rate(plant_points(wing, box_points([-0.1, -0.5, -0.3], [0.1, 0.5, 0.3])), Ts=1e-5)
    ref = default_flapping()
    e0 = np.abs(ref.evaluate(np.array([0.0])).r[0])
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SampledESOWarning)
        for aw in ("back-calculation", "clamp"):
            res = simulate(
                WingModel.from_set("gouvea2023-sim1"),
                pr.controller(anti_windup=aw),
                ref,
                Ts=1e-5,
                duration=0.3,
                actuator=Actuator(30.0),
            )
            assert not res.metrics.diverged
            out[aw] = np.abs(res.q - res.q_ref).max(axis=0)
    assert out["back-calculation"][2] <= e0[2] * (1 + 1e-9)
    assert np.all(out["back-calculation"][:2] < 0.05)
    assert out["clamp"][2] > 1.0


def test_cli_propose_json_and_text(capsys):
    B = "[[1352.1,0,0],[0,1406.6,0],[0,0,34913.6]]"
    assert main(["tune", "--B", B, "--Ts", "1e-3", "--propose", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    pr = d["proposal"]
    assert {"p", "omega0", "beta0", "sampled"} <= set(pr) and pr["sampled"]["stable"]
    assert pr["omega0"] * 1e-3 <= 0.5
    assert main(["tune", "--B", B, "--Ts", "1e-3", "--propose"]) == 0
    text = capsys.readouterr().out
    assert "beta0 = [" in text and "omega0 = " in text and "STABLE" in text


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--B", "[[1000]]", "--propose"], "--propose needs --Ts"),
        (["--B", "[[1000]]", "--propose", "--Ts", "1e-3", "--p", "3"], "--p and --omega0"),
        (["--B", "[[1000]]", "--propose", "--Ts", "0"], "--Ts must be > 0"),
        (["--B", "[[1000]]", "--propose", "--Ts", "1e-3", "--q-lo=0"], "need --plant"),
        (["--plant", "nope", "--propose", "--Ts", "1e-3"], "nope"),
        (["--B", "[[1000]]"], "--p and --omega0 are required"),
    ],
)
def test_cli_bad_input(capsys, argv, message):
    assert main(["tune", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err


@pytest.mark.parametrize("name, Ts", [("two-link-arm", 1e-3), ("two-link-arm", 1e-2), ("rigid-body", 1e-2)])
def test_builtin_plants_get_proposals(name, Ts):
    """The arm (n = 2) and the rigid body over a quarter of their working range: every point rechecked."""
    import mpadrc
    from mpadrc.linear.proposal import plant_points, working_points

    plant = mpadrc.plant(name)
    pts = plant_points(plant, working_points(plant, 0.25))
    pr = propose_at_rate(pts, Ts=Ts)
    assert pr.beta0.shape == (plant.n,) and pr.omega0 * Ts <= LAMBDA_TS_MAX
    for P in pts:
        assert sampled_loop(P, pr.controller(), Ts=Ts).spectral_radius < 1.0


@pytest.mark.parametrize(("omega0", "p", "k"), [(4000.0, 120.0, 1029.0), (1e4, 300.0, 3000.0), (3000.0, 30.0, 300.0)])
def test_noise_gain_against_a_50_digit_doubling_sum_and_quiet(omega0, p, k):
    """x'' = 1000 tau at 0.1 ms: the exact sampled noise gain against P = sum_k M^k Q M^kT summed in 50 digits by
    doubling (P <- P + A P A^T, A <- A^2; 2^80 terms, rho(M) <= 0.998 here), to 1e-9; and SciPy's LinAlgWarning
    (rcond ~ 1e-17 of the Kronecker system) is not passed on: the residual judges the solution."""
    import mpmath

    import mpadrc

    L = as_linearization(mpadrc.LinearPlant(A1=[[0.0]], A0=[[0.0]], B=[[1000.0]]), q=np.zeros(1))
    ctrl = mp_adrc(p, omega0, k / 1000.0, n=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        g = sampled_noise_gain(L, ctrl, Ts=1e-4)
    Phi, Gam, Cp, d = sampled_pieces(L, ctrl, 1e-4)
    M = _discrete_matrix(L, ctrl, 1e-4)
    Y, UA = ctrl.input_slice("y"), ctrl.input_slice("u_applied")
    Du_y = ctrl.D[:1, Y]
    Nw = np.vstack([Gam @ Du_y, d.Bd[:, Y] + d.Bd[:, UA] @ Du_y])
    H = np.hstack([Du_y @ Cp, ctrl.C[:1]])
    with mpmath.workdps(50):
        A, Pm = mpmath.matrix(M.tolist()), mpmath.matrix((Nw @ Nw.T).tolist())
        for _ in range(80):
            Pm, A = Pm + A * Pm * A.T, A * A
        Hm = mpmath.matrix(H.tolist())
        ref = float(mpmath.sqrt((Hm * Pm * Hm.T)[0, 0] + float((Du_y @ Du_y.T)[0, 0])))
    assert g == pytest.approx(ref, rel=1e-9)


def test_the_doubling_sum_solves_the_stein_equation():
    """Differential: Smith's doubling against SciPy's direct solve on a seeded Schur-stable M (spectral radius
    0.999, the slow mode of a fast-sampled loop), residual at round-off."""
    from mpadrc.linear.proposal import _doubling

    rng = np.random.default_rng(7)
    V = rng.normal(size=(6, 6))
    M = V @ np.diag([0.999, 0.99, 0.9, 0.5, -0.3, 0.1]) @ np.linalg.inv(V)
    Nw = rng.normal(size=(6, 2))
    Q = Nw @ Nw.T
    P = _doubling(M, Q)
    ref = __import__("scipy.linalg", fromlist=["solve_discrete_lyapunov"]).solve_discrete_lyapunov(M, Q)
    assert np.linalg.norm(M @ P @ M.T + Q - P) <= 1e-9 * np.linalg.norm(P)
    np.testing.assert_allclose(P, ref, rtol=1e-7, atol=1e-9 * np.abs(ref).max())


@pytest.mark.parametrize("Ts", [1e-3, 1e-4, 2e-7])
def test_default_grids_stay_inside_the_sampling_rule(Ts):
    """The default candidates satisfy the rule the engine warns about (|lambda| Ts <= 0.5 for ZOH): at Ts = 1 ms
    the omega0 grid was 1e3..300 rad/s, so a 1 ms proposal had omega0 Ts = 1 and warned in its own report."""
    import warnings

    import mpadrc
    from mpadrc.controllers import SampledESOWarning
    from mpadrc.linear.proposal import propose_tuning

    plant = mpadrc.LinearPlant(A1=np.array([[-0.5]]), A0=np.array([[0.0]]), B=np.array([[2.0]]))
    t = propose_tuning(plant, Ts=Ts)
    assert t.omega0 * Ts <= 0.3 + 1e-12 and t.p * Ts <= 0.5
    ctrl = mpadrc.mp_adrc(t.p, t.omega0, t.beta0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SampledESOWarning)
        ctrl.discretize(Ts)
