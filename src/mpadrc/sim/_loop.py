"""Inner loops of the simulation engine, written once for every plant (private).

Two loops share the same plant and controller pieces:

* :func:`run_sampled` -- the sampled-data loop: the controller runs every
  ``Ts`` on ``y[k] = q(kTs) + w[k]``, its torque is held over the period, and
  the plant is integrated by fixed-step RK4 with ``substeps`` steps per
  period, or advanced exactly by the zero-order-hold transition matrices a
  linear plant declares (``PlantKernel.transition``, Eq. (21)).
* :func:`run_continuous` -- the continuous-time closed loop (controller
  ``A, B, C, D`` integrated together with the plant by RK4, no sampling, no
  noise), used to validate the engine against ``scipy.integrate.solve_ivp``.

The plant enters only through two module globals, ``_plant_accel`` and
``_plant_ct`` (``PlantKernel.accel`` and the feed-forward model's
``computed_torque``, see ``docs/plants.md``), so the loops never ask which
plant they run.  :mod:`mpadrc.sim._compile` copies everything below the
``LOOP TEMPLATE`` marker into a generated module per kernel, under a header
that binds those globals and compiles with ``numba.njit(cache=True)``: the
compiled loop is specialised to (and may inline) the plant's kernel, and
numba's on-disk cache serves it to every later process.  This module's own
copy, with ``_jit`` the identity, is the plain-Python twin used by plants
whose kernel numba cannot compile (``PlantKernel.compiled`` False).

The controller enters only through its matrices, stored as CSR rows of
``[Ad | Bd]`` and ``[C | D]`` acting on ``[x_c ; w]`` with
``w = [y, r, r_dot, r_ddot, u_applied]`` (docs/architecture.md).  Exact
zeros are skipped; no entry is dropped by a threshold.

Divergence codes: 0 running/finished, 1 non-finite state, 2 state bound
exceeded, 3 singular inertia (returned by the plant's ``accel``).
"""

from __future__ import annotations

import math

import numpy as np

from mpadrc.sim.references import reference_kernel
from mpadrc.sim.signals import wind_kernel

DIVERGENCE_REASONS = {
    0: "",
    1: "non-finite state",
    2: "state bound exceeded",
    3: "singular inertia matrix",
}

# In this module the loops are plain Python; the generated copies rebind these.
_plant_accel = None
_plant_ct = None


def _jit(fn):
    return fn


_jit_inline = _jit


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


# ----------------------------------------------------------------- LOOP TEMPLATE
# Everything below is copied verbatim into the generated per-kernel modules.


@_jit_inline
def _csr_row(indptr, indices, data, i, v):
    acc = 0.0
    for k in range(indptr[i], indptr[i + 1]):
        acc += data[k] * v[indices[k]]
    return acc


@_jit_inline
def _drive(tau0, u, w, rate, s):
    """The drive's torque ``s`` seconds after ``tau0``, commanded ``u``: the exact solution of
    ``tau' = clip(w (u - tau), -rate, rate)`` (``w``, ``rate`` may be inf; both inf: ``u``)."""
    e0 = u - tau0
    if math.isinf(w):
        if math.isinf(rate) or abs(e0) <= rate * s:
            return u
        return tau0 + math.copysign(rate * s, e0)
    if math.isinf(rate) or abs(e0) * w <= rate:
        return u - e0 * math.exp(-w * s)
    eb = rate / w  # the error below which the lag is not rate limited
    t1 = (abs(e0) - eb) / rate
    if s <= t1:
        return tau0 + math.copysign(rate * s, e0)
    return u - math.copysign(eb, e0) * math.exp(-w * (s - t1))


