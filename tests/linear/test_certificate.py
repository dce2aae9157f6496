"""The certificate over a working range: the enclosure really bounds sampled variation of M and B, the
proved cells really have stable exact loops, the Table 2 counterexample, and plants of the protocol."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import sympy as sp

from mpadrc.controllers import mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear import as_linearization, closed_loop
from mpadrc.linear.certificate import (
    ConstantInertia,
    SymbolicInertia,
    certify,
    plant_enclosure,
)
from mpadrc.linear.region import stability_region
from mpadrc_gouvea2023.wing import wing_inertia_enclosure, wing_model

WB = [2.42, 2.32, 0.094]  # the workbench tuning's beta0 (p = 80, omega0 = 3e5)


@pytest.fixture(scope="module")
def wing_box():
    return wing_inertia_enclosure("sim1", 10.0)


def test_enclosure_agrees_with_the_plant_and_bounds_sampled_variation(wing_box):
    rng = np.random.default_rng(5)
    w = wing_model("sim1")
    enc0 = wing_inertia_enclosure("sim1")
    for q in ([0.0, 0.0, 0.0], [0.7, -1.1, 0.4], [-2.9, 0.3, 1.2]):
        assert np.allclose(enc0.inertia(np.array(q)), w.inertia(q), rtol=1e-12, atol=0)
    from mpadrc_gouvea2023.plant.params import get_parameter_set
    from mpadrc_gouvea2023.plant.wing import WingModel

    base = get_parameter_set("gouvea2023-sim1")
    for _ in range(6):
        c = np.r_[
            rng.uniform(-3, 3),
            rng.uniform(-1.3, 1.3),
            rng.uniform(-1.5, 1.5),
            wing_box.box_lo + (wing_box.box_hi - wing_box.box_lo) * rng.uniform(size=3),
        ]
        h = np.r_[rng.uniform(0.01, 0.3, 3), (wing_box.box_hi - wing_box.box_lo) * 0.1]
        lo, hi = c - h, c + h
        Mc, R, _ = wing_box.enclose(lo[None], hi[None])
        Mc, R = Mc[0], R[0]
        Z = lo + (hi - lo) * rng.uniform(size=(300, 6))
        Z = np.vstack([Z, lo, hi])
        for z in Z[:40]:  # the real plant (generated code), not the enclosure's own evaluation
            m, C, l = z[3:]
            Mz = WingModel(base.with_changes(wing_mass_kg=m, chord_m=C, span_m=l)).inertia(z[:3])
            assert np.all(np.abs(Mz - Mc) <= R * (1 + 1e-9) + 1e-18)
        Ms, _, _ = wing_box.enclose(Z, Z)
        assert np.all(np.abs(Ms - Mc) <= R + 1e-18)
        # the bound on B = M^-1 used by the certificate (|B_c| R |B_c| + eta^2 ||B_c||/(1 - eta))
        Bc = np.linalg.inv(Mc)
        eta = np.linalg.norm(np.abs(Bc) @ R, 2)
        if eta < 1:
            E = np.abs(Bc) @ R @ np.abs(Bc) + eta**2 * np.linalg.norm(Bc, 2) / (1 - eta)
            dB = np.abs(np.linalg.inv(Ms) - Bc)
            assert np.all(dB <= E[None] * (1 + 1e-9))


def test_interval_arithmetic_primitives():
    x, y = sp.symbols("x y", real=True)
    enc = SymbolicInertia.create(sp.Matrix([[sp.sin(x) ** 2 + 2, x * y], [x * y, sp.cos(x - y) + 3]]), (x, y), {})
    rng = np.random.default_rng(2)
    for _ in range(20):
        lo = rng.uniform(-4, 4, 2)
        hi = lo + rng.uniform(0, 3, 2)
        Mc, R, _ = enc.enclose(lo[None], hi[None])
        Z = lo + (hi - lo) * rng.uniform(size=(500, 2))
        for z in Z[::25]:
            M = np.array([[np.sin(z[0]) ** 2 + 2, z[0] * z[1]], [z[0] * z[1], np.cos(z[0] - z[1]) + 3]])
            assert np.all(np.abs(M - Mc[0]) <= R[0])


def test_table2_counterexample_on_the_envelope(wing_box):
    from mpadrc_gouvea2023.plant.wing import WORKING_RANGE

    c = certify(wing_box, 80.0, 3e4, 5000.0, q_lo=WORKING_RANGE.q_lo, q_hi=WORKING_RANGE.q_hi)
    assert not c.certified and c.counterexample and c.centre_max_real_part > 1e5


def test_workbench_tuning_counterexample_at_large_beta(wing_box):
    """The workbench tuning (designed at |beta| <= 30 deg) is not stable on the whole envelope: the certificate
    stops at a cell whose centre has an unstable exact loop, which we re-check independently."""
    from mpadrc_gouvea2023.plant.wing import WORKING_RANGE
    from mpadrc_gouvea2023.wing import wing_linearization

    c = certify(wing_box, 80.0, 3e5, WB, q_lo=WORKING_RANGE.q_lo, q_hi=WORKING_RANGE.q_hi)
    assert not c.certified and c.counterexample
    z = 0.5 * (np.array(c.failing.lo) + np.array(c.failing.hi))
    assert abs(z[1]) > np.deg2rad(45)
    from mpadrc_gouvea2023.plant.params import get_parameter_set
    from mpadrc_gouvea2023.plant.wing import WingModel

    base = get_parameter_set("gouvea2023-sim1")
    w = WingModel(base.with_changes(wing_mass_kg=z[3], chord_m=z[4], span_m=z[5]))
    lin = wing_linearization(w, z[:3])
    loop = closed_loop(as_linearization(lin.B), mp_adrc(80.0, 3e5, WB, n=3))
    assert not loop.stable


def test_small_range_certified_and_every_proved_point_is_stable():
    """Near the hold point the certificate succeeds; random points of the range have stable exact loops
    (A1 = A0 = 0 part) and eigenvalues in K."""
    enc = wing_inertia_enclosure("sim1")
    lo, hi = np.array([-0.05, -0.05, 0.0]), np.array([0.05, 0.05, 0.0])
    c = certify(enc, 80.0, 3e5, WB, q_lo=lo, q_hi=hi, max_cells=4000)
    assert c.certified and c.rigorous and c.n_cells >= 1
    rng = np.random.default_rng(9)
    K = stability_region(80.0, 3e5)
    w = wing_model("sim1")
    for q in lo + (hi - lo) * rng.uniform(size=(15, 3)):
        B = np.linalg.inv(w.inertia(q))
        assert np.all(K.contains(np.linalg.eigvals(B @ np.diag(WB))))


def test_gershgorin_only_mode_is_the_papers_terms():
    enc = wing_inertia_enclosure("sim1")
    c = certify(enc, 80.0, 3e5, WB, q_lo=[-0.01, -0.01, 0.0], q_hi=[0.01, 0.01, 0.0], weyl=False, max_cells=500)
    assert c.certified and set(c.proved_by) <= {"rows", "columns", "rows of D^-1 B beta0 D"}


def test_protocol_plants():
    """A LinearPlant (constant B): one exact cell; its verdict equals the exact loop's."""
    import mpadrc

    for B, ok in (([[1000.0, 200.0], [100.0, 1500.0]], True), ([[1e6, 0.0], [0.0, 1e3]], False)):
        lp = mpadrc.LinearPlant(A1=np.zeros((2, 2)), A0=np.zeros((2, 2)), B=B)
        enc = plant_enclosure(lp)
        assert isinstance(enc, ConstantInertia)
        c = certify(enc, 80.0, 3e4, 1.0, q_lo=[0.0, 0.0], q_hi=[0.0, 0.0])
        assert c.certified is ok
        assert closed_loop(as_linearization(B), mp_adrc(80.0, 3e4, 1.0, n=2)).stable is ok


