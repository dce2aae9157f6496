"""What Table 2 most likely meant: readings under which its gains could be coherent, each tested on the exact loop.

Table 2 of the paper prints ``p = 80``, ``omega0 = 3e4``, ``beta0 = 5000`` (MP-ADRC) and ``K_p = 4096``,
``K_v = 89.6`` (augmented PD, Eq. 76) for both simulations.  Read as SI numbers with ``beta0 = 5000 I`` the exact
loop is unstable on both Table 1 wings (see :mod:`mpadrc_gouvea2023.wing`).  This module states each alternative
reading as the SI gains it implies, then evaluates the exact continuous loop (plant Eq. 21 linearized at hold
points and along the reference, MP-ADRC of Eq. 25-43) with the library's sweep functions
(:func:`mpadrc.linear.linearize_points`, :func:`mpadrc.linear.sweep_points`).

How each reading becomes SI gains (derivations, each tested in ``tests/linear/test_readings.py``):

* **beta0 multiplies B^-1** (``beta0(q) = 5000 B(q)^-1``): MP-ADRC's output gain sits at its input
  (``Z = beta0 E + tau_f``, Eq. 27; ESO and law do not contain it), so the controller is ``g(s) beta0`` with a
  scalar ``g(s)`` times ``I`` and the loop sees only the product ``B beta0``.  Here ``c0 B beta0 = 5000 c0 I``
  at every state; we evaluate it as the plant ``B' = I`` under ``beta0 = 5000`` with the local ``A1, A0``.
* **a unit-gain plant** (``beta0 = 5000 M(q0)`` of the design wing, held for both wings): the gains were
  tuned for ``b = 1``, so on the wing ``beta0 = 5000 B(q0)^-1``, a constant matrix as the paper's ``beta0``
  must be.  The PD gains fit the same reading: ``K_p = 4096 = 64^2`` and ``K_v = 89.6 = 2 (0.7) 64`` place the
  poles of ``s^2 + K_v s + K_p`` at ``omega_n = 64 rad/s``, ``zeta = 0.7``, a unit-inertia design.
* **other units** (cm for lengths, g for masses, or both): an inertia in kg cm^2 is ``1e4`` times its value in
  kg m^2, so the numbers of ``B = M^-1`` are ``1e-4`` times the SI ones (``1e-3`` for g, ``1e-7`` for both);
  ``A1`` (1/s) and ``A0`` (1/s^2) have no length or mass and do not change.  Only ``B beta0`` enters the loop, so
  the reading is the SI loop with ``beta0 = 5000 f`` (``f`` the factor).
* **time in ms**: ``p`` and ``omega0`` in 1/ms are ``1e3`` times their SI values; ``beta0`` has the unit of
  torque times time per angle (``tau = c0 beta0 (s + p)^2 / s E``, Eq. 53), so 5000 kg m^2/ms is ``5e6``
  kg m^2/s; likewise ``K_p`` (kg m^2/ms^2) is ``4.096e9`` and ``K_v`` ``8.96e4`` in SI.
* **typos**: ``omega0`` or ``p`` off by powers of ten, the rest as printed.

Each reading carries what the paper's text says for or against it (:attr:`Reading.text`) and a judgement of
consistency (:attr:`Reading.text_consistent`: ``"yes"``, ``"partly"`` or ``"no"``); the numbers are computed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from mpadrc.errors import InputError
from mpadrc.linear import as_linearization, linearize_points, sweep_points
from mpadrc.linear.tuning import siso_window
from mpadrc.plants.protocol import Plant, state_matrix

__all__ = [
    "Table2",
    "TABLE2",
    "Reading",
    "WingStability",
    "ReadingResult",
    "PremiseFailure",
    "table2_readings_defs",
    "evaluate_reading",
    "table2_readings",
    "premise_failure",
    "pd_modes",
]


@dataclass(frozen=True)
class Table2:
    """The gains of the paper's Table 2 as printed (SI units assumed): MP-ADRC ``p``, ``omega0``, ``beta0`` and
    the augmented PD's ``K_p``, ``K_v``."""

    p: float = 80.0
    omega0: float = 3.0e4
    beta0: float = 5000.0
    Kp: float = 4096.0
    Kv: float = 89.6


#: Table 2 as printed.
TABLE2 = Table2()


