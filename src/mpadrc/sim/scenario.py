"""Scenario files (TOML): a plant, signals, sampling and named controllers, validated strictly.

A scenario is everything a run needs apart from the controller choice.  What a
source leaves unstated (a reference only drawn, a noise level, a sample
time) belongs in ``[scenario] assumptions``.

Every key is checked before anything is computed, by the schema engine of
every file (:mod:`mpadrc.config.schema`, :func:`scenario_schema`; the keys of
``[controllers.NAME]`` are those its type registered in
:mod:`mpadrc.controllers.registry`): an unknown section or key, a wrong
type, a non-finite or non-positive value where a positive one is needed,
or an unknown plant or parameter-set name raises
:class:`~mpadrc.errors.ConfigError` naming the key
(``[wind] amplitde_m_s: unknown key; valid: ...``).

Format (all sections but ``[scenario]`` optional)::

    [plant]      the plant (mpadrc.config.plant_spec), required: name = "two-link-arm" | ... (any
                 name of mpadrc.plants.available()), params (its parameter set), variant, options
                 (the plant's keyword options); or factory = "arm.py:make_plant" (relative to this
                 file) | "package.module:make_plant"; or kind = "linear" with B, A1, A0 (n x n), G (n)
    [scenario]   name, description, duration, Ts, substeps, method ("zoh"|"euler"), transient_s,
                 noise_cutoff_hz, q0, qd0 (n-vectors), assumptions (list of strings)
    [actuator]   tau_max (a number or an n-vector), anti_windup ("back-calculation" (default)
                 | "clamp" | "none"); the drive after the saturation, each a number or an n-vector,
                 all off by default: delay (whole periods), bits or resolution (output quantisation),
                 rate_limit (units/s), bandwidth (rad/s, first-order lag)
    [sensor]     resolution (the position measurement's quantisation step, e.g. 2 pi / counts)
    [reference]  kind = "sinusoid" (amplitude, frequency_hz, phase_rad, offset) | "constant" (value)
                 | "quintic" (start, goal, duration_s, t0_s) | "waypoints" (points,
                 start_times_s, durations_s) | "minimum-jerk" (points, v_max, a_max, t0_s,
                 dwell_s, synchronise); the last three also v_max, a_max (checked),
                 check_working_range; numbers or n-vectors
    [wind]       kind = "none" | "constant" | "one-minus-cosine" | "gusty" | "turbulent",
                 plus that profile's fields (mpadrc.sim.signals); plants with a wind input only
    [noise]      std (a number or an n-vector, in the axes' units), seed
    [controllers.NAME]  type = "mp-adrc" (p, omega0, beta0, form, label)
                        | "ladrc" (omega0, omega_c or K1/K2, B_hat = "nominal" (B(q0) of the
                          plant with the set ``nominal_params``, default the scenario's) or a
                          matrix, label)
                        | "pd" (Kp, Kv, tau_d, feedforward, feedforward_params (the set of
                          the model its computed torque uses, Eq. (76); default the scenario's),
                          label)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

import numpy as np

from mpadrc.config import bundled_file, file_errors, read_toml
from mpadrc.config import schema as sc_
from mpadrc.config.plant_spec import PlantSpec, parse_plant
from mpadrc.controllers import Actuator, LinearController, Sensor
from mpadrc.controllers.actuator import ANTI_WINDUP_RULES, MAX_BITS
from mpadrc.controllers.registry import BuildSetting, controller_type, controller_types
from mpadrc.errors import ConfigError, InputError
from mpadrc.sim import references as refs
from mpadrc.sim import signals as sig

__all__ = ["Scenario", "load_scenario", "scenario_path", "scenario_schema"]

_WIND_CLASSES = {
    "none": sig.NoWind,
    "constant": sig.ConstantWind,
    "one-minus-cosine": sig.OneMinusCosineGust,
    "gusty": sig.GustyWind,
    "turbulent": sig.TurbulentWind,
}
# a reference class by kind
_REFERENCE_KINDS: dict[str, Any] = {
    "sinusoid": refs.SinusoidReference,
    "constant": refs.ConstantReference,
}


def _class_table(cls: Any, doc: str) -> sc_.Table:
    """The keys of a signal class (its constructor checks the values)."""
    names = tuple(f.name for f in fields(cls) if f.init)
    what = f"{doc}.{cls.__name__}"
    return sc_.Table({k: sc_.anything(doc=what) for k in names})


def _trajectory_tables() -> dict[str, sc_.Table]:
    """The keys of the quintic trajectories (``mpadrc.sim.references``; docs/simulation.md, Trajectories)."""

    def per_axis(doc: str, required: bool = False, low: float | None = None) -> sc_.Field:
        return sc_.list_of(sc_.number(low=low), scalar=True, required=required, doc=doc)

    def rows(doc: str, low: float | None = None) -> sc_.Field:
        return sc_.list_of(sc_.list_of(sc_.number(low=low), scalar=True), required=True, doc=doc)

    def limits(checked: bool) -> dict[str, sc_.Field]:
        use = "checked" if checked else "sets the durations"
        return {
            "v_max": sc_.list_of(sc_.positive(), scalar=True, doc=f"bound on abs(r_dot) per axis, {use}"),
            "a_max": sc_.list_of(sc_.positive(), scalar=True, doc=f"bound on abs(r_ddot) per axis, {use}"),
            "check_working_range": sc_.boolean(
                False,
                doc="true: the reference must stay in the plant's working range (and within its qd_max, "
                "the v_max when none is given)",
            ),
        }

    return {
        "quintic": sc_.Table(
            {
                "start": per_axis("q0 per axis", required=True),
                "goal": per_axis("q1 per axis", required=True),
                "duration_s": per_axis("T per axis, s (0 only on an axis that does not move)", True, 0.0),
                "t0_s": per_axis("start time per axis, s (default 0)"),
                **limits(checked=True),
            },
            doc="mpadrc.sim.references.QuinticReference",
        ),
        "waypoints": sc_.Table(
            {
                "points": rows("K + 1 waypoints, each a number or an n-vector"),
                "start_times_s": sc_.list_of(sc_.number(), increasing=True, required=True, doc="K move starts, s"),
                "durations_s": rows("K move durations, s, each a number or an n-vector", low=0.0),
                **limits(checked=True),
            },
            doc="mpadrc.sim.references.WaypointReference",
        ),
        "minimum-jerk": sc_.Table(
            {
                "points": rows(">= 2 waypoints, each a number or an n-vector"),
                "t0_s": sc_.number(0.0, doc="start of the first move, s"),
                "dwell_s": sc_.number(0.0, low=0.0, doc="hold at each intermediate waypoint, s"),
                "synchronise": sc_.boolean(True, doc="true: the axes of a move arrive together"),
                **limits(checked=False),
            },
            doc="mpadrc.sim.references.minimum_jerk (v_max or a_max required)",
        ),
    }


def _reference_node(default: str) -> sc_.OneOf:
    return sc_.OneOf(
        "kind",
        {
            **{k: _class_table(c, "mpadrc.sim.references") for k, c in _REFERENCE_KINDS.items()},
            **_trajectory_tables(),
        },
        default=default,
        doc="numbers broadcast, lists have n entries; default: constant (0 on every axis)",
    )


def _controller_node() -> sc_.TableOf:
    """``[controllers.NAME]``: one table per entry, its keys those of its type (the controller registry)."""
    variants = {}
    for name in controller_types():
        entry = controller_type(name)
        variants[name] = sc_.Table(
            {"label": sc_.string(doc="the entry's label in tables and figures"), **entry.gains}, doc=entry.doc
        )
    return sc_.TableOf(each=sc_.OneOf("type", variants, default=lambda n: n if n in variants else None))


def scenario_schema() -> sc_.Schema:
    """The keys of a scenario file (``[plant]``: :mod:`mpadrc.config.plant_spec`); built from the controller
    registry at each call, so a registered controller type is a valid ``type`` at once."""
    number_or_vector = sc_.list_of(sc_.number(), scalar=False)
    return sc_.Schema(
        {
            "scenario": sc_.Table(
                {
                    "name": sc_.string(doc="default: the file's stem"),
                    "description": sc_.string(""),
                    "duration": sc_.positive(0.5, doc="s"),
                    "Ts": sc_.positive(1e-6, doc="controller period, s"),
                    "substeps": sc_.integer(1, low=1, doc="RK4 steps per period"),
                    "method": sc_.string("zoh", choices=("zoh", "euler")),
                    "transient_s": sc_.number(low=0.0, doc="s"),
                    "noise_cutoff_hz": sc_.positive(100.0),
                    "q0": number_or_vector,
                    "qd0": number_or_vector,
                    "assumptions": sc_.list_of(sc_.string(), nonempty=False),
                }
            ),
            "actuator": sc_.Table(
                {
                    "tau_max": sc_.list_of(sc_.positive(), scalar=True, doc="a number or an n-vector"),
                    "anti_windup": sc_.string("back-calculation", choices=ANTI_WINDUP_RULES),
                    "delay": sc_.list_of(
                        sc_.integer(low=0, high=10**6), scalar=True, doc="computational delay, whole periods"
                    ),
                    "bits": sc_.list_of(
                        sc_.integer(low=1, high=MAX_BITS),
                        scalar=True,
                        doc="output converter word length over +/- tau_max (not with resolution)",
                    ),
                    "resolution": sc_.list_of(
                        sc_.positive(), scalar=True, doc="output converter step, input units (not with bits)"
                    ),
                    "rate_limit": sc_.list_of(sc_.positive(), scalar=True, doc="slew-rate limit, input units/s"),
                    "bandwidth": sc_.list_of(sc_.positive(), scalar=True, doc="first-order lag, rad/s"),
                }
            ),
            "sensor": sc_.Table(
                {
                    "resolution": sc_.list_of(
                        sc_.positive(), scalar=True, doc="position quantisation step, e.g. 2 pi / counts"
                    )
                }
            ),
            "reference": _reference_node("constant"),
            "wind": sc_.OneOf(
                "kind",
                {k: _class_table(c, "mpadrc.sim.signals") for k, c in _WIND_CLASSES.items()},
                default="none",
                doc="plants with a wind input only",
            ),
            "noise": sc_.Table({"std": sc_.list_of(sc_.number(low=0.0), scalar=True), "seed": sc_.integer(0)}),
            "controllers": _controller_node(),
        }
    )


def scenario_path(name_or_path: str | Path) -> Path:
    """The scenario file ``name_or_path``: a bundled scenario name (``two-link-arm-sim``, ``rigid-body-sim``:
    package data, see :func:`mpadrc.config.bundled_file`) or a path to a TOML file."""
    text = str(name_or_path)
    bundled = bundled_file(text)
    if bundled is not None:
        return bundled
    path = Path(text)
    if not path.is_file():
        raise InputError(f"scenario file not found: {text}")
    return path


def _nvec(section: str, key: str, value: float | tuple[float, ...], n: int) -> tuple[float, ...]:
    """A validated number (broadcast) or vector as an n-vector: its length must be the plant's n."""
    if isinstance(value, float):
        return (value,) * n
    if len(value) != n:
        raise InputError(
            f"{sc_.where(section, key)}: must have {n} entries (one per axis of the plant), got {len(value)}"
        )
    return tuple(value)


