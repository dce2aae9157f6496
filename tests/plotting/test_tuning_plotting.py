"""Figures of the tuning / frequency / validation results return their artists and never show."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from mpadrc import plotting  # noqa: E402
from mpadrc.controllers import mp_adrc  # noqa: E402
from mpadrc.linear import (  # noqa: E402
    actuator_margins,
    as_linearization,
    gain_locus,
    loop_frequency_response,
    paper_error_maps,
    stability_map,
    stability_window,
    window_sweep,
)


def test_every_plot_returns_artists():
    B = [[1000.0]]
    P = as_linearization(B)
    rl = gain_locus(B, parameter="beta0", values=np.geomspace(1e-3, 100.0, 15), p=80.0, omega0=3e4, max_refine=1)
    out = plotting.gain_locus_plot(rl, ax=Figure().add_subplot())
    assert len(out["branches"]) == 8 and len(out["crossings"]) == 2 * len(rl.crossings) > 0
    m = stability_map(B, b_values=np.geomspace(1e-3, 100.0, 8), parameter="omega0", values=[1e4, 3e4, 1e5], p=80.0)
    out = plotting.stability_map_plot(m, ax=Figure().add_subplot())
    assert "mesh" in out and "boundary" in out and "theorem" in out
    w = stability_window(B, 80.0, 3e4, Ts=1e-5, n_grid=41)
    assert plotting.stability_window_plot(w, ax=Figure().add_subplot())["bands_sampled"]
    sw = window_sweep(B, p=80.0, values=[1e4, 3e4], parameter="omega0", n_grid=41)
    assert plotting.window_sweep_plot(sw, ax=Figure().add_subplot())["continuous"]
    om = np.geomspace(1.0, 1e6, 50)
    c = mp_adrc(80.0, 3e4, 0.3, n=1)
    fr = loop_frequency_response(P, c, omega=om)
    assert plotting.sigma_plot([fr["torque_from_noise"], fr["error_from_reference"]], ax=Figure().add_subplot())[
        "lines"
    ]
    assert plotting.frequency_map_plot(fr["error_from_reference"], ax=Figure().subplots(2, 1))["magnitude"]
    pe = paper_error_maps(B, 80.0, 3e4, 0.3, omega=om)
    assert len(plotting.error_map_plot(pe, ax=Figure().subplots(1, 2), exact_ss=fr)["reference"]) == 3
    am = actuator_margins(P, c, mu_points=10)
    assert plotting.margins_plot(am, ax=Figure().subplots(1, 2))["loops"]
