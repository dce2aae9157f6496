"""``compute_study``: every section of a study, computed from library calls into a frozen :class:`StudyResults`.

Sections follow the issue's order: 1 plant, 2 ESO, 3 Theorem 1, 4 exact loop, 5 frequency domain, 6
simulations, 7 linear vs nonlinear, 8 the paper's claims, 9 robustness campaign.  Sections whose library modules
are not installed (5 and 7 need :mod:`mpadrc.linear.frequency` / :mod:`mpadrc.sim.validation`, 9 needs
:mod:`mpadrc.campaign`) are left out and listed in ``meta["not_included"]``; nothing is stubbed.
"""

from __future__ import annotations

import datetime as _dt
import importlib.util
import platform
import subprocess
import time
from pathlib import Path
from types import MappingProxyType
from typing import Any

from mpadrc.report.results import StudyResults
from mpadrc.report.sections import claims, closed_loop, eso, plant, simulations, theorem
from mpadrc.report.study import Study

__all__ = ["compute_study", "git_commit", "n_stages", "optional_sections"]

#: Optional sections and the modules they need.
_OPTIONAL: dict[str, tuple[str, ...]] = {
    "5. Frequency domain": ("mpadrc.linear.frequency", "mpadrc.linear.margins"),
    "7. Linear against nonlinear": ("mpadrc.sim.validation",),
    "9. Robustness campaign": ("mpadrc.campaign",),
}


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


def n_stages(study: Study, quick: bool) -> int:
    """How many progress stages :func:`compute_study` reports (for the progress bar's total)."""
    cfg = study.config(quick)
    n_s = len(study.scenarios)
    return (2 + n_s * len(cfg.get("theorem", "tunings")) + n_s + n_s * len(cfg.get("simulation", "controllers")) + 1)


def compute_study(study: Study, quick: bool = False, progress: Any = None) -> StudyResults:
    """Compute every section of ``study`` (with ``[quick]`` applied when ``quick``).

    Parameters
    ----------
    study : Study
        A validated study (:func:`mpadrc.report.load_study`).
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

    if progress is not None:
        progress.stage("plant: Table 1, derived model, Appendix A (symbolic)")
    run("plant", plant.compute, study, cfg, progress)
    if progress is not None:
        progress.stage("ESO: H(s), c0")
    run("eso", eso.compute, study, cfg, progress)
    run("theorem", theorem.compute, study, cfg, progress)
    run("closed_loop", closed_loop.compute, study, cfg, progress)
    run("simulations", simulations.compute, study, cfg, progress)
    if progress is not None:
        progress.stage("claims")
    run("claims", claims.compute, study, cfg, out, progress)
    avail = optional_sections()
    meta = {
        "package": "mpadrc",
        "version": __version__,
        "git_commit": git_commit(study.path),
        "study_file": study.path,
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
    order = ("plant", "eso", "theorem", "closed_loop", "simulations", "claims")
    return StudyResults(title=study.title, meta=MappingProxyType(meta), sections=tuple(out[k] for k in order))
