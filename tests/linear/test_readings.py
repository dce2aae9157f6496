"""Readings of Table 2 (mpadrc_gouvea2023.readings): the derivations behind each mapping, checked on the exact loop."""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc.controllers import mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear import as_linearization, closed_loop
from mpadrc.linear.tuning import siso_window
from mpadrc_gouvea2023.readings import (
    TABLE2,
    Reading,
    pd_modes,
    premise_failure,
    table2_readings,
    table2_readings_defs,
)
from mpadrc_gouvea2023.wing import wing_linearization, wing_model


@pytest.fixture(scope="module")
def off_rest():
    # a hold point away from rest, so that B is not diagonal and A0 (gravity) is not zero
    w = wing_model("sim1")
    return w, wing_linearization(w, np.array([0.3, 0.4, -0.2]))


def _mr(B, A1, A0, p, w0, beta0):
    return closed_loop(as_linearization(B, A1=A1, A0=A0), mp_adrc(p, w0, beta0, n=B.shape[0])).max_real_part


def test_loop_sees_only_B_times_beta0(off_rest):
    # beta0 sits at MP-ADRC's input (Z = beta0 E + tau_f, Eq. 27), so (B, beta0 = k B^-1) and (I, k) are one loop
    _, lin = off_rest
    Binv = np.linalg.inv(lin.B)
    for k in (300.0, 5000.0):
        a = _mr(lin.B, lin.A1, lin.A0, 80.0, 3e4, k * Binv)
        b = _mr(np.eye(3), lin.A1, lin.A0, 80.0, 3e4, k)
        assert a == pytest.approx(b, rel=1e-7, abs=1e-6)
    # and a unit change that scales B by f is the SI loop with beta0 f
    for f in (1e-4, 1e-3):
        assert _mr(f * lin.B, lin.A1, lin.A0, 80.0, 3e4, 5000.0) == pytest.approx(
            _mr(lin.B, lin.A1, lin.A0, 80.0, 3e4, 5000.0 * f), rel=1e-7, abs=1e-6
        )


def test_time_in_ms_maps_to_si_by_scaling_every_rate(off_rest):
    # the ms-frame loop (p, omega0 in 1/ms, beta0 in kg m^2/ms, A1 in 1/ms, A0 in 1/ms^2) has poles in 1/ms;
    # the SI loop of the reading must have exactly 1e3 times those poles
    _, lin = off_rest
    ms = closed_loop(as_linearization(lin.B, A1=lin.A1 * 1e-3, A0=lin.A0 * 1e-6), mp_adrc(80.0, 3e4, 5000.0, n=3))
    r = {x.id: x for x in table2_readings_defs(wing_model("sim1").inertia(np.zeros(3)))}["time-ms"]
    si = closed_loop(as_linearization(lin), mp_adrc(r.p, r.omega0, r.beta0, n=3))
    assert si.max_real_part == pytest.approx(1e3 * ms.max_real_part, rel=1e-6)


def test_pd_modes_closed_forms():
    M = wing_model("sim1").inertia(np.zeros(3))
    B = np.linalg.inv(M)
    # unit-inertia reading: K M(0) on the wing at rest is s^2 + 89.6 s + 4096 on every axis: 64 rad/s, zeta 0.7
    wn, z = pd_modes(B, 4096.0 * M, 89.6 * M)
    assert wn == pytest.approx([64.0] * 3, rel=1e-9) and z == pytest.approx([0.7] * 3, rel=1e-9)
    # as printed (scalars): omega_n = sqrt(Kp b_i), zeta = Kv sqrt(b_i) / (2 sqrt(Kp)), b_i = 1/m_ii at rest
    wn, z = pd_modes(B, 4096.0, 89.6)
    b = np.sort(1.0 / np.diag(M))
    assert wn == pytest.approx(np.sqrt(4096.0 * b), rel=1e-9)
    assert z == pytest.approx(89.6 * np.sqrt(b) / (2.0 * 64.0), rel=1e-9)
    # the pole path agrees with the decoupled closed form on an underdamped case (different Kp, Kv matrices)
    wn2, z2 = pd_modes(np.eye(2), np.diag([4.0, 9.0]), np.diag([1.2, 0.6]))
    assert sorted(set(np.round(wn2, 9))) == pytest.approx([2.0, 3.0])
    assert sorted(set(np.round(z2, 9))) == pytest.approx([0.1, 0.3])


def test_premise_failure_against_the_window():
    # for p << omega0 the window's upper edge is about 0.878 omega0; Table 2's loop gains on the Sim 1 wing at rest
    # are 5000 / m_ii, hundreds to thousands of times that edge
    lo, hi = siso_window(80.0, 3e4)
    assert hi / 3e4 == pytest.approx(0.878, abs=1e-3)
    M = wing_model("sim1").inertia(np.zeros(3))
    pf = premise_failure(np.linalg.inv(M), TABLE2.p, TABLE2.omega0, TABLE2.beta0)
    assert pf.k == pytest.approx(np.sort(5000.0 / np.diag(M)), rel=1e-9)  # B is diagonal at rest
    assert pf.factors == pytest.approx(np.array(pf.k) / hi)
    assert 100.0 < pf.factors[0] < 1000.0 and pf.factors[-1] > 1000.0


def test_readings_on_small_grids_agree_with_the_exact_loop():
    wings = {"sim1": wing_model("sim1"), "sim2": wing_model("sim2")}
    env = (np.array([0.0, 1.0]), np.array([0.0, 0.6]), np.array([0.0]))
    res = {r.reading.id: r for r in table2_readings(wings, "sim1", envelope=env)}
    # every reading's rightmost pole at q0 equals the exact loop built directly
    for rid in ("printed", "unit-gain-plant", "units-cm", "omega0-3e+08"):
        r = res[rid].reading
        for ws in res[rid].wings:
            lin = wing_linearization(wings[ws.wing], np.zeros(3))
            assert ws.max_real_part_q0 == pytest.approx(_mr(lin.B, lin.A1, lin.A0, r.p, r.omega0, r.beta0), rel=1e-6)
    assert not res["printed"].stable_at_q0 and not res["printed"].coherent
    assert res["beta0-B-inverse"].stable_everywhere  # loop gain 5000 I inside the window
    assert res["beta0-B-inverse"].reading.text_consistent == "no"
    u = res["unit-gain-plant"]
    assert all(abs(x) == pytest.approx(5000.0) for x in u.wings[0].loop_gain_q0)  # the design point
    assert u.pd_omega_n == pytest.approx((64.0, 64.0)) and u.pd_zeta == pytest.approx((0.7, 0.7))
    assert u.stable_at_q0
    # a p typo cannot help: the upper edge stays near 0.878 omega0 while the loop gains are 6.8e6..1.7e8
    for rid in ("p-8", "p-800"):
        assert not res[rid].stable_at_q0
        assert res[rid].window[1] < 3e4


def test_reading_validation():
    with pytest.raises(InputError, match="exactly one of"):
        Reading("x", "x", 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, "", "", "yes")
    with pytest.raises(InputError, match="text_consistent"):
        Reading("x", "x", 1.0, 1.0, 1.0, None, 1.0, 1.0, "", "", "maybe")
    with pytest.raises(InputError, match="design"):
        table2_readings({"sim1": wing_model("sim1")}, "sim9")
