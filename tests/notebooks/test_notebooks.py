"""Every notebook under notebooks/ runs top to bottom in quick mode (MPADRC_QUICK=1) with Jupyter's inline
backend, as JupyterLab runs it; a failing cell fails, and every cell that draws (calls ``plotting.`` or a
``*_plot`` / figure function) must leave an image (``image/png``) in its outputs.

Notebooks are stored without outputs, hold no logic of their own (they call the library) and keep every input
a user would change in their first code cell: no later cell assigns the plant or the gains."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "notebooks").glob("*.ipynb"))
#: names of the inputs a user changes (plant, gains, sample time): assigned in the first code cell only
INPUTS = ("B", "A1", "A0", "p", "omega0", "beta0", "Ts")
_DRAWS = re.compile(r"plotting\.\w+\(|\w+_plot\(|appendix_difference\(|dash\.figure\s*$", re.M)


def _assigned_inputs(source: str) -> list[str]:
    """Input names (:data:`INPUTS`) that ``source`` assigns (plain, tuple or augmented assignment, ``for``)."""
    tree = ast.parse("\n".join(line for line in source.splitlines() if not line.lstrip().startswith(("%", "!"))))
    names = []
    for node in ast.walk(tree):
        targets = []
        if isinstance(node, ast.Assign):
            targets = node.targets
        elif isinstance(node, (ast.AugAssign, ast.AnnAssign, ast.For)):
            targets = [node.target]
        for t in targets:
            names += [n.id for n in ast.walk(t) if isinstance(n, ast.Name) and n.id in INPUTS]
    return names


def _code(path: Path) -> list:
    return [c for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"]


def test_there_are_notebooks() -> None:
    names = [p.name for p in NOTEBOOKS]
    assert len(names) >= 6, names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_stored_without_outputs(path: Path) -> None:
    for cell in _code(path):
        assert not cell.outputs and cell.execution_count is None, f"{path.name}: stored with outputs"


#: notebooks that still set inputs below their first code cell (strict xfail: passes loudly once fixed)
NOT_YET: dict[str, str] = {}


@pytest.mark.parametrize(
    "path",
    [
        pytest.param(p, marks=pytest.mark.xfail(reason=NOT_YET[p.stem], strict=True)) if p.stem in NOT_YET else p
        for p in NOTEBOOKS
    ],
    ids=[p.stem for p in NOTEBOOKS],
)
def test_inputs_in_the_first_code_cell(path: Path) -> None:
    cells = _code(path)
    for k, cell in enumerate(cells[1:], start=2):
        hits = _assigned_inputs(cell.source)
        assert not hits, f"{path.name}, code cell {k} assigns {hits}: inputs belong in the first code cell"


def test_the_input_check_can_fail() -> None:
    src = "x = 1\np, omega0 = 80.0, 3e4\nbeta0 += 5000\nTs == 1\nf(p=p,\n  Ts=Ts)"
    assert _assigned_inputs(src) == ["p", "omega0", "beta0"]


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_runs_in_quick_mode_and_shows_its_figures(path: Path, monkeypatch) -> None:
    monkeypatch.setenv("MPADRC_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")  # as in JupyterLab
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    )
    client.execute()  # raises CellExecutionError on the first failing cell
    code = [c for c in nb.cells if c.cell_type == "code"]
    errors = [o for c in code for o in c.outputs if o.output_type == "error"]
    assert not errors
    for c in (c for c in code if _DRAWS.search(c.source)):
        kinds = [k for o in c.outputs for k in o.get("data", {})]
        assert "image/png" in kinds, f"{path.name}: a figure cell shows no image: {c.source[:80]!r} -> {kinds}"


#: A plant of one's own for notebook 06's first cell: three axes (one prismatic, in m), no symbolic form.
_OWN_PLANT = """# ---- the plant: a cart (x, m), a rotor and a tilt axis with gravity
def inertia(q):
    M = np.zeros((3, 3))
    M[0, 0] = 2.0
    M[1, 1] = 0.05 + 0.01 * np.cos(q[2]) ** 2
    M[2, 2] = 0.03
    return M


def coriolis(q, qd):
    b = 0.005 * np.sin(2.0 * q[2])
    C = np.zeros((3, 3))
    C[1, 1], C[1, 2] = -b * qd[2], -b * qd[1]
    C[2, 1] = b * qd[1]
    return C


def gravity(q):
    N = np.zeros(3)
    N[2] = 0.3 * np.cos(q[2])
    return N


def potential(q):
    return 0.3 * np.sin(q[2])


plant = mpadrc.MechanicalPlant.from_functions(
    3, inertia=inertia, coriolis=coriolis, gravity=gravity, potential=potential, name="cart-rotor-tilt",
    axis_names=("x", "rotor", "tilt"), axis_units=("m", "rad", "rad"),
    working_range=mpadrc.plants.WorkingRange(np.array([-0.5, -np.pi, -np.pi]), np.array([0.5, np.pi, np.pi])),
)
SYMBOLIC = None

"""


@pytest.mark.slow
def test_notebook_06_runs_on_a_plant_of_ones_own(monkeypatch) -> None:
    """Notebook 06 with only its first cell changed to another plant (n = 3, a prismatic axis, no sympy form) and
    its hold point and move: every cell runs and its figures are shown (no n is hard-coded below the first cell)."""
    monkeypatch.setenv("MPADRC_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    path = next(p for p in NOTEBOOKS if p.stem.startswith("06"))
    nb = nbformat.read(path, as_version=4)
    first = next(c for c in nb.cells if c.cell_type == "code")
    src = first.source
    a, b = src.index("# ---- the plant"), src.index("# ---- the design and the run")
    src = src[:a] + _OWN_PLANT + src[b:]
    for old, new in (
        ("q_hold = [0.0, 0.3]", "q_hold = [0.0, 0.0, 0.2]"),
        ("move = [0.5, -0.3]", "move = [0.1, 0.5, -0.2]"),
    ):
        assert old in src, old  # the notebook still has the inputs this test replaces
        src = src.replace(old, new)
    first.source = src
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    )
    client.execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs)
    assert "cart-rotor-tilt" in text and "over 125 points" in text  # 5^3 hold points: n came from the plant
    assert "cross-check skipped" in text
    assert sum("image/png" in o.get("data", {}) for o in outputs) >= 3
