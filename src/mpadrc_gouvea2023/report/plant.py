"""Section 1, the plant: Table 1 sets, the derived model at the hold point, and Appendix A entry by entry.

Paper: Sec. 3 (Eq. 1-3), Table 1, Appendix A.  The symbolic comparison is
:func:`mpadrc_gouvea2023.plant.derivation.appendix_findings`; the sizes of the
differences are evaluated on an ``alpha x beta`` grid of the working envelope
(``|beta| <= 80 deg``; ``gamma`` does not enter M) with
:meth:`WingModel.inertia`, :meth:`~WingModel.input_matrix` and
:meth:`~WingModel.gravity` of both variants.
"""

from __future__ import annotations

import numpy as np

from mpadrc.report.results import FigureData, SectionResult, Table, WorkUnits, fmt
from mpadrc_gouvea2023.plant.derivation import appendix_findings
from mpadrc_gouvea2023.plant.params import get_parameter_set, resolve_set_name
from mpadrc_gouvea2023.plant.wing import BETA_MAX_RAD, WingModel

__all__ = ["compute", "plan", "difference_sizes"]

_ENTRIES = (("m11", 0, 0), ("m12", 0, 1), ("m13", 0, 2), ("m22", 1, 1), ("m23", 1, 2), ("m33", 2, 2))


