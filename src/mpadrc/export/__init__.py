"""Generated C for the hardware: the controllers' realizations and the plant model, as C99.

* :func:`generate_c` / :func:`write_c` -- header, source and README of one controller at ``Ts``
  (:class:`GeneratedC` and its :class:`StepCost`; the ``PRECISIONS`` and ``REALIZATIONS`` it takes:
  :mod:`mpadrc.export.c_code`), in the delta form (:func:`delta_form`, :func:`innovation_form`; their
  ``DeltaForm`` and ``InnovationForm``: :mod:`mpadrc.export.delta`; MP-ADRC: its innovation form);
* :func:`plant_model_c` / :func:`symbolic_plant_c` -- ``M``, ``C``, ``N`` and the computed torque of
  Eq. (76) from a plant's symbolic model (:class:`PlantC`, :mod:`mpadrc.export.plant_c`);
* :mod:`mpadrc.export.wordlength` -- float32 against double: pole shifts and error bounds.
"""

from mpadrc.export.c_code import GeneratedC, StepCost, generate_c, write_c
from mpadrc.export.delta import delta_form, innovation_form
from mpadrc.export.plant_c import PlantC, plant_model_c, symbolic_plant_c

__all__ = [
    "GeneratedC",
    "PlantC",
    "StepCost",
    "delta_form",
    "generate_c",
    "innovation_form",
    "plant_model_c",
    "symbolic_plant_c",
    "write_c",
]
