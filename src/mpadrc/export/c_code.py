"""Dependency-free C99 for a controller: the same realization the analysis and the engine use.

:func:`generate_c` turns a :class:`~mpadrc.controllers.LinearController` sampled at ``Ts`` into a
header, a source file and a README.  One call of ``<prefix>_step`` is one period of the engine's
sampled loop (:mod:`mpadrc.sim._loop`), in the engine's order:

1. ``u = Cu x + Du w`` with ``w = [y, r, r_dot, r_ddot, .]`` (plus the computed torque of Eq. (76)
   for the augmented PD);
2. ``tau = sat(u)`` per axis (``+/- tau_max``), the torque applied over the period;
3. ``x+ = x + (Delta x + Bd w)`` with ``tau`` in the ``u_applied`` block (the anti-windup rule:
   the observer and filter see the applied torque), the delta form of ``x+ = Ad x + Bd w``
   (:mod:`mpadrc.export.delta`, chosen for float32);
4. the states of ``clamp_states`` clamped to ``+/- tau_max`` of their axis.

With ``delay = d > 0`` (:func:`generate_c`) the step ends with a delay line of ``d`` periods kept in the
caller's state array after the held torque: ``tau`` is the saturated torque computed ``d`` calls earlier
(zero for the first ``d`` calls after ``<prefix>_reset``), the one just computed enters the line, and the
controller's states are updated with the torque it computes in that call (the engine's convention for
``Actuator(delay=d)``, :mod:`mpadrc.sim.engine`): a controller whose output reaches the drive ``d``
periods late, for a hardware loop where the write happens at the next interrupt (docs/hardware.md).

A non-finite input (NaN or infinity in ``y`` or a reference the step reads) or a non-finite commanded
torque (an overflowed state) would pass the saturation (``NaN > tau_max`` is false) and enter the state,
where it stays: the step instead returns a status flag (``<PREFIX>_STATUS_INPUT_NOT_FINITE``,
``<PREFIX>_STATUS_OUTPUT_NOT_FINITE``), holds the last valid torque (kept after the controller's states
in the caller's state array) and leaves the state as it was.  ``isfinite`` is the C99 macro of
``<math.h>``: compiling with ``-ffast-math`` (``-ffinite-math-only``) removes the test.

MP-ADRC is exported in the *innovation form* of :mod:`mpadrc.export.delta` (the default realization
``"innovation"``): step 3 forms the ESO's innovation ``e = beta0 (y - r) + w2 - z1`` first and updates
``x += Delta0 x + G e + Bd_ua tau`` -- the same linear map, whose float32 rounding keeps the observer's
low-frequency cancellation (docs/hardware.md, section 4: the float32 decay shift of the workbench gains at
1 us falls from 13.5 % to 0.01 %).  The other controllers use the delta form.

The matrices' nonzero entries are written into straight-line code (no loops over zeros, no tables
to index); no allocation, no global but constants, ``<math.h>`` only for ``isfinite`` and the plant
model's ``sin``/``cos``.  The header states units, sizes, the state's layout and scaling, ``Ts``, the
gains, the package version, the source of the design and the cost of one step.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mpadrc import _validate as _v
from mpadrc.controllers import LinearController
from mpadrc.controllers.realization import INPUT_BLOCKS
from mpadrc.errors import InputError
from mpadrc.export.delta import DeltaForm, InnovationForm, delta_form, innovation_form
from mpadrc.export.plant_c import PlantC
from mpadrc.plants.units import effort_unit, effort_word

__all__ = [
    "PRECISIONS",
    "REALIZATIONS",
    "StepCost",
    "GeneratedC",
    "generate_c",
    "write_c",
    "check_prefix",
    "check_tau_max",
]

PRECISIONS: tuple[str, ...] = ("double", "float")
#: ``"delta"``: ``x += Delta x + Bd w`` (any controller); ``"innovation"``: MP-ADRC's innovation form.
REALIZATIONS: tuple[str, ...] = ("delta", "innovation")
_C_KEYWORDS = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if inline int "
    "long register restrict return short signed sizeof static struct switch typedef union unsigned void "
    "volatile while _Bool _Complex _Imaginary".split()
)
_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
#: The names the step reads each input block under.
_BLOCK_VARS = {"y": "y", "r": "r", "r_dot": "r_dot", "r_ddot": "r_ddot", "u_applied": "ua"}


def check_prefix(prefix: str) -> str:
    """``prefix`` if it is a C identifier that cannot clash (letter first, letters/digits/_; not a keyword)."""
    if not isinstance(prefix, str) or not _IDENT.match(prefix) or prefix in _C_KEYWORDS or len(prefix) > 40:
        raise InputError(
            f"prefix must be a C identifier (a letter, then letters, digits or _; at most 40; "
            f"not a C keyword), got {prefix!r}"
        )
    return prefix


def check_tau_max(tau_max, n: int) -> np.ndarray:
    """The actuator limit per axis from ``tau_max``: a number or ``n`` numbers, each finite and > 0 (N m)."""
    arr = np.asarray(tau_max, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise InputError(f"tau_max must be one or {n} finite numbers > 0 (N m), got {np.asarray(tau_max).tolist()}")
    return arr


@dataclass(frozen=True)
class StepCost:
    """The cost of one ``step``: arithmetic and memory.

    Attributes
    ----------
    multiply_adds : int
        Multiply-accumulates of the controller's matrices (one per nonzero entry) plus the state additions.
    comparisons : int
        Saturation and clamp comparisons and the finiteness tests of the inputs and the command.
    feedforward_ops : int
        Arithmetic operations of the computed torque (PD only; sin/cos counted as one each).
    state_bytes, constant_bytes, stack_bytes : int
        The caller's state array (the controller's states and the held torque), the coefficients in the
        code, the step's local arrays.
    """

    multiply_adds: int
    comparisons: int
    feedforward_ops: int
    state_bytes: int
    constant_bytes: int
    stack_bytes: int

    def as_dict(self) -> dict:
        """The counts as a dict (field name -> value)."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class GeneratedC:
    """The generated files (name -> text) and what they implement (``n_states``: the controller's states;
    the caller's state array holds ``state_size = n_states + n`` numbers, the held torque last)."""

    prefix: str
    precision: str
    Ts: float
    n: int
    n_states: int
    tau_max: tuple[float, ...]
    cost: StepCost
    files: dict
    realization: str = "delta"
    delay: int = 0

    @property
    def state_size(self) -> int:
        """Numbers in the caller's state array: the controller's states, the last applied torque, then the
        delay line (``delay`` periods of ``n`` torques, oldest first)."""
        return self.n_states + self.n * (1 + self.delay)

    @property
    def header(self) -> str:
        return self.files[f"{self.prefix}.h"]

    @property
    def source(self) -> str:
        return self.files[f"{self.prefix}.c"]


