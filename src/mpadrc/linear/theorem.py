"""Theorem 1 of the paper, condition by condition, with the signs restored.

Theorem 1 (after Eq. 60) asks, with ``Lambda = p I`` and the ESO gain c0 of
Eq. (49):

1. every eigenvalue of ``-Lambda`` and of ``-c0 B beta0`` in the open LHP
   (printed: "all eigenvalues of Lambda and c0 B beta0 belong to the LHP";
   the factors meant are ``(sI + Lambda)`` and ``(sI + c0 B beta0)`` of
   Eq. (57), whose roots are minus those eigenvalues: read literally, the
   printed text would demand a negative p, contradicting Eq. (26));
2. ``sigma_m(c0 B beta0) >> M1`` (justifies dropping ``A1`` from Eq. 54);
3. ``sigma_m(Lambda1 c0 B beta0) >> M0`` (drops ``A0``);
4. ``sigma_m(c0 B beta0) >> sigma_M(Lambda)`` (Eq. 56 -> 57).

The printed Assumption 2 defines only ``M0 > sigma_M(A0)`` and
``Mb < sigma_m(B)``; M1 is never defined.  It is read here as the analogous
bound ``M1 > sigma_M(A1)``.  Unless the caller gives bounds, ``M0 =
sigma_M(A0)``, ``M1 = sigma_M(A1)``, ``Mb = sigma_m(B)`` (the tightest values
the assumption allows).  "``>>``" holds when ``lhs/rhs >= kappa``
(default 10); a zero right side makes the ratio infinite.

These conditions justify the *approximations* (54) -> (57); they are not a
proof that the exact loop is stable (see :mod:`mpadrc.linear.loop`
for that, and docs/theorem1.md for the Table 2 case where they disagree).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mpadrc.errors import InputError
from mpadrc.linear._checks import as_beta0, frozen, nonnegative, positive
from mpadrc.linear.discs import GershgorinResult, gershgorin
from mpadrc.linear.eso import DEFAULT_C0, c0_from_omega
from mpadrc.linear.plant import as_linearization

__all__ = [
    "DEFAULT_KAPPA", "Condition", "Theorem1Result", "theorem1", "resolve_c0",
    "CorrectedTheorem1Result", "corrected_theorem1", "hinf_norm", "nominal_disturbance_gain",
]

DEFAULT_KAPPA: float = 10.0


@dataclass(frozen=True)
class Condition:
    """One condition: ``lhs`` against ``rhs``.

    ``relation`` is ``">"`` (strict) or ``">>"`` (``ratio >= kappa``).
    ``ratio`` is ``lhs/rhs`` (``inf`` when ``rhs == 0 < lhs``; ``None`` for a
    strict condition against zero, where it carries no information).
    """

    id: str
    text: str
    lhs: float
    rhs: float
    ratio: float | None
    holds: bool
    relation: str = ">>"

    def as_dict(self) -> dict:
        """The condition as plain JSON values (a non-finite number as None)."""

        def num(x):
            return None if x is None or not math.isfinite(x) else float(x)

        return {
            "id": self.id, "text": self.text, "lhs": num(self.lhs), "rhs": num(self.rhs),
            "ratio": num(self.ratio), "holds": bool(self.holds), "relation": self.relation,
        }


def _much_greater(cid: str, text: str, lhs: float, rhs: float, kappa: float) -> Condition:
    if rhs == 0.0:
        ratio = math.inf if lhs > 0 else 0.0
    else:
        ratio = lhs / rhs
    return Condition(cid, text, float(lhs), float(rhs), float(ratio), bool(ratio >= kappa), ">>")


def _greater(cid: str, text: str, lhs: float, rhs: float) -> Condition:
    ratio = None if rhs == 0.0 else float(lhs / rhs)
    return Condition(cid, text, float(lhs), float(rhs), ratio, bool(lhs > rhs), ">")


@dataclass(frozen=True, eq=False)
class Theorem1Result:
    """Every condition of Theorem 1, the assumptions they rest on, and the Gershgorin picture.

    Attributes
    ----------
    conditions : tuple of Condition
        Theorem 1's conditions (ids ``lambda_lhp``, ``c0Bbeta0_lhp``,
        ``sigma_c0Bbeta0_M1``, ``sigma_Lambda1c0Bbeta0_M0``,
        ``sigma_c0Bbeta0_Lambda``).
    assumptions : tuple of Condition
        Assumptions 2-3 (reported; not part of :attr:`holds`).
    c0, c0_source : float, str
        The c0 used and where it came from (``"given"``, ``"omega=..."``,
        ``"default H(0)=1"``).
    gershgorin : GershgorinResult
        Discs of ``c0 B beta0``.
    """

    B: np.ndarray
    beta0: np.ndarray
    A1: np.ndarray
    A0: np.ndarray
    p: float
    omega0: float
    c0: float
    c0_source: str
    kappa: float
    M0: float
    M1: float
    Mb: float
    conditions: tuple[Condition, ...]
    assumptions: tuple[Condition, ...]
    gershgorin: GershgorinResult

    @property
    def holds(self) -> bool:
        """All of Theorem 1's conditions hold."""
        return all(c.holds for c in self.conditions)

    @property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``c0 B beta0``."""
        return self.gershgorin.eigenvalues

    def condition(self, cid: str) -> Condition:
        """The condition or assumption with id ``cid`` (InputError when there is none)."""
        for c in self.conditions + self.assumptions:
            if c.id == cid:
                return c
        raise InputError(f"unknown condition id {cid!r}")


def _validated(plant, p, omega0, beta0, q, A1, A0):
    """``(B, beta0, p, omega0, A1, A0)`` checked (the arguments shared by :func:`theorem1` and
    :func:`corrected_theorem1`); ``plant`` as in :func:`mpadrc.linear.as_linearization`."""
    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    return lin.B, as_beta0(beta0, lin.n), positive(p, "p"), positive(omega0, "omega0"), lin.A1, lin.A0


def resolve_c0(omega0: float, *, c0: float | None = None, omega: float | None = None) -> tuple[float, str]:
    """The c0 of Eq. (49) and where it came from: given, ``|H(j omega)|`` for the ESO of bandwidth ``omega0``
    (rad/s), or the default H(0) = 1."""
    if c0 is not None and omega is not None:
        raise InputError("give either c0 or omega, not both")
    if c0 is not None:
        c = positive(c0, "c0")
        if c > 1.0:
            raise InputError(f"c0 must be in (0, 1] (Eq. 49: c0 = |H(j omega)|), got {c0!r}")
        return c, "given"
    if omega is not None:
        return c0_from_omega(omega, omega0), f"omega={float(omega):g} rad/s"
    return DEFAULT_C0, "default H(0)=1"


def theorem1(
    plant,
    p: float,
    omega0: float,
    beta0,
    *,
    q=None,
    A1=None,
    A0=None,
    c0: float | None = None,
    omega: float | None = None,
    kappa: float = DEFAULT_KAPPA,
    M0: float | None = None,
    M1: float | None = None,
    Mb: float | None = None,
) -> Theorem1Result:
    """Evaluate every condition of Theorem 1 for a given plant and tuning.

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        The plant of Eq. (21) (:func:`mpadrc.linear.as_linearization`; ``q``,
        ``A1``, ``A0`` likewise); B square, finite, nonsingular.
    p, omega0 : float
        Filter pole (Eq. 26) and ESO bandwidth (Eq. 39), > 0.
    beta0 : scalar, list of n, or (n, n)
        Output gain of Eq. (27) (scalar means ``beta0 I``).
    c0, omega : float, optional
        c0 directly, or the frequency at which c0 = |H(j omega)|
        (Eq. 49); neither: c0 = H(0) = 1 (:data:`mpadrc.linear.eso.DEFAULT_C0`).
    kappa : float
        Factor that "much greater than" means (default 10).
    M0, M1, Mb : float, optional
        Bounds of Assumption 2 (M1: see module docstring); default computed.

    Examples
    --------
    >>> r = theorem1([[1000.0]], 80.0, 3e4, 5000.0)
    >>> r.holds
    True
    """
    Bm, b0, p, omega0, A1m, A0m = _validated(plant, p, omega0, beta0, q, A1, A0)
    kappa = positive(kappa, "kappa")
    c0v, c0_source = resolve_c0(omega0, c0=c0, omega=omega)
    sA1 = float(np.linalg.norm(A1m, 2))
    sA0 = float(np.linalg.norm(A0m, 2))
    smB = float(np.linalg.svd(Bm, compute_uv=False)[-1])
    M0v = sA0 if M0 is None else nonnegative(M0, "M0")
    M1v = sA1 if M1 is None else nonnegative(M1, "M1")
    Mbv = smB if Mb is None else nonnegative(Mb, "Mb")

    K = c0v * Bm @ b0
    g = gershgorin(K)
    sK = float(np.linalg.svd(K, compute_uv=False)[-1])
    Lam1 = 2.0 * p
    conditions = (
        _greater("lambda_lhp", "eigenvalues of -Lambda (Lambda = pI) in the open LHP: min Re eig(Lambda) > 0",
                 p, 0.0),
        _greater("c0Bbeta0_lhp",
                 "eigenvalues of -c0 B beta0 in the open LHP: min Re eig(c0 B beta0) > 0",
                 float(np.min(g.eigenvalues.real)), 0.0),
        _much_greater("sigma_c0Bbeta0_M1", "sigma_m(c0 B beta0) >> M1 (M1 bounds sigma_M(A1))",
                      sK, M1v, kappa),
        _much_greater("sigma_Lambda1c0Bbeta0_M0", "sigma_m(Lambda1 c0 B beta0) >> M0 (M0 bounds sigma_M(A0))",
                      Lam1 * sK, M0v, kappa),
        _much_greater("sigma_c0Bbeta0_Lambda", "sigma_m(c0 B beta0) >> sigma_M(Lambda) = p", sK, p, kappa),
    )
    absB = np.abs(Bm)
    dg = np.abs(np.diag(Bm))
    off = absB - np.diag(dg)
    assumptions = (
        Condition("A2_M0", "Assumption 2: M0 >= sigma_M(A0)" + (" (M0 = sigma_M(A0))" if M0 is None else ""),
                  M0v, sA0, None if sA0 == 0 else M0v / sA0, bool(M0v >= sA0), ">="),
        Condition("A2_M1", "M1 >= sigma_M(A1) (M1 is not defined in the printed Assumption 2)"
                  + (" (M1 = sigma_M(A1))" if M1 is None else ""),
                  M1v, sA1, None if sA1 == 0 else M1v / sA1, bool(M1v >= sA1), ">="),
        Condition("A2_Mb", "Assumption 2: sigma_m(B) >= Mb" + (" (Mb = sigma_m(B))" if Mb is None else ""),
                  smB, Mbv, None if Mbv == 0 else smB / Mbv, bool(smB >= Mbv), ">="),
        _greater("A3_rows", "Assumption 3: B diagonally dominant by rows, min_i (|B_ii| - sum_j |B_ij|) > 0",
                 float(np.min(dg - off.sum(axis=1))), 0.0),
        _greater("A3_cols",
                 "Assumption 3: B diagonally dominant by columns, min_j (|B_jj| - sum_i |B_ij|) > 0",
                 float(np.min(dg - off.sum(axis=0))), 0.0),
    )
    return Theorem1Result(
        B=Bm, beta0=b0, A1=A1m, A0=A0m, p=p, omega0=omega0, c0=c0v, c0_source=c0_source, kappa=kappa,
        M0=M0v, M1=M1v, Mb=Mbv, conditions=conditions, assumptions=assumptions, gershgorin=g,
    )


# ---------------------------------------------------------------------------------------------------------
# Theorem 1, corrected
# ---------------------------------------------------------------------------------------------------------


def hinf_norm(A, B, C, *, rtol: float = 1e-4) -> tuple[float, float]:
    """``(lower, upper)`` bounds of ``||C (sI - A)^-1 B||_inf`` for a Hurwitz ``A`` (D = 0).

    Boyd-Balakrishnan / Bruinsma-Steinbuch: the lower bound is the largest singular value over a
    frequency grid and the imaginary-axis eigenvalues of the Hamiltonian
    ``H(g) = [[A, B B^T / g], [-C^T C / g, -A^T]]``; the upper bound ``g = lower (1 + rtol)`` is accepted
    only when ``H(g)`` has no eigenvalue on the imaginary axis (tolerance 1e-7 |eig|: a near-axis eigenvalue
    counts as on it, which can only raise the bound).  ``A`` is balanced first (a similarity).
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    C = np.asarray(C, dtype=float)
    import scipy.linalg

    ev = np.linalg.eigvals(A)
    if np.max(ev.real) >= 0:
        raise InputError("hinf_norm needs a Hurwitz A")
    Ab, (sc, _perm) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    Bb, Cb = B / sc[:, None], C * sc[None, :]
    I = np.eye(A.shape[0])

    def sigma(w: np.ndarray) -> np.ndarray:
        out = np.empty(w.size)
        for k, wk in enumerate(w):
            out[k] = np.linalg.svd(Cb @ np.linalg.solve(1j * wk * I - Ab, Bb), compute_uv=False)[0]
        return out

    wmax = float(np.max(np.abs(ev)))
    wmin = max(float(np.min(np.abs(ev))), 1e-12)
    grid = np.concatenate([[0.0], np.geomspace(wmin / 100, wmax * 100, 400), np.abs(ev.imag)])
    s = sigma(grid)
    lower = float(np.max(s))
    if lower == 0.0:
        return 0.0, 0.0
    for _ in range(60):
        g = lower * (1.0 + rtol)
        H = np.block([[Ab, Bb @ Bb.T / g], [-Cb.T @ Cb / g, -Ab.T]])
        hv = np.linalg.eigvals(H)
        on_axis = hv[np.abs(hv.real) <= 1e-7 * np.maximum(np.abs(hv), 1.0)]
        if on_axis.size == 0:
            return lower, g
        w = np.unique(np.abs(on_axis.imag))
        # BBBS: the midpoints of the imaginary-eigenvalue frequencies raise the lower bound
        mids = np.concatenate([w, 0.5 * (w[:-1] + w[1:])]) if w.size > 1 else w
        new = float(np.max(sigma(mids)))
        if new <= lower * (1.0 + 1e-12):
            lower = lower * (1.0 + rtol)  # the eigenvalues sit at the peak: step up and re-check
        else:
            lower = new
    raise AssertionError("hinf_norm: the Hamiltonian iteration did not converge")


