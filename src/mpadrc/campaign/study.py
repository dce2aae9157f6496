"""Campaign studies: a scenario, controllers, a parameter distribution, seeds and gain grids.

A study says *what* to run many times; :func:`mpadrc.campaign.run_campaign`
runs it.  :meth:`CampaignStudy.create` builds one from Python objects (a plant object, a scenario, the
controllers' gains); a study file (TOML, below) is read into that same call (:meth:`CampaignStudy.from_dict`),
its keys being the call's keywords.  Every key is checked before anything is computed, as strictly as
scenario files, by the same schema engine (:mod:`mpadrc.config.schema`,
:func:`campaign_schema`): an unknown section or key, a wrong type, a
non-finite, zero or negative value where a positive one is needed, or an
unknown name raises :class:`~mpadrc.errors.ConfigError` naming the key
(``[parameters] percnt: unknown key; valid: ...``).  The ``[grid.TYPE]`` keys
of each controller type come from the controller registry
(:func:`grid_keys`).  Every controller of the
study is then built at every point of its gain grid, so bad gains fail here
too, before any run.

Format (``[campaign]`` required, the rest optional; see docs/campaigns.md)::

    [campaign]    name, description, scenario (a bundled name such as "two-link-arm-sim" | a path, relative to the
                  study file), controllers (list of [controllers.NAME] entries or types),
                  runs (Monte Carlo samples, int >= 1), seed (int >= 0),
                  duration, Ts (s, > 0; override the scenario's for speed), transient_s (s, >= 0, < duration:
                  the start of the runs' metrics window; default the scenario's, or duration/5 when the
                  duration is not longer than it, which the study reports in ``metrics_window``)
    [parameters]  set (the plant's parameter set, default the scenario's), distribution = "box" | "normal"
                  | "nominal", percent (box half-width, % in (0, 100)), std_percent (normal,
                  % in (0, 33]; draws truncated at +/- 3 std), vary (the plant's numeric parameters
                  to draw, by the plant's own names, e.g. the two-link arm's "m1", "l1", or a name
                  without its unit suffix, "mass" for "mass_kg"; required unless
                  distribution = "nominal", when the samples vary only the seeds)
    [seeds]       wind = "per-run" | "scenario", noise = "per-run" | "scenario"
    [grid.TYPE]   TYPE = mp-adrc: beta0 (numbers or lists of n) or beta0_scale, p, omega0;
                  ladrc: omega0, omega_c; pd: tau_d, Kp, Kv (each a non-empty list of
                  positive numbers; every controller of that type runs at every point);
                  and for every type the loop keys (numbers, each broadcast to every axis)
                  actuator_delay, actuator_bits, actuator_resolution, actuator_rate_limit,
                  actuator_bandwidth, sensor_resolution: the scenario's [actuator] delay, bits, ...
                  and [sensor] resolution at that point

Each Monte Carlo sample (one plant, one wind seed, one noise seed) is run for
every controller and every point of its grid, so controllers are compared
on common random numbers.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mpadrc import _validate as _v
from mpadrc.campaign import given
from mpadrc.config import bundled_file, file_errors, read_toml, resolve_relative
from mpadrc.config import schema as sc_
from mpadrc.controllers.registry import controller_type, controller_types
from mpadrc.errors import InputError

__all__ = [
    "CampaignStudy",
    "load_campaign_study",
    "study_path",
    "grid_keys",
    "scenario_at",
    "LOOP_GRID_KEYS",
    "campaign_schema",
    "DISTRIBUTIONS",
    "MAX_RUNS",
]

DISTRIBUTIONS = ("box", "normal", "nominal")
SEED_MODES = ("per-run", "scenario")
#: Upper bound on the number of runs of one campaign (samples x configurations).
MAX_RUNS = 1_000_000

#: The longest campaign name: it names the output folder (``./sweeps/NAME``), and a file name has at most 255
#: bytes on common file systems (a UTF-8 character takes up to 4).
MAX_NAME_CHARS = 63
_MAX_GRID = 10_000


def _loop_grid_fields() -> dict[str, sc_.Field]:
    """The loop keys of every ``[grid.TYPE]``: ``actuator_<field>`` (the scenario's ``[actuator] <field>``) and
    ``sensor_resolution``, one number per grid point (broadcast to every axis)."""
    from mpadrc.controllers.actuator import MAX_BITS

    return {
        "actuator_delay": sc_.integer(low=0, high=10**6, doc="[actuator] delay, periods"),
        "actuator_bits": sc_.integer(low=1, high=MAX_BITS, doc="[actuator] bits"),
        "actuator_resolution": sc_.positive(doc="[actuator] resolution"),
        "actuator_rate_limit": sc_.positive(doc="[actuator] rate_limit, units/s"),
        "actuator_bandwidth": sc_.positive(doc="[actuator] bandwidth, rad/s"),
        "sensor_resolution": sc_.positive(doc="[sensor] resolution"),
    }


#: The loop keys a ``[grid.TYPE]`` may sweep beside the gains (:func:`scenario_at`).
LOOP_GRID_KEYS: tuple[str, ...] = tuple(_loop_grid_fields())


def grid_keys(controller: str) -> tuple[str, ...]:
    """The keys a campaign may sweep for a controller type (``[grid.TYPE]``: the controller registry's gains, then
    :data:`LOOP_GRID_KEYS`), in the order of the grid points."""
    return (*controller_type(controller).grid_keys, *LOOP_GRID_KEYS)


def scenario_at(scenario: Any, point: Sequence[tuple[str, Any]]) -> Any:
    """The scenario with the loop keys of a grid point applied (its actuator's and sensor's fields replaced);
    ``scenario`` itself when the point has none."""
    from dataclasses import replace

    from mpadrc.controllers.actuator import Sensor

    act: dict[str, Any] = {}
    sensor = None
    for key, value in point:
        if key == "sensor_resolution":
            sensor = Sensor(value)
        elif key in LOOP_GRID_KEYS:
            act[key.removeprefix("actuator_")] = value
    if not act and sensor is None:
        return scenario
    changes: dict[str, Any] = {}
    if act:
        if "bits" in act:
            act.setdefault("resolution", None)
        if "resolution" in act:
            act.setdefault("bits", None)
        changes["actuator"] = replace(scenario.actuator, **act)
    if sensor is not None:
        changes["sensor"] = sensor
    return replace(scenario, **changes)


def campaign_schema() -> sc_.Schema:
    """The keys of a campaign study file (built from the controller registry at each call: ``[grid.TYPE]``)."""
    grid = {}
    for name in controller_types():
        keys = {**controller_type(name).grid_keys, **_loop_grid_fields()}
        grid[name] = sc_.Table({k: sc_.list_of(f, distinct=True, doc=f.doc) for k, f in keys.items()})
    return sc_.Schema(
        {
            "campaign": sc_.Table(
                {
                    "name": sc_.string(doc="default: the file's stem"),
                    "description": sc_.string(""),
                    "scenario": sc_.string(required=True, doc="a bundled name or a file relative to the study"),
                    "controllers": sc_.list_of(sc_.string(), required=True, doc="[controllers.NAME] entries or types"),
                    "runs": sc_.integer(100, low=1, high=MAX_RUNS, doc="Monte Carlo samples"),
                    "seed": sc_.integer(0, low=0, high=2**63 - 1),
                    "duration": sc_.positive(doc="s; default the scenario's"),
                    "Ts": sc_.positive(doc="s; default the scenario's"),
                    "transient_s": sc_.number(
                        low=0.0,
                        doc="s; start of the metrics window; default the scenario's (duration/5 if not shorter)",
                    ),
                },
                required=True,
                doc="needs at least scenario and controllers",
            ),
            "parameters": sc_.Table(
                {
                    "set": sc_.string(doc="the plant's parameter set; default the scenario's"),
                    "distribution": sc_.string("box", choices=DISTRIBUTIONS),
                    "percent": sc_.positive(10.0, high=100.0, high_open=True, doc="box half-width, %"),
                    "std_percent": sc_.positive(5.0, high=100.0 / 3.0, doc="normal std, %; draws truncated at 3 std"),
                    "vary": sc_.list_of(
                        sc_.string(),
                        distinct=True,
                        doc="names of the plant's numeric parameters to perturb; required unless nominal",
                    ),
                }
            ),
            "seeds": sc_.Table(
                {"wind": sc_.string("per-run", choices=SEED_MODES), "noise": sc_.string("per-run", choices=SEED_MODES)}
            ),
            "grid": sc_.TableOf(tables=grid, noun="controller type", doc="gain lists per controller type"),
        }
    )


def study_path(name_or_path: str | Path) -> Path:
    """The study file ``name_or_path``: a bundled name (``two-link-arm``: ``campaign-NAME.toml`` in the
    package data, or a bundled file's full stem such as ``paper-campaign``) or a path."""
    text = str(name_or_path)
    bundled = bundled_file(text, "campaign-") or (bundled_file(text) if "campaign" in text else None)
    if bundled is not None:
        return bundled
    path = Path(text)
    if not text or not path.is_file():
        raise InputError(f"study file not found: {text!r}")
    return path


def _grid(
    grid: Mapping[str, Mapping[str, tuple[Any, ...]]], types_used: set[str], n: int = 3
) -> dict[str, dict[str, tuple[Any, ...]]]:
    """The checked ``[grid.TYPE]`` tables against the study: types in use, list values of n entries, sizes."""
    out: dict[str, dict[str, tuple[Any, ...]]] = {}
    for ctype, axes in grid.items():
        section = f"grid.{ctype}"
        if ctype not in types_used:
            raise InputError(f"[{section}]: no controller of type {ctype} in [campaign] controllers")
        for key in axes:
            if key.endswith("_scale") and key.removesuffix("_scale") in axes:
                raise InputError(f"[{section}] {key}: give {key.removesuffix('_scale')} or {key}, not both")
        for key, vals in axes.items():
            for i, v in enumerate(vals):
                if isinstance(v, tuple) and len(v) != n:
                    raise InputError(
                        f"[{section}] {key}[{i}]: a {key} list must have {n} entries (the diagonal; "
                        f"the plant's axes), got {len(v)}"
                    )
        size = math.prod(len(v) for v in axes.values())
        if size > _MAX_GRID:
            raise InputError(f"[{section}]: {size} grid points; at most {_MAX_GRID}")
        out[ctype] = dict(axes)
    return out


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def gain_overrides(scenario: Any, entry: str, point: Sequence[tuple[str, Any]]) -> dict[str, Any]:
    """Gain overrides for :meth:`Scenario.run` at a grid point: ``X_scale`` (``beta0_scale``) multiplies the
    entry's gain ``X``."""
    out: dict[str, Any] = {}
    gains = scenario.controllers[entry]
    for key, value in point:
        if key in LOOP_GRID_KEYS:
            continue  # the scenario's, not the controller's: scenario_at
        if key.endswith("_scale") and key not in gains and key.removesuffix("_scale") in gains:
            base = key.removesuffix("_scale")
            out[base] = (np.asarray(gains[base], dtype=float) * value).tolist()
        elif isinstance(value, tuple):
            out[key] = list(value)
        else:
            out[key] = value
    return out


def _scenario_of(
    scenario: Any, controllers: Any, plant: Any, params: str | None, base_dir: Path | None, source: str
) -> tuple[Any, str]:
    """The validated scenario of :meth:`CampaignStudy.create` and its reference (a bundled name, an absolute path,
    or ``""`` for one given as an object or a document)."""
    from mpadrc.sim.scenario import Scenario, scenario_path

    if isinstance(scenario, Scenario):
        doc, ref, where = given.user_document(scenario), scenario.source, scenario.source
        if plant is None and params is None and isinstance(controllers, Mapping) and given.is_given(scenario):
            plant = scenario.built_plant  # the same plant object, with the added controllers
        if not isinstance(controllers, Mapping) and plant is None and params is None:
            return scenario, ref
        return _scenario_from(doc, where, controllers, plant, params), ref
    if isinstance(scenario, (str, Path)):
        ref = resolve_relative(str(scenario), base_dir, "[campaign] scenario")
        try:
            path = scenario_path(ref)
            return _scenario_from(read_toml(path)[0], str(path), controllers, plant, params), ref
        except ValueError as exc:
            raise InputError(f"[campaign] scenario: {exc}") from None
    if isinstance(scenario, Mapping):
        return _scenario_from(given.document(scenario), source, controllers, plant, params), ""
    raise InputError(
        f"scenario: must be a Scenario, a scenario file or a scenario document (a dict of its tables), "
        f"got {type(scenario).__name__}"
    )


def _scenario_from(doc: Mapping[str, Any], where: str, controllers: Any, plant: Any, params: str | None) -> Any:
    """The scenario of the document ``doc`` (from the file ``where``) with :meth:`CampaignStudy.create`'s
    ``controllers`` tables, ``plant`` and ``params``."""

    if isinstance(controllers, Mapping):
        tables = dict(doc.get("controllers", {}))
        for entry, gains in controllers.items():
            if not isinstance(entry, str) or not isinstance(gains, Mapping):
                raise InputError(
                    f"controllers: {{entry: gains}} maps names to [controllers.NAME] tables, got {entry!r}: "
                    f"{type(gains).__name__}"
                )
            tables[entry] = given.document(dict(gains))
        doc = {**doc, "controllers": tables}
    return given.scenario_of(doc, plant, params, source=where)


def _plant_label(scenario: Any) -> str:
    """The scenario's plant for messages: its ``[plant]`` spec's label, or the plant object's name."""
    if given.is_given(scenario):
        return given.plant_name(scenario.built_plant)
    return str(scenario._plant_spec().label)


@dataclass(frozen=True, eq=False)
class CampaignStudy:
    """A validated campaign study (see the module docstring for the file format).

    Attributes
    ----------
    name, description : str
    scenario_ref : str
        The ``[campaign] scenario`` value as resolved (a bundled name or an absolute path).
    scenario : mpadrc.sim.scenario.Scenario
        The validated scenario.
    controllers : tuple of str
        Scenario entries (a bare type is resolved to its first entry).
    runs : int
        Monte Carlo samples; each runs every controller at every grid point.
    seed : int
        Campaign seed; sample ``i`` draws from ``SeedSequence(seed, spawn_key=(i,))``.
    duration, Ts : float
        Per-run length and controller period (the scenario's unless overridden).
    params_set : str
        The plant's parameter set the distribution is centred on.
    distribution : str
        ``"box"`` (uniform within +/- ``percent`` %), ``"normal"`` (``std_percent`` %,
        truncated at 3 std) or ``"nominal"`` (no perturbation).
    percent, std_percent : float or None
    vary : tuple of str
        Perturbed parameters (the plant's own names, :func:`mpadrc.campaign.plan.plant_parameters`, in slot
        order; ``()`` for a nominal study that names none).
    wind_seeds, noise_seeds : str
        ``"per-run"`` or ``"scenario"``.
    grid : mapping
        ``{controller type: {gain: values}}``.
    source : str
        The study file (empty when built from a dict).
    transient_s : float or None
        ``[campaign] transient_s`` as given (None: the scenario's rule, :attr:`metrics_window`).
    """

    name: str
    description: str
    scenario_ref: str
    scenario: Any
    controllers: tuple[str, ...]
    runs: int
    seed: int
    duration: float
    Ts: float
    params_set: str
    distribution: str
    percent: float | None
    std_percent: float | None
    vary: tuple[str, ...]
    wind_seeds: str
    noise_seeds: str
    grid: Mapping[str, Mapping[str, tuple[Any, ...]]]
    source: str = ""
    transient_s: float | None = None

    # ----------------------------------------------------------- building
    @classmethod
    @file_errors
    def create(
        cls,
        scenario: Any,
        controllers: Sequence[str] | Mapping[str, Mapping[str, Any]],
        *,
        plant: Any = None,
        params: str | None = None,
        name: str | None = None,
        description: str = "",
        runs: int = 100,
        seed: int = 0,
        duration: float | None = None,
        Ts: float | None = None,
        transient_s: float | None = None,
        params_set: str | None = None,
        distribution: str = "box",
        percent: float | None = None,
        std_percent: float | None = None,
        vary: Sequence[str] | None = None,
        wind_seeds: str | None = None,
        noise_seeds: str | None = None,
        grid: Mapping[str, Mapping[str, Sequence[Any]]] | None = None,
        source: str = "",
        base_dir: Path | None = None,
    ) -> CampaignStudy:
        """A validated study from Python objects; a study file is read into the same call (:meth:`from_dict`).

        Every argument but ``scenario``, ``controllers``, ``plant`` and ``params`` is the study file's key of the
        same name (module docstring; ``params_set`` is ``[parameters] set``, ``wind_seeds`` and ``noise_seeds``
        are ``[seeds] wind`` and ``noise``, ``grid`` is ``{TYPE: {key: values}}``), checked as strictly: a bad
        value raises :class:`~mpadrc.errors.ConfigError` (an InputError) naming that key.

        Parameters
        ----------
        scenario : Scenario, str, Path or mapping
            A validated :class:`~mpadrc.sim.scenario.Scenario`, a scenario file (a bundled name such as
            ``two-link-arm-sim``, or a path, relative to ``base_dir``), or a scenario document (the tables of a
            scenario file as a dict: ``{"scenario": {...}, "actuator": {"tau_max": 5.0}, "reference": {...}, ...}``).
        controllers : sequence of str, or mapping
            The scenario's entries (or controller types) to run; or ``{entry: gains}`` with ``gains`` a
            ``[controllers.NAME]`` table (``{"type": "ladrc", "omega0": 40.0, "omega_c": 10.0}``): those entries
            are added to the scenario's (replacing any of the same name) and run.
        plant : plant object, str or mapping, optional
            The plant to run instead of the scenario's: an object of the plant protocol
            (:class:`mpadrc.plants.protocol.Plant`: ``MechanicalPlant.from_functions(...)``,
            ``LinearPlant(...)``, ``mpadrc.plant("two-link-arm")``), or a ``[plant]`` table or ``--plant``
            string (:func:`mpadrc.sim.scenario.with_plant`).  The workers receive the plant object itself,
            pickled (:mod:`mpadrc.campaign.given`).
        params : str, optional
            The parameter set of the scenario's (or ``plant``'s named) plant (``--params``); not with a plant
            object (it has its own).
        name : str, optional
            Default: the stem of ``source``, else ``"campaign"``.
        description, runs, seed, duration, Ts, transient_s
            The ``[campaign]`` keys of the same names.
        params_set, distribution, percent, std_percent, vary
            The ``[parameters]`` keys (``params_set`` is ``set``).
        wind_seeds, noise_seeds
            ``[seeds] wind`` and ``noise``.
        grid : mapping, optional
            The ``[grid.TYPE]`` tables, ``{TYPE: {key: values}}``.
        source : str
            The study file it came from (for messages and the default name); empty for none.
        base_dir : Path, optional
            The folder a relative ``scenario`` path is resolved against (the study file's).

        Examples
        --------
        >>> import mpadrc
        >>> study = CampaignStudy.create(
        ...     {"scenario": {"duration": 0.2, "Ts": 1e-3}, "actuator": {"tau_max": [150.0, 15.0]}},
        ...     {"pd": {"type": "pd", "Kp": [80.0, 8.0], "Kv": [6.0, 0.5], "tau_d": 1e-3}},
        ...     plant=mpadrc.plant("two-link-arm"), name="arm-pd", runs=4, vary=["m2"], percent=10.0,
        ... )
        >>> study.total_runs, study.vary
        (4, ('m2',))
        """
        camp: dict[str, Any] = {
            "name": name if name is not None else (Path(source).stem if source else "campaign"),
            "description": description,
            "scenario": scenario if isinstance(scenario, (str, Path)) else "<given>",
            "controllers": list(controllers) if isinstance(controllers, Mapping) else controllers,
            "runs": runs,
            "seed": seed,
        }
        for key, value in (("duration", duration), ("Ts", Ts), ("transient_s", transient_s)):
            if value is not None:
                camp[key] = value
        prm: dict[str, Any] = {"distribution": distribution}
        given_prm: dict[str, Any] = {"set": params_set, "percent": percent, "std_percent": std_percent, "vary": vary}
        prm |= {k: v for k, v in given_prm.items() if v is not None}
        doc = {
            "campaign": camp,
            "parameters": prm,
            "seeds": {k: v for k, v in (("wind", wind_seeds), ("noise", noise_seeds)) if v is not None},
            **({} if grid is None else {"grid": grid}),
        }
        checked = campaign_schema().check(given.document(doc))
        scen, scen_ref = _scenario_of(scenario, controllers, plant, params, base_dir, source)
        return cls._validated(checked, scen, scen_ref, source)

    @classmethod
    @file_errors
    def from_dict(
        cls,
        data: Mapping[str, Any],
        source: str = "",
        base_dir: Path | None = None,
        *,
        plant: Any = None,
        params: str | None = None,
    ) -> CampaignStudy:
        """Validate a parsed study document (raises ConfigError naming the key) into :meth:`create`'s call.

        Parameters
        ----------
        data : mapping
            The parsed TOML document.
        source : str
            The file it came from (its stem is the default ``[campaign] name``); empty for none.
        base_dir : Path, optional
            The folder relative scenario paths are resolved against (the study file's).
        plant, params : optional
            Replace the scenario's plant and/or parameter set (:meth:`create`; ``mpadrc sweep --plant/--params``
            give a name or file).
        """
        if not isinstance(data, Mapping):
            raise InputError("a study must be a table")
        checked = campaign_schema().check(data)
        camp = checked["campaign"]
        prm = checked.get("parameters", {})
        seeds = checked.get("seeds", {})
        keys = {
            k: camp[k] for k in ("name", "description", "runs", "seed", "duration", "Ts", "transient_s") if k in camp
        }
        keys |= {k: prm[k] for k in ("distribution", "percent", "std_percent", "vary") if k in prm}
        if "set" in prm:
            keys["params_set"] = prm["set"]
        keys |= {f"{k}_seeds": seeds[k] for k in ("wind", "noise") if k in seeds}
        return cls.create(
            camp["scenario"],
            camp["controllers"],
            plant=plant,
            params=params,
            grid=checked.get("grid"),
            source=source,
            base_dir=base_dir,
            **keys,
        )

    @classmethod
    def _validated(cls, checked: Mapping[str, Any], scenario: Any, scen_ref: str, source: str) -> CampaignStudy:
        """The study of the checked document ``checked`` (:func:`campaign_schema`) on the validated ``scenario``."""
        camp = checked["campaign"]
        name = camp["name"]
        if (
            not name
            or len(name) > MAX_NAME_CHARS
            or any(c in name for c in "/\\")
            or name.startswith(".")
            or not name.isprintable()
        ):
            raise InputError(
                f"[campaign] name: must be a non-empty name of at most {MAX_NAME_CHARS} printable characters, "
                f"without slashes or a leading dot (it names the output folder), got {_v.shown(name)}"
            )
        description = camp.get("description", "")
        runs = camp.get("runs", 100)
        seed = camp.get("seed", 0)
        duration = camp.get("duration", float(scenario.duration))
        Ts = camp.get("Ts", float(scenario.Ts))
        if Ts >= duration:
            raise InputError(f"[campaign] Ts: must be shorter than duration ({Ts:g} >= {duration:g})")
        if duration / Ts > 1e9:
            raise InputError(f"[campaign] duration: more than 1e9 periods per run ({duration:g} / {Ts:g})")
        from mpadrc.sim.engine import check_integration

        check_integration(round(duration / Ts), scenario.substeps, where="[campaign] duration")
        transient_s = camp.get("transient_s")
        if transient_s is not None and not transient_s < duration:
            raise InputError(f"[campaign] transient_s: must be shorter than duration ({transient_s:g} >= {duration:g})")

        entries: list[str] = []
        for i, c in enumerate(camp["controllers"]):
            try:
                entry = scenario.entry(c)
            except ValueError as exc:
                raise InputError(f"[campaign] controllers[{i}]: {exc}") from None
            if entry in entries:
                raise InputError(f"[campaign] controllers[{i}]: {c!r} is listed twice")
            entries.append(entry)

        prm = checked.get("parameters", {})
        set_name = prm.get("set", scenario.params_name)
        if "set" in prm:
            if given.is_given(scenario) and set_name != scenario.params_name:
                raise InputError(
                    f"[parameters] set: the plant was given as an object, with its own parameters (set "
                    f"{scenario.params_name!r}), not {set_name!r}; give the plant of that set instead"
                )
            try:
                set_name = getattr(scenario.plant(set_name), "params_name", None) or set_name
            except ValueError as exc:
                raise InputError(f"[parameters] set: {exc}") from None
        dist = prm.get("distribution", "box")
        from mpadrc.campaign.plan import plant_parameters, resolve_vary

        label = _plant_label(scenario)
        if dist != "nominal" and not plant_parameters(scenario.plant(set_name)):
            raise InputError(
                f"[parameters] distribution: the plant {label!r} has no "
                "numeric parameters to draw (a plant carries them as `params`: "
                "MechanicalPlant.from_symbolic's params, a dataclass plant's params; from_functions "
                'plants have none); use distribution = "nominal" '
                "(the samples then vary the wind and noise seeds, and the gain grids)"
            )
        percent = std_percent = None
        if dist == "box":
            if "std_percent" in prm:
                raise InputError('[parameters] std_percent: only for distribution = "normal"')
            percent = prm.get("percent", 10.0)
        elif dist == "normal":
            if "percent" in prm:
                raise InputError('[parameters] percent: only for distribution = "box"')
            std_percent = prm.get("std_percent", 5.0)
        else:
            for key in ("percent", "std_percent"):
                if key in prm:
                    raise InputError(f'[parameters] {key}: not used with distribution = "nominal"')
        table = plant_parameters(scenario.plant(set_name))
        if "vary" not in prm:
            if dist != "nominal":
                raise InputError(
                    f"[parameters] vary: name the parameters of the plant {label!r} to vary, of: {', '.join(table)}"
                )
            vary: tuple[str, ...] = ()
        else:  # any numeric parameter of the plant (plan.plant_parameters), or its stem
            vary = resolve_vary(list(prm["vary"]), scenario.plant(set_name))
            if dist != "nominal":
                from mpadrc.campaign.execute import with_parameters

                with_parameters(scenario.plant(set_name), {v: table[v] for v in vary})

        seeds = checked.get("seeds", {})
        modes = {key: seeds.get(key, "per-run") for key in ("wind", "noise")}
        if "wind" in seeds and modes["wind"] == "per-run" and not hasattr(scenario.wind, "seed"):
            raise InputError(f"[seeds] wind: the scenario's wind ({type(scenario.wind).__name__}) has no seed")
        if "noise" in seeds and modes["noise"] == "per-run" and scenario.noise is None:
            raise InputError("[seeds] noise: the scenario has no measurement noise")

        types_used = {scenario.controllers[e]["type"] for e in entries}
        grid = _grid(checked.get("grid", {}), types_used, scenario.n)
        study = cls(
            name=name,
            description=description,
            scenario_ref=scen_ref,
            scenario=scenario,
            controllers=tuple(entries),
            runs=runs,
            seed=seed,
            duration=duration,
            Ts=Ts,
            params_set=set_name,
            distribution=dist,
            percent=percent,
            std_percent=std_percent,
            vary=vary,
            wind_seeds=modes["wind"],
            noise_seeds=modes["noise"],
            grid={k: dict(v) for k, v in grid.items()},
            source=source,
            transient_s=None if transient_s is None else float(transient_s),
        )
        total = runs * study.configurations_per_sample
        if total > MAX_RUNS:
            raise InputError(
                f"[campaign] runs: {runs} samples x {study.configurations_per_sample} "
                f"configurations = {total} runs; at most {MAX_RUNS}"
            )
        for entry in entries:  # build every controller at every grid point: bad gains fail here
            for point in study.grid_points(entry):
                try:
                    scenario.controller(entry, **study.overrides(entry, point))
                    scenario_at(scenario, point).actuator.output_resolutions(scenario.n)
                except ValueError as exc:
                    where = f"[grid.{scenario.controllers[entry]['type']}]" if point else "[campaign] controllers"
                    raise InputError(f"{where}: controller {entry!r} at {dict(point)}: {exc}") from None
        return study

    # -------------------------------------------------------- the runs
    def nominal_parameters(self) -> dict[str, float]:
        """The plant's numeric parameters the samples are drawn around, ``{name: nominal value}`` by the plant's
        own names (:func:`~mpadrc.campaign.plan.plant_parameters`; ``{}`` for a plant without any, whose samples
        vary only the seeds)."""
        from mpadrc.campaign.plan import plant_parameters

        return plant_parameters(self.scenario.plant(self.params_set))

    def controller_type(self, entry: str) -> str:
        """The controller type (``mp-adrc``, ``ladrc``, ``pd``) of a scenario entry."""
        return str(self.scenario.controllers[entry]["type"])

    def grid_points(self, entry: str) -> tuple[tuple[tuple[str, Any], ...], ...]:
        """Grid points of a controller entry as ``((key, value), ...)`` tuples (one empty point without a grid).

        Keys in :func:`grid_keys` order, the last key varying fastest.
        """
        axes = self.grid.get(self.controller_type(entry), {})
        keys = [k for k in grid_keys(self.controller_type(entry)) if k in axes]
        return tuple(tuple(zip(keys, combo, strict=True)) for combo in itertools.product(*(axes[k] for k in keys)))

    def overrides(self, entry: str, point: Sequence[tuple[str, Any]]) -> dict[str, Any]:
        """Gain overrides for :meth:`Scenario.run` of controller ``entry`` at the grid point ``point``
        (``(key, value)`` pairs; ``beta0_scale`` resolved)."""
        return gain_overrides(self.scenario, entry, point)

    @property
    def configurations_per_sample(self) -> int:
        """Controller configurations (entry x grid point) run on each Monte Carlo sample."""
        return sum(len(self.grid_points(e)) for e in self.controllers)

    @property
    def total_runs(self) -> int:
        return self.runs * self.configurations_per_sample

    @property
    def metrics_window(self) -> tuple[float | None, str]:
        """Where the runs' metrics start (s) and, when that is not the scenario's own ``transient_s``, why.

        :func:`mpadrc.sim.scenario.metrics_start` with this study's duration: a run not longer than the
        scenario's transient starts its metrics at ``duration / 5``, so its RMS includes part of the start-up
        transient that the scenario's own runs exclude; the note says so (``mpadrc sweep`` prints it first and
        the campaign summary records it).  ``[campaign] transient_s`` chooses the start instead.
        """
        from mpadrc.sim.scenario import metrics_start

        if self.transient_s is not None:
            return self.transient_s, ""
        return metrics_start(self.scenario.transient_s, self.duration)

    def with_runs(self, runs: int) -> CampaignStudy:
        """The same study with ``runs`` Monte Carlo samples (the seeds of sample i unchanged)."""
        from dataclasses import replace

        if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or not 1 <= runs <= MAX_RUNS:
            raise InputError(f"runs must be an integer between 1 and {MAX_RUNS}, got {runs!r}")
        total = int(runs) * self.configurations_per_sample
        if total > MAX_RUNS:
            raise InputError(f"runs: {runs} samples give {total} runs; at most {MAX_RUNS}")
        return replace(self, runs=int(runs))

    # ------------------------------------------------------ identity
    def as_dict(self) -> dict[str, Any]:
        """The normalized study (JSON-ready; the scenario as its file contents)."""
        return {
            "name": self.name,
            "description": self.description,
            "scenario": self.scenario_ref,
            "scenario_data": _plain(given.user_document(self.scenario)),
            # a plant given as an object (no [plant] table in scenario_data): what identifies it
            **({"plant": given.plant_recipe(self.scenario.built_plant)} if given.is_given(self.scenario) else {}),
            "controllers": list(self.controllers),
            "runs": self.runs,
            "seed": self.seed,
            "duration": self.duration,
            "Ts": self.Ts,
            "params_set": self.params_set,
            "distribution": self.distribution,
            "percent": self.percent,
            "std_percent": self.std_percent,
            "vary": list(self.vary),
            "wind_seeds": self.wind_seeds,
            "noise_seeds": self.noise_seeds,
            "grid": _plain(self.grid),
            # only when given, so that the fingerprints of studies without it are those they always had
            **({} if self.transient_s is None else {"transient_s": self.transient_s}),
        }

    def fingerprint(self) -> str:
        """SHA-256 of everything that defines a run (not ``runs``: a campaign may be extended on resume).

        The normalized study and its scenario's contents, the mpadrc version, the built plant's numeric
        parameters (:func:`~mpadrc.campaign.plan.plant_parameters` of the study's set) and, for a plant made
        by a factory, the SHA-256 of the factory's source file: a factory edited between an interruption and
        ``--resume`` is another campaign, not a second plant in the same table.  Modules that the factory
        file imports are covered only through the parameters they give the plant.
        """
        from mpadrc import __version__
        from mpadrc.campaign.plan import plant_parameters

        d = self.as_dict()
        d.pop("runs")
        d.pop("description")
        d.pop("scenario")  # the path may differ between machines; its contents are in scenario_data
        d["mpadrc"] = __version__
        d["plant_parameters"] = plant_parameters(self.scenario.plant(self.params_set))
        d["plant_source"] = None if given.is_given(self.scenario) else factory_source_hash(self.scenario.plant_spec)
        text = json.dumps(d, sort_keys=True, allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()


def factory_source_hash(spec: Any) -> str | None:
    """SHA-256 of the source file of a factory plant's module (``FILE.py:FUNCTION`` or ``MODULE:FUNCTION``), or
    None for a built-in or linear plant (and for a module without a source file).

    Parameters
    ----------
    spec : mpadrc.config.plant_spec.PlantSpec or None
        The scenario's plant.
    """
    import importlib.util

    if spec is None or getattr(spec, "kind", None) != "factory" or not spec.factory:
        return None
    target = spec.factory.rpartition(":")[0]
    if target.endswith(".py") or "/" in target or "\\" in target:
        path = Path(target)
        if not path.is_absolute():
            path = Path(spec.base_dir or ".") / path
    else:
        try:
            found = importlib.util.find_spec(target)
        except (ImportError, ValueError):
            found = None
        if found is None or not found.origin or not Path(found.origin).is_file():
            return None
        path = Path(found.origin)
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError as exc:
        raise InputError(f"[plant] factory: cannot read {path}: {exc.strerror or exc}") from None


def load_campaign_study(name_or_path: str | Path, *, plant: Any = None, params: str | None = None) -> CampaignStudy:
    """Load and validate a study file.

    Parameters
    ----------
    name_or_path : str or Path
        A bundled name such as ``two-link-arm``, or a path (:func:`study_path`).
    plant, params : optional
        Replace the scenario's plant and/or parameter set (see :meth:`CampaignStudy.from_dict`).

    Examples
    --------
    >>> study = load_campaign_study("quick")
    >>> study.total_runs == study.runs * study.configurations_per_sample
    True
    """
    path = study_path(name_or_path)
    data, _ = read_toml(path)
    return CampaignStudy.from_dict(data, source=str(path), base_dir=path.parent, plant=plant, params=params)