def _construct(section: str, cls: type, kwargs: Mapping[str, Any]) -> Any:
    conv = {k: (list(v) if isinstance(v, list) else v) for k, v in kwargs.items()}
    try:
        return cls(**conv)
    except (TypeError, ValueError) as exc:
        raise InputError(f"[{section}] {exc}") from None


def _axes_entry(key: str, value: float | tuple[float, ...], n: int) -> tuple[float, ...]:
    """A checked number (a 1-tuple: the reference broadcasts it) or an n-vector of ``[reference] key``."""
    if isinstance(value, float):
        return (value,)
    if len(value) != n:
        raise sc_.fail(
            sc_.where("reference", key), f"must have {n} entries (one per axis of the plant), got {len(value)}"
        )
    return value


def _trajectory(kind: str, raw: Mapping[str, Any], n: int, plant: Any) -> Any:
    """``[reference] kind = "quintic" | "waypoints" | "minimum-jerk"``: built, then checked against its limits."""
    vec = {k: _axes_entry(k, v, n) for k, v in raw.items() if k in ("start", "goal", "duration_s", "t0_s")}
    rows = {
        k: tuple(_axes_entry(f"{k}[{j}]", x, n) for j, x in enumerate(raw[k]))
        for k in ("points", "durations_s")
        if k in raw
    }
    bounds = {k: _axes_entry(k, raw[k], n) for k in ("v_max", "a_max") if k in raw}
    if kind == "waypoints" and len(rows["points"]) != len(raw["start_times_s"]) + 1:
        raise sc_.fail(
            sc_.where("reference", "points"),
            f"{len(rows['points'])} waypoints; {len(raw['start_times_s'])} start times need one more",
        )
    if kind == "minimum-jerk" and not bounds:
        raise sc_.fail(sc_.where("reference", "v_max"), "minimum-jerk needs v_max or a_max (or both)")
    if raw.get("check_working_range", False):
        limits = refs.TrajectoryLimits.from_plant(plant, **bounds)
    else:
        names = getattr(plant, "axis_names", None)
        limits = refs.TrajectoryLimits(**bounds, axis_names=None if names is None else tuple(names))
    try:
        if kind == "quintic":
            ref: Any = refs.QuinticReference(**vec)
        elif kind == "waypoints":
            ref = refs.WaypointReference(rows["points"], raw["start_times_s"], rows["durations_s"])
        else:
            ref = refs.minimum_jerk(
                rows["points"],
                limits,
                t0_s=raw.get("t0_s", 0.0),
                dwell_s=raw.get("dwell_s", 0.0),
                synchronise=raw.get("synchronise", True),
            )
        limits.check(ref, n)
    except InputError as exc:
        raise InputError(f"[reference] {exc}") from None
    return ref


