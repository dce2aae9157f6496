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

Criteria a referee on the paper's side would accept (docs/claims.md): C3 reads Theorem 1's premise "omega0 chosen
conveniently" as omega0 grown with the gain (:func:`error_scaling`, :func:`error_shrinks`; the fixed-omega0 window
is shown beside it), under both models of the wing; C6/C7 name the assumed noise level and say whether the failure
rests on it (:func:`at_limit`); C9/C10 judge "good robustness" by the changed wing's RMS error against the
reference amplitude (:func:`robust_absolute`, ``[claims] robustness_fraction``), the relative growth
(``robustness_ratio``) shown beside it.  The simulations use the scenarios' model (named in the criterion).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mpadrc.controllers import mp_adrc
from mpadrc.linear import corrected_theorem1, loop_frequency_response, stability_window
from mpadrc.report.results import SectionResult, Table, WorkUnits, fmt, handoff
from mpadrc.report.sections.closed_loop import ClosedLoopData
from mpadrc.report.sections.common import entry_type, hold_model, trajectory
from mpadrc.report.sections.common import tunings as all_tunings
from mpadrc.report.sections.simulations import SimulationsData
from mpadrc.report.sections.theorem import TheoremData
from mpadrc_gouvea2023.readings import premise_failure
from mpadrc_gouvea2023.wing import MODELS, model_name

__all__ = [
    "compute",
    "plan",
    "claims_section",
    "Claim",
    "VERDICTS",
    "HOLDS",
    "FAILS",
    "OTHER",
    "NOT_REPRODUCED",
    "NOT_EVALUATED",
    "NOT_JUDGED_QUICK",
    "ErrorScaling",
    "error_scaling",
    "error_shrinks",
    "robust_absolute",
    "reference_amplitude",
    "at_limit",
    "robustness",
    "noise_verdict",
]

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


COLUMNS = (
    "id",
    "claim",
    "paper",
    "criterion",
    "evidence",
    "verdict",
    "another tuning",
    "rests on assumptions",
    "evidence section",
)


def _axes(v) -> str:
    return "(" + ", ".join(fmt(x, 3) for x in v) + ")"


#: How far ``k x peak`` may spread over the gains for C3's "falls as 1/k" (a factor).
ONE_OVER_K_SPREAD = 2.0


@dataclass(frozen=True)
class ErrorScaling:
    """C3's evidence on one wing under one model: the loop at the hold point with the per-axis loop gain ``k``
    (``beta0_i = k / B_ii``), at a fixed omega0 and with omega0 grown with the gain.

    Attributes
    ----------
    wing, model : str
        The scenario and the wing's model (variant).
    gains : tuple of float
        The per-axis loop gains ``k`` (1/s), ascending.
    omega0 : tuple of float
        omega0 used with each gain when it grows with the gain (rad/s).
    stable : tuple of bool
        Each grown-omega0 loop proved stable by Theorem 1 corrected (:func:`mpadrc.linear.corrected_theorem1`:
        discs of B beta0 inside K(p, omega0) and the small-gain bound for A1, A0) and its rightmost pole < 0.
    peak : tuple of float
        Each grown-omega0 loop's peak over frequency of sigma_max(E/G), the disturbance-to-error map (rad per
        rad/s^2; :func:`mpadrc.linear.loop_frequency_response`, ``error_from_disturbance``).
    fixed_omega0 : float
        The fixed omega0 (Table 2's), rad/s.
    fixed_stable : tuple of bool
        Each gain at the fixed omega0: rightmost pole of the exact loop < 0.
    fixed_window : tuple of float
        The window of a scalar ``beta0 = b I`` at the fixed omega0 (:func:`mpadrc.linear.stability_window`): the
        lowest lower and highest upper edge (None when empty).
    """

    wing: str
    model: str
    gains: tuple[float, ...]
    omega0: tuple[float, ...]
    stable: tuple[bool, ...]
    peak: tuple[float, ...]
    fixed_omega0: float
    fixed_stable: tuple[bool, ...]
    fixed_window: tuple[float, float] | None

    @property
    def shrinks(self) -> bool:
        """:func:`error_shrinks` of the grown-omega0 loops."""
        return error_shrinks(self.gains, self.stable, self.peak)


