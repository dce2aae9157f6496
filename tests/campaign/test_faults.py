"""The faults of a campaign, each injected for real: the workers or the scheduler of a local Dask cluster killed
with SIGKILL, a journal tampered with line by line, a journal header cut short or corrupt, a full disk, a factory
plant edited between an interruption and ``--resume``, Ctrl-C while ``mpadrc`` starts, two campaigns into one
folder, an output folder that cannot be written.  Each time: the documented exit code, one line (and nothing
after it), and ``--resume`` (or the documented recovery) then giving the uninterrupted ``results.csv`` byte for
byte.  Every wait is bounded."""

from __future__ import annotations

import errno
import json
import os
import random
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from _proc_helpers import env, start, wait_for

from mpadrc.campaign import load_campaign_study, run_campaign
from mpadrc.campaign import runner as runner_mod
from mpadrc.campaign import store as store_mod
from mpadrc.campaign.backends import InlineBackend
from mpadrc.campaign.plan import RunSpec
from mpadrc.campaign.records import AXIS_METRICS, RunRecord
from mpadrc.campaign.store import JOURNAL, LOCK_FILE, read_journal
from mpadrc.cli import main
from mpadrc.config import bundled_file
from mpadrc.errors import InputError

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="POSIX signals, flock and /proc")