@dataclass(frozen=True, eq=False)
class CorrectedTheorem1Result:
    """The corrected Theorem 1 for one plant and one tuning (docs/theorem1.md, "Theorem 1, corrected").

    The loop matrix is ``K = B beta0`` (``c0 B beta0`` at c0 = H(0) = 1, the only c0 for which it is the
    exact loop's matrix).  Conditions:

    (i)  every Gershgorin disc of ``K``, rows or columns, lies in the stability region
         ``K(p, omega0)`` (:mod:`mpadrc.linear.region`)  [``discs_in_region``];
    (ii) ``||[A0 A1] T||_inf < 1``, T the nominal loop's (A1 = A0 = 0) transfer from a disturbance
         acceleration to the plant states ``[x, x']``  [``small_gain_holds``, void when A1 = A0 = 0].

    (i) and (ii) imply the exact loop is stable (:attr:`holds`).  ``eigenvalues_in_region`` is the exact
    test for A1 = A0 = 0 (necessary and sufficient).

    Attributes
    ----------
    K : ndarray
        ``B beta0``.
    region : StabilityRegion
        Continuous ``K(p, omega0)``.
    eigenvalues, eigenvalues_in_region, eigenvalue_margins
        Eigenvalues of K, whether all lie in the region, and each one's margin (max Re of its
        polynomial's roots, rad/s).
    rows_in_region, cols_in_region, discs_in_region : bool
    real_window : tuple of (float, float)
        The positive real section of the region.
    eigenvalue_scale : (float, float) or None
        Scales t with ``t K``'s eigenvalues all in the region (the interval containing 1); None if some
        eigenvalue is outside.
    disc_scale : (float, float) or None
        The same for the discs of the better family.
    admissible_eigenvalue_scales : tuple of (float, float)
        Every scale interval that puts all eigenvalues in the region (where to move an outside K).
    gain_T, gain_T_upper : float
        ``||T||_inf`` (lower/upper bounds); ``perturbation_norm = ||[A0 A1]||_2``;
        ``gain_ET_upper`` bounds ``||[A0 A1] T||_inf`` (the condition used).
    sampled : dict or None
        With ``Ts``: the same eigenvalue/disc tests in the sampled region (A1 = A0 = 0 only).
    """

    K: np.ndarray
    p: float
    omega0: float
    region: object
    eigenvalues: np.ndarray
    eigenvalue_margins: np.ndarray
    eigenvalues_in_region: bool
    rows_in_region: bool
    cols_in_region: bool
    real_window: tuple[tuple[float, float], ...]
    eigenvalue_scale: tuple[float, float] | None
    disc_scale: tuple[float, float] | None
    admissible_eigenvalue_scales: tuple[tuple[float, float], ...]
    perturbation_norm: float
    gain_T: float | None
    gain_T_upper: float | None
    gain_ET_upper: float | None
    c0_note: str
    sampled: dict | None = None

    @property
    def discs_in_region(self) -> bool:
        return self.rows_in_region or self.cols_in_region

    @property
    def small_gain_holds(self) -> bool:
        if self.perturbation_norm == 0.0:
            return True
        return self.gain_ET_upper is not None and self.gain_ET_upper < 1.0

    @property
    def holds(self) -> bool:
        """The corrected sufficient condition: (i) and (ii)."""
        return self.discs_in_region and self.small_gain_holds

    def as_dict(self) -> dict:
        """The corrected theorem's result as plain JSON values (an unbounded interval end as None)."""

        def iv(x):
            return None if x is None else [float(x[0]), float(x[1]) if math.isfinite(x[1]) else None]

        out = {
            "matrix": "B beta0 (= c0 B beta0 at c0 = H(0) = 1)",
            "c0_note": self.c0_note,
            "eigenvalues_in_region": self.eigenvalues_in_region,
            "rows_in_region": self.rows_in_region,
            "cols_in_region": self.cols_in_region,
            "discs_in_region": self.discs_in_region,
            "small_gain": {
                "perturbation_norm": self.perturbation_norm,
                "gain_T": self.gain_T,
                "gain_T_upper": self.gain_T_upper,
                "gain_ET_upper": self.gain_ET_upper,
                "holds": self.small_gain_holds,
            },
            "holds": self.holds,
            "real_window": [iv(w) for w in self.real_window],
            "eigenvalue_margins": [float(m) for m in self.eigenvalue_margins],
            "scale_margin": {
                "eigenvalues": iv(self.eigenvalue_scale),
                "discs": iv(self.disc_scale),
                "eigenvalue_scale_up": None if self.eigenvalue_scale is None else _num(self.eigenvalue_scale[1]),
                "disc_scale_up": None if self.disc_scale is None else _num(self.disc_scale[1]),
                "admissible_eigenvalue_scales": [iv(w) for w in self.admissible_eigenvalue_scales],
            },
        }
        if self.sampled is not None:
            out["sampled"] = dict(self.sampled)
        return out


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _disc_tests(region, g) -> tuple[bool, bool, tuple[float, float] | None]:
    rows = all(region.disc_inside(c, r) for c, r in zip(g.row_centers, g.row_radii, strict=True))
    cols = all(region.disc_inside(c, r) for c, r in zip(g.col_centers, g.col_radii, strict=True))
    scale = None
    for ok, cs, rs in ((rows, g.row_centers, g.row_radii), (cols, g.col_centers, g.col_radii)):
        if ok:
            s = region.disc_scale_interval(cs, rs)
            if s is not None and (scale is None or s[1] > scale[1]):
                scale = s
    return rows, cols, scale


