"""The packages import one way (docs/architecture.md, "Layers"): a module imports only from layers below its own.

Every ``import mpadrc...`` / ``from mpadrc... import`` of every source file is read with :mod:`ast`, those
inside functions (lazy imports) included, and mapped to its unit: a subpackage (``mpadrc.sim``), a top-level
module (``mpadrc.params``) or the top-level package itself (``mpadrc``, a lazy facade whose ``__init__`` imports
nothing of the package).  A unit may import a unit of a strictly lower rank; siblings of one rank (``sim`` and
``export``, ``design`` and ``campaign``) do not import each other.  The few upward imports are listed in
EXCEPTIONS with their reason, and each must still exist (so the list does not rot).
"""

from __future__ import annotations

import ast
import re
import tokenize
from pathlib import Path

import pytest

import mpadrc

SRC = Path(mpadrc.__file__).resolve().parent

#: Lower imports higher (docs/architecture.md): params <- plants <- config <- controllers <- {linear, sim}
#: <- plotting <- report <- cli, with export, design and campaign between the analysis and the figures.
RANK = {
    "mpadrc": 0,
    "errors": 0,
    "_validate": 1,
    "_procs": 1,
    "_progress": 1,
    "_cache": 1,
    "_forkserver_preload": 2,
    "params": 2,
    "plants": 3,
    "config": 4,
    "controllers": 5,
    "linear": 6,
    "sim": 7,
    "export": 7,
    "design": 8,
    "campaign": 8,
    "plotting": 9,
    "report": 10,
    "cli": 11,
    "__main__": 12,
}

#: (importing file relative to the package, imported unit) -> why the import goes up.  All are lazy (inside a
#: function), so importing the lower package never loads the higher one.
EXCEPTIONS = {
    ("config/schema.py", "campaign"): "file_reference() collects the schema each file loader owns (docs/files.md)",
    ("config/schema.py", "report"): "file_reference() collects the schema each file loader owns (docs/files.md)",
    ("config/schema.py", "sim"): "file_reference() collects the schema each file loader owns (docs/files.md)",
    ("sim/result.py", "plotting"): "SimulationResult.plot(), a convenience that delegates to plotting.result_plot",
}


def unit_of_file(path: Path) -> str:
    rel = path.relative_to(SRC)
    if len(rel.parts) == 1:
        return "mpadrc" if rel.name == "__init__.py" else rel.stem
    return rel.parts[0]


def unit_of_import(module: str, name: str | None = None) -> str:
    """The unit of ``import module`` or of ``from module import name``."""
    parts = module.split(".")
    if len(parts) > 1:
        return parts[1]
    if name is not None and ((SRC / name).is_dir() or (SRC / f"{name}.py").is_file()):
        return name  # from mpadrc import plotting / _validate
    return "mpadrc"


