"""Generated numeric code of a symbolic plant: sympy expressions printed as ``numba.njit`` functions.

:func:`render_function` prints one scalar function (one CSE pass, numbers as floats, numpy's ``sin``/``cos`` so
that the pure-Python form also takes complex arguments for complex-step derivatives);
:func:`render_mechanical` prints the module of a :class:`~mpadrc.plants.mechanical.MechanicalPlant` (its
``M(q)``, ``C(q, qd)``, ``N(q)``, the acceleration with an unrolled solve, the computed torque of Eq. (76)),
which the plant writes to the cache once per model.
"""

from __future__ import annotations

import re

import numpy as np
import sympy as sp
from sympy.printing.numpy import NumPyPrinter

__all__ = ["render_function", "render_mechanical"]


def _printer() -> NumPyPrinter:
    return NumPyPrinter({"fully_qualified_modules": False, "inline": True})


def render_function(name: str, args: list[sp.Symbol], exprs: list[sp.Expr], doc: str) -> str:
    """Source of one ``numba.njit(cache=True)`` scalar function returning ``exprs`` (one CSE pass).

    Parameters
    ----------
    name : str
        Function name.
    args : list of sympy.Symbol
        Its arguments, in order (their names must be valid identifiers).
    exprs : list of sympy.Expr
        Returned values (a tuple when more than one; numbers print as floats).
    doc : str
        One-line docstring.
    """
    printer = _printer()
    replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="canonical")
    lines = ["@numba.njit(cache=True)"]
    lines.append(f"def {name}({', '.join(str(a) for a in args)}):")
    lines.append(f'    """{doc}"""')
    for sym, expr in replacements:
        lines.append(f"    {sym} = {printer.doprint(expr)}")
    # numbers print as floats so that every returned tuple is homogeneous float64
    outs = ", ".join(repr(float(e)) if e.is_Number else printer.doprint(e) for e in reduced)
    if len(reduced) == 1:
        lines.append(f"    return {outs}")
    else:
        lines.append(f"    return ({outs},)")
    return "\n".join(lines) + "\n"


#: Version of the mechanical-plant module layout; part of the cache key (bump on any change).
MECHANICAL_FORMAT = 1

_NUMPY_NAMES = frozenset(
    name for name in dir(np) if not name.startswith("_") and (callable(getattr(np, name)) or name in ("pi", "e"))
) - {"numba", "np", "out", "prm", "tau", "wind", "sqrt_"}

#: Above this n the generated kernel calls the generic loop solver instead of an unrolled one.
_UNROLL_MAX = 12


def _mass_entries(M: sp.Matrix) -> list[sp.Expr]:
    n = M.shape[0]
    return [M[i, j] for i in range(n) for j in range(i, n)]


def _mass_names(n: int) -> list[str]:
    return [f"m{i}_{j}" for i in range(n) for j in range(i, n)]


def _unrolled_solve(n: int, indent: str = "    ") -> list[str]:
    """Lines solving ``M x = r`` (entries ``m{i}_{j}``, i <= j; ``r{i}``) by Cholesky into ``out``.

    Returns status 3 when a pivot is not positive (or below 1e-13 of its diagonal entry).
    """

    def m(i, j):
        return f"m{min(i, j)}_{max(i, j)}"

    lines = []
    for j in range(n):
        terms = "".join(f" - l{j}_{k} * l{j}_{k}" for k in range(j))
        lines.append(f"d = {m(j, j)}{terms}")
        lines.append(f"if not (d > 0.0 and d > 1e-13 * abs({m(j, j)})):")
        lines.append("    return 3")
        lines.append(f"l{j}_{j} = _sqrt(d)")
        for i in range(j + 1, n):
            terms = "".join(f" - l{i}_{k} * l{j}_{k}" for k in range(j))
            lines.append(f"l{i}_{j} = ({m(i, j)}{terms}) / l{j}_{j}")
    for i in range(n):
        terms = "".join(f" - l{i}_{k} * y{k}" for k in range(i))
        lines.append(f"y{i} = (r{i}{terms}) / l{i}_{i}")
    for i in range(n - 1, -1, -1):
        terms = "".join(f" - l{k}_{i} * x{k}" for k in range(i + 1, n))
        lines.append(f"x{i} = (y{i}{terms}) / l{i}_{i}")
    lines += [f"out[{i}] = x{i}" for i in range(n)]
    lines.append("return 0")
    return [indent + ln for ln in lines]