def _literal(value: float, precision: str) -> str:
    if precision == "float":
        return np.format_float_scientific(np.float32(value), unique=True, exp_digits=2) + "f"
    return np.format_float_scientific(np.float64(value), unique=True, exp_digits=2)


def _row(coeffs: np.ndarray, names: Sequence[str], precision: str) -> tuple[str, int]:
    terms = []
    for c, nm in zip(coeffs, names, strict=True):
        if c == 0.0:
            continue
        lit = _literal(abs(float(c)), precision)
        sign = "-" if c < 0 else "+"
        terms.append(f"{sign} {lit} * {nm}")
    if not terms:
        return ("0", 0) if precision == "double" else ("0.0f", 0)
    text = " ".join(terms)
    text = text[2:] if text.startswith("+ ") else "-" + text[2:]
    return text, len(terms)


def _fmt_array(a) -> str:
    arr = np.asarray(a, dtype=float)
    if arr.ndim == 2 and np.allclose(arr, np.diag(np.diag(arr)), rtol=0, atol=0):
        arr = np.diag(arr)
        if np.all(arr == arr[0]):
            return f"{arr[0]:.10g} I"
        return "diag(" + ", ".join(f"{x:.10g}" for x in arr) + ")"
    if arr.ndim == 0:
        return f"{float(arr):.10g}"
    return np.array2string(arr, precision=10, separator=", ", max_line_width=200).replace("\n", "")


def _count(k: int, one: str, many: str) -> str:
    return f"{k} {one if k == 1 else many}"


