"""Report study files (TOML): what a report computes, validated strictly before any computation.

A study names the scenarios (``arm-sim.toml``... relative to the study file, or bundled names),
the controller entries to simulate, the tunings to analyse and the sizes of
every grid; ``[quick]`` holds smaller sizes for tests and CI.  ``mpadrc report`` without ``--study`` builds
:func:`mpadrc.config.default_study` (an installed study package's own study, else the core's ``two-link-arm``).

Every key is checked by the schema engine of every file (:mod:`mpadrc.config.schema`, :func:`report_schema`):
an unknown section or key, a wrong type, an impossible value (a grid of 0 points, a percentage of 100, a reversed
range), an unknown parameter set or a controller entry missing from a scenario raises
:class:`~mpadrc.errors.ConfigError` naming the key (``[simulation] duratoin: unknown key; valid: ...``).

Defaults: :data:`DEFAULTS`; the keys of :data:`DERIVED` (None there) are derived when a study leaves them out,
from the study's own plants, designs and sample times (:func:`derive_defaults`, resolved by
:meth:`ReportStudy.config`): hold points inside the plant's working range in the axis's own unit, the maps and
beta0 ranges around the designs' omega0, p and beta0, frequency ranges ending at or below the Nyquist frequency.
A study may set every one of them explicitly.

Format (every section but ``[study]`` optional)::

    [study]        title, scenarios (names or paths, relative to the study file), kappa, c0, description,
                   extension (a module whose EXTENSION adds the study's own sections and keys,
                   mpadrc.report.extension)
    [plant]        range_points (per axis of the working range)
    [eso]          n_omega, omega_range (relative to omega0, two numbers)
    [theorem]      tunings (mp-adrc entries), envelope_grid (points per axis of the plant's working range,
                   one per axis: [n_q1, n_q2, ...]),
                   trajectory_points, box_percent, box_hold, box_random
    [closed_loop]  window_grid, window_hold, Ts_range, Ts_grid, approx_beta0_range, approx_points,
                   map_b_range, map_b_points, map_omega0_range, map_p_range, map_points,
                   rootlocus_range, rootlocus_points
    [tuning]       propose (the workbench's own proposal, mpadrc.linear.proposal), design_scenario,
                   points_hold, gain_margin, noise_limit
    [frequency]    n_omega, omega_range (rad/s), marks_hz, noise_hz, margins, mu_points, margin_points
    [simulation]   duration (default: each scenario's), controllers (entries of every scenario), plot_points
    [validation]   enabled, plant ("scenarios", the default: each scenario's plant at q0 with its hold axis at
                   each hold value, with k, p, omega0, Ts and step (one entry per axis), derived from the
                   first design when left out; "study": the cases of the study extension's validation hook,
                   mpadrc.report.extension), cases (the names that hook reads), amplitude, frequencies_hz,
                   settle_s, min_window_s, tolerance, step_fit_window, step_tolerance (mpadrc.sim.validation)
    [campaign]     file (a campaign study, mpadrc.campaign; "" for none), runs, workers, duration
    [SECTION]      the study extension's own tables (ReportExtension.settings)
    [quick]        sub-tables with the same keys as the sections above, replacing them in quick mode
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from mpadrc.config import bundled_file, default_study, file_errors, read_toml, resolve_relative
from mpadrc.config import schema as sc_
from mpadrc.controllers.registry import controller_type
from mpadrc.errors import InputError
from mpadrc.sim.scenario import Scenario, load_scenario, scenario_path

__all__ = [
    "DEFAULTS",
    "DERIVED",
    "derive_defaults",
    "ReportStudy",
    "StudyConfig",
    "load_report_study",
    "study_path",
    "default_out",
    "report_schema",
]

# The keys of each section (mpadrc.config.schema); cross-key rules (a scenario's entries, angles inside the
# working range, counts per axis) are checked by ReportStudy.from_dict once the scenarios are loaded.
_DEG = (
    "hold points on the hold axis (the plant's second; a one-axis plant's first): degrees on an angle axis, the "
    "axis's own unit otherwise, inside every scenario's working range; default derived from that range"
)
_AUTO = "default derived from the plants, the designs and Ts (mpadrc.report.study.derive_defaults)"
_AUTO_LOOP = (
    'plant = "scenarios": default derived from the validated loop\'s slowest pole '
    '(mpadrc.report.study.derive_defaults); plant = "study": required'
)
_AUTO_VAL = 'plant = "scenarios": default derived from the first design (mpadrc.report.study.derive_defaults)'
_FIELDS: dict[str, dict[str, sc_.Field]] = {
    "study": {
        "title": sc_.string("Study"),
        "scenarios": sc_.list_of(
            sc_.string(nonempty=True),
            None,
            distinct=True,
            doc="required: scenario files (relative to the study) or bundled names",
        ),
        "kappa": sc_.positive(10.0),
        "c0": sc_.positive(1.0, high=1.0),
        "description": sc_.string(""),
        "extension": sc_.string(
            "", doc="a module whose EXTENSION (mpadrc.report.extension.ReportExtension) adds the study's own sections"
        ),
    },
    "plant": {
        "range_points": sc_.integer(9, low=2),
    },
    "eso": {
        "n_omega": sc_.integer(400, low=10),
        "omega_range": sc_.list_of(
            sc_.positive(), None, length=2, increasing=True, doc="[low, high] times omega0; " + _AUTO
        ),
    },
    "theorem": {
        "tunings": sc_.list_of(sc_.string(nonempty=True), ["mp-adrc"], distinct=True),
        "envelope_grid": sc_.list_of(
            sc_.integer(low=1), 9, scalar=True, doc="points per axis: one count for every axis, or one per axis"
        ),
        "trajectory_points": sc_.integer(41, low=2),
        "box_percent": sc_.positive(10.0, high=100.0, high_open=True),
        "box_hold": sc_.list_of(sc_.number(), None, doc=_DEG),
        "box_random": sc_.integer(0, low=0),
    },
    "closed_loop": {
        "window_grid": sc_.integer(481, low=10),
        "window_hold": sc_.list_of(sc_.number(), None, doc=_DEG),
        "Ts_range": sc_.list_of(sc_.positive(), None, length=2, increasing=True, doc="[low, high]; " + _AUTO),
        "Ts_grid": sc_.integer(121, low=4),
        "approx_beta0_range": sc_.list_of(sc_.positive(), None, length=2, increasing=True, doc="[low, high]; " + _AUTO),
        "approx_points": sc_.integer(49, low=2),
        "map_b_range": sc_.list_of(sc_.positive(), None, length=2, increasing=True, doc="[low, high]; " + _AUTO),
        "map_b_points": sc_.integer(49, low=2),
        "map_omega0_range": sc_.list_of(sc_.positive(), None, length=2, increasing=True, doc="[low, high]; " + _AUTO),
        "map_p_range": sc_.list_of(sc_.positive(), None, length=2, increasing=True, doc="[low, high]; " + _AUTO),
        "map_points": sc_.integer(31, low=2),
        "rootlocus_range": sc_.list_of(sc_.positive(), None, length=2, increasing=True, doc="[low, high]; " + _AUTO),
        "rootlocus_points": sc_.integer(80, low=2),
    },
    "tuning": {
        "propose": sc_.boolean(True),
        "design_scenario": sc_.string(""),
        "points_hold": sc_.list_of(sc_.number(), None, doc=_DEG),
        "gain_margin": sc_.number(2.0, low=1.0),
        "noise_limit": sc_.positive(None),
    },
    "frequency": {
        "n_omega": sc_.integer(300, low=10),
        "omega_range": sc_.list_of(sc_.positive(), None, length=2, increasing=True, doc="[low, high] rad/s; " + _AUTO),
        "marks_hz": sc_.list_of(sc_.positive(), None, doc=_AUTO),
        "noise_hz": sc_.list_of(sc_.positive(), None, doc=_AUTO),
        "margins": sc_.boolean(True),
        "mu_points": sc_.integer(200, low=10),
        "margin_points": sc_.integer(3000, low=50),
    },
    "simulation": {
        "duration": sc_.positive(None),
        "controllers": sc_.list_of(
            sc_.string(nonempty=True), None, distinct=True, doc="default: the entries every scenario has"
        ),
        "plot_points": sc_.integer(600, low=50),
    },
    "validation": {
        "enabled": sc_.boolean(True),
        "plant": sc_.string(
            "scenarios",
            choices=("scenarios", "study"),
            doc='"study": the cases of the study extension\'s validation hook (mpadrc.report.extension)',
        ),
        "cases": sc_.list_of(
            sc_.string(nonempty=True),
            [],
            nonempty=False,
            distinct=True,
            doc='plant = "study": the names of the cases, read by the study extension\'s validation hook',
        ),
        "hold": sc_.list_of(sc_.number(), None, doc=_DEG),
        "k": sc_.positive(None, doc=_AUTO_VAL),
        "p": sc_.positive(None, doc=_AUTO_VAL),
        "omega0": sc_.positive(None, doc=_AUTO_VAL),
        "Ts": sc_.positive(None, doc=_AUTO_VAL),
        "amplitude": sc_.positive(1e-3),
        "step": sc_.list_of(sc_.number(), None, doc=_AUTO_VAL),
        "frequencies_hz": sc_.list_of(sc_.positive(), None, doc=_AUTO_LOOP),
        "settle_s": sc_.positive(None, doc=_AUTO_LOOP),
        "min_window_s": sc_.positive(None, doc=_AUTO_LOOP),
        "tolerance": sc_.positive(0.05),
        "step_fit_window": sc_.list_of(
            sc_.positive(), None, length=2, increasing=True, doc="[low, high] s; " + _AUTO_LOOP
        ),
        "step_tolerance": sc_.positive(0.10),
    },
    "campaign": {
        "file": sc_.string(""),
        "runs": sc_.integer(40, low=1),
        "workers": sc_.integer(2, low=0),
        "duration": sc_.positive(None),
    },
}
_SECTIONS = tuple(_FIELDS)


def _fields(extension: Any = None) -> dict[str, Mapping[str, sc_.Field]]:
    """The core's keys by section, and the tables of ``extension``'s own keys
    (:attr:`~mpadrc.report.extension.ReportExtension.settings`; a section the core has is refused)."""
    own = dict(getattr(extension, "settings", None) or {})
    clash = sorted(set(own) & set(_FIELDS))
    if clash:
        raise InputError(f"[study] extension: its settings name the core's section(s) {clash}; use a table of its own")
    return {**_FIELDS, **own}


def report_schema(extension: Any = None) -> sc_.Schema:
    """The keys of a report study file (``[quick.SECTION]`` tables take the same keys), with the tables of the
    study extension's own keys when ``extension`` (a :class:`~mpadrc.report.extension.ReportExtension`) has any."""
    return sc_.Schema({s: sc_.Table(f) for s, f in _fields(extension).items()})