def _reference(data: Mapping[str, Any], n: int = 3, plant: Any = None) -> Any:
    """The reference; without a ``[reference]`` table a constant 0 for every plant.

    ``plant`` (the scenario's) gives the working range a trajectory with ``check_working_range`` is held to."""
    raw = _reference_node("constant").check(data.get("reference", {}), "reference")
    kind = raw.pop("kind")
    if kind in ("quintic", "waypoints", "minimum-jerk"):
        if raw.get("check_working_range", False) and plant is None:
            raise InputError("[reference] check_working_range: needs the scenario's plant")
        return _trajectory(kind, raw, n, plant)
    if kind == "constant" and not raw:
        raw["value"] = [0.0] * n
    for key, value in raw.items():
        if isinstance(value, list) and len(value) != n:
            raise InputError(f"[reference] {key}: must have {n} entries (one per axis of the plant), got {len(value)}")
    return _construct("reference", _REFERENCE_KINDS[kind], raw)


def _wind(checked: Mapping[str, Any]) -> Any:
    raw = dict(checked.get("wind", {"kind": "none"}))
    kind = raw.pop("kind")
    return _construct("wind", _WIND_CLASSES[kind], raw)


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario (see the module docstring for the file format).

    Attributes
    ----------
    plant_spec : mpadrc.config.plant_spec.PlantSpec
        The plant as named in the file's ``[plant]``.
    n : int
        The plant's number of axes; ``q0``, ``qd0``, the reference, the noise and the actuator limits are
        n-vectors.
    params_name : str or None
        The plant's parameter set (resolved full name; None for a plant without sets).
    variant : str or None
        The plant's ``variant`` option (the model variant of a plant that has several; None for others).
    built_plant : Plant
        The plant, built once when the file was validated (:meth:`plant`).
    actuator : Actuator
        ``[actuator]``: the saturation and the drive after it (delay, output quantisation, rate limit, lag).
    sensor : Sensor or None
        ``[sensor]``: the measurement's quantisation (None without the table).
    """

    name: str
    description: str
    params_name: str | None
    variant: str | None
    duration: float
    Ts: float
    substeps: int
    method: str
    transient_s: float | None
    noise_cutoff_hz: float
    q0: tuple[float, ...]
    qd0: tuple[float, ...]
    reference: Any
    wind: Any
    noise: sig.WhiteNoise | None
    actuator: Actuator
    anti_windup: str
    controllers: Mapping[str, Mapping[str, Any]]
    sensor: Sensor | None = None
    assumptions: tuple[str, ...] = ()
    source: str = ""
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False)
    plant_spec: PlantSpec | None = None
    n: int = 3
    built_plant: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        own = getattr(self.built_plant, "params_name", None)
        if own is not None and self.params_name != own:  # e.g. dataclasses.replace(scen, params_name=...)
            raise InputError(
                f"params_name {self.params_name!r} is not the plant's set {own!r}: load the scenario "
                "with load_scenario(..., params=...) to change the plant's parameter set"
            )

    @classmethod
    @file_errors
    def from_dict(cls, data: Mapping[str, Any], source: str = "") -> Scenario:
        """Validate the parsed TOML document ``data`` (raises ConfigError naming the key); ``source`` names the
        file it came from (empty for none)."""
        checked = scenario_schema().check(data, extra=("plant", "reference"))
        sc = checked.get("scenario", {})
        act = checked.get("actuator", {})
        noise_kw = checked.get("noise", {})
        spec = _plant_spec(data, source)
        plant = spec.build()
        n = int(plant.n)
        params_name = getattr(plant, "params_name", None) or spec.params
        variant = spec.options.get("variant") if spec.kind == "builtin" else None
        if variant is None and hasattr(plant, "variant"):
            variant = plant.variant
        method = sc.get("method", "zoh")
        substeps = sc.get("substeps", 1)
        anti_windup = act.get("anti_windup", "back-calculation")
        if "tau_max" not in act:
            raise InputError(
                "[actuator] tau_max: required (the effort limit, a number or an n-vector; there is no default)"
            )
        tau_max = act["tau_max"]
        if not isinstance(tau_max, float):
            tau_max = _nvec("actuator", "tau_max", tau_max, n)
        noise = None
        if noise_kw and "std" in noise_kw:
            std = _nvec("noise", "std", noise_kw["std"], n)
            if max(std) > 0.0:
                noise = sig.WhiteNoise(std, seed=noise_kw.get("seed", 0))
        duration = sc.get("duration", 0.5)
        Ts = sc.get("Ts", 1e-6)
        if Ts >= duration:
            raise InputError(f"[scenario] Ts: must be shorter than duration ({Ts} >= {duration})")
        from mpadrc.sim.engine import check_integration

        check_integration(
            round(duration / Ts), substeps, where="[scenario] substeps", periods_where="[scenario] duration"
        )
        transient = sc.get("transient_s")
        if transient is not None and transient >= duration:
            raise InputError(f"[scenario] transient_s: must be < duration ({transient} >= {duration})")
        wind = _wind(checked)
        if "wind" in data and not isinstance(wind, sig.NoWind) and _n_wind(plant) == 0:
            raise InputError(
                f"[wind] kind: the plant {spec.label!r} has no wind input (no aerodynamics); "
                'use kind = "none" or leave [wind] out'
            )
        ctrls = {name: dict(cfg) for name, cfg in checked.get("controllers", {}).items()}
        for name, cfg in ctrls.items():
            if "feedforward_params" in cfg and spec.kind == "linear":
                raise InputError(
                    f"[controllers.{name}] feedforward_params: a linear plant given by matrices has no parameter sets"
                )
        scen = cls(
            name=sc.get("name", Path(source).stem if source else "scenario"),
            description=sc.get("description", ""),
            params_name=params_name,
            variant=variant,
            duration=duration,
            Ts=Ts,
            substeps=substeps,
            method=method,
            transient_s=transient,
            noise_cutoff_hz=sc.get("noise_cutoff_hz", 100.0),
            q0=_nvec("scenario", "q0", sc["q0"], n) if "q0" in sc else (0.0,) * n,
            qd0=_nvec("scenario", "qd0", sc["qd0"], n) if "qd0" in sc else (0.0,) * n,
            reference=_reference(data, n, plant),
            wind=wind,
            noise=noise,
            actuator=_actuator(tau_max, act, n),
            anti_windup=anti_windup,
            controllers=MappingProxyType(ctrls),
            sensor=_sensor(checked.get("sensor", {}), n),
            assumptions=sc.get("assumptions", ()),
            source=source,
            raw=MappingProxyType(dict(data)),
            plant_spec=spec,
            n=n,
            built_plant=plant,
        )
        try:  # the plant where the runs start, before any controller reads it (a bad M is the plant's fault)
            plant.linearize(np.array(scen.q0), np.array(scen.qd0))
        except InputError as exc:
            raise ConfigError(f"[plant] at [scenario] q0 = {list(scen.q0)}: {exc}") from None
        for name in ctrls:  # build every controller (and the PD's model) once: bad gains fail here
            scen.controller(name)
            scen.feedforward_plant(name)
        return scen

    # ------------------------------------------------------------ building
    def _plant_spec(self) -> PlantSpec:
        """:attr:`plant_spec` (set by :meth:`from_dict`, the one way a scenario is made)."""
        assert self.plant_spec is not None, "a Scenario carries its PlantSpec"
        return self.plant_spec

    def plant(self, params: str | None = None) -> Any:
        """The scenario's plant, or the same plant with the parameter set ``params``."""
        spec = self._plant_spec()
        if params is None or params == self.params_name or (spec.params is not None and params == spec.params):
            return self.built_plant
        try:
            return spec.with_params(params).build()
        except InputError as exc:
            raise InputError(str(exc).replace("[plant] params", "params")) from None

    @property
    def axis_names(self) -> tuple[str, ...]:
        """The plant's axis names."""
        names = getattr(self.built_plant, "axis_names", None)
        return tuple(names) if names else tuple(f"q{i + 1}" for i in range(self.n))

    def feedforward_params(self, name_or_type: str) -> str | None:
        """The parameter set of the model the PD's computed torque uses (Eq. (76)) for the entry (or bare
        controller type) ``name_or_type``; None for other controllers and for a PD without feed-forward."""
        cfg = self.controller_config(name_or_type)
        if "feedforward_params" not in controller_type(cfg["type"]).gains or not cfg.get("feedforward", True):
            return None
        return cfg.get("feedforward_params", self.params_name)

    def feedforward_plant(self, name_or_type: str) -> Any:
        """The plant whose computed torque the PD entry ``name_or_type`` uses (the nominal model, not the run's
        plant); None for other controllers."""
        cfg = self.controller_config(name_or_type)
        if "feedforward_params" not in controller_type(cfg["type"]).gains or not cfg.get("feedforward", True):
            return None
        where = f"[controllers.{self.entry(name_or_type)}] feedforward_params"
        try:
            return self.plant(cfg.get("feedforward_params"))
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None

    def entry(self, name_or_type: str) -> str:
        """The controller entry named ``name_or_type``, or the first entry of that type."""
        if name_or_type in self.controllers:
            return name_or_type
        for name, cfg in self.controllers.items():
            if cfg["type"] == name_or_type:
                return name
        valid = ", ".join(list(self.controllers) + list(controller_types()))
        raise InputError(f"scenario {self.name!r} has no controller {name_or_type!r}; valid: {valid}")

    def controller_config(self, name_or_type: str, **overrides: Any) -> dict[str, Any]:
        """The gains of the entry (or bare controller type) ``name_or_type`` with ``overrides`` applied."""
        try:
            cfg = dict(self.controllers[self.entry(name_or_type)])
        except ValueError:
            if name_or_type not in controller_types():
                raise
            cfg = {"type": name_or_type}
        allowed = {"type", "label", *controller_type(cfg["type"]).gains}
        for key, value in overrides.items():
            if value is None:
                continue
            if key not in allowed:
                raise InputError(f"{key} does not apply to a {cfg['type']} controller")
            cfg[key] = value
        return cfg

    def controller(self, name_or_type: str, **overrides: Any) -> LinearController:
        """Build the controller of the entry (or bare type) ``name_or_type`` (``overrides`` replace gains)."""
        cfg = self.controller_config(name_or_type, **overrides)
        t = cfg["type"]
        q0, qd0 = np.array(self.q0), np.array(self.qd0)
        setting = BuildSetting(
            n=self.n, anti_windup=self.anti_windup, nominal_B=lambda params: self.plant(params).linearize(q0, qd0).B
        )
        try:
            return controller_type(t).build(cfg, setting)
        except KeyError as exc:
            raise InputError(f"controller {name_or_type!r} ({t}) is missing {exc.args[0]!r}") from None
        except InputError as exc:
            if overrides:  # the caller's values (a campaign grid point): the caller names where they came from
                raise
            raise ConfigError(f"[controllers.{name_or_type}] {exc}") from None

    def label(self, name_or_type: str) -> str:
        """The display label of the entry ``name_or_type`` (its ``label`` key, else its name)."""
        cfg = self.controller_config(name_or_type)
        return str(cfg.get("label", name_or_type))

    def run(
        self,
        name_or_type: str,
        *,
        plant=None,
        Ts: float | None = None,
        duration: float | None = None,
        noise: sig.WhiteNoise | None | Literal["scenario"] = "scenario",
        progress=None,
        transient_s: float | None = None,
        **overrides: Any,
    ):
        """Run the scenario with one controller; returns a SimulationResult.

        Parameters
        ----------
        name_or_type : str
            A ``[controllers.NAME]`` entry or a controller type.
        plant : Plant, optional
            The plant to run (default the scenario's; a campaign passes a sampled one).  The PD's computed torque
            keeps the entry's model (:meth:`feedforward_plant`: the nominal one), whatever plant runs.
        Ts, duration : float, optional
            Override the scenario's.
        noise : WhiteNoise or None, optional
            Override the scenario's measurement noise.
        progress : callable, optional
            Passed to :func:`mpadrc.sim.engine.simulate`.
        transient_s : float, optional
            Start of the metrics window (s); default :func:`metrics_start` of the scenario's with this run's
            duration.
        **overrides
            Gains replacing the entry's.
        """
        from mpadrc.sim.engine import simulate

        ctrl = self.controller(name_or_type, **overrides)
        cfg = self.controller_config(name_or_type, **overrides)
        run_plant = plant if plant is not None else self.plant()
        duration = self.duration if duration is None else duration
        if transient_s is None:
            transient, _ = metrics_start(self.transient_s, duration)
        else:
            transient = transient_s
        extra = {}
        meta = {
            "scenario": self.name,
            "controller_entry": name_or_type,
            "plant": self._plant_spec().label,
            "params": self.params_name,
            "gains": {k: _plain(v) for k, v in cfg.items()},
        }
        ff = self.feedforward_plant(name_or_type)
        if ff is not None:
            extra["feedforward_plant"] = ff
            meta["feedforward_params"] = self.feedforward_params(name_or_type)
        return simulate(
            run_plant,
            ctrl,
            self.reference,
            wind=self.wind,
            noise=self.noise if noise == "scenario" else noise,
            Ts=self.Ts if Ts is None else Ts,
            duration=duration,
            substeps=self.substeps,
            actuator=self.actuator,
            sensor=self.sensor,
            method=self.method,
            q0=self.q0,
            qd0=self.qd0,
            transient_s=transient,
            noise_cutoff_hz=self.noise_cutoff_hz,
            progress=progress,
            meta=meta,
            **extra,
        )