def difference_sizes(set_name: str, n_alpha: int, n_beta: int, gamma: float = 0.3) -> dict[str, np.ndarray]:
    """Appendix A minus derived, over ``alpha in [-pi, pi] x |beta| <= 80 deg`` (``gamma`` fixed; M does not
    depend on it, N does).

    Returns the grids and, per point, ``|dm_ij| / |derived m_ij|`` for every entry, the relative 2-norm
    differences of M and B = M^-1, ``|N_derived - N_printed|_inf / (m g l/2)`` and the condition numbers.
    """
    der = WingModel.from_set(set_name, "derived")
    app = WingModel.from_set(set_name, "appendix-a")
    prm = der.params
    alpha = np.linspace(-np.pi, np.pi, n_alpha)
    beta = np.linspace(-BETA_MAX_RAD, BETA_MAX_RAD, n_beta)
    shape = (n_alpha, n_beta)
    out: dict[str, np.ndarray] = {"alpha": alpha, "beta": beta}
    rel = {name: np.zeros(shape) for name, _, _ in _ENTRIES}
    dM, dB, dN, condD, condA = (np.zeros(shape) for _ in range(5))
    scale_n = prm.wing_mass_kg * prm.gravity_m_s2 * prm.span_m / 2.0
    for i, a in enumerate(alpha):
        for j, b in enumerate(beta):
            q = np.array([a, b, gamma])
            Md, Ma = der.inertia(q), app.inertia(q)
            for name, r, c in _ENTRIES:
                ref = abs(Md[r, c])
                diff = abs(Ma[r, c] - Md[r, c])
                rel[name][i, j] = 0.0 if diff <= 1e-15 * np.abs(Md).max() else (diff / ref if ref > 0 else np.inf)
            dM[i, j] = np.linalg.norm(Ma - Md, 2) / np.linalg.norm(Md, 2)
            Bd, Ba = der.input_matrix(q), app.input_matrix(q)
            dB[i, j] = np.linalg.norm(Ba - Bd, 2) / np.linalg.norm(Bd, 2)
            dN[i, j] = np.max(np.abs(der.gravity(q) - app.gravity(q))) / scale_n
            condD[i, j] = np.linalg.cond(Md)
            condA[i, j] = np.linalg.cond(Ma)
    out.update({f"rel_{k}": v for k, v in rel.items()})
    out.update(
        {"rel_M": dM, "rel_B": dB, "rel_N": dN, "cond_derived": condD, "cond_appendix": condA, "gamma": np.array(gamma)}
    )
    return out


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    sets = [resolve_set_name(s) for s in cfg.get("wing", "sets")]
    na, nb = cfg.get("wing", "grid_alpha"), cfg.get("wing", "grid_beta")
    t_sets = Table(
        "plant_sets",
        "Table 1 of the paper: wing parameter sets (SI units).",
        ("set", "span l (m)", "chord C (m)", "wing mass m (kg)", "ornithopter mass M_p (kg)", "g (m/s^2)"),
        tuple(
            (s, p.span_m, p.chord_m, p.wing_mass_kg, p.ornithopter_mass_kg, p.gravity_m_s2)
            for s, p in ((s, get_parameter_set(s)) for s in sets)
        ),
        note="M_p appears in no equation of the paper; it is recorded only.",
    )
    hold_rows = []
    for s in sets:
        w = WingModel.from_set(s, "derived")
        q0 = np.zeros(3)
        M, B, N = w.inertia(q0), w.input_matrix(q0), w.gravity(q0)
        hold_rows.append((s, *np.diag(M), *np.diag(B), float(N[1]), float(np.linalg.cond(M))))
    t_hold = Table(
        "plant_hold_point",
        "Derived model at the hold point q = 0: diagonals of M and B = M^-1, N_beta and cond M.",
        ("set", "M11", "M22", "M33", "B11", "B22", "B33", "N_beta (N m)", "cond M"),
        tuple(hold_rows),
        note="At q = 0 both M and B are diagonal; gamma (about the span) is the light axis.",
    )
    fut = ctx.prefetched
    f = fut.result() if fut is not None else appendix_findings()
    diffs = {s: difference_sizes(s, na, nb) for s in sets}
    first = diffs[sets[0]]
    entry_rows = []
    for name, r, c in _ENTRIES:
        expr = f.difference[r, c]
        same = f.entry_matches[name]
        cells = [name, same, "0" if same else str(expr)]
        for s in sets:
            v = diffs[s][f"rel_{name}"]
            cells.append(0.0 if same else float(np.min(v)))
            cells.append(0.0 if same else float(np.max(v)))
        entry_rows.append(tuple(cells))
    n_cells = [
        "N",
        f.printed_n_equals_derived,
        "equal at alpha = gamma = 0 only" if f.printed_n_equals_derived_at_zero_alpha_gamma else "differs",
    ]
    for s in sets:
        n_cells += [float(np.min(diffs[s]["rel_N"])), float(np.max(diffs[s]["rel_N"]))]
    entry_rows.append(tuple(n_cells))
    cols = ["entry", "identical", "printed - derived"]
    for s in sets:
        cols += [f"min rel. size ({s})", f"max rel. size ({s})"]
    t_entries = Table(
        "plant_appendix_entries",
        "Appendix A against the derived model, entry by entry (symbolic difference; relative size "
        "|printed - derived| / |derived| over the envelope grid; for N: max-norm / (m g l/2)).",
        tuple(cols),
        tuple(entry_rows),
        note=f"Grid: {na} alpha in [-pi, pi] x {nb} beta in [-80, 80] deg, gamma = {float(first['gamma']):g} rad "
        "(M does not depend on gamma). Proved symbolically by mpadrc_gouvea2023.plant.derivation.appendix_findings().",
    )
    agg_rows = []
    for s in sets:
        d = diffs[s]
        for key, label in (
            ("rel_M", "||M_printed - M_derived||_2 / ||M_derived||_2"),
            ("rel_B", "||B_printed - B_derived||_2 / ||B_derived||_2"),
            ("rel_N", "max|N_derived - N_printed| / (m g l/2)"),
            ("cond_derived", "cond M (derived)"),
            ("cond_appendix", "cond M (appendix-a)"),
        ):
            v = d[key].ravel()
            agg_rows.append((s, label, float(v.min()), float(np.median(v)), float(v.max())))
    t_agg = Table(
        "plant_difference_sizes",
        "Size of the differences over the working envelope.",
        ("set", "quantity", "min", "median", "max"),
        tuple(agg_rows),
    )
    t_find = Table(
        "plant_findings",
        "Symbolic findings on Appendix A (mpadrc_gouvea2023.plant.derivation.appendix_findings).",
        ("finding", "value"),
        (
            ("printed M - derived M", str(f.difference.tolist())),
            ("a constant body inertia reproduces the printed M", f.implied_inertia_constant),
            (
                "the extras are the CoM translation m (l/2)^2 J_u^T J_u (yaw-pitch order)",
                f.extras_are_com_translation_zyx,
            ),
            ("printed N is a gradient", f.printed_n_is_gradient),
            ("printed N = derived N at alpha = gamma = 0", f.printed_n_equals_derived_at_zero_alpha_gamma),
            ("printed N = derived N everywhere", f.printed_n_equals_derived),
            ("printed N = gradient of the yaw-pitch CoM potential", f.printed_n_is_zyx_com_gradient),
        ),
    )
    identical = {name: f.entry_matches[name] for name, _, _ in _ENTRIES}
    identical["N"] = f.printed_n_equals_derived
    differing = [name for name, same in identical.items() if same is False]
    d0 = diffs[sets[0]]
    paras = (
        "The plant is Eq. (1)-(3), M(q) q'' + C q' + N = tau + tau_v, with q = [alpha, beta, gamma]. The workbench "
        "derives M, C and N by Lagrange's equations of a uniform flat plate hinged at its root (variant 'derived', "
        "docs/wing-model.md) and keeps the printed Appendix A as variant 'appendix-a'. Every simulation and "
        "analysis below uses the derived model, except where a table or a claim's evidence names both: the "
        "model-dependent findings (Theorem 1 and its certificate at q0, the envelope counts, the readings of "
        "Table 2) are shown under each model side by side, each number labelled with its model.",
        f"Entries that differ from Appendix A: {', '.join(differing)}. Over the envelope the relative 2-norm "
        f"difference of M ranges {fmt(d0['rel_M'].min(), 2)} to {fmt(d0['rel_M'].max(), 2)} and that of "
        f"B = M^-1 has median {fmt(np.median(d0['rel_B']), 2)} ({sets[0]}): the two variants are different plants, "
        "not a small perturbation of each other.",
    )
    fig = FigureData(
        "plant_appendix_difference",
        f"Appendix A minus the derived model over the envelope ({sets[0]}): relative size of the m11 and m22 "
        "extras and of B = M^-1.",
        "appendix_difference",
        {
            "alpha": d0["alpha"],
            "beta": d0["beta"],
            "rel_m11": d0["rel_m11"],
            "rel_m22": d0["rel_m22"],
            "rel_B": d0["rel_B"],
            "set": sets[0],
        },
    )
    return SectionResult(
        1, "plant", "The plant", paras, (t_sets, t_hold, t_entries, t_agg, t_find), (fig,), data={"sets": sets}
    )


def plan(study, cfg) -> WorkUnits:
    """One stage (counted by :func:`mpadrc.report.compute_study`) and the Appendix A figure."""
    return WorkUnits("plant", 1, 1)