def state_layout(ctrl: LinearController, effort: str = "N m") -> list[str]:
    """The caller's state array in words: which entries hold which states, and their scale
    (``physical = stored * scale``), then the held torque in ``effort`` (its unit: N m on an angle, N on a
    length, or the per-axis list)."""
    names, scale = ctrl.state_names, np.asarray(ctrl.state_scale, dtype=float)
    out = []
    j = 0
    ns = len(names)
    while j < ns:
        base = names[j].split("[")[0]
        k = j
        while k + 1 < ns and names[k + 1].split("[")[0] == base and scale[k + 1] == scale[j]:
            k += 1
        where = f"state[{j}]" if k == j else f"state[{j}..{k}]"
        out.append(
            f"{where:<16} {base}{'' if k == j else f' of axes 0..{k - j}'}"
            + ("" if scale[j] == 1.0 else f", physical = stored * {scale[j]:.10g}")
        )
        j = k + 1
    n = ctrl.n
    where = f"state[{ns}]" if n == 1 else f"state[{ns}..{ns + n - 1}]"
    out.append(f"{where:<16} the last applied torque ({effort}), output again while an input is not finite")
    return out


def design_lines(ctrl: LinearController) -> list[str]:
    """The gains of ``ctrl`` as lines of text (from its frozen ``design``)."""
    g = ctrl.design
    if g is None:
        return ["(no design recorded)"]
    out = []
    for key, val in g.__dict__.items():
        out.append(f"{key} = {_fmt_array(val) if isinstance(val, np.ndarray) else f'{val:.10g}'}")
    if ctrl.notes and ctrl.name != "pd":  # the PD's notes repeat tau_d
        out.append(ctrl.notes)
    return out


#: "torque" where it names the effort of the step (not the method "computed torque" of Eq. (76)).
_EFFORT_WORD = re.compile(r"(?<!computed )(?<!computed-)\btorque(s?)\b")


def _name_effort(text: str, word: str) -> str:
    """``text`` with the effort called ``word`` (``"torque"``, ``"force"`` or ``"effort"``,
    :func:`mpadrc.plants.units.effort_word`): the templates of this module name it for an angle axis, a torque;
    the method's name, the computed torque of Eq. (76), stays."""
    return text if word == "torque" else _EFFORT_WORD.sub(lambda m: word + m.group(1), text)


def _modified_plant(name: str) -> bool:
    """Whether the controller type ``name`` is registered as a modified-plant ADRC (False for a name the
    registry does not know)."""
    from mpadrc.controllers.registry import controller_type

    try:
        return controller_type(name).modified_plant
    except InputError:
        return False


