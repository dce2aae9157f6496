"""The one stability window, :func:`mpadrc.linear.stability_window`: conventions, closed forms, old results.

One convention: open intervals of the positive scale ``b``, ``beta0 = b diag(direction)``; the scalar
direction is ``sign(diag B) * 1``; empty when there is none.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mpadrc.controllers import mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear import as_linearization, closed_loop, sampled_loop, stability_window
from mpadrc.linear.tuning import siso_window
from mpadrc.linear.window import SCAN_RANGE, sampled_margin
from mpadrc_gouvea2023.wing import wing_linearization, wing_model


def _stable(B, p, omega0, beta0_diag, A1=None, A0=None) -> bool:
    n = np.asarray(B).shape[0]
    return closed_loop(B, mp_adrc(p, omega0, np.asarray(beta0_diag, dtype=float), n=n), A1=A1, A0=A0).stable


def _routh_hurwitz_window(p: float, omega0: float) -> tuple[float, float]:
    """Hand derivation (Liénard-Chipart) of the SISO loop s^3 (s+w0)^3 + k w0^3 (s+p)^2, independent of siso_window.

    With x = s/w0, kappa = k/w0, pi = p/w0 the polynomial is
    x^6 + 3x^5 + 3x^4 + x^3 + kappa x^2 + 2 pi kappa x + pi^2 kappa; all coefficients positive, so it is Hurwitz
    iff Delta_3 = 8 - 9 kappa + 6 pi kappa > 0 and Delta_5 = -pi kappa Q(kappa) > 0 with
    Q = 2 (3 - 2 pi)^2 kappa^2 + (27 pi^3 - 90 pi^2 + 87 pi - 16) kappa + 8 pi.
    """
    pi = p / omega0
    roots = np.sort(np.roots([2 * (3 - 2 * pi) ** 2, 27 * pi**3 - 90 * pi**2 + 87 * pi - 16, 8 * pi]).real)
    hi = min(roots[1], 8.0 / (9.0 - 6.0 * pi))
    return roots[0] * omega0, hi * omega0


# --- differential: the one function against the two old ones --------------------------------------------------
# Recorded from the code before the merge (commit b0c4ca2, `linear/window.py:stability_window` with n_grid = 481
# and `linear/tuning.py:beta0_window` with n_grid = 241) in this session by
#   PYTHONPATH=src python -c "import numpy as np; from mpadrc.linear import stability_window as sw, beta0_window as bw;
#     from mpadrc_gouvea2023.wing import wing_linearization as wl, wing_model as wm; L = wl(wm('sim1'), np.zeros(3));
#     print(sw(L.B, 80.0, 3e4, A1=L.A1, A0=L.A0).intervals, bw(L.B, 80.0, 3e4, A1=L.A1, A0=L.A0).intervals);
#     w = bw(L.B, 80.0, 3e4, A1=L.A1, A0=L.A0, direction='per-axis', Ts=1e-6); print(w.intervals, w.intervals_sampled);
#     print(bw([[1000.0]], 80.0, 3e4).intervals, sw([[-1000.0]], 80.0, 3e4, sign=-1).intervals);
#     w = bw([[1000.0]], 80.0, 3e4, Ts=1e-5, n_grid=121); print(w.intervals, w.intervals_sampled)"
OLD_WING_SCALAR = ((0.030065885409324603, 0.7542650852490098),)  # both old functions, n_grid 481 and 241
OLD_WING_PER_AXIS = ((42.25804610094289, 26334.08692146723),)
OLD_WING_PER_AXIS_SAMPLED = ((42.26462940231904, 25736.284450661202),)  # Ts = 1e-6
OLD_SISO = ((0.04064953793595127, 26.334109840686686),)  # B = 1000 (and B = -1000 as (-0.0406.., -26.33..))
OLD_SISO_TS = ((0.040649537935951274, 26.334109840686708),)  # n_grid 121
OLD_SISO_TS_SAMPLED = ((0.04071684852449821, 21.4882366130303),)  # Ts = 1e-5, n_grid 121


def _close(ivs, ref, rel=1e-9):
    """Edges equal to the bisection's resolution (rtol 1e-10)."""
    return len(ivs) == len(ref) and all(
        a == pytest.approx(x, rel=rel) and b == pytest.approx(y, rel=rel)
        for (a, b), (x, y) in zip(ivs, ref, strict=True)
    )


