"""Section 7, linear against nonlinear (issue 5, :mod:`mpadrc.sim.validation`): small sinusoids about a hold
point (fitted amplitudes of error and torque against the sampled linear maps), the decay of a small step
against the slowest exact pole, and two gains either side of the sampled window's upper edge (predicted and
simulated stability).

``[validation] plant = "scenarios"`` validates each scenario's plant through the plant protocol (its ``linearize``
at the hold point, its axis names), at ``q0`` with the plant's second axis at each ``hold``
(:func:`~mpadrc.report.sections.common.hold_points`), with the study's ``k``, ``p``, ``omega0``, ``Ts``,
``amplitude`` and ``step`` (the stability runs start at a tenth of that step): the plant as given, no
noise, no actuator limit.  ``plant = "study"`` runs the cases of the study's extension instead
(:attr:`mpadrc.report.extension.ReportExtension.validation`, a :class:`~mpadrc.report.extension.ValidationPlan`:
the study's own plants and set-up, the names in ``[validation] cases``); the ``[validation]`` keys the runs
share (``frequencies_hz``, ``settle_s``, ``min_window_s``, ``tolerance``, ``step_fit_window``,
``step_tolerance``) apply to both.

Only a max-envelope of each error history is kept (``plot_points`` bins), so the saved numbers are the drawn ones.
"""

from __future__ import annotations

import dataclasses
from functools import partial
from pathlib import Path

import numpy as np

from mpadrc.errors import ConfigError
from mpadrc.plants.protocol import default_axis_names
from mpadrc.report.extension import ReportExtension, ValidationCase, ValidationPlan, load_extension
from mpadrc.report.results import FigureData, SectionResult, Table, WorkUnits, fmt
from mpadrc.report.sections.common import axis_units, effort_name, hold_points, hold_values, point_text
from mpadrc.report.sections.simulations import envelope

__all__ = ["compute", "plan"]


def _thin(t: np.ndarray, e: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray]:
    tm, _, hi = envelope(np.asarray(t), np.asarray(e)[:, None], bins)
    return tm, hi[:, 0]


def _scenario_plan(study, v) -> ValidationPlan:
    """``plant = "scenarios"``: one case per scenario and hold point, the plant as given."""
    from mpadrc.sim.validation import validate_sinusoids, validate_stability, validate_step

    cases = []
    gains = {key: v[key] for key in ("k", "p", "omega0", "Ts")}
    step = np.asarray(v["step"], dtype=float)
    for scen in study.scenarios:
        plant = scen.plant()
        names = tuple(getattr(plant, "axis_names", None) or default_axis_names(scen.n))
        for i, q in enumerate(hold_points(scen, hold_values(scen, v["hold"]))):
            one = len(v["hold"]) == 1
            label = scen.name if one else f"{scen.name} ({point_text(scen.axis_names, q, axis_units(scen))})"
            common = {"plant": plant, "q0": q, "p": gains["p"], "omega0": gains["omega0"], "Ts": gains["Ts"]}
            cases.append(
                ValidationCase(
                    label=label,
                    key=scen.name if one else f"{scen.name}_{i}",
                    where=f"the plant of scenario {scen.name!r} ({plant.name})",
                    at=f"q0 = ({point_text(names, np.asarray(q, dtype=float), axis_units(scen))})",
                    sinusoids=partial(validate_sinusoids, **common, k=gains["k"], amplitude=v["amplitude"]),
                    step=partial(validate_step, **common, k=gains["k"], step=step),
                    stability=partial(validate_stability, **common, step=step / 10.0),
                )
            )
    return ValidationPlan(
        tuple(cases),
        column="plant",
        amplitude=f"amplitude {v['amplitude']:g} per axis",
        note=(
            f"Tolerance {v['tolerance']:g}; each scenario's plant as given (no noise, no actuator limit), held at "
            f"its hold point by MP-ADRC's integral action; beta0 = k / B_ii(q0) with k = {v['k']:g} rad/s, "
            f"p = {v['p']:g}, omega0 = {v['omega0']:g}, Ts = {v['Ts']:g} s."
        ),
    )