def error_shrinks(
    gains: Sequence[float], stable: Sequence[bool], peak: Sequence[float], spread: float = ONE_OVER_K_SPREAD
) -> bool:
    """C3's criterion: the error falls as ``1/k`` along the gains.

    True when there are at least two gains, ascending, every loop is stable, the peak error gain falls strictly
    from gain to gain, and ``k x peak`` stays within a factor ``spread`` over the gains (the residual bound of
    Theorem 1 is proportional to ``1 / sigma_m(c0 B beta0)``; ``spread`` is how far from exactly ``1/k`` the
    computed fall may be).

    Parameters
    ----------
    gains : sequence of float
        Per-axis loop gains ``k``.
    stable : sequence of bool
        Whether each loop is stable (proved).
    peak : sequence of float
        The peak error gain of each loop.
    spread : float
        The largest ratio ``max(k peak) / min(k peak)`` accepted.
    """
    k, pk = np.asarray(gains, dtype=float), np.asarray(peak, dtype=float)
    if k.size < 2 or k.size != pk.size or len(stable) != k.size:
        return False
    if not (all(stable) and np.all(np.diff(k) > 0) and np.all(np.isfinite(pk)) and np.all(pk > 0)):
        return False
    kp = k * pk
    return bool(np.all(np.diff(pk) < 0) and kp.max() <= spread * kp.min())


def error_scaling(
    lin,
    p: float,
    fixed_omega0: float,
    gains: Sequence[float],
    omega0_per_gain: float,
    *,
    wing: str = "",
    model: str = "",
    n_grid: int = 241,
) -> ErrorScaling:
    """C3's evidence (:class:`ErrorScaling`) for the local model ``lin`` (a hold point of Eq. (21)).

    With ``beta0_i = k / B_ii`` every axis has the loop gain ``k`` on the diagonal of ``B beta0``; for ``A1 = A0
    = 0`` and a diagonal B the loop is stable iff ``k`` lies in the real window ``(k-, k+) ~ (p/2, 0.878 omega0)``
    (docs/theorem1.md), so at a fixed omega0 the gain cannot grow past ``k+``, while with ``omega0 =
    omega0_per_gain x k`` the ratio ``k / omega0`` stays inside the window.

    Parameters
    ----------
    lin : Linearization
        ``A1, A0, B`` at the hold point.
    p : float
        The filter pole (rad/s), held fixed.
    fixed_omega0 : float
        The fixed omega0 (rad/s).
    gains : sequence of float
        The per-axis loop gains ``k`` (1/s).
    omega0_per_gain : float
        omega0 / k when omega0 grows with the gain.
    wing, model : str
        Labels of the result.
    n_grid : int
        Grid of the fixed-omega0 window scan (:func:`mpadrc.linear.stability_window`).
    """
    B = np.asarray(lin.B, dtype=float)
    d = np.diag(B)
    ks = tuple(float(k) for k in gains)
    om0 = tuple(omega0_per_gain * k for k in ks)
    stable, peak, fixed = [], [], []
    for k, w0 in zip(ks, om0, strict=True):
        b0 = k / d
        ct = corrected_theorem1(lin, p, w0, b0)
        omega = np.geomspace(1e-1, 10.0 * w0, 600)
        fr = loop_frequency_response(lin, mp_adrc(p, w0, b0, n=B.shape[0]), omega=omega)
        sig = np.linalg.svd(fr["error_from_disturbance"].response, compute_uv=False).max(axis=1)
        stable.append(bool(ct.holds and fr.stable))
        peak.append(float(sig.max()))
        fixed.append(loop_frequency_response(lin, mp_adrc(p, fixed_omega0, b0, n=B.shape[0]), omega=[1.0]).stable)
    w = stability_window(lin.B, p, fixed_omega0, A1=lin.A1, A0=lin.A0, direction=np.ones(B.shape[0]), n_grid=n_grid)
    win = (w.intervals[0][0], w.intervals[-1][1]) if w.intervals else None
    return ErrorScaling(wing, model, ks, om0, tuple(stable), tuple(peak), float(fixed_omega0), tuple(fixed), win)


