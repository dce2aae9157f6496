"""Table 2 on the Table 1 wings: what the exact computation says, pinned with its derivation.

Derivation.  At the hold point q = 0 (qd = 0, torque = N(q)) the wing's B = M(q)^-1 is diagonal,
b = (1352.1, 1406.6, 34913.6) for Sim 1 (gamma: the plate's small chord-wise inertia m C^2/12),
A1 = 0 (no aerodynamic damping at zero flow) and A0 only couples alpha and gamma (gravity).  With
beta0 = 5000 I the loop gains k_i = b_i beta0 are ~7e6 .. 1.7e8, and for each axis the SISO
loop s^3 (s+w0)^3 + k w0^3 (s+p)^2 is stable only for k in (k_lo, k_hi) = w0 (0.001355, 0.8778)
(Routh-Hurwitz, tests/linear/test_linear_closed_loop.py), i.e. k < 2.6e4: the exact loop is unstable,
with the rightmost poles those of the gamma axis (A0 ~ 1e3 moves them by < 1e-9 relative).
The stability window in a scalar beta0 is (k_lo/b_min, k_hi/b_max), the lower edge moved slightly
by the A0 coupling.  Every Theorem 1 condition holds (ratios 8e4 .. 8e5 >> 10): the theorem's
conditions justify the approximations (54) -> (57) but do not imply stability of the true loop.
"""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc.linear import stability_window, verdict
from mpadrc_gouvea2023.wing import sweep_envelope, sweep_parameter_box, wing_linearization, wing_model

P_, W0, BETA0 = 80.0, 3e4, 5000.0


def siso_roots(k):
    pi, kap = P_ / W0, k / W0
    return np.roots([1, 3, 3, 1, kap, 2 * pi * kap, pi * pi * kap]) * W0


def routh_k():
    pi = P_ / W0
    r = np.sort(np.roots([2 * (3 - 2 * pi) ** 2, 27 * pi**3 - 90 * pi**2 + 87 * pi - 16, 8 * pi]))
    return r[0] * W0, min(r[1], 8 / (9 - 6 * pi)) * W0


@pytest.mark.parametrize("name", ["sim1", "sim2"])
def test_table2_exact_loop_is_unstable_although_theorem1_holds(name):
    lin = wing_linearization(wing_model(name), np.zeros(3))
    b = np.diag(lin.B)
    assert np.count_nonzero(lin.B - np.diag(b)) == 0 and np.all(lin.A1 == 0)
    v = verdict(lin.B, P_, W0, BETA0, A1=lin.A1, A0=lin.A0)
    assert v.theorem_holds
    assert not v.exact.stable
    want = siso_roots(b.max() * BETA0)
    assert v.exact.max_real_part == pytest.approx(want.real.max(), rel=1e-6)
    assert v.exact.eig.max_real_part_error < 1e-6 * v.exact.max_real_part
    # the paper's approximations all claim stability: only the exact polynomial does not
    assert all(v.polynomials[f].stable for f in ("eq54", "eq55", "eq56", "eq57"))
    assert not v.polynomials["exact"].stable
    klo, khi = routh_k()
    ((lo, hi),) = stability_window(lin.B, P_, W0, A1=lin.A1, A0=lin.A0).intervals
    assert hi == pytest.approx(khi / b.max(), rel=1e-6)
    assert lo == pytest.approx(klo / b.min(), rel=1e-3)
    assert not (lo <= BETA0 <= hi)


def test_table2_sim1_pinned_numbers():
    """Sim 1 at q = 0: rightmost poles 1.6305e5 +/- 1.8503e5 j rad/s; window beta0 in (0.03007, 0.7543)."""
    lin = wing_linearization(wing_model("sim1"), np.zeros(3))
    v = verdict(lin.B, P_, W0, BETA0, A1=lin.A1, A0=lin.A0, Ts=1e-5)
    z = v.exact.poles[0]
    assert z.real == pytest.approx(1.63045e5, rel=1e-4) and abs(z.imag) == pytest.approx(1.85032e5, rel=1e-4)
    assert not v.sampled.stable


def test_envelope_and_parameter_box_worst_cases():
    wing = wing_model("sim1")
    s = sweep_envelope(wing, P_, W0, BETA0, alpha=[0.0, 1.0], beta=np.deg2rad([-80.0, 0.0, 80.0]), gamma=[0.0, 0.5])
    assert s.points.shape == (12, 3)
    assert s.theorem_holds_everywhere and not s.stable_everywhere
    worst = s.worst["exact_stability"]
    assert worst.margin == pytest.approx(-np.max(s.batch.max_real_part))
    assert worst.point == tuple(s.points[worst.index])
    box = sweep_parameter_box("sim1", P_, W0, BETA0, percent=10.0)
    assert box.points.shape == (9, 6)
    assert not box.stable_everywhere
    # the worst gamma-axis inertia is the lightest, narrowest plate: m and C at -10 %
    m, C = box.worst["exact_stability"].point[:2]
    assert m == pytest.approx(0.0274 * 0.9) and C == pytest.approx(0.112 * 0.9)
