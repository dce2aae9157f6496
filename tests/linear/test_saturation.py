"""Describing-function limit cycles and the circle criterion of saturated loops (mpadrc.linear.saturation).

Closed forms: the saturation's describing function (Gelb & Vander Velde 1968, Ch. 2) and the circle condition
of a SISO loop, ``|r L / (1 + m L)| < 1  <=>  kappa |L|^2 + (1 + kappa) Re L + 1 > 0`` (squared moduli,
``m^2 - r^2 = kappa``).  Differential tests: the loop opened at the saturations closes to the linear loops of
:func:`closed_loop` / :func:`sampled_loop`; the bilinear transform keeps the frequency response; the predicted
cycles against the engine's simulated ones (within 10 % in amplitude and frequency).
"""

from __future__ import annotations

import functools
import math
import types
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mpadrc import LinearPlant
from mpadrc.controllers import Actuator, augmented_pd, ladrc, mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear import closed_loop, sampled_loop
from mpadrc.linear.saturation import (
    _bilinear,
    circle_criterion,
    describing_function,
    inverse_describing_function,
    limit_cycle,
    measure_cycle,
    saturation_loop,
    smallest_sector,
)
from mpadrc.sim import simulate
from mpadrc.sim.references import ConstantReference

DOUBLE_INTEGRATOR = LinearPlant(A1=[[0.0]], A0=[[0.0]], B=[[1000.0]])


def _fourier_N(A: float, a: float, k: int = 20000) -> float:
    """The fundamental of sat(A sin th) over A, by the midpoint rule (exact for trigonometric polynomials of
    degree < k, and sat(A sin) is Lipschitz: error O(1/k^2))."""
    th = (np.arange(k) + 0.5) * 2 * math.pi / k
    y = np.clip(A * np.sin(th), -a, a)
    return float(2.0 * np.mean(y * np.sin(th)) / A)


# ---------------------------------------------------------------------------------------------- N(A)
def test_describing_function_closed_forms():
    assert describing_function(0.5, 1.0) == 1.0 and describing_function(1.0, 1.0) == 1.0
    # A = 2a: asin(1/2) = pi/6, (1/2) sqrt(3/4)
    assert describing_function(2.0, 1.0) == pytest.approx(1.0 / 3.0 + math.sqrt(3.0) / (2.0 * math.pi), rel=1e-15)
    # A >> a: the square wave's fundamental 4a/pi over A
    assert describing_function(1e8, 1.0) == pytest.approx(4.0 / (math.pi * 1e8), rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.floats(1e-3, 1e3), st.floats(0.01, 100.0))
def test_describing_function_is_the_fundamental(a, ratio):
    A = a * ratio
    assert float(describing_function(A, a)) == pytest.approx(_fourier_N(A, a), abs=1e-6)


@settings(max_examples=40, deadline=None)
@given(st.floats(1e-6, 1.0, exclude_max=True), st.floats(0.1, 100.0))
def test_inverse_describing_function_round_trip(N, a):
    A = inverse_describing_function(N, a)
    assert A >= a and float(describing_function(A, a)) == pytest.approx(N, rel=1e-9)


def test_inverse_describing_function_refuses_gains_outside_0_1():
    for bad in (0.0, 1.5, -0.1):
        with pytest.raises(InputError):
            inverse_describing_function(bad, 1.0)


