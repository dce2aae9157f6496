"""mpadrc: a workbench for MIMO Modified-Plant ADRC (Gouvêa et al., Sensors 2023).

The public names are loaded lazily so that ``import mpadrc`` stays cheap (the
numba kernels compile, or load from cache, only when first used).
"""

from __future__ import annotations

import importlib
from importlib.metadata import PackageNotFoundError, version
from typing import Any

try:  # the one place the version is written is pyproject.toml; the installed metadata carries it
    __version__ = version("mpadrc")
except PackageNotFoundError:  # a source tree on sys.path that was never installed
    __version__ = "0+unknown"

# public name -> module that defines it
_LAZY: dict[str, str] = {
    "LinearPlant": "mpadrc.plants.linear",
    "MechanicalPlant": "mpadrc.plants.mechanical",
    "plant": "mpadrc.plants.registry",
    # controllers, defined once (Eq. 25-43, 11-15, 76-77) and their actuator
    "mp_adrc": "mpadrc.controllers",
    "ladrc": "mpadrc.controllers",
    "augmented_pd": "mpadrc.controllers",
    "Actuator": "mpadrc.controllers",
    "Sensor": "mpadrc.controllers",
    # the nonlinear sampled-data loop
    "simulate": "mpadrc.sim.engine",
    # the analysis entry points
    "closed_loop": "mpadrc.linear",
    "theorem1": "mpadrc.linear",
    "corrected_theorem1": "mpadrc.linear",
    "stability_region": "mpadrc.linear",
    "certify": "mpadrc.linear",
    "build_report": "mpadrc.report",
    "InputError": "mpadrc.errors",
}

# public subpackages reachable as attributes (``mpadrc.plants.available()``)
_SUBPACKAGES = ("plants", "linear", "controllers", "sim")

__all__ = ["__version__", *_LAZY, *_SUBPACKAGES]


def __getattr__(name: str) -> Any:
    if name in _SUBPACKAGES:
        return importlib.import_module(f"mpadrc.{name}")
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'mpadrc' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
