"""The documentation site as a reader's browser shows it, offline.

The site is built once per session with the strict command of ``docs/getting-started.md`` (``python -m sphinx -W
--keep-going -b html docs OUT``: every warning an error, the notebooks and gallery executed in quick mode) into
``$MPADRC_DOCS_OUT`` when set (``.ci/run`` points it at ``build/docs``, which its own strict build then finds up
to date), else a temporary folder.  Headless Chromium (``tests/_browser_helpers.py``) opens every page but the
per-name API pages (three of those are sampled; all of them are checked without a browser): every image loads,
no console error, every internal link reaches a built file (and its anchor), the maths is typeset by MathJax,
and no request leaves ``file://``.  Without the ``docs`` extra the tests skip and say how to install it.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from _browser_helpers import chromium, require_chromium
from _packages import PACKAGES, documented_modules, module_names

ROOT = Path(__file__).resolve().parents[2]
DOCS_MODULES = ("sphinx", "myst_parser", "myst_nb", "numpydoc", "pydata_sphinx_theme", "sphinx-mathjax-offline")
missing = [m for m in DOCS_MODULES if importlib.util.find_spec(m) is None]
if missing:
    pytest.skip(
        f"the docs extra is not installed ({', '.join(missing)} missing): pip install -e '.[docs]'",
        allow_module_level=True,
    )
require_chromium()

_PAGE_JS = """() => ({
  images: Array.from(document.images).map(i => ({src: i.getAttribute('src'), ok: i.complete && i.naturalWidth > 0})),
  links: Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href')),
  ids: Array.from(document.querySelectorAll('[id]')).map(e => e.id),
  math: document.querySelectorAll('.math').length,
  typeset: document.querySelectorAll('mjx-container').length,
  raw_tex: Array.from(document.querySelectorAll('.math')).filter(e => !e.querySelector('mjx-container'))
                .map(e => e.textContent.slice(0, 60)),
})"""


@pytest.fixture(scope="session")
def site(tmp_path_factory) -> Path:
    """The built site: the strict Sphinx build of docs/ (its log in ``sphinx.log`` beside it on failure)."""
    out = (
        Path(os.environ["MPADRC_DOCS_OUT"])
        if os.environ.get("MPADRC_DOCS_OUT")
        else tmp_path_factory.mktemp("docs") / "html"
    )
    env = {**os.environ, "MPADRC_QUICK": "1"}
    env.pop("MPADRC_DOCS_EXECUTE", None)  # the gallery's figures are part of what is tested
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", str(ROOT / "docs"), str(out)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, f"the strict docs build failed:\n{proc.stderr[-6000:]}"
    return out


def _pages(site: Path) -> list[Path]:
    """Every page but the API's per-name pages, and three of those (a class, a function, a dataclass)."""
    every = sorted(site.rglob("*.html"))
    per_name = [p for p in every if p.parent.name == "generated" and p.stem.count(".") >= 2]
    sample = [
        site / "api" / "generated" / f"{n}.html"
        for n in ("mpadrc.plants.MechanicalPlant", "mpadrc.linear.stability_window", "mpadrc.sim.Metrics")
    ]
    pages = [p for p in every if p not in per_name and p.relative_to(site).parts[0] != "_static"]
    return [p for p in pages if p.name not in ("search.html", "genindex.html")] + sample


@pytest.fixture(scope="module")
def visited(site) -> dict[str, dict]:
    """Each page opened in Chromium: what it shows, what it logged and which requests it tried."""
    out: dict[str, dict] = {}
    with chromium() as browser:
        ctx = browser.new_context(viewport={"width": 1400, "height": 900})
        for path in _pages(site):
            page = ctx.new_page()
            errors: list[str] = []
            outside: list[str] = []
            page.on("console", lambda m, e=errors: e.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda x, e=errors: e.append(str(x)))
            page.on("requestfailed", lambda r, e=errors: e.append(f"request failed: {r.url}"))

            def off_machine(route, o=outside):
                o.append(route.request.url)
                route.abort()

            page.route(re.compile(r"^(?!file://).*"), off_machine)
            page.goto(path.as_uri(), wait_until="load")  # images, scripts and styles loaded
            page.evaluate("() => document.fonts.ready.then(() => true)")
            if page.evaluate("() => document.querySelectorAll('.math').length") > 0:  # MathJax has typeset
                page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise")
                page.evaluate("() => MathJax.startup.promise.then(() => true)")
            shown = page.evaluate(_PAGE_JS)
            out[path.relative_to(site).as_posix()] = {**shown, "errors": errors, "outside": outside}
            page.close()
        ctx.close()
    return out


def test_the_site_has_its_parts(site, visited) -> None:
    """Getting started, the user guide, the gallery (with every notebook) and the API reference were built and
    visited (so the checks below cannot pass on an empty site)."""
    names = set(visited)
    for page in (
        "index.html",
        "getting-started.html",
        "equations.html",
        "theorem1.html",
        "plants.html",
        "gallery/index.html",
        "api/index.html",
        "api/generated/mpadrc.linear.html",
        "changelog.html",
    ):
        assert page in names, page
    notebooks = sorted(p.stem for p in (ROOT / "notebooks").glob("*.ipynb"))
    assert notebooks and all(f"gallery/notebooks/{n}.html" in names for n in notebooks)
    assert len(list(site.rglob("*.html"))) > 200  # one page per public class and function


