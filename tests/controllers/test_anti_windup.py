"""The back-calculation anti-windup rule: exact in the linear analysis, and a saturated start-up that behaves."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from mpadrc.controllers import Actuator, SampledESOWarning, mp_adrc
from mpadrc.linear.loop import as_linearization
from mpadrc.linear.sampled import sampled_loop
from mpadrc.sim.engine import simulate
from mpadrc.sim.references import ConstantReference
from mpadrc.sim.scenario import load_scenario

WORKBENCH = (80.0, 3e5, [2.42, 2.32, 0.094])  # paper/sim1.toml, [controllers.mp-adrc-workbench]


@pytest.mark.parametrize("method", ["zoh", "euler"])
def test_fold_is_exact(method):
    """Ad, Bd with the gain folded in equal the clamp form's plus K (u_applied - u), term by term."""
    bc = mp_adrc(20.0, 3e3, [0.5, 0.4, 0.02])
    cl = mp_adrc(20.0, 3e3, [0.5, 0.4, 0.02], anti_windup="clamp")
    np.testing.assert_array_equal(bc.A, cl.A)
    np.testing.assert_array_equal(bc.B, cl.B)
    Ts = 1e-3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SampledESOWarning)
        d, d0 = bc.discretize(Ts, method), cl.discretize(Ts, method)
    K = bc.windup_gain(Ts, method)
    g = -np.expm1(-20.0 * Ts) if method == "zoh" else 20.0 * Ts
    assert np.count_nonzero(K) == 3 and np.allclose(K[15:18], g * np.eye(3))
    n = 3
    np.testing.assert_allclose(d.Ad + K @ bc.C[:n], d0.Ad, rtol=0, atol=1e-15)
    Bd = d.Bd + K @ bc.D[:n]
    Bd[:, 4 * n :] -= K
    np.testing.assert_allclose(Bd, d0.Bd, rtol=0, atol=1e-15 * np.abs(d0.Bd).max())


def test_linear_analysis_unchanged():
    """Where u_applied = u (no saturation) the rule does nothing: the sampled loop is the clamp form's."""
    P = as_linearization(np.diag([1352.0, 1407.0, 34914.0]))
    for Ts in (1e-6, 1e-4, 1e-3):
        a = sampled_loop(P, mp_adrc(30.0, 400.0, [0.3, 0.3, 0.012]), Ts=Ts)
        b = sampled_loop(P, mp_adrc(30.0, 400.0, [0.3, 0.3, 0.012], anti_windup="clamp"), Ts=Ts)
        assert abs(a.spectral_radius - b.spectral_radius) < 1e-12


def _max_error(anti_windup, reference, tau_max=30.0, duration=0.03):
    wing = load_scenario("sim1").plant()
    ctrl = mp_adrc(*WORKBENCH, anti_windup=anti_windup)
    res = simulate(wing, ctrl, reference, Ts=2e-7, duration=duration, actuator=Actuator(tau_max))
    assert not res.metrics.diverged
    e = res.q - res.q_ref
    return np.abs(e).max(axis=0), np.abs(e[-1])


@pytest.mark.slow
def test_saturated_start_up_does_not_swing_beyond_initial_error():
    """Sim 1's workbench gains from rest, gamma 0.3 rad away: no axis goes beyond its initial error.

    With the clamp the observer's start-up peaking (zero mean, amplitude ~ omega0 |Z(0)|) is cut at
    +30 N m on the way up and integrated in full on the way down: -30 N m on gamma for ~0.3 ms, and
    gamma swings to about -1.55 rad (error 1.86 rad).  Back-calculation passes the peak and keeps the
    error within the initial 0.3 rad.
    """
    ref = ConstantReference((0.0, 0.0, 0.3))
    e_clamp, _ = _max_error("clamp", ref)
    e_bc, final = _max_error("back-calculation", ref, duration=0.1)
    assert e_clamp[2] > 1.5  # the defect, reproduced
    assert e_bc[2] <= 0.3 * (1 + 1e-6)
    assert final[2] < 0.01


@pytest.mark.slow
def test_sustained_saturation_no_windup():
    """A 0.5 rad step on every axis with a 1.5 N m actuator (saturated most of the start): no overshoot."""
    e_bc, final = _max_error("back-calculation", ConstantReference((0.5, 0.5, 0.5)), tau_max=1.5, duration=0.1)
    assert np.all(e_bc <= 0.5 * (1 + 1e-6))
    assert np.all(final < 0.005)
