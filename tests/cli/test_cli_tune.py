"""``mpadrc tune``: JSON keys, windows against the library, exit codes, figures."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from mpadrc.cli import main
from mpadrc.linear.tuning import siso_window


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_json_window_matches_closed_form(capsys):
    d = _json(capsys, ["tune", "--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--json"])
    lo, hi = siso_window(80.0, 3e4)
    assert len(d["beta0_window"]) == 1
    assert d["beta0_window"][0] == pytest.approx([lo / 1000.0, hi / 1000.0], rel=1e-7)
    assert "beta0_window_sampled" not in d


def test_json_wing_sampled_per_axis_and_margins(capsys):
    d = _json(
        capsys,
        [
            "tune",
            "--plant",
            "wing",
            "--params",
            "sim1",
            "--q",
            "0,0,0",
            "--p",
            "80",
            "--omega0",
            "3e4",
            "--Ts",
            "1e-6",
            "--direction",
            "per-axis",
            "--beta0",
            "0.15",
            "--json",
        ],
    )
    ((lo, hi),) = d["beta0_window"]
    assert lo == pytest.approx(0.0301, abs=2e-4) and hi == pytest.approx(0.7543, abs=1e-3)
    ((slo, shi),) = d["beta0_window_sampled"]
    assert shi < hi
    assert d["per_axis_window"][0][1] == pytest.approx(2.63e4, rel=2e-3)
    ev = d["evaluation"]
    assert ev["stable"] and len(ev["margins"]["loops"]) == 3


def test_table_output_and_plot_dir(capsys, tmp_path):
    out = tmp_path / "figs"
    assert (
        main(
            [
                "tune",
                "--B",
                "[[1000]]",
                "--p",
                "80",
                "--omega0",
                "3e4",
                "--beta0-range",
                "1e-3,100",
                "--plot-dir",
                str(out),
            ]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "stable on" in text
    names = {p.name for p in out.iterdir()}
    assert {
        "root_locus_beta0.png",
        "root_locus_omega0.png",
        "root_locus_p.png",
        "map_beta0_omega0.png",
        "map_beta0_p.png",
        "bode_error_maps.png",
        "margins.png",
    } <= names


@pytest.mark.parametrize(
    ("argv", "word"),
    [
        (["--B", "[[1,2],[3]]", "--p", "80", "--omega0", "3e4"], "--B"),
        (["--B", "[[1000]]", "--p", "-1", "--omega0", "3e4"], "--p"),
        (["--B", "[[1000]]", "--p", "80", "--omega0", "x"], "--omega0"),
        (["--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--beta0-range", "5,1"], "--beta0-range"),
        (["--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--Ts", "0"], "--Ts"),
        (["--plant", "wing", "--params", "sim1", "--q", "0,0", "--p", "80", "--omega0", "3e4"], "--q"),
        (["--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--variant", "derived"], "--variant needs --plant"),
        (["--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--propose"], "--Ts"),
        (["--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--A1", "[[1,2],[3,4]]"], "--A1"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, word):
    assert main(["tune", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0]


def test_wing_flag_is_refused_with_one_line(capsys):
    """There is no ``--wing``: the wing is ``--plant wing --params SET``."""
    gains = ["--q", "0,0,0", "--p", "80", "--omega0", "3e4"]
    for argv, message in (
        (["--wing", "sim1", *gains], "one of the arguments --B --plant is required"),
        (["--plant", "wing", "--wing", "sim1", *gains], "unrecognized arguments: --wing sim1"),
    ):
        with pytest.raises(SystemExit) as exc:
            main(["tune", *argv])
        err = capsys.readouterr().err
        assert exc.value.code == 2 and err.count("\n") == 1 and message in err, err


def test_plot_dir_validated_before_computing(capsys, tmp_path):
    f = tmp_path / "file.txt"
    f.write_text("x")
    assert main(["tune", "--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--plot-dir", str(f)]) == 2
    assert "--plot-dir" in capsys.readouterr().err


def test_propose_json(capsys):
    d = _json(
        capsys,
        [
            "tune",
            "--B",
            "[[1000]]",
            "--p",
            "80",
            "--omega0",
            "3e4",
            "--Ts",
            "1e-5",
            "--propose",
            "--noise-limit",
            "2000",
            "--json",
        ],
    )
    pr = d["proposal"]
    assert pr["noise_peak"] <= 2000 and pr["decay_rate"] > 0 and pr["criterion"]


@pytest.mark.parametrize(
    ("B", "omega0", "why"),
    [
        # eigenvalues 0.48 and 107: a scalar b needs 0.48 b > p/2 and 107 b < 0.878 omega0, impossible at omega0 = 3000
        ("[[0.48,0],[0,107]]", "3000", "spread over |lambda| in [0.48, 107]"),
        ("[[1000,0],[0,-1000]]", "3e4", "both signs"),  # no scalar of one sign puts both eigenvalues in K
    ],
)
def test_empty_scalar_window_hints_at_the_per_axis_direction(capsys, B, omega0, why):
    from mpadrc.linear import stability_window

    argv = ["tune", "--B", B, "--p", "80", "--omega0", omega0]
    d = _json(capsys, [*argv, "--json"])
    assert d["beta0_window"] == [] and why in d["hint"]
    assert {"p", "omega0", "Ts", "source", "sign", "beta0_range", "beta0_window"} <= set(d)  # every key kept
    wk = stability_window(json.loads(B), 80.0, float(omega0), direction="per-axis", scan=(1e-3, 1e9))
    ((a, b),) = wk.intervals  # the hint's interval is the per-axis window's
    assert f"try --direction per-axis: stable for k in ({a:.6g}, {b:.6g})" in d["hint"]
    assert b > 10 * a  # wide: the hint is usable, and the diagonal is equalized (k I for a diagonal B)
    if why == "both signs":  # no scalar sign follows Assumption 3: the per-axis alternative is in the output
        assert d["alternative"] == "per-axis" and d["per_axis_window"] == [[a, b]]
    else:
        assert "alternative" not in d and "per_axis_window" not in d
    assert main(argv) == 0
    assert "hint: no scalar beta0" in capsys.readouterr().out


def test_nonempty_scalar_window_gives_no_hint(capsys):
    d = _json(capsys, ["tune", "--B", "[[0.48,0],[0,107]]", "--p", "80", "--omega0", "3e4", "--json"])
    assert d["beta0_window"] and "hint" not in d


#: a number as :func:`mpadrc.cli._format.num` prints it (fixed or scientific, trailing zeros dropped)
_NUM = r"-?\d+(?:\.\d+)?(?:e[+-]\d+)?"


def _sig_digits(text: str) -> int:
    """Significant digits of a printed number (``0.04153`` -> 4, ``129.8`` -> 4, ``5.028`` -> 4, ``1e-05`` -> 1)."""
    mant = text.lstrip("-").split("e")[0].replace(".", "").lstrip("0")
    return len(mant)


def test_text_margins_print_4_significant_digits_with_units(capsys):
    """Issue 14: the margin line as an engineer's tool prints it; the same numbers as --json to 4 digits."""
    argv = ["tune", "--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--beta0", "0.15"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    d = _json(capsys, [*argv, "--json"])
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("actuator 0:"))
    m = re.fullmatch(rf"\s*actuator 0: GM ({_NUM}) \.\. ({_NUM}), PM ({_NUM}) deg, disk alpha ({_NUM})", line)
    assert m, line
    lp = d["evaluation"]["margins"]["loops"][0]
    want = (lp["gain_margin_lower"], lp["gain_margin_upper"], lp["phase_margin_deg"], lp["disk_alpha"])
    for got, ref in zip(m.groups(), want, strict=True):
        assert _sig_digits(got) <= 4, line  # not the 16 digits of repr
        assert float(got) == pytest.approx(ref, rel=5e-4), (got, ref)  # rounded, not truncated or another number
    # at least one of them has 4 digits (the others may have dropped trailing zeros)
    assert max(_sig_digits(g) for g in m.groups()) == 4, line
    ml = next(ln for ln in text.splitlines() if "multiloop disk margin" in ln)
    assert re.fullmatch(rf"\s*multiloop disk margin alpha = {_NUM}, gains {_NUM} \.\. {_NUM}, phase {_NUM} deg", ml), ml
    head = text.splitlines()[0]
    assert "p = 80 rad/s" in head and "omega0 = 30000 rad/s" in head