def generate_c(
    ctrl: LinearController,
    Ts: float,
    tau_max,
    *,
    precision: str = "double",
    prefix: str = "mpadrc",
    plant_c: PlantC | None = None,
    source: str = "",
    axis_units: Sequence[str] | None = None,
    realization: str | None = None,
    delay: int = 0,
) -> GeneratedC:
    """Generate the C header, source and README of ``ctrl`` sampled at ``Ts`` (module docstring).

    Parameters
    ----------
    ctrl : LinearController
        MP-ADRC, standard ADRC or the augmented PD (any realization).
    Ts : float
        Sample period, s.
    tau_max : float or sequence of n floats
        Actuator limit per axis, N m (finite).
    precision : {"double", "float"}
        The C type ``REAL`` of every number.
    prefix : str
        Prefix of every public name (a C identifier).
    plant_c : PlantC, optional
        The plant model (required when ``ctrl.feedforward == "computed-torque"``).
    source : str
        Where the design came from (the command line, the scenario file), written into the header.
    axis_units : sequence of str, optional
        Unit of each axis' coordinate (default ``"rad"``).
    realization : {"delta", "innovation"}, optional
        Default ``"innovation"`` for MP-ADRC, ``"delta"`` otherwise (module docstring).
    delay : int
        Periods between computing a torque and writing it (>= 0, default 0): with ``delay = d`` the step
        returns the torque computed ``d`` calls earlier (a delay line in the state array; module
        docstring).
    """
    if not isinstance(ctrl, LinearController):
        raise InputError(f"ctrl must be a LinearController, got {type(ctrl).__name__}")
    Ts = _v.positive(Ts, "Ts")
    if precision not in PRECISIONS:
        raise InputError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    prefix = check_prefix(prefix)
    if isinstance(delay, bool) or not isinstance(delay, (int, np.integer)) or not 0 <= delay <= 1000:
        raise InputError(f"delay must be an integer in [0, 1000] (periods), got {delay!r}")
    delay = int(delay)
    n = ctrl.n
    tmax = check_tau_max(tau_max, n)
    units = tuple(axis_units) if axis_units is not None else ("rad",) * n
    if len(units) != n:
        raise InputError(f"axis_units must have {n} entries")
    use_ff = ctrl.feedforward == "computed-torque"
    if use_ff and plant_c is None:
        raise InputError(f"{ctrl.name} adds the computed torque of Eq. (76): give the plant model (plant_c)")
    if realization is None:  # the innovation form is the modified-plant structure's (its registry entry says so)
        realization = "innovation" if _modified_plant(ctrl.name) else "delta"
    if realization not in REALIZATIONS:
        raise InputError(f"realization must be one of {', '.join(REALIZATIONS)}, got {realization!r}")
    df = delta_form(ctrl, Ts) if realization == "delta" else innovation_form(ctrl, Ts)
    from mpadrc import __version__

    ff_c = plant_c if use_ff else None  # not None exactly when use_ff (checked above)
    code, cost = _source(df, tmax, precision, prefix, ff_c, delay)
    form_txt = (
        "delta form (x += Delta x + Bd w)"
        if realization == "delta"
        else "innovation form (e = beta0 (y - r) + w2 - z1; x += Delta0 x + G e + Bd_ua tau)"
    )
    r = f"{prefix}_real"
    P = prefix.upper()
    ns = ctrl.n_states
    size = ns + n * (1 + delay)
    sz = 8 if precision == "double" else 4
    unit_txt = ", ".join(units)
    # the effort of each axis: a torque (N m) on an angle, a force (N) on a length
    efforts = tuple(effort_unit(u) for u in units)
    effort_txt = efforts[0] if len(set(efforts)) == 1 else "[" + ", ".join(efforts) + "]"
    gains = "\n".join(f" *   {ln}" for ln in design_lines(ctrl))
    layout = "\n".join(f" *   {ln}" for ln in state_layout(ctrl, effort_txt))
    if delay:
        layout += (
            f"\n *   [{ns + n}..{size - 1}] the delay line: the saturated torques of the last {delay} "
            f"period(s), oldest first ({n} per period)"
        )
    delay_txt = (
        f" * Delay: tau is the torque computed {delay} call(s) earlier (zero for the first {delay} after reset);\n"
        f" *   the controller's states are updated with the torque it computes now.\n"
        if delay
        else ""
    )
    sizes = f"{_count(n, 'axis', 'axes')}, {_count(ns, 'state', 'states')}"
    ff_txt = (
        f" * The computed torque of Eq. (76) is included in step (model: {ff_c.label}).\n" if ff_c is not None else ""
    )
    fastest = float(np.max(np.abs(np.linalg.eigvals(ctrl.A)))) if ns else 0.0
    header = f"""/* GENERATED by mpadrc {__version__} (mpadrc.export); do not edit: regenerate instead.
 *
 * Controller: {ctrl.name}, {sizes}, sampled at Ts = {Ts:.10g} s ({1.0 / Ts:.6g} Hz)
 *   by the exact zero-order hold, stepped in {form_txt}.
 * Design ({ctrl.name}):
{gains}
 * Source of the design: {source or "(library call)"}
 * Actuator limit tau_max = [{", ".join(f"{t:.10g}" for t in tmax)}] {effort_txt} per axis.
 * Fastest controller mode |lambda| = {fastest:.6g} rad/s, |lambda| Ts = {fastest * Ts:.4g}.
{ff_txt}{delay_txt} *
 * Call {prefix}_step once every Ts seconds, right after sampling y.  Arrays of {n} {r}:
 *   y       measured coordinates, {unit_txt}
 *   r       reference, same units;  r_dot  its rate (per s);  r_ddot  its acceleration (per s^2)
 *   tau     output: the applied (saturated) torque of this period, {effort_txt}; hold it until the next call
 * state: {size} {r} owned by the caller, set by {prefix}_reset before the first step:
{layout}
 * The step reads all inputs before writing tau (tau may alias an input).
 * Returns {P}_STATUS_OK, or a flag: {P}_STATUS_INPUT_NOT_FINITE (an entry of y or of a reference
 * the step reads is NaN or infinite) or {P}_STATUS_OUTPUT_NOT_FINITE (the commanded torque is not
 * finite: the state overflowed; call {prefix}_reset).  On a flag, tau is the last valid torque and the
 * state is unchanged.  Do not compile with -ffast-math (it removes the isfinite tests).
 *
 * Cost of one step: {cost.multiply_adds} multiply-adds, {cost.comparisons} comparisons"""
    if use_ff:
        header += f", {cost.feedforward_ops} operations of the computed torque (sin/cos counted once each)"
    header += f""";
 *   memory: state {cost.state_bytes} bytes, coefficients {cost.constant_bytes} bytes (in code),
 *   stack {cost.stack_bytes} bytes.  Precision: {precision} ({sz}-byte REAL).
 */
#ifndef {P}_H
#define {P}_H

typedef {precision} {r};

#define {P}_N {n}
#define {P}_STATE_SIZE {size}
#define {P}_TS {_literal(Ts, "double")}
#define {P}_STATUS_OK 0
#define {P}_STATUS_INPUT_NOT_FINITE 1
#define {P}_STATUS_OUTPUT_NOT_FINITE 2

int  {prefix}_state_size(void);     /* number of {r} in the state: {size} */
void {prefix}_reset({r} *state);    /* all states (and the held torque) to zero */
int  {prefix}_step({r} *state, const {r} *y, const {r} *r, const {r} *r_dot,
{" " * (len(prefix) + 11)}const {r} *r_ddot, {r} *tau);   /* {P}_STATUS_OK or a flag */
"""
    if ff_c is not None:
        header += "\n" + ff_c.declarations
    header += f"\n#endif /* {P}_H */\n"
    readme = f"""# {prefix}: generated {ctrl.name} controller

Generated by mpadrc {__version__} (`mpadrc export`). Source of the design: {source or "(library call)"}.

* `{prefix}.h`, `{prefix}.c`: C99, no allocation, no globals but constants, `<math.h>` only
  (`isfinite`{", sin/cos of the plant model" if use_ff else ""}).
* `{r}` is `{precision}`. Sample period Ts = {Ts:.10g} s; {sizes.replace(", ", "; ")}
  (the state array holds {size}: the states, then the last applied torque{
        f", then a delay line of {delay} period(s)" if delay else ""
    }; layout in the header).
* Every Ts: sample y, call `{prefix}_step(state, y, r, r_dot, r_ddot, tau)`, apply tau
  (already saturated to +/- [{", ".join(f"{t:.6g}" for t in tmax)}] {effort_txt}) until the next sample.{
        f"{chr(10)}  tau is the torque computed {delay} call(s) earlier (the delay line; zero at first)."
        if delay
        else ""
    }
* The step returns `{P}_STATUS_OK` (0) or a flag: a NaN or infinite input
  (`{P}_STATUS_INPUT_NOT_FINITE`) or command (`{P}_STATUS_OUTPUT_NOT_FINITE`); then tau is the last
  valid torque and the state is unchanged. Do not compile with `-ffast-math` (it removes the tests).
* Cost of one step: {cost.multiply_adds} multiply-adds, {cost.comparisons} comparisons{
        f", {cost.feedforward_ops} operations of the computed torque" if use_ff else ""
    };
  state {cost.state_bytes} B, coefficients {cost.constant_bytes} B, stack {cost.stack_bytes} B.

Compile: `cc -std=c99 -O2 -c {prefix}.c` (add `-lm` when linking).
The header documents the units, the gains and the numbers above.
"""
    word = effort_word(units)
    files = {
        f"{prefix}.h": _name_effort(header, word),
        f"{prefix}.c": _name_effort(code, word),
        f"{prefix}_README.md": _name_effort(readme, word),
    }
    return GeneratedC(
        prefix=prefix,
        precision=precision,
        Ts=Ts,
        n=n,
        n_states=ns,
        tau_max=tuple(float(t) for t in tmax),
        cost=cost,
        files=files,
        realization=realization,
        delay=delay,
    )


