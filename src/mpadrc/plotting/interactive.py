"""Interactive tuning: sliders for p, omega0, beta0 and Ts redrawing the root locus, the Gershgorin discs of
B beta0 on the stability region K(p, omega0), the singular values and a linear step response of the exact loop
(notebook 07).

:class:`TuningDashboard` holds one :class:`~matplotlib.figure.Figure` (not pyplot's) with four panels;
:meth:`TuningDashboard.update` recomputes only what a changed value affects and updates the existing artists'
data (the axes are not cleared, except the root locus when p or omega0 change); :meth:`TuningDashboard.widgets`
wires ipywidgets sliders (log scales) to it and shows each redraw as one PNG.  Everything shown is computed by
:mod:`mpadrc.linear`.

The region panel (log-polar, as :func:`mpadrc.plotting.region_plot`): for A1 = A0 = 0 the loop is stable iff
every eigenvalue of ``B beta0`` lies in K(p, omega0) (:mod:`mpadrc.linear.region`); the corrected Theorem 1's
disc condition asks every Gershgorin disc of ``B beta0`` (rows, or columns) inside K.  K scales with omega0 at
fixed p/omega0: substituting ``s = omega0 sigma`` in the per-eigenvalue polynomial
``s^3 (s + omega0)^3 + lambda omega0^3 (s + p)^2`` gives
``omega0^6 [sigma^3 (sigma + 1)^3 + (lambda/omega0) (sigma + p/omega0)^2]``, so

    K(p, omega0) = omega0 K(p/omega0, 1),

and the boundary ``L(j w)`` at ``w = omega0 x`` is ``omega0`` times that of K(p/omega0, 1) at x
(:class:`RegionCache`).  The boundary, the real window and K's intervals along the rays of the shaded map are
therefore computed once per ratio p/omega0 and scaled;
the verdicts (eigenvalues and discs in K) are decided on K(p, omega0) itself at every redraw.

The widgets show the figure as an ``ipywidgets.Image`` whose PNG is replaced at each redraw, not by displaying
the figure inside an ``ipywidgets.Output``: when a notebook is executed by nbclient (the notebook tests, any
batch run), every display captured by an Output widget makes nbclient's Output-widget stand-in send the
widget's whole state, the PNG included, back to the kernel on the shell channel while it is waiting on that
same channel for the cell's reply; an Image widget's update only travels from the kernel to the client.
"""

from __future__ import annotations

import io
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from matplotlib.figure import Figure

from mpadrc.errors import InputError
from mpadrc.plotting.base import symlog
from mpadrc.plotting.region import log_polar
from mpadrc.plotting.style import OKABE_ITO, context, finish, line_style
from mpadrc.plotting.tuning import gain_locus_plot

__all__ = [
    "TuningDashboard",
    "DashboardState",
    "RegionCache",
    "RegionPanel",
    "region_panel",
    "StepResponse",
    "loop_step_response",
    "STABLE_COLOUR",
    "UNSTABLE_COLOUR",
]

#: Verdict colours (Okabe-Ito bluish green / vermillion).
STABLE_COLOUR, UNSTABLE_COLOUR = OKABE_ITO[2], OKABE_ITO[1]


@dataclass(frozen=True, eq=False)
class StepResponse:
    """Outputs ``y`` (N, n) of the exact continuous loop for a unit step in reference ``axis`` at t = 0."""

    t: np.ndarray
    y: np.ndarray
    axis: int


