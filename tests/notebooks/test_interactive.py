"""Notebook 07's dashboard (mpadrc.plotting.interactive) driven through its ipywidgets sliders, as a person would:
each slider's callback redraws the figure, and what is drawn moves as the library predicts (poles from an
independent closed-loop build, Gershgorin discs scaling linearly with beta0, the sampled verdict flipping with
Ts, the root locus recomputed when omega0 changes)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from mpadrc.controllers import mp_adrc  # noqa: E402
from mpadrc.errors import InputError  # noqa: E402
from mpadrc.linear import as_linearization, closed_loop, max_stable_Ts  # noqa: E402
from mpadrc.plotting.interactive import TuningDashboard, step_response  # noqa: E402

pytest.importorskip("ipywidgets")

B = np.array([[1000.0, 50.0], [30.0, 1500.0]])
A1 = np.array([[0.5, 0.0], [0.0, 0.8]])
A0 = np.array([[-20.0, 5.0], [5.0, -40.0]])


@pytest.fixture(scope="module")
def ui():
    dash = TuningDashboard(B, A1, A0, p=80.0, omega0=3e4, beta0=1.0, Ts=1e-5, b_range=(1e-2, 1e3), n_locus=12,
                           n_omega=60)
    return dash, dash.widgets()


def _sorted(z: np.ndarray) -> np.ndarray:
    z = np.asarray(z)
    return z[np.lexsort((z.imag, z.real))]


def _drawn_poles(dash) -> np.ndarray:
    line = dash.artists["poles"]
    return np.asarray(line.get_xdata()) + 1j * np.asarray(line.get_ydata())


def test_sliders_are_log_scaled(ui) -> None:
    _, box = ui
    assert set(box.sliders) == {"p", "omega0", "beta0", "Ts"}
    for s in box.sliders.values():
        assert type(s).__name__ == "FloatLogSlider" and s.base == 10


def test_beta0_slider_moves_the_poles_as_predicted(ui) -> None:
    dash, box = ui
    before = _drawn_poles(dash)
    box.sliders["beta0"].value = 4.0
    assert dash.values["beta0"] == pytest.approx(4.0, rel=0.05)  # the slider snaps to its log step
    b = dash.values["beta0"]
    expected = closed_loop(as_linearization(B, A1=A1, A0=A0), mp_adrc(80.0, 3e4, b * np.eye(2), n=2)).poles
    drawn = _drawn_poles(dash)
    np.testing.assert_allclose(_sorted(drawn), _sorted(expected), rtol=1e-9, atol=1e-6)
    assert not np.allclose(_sorted(drawn), _sorted(before))


def test_gershgorin_discs_scale_with_beta0(ui) -> None:
    dash, box = ui
    box.sliders["beta0"].value = 2.0
    b1 = dash.values["beta0"]
    r1 = [np.ptp(p.get_xy()[:, 0]) for p in dash.artists["discs"]]
    box.sliders["beta0"].value = 8.0
    b2 = dash.values["beta0"]
    r2 = [np.ptp(p.get_xy()[:, 0]) for p in dash.artists["discs"]]
    np.testing.assert_allclose(np.array(r2) / np.array(r1), b2 / b1, rtol=1e-9)  # c0 B beta0 is linear in b


def test_ts_slider_flips_the_sampled_verdict(ui) -> None:
    dash, box = ui
    box.sliders["beta0"].value = 1.0
    plant = as_linearization(B, A1=A1, A0=A0)
    ctrl = mp_adrc(dash.values["p"], dash.values["omega0"], dash.values["beta0"] * np.eye(2), n=2)
    ts_max = max_stable_Ts(plant, ctrl).Ts_max
    lo, hi = box.sliders["Ts"].min, box.sliders["Ts"].max
    assert 10 ** lo < ts_max < 10 ** hi, "the slider range must straddle the sampled limit for this test"
    box.sliders["Ts"].value = ts_max / 3
    assert dash.verdict_now.sampled.stable and "sampled at" in dash.axes[3].get_title()
    box.sliders["Ts"].value = ts_max * 3
    assert not dash.verdict_now.sampled.stable
    assert "UNSTABLE" in dash.axes[3].get_title().split("sampled")[1]


def test_omega0_slider_recomputes_the_locus(ui) -> None:
    dash, box = ui
    old = dash.locus()
    box.sliders["omega0"].value = 6e4
    new = dash.locus()
    assert new is not old and new.fixed["omega0"] == pytest.approx(dash.values["omega0"])
    drawn = np.concatenate([ln.get_xdata() for ln in dash.axes[0].lines[: new.branches.shape[1]]])
    np.testing.assert_allclose(np.sort(drawn), np.sort(new.branches.real.ravel()))
    assert dash.artists["sigma"][0].get_xdata()[-1] == pytest.approx(10 * dash.values["omega0"])


def test_unknown_or_bad_values_are_input_errors(ui) -> None:
    dash, _ = ui
    with pytest.raises(InputError, match="unknown value"):
        dash.update(kappa=3.0)
    with pytest.raises(InputError, match="positive"):
        dash.update(Ts=-1.0)


def test_step_response_of_a_first_order_loop() -> None:
    """Against the closed form 1 - exp(-a t) of x' = -a x + a r, y = x."""

    class Loop:
        n = 1
        A = np.array([[-5.0]])
        B = np.array([[5.0, 0.0, 0.0, 0.0]])
        C = np.array([[1.0]])
        D = np.zeros((1, 4))

    st = step_response(Loop(), 1.0, 101)
    np.testing.assert_allclose(st.y[:, 0], 1.0 - np.exp(-5.0 * st.t), rtol=1e-12, atol=1e-14)
