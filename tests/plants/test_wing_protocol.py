"""The wing as a plant of the protocol: its contract kernel is the existing kernel, to the bit."""

from __future__ import annotations

import numpy as np
import pytest

import mpadrc
from mpadrc.plants.protocol import Plant
from mpadrc_gouvea2023.plant.kernels import wing_acceleration


@pytest.mark.parametrize("variant", ["derived", "appendix-a"])
@pytest.mark.parametrize("aero", [True, False])
def test_contract_accel_is_wing_acceleration(variant, aero):
    wing = mpadrc.plant("wing", "sim1", variant=variant)
    if not aero:
        wing = wing.without_aero()
    k = wing.kernel()
    ka = wing.kernel_args()
    assert k.n == 3 and k.n_wind == 3 and k.compiled and k.label == f"wing gouvea2023-sim1 ({variant})"
    np.testing.assert_array_equal(k.prm[:7], ka.prm)
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = rng.uniform(-1.3, 1.3, 3)
        qd, tau, wind = rng.normal(0, 5, 3), rng.normal(0, 0.05, 3), rng.normal(0, 3, 3)
        new, old = np.empty(3), np.empty(3)
        assert k.accel(q, qd, tau, 0.0, wind, k.prm, new) == 0
        wing_acceleration(q, qd, tau, wind, ka.prm, ka.gl_x, ka.gl_w, ka.variant, old)
        np.testing.assert_array_equal(new, old)
        np.testing.assert_allclose(new, wing.acceleration(q, qd, tau, wind=wind), rtol=1e-15, atol=0)


def test_contract_status_and_computed_torque():
    wing = mpadrc.plant("wing", "sim2")
    k = wing.kernel()
    out = np.empty(3)
    assert k.accel(np.array([0.0, np.pi / 2, 0.0]), np.zeros(3), np.zeros(3), 0.0, np.zeros(3), k.prm, out) == 3
    still = wing.without_aero().kernel()
    rng = np.random.default_rng(8)
    for _ in range(10):
        q, qd, tau = rng.uniform(-1, 1, 3), rng.normal(0, 3, 3), rng.normal(0, 0.1, 3)
        still.accel(q, qd, tau, 0.0, np.zeros(3), still.prm, out)
        ct = np.empty(3)
        k.computed_torque(q, qd, out, 0.0, k.prm, ct)
        np.testing.assert_allclose(ct, tau, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(wing.computed_torque(q, qd, out), tau, rtol=1e-10, atol=1e-12)


def test_wing_protocol_attributes_and_linearize():
    wing = mpadrc.plant("wing")
    assert isinstance(wing, Plant)
    assert wing.n == 3 and wing.axis_names == ("alpha", "beta", "gamma") and wing.params_name == "gouvea2023-sim1"
    wr = wing.working_range
    np.testing.assert_allclose(wr.q_hi, [np.pi, np.deg2rad(80.0), np.pi / 2])
    np.testing.assert_allclose(wr.q_lo, -wr.q_hi)
    q, qd, wind = np.array([0.2, 0.3, -0.1]), np.array([0.5, 0.0, 0.2]), np.array([1.0, 0.0, 2.0])
    lin = wing.linearize(q, qd, wind=wind)  # tau=None: the holding torque
    np.testing.assert_allclose(lin.xdd0, 0.0, atol=1e-10)
    old = wing.linearization(q, qd, lin.tau0, wind)
    np.testing.assert_array_equal(lin.A0, old.A0)
    assert lin.ss().output_labels == ["alpha", "beta", "gamma"]
    # external torque is the aerodynamics; the former positional wind still works
    np.testing.assert_array_equal(wing.external(q, qd, 0.0, wind), wing.aero_torque(q, qd, wind))
    np.testing.assert_array_equal(
        wing.acceleration(q, qd, np.zeros(3), wind), wing.acceleration(q, qd, np.zeros(3), 0.0, wind)
    )


def test_every_plant_follows_the_protocol():
    plants = [mpadrc.plant(name) for name in mpadrc.plants.available()]
    plants.append(mpadrc.LinearPlant(A1=np.eye(2), A0=np.eye(2), B=np.eye(2)))
    for p in plants:
        assert isinstance(p, Plant), p
        assert len(p.axis_names) == p.n == len(p.axis_units) == p.working_range.n
        k = p.kernel()
        q = p.working_range.grid(2)[0] * 0.5
        out = np.empty(p.n)
        assert k.accel(q, np.zeros(p.n), np.zeros(p.n), 0.0, np.zeros(k.n_wind), k.prm, out) == 0
        np.testing.assert_allclose(out, p.acceleration(q, np.zeros(p.n), np.zeros(p.n)), rtol=1e-12, atol=1e-12)


def test_with_params_changes_the_wing_and_nothing_else():
    wing = mpadrc.plant("wing", "sim1", variant="appendix-a")
    heavy = wing.with_params(wing_mass_kg=2 * wing.params.wing_mass_kg)
    assert heavy.variant == "appendix-a" and heavy.parameter_values()["chord_m"] == wing.params.chord_m
    q = np.array([0.1, 0.2, 0.3])
    np.testing.assert_allclose(heavy.inertia(q), 2 * wing.inertia(q), rtol=1e-14)  # M is linear in m
    with pytest.raises(ValueError, match="unknown parameter"):
        wing.with_params(mass=1.0)


@pytest.mark.parametrize("variant", ["derived", "appendix-a"])
def test_contract_computed_torque_is_eq76(variant):
    """The kernel's computed torque (the engine's PD feed-forward) is Eq. (76), M(r) r'' + C(r, r') r' + N(r),
    evaluated from the numpy model (a second form of the same terms); the old engine's own feed-forward
    was checked equal to it bit for bit before that code was removed."""
    wing = mpadrc.plant("wing", "sim1", variant=variant)
    k = wing.kernel()
    rng = np.random.default_rng(21)
    for _ in range(10):
        r, rd, rdd = rng.uniform(-1, 1, 3), rng.normal(0, 5, 3), rng.normal(0, 50, 3)
        got = np.empty(3)
        k.computed_torque(r, rd, rdd, 0.0, k.prm, got)
        M, C, N = wing.inertia(r), wing.coriolis(r, rd), wing.gravity(r)
        want = M @ rdd + C @ rd + N
        scale = np.abs(M) @ np.abs(rdd) + np.abs(C) @ np.abs(rd) + np.abs(N)
        assert np.all(np.abs(got - want) <= 1e-13 * scale)
