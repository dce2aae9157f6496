"""Fixtures shared by the test modules of every folder.

pytest puts this folder on ``sys.path`` (``pythonpath = ["tests"]`` in pyproject.toml), so the helper modules
beside it (``_wing_helpers``, ``_campaign_helpers``, ``_proc_helpers``) import the same way from any subfolder.
Built objects are module-scoped (a test that changes one cannot leak into another module).
"""

from __future__ import annotations

import copy
import os
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

from mpadrc_gouvea2023.plant import WingModel

# Hypothesis profiles.  "ci" (the default): derandomized, so every run of the suite, on any machine, tries the
# same examples, and no example database is written; the failures it ever found are kept as explicit
# @example cases beside their tests.  "random": fresh random examples each run, with the local database, for
# exploring (``MPADRC_HYPOTHESIS=random python -m pytest``); what it finds becomes an @example.
settings.register_profile(
    "ci", derandomize=True, database=None, print_blob=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("random", derandomize=False, print_blob=True)
settings.load_profile(os.environ.get("MPADRC_HYPOTHESIS", "ci"))


def pytest_report_header(config):
    """The versions the run used (first lines of the log), so a failure on another machine can be matched."""
    from importlib.metadata import PackageNotFoundError, version

    names = ("numpy", "scipy", "control", "sympy", "numba", "matplotlib", "hypothesis", "mpmath", "dask")
    found = []
    for name in names:
        try:
            found.append(f"{name} {version(name)}")
        except PackageNotFoundError:
            found.append(f"{name} absent")
    return [
        f"mpadrc dependencies: {', '.join(found)}",
        f"hypothesis profile: {os.environ.get('MPADRC_HYPOTHESIS', 'ci')}",
    ]


#: True under ``MPADRC_QUICK=1`` (the short settings the suite runs with on a shared machine).
IS_QUICK = os.environ.get("MPADRC_QUICK") == "1"

#: An attitude off every symmetry of the wing (rad), so B and A0 are coupled: the hold point of the
#: linear tests (the same as ``mpadrc_gouvea2023.validation.SETUP.q0``).
WING_Q0 = (0.1, 0.2, 0.05)


@pytest.fixture(scope="session")
def quick_mode() -> bool:
    """Whether the suite runs in quick mode (``MPADRC_QUICK=1``)."""
    return IS_QUICK


@pytest.fixture(scope="session")
def analysis_dir() -> Path:
    """The folder of the bundled analysis files (package data, ``mpadrc/analysis``)."""
    from mpadrc.config import analysis_dir as bundled

    return bundled()


@pytest.fixture
def bundled_toml(analysis_dir):
    """``bundled_toml("sim1")``: a fresh dict of the bundled file ``sim1.toml`` (a copy each call)."""

    def read(name: str) -> dict:
        from mpadrc.config import bundled_file

        return copy.deepcopy(tomllib.loads(bundled_file(name).read_text(encoding="utf-8")))

    return read


@pytest.fixture(scope="module")
def sim1_wing():
    """The paper's Sim 1 wing (``gouvea2023-sim1``, derived variant)."""

    return WingModel.from_set("gouvea2023-sim1")


@pytest.fixture(scope="module")
def wing_plant(sim1_wing):
    """``(lin, P)``: the Sim 1 wing linearized while held at :data:`WING_Q0`, and ``as_linearization(lin)``."""
    from mpadrc.linear import as_linearization
    from mpadrc_gouvea2023.wing import wing_linearization

    lin = wing_linearization(sim1_wing, np.array(WING_Q0))
    return lin, as_linearization(lin)


@pytest.fixture(scope="module")
def arm_symbolic():
    """The built-in two-link arm (``MechanicalPlant.from_symbolic``, n = 2)."""
    import mpadrc

    return mpadrc.plant("two-link-arm")


@pytest.fixture(scope="module")
def quick_study():
    """The bundled quick campaign study (``campaign-quick.toml``) as a ``CampaignStudy``."""
    from _campaign_helpers import study

    return study()


@pytest.fixture
def quiet_warnings():
    """Silence warnings inside a test (``pytestmark = pytest.mark.usefixtures("quiet_warnings")``)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield
