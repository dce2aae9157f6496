"""Shared helpers of the wing tests (not a test module)."""

from __future__ import annotations

import numpy as np

from mpadrc_gouvea2023.plant import _generated as gen

BETA_MAX = np.deg2rad(80.0)
VARIANTS = ("derived", "appendix-a")
SUFFIX = {"derived": "derived", "appendix-a": "appendix"}


def py(name: str, variant: str):
    """The pure-Python (numpy-vectorizable) form of a generated function."""
    return getattr(gen, f"{name}_{SUFFIX[variant]}").py_func


def prm_tuple(params) -> tuple[float, float, float, float]:
    return params.wing_mass_kg, params.chord_m, params.span_m, params.gravity_m_s2


def mass_matrix(variant: str, q, p) -> np.ndarray:
    """M(q) for q of shape (3, ...) -> (..., 3, 3), vectorized."""
    q = np.asarray(q, dtype=float)
    m11, m12, m13, m22, m23, m33 = np.broadcast_arrays(*py("mass", variant)(q[0], q[1], q[2], *p))
    M = np.stack([np.stack([m11, m12, m13], -1), np.stack([m12, m22, m23], -1), np.stack([m13, m23, m33], -1)], -2)
    return M


def random_states(rng: np.random.Generator, n: int, beta_max: float = BETA_MAX):
    q = np.column_stack(
        [rng.uniform(-np.pi, np.pi, n), rng.uniform(-beta_max, beta_max, n), rng.uniform(-np.pi, np.pi, n)]
    )
    qd = rng.normal(0.0, 3.0, (n, 3))
    return q, qd
