"""mpadrc.sim.validation for plants other than the wing: the two-link arm (n = 2) and a linear Eq. (21) plant
(n = 1 and n = 4), through the plant protocol only."""

from __future__ import annotations

import numpy as np
import pytest

import mpadrc
from mpadrc.errors import InputError
from mpadrc.plants.linear import LinearPlant
from mpadrc.sim.validation import validate_sinusoids, validate_stability, validate_step

#: The two-link arm study's [validation] settings (src/mpadrc/analysis/two-link-arm.toml).
ARM = {"q0": (0.0, np.pi / 4), "k": 479.0, "p": 160.0, "omega0": 3000.0, "Ts": 1e-5}


pytestmark = pytest.mark.usefixtures("quiet_warnings")  # tests/conftest.py


@pytest.fixture(scope="module")
def arm():
    return mpadrc.plant("two-link-arm")


def test_arm_sinusoids_agree_with_the_sampled_maps(arm) -> None:
    v = validate_sinusoids(
        plant=arm, frequencies_hz=(3.0, 13.0, 53.0), amplitude=1e-3, settle_s=0.15, min_window_s=0.2, **ARM
    )
    assert v.axis_names == ("shoulder", "elbow") and v.plant == arm.name
    assert [pt.axis for pt in v.points] == [0, 1, 0]  # two axes per run: (3, 13) Hz, then 53 Hz
    assert all(pt.error_sim.shape == (2,) for pt in v.points)
    assert v.passed and v.max_rel_error < 0.05, v.max_rel_error
    # the error is a nonzero quantity that grows with frequency (the loop's integral action)
    e = [np.linalg.norm(pt.error_lin) for pt in v.points]
    assert e[-1] > 100 * e[0] > 0
    # beta0 = k / B_ii(q0) of the arm's own linearization at the hold point
    np.testing.assert_allclose(v.beta0, ARM["k"] / np.diag(arm.linearize(np.array(ARM["q0"])).B), rtol=1e-12)


def test_arm_step_decay_matches_the_slowest_pole(arm) -> None:
    s = validate_step(plant=arm, step=(1e-3, -1e-3), fit_window=(0.08, 0.2), **ARM)
    assert s.passed and s.rel_error < 0.10, (s.decay_sim, s.decay_continuous)
    # the nonlinear run's decay is the *sampled* loop's to well under the sampling effect itself
    assert s.decay_sim == pytest.approx(s.decay_sampled, rel=2e-3)
    fitted = s.poles_fitted[np.argmax(s.poles_fitted.real)]
    assert abs(fitted.imag) == pytest.approx(abs(s.slowest_pole.imag), rel=0.01)


def test_arm_stability_edge_is_confirmed(arm) -> None:
    q0, p, omega0, Ts = ARM["q0"], ARM["p"], ARM["omega0"], ARM["Ts"]
    st = validate_stability(plant=arm, q0=q0, p=p, omega0=omega0, Ts=Ts, step=(1e-4, -1e-4))
    assert st.predicted_stable == (True, False)
    assert st.spectral_radius[0] < 1.0 < st.spectral_radius[1]
    assert st.diverged == (False, True)
    assert st.passed


@pytest.mark.parametrize("n", [1, 4])
def test_linear_plant_matches_its_own_prediction_to_fit_accuracy(n) -> None:
    """On an Eq. (21) plant the 'nonlinear' run is the linear loop itself, so what is left is the transient at
    the end of the settling time: the slowest loop pole here is about -18 rad/s, and after 1 s (e^-18 ~ 1.5e-8)
    the fit agrees with the sampled maps to far better than the 5 % tolerance (measured: 2e-7 for n = 4)."""
    plant = _linear_plant(n)
    v = validate_sinusoids(
        plant=plant,
        q0=np.zeros(n),
        frequencies_hz=(2.0, 7.0, 17.0, 41.0)[: max(n, 2)],
        amplitude=1e-3,
        k=100.0,
        p=50.0,
        omega0=2000.0,
        Ts=1e-5,
        settle_s=1.0,
        min_window_s=0.3,
    )
    assert v.axis_names == tuple(f"q{i}" for i in range(n))
    assert v.max_rel_error < 1e-5, v.max_rel_error


