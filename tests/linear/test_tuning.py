"""Window sweeps, maps, root loci and the tuning helper (mpadrc.linear.tuning/maps/rootlocus/proposal).

The window itself (mpadrc.linear.stability_window) is tested in tests/linear/test_windows.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc.controllers import mp_adrc
from mpadrc.linear import (
    as_linearization,
    closed_loop,
    gain_locus,
    propose_tuning,
    sampled_loop,
    stability_map,
    stability_window,
    window_sweep,
)
from mpadrc.linear.tuning import scan_intervals, siso_window
from mpadrc_gouvea2023.wing import wing_linearization, wing_model


def test_scan_finds_every_interval():
    # f < 0 on (1, 2) and (10, 20): two intervals, found and bisected
    def f(x):
        x = np.asarray(x)
        return np.where(((x > 1) & (x < 2)) | ((x > 10) & (x < 20)), -1.0, 1.0)

    ivs, edges, _, _ = scan_intervals(f, 0.1, 100.0, n_grid=50, rtol=1e-12)
    assert len(ivs) == 2 and len(edges) == 4
    assert ivs[0] == pytest.approx((1.0, 2.0), rel=1e-9) and ivs[1] == pytest.approx((10.0, 20.0), rel=1e-9)


def test_window_sweep_matches_closed_form_in_omega0_and_p():
    sw = window_sweep([[1.0]], p=80.0, values=[1e4, 3e4, 1e5], parameter="omega0", n_grid=121, scan=(1.0, 1e7))
    for v, (lo, hi) in zip(sw.values, [w.intervals[0] for w in sw.windows], strict=True):
        assert (lo, hi) == pytest.approx(siso_window(80.0, v), rel=1e-6)
    sp = window_sweep([[1.0]], omega0=3e4, values=[10.0, 100.0, 1000.0], parameter="p", n_grid=121, scan=(1e-1, 1e7))
    for v, w in zip(sp.values, sp.windows, strict=True):
        assert w.intervals[0] == pytest.approx(siso_window(v, 3e4), rel=1e-6)
    with pytest.raises(ValueError, match="parameter"):
        window_sweep([[1.0]], p=1.0, values=[1.0], parameter="beta0")


def test_map_agrees_with_pointwise_poles_and_theorem():
    from mpadrc.linear import theorem1

    lin = wing_linearization(wing_model("sim1"), np.zeros(3))
    bs = np.geomspace(1e-3, 1e4, 9)
    ws = np.geomspace(3e3, 3e5, 4)
    m = stability_map(lin.B, b_values=bs, parameter="omega0", values=ws, p=80.0, A1=lin.A1, A0=lin.A0)
    P = as_linearization(lin)
    rng = np.random.default_rng(3)
    for _ in range(5):
        i, j = rng.integers(ws.size), rng.integers(bs.size)
        loop = closed_loop(P, mp_adrc(80.0, ws[i], bs[j], n=3))
        assert m.max_real_part[i, j] == pytest.approx(loop.max_real_part, rel=1e-6, abs=1e-6)
        assert bool(m.theorem_holds[i, j]) is theorem1(lin.B, 80.0, ws[i], bs[j], A1=lin.A1, A0=lin.A0).holds
    # Table 2's beta0 = 5000 lies in the theorem's region and is unstable at every omega0 here
    assert m.agreement["theorem_but_unstable"] > 0
    mp = stability_map(lin.B, b_values=bs, parameter="p", values=[20.0, 80.0], omega0=3e4, A1=lin.A1, A0=lin.A0)
    assert mp.max_real_part.shape == (2, bs.size)


def test_root_locus_tracks_and_crossings_match_window():
    lin = wing_linearization(wing_model("sim1"), np.zeros(3))
    rl = gain_locus(lin, 80.0, 3e4, parameter="beta0", values=np.geomspace(1e-2, 10.0, 40))
    P = as_linearization(lin)
    # branches are the pointwise poles, reordered
    for k in (0, len(rl.values) // 2, -1):
        ev = closed_loop(P, mp_adrc(80.0, 3e4, rl.values[k], n=3)).poles
        assert np.allclose(np.sort_complex(rl.branches[k]), np.sort_complex(ev), rtol=1e-6, atol=1e-6)
    # continuity: consecutive points of a branch are close relative to their size
    step = np.abs(np.diff(rl.branches, axis=0)) / (np.abs(rl.branches[1:]) + 1.0)
    assert np.max(step) < 0.5
    w = stability_window(lin.B, 80.0, 3e4, A1=lin.A1, A0=lin.A0, scan=(1e-2, 10.0), n_grid=121)
    into_lhp = [c.value for c in rl.crossings if c.direction < 0]
    into_rhp = [c.value for c in rl.crossings if c.direction > 0]
    assert max(into_lhp) == pytest.approx(w.intervals[0][0], rel=1e-6)
    assert min(into_rhp) == pytest.approx(w.intervals[0][1], rel=1e-6)
    # the upper crossing happens at the SISO phase crossover near 1.7e4 rad/s
    assert min(rl.crossings, key=lambda c: abs(c.value - w.intervals[0][1])).omega == pytest.approx(1.72e4, rel=0.01)


def test_root_locus_in_omega0_and_p():
    rl = gain_locus([[1000.0]], parameter="omega0", values=np.geomspace(3e3, 3e5, 30), p=80.0, beta0=10.0)
    P = as_linearization([[1000.0]])
    for c in rl.crossings:
        assert closed_loop(P, mp_adrc(80.0, c.value * (1 + 1e-5), 10.0, n=1)).stable is (c.direction < 0)
        assert closed_loop(P, mp_adrc(80.0, c.value * (1 - 1e-5), 10.0, n=1)).stable is (c.direction > 0)
    assert len(rl.crossings) == 1 and rl.crossings[0].direction < 0  # k = 1e4 > k_+(3e3)
    # the crossing is where k = 1e4 meets the closed-form upper edge k_+(omega0)
    assert siso_window(80.0, rl.crossings[0].value)[1] == pytest.approx(1e4, rel=1e-6)
    rp = gain_locus([[1000.0]], parameter="p", values=np.geomspace(1.0, 3e3, 30), omega0=3e4, beta0=0.3)
    assert rp.branches.shape[1] == 8
    with pytest.raises(ValueError, match="beta0"):
        gain_locus([[1.0]], parameter="p", values=[1.0, 2.0], omega0=3e4)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({}, "p and omega0 required"),  # no silent default to the paper's p = 80, omega0 = 3e4
        ({"p": 80.0}, "omega0 required"),
        ({"p": 80.0, "omega0": 3e4, "beta0": 5.0}, "beta0= given while sweeping beta0"),
    ],
)
def test_root_locus_beta0_sweep_needs_p_omega0_and_refuses_beta0(kw, match):
    from mpadrc.errors import InputError

    with pytest.raises(InputError, match=match):
        gain_locus([[1000.0]], parameter="beta0", values=[1.0, 2.0], **kw)


@pytest.mark.parametrize(
    "par, kw, match",
    [
        ("omega0", {"beta0": 1.0}, "p required"),
        ("omega0", {"p": 80.0, "omega0": 3e4, "beta0": 1.0}, "omega0= given while sweeping omega0"),
        ("p", {"p": 80.0, "omega0": 3e4, "beta0": 1.0}, "p= given while sweeping p"),
        ("p", {"omega0": 3e4, "beta0": 1.0, "direction": "per-axis"}, "direction= applies to beta0 sweeps only"),
    ],
)
def test_root_locus_refuses_what_the_sweep_would_ignore(par, kw, match):
    from mpadrc.errors import InputError

    with pytest.raises(InputError, match=match):
        gain_locus([[1000.0]], parameter=par, values=[1e3, 2e3], **kw)


def test_proposal_meets_its_constraints():
    wing = wing_model("sim1")
    from mpadrc_gouvea2023.wing import wing_plants

    plants = wing_plants(wing, [[0.0, 0.0, 0.0], [0.2, 0.3, 0.1]])
    pr = propose_tuning(
        plants,
        Ts=1e-5,
        gain_margin=2.0,
        noise_limit=2e3,
        p_values=[20.0, 40.0, 80.0],
        omega0_values=[3e3, 1e4, 3e4],
        n_k=5,
    )
    assert pr.noise_peak <= 2e3 and pr.reason and pr.criterion
    for P in plants:
        for g in (0.5, 1.0, 2.0):
            c = mp_adrc(pr.p, pr.omega0, g * pr.beta0)
            loop = closed_loop(P, c)
            assert loop.stable
            assert sampled_loop(P, c, Ts=1e-5).stable
    best = max(
        c.decay_rate
        for c in pr.candidates
        if c.stable_gain_range and c.sampled_stable and c.noise_peak is not None and c.noise_peak <= 2e3
    )
    assert pr.decay_rate == pytest.approx(best)
    assert pr.decay_rate == pytest.approx(
        -max(closed_loop(P, mp_adrc(pr.p, pr.omega0, pr.beta0)).max_real_part for P in plants), rel=1e-6
    )
    with pytest.raises(ValueError, match="gain_margin"):
        propose_tuning(plants, Ts=1e-5, gain_margin=0.5)


def test_the_proposals_criterion_gives_the_noise_peak_in_the_plants_units():
    """With the plant's units the noise peak is said in effort per position (N/m for a metre axis); without them,
    per unit of sensor noise: never the wing's N m/rad for another plant."""
    from mpadrc.linear import propose_tuning

    kw = dict(Ts=1e-3, p_values=[10.0, 20.0], omega0_values=[200.0, 400.0], n_k=3)
    with_units = propose_tuning([[2.0]], units=("m", "N"), **kw)
    bare = propose_tuning([[2.0]], **kw)
    assert "noise-to-effort peak" in with_units.reason and " N/m." in with_units.reason
    assert "per unit of sensor noise" in bare.reason and "N m" not in bare.reason
    assert with_units.reason.replace(" N/m.", " per unit of sensor noise.") == bare.reason
