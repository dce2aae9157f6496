"""Figures.  The only package that imports matplotlib.

One convention (python-control's ``root_locus_plot``, see :mod:`mpadrc.plotting.base`): ``<thing>_plot(result,
ax=None, ...)`` draws on the given axes (one Axes, or a tuple of them for a figure of a fixed number of panels),
or on pyplot's current figure when none is given (so ``plt.show()`` and Jupyter display it), and returns a
:class:`Plot` holding the figure, its axes and the artists by name (it reads as the mapping of its artists;
``.figure`` is the Figure).  ``result_plot`` and ``distributions_plot`` take ``fig=`` instead: their grid of
panels follows the result and carries a suptitle (their docstrings say so).  Every figure has one look
(:mod:`mpadrc.plotting.style`: font sizes, line widths, a colour-blind- and greyscale-safe cycle).  The report's
figures (:mod:`mpadrc.plotting.report`: ``FIGURES[kind](data, fig=None)``, ``draw``) draw on plain figures,
never pyplot; they are the report's plumbing and are not exported here.

Public in their module: the figures of the linear-versus-nonlinear checks of :mod:`mpadrc.sim.validation`
(``validation_plot``, ``step_validation_plot``, ``stability_validation_plot``: :mod:`mpadrc.plotting.frequency`).
The figure files of ``mpadrc simulate`` and ``mpadrc sweep`` (``save_result_figure`` in :mod:`mpadrc.plotting.sim`,
``save_campaign_figures`` in :mod:`mpadrc.plotting.campaign`) and the palette ``OKABE_ITO``
(:mod:`mpadrc.plotting.style`) are the commands' and the style's plumbing.
"""

from mpadrc.plotting.base import Plot
from mpadrc.plotting.campaign import campaign_stability_plot, distributions_plot
from mpadrc.plotting.frequency import error_map_plot, frequency_map_plot, margins_plot, sigma_plot
from mpadrc.plotting.linear import eso_bode_plot, gershgorin_plot, poles_plot
from mpadrc.plotting.region import region_plot
from mpadrc.plotting.sim import comparison_plot, result_plot
from mpadrc.plotting.tuning import gain_locus_plot, stability_map_plot, stability_window_plot, window_sweep_plot

__all__ = [
    "Plot",
    "campaign_stability_plot",
    "comparison_plot",
    "distributions_plot",
    "error_map_plot",
    "eso_bode_plot",
    "frequency_map_plot",
    "gain_locus_plot",
    "gershgorin_plot",
    "margins_plot",
    "poles_plot",
    "region_plot",
    "result_plot",
    "sigma_plot",
    "stability_map_plot",
    "stability_window_plot",
    "window_sweep_plot",
]
