"""``mpadrc simulate``: run a scenario, or any plant with one controller, through the nonlinear engine.

Two ways to name the run:

* a scenario (``--scenario NAME|FILE.toml``, NAME a bundled scenario), optionally with its plant replaced
  (``--plant NAME|FILE.py:FACTORY [--params SET]``) and its gains overridden;
* a plant alone (``--plant ... [--params SET]`` without ``--scenario``): then the run is given in full on the
  command line, with no defaults: ``--controller mp-adrc|ladrc|pd`` with its gains
  (MP-ADRC ``--p --omega0 --beta0``; ADRC ``--omega0 --omega-c [--B-hat]``; PD ``--Kp --Kv --tau-d``),
  ``--Ts``, ``--duration`` and ``--tau-max`` (the actuator limit, a number or one per axis),
  plus optional ``--r`` (a constant reference, default the start ``--q0``), ``--q0``, ``--noise-std``,
  ``--seed`` and ``--feedforward-params`` (the PD's model: another parameter set of the same plant).

Matrices and vectors (``--beta0``, ``--B-hat``, ``--Kp``, ``--Kv``, ``--r``, ``--q0``, ``--tau-max``) take a
number, a JSON list or matrix, or ``@FILE.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, overload

import numpy as np

from mpadrc.cli._format import num
from mpadrc.cli._parse import parse_json_matrix, parse_positive, parse_vector
from mpadrc.errors import InputError
from mpadrc.plants.units import units_text

__all__ = ["add_parser", "run", "check_output_path"]


def check_output_path(text: str, suffixes: tuple[str, ...], name: str) -> Path:
    """Validate an output file path before any computation (suffix, folder exists and is writable)."""
    path = Path(text)
    if path.suffix.lower() not in suffixes:
        raise InputError(f"{name} must end in {' or '.join(suffixes)}, got {text!r}")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"{name}: folder does not exist: {folder}")
    from mpadrc.config import probe_writable

    probe_writable(folder, name)  # a file created and removed there: os.access trusts permission bits only
    return path


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "simulate",
        help="run a scenario (Simulation 1/2 or a TOML file) or a plant with one controller",
        description="Nonlinear sampled-data simulation of any plant with MP-ADRC, standard ADRC or the "
        "augmented PD. With a scenario, its gains are used as given unless overridden; with --plant alone, "
        "give the controller, its gains, --Ts, --duration and --tau-max.",
    )
    p.add_argument("--scenario", help="a bundled scenario name or a scenario TOML file (or give --plant)")
    p.add_argument(
        "--plant",
        help="a plant NAME (mpadrc.plants.available()) or FILE.py:FACTORY / "
        "MODULE:FACTORY (replaces the scenario's plant; alone: a run given on the command line)",
    )
    p.add_argument("--params", help="the plant's parameter set")
    p.add_argument("--variant", help="the plant's model variant, for a plant that offers several")
    p.add_argument(
        "--controller",
        default="mp-adrc",
        help="mp-adrc, ladrc, pd, or the name of a [controllers.NAME] entry (default mp-adrc)",
    )
    p.add_argument("--beta0", help="MP-ADRC output gain: a number, a JSON list (diagonal) or a JSON matrix")
    p.add_argument("--p", help="MP-ADRC filter pole p (rad/s, > 0)")
    p.add_argument("--omega0", help="observer bandwidth omega0 (rad/s, > 0)")
    p.add_argument("--tau-d", dest="tau_d", help="PD derivative filter time constant (s, > 0)")
    p.add_argument("--Kp", help="PD proportional gain: a number, a JSON list (diagonal) or matrix, or @FILE.json")
    p.add_argument("--Kv", help="PD derivative gain: a number, a JSON list (diagonal) or matrix, or @FILE.json")
    p.add_argument("--omega-c", dest="omega_c", help="standard ADRC controller bandwidth (rad/s, > 0)")
    p.add_argument(
        "--B-hat",
        dest="B_hat",
        help="standard ADRC nominal input matrix (JSON or @FILE.json; default with --plant: the plant's B at q0)",
    )
    p.add_argument(
        "--tau-max",
        dest="tau_max",
        help="actuator limit (> 0): a number or one per axis (JSON list or @FILE.json); required with --plant alone",
    )
    p.add_argument("--r", help="constant reference, one value per axis (with --plant alone; default q0)")
    p.add_argument("--q0", help="initial coordinates, one per axis (with --plant alone; default 0)")
    p.add_argument(
        "--feedforward-params",
        dest="feedforward_params",
        help="the PD's computed-torque model: a parameter set of the same plant (with --plant alone; "
        "default the plant's own set)",
    )
    p.add_argument("--Ts", help="controller sample period (s, > 0)")
    p.add_argument("--duration", help="simulated time (s, > 0)")
    p.add_argument("--substeps", help="RK4 steps per period (int >= 1)")
    p.add_argument(
        "--noise-std", dest="noise_std", help="measurement noise std per sample (plant units, >= 0; 0 = off)"
    )
    p.add_argument("--seed", help="noise seed (int >= 0)")
    p.add_argument("--out", help="save the run to FILE.npz or FILE.csv")
    p.add_argument("--plot", help="save a figure of the run to FILE.png/.svg/.pdf")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "--no-progress",
        dest="progress",
        action="store_false",
        help="no progress bar (periods done / total; drawn on stderr only when it is a terminal)",
    )
    return p


@overload
def _int(text: str, name: str, low: int) -> int: ...
@overload
def _int(text: None, name: str, low: int) -> None: ...
def _int(text: str | None, name: str, low: int) -> int | None:
    if text is None:
        return None
    try:
        value = int(text)
    except ValueError:
        raise InputError(f"{name} must be an integer, got {text!r}") from None
    if value < low:
        raise InputError(f"{name} must be >= {low}, got {value}")
    return value


def _noise(args, base):
    """The measurement noise after --noise-std / --seed (``base``: the scenario's, or None)."""
    from mpadrc.sim.signals import WhiteNoise

    std = parse_positive(args.noise_std, "--noise-std") if args.noise_std not in (None, "0", "0.0") else None
    seed = _int(args.seed, "--seed", 0)
    if args.noise_std is None and seed is None:
        return base
    base_std = base.std if base is not None else (0.0,)
    if args.noise_std is not None:
        base_std = (std or 0.0,)
    base_seed = base.seed if base is not None else 0
    return WhiteNoise(base_std, seed=base_seed if seed is None else seed) if max(base_std) > 0 else None


def _tau_max(text: str):
    """``--tau-max``: a finite number > 0, or one per axis (JSON list or @FILE.json)."""
    from mpadrc.controllers import Actuator

    value = parse_json_matrix(text, "--tau-max")
    if value.ndim > 1:
        raise InputError("--tau-max must be a number or a list (one limit per axis)")
    return Actuator(value.tolist() if value.ndim else float(value))


def _plant_run(args: argparse.Namespace, progress=None):
    """``--plant`` without ``--scenario``: everything from the command line, nothing from the paper."""
    from mpadrc.config.plant_spec import plant_from_spec
    from mpadrc.controllers import BuildSetting, controller_type, controller_types
    from mpadrc.sim.engine import simulate
    from mpadrc.sim.references import ConstantReference

    options = {"variant": args.variant} if args.variant else {}
    plant = plant_from_spec(args.plant, args.params, **options)
    n = plant.n
    missing = [
        flag
        for flag, value in (("--Ts", args.Ts), ("--duration", args.duration), ("--tau-max", args.tau_max))
        if value is None
    ]
    kind = args.controller
    if kind not in controller_types():
        *first, last = controller_types()
        raise InputError(f"--controller: with --plant alone, give {', '.join(first)} or {last}, got {kind!r}")
    entry = controller_type(kind)
    need = [(entry.flag(k), getattr(args, k, None)) for k in entry.needs.get("simulate", ())]
    missing += [flag for flag, value in need if value is None]
    if missing:
        raise InputError(
            f"--plant without --scenario needs {', '.join(missing)} (no defaults are taken from the paper)"
        )
    if args.substeps is not None:
        substeps = _int(args.substeps, "--substeps", 1)
    else:
        substeps = 1
    q0 = parse_vector(args.q0, "--q0", n) if args.q0 is not None else np.zeros(n)
    r = parse_vector(args.r, "--r", n) if args.r is not None else q0
    gains = {}
    for key in entry.flags:  # each gain given on the command line, parsed by its kind (the registry)
        text = getattr(args, key, None)
        if text is not None:
            f = entry.gains[key]
            gains[key] = (
                parse_positive(text, entry.flag(key))
                if f.kind == "number"
                else parse_json_matrix(text, entry.flag(key))
            )
    ctrl = entry.build(gains, BuildSetting(n=n, nominal_B=lambda params: plant.linearize(q0).B))
    ff = None
    if args.feedforward_params is not None:
        if "feedforward_params" not in entry.gains:
            raise InputError("--feedforward-params applies to the PD (its computed-torque model) only")
        ff = plant_from_spec(args.plant, args.feedforward_params, where="--feedforward-params", **options)
    actuator = _tau_max(args.tau_max)
    res = simulate(
        plant,
        ctrl,
        ConstantReference(tuple(r)),
        Ts=parse_positive(args.Ts, "--Ts"),
        duration=parse_positive(args.duration, "--duration"),
        actuator=actuator,
        noise=_noise(args, None),
        feedforward_plant=ff,
        substeps=substeps,
        q0=q0,
        progress=progress,
        meta={"scenario": None},
    )
    return res, kind, plant, _loop_setup(actuator, None, n)


def _per_axis(value) -> Any:
    """A number, or a tuple as a list (JSON)."""
    return list(value) if isinstance(value, tuple) else value


def _loop_setup(actuator, sensor, n: int, anti_windup: str | None = None) -> dict[str, Any]:
    """The actuator and sensor elements the run used, every one named (None: off), as the JSON echoes them:
    ``actuator`` {tau_max, anti_windup, delay, bandwidth, rate_limit, bits, resolution} and ``sensor``
    {resolution} (:class:`~mpadrc.controllers.Actuator`, :class:`~mpadrc.controllers.Sensor`)."""
    act: dict[str, Any] = {"tau_max": None if actuator is None else _per_axis(actuator.tau_max)}
    act["anti_windup"] = anti_windup
    for key in ("delay", "bandwidth", "rate_limit", "bits", "resolution"):
        act[key] = None if actuator is None else _per_axis(getattr(actuator, key))
    res = None if sensor is None or not sensor.active else _per_axis(sensor.resolution)
    return {"actuator": act, "sensor": {"resolution": res}}


def run(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from mpadrc._progress import SimulationBar
    from mpadrc.sim.scenario import load_scenario

    out = check_output_path(args.out, (".npz", ".csv"), "--out") if args.out else None
    plot = check_output_path(args.plot, (".png", ".svg", ".pdf"), "--plot") if args.plot else None
    with SimulationBar(getattr(args, "progress", True)) as bar:  # an error ends its line before the message
        if args.plant is not None and args.scenario is None:
            res, label, run_plant, setup = _plant_run(args, progress=bar)
        else:
            for flag, value in (
                ("--Kp", args.Kp),
                ("--Kv", args.Kv),
                ("--omega-c", args.omega_c),
                ("--r", args.r),
                ("--B-hat", args.B_hat),
                ("--q0", args.q0),
                ("--feedforward-params", args.feedforward_params),
            ):
                if value is not None:
                    raise InputError(
                        f"{flag} applies to a run of --plant without --scenario (a scenario file gives it)"
                    )
            plant = args.plant
            if args.scenario is None:
                raise InputError("--scenario: give a scenario (a bundled name or a TOML file), or --plant")
            scenario = args.scenario
            if args.variant and plant is None:
                base = load_scenario(scenario, params=args.params)
                spec = base.plant_spec
                assert spec is not None, "a loaded scenario carries its PlantSpec"
                plant = {**spec.as_dict(), "variant": args.variant}
            scen = load_scenario(scenario, plant=plant, params=args.params)
            changes: dict[str, Any] = {}
            if args.substeps is not None:
                changes["substeps"] = _int(args.substeps, "--substeps", 1)
            if args.noise_std is not None or args.seed is not None:
                changes["noise"] = _noise(args, scen.noise)
            if args.tau_max is not None:  # the limit only: the scenario's delay, drive and converter stay
                changes["actuator"] = replace(scen.actuator, tau_max=_tau_max(args.tau_max).tau_max)
            if changes:
                scen = replace(scen, **changes)
            overrides: dict[str, Any] = {}
            if args.beta0 is not None:
                overrides["beta0"] = parse_json_matrix(args.beta0, "--beta0")
            if args.p is not None:
                overrides["p"] = parse_positive(args.p, "--p")
            if args.omega0 is not None:
                overrides["omega0"] = parse_positive(args.omega0, "--omega0")
            if args.tau_d is not None:
                overrides["tau_d"] = parse_positive(args.tau_d, "--tau-d")
            Ts = parse_positive(args.Ts, "--Ts") if args.Ts is not None else None
            duration = parse_positive(args.duration, "--duration") if args.duration is not None else None
            scen.controller(args.controller, **overrides)  # validate gains before running
            res = scen.run(args.controller, Ts=Ts, duration=duration, progress=bar, **overrides)
            run_plant = scen.plant()
            setup = _loop_setup(scen.actuator, scen.sensor, scen.n, scen.anti_windup)
            label = (
                scen.label(args.controller)
                if args.controller in scen.controllers
                or any(c["type"] == args.controller for c in scen.controllers.values())
                else args.controller
            )
        bar.finish("diverged" if res.diverged else "done")
    if out is not None:
        res.save(out)
    if plot is not None:
        from mpadrc.plotting.sim import save_result_figure

        save_result_figure(res, plot)
    summary = res.summary()
    summary["controller_entry"] = args.controller
    summary["label"] = label
    summary["plant"] = res.meta.get("plant")
    summary["plant_params"] = res.meta.get("plant_params")
    summary["feedforward_params"] = res.meta.get("feedforward_params")
    summary.update(setup)
    if args.json:
        print(json.dumps(summary))
    else:
        _print_table(summary, out, plot, units=getattr(run_plant, "axis_units", None))
    return 0


#: the unit of each metric in the text output, per axis unit (rad: a revolute axis, m: a prismatic one)
_UNITS = {
    "rms_error": {"rad": "rad", "m": "m"},
    "max_abs_error": {"rad": "rad", "m": "m"},
    "max_abs_torque": {"rad": "N m", "m": "N"},
    "control_noise": {"rad": "N m", "m": "N"},
    "total_variation_per_s": {"rad": "N m/s", "m": "N/s"},
}
_SCALAR_UNITS = {"saturation_fraction": "", "divergence_time": "s", "steps": "", "wall_s": "s"}


def _metric_text(key: str, value, units: tuple[str, ...] | None) -> str:
    """One metric of the text table: 4 significant digits and its unit (per axis where the axes differ).

    Parameters
    ----------
    key : str
        The summary key (``rms_error``, ``max_abs_torque``, ...).
    value : float, int, bool, None or list
        Its value (a list: one per axis).
    units : tuple of str or None
        The plant's axis units (``"rad"`` or ``"m"``; None: all ``"rad"``).
    """
    if isinstance(value, list):
        axis = list(units) if units is not None and len(units) == len(value) else ["rad"] * len(value)
        per = [_UNITS.get(key, {}).get(u, "") for u in axis]
        if len(set(per)) == 1:
            body = "[" + ", ".join(num(v) for v in value) + "]"
            return f"{body} {per[0]}" if per[0] else body
        return "[" + ", ".join(num(v, u) for v, u in zip(value, per, strict=True)) + "]"
    if value is None:
        return "-"
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)  # a count (steps): exact
    if isinstance(value, bool | float):
        return num(value, _SCALAR_UNITS.get(key, ""))
    return str(value)


def _setup_lines(summary: dict, units: tuple[str, ...] | None) -> list[str]:
    """The text of the loop's set-up: the actuator limit and the elements that are on (delay, converter, rate
    limit, lag), and the sensor's quantisation, each in its unit (the effort's from the plant's axes)."""
    act, sen = summary.get("actuator") or {}, summary.get("sensor") or {}
    axis = tuple(units) if units else ("rad",)
    unit, effort = units_text(axis)

    def val(v, u: str = "") -> str:
        if isinstance(v, list):
            return "[" + ", ".join(num(x) for x in v) + "]" + (f" {u}" if u else "")
        return num(v, u) if isinstance(v, float) else f"{v}{' ' + u if u else ''}"

    parts = [f"tau_max {val(act['tau_max'], effort)}"] if act.get("tau_max") is not None else []
    if act.get("anti_windup"):
        parts.append(f"anti-windup {act['anti_windup']}")
    for key, name, u in (
        ("delay", "delay", "periods"),
        ("bits", "converter", "bits"),
        ("resolution", "converter step", effort),
        ("rate_limit", "rate limit", f"{effort}/s"),
        ("bandwidth", "lag bandwidth", "rad/s"),
    ):
        v = act.get(key)
        if v is not None and np.any(np.asarray(v, dtype=float) != 0):  # on (a delay of 0 periods is off)
            parts.append(f"{name} {val(v, u)}")
    lines = [f"{'actuator':<22} " + ", ".join(parts)] if parts else []
    if sen.get("resolution") is not None:
        lines.append(f"{'sensor':<22} resolution {val(sen['resolution'], unit)}")
    return lines


def _print_table(summary: dict, out: Path | None, plot: Path | None, units: tuple[str, ...] | None = None) -> None:
    w = sys.stdout.write
    scenario = f"scenario {summary['scenario']}  " if summary.get("scenario") is not None else ""
    w(f"{scenario}plant {summary.get('plant')}  controller {summary['controller_entry']} ({summary['label']})\n")
    w(f"  {'axes':<22} {', '.join(summary.get('axis_names', []))}\n")
    if summary.get("feedforward_params") is not None:
        w(f"  {'feedforward_params':<22} {summary['feedforward_params']}\n")
    for line in _setup_lines(summary, units):
        w(f"  {line}\n")
    keys = (
        "rms_error",
        "max_abs_error",
        "max_abs_torque",
        "control_noise",
        "total_variation_per_s",
        "saturation_fraction",
        "diverged",
        "divergence_time",
        "steps",
        "wall_s",
    )
    for k in keys:
        if k in summary:
            w(f"  {k:<22} {_metric_text(k, summary[k], units)}\n")
    if summary.get("diverged"):
        w(f"  DIVERGED: {summary.get('divergence_reason')}\n")
    if out:
        w(f"  saved {out}\n")
    if plot:
        w(f"  figure {plot}\n")
