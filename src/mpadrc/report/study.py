"""Report study files (TOML): what a report computes, validated strictly before any computation.

A study names the scenarios (``sim1.toml``, ``sim2.toml``... relative to the study file, or bundled names),
the controller entries to simulate, the tunings to analyse and the sizes of
every grid; ``[quick]`` holds smaller sizes for tests and CI.  The paper study
is the bundled ``paper`` (``mpadrc/analysis/paper.toml``, package data).

Every key is checked in the style of :mod:`mpadrc.sim.scenario`: an unknown
section or key, a wrong type, an impossible value (a grid of 0 points, a
percentage of 100, a reversed range), an unknown parameter set or a
controller entry missing from a scenario raises :class:`ValueError` naming
the key (``[simulation] duratoin: unknown key; valid: ...``).

Format (every section but ``[study]`` optional; defaults in :data:`DEFAULTS`)::

    [study]        title, scenarios (names or paths, relative to the study file), kappa, c0, paper (true: the
                   paper study's own sections, the wing's Table 1 and Appendix A and the claims table)
    [plant]        sets (Table 1 set names), grid_alpha, grid_beta (the paper study's wing section);
                   range_points (per axis of the working range, every other study)
    [eso]          n_omega, omega_range (relative to omega0, two numbers)
    [theorem]      tunings (mp-adrc entries), envelope_grid (points per axis of the plant's working range,
                   one per axis; the wing: [n_alpha, n_beta, n_gamma]),
                   trajectory_points, box_percent, box_beta_deg, box_random
    [closed_loop]  window_grid, window_beta_deg, Ts_range, Ts_grid, approx_beta0_range, approx_points,
                   map_b_range, map_b_points, map_omega0_range, map_p_range, map_points,
                   rootlocus_range, rootlocus_points
    [tuning]       propose (the workbench's own proposal, mpadrc.linear.proposal), design_scenario,
                   points_beta_deg, gain_margin, noise_limit
    [frequency]    n_omega, omega_range (rad/s), marks_hz, noise_hz, margins, mu_points, margin_points
    [simulation]   duration (default: each scenario's), controllers (entries of every scenario), plot_points
    [validation]   enabled, plant ("wings": the Table 1 sets in wings, the wing's set-up; "scenarios": each
                   scenario's plant at q0 with its second axis at each hold_beta_deg, with k, p, omega0, Ts and
                   step_rad (one entry per axis) required), wings, amplitude_rad, frequencies_hz, settle_s,
                   min_window_s, tolerance, step_fit_window, step_tolerance (mpadrc.sim.validation)
    [campaign]     file (a campaign study, mpadrc.campaign; "" for none), runs, workers, duration
    [claims]       similar_tracking_ratio, saturation_max, robustness_ratio
    [quick]        sub-tables with the same keys as the sections above, replacing them in quick mode
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from mpadrc.config import analysis_dir, bundled_file, file_errors, read_toml, resolve_relative
from mpadrc.errors import InputError
from mpadrc.params import resolve_set_name
from mpadrc.sim.scenario import Scenario, load_scenario, scenario_path

__all__ = ["DEFAULTS", "ReportStudy", "StudyConfig", "load_report_study", "study_path", "DEFAULT_STUDY", "default_out"]

#: The paper study, built by ``mpadrc report`` without arguments (package data).
DEFAULT_STUDY: Path = analysis_dir() / "paper.toml"

# key -> (kind, default).  Kinds: "str", "strlist", "bool", "pos", "pos?" (optional pos; omit for none),
# "poslist", "frac" (0 < x <= 1), "percent" (0 < x < 100), "ge1" (>= 1), "int>=k", "ints" (ints >= 1, one per axis),
# "range" (two increasing positives), "numlist?" (optional list of numbers, any sign),
# "deglist" (angles in degrees of the hold axis: the plant's second axis, the
# wing's beta; each must lie in the working range of every scenario's plant, checked once the plants are known).
_SPEC: dict[str, dict[str, tuple[str, Any]]] = {
    "study": {
        "title": ("str", "Study"),
        "scenarios": ("strlist", None),
        "kappa": ("pos", 10.0),
        "c0": ("frac", 1.0),
        "description": ("str", ""),
        "paper": ("bool", False),
    },
    "plant": {
        "sets": ("strlist", ["gouvea2023-sim1", "gouvea2023-sim2"]),
        "grid_alpha": ("int>=2", 37),
        "grid_beta": ("int>=2", 33),
        "range_points": ("int>=2", 9),
    },
    "eso": {
        "n_omega": ("int>=10", 400),
        "omega_range": ("range", [1e-3, 1e3]),
    },
    "theorem": {
        "tunings": ("strlist", ["mp-adrc"]),
        "envelope_grid": ("ints", [9, 9, 9]),
        "trajectory_points": ("int>=2", 41),
        "box_percent": ("percent", 10.0),
        "box_beta_deg": ("deglist", [0.0, 80.0, -80.0]),
        "box_random": ("int>=0", 0),
    },
    "closed_loop": {
        "window_grid": ("int>=10", 481),
        "window_beta_deg": ("deglist", [0.0, 40.0, 60.0, 70.0, 80.0]),
        "Ts_range": ("range", [1e-8, 1e-2]),
        "Ts_grid": ("int>=4", 121),
        "approx_beta0_range": ("range", [1e-3, 1e5]),
        "approx_points": ("int>=2", 49),
        "map_b_range": ("range", [1e-3, 1e5]),
        "map_b_points": ("int>=2", 49),
        "map_omega0_range": ("range", [1e3, 1e6]),
        "map_p_range": ("range", [1.0, 1e4]),
        "map_points": ("int>=2", 31),
        "rootlocus_range": ("range", [1e-3, 1e4]),
        "rootlocus_points": ("int>=2", 80),
    },
    "tuning": {
        "propose": ("bool", True),
        "design_scenario": ("str", ""),
        "points_beta_deg": ("deglist", [0.0, 30.0, -30.0]),
        "gain_margin": ("ge1", 2.0),
        "noise_limit": ("pos?", None),
    },
    "frequency": {
        "n_omega": ("int>=10", 300),
        "omega_range": ("range", [1e-1, 1e7]),
        "marks_hz": ("poslist", [4.0, 8.0]),
        "noise_hz": ("poslist", [100.0, 1000.0, 10000.0]),
        "margins": ("bool", True),
        "mu_points": ("int>=10", 200),
        "margin_points": ("int>=50", 3000),
    },
    "simulation": {
        "duration": ("pos?", None),
        "controllers": ("strlist", ["mp-adrc", "pd-1e-4", "pd-1e-3", "pd-1e-2", "ladrc"]),
        "plot_points": ("int>=50", 600),
    },
    "validation": {
        "enabled": ("bool", True),
        "plant": ("str", "wings"),
        "wings": ("strlist", ["sim1", "sim2"]),
        "hold_beta_deg": ("deglist", [0.0]),
        "k": ("pos?", None),
        "p": ("pos?", None),
        "omega0": ("pos?", None),
        "Ts": ("pos?", None),
        "amplitude_rad": ("pos", 1e-3),
        "step_rad": ("numlist?", None),
        "frequencies_hz": ("poslist", [2.0, 5.0, 11.0, 23.0, 47.0, 97.0]),
        "settle_s": ("pos", 0.3),
        "min_window_s": ("pos", 0.2),
        "tolerance": ("pos", 0.05),
        "step_fit_window": ("range", [0.1, 0.3]),
        "step_tolerance": ("pos", 0.10),
    },
    "campaign": {
        "file": ("str", ""),
        "runs": ("int>=1", 40),
        "workers": ("int>=0", 2),
        "duration": ("pos?", None),
    },
    "claims": {
        "similar_tracking_ratio": ("ge1", 2.0),
        "saturation_max": ("frac", 0.05),
        "robustness_ratio": ("ge1", 2.0),
    },
}
_SECTIONS = tuple(_SPEC)

#: Default values of every key, by section.
DEFAULTS: Mapping[str, Mapping[str, Any]] = MappingProxyType(
    {s: MappingProxyType({k: v[1] for k, v in spec.items()}) for s, spec in _SPEC.items()}
)


def _num(w: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise InputError(f"{w}: must be a finite number, got {v!r}")
    return float(v)


def _int(w: str, v: Any, low: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise InputError(f"{w}: must be an integer, got {v!r}")
    if v < low:
        raise InputError(f"{w}: must be >= {low}, got {v}")
    return v


def _value(section: str, key: str, value: Any, kind: str) -> Any:
    w = f"[{section}] {key}"
    if kind == "str":
        if not isinstance(value, str):
            raise InputError(f"{w}: must be a string, got {value!r}")
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise InputError(f"{w}: must be true or false, got {value!r}")
        return value
    if kind == "pos?":
        return None if value is None else _value(section, key, value, "pos")
    if kind == "poslist":
        if not isinstance(value, list) or not value:
            raise InputError(f"{w}: must be a non-empty list of numbers > 0, got {value!r}")
        out = tuple(_num(w, v) for v in value)
        if any(v <= 0 for v in out):
            raise InputError(f"{w}: every entry must be > 0, got {value!r}")
        return out
    if kind == "strlist":
        if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value):
            raise InputError(f"{w}: must be a non-empty list of strings, got {value!r}")
        if len(set(value)) != len(value):
            raise InputError(f"{w}: has repeated entries: {value!r}")
        return tuple(value)
    if kind in ("pos", "frac", "percent", "ge1"):
        x = _num(w, value)
        ok = {"pos": x > 0, "frac": 0 < x <= 1, "percent": 0 < x < 100, "ge1": x >= 1}[kind]
        if not ok:
            rule = {"pos": "> 0", "frac": "in (0, 1]", "percent": "in (0, 100)", "ge1": ">= 1"}[kind]
            raise InputError(f"{w}: must be {rule}, got {value!r}")
        return x
    if kind.startswith("int>="):
        return _int(w, value, int(kind[5:]))
    if kind == "ints":
        if not isinstance(value, list) or not value:
            raise InputError(f"{w}: must be a non-empty list of integers (points per axis), got {value!r}")
        return tuple(_int(w, v, 1) for v in value)
    if kind == "range":
        if not isinstance(value, list) or len(value) != 2:
            raise InputError(f"{w}: must be a list [low, high], got {value!r}")
        lo, hi = (_num(w, v) for v in value)
        if not 0 < lo < hi:
            raise InputError(f"{w}: must satisfy 0 < low < high, got {value!r}")
        return (lo, hi)
    if kind == "numlist?":
        if value is None:
            return None
        if not isinstance(value, list) or not value:
            raise InputError(f"{w}: must be a non-empty list of numbers, got {value!r}")
        return tuple(_num(w, v) for v in value)
    if kind == "deglist":
        if not isinstance(value, list) or not value:
            raise InputError(f"{w}: must be a non-empty list of angles in degrees, got {value!r}")
        return tuple(_num(w, v) for v in value)
    raise AssertionError(kind)  # pragma: no cover


def _sections(data: Mapping[str, Any], where: str = "") -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for name, raw in data.items():
        label = f"{where}{name}"
        if name not in _SPEC:
            raise InputError(f"[{label}]: unknown section; valid: {', '.join(_SECTIONS + ('quick',))}")
        if not isinstance(raw, Mapping):
            raise InputError(f"[{label}] must be a table")
        spec = _SPEC[name]
        sec = {}
        for key, value in raw.items():
            if key not in spec:
                raise InputError(f"[{label}] {key}: unknown key; valid: {', '.join(sorted(spec))}")
            sec[key] = _value(label, key, value, spec[key][0])
        out[name] = sec
    return out


@dataclass(frozen=True)
class StudyConfig:
    """The resolved settings of one mode (full or quick) of a study: ``section -> key -> value``."""

    quick: bool
    values: Mapping[str, Mapping[str, Any]]

    def __getitem__(self, section: str) -> Mapping[str, Any]:
        return self.values[section]

    def get(self, section: str, key: str) -> Any:
        return self.values[section][key]

    def as_dict(self) -> dict[str, dict[str, Any]]:
        return {s: {k: (list(v) if isinstance(v, tuple) else v) for k, v in d.items()}
                for s, d in self.values.items()}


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
        """The settings with ``[quick]`` applied when ``quick``."""
        vals = {s: dict(v) for s, v in self.base.items()}
        if quick:
            for s, over in self.quick_overrides.items():
                vals[s].update(over)
        return StudyConfig(quick=quick, values=MappingProxyType({s: MappingProxyType(v) for s, v in vals.items()}))

    def scenario(self, name: str) -> Scenario:
        for s in self.scenarios:
            if s.name == name:
                return s
        raise KeyError(name)

    @classmethod
    @file_errors
    def from_dict(cls, data: Mapping[str, Any], source: str = "", text: str = "", *, plant: Any = None,
                  params: str | None = None) -> ReportStudy:
        """Validate a parsed study document (ConfigError naming the key); loads and validates its scenarios.

        ``plant``, ``params``: replace every scenario's plant and/or parameter set (``mpadrc report --plant``,
        ``--params``; the campaign's scenario too).
        """
        body = {k: v for k, v in data.items() if k != "quick"}
        parsed = _sections(body)
        if "study" not in parsed or "scenarios" not in parsed["study"]:
            raise InputError("[study] scenarios: required (a list of scenario names or files)")
        quick_raw = data.get("quick", {})
        if not isinstance(quick_raw, Mapping):
            raise InputError("[quick] must be a table of [quick.SECTION] tables")
        quick = _sections(quick_raw, where="quick.")
        if "study" in quick and "scenarios" in quick["study"]:
            raise InputError("[quick.study] scenarios: the quick study must use the same scenarios")
        base = {s: {k: spec[1] for k, spec in _SPEC[s].items()} for s in _SECTIONS}
        for s, v in parsed.items():
            base[s].update(v)
        for s in _SECTIONS:  # normalise defaults to the validated types
            for k, v in base[s].items():
                if v is not None and k not in parsed.get(s, {}):
                    base[s][k] = _value(s, k, v, _SPEC[s][k][0])
        for name in base["validation"]["wings"]:
            try:
                resolve_set_name(name)
            except ValueError as exc:
                raise InputError(f"[validation] wings: {exc}") from None
        for name in base["plant"]["sets"]:
            try:
                resolve_set_name(name)
            except ValueError as exc:
                raise InputError(f"[plant] sets: {exc}") from None
        if base["study"]["paper"] and plant is not None:
            raise InputError("plant: the paper study (paper = true) judges the paper's wing; give a study of "
                             "your own with --study (e.g. a copy of the bundled two-link-arm.toml)")
        folder = Path(source).parent if source else Path(".")
        scenarios = []
        for name in base["study"]["scenarios"]:
            try:
                ref = resolve_relative(name, folder, "scenario file")
                scenario_path(ref)
                scen = load_scenario(ref, plant=plant, params=params)
            except ValueError as exc:
                raise InputError(f"[study] scenarios: {name!r}: {exc}") from None
            scenarios.append(scen)
        names = [s.name for s in scenarios]
        if len(set(names)) != len(names):
            raise InputError(f"[study] scenarios: two scenarios share a name: {names}")
        design = base["tuning"]["design_scenario"]
        if design and design not in names:
            raise InputError(f"[tuning] design_scenario: {design!r} is not a scenario of the study; valid: "
                             f"{', '.join(names)}")
        for section, key in (("simulation", "controllers"), ("theorem", "tunings")):
            for mode in (base, {**base, **{k: {**base[k], **v} for k, v in quick.items()}}):
                for entry in mode[section][key]:
                    for scen in scenarios:
                        if entry not in scen.controllers:
                            raise InputError(f"[{section}] {key}: scenario {scen.name!r} has no controller entry "
                                             f"{entry!r}; valid: {', '.join(scen.controllers)}")
                        if key == "tunings" and scen.controllers[entry]["type"] != "mp-adrc":
                            raise InputError(f"[theorem] tunings: {entry!r} is a {scen.controllers[entry]['type']} "
                                             "entry; Theorem 1 applies to mp-adrc entries")
        for mode in (base["campaign"], {**base["campaign"], **quick.get("campaign", {})}):
            if mode["file"]:
                cpath = Path(mode["file"]) if Path(mode["file"]).is_absolute() else folder / mode["file"]
                if not cpath.is_file():
                    cpath = bundled_file(mode["file"]) or cpath
                if not cpath.is_file():
                    raise InputError(f"[campaign] file: campaign study not found: {mode['file']}")
                try:
                    from mpadrc.campaign import load_campaign_study

                    load_campaign_study(cpath, plant=plant, params=params)
                except ImportError:
                    raise InputError("[campaign] file: the campaign package (mpadrc.campaign) is missing") from None
                except ValueError as exc:
                    raise InputError(f"[campaign] file: {mode['file']}: {exc}") from None
        for scen in scenarios:
            for mode_duration in (base["simulation"]["duration"],
                                  quick.get("simulation", {}).get("duration", base["simulation"]["duration"])):
                if mode_duration is not None and scen.Ts >= mode_duration:
                    raise InputError(f"[simulation] duration: must exceed the sample time Ts = {scen.Ts} of "
                                     f"scenario {scen.name!r}, got {mode_duration}")
        for scen in scenarios:
            for mode in (base, {**base, **{s: {**base[s], **v} for s, v in quick.items()}}):
                if len(mode["theorem"]["envelope_grid"]) != scen.n:
                    raise InputError(f"[theorem] envelope_grid: needs {scen.n} counts (one per axis of scenario "
                                     f"{scen.name!r}'s plant), got {list(mode['theorem']['envelope_grid'])}")
        for scen in scenarios:  # hold-point angles inside every plant's working range (the wing: |beta| <= 80 deg)
            k = 1 if scen.n > 1 else 0
            wr = scen.plant().working_range
            lo, hi = math.degrees(float(wr.q_lo[k])), math.degrees(float(wr.q_hi[k]))
            for section, key in (("theorem", "box_beta_deg"), ("closed_loop", "window_beta_deg"),
                                 ("tuning", "points_beta_deg"), ("validation", "hold_beta_deg")):
                for mode in (base, {**base, **{s: {**base[s], **v} for s, v in quick.items()}}):
                    for v in mode[section][key]:
                        if not lo - 1e-9 <= v <= hi + 1e-9:
                            raise InputError(f"[{section}] {key}: {v:g} deg is outside the working range of "
                                             f"scenario {scen.name!r}'s axis {scen.axis_names[k]!r} "
                                             f"[{lo:.4g}, {hi:.4g}] deg")
        for mode in (base, {**base, **{s: {**base[s], **v} for s, v in quick.items()}}):
            _check_validation(mode["validation"], scenarios)
        freeze = lambda d: MappingProxyType({s: MappingProxyType(v) for s, v in d.items()})  # noqa: E731
        return cls(path=source, title=base["study"]["title"], base=freeze(base), quick_overrides=freeze(quick),
                   scenarios=tuple(scenarios), text=text, plant_override=(plant, params))


def _check_validation(v: Mapping[str, Any], scenarios) -> None:
    """``[validation]``: ``plant`` is "wings" or "scenarios"; the latter needs the gains, Ts and an n-vector step."""
    if v["plant"] not in ("wings", "scenarios"):
        raise InputError(f"[validation] plant: must be \"wings\" or \"scenarios\", got {v['plant']!r}")
    if not v["enabled"] or v["plant"] != "scenarios":
        return
    for key in ("k", "p", "omega0", "Ts", "step_rad"):
        if v[key] is None:
            raise InputError(f"[validation] {key}: required when plant = \"scenarios\" (no plant-generic default)")
    for scen in scenarios:
        if len(v["step_rad"]) != scen.n:
            raise InputError(f"[validation] step_rad: needs {scen.n} entries (one per axis of scenario "
                             f"{scen.name!r}'s plant), got {list(v['step_rad'])}")


def study_path(name_or_path: str | Path | None) -> Path:
    """Resolve ``None`` to the paper study, a bundled name (``paper``, ``two-link-arm``) to its package-data file,
    or check that a path is a file."""
    if name_or_path is None:
        return DEFAULT_STUDY
    bundled = bundled_file(str(name_or_path))
    if bundled is not None:
        return bundled
    path = Path(name_or_path)
    if not path.is_file():
        raise InputError(f"study file not found: {name_or_path}")
    return path


def default_out(study: ReportStudy) -> Path:
    """Where ``mpadrc report`` writes without ``--out``: ``reports/NAME`` under the current directory, NAME the
    study file's stem (the paper study: ``reports/paper``; ``two-link-arm.toml``: ``reports/two-link-arm``).

    Relative to the working directory in every install (a checkout or a non-editable ``pip install``), never
    inside the installed package.
    """
    stem = Path(study.path).stem if study.path else "paper"
    return Path("reports") / (stem or "paper")


def load_report_study(name_or_path: str | Path | None = None, *, plant: Any = None, params: str | None = None) -> ReportStudy:
    """Load and validate a study file (default: the paper study, bundled as ``paper``)."""
    path = study_path(name_or_path)
    data, text = read_toml(path)
    return ReportStudy.from_dict(data, source=str(path), text=text, plant=plant, params=params)
