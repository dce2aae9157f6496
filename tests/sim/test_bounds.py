"""The engine's bounds on what one run may cost, and its return to Python between chunks of the compiled loop.

Each cap (:data:`~mpadrc.sim.engine.MAX_SUBSTEPS`, ``MAX_INTEGRATION_STEPS``, ``MAX_WORK``, ``MAX_PERIOD_WORK``,
``MAX_DENSE_ORDER``, ``MAX_RECORD_BYTES``) is refused up front with an :class:`InputError` naming the argument (exit 2
and one line at the command line), and the value just inside it is accepted.  The chunked loop gives the same
arrays, bit for bit, whatever the chunks' lengths, and a Ctrl-C during a long run ends it within the signal
deadline with the interrupted exit code and one line.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from _proc_helpers import env

import mpadrc
from mpadrc.cli import main
from mpadrc.config import bundled_file
from mpadrc.controllers import Actuator, Sensor, mp_adrc
from mpadrc.errors import InputError
from mpadrc.sim import engine
from mpadrc.sim.references import SinusoidReference
from mpadrc.sim.signals import WhiteNoise
from mpadrc_gouvea2023.plant import WingModel
from mpadrc_gouvea2023.plant.params import AeroParams

ARM = ["--plant", "two-link-arm", "--controller", "mp-adrc", "--p", "80", "--omega0", "3e3", "--beta0", "5"]


def wing_noaero():
    return WingModel.from_set("gouvea2023-sim1", aero=AeroParams(enabled=False))


def linear_plant(n: int = 2):
    return mpadrc.LinearPlant(A1=np.eye(n), A0=4.0 * np.eye(n), B=1000.0 * np.eye(n))


def ctrl3():
    return mp_adrc(20.0, 3000.0, 0.05, n=3)


# ------------------------------------------------------------------ the caps, API


def test_substeps_per_period_cap_names_substeps_and_the_limit():
    with pytest.raises(InputError, match=r"substeps: 1e\+12 RK4 steps per period is over the cap 1e\+05"):
        engine.simulate(wing_noaero(), ctrl3(), Ts=1e-4, duration=1e-3, substeps=10**12)
    engine.check_integration(1, engine.MAX_SUBSTEPS)  # just inside
    with pytest.raises(InputError, match="substeps"):
        engine.check_integration(1, engine.MAX_SUBSTEPS + 1)


def test_integration_steps_cap_says_the_product():
    periods = 10**6
    with pytest.raises(InputError, match=r"substeps: 1e\+05 x 1e\+06 periods = 1e\+11 integration steps, over the cap"):
        engine.simulate(wing_noaero(), ctrl3(), Ts=1e-6, duration=1.0, substeps=10**5)
    engine.check_integration(periods, engine.MAX_INTEGRATION_STEPS // periods)  # just inside
    with pytest.raises(InputError, match="integration steps"):
        engine.check_integration(periods, engine.MAX_INTEGRATION_STEPS // periods + 1)


def test_a_plant_with_an_exact_transition_ignores_substeps():
    """substeps do not enter a linear plant's exact transition: not counted against the RK4 caps."""
    r = engine.simulate(linear_plant(), mp_adrc(20.0, 300.0, 0.5, n=2), Ts=1e-3, duration=5e-3, substeps=10**6)
    assert r.meta["steps"] == 5