def reference_amplitude(scen, n: int = 2001) -> tuple[float, ...]:
    """Half the peak-to-peak of each axis of the scenario's reference over one period of its slowest component
    (rad; ``scen``: the scenario, ``n``: samples of the period)."""
    _, q, _, _ = trajectory(scen, n)
    return tuple(float(0.5 * (hi - lo)) for lo, hi in zip(q.min(axis=0), q.max(axis=0), strict=True))


def robust_absolute(rms: Sequence[float], amplitude: Sequence[float], fraction: float) -> bool:
    """C9/C10's absolute criterion: the RMS error of every axis at most ``fraction`` of that axis's reference
    amplitude (``rms``, ``amplitude``: per axis, rad); an axis with a zero amplitude is judged against the
    largest amplitude."""
    ref = _amplitude_ref(amplitude)
    e = np.asarray(rms, dtype=float)
    return bool(e.size == ref.size and ref.max() > 0 and np.all(np.isfinite(e)) and np.all(e <= fraction * ref))


def _amplitude_ref(amplitude) -> np.ndarray:
    amp = np.asarray(amplitude, dtype=float)
    return np.where(amp > 0, amp, amp.max())


def at_limit(control_noise: Sequence[float], tau_max: Sequence[float], rel: float = 0.99) -> bool:
    """Whether the control noise of every axis is at the actuator limit (high-passed RMS >= ``rel`` x
    ``tau_max``, N m): a torque that chatters between the limits (``control_noise``, ``tau_max``: per axis)."""
    cn, lim = np.asarray(control_noise, dtype=float), np.asarray(tau_max, dtype=float)
    return bool(np.all(np.isfinite(cn)) and np.all(cn >= rel * lim))


