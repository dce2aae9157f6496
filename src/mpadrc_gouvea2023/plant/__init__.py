"""The paper's plant: the ornithopter wing of Eq. (1)-(3) and Appendix A, with its Table 1 sets.

* :mod:`~mpadrc_gouvea2023.plant.wing`: :class:`WingModel` (an object of mpadrc's plant protocol);
* :mod:`~mpadrc_gouvea2023.plant.params`: :class:`WingParams` (Table 1), :class:`AeroParams`, the sets;
* :mod:`~mpadrc_gouvea2023.plant.aero`: the quasi-steady aerodynamics ``tau_v``;
* :mod:`~mpadrc_gouvea2023.plant.kernels`: the compiled acceleration and computed torque;
* :mod:`~mpadrc_gouvea2023.plant.derivation` and :mod:`~mpadrc_gouvea2023.plant.generate`: the symbolic
  derivation and the generator of ``_generated.py``;
* :mod:`~mpadrc_gouvea2023.plant.reference`: the paper's flapping reference (an assumption).

:data:`ENTRY` offers the wing to mpadrc by name (the entry point ``mpadrc.plants: wing``): ``mpadrc.plant("wing",
"sim1", variant="appendix-a")``, ``--plant wing`` and ``[plant] name = "wing"`` then work as for any plant.
Importing this package loads no numerical library; the names below load on first use.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from mpadrc.errors import InputError
from mpadrc.plants.registry import PlantEntry

_LAZY: dict[str, str] = {
    "WingModel": "mpadrc_gouvea2023.plant.wing",
    "WingParams": "mpadrc_gouvea2023.plant.params",
    "AeroParams": "mpadrc_gouvea2023.plant.params",
    "get_parameter_set": "mpadrc_gouvea2023.plant.params",
    "parameter_sets": "mpadrc_gouvea2023.plant.params",
    "default_flapping": "mpadrc_gouvea2023.plant.reference",
}

__all__ = ["ENTRY", *sorted(_LAZY)]


def _build(params: Any = None, **options: Any) -> Any:
    """The wing of ``params`` (a Table 1 set name, default ``gouvea2023-sim1``, or a ``WingParams``); options
    ``variant`` (``"derived"``, ``"appendix-a"``) and ``aero`` (an ``AeroParams`` or a mapping of its fields)."""
    from mpadrc_gouvea2023.plant.params import AeroParams, WingParams, get_parameter_set
    from mpadrc_gouvea2023.plant.wing import WingModel

    p = params if isinstance(params, WingParams) else get_parameter_set("gouvea2023-sim1" if params is None else params)
    aero = options.get("aero")
    if isinstance(aero, Mapping):
        valid = [f.name for f in fields(AeroParams)]
        unknown = sorted(set(aero) - set(valid))
        if unknown:
            raise InputError(f"option aero: unknown key(s) {unknown}; valid: {', '.join(valid)}")
        try:
            aero = AeroParams(**aero)
        except InputError as exc:
            raise InputError(f"option aero: {exc}") from None
    elif aero is not None and not isinstance(aero, AeroParams):
        raise InputError(f"option aero must be an AeroParams or a mapping of its fields, got {type(aero).__name__}")
    return WingModel(p, variant=options.get("variant", "derived"), aero=AeroParams() if aero is None else aero)


def _sets() -> tuple[str, ...]:
    from mpadrc_gouvea2023.plant.params import parameter_sets

    return parameter_sets()


#: The wing, offered by name (entry point ``mpadrc.plants: wing``).
ENTRY = PlantEntry(build=_build, sets=_sets, options=("variant", "aero"))


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'mpadrc_gouvea2023.plant' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
