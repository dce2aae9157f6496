"""Compiled inner loops of the simulation engine (numba; private).

Two loops share the same plant and controller pieces:

* :func:`run_sampled` -- the sampled-data loop: the controller runs every
  ``Ts`` on ``y[k] = q(kTs) + w[k]``, its torque is held over the period, and
  the plant is integrated by fixed-step RK4 with ``substeps`` steps per
  period (the wing) or exactly (the linear plant of Eq. (21), whose ZOH
  transition matrices are precomputed).
* :func:`run_continuous` -- the continuous-time closed loop (controller
  ``A, B, C, D`` integrated together with the plant by RK4, no sampling, no
  noise), used to validate the engine against ``scipy.integrate.solve_ivp``.

The controller enters only through its matrices, stored as CSR rows of
``[Ad | Bd]`` and ``[C | D]`` acting on ``[x_c ; w]`` with
``w = [y, r, r_dot, r_ddot, u_applied]`` (docs/architecture.md), so the
code is written once for every controller.  Exact zeros are skipped; no
entry is dropped by a threshold.

Divergence codes returned: 0 running/finished, 1 non-finite state,
2 state bound exceeded, 3 singular wing inertia (|cos beta| < 1e-6).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mpadrc.plants import _wing_generated as gen
from mpadrc.plants.kernels import wing_acceleration
from mpadrc.sim.references import reference_kernel
from mpadrc.sim.signals import wind_kernel

PLANT_WING = 0
PLANT_LINEAR = 1

DIVERGENCE_REASONS = {
    0: "",
    1: "non-finite state",
    2: "state bound exceeded",
    3: "singular wing inertia (cos(beta) ~ 0)",
}


def csr(mat: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR (indptr, indices, data) of a dense matrix, keeping every nonzero."""
    mat = np.ascontiguousarray(mat, dtype=np.float64)
    indptr = np.zeros(mat.shape[0] + 1, dtype=np.int64)
    idx, val = [], []
    for i, row in enumerate(mat):
        nz = np.flatnonzero(row)
        idx.append(nz)
        val.append(row[nz])
        indptr[i + 1] = indptr[i] + nz.size
    indices = np.concatenate(idx).astype(np.int64) if idx else np.zeros(0, np.int64)
    data = np.concatenate(val) if val else np.zeros(0)
    return indptr, indices, data


@njit(cache=True, inline="always")
def _csr_row(indptr, indices, data, i, v):
    acc = 0.0
    for k in range(indptr[i], indptr[i + 1]):
        acc += data[k] * v[indices[k]]
    return acc


@njit(cache=True, inline="always")
def _accel(kind, q, qd, tau, wind, prm, gl_x, gl_w, variant, A1, A0, Bp, Gv, out):
    if kind == PLANT_WING:
        wing_acceleration(q, qd, tau, wind, prm, gl_x, gl_w, variant, out)
    else:
        n = q.shape[0]
        for i in range(n):
            acc = Gv[i]
            for j in range(n):
                acc += -A1[i, j] * qd[j] - A0[i, j] * q[j] + Bp[i, j] * tau[j]
            out[i] = acc


@njit(cache=True)
def feedforward(kind, r, rd, rdd, prm, variant, A1, A0, Gv, Bp_inv, out):
    """Computed torque of Eq. (76): ``M(q_d) q_d'' + C(q_d, q_d') q_d' + N(q_d)``.

    For the linear plant of Eq. (21), its analogue: ``B^-1 (q_d'' + A1 q_d' + A0 q_d - G)`` (the known
    constant ``G`` plays the part of the gravity vector N).
    """
    if kind == PLANT_WING:
        if variant == 0:
            m11, m12, m13, m22, m23, m33, f1, f2, f3 = gen.terms_derived(
                r[0], r[1], r[2], rd[0], rd[1], rd[2], prm[0], prm[1], prm[2], prm[3])
        else:
            m11, m12, m13, m22, m23, m33, f1, f2, f3 = gen.terms_appendix(
                r[0], r[1], r[2], rd[0], rd[1], rd[2], prm[0], prm[1], prm[2], prm[3])
        out[0] = m11 * rdd[0] + m12 * rdd[1] + m13 * rdd[2] + f1
        out[1] = m12 * rdd[0] + m22 * rdd[1] + m23 * rdd[2] + f2
        out[2] = m13 * rdd[0] + m23 * rdd[1] + m33 * rdd[2] + f3
    else:
        n = r.shape[0]
        for i in range(n):
            acc = 0.0
            for j in range(n):
                inner = rdd[j] - Gv[j]
                for l in range(n):
                    inner += A1[j, l] * rd[l] + A0[j, l] * r[l]
                acc += Bp_inv[i, j] * inner
            out[i] = acc


