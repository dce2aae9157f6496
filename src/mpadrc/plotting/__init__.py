"""Figures.  The only package that imports matplotlib.

One convention (python-control's ``root_locus_plot``, see :mod:`mpadrc.plotting.base`): ``<thing>_plot(result,
ax=None, ...)`` draws on the given axes, or on pyplot's current figure when none is given (so ``plt.show()`` and
Jupyter display it), and returns a :class:`Plot` holding the figure, its axes and the artists by name (it reads
like the dict of artists earlier versions returned; ``.figure`` is the Figure).  Every figure has one look
(:mod:`mpadrc.plotting.style`: font sizes, line widths, a colour-blind- and greyscale-safe cycle).  The report's
figures (:mod:`mpadrc.plotting.report`: ``FIGURES[kind](data, fig=None)``, ``draw``) draw on plain figures,
never pyplot; they are the report's plumbing and are not exported here.
"""

from mpadrc.plotting.base import Plot
from mpadrc.plotting.campaign import campaign_stability_plot, distributions_plot, save_campaign_figures
from mpadrc.plotting.frequency import (
    bode_plot,
    error_map_plot,
    margins_plot,
    sigma_plot,
    stability_validation_plot,
    step_validation_plot,
    validation_plot,
)
from mpadrc.plotting.linear import eso_bode_plot, gershgorin_plot, poles_plot
from mpadrc.plotting.region import region_plot
from mpadrc.plotting.sim import comparison_plot, result_plot, save_result_figure
from mpadrc.plotting.style import OKABE_ITO
from mpadrc.plotting.tuning import root_locus_plot, stability_map_plot, stability_window_plot, window_sweep_plot

__all__ = [
    "OKABE_ITO",
    "Plot",
    "bode_plot",
    "campaign_stability_plot",
    "comparison_plot",
    "distributions_plot",
    "error_map_plot",
    "eso_bode_plot",
    "gershgorin_plot",
    "margins_plot",
    "poles_plot",
    "region_plot",
    "result_plot",
    "root_locus_plot",
    "save_campaign_figures",
    "save_result_figure",
    "sigma_plot",
    "stability_map_plot",
    "stability_validation_plot",
    "stability_window_plot",
    "step_validation_plot",
    "validation_plot",
    "window_sweep_plot",
]
