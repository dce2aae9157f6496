"""Notebook 07's dashboard (mpadrc.plotting.interactive) driven through its ipywidgets sliders, as a person would:
each slider's callback redraws the figure, and what is drawn moves as the library predicts: poles from an
independent closed-loop build; the Gershgorin discs of B beta0 (centres diag(B beta0), radii the off-diagonal
row / column sums) on the stability region K(p, omega0), whose drawn boundary is region.py's own; the region's
verdict and colour turning to unstable exactly when the nominal loop's poles do; the sampled verdict flipping
with Ts; the root locus recomputed when omega0 changes and K reused while only beta0 moves."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import same_color  # noqa: E402

from mpadrc.controllers import mp_adrc  # noqa: E402
from mpadrc.errors import InputError  # noqa: E402
from mpadrc.linear import as_linearization, closed_loop, max_stable_Ts, stability_region  # noqa: E402
from mpadrc.plotting.interactive import (  # noqa: E402
    STABLE_COLOUR,
    UNSTABLE_COLOUR,
    RegionCache,
    TuningDashboard,
    loop_step_response,
)

pytest.importorskip("ipywidgets")

B = np.array([[1000.0, 50.0], [30.0, 1500.0]])
A1 = np.array([[0.5, 0.0], [0.0, 0.8]])
A0 = np.array([[-20.0, 5.0], [5.0, -40.0]])


@pytest.fixture(scope="module")
def ui():
    dash = TuningDashboard(
        B, A1, A0, p=80.0, omega0=3e4, beta0=1.0, Ts=1e-5, b_range=(1e-2, 1e3), n_locus=12, n_omega=60
    )
    return dash, dash.widgets()


@pytest.fixture(scope="module")
def nominal():
    """A1 = A0 = 0: eigenvalues of B beta0 in K is then the exact loop's stability test."""
    dash = TuningDashboard(B, p=80.0, omega0=3e4, beta0=1.0, Ts=1e-5, b_range=(1e-2, 1e3), n_locus=12, n_omega=40)
    return dash, dash.widgets()


def _sorted(z: np.ndarray) -> np.ndarray:
    z = np.asarray(z)
    return z[np.lexsort((z.imag, z.real))]


def _drawn_poles(dash) -> np.ndarray:
    line = dash.artists["poles"]
    return np.asarray(line.get_xdata()) + 1j * np.asarray(line.get_ydata())


def _unpolar(dash, line) -> np.ndarray:
    """Invert the region panel's log-polar map: (x, y) -> r_min 10^hypot(x, y) e^(j atan2(y, x))."""
    x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
    return dash.state.region.r_min * 10.0 ** np.hypot(x, y) * np.exp(1j * np.arctan2(y, x))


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


@pytest.mark.parametrize("b", [2.0, 8.0])
def test_drawn_discs_are_the_gershgorin_discs_of_B_beta0(ui, b) -> None:
    """Every drawn row disc is the circle of centre (B beta0)_ii and radius sum_j!=i |(B beta0)_ij| (columns:
    the column sums), and the centres' markers sit at diag(B beta0); the eigenvalue markers at eig(B beta0)."""
    dash, box = ui
    box.sliders["beta0"].value = b
    K = B * dash.values["beta0"]
    off = np.abs(K) - np.diag(np.abs(np.diag(K)))
    for lines, radii in ((dash.artists["rows"], off.sum(axis=1)), (dash.artists["columns"], off.sum(axis=0))):
        assert len(lines) == 2
        for i, ln in enumerate(lines):
            z = _unpolar(dash, ln)
            np.testing.assert_allclose(np.abs(z - K[i, i]), radii[i], rtol=1e-9)
            assert np.ptp(z.real) == pytest.approx(2 * radii[i], rel=1e-3)  # the whole circle is drawn
    np.testing.assert_allclose(_unpolar(dash, dash.artists["centres"]), np.diag(K), rtol=1e-12)
    np.testing.assert_allclose(
        _sorted(_unpolar(dash, dash.artists["eigenvalues"])), _sorted(np.linalg.eigvals(K)), rtol=1e-9
    )


