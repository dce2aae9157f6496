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
4. those inflated discs are tested against K (:meth:`StabilityRegion.disc_inside`); a cell that fails is
   bisected along its widest (normalized) coordinate that M depends on, up to ``max_cells``.

If the eigenvalues of ``K`` at a cell's centre are already outside K, the exact loop (A1 = A0 = 0 part) is
unstable there: the certificate stops with that counterexample.

Enclosures
----------
* :class:`SymbolicInertia`: interval arithmetic on the sympy expression of ``M(q, theta)`` (sums, products,
  integer and real powers, sin, cos), vectorized over cells, every operation rounded outward by one ulp
  (``numpy.nextafter``; sin and cos by four ulps): **rigorous**.  The wing:
  :func:`mpadrc.linear.wing.wing_inertia_enclosure`; the arm and the rigid body from their
  ``symbolic_model()``.
* :class:`ConstantInertia`: a plant with constant B (LinearPlant, Eq. 21): exact, one cell.
* :class:`SampledLipschitzInertia`: any plant of the protocol through ``inertia(q)`` only: a Lipschitz bound
  per coordinate estimated from central differences on a grid, times a safety factor 2.  **Not rigorous**
  (the result says so): use it when no symbolic model exists.

Not covered: the A1, A0 terms (the small-gain part of the corrected theorem) are not part of the
certificate; :func:`mpadrc.linear.corrected_theorem1` evaluates them at given points.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from mpadrc.errors import InputError
from mpadrc.linear._checks import as_beta0, frozen, positive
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

    def __init__(self, exprs, symbols):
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
    """

    M: object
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

    @classmethod
    def create(cls, M, q, params: dict) -> SymbolicInertia:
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
        return cls(M=Ms, q=tuple(q), params=dict(params), compiled=comp, names=tuple(str(s) for s in syms),
                   box_lo=frozen(lo), box_hi=frozen(hi), depends=frozen(depends, bool), symmetric=symmetric)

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
    """A constant M (a LinearPlant's ``B^-1``): no variation, exact."""

    M: np.ndarray
    names: tuple[str, ...]
    box_lo: np.ndarray = field(default_factory=lambda: np.zeros(0))
    box_hi: np.ndarray = field(default_factory=lambda: np.zeros(0))
    depends: np.ndarray | None = None
    rigorous: bool = True
    label: str = "constant inertia (exact)"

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
        return cls(fn=fn, names=tuple(f"q[{i}]" for i in range(nq)), L=frozen(safety * L),
                   depends=frozen(np.any(L > 0, axis=(1, 2)), bool), symmetric=sym)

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
        return ConstantInertia(M=frozen(np.linalg.inv(np.asarray(B, float))),
                               names=tuple(f"q[{i}]" for i in range(np.shape(B)[0])),
                               depends=frozen(np.zeros(np.shape(B)[0]), bool))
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

    def as_dict(self) -> dict:
        """The certificate as plain JSON values (lists, floats, None)."""
        f = None if self.failing is None else {"lo": list(self.failing.lo), "hi": list(self.failing.hi),
                                                 "dB": self.failing.dB, "reason": self.failing.reason}
        return {"certified": self.certified, "rigorous": self.rigorous, "enclosure": self.enclosure,
                "coordinates": list(self.names), "box_lo": self.box_lo.tolist(), "box_hi": self.box_hi.tolist(),
                "p": self.p, "omega0": self.omega0, "beta0": self.beta0.tolist(), "n_cells": self.n_cells,
                "max_depth": self.max_depth, "failing_cell": f, "counterexample": self.counterexample,
                "centre_max_real_part": self.centre_max_real_part, "worst_dB_rel": self.worst_dB_rel,
                "seconds": self.seconds, "reason": self.reason, "proved_by": dict(self.proved_by or {}),
                "scan": {"points": self.scan_points, "unstable": self.scan_unstable,
                         "worst_point": None if self.scan_worst_point is None else list(self.scan_worst_point),
                         "worst_max_real_part": self.scan_worst_max_real_part}}


def _discs_inside(region: StabilityRegion, Kc: np.ndarray, EK: np.ndarray, D: np.ndarray | None = None
                  ) -> tuple[bool, str]:
    """Inflated discs: ``EK >= |K(z) - K_c|`` entrywise moves centre i by ``EK_ii`` and grows radius i by
    ``sum_{j != i} EK_ij`` (rows) or ``sum_{j != i} EK_ji`` (columns).  With a positive diagonal ``D`` also the
    rows of the similar matrix ``D^-1 K D`` (same eigenvalues; ``|D^-1 dK D| <= D^-1 EK D``)."""
    n = Kc.shape[0]
    fams = [("rows", Kc, EK, 1), ("columns", Kc, EK, 0)]
    if D is not None:
        Ks = Kc * (D[None, :] / D[:, None])
        Es = EK * (D[None, :] / D[:, None])
        fams.append(("rows of D^-1 B beta0 D", Ks, Es, 1))
    for fam, M, E, axis in fams:
        A = np.abs(M)
        off = A - np.diag(np.diag(A))
        radii, grow = off.sum(axis=axis), E.sum(axis=axis)
        d = np.diag(M)
        if all(region.disc_inside(complex(d[i]), float(radii[i] + grow[i])) for i in range(n)):
            return True, fam
    return False, "an inflated disc of each family leaves K"


def _weyl_inside(window, Mc: np.ndarray, R: np.ndarray, dg: np.ndarray) -> bool:
    """Symmetric M, positive diagonal beta0: ``B beta0`` is similar to ``T^-1``, ``T = beta0^(-1/2) M beta0^(-1/2)``,
    which is *linear* in M: ``|T(z) - T_c| <= R_w = R / sqrt(beta_i beta_j)`` entrywise.  Two rigorous bounds on
    the eigenvalues mu of ``T(z)``, intersected: Weyl, ``|mu - mu_c| <= ||R_w||_2``; and Ostrowski (relative:
    ``T(z) = T_c^(1/2) (I + X) T_c^(1/2)``, ``||X||_2 <= eta = || |T_c^(-1/2)| R_w |T_c^(-1/2)| ||_2``),
    ``mu in mu_c [1 - eta, 1 + eta]``.  The (real) eigenvalues ``1/mu`` of ``B(z) beta0`` must then sit inside one
    interval of K's real window."""
    w = 1.0 / np.sqrt(dg)
    Rw = R * np.outer(w, w)
    T = Mc * np.outer(w, w)
    T = 0.5 * (T + T.T)
    mu, V = np.linalg.eigh(T)
    tiny = 8 * np.finfo(float).eps * float(np.max(np.abs(mu)))  # eigh is backward stable
    if mu[0] <= tiny:
        return False
    eps = float(np.linalg.norm(Rw, 2)) * (1 + 1e-12) + tiny
    lo_mu, hi_mu = mu[0] - eps, mu[-1] + eps
    Ti = np.abs(V @ np.diag(1.0 / np.sqrt(mu)) @ V.T)
    eta = float(np.linalg.norm(Ti @ Rw @ Ti, 2)) * (1 + 1e-9) + 1e-12
    if eta < 1.0:
        lo_mu, hi_mu = max(lo_mu, mu[0] * (1 - eta)), min(hi_mu, mu[-1] * (1 + eta))
    if lo_mu <= 0:
        return False
    lo, hi = 1.0 / hi_mu, 1.0 / lo_mu
    return any(a < lo and hi < b for a, b in window)


def certify(plant, p: float, omega0: float, beta0, *, q_lo=None, q_hi=None, initial=None, max_cells: int = 20000,
            max_depth: int = 40, scan: int = 0, weyl: bool = True) -> Certificate:
    """Prove the discs of ``B(z) beta0`` inside K(p, omega0) for every z in ``[q_lo, q_hi] x`` the enclosure's
    parameter box (see the module docstring).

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
    use_weyl = bool(weyl and getattr(enclosure, "symmetric", False) and diagonal and np.all(dg > 0))
    window = region.real_window()
    ww = np.outer(1 / np.sqrt(dg), 1 / np.sqrt(dg)) if use_weyl else None
    depends = np.ones(lo0.size, bool) if enclosure.depends is None else np.asarray(enclosure.depends, bool)
    width0 = np.where(hi0 > lo0, hi0 - lo0, 1.0)

    init = np.ones(lo0.size, int) if initial is None else np.asarray(initial, int)
    if init.size != lo0.size or np.any(init < 1):
        raise InputError(f"initial must give {lo0.size} counts >= 1")
    init = np.where(depends, init, 1)
    edges = [np.linspace(a, b, k + 1) for a, b, k in zip(lo0, hi0, init, strict=True)]
    idx = np.stack(np.meshgrid(*[np.arange(k) for k in init], indexing="ij"), -1).reshape(-1, lo0.size)
    queue = [(np.array([edges[d][i[d]] for d in range(lo0.size)]),
              np.array([edges[d][i[d] + 1] for d in range(lo0.size)]), 0) for i in idx]

    n_done, worst, maxd = 0, 0.0, 0
    proved_by: dict[str, int] = {}
    failing, counter, cmr, reason = None, False, None, ""
    while queue:
        batch = queue[-64:]
        del queue[-64:]
        lo = np.stack([b[0] for b in batch])
        hi = np.stack([b[1] for b in batch])
        mids, rads, contribs = enclosure.enclose(lo, hi)
        if contribs is None:
            contribs = [None] * len(batch)
        for (clo, chi, depth), Mc, R, contrib in zip(batch, mids, rads, contribs, strict=True):
            n_done += 1
            maxd = max(maxd, depth)
            Bc = np.linalg.inv(Mc)
            nB = float(np.linalg.norm(Bc, 2))
            Kc = Bc @ b0
            ev = np.linalg.eigvals(Kc)
            if not np.all(region.contains(ev)):
                failing = CertificateCell(_floats(clo), _floats(chi), math.nan, False,
                                          "eigenvalues of B beta0 at the cell's centre outside K")
                from mpadrc.controllers import mp_adrc
                from mpadrc.linear.loop import closed_loop

                loop = closed_loop(Bc, mp_adrc(p, omega0, b0, n=n))
                cmr = loop.max_real_part
                counter = not loop.stable
                reason = ("counterexample: eigenvalues of B beta0 outside K at the cell's centre, where the exact "
                          f"loop is {'UNSTABLE' if counter else 'stable (boundary case)'}")
                queue = []
                break
            zero = np.zeros_like(Kc, dtype=float)
            point_ok = (use_weyl and _weyl_inside(window, Mc, zero, dg)) or _discs_inside(region, Kc, zero, D)[0]
            if use_weyl and _weyl_inside(window, Mc, R, dg):  # no inversion of the enclosure needed
                worst = max(worst, 0.0)
                proved_by["weyl"] = proved_by.get("weyl", 0) + 1
                continue
            if not point_ok:
                failing = CertificateCell(_floats(clo), _floats(chi), 0.0, False,
                                          "the Gershgorin discs of B beta0 at the cell's centre leave K "
                                          "(eigenvalues inside)")
                from mpadrc.controllers import mp_adrc
                from mpadrc.linear.loop import closed_loop

                loop = closed_loop(Bc, mp_adrc(p, omega0, b0, n=n))
                cmr, counter = loop.max_real_part, not loop.stable
                reason = ("the disc test itself fails at the cell's centre (Gershgorin is too conservative for the "
                          "coupling there); its eigenvalues are in K and the exact loop there is "
                          + ("UNSTABLE" if counter else "stable"))
                queue = []
                break
            ok, why = False, "M^-1 perturbation bound not contractive (|| |B_c| R || >= 1)"
            dB = math.inf
            absB = np.abs(Bc)
            eta = float(np.linalg.norm(absB @ R, 2))
            if eta < 1.0:
                E = _up(absB @ R @ absB + eta * eta * nB / (1.0 - eta))  # entrywise bound on |B(z) - B_c|
                dB = float(np.linalg.norm(E, 2))
                if not use_weyl:  # with Weyl applicable (tried above) the discs are never tighter
                    ok, why = _discs_inside(region, Kc, _up(E @ np.abs(b0)), D)
                else:
                    why = "Weyl's bound leaves K's real window"
            if ok:
                worst = max(worst, dB / nB)
                proved_by[why] = proved_by.get(why, 0) + 1
                continue
            if depth >= max_depth or n_done >= max_cells:
                failing = CertificateCell(_floats(clo), _floats(chi), dB, False, why)
                from mpadrc.controllers import mp_adrc
                from mpadrc.linear.loop import closed_loop

                loop = closed_loop(Bc, mp_adrc(p, omega0, b0, n=n))
                cmr, counter = loop.max_real_part, not loop.stable
                reason = (f"refinement limit reached ({'depth' if depth >= max_depth else 'cells'}): {why}; "
                          f"the exact loop at its centre is {'UNSTABLE' if counter else 'stable'}")
                queue = []
                break
            # split where the perturbation of B is largest: || |B_c| R_k ||_2 per coordinate
            if contrib is None:
                score = (chi - clo) / width0
            elif use_weyl:  # the coordinate that adds most to the relative (Ostrowski) bound
                Tc = Mc * ww
                mu_c, Vc = np.linalg.eigh(0.5 * (Tc + Tc.T))
                Ti = np.abs(Vc @ np.diag(1.0 / np.sqrt(np.maximum(mu_c, 1e-300))) @ Vc.T)
                score = np.array([np.linalg.norm(Ti @ (Rk * ww) @ Ti, 2) for Rk in contrib])
            else:
                score = np.array([np.linalg.norm(absB @ Rk, 2) for Rk in contrib])
            k = int(np.argmax(np.where(depends, score, -1.0)))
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
    if certified:
        reason = (f"every cell proved ({n_done} cells; by test: {proved_by})"
                  + ("" if enclosure.rigorous else " (enclosure estimated, not rigorous)"))
    return Certificate(certified=certified, rigorous=bool(enclosure.rigorous), enclosure=enclosure.label,
                       names=tuple(enclosure.names), box_lo=frozen(lo0), box_hi=frozen(hi0), p=p, omega0=omega0,
                       beta0=frozen(b0), n_cells=n_done, max_depth=maxd, failing=failing, counterexample=counter,
                       centre_max_real_part=cmr, worst_dB_rel=worst, seconds=time.perf_counter() - t0,
                       reason=reason, proved_by=proved_by, scan_points=sc_n, scan_unstable=sc_bad,
                       scan_worst_point=sc_pt, scan_worst_max_real_part=sc_mr)
