"""Exact linear analysis of MP-ADRC beside the paper's Theorem 1 (paper Sec. 5.2-5.3, Eq. 44-60).

* :mod:`~mpadrc.linear.plant` — :func:`as_linearization`, the one coercion of every analysis
  function's first argument (a Plant, a :class:`~mpadrc.plants.protocol.Linearization` or a B
  matrix); the controller or the tuning ``p, omega0[, beta0]`` comes second, the rest by keyword.
* :mod:`~mpadrc.linear.eso` — H(s) (Eq. 48), its error transfer (Eq. 47), c0 (Eq. 49; ``DEFAULT_C0``).
* :mod:`~mpadrc.linear.polynomial` — P(s) (Eq. 54), its approximations (55)-(57) and the
  exact degree-6 polynomial; roots by block-companion linearization.
* :mod:`~mpadrc.linear.decision` — :class:`Decision`, the three-valued outcome (holds / fails / inconclusive).
* :mod:`~mpadrc.linear.discs` — discs of c0 B beta0 and a diagonal beta0 that clears the axis.
* :mod:`~mpadrc.linear.theorem` — every condition of Theorem 1 (signs restored), and the corrected theorem.
* :mod:`~mpadrc.linear.hinf` — a proved H-infinity upper bound and the corrected theorem's small-gain decision.
* :mod:`~mpadrc.linear.region` — the stability region K(p, omega0[, Ts]) of the eigenvalues of B beta0.
* :mod:`~mpadrc.linear.certificate` — the corrected condition certified over a plant's working range
  (:func:`certify`; the enclosure it is built on: ``plant_enclosure``, ``SymbolicInertia``).
* :mod:`~mpadrc.linear.bset` — the corrected condition certified over an interval matrix of B (``certify_set``,
  ``interval_box``).
* :mod:`~mpadrc.linear.loop` — the exact continuous loop (plant Eq. 21 + any controller).
* :mod:`~mpadrc.linear.sampled` — the sampled-data loop and the largest stable Ts.
* :mod:`~mpadrc.linear.batch` — conditions and exact poles for stacks of B (``theorem1_batch``,
  ``closed_loop_batch``).
* :mod:`~mpadrc.linear.window` — every stable interval of beta0 along a direction (scalar, per-axis,
  any), continuous and sampled: :func:`stability_window`.
* :mod:`~mpadrc.linear.summary` — all of the above for one B (what ``mpadrc theorem`` prints).
* :mod:`~mpadrc.linear.sweep` — the local models of any plant over a set of points, and the worst case of every
  condition and of the exact loop there.
* :mod:`~mpadrc.linear.tuning` — the SISO window in closed form, windows against omega0 and p.
* :mod:`~mpadrc.linear.maps` — largest real part over (beta0, omega0) / (beta0, p) with Theorem 1's region.
* :mod:`~mpadrc.linear.rootlocus` — tracked root loci against beta0, omega0, p and axis crossings.
* :mod:`~mpadrc.linear.proposal` — a tuning helper with a stated criterion.
* :mod:`~mpadrc.linear.frequency` — error/torque maps of the exact loop and Eq. (58)-(60).
* :mod:`~mpadrc.linear.margins` — loop-at-a-time and disk margins at the actuators, the common delay margin.
* :mod:`~mpadrc.linear.saturation` — the loop opened at the saturations: describing-function limit cycles
  (:func:`saturation_loop`, :func:`limit_cycle`) and the circle criterion (:func:`circle_criterion`).

The package exports the entry points (:data:`__all__`); the result types they return and the
helpers they are built from are public in their modules (``from mpadrc.linear.theorem import Theorem1Result``,
``from mpadrc.linear.margins import BrokenLoop``, ``from mpadrc.linear.bset import certify_set``), each
module's ``__all__`` listing them.

Nothing here imports matplotlib (figures: :mod:`mpadrc.plotting.linear`).
"""

from mpadrc.linear.certificate import certify
from mpadrc.linear.decision import Decision
from mpadrc.linear.eso import eso_frequency_response
from mpadrc.linear.frequency import loop_frequency_response, paper_error_maps, sampled_frequency_response
from mpadrc.linear.hinf import hinf_bound, small_gain_decision
from mpadrc.linear.loop import closed_loop
from mpadrc.linear.maps import stability_map
from mpadrc.linear.margins import actuator_margins, broken_loop, common_delay_margin, loop_margins
from mpadrc.linear.plant import as_linearization
from mpadrc.linear.polynomial import closed_loop_polynomials
from mpadrc.linear.proposal import propose_tuning
from mpadrc.linear.region import stability_region
from mpadrc.linear.rootlocus import gain_locus
from mpadrc.linear.sampled import max_stable_delay, max_stable_Ts, sampled_loop
from mpadrc.linear.saturation import circle_criterion, limit_cycle, saturation_loop
from mpadrc.linear.summary import verdict
from mpadrc.linear.sweep import linearize_points, sweep_points
from mpadrc.linear.theorem import DEFAULT_KAPPA, corrected_theorem1, theorem1
from mpadrc.linear.tuning import window_sweep
from mpadrc.linear.window import stability_window

__all__ = [
    # the plant argument
    "as_linearization",
    "linearize_points",
    # Theorem 1, as printed and corrected, and the exact verdict
    "theorem1",
    "corrected_theorem1",
    "verdict",
    "sweep_points",
    "hinf_bound",
    "small_gain_decision",
    "Decision",
    "DEFAULT_KAPPA",
    # the stability region, windows and maps
    "stability_region",
    "stability_window",
    "window_sweep",
    "stability_map",
    "closed_loop_polynomials",
    "gain_locus",
    # the certificate over a working range
    "certify",
    # the continuous and sampled loop
    "closed_loop",
    "sampled_loop",
    "max_stable_Ts",
    "max_stable_delay",
    # frequency domain and margins
    "eso_frequency_response",
    "loop_frequency_response",
    "sampled_frequency_response",
    "paper_error_maps",
    "broken_loop",
    "loop_margins",
    "actuator_margins",
    "common_delay_margin",
    # saturation
    "saturation_loop",
    "limit_cycle",
    "circle_criterion",
    # tuning
    "propose_tuning",
]
