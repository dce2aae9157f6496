"""The plants: one protocol (:mod:`~mpadrc.plants.protocol`), its implementations and the registry.

* :mod:`~mpadrc.plants.protocol`: ``Plant``, ``Linearization``, ``PlantKernel``, ``WorkingRange``,
  ``SymbolicModel``, ``PlantModel`` and ``plant_models`` (the alternative models a plant offers of itself);
* :mod:`~mpadrc.plants.mechanical`: ``MechanicalPlant`` (any n, from sympy or from functions), with
  :mod:`~mpadrc.plants.derivation` (Christoffel terms) and :mod:`~mpadrc.plants.generate` (its numeric code);
* :mod:`~mpadrc.plants.linear`: ``LinearPlant``, Eq. (21);
* :mod:`~mpadrc.plants.arm`, :mod:`~mpadrc.plants.rigid_body` and :mod:`~mpadrc.plants.registry`: the
  two-link arm, the rigid body, ``available()``, ``plant(name, params)`` and ``PlantEntry`` (the plants
  installed packages offer by name).

Names are loaded lazily, so that importing a submodule stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY: dict[str, str] = {
    "Plant": "mpadrc.plants.protocol",
    "PlantKernel": "mpadrc.plants.protocol",
    "PlantModel": "mpadrc.plants.protocol",
    "plant_models": "mpadrc.plants.protocol",
    "Linearization": "mpadrc.plants.protocol",
    "WorkingRange": "mpadrc.plants.protocol",
    "LinearPlant": "mpadrc.plants.linear",
    "MechanicalPlant": "mpadrc.plants.mechanical",
    "Energy": "mpadrc.plants.protocol",
    "SymbolicModel": "mpadrc.plants.protocol",
    "PythonFallbackWarning": "mpadrc.plants._compile",
    "PlantEntry": "mpadrc.plants.registry",
    "available": "mpadrc.plants.registry",
    "plant": "mpadrc.plants.registry",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        try:  # a submodule (mpadrc.plants.linear, ...)
            return importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError:
            raise AttributeError(f"module 'mpadrc.plants' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