def compute(study, cfg, ctx, sections: dict, progress=None) -> SectionResult:
    th_data = handoff(sections["theorem"], TheoremData)
    th = th_data.summary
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
    pds_all = sorted(
        (e for e in sim_entries if entry_type(s0, e) == "pd"), key=lambda e: float(s0.controllers[e]["tau_d"])
    )
    # a PD whose computed torque (Eq. 76) used another model than the nominal one on some wing knows that wing:
    # an upper bound, kept out of the comparisons (C5-C8) and stated apart in C10
    nominal_set = s0.params_name
    ffs = {e: [runs[(s, e)].metrics.feedforward_params for s in scen_names if (s, e) in runs] for e in pds_all}
    recorded = any(v is not None for vs in ffs.values() for v in vs)
    pds = [e for e in pds_all if not (recorded and any(v not in (None, nominal_set) for v in ffs[e]))]
    mps = [e for e in sim_entries if entry_type(s0, e) == "mp-adrc"]
    mp_table2 = table2 if table2 in mps else (mps[0] if mps else None)
    alternatives = [e for e in mps if e != mp_table2]
    claims: list[Claim] = []

    # C1: the conditions are met by Table 2 on the wing; the premise "omega0 chosen conveniently" is not
    ok = all(th[(s, table2)].theorem_holds_everywhere for s in scen_names)
    ev = "; ".join(
        f"{s}: {'all hold' if th[(s, table2)].theorem_holds_everywhere else 'some fail'} on "
        f"{th[(s, table2)].n_points} points"
        for s in scen_names
    )
    t2 = tunings[table2]
    prem = []
    for scen in study.scenarios:
        lin = hold_model(scen)
        pf = premise_failure(lin.B, t2.p, t2.omega0, t2.beta0_value, c0=cfg.get("study", "c0"))
        prem.append(
            f"{scen.name}: |eig(c0 B beta0)| at q0 = {fmt(pf.factors[0], 3)} to {fmt(pf.factors[-1], 3)} "
            f"x the upper edge k+ = {fmt(pf.upper_edge, 4)} of the stable real window"
        )
    ev += (
        "; but the premise Theorem 1 leaves implicit (omega0 'chosen conveniently', i.e. every loop gain below "
        "k+ ~ 0.878 omega0) fails by a factor of hundreds: " + "; ".join(prem)
    )
    claims.append(
        Claim(
            "C1",
            "Theorem 1's conditions are met for the wing with the Table 2 gains",
            "Sec. 5.3, Theorem 1; Table 2",
            f"every condition holds (ratio >= kappa = {cfg.get('study', 'kappa'):g}) at q0, over the envelope, "
            "along the "
            f"trajectory and over the Table 1 box, on every wing{_own_model(study)}",
            ev + _models_text(th_data.models, table2, "printed"),
            HOLDS if ok else FAILS,
            "theorem",
        )
    )

    # C2: conditions => asymptotic stability
    counter = [(s, e) for (s, e), v in th.items() if v.theorem_holds_everywhere and not v.stable_everywhere]
    consistent = [(s, e) for (s, e), v in th.items() if v.theorem_holds_everywhere and v.stable_everywhere]
    ev = (
        "; ".join(
            f"{s} {e}: conditions hold, exact loop unstable (worst max Re = {fmt(th[(s, e)].worst_max_real)} rad/s)"
            for s, e in counter
        )
        or "no counterexample"
    )
    if consistent:
        ev += "; consistent: " + ", ".join(f"{s} {e}" for s, e in consistent)
    claims.append(
        Claim(
            "C2",
            "When the conditions hold, the closed loop is asymptotically stable",
            "Sec. 5.3, text before Eq. (58) and Theorem 1",
            "at every point where all conditions hold, every pole of the exact linear loop (plant Eq. 21 "
            f"+ MP-ADRC realization, H(s) not replaced by c0) has Re < 0{_own_model(study)}",
            ev + _models_text(th_data.models, table2, "stability"),
            FAILS if counter else HOLDS,
            "closed_loop",
        )
    )

    # C3: the error shrinks as ||c0 B beta0|| grows -- read with Theorem 1's premise "omega0 chosen conveniently" as
    # omega0 grown with the gain; at Table 2's fixed omega0 the window is bounded above (shown, both models)
    gains = tuple(cfg.get("claims", "error_gains"))
    per_gain = cfg.get("claims", "eso_bandwidth_per_gain")
    scalings = []
    for scen in study.scenarios:
        plant = scen.plant()
        variants = MODELS if hasattr(plant, "with_variant") else (None,)
        for v in variants:
            wing = plant if v is None else plant.with_variant(v)
            lin = wing.linearize(np.asarray(scen.q0, dtype=float))
            scalings.append(
                error_scaling(
                    lin,
                    t2.p,
                    t2.omega0,
                    gains,
                    per_gain,
                    wing=scen.name,
                    model=model_name(v),
                    n_grid=cfg.get("closed_loop", "window_grid"),
                )
            )
    ok3 = len(gains) >= 2 and all(e.shrinks for e in scalings)
    ev = ("holds only if omega0 grows with the gain: " if ok3 else "") + "; ".join(
        f"{e.wing}, {e.model}: with omega0 = {per_gain:g} k "
        + (
            f"every loop proved stable, k x peak |E/G| = {fmt(min(np.multiply(e.gains, e.peak)), 3)} to "
            f"{fmt(max(np.multiply(e.gains, e.peak)), 3)} (peak {fmt(e.peak[0], 3)} -> {fmt(e.peak[-1], 3)})"
            if all(e.stable)
            else f"stable (proved) at {sum(e.stable)} of {len(e.stable)} gains"
        )
        + f"; at fixed omega0 = {e.fixed_omega0:g} stable at {sum(e.fixed_stable)} of {len(e.gains)} gains, and for "
        + (
            f"scalar beta0 only in ({fmt(e.fixed_window[0])}, {fmt(e.fixed_window[1])})"
            if e.fixed_window
            else "no scalar beta0"
        )
        for e in scalings
    )
    claims.append(
        Claim(
            "C3",
            "The tracking error's residual set shrinks as ||c0 B beta0|| grows",
            "Theorem 1 (conclusion)",
            "Theorem 1's premise 'omega0 chosen conveniently' read as omega0 grown with the gain: at q0, with p = "
            f"{t2.p:g} (Table 2's), beta0_i = k / B_ii(q0) (per-axis loop gain k = "
            + ", ".join(f"{k:g}" for k in gains)
            + f" 1/s) and omega0 = {per_gain:g} k, every loop is proved stable "
            "(Theorem 1 corrected) and the peak over frequency of sigma_max of the disturbance-to-error map E/G falls "
            f"strictly with k, k x peak within a factor {ONE_OVER_K_SPREAD:g} (a fall as 1/k), on every wing "
            "under both "
            f"models of M; shown beside it: at Table 2's fixed omega0 = {t2.omega0:g} the same gains and the scalar "
            "beta0 window (bounded above: at fixed omega0 the claim does not hold)",
            ev,
            (HOLDS if ok3 else FAILS) if len(gains) >= 2 else NOT_EVALUATED,
            "closed_loop",
        )
    )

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
            why.append(
                f"{s}: exact max Re {fmt(c.max_real)}, sampled radius {fmt(c.spectral_radius, 6)}, "
                f"nonlinear saturation {100 * sat:.1f} %, worst RMS error "
                f"{fmt(max(m.rms_error), 3)} rad"
            )
        return out, "; ".join(why)

    crit4 = (
        f"at q0 the exact loop and the sampled loop at the scenario's Ts are stable, and the nonlinear run "
        f"neither diverges nor saturates more than {100 * sat_max:g} % of the periods, on every wing"
        f"{_own_model(study)}"
    )
    ok, ev = works(table2)
    ev += _models_text(th_data.models, table2, "stability")
    verdict = NOT_EVALUATED if ok is None else (HOLDS if ok else FAILS)
    others = []
    for alt in [t for t in tunings if t != table2]:
        ok_alt, ev_alt = works(alt)
        if ok_alt is not None:
            others.append(f"{alt}: {'meets the criterion' if ok_alt else 'fails it too'} ({ev_alt})")
    claims.append(
        Claim(
            "C4",
            "The Table 2 MP-ADRC gains control the wing (Simulations 1 and 2)",
            "Table 2; Sec. 7",
            crit4,
            ev,
            verdict,
            "simulations",
            other_tuning="; ".join(others),
        )
    )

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
        (
            "C5",
            pd_first,
            "tracking",
            "MP-ADRC tracks like the PD with the smallest tau_d",
            "Sec. 7.1 (Figs. 11-14), Sec. 8",
        ),
        (
            "C6",
            pd_first,
            "noise",
            "MP-ADRC's control signal is less noisy than the PD's with the smallest tau_d",
            "Sec. 7.1 (Figs. 15-16), Sec. 8",
        ),
        (
            "C7",
            pd_next,
            "noise",
            "With the next tau_d the PD's control is still noisier than MP-ADRC's",
            "Sec. 7.2 (last paragraphs)",
        ),
    ):
        crit = (
            f"on every wing and every axis: RMS error of MP-ADRC <= {ratio:g} x the PD's"
            if what == "tracking"
            else "on every wing and every axis: control noise of MP-ADRC < the PD's"
        )
        crit += f", MP-ADRC run not diverged (PD: {pd})"
        if pd is None or mp_table2 is None:
            claims.append(Claim(cid, claim, src, crit, "the study has no such runs", NOT_EVALUATED, "simulations"))
            continue
        ok, ev = compare(mp_table2, pd, what)
        verdict = HOLDS if ok else FAILS
        others, any_alt = [], False
        for alt in alternatives:
            ok_alt, ev_alt = compare(alt, pd, what)
            any_alt |= ok_alt
            others.append(f"{alt}: {'meets the criterion' if ok_alt else 'fails it too'} ({ev_alt})")
            if not ok and ok_alt:
                verdict = OTHER
        if what == "noise":
            # the comparison rests on the assumed noise level unless MP-ADRC's torque already chatters between the
            # limits: a PD would then have to ride its own limits to be noisier
            limited = all(
                at_limit(runs[(sc.name, mp_table2)].metrics.control_noise, sc.actuator.limits(sc.n))
                for sc in study.scenarios
            )
            ev += "; assumed measurement noise (the paper shows it only in its Figure 10): " + _noise_text(study)
            if not ok:
                ev += (
                    "; MP-ADRC's control noise is at least 99 % of the actuator limit on every axis (its torque "
                    "chatters between the limits whatever the noise): a PD would exceed it only by riding its own "
                    "limits, so the failure does not rest on the assumed level"
                    if limited
                    else "; the failure rests on the assumed level (the PD's control noise grows with it)"
                )
            verdict = noise_verdict(ok, any_alt, limited)
        elif not ok and not any_alt:
            # the PD's tracking error grows with the measurement noise (its filtered derivative passes it), so
            # whether MP-ADRC tracks "like the PD" rests on the noise level the paper shows only in a figure
            ev += (
                "; assumed measurement noise (the paper shows it only in its Figure 10): "
                + _noise_text(study)
                + "; the PD's error grows with that level (its filtered derivative passes the noise), so the "
                "comparison rests on it: not reproduced under the assumptions"
            )
            verdict = NOT_REPRODUCED
        claims.append(
            Claim(
                cid,
                claim,
                src,
                crit,
                ev,
                verdict,
                "simulations",
                other_tuning="; ".join(others),
                assumptions=("measurement-noise level",) if what == "noise" or verdict == NOT_REPRODUCED else (),
            )
        )

    # C8: PD degrades as tau_d grows; rests on the assumed noise level (the tau_d trade-off is noise against lag)
    if len(pds) >= 2:
        ok, why = True, []
        for s in scen_names:
            errs = [runs[(s, pd)].metrics.rms_error for pd in pds]
            mono = all(all(b > a for a, b in zip(e1, e2, strict=True)) for e1, e2 in zip(errs, errs[1:], strict=False))
            ok &= mono
            why.append(f"{s}: worst-axis RMS error " + " -> ".join(fmt(max(e), 3) for e in errs) + " rad")
        why.append("assumed measurement noise (the paper shows it only in its Figure 10) " + _noise_text(study))
        claims.append(
            Claim(
                "C8",
                "The PD's tracking degrades as tau_d grows",
                "Sec. 7.1 (Figs. 17-20), Sec. 8",
                "on every wing the RMS error of every axis increases strictly along tau_d = "
                + ", ".join(f"{s0.controllers[p]['tau_d']:g}" for p in pds),
                "; ".join(why),
                HOLDS if ok else NOT_REPRODUCED,
                "simulations",
                assumptions=("measurement-noise level",),
            )
        )

    # C9, C10: robustness to the Table 1 change
    if len(scen_names) >= 2:
        s1, s2 = scen_names[0], scen_names[1]
        nominal = study.scenarios[0].params_name
        own = study.scenarios[1].params_name

        amp = reference_amplitude(study.scenarios[1])
        frac = cfg.get("claims", "robustness_fraction")

        def robust(entry):
            return robustness(
                entry,
                runs[(s1, entry)].metrics,
                runs[(s2, entry)].metrics,
                amplitude=amp,
                fraction=frac,
                ratio=rob,
                saturation_max=sat_max,
                changed=s2,
            )

        crit = (
            f"with the same gains (simulations with {model_name(study.scenarios[1].variant)}), the {s2} run "
            f"neither diverges nor saturates more than {100 * sat_max:g} % of the periods, and its RMS error is at "
            f"most {100 * frac:g} % of the reference amplitude {_axes(amp)} rad on every axis (the paper's 'good "
            f"robustness': the error stays small against the motion; shown beside it, not deciding: the relative "
            f"criterion, {s2} RMS error within {rob:g} x the {s1} run's)"
        )
        if mp_table2 is not None:
            ok, ev = robust(mp_table2)
            verdict = HOLDS if ok else FAILS
            others = []
            for alt in alternatives:
                ok_alt, ev_alt = robust(alt)
                others.append(
                    f"{ev_alt.split(':', 1)[0]} {'meets the criterion' if ok_alt else 'fails it too'}: "
                    f"{ev_alt.split(':', 1)[1].strip()}"
                )
                if not ok and ok_alt:
                    verdict = OTHER
            claims.append(
                Claim(
                    "C9",
                    "MP-ADRC is robust to the Table 1 parameter change",
                    "Sec. 7.2, Sec. 8",
                    crit,
                    ev,
                    verdict,
                    "simulations",
                    other_tuning="; ".join(others),
                )
            )
        if pds_all:
            claims.append(_c10(runs, pds_all, s1, s2, nominal, own, robust, crit))
    links = {k: sections[k].anchor for k in sections}
    return claims_section(claims, links, table2, alternatives, quick=bool(cfg.quick))


