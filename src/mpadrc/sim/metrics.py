"""Run metrics (issue: per-axis tracking error, control noise, saturation, divergence).

Definitions (stated, since the paper compares "noisier" control signals only
by eye, Figs. 15-16, 18, 20, 25-26):

* tracking error ``e = q - q*`` over the window ``t >= transient_s``: RMS and
  maximum absolute value per axis;
* control noise: RMS per axis of the applied torque after a 4th-order
  Butterworth high-pass at ``noise_cutoff_hz`` applied forward and backward
  (zero phase, ``scipy.signal.sosfiltfilt``), over the window; it measures
  the part of the torque above the reference's band.  It needs at least 16
  recorded samples at a rate above twice the cutoff; otherwise it is NaN
  (undefined, reported as such, never silently replaced);
* total variation per second: ``sum_k |tau[k] - tau[k-1]|`` over every
  controller period in the window, divided by its length (exact at the
  controller rate, accumulated in the compiled loop);
* saturation fraction: periods with any axis saturated / all periods.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import butter, sosfiltfilt

from mpadrc.sim.result import Metrics

__all__ = ["compute_metrics", "control_noise"]


def control_noise(t: np.ndarray, tau: np.ndarray, cutoff_hz: float) -> np.ndarray:
    """RMS of the zero-phase high-pass-filtered torque per axis (NaN if undefined).

    Undefined (NaN) when fewer than 16 samples are given or the sample rate is
    not above twice the cutoff; callers report it, never hide it.
    """
    n = tau.shape[1] if tau.ndim == 2 else 1
    if t.size < 16:
        return np.full(n, np.nan)
    dt = float(np.median(np.diff(t)))
    fs = 1.0 / dt
    if fs <= 2.0 * cutoff_hz:
        return np.full(n, np.nan)
    sos = butter(4, cutoff_hz, btype="highpass", fs=fs, output="sos")
    padlen = min(3 * (2 * sos.shape[0] + 1), t.size - 1)
    hp = sosfiltfilt(sos, tau, axis=0, padlen=padlen)
    return np.sqrt(np.mean(hp**2, axis=0))


def compute_metrics(
    *,
    t: np.ndarray,
    error: np.ndarray,
    tau: np.ndarray,
    transient_s: float,
    noise_cutoff_hz: float,
    tv_sum: np.ndarray,
    tv_time: float,
    saturated_periods: int,
    periods: int,
    divergence_code: int,
    divergence_time: float | None,
    divergence_reason: str,
) -> Metrics:
    """Assemble :class:`Metrics` from recorded arrays and loop counters."""
    n = error.shape[1]
    win = t >= transient_s - 1e-12
    if np.count_nonzero(win) == 0:
        nan = (math.nan,) * n
        rms = mx = noise = nan
    else:
        e = error[win]
        rms = tuple(float(v) for v in np.sqrt(np.mean(e**2, axis=0)))
        mx = tuple(float(v) for v in np.max(np.abs(e), axis=0))
        noise = tuple(float(v) for v in control_noise(t[win], tau[win], noise_cutoff_hz))
    max_tau = tuple(float(v) for v in (np.max(np.abs(tau), axis=0) if tau.size else np.full(n, np.nan)))
    tv = tuple(float(v) for v in (tv_sum / tv_time if tv_time > 0 else np.full(n, np.nan)))
    return Metrics(
        rms_error=rms,
        max_abs_error=mx,
        max_abs_torque=max_tau,
        control_noise=noise,
        total_variation_per_s=tv,
        saturation_fraction=saturated_periods / periods if periods else math.nan,
        diverged=divergence_code != 0,
        divergence_time=divergence_time,
        divergence_reason=divergence_reason,
        transient_s=transient_s,
        noise_cutoff_hz=noise_cutoff_hz,
    )