@pytest.fixture(scope="module")
def wing_lin():
    return wing_linearization(wing_model("sim1"), np.zeros(3))


def test_differential_against_the_old_functions_on_the_wing(wing_lin):
    L = wing_lin
    for n_grid in (481, 241):  # the two old defaults: the report / `mpadrc theorem`, and `mpadrc tune`
        w = stability_window(L.B, 80.0, 3e4, A1=L.A1, A0=L.A0, n_grid=n_grid)
        assert _close(w.intervals, OLD_WING_SCALAR) and w.kind == "scalar" and w.sign == 1.0
        wi = stability_window(L.B, 80.0, 3e4, A1=L.A1, A0=L.A0, direction=np.ones(3), n_grid=n_grid)  # the report's
        assert wi.kind == "scalar" and wi.intervals == w.intervals and np.array_equal(wi.grid, w.grid)
    w = stability_window(L, 80.0, 3e4, direction="per-axis", Ts=1e-6)  # a Linearization as the first argument
    assert _close(w.intervals, OLD_WING_PER_AXIS) and _close(w.intervals_sampled, OLD_WING_PER_AXIS_SAMPLED)
    assert np.allclose(w.direction, 1.0 / np.diag(L.B), rtol=0)
    assert not stability_window(L, 80.0, 3e4).contains(5000.0)  # Table 2's beta0 lies far outside


def test_differential_against_the_old_functions_siso():
    assert _close(stability_window([[1000.0]], 80.0, 3e4).intervals, OLD_SISO)
    assert _close(stability_window([[1000.0]], 80.0, 3e4, n_grid=481).intervals, OLD_SISO)
    w = stability_window([[1000.0]], 80.0, 3e4, Ts=1e-5, n_grid=121)
    assert _close(w.intervals, OLD_SISO_TS)
    f = sampled_margin(np.array([[1000.0]]), 80.0, 3e4, w.direction, 1e-5)
    rels = [_edge_rtol(f, e) for e in w.intervals_sampled[0]]
    assert max(rels) < 1e-7  # the check stays sharp: the edges are resolved to better than 1e-7
    for (a, b), (x, y) in zip(w.intervals_sampled, OLD_SISO_TS_SAMPLED, strict=True):
        assert a == pytest.approx(x, rel=max(1e-9, rels[0])) and b == pytest.approx(y, rel=max(1e-9, rels[1]))


def _edge_rtol(f, edge: float) -> float:
    """How well round-off determines a root of the margin ``f`` at ``edge``, relative to ``edge``.

    ``f`` (spectral radius - 1 of the sampled loop) is nearly flat at the window's lower edge (slope about
    4e-3 per unit of b there, values of 1e-14), so the eigenvalue solver's round-off (a few 1e-13) moves the root
    by more than the bisection's 1e-10: with another LAPACK or SciPy ``expm`` the pinned edge moves by 2e-9.  The
    round-off is measured, not assumed: the scatter of ``f`` about its secant over +-1e-8 of ``edge`` (the root moves
    by at most that scatter over the slope), times 4 for the two computations compared.
    """
    xs = edge * (1.0 + np.linspace(-1e-8, 1e-8, 21))
    v = np.array([float(f(np.array([x]))[0]) for x in xs])
    slope = (v[-1] - v[0]) / (xs[-1] - xs[0])
    scatter = float(np.max(np.abs(v - (v[0] + slope * (xs - xs[0])))))
    return 4.0 * (scatter + 4.0 * np.finfo(float).eps) / (abs(slope) * edge)


