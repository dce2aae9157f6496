"""The plants: the ornithopter wing (Eq. (1)-(3), Appendix A), its aerodynamics and the
generic class of Eq. (21).

Modules: :mod:`~mpadrc.plants.wing` (``WingModel``), :mod:`~mpadrc.plants.aero`
(``tau_v``), :mod:`~mpadrc.plants.kernels` (compiled acceleration),
:mod:`~mpadrc.plants.generic` (``GenericPlant``), :mod:`~mpadrc.plants.derivation`
and :mod:`~mpadrc.plants.generate` (symbolic model and code generation).
Nothing is imported here, so that importing a submodule stays cheap.
"""
