"""Exact linear analysis of MP-ADRC beside the paper's Theorem 1 (paper Sec. 5.2-5.3, Eq. 44-60).

* :mod:`~mpadrc.linear.eso` — H(s) (Eq. 48), its error transfer (Eq. 47), c0 (Eq. 49).
* :mod:`~mpadrc.linear.polynomial` — P(s) (Eq. 54), its approximations (55)-(57) and the
  exact degree-6 polynomial; roots by block-companion linearization.
* :mod:`~mpadrc.linear.gershgorin` — discs of c0 B beta0 and a diagonal beta0 that clears the axis.
* :mod:`~mpadrc.linear.theorem` — every condition of Theorem 1 (signs restored).
* :mod:`~mpadrc.linear.closed_loop` — the exact continuous loop (plant Eq. 21 + any controller).
* :mod:`~mpadrc.linear.sampled` — the sampled-data loop and the largest stable Ts.
* :mod:`~mpadrc.linear.batch` — conditions and exact poles for stacks of B.
* :mod:`~mpadrc.linear.window` — the stability window in a scalar beta0.
* :mod:`~mpadrc.linear.verdict` — all of the above for one B (what ``mpadrc theorem`` prints).
* :mod:`~mpadrc.linear.wing` — the same over the wing's envelope, trajectory, parameter box.

Nothing here imports matplotlib (figures: :mod:`mpadrc.plotting.linear`).
"""

from mpadrc.linear._checks import EigenCheck, checked_eigvals
from mpadrc.linear.batch import CONDITION_IDS, BatchResult, closed_loop_batch, theorem1_batch
from mpadrc.linear.closed_loop import (
    ClosedLoop,
    PlantMatrices,
    closed_loop,
    closed_loop_interconnect,
    frequency_response,
    plant_matrices,
    plant_ss,
)
from mpadrc.linear.eso import (
    DEFAULT_C0,
    ESOFrequencyResponse,
    c0_from_omega,
    eso_error_ss,
    eso_estimation_ss,
    eso_frequency_response,
)
from mpadrc.linear.gershgorin import (
    Beta0Design,
    GershgorinResult,
    diagonal_beta0,
    gershgorin,
    gershgorin_c0Bbeta0,
)
from mpadrc.linear.polynomial import FORMS, MatrixPolynomial, closed_loop_polynomials, matrix_polynomial
from mpadrc.linear.sampled import SampledLimit, SampledLoop, max_stable_Ts, sampled_loop
from mpadrc.linear.theorem import DEFAULT_KAPPA, Condition, Theorem1Result, resolve_c0, theorem1
from mpadrc.linear.verdict import Verdict, verdict
from mpadrc.linear.window import StabilityWindow, stability_window

__all__ = [
    "BatchResult",
    "Beta0Design",
    "CONDITION_IDS",
    "ClosedLoop",
    "Condition",
    "DEFAULT_C0",
    "DEFAULT_KAPPA",
    "ESOFrequencyResponse",
    "EigenCheck",
    "FORMS",
    "GershgorinResult",
    "MatrixPolynomial",
    "PlantMatrices",
    "SampledLimit",
    "SampledLoop",
    "StabilityWindow",
    "Theorem1Result",
    "Verdict",
    "c0_from_omega",
    "checked_eigvals",
    "closed_loop",
    "closed_loop_batch",
    "closed_loop_interconnect",
    "closed_loop_polynomials",
    "diagonal_beta0",
    "eso_error_ss",
    "eso_estimation_ss",
    "eso_frequency_response",
    "frequency_response",
    "gershgorin",
    "gershgorin_c0Bbeta0",
    "matrix_polynomial",
    "max_stable_Ts",
    "plant_matrices",
    "plant_ss",
    "resolve_c0",
    "sampled_loop",
    "stability_window",
    "theorem1",
    "theorem1_batch",
    "verdict",
]
