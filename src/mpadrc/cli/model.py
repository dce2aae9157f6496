"""``mpadrc model``: a plant's M, C, N, B and eig(M) at one state.

Examples
--------
``mpadrc model --plant two-link-arm --q 0.3,-0.2``
``mpadrc model --plant rigid-body --q 0.1,0.2,0.3 --qd 1,0,0 --json``
``mpadrc model --plant arm.py:make_plant --params my-set --q @q.json``
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from mpadrc.cli._format import matrix_lines, vec
from mpadrc.cli._parse import parse_vector
from mpadrc.errors import InputError

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``model`` on the ``mpadrc`` subparsers."""
    p = subparsers.add_parser(
        "model",
        help="print M, C, N, B and eig(M) of a plant at a state",
        description="Evaluate a plant's dynamics at one state: inertia M(q), Coriolis C(q, qd), "
        "gravity N(q), input matrix B = dq''/dtau (M^-1 for a mechanical plant) and the eigenvalues of M.",
    )
    p.add_argument(
        "--plant",
        help="a plant NAME (mpadrc.plants.available(): two-link-arm, rigid-body, those installed packages "
        "offer) or FILE.py:FACTORY / MODULE:FACTORY (required)",
    )
    p.add_argument("--params", help="the plant's parameter set (default: its first)")
    p.add_argument("--q", required=True, help="coordinates, one per axis (a,b,c, a JSON list or @FILE.json)")
    p.add_argument("--qd", help="rates, one per axis (default zeros)")
    p.add_argument("--variant", help="the plant's model variant, for a plant that offers several")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def _evaluate(args) -> dict:
    from mpadrc.config.plant_spec import plant_from_spec

    if args.plant is None:
        from mpadrc.plants.registry import available

        raise InputError(f"--plant: required (a NAME of {', '.join(available())}, or FILE.py:FACTORY)")
    options = {"variant": args.variant} if args.variant else {}
    plant = plant_from_spec(args.plant, args.params, **options)
    n = plant.n
    q = parse_vector(args.q, "--q", n)
    qd = parse_vector(args.qd, "--qd", n) if args.qd is not None else np.zeros(n)
    M = np.asarray(plant.inertia(q), dtype=float)
    wr = getattr(plant, "working_range", None)
    res = {
        "plant": getattr(plant, "name", type(plant).__name__),
        "params": getattr(plant, "params_name", None),
        "axis_names": list(getattr(plant, "axis_names", [f"q{i}" for i in range(n)])),
        "axis_units": list(getattr(plant, "axis_units", ["rad"] * n)),
        "q": q.tolist(),
        "qd": qd.tolist(),
        "in_working_range": bool(wr.contains(q)) if wr is not None else None,
        "M": M.tolist(),
        "C": np.asarray(plant.coriolis(q, qd), dtype=float).tolist(),
        "N": np.asarray(plant.gravity(q), dtype=float).tolist(),
        "B": np.asarray(plant.linearize(q, qd).B, dtype=float).tolist(),
        "eig_M": np.linalg.eigvalsh(0.5 * (M + M.T)).tolist(),
    }
    variant = getattr(plant, "variant", None)
    if variant is not None:  # a plant with several models
        res["variant"] = variant
    return res


def _table(res: dict) -> str:
    """The text output: 4 significant digits, units on every quantity (``--json`` keeps full precision)."""
    units = sorted(set(res["axis_units"]))
    # SI units when every axis is an angle (a mechanical plant of revolute joints); mixed axes: per entry
    si = {
        "rad": {"M": "kg m^2", "C": "kg m^2/s", "N": "N m", "B": "1/(kg m^2)"},
        "m": {"M": "kg", "C": "kg/s", "N": "N", "B": "1/kg"},  # every axis a length (prismatic joints)
    }
    u = si[units[0]] if len(units) == 1 and units[0] in si else {"M": "", "C": "", "N": "", "B": ""}
    title = f"{res['plant']} model" + (f": {res['params']}" if res["params"] else "")
    title += f", variant {res['variant']}" if "variant" in res else ""
    outside = ""
    if res["in_working_range"] is False:
        outside = "   (outside the plant's working range)"
    lines = [
        title,
        "axes " + ", ".join(f"{a} ({u})" for a, u in zip(res["axis_names"], res["axis_units"], strict=True)),
        f"q  = {vec(res['q'], res['axis_units'])}" + outside,
        f"qd = {vec(res['qd'], [f'{u}/s' for u in res['axis_units']])}",
        "",
        *matrix_lines("M", res["M"], u["M"]),
        *matrix_lines("C", res["C"], u["C"]),
        *matrix_lines("N", [res["N"]], u["N"]),
        *matrix_lines("B = M^-1" if units == ["rad"] else "B = dq''/dtau", res["B"], u["B"]),
        *matrix_lines("eig(M)", [res["eig_M"]], u["M"]),
    ]
    return "\n".join(lines)


def run(args) -> int:
    """Print the table (or JSON); bad input raises InputError (exit 2 in the frame)."""
    res = _evaluate(args)
    if args.json:
        print(json.dumps(res))
    else:
        print(_table(res))
    return 0
