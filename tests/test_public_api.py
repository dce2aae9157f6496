"""The names ``import mpadrc`` offers resolve to the objects their modules define (lazily)."""

from __future__ import annotations

import importlib
import importlib.util

import pytest
from _packages import PACKAGES, documented_modules, module_names

import mpadrc


@pytest.mark.parametrize("name", sorted(mpadrc._LAZY))
def test_public_name_is_its_modules_object(name):
    assert getattr(mpadrc, name) is getattr(importlib.import_module(mpadrc._LAZY[name]), name)
    assert name in dir(mpadrc)


def test_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        mpadrc.nope  # noqa: B018


def test_simulate_from_the_top_level_runs_a_plant_of_ones_own():
    import numpy as np

    plant = mpadrc.LinearPlant(A1=[[1.0]], A0=[[4.0]], B=[[2.0]])
    res = mpadrc.simulate(
        plant,
        mpadrc.mp_adrc(20.0, 400.0, [50.0]),
        mpadrc.sim.references.ConstantReference(0.1),
        Ts=1e-4,
        duration=2.0,
        actuator=mpadrc.Actuator(50.0),
    )
    assert res.q.shape[1] == 1 and not res.metrics.diverged
    assert abs(res.q[-1, 0] - 0.1) < 1e-3 and np.all(np.abs(res.tau) <= 50.0)


# ---------------------------------------------------------------- the documented imports are public names
import ast  # noqa: E402
import re  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: ``from mpadrc... import a, b`` / ``import mpadrc...`` in a code block, a doctest or inline code.
_IMPORT = re.compile(
    r"^[ \t]*(?:>>> )?(from[ \t]+mpadrc[\w.]*[ \t]+import[ \t]+(?:\([^)]*\)|[^\n`#]+)"
    r"|import[ \t]+mpadrc[\w.]*(?:[ \t]+as[ \t]+\w+)?)",
    re.M,
)
_INLINE = re.compile(r"`((?:from[ \t]+mpadrc[\w.]*[ \t]+import|import[ \t]+mpadrc)[^`]*)`")


def documented_imports() -> list[tuple[str, str, str]]:
    """(file:line, module, imported name or "") for every mpadrc import the README and docs/*.md show."""
    out = []
    for path in DOCS:
        text = path.read_text(encoding="utf-8")
        found = [(m.start(), m.group(1)) for m in _IMPORT.finditer(text)]
        found += [(m.start(), m.group(1)) for m in _INLINE.finditer(text)]
        for pos, stmt in found:
            where = f"{path.name}:{text.count(chr(10), 0, pos) + 1}"
            node = ast.parse(stmt.strip()).body[0]
            if isinstance(node, ast.ImportFrom):
                out += [(where, node.module, a.name) for a in node.names]
            else:
                out += [(where, a.name, "") for a in node.names]
    return out


def test_the_docs_show_imports():
    """The extraction finds the README's Python API block (so the next test cannot pass on nothing)."""
    found = documented_imports()
    assert ("mpadrc.sim", "simulate") in {(m, n) for _, m, n in found}
    assert len(found) >= 10


@pytest.mark.parametrize("where, module, name", documented_imports())
def test_documented_import_is_public(where, module, name):
    """Every name the README and docs/*.md import is public where it is imported from: in its package's
    ``__all__`` (or a subpackage), or, from a documented submodule (``tests/_packages.py``: the references, the
    wind profiles, the result types), one of the names that module defines and lists that its package does not
    export.  Users are shown public names, never a module's internals (``mpadrc.sim.engine``)."""
    mod = importlib.import_module(module)
    if not hasattr(mod, "__path__"):
        assert module in documented_modules(), f"{where}: {module} is not a documented module: import from its package"
        assert not name or name in module_names(module), (
            f"{where}: {name} is not a public name of {module} (in its __all__ and not exported by its package)"
        )
        return
    if name:
        sub = importlib.util.find_spec(f"{module}.{name}")
        is_package = sub is not None and sub.submodule_search_locations is not None
        assert name in mod.__all__ or is_package, f"{where}: {name} is not in {module}.__all__"
        getattr(mod, name)


