"""The one linear realization every controller is defined by.

Each controller of the paper is linear time-invariant once its reference
feed-forward and the actuator limit are set aside (docs/architecture.md).  It
is therefore defined once, as continuous matrices ``(A, B, C, D)`` with named
signals, and both the linear analysis (:mod:`mpadrc.linear`) and the
simulation engine (:mod:`mpadrc.sim`) read that same object.

Input layout (blocks of ``n``, identical for every controller)::

    y, r, r_dot, r_ddot, u_applied

Outputs: the first ``n`` rows are the commanded torque ``u``; further rows are
recorded signals (observer estimates...), named in ``output_names``.  ``D``
has zero columns for ``u_applied``, so closing ``u_applied = sat(u)`` never
creates an algebraic loop.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np
import scipy.linalg

from mpadrc import _validate as _v
from mpadrc.errors import InputError

__all__ = [
    "INPUT_BLOCKS",
    "LinearController",
    "DiscreteController",
    "SampledESOWarning",
    "as_gain_matrix",
]

INPUT_BLOCKS: tuple[str, ...] = ("y", "r", "r_dot", "r_ddot", "u_applied")


class SampledESOWarning(UserWarning):
    """The sample period is too long for the controller's fastest mode (``|lambda| Ts > LAMBDA_TS_MAX``)."""


#: The one rule on the sample period, for the warning and for ``tune --propose``
#: (:func:`mpadrc.linear.proposal.propose_at_rate`): the controller's fastest mode satisfies
#: ``|lambda| Ts <= LAMBDA_TS_MAX`` under ZOH.  Up to it the ZOH controller is exact for its held inputs and the
#: loop's stability and margins are those of its *exact* sampled analysis (``mpadrc theorem --Ts``), which a
#: rate-aware design is checked on; above it the discretized modes ``e^(lambda Ts)`` come within a few float32
#: bits of 0 on a microcontroller and the continuous-time analysis (Theorem 1, H(s), margins) no longer
#: describes the loop.  Forward Euler's limit is 1 (its triple observer pole leaves the unit disc at
#: ``omega0 Ts = 2``).
LAMBDA_TS_MAX = 0.5


def as_gain_matrix(value: Any, n: int, name: str) -> np.ndarray:
    """Interpret a gain ``value`` given as a scalar (times I), a length-n list (diagonal) or an n x n matrix;
    ``name`` names it in an error.

    Every entry is 0 or of magnitude in ``[MAGNITUDE_MIN, MAGNITUDE_MAX]`` = [1e-19, 1e19]
    (:func:`mpadrc._validate.magnitudes`: the realizations multiply a gain by up to four further rates, e.g.
    ``beta0 omega0^3``, and those products must stay finite, normal floats); a bool is not a gain.

    Raises
    ------
    InputError
        If the value is not a finite real array of that shape, or an entry is outside the window.
    """
    arr = _v._float_array(value)
    if arr is None:
        raise InputError(f"{name} must be a number, a list of {n} numbers or an {n}x{n} matrix, got {_v.shown(value)}")
    if arr.ndim == 0:
        mat = float(arr) * np.eye(n)
    elif arr.ndim == 1:
        if arr.shape[0] != n:
            raise InputError(f"{name} as a list must have {n} entries (diagonal), got {arr.shape[0]}")
        mat = np.diag(arr)
    elif arr.ndim == 2:
        if arr.shape != (n, n):
            raise InputError(f"{name} as a matrix must be {n}x{n}, got {arr.shape[0]}x{arr.shape[1]}")
        mat = arr.copy()
    else:
        raise InputError(f"{name} must be a number, a list or a matrix, got a {arr.ndim}-d array")
    if not np.all(np.isfinite(mat)):
        raise InputError(f"{name} must be finite")
    return _v.frozen(_v.magnitudes(mat, name))


