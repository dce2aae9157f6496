"""Sphinx configuration of mpadrc's documentation site.

Build (strict: every warning is an error), from the checkout's root::

    python -m sphinx -W --keep-going -b html docs build/docs

The pages document the checkout's own ``src/`` (put first on the path, also for the notebook kernels). The
notebooks and the gallery pages are executed at build time in quick mode (``MPADRC_QUICK=1``), so every number and
figure on the site is computed by the code it documents. The API reference is generated here from the ``__all__``
of every package (``docs/api/generated/``, rebuilt on each run and not committed): a public name added to a package
gets its page without editing the docs. MathJax is served from the site itself (``sphinx-mathjax-offline``), so the
built pages need no network.
"""

from __future__ import annotations

import importlib
import inspect
import os
import shutil
import sys
from pathlib import Path

from sphinx.errors import PycodeError
from sphinx.pycode import ModuleAnalyzer

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
SRC = ROOT / "src"
sys.path.insert(0, str(SRC))
# The notebook kernels are subprocesses: they see the same source, quick mode and Jupyter's inline figures.
os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(SRC), os.environ.get("PYTHONPATH", "")) if p)
os.environ["MPADRC_QUICK"] = "1"
os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"

import mpadrc  # noqa: E402  (after the path is set)

# -- project -----------------------------------------------------------------------------------------------------
project = "mpadrc"
author = "mpadrc developers"
copyright = "2026, mpadrc developers"
release = mpadrc.__version__
version = release

