"""Flags take values with a leading minus sign: the value's own check answers, never argparse's "expected one
argument" (which read ``-1e-3`` as an unknown flag)."""

from __future__ import annotations

import pytest

from mpadrc.cli import main

MP = ["--controller", "mp-adrc", "--p", "80", "--omega0", "3000", "--beta0", "[0.6,0.57,0.023]"]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "--scenario", "sim1", "--Ts", "-1e-3"], "--Ts must be > 0"),
        (["simulate", "--scenario", "sim1", "--Ts", "-.5"], "--Ts must be > 0"),
        (["simulate", "--scenario", "sim1", "--Ts", "-1"], "--Ts must be > 0"),
        (["simulate", "--scenario", "sim1", "--Ts", "-inf"], "--Ts must be finite"),
        (["simulate", "--scenario", "sim1", "--duration", "-2E-1"], "--duration must be > 0"),
        (["simulate", "--scenario", "sim1", "--noise-std", "-1e-3"], "--noise-std must be > 0"),
        (["export", *MP, "--Ts", "-1e-3", "--tau-max", "30", "--out", "OUT"], "--Ts must be > 0"),
        (["export", *MP, "--Ts", "1e-3", "--tau-max", "-3e1", "--out", "OUT"], "tau_max must be"),
        (["export", *MP, "--Ts", "1e-3", "--tau-max", "-1,2,3", "--out", "OUT"], "tau_max must be"),
        (["tune", "--B", "[[1000]]", "--p", "-8e1", "--omega0", "3e4"], "--p must be > 0"),
        (
            [
                "tune",
                "--plant",
                "wing",
                "--params",
                "sim1",
                "--Ts",
                "1e-5",
                "--propose",
                "--q-lo",
                "-0.1,-0.5,-0.3",
                "--q-hi",
                "0.1,0.5,0.3",
                "--tau-max",
                "-1e0",
            ],
            "--tau-max must be > 0",
        ),
        (["theorem", "--B", "[[1000]]", "--p", "80", "--omega0", "-3e4", "--beta0", "1"], "--omega0 must be > 0"),
    ],
)
def test_negative_values_reach_the_value_check(tmp_path, capsys, argv, message):
    argv = [str(tmp_path / "c") if a == "OUT" else a for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "expected one argument" not in err
    assert err.count("\n") == 1 and message in err, err


def test_negative_values_are_used(capsys):
    """Negative vectors and gains parse and are the ones used: a scalar beta0 of -0.1 on B = -1000 (inside the
    window (-0.04065, -26.33): B beta0 = 100), and a run from q0 = (-0.1, 0.1) towards r = (-0.2, -0.1)."""
    import json

    assert main(["tune", "--B", "[[-1000]]", "--p", "80", "--omega0", "3e4", "--beta0", "-1e-1", "--json"]) == 0
    ev = json.loads(capsys.readouterr().out)["evaluation"]
    assert ev["beta0"] == [-0.1] and ev["stable"] is True
    assert (
        main(
            [
                "simulate",
                "--plant",
                "two-link-arm",
                "--controller",
                "pd",
                "--Kp",
                "80,8",
                "--Kv",
                "6,0.5",
                "--tau-d",
                "1e-3",
                "--Ts",
                "1e-3",
                "--duration",
                "0.05",
                "--tau-max",
                "150,15",
                "--q0",
                "-0.1,0.1",
                "--r",
                "-0.2,-1e-1",
                "--json",
                "--no-progress",
            ]
        )
        == 0
    )
    d = json.loads(capsys.readouterr().out)
    assert not d["diverged"] and d["steps"] == 50


def test_tune_help_names_plant_files(capsys):
    with pytest.raises(SystemExit):
        main(["tune", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "FILE.py:FUNCTION" in out and "registered plant" not in out


def test_a_reader_that_stops_early_gets_no_error_line():
    """``mpadrc ... | head``: the pipe closes before the command writes; exit 0 and nothing on stderr (not
    "error: [Errno 32] Broken pipe")."""
    import subprocess
    import sys

    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mpadrc",
            "theorem",
            "--B",
            "[[1000.0]]",
            "--p",
            "80",
            "--omega0",
            "3e4",
            "--beta0",
            "0.15",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.close()  # the reader is gone before the first write
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert "Broken pipe" not in err and "Traceback" not in err, err