def _hold(n: int, ns: int, indent: str = "        ") -> list[str]:
    """Output the held torque (kept after the states) and return the status."""
    return [
        f"{indent}for (i = 0; i < {n}; ++i) {{",
        f"{indent}    tau[i] = state[{ns} + i];",
        f"{indent}}}",
        f"{indent}return status;",
    ]


def _input_guard(used: Sequence[str], n: int, ns: int, P: str) -> list[str]:
    """Step 0: a NaN or infinite entry of an input the step reads holds the last torque and the state."""
    cond = " || ".join(f"!isfinite({v}[i])" for v in used)
    return (
        [
            "    /* 0. a non-finite input (NaN, inf): the last valid torque again, the state unchanged */",
            f"    for (i = 0; i < {n}; ++i) {{",
            f"        if ({cond}) {{",
            f"            status = {P}_STATUS_INPUT_NOT_FINITE;",
            "        }",
            "    }",
            "    if (status) {",
        ]
        + _hold(n, ns)
        + ["    }"]
    )


def _output_guard(n: int, ns: int, P: str) -> list[str]:
    """A non-finite command (an overflowed state) holds the last torque and the state too."""
    return (
        [
            f"    for (i = 0; i < {n}; ++i) {{",
            "        if (!isfinite(u[i])) {",
            f"            status = {P}_STATUS_OUTPUT_NOT_FINITE;",
            "        }",
            "    }",
            "    if (status) {",
        ]
        + _hold(n, ns)
        + ["    }"]
    )