# -- extensions --------------------------------------------------------------------------------------------------
extensions = [
    "myst_nb",  # Markdown (myst-parser) and notebooks, executed at build time
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",  # copies MathJax into _static/mathjax: no CDN
]
templates_path = ["_templates"]
exclude_patterns = ["_build", "build", "jupyter_execute", "**/.ipynb_checkpoints", "_templates"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"

# -- Markdown ----------------------------------------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3  # [Key reference](#key-reference) in files.md

# -- notebooks (myst-nb) -----------------------------------------------------------------------------------------
nb_execution_mode = os.environ.get("MPADRC_DOCS_EXECUTE", "force")  # "off" for a fast look at the text only
nb_execution_timeout = 900
nb_execution_raise_on_error = True  # a notebook that fails fails the build
nb_execution_show_tb = True
nb_merge_streams = True
nb_ipywidgets_js = {}  # the CDN scripts would break the offline site; widgets show their static fallback
# a widget's view has no static rendering: show what the cell also offers (its figure, its text)
nb_mime_priority_overrides = [
    ("html", "application/vnd.jupyter.widget-view+json", None),
    ("html", "application/vnd.jupyter.widget-state+json", None),
]

# -- API (autodoc, autosummary, numpydoc) ------------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
numpydoc_show_class_members = False  # autodoc lists the members; numpydoc's tables would list them twice
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# -- maths, offline ----------------------------------------------------------------------------------------------
mathjax_path = "mathjax/tex-chtml.js"  # relative: _static/mathjax/, copied there by sphinx-mathjax-offline

# -- HTML --------------------------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"mpadrc {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "header_links_before_dropdown": 5,
    "show_toc_level": 2,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_context = {"default_mode": "light"}  # the theme's stored mode is empty on file:// (a console error)
html_show_sourcelink = False
html_copy_source = False
html_last_updated_fmt = None

# -- the API pages, generated from __all__ ----------------------------------------------------------------------
PACKAGES = (
    "mpadrc.plants",
    "mpadrc.controllers",
    "mpadrc.linear",
    "mpadrc.sim",
    "mpadrc.campaign",
    "mpadrc.design",
    "mpadrc.export",
    "mpadrc.report",
    "mpadrc.plotting",
    "mpadrc.config",
    "mpadrc.cli",
    "mpadrc_gouvea2023.plant",
    "mpadrc_gouvea2023.wing",
    "mpadrc_gouvea2023.readings",
    "mpadrc_gouvea2023.report",
    "mpadrc_gouvea2023.validation",
)
API = DOCS / "api" / "generated"


def _kind(obj: object) -> str:
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if inspect.isfunction(obj) or inspect.isbuiltin(obj):
        return "function"
    if inspect.ismodule(obj):
        return "module"
    return "data"


def _data_entry(package: str, name: str, obj: object) -> str:
    """A module-level constant: its value and where it is defined (a re-exported constant has no docstring)."""
    value = repr(obj)
    if len(value) > 160:
        value = value[:150] + " ..."
    home, doc = package, []
    for m in _defining_modules(package):
        if getattr(sys.modules[m], name, None) is not obj:
            continue
        try:
            analyzer = ModuleAnalyzer.for_module(m)
            analyzer.analyze()
        except PycodeError:
            continue
        if name in analyzer.tagorder:  # assigned there, not imported
            home, doc = m, list(analyzer.find_attr_docs().get(("", name), []))
            break
    lines = [f".. py:data:: {name}", f"   :value: {value}", ""]
    lines += [f"   {line}" for line in doc if line.strip()] + ([""] if doc else [])
    lines.append(f"   Defined in ``{home}``.")
    return "\n".join(lines) + "\n"


def _defining_modules(package: str) -> list[str]:
    """The modules of ``package`` imported so far, deepest first (where a re-exported constant is bound)."""
    return sorted((m for m in sys.modules if m.startswith(package + ".")), key=lambda m: -m.count("."))


def _autosummary(names: list[str], toctree: bool = True) -> str:
    head = ".. autosummary::\n" + ("   :toctree: .\n" if toctree else "") + "   :nosignatures:\n\n"
    return head + "".join(f"   {n}\n" for n in names) + "\n"


def _section(title: str) -> str:
    return f"{title}\n{'-' * len(title)}\n\n"


def _load_packages():
    """``tests/_packages.py``: the one list of the packages and of the documented submodules."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("_packages", ROOT / "tests" / "_packages.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_PACKAGES = _load_packages()


def _module_names(package: str) -> dict[str, list[str]]:
    """``{submodule: [names]}``: the public names of each documented submodule of ``package`` (the classes and
    functions it defines and lists in its ``__all__`` that the package itself does not export)."""
    out: dict[str, list[str]] = {}
    for sub in _PACKAGES.documented_modules():
        if sub.rsplit(".", 1)[0] == package and (names := _PACKAGES.module_names(sub)):
            out[sub] = names
    return out


def _package_page(package: str, also_documented: dict[int, str]) -> str:
    """RST of one package: its docstring, then a table per kind of every name of its ``__all__``."""
    mod = importlib.import_module(package)
    kinds: dict[str, list[str]] = {"class": [], "exception": [], "function": [], "data": [], "module": []}
    for name in mod.__all__:
        kinds[_kind(getattr(mod, name))].append(name)
    out = [
        f"{package}\n{'=' * len(package)}\n\n",
        f".. automodule:: {package}\n   :no-members:\n\n",
        f".. currentmodule:: {package}\n\n",
    ]
    if package == "mpadrc":
        # the facade re-exports names of the subpackages: link to their one page, document only its own names
        elsewhere = [
            n
            for n in mod.__all__
            if id(getattr(mod, n)) in also_documented and _kind(getattr(mod, n)) not in ("data", "module")
        ]
        out.append(_section("Names documented in their subpackage"))
        out.append("".join(f"* :py:obj:`{n} <{also_documented[id(getattr(mod, n))]}.{n}>`\n" for n in elsewhere) + "\n")
        for k in ("class", "exception", "function"):
            kinds[k] = [n for n in kinds[k] if n not in elsewhere]
        if kinds["module"]:
            out.append(_section("Subpackages"))
            out.append("".join(f"* :doc:`mpadrc.{n} <mpadrc.{n}>`\n" for n in kinds["module"]) + "\n")
    for kind, title in (("class", "Classes"), ("exception", "Exceptions"), ("function", "Functions")):
        if kinds[kind]:
            out += [_section(title), _autosummary(kinds[kind])]
    if kinds["data"]:
        out.append(_section("Constants"))
        out += [_data_entry(package, n, getattr(mod, n)) + "\n" for n in kinds["data"]]
    if modules := _module_names(package):
        example = next(iter(modules))
        out.append(_section("Public in their modules"))
        out.append(
            "What the entry points return, take and are built from, and groups of like classes: public in their "
            f"modules (import them from there, e.g. ``from {example} import {modules[example][0]}``), not exported "
            "by the package.\n\n"
        )
        for sub, names in modules.items():
            out.append(f"``{sub}``\n\n")
            out.append(_autosummary([f"{sub[len(package) + 1 :]}.{n}" for n in names]))
    return "".join(out)


def _sync(folder: Path, files: dict[str, bytes], keep: set[str] = frozenset()) -> None:
    """Make ``folder`` hold exactly ``files`` (name -> content) besides ``keep``, rewriting only what changed.

    Unchanged files keep their modification time, so a second build of an up-to-date site re-reads nothing."""
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.iterdir():
        if old.name not in files and old.name not in keep:
            shutil.rmtree(old) if old.is_dir() else old.unlink()
    for name, content in files.items():
        path = folder / name
        if not path.is_file() or path.read_bytes() != content:
            path.write_bytes(content)


def write_api_pages() -> None:
    """docs/api/generated/<package>.rst for mpadrc and every subpackage; autosummary writes the page of each name
    beside them (``<package>.<name>.rst``); pages of names no longer public are removed."""
    owner: dict[int, str] = {}
    for package in PACKAGES:
        mod = importlib.import_module(package)
        for name in mod.__all__:
            obj = getattr(mod, name)
            if _kind(obj) not in ("data", "module"):
                owner.setdefault(id(obj), package)
    pages, stubs = {}, set()
    for package in ("mpadrc", *PACKAGES):
        mod = importlib.import_module(package)
        pages[f"{package}.rst"] = _package_page(package, owner).encode()
        for name in mod.__all__:
            obj = getattr(mod, name)
            if _kind(obj) in ("class", "exception", "function") and (package != "mpadrc" or id(obj) not in owner):
                stubs.add(f"{package}.{name}.rst")
        stubs |= {f"{sub}.{n}.rst" for sub, names in _module_names(package).items() for n in names}
    _sync(API, pages, keep=stubs)


write_api_pages()
# the notebooks are the gallery's pages: a copy inside the source folder (Sphinx reads nothing outside it)
_sync(DOCS / "gallery" / "notebooks", {f.name: f.read_bytes() for f in sorted((ROOT / "notebooks").glob("*.ipynb"))})
