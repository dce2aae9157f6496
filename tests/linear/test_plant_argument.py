"""The plant argument of the linear analysis: one type (Linearization), one coercion, one argument order.

* ``as_linearization`` of a Plant, of that plant's Linearization and of its bare matrices gives the same
  loops to the bit (a differential test: three routes into the same functions);
* ``Linearization.ss()`` is the block ``[[0, I], [-A0, -A1]]`` of Eq. (21), checked against a hand-built
  one on seeded random plants;
* every analysis function of ``mpadrc.linear.__all__`` (and the batch and set-certificate functions public in
  their modules) takes the plant first, the controller or the tuning ``p, omega0[, beta0]`` second, everything
  else by keyword (docs/architecture.md).
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import mpadrc
import mpadrc.linear as L
import mpadrc.linear.loop as loop_mod
from mpadrc.controllers import augmented_pd, mp_adrc
from mpadrc.errors import InputError
from mpadrc.plants.linear import LinearPlant
from mpadrc.plants.protocol import Linearization

Q = np.array([0.3, -0.2])
P_, W0 = 80.0, 3e4


def _routes(plant, q):
    """The same plant three ways: the Plant (with q=), its Linearization, its matrices."""
    lin = plant.linearize(q)
    return lin, [dict(plant=plant, q=q), dict(plant=lin), dict(plant=lin.B, A1=lin.A1, A0=lin.A0)]


@pytest.mark.parametrize("which", ["two-link-arm", "linear"])
def test_plant_linearization_and_matrices_give_identical_loops(which):
    if which == "linear":
        rng = np.random.default_rng(11)
        plant = LinearPlant(
            A1=rng.normal(size=(2, 2)), A0=rng.normal(size=(2, 2)), B=np.eye(2) * 50.0 + rng.normal(size=(2, 2))
        )
    else:
        plant = mpadrc.plant("two-link-arm")
    lin, routes = _routes(plant, Q)
    beta0 = 0.3 / np.diag(lin.B)
    ctrls = [mp_adrc(P_, W0, beta0, n=2), augmented_pd([400.0, 300.0], [40.0, 30.0], 5e-3)]
    for ctrl in ctrls:
        loops = [L.closed_loop(r.pop("plant"), ctrl, **r) for r in [dict(x) for x in routes]]
        for other in loops[1:]:
            np.testing.assert_array_equal(other.A, loops[0].A)
            np.testing.assert_array_equal(other.B, loops[0].B)
            np.testing.assert_array_equal(other.poles, loops[0].poles)
        sl = [L.sampled_loop(r.pop("plant"), ctrl, Ts=2e-6, **r) for r in [dict(x) for x in routes]]
        assert sl[0].spectral_radius == sl[1].spectral_radius == sl[2].spectral_radius
    th = [L.theorem1(r.pop("plant"), P_, W0, beta0, **r) for r in [dict(x) for x in routes]]
    assert [c.lhs for c in th[0].conditions] == [c.lhs for c in th[1].conditions] == [c.lhs for c in th[2].conditions]
    v = [L.verdict(r.pop("plant"), P_, W0, beta0, **r) for r in [dict(x) for x in routes]]
    assert v[0].exact.max_real_part == v[1].exact.max_real_part == v[2].exact.max_real_part


def test_as_linearization_passes_a_linearization_through_and_builds_one_from_matrices():
    plant = mpadrc.plant("two-link-arm")
    lin = plant.linearize(Q)
    assert L.as_linearization(lin) is lin
    at_rest = L.as_linearization(plant)  # q defaults to zeros: at rest, holding torque
    np.testing.assert_array_equal(at_rest.B, plant.linearize(np.zeros(2)).B)
    m = L.as_linearization(lin.B, A1=lin.A1, A0=lin.A0)
    np.testing.assert_array_equal(m.B, lin.B)
    np.testing.assert_array_equal(m.A0, lin.A0)
    np.testing.assert_array_equal(m.G, np.zeros(2))
    np.testing.assert_array_equal(m.x0, np.zeros(2))
    z = L.as_linearization([[2.0]])
    assert z.A1[0, 0] == 0.0 and z.A0[0, 0] == 0.0 and z.method == "matrices"


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda p, lin: L.as_linearization(p, A1=np.zeros((2, 2))), "A1 and A0"),
        (lambda p, lin: L.as_linearization(lin, q=Q), "q is given only with a Plant"),
        (lambda p, lin: L.as_linearization(lin.B, q=Q), "q is given only with a Plant"),
        (lambda p, lin: L.as_linearization(np.ones((2, 3))), "square"),
        (lambda p, lin: L.as_linearization([[1.0, 2.0], [2.0, 4.0]]), "nonsingular"),
        (lambda p, lin: L.as_linearization(np.eye(2), A0=np.eye(3)), "A0 must be 2x2"),
        (
            lambda p, lin: L.as_linearization(
                Linearization(
                    A1=np.zeros((2, 2)),
                    A0=np.zeros((2, 2)),
                    B=np.ones((2, 1)),
                    G=np.zeros(2),
                    x0=np.zeros(2),
                    xd0=np.zeros(2),
                    tau0=np.zeros(1),
                    xdd0=np.zeros(2),
                )
            ),
            "the plant's B",
        ),
    ],
)
def test_bad_plant_arguments_name_the_argument(call, match):
    plant = mpadrc.plant("two-link-arm")
    with pytest.raises(InputError, match=match):
        call(plant, plant.linearize(Q))


@pytest.mark.parametrize("n", [1, 2, 5])
def test_ss_is_the_hand_built_block(n):
    rng = np.random.default_rng(100 + n)
    lin = Linearization.from_matrices(
        np.eye(n) * 3.0 + rng.normal(size=(n, n)), A1=rng.normal(size=(n, n)), A0=rng.normal(size=(n, n))
    )
    I, Z = np.eye(n), np.zeros((n, n))
    A = np.vstack([np.hstack([Z, I]), np.hstack([-lin.A0, -lin.A1])])  # Eq. (21), states [x, x']
    Bt = np.vstack([Z, lin.B])
    C = np.hstack([I, Z])
    for labels in ("axes", "indexed"):
        sys = lin.ss(labels=labels)
        np.testing.assert_array_equal(sys.A, A)
        np.testing.assert_array_equal(sys.B, Bt)
        np.testing.assert_array_equal(sys.C, C)
        np.testing.assert_array_equal(sys.D, np.zeros((n, n)))
        sd = lin.ss(labels=labels, disturbance=True)
        np.testing.assert_array_equal(sd.B, np.hstack([Bt, np.vstack([Z, I])]))
    # the names the loops wire by (control.interconnect) are those plant_ss always had
    P = loop_mod.plant_ss(lin)
    assert P.input_labels == [f"tau[{i}]" for i in range(n)] + [f"g[{i}]" for i in range(n)]
    assert P.output_labels == [f"y[{i}]" for i in range(n)]
    assert P.state_labels == [f"x[{i}]" for i in range(n)] + [f"x_dot[{i}]" for i in range(n)]
    assert P.name == "plant"
    ctrl = mp_adrc(P_, W0, 0.3 / np.diag(lin.B), n=n)
    ic = loop_mod.closed_loop_interconnect(lin, ctrl)  # wired by those names; same transfer as the direct assembly
    loop = L.closed_loop(lin, ctrl)
    w = np.array([1.0, 1e2, 1e4])
    np.testing.assert_allclose(
        loop_mod.transfer_matrices(ic.A, ic.B, ic.C, ic.D, w), loop.transfer_matrices(w), rtol=1e-8, atol=1e-12
    )
    with pytest.raises(InputError, match="labels"):
        lin.ss(labels="names")


# --------------------------------------------------------------------------------------------- the order
#: plant, controller, then keywords only
PLANT_CONTROLLER = (
    "closed_loop",
    "sampled_loop",
    "max_stable_Ts",
    "max_stable_delay",
    "common_delay_margin",
    "loop_frequency_response",
    "sampled_frequency_response",
    "broken_loop",
    "actuator_margins",
    "closed_loop_batch",
    "saturation_loop",
)
#: plant, the tuning (these positional parameters, in this order), then keywords only
PLANT_TUNING = {
    "theorem1": ("p", "omega0", "beta0"),
    "corrected_theorem1": ("p", "omega0", "beta0"),
    "verdict": ("p", "omega0", "beta0"),
    "small_gain_decision": ("p", "omega0", "beta0"),
    "theorem1_batch": ("p", "omega0", "beta0"),
    "closed_loop_polynomials": ("p", "omega0", "beta0"),
    "paper_error_maps": ("p", "omega0", "beta0"),
    "certify": ("p", "omega0", "beta0"),
    "gain_locus": ("p", "omega0", "beta0"),
    "stability_map": ("p", "omega0"),
    "stability_window": ("p", "omega0"),
    "window_sweep": ("p", "omega0"),
    "sweep_points": ("p", "omega0", "beta0"),
    "propose_tuning": (),
    "plant_enclosure": (),
    "as_linearization": (),
}
#: a stack of B matrices (not one plant) comes first
STACKS = {"closed_loop_batch", "theorem1_batch", "sweep_points"}
#: no plant: a state-space utility, the ESO or region of a tuning alone, or a result
NO_PLANT = {
    "hinf_bound",
    "eso_frequency_response",
    "stability_region",
    "loop_margins",
    "limit_cycle",
    "circle_criterion",
}
#: a set of plants given by interval bounds of B (no single plant to coerce)
NO_PLANT |= {"certify_set", "interval_box"}
#: builders of the local models of a plant at a set of points, not analyses
BUILDERS = {"linearize_points"}


#: analysis functions public in their modules (not exported by the package), held to the same order
IN_MODULES = {
    "theorem1_batch": "batch",
    "closed_loop_batch": "batch",
    "plant_enclosure": "certificate",
    "certify_set": "bset",
    "interval_box": "bset",
}


def _functions():
    import importlib

    out = {n: getattr(L, n) for n in L.__all__ if inspect.isfunction(getattr(L, n))}
    for n, module in IN_MODULES.items():
        assert n not in out, f"{n} is exported by mpadrc.linear: drop it from IN_MODULES"
        out[n] = getattr(importlib.import_module(f"mpadrc.linear.{module}"), n)
    return out


def test_every_public_function_is_classified():
    names = set(_functions())
    known = set(PLANT_CONTROLLER) | set(PLANT_TUNING) | NO_PLANT | BUILDERS
    assert names - known == set(), "classify the new function(s) here"
    assert known - names == set()


@pytest.mark.parametrize("name", sorted(set(PLANT_CONTROLLER) | set(PLANT_TUNING)))
def test_plant_first_then_controller_or_tuning_then_keywords(name):
    params = list(inspect.signature(_functions()[name]).parameters.values())
    first = "B" if name in STACKS else "plant"
    assert params[0].name == first and params[0].kind is inspect.Parameter.POSITIONAL_OR_KEYWORD
    positional = [p.name for p in params if p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD]
    if name in PLANT_CONTROLLER:
        assert positional == [first, "ctrl"]
    else:
        assert positional == [first, *PLANT_TUNING[name]]
    rest = params[len(positional) :]
    assert all(p.kind in (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.VAR_KEYWORD) for p in rest)
    if name not in STACKS and name not in ("certify", "plant_enclosure", "propose_tuning"):
        assert "q" in {p.name for p in rest}, "a Plant is linearized at q="


@pytest.mark.parametrize(
    "fn, tuning",
    [
        ("mpadrc_gouvea2023.readings:premise_failure", ("p", "omega0", "beta0")),
        ("mpadrc_gouvea2023.readings:pd_modes", ("Kp", "Kv")),
        ("mpadrc.linear.theorem:nominal_disturbance_gain", ("p", "omega0", "beta0")),
        ("mpadrc.linear.polynomial:matrix_polynomial", ("p", "omega0", "beta0")),
        ("mpadrc.linear.proposal:propose_at_rate", ()),
        ("mpadrc.linear.proposal:propose_front", ()),
        ("mpadrc.linear.proposal:sampled_noise_gain", ("ctrl",)),
    ],
)
def test_module_level_analyses_follow_the_same_order(fn, tuning):
    import importlib

    mod, name = fn.split(":")
    params = list(inspect.signature(getattr(importlib.import_module(mod), name)).parameters.values())
    positional = [p.name for p in params if p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD]
    assert positional == ["plant", *tuning]