#: Default values of every key, by section.
DEFAULTS: Mapping[str, Mapping[str, Any]] = MappingProxyType(
    {s: MappingProxyType({k: f.default for k, f in spec.items()}) for s, spec in _FIELDS.items()}
)


@dataclass(frozen=True)
class StudyConfig:
    """The resolved settings of one mode (full or quick) of a study: ``section -> key -> value``."""

    quick: bool
    values: Mapping[str, Mapping[str, Any]]

    def __getitem__(self, section: str) -> Mapping[str, Any]:
        return self.values[section]

    def get(self, section: str, key: str) -> Any:
        """The resolved value of ``key`` in ``[section]``."""
        return self.values[section][key]

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """Section -> key -> value, JSON-ready (tuples as lists)."""
        return {s: {k: (list(v) if isinstance(v, tuple) else v) for k, v in d.items()} for s, d in self.values.items()}


@dataclass(frozen=True, eq=False)
class ReportStudy:
    """A validated study file: its settings, the quick overrides and the loaded scenarios."""

    path: str
    title: str
    base: Mapping[str, Mapping[str, Any]]
    quick_overrides: Mapping[str, Mapping[str, Any]]
    scenarios: tuple[Scenario, ...]
    text: str = field(default="", repr=False)
    plant_override: tuple[Any, str | None] = (None, None)

    def config(self, quick: bool = False) -> StudyConfig:
        """The settings with ``[quick]`` applied when ``quick``, every derived default (:data:`DERIVED`) computed
        from the study's plants, designs and sample times (:func:`derive_defaults`); computed once per mode."""
        cache = self.__dict__.setdefault("_configs", {})
        if bool(quick) not in cache:
            vals = {s: dict(v) for s, v in self.base.items()}
            if quick:
                for s, over in self.quick_overrides.items():
                    vals[s].update(over)
            derive_defaults(vals, self.scenarios)
            cache[bool(quick)] = StudyConfig(
                quick=quick, values=MappingProxyType({s: MappingProxyType(v) for s, v in vals.items()})
            )
        return cache[bool(quick)]

    def scenario(self, name: str) -> Scenario:
        """The study's scenario called ``name`` (KeyError when there is none)."""
        for s in self.scenarios:
            if s.name == name:
                return s
        raise KeyError(name)

    @classmethod
    @file_errors
    def from_dict(
        cls, data: Mapping[str, Any], source: str = "", text: str = "", *, plant: Any = None, params: str | None = None
    ) -> ReportStudy:
        """Validate a parsed study document (ConfigError naming the key) into :meth:`create`'s call.

        ``data``: the parsed TOML; ``source``: the file it came from (relative scenario paths resolve against
        its folder); ``text``: the file's text (kept for the report).  ``plant``, ``params``: as in
        :meth:`create` (``mpadrc report --plant``, ``--params`` give a name or file).
        """
        if not isinstance(data, Mapping):
            raise InputError("a study must be a table")
        settings = {k: v for k, v in data.items() if k != "quick"}
        return cls.create(
            settings=settings, quick=data.get("quick"), plant=plant, params=params, source=source, text=text
        )

    @classmethod
    @file_errors
    def create(
        cls,
        scenarios: Sequence[Any] | None = None,
        *,
        settings: Mapping[str, Mapping[str, Any]] | None = None,
        quick: Mapping[str, Mapping[str, Any]] | None = None,
        plant: Any = None,
        params: str | None = None,
        source: str = "",
        text: str = "",
    ) -> ReportStudy:
        """A validated study from Python objects; a study file is read into the same call (:meth:`from_dict`).

        Parameters
        ----------
        scenarios : sequence, optional
            The study's scenarios, each a :class:`~mpadrc.sim.scenario.Scenario`, a scenario file (a bundled name
            or a path, relative to ``source``'s folder) or a scenario document (a dict of its tables); default
            the names of ``settings``' ``[study] scenarios``.
        settings : mapping
            The study file's tables, ``{section: {key: value}}`` (module docstring; ``[study] title`` at least,
            and ``scenarios`` unless given above), checked as the file's keys are.
        quick : mapping, optional
            The ``[quick]`` sub-tables.
        plant : plant object, str or mapping, optional
            Replace every scenario's plant (and the campaign's): an object of the plant protocol
            (``MechanicalPlant.from_functions(...)``, ``LinearPlant(...)``, ``mpadrc.plant(...)``; the scenarios'
            own ``[plant]`` tables are then not used), or a ``[plant]`` table or ``--plant`` string.
        params : str, optional
            The parameter set of a named plant (``--params``); not with a plant object.
        source, text : str
            The study file and its text (for relative paths and the report); empty for none.

        Examples
        --------
        >>> import mpadrc
        >>> study = ReportStudy.create(
        ...     ["two-link-arm-sim"], settings={"study": {"title": "The arm"}, "campaign": {"file": ""}},
        ...     plant=mpadrc.plant("two-link-arm"),
        ... )
        >>> study.scenarios[0].axis_names
        ('shoulder', 'elbow')
        """
        from mpadrc.campaign import given
        from mpadrc.report.extension import load_extension

        data: dict[str, Any] = given.document(dict(settings or {}))
        given_scenarios: list[Any] | None = None
        if scenarios is not None:
            if isinstance(scenarios, (str, Path, Mapping)) or not isinstance(scenarios, Sequence):
                raise InputError("scenarios: must be a list of scenarios, scenario files or scenario documents")
            given_scenarios = list(scenarios)
            study_table = dict(data.get("study", {})) if isinstance(data.get("study", {}), Mapping) else {}
            study_table["scenarios"] = [
                str(s) if isinstance(s, (str, Path)) else f"<scenario {i}>" for i, s in enumerate(given_scenarios)
            ]
            data["study"] = study_table
        if quick is not None:
            data["quick"] = given.document(quick)
        folder = Path(source).parent if source else Path(".")
        named = data.get("study", {}).get("extension", "") if isinstance(data.get("study"), Mapping) else ""
        extension = load_extension(named, folder) if isinstance(named, str) else None  # its keys, checked too
        fields = _fields(extension)
        schema = report_schema(extension)
        parsed = {k: v for k, v in schema.check(data, extra=("quick",)).items() if k != "quick"}
        if "study" not in parsed or "scenarios" not in parsed["study"]:
            raise InputError("[study] scenarios: required (a list of scenario names or files)")
        quick_raw = data.get("quick", {})
        if not isinstance(quick_raw, Mapping):
            raise InputError("[quick] must be a table of [quick.SECTION] tables")
        quick = schema.check(quick_raw, prefix="quick.")
        if "study" in quick and "scenarios" in quick["study"]:
            raise InputError("[quick.study] scenarios: the quick study must use the same scenarios")
        base = {s: {k: f.default for k, f in fields[s].items()} for s in fields}
        for s, v in parsed.items():
            base[s].update(v)
        for s in fields:  # normalise defaults to the validated types
            for k, v in base[s].items():
                if v is not None and k not in parsed.get(s, {}):
                    base[s][k] = fields[s][k].check(v, sc_.where(s, k))
        if extension is not None and extension.own_plant and plant is not None:
            raise InputError(
                f"plant: {extension.own_plant}; give a study of your own with --study (e.g. a copy of the "
                "bundled two-link-arm.toml)"
            )
        scenarios = []
        for i, name in enumerate(base["study"]["scenarios"]):
            item = name if given_scenarios is None else given_scenarios[i]
            try:
                scenarios.append(_scenario(item, folder, plant, params))
            except ValueError as exc:
                raise InputError(f"[study] scenarios: {name!r}: {exc}") from None
        names = [s.name for s in scenarios]
        if len(set(names)) != len(names):
            raise InputError(f"[study] scenarios: two scenarios share a name: {names}")
        design = base["tuning"]["design_scenario"]
        if design and design not in names:
            raise InputError(
                f"[tuning] design_scenario: {design!r} is not a scenario of the study; valid: {', '.join(names)}"
            )
        for section, key in (("simulation", "controllers"), ("theorem", "tunings")):
            for mode in (base, {**base, **{k: {**base[k], **v} for k, v in quick.items()}}):
                for entry in mode[section][key] or ():
                    for scen in scenarios:
                        if entry not in scen.controllers:
                            raise InputError(
                                f"[{section}] {key}: scenario {scen.name!r} has no controller entry "
                                f"{entry!r}; valid: {', '.join(scen.controllers)}"
                            )
                        if key == "tunings" and not controller_type(scen.controllers[entry]["type"]).modified_plant:
                            raise InputError(
                                f"[theorem] tunings: {entry!r} is a {scen.controllers[entry]['type']} "
                                "entry; Theorem 1 applies to mp-adrc entries"
                            )
        for camp in (base["campaign"], {**base["campaign"], **quick.get("campaign", {})}):
            if camp["file"]:
                cpath = Path(camp["file"]) if Path(camp["file"]).is_absolute() else folder / camp["file"]
                if not cpath.is_file():
                    cpath = bundled_file(camp["file"]) or cpath
                if not cpath.is_file():
                    raise InputError(f"[campaign] file: campaign study not found: {camp['file']}")
                try:
                    from mpadrc.campaign import load_campaign_study

                    load_campaign_study(cpath, plant=plant, params=params)
                except ImportError:
                    raise InputError("[campaign] file: the campaign package (mpadrc.campaign) is missing") from None
                except ValueError as exc:
                    raise InputError(f"[campaign] file: {camp['file']}: {exc}") from None
        for scen in scenarios:
            for mode_duration in (
                base["simulation"]["duration"],
                quick.get("simulation", {}).get("duration", base["simulation"]["duration"]),
            ):
                if mode_duration is not None and scen.Ts >= mode_duration:
                    raise InputError(
                        f"[simulation] duration: must exceed the sample time Ts = {scen.Ts} of "
                        f"scenario {scen.name!r}, got {mode_duration}"
                    )
                if mode_duration is not None:
                    from mpadrc.sim.engine import check_integration

                    check_integration(
                        round(mode_duration / scen.Ts),
                        scen.substeps,
                        where="[simulation] duration",
                        periods_where="[simulation] duration",
                    )
        for scen in scenarios:
            for is_quick, mode in ((False, base), (True, {**base, **{s: {**base[s], **v} for s, v in quick.items()}})):
                grid = mode["theorem"]["envelope_grid"]
                if isinstance(grid, (list, tuple)) and len(grid) != scen.n:
                    raise InputError(
                        f"[theorem] envelope_grid: needs {scen.n} counts (one per axis of scenario "
                        f"{scen.name!r}'s plant), got {list(grid)}"
                    )
                _check_sizes(mode, scen, is_quick, extension)
        freeze = lambda d: MappingProxyType({s: MappingProxyType(v) for s, v in d.items()})  # noqa: E731
        study = cls(
            path=source,
            title=base["study"]["title"],
            base=freeze(base),
            quick_overrides=freeze(quick),
            scenarios=tuple(scenarios),
            text=text,
            plant_override=(plant, params),
        )
        for q in (False, True):  # every derived default computed, and every hold point checked, before any work
            cfg = study.config(q)
            _check_hold_points(cfg, scenarios)
            _check_validation(cfg["validation"], scenarios)
        return study