@pytest.mark.parametrize(
    "argv",
    [
        ["tune", "--B", "[[1000,0],[0,40]]", "--p", "80", "--omega0", "3e4", "--Ts", "1e-5", "--propose"],
        ["tune", "--B", "[[1000,0],[0,40]]", "--Ts", "1e-3", "--propose"],
    ],
    ids=["propose-tuning", "propose-at-rate"],
)
def test_text_proposal_shows_beta0_matching_json(capsys, argv):
    """Issue 14: the text output of a proposal prints its beta0 (it was only in --json), to 4 digits."""
    assert main(argv) == 0
    text = capsys.readouterr().out
    pr = _json(capsys, [*argv, "--json"])["proposal"]
    beta0 = pr["beta0"]
    m = re.search(rf"beta0 = \[({_NUM}(?:, {_NUM})*)\]", text)
    assert m, text
    got = [float(x) for x in m.group(1).split(", ")]
    assert got == pytest.approx(beta0, rel=5e-4)
    assert all(_sig_digits(x) <= 4 for x in m.group(1).split(", "))
    assert re.search(rf"Ts = {_NUM} s", text), text
    if "sampled_radius" in pr:  # the spectral radius keeps 7 digits: 4 would print 0.99996 as 1
        r = re.search(rf"max spectral radius ({_NUM})", text)
        assert r and _sig_digits(r.group(1)) >= 6 and float(r.group(1)) == pytest.approx(pr["sampled_radius"], rel=1e-6)


