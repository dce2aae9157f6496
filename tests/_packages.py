"""The packages whose ``__all__`` is the public surface, and the submodules documented beside them: one list for
the API, docstring and site tests and for the API reference (``docs/conf.py`` reads this file)."""

from __future__ import annotations

import importlib
import pkgutil

PACKAGES: tuple[str, ...] = (
    "mpadrc",
    "mpadrc.campaign",
    "mpadrc.cli",
    "mpadrc.config",
    "mpadrc.controllers",
    "mpadrc.design",
    "mpadrc.export",
    "mpadrc.linear",
    "mpadrc.plants",
    "mpadrc.plotting",
    "mpadrc.report",
    "mpadrc.sim",
    "mpadrc_gouvea2023.plant",
    "mpadrc_gouvea2023.wing",
    "mpadrc_gouvea2023.readings",
    "mpadrc_gouvea2023.report",
    "mpadrc_gouvea2023.validation",
)

#: Packages every public submodule of which is documented (the result types and helpers of ``mpadrc.linear``).
MODULE_PACKAGES: tuple[str, ...] = ("mpadrc.linear",)

#: Single submodules documented beside their package: a group of like classes (the references, the wind
#: profiles), or the result types and parts that a package's entry points return or take.
MODULES: tuple[str, ...] = (
    "mpadrc.campaign.summary",
    "mpadrc.controllers.linear_adrc",
    "mpadrc.controllers.modified_plant",
    "mpadrc.controllers.pd",
    "mpadrc.controllers.realization",
    "mpadrc.controllers.registry",
    "mpadrc.design.propose",
    "mpadrc.design.space",
    "mpadrc.export.delta",
    "mpadrc.plotting.frequency",
    "mpadrc.report.results",
    "mpadrc.sim.bench",
    "mpadrc.sim.references",
    "mpadrc.sim.signals",
    "mpadrc.sim.validation",
)


def documented_modules() -> tuple[str, ...]:
    """Every documented submodule: those of :data:`MODULES` and each public submodule of :data:`MODULE_PACKAGES`."""
    out = list(MODULES)
    for package in MODULE_PACKAGES:
        mod = importlib.import_module(package)
        out += [f"{package}.{i.name}" for i in pkgutil.iter_modules(mod.__path__) if not i.name.startswith("_")]
    return tuple(sorted(set(out)))


def module_names(module: str) -> list[str]:
    """The public names of a documented submodule: the classes and functions its ``__all__`` lists and it defines,
    that its package does not export (those are documented, and imported, as the package's)."""
    import inspect

    sub = importlib.import_module(module)
    package = importlib.import_module(module.rsplit(".", 1)[0])
    exported = {id(getattr(package, n)) for n in package.__all__}
    return [
        n
        for n in getattr(sub, "__all__", ())
        if (inspect.isclass(obj := getattr(sub, n)) or inspect.isfunction(obj))
        and obj.__module__ == sub.__name__
        and id(obj) not in exported
    ]
