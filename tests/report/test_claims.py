"""Claims (mpadrc.report.sections.claims): typed rows, the verdict vocabulary, quick mode never judging what its runs
cannot support, and C10's criterion reading the PD's feed-forward model from the runs."""

from __future__ import annotations

import pytest

from mpadrc.report.sections import claims as cl


def _claim(cid, verdict, section="simulations", **kw):
    return cl.Claim(cid, f"claim {cid}", "Sec. x", "criterion", "evidence", verdict, section, **kw)


LINKS = {"theorem": "3-theorem-1", "closed_loop": "4-the-exact-closed-loop", "simulations": "6-simulations"}


def test_vocabulary_and_legend():
    assert set(cl.VERDICTS) == {cl.HOLDS, cl.FAILS, cl.OTHER, cl.NOT_REPRODUCED, cl.NOT_EVALUATED,
                                cl.NOT_JUDGED_QUICK}
    assert cl.NOT_REPRODUCED == "not reproduced under the assumptions"
    with pytest.raises(ValueError, match="unknown verdict"):
        _claim("C1", "true")
    sec = cl.claims_section([_claim("C1", cl.HOLDS, "theorem")], LINKS, "mp-adrc", [])
    legend = sec.table("claims_legend")
    assert dict(legend.rows) == cl.VERDICTS                       # every verdict shown with its criterion


def test_quick_mode_marks_simulation_claims_not_judged():
    rows = [_claim("C1", cl.HOLDS, "theorem"), _claim("C2", cl.FAILS, "closed_loop"),
            _claim("C3", cl.FAILS, "closed_loop"), _claim("C4", cl.FAILS, other_tuning="x: meets the criterion"),
            _claim("C5", cl.FAILS), _claim("C8", cl.NOT_REPRODUCED, assumptions=("measurement-noise level",)),
            _claim("C10", cl.HOLDS)]
    full = cl.claims_section(rows, LINKS, "mp-adrc", ["other"])
    quick = cl.claims_section(rows, LINKS, "mp-adrc", ["other"], quick=True)
    fv = dict(zip(full.table("claims").column("id"), full.table("claims").column("verdict"), strict=True))
    qv = dict(zip(quick.table("claims").column("id"), quick.table("claims").column("verdict"), strict=True))
    for cid in ("C1", "C2", "C3"):                                  # linear claims: same criteria, same verdict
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
    runs = {("sim1", "pd-a"): _Run([1.0] * 3), ("sim2", "pd-a"): _Run([5.0] * 3, ff=nominal),
            ("sim1", "pd-exact"): _Run([1.0] * 3), ("sim2", "pd-exact"): _Run([1.1] * 3, ff=own)}
    c = cl._c10(runs, ["pd-a", "pd-exact"], "sim1", "sim2", nominal, own, _robust(runs), "crit")
    assert c.verdict == cl.FAILS and "(pd-a)" in c.claim and nominal in c.evidence
    assert "pd-exact, an upper bound" in c.other_tuning and "meets the criterion" in c.other_tuning
    # runs that do not record the model used the run's own wing: not evaluated, the upper bound stated
    runs = {("sim1", "pd-a"): _Run([1.0] * 3), ("sim2", "pd-a"): _Run([1.1] * 3)}
    c = cl._c10(runs, ["pd-a"], "sim1", "sim2", nominal, own, _robust(runs), "crit")
    assert c.verdict == cl.NOT_EVALUATED
    assert "not recorded: the run's own wing" in c.evidence and "an upper bound" in c.other_tuning
