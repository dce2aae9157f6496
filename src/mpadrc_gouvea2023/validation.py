"""The paper wing against its linear predictions: the set-up of the report's linear-versus-nonlinear section.

The core's :mod:`mpadrc.sim.validation` compares any plant with the exact linear analysis at a hold point; this
module fixes what it is given for the wing of Table 1 (every value a field of :class:`WingSetup`):

* the wing of a Table 1 set (``"sim1"`` by default), derived model, **aerodynamics off** (in still air the
  drag is quadratic in the rate, so it has no linear part at a hold point and only adds harmonics), no wind,
  **no noise**, actuator limit +/- 30 N m (the paper's Sec. 7; never reached at these amplitudes, and the
  stability runs have none, :func:`mpadrc.sim.validation.validate_stability`);
* held about the attitude ``q0 = (0.1, 0.2, 0.05) rad``, off every symmetry, so ``B`` and ``A0`` are coupled,
  by MP-ADRC's own integral action (Eq. 53);
* a stable MP-ADRC tuning that is *not* Table 2's (Table 2 is exactly unstable): ``beta0_i = k / B_ii(q0)``
  with the per-axis loop gain ``k = 300 rad/s``, ``p = 80``, ``omega0 = 3e4``;
* sampled at ``Ts = 2e-6 s`` (``omega0 Ts = 0.06``), compared with the sampled-data linear prediction;
* sinusoids of ``1e-3 rad`` at 2 to 97 Hz (three at a time, one per axis), a step of ``(1e-3, -1e-3, 5e-4)
  rad`` fitted on ``[0.1, 0.3] s``, and the stability runs from a tenth of that step.

:func:`validation_plan` is the study extension's hook (:attr:`mpadrc.report.extension.ReportExtension.
validation`): one case per wing set in ``[validation] cases``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import partial

import numpy as np

from mpadrc.controllers import Actuator
from mpadrc.errors import InputError
from mpadrc.plants.registry import plant as build_plant
from mpadrc.report import ValidationCase, ValidationPlan
from mpadrc.sim.validation import (
    SinusoidValidation,
    StabilityValidation,
    StepValidation,
)
from mpadrc.sim.validation import validate_sinusoids as _core_sinusoids
from mpadrc.sim.validation import validate_stability as _core_stability
from mpadrc.sim.validation import validate_step as _core_step

__all__ = [
    "NOTES",
    "SETUP",
    "WingSetup",
    "validation_plan",
    "validation_wing",
    "validate_sinusoids",
    "validate_stability",
    "validate_step",
]

#: What the wing runs simulate (the ``notes`` of their :class:`~mpadrc.sim.validation.SinusoidValidation`).
NOTES: str = (
    "aerodynamics off, no wind, no noise; gravity held by MP-ADRC's integral action; "
    "prediction: sampled-data loop at the sampling instants"
)


@dataclass(frozen=True)
class WingSetup:
    """The wing's validation set-up (module docstring); units rad, rad/s, s, N m.

    Attributes
    ----------
    q0 : tuple of float
        Hold attitude ``(alpha, beta, gamma)``.
    frequencies_hz : tuple of float
        Drive frequencies, taken three at a time.
    amplitude : float
        Drive amplitude of every axis.
    k, p, omega0 : float
        Per-axis loop gain (``beta0 = k / diag(B(q0))``), MP-ADRC filter pole, ESO bandwidth.
    Ts : float
        Sample time.
    settle_s, min_window_s : float
        Settling time excluded from the sinusoid fit; shortest fit window.
    step : tuple of float
        Initial offset of the step run.
    fit_window : tuple of float
        Prony's fit window of the step run.
    stability_step_rad : tuple of float
        Initial offset of the stability runs.
    actuator_limit : float
        The actuator limit of the sinusoid and step runs (the paper's Sec. 7).
    """

    q0: tuple[float, float, float] = (0.1, 0.2, 0.05)
    frequencies_hz: tuple[float, ...] = (2.0, 5.0, 11.0, 23.0, 47.0, 97.0)
    amplitude: float = 1e-3
    k: float = 300.0
    p: float = 80.0
    omega0: float = 3e4
    Ts: float = 2e-6
    settle_s: float = 0.3
    min_window_s: float = 0.2
    step: tuple[float, float, float] = (1e-3, -1e-3, 5e-4)
    fit_window: tuple[float, float] = (0.1, 0.3)
    stability_step_rad: tuple[float, float, float] = (1e-4, -1e-4, 5e-5)
    actuator_limit: float = 30.0


#: The set-up of the module docstring.
SETUP: WingSetup = WingSetup()


def validation_wing(wing: str = "sim1"):
    """The wing of the Table 1 set ``wing`` (``"sim1"``, ``"sim2"`` or a full set name), derived model, with its
    aerodynamics off (:meth:`~mpadrc_gouvea2023.plant.wing.WingModel.without_aero`)."""
    return build_plant("wing", wing).without_aero()


def validate_sinusoids(
    wing: str = "sim1",
    *,
    setup: WingSetup = SETUP,
    frequencies_hz=None,
    settle_s: float | None = None,
    min_window_s: float | None = None,
    tolerance: float = 0.05,
) -> SinusoidValidation:
    """Small sinusoids on the wing ``wing`` about ``setup.q0`` against the sampled linear maps
    (:func:`mpadrc.sim.validation.validate_sinusoids` with ``setup``; None: the setup's value).

    Parameters
    ----------
    wing : str
        A Table 1 set (:func:`validation_wing`); the result's ``plant``.
    setup : WingSetup
        The set-up.
    frequencies_hz : sequence of float, optional
        Drive frequencies (Hz).
    settle_s, min_window_s : float, optional
        Settling time and shortest fit window (s).
    tolerance : float
        Largest relative error that passes.
    """
    sv = _core_sinusoids(
        plant=validation_wing(wing),
        q0=setup.q0,
        frequencies_hz=setup.frequencies_hz if frequencies_hz is None else frequencies_hz,
        amplitude=setup.amplitude,
        k=setup.k,
        p=setup.p,
        omega0=setup.omega0,
        Ts=setup.Ts,
        settle_s=setup.settle_s if settle_s is None else settle_s,
        min_window_s=setup.min_window_s if min_window_s is None else min_window_s,
        tolerance=tolerance,
        actuator=Actuator(setup.actuator_limit),
        notes=NOTES,
    )
    return dataclasses.replace(sv, plant=wing)


def validate_step(
    wing: str = "sim1", *, setup: WingSetup = SETUP, fit_window=None, tolerance: float = 0.10
) -> StepValidation:
    """A small step on the wing ``wing`` about ``setup.q0``: the fitted decay against the slowest exact pole
    (:func:`mpadrc.sim.validation.validate_step` with ``setup``).

    Parameters
    ----------
    wing : str
        A Table 1 set (:func:`validation_wing`).
    setup : WingSetup
        The set-up.
    fit_window : (float, float), optional
        Prony's fit window (s); None: ``setup.fit_window``.
    tolerance : float
        Largest relative error of the decay rate that passes.
    """
    return _core_step(
        plant=validation_wing(wing),
        q0=setup.q0,
        step=setup.step,
        k=setup.k,
        p=setup.p,
        omega0=setup.omega0,
        Ts=setup.Ts,
        fit_window=setup.fit_window if fit_window is None else fit_window,
        tolerance=tolerance,
        actuator=Actuator(setup.actuator_limit),
    )


def validate_stability(wing: str = "sim1", *, setup: WingSetup = SETUP) -> StabilityValidation:
    """Two gains either side of the sampled window's upper edge on the wing ``wing`` at ``setup.q0``
    (:func:`mpadrc.sim.validation.validate_stability` with ``setup``; no actuator limit).

    Parameters
    ----------
    wing : str
        A Table 1 set (:func:`validation_wing`).
    setup : WingSetup
        The set-up.
    """
    return _core_stability(
        plant=validation_wing(wing),
        q0=setup.q0,
        p=setup.p,
        omega0=setup.omega0,
        Ts=setup.Ts,
        step=setup.stability_step_rad,
    )


def validation_plan(study, cfg) -> ValidationPlan:
    """The extension's validation hook: one case per Table 1 set in ``[validation] cases``, with :data:`SETUP`.

    Parameters
    ----------
    study : ReportStudy
        The study (unused: the wing's cases do not depend on its scenarios).
    cfg : StudyConfig
        Its configuration (``[validation] cases``, ``tolerance``).
    """
    cases = []
    for wing in cfg.get("validation", "cases"):
        try:
            validation_wing(wing)
        except InputError as exc:
            raise InputError(f"[validation] cases: {exc}") from None
        cases.append(
            ValidationCase(
                label=wing,
                key=wing,
                where=f"the {wing} wing",
                at=f"q0 = {list(np.asarray(SETUP.q0, dtype=float))}",
                sinusoids=partial(validate_sinusoids, wing),
                step=partial(validate_step, wing),
                stability=partial(validate_stability, wing),
                axis_labels=(0, 1, 2),
            )
        )
    return ValidationPlan(
        tuple(cases),
        column="wing",
        amplitude="amplitude 1e-3 rad",
        note=(
            f"Tolerance {cfg.get('validation', 'tolerance'):g}; set-up of mpadrc_gouvea2023.validation (aero off, "
            "no wind, no noise, a stable tuning k = 300 rad/s per axis, Ts = 2e-6 s)."
        ),
    )