# --- closed forms ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("p", "omega0", "b"),
    [(80.0, 3e4, 1000.0), (80.0, 3e4, 1400.0), (20.0, 1e3, 3.0), (200.0, 5e3, 50.0), (80.0, 3e4, -1000.0)],
)
def test_siso_window_equals_the_closed_form(p, omega0, b):
    klo, khi = _routh_hurwitz_window(p, omega0)
    assert siso_window(p, omega0) == pytest.approx((klo, khi), rel=1e-12)
    w = stability_window([[b]], p, omega0, scan=(1e-4, 1e6), n_grid=121)
    ((lo, hi),) = w.intervals
    assert lo * abs(b) == pytest.approx(klo, rel=1e-7) and hi * abs(b) == pytest.approx(khi, rel=1e-7)
    # the RH conditions really are the boundary, with beta0 = b * direction (negative for b < 0)
    s = w.direction[0]
    for k, stable in ((klo * 0.99, False), (klo * 1.01, True), (khi * 0.99, True), (khi * 1.01, False)):
        assert _stable([[b]], p, omega0, [s * k / abs(b)]) is stable


def test_real_section_of_region_equals_the_window():
    from mpadrc.linear import stability_region

    ((lo, hi),) = stability_region(80.0, 3e4).real_window()
    ((a, b),) = stability_window([[1.0]], 80.0, 3e4, scan=(1.0, 1e6)).intervals
    assert a == pytest.approx(lo, rel=1e-6) and b == pytest.approx(hi, rel=1e-6)


# --- one convention ------------------------------------------------------------------------------------------
def test_plus_and_minus_B_have_the_same_window():
    wp = stability_window([[1000.0]], 80.0, 3e4, Ts=1e-5, n_grid=121)
    wm = stability_window([[-1000.0]], 80.0, 3e4, Ts=1e-5, n_grid=121)
    assert wp.intervals == wm.intervals and wp.intervals_sampled == wm.intervals_sampled  # the same numbers
    assert all(0 < lo < hi for lo, hi in wm.intervals)
    assert wp.sign == 1.0 and wm.sign == -1.0
    assert wm.beta0(1.0)[0] == -1.0
    ((lo, hi),) = wm.intervals
    mid = 0.5 * (lo + hi)
    assert _stable([[-1000.0]], 80.0, 3e4, wm.beta0(mid)) and not _stable([[-1000.0]], 80.0, 3e4, [mid])


def test_contains_is_open_at_both_ends():
    w = stability_window([[1000.0]], 80.0, 3e4, Ts=1e-5, n_grid=121)
    for sampled in (False, True):
        ((lo, hi),) = w.intervals_sampled if sampled else w.intervals
        assert not w.contains(lo, sampled=sampled) and not w.contains(hi, sampled=sampled)
        assert w.contains(math.sqrt(lo * hi), sampled=sampled)
        assert not w.contains(0.0, sampled=sampled) and not w.contains(-math.sqrt(lo * hi), sampled=sampled)
    with pytest.raises(InputError, match="Ts"):
        stability_window([[1000.0]], 80.0, 3e4).contains(1.0, sampled=True)


def test_empty_window_is_empty():
    # scan below the lower edge only
    w = stability_window([[1000.0]], 80.0, 3e4, scan=(1e-6, 1e-2), n_grid=21)
    assert w.intervals == () and not w.contains(1e-3) and w.alternative is None


def test_mixed_sign_diagonal_empty_scalar_window_and_per_axis_alternative():
    B = [[1000.0, 0.0], [0.0, -1000.0]]
    w = stability_window(B, 80.0, 3e4)
    assert w.kind == "scalar" and w.intervals == () and w.alternative == "per-axis"
    # honest: for this diagonal B no scalar beta0 of either sign is stable (eig(B beta0) has both signs)
    for b in np.geomspace(1e-3, 1e2, 6):
        assert not _stable(B, 80.0, 3e4, [b, b]) and not _stable(B, 80.0, 3e4, [-b, -b])
    wk = stability_window(B, 80.0, 3e4, direction=w.alternative)
    ((lo, hi),) = wk.intervals
    assert np.allclose(wk.direction, [1e-3, -1e-3]) and wk.alternative is None
    assert lo == pytest.approx(siso_window(80.0, 3e4)[0], rel=1e-7)  # k I on each axis: the SISO window in k
    assert _stable(B, 80.0, 3e4, wk.beta0(0.5 * (lo + hi)))


