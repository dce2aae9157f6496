"""``mpadrc tune``: stability windows in beta0, margins, root loci, maps and Bode figures, a tuning proposal.

Examples
--------
``mpadrc tune --plant two-link-arm --q 0,0 --p 160 --omega0 3000 --Ts 1e-4 --json``
``mpadrc tune --B '[[1352,0,0],[0,1407,0],[0,0,34914]]' --p 80 --omega0 3e4 --beta0-range 1e-3,10``
``mpadrc tune --plant rigid-body --p 80 --omega0 3e4 --Ts 1e-6 --propose --plot-dir figs``
``mpadrc tune --plant rigid-body --Ts 1e-5 --propose --q-lo -0.1,-0.5,-0.3 --q-hi 0.1,0.5,0.3`` (at a rate)
``mpadrc tune --plant two-link-arm --Ts 1e-3 --propose --range-fraction 0.25``
``mpadrc tune --plant arm.py:make --q 0.3,-0.5 --p 20 --omega0 300 --Ts 1e-3 --beta0 [30,30]``

``--plant`` (a built-in name or ``FILE.py:FACTORY``, with ``--params SET`` and, passed as the plant's
``variant`` option, ``--variant``) with ``--p``/``--omega0`` takes the plant's local
Eq. (21) model at the hold point ``--q`` (default the centre of its working range: rest for a plant whose range is
symmetric); the text output's units are the plant's
``axis_units`` (:mod:`mpadrc.plants.units`).

``beta0_window`` lists the intervals of the scalar beta0 (times I) on which
the exact continuous loop is stable (all of them, found by scan and
bisection: :func:`mpadrc.linear.stability_window`); with ``--Ts``, ``beta0_window_sampled`` does the same
for the sampled-data loop.  The values are signed: ``sign`` times the scale b of the library's window
(``B = -1000`` prints ``[-0.04065, -26.33]``, as before).  ``--direction per-axis``
adds the window of the per-axis gain ``k`` with ``beta0_i = k / B_ii``.  When no scalar beta0 is stable
(eigenvalues of B spread wider than the region K allows, or a diagonal of both signs, for which both signs of
the scalar are tried), the output has a ``hint``: the per-axis window, or that none exists either; for a
diagonal of both signs also ``alternative = "per-axis"`` and the per-axis window's keys.
``--beta0 X`` (a number or a JSON diagonal) evaluates one tuning: poles and margins at the actuators.
``--propose`` runs :func:`mpadrc.linear.propose_tuning` (criterion in
docs/tuning.md); without ``--p``/``--omega0`` it designs for the rate ``--Ts``
instead (:func:`mpadrc.linear.proposal.propose_at_rate`: p, omega0 and beta0
with the exact sampled loop's verdict over the working points: the box
``--q-lo``/``--q-hi``, else the plant's working range times
``--range-fraction``; with ``--B`` the one plant), then checks it in the nonlinear loop
(:func:`mpadrc.design.validate.validate_nonlinear`: from rest at the box's centre, a ``--step``, the limit
``--tau-max`` or the plant's bundled scenario's, judged for swing, overshoot, settling, saturation share and,
with ``--noise-std`` or the bundled scenario's noise level, the noisy run; JSON ``proposal.nonlinear``; not
for ``--B``).
``--plot-dir`` writes the figures (PNG) there; the folder
is checked before anything is computed.  Bad input exits 2 with one line.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mpadrc.cli._format import num, span, vec
from mpadrc.cli._parse import parse_json_matrix, parse_positive, parse_vector
from mpadrc.errors import InputError
from mpadrc.plants.units import MIXED_GAIN_UNIT, effort_unit, gain_unit, plant_units, units_text

if TYPE_CHECKING:
    from mpadrc.plants.protocol import Linearization

__all__ = ["add_parser", "run"]

#: significant digits of a printed spectral radius (as ``mpadrc theorem``): 4 would print 0.99996 as 1
RHO_DIGITS = 7


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``tune`` on the ``mpadrc`` subparsers."""
    p = subparsers.add_parser(
        "tune",
        help="stability windows in beta0 (continuous/sampled), margins, root loci, Bode, a tuning proposal",
        description="Exact stability windows of MP-ADRC in a scalar beta0 on x'' = -A1 x' - A0 x + G + B tau "
        "(Eq. 21), with --Ts the sampled-data window, margins of a given beta0, a proposed tuning and figures.",
    )
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--B", help="input matrix B as a JSON n x n matrix")
    src.add_argument(
        "--plant",
        help="a plant NAME of mpadrc.plants.available() or FILE.py:FUNCTION / MODULE:FUNCTION "
        "returning a plant (as mpadrc simulate): with --p, --omega0 its model at the hold point --q; with "
        "--propose --Ts a design at that rate over its working points",
    )
    p.add_argument("--params", help="parameter set of --plant")
    p.add_argument("--q-lo", dest="q_lo", help="--propose: lower corner of the working box (comma-separated)")
    p.add_argument("--q-hi", dest="q_hi", help="--propose: upper corner of the working box (comma-separated)")
    p.add_argument(
        "--range-fraction",
        dest="range_fraction",
        default="1",
        help="--propose: fraction of the plant's working range to certify (default 1)",
    )
    p.add_argument(
        "--q",
        help="hold point of --plant, one coordinate per axis in the axes' units (default the centre of its "
        "working range)",
    )
    p.add_argument(
        "--variant",
        help="plant option of --plant: its model variant, for a plant that offers several",
    )
    p.add_argument("--p", help="filter pole p > 0, rad/s (Eq. 26); required unless --propose")
    p.add_argument("--omega0", help="ESO bandwidth omega0 > 0, rad/s (Eq. 39); required unless --propose")
    p.add_argument("--A1", help="A1 as a JSON n x n matrix (default: zero, or the plant's)")
    p.add_argument("--A0", help="A0 as a JSON n x n matrix (default: zero, or the plant's)")
    p.add_argument("--Ts", help="sample period in s: also the sampled-data window")
    p.add_argument(
        "--delay",
        help="computational delay in samples (real >= 0, needs --Ts): the sampled window is that of the loop "
        "whose output, computed at t_k, is applied from t_k + delay Ts",
    )
    p.add_argument(
        "--beta0-range",
        dest="beta0_range",
        help="scan range LO,HI of the scalar beta0 (default mpadrc.linear.window.SCAN_RANGE, 1e-06,1e+08)",
    )
    p.add_argument(
        "--direction",
        choices=("scalar", "per-axis"),
        default="scalar",
        help="also report the window along beta0 = k diag(1/B_ii) with per-axis (default scalar only)",
    )
    p.add_argument("--beta0", help="evaluate this beta0 (number or JSON diagonal): poles and actuator margins")
    p.add_argument("--propose", action="store_true", help="run the tuning helper (needs --Ts)")
    p.add_argument(
        "--gain-margin",
        dest="gain_margin",
        default="2",
        help="required simultaneous gain margin for --propose (default 2 = 6 dB)",
    )
    p.add_argument(
        "--noise-limit",
        dest="noise_limit",
        help="limit on the peak effort-from-noise gain for --propose (N m/rad on an angle axis, N/m on a metre axis)",
    )
    p.add_argument(
        "--tau-max",
        dest="tau_max",
        help="design for --Ts: actuator limit of the nonlinear check (scalar or comma-separated per "
        "axis; default: the plant's bundled scenario)",
    )
    p.add_argument(
        "--step",
        help="design for --Ts: step of the nonlinear check from the box's centre (scalar or "
        "comma-separated per axis; default half the box's half-width)",
    )
    p.add_argument(
        "--noise-std",
        dest="noise_std",
        help="design for --Ts: the sensor noise level the nonlinear check is run with (std per sample, "
        "the plant's units; scalar or per axis; default: the plant's bundled scenario's; 0: none)",
    )
    p.add_argument("--plot-dir", dest="plot_dir", help="write root loci, maps and Bode figures (PNG) here")
    p.add_argument(
        "--no-progress",
        dest="progress",
        action="store_false",
        help="no stage bar with --plot-dir or --propose (drawn on stderr only when it is a terminal)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def _clean(x):
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, float | np.floating):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    return x


