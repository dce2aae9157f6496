"""The engine on plants of any n, against fixed-step loops written here from discretize(Ts) and the equations."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from numba import njit

import mpadrc
from mpadrc.controllers import Actuator, augmented_pd, ladrc, mp_adrc
from mpadrc.errors import InputError
from mpadrc.plants.protocol import PlantKernel
from mpadrc.sim import _compile
from mpadrc.sim.engine import simulate
from mpadrc.sim.references import ConstantReference, SinusoidReference
from mpadrc.sim.signals import ConstantWind, WhiteNoise
from mpadrc_gouvea2023.plant import WingModel

DATA = Path(__file__).parent / "data"


# ------------------------------------------------------------------ plants written here (contract kernels)
@njit
def _pendulum_accel(q, qd, tau, t, wind, prm, out):
    m, length, g, b = prm[0], prm[1], prm[2], prm[3]
    out[0] = (tau[0] - m * g * length * math.sin(q[0]) - b * qd[0]) / (m * length * length)
    return 0


@njit
def _pendulum_ct(q, qd, qdd, t, prm, out):
    m, length, g, b = prm[0], prm[1], prm[2], prm[3]
    out[0] = m * length * length * qdd[0] + b * qd[0] + m * g * length * math.sin(q[0])


@njit
def _arm_terms(q, qd, prm, M, f):
    """Two-link planar arm with point masses at the link ends (Spong, Robot Modeling and Control, Sec. 7.4)."""
    m1, m2, l1, l2, g = prm[0], prm[1], prm[2], prm[3], prm[4]
    c2 = math.cos(q[1])
    s2 = math.sin(q[1])
    M[0, 0] = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2
    M[0, 1] = m2 * l2 * l2 + m2 * l1 * l2 * c2
    M[1, 0] = M[0, 1]
    M[1, 1] = m2 * l2 * l2
    h = m2 * l1 * l2 * s2
    f[0] = (
        -h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1])
        + (m1 + m2) * g * l1 * math.cos(q[0])
        + m2 * g * l2 * math.cos(q[0] + q[1])
    )
    f[1] = h * qd[0] * qd[0] + m2 * g * l2 * math.cos(q[0] + q[1])


@njit
def _arm_accel(q, qd, tau, t, wind, prm, out):
    M = np.empty((2, 2))
    f = np.empty(2)
    _arm_terms(q, qd, prm, M, f)
    r0 = tau[0] - f[0]
    r1 = tau[1] - f[1]
    det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    if det == 0.0:
        return 3
    out[0] = (M[1, 1] * r0 - M[0, 1] * r1) / det
    out[1] = (M[0, 0] * r1 - M[1, 0] * r0) / det
    return 0


@njit
def _arm_ct(q, qd, qdd, t, prm, out):
    M = np.empty((2, 2))
    f = np.empty(2)
    _arm_terms(q, qd, prm, M, f)
    out[0] = M[0, 0] * qdd[0] + M[0, 1] * qdd[1] + f[0]
    out[1] = M[1, 0] * qdd[0] + M[1, 1] * qdd[1] + f[1]


class KernelPlant:
    """A minimal plant of the protocol around two kernel functions (compiled or plain Python)."""

    def __init__(self, name, n, accel, ct, prm, axis_names, compiled=True, params_name=None):
        self.name, self.n, self.axis_names, self.params_name = name, n, axis_names, params_name
        self._accel, self._ct, self.prm, self.compiled = accel, ct, np.asarray(prm, float), compiled

    def acceleration(self, q, qd, tau, t=0.0):
        out = np.zeros(self.n)
        fn = getattr(self._accel, "py_func", self._accel)
        fn(np.asarray(q, float), np.asarray(qd, float), np.asarray(tau, float), t, np.zeros(0), self.prm, out)
        return out

    def computed_torque(self, q, qd, qdd):
        out = np.zeros(self.n)
        fn = getattr(self._ct, "py_func", self._ct)
        fn(np.asarray(q, float), np.asarray(qd, float), np.asarray(qdd, float), 0.0, self.prm, out)
        return out

    def kernel(self):
        if self.compiled:
            accel, ct = self._accel, self._ct
        else:
            accel, ct = self._accel.py_func, self._ct.py_func
        return PlantKernel(
            accel=accel,
            computed_torque=ct,
            prm=self.prm,
            n=self.n,
            n_wind=0,
            compiled=self.compiled,
            label=f"{self.name} (test)",
        )


def pendulum(compiled=True, m=1.0):
    return KernelPlant("pendulum", 1, _pendulum_accel, _pendulum_ct, [m, 0.5, 9.81, 0.1], ("theta",), compiled)


def arm(m1=1.0, m2=0.8, params_name="test-nominal"):
    return KernelPlant(
        "two-link-arm", 2, _arm_accel, _arm_ct, [m1, m2, 0.5, 0.4, 9.81], ("shoulder", "elbow"), params_name=params_name
    )


# ------------------------------------------------------------------ the loop written from its definition
def reference_loop(plant, dctrl, Ts, n_steps, ref, q0, qd0, tau_max, *, substeps=1, ff_plant=None):
    """The sampled loop of docs/simulation.md, written out: u = C x + D w; saturate; x+ = Ad x + Bd w_applied;
    clamp; the plant by classical RK4 over the held torque (``plant.acceleration``); state recorded at t_k."""
    c = dctrl.continuous
    n = c.n
    x = np.zeros(c.n_states)
    q, qd = np.array(q0, float), np.array(qd0, float)
    clamp = list(c.clamp_states)
    lim = np.broadcast_to(np.asarray(tau_max, float), (n,))
    rec_q, rec_tau = [], []
    h = Ts / substeps
    for k in range(n_steps):
        t = k * Ts
        sig = ref.evaluate([t], n)
        r, rd, rdd = sig.r[0], sig.r_dot[0], sig.r_ddot[0]
        w = np.concatenate([q, r, rd, rdd, np.zeros(n)])
        u = (c.C @ x + c.D @ w)[:n]
        if ff_plant is not None:
            u = u + ff_plant.computed_torque(r, rd, rdd)
        ua = np.clip(u, -lim, lim)
        w[4 * n :] = ua
        rec_q.append(q.copy())
        rec_tau.append(ua.copy())
        x = dctrl.Ad @ x + dctrl.Bd @ w
        for j, s in enumerate(sorted(clamp)):
            x[s] = min(max(x[s], -lim[j % n]), lim[j % n])
        for s in range(substeps):

            def f(qq, vv, ua=ua, ts=t + s * h):
                return vv, plant.acceleration(qq, vv, ua, ts)

            k1 = f(q, qd)
            k2 = f(q + 0.5 * h * k1[0], qd + 0.5 * h * k1[1])
            k3 = f(q + 0.5 * h * k2[0], qd + 0.5 * h * k2[1])
            k4 = f(q + h * k3[0], qd + h * k3[1])
            q = q + h / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            qd = qd + h / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return np.array(rec_q), np.array(rec_tau)


def _assert_roundoff(res, want_q, want_tau):
    scale_q = max(1.0, float(np.max(np.abs(want_q))))
    scale_t = max(1.0, float(np.max(np.abs(want_tau))))
    np.testing.assert_allclose(res.q, want_q, rtol=0, atol=1e-11 * scale_q)
    np.testing.assert_allclose(res.tau, want_tau, rtol=0, atol=1e-9 * scale_t)


def _mechanical():
    try:
        return mpadrc.MechanicalPlant
    except (AttributeError, ImportError):
        return None


# ------------------------------------------------------------------ n = 1
def _symbolic_pendulum():
    MP = _mechanical()
    if MP is None:
        pytest.skip("MechanicalPlant (plants branch) not merged yet")
    import sympy as sp

    th = sp.Symbol("theta")
    m, length, g = sp.symbols("m l g", positive=True)
    return MP.from_symbolic(
        [th],
        sp.Matrix([[m * length**2]]),
        m * g * length * (1 - sp.cos(th)),
        params={m: 1.0, length: 0.5, g: 9.81},
        name="pendulum",
        axis_names=("theta",),
    )


@pytest.mark.parametrize("make", [pendulum, _symbolic_pendulum], ids=["kernel", "from_symbolic"])
def test_pendulum_matches_the_loop_written_out(make):
    """n = 1, saturating (tau_max below the 2.4 N m hold torque of the transient), MP-ADRC with its clamp."""
    plant = make()
    Ts, n_steps = 2e-4, 2500
    ctrl = mp_adrc(20.0, 400.0, [0.5])
    ref = ConstantReference(0.5)
    res = simulate(
        plant,
        ctrl,
        ref,
        Ts=Ts,
        duration=n_steps * Ts,
        actuator=Actuator(2.0),
        q0=[0.1],
        qd0=[0.0],
        record_every=1,
        transient_s=0.0,
    )
    want_q, want_tau = reference_loop(plant, ctrl.discretize(Ts), Ts, n_steps, ref, [0.1], [0.0], 2.0)
    assert res.metrics.saturation_fraction > 0.01  # the test exercises saturation and the clamp
    assert res.q.shape == (n_steps, 1) and res.axis_names == ("theta",)
    _assert_roundoff(res, want_q, want_tau)


# ------------------------------------------------------------------ n = 2
def _functions_arm(m1=1.0, m2=0.8):
    MP = _mechanical()
    if MP is None:
        pytest.skip("MechanicalPlant (plants branch) not merged yet")
    l1, l2, g = 0.5, 0.4, 9.81

    def inertia(q):
        c2 = np.cos(q[1])
        m12 = m2 * l2 * l2 + m2 * l1 * l2 * c2
        return np.array([[(m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2 * m2 * l1 * l2 * c2, m12], [m12, m2 * l2 * l2]])

    def coriolis(q, qd):
        h = -m2 * l1 * l2 * np.sin(q[1])
        return np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])

    def gravity(q):
        return np.array(
            [(m1 + m2) * g * l1 * np.cos(q[0]) + m2 * g * l2 * np.cos(q[0] + q[1]), m2 * g * l2 * np.cos(q[0] + q[1])]
        )

    return MP.from_functions(
        2, inertia=inertia, coriolis=coriolis, gravity=gravity, name="two-link-arm", axis_names=("shoulder", "elbow")
    )


@pytest.mark.parametrize("make", [arm, _functions_arm], ids=["kernel", "from_functions"])
def test_arm_with_nominal_feedforward_matches_the_loop_written_out(make):
    """n = 2, the PD's computed torque from a *different* (nominal) model, RK4 with 2 substeps."""
    plant = make(m1=1.2, m2=0.9)
    nominal = make()
    Ts, n_steps = 2e-4, 1000
    ctrl = augmented_pd([400.0, 300.0], [40.0, 30.0], 5e-3)
    ref = SinusoidReference((0.3, 0.2), (1.0, 1.5), (0.0, 0.5), (0.2, -0.1))
    res = simulate(
        plant,
        ctrl,
        ref,
        Ts=Ts,
        duration=n_steps * Ts,
        actuator=Actuator([40.0, 20.0]),
        feedforward_plant=nominal,
        substeps=2,
        record_every=1,
    )
    want_q, want_tau = reference_loop(
        plant, ctrl.discretize(Ts), Ts, n_steps, ref, [0, 0], [0, 0], [40.0, 20.0], substeps=2, ff_plant=nominal
    )
    _assert_roundoff(res, want_q, want_tau)
    assert res.meta["feedforward"]["own_model"] is False
    assert res.axis_names == ("shoulder", "elbow") and "q[elbow]" in res.columns()
    # the exact-model PD (default) is a different run: the feed-forward model matters
    own = simulate(plant, ctrl, ref, Ts=Ts, duration=n_steps * Ts, actuator=Actuator([40.0, 20.0]), substeps=2)
    assert own.meta["feedforward"]["own_model"] is True
    assert np.max(np.abs(own.q - res.q)) > 1e-6


