"""The plant protocol's data types: Linearization, WorkingRange, PlantKernel, and a plant's models of itself."""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc import LinearPlant
from mpadrc.errors import InputError
from mpadrc.plants.protocol import (
    OWN_MODEL,
    Linearization,
    PlantKernel,
    PlantModel,
    WorkingRange,
    own_model,
    plant_models,
    state_matrix,
)
from mpadrc_gouvea2023.plant import WingModel


def _lin(n=2, p=2, axis_names=None):
    rng = np.random.default_rng(3)
    return Linearization(
        A1=rng.normal(size=(n, n)),
        A0=rng.normal(size=(n, n)),
        B=rng.normal(size=(n, p)),
        G=np.zeros(n),
        x0=np.zeros(n),
        xd0=np.zeros(n),
        tau0=np.zeros(p),
        xdd0=np.zeros(n),
        axis_names=axis_names,
    )


def test_ss_is_the_second_order_block_named_after_the_axes():
    lin = _lin(axis_names=("shoulder", "elbow"))
    sys = lin.ss()
    n = 2
    np.testing.assert_array_equal(sys.A, np.block([[np.zeros((n, n)), np.eye(n)], [-lin.A0, -lin.A1]]))
    np.testing.assert_array_equal(sys.B, np.vstack([np.zeros((n, n)), lin.B]))
    np.testing.assert_array_equal(sys.C, np.hstack([np.eye(n), np.zeros((n, n))]))
    assert sys.output_labels == ["shoulder", "elbow"]
    assert sys.input_labels == ["tau_shoulder", "tau_elbow"]
    assert sys.state_labels == ["shoulder", "elbow", "shoulder_d", "elbow_d"]
    np.testing.assert_array_equal(lin.A, state_matrix(lin.A1, lin.A0))


def test_one_name_for_each_plant_concept():
    """The linear plant is ``LinearPlant`` and the StateSpace of a linearization is ``ss()``: no second name."""
    import mpadrc
    import mpadrc.plants

    assert not hasattr(Linearization, "statespace")
    for module in (mpadrc, mpadrc.plants):
        assert "GenericPlant" not in module.__all__
        with pytest.raises(AttributeError):
            module.GenericPlant  # noqa: B018


def test_default_axis_names_and_non_square_inputs():
    lin = _lin(n=3, p=1)
    assert lin.axis_names == ("q0", "q1", "q2")
    assert lin.ss().input_labels == ["tau0"]
    with pytest.raises(InputError, match="axis_names"):
        _lin(axis_names=("a",))


def test_working_range_validates_and_grids():
    wr = WorkingRange(q_lo=[-1.0, 0.0], q_hi=[1.0, 0.0], qd_max=2.0)
    g = wr.grid(5)
    assert g.shape == (5, 2)
    assert np.all(g[:, 1] == 0.0) and g[0, 0] == -1.0 and g[-1, 0] == 1.0
    assert wr.contains([0.5, 0.0]) and not wr.contains([1.5, 0.0])
    np.testing.assert_array_equal(wr.qd_max, [2.0, 2.0])
    with pytest.raises(InputError, match="q_lo must be <= q_hi"):
        WorkingRange(q_lo=[1.0], q_hi=[0.0])
    with pytest.raises(InputError, match="param_box"):
        WorkingRange(q_lo=[0.0], q_hi=[1.0], param_box={"m": (2.0, 1.0)})


def test_plant_kernel_freezes_prm():
    k = PlantKernel(accel=None, computed_torque=None, prm=[1.0, 2.0], n=2)
    assert k.prm.dtype == np.float64 and not k.prm.flags.writeable
    with pytest.raises(InputError):
        PlantKernel(accel=None, computed_torque=None, prm=[], n=0)


# ------------------------------------------------------------------ a plant's models of itself (issue 20)
class _Offers:
    """A stand-in plant whose ``models()`` returns what the test gives it."""

    def __init__(self, make):
        self._make = make

    def models(self):
        return self._make(self)


def test_a_plant_without_models_has_its_own_one():
    plant = LinearPlant(A1=np.zeros((2, 2)), A0=np.zeros((2, 2)), B=np.eye(2))
    models = plant_models(plant)
    assert list(models) == [OWN_MODEL]
    assert models[OWN_MODEL] == PlantModel(OWN_MODEL, "the plant's model", plant) and own_model(plant).plant is plant


def test_the_wing_offers_its_two_models_in_order():
    wing = WingModel.from_set("gouvea2023-sim2", variant="appendix-a")
    models = plant_models(wing)
    assert list(models) == ["derived", "appendix-a"]
    assert [m.label for m in models.values()] == ["derived M", "Appendix A M (as printed)"]
    assert own_model(wing).name == "appendix-a" and models["appendix-a"].plant is wing
    other = models["derived"].plant
    assert other.variant == "derived" and other.params == wing.params and other.aero == wing.aero
    assert not np.allclose(other.inertia(np.zeros(3)), wing.inertia(np.zeros(3)))  # two plants, not one twice


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: (), "one or more PlantModel"),
        (lambda p: ("derived",), "one or more PlantModel"),
        (lambda p: (PlantModel("a", "A", p), PlantModel("a", "B", object())), "names must be distinct"),
        (lambda p: (PlantModel("a", "A", object()),), "the plant itself"),
        (lambda p: (PlantModel("a", "A", p), PlantModel("b", "B", p)), "exactly once"),
    ],
)
def test_models_breaking_the_rules_are_refused(make, message):
    with pytest.raises(InputError, match=message):
        plant_models(_Offers(make))