def _check_plot_dir(text: str) -> Path:
    """``--plot-dir``: a folder, or one to create under an existing ancestor where a file can be written (the
    shared rule of :func:`mpadrc.config.check_out_dir`, which creates and removes a file to prove it)."""
    from mpadrc.config import check_out_dir

    return check_out_dir(text, parents=True, name="--plot-dir")


def _range(text: str) -> tuple[float, float]:
    parts = text.split(",")
    if len(parts) != 2:
        raise InputError(f"--beta0-range must be LO,HI, got {text!r}")
    lo, hi = parse_positive(parts[0], "--beta0-range"), parse_positive(parts[1], "--beta0-range")
    if hi <= lo:
        raise InputError(f"--beta0-range must have HI > LO, got {text!r}")
    return lo, hi


def _inputs(args) -> dict:
    p = parse_positive(args.p, "--p")
    omega0 = parse_positive(args.omega0, "--omega0")
    A1 = parse_json_matrix(args.A1, "--A1") if args.A1 is not None else None
    A0 = parse_json_matrix(args.A0, "--A0") if args.A0 is not None else None
    if args.B is not None:
        _plant_options_need_plant(args)
        if args.q is not None:
            raise InputError("--q is only meaningful with --plant")
        B = parse_json_matrix(args.B, "--B")
        if B.ndim == 0:
            B = B.reshape(1, 1)
        if B.ndim != 2 or B.shape[0] != B.shape[1] or B.size == 0:
            raise InputError(f"--B must be a square JSON matrix, got shape {B.shape}")
        source: dict = {"kind": "matrix"}
        q = None
    else:  # --plant (argparse requires --B or --plant)
        B, A1, A0, source, q = _plant_hold_model(args, A1, A0)
    n = B.shape[0]
    for name, M in (("--A1", A1), ("--A0", A0)):
        if M is not None and (M.ndim != 2 or M.shape != (n, n)):
            raise InputError(f"{name} must be a {n}x{n} JSON matrix (the size of B), got shape {M.shape}")
    from mpadrc.linear import as_linearization
    from mpadrc.linear.window import SCAN_RANGE

    try:
        plant = as_linearization(B, A1=A1, A0=A0)
    except ValueError as exc:
        raise InputError(f"--B: {exc}") from None
    Ts = parse_positive(args.Ts, "--Ts") if args.Ts is not None else None
    from mpadrc.cli.theorem import _delay_arg

    delay = _delay_arg(args) or 0.0
    if delay and args.propose:
        raise InputError("--delay does not apply to --propose (the proposal is checked on the undelayed loop)")
    beta0 = None
    if args.beta0 is not None:
        beta0 = parse_json_matrix(args.beta0, "--beta0")
        if beta0.ndim == 0:
            beta0 = np.full(n, float(beta0))
        if beta0.shape != (n,):
            raise InputError(f"--beta0 must be a number or a JSON list of {n} numbers (the diagonal)")
    if args.propose and Ts is None:
        raise InputError("--propose needs --Ts")
    gm = parse_positive(args.gain_margin, "--gain-margin")
    if gm < 1.0:
        raise InputError(f"--gain-margin must be >= 1, got {args.gain_margin!r}")
    nl = parse_positive(args.noise_limit, "--noise-limit") if args.noise_limit is not None else None
    return dict(
        plant=plant,
        p=p,
        omega0=omega0,
        Ts=Ts,
        beta0=beta0,
        source=source,
        q=q,
        b_range=_range(args.beta0_range) if args.beta0_range is not None else SCAN_RANGE,
        delay=delay,
        gain_margin=gm,
        noise_limit=nl,
    )


