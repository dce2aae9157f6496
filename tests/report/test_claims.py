"""Claims (mpadrc_gouvea2023.report.claims): typed rows, the verdict vocabulary, quick mode never judging what its runs
cannot support, and C10's criterion reading the PD's feed-forward model from the runs."""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc_gouvea2023.report import claims as cl


def _claim(cid, verdict, section="simulations", **kw):
    return cl.Claim(cid, f"claim {cid}", "Sec. x", "criterion", "evidence", verdict, section, **kw)


LINKS = {"theorem": "3-theorem-1", "closed_loop": "4-the-exact-closed-loop", "simulations": "6-simulations"}


def test_vocabulary_and_legend():
    assert set(cl.VERDICTS) == {cl.HOLDS, cl.FAILS, cl.OTHER, cl.NOT_REPRODUCED, cl.NOT_EVALUATED, cl.NOT_JUDGED_QUICK}
    assert cl.NOT_REPRODUCED == "not reproduced under the assumptions"
    with pytest.raises(ValueError, match="unknown verdict"):
        _claim("C1", "true")
    sec = cl.claims_section([_claim("C1", cl.HOLDS, "theorem")], LINKS, "mp-adrc", [])
    legend = sec.table("claims_legend")
    assert dict(legend.rows) == cl.VERDICTS  # every verdict shown with its criterion


def test_quick_mode_marks_simulation_claims_not_judged():
    rows = [
        _claim("C1", cl.HOLDS, "theorem"),
        _claim("C2", cl.FAILS, "closed_loop"),
        _claim("C3", cl.FAILS, "closed_loop"),
        _claim("C4", cl.FAILS, other_tuning="x: meets the criterion"),
        _claim("C5", cl.FAILS),
        _claim("C8", cl.NOT_REPRODUCED, assumptions=("measurement-noise level",)),
        _claim("C10", cl.HOLDS),
    ]
    full = cl.claims_section(rows, LINKS, "mp-adrc", ["other"])
    quick = cl.claims_section(rows, LINKS, "mp-adrc", ["other"], quick=True)
    fv = dict(zip(full.table("claims").column("id"), full.table("claims").column("verdict"), strict=True))
    qv = dict(zip(quick.table("claims").column("id"), quick.table("claims").column("verdict"), strict=True))
    for cid in ("C1", "C2", "C3"):  # linear claims: same criteria, same verdict
        assert qv[cid] == fv[cid]
    for cid in ("C4", "C5", "C8", "C10"):
        assert qv[cid] == cl.NOT_JUDGED_QUICK
    # a quick verdict never contradicts a full one: it equals it or abstains
    assert all(qv[c] in (fv[c], cl.NOT_JUDGED_QUICK) for c in fv)
    ev = dict(zip(quick.table("claims").column("id"), quick.table("claims").column("evidence"), strict=True))
    assert ev["C4"].startswith("quick mode's evidence (not a verdict)")
    assert quick.data["counts"][cl.NOT_JUDGED_QUICK] == 4 and quick.data["counts"][cl.FAILS] == 2
    assert "does not hold: 2" in quick.paragraphs[0]
    # typed rows: columns by name, the other tuning and the assumptions in their own columns
    t = full.table("claims")
    assert t.columns == cl.COLUMNS
    assert t.column("another tuning")[3] == "x: meets the criterion"
    assert t.column("rests on assumptions")[5] == "measurement-noise level"
    assert t.column("evidence section")[0] == "#3-theorem-1"


class _Run:
    def __init__(self, rms, sat=0.0, ff=None):
        self.summary = {"rms_error": rms, "saturation_fraction": sat, "diverged": False}
        if ff is not None:
            self.summary["feedforward_params"] = ff


def _robust(runs):
    def robust(entry):
        a, b = runs[("sim1", entry)].summary, runs[("sim2", entry)].summary
        ok = all(y <= 2.0 * x for x, y in zip(a["rms_error"], b["rms_error"], strict=True))
        return ok, f"{entry}: {a['rms_error']} -> {b['rms_error']}"

    return robust


def test_c10_is_judged_on_the_nominal_model_pd():
    nominal, own = "gouvea2023-sim1", "gouvea2023-sim2"
    # the exact-model PD is robust, the nominal-model one is not: C10 follows the nominal one
    runs = {
        ("sim1", "pd-a"): _Run([1.0] * 3),
        ("sim2", "pd-a"): _Run([5.0] * 3, ff=nominal),
        ("sim1", "pd-exact"): _Run([1.0] * 3),
        ("sim2", "pd-exact"): _Run([1.1] * 3, ff=own),
    }
    c = cl._c10(runs, ["pd-a", "pd-exact"], "sim1", "sim2", nominal, own, _robust(runs), "crit")
    assert c.verdict == cl.FAILS and "(pd-a)" in c.claim and nominal in c.evidence
    assert "pd-exact, an upper bound" in c.other_tuning and "meets the criterion" in c.other_tuning
    # runs that do not record the model used the run's own wing: not evaluated, the upper bound stated
    runs = {("sim1", "pd-a"): _Run([1.0] * 3), ("sim2", "pd-a"): _Run([1.1] * 3)}
    c = cl._c10(runs, ["pd-a"], "sim1", "sim2", nominal, own, _robust(runs), "crit")
    assert c.verdict == cl.NOT_EVALUATED
    assert "not recorded: the run's own wing" in c.evidence and "an upper bound" in c.other_tuning


