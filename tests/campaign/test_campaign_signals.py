"""Stopping a campaign for real: ``mpadrc sweep`` as a subprocess stopped by SIGINT (to its process group, as
Ctrl-C), SIGTERM and SIGKILL (to the main process, as ``kill``) at seeded random moments.  Each time: the
documented exit code, no process of its tree left after a short grace period, no temporary file left after the
next run, and ``--resume`` giving the uninterrupted run's CSV byte for byte.  Then the pieces alone: the signal
handler (a second signal stops at once), each of the two parent-death mechanisms, the removal of stale
temporary names, and a stopped Dask campaign cancelling its futures."""

from __future__ import annotations

import os
import random
import re
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from _proc_helpers import TreeWatch, env, send, start, wait_for

from mpadrc._procs import pid_alive, remove_stale, temp_name
from mpadrc.campaign import run_campaign
from mpadrc.campaign.store import pyarrow_available
from mpadrc.cli import main
from mpadrc.config import bundled_file

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads the process tree in /proc")

STUDY = bundled_file("campaign-quick")
RUNS = 12  # samples: 3 configurations each, 36 runs (the signal comes after at most 6: 30 remain)
EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGKILL: -signal.SIGKILL}


@pytest.fixture(scope="module")
def reference_csv() -> bytes:
    """The uninterrupted campaign's CSV (this process; the backends' equality is test_campaign_run's)."""
    return run_campaign(STUDY, workers=0, runs=RUNS).csv().encode()


def journal_runs(path) -> int:
    try:
        return max(path.read_text().count("\n") - 1, 0)
    except OSError:
        return 0


@pytest.mark.slow
@pytest.mark.parametrize(
    "sig, group",
    [(signal.SIGINT, True), (signal.SIGTERM, False), (signal.SIGTERM, True), (signal.SIGKILL, False)],
    ids=["SIGINT-group", "SIGTERM", "SIGTERM-group", "SIGKILL"],
)
def test_a_stopped_sweep_leaves_no_process_and_resumes_to_the_same_csv(sig, group, tmp_path, reference_csv):
    """SIGINT to the group is a terminal's Ctrl-C; SIGTERM to the group is systemd's or SLURM's stop."""
    rng = random.Random(1500 + int(sig) + 100 * group)
    after_runs, delay = rng.randint(0, 6), rng.uniform(0.0, 0.2)
    out = tmp_path / "camp"
    proc = start(
        [
            "sweep",
            "--study",
            str(STUDY),
            "--runs",
            str(RUNS),
            "--workers",
            "2",
            "--out",
            str(out),
            "--no-plots",
            "--no-progress",
        ],
        tmp_path / "log",
        cwd=tmp_path,
    )
    watch = TreeWatch(proc.pid)
    try:
        wait_for(lambda: journal_runs(out / "runs.jsonl") >= after_runs, 600, proc, f"{after_runs} finished runs")
        time.sleep(delay)
        assert proc.poll() is None, "the campaign finished before the signal"
        send(proc, sig, group)
        rc = proc.wait(timeout=120)
        watch.poll()
        watch.stop()
        left, waited = watch.wait_gone()
        print(
            f"{sig.name} after {after_runs} runs + {delay:.2f} s: rc {rc}; {len(watch.seen)} processes in the "
            f"tree, all gone {waited:.2f} s after the main process ended"
        )
        assert len(watch.seen) >= 3  # forkserver + 2 workers (+ resource tracker): the tree was seen
        assert left == [], f"processes left: {left}"
    finally:
        watch.kill_left()
        if proc.poll() is None:
            proc.kill()
    assert rc == EXIT[sig], (tmp_path / "log").read_text(errors="replace")[-3000:]  # the sweep's stderr on a miss
    log = (tmp_path / "log").read_text()
    first = log.splitlines()[0]
    assert first.startswith("mpadrc sweep: writing campaign 'quick' in ") and str(out) in first
    if sig != signal.SIGKILL:
        last = log.strip().splitlines()[-1]
        assert last.startswith(f"mpadrc sweep: stopped by {sig.name}; ") and last.endswith(" --resume")
        assert f"--out {out}" in last
    kept = journal_runs(out / "runs.jsonl")
    assert kept >= after_runs

    # the next run: a temporary file of the killed process goes, one of a live process stays
    (out / f".results.csv.tmp-{proc.pid}").write_text("half a table")
    live = subprocess.Popen(["sleep", "60"])
    (out / f".summary.json.tmp-{live.pid}").write_text("{")
    try:
        assert (
            main(
                [
                    "sweep",
                    "--study",
                    str(STUDY),
                    "--runs",
                    str(RUNS),
                    "--workers",
                    "1",
                    "--out",
                    str(out),
                    "--resume",
                    "--no-plots",
                    "--no-progress",
                ]
            )
            == 0
        )
        temps = sorted(p.name for p in out.iterdir() if re.search(r"\.tmp-[0-9]+$", p.name))
        assert temps == [f".summary.json.tmp-{live.pid}"]
    finally:
        live.kill()
        live.wait()
    assert (out / "results.csv").read_bytes() == reference_csv


def _python(code: str, **kw) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code)], stdout=subprocess.PIPE, text=True, env=env(), **kw
    )