@njit(cache=True)
def run_sampled(
    k0, n_steps, Ts, substeps, q, qd, xc, u_prev,
    kind, prm, gl_x, gl_w, variant, A1, A0, Bp, Gv, Bp_inv, Phi, Gam, GamG,
    wind_kind, wind_params, ref_kind, ref_params, noise,
    m_ptr, m_idx, m_val, o_ptr, o_idx, o_val, n_out, clamp, tau_max, use_ff,
    record_every, rec_offset, transient_k, q_bound, qd_bound,
    rec_t, rec_q, rec_qd, rec_r, rec_rd, rec_tau, rec_cmd, rec_sig, tv, counters,
):
    """Advance the sampled loop by ``n_steps`` periods from period index ``k0``.

    State (``q``, ``qd``, ``xc``, ``u_prev``) is updated in place;
    ``counters = [n_recorded, saturated_periods, divergence_code, steps_done]``.
    Returns nothing; divergence stops the chunk early.
    """
    n = q.shape[0]
    ns = xc.shape[0]
    nw = 5 * n
    v = np.zeros(ns + nw)          # [xc ; w]
    xn = np.zeros(ns)
    wind = np.zeros(3)
    r = np.zeros(n)
    rd = np.zeros(n)
    rdd = np.zeros(n)
    ff = np.zeros(n)
    ua = np.zeros(n)
    cmd = np.zeros(n)
    k1q = np.zeros(n); k1v = np.zeros(n); k2q = np.zeros(n); k2v = np.zeros(n)
    k3q = np.zeros(n); k3v = np.zeros(n); k4v = np.zeros(n)
    qs = np.zeros(n); vs = np.zeros(n)
    xp = np.zeros(2 * n)
    h = Ts / substeps
    for j in range(n_steps):
        k = k0 + j
        t = k * Ts
        # ---- controller: measure, command, saturate, update
        reference_kernel(ref_kind, ref_params, t, r, rd, rdd)
        for i in range(ns):
            v[i] = xc[i]
        for i in range(n):
            v[ns + i] = q[i] + noise[j, i]
            v[ns + n + i] = r[i]
            v[ns + 2 * n + i] = rd[i]
            v[ns + 3 * n + i] = rdd[i]
            v[ns + 4 * n + i] = 0.0
        if use_ff:
            feedforward(kind, r, rd, rdd, prm, variant, A1, A0, Gv, Bp_inv, ff)
        sat = False
        for i in range(n):
            c = _csr_row(o_ptr, o_idx, o_val, i, v)
            if use_ff:
                c += ff[i]
            cmd[i] = c
            if c >= tau_max:
                ua[i] = tau_max
                sat = True
            elif c <= -tau_max:
                ua[i] = -tau_max
                sat = True
            else:
                ua[i] = c
            v[ns + 4 * n + i] = ua[i]
        if sat:
            counters[1] += 1
        if k >= transient_k and k > 0:
            for i in range(n):
                tv[i] += abs(ua[i] - u_prev[i])
        for i in range(n):
            u_prev[i] = ua[i]
        # ---- record (state at t_k, torque applied over [t_k, t_k+1))
        if (k - rec_offset) % record_every == 0:
            m = counters[0]
            if m < rec_t.shape[0]:
                rec_t[m] = t
                for i in range(n):
                    rec_q[m, i] = q[i]
                    rec_qd[m, i] = qd[i]
                    rec_r[m, i] = r[i]
                    rec_rd[m, i] = rd[i]
                    rec_tau[m, i] = ua[i]
                    rec_cmd[m, i] = cmd[i]
                for i in range(n_out - n):
                    rec_sig[m, i] = _csr_row(o_ptr, o_idx, o_val, n + i, v)
                counters[0] = m + 1
        # ---- controller state update with anti-windup clamp
        for i in range(ns):
            xn[i] = _csr_row(m_ptr, m_idx, m_val, i, v)
        for i in range(ns):
            x = xn[i]
            if clamp[i]:
                if x > tau_max:
                    x = tau_max
                elif x < -tau_max:
                    x = -tau_max
            xc[i] = x
        # ---- plant over one period
        if kind == PLANT_LINEAR:
            for i in range(n):
                xp[i] = q[i]
                xp[n + i] = qd[i]
            for i in range(2 * n):
                acc = 0.0
                for l in range(2 * n):
                    acc += Phi[i, l] * xp[l]
                for l in range(n):
                    acc += Gam[i, l] * ua[l]
                acc += GamG[i]
                if i < n:
                    q[i] = acc
                else:
                    qd[i - n] = acc
        else:
            for s in range(substeps):
                ts = t + s * h
                wind_kernel(wind_kind, wind_params, ts, wind)
                _accel(kind, q, qd, ua, wind, prm, gl_x, gl_w, variant, A1, A0, Bp, Gv, k1v)
                for i in range(n):
                    k1q[i] = qd[i]
                    qs[i] = q[i] + 0.5 * h * k1q[i]
                    vs[i] = qd[i] + 0.5 * h * k1v[i]
                wind_kernel(wind_kind, wind_params, ts + 0.5 * h, wind)
                _accel(kind, qs, vs, ua, wind, prm, gl_x, gl_w, variant, A1, A0, Bp, Gv, k2v)
                for i in range(n):
                    k2q[i] = vs[i]
                    qs[i] = q[i] + 0.5 * h * k2q[i]
                    vs[i] = qd[i] + 0.5 * h * k2v[i]
                _accel(kind, qs, vs, ua, wind, prm, gl_x, gl_w, variant, A1, A0, Bp, Gv, k3v)
                for i in range(n):
                    k3q[i] = vs[i]
                    qs[i] = q[i] + h * k3q[i]
                    vs[i] = qd[i] + h * k3v[i]
                wind_kernel(wind_kind, wind_params, ts + h, wind)
                _accel(kind, qs, vs, ua, wind, prm, gl_x, gl_w, variant, A1, A0, Bp, Gv, k4v)
                for i in range(n):
                    q[i] += h / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + vs[i])
                    qd[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i])
        counters[3] += 1
        # ---- divergence
        code = 0
        for i in range(n):
            if not (math.isfinite(q[i]) and math.isfinite(qd[i])):
                code = 1
            elif abs(q[i]) > q_bound or abs(qd[i]) > qd_bound:
                if code == 0:
                    code = 2
        for i in range(ns):
            if not math.isfinite(xc[i]):
                code = 1
        if code == 0 and kind == PLANT_WING and abs(math.cos(q[1])) < 1e-6:
            code = 3
        if code != 0:
            counters[2] = code
            return