@_jit
def run_sampled(
    k0,
    n_steps,
    Ts,
    substeps,
    q,
    qd,
    xc,
    u_prev,
    prm,
    ff_prm,
    n_wind,
    use_transition,
    Phi,
    Gam,
    GamG,
    wind_kind,
    wind_params,
    ref_kind,
    ref_params,
    noise,
    m_ptr,
    m_idx,
    m_val,
    o_ptr,
    o_idx,
    o_val,
    n_out,
    clamp_lim,
    tau_max,
    use_ff,
    record_every,
    rec_offset,
    transient_k,
    q_bound,
    qd_bound,
    rec_t,
    rec_q,
    rec_qd,
    rec_r,
    rec_rd,
    rec_tau,
    rec_cmd,
    rec_sig,
    tv,
    counters,
    use_ext,
    use_drive,
    delays,
    dbuf,
    drive_w,
    drive_rate,
    drive_tau,
    enc_res,
    out_res,
    out_max,
    rec_out,
):
    """Advance the sampled loop by ``n_steps`` periods from period index ``k0``.

    State (``q``, ``qd``, ``xc``, ``u_prev``, and with the loop elements ``dbuf``, ``drive_tau``) is
    updated in place; ``counters = [n_recorded, saturated_periods, divergence_code, steps_done]``.
    ``tau_max``, ``q_bound``, ``qd_bound`` are per axis; ``clamp_lim[i]`` is
    the anti-windup limit of controller state ``i`` (inf: not clamped).
    Returns nothing; divergence stops the chunk early.

    ``use_ext`` False skips every loop element (the arrays after it are then unused): the plant gets the
    saturated command.  With ``use_ext``, per axis ``i``: the measurement is quantised to ``enc_res[i]``
    (0: not), the saturated output to ``out_res[i]`` (0: not; its levels clipped to ``+/- out_max[i]``),
    recorded in ``rec_out``, and written to the ring buffer ``dbuf`` (``L`` rows: row ``k mod L`` holds
    period ``k``'s output); the plant's command over period ``k`` is row ``(k - delays[i]) mod L``
    (zero before the first).  ``use_drive``: the torque follows that command through the drive
    :func:`_drive` (lag ``drive_w``, slew limit ``drive_rate``) from its state ``drive_tau``, evaluated
    exactly at every RK4 stage time (the exact transition of a linear plant is then not used: the torque
    is not constant over the period).  The controller is always fed its own saturated output.
    """
    n = q.shape[0]
    ns = xc.shape[0]
    nw = 5 * n
    v = np.zeros(ns + nw)  # [xc ; w]
    xn = np.zeros(ns)
    wind = np.zeros(n_wind)
    r = np.zeros(n)
    rd = np.zeros(n)
    rdd = np.zeros(n)
    ff = np.zeros(n)
    ua = np.zeros(n)
    cmd = np.zeros(n)
    k1q = np.zeros(n)
    k1v = np.zeros(n)
    k2q = np.zeros(n)
    k2v = np.zeros(n)  # noqa: E702
    k3q = np.zeros(n)
    k3v = np.zeros(n)
    k4v = np.zeros(n)  # noqa: E702
    qs = np.zeros(n)
    vs = np.zeros(n)  # noqa: E702
    xp = np.zeros(2 * n)
    h = Ts / substeps
    # the torque the plant gets: the saturated command itself, or (loop elements) its own array(s)
    up = ua
    n_buf = dbuf.shape[0]
    if use_ext:
        up = np.zeros(n)
    u0 = up  # the torque at the RK4 stages: start, middle, end of a substep
    um = up
    u1 = up
    if use_drive:
        u0 = np.zeros(n)
        um = np.zeros(n)
        u1 = np.zeros(n)
    for j in range(n_steps):
        k = k0 + j
        t = k * Ts
        # ---- controller: measure, command, saturate, update
        reference_kernel(ref_kind, ref_params, t, r, rd, rdd)
        for i in range(ns):
            v[i] = xc[i]
        for i in range(n):
            v[ns + i] = q[i] + noise[j, i]
            if use_ext and enc_res[i] > 0.0:
                v[ns + i] = enc_res[i] * np.floor(v[ns + i] / enc_res[i] + 0.5)
            v[ns + n + i] = r[i]
            v[ns + 2 * n + i] = rd[i]
            v[ns + 3 * n + i] = rdd[i]
            v[ns + 4 * n + i] = 0.0
        if use_ff:
            _plant_ct(r, rd, rdd, t, ff_prm, ff)
        sat = False
        for i in range(n):
            c = _csr_row(o_ptr, o_idx, o_val, i, v)
            if use_ff:
                c += ff[i]
            cmd[i] = c
            lim = tau_max[i]
            if c >= lim:
                ua[i] = lim
                sat = True
            elif c <= -lim:
                ua[i] = -lim
                sat = True
            else:
                ua[i] = c
            v[ns + 4 * n + i] = ua[i]
        if sat:
            counters[1] += 1
        if use_ext:
            row = k % n_buf
            for i in range(n):
                uo = ua[i]
                res = out_res[i]
                if res > 0.0:
                    lev = np.floor(uo / res + 0.5)
                    top = np.floor(out_max[i] / res)
                    if lev > top:
                        lev = top
                    elif lev < -top:
                        lev = -top
                    uo = res * lev
                dbuf[row, i] = uo
            for i in range(n):
                up[i] = dbuf[(k - delays[i]) % n_buf, i] if k >= delays[i] else 0.0
                if use_drive:
                    u0[i] = _drive(drive_tau[i], up[i], drive_w[i], drive_rate[i], 0.0)
        if k >= transient_k and k > 0:
            for i in range(n):
                tv[i] += abs(u0[i] - u_prev[i])
        for i in range(n):
            u_prev[i] = u0[i]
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
                    rec_tau[m, i] = u0[i]
                    rec_cmd[m, i] = cmd[i]
                if use_ext:
                    for i in range(n):
                        rec_out[m, i] = dbuf[k % n_buf, i]
                for i in range(n_out - n):
                    rec_sig[m, i] = _csr_row(o_ptr, o_idx, o_val, n + i, v)
                counters[0] = m + 1
        # ---- controller state update with anti-windup clamp
        for i in range(ns):
            xn[i] = _csr_row(m_ptr, m_idx, m_val, i, v)
        for i in range(ns):
            x = xn[i]
            lim = clamp_lim[i]
            if x > lim:
                x = lim
            elif x < -lim:
                x = -lim
            xc[i] = x
        # ---- plant over one period
        status = 0
        if use_transition:
            for i in range(n):
                xp[i] = q[i]
                xp[n + i] = qd[i]
            for i in range(2 * n):
                acc = 0.0
                for l in range(2 * n):  # noqa: E741
                    acc += Phi[i, l] * xp[l]
                for l in range(n):  # noqa: E741
                    acc += Gam[i, l] * up[l]
                acc += GamG[i]
                if i < n:
                    q[i] = acc
                else:
                    qd[i - n] = acc
        else:
            for s in range(substeps):
                ts = t + s * h
                if use_drive:
                    for i in range(n):
                        u0[i] = _drive(drive_tau[i], up[i], drive_w[i], drive_rate[i], s * h)
                        um[i] = _drive(drive_tau[i], up[i], drive_w[i], drive_rate[i], (s + 0.5) * h)
                        u1[i] = _drive(drive_tau[i], up[i], drive_w[i], drive_rate[i], (s + 1) * h)
                if n_wind > 0:
                    wind_kernel(wind_kind, wind_params, ts, wind)
                status |= _plant_accel(q, qd, u0, ts, wind, prm, k1v)
                for i in range(n):
                    k1q[i] = qd[i]
                    qs[i] = q[i] + 0.5 * h * k1q[i]
                    vs[i] = qd[i] + 0.5 * h * k1v[i]
                if n_wind > 0:
                    wind_kernel(wind_kind, wind_params, ts + 0.5 * h, wind)
                status |= _plant_accel(qs, vs, um, ts + 0.5 * h, wind, prm, k2v)
                for i in range(n):
                    k2q[i] = vs[i]
                    qs[i] = q[i] + 0.5 * h * k2q[i]
                    vs[i] = qd[i] + 0.5 * h * k2v[i]
                status |= _plant_accel(qs, vs, um, ts + 0.5 * h, wind, prm, k3v)
                for i in range(n):
                    k3q[i] = vs[i]
                    qs[i] = q[i] + h * k3q[i]
                    vs[i] = qd[i] + h * k3v[i]
                if n_wind > 0:
                    wind_kernel(wind_kind, wind_params, ts + h, wind)
                status |= _plant_accel(qs, vs, u1, ts + h, wind, prm, k4v)
                for i in range(n):
                    q[i] += h / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + vs[i])
                    qd[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i])
        if use_drive:
            for i in range(n):
                drive_tau[i] = _drive(drive_tau[i], up[i], drive_w[i], drive_rate[i], Ts)
        counters[3] += 1
        # ---- divergence
        code = 0
        for i in range(n):
            if not (math.isfinite(q[i]) and math.isfinite(qd[i])):
                code = 1
            elif abs(q[i]) > q_bound[i] or abs(qd[i]) > qd_bound[i]:
                if code == 0:
                    code = 2
        for i in range(ns):
            if not math.isfinite(xc[i]):
                code = 1
        if code == 0 and status != 0:
            code = 3
        if code != 0:
            counters[2] = code
            return