# ---------------------------------------------------------------------------------------------- the loop
@pytest.mark.parametrize(
    "ctrl",
    [mp_adrc(80.0, 3e4, 0.3, n=1), ladrc([[10.0]], 1000.0, omega_c=50.0), augmented_pd(4e4, 600.0, 1e-4, n=1)],
    ids=["mp-adrc", "ladrc", "pd"],
)
def test_the_opened_loop_closes_to_the_linear_loops(ctrl):
    """v = u (every gain 1): the back-calculation term cancels and the loops of closed_loop / sampled_loop return."""
    cont = saturation_loop(DOUBLE_INTEGRATOR, ctrl, tau_max=10.0)
    np.testing.assert_allclose(cont.closed(), closed_loop(DOUBLE_INTEGRATOR, ctrl).A, rtol=1e-12, atol=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        disc = saturation_loop(DOUBLE_INTEGRATOR, ctrl, tau_max=10.0, Ts=1e-5)
        ref = sampled_loop(DOUBLE_INTEGRATOR, ctrl, Ts=1e-5).A
    np.testing.assert_allclose(disc.closed(), ref, rtol=1e-12, atol=1e-12)


def test_the_sampled_G_is_the_interconnection_of_the_named_blocks():
    """Differential: G (v -> u) against python-control's interconnection of the ZOH plant (control.c2d) and the
    controller's own sampled realization (DiscreteController.ss, back-calculation folded), v fed to both the
    plant's torque and the controller's u_applied, on a coupled two-axis plant with damping and stiffness."""
    import control

    from mpadrc.linear.loop import plant_ss

    plant = LinearPlant(A1=[[0.0, 0.0], [0.0, 1.0]], A0=[[2.0, 0.5], [0.0, 0.0]], B=[[1000.0, 200.0], [200.0, 500.0]])
    ctrl = mp_adrc(80.0, 3e4, [0.3, 0.5])
    Ts = 1e-5
    P = plant_ss(plant)
    Pd = control.c2d(P, Ts, "zoh")
    Pd = control.ss(Pd.A, Pd.B, Pd.C, Pd.D, Ts, inputs=P.input_labels, outputs=P.output_labels, name="plant")
    K = ctrl.discretize(Ts, warn=False).ss()
    K = control.ss(K.A, K.B, K.C, K.D, Ts, inputs=K.input_labels, outputs=K.output_labels, name="ctrl")
    sys = control.interconnect(
        [Pd, K],
        connections=[[f"ctrl.y[{i}]", f"plant.y[{i}]"] for i in range(2)],
        inplist=[[f"plant.tau[{i}]", f"ctrl.u_applied[{i}]"] for i in range(2)],
        outlist=[f"ctrl.u[{i}]" for i in range(2)],
        inputs=["v[0]", "v[1]"],
        outputs=["u[0]", "u[1]"],
        check_unused=False,
    )
    loop = saturation_loop(plant, ctrl, tau_max=10.0, Ts=Ts)
    for w in (3.0, 300.0, 3e4):
        G = loop.G([w])[0]
        np.testing.assert_allclose(sys(np.exp(1j * w * Ts)), G, rtol=0, atol=1e-9 * np.max(np.abs(G)))


def test_the_anti_windup_is_in_the_opened_loop():
    """Back-calculation feeds (v - u) to the integrator: G differs from the rule 'none' (fed u itself)."""
    bc = saturation_loop(DOUBLE_INTEGRATOR, mp_adrc(80.0, 3e4, 0.3, n=1), tau_max=10.0, Ts=1e-6)
    no = saturation_loop(DOUBLE_INTEGRATOR, mp_adrc(80.0, 3e4, 0.3, n=1, anti_windup="none"), tau_max=10.0, Ts=1e-6)
    w = np.array([10.0, 1e3])
    assert np.all(np.abs(bc.G(w) - no.G(w)) > 1e-3 * np.abs(bc.G(w)))


def test_clamp_rule_and_bad_arguments_are_refused():
    with pytest.raises(InputError, match="clamp"):
        saturation_loop(DOUBLE_INTEGRATOR, mp_adrc(80.0, 3e4, 0.3, n=1, anti_windup="clamp"), tau_max=10.0)
    loop = saturation_loop(DOUBLE_INTEGRATOR, mp_adrc(80.0, 3e4, 0.3, n=1), tau_max=10.0)
    with pytest.raises(InputError):
        limit_cycle(loop, method="both")
    with pytest.raises(InputError):
        circle_criterion(loop, kappa=1.0)
    with pytest.raises(InputError):
        saturation_loop(DOUBLE_INTEGRATOR, mp_adrc(80.0, 3e4, 0.3, n=1), tau_max=10.0, Ts=-1.0)


# ---------------------------------------------------------------------------------------------- measurement
def test_measure_cycle_recovers_a_sinusoid():
    """u = c + A sin(w t + phi) sampled: the crossings give w, the Fourier coefficient A."""
    t = np.arange(0, 0.5, 1e-5)
    w, A, c = 2 * math.pi * 123.4, 37.0, 3.0
    u = c + A * np.sin(w * t + 0.3)
    res = types.SimpleNamespace(
        t=t,
        signals={"tau_cmd": u[:, None]},
        tau=np.clip(u, -10, 10)[:, None],
        error=1e-3 * np.sin(w * t)[:, None],
        metrics=types.SimpleNamespace(transient_s=0.1),
    )
    (m,) = measure_cycle(res, 10.0)
    assert m.present and m.omega == pytest.approx(w, rel=1e-4)
    assert m.amplitude == pytest.approx(A, rel=1e-3) and m.half_peak_to_peak == pytest.approx(A, rel=1e-4)
    assert m.amplitude_q == pytest.approx(1e-3, rel=1e-3)
    (m,) = measure_cycle(res, 50.0)  # never reaching the limit: no saturating cycle
    assert not m.present
    noisy = np.random.default_rng(3).standard_normal(t.size)  # crossing often, clipping now and then
    res.signals["tau_cmd"], res.tau = 4.0 * noisy[:, None], np.clip(4.0 * noisy, -10, 10)[:, None]
    (m,) = measure_cycle(res, 10.0)
    assert m.half_peak_to_peak > 10.0 and m.saturated_fraction > 0 and not m.present


# ---------------------------------------------------------------------------------------- cycles against the engine
def _run(plant, ctrl, Ts, a, duration, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return simulate(plant, ctrl, kw.pop("reference", None), Ts=Ts, duration=duration, actuator=Actuator(a), **kw)


def test_adrc_with_a_too_small_b_hat_cycles_as_predicted():
    """ADRC with b_hat = B / 100 on a double integrator: the linear loop is unstable, the saturated one settles in
    a cycle; the sampled describing function predicts it within 10 % (amplitude of u and of q, frequency)."""
    ctrl = ladrc([[10.0]], 1000.0, omega_c=50.0)
    Ts, a = 1e-5, 10.0
    assert not closed_loop(DOUBLE_INTEGRATOR, ctrl).stable
    loop = saturation_loop(DOUBLE_INTEGRATOR, ctrl, tau_max=a, Ts=Ts)
    pred = limit_cycle(loop)
    assert pred.predicted and pred.method == "siso"
    (c,) = pred.axes
    assert c is not None and c.stable_estimate
    res = _run(DOUBLE_INTEGRATOR, ctrl, Ts, a, 0.2, reference=ConstantReference(0.01))
    (m,) = loop.measure(res)
    assert m.present
    assert c.omega == pytest.approx(m.omega, rel=0.10)
    assert c.amplitude == pytest.approx(m.amplitude, rel=0.10)
    assert c.amplitude_q == pytest.approx(m.amplitude_q, rel=0.10)
    # the MIMO solve of a one-axis loop is the SISO balance
    mimo = limit_cycle(loop, method="mimo")
    assert mimo.residual < 1e-8 and mimo.axes[0].omega == pytest.approx(c.omega, rel=1e-8)


def test_the_sampled_loop_is_the_one_that_cycles():
    """Why the sampled G: a PD whose continuous loop is stable (its Nyquist curve never meets -1/N: none predicted)
    but whose sampled loop at Ts = 0.1 ms is not.  The engine cycles; only the sampled describing function predicts
    a cycle (at omega Ts = 1.2 its numbers are rough: measured 11910 vs 10472 rad/s, 61 vs 79 N m, so only the
    cycle's existence and its frequency to 20 % are asserted)."""
    ctrl = augmented_pd(4e4, 600.0, 1e-4, n=1)
    assert closed_loop(DOUBLE_INTEGRATOR, ctrl).stable
    assert not limit_cycle(saturation_loop(DOUBLE_INTEGRATOR, ctrl, tau_max=1.0)).candidates
    loop = saturation_loop(DOUBLE_INTEGRATOR, ctrl, tau_max=1.0, Ts=1e-4)
    (c,) = limit_cycle(loop).axes
    (m,) = loop.measure(_run(DOUBLE_INTEGRATOR, ctrl, 1e-4, 1.0, 2.0, reference=ConstantReference(0.01)))
    assert c is not None and m.present and c.omega == pytest.approx(m.omega, rel=0.20)


def test_a_well_tuned_loop_has_no_cycle():
    """MP-ADRC with a stable linear loop and a generous limit: no crossing of -1/N, and the run settles."""
    ctrl = mp_adrc(80.0, 3e4, 0.3, n=1)
    loop = saturation_loop(DOUBLE_INTEGRATOR, ctrl, tau_max=30.0, Ts=1e-6)
    pred = limit_cycle(loop)
    assert not pred.predicted and pred.axes == (None,) and "none predicted" in pred.note
    res = _run(DOUBLE_INTEGRATOR, ctrl, 1e-6, 30.0, 0.05, reference=ConstantReference(0.01))
    (m,) = loop.measure(res)
    assert not m.present and m.saturated_fraction == 0.0


@pytest.mark.slow
def test_table2_mp_adrc_on_the_held_wing_cycles_as_predicted():
    """Table 2's MP-ADRC on the Sim 1 wing held at q0 (noise and wind of the scenario, no reference): every axis
    cycles; the MIMO describing function of the sampled loop at the hold model predicts each axis's amplitude and
    the common frequency within 10 % (measured: 1.9 % in frequency, 3.4 % in amplitude)."""
    from mpadrc.sim import load_scenario

    scen = load_scenario("sim1")
    ctrl = scen.controller("mp-adrc")
    lin = scen.plant().linearize(np.array(scen.q0))
    loop = saturation_loop(lin, ctrl, tau_max=30.0, Ts=scen.Ts)
    pred = limit_cycle(loop, method="mimo")
    assert pred.method == "mimo" and pred.residual < 1e-4
    res = _run(scen.plant(), ctrl, scen.Ts, 30.0, 0.03, q0=scen.q0, noise=scen.noise, wind=scen.wind, transient_s=0.01)
    for c, m in zip(pred.axes, loop.measure(res), strict=True):
        assert c is not None and m.present
        assert c.omega == pytest.approx(m.omega, rel=0.10)
        assert c.amplitude == pytest.approx(m.amplitude, rel=0.10)
        assert c.amplitude_q == pytest.approx(m.amplitude_q, rel=0.10)
    circle = circle_criterion(loop)
    assert circle.fails and circle.witness["gain"] == 1.0


# ---------------------------------------------------------------------------------------------- Loeb
def test_loeb_criterion_on_the_naive_anti_windup():
    """MP-ADRC fed its own command (anti-windup "none") with a too-high beta0: its integrator makes the Nyquist
    curve cross g > 1 near p with Im g increasing (an unstable cycle, the windup edge of the region of
    attraction), and the fast loop crosses with Im g decreasing (a stable cycle); the flags follow the sign of
    d Im g / d omega.  With back-calculation the integrator is a lag in G and the slow crossing is gone."""
    ctrl = mp_adrc(80.0, 3e4, 100.0, n=1, anti_windup="none")
    loop = saturation_loop(DOUBLE_INTEGRATOR, ctrl, tau_max=10.0)
    pred = limit_cycle(loop)
    assert sorted(c.stable_estimate for c in pred.candidates) == [False, True]
    As, b, c_ = loop.siso(0)
    for cyc in pred.candidates:
        h = 1e-4 * cyc.omega
        g1, g2 = (loop.response(np.array([cyc.omega + d]), As, b, c_)[0, 0, 0] for d in (-h, h))
        assert cyc.stable_estimate == bool(g2.imag < g1.imag)
    slow = min(pred.candidates, key=lambda c: c.omega)
    assert not slow.stable_estimate and slow.omega == pytest.approx(80.0, rel=0.05)
    assert pred.axes[0] is not None and pred.axes[0].stable_estimate
    bc = limit_cycle(saturation_loop(DOUBLE_INTEGRATOR, mp_adrc(80.0, 3e4, 100.0, n=1), tau_max=10.0))
    assert [c.stable_estimate for c in bc.candidates] == [True]


# ---------------------------------------------------------------------------------------------- circle criterion
def test_bilinear_transform_keeps_the_frequency_response():
    rng = np.random.default_rng(7)
    A = 0.5 * rng.standard_normal((5, 5)) / math.sqrt(5)
    B, C, D = rng.standard_normal((5, 2)), rng.standard_normal((2, 5)), rng.standard_normal((2, 2))
    Ac, Bc, Cc, Dc = _bilinear(A, B, C, D)
    for th in (0.1, 1.0, 2.5):
        Sd = C @ np.linalg.solve(np.exp(1j * th) * np.eye(5) - A, B) + D
        Sc = Cc @ np.linalg.solve(1j * math.tan(th / 2) * np.eye(5) - Ac, Bc) + Dc
        np.testing.assert_allclose(Sc, Sd, rtol=1e-12, atol=1e-12)


def _kappa_star(loop, w) -> float:
    """The smallest kappa with kappa |L|^2 + (1 + kappa) Re L + 1 > 0 on the grid (the closed form, SISO)."""
    L = -loop.G(w)[:, 0, 0]
    lo, hi = 0.0, 1.0
    for _ in range(60):
        k = 0.5 * (lo + hi)
        if np.all(k * np.abs(L) ** 2 + (1 + k) * L.real + 1 > 0):
            hi = k
        else:
            lo = k
    return hi


@pytest.mark.parametrize("Ts", [None, 1e-3], ids=["continuous", "sampled"])
def test_circle_criterion_just_inside_and_outside_its_sector(Ts):
    """A PD on a double integrator (a stable linear loop): the sector [0, 1] fails (gain 0 leaves the double
    integrator); the smallest kappa of the closed-form condition splits a proved 'holds' (kappa 1 % above) from a
    proved 'fails' (1 % below, with the frequency witness)."""
    ctrl = augmented_pd(0.4, 0.04, 1e-3, n=1)
    assert closed_loop(DOUBLE_INTEGRATOR, ctrl).stable
    loop = saturation_loop(DOUBLE_INTEGRATOR, ctrl, tau_max=1.0, Ts=Ts)
    w = np.geomspace(1e-3, (math.pi / Ts if Ts else 1e6) * (1 - 1e-9), 200001)
    ks = _kappa_star(loop, w)
    assert 0.0 < ks < 1.0
    inside, outside = circle_criterion(loop, ks * 1.01), circle_criterion(loop, ks * 0.99)
    assert inside.holds and inside.margin > 0
    assert outside.fails and outside.witness["gain"] > 1.0 and outside.witness["omega"] > 0
    assert circle_criterion(loop, 0.0).fails
    sb = smallest_sector(loop)
    assert sb.decision.holds and sb.kappa == pytest.approx(ks, rel=0.02)
    assert sb.region == pytest.approx((1.0 / sb.kappa,))


def test_circle_criterion_fails_when_the_linear_loop_is_unstable():
    loop = saturation_loop(DOUBLE_INTEGRATOR, ladrc([[10.0]], 1000.0, omega_c=50.0), tau_max=10.0, Ts=1e-5)
    d = circle_criterion(loop)
    assert d.fails and d.witness["gain"] == 1.0 and abs(complex(d.witness["rightmost_pole_estimate"])) > 1.0
    assert smallest_sector(loop).kappa is None


# ---------------------------------------------------------------------------------------- the report's table
@pytest.mark.slow
def test_the_simulations_section_row_is_the_librarys():
    """The saturation row of section 6 (computed from a run, as compute() does) holds the library's prediction at
    the hold model and the run's measured cycle; the Table 2 MP-ADRC loop fails the circle criterion at gain 1."""
    from mpadrc.report.sections.common import hold_model
    from mpadrc.report.sections.simulations import saturation_row
    from mpadrc.sim import load_scenario

    scen = load_scenario("sim1")
    for entry in ("mp-adrc", "pd-1e-4"):
        ctrl = scen.controller(entry)
        res = scen.run(entry, duration=0.02)
        row = saturation_row(scen, entry, ctrl, res, along_points=3)
        assert row.measured == measure_cycle(res, 30.0)
        ref = limit_cycle(saturation_loop(hold_model(scen), ctrl, tau_max=30.0, Ts=scen.Ts), method="mimo")
        assert row.predicted == ref
        cells = row.row()
        assert len(cells) == 2 + 1 + 3 + 3 + 1 + 3 + 2 and cells[:2] == ("sim1", entry)
        if entry == "mp-adrc":
            assert ref.predicted and all(m.present for m in row.measured)
            assert cells[2] == pytest.approx(np.median([m.frequency_hz for m in row.measured]), rel=0.10)
            assert row.circle.fails and row.circle.witness["gain"] == 1.0 and row.sector is None
            assert all(a is not None for a in row.along_reference)
        else:
            assert not ref.predicted and not any(m.present for m in row.measured)
            assert cells[2] is None and row.sector is not None


@functools.lru_cache(maxsize=1)
def _two_axis():
    """A coupled two-axis PD loop (sampled at 1 ms) and its smallest proved sector."""
    B = [[1000.0, 200.0], [200.0, 500.0]]
    plant = LinearPlant(A1=np.zeros((2, 2)), A0=np.zeros((2, 2)), B=B)
    loop = saturation_loop(plant, augmented_pd([0.4, 0.8], [0.04, 0.08], 1e-3), tau_max=1.0, Ts=1e-3)
    return loop, smallest_sector(loop)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=2, max_size=2))
