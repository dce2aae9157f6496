"""``compute_study``: every section of a study, computed from library calls into a frozen :class:`StudyResults`.

Sections, in order: 1 plant, 2 ESO, 3 Theorem 1 (with, for the paper study, subsection 3.1 what
Table 2 most likely meant: computed after the simulations, whose printed Table 2 run it reuses, and before the
claims, which cite it), 4 exact loop, 5 frequency domain, 6 simulations, 7 linear vs nonlinear, 8 the paper's
claims, 9 robustness campaign, 10 the design space.  With ``[tuning] propose``, the workbench's own tuning
(:mod:`mpadrc.linear.proposal`) is computed first and analysed and simulated beside the study's entries.

What the sections share is typed: the :class:`~mpadrc.report.results.StudyContext` computed first (the proposal,
the symbolic Appendix A comparison running beside), and what a section hands a later one is a frozen dataclass of
its module in ``SectionResult.data`` (read through :func:`~mpadrc.report.results.handoff`).

:func:`plan_stages` gives the build's progress plan before any work: every section's work units and figures,
from the study alone, so that the progress bar's total is fixed from its first tick.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import datetime as _dt
import multiprocessing
import os
import platform
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from mpadrc.errors import InputError
from mpadrc.report.extension import ReportExtension, study_extension
from mpadrc.report.results import StudyContext, StudyResults, WorkUnits
from mpadrc.report.sections import (
    campaign,
    closed_loop,
    design_space,
    eso,
    frequency,
    plant_model,
    simulations,
    theorem,
    validation,
)
from mpadrc.report.sections.common import PROPOSAL, Tuning, tunings
from mpadrc.report.study import ReportStudy

__all__ = ["compute_study", "git_commit", "plan_stages", "StagePlan"]


def _prefetch_pool() -> concurrent.futures.ProcessPoolExecutor | None:
    """One forked helper process for the work that runs beside the sections (None without fork or a 2nd CPU)."""
    if "fork" not in multiprocessing.get_all_start_methods() or (os.cpu_count() or 1) < 2:
        return None
    from mpadrc._procs import child_init  # ignores SIGINT, dies with this process however it dies

    return concurrent.futures.ProcessPoolExecutor(
        1, mp_context=multiprocessing.get_context("fork"), initializer=child_init, initargs=(os.getpid(),)
    )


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
        out = subprocess.run(
            ["git", "rev-parse", "--show-toplevel"], cwd=p.parent, capture_output=True, text=True, timeout=10
        )
    except (OSError, subprocess.SubprocessError):
        return str(p)
    if out.returncode != 0 or not out.stdout.strip():
        return str(p)
    try:
        return str(p.relative_to(Path(out.stdout.strip()).resolve()))
    except ValueError:
        return str(p)


@dataclass(frozen=True)
class StagePlan:
    """The progress plan of one build, in the order :func:`compute_study` runs: each part's work units (progress
    stages) and the figures it hands the writer (one stage each), known before any work starts."""

    parts: tuple[WorkUnits, ...]

    @property
    def stages(self) -> int:
        """Compute stages."""
        return sum(p.stages for p in self.parts)

    @property
    def figures(self) -> int:
        return sum(p.figures for p in self.parts)

    @property
    def total(self) -> int:
        """Every stage of the build: computing, then drawing each figure."""
        return self.stages + self.figures

    def part(self, key: str) -> WorkUnits:
        for p in self.parts:
            if p.key == key:
                return p
        raise KeyError(f"no part {key!r} in the plan; has {[p.key for p in self.parts]}")


def plan_stages(study: ReportStudy, quick: bool) -> StagePlan:
    """The build's plan of stages (see :class:`StagePlan`), from ``study`` alone (with ``[quick]`` when ``quick``).

    Each section module's ``plan(study, cfg)`` states its own share beside its ``compute``.
    """
    cfg = study.config(quick)
    ext = _extension(study, cfg)
    parts = [
        WorkUnits("proposal", 1 if cfg.get("tuning", "propose") else 0, 0),
        eso.plan(study, cfg),
        theorem.plan(study, cfg),
        closed_loop.plan(study, cfg),
        frequency.plan(study, cfg),
        simulations.plan(study, cfg),
        validation.plan(study, cfg),
        (ext.plant or plant_model).plan(study, cfg),
    ]
    parts += [sec.plan(study, cfg) for _, sec in ext.theorem_subsections + ext.sections]
    parts += [campaign.plan(study, cfg), design_space.plan(study, cfg, quick)]
    return StagePlan(tuple(parts))


def _extension(study: ReportStudy, cfg) -> ReportExtension:
    """The study's extension (:func:`mpadrc.report.extension.study_extension`), or an empty one."""
    return study_extension(study, cfg)