def test_total_work_cap_names_duration_with_its_estimate():
    c = ctrl3()
    per = engine.loop_work(3, c.n_states, c.C.shape[0], 9, False)
    periods = engine.MAX_WORK // per + 1
    assert periods <= engine.MAX_PERIODS and periods * 9 <= engine.MAX_INTEGRATION_STEPS
    Ts = 1e-9
    with pytest.raises(InputError, match=r"duration: .* work units .* over the cap 2e\+12"):
        engine.simulate(wing_noaero(), c, Ts=Ts, duration=periods * Ts, substeps=9, record_every=10**6)
    engine._check_work(engine.MAX_WORK // per, per, 3, 9)  # just inside


def test_period_work_cap():
    with pytest.raises(InputError, match=r"substeps: one period .* over the cap 1e\+08 a period"):
        engine._check_work(1, engine.MAX_PERIOD_WORK + 1, 3, 1)
    engine._check_work(1, engine.MAX_PERIOD_WORK, 3, 1)


def test_dense_order_cap_names_the_plant_and_the_matrix(monkeypatch):
    """MP-ADRC on n axes: the discretization is expm of an (6n + 5n)-square matrix; n = 1000 is refused."""
    with pytest.raises(InputError, match=r"plant: n = 1000 axes .* 11000 x 11000 matrix .* over the cap 2000"):
        engine.simulate(linear_plant(1000), mp_adrc(20.0, 300.0, 0.5, n=1000), Ts=1e-3, duration=1e-2)
    c = mp_adrc(20.0, 300.0, 0.5, n=2)
    order = c.n_states + 5 * 2
    monkeypatch.setattr(engine, "MAX_DENSE_ORDER", order)  # just inside: runs
    assert engine.simulate(linear_plant(), c, Ts=1e-3, duration=5e-3).meta["steps"] == 5
    monkeypatch.setattr(engine, "MAX_DENSE_ORDER", order - 1)
    with pytest.raises(InputError, match="plant: n = 2"):
        engine.simulate(linear_plant(), c, Ts=1e-3, duration=5e-3)


def test_recorded_memory_cap_names_record_every():
    with pytest.raises(InputError, match=r"record_every: 1e\+09 recorded samples .* GiB, over the cap 4 GiB"):
        engine.simulate(wing_noaero(), ctrl3(), Ts=1e-9, duration=1.0, record_every=1)
    engine._check_record(engine.MAX_RECORD_BYTES // 8, 1, "record_every")  # just inside
    with pytest.raises(InputError, match="record_every"):
        engine._check_record(engine.MAX_RECORD_BYTES // 8 + 1, 1, "record_every")


def test_continuous_loop_caps_name_h():
    with pytest.raises(InputError, match=r"h: .* integration steps, over the cap"):
        engine.simulate_continuous(wing_noaero(), ctrl3(), h=1e-12, duration=1.0)
    with pytest.raises(InputError, match="record_every"):
        engine.simulate_continuous(wing_noaero(), ctrl3(), h=1e-9, duration=1.0)


def test_scenario_file_substeps_are_bounded(tmp_path):
    from mpadrc.sim.scenario import load_scenario

    src = bundled_file("sim1").read_text()
    assert "substeps = 1" in src
    bad = tmp_path / "big.toml"
    bad.write_text(src.replace("substeps = 1", "substeps = 1000000000000"))
    with pytest.raises(InputError, match=r"\[scenario\] substeps: 1e\+12 RK4 steps per period is over the cap"):
        load_scenario(bad)
    ok = tmp_path / "ok.toml"
    ok.write_text(src.replace("substeps = 1", "substeps = 2"))
    assert load_scenario(ok).substeps == 2


# ------------------------------------------------------------------ the caps, command line


@pytest.mark.parametrize(
    "extra, match",
    [
        (["--substeps", "1000000000000", "--duration", "0.01"], "error: substeps: 1e+12 RK4 steps per period"),
        (["--substeps", "100000", "--duration", "1000"], "error: substeps: 1e+05 x 1e+07 periods = 1e+12 integration"),
    ],
)
def test_cli_refuses_with_exit_2_and_one_line(extra, match, capsys):
    rc = main(["simulate", *ARM, "--Ts", "1e-4", "--tau-max", "50", "--no-progress", *extra])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and match in err[0], err


# ------------------------------------------------------------------ chunks: same arrays, back to Python often


def _chunked(monkeypatch, first, after):
    monkeypatch.setattr(engine, "_first_chunk", lambda work: first)
    monkeypatch.setattr(engine, "_next_chunk", after)


def _arrays(res):
    out = {k: getattr(res, k) for k in ("t", "q", "qd", "q_ref", "qd_ref", "tau")}
    out.update({f"signals.{k}": v for k, v in res.signals.items()})
    return out


def _run_loaded():
    """The Sim 1 wing with every element of the loop on: noise, decimated recording, saturation, a delayed,
    quantised, rate-limited lagging drive and an encoder."""
    ref = SinusoidReference(amplitude=(0.3, 0.2, 0.1), frequency_hz=(20.0, 15.0, 10.0))
    act = Actuator(0.5, delay=2, resolution=1e-3, rate_limit=200.0, bandwidth=2e3)
    return engine.simulate(
        wing_noaero(),
        mp_adrc(80.0, 3e3, [0.5, 0.5, 0.05]),
        ref,
        Ts=1e-4,
        duration=0.05,
        substeps=2,
        actuator=act,
        sensor=Sensor(resolution=1e-5),
        noise=WhiteNoise(1e-4, seed=3),
        record_every=3,
    )


def test_chunked_loop_is_bit_identical_whatever_the_chunks(monkeypatch):
    _chunked(monkeypatch, 10**9, lambda c, t: c)  # one chunk
    whole = _run_loaded()
    _chunked(monkeypatch, 1, lambda c, t: c % 7 + 1)  # chunks of 1, 2, ... 7 periods
    parts = _run_loaded()
    assert whole.meta["steps"] == parts.meta["steps"] == 500
    assert whole.metrics.saturation_fraction > 0  # the saturation and the drive are exercised
    a, b = _arrays(whole), _arrays(parts)
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    assert repr(whole.metrics.as_dict()) == repr(parts.metrics.as_dict())  # NaN where undefined


def test_chunked_continuous_loop_is_bit_identical(monkeypatch):
    ref = SinusoidReference(amplitude=(0.3, 0.2, 0.1), frequency_hz=(20.0, 15.0, 10.0))

    def run():
        return engine.simulate_continuous(
            wing_noaero(), mp_adrc(80.0, 3e3, [0.5, 0.5, 0.05]), ref, h=1e-5, duration=0.01, record_every=7
        )

    _chunked(monkeypatch, 10**9, lambda c, t: c)
    whole = run()
    _chunked(monkeypatch, 1, lambda c, t: c % 5 + 1)
    parts = run()
    assert whole.t.shape == parts.t.shape == (1000 // 7 + 1,)
    for k in ("t", "q", "qd", "xc"):
        assert np.array_equal(getattr(whole, k), getattr(parts, k)), k


def test_chunk_length_follows_the_measured_time():
    assert engine._next_chunk(1000, engine.CHUNK_SECONDS) == 1000
    assert engine._next_chunk(1000, 10 * engine.CHUNK_SECONDS) == 100
    assert engine._next_chunk(1000, engine.CHUNK_SECONDS / 100) == 4000  # grows at most 4x a chunk
    assert engine._next_chunk(1, 1e3) == 1
    assert engine._first_chunk(10**12) == 1


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="POSIX signals")
def test_ctrl_c_during_a_long_compiled_run_ends_it_within_the_deadline(tmp_path):
    """1000 RK4 substeps a period of the two-link arm, 10^6 periods (10^9 steps, within the caps): a SIGINT once the
    compiled loop runs ends the command within 3 s, exit 130 and one line.  (A chunk of 65536 periods, the
    engine's fixed chunk before, would be ~10^8 RK4 steps, tens of seconds in one compiled call.)"""
    code = textwrap.dedent(
        """
        import sys
        from mpadrc.sim import engine
        nxt = engine._next_chunk
        def marked(chunk, took):
            if not marked.said:
                marked.said = True
                print("LOOP", flush=True)
            return nxt(chunk, took)
        marked.said = False
        engine._next_chunk = marked
        from mpadrc.cli import main
        sys.exit(main(sys.argv[1:]))
        """
    )
    args = [*ARM, "--Ts", "1e-4", "--tau-max", "50", "--duration", "100", "--substeps", "1000", "--no-progress"]
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "simulate", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env(),
        cwd=tmp_path,
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()  # blocks until the loop has run two chunks (imports and compile first)
        assert line.strip() == "LOOP", (line, proc.poll())
        time.sleep(1.0)
        assert proc.poll() is None
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
        took = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130
    assert err.strip().splitlines() == ["mpadrc simulate: interrupted"], err
    assert took < 3.0, took


def test_campaign_run_length_is_bounded_with_the_scenario_substeps(tmp_path):
    """A campaign's runs are checked against the integration cap with the scenario's substeps when it is loaded."""
    from mpadrc.campaign import load_campaign_study

    scen = bundled_file("sim1").read_text()
    assert "duration = 0.5 " in scen and "Ts = 2.0e-7 " in scen
    # 0.01 s / 0.2 us = 5e4 periods x 1e5 substeps = 5e9 steps: the scenario itself is inside the cap
    fine = scen.replace("substeps = 1", "substeps = 100000").replace("duration = 0.5 ", "duration = 0.01 ")
    fine = fine.replace("transient_s = 0.1 ", "transient_s = 0.001 ")
    (tmp_path / "fine.toml").write_text(fine)
    camp = bundled_file("campaign-quick").read_text().replace('scenario = "sim1"', 'scenario = "fine.toml"')
    bad = tmp_path / "bad.toml"
    bad.write_text(camp.replace("duration = 0.002 ", "duration = 1.0 "))
    with pytest.raises(InputError, match=r"\[campaign\] duration: 1e\+05 x .* integration steps, over the cap 1e\+10"):
        load_campaign_study(bad)
    ok = tmp_path / "ok.toml"
    ok.write_text(camp)  # 2 ms: 1e4 periods x 1e5 substeps = 1e9 steps
    assert load_campaign_study(ok).duration == 0.002


def test_scenario_file_duration_is_bounded_in_periods(tmp_path):
    from mpadrc.sim.scenario import load_scenario

    src = bundled_file("sim1").read_text()
    bad = tmp_path / "long.toml"
    bad.write_text(src.replace("duration = 0.5 ", "duration = 201.0 "))  # / 0.2 us = 1.005e9 periods
    with pytest.raises(InputError, match=r"\[scenario\] duration: 1.005e\+09 periods, over the cap 1e\+09"):
        load_scenario(bad)
    ok = tmp_path / "ok.toml"
    ok.write_text(src.replace("duration = 0.5 ", "duration = 200.0 "))  # 1e9 periods: the cap
    assert load_scenario(ok).duration == 200.0