def robustness(
    entry: str,
    a,
    b,
    *,
    amplitude: Sequence[float],
    fraction: float,
    ratio: float,
    saturation_max: float,
    changed: str = "the changed wing",
) -> tuple[bool, str]:
    """C9/C10 for one entry: whether it is robust to the Table 1 change, and the evidence in words.

    Robust: the changed-wing run ``b`` neither diverges nor saturates more than ``saturation_max`` of the periods,
    and :func:`robust_absolute` (its RMS error at most ``fraction`` of the reference ``amplitude`` on every axis).
    The relative criterion (``b``'s RMS error within ``ratio`` x ``a``'s on every axis) is stated in the evidence,
    not deciding.

    Parameters
    ----------
    entry : str
        The entry's name (the evidence's first word).
    a, b : Metrics
        The nominal and the changed-wing run's metrics (``rms_error``, ``saturation_fraction``, ``diverged``).
    amplitude : sequence of float
        The reference amplitude per axis (rad; :func:`reference_amplitude`).
    fraction, ratio, saturation_max : float
        ``[claims] robustness_fraction``, ``robustness_ratio``, ``saturation_max``.
    changed : str
        The changed wing's scenario name, in the evidence.
    """
    works = not b.diverged and b.saturation_fraction <= saturation_max
    relative = all(y <= ratio * x for x, y in zip(a.rms_error, b.rms_error, strict=True))
    absolute = robust_absolute(b.rms_error, amplitude, fraction)
    growth = max((y / x for x, y in zip(a.rms_error, b.rms_error, strict=True) if x > 0), default=float("nan"))
    return works and absolute, (
        f"{entry}: RMS error {_axes(a.rms_error)} -> {_axes(b.rms_error)} rad, saturation "
        f"{100 * a.saturation_fraction:.1f} % -> {100 * b.saturation_fraction:.1f} %; absolute criterion "
        f"{'met' if absolute else 'not met'} ({changed} worst axis: RMS error "
        f"{fmt(100 * float(np.max(np.divide(b.rms_error, _amplitude_ref(amplitude)))), 3)} % of its amplitude); "
        f"relative {ratio:g}x criterion {'met' if relative else 'not met'} (growth up to {fmt(growth, 3)}x)"
    )


