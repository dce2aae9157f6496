"""Absurd magnitudes at the CLI boundary: one line and exit 2, never a traceback or a meaningless verdict.

Every case names the key in its one line, states the range, and writes nothing (issue 24).  The window of a user
magnitude is :data:`mpadrc._validate.MAGNITUDE_MAX` = 1e19 (and its reciprocal), computed from the float range.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from mpadrc.cli import main
from mpadrc.config import bundled_file

ROOT = Path(__file__).resolve().parents[2]
CAMPAIGN_QUICK = bundled_file("campaign-quick")

THEOREM = ["theorem", "--B", "[[2000.0]]", "--p", "80"]
WINDOW = "[1e-19, 1e+19]"


def _listing(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def _one_line_exit_2(argv, capsys, folder: Path) -> str:
    before = _listing(folder)
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "", out[:300]
    assert len(err.strip().splitlines()) == 1, err[:2000]
    assert "Traceback" not in err
    assert _listing(folder) == before, "an error must write nothing"
    return err


@pytest.fixture
def here(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize(
    "argv, needles",
    [
        # a sampled radius at |lambda| Ts ~ 1e-10 is rounding, not stability (it came out as "UNSTABLE, 1")
        (
            ["theorem", "--B", "[[1]]", "--p", "80", "--omega0", "3e4", "--beta0", "1000", "--Ts", "1e-14"],
            ["too small to decide sampled stability"],
        ),
        # the sampled window scan at Ts = 1e-15 used to print 23 spurious stable intervals
        (
            ["tune", "--B", "[[1]]", "--p", "80", "--omega0", "3e4", "--Ts", "1e-15"],
            ["too small to decide sampled stability"],
        ),
        # omega0^3 overflowed into an OverflowError traceback
        (["theorem", "--B", "[[1,0],[0,1]]", "--p", "80", "--omega0", "1e308", "--beta0", "1"], ["--omega0", WINDOW]),
        # (w/w0)^2 overflowed in c0 = |H(j w)|: now past the window at the parse
        (
            ["theorem", "--B", "[[1,0],[0,1]]", "--p", "80", "--omega0", "3e4", "--omega", "1e300", "--beta0", "1"],
            ["--omega", WINDOW],
        ),
        # issue 24: a subnormal omega0 or beta0 made the realization's scale 0 ("array must not contain infs")
        ([*THEOREM, "--omega0", "1e-320", "--beta0", "1"], ["--omega0", WINDOW]),
        ([*THEOREM, "--omega0", "5e-324", "--beta0", "1"], ["--omega0", WINDOW]),
        ([*THEOREM, "--omega0", "3e4", "--beta0", "1e-320"], ["--beta0", WINDOW]),
        # issue 24: Ts = 1e300 made the sampled matrices inf (LinAlgError)
        ([*THEOREM, "--omega0", "3e4", "--beta0", "1", "--Ts", "1e300"], ["--Ts", WINDOW]),
        # inside the window but past the exact ZOH's range: |lambda| Ts > 1e12
        ([*THEOREM, "--omega0", "3e4", "--beta0", "1", "--Ts", "1e19"], ["Ts must be <=", "1e+12"]),
        # issue 24: B of 1e308 overflowed in the products of the analysis
        (
            ["theorem", "--B", "[[1e308,0],[0,1e308]]", "--p", "80", "--omega0", "3e4", "--beta0", "1"],
            ["--B", WINDOW, "--B[0, 0] = 1e+308"],
        ),
        # issue 24: p = 1e200 raised OverflowError (omega0 had a cap, p had none)
        ([*THEOREM, "--omega0", "3e4", "--beta0", "1", "--p", "1e200"], ["--p", WINDOW]),
        # issue 24: a JSON true was read as 1
        ([*THEOREM, "--omega0", "3e4", "--beta0", "true"], ["--beta0", "numbers only"]),
        ([*THEOREM, "--omega0", "3e4", "--beta0", "[1, null]"], ["--beta0", "numbers only"]),
        # issue 24: tune --propose at Ts = 1e300 raised LinAlgError
        (["tune", "--B", "[[2000.0]]", "--Ts", "1e300", "--propose"], ["--Ts", WINDOW]),
        # a JSON value nested 5000 deep (json's decoder would recurse past the limit)
        ([*THEOREM, "--omega0", "3e4", "--beta0", "[" * 5000 + "1" + "]" * 5000], ["--beta0", "nests deeper"]),
        # an integer past int's digit limit
        ([*THEOREM, "--omega0", "3e4", "--beta0", "[" + "9" * 5000 + "]"], ["--beta0", "not valid JSON"]),
    ],
)
def test_extreme_values_give_one_line_and_exit_2(argv, needles, capsys, here):
    err = _one_line_exit_2(argv, capsys, here)
    for needle in needles:
        assert needle in err, err


def test_a_100_kB_argument_is_not_echoed_whole(capsys, here):
    huge = "1," * 50_000 + "x"
    err = _one_line_exit_2([*THEOREM, "--omega0", "3e4", "--beta0", huge], capsys, here)
    assert "--beta0" in err and "..." in err and len(err) < 500


@pytest.mark.parametrize("value", ["1e-320", "-0.0", "0"])
def test_zero_and_subnormal_positive_flags(value, capsys, here):
    err = _one_line_exit_2([*THEOREM, "--omega0", value, "--beta0", "1"], capsys, here)
    assert "--omega0" in err


def test_a_value_at_the_edge_of_the_window_is_accepted(capsys, here):
    """The window's own ends are valid: omega0 = 1e19 and beta0 = 1e-19 give a verdict (exit 0)."""
    assert main([*THEOREM, "--omega0", "1e19", "--beta0", "1e-19", "--json"]) == 0
    out, err = capsys.readouterr()
    assert out.startswith("{") and "Traceback" not in err


