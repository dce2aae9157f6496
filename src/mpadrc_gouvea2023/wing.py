"""The paper's wing (Table 1 sets) and Theorem 1 with exact stability over its sets of operating points: the
working envelope, the flapping trajectory and the Table 1 parameter box.

The wing of Eq. (1)-(3) (:class:`mpadrc_gouvea2023.plant.wing.WingModel`) is put into
the class of Eq. (21) locally: at an operating point ``(q, qd)`` with the
torque ``tau0`` that holds it (``qdd = 0``; along a trajectory, the computed
torque that produces the reference acceleration), the wing model's
``linearization`` gives ``A1 = -d qdd/d qd``, ``A0 = -d qdd/d q`` and
``B(q) = M(q)^-1``.  At ``qd = 0`` in still air the aerodynamic torque
vanishes, so ``A1 = 0`` there and ``A0 = M^-1 dN/dq``.

Each sweep stacks the local ``(A1, A0, B)`` and evaluates them with the core's
:func:`mpadrc.linear.sweep_points` (every Theorem 1 condition and the exact
MP-ADRC poles in one batch, the worst case of each and where it is attained).
"""

from __future__ import annotations

import numpy as np

from mpadrc.errors import InputError
from mpadrc.linear import DEFAULT_KAPPA, sweep_points
from mpadrc.linear.sweep import PointSweep
from mpadrc_gouvea2023.plant.wing import VARIANT_LABELS

__all__ = [
    "MODELS",
    "model_name",
    "WING_SETS",
    "wing_model",
    "hold_torque",
    "wing_linearization",
    "sweep_envelope",
    "sweep_trajectory",
    "sweep_parameter_box",
    "wing_inertia_enclosure",
    "wing_plants",
]

#: The wing's two models, in the order the report shows them (:meth:`WingModel.models`, docs/wing-model.md).
MODELS: tuple[str, ...] = tuple(VARIANT_LABELS)


def model_name(variant: str | None) -> str:
    """How the report names a wing model (``variant``: ``"derived"``, ``"appendix-a"``, or None for a plant that
    is not the wing): the label of :meth:`WingModel.models`."""
    return VARIANT_LABELS[variant][0] if variant in VARIANT_LABELS else "the plant's model"


#: CLI names of the wing parameter sets (paper Table 1).
WING_SETS: dict[str, str] = {"sim1": "gouvea2023-sim1", "sim2": "gouvea2023-sim2"}


def _percent(percent) -> float:
    """``percent`` as a float in (0, 100) (InputError naming it otherwise)."""
    try:
        pct = float(percent)
    except (TypeError, ValueError):
        raise InputError(f"percent must be a number in (0, 100), got {percent!r}") from None
    if not 0.0 < pct < 100.0:
        raise InputError(f"percent must be in (0, 100), got {percent!r}")
    return pct


def wing_model(name: str, variant: str = "derived"):
    """The :class:`~mpadrc_gouvea2023.plant.wing.WingModel` of ``name``.

    Parameters
    ----------
    name : str
        ``"sim1"``, ``"sim2"`` (Table 1) or a full parameter-set name.
    variant : str
        ``"derived"`` (our derivation) or ``"appendix-a"`` (the printed model).
    """
    from mpadrc_gouvea2023.plant.wing import WingModel

    return WingModel.from_set(WING_SETS.get(name, name), variant=variant)


def hold_torque(wing, q, qd=(0.0, 0.0, 0.0), qdd=(0.0, 0.0, 0.0), wind=(0.0, 0.0, 0.0)) -> np.ndarray:
    """``tau0 = M(q) (qdd - qdd_free)``: the torque giving acceleration ``qdd`` at ``(q, qd)``.

    ``qdd_free`` is the acceleration with zero torque; the dynamics are
    affine in the torque (Eq. 3), so this is exact.

    Parameters
    ----------
    wing : WingModel
        The wing.
    q, qd, qdd : array_like (3,)
        Angles (rad), rates (rad/s) and the acceleration to produce (rad/s^2).
    wind : array_like (3,)
        Wind velocity (world axes, m/s).
    """
    q = np.asarray(q, dtype=float)
    free = wing.acceleration(q, qd, np.zeros(3), wind)
    return wing.inertia(q) @ (np.asarray(qdd, dtype=float) - free)


def wing_linearization(wing, q, qd=(0.0, 0.0, 0.0), qdd=(0.0, 0.0, 0.0), wind=(0.0, 0.0, 0.0)):
    """The wing's local Eq. (21) model at ``(q, qd)`` with the torque that gives ``qdd`` (default hold).

    Parameters
    ----------
    wing : WingModel
        The wing (:func:`wing_model`).
    q : array_like (3,)
        Joint angles (rad).
    qd : array_like (3,)
        Joint rates (rad/s).
    qdd : array_like (3,)
        The acceleration the held torque produces (rad/s^2; zero: hold).
    wind : array_like (3,)
        Wind velocity (world axes, m/s).

    Returns
    -------
    Linearization
        ``A1``, ``A0``, ``B`` of Eq. (21) at that point (:class:`~mpadrc.plants.protocol.Linearization`).
    """
    tau0 = hold_torque(wing, q, qd, qdd, wind)
    return wing.linearization(q, qd, tau0, wind)