def noise_verdict(holds: bool, alternative_holds: bool, at_limit_everywhere: bool) -> str:
    """The verdict of a control-noise claim (C6, C7): "holds" when Table 2's MP-ADRC meets the criterion
    (``holds``); else "holds only with another tuning" when another MP-ADRC entry meets it
    (``alternative_holds``); else "does not hold" when MP-ADRC's torque chatters between the limits on every axis
    and wing (``at_limit_everywhere``: no noise level would change it), and "not reproduced under the
    assumptions" when the failure rests on the assumed noise level."""
    if holds:
        return HOLDS
    if alternative_holds:
        return OTHER
    return FAILS if at_limit_everywhere else NOT_REPRODUCED


def _own_model(study) -> str:
    """`` (derived M)``: the scenarios' model of the wing, for a criterion computed with it ('' for another
    plant)."""
    own = {sc.variant for sc in study.scenarios}
    return f" ({model_name(own.pop())})" if len(own) == 1 and None not in own else ""


def _models_text(models, entry: str, what: str) -> str:
    """The Table 2 findings at rest and over the envelope under every model of the wing (``models``:
    :attr:`TheoremData.models`; ``entry``: the tuning; ``what``: ``"printed"`` for Theorem 1's conditions at q0,
    ``"stability"`` for the exact loop), or '' without them."""
    rows = [(s, m) for (s, e, _), m in models.items() if e == entry]
    if not rows:
        return ""
    if what == "printed":
        body = "; ".join(
            f"{s}, {m.label}: conditions at q0 {'hold' if m.printed_holds_q0 else 'fail'}" for s, m in rows
        )
    else:
        body = "; ".join(
            f"{s}, {m.label}: max Re at q0 {fmt(m.max_real_q0)} rad/s, stable at "
            f"{m.envelope_stable} of {m.envelope_points} envelope points"
            for s, m in rows
        )
    return "; under both models of the wing (theorem_models): " + body


