"""``mpadrc export``: files that compile, and bad input that exits 2 with one line and writes nothing."""

from __future__ import annotations

import subprocess

import pytest
from _ccompile import CFLAGS, compiler

from mpadrc.cli import main

MP = [
    "--controller",
    "mp-adrc",
    "--p",
    "80",
    "--omega0",
    "3000",
    "--beta0",
    "[0.6,0.57,0.023]",
    "--Ts",
    "1e-3",
    "--tau-max",
    "30",
]


PLANT_FILE = """
import numpy as np
import sympy as sp
from mpadrc.plants.mechanical import MechanicalPlant


def pendulum(params=None):
    q = sp.Symbol("theta", real=True)
    m, l, g = sp.symbols("m l g", positive=True)
    return MechanicalPlant.from_symbolic((q,), sp.Matrix([[m * l**2]]), -m * g * l * sp.cos(q),
                                         params={m: 0.5, l: 0.3, g: 9.81}, name="pendulum")


def functions(params=None):
    return MechanicalPlant.from_functions(1, inertia=lambda q: np.array([[2.0]]),
                                          coriolis=lambda q, qd: np.zeros((1, 1)), gravity=lambda q: np.zeros(1),
                                          name="fn-plant")
"""


def _plant_file(folder):
    path = folder / "my_plants.py"
    if not path.exists():
        path.write_text(PLANT_FILE)
    return path


