"""Figure labels in the plant's units (issue 23, item 7): a metre axis is labelled in m and N, never in rad and N m.

The figures of runs, validations and campaigns take the axes' units from the plant (``axis_units``); a plant that
mixes angles and lengths labels each panel with its own units.  Judged on figures drawn from small hand-made
results (the figure functions read only the fields used here).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.figure import Figure

from mpadrc.plants.units import effort_word
from mpadrc.plotting import report as rp
from mpadrc.plotting.campaign import _unit
from mpadrc.plotting.frequency import validation_plot


def _run(units):
    n = len(units)
    t = np.linspace(0.0, 1.0, 11)
    z = np.zeros((t.size, n))
    return SimpleNamespace(
        scenario="s",
        label="mp-adrc",
        summary={"saturation_fraction": 0.0, "diverged": False},
        t=t,
        q_lo=z,
        q_hi=z + 1.0,
        q_ref=z + 0.5,
        error_lo=z - 1e-3,
        error_hi=z + 1e-3,
        tau_lo=z - 1.0,
        tau_hi=z + 1.0,
        axis_names=tuple(f"a{i}" for i in range(n)),
        axis_units=units,
    )


def test_effort_word():
    assert effort_word(("rad", "rad")) == "torque"
    assert effort_word(("m",)) == "force"
    assert effort_word(("m", "rad")) == "effort"


@pytest.mark.parametrize(
    ("units", "position", "error", "effort"),
    [
        (("rad", "rad"), "angle (rad)", "error (rad)", "torque (N m)"),
        (("m", "m"), "position (m)", "error (m)", "force (N)"),
        (("m", "rad"), "position", "error", "effort"),
    ],
)
def test_sim_run_labels(units, position, error, effort):
    fig = rp.sim_run({"run": _run(units)}, Figure())
    axs = np.array(fig.axes).reshape(3, len(units))
    assert [axs[k, 0].get_ylabel() for k in range(3)] == [position, error, effort]
    titles = [axs[0, i].get_title() for i in range(len(units))]
    if len(set(units)) > 1:  # each panel names its own units
        assert titles == ["a0 (m; N)", "a1 (rad; N m)"]
    else:
        assert titles == ["a0", "a1"]


def test_sim_compare_labels_metres():
    runs = {"x": _run(("m",)), "y": _run(("m",))}
    fig = rp.sim_compare({"runs": runs, "signal": "tau"}, Figure())
    assert fig.axes[0].get_ylabel() == "force (N)"
    fig = rp.sim_compare({"runs": runs, "signal": "error"}, Figure())
    assert fig.axes[0].get_ylabel() == "error (m)"


def test_sim_compare_mixed_names_each_panel():
    fig = rp.sim_compare({"runs": {"x": _run(("m", "rad"))}, "signal": "tau"}, Figure())
    assert [ax.get_title() for ax in fig.axes[:2]] == ["a0 (N)", "a1 (N m)"]


def test_campaign_metric_units():
    units = {"x": "m", "psi": "rad"}
    assert _unit("rms_error.x", units) == "m"
    assert _unit("control_noise.x", units) == "N"
    assert _unit("total_variation_per_s.psi", units) == "N m/s"
    assert _unit("saturation_fraction", units) == ""
    # no units given (a campaign read back from its folder): no unit rather than a wrong one
    assert _unit("rms_error.x", None) == ""
    assert _unit("rms_error.q9", units) == ""


def test_validation_plot_labels_metres():
    pt = SimpleNamespace(
        error_sim=np.array([1e-3 + 0j]),
        error_lin=np.array([1.1e-3 + 0j]),
        torque_sim=np.array([2.0 + 0j]),
        torque_lin=np.array([2.1 + 0j]),
        frequency_hz=1.0,
    )
    result = SimpleNamespace(
        points=(pt, pt),
        frequencies_hz=np.array([1.0, 2.0]),
        axis_names=("x",),
        axis_units=("m",),
        max_rel_error=0.1,
        tolerance=0.2,
    )
    fig = Figure()
    ax = (fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2))
    validation_plot(result, ax=ax)
    assert ax[0].get_ylabel() == "|tracking error| (m)"
    assert ax[1].get_ylabel() == "|force| (N)"


def test_result_plot_labels_from_a_run_of_a_metre_plant():
    """A run of a plant of one's own (a 1-axis carriage of Eq. (21) in metres) labels its figure in m and N, from
    the engine's ``meta["axis_units"]``."""
    import mpadrc
    from mpadrc.plotting import result_plot
    from mpadrc.sim.references import ConstantReference

    plant = mpadrc.LinearPlant(
        A1=np.array([[-0.25]]),
        A0=np.array([[0.0]]),
        B=np.array([[0.5]]),
        name="carriage",
        axis_names=("x",),
        axis_units=("m",),
    )
    ctrl = mpadrc.mp_adrc(20.0, 200.0, 0.5, n=1)
    res = mpadrc.simulate(plant, ctrl, ConstantReference(np.array([0.1])), duration=0.05, Ts=1e-3)
    assert list(res.meta["axis_units"]) == ["m"]
    fig = Figure()
    result_plot(res, fig=fig)
    assert [fig.axes[k].get_ylabel() for k in range(3)] == ["position (m)", "error (m)", "force (N)"]


def test_loop_maps_carry_the_plants_units():
    """The channel maps of the exact loop give their units from the plant's axes (through its Linearization):
    m and N on a carriage, rad and N m on the wing, "the axes' own units" on a plant that mixes them."""
    import mpadrc
    from mpadrc.linear.frequency import loop_frequency_response

    def units(plant, q, beta0):
        fr = loop_frequency_response(plant.linearize(q), mpadrc.mp_adrc(10.0, 100.0, beta0), omega=[1.0, 10.0])
        return {k: m.units for k, m in fr.maps.items()}

    def lp(u):
        return mpadrc.LinearPlant(A1=np.zeros((2, 2)), A0=np.zeros((2, 2)), B=np.eye(2), axis_units=u)

    assert units(lp(("m", "m")), [0, 0], [1, 1]) == {
        "error_from_reference": "m/m",
        "error_from_disturbance": "m/(m/s^2)",
        "torque_from_reference": "N/m",
        "torque_from_noise": "N/m",
    }
    assert units(mpadrc.plant("two-link-arm"), [0, 0], [1, 1])["torque_from_noise"] == "N m/rad"
    assert set(units(lp(("m", "rad")), [0, 0], [1, 1]).values()) == {"the axes' own units"}