def test_drawn_boundary_is_region_py_boundary(ui) -> None:
    """Differential: the boundary the panel holds and draws (omega0 times the cached one of K(p/omega0, 1)) is
    StabilityRegion.boundary at the same p, omega0, before and after omega0 moves."""
    dash, box = ui
    for w in (3e4, 1e5):
        box.sliders["omega0"].value = w
        p, w0 = dash.values["p"], dash.values["omega0"]
        half = stability_region(p, w0).boundary(dash.region_cache.n_boundary)
        ref = np.concatenate([half, np.conj(half[::-1])])
        np.testing.assert_allclose(dash.state.region.boundary, ref, rtol=1e-12)
        drawn = _unpolar(dash, dash.artists["boundary"])
        seen = np.abs(ref) >= dash.state.region.r_min  # below r_min the log-polar map clamps to the origin
        assert seen.sum() > 100
        np.testing.assert_allclose(drawn[seen], ref[seen], rtol=1e-9)
        win = stability_region(p, w0).real_window()
        np.testing.assert_allclose(np.ravel(dash.state.region.real_window), np.ravel(win), rtol=1e-9)
    box.sliders["omega0"].value = 3e4


def test_region_scales_with_omega0_at_fixed_ratio() -> None:
    """K(p, omega0) = omega0 K(p/omega0, 1) (module docstring of plotting.interactive): seeded points decided
    the same way in both, the boundary and the real window scale, and the cache computes one ratio once."""
    rng = np.random.default_rng(7)
    cache = RegionCache(n_boundary=501)
    for p, w0 in ((80.0, 3e4), (5.0, 2e2), (300.0, 1e4)):
        ratio = p / w0
        lam = w0 * 10.0 ** rng.uniform(-4, 1.5, 400) * np.exp(1j * rng.uniform(-np.pi, np.pi, 400))
        big, unit = stability_region(p, w0).membership(lam), stability_region(ratio, 1.0).membership(lam / w0)
        decided = ~(big.undecided | unit.undecided)
        assert decided.sum() > 390 and 0 < big.inside.sum() < 400
        np.testing.assert_array_equal(big.inside[decided], unit.inside[decided])
        np.testing.assert_allclose(cache.boundary(p, w0), stability_region(p, w0).boundary(501), rtol=1e-12)
        np.testing.assert_allclose(
            np.ravel(cache.real_window(p, w0)), np.ravel(stability_region(p, w0).real_window()), rtol=1e-9
        )
        gr, gt, inside = cache.membership_map(p, w0, w0 * 1e-3, w0 * 10)
        Z = gr[:, None] * np.exp(1j * gt[None, :])
        direct = stability_region(p, w0).membership(Z.ravel())  # membership point by point, at the real scale
        ends = np.array([e for iv in cache.rays(p, w0) for a_b in iv for e in a_b if np.isfinite(e)])
        near_end = np.min(np.abs(np.log(gr[:, None] / ends[None, :])), axis=1) < 1e-6 if ends.size else gr < 0
        ok = ~direct.undecided & ~np.repeat(near_end, gt.size)
        assert ok.sum() > 0.95 * ok.size and 0 < inside.sum() < inside.size
        np.testing.assert_array_equal(inside.ravel()[ok], direct.inside[ok])
    n = dict(cache.computed)
    cache.boundary(160.0, 6e4), cache.real_window(160.0, 6e4), cache.membership_map(160.0, 6e4, 60.0, 6e5)
    assert cache.computed == n  # 160 / 6e4 == 80 / 3e4: nothing new computed