def propose(study: ReportStudy, cfg) -> dict[str, Any]:
    """The workbench's own tuning (:func:`mpadrc.linear.proposal.propose_tuning`) on the design scenario's plant at
    the hold points ``q0`` with its hold axis at each value of ``[tuning] points_hold`` (``(0, x, 0)`` for
    a 3-axis plant held along its second axis), sampled at that scenario's Ts."""
    from mpadrc.linear import as_linearization
    from mpadrc.linear.proposal import propose_tuning
    from mpadrc.report.sections.common import effort_units, hold_model, hold_points, hold_values

    name = cfg.get("tuning", "design_scenario") or study.scenarios[0].name
    scen = study.scenario(name)
    models = [hold_model(scen, q) for q in hold_points(scen, hold_values(scen, cfg.get("tuning", "points_hold")))]
    try:
        prop = propose_tuning(
            [as_linearization(m) for m in models],
            Ts=scen.Ts,
            gain_margin=cfg.get("tuning", "gain_margin"),
            noise_limit=cfg.get("tuning", "noise_limit"),
            units=effort_units(scen),
        )
    except InputError as exc:
        raise InputError(
            f"[tuning] propose: {exc} (scenario {name!r}, Ts = {scen.Ts:g} s); set propose = false to leave the "
            "workbench proposal out"
        ) from None
    tun = Tuning(
        PROPOSAL,
        f"MP-ADRC, workbench proposal (designed on {name}{study_extension(study, cfg).wording.proposal_note})",
        float(prop.p),
        float(prop.omega0),
        tuple(float(x) for x in prop.beta0),
    )
    return {"proposal": prop, "proposal_tuning": tun, "proposal_scenario": name}


def compute_study(study: ReportStudy, quick: bool = False, progress: Any = None) -> StudyResults:
    """Compute every section of ``study`` (with ``[quick]`` applied when ``quick``).

    Parameters
    ----------
    study : ReportStudy
        A validated study (:func:`mpadrc.report.load_report_study`).
    quick : bool
        Use the ``[quick]`` sizes (tests, CI).
    progress : object, optional
        Receives one ``stage(name)`` call per stage (the build's progress bar).
    """
    pool = _prefetch_pool() if _extension(study, study.config(quick)).prefetch is not None else None
    try:
        res = _compute(study, quick, progress, pool)
    except BaseException:  # failed or interrupted: nobody will collect the helper's work, do not wait for it
        if pool is not None:
            _stop(pool)
        raise
    if pool is not None:
        pool.shutdown()
    return res


def _stop(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """Shut ``pool`` down without waiting, and kill its worker processes (only those: the caller's are its own)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            p.kill()
    for p in procs:
        with contextlib.suppress(OSError, ValueError, AttributeError, AssertionError):
            p.join(3.0)


def _compute(study: ReportStudy, quick: bool, progress: Any, pool) -> StudyResults:
    from mpadrc import __version__

    cfg = study.config(quick)
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    out: dict[str, Any] = {}

    def run(key: str, fn, *args) -> None:
        t = time.perf_counter()
        out[key] = fn(*args)
        timings[key] = time.perf_counter() - t

    ext = _extension(study, cfg)
    # the extension's own work (the paper study: the symbolic Appendix A comparison, seconds) runs beside
    ctx = StudyContext(
        extension=ext, prefetched=pool.submit(ext.prefetch) if pool is not None and ext.prefetch else None
    )
    if cfg.get("tuning", "propose"):
        if progress is not None:
            progress.stage("workbench tuning proposal")
        t = time.perf_counter()
        ctx = dataclasses.replace(ctx, **propose(study, cfg))
        timings["proposal"] = time.perf_counter() - t
        listed = {tun.omega0 for s in study.scenarios for tun in tunings(s, cfg, StudyContext())}
        if ctx.proposal_tuning.omega0 in listed and progress is not None:  # the plan counted a figure of its own
            progress.stage(f"ESO: the proposal's omega0 = {ctx.proposal_tuning.omega0:g} has its figure already")
    if progress is not None:
        progress.stage("ESO: H(s), c0")
    run("eso", eso.compute, study, cfg, ctx, progress)
    run("theorem", theorem.compute, study, cfg, ctx, progress)
    run("closed_loop", closed_loop.compute, study, cfg, ctx, progress)
    run("frequency", frequency.compute, study, cfg, ctx, progress)
    run("simulations", simulations.compute, study, cfg, ctx, progress)
    has_validation = bool(cfg.get("validation", "enabled"))
    if has_validation:
        run("validation", validation.compute, study, cfg, ctx, progress)
    if progress is not None:
        progress.stage(ext.plant_stage if ext.plant is not None else "plant: the model over its working range")
    run("plant", (ext.plant or plant_model).compute, study, cfg, ctx, progress)
    subs = []
    for key, sec in ext.theorem_subsections:  # after the simulations, whose runs they may reuse
        run(key, sec.compute, study, cfg, ctx, out, progress)
        subs.append(out.pop(key))
    if subs:
        out["theorem"] = dataclasses.replace(out["theorem"], subsections=tuple(subs))
    order = ["plant", "eso", "theorem", "closed_loop", "frequency", "simulations"]
    order += ["validation"] if has_validation else []
    for key, sec in ext.sections:
        if progress is not None:
            progress.stage(key)
        run(key, sec.compute, study, cfg, ctx, out, progress)
        order.append(key)
    if cfg.get("campaign", "file"):
        run("campaign", campaign.compute, study, cfg, ctx, progress)
        order.append("campaign")
    # the design space against Ts (issue 13): proposals per rate, validated by the exact sampled loop and a
    # nonlinear run; numbered after the others
    run("design_space", design_space.compute, study, cfg, ctx, progress, len(order) + 1, quick)
    order.append("design_space")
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
        "scenarios": {
            s.name: {"source": s.source, "description": s.description, "assumptions": list(s.assumptions)}
            for s in study.scenarios
        },
    }
    sections = tuple(out[k] for k in order)
    if not ext.numbered:  # numbered in order (a study that cites its own numbers keeps them)
        sections = tuple(dataclasses.replace(s, number=i + 1) for i, s in enumerate(sections))
    return StudyResults(title=study.title, meta=MappingProxyType(meta), sections=sections)