def _plant_options_need_plant(args) -> None:
    """``--params`` and ``--variant`` belong to ``--plant``: given with ``--B`` they are refused."""
    for flag in ("params", "variant"):
        if getattr(args, flag, None) is not None:
            raise InputError(f"--{flag} needs --plant")


def _named_plant(args):
    """``--plant`` with ``--params`` and the plant option ``--variant`` (when given), as ``mpadrc simulate``:
    ``(plant, options)`` (:func:`mpadrc.config.plant_spec.plant_from_spec`)."""
    from mpadrc.config.plant_spec import plant_from_spec

    options = {"variant": args.variant} if args.variant is not None else {}
    return plant_from_spec(args.plant, args.params, **options), options


def _plant_hold_model(args, A1, A0):
    """``--plant`` with ``--p``/``--omega0``: the plant's local Eq. (21) model at the hold point ``--q`` (in the
    axes' units; default the centre of the plant's working range), ``q' = 0`` with the holding torque
    (:meth:`~mpadrc.plants.protocol.Plant.linearize`); ``--A1``/``--A0`` replace the model's."""
    plant, options = _named_plant(args)
    n = plant.n
    wr = plant.working_range
    if args.q is not None:
        q = parse_vector(args.q, "--q", n)
        q_source = "--q"
    else:
        q = 0.5 * (np.asarray(wr.q_lo, dtype=float) + np.asarray(wr.q_hi, dtype=float))
        q_source = "the centre of the plant's working range"
    lin = plant.linearize(q)
    source = {
        "kind": "plant",
        "plant": args.plant,
        "params": getattr(plant, "params_name", None),
        **options,
        "axis_names": list(plant.axis_names),
        "axis_units": list(plant_units(plant)),
        "q": q.tolist(),
        "q_source": q_source,
        "operating_point": "hold (qd = 0, qdd = 0)",
    }
    return (
        np.asarray(lin.B, dtype=float),
        np.asarray(lin.A1, dtype=float) if A1 is None else A1,
        np.asarray(lin.A0, dtype=float) if A0 is None else A0,
        source,
        q,
    )


#: the stages of :func:`_figures` (one per figure, the Bode stage computing its frequency responses)
FIGURE_STAGES = 8


def _figures(inp: dict, out: Path, beta0_diag, window, prog=None) -> list[str]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    from mpadrc import plotting
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear import (
        actuator_margins,
        gain_locus,
        loop_frequency_response,
        paper_error_maps,
        stability_map,
    )
    from mpadrc.plotting import style

    P, p, w0 = inp["plant"], inp["p"], inp["omega0"]
    out.mkdir(parents=True, exist_ok=True)
    written = []

    def save(fig, name):
        path = out / name
        fig.savefig(path, dpi=110, bbox_inches="tight")
        written.append(str(path))

    lo, hi = inp["b_range"]
    stage = prog.stage if prog is not None else (lambda name: None)
    stage("figure: beta0 window")
    fig = Figure(figsize=(7, 4.5))
    plotting.stability_window_plot(window, ax=fig.add_subplot())
    save(fig, "beta0_window.png")
    bs = np.geomspace(lo, hi, 60)
    for par, vals, kw in (
        ("beta0", bs, {"p": p, "omega0": w0}),  # each sweep: the held values only
        ("omega0", np.geomspace(w0 / 100, w0 * 100, 60), {"p": p, "beta0": beta0_diag}),
        ("p", np.geomspace(p / 100, min(p * 100, w0), 60), {"omega0": w0, "beta0": beta0_diag}),
    ):
        stage(f"figure: root locus over {par}")
        rl = gain_locus(P, parameter=par, values=vals, max_refine=1, **kw)
        fig = Figure(figsize=(7, 6))
        plotting.gain_locus_plot(rl, ax=fig.add_subplot())
        save(fig, f"root_locus_{par}.png")
    for par, vals, kw in (
        ("omega0", np.geomspace(w0 / 100, w0 * 100, 30), {"p": p}),
        ("p", np.geomspace(p / 100, min(p * 100, w0), 30), {"omega0": w0}),
    ):
        stage(f"figure: stability map beta0 x {par}")
        m = stability_map(P, b_values=np.geomspace(lo, hi, 50), parameter=par, values=vals, **kw)
        fig = Figure(figsize=(7, 5))
        plotting.stability_map_plot(m, ax=fig.add_subplot())
        save(fig, f"map_beta0_{par}.png")
    stage("figures: Bode, error maps, sigma")
    om = np.geomspace(1e-1, 1e7, 400)
    ctrl = mp_adrc(p, w0, beta0_diag, n=P.n)
    fr = loop_frequency_response(P, ctrl, omega=om)
    pe = paper_error_maps(P, p, w0, beta0_diag, omega=om)
    fig = Figure(figsize=(11, 4.4))
    with style.context():  # the panels in the figures' style (axes read it when created)
        pair = fig.subplots(1, 2)
    plotting.error_map_plot(pe, ax=pair, exact_ss=fr)
    save(fig, "bode_error_maps.png")
    fig = Figure(figsize=(7, 6))
    with style.context():
        pair = fig.subplots(2, 1, sharex=True)
    plotting.frequency_map_plot(fr["error_from_reference"], ax=pair)
    save(fig, "bode_error_from_reference.png")
    fig = Figure(figsize=(7, 4.5))
    plotting.sigma_plot([fr["torque_from_noise"]], ax=fig.add_subplot())
    save(fig, "sigma_torque_from_noise.png")
    stage("figure: actuator margins")
    am = actuator_margins(P, ctrl, mu_points=60)
    fig = Figure(figsize=(11, 4.4))
    with style.context():
        pair = fig.subplots(1, 2)
    plotting.margins_plot(am, ax=pair)
    save(fig, "margins.png")
    if inp["Ts"] is not None:  # the loop broken at the plant input: continuous and sampled (hold, delay), to Nyquist
        from mpadrc.linear.margins import broken_loop
        from mpadrc.linear.sampled_frequency import sampled_broken_loop

        stage("figure: sampled loop up to Nyquist")
        sbl = sampled_broken_loop(P, ctrl, Ts=inp["Ts"], delay=inp["delay"])
        ms = sbl.frequency_map()
        mc = broken_loop(P, ctrl).frequency_map(ms.omega)
        fig = Figure(figsize=(7, 4.5))
        ax = fig.add_subplot()
        plotting.sigma_plot([mc, ms], ax=ax, all_sigma=True)
        ax.axvline(sbl.nyquist, color="k", lw=0.8, ls="--")
        ax.set_title(f"loop at the plant input; Nyquist pi/Ts = {sbl.nyquist:.4g} rad/s (dashed)")
        save(fig, "sigma_loop_sampled.png")
    return written


