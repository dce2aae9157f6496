"""Theorem 1 and the exact closed-loop poles for many matrices B at once (batched linear algebra).

Used over a grid of a plant's working range (:func:`mpadrc.linear.sweep_points`).
Every quantity is the one of :func:`mpadrc.linear.theorem.theorem1` and
:func:`mpadrc.linear.loop.closed_loop`, computed on stacks:

* singular values of the stacked ``c0 B beta0`` (``np.linalg.svd`` on
  ``(N, n, n)``), eigenvalues of ``c0 B beta0``;
* the exact loop matrix is affine in the plant: only the block row of
  ``X''`` depends on ``(A1, A0, B)``,
  ``[-A0 + B Du_y, -A1, B Cu]``; the rest is shared.  Its eigenvalues come
  from one ``np.linalg.eigvals`` call on the ``(N, 8n, 8n)`` stack.  The
  controller's states are already scaled (ESO state k by omega0^(k-1)); the
  per-matrix path balances first, and tests check the two agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpadrc.controllers import LinearController, mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear._checks import as_beta0, frozen, positive
from mpadrc.linear._conditions import CONDITIONS, condition_table
from mpadrc.linear.eso import DEFAULT_C0
from mpadrc.linear.loop import closed_loop
from mpadrc.linear.theorem import DEFAULT_KAPPA

__all__ = ["CONDITION_IDS", "BatchResult", "theorem1_batch", "closed_loop_batch", "as_stack"]

#: Theorem 1 condition ids, in the order of :func:`theorem1`.
CONDITION_IDS: tuple[str, ...] = tuple(cid for cid, _, _ in CONDITIONS)


def as_stack(value, name: str, N: int | None = None, n: int | None = None) -> np.ndarray:
    """``value`` as a finite ``(N, n, n)`` float stack (a single ``(n, n)`` is broadcast to N); ``name`` names
    it in an error, ``N`` and ``n``, when given, are the sizes it must have."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 2:
        if N is None:
            arr = arr[None]
        else:
            arr = np.broadcast_to(arr, (N, *arr.shape))
    if arr.ndim != 3 or arr.shape[1] != arr.shape[2] or arr.shape[0] == 0:
        raise InputError(f"{name} must be an (N, n, n) stack of square matrices, got shape {arr.shape}")
    if N is not None and arr.shape[0] != N:
        raise InputError(f"{name} must hold {N} matrices, got {arr.shape[0]}")
    if n is not None and arr.shape[1] != n:
        raise InputError(f"{name} must hold {n}x{n} matrices, got {arr.shape[1]}x{arr.shape[2]}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite")
    return arr


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Theorem 1 conditions and exact stability for N plants.

    ``lhs``, ``rhs``, ``ratio``, ``holds``, ``status`` map each id of :data:`CONDITION_IDS`
    to an array of length N.  ``margin[id]`` is the signed margin of a
    condition: ``lhs - rhs`` for a strict one, ``ratio / kappa - 1`` for
    ``>>`` (>= 0 where it holds; floating point).  ``status`` is three-valued ("holds", "fails",
    "inconclusive", each side enclosed with its rounding: :mod:`mpadrc.linear._conditions`) and ``holds`` is
    true only where proved.  ``max_real_part`` is the exact loop's rightmost pole (floating point), ``poles``
    all of them (N, 8n) when kept.
    """

    N: int
    kappa: float
    c0: float
    lhs: dict[str, np.ndarray]
    rhs: dict[str, np.ndarray]
    ratio: dict[str, np.ndarray]
    holds: dict[str, np.ndarray]
    margin: dict[str, np.ndarray]
    status: dict[str, np.ndarray]
    max_real_part: np.ndarray
    poles: np.ndarray | None

    @property
    def theorem_holds(self) -> np.ndarray:
        out = np.ones(self.N, dtype=bool)
        for k in CONDITION_IDS:
            out &= self.holds[k]
        return out

    @property
    def stable(self) -> np.ndarray:
        return self.max_real_part < 0.0


def closed_loop_batch(
    B, ctrl: LinearController, *, A1=None, A0=None, keep_poles: bool = False
) -> tuple[np.ndarray, np.ndarray | None]:
    """Exact closed-loop poles for a stack of plants: ``(max_real_part (N,), poles (N, ns) or None)``.

    ``B`` is a stack ``(N, n, n)`` (not one plant, so not :func:`mpadrc.linear.as_linearization`);
    the controller second, as everywhere.

    Parameters
    ----------
    B : ndarray (N, n, n)
        Input matrices of Eq. (21), one plant per entry.
    ctrl : LinearController
        The controller (``mp_adrc``, ``ladrc``, ``augmented_pd``), the same for every plant.
    A1, A0 : ndarray (N, n, n) or (n, n), optional
        Velocity and position matrices of Eq. (21) (default zero).
    keep_poles : bool
        Also return every pole (else ``None`` in their place).
    """
    Bs = as_stack(B, "B")
    N, n = Bs.shape[0], Bs.shape[1]
    A1s = np.zeros((N, n, n)) if A1 is None else as_stack(A1, "A1", N, n)
    A0s = np.zeros((N, n, n)) if A0 is None else as_stack(A0, "A0", N, n)
    if ctrl.n != n:
        raise InputError(f"ctrl has {ctrl.n} axes but B is {n}x{n}")
    base = closed_loop(np.eye(n), ctrl)
    A = np.broadcast_to(base.A, (N, *base.A.shape)).copy()
    Cu = base.C[n : 2 * n, 2 * n :]
    Du_y_Cp = base.C[n : 2 * n, :n]  # = Du_y (Cp picks X)
    A[:, n : 2 * n, :n] = -A0s + Bs @ Du_y_Cp[None]
    A[:, n : 2 * n, n : 2 * n] = -A1s
    A[:, n : 2 * n, 2 * n :] = Bs @ Cu[None]
    ev = np.linalg.eigvals(A)
    mr = ev.real.max(axis=1)
    return mr, (ev if keep_poles else None)


def theorem1_batch(
    B,
    p: float,
    omega0: float,
    beta0,
    *,
    A1=None,
    A0=None,
    c0: float = DEFAULT_C0,
    kappa: float = DEFAULT_KAPPA,
    M0: float | None = None,
    M1: float | None = None,
    exact: bool = True,
    keep_poles: bool = False,
) -> BatchResult:
    """Theorem 1's conditions (same definitions as :func:`theorem1`) and exact MP-ADRC poles for N plants.

    Parameters
    ----------
    B : (N, n, n)
        Stack of input matrices (the plants first, as everywhere).
        (Nonsingularity is not checked per matrix here; a singular B shows as
        a zero ``sigma_m``.)
    p, omega0 : float
        Filter pole (Eq. 26) and ESO bandwidth (Eq. 39).
    beta0 : scalar, list or (n, n)
        One tuning for all.
    A1, A0 : (N, n, n) or (n, n), optional
        Velocity and position matrices of Eq. (21) (default zero).
    c0 : float
        The ESO gain of Eq. (49) in the conditions.
    kappa : float
        Factor that "much greater than" means (default 10).
    M0, M1 : float, optional
        Bounds of Assumption 2, as in :func:`~mpadrc.linear.theorem.theorem1`; default computed per plant.
    exact : bool
        Also compute the exact closed-loop poles (default True).
    keep_poles : bool
        Keep every exact pole in the result, not only the largest real part.
    """
    Bs = as_stack(B, "B")
    N, n = Bs.shape[0], Bs.shape[1]
    b0 = as_beta0(beta0, n)
    p = positive(p, "p")
    omega0 = positive(omega0, "omega0")
    c0 = positive(c0, "c0")
    kappa = positive(kappa, "kappa")
    A1s = np.zeros((N, n, n)) if A1 is None else as_stack(A1, "A1", N, n)
    A0s = np.zeros((N, n, n)) if A0 is None else as_stack(A0, "A0", N, n)
    table = condition_table(Bs, b0, A1s, A0s, p=p, c0=c0, kappa=kappa, M0=M0, M1=M1)
    lhs = {k: table[k]["lhs"] for k in CONDITION_IDS}
    rhs = {k: table[k]["rhs"] for k in CONDITION_IDS}
    ratio = {k: table[k]["ratio"] for k in CONDITION_IDS}
    holds = {k: table[k]["holds"] for k in CONDITION_IDS}
    margin = {k: table[k]["margin"] for k in CONDITION_IDS}
    status = {k: table[k]["status"] for k in CONDITION_IDS}
    if exact:
        ctrl = mp_adrc(p, omega0, b0, n=n)
        mr, poles = closed_loop_batch(Bs, ctrl, A1=A1s, A0=A0s, keep_poles=keep_poles)
    else:
        mr, poles = np.full(N, np.nan), None
    fz = {
        k: {kk: frozen(v, v.dtype) for kk, v in d.items()}
        for k, d in (
            ("lhs", lhs),
            ("rhs", rhs),
            ("ratio", ratio),
            ("holds", holds),
            ("margin", margin),
            ("status", status),
        )
    }
    return BatchResult(
        N=N,
        kappa=kappa,
        c0=c0,
        lhs=fz["lhs"],
        rhs=fz["rhs"],
        ratio=fz["ratio"],
        holds=fz["holds"],
        margin=fz["margin"],
        status=fz["status"],
        max_real_part=frozen(mr),
        poles=None if poles is None else frozen(poles, complex),
    )