def nominal_disturbance_gain(plant, p: float, omega0: float, beta0, *, q=None, A1=None, A0=None
                             ) -> tuple[float, float, float]:
    """``(||T||_inf lower, upper, ||[A0 A1] T||_inf upper)`` for the nominal loop (A1 = A0 = 0) of MP-ADRC.

    T: from the disturbance acceleration ``g`` (Eq. 21's G input) to the plant states ``[x, x']``, computed
    in state space from :func:`mpadrc.linear.closed_loop` (no transfer functions).  ``plant`` as in
    :func:`mpadrc.linear.as_linearization` (``q``, ``A1``, ``A0`` likewise); its ``A1``, ``A0`` enter only
    ``[A0 A1]``.  ``p``, ``omega0`` (rad/s) and ``beta0``: the MP-ADRC tuning (Eq. 26, 39, 27).
    """
    from mpadrc.controllers import mp_adrc
    from mpadrc.linear.loop import closed_loop

    lin = as_linearization(plant, q=q, A1=A1, A0=A0)
    Bm, A1m, A0m = lin.B, lin.A1, lin.A0
    n = lin.n
    b0 = as_beta0(beta0, n)
    loop = closed_loop(Bm, mp_adrc(p, omega0, b0, n=n))
    if not loop.stable:
        raise InputError("the nominal loop (A1 = A0 = 0) is unstable: the small-gain bound does not apply")
    ns = loop.A.shape[0]
    Bg = loop.B[:, 3 * n:4 * n]
    Cx = np.zeros((2 * n, ns))
    Cx[:, :2 * n] = np.eye(2 * n)
    lo, up = hinf_norm(loop.A, Bg, Cx)
    E = np.hstack([A0m, A1m])
    if not np.any(E):
        return lo, up, 0.0
    _, upE = hinf_norm(loop.A, Bg, E @ Cx)
    return lo, up, upE