def _finish(n: int, ns: int, P: str, delay: int = 0) -> list[str]:
    """Keep the applied torque after the states (the value held on a flag), write tau, return OK; with a
    delay, the torque written is the oldest of the delay line, which shifts by one period and takes ``ua``."""
    if not delay:
        return [
            f"    for (i = 0; i < {n}; ++i) {{",
            f"        state[{ns} + i] = ua[i];",
            "        tau[i] = ua[i];",
            "    }",
            f"    return {P}_STATUS_OK;",
            "}",
        ]
    line = ns + n  # the delay line: delay periods of n torques, oldest first
    out = [
        f"    /* the delay line ({delay} period(s)): write the oldest torque, shift, enter the new one */",
        f"    for (i = 0; i < {n}; ++i) {{",
        f"        state[{ns} + i] = state[{line} + i];",
        f"        tau[i] = state[{line} + i];",
        "    }",
    ]
    if delay > 1:
        out += [
            f"    for (i = 0; i < {(delay - 1) * n}; ++i) {{",
            f"        state[{line} + i] = state[{line + n} + i];",
            "    }",
        ]
    out += [
        f"    for (i = 0; i < {n}; ++i) {{",
        f"        state[{line + (delay - 1) * n} + i] = ua[i];",
        "    }",
        f"    return {P}_STATUS_OK;",
        "}",
    ]
    return out


def _prologue(prefix: str, r: str, n: int, ns: int, tmax: np.ndarray, precision: str, delay: int = 0) -> list[str]:
    """Includes, the limits, state_size, reset and the step's signature."""
    size = ns + n * (1 + delay)
    return [
        f'#include "{prefix}.h"',
        "#include <math.h>",
        "",
        "/* Actuator limit per axis, in its effort unit (N m on an angle, N on a length: the header). */",
        f"static const {r} {prefix}_tau_max[{n}] = {{{', '.join(_literal(t, precision) for t in tmax)}}};",
        "",
        f"int {prefix}_state_size(void)",
        "{",
        f"    return {size};",
        "}",
        "",
        f"void {prefix}_reset({r} *state)",
        "{",
        "    int i;",
        f"    for (i = 0; i < {size}; ++i) {{",
        f"        state[i] = {_literal(0.0, precision)};",
        "    }",
        "}",
        "",
        f"int {prefix}_step({r} *state, const {r} *y, const {r} *r, const {r} *r_dot,",
        f"{' ' * (len(prefix) + 10)}const {r} *r_ddot, {r} *tau)",
        "{",
    ]


