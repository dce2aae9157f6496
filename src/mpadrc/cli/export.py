"""``mpadrc export``: generated C99 for one controller at a sample period.

Examples
--------
``mpadrc export --controller mp-adrc --p 80 --omega0 3000 --beta0 '[2.42,2.32,0.094]' --Ts 1e-3 --tau-max 30 --out c/``
``mpadrc export --scenario two-link-arm-sim --name pd --Ts 1e-4 --precision float --prefix arm_pd --out c/``

Gains as ``mpadrc simulate`` takes them: MP-ADRC ``--p --omega0 --beta0``; standard ADRC
``--B-hat --omega0 --omega-c`` (or ``--K1 --K2``); PD ``--Kp --Kv --tau-d`` with
``--plant NAME|FILE.py:FACTORY [--params SET]`` for the computed
torque of Eq. (76) (generated from the plant's symbolic model, :func:`mpadrc.export.plant_model_c`; or
``--no-feedforward``).  The number of axes comes from the gains, the plant or ``--n``; scalar gains with
neither are refused.  Or ``--scenario FILE --name ENTRY`` (the
entry's gains and its plant; the flags above override the gains).  Every argument is checked and the
output folder is tested for writing before anything is generated; bad input exits 2 with one line and
writes nothing.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys

import numpy as np

from mpadrc.cli._parse import parse_json_matrix, parse_positive
from mpadrc.config import check_out_dir
from mpadrc.errors import InputError

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "export",
        help="generate dependency-free C99 (header, source, README) for a controller at Ts",
        description="Generate C99 code for MP-ADRC, standard ADRC or the augmented PD from the same realization "
        "the analysis and the engine use, sampled exactly (ZOH) at --Ts.",
    )
    p.add_argument("--controller", help="mp-adrc, ladrc or pd (with gains below)")
    p.add_argument("--scenario", help="a scenario (a bundled name or a TOML file) to take the controller from")
    p.add_argument("--name", help="the scenario's controller entry (with --scenario)")
    p.add_argument("--p", help="MP-ADRC filter pole p, rad/s")
    p.add_argument("--omega0", help="observer bandwidth omega0, rad/s (MP-ADRC, standard ADRC)")
    p.add_argument("--beta0", help="MP-ADRC beta0: a number, a JSON list (diagonal) or a JSON matrix")
    p.add_argument("--B-hat", dest="B_hat", help="standard ADRC nominal input matrix (JSON n x n)")
    p.add_argument("--omega-c", dest="omega_c", help="standard ADRC controller bandwidth, rad/s")
    p.add_argument("--K1", help="standard ADRC K1 (number, JSON list or matrix), instead of --omega-c")
    p.add_argument("--K2", help="standard ADRC K2 (number, JSON list or matrix), instead of --omega-c")
    p.add_argument("--Kp", help="PD proportional gain (number, JSON list or matrix)")
    p.add_argument("--Kv", help="PD derivative gain (number, JSON list or matrix)")
    p.add_argument("--tau-d", dest="tau_d", help="PD derivative filter time constant, s")
    p.add_argument(
        "--plant",
        help="the plant: a NAME of mpadrc.plants.available() (two-link-arm, rigid-body, ...) or "
        "FILE.py:FACTORY / MODULE:FACTORY (its symbolic model gives the PD's computed torque; its n the "
        "number of axes)",
    )
    p.add_argument("--params", help="parameter set of --plant (default: its first)")
    p.add_argument("--variant", default=None, help="the plant's model variant, for a plant that offers several")
    p.add_argument("--no-feedforward", dest="no_ff", action="store_true", help="PD without the computed torque")
    p.add_argument("--n", help="number of axes when every gain is a scalar and no plant is given")
    p.add_argument("--Ts", help="sample period, s (default: the scenario's)")
    p.add_argument(
        "--tau-max",
        dest="tau_max",
        help="actuator limit in each axis's effort unit (N m on an angle, N on a length): a number or a JSON list "
        "per axis (default: the scenario's)",
    )
    p.add_argument(
        "--delay",
        help="periods between computing a torque and writing it (integer >= 0, default 0): the step returns the "
        "torque computed that many calls earlier, a fixed computational delay (docs/hardware.md)",
    )
    p.add_argument("--precision", choices=("double", "float"), default="double", help="C type of REAL")
    p.add_argument("--prefix", default="mpadrc", help="prefix of every C name (default mpadrc)")
    p.add_argument("--out", help="output folder (required; created if its parent exists)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def _gain(text, name):
    return None if text is None else parse_json_matrix(text, name)


def _n_from(*gains) -> int | None:
    """The number of axes the first non-scalar gain gives (None when every gain is a scalar)."""
    for g in gains:
        if g is not None and np.ndim(g) >= 1:
            return int(np.shape(g)[0])
    return None


def _plant(args):
    """The plant ``--plant NAME|FILE.py:FACTORY [--params SET]`` names (None without ``--plant``)."""
    if args.plant is None:
        if args.params is not None:
            raise InputError("--params needs --plant")
        return None
    from mpadrc.config.plant_spec import plant_from_spec

    options = {"variant": args.variant} if args.variant else {}
    return plant_from_spec(args.plant, args.params, **options)


def _build(args):
    """(controller, Ts, tau_max, plant whose computed torque is exported or None, source text, the axes' units or
    None when no plant is given)."""
    from mpadrc.controllers import BuildSetting, controller_type, controller_types

    n_arg = None
    if args.n is not None:
        try:
            n_arg = int(args.n)
        except ValueError:
            raise InputError(f"--n must be an integer, got {args.n!r}") from None
        if n_arg < 1:
            raise InputError(f"--n must be >= 1, got {n_arg}")
    Ts = parse_positive(args.Ts, "--Ts") if args.Ts is not None else None
    tau_max = _gain(args.tau_max, "--tau-max")
    overrides = {
        k: v
        for k, v in (
            ("p", parse_positive(args.p, "--p") if args.p is not None else None),
            ("omega0", parse_positive(args.omega0, "--omega0") if args.omega0 is not None else None),
            ("beta0", _gain(args.beta0, "--beta0")),
            ("B_hat", _gain(args.B_hat, "--B-hat")),
            ("omega_c", parse_positive(args.omega_c, "--omega-c") if args.omega_c is not None else None),
            ("K1", _gain(args.K1, "--K1")),
            ("K2", _gain(args.K2, "--K2")),
            ("Kp", _gain(args.Kp, "--Kp")),
            ("Kv", _gain(args.Kv, "--Kv")),
            ("tau_d", parse_positive(args.tau_d, "--tau-d") if args.tau_d is not None else None),
        )
        if v is not None
    }
    if args.scenario is not None:
        if args.controller is not None:
            raise InputError("give --controller with gains, or --scenario with --name, not both")
        if args.name is None:
            raise InputError("--scenario needs --name (the controller entry)")
        from mpadrc.sim.scenario import load_scenario

        scen = load_scenario(args.scenario)
        if args.no_ff:
            overrides["feedforward"] = False
        if any(v is not None for v in (args.variant, args.n, args.plant, args.params)):
            raise InputError(
                "--plant, --params, --variant and --n do not apply with --scenario (the scenario sets the plant)"
            )
        ctrl = scen.controller(args.name, **overrides)
        Ts = scen.Ts if Ts is None else Ts
        tau_max = scen.actuator.tau_max if tau_max is None else tau_max
        # the PD's model: the entry's nominal plant (feedforward_params), whatever plant the scenario names
        ff = scen.feedforward_plant(args.name) if ctrl.feedforward == "computed-torque" else None
        units = tuple(scen.plant().axis_units) if getattr(scen.plant(), "axis_units", None) else None
        return ctrl, Ts, tau_max, ff, f"scenario {scen.source} entry {args.name!r}", units
    if args.name is not None:
        raise InputError("--name needs --scenario")
    if args.controller is None:
        raise InputError("give --controller mp-adrc|ladrc|pd with its gains, or --scenario FILE --name ENTRY")
    if args.controller not in controller_types():
        raise InputError(f"--controller must be one of {', '.join(controller_types())}, got {args.controller!r}")
    if Ts is None:
        raise InputError("--Ts is required with --controller")
    if tau_max is None:
        raise InputError(
            "--tau-max is required with --controller (the actuator limit of your hardware: N m on an angle axis, "
            "N on a length)"
        )
    t = args.controller
    entry = controller_type(t)
    extra = sorted(set(overrides) - set(entry.flags))
    if extra:
        raise InputError(f"--{extra[0].replace('_', '-')} does not apply to --controller {t}")
    missing = [k for k in entry.needs.get("export", ()) if k not in overrides]
    if missing:
        raise InputError(f"--controller {t} needs {entry.flag(missing[0])}")
    o = overrides
    if "B_hat" in o and np.asarray(o["B_hat"], dtype=float).ndim != 2:
        raise InputError("--B-hat must be a JSON n x n matrix")
    plant = _plant(args)
    if "feedforward" in entry.gains and not args.no_ff and plant is None:
        raise InputError(
            f"--controller {t} adds the computed torque of Eq. (76): give --plant "
            "NAME|FILE.py:FACTORY [--params SET] (its model), or --no-feedforward"
        )
    arrays = [o.get(k) for k, f in entry.gains.items() if f.kind == "array"]
    n_gains = _n_from(*arrays)
    n = n_arg or n_gains or (plant.n if plant is not None else None)
    if n is None:
        raise InputError(
            f"--n: every gain of --controller {t} is a scalar and no plant is given: give --n (the "
            "number of axes), gains with one entry per axis, or the plant (--plant)"
        )
    if plant is not None and n != plant.n:
        raise InputError(f"the plant has {plant.n} axes; the {t} has {n} (give --n {plant.n} or gains of that size)")
    if "feedforward" in entry.gains:
        o = {**o, "feedforward": not args.no_ff}
    ctrl = entry.build(o, BuildSetting(n=n))
    ff = plant if ctrl.feedforward == "computed-torque" else None
    units = tuple(plant.axis_units) if plant is not None and getattr(plant, "axis_units", None) else None
    return ctrl, Ts, tau_max, ff, "mpadrc " + " ".join(shlex.quote(a) for a in sys.argv[1:]), units


def _delay(text: str | None) -> int:
    """``--delay``: an integer number of periods in [0, 1000] (the generator's range)."""
    if text is None:
        return 0
    try:
        value = int(text.strip())
    except ValueError:
        raise InputError(f"--delay must be an integer number of periods >= 0, got {text[:40]!r}") from None
    if not 0 <= value <= 1000:
        raise InputError(f"--delay must be in [0, 1000] periods, got {value}")
    return value


def run(args: argparse.Namespace) -> int:
    from mpadrc.export import generate_c, plant_model_c, write_c
    from mpadrc.export.c_code import check_prefix
    from mpadrc.linear.sampled import RESOLVABLE_LAMBDA_TS

    check_prefix(args.prefix)
    if args.out is None:
        raise InputError("--out is required (the folder to write the C files into)")
    delay = _delay(args.delay)
    out = check_out_dir(args.out, name="--out")  # an existing folder is written into; its parent made
    ctrl, Ts, tau_max, ff_plant, source, units = _build(args)
    fastest = float(np.max(np.abs(np.linalg.eigvals(ctrl.A)))) if ctrl.n_states else 0.0
    if fastest * Ts < RESOLVABLE_LAMBDA_TS:
        raise InputError(
            f"--Ts {Ts:g} s is impossible for this design: |lambda| Ts = {fastest * Ts:.2g} < "
            f"{RESOLVABLE_LAMBDA_TS:g} for the fastest controller mode |lambda| = {fastest:.4g} rad/s, "
            f"where the sampled matrices are not resolved from the identity"
        )
    if fastest * Ts > 50.0:
        raise InputError(
            f"--Ts {Ts:g} s is impossible for this design: the fastest controller mode "
            f"|lambda| = {fastest:.4g} rad/s gives |lambda| Ts = {fastest * Ts:.3g} > 50 "
            f"(e^-50 underflows the discretization's information)"
        )
    plant_c = None
    if ff_plant is not None:
        plant_c = plant_model_c(ff_plant, prefix=args.prefix, rname=f"{args.prefix}_real", precision=args.precision)
    gen = generate_c(
        ctrl,
        Ts,
        tau_max,
        precision=args.precision,
        prefix=args.prefix,
        plant_c=plant_c,
        source=source,
        delay=delay,
        axis_units=units,
    )
    paths = write_c(gen, out)
    d = {
        "files": [str(p) for p in paths],
        "controller": ctrl.name,
        "Ts": Ts,
        "n": gen.n,
        "n_states": gen.n_states,
        "precision": gen.precision,
        "tau_max": list(gen.tau_max),
        "cost": gen.cost.as_dict(),
        "coarse_sampling": ctrl.coarse_sampling(Ts) or None,
        "delay": delay,
    }
    if args.json:
        print(json.dumps(d))
    else:
        c = gen.cost
        print(
            f"{ctrl.name} at Ts = {Ts:g} s ({gen.precision}): {gen.n_states} states; one step "
            f"{c.multiply_adds} multiply-adds, {c.comparisons} comparisons"
            + (f", {c.feedforward_ops} ops of computed torque" if c.feedforward_ops else "")
            + f"; state {c.state_bytes} B, coefficients {c.constant_bytes} B, stack {c.stack_bytes} B"
            + (f"; output delayed {delay} period{'s' if delay != 1 else ''}" if delay else "")
        )
        if d["coarse_sampling"]:
            print(f"  note: {d['coarse_sampling']}")
        for pth in paths:
            print(f"  wrote {pth}")
    return 0
