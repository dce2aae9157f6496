"""``mpadrc model``: readable table, JSON output, and exit code 2 on bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mpadrc.cli import main
from mpadrc_gouvea2023.plant import WingModel


def test_json_output_matches_the_api(capsys):
    rc = main(["model", "--plant", "wing", "--params", "sim1", "--q", "0.1,0.2,0.3", "--qd", "1,2,3", "--json"])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    wing = WingModel.from_set("gouvea2023-sim1")
    q, qd = [0.1, 0.2, 0.3], [1.0, 2.0, 3.0]
    assert res["params"] == "gouvea2023-sim1" and res["variant"] == "derived"
    np.testing.assert_allclose(res["M"], wing.inertia(q), rtol=1e-15)
    np.testing.assert_allclose(res["C"], wing.coriolis(q, qd), rtol=1e-15)
    np.testing.assert_allclose(res["N"], wing.gravity(q), rtol=1e-15)
    np.testing.assert_allclose(res["B"], wing.input_matrix(q), rtol=1e-15)
    np.testing.assert_allclose(res["eig_M"], np.linalg.eigvalsh(wing.inertia(q)), rtol=1e-12)
    assert res["in_working_range"] is True and "in_envelope" not in res  # the working range is the envelope


def test_appendix_variant_and_default_qd(capsys):
    assert (
        main(
            ["model", "--plant", "wing", "--params", "sim2", "--q", "[0, 0.5, 0]", "--variant", "appendix-a", "--json"]
        )
        == 0
    )
    res = json.loads(capsys.readouterr().out)
    wing = WingModel.from_set("sim2", variant="appendix-a")
    np.testing.assert_allclose(res["M"], wing.inertia([0, 0.5, 0]), rtol=1e-15)
    np.testing.assert_array_equal(res["C"], np.zeros((3, 3)))


def test_table_output(capsys):
    assert main(["model", "--plant", "wing", "--q", "0.1,0.2,0.3"]) == 0
    out = capsys.readouterr().out
    for label in ("M (kg m^2)", "C (kg m^2/s)", "N (N m)", "B = M^-1", "eig(M)"):
        assert label in out
    assert "variant derived" in out


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["model", "--plant", "wing", "--q", "0.1,0.2"], "--q must have 3 values"),
        (["model", "--plant", "wing", "--q", "a,b,c"], "--q must be 3 comma-separated numbers"),
        (["model", "--plant", "wing", "--q", "0,0,0", "--qd", "nan,0,0"], "--qd must be finite"),
        (["model", "--plant", "wing", "--params", "sim9", "--q", "0,0,0"], "unknown parameter set 'sim9'"),
        (["model", "--plant", "wing", "--q", "0,0,0", "--variant", "printed"], "unknown variant 'printed'"),
        (["model", "--plant", "wing", "--q", "0,1.5707963267948966,0"], "singular"),
        (["model"], "--q"),
        (["model", "--q", "0,0,0"], "--plant: required (a NAME of two-link-arm, rigid-body"),
    ],
)
def test_bad_input_exits_2_with_one_line(argv, needle, capsys):
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse errors
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err
    assert needle in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err
