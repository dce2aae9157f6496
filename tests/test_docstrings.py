"""Every public function and class is documented, and every parameter is named in its docstring.

After python-control's ``control/tests/docstrings_test.py``: the test walks ``__all__`` of :mod:`mpadrc` and of
every subpackage, and the public names of the documented submodules (``tests/_packages.py``); for each public
function, each public class (its ``__init__`` when the class writes one) and each public method a class defines,
the docstring exists and names every parameter (a word match: ``q``, ``omega0``, ``*args``, ``**kwargs``).  The
parameters of a frozen dataclass are its fields, documented where they are declared, so its generated
``__init__`` is not checked.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re

import pytest
from _packages import PACKAGES, documented_modules, module_names


def _public_objects() -> dict[str, object]:
    """Qualified name -> public function or class, over the ``__all__`` of every package and the public names of
    every documented submodule (``tests/_packages.py``)."""
    out = {}
    for package in PACKAGES:
        mod = importlib.import_module(package)
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                out[f"{obj.__module__}.{obj.__qualname__}"] = obj
    for module in documented_modules():
        for name in module_names(module):
            obj = getattr(importlib.import_module(module), name)
            out[f"{obj.__module__}.{obj.__qualname__}"] = obj
    return out


def _parameters(fn) -> list[str]:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):  # pragma: no cover - builtins
        return []
    return [p.name for p in sig.parameters.values() if p.name not in ("self", "cls")]


def _unnamed(fn, doc: str) -> list[str]:
    """The parameters of ``fn`` that ``doc`` does not name (``*args``/``args`` both count)."""
    return [p for p in _parameters(fn) if not re.search(r"(?<!\w)\**" + re.escape(p) + r"(?!\w)", doc)]


def _check_function(qualname: str, fn, faults: dict[str, str]) -> None:
    doc = inspect.getdoc(fn)
    if not doc:
        faults[qualname] = "no docstring"
    elif missing := _unnamed(fn, doc):
        faults[qualname] = "parameters not in the docstring: " + ", ".join(missing)


def _own_docstring(cls) -> str | None:
    doc = cls.__dict__.get("__doc__")
    if dataclasses.is_dataclass(cls) and doc and doc.startswith(cls.__name__ + "("):
        return None  # the signature dataclasses writes when there is no docstring
    return doc


def docstring_faults() -> dict[str, str]:
    """Qualified name -> what is missing, for every public function, class and method."""
    faults: dict[str, str] = {}
    for qualname, obj in sorted(_public_objects().items()):
        if inspect.isfunction(obj):
            _check_function(qualname, obj, faults)
            continue
        cls_doc = _own_docstring(obj)
        if not cls_doc:
            faults[qualname] = "no docstring"
        init = obj.__dict__.get("__init__")
        if (
            inspect.isfunction(init)
            and not dataclasses.is_dataclass(obj)
            and init.__qualname__.startswith(obj.__qualname__ + ".")
        ):
            if missing := _unnamed(init, (inspect.getdoc(init) or "") + "\n" + (cls_doc or "")):
                faults[qualname + ".__init__"] = "parameters not in the docstring: " + ", ".join(missing)
        for name, member in obj.__dict__.items():
            if name.startswith("_"):
                continue
            fn = member.__func__ if isinstance(member, (classmethod, staticmethod)) else member
            if inspect.isfunction(fn):
                _check_function(f"{qualname}.{name}", fn, faults)
    return faults


@pytest.fixture(scope="module")
def faults() -> dict[str, str]:
    return docstring_faults()


def test_the_walk_sees_the_public_api():
    """The walk reaches the functions and classes a user is shown (so the other tests cannot pass on nothing)."""
    objects = _public_objects()
    for name in (
        "mpadrc.sim.engine.simulate",
        "mpadrc.controllers.modified_plant.mp_adrc",
        "mpadrc_gouvea2023.plant.wing.WingModel",
        "mpadrc.report.build.build_report",
        "mpadrc.sim.references.ConstantReference",  # a documented submodule's
    ):
        assert name in objects
    assert sum(inspect.isfunction(o) for o in objects.values()) > 100


def test_the_check_catches_an_unnamed_parameter():
    def documented(a, b):
        """Add ``a`` and ``b``."""

    def half(a, b, *rest, **options):
        """Uses a, rest and options."""

    assert _unnamed(documented, inspect.getdoc(documented)) == []
    assert _unnamed(half, inspect.getdoc(half)) == ["b"]


def test_every_public_function_and_class_is_documented(faults):
    assert not faults, "\n".join(f"{k}: {v}" for k, v in sorted(faults.items()))
