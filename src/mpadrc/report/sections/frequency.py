"""Section 5, the frequency domain: the paper's error map (Eq. 58-60) exact against approximated, the
singular values of the noise-to-torque map for MP-ADRC, the standard ADRC and the PD at each tau_d, and the
stability margins at the actuators, and the computational delay each loop tolerates at the scenario's Ts.

Library: :func:`mpadrc.linear.frequency.paper_error_maps`, :func:`~mpadrc.linear.frequency.loop_frequency_response`
(state space, batched solves) and :func:`mpadrc.linear.margins.actuator_margins` (loop-at-a-time gain/phase
margins and the multiloop disk margin, Seiler et al. 2020), :func:`mpadrc.linear.sampled.delay_margin_summary`
(the sampled loop's delay margin in samples, scanned by :func:`mpadrc.linear.max_stable_delay`, and the
continuous common delay margin).  A frequency response of an unstable loop is not a steady-state gain: such
rows are marked.
"""

from __future__ import annotations

import math

import numpy as np

from mpadrc.controllers import controller_type, mp_adrc
from mpadrc.linear import as_linearization
from mpadrc.linear.frequency import loop_frequency_response, paper_error_maps
from mpadrc.linear.margins import actuator_margins, broken_loop, margin_omega
from mpadrc.linear.sampled import delay_margin_summary, sampled_loop
from mpadrc.plants.units import gain_unit
from mpadrc.report.results import FigureData, SectionResult, Table, WorkUnits, fmt
from mpadrc.report.sections.common import axis_units, effort_name, effort_units, hold_model, tunings

__all__ = ["compute", "plan"]

#: the delay-margin table's budget: delay-line states scanned (beyond, the continuous margin less one sample is
#: the labelled estimate) and grid points of the scan
DELAY_STATES = 96
DELAY_GRID = 21


def _gain_unit(scen) -> str:
    """The unit of a noise-to-effort gain on the scenario's plant (:func:`mpadrc.plants.units.gain_unit`)."""
    return gain_unit(axis_units(scen))


def _delay_row(scen_name: str, name: str, plant, ctrl, Ts: float) -> tuple:
    """One row of the delay table: how much computational delay the sampled loop at ``Ts`` tolerates."""
    m = delay_margin_summary(plant, ctrl, Ts=Ts, n_grid=DELAY_GRID, max_states=DELAY_STATES)
    cont = m["continuous_s"]
    if m["scanned"]:
        d = m["delay_max_samples"]
        below = m["below"]
        if d is None:
            how = "the undelayed sampled loop is not stable"
        else:
            how = f"scanned to {m['d_hi']:.3g} samples" + (" (stable on all of it)" if m["reaches_d_hi"] else "")
            how += f"; proved {below['status']} at {m['d_below']:.4g} samples" if below else ""
            if len(m["transitions"]) > 1:
                how += f"; {len(m['transitions'])} transitions"
    else:
        d = m["estimate_samples"]
        how = "estimate: continuous margin less one sample (not scanned: a long delay line)"
    return (scen_name, name, Ts, cont, d, None if d is None else d * Ts, how)


def _sampled_margin_row(scen_name: str, name: str, plant, ctrl, Ts: float) -> tuple:
    """One row of the sampled margins table: the sampled loop's proved status and its worst margins."""
    from mpadrc.linear.sampled_frequency import sampled_broken_loop, sampled_margins

    status = sampled_loop(plant, ctrl, Ts=Ts).stability.status
    if status != "holds":
        return (scen_name, name, Ts, status, None, None, None, None)
    ms = sampled_margins(sampled_broken_loop(plant, ctrl, Ts=Ts))
    return (
        scen_name,
        name,
        Ts,
        status,
        min(m.gain_margin_upper for m in ms),
        max(m.gain_margin_lower for m in ms),
        min(m.phase_margin_deg for m in ms),
        min(m.delay_margin_samples for m in ms),
    )


