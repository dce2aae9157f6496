"""The same campaign on a real Dask LocalCluster (loopback TCP): bit-identical to this process and to the
local pool, in the same order, rerun after rerun; a bad or unreachable scheduler is one clear error."""

from __future__ import annotations

import json
import socket

import pytest
from _campaign_helpers import study

from mpadrc.campaign import DaskBackend, run_campaign
from mpadrc.campaign.backends import check_scheduler_address
from mpadrc.cli import main
from mpadrc.errors import InputError

distributed = pytest.importorskip("distributed")


def bits(records) -> list[str]:
    return [json.dumps(r.as_dict(), sort_keys=True) for r in records]


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, protocol="tcp", host="127.0.0.1", dashboard_address=None
    ) as c:
        yield c


@pytest.fixture(scope="module")
def quick():
    return study()


@pytest.fixture(scope="module")
def reference(quick):
    """The local process pool's records (which test_campaign_run also compares with this process's)."""
    return run_campaign(quick, workers=2)


def test_dask_equals_the_local_pool_bit_for_bit_and_reruns_are_identical(cluster, quick, reference):
    assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
    first = run_campaign(quick, scheduler=cluster.scheduler_address)  # an address, as the CLI gives it
    assert "dask cluster at tcp://127.0.0.1" in first.backend
    assert [r.index for r in first.records] == list(range(quick.total_runs))
    assert bits(first.records) == bits(reference.records)
    with distributed.Client(cluster, set_as_default=False) as client:  # a client the caller owns
        again = run_campaign(quick, scheduler=client)
        assert client.status == "running"  # left open
    assert bits(again.records) == bits(first.records)


def test_dask_resume_continues_a_local_journal(cluster, quick, reference, tmp_path):
    out = tmp_path / "c"
    run_campaign(quick, workers=0, out=out, max_new_runs=5)
    done = run_campaign(quick, scheduler=cluster.scheduler_address, out=out, resume=True)
    assert done.resumed == 5 and bits(done.records) == bits(reference.records)


def test_cli_on_the_cluster(cluster, tmp_path, capsys, reference):
    out = tmp_path / "cli"
    rc = main(
        [
            "sweep",
            "--study",
            "quick",
            "--scheduler",
            cluster.scheduler_address,
            "--out",
            str(out),
            "--json",
            "--no-plots",
            "--no-progress",
        ]
    )
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    d = json.loads(cap.out)
    assert d["complete"] and "dask" in d["backend"]
    rc = main(
        [
            "sweep",
            "--study",
            "quick",
            "--scheduler",
            cluster.scheduler_address,
            "--workers",
            "2",
            "--out",
            str(tmp_path / "x"),
        ]
    )
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "--workers" in err and not (tmp_path / "x").exists()


@pytest.mark.parametrize(
    "address",
    ["localhost:8786", "tcp://", "tcp://host", "tcp://h:0", "tcp://h:99999", "http://h:1", "tcp://h:1/x", "nan", ""],
)
def test_bad_scheduler_addresses(address):
    with pytest.raises(InputError, match="^scheduler must be"):
        check_scheduler_address(address)
    with pytest.raises(InputError, match="^--scheduler must be"):
        check_scheduler_address(address, "--scheduler")


def test_unreachable_scheduler_is_one_line(tmp_path, capsys):
    with socket.socket() as s:  # a free loopback port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(ValueError, match="cannot connect"):
        DaskBackend(f"tcp://127.0.0.1:{port}", timeout=2.0)
    rc = main(["sweep", "--study", "quick", "--scheduler", f"tcp://127.0.0.1:{port}", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "cannot connect" in err and not (tmp_path / "o").exists()


def test_dask_runs_a_plant_given_in_python(cluster):
    """The pendulum pair of test_python_study, given as an object: the cluster receives it pickled."""
    import tomllib

    import _pendulums as P

    from mpadrc.campaign import CampaignStudy

    study = CampaignStudy.create(tomllib.loads(P.SCENARIO_TOML), ["ladrc", "pd"], plant=P.pendulum_pair(), **P.STUDY)
    on_cluster = run_campaign(study, scheduler=cluster.scheduler_address)
    assert bits(on_cluster.records) == bits(run_campaign(study, workers=0).records)
