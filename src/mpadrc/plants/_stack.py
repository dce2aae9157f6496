"""Stack-allocated arrays for the user's functions inside a compiled ``from_functions`` kernel (private).

A ``from_functions`` plant's ``inertia``, ``coriolis`` and ``gravity`` return
new arrays.  Compiled by numba as written, each call heap-allocates its
result (``NRT_MemInfo_alloc`` and a reference count), and ``np.array`` of
nested lists also allocates one list per row: about 12 heap allocations per
RK4 period, where the generated ``from_symbolic`` kernel allocates none.
numba has no escape analysis, and LLVM cannot remove the calls to the
allocator.

What this module buys, against the standard tool it replaces (numba
compiling the same functions as written: ``mechanical._STACKIFY = False``):
``benchmarks/bench_stack.py`` runs the engine on the two-link arm written
with filled ``np.empty`` and with ``np.array`` of nested lists, and on a
4-axis plant with ``np.zeros``, ``np.array`` and an external force, with
the rewrite on and off in alternation.  Every one runs more controller
periods per second with it: by the most for nested lists (which plain
numba builds as heap lists, one per row, before the array), by the least
for the 4-axis plant, whose per-period work outside the user's functions is
larger.  Compile time and a cached process's start are the same within the
noise.  The figures, with
their spread and machine load, are in ``benchmarks/README.md``.

:func:`stackify` makes a *copy* of a user function in which

* ``np.empty``, ``np.zeros`` and ``np.array`` (whatever the user's name for
  numpy, or the functions imported by name) with a shape known at compile
  time (integer constants or tuples of them; float64 only) give an array
  whose buffer is in the *caller's* stack frame: :func:`stack_array`, an
  intrinsic that emits an ``alloca`` in the entry block of the function being
  compiled, with a null meminfo (so no reference counting);
* list displays given to ``np.array`` become tuple displays (same values;
  numba builds tuples without allocating), when the function's source is
  available (``inspect.getsource``).

Anything else (a shape known only at run time, another dtype, other numpy
functions) is numpy's own function, unchanged.  A function that calls one of
the three inside a loop (or, without source, has any loop) is left alone:
one call site has one stack buffer, which a loop would hand out again.

Safety: a stack array is valid only while the function that compiled the
``alloca`` runs.  The copies are only ever used inlined
(``njit(inline="always")``) into a kernel that reads the arrays and writes
scalars into its ``out`` argument, so the arrays never outlive the kernel's
frame.  A copy must never be called from Python or from a non-inlined call
(its result would point into a dead frame); :mod:`mpadrc.plants.mechanical`
checks the compiled kernel against the plain-Python kernel before using it.
"""

from __future__ import annotations
import __future__

import ast
import copy
import dis
import inspect
import sys
import textwrap
import types as pytypes
from collections.abc import Callable
from typing import Any

import llvmlite.ir as llir
import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, overload
from numba.np import arrayobj

__all__ = ["stack_array", "stackify", "stackify_source"]


@intrinsic
def stack_array(typingctx, shape):
    """A C-contiguous float64 array of literal ``shape`` in the caller's stack frame (null meminfo).

    ``shape`` is a tuple of integer literals (1 or 2 dimensions); other
    shapes do not type (the overloads below then use numpy's functions).
    """
    dims = _literal_dims(shape)
    if dims is None:
        return None
    ndim = len(dims)
    arrty = types.Array(types.float64, ndim, "C")

    def codegen(context, builder, sig, args):
        size = 1
        for d in dims:
            size *= d
        buf = cgutils.alloca_once(builder, context.get_value_type(types.float64), size=max(size, 1))
        ary = context.make_array(arrty)(context, builder)
        intp = context.get_value_type(types.intp)
        strides, acc = [], 8
        for d in reversed(dims):
            strides.insert(0, llir.Constant(intp, acc))
            acc *= d
        arrayobj.populate_array(
            ary,
            data=buf,
            shape=[llir.Constant(intp, d) for d in dims],
            strides=strides,
            itemsize=llir.Constant(intp, 8),
            meminfo=None,
        )
        return ary._getvalue()

    return arrty(shape), codegen


