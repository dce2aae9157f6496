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
(``sigma = s/omega0``, ``kappa = lambda/omega0``, ``pi = p/omega0``), each root with a
first-order error bound; a root whose real part is within its bound of zero
is *undecided* and counts as not in K (the tests never trust a boundary point).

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
unit circle, ``lambda(theta) = 1 / (c^T (e^{j theta} I - F)^{-1} g)``.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

import numpy as np

from mpadrc.controllers import SampledESOWarning, mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear._checks import frozen, positive
from mpadrc.linear.sampled import check_resolvable

__all__ = [
    "StabilityRegion",
    "stability_region",
    "RegionMembership",
    "upper_edge_limit",
    "upper_edge_series",
    "real_window_closed_form",
    "RegionPicture",
    "region_picture",
]

#: Relative safety factor on the first-order root error bound (membership is "undecided" inside it).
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


def real_window_closed_form(p: float, omega0: float) -> tuple[float, float]:
    """The real section ``(lo, hi)`` of K(p, omega0) from the Lienard-Chipart conditions (rad/s): the closed
    form :func:`mpadrc.linear.tuning.siso_window` (the one-axis window is the real section of K), with an
    InputError where there is none."""
    from mpadrc.linear.tuning import siso_window

    lo, hi = siso_window(p, omega0)
    if math.isnan(lo):
        raise InputError(f"no real stability window at p/omega0 = {float(p) / float(omega0):g}")
    return lo, hi


