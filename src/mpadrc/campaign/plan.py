"""The runs of a campaign, derived deterministically from the study and its seed.

Sample ``i`` (one wing, one wind seed, one noise seed) draws from its own
stream ``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i,)))`` --
the ``i``-th child that ``SeedSequence(seed).spawn`` would give -- so it does
not depend on the number of samples, on the order in which runs finish, or
on which process or machine runs it.  Each stream draws, always in this
order: 3 uniforms on [-1, 1] (span, chord, wing mass), 3 standard normals
(the same), the wind seed, the noise seed; the distribution then uses the
draws it needs.  Run indices go sample-major: sample 0 with every
controller and grid point, then sample 1, ...
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from mpadrc.campaign.study import VARY_NAMES, CampaignStudy

__all__ = ["RunSpec", "Sample", "draw_sample", "plan_runs", "SEED_HIGH"]

#: Per-run wind and noise seeds are drawn in ``[0, SEED_HIGH)``.
SEED_HIGH = 2**31 - 1
_TRUNCATE_STD = 3.0


@dataclass(frozen=True)
class Sample:
    """One Monte Carlo draw: a wing (NaN for a plant without span, chord and wing mass) and the seeds of its
    wind and noise."""

    sample: int
    span_m: float
    chord_m: float
    wing_mass_kg: float
    wind_seed: int | None
    noise_seed: int | None


@dataclass(frozen=True)
class RunSpec:
    """Everything that makes one run of a campaign (plain data: picklable, hashable).

    Attributes
    ----------
    index : int
        Position in the campaign (sample-major).
    sample : int
        Monte Carlo sample.
    controller : str
        Scenario entry.
    controller_type : str
    gains : tuple of (str, value)
        The grid point (``()`` without a grid); ``beta0`` values are tuples.
    span_m, chord_m, wing_mass_kg : float
        The wing of this sample.
    wind_seed, noise_seed : int or None
        ``None``: the scenario's own (``[seeds] ... = "scenario"``, or no seeded profile).
    """

    index: int
    sample: int
    controller: str
    controller_type: str
    gains: tuple[tuple[str, Any], ...]
    span_m: float
    chord_m: float
    wing_mass_kg: float
    wind_seed: int | None
    noise_seed: int | None

    @property
    def configuration(self) -> str:
        """The controller entry and grid point, e.g. ``"pd-1e-4 tau_d=0.001"`` (the summary's group)."""
        return configuration_label(self.controller, self.gains)


def configuration_label(controller: str, gains: tuple[tuple[str, Any], ...]) -> str:
    parts = [controller]
    for k, v in gains:
        val = "[" + ",".join(f"{x:g}" for x in v) + "]" if isinstance(v, tuple) else f"{v:g}"
        parts.append(f"{k}={val}")
    return " ".join(parts)


def draw_sample(study: CampaignStudy, sample: int) -> Sample:
    """The wing and seeds of Monte Carlo sample ``sample`` (deterministic; see the module docstring)."""
    rng = np.random.default_rng(np.random.SeedSequence(study.seed, spawn_key=(int(sample),)))
    u = rng.uniform(-1.0, 1.0, 3)
    z = np.clip(rng.standard_normal(3), -_TRUNCATE_STD, _TRUNCATE_STD)
    wind_seed = int(rng.integers(0, SEED_HIGH))
    noise_seed = int(rng.integers(0, SEED_HIGH))
    base = study.nominal_parameters()
    values = {}
    for j, (name, fld) in enumerate(VARY_NAMES.items()):
        if base is None:  # a plant without these parameters: the samples vary only the seeds
            values[fld] = math.nan
            continue
        nominal = float(getattr(base, fld))
        rel = 0.0
        if name in study.vary:
            if study.distribution == "box":
                rel = study.percent / 100.0 * u[j]
            elif study.distribution == "normal":
                rel = study.std_percent / 100.0 * z[j]
        values[fld] = float(nominal * (1.0 + rel)) if rel else nominal
    per_run_wind = study.wind_seeds == "per-run" and hasattr(study.scenario.wind, "seed")
    per_run_noise = study.noise_seeds == "per-run" and study.scenario.noise is not None
    return Sample(
        sample=int(sample), span_m=values["span_m"], chord_m=values["chord_m"],
        wing_mass_kg=values["wing_mass_kg"],
        wind_seed=wind_seed if per_run_wind else None,
        noise_seed=noise_seed if per_run_noise else None,
    )


def plan_runs(study: CampaignStudy) -> tuple[RunSpec, ...]:
    """Every run of the study, in campaign order (``spec.index == position``).

    Examples
    --------
    >>> from mpadrc.campaign import load_campaign_study
    >>> specs = plan_runs(load_campaign_study("quick"))
    >>> [s.index for s in specs] == list(range(len(specs)))
    True
    """
    points = [(e, study.controller_type(e), study.grid_points(e)) for e in study.controllers]
    specs: list[RunSpec] = []
    for i in range(study.runs):
        s = draw_sample(study, i)
        for entry, ctype, pts in points:
            for point in pts:
                specs.append(RunSpec(
                    index=len(specs), sample=i, controller=entry, controller_type=ctype, gains=point,
                    span_m=s.span_m, chord_m=s.chord_m, wing_mass_kg=s.wing_mass_kg,
                    wind_seed=s.wind_seed, noise_seed=s.noise_seed,
                ))
    return tuple(specs)
