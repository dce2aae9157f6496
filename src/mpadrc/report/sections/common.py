"""Shared helpers of the section modules: tunings from scenario entries, hold-point models, trajectories."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from mpadrc.linear.wing import wing_linearization

__all__ = ["Tuning", "tuning", "tunings", "PROPOSAL", "run_entry", "hold_model", "trajectory", "point_text",
           "beta0_text"]

#: Entry name of the workbench's proposed tuning (mpadrc.linear.proposal), when the study asks for one.
PROPOSAL = "workbench-proposal"


@dataclass(frozen=True)
class Tuning:
    """The MP-ADRC gains of a scenario entry (Eq. 25-43): filter pole p, ESO bandwidth omega0, output gain beta0."""

    entry: str
    label: str
    p: float
    omega0: float
    beta0: tuple[float, ...] | float

    @property
    def beta0_value(self):
        return np.asarray(self.beta0, dtype=float) if isinstance(self.beta0, tuple) else float(self.beta0)


def _plain(v):
    arr = np.asarray(v, dtype=float)
    if arr.ndim == 0:
        return float(arr)
    if arr.ndim == 1:
        return tuple(float(x) for x in arr)
    return tuple(float(x) for x in np.diag(arr)) if np.allclose(arr, np.diag(np.diag(arr))) else arr


def tuning(scen, entry: str) -> Tuning:
    cfg = scen.controller_config(entry)
    return Tuning(entry, str(cfg.get("label", entry)), float(cfg["p"]), float(cfg["omega0"]), _plain(cfg["beta0"]))


def tunings(scen, cfg, ctx) -> list[Tuning]:
    """The MP-ADRC tunings a study analyses: its ``[theorem] tunings`` entries, then the proposal if any."""
    out = [tuning(scen, e) for e in cfg.get("theorem", "tunings")]
    if ctx.get("proposal") is not None:
        out.append(ctx["proposal_tuning"])
    return out


def run_entry(scen, entry: str, ctx, duration: float):
    """Run a scenario entry, or the proposed tuning (as overrides of the scenario's first mp-adrc entry)."""
    if entry == PROPOSAL:
        t = ctx["proposal_tuning"]
        return scen.run("mp-adrc", duration=duration, p=t.p, omega0=t.omega0, beta0=list(t.beta0))
    return scen.run(entry, duration=duration)


def label(scen, entry: str, ctx) -> str:
    return ctx["proposal_tuning"].label if entry == PROPOSAL else scen.label(entry)


def entry_type(scen, entry: str) -> str:
    return "mp-adrc" if entry == PROPOSAL else scen.controllers[entry]["type"]


def beta0_text(beta0) -> str:
    if isinstance(beta0, tuple):
        return "diag(" + ", ".join(f"{v:.4g}" for v in beta0) + ")"
    if isinstance(beta0, np.ndarray):
        return np.array2string(beta0, precision=4)
    return f"{float(beta0):.4g} I"


_WINGS: dict = {}


def hold_model(scen, q=None):
    """The local Eq. (21) model ``(A1, A0, B)`` of the scenario's wing at the hold point ``q`` (default q0)."""
    q = tuple(float(v) for v in (scen.q0 if q is None else q))
    return _hold(scen.params_name, scen.variant, scen.aero, q)


@lru_cache(maxsize=256)
def _hold(params_name, variant, aero, q):
    from mpadrc.params import get_parameter_set
    from mpadrc.plants.wing import WingModel

    wing = WingModel(params=get_parameter_set(params_name), variant=variant, aero=aero)
    return wing_linearization(wing, np.array(q))


def trajectory(scen, n: int):
    """``t, q*, q*', q*''`` over one period of the slowest reference component (the whole run if aperiodic)."""
    freqs = np.atleast_1d(np.asarray(getattr(scen.reference, "frequency_hz", ()), dtype=float))
    freqs = freqs[freqs > 0]
    T = 1.0 / float(freqs.min()) if freqs.size else scen.duration
    t = np.linspace(0.0, T, int(n))
    sig = scen.reference.evaluate(t)
    return t, np.asarray(sig.r), np.asarray(sig.r_dot), np.asarray(sig.r_ddot)


def point_text(names, point) -> str:
    parts = []
    for n, v in zip(names, point, strict=True):
        if n in ("alpha", "beta", "gamma"):
            parts.append(f"{n}={np.degrees(v):.3g} deg")
        else:
            parts.append(f"{n}={v:.4g}")
    return ", ".join(parts)
