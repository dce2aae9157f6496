"""The corrected Theorem 1 certified over a working range: every q in a box and every parameter in a box.

For every cell ``Z`` of a grid over ``z = (q, theta)`` (joint coordinates, then uncertain parameters) the
certificate proves that every Gershgorin disc (rows, or columns) of ``B(z) beta0``, ``B(z) = M(z)^-1``,
lies in the stability region K(p, omega0) (:mod:`mpadrc.linear.region`) for **all** z in Z:

1. an *enclosure* of the inertia over the cell, ``|M(z) - M_c| <= R`` entrywise (``M_c = M(z_c)`` at the
   cell's centre, ``R >= 0``): for a symbolic M the mean-value form with the symbolic derivatives
   ``dM/dz_k`` enclosed over the cell (a Lipschitz bound per cell), ``R = sum_k max|dM/dz_k| h_k``;
2. with ``B_c = M_c^-1`` and ``eta = || |B_c| R ||_2`` (|.| entrywise; a nonnegative matrix dominates
   entrywise smaller ones in the spectral norm, so ``||B_c dM|| <= eta``): if ``eta < 1``,
   ``B(z) = (I + B_c dM)^-1 B_c``, ``||B(z)|| <= ||B_c||/(1 - eta)``, and from
   ``B(z) - B_c = -B_c dM B_c + B_c dM B_c dM B(z)`` the entrywise bound
   ``|B(z) - B_c| <= |B_c| R |B_c| + eta^2 ||B_c||/(1 - eta) =: E``;
3. ``|K(z) - K_c| <= E |beta0|`` entrywise (``K = B beta0``), so row disc i of K(z) lies in the disc of centre
   ``K_c,ii`` and radius ``sum_{j != i} |K_c,ij| + sum_j (E |beta0|)_ij`` (the centre moves by at most the
   diagonal term, each radius term grows by at most its own); same for columns;
   for a diagonal beta0 also the rows of ``D^-1 K D``, ``D = |beta0|^(-1/2)`` (a similarity: same eigenvalues;
   for a symmetric B it is the symmetric ``|beta0|^(1/2) B |beta0|^(1/2)`` up to signs), whose discs stay
   balanced when beta0 equalizes very different diagonal entries of B;
   for a symmetric M and a positive diagonal beta0, alternatively (tried first) eigenvalue bounds on
   ``T = beta0^(-1/2) M beta0^(-1/2)``, linear in M, whose inverse is similar to ``B beta0``: Weyl (absolute) and
   Ostrowski (relative, ``mu in mu_c [1 - eta, 1 + eta]``, ``eta = || |T_c^(-1/2)| R_w |T_c^(-1/2)| ||_2``),
   so the real eigenvalues of ``B(z) beta0`` lie in ``[1/mu_max(z), 1/mu_min(z)]``, tested against K's real
   window (``weyl=True``, the default; the result records which test proved each cell);
4. those inflated discs are tested against K (the sound disc decision of :mod:`mpadrc.linear.region`); a
   cell that fails is bisected along its widest (normalized) coordinate that M depends on, up to ``max_cells``;
5. with ``include_A=True`` (a hold point ``q' = 0``, holding torque ``tau = N(q)``, of
   ``M(q) q'' + C(q, q') q' + N(q) = tau``, Eq. (1)), the A1, A0 terms too, by the small-gain theorem per
   cell (Zhou, Doyle & Glover, *Robust and Optimal Control*, 1996, Thm. 9.1): the exact loop at z is the
   centre's nominal loop (``B_c``, A1 = A0 = 0) closed through the constant
   ``Delta(z) = [A0(z)  A1(z)  B(z) - B_c]`` from ``[x; x'; u]`` to the acceleration, so it is stable for every
   z of the cell if the nominal loop is and ``sqrt(sum_k (a_k / w_k)^2) ||W T_c||_inf < 1``, where
   ``U = [|A0|  |A1|  E]`` bounds ``|Delta(z)|`` entrywise over the cell, ``a_k`` the spectral norm of its
   block k, ``T_c`` the nominal loop's transfer from a disturbance acceleration to ``[x; x'; u]`` and
   ``W = diag(w_k I)`` block weights (``Delta T = (Delta W^-1)(W T)``, and
   ``||[D_1 D_2 D_3]||^2 <= sum_k ||D_k||^2``); ``||W T_c||_inf`` is a certified upper bound
   (:func:`mpadrc.linear.hinf.hinf_bound`), the weights ``w_k^2 = a_k / t_k`` come from floating-point
   estimates ``t_k`` of the blocks' gains (then the test is about ``sum_k a_k t_k < 1``, Cauchy-Schwarz);
   the certified bound (strict bounded real lemma) also proves the nominal loop stable.
   ``A0(z) = B(z) dN/dq(z)`` (``x'' = -A1 x' - A0 x + B u``; at a hold point
   ``d/dq [B(q)(tau - N(q))] = -B dN/dq``), enclosed as ``(|B_c| + E) |dN/dq|`` with ``dN/dq``, the
   Hessian of the potential, enclosed by interval arithmetic; ``A1(z) = 0`` at ``q' = 0`` (the Coriolis term
   ``C(q, q') q'`` is quadratic in ``q'``, and there are no velocity-dependent forces).

If the eigenvalues of ``K`` at a cell's centre are outside K, the certificate stops there: with a
counterexample (fails) when the region's eigenvalue enclosures of ``M(z_c)^-1 beta0`` (the enclosure at the
point bounding the inverse) are proved outside K (:func:`refute_member`; with ``include_A`` this is not
attempted: no sound test of the full loop's instability, inconclusive with the floating-point estimate).

Scope
-----
:attr:`Certificate.covers` states what a certificate proves: with ``include_A=False``,
``eig(B(z) beta0)`` in K(p, omega0) for every z of the box at hold points, A1 = A0 = 0 dropped (so the exact
loop of the A1 = A0 = 0 model is stable at every z); with ``include_A=True``, the exact loop of the hold-point
linearization including A1, A0.  Floating-point steps bounded: the enclosures (outward rounding), the
residual of the floating-point inverse ``B_c M_c - I`` (added to ``|B_c| R``), every entrywise product and
sum (rounded up), spectral norms of nonnegative bounds (the Frobenius norm rounded up, or the SVD's largest
singular value times ``1 + 16 n eps``, backward-stable SVD), the symmetric eigenvalues of ``T_c`` (Weyl:
``8 eps |mu|_max``, backward-stable ``eigh``).  The region's decisions carry their own bounds
(:mod:`mpadrc.linear.region`); :class:`SampledLipschitzInertia` is an estimate (``rigorous`` False, and the
decision never holds).

Enclosures
----------
* :class:`SymbolicInertia`: interval arithmetic on the sympy expression of ``M(q, theta)`` (sums, products,
  integer and real powers, sin, cos), vectorized over cells, every operation rounded outward by one ulp
  (``numpy.nextafter``; sin and cos by four ulps): **rigorous**.  Any plant with a
  ``symbolic_model()`` (the arm, the rigid body, a study's plant) or an enclosure a study builds itself.
* :class:`ConstantInertia`: a plant with constant B (LinearPlant, Eq. 21): exact, one cell.
* :class:`SampledLipschitzInertia`: any plant of the protocol through ``inertia(q)`` only: a Lipschitz bound
  per coordinate estimated from central differences on a grid, times a safety factor 2.  **Not rigorous**
  (the result says so): use it when no symbolic model exists.

A set of matrices B without a plant model (an interval matrix, A0 and A1 bounded in norm only) is certified
by :func:`mpadrc.linear.bset.certify_set`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mpadrc.errors import InputError
from mpadrc.linear._checks import as_beta0, frozen, positive
from mpadrc.linear.decision import Decision, _plain
from mpadrc.linear.plant import as_linearization
from mpadrc.linear.region import StabilityRegion, stability_region

__all__ = [
    "SymbolicInertia",
    "ConstantInertia",
    "SampledLipschitzInertia",
    "CertificateCell",
    "Certificate",
    "certify",
    "plant_enclosure",
]


# --------------------------------------------------------------------------------------------- intervals
def _down(x):
    return np.nextafter(x, -np.inf)


def _up(x):
    return np.nextafter(x, np.inf)


def _imul(a, b):
    p = np.stack([a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]])
    return _down(p.min(axis=0)), _up(p.max(axis=0))


def _ipow_int(a, k: int):
    lo, hi = a
    if k == 0:
        return np.ones_like(lo), np.ones_like(lo)
    if k < 0:
        if np.any((lo <= 0) & (hi >= 0)):
            raise InputError("interval enclosure: division by an interval containing 0 (M singular on a cell?)")
        inv = (_down(1.0 / hi), _up(1.0 / lo))
        return _ipow_int(inv, -k)
    plo, phi = lo**k, hi**k
    if k % 2 == 1:
        return _down(plo), _up(phi)
    mx = np.maximum(plo, phi)
    mn = np.where((lo <= 0) & (hi >= 0), 0.0, np.minimum(plo, phi))
    return _down(mn), _up(mx)


def _isin(a):
    lo, hi = a
    slo, shi = np.sin(lo), np.sin(hi)
    mn, mx = np.minimum(slo, shi), np.maximum(slo, shi)
    k = np.ceil((lo - np.pi / 2) / (2 * np.pi))
    has_max = np.pi / 2 + 2 * np.pi * k <= hi
    k = np.ceil((lo + np.pi / 2) / (2 * np.pi))
    has_min = -np.pi / 2 + 2 * np.pi * k <= hi
    mx = np.where(has_max | (hi - lo >= 2 * np.pi), 1.0, mx)
    mn = np.where(has_min | (hi - lo >= 2 * np.pi), -1.0, mn)
    ulp = 4 * np.finfo(float).eps
    return np.maximum(mn - ulp, -1.0), np.minimum(mx + ulp, 1.0)


def _icos(a):
    return _isin((_down(a[0] + np.pi / 2), _up(a[1] + np.pi / 2)))


class _Compiled:
    """A sympy expression compiled to a list of interval operations (evaluated over many cells at once)."""

    def __init__(self, exprs, symbols) -> None:
        import sympy as sp

        self.sp = sp
        self.symbols = list(symbols)
        self.ops: list[tuple] = []
        self.index: dict = {}
        self.outputs = [self._node(e) for e in exprs]

    def _node(self, e) -> int:
        sp = self.sp
        if e in self.index:
            return self.index[e]
        op: tuple[Any, ...]
        if e.is_Symbol:
            if e not in self.symbols:
                raise InputError(f"the inertia expression has a symbol {e} with no value or interval")
            op = ("sym", self.symbols.index(e))
        elif e.is_Number:
            op = ("num", float(e))
        elif isinstance(e, sp.Add):
            op = ("add", tuple(self._node(a) for a in e.args))
        elif isinstance(e, sp.Mul):
            op = ("mul", tuple(self._node(a) for a in e.args))
        elif isinstance(e, sp.Pow):
            base = self._node(e.base)
            ex = e.exp
            if ex.is_Integer:
                op = ("powi", base, int(ex))
            elif ex.is_Number:
                op = ("powr", base, float(ex))
            else:
                raise InputError(f"interval enclosure: unsupported power {e}")
        elif isinstance(e, sp.sin):
            op = ("sin", self._node(e.args[0]))
        elif isinstance(e, sp.cos):
            op = ("cos", self._node(e.args[0]))
        else:
            raise InputError(f"interval enclosure: unsupported operation {type(e).__name__} in {e}")
        self.ops.append(op)
        k = len(self.ops) - 1
        self.index[e] = k
        return k

    def evaluate(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Enclosures ``(lo, hi)`` of every output over the boxes ``[lo, hi]`` (arrays (N, n_symbols))."""
        vals: list[tuple[np.ndarray, np.ndarray]] = []
        N = lo.shape[0]
        for op in self.ops:
            kind = op[0]
            if kind == "sym":
                v = (lo[:, op[1]], hi[:, op[1]])
            elif kind == "num":
                x = np.full(N, op[1])
                v = (_down(x), _up(x)) if not float(op[1]).is_integer() else (x, x)
            elif kind == "add":
                a = vals[op[1][0]]
                slo, shi = a[0].copy(), a[1].copy()
                for k in op[1][1:]:
                    slo, shi = _down(slo + vals[k][0]), _up(shi + vals[k][1])
                v = (slo, shi)
            elif kind == "mul":
                v = vals[op[1][0]]
                for k in op[1][1:]:
                    v = _imul(v, vals[k])
            elif kind == "powi":
                v = _ipow_int(vals[op[1]], op[2])
            elif kind == "powr":
                b = vals[op[1]]
                if np.any(b[0] < 0):
                    raise InputError("interval enclosure: real power of a possibly negative interval")
                r = op[2]
                a0, a1 = b[0] ** r, b[1] ** r
                v = (_down(np.minimum(a0, a1)), _up(np.maximum(a0, a1)))
            elif kind == "sin":
                v = _isin(vals[op[1]])
            else:
                v = _icos(vals[op[1]])
            vals.append(v)
        outs_lo = np.stack([vals[k][0] for k in self.outputs], axis=1)
        outs_hi = np.stack([vals[k][1] for k in self.outputs], axis=1)
        return outs_lo, outs_hi


