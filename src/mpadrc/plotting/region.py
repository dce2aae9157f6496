"""The stability region K of the loop gain with the eigenvalues and Gershgorin discs of B beta0 (log-polar).

Draws a :class:`mpadrc.linear.region.RegionPicture` (computed by :func:`mpadrc.linear.region.region_picture`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["region_plot", "region_panels", "log_polar"]


def log_polar(z, r_min: float) -> tuple[np.ndarray, np.ndarray]:
    """``lambda -> log10(|lambda| / r_min) (cos arg, sin arg)`` (points with ``|lambda| < r_min`` go to 0)."""
    z = np.asarray(z, dtype=complex)
    rho = np.log10(np.maximum(np.abs(z), r_min) / r_min)
    ang = np.angle(z)
    return rho * np.cos(ang), rho * np.sin(ang)


def region_plot(result, ax=None):
    """Draw K (shaded), its boundary, the eigenvalues (x) and the Gershgorin discs (rows solid, columns dashed)
    of ``B beta0`` on a log-polar plane.

    Parameters
    ----------
    result : RegionPicture
        From :func:`mpadrc.linear.region.region_picture`.
    ax : matplotlib Axes, optional
        Where to draw; default: the current axes of pyplot's current figure.

    Returns
    -------
    Axes
    """
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.gca()
    r0 = result.r_min
    R, TH = np.meshgrid(result.grid_r, result.grid_theta, indexing="ij")
    X, Y = log_polar(R * np.exp(1j * TH), r0)
    ax.contourf(X, Y, result.grid_inside.astype(float), levels=[0.5, 1.5], colors=["#cfe8cf"])
    bx, by = log_polar(result.boundary, r0)
    ax.plot(bx, by, color="tab:green", lw=0.8, label="boundary of K (D-decomposition)")
    t = np.linspace(0, 2 * np.pi, 361)
    for centers, radii, ls, name in (
        (result.row_centers, result.row_radii, "-", "row discs"),
        (result.col_centers, result.col_radii, "--", "column discs"),
    ):
        for k, (c, r) in enumerate(zip(centers, radii, strict=True)):
            dx, dy = log_polar(c + r * np.exp(1j * t), r0)
            ax.plot(dx, dy, ls, color="tab:blue", lw=0.9, label=name if k == 0 else None)
    ex, ey = log_polar(result.eigenvalues, r0)
    ax.plot(ex, ey, "x", color="tab:red", ms=8, mew=2, label="eig(B beta0)")
    top = np.log10(result.r_max / r0)
    for dec in range(1, int(top) + 1):
        ax.add_patch(
            __import__("matplotlib.patches", fromlist=["Circle"]).Circle((0, 0), dec, fill=False, lw=0.3, color="0.7")
        )
        ax.text(dec * 0.707, dec * 0.707, f"{r0 * 10**dec:.3g}", fontsize=6, color="0.45")
    ax.set_aspect("equal")
    ax.set_xlim(-top, top)
    ax.set_ylim(-top, top)
    ax.set_xticks([])
    ax.set_yticks([])
    win = ", ".join(f"({a:.3g}, {b:.3g})" for a, b in result.real_window)
    verdict = (
        f"eigenvalues in K: {'yes' if result.eigenvalues_in_region else 'NO'}; discs in K: "
        f"{'yes' if result.discs_in_region else 'no'}"
    )
    ax.set_title(f"{result.label}\nreal window {win} rad/s\n{verdict}", fontsize=7)
    ax.set_xlabel("log-polar: radius log10(|lambda| / r_min), circles = decades (rad/s)", fontsize=7)
    ax.legend(fontsize=6, loc="lower left")
    return ax


def region_panels(data: Mapping[str, Any], fig=None):
    """Report figure kind ``"region_panels"``: one :func:`region_plot` per picture in ``data["pictures"]``, on
    ``fig`` (default: a new plain Figure)."""
    from matplotlib.figure import Figure

    pics = list(data["pictures"])
    fig = fig if fig is not None else Figure(figsize=(5.2 * len(pics), 5.4), layout="constrained")
    axs = np.atleast_1d(fig.subplots(1, len(pics)))
    for ax, pic in zip(axs, pics, strict=True):
        region_plot(pic, ax)
    return fig


def _register() -> None:
    from mpadrc.plotting.report import FIGURES

    FIGURES["region_panels"] = region_panels


_register()
