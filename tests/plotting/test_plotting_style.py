"""The shared plotting conventions: pyplot's current figure when no ax is given (so notebooks show figures),
symmetric-log decade labels that never overlap, one label per group of root-locus crossings, plain-text log
labels, and the colour cycle's pairing of colour and line style."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

from types import SimpleNamespace  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from mpadrc import plotting  # noqa: E402
from mpadrc.linear import theorem1, verdict  # noqa: E402
from mpadrc.plotting.base import group_crossings, label_crossings, symlog  # noqa: E402
from mpadrc.plotting.style import LINESTYLES, OKABE_ITO, UnicodeLogFormatter, finish, line_style  # noqa: E402

B = np.array([[1200.0, 150.0, -80.0], [90.0, 1500.0, 60.0], [-40.0, 70.0, 30000.0]])


def test_no_ax_draws_on_pyplots_current_figure() -> None:
    plt.close("all")
    fig = plt.figure()
    p = plotting.gershgorin_plot(theorem1(B, 80.0, 3e4, 5000.0))
    assert p.figure is fig and p.axes[0] in fig.axes and p["rows"][0].axes is p.axes[0]
    p2 = plotting.poles_plot(verdict(B, 80.0, 3e4, 5000.0))  # same current axes, as plt.plot would
    assert p2.figure is fig
    plt.close("all")


def test_one_plotting_convention() -> None:
    """Every figure function the package exports is named ``<thing>_plot`` (the earlier names are gone)."""
    for old in (
        "gershgorin",
        "poles",
        "eso_bode",
        "plot_result",
        "plot_comparison",
        "plot_distributions",
        "plot_stability_region",
    ):
        assert not hasattr(plotting, old)
    drawers = [
        n for n in plotting.__all__ if callable(getattr(plotting, n)) and not isinstance(getattr(plotting, n), type)
    ]
    assert all(n.endswith("_plot") for n in drawers), drawers  # the figure files are their modules'


def test_gershgorin_discs_visible_when_one_eigenvalue_dominates() -> None:
    """Notebook 02's B at beta0 = 5000: centres 6e6..1.5e8, radii ~1e6: on symmetric-log axes every disc is
    either at least 3 pt wide or also drawn as a point marker at its centre (and at least one is a real disc)."""
    fig = Figure(figsize=(5, 4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    p = plotting.gershgorin_plot(theorem1(B, 80.0, 3e4, 5000.0), ax)
    assert p["scale"] == "symlog"
    fig.canvas.draw()
    points = {(float(m.get_xdata()[0]), float(m.get_ydata()[0])) for m in p["points"]}
    wide = 0
    for patch in p["rows"] + p["columns"]:
        width_pt = patch.get_window_extent().width * 72.0 / fig.dpi
        centre = tuple(float(v) for v in 0.5 * (patch.get_xy().min(axis=0) + patch.get_xy().max(axis=0)))
        assert width_pt >= 3.0 or any(np.allclose(centre, q, rtol=1e-9) for q in points), width_pt
        wide += width_pt >= 3.0
    assert wide >= 2


@pytest.mark.parametrize("width_in", [3.0, 4.5, 8.0])
def test_symlog_labels_never_overlap(width_in: float) -> None:
    fig = Figure(figsize=(width_in, 3))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.plot([-1.5e8, 2e6], [-1e5, 1e5], "o")
    symlog(ax, "both")
    finish(fig)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    for labels in (ax.get_xticklabels(), ax.get_yticklabels()):
        boxes = [t.get_window_extent(r) for t in labels if t.get_text() and t.get_visible()]
        assert len(boxes) >= 2
        for a, b in zip(boxes, boxes[1:], strict=False):
            assert not a.overlaps(b), (width_in, [t.get_text() for t in labels])


def test_log_labels_are_plain_text() -> None:
    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.loglog([1e-3, 1e5], [1e-3, 1e5])
    finish(fig)
    fig.canvas.draw()
    assert isinstance(ax.xaxis.get_major_formatter(), UnicodeLogFormatter)
    texts = [t.get_text() for t in ax.get_xticklabels() if t.get_text()]
    assert "10⁵" in texts and "10⁻³" in texts and not any("$" in t for t in texts)


def test_crossings_at_nearly_the_same_value_share_one_label() -> None:
    c = [
        SimpleNamespace(value=v, omega=w, direction=d)
        for v, w, d in [
            (0.0262, 80.4, -1),
            (0.0266, 80.6, -1),
            (0.0270, 80.5, -1),
            (0.75, 1.72e4, 1),
            (18.7, 1.72e4, 1),
            (19.0, 1.72e4, 1),
        ]
    ]
    groups = group_crossings(c)
    assert [[len(e) for e in g] for g in groups] == [[3], [1, 2]]
    fig = Figure()
    ax = fig.add_subplot()
    ax.plot([-10, 10], [-2e4, 2e4])
    labels = label_crossings(ax, c, "beta0")
    assert len(labels) == 2 and "(3×)" in labels[0].get_text()


def test_every_colour_has_its_own_line_style() -> None:
    styles = [line_style(k) for k in range(len(OKABE_ITO))]
    assert len({s["color"] for s in styles}) == len({str(s["ls"]) for s in styles}) == len(LINESTYLES)


def test_campaign_figures_are_written(quick_study, tmp_path) -> None:
    """``save_campaign_figures`` and the report's distributions drawer, on one sample of the quick campaign."""
    from mpadrc.campaign import run_campaign
    from mpadrc.plotting.campaign import save_campaign_figures
    from mpadrc.plotting.report import FIGURES

    res = run_campaign(quick_study, workers=0, runs=1)
    files = save_campaign_figures(res, tmp_path)
    grids = {g.controller for g in res.summary.groups.values() if g.gains}
    assert [p.name for p in files] == ["distributions.png", *(f"stability-{e}.png" for e in grids)]
    assert all(p.stat().st_size > 0 for p in files)
    fig = FIGURES["campaign_distributions"]({"result": res})
    from mpadrc.campaign.records import axes_of
    from mpadrc.plotting.campaign import default_metrics

    metrics = default_metrics(axes_of(res.records))
    assert metrics == ("rms_error.alpha", "rms_error.beta", "rms_error.gamma", "control_noise.beta")
    assert isinstance(fig, Figure) and len(fig.axes) == len(metrics)  # one panel per metric