def imports(path: Path) -> list[tuple[int, str, bool]]:
    """(line, imported unit, lazy) for every mpadrc import in the file at ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    top = {id(node) for node in tree.body}
    out = []
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.ImportFrom)
            and node.level == 0
            and node.module
            and node.module.split(".")[0] == "mpadrc"
        ):
            units = (
                {unit_of_import(node.module, a.name) for a in node.names}
                if node.module == "mpadrc"
                else {unit_of_import(node.module)}
            )
        elif isinstance(node, ast.Import):
            units = {unit_of_import(a.name) for a in node.names if a.name.split(".")[0] == "mpadrc"}
        else:
            continue
        out += [(node.lineno, u, id(node) not in top) for u in units]
    return out


FILES = sorted(p for p in SRC.rglob("*.py") if p.name != "_wing_generated.py")


def upward_imports() -> dict[tuple[str, str], list[str]]:
    found: dict[tuple[str, str], list[str]] = {}
    for path in FILES:
        src = unit_of_file(path)
        for line, dst, lazy in imports(path):
            if dst != src and RANK[dst] >= RANK[src]:
                key = (path.relative_to(SRC).as_posix(), dst)
                found.setdefault(key, []).append(f"{key[0]}:{line}{' (lazy)' if lazy else ''} imports {dst}")
    return found


def test_every_unit_has_a_rank():
    units = {unit_of_file(p) for p in FILES} | {u for p in FILES for _, u, _ in imports(p)}
    assert units <= set(RANK), sorted(units - set(RANK))


def test_the_parser_sees_imports():
    """Known imports are found (so the next test cannot pass on nothing)."""
    assert "plants" in {u for _, u, _ in imports(SRC / "linear" / "plant.py")}
    assert ("_validate", False) in {(u, lazy) for _, u, lazy in imports(SRC / "params.py")}
    assert ("plotting", True) in {(u, lazy) for _, u, lazy in imports(SRC / "sim" / "result.py")}


def test_no_upward_import():
    found = upward_imports()
    unlisted = [msg for key, msgs in found.items() if key not in EXCEPTIONS for msg in msgs]
    assert not unlisted, "\n".join(unlisted)


def test_exceptions_are_lazy_and_still_needed():
    found = upward_imports()
    assert not [key for key in EXCEPTIONS if key not in found], "an exception is gone: remove it from EXCEPTIONS"
    assert not [m for key in EXCEPTIONS for m in found[key] if not m.endswith("(lazy) imports " + key[1])]


@pytest.mark.parametrize(
    "path", [p for p in FILES if RANK[unit_of_file(p)] < RANK["plotting"]], ids=lambda p: p.relative_to(SRC).as_posix()
)
def test_nothing_below_plotting_imports_matplotlib(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    names += [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module]
    assert not [n for n in names if n.split(".")[0] == "matplotlib"]


# ------------------------------------------------------------------ the core names no paper's plant
#: Words that name the paper's plant, its parameter sets or its study: none may appear in any token of the core
#: (code, strings, docstrings, comments), so that a maintainer opening ``src/mpadrc`` reads a control library.
#: The paper itself stays cited where the core implements its equations (MP-ADRC, Eq. (25)-(43)).
PAPER_WORDS = re.compile(r"(?i)\b(wing's|wings?|ornithopters?|WingModel|WingParams|AeroParams|gouvea2023\w*|sim[12])\b")


def _paper_words(path: Path) -> list[tuple[int, str]]:
    """(line, word) of every paper word in a token of the file at ``path``."""
    out = []
    with path.open("rb") as fh:
        for tok in tokenize.tokenize(fh.readline):
            if tok.type in (tokenize.NAME, tokenize.STRING, tokenize.COMMENT) or tok.type == getattr(
                tokenize, "FSTRING_MIDDLE", -1
            ):
                for m in PAPER_WORDS.finditer(tok.string):
                    out.append((tok.start[0] + tok.string[: m.start()].count("\n"), m.group(0)))
    return out


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.relative_to(SRC).as_posix())
def test_the_core_names_no_paper_plant(path):
    """Nothing in the core names the wing, its sets or its scenarios (issue 20): the wing is the paper study's
    plant, offered by name through the entry point ``mpadrc.plants``."""
    found = _paper_words(path)
    assert not found, f"{path.relative_to(SRC)}: " + ", ".join(f"line {ln} {w!r}" for ln, w in found[:8])


def test_the_paper_word_finder_sees_the_words(tmp_path):
    """The finder is not blind (so the test above cannot pass on nothing): a name, a docstring, a comment and an
    f-string part are each found; a word that merely contains the letters is not."""
    f = tmp_path / "m.py"
    f.write_text(
        '''"""Doc of the Wing."""\nx = WingModel  # the sim1 set\ny = f"{x} wing\'s"\nz = "swing, following"\n'''
    )
    assert [w for _, w in _paper_words(f)] == ["Wing", "WingModel", "sim1", "wing's"]
    study = Path(mpadrc.__file__).resolve().parent.parent / "mpadrc_gouvea2023" / "plant" / "wing.py"
    assert _paper_words(study), "the study's own wing module names the wing"


# ------------------------------------------------------------------ the study package beside the core
STUDY = Path(mpadrc.__file__).resolve().parent.parent / "mpadrc_gouvea2023"
STUDY_FILES = sorted(STUDY.rglob("*.py"))


def _mpadrc_imports(path: Path):
    """(line, module, names) of every ``mpadrc...`` import of the file (names None for ``import x``)."""
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name, None


def test_the_core_never_imports_the_study():
    """The core knows no paper: no module of ``mpadrc`` imports the paper study's package (a study is found
    through the entry point ``mpadrc.studies`` and a study file's ``[study] extension``, by name)."""
    assert STUDY_FILES, "the study package is where the layout says"
    found = [
        f"{p.relative_to(SRC)}:{line}"
        for p in FILES
        for line, mod, _ in _mpadrc_imports(p)
        if mod.split(".")[0] == "mpadrc_gouvea2023"
    ]
    assert not found, found


def test_the_study_uses_the_public_api_only():
    """Every name the study imports from the core is public: no module path with a leading underscore, and each
    name listed in its module's ``__all__`` (or a public submodule)."""
    import importlib
    import importlib.util

    bad = []
    for p in STUDY_FILES:
        for line, mod, names in _mpadrc_imports(p):
            if mod.split(".")[0] != "mpadrc":
                continue
            where = f"{p.relative_to(STUDY.parent)}:{line} {mod}"
            if any(part.startswith("_") for part in mod.split(".")):
                bad.append(f"{where} (private module)")
                continue
            m = importlib.import_module(mod)
            for n in names or ():
                public = n in getattr(m, "__all__", ()) or (
                    not n.startswith("_") and hasattr(m, "__path__") and importlib.util.find_spec(f"{mod}.{n}")
                )
                if not public:
                    bad.append(f"{where}: {n}")
    assert not bad, "\n".join(bad)