@njit(cache=True)
def _closed_loop_rhs(
    t, q, qd, xc, kind, prm, gl_x, gl_w, variant, A1, A0, Bp, Gv, Bp_inv,
    wind_kind, wind_params, ref_kind, ref_params,
    a_ptr, a_idx, a_val, o_ptr, o_idx, o_val, tau_max, use_ff,
    v, r, rd, rdd, ff, ua, wind, dq, dqd, dxc,
):
    n = q.shape[0]
    ns = xc.shape[0]
    reference_kernel(ref_kind, ref_params, t, r, rd, rdd)
    for i in range(ns):
        v[i] = xc[i]
    for i in range(n):
        v[ns + i] = q[i]
        v[ns + n + i] = r[i]
        v[ns + 2 * n + i] = rd[i]
        v[ns + 3 * n + i] = rdd[i]
        v[ns + 4 * n + i] = 0.0
    if use_ff:
        feedforward(kind, r, rd, rdd, prm, variant, A1, A0, Gv, Bp_inv, ff)
    for i in range(n):
        c = _csr_row(o_ptr, o_idx, o_val, i, v)
        if use_ff:
            c += ff[i]
        ua[i] = min(max(c, -tau_max), tau_max)
        v[ns + 4 * n + i] = ua[i]
    for i in range(ns):
        dxc[i] = _csr_row(a_ptr, a_idx, a_val, i, v)
    wind_kernel(wind_kind, wind_params, t, wind)
    _accel(kind, q, qd, ua, wind, prm, gl_x, gl_w, variant, A1, A0, Bp, Gv, dqd)
    for i in range(n):
        dq[i] = qd[i]