def _hint(B: np.ndarray, one_sign: bool, wk, direction: str, lo: float, hi: float) -> str:
    """What to try when no scalar beta0 (times I) in [lo, hi] makes the exact continuous loop stable.

    A scalar beta0 needs every eigenvalue of B beta0 inside the stability region K(p, omega0) (docs/theorem1.md),
    whose real section is about (p/2, 0.878 omega0): eigenvalues of B spread wider than that ratio, or of both
    signs, leave no scalar window.  The per-axis direction beta0_i = k / B_ii equalizes the diagonal; ``wk`` is
    its window (:func:`mpadrc.linear.stability_window`, ``direction="per-axis"``).
    """
    ev = np.linalg.eigvals(B)
    why = (
        "the diagonal of B has both signs"
        if not one_sign
        else f"the eigenvalues of B spread over |lambda| in [{np.min(np.abs(ev)):.4g}, {np.max(np.abs(ev)):.4g}]"
    )
    head = f"no scalar beta0 in [{lo:g}, {hi:g}] is stable ({why})"
    iv = ", ".join(f"({a:.6g}, {b:.6g})" for a, b in wk.intervals)
    if wk.intervals:
        return head + (
            f"; the per-axis gain (beta0_i = k/B_ii) is stable for k in {iv}"
            if direction == "per-axis"
            else f"; try --direction per-axis: stable for k in {iv} (beta0_i = k/B_ii)"
        )
    return (
        head + "; nor is any per-axis gain k in [0.001, 1e+09] (beta0_i = k/B_ii): try other p and omega0 "
        "(mpadrc tune --propose --Ts TS designs them)"
    )


