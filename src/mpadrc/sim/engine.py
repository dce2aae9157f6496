"""The simulation engine: a sampled-data closed loop compiled with numba, for any plant.

:func:`simulate` runs any :class:`~mpadrc.controllers.LinearController`
(MP-ADRC, standard ADRC, augmented PD) on any plant of the plant protocol
(``docs/plants.md``: a :class:`~mpadrc.MechanicalPlant`, the linear
plant of Eq. (21), a user's own), with ``n`` axes:

* every period ``Ts`` the plant's coordinates are measured once,
  ``y[k] = q(kTs) + w[k]``; the controller's exact-ZOH (or forward-Euler)
  discretization computes the command from ``[y, r, r_dot, r_ddot]``
  (``u[k] = C x[k] + D w[k]``), the PD adds its computed-torque
  feed-forward (Eq. 76) from the feed-forward model, the actuator
  saturates, the controller state is updated with the *applied* torque
  (``x[k+1] = Ad x[k] + Bd w_applied[k]``) and the anti-windup clamp;
* the torque is held over the period while the plant is integrated by
  classical fixed-step RK4 with ``substeps`` steps, or advanced exactly by
  the zero-order-hold transition a linear plant declares
  (``PlantKernel.transition``).
* optionally (an :class:`~mpadrc.controllers.Actuator`'s loop elements, a
  :class:`~mpadrc.controllers.Sensor`; all off by default) the measurement
  and the converter's output are quantised, the output reaches the drive
  ``delay`` periods later, and the drive's slew-rate limit and first-order
  lag shape the torque within the period (:func:`simulate`, Notes).

The engine never asks which plant it has: it takes ``plant.kernel()`` (the
compiled acceleration, the parameter array, ``n``, ``n_wind``) and runs the
loop of :mod:`mpadrc.sim._loop` compiled for that kernel
(:mod:`mpadrc.sim._compile`: one generated module per kernel code, cached on
disk, so a second process loads it instead of compiling).  A kernel numba
cannot compile (``compiled`` False) runs the same loop in plain Python.

The controller-side code is the same for every controller: it only reads the
realization's matrices (docs/architecture.md).  A diverging run (non-finite
state, ``|q|``/``|q'|`` beyond the bounds, singular inertia) stops, is flagged
in :attr:`Metrics.diverged` with the time and reason, and returns what it had;
it never raises out of the engine.

What a run may cost is bounded before anything is compiled or run (:data:`MAX_PERIODS`, :data:`MAX_SUBSTEPS`,
:data:`MAX_INTEGRATION_STEPS`, :data:`MAX_PERIOD_WORK`, :data:`MAX_WORK` with the estimate of :func:`loop_work`,
:data:`MAX_DENSE_ORDER`, :data:`MAX_RECORD_BYTES`): an :class:`InputError` names the argument, the estimate and the
limit.  The compiled loop runs in chunks of about :data:`CHUNK_SECONDS` and returns to Python between them, so a
SIGINT is honoured within a fraction of a second; the results do not depend on the chunks.

:func:`simulate_continuous` integrates the *continuous* closed loop with the
same pieces (no sampling, no noise), for validation against
``scipy.integrate.solve_ivp``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from mpadrc import _validate as _v
from mpadrc.controllers.actuator import Actuator, Sensor
from mpadrc.controllers.realization import DiscreteController, LinearController
from mpadrc.errors import InputError
from mpadrc.plants.units import plant_units
from mpadrc.sim import _compile, _loop
from mpadrc.sim.metrics import compute_metrics
from mpadrc.sim.references import ConstantReference
from mpadrc.sim.result import SimulationResult
from mpadrc.sim.signals import NoWind, WhiteNoise

__all__ = [
    "simulate",
    "simulate_continuous",
    "ContinuousRun",
    "DEFAULT_RECORD_SAMPLES",
    "axis_names_of",
    "check_integration",
    "loop_work",
    "default_transient",
]

#: Default cap on recorded samples: every controller period is recorded up
#: to this many; longer runs are decimated evenly (``record_every``).  At
#: 3 axes, an MP-ADRC run records ~50 floats a sample: 200_000 samples is
#: ~80 MB, so a 10^6-step run stays well under 200 MB.
DEFAULT_RECORD_SAMPLES = 200_000
#: Longest run accepted (controller periods), the same limit as campaign study files.
MAX_PERIODS = 10**9
#: Most RK4 substeps in one controller period.  The compiled loop returns to Python between periods at the
#: finest (:data:`CHUNK_SECONDS`), so one period must end within a fraction of a second for Ctrl-C to be honoured:
#: an RK4 step of a 3-axis plant with aerodynamics costs about 1 us (four calls of its ~200 ns acceleration,
#: ``benchmarks/README.md``), so 10^5 substeps are about 0.1 s a period.  The bundled scenarios use 1.
MAX_SUBSTEPS = 10**5
#: Most integration steps (periods x substeps) of one run: 10^10 RK4 steps of that plant are about three
#: hours of one core (``benchmarks/README.md``: ~10^6 steps/s); the longest run :data:`MAX_PERIODS` allows with
#: ten substeps.
MAX_INTEGRATION_STEPS = 10**10
#: Most estimated work of one run, in the engine's work units (about one multiply-add of the loop each, see
#: :func:`loop_work`; 1-3 ns a unit measured on the benchmark loop): 2*10^12 units are about an hour or more of one
#: core.  A 0.5 s run of that plant at Ts = 0.2 us is about 10^9 units; :data:`MAX_PERIODS` periods of it under
#: MP-ADRC are about 1.2*10^12.  It bounds what a large plant costs (a linear plant with n = 1000 under MP-ADRC
#: is ~4*10^7 units a period).
MAX_WORK = 2 * 10**12
#: Most estimated work of one period, in work units: one period runs inside one compiled call, so it must end within
#: a fraction of a second (10^8 units: about 0.1-0.3 s) for Ctrl-C to be honoured.
MAX_PERIOD_WORK = 10**8
#: Most memory the recorded arrays of one run may take, bytes (``record_every`` sets how many samples are kept).
MAX_RECORD_BYTES = 4 * 2**30
#: Largest dense matrix the set-up of a run may take the exponential of: the controller's exact-ZOH
#: discretization is ``expm`` of an ``(n_states + 5 n)``-square matrix (``11 n`` for MP-ADRC), a linear plant's
#: transition one of ``3 n``.  ``scipy.linalg.expm`` of a 2000 x 2000 matrix took 9 s (and 32 MB a copy) on the
#: benchmark machine, and time grows as the cube of the order (n = 1000 under MP-ADRC: 11000, about 25 min).
MAX_DENSE_ORDER = 2000
#: Wall time aimed at for one call of the compiled loop, s: between calls the engine is back in Python, where a
#: SIGINT (Ctrl-C) raises :class:`KeyboardInterrupt` and ``progress`` is called.  The chunk's length in periods
#: follows the measured time of the previous chunks (the results do not depend on it, ``tests/sim/test_bounds.py``).
CHUNK_SECONDS = 0.1
#: Longest chunk, periods (the noise of a chunk is drawn as one ``(periods, n)`` array).
_CHUNK_MAX = 1 << 18
#: Work units of one chunk before any has been timed.
_CHUNK_WORK = 3 * 10**7


def loop_work(n: int, n_states: int, n_out: int, substeps: int, transition: bool) -> int:
    """Estimated work of one controller period of the sampled loop, in work units (about one multiply-add each).

    The controller's two products with ``[x_c ; w]`` (``w`` has ``5 n`` entries), counted dense
    (``(n_states + n_out) (n_states + 5 n)``, an upper bound of their sparse rows), and the plant: the exact
    transition's ``2n x 3n`` product, or ``substeps`` RK4 steps of four accelerations, each estimated
    ``50 + 3 n^2 + n^3 / 6`` (a fixed kernel cost, the dense ``A1 q' + A0 q + B tau`` of a linear plant, the
    Cholesky factorisation of ``M`` of a mechanical one), plus ``30 n`` per period for the bookkeeping.
    """
    ctrl = (n_states + n_out) * (n_states + 5 * n)
    plant = 6 * n * n if transition else substeps * 4 * (50 + 3 * n * n + n**3 // 6)
    return int(ctrl + plant + 30 * n)


def check_integration(
    periods: int, substeps: int, *, where: str = "substeps", periods_where: str | None = None
) -> None:
    """Refuse ``substeps`` over :data:`MAX_SUBSTEPS`, or ``periods x substeps`` over :data:`MAX_INTEGRATION_STEPS`;
    with ``periods_where`` (the key of the run's length) also ``periods`` over :data:`MAX_PERIODS`.

    Raises
    ------
    InputError
        Naming ``where`` (the argument or file key) or ``periods_where``, the estimate and the limit.
    """
    if periods_where is not None and periods > MAX_PERIODS:
        raise InputError(f"{periods_where}: {periods:.4g} periods, over the cap {MAX_PERIODS:.0e}; lower duration")
    if substeps > MAX_SUBSTEPS:
        raise InputError(
            f"{where}: {substeps:.3g} RK4 steps per period is over the cap {MAX_SUBSTEPS:.0e} (one period runs in "
            "one compiled call, which must end within a fraction of a second); lower substeps or Ts"
        )
    steps = periods * substeps
    if steps > MAX_INTEGRATION_STEPS:
        raise InputError(
            f"{where}: {substeps:.3g} x {periods:.3g} periods = {steps:.3g} integration steps, over the cap "
            f"{MAX_INTEGRATION_STEPS:.0e}; lower substeps or duration"
        )


@dataclass(frozen=True, eq=False)
class _Prepared:
    """A plant's kernel and the feed-forward model's, ready for the loop."""

    kernel: Any
    ct: Any
    prm: np.ndarray
    ff_prm: np.ndarray
    use_ff: bool
    n: int
    n_wind: int
    compiled: bool
    label: str
    ff_info: dict[str, Any] | None


def axis_names_of(plant: Any, n: int) -> tuple[str, ...]:
    """The plant's axis names, or ``q0 .. q{n-1}`` when it has none."""
    names = getattr(plant, "axis_names", None)
    if names is not None and len(tuple(names)) == n:
        return tuple(str(a) for a in names)
    return tuple(f"q{i}" for i in range(n))


def _plant_identity(plant: Any) -> dict[str, Any]:
    return {"name": getattr(plant, "name", type(plant).__name__), "params": getattr(plant, "params_name", None)}


def _kernel(plant: Any, what: str) -> Any:
    make = getattr(plant, "kernel", None)
    if make is None or not callable(make):
        raise InputError(f"{what} must be a plant with a kernel() method (docs/plants.md), got {type(plant).__name__}")
    return make()


def _prepare(plant: Any, controller: LinearController, feedforward_plant: Any) -> _Prepared:
    kern = _kernel(plant, "plant")
    n = kern.n
    use_ff = controller.feedforward == "computed-torque"
    ff_info = None
    ct = None
    ff_prm = np.zeros(1)
    compiled = bool(kern.compiled)
    if use_ff:
        model = plant if feedforward_plant is None else feedforward_plant
        fk = kern if feedforward_plant is None else _kernel(feedforward_plant, "feedforward_plant")
        if fk.n != n:
            raise InputError(f"feedforward_plant has {fk.n} axes, the plant has {n}")
        if fk.computed_torque is None:
            raise InputError(
                f"the {controller.name} controller uses the computed-torque feed-forward (Eq. 76), "
                f"but the feed-forward model {fk.label or type(model).__name__!r} has no computed "
                "torque (e.g. a linear plant with a singular B)"
            )
        ct = fk.computed_torque
        ff_prm = np.array(fk.prm, dtype=np.float64)
        compiled = compiled and bool(fk.compiled)
        ff_info = {
            **_plant_identity(model),
            "label": fk.label,
            "own_model": feedforward_plant is None or feedforward_plant is plant,
        }
    else:
        if feedforward_plant is not None:
            _kernel(feedforward_plant, "feedforward_plant")  # validated, unused: the controller has no feed-forward
        # bind the plant's own computed torque anyway (never called): one compiled loop serves every controller
        ct = kern.computed_torque
    return _Prepared(
        kernel=kern,
        ct=ct,
        prm=np.array(kern.prm, dtype=np.float64),
        ff_prm=ff_prm,
        use_ff=use_ff,
        n=n,
        n_wind=int(kern.n_wind),
        compiled=compiled,
        label=kern.label,
        ff_info=ff_info,
    )


def _loops(prep: _Prepared) -> Any:
    """The loops compiled for the prepared kernel (:func:`mpadrc.sim._compile.loop_module`: compiled, or loaded
    from the disk cache, on first use), once every argument and size has been checked."""
    return _compile.loop_module(prep.kernel.accel, prep.ct, compiled=prep.compiled, label=prep.label)


def _per_axis(value: Any, n: int, name: str, *, positive: bool = True) -> np.ndarray:
    """A scalar (broadcast) or an n-vector of finite (or +inf) positive numbers, as float64[n]."""
    try:
        arr = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number or {n} numbers, got {value!r}") from None
    if arr.size == 1:
        arr = np.full(n, arr[0])
    if arr.shape != (n,):
        raise InputError(f"{name} must be a number or {n} numbers (one per axis), got {arr.size}")
    if np.any(np.isnan(arr)) or (positive and np.any(arr <= 0.0)):
        raise InputError(f"{name} must be > 0 on every axis, got {arr.tolist()}")
    return arr


def _initial(value: Any, n: int, name: str) -> np.ndarray:
    if value is None:
        return np.zeros(n)
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {n} finite numbers, got {str(value)[:80]!r}") from None
    if arr.ndim > 1:  # [[0, 0, 0]] is not silently flattened
        raise InputError(f"{name} must have shape ({n},), got {arr.shape}")
    arr = arr.reshape(-1)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be {n} finite numbers")
    return arr


def _check_start(prep: _Prepared, q: np.ndarray, qd: np.ndarray) -> None:
    """Refuse a start where the plant's kernel cannot solve for the acceleration: ``M(q0)`` not positive definite.

    The kernel's own test, the one every step of the loop makes (status
    :data:`~mpadrc.plants.protocol.STATUS_SINGULAR_INERTIA` from the in-kernel Cholesky factorisation of
    ``M``, :mod:`mpadrc.plants.mechanical`), made once at ``(q0, qd0)`` with zero torque and still air before
    anything runs: a run from there would stop at its first step as "diverged".
    """
    from mpadrc.plants.protocol import STATUS_SINGULAR_INERTIA

    out = np.zeros(prep.n)
    status = prep.kernel.accel(q, qd, np.zeros(prep.n), 0.0, np.zeros(prep.n_wind), prep.prm, out)
    if status == STATUS_SINGULAR_INERTIA:
        raise InputError(
            f"q0: the inertia matrix M(q0) of {prep.label or 'the plant'} is not positive definite at "
            f"q0 = {np.round(q, 12).tolist()} (its Cholesky factorisation fails): no motion can be "
            "simulated from there"
        )


def _wind_spec(wind: Any, n_wind: int, label: str) -> tuple[int, np.ndarray]:
    if n_wind == 0:
        if wind is not None and not isinstance(wind, NoWind):
            raise InputError(
                f"wind was given, but the plant {label!r} has no aerodynamics (n_wind = 0): remove the wind"
            )
        return NoWind().kernel_spec()
    if n_wind != 3:
        raise InputError(f"the wind profiles are 3-vectors (world axes); the plant takes {n_wind} wind inputs")
    wind = NoWind() if wind is None else wind
    return wind.kernel_spec()


def _reference_spec(reference: Any, n: int, t_end: float, dt: float) -> tuple[int, np.ndarray]:
    reference = ConstantReference((0.0,)) if reference is None else reference
    spec = getattr(reference, "kernel_spec", None)
    if spec is None:
        raise InputError(f"reference must be a reference of mpadrc.sim.references, got {type(reference).__name__}")
    return spec(t_end=t_end, dt=dt, n=n)


def _clamp_limits(ctrl: LinearController, tau_max: np.ndarray) -> np.ndarray:
    """Anti-windup limit per controller state: the j-th clamped state belongs to axis ``j mod n``."""
    lim = np.full(ctrl.n_states, np.inf)
    for j, s in enumerate(sorted(ctrl.clamp_states)):
        lim[s] = tau_max[j % ctrl.n]
    return lim


def _transition(kern: Any, n: int, Ts: float) -> tuple[bool, np.ndarray, np.ndarray, np.ndarray]:
    """Exact ZOH pieces ``Phi, Gamma, gamma`` over one period from ``kernel.transition = (A, B, g)``."""
    if kern.transition is None:
        return False, np.zeros((2 * n, 2 * n)), np.zeros((2 * n, n)), np.zeros(2 * n)
    from mpadrc.plants.linear import zoh

    A_raw, B_raw, g_raw = kern.transition
    A, B = np.asarray(A_raw, dtype=float), np.asarray(B_raw, dtype=float)
    g = None if g_raw is None else np.asarray(g_raw, dtype=float)
    if A.shape != (2 * n, 2 * n) or B.shape != (2 * n, n) or (g is not None and g.shape != (2 * n,)):
        raise InputError(f"PlantKernel.transition must be (A {2 * n}x{2 * n}, B {2 * n}x{n}, g {2 * n} or None)")
    Phi, Gam, gam = zoh((A, B, g), Ts)
    return True, np.ascontiguousarray(Phi), np.ascontiguousarray(Gam), np.ascontiguousarray(gam)


def _check_work(periods: int, period_work: int, n: int, substeps: int) -> None:
    """Refuse a run whose estimated work (:func:`loop_work`) is over :data:`MAX_PERIOD_WORK` a period or
    :data:`MAX_WORK` in all, saying the estimate and the limit."""
    if period_work > MAX_PERIOD_WORK:
        raise InputError(
            f"substeps: one period of this loop (n = {n}, {substeps} substep(s)) is about {period_work:.2g} work "
            f"units (~1 ns each), over the cap {MAX_PERIOD_WORK:.0e} a period (one period runs in one compiled "
            "call, which must end within a fraction of a second); lower substeps or the plant's size"
        )
    total = periods * period_work
    if total > MAX_WORK:
        raise InputError(
            f"duration: {periods:.3g} periods x {period_work:.3g} work units (n = {n}, {substeps} substep(s)) = "
            f"{total:.3g}, over the cap {MAX_WORK:.0e} (about an hour of one core); lower duration, substeps "
            "or the plant's size"
        )


def _check_record(samples: int, floats_per_sample: int, where: str) -> None:
    """Refuse recorded arrays over :data:`MAX_RECORD_BYTES`, naming ``where``."""
    nbytes = samples * floats_per_sample * 8
    if nbytes > MAX_RECORD_BYTES:
        raise InputError(
            f"{where}: {samples:.3g} recorded samples x {floats_per_sample} numbers = {nbytes / 2**30:.3g} GiB, "
            f"over the cap {MAX_RECORD_BYTES / 2**30:g} GiB; record fewer samples (a larger {where})"
        )


def _first_chunk(period_work: int) -> int:
    """Periods of the first chunks, from the estimated work of a period (:data:`_CHUNK_WORK` units)."""
    return max(1, min(_CHUNK_MAX, _CHUNK_WORK // max(period_work, 1)))


def _next_chunk(chunk: int, took: float) -> int:
    """The next chunk's periods, aimed at :data:`CHUNK_SECONDS` from the last one's wall time ``took`` (growing
    at most 4x a chunk, shrinking to what that time asks)."""
    if took <= 0.0:
        return min(_CHUNK_MAX, 4 * chunk)
    want = int(chunk * CHUNK_SECONDS / took)
    return max(1, min(_CHUNK_MAX, 4 * chunk, want))


@dataclass(frozen=True, eq=False)
class _LoopElements:
    """The loop elements as the compiled loop takes them (unused placeholders when ``use_ext`` is False)."""

    use_ext: bool
    use_drive: bool
    delays: np.ndarray
    dbuf: np.ndarray
    drive_w: np.ndarray
    drive_rate: np.ndarray
    drive_tau: np.ndarray
    enc_res: np.ndarray
    out_res: np.ndarray


def _loop_elements(actuator: Actuator | None, sensor: Sensor | None, n: int, tau_max: np.ndarray) -> _LoopElements:
    """The actuator's loop elements and the sensor's quantisation as per-axis arrays; the ring buffer holds
    ``max(delay) + 1`` periods of output and the drive starts at zero torque."""
    if sensor is not None and not isinstance(sensor, Sensor):
        raise InputError(f"sensor must be a Sensor or None, got {type(sensor).__name__}")
    act_on = actuator is not None and actuator.has_loop_elements
    sensor_on = sensor is not None and sensor.active
    if not act_on and not sensor_on:
        one = np.zeros(1)
        return _LoopElements(False, False, np.zeros(1, np.int64), np.zeros((1, 1)), one, one, one, one, one)
    if actuator is not None:
        w, rate = actuator.bandwidths(n), actuator.rate_limits(n)
        delays, out_res = actuator.delays(n), actuator.output_resolutions(n)
    else:
        w, rate = np.full(n, np.inf), np.full(n, np.inf)
        delays, out_res = np.zeros(n, np.int64), np.zeros(n)
    enc = sensor.resolutions(n) if sensor is not None else np.zeros(n)
    use_drive = bool(np.any(np.isfinite(w)) or np.any(np.isfinite(rate)))
    return _LoopElements(
        use_ext=True,
        use_drive=use_drive,
        delays=np.ascontiguousarray(delays, dtype=np.int64),
        dbuf=np.zeros((int(delays.max()) + 1, n)),
        drive_w=np.ascontiguousarray(w, dtype=np.float64),
        drive_rate=np.ascontiguousarray(rate, dtype=np.float64),
        drive_tau=np.zeros(n),
        enc_res=np.ascontiguousarray(enc, dtype=np.float64),
        out_res=np.ascontiguousarray(out_res, dtype=np.float64),
    )


def default_transient(duration: float) -> float:
    """Where a run's metrics start when nobody says (s): ``min(0.1, duration / 5)``, the engine's default."""
    return min(0.1, float(duration) / 5.0)


def simulate(
    plant: Any,
    controller: LinearController | DiscreteController,
    reference: Any = None,
    *,
    Ts: float,
    duration: float,
    actuator: Actuator | None = None,
    sensor: Sensor | None = None,
    noise: WhiteNoise | None = None,
    wind: Any = None,
    feedforward_plant: Any = None,
    substeps: int = 1,
    method: str = "zoh",
    q0: Any = None,
    qd0: Any = None,
    record_every: int | None = None,
    transient_s: float | None = None,
    noise_cutoff_hz: float = 100.0,
    q_bound: Any = 10.0,
    qd_bound: Any = 1e5,
    progress: Callable[[int, int], None] | None = None,
    meta: dict[str, Any] | None = None,
) -> SimulationResult:
    """Run the sampled-data closed loop on any plant and return a :class:`SimulationResult`.

    Parameters
    ----------
    plant : plant of the plant protocol
        Anything with ``kernel()`` (``docs/plants.md``): a
        ``MechanicalPlant``, a ``LinearPlant`` (Eq. (21)), a user's plant.
        Its ``axis_names`` name the axes of the result.
    controller : LinearController or DiscreteController
        With the plant's ``n`` axes.  A continuous realization is discretized
        here at ``Ts`` by ``method`` (``"zoh"`` exact, or ``"euler"``); a
        discrete one must have period ``Ts``.
    reference : reference of :mod:`mpadrc.sim.references`, optional
        ``ConstantReference``, ``SinusoidReference`` (n-vectors, a scalar
        broadcasts) or ``CallableReference`` (tabulated at ``Ts``); default
        zero.
    Ts, duration : float
        Controller period and run length (s); ``round(duration/Ts)`` periods.
    actuator : Actuator, optional
        Saturation ``|tau_i| <= tau_max_i`` (scalar or per axis).  None: no
        saturation (and hence no anti-windup clamp); the paper's runs pass
        ``Actuator(30.0)`` explicitly.  Its loop elements (``delay``, ``bits`` /
        ``resolution``, ``rate_limit``, ``bandwidth``; all off by default) act
        after the saturation, see "Loop elements" below.
    sensor : Sensor, optional
        The measurement's quantisation (an encoder's resolution per axis);
        default none.
    noise : WhiteNoise, optional
        Measurement noise, one sample per controller period and axis (its
        ``std`` a scalar or an n-vector; default none).
    wind : wind profile of :mod:`mpadrc.sim.signals`, optional
        Only for plants with aerodynamics (``kernel().n_wind > 0``; default
        still air); given to any other plant it is an :class:`InputError`.
    feedforward_plant : plant, optional
        The model whose ``computed_torque`` the PD's feed-forward (Eq. 76)
        uses; default the simulated plant itself (the exact model, an upper
        bound on what the PD can do).  Give the nominal plant for a fair
        comparison with a controller held to its nominal design.  Recorded
        in ``meta["feedforward"]`` and ``meta["feedforward_params"]``.
        Ignored (but validated) for controllers without feed-forward.
    substeps : int
        RK4 steps per period (ignored by plants with an exact transition).
    method : {"zoh", "euler"}
        Discretization of a continuous controller.
    q0, qd0 : array (n,), optional
        Initial coordinates and rates (default zero); the controller starts at rest.  A start where ``M(q0)`` is
        not positive definite (the kernel's Cholesky test) is refused with an :class:`InputError` naming ``q0``.
    record_every : int, optional
        Record every k-th period (default: every period up to
        :data:`DEFAULT_RECORD_SAMPLES` samples, evenly decimated beyond).
    transient_s : float, optional
        Start of the metrics window (default ``min(0.1, duration/5)``).
    noise_cutoff_hz : float
        High-pass cutoff of the control-noise metric.
    q_bound, qd_bound : float or array (n,)
        Divergence bounds on ``|q_i|`` and ``|q_i'|`` in the plant's units
        (default 10 and 1e5; ``inf`` disables).
    progress : callable(done, total), optional
        Called after every chunk of periods.
    meta : dict, optional
        Extra metadata stored in the result.

    Notes
    -----
    Loop elements.  With an :class:`Actuator`'s loop elements or a :class:`Sensor`, period ``k`` runs, per
    axis: ``y[k] = Q_s(q(t_k) + w[k])`` (the sensor's quantiser, :func:`~mpadrc.controllers.actuator.quantize`);
    the controller's command and its saturation ``u[k] = sat(c[k])``, fed back to the controller's own
    observer and anti-windup as computed (not delayed, not quantised); the converter's output
    ``o[k] = Q_a(u[k])`` (levels clipped to ``+/- tau_max``), recorded as ``signals["tau_out"]``; the
    drive's command over ``[t_k, t_{k+1})`` is ``o[k - d]`` (zero for ``k < d``), and the torque ``tau``
    the plant gets follows it by ``tau' = clip(w_a (o - tau), -R, R)`` (the position- and rate-saturated
    actuator of Hess & Snell, "Flight control system design with rate saturation", *J. Guidance, Control,
    and Dynamics* 20(1), 1997; the rate limit acts inside the lag's loop).  With the command constant over
    the period this equation is solved exactly (:func:`mpadrc.sim._loop._drive`): a ramp of slope ``R``
    while ``w_a |o - tau| > R``, then the lag's exponential; without a rate limit it is the zero-order-hold
    equivalent ``tau[k+1] = e^(-w_a Ts) tau[k] + (1 - e^(-w_a Ts)) o`` (Astrom & Wittenmark,
    *Computer-Controlled Systems*, 3rd ed., Sec. 2.3).  The plant's RK4 stages read this exact torque at
    their times; a plant's exact transition is then not used (the torque is not constant over the period),
    so a linear plant with a drive is integrated by RK4 with ``substeps`` steps.  The delay is a whole
    number of periods (a fraction of a period is not modelled).  ``tau`` in the result is the torque at
    ``t_k`` (the drive's state, or the held command without a drive).
    """
    Ts = _v.positive(Ts, "Ts")
    duration = _v.positive(duration, "duration")
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise InputError(f"substeps must be an int >= 1, got {substeps!r}")
    if actuator is not None and not isinstance(actuator, Actuator):
        raise InputError(f"actuator must be an Actuator or None, got {type(actuator).__name__}")
    n_steps = int(round(duration / Ts))
    if n_steps < 1:
        raise InputError(f"duration {duration} is shorter than one period Ts={Ts}")
    if n_steps > MAX_PERIODS:
        raise InputError(f"duration/Ts = {duration:g}/{Ts:g} is {n_steps:.3g} periods, more than {MAX_PERIODS:.0e}")
    substeps = int(substeps)
    if method not in ("zoh", "euler"):
        raise InputError(f"method must be 'zoh' or 'euler', got {method!r}")
    if isinstance(controller, DiscreteController):
        if not math.isclose(controller.Ts, Ts, rel_tol=1e-12):
            raise InputError(f"controller was discretized at Ts={controller.Ts}, not Ts={Ts}")
        ctrl = controller.continuous
    elif isinstance(controller, LinearController):
        ctrl = controller
    else:
        raise InputError(f"controller must be a LinearController, got {type(controller).__name__}")
    prep = _prepare(plant, ctrl, feedforward_plant)
    n = prep.n
    if ctrl.n != n:
        raise InputError(f"controller has {ctrl.n} axes, plant has {n}")
    tau_max = np.full(n, np.inf) if actuator is None else actuator.limits(n)
    q = _initial(q0, n, "q0")
    qd = _initial(qd0, n, "qd0")
    _check_start(prep, q, qd)
    loop_el = _loop_elements(actuator, sensor, n, tau_max)
    order = ctrl.n_states + 5 * n
    if order > MAX_DENSE_ORDER:
        raise InputError(
            f"plant: n = {n} axes with the {ctrl.name} controller ({ctrl.n_states} states) make its discretization "
            f"the exponential of a {order} x {order} matrix (~{order**2 * 8 / 2**20:.3g} MB a copy, ~"
            f"{9.0 * (order / 2000) ** 3:.3g} s at 9 s for 2000), over the cap {MAX_DENSE_ORDER}; use a smaller plant"
        )
    uses_rk4 = prep.kernel.transition is None or loop_el.use_drive  # as the loop below decides
    if uses_rk4:
        check_integration(n_steps, substeps)
    n_out_est = int(ctrl.C.shape[0])
    period_work = loop_work(n, ctrl.n_states, n_out_est, substeps, not uses_rk4)
    _check_work(n_steps, period_work, n, substeps)
    if record_every is None:
        record_every = max(1, math.ceil(n_steps / DEFAULT_RECORD_SAMPLES))
    elif isinstance(record_every, bool) or not isinstance(record_every, (int, np.integer)) or record_every < 1:
        raise InputError(f"record_every must be an int >= 1, got {record_every!r}")
    record_every = int(record_every)
    _check_record((n_steps - 1) // record_every + 1, 6 * n + max(n_out_est - n, 1) + n + 1, "record_every")
    # every argument is checked before discretizing, so a bad one is reported alone (no sampling warning first)
    dctrl = controller if isinstance(controller, DiscreteController) else controller.discretize(Ts, method)
    q_bound = _per_axis(q_bound, n, "q_bound")
    qd_bound = _per_axis(qd_bound, n, "qd_bound")
    ref_kind, ref_params = _reference_spec(reference, n, duration + Ts, Ts)
    wind_kind, wind_params = _wind_spec(wind, prep.n_wind, prep.label)
    transient_s = default_transient(duration) if transient_s is None else float(transient_s)
    if not math.isfinite(transient_s) or not 0.0 <= transient_s < duration:
        raise InputError(f"transient_s must be in [0, duration), got {transient_s}")
    noise_cutoff_hz = _v.positive(noise_cutoff_hz, "noise_cutoff_hz")
    if noise is not None and not isinstance(noise, WhiteNoise):
        raise InputError(f"noise must be a WhiteNoise or None, got {type(noise).__name__}")
    std = noise.std_for(n) if noise is not None else None

    # Controller matrices as CSR rows acting on [x_c ; w].
    m_ptr, m_idx, m_val = _loop.csr(np.hstack([dctrl.Ad, dctrl.Bd]))
    o_ptr, o_idx, o_val = _loop.csr(np.hstack([ctrl.C, ctrl.D]))
    n_out = ctrl.C.shape[0]
    clamp_lim = _clamp_limits(ctrl, tau_max)
    use_tr, Phi, Gam, GamG = _transition(prep.kernel, n, Ts)
    if loop_el.use_drive:
        use_tr = False  # the torque varies over the period: the plant's RK4 reads it at every stage

    xc = np.zeros(ctrl.n_states)
    u_prev = np.zeros(n)
    n_rec = (n_steps - 1) // record_every + 1
    rec_t = np.zeros(n_rec)
    rec = {k: np.zeros((n_rec, n)) for k in ("q", "qd", "r", "rd", "tau", "cmd")}
    rec_sig = np.zeros((n_rec, max(n_out - n, 1)))
    rec_out = np.zeros((n_rec, n) if loop_el.use_ext else (1, 1))
    tv = np.zeros(n)
    counters = np.zeros(4, dtype=np.int64)
    transient_k = int(math.ceil(transient_s / Ts - 1e-9))
    rng = np.random.default_rng(noise.seed) if noise is not None else None

    loops = _loops(prep)
    t_wall = time.perf_counter()
    compile_s = 0.0
    k0 = 0
    chunk = _first_chunk(period_work)
    while k0 < n_steps and counters[2] == 0:
        m = min(chunk, n_steps - k0)
        w = rng.standard_normal((m, n)) * std if rng is not None and std is not None else np.zeros((m, n))
        tc = time.perf_counter()
        loops.run_sampled(
            k0,
            m,
            Ts,
            int(substeps),
            q,
            qd,
            xc,
            u_prev,
            prep.prm,
            prep.ff_prm,
            prep.n_wind,
            use_tr,
            Phi,
            Gam,
            GamG,
            wind_kind,
            wind_params,
            ref_kind,
            ref_params,
            w,
            m_ptr,
            m_idx,
            m_val,
            o_ptr,
            o_idx,
            o_val,
            n_out,
            clamp_lim,
            tau_max,
            prep.use_ff,
            record_every,
            0,
            transient_k,
            q_bound,
            qd_bound,
            rec_t,
            rec["q"],
            rec["qd"],
            rec["r"],
            rec["rd"],
            rec["tau"],
            rec["cmd"],
            rec_sig,
            tv,
            counters,
            loop_el.use_ext,
            loop_el.use_drive,
            loop_el.delays,
            loop_el.dbuf,
            loop_el.drive_w,
            loop_el.drive_rate,
            loop_el.drive_tau,
            loop_el.enc_res,
            loop_el.out_res,
            tau_max,
            rec_out,
        )
        took = time.perf_counter() - tc
        if k0 == 0:
            compile_s = took  # includes first-call compile / cache load: not a measure of the chunk's length
        elif m == chunk:
            chunk = _next_chunk(chunk, took)
        k0 += m
        if progress is not None:
            progress(int(counters[3]), n_steps)
    wall = time.perf_counter() - t_wall

    steps = int(counters[3])
    m = int(counters[0])
    code = int(counters[2])
    sig_names = ctrl.output_names[n:]
    signals: dict[str, np.ndarray] = {}
    for start in range(0, len(sig_names), n):
        key = sig_names[start].split("[")[0]
        signals[key] = rec_sig[:m, start : start + n]
    signals["tau_cmd"] = rec["cmd"][:m]
    if loop_el.use_ext:
        signals["tau_out"] = rec_out[:m]
    t_end = steps * Ts
    metrics = compute_metrics(
        t=rec_t[:m],
        error=rec["q"][:m] - rec["r"][:m],
        tau=rec["tau"][:m],
        transient_s=transient_s,
        noise_cutoff_hz=noise_cutoff_hz,
        tv_sum=tv,
        tv_time=max(t_end - transient_k * Ts, 0.0),
        saturated_periods=int(counters[1]),
        periods=steps,
        divergence_code=code,
        divergence_time=t_end if code else None,
        divergence_reason=_loop.DIVERGENCE_REASONS[code],
    )
    axes = axis_names_of(plant, n)
    tau_meta: Any = (
        None if actuator is None else (float(tau_max[0]) if np.all(tau_max == tau_max[0]) else tau_max.tolist())
    )
    info: dict[str, Any] = {
        "controller": ctrl.name,
        "controller_notes": ctrl.notes,
        "plant": prep.label,
        "plant_name": _plant_identity(plant)["name"],
        "plant_params": _plant_identity(plant)["params"],
        "axis_names": list(axes),
        "axis_units": list(plant_units(plant, n)),
        "compiled": prep.compiled,
        "Ts": Ts,
        "duration": duration,
        "method": dctrl.method,
        "substeps": int(substeps),
        "steps": steps,
        "record_every": record_every,
        "tau_max": tau_meta,
        "seed": None if noise is None else noise.seed,
        "noise_std": None if std is None else std.tolist(),  # std is None exactly when noise is
        "feedforward": prep.ff_info,
        "feedforward_params": None if prep.ff_info is None else prep.ff_info["params"],
        "wall_s": wall,
        "compile_s": compile_s,
    }
    if loop_el.use_ext:
        info["actuator"] = {} if actuator is None else actuator.loop_elements()
        info["sensor_resolution"] = None if sensor is None or not sensor.active else loop_el.enc_res.tolist()
        info["integration"] = "exact transition" if use_tr else f"RK4, {int(substeps)} substep(s)"
    info.update(meta or {})
    return SimulationResult(
        t=rec_t[:m],
        q=rec["q"][:m],
        qd=rec["qd"][:m],
        q_ref=rec["r"][:m],
        qd_ref=rec["rd"][:m],
        tau=rec["tau"][:m],
        signals=signals,
        metrics=metrics,
        meta=info,
        axis_names=axes,
    )


@dataclass(frozen=True, eq=False)
class ContinuousRun:
    """A continuous-time closed-loop run: ``t``, ``q``, ``qd``, controller states ``xc``."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    xc: np.ndarray


def _continuous_windup(ctrl: LinearController) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` of the continuous realization with the back-calculation term folded in (rate ``windup_rate``
    per tracked state: ``x_j' += rate (u_applied_a - u_a)``, ``u = C[:n] x + D[:n] w``); unchanged without it."""
    A, B = np.array(ctrl.A, dtype=float), np.array(ctrl.B, dtype=float)
    if not ctrl.windup_tracking:
        return A, B
    K = np.zeros((ctrl.n_states, ctrl.n))
    for j, a in ctrl.windup_tracking:
        K[j, a] = ctrl.windup_rate
    return ctrl.fold_windup(A, B, K)  # the same folding as discretize's, with the continuous rate


def simulate_continuous(
    plant: Any,
    controller: LinearController,
    reference: Any = None,
    *,
    h: float,
    duration: float,
    actuator: Actuator | None = None,
    wind: Any = None,
    feedforward_plant: Any = None,
    q0: Any = None,
    qd0: Any = None,
    record_every: int = 1,
) -> ContinuousRun:
    """Integrate the continuous closed loop ``[q, q', x_c]`` by classical RK4 with step ``h``.

    The controller is its continuous realization (no sampling, no noise);
    the torque ``sat(C x_c + D w + feed-forward)`` is evaluated at every RK4
    stage, and the anti-windup clamp of ``controller.clamp_states`` is
    applied after every step, as in the sampled loop.  The back-calculation
    rule of ``controller.windup_tracking`` enters as its continuous form,
    ``x_j' += windup_rate (u_applied_a - u_a)`` with ``u = C x_c + D w`` the
    unsaturated output (Astrom & Hagglund, *Advanced PID Control*, ISA 2006,
    Sec. 6.5; :meth:`~mpadrc.controllers.realization.LinearController.windup_gain`
    is its exact one-period ZOH integral ``1 - e^(-rate Ts)``, which tends to
    ``rate Ts`` as ``Ts -> 0``): folded into the realization's matrices,
    ``A - K C_u``, ``B - K D_u``, ``+K`` on the ``u_applied`` columns, as
    :meth:`~mpadrc.controllers.realization.LinearController.discretize` folds
    the sampled gain.  Used to validate the
    engine against ``scipy.integrate.solve_ivp`` and to show RK4's
    fourth-order convergence.  A plant's exact transition is not used here.

    Parameters
    ----------
    plant, controller, reference, duration, actuator, wind, feedforward_plant, q0, qd0
        As in :func:`simulate` (``controller`` a continuous :class:`LinearController`).
    h : float
        The RK4 step, s.
    record_every : int
        Record one step in ``record_every``.
    """
    h = _v.positive(h, "h")
    duration = _v.positive(duration, "duration")
    if not isinstance(controller, LinearController):
        raise InputError("simulate_continuous needs a continuous LinearController")
    if actuator is not None and actuator.has_loop_elements:
        raise InputError(
            "simulate_continuous: the continuous loop has the actuator's saturation only "
            f"(no delay, quantisation or drive): got {actuator.loop_elements()}"
        )
    prep = _prepare(plant, controller, feedforward_plant)
    n = prep.n
    if controller.n != n:
        raise InputError(f"controller has {controller.n} axes, plant has {n}")
    tau_max = np.full(n, np.inf) if actuator is None else actuator.limits(n)
    n_steps = int(round(duration / h))
    if n_steps < 1:
        raise InputError(f"duration {duration} is shorter than one step h={h}")
    check_integration(n_steps, 1, where="h")
    _check_work(n_steps, loop_work(n, controller.n_states, controller.C.shape[0], 1, False), n, 1)
    if isinstance(record_every, bool) or not isinstance(record_every, (int, np.integer)) or record_every < 1:
        raise InputError(f"record_every must be an int >= 1, got {record_every!r}")
    _check_record(n_steps // int(record_every) + 1, 2 * n + controller.n_states + 1, "record_every")
    ref_kind, ref_params = _reference_spec(reference, n, duration + h, h)
    wind_kind, wind_params = _wind_spec(wind, prep.n_wind, prep.label)
    a_ptr, a_idx, a_val = _loop.csr(np.hstack(_continuous_windup(controller)))
    o_ptr, o_idx, o_val = _loop.csr(np.hstack([controller.C, controller.D]))
    clamp_lim = _clamp_limits(controller, tau_max)
    q = _initial(q0, n, "q0")
    qd = _initial(qd0, n, "qd0")
    _check_start(prep, q, qd)
    xc = np.zeros(controller.n_states)
    n_rec = n_steps // record_every + 1
    rec_t = np.zeros(n_rec)
    rec_q = np.zeros((n_rec, n))
    rec_qd = np.zeros((n_rec, n))
    rec_xc = np.zeros((n_rec, controller.n_states))
    loops = _loops(prep)
    m = 0
    k0 = 0
    chunk = _first_chunk(loop_work(n, controller.n_states, controller.C.shape[0], 1, False))
    while k0 < n_steps:
        k1 = min(n_steps, k0 + chunk)
        tc = time.perf_counter()
        m = loops.run_continuous(
            k0,
            k1,
            m,
            n_steps,
            h,
            q,
            qd,
            xc,
            prep.prm,
            prep.ff_prm,
            prep.n_wind,
            wind_kind,
            wind_params,
            ref_kind,
            ref_params,
            a_ptr,
            a_idx,
            a_val,
            o_ptr,
            o_idx,
            o_val,
            tau_max,
            prep.use_ff,
            clamp_lim,
            int(record_every),
            rec_t,
            rec_q,
            rec_qd,
            rec_xc,
        )
        if k0 > 0 and k1 - k0 == chunk:
            chunk = _next_chunk(chunk, time.perf_counter() - tc)
        k0 = k1
    return ContinuousRun(t=rec_t[:m], q=rec_q[:m], qd=rec_qd[:m], xc=rec_xc[:m])