def _source(
    df: DeltaForm | InnovationForm,
    tmax: np.ndarray,
    precision: str,
    prefix: str,
    plant_c: PlantC | None,
    delay: int = 0,
) -> tuple[str, StepCost]:
    if isinstance(df, InnovationForm):
        return _source_innovation(df, tmax, precision, prefix, delay)
    ctrl = df.controller
    n, ns = ctrl.n, ctrl.n_states
    r = f"{prefix}_real"
    sz = 8 if precision == "double" else 4
    names = [f"state[{j}]" for j in range(ns)] + [f"{_BLOCK_VARS[b]}[{i}]" for b in INPUT_BLOCKS for i in range(n)]
    P = prefix.upper()
    lines = _prologue(prefix, r, n, ns, tmax, precision, delay) + [f"    {r} u[{n}];", f"    {r} ua[{n}];"]
    if ns:
        lines.append(f"    {r} dx[{ns}];")
    if plant_c is not None:
        lines.append(f"    {r} ff[{n}];")
    lines += ["    int i;", "    int status = 0;"]
    macs = 0
    stack = 2 * n + ns
    M_all = np.hstack([df.Cu, df.Du])
    if ns:
        M_all = np.vstack([M_all, np.hstack([df.Delta, df.Bd])])
    used = [
        _BLOCK_VARS[b]
        for k, b in enumerate(INPUT_BLOCKS)
        if b != "u_applied"
        and (
            np.any(M_all[:, ns + k * n : ns + (k + 1) * n] != 0.0)
            or (plant_c is not None and b in ("r", "r_dot", "r_ddot"))
        )
    ]
    lines += _input_guard(used, n, ns, P)
    if plant_c is not None:
        lines.append(f"    {prefix}_feedforward(r, r_dot, r_ddot, ff);")
        stack += n
    lines.append("    /* 1. commanded torque u = Cu x + Du w */")
    M_out = np.hstack([df.Cu, df.Du])
    for i in range(n):
        text, k = _row(M_out[i], names, precision)
        macs += k
        lines.append(f"    u[{i}] = {text}{f' + ff[{i}]' if plant_c is not None else ''};")
    lines += [f"    (void){v};" for v in ("y", "r", "r_dot", "r_ddot") if v not in used]
    lines += _output_guard(n, ns, P)
    lines += [
        "    /* 2. saturation: the applied torque */",
        f"    for (i = 0; i < {n}; ++i) {{",
        f"        ua[i] = u[i] > {prefix}_tau_max[i] ? {prefix}_tau_max[i]"
        f" : (u[i] < -{prefix}_tau_max[i] ? -{prefix}_tau_max[i] : u[i]);",
        "    }",
    ]
    if ns:
        lines.append("    /* 3. state update, delta form, fed the applied torque */")
        M_st = np.hstack([df.Delta, df.Bd])
        for j in range(ns):
            text, k = _row(M_st[j], names, precision)
            macs += k
            lines.append(f"    dx[{j}] = {text};")
        lines += [f"    for (i = 0; i < {ns}; ++i) {{", "        state[i] += dx[i];", "    }"]
        macs += ns
    clamp = sorted(ctrl.clamp_states)
    if clamp:
        lines.append("    /* 4. anti-windup: integrator states clamped to the actuator range of their axis */")
        for j in clamp:
            a = j % n
            lim = f"{prefix}_tau_max[{a}]"
            lines.append(f"    state[{j}] = state[{j}] > {lim} ? {lim} : (state[{j}] < -{lim} ? -{lim} : state[{j}]);")
    lines += _finish(n, ns, P, delay)
    if plant_c is not None:
        lines += ["", plant_c.definitions]
    nnz = int(np.count_nonzero(M_out[:n])) + (int(np.count_nonzero(np.hstack([df.Delta, df.Bd]))) if ns else 0)
    cost = StepCost(
        multiply_adds=macs,
        comparisons=2 * n + 2 * len(clamp) + (len(used) + 1) * n,
        feedforward_ops=plant_c.ops_feedforward if plant_c is not None else 0,
        state_bytes=(ns + n * (1 + delay)) * sz,
        constant_bytes=(nnz + n) * sz,
        stack_bytes=stack * sz,
    )
    header = f"/* GENERATED by mpadrc (mpadrc.export): {ctrl.name} at Ts = {df.Ts:.10g} s; do not edit. */\n"
    return header + "\n".join(lines) + "\n", cost