def _table(d: dict) -> str:
    """The text output: 4 significant digits and units (:mod:`mpadrc.cli._format`); spectral radii at
    :data:`RHO_DIGITS` (4 digits would print 0.99996 as 1, hiding how close to instability it is)."""

    def iv(x):
        return ", ".join(f"({span(a, b)})" for a, b in x) if x else "none"

    src = d["source"]
    units = list(src.get("axis_units") or ["rad"] * len(src.get("q") or [0]))
    where = ""
    if src["kind"] == "plant":
        label = ", ".join(x for x in (src["params"], src.get("variant")) if x)
        where = (
            f" {src['plant']}" + (f" ({label})" if label else "") + f" q = {vec(src['q'], units)} ({src['q_source']})"
        )
    L = [
        f"MP-ADRC windows: p = {num(d['p'], 'rad/s')}, omega0 = {num(d['omega0'], 'rad/s')}, source {src['kind']}"
        + where
    ]
    L.append(f"scalar beta0 (times I), exact continuous loop stable on: {iv(d['beta0_window'])}")
    if "beta0_window_sampled" in d:
        late = f", output {num(d['delay_samples'])} samples late" if d.get("delay_samples") else ""
        L.append(f"  sampled at Ts = {num(d['Ts'], 's')}{late}: {iv(d['beta0_window_sampled'])}")
    if "per_axis_window" in d:
        L.append(
            f"per-axis gain k (beta0_i = k/B_ii) stable on: {iv(d['per_axis_window'])} rad/s"
            + (f"; sampled: {iv(d['per_axis_window_sampled'])} rad/s" if "per_axis_window_sampled" in d else "")
        )
    if "hint" in d:
        L.append("hint: " + d["hint"])
    if "evaluation" in d:
        e = d["evaluation"]
        L.append(
            f"beta0 = {vec(e['beta0'])}: "
            + {"holds": "STABLE (proved)", "fails": "UNSTABLE (proved)"}.get(e["status"], "INCONCLUSIVE (not proved)")
            + f", max Re = {num(e['max_real_part'], 'rad/s')}"
        )
        names = list(src.get("axis_names") or [])
        if e.get("margins"):
            m = e["margins"]
            for i, lp in enumerate(m["loops"]):
                who = names[i] if i < len(names) else i
                L.append(
                    f"  actuator {who}: GM {span(lp['gain_margin_lower'], lp['gain_margin_upper'])}, "
                    f"PM {num(lp['phase_margin_deg'], 'deg')}, disk alpha {num(lp['disk_alpha'])}"
                )
            L.append(
                f"  multiloop disk margin alpha = {num(m['multiloop_disk_alpha'])}, "
                f"gains {span(*m['multiloop_disk_gain'])}, phase {num(m['multiloop_disk_phase_deg'], 'deg')}"
            )
        if "sampled" in e:
            sm = e["sampled"]
            late = f", output {num(sm['delay_samples'])} samples late" if sm["delay_samples"] else ""
            word = {"holds": "STABLE (proved)", "fails": "UNSTABLE (proved)"}.get(sm["status"], "INCONCLUSIVE")
            L.append(f"  sampled at Ts = {num(d['Ts'], 's')}{late}: {word}")
            for i, lp in enumerate(sm.get("margins", ())):
                L.append(
                    f"    actuator {names[i] if i < len(names) else i} (up to Nyquist): "
                    f"GM {span(lp['gain_margin_lower'], lp['gain_margin_upper'])}, "
                    f"PM {num(lp['phase_margin_deg'], 'deg')}, delay margin {num(lp['delay_margin_samples'])} samples"
                )
    if "proposal" in d:
        pr = d["proposal"]
        rho = num(pr["sampled_radius"], digits=RHO_DIGITS)
        L.append(
            f"proposal: p = {num(pr['p'], 'rad/s')}, omega0 = {num(pr['omega0'], 'rad/s')}, "
            f"beta0 = {vec(pr['beta0'])} (k = {num(pr['k'], 'rad/s')}); slowest decay "
            f"{num(pr['decay_rate'], 'rad/s')}, max spectral radius {rho}, "
            f"noise peak {num(pr['noise_peak'], _gain_unit(units))}"
        )
        L.append("  " + pr["reason"])
    if "figures" in d:
        L.append("figures: " + ", ".join(d["figures"]))
    return "\n".join(L)


def _rate_proposal(args, prog=None) -> dict:
    """``--propose`` without ``--p``/``--omega0``: design for the rate ``--Ts`` over the working points."""
    from mpadrc.design.validate import default_step
    from mpadrc.linear.proposal import box_points, plant_points, propose_at_rate, working_points

    if args.Ts is None:
        raise InputError("--propose needs --Ts")
    if args.p is not None or args.omega0 is not None:
        raise InputError("give both --p and --omega0 (a proposal at those values) or neither (a design for --Ts)")
    for flag in ("beta0", "plot_dir", "A1", "A0"):
        if getattr(args, flag) is not None:
            raise InputError(f"--{flag.replace('_', '-')} does not apply to a design for --Ts (give --p and --omega0)")
    Ts = parse_positive(args.Ts, "--Ts")
    gm = parse_positive(args.gain_margin, "--gain-margin")
    if gm < 1.0:
        raise InputError(f"--gain-margin must be >= 1, got {args.gain_margin!r}")
    nl = parse_positive(args.noise_limit, "--noise-limit") if args.noise_limit is not None else None
    frac = parse_positive(args.range_fraction, "--range-fraction")
    if args.B is not None:
        _plant_options_need_plant(args)
        if args.q_lo or args.q_hi or args.q:
            raise InputError("--q, --q-lo, --q-hi need --plant")
        B = parse_json_matrix(args.B, "--B")
        B = B.reshape(1, 1) if B.ndim == 0 else B
        if B.ndim != 2 or B.shape[0] != B.shape[1] or B.size == 0:
            raise InputError(f"--B must be a square JSON matrix, got shape {B.shape}")
        from mpadrc.linear import as_linearization

        plants: tuple[Linearization, ...] = (as_linearization(B),)
        source: dict = {"kind": "matrix", "points": 1}
    else:
        plant, options = _named_plant(args)  # a built-in name or FILE.py:FUNCTION, as simulate
        n = plant.n
        if args.q is not None:
            Q = parse_vector(args.q, "--q", n)[None, :]
        elif args.q_lo is not None or args.q_hi is not None:
            if args.q_lo is None or args.q_hi is None:
                raise InputError("give both --q-lo and --q-hi")
            lo, hi = parse_vector(args.q_lo, "--q-lo", n), parse_vector(args.q_hi, "--q-hi", n)
            if np.any(hi < lo):
                raise InputError("--q-hi must be >= --q-lo on every axis")
            Q = box_points(lo, hi)
        else:
            Q = working_points(plant, frac)
        plants = plant_points(plant, Q)
        source = {
            "kind": "plant",
            "plant": args.plant,
            "params": getattr(plant, "params_name", None),
            **options,
            "axis_names": list(plant.axis_names),
            "axis_units": list(plant_units(plant, n)),
            "points": len(Q),
            "box": [Q.min(axis=0).tolist(), Q.max(axis=0).tolist()],
        }
    tau_text = getattr(args, "tau_max", None)
    step_text = getattr(args, "step", None)
    if args.B is not None:
        for flag, val in (
            ("--tau-max", tau_text),
            ("--step", step_text),
            ("--noise-std", getattr(args, "noise_std", None)),
        ):
            if val is not None:
                raise InputError(f"{flag} needs --plant (a nonlinear plant to check the proposal on)")
        tau = step = None
    else:
        tau = _tau_limit(tau_text, plant, n)
        step = None if step_text is None else _per_axis(step_text, "--step", n)
        noise = _noise_level(getattr(args, "noise_std", None), plant, n)
    if prog is not None:
        prog.stage(f"proposal at {len(plants)} working point(s)")
    hold, dstep = default_step(Q.min(axis=0), Q.max(axis=0)) if args.B is None else (None, None)
    vstep = dstep if step is None else step
    if args.B is None and tau is not None and tau["tau_max"] is not None and not np.any(vstep == 0):
        # the validated search (mpadrc.design.propose): the linear rule's design when it passes the nonlinear
        # check, else the fastest candidate that does, else an honest "no valid design"
        from mpadrc.design.propose import propose_validated

        if prog is not None:
            prog.stage("nonlinear check (and search)")
        vp = propose_validated(
            plant,
            Ts,
            points=Q,
            tau_max=tau["tau_max"],
            step=vstep,
            q_hold=hold,
            gain_margin=gm,
            noise_limit=nl,
            noise_std=noise["std"],
            noise_source=noise["source"],
        )
        nlv = vp.validation.as_dict()
        nlv["tau_max_source"] = tau["source"]
        if vp.validated:
            assert vp.proposal is not None  # a validated search has its proposal
            d = vp.proposal.as_dict()
        else:
            d = {
                "p": None,
                "omega0": None,
                "beta0": None,
                "k": None,
                "structure": None,
                "sampled": None,
                "reason": vp.reason,
                "linear_rule": vp.linear.as_dict(),
            }
        d["validated"] = vp.validated
        d["nonlinear"] = nlv
        d["search"] = vp.search_dict()
        return {"Ts": Ts, "source": source, "proposal": d}
    pr = propose_at_rate(plants, Ts=Ts, gain_margin=gm, noise_limit=nl)
    d = pr.as_dict()
    if args.B is None:
        assert tau is not None  # set with the plant (no --B)
        if prog is not None:
            prog.stage("nonlinear check")
        d["nonlinear"] = _nonlinear_check(plant, pr, Q, tau, step, noise)
    else:
        d["nonlinear"] = {"validated": None, "reason": "not run: --B gives no nonlinear plant (use --plant)"}
    return {"Ts": Ts, "source": source, "proposal": d}


