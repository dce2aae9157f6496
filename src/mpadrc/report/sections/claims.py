"""Section 8, the paper's claims: each claim, the explicit criterion the workbench applies, the computed evidence
and the verdict, with a link to the evidence.

Claims are taken from Sec. 5.3 (Theorem 1 and the text before it), Table 2 and Sec. 7-8.  The verdicts and their
criteria (:data:`VERDICTS`, shown in the report as a legend):

* "holds" / "does not hold": the criterion passes / fails for what the claim is about (Table 2's gains, or the
  method with them);
* "holds only with another tuning": a claim about MP-ADRC the method fails with Table 2's gains but passes with
  another MP-ADRC entry of the study.  A claim about Table 2 itself (C4) is judged on Table 2 alone; what another
  tuning achieves is stated in its own column;
* "not reproduced under the assumptions": the criterion fails, but the verdict rests on a quantity the paper
  shows only in a figure (the noise level, here), which the workbench had to assume; it is not a refutation;
* "not evaluated": the study lacks the runs the criterion needs;
* "not judged (quick mode)": the claim rests on the nonlinear runs, and quick mode's runs (shorter than the
  scenario's start-up transient, without the alternative tunings) cannot support the full criterion; the linear
  claims are judged on the same criteria in both modes (on smaller grids in quick mode).
"""

from __future__ import annotations

from dataclasses import dataclass

from mpadrc.linear.readings import premise_failure
from mpadrc.linear.window import SCAN_RANGE
from mpadrc.report.results import SectionResult, Table, WorkUnits, fmt, handoff
from mpadrc.report.sections.closed_loop import ClosedLoopData
from mpadrc.report.sections.common import entry_type, hold_model
from mpadrc.report.sections.common import tunings as all_tunings
from mpadrc.report.sections.simulations import SimulationsData
from mpadrc.report.sections.theorem import TheoremData

__all__ = ["compute", "plan", "claims_section", "Claim", "VERDICTS", "HOLDS", "FAILS", "OTHER", "NOT_REPRODUCED",
           "NOT_EVALUATED", "NOT_JUDGED_QUICK"]

HOLDS, FAILS, OTHER, NOT_EVALUATED = "holds", "does not hold", "holds only with another tuning", "not evaluated"
NOT_REPRODUCED = "not reproduced under the assumptions"
NOT_JUDGED_QUICK = "not judged (quick mode)"

#: Every verdict and its criterion (the report's legend).
VERDICTS: dict[str, str] = {
    HOLDS: "the claim's criterion passes for what the claim is about (Table 2's gains, or the method with them)",
    FAILS: "the criterion fails, and the failure does not rest on a quantity the workbench had to assume",
    OTHER: "a claim about MP-ADRC the method: the criterion fails with Table 2's gains and passes with another "
           "MP-ADRC entry of the study (a claim about Table 2 itself is judged on Table 2 alone)",
    NOT_REPRODUCED: "the criterion fails, but the verdict rests on a quantity the paper shows only in a figure "
                    "(here the measurement-noise level) and the workbench assumed; a different level could change "
                    "it, so it is not a refutation",
    NOT_EVALUATED: "the study lacks the runs or models the criterion needs",
    NOT_JUDGED_QUICK: "quick mode: the claim rests on the nonlinear runs, which quick mode shortens below the "
                      "start-up transient and runs without the alternative tunings; judged only in the full study",
}

_SIM_CLAIMS = ("C4", "C5", "C6", "C7", "C8", "C9", "C10")


@dataclass(frozen=True)
class Claim:
    """One row of the claims table.

    Attributes
    ----------
    id, claim, source : str
        Its id, the claim in words and where the paper makes it.
    criterion, evidence : str
        The explicit test and the computed numbers it was decided on.
    verdict : str
        One of :data:`VERDICTS`.
    section : str
        Key of the section that holds the evidence.
    other_tuning : str
        What another MP-ADRC tuning achieves on the same criterion ('' when not applicable).
    assumptions : tuple of str
        Assumed quantities the verdict rests on.
    """

    id: str
    claim: str
    source: str
    criterion: str
    evidence: str
    verdict: str
    section: str
    other_tuning: str = ""
    assumptions: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"claim {self.id}: unknown verdict {self.verdict!r}")


