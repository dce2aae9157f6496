"""Scenario files (TOML): a plant, signals, sampling and named controllers, validated strictly.

A scenario is everything a run needs apart from the controller choice.  The
paper's Simulations 1 and 2 are ``analysis/sim1.toml`` and
``analysis/sim2.toml``; what the paper shows only in figures (reference,
wind, noise level, duration, sample time) is stated there as an assumption.

Every key is checked before anything is computed: an unknown section or
key, a wrong type, a non-finite or non-positive value where a positive one
is needed, or an unknown plant or parameter-set name raises
:class:`~mpadrc.errors.ConfigError` naming the key
(``[wind] amplitde_m_s: unknown key; valid: ...``).

Format (all sections but ``[scenario]`` optional)::

    [plant]      the plant (mpadrc.config.plant_spec): name = "wing" | "two-link-arm" | ...,
                 params (its parameter set), variant, options; or factory = "arm.py:make_plant"
                 (relative to this file) | "package.module:make_plant"; or kind = "linear" with
                 B, A1, A0 (n x n), G (n).  Default: the wing, with [scenario] params/variant
    [scenario]   name, description, params (the wing's set; same as [plant] params), variant
                 (the wing's), duration, Ts, substeps, method ("zoh"|"euler"), transient_s,
                 noise_cutoff_hz, q0, qd0 (n-vectors), assumptions (list of strings)
    [aero]       air_density_kg_m3, normal_force_coefficient, span_points, enabled (plants with
                 aerodynamics: the wing)
    [actuator]   tau_max (a number or an n-vector), anti_windup ("back-calculation" (default)
                 | "clamp" | "none")
    [reference]  kind = "default-flapping" (frequency_hz; the wing's 3 axes) | "sinusoid"
                 (amplitude_rad, frequency_hz, phase_rad, offset_rad) | "constant" (value_rad);
                 numbers or n-vectors
    [wind]       kind = "none" | "constant" | "one-minus-cosine" | "gusty" | "turbulent",
                 plus that profile's fields (mpadrc.sim.signals); plants with a wind input only
    [noise]      std_rad (a number or an n-vector, in the axes' units), seed
    [controllers.NAME]  type = "mp-adrc" (p, omega0, beta0, form, label)
                        | "ladrc" (omega0, omega_c or K1/K2, B_hat = "nominal" (B(q0) of the
                          plant with the set ``nominal_params``, default the scenario's) or a
                          matrix, label)
                        | "pd" (Kp, Kv, tau_d, feedforward, feedforward_params (the set of
                          the model its computed torque uses, Eq. (76); default the scenario's),
                          label)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from mpadrc.config import bundled_file, file_errors, read_toml
from mpadrc.config.plant_spec import PlantSpec, parse_plant
from mpadrc.controllers import Actuator, LinearController, augmented_pd, ladrc, mp_adrc
from mpadrc.controllers.actuator import ANTI_WINDUP_RULES
from mpadrc.errors import InputError
from mpadrc.params import AeroParams, resolve_set_name
from mpadrc.sim import references as refs
from mpadrc.sim import signals as sig

__all__ = ["Scenario", "load_scenario", "scenario_path", "CONTROLLER_TYPES"]

CONTROLLER_TYPES = ("mp-adrc", "ladrc", "pd")

_SCENARIO_KEYS = {
    "name": str, "description": str, "params": str, "variant": str, "duration": "pos",
    "Ts": "pos", "substeps": int, "method": str, "transient_s": "nonneg",
    "noise_cutoff_hz": "pos", "q0": "vec", "qd0": "vec", "assumptions": "strlist",
}
_AERO_KEYS = {"air_density_kg_m3": "pos", "normal_force_coefficient": "pos", "span_points": int,
              "enabled": bool}
_ACTUATOR_KEYS = {"tau_max": "vecpos", "anti_windup": str}
_NOISE_KEYS = {"std_rad": "vecb", "seed": int}
_WIND_CLASSES = {
    "none": sig.NoWind,
    "constant": sig.ConstantWind,
    "one-minus-cosine": sig.OneMinusCosineGust,
    "gusty": sig.GustyWind,
    "turbulent": sig.TurbulentWind,
}
_CONTROLLER_KEYS = {
    "mp-adrc": {"type", "label", "p", "omega0", "beta0", "form"},
    "ladrc": {"type", "label", "omega0", "omega_c", "K1", "K2", "B_hat", "nominal_params"},
    "pd": {"type", "label", "Kp", "Kv", "tau_d", "feedforward", "feedforward_params"},
}
_POSITIVE_GAINS = {"p", "omega0", "omega_c", "tau_d"}


def scenario_path(name_or_path: str | Path) -> Path:
    """Resolve a bundled scenario name (``sim1``, ``sim2``, ``two-link-arm-sim``: package data, see
    :func:`mpadrc.config.bundled_file`) or a path to a TOML file."""
    text = str(name_or_path)
    bundled = bundled_file(text)
    if bundled is not None:
        return bundled
    path = Path(text)
    if not path.is_file():
        raise InputError(f"scenario file not found: {text}")
    return path


def _where(section: str, key: str) -> str:
    return f"[{section}] {key}"


def _check(section: str, key: str, value: Any, kind: Any) -> Any:
    w = _where(section, key)
    if kind is str:
        if not isinstance(value, str):
            raise InputError(f"{w}: must be a string, got {value!r}")
        return value
    if kind is bool:
        if not isinstance(value, bool):
            raise InputError(f"{w}: must be true or false, got {value!r}")
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(f"{w}: must be an integer, got {value!r}")
        return value
    if kind in ("pos", "nonneg"):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"{w}: must be a number, got {value!r}")
        x = float(value)
        if not math.isfinite(x) or (x <= 0 if kind == "pos" else x < 0):
            rule = "> 0" if kind == "pos" else ">= 0"
            raise InputError(f"{w}: must be finite and {rule}, got {value!r}")
        return x
    if kind in ("vec", "vecb", "vecpos"):
        # n-vectors (n: the plant's, checked once the plant is known); vecb/vecpos: a number broadcasts
        scalar = isinstance(value, (int, float)) and not isinstance(value, bool)
        if kind != "vec" and scalar:
            value = [value]
        if not isinstance(value, list) or not value:
            raise InputError(f"{w}: must be a {'number or a ' if kind != 'vec' else ''}list of numbers, got {value!r}")
        out = []
        for v in value:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"{w}: entries must be finite numbers, got {value!r}")
            if kind == "vecb" and v < 0:
                raise InputError(f"{w}: entries must be >= 0, got {value!r}")
            if kind == "vecpos" and v <= 0:
                raise InputError(f"{w}: entries must be > 0, got {value!r}")
            out.append(float(v))
        return out[0] if kind != "vec" and scalar else tuple(out)
    if kind == "strlist":
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise InputError(f"{w}: must be a list of strings")
        return tuple(value)
    raise AssertionError(kind)  # pragma: no cover


def _nvec(section: str, key: str, value: float | tuple[float, ...], n: int) -> tuple[float, ...]:
    """A validated number (broadcast) or vector as an n-vector: its length must be the plant's n."""
    if isinstance(value, float):
        return (value,) * n
    if len(value) != n:
        raise InputError(f"{_where(section, key)}: must have {n} entries (one per axis of the plant), "
                         f"got {len(value)}")
    return tuple(value)