def _compile(folder, prefix):
    res = subprocess.run(
        [compiler(), *CFLAGS, "-c", str(folder / f"{prefix}.c"), "-o", str(folder / "x.o")],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr


@pytest.mark.parametrize(
    "argv, prefix",
    [
        (MP + ["--precision", "float", "--prefix", "wing_mp"], "wing_mp"),
        (
            [
                "--controller",
                "ladrc",
                "--B-hat",
                "[[1352,0,0],[0,1407,0],[0,0,34914]]",
                "--omega0",
                "2000",
                "--omega-c",
                "60",
                "--Ts",
                "1e-3",
                "--tau-max",
                "[30,30,10]",
            ],
            "mpadrc",
        ),
        (
            [
                "--controller",
                "pd",
                "--Kp",
                "[7.4,7.1,0.29]",
                "--Kv",
                "[0.15,0.14,0.006]",
                "--tau-d",
                "1e-3",
                "--plant",
                "wing",
                "--params",
                "sim1",
                "--Ts",
                "1e-4",
                "--tau-max",
                "30",
            ],
            "mpadrc",
        ),
        (["--scenario", "sim1", "--name", "pd-1e-3", "--Ts", "1e-4", "--precision", "float"], "mpadrc"),
        (
            [
                "--controller",
                "pd",
                "--Kp",
                "[100,50]",
                "--Kv",
                "[10,5]",
                "--tau-d",
                "1e-3",
                "--plant",
                "two-link-arm",
                "--Ts",
                "1e-3",
                "--tau-max",
                "[50,15]",
                "--precision",
                "float",
                "--prefix",
                "arm",
            ],
            "arm",
        ),
        (["--scenario", "sim1", "--name", "mp-adrc-workbench", "--Ts", "1e-5"], "mpadrc"),
        # the PD's computed torque of one's own plant: a bundled scenario of the arm, a factory file, scalar gains
        (["--scenario", "two-link-arm-sim", "--name", "pd"], "mpadrc"),
        (["--scenario", "two-link-arm-sim", "--name", "pd", "--precision", "float", "--prefix", "arm_pd"], "arm_pd"),
        (
            [
                "--controller",
                "pd",
                "--Kp",
                "5",
                "--Kv",
                "1",
                "--tau-d",
                "1e-3",
                "--plant",
                "PLANTS:pendulum",
                "--Ts",
                "1e-3",
                "--tau-max",
                "3",
            ],
            "mpadrc",
        ),
        (
            [
                "--controller",
                "pd",
                "--Kp",
                "5",
                "--Kv",
                "1",
                "--tau-d",
                "1e-3",
                "--plant",
                "rigid-body",
                "--Ts",
                "1e-3",
                "--tau-max",
                "3",
                "--prefix",
                "rb",
            ],
            "rb",
        ),
    ],
)
def test_export_writes_compilable_files(tmp_path, capsys, argv, prefix):
    argv = [a.replace("PLANTS", str(_plant_file(tmp_path))) for a in argv]
    out = tmp_path / "c"
    assert main(["export", *argv, "--out", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted([f"{prefix}.h", f"{prefix}.c", f"{prefix}_README.md"])
    header = (out / f"{prefix}.h").read_text()
    for text in ("Ts = ", "multiply-adds", "tau_max", "mpadrc 0.", "Source of the design"):
        assert text in header
    _compile(out, prefix)
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--controller", "pid", "--Ts", "1e-3", "--tau-max", "30"], "--controller must be one of"),
        (MP[:-4] + ["--Ts", "0", "--tau-max", "30"], "--Ts must be > 0"),
        (MP[:-4] + ["--Ts", "nan", "--tau-max", "30"], "--Ts must be finite"),
        (MP[:-4] + ["--Ts", "10", "--tau-max", "30"], "impossible"),
        (MP[:-4] + ["--Ts", "1e-15", "--tau-max", "30"], "impossible"),
        (MP + ["--prefix", "9lives"], "prefix must be a C identifier"),
        (MP + ["--prefix", "static"], "prefix must be a C identifier"),
        (MP + ["--prefix", "my-ctl"], "prefix must be a C identifier"),
        (MP[:-2] + ["--tau-max", "[30,30]"], "tau_max must be one or 3"),
        (MP[:-2] + ["--tau-max", "-1"], "tau_max must be"),
        (MP[:-2], "--tau-max is required"),
        (
            ["--controller", "pd", "--Kp", "1", "--Kv", "1", "--tau-d", "1e-3", "--Ts", "1e-3", "--tau-max", "30"],
            "give --plant",
        ),
        (MP + ["--Kp", "3"], "--Kp does not apply"),
        (
            [
                "--controller",
                "pd",
                "--Kp",
                "[1,1,1]",
                "--Kv",
                "1",
                "--tau-d",
                "1e-3",
                "--plant",
                "two-link-arm",
                "--Ts",
                "1e-3",
                "--tau-max",
                "30",
            ],
            "the plant has 2 axes",
        ),
        (
            MP[:6] + ["--beta0", "0.6", "--Ts", "1e-3", "--tau-max", "30"],
            "--n: every gain of --controller mp-adrc is a scalar and no plant is given",
        ),
        (
            [
                "--controller",
                "pd",
                "--Kp",
                "1",
                "--Kv",
                "1",
                "--tau-d",
                "1e-3",
                "--Ts",
                "1e-3",
                "--tau-max",
                "30",
                "--plant",
                "PLANTS:functions",
            ],
            "has no symbolic model",
        ),
        (
            [
                "--controller",
                "pd",
                "--Kp",
                "1",
                "--Kv",
                "1",
                "--tau-d",
                "1e-3",
                "--Ts",
                "1e-3",
                "--tau-max",
                "30",
                "--params",
                "x",
            ],
            "--params needs --plant",
        ),
        (["--scenario", "sim1", "--Ts", "1e-4"], "--scenario needs --name"),
        (["--scenario", "sim1", "--name", "nope", "--Ts", "1e-4"], "has no controller"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, argv, message):
    argv = [a.replace("PLANTS", str(_plant_file(tmp_path))) for a in argv]
    out = tmp_path / "c"
    assert main(["export", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not out.exists()


def test_the_wing_is_a_plant_like_any_other(tmp_path, capsys):
    """``--plant wing --params SET`` names the wing; there is no ``--wing`` beside it."""
    pd = ["--controller", "pd", "--Kp", "1", "--Kv", "1", "--tau-d", "1e-3", "--Ts", "1e-3", "--tau-max", "30"]
    with pytest.raises(SystemExit) as exc:
        main(["export", *pd, "--wing", "sim1", "--out", str(tmp_path / "c")])
    assert exc.value.code == 2 and "unrecognized arguments: --wing" in capsys.readouterr().err
    assert main(["export", *pd, "--plant", "wing", "--params", "sim2", "--out", str(tmp_path / "c")]) == 0
    assert "gouvea2023-sim2" in (tmp_path / "c" / "mpadrc.h").read_text()


def test_unwritable_or_missing_folder_exits_2(tmp_path, capsys):
    afile = tmp_path / "file.txt"
    afile.write_text("x")
    for out in (afile, afile / "sub", tmp_path / "missing" / "deeper"):
        assert main(["export", *MP, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--out" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


def test_write_failure_leaves_nothing(tmp_path, monkeypatch, capsys):
    """An OSError in the middle of writing removes what was written (all or nothing)."""
    from pathlib import Path

    real = Path.write_text
    calls = []

    def flaky(self, text, *a, **k):
        calls.append(self.name)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        return real(self, text, *a, **k)

    monkeypatch.setattr(Path, "write_text", flaky)
    out = tmp_path / "c"
    assert main(["export", *MP, "--out", str(out)]) == 2
    assert "No space left" in capsys.readouterr().err
    assert not out.exists()


def test_n_from_the_plant_and_the_readme_counts_in_words(tmp_path, capsys):
    """Scalar gains take n from the plant (1 for the pendulum, 2 for the arm), never a default of 3; the README and
    header say "1 axis; 1 state" for n = 1."""
    import json

    for plant, n in ((f"{_plant_file(tmp_path)}:pendulum", 1), ("two-link-arm", 2)):
        out = tmp_path / f"c{n}"
        assert (
            main(
                [
                    "export",
                    "--controller",
                    "pd",
                    "--Kp",
                    "5",
                    "--Kv",
                    "1",
                    "--tau-d",
                    "1e-3",
                    "--plant",
                    plant,
                    "--Ts",
                    "1e-3",
                    "--tau-max",
                    "3",
                    "--out",
                    str(out),
                    "--json",
                ]
            )
            == 0
        )
        d = json.loads(capsys.readouterr().out)
        assert d["n"] == n and d["n_states"] == n
    readme = (tmp_path / "c1" / "mpadrc_README.md").read_text()
    header = (tmp_path / "c1" / "mpadrc.h").read_text()
    assert "1 axis; 1 state" in readme and "1 axes" not in readme
    assert "pd, 1 axis, 1 state," in header
    assert "2 axes; 2 states" in (tmp_path / "c2" / "mpadrc_README.md").read_text()


def test_scenario_pd_uses_the_scenarios_plant(tmp_path, capsys):
    """The arm scenario's PD carries the arm's computed torque (its M, C, N functions), not the wing's."""
    out = tmp_path / "c"
    assert main(["export", "--scenario", "two-link-arm-sim", "--name", "pd", "--out", str(out)]) == 0
    header = (out / "mpadrc.h").read_text()
    assert "two-link-arm kelly2005-pelican" in header and "wing" not in header.split("Source of the design")[0]
    assert "M(q), 2x2" in header


def test_delay_flag_writes_the_delayed_controller(tmp_path, capsys, monkeypatch):
    """``--delay D`` gives the files ``generate_c(..., delay=D)`` writes (the delay line is tested compiled in
    tests/export/test_c_delay.py), says so, and bad values exit 2 with one line before anything is written."""
    import json
    import shlex
    import sys

    from mpadrc.controllers import mp_adrc
    from mpadrc.export import generate_c

    argv = ["export", "--controller", "mp-adrc", "--p", "80", "--omega0", "3000", "--beta0", "[2.42,2.32,0.094]"]
    argv += ["--Ts", "2e-4", "--tau-max", "30", "--prefix", "dl", "--delay", "2", "--out", str(tmp_path / "d2")]
    monkeypatch.setattr(sys, "argv", ["mpadrc", *argv])  # the files record the command line
    assert main([*argv, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["delay"] == 2
    ctrl = mp_adrc(80.0, 3000.0, [2.42, 2.32, 0.094])
    ref = generate_c(ctrl, 2e-4, 30.0, prefix="dl", delay=2, source="mpadrc " + " ".join(map(shlex.quote, argv)))
    assert ref.delay == 2 and ref.state_size == ref.n_states + 3 * 3
    assert (tmp_path / "d2" / "dl.c").read_text() == ref.source
    assert (tmp_path / "d2" / "dl.h").read_text() == ref.header
    assert main([*argv[:-2], "--delay", "1", "--out", str(tmp_path / "d1")]) == 0
    assert "; output delayed 1 period\n" in capsys.readouterr().out
    for bad, words in (("-1", "in [0, 1000]"), ("1.5", "integer"), ("1001", "in [0, 1000]"), ("x", "integer")):
        out = tmp_path / f"bad{bad}"
        assert main([*argv[:-4], "--delay", bad, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--delay" in err and words in err, err
        assert not out.exists()


def test_header_units_come_from_the_plants_axes(tmp_path, capsys):
    """A revolute and a prismatic axis: the header names rad and m for y, N m and N for tau and its limit."""
    (tmp_path / "rp.py").write_text(
        "import numpy as np\nimport mpadrc\n\n\ndef make():\n"
        "    return mpadrc.MechanicalPlant.from_functions(2, inertia=lambda q: np.eye(2),\n"
        "        coriolis=lambda q, qd: np.zeros((2, 2)), gravity=lambda q: np.zeros(2), name='rp',\n"
        "        axis_names=('theta', 'r'), axis_units=('rad', 'm'),\n"
        "        working_range=mpadrc.plants.WorkingRange(np.array([-3.0, 0.1]), np.array([3.0, 0.9])))\n"
    )
    argv = ["export", "--plant", f"{tmp_path / 'rp.py'}:make", "--controller", "mp-adrc", "--p", "20"]
    argv += ["--omega0", "400", "--beta0", "[40,40]", "--Ts", "5e-4", "--tau-max", "[20,30]", "--prefix", "rp"]
    assert main([*argv, "--out", str(tmp_path / "c")]) == 0, capsys.readouterr().err
    h = (tmp_path / "c" / "rp.h").read_text()
    assert "measured coordinates, rad, m" in h and "tau_max = [20, 30] [N m, N] per axis" in h
    assert "effort of this period, [N m, N]" in h  # an effort: a torque on theta, a force on r