def test_delay_gives_the_delayed_sampled_window_and_a_proved_evaluation(capsys):
    """``tune --Ts --delay D``: the sampled window is stability_window's with the delay; the evaluation's
    ``stable`` is the proved verdict (status beside it); --delay without --Ts or with --propose exits 2."""
    from mpadrc.linear import stability_window

    argv = ["tune", "--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--Ts", "1e-5", "--beta0", "2", "--json"]
    assert main([*argv, "--delay", "1"]) == 0
    d = json.loads(capsys.readouterr().out)
    w = stability_window([[1000.0]], 80.0, 3e4, Ts=1e-5, n_grid=241, delay=1.0)
    assert d["delay_samples"] == 1.0 and d["beta0_window_sampled"] == [list(x) for x in w.intervals_sampled]
    assert d["evaluation"]["stable"] is True and d["evaluation"]["status"] == "holds"
    # differential: the sampled loop's gain margins (bilinear image, up to Nyquist) are the window's edges over
    # beta0 (a gain on the actuator of a SISO loop is a scale of beta0)
    sm = d["evaluation"]["sampled"]
    assert sm["status"] == "holds" and sm["delay_samples"] == 1.0
    (lo, hi), m = d["beta0_window_sampled"][0], sm["margins"][0]
    assert m["gain_margin_upper"] == pytest.approx(hi / 2.0, rel=1e-8)  # measured 9e-12
    assert m["gain_margin_lower"] == pytest.approx(lo / 2.0, rel=1e-7)  # measured 2.6e-9: the flat lower edge
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out)["beta0_window_sampled"][0][1] > d["beta0_window_sampled"][0][1]
    for extra, word in ((["--delay", "-1"], ">= 0"), (["--delay", "1", "--propose"], "does not apply")):
        assert main([*argv, *extra]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and word in err, err
    assert main(["tune", "--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--delay", "1"]) == 2
    assert "--delay needs --Ts" in capsys.readouterr().err


def test_plot_dir_with_ts_draws_the_sampled_loop_up_to_nyquist(capsys, tmp_path):
    """With --Ts (and --delay) the figures include the loop broken at the plant input, continuous and sampled;
    the sampled map ends below Nyquist and its singular values are those of the library's broken sampled loop."""
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear import as_linearization
    from mpadrc.linear.sampled_frequency import sampled_broken_loop

    out = tmp_path / "figs"
    argv = ["tune", "--B", "[[1000]]", "--p", "80", "--omega0", "3e4", "--beta0-range", "1e-3,100", "--Ts", "1e-5"]
    assert main([*argv, "--delay", "1", "--plot-dir", str(out)]) == 0, capsys.readouterr().err
    assert (out / "sigma_loop_sampled.png").stat().st_size > 1000
    sbl = sampled_broken_loop(as_linearization([[1000.0]]), mp_adrc(80.0, 3e4, [1.0], n=1), Ts=1e-5, delay=1.0)
    m = sbl.frequency_map()
    assert m.omega.max() < sbl.nyquist and "1 samples late" in m.label
    np.testing.assert_allclose(m.sigma[:, 0], np.abs(sbl.L(m.omega)[:, 0, 0]), rtol=1e-12)


SPRING = """import numpy as np
import mpadrc
from mpadrc.plants import WorkingRange


def make():
    # a 2 kg slide on an 8 N/m spring: x'' = -4 x + tau / 2, so B = 0.5, A0 = 4, A1 = 0 everywhere
    return mpadrc.MechanicalPlant.from_functions(
        1, inertia=lambda q: 2.0 * np.eye(1), coriolis=lambda q, qd: np.zeros((1, 1)),
        gravity=lambda q: 8.0 * q, potential=lambda q: 4.0 * q[0] ** 2, name="spring-slide",
        axis_names=("x",), axis_units=("m",),
        working_range=WorkingRange(np.array([0.0]), np.array([0.2])))
"""


def test_plant_without_propose_is_its_hold_model(capsys, tmp_path):
    """``--plant FILE.py:FACTORY`` with ``--p``/``--omega0``: the windows, evaluation and proposal of the plant's
    hold model, the same as ``--B``/``--A0`` of that model (differential); q defaults to the working range's
    centre; the text is in the plant's units (m, N), not rad and N m."""
    (tmp_path / "slide.py").write_text(SPRING)
    common = ["--p", "20", "--omega0", "400", "--Ts", "1e-3", "--beta0", "100", "--propose", "--json"]
    mine = _json(capsys, ["tune", "--plant", f"{tmp_path / 'slide.py'}:make", *common])
    ref = _json(capsys, ["tune", "--B", "[[0.5]]", "--A0", "[[4.0]]", *common])
    src = mine.pop("source")
    assert src["kind"] == "plant" and src["axis_units"] == ["m"] and src["axis_names"] == ["x"]
    assert src["q"] == [0.1] and src["q_source"] == "the centre of the plant's working range"
    ref.pop("source")
    assert mine == ref
    assert mine["evaluation"]["status"] == "holds" and mine["evaluation"]["sampled"]["status"] == "holds"
    assert main(["tune", "--plant", f"{tmp_path / 'slide.py'}:make", *common[:-1], "--q", "0.2"]) == 0
    out = capsys.readouterr().out
    assert "source plant" in out and "q = [0.2] m (--q)" in out
    assert re.search(r"noise peak \S+ N per m", out)
    assert "N m" not in out and re.search(r"\brad\b(?!/s)", out) is None
    assert main(["tune", "--plant", f"{tmp_path / 'slide.py'}:make", *common[:4], "--q", "0.1,0.2"]) == 2
    assert "--q" in capsys.readouterr().err


def test_registered_plant_without_propose_matches_its_linearization(capsys):
    """``--plant two-link-arm --q ...``: the windows of the arm's hold model at q (mpadrc.plant(...).linearize)."""
    import mpadrc

    lin = mpadrc.plant("two-link-arm").linearize(np.array([0.3, -0.5]))
    common = ["--p", "20", "--omega0", "300", "--Ts", "1e-3", "--direction", "per-axis", "--json"]
    mine = _json(capsys, ["tune", "--plant", "two-link-arm", "--q", "0.3,-0.5", *common])
    mats = [json.dumps(np.asarray(M).tolist()) for M in (lin.B, lin.A1, lin.A0)]
    ref = _json(capsys, ["tune", "--B", mats[0], "--A1", mats[1], "--A0", mats[2], *common])
    assert mine["source"]["axis_units"] == ["rad", "rad"] and mine["source"]["q"] == [0.3, -0.5]
    mine.pop("source"), ref.pop("source")
    assert mine == ref and mine["per_axis_window_sampled"]
