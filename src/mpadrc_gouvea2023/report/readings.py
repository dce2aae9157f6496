"""Subsection 3.1 of the Theorem 1 section, what Table 2 most likely meant: each reading of its gains, the paper's
text for and against it, the exact loop's stability on both wings, and the most plausible reading simulated beside
Table 2 as printed.  Paper study only (its extension adds it); :func:`mpadrc.report.compute_study` computes it
after the simulations (whose printed Table 2 run it reuses) and attaches it to section 3.

The readings are evaluated under the scenarios' model of the wing (table ``table2_readings``) and under both
models side by side (``table2_readings_models``: derived M and the printed Appendix A M, docs/wing-model.md); the
simulation uses the scenario's model.

Library: :mod:`mpadrc_gouvea2023.readings` (the readings, their SI gains and the exact-loop sweeps).
:func:`compute_readings` returns the frozen results, :func:`readings_tables` the tables and
:func:`readings_paragraphs` the text, so the same numbers can be shown anywhere without recomputing them
differently.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from mpadrc.controllers import controller_type
from mpadrc.report.results import FigureData, Subsection, Table, WorkUnits, fmt, handoff
from mpadrc.report.sections.common import axis_units, hold_model, trajectory
from mpadrc.report.sections.simulations import SimRun, SimulationsData, envelope
from mpadrc.report.sections.simulations import entries as sim_entries
from mpadrc_gouvea2023.readings import ReadingResult, premise_failure, table2_readings
from mpadrc_gouvea2023.wing import MODELS, model_name

__all__ = [
    "compute",
    "plan",
    "compute_readings",
    "compute_readings_models",
    "readings_tables",
    "readings_models_table",
    "readings_paragraphs",
    "models_paragraph",
    "MOST_PLAUSIBLE",
    "TITLE",
]

#: The subsection's title (numbered by the section holding it).
TITLE = "What Table 2 most likely meant"

#: The reading the workbench judges most plausible (docs/table2-readings.md gives the reasons): the gains were
#: designed for a unit-gain plant.  It is simulated beside Table 2 as printed.
MOST_PLAUSIBLE = "unit-gain-plant"


def _grid(half: float, n: int) -> np.ndarray:
    return np.linspace(-half, half, n) if n > 1 else np.zeros(1)


def compute_readings(study, cfg, variant: str | None = None) -> tuple[ReadingResult, ...]:
    """Every reading of Table 2 on every wing of the study (envelope grid and reference points of ``[theorem]``).

    Parameters
    ----------
    study : ReportStudy
    cfg : the study's configuration (``study.config(quick)``)
    variant : str, optional
        The wing's model (``"derived"``, ``"appendix-a"``; :meth:`WingModel.with_variant` of each
        scenario's wing, whose set and aerodynamics it keeps); default each scenario's own.  The unit-gain
        reading's ``M(q0)`` is the design wing's under the same model.
    """
    grid = cfg.get("theorem", "envelope_grid")
    na, nb, ng = (int(grid),) * 3 if isinstance(grid, (int, float, np.integer, np.floating)) else (int(g) for g in grid)
    env = (_grid(np.pi, na), _grid(np.deg2rad(80.0), nb), _grid(np.pi / 2, ng))
    wings = {s.name: s.plant() if variant is None else s.plant().with_variant(variant) for s in study.scenarios}
    refs = {s.name: trajectory(s, cfg.get("theorem", "trajectory_points")) for s in study.scenarios}
    design = cfg.get("tuning", "design_scenario") or study.scenarios[0].name
    q0 = study.scenario(design).q0
    return table2_readings(wings, design, q0=q0, envelope=env, references=refs)


def compute_readings_models(study, cfg) -> dict[str, tuple[ReadingResult, ...]]:
    """:func:`compute_readings` under each model of the wing (:data:`mpadrc.report.sections.theorem.MODELS`):
    ``{variant: results}`` (``study``, ``cfg`` as there)."""
    return {v: compute_readings(study, cfg, v) for v in MODELS}


def readings_models_table(by_model: Mapping[str, tuple[ReadingResult, ...]]) -> Table:
    """The readings under both models side by side (``by_model``: :func:`compute_readings_models`): per model
    and wing the rightmost pole at q0 and the stable envelope and reference points."""
    models = list(by_model)
    names = [w.wing for w in by_model[models[0]][0].wings]
    cols = ["reading"]
    for v in models:
        for n in names:
            cols += [
                f"{n}, {model_name(v)}: max Re at q0 (rad/s)",
                f"{n}, {model_name(v)}: envelope stable",
                f"{n}, {model_name(v)}: reference stable",
            ]
        cols.append(f"{model_name(v)}: stable everywhere")
    rows = []
    for i, r in enumerate(by_model[models[0]]):
        row: list[object] = [r.reading.id]
        for v in models:
            rv = by_model[v][i]
            if rv.reading.id != r.reading.id:
                raise ValueError(f"the readings of the models differ in order: {rv.reading.id} != {r.reading.id}")
            for w in rv.wings:
                row += [w.max_real_part_q0, _n_of(w), f"{w.trajectory_stable}/{w.trajectory_points}"]
            row.append(rv.stable_everywhere)
        rows.append(tuple(row))
    return Table(
        "table2_readings_models",
        "The readings of Table 2 under both models of the wing (derived M: our "
        "derivation, the scenarios' model; Appendix A M: the paper's printed inertia; docs/wing-model.md): "
        "the exact continuous loop at q0, at the envelope's hold points and along the reference, each "
        "reading's SI gains computed from the same model (the unit-gain reading's M(q0) too).",
        tuple(cols),
        tuple(rows),
    )


def _n_of(w) -> str:
    return f"{w.envelope_stable}/{w.envelope_points}"


def readings_tables(results: tuple[ReadingResult, ...], model: str = "derived M") -> tuple[Table, Table]:
    """The readings table (numbers and verdict, ``results`` under the model named ``model``) and the evidence
    table (mapping and what the text says)."""
    names = [w.wing for w in results[0].wings]
    cols = [
        "reading",
        "p (rad/s)",
        "omega0 (rad/s)",
        "window k- (1/s)",
        "window k+ (1/s)",
        f"modulus of eig(B beta0) at q0, {names[0]} (1/s)",
        "PD omega_n at q0 (rad/s)",
        "PD zeta at q0",
    ]
    for n in names:
        cols += [f"{n}: max Re at q0 (rad/s)", f"{n}: envelope stable", f"{n}: reference stable"]
    cols += ["consistent with the text", "stable everywhere", "verdict"]
    rows = []
    for r in results:
        w0 = r.wings[0]
        k = sorted(abs(x) for x in w0.loop_gain_q0)
        row = [
            r.reading.id,
            r.reading.p,
            r.reading.omega0,
            r.window[0],
            r.window[1],
            " .. ".join(fmt(x, 3) for x in (k[0], k[-1])) if k[0] != k[-1] else fmt(k[0], 4),
            " .. ".join(fmt(x, 3) for x in r.pd_omega_n),
            " .. ".join(fmt(x, 3) for x in r.pd_zeta),
        ]
        for w in r.wings:
            row += [w.max_real_part_q0, _n_of(w), f"{w.trajectory_stable}/{w.trajectory_points}"]
        row += [r.reading.text_consistent, r.stable_everywhere, r.verdict()]
        rows.append(tuple(row))
    t1 = Table(
        "table2_readings",
        "Readings of Table 2 (p = 80, omega0 = 3e4, beta0 = 5000, Kp = 4096, Kv = 89.6) as "
        f"SI gains, and the exact continuous loop (plant Eq. 21 linearized, MP-ADRC realization) on each wing, "
        f"{model}: at q0, at the envelope's hold points and along the reference (both models side by side: "
        "table2_readings_models).",
        tuple(cols),
        tuple(rows),
        note="window: the real stability window of a per-axis loop gain k at (p, omega0). PD modes: "
        "s^2 I + B Kv s + B Kp at q0 of the design wing (no derivative filter, no gravity); zeta > 1 is "
        "an overdamped mode.",
    )
    t2 = Table(
        "table2_readings_evidence",
        "How each reading maps the printed numbers, and what the paper's text says for or against it.",
        ("reading", "title", "SI gains", "the text", "consistent"),
        tuple(
            (r.reading.id, r.reading.title, r.reading.mapping, r.reading.text, r.reading.text_consistent)
            for r in results
        ),
    )
    return t1, t2


def models_paragraph(by_model: Mapping[str, tuple[ReadingResult, ...]]) -> str:
    """What changes with the wing's model (``by_model``: :func:`compute_readings_models`): per reading whose
    stable counts differ, the envelope points stable on each wing under each model."""
    models = list(by_model)
    parts = []
    for i, r in enumerate(by_model[models[0]]):
        counts = {v: tuple(w.envelope_stable for w in by_model[v][i].wings) for v in models}
        traj = {v: tuple(w.trajectory_stable for w in by_model[v][i].wings) for v in models}
        if len(set(counts.values())) == 1 and len(set(traj.values())) == 1:
            continue
        w0 = by_model[models[0]][i].wings
        parts.append(
            f"{r.reading.id}: "
            + "; ".join(
                f"{model_name(v)} " + " / ".join(str(c) for c in counts[v]) + f" of {w0[0].envelope_points} envelope "
                "and " + " / ".join(str(c) for c in traj[v]) + f" of {w0[0].trajectory_points} reference points"
                for v in models
            )
        )
    names = " / ".join(w.wing for w in by_model[models[0]][0].wings)
    stable = {v: [r.reading.id for r in by_model[v] if r.stable_everywhere] for v in models}
    return (
        "Both models of the wing (table table2_readings_models): the stable points "
        f"({names}) differ for "
        + ("; ".join(parts) if parts else "no reading")
        + ". Stable everywhere: "
        + "; ".join(f"{model_name(v)}: {', '.join(stable[v]) or 'none'}" for v in models)
        + "."
    )


def readings_paragraphs(results: tuple[ReadingResult, ...], study, cfg, model: str = "derived M") -> tuple[str, ...]:
    """The section's text: the premise's failure factor, which readings are coherent, the most plausible one
    (``results`` of :func:`compute_readings` under the model named ``model``; ``study``, ``cfg`` as there)."""
    design = cfg.get("tuning", "design_scenario") or study.scenarios[0].name
    lin = hold_model(study.scenario(design))
    printed = next(r for r in results if r.reading.id == "printed")
    pf = premise_failure(
        lin.B, printed.reading.p, printed.reading.omega0, printed.reading.beta0, c0=cfg.get("study", "c0")
    )
    paras = [
        f"Table 2 as printed puts the loop gains c0 B beta0 of the {design} wing at rest at "
        + ", ".join(fmt(k, 3) for k in pf.k)
        + f" 1/s, while the exact loop is stable only for a per-axis gain "
        f"below k+ = {fmt(pf.upper_edge, 4)} 1/s at p = {printed.reading.p:g}, omega0 = {printed.reading.omega0:g}: "
        f"the unstated premise that omega0 is 'chosen conveniently' fails by a factor of "
        + " to ".join(fmt(f, 3) for f in (pf.factors[0], pf.factors[-1]))
        + ".",
    ]
    stable = [r.reading.id for r in results if r.stable_everywhere]
    coherent = [r.reading.id for r in results if r.coherent]
    at_q0 = [r.reading.id for r in results if r.stable_at_q0 and not r.stable_everywhere]
    paras.append(
        f"{len(results)} readings tested. Stable on every wing at every point evaluated: {', '.join(stable) or 'none'}"
        f"; consistent with the text as well: {', '.join(coherent) or 'none'}. Stable at q0 but not over the "
        f"envelope or along the reference: {', '.join(at_q0) or 'none'}. Every other reading is unstable at q0."
    )
    mp = next((r for r in results if r.reading.id == MOST_PLAUSIBLE), None)
    if mp is not None:
        w = mp.wings[0]
        paras.append(
            f"Most plausible: {mp.reading.title}. Its PD gains give every axis omega_n = {fmt(mp.pd_omega_n[0], 3)} "
            f"rad/s and zeta = {fmt(mp.pd_zeta[0], 3)} (4096 = 64^2, 89.6 = 2 x 0.7 x 64), and its loop gain "
            f"{fmt(abs(w.loop_gain_q0[0]), 4)} 1/s lies inside the window ({fmt(mp.window[0], 3)}, "
            f"{fmt(mp.window[1], 3)}); but a constant beta0 = 5000 M(q0) leaves the window as the inertia changes: "
            + "; ".join(
                f"{x.wing}: stable at {x.envelope_stable} of {x.envelope_points} envelope points and "
                f"{x.trajectory_stable} of {x.trajectory_points} reference points"
                for x in mp.wings
            )
            + f" ({model}). So even the most charitable reading does not make Table 2 coherent on the whole working "
            "range."
        )
    return tuple(paras)


def _sim_run(scen, res, entry, lab, bins) -> SimRun:
    t, q_lo, q_hi = envelope(res.t, res.q, bins)
    _, r_lo, r_hi = envelope(res.t, res.q_ref, bins)
    _, e_lo, e_hi = envelope(res.t, res.error, bins)
    _, u_lo, u_hi = envelope(res.t, res.tau, bins)
    r_mid = 0.5 * (r_lo + r_hi)
    names, units = tuple(scen.axis_names), axis_units(scen)
    return SimRun(scen.name, entry, lab, res.summary(), t, q_lo, q_hi, r_mid, e_lo, e_hi, u_lo, u_hi, names, units)


def compute(study, cfg, ctx, sections: dict | None = None, progress=None) -> Subsection:
    """The subsection: readings, tables, and the most plausible reading simulated beside Table 2 as printed.

    Parameters
    ----------
    study, cfg, ctx : as every section
    sections : dict, optional
        Sections already computed; the printed Table 2 run is reused from ``"simulations"`` when it is there.
    progress : object, optional
        Receives one ``stage(name)`` call per stage (the build's progress bar).
    """
    if progress is not None:
        progress.stage("Table 2 readings")
    results = compute_readings(study, cfg)
    own = {sc.variant for sc in study.scenarios}
    by_model = compute_readings_models(study, cfg)
    model = model_name(own.pop()) if len(own) == 1 else "each scenario's model"
    t1, t2 = readings_tables(results, model)
    paras = list(readings_paragraphs(results, study, cfg, model))
    paras.append(models_paragraph(by_model))
    tables = [t1, readings_models_table(by_model), t2]
    figs = []
    mp = next((r for r in results if r.reading.id == MOST_PLAUSIBLE), None)
    design = cfg.get("tuning", "design_scenario") or study.scenarios[0].name
    scen = study.scenario(design)
    printed_entry = cfg.get("theorem", "tunings")[0]
    if mp is not None and _simulated(study, cfg):
        duration = cfg.get("simulation", "duration")
        dur = scen.duration if duration is None else duration
        bins = cfg.get("simulation", "plot_points")
        sim_runs = (
            {}
            if sections is None or "simulations" not in sections
            else handoff(sections["simulations"], SimulationsData).runs
        )
        printed = sim_runs.get((scen.name, printed_entry))
        printed_saved = printed is not None  # its numbers are already saved with section 6's figure
        if printed is None:
            if progress is not None:
                progress.stage(f"Table 2 readings: {scen.name} {printed_entry} ({dur:g} s)")
            printed = _sim_run(
                scen, scen.run(printed_entry, duration=dur), printed_entry, scen.label(printed_entry), bins
            )
        if progress is not None:
            progress.stage(f"Table 2 readings: {scen.name} {MOST_PLAUSIBLE} ({dur:g} s)")
        res = scen.run(
            printed_entry, duration=dur, p=mp.reading.p, omega0=mp.reading.omega0, beta0=np.asarray(mp.reading.beta0)
        )
        entry = f"reading-{MOST_PLAUSIBLE}"
        unit = _sim_run(scen, res, entry, f"MP-ADRC, {mp.reading.title}", bins)
        rows = []
        for run in (printed, unit):
            m = run.metrics
            rows.append(
                (
                    run.entry,
                    run.label,
                    *m.rms_error,
                    *m.max_abs_error,
                    *m.control_noise,
                    m.saturation_fraction,
                    m.diverged,
                )
            )
        cols = ["entry", "controller"]
        for what in ("RMS error (rad)", "max |error| (rad)", "control noise (N m)"):
            cols += [f"{what} {a}" for a in ("alpha", "beta", "gamma")]
        cols += ["saturation fraction", "diverged"]
        tables.append(
            Table(
                "table2_readings_simulation",
                f"{scen.name} ({dur:g} s, Ts = {scen.Ts:g} s, {model_name(scen.variant)}, the scenario's "
                "reference, wind and noise): "
                "Table 2 as printed against the most plausible reading.",
                tuple(cols),
                tuple(rows),
            )
        )
        figs.append(
            FigureData(
                f"readings_sim_{scen.name}",
                f"{scen.name}, {unit.label}: angles against references, tracking errors and applied torques.",
                "sim_run",
                {"run": unit},
            )
        )
        both = {printed_entry: printed, entry: unit}
        refs = {"runs": {printed_entry: f"sim_{scen.name}_{printed_entry}", entry: f"readings_sim_{scen.name}"}}
        for signal in ("error", "tau"):
            figs.append(
                FigureData(
                    f"readings_sim_{scen.name}_compare_{signal}",
                    f"{scen.name}: {'tracking errors' if signal == 'error' else 'applied torques'} of Table 2 "
                    "as printed "
                    f"({printed_entry}) beside the most plausible reading ({entry}), overlaid (min/max envelopes).",
                    "sim_compare",
                    {"runs": both, "signal": signal},
                    data_refs=refs if printed_saved else {},
                )
            )
        su, sp = unit.metrics, printed.metrics
        paras.append(
            f"Simulated on {scen.name} ({dur:g} s, {model_name(scen.variant)}): as printed, worst-axis RMS error "
            f"{fmt(max(sp.rms_error), 3)} rad "
            f"with the torque saturated {100 * sp.saturation_fraction:.0f} % of the time; read as a unit-gain "
            f"design, {fmt(max(su.rms_error), 3)} rad (axes {', '.join(fmt(x, 3) for x in su.rms_error)}) and "
            f"{100 * su.saturation_fraction:.0f} % saturated" + (", diverged" if su.diverged else "") + ". "
            f"Metrics start after {fmt(su.transient_s, 3)} s; a run shorter than the start-up transient (quick "
            "mode) is dominated by it."
        )
    return Subsection(
        "readings", TITLE, tuple(paras), tuple(tables), tuple(figs), data={"results": results, "by_model": by_model}
    )


def _simulated(study, cfg) -> bool:
    """Whether :func:`compute` simulates the most plausible reading (Table 2's first tuning is an entry of a
    modified-plant type, MP-ADRC, in the design scenario)."""
    design = cfg.get("tuning", "design_scenario") or study.scenarios[0].name
    printed_entry = cfg.get("theorem", "tunings")[0]
    return controller_type(study.scenario(design).controllers.get(printed_entry, {}).get("type", "pd")).modified_plant


def plan(study, cfg) -> WorkUnits:
    """The readings; when simulated, the printed run (unless section 6 has it) and the most plausible one, with
    their figure and two comparison figures."""
    if not _simulated(study, cfg):
        return WorkUnits("readings", 1, 0)
    reused = cfg.get("theorem", "tunings")[0] in sim_entries(cfg)
    return WorkUnits("readings", 2 + (0 if reused else 1), 3)