def test_two_link_arm_symbolic():
    from mpadrc.plants import arm

    am = arm.symbolic_model()
    names = {v: k for k, v in am.symbols.items()}
    prm = arm.PELICAN
    values = {sym: float(getattr(prm, names[sym])) for sym in am.symbols.values()}
    enc = SymbolicInertia.create(am.M, am.q, values)
    plant = arm.two_link_arm()
    for q in ([0.0, 0.0], [1.0, -2.0]):
        assert np.allclose(enc.inertia(np.array(q)), plant.inertia(q), rtol=1e-12)
    wr = plant.working_range
    Bq = np.linalg.inv(plant.inertia([0.0, 0.0]))
    beta0 = np.diag(500.0 / np.diag(Bq))  # equalize the diagonal of B beta0 at 500 rad/s
    c = certify(enc, 80.0, 3e4, beta0, q_lo=wr.q_lo, q_hi=wr.q_hi, scan=9, max_cells=20000)
    assert c.rigorous
    assert c.certified or c.failing is not None
    if c.certified:
        assert c.scan_unstable == 0


def test_any_protocol_plant_through_inertia_only():
    """A plant known only through inertia(q) gets an estimated (not rigorous) Lipschitz enclosure; on the arm
    it reaches the same verdict as the rigorous symbolic one, and says it is not rigorous."""
    from mpadrc.linear.certificate import SampledLipschitzInertia
    from mpadrc.plants import arm

    plant = arm.two_link_arm()
    enc = plant_enclosure(plant)
    assert isinstance(enc, SampledLipschitzInertia) and not enc.rigorous and enc.symmetric
    Bq = np.linalg.inv(plant.inertia([0.0, 0.0]))
    beta0 = np.diag(500.0 / np.diag(Bq))
    wr = plant.working_range
    c = certify(enc, 80.0, 3e4, beta0, q_lo=wr.q_lo, q_hi=wr.q_hi, max_cells=2000)
    assert c.certified and not c.rigorous and "not rigorous" in c.reason
    # the estimate really bounds sampled variation of M on a cell
    rng = np.random.default_rng(1)
    lo, hi = np.array([0.2, -1.0]), np.array([0.6, -0.5])
    Mc, R, _ = enc.enclose(lo[None], hi[None])
    for q in lo + (hi - lo) * rng.uniform(size=(50, 2)):
        assert np.all(np.abs(plant.inertia(q) - Mc[0]) <= R[0] + 1e-15)
    # a beta0 far too large for the region: a counterexample, found by either enclosure
    c2 = certify(enc, 80.0, 3e4, beta0 * 1e3, q_lo=wr.q_lo, q_hi=wr.q_hi)
    assert c2.counterexample


