"""Nonlinear wing vs linear predictions (mpadrc.sim.validation with the paper study's wing set-up,
mpadrc_gouvea2023.validation), quick size."""

from __future__ import annotations

import os
from types import SimpleNamespace

import numpy as np
import pytest

from mpadrc.controllers import Actuator
from mpadrc.errors import InputError
from mpadrc.sim import validation as core
from mpadrc.sim.validation import fit_sinusoids, prony_poles
from mpadrc_gouvea2023.validation import (
    NOTES,
    SETUP,
    validate_sinusoids,
    validate_stability,
    validate_step,
    validation_plan,
    validation_wing,
)

QUICK = os.environ.get("MPADRC_QUICK") == "1"


pytestmark = pytest.mark.usefixtures("quiet_warnings")  # tests/conftest.py


def test_fit_and_prony_recover_known_signals():
    t = np.linspace(0.0, 1.0, 4001)
    w1, w2 = 2 * np.pi * 3.0, 2 * np.pi * 7.0
    x = np.stack([0.2 + 1.5 * np.cos(w1 * t - 0.4) + 0.1 * np.cos(2 * w1 * t), 0.7 * np.sin(w2 * t)], axis=1)
    X = fit_sinusoids(t, x, [w1, w2])
    assert X[0, 0] == pytest.approx(1.5 * np.exp(-0.4j), abs=1e-10)
    assert X[1, 1] == pytest.approx(-0.7j, abs=1e-10)
    lam = -20.0 + 100.0j
    y = np.stack([np.exp(lam.real * t) * np.cos(lam.imag * t), np.exp(-60.0 * t)], axis=1)
    est = prony_poles(t, y, 0.1, 0.5, order=3, dt=1e-3)
    assert np.max(est.real) == pytest.approx(-20.0, rel=1e-6)


def test_sinusoids_agree_with_sampled_maps_within_5_percent():
    freqs = (2.0, 5.0, 11.0, 23.0, 47.0) if QUICK else (2.0, 5.0, 11.0, 23.0, 47.0, 97.0)
    v = validate_sinusoids(frequencies_hz=freqs)
    assert v.plant == "sim1" and v.notes == NOTES and v.axis_names == ("alpha", "beta", "gamma")
    np.testing.assert_array_equal(v.q0, SETUP.q0)
    np.testing.assert_allclose(v.beta0, SETUP.k / np.diag(validation_wing("sim1").linearize(np.array(SETUP.q0)).B))
    assert len(v.points) >= 5
    assert v.passed, v.max_rel_error
    assert v.max_rel_error < 0.05
    # and the error really is a nonzero, frequency-dependent quantity (integral action: grows with frequency)
    e = [np.linalg.norm(pt.error_lin) for pt in v.points]
    assert e[-1] > 10 * e[0] > 0


def test_step_decay_matches_slowest_pole_within_10_percent():
    s = validate_step()
    assert s.passed, (s.decay_sim, s.decay_continuous)
    assert s.rel_error < 0.10
    # the slowest pole here is a lightly damped pair, and the fit finds its frequency too
    fitted = s.poles_fitted[np.argmax(s.poles_fitted.real)]
    assert abs(fitted.imag) == pytest.approx(abs(s.slowest_pole.imag), rel=0.05)
    assert s.decay_sampled == pytest.approx(s.decay_continuous, rel=1e-3)


def test_unstable_prediction_diverges_and_stable_does_not():
    st = validate_stability()
    assert st.predicted_stable == (True, False)
    assert st.spectral_radius[0] < 1.0 < st.spectral_radius[1]
    assert st.diverged == (False, True)
    assert st.passed


def test_the_wing_set_up_is_the_cores_functions_with_its_values() -> None:
    """Differential: the study's step run is the core's validate_step given the set-up explicitly (the same
    plant, hold point, gains, sample time and actuator limit), to the last digit."""
    window = (0.05, 0.1)
    s = validate_step("sim2", fit_window=window)
    c = core.validate_step(
        plant=validation_wing("sim2"),
        q0=SETUP.q0,
        step=SETUP.step,
        k=SETUP.k,
        p=SETUP.p,
        omega0=SETUP.omega0,
        Ts=SETUP.Ts,
        fit_window=window,
        actuator=Actuator(SETUP.actuator_limit),
    )
    assert s.decay_sim == c.decay_sim and s.decay_continuous == c.decay_continuous
    np.testing.assert_array_equal(s.error_norm, c.error_norm)
    assert validation_wing("sim2").aero.enabled is False and validation_wing().params.name.endswith("sim1")


def _cfg(cases):
    return SimpleNamespace(get=lambda section, key: {"cases": cases, "tolerance": 0.05}[key])


def test_the_study_hook_gives_one_case_per_wing_set_and_names_a_bad_one() -> None:
    with pytest.raises(InputError, match=r"^\[validation\] cases: unknown parameter set 'sim9'"):
        validation_plan(None, _cfg(("sim1", "sim9")))
    plan = validation_plan(None, _cfg(("sim2", "sim1")))
    assert [(c.label, c.key, c.where) for c in plan.cases] == [
        ("sim2", "sim2", "the sim2 wing"),
        ("sim1", "sim1", "the sim1 wing"),
    ]
    assert plan.cases[0].axis_labels == (0, 1, 2) and plan.column == "wing"
    assert plan.note.startswith("Tolerance 0.05; ")