def loop_step_response(loop, t_end: float, n_points: int = 400, axis: int = 0) -> StepResponse:
    """Exact step response of a :class:`~mpadrc.linear.loop.ClosedLoop` (inputs ``r, r_dot, r_ddot,
    g``) to a unit step in ``r[axis]``, from rest.

    Exact at the grid points: one step of the zero-order hold of a constant input, ``expm([[A, B], [0, 0]] dt)``
    (Van Loan), repeated.

    Parameters
    ----------
    loop : ClosedLoop
    t_end : float
        Final time (s), positive.
    n_points : int
        Grid points, at least 2.
    axis : int
        Which reference steps.
    """
    if not (np.isfinite(t_end) and t_end > 0):
        raise InputError(f"t_end must be a positive number of seconds, got {t_end!r}")
    if n_points < 2:
        raise InputError(f"n_points must be at least 2, got {n_points!r}")
    n = loop.n
    if not 0 <= axis < n:
        raise InputError(f"axis must be in 0..{n - 1}, got {axis!r}")
    A, B, C, D = (np.asarray(m, dtype=float) for m in (loop.A, loop.B, loop.C, loop.D))
    b = B[:, axis]
    ns = A.shape[0]
    t = np.linspace(0.0, float(t_end), int(n_points))
    aug = np.zeros((ns + 1, ns + 1))
    aug[:ns, :ns] = A
    aug[:ns, ns] = b
    E = scipy.linalg.expm(aug * (t[1] - t[0]))
    Ad, bd = E[:ns, :ns], E[:ns, ns]
    x = np.zeros(ns)
    y = np.empty((t.size, n))
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(t.size):
            y[k] = C[:n] @ x + D[:n, axis]
            x = Ad @ x + bd
    return StepResponse(t=t, y=y, axis=axis)