def gain_axes(n: int | None, **gains: Any) -> int:
    """The number of axes ``n`` implied by gains given as scalars, n-vectors or n x n matrices.

    A vector or matrix fixes ``n`` (all of them must agree, and agree with
    an explicit ``n``); gains that are all scalars need ``n`` given.

    Parameters
    ----------
    n : int or None
        The number of axes if the caller gave it.
    **gains
        The gains by name (for messages).
    """
    if n is not None:
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise InputError(f"n must be an int >= 1, got {n!r}")
        n = int(n)
    found: dict[str, int] = {}
    for name, value in gains.items():
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"{name} must be a number, a list or a matrix, got {value!r}") from None
        if arr.ndim >= 1:
            if arr.size == 0:
                raise InputError(f"{name} must not be empty (a number, a list of n numbers or an n x n matrix)")
            found[name] = int(arr.shape[0])
    sizes = set(found.values())
    if len(sizes) > 1:
        raise InputError("gains disagree on the number of axes: " + ", ".join(f"{k} has {v}" for k, v in found.items()))
    if sizes:
        size = sizes.pop()
        if n is not None and n != size:
            name = next(iter(found))
            raise InputError(f"{name} has {size} axes but n={n}")
        return size
    if n is None:
        names = " and ".join(gains)
        raise InputError(
            f"{names} {'is a scalar' if len(gains) == 1 else 'are scalars'}: give n= (the number "
            "of axes), or give a vector (diagonal) or an n x n matrix"
        )
    return n