# ------------------------------------------------------------ the criteria a charitable referee would accept
def test_c3_error_shrinks_both_sides():
    k = [1e3, 1e4, 1e5, 1e6]
    peak = [6.5e-6, 6.3e-7, 6.25e-8, 6.25e-9]  # ~ 0.00625 / k: falls as 1/k
    assert cl.error_shrinks(k, [True] * 4, peak)
    assert not cl.error_shrinks(k, [True, True, False, True], peak)  # an unstable loop: never "shrinks"
    assert not cl.error_shrinks(k, [True] * 4, [1e-6] * 4)  # flat: does not shrink
    slow = [1e-6 / np.sqrt(x / 1e3) for x in k]  # falls, but as 1/sqrt(k): k x peak spreads 32x
    assert not cl.error_shrinks(k, [True] * 4, slow)
    assert cl.error_shrinks(k, [True] * 4, slow, spread=40.0)  # ... inside a looser spread
    assert not cl.error_shrinks(k[:1], [True], peak[:1])  # one gain decides nothing
    assert not cl.error_shrinks(k[::-1], [True] * 4, peak[::-1])  # gains must ascend


def test_c3_error_scaling_on_a_diagonal_plant_against_the_closed_form_window():
    """B = 1000 I, A1 = A0 = 0: a per-axis gain k is stable iff k lies in the real window (k-, k+) of
    siso_window (closed form, docs/theorem1.md), so at a fixed omega0 the gains above k+ are unstable and the scalar
    beta0 window is (k-, k+) / 1000; with omega0 = 30 k every gain stays inside it and the error falls."""
    from mpadrc.linear import as_linearization
    from mpadrc.linear.tuning import siso_window

    lin = as_linearization(np.diag([1000.0, 1000.0, 1000.0]))
    p, w0 = 80.0, 3e4
    kl, kh = siso_window(p, w0)
    gains = [1e3, 1e4, 1e5, 1e6]
    e = cl.error_scaling(lin, p, w0, gains, 30.0, wing="toy", model="B = 1000 I")
    assert e.fixed_stable == tuple(kl < k < kh for k in gains) == (True, True, False, False)
    assert e.fixed_window == pytest.approx((kl / 1000.0, kh / 1000.0), rel=1e-6)
    assert e.omega0 == tuple(30.0 * k for k in gains)
    assert all(e.stable) and e.shrinks
    # omega0 = 0.5 k puts k / omega0 = 2 above k+ ~ 0.878 omega0: every loop unstable, the criterion fails
    bad = cl.error_scaling(lin, p, w0, gains, 0.5)
    assert not any(bad.stable) and not bad.shrinks


def test_c9_c10_absolute_criterion_both_sides():
    amp = (0.1, 0.5, 0.3)
    assert cl.robust_absolute([9e-6, 1e-5, 3.8e-4], amp, 0.01)
    assert not cl.robust_absolute([2e-3, 1e-5, 3.8e-4], amp, 0.01)  # alpha: 2 % of 0.1 rad
    assert cl.robust_absolute([1e-4, 1e-4, 1e-4], (0.1, 0.0, 0.3), 0.01)  # a still axis: the largest amplitude
    assert not cl.robust_absolute([1e-4, 4e-3, 1e-4], (0.1, 0.0, 0.3), 0.01)
    assert not cl.robust_absolute([float("nan")] * 3, amp, 0.01)


class _M:
    def __init__(self, rms, sat=0.0, diverged=False):
        self.rms_error, self.saturation_fraction, self.diverged = tuple(rms), sat, diverged


def test_robustness_decides_by_the_absolute_criterion_and_shows_the_relative_one():
    kw = dict(amplitude=(0.1, 0.5, 0.3), fraction=0.01, ratio=2.0, saturation_max=0.05, changed="sim2")
    # errors of ~1e-5 rad that triple: the relative 2x criterion fails, the absolute one holds
    ok, text = cl.robustness("pd", _M([3e-6, 4e-6, 4e-4]), _M([9e-6, 1.1e-5, 3.8e-4], sat=0.028), **kw)
    assert ok and "absolute criterion met" in text and "relative 2x criterion not met" in text
    # small relative growth but large absolute errors: not robust
    ok, text = cl.robustness("mp", _M([5e-3, 1e-3, 5e-3]), _M([6e-3, 1e-3, 5e-3]), **kw)
    assert not ok and "absolute criterion not met" in text and "relative 2x criterion met" in text
    # saturating or diverging on the changed wing: not robust, whatever the errors
    assert not cl.robustness("mp", _M([1e-5] * 3), _M([1e-5] * 3, sat=1.0), **kw)[0]
    assert not cl.robustness("mp", _M([1e-5] * 3), _M([1e-5] * 3, diverged=True), **kw)[0]


def test_noise_claims_verdict_rests_on_the_noise_level_only_off_the_limit():
    assert cl.at_limit([30.0, 29.8, 32.5], [30.0] * 3) and not cl.at_limit([30.0, 20.0, 30.0], [30.0] * 3)
    assert cl.noise_verdict(True, False, False) == cl.HOLDS
    assert cl.noise_verdict(False, True, True) == cl.OTHER
    assert cl.noise_verdict(False, False, True) == cl.FAILS  # chatters at the limit: no level helps
    assert cl.noise_verdict(False, False, False) == cl.NOT_REPRODUCED  # rests on the assumed level