@dataclass(frozen=True, eq=False)
class Reading:
    """One reading of Table 2, as the SI gains it implies.

    Attributes
    ----------
    id, title : str
        Short id and one-line title.
    p, omega0 : float
        MP-ADRC filter pole and ESO bandwidth (rad/s).
    beta0 : float or ndarray or None
        A constant output gain (scalar times I, or a 3 x 3 matrix); None when the reading's gain follows the
        state (``beta0_inverse_B``).
    beta0_inverse_B : float or None
        ``k`` when ``beta0(q) = k B(q)^-1`` (the loop gain is then ``k I`` at every state).
    Kp, Kv : float or ndarray
        The PD gains in SI under this reading (a matrix for the unit-gain reading: ``K M(q0)``).
    mapping : str
        How the printed numbers become these.
    text : str
        What the paper's text says for or against this reading (paraphrased).
    text_consistent : str
        ``"yes"``, ``"partly"`` or ``"no"``.
    """

    id: str
    title: str
    p: float
    omega0: float
    beta0: float | np.ndarray | None
    beta0_inverse_B: float | None
    Kp: float | np.ndarray
    Kv: float | np.ndarray
    mapping: str
    text: str
    text_consistent: str

    def __post_init__(self) -> None:
        if (self.beta0 is None) == (self.beta0_inverse_B is None):
            raise InputError(f"reading {self.id!r}: give exactly one of beta0 and beta0_inverse_B")
        if self.text_consistent not in ("yes", "partly", "no"):
            raise InputError(f"reading {self.id!r}: text_consistent must be yes, partly or no")


@dataclass(frozen=True)
class WingStability:
    """The exact continuous loop of one reading on one wing.

    Attributes
    ----------
    wing : str
        Its name.
    max_real_part_q0 : float
        Rightmost closed-loop pole at the hold point ``q0`` (rad/s; < 0 stable).
    envelope_points, envelope_stable : int
        Hold points of the envelope grid, and how many are stable.
    envelope_worst : float
        Largest rightmost pole over the envelope.
    trajectory_points, trajectory_stable : int
        Points along the reference (local models with the computed torque), and how many are stable.
    trajectory_worst : float
    loop_gain_q0 : tuple of complex
        Eigenvalues of ``B beta0`` at ``q0`` (``c0 = 1``).
    """

    wing: str
    max_real_part_q0: float
    envelope_points: int
    envelope_stable: int
    envelope_worst: float
    trajectory_points: int
    trajectory_stable: int
    trajectory_worst: float
    loop_gain_q0: tuple[complex, ...]

    @property
    def stable_everywhere(self) -> bool:
        """Stable at q0, at every envelope point and along the reference."""
        return (
            self.max_real_part_q0 < 0
            and self.envelope_stable == self.envelope_points
            and self.trajectory_stable == self.trajectory_points
        )


@dataclass(frozen=True, eq=False)
class ReadingResult:
    """A reading and its exact-loop stability on each wing.

    Attributes
    ----------
    reading : Reading
    window : tuple of float
        The real stability window ``(k_-, k_+)`` of the loop gain at the reading's ``(p, omega0)``
        (:func:`mpadrc.linear.tuning.siso_window`).
    wings : tuple of WingStability
    pd_omega_n, pd_zeta : tuple of float
        ``(min, max)`` over the PD's modes at ``q0`` of the design wing (:func:`pd_modes`): natural frequency
        (rad/s) and damping ratio.
    """

    reading: Reading
    window: tuple[float, float]
    wings: tuple[WingStability, ...]
    pd_omega_n: tuple[float, float]
    pd_zeta: tuple[float, float]

    @property
    def stable_at_q0(self) -> bool:
        return all(w.max_real_part_q0 < 0 for w in self.wings)

    @property
    def stable_everywhere(self) -> bool:
        return all(w.stable_everywhere for w in self.wings)

    @property
    def coherent(self) -> bool:
        """Consistent with the text (at least partly) and stable on every wing, everywhere evaluated."""
        return self.reading.text_consistent != "no" and self.stable_everywhere

    def verdict(self) -> str:
        """One line: stability where evaluated and consistency with the text."""
        if self.stable_everywhere:
            st = "stable at q0, over the envelope and along the reference on every wing"
        elif self.stable_at_q0:
            parts = [
                f"{w.wing}: {w.envelope_stable}/{w.envelope_points} envelope points, "
                f"{w.trajectory_stable}/{w.trajectory_points} reference points stable"
                for w in self.wings
            ]
            st = "stable at q0 only; " + "; ".join(parts)
        else:
            st = (
                "unstable at q0 (rightmost pole "
                + ", ".join(f"{w.wing} {w.max_real_part_q0:+.3g} rad/s" for w in self.wings)
                + ")"
            )
        return f"{st}; text: {self.reading.text_consistent}"