# --------------------------------------------------------------------------------------------- enclosures
@dataclass(frozen=True, eq=False)
class SymbolicInertia:
    """A rigorous enclosure of ``M(q, theta)`` from its sympy expression (interval arithmetic).

    Parameters
    ----------
    M : sympy.Matrix (n, n)
        The inertia matrix.
    q : sequence of sympy.Symbol
        The joint coordinates (the first n coordinates of a cell).
    params : dict
        ``{symbol: value}`` for fixed parameters and ``{symbol: (lo, hi)}`` for uncertain ones (those become
        coordinates of the cells, after q, in the order given).
    rigorous : bool
        True (interval arithmetic with outward rounding).
    stiffness : compiled Hessian of the potential, or None
        With a ``potential`` given to :meth:`create`: ``dN/dq`` (N = grad V) for :meth:`enclose_stiffness`
        (what ``certify(..., include_A=True)`` needs); None: A0 unknown.
    """

    M: Any  # sympy.Matrix (n, n)
    q: tuple
    params: dict
    compiled: _Compiled = field(repr=False)
    names: tuple[str, ...]
    box_lo: np.ndarray
    box_hi: np.ndarray
    depends: np.ndarray
    symmetric: bool = False
    rigorous: bool = True
    label: str = "interval arithmetic on the symbolic M"
    stiffness: _Compiled | None = field(default=None, repr=False)

    @classmethod
    def create(cls, M, q, params: dict, *, potential=None) -> SymbolicInertia:
        """Compile a symbolic inertia matrix for interval enclosures.

        Parameters
        ----------
        M : sympy Matrix (n, n)
            The inertia matrix in the symbols ``q`` and those of ``params``.
        q : sequence of n sympy symbols
            The coordinates.
        params : dict
            Symbol -> a number (fixed) or a pair ``(lo, hi)`` (an uncertain parameter, which becomes a
            coordinate of the certificate's cells after ``q``).
        potential : sympy expression, optional
            The potential ``V(q)`` of ``N = dV/dq`` (0 for none): its Hessian ``dN/dq`` is compiled too, for
            the stiffness ``A0 = B dN/dq`` of a hold point (:meth:`enclose_stiffness`).  None: A0 unknown.
        """
        import sympy as sp

        M = sp.Matrix(M)
        n = M.shape[0]
        if M.shape != (n, n) or len(q) != n:
            raise InputError(f"M must be n x n with n = len(q), got {M.shape} and {len(q)} coordinates")
        fixed = {k: v for k, v in params.items() if np.ndim(v) == 0}
        unc = [(k, v) for k, v in params.items() if np.ndim(v) == 1]
        Ms = M.subs({k: sp.Float(float(v), 17) for k, v in fixed.items()})
        syms = list(q) + [k for k, _ in unc]
        entries = list(Ms)
        derivs = [e.diff(v) for v in syms for e in entries]
        comp = _Compiled(entries + derivs, syms)
        free = set().union(*[e.free_symbols for e in Ms])
        depends = np.array([s in free for s in syms])
        lo = np.array([float(v[0]) for _, v in unc])
        hi = np.array([float(v[1]) for _, v in unc])
        if np.any(lo > hi):
            raise InputError("parameter intervals must have lo <= hi")
        symmetric = all(sp.expand(Ms[i, j] - Ms[j, i]) == 0 for i in range(n) for j in range(i))
        stiff = None
        if potential is not None:
            V = sp.sympify(potential).subs({k: sp.Float(float(v), 17) for k, v in fixed.items()})
            hess = [V.diff(a).diff(b) for a in q for b in q]
            stiff = _Compiled([sp.Float(0) if h == 0 else h for h in hess], syms)
        return cls(
            M=Ms,
            q=tuple(q),
            params=dict(params),
            compiled=comp,
            names=tuple(str(s) for s in syms),
            box_lo=frozen(lo),
            box_hi=frozen(hi),
            depends=frozen(depends, bool),
            symmetric=symmetric,
            stiffness=stiff,
        )

    def enclose_stiffness(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """``S`` (N, n, n) with ``|dN/dq (z)| <= S`` entrywise for every z in each box ``[lo, hi]`` (arrays
        (N, n_coords)): the Hessian of the potential by interval arithmetic (InputError without a potential)."""
        if self.stiffness is None:
            raise InputError(
                "the enclosure has no potential: build it with SymbolicInertia.create(..., potential=V) to bound A0"
            )
        lo, hi = np.atleast_2d(lo), np.atleast_2d(hi)
        elo, ehi = self.stiffness.evaluate(lo, hi)
        n = len(self.q)
        return np.maximum(np.abs(elo), np.abs(ehi)).reshape(lo.shape[0], n, n)

    def enclose(self, lo: np.ndarray, hi: np.ndarray):
        """``(M_c, R, contrib)``: ``|M(z) - M_c| <= R`` entrywise for every z in each box ``[lo, hi]``
        (``lo``, ``hi`` (N, n_coords); ``M_c``, ``R`` (N, n, n)),
        ``M_c = M(z_c)`` at the box's centre.

        ``R`` is the smaller of two rigorous bounds: the mean-value form
        ``sum_k max|dM/dz_k over the box| |z_k - z_c,k|`` (derivatives enclosed by interval arithmetic), and the
        direct interval enclosure of M re-centred on ``M(z_c)``.  ``contrib`` (N, n_coords, n, n): each
        coordinate's share ``max|dM/dz_k| h_k`` (where to split)."""
        lo, hi = np.atleast_2d(lo), np.atleast_2d(hi)
        N, nz = lo.shape
        zc = 0.5 * (lo + hi)
        h = _up(np.maximum(hi - zc, zc - lo))
        elo, ehi = self.compiled.evaluate(lo, hi)
        clo, chi = self.compiled.evaluate(zc, zc)
        n2 = len(self.M)
        n = int(round(math.sqrt(n2)))
        Mc_lo, Mc_hi = clo[:, :n2], chi[:, :n2]
        Mc = 0.5 * (Mc_lo + Mc_hi)
        cen_err = _up(0.5 * (Mc_hi - Mc_lo))
        D = np.maximum(np.abs(elo[:, n2:]), np.abs(ehi[:, n2:])).reshape(N, nz, n2)
        contrib_e = _up(D * h[:, :, None])
        R_mv = _up(contrib_e.sum(axis=1) + cen_err)
        R_dir = _up(np.maximum(ehi[:, :n2] - Mc, Mc - elo[:, :n2]) + cen_err)
        R = np.minimum(R_mv, R_dir)
        return Mc.reshape(N, n, n), R.reshape(N, n, n), contrib_e.reshape(N, nz, n, n)

    def inertia(self, z: np.ndarray) -> np.ndarray:
        """M at one point z (for tests)."""
        z = np.asarray(z, float)[None]
        return self.enclose(z, z)[0][0]


@dataclass(frozen=True, eq=False)
class ConstantInertia:
    """A constant M (a LinearPlant's ``B^-1``): no variation, exact.  ``A0``, ``A1`` (n, n): the plant's
    constant stiffness and damping of Eq. (21), for ``certify(..., include_A=True)`` (None: unknown)."""

    M: np.ndarray
    names: tuple[str, ...]
    box_lo: np.ndarray = field(default_factory=lambda: np.zeros(0))
    box_hi: np.ndarray = field(default_factory=lambda: np.zeros(0))
    depends: np.ndarray | None = None
    rigorous: bool = True
    label: str = "constant inertia (exact)"
    A0: np.ndarray | None = None
    A1: np.ndarray | None = None

    @property
    def symmetric(self) -> bool:
        """Whether M equals its transpose."""
        return bool(np.array_equal(self.M, np.asarray(self.M).T))

    def enclose(self, lo, hi):
        """``(M, 0, None)`` for every box ``[lo, hi]`` (arrays (N, n_coords) of the boxes' corners)."""
        N = np.atleast_2d(lo).shape[0]
        return np.broadcast_to(self.M, (N, *self.M.shape)).copy(), np.zeros((N, *self.M.shape)), None

    def inertia(self, z):
        """The constant M (whatever the point ``z``)."""
        return np.array(self.M)


@dataclass(frozen=True, eq=False)
class SampledLipschitzInertia:
    """Any ``inertia(q)``: ``|M(z) - M(z_c)| <= sum_k L_k h_k`` with per-coordinate Lipschitz matrices L_k
    estimated by central differences on a grid of the working range, times ``safety``.  Not rigorous."""

    fn: object
    names: tuple[str, ...]
    L: np.ndarray  # (n_coords, n, n)
    box_lo: np.ndarray = field(default_factory=lambda: np.zeros(0))
    box_hi: np.ndarray = field(default_factory=lambda: np.zeros(0))
    depends: np.ndarray | None = None
    symmetric: bool = False
    rigorous: bool = False
    label: str = "Lipschitz bound estimated from sampled central differences (x2): not rigorous"

    @classmethod
    def create(cls, fn, q_lo, q_hi, *, points: int = 9, safety: float = 2.0) -> SampledLipschitzInertia:
        """Estimate the Lipschitz matrices of ``fn`` over the box ``[q_lo, q_hi]``.

        Parameters
        ----------
        fn : callable
            ``q -> M(q)``, the plant's inertia (``(n, n)`` for a point of ``q``).
        q_lo, q_hi : array_like (n_coords,)
            Corners of the working range of ``q`` (the plant's units, rad for angles).
        points : int
            Grid points per coordinate at which central differences are taken.
        safety : float
            Factor on the largest sampled difference quotient.
        """
        q_lo, q_hi = np.asarray(q_lo, float), np.asarray(q_hi, float)
        nq = q_lo.size
        grids = np.meshgrid(*[np.linspace(a, b, points) for a, b in zip(q_lo, q_hi, strict=True)], indexing="ij")
        Q = np.stack([g.ravel() for g in grids], axis=1)
        M0 = np.asarray(fn(Q[0]))
        L = np.zeros((nq, *M0.shape))
        for k in range(nq):
            h = 1e-6 * max(1.0, q_hi[k] - q_lo[k])
            for z in Q:
                e = np.zeros(nq)
                e[k] = h
                d = np.abs(np.asarray(fn(z + e)) - np.asarray(fn(z - e))) / (2 * h)
                L[k] = np.maximum(L[k], d)
        sym = all(np.array_equal(np.asarray(fn(z)), np.asarray(fn(z)).T) for z in Q[:: max(1, len(Q) // 20)])
        return cls(
            fn=fn,
            names=tuple(f"q[{i}]" for i in range(nq)),
            L=frozen(safety * L),
            depends=frozen(np.any(L > 0, axis=(1, 2)), bool),
            symmetric=sym,
        )

    def enclose(self, lo, hi):
        """``(M(z_c), sum_k L_k h_k, contrib)`` (estimated) for each box ``[lo, hi]`` (arrays (N, n_coords)),
        ``z_c`` its centre and ``h_k`` its half-widths."""
        lo, hi = np.atleast_2d(lo), np.atleast_2d(hi)
        c = 0.5 * (lo + hi)
        h = 0.5 * (hi - lo)
        mids = np.stack([np.asarray(self.fn(z)) for z in c])
        rad = np.einsum("nk,kij->nij", h, self.L)
        contrib = h[:, :, None, None] * self.L[None]
        return mids, rad, contrib

    def inertia(self, z):
        """M at one point ``z`` (n_coords,)."""
        return np.asarray(self.fn(z))


def plant_enclosure(plant, *, param_box: dict | None = None):
    """The best enclosure available for a plant of the protocol: constant for a LinearPlant (B square), else
    :class:`SampledLipschitzInertia` over ``plant.working_range`` (not rigorous; a symbolic model gives a
    rigorous :class:`SymbolicInertia`).

    Parameters
    ----------
    plant : Plant
        A plant of the protocol (a LinearPlant, or one with ``inertia(q)`` and ``working_range``).
    param_box : dict, optional
        Uncertain parameters; refused (InputError) here, since ``inertia(q)`` alone has none: build a
        :class:`SymbolicInertia` for a parameter box.
    """
    B = getattr(plant, "B", None)
    if B is not None and not callable(B) and np.ndim(B) == 2 and np.shape(B)[0] == np.shape(B)[1]:
        a0, a1 = getattr(plant, "A0", None), getattr(plant, "A1", None)
        return ConstantInertia(
            M=frozen(np.linalg.inv(np.asarray(B, float))),
            names=tuple(f"q[{i}]" for i in range(np.shape(B)[0])),
            depends=frozen(np.zeros(np.shape(B)[0]), bool),
            A0=None if a0 is None else frozen(np.asarray(a0, float)),
            A1=None if a1 is None else frozen(np.asarray(a1, float)),
        )
    wr = plant.working_range
    if param_box:
        raise InputError("a parameter box needs a symbolic inertia (SymbolicInertia); inertia(q) alone has none")
    return SampledLipschitzInertia.create(plant.inertia, wr.q_lo, wr.q_hi)


# --------------------------------------------------------------------------------------------- certificate
def _floats(x) -> tuple[float, ...]:
    return tuple(float(v) for v in x)


@dataclass(frozen=True)
class CertificateCell:
    """One cell: its box, the bound on ``||B(z) - B_c||_2``, and the test result."""

    lo: tuple[float, ...]
    hi: tuple[float, ...]
    dB: float
    certified: bool
    reason: str


@dataclass(frozen=True, eq=False)
class Certificate:
    """Result of :func:`certify`.

    Attributes
    ----------
    certified : bool
        Every cell proved (discs of B(z) beta0 inside K for every z of the range).
    rigorous : bool
        Whether the enclosure of M is rigorous (interval arithmetic / constant) or estimated.
    n_cells : int
        Cells proved (certified) or examined (not).
    failing : CertificateCell or None
        The first cell that could not be proved at the refinement limit, or the counterexample cell.
    counterexample : bool
        At the failing cell's centre the eigenvalues of B beta0 are outside K: the exact loop (A1 = A0 = 0
        part of the plant's local model) is unstable there, for certain.
    centre_max_real_part : float or None
        Exact MP-ADRC loop (B only) at the failing cell's centre: max Re of the poles, rad/s.
    worst_dB_rel : float
        Largest ``dB / ||B_c||`` over the proved cells.
    seconds : float
        Wall time.
    proved_by : dict
        Cells proved by each test (``"weyl"``, a disc family, ``"small gain"``).
    covers : str
        Exactly what is proved when the decision holds (the model, the points, the terms dropped) and which
        floating-point steps are bounded.
    decision : Decision or None
        The verdict: holds (margin: the smallest relative margin of the cells' tests), fails (the
        counterexample point, checked), or inconclusive (budget exhausted, a cell undecided, an estimated
        enclosure).
    include_A : bool
        Whether the A1, A0 terms are part of what is proved.
    """

    certified: bool
    rigorous: bool
    enclosure: str
    names: tuple[str, ...]
    box_lo: np.ndarray
    box_hi: np.ndarray
    p: float
    omega0: float
    beta0: np.ndarray
    n_cells: int
    max_depth: int
    failing: CertificateCell | None
    counterexample: bool
    centre_max_real_part: float | None
    worst_dB_rel: float
    seconds: float
    reason: str
    proved_by: dict | None = None
    scan_points: int = 0
    scan_unstable: int = 0
    scan_worst_point: tuple[float, ...] | None = None
    scan_worst_max_real_part: float | None = None
    covers: str = ""
    decision: Decision | None = None
    include_A: bool = False

    def as_dict(self) -> dict:
        """The certificate as plain JSON values (lists, floats, None; a non-finite float as None)."""
        f = (
            None
            if self.failing is None
            else {
                "lo": list(self.failing.lo),
                "hi": list(self.failing.hi),
                "dB": self.failing.dB,
                "reason": self.failing.reason,
            }
        )
        out = {
            "certified": self.certified,
            "rigorous": self.rigorous,
            "enclosure": self.enclosure,
            "coordinates": list(self.names),
            "box_lo": self.box_lo.tolist(),
            "box_hi": self.box_hi.tolist(),
            "p": self.p,
            "omega0": self.omega0,
            "beta0": self.beta0.tolist(),
            "n_cells": self.n_cells,
            "max_depth": self.max_depth,
            "failing_cell": f,
            "counterexample": self.counterexample,
            "centre_max_real_part": self.centre_max_real_part,
            "worst_dB_rel": self.worst_dB_rel,
            "seconds": self.seconds,
            "reason": self.reason,
            "proved_by": dict(self.proved_by or {}),
            "scan": {
                "points": self.scan_points,
                "unstable": self.scan_unstable,
                "worst_point": None if self.scan_worst_point is None else list(self.scan_worst_point),
                "worst_max_real_part": self.scan_worst_max_real_part,
            },
            "covers": self.covers,
            "include_A": self.include_A,
            "decision": None if self.decision is None else self.decision.as_dict(),
        }
        return _plain(out)


_EPS = float(np.finfo(float).eps)


def _disc_ok(region: StabilityRegion, c: complex, r: float) -> Decision:
    """The closed disc ``|lambda - c| <= r`` inside K, as a :class:`Decision` (the region's sound disc decision;
    its margin is relative to ``|c| + r`` when the region gives it in rad/s)."""
    decide = getattr(region, "disc_decision", None)
    if decide is not None:
        return decide(complex(c), float(r))
    ok = region.disc_inside(complex(c), float(r))  # the grid test: the estimate of an unsound check
    cond = "disc inside K"
    if ok:
        return Decision.undecided(cond, "disc test on a grid of the boundary (not a proof)", estimate="inside")
    return Decision.undecided(cond, "disc test on a grid of the boundary (not a proof)", estimate="outside")


def _hinf_upper(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> tuple[float, bool]:
    """``(upper, certified)``: an upper bound of ``||C (sI - A)^-1 B||_inf`` (A Hurwitz, D = 0) and whether it is
    guaranteed (:func:`mpadrc.linear.hinf.hinf_bound`; without it, the floating-point bisection of
    :func:`mpadrc.linear.theorem.hinf_norm`, not certified)."""
    try:
        from mpadrc.linear.hinf import hinf_bound
    except ImportError:
        from mpadrc.linear.theorem import hinf_norm

        try:
            return float(hinf_norm(A, B, C)[1]), False
        except InputError:
            return math.inf, False
    hb = hinf_bound(A, B, C)
    return float(hb.upper), bool(hb.certified)


def _norm2_up(X: np.ndarray) -> float:
    """An upper bound of the spectral norm of a nonnegative matrix ``X`` (which bounds ``||Y||_2`` for every
    ``|Y| <= X``): the smaller of the Frobenius norm rounded up and the largest singular value times
    ``1 + 16 n eps`` (a backward-stable SVD computes it to a relative ``O(n eps)``)."""
    X = np.asarray(X, float)
    if X.size == 0 or not np.any(X):
        return 0.0
    fro = float(_up(math.sqrt(float(_up(np.sum(_up(X * X)))))))
    fro = float(_up(fro * (1 + 4 * X.size * _EPS)))  # the rounded sum of squares
    sv = float(np.linalg.svd(X, compute_uv=False)[0]) * (1 + 16 * max(X.shape) * _EPS)
    return min(fro, float(_up(sv)))


def _inverse_bound(Mc: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray | None, float]:
    """``(B_c, E, eta)``: ``B_c`` the floating-point inverse of ``M_c`` and ``|M(z)^-1 - B_c| <= E`` for every
    ``|M(z) - M_c| <= R`` (None when ``eta >= 1``).

    With ``G = B_c M(z) - I`` (``|G| <= |B_c M_c - I| + |B_c| R =: Gb``, the residual enclosed with
    ``4 n eps |B_c| |M_c|`` for its rounding), ``eta = ||Gb||_2 < 1`` gives
    ``M(z)^-1 = (I + G)^-1 B_c`` and ``M(z)^-1 - B_c = -G B_c + G^2 (I + G)^-1 B_c``, hence
    ``E = Gb |B_c| + eta^2 ||B_c||_2 / (1 - eta)`` (Neumann series; Horn & Johnson, *Matrix Analysis*,
    Sec. 5.8)."""
    n = Mc.shape[0]
    Bc = np.linalg.inv(Mc)
    absB = np.abs(Bc)
    F = np.abs(Bc @ Mc - np.eye(n)) + 4 * n * _EPS * (absB @ np.abs(Mc))
    Gb = _up(_up(F) + _up(absB @ R) * (1 + 2 * n * _EPS))
    eta = _norm2_up(Gb)
    if eta >= 1.0:
        return Bc, None, eta
    nB = _norm2_up(absB)
    E = _up(_up(Gb @ absB) * (1 + 2 * n * _EPS) + eta * eta * nB / (1.0 - eta) * (1 + 4 * _EPS))
    return Bc, E, eta


def _nominal_blocks(Bc: np.ndarray, p: float, omega0: float, b0: np.ndarray):
    """The nominal loop at ``B_c`` (A1 = A0 = 0) and its transfers from the disturbance acceleration to
    ``x``, ``x'`` and ``u`` as ``(A, B_g, [C_x, C_x', C_u])`` (the realization of
    :func:`mpadrc.linear.closed_loop`, whose ``u`` has no feed-through from the disturbance)."""
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear.loop import closed_loop

    n = Bc.shape[0]
    loop = closed_loop(Bc, mp_adrc(p, omega0, b0, n=n))
    A = np.asarray(loop.A)
    ns = A.shape[0]
    Bg = np.asarray(loop.B)[:, 3 * n : 4 * n]
    if np.any(np.asarray(loop.D)[n : 2 * n, 3 * n : 4 * n]):
        raise AssertionError("closed_loop: u has a feed-through from the disturbance")
    Cx = np.zeros((n, ns))
    Cx[:, :n] = np.eye(n)
    Cv = np.zeros((n, ns))
    Cv[:, n : 2 * n] = np.eye(n)
    Cu = np.asarray(loop.C)[n : 2 * n]
    return loop, A, Bg, [Cx, Cv, Cu]


#: The reason of a small-gain decision whose bound is below 1 in floating point but not certified (bisection
#: cannot help).
UNCERTIFIED = "the H-infinity upper bound is not certified"


def _grid_gains(A: np.ndarray, Bg: np.ndarray, Cs: list, n_freq: int = 48) -> list[float]:
    """Floating-point values of ``max_w sigma_max(C_k (j w I - A)^-1 B_g)`` over a logarithmic frequency grid
    spanning A's eigenvalues (and w = 0): estimates of each ``||C_k (sI - A)^-1 B_g||_inf`` from below (used for
    weights and to skip a certified bound that cannot pass; never as an upper bound)."""
    ev = np.abs(np.linalg.eigvals(A))
    ev = ev[ev > 0]
    w = np.concatenate([[0.0], np.geomspace(ev.min() / 10, ev.max() * 10, n_freq)]) if ev.size else np.zeros(1)
    ns = A.shape[0]
    X = np.linalg.solve(1j * w[:, None, None] * np.eye(ns)[None] - A[None], np.broadcast_to(Bg, (w.size, *Bg.shape)))
    return [float(np.max(np.linalg.svd(C[None] @ X, compute_uv=False)[:, 0])) for C in Cs]


def small_gain_cell(
    Bc: np.ndarray, blocks: list, p: float, omega0: float, b0: np.ndarray, region: StabilityRegion
) -> Decision:
    """Decide the exact loop stable for every ``Delta`` with ``|Delta_k| <= blocks[k]`` entrywise (or, for a
    float entry of ``blocks``, ``||Delta_k||_2 <= blocks[k]``), ``Delta = [Delta_x  Delta_x'  Delta_u]``
    closing the nominal loop at ``B_c`` from ``[x; x'; u]`` to the acceleration (the small-gain theorem: module
    docstring, step 5).

    Parameters
    ----------
    Bc : (n, n)
        The nominal B (the cell's centre).
    blocks : list of three (n, n) nonnegative arrays or floats
        Bounds of the blocks of Delta (A0, A1, B - B_c).
    p, omega0 : float
        MP-ADRC gains, rad/s.
    b0 : (n, n)
        beta0.
    region : StabilityRegion
        K(p, omega0), for the nominal loop's stability (eigenvalues of ``B_c beta0`` in K).
    """
    cond = "small gain: sup ||Delta|| ||T_c||_inf < 1 over the cell"
    a = [float(b) if np.ndim(b) == 0 else _norm2_up(b) for b in blocks]
    mem = region.membership(np.linalg.eigvals(Bc @ b0))
    if not np.all(mem.inside):
        return Decision.undecided(
            cond, "the nominal loop at the centre is not proved stable (eigenvalues of B_c beta0 not all inside K)"
        )
    if not any(a):
        return Decision.proved(cond, 1.0, "1 - sup ||Delta|| ||T||", reason="Delta = 0")
    _loop, A, Bg, Cs = _nominal_blocks(Bc, p, omega0, b0)
    used = [k for k, ak in enumerate(a) if ak > 0]
    if len(used) == 1:
        w = {used[0]: 1.0}
    else:  # block weights w_k^2 = a_k / t_k from floating-point estimates of t_k (any w > 0 is valid)
        t_est = _grid_gains(A, Bg, [Cs[k] for k in used])
        w = {k: math.sqrt(a[k] / max(t, 1e-300)) for k, t in zip(used, t_est, strict=True)}
    CW = np.vstack([w[k] * Cs[k] for k in used])
    scale = math.sqrt(float(_up(sum(float(_up((a[k] / w[k]) ** 2)) for k in used))))
    low = scale * _grid_gains(A, Bg, [CW])[0]
    if low >= 1.0:  # the grid value is below ||W T||_inf: no upper bound can pass
        return Decision.undecided(
            cond,
            "the small-gain bound is not below 1",
            estimate=f"gain at least {low:.3g} (frequency grid, floating point)",
        )
    tau, certified = _hinf_upper(A, Bg, CW)
    gain = float(_up(scale * tau * (1 + 8 * _EPS)))
    est = (
        f"gain bound {gain:.3g} (||Delta_k|| <= {[float(f'{x:.3g}') for x in a]}, block weights "
        f"{[float(f'{w.get(k, 0.0):.3g}') for k in range(3)]}, ||W T||_inf <= {tau:.3g})"
    )
    if not math.isfinite(gain) or gain >= 1.0:
        return Decision.undecided(cond, "the small-gain bound is not below 1", estimate=est)
    if not certified:
        return Decision.undecided(cond, UNCERTIFIED, estimate=est)
    return Decision.proved(cond, 1.0 - gain, "1 - sup ||Delta|| ||T||", reason=est)


def _loop_estimate(B: np.ndarray, b0: np.ndarray, p: float, omega0: float, *, A1=None, A0=None) -> tuple[float, float]:
    """``(max Re, its first-order error bound)`` of the exact MP-ADRC loop's poles on ``B`` (``A1``, ``A0``):
    what floating point says (:func:`mpadrc.linear.closed_loop`), for a witness's record, not a proof."""
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear.loop import closed_loop

    loop = closed_loop(as_linearization(B, A1=A1, A0=A0), mp_adrc(p, omega0, b0, n=B.shape[0]))
    k = int(np.argmax(np.asarray(loop.eig.values).real))
    return float(np.asarray(loop.eig.values)[k].real), float(np.asarray(loop.eig.error_bound)[k])


def refute_member(
    B: np.ndarray, b0: np.ndarray, p: float, omega0: float, region: StabilityRegion, error: np.ndarray | None = None
) -> tuple[Decision, dict]:
    """Try to prove the exact loop (A1 = A0 = 0) on every matrix within ``error`` of ``B`` unstable: the region's
    eigenvalue decision (:meth:`StabilityRegion.eigenvalue_decision`) on ``fl(B beta0)``, its rounding
    (``2 n eps |B| |beta0|``) and ``error |beta0|`` added; it *fails* when a component of eigenvalue enclosures
    lies outside K.  Returns that decision and a witness (the matrix, the eigenvalue, and the loop's
    floating-point rightmost pole, for the record).

    Parameters
    ----------
    B : (n, n)
        The matrix (a member of the set, or the floating-point value of ``M(z)^-1``).
    b0 : (n, n)
        beta0.
    p, omega0 : float
        MP-ADRC gains, rad/s.
    region : StabilityRegion
        K(p, omega0).
    error : (n, n), optional
        Entrywise bound of ``|B_true - B|`` (default 0: B exact).
    """
    n = B.shape[0]
    ab0 = np.abs(b0)
    EK = _up(2 * n * _EPS * (np.abs(B) @ ab0))
    if error is not None:
        EK = _up(EK + _up(np.asarray(error) @ ab0) * (1 + 2 * n * _EPS))
    dec = region.eigenvalue_decision(B @ b0, EK)
    re, err = _loop_estimate(B, b0, p, omega0)
    wit = {
        "B": np.asarray(B, float).tolist(),
        **dict(dec.witness or {}),
        "loop_max_real_part_float": re,
        "loop_error_estimate": err,
    }
    return dec, wit


def _rel_margin(d: Decision, c: complex, r: float) -> float:
    """A proved disc decision's margin relative to ``|c| + r`` (when the region gives it in rad/s)."""
    if d.margin is None:
        return 0.0
    m = float(d.margin)
    return m / (abs(c) + r) if d.margin_unit == "rad/s" and abs(c) + r > 0 else m


def _discs_inside(region: StabilityRegion, Kc: np.ndarray, EK: np.ndarray, D: np.ndarray | None = None) -> Decision:
    """Inflated discs: ``EK >= |K(z) - K_c|`` entrywise moves centre i by ``EK_ii`` and grows radius i by
    ``sum_{j != i} EK_ij`` (rows) or ``sum_{j != i} EK_ji`` (columns).  With a positive diagonal ``D`` also the
    rows of the similar matrix ``D^-1 K D`` (same eigenvalues; ``|D^-1 dK D| <= D^-1 EK D``).  Holds (the
    family in ``reason``, the smallest relative disc margin) when every disc of one family is proved inside K;
    the radii are summed with upward rounding."""
    n = Kc.shape[0]
    fams = [("rows", Kc, EK, 1), ("columns", Kc, EK, 0)]
    if D is not None:
        Ks = Kc * (D[None, :] / D[:, None])
        Es = _up(EK * (D[None, :] / D[:, None]))
        fams.append(("rows of D^-1 B beta0 D", Ks, Es, 1))
    cond = "every inflated Gershgorin disc of one family inside K"
    reasons = []
    for fam, M, E, axis in fams:
        A = np.abs(M)
        off = A - np.diag(np.diag(A))
        radii = _up(_up(off.sum(axis=axis)) * (1 + n * _EPS) + _up(E.sum(axis=axis)) * (1 + n * _EPS))
        d = np.diag(M)
        margins = []
        for i in range(n):
            di = _disc_ok(region, complex(d[i]), float(radii[i]))
            if not di.holds:
                reasons.append(f"{fam}: disc {i} {di.status}")
                break
            margins.append(_rel_margin(di, complex(d[i]), float(radii[i])))
        else:
            return Decision.proved(cond, min(margins), "relative", reason=fam)
    return Decision.undecided(cond, "; ".join(reasons) or "no disc family")


def _weyl_inside(window, Mc: np.ndarray, R: np.ndarray, dg: np.ndarray) -> float | None:
    """Symmetric M, positive diagonal beta0: ``B beta0`` is similar to ``T^-1``, ``T = beta0^(-1/2) M beta0^(-1/2)``,
    which is *linear* in M: ``|T(z) - T_c| <= R_w = R / sqrt(beta_i beta_j)`` entrywise.  Two rigorous bounds on
    the eigenvalues mu of ``T(z)``, intersected: Weyl, ``|mu - mu_c| <= ||R_w||_2``; and Ostrowski (relative:
    ``T(z) = T_c^(1/2) (I + X) T_c^(1/2)``, ``||X||_2 <= eta = || |T_c^(-1/2)| R_w |T_c^(-1/2)| ||_2``),
    ``mu in mu_c [1 - eta, 1 + eta]``.  The (real) eigenvalues ``1/mu`` of ``B(z) beta0`` must then sit inside one
    interval of K's real window.  Returns the relative margin ``min(lo/a - 1, 1 - hi/b)`` to that interval
    ``(a, b)`` (> 0), or None."""
    w = 1.0 / np.sqrt(dg)
    Rw = R * np.outer(w, w)
    T = Mc * np.outer(w, w)
    T = 0.5 * (T + T.T)
    mu, V = np.linalg.eigh(T)
    tiny = 8 * np.finfo(float).eps * float(np.max(np.abs(mu)))  # eigh is backward stable
    if mu[0] <= tiny:
        return None
    eps = float(np.linalg.norm(Rw, 2)) * (1 + 1e-12) + tiny
    lo_mu, hi_mu = mu[0] - eps, mu[-1] + eps
    Ti = np.abs(V @ np.diag(1.0 / np.sqrt(mu)) @ V.T)
    eta = float(np.linalg.norm(Ti @ Rw @ Ti, 2)) * (1 + 1e-9) + 1e-12
    if eta < 1.0:
        lo_mu, hi_mu = max(lo_mu, mu[0] * (1 - eta)), min(hi_mu, mu[-1] * (1 + eta))
    if lo_mu <= 0:
        return None
    lo, hi = float(_down(1.0 / hi_mu)), float(_up(1.0 / lo_mu))
    for a, b in window:
        if a < lo and hi < b:
            return min(lo / a - 1.0 if a > 0 else 1.0, 1.0 - hi / b if math.isfinite(b) else 1.0)
    return None


_FLOAT_STEPS = (
    "bounded floating-point steps: the enclosure of M (outward rounding), the residual of the "
    "floating-point inverse, entrywise products and sums rounded up, spectral norms of nonnegative "
    "bounds (Frobenius rounded up or SVD x (1 + 16 n eps)), eigh of T_c (Weyl, 8 eps |mu|_max); the "
    "region's decisions and real window carry their own bounds"
)


def _covers(names, include_A: bool, rigorous: bool) -> str:
    z = ", ".join(names) or "(none)"
    base = (
        f"eig(B(z) beta0) in K(p, omega0) for every z = ({z}) in the box, at hold points q' = 0, A1 = A0 = 0 dropped"
        if not include_A
        else f"the exact loop of the hold-point linearization for every z = ({z}) in the box, at hold points "
        "q' = 0, including the A1, A0 terms at hold points (small gain per cell; A0 = B dN/dq, A1 = 0 for "
        "M q'' + C q' + N = tau without velocity-dependent forces, or a linear plant's constant A1, A0)"
    )
    if not rigorous:
        base += "; the enclosure of M is estimated (not rigorous): nothing is proved"
    return f"{base}; {_FLOAT_STEPS}"


def certify(
    plant,
    p: float,
    omega0: float,
    beta0,
    *,
    q_lo=None,
    q_hi=None,
    initial=None,
    max_cells: int = 20000,
    max_depth: int = 40,
    scan: int = 0,
    weyl: bool = True,
    include_A: bool = False,
) -> Certificate:
    """Prove the discs of ``B(z) beta0`` inside K(p, omega0) for every z in ``[q_lo, q_hi] x`` the enclosure's
    parameter box (see the module docstring), and with ``include_A`` the exact hold-point loop.

    Parameters
    ----------
    plant : Plant, or SymbolicInertia, ConstantInertia or SampledLipschitzInertia
        A plant of the protocol (its enclosure is :func:`plant_enclosure`, its
        range ``working_range`` unless ``q_lo``/``q_hi`` are given), or the
        enclosure itself: how M varies over a cell.
    p, omega0 : float
        MP-ADRC gains, rad/s.
    beta0 : scalar, list of n, or (n, n)
        Output gain of Eq. (27).
    q_lo, q_hi : array (n,)
        The range of q (default: a plant's ``working_range``; required with an enclosure).
    initial : sequence of int, optional
        Initial cells per coordinate (default 1 each; coordinates M does not depend on are never split).
    max_cells : int
        Refinement budget (cells examined).
    max_depth : int
        Largest number of bisections of one cell.
    weyl : bool
        For a symmetric M (every mechanical plant) and a positive diagonal beta0, first try Weyl's bound on
        ``beta0^(-1/2) M beta0^(-1/2)`` (module docstring, step 3) against K's real window (default True;
        False: Gershgorin discs only, the paper's terms).
    scan : int
        Also scan a full-factorial grid of ``scan`` points per coordinate (0: none) with the exact test for
        A1 = A0 = 0 (eigenvalues of B beta0 in K, i.e. the loop's stability): where a certificate fails, this
        says whether the exact loop is unstable somewhere else on the range.
    include_A : bool
        Also prove the A1, A0 terms, cell by cell by the small-gain theorem (module docstring, step 5): needs a
        :class:`SymbolicInertia` built with its ``potential`` or a :class:`ConstantInertia` with ``A0``,
        ``A1`` (a LinearPlant's :func:`plant_enclosure`).  Default False: A1 = A0 = 0 dropped.
    """
    t0 = time.perf_counter()
    if callable(getattr(plant, "linearize", None)):
        enclosure = plant_enclosure(plant)
        wr = plant.working_range
        q_lo = wr.q_lo if q_lo is None else q_lo
        q_hi = wr.q_hi if q_hi is None else q_hi
    else:
        enclosure = plant
        if q_lo is None or q_hi is None:
            raise InputError("q_lo and q_hi are required with an enclosure (a plant gives its working_range)")
    p, omega0 = positive(p, "p"), positive(omega0, "omega0")
    include_A = bool(include_A)
    constant = isinstance(enclosure, ConstantInertia)
    if include_A:
        if constant and (enclosure.A0 is None or enclosure.A1 is None):
            raise InputError(
                "include_A: the ConstantInertia has no A0, A1 (give them, or use plant_enclosure of a LinearPlant)"
            )
        if not constant and getattr(enclosure, "stiffness", None) is None:
            raise InputError(
                "include_A needs the stiffness dN/dq: a SymbolicInertia built with "
                "SymbolicInertia.create(M, q, params, potential=V), or a ConstantInertia with A0, A1"
            )
    qlo, qhi = np.asarray(q_lo, float).ravel(), np.asarray(q_hi, float).ravel()
    lo0 = np.concatenate([qlo, np.asarray(enclosure.box_lo, float)])
    hi0 = np.concatenate([qhi, np.asarray(enclosure.box_hi, float)])
    if lo0.size != len(enclosure.names):
        raise InputError(f"q_lo/q_hi must have {len(enclosure.names) - len(enclosure.box_lo)} entries")
    if np.any(lo0 > hi0) or not np.all(np.isfinite(lo0)) or not np.all(np.isfinite(hi0)):
        raise InputError("q_lo <= q_hi, finite, required")
    region = stability_region(p, omega0)
    Mtest = enclosure.inertia(0.5 * (lo0 + hi0))
    n = Mtest.shape[0]
    b0 = as_beta0(beta0, n)
    dg = np.diag(b0)
    diagonal = bool(np.all(b0 == np.diag(dg))) and bool(np.all(dg != 0))
    D = 1.0 / np.sqrt(np.abs(dg)) if diagonal and not np.allclose(np.abs(dg), np.abs(dg[0])) else None
    use_weyl = bool(weyl and not include_A and getattr(enclosure, "symmetric", False) and diagonal and np.all(dg > 0))
    window = region.real_window()
    ww = np.outer(1 / np.sqrt(dg), 1 / np.sqrt(dg)) if use_weyl else None
    depends = np.ones(lo0.size, bool) if enclosure.depends is None else np.asarray(enclosure.depends, bool)
    width0 = np.where(hi0 > lo0, hi0 - lo0, 1.0)
    absb0 = np.abs(b0)
    if include_A and constant:
        A0b, A1b = np.abs(np.asarray(enclosure.A0, float)), np.abs(np.asarray(enclosure.A1, float))

    init = np.ones(lo0.size, int) if initial is None else np.asarray(initial, int)
    if init.size != lo0.size or np.any(init < 1):
        raise InputError(f"initial must give {lo0.size} counts >= 1")
    init = np.where(depends, init, 1)
    edges = [np.linspace(a, b, k + 1) for a, b, k in zip(lo0, hi0, init, strict=True)]
    idx = np.stack(np.meshgrid(*[np.arange(k) for k in init], indexing="ij"), -1).reshape(-1, lo0.size)
    queue = [
        (
            np.array([edges[d][i[d]] for d in range(lo0.size)]),
            np.array([edges[d][i[d] + 1] for d in range(lo0.size)]),
            0,
        )
        for i in idx
    ]

    n_done, worst, maxd = 0, 0.0, 0
    proved_by: dict[str, int] = {}
    margin = math.inf
    failing, counter, cmr, reason = None, False, None, ""
    witness: dict | None = None

    def stop_at_centre(clo, chi, A0c=None, A1c=None):
        """The search stops at this cell: try to refute at its centre z_c (the enclosure at the point bounds
        ``|M(z_c)^-1 - B_c|``).  Returns ``(refuted, loop max Re (float), witness)``."""
        zc = 0.5 * (np.asarray(clo) + np.asarray(chi))
        Mp, Rp, _ = enclosure.enclose(zc[None], zc[None])
        Bp, Ep, _ = _inverse_bound(Mp[0], Rp[0])
        point = dict(zip(enclosure.names, _floats(zc), strict=True))
        if A0c is not None:  # with A1, A0: floating point only (no sound test of the 8n-state loop's instability)
            re, err = _loop_estimate(Bp, b0, p, omega0, A1=A1c, A0=A0c)
            return False, re, {"point": point, "loop_max_real_part_float": re, "loop_error_estimate": err}
        if Ep is None:
            re, _ = _loop_estimate(Bp, b0, p, omega0)
            return False, re, {"point": point}
        dec, wit = refute_member(Bp, b0, p, omega0, region, Ep)
        return dec.fails, float(wit["loop_max_real_part_float"]), {"point": point, **wit}

    while queue:
        batch = queue[-64:]
        del queue[-64:]
        lo = np.stack([b[0] for b in batch])
        hi = np.stack([b[1] for b in batch])
        mids, rads, contribs = enclosure.enclose(lo, hi)
        if contribs is None:
            contribs = [None] * len(batch)
        stiff = enclosure.enclose_stiffness(lo, hi) if include_A and not constant else [None] * len(batch)
        for (clo, chi, depth), Mc, R, contrib, S in zip(batch, mids, rads, contribs, stiff, strict=True):
            n_done += 1
            maxd = max(maxd, depth)
            Bc = np.linalg.inv(Mc)
            Kc = Bc @ b0
            ev = np.linalg.eigvals(Kc)
            if not np.all(region.contains(ev)):
                A0c = A1c = None
                if include_A:
                    zc = 0.5 * (clo + chi)
                    if constant:
                        A0c, A1c = enclosure.A0, enclosure.A1
                    else:
                        Sc = enclosure.stiffness.evaluate(zc[None], zc[None])
                        A0c = Bc @ (0.5 * (Sc[0] + Sc[1])).reshape(n, n)
                failing = CertificateCell(
                    _floats(clo), _floats(chi), math.nan, False, "eigenvalues of B beta0 at the cell's centre outside K"
                )
                counter, cmr, witness = stop_at_centre(clo, chi, A0c, A1c)
                if include_A:
                    reason = (
                        "eigenvalues of B beta0 outside K at a cell's centre (the nominal loop of the small "
                        "gain is unstable there); with A1, A0 the loop's rightmost pole is at "
                        f"{cmr:.4g} rad/s in floating point (not a proof)"
                    )
                else:
                    reason = (
                        "counterexample: eigenvalues of B beta0 outside K at the cell's centre, where the "
                        f"exact loop is {'UNSTABLE (proved)' if counter else 'not proved unstable'}"
                    )
                queue = []
                break
            ok, why, dB, cell_margin = False, "", math.inf, None
            if include_A:
                Bc, E, eta = _inverse_bound(Mc, R)
                why = "M^-1 perturbation bound not contractive (|| |B_c| R || >= 1)"
                if E is not None:
                    dB = _norm2_up(E)
                    if constant:
                        blocks = [A0b, A1b, E]
                    else:
                        blocks = [_up(_up(np.abs(Bc) + E) @ S) * (1 + 2 * n * _EPS), 0.0, E]
                    dec = small_gain_cell(Bc, blocks, p, omega0, b0, region)
                    ok, why = dec.holds, ("small gain" if dec.holds else f"small gain: {dec.reason}")
                    cell_margin = dec.margin
                    if dec.reason == UNCERTIFIED:
                        failing = CertificateCell(_floats(clo), _floats(chi), dB, False, why)
                        cmr = _loop_estimate(Bc, b0, p, omega0)[0]
                        reason = f"{why} ({dec.estimate}): refining cannot help"
                        queue = []
                        break
            else:
                if use_weyl:
                    cell_margin = _weyl_inside(window, Mc, R, dg)  # no inversion of the enclosure needed
                    if cell_margin is not None:
                        ok, why = True, "weyl"
                if not ok:
                    zero = np.zeros_like(Kc, dtype=float)
                    point_ok = (use_weyl and _weyl_inside(window, Mc, zero, dg) is not None) or _discs_inside(
                        region, Kc, zero, D
                    ).holds
                    if not point_ok:
                        failing = CertificateCell(
                            _floats(clo),
                            _floats(chi),
                            0.0,
                            False,
                            "the Gershgorin discs of B beta0 at the cell's centre leave K (eigenvalues inside)",
                        )
                        cmr = _loop_estimate(Bc, b0, p, omega0)[0]  # its eigenvalues are in K
                        reason = (
                            "the disc test itself is not proved at the cell's centre (Gershgorin is too "
                            "conservative for the coupling there, or a disc is undecided); its eigenvalues "
                            "are in K"
                        )
                        queue = []
                        break
                    why = "M^-1 perturbation bound not contractive (|| |B_c| R || >= 1)"
                    Bc, E, eta = _inverse_bound(Mc, R)
                    if E is not None:
                        dB = _norm2_up(E)
                        if not use_weyl:  # with Weyl applicable (tried above) the discs are never tighter
                            dd = _discs_inside(region, Kc, _up(_up(E @ absb0) * (1 + 2 * n * _EPS)), D)
                            ok, why, cell_margin = dd.holds, dd.reason, dd.margin
                        else:
                            why = "Weyl's bound leaves K's real window"
            if ok:
                if math.isfinite(dB):
                    worst = max(worst, dB / _norm2_up(np.abs(Bc)))
                proved_by[why] = proved_by.get(why, 0) + 1
                margin = min(margin, float(cell_margin) if cell_margin is not None else 0.0)
                continue
            if depth >= max_depth or n_done >= max_cells:
                failing = CertificateCell(_floats(clo), _floats(chi), dB, False, why)
                cmr = _loop_estimate(Bc, b0, p, omega0)[0]  # the centre's eigenvalues are in K
                reason = (
                    f"refinement limit reached ({'depth' if depth >= max_depth else 'cells'}): {why}; "
                    f"the exact loop (A1 = A0 = 0) at its centre is {'stable' if cmr < 0 else 'UNSTABLE'}"
                )
                queue = []
                break
            # split where the perturbation of B is largest: || |B_c| R_k ||_2 per coordinate
            if contrib is None or (include_A and not constant):  # the stiffness varies with every coordinate
                score = (chi - clo) / width0
            elif use_weyl:  # the coordinate that adds most to the relative (Ostrowski) bound
                Tc = Mc * ww
                mu_c, Vc = np.linalg.eigh(0.5 * (Tc + Tc.T))
                Ti = np.abs(Vc @ np.diag(1.0 / np.sqrt(np.maximum(mu_c, 1e-300))) @ Vc.T)
                score = np.array([np.linalg.norm(Ti @ (Rk * ww) @ Ti, 2) for Rk in contrib])
            else:
                absB = np.abs(Bc)
                score = np.array([np.linalg.norm(absB @ Rk, 2) for Rk in contrib])
            k = int(np.argmax(np.where(depends | (include_A and not constant), score, -1.0)))
            m = 0.5 * (clo[k] + chi[k])
            a_hi, b_lo = chi.copy(), clo.copy()
            a_hi[k], b_lo[k] = m, m
            queue.append((clo, a_hi, depth + 1))
            queue.append((b_lo, chi, depth + 1))
        if failing is not None:
            break
    sc_n = sc_bad = 0
    sc_pt, sc_mr = None, None
    if scan:
        grids = [np.linspace(a, b, int(scan)) if b > a else np.array([a]) for a, b in zip(lo0, hi0, strict=True)]
        Z = np.stack(np.meshgrid(*grids, indexing="ij"), -1).reshape(-1, lo0.size)
        Ms, _, _ = enclosure.enclose(Z, Z)
        Ks = np.linalg.inv(Ms) @ b0
        evs = np.linalg.eigvals(Ks)
        mem = region.membership(evs.ravel())
        marg = mem.margin.reshape(evs.shape).max(axis=1)
        bad = ~mem.inside.reshape(evs.shape).all(axis=1)
        sc_n, sc_bad = int(Z.shape[0]), int(bad.sum())
        k = int(np.argmax(marg))
        sc_pt, sc_mr = _floats(Z[k]), float(marg[k])
    certified = failing is None
    rigorous = bool(enclosure.rigorous)
    covers = _covers(enclosure.names, include_A, rigorous)
    cond = (
        "the exact hold-point loop stable over the box" if include_A else "eig(B(z) beta0) in K(p, omega0) over the box"
    )
    if certified:
        reason = f"every cell proved ({n_done} cells; by test: {proved_by})" + (
            "" if rigorous else " (enclosure estimated, not rigorous)"
        )
        if rigorous:
            decision = Decision.proved(
                cond,
                margin if math.isfinite(margin) else 1.0,
                "relative (the smallest margin of the cells' tests)",
                reason=reason,
                covers=covers,
            )
        else:
            decision = Decision.undecided(
                cond,
                "the enclosure of M is estimated, not rigorous",
                estimate=f"every cell passed ({n_done} cells)",
                covers=covers,
            )
    elif counter:  # at a point, the enclosure of M(z_c) is the exact evaluation (SampledLipschitz: fn itself)
        decision = Decision.refuted(cond, witness or {}, reason=reason, covers=covers)
    else:
        decision = Decision.undecided(cond, reason, covers=covers)
    return Certificate(
        certified=certified,
        rigorous=rigorous,
        enclosure=enclosure.label,
        names=tuple(enclosure.names),
        box_lo=frozen(lo0),
        box_hi=frozen(hi0),
        p=p,
        omega0=omega0,
        beta0=frozen(b0),
        n_cells=n_done,
        max_depth=maxd,
        failing=failing,
        counterexample=counter,
        centre_max_real_part=cmr,
        worst_dB_rel=worst,
        seconds=time.perf_counter() - t0,
        reason=reason,
        proved_by=proved_by,
        scan_points=sc_n,
        scan_unstable=sc_bad,
        scan_worst_point=sc_pt,
        scan_worst_max_real_part=sc_mr,
        covers=covers,
        decision=decision,
        include_A=include_A,
    )
