"""``mpadrc bench``: engine throughput beside the same loop in python-control."""

from __future__ import annotations

import argparse
import json
import os
import platform

from mpadrc.cli._format import num
from mpadrc.cli._parse import parse_positive
from mpadrc.errors import InputError

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "bench",
        help="measure simulation throughput (controller periods per second)",
        description="Median throughput of the compiled engine on a scenario's full nonlinear loop "
        "(its plant, reference, noise, constant wind, actuator limits and MP-ADRC entry; RK4) and the ratio to "
        "the same loop run by control.input_output_response.",
    )
    p.add_argument(
        "--scenario",
        default=None,
        help="a bundled scenario name or a scenario file (default two-link-arm-sim; a study package may offer its own)",
    )
    p.add_argument("--controller", default=None, help="its controller entry (default: the first mp-adrc)")
    p.add_argument("--Ts", default=None, help="sample period, s (default: the scenario's)")
    p.add_argument("--duration", default=None, help="simulated seconds per engine run (default 200000 periods)")
    p.add_argument("--repeats", default="5", help="engine runs; the median is reported (default 5)")
    p.add_argument("--pc-steps", dest="pc_steps", default="2000", help="periods run by python-control (default 2000)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def _count(text: str, name: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise InputError(f"{name} must be an integer, got {text!r}") from None
    if value < 1:
        raise InputError(f"{name} must be >= 1, got {value}")
    return value


def run(args: argparse.Namespace) -> int:
    import warnings

    from mpadrc.sim.bench import DEFAULT_SCENARIO, run_benchmark

    duration = None if args.duration is None else parse_positive(args.duration, "--duration")
    Ts = None if args.Ts is None else parse_positive(args.Ts, "--Ts")
    repeats = _count(args.repeats, "--repeats")
    pc_steps = _count(args.pc_steps, "--pc-steps")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # python-control: unused recorded outputs
        res = run_benchmark(
            scenario=DEFAULT_SCENARIO if args.scenario is None else args.scenario,
            controller=args.controller,
            duration=duration,
            repeats=repeats,
            pc_steps=pc_steps,
            Ts=Ts,
        )
    data = res.as_dict()
    data["machine"] = f"{platform.machine()}, {platform.python_implementation()} {platform.python_version()}"
    data["load_average"] = list(os.getloadavg())
    if args.json:
        print(json.dumps(data))
    else:
        print(
            f"engine           {num(res.steps_per_second, 'periods/s')} (median of {repeats}; runs "
            f"{num(min(res.steps_per_second_runs))} - {num(max(res.steps_per_second_runs))}; load average "
            f"{num(os.getloadavg()[0])})"
        )
        print(
            f"python-control   {num(res.python_control_steps_per_second, 'periods/s')} (median of {repeats}, "
            "alternating with the engine's runs)"
        )
        print(f"speedup          {num(res.speedup_vs_python_control)}x (target >= 150x)")
        print(f"loop             scenario {res.scenario}, controller {res.controller}, Ts = {num(res.Ts, 's')}")
        print(f"max |q| diff     {num(res.max_abs_q_difference)} over {res.python_control_steps} periods")
        print(f"first call       {num(res.compile_s, 's')} (numba compile or cache load)")
    return 0
