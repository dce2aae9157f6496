"""Section 7, linear against nonlinear (issue 5, :mod:`mpadrc.sim.validation`): small sinusoids about a hold
attitude (fitted amplitudes of error and torque against the sampled linear maps), the decay of a small step
against the slowest exact pole, and two gains either side of the sampled window's upper edge (predicted and
simulated stability).  Aerodynamics off, no wind, no noise: the set-up of the validation module.

Only a max-envelope of each error history is kept (``plot_points`` bins), so the saved numbers are the drawn ones.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from mpadrc.report.results import FigureData, SectionResult, Table, fmt
from mpadrc.report.sections.simulations import envelope

__all__ = ["compute"]


def _thin(t: np.ndarray, e: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray]:
    tm, _, hi = envelope(np.asarray(t), np.asarray(e)[:, None], bins)
    return tm, hi[:, 0]


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    from mpadrc.sim.validation import validate_sinusoids, validate_stability, validate_step

    v = cfg["validation"]
    bins = cfg.get("simulation", "plot_points")
    sin_rows, step_rows, stab_rows, figs = [], [], [], []
    summary = {}
    for wing in v["wings"]:
        if progress is not None:
            progress.stage(f"linear vs nonlinear: {wing}")
        sv = validate_sinusoids(wing=wing, frequencies_hz=v["frequencies_hz"], settle_s=v["settle_s"],
                                min_window_s=v["min_window_s"], tolerance=v["tolerance"])
        for pt in sv.points:
            sin_rows.append((wing, pt.frequency_hz, pt.axis, pt.error_rel, pt.torque_rel, pt.amplitude_rel,
                             pt.continuous_rel, max(pt.error_rel, pt.torque_rel, pt.amplitude_rel) <= sv.tolerance))
        st = validate_step(wing=wing, fit_window=tuple(v["step_fit_window"]), tolerance=v["step_tolerance"])
        t, e = _thin(st.t, st.error_norm, bins)
        st_small = dataclasses.replace(st, t=t, error_norm=e)
        step_rows.append((wing, st.decay_sim, st.decay_envelope, st.decay_continuous, st.decay_sampled, st.rel_error,
                          st.passed))
        sb = validate_stability(wing=wing)
        thin = [_thin(tt, ee, bins) for tt, ee in zip(sb.t, sb.error_norm, strict=True)]
        sb_small = dataclasses.replace(sb, t=(thin[0][0], thin[1][0]), error_norm=(thin[0][1], thin[1][1]))
        stab_rows.append((wing, sb.k_edge, sb.k_stable, sb.k_unstable, sb.predicted_stable[0], sb.predicted_stable[1],
                          sb.diverged[0], sb.diverged[1], sb.spectral_radius[0], sb.spectral_radius[1], sb.passed))
        summary[wing] = {"sinusoids_passed": sv.passed, "max_rel_error": sv.max_rel_error, "step_passed": st.passed,
                         "step_rel_error": st.rel_error, "stability_passed": sb.passed}
        figs.append(FigureData(
            f"validation_{wing}", f"Linear against nonlinear on the {wing} wing at q0 = {list(sv.q0)}: fitted "
            "amplitudes of error and torque against the sampled linear maps (left pair), the decay of a small step "
            "against the slowest exact pole, and two gains either side of the window's upper edge.",
            "validation", {"sinusoids": sv, "step": st_small, "stability": sb_small}))
    s0 = next(iter(summary))
    t_sin = Table("validation_sinusoids", "Small sinusoids (amplitude 1e-3 rad) about q0: relative errors of the "
                  "fitted "
                  "complex amplitudes of error and torque against the sampled-data linear prediction (and against the "
                  "continuous one).", ("wing", "frequency (Hz)", "driven axis", "error rel.", "torque rel.",
                                       "amplitude rel.", "vs continuous", "within tolerance"), tuple(sin_rows),
                  note=f"Tolerance {v['tolerance']:g}; set-up of mpadrc.sim.validation (aero off, no wind, no noise, "
                       "a stable tuning k = 300 rad/s per axis, Ts = 2e-6 s).")
    t_step = Table("validation_step", "Small step about q0: decay rate fitted by Prony's method on the nonlinear run "
                   "against the slowest pole of the exact continuous and sampled loops (1/s).",
                   ("wing", "decay fitted", "decay of the envelope", "exact continuous", "exact sampled", "rel. error",
                    "within tolerance"), tuple(step_rows))
    t_stab = Table("validation_stability", "Per-axis gains k just inside and just outside the upper edge of the "
                   "sampled stability window at q0: prediction against the nonlinear run.",
                   ("wing", "k edge", "k inside", "k outside", "predicted stable (inside)",
                    "predicted stable (outside)",
                    "diverged (inside)", "diverged (outside)", "radius inside", "radius outside", "agree"),
                   tuple(stab_rows))
    paras = tuple(f"{w}: sinusoids {'agree' if s['sinusoids_passed'] else 'disagree'} (largest relative error "
                  f"{fmt(s['max_rel_error'], 3)}), step decay {'agrees' if s['step_passed'] else 'disagrees'} "
                  f"({fmt(100 * s['step_rel_error'], 3)} %), stability edge "
                  f"{'confirmed' if s['stability_passed'] else 'not confirmed'} by the nonlinear runs."
                  for w, s in summary.items())
    del s0
    return SectionResult(7, "validation", "Linear against nonlinear", paras, (t_sin, t_step, t_stab), tuple(figs),
                         data={"summary": summary})
