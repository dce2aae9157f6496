"""The ranges of the controllers' and the linear plant's inputs (issue 24).

Each constructor bounds its inputs up front (:mod:`mpadrc._validate`): a rate (p, omega0, omega_c, tau_d) in
``[MAGNITUDE_MIN, MAGNITUDE_MAX]`` = [1e-19, 1e19], a gain's or a plant matrix's entries 0 or of magnitude in that
window, and a sample period with ``|lambda| Ts <= LAMBDA_TS_FINITE`` (1e12, where the ZOH matrices stay finite).  Just
inside, the result is finite and correct; just outside, an InputError names the argument and states the range.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mpadrc import _validate as _v
from mpadrc.controllers import augmented_pd, ladrc, mp_adrc
from mpadrc.errors import InputError
from mpadrc.plants.linear import LinearPlant

HI = _v.MAGNITUDE_MAX
LO = _v.MAGNITUDE_MIN
OUT_HI = math.nextafter(HI, math.inf)
OUT_LO = math.nextafter(LO, 0.0)


def test_the_window_is_computed_from_the_float_range():
    """1e19 = 10^floor(log10(FLOAT_MAX) / 16): a product of 16 window values is finite and normal."""
    assert HI == 1e19 and LO == 1e-19
    assert HI**_v.PRODUCT_DEGREE < _v.FLOAT_MAX and LO**_v.PRODUCT_DEGREE > _v.FLOAT_TINY
    with np.errstate(over="ignore"):
        assert np.float64(10.0 * HI) ** _v.PRODUCT_DEGREE == np.inf  # the next decade would overflow
    assert _v.LAMBDA_TS_FINITE == 1e12


def _finite(ctrl) -> bool:
    return all(np.all(np.isfinite(m)) for m in (ctrl.A, ctrl.B, ctrl.C, ctrl.D))


@pytest.mark.parametrize("name", ["p", "omega0"])
@pytest.mark.parametrize("value", [LO, HI])
def test_mp_adrc_rates_just_inside_are_finite(name, value):
    kw = {"p": 80.0, "omega0": 3e4, "beta0": 1.0, "n": 1, name: value}
    ctrl = mp_adrc(**kw)
    assert _finite(ctrl)
    assert np.all(np.isfinite(np.linalg.eigvals(ctrl.A)))


@pytest.mark.parametrize("name", ["p", "omega0"])
@pytest.mark.parametrize("value", [OUT_LO, OUT_HI, 1e-320, 5e-324, 1e200, 1e308, 0.0, -0.0, -1.0, math.inf])
def test_mp_adrc_rates_just_outside_name_the_argument(name, value):
    kw = {"p": 80.0, "omega0": 3e4, "beta0": 1.0, "n": 1, name: value}
    with pytest.raises(InputError, match=rf"^{name} must"):
        mp_adrc(**kw)


@pytest.mark.parametrize(
    "beta0, match",
    [
        ([], "beta0 must not be empty"),
        (True, "beta0 must be a number"),
        ("5000", "beta0 must be a number"),
        (1e-320, r"beta0 entries must be 0 or of magnitude in \[1e-19, 1e\+19\]"),
        (OUT_HI, r"beta0 entries must be 0 or of magnitude"),
        ([[1.0, OUT_HI], [0.0, 1.0]], r"beta0\[0, 1\] = "),
        (np.nan, "beta0 must be finite"),
    ],
)
def test_mp_adrc_beta0_outside_names_beta0(beta0, match):
    with pytest.raises(InputError, match=match):
        mp_adrc(80.0, 3e4, beta0, n=2 if np.ndim(beta0) == 2 else 1)


@pytest.mark.parametrize("b", [LO, -LO, HI, -HI, 0.0])
def test_mp_adrc_beta0_just_inside_is_a_finite_realization(b):
    ctrl = mp_adrc(80.0, 3e4, b, n=2)
    assert _finite(ctrl)


def test_a_long_bad_value_is_cut_in_the_message():
    with pytest.raises(InputError) as exc:
        mp_adrc(80.0, "x" * 100_000, 1.0, n=1)
    msg = str(exc.value)
    assert msg.startswith("omega0") and msg.endswith("...") and len(msg) < 200


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"omega0": OUT_HI, "omega_c": 60.0}, "omega0"),
        ({"omega0": 3e4, "omega_c": OUT_LO}, "omega_c"),
        ({"omega0": 3e4, "K1": 1e300, "K2": 1.0}, "K1"),
        ({"omega0": 3e4, "K1": 1.0, "K2": True}, "K2"),
    ],
)
def test_ladrc_outside_names_the_argument(kwargs, name):
    with pytest.raises(InputError, match=rf"^{name}"):
        ladrc([[2000.0]], **kwargs)


@pytest.mark.parametrize("B_hat", [[[1e308]], [[5e-324]], [], [[True]], "nominal"])
def test_ladrc_b_hat_outside_names_b_hat(B_hat):
    with pytest.raises(InputError, match="^B_hat"):
        ladrc(B_hat, 3e4, omega_c=60.0)


def test_ladrc_just_inside_is_finite():
    assert _finite(ladrc([[HI]], HI, omega_c=LO))
    assert _finite(ladrc([[LO]], LO, omega_c=HI))


@pytest.mark.parametrize("tau_d, ok", [(LO, True), (HI, True), (OUT_LO, False), (OUT_HI, False), (1e-320, False)])
def test_pd_tau_d_range(tau_d, ok):
    if ok:
        assert _finite(augmented_pd(4096.0, 89.6, tau_d, n=1))
    else:
        with pytest.raises(InputError, match=r"^tau_d must be in \[1e-19, 1e\+19\] s"):
            augmented_pd(4096.0, 89.6, tau_d, n=1)


@pytest.mark.parametrize("Kp", [1e300, 1e-320, [1.0, OUT_HI]])
def test_pd_gains_outside_name_the_gain(Kp):
    with pytest.raises(InputError, match="^Kp"):
        augmented_pd(Kp, 89.6, 1e-3, n=2)


# ------------------------------------------------------------------ the linear plant
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"B": [[1e308, 0.0], [0.0, 1e308]]}, r"B entries must be 0 or of magnitude in \[1e-19, 1e\+19\]"),
        ({"B": [[1.0, 0.0], [0.0, 5e-324]]}, r"B\[1, 1\] = 5e-324"),
        ({"A1": [[1e300, 0.0], [0.0, 1.0]]}, "A1 entries"),
        ({"A0": [[0.0, OUT_HI], [0.0, 0.0]]}, "A0 entries"),
        ({"B": np.zeros((2, 0))}, "B must have at least one column"),
    ],
)
def test_linear_plant_outside_names_the_matrix(kwargs, match):
    args = {"A1": np.zeros((2, 2)), "A0": np.zeros((2, 2)), "B": np.eye(2), **kwargs}
    with pytest.raises(InputError, match=match):
        LinearPlant(**args)


def test_linear_plant_empty_is_refused():
    with pytest.raises(InputError, match="A1 must be square"):
        LinearPlant(A1=np.zeros((0, 0)), A0=np.zeros((0, 0)), B=np.zeros((0, 0)))


def test_linear_plant_just_inside_gives_a_finite_closed_loop():
    """B = 1e19 I with a gain of 1e-19: the exact closed loop's eigenvalues are finite (and, with B beta0 = 1,
    those of the nominal design)."""
    from mpadrc.linear import closed_loop

    plant = LinearPlant(A1=np.zeros((2, 2)), A0=np.zeros((2, 2)), B=HI * np.eye(2))
    loop = closed_loop(plant.linearize(np.zeros(2)), mp_adrc(80.0, 3e4, LO * 100.0, n=2))
    ev = np.linalg.eigvals(loop.A) if hasattr(loop, "A") else np.asarray(loop.poles)
    assert np.all(np.isfinite(ev))


# ------------------------------------------------------------------ the sample period
def test_discretize_period_just_inside_and_outside():
    ctrl = mp_adrc(80.0, 3e4, 1.0, n=1)
    fastest = float(np.max(np.abs(np.linalg.eigvals(ctrl.A))))
    ts_max = _v.LAMBDA_TS_FINITE / fastest
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = ctrl.discretize(ts_max * (1 - 1e-9))
    assert np.all(np.isfinite(d.Ad)) and np.all(np.isfinite(d.Bd))
    with pytest.raises(InputError, match=r"^Ts must be <= .* 1e\+12"):
        ctrl.discretize(ts_max * (1 + 1e-6))
    with pytest.raises(InputError, match="^Ts must be <="):
        ctrl.discretize(1e300)


# ------------------------------------------------------------------ a property over the window
_rates = st.floats(min_value=-19.0, max_value=19.0).map(lambda e: 10.0**e)
_entries = st.tuples(st.sampled_from([-1.0, 1.0]), st.floats(min_value=-19.0, max_value=19.0)).map(
    lambda t: t[0] * 10.0 ** t[1]
)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=_rates, omega0=_rates, beta0=_entries, b=_entries, ts=st.none() | _rates)
def test_theorem_path_within_the_window_returns(p, omega0, beta0, b, ts):
    """Within the documented ranges, the realization is finite and the path of ``mpadrc theorem`` (the API:
    verdict, corrected_theorem1) returns a result, or refuses one input with an InputError naming it (a Ts past
    ``|lambda| Ts <= 1e12`` or too short to resolve), never another exception."""
    from mpadrc.linear import corrected_theorem1, verdict

    p = min(max(p, LO), HI)
    omega0 = min(max(omega0, LO), HI)
    ctrl = mp_adrc(p, omega0, beta0, n=1)
    assert _finite(ctrl)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            v = verdict([[b]], p, omega0, beta0, Ts=ts)
        except InputError as exc:
            assert ts is not None and str(exc).startswith("Ts"), str(exc)
            return
        t = v.theorem
        corrected_theorem1(t.B, t.p, t.omega0, t.beta0, A1=t.A1, A0=t.A0, Ts=ts)
    assert v.theorem_holds in (True, False)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    p=_rates,
    omega0=_rates,
    beta0=st.lists(_entries, min_size=2, max_size=2),
    B=st.lists(_entries, min_size=4, max_size=4),
)
def test_theorem_path_within_the_window_returns_two_axes(p, omega0, beta0, B):
    """Two axes, a full B and a diagonal beta0 within the window: Theorem 1, the exact loop and the polynomial
    forms (:func:`mpadrc.linear.verdict`) give a result, or an InputError naming B (singular to the condition
    limit of Assumption 3), never another exception."""
    from mpadrc.linear import verdict

    Bm = np.array(B).reshape(2, 2)
    assert _finite(mp_adrc(p, omega0, beta0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            v = verdict(Bm, p, omega0, beta0)
        except InputError as exc:
            assert str(exc).startswith("B must be nonsingular"), str(exc)
            return
    assert v.theorem_holds in (True, False)


def test_corrected_theorem1_with_a_tiny_eigenvalue_of_b_beta0():
    """A valid input whose B beta0 has a (computed) zero eigenvalue: a verdict, not an InputError."""
    from mpadrc.linear import corrected_theorem1

    B = np.array([[-1e-09, -1.0], [-1e-08, -1.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ct = corrected_theorem1(B, 1.0, 1.0, [-1e-08, -1.0])
    # B beta0 = [[1e-17, 1], [1e-16, 1]]: det = -9e-17 < 0, a negative real eigenvalue, so the loop is unstable and
    # the corrected theorem cannot hold (found by the extreme-value fuzz: a zero eigenvalue used to raise)
    assert not ct.decision.holds


# --- the API boundaries beyond the controllers (issue 24): the window named at each entry point --------------
@pytest.mark.parametrize(
    ("call", "words"),
    [
        (lambda: __import__("mpadrc.linear", fromlist=["theorem1"]).theorem1([[1.0]], 1e200, 3e4, 1.0), "p must be"),
        (lambda: __import__("mpadrc.linear", fromlist=["theorem1"]).theorem1([[1.0]], 80, 1e-320, 1.0), "omega0"),
        (lambda: __import__("mpadrc.linear", fromlist=["theorem1"]).theorem1([[1e308]], 80, 3e4, 1.0), "B entries"),
        (lambda: __import__("mpadrc.linear", fromlist=["verdict"]).verdict([[1.0]], 80, 3e4, 1.0, A0=[[1e300]]), "A0"),
        (lambda: __import__("mpadrc.linear", fromlist=["verdict"]).verdict([[1.0]], 80, 3e4, 1.0, A1=[[-1e300]]), "A1"),
        (
            lambda: __import__("mpadrc.linear.proposal", fromlist=["propose_at_rate"]).propose_at_rate(
                [[1000.0]], Ts=1e19
            ),
            "Ts must be in",
        ),
    ],
)
def test_analysis_entry_points_refuse_values_outside_the_window(call, words):
    with pytest.raises(InputError, match=words):
        call()


def test_simulate_does_not_flatten_a_nested_initial_state():
    import mpadrc

    with pytest.raises(InputError, match=r"q0 must have shape \(2,\), got \(1, 2\)"):
        mpadrc.simulate(
            mpadrc.plant("two-link-arm"), mp_adrc(20.0, 400.0, [1.0, 1.0]), Ts=1e-3, duration=0.01, q0=[[0.0, 0.0]]
        )


def test_a_scenario_entrys_bad_gain_names_its_section(tmp_path):
    from mpadrc.errors import ConfigError
    from mpadrc.sim.scenario import load_scenario

    text = (Path(__file__).parents[2] / "src/mpadrc/analysis/two-link-arm-sim.toml").read_text()
    assert '[controllers.mp-adrc]\ntype = "mp-adrc"' in text and "\np = 160.0\n" in text
    bad = tmp_path / "s.toml"
    bad.write_text(text.replace("\np = 160.0\n", "\np = 1e200\n", 1))
    with pytest.raises(ConfigError, match=r"\[controllers\.mp-adrc\] p: must be of magnitude"):
        load_scenario(bad)  # the schema's window, at load
    bad.write_text(text.replace("beta0 = [148.9, 5.247]", "beta0 = [0.0, 0.0]", 1))
    with pytest.raises(ConfigError, match=r"^\[controllers\.mp-adrc\] .*beta0"):
        load_scenario(bad).controller("mp-adrc")  # a singular beta0: the build, named by its section


def test_round_off_entries_of_a_linearization_are_zeros_not_errors():
    """A plant's linearization has off-diagonal round-off (the arm's A0 had -6e-58): below the window is accepted
    for the plant's matrices (only the upper bound matters there), and the verdict is that of the zero entry."""
    from mpadrc.linear import verdict

    v_tiny = verdict([[1000.0, 0.0], [0.0, 500.0]], 80, 3e4, [0.5, 1.0], A0=[[0.0, -6.09e-58], [1e-300, 0.0]])
    v_zero = verdict([[1000.0, 0.0], [0.0, 500.0]], 80, 3e4, [0.5, 1.0])
    # the same loop to the eigensolver's round-off: a different rounding path moves the rightmost pole within its
    # first-order error bound (condition number x backward error, a few 1e-6 here: the pole has a twin 7e-8 away;
    # a move of 1.5e-11 relative was measured on one machine, 1.1e-9 on another), never more, and that bound
    # resolves the pole to 1e-6 relative
    bound = sum(float(np.max(v.exact.eig.error_bound[np.argmax(v.exact.eig.values.real)])) for v in (v_tiny, v_zero))
    assert 0.0 < bound < 1e-6 * abs(v_zero.exact.max_real_part)
    assert abs(v_tiny.exact.max_real_part - v_zero.exact.max_real_part) <= bound
    assert v_tiny.exact.stable and v_tiny.exact.stability.status == v_zero.exact.stability.status == "holds"


@pytest.mark.parametrize("B", [[[0.0, 0.0], [0.0, 0.0]], [[1.0, 2.0], [2.0, 4.0]]])
def test_a_singular_b_simulates_and_every_analysis_refuses_it(B):
    """A plant that cannot push along some direction (B = 0: it cannot move) is one the engine runs; the analysis
    refuses it at its boundary, naming Assumption 3 (B nonsingular)."""
    import mpadrc
    from mpadrc.linear import verdict

    plant = LinearPlant(A1=np.zeros((2, 2)), A0=np.zeros((2, 2)), B=B)
    res = mpadrc.simulate(plant, augmented_pd(2.0, 0.0, 1.0, n=2, feedforward=False), Ts=1e-3, duration=0.01)
    assert np.all(np.isfinite(res.q))
    with pytest.raises(InputError, match="nonsingular"):
        verdict(plant, 80.0, 3e4, 1.0)
