"""The stability region K(p, omega0) of the loop gain ``B beta0`` of MP-ADRC (continuous and sampled).

Factorization (A1 = A0 = 0)
---------------------------
The realization of :func:`mpadrc.controllers.mp_adrc` satisfies exactly
``U = -H(s) beta0 (s+p)^2/s (Y - R)`` with ``H(s) = omega0^3/(s+omega0)^3``
(Eq. 48; c0 of Eq. (49) does *not* enter: it is the paper's constant
stand-in for H, and ``c0 B beta0`` is the loop's matrix only at
``c0 = H(0) = 1``).  With ``s^2 X = B U`` (Eq. 21, A1 = A0 = 0) and
``K = B beta0`` the loop's polynomial is
``P(s) = s^3 (s+omega0)^3 I + omega0^3 (s+p)^2 K``.  With the Schur form
``K = Q T Q^H`` (Q unitary, T upper triangular: no diagonalizability needed),
``Q^H P(s) Q = s^3 (s+omega0)^3 I + omega0^3 (s+p)^2 T`` is upper triangular, so

    det P(s) = prod_i  [ s^3 (s+omega0)^3 + lambda_i omega0^3 (s+p)^2 ],   lambda_i = eig(K),

and the loop is stable iff every ``lambda_i`` lies in

    K(p, omega0) = { lambda in C : s^3 (s+omega0)^3 + lambda omega0^3 (s+p)^2 is Hurwitz }.

(tests/linear/test_region.py derives P from the realization with sympy and checks the
factorization on a defective Jordan-block K.)

D-decomposition
---------------
The roots move continuously with lambda and cross the imaginary axis only when
``lambda = L(j w) = -(j w)^3 (j w + omega0)^3 / (omega0^3 (j w + p)^2)``, w real;
so the boundary of K is contained in that curve, K is a union of the components
of its complement, and a disc lies in K iff its centre does and it does not meet
the curve.  Membership of one lambda is decided from the roots of the
normalized polynomial ``sigma^3 (sigma+1)^3 + kappa (sigma + pi)^2``
(``sigma = s/omega0``, ``kappa = lambda/omega0``, ``pi = p/omega0``), with proved
root inclusion discs (:meth:`StabilityRegion.point_decision`); a disc's
meeting the curve is the real-root problem of a degree-12 polynomial
(:meth:`StabilityRegion.disc_decision`).  Every verdict is a
:class:`mpadrc.linear.Decision` (docs/theorem1.md, "How each verdict is proved").

Real section (closed form, Routh-Hurwitz/Lienard-Chipart of the real
polynomial): ``Q(kappa) = 2(3-2pi)^2 kappa^2 + (27pi^3 - 90pi^2 + 87pi - 16) kappa + 8pi < 0``
and ``kappa < 8/(9 - 6pi)``; at p = 80, omega0 = 3e4: 40.6 < lambda < 2.63e4.
For ``p << omega0``: the upper edge tends to ``(8/9) omega0``: at p = 0 the polynomial is
``s^2 [s (s+omega0)^3 + lambda omega0^3]``, whose quartic factor is Hurwitz iff
``lambda < (8/9) omega0`` (Hurwitz determinant ``a1 (a3 a2 - a1) - a3^2 a0 = 8 - 9 kappa``;
equivalently the gain margin of ``omega0^3 / (s (s+omega0)^3)``: phase -180 deg at
``w = omega0/sqrt 3``, where its gain is 9/8).  The first-order correction is
:func:`upper_edge_series` (``8/9 - (112/27) pi``), so the edge is 0.8778 omega0 at
Table 2's p/omega0.  The lower edge is ``p/2 (1 + O(pi))``.

Sampled region
--------------
Plant ZOH-discretized exactly, controller ZOH-discretized (:mod:`mpadrc.linear.sampled`):
the loop matrix is affine in ``B`` on the plant side and in ``beta0`` on the measurement
side, so its characteristic polynomial is
``det(I (x) chi_c(z) - (beta0 B) (x) h(z))`` (Schur complement), which factors over the
eigenvalues of ``beta0 B`` (= those of ``B beta0``) in the same way: the loop is stable iff
every eigenvalue lies in ``K(p, omega0, Ts)``, the set of lambda for which the *one-axis*
sampled loop with plant gain lambda has spectral radius < 1.  Boundary: the image of the
unit circle, ``lambda(theta) = 1 / (c^T (e^{j theta} I - F)^{-1} g)``.  Its matrices F, g come from
``expm`` (the ZOH discretization), whose rounding is not bounded here, so every decision about the sampled
region (:meth:`StabilityRegion.point_decision`, :meth:`StabilityRegion.disc_decision`,
:meth:`StabilityRegion.eigenvalue_decision`) is *inconclusive*, its ``estimate`` giving the floating-point
result; :meth:`StabilityRegion.membership` and the sampled real window are floating-point numbers.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from mpadrc.controllers import SampledESOWarning, mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear._checks import frozen, positive
from mpadrc.linear._sound import (
    INFLATE,
    TINY,
    cfrac,
    down,
    eigenvalue_enclosures,
    exact_components,
    exact_smith_r2,
    gamma,
    mp_roots,
    real_root_count,
    rpoly_eval,
    rpoly_mul,
    separated,
    smith_radii,
    sqrt_up,
)
from mpadrc.linear.decision import Decision
from mpadrc.linear.sampled import _checked_delay, check_resolvable, delayed_hold

__all__ = [
    "StabilityRegion",
    "stability_region",
    "RegionMembership",
    "upper_edge_limit",
    "upper_edge_series",
    "RegionPicture",
    "region_picture",
]

#: Margin units: a point's proved -max Re s of its polynomial's roots; a disc's proved clearance of the curve.
_POINT_UNIT = "rad/s (-max Re s)"
_DISC_UNIT = "rad/s (distance to the boundary curve minus radius)"

#: Relative safety factor on the sampled region's heuristic eigenvalue tolerance (not a bound).
_ROOT_SAFETY = 100.0


def upper_edge_limit() -> float:
    """``lim_{p/omega0 -> 0}`` of the upper real edge of K over omega0: 8/9 (see module docstring)."""
    return 8.0 / 9.0


def upper_edge_series(p_over_omega0: float) -> float:
    """First-order expansion of the upper real edge of K over omega0: ``8/9 - (112/27) p/omega0``, at the ratio
    ``p_over_omega0`` (``p / omega0``).

    Source: the larger root of the quadratic ``Q(kappa)`` of the module docstring expanded in pi
    (derived with sympy in tests/linear/test_region.py).
    """
    return 8.0 / 9.0 - 112.0 / 27.0 * float(p_over_omega0)


def _proved_margin(decision: Decision) -> float:
    """The margin of a disc decision that holds (:meth:`StabilityRegion.disc_decision` proves with a float one)."""
    assert decision.margin is not None
    return decision.margin


@dataclass(frozen=True, eq=False)
class RegionMembership:
    """Membership of points lambda in K: ``inside`` (continuous: proved in K), ``undecided`` (continuous:
    neither proved in nor proved out by the float filter), and the stability margin (continuous: ``max Re s`` of the
    per-eigenvalue polynomial, rad/s, < 0 inside; sampled: spectral radius - 1, < 0 inside)."""

    points: np.ndarray
    inside: np.ndarray
    undecided: np.ndarray
    margin: np.ndarray
    error_bound: np.ndarray


@dataclass(frozen=True, eq=False)
class StabilityRegion:
    """K(p, omega0) (``Ts`` None) or K(p, omega0, Ts): the loop gains lambda for which one axis is stable.

    Build with :func:`stability_region`.  ``lambda`` is an eigenvalue of ``B beta0`` (rad/s).
    """

    p: float
    omega0: float
    Ts: float | None
    _F: np.ndarray | None = None
    _g: np.ndarray | None = None
    _c: np.ndarray | None = None
    delay: float = 0.0

    @property
    def sampled(self) -> bool:
        return self.Ts is not None

    def _sampled_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(F, g, c)`` of the sampled loop (:func:`stability_region` sets them whenever ``Ts`` is given)."""
        assert self._F is not None and self._g is not None and self._c is not None, "a sampled region's F, g, c"
        return self._F, self._g, self._c

    # ------------------------------------------------------------------ membership
    def membership(self, lam) -> RegionMembership:
        """Decide ``lambda in K`` for ``lam``, an array of complex points (see :class:`RegionMembership`).

        Continuous K: ``inside`` is proved (the float filter of :meth:`point_decision`: every root inclusion
        disc in the open LHP); ``undecided`` is neither proved inside nor proved outside by that filter (no
        exact fallback for arrays: use :meth:`point_decision`); ``margin`` is the float ``max Re s``.  Sampled
        K: floating point with a heuristic tolerance (not a proof).
        """
        z = np.atleast_1d(np.asarray(lam, dtype=complex)).ravel()
        if not np.all(np.isfinite(z)):
            raise InputError("lambda must be finite")
        if self.sampled:
            return self._membership_sampled(z)
        return self._membership_continuous(z)

    def contains(self, lam) -> np.ndarray:
        """Boolean array: decided inside K, for each complex point of ``lam`` (as :meth:`membership`)."""
        return self.membership(lam).inside

    def _filter(self, z: np.ndarray):
        """The float filter of :meth:`point_decision` for the points ``z`` (normalized units): status (1 proved
        Hurwitz, -1 a root proved in the open RHP by an isolated disc, 0 undecided), the proved margin
        ``min_k (-Re z_k - r_k)``, the roots and their inclusion radii (module :mod:`mpadrc.linear._sound`)."""
        w0 = self.omega0
        pi = self.p / w0
        kr, ki = z.real / w0, z.imag / w0  # each part correctly rounded: |error| <= u |kappa|
        N = z.size
        coef = np.zeros((N, 7), dtype=complex)  # ascending: kappa pi^2, 2 pi kappa, kappa, 1, 3, 3, 1
        pp, p2 = pi * pi, 2.0 * pi
        coef[:, 0] = pp * kr + 1j * (pp * ki)
        coef[:, 1] = p2 * kr + 1j * (p2 * ki)
        coef[:, 2] = kr + 1j * ki
        coef[:, 3:] = (1.0, 3.0, 3.0, 1.0)
        err = np.zeros((N, 7))
        err[:, :3] = gamma(6) * np.abs(coef[:, :3]) * INFLATE + TINY  # pi (u), pi^2 (3u) and the product (u)
        Cm = np.zeros((N, 6, 6), dtype=complex)
        Cm[:, 0, :] = -coef[:, 5::-1]
        Cm[:, np.arange(1, 6), np.arange(0, 5)] = 1.0
        roots = np.linalg.eigvals(Cm)
        rad = smith_radii(coef, err, roots) * INFLATE
        re = roots.real
        status = np.zeros(N, dtype=int)
        status[np.all(re < -rad, axis=1)] = 1
        # a disc in the open RHP disjoint from every other disc holds exactly one root
        d = np.abs(roots[:, :, None] - roots[:, None, :]) / INFLATE
        apart = d > (rad[:, :, None] + rad[:, None, :]) * INFLATE
        apart[:, np.arange(6), np.arange(6)] = True
        lone_rhp = (re > rad) & np.all(apart, axis=2)
        status[(status == 0) & np.any(lone_rhp, axis=1)] = -1
        with np.errstate(invalid="ignore"):
            margin = np.min(-re - rad, axis=1) * (1.0 - 1e-12)
        return status, margin, roots, rad, lone_rhp

    def _membership_continuous(self, z: np.ndarray) -> RegionMembership:
        w0 = self.omega0
        status, _, roots, rad, _ = self._filter(z)
        re = roots.real
        mre = np.max(re, axis=1)
        return RegionMembership(
            points=frozen(z, complex),
            inside=frozen(status == 1, bool),
            undecided=frozen(status == 0, bool),
            margin=frozen(mre * w0),
            error_bound=frozen(np.max(rad, axis=1) * w0),
        )

    def _membership_sampled(self, z: np.ndarray) -> RegionMembership:
        F, g, c = self._sampled_matrices()
        A = F[None, :, :] + z[:, None, None] * (g @ c)[None, :, :]
        ev = np.linalg.eigvals(A)
        rho = np.max(np.abs(ev), axis=1)
        # A heuristic tolerance, not a bound: eigvals is backward stable (error ~ eps ||A|| times each
        # eigenvalue's condition number); the ill-conditioned part is the cluster near z = 1 (integrators and
        # the triple ESO pole), which check_resolvable (RESOLVABLE_LAMBDA_TS) keeps resolvable.  Points with
        # |rho - 1| within it are reported undecided (and not inside).
        nrm = np.linalg.norm(A, axis=(1, 2))
        err = np.maximum(_ROOT_SAFETY * np.finfo(float).eps * nrm, 1e-12)
        undecided = np.abs(rho - 1.0) <= err
        inside = rho < 1.0 - err
        return RegionMembership(
            points=frozen(z, complex),
            inside=frozen(inside, bool),
            undecided=frozen(undecided, bool),
            margin=frozen(rho - 1.0),
            error_bound=frozen(err),
        )

    # ------------------------------------------------------------------ boundary
    @functools.cached_property
    def _dense_sampled_boundary(self) -> np.ndarray:
        th = np.concatenate([np.geomspace(1e-7, 1.0, 6000), np.linspace(1.0, np.pi, 6000)])
        lam = self.boundary_at(th)
        return np.concatenate([lam, np.conj(lam)])

    def boundary(self, n: int = 4001) -> np.ndarray:
        """``n`` points of the boundary curve (the image of the imaginary axis / unit circle), w >= 0 half;
        the other half is its complex conjugate."""
        if self.sampled:
            th = np.concatenate([np.geomspace(1e-7, 1.0, n // 2, endpoint=False), np.linspace(1.0, np.pi, n - n // 2)])
            return self.boundary_at(th)
        x = np.geomspace(1e-6, 1e3, n) * self.omega0
        return self.boundary_at(x)

    def boundary_at(self, w) -> np.ndarray:
        """``lambda(w)`` on the boundary: continuous, w in rad/s; sampled, w is the angle theta (rad)."""
        w = np.asarray(w, dtype=float)
        if self.sampled:
            zz = np.exp(1j * w).ravel()
            F, g, c = self._sampled_matrices()
            I = np.eye(F.shape[0])
            Ms = zz[:, None, None] * I[None] - F[None]
            sol = np.linalg.solve(Ms, np.broadcast_to(g, (zz.size, *g.shape)))
            return (1.0 / (c[None] @ sol)[:, 0, 0]).reshape(w.shape)
        jw = 1j * w
        return -(jw**3) * (jw + self.omega0) ** 3 / (self.omega0**3 * (jw + self.p) ** 2)

    # ------------------------------------------------------------------ rays and windows
    def ray_crossings(self, direction: complex) -> np.ndarray:
        """Every t > 0 where ``t * direction`` lies on the boundary curve (sorted)."""
        d = complex(direction)
        if d == 0:
            raise InputError("direction must be nonzero")
        ts: list[float] = []
        if not self.sampled:
            # lambda(x)/omega0 = Nn(x)/Dn(x), x = w/omega0; Im(Nn conj(Dn) conj(d)) = 0 is a real polynomial
            P = np.polynomial.polynomial
            jx = np.array([0, 1j])
            Nn: np.ndarray = -P.polymul(P.polypow(jx, 3), P.polypow(jx + np.array([1, 0]), 3))
            Dn = P.polypow(jx + np.array([self.p / self.omega0, 0]), 2)
            prod = P.polymul(Nn, np.conj(Dn)) * np.conj(d)
            im = np.imag(prod)
            im = np.trim_zeros(im, "b")
            xs = P.polyroots(im) if im.size > 1 else np.array([])
            for x in xs:
                if abs(x.imag) <= 1e-7 * (1 + abs(x.real)):
                    xr = float(x.real)
                    if abs(xr) < 1e-300:
                        continue
                    lam = self.boundary_at(xr * self.omega0)
                    t = lam / d
                    if t.real > 0 and abs(t.imag) <= 1e-6 * abs(t):
                        ts.append(float(t.real))
        else:
            th = np.concatenate([-np.geomspace(np.pi, 1e-7, 4000), np.geomspace(1e-7, np.pi, 4000)])
            lam = self.boundary_at(th) / d
            im = lam.imag
            for k in np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0]:
                a, b = th[k], th[k + 1]
                if a < 0 < b:
                    continue
                fa = im[k]
                for _ in range(60):
                    m = 0.5 * (a + b)
                    fm = (self.boundary_at(m) / d).imag
                    if np.sign(fm) == np.sign(fa):
                        a, fa = m, fm
                    else:
                        b = m
                t = self.boundary_at(0.5 * (a + b)) / d
                if t.real > 0 and abs(t.imag) <= 1e-6 * abs(t):
                    ts.append(float(t.real))
        if not ts:
            return np.zeros(0)
        ts_sorted = np.array(sorted(ts))
        keep = np.concatenate([[True], np.diff(ts_sorted) > 1e-9 * ts_sorted[1:]])
        return ts_sorted[keep]

    def ray_intervals(self, direction: complex) -> tuple[tuple[float, float], ...]:
        """Maximal intervals of t > 0 with ``t * direction`` in K (``inf`` for an unbounded one)."""
        cuts = self.ray_crossings(direction)
        edges = np.concatenate([[0.0], cuts, [math.inf]])
        mids = []
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            if a == 0:
                mids.append(1.0 if math.isinf(b) else b / 2)
            else:
                mids.append(2 * a if math.isinf(b) else math.sqrt(a * b))
        inside = self.contains(np.array(mids) * complex(direction))
        out: list[list[float]] = []
        for (a, b), ok in zip(zip(edges[:-1], edges[1:], strict=True), inside, strict=True):
            if not ok:
                continue
            if out and out[-1][1] == a:
                out[-1][1] = float(b)
            else:
                out.append([float(a), float(b)])
        return tuple((a, b) for a, b in out)

    def real_window(self) -> tuple[tuple[float, float], ...]:
        """The positive real section of K: intervals of real lambda > 0 (rad/s).

        Continuous K: the closed form of the module docstring (Lienard-Chipart: ``kappa > 0``,
        ``Delta_3 = 8 - 9 kappa + 6 pi kappa > 0``, ``Q(kappa) < 0``), with *inner* edges: each edge is the
        float nearest the closed form's, moved inward until both conditions hold at it in exact rational
        arithmetic (``fractions.Fraction``, p and omega0 taken as exact).  Q is a convex quadratic and
        ``Delta_3`` linear in kappa, so they hold on the whole closed interval between the two edges: the
        interval returned is proved inside K (and is the whole real section up to a few ulps at each end).
        Sampled K: the numerical ray crossings of :meth:`ray_intervals` (not proved).
        """
        if self.sampled:
            return self.ray_intervals(1.0)
        return _inner_real_window(self.p, self.omega0)

    def scale_interval(self, points) -> tuple[float, float] | None:
        """The interval of scales t containing 1 with ``t * lambda_i`` in K for every point ``lambda_i`` of
        ``points`` (complex; None if some point is not in K)."""
        z = np.atleast_1d(np.asarray(points, dtype=complex)).ravel()
        lo, hi = 0.0, math.inf
        for zi in z:
            if zi == 0:
                return None
            ivs = self.ray_intervals(zi)
            iv = next(((a, b) for a, b in ivs if a < 1.0 < b), None)
            if iv is None:
                return None
            lo, hi = max(lo, iv[0]), min(hi, iv[1])
        return (lo, hi)

    def admissible_scales(self, points) -> tuple[tuple[float, float], ...]:
        """Every interval of t > 0 with ``t * lambda_i`` in K for all points (empty: none)."""
        z = np.atleast_1d(np.asarray(points, dtype=complex)).ravel()
        acc: list[tuple[float, float]] = [(0.0, math.inf)]
        for zi in z:
            if zi == 0:  # t * 0 = 0 lies on K's boundary (a root at s = 0) for every t: no admissible scale
                return ()
            ivs = self.ray_intervals(zi)
            acc = [(max(a, c), min(b, d)) for a, b in acc for c, d in ivs if max(a, c) < min(b, d)]
        return tuple(acc)

    # ------------------------------------------------------------------ sound decisions
    def _sampled_undecided(self, condition: str, estimate: str) -> Decision:
        return Decision.undecided(
            condition,
            "the sampled region K(p, omega0, Ts) is built with expm, whose rounding is not bounded: "
            "its decisions are floating-point estimates only",
            estimate=estimate,
        )

    def point_decision(self, lam) -> Decision:
        """Whether the point ``lam`` (complex, rad/s) lies in K, proved (module :mod:`mpadrc.linear._sound`).

        Continuous K: ``f(sigma) = sigma^3 (sigma+1)^3 + kappa (sigma+pi)^2`` (``kappa = lam/omega0``,
        ``pi = p/omega0``, the floats taken as exact) is Hurwitz.  First a float filter: the companion
        matrix's eigenvalues ``z_k`` with Smith's root inclusion discs (radii bounding the rounding of the
        coefficients and of Horner's evaluation).  Every disc in ``Re < 0``: holds; a disc in ``Re > 0``
        disjoint from the others (it holds exactly one root): fails.  Otherwise the same theorem in exact
        rational arithmetic around mpmath roots at 30, 60, 120, 240 digits (a component of discs all in
        ``Re > 0`` then refutes); then an exact imaginary-axis root is looked for (``gcd(Re f(jy), Im f(jy))``
        with a real root, Sturm); otherwise inconclusive.  ``lam = 0`` fails (root ``s = 0``).

        holds: ``margin`` is a proved lower bound of ``-max Re s`` over the roots ``s = omega0 sigma``
        (rad/s).  fails: ``witness["root"]`` is a root (rad/s) proved in the closed RHP, with the radius of
        its proved disc.  Sampled K: inconclusive, with the floating-point estimate.

        Parameters
        ----------
        lam : complex
            The point (an eigenvalue of ``B beta0``, rad/s).
        """
        lam = complex(lam)
        if not (math.isfinite(lam.real) and math.isfinite(lam.imag)):
            raise InputError(f"lam must be finite, got {lam!r}")
        if self.sampled:
            m = self._membership_sampled(np.array([lam]))
            return self._sampled_undecided(
                f"lambda = {lam:.6g} in K(p, omega0, Ts)",
                f"spectral radius - 1 = {float(m.margin[0]):.3g} (floating point)",
            )
        return _point_decision(self.p, self.omega0, lam)

    def _point_decision(self, lam: complex) -> Decision:
        cond = f"lambda = {lam:.6g} in K(p, omega0)"
        w0 = self.omega0
        covers = f"p = {self.p!r}, omega0 = {w0!r}, lambda = {lam!r} as given"
        status, margin, roots, rad, lone = self._filter(np.array([lam]))
        if status[0] == 1:
            return Decision.proved(
                cond,
                float(margin[0]) * w0 * (1.0 - 1e-12),
                _POINT_UNIT,
                reason="root inclusion discs (Smith) of the float roots, rounding bounded",
                covers=covers,
            )
        if status[0] == -1:
            k = int(np.argmax(np.where(lone[0], roots[0].real, -np.inf)))
            return Decision.refuted(
                cond,
                {"root": complex(roots[0, k] * w0), "radius": float(rad[0, k] * w0)},
                reason="an isolated root inclusion disc lies in Re s > 0: it holds one root",
                covers=covers,
            )
        return self._exact_point(lam, cond, covers)

    def _exact_point(self, lam: complex, cond: str, covers: str) -> Decision:
        w0f = Fraction(self.omega0)
        pi = Fraction(self.p) / w0f
        kr, ki = Fraction(lam.real) / w0f, Fraction(lam.imag) / w0f
        if kr == 0 and ki == 0:
            return Decision.refuted(
                cond, {"root": 0j, "radius": 0.0}, reason="lambda = 0: s = 0 is a (triple) root", covers=covers
            )
        coef = [
            (kr * pi * pi, ki * pi * pi),
            (2 * pi * kr, 2 * pi * ki),
            (kr, ki),
            (Fraction(1), Fraction(0)),
            (Fraction(3), Fraction(0)),
            (Fraction(3), Fraction(0)),
            (Fraction(1), Fraction(0)),
        ]
        closest = math.inf
        for dps in (30, 60, 120, 240):
            roots = mp_roots(coef, dps)
            if len(roots) != 6:
                continue
            r2 = exact_smith_r2(coef, roots)
            if r2 is None:
                continue
            closest = min(abs(float(z[0])) for z in roots) * self.omega0
            if all(z[0] < 0 and z[0] * z[0] > q for z, q in zip(roots, r2, strict=True)):
                m = min(-z[0] - Fraction(sqrt_up(q)) for z, q in zip(roots, r2, strict=True))
                return Decision.proved(
                    cond,
                    down(m * w0f),
                    _POINT_UNIT,
                    reason=f"root inclusion discs in exact rational arithmetic ({dps} digits)",
                    covers=covers,
                )
            lab = exact_components(roots, r2)
            for c in set(lab):
                ks = [k for k in range(6) if lab[k] == c]
                if all(roots[k][0] > 0 and roots[k][0] ** 2 > r2[k] for k in ks):
                    k = max(ks, key=lambda i: roots[i][0])
                    z = complex(float(roots[k][0]), float(roots[k][1])) * self.omega0
                    return Decision.refuted(
                        cond,
                        {"root": z, "radius": sqrt_up(r2[k]) * self.omega0},
                        reason=f"root inclusion discs in exact rational arithmetic ({dps} "
                        f"digits): {len(ks)} in Re s > 0",
                        covers=covers,
                    )
        # an exact imaginary-axis root: Re f(jy) and Im f(jy) have a common real root
        y_iv = _axis_root(coef)
        if y_iv is not None:
            a, b = y_iv
            return Decision.refuted(
                cond,
                {"root_on_axis_between": [complex(0, float(a) * self.omega0), complex(0, float(b) * self.omega0)]},
                reason="f(j y) = 0 for a real y in the interval (exact gcd and Sturm count)",
                covers=covers,
            )
        return Decision.undecided(
            cond,
            f"a root lies within about {closest:.1e} rad/s of the imaginary axis: not separated from it at 240 digits",
            covers=covers,
        )

    def _curve_polys(self, c: complex) -> tuple[list[Fraction], list[Fraction]]:
        """Exact ``(|E(x)|^2, |D(x)|^2)`` (ascending, degree 12 and 4) with ``E = N - (c/omega0) D`` (x real).

        ``N(x) = -(jx)^3 (jx+1)^3 = j x^3 - 3 x^4 - 3j x^5 + x^6`` and ``D(x) = (jx + pi)^2`` so
        ``lambda(x) = omega0 N(x)/D(x)`` and ``|D(x)|^2 = (x^2 + pi^2)^2``."""
        w0f = Fraction(self.omega0)
        pi = Fraction(self.p) / w0f
        cr, ci = (v / w0f for v in cfrac(c))
        Z = Fraction(0)
        # E = N - c D: coefficients (re, im), D = pi^2 + 2 pi j x - x^2
        re = [-cr * pi * pi, 2 * pi * ci, cr, Z, Fraction(-3), Z, Fraction(1)]
        im = [-ci * pi * pi, -2 * pi * cr, ci, Fraction(1), Z, Fraction(-3), Z]
        A = [a + b for a, b in zip(rpoly_mul(re, re), rpoly_mul(im, im), strict=True)]
        dq = [pi * pi, Z, Fraction(1)]
        return A, rpoly_mul(dq, dq)

    def _distance_estimate(self, c: complex) -> tuple[float, float]:
        """Floating-point ``(min_x |lambda(x) - c|, argmin x)`` over the curve (x = w/omega0): the real
        critical points of ``|N/D - c|^2``, roots of its derivative's numerator ``A'(x)(x^2+pi^2) - 4x A(x)``
        (``A = |E|^2``); an estimate, not a bound."""
        P = np.polynomial.polynomial
        w0 = self.omega0
        pi = self.p / w0
        cn = complex(c) / w0
        re = np.array([-cn.real * pi * pi, 2 * pi * cn.imag, cn.real, 0.0, -3.0, 0.0, 1.0])
        im = np.array([-cn.imag * pi * pi, -2 * pi * cn.real, cn.imag, 1.0, 0.0, -3.0, 0.0])
        A: np.ndarray = P.polyadd(P.polymul(re, re), P.polymul(im, im))
        dq = np.array([pi * pi, 0.0, 1.0])
        num = P.polysub(P.polymul(P.polyder(A), dq), P.polymul(np.array([0.0, 4.0]), A))
        xs = np.concatenate([P.polyroots(num).real, [0.0]])
        dist = np.sqrt(np.maximum(P.polyval(xs, A), 0.0)) / P.polyval(xs, dq)
        k = int(np.argmin(dist))
        return float(dist[k] * w0), float(xs[k])

    @staticmethod
    def _positive_float(h: list[Fraction]) -> bool:
        """Float filter: the monic real polynomial ``h`` (exact, ascending) has no real root, proved by
        Smith's inclusion discs around its float roots none of which meets the real axis."""
        hf = np.array([float(a) for a in h])
        if hf[-1] != 1.0 or not np.all(np.isfinite(hf)):
            return False
        err = 2.0**-52 * np.abs(hf) * INFLATE + TINY  # float(Fraction) is correctly rounded
        err[-1] = 0.0
        roots = np.polynomial.polynomial.polyroots(hf)
        if roots.size != hf.size - 1:
            return False
        rad = smith_radii(hf[None, :].astype(complex), err[None, :], roots[None, :].astype(complex))[0] * INFLATE
        return bool(np.all(np.abs(roots.imag) > rad))

    def _curve_decision(self, c: complex, r: float) -> Decision:
        """The closed disc ``|lambda - c| <= r`` does not meet the boundary curve: ``h(x) = |E(x)|^2 -
        (r/omega0)^2 |D(x)|^2 > 0`` on R (degree 12, monic), proved by :meth:`_positive_float` at
        ``r' = r + 0.9 (d - r)`` (d the estimated distance), ``r + 0.5 (d - r)``, then r, else by an exact
        Sturm count; ``margin = r' - r`` (rad/s) bounds ``distance - r`` from below.  fails: a real x with
        ``h(x) <= 0`` (exactly), i.e. the curve point ``lambda(x)`` lies in the disc."""
        cond = f"the disc |lambda - ({c:.6g})| <= {r:.6g} does not meet the boundary curve lambda(w)"
        w0f = Fraction(self.omega0)
        A, D4 = self._curve_polys(c)
        D4 = D4 + [Fraction(0)] * (len(A) - len(D4))

        def h_at(rp: float) -> list[Fraction]:
            q = (Fraction(rp) / w0f) ** 2
            return [a - q * d for a, d in zip(A, D4, strict=True)]

        d_est, x_star = self._distance_estimate(c)
        tries = [r + f * (d_est - r) for f in (0.9, 0.5)] if d_est > r else []
        for rp in [*tries, r]:
            if rp >= r and self._positive_float(h_at(rp)):
                m = Fraction(rp) - Fraction(r)
                return Decision.proved(
                    cond,
                    down(m),
                    _DISC_UNIT,
                    reason=f"h > 0 on R at radius {rp:.6g} (root inclusion discs off the axis)",
                )
        h = h_at(r)
        xf = Fraction(x_star)
        if rpoly_eval(h, xf) <= 0:
            return Decision.refuted(
                cond,
                self._curve_witness(x_star, c),
                reason="h(x) <= 0 exactly: the curve point lambda(x) lies in the disc",
            )
        count, ivs = real_root_count(h)
        if count == 0:
            return Decision.proved(cond, 0.0, _DISC_UNIT, reason="h > 0 on R (exact Sturm count: no real root)")
        a, b = ivs[0]
        for x in ((a + b) / 2, a, b):
            if rpoly_eval(h, x) <= 0:
                return Decision.refuted(
                    cond,
                    self._curve_witness(float(x), c),
                    reason="h(x) <= 0 exactly: the curve point lambda(x) lies in the disc",
                )
        return Decision.refuted(
            cond,
            {"x_between": [float(a), float(b)], "w_between": [float(a) * self.omega0, float(b) * self.omega0]},
            reason="h has a real root in the interval (exact Sturm count): the curve touches the disc's edge there",
        )

    def _curve_witness(self, x: float, c: complex) -> dict:
        lam = complex(self.boundary_at(x * self.omega0))
        return {"x": float(x), "w": float(x) * self.omega0, "lambda": lam, "distance": abs(lam - complex(c))}

    def disc_decision(self, center, radius) -> Decision:
        """Whether the closed disc ``|lambda - center| <= radius`` lies in K, proved.

        K is a union of components of the complement of the curve ``lambda(w)`` (module docstring), so the
        disc lies in K iff its centre does (:meth:`point_decision`) and it does not meet the curve, i.e.
        ``h(x) = |N(x) - c D(x)|^2 - r^2 |D(x)|^2 > 0`` for every real x (normalized units; proved by root
        inclusion discs off the real axis, else an exact Sturm count).  holds: ``margin`` is a proved lower
        bound of (distance from the centre to the curve) - radius, rad/s.  fails: the centre's witness, or a
        curve point ``lambda(x)`` inside the disc (outside K: its polynomial has the root ``s = j x omega0``).
        Sampled K: inconclusive with the floating-point estimate.

        Parameters
        ----------
        center : complex
            Centre c (rad/s).
        radius : float
            Radius r >= 0 (rad/s).
        """
        c, r = complex(center), float(radius)
        if not (math.isfinite(c.real) and math.isfinite(c.imag)):
            raise InputError(f"center must be finite, got {center!r}")
        if not (r >= 0 and math.isfinite(r)):
            raise InputError(f"radius must be finite and >= 0, got {radius!r}")
        cond = f"disc |lambda - ({c:.6g})| <= {r:.6g} inside K(p, omega0)"
        if self.sampled:
            ok = bool(self.contains(c)[0]) and self.disc_clearance(c, r) > 1e-9
            return self._sampled_undecided(cond, f"{'inside' if ok else 'not inside'} (floating point)")
        cd = self.point_decision(c)
        if cd.fails:
            assert cd.witness is not None  # a failing Decision carries its witness (Decision.__post_init__)
            return Decision.refuted(cond, {"center_outside": dict(cd.witness)}, reason="its centre is not in K")
        cl = self._curve_decision(c, r)
        if cl.fails:
            assert cl.witness is not None  # a failing Decision carries its witness (Decision.__post_init__)
            return Decision.refuted(cond, dict(cl.witness), reason=cl.reason)
        if cd.inconclusive:
            return Decision.undecided(cond, f"centre: {cd.reason}")
        return Decision.proved(
            cond, cl.margin, _DISC_UNIT, reason=f"centre in K (root margin {cd.margin:.3g} rad/s); {cl.reason}"
        )

    def disc_outside(self, center, radius) -> Decision:
        """Whether the closed disc ``|lambda - center| <= radius`` lies entirely outside K, proved: its centre
        fails :meth:`point_decision` and the disc does not meet the boundary curve.  ``center`` (complex) and
        ``radius`` (float) in rad/s."""
        c, r = complex(center), float(radius)
        cond = f"disc |lambda - ({c:.6g})| <= {r:.6g} outside K(p, omega0)"
        if self.sampled:
            return self._sampled_undecided(cond, "not computed")
        cd = self.point_decision(c)
        if not cd.fails:
            return Decision.undecided(cond, "its centre is not proved outside K")
        cl = self._curve_decision(c, r)
        if cl.holds:
            return Decision.proved(cond, cl.margin, _DISC_UNIT, reason="centre outside K; " + cl.reason)
        return Decision.undecided(cond, "the disc is not proved clear of the boundary curve")

    def eigenvalue_decision(self, K, error=None) -> Decision:
        """Whether every eigenvalue of the matrix whose entries lie within ``error`` of ``K`` lies in K(p,
        omega0), proved.

        Enclosures (:func:`mpadrc.linear._sound.eigenvalue_enclosures`): the Gershgorin discs of ``V^-1 K V``
        (V the computed eigenvectors, every rounding bounded), then the row and the column Gershgorin discs
        of ``K`` inflated by ``error``.  holds: every disc of one family is inside K (:meth:`disc_decision`;
        the union holds every eigenvalue), margin the smallest disc margin (rad/s).  fails: a connected
        component of m discs (it holds exactly m eigenvalues) all proved outside K (:meth:`disc_outside`),
        witness one of its centres.  Otherwise inconclusive (a defective or Jordan-block K gives wide,
        overlapping discs).

        Parameters
        ----------
        K : (n, n) array_like
            The float matrix (``fl(B @ beta0)``).
        error : (n, n) array_like, optional
            Entrywise bound of ``|true matrix - K|`` (default 0: K taken as exact).
        """
        Km = np.asarray(K)
        n = Km.shape[0]
        EK = np.zeros((n, n)) if error is None else np.asarray(error, dtype=float)
        cond = "every eigenvalue of B beta0 in K(p, omega0)"
        ev = np.linalg.eigvals(Km)
        est = ("inside" if bool(np.all(self.contains(ev))) else "not all inside") + " (floating-point eigenvalues)"
        if self.sampled:
            return self._sampled_undecided(cond, est)
        families = []
        enc = eigenvalue_enclosures(Km, EK)
        if enc is not None:
            families.append(("Gershgorin discs of V^-1 (B beta0) V", *enc))
        absK = np.abs(Km)
        off = absK - np.diag(np.diag(absK))
        d = np.diag(Km).astype(complex)
        families.append(("row Gershgorin discs of B beta0", d, (off.sum(axis=1) + EK.sum(axis=1)) * INFLATE + TINY))
        families.append(("column Gershgorin discs of B beta0", d, (off.sum(axis=0) + EK.sum(axis=0)) * INFLATE + TINY))
        reasons = []
        for name, cs, rs in families:
            decs = [self.disc_decision(c, r) for c, r in zip(cs, rs, strict=True)]
            if all(x.holds for x in decs):
                return Decision.proved(
                    cond,
                    min(_proved_margin(x) for x in decs),
                    _DISC_UNIT,
                    reason=f"every one of the {name} (rounding bounded) is inside K",
                )
            lab = separated(np.asarray(cs, dtype=complex), np.asarray(rs, dtype=float))
            for comp in sorted(set(lab.tolist())):
                ks = [k for k in range(len(cs)) if lab[k] == comp]
                outs = [self.disc_outside(cs[k], rs[k]) for k in ks]
                if all(o.holds for o in outs):
                    k = ks[0]
                    return Decision.refuted(
                        cond,
                        {"eigenvalue": complex(cs[k]), "radius": float(rs[k]), "eigenvalues_in_component": len(ks)},
                        reason=f"{len(ks)} of the {name} form a component lying outside K: "
                        f"it holds {len(ks)} eigenvalue(s), none in K",
                    )
            bad = next((x for x in decs if not x.holds), None)
            reasons.append(f"{name}: {bad.condition} is {bad.status}" if bad is not None else name)
        return Decision.undecided(
            cond,
            "no enclosure family decides (wide or overlapping discs, as for a defective matrix): " + "; ".join(reasons),
            estimate=est,
        )

    # ------------------------------------------------------------------ numerical disc tools
    def disc_clearance(self, center: complex, radius: float) -> float:
        """``min |lambda(w) - center| - radius`` over the boundary curve, relative to ``|center| + radius``
        (> 0: the disc does not meet the curve), in floating point (an estimate, not a verdict: the verdict
        is :meth:`disc_decision`).

        Continuous: the minimum of ``|N(x)/D(x) - c|`` over the real critical points (roots of its
        derivative's numerator, :meth:`_distance_estimate`).  Sampled: a dense grid of the unit circle.

        Parameters
        ----------
        center : complex
            Centre c (rad/s).
        radius : float
            Radius r (rad/s).
        """
        c, r = complex(center), float(radius)
        scale = abs(c) + r
        if scale == 0:
            return -1.0
        if not self.sampled:
            d, _ = self._distance_estimate(c)
        else:
            d = float(np.min(np.abs(self._dense_sampled_boundary - c)))
        return (d - r) / scale

    def disc_inside(self, center: complex, radius: float) -> bool:
        """The closed disc ``|lambda - center| <= radius`` is *proved* inside K (``disc_decision(...).holds``;
        False when refuted or inconclusive).  ``center`` (complex) and ``radius`` (float) in rad/s."""
        return self.disc_decision(center, radius).holds

    def _disc_estimate(self, center: complex, radius: float) -> bool:
        """Floating-point disc test (the centre's float roots and the estimated clearance): numerical."""
        return bool(self._float_inside(np.array([complex(center)]))[0]) and self.disc_clearance(center, radius) > 1e-9

    def _float_inside(self, z: np.ndarray) -> np.ndarray:
        """Floating-point membership of the points ``z`` (max Re of the float roots < 0; sampled: spectral
        radius < 1): an estimate, for the numerical scans."""
        if self.sampled:
            return self._membership_sampled(z).inside
        w0, pi = self.omega0, self.p / self.omega0
        kap = z / w0
        Cm = np.zeros((z.size, 6, 6), dtype=complex)
        Cm[:, 0, :] = -np.stack(
            [np.full(z.size, 3.0), np.full(z.size, 3.0), np.ones(z.size), kap, 2 * pi * kap, pi * pi * kap], axis=1
        )
        Cm[:, np.arange(1, 6), np.arange(0, 5)] = 1.0
        return np.max(np.linalg.eigvals(Cm).real, axis=1) < 0

    def disc_scale_interval(
        self, centers, radii, *, t_max: float = 1e8, rtol: float = 1e-4
    ) -> tuple[float, float] | None:
        """Scales t (an interval containing 1) with every disc ``t * D(c_i, r_i)`` inside K; None if a disc
        at t = 1 is not.  Bisection on each side (the scaled disc family is not assumed monotone: the
        interval is the connected one found by a geometric scan then bisected).  Numerical (the floating-point
        disc test :meth:`disc_clearance`), not a verdict: the verdict at t = 1 is :meth:`disc_decision`.

        Parameters
        ----------
        centers : array_like of complex
            Centres ``c_i`` of the discs (e.g. the Gershgorin discs of ``B beta0``).
        radii : array_like of float
            Their radii ``r_i``.
        t_max : float
            The scan stops at ``t_max`` upward and ``1 / t_max`` downward (then that end is returned).
        rtol : float
            Bisection to ``|log(t_bad / t_good)| <= rtol``.
        """
        cs = np.atleast_1d(np.asarray(centers, dtype=complex))
        rs = np.atleast_1d(np.asarray(radii, dtype=float))

        def ok(t: float) -> bool:
            if not np.all(self._float_inside(t * cs)):
                return False
            return all(self.disc_clearance(t * ci, t * ri) > 1e-9 for ci, ri in zip(cs, rs, strict=True))

        if not ok(1.0):
            return None

        def edge(direction: float) -> float:
            good, t = 1.0, 1.0
            while True:
                t = t * 2.0**direction
                if t > t_max or t < 1.0 / t_max:
                    return t_max if direction > 0 else 1.0 / t_max
                if not ok(t):
                    bad = t
                    break
                good = t
            while abs(math.log(bad / good)) > rtol:
                m = math.sqrt(bad * good)
                if ok(m):
                    good = m
                else:
                    bad = m
            return good

        return (edge(-1.0), edge(1.0))


@functools.lru_cache(maxsize=4096)
def _point_decision(p: float, omega0: float, lam: complex) -> Decision:
    """:meth:`StabilityRegion.point_decision` of the continuous K(p, omega0), cached (a Decision is frozen;
    the Gershgorin discs of rows and columns and the eigenvalue enclosures share their centres)."""
    return StabilityRegion(p=p, omega0=omega0, Ts=None)._point_decision(lam)


def _lc_inside(lam: float, p: float, omega0: float) -> bool:
    """Exact Lienard-Chipart test of the real point ``lam`` (rad/s) for ``p``, ``omega0`` (module docstring)."""
    w0 = Fraction(omega0)
    pi, k = Fraction(p) / w0, Fraction(lam) / w0
    if k <= 0:
        return False
    q = 2 * (3 - 2 * pi) ** 2 * k * k + (27 * pi**3 - 90 * pi**2 + 87 * pi - 16) * k + 8 * pi
    return q < 0 and 8 - 9 * k + 6 * pi * k > 0


@functools.lru_cache(maxsize=256)
def _inner_real_window(p: float, omega0: float) -> tuple[tuple[float, float], ...]:
    """The real section of K(p, omega0) with proved inner edges (:meth:`StabilityRegion.real_window`)."""
    import mpmath

    with mpmath.workdps(50):
        w0 = mpmath.mpf(omega0)
        pi = mpmath.mpf(p) / w0
        qa, qb, qc = 2 * (3 - 2 * pi) ** 2, 27 * pi**3 - 90 * pi**2 + 87 * pi - 16, 8 * pi
        disc = qb * qb - 4 * qa * qc
        if qa == 0 or disc <= 0:
            return ()
        sq = mpmath.sqrt(disc)
        # the two roots of Q without cancellation (q = -(b + sign(b) sqrt(disc)) / 2: roots q/a and c/q)
        qq = -(qb + mpmath.sign(qb) * sq) / 2
        k1, k2 = sorted([qq / qa, qc / qq])
        if 9 - 6 * pi > 0:
            k2 = min(k2, 8 / (9 - 6 * pi))
        if not (0 < k1 < k2):
            return ()
        lo, hi = float(k1 * w0), float(k2 * w0)

    def inward(x: float, toward: float) -> float | None:
        for _ in range(256):
            if _lc_inside(x, p, omega0):
                return x
            x = math.nextafter(x, toward)
        return None

    a, b = inward(lo, hi), inward(hi, lo)
    if a is None or b is None or not a < b:
        return ()
    return ((a, b),)


def _axis_root(coef) -> tuple[Fraction, Fraction] | None:
    """An isolating interval of a real y with ``f(j y) = 0`` for the polynomial with Gaussian rational
    ascending coefficients ``coef`` (exact: the gcd of ``Re f(jy)`` and ``Im f(jy)`` and its Sturm count), or
    None when there is none."""
    import sympy as sp

    y = sp.Symbol("y")
    R, I = sp.Integer(0), sp.Integer(0)
    for i, (ar, ai) in enumerate(coef):
        a, b = sp.Rational(ar.numerator, ar.denominator), sp.Rational(ai.numerator, ai.denominator)
        # (a + j b) j^i y^i
        re, im = ((a, b), (-b, a), (-a, -b), (b, -a))[i % 4]
        R += re * y**i
        I += im * y**i
    g = sp.gcd(sp.Poly(R, y, domain=sp.QQ), sp.Poly(I, y, domain=sp.QQ))
    if g.degree() < 1 or g.count_roots() == 0:
        return None
    (a, b), _ = g.intervals()[0]
    return Fraction(int(sp.numer(a)), int(sp.denom(a))), Fraction(int(sp.numer(b)), int(sp.denom(b)))


def stability_region(p: float, omega0: float, Ts: float | None = None, *, delay: float = 0.0) -> StabilityRegion:
    """K(p, omega0) or, with ``Ts`` (s), the sampled K(p, omega0, Ts) (ZOH plant and controller).

    Parameters
    ----------
    p, omega0 : float
        Filter pole (Eq. 26) and ESO bandwidth (Eq. 39), rad/s, > 0.
    Ts : float, optional
        Sample period; the one-axis sampled loop is built as in :func:`mpadrc.linear.sampled_loop`.
    delay : float
        With ``Ts``: the computational delay of that loop, samples (:func:`mpadrc.linear.sampled_loop`,
        ``delay=``).  The gain lambda multiplies the delay line (``z_i = lambda u[k-i]``), so the loop stays
        ``F + lambda g c`` with ``g`` rank one: ``g`` feeds ``Gamma0`` (when ``m = 0``) and the line's first
        slot, ``c = [0, Cu, 0]`` (MP-ADRC has no feed-through from y to u).

    Examples
    --------
    >>> K = stability_region(80.0, 3e4)
    >>> [round(a, 1) for a in K.real_window()[0]]
    [40.6, 26334.1]
    """
    p, w0 = positive(p, "p"), positive(omega0, "omega0")
    if Ts is None:
        if delay:
            raise InputError("a delay needs Ts (it is in samples)")
        return StabilityRegion(p=p, omega0=w0, Ts=None)
    Ts = positive(Ts, "Ts")
    ctrl = mp_adrc(p, w0, 1.0, n=1)
    check_resolvable(Ts, float(np.max(np.abs(np.linalg.eigvals(ctrl.A)))))
    # one axis, plant x'' = lambda u: Phi = [[1, Ts], [0, 1]], Gamma = [Ts^2/2, Ts] lambda
    Phi = np.array([[1.0, Ts], [0.0, 1.0]])
    Gam = np.array([[Ts * Ts / 2.0], [Ts]])
    Cp = np.array([[1.0, 0.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SampledESOWarning)
        d = ctrl.discretize(Ts, "zoh", warn=False)
    Y, UA = ctrl.input_slice("y"), ctrl.input_slice("u_applied")
    Cu = ctrl.C[:1]
    if np.any(ctrl.D[:1, Y] != 0):
        raise AssertionError("MP-ADRC has no direct feed-through from y to u")
    if delay:
        F, g, c = _delayed_region_matrices(Ts, _checked_delay(delay, 1), Cp, d.Ad, d.Bd[:, Y], d.Bd[:, UA], Cu)
        return StabilityRegion(p=p, omega0=w0, Ts=Ts, _F=frozen(F), _g=frozen(g), _c=frozen(c), delay=float(delay))
    F = np.block([[Phi, np.zeros((2, Cu.shape[1]))], [d.Bd[:, Y] @ Cp, d.Ad + d.Bd[:, UA] @ Cu]])
    g = np.vstack([Gam, np.zeros((Cu.shape[1], 1))])
    c = np.hstack([np.zeros((1, 2)), Cu])
    return StabilityRegion(p=p, omega0=w0, Ts=Ts, _F=frozen(F), _g=frozen(g), _c=frozen(c))


def _delayed_region_matrices(Ts: float, delay: float, Cp, Ad, Bd_y, Bd_ua, Cu):
    """``(F, g, c)`` of the one-axis sampled loop ``x'' = lambda u`` with ``delay`` samples (states
    ``[x, x', x_c, z_1 .. z_L]``, ``z_i = lambda u[k-i]``; :func:`mpadrc.linear.sampled.delayed_hold`)."""
    Phi, G0, G1, m, f = delayed_hold(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), Ts, delay)
    nc = Ad.shape[0]
    L = m + (1 if f > 0.0 else 0)
    N = 2 + nc + L
    z0 = 2 + nc
    F = np.zeros((N, N))
    F[:2, :2] = Phi
    if m >= 1:
        F[:2, z0 + m - 1 : z0 + m] = G0
    if f > 0.0:
        F[:2, z0 + m : z0 + m + 1] = G1
    F[2:z0, :2] = Bd_y @ Cp
    F[2:z0, 2:z0] = Ad + Bd_ua @ Cu
    for i in range(1, L):
        F[z0 + i, z0 + i - 1] = 1.0
    g = np.zeros((N, 1))
    if m == 0:
        g[:2] = G0
    if L:
        g[z0, 0] = 1.0
    c = np.zeros((1, N))
    c[:, 2:z0] = Cu
    return F, g, c


@dataclass(frozen=True, eq=False)
class RegionPicture:
    """What :func:`mpadrc.plotting.region_plot` draws: K's boundary, a membership map of K on a log-polar grid,
    the eigenvalues and the Gershgorin discs of the loop matrix ``B beta0`` (rows and columns), and the verdicts.

    Log-polar coordinates: ``lambda = r e^(j theta)`` is drawn at ``log10(r / r_min) (cos theta, sin theta)``, so
    gains decades apart (0.3 and 5000 rad/s, say) share one picture.
    """

    region: StabilityRegion
    label: str
    boundary: np.ndarray
    eigenvalues: np.ndarray
    row_centers: np.ndarray
    row_radii: np.ndarray
    col_centers: np.ndarray
    col_radii: np.ndarray
    eigenvalues_in_region: bool
    rows_in_region: bool
    cols_in_region: bool
    real_window: tuple[tuple[float, float], ...]
    r_min: float
    r_max: float
    grid_r: np.ndarray
    grid_theta: np.ndarray
    grid_inside: np.ndarray

    @property
    def discs_in_region(self) -> bool:
        return self.rows_in_region or self.cols_in_region


def log_range(mags) -> tuple[float, float]:
    """The radial range ``(r_min, r_max)`` of a log-polar picture: whole decades at least 30x beyond the smallest
    and the largest of the positive, finite magnitudes ``mags`` (eigenvalues, disc extents, window edges)."""
    m = [float(x) for x in mags if 0 < x < math.inf]
    return 10.0 ** math.floor(math.log10(min(m) / 30.0)), 10.0 ** math.ceil(math.log10(max(m) * 30.0))


def region_picture(K, region: StabilityRegion, label: str = "", *, n_r: int = 120, n_theta: int = 121) -> RegionPicture:
    """Collect K's boundary, a log-polar membership map and the eigenvalues/discs of the loop matrix ``K``
    (= B beta0) for a figure.

    Parameters
    ----------
    K : (n, n)
        The loop matrix ``B beta0``.
    region : StabilityRegion
        From :func:`stability_region`.
    label : str
        Title of the panel.
    n_r, n_theta : int
        Resolution of the membership map.
    """
    from mpadrc.linear.discs import gershgorin

    g = gershgorin(K)
    ev_in = bool(np.all(region.contains(g.eigenvalues)))
    rows = all(region.disc_inside(c, r) for c, r in zip(g.row_centers, g.row_radii, strict=True))
    cols = all(region.disc_inside(c, r) for c, r in zip(g.col_centers, g.col_radii, strict=True))
    win = region.real_window()
    mags = [abs(z) for z in g.eigenvalues if z != 0] + [a for w in win for a in w if 0 < a < math.inf]
    mags += [abs(c) + r for c, r in zip(g.row_centers, g.row_radii, strict=True)]
    mags += [abs(c) + r for c, r in zip(g.col_centers, g.col_radii, strict=True)]
    r_min, r_max = log_range(mags)
    bnd = region.boundary()
    rr = np.geomspace(r_min, r_max, int(n_r))
    th = np.linspace(-np.pi, np.pi, int(n_theta))
    Z = rr[:, None] * np.exp(1j * th[None, :])
    inside = region.contains(Z.ravel()).reshape(Z.shape)
    return RegionPicture(
        region=region,
        label=label,
        boundary=frozen(np.concatenate([bnd, np.conj(bnd[::-1])]), complex),
        eigenvalues=g.eigenvalues,
        row_centers=g.row_centers,
        row_radii=g.row_radii,
        col_centers=g.col_centers,
        col_radii=g.col_radii,
        eigenvalues_in_region=ev_in,
        rows_in_region=bool(rows),
        cols_in_region=bool(cols),
        real_window=win,
        r_min=float(r_min),
        r_max=float(r_max),
        grid_r=frozen(rr),
        grid_theta=frozen(th),
        grid_inside=frozen(inside, bool),
    )
