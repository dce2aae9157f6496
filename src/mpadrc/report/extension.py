"""Study extensions: the report sections a study package adds to the core's generic ones.

A study file names its extension in ``[study] extension`` (a module path, e.g. ``"mypackage.report"``); the module
exposes ``EXTENSION``, a :class:`ReportExtension`.  The core imports it when the study is computed (never
before: a study without one loads nothing), and runs, in this order:

* ``plant`` in place of the core's plant section (:mod:`mpadrc.report.sections.plant_model`), when given;
* ``theorem_subsections``: sections appended to the Theorem 1 section as its subsections, computed after the
  simulations (which they may reuse through the section results computed so far);
* ``sections``: sections of their own, numbered after the linear-versus-nonlinear section.

A section is a module (or any object) with ``plan(study, cfg) -> WorkUnits`` and ``compute(study, cfg, ctx,
progress)`` (the plant section) or ``compute(study, cfg, ctx, out, progress)`` (the others; ``out`` maps the
keys of the sections computed so far to their :class:`~mpadrc.report.results.SectionResult`).  ``prefetch``,
when given, is a picklable function run in a helper process beside the sections; its future is
``ctx.prefetched``.

Two hooks serve the core's Theorem 1 section for a plant whose parameters the study knows: ``enclosure(scen,
percent, model)`` returns a rigorous :class:`~mpadrc.linear.certificate.SymbolicInertia` of the scenario
plant's ``M`` under its model ``model`` (a name of :func:`~mpadrc.plants.protocol.plant_models`), over a box
of +/- ``percent`` % of its parameters when ``percent`` is not None, or None to use the core's
:func:`~mpadrc.linear.certificate.plant_enclosure`; ``parameter_box(scen, tun, cfg)`` returns a
:class:`~mpadrc.linear.sweep.PointSweep` over such a box, or None for none.

``wording`` (a :class:`Wording`) is how the core's generic sections name what only the study knows: its plant
(its own word in place of ``"plant"``), its parameter box, its tunings, its reference, the figures its runs are
counterparts of, and a premise its study states; a study
without an extension gets the generic words.  Everything else a section prints (units, models, numbers) comes
from the plant and the results.

One hook serves the core's linear-versus-nonlinear section (:mod:`mpadrc.report.sections.validation`) for a
study that validates plants of its own set-up: with ``[validation] plant = "study"`` the section runs the cases
of ``validation(study, cfg)``, a :class:`ValidationPlan` (the names in ``[validation] cases`` are the hook's to
read), in place of each scenario's plant.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from mpadrc.errors import ConfigError

__all__ = [
    "ReportExtension",
    "ValidationCase",
    "ValidationPlan",
    "Wording",
    "load_extension",
    "study_extension",
    "wording",
]


@dataclass(frozen=True)
class Wording:
    """The study's words in the core's generic sections (the defaults: any study's).

    Attributes
    ----------
    plant : str
        What a scenario's plant is called in captions (``"plant"``; a study may name it its own way).  A study that
        names it other than ``"plant"`` also has it in the Theorem 1 section's title ("Theorem 1 for the arm").
    parameter_box : str
        The name of the parameter box the extension's ``parameter_box`` sweeps and ``enclosure`` encloses, in
        captions (the paper study: ``"the Table 1 parameter box"``).
    tunings : str
        What the analysed tunings are, in the ``theorem_tunings`` caption before the workbench's proposal.
    premise : str
        A clause the study adds to the statement of Theorem 1's omitted premise ("'omega0 chosen conveniently'
        must mean c0 B beta0 << omega0; CLAUSE."), empty for none.
    tuning_names : mapping of str to str
        How the study names a tuning entry in a column head (the paper study: ``"mp-adrc"`` is ``"Table 2"``);
        an entry not listed is named by itself.
    reference : str
        What the scenarios' reference is, in the design-space question ("... tracking of the REFERENCE").
    figures : mapping of (str, str) to str
        ``(scenario, controller entry) -> what its simulation figure is the counterpart of`` (the paper study:
        ``"the paper's Figs. 11, 13, 15"``), for the simulation captions; a run not listed has none.
    simulations_title : str
        The simulation section's title (the paper study: ``"Simulations 1 and 2"``).
    proposal_note : str
        Appended to the workbench proposal's label after the scenario it was designed on (the paper study:
        ``"; not the paper's"``).
    """

    plant: str = "plant"
    parameter_box: str = "the study's parameter box"
    tunings: str = "the scenario's entries"
    premise: str = ""
    tuning_names: Mapping[str, str] = field(default_factory=dict)
    reference: str = "reference"
    figures: Mapping[tuple[str, str], str] = field(default_factory=dict)
    simulations_title: str = "Simulations"
    proposal_note: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "tuning_names", MappingProxyType(dict(self.tuning_names)))
        object.__setattr__(self, "figures", MappingProxyType(dict(self.figures)))


@dataclass(frozen=True)
class ReportExtension:
    """What a study package adds to a report (see the module docstring).

    Attributes
    ----------
    plant : object or None
        The plant section replacing the core's.
    plant_stage : str
        The progress line of that section.
    theorem_subsections : tuple of (str, object)
        ``(key, section)`` pairs, subsections of the Theorem 1 section.
    sections : tuple of (str, object)
        ``(key, section)`` pairs, sections after the linear-versus-nonlinear one.
    prefetch : callable or None
        Work run beside the sections (its future is ``ctx.prefetched``).
    enclosure : callable or None
        ``(scen, percent, model) -> SymbolicInertia or None`` (``model``: a name of the scenario plant's
        :func:`~mpadrc.plants.protocol.plant_models`).
    parameter_box : callable or None
        ``(scen, tun, cfg) -> PointSweep or None``.
    validation : callable or None
        ``(study, cfg) -> ValidationPlan``: the cases of ``[validation] plant = "study"``.
    wording : Wording
        The study's words in the generic sections.
    settings : mapping of str to mapping of str to Field
        Tables of the study file's own keys, ``{section: {key: field}}`` (:mod:`mpadrc.config.schema` fields):
        checked as the core's keys are, ``[quick.SECTION]`` included, and read by the extension's sections as
        ``cfg.get(section, key)``.  A section the core has already is refused.
    grid_sizes : callable or None
        ``(mode) -> {(section, key): (evaluations, how counted, cap, what one is)}``: the sizes of the grids the
        study's own keys ask for (``mode`` maps each section to its resolved keys), refused up front over their
        cap as the core's grids are (:data:`~mpadrc.report.study.GRID_CAPS`).
    design_space : mapping of str to mapping or None
        The design-space section's grid by mode (``"full"``, ``"quick"``: ``Ts``, ``duration``, ``transient_s``,
        ``noise_fractions``) in place of the one derived from the first scenario.
    numbered : bool
        True: the sections keep their fixed numbers (the paper study's report, whose numbers its text cites);
        False: they are numbered in order.
    own_plant : str
        Non-empty: the study judges its own plant, and replacing it (``mpadrc report --plant``) is refused with
        this reason.
    """

    plant: Any = None
    plant_stage: str = "plant"
    theorem_subsections: tuple[tuple[str, Any], ...] = ()
    sections: tuple[tuple[str, Any], ...] = ()
    prefetch: Callable[[], Any] | None = None
    enclosure: Callable[..., Any] | None = None
    parameter_box: Callable[..., Any] | None = None
    validation: Callable[..., Any] | None = None
    wording: Wording = field(default_factory=Wording)
    settings: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    grid_sizes: Callable[[Mapping[str, Mapping[str, Any]]], Mapping[tuple[str, str], tuple[Any, ...]]] | None = None
    design_space: Mapping[str, Mapping[str, Any]] | None = None
    numbered: bool = False
    own_plant: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "settings", MappingProxyType({s: MappingProxyType(dict(f)) for s, f in self.settings.items()})
        )


def wording(ctx: Any) -> Wording:
    """The :class:`Wording` of the study computed in ``ctx`` (a :class:`~mpadrc.report.results.StudyContext`, or
    None): its extension's, else the generic one."""
    ext = None if ctx is None else getattr(ctx, "extension", None)
    return Wording() if ext is None else ext.wording


@dataclass(frozen=True)
class ValidationCase:
    """One validated plant and hold point of the linear-versus-nonlinear section.

    The three runs are callables, so that a study runs its own set-up through the core's functions
    (:mod:`mpadrc.sim.validation`); the section passes them the ``[validation]`` keys they share.

    Attributes
    ----------
    label : str
        The case's row label, progress line and summary key.
    key : str
        The figure's name is ``validation_KEY``.
    where : str
        The caption's plant (``"... on WHERE at AT"``).
    at : str
        The caption's hold point.
    sinusoids : callable
        ``(frequencies_hz=, settle_s=, min_window_s=, tolerance=) -> SinusoidValidation``
        (:func:`mpadrc.sim.validation.validate_sinusoids` with the case's plant, hold point and gains).
    step : callable
        ``(fit_window=, tolerance=) -> StepValidation`` (:func:`mpadrc.sim.validation.validate_step`).
    stability : callable
        ``() -> StabilityValidation`` (:func:`mpadrc.sim.validation.validate_stability`).
    axis_labels : tuple or None
        The entries of the sinusoid table's "driven axis" column, by axis index; None: the plant's axis names.
    """

    label: str
    key: str
    where: str
    at: str
    sinusoids: Callable[..., Any]
    step: Callable[..., Any]
    stability: Callable[[], Any]
    axis_labels: tuple[Any, ...] | None = None


@dataclass(frozen=True)
class ValidationPlan:
    """The cases of the linear-versus-nonlinear section and the wording of its tables.

    Attributes
    ----------
    cases : tuple of ValidationCase
        The validated plants and hold points, in table order.
    column : str
        The tables' first column header (what a case is: ``"plant"``).
    amplitude : str
        The sinusoid caption's parenthesis (``"amplitude 0.001 per axis"``).
    note : str
        The sinusoid table's note (the set-up).
    """

    cases: tuple[ValidationCase, ...]
    column: str
    amplitude: str
    note: str


def _beside(name: str, folder: str | Path | None):
    """The module ``name`` imported with ``folder`` searched after ``sys.path`` (None when it is not there)."""
    import sys

    if folder is None:
        return None
    top = name.split(".")[0]
    base = Path(folder)
    if not ((base / f"{top}.py").is_file() or (base / top / "__init__.py").is_file()):
        return None
    sys.path.append(str(base))
    try:
        return importlib.import_module(name)
    finally:
        if str(base) in sys.path:
            sys.path.remove(str(base))


def load_extension(name: str, folder: str | Path | None = None) -> ReportExtension | None:
    """The :class:`ReportExtension` of the module ``name`` (``""``: None); ConfigError naming the key when the
    module cannot be imported or has no ``EXTENSION`` of that type.

    ``name`` is an installed module, or one beside the study file: ``folder`` (the study file's) is searched after
    ``sys.path``, as a plant factory ``module:function`` is found beside the file that names it."""
    if not name:
        return None
    try:
        mod = importlib.import_module(name)
    except ImportError as exc:
        mod = _beside(name, folder)
        if mod is None:
            where = f" (installed, or beside the study file in {folder})" if folder is not None else ""
            raise ConfigError(f"[study] extension: cannot import {name!r}{where}: {exc}") from None
    ext = getattr(mod, "EXTENSION", None)
    if not isinstance(ext, ReportExtension):
        raise ConfigError(f"[study] extension: {name!r} has no EXTENSION (a mpadrc.report.extension.ReportExtension)")
    return ext


def study_extension(study: Any, cfg: Any) -> ReportExtension:
    """The extension of ``study`` (a :class:`~mpadrc.report.study.ReportStudy`) named by ``cfg``'s ``[study]
    extension`` (installed, or beside the study file), or an empty one."""
    folder = Path(study.path).parent if getattr(study, "path", "") else None
    return load_extension(cfg.get("study", "extension"), folder) or ReportExtension()
