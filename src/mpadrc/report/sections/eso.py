"""Section 2, the ESO: H(s) = omega0^3/(s+omega0)^3 (Eq. 48), its error 1 - H (Eq. 47) and c0 = |H(j omega)|
(Eq. 49) for the omega0 of the analysed tunings (the paper's Table 2: 3e4 rad/s)."""

from __future__ import annotations

import numpy as np

from mpadrc.linear import eso_frequency_response
from mpadrc.linear.eso import c0_from_omega
from mpadrc.report.results import FigureData, SectionResult, Table, WorkUnits
from mpadrc.report.sections.common import tuning, tunings

__all__ = ["compute", "plan"]


def compute(study, cfg, ctx, progress=None) -> SectionResult:
    omegas = sorted({t.omega0 for s in study.scenarios for t in tunings(s, cfg, ctx)})
    lo, hi = cfg.get("eso", "omega_range")
    n = cfg.get("eso", "n_omega")
    figs, rows = [], []
    lag_deg: dict[float, float] = {}  # phase of H at omega = omega0, per omega0
    ref_hz = sorted(
        {float(f) for s in study.scenarios for f in np.atleast_1d(getattr(s.reference, "frequency_hz", ()))}
    )
    ps = sorted({t.p for s in study.scenarios for t in tunings(s, cfg, ctx)})
    for w0 in omegas:
        fr = eso_frequency_response(w0, np.geomspace(lo * w0, hi * w0, n))
        figs.append(
            FigureData(
                f"eso_bode_{w0:g}",
                f"Bode plot of H(j omega) (Eq. 48) and 1 - H (Eq. 47) for omega0 = {w0:g} rad/s.",
                "eso_bode",
                {"result": fr},
            )
        )
        marks = [(f"reference {f:g} Hz", 2 * np.pi * f) for f in ref_hz] + [(f"p = {p:g} rad/s", p) for p in ps]
        marks += [("omega0 / 10", w0 / 10), ("omega0", w0), ("10 omega0", 10 * w0)]
        at = eso_frequency_response(w0, np.array([m[1] for m in marks]))
        for (name, w), H, E in zip(marks, at.H, at.E, strict=True):
            phase = float(np.degrees(np.angle(H)))
            rows.append((w0, name, float(w), c0_from_omega(float(w), w0), phase, float(abs(E))))
            if name == "omega0":
                lag_deg.setdefault(w0, phase)
    table = Table(
        "eso_c0",
        "c0 = |H(j omega)| (Eq. 49), the phase of H and |1 - H| at the frequencies that matter.",
        ("omega0 (rad/s)", "frequency", "omega (rad/s)", "c0 = |H|", "phase H (deg)", "|1 - H|"),
        tuple(rows),
        note="c0 = (1 + (omega/omega0)^2)^(-3/2) (mpadrc.linear.eso.c0_from_omega).",
    )
    w_first = omegas[0]  # the smallest omega0
    paras = (
        "The paper replaces the ESO's transfer H(s) by a constant gain c0 = |H(j omega)| in (0, 1] (Eq. 49-53). "
        + band_sentence(ref_hz, omegas)
        + f"; but H has a phase lag that reaches {lag_deg[w_first]:.0f} deg at omega0 = {w_first:g} rad/s, and the "
        "approximation c0 = const drops exactly that lag (Section 4 sets each form of P(s) against the exact loop).",
    )
    return SectionResult(2, "eso", "The ESO", paras, (table,), tuple(figs))


def band_sentence(ref_hz, omegas) -> str:
    """What c0 is over the reference band, computed: ``1 - c0`` (Eq. 49, :func:`mpadrc.linear.eso.c0_from_omega`) at
    the highest reference frequency and the smallest omega0 (its largest value over the band and the tunings, c0
    falling with omega / omega0); for a reference without frequencies (constant), c0 = H(0) = 1."""
    if not ref_hz:
        return "The reference is constant, so c0 = H(0) = 1 exactly"
    f = max(ref_hz)
    gap = 1.0 - c0_from_omega(2 * np.pi * f, min(omegas))
    return (
        f"Over the reference band (up to {f:g} Hz) c0 is 1 to within {gap:.2g} (1 - c0 at {f:g} Hz and "
        f"omega0 = {min(omegas):g} rad/s)"
    )


def plan(study, cfg) -> WorkUnits:
    """One stage (counted by :func:`mpadrc.report.compute_study`); a Bode figure per distinct omega0 of the listed
    tunings, one more for the proposal's (:func:`mpadrc.report.compute_study` ticks its place when the proposal
    shares an omega0)."""
    listed = {tuning(s, e).omega0 for s in study.scenarios for e in cfg.get("theorem", "tunings")}
    return WorkUnits("eso", 1, len(listed) + (1 if cfg.get("tuning", "propose") else 0))
