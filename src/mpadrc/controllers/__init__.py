"""Controllers, each defined once as a linear realization (docs/architecture.md).

* :func:`mp_adrc` — MIMO Modified-Plant ADRC, Eq. (25)-(43) / (64)-(75) (its gains and observer:
  :mod:`mpadrc.controllers.modified_plant`).
* :func:`ladrc` — standard MIMO linear ADRC with nominal B, Eq. (11)-(15) (:mod:`mpadrc.controllers.linear_adrc`).
* :func:`augmented_pd` — augmented PD with computed torque, Eq. (76)-(77) (:mod:`mpadrc.controllers.pd`).
* Each returns a :class:`LinearController` (its sampled form: :mod:`mpadrc.controllers.realization`);
  :class:`SampledESOWarning` is the warning of an observer too fast for its sample time.
* :class:`Actuator` — saturation and the drive after it (delay, output quantisation, slew-rate limit,
  first-order lag; the anti-windup rules: ``mpadrc.controllers.actuator.ANTI_WINDUP_RULES``); :class:`Sensor` —
  the measurement's quantisation.
* :func:`controller_types`, :func:`controller_type` — the registry of controller types
  (:mod:`mpadrc.controllers.registry`, where a type of one's own is registered): factory, file keys, grid keys
  and flags of each; :class:`BuildSetting` is what a factory is told of the plant it runs on.
"""

from mpadrc.controllers.actuator import Actuator, Sensor
from mpadrc.controllers.linear_adrc import ladrc
from mpadrc.controllers.modified_plant import mp_adrc
from mpadrc.controllers.pd import augmented_pd
from mpadrc.controllers.realization import LinearController, SampledESOWarning
from mpadrc.controllers.registry import BuildSetting, controller_type, controller_types

__all__ = [
    "Actuator",
    "BuildSetting",
    "LinearController",
    "SampledESOWarning",
    "Sensor",
    "augmented_pd",
    "controller_type",
    "controller_types",
    "ladrc",
    "mp_adrc",
]
