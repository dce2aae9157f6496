"""``mpadrc theorem --plant NAME|FILE.py:FUNCTION [--params SET] [--q Q]`` against ``--B/--A1/--A0``, and --window.

The plant path must be the matrix path at the plant's linearization (differential), and bad input one line, exit 2.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import mpadrc
from mpadrc.cli import main

GAINS = ["--p", "80", "--omega0", "3e4", "--beta0", "5"]


def _json(capsys, argv):
    assert main(argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def _matrix_argv(lin) -> list[str]:
    return [
        "--B",
        json.dumps(np.asarray(lin.B).tolist()),
        "--A1",
        json.dumps(np.asarray(lin.A1).tolist()),
        "--A0",
        json.dumps(np.asarray(lin.A0).tolist()),
    ]


@pytest.mark.parametrize("q", [None, "0.3,-0.2", "[0.5, 1.0]"])
def test_plant_equals_its_linearization_given_as_matrices(capsys, q):
    arm = mpadrc.plant("two-link-arm")
    qv = np.zeros(2) if q is None else np.asarray(json.loads(q if q.startswith("[") else f"[{q}]"), dtype=float)
    lin = arm.linearize(qv)
    qarg = [] if q is None else ["--q", q]
    dp = _json(capsys, ["theorem", "--plant", "two-link-arm", *qarg, *GAINS, "--Ts", "1e-5", "--window"])
    dm = _json(capsys, ["theorem", *_matrix_argv(lin), *GAINS, "--Ts", "1e-5", "--window"])
    assert dp["source"] == {
        "kind": "plant",
        "plant": "two-link-arm",
        "params": arm.params_name,
        "q": qv.tolist(),
        "q_source": "the centre of the plant's working range" if q is None else "--q",
        "q_in_working_range": True,
        "qd": [0.0, 0.0],
        "operating_point": "hold (qdd = 0)",
    }
    assert dm["source"] == {"kind": "matrix"}
    dp.pop("source"), dm.pop("source")
    assert dp == dm  # every verdict and number: the same computation on the same matrices
    assert dp["exact"]["stable"] in (True, False) and dp["window"]["intervals"]


def test_plant_with_params_and_a_factory_file(capsys, tmp_path):
    sets = dict(mpadrc.plants.available())["two-link-arm"]
    d = _json(capsys, ["theorem", "--plant", "two-link-arm", "--params", sets[0], *GAINS])
    assert d["source"]["params"] == sets[0]
    f = tmp_path / "myplant.py"
    f.write_text("import mpadrc\n\ndef make(params=None):\n    return mpadrc.plant('two-link-arm', params)\n")
    df = _json(capsys, ["theorem", "--plant", f"{f}:make", *GAINS])
    dn = _json(capsys, ["theorem", "--plant", "two-link-arm", *GAINS])
    assert df["exact"] == dn["exact"] and df["conditions"] == dn["conditions"]


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--plant", "no-such-plant"], "unknown plant 'no-such-plant'"),
        (["--plant", "two-link-arm", "--q", "1,2,3"], "--q must have 2 values"),
        (["--plant", "two-link-arm", "--q", "1,x"], "--q"),
        (["--plant", "two-link-arm", "--B", "[[1]]"], "not allowed with"),
        (["--plant", "two-link-arm", "--wing", "sim1"], "unrecognized arguments: --wing"),
        (["--B", "[[1]]", "--params", "x"], "--params needs --plant"),
        (["--B", "[[1]]", "--q", "0"], "--q is only meaningful with --plant"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, match):
    with pytest.raises(SystemExit) as e:
        rc = main(["theorem", *argv, *GAINS])
        raise SystemExit(rc)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and match in err


def test_window_mixed_sign_diagonal_is_empty_with_the_per_axis_alternative(capsys):
    # the command used to exit 2 ("--window needs diag(B) of one sign"); now the honest empty window
    d = _json(capsys, ["theorem", "--B", "[[1000,0],[0,-1000]]", *GAINS, "--window"])
    w = d["window"]
    assert w["intervals"] == [] and w["alternative"] == "per-axis"
    ((lo, hi),) = w["per_axis_intervals"]
    assert lo == pytest.approx(40.65, abs=0.01) and hi == pytest.approx(2.6334e4, rel=1e-4)
    assert main(["theorem", "--B", "[[1000,0],[0,-1000]]", *GAINS, "--window"]) == 0
    assert "per-axis gain k (beta0_i = k/B_ii) stable on" in capsys.readouterr().out


def test_window_keeps_its_signed_presentation(capsys):
    d = _json(capsys, ["theorem", "--B", "[[-1000]]", *GAINS[:4], "--beta0", "-5", "--window"])
    w = d["window"]
    assert w["sign"] == -1.0 and w["scan"] == [1e-6, 1e8]
    ((a, b),) = w["intervals"]  # signed: -0.0406 .. -26.33, as the command has always printed it
    assert a == pytest.approx(-0.04064953793595127, rel=1e-9) and b == pytest.approx(-26.334109840686686, rel=1e-9)
