"""The registry of plants by name: ``available()``, ``plant(name, params=None, **options)`` and :class:`PlantEntry`.

========================  =====================================  ==========================
name                      parameter sets (first is the default)  options
========================  =====================================  ==========================
``"two-link-arm"``        ``kelly2005-pelican``                  none
``"rigid-body"``          ``nesc-apollo``                        none
========================  =====================================  ==========================

Beside these, any installed package offers plants by name through the entry-point group ``mpadrc.plants``:
each entry point names a :class:`PlantEntry` (``[project.entry-points."mpadrc.plants"] myplant =
"mypkg.plants:ENTRY"``), and the plant is then ``mpadrc.plant("myplant")``, ``--plant myplant`` and
``[plant] name = "myplant"`` everywhere.  ``params`` is a set name or a parameter object of the plant.  An
unknown name, set or option raises :class:`~mpadrc.errors.InputError` listing the valid ones.  The linear plant
of Eq. (21) is built from its matrices: :class:`mpadrc.LinearPlant`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from importlib.metadata import entry_points
from typing import Any

from mpadrc.errors import InputError

__all__ = ["ENTRY_POINT_GROUP", "PlantEntry", "available", "plant"]


def _arm(params, **options):
    from mpadrc.plants.arm import two_link_arm

    return two_link_arm(params)


def _rigid_body(params, **options):
    from mpadrc.plants.rigid_body import rigid_body

    return rigid_body(params)


def _arm_sets() -> tuple[str, ...]:
    from mpadrc.plants.arm import PARAMETER_SETS

    return tuple(PARAMETER_SETS)


def _rigid_sets() -> tuple[str, ...]:
    from mpadrc.plants.rigid_body import PARAMETER_SETS

    return tuple(PARAMETER_SETS)


@dataclass(frozen=True)
class PlantEntry:
    """A plant offered by name (the value an ``mpadrc.plants`` entry point names).

    Attributes
    ----------
    build : callable
        ``build(params, **options)`` returns the plant; ``params`` is None (the plant's default set), a set name
        or a parameter object, and it raises :class:`~mpadrc.errors.InputError` for a bad one.
    sets : callable
        ``sets()`` returns the plant's parameter-set names, its default first (an empty tuple for none).
    options : tuple of str
        The keyword options ``build`` takes (others are refused before it is called).
    """

    build: Callable[..., Any]
    sets: Callable[[], tuple[str, ...]]
    options: tuple[str, ...] = ()


_BUILTIN: dict[str, PlantEntry] = {
    "two-link-arm": PlantEntry(_arm, _arm_sets),
    "rigid-body": PlantEntry(_rigid_body, _rigid_sets),
}

#: The entry-point group through which installed packages offer plants by name.
ENTRY_POINT_GROUP = "mpadrc.plants"


@cache
def _entries() -> dict[str, PlantEntry]:
    """The built-in plants, then those of the installed packages' ``mpadrc.plants`` entry points."""
    out = dict(_BUILTIN)
    for ep in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        if ep.name in out:
            raise RuntimeError(f"plant entry point {ep.name!r} ({ep.value}) repeats a plant name already offered")
        entry = ep.load()
        if not isinstance(entry, PlantEntry):
            raise RuntimeError(f"plant entry point {ep.name!r} ({ep.value}) is not a PlantEntry: {entry!r}")
        out[ep.name] = entry
    return out


def available() -> dict[str, tuple[str, ...]]:
    """``{plant name: its parameter-set names}`` of every plant offered by name (default set first)."""
    return {name: entry.sets() for name, entry in _entries().items()}


def plant(name: str, params: Any = None, **options: Any):
    """Build a plant by name (module docstring).

    Parameters
    ----------
    name : str
        A name of :func:`available`: ``"two-link-arm"``, ``"rigid-body"`` or one an installed package offers.
    params : str, parameter dataclass or None
        A parameter-set name of that plant (default: its first set) or a parameter object
        (:class:`~mpadrc.params.TwoLinkArmParams`, :class:`~mpadrc.params.RigidBodyParams`, the plant's own).
    **options
        The plant's options (:attr:`PlantEntry.options`).

    Returns
    -------
    Plant
        An object of the plant protocol (:class:`~mpadrc.plants.protocol.Plant`).
    """
    entries = _entries()
    if not isinstance(name, str) or name not in entries:
        raise InputError(f"unknown plant {name!r}; valid: {', '.join(entries)}")
    entry = entries[name]
    unknown = sorted(set(options) - set(entry.options))
    if unknown:
        raise InputError(f"unknown option(s) {unknown} for plant {name!r}; valid: {list(entry.options) or 'none'}")
    return entry.build(params, **options)
