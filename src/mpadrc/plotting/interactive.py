"""Interactive tuning: sliders for p, omega0, beta0 and Ts redrawing the root locus, the Gershgorin discs, the
singular values and a linear step response of the exact loop (notebook 07).

:class:`TuningDashboard` holds one :class:`~matplotlib.figure.Figure` (not pyplot's) with four panels and
redraws it in :meth:`TuningDashboard.update`; :meth:`TuningDashboard.widgets` wires ipywidgets sliders (log
scales for p, omega0, beta0 and Ts) to it.  Everything shown is computed by :mod:`mpadrc.linear` (the root
locus in beta0 is recomputed only when p or omega0 change).  The Gershgorin discs are drawn against the
imaginary axis, the boundary of Theorem 1's disc condition (c0 B beta0's discs in the open right half-plane);
a plot on the exact stability region is not part of this module.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from matplotlib.figure import Figure

from mpadrc.errors import InputError
from mpadrc.plotting.base import symlog
from mpadrc.plotting.linear import gershgorin_plot
from mpadrc.plotting.style import OKABE_ITO, context, finish, line_style
from mpadrc.plotting.tuning import root_locus_plot

__all__ = ["TuningDashboard", "StepResponse", "step_response"]


@dataclass(frozen=True, eq=False)
class StepResponse:
    """Outputs ``y`` (N, n) of the exact continuous loop for a unit step in reference ``axis`` at t = 0."""

    t: np.ndarray
    y: np.ndarray
    axis: int


def step_response(loop, t_end: float, n_points: int = 400, axis: int = 0) -> StepResponse:
    """Exact step response of a :class:`~mpadrc.linear.closed_loop.ClosedLoop` (inputs ``r, r_dot, r_ddot,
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


class TuningDashboard:
    """Four live panels for one plant: root locus in beta0 (current poles marked), Gershgorin discs of
    c0 B beta0, singular values of the error-from-reference and noise-to-torque maps, and a step response.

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
        Grid sizes of the root locus and of the frequency responses.
    """

    def __init__(self, B, A1=None, A0=None, *, p: float, omega0: float, beta0: float, Ts: float, direction=None,
                 b_range: tuple[float, float] = (1e-3, 1e4), n_locus: int = 30, n_omega: int = 160) -> None:
        from mpadrc.linear import as_linearization

        self.plant = as_linearization(B, A1=A1, A0=A0)
        n = self.plant.n
        self.direction = np.ones(n) if direction is None else np.asarray(direction, dtype=float)
        if self.direction.shape != (n,) or not np.all(np.isfinite(self.direction)) or np.any(self.direction <= 0):
            raise InputError(f"direction must be {n} positive numbers, got {direction!r}")
        lo, hi = (float(v) for v in b_range)
        if not (0 < lo < hi and np.isfinite(hi)):
            raise InputError(f"b_range must be two increasing positive numbers, got {b_range!r}")
        self.b_range = (lo, hi)
        self.n_locus, self.n_omega = int(n_locus), int(n_omega)
        self.values = {"p": float(p), "omega0": float(omega0), "beta0": float(beta0), "Ts": float(Ts)}
        self._locus: dict[tuple[float, float], Any] = {}
        with context():
            self.figure = Figure(figsize=(10, 7.6), layout="constrained")
            self.axes = tuple(self.figure.subplots(2, 2).ravel())
        self.artists: dict[str, Any] = {}
        self.last_update_s = float("nan")
        self.update()

    # -- compute -------------------------------------------------------------------------------------------
    def locus(self):
        """The root locus in b at the current p and omega0 (cached)."""
        from mpadrc.linear import root_locus

        key = (self.values["p"], self.values["omega0"])
        if key not in self._locus:
            self._locus[key] = root_locus(self.plant, key[0], key[1], parameter="beta0",
                                          values=np.geomspace(*self.b_range, self.n_locus),
                                          direction=self.direction, max_refine=1)
        return self._locus[key]

    def verdict(self):
        """Theorem 1, the exact loop and the sampled loop at the current values."""
        from mpadrc.linear import verdict

        v = self.values
        return verdict(self.plant, v["p"], v["omega0"], v["beta0"] * np.diag(self.direction), Ts=v["Ts"])

    # -- draw ----------------------------------------------------------------------------------------------
    def update(self, **values: float) -> Figure:
        """Set any of ``p``, ``omega0``, ``beta0``, ``Ts`` and redraw; returns the figure.

        Parameters
        ----------
        **values : float
            New values (positive); unknown names raise InputError.
        """
        from mpadrc.controllers import mp_adrc
        from mpadrc.linear import closed_loop, loop_frequency_response

        for k, x in values.items():
            if k not in self.values:
                raise InputError(f"unknown value {k!r}; valid: {', '.join(self.values)}")
            if not (np.isfinite(x) and x > 0):
                raise InputError(f"{k} must be a positive number, got {x!r}")
            self.values[k] = float(x)
        t0 = time.perf_counter()
        v = self.values
        with context():
            rl = self.locus()
            ver = self.verdict()
            ctrl = mp_adrc(v["p"], v["omega0"], v["beta0"] * np.diag(self.direction), n=self.plant.n)
            fr = loop_frequency_response(self.plant, ctrl, omega=np.geomspace(1e-1, 10 * v["omega0"], self.n_omega))
            loop = closed_loop(self.plant, ctrl)
            ax_rl, ax_g, ax_s, ax_t = self.axes
            for ax in self.axes:
                ax.clear()
            root_locus_plot(rl, ax_rl)
            poles = ver.exact.poles
            self.artists["poles"] = ax_rl.plot(poles.real, poles.imag, "*", color=OKABE_ITO[4], ms=11, mec="k",
                                               mew=0.6, ls="none", zorder=6, clip_on=False,
                                               label=f"poles at b = {v['beta0']:.4g}")[0]
            ax_rl.legend(loc="lower left", fontsize=7.5)
            ax_rl.set_title(f"root locus in b (p = {v['p']:.4g}, ω0 = {v['omega0']:.4g} rad/s)", fontsize=9.5)
            g = gershgorin_plot(ver.theorem, ax_g)
            self.artists["discs"] = g["rows"] + g["columns"]
            ax_g.set_title("discs of c0 B β0 and Re = 0\n(Theorem 1 wants them in Re > 0)", fontsize=9)
            self.artists["sigma"] = []
            for k, ch in enumerate(("error_from_reference", "torque_from_noise")):
                m = fr[ch]
                self.artists["sigma"].append(ax_s.loglog(m.omega, np.asarray(m.sigma)[:, 0], label=f"σmax {ch}",
                                                         **line_style(k))[0])
            ax_s.axvline(v["omega0"], color="0.5", lw=0.8)
            ax_s.set_xlabel("ω (rad/s)")
            ax_s.set_ylabel("σmax")
            ax_s.grid(True)
            ax_s.legend(loc="best", fontsize=7.5)
            stable = ver.exact.stable
            if stable:  # six time constants of the slowest pole, at least 20 / omega0, at most 5 s
                t_end = min(max(6.0 / max(float(np.min(np.abs(poles.real))), 1e-3), 20.0 / v["omega0"]), 5.0)
            else:  # until the fastest growth has multiplied by about e^8
                t_end = min(8.0 / ver.exact.max_real_part, 5.0)
            st = step_response(loop, t_end)
            self.artists["step"] = [ax_t.plot(st.t, st.y[:, i], label=f"y{i}", **line_style(i))[0]
                                    for i in range(self.plant.n)]
            if not stable:
                symlog(ax_t, "y", 1.0)
            samp = ver.sampled
            ax_t.set_title(f"step in r0: exact loop {'stable' if stable else 'UNSTABLE'} (max Re "
                           f"{ver.exact.max_real_part:.4g} rad/s)\nsampled at Ts = {v['Ts']:.3g} s: "
                           f"{'stable' if samp is not None and samp.stable else 'UNSTABLE'}", fontsize=9)
            ax_t.set_xlabel("t (s)")
            ax_t.set_ylabel("y (rad)")
            ax_t.legend(loc="best", fontsize=7.5)
            finish(self.figure)
        self.verdict_now = ver
        self.last_update_s = time.perf_counter() - t0
        return self.figure

    def widgets(self):
        """ipywidgets sliders (log scales) for p, omega0, beta0 and Ts above an output showing the figure.

        Returns
        -------
        ipywidgets.VBox
            ``children[0]`` the sliders (``.children``: p, omega0, beta0, Ts), ``children[1]`` the output.
        """
        import ipywidgets as w
        from IPython.display import display

        v = self.values

        def slider(name: str, lo: float, hi: float, desc: str) -> Any:
            return w.FloatLogSlider(value=v[name], base=10, min=np.log10(lo), max=np.log10(hi), step=0.02,
                                    description=desc, continuous_update=False, readout_format=".4g",
                                    layout=w.Layout(width="460px"))

        sliders = {"p": slider("p", v["p"] / 100, v["p"] * 100, "p (rad/s)"),
                   "omega0": slider("omega0", v["omega0"] / 100, v["omega0"] * 100, "ω0 (rad/s)"),
                   "beta0": slider("beta0", *self.b_range, "β0 = b"),
                   "Ts": slider("Ts", v["Ts"] / 100, v["Ts"] * 100, "Ts (s)")}
        out = w.Output()

        def show() -> None:
            with out:
                out.clear_output(wait=True)
                display(self.figure)

        def changed(change: Any) -> None:
            name = next(k for k, s in sliders.items() if s is change["owner"])
            self.update(**{name: change["new"]})
            show()

        for s in sliders.values():
            s.observe(changed, names="value")
        show()
        box = w.VBox([w.VBox(list(sliders.values())), out])
        box.sliders = sliders  # for programmatic use
        return box