def _scenario(item: Any, folder: Path, plant: Any, params: str | None) -> Scenario:
    """One scenario of :meth:`ReportStudy.create`: ``item`` (a Scenario, a file relative to ``folder``, or a
    document) with ``plant`` (an object, a ``[plant]`` table or a ``--plant`` string) and ``params`` applied."""
    from mpadrc.campaign import given

    if isinstance(item, (str, Path)):
        ref = resolve_relative(str(item), folder, "scenario file")
        path = scenario_path(ref)
        if plant is None or isinstance(plant, (str, Mapping)):
            return load_scenario(ref, plant=plant, params=params)
        doc, where = read_toml(path)[0], str(path)
    elif isinstance(item, Scenario):
        if plant is None and params is None:
            return item
        doc, where = given.user_document(item), item.source
    elif isinstance(item, Mapping):
        doc, where = given.document(item), ""
    else:
        raise InputError(f"must be a Scenario, a scenario file or a scenario document, got {type(item).__name__}")
    return given.scenario_of(doc, plant, params, source=where)


#: The most work each grid of a study may ask for, in evaluations, and what one evaluation is: ``(cap, what one is,
#: its cost in seconds on the benchmark machine, roughly)``.  A study is refused up front when a grid's size (the
#: product of its counts: ``map_b_points x map_points``, ``envelope_grid`` over the plant's axes,
#: ``range_points ** n``) is over its cap, with the estimate.  Each cap is at least 50 times the bundled full
#: study's grid (``paper.toml``, ``two-link-arm.toml``), so that a finer grid than the paper's stays possible, and
#: stops a mistyped size (``map_points = 5000`` is 2.5*10^5 closed-loop eigenvalue problems a map, minutes; ``[eso]
#: n_omega = 300000000`` is ~40 GiB of frequency responses, ~143 B a point).
GRID_CAPS: dict[tuple[str, str], tuple[int, str, float]] = {
    ("plant", "range_points"): (10**6, "points of the working range (range_points ** n)", 2e-5),
    ("eso", "n_omega"): (10**6, "frequencies of the ESO responses (~143 B each)", 2e-5),
    ("theorem", "envelope_grid"): (10**5, "Theorem 1 evaluations (one per envelope point)", 5e-4),
    ("theorem", "trajectory_points"): (10**5, "Theorem 1 evaluations (one per trajectory point)", 5e-4),
    ("theorem", "box_random"): (10**5, "Theorem 1 evaluations (random box points)", 5e-4),
    ("closed_loop", "window_grid"): (10**5, "closed-loop eigenvalue problems of a window", 1e-4),
    ("closed_loop", "Ts_grid"): (10**4, "sampled-loop discretizations (expm and eigenvalues)", 2e-3),
    ("closed_loop", "approx_points"): (10**4, "closed-loop eigenvalue problems", 1e-4),
    ("closed_loop", "map_points"): (10**5, "closed-loop eigenvalue problems a map (map_b_points x map_points)", 1e-4),
    ("closed_loop", "rootlocus_points"): (10**4, "closed-loop eigenvalue problems of the root locus", 1e-4),
    ("frequency", "n_omega"): (10**6, "frequencies of the loop responses", 5e-5),
    ("frequency", "mu_points"): (10**4, "structured singular value bounds", 5e-3),
    ("frequency", "margin_points"): (10**6, "frequencies of the margin scan", 5e-5),
    ("simulation", "plot_points"): (10**6, "plotted points a curve", 1e-6),
}