def _plan(study, cfg, ext: ReportExtension | None) -> ValidationPlan:
    """The cases to validate: the scenarios' (``plant = "scenarios"``) or the study extension's (``"study"``)."""
    v = cfg["validation"]
    if v["plant"] != "study":
        return _scenario_plan(study, v)
    if ext is None or ext.validation is None:
        raise ConfigError(
            '[validation] plant = "study": the study\'s extension ([study] extension) has no validation hook '
            '(mpadrc.report.extension.ReportExtension.validation); use plant = "scenarios"'
        )
    out = ext.validation(study, cfg)
    if not isinstance(out, ValidationPlan):
        raise TypeError(f"ReportExtension.validation returned {type(out).__name__}, not a ValidationPlan")
    return out


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    v = cfg["validation"]
    vp = _plan(study, cfg, getattr(ctx, "extension", None))
    bins = cfg.get("simulation", "plot_points")
    sin_rows, step_rows, stab_rows, figs = [], [], [], []
    summary = {}
    for case in vp.cases:
        name = case.label
        if progress is not None:
            progress.stage(f"linear vs nonlinear: {name}")
        sv = case.sinusoids(
            frequencies_hz=v["frequencies_hz"],
            settle_s=v["settle_s"],
            min_window_s=v["min_window_s"],
            tolerance=v["tolerance"],
        )
        labels = case.axis_labels if case.axis_labels is not None else sv.axis_names
        for pt in sv.points:
            sin_rows.append(
                (
                    name,
                    pt.frequency_hz,
                    labels[pt.axis],
                    pt.error_rel,
                    pt.torque_rel,
                    pt.amplitude_rel,
                    pt.continuous_rel,
                    max(pt.error_rel, pt.torque_rel, pt.amplitude_rel) <= sv.tolerance,
                )
            )
        st = case.step(fit_window=tuple(v["step_fit_window"]), tolerance=v["step_tolerance"])
        t, e = _thin(st.t, st.error_norm, bins)
        st_small = dataclasses.replace(st, t=t, error_norm=e)
        step_rows.append(
            (name, st.decay_sim, st.decay_envelope, st.decay_continuous, st.decay_sampled, st.rel_error, st.passed)
        )
        sb = case.stability()
        thin = [_thin(tt, ee, bins) for tt, ee in zip(sb.t, sb.error_norm, strict=True)]
        sb_small = dataclasses.replace(sb, t=(thin[0][0], thin[1][0]), error_norm=(thin[0][1], thin[1][1]))
        stab_rows.append(
            (
                name,
                sb.k_edge,
                sb.k_stable,
                sb.k_unstable,
                sb.predicted_stable[0],
                sb.predicted_stable[1],
                sb.diverged[0],
                sb.diverged[1],
                sb.spectral_radius[0],
                sb.spectral_radius[1],
                sb.passed,
            )
        )
        summary[name] = {
            "sinusoids_passed": sv.passed,
            "max_rel_error": sv.max_rel_error,
            "step_passed": st.passed,
            "step_rel_error": st.rel_error,
            "stability_passed": sb.passed,
        }
        figs.append(
            FigureData(
                f"validation_{case.key}",
                f"Linear against nonlinear on {case.where} at {case.at}: fitted "
                f"amplitudes of error and {effort_name(study.scenarios[0])} against the sampled linear maps (left "
                "pair), the decay of a small step "
                "against the slowest exact pole, and two gains either side of the window's upper edge.",
                "validation",
                {"sinusoids": sv, "step": st_small, "stability": sb_small},
            )
        )
    first, amp_text, note = vp.column, vp.amplitude, vp.note
    t_sin = Table(
        "validation_sinusoids",
        f"Small sinusoids ({amp_text}) about q0: relative errors of the "
        "fitted "
        f"complex amplitudes of error and {effort_name(study.scenarios[0])} against the sampled-data linear "
        "prediction (and against the "
        "continuous one).",
        (
            first,
            "frequency (Hz)",
            "driven axis",
            "error rel.",
            "torque rel.",
            "amplitude rel.",
            "vs continuous",
            "within tolerance",
        ),
        tuple(sin_rows),
        note=note,
    )
    t_step = Table(
        "validation_step",
        "Small step about q0: decay rate fitted by Prony's method on the nonlinear run "
        "against the slowest pole of the exact continuous and sampled loops (1/s).",
        (
            first,
            "decay fitted",
            "decay of the envelope",
            "exact continuous",
            "exact sampled",
            "rel. error",
            "within tolerance",
        ),
        tuple(step_rows),
    )
    t_stab = Table(
        "validation_stability",
        "Per-axis gains k just inside and just outside the upper edge of the "
        "sampled stability window at q0: prediction against the nonlinear run.",
        (
            first,
            "k edge",
            "k inside",
            "k outside",
            "predicted stable (inside)",
            "predicted stable (outside)",
            "diverged (inside)",
            "diverged (outside)",
            "radius inside",
            "radius outside",
            "agree",
        ),
        tuple(stab_rows),
    )
    paras = tuple(
        f"{w}: sinusoids {'agree' if s['sinusoids_passed'] else 'disagree'} (largest relative error "
        f"{fmt(s['max_rel_error'], 3)}), step decay {'agrees' if s['step_passed'] else 'disagrees'} "
        f"({fmt(100 * s['step_rel_error'], 3)} %), stability edge "
        f"{'confirmed' if s['stability_passed'] else 'not confirmed'} by the nonlinear runs."
        for w, s in summary.items()
    )
    return SectionResult(
        7,
        "validation",
        "Linear against nonlinear",
        paras,
        (t_sin, t_step, t_stab),
        tuple(figs),
        data={"summary": summary},
    )


def plan(study, cfg) -> WorkUnits:
    """One stage and one figure per validated case: per scenario and hold point, or per case of the study's
    extension (none when disabled)."""
    if not cfg.get("validation", "enabled"):
        return WorkUnits("validation", 0, 0)
    if cfg.get("validation", "plant") == "study":
        folder = Path(study.path).parent if study.path else None
        n = len(_plan(study, cfg, load_extension(cfg.get("study", "extension"), folder)).cases)
    else:
        n = len(study.scenarios) * len(cfg.get("validation", "hold"))
    return WorkUnits("validation", n, n)