def _members(tup: types.Type) -> tuple[types.Type, ...]:
    """The member types of the numba tuple type ``tup`` (a ``types.BaseTuple``)."""
    # every concrete BaseTuple (UniTuple, Tuple and their named and star-arg forms) iterates over its
    # members; numba declares __iter__ on those subclasses only, not on BaseTuple itself
    return tuple(tup)  # type: ignore[arg-type]  # numba: BaseTuple declares no __iter__ (see above)


def _literal_dims(shape) -> tuple[int, ...] | None:
    """The dimensions of a literal shape type (int literal or tuple of them), 1-2 dims, else None."""
    items: tuple[types.Type, ...]
    if isinstance(shape, types.IntegerLiteral):
        items = (shape,)
    elif isinstance(shape, types.BaseTuple) and len(shape) in (1, 2):
        items = _members(shape)
    else:
        return None
    literals = [t for t in items if isinstance(t, types.IntegerLiteral) and t.literal_value >= 0]
    if len(literals) != len(items):
        return None
    return tuple(int(t.literal_value) for t in literals)


def _is_float64_dtype(dtype) -> bool:
    if dtype is None or isinstance(dtype, (types.NoneType, types.Omitted)):
        return getattr(dtype, "value", None) in (None, float, np.float64)
    if isinstance(dtype, types.NumberClass):
        return dtype.instance_type == types.float64
    if isinstance(dtype, types.Function):  # the builtin float
        return getattr(dtype, "typing_key", None) is float
    return False


# ---------------------------------------------------------------------------- numpy stand-ins
def empty(shape, dtype=None):  # pragma: no cover - only called compiled
    """Stand-in for ``np.empty`` inside a stackified function."""
    raise NotImplementedError


def zeros(shape, dtype=None):  # pragma: no cover - only called compiled
    """Stand-in for ``np.zeros`` inside a stackified function."""
    raise NotImplementedError


def array(obj, dtype=None):  # pragma: no cover - only called compiled
    """Stand-in for ``np.array`` inside a stackified function."""
    raise NotImplementedError


def _literal_shape_of(shape):
    return _literal_dims(shape) if _is_shape(shape) else None


def _is_shape(shape):
    return isinstance(shape, (types.IntegerLiteral, types.BaseTuple))


@overload(empty, prefer_literal=True, inline="always")
def _ov_empty(shape, dtype=None):
    if _literal_shape_of(shape) is not None and _is_float64_dtype(dtype):

        def impl(shape, dtype=None):
            return stack_array(shape)

        return impl

    def heap(shape, dtype=None):
        return np.empty(shape, dtype)

    return heap if not _is_float64_dtype(dtype) else (lambda shape, dtype=None: np.empty(shape))


@overload(zeros, prefer_literal=True, inline="always")
def _ov_zeros(shape, dtype=None):
    if _literal_shape_of(shape) is not None and _is_float64_dtype(dtype):

        def impl(shape, dtype=None):
            a = stack_array(shape)
            a[...] = 0.0
            return a

        return impl

    def heap(shape, dtype=None):
        return np.zeros(shape, dtype)

    return heap if not _is_float64_dtype(dtype) else (lambda shape, dtype=None: np.zeros(shape))


def _tuple_dims(obj) -> tuple[int, ...] | None:
    """(r,) or (r, c) for a flat or nested tuple of real scalars, at least one a float (numpy then makes
    float64), else None."""
    real = (types.Integer, types.Float, types.Boolean)
    if not isinstance(obj, types.BaseTuple) or len(obj) == 0:
        return None
    dims: tuple[int, ...]
    members = _members(obj)
    if all(isinstance(t, real) for t in members):
        dims, items = (len(obj),), list(members)
    elif all(isinstance(t, types.BaseTuple) for t in members):
        rows = [_members(t) for t in members]
        cols = {len(r) for r in rows}
        items = [e for r in rows for e in r]
        if len(cols) != 1 or not all(isinstance(e, real) for e in items):
            return None
        dims = (len(obj), cols.pop())
    else:
        return None
    return dims if any(isinstance(e, types.Float) for e in items) else None