def pd_modes(plant, Kp, Kv, *, q=None) -> tuple[np.ndarray, np.ndarray]:
    """Natural frequencies and damping ratios of the PD loop ``q'' = B (-K_v q' - K_p q)`` at a hold point.

    Eq. (76) without its derivative filter, gravity or aerodynamics.  When ``B K_v = c B K_p`` (every reading
    here: the gains are scalars, or one matrix times scalars) the loop decouples along the eigenvectors of
    ``B K_p``: ``omega_n,i = sqrt(lambda_i(B K_p))``, ``zeta_i = c omega_n,i / 2`` (an overdamped mode has
    ``zeta > 1``).  Otherwise the modes are read from the poles (``|s|``, ``-Re s / |s|``).

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        The plant (:func:`mpadrc.linear.as_linearization`); only ``B = M(q)^-1`` enters.
    Kp, Kv : scalar or (n, n)
        Gains (a scalar means times I).

    Returns
    -------
    omega_n, zeta : ndarray
        Ascending in ``omega_n``.
    """
    B = as_linearization(plant, q=q).B
    n = B.shape[0]
    Kpm = np.asarray(Kp, dtype=float) * (np.eye(n) if np.ndim(Kp) == 0 else 1.0)
    Kvm = np.asarray(Kv, dtype=float) * (np.eye(n) if np.ndim(Kv) == 0 else 1.0)
    G, H = B @ Kpm, B @ Kvm
    c = float(np.trace(H) / np.trace(G)) if np.trace(G) != 0 else np.nan
    if np.isfinite(c) and np.allclose(H, c * G, rtol=1e-9, atol=1e-12 * np.abs(H).max()):
        lam = np.sort(np.linalg.eigvals(G).real)
        wn = np.sqrt(np.maximum(lam, 0.0))
        return wn, c * wn / 2.0
    A = state_matrix(H, G)  # [[0, I], [-B Kp, -B Kv]]
    ev = np.linalg.eigvals(A)
    wn = np.abs(ev)
    order = np.argsort(wn)
    return wn[order], (-ev.real / np.where(wn > 0, wn, 1.0))[order]