# ------------------------------------------------------------------ n = 6
def test_six_axis_linear_plant_simulates_and_settles():
    rng = np.random.default_rng(6)
    n = 6
    B = np.diag(rng.uniform(1.0, 3.0, n)) + 0.1 * rng.standard_normal((n, n))
    A0 = np.diag(rng.uniform(0.0, 4.0, n))
    A1 = np.diag(rng.uniform(0.1, 1.0, n))
    plant = mpadrc.LinearPlant(A1=A1, A0=A0, B=B)
    target = np.linspace(-0.3, 0.3, n)
    ctrl = ladrc(B, 400.0, omega_c=20.0)
    res = simulate(
        plant,
        ctrl,
        ConstantReference(target),
        Ts=1e-4,
        duration=1.0,
        actuator=Actuator(50.0),
        noise=WhiteNoise(1e-6, seed=2),
        q_bound=np.full(n, 5.0),
    )
    assert res.q.shape[1] == n and not res.diverged
    # a double pole at -20 rad/s: after 1 s the step error is below (1 + 20 t) e^{-20 t} ~ 4e-8 of it, noise aside
    np.testing.assert_allclose(res.q[-1], target, atol=1e-4)
    assert res.axis_names == tuple(plant.axis_names) and len(res.axis_names) == n


