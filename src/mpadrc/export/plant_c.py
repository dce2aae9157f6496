"""The plant's M(q), C(q, qd), N(q) and the computed torque of Eq. (76) as C99, from the symbolic derivation.

The expressions are the ones the simulation's generated numeric code is made
from (a symbolic model: :class:`~mpadrc.plants.protocol.SymbolicModel`), printed by sympy's C
code printer after common-subexpression elimination, with the parameter set's
numbers substituted.  Any plant with symbolic ``M``, ``C`` and ``N`` in the
symbols ``q``, ``qd`` can be exported the same way (:func:`symbolic_plant_c`); :func:`plant_model_c` does it for a
plant's own ``symbolic_model()``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import sympy as sp
from sympy.codegen.ast import float32, float64, real

from mpadrc.errors import InputError

__all__ = ["PlantC", "plant_model_c", "symbolic_plant_c"]


@dataclass(frozen=True)
class PlantC:
    """Generated C for one plant model.

    Attributes
    ----------
    declarations : str
        Prototypes for the header.
    definitions : str
        Function bodies for the source file.
    label : str
        Which model, which parameter set (for the header's documentation).
    ops_feedforward : int
        Arithmetic operations of one computed-torque evaluation (sympy's ``count_ops`` after CSE).
    ff_exprs : tuple of sympy.Expr
        The computed torque per axis, in ``ff_symbols`` (for error bounds and tests).
    ff_symbols : tuple of sympy.Symbol
        ``q_0..q_{n-1}, qd_0.., qdd_0..`` in that order.
    """

    declarations: str
    definitions: str
    label: str
    ops_feedforward: int
    ff_exprs: tuple = ()
    ff_symbols: tuple = ()


def _printer_kwargs(precision: str) -> dict:
    return {"standard": "C99", "type_aliases": {real: float32 if precision == "float" else float64}}


def _body(exprs: Sequence[sp.Expr], outs: Sequence[str], rname: str, precision: str) -> tuple[str, int]:
    kw = _printer_kwargs(precision)
    reps, reduced = sp.cse(list(exprs), symbols=sp.numbered_symbols("t"), order="canonical")
    lines = [f"    const {rname} {sym} = {sp.ccode(e, **kw)};" for sym, e in reps]
    lines += [f"    {o} = {sp.ccode(e, **kw)};" for o, e in zip(outs, reduced, strict=True)]
    ops = sum(int(sp.count_ops(e)) for _, e in reps) + sum(int(sp.count_ops(e)) for e in reduced)
    return "\n".join(lines), ops


def symbolic_plant_c(
    M: sp.Matrix,
    C: sp.Matrix,
    N: sp.Matrix,
    q: Sequence[sp.Symbol],
    qd: Sequence[sp.Symbol],
    values: Mapping[sp.Symbol, float],
    *,
    prefix: str,
    rname: str,
    precision: str,
    label: str,
    axis_units: Sequence[str] | None = None,
) -> PlantC:
    """C functions ``<prefix>_plant_inertia/_coriolis/_gravity`` and ``<prefix>_feedforward``.

    Parameters
    ----------
    M, C, N : sympy.Matrix
        ``M(q)`` (n x n), ``C(q, qd)`` (n x n), ``N(q)`` (n) of ``M q'' + C q' + N = tau`` (Eq. 1).
    q, qd : sequence of sympy.Symbol
        The coordinates and rates the expressions are written in.
    values : mapping
        Numbers substituted for every other symbol (the parameter set).
    prefix, rname, precision, label
        C name prefix, the C type name of REAL, ``"double"``/``"float"``, and the model's description.
    axis_units : sequence of str, optional
        The unit of each coordinate (``"rad"`` or ``"m"``; default rad on every axis): the comments name the
        rates and the efforts (N m on an angle, N on a length) in them.

    The feed-forward is ``M(q_d) q_d'' + C(q_d, q_d') q_d' + N(q_d)`` (Eq. 76), as the engine's.
    """
    n = len(q)
    if M.shape != (n, n) or C.shape != (n, n) or N.shape[0] != n:
        raise InputError("M, C must be n x n and N of length n, n = len(q)")
    qs = sp.symbols(f"q_0:{n}", real=True)
    qds = sp.symbols(f"qd_0:{n}", real=True)
    qdds = sp.symbols(f"qdd_0:{n}", real=True)
    sub = {
        **{k: sp.Float(v, 17) for k, v in values.items()},
        **dict(zip(q, qs, strict=True)),
        **dict(zip(qd, qds, strict=True)),
    }
    Ms = M.xreplace(sub)
    Cs = C.xreplace(sub)
    Ns = N.xreplace(sub)
    left = set().union(*(e.free_symbols for e in list(Ms) + list(Cs) + list(Ns))) - set(qs) - set(qds)
    if left:
        raise InputError(f"no value given for {sorted(map(str, left))}")
    unpack_q, unpack_qd, unpack_qdd = (
        "\n".join(f"    const {rname} {sym[i]} = {arr}[{i}]; (void){sym[i]};" for i in range(n))
        for sym, arr in ((qs, "q"), (qds, "qd"), (qdds, "qdd"))
    )
    body_m, _ = _body(list(Ms), [f"M[{i}]" for i in range(n * n)], rname, precision)
    body_c, _ = _body(list(Cs), [f"C[{i}]" for i in range(n * n)], rname, precision)
    body_n, _ = _body(list(Ns), [f"N[{i}]" for i in range(n)], rname, precision)
    ff = Ms * sp.Matrix(qdds) + Cs * sp.Matrix(qds) + Ns
    body_f, ops = _body(list(ff), [f"tau_ff[{i}]" for i in range(n)], rname, precision)
    r = rname
    units = tuple(axis_units) if axis_units is not None else ("rad",) * n
    if len(units) != n:
        raise InputError(f"axis_units must have {n} entries")
    efforts = tuple("N m" if u in ("rad", "deg") else ("N" if u == "m" else f"effort for {u}") for u in units)
    u_txt, e_txt = (", ".join(dict.fromkeys(x)) for x in (units, efforts))
    rates = ", ".join(f"{u}/s" for u in dict.fromkeys(units))
    kinds = set(efforts)
    m_txt = "kg m^2" if kinds == {"N m"} else ("kg" if kinds == {"N"} else "kg m^2, kg m or kg by the axes' units")
    decl = (
        f"/* Plant model ({label}): M q'' + C q' + N = tau (Eq. 1), {u_txt}, {rates}, {e_txt}. */\n"
        f"void {prefix}_plant_inertia(const {r} *q, {r} *M);          /* M(q), {n}x{n} row-major, {m_txt} */\n"
        f"void {prefix}_plant_coriolis(const {r} *q, const {r} *qd, {r} *C); /* C(q, qd), {n}x{n} row-major */\n"
        f"void {prefix}_plant_gravity(const {r} *q, {r} *N);           /* N(q), {n}, {e_txt} */\n"
        f"/* Computed torque of Eq. (76): M(q_d) qdd_d + C(q_d, qd_d) qd_d + N(q_d), {e_txt} ({ops} operations). */\n"
        f"void {prefix}_feedforward(const {r} *q, const {r} *qd, const {r} *qdd, {r} *tau_ff);\n"
    )
    defs = (
        f"void {prefix}_plant_inertia(const {r} *q, {r} *M)\n{{\n{unpack_q}\n{body_m}\n}}\n\n"
        f"void {prefix}_plant_coriolis(const {r} *q, const {r} *qd, {r} *C)\n{{\n{unpack_q}\n{unpack_qd}\n"
        f"{body_c}\n}}\n\n"
        f"void {prefix}_plant_gravity(const {r} *q, {r} *N)\n{{\n{unpack_q}\n{body_n}\n}}\n\n"
        f"void {prefix}_feedforward(const {r} *q, const {r} *qd, const {r} *qdd, {r} *tau_ff)\n{{\n"
        f"{unpack_q}\n{unpack_qd}\n{unpack_qdd}\n{body_f}\n}}\n"
    )
    return PlantC(
        declarations=decl,
        definitions=defs,
        label=label,
        ops_feedforward=ops,
        ff_exprs=tuple(ff),
        ff_symbols=(*qs, *qds, *qdds),
    )


def plant_model_c(plant, *, prefix: str, rname: str, precision: str) -> PlantC:
    """:func:`symbolic_plant_c` of a plant's own expressions: ``plant.symbolic_model()``
    (:class:`~mpadrc.plants.protocol.SymbolicModel`: the two-link arm, the rigid body, any
    ``MechanicalPlant.from_symbolic``), with its parameter set's numbers.

    Parameters
    ----------
    plant : plant of the plant protocol
        A plant whose ``symbolic_model()`` gives ``M``, ``C``, ``N``.
    prefix, rname, precision : str
        As in :func:`symbolic_plant_c`.

    Raises
    ------
    InputError
        When the plant has no symbolic model (a ``MechanicalPlant.from_functions`` plant, a linear plant given
        by matrices): there are no expressions to print.
    """
    get = getattr(plant, "symbolic_model", None)
    model = get() if callable(get) else None
    if model is None:
        name = getattr(plant, "name", type(plant).__name__)
        raise InputError(
            f"the plant {name!r} has no symbolic model (M, C, N as expressions) to generate the computed "
            "torque of Eq. (76) from (a plant built from functions or matrices); build it with "
            "MechanicalPlant.from_symbolic, or export the PD without it (--no-feedforward)"
        )
    return symbolic_plant_c(
        model.M,
        model.C,
        model.N,
        model.q,
        model.qd,
        model.values,
        prefix=prefix,
        rname=rname,
        precision=precision,
        label=model.label,
        axis_units=getattr(plant, "axis_units", None),
    )
