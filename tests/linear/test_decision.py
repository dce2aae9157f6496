"""The three-valued Decision: its invariants and the conjunction/disjunction rules."""

import math

import pytest

from mpadrc.linear import Decision
from mpadrc.linear.decision import all_of, any_of


def test_statuses_and_their_obligations():
    h = Decision.proved("x > 0", 0.5, "rad/s")
    f = Decision.refuted("y > 0", {"y": -1.0})
    u = Decision.undecided("z > 0", "z within its rounding bound of 0", estimate="z = 1e-17")
    assert (h.holds, h.fails, h.inconclusive) == (True, False, False)
    assert (f.holds, f.fails, f.inconclusive) == (False, True, False)
    assert (u.holds, u.fails, u.inconclusive) == (False, False, True)
    with pytest.raises(ValueError):
        Decision("w", "fails")  # a failure needs its witness
    with pytest.raises(ValueError):
        Decision("w", "inconclusive")  # and an open question its reason
    with pytest.raises(ValueError):
        Decision("w", "true")  # type: ignore[arg-type]


def test_not_a_truth_value():
    with pytest.raises(TypeError):
        bool(Decision.proved("x", 1.0))
    with pytest.raises(TypeError):
        if Decision.undecided("x", "why"):
            pass


def test_conjunction():
    h1, h2 = Decision.proved("a", 2.0, "rad/s"), Decision.proved("b", 1.0, "rad/s")
    f = Decision.refuted("c", {"lambda": complex(1, 2)})
    u = Decision.undecided("d", "rounding")
    both = all_of("a and b", [h1, h2])
    assert both.holds and both.margin == 1.0 and both.margin_unit == "rad/s"
    assert all_of("mixed units", [h1, Decision.proved("e", 0.1, "relative")]).margin is None
    assert all_of("u", [h1, u]).inconclusive
    failed = all_of("f", [h1, u, f])  # a proved failure outranks an open part
    assert failed.fails and failed.witness["part"] == "c"
    assert failed.as_dict()["witness"]["lambda"] == [1.0, 2.0]
    assert all_of("nothing", []).holds


def test_disjunction():
    h, f, u = Decision.proved("a", 2.0), Decision.refuted("b", {"t": 1}), Decision.undecided("c", "why")
    assert any_of("x", [f, h]).holds
    assert any_of("x", [f, u]).inconclusive
    assert any_of("x", [f, f]).fails
    assert any_of("x", []).inconclusive


def test_as_dict_is_plain():
    d = Decision.proved("x", math.inf, "rad/s").as_dict()
    assert d == {"condition": "x", "status": "holds", "holds": True, "margin": None, "margin_unit": "rad/s"}
    d = Decision.undecided("y", "no bound", estimate="stable").as_dict()
    assert d["holds"] is False and d["reason"] == "no bound" and d["estimate"] == "stable"