# ------------------------------------------------------------------ Python fallback, boundary checks, cache
def test_python_fallback_runs_the_same_loop():
    Ts, n_steps = 2e-4, 300
    ctrl = mp_adrc(20.0, 400.0, [0.5])
    kw = dict(Ts=Ts, duration=n_steps * Ts, actuator=Actuator(2.0), q0=[0.1], record_every=1)
    fast = simulate(pendulum(True), ctrl, ConstantReference(0.5), **kw)
    slow = simulate(pendulum(False), ctrl, ConstantReference(0.5), **kw)
    assert fast.meta["compiled"] and not slow.meta["compiled"]
    np.testing.assert_allclose(slow.q, fast.q, rtol=0, atol=1e-13)
    np.testing.assert_allclose(slow.tau, fast.tau, rtol=0, atol=1e-11)


def test_wind_is_refused_by_a_plant_without_aerodynamics():
    with pytest.raises(InputError, match="no aerodynamics"):
        simulate(pendulum(), mp_adrc(20.0, 400.0, [0.5]), Ts=1e-4, duration=0.01, wind=ConstantWind((1.0, 0, 0)))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(actuator=Actuator([1.0, 2.0, 3.0])), "tau_max has 3 entries, the plant has 2"),
        (dict(noise=WhiteNoise((1e-3, 1e-3, 1e-3))), "std has 3 entries"),
        (dict(q0=[0.0]), "q0 must be 2"),
        (dict(q_bound=[1.0, 2.0, 3.0]), "q_bound"),
        (dict(reference=ConstantReference((0.1, 0.2, 0.3))), "ConstantReference has 3 axes"),
        (dict(feedforward_plant=pendulum()), "feedforward_plant has 1 axes"),
    ],
)
def test_n_vectors_are_checked_against_the_plant(kwargs, match):
    ctrl = augmented_pd([1.0, 1.0], [0.1, 0.1], 1e-3)
    with pytest.raises(InputError, match=match):
        simulate(arm(), ctrl, kwargs.pop("reference", None), Ts=1e-4, duration=1e-3, **kwargs)


