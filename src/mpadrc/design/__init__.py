"""Design-space studies: what a sample rate buys (:func:`design_space`, :mod:`mpadrc.design.space`, with
``rate_needed``); a design checked in the nonlinear loop from rest (:func:`validate_nonlinear`,
:mod:`mpadrc.design.validate`); the rate proposal validated there, or an honest "no valid design"
(:func:`propose_validated`, :mod:`mpadrc.design.propose`, with ``authority_bandwidth``)."""

from mpadrc.design.propose import ValidatedProposal, propose_validated
from mpadrc.design.space import DesignPoint, DesignSpace, design_space
from mpadrc.design.validate import NonlinearValidation, validate_nonlinear

__all__ = [
    "DesignPoint",
    "DesignSpace",
    "NonlinearValidation",
    "ValidatedProposal",
    "design_space",
    "propose_validated",
    "validate_nonlinear",
]