def _per_axis(text: str, flag: str, n: int) -> np.ndarray:
    parts = [x for x in text.split(",")]
    if len(parts) == 1:
        return np.full(n, parse_positive(parts[0], flag))
    return parse_vector(text, flag, n)


def _tau_limit(text, plant, n: int) -> dict:
    """``--tau-max`` or the limit of the plant's bundled scenario (same plant and parameter set)."""
    if text is not None:
        v = _per_axis(text, "--tau-max", n)
        if np.any(~(v > 0)):
            raise InputError(f"--tau-max must be > 0 on every axis, got {text!r}")
        return {"tau_max": v, "source": "--tau-max"}
    found = _bundled(plant)
    if found is not None:
        return {
            "tau_max": np.broadcast_to(np.asarray(found[1]["actuator"]["tau_max"], dtype=float), (n,)).copy(),
            "source": f"bundled scenario {found[0]}",
        }
    return {"tau_max": None, "source": "none: the plant has no bundled scenario; give --tau-max"}


def _noise_level(text, plant, n: int) -> dict:
    """``--noise-std`` or the ``[noise] std`` of the plant's bundled scenario (the one ``--tau-max`` defaults
    to); ``std`` None with ``source`` "no noise level given" when there is neither."""
    if text is not None:
        v = parse_vector(text, "--noise-std", None)
        v = np.full(n, float(v[0])) if v.size == 1 else parse_vector(text, "--noise-std", n)
        if np.any(v < 0):
            raise InputError(f"--noise-std must be >= 0 on every axis, got {text!r}")
        return {"std": v, "source": "--noise-std"}
    found = _bundled(plant)
    if found is not None and "std" in (found[1].get("noise") or {}):
        std = np.broadcast_to(np.asarray(found[1]["noise"]["std"], dtype=float), (n,)).copy()
        return {"std": std, "source": f"bundled scenario {found[0]}"}
    return {"std": None, "source": "no noise level given"}


def _bundled(plant):
    """``(file name, document)`` of the bundled scenario of the same plant and parameter set, or None."""
    import tomllib
    from importlib import resources

    for f in sorted(resources.files("mpadrc.analysis").iterdir(), key=lambda x: x.name):
        if not f.name.endswith(".toml"):
            continue
        doc = tomllib.loads(f.read_text())
        pl, act = doc.get("plant") or {}, doc.get("actuator") or {}
        if (
            pl.get("name") == getattr(plant, "name", None)
            and pl.get("params") == getattr(plant, "params_name", None)
            and "tau_max" in act
        ):
            return f.name, doc
    return None


