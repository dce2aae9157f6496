"""The plant's M(q), C(q, qd), N(q) and the computed torque of Eq. (76) as C99, from the symbolic derivation.

The expressions are the ones the simulation's generated numeric code is made
from (:mod:`mpadrc.plants.derivation` for the wing), printed by sympy's C
code printer after common-subexpression elimination, with the parameter set's
numbers substituted.  Any plant with symbolic ``M``, ``C`` and ``N`` in the
symbols ``q``, ``qd`` can be exported the same way (:func:`symbolic_plant_c`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import sympy as sp
from sympy.codegen.ast import float32, float64, real

from mpadrc.errors import InputError

__all__ = ["PlantC", "symbolic_plant_c", "wing_plant_c"]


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

    The feed-forward is ``M(q_d) q_d'' + C(q_d, q_d') q_d' + N(q_d)`` (Eq. 76), as the engine's.
    """
    n = len(q)
    if M.shape != (n, n) or C.shape != (n, n) or N.shape[0] != n:
        raise InputError("M, C must be n x n and N of length n, n = len(q)")
    qs = sp.symbols(f"q_0:{n}", real=True)
    qds = sp.symbols(f"qd_0:{n}", real=True)
    qdds = sp.symbols(f"qdd_0:{n}", real=True)
    sub = {**{k: sp.Float(v, 17) for k, v in values.items()}, **dict(zip(q, qs, strict=True)),
           **dict(zip(qd, qds, strict=True))}
    Ms = M.xreplace(sub)
    Cs = C.xreplace(sub)
    Ns = N.xreplace(sub)
    left = (set().union(*(e.free_symbols for e in list(Ms) + list(Cs) + list(Ns)))
            - set(qs) - set(qds))
    if left:
        raise InputError(f"no value given for {sorted(map(str, left))}")
    unpack_q, unpack_qd, unpack_qdd = (
        "\n".join(f"    const {rname} {sym[i]} = {arr}[{i}]; (void){sym[i]};" for i in range(n))
        for sym, arr in ((qs, "q"), (qds, "qd"), (qdds, "qdd")))
    body_m, _ = _body(list(Ms), [f"M[{i}]" for i in range(n * n)], rname, precision)
    body_c, _ = _body(list(Cs), [f"C[{i}]" for i in range(n * n)], rname, precision)
    body_n, _ = _body(list(Ns), [f"N[{i}]" for i in range(n)], rname, precision)
    ff = Ms * sp.Matrix(qdds) + Cs * sp.Matrix(qds) + Ns
    body_f, ops = _body(list(ff), [f"tau_ff[{i}]" for i in range(n)], rname, precision)
    r = rname
    decl = (
        f"/* Plant model ({label}): M q'' + C q' + N = tau (Eq. 1), rad, rad/s, N m. */\n"
        f"void {prefix}_plant_inertia(const {r} *q, {r} *M);          /* M(q), {n}x{n} row-major, kg m^2 */\n"
        f"void {prefix}_plant_coriolis(const {r} *q, const {r} *qd, {r} *C); /* C(q, qd), {n}x{n} row-major */\n"
        f"void {prefix}_plant_gravity(const {r} *q, {r} *N);           /* N(q), {n}, N m */\n"
        f"/* Computed torque of Eq. (76): M(q_d) qdd_d + C(q_d, qd_d) qd_d + N(q_d), N m ({ops} operations). */\n"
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
    return PlantC(declarations=decl, definitions=defs, label=label, ops_feedforward=ops,
                  ff_exprs=tuple(ff), ff_symbols=(*qs, *qds, *qdds))


def wing_plant_c(wing, *, prefix: str, rname: str, precision: str) -> PlantC:
    """:func:`symbolic_plant_c` for the :class:`~mpadrc.plants.wing.WingModel` ``wing`` (its variant and
    parameter set); ``prefix``, ``rname`` and ``precision`` as there."""
    from mpadrc.plants import derivation as d

    s = d.symbols()
    dyn = d.model(wing.variant)
    p = wing.params
    values = {s.m: p.wing_mass_kg, s.C: p.chord_m, s.l: p.span_m, s.g: p.gravity_m_s2}
    label = f"wing {p.name} ({wing.variant}), mpadrc.plants.derivation"
    return symbolic_plant_c(dyn.M, dyn.C, dyn.N, s.q, s.qd, values, prefix=prefix, rname=rname,
                            precision=precision, label=label)


def mechanical_plant_c(q, M, V, values, *, prefix: str, rname: str, precision: str, label: str) -> PlantC:
    """:func:`symbolic_plant_c` for a plant given as ``M(q)`` and ``V(q)`` (``MechanicalPlant.from_symbolic``).

    ``C`` from the Christoffel symbols of ``M`` and ``N = grad V``, as the plant's own generated code does.
    ``values`` (symbol -> number), ``prefix``, ``rname``, ``precision`` and ``label`` as in
    :func:`symbolic_plant_c`.
    """
    from mpadrc.plants import derivation as d

    q = tuple(q)
    qd = tuple(sp.Symbol(f"{s}_d", real=True) for s in q)
    C = d.christoffel_coriolis(M, q, qd)
    N = sp.Matrix([sp.diff(sp.sympify(V), s) for s in q])
    return symbolic_plant_c(M, C, N, q, qd, values, prefix=prefix, rname=rname, precision=precision, label=label)


def builtin_plant_c(name: str, params=None, *, prefix: str, rname: str, precision: str, variant: str = "derived"):
    """The plant model of a built-in plant (``"wing"``, ``"two-link-arm"``, ``"rigid-body"``) as C.

    Returns ``(PlantC, plant)``; ``params`` is a parameter-set name (default: the plant's first).
    ``prefix``, ``rname``, ``precision`` as in :func:`symbolic_plant_c`; ``variant`` is the wing's model
    (``"derived"`` or ``"appendix-a"``).
    """
    import mpadrc

    if name == "wing":
        plant = mpadrc.plant("wing", params=params, variant=variant)
        return wing_plant_c(plant, prefix=prefix, rname=rname, precision=precision), plant
    if name == "two-link-arm":
        from mpadrc.plants import arm as mod
    elif name == "rigid-body":
        from mpadrc.plants import rigid_body as mod
    else:
        raise InputError(f"no symbolic model to export for plant {name!r}; valid: wing, two-link-arm, rigid-body")
    plant = mpadrc.plant(name, params=params)
    pset = mod.PARAMETER_SETS[plant.params_name]
    model = mod.symbolic_model()
    values = {sym: getattr(pset, key) for key, sym in model.symbols.items()}
    V = getattr(model, "V", 0)
    label = f"{name} {plant.params_name}, mpadrc.plants.{mod.__name__.rsplit('.', 1)[1]}"
    pc = mechanical_plant_c(model.q, model.M, V, values, prefix=prefix, rname=rname, precision=precision, label=label)
    return pc, plant
