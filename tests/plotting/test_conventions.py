"""The ecosystem's conventions: ``ax=`` on every plot function, and no public name that python-control uses for
something else."""

from __future__ import annotations

import importlib
import inspect

import matplotlib

matplotlib.use("Agg")

import control  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from _packages import documented_modules, module_names  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import mpadrc  # noqa: E402
import mpadrc.linear  # noqa: E402
import mpadrc.plotting.interactive  # noqa: E402
from mpadrc import plotting  # noqa: E402
from mpadrc.controllers import mp_adrc  # noqa: E402
from mpadrc.errors import InputError  # noqa: E402
from mpadrc.linear import loop_frequency_response  # noqa: E402

#: Plot functions whose grid of panels follows the result and carries a suptitle: they take ``fig=`` (their
#: docstrings say why).
TAKES_FIG = {"result_plot", "distributions_plot"}


def _plot_functions() -> dict[str, object]:
    """Every public ``*_plot``: the package's and those of its documented submodules (``tests/_packages.py``)."""
    out = {name: getattr(plotting, name) for name in plotting.__all__ if name.endswith("_plot")}
    for module in documented_modules():
        if module.startswith("mpadrc.plotting."):
            mod = importlib.import_module(module)
            out |= {name: getattr(mod, name) for name in module_names(module) if name.endswith("_plot")}
    return out


def test_the_plot_functions_are_found():
    found = _plot_functions()
    assert {"result_plot", "region_plot", "validation_plot"} <= set(found) and len(found) > 15


@pytest.mark.parametrize("name", sorted(_plot_functions()))
def test_every_plot_function_takes_ax_none(name):
    fn = _plot_functions()[name]
    params = inspect.signature(fn).parameters
    where = "fig" if name in TAKES_FIG else "ax"
    assert where in params and params[where].default is None, f"{name} must take {where}=None"
    if name in TAKES_FIG:
        assert "ax" not in params
        assert "A figure, not axes" in (fn.__doc__ or ""), f"{name} must say why it takes fig="


@pytest.mark.parametrize(
    "module", [mpadrc, mpadrc.linear, plotting, mpadrc.plotting.interactive], ids=lambda m: m.__name__
)
def test_no_public_name_means_something_else_in_python_control(module):
    clash = sorted(set(module.__all__) & set(dir(control)) - {"__version__"})
    assert clash == []


@pytest.fixture
def fmap():
    return loop_frequency_response([[1000.0]], mp_adrc(80.0, 3e4, 0.3, n=1), omega=np.geomspace(1.0, 1e6, 30))[
        "error_from_reference"
    ]


def test_a_two_panel_plot_draws_on_the_given_pair(fmap):
    fig = Figure()
    pair = fig.subplots(2, 1, sharex=True)
    out = plotting.frequency_map_plot(fmap, ax=tuple(pair))
    assert out.axes == tuple(pair) and out.figure is fig
    np.testing.assert_array_equal(out["magnitude"][0].get_ydata(), np.abs(np.asarray(fmap.response)[:, 0, 0]))


def test_a_two_panel_plot_without_ax_uses_pyplots_current_figure(fmap):
    plt.close("all")
    try:
        out = plotting.frequency_map_plot(fmap)
        assert out.figure is plt.gcf() and len(out.figure.axes) == 2
        busy = plt.gcf()
        again = plotting.frequency_map_plot(fmap)  # the current figure holds axes: a new one
        assert again.figure is not busy and len(busy.axes) == 2
    finally:
        plt.close("all")


def test_comparison_plot_takes_one_axes_per_plant_axis():
    class Run:  # the attributes comparison_plot reads
        axis_names = ("a", "b")
        t = np.linspace(0.0, 1.0, 5)
        error = np.zeros((5, 2))

    axs = Figure().subplots(1, 2)
    out = plotting.comparison_plot({"run": Run()}, ax=axs)
    assert out.axes == tuple(axs)
    with pytest.raises(InputError, match="2 axes"):
        plotting.comparison_plot({"run": Run()}, ax=Figure().subplots(1, 3))
