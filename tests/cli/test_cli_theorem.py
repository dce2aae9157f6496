"""``mpadrc theorem``: JSON keys, table, exit codes for every bad input of the issue."""

from __future__ import annotations

import json

import pytest

from mpadrc.cli import main

B3 = "[[1352,0,0],[0,1407,0],[0,0,34914]]"
BASE = ["theorem", "--p", "80", "--omega0", "3e4", "--beta0", "5000"]


def run_json(capsys, argv):
    rc = main(argv + ["--json"])
    out = capsys.readouterr().out
    return rc, json.loads(out)


def test_json_keys_and_types(capsys):
    rc, d = run_json(capsys, BASE + ["--B", B3, "--Ts", "1e-5"])
    assert rc == 0
    keys = ("c0", "eigenvalues_c0Bbeta0", "gershgorin", "conditions", "theorem_holds", "exact", "sampled")
    for key in keys:
        assert key in d
    assert set(d["gershgorin"]) >= {"row_centers", "row_radii", "col_centers", "col_radii", "in_open_rhp"}
    assert all(set(c) >= {"id", "text", "lhs", "rhs", "holds"} for c in d["conditions"])
    assert set(d["exact"]) >= {"stable", "max_real_part", "poles"}
    assert set(d["sampled"]) >= {"stable", "spectral_radius"}
    assert all(len(z) == 2 for z in d["exact"]["poles"]) and len(d["exact"]["poles"]) == 24
    assert all(len(z) == 2 for z in d["eigenvalues_c0Bbeta0"])
    assert d["c0"] == 1.0 and d["theorem_holds"] is True and d["exact"]["stable"] is False


def test_exit_zero_when_theorem_fails_and_c0_options(capsys):
    rc, d = run_json(
        capsys, ["theorem", "--B", "[[-1000]]", "--p", "80", "--omega0", "3e4", "--beta0", "1", "--omega", "3e4"]
    )
    assert rc == 0 and d["theorem_holds"] is False
    assert d["c0"] == pytest.approx(2**-1.5)
    rc, d = run_json(capsys, BASE + ["--B", B3, "--c0", "0.5", "--kappa", "1e9", "--beta0", "[1,2,3]"])
    assert rc == 0 and d["c0"] == 0.5 and d["kappa"] == 1e9 and d["beta0"][2][2] == 3.0


def test_wing_path_and_window(capsys):
    rc, d = run_json(capsys, BASE + ["--plant", "wing", "--params", "sim1", "--q", "0,0,0", "--window"])
    assert rc == 0
    assert d["source"]["kind"] == "plant" and d["source"]["plant"] == "wing" and d["exact"]["stable"] is False
    assert d["source"]["params"] == "gouvea2023-sim1" and "variant" not in d["source"]
    ((lo, hi),) = d["window"]["intervals"]
    assert 0.03 < lo < 0.031 and 0.75 < hi < 0.76


def test_table_output(capsys):
    assert main(BASE + ["--B", B3]) == 0
    out = capsys.readouterr().out
    assert "Theorem 1 holds: yes" in out and "UNSTABLE" in out and "sigma_c0Bbeta0_Lambda" in out