def grid_sizes(mode: Mapping[str, Mapping[str, Any]], n: int) -> dict[tuple[str, str], tuple[int, str]]:
    """The size of each grid of :data:`GRID_CAPS` in one mode's configuration, for a plant of ``n`` axes:
    ``{(section, key): (evaluations, how they were counted)}``."""
    out: dict[tuple[str, str], tuple[int, str]] = {}
    pl, th, cl = mode["plant"], mode["theorem"], mode["closed_loop"]
    out[("plant", "range_points")] = (pl["range_points"] ** n, f"{pl['range_points']} ** {n}")
    grid = th["envelope_grid"]
    counts = [int(grid)] * n if not isinstance(grid, (list, tuple)) else [int(g) for g in grid]
    out[("theorem", "envelope_grid")] = (math.prod(counts), " x ".join(map(str, counts)))
    out[("closed_loop", "map_points")] = (
        cl["map_b_points"] * cl["map_points"],
        f"{cl['map_b_points']} x {cl['map_points']}",
    )
    for sec, key in GRID_CAPS:
        if (sec, key) not in out:
            out[(sec, key)] = (int(mode[sec][key]), str(mode[sec][key]))
    return out


def _check_sizes(mode: Mapping[str, Mapping[str, Any]], scen: Scenario, quick: bool, extension: Any = None) -> None:
    """Refuse a grid over its cap (:data:`GRID_CAPS`, and the study extension's ``grid_sizes``), or a plant too
    large for the dense analysis (:data:`mpadrc.linear.plant.MAX_ANALYSIS_N`), naming the key, the estimate and the
    limit."""
    from mpadrc.linear.plant import check_analysis_size

    check_analysis_size(scen.n, f"[study] scenarios: {scen.name!r}")
    sizes = {k: (size, how, *GRID_CAPS[k]) for k, (size, how) in grid_sizes(mode, scen.n).items()}
    if extension is not None and extension.grid_sizes is not None:
        sizes.update(extension.grid_sizes(mode))
    for (sec, key), (size, how, cap, what, each) in sizes.items():
        if size > cap:
            where = f"[quick] {sec}.{key}" if quick else f"[{sec}] {key}"
            raise InputError(
                f"{where}: {how} = {size:.3g} {what} (~{size * each:.2g} s; scenario {scen.name!r}), "
                f"over the cap {cap:.0e}; lower {key}"
            )


