"""Campaign runs: local pool == this process bit for bit, journal and resume, interruptions, lost workers,
divergence and ill-conditioning reported, summary quantiles against numpy, the CSV exact."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import signal
from dataclasses import replace

import numpy as np
import pytest
from _campaign_helpers import quick_dict, study
from _progress_helpers import frames

from mpadrc.campaign import CampaignStudy, InlineBackend, LocalBackend, WorkerLost, load_campaign, run_campaign
from mpadrc.campaign.records import RunRecord, metric_columns
from mpadrc.campaign.store import JOURNAL, read_journal
from mpadrc.campaign.summary import QUANTILES, summarize
from mpadrc.cli import main
from mpadrc.config import bundled_file


def bits(records) -> list[str]:
    """Exact, NaN-safe identity of records (JSON floats are repr: every bit)."""
    return [json.dumps(r.as_dict(), sort_keys=True) for r in records]


@pytest.fixture(scope="module")
def quick():
    return study()


@pytest.fixture(scope="module")
def reference(quick):
    return run_campaign(quick, workers=0)


def test_reference_run_is_complete_ordered_and_sane(reference, quick):
    assert reference.complete and reference.runs_total == quick.total_runs == 9
    assert [r.index for r in reference.records] == list(range(9))
    for r in reference.records:
        assert r.status == "ok"
        assert r.note == "" or r.note.startswith("coarse sampling: ") and "fastest controller mode" in r.note, r.note
        assert r.linear_stable is True and r.linear_trusted and r.linear_max_real_part < 0
        assert all(math.isfinite(r.metric(c)) for c in metric_columns(r.axes))
        assert r.steps == round(quick.duration / quick.Ts)
    # common random numbers: the configurations of one sample share the wing and the seeds
    first = reference.records[:3]
    assert len({(r.parameters, r.wind_seed, r.noise_seed) for r in first}) == 1
    assert [k for k, _ in first[0].parameters] == ["span_m", "chord_m", "wing_mass_kg"]  # the wing's own names
    assert len({r.wind_seed for r in reference.records}) == 3
    # the grid point changes the run
    assert first[0].metrics.rms_error != first[1].metrics.rms_error


def test_rerun_in_this_process_is_bit_identical(reference, quick):
    assert bits(run_campaign(quick, workers=0).records) == bits(reference.records)


def test_cli_local_pool_equals_this_process_then_resume_runs_nothing(reference, tmp_path, capsys):
    out = tmp_path / "camp"
    rc = main(
        [
            "sweep",
            "--study",
            str(bundled_file("campaign-quick")),
            "--workers",
            "2",
            "--out",
            str(out),
            "--json",
            "--no-plots",
        ]
    )
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    d = json.loads(cap.out)
    assert d["complete"] and d["runs_done"] == 9 and "local pool, 2 workers" in d["backend"]
    # 2 ms runs of a scenario whose metrics start at 0.1 s: the shortened window is said, first and in the JSON
    assert d["metrics_window"]["start_s"] == 0.002 / 5 and "transient_s = 0.1 s" in d["metrics_window"]["note"]
    first = cap.err.splitlines()[0]
    assert first.startswith("mpadrc sweep: writing campaign") and "metrics from 0.0004 s = duration/5" in first
    assert set(d["groups"]) == {"mp-adrc-workbench beta0_scale=0.5", "mp-adrc-workbench beta0_scale=1", "pd-1e-4"}
    loaded = load_campaign(out)
    assert bits(loaded.records) == bits(reference.records)  # other processes, other order: same bits
    assert {p.name for p in out.iterdir()} >= {JOURNAL, "results.csv", "summary.json"}
    # resume: everything is in the journal, nothing runs (no pool is even started)
    rc = main(
        [
            "sweep",
            "--study",
            str(bundled_file("campaign-quick")),
            "--out",
            str(out),
            "--resume",
            "--json",
            "--no-plots",
            "--no-progress",
        ]
    )
    cap = capsys.readouterr()
    assert rc == 0 and json.loads(cap.out)["resumed"] == 9
    # without --resume the folder is refused before anything runs
    rc = main(["sweep", "--study", "quick", "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "--resume" in err


def test_resume_after_stopping_after_k_runs(reference, quick, tmp_path):
    out = tmp_path / "c"
    part = run_campaign(quick, workers=0, out=out, max_new_runs=4)
    assert not part.complete and len(part.records) == 4
    header, recs = read_journal(out / JOURNAL)
    assert header["fingerprint"] == quick.fingerprint() and len(recs) == 4
    rows = list(csv.DictReader(io.StringIO((out / "results.csv").read_text())))
    assert len(rows) == 4  # the tables show what is finished
    assert json.loads((out / "summary.json").read_text())["complete"] is False
    with pytest.raises(ValueError, match="already holds a campaign journal"):
        run_campaign(quick, workers=0, out=out)
    # a torn last line (killed mid-write) is dropped, not fatal
    with (out / JOURNAL).open("a") as fh:
        fh.write('{"index": 4, "sample"')
    done = run_campaign(quick, workers=0, out=out, resume=True)
    assert done.complete and done.resumed == 4
    assert bits(done.records) == bits(reference.records)
    # extend the campaign: samples 0-2 are not rerun and keep their values
    more = run_campaign(quick, workers=0, out=out, resume=True, runs=4)
    assert more.runs_total == 12 and more.resumed == 9
    assert bits(more.records[:9]) == bits(reference.records)
    # another study cannot resume into this folder
    other = study(seed=8)
    with pytest.raises(ValueError, match="different campaign"):
        run_campaign(other, workers=0, out=out, resume=True)


class _InterruptAfter(InlineBackend):
    def __init__(self, k: int, exc: BaseException) -> None:
        self.k, self.exc = k, exc

    def run(self, ctx, specs):
        for i, rec in enumerate(super().run(ctx, specs)):
            if i == self.k:
                raise self.exc
            yield rec


@pytest.mark.parametrize("exc", [KeyboardInterrupt(), WorkerLost("lost")], ids=["ctrl-c", "worker-lost"])
def test_interruption_keeps_the_finished_runs(reference, quick, tmp_path, exc):
    out = tmp_path / "c"
    with pytest.raises(type(exc)) as info:
        run_campaign(quick, backend=_InterruptAfter(3, exc), out=out)
    part = info.value.partial_result
    assert len(part.records) == 3 and not part.complete
    assert len(read_journal(out / JOURNAL)[1]) == 3
    done = run_campaign(quick, workers=0, out=out, resume=True)
    assert done.resumed == 3 and bits(done.records) == bits(reference.records)


class _KillOneWorker(LocalBackend):
    def run(self, ctx, specs):
        for i, rec in enumerate(super().run(ctx, specs)):
            yield rec
            if i == 1:
                pid = next(iter(self._pool._processes))
                os.kill(pid, signal.SIGKILL)


def test_a_really_lost_worker_keeps_the_finished_runs(reference, quick, tmp_path):
    out = tmp_path / "c"
    be = _KillOneWorker(2)
    try:
        with pytest.raises(WorkerLost):
            run_campaign(quick, backend=be, out=out)
    finally:
        be.close()
    kept = read_journal(out / JOURNAL)[1]
    assert len(kept) >= 2
    done = run_campaign(quick, workers=0, out=out, resume=True)
    assert done.complete and bits(done.records) == bits(reference.records)


def test_csv_holds_every_value_exactly(reference, tmp_path):
    rows = list(csv.DictReader(io.StringIO(reference.csv())))
    assert [int(r["index"]) for r in rows] == list(range(9))
    for row, rec in zip(rows, reference.records, strict=True):
        for c in metric_columns(rec.axes):
            assert float(row[c]) == rec.metric(c)
        for k, v in rec.parameters:
            assert float(row[f"param.{k}"]) == v
        assert float(row["transient_s"]) == rec.metrics.transient_s
        assert float(row["linear_max_real_part"]) == rec.linear_max_real_part
        assert row["status"] == "ok" and row["linear_stable"] == "true"
    assert rows[0]["gain.beta0_scale"] == "0.5" and rows[2]["gain.beta0_scale"] == ""
    assert list(rows[0])[5:10] == [
        "gain.beta0_scale",
        "param.span_m",
        "param.chord_m",
        "param.wing_mass_kg",
        "wind_seed",
    ]
    assert "rms_error.alpha" in rows[0] and "rms_error.gamma" in rows[0]


def _nosat_study(tmp_path) -> CampaignStudy:
    src = bundled_file("sim1").read_text().replace("tau_max = 30.0", "tau_max = 1.0e6")
    (tmp_path / "nosat.toml").write_text(src)
    d = quick_dict()
    # Ts = 1 us: the paper's PD is then an unstable sampled loop (stable only below ~0.23 us), and without
    # saturation nothing holds it
    d["campaign"].update(
        scenario=str(tmp_path / "nosat.toml"), controllers=["mp-adrc", "pd-1e-4"], runs=1, Ts=1e-6, duration=0.005
    )
    del d["grid"]
    return CampaignStudy.from_dict(d)


def test_divergence_is_reported_with_its_time_never_as_a_silent_nan(tmp_path):
    res = run_campaign(_nosat_study(tmp_path), workers=0, out=tmp_path / "o")
    mp, pd = res.records
    for r in (mp, pd):
        assert r.status == "diverged" and r.metrics.diverged
        assert r.metrics.divergence_time is not None and 0 < r.metrics.divergence_time < 0.005
        assert "diverged at t =" in r.note and "not finite" in r.note
        assert math.isnan(r.metrics.rms_error[0])
    assert mp.linear_stable is False and mp.linear_max_real_part > 1e4  # Table 2 gains: unstable loop
    assert pd.linear_stable is True and pd.sampled_stable is False  # stable continuous, unstable at 1 us
    g = res.summary.groups["mp-adrc"]
    assert g.n_diverged == 1 and g.first_divergence_time == mp.metrics.divergence_time
    assert g.metrics["rms_error.beta"].quantiles is None and g.metrics["rms_error.beta"].n_excluded == 1
    row = next(csv.DictReader(io.StringIO((tmp_path / "o" / "results.csv").read_text())))
    assert row["rms_error.beta"] == "nan" and row["note"] and row["divergence_time"] != ""
    summ = json.loads((tmp_path / "o" / "summary.json").read_text())  # strict JSON, nulls explained by counts
    assert summ["groups"]["mp-adrc"]["metrics"]["rms_error.beta"]["q50"] is None


def test_ill_conditioned_and_failing_runs_are_statuses(monkeypatch, quick):
    import mpadrc.linear

    def singular(*a, **k):
        raise ValueError("B must be nonsingular (Assumption 3); condition number 1e+13")

    monkeypatch.setattr(mpadrc.linear, "as_linearization", singular)
    res = run_campaign(quick, workers=0, runs=1)
    for r in res.records:
        assert r.status == "ill-conditioned" and r.linear_stable is None
        assert r.B_condition is not None and r.B_condition > 1 and "condition number" in r.note
        assert math.isfinite(r.metrics.rms_error[1])  # the simulation itself ran
    monkeypatch.undo()

    import mpadrc.sim.scenario

    def boom(self, *a, **k):
        raise RuntimeError("simulated failure\nsecond line")

    monkeypatch.setattr(mpadrc.sim.scenario.Scenario, "run", boom)
    res = run_campaign(quick, workers=0, runs=1)
    assert all(r.status == "error" and r.note == "RuntimeError: simulated failure" for r in res.records)
    assert all(r.axes == ("alpha", "beta", "gamma") and math.isnan(r.metric("rms_error.beta")) for r in res.records)
    assert all(g.n_error == g.n for g in res.summary.groups.values())


def test_summary_quantiles_match_numpy_on_known_data(reference):
    rng = np.random.default_rng(3)
    base = reference.records[0]
    values = rng.lognormal(size=(41, 3))

    def with_metrics(**kw):
        return replace(base.metrics, **kw)

    def at(i):
        return replace(base.spec, index=i)

    recs = [
        replace(base, spec=at(i), metrics=with_metrics(rms_error=tuple(values[i]), saturation_fraction=float(i) / 40))
        for i in range(41)
    ]
    recs.append(replace(base, spec=at(41), status="diverged", metrics=with_metrics(rms_error=(math.nan,) * 3)))
    recs.append(replace(base, spec=at(42), metrics=with_metrics(rms_error=(math.inf, 1.0, 1.0)), linear_stable=False))
    s = summarize(recs, runs_total=50)
    g = s.groups[base.configuration]
    m = g.metrics["rms_error.alpha"]
    np.testing.assert_array_equal(m.quantiles, np.quantile(values[:, 0], QUANTILES))
    assert m.mean == np.mean(values[:, 0]) and m.n_finite == 41 and m.n_excluded == 2
    beta = g.metrics["rms_error.beta"]
    np.testing.assert_array_equal(beta.quantiles, np.quantile(np.append(values[:, 1], 1.0), QUANTILES))
    sat = g.metrics["saturation_fraction"]
    expected = np.quantile(np.append(np.arange(41) / 40, base.metrics.saturation_fraction), QUANTILES)
    np.testing.assert_array_equal(sat.quantiles, expected)
    assert g.n == 43 and g.n_diverged == 1 and g.fraction_stable == 42 / 43  # the diverged copy keeps a stable verdict
    assert not s.complete and s.as_dict()["runs_total"] == 50
    d = m.as_dict()
    assert list(d)[:5] == ["q05", "q25", "q50", "q75", "q95"]


def test_records_round_trip_exactly(reference):
    for r in reference.records:
        assert RunRecord.from_dict(json.loads(json.dumps(r.as_dict()))) == r
    with pytest.raises(ValueError, match="keys differ"):
        RunRecord.from_dict({"index": 1})


def test_progress_counts_resumed_runs_from_the_start_in_plain_lines(quick, tmp_path, capsys):
    """Off a terminal the bar is a line per tenth of the runs; a resumed campaign's bar starts at the runs it read
    back and its total is the whole campaign.  progress=True draws on stderr, False nowhere."""
    out = tmp_path / "camp"
    run_campaign(quick, workers=0, out=out, max_new_runs=2, progress=False)
    assert capsys.readouterr().err == ""
    run_campaign(quick, workers=0, out=out, resume=True, max_new_runs=2, progress=True)
    assert [(p, d, t) for p, d, t, _ in frames(capsys.readouterr().err)] == [("campaign", 3, 9), ("campaign", 4, 9)]
    buf = io.StringIO()
    run_campaign(quick, workers=0, out=out, resume=True, progress=buf)
    assert "\r" not in buf.getvalue()
    assert [(p, d, t) for p, d, t, _ in frames(buf.getvalue())] == [("campaign", d, 9) for d in range(5, 10)]


def test_bad_api_arguments(quick, tmp_path):
    with pytest.raises(ValueError, match="workers"):
        run_campaign(quick, workers=-1)
    with pytest.raises(ValueError, match="runs"):
        run_campaign(quick, runs=0)
    with pytest.raises(ValueError, match="max_new_runs"):
        run_campaign(quick, workers=0, max_new_runs=-2)
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match="not a folder"):
        run_campaign(quick, workers=0, out=tmp_path / "file")
    with pytest.raises(ValueError, match="parent folder does not exist"):
        run_campaign(quick, workers=0, out=tmp_path / "no" / "such")
    with pytest.raises(ValueError, match="workers does not apply"):
        run_campaign(quick, workers=2, scheduler="tcp://127.0.0.1:1")


def test_cli_text_table_shows_the_summary_to_4_digits_with_units(reference):
    """``mpadrc sweep``'s text: the median and q95 of each group on every axis of the plant (not only the second),
    to 4 significant digits, the unit in the header."""
    from mpadrc.campaign.records import axes_of
    from mpadrc.cli.sweep import _table

    axes = axes_of(reference.records)
    assert len(axes) == 3  # the wing: alpha, beta, gamma
    text = _table(reference)
    lines = text.splitlines()
    for axis in axes:
        assert f"rms {axis} median (rad)" in lines[1] and f"{axis} q95 (rad)" in lines[1]
    head_m = _table(reference, units=("m", "m", "s")).splitlines()[1]
    assert f"rms {axes[0]} median (m)" in head_m and f"rms {axes[2]} median (s)" in head_m
    for name, g in reference.summary.groups.items():
        (row,) = (line for line in lines if line.startswith(name + " "))
        toks = row.split()[-2 * len(axes) :]
        for k, axis in enumerate(axes):
            med, q95 = toks[2 * k : 2 * k + 2]
            for tok, v in (
                (med, g.metrics[f"rms_error.{axis}"].quantiles[2]),
                (q95, g.metrics[f"rms_error.{axis}"].quantiles[4]),
            ):
                assert abs(float(tok) - v) <= 5e-4 * abs(v) * (1 + 1e-12), (name, axis, tok, v)
                assert len(tok.split("e")[0].lstrip("-").replace(".", "").lstrip("0")) <= 4