def test_the_import_rule_refuses_internals():
    """The rule above can fail: a module that is not documented, a documented module's constant (not one of the
    classes and functions documented there), and a name its package exports (imported from the package, not the
    module) are refused."""
    assert "mpadrc.sim.engine" not in documented_modules()
    assert "mpadrc.sim.references" in documented_modules() and "mpadrc.linear.theorem" in documented_modules()
    names = module_names("mpadrc.sim.references")
    assert "ConstantReference" in names and "REF_CONSTANT" not in names  # a kernel constant, not a class
    assert "closed_loop" not in module_names("mpadrc.linear.loop")  # the package's, imported from mpadrc.linear


SUBPACKAGES = PACKAGES[1:]


@pytest.mark.parametrize("package", ["mpadrc", *SUBPACKAGES])
def test_all_names_resolve_and_are_public(package):
    """Each ``__all__`` lists names that exist, once, none private (no leading underscore)."""
    mod = importlib.import_module(package)
    names = list(mod.__all__)
    assert len(names) == len(set(names)), [n for n in names if names.count(n) > 1]
    assert not [n for n in names if n.startswith("_") and n != "__version__"]
    for n in names:
        getattr(mod, n)


def test_sim_exports_what_it_owns():
    import mpadrc.sim as sim
    from mpadrc.sim import engine, references, result, scenario, signals

    assert sim.simulate is engine.simulate and sim.SimulationResult is result.SimulationResult
    assert sim.load_scenario is scenario.load_scenario and sim.Metrics is result.Metrics
    # the references and the wind profiles are their modules' (documented there), not the package's
    assert not {"ConstantReference", "QuinticReference", "default_flapping", "WhiteNoise"} & set(sim.__all__)
    assert {"ConstantReference", "QuinticReference"} <= set(module_names("mpadrc.sim.references"))
    assert "default_flapping" not in module_names("mpadrc.sim.references")  # the paper study's (its plant package)
    assert {"WhiteNoise", "GustyWind"} <= set(module_names("mpadrc.sim.signals"))
    with pytest.raises(AttributeError, match="no attribute 'ConstantReference'"):
        sim.ConstantReference  # noqa: B018
    assert sim.references is references and sim.signals is signals  # the submodules, as attributes
    # the compiled-kernel plumbing stays in its module
    assert not {"reference_kernel", "wind_kernel", "REF_CONSTANT", "REF_SEGMENTS", "WIND_NONE"} & set(sim.__all__)
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        sim.nope  # noqa: B018


def test_the_surface_is_curated():
    """The packages' ``__all__`` hold the entry points (issue 20: about 150 names over the core, ``mpadrc.linear``
    at most 40); the rest is public in documented submodules or internal to its module."""
    import mpadrc.linear

    assert len(mpadrc.linear.__all__) <= 40
    internal = {
        "mpadrc.campaign": {"QUANTILES", "STATUSES", "RunContext", "context_for", "draw_sample", "study_path"},
        "mpadrc.report": {"DEFAULT_OUT", "DEFAULT_STUDY", "REPORT_FILES"},
        "mpadrc.config": {"read_toml", "check_out_dir", "STUDY_GROUP"},
        "mpadrc.controllers": {"ANTI_WINDUP_RULES", "INPUT_BLOCKS"},
    }
    for package, names in internal.items():
        assert not names & set(importlib.import_module(package).__all__), package


def _submodules(package):
    """(qualified name, short name, parent package) of every submodule under ``package``, recursively."""
    import pkgutil

    for info in pkgutil.iter_modules(package.__path__, package.__name__ + "."):
        if info.name.endswith(".__main__"):  # running it is the command line, not a library module
            continue
        mod = importlib.import_module(info.name)
        yield info.name, info.name.rsplit(".", 1)[1], package
        if info.ispkg:
            yield from _submodules(mod)


def test_no_submodule_is_shadowed_by_a_package_attribute():
    """``import mpadrc.x.y as m`` gives the module y: no package binds a function (or anything not a module) to
    the name of one of its submodules (``mpadrc.linear.closed_loop`` was the function of that name)."""
    import types

    found = list(_submodules(mpadrc))
    assert "mpadrc.linear.loop" in {q for q, _, _ in found} and len(found) > 50
    shadowed = [q for q, short, parent in found if not isinstance(getattr(parent, short), types.ModuleType)]
    assert not shadowed, shadowed