class RegionCache:
    """K(p, omega0) pieces computed once per ratio ``p/omega0`` on the normalized region K(p/omega0, 1) and
    scaled by omega0 (module docstring): the boundary curve, the positive real window, and K's intervals along
    ``n_theta`` rays ``lambda = t e^(j theta)`` (:meth:`StabilityRegion.ray_intervals`: exact crossings of the
    boundary, roots of a polynomial), from which the shaded membership map is read at any radial resolution.

    Parameters
    ----------
    n_boundary : int
        Points of the boundary's w >= 0 half (as :meth:`StabilityRegion.boundary`).
    n_theta : int
        Rays of the membership map (angles from -pi to pi).
    per_decade : int
        Radial points per decade of the membership map.
    """

    def __init__(self, n_boundary: int = 2001, n_theta: int = 91, per_decade: int = 16) -> None:
        self.n_boundary, self.n_theta, self.per_decade = int(n_boundary), int(n_theta), int(per_decade)
        self.theta = np.linspace(-np.pi, np.pi, self.n_theta)
        self._regions: dict[float, Any] = {}
        self._boundary: dict[float, np.ndarray] = {}
        self._window: dict[float, tuple[tuple[float, float], ...]] = {}
        self._rays: dict[float, list[tuple[tuple[float, float], ...]]] = {}
        self.computed = {"boundary": 0, "window": 0, "rays": 0}  # how many ratios each piece was computed for

    def normalized(self, ratio: float):
        """The normalized region K(ratio, 1) (:func:`mpadrc.linear.stability_region`)."""
        from mpadrc.linear import stability_region

        if ratio not in self._regions:
            self._regions[ratio] = stability_region(ratio, 1.0)
        return self._regions[ratio]

    def boundary(self, p: float, omega0: float) -> np.ndarray:
        """The boundary of K(p, omega0), w >= 0 half (``StabilityRegion.boundary(n_boundary)``), as omega0 times
        that of K(p/omega0, 1)."""
        r = p / omega0
        if r not in self._boundary:
            self._boundary[r] = self.normalized(r).boundary(self.n_boundary)
            self.computed["boundary"] += 1
        return omega0 * self._boundary[r]

    def real_window(self, p: float, omega0: float) -> tuple[tuple[float, float], ...]:
        """The positive real section of K(p, omega0) (``StabilityRegion.real_window``), scaled from the ratio's."""
        r = p / omega0
        if r not in self._window:
            self._window[r] = self.normalized(r).real_window()
            self.computed["window"] += 1
        return tuple((omega0 * a, omega0 * b) for a, b in self._window[r])

    def rays(self, p: float, omega0: float) -> list[tuple[tuple[float, float], ...]]:
        """K(p, omega0)'s intervals of ``|lambda|`` along each ray of :attr:`theta` (rad/s)."""
        r = p / omega0
        if r not in self._rays:
            K = self.normalized(r)
            self._rays[r] = [K.ray_intervals(complex(np.cos(t), np.sin(t))) for t in self.theta]
            self.computed["rays"] += 1
        return [tuple((omega0 * a, omega0 * b) for a, b in iv) for iv in self._rays[r]]

    def membership_map(
        self, p: float, omega0: float, r_min: float, r_max: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(grid_r, grid_theta, inside)``: whether ``lambda = r e^(j theta)`` lies in K(p, omega0), on
        ``per_decade`` radii per decade from r_min to r_max and the rays of :attr:`theta`."""
        n_r = max(2, int(round(self.per_decade * math.log10(r_max / r_min))) + 1)
        gr = np.geomspace(r_min, r_max, n_r)
        inside = np.zeros((n_r, self.n_theta), dtype=bool)
        for j, iv in enumerate(self.rays(p, omega0)):
            for a, b in iv:
                inside[:, j] |= (gr > a) & (gr < b)
        return gr, self.theta, inside


@dataclass(frozen=True, eq=False)
class RegionPanel:
    """What the region panel draws: K(p, omega0) (boundary, both halves; real window; membership map) and the
    eigenvalues and Gershgorin discs of ``K = B beta0``, with the verdicts decided on K(p, omega0).

    ``eigenvalues_in_region`` is the exact stability test of the loop with A1 = A0 = 0; ``discs_in_region``
    (rows or columns) is the corrected Theorem 1's disc condition (:func:`mpadrc.linear.corrected_theorem1`
    adds the small-gain bound for A1, A0).
    """

    p: float
    omega0: float
    K: np.ndarray
    boundary: np.ndarray
    real_window: tuple[tuple[float, float], ...]
    eigenvalues: np.ndarray
    eigenvalue_margins: np.ndarray
    row_centers: np.ndarray
    row_radii: np.ndarray
    col_centers: np.ndarray
    col_radii: np.ndarray
    eigenvalues_in_region: bool
    rows_in_region: bool
    cols_in_region: bool
    r_min: float
    r_max: float

    @property
    def discs_in_region(self) -> bool:
        return self.rows_in_region or self.cols_in_region


def region_panel(K, p: float, omega0: float, cache: RegionCache) -> RegionPanel:
    """The :class:`RegionPanel` of the loop matrix ``K`` (= B beta0) at p, omega0."""
    from mpadrc.linear import stability_region
    from mpadrc.linear.discs import gershgorin
    from mpadrc.linear.region import log_range

    region = stability_region(p, omega0)
    g = gershgorin(K)
    mem = region.membership(g.eigenvalues)
    rows = all(region.disc_inside(c, r) for c, r in zip(g.row_centers, g.row_radii, strict=True))
    cols = all(region.disc_inside(c, r) for c, r in zip(g.col_centers, g.col_radii, strict=True))
    win = cache.real_window(p, omega0)
    half = cache.boundary(p, omega0)
    mags = [abs(z) for z in g.eigenvalues] + [a for w in win for a in w]
    mags += [abs(c) + r for c, r in zip(g.row_centers, g.row_radii, strict=True)]
    mags += [abs(c) + r for c, r in zip(g.col_centers, g.col_radii, strict=True)]
    r_min, r_max = log_range(mags)
    return RegionPanel(
        p=p,
        omega0=omega0,
        K=g.matrix,
        boundary=np.concatenate([half, np.conj(half[::-1])]),
        real_window=win,
        eigenvalues=g.eigenvalues,
        eigenvalue_margins=mem.margin,
        row_centers=g.row_centers,
        row_radii=g.row_radii,
        col_centers=g.col_centers,
        col_radii=g.col_radii,
        eigenvalues_in_region=bool(np.all(mem.inside)),
        rows_in_region=bool(rows),
        cols_in_region=bool(cols),
        r_min=float(r_min),
        r_max=float(r_max),
    )


@dataclass(frozen=True, eq=False)
class DashboardState:
    """What the dashboard shows at its current values: the exact continuous loop (:class:`ClosedLoop`, with
    the plant's A1, A0), the sampled loop at Ts (:class:`SampledLoop`, None if Ts cannot be resolved), the
    region panel, and the step response."""

    values: dict
    exact: Any
    sampled: Any
    region: RegionPanel
    step: StepResponse


class TuningDashboard:
    """Four live panels for one plant: root locus in b (current poles marked), the Gershgorin discs and the
    eigenvalues of ``B beta0`` on the stability region K(p, omega0), singular values of the
    error-from-reference and noise-to-torque maps, and a step response.

    Parameters
    ----------
    B, A1, A0 : array_like
        The plant of Eq. (21) (A1, A0 default zero).
    p, omega0 : float
        Filter pole and ESO bandwidth (rad/s).
    beta0 : float
        Scalar gain b: beta0 = b diag(direction).
    Ts : float
        Sample time (s) of the sampled-loop check.
    direction : array_like, optional
        beta0's direction (default ones).
    b_range : (float, float)
        Range of b in the root locus and on its slider.
    n_locus, n_omega : int
        Grid sizes of the root locus (refined once where branches jump; crossings located to 3e-4 relative)
        and of the frequency responses.
    """

    def __init__(
        self,
        B,
        A1=None,
        A0=None,
        *,
        p: float,
        omega0: float,
        beta0: float,
        Ts: float,
        direction=None,
        b_range: tuple[float, float] = (1e-3, 1e4),
        n_locus: int = 16,
        n_omega: int = 120,
    ) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        from mpadrc.linear import as_linearization

        self.plant = as_linearization(B, A1=A1, A0=A0)
        n = self.plant.n
        self.direction = np.ones(n) if direction is None else np.asarray(direction, dtype=float)
        if self.direction.shape != (n,) or not np.all(np.isfinite(self.direction)) or np.any(self.direction <= 0):
            raise InputError(f"direction must be {n} positive numbers, got {direction!r}")
        lo, hi = (float(v) for v in b_range)
        if not (0 < lo < hi and np.isfinite(hi)):
            raise InputError(f"b_range must be two increasing positive numbers, got {b_range!r}")
        if int(n_locus) < 2 or int(n_omega) < 2:
            raise InputError(f"n_locus and n_omega must be at least 2, got {n_locus!r}, {n_omega!r}")
        self.b_range = (lo, hi)
        self.n_locus, self.n_omega = int(n_locus), int(n_omega)
        self.values = {"p": 0.0, "omega0": 0.0, "beta0": 0.0, "Ts": 0.0}
        start = {"p": p, "omega0": omega0, "beta0": beta0, "Ts": Ts}
        self._check(start)
        self._locus: dict[tuple[float, float], Any] = {}
        self.region_cache = RegionCache()
        self._region_key: tuple | None = None
        self.artists: dict[str, Any] = {}
        self.last_update_s = self.last_render_s = float("nan")
        self.recomputed: tuple[str, ...] = ()
        self.state: DashboardState  # set by the first update() below
        with context():
            self.figure = Figure(figsize=(10, 7.6), layout="constrained")
            self.axes = tuple(self.figure.subplots(2, 2).ravel())
            self._canvas = FigureCanvasAgg(self.figure)
            self._build()
            self.update(**start)
            # lay the figure out once (constrained layout), then keep the axes where they are: the data change
            # between redraws, the panels do not (a layout pass is about half of a redraw's drawing time)
            self._canvas.draw()
            self.figure.set_layout_engine("none")
            self._fix_label_positions()

    def _fix_label_positions(self) -> None:
        """Pin every axis label where the layout put it (axes coordinates): matplotlib otherwise measures every
        tick label at each draw to place the axis labels."""
        self._label_coords = {}
        for k, ax in enumerate(self.axes):
            for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
                if not axis.label.get_text():
                    continue
                lab = axis.label  # its anchor, from the label's own (blended) transform to axes coordinates
                xy = ax.transAxes.inverted().transform(lab.get_transform().transform(lab.get_position()))
                self._label_coords[(k, name)] = tuple(float(c) for c in xy)
        self._apply_label_positions()

    def _apply_label_positions(self) -> None:
        for (k, name), xy in getattr(self, "_label_coords", {}).items():
            (self.axes[k].xaxis if name == "x" else self.axes[k].yaxis).set_label_coords(*xy)

    # -- compute -------------------------------------------------------------------------------------------
    def locus(self):
        """The root locus in b at the current p and omega0 (cached)."""
        from mpadrc.linear import gain_locus

        key = (self.values["p"], self.values["omega0"])
        if key not in self._locus:
            if len(self._locus) >= 8:
                self._locus.pop(next(iter(self._locus)))
            self._locus[key] = gain_locus(
                self.plant,
                key[0],
                key[1],
                parameter="beta0",
                values=np.geomspace(*self.b_range, self.n_locus),
                direction=self.direction,
                max_refine=1,
                rtol=3e-4,
            )
        return self._locus[key]

    def verdict(self):
        """Theorem 1, the exact loop and the sampled loop at the current values (:func:`mpadrc.linear.verdict`;
        not used by the redraw)."""
        from mpadrc.linear import verdict

        v = self.values
        return verdict(self.plant, v["p"], v["omega0"], v["beta0"] * np.diag(self.direction), Ts=v["Ts"])

    def beta0_matrix(self) -> np.ndarray:
        """beta0 = b diag(direction) at the current b."""
        return self.values["beta0"] * np.diag(self.direction)

    # -- draw ----------------------------------------------------------------------------------------------
    def _check(self, values: dict) -> None:
        for k, x in values.items():
            if k not in self.values:
                raise InputError(f"unknown value {k!r}; valid: {', '.join(self.values)}")
            if not (isinstance(x, (int, float, np.floating, np.integer)) and np.isfinite(x) and x > 0):
                raise InputError(f"{k} must be a positive number, got {x!r}")

    def _build(self) -> None:
        """The artists that persist across redraws (their data are set by :meth:`update`)."""
        n = self.plant.n
        ax_rl, ax_g, ax_s, ax_t = self.axes
        a = self.artists
        # region panel
        a["boundary"] = ax_g.plot([], [], color="0.25", lw=0.9, label="boundary of K")[0]
        a["rows"] = [ax_g.plot([], [], "-", lw=1.2, label="row discs" if i == 0 else None)[0] for i in range(n)]
        a["columns"] = [ax_g.plot([], [], "--", lw=1.0, label="column discs" if i == 0 else None)[0] for i in range(n)]
        a["centres"] = ax_g.plot(
            [], [], "o", ms=4, mfc="none", ls="none", color="0.3", label="disc centres diag(B β0)"
        )[0]
        a["eigenvalues"] = ax_g.plot([], [], "x", ms=8, mew=2, ls="none", label="eig(B β0)")[0]
        a["region_fill"] = None
        a["decades"] = []
        ax_g.set_aspect("equal")
        ax_g.set_xticks([])
        ax_g.set_yticks([])
        ax_g.set_xlabel("log-polar: radius log10(|λ|/r_min), circles = decades (rad/s)", fontsize=7.5)
        from matplotlib.lines import Line2D

        grey = "0.35"
        handles = [
            Line2D([], [], color="0.25", lw=0.9, label="boundary of K"),
            Line2D([], [], color=grey, ls="-", label="row discs"),
            Line2D([], [], color=grey, ls="--", label="column discs"),
            Line2D([], [], color="0.3", marker="o", ms=4, mfc="none", ls="none", label="centres diag(B β0)"),
            Line2D([], [], color=grey, marker="x", ms=7, mew=2, ls="none", label="eig(B β0)"),
        ]
        ax_g.legend(
            handles=handles, loc="lower left", fontsize=6.5, title="green: in K, vermillion: not", title_fontsize=6.5
        )
        # singular values
        a["sigma"] = [
            ax_s.loglog([1.0, 10.0], [1.0, 1.0], label=f"σmax {ch.replace('_', ' ')}", **line_style(k))[0]
            for k, ch in enumerate(("error_from_reference", "torque_from_noise"))
        ]
        a["omega0_line"] = ax_s.axvline(1.0, color="0.5", lw=0.8)
        ax_s.set_xlabel("ω (rad/s)")
        ax_s.set_ylabel("σmax")
        ax_s.grid(True)
        ax_s.legend(loc="best", fontsize=7.5)
        ax_s.set_title("largest singular values of the exact loop's maps", fontsize=9, y=1.0)
        # step response
        a["step"] = [ax_t.plot([], [], label=f"y{i}", **line_style(i))[0] for i in range(n)]
        ax_t.set_xlabel("t (s)")
        ax_t.set_ylabel("y (rad)")
        ax_t.legend(loc="upper right", fontsize=7.5)
        self._step_scale = "linear"

    def update(self, **values: float) -> Figure:
        """Set any of ``p``, ``omega0``, ``beta0``, ``Ts`` and redraw what they affect; returns the figure.

        Parameters
        ----------
        **values : float
            New values (positive); unknown names raise InputError.
        """
        from mpadrc.controllers import mp_adrc
        from mpadrc.linear import closed_loop, loop_frequency_response, sampled_loop

        self._check(values)
        changed = {k for k, x in values.items() if float(x) != self.values[k]}
        for k in changed:
            self.values[k] = float(values[k])
        if not changed:
            self.recomputed = ()
            return self.figure
        t0 = time.perf_counter()
        v = self.values
        loop_changed = bool(changed & {"p", "omega0", "beta0"})
        done = []
        with context():
            if loop_changed:
                ctrl = mp_adrc(v["p"], v["omega0"], self.beta0_matrix(), n=self.plant.n)
                self._ctrl = ctrl
                exact = closed_loop(self.plant, ctrl)
                step = self._step(exact)
                region = region_panel(self.plant.B @ self.beta0_matrix(), v["p"], v["omega0"], self.region_cache)
                self._draw_region(region)
                fr = loop_frequency_response(self.plant, ctrl, omega=np.geomspace(1e-1, 10 * v["omega0"], self.n_omega))
                self._draw_sigma(fr)
                done += ["loop", "region", "sigma", "step"]
            else:
                exact, step, region = self.state.exact, self.state.step, self.state.region
            try:
                samp = sampled_loop(self.plant, self._ctrl, Ts=v["Ts"])
            except InputError as e:  # a Ts too long for the controller's fastest mode to be resolved
                samp, self._sampled_note = None, str(e).split(";")[0]
            done.append("sampled")
            if changed & {"p", "omega0"}:
                self._draw_locus()
                done.append("locus")
            self._draw_poles(exact)
            self.state = DashboardState(values=dict(v), exact=exact, sampled=samp, region=region, step=step)
            self._draw_step()
            finish(self.figure)
        self.recomputed = tuple(done)
        self.last_update_s = time.perf_counter() - t0
        return self.figure

    def _step(self, exact) -> StepResponse:
        v = self.values
        poles = exact.poles
        if exact.stable:  # six time constants of the slowest pole, at least 20 / omega0, at most 5 s
            t_end = min(max(6.0 / max(float(np.min(np.abs(poles.real))), 1e-3), 20.0 / v["omega0"]), 5.0)
        else:  # until the fastest growth has multiplied by about e^8
            t_end = min(8.0 / exact.max_real_part, 5.0)
        return loop_step_response(exact, t_end)

    def _draw_locus(self) -> None:
        """The root locus's artists (as :func:`mpadrc.plotting.gain_locus_plot` draws them), created on the first
        call and given new data afterwards; only the crossing labels are replaced."""
        from mpadrc.plotting.base import label_crossings

        v = self.values
        ax = self.axes[0]
        a = self.artists
        rl = self.locus()
        br = np.asarray(rl.branches)
        if "branches" not in a:  # the first locus: the full plot, whose artists are reused from now on
            plot = gain_locus_plot(rl, ax)
            a["branches"], a["start"], a["end"] = plot["branches"], plot["start"], plot["end"]
            a["labels"] = plot["labels"]
            for c in plot["crossings"]:
                c.remove()
            a["cross_rhp"] = ax.plot([], [], "D", color=OKABE_ITO[1], ms=6, ls="none", clip_on=False, zorder=5)[0]
            a["cross_lhp"] = ax.plot([], [], "D", color=OKABE_ITO[2], ms=6, ls="none", clip_on=False, zorder=5)[0]
            a["poles"] = ax.plot(
                [],
                [],
                "*",
                color=OKABE_ITO[4],
                ms=11,
                mec="k",
                mew=0.6,
                ls="none",
                zorder=6,
                clip_on=False,
                label="poles at the current b",
            )[0]
            ax.legend(loc="lower left", fontsize=7.5)
        else:
            for j, ln in enumerate(a["branches"]):
                ln.set_data(br[:, j].real, br[:, j].imag)
            a["start"].set_data(br[0].real, br[0].imag)
            a["end"].set_data(br[-1].real, br[-1].imag)
            for t in a["labels"]:
                t.remove()
            ax.relim()
            ax.autoscale_view()
            a["labels"] = label_crossings(ax, rl.crossings, rl.parameter)
        for key, sign in (("cross_rhp", 1), ("cross_lhp", -1)):
            om = [c.omega for c in rl.crossings if (c.direction > 0) == (sign > 0)]
            a[key].set_data(np.zeros(2 * len(om)), np.concatenate([om, -np.asarray(om)]) if om else [])
        self._locus_title = f"root locus in b (p = {v['p']:.4g}, ω0 = {v['omega0']:.4g} rad/s)"

    def _draw_poles(self, exact) -> None:
        poles = exact.poles
        self.artists["poles"].set_data(poles.real, poles.imag)
        self.axes[0].set_title(f"{self._locus_title}\n★ poles at b = {self.values['beta0']:.4g}", fontsize=9, y=1.0)

    def _draw_region(self, pic: RegionPanel) -> None:
        import matplotlib.patches as mpatches

        ax = self.axes[1]
        a = self.artists
        r0 = pic.r_min
        key = (pic.p, pic.omega0, pic.r_min, pic.r_max)
        if key != self._region_key:  # K's picture: shading, boundary, decade circles (p, omega0 or decades moved)
            if a["region_fill"] is not None:
                a["region_fill"].remove()
            gr, gt, inside = self.region_cache.membership_map(pic.p, pic.omega0, pic.r_min, pic.r_max)
            R, TH = np.meshgrid(gr, gt, indexing="ij")
            X, Y = log_polar(R * np.exp(1j * TH), r0)
            a["region_fill"] = ax.contourf(X, Y, inside.astype(float), levels=[0.5, 1.5], colors=["#d4ecd4"], zorder=0)
            a["region_map"] = (gr, gt, inside)
            a["boundary"].set_data(*log_polar(pic.boundary, r0))
            for art in a["decades"]:
                art.remove()
            top = math.log10(pic.r_max / r0)
            a["decades"] = []
            for dec in range(1, int(round(top)) + 1):
                a["decades"].append(ax.add_patch(mpatches.Circle((0, 0), dec, fill=False, lw=0.3, color="0.7")))
                a["decades"].append(ax.text(dec * 0.707, dec * 0.707, f"{r0 * 10**dec:.3g}", fontsize=6, color="0.45"))
            ax.set_xlim(-top, top)
            ax.set_ylim(-top, top)
            self._region_key = key
        t = np.linspace(0.0, 2.0 * np.pi, 181)
        for lines, centres, radii, ok in (
            (a["rows"], pic.row_centers, pic.row_radii, pic.rows_in_region),
            (a["columns"], pic.col_centers, pic.col_radii, pic.cols_in_region),
        ):
            for ln, c, r in zip(lines, centres, radii, strict=True):
                ln.set_data(*log_polar(c + r * np.exp(1j * t), r0))
                ln.set_color(STABLE_COLOUR if ok else UNSTABLE_COLOUR)
        a["centres"].set_data(*log_polar(pic.row_centers, r0))
        a["eigenvalues"].set_data(*log_polar(pic.eigenvalues, r0))
        a["eigenvalues"].set_color(STABLE_COLOUR if pic.eigenvalues_in_region else UNSTABLE_COLOUR)
        win = ", ".join(f"({lo:.3g}, {hi:.3g})" for lo, hi in pic.real_window) or "none"
        ev = "yes: stable" if pic.eigenvalues_in_region else "NO: unstable"
        discs = "yes" if pic.discs_in_region else "no"
        ax.set_title(
            f"Gershgorin discs of B β0 on K(p, ω0), real window {win} rad/s\n"
            f"eig in K: {ev} (A1 = A0 = 0); discs in K: {discs} "
            f"(rows {'yes' if pic.rows_in_region else 'no'}, columns "
            f"{'yes' if pic.cols_in_region else 'no'})",
            fontsize=8,
            y=1.0,
            color=STABLE_COLOUR if pic.eigenvalues_in_region else UNSTABLE_COLOUR,
        )

    def _draw_sigma(self, fr) -> None:
        ax = self.axes[2]
        for ln, ch in zip(self.artists["sigma"], ("error_from_reference", "torque_from_noise"), strict=True):
            m = fr[ch]
            ln.set_data(m.omega, np.asarray(m.sigma)[:, 0])
        self.artists["omega0_line"].set_xdata([self.values["omega0"]] * 2)
        ax.relim()
        ax.autoscale_view()

    def _draw_step(self) -> None:
        ax = self.axes[3]
        st, exact, samp, v = self.state.step, self.state.exact, self.state.sampled, self.values
        for i, ln in enumerate(self.artists["step"]):
            ln.set_data(st.t, st.y[:, i])
        scale = "linear" if exact.stable else "symlog"
        if scale != self._step_scale:
            if scale == "symlog":
                symlog(ax, "y", 1.0)
            else:
                ax.set_yscale("linear")
            self._step_scale = scale
        ax.relim()
        ax.autoscale_view()
        stable = exact.stable
        if samp is None:
            s_text = f"sampled at Ts = {v['Ts']:.3g} s: not resolvable ({getattr(self, '_sampled_note', '')})"
        else:
            s_text = f"sampled at Ts = {v['Ts']:.3g} s: {'stable' if samp.stable else 'UNSTABLE'}"
        ax.set_title(
            f"step in r0: exact loop {'stable' if stable else 'UNSTABLE'} (max Re "
            f"{exact.max_real_part:.4g} rad/s)\n{s_text}",
            fontsize=9,
            y=1.0,
            color=STABLE_COLOUR if stable and samp is not None and samp.stable else UNSTABLE_COLOUR,
        )

    def render(self) -> bytes:
        """The figure as PNG bytes, drawn once (no layout pass, no tight bounding box)."""
        t0 = time.perf_counter()
        buf = io.BytesIO()
        self._canvas.print_png(buf, pil_kwargs={"compress_level": 1})
        self.last_render_s = time.perf_counter() - t0
        return buf.getvalue()

    def widgets(self):
        """ipywidgets sliders (log scales) for p, omega0, beta0 and Ts above the figure (an image widget that
        each slider move redraws) and a line with the redraw's times.

        Returns
        -------
        ipywidgets.VBox
            ``children``: the sliders' box (p, omega0, beta0, Ts), the image, the status line; ``.sliders``
            maps names to sliders.
        """
        import ipywidgets as w

        v = self.values

        def slider(name: str, lo: float, hi: float, desc: str) -> Any:
            return w.FloatLogSlider(
                value=v[name],
                base=10,
                min=np.log10(lo),
                max=np.log10(hi),
                step=0.02,
                description=desc,
                continuous_update=False,
                readout_format=".4g",
                layout=w.Layout(width="460px"),
            )

        sliders = {
            "p": slider("p", v["p"] / 100, v["p"] * 100, "p (rad/s)"),
            "omega0": slider("omega0", v["omega0"] / 100, v["omega0"] * 100, "ω0 (rad/s)"),
            "beta0": slider("beta0", *self.b_range, "β0 = b"),
            "Ts": slider("Ts", v["Ts"] / 100, v["Ts"] * 100, "Ts (s)"),
        }
        image = w.Image(value=self.render(), format="png")
        status = w.HTML()

        def show() -> None:
            image.value = self.render()
            status.value = (
                f"<small>redraw: compute {self.last_update_s:.2f} s, draw {self.last_render_s:.2f} s "
                f"({', '.join(self.recomputed) or 'nothing changed'})</small>"
            )

        def changed(change: Any) -> None:
            name = next(k for k, s in sliders.items() if s is change["owner"])
            self.update(**{name: change["new"]})
            show()

        for s in sliders.values():
            s.observe(changed, names="value")
        show()
        box = w.VBox([w.VBox(list(sliders.values())), image, status])
        box.sliders = sliders  # for programmatic use
        box.image = image
        return box