def test_mixed_sign_diagonal_with_a_stable_scalar_is_found():
    # diag of both signs, but eig(B) = 2084, 816 (real, positive): beta0 = b I is stable for some b (both
    # signs of the scalar are scanned, not assumed empty)
    B = np.array([[3000.0, 2000.0], [-1000.0, -100.0]])
    for M, sign in ((B, 1.0), (-B, -1.0)):
        w = stability_window(M, 80.0, 3e4)
        assert w.intervals and w.sign == sign and w.alternative == "per-axis"
        ((lo, hi),) = w.intervals
        ev = np.sort(np.linalg.eigvals(B).real)
        k_lo, k_hi = siso_window(80.0, 3e4)
        assert lo == pytest.approx(k_lo / ev[0], rel=1e-6) and hi == pytest.approx(k_hi / ev[1], rel=1e-6)
        assert _stable(M, 80.0, 3e4, w.beta0(0.5 * (lo + hi)))


def test_per_axis_direction_equals_scaled_matrix():
    lin = wing_linearization(wing_model("sim1"), np.array([0.1, 0.2, 0.05]))
    w = stability_window(lin, 80.0, 3e4, direction="per-axis", scan=(1.0, 1e6), n_grid=121)
    lo, hi = w.intervals[0]
    d = 1.0 / np.diag(lin.B)
    assert _stable(lin.B, 80.0, 3e4, 1.01 * lo * d, lin.A1, lin.A0)
    assert not _stable(lin.B, 80.0, 3e4, 1.01 * hi * d, lin.A1, lin.A0)
    wv = stability_window(lin, 80.0, 3e4, direction=d, scan=(1.0, 1e6), n_grid=121)
    assert wv.kind == "vector" and wv.intervals == w.intervals


def test_a_plant_is_linearized_at_q():
    import mpadrc

    arm = mpadrc.plant("two-link-arm")
    for q in (None, [0.3, -0.2]):
        lin = arm.linearize(np.zeros(2) if q is None else np.asarray(q))
        w = stability_window(arm, 80.0, 3e4, q=q)
        ref = stability_window(lin.B, 80.0, 3e4, A1=lin.A1, A0=lin.A0)
        assert w.intervals == ref.intervals and w.intervals
    with pytest.raises(InputError, match="q is given only with a Plant"):
        stability_window([[1.0]], 80.0, 3e4, q=[0.0])
    with pytest.raises(InputError, match="A1 and A0"):
        stability_window(lin, 80.0, 3e4, A1=np.eye(2))


# --- sampled windows ----------------------------------------------------------------------------------------
def test_sampled_window_affine_matrix_equals_direct_and_brackets_edges():
    P = as_linearization([[1000.0]])
    f = sampled_margin([[1000.0]], 80.0, 3e4, np.ones(1), 1e-5)
    rng = np.random.default_rng(5)
    for b in 10.0 ** rng.uniform(-2, 1.5, 4):
        direct = sampled_loop(P, mp_adrc(80.0, 3e4, b, n=1), Ts=1e-5).spectral_radius - 1.0
        assert float(f(np.array([b]))[0]) == pytest.approx(direct, abs=1e-11)
    for B in (1000.0, -1000.0):
        w = stability_window([[B]], 80.0, 3e4, Ts=1e-5, n_grid=121)
        ((slo, shi),) = w.intervals_sampled
        s = w.direction[0]
        for b, stable in ((slo * 0.999, False), (slo * 1.001, True), (shi * 0.999, True), (shi * 1.001, False)):
            assert sampled_loop(as_linearization([[B]]), mp_adrc(80.0, 3e4, s * b, n=1), Ts=1e-5).stable is stable
        assert shi < w.intervals[0][1]  # sampling at omega0 Ts = 0.3 shrinks the upper edge
        assert w.spectral_radius.shape == w.grid.shape and w.Ts == 1e-5


# --- property: the midpoint of each interval is stable, points just outside are not --------------------------
@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    n=st.integers(1, 2),
    sign=st.sampled_from([1.0, -1.0]),
    mag=st.floats(0.0, 4.0),
    spread=st.floats(0.0, 1.0),
    coupling=st.floats(-0.2, 0.2),
    p=st.floats(10.0, 300.0),
    ratio=st.floats(1.5, 3.0),
    per_axis=st.booleans(),
)
def test_property_midpoints_stable_and_outside_points_not(n, sign, mag, spread, coupling, p, ratio, per_axis):
    d = sign * 10.0 ** (mag + spread * np.arange(n))
    B = np.diag(d) + coupling * np.abs(d[0]) * (np.ones((n, n)) - np.eye(n))
    omega0 = p * 10.0**ratio
    w = stability_window(B, p, omega0, direction="per-axis" if per_axis else None, n_grid=61)
    lo_s, hi_s = SCAN_RANGE
    for lo, hi in w.intervals:
        assert 0 < lo < hi
        assert _stable(B, p, omega0, w.beta0(0.5 * (lo + hi)))
        for x in (lo / 1.001, hi * 1.001):
            if lo_s < x < hi_s and not w.contains(x):
                assert not _stable(B, p, omega0, w.beta0(x))


