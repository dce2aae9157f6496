"""float32 against double for the exported realizations: the innovation form keeps the slow closed-loop modes.

The measured tolerance (docs/hardware.md, section 4): with the controller's coefficients rounded to float32, the
sampled loop's slowest decay -ln(rho)/Ts moves by at most 0.1 % in the innovation form for the design-space
proposals and the workbench gains from 0.2 us to 20 us (the delta and direct forms: up to 140 %, unstable at
0.2 and 2 us), and the loop stays stable.
"""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc.controllers import ladrc, mp_adrc
from mpadrc.errors import InputError
from mpadrc.export import delta_form, innovation_form
from mpadrc.export.wordlength import quantization_shift
from mpadrc.linear.loop import as_linearization
from mpadrc_gouvea2023.plant.wing import WingModel

WING = WingModel.from_set("gouvea2023-sim1")
WORKBENCH = (80.0, 3e5, [2.42, 2.32, 0.094])  # paper/sim1.toml, [controllers.mp-adrc-workbench]
PROPOSAL_1US = (750.0, 2.5e5, [6.7650315596261414, 6.503041871554372, 0.26198968807176815])  # study, 1 us, rank 0


def _p0():
    lin = WING.linearize(np.zeros(3))
    return as_linearization(lin.B, A1=lin.A1, A0=lin.A0)


@pytest.mark.parametrize("Ts", [1e-6, 2e-4, 1e-2])
def test_innovation_form_is_the_delta_form(Ts):
    """Delta0 + G E = Delta and G beta0 = Bd[:, y] = -Bd[:, r]: the same map, to round-off."""
    ctrl = mp_adrc(*WORKBENCH)
    f, d = innovation_form(ctrl, Ts), delta_form(ctrl, Ts)
    e = f.as_delta()
    np.testing.assert_allclose(e.Delta, d.Delta, rtol=0, atol=1e-13 * np.abs(d.Delta).max())
    np.testing.assert_allclose(e.Bd, d.Bd, rtol=0, atol=1e-13 * np.abs(d.Bd).max())
    assert set(np.unique(f.E)) <= {-1.0, 0.0, 1.0}  # the innovation's state part is exact in any precision


def test_innovation_form_is_mp_adrc_only():
    with pytest.raises(InputError, match="innovation form"):
        innovation_form(ladrc(np.eye(3), 3e3, omega_c=60.0), 1e-4)


@pytest.mark.parametrize(
    "gains, Ts", [(WORKBENCH, 2e-7), (WORKBENCH, 1e-6), (WORKBENCH, 2e-6), (WORKBENCH, 1e-5), (PROPOSAL_1US, 1e-6)]
)
def test_float32_innovation_within_tolerance(gains, Ts):
    P0 = _p0()
    ctrl = mp_adrc(*gains)
    qi = quantization_shift(P0, ctrl, Ts, "innovation")
    qd = quantization_shift(P0, ctrl, Ts, "delta")
    assert qi.rho_double < 1.0 and qi.stable_float
    assert qi.decay_shift <= 1e-3, qi
    assert qi.rho_double == qd.rho_double
    # not vacuous: the delta form of the same design moves the decay by more than 1 % (or loses stability)
    assert (not qd.stable_float) or qd.decay_shift > 1e-2


def test_workbench_delta_form_loses_stability_at_0_2_us():
    """The finding the innovation form fixes: Bd rounded separately from Delta destabilizes the workbench loop."""
    q = quantization_shift(_p0(), mp_adrc(*WORKBENCH), 2e-7, "delta")
    assert q.rho_double < 1.0 and not q.stable_float