COLUMNS = ("id", "claim", "paper", "criterion", "evidence", "verdict", "another tuning", "rests on assumptions",
           "evidence section")


def _axes(v) -> str:
    return "(" + ", ".join(fmt(x, 3) for x in v) + ")"


def compute(study, cfg, ctx, sections: dict, progress=None) -> SectionResult:
    th = handoff(sections["theorem"], TheoremData).summary
    loop = handoff(sections["closed_loop"], ClosedLoopData)
    cl = loop.summary
    sims = handoff(sections["simulations"], SimulationsData)
    runs = sims.runs
    scen_names = [s.name for s in study.scenarios]
    tunings = {t.entry: t for t in all_tunings(study.scenarios[0], cfg, ctx)}
    table2 = next(iter(tunings))
    ratio = cfg.get("claims", "similar_tracking_ratio")
    sat_max = cfg.get("claims", "saturation_max")
    rob = cfg.get("claims", "robustness_ratio")
    sim_entries = list(sims.entries)
    s0 = study.scenarios[0]
    pds_all = sorted((e for e in sim_entries if entry_type(s0, e) == "pd"),
                     key=lambda e: float(s0.controllers[e]["tau_d"]))
    # a PD whose computed torque (Eq. 76) used another model than the nominal one on some wing knows that wing:
    # an upper bound, kept out of the comparisons (C5-C8) and stated apart in C10
    nominal_set = s0.params_name
    ffs = {e: [runs[(s, e)].metrics.feedforward_params for s in scen_names if (s, e) in runs]
           for e in pds_all}
    recorded = any(v is not None for vs in ffs.values() for v in vs)
    pds = [e for e in pds_all if not (recorded and any(v not in (None, nominal_set) for v in ffs[e]))]
    mps = [e for e in sim_entries if entry_type(s0, e) == "mp-adrc"]
    mp_table2 = table2 if table2 in mps else (mps[0] if mps else None)
    alternatives = [e for e in mps if e != mp_table2]
    claims: list[Claim] = []

    # C1: the conditions are met by Table 2 on the wing; the premise "omega0 chosen conveniently" is not
    ok = all(th[(s, table2)].theorem_holds_everywhere for s in scen_names)
    ev = "; ".join(f"{s}: {'all hold' if th[(s, table2)].theorem_holds_everywhere else 'some fail'} on "
                   f"{th[(s, table2)].n_points} points" for s in scen_names)
    t2 = tunings[table2]
    prem = []
    for scen in study.scenarios:
        lin = hold_model(scen)
        pf = premise_failure(lin.B, t2.p, t2.omega0, t2.beta0_value, c0=cfg.get("study", "c0"))
        prem.append(f"{scen.name}: |eig(c0 B beta0)| at q0 = {fmt(pf.factors[0], 3)} to {fmt(pf.factors[-1], 3)} "
                    f"x the upper edge k+ = {fmt(pf.upper_edge, 4)} of the stable real window")
    ev += ("; but the premise Theorem 1 leaves implicit (omega0 'chosen conveniently', i.e. every loop gain below "
           "k+ ~ 0.878 omega0) fails by a factor of hundreds: " + "; ".join(prem))
    claims.append(Claim(
        "C1", "Theorem 1's conditions are met for the wing with the Table 2 gains", "Sec. 5.3, Theorem 1; Table 2",
        f"every condition holds (ratio >= kappa = {cfg.get('study', 'kappa'):g}) at q0, over the envelope, along the "
        "trajectory and over the Table 1 box, on every wing", ev, HOLDS if ok else FAILS, "theorem"))

    # C2: conditions => asymptotic stability
    counter = [(s, e) for (s, e), v in th.items() if v.theorem_holds_everywhere and not v.stable_everywhere]
    consistent = [(s, e) for (s, e), v in th.items() if v.theorem_holds_everywhere and v.stable_everywhere]
    ev = "; ".join(f"{s} {e}: conditions hold, exact loop unstable (worst max Re = "
                   f"{fmt(th[(s, e)].worst_max_real)} rad/s)" for s, e in counter) or "no counterexample"
    if consistent:
        ev += "; consistent: " + ", ".join(f"{s} {e}" for s, e in consistent)
    claims.append(Claim(
        "C2", "When the conditions hold, the closed loop is asymptotically stable", "Sec. 5.3, text before Eq. (58) "
        "and Theorem 1", "at every point where all conditions hold, every pole of the exact linear loop (plant Eq. 21 "
        "+ MP-ADRC realization, H(s) not replaced by c0) has Re < 0", ev, FAILS if counter else HOLDS, "closed_loop"))

    # C3: error reduced by increasing ||c0 B beta0||, at fixed omega0
    first_beta = cfg.get("closed_loop", "window_beta_deg")[0]
    bounded = [(w.scenario, w.upper_edge) for w in loop.windows if w.hold_deg == first_beta]
    scan_hi = SCAN_RANGE[1]  # the windows' scan (closed_loop section): an upper edge below it bounds the window
    scan_text = f"{scan_hi:.0e}".replace("e+0", "e").replace("e+", "e")  # 1e8
    fails = [(s, u) for s, u in bounded if u is None or u < scan_hi * 0.999]
    ev = "; ".join(f"{s}: stable only for beta0 < {fmt(u)}" if u is not None else f"{s}: no stable scalar beta0"
                   for s, u in fails) or "window unbounded above"
    claims.append(Claim(
        "C3", "The tracking error's residual set shrinks as ||c0 B beta0|| grows (at fixed omega0)",
        "Theorem 1 (conclusion)",
        f"at fixed p = {t2.p:g} and omega0 = {t2.omega0:g} (Table 2's), the exact loop stays stable for every scalar "
        f"beta0 above some value (window unbounded above, scanned to {scan_text}) at q = (0, {first_beta:g} deg, 0)",
        ev,
        FAILS if fails else HOLDS, "closed_loop"))

    # C4: Table 2 tuning works on the wing (judged on Table 2 alone; other tunings stated apart)
    def works(entry):
        out, why = True, []
        for s in scen_names:
            c = cl.get((s, entry))
            r = runs.get((s, entry))
            if c is None or r is None:
                return None, "not analysed and simulated"
            m = r.metrics
            sat = m.saturation_fraction
            ok_s = c.exact_stable and c.sampled_stable and not m.diverged and sat <= sat_max
            out &= ok_s
            why.append(f"{s}: exact max Re {fmt(c.max_real)}, sampled radius {fmt(c.spectral_radius, 6)}, "
                       f"nonlinear saturation {100 * sat:.1f} %, worst RMS error "
                       f"{fmt(max(m.rms_error), 3)} rad")
        return out, "; ".join(why)

    crit4 = (f"at q0 the exact loop and the sampled loop at the scenario's Ts are stable, and the nonlinear run "
             f"neither diverges nor saturates more than {100 * sat_max:g} % of the periods, on every wing")
    ok, ev = works(table2)
    verdict = NOT_EVALUATED if ok is None else (HOLDS if ok else FAILS)
    others = []
    for alt in [t for t in tunings if t != table2]:
        ok_alt, ev_alt = works(alt)
        if ok_alt is not None:
            others.append(f"{alt}: {'meets the criterion' if ok_alt else 'fails it too'} ({ev_alt})")
    claims.append(Claim("C4", "The Table 2 MP-ADRC gains control the wing (Simulations 1 and 2)", "Table 2; Sec. 7",
                        crit4, ev, verdict, "simulations", other_tuning="; ".join(others)))

    # C5/C6: similar tracking and less noisy control than the PD at the smallest tau_d; C7: at the next tau_d
    def compare(mp, pd, what):
        good, why = True, []
        for s in scen_names:
            a, b = runs[(s, mp)].metrics, runs[(s, pd)].metrics
            if what == "tracking":
                ok_s = all(x <= ratio * y for x, y in zip(a.rms_error, b.rms_error, strict=True))
                why.append(f"{s}: RMS error {_axes(a.rms_error)} vs {_axes(b.rms_error)} rad")
            else:
                ok_s = all(x < y for x, y in zip(a.control_noise, b.control_noise, strict=True))
                why.append(f"{s}: control noise {_axes(a.control_noise)} vs {_axes(b.control_noise)} N m")
            good &= ok_s and not a.diverged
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
            claims.append(Claim(cid, claim, src, crit, "the study has no such runs", NOT_EVALUATED, "simulations"))
            continue
        ok, ev = compare(mp_table2, pd, what)
        verdict = HOLDS if ok else FAILS
        others = []
        for alt in alternatives:
            ok_alt, ev_alt = compare(alt, pd, what)
            others.append(f"{alt}: {'meets the criterion' if ok_alt else 'fails it too'} ({ev_alt})")
            if not ok and ok_alt:
                verdict = OTHER
        claims.append(Claim(cid, claim, src, crit, ev, verdict, "simulations", other_tuning="; ".join(others),
                            assumptions=("measurement-noise level",) if what == "noise" else ()))

    # C8: PD degrades as tau_d grows; rests on the assumed noise level (the tau_d trade-off is noise against lag)
    if len(pds) >= 2:
        ok, why = True, []
        for s in scen_names:
            errs = [runs[(s, pd)].metrics.rms_error for pd in pds]
            mono = all(all(b > a for a, b in zip(e1, e2, strict=True)) for e1, e2 in zip(errs, errs[1:], strict=False))
            ok &= mono
            why.append(f"{s}: worst-axis RMS error " + " -> ".join(fmt(max(e), 3) for e in errs) + " rad")
        noise = [f"{sc.name}: {_axes(sc.noise.std_rad)} rad per sample" if sc.noise is not None else f"{sc.name}: none"
                 for sc in study.scenarios]
        why.append("assumed measurement noise (the paper shows it only in its Figure 10) " + "; ".join(noise))
        claims.append(Claim(
            "C8", "The PD's tracking degrades as tau_d grows", "Sec. 7.1 (Figs. 17-20), Sec. 8",
            "on every wing the RMS error of every axis increases strictly along tau_d = "
            + ", ".join(f"{s0.controllers[p]['tau_d']:g}" for p in pds), "; ".join(why),
            HOLDS if ok else NOT_REPRODUCED, "simulations", assumptions=("measurement-noise level",)))

    # C9, C10: robustness to the Table 1 change
    if len(scen_names) >= 2:
        s1, s2 = scen_names[0], scen_names[1]
        nominal = study.scenarios[0].params_name
        own = study.scenarios[1].params_name

        def robust(entry):
            a, b = runs[(s1, entry)].metrics, runs[(s2, entry)].metrics
            ok_r = (not b.diverged and b.saturation_fraction <= sat_max and
                    all(y <= rob * x for x, y in zip(a.rms_error, b.rms_error, strict=True)))
            return ok_r, (f"{entry}: RMS error {_axes(a.rms_error)} -> {_axes(b.rms_error)} rad, saturation "
                          f"{100 * a.saturation_fraction:.1f} % -> {100 * b.saturation_fraction:.1f} %")

        crit = (f"with the same gains, the {s2} run neither diverges nor saturates more than {100 * sat_max:g} % of "
                f"the periods, and its RMS error is within {rob:g} x the {s1} run's on every axis")
        if mp_table2 is not None:
            ok, ev = robust(mp_table2)
            verdict = HOLDS if ok else FAILS
            others = []
            for alt in alternatives:
                ok_alt, ev_alt = robust(alt)
                others.append(f"{ev_alt.split(':', 1)[0]} {'meets the criterion' if ok_alt else 'fails it too'}: "
                              f"{ev_alt.split(':', 1)[1].strip()}")
                if not ok and ok_alt:
                    verdict = OTHER
            claims.append(Claim("C9", "MP-ADRC is robust to the Table 1 parameter change", "Sec. 7.2, Sec. 8", crit,
                                ev, verdict, "simulations", other_tuning="; ".join(others)))
        if pds_all:
            claims.append(_c10(runs, pds_all, s1, s2, nominal, own, robust, crit))
    links = {k: sections[k].anchor for k in sections}
    return claims_section(claims, links, table2, alternatives, quick=bool(cfg.quick))