@dataclass(frozen=True, eq=False)
class LinearController:
    """A controller as one continuous LTI realization with named signals.

    Attributes
    ----------
    name : str
        ``"mp-adrc"``, ``"ladrc"`` or ``"pd"``.
    n : int
        Number of axes (plant inputs = outputs).
    A, B, C, D : ndarray
        Continuous realization; ``B`` and ``D`` have ``5 n`` columns in the
        order of :data:`INPUT_BLOCKS`.
    state_names, output_names : tuple of str
    state_scale : ndarray
        ``x_physical = state_scale * x`` elementwise: the realization's
        states are scaled (ESO state k by omega0^(k-1)) for conditioning.
    feedforward : str or None
        ``"computed-torque"`` when the controller adds the model-based
        feed-forward of Eq. (76) (evaluated by whoever closes the loop).
    clamp_states : tuple of int
        States clamped to +/- tau_max by the anti-windup rule (empty for
        none).
    windup_tracking : tuple of (int, int)
        ``(state, axis)`` pairs of the back-calculation anti-windup rule:
        after each sampled update the state moves toward the applied torque
        of its axis, ``x_j += (1 - e^(-windup_rate Ts)) (u_applied_a - u_a)``
        (:meth:`windup_gain`); zero whenever the actuator does not saturate.
    windup_rate : float
        Tracking rate of ``windup_tracking``, 1/s.
    design : object
        The frozen gains the realization was built from.
    """

    name: str
    n: int
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    output_names: tuple[str, ...]
    state_scale: np.ndarray
    feedforward: str | None = None
    clamp_states: tuple[int, ...] = ()
    windup_tracking: tuple[tuple[int, int], ...] = ()
    windup_rate: float = 0.0
    design: Any = None
    notes: str = field(default="")

    def __post_init__(self) -> None:
        ns, n = self.A.shape[0], self.n
        if self.A.shape != (ns, ns):
            raise InputError("A must be square")
        if self.B.shape != (ns, 5 * n):
            raise InputError(f"B must be {ns}x{5 * n}, got {self.B.shape}")
        no = self.C.shape[0]
        if self.C.shape != (no, ns) or self.D.shape != (no, 5 * n):
            raise InputError("C/D shapes do not match A/B")
        if len(self.state_names) != ns or len(self.output_names) != no:
            raise InputError("signal names do not match the realization")
        if np.any(self.D[:n, 4 * n :] != 0.0):
            raise InputError("D must not feed u_applied through to u (algebraic loop)")
        for j, a in self.windup_tracking:
            if not (0 <= j < ns and 0 <= a < n):
                raise InputError(f"windup_tracking pair ({j}, {a}) is out of range")
        if self.windup_tracking:
            _v.positive(self.windup_rate, "windup_rate")
        for name in ("A", "B", "C", "D", "state_scale"):
            getattr(self, name).setflags(write=False)

    # ----------------------------------------------------------------- names
    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(f"{blk}[{i}]" for blk in INPUT_BLOCKS for i in range(self.n))

    def input_slice(self, block: str) -> slice:
        """Columns of ``B``/``D`` belonging to one input block (``"y"``, ``"r"``...)."""
        if block not in INPUT_BLOCKS:
            raise InputError(f"unknown input block {block!r}; valid: {INPUT_BLOCKS}")
        k = INPUT_BLOCKS.index(block)
        return slice(k * self.n, (k + 1) * self.n)

    def output_index(self, name: str) -> int:
        """The row of output ``name`` (one of ``output_names``); InputError for an unknown name."""
        try:
            return self.output_names.index(name)
        except ValueError:
            raise InputError(f"unknown output {name!r}; valid: {self.output_names}") from None

    # ------------------------------------------------------------ conversions
    def ss(self, *, physical: bool = False) -> control.StateSpace:
        """The realization as a named python-control ``StateSpace``.

        ``physical=True`` undoes the state scaling (same transfer, worse
        conditioning); use it only to compare against unscaled forms.
        """
        A, B, C = self.A, self.B, self.C
        if physical:
            s = self.state_scale
            A = (s[:, None] * A) / s[None, :]
            B = s[:, None] * B
            C = C / s[None, :]
        return control.ss(
            A,
            B,
            C,
            self.D,
            inputs=list(self.input_names),
            outputs=list(self.output_names),
            states=list(self.state_names),
            name=self.name,
        )

    def coarse_sampling(self, Ts: float, method: str = "zoh") -> str:
        """Why sampling at ``Ts`` (s) with ``method`` (``"zoh"`` or ``"euler"``) makes the sampled observer
        inaccurate, or ``""`` when it does not.

        The rule of :class:`SampledESOWarning`: the fastest controller mode ``|lambda|`` with
        ``|lambda| Ts > LAMBDA_TS_MAX`` (0.5) for ZOH (the rule ``tune --propose`` designs to), ``> 1``
        for forward Euler (whose triple observer pole leaves the unit disc at ``omega0 Ts = 2``).
        """
        if self.n_states == 0:
            return ""
        fastest = float(np.max(np.abs(np.linalg.eigvals(self.A))))
        limit = LAMBDA_TS_MAX if method == "zoh" else 1.0
        # The ESO's triple pole at -omega0 comes out of eigvals with a relative error ~ eps^(1/3) ~ 6e-6
        # (a defective eigenvalue), so the rule allows 1e-4 of slack: omega0 Ts = 0.5 exactly does not warn.
        if fastest * Ts <= limit * (1.0 + 1e-4):
            return ""
        return (
            f"{self.name}: fastest controller mode |lambda| = {fastest:.4g} rad/s with "
            f"Ts = {Ts:.4g} s gives |lambda| Ts = {fastest * Ts:.3g} > {limit} "
            f"({method}): the continuous-time analysis does not describe this loop; check its exact sampled loop "
            f"(mpadrc.linear.sampled_loop; for MP-ADRC mpadrc theorem --Ts {Ts:.4g}) or sample faster "
            f"(|lambda| Ts <= {limit})"
        )

    def check_period(self, Ts: float) -> None:
        """InputError if ``Ts`` (s) is too long for the exact sampled matrices to mean anything.

        The rule: the fastest controller mode has ``|lambda| Ts <= LAMBDA_TS_FINITE``
        (``mpadrc._validate.LAMBDA_TS_FINITE`` = 1e12): up to it the matrix exponential of the ZOH
        discretization is finite (a decaying mode that underflows to 0 is exact to rounding); far beyond it the
        scaling and squaring overflows.
        """
        if self.n_states == 0:
            return
        fastest = float(np.max(np.abs(np.linalg.eigvals(self.A))))
        if fastest * Ts > _v.LAMBDA_TS_FINITE:
            raise InputError(
                f"Ts must be <= {_v.LAMBDA_TS_FINITE / fastest:.4g} s for this controller (|lambda| Ts <= "
                f"{_v.LAMBDA_TS_FINITE:.4g} for its fastest mode |lambda| = {fastest:.4g} rad/s, where the "
                f"sampled matrices are still finite), got {_v.shown(Ts)}"
            )

    def windup_gain(self, Ts: float, method: str = "zoh") -> np.ndarray:
        """The back-calculation gain ``K`` (n_states x n) of one period: ``x+ += K (u_applied - u)``.

        Back-calculation (Astrom & Hagglund, *Advanced PID Control*, ISA 2006, Sec. 6.5): a saturated
        integrator state relaxes toward the applied torque at ``windup_rate`` instead of being clamped.
        Over one period of length ``Ts`` the relaxation of ``x' = -rate (x - u_applied)`` is
        ``1 - e^(-rate Ts)`` of the gap (ZOH; ``min(rate Ts, 1)`` for Euler).  ``K`` is zero without
        ``windup_tracking``.  ``method``: ``"zoh"`` or ``"euler"``, as in :meth:`discretize`.
        """
        K = np.zeros((self.n_states, self.n))
        if self.windup_tracking:
            g = -math.expm1(-self.windup_rate * Ts) if method == "zoh" else min(self.windup_rate * Ts, 1.0)
            for j, a in self.windup_tracking:
                K[j, a] = g
        return K

    def fold_windup(self, A: np.ndarray, B: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` with the back-calculation ``x += K (u_applied - u)`` folded in (``u = C_u x + D_u w``).

        Parameters
        ----------
        A, B : numpy.ndarray
            State and input matrices of this realization's layout (continuous, or sampled ``Ad, Bd``).
        K : numpy.ndarray (n_states, n)
            The tracking gain: :meth:`windup_gain` for one period, or ``windup_rate`` on the
            ``windup_tracking`` entries for the continuous loop.

        Returns
        -------
        tuple of numpy.ndarray
            ``A - K C_u`` and ``B - K D_u`` with ``+K`` on the ``u_applied`` columns.
        """
        n = self.n
        A = A - K @ self.C[:n]
        B = B - K @ self.D[:n]
        B[:, 4 * n :] += K
        return A, B

    def discretize(self, Ts: float, method: str = "zoh", *, warn: bool = True) -> DiscreteController:
        """Sample the controller at period ``Ts``.

        ``method="zoh"``: exact zero-order-hold discretization, the inputs
        held constant over each period (matrix exponential of the augmented
        matrix ``[[A, B], [0, 0]] Ts``).  ``method="euler"``: forward Euler,
        ``Ad = I + Ts A``, ``Bd = Ts B``, kept so users can see the
        difference.  Emits :class:`SampledESOWarning` with the numbers when
        the fastest controller mode breaks the rule of :meth:`coarse_sampling`
        (``|lambda| Ts > LAMBDA_TS_MAX`` (0.5) for ZOH; ``> 1`` for Euler, whose triple
        observer pole leaves the unit disc at ``omega0 Ts = 2``); ``warn=False`` keeps it quiet.
        """
        Ts = _v.positive(Ts, "Ts")
        if method not in ("zoh", "euler"):
            raise InputError(f"method must be 'zoh' or 'euler', got {method!r}")
        self.check_period(Ts)
        ns, nu = self.B.shape
        if method == "zoh":
            blk = np.zeros((ns + nu, ns + nu))
            blk[:ns, :ns] = self.A * Ts
            blk[:ns, ns:] = self.B * Ts
            E = scipy.linalg.expm(blk)
            Ad, Bd = E[:ns, :ns], E[:ns, ns:]
        else:
            Ad = np.eye(ns) + Ts * self.A
            Bd = Ts * self.B
        if self.windup_tracking:
            Ad, Bd = self.fold_windup(Ad, Bd, self.windup_gain(Ts, method))
        message = self.coarse_sampling(Ts, method) if warn else ""
        if message:
            warnings.warn(message, SampledESOWarning, stacklevel=2)
        return DiscreteController(
            continuous=self,
            Ts=Ts,
            method=method,
            Ad=_v.frozen(Ad),
            Bd=_v.frozen(Bd),
        )


@dataclass(frozen=True, eq=False)
class DiscreteController:
    """A :class:`LinearController` sampled at period ``Ts``.

    ``x[k+1] = Ad x[k] + Bd w[k]``, ``v[k] = C x[k] + D w[k]`` with ``w``
    the input vector of :data:`INPUT_BLOCKS` held over the period.
    """

    continuous: LinearController
    Ts: float
    method: str
    Ad: np.ndarray
    Bd: np.ndarray

    @property
    def C(self) -> np.ndarray:
        return self.continuous.C

    @property
    def D(self) -> np.ndarray:
        return self.continuous.D

    def ss(self) -> control.StateSpace:
        """The sampled realization as a discrete-time ``control.StateSpace`` (period ``Ts``, named signals)."""
        c = self.continuous
        return control.ss(
            self.Ad,
            self.Bd,
            c.C,
            c.D,
            self.Ts,
            inputs=list(c.input_names),
            outputs=list(c.output_names),
            states=list(c.state_names),
            name=f"{c.name}-d",
        )