#: The keys whose default is derived at build time from the study's plants, designs and sample times (None in the
#: schema; :func:`derive_defaults` gives the rule of each).  A value given in the study file is used as it is.
DERIVED: tuple[tuple[str, str], ...] = (
    ("eso", "omega_range"),
    ("theorem", "box_hold"),
    ("closed_loop", "window_hold"),
    ("closed_loop", "Ts_range"),
    ("closed_loop", "approx_beta0_range"),
    ("closed_loop", "map_b_range"),
    ("closed_loop", "map_omega0_range"),
    ("closed_loop", "map_p_range"),
    ("closed_loop", "rootlocus_range"),
    ("tuning", "points_hold"),
    ("frequency", "omega_range"),
    ("frequency", "marks_hz"),
    ("frequency", "noise_hz"),
    ("simulation", "controllers"),
    ("validation", "hold"),
    ("validation", "k"),
    ("validation", "p"),
    ("validation", "omega0"),
    ("validation", "Ts"),
    ("validation", "step"),
    ("validation", "frequencies_hz"),
    ("validation", "settle_s"),
    ("validation", "min_window_s"),
    ("validation", "step_fit_window"),
)


def _floor125(x: float) -> float:
    """The largest number of the 1-2-5 series (1, 2, 5, 10, 20, ...) that is <= ``x`` (> 0)."""
    e = math.floor(math.log10(x))
    m = x / 10.0**e
    return (5.0 if m >= 5.0 else 2.0 if m >= 2.0 else 1.0) * 10.0**e


def _sig(x: float, digits: int = 3) -> float:
    return float(f"{x:.{digits}g}")