_ARRAY_IMPLS: dict[tuple[int, ...], Callable] = {}


def _array_impl(dims: tuple[int, ...]) -> Callable:
    """``impl(obj, dtype=None)`` filling a stack array of ``dims`` from a (nested) tuple, element by element."""
    if dims not in _ARRAY_IMPLS:
        if len(dims) == 1:
            fill = [f"    a[{i}] = obj[{i}]" for i in range(dims[0])]
            shape = f"({dims[0]},)"
        else:
            fill = [f"    a[{i}, {j}] = obj[{i}][{j}]" for i in range(dims[0]) for j in range(dims[1])]
            shape = f"({dims[0]}, {dims[1]})"
        src = "\n".join(["def impl(obj, dtype=None):", f"    a = stack_array({shape})", *fill, "    return a"])
        ns = {"stack_array": stack_array}
        exec(compile(src + "\n", f"<mpadrc stack array {dims}>", "exec"), ns)
        _ARRAY_IMPLS[dims] = ns["impl"]
    return _ARRAY_IMPLS[dims]


@overload(array, prefer_literal=False, inline="always")
def _ov_array(obj, dtype=None):
    dims = _tuple_dims(obj)
    if dims is not None and _is_float64_dtype(dtype):
        return _array_impl(dims)
    if _is_float64_dtype(dtype):
        return lambda obj, dtype=None: np.array(obj)

    def heap(obj, dtype=None):
        return np.array(obj, dtype)

    return heap


_FUTURE_FLAGS = 0
for _f in __future__.all_feature_names:
    _FUTURE_FLAGS |= getattr(__future__, _f).compiler_flag

_STANDINS: dict[Callable[..., Any], Callable[..., Any]] = {np.empty: empty, np.zeros: zeros, np.array: array}


def _shim_numpy() -> pytypes.ModuleType:
    mod = pytypes.ModuleType("numpy")  # numba types a module's attributes by their values
    mod.__dict__.update({k: v for k, v in vars(np).items() if not k.startswith("__")})
    mod.__dict__.update(empty=empty, zeros=zeros, array=array)
    # the engine's on-disk loop cache fingerprints referenced modules by their file: this one's is this file,
    # so an edit of the stand-ins here invalidates loops compiled with them
    mod.__file__ = __file__
    return mod


_SHIM = _shim_numpy()


class _ListsToTuples(ast.NodeTransformer):
    """Inside ``<numpy>.array(...)`` / ``array(...)`` calls, turn list displays into tuple displays."""

    def __init__(self, array_names: set[str], numpy_names: set[str]):
        self.array_names, self.numpy_names = array_names, numpy_names
        self.changed = False

    def _is_array_call(self, node: ast.Call) -> bool:
        f = node.func
        if isinstance(f, ast.Name):
            return f.id in self.array_names
        return (
            isinstance(f, ast.Attribute)
            and f.attr == "array"
            and isinstance(f.value, ast.Name)
            and f.value.id in self.numpy_names
        )

    def _tuples(self, node):
        if isinstance(node, ast.List):
            self.changed = True
            return ast.copy_location(ast.Tuple(elts=[self._tuples(e) for e in node.elts], ctx=ast.Load()), node)
        return node

    def visit_Call(self, node: ast.Call):
        self.generic_visit(node)
        if self._is_array_call(node) and node.args:
            node.args[0] = self._tuples(node.args[0])
        return node


