"""The one coercion of an analysis function's plant argument (docs/architecture.md).

Every analysis function of :mod:`mpadrc.linear` takes the plant first: a
:class:`~mpadrc.plants.protocol.Plant` (linearized at rest, or at ``q=``), a
:class:`~mpadrc.plants.protocol.Linearization` (the one plant-matrix type, the
model of Eq. (21)), or a matrix ``B`` with ``A1=``, ``A0=`` keywords, and
reaches its matrices through :func:`as_linearization`.
"""

from __future__ import annotations

import numpy as np

from mpadrc.errors import InputError
from mpadrc.plants.protocol import Linearization, input_matrix

__all__ = ["as_linearization", "MAX_ANALYSIS_N", "check_analysis_size"]

#: Most axes of a plant the dense linear analysis takes.  MP-ADRC's closed loop on ``n`` axes has ``8 n`` states
#: (``2 n`` of the plant, ``6 n`` of the controller); its eigenvalues, Lyapunov certificates and frequency
#: responses take O(n^2) memory and O(n^3) time, several times over.  Measured with ``mpadrc theorem`` on a
#: diagonal B (the 2-core benchmark machine, load ~2): n = 60 in 36 s, n = 100 in 52 s and 0.34 GB; n = 200 did
#: not finish in 300 s, and n = 1000 took 4.8 GB.  The bundled plants have n <= 3.
MAX_ANALYSIS_N = 100


def check_analysis_size(n: int, where: str = "plant") -> None:
    """Refuse a plant of more than :data:`MAX_ANALYSIS_N` axes for the dense linear analysis, with the estimate.

    The estimate scales the measured ``mpadrc theorem`` run at n = 100 (52 s) as ``n^3``, and its memory as
    ``5 kB x n^2`` (4.8 GB at n = 1000).

    Raises
    ------
    InputError
        Naming ``where``, the plant's size, the estimate and the limit.
    """
    if n > MAX_ANALYSIS_N:
        raise InputError(
            f"{where}: the plant has n = {n} axes; its dense closed-loop analysis ({8 * n} states with MP-ADRC) "
            f"would take ~{52.0 * (n / 100) ** 3:.3g} s and ~{5e3 * n * n / 1e9:.2g} GB, over the cap "
            f"n <= {MAX_ANALYSIS_N}"
        )


def as_linearization(plant, *, q=None, A1=None, A0=None) -> Linearization:
    """The one coercion of every analysis function's first argument to the Eq. (21) model.

    Parameters
    ----------
    plant : Plant, Linearization or array_like (n, n)
        * a :class:`~mpadrc.plants.protocol.Plant`: ``plant.linearize(q)``
          (at rest, holding torque), ``q`` defaulting to ``zeros(n)``;
        * a :class:`~mpadrc.plants.protocol.Linearization`: as it is;
        * a matrix ``B``: :meth:`Linearization.from_matrices(B, A1, A0)
          <mpadrc.plants.protocol.Linearization.from_matrices>` (at the
          origin, ``G = 0``; ``A1``, ``A0`` default to zero).
    q : array_like (n,), optional
        Where to linearize a Plant (only with a Plant).
    A1, A0 : array_like (n, n), optional
        Only with a matrix ``B``.

    Returns
    -------
    Linearization
        With a square, finite, nonsingular ``B`` (Assumption 3).

    Examples
    --------
    >>> lin = as_linearization([[2.0, 0.0], [0.0, 4.0]], A0=[[1.0, 0.0], [0.0, 1.0]])
    >>> lin.n, float(lin.A0[1, 1])
    (2, 1.0)
    """
    if isinstance(plant, Linearization) or callable(getattr(plant, "linearize", None)):
        if A1 is not None or A0 is not None:
            raise InputError("A1 and A0 are given only with a matrix B, not with a plant or a Linearization")
        if isinstance(plant, Linearization):
            if q is not None:
                raise InputError("q is given only with a Plant (a Linearization has its own point)")
            lin = plant
        else:
            lin = plant.linearize(np.zeros(plant.n) if q is None else q)
            if not isinstance(lin, Linearization):
                # a plant breaking the protocol is a bug in that plant, not bad input
                raise TypeError(f"plant.linearize must return a Linearization, got {type(lin).__name__}")
        check_analysis_size(lin.n)
        input_matrix(lin.B, "the plant's B")
        return lin
    if q is not None:
        raise InputError("q is given only with a Plant, not with a matrix B")
    try:
        shape = np.shape(plant)
    except ValueError:  # a ragged nested list: from_matrices says what is wrong with it
        shape = ()
    if len(shape) == 2 and shape[0] == shape[1]:
        check_analysis_size(int(shape[0]), "B")  # before the matrix is checked and factored
    lin = Linearization.from_matrices(plant, A1=A1, A0=A0)
    check_analysis_size(lin.n, "B")
    return lin