def _hold_range(scenarios) -> tuple[float, float, float, str]:
    """``(v0, lo, hi, unit)``: the hold axis's value at the first scenario's q0 and the part of the working range
    every scenario shares on that axis, in the study's hold-point unit (degrees on an angle axis)."""
    from mpadrc.report.sections.common import hold_index, hold_unit

    lo, hi = -math.inf, math.inf
    unit = hold_unit(scenarios[0])
    for scen in scenarios:
        k = hold_index(scen)
        wr = scen.plant().working_range
        a, b = float(wr.q_lo[k]), float(wr.q_hi[k])
        if hold_unit(scen) == "deg":
            a, b = math.degrees(a), math.degrees(b)
        lo, hi = max(lo, a), min(hi, b)
    if lo > hi:  # the scenarios share no hold-axis interval: the first's range (the check then names the other)
        k = hold_index(scenarios[0])
        wr = scenarios[0].plant().working_range
        lo, hi = float(wr.q_lo[k]), float(wr.q_hi[k])
        if unit == "deg":
            lo, hi = math.degrees(lo), math.degrees(hi)
    v0 = float(scenarios[0].q0[hold_index(scenarios[0])])
    v0 = math.degrees(v0) if unit == "deg" else v0
    return min(max(v0, lo), hi), lo, hi, unit


def _distinct(values) -> list[float]:
    out: list[float] = []
    for v in values:
        if all(abs(v - w) > 1e-12 * max(1.0, abs(w)) for w in out):
            out.append(float(v))
    return out


def _designs(vals, scenarios) -> list[tuple[Any, Any, Any]]:
    """``(scenario, Tuning, hold-point model at q0)`` of every ``[theorem] tunings`` entry of every scenario."""
    from mpadrc.report.sections.common import hold_model, tuning

    return [(scen, tuning(scen, e), hold_model(scen)) for scen in scenarios for e in vals["theorem"]["tunings"]]


def _fastest_slowest(designs) -> tuple[float, float]:
    """The largest and the smallest nonzero pole magnitude (rad/s) of the exact continuous loops of ``designs`` at
    q0 (:func:`mpadrc.linear.loop.closed_loop`)."""
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear import as_linearization
    from mpadrc.linear.loop import closed_loop

    fast, slow = 0.0, math.inf
    for scen, tun, lin in designs:
        poles = np.abs(closed_loop(as_linearization(lin), mp_adrc(tun.p, tun.omega0, tun.beta0_value, n=scen.n)).poles)
        poles = poles[poles > 1e-9 * max(1.0, float(poles.max()))]
        if poles.size:
            fast, slow = max(fast, float(poles.max())), min(slow, float(poles.min()))
    return fast, slow