def _section(data: Mapping[str, Any], name: str, spec: Mapping[str, Any]) -> dict[str, Any]:
    raw = data.get(name, {})
    if not isinstance(raw, Mapping):
        raise InputError(f"[{name}] must be a table")
    out = {}
    for key, value in raw.items():
        if key not in spec:
            raise InputError(f"{_where(name, key)}: unknown key; valid: {', '.join(sorted(spec))}")
        out[key] = _check(name, key, value, spec[key])
    return out


def _construct(section: str, cls: type, kwargs: Mapping[str, Any]) -> Any:
    valid = {f.name for f in fields(cls) if f.init}
    for key in kwargs:
        if key not in valid:
            raise InputError(f"{_where(section, key)}: unknown key; valid: {', '.join(sorted(valid | {'kind'}))}")
    conv = {k: (list(v) if isinstance(v, list) else v) for k, v in kwargs.items()}
    try:
        return cls(**conv)
    except (TypeError, ValueError) as exc:
        raise InputError(f"[{section}] {exc}") from None


def _reference(data: Mapping[str, Any], n: int = 3) -> Any:
    """The reference; without a ``[reference]`` table the wing's default flapping (n = 3) or a constant 0."""
    default = "default-flapping" if n == 3 else "constant"
    raw = dict(data.get("reference", {"kind": default}))
    kind = raw.pop("kind", default)
    if kind == "constant" and not raw:
        raw["value_rad"] = [0.0] * n
    for key, value in raw.items():
        if isinstance(value, list) and len(value) != n:
            raise InputError(f"[reference] {key}: must have {n} entries (one per axis of the plant), got "
                             f"{len(value)}")
    if kind == "default-flapping":
        if n != 3:
            raise InputError(f"[reference] kind: default-flapping is the wing's 3-axis profile; this plant has "
                             f"n = {n}: use sinusoid or constant")
        for key in raw:
            if key != "frequency_hz":
                raise InputError(f"[reference] {key}: unknown key for default-flapping; valid: frequency_hz")
        try:
            return refs.default_flapping(**raw)
        except ValueError as exc:
            raise InputError(f"[reference] {exc}") from None
    classes = {"sinusoid": refs.SinusoidReference, "constant": refs.ConstantReference}
    if kind not in classes:
        raise InputError(f"[reference] kind: unknown {kind!r}; valid: default-flapping, sinusoid, constant")
    return _construct("reference", classes[kind], raw)