def test_a_plant_object_needs_its_own_settings(arm) -> None:
    with pytest.raises(TypeError, match=r"missing 1 required keyword-only argument: 'k'"):
        validate_sinusoids(  # type: ignore[call-arg]
            plant=arm,
            q0=(0.0, 0.0),
            frequencies_hz=(3.0,),
            amplitude=1e-3,
            p=160.0,
            omega0=3000.0,
            Ts=1e-5,
            settle_s=0.1,
            min_window_s=0.1,
        )
    with pytest.raises(InputError, match=r"step must be a finite scalar or 2-vector"):
        validate_stability(plant=arm, q0=ARM["q0"], p=160.0, omega0=3000.0, Ts=1e-5, step=(1e-4, 1e-4, 1e-4))
    with pytest.raises(InputError, match=r"q0 must be a finite scalar or 2-vector"):
        validate_step(plant=arm, step=1e-3, fit_window=(0.1, 0.2), **{**ARM, "q0": (0.1, 0.2, 0.05)})
    with pytest.raises(InputError, match=r"fit_window must be 0 < start < end"):
        validate_step(plant=arm, step=1e-3, fit_window=(0.2, 0.1), **ARM)
    # a wing set name is no plant: the wing's set-up is the paper study's (mpadrc_gouvea2023.validation)
    with pytest.raises(InputError, match=r"plant must be a plant of the plant protocol .*got str"):
        validate_step(plant="sim1", step=1e-3, fit_window=(0.1, 0.2), **{**ARM, "q0": (0.1, 0.2, 0.05)})
    with pytest.raises(InputError, match=r"actuator must be None or a mpadrc.controllers.Actuator, got float"):
        validate_step(plant=arm, step=1e-3, fit_window=(0.1, 0.2), actuator=30.0, **ARM)


def _linear_plant(n: int) -> LinearPlant:
    rng = np.random.default_rng(n)
    M = rng.normal(size=(n, n))
    B = np.linalg.inv(np.eye(n) + 0.1 * M @ M.T)
    return LinearPlant(A1=0.1 * np.eye(n), A0=2.0 * np.eye(n) + 0.1 * rng.normal(size=(n, n)), B=B)


def test_an_actuator_limit_below_the_drive_torque_breaks_the_linear_prediction() -> None:
    """The actuator reaches the runs: on a linear plant (its own prediction to 1e-5 without a limit, the test
    above) a limit at a tenth of the largest predicted torque amplitude clips the drive, and the fitted
    amplitudes leave the linear maps; a limit ten times above it changes nothing (to the fit's accuracy)."""
    plant = _linear_plant(1)
    args = dict(
        plant=plant,
        q0=np.zeros(1),
        frequencies_hz=(7.0,),
        amplitude=1e-3,
        k=100.0,
        p=50.0,
        omega0=2000.0,
        Ts=1e-5,
        settle_s=1.0,
        min_window_s=0.3,
    )
    free = validate_sinusoids(**args)
    tau = float(np.max(np.abs(free.points[0].torque_lin)))
    assert "no actuator limit" in free.notes
    high = validate_sinusoids(**args, actuator=mpadrc.controllers.Actuator(10.0 * tau))
    low = validate_sinusoids(**args, actuator=mpadrc.controllers.Actuator(0.1 * tau))
    assert free.max_rel_error < 1e-5 and high.max_rel_error < 1e-5, (free.max_rel_error, high.max_rel_error)
    assert low.max_rel_error > 0.5 and not low.passed, low.max_rel_error
    assert "the actuator Actuator(tau_max=" in low.notes
    assert validate_sinusoids(**args, notes="given").notes == "given"


def test_a_second_harmonic_in_the_same_run_is_rejected(arm) -> None:
    # with n = 2 the frequencies (1, 2) share a run: 2 Hz is a column of the 1 Hz fit's second harmonic
    with pytest.raises(InputError, match=r"frequencies_hz: 2 Hz is the second harmonic of 1 Hz"):
        validate_sinusoids(plant=arm, frequencies_hz=(1.0, 2.0), amplitude=1e-3, settle_s=0.1, min_window_s=0.1, **ARM)


def test_a_slow_loops_stability_edge_is_run_long_enough_to_diverge():
    """Outside the edge the sampled loop grows at ln(rho)/Ts = 8/s: 0.2 s of it is a growth of 5, not the 100
    of the divergence test.  The run lasts until the growth would pass 10^4, so the outside gain diverges and
    the edge is confirmed (it was reported as not confirmed with a fixed 0.2 s)."""
    import math

    import mpadrc
    from mpadrc.sim.validation import validate_stability

    plant = mpadrc.LinearPlant(
        A1=np.array([[-0.5]]), A0=np.array([[0.0]]), B=np.array([[0.2]]), name="slow", axis_units=("m",)
    )
    r = validate_stability(plant=plant, q0=[0.0], p=12.0, omega0=400.0, Ts=1e-3, step=1e-3)
    rate = math.log(r.spectral_radius[1]) / 1e-3
    assert 1.0 < r.spectral_radius[1] and rate * 0.2 < math.log(100.0)  # 0.2 s would not have shown it
    assert r.t[1][-1] >= 0.99 * math.log(1e4) / rate
    assert r.predicted_stable == (True, False) and r.diverged == (False, True) and r.passed
    assert r.growth[1] > 100.0 > r.growth[0]