@_jit
def _closed_loop_rhs(
    t,
    q,
    qd,
    xc,
    prm,
    ff_prm,
    n_wind,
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
    use_ff,
    v,
    r,
    rd,
    rdd,
    ff,
    ua,
    wind,
    dq,
    dqd,
    dxc,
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
        _plant_ct(r, rd, rdd, t, ff_prm, ff)
    for i in range(n):
        c = _csr_row(o_ptr, o_idx, o_val, i, v)
        if use_ff:
            c += ff[i]
        ua[i] = min(max(c, -tau_max[i]), tau_max[i])
        v[ns + 4 * n + i] = ua[i]
    for i in range(ns):
        dxc[i] = _csr_row(a_ptr, a_idx, a_val, i, v)
    if n_wind > 0:
        wind_kernel(wind_kind, wind_params, t, wind)
    status = _plant_accel(q, qd, ua, t, wind, prm, dqd)
    for i in range(n):
        dq[i] = qd[i]
    return status


@_jit
def run_continuous(
    k0,
    k1,
    m0,
    n_steps,
    h,
    q,
    qd,
    xc,
    prm,
    ff_prm,
    n_wind,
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
    use_ff,
    clamp_lim,
    record_every,
    rec_t,
    rec_q,
    rec_qd,
    rec_xc,
):
    """Classical RK4 on the continuous closed loop ``[q, qd, x_c]`` with step ``h``, steps ``k0`` to ``k1`` of
    ``n_steps`` (state updated in place; ``m0`` samples recorded before); returns the samples recorded so far.
    Step ``k1`` is recorded by the next chunk, which starts there (the last, ``k1 = n_steps``, records it)."""
    n = q.shape[0]
    ns = xc.shape[0]
    v = np.zeros(ns + 5 * n)
    r = np.zeros(n)
    rd = np.zeros(n)
    rdd = np.zeros(n)
    ff = np.zeros(n)
    ua = np.zeros(n)  # noqa: E702
    wind = np.zeros(n_wind)
    dq = np.zeros((4, n))
    dqd = np.zeros((4, n))
    dxc = np.zeros((4, ns))  # noqa: E702
    qs = np.zeros(n)
    vs = np.zeros(n)
    xs = np.zeros(ns)  # noqa: E702
    m = m0
    for k in range(k0, k1 + 1):
        t = k * h
        if k == k1 and k1 < n_steps:
            break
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
                ts,
                qs,
                vs,
                xs,
                prm,
                ff_prm,
                n_wind,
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
                use_ff,
                v,
                r,
                rd,
                rdd,
                ff,
                ua,
                wind,
                dq[stage],
                dqd[stage],
                dxc[stage],
            )
        for i in range(n):
            q[i] += h / 6.0 * (dq[0, i] + 2.0 * dq[1, i] + 2.0 * dq[2, i] + dq[3, i])
            qd[i] += h / 6.0 * (dqd[0, i] + 2.0 * dqd[1, i] + 2.0 * dqd[2, i] + dqd[3, i])
        for i in range(ns):
            x = xc[i] + h / 6.0 * (dxc[0, i] + 2.0 * dxc[1, i] + 2.0 * dxc[2, i] + dxc[3, i])
            x = min(max(x, -clamp_lim[i]), clamp_lim[i])
            xc[i] = x
    return m