def test_a_proved_sector_makes_every_diagonal_gain_of_it_stable(t):
    """A consequence of 'holds' (absolute stability of the sector): the coupled loop with any constant diagonal
    gains in [kappa, 1] is Schur stable (floating-point eigenvalues)."""
    loop, sector = _two_axis()
    assert sector.kappa is not None and sector.decision.holds and 0 < sector.kappa < 1
    gains = [sector.kappa + (1 - sector.kappa) * x for x in t]
    assert np.max(np.abs(np.linalg.eigvals(loop.closed(gains)))) < 1.0


def test_an_actuator_with_loop_elements_is_refused_not_dropped():
    """A delay (or a lag, a rate limit, a quantisation) would make it another loop: the analysis refuses it rather
    than proving a sector for the loop without it (a new user's delayed loop, unstable, got 'holds')."""
    from mpadrc.controllers import Actuator, mp_adrc
    from mpadrc.errors import InputError
    from mpadrc.linear import saturation_loop

    ctrl = mp_adrc(20.0, 400.0, [40.0], n=1)
    for act in (Actuator(30.0, delay=8), Actuator(30.0, bandwidth=200.0), Actuator(30.0, bits=10)):
        with pytest.raises(InputError, match="memoryless saturation only"):
            saturation_loop([[10.0]], ctrl, tau_max=act, Ts=5e-4)
    assert saturation_loop([[10.0]], ctrl, tau_max=Actuator(30.0), Ts=5e-4).limits.tolist() == [30.0]