def table2_readings_defs(M_design: np.ndarray, table: Table2 = TABLE2) -> tuple[Reading, ...]:
    """The readings of Table 2 tested here, in SI gains.

    Parameters
    ----------
    M_design : (3, 3) ndarray
        Inertia ``M(q0)`` of the wing the gains would have been designed on (the Sim 1 wing at rest: the
        paper holds the gains for both simulations).
    table : Table2
        The printed values.
    """
    M_design = np.asarray(M_design, dtype=float)
    if M_design.shape != (3, 3):
        raise InputError(f"M_design must be 3 x 3, got {M_design.shape}")
    p, w0, b0, Kp, Kv = table.p, table.omega0, table.beta0, table.Kp, table.Kv
    units_text = (
        "Table 1 gives the wing in metres and kilograms, the torques are in newton-metres and the "
        "actuator limit is 30 N m: the text states SI units throughout."
    )
    typo_text = (
        "The text only asks omega0 to be large enough to exceed the bandwidth of the disturbance, and "
        "p > 0; a different power of ten is not excluded by the text, but Table 2 prints 3 x 10^4 "
        "and 80 legibly, and nothing else in the paper points to another value."
    )
    out = [
        Reading(
            "printed",
            "As printed: SI units, beta0 = 5000 I",
            p,
            w0,
            b0,
            None,
            Kp,
            Kv,
            "p = 80 rad/s, omega0 = 3e4 rad/s, beta0 = 5000 I (N m s/rad), Kp = 4096 I, Kv = 89.6 I",
            "The text gives Table 2 for both simulations, a constant beta0 and SI units; the scalar-times-I "
            "form of beta0 is the plain reading of a single number.",
            "yes",
        ),
        Reading(
            "beta0-B-inverse",
            "beta0 multiplies B^-1: beta0(q) = 5000 B(q)^-1, so c0 B beta0 = 5000 c0 I",
            p,
            w0,
            None,
            b0,
            Kp,
            Kv,
            "the loop gain is 5000 I at every state (evaluated as B' = I, beta0 = 5000, the local A1, A0)",
            "Against: the paper's point is that MP-ADRC needs only the signs of B's diagonal (Remark 1 and "
            "the conclusions say B is used neither in the observer nor in the law), and beta0 is a constant "
            "matrix of the design; a gain that follows B(q)^-1 needs the inertia at every instant.",
            "no",
        ),
        Reading(
            "unit-gain-plant",
            "A design for a unit-gain plant: beta0 = 5000 M(q0) of the design wing",
            p,
            w0,
            b0 * M_design,
            None,
            Kp * M_design,
            Kv * M_design,
            "beta0 = 5000 M_sim1(0) (constant, both wings); the PD read the same way: Kp = 4096 M_sim1(0), "
            "Kv = 89.6 M_sim1(0), so the PD's poles at rest are those of s^2 + 89.6 s + 4096 (64 rad/s, "
            "zeta 0.7)",
            "For: beta0 is a constant 3 x 3 matrix in the text, the gains were tuned by root locus with the "
            "methods of the authors' earlier papers, and Kp = 64^2, Kv = 2 (0.7)(64) are exactly a "
            "unit-inertia PD design. Against: using M(q0) means knowing the inertia, which the paper says "
            "MP-ADRC does not need, and the text never says beta0 was scaled.",
            "partly",
        ),
        Reading(
            "units-cm",
            "Lengths in cm (B numbers 1e-4 of SI): beta0 = 0.5 SI-equivalent",
            p,
            w0,
            b0 * 1e-4,
            None,
            Kp * 1e-4,
            Kv * 1e-4,
            "B in 1/(kg cm^2) is 1e-4 times B in 1/(kg m^2); the loop is the SI one with beta0 = 5000 x 1e-4",
            units_text,
            "no",
        ),
        Reading(
            "units-g",
            "Masses in g (B numbers 1e-3 of SI): beta0 = 5 SI-equivalent",
            p,
            w0,
            b0 * 1e-3,
            None,
            Kp * 1e-3,
            Kv * 1e-3,
            "B in 1/(g m^2) is 1e-3 times SI; the loop is the SI one with beta0 = 5",
            units_text,
            "no",
        ),
        Reading(
            "units-cm-g",
            "Lengths in cm and masses in g (B numbers 1e-7 of SI): beta0 = 5e-4 SI-equivalent",
            p,
            w0,
            b0 * 1e-7,
            None,
            Kp * 1e-7,
            Kv * 1e-7,
            "B in 1/(g cm^2) is 1e-7 times SI; the loop is the SI one with beta0 = 5e-4",
            units_text,
            "no",
        ),
        Reading(
            "time-ms",
            "Time in ms: p = 8e4, omega0 = 3e7 rad/s, beta0 = 5e6 kg m^2/s",
            p * 1e3,
            w0 * 1e3,
            b0 * 1e3,
            None,
            Kp * 1e6,
            Kv * 1e3,
            "rates x 1e3; beta0 (torque x time / angle) x 1e3; Kp (torque / angle, kg m^2/ms^2) x 1e6, Kv x 1e3",
            "Against: the derivative filter's time constants are given as 1e-4 to 1e-2 with the torques in "
            "N m and the limit at 30 N m; a millisecond time unit would change the torque unit too. It "
            "would not help anyway: k / omega0 and p / omega0 do not depend on the time unit.",
            "no",
        ),
    ]
    for w in (3e5, 3e6, 3e7, 3e8):
        out.append(
            Reading(
                f"omega0-{w:.0e}",
                f"Typo in omega0: omega0 = {w:.0e} rad/s",
                p,
                w,
                b0,
                None,
                Kp,
                Kv,
                f"omega0 = {w:.0e}, the rest as printed",
                typo_text,
                "partly",
            )
        )
    for pp in (8.0, 800.0):
        out.append(
            Reading(
                f"p-{pp:g}",
                f"Typo in p: p = {pp:g} rad/s",
                pp,
                w0,
                b0,
                None,
                Kp,
                Kv,
                f"p = {pp:g}, the rest as printed",
                typo_text,
                "partly",
            )
        )
    return tuple(out)


