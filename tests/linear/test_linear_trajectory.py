"""sweep_trajectory: the batched sweep along a reference equals the per-point public API."""

from __future__ import annotations

import numpy as np

from mpadrc.controllers import mp_adrc
from mpadrc.linear import as_linearization, closed_loop, theorem1
from mpadrc_gouvea2023.plant import WingModel, default_flapping
from mpadrc_gouvea2023.wing import sweep_trajectory, wing_linearization


def test_trajectory_sweep_matches_pointwise_exact_loops():
    wing = WingModel.from_set("gouvea2023-sim1")
    t = np.linspace(0.0, 0.25, 9)  # one flapping period at 4 Hz
    sig = default_flapping().evaluate(t)
    beta0 = [2.42, 2.32, 0.094]
    sweep = sweep_trajectory(wing, 80.0, 3e5, beta0, t=t, q=sig.r, qd=sig.r_dot, qdd=sig.r_ddot)
    assert sweep.points.shape == (9, 4) and sweep.point_names == ("t", "alpha", "beta", "gamma")
    max_re = []
    holds = []
    for i in range(t.size):
        lin = wing_linearization(wing, sig.r[i], sig.r_dot[i], sig.r_ddot[i])
        loop = closed_loop(as_linearization(lin), mp_adrc(80.0, 3e5, beta0))
        max_re.append(loop.max_real_part)
        holds.append(theorem1(lin.B, 80.0, 3e5, beta0, A1=lin.A1, A0=lin.A0).holds)
    # the rate-dependent terms (Coriolis, computed torque) make A1 nonzero along the trajectory
    assert np.max(np.abs(wing_linearization(wing, sig.r[2], sig.r_dot[2], sig.r_ddot[2]).A1)) > 0.0
    worst = sweep.worst["exact_stability"]
    np.testing.assert_allclose(-worst.margin, max(max_re), rtol=1e-6)
    assert worst.index == int(np.argmax(max_re))
    assert sweep.stable_everywhere == (max(max_re) < 0.0)
    assert sweep.theorem_holds_everywhere == all(holds)