def _noise_text(study) -> str:
    return "; ".join(
        f"{sc.name}: {_axes(sc.noise.std)} rad per sample" if sc.noise is not None else f"{sc.name}: none"
        for sc in study.scenarios
    )


def _c10(runs, pds, s1, s2, nominal, own, robust, crit) -> Claim:
    """C10 with the PD whose computed torque (Eq. 76) uses the nominal model on the changed wing.

    The model is read from each run's ``feedforward_params`` (the parameter set of the PD's feed-forward, recorded
    by the engine); a run that does not record it used the run's own wing (``own``).  A PD whose changed-wing run
    used any set but the nominal one knows the changed wing and is only an upper bound, stated apart; without a
    nominal-model PD the claim is not evaluated.
    """
    crit = (
        crit + f"; the PD's computed torque (Eq. 76) uses the nominal model ({nominal}) on the {s2} wing, as "
        "MP-ADRC is held to its nominal design (the feed-forward set is read from the runs)"
    )
    claim, src = "The augmented PD is robust to the Table 1 parameter change", "Sec. 7.2, Sec. 8"
    recorded = {pd: runs[(s2, pd)].summary.get("feedforward_params") for pd in pds}
    ff = {pd: own if v is None else v for pd, v in recorded.items()}
    nominal_pds = [pd for pd in pds if ff[pd] == nominal]
    exact = [pd for pd in pds if ff[pd] != nominal]
    upper = "; ".join(
        f"{pd}, an upper bound (its feed-forward knows the changed wing: {ff[pd]}"
        + ("" if recorded[pd] else ", the run's own wing")
        + "): "
        + ("meets the criterion" if robust(pd)[0] else "fails it")
        + f", {robust(pd)[1]}"
        for pd in exact[:1]
    )
    if not nominal_pds:
        why = "no PD run on the changed wing uses the nominal model: " + ", ".join(
            f"{pd}: {ff[pd]}" + ("" if recorded[pd] else " (not recorded: the run's own wing)") for pd in pds
        )
        return Claim("C10", claim, src, crit, why, NOT_EVALUATED, "simulations", other_tuning=upper)
    pd = nominal_pds[0]
    ok, ev = robust(pd)
    return Claim(
        "C10",
        claim + f" ({pd})",
        src,
        crit,
        ev + f"; feed-forward model {ff[pd]}",
        HOLDS if ok else FAILS,
        "simulations",
        other_tuning=upper,
    )