@njit(cache=True)
def run_continuous(
    n_steps, h, q, qd, xc, kind, prm, gl_x, gl_w, variant, A1, A0, Bp, Gv, Bp_inv,
    wind_kind, wind_params, ref_kind, ref_params,
    a_ptr, a_idx, a_val, o_ptr, o_idx, o_val, tau_max, use_ff, clamp, record_every,
    rec_t, rec_q, rec_qd, rec_xc,
):
    """Classical RK4 on the continuous closed loop ``[q, qd, x_c]`` with step ``h``."""
    n = q.shape[0]
    ns = xc.shape[0]
    v = np.zeros(ns + 5 * n)
    r = np.zeros(n); rd = np.zeros(n); rdd = np.zeros(n); ff = np.zeros(n); ua = np.zeros(n)
    wind = np.zeros(3)
    dq = np.zeros((4, n)); dqd = np.zeros((4, n)); dxc = np.zeros((4, ns))
    qs = np.zeros(n); vs = np.zeros(n); xs = np.zeros(ns)
    m = 0
    for k in range(n_steps + 1):
        t = k * h
        if k % record_every == 0 and m < rec_t.shape[0]:
            rec_t[m] = t
            for i in range(n):
                rec_q[m, i] = q[i]
                rec_qd[m, i] = qd[i]
            for i in range(ns):
                rec_xc[m, i] = xc[i]
            m += 1
        if k == n_steps:
            break
        for stage in range(4):
            if stage == 0:
                ts, c = t, 0.0
            elif stage == 3:
                ts, c = t + h, 1.0
            else:
                ts, c = t + 0.5 * h, 0.5
            for i in range(n):
                qs[i] = q[i] + (c * h * dq[stage - 1, i] if stage > 0 else 0.0)
                vs[i] = qd[i] + (c * h * dqd[stage - 1, i] if stage > 0 else 0.0)
            for i in range(ns):
                xs[i] = xc[i] + (c * h * dxc[stage - 1, i] if stage > 0 else 0.0)
            _closed_loop_rhs(
                ts, qs, vs, xs, kind, prm, gl_x, gl_w, variant, A1, A0, Bp, Gv, Bp_inv,
                wind_kind, wind_params, ref_kind, ref_params,
                a_ptr, a_idx, a_val, o_ptr, o_idx, o_val, tau_max, use_ff,
                v, r, rd, rdd, ff, ua, wind, dq[stage], dqd[stage], dxc[stage],
            )
        for i in range(n):
            q[i] += h / 6.0 * (dq[0, i] + 2.0 * dq[1, i] + 2.0 * dq[2, i] + dq[3, i])
            qd[i] += h / 6.0 * (dqd[0, i] + 2.0 * dqd[1, i] + 2.0 * dqd[2, i] + dqd[3, i])
        for i in range(ns):
            x = xc[i] + h / 6.0 * (dxc[0, i] + 2.0 * dxc[1, i] + 2.0 * dxc[2, i] + dxc[3, i])
            if clamp[i]:
                x = min(max(x, -tau_max), tau_max)
            xc[i] = x
    return m
