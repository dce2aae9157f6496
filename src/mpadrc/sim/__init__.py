"""Simulation: the nonlinear sampled-data loop and scenario files.

* :func:`simulate` (:mod:`~mpadrc.sim.engine`): any plant of the protocol under any controller, a zero-order
  hold at ``Ts``, RK4 between samples; :func:`simulate_continuous` the continuous-time loop
  (:class:`ContinuousRun`).  Both return a :class:`SimulationResult` (arrays and :class:`Metrics`).
* Scenario files (:mod:`~mpadrc.sim.scenario`): :func:`load_scenario` gives a :class:`Scenario`.

The parts of a run are public in their modules:

* references, :mod:`mpadrc.sim.references`: ``ConstantReference``, ``SinusoidReference``, ``CallableReference``;
  trajectories: ``QuinticReference``,
  ``WaypointReference``, ``minimum_jerk`` (durations from ``quintic_duration``), checked against a plant's
  limits by ``TrajectoryLimits`` (``ReferenceEnvelope``);
* wind and noise, :mod:`mpadrc.sim.signals`: ``NoWind``, ``ConstantWind``, ``OneMinusCosineGust``,
  ``GustyWind``, ``TabulatedWind``, ``TurbulentWind`` (each a ``WindProfile``), ``WhiteNoise``;
* the loop against the exact linear analysis, :mod:`mpadrc.sim.validation` (``validate_step``,
  ``validate_sinusoids``, ``validate_stability``), and the speed benchmark, :mod:`mpadrc.sim.bench`
  (``run_benchmark``, ``mpadrc bench``).

Names are loaded lazily, so that importing a submodule (``mpadrc.sim.references``) stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

# public name -> module that defines it
_LAZY: dict[str, str] = {
    "simulate": "mpadrc.sim.engine",
    "simulate_continuous": "mpadrc.sim.engine",
    "ContinuousRun": "mpadrc.sim.engine",
    "SimulationResult": "mpadrc.sim.result",
    "Metrics": "mpadrc.sim.result",
    "Scenario": "mpadrc.sim.scenario",
    "load_scenario": "mpadrc.sim.scenario",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        try:  # a submodule (mpadrc.sim.engine, ...)
            return importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError:
            raise AttributeError(f"module 'mpadrc.sim' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
