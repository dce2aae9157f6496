"""Margins (mpadrc.linear.margins): textbook closed forms, disk <= loop-at-a-time, eigenvalue checks."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from mpadrc.controllers import augmented_pd, mp_adrc
from mpadrc.linear import actuator_margins, broken_loop, closed_loop, loop_margins
from mpadrc.linear.margins import BrokenLoop, disk_margin_from_alpha, multiloop_disk_margin, siso_margins


def test_textbook_third_order_loop():
    # L = 2 / (s (s+1) (s+2)): phase crossover at w = sqrt(2) with |L| = 2/6, so GM = 3 (e.g. Ogata,
    # Modern Control Engineering, Routh: K < 6); PM from |L(j wc)| = 1, wc^2 (wc^2+1)(wc^2+4) = 4.
    sys = control.ss(control.tf([2.0], [1.0, 3.0, 2.0, 0.0]))
    m = siso_margins(sys.A, sys.B, sys.C, sys.D)
    assert m.gain_margin_upper == pytest.approx(3.0, rel=1e-9)
    assert m.omega_gain_margin_upper == pytest.approx(math.sqrt(2.0), rel=1e-9)
    wc = math.sqrt(np.max(np.roots([1.0, 5.0, 4.0, -4.0]).real))
    pm = 180.0 - 90.0 - math.degrees(math.atan(wc) + math.atan(wc / 2.0))
    assert m.omega_phase_margin == pytest.approx(wc, rel=1e-9)
    assert m.phase_margin_deg == pytest.approx(pm, rel=1e-9)
    assert m.delay_margin_s == pytest.approx(math.radians(pm) / wc, rel=1e-9)
    # the disk margin's gain range is inside the classical one
    assert m.disk.gain_high <= m.gain_margin_upper and m.disk.phase_deg <= m.phase_margin_deg


def test_integrator_loop_disk_margin_closed_form():
    # L = a/s: S - 1/2 = (s - a) / (2 (s + a)), |.| = 1/2 for all w, so alpha = 2: GM [0, inf], PM 90 deg
    # (Seiler, Packard & Gahinet 2020, IEEE CSM 40(5), the first example); classical PM 90 deg at w = a.
    a = 3.0
    m = siso_margins(np.array([[0.0]]), np.array([[1.0]]), np.array([[a]]), omega=np.geomspace(1e-3, 1e3, 500))
    assert m.disk.alpha == pytest.approx(2.0, rel=1e-9)
    assert m.phase_margin_deg == pytest.approx(90.0, rel=1e-9) and m.omega_phase_margin == pytest.approx(a)
    assert math.isinf(m.gain_margin_upper) and m.gain_margin_lower == 0.0
    d = disk_margin_from_alpha(0.5)
    assert (d.gain_low, d.gain_high) == pytest.approx((1.5 / 2.5, 2.5 / 1.5))
    assert d.phase_deg == pytest.approx(math.degrees(2 * math.atan(0.25)))


def test_spinning_satellite_multiloop_much_smaller_than_loop_at_a_time():
    # Doyle's spinning satellite (a = 10, K = I): each loop alone is l = 1/s (alpha = 2, GM inf, PM 90 deg),
    # the multiloop disk margin is GM [0.905, 1.105], PM 5.71 deg (MathWorks example "MIMO Stability Margins
    # for Spinning Satellite", after Seiler et al. 2020).
    a = 10.0
    bl = BrokenLoop(A=np.array([[0.0, a], [-a, 0.0]]), B=np.eye(2), C=-np.array([[1.0, a], [-a, 1.0]]), n=2)
    m = loop_margins(bl, np.geomspace(1e-3, 1e3, 1500))
    for lp in m.loops:
        assert lp.disk.alpha == pytest.approx(2.0, rel=1e-6)
        assert lp.phase_margin_deg == pytest.approx(90.0, rel=1e-6) and math.isinf(lp.gain_margin_upper)
    s = m.multiloop.structured
    assert s.gain_low == pytest.approx(0.905, abs=1e-3) and s.gain_high == pytest.approx(1.105, abs=1e-3)
    assert s.phase_deg == pytest.approx(5.71, abs=0.01)
    assert m.multiloop.unstructured.alpha <= s.alpha + 1e-12
    # the guarantee holds: every pair of gains inside the disk's range is stable ...
    for g1 in (s.gain_low * 1.001, 1.0, s.gain_high * 0.999):
        for g2 in (s.gain_low * 1.001, 1.0, s.gain_high * 0.999):
            assert np.max(np.linalg.eigvals(bl.closed([g1, g2])).real) < 0
    # ... and a pair just outside it (1.1, 0.9) destabilizes, though each loop alone has infinite GM
    assert np.max(np.linalg.eigvals(bl.closed([1.11, 0.89])).real) > 0


# wing_plant: the Sim 1 wing held at (0.1, 0.2, 0.05) rad and its plant matrices (tests/conftest.py)
@pytest.mark.parametrize("k", [300.0, 1e4])
def test_mp_adrc_margins_on_the_wing(wing_plant, k):
    lin, P = wing_plant
    c = mp_adrc(80.0, 3e4, k / np.diag(lin.B))
    bl = broken_loop(P, c)
    assert np.allclose(bl.closed(), closed_loop(P, c).A)
    m = actuator_margins(P, c, mu_points=60)
    assert m.stable
    for i, lp in enumerate(m.loops):
        # disk margins no larger than the loop-at-a-time margins
        assert m.multiloop.structured.alpha <= lp.disk.alpha + 1e-12
        assert lp.disk.gain_high <= lp.gain_margin_upper and lp.disk.gain_low >= lp.gain_margin_lower
        assert lp.disk.phase_deg <= lp.phase_margin_deg + 1e-9
        # the classical gain margin is where the eigenvalues cross (loop i scaled, others nominal)
        for g, sign in ((lp.gain_margin_upper, 1.0), (lp.gain_margin_lower, -1.0)):
            if 0 < g < math.inf:
                gains = np.ones(3)
                gains[i] = g * (1 - sign * 1e-3)
                assert np.max(np.linalg.eigvals(bl.closed(gains)).real) < 0
                gains[i] = g * (1 + sign * 1e-3)
                assert np.max(np.linalg.eigvals(bl.closed(gains)).real) > 0
    assert m.multiloop.unstructured.alpha <= m.multiloop.structured.alpha + 1e-12
    # loop_margins clamps the multiloop margin to the loop-at-a-time ones, so check mu itself, unclamped:
    w = m.multiloop.omega
    raw = multiloop_disk_margin(bl.L(w), w, mu_points=60, L_fn=bl.L)
    assert raw.structured.alpha <= min(lp.disk.alpha for lp in m.loops) * (1 + 1e-3)
    # and the guarantee the margin makes: every simultaneous gain change inside the disk's range is stable
    s = raw.structured
    for corner in np.array(np.meshgrid(*[[s.gain_low * 1.01, s.gain_high * 0.99]] * 3)).T.reshape(-1, 3):
        assert np.max(np.linalg.eigvals(bl.closed(corner)).real) < 0, corner


def test_pd_margins_and_summary(wing_plant):
    _, P = wing_plant
    m = actuator_margins(P, augmented_pd(4096.0, 89.6, 1e-3, n=3), mu_points=40)
    assert m.stable
    d = m.summary()
    assert len(d["loops"]) == 3 and d["multiloop_disk_alpha"] <= min(x["disk_alpha"] for x in d["loops"])