def _c10(runs, pds, s1, s2, nominal, own, robust, crit) -> Claim:
    """C10 with the PD whose computed torque (Eq. 76) uses the nominal model on the changed wing.

    The model is read from each run's ``feedforward_params`` (the parameter set of the PD's feed-forward, recorded
    by the engine); a run that does not record it used the run's own wing (``own``).  A PD whose changed-wing run
    used any set but the nominal one knows the changed wing and is only an upper bound, stated apart; without a
    nominal-model PD the claim is not evaluated.
    """
    crit = (crit + f"; the PD's computed torque (Eq. 76) uses the nominal model ({nominal}) on the {s2} wing, as "
            "MP-ADRC is held to its nominal design (the feed-forward set is read from the runs)")
    claim, src = "The augmented PD is robust to the Table 1 parameter change", "Sec. 7.2, Sec. 8"
    recorded = {pd: runs[(s2, pd)].summary.get("feedforward_params") for pd in pds}
    ff = {pd: own if v is None else v for pd, v in recorded.items()}
    nominal_pds = [pd for pd in pds if ff[pd] == nominal]
    exact = [pd for pd in pds if ff[pd] != nominal]
    upper = "; ".join(f"{pd}, an upper bound (its feed-forward knows the changed wing: {ff[pd]}"
                      + ("" if recorded[pd] else ", the run's own wing") + "): "
                      + ("meets the criterion" if robust(pd)[0] else "fails it") + f", {robust(pd)[1]}"
                      for pd in exact[:1])
    if not nominal_pds:
        why = ("no PD run on the changed wing uses the nominal model: "
               + ", ".join(f"{pd}: {ff[pd]}" + ("" if recorded[pd] else " (not recorded: the run's own wing)")
                           for pd in pds))
        return Claim("C10", claim, src, crit, why, NOT_EVALUATED, "simulations", other_tuning=upper)
    pd = nominal_pds[0]
    ok, ev = robust(pd)
    return Claim("C10", claim + f" ({pd})", src, crit, ev + f"; feed-forward model {ff[pd]}", HOLDS if ok else FAILS,
                 "simulations", other_tuning=upper)