def test_every_image_loads(visited) -> None:
    broken = {p: [i["src"] for i in v["images"] if not i["ok"]] for p, v in visited.items()}
    assert not {p: b for p, b in broken.items() if b}, broken


def _draws(source: Path) -> bool:
    """Whether the code of a notebook or a MyST code-cell page draws a figure (pyplot, a ``*_plot`` or ``.plot``
    call, or a figure shown as a cell's value)."""
    if source.suffix == ".ipynb":
        cells = json.loads(source.read_text(encoding="utf-8"))["cells"]
        code = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
    else:
        code = "\n".join(re.findall(r"```\{code-cell\}[^\n]*\n(.*?)```", source.read_text(encoding="utf-8"), re.S))
    return re.search(r"\bplt\.|plot\(|\.figure\s*$", code, re.M) is not None


def test_figures_are_shown_where_code_draws_them(visited) -> None:
    """Every notebook and page whose code draws shows its executed figure (an image the build wrote)."""
    sources = [
        *(ROOT / "docs" / "gallery").glob("*.md"),
        *(ROOT / "notebooks").glob("*.ipynb"),
        ROOT / "docs" / "getting-started.md",
    ]
    built = {
        s: (Path("gallery/notebooks") / s.name if s.suffix == ".ipynb" else s.relative_to(ROOT / "docs"))
        for s in sources
    }
    drawing = {s: built[s].with_suffix(".html").as_posix() for s in sources if _draws(s)}
    assert len(drawing) >= 9, drawing  # six of the seven notebooks, the three examples, getting started
    without = [p for p in drawing.values() if not any("_images/" in (i["src"] or "") for i in visited[p]["images"])]
    assert not without, f"pages whose code draws but show no figure: {without}"


def test_no_console_errors(visited) -> None:
    errors = {p: v["errors"] for p, v in visited.items() if v["errors"]}
    assert not errors, errors


def test_no_request_leaves_the_machine(visited) -> None:
    """Every script, style sheet, font and image comes from the site's own files (MathJax included)."""
    outside = {p: v["outside"] for p, v in visited.items() if v["outside"]}
    assert not outside, outside


def test_every_internal_link_resolves(site, visited) -> None:
    """A relative link reaches a built file, and its #anchor an element of that page."""
    ids: dict[Path, set[str]] = {}

    def ids_of(path: Path) -> set[str]:
        if path not in ids:
            ids[path] = set(re.findall(r'\bid="([^"]+)"', path.read_text(encoding="utf-8")))
        return ids[path]

    bad, checked = [], 0
    for page, v in visited.items():
        here = site / page
        for href in v["links"]:
            u = urlparse(href)
            if u.scheme or u.netloc:
                continue  # a link out (the changelog's format) is not a request: nothing is fetched
            target = (here.parent / unquote(u.path)).resolve() if u.path else here
            if target.is_dir():
                target = target / "index.html"
            checked += 1
            if not target.is_file():
                bad.append(f"{page}: {href} (no file)")
            elif u.fragment and unquote(u.fragment) not in (v["ids"] if target == here else ids_of(target)):
                bad.append(f"{page}: {href} (no anchor)")
    assert checked > 500
    assert not bad, bad[:40]


def test_the_maths_is_typeset(visited) -> None:
    """The equations page has display maths, and MathJax turned every formula into its output elements."""
    eq = visited["equations.html"]
    assert eq["math"] >= 10 and eq["typeset"] >= eq["math"], (eq["math"], eq["typeset"])
    untypeset = {p: v["raw_tex"] for p, v in visited.items() if v["raw_tex"]}
    assert not untypeset, untypeset


def test_every_public_name_has_its_entry(site) -> None:
    """Each name of each package's ``__all__`` is documented (its anchor ``package.name`` exists), or, for a name
    the facade ``mpadrc`` re-exports, documented in the subpackage that owns it; subpackages have their page; each
    public name of a documented submodule has its anchor ``module.name``."""
    anchors: set[str] = set()
    for page in (site / "api" / "generated").glob("*.html"):
        anchors |= set(re.findall(r'\bid="(mpadrc[\w.]*)"', page.read_text(encoding="utf-8")))
    missing = []
    for package in PACKAGES:
        mod = importlib.import_module(package)
        for name in mod.__all__:
            if hasattr(getattr(mod, name), "__path__"):
                ok = (site / "api" / "generated" / f"{package}.{name}.html").is_file()
            else:
                ok = f"{package}.{name}" in anchors or (
                    package == "mpadrc" and any(f"{p}.{name}" in anchors for p in PACKAGES[1:])
                )
            if not ok:
                missing.append(f"{package}.{name}")
    for module in documented_modules():  # the public names of the documented submodules (tests/_packages.py)
        missing += [f"{module}.{n}" for n in module_names(module) if f"{module}.{n}" not in anchors]
    assert not missing, missing