def _source_def(fn: pytypes.FunctionType) -> ast.FunctionDef | None:
    """The ``def`` of ``fn`` parsed from its source, or None when there is none or it is not ``fn``'s.

    The source must be the function's own: compiled unchanged, it gives the
    same instructions and constants (a file edited since, a lambda, or code
    run from a string do not).
    """
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
    except Exception:  # noqa: BLE001 - no source, or source inspect cannot tokenize
        return None
    if len(tree.body) != 1 or not isinstance(tree.body[0], ast.FunctionDef) or tree.body[0].name != fn.__name__:
        return None
    fdef = tree.body[0]
    fdef.decorator_list = []
    same = _compile_def(copy.deepcopy(fdef), fn)
    if same is None or _instructions(same) != _instructions(fn.__code__) or same.co_consts != fn.__code__.co_consts:
        return None
    return fdef


_LOOPS = (ast.For, ast.AsyncFor, ast.While, ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp)


def _standin_in_loop(fdef: ast.FunctionDef, numpy_names: set[str], standin_names: set[str]) -> bool:
    """Whether a stand-in (``<numpy>.empty/zeros/array`` or a name bound to one) is called inside a loop.

    One call site has one stack buffer: called again in a loop it would hand
    out the same memory, so an array kept from an earlier iteration would change.
    """
    for loop in (n for n in ast.walk(fdef) if isinstance(n, _LOOPS)):
        for node in ast.walk(loop):
            if not isinstance(node, ast.Call):
                continue
            f = node.func
            if isinstance(f, ast.Name) and f.id in standin_names:
                return True
            if (
                isinstance(f, ast.Attribute)
                and f.attr in ("empty", "zeros", "array")
                and isinstance(f.value, ast.Name)
                and f.value.id in numpy_names
            ):
                return True
    return False


def _has_loop(code: pytypes.CodeType) -> bool:
    """Whether ``code`` or a code object nested in it (a comprehension) jumps backwards or iterates."""
    if any(
        i.opname in ("FOR_ITER", "JUMP_BACKWARD", "JUMP_BACKWARD_NO_INTERRUPT")
        or (i.opname.startswith("JUMP") and isinstance(i.argval, int) and i.argval <= i.offset)
        for i in dis.get_instructions(code)
    ):
        return True
    return any(_has_loop(c) for c in code.co_consts if isinstance(c, pytypes.CodeType))


def _rewrite_lists(fdef: ast.FunctionDef, fn: pytypes.FunctionType, numpy_names: set[str], array_names: set[str]):
    """The code object of ``fn`` with list displays inside ``np.array`` as tuples, or None (nothing to change)."""
    tr = _ListsToTuples(array_names, numpy_names)
    tr.visit(fdef)
    if not tr.changed:
        return None
    return _compile_def(fdef, fn)


def _instructions(code: pytypes.CodeType) -> list[tuple[str, str]]:
    """``(opname, argrepr)`` of ``code``, with the two forms of a method call on a global made one.

    CPython 3.11 compiles ``np.cos(x)`` either as ``LOAD_GLOBAL np; LOAD_METHOD cos`` or as ``LOAD_GLOBAL
    NULL + np; LOAD_ATTR cos`` (seen for the same source); both mean the same thing.  Jump targets are
    compared as instruction indices, since the two forms differ in size.
    """
    ins = list(dis.get_instructions(code))
    index = {i.offset: k for k, i in enumerate(ins)}  # jump targets by instruction index (the forms differ in size)
    jumps = set(dis.hasjrel) | set(dis.hasjabs)
    return [
        (
            "LOAD_ATTR" if i.opname == "LOAD_METHOD" else i.opname,
            f"-> {index.get(i.argval)}" if i.opcode in jumps else i.argrepr.removeprefix("NULL + "),
        )
        for i in ins
    ]