def derive_defaults(vals: dict[str, dict[str, Any]], scenarios) -> None:
    """Fill every key of :data:`DERIVED` left None in ``vals`` (section -> key -> value, changed in place) from the
    study's ``scenarios``: their plants, the designs of ``[theorem] tunings`` and their sample times.

    Rules (``v0``: the hold axis at the first scenario's q0; ``[lo, hi]``: the working range all scenarios share on
    that axis, in degrees for an angle axis, else the axis's unit; designs: every ``[theorem] tunings`` entry of
    every scenario with its ``p``, ``omega0``, ``beta0`` and ``B = B(q0)``):

    * ``box_hold`` ``[v0, hi, lo]``; ``window_hold`` ``v0`` and the points half-way to and at each end of
      the range; ``points_hold`` ``v0`` and the half-way points; ``[validation] hold`` ``[v0]``.
    * ``map_omega0_range`` and ``map_p_range``: a decade either side of the designs' omega0 and p.
    * ``approx_beta0_range``, ``map_b_range``, ``rootlocus_range`` (``beta0 = b I``): two decades below the
      lower end and a decade above the upper end of Theorem 1's real section of K(p, omega0), loop gains in
      about ``(p/2, 0.878 omega0)`` (docs/theorem1.md), i.e. ``b`` from ``p_min / (2 sigma_max(B)) / 100`` to
      ``10 * 0.878 omega0_max / sigma_min(B)``, widened to a decade beyond the designs' own ``b``.
    * ``Ts_range``: from ``min(Ts/100, 0.01/omega0_max)`` to ``max(Ts * 100, 10/omega0_min)`` over the scenarios'
      ``Ts``: the sampled loop's limit (``omega0 Ts`` of order 1) lies inside.
    * ``[eso] omega_range`` (times omega0): ``[1e-3, 1e3]``, the top lowered to the Nyquist frequency
      ``pi / Ts`` of the fastest design (at least omega0 itself).
    * ``[frequency] omega_range``: a decade below the slowest of the reference frequencies and the exact loops'
      poles, to the lower of the Nyquist frequency ``pi / Ts`` (the smallest Ts of the study) and a decade past the
      fastest pole; ``marks_hz``: the references' frequencies (none for a constant reference); ``noise_hz``: three
      decades ending at the top of ``omega_range`` (1-2-5 values, Hz).
    * ``[simulation] controllers``: the entries every scenario has, in the first scenario's order.
    * ``[validation]`` with ``plant = "scenarios"``: ``p``,
      ``omega0`` of the first design, ``k`` the geometric mean of ``|diag(B(q) beta0)|`` at the hold point,
      ``Ts = min(Ts, 0.03 / omega0)`` (1-2-5, so that the sampled and continuous predictions agree) and
      ``step = amplitude`` with alternating signs per axis.  The run lengths from the slowest decay rate
      ``sigma`` of the validated loop (the exact continuous loop at the hold point with those gains, beta0_i =
      k / B_ii): ``settle_s = min_window_s = 10 / sigma`` (the start-up decayed to e^-10), ``step_fit_window``
      ``[4, 12] / sigma`` (where the slowest mode is left alone), and six ``frequencies_hz`` log-spaced from
      ``sigma / 5`` to ``4 sigma`` (in Hz: ``/ 2 pi``; at most a twentieth of the sampling rate), two significant
      digits, none an octave of another.  With ``plant = "study"`` nothing is derived (the study gives them).
    """
    from mpadrc.report.sections.common import hold_model, hold_points, hold_values

    v0, lo, hi, _ = _hold_range(scenarios)
    holds = {
        ("theorem", "box_hold"): [v0, hi, lo],
        ("closed_loop", "window_hold"): [v0, v0 + 0.5 * (hi - v0), hi, v0 + 0.5 * (lo - v0), lo],
        ("tuning", "points_hold"): [v0, v0 + 0.5 * (hi - v0), v0 + 0.5 * (lo - v0)],
        ("validation", "hold"): [v0],
    }
    for (sec, key), points in holds.items():
        if vals[sec][key] is None:
            vals[sec][key] = _distinct(points)
    if vals["simulation"]["controllers"] is None:
        vals["simulation"]["controllers"] = [
            e for e in scenarios[0].controllers if all(e in scen.controllers for scen in scenarios[1:])
        ]
    design_keys = [k for k in DERIVED if k[0] in ("eso", "closed_loop", "frequency") and vals[k[0]][k[1]] is None]
    v = vals["validation"]
    need_validation = (
        v["enabled"] and v["plant"] == "scenarios" and any(v[k] is None for k in ("k", "p", "omega0", "Ts", "step"))
    )
    need_times = (
        v["enabled"]
        and v["plant"] == "scenarios"
        and any(v[k] is None for k in ("frequencies_hz", "settle_s", "min_window_s", "step_fit_window"))
    )
    if not design_keys and not need_validation and not need_times:
        return
    designs = _designs(vals, scenarios)
    ps = [t.p for _, t, _ in designs]
    ws = [t.omega0 for _, t, _ in designs]
    Ts = [float(scen.Ts) for scen in scenarios]
    if vals["eso"]["omega_range"] is None:
        top = min(1e3, max(1.0, math.pi / (min(Ts) * max(ws))))
        step = 10.0 ** (math.floor(math.log10(top)) - 2)
        vals["eso"]["omega_range"] = [1e-3, _sig(math.floor(top / step) * step)]  # three digits, rounded down
    cl = vals["closed_loop"]
    if cl["map_omega0_range"] is None:
        cl["map_omega0_range"] = [_sig(min(ws) / 10.0), _sig(max(ws) * 10.0)]
    if cl["map_p_range"] is None:
        cl["map_p_range"] = [_sig(min(ps) / 10.0), _sig(max(ps) * 10.0)]
    if any(cl[k] is None for k in ("approx_beta0_range", "map_b_range", "rootlocus_range")):
        b_lo, b_hi = math.inf, 0.0
        for _, tun, lin in designs:
            sv = np.linalg.svd(np.asarray(lin.B, dtype=float), compute_uv=False)
            b_lo = min(b_lo, tun.p / (2.0 * float(sv.max())) / 100.0)
            b_hi = max(b_hi, 10.0 * 0.878 * tun.omega0 / float(sv.min()))
            b = np.abs(np.asarray(tun.beta0_value, dtype=float))
            b = b[b > 0]
            if b.size:
                b_lo, b_hi = min(b_lo, float(b.min()) / 10.0), max(b_hi, float(b.max()) * 10.0)
        for k in ("approx_beta0_range", "map_b_range", "rootlocus_range"):
            if cl[k] is None:
                cl[k] = [_sig(b_lo), _sig(b_hi)]
    if cl["Ts_range"] is None:
        cl["Ts_range"] = [_sig(min(min(Ts) / 100.0, 0.01 / max(ws))), _sig(max(max(Ts) * 100.0, 10.0 / min(ws)))]
    fr = vals["frequency"]
    if any(fr[k] is None for k in ("omega_range", "marks_hz", "noise_hz")):
        ref_hz = sorted(
            {
                float(f)
                for scen in scenarios
                for f in np.atleast_1d(np.asarray(getattr(scen.reference, "frequency_hz", ()), dtype=float))
                if f > 0
            }
        )
        fast, slow = _fastest_slowest(designs)
        low = min([2.0 * math.pi * f for f in ref_hz] + ([slow] if math.isfinite(slow) else []) + [min(ps)])
        nyquist = math.pi / min(Ts)
        top = min(nyquist, 10.0 * fast) if fast > 0 else nyquist
        if fr["omega_range"] is None:
            w_lo = _sig(low / 10.0)
            w_hi = _floor125(top) if _floor125(top) > w_lo else top
            fr["omega_range"] = [w_lo, w_hi]
        if fr["marks_hz"] is None:
            fr["marks_hz"] = [_sig(f) for f in ref_hz]
        if fr["noise_hz"] is None:
            f_top = _floor125(float(fr["omega_range"][1]) / (2.0 * math.pi))
            fr["noise_hz"] = _distinct(_sig(x) for x in (f_top / 100.0, f_top / 10.0, f_top))
    if need_validation:
        scen, tun, _ = designs[0]
        if v["p"] is None:
            v["p"] = tun.p
        if v["omega0"] is None:
            v["omega0"] = tun.omega0
        if v["k"] is None:
            q = hold_points(scen, hold_values(scen, v["hold"][:1]))[0]
            B = np.asarray(hold_model(scen, q).B, dtype=float)
            b0 = np.asarray(tun.beta0_value, dtype=float)
            gains = np.abs(np.diag(B @ (np.diag(b0) if b0.ndim == 1 else b0 * np.eye(scen.n) if b0.ndim == 0 else b0)))
            v["k"] = _sig(float(np.exp(np.mean(np.log(gains[gains > 0])))) if np.any(gains > 0) else 1.0, 4)
        if v["Ts"] is None:
            v["Ts"] = _floor125(min(min(Ts), 0.03 / float(v["omega0"])))
        if v["step"] is None and len({scen.n for scen in scenarios}) == 1:
            a = float(v["amplitude"])
            v["step"] = [a if i % 2 == 0 else -a for i in range(scenarios[0].n)]
    if need_times:
        _validation_times(v, scenarios[0])