def test_verdict_and_colour_follow_the_nominal_poles(nominal) -> None:
    """Across the beta0 slider (A1 = A0 = 0): eigenvalues of B beta0 in K <=> the closed loop's poles in the
    open LHP; the title and the eigenvalue markers say so; the discs in K imply it (Gershgorin)."""
    dash, box = nominal
    seen = set()
    for b in (0.01, 0.1, 1.0, 10.0, 25.0, 100.0, 1000.0):
        box.sliders["beta0"].value = b
        reg = dash.state.region
        stable = closed_loop(as_linearization(B), mp_adrc(80.0, 3e4, dash.values["beta0"] * np.eye(2), n=2)).stable
        assert reg.eigenvalues_in_region == stable == dash.state.exact.stable, b
        title = dash.axes[1].get_title()
        assert ("yes: stable" in title) == stable and ("NO: unstable" in title) == (not stable)
        colour = STABLE_COLOUR if stable else UNSTABLE_COLOUR
        assert same_color(dash.artists["eigenvalues"].get_color(), colour)
        assert same_color(dash.axes[1].title.get_color(), colour)
        if reg.rows_in_region or reg.cols_in_region:
            assert stable
        for ln in dash.artists["rows"]:
            assert same_color(ln.get_color(), STABLE_COLOUR if reg.rows_in_region else UNSTABLE_COLOUR)
        seen.add((stable, reg.discs_in_region))
    assert {s for s, _ in seen} == {True, False} and (True, True) in seen  # both verdicts, and discs inside once
    box.sliders["beta0"].value = 1.0


def test_beta0_and_ts_moves_reuse_K_and_the_locus(ui) -> None:
    dash, box = ui
    box.sliders["beta0"].value = 1.0
    n = dict(dash.region_cache.computed)
    locus = dash.locus()
    box.sliders["beta0"].value = 3.0
    assert "locus" not in dash.recomputed and dash.locus() is locus
    box.sliders["Ts"].value = 2e-5
    assert dash.recomputed == ("sampled",)
    box.sliders["Ts"].value = 1e-5
    assert dash.region_cache.computed["boundary"] == n["boundary"]  # same p / omega0: K's boundary not recomputed


def test_ts_slider_flips_the_sampled_verdict(ui) -> None:
    dash, box = ui
    box.sliders["beta0"].value = 1.0
    plant = as_linearization(B, A1=A1, A0=A0)
    ctrl = mp_adrc(dash.values["p"], dash.values["omega0"], dash.values["beta0"] * np.eye(2), n=2)
    ts_max = max_stable_Ts(plant, ctrl).Ts_max
    lo, hi = box.sliders["Ts"].min, box.sliders["Ts"].max
    assert 10**lo < ts_max < 10**hi, "the slider range must straddle the sampled limit for this test"
    box.sliders["Ts"].value = ts_max / 3
    assert dash.state.sampled.stable and "sampled at" in dash.axes[3].get_title()
    box.sliders["Ts"].value = ts_max * 3
    assert not dash.state.sampled.stable
    assert "UNSTABLE" in dash.axes[3].get_title().split("sampled")[1]


def test_omega0_slider_recomputes_the_locus(ui) -> None:
    dash, box = ui
    old = dash.locus()
    box.sliders["omega0"].value = 6e4
    new = dash.locus()
    assert new is not old and new.fixed["omega0"] == pytest.approx(dash.values["omega0"])
    assert "locus" in dash.recomputed
    drawn = np.concatenate([ln.get_xdata() for ln in dash.artists["branches"]])
    assert len(dash.artists["branches"]) == new.branches.shape[1]
    np.testing.assert_allclose(np.sort(drawn), np.sort(new.branches.real.ravel()))
    assert dash.artists["sigma"][0].get_xdata()[-1] == pytest.approx(10 * dash.values["omega0"])
    box.sliders["omega0"].value = 3e4


def test_the_image_widget_shows_each_redraw(ui) -> None:
    dash, box = ui
    before = box.image.value
    box.sliders["beta0"].value = 50.0
    after = box.image.value
    assert after[:8] == b"\x89PNG\r\n\x1a\n" and after != before
    box.sliders["beta0"].value = 1.0


def test_no_output_widget(ui) -> None:
    """The figure travels as an Image widget's value, never through an Output widget (whose captured displays
    nbclient sends back to the kernel on the shell channel while a cell runs: see plotting.interactive)."""
    import ipywidgets as w

    _, box = ui

    def walk(widget):
        yield widget
        for child in getattr(widget, "children", ()):
            yield from walk(child)

    kinds = [type(x) for x in walk(box)]
    assert w.Image in kinds and w.Output not in kinds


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

    st = loop_step_response(Loop(), 1.0, 101)
    np.testing.assert_allclose(st.y[:, 0], 1.0 - np.exp(-5.0 * st.t), rtol=1e-12, atol=1e-14)