def test_a_controller_of_another_n_is_refused():
    with pytest.raises(InputError, match="controller has 3 axes, plant has 2"):
        simulate(arm(), mp_adrc(20.0, 400.0, 0.5, n=3), Ts=1e-4, duration=1e-3)


def test_loop_module_is_keyed_by_kernel_code_across_processes():
    """The generated module's key depends on the kernel's code only, so another process finds the same file."""
    kern = mpadrc.LinearPlant(A1=np.eye(2), A0=np.eye(2), B=np.eye(2)).kernel()
    key = _compile.code_fingerprint(kern.accel, kern.computed_torque)
    code = (
        "import numpy as np, mpadrc; from mpadrc.sim import _compile;"
        "k = mpadrc.LinearPlant(A1=3*np.eye(4), A0=np.eye(4), B=2*np.eye(4)).kernel();"
        "print(_compile.code_fingerprint(k.accel, k.computed_torque))"
    )
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert other == key  # other parameters and n: same code, same compiled loop
    assert key != _compile.code_fingerprint(_pendulum_accel, _pendulum_ct)
    simulate(
        mpadrc.LinearPlant(A1=np.eye(2), A0=np.eye(2), B=np.eye(2)),
        mp_adrc(20.0, 400.0, [1.0, 1.0]),
        Ts=1e-4,
        duration=2e-4,
    )
    assert (_compile.cache_dir() / f"mpadrc_loop_{key}.py").exists()