def metrics_start(transient_s: float | None, duration: float) -> tuple[float | None, str]:
    """Where a run of ``duration`` s starts its metrics, given a scenario's ``transient_s``, and the note when that
    is not the scenario's own window.

    The scenario's ``transient_s`` when the run is longer than it (None: the engine's default,
    :func:`~mpadrc.sim.engine.default_transient`, ``min(0.1, duration/5)``); otherwise ``duration / 5``, a
    window proportional to the shortened run, which then includes part of the start-up transient the scenario's
    own runs exclude: the note says so.
    """
    if transient_s is None or transient_s < duration:
        return transient_s, ""
    start = duration / 5.0
    return start, (
        f"runs of {duration:g} s are not longer than the scenario's transient_s = {transient_s:g} s: their metrics "
        f"start at duration/5 = {start:g} s and include start-up transient that the scenario's own runs exclude "
        "(set [campaign] transient_s to choose the start)"
    )


def _n_wind(plant: Any) -> int:
    return int(getattr(plant.kernel(), "n_wind", 0))


#: The ``[actuator]`` keys of the drive after the saturation (the :class:`Actuator` fields of the same names).
ACTUATOR_LOOP_KEYS: tuple[str, ...] = ("delay", "bits", "resolution", "rate_limit", "bandwidth")