def _validation_times(v, scen) -> None:
    """``[validation] frequencies_hz, settle_s, min_window_s, step_fit_window`` left out: from the slowest decay
    rate of the validated loop on ``scen`` (:func:`derive_defaults`)."""
    if any(v[k] is None for k in ("k", "p", "omega0", "Ts")):
        return  # the gains are missing: _check_validation names them
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear import as_linearization
    from mpadrc.linear.loop import closed_loop
    from mpadrc.report.sections.common import hold_model, hold_points, hold_values

    q = hold_points(scen, hold_values(scen, v["hold"][:1]))[0]
    lin = hold_model(scen, q)
    beta0 = float(v["k"]) / np.diag(np.asarray(lin.B, dtype=float))
    poles = closed_loop(as_linearization(lin), mp_adrc(float(v["p"]), float(v["omega0"]), beta0, n=scen.n)).poles
    sigma = float(-np.max(np.real(poles)))
    if not sigma > 0:  # an unstable or marginal validated loop: the scale of its slowest nonzero pole
        mags = np.abs(poles)[np.abs(poles) > 0]
        sigma = float(mags.min()) if mags.size else 1.0
    if v["settle_s"] is None:
        v["settle_s"] = _sig(10.0 / sigma)
    if v["min_window_s"] is None:
        v["min_window_s"] = _sig(10.0 / sigma)
    if v["step_fit_window"] is None:
        v["step_fit_window"] = [_sig(4.0 / sigma), _sig(12.0 / sigma)]
    if v["frequencies_hz"] is None:
        f_lo = sigma / 5.0 / (2.0 * math.pi)
        f_hi = min(4.0 * sigma / (2.0 * math.pi), 1.0 / (20.0 * float(v["Ts"])))
        freqs: list[float] = []
        for f in np.geomspace(f_lo, max(f_hi, 2.5 * f_lo), 6):
            x = _sig(float(f), 2)
            while any(math.isclose(x, 2.0 * h) or math.isclose(h, 2.0 * x) or math.isclose(x, h) for h in freqs):
                x = _sig(x * 1.07, 2)  # off an octave of another (the fit's 2nd-harmonic columns)
            freqs.append(x)
        v["frequencies_hz"] = freqs


def _check_hold_points(cfg: StudyConfig, scenarios) -> None:
    """Every hold point of the study inside every scenario plant's working range, on its hold axis."""
    from mpadrc.report.sections.common import hold_axis, hold_index, hold_unit

    for scen in scenarios:
        k = hold_index(scen)
        wr = scen.plant().working_range
        unit = hold_unit(scen)
        lo, hi = float(wr.q_lo[k]), float(wr.q_hi[k])
        if unit == "deg":
            lo, hi = math.degrees(lo), math.degrees(hi)
        for section, key in (
            ("theorem", "box_hold"),
            ("closed_loop", "window_hold"),
            ("tuning", "points_hold"),
            ("validation", "hold"),
        ):
            for v in cfg.get(section, key):
                if not lo - 1e-9 * max(1.0, abs(lo)) <= v <= hi + 1e-9 * max(1.0, abs(hi)):
                    raise InputError(
                        f"[{section}] {key}: {v:g} {unit} is outside the working range of "
                        f"scenario {scen.name!r} on its axis {hold_axis(scen)!r}: [{lo:.4g}, {hi:.4g}] {unit}"
                    )


def _check_validation(v: Mapping[str, Any], scenarios) -> None:
    """``[validation] plant = "scenarios"`` needs the gains, Ts and an n-vector step; ``plant = "study"`` the run
    lengths and frequencies (nothing is derived for the study's own cases)."""
    if not v["enabled"]:
        return
    if v["plant"] == "study":
        for key in ("frequencies_hz", "settle_s", "min_window_s", "step_fit_window"):
            if v[key] is None:
                raise InputError(f'[validation] {key}: required when plant = "study" (nothing is derived for it)')
        return
    for key in ("k", "p", "omega0", "Ts", "step"):
        if v[key] is None:
            raise InputError(f'[validation] {key}: required when plant = "scenarios" (no plant-generic default)')
    for scen in scenarios:
        if len(v["step"]) != scen.n:
            raise InputError(
                f"[validation] step: needs {scen.n} entries (one per axis of scenario "
                f"{scen.name!r}'s plant), got {list(v['step'])}"
            )


def study_path(name_or_path: str | Path | None) -> Path:
    """Resolve ``None`` to :func:`mpadrc.config.default_study`, a bundled name (``two-link-arm``, a study
    package's) to its package-data file, or check that a path is a file."""
    if name_or_path is None:
        name_or_path = default_study()
    bundled = bundled_file(str(name_or_path))
    if bundled is not None:
        return bundled
    path = Path(name_or_path)
    if not path.is_file():
        raise InputError(f"study file not found: {name_or_path}")
    return path


def default_out(study: ReportStudy) -> Path:
    """Where ``mpadrc report`` writes without ``--out``: ``reports/NAME`` under the current directory, NAME the
    study file's stem (``two-link-arm.toml``: ``reports/two-link-arm``).

    Relative to the working directory in every install (a checkout or a non-editable ``pip install``), never
    inside the installed package.
    """
    stem = Path(study.path).stem if study.path else ""
    return Path("reports") / (stem or "study")


def load_report_study(
    name_or_path: str | Path | None = None, *, plant: Any = None, params: str | None = None
) -> ReportStudy:
    """Load and validate a study file ``name_or_path``: a bundled name or a path (default:
    :func:`mpadrc.config.default_study`); ``plant``, ``params`` as in :meth:`ReportStudy.from_dict`."""
    path = study_path(name_or_path)
    data, text = read_toml(path)
    return ReportStudy.from_dict(data, source=str(path), text=text, plant=plant, params=params)