def _linearize_points(wing, q, qd=None, qdd=None, wind=(0.0, 0.0, 0.0)):
    """Stacks ``(A1, A0, B)`` of the local models at each row of ``q`` (N, 3)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    N = q.shape[0]
    qd = np.zeros((N, 3)) if qd is None else np.atleast_2d(np.asarray(qd, dtype=float))
    qdd = np.zeros((N, 3)) if qdd is None else np.atleast_2d(np.asarray(qdd, dtype=float))
    if q.shape[1] != 3 or qd.shape != q.shape or qdd.shape != q.shape:
        raise InputError(f"q, qd, qdd must be (N, 3) arrays of the same shape, got {q.shape}, {qd.shape}, {qdd.shape}")
    A1 = np.empty((N, 3, 3))
    A0 = np.empty((N, 3, 3))
    B = np.empty((N, 3, 3))
    for i in range(N):
        lin = wing_linearization(wing, q[i], qd[i], qdd[i], wind)
        A1[i], A0[i], B[i] = lin.A1, lin.A0, lin.B
    return A1, A0, B


def sweep_envelope(
    wing,
    p: float,
    omega0: float,
    beta0,
    *,
    alpha=None,
    beta=None,
    gamma=None,
    c0: float = 1.0,
    kappa: float = DEFAULT_KAPPA,
) -> PointSweep:
    """Hold points ``(q, qd = 0)`` on the grid ``alpha x beta x gamma`` (rad) of the working envelope.

    Defaults: 9 points each, alpha in [-pi, pi], beta in [-80, 80] deg (the
    envelope edge ``|beta| <= 80 deg``), gamma in [-pi/2, pi/2]; the alpha
    and gamma ranges are a choice (the paper gives none).

    Parameters
    ----------
    wing : WingModel
        The wing (:func:`wing_model`).
    p, omega0 : float
        MP-ADRC tuning (rad/s).
    beta0 : float or ndarray (3,) or (3, 3)
        The input-gain estimate of MP-ADRC.
    alpha, beta, gamma : array_like, optional
        Grids of the three joint angles (rad); defaults above.
    c0, kappa : float
        As in :func:`sweep_points`.
    """
    alpha = np.linspace(-np.pi, np.pi, 9) if alpha is None else alpha
    beta = np.deg2rad(np.linspace(-80.0, 80.0, 9)) if beta is None else beta
    gamma = np.linspace(-np.pi / 2, np.pi / 2, 9) if gamma is None else gamma
    grids = [np.asarray(g, dtype=float).ravel() for g in (alpha, beta, gamma)]
    if any(g.size == 0 or not np.all(np.isfinite(g)) for g in grids):
        raise InputError("alpha, beta, gamma must be non-empty finite arrays")
    Q = np.stack(np.meshgrid(*grids, indexing="ij"), axis=-1).reshape(-1, 3)
    A1, A0, B = _linearize_points(wing, Q)
    return sweep_points(
        B, p, omega0, beta0, A1=A1, A0=A0, points=Q, point_names=("alpha", "beta", "gamma"), c0=c0, kappa=kappa
    )


def sweep_trajectory(
    wing,
    p: float,
    omega0: float,
    beta0,
    *,
    t,
    q,
    qd,
    qdd,
    wind=(0.0, 0.0, 0.0),
    c0: float = 1.0,
    kappa: float = DEFAULT_KAPPA,
) -> PointSweep:
    """Along a reference trajectory ``q(t)``: local models at ``(q, qd)`` with the computed torque
    giving ``qdd`` (arrays (N, 3); ``t`` (N,) only labels the points).

    Parameters
    ----------
    wing : WingModel
        The wing (:func:`wing_model`).
    p, omega0 : float
        MP-ADRC tuning (rad/s).
    beta0 : float or ndarray (3,) or (3, 3)
        The input-gain estimate of MP-ADRC.
    t : array_like (N,)
        Times of the points (s).
    q, qd, qdd : array_like (N, 3)
        Reference angles (rad), rates (rad/s) and accelerations (rad/s^2).
    wind : array_like (3,)
        Wind velocity (world axes, m/s).
    c0, kappa : float
        As in :func:`sweep_points`.
    """
    t = np.asarray(t, dtype=float).ravel()
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if t.shape[0] != q.shape[0]:
        raise InputError(f"t must have one entry per row of q, got {t.shape[0]} and {q.shape[0]}")
    A1, A0, B = _linearize_points(wing, q, qd, qdd, wind)
    pts = np.column_stack([t, q])
    return sweep_points(
        B, p, omega0, beta0, A1=A1, A0=A0, points=pts, point_names=("t", "alpha", "beta", "gamma"), c0=c0, kappa=kappa
    )


def sweep_parameter_box(
    set_name: str,
    p: float,
    omega0: float,
    beta0,
    *,
    percent: float,
    q_points=((0.0, 0.0, 0.0),),
    n_random: int = 0,
    seed: int = 0,
    c0: float = 1.0,
    kappa: float = DEFAULT_KAPPA,
    variant: str = "derived",
) -> PointSweep:
    """Table 1 values (wing mass, chord, span) +/- ``percent`` %: the 8 corners, the centre and
    ``n_random`` seeded uniform samples, each at every hold point of ``q_points``.

    Parameters
    ----------
    set_name : str
        ``"sim1"``, ``"sim2"`` or a full parameter-set name (:data:`WING_SETS`).
    p, omega0 : float
        MP-ADRC tuning (rad/s).
    beta0 : float or ndarray (3,) or (3, 3)
        The input-gain estimate of MP-ADRC.
    percent : float
        Half-width of the box, in percent of each Table 1 value (0 < percent < 100).
    q_points : sequence of (3,)
        Hold points ``q`` (rad) at which every parameter set is linearized.
    n_random : int
        Number of seeded uniform samples inside the box, beside the corners and centre.
    seed : int
        Seed of those samples (:func:`numpy.random.default_rng`).
    c0, kappa : float
        As in :func:`sweep_points`.
    variant : str
        Model variant of :class:`~mpadrc_gouvea2023.plant.wing.WingModel` (``"derived"`` or ``"appendix-a"``).
    """
    from mpadrc_gouvea2023.plant.params import get_parameter_set
    from mpadrc_gouvea2023.plant.wing import WingModel

    pct = _percent(percent)
    base = get_parameter_set(WING_SETS.get(set_name, set_name))
    nominal = np.array([base.wing_mass_kg, base.chord_m, base.span_m])
    corners = np.array(np.meshgrid(*[[-1.0, 1.0]] * 3, indexing="ij")).reshape(3, -1).T
    rel = np.vstack([np.zeros((1, 3)), corners])
    if n_random:
        rng = np.random.default_rng(seed)
        rel = np.vstack([rel, rng.uniform(-1.0, 1.0, (int(n_random), 3))])
    Qs = np.atleast_2d(np.asarray(q_points, dtype=float))
    pts, A1s, A0s, Bs = [], [], [], []
    for r in rel:
        m, C, l = nominal * (1.0 + pct / 100.0 * r)
        wing = WingModel(base.with_changes(wing_mass_kg=m, chord_m=C, span_m=l), variant=variant)
        A1, A0, B = _linearize_points(wing, Qs)
        A1s.append(A1)
        A0s.append(A0)
        Bs.append(B)
        pts.extend([(m, C, l, *qq) for qq in Qs])
    return sweep_points(
        np.concatenate(Bs),
        p,
        omega0,
        beta0,
        A1=np.concatenate(A1s),
        A0=np.concatenate(A0s),
        points=np.asarray(pts),
        point_names=("wing_mass_kg", "chord_m", "span_m", "alpha", "beta", "gamma"),
        c0=c0,
        kappa=kappa,
    )


def wing_inertia_enclosure(set_name: str = "sim1", percent: float | None = None, variant: str = "derived"):
    """A rigorous enclosure of the wing's ``M(q; m, C, l)`` (:class:`mpadrc.linear.certificate.SymbolicInertia`),
    with the potential ``V`` of the variant (so ``certify(..., include_A=True)`` also encloses ``A0 = B dN/dq``).

    Parameters
    ----------
    set_name : str
        ``"sim1"``, ``"sim2"`` or a full parameter-set name.
    percent : float or None
        None: the set's values; otherwise mass, chord and span within +/- ``percent`` % of Table 1 (the box of
        :func:`sweep_parameter_box`), which become coordinates of the certificate's cells.
    variant : str
        ``"derived"`` or ``"appendix-a"``.
    """
    from mpadrc.linear.certificate import SymbolicInertia
    from mpadrc_gouvea2023.plant import derivation
    from mpadrc_gouvea2023.plant.params import get_parameter_set

    base = get_parameter_set(WING_SETS.get(set_name, set_name))
    s = derivation.symbols()
    M = derivation.model(variant).M
    nominal = {s.m: base.wing_mass_kg, s.C: base.chord_m, s.l: base.span_m}
    if percent is None:
        params = dict(nominal)
    else:
        pct = _percent(percent)
        params = {k: (v * (1 - pct / 100), v * (1 + pct / 100)) for k, v in nominal.items()}
    params[s.g] = base.gravity_m_s2
    return SymbolicInertia.create(M, s.q, params, potential=derivation.model(variant).V)


def wing_plants(wing, points) -> tuple:
    """The wing's local Eq. (21) models (:class:`~mpadrc.plants.protocol.Linearization`) at hold points ``q``
    (rows of ``points``, three angles each), as :func:`mpadrc.linear.propose_tuning` takes them."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if pts.shape[1] != 3:
        raise InputError(f"points must be rows of 3 angles (alpha, beta, gamma), got shape {pts.shape}")
    return tuple(wing_linearization(wing, q) for q in pts)
