"""Shared helpers of the section modules: tunings from scenario entries, hold-point models, trajectories, and the
plant-generic sweeps of Theorem 1 and the exact loop over a plant's working range.

Every helper takes the scenario's plant through the plant protocol (:mod:`mpadrc.plants.protocol`):
``plant.linearize(q, qd, tau)`` for the local Eq. (21) model and ``plant.working_range`` for the box of ``q``
that the analysis sweeps; nothing here knows which plant it is.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from mpadrc.linear.sweep import linearize_points
from mpadrc.plants.units import angle_unit, effort_word, plant_units, units_text

__all__ = [
    "Tuning",
    "tuning",
    "tunings",
    "n_tunings",
    "PROPOSAL",
    "run_entry",
    "hold_model",
    "trajectory",
    "point_text",
    "beta0_text",
    "hold_axis",
    "hold_index",
    "hold_unit",
    "hold_values",
    "angle_unit",
    "axis_units",
    "effort_units",
    "position_word",
    "range_grid",
    "plant_sweeps",
    "hold_points",
    "entry_type",
]

#: Entry name of the workbench's proposed tuning (mpadrc.linear.proposal), when the study asks for one.
PROPOSAL = "workbench-proposal"


@dataclass(frozen=True)
class Tuning:
    """The MP-ADRC gains of a scenario entry (Eq. 25-43): filter pole p, ESO bandwidth omega0, output gain beta0."""

    entry: str
    label: str
    p: float
    omega0: float
    beta0: tuple[float, ...] | tuple[tuple[float, ...], ...] | float

    @property
    def beta0_value(self):
        """``beta0`` as the analysis takes it: a float (times I), an (n,) diagonal or an (n, n) matrix."""
        return np.asarray(self.beta0, dtype=float) if isinstance(self.beta0, tuple) else float(self.beta0)


def _plain(v):
    arr = np.asarray(v, dtype=float)
    if arr.ndim == 0:
        return float(arr)
    if arr.ndim == 1:
        return tuple(float(x) for x in arr)
    if np.allclose(arr, np.diag(np.diag(arr))):
        return tuple(float(x) for x in np.diag(arr))
    return tuple(tuple(float(x) for x in row) for row in arr)  # a full matrix (as tune --propose decouples)


def tuning(scen, entry: str) -> Tuning:
    cfg = scen.controller_config(entry)
    return Tuning(entry, str(cfg.get("label", entry)), float(cfg["p"]), float(cfg["omega0"]), _plain(cfg["beta0"]))


def tunings(scen, cfg, ctx) -> list[Tuning]:
    """The MP-ADRC tunings a study analyses: its ``[theorem] tunings`` entries, then the proposal if any
    (``ctx``: the :class:`~mpadrc.report.results.StudyContext`)."""
    out = [tuning(scen, e) for e in cfg.get("theorem", "tunings")]
    if ctx.proposal is not None:
        out.append(ctx.proposal_tuning)
    return out


def n_tunings(cfg) -> int:
    """How many tunings :func:`tunings` gives (known before the proposal is computed)."""
    return len(cfg.get("theorem", "tunings")) + (1 if cfg.get("tuning", "propose") else 0)


def run_entry(scen, entry: str, ctx, duration: float):
    """Run a scenario entry, or the proposed tuning (as overrides of the scenario's first mp-adrc entry)."""
    if entry == PROPOSAL:
        t = ctx.proposal_tuning
        return scen.run("mp-adrc", duration=duration, p=t.p, omega0=t.omega0, beta0=list(t.beta0))
    return scen.run(entry, duration=duration)


def label(scen, entry: str, ctx) -> str:
    return ctx.proposal_tuning.label if entry == PROPOSAL else scen.label(entry)


def entry_type(scen, entry: str) -> str:
    """The controller type of a scenario's entry (the proposal's: ``"mp-adrc"``)."""
    return "mp-adrc" if entry == PROPOSAL else scen.controllers[entry]["type"]


def beta0_text(beta0) -> str:
    """``beta0`` in a caption: ``diag(...)``, a matrix, or ``b I``."""
    if isinstance(beta0, tuple) and beta0 and isinstance(beta0[0], tuple):
        return np.array2string(np.asarray(beta0, dtype=float), precision=4)
    if isinstance(beta0, tuple):
        return "diag(" + ", ".join(f"{v:.4g}" for v in beta0) + ")"
    if isinstance(beta0, np.ndarray):
        return np.array2string(beta0, precision=4)
    return f"{float(beta0):.4g} I"


def hold_model(scen, q=None):
    """The local Eq. (21) model (a :class:`~mpadrc.plants.protocol.Linearization`: ``A1, A0, B``) of the
    scenario's plant at the hold point ``(q, q' = 0)`` with the holding torque (default ``q = q0``)."""
    q = tuple(float(v) for v in (scen.q0 if q is None else q))
    return _hold(scen.plant(), q)


@lru_cache(maxsize=256)
def _hold(plant, q):
    return plant.linearize(np.array(q))


def hold_axis(scen) -> str:
    """The name of the axis :func:`hold_points` varies."""
    return scen.axis_names[hold_index(scen)]


def hold_index(scen) -> int:
    """The index of the axis :func:`hold_points` varies: the second, the first of a one-axis
    plant."""
    return 1 if scen.n > 1 else 0


def axis_units(scen) -> tuple[str, ...]:
    """The units of the scenario plant's axes (``rad`` for each when the plant names none)."""
    return plant_units(scen.plant(), scen.n)


def effort_units(scen) -> tuple[str, str]:
    """The unit of the tracking error and of the control effort: ``("rad", "N m")`` when every axis is an angle,
    ``("m", "N")`` when every axis is in m, else each axis's own (``"rad / m"``, ``"N m / N"``)."""
    return units_text(axis_units(scen))


def effort_name(scen) -> str:
    """What the scenario plant's effort is called: ``"torque"`` (every axis an angle), ``"force"`` (every axis in
    m) or ``"effort"`` (:func:`mpadrc.plants.units.effort_word`)."""
    return effort_word(axis_units(scen))


def position_word(scen) -> str:
    """``"angles"`` when every axis of the scenario's plant is an angle, else ``"positions"``."""
    return "angles" if all(angle_unit(u) for u in axis_units(scen)) else "positions"


def hold_unit(scen) -> str:
    """The unit the study's hold-point keys (``*_hold`` and ``[validation] hold``) use on :func:`hold_axis`:
    ``"deg"`` for an angle axis (unit ``rad``), else the axis's own unit (``"m"`` for a prismatic axis)."""
    u = axis_units(scen)[hold_index(scen)]
    return "deg" if angle_unit(u) else u


def hold_values(scen, values) -> np.ndarray:
    """The study's hold-point values (``*_hold`` keys and ``[validation] hold``: degrees on an angle axis, the
    axis's own unit otherwise) in the axis's unit (rad or m), for :func:`hold_points`."""
    v = np.asarray(values, dtype=float)
    return np.deg2rad(v) if hold_unit(scen) == "deg" else v


def hold_points(scen, values) -> list[tuple[float, ...]]:
    """Hold points along the plant's second axis (the first for a one-axis plant): ``q0`` with
    that axis set to each of ``values`` (rad or m, as the axis)."""
    k = 1 if scen.n > 1 else 0
    out = []
    for v in values:
        q = list(scen.q0)
        q[k] = float(v)
        out.append(tuple(q))
    return out


def range_grid(plant, points) -> np.ndarray:
    """The full-factorial grid ``(N, n)`` of the plant's working range (``points``: one count, or one per axis)."""
    return np.asarray(plant.working_range.grid(points if np.isscalar(points) else tuple(points)), dtype=float)


def plant_sweeps(scen, tun, cfg, ctx=None) -> dict:
    """Theorem 1 and the exact loop of one tuning over the scenario plant's working range and along its reference.

    Returns ``{"envelope": sweep, "trajectory": sweep}`` (:class:`~mpadrc.linear.sweep.PointSweep` results of
    :func:`~mpadrc.linear.sweep.sweep_points`), plus ``"parameter box"`` when the study's extension sweeps one
    (``ctx.extension.parameter_box``, :mod:`mpadrc.report.extension`).  The envelope is ``plant.working_range``
    on the ``[theorem] envelope_grid`` (one count for every axis, or one per axis).
    """
    from mpadrc.linear import sweep as lw

    kappa, c0 = cfg.get("study", "kappa"), cfg.get("study", "c0")
    plant = scen.plant()
    names = tuple(scen.axis_names)
    grid = cfg.get("theorem", "envelope_grid")  # one count for every axis, or one per axis
    Q = range_grid(plant, grid if np.isscalar(grid) else tuple(grid))
    A1, A0, B = _linearized(plant, Q)
    env = lw.sweep_points(
        B, tun.p, tun.omega0, tun.beta0_value, A1=A1, A0=A0, points=Q, point_names=names, c0=c0, kappa=kappa
    )
    t, q, qd, qdd = trajectory(scen, cfg.get("theorem", "trajectory_points"))
    A1, A0, B = _linearized(plant, q, qd, qdd)
    traj = lw.sweep_points(
        B,
        tun.p,
        tun.omega0,
        tun.beta0_value,
        A1=A1,
        A0=A0,
        points=np.column_stack([t, q]),
        point_names=("t", *names),
        c0=c0,
        kappa=kappa,
    )
    out = {"envelope": env, "trajectory": traj}
    ext = None if ctx is None else ctx.extension
    box = None if ext is None or ext.parameter_box is None else ext.parameter_box(scen, tun, cfg)
    if box is not None:
        out["parameter box"] = box
    return out


def _linearized(plant, *rows):
    """:func:`linearize_points` of ``plant`` at ``rows`` (``q[, qd, qdd]``), once per plant and points: every tuning
    of a scenario sweeps the same points (read-only arrays, so no caller can change the shared copy)."""
    key = (
        plant,
        *(np.asarray(r, dtype=float).shape for r in rows),
        *(np.asarray(r, dtype=float).tobytes() for r in rows),
    )
    out = _LINEARIZED.get(key)
    if out is None:
        out = tuple(a.copy() for a in linearize_points(plant, *rows))
        for a in out:
            a.setflags(write=False)
        if len(_LINEARIZED) >= 64:
            _LINEARIZED.clear()
        _LINEARIZED[key] = out
    return out


_LINEARIZED: dict = {}


def trajectory(scen, n: int):
    """``t, q*, q*', q*''`` over one period of the slowest reference component (the whole run if aperiodic)."""
    freqs = np.atleast_1d(np.asarray(getattr(scen.reference, "frequency_hz", ()), dtype=float))
    freqs = freqs[freqs > 0]
    T = 1.0 / float(freqs.min()) if freqs.size else scen.duration
    t = np.linspace(0.0, T, int(n))
    sig = scen.reference.evaluate(t)
    return t, np.asarray(sig.r), np.asarray(sig.r_dot), np.asarray(sig.r_ddot)


def point_text(names, point, units=None) -> str:
    """``name=value unit`` for each axis of ``point``: angles (an angle unit, ``rad``) in degrees, other axes in
    their own unit (``units``: one per name; ``""`` or None: none shown)."""
    parts = []
    for k, (n, v) in enumerate(zip(names, point, strict=True)):
        u = units[k] if units is not None and k < len(units) else None
        if u is not None and angle_unit(u):
            parts.append(f"{n}={np.degrees(v):.3g} deg")
        elif u:
            parts.append(f"{n}={v:.4g} {u}")
        else:
            parts.append(f"{n}={v:.4g}")
    return ", ".join(parts)
