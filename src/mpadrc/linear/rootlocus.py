"""Root loci of the exact MIMO MP-ADRC loop against beta0, omega0 or p, with branch tracking.

python-control's ``root_locus_map`` handles a SISO loop gain only; here the
swept parameter enters the 8n-state loop matrix of
:func:`mpadrc.linear.closed_loop` in any way (beta0 along a direction, the
ESO bandwidth omega0, the filter pole p).  At each value the poles are the
eigenvalues of the balanced loop matrix; successive eigenvalue sets are
matched into continuous branches by the Hungarian algorithm
(``scipy.optimize.linear_sum_assignment``) on the distance to a linear
prediction from the two previous points, relative to the pole's size
(``|lambda - pred| / (|lambda| + |pred| + 1)``), so slow and fast poles are
matched on the same footing.  Where a step moves a branch by more than
``max_step`` (relative), the interval is subdivided (up to ``max_refine``
times).

Imaginary-axis crossings: wherever the number of poles in the open right
half-plane changes between two values, the change is bisected (on a log
scale) to relative width ``rtol``; the crossing reports the parameter
value, the crossing frequency ``|Im lambda|`` of the pole(s) nearest the axis
there, and the direction (+1: into the RHP as the parameter grows).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from mpadrc.controllers import mp_adrc
from mpadrc.errors import InputError
from mpadrc.linear._checks import frozen, positive
from mpadrc.linear.loop import closed_loop
from mpadrc.linear.plant import as_linearization
from mpadrc.linear.tuning import beta0_direction

__all__ = ["PARAMETERS", "Crossing", "RootLocus", "gain_locus", "track_branches"]

#: Parameters a root locus can sweep.
PARAMETERS: tuple[str, ...] = ("beta0", "omega0", "p")


@dataclass(frozen=True)
class Crossing:
    """A crossing of the imaginary axis: at ``value`` a pole (pair) crosses at ``+/- j omega``."""

    value: float
    omega: float
    direction: int


@dataclass(frozen=True, eq=False)
class RootLocus:
    """Tracked pole branches of the exact loop over a swept parameter.

    Attributes
    ----------
    parameter : str
        ``"beta0"`` (the scale b of ``beta0 = b diag(direction)``),
        ``"omega0"`` or ``"p"``.
    values : ndarray (N,)
        Parameter values, increasing (including refinement points).
    branches : ndarray (N, ns) complex
        ``branches[k, j]``: branch j at ``values[k]``.
    crossings : tuple of Crossing
    max_real_part : ndarray (N,)
    fixed : dict
        The parameters held fixed (``p``, ``omega0``, ``beta0`` diagonal).
    """

    parameter: str
    values: np.ndarray
    branches: np.ndarray
    crossings: tuple[Crossing, ...]
    max_real_part: np.ndarray
    fixed: dict

    @property
    def stable(self) -> np.ndarray:
        return self.max_real_part < 0.0


def _eig(A: np.ndarray) -> np.ndarray:
    Ab, _ = scipy.linalg.matrix_balance(A, permute=False)
    return np.linalg.eigvals(Ab)


def track_branches(eigs: list[np.ndarray]) -> np.ndarray:
    """Order each eigenvalue set of ``eigs`` to continue the branches of the previous ones (Hungarian matching)."""
    out = [np.asarray(eigs[0], dtype=complex)]
    for k in range(1, len(eigs)):
        prev = out[-1]
        pred = 2.0 * prev - out[-2] if k >= 2 else prev
        cur = np.asarray(eigs[k], dtype=complex)
        cost = np.abs(pred[:, None] - cur[None, :]) / (np.abs(pred)[:, None] + np.abs(cur)[None, :] + 1.0)
        _, col = scipy.optimize.linear_sum_assignment(cost)
        out.append(cur[col])
    return np.array(out)


def gain_locus(
    plant,
    p: float | None = None,
    omega0: float | None = None,
    beta0=None,
    *,
    parameter: str,
    values,
    direction=None,
    q=None,
    A1=None,
    A0=None,
    max_step: float = 0.2,
    max_refine: int = 3,
    rtol: float = 1e-9,
) -> RootLocus:
    """Sweep the MP-ADRC gain ``parameter`` over ``values`` and track the exact closed loop's poles.

    Not python-control's ``root_locus`` (the closed-loop poles of a SISO open loop against a scalar loop gain
    k): here the swept gain is one of the controller's, entering the 8n-state loop of
    :func:`mpadrc.linear.closed_loop` (module docstring).

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        Plant of Eq. (21) (:func:`mpadrc.linear.as_linearization`; ``q``,
        ``A1``, ``A0`` likewise).
    parameter : {"beta0", "omega0", "p"}
        ``"beta0"``: ``values`` are scales b of ``beta0 = b diag(direction)``.
    values : array of float > 0
        Sorted internally.
    p, omega0 : float
        Held fixed when not swept: each one not swept is required (there is no default: the paper's p = 80,
        omega0 = 3e4 are one plant's tuning), the swept one must be left out.
    beta0 : scalar, (n,) diagonal, optional
        Held fixed when omega0 or p is swept (required then; refused in a beta0 sweep, which scales ``direction``).
    direction
        See :func:`mpadrc.linear.tuning.beta0_direction` (beta0 sweeps only; refused otherwise).
    max_step : float
        Largest relative move of a branch between two points before the step is subdivided.
    max_refine : int
        How many times a step may be subdivided.
    rtol : float
        Relative width (log scale) to which an imaginary-axis crossing is bisected.

    Raises
    ------
    InputError
        A held parameter missing, or an argument that the sweep would ignore (named in the message).
    """
    P = as_linearization(plant, q=q, A1=A1, A0=A0)
    Bm, n = P.B, P.n
    if parameter not in PARAMETERS:
        raise InputError(f"parameter must be one of {PARAMETERS}, got {parameter!r}")
    vals = np.sort(np.asarray(values, dtype=float).ravel())
    if vals.size < 2 or not np.all(np.isfinite(vals)) or np.any(vals <= 0):
        raise InputError("values must hold at least 2 finite numbers > 0")
    given = {"p": p, "omega0": omega0, "beta0": beta0}
    held = [k for k in given if k != parameter]
    missing = [k for k in held if given[k] is None]
    if missing:
        raise InputError(
            f"gain_locus: {' and '.join(missing)} required when sweeping {parameter} (held fixed; no default)"
        )
    if given[parameter] is not None:
        raise InputError(
            f"gain_locus: {parameter}= given while sweeping {parameter}: it would be ignored; "
            "leave it out (the swept values are 'values')"
        )
    if direction is not None and parameter != "beta0":
        raise InputError(
            f"gain_locus: direction= applies to beta0 sweeps only, not to a {parameter} sweep (give the fixed beta0)"
        )
    p = positive(p, "p") if p is not None else None
    omega0 = positive(omega0, "omega0") if omega0 is not None else None
    if parameter == "beta0":
        d = beta0_direction(Bm, direction)
        fixed = {"p": p, "omega0": omega0, "direction": d.tolist()}
    else:
        b0 = np.asarray(beta0, dtype=float)
        if b0.ndim == 0:
            b0 = np.full(n, float(b0))
        if b0.shape != (n,) or not np.all(np.isfinite(b0)):
            raise InputError(f"beta0 must be a number or {n} numbers (the diagonal)")
        fixed = {"p": p, "omega0": omega0, "beta0": b0.tolist()}
        fixed.pop(parameter)

    def poles(v: float) -> np.ndarray:
        # the held parameters are given (checked above): p unless sweeping p, omega0 unless sweeping omega0
        if parameter == "beta0":
            assert p is not None and omega0 is not None
            c = mp_adrc(p, omega0, v * d, n=n)
        elif parameter == "omega0":
            assert p is not None
            c = mp_adrc(p, v, b0, n=n)
        else:
            assert omega0 is not None
            c = mp_adrc(v, omega0, b0, n=n)
        return _eig(closed_loop(P, c).A)

    def n_rhp(v: float) -> int:
        return int(np.sum(poles(v).real > 0.0))

    vs = list(vals)
    eigs = [poles(v) for v in vs]
    for _ in range(int(max_refine)):
        tracked = track_branches(eigs)
        step = np.max(np.abs(np.diff(tracked, axis=0)) / (np.abs(tracked[1:]) + np.abs(tracked[:-1]) + 1.0), axis=1)
        bad = np.where(step > max_step)[0]
        if bad.size == 0:
            break
        new_v, new_e = [], []
        for k in range(len(vs)):
            new_v.append(vs[k])
            new_e.append(eigs[k])
            if k in set(bad.tolist()):
                m = math.sqrt(vs[k] * vs[k + 1])
                new_v.append(m)
                new_e.append(poles(m))
        vs, eigs = new_v, new_e
    br = track_branches(eigs)
    mr = br.real.max(axis=1)
    counts = (br.real > 0.0).sum(axis=1)
    crossings = []
    for k in range(len(vs) - 1):
        lo_v, hi_v = vs[k], vs[k + 1]
        ca, cb = int(counts[k]), int(counts[k + 1])
        # several pairs may cross within one step: locate every change of the count in turn
        for _ in range(4 * n):
            if ca == cb or hi_v / lo_v - 1.0 <= rtol:
                break
            a, b = lo_v, hi_v
            while b / a - 1.0 > rtol:
                m = math.sqrt(a * b)
                if n_rhp(m) == ca:
                    a = m
                else:
                    b = m
            x = math.sqrt(a * b)
            ev = poles(x)
            j = int(np.argmin(np.abs(ev.real)))
            cnew = n_rhp(b)
            crossings.append(Crossing(value=float(x), omega=float(abs(ev[j].imag)), direction=1 if cnew > ca else -1))
            lo_v, ca = b, cnew
    return RootLocus(
        parameter=parameter,
        values=frozen(np.array(vs)),
        branches=frozen(br, complex),
        crossings=tuple(crossings),
        max_real_part=frozen(mr),
        fixed=fixed,
    )