def _nonlinear_check(plant, pr, Q, tau: dict, step, noise: dict) -> dict:
    """:func:`mpadrc.design.validate.validate_nonlinear` of the proposal, from rest at the box's centre."""
    from mpadrc.design.validate import default_step, validate_nonlinear

    if tau["tau_max"] is None:
        return {"validated": None, "reason": f"not run: no actuator limit ({tau['source']})"}
    hold, dstep = default_step(Q.min(axis=0), Q.max(axis=0))
    if step is None:
        if np.any(dstep == 0):
            return {"validated": None, "reason": "not run: the box has zero width on an axis; give --step"}
        step = dstep
    v = validate_nonlinear(
        plant,
        pr.controller(),
        pr.Ts,
        q_hold=hold,
        step=step,
        tau_max=tau["tau_max"],
        decay_rate=pr.decay_rate,
        noise_std=noise["std"],
        noise_source=noise["source"],
    )
    out = v.as_dict()
    out["tau_max_source"] = tau["source"]
    return out


def _rate_table(d: dict) -> str:
    pr = d["proposal"]
    s = pr["sampled"]
    if pr.get("validated") is False:
        return "\n".join(
            [
                f"MP-ADRC for Ts = {num(d['Ts'], 's')} over {d['source']['points']} point(s): NO VALID DESIGN",
                "  " + pr["reason"],
                "  linear rule's design, " + _nonlinear_line(pr["nonlinear"], d["source"].get("axis_units")),
            ]
        )
    units = d["source"].get("axis_units") or ["rad"] * len(pr["beta0"])
    unit, effort = units_text(units)
    if "/" in unit:
        gain = f"{num(pr['noise_gain'])} rms per unit rms of sensor noise {_gain_unit(units)}"
    else:
        gain = f"{num(pr['noise_gain'], effort)} rms per {unit} rms of sensor noise"
    b0 = pr["beta0"]
    b0txt = vec(b0) if not isinstance(b0[0], list) else "[" + ", ".join(vec(r) for r in b0) + "] (decoupled: k B^-1)"
    return "\n".join(
        [
            f"MP-ADRC designed for Ts = {num(d['Ts'], 's')} over {d['source']['points']} point(s):",
            f"  p = {num(pr['p'], 'rad/s')}, omega0 = {num(pr['omega0'], 'rad/s')} (omega0 Ts = "
            f"{num(pr['omega0_Ts'])}), "
            f"beta0 = {b0txt} (k = {num(pr['k'], 'rad/s')})",
            f"  sampled loop: {_STATUS_WORD.get(s.get('status', ''), 'INCONCLUSIVE')}, {s['verdict']}; slowest decay "
            f"{num(s['decay_rate'], 'rad/s')}",
            f"  noise: {gain}",
            "  " + pr["reason"],
            "  " + _nonlinear_line(pr["nonlinear"], units),
        ]
    )


#: The words of a proved / refuted / open sampled-loop verdict in the text output.
_STATUS_WORD = {"holds": "STABLE (proved)", "fails": "UNSTABLE (proved)", "inconclusive": "INCONCLUSIVE (not proved)"}


def _gain_unit(units) -> str:
    """The unit of a noise-to-effort gain as the text prints it: ``N m per rad``, or the mixed plant's
    (:func:`mpadrc.plants.units.gain_unit`) in parentheses."""
    g = gain_unit(units, per=" per ")
    return f"({g})" if g == MIXED_GAIN_UNIT else g


def _nonlinear_line(v: dict, units=None) -> str:
    units = list(units or ["rad"] * len(v.get("q_hold") or [0]))
    efforts = [effort_unit(u) for u in units]
    if v.get("validated") is None:
        return f"nonlinear check: {v['reason']}"
    verdict = "validated" if v["validated"] else "NOT VALIDATED"
    why = "" if v["validated"] else ": " + "; ".join(v["failures"])
    final = [f / e for f, e in zip(v["final_error"], v["initial_error"], strict=True)]
    noise = (
        f"noise {vec(v['noise_std'], units)} ({v['noise_source']}): at the limit "
        f"{vec(v['noise_tail_saturated_fraction'])} of the last fifth"
        if v["noise_std"] is not None
        else f"noise: {v['noise_source']}"
    )
    return (
        f"nonlinear check ({verdict}{why}): from rest at "
        f"{vec(v['q_hold'], units)}, step {vec(v['step'], units)}, "
        f"tau_max {vec(v['tau_max'], efforts)} ({v['tau_max_source']}): max|e|/|e(0)| = "
        f"{vec(v['swing'])} (bound {num(v['swing_factor'])}), overshoot {vec(v['overshoot'])} (bound "
        f"{num(v['overshoot_max'])}), final |e|/|e(0)| = {vec(final)} (bound {num(v['settle_fraction'])}), "
        f"at the limit {vec(v['saturated_fraction'])} of the run (bound {num(v['saturation_max'])}); {noise}; "
        f"after {num(v['duration'], 's')}"
        + (" (run cut at the period cap: not settled may mean not yet)" if v.get("truncated") else "")
    )


