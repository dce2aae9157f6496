"""What a study of one's own may hold, found by a new user's review: a full-matrix beta0 (as ``tune --propose``
decouples), a scenario without ``transient_s``, and an extension module beside the study file."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mpadrc.errors import ConfigError
from mpadrc.report import ReportExtension, load_report_study
from mpadrc.report.extension import load_extension
from mpadrc.report.sections import common, design_space
from mpadrc.sim.engine import default_transient


def test_a_full_matrix_beta0_is_a_matrix_tuning():
    """A non-diagonal beta0 stays a matrix (a tuple of rows: the tuning is frozen and hashable); a diagonal one
    is its diagonal; the analysis gets the (n, n) array and the caption shows the matrix."""
    full = [[37.19, 2.48], [2.48, 1.023]]
    b = common._plain(full)
    assert b == ((37.19, 2.48), (2.48, 1.023))
    t = common.Tuning("mp", "mp", 20.0, 400.0, b)
    np.testing.assert_array_equal(t.beta0_value, np.array(full))
    assert hash(t) == hash(dataclasses.replace(t))
    assert "37.19" in common.beta0_text(t.beta0) and "diag" not in common.beta0_text(t.beta0)
    assert common._plain([[3.0, 0.0], [0.0, 4.0]]) == (3.0, 4.0)


def test_the_stability_window_figure_marks_a_matrix_by_its_diagonal():
    import matplotlib

    matplotlib.use("Agg")
    from mpadrc.linear import stability_window
    from mpadrc.plotting import report as pr

    w = stability_window([[1.0]], 20.0, 400.0, scan=(1e-2, 1e4))
    fig = pr.stability_window({"windows": {0.0: w}, "marks": {"mp": ((37.19, 2.48), (2.48, 1.023))}})
    xs = sorted(float(line.get_xdata()[0]) for line in fig.axes[0].lines if line.get_linestyle() == ":")
    assert xs == [1.023, 37.19]


def test_a_scenario_without_transient_s_takes_the_engines_default():
    st = load_report_study("two-link-arm")
    scen = dataclasses.replace(st.scenarios[0], transient_s=None)
    st2 = dataclasses.replace(st, scenarios=(scen,))
    got = design_space.settings(st2, st2.config(True), True)
    ref = design_space.settings(
        dataclasses.replace(st, scenarios=(dataclasses.replace(scen, transient_s=default_transient(scen.duration)),)),
        st.config(True),
        True,
    )
    assert got == ref and got["transient_s"] <= 0.5 * got["duration"]


def test_an_extension_beside_the_study_file_is_found(tmp_path):
    (tmp_path / "my_ext_beside.py").write_text(
        "from mpadrc.report import ReportExtension\nEXTENSION = ReportExtension(plant_stage='mine')\n"
    )
    ext = load_extension("my_ext_beside", tmp_path)
    assert isinstance(ext, ReportExtension) and ext.plant_stage == "mine"
    import sys

    assert str(tmp_path) not in sys.path  # searched, not left on the path
    with pytest.raises(ConfigError, match=r"^\[study\] extension: cannot import 'no_such_ext' \(installed, or beside"):
        load_extension("no_such_ext", tmp_path)
    (tmp_path / "not_one.py").write_text("EXTENSION = 3\n")
    with pytest.raises(ConfigError, match=r"has no EXTENSION"):
        load_extension("not_one", tmp_path)


def test_the_architecture_pages_extension_example_runs(tmp_path):
    """The example of docs/architecture.md, written beside a study file, loads and computes its section."""
    import re
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[2] / "docs" / "architecture.md").read_text(encoding="utf-8")
    code = re.search(r"```python\n(# my_ext\.py.*?)```", doc, re.S).group(1)
    (tmp_path / "my_ext.py").write_text(code)
    ext = load_extension("my_ext", tmp_path)
    ((key, sec),) = ext.sections
    st = load_report_study("two-link-arm")
    cfg = st.config(True)
    assert sec.plan(st, cfg).key == key == "notes"
    res = sec.compute(st, cfg, None, {"plant": None, "eso": None}, None)
    assert res.key == "notes" and res.paragraphs == ("1 scenario(s), sections before this one: plant, eso.",)