def claims_section(claims: list[Claim], links: dict[str, str], table2: str, alternatives: list[str],
                   quick: bool = False) -> SectionResult:
    """The claims table, the verdict legend and the counts, from typed :class:`Claim` rows.

    Parameters
    ----------
    claims : list of Claim
    links : dict
        Section key -> anchor of its heading.
    table2, alternatives : str, list of str
        The Table 2 MP-ADRC entry and the other MP-ADRC entries (for the table's note).
    quick : bool
        Quick mode: the claims that rest on the nonlinear runs become "not judged (quick mode)", their evidence
        kept and labelled as such.
    """
    if quick:
        claims = [c if c.id not in _SIM_CLAIMS else Claim(
            c.id, c.claim, c.source, c.criterion, "quick mode's evidence (not a verdict): " + c.evidence,
            NOT_JUDGED_QUICK, c.section, c.other_tuning, c.assumptions) for c in claims]
    rows = tuple((c.id, c.claim, c.source, c.criterion, c.evidence, c.verdict, c.other_tuning or "-",
                  ", ".join(c.assumptions) or "-", f"#{links[c.section]}") for c in claims)
    table = Table("claims", "The paper's claims, the criterion applied, the computed evidence and the verdict.",
                  COLUMNS, rows, note=f"Table 2 MP-ADRC = entry {table2!r}; other MP-ADRC entries: "
                                      f"{', '.join(alternatives) or 'none'}.")
    legend = Table("claims_legend", "The verdicts and their criteria.", ("verdict", "criterion"),
                   tuple(VERDICTS.items()))
    counts = {v: sum(1 for c in claims if c.verdict == v) for v in VERDICTS}
    paras = ("Each verdict below is decided by the criterion in its row, evaluated on the numbers of the linked "
             "section; thresholds come from the study file's [claims] table. Counts: "
             + ", ".join(f"{v}: {n}" for v, n in counts.items() if n) + ".",)
    return SectionResult(8, "claims", "The paper's claims", paras, (table, legend), (),
                         data={"counts": counts, "claims": tuple(claims)})


def plan(study, cfg) -> WorkUnits:
    """One stage (the claims draw no figure)."""
    return WorkUnits("claims", 1, 0)