def _source_innovation(
    f: InnovationForm, tmax: np.ndarray, precision: str, prefix: str, delay: int = 0
) -> tuple[str, StepCost]:
    """The step of :class:`~mpadrc.export.delta.InnovationForm` (MP-ADRC: ``u = Cu x``, no feed-through)."""
    ctrl = f.controller
    n, ns = ctrl.n, ctrl.n_states
    r = f"{prefix}_real"
    sz = 8 if precision == "double" else 4
    xs = [f"state[{j}]" for j in range(ns)]
    P = prefix.upper()
    lines = _prologue(prefix, r, n, ns, tmax, precision, delay) + [
        f"    {r} u[{n}];",
        f"    {r} ua[{n}];",
        f"    {r} d[{n}];",
        f"    {r} e[{n}];",
        f"    {r} dx[{ns}];",
        "    int i;",
        "    int status = 0;",
        "    (void)r_dot; (void)r_ddot;",
    ]
    lines += _input_guard(("y", "r"), n, ns, P)
    lines.append("    /* 1. commanded torque u = Cu x */")
    macs = 0
    for i in range(n):
        text, k = _row(f.Cu[i], xs, precision)
        macs += k
        lines.append(f"    u[{i}] = {text};")
    lines += _output_guard(n, ns, P)
    lines += [
        "    /* 2. saturation: the applied torque */",
        f"    for (i = 0; i < {n}; ++i) {{",
        f"        ua[i] = u[i] > {prefix}_tau_max[i] ? {prefix}_tau_max[i]"
        f" : (u[i] < -{prefix}_tau_max[i] ? -{prefix}_tau_max[i] : u[i]);",
        "    }",
        "    /* 3. the ESO's innovation e = beta0 (y - r) + E x (E: +1 on w2, -1 on z_hat1) */",
        f"    for (i = 0; i < {n}; ++i) {{",
        "        d[i] = y[i] - r[i];",
        "    }",
    ]
    names_e = xs + [f"d[{i}]" for i in range(n)]
    M_e = np.hstack([f.E, f.Be])
    for i in range(n):
        text, k = _row(M_e[i], names_e, precision)
        macs += k
        lines.append(f"    e[{i}] = {text};")
    lines.append("    /* 4. state update x += Delta0 x + G e + Bd_ua ua (fed the applied torque) */")
    names_x = xs + [f"e[{i}]" for i in range(n)] + [f"ua[{i}]" for i in range(n)]
    M_x = np.hstack([f.Delta0, f.G, f.Bd_ua])
    for j in range(ns):
        text, k = _row(M_x[j], names_x, precision)
        macs += k
        lines.append(f"    dx[{j}] = {text};")
    lines += [f"    for (i = 0; i < {ns}; ++i) {{", "        state[i] += dx[i];", "    }"]
    macs += ns
    clamp = sorted(ctrl.clamp_states)
    if clamp:
        lines.append("    /* 5. anti-windup: integrator states clamped to the actuator range of their axis */")
        for j in clamp:
            lim = f"{prefix}_tau_max[{j % n}]"
            lines.append(f"    state[{j}] = state[{j}] > {lim} ? {lim} : (state[{j}] < -{lim} ? -{lim} : state[{j}]);")
    lines += _finish(n, ns, P, delay)
    nnz = int(np.count_nonzero(f.Cu)) + int(np.count_nonzero(M_e)) + int(np.count_nonzero(M_x))
    cost = StepCost(
        multiply_adds=macs + n,
        comparisons=2 * n + 2 * len(clamp) + 3 * n,
        feedforward_ops=0,
        state_bytes=(ns + n * (1 + delay)) * sz,
        constant_bytes=(nnz + n) * sz,
        stack_bytes=(4 * n + ns) * sz,
    )
    header = f"/* GENERATED by mpadrc (mpadrc.export): {ctrl.name} at Ts = {f.Ts:.10g} s; do not edit. */\n"
    return header + "\n".join(lines) + "\n", cost


def write_c(gen: GeneratedC, out_dir) -> list[Path]:
    """Write the files of ``gen`` (a :func:`generate_c` result) into ``out_dir`` (created if its parent
    exists); all or nothing.

    Returns the paths written; on an ``OSError`` the files already written (and a folder it created) are
    removed before the error is raised.
    """
    out = Path(out_dir)
    created = not out.exists()
    paths: list[Path] = []
    try:
        out.mkdir(parents=False, exist_ok=True)
        for name, text in gen.files.items():
            path = out / name
            path.write_text(text)
            paths.append(path)
    except OSError:
        for path in paths:  # all or nothing: a failed export leaves nothing behind
            path.unlink(missing_ok=True)
        if created and out.is_dir():
            out.rmdir()
        raise
    return paths