def _compile_def(fdef: ast.FunctionDef, fn: pytypes.FunctionType):
    """The code object of ``fdef`` compiled with ``fn``'s free variables as free variables, or None."""
    free = fn.__code__.co_freevars
    # wrap in an outer function so the free variables stay free variables (same closure cells)
    since_312: dict[str, Any] = {"type_params": []} if sys.version_info >= (3, 12) else {}  # a 3.12 field
    outer = ast.FunctionDef(
        name="__mpadrc_outer__",
        args=ast.arguments(
            posonlyargs=[],
            args=[ast.arg(arg=v) for v in free],
            vararg=None,
            kwonlyargs=[],
            kw_defaults=[],
            kwarg=None,
            defaults=[],
        ),
        body=[fdef, ast.Return(value=ast.Name(id=fdef.name, ctx=ast.Load()))],
        decorator_list=[],
        returns=None,
        **since_312,
    )
    module = ast.fix_missing_locations(ast.Module(body=[outer], type_ignores=[]))
    try:
        filename = inspect.getsourcefile(fn) or "<mpadrc rewritten>"
        code = compile(module, filename, "exec", flags=fn.__code__.co_flags & _FUTURE_FLAGS, dont_inherit=True)
    except (SyntaxError, TypeError, ValueError):
        return None
    outer_code = next(c for c in code.co_consts if isinstance(c, pytypes.CodeType))
    inner = next(c for c in outer_code.co_consts if isinstance(c, pytypes.CodeType) and c.co_name == fn.__name__)
    if inner.co_freevars != free:
        return None
    return inner


def stackify(fn: Callable) -> Callable | None:
    """A copy of ``fn`` whose literal-shape float64 ``np.empty/zeros/array`` live on the caller's stack.

    Returns None when ``fn`` is not a plain Python function or references
    numpy in no way this understands (then use ``fn`` as it is).  The copy
    must only be compiled inlined into a kernel (module docstring).
    """
    got = stackify_source(fn)
    return None if got is None else got[0]


def stackify_source(fn: Callable) -> tuple[pytypes.FunctionType, ast.FunctionDef | None] | None:
    """:func:`stackify`'s copy of ``fn`` and the ``def`` its code is compiled from (None: no source).

    The ``def`` (decorators removed, list displays inside ``np.array`` as
    tuples where the copy has them) compiles, with the copy's globals and
    closure, to the copy's code: :mod:`mpadrc.plants.mechanical` writes it
    into the generated module of a cached ``from_functions`` kernel.
    """
    if not isinstance(fn, pytypes.FunctionType):
        return None
    code = fn.__code__
    glb = fn.__globals__
    new_glb = dict(glb)
    numpy_names, array_names, standin_names = set(), set(), set()
    touched = False
    for name in code.co_names:
        if name not in glb:
            continue
        val = glb[name]
        if val is np:
            new_glb[name] = _SHIM
            numpy_names.add(name)
            touched = True
        elif any(val is k for k in _STANDINS):
            new_glb[name] = next(v for k, v in _STANDINS.items() if val is k)
            standin_names.add(name)
            if val is np.array:
                array_names.add(name)
            touched = True
    cells = []
    for name, cell in zip(code.co_freevars, fn.__closure__ or (), strict=True):
        try:
            val = cell.cell_contents
        except ValueError:
            return None
        if val is np:
            cells.append(pytypes.CellType(_SHIM))
            numpy_names.add(name)
            touched = True
        elif any(val is k for k in _STANDINS):
            cells.append(pytypes.CellType(next(v for k, v in _STANDINS.items() if val is k)))
            standin_names.add(name)
            if val is np.array:
                array_names.add(name)
            touched = True
        else:
            cells.append(cell)
    if not touched:
        return None
    fdef = _source_def(fn)
    if fdef is None:
        if _has_loop(code):  # cannot tell whether a stand-in is called in the loop: leave the function alone
            return None
        new_code = code
    else:
        if _standin_in_loop(fdef, numpy_names, standin_names):
            return None
        rewritten = copy.deepcopy(fdef)
        changed = _rewrite_lists(rewritten, fn, numpy_names, array_names)
        if changed is not None:
            new_code, fdef = changed, rewritten
        else:
            new_code = code
    out = pytypes.FunctionType(new_code, new_glb, fn.__name__, fn.__defaults__, tuple(cells) or None)
    out.__kwdefaults__ = fn.__kwdefaults__
    out.__qualname__ = fn.__qualname__
    out.__module__ = fn.__module__
    return out, fdef