@dataclass(frozen=True, eq=False)
class _Stacks:
    """Local models ``(A1, A0, B)`` of one wing: at the hold point, on the envelope grid, along the reference."""

    name: str
    q0: tuple[np.ndarray, np.ndarray, np.ndarray]
    env: tuple[np.ndarray, np.ndarray, np.ndarray]
    env_points: np.ndarray
    traj: tuple[np.ndarray, np.ndarray, np.ndarray]
    traj_points: np.ndarray


def _stacks(name, wing, q0, envelope, reference) -> _Stacks:
    q0 = np.asarray(q0, dtype=float).reshape(1, 3)
    a, b, g = (np.asarray(x, dtype=float).ravel() for x in envelope)
    Q = np.stack(np.meshgrid(a, b, g, indexing="ij"), axis=-1).reshape(-1, 3)
    if reference is None:
        t = np.zeros(1)
        rq, rqd, rqdd = q0, np.zeros((1, 3)), np.zeros((1, 3))
    else:
        t, rq, rqd, rqdd = (np.atleast_1d(np.asarray(x, dtype=float)) for x in reference)
    return _Stacks(
        name=name,
        q0=linearize_points(wing, q0),
        env=linearize_points(wing, Q),
        env_points=Q,
        traj=linearize_points(wing, rq, rqd, rqdd),
        traj_points=np.column_stack([t, rq]),
    )


def _sweep(reading: Reading, A1, A0, B, points, names):
    if reading.beta0_inverse_B is not None:
        Bp = np.broadcast_to(np.eye(B.shape[1]), B.shape).copy()
        return sweep_points(
            Bp, reading.p, reading.omega0, reading.beta0_inverse_B, A1=A1, A0=A0, points=points, point_names=names
        )
    return sweep_points(B, reading.p, reading.omega0, reading.beta0, A1=A1, A0=A0, points=points, point_names=names)


def _loop_gain(reading: Reading, B: np.ndarray) -> np.ndarray:
    if reading.beta0_inverse_B is not None:
        return np.full(B.shape[0], reading.beta0_inverse_B, dtype=complex)
    b0 = np.asarray(reading.beta0, dtype=float)
    K = B @ (b0 * np.eye(B.shape[0]) if b0.ndim == 0 else b0)
    return np.linalg.eigvals(K)


def _wing_stability(reading: Reading, st: _Stacks) -> WingStability:
    sq = _sweep(reading, *st.q0, np.zeros((1, 3)), ("alpha", "beta", "gamma"))
    se = _sweep(reading, *st.env, st.env_points, ("alpha", "beta", "gamma"))
    stj = _sweep(reading, *st.traj, st.traj_points, ("t", "alpha", "beta", "gamma"))
    me, mt = np.asarray(se.batch.max_real_part), np.asarray(stj.batch.max_real_part)
    lg = _loop_gain(reading, st.q0[2][0])
    return WingStability(
        wing=st.name,
        max_real_part_q0=float(sq.batch.max_real_part[0]),
        envelope_points=int(me.size),
        envelope_stable=int(np.count_nonzero(me < 0)),
        envelope_worst=float(me.max()),
        trajectory_points=int(mt.size),
        trajectory_stable=int(np.count_nonzero(mt < 0)),
        trajectory_worst=float(mt.max()),
        loop_gain_q0=tuple(complex(x) for x in sorted(lg, key=abs)),
    )


def evaluate_reading(reading: Reading, stacks: Sequence[_Stacks], B_design: np.ndarray) -> ReadingResult:
    """Exact-loop stability of one reading on prepared wings (see :func:`table2_readings`).

    Parameters
    ----------
    reading : Reading
        One reading of Table 2.
    stacks : sequence
        The wings' local models at q0, over the envelope and along the reference (as :func:`table2_readings`
        prepares them).
    B_design : ndarray (3, 3)
        The design model's B at which the PD-equivalent modes are evaluated.
    """
    wn, zeta = pd_modes(B_design, reading.Kp, reading.Kv)
    return ReadingResult(
        reading=reading,
        window=siso_window(reading.p, reading.omega0),
        wings=tuple(_wing_stability(reading, s) for s in stacks),
        pd_omega_n=(float(wn.min()), float(wn.max())),
        pd_zeta=(float(zeta.min()), float(zeta.max())),
    )