def test_a_hold_torque_narrows_the_symmetric_limit_and_is_kept_apart():
    """With gravity the operating point needs tau0: the deviation is clipped at tau_max - |tau0| on its nearer side,
    which the regional statements use; a run's saturation is still measured against tau_max."""
    import sympy as sp

    import mpadrc
    from mpadrc.controllers import mp_adrc
    from mpadrc.errors import InputError
    from mpadrc.linear import saturation_loop

    th = sp.Symbol("th", real=True)
    plant = mpadrc.MechanicalPlant.from_symbolic(
        [th], sp.Matrix([[0.045]]), -0.5 * 9.81 * 0.3 * sp.cos(th), params={}, name="pend"
    )
    lin = plant.linearize([0.4])
    tau0 = float(lin.tau0[0])
    assert tau0 == pytest.approx(0.5 * 9.81 * 0.3 * math.sin(0.4), rel=1e-9)  # N = dV/dth = m g l sin th
    loop = saturation_loop(lin, mp_adrc(20.0, 400.0, [1.0], n=1), tau_max=3.0, Ts=1e-3)
    assert loop.limits[0] == pytest.approx(3.0 - abs(tau0), rel=1e-12)
    assert loop.tau_max.tolist() == [3.0] and loop.offset[0] == pytest.approx(tau0)
    with pytest.raises(InputError, match="cannot hold this operating point"):
        saturation_loop(lin, mp_adrc(20.0, 400.0, [1.0], n=1), tau_max=0.9 * abs(tau0), Ts=1e-3)
