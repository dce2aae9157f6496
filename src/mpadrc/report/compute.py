"""``compute_study``: every section of a study, computed from library calls into a frozen :class:`StudyResults`.

Sections, in order: 1 plant, 2 ESO, 3 Theorem 1 (with, for the paper study, subsection 3.1 what
Table 2 most likely meant: computed after the simulations, whose printed Table 2 run it reuses, and before the
claims, which cite it), 4 exact loop, 5 frequency domain, 6 simulations, 7 linear vs nonlinear, 8 the paper's
claims, 9 robustness campaign.  Sections whose library modules
are not installed (7 needs :mod:`mpadrc.sim.validation`, 9 needs :mod:`mpadrc.campaign`) are left out and
listed in ``meta["not_included"]``; nothing is stubbed.  With ``[tuning] propose``, the workbench's own tuning
(:mod:`mpadrc.linear.proposal`) is computed first and analysed and simulated beside the study's entries.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import datetime as _dt
import importlib.util
import multiprocessing
import os
import platform
import subprocess
import time
from pathlib import Path
from types import MappingProxyType
from typing import Any

from mpadrc.plants.derivation import appendix_findings
from mpadrc.report.results import StudyResults
from mpadrc.report.sections import (
    campaign,
    claims,
    closed_loop,
    design_space,
    eso,
    frequency,
    plant,
    plant_model,
    readings,
    simulations,
    theorem,
    validation,
)
from mpadrc.report.sections.common import PROPOSAL, Tuning
from mpadrc.report.study import ReportStudy

__all__ = ["compute_study", "git_commit", "n_stages", "optional_sections"]

#: Optional sections and the modules they need.
_OPTIONAL: dict[str, tuple[str, ...]] = {
    "7. Linear against nonlinear": ("mpadrc.sim.validation",),
}


def _prefetch_pool() -> concurrent.futures.ProcessPoolExecutor | None:
    if "fork" not in multiprocessing.get_all_start_methods() or (os.cpu_count() or 1) < 2:
        return None
    from mpadrc._procs import child_init  # ignores SIGINT, dies with this process however it dies

    return concurrent.futures.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork"),
                                                  initializer=child_init, initargs=(os.getpid(),))


def optional_sections() -> dict[str, bool]:
    """Which optional sections the installed library supports."""
    return {name: all(importlib.util.find_spec(m) is not None for m in mods) for name, mods in _OPTIONAL.items()}


def git_commit(path: str | Path | None = None) -> str | None:
    """``git rev-parse HEAD`` of the repository holding ``path`` (None without git or outside a repository)."""
    cwd = Path(path).resolve().parent if path else Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def display_path(path: str | Path) -> str:
    """``path`` relative to the top of its git checkout when it lies in one (machine-independent), else absolute."""
    p = Path(path).resolve()
    try:
        out = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=p.parent, capture_output=True,
                             text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return str(p)
    if out.returncode != 0 or not out.stdout.strip():
        return str(p)
    try:
        return str(p.relative_to(Path(out.stdout.strip()).resolve()))
    except ValueError:
        return str(p)


def n_stages(study: ReportStudy, quick: bool) -> int:
    """How many progress stages :func:`compute_study` reports (for the progress bar's total)."""
    cfg = study.config(quick)
    n_s = len(study.scenarios)
    prop = 1 if cfg.get("tuning", "propose") else 0
    n_t = len(cfg.get("theorem", "tunings")) + prop
    n_val = (len(cfg.get("validation", "wings")) if cfg.get("validation", "plant") == "wings"
             else n_s * len(cfg.get("validation", "hold_beta_deg")))
    camp = (1 if cfg.get("campaign", "file") else 0) + (n_val if cfg.get("validation", "enabled") else 0)
    claims = 1 if cfg.get("study", "paper") else 0
    n_read = 2 * claims  # subsection 3.1, the Table 2 readings (paper study): the sweeps, the most plausible run
    n_design = len(design_space.SETTINGS["quick" if quick else "full"]["Ts"])  # one stage per sample time
    return (1 + claims + prop + n_s * n_t + n_s + n_s + n_s * (len(cfg.get("simulation", "controllers")) + prop)
            + 1 + camp + n_read + n_design)


def propose(study: ReportStudy, cfg) -> dict[str, Any]:
    """The workbench's own tuning (:func:`mpadrc.linear.proposal.propose_tuning`) on the design scenario's plant at
    the hold points ``q0`` with its second axis at each angle of ``[tuning] points_beta_deg`` (the wing: ``(0, beta,
    0)``), sampled at that scenario's Ts."""
    import numpy as np

    from mpadrc.linear import as_linearization
    from mpadrc.linear.proposal import propose_tuning
    from mpadrc.report.sections.common import hold_model, hold_points

    name = cfg.get("tuning", "design_scenario") or study.scenarios[0].name
    scen = study.scenario(name)
    models = [hold_model(scen, q) for q in hold_points(scen, np.deg2rad(cfg.get("tuning", "points_beta_deg")))]
    prop = propose_tuning([as_linearization(m) for m in models], Ts=scen.Ts,
                          gain_margin=cfg.get("tuning", "gain_margin"), noise_limit=cfg.get("tuning", "noise_limit"))
    tun = Tuning(PROPOSAL, f"MP-ADRC, workbench proposal (designed on {name}; not the paper's)", float(prop.p),
                 float(prop.omega0), tuple(float(x) for x in prop.beta0))
    return {"proposal": prop, "proposal_tuning": tun, "proposal_scenario": name}


def compute_study(study: ReportStudy, quick: bool = False, progress: Any = None) -> StudyResults:
    """Compute every section of ``study`` (with ``[quick]`` applied when ``quick``).

    Parameters
    ----------
    study : ReportStudy
        A validated study (:func:`mpadrc.report.load_report_study`).
    quick : bool
        Use the ``[quick]`` sizes (tests, CI).
    progress : Progress, optional
        Receives one ``stage(name)`` call per stage.
    """
    from mpadrc import __version__

    cfg = study.config(quick)
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    out: dict[str, Any] = {}

    def run(key: str, fn, *args) -> None:
        t = time.perf_counter()
        out[key] = fn(*args)
        timings[key] = time.perf_counter() - t

    ctx: dict[str, Any] = {}
    paper = bool(cfg.get("study", "paper"))
    pool = _prefetch_pool() if paper else None
    if pool is not None:  # the symbolic Appendix A comparison (sympy, seconds) runs beside the numerics
        ctx["appendix_findings"] = pool.submit(appendix_findings)
    if cfg.get("tuning", "propose"):
        if progress is not None:
            progress.stage("workbench tuning proposal")
        t = time.perf_counter()
        ctx.update(propose(study, cfg))
        timings["proposal"] = time.perf_counter() - t
    if progress is not None:
        progress.stage("ESO: H(s), c0")
    run("eso", eso.compute, study, cfg, ctx, progress)
    run("theorem", theorem.compute, study, cfg, ctx, progress)
    run("closed_loop", closed_loop.compute, study, cfg, ctx, progress)
    run("frequency", frequency.compute, study, cfg, ctx, progress)
    run("simulations", simulations.compute, study, cfg, ctx, progress)
    has_validation = cfg.get("validation", "enabled") and optional_sections()["7. Linear against nonlinear"]
    if has_validation:
        run("validation", validation.compute, study, cfg, ctx, progress)
    if progress is not None:
        progress.stage("plant: Table 1, derived model, Appendix A (symbolic)" if paper else
                       "plant: the model over its working range")
    try:
        run("plant", plant.compute if paper else plant_model.compute, study, cfg, ctx, progress)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    if paper:  # the paper's Table 2 readings (subsection 3.1) and claims: only the paper study has them
        run("readings", readings.compute, study, cfg, ctx, out, progress)
        out["theorem"] = dataclasses.replace(out["theorem"], subsections=(out.pop("readings"),))
        if progress is not None:
            progress.stage("claims")
        run("claims", claims.compute, study, cfg, ctx, out, progress)
    order = ["plant", "eso", "theorem", "closed_loop", "frequency", "simulations"]
    order += ["validation"] if has_validation else []
    order += ["claims"] if paper else []
    if cfg.get("campaign", "file"):
        run("campaign", campaign.compute, study, cfg, ctx, progress)
        order.append("campaign")
    # the design space against Ts (issue 13): proposals per rate, validated by the exact sampled loop and a
    # nonlinear run; numbered after the others
    run("design_space", design_space.compute, study, cfg, ctx, progress, len(order) + 1, quick)
    order.append("design_space")
    avail = optional_sections()
    meta = {
        "package": "mpadrc",
        "version": __version__,
        "git_commit": git_commit(study.path),
        "study_file": display_path(study.path),
        "study_text": study.text,
        "quick": quick,
        "config": cfg.as_dict(),
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "python": platform.python_version(),
        "machine": f"{platform.machine()} {platform.system()} {platform.release()}",
        "compute_s": time.perf_counter() - t0,
        "section_s": timings,
        "not_included": [name for name, ok in avail.items() if not ok],
        "scenarios": {s.name: {"source": s.source, "description": s.description, "assumptions": list(s.assumptions)}
                      for s in study.scenarios},
    }
    sections = tuple(out[k] for k in order)
    if not paper:  # numbered in order, titles without the paper's wing
        sections = tuple(dataclasses.replace(s, number=i + 1, title=s.title.replace(" for the wing", ""))
                         for i, s in enumerate(sections))
    return StudyResults(title=study.title, meta=MappingProxyType(meta), sections=sections)
