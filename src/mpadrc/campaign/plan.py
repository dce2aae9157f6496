"""The runs of a campaign, derived deterministically from the study and its seed.

Sample ``i`` (one plant, one wind seed, one noise seed) draws from its own
stream ``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i,)))`` --
the ``i``-th child that ``SeedSequence(seed).spawn`` would give -- so it does
not depend on the number of samples, on the order in which runs finish, or
on which process or machine runs it.  Each stream draws, always in this
order: 3 uniforms on [-1, 1], 3 standard normals, the wind seed, the noise
seed, then ``K - 3`` more uniforms and ``K - 3`` more normals when the plant
has ``K > 3`` numeric parameters (:func:`plant_parameters`).  Parameter ``j``
of the plant (in the order of :func:`plant_parameters`: the plant's own
order of its parameters) owns uniform ``j`` and normal ``j`` whether it is
varied or not, so the draws of a parameter do not depend on which others are
varied.  The distribution then uses the draws it needs, and the sample
records the varied parameters by the plant's own names.  Run indices go sample-major:
sample 0 with every controller and grid point, then sample 1, ...
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mpadrc.campaign.study import CampaignStudy
from mpadrc.errors import InputError

__all__ = ["RunSpec", "Sample", "draw_sample", "plan_runs", "plant_parameters", "resolve_vary", "SEED_HIGH"]

#: Per-run wind and noise seeds are drawn in ``[0, SEED_HIGH)``.
SEED_HIGH = 2**31 - 1
_TRUNCATE_STD = 3.0


def _numeric(value: Any) -> bool:
    return (
        isinstance(value, (int, float, np.integer, np.floating))
        and not isinstance(value, (bool, np.bool_))
        and math.isfinite(float(value))
    )


def plant_parameters(plant: Any) -> dict[str, float]:
    """``{name: nominal value}`` of a plant's numeric parameters, by the plant's own names, in draw-slot order.

    * A plant whose ``params`` is a mapping (a :class:`~mpadrc.plants.mechanical.MechanicalPlant`: the
      two-link arm's ``m1, l1, ...``, the rigid body's ``Jxx, ...``; a factory plant): its numeric entries.
    * A plant whose ``params`` is a dataclass (a parameter dataclass of the user's, like
      :class:`~mpadrc.params.TwoLinkArmParams`): its numeric fields, in field order.
    * Anything else: ``{}`` (its samples vary only the seeds).
    """
    params = getattr(plant, "params", None)
    if params is None:
        return {}
    if isinstance(params, Mapping):
        return {str(k): float(v) for k, v in params.items() if _numeric(v)}
    if not dataclasses.is_dataclass(params):
        return {}
    return {
        f.name: float(getattr(params, f.name)) for f in dataclasses.fields(params) if _numeric(getattr(params, f.name))
    }


def _stem(name: str) -> str:
    """A parameter's name without its unit suffix (the part after the last underscore): ``mass_kg`` -> ``mass``."""
    head, sep, _ = name.rpartition("_")
    return head if sep and head else name


def resolve_vary(names: Sequence[Any], plant: Any, where: str = "[parameters] vary") -> tuple[str, ...]:
    """The ``vary`` names as :func:`plant_parameters` names, in slot order.

    A name is a parameter's name, or that name without its unit suffix when no other parameter shares that
    stem (:func:`_stem`: ``mass`` reads as ``mass_kg``, ``arm_length`` as ``arm_length_m``).  InputError for an
    unknown or repeated name, listing the valid ones.
    """
    table = plant_parameters(plant)
    stems: dict[str, list[str]] = {}
    for k in table:
        stems.setdefault(_stem(k), []).append(k)
    by_stem = {st: ks[0] for st, ks in stems.items() if len(ks) == 1 and st not in table}
    chosen: list[str] = []
    for i, v in enumerate(names):
        key = v if v in table else by_stem.get(v) if isinstance(v, str) else None
        if key is None:
            valid = ", ".join(table) if table else "none (the plant has no numeric parameters)"
            raise InputError(f"{where}[{i}]: unknown parameter {v!r}; valid: {valid}")
        if key in chosen:
            raise InputError(f"{where}: names must be distinct, got {list(names)!r}")
        chosen.append(key)
    return tuple(k for k in table if k in chosen)


@dataclass(frozen=True)
class Sample:
    """One Monte Carlo draw: the plant's varied parameters and the seeds of its wind and noise.

    ``parameters``: the varied parameters by the plant's own names, ``((name, value), ...)`` in slot order
    (empty when the samples vary only the seeds)."""

    sample: int
    parameters: tuple[tuple[str, float], ...]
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
    parameters : tuple of (str, float)
        The sample's varied parameters (:attr:`Sample.parameters`).
    wind_seed, noise_seed : int or None
        ``None``: the scenario's own (``[seeds] ... = "scenario"``, or no seeded profile).
    """

    index: int
    sample: int
    controller: str
    controller_type: str
    gains: tuple[tuple[str, Any], ...]
    parameters: tuple[tuple[str, float], ...]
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
    """The parameters and seeds of Monte Carlo sample ``sample`` of ``study`` (deterministic; see the module
    docstring)."""
    rng = np.random.default_rng(np.random.SeedSequence(study.seed, spawn_key=(int(sample),)))
    u = rng.uniform(-1.0, 1.0, 3)
    z = np.clip(rng.standard_normal(3), -_TRUNCATE_STD, _TRUNCATE_STD)
    wind_seed = int(rng.integers(0, SEED_HIGH))
    noise_seed = int(rng.integers(0, SEED_HIGH))
    table = plant_parameters(study.scenario.plant(study.params_set))
    if len(table) > 3:  # the slots past the first three, drawn after the seeds (those stay as they were)
        u = np.concatenate([u, rng.uniform(-1.0, 1.0, len(table) - 3)])
        z = np.concatenate([z, np.clip(rng.standard_normal(len(table) - 3), -_TRUNCATE_STD, _TRUNCATE_STD)])
    drawn: list[tuple[str, float]] = []
    for j, (name, nominal) in enumerate(table.items()):
        if name not in study.vary or study.distribution == "nominal":
            continue
        if study.distribution == "box":
            assert study.percent is not None  # the study sets percent for a box distribution
            rel = study.percent / 100.0 * u[j]
        else:
            assert study.std_percent is not None  # the study sets std_percent for a normal distribution
            rel = study.std_percent / 100.0 * z[j]
        drawn.append((name, float(nominal * (1.0 + rel)) if rel else nominal))
    per_run_wind = study.wind_seeds == "per-run" and hasattr(study.scenario.wind, "seed")
    per_run_noise = study.noise_seeds == "per-run" and study.scenario.noise is not None
    return Sample(
        sample=int(sample),
        parameters=tuple(drawn),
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
                specs.append(
                    RunSpec(
                        index=len(specs),
                        sample=i,
                        controller=entry,
                        controller_type=ctype,
                        gains=point,
                        parameters=s.parameters,
                        wind_seed=s.wind_seed,
                        noise_seed=s.noise_seed,
                    )
                )
    return tuple(specs)