def _loop_sigma_figure(scen, plant, ctrls: dict) -> FigureData:
    """The MP-ADRC loops broken at the plant input: singular values of the continuous ``L(j w)`` beside the sampled
    ``L(e^(j w Ts))`` at the scenario's Ts (hold inside), up to Nyquist (dotted)."""
    from mpadrc.linear.margins import broken_loop
    from mpadrc.linear.sampled_frequency import sampled_broken_loop

    maps, stable = {}, {}
    nyquist = math.pi / scen.Ts
    for name, ctrl in ctrls.items():
        sbl = sampled_broken_loop(plant, ctrl, Ts=scen.Ts)
        ms = sbl.frequency_map(sbl.default_omega(400))
        mc = broken_loop(plant, ctrl).frequency_map(ms.omega)
        ok = bool(sampled_loop(plant, ctrl, Ts=scen.Ts).stability.holds)
        maps[f"{name}, continuous"], stable[f"{name}, continuous"] = _drawn(mc), ok
        maps[f"{name}, sampled"], stable[f"{name}, sampled"] = _drawn(ms), ok
    return FigureData(
        f"loop_sigma_{scen.name}",
        f"The MP-ADRC loops at q0, {scen.name} plant, broken at the plant input: singular values of the continuous "
        f"L(jw) beside the sampled L(e^(jw Ts)) at Ts = {scen.Ts:g} s (ZOH plant and controller), up to the Nyquist "
        f"frequency pi/Ts = {nyquist:.4g} rad/s (dotted); dashed: the sampled loop is not proved stable.",
        "sigma_maps",
        {
            "maps": maps,
            "stable": stable,
            "nyquist": nyquist,
            "title": "loop at the plant input: σmax (thick), σmin (thin)",
            "ylabel": "singular values of L",
        },
    )


def _drawn(fm) -> dict:
    """What the figures draw of a FrequencyMap: its label, frequencies and singular values (not the responses)."""
    return {"label": fm.label, "omega": fm.omega, "sigma": fm.sigma}