# ------------------------------------------------------------------ the wing against main's engine
def _wing_cases():
    """Each case as ``(plant, controller, reference, keywords of simulate)``, run by :func:`_run`."""
    from mpadrc.sim.references import CallableReference
    from mpadrc.sim.signals import GustyWind, OneMinusCosineGust, TurbulentWind
    from mpadrc_gouvea2023.plant import default_flapping

    w1 = WingModel.from_set("gouvea2023-sim1")
    w2 = WingModel.from_set("gouvea2023-sim2", variant="appendix-a")
    ref = default_flapping()
    r0 = ref.evaluate(np.array([0.0]))
    A = Actuator(30.0)
    Bh = np.linalg.inv(w2.inertia(np.zeros(3)))
    cref = CallableReference(lambda t: np.stack([0.1 * np.sin(3 * t), 0.2 * np.sin(5 * t), 0.05 * t], axis=1))
    return {
        "A": (
            w1,
            mp_adrc(80.0, 3e4, [7.4, 7.1, 0.29], anti_windup="clamp"),
            ref,
            dict(
                wind=ConstantWind((2.0, 0.0, 0.0)),
                noise=WhiteNoise(1e-5, seed=1),
                Ts=1e-6,
                duration=0.004,
                q0=r0.r[0],
                qd0=r0.r_dot[0],
                actuator=A,
                record_every=20,
            ),
        ),
        "B": (
            w2,
            ladrc(Bh, 3000.0, omega_c=50.0),
            ref,
            dict(
                wind=GustyWind(seed=2),
                noise=WhiteNoise((1e-4, 2e-4, 5e-5), seed=4),
                Ts=1e-5,
                duration=0.05,
                substeps=3,
                actuator=A,
                record_every=10,
            ),
        ),
        "C": (
            w1,
            augmented_pd(4096.0, 89.6, 1e-3, n=3),
            ref,
            dict(
                wind=OneMinusCosineGust((1.0, 0.5, -0.5), 0.01, 0.02),
                Ts=1e-5,
                duration=0.05,
                actuator=A,
                record_every=7,
            ),
        ),
        "D": (
            w1,
            mp_adrc(80.0, 3e4, 5000.0, n=3, anti_windup="clamp"),
            ref,
            dict(Ts=1e-6, duration=0.003, actuator=A, record_every=10),
        ),
        "H": (
            w1,
            mp_adrc(50.0, 1e4, [7.4, 7.1, 0.29], anti_windup="clamp"),
            cref,
            dict(
                wind=TurbulentWind(0.5, 0.2, mean_m_s=(1.0, 0.0, 0.0), duration_s=1.0, seed=3),
                Ts=2e-5,
                duration=0.04,
                method="euler",
                actuator=A,
                record_every=10,
            ),
        ),
    }


def _generic3():
    A1 = np.array([[2.0, 0.3, 0.0], [0.1, 1.5, 0.2], [0.0, 0.4, 1.0]])
    A0 = np.array([[9.0, 1.0, 0.0], [0.5, 4.0, 0.3], [0.0, 0.2, 6.0]])
    B = np.array([[1300.0, 50.0, -20.0], [40.0, 1400.0, 30.0], [-10.0, 30.0, 1100.0]])
    return mpadrc.LinearPlant(A1=A1, A0=A0, B=B, G=[0.5, -0.2, 0.1])


def _linear_cases():
    return {
        "E": (
            _generic3(),
            mp_adrc(20.0, 3000.0, np.diag([0.05, 0.04, 0.03]), anti_windup="clamp"),
            SinusoidReference((0.1, 0.05, 0.08), (2.0, 3.0, 5.0), (0.0, 1.0, 2.0), (0.0, 0.01, -0.02)),
            dict(noise=WhiteNoise(1e-4, seed=9), Ts=2e-5, duration=0.1, actuator=Actuator(5.0), record_every=10),
        ),
        "F": (
            _generic3(),
            augmented_pd(40.0, 0.9, 1e-3, n=3),
            ConstantReference((0.1, -0.05, 0.02)),
            dict(
                Ts=2e-5,
                duration=0.05,
                actuator=Actuator(50.0),
                q0=[0.01, 0.0, 0.0],
                qd0=[0.0, 0.1, 0.0],
                record_every=5,
            ),
        ),
    }