@dataclass(frozen=True, eq=False)
class RegionMembership:
    """Membership of points lambda in K: ``inside`` (decided and in K), ``undecided`` (a root within its
    error bound of the stability boundary), and the stability margin (continuous: ``max Re s`` of the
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

    @property
    def sampled(self) -> bool:
        return self.Ts is not None

    # ------------------------------------------------------------------ membership
    def membership(self, lam) -> RegionMembership:
        """Decide ``lambda in K`` for ``lam``, an array of complex points (see :class:`RegionMembership`)."""
        z = np.atleast_1d(np.asarray(lam, dtype=complex)).ravel()
        if not np.all(np.isfinite(z)):
            raise InputError("lambda must be finite")
        if self.sampled:
            return self._membership_sampled(z)
        return self._membership_continuous(z)

    def contains(self, lam) -> np.ndarray:
        """Boolean array: decided inside K, for each complex point of ``lam`` (as :meth:`membership`)."""
        return self.membership(lam).inside

    def _membership_continuous(self, z: np.ndarray) -> RegionMembership:
        w0, pi = self.omega0, self.p / self.omega0
        kap = z / w0
        N = z.size
        # sigma^6 + 3 sigma^5 + 3 sigma^4 + sigma^3 + kap sigma^2 + 2 kap pi sigma + kap pi^2 (descending)
        coef = np.zeros((N, 7), dtype=complex)
        coef[:, 0], coef[:, 1], coef[:, 2], coef[:, 3] = 1.0, 3.0, 3.0, 1.0
        coef[:, 4], coef[:, 5], coef[:, 6] = kap, 2 * pi * kap, pi * pi * kap
        Cm = np.zeros((N, 6, 6), dtype=complex)
        Cm[:, 0, :] = -coef[:, 1:]
        Cm[:, np.arange(1, 6), np.arange(0, 5)] = 1.0
        roots = np.linalg.eigvals(Cm)
        # one Newton step, then a first-order error bound eps * sum|c_k||s|^k / |f'(s)|
        pw = np.arange(6, -1, -1)
        for _ in range(2):
            f = np.einsum("nk,nrk->nr", coef, roots[:, :, None] ** pw[None, None, :])
            df = np.einsum("nk,nrk->nr", coef[:, :-1] * pw[None, :-1], roots[:, :, None] ** (pw[None, None, :-1] - 1))
            ok = np.abs(df) > 0
            roots = np.where(ok, roots - np.where(ok, f / np.where(ok, df, 1.0), 0.0), roots)
        absr = np.abs(roots)
        scale = np.einsum("nk,nrk->nr", np.abs(coef), absr[:, :, None] ** pw[None, None, :])
        df = np.einsum("nk,nrk->nr", coef[:, :-1] * pw[None, :-1], roots[:, :, None] ** (pw[None, None, :-1] - 1))
        with np.errstate(divide="ignore"):
            err = _ROOT_SAFETY * np.finfo(float).eps * scale / np.abs(df)
        # a multiple root (df = 0) gets the eps^(1/m) bound of its cluster: use the spread as a bound
        err = np.where(np.isfinite(err), err, np.sqrt(np.finfo(float).eps) * (1 + absr))
        re = roots.real
        idx = np.argmax(re, axis=1)
        mre = re[np.arange(N), idx]
        undecided = np.any(np.abs(re) <= err, axis=1)
        inside = np.all(re < -err, axis=1)
        return RegionMembership(points=frozen(z, complex), inside=frozen(inside, bool),
                                undecided=frozen(undecided, bool), margin=frozen(mre * w0),
                                error_bound=frozen(np.max(err, axis=1) * w0))

    def _membership_sampled(self, z: np.ndarray) -> RegionMembership:
        F, g, c = self._F, self._g, self._c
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
        return RegionMembership(points=frozen(z, complex), inside=frozen(inside, bool),
                                undecided=frozen(undecided, bool), margin=frozen(rho - 1.0),
                                error_bound=frozen(err))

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
            F, g, c = self._F, self._g, self._c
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
            Nn = -P.polymul(P.polypow(jx, 3), P.polypow(jx + np.array([1, 0]), 3))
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
                    t = (lam / d)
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
        """The positive real section of K: intervals of real lambda > 0 (rad/s)."""
        return self.ray_intervals(1.0)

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
            ivs = self.ray_intervals(zi)
            acc = [(max(a, c), min(b, d)) for a, b in acc for c, d in ivs if max(a, c) < min(b, d)]
        return tuple(acc)

    # ------------------------------------------------------------------ discs
    def disc_clearance(self, center: complex, radius: float) -> float:
        """``min |lambda(w) - center| - radius`` over the boundary curve, relative to ``|center| + radius``
        (> 0: the disc does not meet the curve).

        Continuous: the minimum of the degree-12 real polynomial ``|N(x) - c D(x)|^2`` (x = w/omega0) over
        its real critical points (roots of its derivative) and a dense grid.  Sampled: a dense grid of the
        unit circle (not a proof).
        """
        c, r = complex(center), float(radius)
        scale = abs(c) + r
        if scale == 0:
            return -1.0
        if not self.sampled:
            P = np.polynomial.polynomial
            w0 = self.omega0
            cn = c / w0
            jx = np.array([0, 1j])
            Nn = -P.polymul(P.polypow(jx, 3), P.polypow(jx + np.array([1, 0]), 3))
            Dn = P.polypow(jx + np.array([self.p / w0, 0]), 2)
            E = P.polysub(Nn, cn * Dn)
            h = np.real(P.polymul(E, np.conj(E)))  # |E(x)|^2 for real x
            dh = P.polyder(h)
            crit = P.polyroots(dh)
            xs = [float(x.real) for x in crit if abs(x.imag) <= 1e-3 * (1 + abs(x.real))]
            grid = np.geomspace(1e-7, 1e4, 3000)
            xs = np.concatenate([np.array(xs), grid, -grid, [0.0]])
            lam = self.boundary_at(xs * w0)
        else:
            lam = self._dense_sampled_boundary
        d = float(np.min(np.abs(lam - c)))
        return (d - r) / scale

    def disc_inside(self, center: complex, radius: float, rtol: float = 1e-9) -> bool:
        """Whether the closed disc ``|lambda - center| <= radius`` lies in K: its centre is in K and it does
        not meet the boundary curve (K is a union of the curve's complementary components): its
        :meth:`disc_clearance` (relative to ``|center| + radius``) exceeds ``rtol``."""
        if not bool(self.contains(center)[0]):
            return False
        return self.disc_clearance(center, radius) > rtol

    def disc_scale_interval(
        self, centers, radii, *, t_max: float = 1e8, rtol: float = 1e-4
    ) -> tuple[float, float] | None:
        """Scales t (an interval containing 1) with every disc ``t * D(c_i, r_i)`` inside K; None if a disc
        at t = 1 is not.  Bisection on each side (the scaled disc family is not assumed monotone: the
        interval is the connected one found by a geometric scan then bisected).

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
            return all(self.disc_inside(t * ci, t * ri) for ci, ri in zip(cs, rs, strict=True))

        if not ok(1.0):
            return None

        def edge(direction: float) -> float:
            good, t = 1.0, 1.0
            while True:
                t = t * 2.0 ** direction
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


def stability_region(p: float, omega0: float, Ts: float | None = None) -> StabilityRegion:
    """K(p, omega0) or, with ``Ts`` (s), the sampled K(p, omega0, Ts) (ZOH plant and controller).

    Parameters
    ----------
    p, omega0 : float
        Filter pole (Eq. 26) and ESO bandwidth (Eq. 39), rad/s, > 0.
    Ts : float, optional
        Sample period; the one-axis sampled loop is built as in :func:`mpadrc.linear.sampled_loop`.

    Examples
    --------
    >>> K = stability_region(80.0, 3e4)
    >>> [round(a, 1) for a in K.real_window()[0]]
    [40.6, 26334.1]
    """
    p, w0 = positive(p, "p"), positive(omega0, "omega0")
    if Ts is None:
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
    F = np.block([[Phi, np.zeros((2, Cu.shape[1]))], [d.Bd[:, Y] @ Cp, d.Ad + d.Bd[:, UA] @ Cu]])
    g = np.vstack([Gam, np.zeros((Cu.shape[1], 1))])
    c = np.hstack([np.zeros((1, 2)), Cu])
    return StabilityRegion(p=p, omega0=w0, Ts=Ts, _F=frozen(F), _g=frozen(g), _c=frozen(c))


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


def region_picture(K, region: StabilityRegion, label: str = "", *, n_r: int = 120, n_theta: int = 121
                   ) -> RegionPicture:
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
    return RegionPicture(region=region, label=label, boundary=frozen(np.concatenate([bnd, np.conj(bnd[::-1])]),
                                                                     complex),
                         eigenvalues=g.eigenvalues, row_centers=g.row_centers, row_radii=g.row_radii,
                         col_centers=g.col_centers, col_radii=g.col_radii, eigenvalues_in_region=ev_in,
                         rows_in_region=bool(rows), cols_in_region=bool(cols), real_window=win,
                         r_min=float(r_min), r_max=float(r_max), grid_r=frozen(rr), grid_theta=frozen(th),
                         grid_inside=frozen(inside, bool))
