"""Plot functions return their artists, draw on the given axes, never show."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from mpadrc import plotting  # noqa: E402
from mpadrc.linear import eso_frequency_response, verdict  # noqa: E402


def test_plots_return_artists_on_given_axes():
    v = verdict(np.array([[1400.0, 10.0], [20.0, 1300.0]]), 80.0, 3e4, 5000.0)
    fig = Figure()
    ax = fig.add_subplot()
    art = plotting.gershgorin_plot(v.theorem, ax)
    assert len(art["rows"]) == 2 and len(art["columns"]) == 2 and art["rows"][0].axes is ax
    ax2 = fig.add_subplot(2, 1, 2)
    art = plotting.poles_plot(v, ax2)
    assert set(art) >= {"exact_loop", "eq54", "eq57", "exact"}
    np.testing.assert_allclose(art["exact_loop"].get_xdata(), v.exact.poles.real)
    art = plotting.eso_bode_plot(eso_frequency_response(3e4))
    assert art["H_mag"].get_ydata()[0] == np.abs(eso_frequency_response(3e4).H[0])


def test_linear_package_does_not_import_matplotlib():
    """No module under mpadrc/linear imports matplotlib (python-control itself does, so the
    check reads the sources rather than sys.modules)."""
    import ast
    import pathlib

    import mpadrc.linear

    root = pathlib.Path(mpadrc.linear.__file__).parent
    files = sorted(root.glob("*.py"))
    assert len(files) >= 8
    for f in files:
        for node in ast.walk(ast.parse(f.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            assert not any(n.split(".")[0] == "matplotlib" for n in names), f
