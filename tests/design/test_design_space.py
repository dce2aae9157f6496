"""The design-space study's answer (rate_needed) and its figure, on a synthetic study; the real one in quick mode."""

from __future__ import annotations

import math

import pytest

from mpadrc.design.space import DesignPoint, DesignSpace, rate_needed
from mpadrc.sim.result import Metrics


def _pt(Ts, err, rank=0, noise=1.0):
    return DesignPoint(
        Ts=Ts,
        rank=rank,
        p=1.0,
        omega0=10.0,
        beta0=(1.0,),
        radius_worst=0.9,
        decay_rate=1.0,
        noise_gain=1.0,
        metrics=Metrics(
            rms_error=(err,),
            max_abs_error=(0.3,),
            max_abs_torque=(1.0,),
            control_noise=(noise,),
            total_variation_per_s=(1.0,),
            saturation_fraction=0.0,
            diverged=False,
            divergence_time=None,
            divergence_reason="",
            transient_s=0.0,
            noise_cutoff_hz=1.0,
        ),
        max_error=(0.3,),
        initial_error=(0.3,),
        shift_direct=0.0,
        shift_delta=0.0,
        stable_direct=True,
        stable_delta=True,
        decay_shift_direct=1e-3,
        decay_shift_delta=1e-3,
    )


def test_rate_needed_interpolates_log_log():
    """Error 1e-4 at 1 us and 1e-2 at 100 us (slope 1 in log-log): 1e-3 is met at 10 us exactly."""
    space = DesignSpace(
        plant="x", Ts_values=(1e-6, 1e-4), points=(_pt(1e-6, 1e-4), _pt(1e-4, 1e-2)), infeasible=(), fixed=()
    )
    got = rate_needed(space, 1e-3)
    assert got["Ts_grid"] == 1e-6
    assert math.isclose(got["Ts_interpolated"], 1e-5, rel_tol=1e-12)
    assert rate_needed(space, 1e-5)["Ts_grid"] is None


def test_best_takes_the_least_error_per_rate():
    space = DesignSpace(
        plant="x", Ts_values=(1e-6,), points=(_pt(1e-6, 5e-3, 1, 0.1), _pt(1e-6, 1e-3, 0, 2.0)), infeasible=(), fixed=()
    )
    assert [p.rank for p in space.best()] == [0]


def test_figure_draws():
    from matplotlib.figure import Figure

    from mpadrc.plotting.design_space import report_figure

    space = DesignSpace(
        plant="x",
        Ts_values=(1e-6, 1e-4, 1e-2),
        points=(_pt(1e-6, 1e-4), _pt(1e-4, 1e-2)),
        infeasible=((1e-2, "no design"),),
        fixed=(),
    )
    fig = report_figure({"space": space, "target": 1e-3}, Figure())
    assert len(fig.axes) == 3 and fig.axes[0].get_lines()


@pytest.mark.slow
def test_section_quick(monkeypatch):
    """The report section on the paper study's first scenario, two rates: a proposal at 1 us meets 1 mrad."""
    from mpadrc.report import load_report_study
    from mpadrc.report.sections import design_space as sec
    from mpadrc_gouvea2023.report import DESIGN_SPACE  # the paper study's grid, given by its extension

    monkeypatch.setitem(
        DESIGN_SPACE, "quick", {"Ts": (1e-6, 1e-4), "duration": 0.3, "transient_s": 0.15, "noise_fractions": ()}
    )
    study = load_report_study("paper")
    res = sec.compute(study, study.config(True), {}, None, quick=True)
    need = res.data["rate_needed"]
    assert need["Ts_grid"] == 1e-6
    rows = res.tables[0].rows
    assert rows and all(r[10] for r in rows)  # start-ups within the initial error


def test_each_design_says_how_much_delay_it_tolerates():
    """A design's delay margin (samples): the delayed sampled loop is proved stable just below it and refuted just
    above it (the loop built directly by mpadrc.linear.sampled_loop)."""
    import numpy as np

    import mpadrc
    from mpadrc.design.space import _delay_margin
    from mpadrc.linear import as_linearization, sampled_loop
    from mpadrc.linear.proposal import plant_points, propose_at_rate

    plant = mpadrc.LinearPlant(A1=[[0.0]], A0=[[0.0]], B=[[1000.0]])
    Ts = 1e-3
    ctrl = propose_at_rate(plant_points(plant, [[0.0]]), Ts=Ts).controller()
    P = as_linearization(plant, q=np.zeros(1))
    d, how = _delay_margin(P, ctrl, Ts)
    assert how.startswith("scanned") and d is not None and d > 0.1
    assert sampled_loop(P, ctrl, Ts=Ts, delay=0.98 * d).stability.holds
    assert sampled_loop(P, ctrl, Ts=Ts, delay=1.02 * d).stability.fails


def test_the_certified_box_covers_a_slow_references_whole_period():
    """A 0.2 Hz sinusoid reaches its minimum at 3.75 s: the box the design space certifies (the reference sampled
    over one period of its slowest component at least, not a fixed 1 s) covers it."""
    from mpadrc.report.sections.design_space import _box
    from mpadrc.sim.references import SinusoidReference

    ref = SinusoidReference(amplitude=(0.5, 0.1), frequency_hz=(0.2, 0.2), offset=(0.0, 0.05))
    lo, hi = _box(ref, None, 1.0)
    assert lo == pytest.approx([-0.5, -0.05], abs=1e-6) and hi == pytest.approx([0.5, 0.15], abs=1e-6)
    lo1, _ = _box(SinusoidReference(amplitude=(0.5,), frequency_hz=(4.0,)), None, 0.5)
    assert lo1 == pytest.approx([-0.5], abs=1e-5)  # a fast reference: 1 s covers it, as before
