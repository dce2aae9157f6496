"""The paper's flapping reference: an assumption, since the paper only draws its profile (Sec. 7, Figs. 11-12
and 21-22).  The study's scenarios ``sim1`` and ``sim2`` write it out as a ``[reference] kind = "sinusoid"`` at
4 Hz (a test checks the two agree)."""

from __future__ import annotations

import math

from mpadrc.sim.references import SinusoidReference
from mpadrc_gouvea2023.plant._checks import positive

__all__ = ["default_flapping"]


def default_flapping(frequency_hz: float = 4.0) -> SinusoidReference:
    r"""The default flapping reference (an assumption; the paper only draws its profile).

    With world Z down and ``alpha = gamma = 0``, ``beta`` (about Y) is the
    flapping (heave) angle -- positive ``beta`` raises the tip -- ``alpha``
    (about the plate normal) the lead-lag sweep and ``gamma`` (about the
    span) the pitch/feathering angle.  Choices:

    * ``beta = 0.5 sin(2 pi f t)``: a 0.5 rad (29 deg) flapping amplitude,
      i.e. a 57 deg stroke, within the 0.6 rad working range;
    * ``gamma = 0.3 sin(2 pi f t + pi/2)``: feathering of 0.3 rad leading the
      flapping by a quarter period, the usual heave-pitch phasing of
      flapping foils: the feathering is largest at mid-stroke and passes
      through zero at the stroke reversals;
    * ``alpha = 0.1 sin(2 pi (2 f) t)``: a small lead-lag at twice the
      flapping frequency, which traces the figure-eight tip path of flapping
      wings;
    * ``f = 4 Hz`` by default: "a few Hz".  Pennycuick's allometric estimate
      for birds, ``f = m^(3/8) g^(1/2) b^(-23/24) S^(-1/3) rho^(-3/8)``
      (J. Exp. Biol. 199, 1996), gives about 8 Hz for the Sim 1 bird
      (``m = 0.316`` kg, span ``b = 2 x 0.279`` m, area
      ``S = 2 x 0.279 x 0.112`` m^2); mechanical flappers run slower, and
      4 Hz keeps the peak inertial torque (about
      ``m l^2/3 * 0.5 (2 pi 4)^2 = 0.22`` N m for Sim 1) far from the 30 N m
      limit, so the reference alone never saturates the actuator.

    ``q*(0) = [0, 0, 0.3]`` rad, so a run from rest at ``q = 0`` starts with
    a ``gamma`` error; metrics should exclude the initial transient.

    Parameters
    ----------
    frequency_hz : float
        Flapping frequency (> 0); lead-lag runs at twice it.
    """
    f = positive(frequency_hz, "frequency_hz")
    return SinusoidReference(
        amplitude=(0.1, 0.5, 0.3),
        frequency_hz=(2.0 * f, f, f),
        phase_rad=(0.0, 0.0, 0.5 * math.pi),
        offset=(0.0, 0.0, 0.0),
    )