def render_mechanical(q, qd, t, params, M, V, C, h, N, ext) -> str:
    """Source of the module of a mechanical plant ``M q'' + C q' + N = tau + tau_ext`` (generated).

    All inputs are sympy objects in canonical symbols (``q0..``, ``qd0..``,
    ``t``, ``p0..``; :mod:`mpadrc.plants.mechanical` renames the user's):

    ===================  ==========================================  =====================
    function             returns                                     arguments
    ===================  ==========================================  =====================
    ``mass``             upper triangle of M, row-major              q, params
    ``gravity``          N = dV/dq (n values)                        q, params
    ``potential``        V                                           q, params
    ``coriolis_matrix``  C row-major (n*n values)                    q, qd, params
    ``coriolis_vector``  h = C(q, qd) qd                             q, qd, params
    ``kinetic``          T = 1/2 qd^T M qd                           q, qd, params
    ``external``         tau_ext (n values)                          q, qd, t, params
    ``terms``            mass entries, then h + N - tau_ext          q, qd, t, params
    ``terms_ct``         mass entries, then h + N                    q, qd, params
    ``accel``            contract kernel: q'' into out, status       (q, qd, tau, t, wind, prm, out)
    ``computed_torque``  contract kernel: M qdd + h + N into out     (q, qd, qdd, t, prm, out)
    ===================  ==========================================  =====================

    ``prm`` holds the parameter values in the order of ``params``.
    """
    n = len(q)
    q, qd, params = list(q), list(qd), list(params)
    mass = _mass_entries(M)
    has_ext = any(e != 0 for e in ext)
    qa = q + params
    xa = q + qd + params
    ea = q + qd + [t] + params
    specs = [
        ("mass", qa, mass, "Inertia M(q): upper triangle, row-major."),
        ("gravity", qa, list(N), "Gravity vector N(q) = dV/dq."),
        ("potential", qa, [V], "Potential energy V(q)."),
        ("coriolis_matrix", xa, list(C), "Christoffel Coriolis matrix C(q, qd), row-major."),
        ("coriolis_vector", xa, list(h), "Coriolis vector h = C(q, qd) qd."),
        ("kinetic", xa, [sp.expand((sp.Matrix(qd).T * M * sp.Matrix(qd))[0, 0] / 2)], "Kinetic energy 1/2 qd^T M qd."),
        ("external", ea, list(ext), "External torque tau_ext(q, qd, t)."),
        ("terms_ct", xa, mass + [h[i] + N[i] for i in range(n)], "Mass entries, then h + N."),
    ]
    if has_ext:
        specs.append(
            ("terms", ea, mass + [h[i] + N[i] - ext[i] for i in range(n)], "Mass entries, then h + N - tau_ext.")
        )
    parts = [
        f"# GENERATED by mpadrc.plants.generate.render_mechanical (format {MECHANICAL_FORMAT})\n"
        f"# with sympy {sp.__version__}.  Do not edit: it is rebuilt from the plant's expressions.\n"
        '"""Numeric terms of a mechanical plant M(q) q\'\' + C(q, qd) qd + N(q) = tau + tau_ext (generated).\n\n'
        "Arguments: q0.. (axes in the order given), qd0.. (rates), t (time), p0.. (parameters in the\n"
        'order of the kernel prm).  See mpadrc.plants.generate.render_mechanical for the table.\n"""\n\n'
        "from math import sqrt as _sqrt\n\n"
        "import numba\n"
        "import numpy as np\n"
        "{numpy_imports}"
        "from mpadrc.plants._compile import chol_solve\n\n"
        f"N_AXES = {n}\nN_PARAMS = {len(params)}\nHAS_EXTERNAL = {has_ext}\n",
    ]
    for name, args, exprs, doc in specs:
        parts.append("\n\n" + render_function(name, args, exprs, doc))
    qs = ", ".join([f"q[{i}]" for i in range(n)])
    qds = ", ".join([f"qd[{i}]" for i in range(n)])
    ps = "".join(f", prm[{j}]" for j in range(len(params)))
    mnames = _mass_names(n)
    fnames = [f"f{i}" for i in range(n)]
    unpack = ", ".join(mnames + fnames)
    call = f"terms({qs}, {qds}, t{ps})" if has_ext else f"terms_ct({qs}, {qds}{ps})"
    acc = [
        "",
        "",
        "@numba.njit(cache=True)",
        "def accel(q, qd, tau, t, wind, prm, out):",
        '    """Contract kernel: q\'\' = M^-1 (tau + tau_ext - C qd - N) into out; 0, or 3 if M is not SPD."""',
        f"    {unpack}, = {call}" if len(mnames + fnames) == 1 else f"    {unpack} = {call}",
    ]
    acc += [f"    r{i} = tau[{i}] - f{i}" for i in range(n)]
    if n <= _UNROLL_MAX:
        acc += _unrolled_solve(n)
    else:
        acc.append(f"    Mw = np.empty(({n}, {n}))")
        for i in range(n):
            for j in range(n):
                acc.append(f"    Mw[{i}, {j}] = m{min(i, j)}_{max(i, j)}")
        acc += [f"    out[{i}] = r{i}" for i in range(n)]
        acc.append(f"    return chol_solve(Mw, out, out, np.empty(({n}, {n})))")
    ct = [
        "",
        "",
        "@numba.njit(cache=True)",
        "def computed_torque(q, qd, qdd, t, prm, out):",
        '    """Contract kernel: M(q) qdd + C(q, qd) qd + N(q) into out (Eq. (76))."""',
        f"    {unpack} = terms_ct({qs}, {qds}{ps})",
    ]
    for i in range(n):
        row = " + ".join(f"m{min(i, j)}_{max(i, j)} * qdd[{j}]" for j in range(n))
        ct.append(f"    out[{i}] = {row} + f{i}")
    parts.append("\n".join(acc) + "\n")
    parts.append("\n".join(ct) + "\n")
    body = "".join(parts[1:])
    # the printer writes numpy's functions unqualified (sin, cos, sqrt, arctan2, pi, ...): import those used
    used = sorted({w for w in re.findall(r"\b([A-Za-z_][A-Za-z0-9_]*)\b", body) if w in _NUMPY_NAMES})
    imports = f"from numpy import {', '.join(used)}\n\n" if used else "\n"
    return parts[0].replace("{numpy_imports}", imports) + body