def _wind(data: Mapping[str, Any]) -> Any:
    raw = dict(data.get("wind", {"kind": "none"}))
    kind = raw.pop("kind", "none")
    if kind not in _WIND_CLASSES:
        raise InputError(f"[wind] kind: unknown {kind!r}; valid: {', '.join(_WIND_CLASSES)}")
    return _construct("wind", _WIND_CLASSES[kind], raw)


def _gain(section: str, key: str, value: Any) -> Any:
    w = _where(section, key)
    if key in _POSITIVE_GAINS:
        return _check(section, key, value, "pos")
    if key in ("label", "type", "form", "nominal_params", "feedforward_params"):
        return _check(section, key, value, str)
    if key == "feedforward":
        return _check(section, key, value, bool)
    if key == "B_hat" and value == "nominal":
        return value
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{w}: must be a number, a list or a matrix of numbers") from None
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{w}: must be finite")
    return value


def _controllers(data: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    raw = data.get("controllers", {})
    if not isinstance(raw, Mapping):
        raise InputError("[controllers] must be a table of [controllers.NAME] tables")
    out: dict[str, dict[str, Any]] = {}
    for name, entry in raw.items():
        section = f"controllers.{name}"
        if not isinstance(entry, Mapping):
            raise InputError(f"[{section}] must be a table")
        ctype = entry.get("type", name if name in CONTROLLER_TYPES else None)
        if ctype not in CONTROLLER_TYPES:
            raise InputError(f"[{section}] type: must be one of {', '.join(CONTROLLER_TYPES)}, got {ctype!r}")
        allowed = _CONTROLLER_KEYS[ctype]
        cfg: dict[str, Any] = {"type": ctype}
        for key, value in entry.items():
            if key not in allowed:
                raise InputError(f"[{section}] {key}: unknown key; valid: {', '.join(sorted(allowed))}")
            cfg[key] = _gain(section, key, value)
        out[name] = cfg
    return out


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario (see the module docstring for the file format).

    Attributes
    ----------
    plant_spec : mpadrc.config.plant_spec.PlantSpec
        The plant as named in the file (``[plant]``, or the wing of ``[scenario] params/variant``).
    n : int
        The plant's number of axes; ``q0``, ``qd0``, the reference, the noise and the actuator limits are
        n-vectors.
    params_name : str or None
        The plant's parameter set (resolved full name; None for a plant without sets).
    variant : str or None
        The wing's model variant (None for other plants).
    aero : AeroParams or None
        The ``[aero]`` table (None when the file has none: the plant's own default).
    built_plant : Plant
        The plant, built once when the file was validated (:meth:`plant`).
    """

    name: str
    description: str
    params_name: str | None
    variant: str | None
    aero: AeroParams | None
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
    assumptions: tuple[str, ...] = ()
    source: str = ""
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False)
    plant_spec: PlantSpec | None = None
    n: int = 3
    built_plant: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        own = getattr(self.built_plant, "params_name", None)
        if own is not None and self.params_name != own:  # e.g. dataclasses.replace(scen, params_name=...)
            raise InputError(f"params_name {self.params_name!r} is not the plant's set {own!r}: load the scenario "
                             "with load_scenario(..., params=...) to change the plant's parameter set")

    @classmethod
    @file_errors
    def from_dict(cls, data: Mapping[str, Any], source: str = "") -> Scenario:
        """Validate a parsed TOML document (raises ConfigError naming the key)."""
        allowed = {"plant", "scenario", "aero", "actuator", "reference", "wind", "noise", "controllers"}
        for key in data:
            if key not in allowed:
                raise InputError(f"[{key}]: unknown section; valid: {', '.join(sorted(allowed))}")
        sc = _section(data, "scenario", _SCENARIO_KEYS)
        aero_kw = _section(data, "aero", _AERO_KEYS)
        act = _section(data, "actuator", _ACTUATOR_KEYS)
        noise_kw = _section(data, "noise", _NOISE_KEYS)
        spec = _plant_spec(data, sc, source)
        aero = None
        if "aero" in data:
            try:
                aero = AeroParams(**aero_kw)
            except ValueError as exc:
                raise InputError(f"[aero] {exc}") from None
        try:
            plant = _build(spec, aero)
        except InputError as exc:
            if _legacy_wing(data):  # the wing named by [scenario] params/variant: the message names those keys
                raise InputError(str(exc).replace("[plant]", "[scenario]", 1)) from None
            raise
        n = int(plant.n)
        params_name = getattr(plant, "params_name", None) or _resolved_set(spec)
        variant = spec.options.get("variant") if spec.kind == "builtin" else None
        if variant is None and hasattr(plant, "variant"):
            variant = plant.variant
        method = sc.get("method", "zoh")
        if method not in ("zoh", "euler"):
            raise InputError(f"[scenario] method: must be 'zoh' or 'euler', got {method!r}")
        substeps = sc.get("substeps", 1)
        if substeps < 1:
            raise InputError(f"[scenario] substeps: must be >= 1, got {substeps}")
        anti_windup = act.get("anti_windup", "back-calculation")
        if anti_windup not in ANTI_WINDUP_RULES:
            raise InputError(f"[actuator] anti_windup: must be one of {ANTI_WINDUP_RULES}, got {anti_windup!r}")
        if "tau_max" not in act and not _legacy_wing(data):
            raise InputError("[actuator] tau_max: required (the torque limit, a number or an n-vector; "
                             "there is no default)")
        tau_max = act.get("tau_max", 30.0)  # wing files without [plant]: +/- 30 N m (paper Sec. 7), as before
        if not isinstance(tau_max, float):
            tau_max = _nvec("actuator", "tau_max", tau_max, n)
        noise = None
        if noise_kw and "std_rad" in noise_kw:
            std = _nvec("noise", "std_rad", noise_kw["std_rad"], n)
            if max(std) > 0.0:
                noise = sig.WhiteNoise(std, seed=noise_kw.get("seed", 0))
        duration = sc.get("duration", 0.5)
        Ts = sc.get("Ts", 1e-6)
        if Ts >= duration:
            raise InputError(f"[scenario] Ts: must be shorter than duration ({Ts} >= {duration})")
        transient = sc.get("transient_s")
        if transient is not None and transient >= duration:
            raise InputError(f"[scenario] transient_s: must be < duration ({transient} >= {duration})")
        wind = _wind(data)
        if "wind" in data and not isinstance(wind, sig.NoWind) and _n_wind(plant) == 0:
            raise InputError(f"[wind] kind: the plant {spec.label!r} has no wind input (no aerodynamics); "
                             "use kind = \"none\" or leave [wind] out")
        ctrls = _controllers(data)
        for name, cfg in ctrls.items():
            if "feedforward_params" in cfg and spec.kind == "linear":
                raise InputError(f"[controllers.{name}] feedforward_params: a linear plant given by matrices has "
                                 "no parameter sets")
        scen = cls(
            name=sc.get("name", Path(source).stem if source else "scenario"),
            description=sc.get("description", ""),
            params_name=params_name,
            variant=variant,
            aero=aero,
            duration=duration,
            Ts=Ts,
            substeps=substeps,
            method=method,
            transient_s=transient,
            noise_cutoff_hz=sc.get("noise_cutoff_hz", 100.0),
            q0=_nvec("scenario", "q0", sc["q0"], n) if "q0" in sc else (0.0,) * n,
            qd0=_nvec("scenario", "qd0", sc["qd0"], n) if "qd0" in sc else (0.0,) * n,
            reference=_reference(data, n),
            wind=wind,
            noise=noise,
            actuator=_actuator(tau_max),
            anti_windup=anti_windup,
            controllers=MappingProxyType(ctrls),
            assumptions=sc.get("assumptions", ()),
            source=source,
            raw=MappingProxyType(dict(data)),
            plant_spec=spec,
            n=n,
            built_plant=plant,
        )
        for name in ctrls:  # build every controller (and the PD's model) once: bad gains fail here
            scen.controller(name)
            scen.feedforward_plant(name)
        return scen

    # ------------------------------------------------------------ building
    def plant(self, params: str | None = None) -> Any:
        """The scenario's plant, or the same plant with the parameter set ``params``."""
        if params is None or params == self.params_name or (
                self.plant_spec.params is not None and params == self.plant_spec.params):
            return self.built_plant
        try:
            return _build(self.plant_spec.with_params(params), self.aero)
        except InputError as exc:
            raise InputError(str(exc).replace("[plant] params", "params")) from None

    def wing(self):
        """The plant (the name of the paper's scenarios, kept for existing callers)."""
        return self.plant()

    @property
    def axis_names(self) -> tuple[str, ...]:
        """The plant's axis names."""
        names = getattr(self.built_plant, "axis_names", None)
        return tuple(names) if names else tuple(f"q{i + 1}" for i in range(self.n))

    def feedforward_params(self, name_or_type: str) -> str | None:
        """The parameter set of the model the PD's computed torque uses (Eq. (76)); None for other controllers
        and for a PD without feed-forward."""
        cfg = self.controller_config(name_or_type)
        if cfg["type"] != "pd" or not cfg.get("feedforward", True):
            return None
        return cfg.get("feedforward_params", self.params_name)

    def feedforward_plant(self, name_or_type: str) -> Any:
        """The plant whose computed torque the PD entry uses (issue: the nominal model, not the run's plant);
        None for other controllers."""
        cfg = self.controller_config(name_or_type)
        if cfg["type"] != "pd" or not cfg.get("feedforward", True):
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
        valid = ", ".join(list(self.controllers) + list(CONTROLLER_TYPES))
        raise InputError(f"scenario {self.name!r} has no controller {name_or_type!r}; valid: {valid}")

    def controller_config(self, name_or_type: str, **overrides: Any) -> dict[str, Any]:
        """The gains of an entry (or of a bare controller type) with ``overrides`` applied."""
        try:
            cfg = dict(self.controllers[self.entry(name_or_type)])
        except ValueError:
            if name_or_type not in CONTROLLER_TYPES:
                raise
            cfg = {"type": name_or_type}
        allowed = _CONTROLLER_KEYS[cfg["type"]]
        for key, value in overrides.items():
            if value is None:
                continue
            if key not in allowed:
                raise InputError(f"{key} does not apply to a {cfg['type']} controller")
            cfg[key] = value
        return cfg

    def controller(self, name_or_type: str, **overrides: Any) -> LinearController:
        """Build a controller from its entry (``overrides`` replace gains)."""
        cfg = self.controller_config(name_or_type, **overrides)
        t = cfg["type"]
        try:
            if t == "mp-adrc":
                return mp_adrc(cfg["p"], cfg["omega0"], cfg["beta0"], n=self.n, form=cfg.get("form", "canonical"),
                               anti_windup=self.anti_windup)
            if t == "pd":
                return augmented_pd(cfg["Kp"], cfg["Kv"], cfg["tau_d"], n=self.n,
                                    feedforward=cfg.get("feedforward", True))
            B_hat = cfg.get("B_hat", "nominal")
            if isinstance(B_hat, str):
                nominal = self.plant(cfg.get("nominal_params"))
                B_hat = nominal.linearize(np.array(self.q0), np.array(self.qd0)).B
            return ladrc(B_hat, cfg["omega0"], omega_c=cfg.get("omega_c"), K1=cfg.get("K1"),
                         K2=cfg.get("K2"), anti_windup=self.anti_windup)
        except KeyError as exc:
            raise InputError(f"controller {name_or_type!r} ({t}) is missing {exc.args[0]!r}") from None

    def label(self, name_or_type: str) -> str:
        cfg = self.controller_config(name_or_type)
        return str(cfg.get("label", name_or_type))

    def run(self, name_or_type: str, *, plant=None, wing=None, Ts: float | None = None,
            duration: float | None = None, noise: sig.WhiteNoise | None | str = "scenario", progress=None,
            **overrides: Any):
        """Run the scenario with one controller; returns a SimulationResult.

        Parameters
        ----------
        name_or_type : str
            A ``[controllers.NAME]`` entry or a controller type.
        plant : Plant, optional
            The plant to run (default the scenario's; a campaign passes a sampled one).  ``wing`` is the same
            argument under its former name.  The PD's computed torque keeps the entry's model
            (:meth:`feedforward_plant`: the nominal one), whatever plant runs.
        Ts, duration : float, optional
            Override the scenario's.
        noise : WhiteNoise or None, optional
            Override the scenario's measurement noise.
        progress : callable, optional
            Passed to :func:`mpadrc.sim.engine.simulate`.
        **overrides
            Gains replacing the entry's.
        """
        from mpadrc.sim.engine import simulate

        ctrl = self.controller(name_or_type, **overrides)
        cfg = self.controller_config(name_or_type, **overrides)
        run_plant = plant if plant is not None else (wing if wing is not None else self.plant())
        duration = self.duration if duration is None else duration
        transient = self.transient_s
        if transient is not None and transient >= duration:
            transient = duration / 5.0  # a shortened run keeps a proportional window
        extra = {}
        meta = {"scenario": self.name, "controller_entry": name_or_type, "plant": self.plant_spec.label,
                "params": self.params_name, "gains": {k: _plain(v) for k, v in cfg.items()}}
        ff = self.feedforward_plant(name_or_type)
        if ff is not None:
            extra["feedforward_plant"] = ff
            meta["feedforward_params"] = self.feedforward_params(name_or_type)
        return simulate(
            run_plant, ctrl, self.reference, wind=self.wind,
            noise=self.noise if noise == "scenario" else noise,
            Ts=self.Ts if Ts is None else Ts, duration=duration,
            substeps=self.substeps, actuator=self.actuator, method=self.method, q0=self.q0, qd0=self.qd0,
            transient_s=transient, noise_cutoff_hz=self.noise_cutoff_hz, progress=progress,
            meta=meta, **extra,
        )


def _legacy_wing(data: Mapping[str, Any]) -> bool:
    """A file without ``[plant]``: the wing of the paper's scenarios, with today's defaults."""
    return "plant" not in data


def _resolved_set(spec: PlantSpec) -> str | None:
    if spec.params is None:
        return None
    if spec.kind == "builtin" and spec.name == "wing":  # the registry's full name for an alias (sim1)
        return resolve_set_name(spec.params)
    return spec.params


def _build(spec: PlantSpec, aero: AeroParams | None) -> Any:
    if aero is None:
        return spec.build()
    try:
        return spec.build(aero=aero)
    except InputError as exc:
        if "options" in str(exc) and "aero" in str(exc):
            raise InputError(f"[aero]: the plant {spec.label!r} has no aerodynamics; leave [aero] out") from None
        raise


def _n_wind(plant: Any) -> int:
    return int(getattr(plant.kernel(), "n_wind", 0))


def _actuator(tau_max: float | tuple[float, ...]) -> Actuator:
    try:
        return Actuator(tau_max)
    except (TypeError, ValueError) as exc:
        raise InputError(f"[actuator] tau_max: {exc}") from None


def _plant_spec(data: Mapping[str, Any], sc: Mapping[str, Any], source: str) -> PlantSpec:
    """The ``[plant]`` table, or the wing of the legacy ``[scenario] params/variant`` keys."""
    base = str(Path(source).resolve().parent) if source else None
    if "plant" in data:
        for key in ("params", "variant"):
            if key in sc:
                raise InputError(f"[scenario] {key}: give the plant's {key} in [plant] (not both)")
        return parse_plant(data["plant"], base_dir=base)
    table: dict[str, Any] = {"name": "wing", "params": sc.get("params", "gouvea2023-sim1"),
                             "variant": sc.get("variant", "derived")}
    try:
        return parse_plant(table, base_dir=base)
    except InputError as exc:
        raise InputError(str(exc).replace("[plant]", "[scenario]")) from None


def _plain(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


def with_plant(data: Mapping[str, Any], plant: str | Mapping[str, Any] | None = None,
               params: str | None = None) -> dict[str, Any]:
    """A scenario document with its plant replaced (``--plant SPEC``) and/or its parameter set (``--params SET``).

    ``plant`` is a ``[plant]`` table or a ``--plant`` string (``NAME``, ``FILE.py:FUNCTION`` relative to the
    current folder, ``MODULE:FUNCTION``); the document's ``[scenario] params/variant`` give way to it.  The result
    is validated by :meth:`Scenario.from_dict` like any file (an n-vector of the old plant that does not fit the
    new one is an error naming its key).
    """
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in data.items()}
    sc = dict(out.get("scenario", {}))
    table = dict(out["plant"]) if "plant" in out else {"name": "wing", "params": sc.get("params", "gouvea2023-sim1"),
                                                         "variant": sc.get("variant", "derived")}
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
        if table.get("name") != "wing":
            out.pop("aero", None)  # [aero] belongs to the wing
    if params is not None:
        if table.get("kind") == "linear":
            raise InputError("params: a linear plant given by matrices has no parameter sets")
        table["params"] = params
    sc.pop("params", None)
    sc.pop("variant", None)
    out["scenario"] = sc
    out["plant"] = table
    return out


def load_scenario(name_or_path: str | Path, *, plant: str | Mapping[str, Any] | None = None,
                  params: str | None = None) -> Scenario:
    """Load and validate a scenario file (a bundled name such as ``sim1``, or a path).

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
