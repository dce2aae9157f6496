"""``mpadrc export`` of MP-ADRC, standard ADRC and the PD for the new user's plants, compiled and stepped against the
engine (issue 23, "Tests").

Each controller entry of the user's scenario file (``_newuser``) is exported by the command line, the C it wrote is
compiled with ``cc -Wall -Wextra -Werror -pedantic`` (the flags of ``tests/export/_ccompile.py``) and run in closed
loop with the nonlinear plant (RK4, one step per period, the plant's own ``acceleration`` with its drag) from the
scenario's start toward its reference; the same loop run by :func:`mpadrc.sim.engine.simulate` with the scenario's
controller, actuator and the PD's computed-torque model must agree to 1e-9 of the axes' unit over 300 periods
(double precision: both sides round alike up to the order of operations; the argument of
``tests/export/test_c_code.py::test_closed_loop_matches_engine``).  The files' text names the plant's axes in their
units (m and N for the rail, rad and N m for the arm, both for the vehicle) and none of the wing's words.  The
vehicle, built from functions, has no symbolic model: its PD with the computed torque is refused in one line, and
exported with ``--no-feedforward``.
"""

from __future__ import annotations

import ctypes
import json
import re
import subprocess
from types import SimpleNamespace

import numpy as np
import pytest
from _newuser import CASES, load_plant, unit_slips, wing_words, write_user_folder
from export._ccompile import CFLAGS, CController, compiler

from mpadrc.cli import main

STEPS = 300


@pytest.fixture(scope="module")
def user(tmp_path_factory):
    return write_user_folder(tmp_path_factory.mktemp("newuser-export"))


def _compile(folder, prefix: str) -> ctypes.CDLL:
    """The C the command wrote, compiled as a shared library (no FMA: the rounding is the one the engine does)."""
    lib = folder / f"lib{prefix}.so"
    res = subprocess.run(
        [compiler(), *CFLAGS, "-O2", "-ffp-contract=off", "-fPIC", "-shared", str(folder / f"{prefix}.c")]
        + ["-o", str(lib), "-lm"],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    return ctypes.CDLL(str(lib))


def _closed_loop_c(c: CController, plant, q0, Ts: float, steps: int) -> np.ndarray:
    """The plant (RK4, one step per period, its external force included) with the C controller every Ts, from rest
    at q0, reference zero: the positions at the sampling instants (as ``tests/export/test_c_code.py``)."""
    n = plant.n
    q, qd = np.array(q0, dtype=float), np.zeros(n)
    zero = np.zeros(n)
    qs = []
    c.reset()
    for _ in range(steps):
        tau = c.step(q, zero, zero, zero).astype(float)
        assert c.status == 0
        qs.append(q.copy())
        h = Ts

        def f(qq, vv, tau=tau):
            return plant.acceleration(qq, vv, tau)

        a1 = f(q, qd)
        v2 = qd + 0.5 * h * a1
        a2 = f(q + 0.5 * h * qd, v2)
        v3 = qd + 0.5 * h * a2
        a3 = f(q + 0.5 * h * v2, v3)
        v4 = qd + h * a3
        a4 = f(q + h * v3, v4)
        q = q + h / 6.0 * (qd + 2 * v2 + 2 * v3 + v4)
        qd = qd + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
    return np.array(qs)


CONTROLLERS = [(name, c) for name in CASES for c in ("mp-adrc", "ladrc", "pd")]


@pytest.mark.parametrize("name, controller", CONTROLLERS, ids=[f"{a}-{b}" for a, b in CONTROLLERS])
def test_exported_controller_steps_like_the_engine(user, tmp_path, capsys, name, controller) -> None:
    from mpadrc.sim.engine import simulate
    from mpadrc.sim.scenario import load_scenario

    case = CASES[name]
    scen_path = user / f"{name}-sim.toml"
    out = tmp_path / "c"
    argv = ["export", "--scenario", str(scen_path), "--name", controller, "--out", str(out), "--prefix", "nu"]
    extra = []
    if controller == "pd" and not case.symbolic:
        rc = main([*argv, "--json"])
        err = capsys.readouterr().err
        assert rc == 2 and err.count("\n") == 1, err
        assert "no symbolic model" in err and "--no-feedforward" in err and "Traceback" not in err
        assert not out.exists()
        extra = ["--no-feedforward"]
    rc = main([*argv, *extra, "--json"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    d = json.loads(cap.out)
    assert d["n"] == case.n
    header, readme = (out / "nu.h").read_text(), (out / "nu_README.md").read_text()
    for text in (header, readme):
        assert wing_words(text) == [], wing_words(text)
        assert unit_slips(text, case.units) == [], unit_slips(text, case.units)
    assert f"measured coordinates, {', '.join(case.units)}" in header
    efforts = [{"m": "N", "rad": "N m"}[u] for u in case.units]
    effort = efforts[0] if len(set(efforts)) == 1 else "[" + ", ".join(efforts) + "]"
    # the effort named for the axes: a force on metres, a torque on angles, an effort on both; the method's
    # name (the computed torque of Eq. (76)) stays
    word = {frozenset({"m"}): "force", frozenset({"rad"}): "torque"}.get(frozenset(case.units), "effort")
    assert f"{word} of this period, {effort};" in header and f"the last applied {word} ({effort})" in header
    if word != "torque":
        for text in (header, readme, (out / "nu.c").read_text()):
            assert re.findall(r"(?<!computed )(?<!computed-)\btorque", text) == []
    assert f"] {effort}) until the next sample" in readme
    assert f"{case.n} ax{'i' if case.n == 1 else 'e'}s" in readme
    # the C in the loop against the engine
    scen = load_scenario(scen_path)
    plant = load_plant(user, case.factory)
    ctrl = scen.controller(controller, **({"feedforward": False} if extra else {}))
    ff = scen.feedforward_plant(controller) if ctrl.feedforward == "computed-torque" else None
    assert (ff is not None) == (controller == "pd" and case.symbolic)
    res = simulate(
        scen.plant(),
        ctrl,
        scen.reference,
        Ts=scen.Ts,
        duration=STEPS * scen.Ts,
        actuator=scen.actuator,
        feedforward_plant=ff,
        q0=np.array(case.q0),
        substeps=1,
        record_every=1,
    )
    assert not res.metrics.diverged
    assert np.max(np.abs(res.tau)) > 0.1 * min(case.tau_max)  # the loop did something
    c = CController(_compile(out, "nu"), SimpleNamespace(prefix="nu", precision="double", n=case.n))
    q_c = _closed_loop_c(c, plant, case.q0, scen.Ts, STEPS)
    assert q_c.shape == res.q.shape
    err = float(np.max(np.abs(q_c - res.q)))
    print(f"{name} {controller}: max |q_C - q_engine| = {err:.3g}")
    assert err <= 1e-9
    assert float(np.max(np.abs(res.q[-1]))) < float(np.max(np.abs(case.q0)))  # toward the reference