STUDY = bundled_file("campaign-quick")
RUNS = 2  # samples: 3 configurations each, 6 runs
ARGS = ["--study", str(STUDY), "--runs", str(RUNS), "--no-plots", "--no-progress"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> bytes:
    """The uninterrupted campaign's results.csv, as written to a folder."""
    out = tmp_path_factory.mktemp("ref") / "c"
    run_campaign(STUDY, workers=0, runs=RUNS, out=out)
    return (out / "results.csv").read_bytes()


def partial(out, k: int = 4) -> None:
    """A campaign of which ``k`` runs are journaled (the rest to do)."""
    run_campaign(STUDY, workers=0, runs=RUNS, out=out, max_new_runs=k)


def resume(out) -> bytes:
    run_campaign(STUDY, workers=0, runs=RUNS, out=out, resume=True)
    return (out / "results.csv").read_bytes()


def err_lines(capsys) -> list[str]:
    return capsys.readouterr().err.splitlines()


@pytest.fixture
def inline(monkeypatch):
    """``mpadrc sweep`` runs in this process (no pool to start): the CLI's messages are what is tested."""
    monkeypatch.setattr(runner_mod, "_backend", lambda workers, scheduler: InlineBackend())


# ------------------------------------------------------------------ a journal tampered with (item 3)
def _edit(lines: list[bytes], n: int, fn) -> list[bytes]:
    """``lines`` with line ``n`` (1-based) replaced by ``fn(dict)`` re-encoded (or bytes returned as they are)."""
    out = list(lines)
    new = fn(json.loads(out[n - 1]))
    out[n - 1] = new if isinstance(new, bytes) else json.dumps(new).encode()
    return out


def _set(key, value):
    def fn(d):
        d[key] = value
        return d

    return fn


def _double_key(d):  # the same metric given twice in one object: JSON allows it, the last would win
    text = json.dumps(d)
    twice = '"metrics": {"rms_error": ' + json.dumps([2 * x for x in d["metrics"]["rms_error"]]) + ", "
    assert text.count('"metrics": {') == 1
    return text.replace('"metrics": {', twice).encode()


def _metric(name, fn):
    return lambda d: {**d, "metrics": {**d["metrics"], name: fn(d["metrics"][name])}}


def _parameter(name, fn):
    return lambda d: {**d, "parameters": {**d["parameters"], name: fn(d["parameters"][name])}}


def _not_utf8(d):
    return json.dumps(d).replace('"ok"', '"o\udcffk"').encode("utf-8", "surrogateescape")


TAMPER = {  # what the fault trials did -> the words of the refusal
    "index-moved": (_set("index", 5), "run 5 has sample = 0, its plan 1"),
    "index-negative": (_set("index", -1), "index: expected an integer >= 0, got -1"),
    "steps-not-a-number": (_set("steps", "many"), "steps: expected an integer >= 0, got 'many'"),
    "unknown-controller": (
        lambda d: {
            **d,
            "controller": "pd-typo",
            "configuration": d["configuration"].replace(d["controller"], "pd-typo"),
        },
        "has controller = 'pd-typo', its plan",
    ),
    "controller-without-its-label": (
        _set("controller", "pd-typo"),
        "configuration: 'mp-adrc-workbench beta0_scale=1' is not that of its controller and grid point",
    ),
    "configuration-changed": (_set("configuration", "pd-1e-4"), "configuration: 'pd-1e-4' is not that of"),
    "metric-twice": (_double_key, "the key 'rms_error' is given twice"),
    "metric-doubled-length": (_metric("rms_error", lambda v: v * 2), "metrics.rms_error: expected 3 numbers"),
    "metric-not-a-number": (_metric("saturation_fraction", str), "metrics.saturation_fraction: expected a number"),
    "parameter-changed": (_parameter("span_m", lambda v: v * 1.01), "has parameter span_m = "),
    "parameter-removed": (
        lambda d: {**d, "parameters": {}},
        "has the parameters [], its plan ['chord_m', 'span_m', 'wing_mass_kg']",
    ),
    "status-unknown": (_set("status", "fine"), "status: expected one of ok, diverged"),
    "seed-changed": (lambda d: {**d, "wind_seed": d["wind_seed"] + 1}, "has wind_seed = "),
    "not-utf8": (_not_utf8, "not UTF-8 text"),
    "line-repeated": (None, "run 0 is also on line 2"),
}


@pytest.mark.parametrize("fault", list(TAMPER))
def test_a_tampered_journal_is_refused_naming_the_line_and_deleting_it_redoes_that_run(
    fault, tmp_path, capsys, reference
):
    out = tmp_path / "c"
    partial(out)
    path = out / JOURNAL
    lines = path.read_bytes().split(b"\n")[:-1]  # header + 4 records
    fn, words = TAMPER[fault]
    n = 3 if fault != "line-repeated" else len(lines) + 1
    bad = lines + [lines[1]] if fault == "line-repeated" else _edit(lines, n, fn)
    if fault == "index-moved":
        n = 2
        bad = _edit(lines, 2, fn)  # run 0's line now says it is run 5 (of sample 1)
    path.write_bytes(b"\n".join(bad) + b"\n")
    before = path.read_bytes()
    with pytest.raises(InputError, match=f"line {n}: ") as info:
        run_campaign(STUDY, workers=0, runs=RUNS, out=out, resume=True)
    msg = str(info.value)
    assert words in msg and "\n" not in msg and "delete that line" in msg, msg
    # the command: exit 2, that one line and nothing else; nothing was run or rewritten
    assert main(["sweep", *ARGS, "--workers", "1", "--out", str(out), "--resume"]) == 2
    lines_err = err_lines(capsys)
    assert lines_err == [f"mpadrc sweep: error: {msg}"]
    assert path.read_bytes() == before
    # the documented recovery: delete that line; resume redoes that run and gives the uninterrupted table
    path.write_bytes(b"\n".join(bad[: n - 1] + bad[n:]) + b"\n")
    assert resume(out) == reference


def test_every_record_field_is_type_checked():
    """The table of field types covers every field of RunRecord (a new field cannot escape the check)."""
    from dataclasses import fields

    from mpadrc.campaign.records import _FIELD_KINDS, _JOURNAL_KEYS, _METRIC_KINDS
    from mpadrc.sim.result import Metrics

    checked = set(_FIELD_KINDS) | {"axes", "gains", "parameters", "metrics"}
    assert checked == set(_JOURNAL_KEYS)  # every key of a journal line
    own = {f.name for f in fields(RunRecord)} - {"spec"}  # the record's own fields, and the plan's
    assert own | {f.name for f in fields(RunSpec)} | {"configuration"} == checked
    assert set(_METRIC_KINDS) | set(AXIS_METRICS) == {f.name for f in fields(Metrics)}


# ------------------------------------------------------------------ the journal header (item 5)
@pytest.mark.parametrize("cut", [0, 1, 17, 60], ids=["empty", "1-byte", "17-bytes", "60-bytes"])
def test_a_header_cut_short_holds_no_run_and_resume_starts_over(cut, tmp_path, capsys, inline, reference):
    """What a full disk left with the header written in place: the folder is usable again with --resume."""
    out = tmp_path / "c"
    partial(out, 1)
    path = out / JOURNAL
    path.write_bytes(path.read_bytes()[:cut])
    assert main(["sweep", *ARGS, "--workers", "1", "--out", str(out), "--resume"]) == 0
    assert (out / "results.csv").read_bytes() == reference
    assert read_journal(path)[0]["journal"] == "mpadrc-campaign-journal"


def test_a_corrupt_header_is_one_line_saying_how_to_recover(tmp_path, capsys, inline, reference):
    out = tmp_path / "c"
    partial(out, 2)
    path = out / JOURNAL
    data = path.read_bytes()
    path.write_bytes(b'{"fingerprint": "x' + data[data.index(b"\n") :])  # a complete but broken line 1
    assert main(["sweep", *ARGS, "--workers", "1", "--out", str(out), "--resume"]) == 2
    (line,) = err_lines(capsys)
    assert "line 1 is not a campaign journal header" in line and "move the file away" in line
    path.rename(out / "runs.jsonl.broken")  # the recovery it names
    assert main(["sweep", *ARGS, "--workers", "1", "--out", str(out)]) == 0
    assert (out / "results.csv").read_bytes() == reference


def test_a_failed_header_write_leaves_no_journal(tmp_path, monkeypatch, reference):
    """ENOSPC while the header is written: it is written to a temporary file first, so nothing is left."""
    out = tmp_path / "c"
    real = os.fsync

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(store_mod.os, "fsync", full)
    with pytest.raises(OSError):
        run_campaign(STUDY, workers=0, runs=RUNS, out=out)
    monkeypatch.setattr(store_mod.os, "fsync", real)
    assert sorted(p.name for p in out.iterdir()) == []  # no journal, no temporary file, no lock left
    run_campaign(STUDY, workers=0, runs=RUNS, out=out)  # a new campaign, not a resume: the folder is clean
    assert (out / "results.csv").read_bytes() == reference


# ------------------------------------------------------------------ a full disk while runs are journaled
def test_a_full_disk_is_one_line_with_the_runs_kept_and_resume_continues(
    tmp_path, monkeypatch, capsys, inline, reference
):
    out = tmp_path / "c"
    real = store_mod._write_all
    calls = []

    def fill_up(fd, data):  # the third record: half of it reaches the disk, then ENOSPC
        calls.append(1)
        if len(calls) == 3:
            os.write(fd, data[: len(data) // 2])
            raise OSError(errno.ENOSPC, "No space left on device", str(out / JOURNAL))
        real(fd, data)

    monkeypatch.setattr(store_mod, "_write_all", fill_up)
    assert main(["sweep", *ARGS, "--workers", "1", "--out", str(out)]) == 3
    lines = err_lines(capsys)
    assert len(lines) == 2 and lines[0].startswith("mpadrc sweep: writing campaign"), lines
    assert lines[1].startswith(
        f"mpadrc sweep: error: No space left on device ({out / JOURNAL}); "
        f"2 of 6 runs are kept in {out}/; continue with: mpadrc sweep "
    )
    assert lines[1].endswith(" --resume")
    assert (out / JOURNAL).read_bytes().endswith(b"\n") and len(read_journal(out / JOURNAL)[1]) == 2  # cut back
    monkeypatch.setattr(store_mod, "_write_all", real)
    assert main(["sweep", *ARGS, "--workers", "1", "--out", str(out), "--resume"]) == 0
    assert (out / "results.csv").read_bytes() == reference


# ------------------------------------------------------------------ a factory edited between runs (item 4)
FACTORY = """
import dataclasses
import json
import pathlib

import mpadrc

HERE = pathlib.Path(__file__).parent


def make_plant(params=None):
    wing = mpadrc.plant("wing", params)
    extra = HERE / "mass.json"
    if extra.exists():  # a value read from a file beside the factory: its source text stays the same
        mass = json.loads(extra.read_text())
        wing = dataclasses.replace(wing, params=wing.params.with_changes(ornithopter_mass_kg=mass))
    return wing
"""


def test_an_edited_factory_is_another_campaign(tmp_path):
    factory = tmp_path / "wingf.py"
    factory.write_text(FACTORY)
    spec = f"{factory}:make_plant"

    def load():
        return load_campaign_study(STUDY, plant=spec).with_runs(RUNS)

    ref = run_campaign(load(), workers=0, out=tmp_path / "ref")
    out = tmp_path / "c"
    run_campaign(load(), workers=0, out=out, max_new_runs=2)
    # the source edited (a comment is enough: what the runs depend on is the file's text)
    factory.write_text(FACTORY + "# tuned\n")
    with pytest.raises(InputError, match="different campaign"):
        run_campaign(load(), workers=0, out=out, resume=True)
    factory.write_text(FACTORY)
    # the built plant's parameters changed without a change of the source
    (tmp_path / "mass.json").write_text("0.5")
    with pytest.raises(InputError, match="different campaign"):
        run_campaign(load(), workers=0, out=out, resume=True)
    (tmp_path / "mass.json").unlink()
    done = run_campaign(load(), workers=0, out=out, resume=True)
    assert done.resumed == 2 and (out / "results.csv").read_bytes() == (ref.out_dir / "results.csv").read_bytes()


# ------------------------------------------------------------------ two campaigns into one folder (item 9)
HOLDER = """
    import sys, time
    from mpadrc.campaign.store import lock_folder
    with lock_folder(sys.argv[1]):
        print("held", flush=True)
        time.sleep(60)
"""


def test_a_folder_in_use_is_refused_naming_the_pid(tmp_path, capsys, inline, reference):
    out = tmp_path / "c"
    partial(out)
    holder = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(HOLDER), str(out)], stdout=subprocess.PIPE, text=True, env=env()
    )
    try:
        assert holder.stdout.readline() == "held\n"
        before = (out / JOURNAL).read_bytes()
        assert main(["sweep", *ARGS, "--workers", "1", "--out", str(out), "--resume"]) == 2
        (line,) = err_lines(capsys)
        assert line == (
            f"mpadrc sweep: error: --out: {out} is in use by another campaign (pid {holder.pid} holds "
            f"{out / LOCK_FILE}); wait for it to end or use another folder"
        )
        assert (out / JOURNAL).read_bytes() == before
    finally:
        holder.kill()
        holder.wait(timeout=10)
    # the holder is gone (killed: the kernel released its lock, its file stays): the next resume runs
    assert (out / LOCK_FILE).read_text() == f"{holder.pid}\n"
    assert main(["sweep", *ARGS, "--workers", "1", "--out", str(out), "--resume"]) == 0
    assert (out / "results.csv").read_bytes() == reference
    assert not (out / LOCK_FILE).exists()  # and a finished sweep leaves no lock file


def test_a_finished_or_interrupted_campaign_leaves_no_lock_file(tmp_path, reference):
    """runs.lock exists while the folder is written (with the writer's pid) and is gone afterwards."""
    from mpadrc.campaign.store import lock_folder

    out = tmp_path / "c"
    run_campaign(STUDY, workers=0, runs=RUNS, out=out)
    assert (out / "results.csv").read_bytes() == reference and not (out / LOCK_FILE).exists()
    with pytest.raises(KeyboardInterrupt), lock_folder(out):
        assert (out / LOCK_FILE).read_text() == f"{os.getpid()}\n"
        raise KeyboardInterrupt
    assert not (out / LOCK_FILE).exists()
    with lock_folder(out), lock_folder(out):  # re-entrant: the inner block does not remove it
        pass
    assert not (out / LOCK_FILE).exists()


def test_a_lock_file_removed_while_it_is_locked_is_taken_again(tmp_path, monkeypatch):
    """The holder removes runs.lock before it unlocks: a process that opened the old file and then got its lock
    holds the lock of a file no one else sees, so it opens the path again (same inode as the path, checked)."""
    import fcntl

    out = tmp_path / "c"
    out.mkdir()
    calls = []
    real = fcntl.flock

    class Racing:
        LOCK_EX, LOCK_NB, LOCK_UN = fcntl.LOCK_EX, fcntl.LOCK_NB, fcntl.LOCK_UN

        @staticmethod
        def flock(fd, op):
            calls.append(os.fstat(fd).st_ino)
            if len(calls) == 1:  # the holder lets go between our open and our flock: unlinks, another creates
                (out / LOCK_FILE).unlink()
                (out / LOCK_FILE).write_text("")
            return real(fd, op)

    fd = store_mod._acquire(Racing, out / LOCK_FILE, out, "--out")
    try:
        assert len(calls) == 2 and calls[0] != calls[1]
        assert os.fstat(fd).st_ino == os.stat(out / LOCK_FILE).st_ino == calls[1]
    finally:
        os.close(fd)


@pytest.mark.slow
def test_two_resumes_at_once_one_runs_the_other_is_refused(tmp_path, capsys, reference):
    out = tmp_path / "c"
    partial(out, 1)
    proc = start(["sweep", *ARGS, "--workers", "1", "--out", str(out), "--resume"], tmp_path / "log", cwd=tmp_path)
    try:
        wait_for(lambda: "resuming" in (tmp_path / "log").read_text(), 120, proc, "the first resume's line")
        assert main(["sweep", *ARGS, "--workers", "1", "--out", str(out), "--resume"]) == 2
        (line,) = err_lines(capsys)
        assert f"is in use by another campaign (pid {proc.pid} holds" in line
        assert proc.wait(timeout=300) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert (out / "results.csv").read_bytes() == reference
    assert len(read_journal(out / JOURNAL)[1]) == 6  # every run once


# ------------------------------------------------------------------ an output folder that cannot be written
@pytest.mark.parametrize("where", ["/proc/mpadrc-x", "/proc/sys/mpadrc-x"])
def test_an_unwritable_out_is_one_line_before_any_work(where, capsys):
    assert main(["sweep", *ARGS, "--workers", "1", "--out", where]) == 2
    (line,) = err_lines(capsys)
    assert line.startswith("mpadrc sweep: error: --out: ") and "/proc" in line


# ------------------------------------------------------------------ Ctrl-C while mpadrc starts (item 6)
def _importing_numpy(pid: int) -> bool:
    """numpy's extension is mapped into ``pid``: Python's own start-up (``site``) is over and the command's modules
    are loading (``import mpadrc`` and ``mpadrc.cli`` import no numpy; the command's module does, inside main)."""
    try:
        with open(f"/proc/{pid}/maps") as fh:
            return "_multiarray_umath" in fh.read()
    except OSError:
        return False


@pytest.mark.parametrize("command", ["sweep", "report"])
def test_ctrl_c_during_start_up_is_one_line_and_130(command, tmp_path):
    rng = random.Random(2400 + len(command))
    args = {
        "sweep": ["sweep", *ARGS, "--workers", "1", "--out", str(tmp_path / "c")],
        "report": ["report", "--quick", "--out", str(tmp_path / "r")],
    }[command]
    for trial in range(3):
        log = tmp_path / f"log{trial}"
        proc = start(args, log, cwd=tmp_path)
        try:
            wait_for(lambda p=proc: _importing_numpy(p.pid), 60, proc, "the command's imports")
            time.sleep(rng.uniform(0.0, 0.4))  # somewhere in the imports of the command's modules
            os.killpg(proc.pid, signal.SIGINT)
            rc = proc.wait(timeout=120)
        finally:
            if proc.poll() is None:
                proc.kill()
        text = log.read_text()
        lines = text.splitlines()
        assert rc == 130, text
        assert "Traceback" not in text and lines, text
        assert lines[-1] == f"mpadrc {command}: interrupted" or lines[-1].startswith(
            f"mpadrc {command}: stopped by SIGINT"
        ), text
        assert len(lines) <= 2, text  # at most the command's own first line before it


# ------------------------------------------------------------------ a local Dask cluster losing its workers
def _cluster(tmp_path, workers: int = 2):
    """``dask scheduler`` and ``workers`` x ``dask worker --no-nanny`` on 127.0.0.1 only; returns
    (address, scheduler process, worker processes) once every worker has registered."""
    pytest.importorskip("distributed")
    sfile = tmp_path / "scheduler.json"
    slog = (tmp_path / "scheduler.log").open("w")
    sched = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "distributed.cli.dask_scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--no-dashboard",
            "--scheduler-file",
            str(sfile),
        ],
        stdout=slog,
        stderr=subprocess.STDOUT,
        env=env(),
        start_new_session=True,
    )
    procs = [sched]
    try:
        wait_for(lambda: sfile.exists() and sfile.stat().st_size > 0, 60, sched, "the scheduler file")
        time.sleep(0.2)
        address = json.loads(sfile.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        logs = [tmp_path / f"worker{i}.log" for i in range(workers)]
        for lg in logs:
            procs.append(
                subprocess.Popen(
                    [
                        sys.executable,
                        "-m",
                        "distributed.cli.dask_worker",
                        address,
                        "--no-nanny",
                        "--nthreads",
                        "1",
                        "--no-dashboard",
                        "--host",
                        "127.0.0.1",
                    ],
                    stdout=lg.open("w"),
                    stderr=subprocess.STDOUT,
                    env=env(),
                    start_new_session=True,
                )
            )
        wait_for(lambda: all("Registered to" in lg.read_text() for lg in logs), 90, None, "the workers")
    except BaseException:
        _stop(procs)
        raise
    return address, sched, procs[1:]


def _stop(procs) -> None:
    for p in procs:
        if p.poll() is None:
            p.kill()
        p.wait(timeout=10)


@pytest.mark.slow
@pytest.mark.parametrize("lose", ["workers", "scheduler"])
def test_a_dask_sweep_that_loses_its_cluster_ends_with_one_line_and_resumes(lose, tmp_path, monkeypatch, reference):
    address, sched, workers = _cluster(tmp_path)
    out = tmp_path / "c"
    monkeypatch.setenv("MPADRC_WORKER_WAIT", "10")
    try:
        proc = start(["sweep", *ARGS, "--scheduler", address, "--out", str(out)], tmp_path / "log", cwd=tmp_path)
        try:
            wait_for(lambda: (out / JOURNAL).exists(), 120, proc, "the journal")  # runs are being submitted
            t0 = time.monotonic()
            for p in workers if lose == "workers" else [sched]:
                os.kill(p.pid, signal.SIGKILL)
            rc = proc.wait(timeout=90)  # 10 s without any worker, plus the polls and the shutdown
            took = time.monotonic() - t0
        finally:
            if proc.poll() is None:
                proc.kill()
    finally:
        _stop([sched, *workers])
    text = (tmp_path / "log").read_text()
    lines = text.splitlines()
    print(f"lost the {lose}: rc {rc} after {took:.1f} s; {text!r}")
    assert rc == 3, text
    assert len(lines) == 2 and lines[0].startswith("mpadrc sweep: writing campaign 'quick'"), text
    why = (
        "dask: no worker on the cluster for 10 s (every worker is gone)"
        if lose == "workers"
        else f"dask: lost the connection to the scheduler at {address}"
    )
    assert lines[1].startswith(f"mpadrc sweep: error: {why}; "), text
    assert f" of 6 runs are kept in {out}/; continue with: mpadrc sweep " in lines[1] and lines[1].endswith(
        " --resume"
    ), text
    assert resume(out) == reference  # locally: the same table
