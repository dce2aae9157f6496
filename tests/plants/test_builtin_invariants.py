"""Physical invariants of the built-in mechanical plants over their working ranges.

M symmetric positive definite, Mdot - 2C skew-symmetric (Christoffel C), N = grad V, and energy
conserved in free motion (DOP853 at tight tolerance).  Plus the registry's error messages.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import mpadrc
from mpadrc.errors import InputError
from mpadrc.params import APOLLO

NAMES = ["two-link-arm", "rigid-body"]


@pytest.fixture(scope="module", params=NAMES)
def plant(request):
    return mpadrc.plant(request.param)


def _grid(plant):
    return plant.working_range.grid(7 if plant.n == 2 else 5)


def test_inertia_is_spd_on_the_working_range(plant):
    worst = np.inf
    for q in _grid(plant):
        M = plant.inertia(q)
        np.testing.assert_array_equal(M, M.T)
        worst = min(worst, np.linalg.eigvalsh(M)[0] / np.linalg.norm(M, 2))
    assert worst > 1e-3  # well conditioned on the range (the rigid body's edge is |pitch| = 80 deg)


def test_mdot_minus_2c_is_skew(plant):
    rng = np.random.default_rng(0)
    h = 1e-6
    largest_c = 0.0
    for q in _grid(plant)[::3]:
        qd = rng.normal(0, 1, plant.n)
        Mdot = (plant.inertia(q + h * qd) - plant.inertia(q - h * qd)) / (2 * h)
        S = Mdot - 2 * plant.coriolis(q, qd)
        scale = np.linalg.norm(plant.inertia(q)) * np.linalg.norm(qd)
        assert np.linalg.norm(S + S.T) <= 1e-7 * scale
        largest_c = max(largest_c, np.linalg.norm(plant.coriolis(q, qd)) / scale)
    assert largest_c > 1e-3  # not trivially skew: C carries velocity terms somewhere on the range


def test_gravity_is_the_gradient_of_the_potential(plant):
    h = 1e-6
    for q in _grid(plant)[::4]:
        grad = np.array([(plant.potential(q + h * e) - plant.potential(q - h * e)) / (2 * h) for e in np.eye(plant.n)])
        N = plant.gravity(q)
        np.testing.assert_allclose(N, grad, rtol=1e-7, atol=1e-7 * (1 + np.abs(N).max()))


@pytest.mark.parametrize(
    ("name", "q0", "qd0", "T"),
    [
        ("two-link-arm", [1.0, -0.5], [0.0, 2.0], 5.0),
        ("rigid-body", [0.3, 0.2, -0.4], [0.05, -0.03, 0.08], 60.0),
    ],
)
def test_energy_is_conserved_in_free_motion(name, q0, qd0, T):
    plant = mpadrc.plant(name)
    k = plant.kernel()
    n = plant.n
    out = np.empty(n)
    zero, empty = np.zeros(n), np.zeros(0)

    def rhs(t, x):
        assert k.accel(x[:n], x[n:], zero, t, empty, k.prm, out) == 0
        return np.concatenate([x[n:], out])

    sol = solve_ivp(
        rhs,
        (0.0, T),
        np.concatenate([q0, qd0]),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=False,
        t_eval=np.linspace(0, T, 50),
    )
    assert sol.success
    E = np.array([plant.energy(x[:n], x[n:]).total for x in sol.y.T])
    scale = max(abs(plant.energy(q0, qd0).kinetic), abs(plant.energy(q0, qd0).potential), 1e-300)
    assert np.ptp(E) <= 1e-8 * scale
    assert np.ptp(sol.y[0]) > 0.01  # it moved


def test_rigid_body_inertia_is_wt_j_w_with_products_of_inertia():
    body = mpadrc.plant("rigid-body")
    J = np.array(APOLLO.tensor)
    assert np.count_nonzero(J - np.diag(np.diag(J))) == 6  # full tensor
    for phi, th, psi in [(0.3, -0.5, 1.0), (-2.0, 1.2, 0.1)]:
        W = np.array(
            [
                [1, 0, -np.sin(th)],
                [0, np.cos(phi), np.sin(phi) * np.cos(th)],
                [0, -np.sin(phi), np.cos(phi) * np.cos(th)],
            ]
        )
        np.testing.assert_allclose(body.inertia([phi, th, psi]), W.T @ J @ W, rtol=1e-13, atol=1e-9)
        np.testing.assert_allclose(
            np.linalg.det(body.inertia([phi, th, psi])), np.linalg.det(J) * np.cos(th) ** 2, rtol=1e-10
        )
    B1, B2 = body.input_matrix([0.0, 0.0, 0.0]), body.input_matrix([0.5, 0.6, 0.0])
    assert np.abs(B1 - np.diag(np.diag(B1))).max() > 0  # coupled
    assert np.abs(B2 - B1).max() > 0.1 * np.abs(B1).max()  # varies with q
    np.testing.assert_array_equal(body.gravity([0.1, 0.2, 0.3]), np.zeros(3))


def test_registry_lists_and_rejects():
    av = mpadrc.plants.available()
    assert av["two-link-arm"] == ("kelly2005-pelican",) and av["rigid-body"] == ("nesc-apollo",)
    assert av["wing"] == ("gouvea2023-sim1", "gouvea2023-sim2")
    with pytest.raises(InputError, match="unknown plant 'arm'; valid: two-link-arm, rigid-body, wing"):
        mpadrc.plant("arm")
    with pytest.raises(InputError, match="valid: kelly2005-pelican"):
        mpadrc.plant("two-link-arm", "pelican")
    with pytest.raises(InputError, match="unknown option"):
        mpadrc.plant("rigid-body", variant="derived")
    assert mpadrc.plant("wing", "sim2").params_name == "gouvea2023-sim2"


# ---------------------------------------------------------------- plants offered by installed packages
def _with_entry_points(monkeypatch, *eps):
    """The registry as if the installed packages' ``mpadrc.plants`` entry points were ``eps``."""
    import importlib.metadata as md

    from mpadrc.plants import registry

    monkeypatch.setattr(registry, "entry_points", lambda group=None: md.EntryPoints(eps) if group else None)
    registry._entries.cache_clear()  # cleared again by restore_registry, after the test