def _actuator(tau_max: float | tuple[float, ...], table: Mapping[str, Any] | None = None, n: int = 3) -> Actuator:
    """The :class:`Actuator` of ``[actuator]``: ``tau_max`` and the loop keys (n-vectors checked against ``n``)."""
    try:
        Actuator(tau_max)
    except (TypeError, ValueError) as exc:
        raise InputError(f"[actuator] tau_max: {exc}") from None
    kw: dict[str, Any] = {}
    for key in ACTUATOR_LOOP_KEYS:
        if table is not None and key in table:
            value = table[key]
            kw[key] = _nvec("actuator", key, tuple(value), n) if isinstance(value, (list, tuple)) else value
    try:
        return Actuator(tau_max, **kw)
    except (TypeError, ValueError) as exc:  # the message names the field
        raise InputError(f"[actuator] {exc}") from None


def _sensor(table: Mapping[str, Any], n: int) -> Sensor | None:
    """The :class:`Sensor` of ``[sensor]`` (None without a resolution)."""
    if "resolution" not in table:
        return None
    value = table["resolution"]
    if isinstance(value, (list, tuple)):
        value = _nvec("sensor", "resolution", tuple(value), n)
    try:
        return Sensor(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"[sensor] resolution: {exc}") from None


def _plant_spec(data: Mapping[str, Any], source: str) -> PlantSpec:
    """The ``[plant]`` table (required)."""
    if "plant" not in data:
        raise ConfigError(
            '[plant]: required section (name = "..." of mpadrc.plants.available(), factory = "FILE.py:FUNCTION" '
            'or kind = "linear"; see mpadrc.config.plant_spec)'
        )
    base = str(Path(source).resolve().parent) if source else None
    return parse_plant(data["plant"], base_dir=base)


def _plain(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


def with_plant(
    data: Mapping[str, Any], plant: str | Mapping[str, Any] | None = None, params: str | None = None
) -> dict[str, Any]:
    """A scenario document with its plant replaced (``--plant SPEC``) and/or its parameter set (``--params SET``).

    ``plant`` is a ``[plant]`` table or a ``--plant`` string (``NAME``, ``FILE.py:FUNCTION`` relative to the
    current folder, ``MODULE:FUNCTION``).  The result
    is validated by :meth:`Scenario.from_dict` like any file (an n-vector of the old plant that does not fit the
    new one is an error naming its key).
    """
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in data.items()}
    table = dict(out.get("plant", {}))
    if plant is not None:
        if isinstance(plant, str):
            text = plant.strip()
            if ":" in text:
                target, _, func = text.rpartition(":")
                if target.endswith(".py") or "/" in target:
                    target = str(Path(target).resolve())  # relative to the current folder, not the file's
                table = {"factory": f"{target}:{func}"}
            else:
                table = {"name": text}
        else:
            table = dict(plant)
    if params is not None:
        if table.get("kind") == "linear":
            raise InputError("params: a linear plant given by matrices has no parameter sets")
        table["params"] = params
    out["plant"] = table
    return out


def load_scenario(
    name_or_path: str | Path, *, plant: str | Mapping[str, Any] | None = None, params: str | None = None
) -> Scenario:
    """Load and validate a scenario file (a bundled name such as ``two-link-arm-sim``, or a path).

    Parameters
    ----------
    name_or_path : str or Path
    plant, params : optional
        Replace the file's plant and/or its parameter set (:func:`with_plant`; ``--plant`` / ``--params``).
    """
    path = scenario_path(name_or_path)
    data, _ = read_toml(path)
    if plant is not None or params is not None:
        data = with_plant(data, plant, params)
    return Scenario.from_dict(data, source=str(path))
