"""Section 1 for any plant (every study but the paper's): the plant as named in each scenario, its model at the
hold point and over its working range, through the plant protocol (:mod:`mpadrc.plants.protocol`).

At the hold point ``q0``: the diagonals of ``M(q0)`` and of ``B = d q''/d tau`` (``M^-1`` for a mechanical
plant), the gravity torque ``N(q0)``, ``cond M``.  Over the full-factorial grid of ``plant.working_range``
(``[plant] range_points`` per axis): the smallest eigenvalue of the symmetric part of ``M`` (``M`` must be
positive definite on the whole range), the largest ``cond B`` and the range of ``B``'s diagonal, which set how
far one MP-ADRC tuning has to stretch (Theorem 1, Section 3).
"""

from __future__ import annotations

import numpy as np

from mpadrc.report.results import SectionResult, Table, WorkUnits
from mpadrc.report.sections.common import effort_name, range_grid

__all__ = ["compute", "plan"]


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    plant_rows, hold_rows, range_rows, paras = [], [], [], []
    points = cfg.get("plant", "range_points")
    n_max = max(s.n for s in study.scenarios)
    for scen in study.scenarios:
        plant = scen.plant()
        wr = plant.working_range
        units = tuple(getattr(plant, "axis_units", ("",) * scen.n))
        box = "; ".join(
            f"{a} in [{lo:.4g}, {hi:.4g}] {u}"
            for a, lo, hi, u in zip(scen.axis_names, wr.q_lo, wr.q_hi, units, strict=True)
        )
        plant_rows.append(
            (scen.name, scen.plant_spec.label, scen.n, ", ".join(scen.axis_names), scen.params_name or "-", box)
        )
        q0 = np.asarray(scen.q0, dtype=float)
        M = np.asarray(plant.inertia(q0), dtype=float)
        B = np.asarray(plant.linearize(q0).B, dtype=float)
        N = np.asarray(plant.gravity(q0), dtype=float)
        pad = [None] * (n_max - scen.n)
        hold_rows.append((scen.name, *np.diag(M), *pad, *np.diag(B), *pad, *N, *pad, float(np.linalg.cond(M))))
        Q = range_grid(plant, points)
        min_eig, cond_b, diags = np.inf, 0.0, []
        for q in Q:
            Mq = np.asarray(plant.inertia(q), dtype=float)
            min_eig = min(min_eig, float(np.min(np.linalg.eigvalsh(0.5 * (Mq + Mq.T)))))
            Bq = np.asarray(plant.linearize(q).B, dtype=float)
            cond_b = max(cond_b, float(np.linalg.cond(Bq)))
            diags.append(np.diag(Bq))
        bdiag = np.asarray(diags)
        range_rows.append(
            (
                scen.name,
                Q.shape[0],
                min_eig,
                bool(min_eig > 0),
                cond_b,
                ", ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in zip(bdiag.min(0), bdiag.max(0), strict=True)),
            )
        )
        spd = "positive definite" if min_eig > 0 else "NOT positive definite"
        paras.append(
            f"{scen.name}: {scen.plant_spec.label}, n = {scen.n} ({', '.join(scen.axis_names)}); over "
            f"{Q.shape[0]} points of its working range M is {spd} (smallest eigenvalue {min_eig:.4g}) and "
            f"cond B <= {cond_b:.4g}."
        )
    idx = [str(i + 1) for i in range(n_max)]
    t_plant = Table(
        "plant_summary",
        "The plant of each scenario (its [plant] table), its axes and its working range.",
        ("scenario", "plant", "n", "axes", "parameter set", "working range"),
        tuple(plant_rows),
    )
    t_hold = Table(
        "plant_hold_point",
        "At the hold point q0: diagonals of M and of B = d q''/d tau, the gravity "
        f"{' / '.join(dict.fromkeys(effort_name(sc) for sc in study.scenarios))} N(q0) and cond M.",
        ("scenario", *[f"M{i}{i}" for i in idx], *[f"B{i}{i}" for i in idx], *[f"N{i}" for i in idx], "cond M"),
        tuple(hold_rows),
    )
    t_range = Table(
        "plant_working_range",
        f"Over the working range ({points} points per axis): the smallest "
        "eigenvalue of M, whether M is positive definite there, the largest cond B, and the range of "
        "each diagonal entry of B.",
        ("scenario", "points", "min eig M", "M positive definite", "max cond B", "B_ii ranges"),
        tuple(range_rows),
    )
    return SectionResult(1, "plant", "The plant", tuple(paras), (t_plant, t_hold, t_range), ())


def plan(study, cfg) -> WorkUnits:
    """One stage (counted by :func:`mpadrc.report.compute_study`), no figure."""
    return WorkUnits("plant", 1, 0)