# --- errors ---------------------------------------------------------------------------------------------------
def test_validation_errors_name_the_argument():
    with pytest.raises(InputError, match="direction"):
        stability_window([[1.0]], 80.0, 3e4, direction=[1.0, 2.0])
    with pytest.raises(InputError, match="direction"):
        stability_window([[1.0]], 80.0, 3e4, direction="diagonal")
    with pytest.raises(InputError, match="Ts"):
        stability_window([[1.0]], 80.0, 3e4, Ts=-1.0)
    with pytest.raises(InputError, match="p"):
        stability_window([[1.0]], math.nan, 3e4)
    with pytest.raises(InputError, match="scan"):
        stability_window([[1.0]], 80.0, 3e4, scan=(10.0, 1.0))
    with pytest.raises(InputError, match="n_grid"):
        stability_window([[1.0]], 80.0, 3e4, n_grid=1)
    with pytest.raises(InputError, match="per-axis"):
        stability_window([[0.0, 1.0], [1.0, 0.0]], 80.0, 3e4, direction="per-axis")


def test_old_names_are_gone():
    import mpadrc.linear as lin
    import mpadrc.linear.tuning as tuning
    import mpadrc.plotting as plotting

    assert not {"beta0_window", "Beta0Window"} & set(lin.__all__)
    assert not hasattr(tuning, "beta0_window") and not hasattr(tuning, "Beta0Window")
    assert "beta0_window_plot" not in plotting.__all__ and "stability_window_plot" in plotting.__all__


# --- the sampled window with a computational delay -------------------------------------------------------------
def test_delayed_sampled_margin_is_the_delayed_loop_at_every_b():
    """The affine form in b holds with the delay line: f(b) against the delayed loop built at b directly."""
    B = np.array([[1400.0, 150.0], [-90.0, 1100.0]])
    d = np.array([1.0, 1.0])
    for delay in (1.0, 0.4, 2.25):
        f = sampled_margin(B, 80.0, 3e4, d, 1e-5, delay=delay)
        bs = np.array([0.05, 1.0, 7.0, 20.0])
        direct = [
            sampled_loop(as_linearization(B), mp_adrc(80.0, 3e4, b * d, n=2), Ts=1e-5, delay=delay).spectral_radius
            for b in bs
        ]
        np.testing.assert_allclose(f(bs) + 1.0, direct, rtol=0, atol=1e-10)


def test_a_delay_shrinks_the_sampled_window_and_is_recorded():
    w0 = stability_window([[1000.0]], 80.0, 3e4, Ts=1e-5, n_grid=121)
    w1 = stability_window([[1000.0]], 80.0, 3e4, Ts=1e-5, n_grid=121, delay=1.0)
    assert w1.delay == 1.0 and w0.delay == 0.0 and w1.intervals == w0.intervals  # the continuous window is kept
    (_, b0), (_, b1) = w0.intervals_sampled[0], w1.intervals_sampled[0]
    assert b1 < b0  # one sample late: the upper edge (the fast loop) comes down
    f = sampled_margin(np.array([[1000.0]]), 80.0, 3e4, w1.direction, 1e-5, delay=1.0)
    assert f(np.array([b1 * (1 - 1e-6)]))[0] < 0.0 < f(np.array([b1 * (1 + 1e-6)]))[0]  # the edge is an edge
    with pytest.raises(InputError, match="delay needs Ts"):
        stability_window([[1000.0]], 80.0, 3e4, delay=1.0)
    with pytest.raises(InputError, match="delay must be"):
        stability_window([[1000.0]], 80.0, 3e4, Ts=1e-5, delay=-1.0)
