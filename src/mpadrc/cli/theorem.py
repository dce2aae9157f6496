"""``mpadrc theorem``: Theorem 1 condition by condition, Gershgorin, and the exact (and sampled) verdict.

Examples
--------
``mpadrc theorem --B '[[1352,0,0],[0,1407,0],[0,0,34914]]' --p 80 --omega0 3e4 --beta0 5000``
``mpadrc theorem --plant two-link-arm --q 0,0 --p 160 --omega0 3000 --beta0 [148.9,5.247] --Ts 1e-4 --json``
``mpadrc theorem --plant two-link-arm --q 0.3,-0.2 --p 80 --omega0 3e4 --beta0 5 --window``
``mpadrc theorem --B '[[1400]]' --p 80 --omega0 3e4 --beta0 10 --Ts 1e-5 --delay 0.5``
``mpadrc theorem --B-lo '[[950,0],[0,1400]]' --B-hi '[[1050,40],[40,1600]]' --p 80 --omega0 3e4 --beta0 1``

With ``--B-lo`` and ``--B-hi`` (JSON matrices or ``@FILE.json``) the plant is a *set* of B, every B between
them entrywise, certified by :func:`mpadrc.linear.bset.certify_set` (``--M0``, ``--M1``: norm bounds of A0,
A1; default 0): the verdict (holds with its margin / fails with the counterexample B / inconclusive with the
reason) and what it covers.

The ``corrected`` block is the corrected Theorem 1 (:func:`mpadrc.linear.corrected_theorem1`):
eigenvalues and Gershgorin discs of B beta0 against the stability region K(p, omega0) (with ``--Ts``
also the sampled region), the small-gain condition for A1, A0, the region's real window and the
scale margins.

Without ``--omega`` or ``--c0``, c0 = H(0) = 1 (the steady-state gain of the
ESO, Eq. 48-49; see docs/theorem1.md).  With ``--plant NAME|FILE.py:FUNCTION
[--params SET] [--variant V]`` (the resolver of ``mpadrc simulate`` and
``mpadrc tune``, :func:`mpadrc.config.plant_spec.plant_from_spec`; ``--variant``
is passed as the plant's ``variant`` option) A1, A0
and B come from that plant's linearization at the hold point ``(q, qd = 0)``
(unless ``--A1`` / ``--A0`` are given), ``--q`` in the plant's axes' units defaulting
to the centre of the plant's working range (rest, zeros, for the built-in plants, whose ranges are symmetric); a
point outside the range is analysed and said to be outside; with ``--B`` they default to zero.  ``--window``
adds the exact stability window in a scalar beta0
(:func:`mpadrc.linear.stability_window`), printed signed (``sign`` times the
scale b); for a diagonal of B of both signs both signs are tried
and the per-axis window is added.  The exit code is 0 whether or not the
theorem holds; bad input exits 2 with one line.

``--delay D`` (samples, real >= 0, needs ``--Ts``): the sampled-data loop is the one whose output, computed
from the sample at ``t_k``, is applied from ``t_k + D Ts`` (:func:`mpadrc.linear.sampled_loop`, ``delay=``);
the ``sampled`` block then reports that loop (``delay_samples``, ``delay_s``) and its delay margin at ``--Ts``
(``delay_margin``: :func:`mpadrc.linear.max_stable_delay` in samples and s, the proved verdict just below
its edge, and the continuous common delay margin :func:`mpadrc.linear.common_delay_margin`).  The corrected
block's sampled region is the undelayed one.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from mpadrc.cli._format import num, span, vec
from mpadrc.cli._parse import parse_float, parse_json_matrix, parse_positive, parse_vector
from mpadrc.errors import InputError

__all__ = ["add_parser", "run"]

#: grid points of the ``--window`` scan (its value before the windows were merged into one function)
WINDOW_GRID = 481


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``theorem`` on the ``mpadrc`` subparsers."""
    p = subparsers.add_parser(
        "theorem",
        help="check Theorem 1 for a B and MP-ADRC gains, with the exact closed-loop verdict",
        description="Every condition of Theorem 1 (signs restored), the Gershgorin discs of c0 B beta0, "
        "the exact closed-loop poles of MP-ADRC on x'' = -A1 x' - A0 x + G + B tau (Eq. 21), the roots of "
        "P(s) (Eq. 54-57) and, with --Ts, the sampled-data loop.",
    )
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--B", help="input matrix B as a JSON n x n matrix")
    src.add_argument(
        "--plant", help="a plant: a registered NAME (mpadrc.plants.available()) or FILE.py:FUNCTION; linearized at --q"
    )
    src.add_argument(
        "--B-lo",
        dest="B_lo",
        help="a set of B: entrywise lower bound (JSON n x n or @FILE.json), "
        "with --B-hi; certified by mpadrc.linear.bset.certify_set (--M0, --M1 bound A0, A1 in norm)",
    )
    p.add_argument("--B-hi", dest="B_hi", help="a set of B: entrywise upper bound (with --B-lo)")
    p.add_argument("--max-cells", dest="max_cells", help="with --B-lo/--B-hi: boxes examined at most (default 2000)")
    p.add_argument("--params", help="parameter set of --plant")
    p.add_argument(
        "--q",
        help="operating point q of --plant, one coordinate per axis in the axes' units (comma-separated, JSON list "
        "or @FILE.json); default the centre of the plant's working range",
    )
    p.add_argument("--variant", help="plant option of --plant: its model variant, for a plant that offers several")
    p.add_argument("--p", required=True, help="filter pole p > 0, rad/s (Eq. 26)")
    p.add_argument("--omega0", required=True, help="ESO bandwidth omega0 > 0, rad/s (Eq. 39)")
    p.add_argument(
        "--beta0", required=True, help="beta0: a number (times I), a JSON list (diagonal) or a JSON n x n matrix"
    )
    p.add_argument("--A1", help="A1 as a JSON n x n matrix (default: zero, or the plant's)")
    p.add_argument("--A0", help="A0 as a JSON n x n matrix (default: zero, or the plant's)")
    c0g = p.add_mutually_exclusive_group()
    c0g.add_argument("--omega", help="frequency (rad/s) at which c0 = |H(j omega)| (Eq. 49)")
    c0g.add_argument("--c0", help="c0 in (0, 1] directly (default: H(0) = 1)")
    p.add_argument("--kappa", default="10", help="'much greater than' means ratio >= kappa (default 10)")
    p.add_argument("--M0", help="bound M0 > sigma_M(A0) (default sigma_M(A0))")
    p.add_argument("--M1", help="bound M1 > sigma_M(A1) (default sigma_M(A1))")
    p.add_argument("--Mb", help="bound Mb < sigma_m(B) (default sigma_m(B))")
    p.add_argument("--Ts", help="sample period in s: also check the sampled-data loop")
    p.add_argument(
        "--delay",
        help="computational delay of the sampled loop in samples (real >= 0, needs --Ts): the output computed "
        "at t_k is applied from t_k + delay Ts; also reports the delay margin at --Ts",
    )
    p.add_argument(
        "--window",
        action="store_true",
        help="also compute the exact stability window in a scalar beta0 (sign of diag B)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def _clean(x):
    """JSON-safe: non-finite floats become null."""
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if isinstance(x, float | np.floating):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def _inputs(args) -> dict:
    plant_name = getattr(args, "plant", None)
    for flag in ("params", "variant"):
        if getattr(args, flag, None) is not None and plant_name is None:
            raise InputError(f"--{flag} needs --plant")
    p = parse_positive(args.p, "--p")
    omega0 = parse_positive(args.omega0, "--omega0")
    beta0 = parse_json_matrix(args.beta0, "--beta0")
    A1 = parse_json_matrix(args.A1, "--A1") if args.A1 is not None else None
    A0 = parse_json_matrix(args.A0, "--A0") if args.A0 is not None else None
    source: dict = {}
    if args.B is not None:
        if args.q is not None:
            raise InputError("--q is only meaningful with --plant")
        B = parse_json_matrix(args.B, "--B")
        if B.ndim != 2 or B.shape[0] != B.shape[1] or B.size == 0:
            raise InputError(f"--B must be a square JSON matrix, got shape {B.shape}")
        source = {"kind": "matrix"}
    else:  # --plant (argparse requires one of --B, --plant, --B-lo; --B-lo does not reach here)
        from mpadrc.config.plant_spec import plant_from_spec

        options = {"variant": args.variant} if args.variant is not None else {}
        plant = plant_from_spec(args.plant, args.params, **options)
        n = int(plant.n)
        wr = plant.working_range
        if args.q is not None:
            q, q_source = parse_vector(args.q, "--q", n), "--q"
        else:  # the centre of the working range (rest, zeros, for a range symmetric about 0: the built-ins')
            q = 0.5 * (np.asarray(wr.q_lo, dtype=float) + np.asarray(wr.q_hi, dtype=float))
            q_source = "the centre of the plant's working range"
        inside = bool(np.all((q >= np.asarray(wr.q_lo)) & (q <= np.asarray(wr.q_hi))))
        lin = plant.linearize(q)
        B = np.asarray(lin.B, dtype=float)
        if B.shape != (n, n):
            raise InputError(f"--plant: Theorem 1 needs a square B (one actuator per axis), got shape {B.shape}")
        A1 = np.asarray(lin.A1, dtype=float) if A1 is None else A1
        A0 = np.asarray(lin.A0, dtype=float) if A0 is None else A0
        source = {
            "kind": "plant",
            "plant": plant_name,
            "params": getattr(plant, "params_name", None),
            **options,
            "q": q.tolist(),
            "q_source": q_source,
            "q_in_working_range": inside,
            "qd": [0.0] * n,
            "operating_point": "hold (qdd = 0)",
        }
    n = B.shape[0]
    for name, M in (("--A1", A1), ("--A0", A0)):
        if M is not None and (M.ndim != 2 or M.shape != (n, n)):
            raise InputError(f"{name} must be a {n}x{n} JSON matrix (the size of B), got shape {M.shape}")
    return dict(
        plant=B,
        beta0=beta0,
        p=p,
        omega0=omega0,
        A1=A1,
        A0=A0,
        omega=parse_float(args.omega, "--omega") if args.omega is not None else None,
        c0=parse_positive(args.c0, "--c0") if args.c0 is not None else None,
        kappa=parse_positive(args.kappa, "--kappa"),
        M0=parse_float(args.M0, "--M0") if args.M0 is not None else None,
        M1=parse_float(args.M1, "--M1") if args.M1 is not None else None,
        Mb=parse_float(args.Mb, "--Mb") if args.Mb is not None else None,
        Ts=parse_positive(args.Ts, "--Ts") if args.Ts is not None else None,
        source=source,
    )


def _delay_arg(args) -> float | None:
    """``--delay`` in samples: a finite number >= 0, only with ``--Ts`` (None without it)."""
    text = getattr(args, "delay", None)
    if text is None:
        return None
    if args.Ts is None:
        raise InputError("--delay needs --Ts (the delay is in samples of Ts)")
    d = parse_float(text, "--delay")
    if d < 0:
        raise InputError(f"--delay must be >= 0 (samples), got {text!r}")
    return d


def _delayed_block(t, Ts: float, delay: float) -> dict:
    """The ``sampled`` block of the loop delayed by ``delay`` samples, with its delay margin at ``Ts``
    (:func:`mpadrc.linear.sampled.delay_margin_summary`)."""
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear import as_linearization, sampled_loop
    from mpadrc.linear.sampled import delay_margin_summary

    lin = as_linearization(t.B, A1=t.A1, A0=t.A0)
    ctrl = mp_adrc(t.p, t.omega0, t.beta0, n=lin.n)
    loop = sampled_loop(lin, ctrl, Ts=Ts, delay=delay)
    margin = delay_margin_summary(lin, ctrl, Ts=Ts)
    return {
        "Ts": Ts,
        "delay_samples": delay,
        "delay_s": loop.delay_s,
        "stable": loop.stability.holds,
        "status": loop.stability.status,
        "decision": loop.stability.as_dict(),
        "stable_estimate": loop.stable,
        "spectral_radius": loop.spectral_radius,
        "n_states": int(loop.A.shape[0]),
        "delay_margin": margin,
    }


def _fmt(x) -> str:
    """A number of the text output: 4 significant digits (:func:`mpadrc.cli._format.num`)."""
    return num(x)


def _cx(re: float, im: float, unit: str = "") -> str:
    """A complex number ``re+imj`` to 4 significant digits each, then ``unit``."""
    body = f"{num(re)}{'-' if im < 0 else '+'}{num(abs(im))}j"
    return f"{body} {unit}" if unit else body


def _verdict(d: dict) -> str:
    """A decision's JSON (:meth:`mpadrc.linear.Decision.as_dict`) as text: ``holds (margin ...)``, ``FAILS
    (witness)`` or ``inconclusive (reason)``."""
    if d["status"] == "holds":
        m = d.get("margin")
        return "holds" + (f" (proved margin {_fmt(m)} {d.get('margin_unit', '')})" if m is not None else "")
    if d["status"] == "fails":
        w = d.get("witness", {})
        ev = _find(w, "eigenvalue")
        if ev is not None:
            ev_re, ev_im = ev  # a complex witness value is [re, im] in JSON
            shown = f"eigenvalue {_cx(ev_re, ev_im, 'rad/s')}"
        else:
            shown = d.get("reason", "")
        return f"FAILS ({shown})" if shown else "FAILS"
    return f"inconclusive ({d.get('reason', '')})"


def _find(w, key):
    """The first value under ``key`` in the nested witness ``w`` (None if absent)."""
    if isinstance(w, dict):
        if key in w:
            return w[key]
        for v in w.values():
            r = _find(v, key)
            if r is not None:
                return r
    return None


def _intervals(pairs, unit: str = "") -> str:
    """Intervals ``(a .. b), (c .. d) unit``, or ``none``."""
    if not pairs:
        return "none"
    body = ", ".join(f"({span(a, b)})" for a, b in pairs)
    return f"{body} {unit}" if unit else body


def _status_word(decision: dict, yes: str, no: str) -> str:
    """``yes`` (proved, with the margin), ``no`` (refuted) or ``INCONCLUSIVE`` (with the reason) for a decision."""
    if decision["status"] == "holds":
        m = decision.get("margin")
        return yes + ("" if m is None else f" (proved; margin {m:.3g} {decision.get('margin_unit', '')})".rstrip())
    if decision["status"] == "fails":
        return no + " (proved)"
    return f"INCONCLUSIVE ({decision.get('reason', '')}; {decision.get('estimate', '')})"


#: digits of the sampled loop's spectral radius: 4 would print 0.999986 as 1 and hide how close to the unit
#: circle (and instability) the loop is
RHO_DIGITS = 7


def _delay_margin_line(m: dict) -> str:
    """The delay margin of the sampled loop (:meth:`mpadrc.linear.sampled.DelayLimit.as_dict`) as one line."""
    cont = m.get("continuous_s")
    tail = f"; continuous loop, common delay margin {num(cont, 's')}" if cont is not None else ""
    if not m["scanned"]:
        est = m["estimate_samples"]
        guess = f"about {num(est)} samples (continuous margin less one sample)" if est is not None else "unknown"
        return f"delay margin at this Ts: not scanned ({m['reason']}): {guess}" + tail
    if m["delay_max_samples"] is None:
        return "delay margin: none (the undelayed sampled loop is not stable)" + tail
    reach = "at least " if m["reaches_d_hi"] else ""
    below = m["below"]
    proof = f"at {num(m['d_below'])} samples: {_status_word(below, 'stable', 'UNSTABLE')}" if below else ""
    more = f"; {len(m['transitions'])} transitions up to {num(m['d_hi'])} samples" if len(m["transitions"]) > 1 else ""
    return (
        f"delay margin at this Ts: {reach}{num(m['delay_max_samples'])} samples = {num(m['delay_max_s'], 's')} "
        f"(floating point; {proof}){more}{tail}"
    )


def _table(d: dict) -> str:
    L = []
    L.append(
        f"MP-ADRC, Theorem 1: n = {d['n']}, p = {num(d['p'], 'rad/s')}, omega0 = {num(d['omega0'], 'rad/s')}, "
        f"c0 = {num(d['c0'])} ({d['c0_source']}), kappa = {_fmt(d['kappa'])}"
    )
    src = d["source"]
    where = ""
    if src["kind"] == "plant":
        label = ", ".join(x for x in (src["params"], src.get("variant")) if x)
        where = f" {src['plant']}" + (f" ({label})" if label else "") + f" q = {src['q']}"
        where += f" ({src['q_source']})" if src.get("q_source") != "--q" else ""
        where += "   (outside the plant's working range)" if src.get("q_in_working_range") is False else ""
    L.append(f"source: {src['kind']}{where}")
    L.append("")
    L.append(f"{'condition':<28} {'lhs':>12} {'rel':>3} {'rhs':>12} {'ratio':>12}  holds")
    for c in d["conditions"]:
        L.append(
            f"{c['id']:<28} {_fmt(c['lhs']):>12} {c['relation']:>3} {_fmt(c['rhs']):>12} "
            f"{_fmt(c['ratio']):>12}  {'yes' if c['holds'] else 'NO'}"
        )
    L.append(f"Theorem 1 holds: {'yes' if d['theorem_holds'] else 'no'}")
    L.append("")
    L.append("assumptions (reported, not part of the verdict):")
    for c in d["assumptions"]:
        L.append(f"  {c['id']:<10} {c['text']}: {_fmt(c['lhs'])} vs {_fmt(c['rhs'])} {'yes' if c['holds'] else 'NO'}")
    L.append("")
    ev = ", ".join(_cx(re, im) for re, im in d["eigenvalues_c0Bbeta0"])
    L.append(f"eig(c0 B beta0): {ev} rad/s")
    g = d["gershgorin"]
    L.append(
        f"Gershgorin rows: centres {vec(g['row_centers'], 'rad/s')}, "
        f"radii {vec(g['row_radii'], 'rad/s')}, margin {num(g['row_margin'], 'rad/s')}"
    )
    L.append(
        f"Gershgorin cols: centres {vec(g['col_centers'], 'rad/s')}, "
        f"radii {vec(g['col_radii'], 'rad/s')}, margin {num(g['col_margin'], 'rad/s')}"
    )
    L.append("discs in the open RHP (-c0 B beta0 Hurwitz by Gershgorin): " + ("yes" if g["in_open_rhp"] else "no"))
    L.append("")
    e = d["exact"]
    L.append(
        f"exact closed loop ({e['n_states']} states): {_status_word(e['decision'], 'STABLE', 'UNSTABLE')}, "
        f"max Re(pole) = {num(e['max_real_part'], 'rad/s')} "
        f"(error bound {num(e['max_real_part_error_bound'], 'rad/s', digits=2)}, "
        f"residual {num(e['residual'], digits=2)})"
    )
    L.append("  rightmost poles: " + ", ".join(_cx(re, im) for re, im in e["poles"][:4]) + " rad/s")
    L.append("roots of det P(s):")
    for k, m in d["polynomials"].items():
        L.append(
            f"  {k:<6} max Re = {num(m['max_real_part'], 'rad/s'):<16} "
            f"{'stable' if m['stable'] else 'UNSTABLE':<9}"
            f" backward error {num(m['max_backward_error'], digits=2)}  {m['equation']}"
        )
    if "sampled" in d:
        s = d["sampled"]
        delayed = ""
        if "delay_samples" in s:
            delayed = f", output applied {num(s['delay_samples'])} samples ({num(s['delay_s'], 's')}) late"
        L.append(
            f"sampled-data loop at Ts = {num(s['Ts'], 's')}{delayed}: "
            f"{_status_word(s['decision'], 'stable', 'UNSTABLE')}, "
            f"spectral radius {num(s['spectral_radius'], digits=RHO_DIGITS)}"
        )
        if s["decision"].get("covers"):
            L.append(f"  (the proof covers {s['decision']['covers']})")
        if "delay_margin" in s:
            L.append("  " + _delay_margin_line(s["delay_margin"]))
    c = d["corrected"]
    L.append("")
    with_delay = bool(d.get("sampled", {}).get("delay_samples"))
    L.append(
        "Theorem 1, corrected (docs/theorem1.md): loop matrix B beta0 (c0 = H(0) = 1), region K(p, omega0)"
        + (" -- of the continuous loop, without the --delay" if with_delay else "")
    )
    L.append(f"  real window of K: {_intervals(c['real_window'], 'rad/s')} (inner edges: proved inside K)")
    dec = c["decisions"]
    L.append(f"  eigenvalues in K (exact for A1 = A0 = 0): {_verdict(dec['eigenvalues'])}")
    L.append(
        f"  Gershgorin discs in K, rows or columns: {_verdict(dec['discs'])} "
        f"(rows {'yes' if c['rows_in_region'] else 'no'}, columns {'yes' if c['cols_in_region'] else 'no'})"
    )
    sg = c["small_gain"]
    if sg["perturbation_norm"] == 0:
        gain = "void (A1 = A0 = 0)"
    elif sg["gain_ET_upper"] is None:
        gain = "n/a (nominal loop not proved stable)"
    else:
        gain = _fmt(sg["gain_ET_upper"])
    L.append(
        f"  small gain ||[A0 A1] T||_inf < 1: {gain} "
        f"(||[A0 A1]|| = {_fmt(sg['perturbation_norm'])}, ||T||_inf = {_fmt(sg['gain_T_upper'])}): "
        f"{_verdict(dec['small_gain'])}"
    )
    sm = c["scale_margin"]
    if sm["eigenvalues"] is not None:
        L.append(
            f"  scale margin: B beta0 may be scaled by t in ({span(*sm['eigenvalues'])}) (eigenvalues)"
            + (f", ({span(*sm['discs'])}) (discs)" if sm["discs"] else "")
        )
    else:
        adm = _intervals(sm["admissible_eigenvalue_scales"])
        L.append(f"  outside K: scales t that would put every eigenvalue of t B beta0 in K: {adm}")
    meaning = {
        "holds": "proved: the loop is stable",
        "fails": "its conditions are refuted; a sufficient condition only, so this says nothing against "
        "stability (see the exact closed loop above)",
        "inconclusive": "neither proved nor refuted",
    }[c["status"]]
    L.append(f"  corrected Theorem 1 holds: {'yes' if c['holds'] else 'no'} (status: {c['status']}: {meaning})")
    if "sampled" in c:
        s = c["sampled"]
        win = _intervals(s["real_window"], "rad/s")
        est = s["estimate"]
        L.append(
            f"  sampled region K(p, omega0, Ts = {num(s['Ts'], 's')}{', no delay' if with_delay else ''}): real window "
            f"{win} (numerical); "
            f"{s['status']} (not proved: built with expm); floating-point estimate: eigenvalues in it "
            f"{'yes' if est['eigenvalues_in_region'] else 'NO'}, discs {'yes' if est['discs_in_region'] else 'no'}"
            + (f"; {s['holds_note']}" if s["holds_note"] else "")
        )
    if "window" in d:
        w = d["window"]
        iv = ", ".join(f"[{span(a, b)}]" for a, b in w["intervals"]) or "none"
        L.append(f"exact stability window in scalar beta0 (scan {span(*w['scan'])}): {iv}")
        if "alternative" in w:
            pa = ", ".join(f"[{span(a, b)}]" for a, b in w["per_axis_intervals"]) or "none"
            L.append(f"  diag(B) has both signs: per-axis gain k (beta0_i = k/B_ii) stable on {pa} rad/s")
    return "\n".join(L)


#: options of the single-matrix mode that mean nothing for a set of B
_SET_EXCLUDED = ("params", "q", "variant", "A1", "A0", "omega", "c0", "Mb", "Ts", "delay")


def _run_set(args) -> int:
    """``--B-lo/--B-hi``: the certificate over the interval matrix (:func:`mpadrc.linear.bset.certify_set`)."""
    from mpadrc.linear.bset import certify_set

    if args.B_hi is None:
        raise InputError("--B-lo needs --B-hi")
    for key in _SET_EXCLUDED:
        if getattr(args, key, None) is not None:
            raise InputError(f"--{key} is not used with --B-lo/--B-hi")
    if args.window:
        raise InputError("--window is not used with --B-lo/--B-hi")
    lo = parse_json_matrix(args.B_lo, "--B-lo")
    hi = parse_json_matrix(args.B_hi, "--B-hi")
    for name, M in (("--B-lo", lo), ("--B-hi", hi)):
        if M.ndim != 2 or M.shape[0] != M.shape[1] or M.size == 0:
            raise InputError(f"{name} must be a square JSON matrix, got shape {M.shape}")
    max_cells = 2000
    if args.max_cells is not None:
        mc = parse_positive(args.max_cells, "--max-cells")
        if mc != int(mc) or mc > 10**7:
            raise InputError(f"--max-cells must be a whole number <= 1e7, got {args.max_cells!r}")
        max_cells = int(mc)
    cert = certify_set(
        lo,
        hi,
        parse_positive(args.p, "--p"),
        parse_positive(args.omega0, "--omega0"),
        parse_json_matrix(args.beta0, "--beta0"),
        M0=parse_float(args.M0, "--M0") if args.M0 is not None else 0.0,
        M1=parse_float(args.M1, "--M1") if args.M1 is not None else 0.0,
        max_cells=max_cells,
    )
    d = _clean(cert.as_dict())
    if args.json:
        print(json.dumps(d, allow_nan=False))
        return 0
    dec = cert.decision
    L = [
        f"MP-ADRC, Theorem 1 corrected over a set of B: n = {lo.shape[0]}, p = {num(cert.p, 'rad/s')}, "
        f"omega0 = {num(cert.omega0, 'rad/s')}, M0 = {num(cert.M0)}, M1 = {num(cert.M1)}"
    ]
    if dec.holds:
        L.append(f"verdict: HOLDS, margin {num(dec.margin)} ({dec.margin_unit})")
    elif dec.fails:
        w = dec.witness or {}
        L.append(
            f"verdict: FAILS at a {w.get('where', 'member')}: B = {w.get('B')}, exact loop max Re = "
            f"{num(w.get('loop_max_real_part', w.get('loop_max_real_part_float')), 'rad/s')} (floating point)"
        )
    else:
        L.append(f"verdict: INCONCLUSIVE: {dec.reason}")
    by = ", ".join(f"{k} {v}" for k, v in (cert.proved_by or {}).items()) or "none"
    L.append(f"boxes: {cert.n_cells} (proved by test: {by})")
    L.append(f"covers: {cert.covers}")
    print("\n".join(L))
    return 0


def run(args) -> int:
    """Run ``mpadrc theorem``; returns 0 (bad input raises ValueError -> exit 2)."""
    from mpadrc.linear import corrected_theorem1, stability_window, verdict
    from mpadrc.linear.window import SCAN_RANGE

    if getattr(args, "B_lo", None) is not None:
        return _run_set(args)
    if getattr(args, "B_hi", None) is not None or getattr(args, "max_cells", None) is not None:
        raise InputError("--B-hi and --max-cells need --B-lo")
    inp = _inputs(args)
    delay = _delay_arg(args)
    source = inp.pop("source")
    v = verdict(**inp)
    d = v.as_dict()
    if delay is not None:
        d["sampled"] = _delayed_block(v.theorem, inp["Ts"], delay)
    d["source"] = source
    d["agree"] = v.agree
    t = v.theorem
    d["corrected"] = corrected_theorem1(
        t.B, t.p, t.omega0, t.beta0, A1=t.A1, A0=t.A0, c0=inp["c0"], Ts=inp["Ts"]
    ).as_dict()
    if args.window:
        # beta0 = sign b I, sign = sign(diag B) (both tried on a diagonal of both signs); printed signed, as before
        w = stability_window(t.B, t.p, t.omega0, A1=t.A1, A0=t.A0, n_grid=WINDOW_GRID)
        sign = w.sign
        assert sign is not None  # the default (scalar) direction has one sign
        d["window"] = {
            "intervals": [[sign * a, sign * b] for a, b in w.intervals],
            "scan": list(SCAN_RANGE),
            "sign": sign,
        }
        if w.alternative == "per-axis":  # no scalar sign follows Assumption 3: the per-axis gain k, beta0_i = k/B_ii
            wk = stability_window(t.B, t.p, t.omega0, A1=t.A1, A0=t.A0, direction="per-axis", n_grid=WINDOW_GRID)
            d["window"]["alternative"] = "per-axis"
            d["window"]["per_axis_intervals"] = [list(iv) for iv in wk.intervals]
    d = _clean(d)
    if args.json:
        print(json.dumps(d, allow_nan=False))
    else:
        print(_table(d))
    return 0