def run(args) -> int:
    """Run ``mpadrc tune``; returns 0 (bad input raises ValueError -> exit 2)."""
    from mpadrc._progress import Progress

    wanted = getattr(args, "progress", True)
    if args.propose and args.p is None and args.omega0 is None:
        # proposal (+ nonlinear check); drawn on a terminal only (stderr stays the one error line)
        with Progress(1 if args.B is not None else 2, phase="tune", enabled=wanted, log=False) as prog:
            rate = _clean(_rate_proposal(args, prog))
            prog.finish()
        print(json.dumps(rate, allow_nan=False) if args.json else _rate_table(rate))
        return 0
    if args.p is None or args.omega0 is None:
        raise InputError("--p and --omega0 are required (or --propose --Ts TS to design them)")
    plot_dir = _check_plot_dir(args.plot_dir) if args.plot_dir is not None else None
    inp = _inputs(args)
    # stages counted from the arguments: windows, margins (with --beta0), proposal, figures
    figures = FIGURE_STAGES + (inp["Ts"] is not None)  # the sampled loop's figure with --Ts
    n_stages = 1 + (inp["beta0"] is not None) + bool(args.propose) + (figures if plot_dir is not None else 0)
    with Progress(n_stages, phase="tune", enabled=wanted and (args.propose or plot_dir is not None), log=False) as prog:
        prog.stage("beta0 windows")
        from mpadrc.controllers import mp_adrc
        from mpadrc.linear import actuator_margins, closed_loop, propose_tuning, sampled_loop, stability_window

        P, p, w0, Ts = inp["plant"], inp["p"], inp["omega0"], inp["Ts"]
        lo, hi = inp["b_range"]
        B = np.asarray(P.B)
        if np.any(np.diag(B) == 0):
            raise InputError("--B must have a nonzero diagonal (beta0 scales each axis by its diagonal entry)")
        one_sign = bool(np.all(np.diag(B) > 0) or np.all(np.diag(B) < 0))
        # the scalar window: beta0 = sign b I with sign = sign(diag B); a mixed-sign diagonal: both signs tried,
        # the first stable one kept (else +), and win.alternative = "per-axis"
        delay = inp["delay"]
        win = stability_window(P.B, p, w0, A1=P.A1, A0=P.A0, Ts=Ts, scan=(lo, hi), n_grid=241, delay=delay)
        sign = win.sign
        assert sign is not None  # the default (scalar) direction has one sign
        d: dict = {
            "p": p,
            "omega0": w0,
            "Ts": Ts,
            "source": inp["source"],
            "sign": sign,
            "beta0_range": [lo, hi],  # the JSON keeps the signed scalar beta0 = sign * b
            "beta0_window": [[sign * a, sign * b] for a, b in win.intervals],
        }
        if Ts is not None:
            assert win.intervals_sampled is not None  # a window with Ts has its sampled intervals
            d["beta0_window_sampled"] = [[sign * a, sign * b] for a, b in win.intervals_sampled]
            d["delay_samples"] = delay
        wk = None
        per_axis = args.direction == "per-axis" or win.alternative == "per-axis"
        if per_axis or not win.intervals:  # the per-axis window: asked for, the alternative, or for the hint
            wk = stability_window(
                P.B, p, w0, A1=P.A1, A0=P.A0, direction="per-axis", Ts=Ts, scan=(1e-3, 1e9), n_grid=241, delay=delay
            )
        if win.alternative is not None:
            d["alternative"] = win.alternative
        if per_axis:
            assert wk is not None  # computed above whenever per_axis
            d["per_axis_window"] = [list(x) for x in wk.intervals]
            if Ts is not None:
                assert wk.intervals_sampled is not None  # a window with Ts has its sampled intervals
                d["per_axis_window_sampled"] = [list(x) for x in wk.intervals_sampled]
        if not win.intervals:
            d["hint"] = _hint(B, one_sign, wk, args.direction, lo, hi)
        beta0_diag = inp["beta0"]
        if beta0_diag is not None:
            prog.stage("closed loop and margins at beta0")
            ctrl = mp_adrc(p, w0, beta0_diag, n=P.n)
            loop = closed_loop(P, ctrl)
            ev = {
                "beta0": beta0_diag.tolist(),
                "stable": loop.stability.holds,  # true only when proved (ClosedLoop.stability)
                "status": loop.stability.status,
                "stable_estimate": loop.stable,
                "max_real_part": loop.max_real_part,
                "poles": [[z.real, z.imag] for z in loop.poles[:6]],
            }
            if loop.stability.holds:
                ev["margins"] = actuator_margins(P, ctrl, mu_points=60).summary()
            if Ts is not None:  # the sampled loop (with the delay) broken at the plant input, up to Nyquist
                from mpadrc.linear.sampled_frequency import sampled_broken_loop, sampled_margins

                sl = sampled_loop(P, ctrl, Ts=Ts, delay=delay)
                ev["sampled"] = {"stable": sl.stability.holds, "status": sl.stability.status, "delay_samples": delay}
                if sl.stability.holds:
                    ev["sampled"]["margins"] = [
                        {
                            "gain_margin_lower": m.gain_margin_lower,
                            "gain_margin_upper": m.gain_margin_upper,
                            "phase_margin_deg": m.phase_margin_deg,
                            "omega_phase_margin": m.omega_phase_margin,
                            "delay_margin_samples": m.delay_margin_samples,
                        }
                        for m in sampled_margins(sampled_broken_loop(P, ctrl, Ts=Ts, delay=delay))
                    ]
            d["evaluation"] = ev
        if args.propose:
            prog.stage("proposal")
            pr = propose_tuning(P, Ts=Ts, gain_margin=inp["gain_margin"], noise_limit=inp["noise_limit"])
            d["proposal"] = pr.as_dict()
        if plot_dir is not None:
            if beta0_diag is None:
                if win.intervals:
                    a, b = max(win.intervals, key=lambda x: x[1] / x[0])
                    beta0_diag = sign * math.sqrt(a * b) * np.ones(P.n)
                else:
                    beta0_diag = sign * math.sqrt(lo * hi) * np.ones(P.n)
            d["figures"] = _figures(inp, plot_dir, beta0_diag, win, prog)
            d["figures_beta0"] = np.asarray(beta0_diag).tolist()
        prog.finish()
    d = _clean(d)
    if args.json:
        print(json.dumps(d, allow_nan=False))
    else:
        print(_table(d))
    return 0
