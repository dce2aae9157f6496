"""Simulation: the nonlinear sampled-data loop, its signals, scenario files and checks against the linear analysis.

* :func:`simulate` (:mod:`~mpadrc.sim.engine`): any plant of the protocol under any controller, a zero-order
  hold at ``Ts``, RK4 between samples; :func:`simulate_continuous` the continuous-time loop.  Both return a
  :class:`SimulationResult` (arrays and :class:`Metrics`).
* References (:mod:`~mpadrc.sim.references`): :class:`ConstantReference`, :class:`SinusoidReference`,
  :class:`CallableReference`;
  trajectories: :class:`QuinticReference`, :class:`WaypointReference`, :func:`minimum_jerk` (durations from
  :func:`quintic_duration`), checked against a plant's limits by :class:`TrajectoryLimits`
  (:class:`ReferenceEnvelope`).
* Wind and noise (:mod:`~mpadrc.sim.signals`): :class:`NoWind`, :class:`ConstantWind`,
  :class:`OneMinusCosineGust`, :class:`GustyWind`, :class:`TabulatedWind`, :class:`TurbulentWind`,
  :class:`WhiteNoise`.
* Scenario files (:mod:`~mpadrc.sim.scenario`): :func:`load_scenario` gives a :class:`Scenario`.
* The loop against the exact linear analysis (:mod:`~mpadrc.sim.validation`) and the speed benchmark
  (:mod:`~mpadrc.sim.bench`, ``mpadrc bench``).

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
    "ConstantReference": "mpadrc.sim.references",
    "SinusoidReference": "mpadrc.sim.references",
    "CallableReference": "mpadrc.sim.references",
    "QuinticReference": "mpadrc.sim.references",
    "WaypointReference": "mpadrc.sim.references",
    "minimum_jerk": "mpadrc.sim.references",
    "quintic_duration": "mpadrc.sim.references",
    "TrajectoryLimits": "mpadrc.sim.references",
    "ReferenceEnvelope": "mpadrc.sim.references",
    "WindProfile": "mpadrc.sim.signals",
    "NoWind": "mpadrc.sim.signals",
    "ConstantWind": "mpadrc.sim.signals",
    "OneMinusCosineGust": "mpadrc.sim.signals",
    "GustyWind": "mpadrc.sim.signals",
    "TabulatedWind": "mpadrc.sim.signals",
    "TurbulentWind": "mpadrc.sim.signals",
    "WhiteNoise": "mpadrc.sim.signals",
    "Scenario": "mpadrc.sim.scenario",
    "load_scenario": "mpadrc.sim.scenario",
    "scenario_path": "mpadrc.sim.scenario",
    "SinusoidPoint": "mpadrc.sim.validation",
    "SinusoidValidation": "mpadrc.sim.validation",
    "StepValidation": "mpadrc.sim.validation",
    "StabilityValidation": "mpadrc.sim.validation",
    "validate_sinusoids": "mpadrc.sim.validation",
    "validate_step": "mpadrc.sim.validation",
    "validate_stability": "mpadrc.sim.validation",
    "BenchResult": "mpadrc.sim.bench",
    "run_benchmark": "mpadrc.sim.bench",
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