def _at(fm, w: float) -> float:
    return float(np.linalg.svd(fm.at(w), compute_uv=False)[0])


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    lo, hi = cfg.get("frequency", "omega_range")
    omega = np.geomspace(lo, hi, cfg.get("frequency", "n_omega"))
    c0 = cfg.get("study", "c0")
    marks = [float(w) for w in cfg.get("frequency", "marks_hz")]
    err_rows, noise_rows, margin_rows, sampled_rows, delay_rows, figs = [], [], [], [], [], []
    summary: dict = {}
    for scen in study.scenarios:
        if progress is not None:
            progress.stage(f"frequency domain: {scen.name}")
        lin = hold_model(scen)
        plant = as_linearization(lin)
        maps = {}
        ctrls = {}
        for tun in tunings(scen, cfg, ctx):
            pm = paper_error_maps(lin.B, tun.p, tun.omega0, tun.beta0_value, omega=omega, A1=lin.A1, A0=lin.A0, c0=c0)
            maps[tun.entry] = pm
            for form, fm in pm.reference.items():
                err_rows.append(
                    (scen.name, tun.entry, form, *[_at(fm, 2 * math.pi * f) for f in marks], fm.peak, fm.peak_omega)
                )
            ctrls[tun.entry] = mp_adrc(tun.p, tun.omega0, tun.beta0_value, n=scen.n)
        seen = set()
        for entry in cfg.get("simulation", "controllers"):
            if not controller_type(scen.controllers[entry]["type"]).modified_plant:
                # one row per linear loop: entries that differ only in label or in the PD's feed-forward model
                # (outside the linear loop, e.g. pd-exact-model beside pd-1e-4) are the same loop
                loop = repr(
                    sorted(
                        (k, str(v))
                        for k, v in scen.controllers[entry].items()
                        if k not in ("label", "feedforward_params")
                    )
                )
                if loop not in seen:
                    seen.add(loop)
                    ctrls[entry] = scen.controller(entry)
        figs.append(
            FigureData(
                f"error_maps_{scen.name}",
                f"Largest singular value of the error map E/X* (Eq. 58-60) at q0, {scen.name} "
                "plant: exact (H(s)) against Eq. (58) with P of Eq. (54) and the printed Eq. (60), for each tuning.",
                "error_maps",
                {"maps": {k: {f: _drawn(fm) for f, fm in v.reference.items()} for k, v in maps.items()}},
            )
        )
        responses = {}
        for name, ctrl in ctrls.items():
            fr = loop_frequency_response(plant, ctrl, omega=omega, label=name)
            responses[name] = _drawn(fr["torque_from_noise"])
            tn = fr["torque_from_noise"]
            noise_rows.append(
                (
                    scen.name,
                    name,
                    fr.stable,
                    tn.peak,
                    tn.peak_omega,
                    *[_at(tn, 2 * math.pi * f) for f in cfg.get("frequency", "noise_hz")],
                )
            )
            summary[(scen.name, name)] = {"stable": fr.stable, "noise_peak": tn.peak}
            if cfg.get("frequency", "margins"):
                wm = margin_omega(broken_loop(plant, ctrl).closed(), n_points=cfg.get("frequency", "margin_points"))
                mg = actuator_margins(plant, ctrl, omega=wm, mu_points=cfg.get("frequency", "mu_points"))
                s = mg.summary()
                loops = s["loops"]
                margin_rows.append(
                    (
                        scen.name,
                        name,
                        mg.stable,
                        min(lp["gain_margin_upper"] for lp in loops),
                        max(lp["gain_margin_lower"] for lp in loops),
                        min(lp["phase_margin_deg"] for lp in loops),
                        min(lp["delay_margin_s"] for lp in loops),
                        s["multiloop_disk_alpha"],
                        s["multiloop_disk_gain"][0],
                        s["multiloop_disk_gain"][1],
                        s["multiloop_disk_phase_deg"],
                    )
                )
                summary[(scen.name, name)]["disk_alpha"] = s["multiloop_disk_alpha"]
            if cfg.get("frequency", "margins"):
                sampled_rows.append(_sampled_margin_row(scen.name, name, plant, ctrl, scen.Ts))
            delay_rows.append(_delay_row(scen.name, name, plant, ctrl, scen.Ts))
            summary[(scen.name, name)]["delay_margin_samples"] = delay_rows[-1][4]
        figs.append(_loop_sigma_figure(scen, plant, {t.entry: ctrls[t.entry] for t in tunings(scen, cfg, ctx)}))
        word = effort_name(scen)
        figs.append(
            FigureData(
                f"noise_to_torque_{scen.name}",
                f"Singular values of the noise-to-{word} map (measurement noise to "
                f"commanded {word}) at q0, {scen.name} plant, for every controller (dashed: the loop is unstable, the "
                "curve is not a steady-state gain).",
                "sigma_maps",
                {
                    "maps": responses,
                    "stable": {k: summary[(scen.name, k)]["stable"] for k in responses},
                    "title": f"noise to {word}: σmax (thick), σmin (thin); dashed: unstable loop",
                    "ylabel": f"singular values ({_gain_unit(scen)})",
                },
            )
        )
    cols = ["scenario", "tuning", "form"] + [f"sigma_max at {f:g} Hz" for f in marks] + ["peak", "peak omega (rad/s)"]
    t_err = Table(
        "frequency_error_maps",
        "The error map E/X* (Eq. 58-60) at q0: largest singular value at the "
        "reference frequencies and its peak, exact against the paper's approximations.",
        tuple(cols),
        tuple(err_rows),
        note=f"c0 = {c0:g} in the approximations; exact = H(s) of Eq. (48).",
    )
    unit, _ = effort_units(study.scenarios[0])
    gain_unit = _gain_unit(study.scenarios[0])
    ncols = ["scenario", "controller", "loop stable", f"peak sigma_max ({gain_unit})", "at omega (rad/s)"] + [
        f"sigma_max at {f:g} Hz" for f in cfg.get("frequency", "noise_hz")
    ]
    t_noise = Table(
        "frequency_noise_to_torque",
        f"Noise-to-{effort_name(study.scenarios[0])} gain (commanded {effort_name(study.scenarios[0])} per "
        f"{unit if '/' not in unit else 'unit'} of measurement noise) at q0.",
        tuple(ncols),
        tuple(noise_rows),
    )
    tables = [t_err, t_noise]
    if margin_rows:
        tables.append(
            Table(
                "frequency_margins",
                "Stability margins at the actuators at q0 (loop broken at the plant input): worst "
                "loop-at-a-time gain margins (upper, lower), phase and delay margins, and the multiloop disk margin "
                "(alpha, its gain range and phase).",
                (
                    "scenario",
                    "controller",
                    "stable",
                    "GM upper",
                    "GM lower",
                    "PM (deg)",
                    "delay margin (s)",
                    "disk alpha",
                    "disk gain low",
                    "disk gain high",
                    "disk phase (deg)",
                ),
                tuple(margin_rows),
                note="Margins of an unstable nominal loop are meaningless (column 'stable').",
            )
        )
    if sampled_rows:
        tables.append(
            Table(
                "frequency_margins_sampled",
                "Stability margins of the sampled loop at the scenario's Ts (ZOH plant, ZOH controller, loop broken "
                "at the plant input, evaluated up to the Nyquist frequency pi/Ts through the bilinear map): "
                "the proved verdict of the sampled loop, the worst loop-at-a-time gain margins (upper, lower), "
                "phase margin and the delay margin in whole samples, beside the continuous ones above.",
                (
                    "scenario",
                    "controller",
                    "Ts (s)",
                    "sampled loop",
                    "GM upper",
                    "GM lower",
                    "PM (deg)",
                    "delay margin (samples)",
                ),
                tuple(sampled_rows),
                note="mpadrc.linear.sampled_frequency.sampled_margins; margins only for a loop proved stable.",
            )
        )
    if delay_rows:
        tables.append(
            Table(
                "frequency_delay",
                "Computational delay each loop tolerates at q0 and the scenario's Ts (the output computed from the "
                "sample at t_k applied from t_k + d Ts on, the controller's ESO fed its own output): the largest d "
                "with the sampled loop stable, in samples and s, beside the continuous loop's common delay margin "
                "(one delay on every actuator).",
                (
                    "scenario",
                    "controller",
                    "Ts (s)",
                    "continuous delay margin (s)",
                    "max stable delay (samples)",
                    "max stable delay (s)",
                    "how",
                ),
                tuple(delay_rows),
                note="The sampled margin is a floating-point scan (spectral radius < 1), its verdict proved at a "
                "point just below the edge; as Ts -> 0 it tends to the continuous margin less one sample (the hold "
                "and the controller's ZOH discretization lag half a sample each). Empty: the loop is unstable "
                "without delay.",
            )
        )
    paras = []
    for scen in study.scenarios:
        parts = [
            f"{k}: {fmt(v['noise_peak'], 3)}{'' if v['stable'] else ' (unstable loop)'}"
            for (sn, k), v in summary.items()
            if sn == scen.name
        ]
        paras.append(
            f"{scen.name}, peak noise-to-{effort_name(scen)} gain ({_gain_unit(scen)}): " + "; ".join(parts) + "."
        )
    return SectionResult(
        5, "frequency", "Frequency domain", tuple(paras), tuple(tables), tuple(figs), data={"summary": summary}
    )


def plan(study, cfg) -> WorkUnits:
    """One stage per scenario; error-map, loop and noise-to-torque figures per scenario."""
    return WorkUnits("frequency", len(study.scenarios), 3 * len(study.scenarios))
