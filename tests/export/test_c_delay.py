"""The generated C with a delay line (``generate_c(..., delay=d)``): compiled with ``cc``, its torque sequence is
the undelayed controller's shifted by d periods (zero for the first d calls), exactly, for every realization;
its own states follow the torque it computes now, and a flagged input leaves the line as it was."""

from __future__ import annotations

import numpy as np
import pytest
from _ccompile import CController, compile_shared

from mpadrc.controllers import augmented_pd, ladrc, mp_adrc
from mpadrc.errors import InputError
from mpadrc.export import generate_c
from mpadrc_gouvea2023.plant.wing import WingModel

WING = WingModel.from_set("gouvea2023-sim1")
TAU_MAX = np.array([30.0, 25.0, 5.0])
TS = 2e-4


def _controller(name):
    return {
        "mp-adrc": lambda: mp_adrc(80.0, 3e3, [2.42, 2.32, 0.094]),  # innovation form
        "ladrc": lambda: ladrc(WING.input_matrix(np.zeros(3)), 3e3, omega_c=60.0),  # delta form
        "pd": lambda: augmented_pd(4096.0, 89.6, 1e-3, n=3, feedforward=False),  # delta form, feed-through
    }[name]()


def _inputs(steps, seed):
    """Seeded measurements and references, large enough that some steps saturate."""
    rng = np.random.default_rng(seed)
    y = 0.05 * rng.standard_normal((steps, 3))
    r = np.tile([0.1, -0.05, 0.02], (steps, 1))
    rd = 0.3 * rng.standard_normal((steps, 3))
    rdd = 3.0 * rng.standard_normal((steps, 3))
    return y, r, rd, rdd


def _run(c, inputs):
    c.reset()
    out, states = [], []
    for k in range(inputs[0].shape[0]):
        out.append(c.step(*(a[k] for a in inputs)))
        assert c.status == 0
        states.append(c.state[: c.gen.n_states].copy())
    return np.array(out), np.array(states)


@pytest.mark.parametrize("name", ["mp-adrc", "ladrc", "pd"])
@pytest.mark.parametrize("precision", ["double", "float"])
def test_delayed_c_is_the_undelayed_sequence_shifted(name, precision, tmp_path):
    ctrl = _controller(name)
    inputs = _inputs(300, seed=4)
    base = generate_c(ctrl, TS, TAU_MAX, precision=precision, prefix="u0")
    c0 = CController(compile_shared(base, tmp_path / "d0"), base)
    tau0, x0 = _run(c0, inputs)
    assert np.any(np.abs(tau0) == TAU_MAX.astype(c0.dtype))  # some steps saturate
    for d in (1, 3):
        gen = generate_c(ctrl, TS, TAU_MAX, precision=precision, prefix=f"u{d}", delay=d)
        c = CController(compile_shared(gen, tmp_path / f"d{d}"), gen)
        assert c.state_size() == gen.state_size == ctrl.n_states + 3 * (1 + d)
        tau, x = _run(c, inputs)
        assert np.all(tau[:d] == 0.0)
        assert np.array_equal(tau[d:], tau0[:-d])  # bit for bit: the same arithmetic, written d calls later
        assert np.array_equal(x, x0)  # the controller's states follow its own (undelayed) torque
        assert f"delay line of {d} period(s)" in gen.files[f"u{d}_README.md"]


def test_a_flagged_input_leaves_the_delay_line_as_it_was(tmp_path):
    ctrl = _controller("ladrc")
    gen = generate_c(ctrl, TS, TAU_MAX, prefix="fl", delay=2)
    c = CController(compile_shared(gen, tmp_path / "fl"), gen)
    inputs = _inputs(10, seed=1)
    c.reset()
    for k in range(5):
        last = c.step(*(a[k] for a in inputs))
    before = c.state.copy()
    bad = [a[5].copy() for a in inputs]
    bad[0][1] = np.nan
    tau = c.step(*bad)
    assert c.status == 1
    assert np.array_equal(tau, last) and np.array_equal(c.state, before)


@pytest.mark.parametrize("delay", [-1, 1.0, True, 1001])
def test_bad_delay_raises(delay):
    with pytest.raises(InputError, match="delay must be"):
        generate_c(_controller("pd"), TS, TAU_MAX, delay=delay)
