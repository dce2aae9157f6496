"""Every public function and class is documented, and every parameter is named in its docstring.

After python-control's ``control/tests/docstrings_test.py``: the test walks ``__all__`` of :mod:`mpadrc` and of
every subpackage; for each public function, each public class (its ``__init__`` when the class writes one) and
each public method a class defines, the docstring exists and names every parameter (a word match: ``q``,
``omega0``, ``*args``, ``**kwargs``).  The parameters of a frozen dataclass are its fields, documented where they
are declared, so its generated ``__init__`` is not checked.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re

import pytest

PACKAGES = ("mpadrc", "mpadrc.campaign", "mpadrc.cli", "mpadrc.config", "mpadrc.controllers", "mpadrc.design",
            "mpadrc.export", "mpadrc.linear", "mpadrc.plants", "mpadrc.plotting", "mpadrc.report", "mpadrc.sim")

#: Modules whose docstrings are being rewritten elsewhere at the time of writing: their undocumented
#: parameters are listed in PENDING below (and only theirs).
PENDING_MODULES = re.compile(r"^mpadrc\.(linear\.|cli\.(theorem|tune)\.|plotting\.tuning\.|"
                             r"report\.(compute|progress|results|build|sections)\.)")

#: Known faults, by qualified name, in the modules of PENDING_MODULES only.  Remove a name once its docstring
#: names every parameter: the test fails while a name here is already fully documented, so the set only shrinks.
PENDING = {
    # mpadrc.linear.batch
    "mpadrc.linear.batch.closed_loop_batch",
    "mpadrc.linear.batch.theorem1_batch",
    # mpadrc.linear.certificate
    "mpadrc.linear.certificate.Certificate.as_dict",
    "mpadrc.linear.certificate.ConstantInertia.enclose",
    "mpadrc.linear.certificate.ConstantInertia.inertia",
    "mpadrc.linear.certificate.SampledLipschitzInertia.create",
    "mpadrc.linear.certificate.SampledLipschitzInertia.enclose",
    "mpadrc.linear.certificate.SampledLipschitzInertia.inertia",
    "mpadrc.linear.certificate.SymbolicInertia.create",
    "mpadrc.linear.certificate.SymbolicInertia.enclose",
    "mpadrc.linear.certificate.plant_enclosure",
    # mpadrc.linear.closed_loop
    "mpadrc.linear.loop.ClosedLoop.ss",
    "mpadrc.linear.loop.plant_ss",
    # mpadrc.linear.eso
    "mpadrc.linear.eso.eso_error_ss",
    # mpadrc.linear.frequency
    "mpadrc.linear.frequency.loop_frequency_response",
    "mpadrc.linear.frequency.paper_error_maps",
    "mpadrc.linear.frequency.sampled_frequency_response",
    # mpadrc.linear.gershgorin
    "mpadrc.linear.discs.GershgorinResult.contains",
    # mpadrc.linear.maps
    "mpadrc.linear.maps.stability_map",
    # mpadrc.linear.margins
    "mpadrc.linear.margins.actuator_margins",
    "mpadrc.linear.margins.broken_loop",
    "mpadrc.linear.margins.loop_margins",
    "mpadrc.linear.margins.siso_margins",
    # mpadrc.linear.polynomial
    "mpadrc.linear.polynomial.closed_loop_polynomials",
    # mpadrc.linear.proposal
    "mpadrc.linear.proposal.TuningProposal.as_dict",
    "mpadrc.linear.proposal.propose_tuning",
    # mpadrc.linear.region
    "mpadrc.linear.region.StabilityRegion.boundary",
    "mpadrc.linear.region.StabilityRegion.contains",
    "mpadrc.linear.region.StabilityRegion.disc_inside",
    "mpadrc.linear.region.StabilityRegion.disc_scale_interval",
    "mpadrc.linear.region.StabilityRegion.membership",
    "mpadrc.linear.region.StabilityRegion.scale_interval",
    "mpadrc.linear.region.upper_edge_series",
    # mpadrc.linear.rootlocus
    "mpadrc.linear.rootlocus.root_locus",
    # mpadrc.linear.sampled
    "mpadrc.linear.sampled.max_stable_Ts",
    "mpadrc.linear.sampled.sampled_loop",
    # mpadrc.linear.theorem
    "mpadrc.linear.theorem.Condition.as_dict",
    "mpadrc.linear.theorem.CorrectedTheorem1Result.as_dict",
    "mpadrc.linear.theorem.Theorem1Result.condition",
    "mpadrc.linear.theorem.nominal_disturbance_gain",
    "mpadrc.linear.theorem.resolve_c0",
    # mpadrc.linear.tuning
    "mpadrc.linear.tuning.WindowSweep.edges",
    "mpadrc.linear.tuning.siso_window",
    # mpadrc.linear.verdict
    "mpadrc.linear.summary.Verdict.as_dict",
    "mpadrc.linear.summary.verdict",
    # mpadrc.linear.window
    "mpadrc.linear.window.StabilityWindow.contains",
    # mpadrc.plotting.tuning
    "mpadrc.plotting.tuning.stability_map_plot",
    "mpadrc.plotting.tuning.stability_window_plot",
    "mpadrc.plotting.tuning.window_sweep_plot",
    # mpadrc.report.build
    "mpadrc.report.build.build_report",
    # mpadrc.report.results
    "mpadrc.report.results.SectionResult.subsection",
    "mpadrc.report.results.SectionResult.subsection_heading",
    "mpadrc.report.results.SectionResult.table",
    "mpadrc.report.results.StudyResults.section",
    "mpadrc.report.results.StudyResults.table",
    "mpadrc.report.results.Table.as_dict",
    "mpadrc.report.results.Table.column",
}


def _public_objects() -> dict[str, object]:
    """Qualified name -> public function or class, over the ``__all__`` of every package."""
    out = {}
    for package in PACKAGES:
        mod = importlib.import_module(package)
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.isfunction(obj) or inspect.isclass(obj):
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
        if (inspect.isfunction(init) and not dataclasses.is_dataclass(obj)
                and init.__qualname__.startswith(obj.__qualname__ + ".")):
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
    for name in ("mpadrc.sim.engine.simulate", "mpadrc.controllers.modified_plant.mp_adrc",
                 "mpadrc.plants.wing.WingModel", "mpadrc.report.build.build_report"):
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
    left = {k: v for k, v in faults.items() if k not in PENDING}
    assert not left, "\n".join(f"{k}: {v}" for k, v in sorted(left.items()))


def test_pending_lists_only_the_modules_being_rewritten():
    assert not [q for q in PENDING if not PENDING_MODULES.match(q)]


def test_pending_shrinks(faults):
    """A name in PENDING that is now fully documented (or gone) must leave PENDING."""
    done = sorted(PENDING - set(faults))
    assert not done, "documented now, remove from PENDING: " + ", ".join(done)
