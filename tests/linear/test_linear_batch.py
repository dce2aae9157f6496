"""Batched conditions and poles against the per-matrix functions (differential test)."""

from __future__ import annotations

import numpy as np
import pytest

from mpadrc.controllers import mp_adrc
from mpadrc.linear import as_linearization, closed_loop, theorem1
from mpadrc.linear.batch import CONDITION_IDS, theorem1_batch


def test_batch_equals_per_matrix():
    rng = np.random.default_rng(1)
    N = 12
    B = np.eye(3) * 1400.0 + rng.normal(0, 150.0, (N, 3, 3))
    A1 = rng.normal(0, 3.0, (N, 3, 3))
    A0 = rng.normal(0, 50.0, (N, 3, 3))
    beta0 = np.diag([0.3, 0.2, 0.1])
    res = theorem1_batch(B, 80.0, 3e4, beta0, A1=A1, A0=A0, c0=0.9, kappa=5.0)
    for i in range(N):
        one = theorem1(B[i], 80.0, 3e4, beta0, A1=A1[i], A0=A0[i], c0=0.9, kappa=5.0)
        for c in one.conditions:
            assert res.lhs[c.id][i] == pytest.approx(c.lhs, rel=1e-10)
            assert res.holds[c.id][i] == c.holds
        assert res.theorem_holds[i] == one.holds
        loop = closed_loop(as_linearization(B[i], A1=A1[i], A0=A0[i]), mp_adrc(80.0, 3e4, beta0))
        assert res.max_real_part[i] == pytest.approx(loop.max_real_part, rel=1e-7, abs=1e-6)
    assert set(res.margin) == set(CONDITION_IDS)
    assert res.stable.dtype == bool


def test_batch_validates():
    with pytest.raises(ValueError, match="B must be an"):
        theorem1_batch(np.ones((2, 3, 4)), 80.0, 3e4, 1.0)
    with pytest.raises(ValueError, match="A1 must hold 2"):
        theorem1_batch(np.stack([np.eye(3)] * 2), 80.0, 3e4, 1.0, A1=np.zeros((3, 3, 3)))