MINE = None  # set by the test: the PlantEntry an entry point names


@pytest.fixture
def restore_registry():
    """The registry's cache of entry points, emptied after the test (it is read again, unpatched, on next use)."""
    from mpadrc.plants import registry

    yield
    registry._entries.cache_clear()


def test_an_installed_package_offers_a_plant_by_name(monkeypatch, restore_registry):
    import importlib.metadata as md

    import mpadrc
    from mpadrc.plants.registry import PlantEntry

    global MINE
    seen = {}

    def build(params=None, **options):
        seen.update(params=params, **options)
        return mpadrc.LinearPlant(A1=[[0.0]], A0=[[1.0]], B=[[2.0]])

    MINE = PlantEntry(build=build, sets=lambda: ("a", "b"), options=("gain",))
    _with_entry_points(monkeypatch, md.EntryPoint("mine", f"{__name__}:MINE", "mpadrc.plants"))
    assert mpadrc.plants.available()["mine"] == ("a", "b") and "two-link-arm" in mpadrc.plants.available()
    assert mpadrc.plant("mine", "b", gain=3).n == 1 and seen == {"params": "b", "gain": 3}
    with pytest.raises(InputError, match=r"unknown option\(s\) \['gian'\] for plant 'mine'; valid: \['gain'\]"):
        mpadrc.plant("mine", gian=3)


@pytest.mark.parametrize(
    "name, value, match",
    [
        ("two-link-arm", "MINE", "repeats a plant name already offered"),
        ("other", "pathlib:Path", "is not a PlantEntry"),
    ],
)
def test_a_bad_entry_point_is_named(monkeypatch, restore_registry, name, value, match):
    """A package's entry point that repeats a name or names something else is its bug: named, not skipped."""
    import importlib.metadata as md

    import mpadrc
    from mpadrc.plants.registry import PlantEntry

    global MINE
    MINE = PlantEntry(build=lambda params=None: None, sets=lambda: ())
    target = f"{__name__}:MINE" if value == "MINE" else value
    _with_entry_points(monkeypatch, md.EntryPoint(name, target, "mpadrc.plants"))
    with pytest.raises(RuntimeError, match=rf"plant entry point {name!r} .*{match}"):
        mpadrc.plant("two-link-arm")