# ------------------------------------------------------------------------------------------ scope and decision
def test_decision_and_scope_of_a_proved_range():
    enc = wing_inertia_enclosure("sim1")
    c = certify(enc, 80.0, 3e5, WB, q_lo=[-0.05, -0.05, 0.0], q_hi=[0.05, 0.05, 0.0], max_cells=4000)
    assert c.decision.holds and c.certified and c.decision.margin > 0 and not c.include_A
    assert "eig(B(z) beta0) in K(p, omega0) for every z = (alpha, beta, gamma" in c.covers
    assert "at hold points q' = 0, A1 = A0 = 0 dropped" in c.covers and "bounded floating-point steps" in c.covers
    d = c.as_dict()
    assert d["covers"] == c.covers and d["decision"]["status"] == "holds" and d["include_A"] is False


def test_table2_decision_fails_with_the_counterexample_point(wing_box):
    """The witness is the centre point, its B and an eigenvalue proved outside K; an independent 40-digit
    check (tests/linear/test_bset.py's reference) finds the exact loop there unstable."""
    from mpadrc_gouvea2023.plant.wing import WORKING_RANGE
    from tests.linear.test_bset import mp_max_real

    c = certify(wing_box, 80.0, 3e4, 5000.0, q_lo=WORKING_RANGE.q_lo, q_hi=WORKING_RANGE.q_hi)
    assert c.decision.fails and c.counterexample
    w = c.decision.witness
    assert set(w["point"]) == set(c.names) and "eigenvalue" in w
    assert mp_max_real(np.array(w["B"]), 5000.0 * np.eye(3), 80.0, 3e4) > 1e5
    d = json.loads(json.dumps(c.as_dict(), allow_nan=False))  # plain JSON, the failing cell's dB (nan) as null
    assert d["decision"]["status"] == "fails" and d["failing_cell"]["dB"] is None


def test_estimated_enclosure_never_holds():
    from mpadrc.plants import arm

    plant = arm.two_link_arm()
    Bq = np.linalg.inv(plant.inertia([0.0, 0.0]))
    c = certify(
        plant_enclosure(plant),
        80.0,
        3e4,
        np.diag(500.0 / np.diag(Bq)),
        q_lo=[-0.1, -0.1],
        q_hi=[0.1, 0.1],
        max_cells=200,
    )
    assert c.certified and not c.rigorous and c.decision.inconclusive and "not rigorous" in c.covers


# ------------------------------------------------------------------------------------------ A1, A0 per cell
def _arm_enclosure():
    from mpadrc.plants import arm

    am = arm.symbolic_model()
    names = {v: k for k, v in am.symbols.items()}
    values = {sym: float(getattr(arm.PELICAN, names[sym])) for sym in am.symbols.values()}
    return SymbolicInertia.create(am.M, am.q, values, potential=am.V), arm.two_link_arm()


def test_stiffness_enclosure_bounds_the_plants_A0_and_A1_is_zero_at_hold():
    enc, plant = _arm_enclosure()
    rng = np.random.default_rng(8)
    lo, hi = np.array([0.1, -0.6]), np.array([0.5, -0.2])
    Mc, R, _ = enc.enclose(lo[None], hi[None])
    Bc = np.linalg.inv(Mc[0])
    E = np.abs(Bc) @ R[0] @ np.abs(Bc) * 2 + 1e-9  # loose: the certificate's own bound is tested above
    S = enc.enclose_stiffness(lo[None], hi[None])[0]
    A0b = (np.abs(Bc) + E) @ S
    for q in lo + (hi - lo) * rng.uniform(size=(20, 2)):
        lin = plant.linearize(q)  # complex-step Jacobians of the generated code, at the holding torque
        assert np.all(np.abs(lin.A0) <= A0b) and not np.any(lin.A1)


def test_include_A_on_the_arm_near_a_hold_point_agrees_with_the_exact_loop():
    """include_A proves the loop *with* A0 (gravity stiffness) over a small box around q = (0.3, -0.2); the
    exact hold-point loops at sampled points (the plant's own linearization) are stable, and the corrected
    theorem at them agrees."""
    from mpadrc.linear import corrected_theorem1

    enc, plant = _arm_enclosure()
    q0 = np.array([0.3, -0.2])
    Bq = np.linalg.inv(plant.inertia([0.0, 0.0]))
    beta0 = np.diag(500.0 / np.diag(Bq))
    c = certify(enc, 80.0, 3e4, beta0, q_lo=q0 - 0.3, q_hi=q0 + 0.3, include_A=True, max_cells=60)
    assert c.decision.holds and c.include_A and set(c.proved_by) == {"small gain"}
    assert "including the A1, A0 terms at hold points (small gain per cell" in c.covers
    rng = np.random.default_rng(2)
    for q in q0 - 0.3 + 0.6 * rng.uniform(size=(6, 2)):
        lin = plant.linearize(q)
        assert closed_loop(lin, mp_adrc(80.0, 3e4, beta0, n=2)).stable
        assert corrected_theorem1(lin, 80.0, 3e4, beta0).eigenvalues_in_region


def test_include_A_linear_plant_and_refusals():
    import mpadrc

    B = [[1000.0, 200.0], [100.0, 1500.0]]
    lp = mpadrc.LinearPlant(A1=[[2.0, 0.0], [0.0, 1.0]], A0=[[30.0, 5.0], [0.0, 20.0]], B=B)
    c = certify(plant_enclosure(lp), 80.0, 3e4, 1.0, q_lo=[0.0, 0.0], q_hi=[0.0, 0.0], include_A=True)
    assert c.decision.holds and c.proved_by == {"small gain": 1}
    assert closed_loop(as_linearization(lp), mp_adrc(80.0, 3e4, 1.0, n=2)).stable
    wing_enc = wing_inertia_enclosure("sim1")  # the wing's enclosure carries its potential (A0 = B dN/dq)
    no_potential = dataclasses.replace(wing_enc, stiffness=None)
    with pytest.raises(InputError, match="potential"):
        certify(no_potential, 80.0, 3e5, WB, q_lo=[0, 0, 0], q_hi=[0, 0, 0], include_A=True)
    at_rest = certify(wing_enc, 80.0, 3e5, WB, q_lo=[0, 0, 0], q_hi=[0, 0, 0], include_A=True)
    assert not at_rest.decision.fails  # a point cell: the small gain of the hold point, never a false failure
    with pytest.raises(InputError, match="A0, A1"):
        certify(
            ConstantInertia(M=np.eye(2), names=("a", "b")), 80.0, 3e4, 1.0, q_lo=[0, 0], q_hi=[0, 0], include_A=True
        )
    # without A the default scope and numbers are today's: one exact cell, proved by a disc family
    c0 = certify(plant_enclosure(lp), 80.0, 3e4, 1.0, q_lo=[0.0, 0.0], q_hi=[0.0, 0.0])
    assert c0.decision.holds and c0.n_cells == 1 and "small gain" not in c0.proved_by


def test_include_A_rigid_body_without_potential():
    """The rigid body has no potential (A0 = 0) and A1 = 0 at q' = 0: include_A bounds B - B_c alone; the plant's
    own hold-point linearizations at sampled points have A0 = A1 = 0 and stable loops."""
    from mpadrc.plants import rigid_body as rb

    m = rb.symbolic_model()
    names = {v: k for k, v in m.symbols.items()}
    enc = SymbolicInertia.create(
        m.M, m.q, {s: float(getattr(rb.APOLLO, names[s])) for s in m.symbols.values()}, potential=0
    )
    beta0 = np.diag(500.0 / np.diag(np.linalg.inv(enc.inertia(np.zeros(3)))))
    lo, hi = -0.1 * np.ones(3), 0.1 * np.ones(3)
    c = certify(enc, 80.0, 3e4, beta0, q_lo=lo, q_hi=hi, include_A=True, max_cells=100)
    assert c.decision.holds and set(c.proved_by) == {"small gain"}
    plant = rb.rigid_body()
    for q in lo + (hi - lo) * np.random.default_rng(6).uniform(size=(4, 3)):
        lin = plant.linearize(q)
        assert np.allclose(lin.A0, 0, atol=1e-9) and np.allclose(lin.A1, 0, atol=1e-9)
        assert closed_loop(lin, mp_adrc(80.0, 3e4, beta0, n=3)).stable