def _campaign(folder: Path, edit) -> Path:
    text = edit(CAMPAIGN_QUICK.read_text())
    path = folder / "study.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "edit, needles",
    [
        # issue 24: a grid value of 1e300
        (lambda t: t + "\n[grid.pd]\ntau_d = [1e300]\n", ["[grid.pd] tau_d[0]", WINDOW]),
        (lambda t: t.replace("beta0_scale = [0.5, 1.0]", "beta0_scale = [0.5, 1e300]"), ["beta0_scale[1]", WINDOW]),
        (lambda t: t.replace("beta0_scale = [0.5, 1.0]", "beta0_scale = [5e-324]"), ["beta0_scale[0]", WINDOW]),
        # issue 24: a NUL in the campaign's name (it names the output folder) was "embedded null byte"
        (lambda t: t.replace('name = "quick"', 'name = "q\\u0000x"'), ["[campaign] name", "printable"]),
        (lambda t: t.replace('name = "quick"', f'name = "{"n" * 300}"'), ["[campaign] name", "at most 63"]),
        # issue 24: a TOML file nested 5000 deep was a RecursionError traceback of 3000 lines
        (lambda t: t + "\nz = " + "[" * 5000 + "]" * 5000 + "\n", ["study.toml", "nest too deep"]),
    ],
)
def test_bad_campaign_files_give_one_line_naming_the_key(edit, needles, capsys, here):
    study = _campaign(here, edit)
    err = _one_line_exit_2(["sweep", "--study", str(study), "--out", str(here / "out")], capsys, here)
    for needle in needles:
        assert needle in err, err


def test_a_non_utf8_json_file_is_one_line(capsys, here):
    bad = here / "b.json"
    bad.write_bytes(b"[[\xff\xfe]]")
    err = _one_line_exit_2([*THEOREM, "--omega0", "3e4", "--beta0", f"@{bad}"], capsys, here)
    assert "--beta0" in err and "not a text file" in err


def test_a_scenario_with_a_singular_beta0_names_the_key(capsys, here):
    """A scenario's MP-ADRC entry with beta0 = 0 (Z of Eq. 27 sees no error) is refused when it is built."""
    src = bundled_file("sim1").read_text()
    text = re.sub(r"^beta0 = 5000.0$", "beta0 = 0.0", src, count=1, flags=re.M)
    (here / "s.toml").write_text(text)
    from mpadrc.errors import InputError
    from mpadrc.sim.scenario import load_scenario

    with pytest.raises(InputError, match="beta0 must be nonsingular"):
        load_scenario(here / "s.toml").controller("mp-adrc")
    assert os.listdir(here) == ["s.toml"]