HANDLER = """
    import sys, time
    from mpadrc._procs import Interrupted, stop_signals
    with stop_signals():
        try:
            print("ready", flush=True)
            time.sleep(60)
        except Interrupted as exc:
            print("cleanup", exc.name, flush=True)
            if "{slow}" == "slow":
                time.sleep(60)
            sys.exit(exc.exit_code)
"""


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=lambda s: s.name)
def test_the_first_signal_raises_and_gives_its_exit_code_a_second_stops_at_once(sig):
    p = _python(HANDLER.format(slow="fast"))
    assert p.stdout.readline() == "ready\n"
    p.send_signal(sig)
    assert p.stdout.readline() == f"cleanup {sig.name}\n"
    assert p.wait(timeout=30) == 128 + sig
    p = _python(HANDLER.format(slow="slow"))
    assert p.stdout.readline() == "ready\n"
    p.send_signal(sig)
    assert p.stdout.readline() == f"cleanup {sig.name}\n"
    p.send_signal(sig)  # during the (60 s) cleanup
    assert p.wait(timeout=30) == -sig


CHAIN = """
    import multiprocessing, os, sys, time
    from mpadrc import _procs

    def child(main_pid):
        signal_only = {signal_only}
        if signal_only:
            _procs.set_parent_death_signal()
        else:
            _procs.watch_parent(main_pid)
        time.sleep(60)

    if __name__ == "__main__":
        c = multiprocessing.get_context("fork").Process(target=child, args=(os.getpid(),))
        c.start()
        print(c.pid, flush=True)
        time.sleep(60)
"""


@pytest.mark.parametrize("signal_only", [True, False], ids=["pdeathsig", "watchdog"])
def test_each_mechanism_alone_ends_a_child_whose_parent_is_killed(signal_only):
    p = _python(CHAIN.format(signal_only=signal_only))
    child = int(p.stdout.readline())
    time.sleep(0.3)  # let the child arm its mechanism
    assert pid_alive(child)
    p.kill()
    p.wait()
    t0 = time.monotonic()
    while pid_alive(child) and time.monotonic() - t0 < 5:
        time.sleep(0.02)
    gone = not pid_alive(child)
    if not gone:
        os.kill(child, signal.SIGKILL)
    assert gone, "the child outlived its killed parent"


def test_stale_temporaries_are_only_those_of_dead_processes(tmp_path):
    dead = subprocess.Popen(["true"])
    dead.wait()
    live = subprocess.Popen(["sleep", "60"])
    try:
        target = tmp_path / "rep"
        (tmp_path / f".rep.tmp-{dead.pid}").mkdir()
        (tmp_path / f".rep.tmp-{dead.pid}" / "index.html").write_text("half")
        (tmp_path / f".rep.old-{dead.pid}").mkdir()  # a previous report swapped out when the build was killed
        (tmp_path / f".rep.old-{dead.pid}" / "report.json").write_text("{}")
        (tmp_path / f".rep.tmp-{live.pid}").mkdir()  # another build, running
        (tmp_path / ".rep.tmp-x1").mkdir()  # not the pattern
        (tmp_path / f"rep.tmp-{dead.pid}").mkdir()  # not hidden: not ours
        removed = remove_stale(target)
        assert sorted(p.name for p in removed) == sorted([f".rep.old-{dead.pid}", f".rep.tmp-{dead.pid}"])
        assert (target / "report.json").read_text() == "{}"  # put back
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
            [".rep.tmp-x1", f".rep.tmp-{live.pid}", f"rep.tmp-{dead.pid}", "rep"]
        )
        (tmp_path / f".rep.old-{dead.pid}").mkdir()  # now the report exists: a stale old one is removed
        assert [p.name for p in remove_stale(target)] == [f".rep.old-{dead.pid}"]
        assert (target / "report.json").is_file()
        own = tmp_path / temp_name("rep")  # this process's own name cannot be in use before it writes
        own.mkdir()
        assert remove_stale(target) == [own] and not own.exists()
    finally:
        live.kill()
        live.wait()


def test_a_stopped_dask_campaign_cancels_its_futures():
    distributed = pytest.importorskip("distributed")
    from _campaign_helpers import study

    from mpadrc.campaign import DaskBackend
    from mpadrc.campaign.execute import context_for
    from mpadrc.campaign.plan import plan_runs

    quick = study()
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1", dashboard_address=None
    ) as cluster:
        be = DaskBackend(cluster.scheduler_address)
        try:
            gen = be.run(context_for(quick), plan_runs(quick))
            next(gen)
            assert len(cluster.scheduler.tasks) >= 1  # runs in flight
            gen.close()  # what a KeyboardInterrupt in the consuming loop does
            t0 = time.monotonic()
            while cluster.scheduler.tasks and time.monotonic() - t0 < 10:
                time.sleep(0.05)
            assert not cluster.scheduler.tasks
        finally:
            be.close()
        assert be.client.status == "closed"


def test_sweep_without_out_writes_to_sweeps_name_and_says_so_first(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "--study", str(STUDY), "--runs", "1", "--workers", "1", "--no-plots", "--no-progress"]) == 0
    err = capsys.readouterr().err.splitlines()
    # the first line says where (and, these 2 ms runs being shorter than the scenario's transient, where the
    # metrics start)
    assert err[0].startswith("mpadrc sweep: writing campaign 'quick' in sweeps/quick/; metrics from 0.0004 s")
    assert sorted(p.name for p in (tmp_path / "sweeps" / "quick").iterdir()) == sorted(
        ["runs.jsonl", "results.csv", "summary.json"]  # no runs.lock: removed when the sweep ended
        + (["results.parquet"] if pyarrow_available() else [])
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweeps"]  # nothing else in the working directory