def corrected_theorem1(plant, p: float, omega0: float, beta0, *, q=None, A1=None, A0=None,
                       c0: float | None = None, Ts: float | None = None) -> CorrectedTheorem1Result:
    """The corrected Theorem 1 (see :class:`CorrectedTheorem1Result`).

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        The plant of Eq. (21) (:func:`mpadrc.linear.as_linearization`; ``q``,
        ``A1``, ``A0`` likewise).
    p, omega0 : float
        Filter pole (Eq. 26) and ESO bandwidth (Eq. 39), rad/s.
    beta0 : scalar, list of n, or (n, n)
        Output gain of Eq. (27).
    c0 : float, optional
        Accepted for symmetry with :func:`theorem1`; it does not enter the exact loop (a c0 other than 1 is
        noted in ``c0_note``).
    Ts : float, optional
        Also test the eigenvalues and discs against the sampled region K(p, omega0, Ts).

    Examples
    --------
    >>> corrected_theorem1([[1000.0]], 80.0, 3e4, 5000.0).holds
    False
    >>> corrected_theorem1([[1000.0]], 80.0, 3e4, 5.0).holds
    True
    """
    from mpadrc.linear.region import stability_region

    Bm, b0, p, omega0, A1m, A0m = _validated(plant, p, omega0, beta0, q, A1, A0)
    note = "c0 does not enter the exact loop (its ESO gain is H(s), H(0) = 1)"
    if c0 is not None and float(c0) != 1.0:
        note += f"; the given c0 = {float(c0):g} is not used by the corrected test"
    K = Bm @ b0
    region = stability_region(p, omega0)
    g = gershgorin(K)
    mem = region.membership(g.eigenvalues)
    ev_in = bool(np.all(mem.inside))
    rows, cols, dscale = _disc_tests(region, g)
    escale = region.scale_interval(g.eigenvalues) if ev_in else None
    adm = region.admissible_scales(g.eigenvalues)
    pn = float(np.linalg.norm(np.hstack([A0m, A1m]), 2))
    gT = gTu = gETu = None
    if ev_in:
        try:
            gT, gTu, gETu = nominal_disturbance_gain(Bm, p, omega0, b0, A1=A1m, A0=A0m)
        except InputError:
            # the region says stable but the 8n-state loop's poles are not resolved as stable: a
            # conditioning-limited case (a pole within rounding of the axis); the small gain is not established
            note += "; the nominal loop's poles are not resolved as stable (conditioning): small gain not established"
            gETu = math.inf if pn > 0 else None
    sampled = None
    if Ts is not None:
        rs = stability_region(p, omega0, Ts)
        ms = rs.membership(g.eigenvalues)
        srows, scols, sdscale = _disc_tests(rs, g)
        sev = bool(np.all(ms.inside))
        sampled = {
            "Ts": float(Ts),
            "eigenvalues_in_region": sev,
            "discs_in_region": bool(srows or scols),
            "holds": bool((srows or scols) and pn == 0.0) if pn == 0.0 else None,
            "holds_note": "" if pn == 0.0 else
            "A1, A0 != 0: the small-gain part is proved for the continuous loop only",
            "real_window": [[float(a), _num(b)] for a, b in rs.real_window()],
            "spectral_radius_margins": [float(m) for m in ms.margin],
            "scale_margin": {"eigenvalues": None if not sev else list(rs.scale_interval(g.eigenvalues) or []),
                             "discs": None if sdscale is None else [float(sdscale[0]), float(sdscale[1])]},
        }
    return CorrectedTheorem1Result(
        K=frozen(K), p=p, omega0=omega0, region=region, eigenvalues=g.eigenvalues,
        eigenvalue_margins=mem.margin, eigenvalues_in_region=ev_in, rows_in_region=rows, cols_in_region=cols,
        real_window=region.real_window(), eigenvalue_scale=escale, disc_scale=dscale,
        admissible_eigenvalue_scales=adm, perturbation_norm=pn, gain_T=gT, gain_T_upper=gTu, gain_ET_upper=gETu,
        c0_note=note, sampled=sampled,
    )