def claims_section(
    claims: list[Claim], links: dict[str, str], table2: str, alternatives: list[str], quick: bool = False
) -> SectionResult:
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
        claims = [
            c
            if c.id not in _SIM_CLAIMS
            else Claim(
                c.id,
                c.claim,
                c.source,
                c.criterion,
                "quick mode's evidence (not a verdict): " + c.evidence,
                NOT_JUDGED_QUICK,
                c.section,
                c.other_tuning,
                c.assumptions,
            )
            for c in claims
        ]
    rows = tuple(
        (
            c.id,
            c.claim,
            c.source,
            c.criterion,
            c.evidence,
            c.verdict,
            c.other_tuning or "-",
            ", ".join(c.assumptions) or "-",
            f"#{links[c.section]}",
        )
        for c in claims
    )
    table = Table(
        "claims",
        "The paper's claims, the criterion applied, the computed evidence and the verdict.",
        COLUMNS,
        rows,
        note=f"Table 2 MP-ADRC = entry {table2!r}; other MP-ADRC entries: {', '.join(alternatives) or 'none'}.",
    )
    legend = Table(
        "claims_legend", "The verdicts and their criteria.", ("verdict", "criterion"), tuple(VERDICTS.items())
    )
    counts = {v: sum(1 for c in claims if c.verdict == v) for v in VERDICTS}
    paras = (
        "Each verdict below is decided by the criterion in its row, evaluated on the numbers of the linked "
        "section; thresholds come from the study file's [claims] table. Counts: "
        + ", ".join(f"{v}: {n}" for v, n in counts.items() if n)
        + ".",
    )
    return SectionResult(
        8, "claims", "The paper's claims", paras, (table, legend), (), data={"counts": counts, "claims": tuple(claims)}
    )


def plan(study, cfg) -> WorkUnits:
    """One stage (the claims draw no figure)."""
    return WorkUnits("claims", 1, 0)