#: Cases reproduced to 1e-12 under every BLAS kernel tried (C and H bitwise, F to 4.3e-14): the old tight check.
#: C is a PD saturating at +-30 N m: one changed rounding flips a saturation (a last-bit change of its matrices
#: moves q by 3e-2 rad), so no round-off bound means anything there; it is checked tightly or not at all.
_TIGHT_CASES = frozenset({"C", "F", "H"})
#: The tight check of the old comparison, kept wherever it is above the measured round-off bound.
_ATOL = 1e-12
#: The same for the metric rms_error, relative (it is of the order of 1e-5 rad).
_RTOL_METRIC = 1e-12
#: The multiple of the measured round-off envelope allowed (argued in roundoff_bound, not fitted).
_FACTOR = 10.0
#: Extra halvings j of the alternative evaluations exp(M) = exp(M / 2**j) ** (2**j).
_HALVINGS = (1, 2, 3)
#: Seeds of the realizations that move every nonzero entry of Ad, Bd by one ulp.
_SEEDS = (1, 2, 3)


def _run(spec, dctrl=None):
    """Simulate one case, with its controller replaced by the sampled ``dctrl`` when given."""
    plant, ctrl, ref, kw = spec
    return simulate(plant, ctrl if dctrl is None else dctrl, ref, **kw)


def _one_ulp_off(a, rng):
    """``a`` with every nonzero entry moved by one ulp, up or down at random."""
    a = np.asarray(a, float)
    return np.where(a == 0.0, 0.0, a + rng.choice([-1.0, 1.0], size=a.shape) * np.spacing(a))


def _expm_by_squaring(halvings):
    """``exp(M)`` evaluated as ``exp(M / 2**j)`` squared ``j`` times: the same matrix, other roundings."""
    expm = scipy.linalg.expm

    def alternative(M):
        E = expm(np.asarray(M) / 2.0**halvings)
        for _ in range(halvings):
            E = E @ E
        return E

    return alternative


def _series(res):
    """The recorded arrays of a run, by the key under which tests/sim/data stores them."""
    out = {key: np.asarray(getattr(res, key), float) for key in ("t", "q", "qd", "q_ref", "qd_ref", "tau")}
    out.update({f"signal:{key}": np.asarray(v, float) for key, v in res.signals.items()})
    out["rms_error"] = np.asarray(res.metrics.rms_error, float)
    return out


def roundoff_bound(spec, base, monkeypatch):
    """The measured round-off bound of a case, per key of :func:`_series`.

    Where the round-off comes from: the sampled matrices.  ``Ad, Bd`` (the controller's ZOH,
    ``scipy.linalg.expm``) and a linear plant's ``Phi, Gamma`` are products of BLAS kernels, which OpenBLAS
    picks by CPU; on the AMD EPYC where these runs disagreed with the recording by up to 1e-10, forcing
    ``OPENBLAS_CORETYPE=SkylakeX`` instead of the ``Haswell`` set there reproduces all seven recorded cases bitwise: the
    two kernels give ``Ad, Bd`` that differ in 4 to 39 entries per matrix, in the last bits of large entries and
    by many ulps of entries that are small by cancellation; the compiled loop itself rounds alike on both.

    What is measured: the case rerun with two families of equally valid last-bit changes of those matrices,
    (a) every ``scipy.linalg.expm`` of the run evaluated as ``exp(M / 2**j) ** (2**j)`` (``_HALVINGS``; the
    same exponential, other roundings; the largest change of each matrix was at least that of the other
    BLAS kernel on this machine), and (b) every nonzero entry of ``Ad, Bd`` moved by one ulp at random (``_SEEDS``; the
    smallest change of every entry, which (a) may leave untouched).  The envelope is the maximum over the six
    realizations and over the samples up to the current one (a scalar metric: over the realizations).

    The factor: a recording made with another kernel is one more draw of the same kind of rounding; the
    loop responds to it linearly to first order (a run's change scales with its matrices' change), so its response
    is of the size of the realizations'.  ``_FACTOR = 10`` allows a draw ten times the largest of six, which
    a roughly Gaussian response exceeds with negligible probability even when the six happen to be small;
    on this machine |today - recorded| stays below 1.13 times the envelope (E's qd; A 0.88, B 0.67, D 0.32),
    so the bound has a margin of about 9, and it stays below 1.13 under the OpenBLAS kernels Sandybridge,
    Nehalem, Prescott and SkylakeX (``OPENBLAS_CORETYPE``) as well.  The floor is 8 ulp of each column's
    scale (its largest magnitude over the run).
    """
    plant, ctrl, ref, kw = spec
    d = ctrl.discretize(kw["Ts"], kw.get("method", "zoh"))
    runs = []
    for j in _HALVINGS:
        with monkeypatch.context() as m:
            m.setattr(scipy.linalg, "expm", _expm_by_squaring(j))
            runs.append(_run(spec))
    for seed in _SEEDS:
        rng = np.random.default_rng(seed)
        runs.append(_run(spec, dataclasses.replace(d, Ad=_one_ulp_off(d.Ad, rng), Bd=_one_ulp_off(d.Bd, rng))))
    env = {key: np.zeros_like(value) for key, value in base.items()}
    for res in runs:
        for key, value in _series(res).items():
            env[key] = np.maximum(env[key], np.abs(value - base[key]))
    bound = {}
    for key, value in base.items():
        e = np.maximum.accumulate(env[key], axis=0) if env[key].ndim > 1 else env[key]
        scale = np.max(np.abs(value), axis=0) if value.ndim > 1 else np.max(np.abs(value))
        bound[key] = _FACTOR * e + 8.0 * np.spacing(scale)
    return bound