@pytest.mark.parametrize(
    "extra, match",
    [
        (["--B", "[[1,2],[3,4],[5,6]]"], "--B must be a square"),
        (["--B", "[1,2,3]"], "--B must be a square"),
        (["--B", "[[1,2],[2,4]]"], "nonsingular"),
        (["--B", "[[1,NaN],[0,1]]"], "must be finite"),
        (["--B", "[[1,0],[0,Infinity]]"], "must be finite"),
        (["--B", "[[1,0],[0"], "not valid JSON"),
        (["--B", B3, "--A1", "[[1,0],[0,1]]"], "--A1 must be a 3x3"),
        (["--B", B3, "--A0", "[[1,0,0]]"], "--A0 must be a 3x3"),
        (["--B", B3, "--beta0", "[1,2]"], "beta0 as a list must have 3"),
        (["--B", B3, "--beta0", "[[1,2],[3,4]]"], "beta0 as a matrix must be 3x3"),
        (["--B", B3, "--p", "0"], "--p must be > 0"),
        (["--B", B3, "--p", "-80"], "--p must be > 0"),
        (["--B", B3, "--omega0", "-1"], "--omega0 must be > 0"),
        (["--B", B3, "--omega0", "abc"], "--omega0 must be a number"),
        (["--B", B3, "--Ts", "0"], "--Ts must be > 0"),
        (["--B", B3, "--c0", "1.5"], "c0 must be in"),
        (["--plant", "wing", "--params", "sim1", "--q", "0,0"], "--q must have 3 values"),
        (["--plant", "wing", "--params", "sim3", "--q", "0,0,0"], "sim3"),
        (["--plant", "wing", "--variant", "printed"], "unknown variant 'printed'"),
        (["--B", B3, "--q", "0,0,0"], "--q is only meaningful with --plant"),
        (["--B", B3, "--variant", "derived"], "--variant needs --plant"),
    ],
)
def test_bad_input_exit_2_one_line(capsys, extra, match):
    rc = main(BASE + extra)
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("mpadrc theorem: error:")
    assert match in err


@pytest.mark.parametrize(
    "argv",
    [
        ["theorem", "--p", "80", "--omega0", "3e4", "--beta0", "1"],  # neither --B nor --plant
        ["theorem", "--B", "[[1]]", "--plant", "wing", "--p", "80", "--omega0", "3e4", "--beta0", "1"],
        ["theorem", "--B", "[[1]]", "--p", "80", "--omega0", "3e4", "--beta0", "1", "--omega", "1", "--c0", "1"],
    ],
)
def test_argparse_errors_exit_2(capsys, argv):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_wing_is_refused_the_plant_route_names_it(capsys):
    """There is no ``--wing``: argparse refuses it (exit 2, one line on stderr); ``--plant wing --params SET``
    gives the library's numbers (:func:`mpadrc.linear.verdict` and :func:`mpadrc.linear.theorem1` on
    ``mpadrc.plant("wing", SET).linearize(q)``, passed whole rather than as the CLI's B, A1, A0)."""
    import mpadrc
    from mpadrc.linear import theorem1, verdict

    for argv, message in (
        (["--wing", "sim2", "--q", "0,0.3,0"], "one of the arguments --B --plant --B-lo is required"),
        (["--plant", "wing", "--wing", "sim2", "--q", "0,0.3,0"], "unrecognized arguments: --wing sim2"),
    ):
        with pytest.raises(SystemExit) as exc:
            main(BASE + argv)
        err = capsys.readouterr().err
        assert exc.value.code == 2 and err.count("\n") == 1 and message in err, err
    rc, d = run_json(capsys, BASE + ["--plant", "wing", "--params", "sim2", "--q", "0,0.3,0", "--Ts", "1e-5"])
    assert rc == 0
    assert d["source"] == {
        "kind": "plant",
        "plant": "wing",
        "params": "gouvea2023-sim2",
        "q": [0.0, 0.3, 0.0],
        "q_source": "--q",
        "q_in_working_range": True,
        "qd": [0.0, 0.0, 0.0],
        "operating_point": "hold (qdd = 0)",
    }
    lin = mpadrc.plant("wing", "sim2").linearize([0.0, 0.3, 0.0])
    t = theorem1(lin, 80.0, 3e4, 5000.0)
    assert [(c["id"], c["lhs"], c["rhs"], c["holds"]) for c in d["conditions"]] == [
        (c.id, c.lhs, c.rhs, c.holds) for c in t.conditions
    ]
    assert d["theorem_holds"] is t.holds
    v = verdict(lin, 80.0, 3e4, 5000.0, Ts=1e-5)
    assert d["exact"]["max_real_part"] == v.exact.max_real_part
    assert d["exact"]["status"] == v.exact.stability.status == "fails"  # the wing at 5000 is proved unstable
    assert d["exact"]["poles"] == [[z.real, z.imag] for z in v.exact.poles]
    assert v.sampled is not None
    assert d["sampled"]["spectral_radius"] == v.sampled.spectral_radius
    assert d["sampled"]["status"] == v.sampled.stability.status