def table2_readings(
    wings: Mapping[str, Plant],
    design: str,
    *,
    q0=(0.0, 0.0, 0.0),
    envelope=None,
    references: Mapping[str, tuple] | None = None,
    table: Table2 = TABLE2,
    readings: Sequence[Reading] | None = None,
) -> tuple[ReadingResult, ...]:
    """Every reading of Table 2 (:func:`table2_readings_defs`) on every wing.

    Parameters
    ----------
    wings : mapping of name to WingModel
        The wings to test (the paper's two Table 1 sets).
    design : str
        The name in ``wings`` whose ``M(q0)`` the unit-gain reading uses.
    q0 : sequence of 3 floats
        The hold point (rad).
    envelope : tuple of 3 arrays, optional
        ``(alpha, beta, gamma)`` grids of hold points (default 9 points each over [-pi, pi], [-80, 80] deg,
        [-pi/2, pi/2], as :func:`mpadrc_gouvea2023.wing.sweep_envelope`).
    references : mapping of name to (t, q, qd, qdd), optional
        Reference trajectory per wing (local models with the computed torque); default: the hold point only.
    table : Table2
        The printed values.
    readings : sequence of Reading, optional
        Replace the default list.
    """
    if design not in wings:
        raise InputError(f"design must be one of {sorted(wings)}, got {design!r}")
    if envelope is None:
        envelope = (
            np.linspace(-np.pi, np.pi, 9),
            np.deg2rad(np.linspace(-80.0, 80.0, 9)),
            np.linspace(-np.pi / 2, np.pi / 2, 9),
        )
    qv = np.asarray(q0, dtype=float)
    M_design = np.array(wings[design].inertia(qv), dtype=np.float64)
    defs = table2_readings_defs(M_design, table) if readings is None else tuple(readings)
    stacks = [_stacks(name, w, qv, envelope, (references or {}).get(name)) for name, w in wings.items()]
    B_design = np.linalg.inv(M_design)
    return tuple(evaluate_reading(r, stacks, B_design) for r in defs)


@dataclass(frozen=True)
class PremiseFailure:
    """How far Table 2's loop gain is outside the real window of the stability region.

    Attributes
    ----------
    k : tuple of float
        Moduli of the eigenvalues of ``c0 B beta0`` at the point, ascending.
    upper_edge : float
        The window's upper edge ``k_+`` at ``(p, omega0)``.
    factors : tuple of float
        ``k_i / k_+``, ascending.
    """

    k: tuple[float, ...]
    upper_edge: float
    factors: tuple[float, ...]


def premise_failure(plant, p: float, omega0: float, beta0, *, c0: float = 1.0, q=None) -> PremiseFailure:
    """``|lambda_i(c0 B beta0)| / k_+(p, omega0)``: the factor by which the loop gain exceeds what the unstated
    premise "omega0 chosen conveniently" (Sec. 5.3) must allow, ``k < k_+ ~ 0.878 omega0`` for ``p << omega0``.

    Parameters
    ----------
    plant : Plant, Linearization or (n, n) B
        :func:`mpadrc.linear.as_linearization`; only ``B`` enters.
    p, omega0 : float
        MP-ADRC filter pole and ESO bandwidth (rad/s).
    beta0 : scalar or (n, n)
        The output gain of Eq. (27).
    c0 : float
        ``c0`` of Eq. (49).
    q : array_like, optional
        The point at which a Plant is linearized (``as_linearization``'s ``q``).
    """
    B = as_linearization(plant, q=q).B
    b0 = np.asarray(beta0, dtype=float)
    K = c0 * B @ (b0 * np.eye(B.shape[0]) if b0.ndim == 0 else b0)
    k = np.sort(np.abs(np.linalg.eigvals(K)))
    hi = siso_window(p, omega0)[1]
    return PremiseFailure(k=tuple(float(x) for x in k), upper_edge=float(hi), factors=tuple(float(x / hi) for x in k))
