"""Section 8, the paper's claims: each claim, the explicit criterion the workbench applies, the computed evidence
and the verdict (holds / does not hold / holds only with another tuning), with a link to the evidence.

Claims are taken from Sec. 5.3 (Theorem 1 and the text before it), Table 2 and Sec. 7-8.  A verdict is
"holds only with another tuning" when the criterion fails for Table 2's MP-ADRC but passes for another
MP-ADRC entry of the study; "not evaluated" when the study lacks the runs a criterion needs.
"""

from __future__ import annotations

from mpadrc.report.results import SectionResult, Table, fmt
from mpadrc.report.sections.common import entry_type
from mpadrc.report.sections.common import tunings as all_tunings

__all__ = ["compute", "HOLDS", "FAILS", "OTHER", "NOT_EVALUATED"]

HOLDS, FAILS, OTHER, NOT_EVALUATED = "holds", "does not hold", "holds only with another tuning", "not evaluated"


def _axes(v) -> str:
    return "(" + ", ".join(fmt(x, 3) for x in v) + ")"


def compute(study, cfg, ctx, sections: dict, progress=None) -> SectionResult:
    th = sections["theorem"].data["summary"]
    cl = sections["closed_loop"].data["summary"]
    sims = sections["simulations"]
    runs = sims.data["runs"]
    scen_names = [s.name for s in study.scenarios]
    tunings = [t.entry for t in all_tunings(study.scenarios[0], cfg, ctx)]
    table2 = tunings[0]
    ratio = cfg.get("claims", "similar_tracking_ratio")
    sat_max = cfg.get("claims", "saturation_max")
    rob = cfg.get("claims", "robustness_ratio")
    sim_entries = list(sims.data["entries"])
    s0 = study.scenarios[0]
    pds = sorted((e for e in sim_entries if entry_type(s0, e) == "pd"),
                 key=lambda e: float(s0.controllers[e]["tau_d"]))
    mps = [e for e in sim_entries if entry_type(s0, e) == "mp-adrc"]
    mp_table2 = table2 if table2 in mps else (mps[0] if mps else None)
    alternatives = [e for e in mps if e != mp_table2]
    link = {k: sections[k].anchor for k in sections}
    rows = []

    def add(cid, claim, source, criterion, evidence, verdict, section):
        rows.append((cid, claim, source, criterion, evidence, verdict, f"#{link[section]}"))

    # C1: the conditions are met by Table 2 on the wing
    ok = all(th[(s, table2)]["theorem_holds_everywhere"] for s in scen_names)
    ev = "; ".join(f"{s}: {'all hold' if th[(s, table2)]['theorem_holds_everywhere'] else 'some fail'} on "
                   f"{th[(s, table2)]['n_points']} points" for s in scen_names)
    add("C1", "Theorem 1's conditions are met for the wing with the Table 2 gains", "Sec. 5.3, Theorem 1; Table 2",
        f"every condition holds (ratio >= kappa = {cfg.get('study', 'kappa'):g}) at q0, over the envelope, along the "
        "trajectory and over the Table 1 box, on every wing", ev, HOLDS if ok else FAILS, "theorem")

    # C2: conditions => asymptotic stability
    counter = [(s, e) for (s, e), v in th.items() if v["theorem_holds_everywhere"] and not v["stable_everywhere"]]
    consistent = [(s, e) for (s, e), v in th.items() if v["theorem_holds_everywhere"] and v["stable_everywhere"]]
    ev = "; ".join(f"{s} {e}: conditions hold, exact loop unstable (worst max Re = "
                   f"{fmt(th[(s, e)]['worst_max_real'])} rad/s)" for s, e in counter) or "no counterexample"
    if consistent:
        ev += "; consistent: " + ", ".join(f"{s} {e}" for s, e in consistent)
    add("C2", "When the conditions hold, the closed loop is asymptotically stable", "Sec. 5.3, text before Eq. (58) "
        "and Theorem 1", "at every point where all conditions hold, every pole of the exact linear loop (plant Eq. 21 "
        "+ MP-ADRC realization, H(s) not replaced by c0) has Re < 0", ev, FAILS if counter else HOLDS, "closed_loop")

    # C3: error reduced by increasing ||c0 B beta0||
    win = sections["closed_loop"].table("closed_loop_window")
    first_beta = cfg.get("closed_loop", "window_beta_deg")[0]
    bounded = []
    for r in win.rows:
        if r[1] == first_beta:
            bounded.append((r[0], r[5]))
    fails = [(s, u) for s, u in bounded if u is None or u < 1e8 * 0.999]
    ev = "; ".join(f"{s}: stable only for beta0 < {fmt(u)}" if u is not None else f"{s}: no stable scalar beta0"
                   for s, u in fails) or "window unbounded above"
    add("C3", "The tracking error's residual set shrinks as ||c0 B beta0|| grows", "Theorem 1 (conclusion)",
        "the exact loop stays stable for every scalar beta0 above some value (window unbounded above, scanned to "
        f"1e8) at q = (0, {first_beta:g} deg, 0)", ev, FAILS if fails else HOLDS, "closed_loop")

    # C4: Table 2 tuning works on the wing
    def works(entry):
        out, why = True, []
        for s in scen_names:
            c = cl.get((s, entry))
            r = runs.get((s, entry))
            if c is None or r is None:
                return None, "not analysed and simulated"
            sat = r.summary["saturation_fraction"]
            ok_s = c["exact_stable"] and c["sampled_stable"] and not r.summary["diverged"] and sat <= sat_max
            out &= ok_s
            why.append(f"{s}: exact max Re {fmt(c['max_real'])}, sampled radius {fmt(c['spectral_radius'], 6)}, "
                       f"nonlinear saturation {100 * sat:.1f} %, worst RMS error "
                       f"{fmt(max(r.summary['rms_error']), 3)} rad")
        return out, "; ".join(why)

    crit4 = (f"at q0 the exact loop and the sampled loop at the scenario's Ts are stable, and the nonlinear run "
             f"neither diverges nor saturates more than {100 * sat_max:g} % of the periods, on every wing")
    ok, ev = works(table2)
    verdict = HOLDS if ok else FAILS
    if ok is None:
        verdict = NOT_EVALUATED
    elif not ok:
        for alt in [t for t in tunings if t != table2]:
            ok_alt, ev_alt = works(alt)
            ev += f" | {alt}: {ev_alt}"
            if ok_alt:
                verdict = OTHER
    add("C4", "The Table 2 MP-ADRC gains control the wing (Simulations 1 and 2)", "Table 2; Sec. 7", crit4, ev,
        verdict, "simulations")

    # C5/C6: similar tracking and less noisy control than the PD at the smallest tau_d; C7: at the next tau_d
    def compare(mp, pd, what):
        good, why = True, []
        for s in scen_names:
            a, b = runs[(s, mp)].summary, runs[(s, pd)].summary
            if what == "tracking":
                ok_s = all(x <= ratio * y for x, y in zip(a["rms_error"], b["rms_error"], strict=True))
                why.append(f"{s}: RMS error {_axes(a['rms_error'])} vs {_axes(b['rms_error'])} rad")
            else:
                ok_s = all(x < y for x, y in zip(a["control_noise"], b["control_noise"], strict=True))
                why.append(f"{s}: control noise {_axes(a['control_noise'])} vs {_axes(b['control_noise'])} N m")
            good &= ok_s and not a["diverged"]
        return good, "; ".join(why)

    pd_first = pds[0] if pds else None
    pd_next = pds[1] if len(pds) > 1 else None
    for cid, pd, what, claim, src in (
        ("C5", pd_first, "tracking", "MP-ADRC tracks like the PD with the smallest tau_d",
         "Sec. 7.1 (Figs. 11-14), Sec. 8"),
        ("C6", pd_first, "noise", "MP-ADRC's control signal is less noisy than the PD's with the smallest tau_d",
         "Sec. 7.1 (Figs. 15-16), Sec. 8"),
        ("C7", pd_next, "noise", "With the next tau_d the PD's control is still noisier than MP-ADRC's",
         "Sec. 7.2 (last paragraphs)"),
    ):
        crit = (f"on every wing and every axis: RMS error of MP-ADRC <= {ratio:g} x the PD's" if what == "tracking"
                else "on every wing and every axis: control noise of MP-ADRC < the PD's")
        crit += f", MP-ADRC run not diverged (PD: {pd})"
        if pd is None or mp_table2 is None:
            add(cid, claim, src, crit, "the study has no such runs", NOT_EVALUATED, "simulations")
            continue
        ok, ev = compare(mp_table2, pd, what)
        verdict = HOLDS if ok else FAILS
        if not ok:
            for alt in alternatives:
                ok_alt, ev_alt = compare(alt, pd, what)
                ev += f" | {alt}: {ev_alt}"
                if ok_alt:
                    verdict = OTHER
        add(cid, claim, src, crit, ev, verdict, "simulations")

    # C8: PD degrades as tau_d grows
    if len(pds) >= 2:
        ok, why = True, []
        for s in scen_names:
            errs = [runs[(s, pd)].summary["rms_error"] for pd in pds]
            mono = all(all(b > a for a, b in zip(e1, e2, strict=True)) for e1, e2 in zip(errs, errs[1:], strict=False))
            ok &= mono
            why.append(f"{s}: worst-axis RMS error " + " -> ".join(fmt(max(e), 3) for e in errs) + " rad")
        add("C8", "The PD's tracking degrades as tau_d grows", "Sec. 7.1 (Figs. 17-20), Sec. 8",
            "on every wing the RMS error of every axis increases strictly along tau_d = "
            + ", ".join(f"{s0.controllers[p]['tau_d']:g}" for p in pds), "; ".join(why), HOLDS if ok else FAILS,
            "simulations")

    # C9, C10: robustness to the Table 1 change
    if len(scen_names) >= 2:
        s1, s2 = scen_names[0], scen_names[1]

        def robust(entry):
            a, b = runs[(s1, entry)].summary, runs[(s2, entry)].summary
            ok_r = (not b["diverged"] and b["saturation_fraction"] <= sat_max and
                    all(y <= rob * x for x, y in zip(a["rms_error"], b["rms_error"], strict=True)))
            return ok_r, (f"{entry}: RMS error {_axes(a['rms_error'])} -> {_axes(b['rms_error'])} rad, saturation "
                          f"{100 * a['saturation_fraction']:.1f} % -> {100 * b['saturation_fraction']:.1f} %")

        crit = (f"with the same gains, the {s2} run neither diverges nor saturates more than {100 * sat_max:g} % of "
                f"the periods, and its RMS error is within {rob:g} x the {s1} run's on every axis")
        if mp_table2 is not None:
            ok, ev = robust(mp_table2)
            verdict = HOLDS if ok else FAILS
            if not ok:
                for alt in alternatives:
                    ok_alt, ev_alt = robust(alt)
                    ev += f" | {ev_alt}"
                    if ok_alt:
                        verdict = OTHER
            add("C9", "MP-ADRC is robust to the Table 1 parameter change", "Sec. 7.2, Sec. 8", crit, ev, verdict,
                "simulations")
        if pds:
            ok, ev = robust(pds[0])
            add("C10", f"The PD ({pds[0]}) is robust to the Table 1 parameter change", "Sec. 7.2, Sec. 8", crit, ev,
                HOLDS if ok else FAILS, "simulations")
    table = Table("claims", "The paper's claims, the criterion applied, the computed evidence and the verdict.",
                  ("id", "claim", "paper", "criterion", "evidence", "verdict", "evidence section"), tuple(rows),
                  note=f"Table 2 MP-ADRC = entry {table2!r}; other MP-ADRC entries: "
                       f"{', '.join(alternatives) or 'none'}.")
    counts = {v: sum(1 for r in rows if r[5] == v) for v in (HOLDS, FAILS, OTHER, NOT_EVALUATED)}
    paras = ("Each verdict below is decided by the criterion in its row, evaluated on the numbers of the linked "
             "section; thresholds come from the study file's [claims] table. Counts: "
             + ", ".join(f"{v}: {n}" for v, n in counts.items() if n) + ".",)
    return SectionResult(8, "claims", "The paper's claims", paras, (table,), (), data={"counts": counts})
