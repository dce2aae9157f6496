"""region_plot: draws on the given axes or on pyplot's current figure, with the boundary, the discs and the
eigenvalues placed where the log-polar map puts them."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mpadrc.linear import stability_region  # noqa: E402
from mpadrc.linear.region import region_picture
from mpadrc.plotting import region_plot  # noqa: E402
from mpadrc.plotting.region import log_polar, region_panels  # noqa: E402


def test_region_plot_current_figure_and_positions():
    K = np.diag([1352.1, 1406.6, 34913.6]) * 5000.0
    pic = region_picture(K, stability_region(80.0, 3e4), "Table 2")
    assert not pic.eigenvalues_in_region and not pic.discs_in_region
    assert pic.r_min <= 40.6 and pic.r_max >= 1.7e8  # 40 rad/s and 1.7e8 rad/s on one picture
    plt.figure()
    ax = region_plot(pic)
    assert ax is plt.gca()
    x, y = log_polar(pic.eigenvalues, pic.r_min)
    pts = np.concatenate([ln.get_xydata() for ln in ax.get_lines() if ln.get_marker() == "x"])
    assert np.allclose(np.sort(pts[:, 0]), np.sort(x)) and np.allclose(pts[:, 1], 0.0, atol=1e-12)
    assert np.allclose(y, 0.0, atol=1e-12)
    # the membership map agrees with the region
    i, j = 40, 60
    z = pic.grid_r[i] * np.exp(1j * pic.grid_theta[j])
    assert bool(pic.grid_inside[i, j]) == bool(stability_region(80.0, 3e4).contains(z)[0])
    plt.close("all")


def test_region_panels_report_kind():
    from mpadrc.plotting.report import FIGURES

    assert FIGURES["region_panels"] is region_panels
    K1 = np.diag([1000.0, 2000.0])
    pics = [
        region_picture(K1, stability_region(80.0, 3e4), "a"),
        region_picture(K1 * 100, stability_region(80.0, 3e5), "b"),
    ]
    fig = region_panels({"pictures": pics})
    assert len(fig.axes) == 2