def _compare_with_main(case, spec, monkeypatch):
    """Runs recorded from the engine of main (fb7c7ed) before the any-n engine (tests/sim/data).

    MP-ADRC cases pin ``anti_windup="clamp"``, the rule those runs were recorded with (the default is now
    back-calculation, which changes saturated runs on purpose).

    The recording is reproduced only up to round-off that depends on the machine (the BLAS kernel of the
    discretization, :func:`roundoff_bound`), and a high-gain observer (omega0 up to 3e4 here) amplifies it
    over thousands of samples (A, B, D, E differ by up to 1e-10, 3.5e-10 relative, on an AMD EPYC).  There
    every element is compared with ``max(_ATOL, roundoff_bound)``, measured on the machine that runs the
    test; the cases of ``_TIGHT_CASES`` keep the tight ``_ATOL`` (``_RTOL_METRIC`` for rms_error).  A change
    of the engine's behaviour still fails, by factors of 3e3 and more over the bound: a relative change by
    1e-9 of the integration step, of the Ts of a discretization, or of the anti-windup clamp limits (the
    last in the clamping cases D and H).
    """
    ref = np.load(DATA / "engine_main_fb7c7ed.npz")
    res = _run(spec)
    want = json.loads(str(ref[f"{case}:metrics"]))
    assert want["diverged"] == res.metrics.diverged
    base = _series(res)
    recorded = {key: ref[f"{case}:{key}"] for key in base if key != "rms_error"}
    recorded["rms_error"] = np.asarray(want["rms_error"], float)
    if case in _TIGHT_CASES:
        bound = {key: np.zeros_like(value) for key, value in base.items()}
    else:
        bound = roundoff_bound(spec, base, monkeypatch)
    for key, value in base.items():
        tight = _RTOL_METRIC * np.abs(recorded[key]) if key == "rms_error" else _ATOL
        tol = np.maximum(tight, bound[key])
        err = np.abs(value - recorded[key])
        worst = np.unravel_index(np.argmax(err / tol), err.shape)
        assert np.all(err <= tol), (
            f"{case} {key}: |today - recorded| = {err[worst]:.3g} at {worst} exceeds "
            f"{tol[worst]:.3g} (the measured round-off bound is {bound[key][worst]:.3g})"
        )


@pytest.mark.parametrize("case", sorted(_linear_cases()))
def test_linear_runs_unchanged_from_main(case, monkeypatch):
    _compare_with_main(case, _linear_cases()[case], monkeypatch)


@pytest.mark.parametrize("case", ["A", "B", "C", "D", "H"])
def test_wing_runs_unchanged_from_main(case, monkeypatch):
    if not hasattr(WingModel, "kernel"):
        pytest.skip("the wing's contract kernel (plants branch) is not merged yet")
    _compare_with_main(case, _wing_cases()[case], monkeypatch)
