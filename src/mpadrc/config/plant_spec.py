"""Naming a plant in a file or on the command line: the ``[plant]`` table and ``--plant NAME|FILE:FACTORY``.

One resolver for scenario, study and campaign files and for the commands (``simulate``, ``model``, ``sweep``,
``report``): :func:`parse_plant` validates a ``[plant]`` table (or a ``--plant`` string) into a frozen
:class:`PlantSpec`, :meth:`PlantSpec.build` makes the plant, and :func:`plant_from_spec` does both.

Three ways to name a plant (exactly one per table)::

    [plant]                                   # a plant by name (mpadrc.plants.available())
    name = "two-link-arm"
    params = "kelly2005-pelican"              # its parameter set (optional: the plant's default)
    variant = "..."                           # the plant's variant option, for a plant with several models
    options = { ... }                         # further keyword options of the plant (optional)

    [plant]                                   # the user's own plant, built by a factory function
    factory = "arm.py:make_plant"             # FILE.py:FUNCTION, the file relative to the TOML file,
    # factory = "mypkg.plants:make_plant"     # or an importable MODULE:FUNCTION
    params = "my-set"                         # optional: passed as make_plant(params=...)
    options = { ... }                         # optional: further keyword arguments of the factory

    [plant]                                   # the linear plant of Eq. (21): x'' = -A1 x' - A0 x + G + B tau
    kind = "linear"
    B = [[...], [...]]                        # n x n, required
    A1 = [[...]]                              # n x n, default 0
    A0 = [[...]]                              # n x n, default 0
    G = [...]                                 # n-vector, default 0

The command-line form ``--plant SPEC [--params SET]`` takes ``NAME`` or ``FILE.py:FUNCTION`` or
``MODULE:FUNCTION`` (a file relative to the current directory).  Every bad value raises
:class:`~mpadrc.errors.ConfigError` with one line naming the key (``[plant] name: unknown plant 'wnig';
valid: ...``).  A factory must return an object of the plant protocol (:class:`mpadrc.plants.protocol.Plant`).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import inspect
import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from mpadrc.errors import ConfigError, InputError

__all__ = ["PlantSpec", "parse_plant", "plant_from_spec", "builtin_plants", "PLANT_KEYS", "check_plant"]

#: Keys of a ``[plant]`` table, by kind.
PLANT_KEYS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "builtin": ("name", "params", "variant", "options"),
        "factory": ("factory", "params", "options"),
        "linear": ("kind", "B", "A1", "A0", "G", "axis_names"),
    }
)
_ALL_KEYS = tuple(sorted({k for keys in PLANT_KEYS.values() for k in keys}))
_PROTOCOL = ("n", "acceleration", "linearize", "kernel")


def builtin_plants() -> dict[str, tuple[str, ...]]:
    """The built-in plant names and their parameter sets (:func:`mpadrc.plants.available`)."""
    from mpadrc.plants.registry import available

    return dict(available())


def _make_builtin(name: str, params: str | None, options: Mapping[str, Any]) -> Any:
    from mpadrc.plants.registry import plant

    return plant(name, params, **options)


@dataclass(frozen=True)
class PlantSpec:
    """A validated plant name (plain data: picklable, JSON-able with :meth:`as_dict`).

    Attributes
    ----------
    kind : {"builtin", "factory", "linear"}
    name : str or None
        The built-in plant's name.
    params : str or None
        The parameter set (a built-in plant's set, or passed to the factory as ``params=``).
    options : mapping
        Keyword options of the built-in plant or of the factory (``variant`` is one).
    factory : str or None
        ``"FILE.py:FUNCTION"`` or ``"MODULE:FUNCTION"`` as written.
    base_dir : str or None
        The folder a factory file is relative to (the TOML file's folder).
    matrices : mapping or None
        ``B``, ``A1``, ``A0`` (n x n lists) and ``G`` (n list) of a linear plant.
    where : str
        The label that error messages start with (``"[plant]"``, ``"--plant"``).
    """

    kind: str
    name: str | None = None
    params: str | None = None
    options: Mapping[str, Any] = field(default_factory=dict)
    factory: str | None = None
    base_dir: str | None = None
    matrices: Mapping[str, Any] | None = None
    where: str = "[plant]"

    # ------------------------------------------------------------------ views
    @property
    def factory_file(self) -> bool:
        """Whether the plant is built by a factory in a file (``FILE.py:FUNCTION``), not in an importable module."""
        return self.kind == "factory" and _is_file(str(self.factory or "").rpartition(":")[0])

    @property
    def label(self) -> str:
        """A short name: ``"two-link-arm kelly2005-pelican"``, ``"arm.py:make_plant"``, ``"linear n=2"``."""
        if self.kind == "linear":
            return f"linear n={len(self._linear_matrices()['B'])}"
        head = self.name if self.kind == "builtin" else self.factory
        return f"{head} {self.params}" if self.params else str(head)

    def _linear_matrices(self) -> Mapping[str, Any]:
        """``matrices`` of a ``"linear"`` spec (:func:`parse_plant` sets them for that kind)."""
        assert self.matrices is not None, "a linear PlantSpec carries its matrices"
        return self.matrices

    def with_params(self, params: str | None) -> PlantSpec:
        """The same plant with another parameter set (validated when built)."""
        from dataclasses import replace

        if self.kind == "linear" and params is not None:
            raise ConfigError(f"{self.where} params: a linear plant given by matrices has no parameter sets")
        return replace(self, params=params)

    def as_dict(self) -> dict[str, Any]:
        """The table as it would be written in a file (JSON-ready)."""
        if self.kind == "linear":
            return {"kind": "linear", **{k: v for k, v in self._linear_matrices().items()}}
        d: dict[str, Any] = {"name": self.name} if self.kind == "builtin" else {"factory": self.factory}
        if self.params is not None:
            d["params"] = self.params
        opts = dict(self.options)
        if self.kind == "builtin" and "variant" in opts:
            d["variant"] = opts.pop("variant")
        if opts:
            d["options"] = opts
        return d

    # ------------------------------------------------------------------ build
    def build(self, **extra: Any) -> Any:
        """Make the plant (``extra``: more keyword options of the plant).

        Raises
        ------
        ConfigError
            Unknown name or parameter set, a factory that cannot be loaded or returns no plant, bad matrices:
            one line naming the key.
        """
        opts = {**dict(self.options), **extra}
        if self.kind == "linear":
            return _linear_plant(self)
        if self.kind == "builtin":
            assert self.name is not None, "a builtin PlantSpec carries its name"  # parse_plant sets it
            try:
                plant = _make_builtin(self.name, self.params, opts)
            except InputError as exc:
                raise ConfigError(f"{self.where} {_key_of(str(exc), opts)}: {exc}") from None
            except TypeError as exc:
                raise ConfigError(f"{self.where} options: {self.name}: {exc}") from None
            return check_plant(plant, f"{self.where} name")
        fn = _load_factory(self)
        kwargs = dict(opts)
        if self.params is not None:
            kwargs["params"] = self.params
        try:
            inspect.signature(fn).bind(**kwargs)
        except TypeError as exc:
            raise ConfigError(
                f"{self.where} factory: {self.factory} cannot be called with {sorted(kwargs) or 'no arguments'}: {exc}"
            ) from None
        except ValueError:  # no signature to inspect (a builtin): let the call say
            pass
        try:
            plant = fn(**kwargs)
        except InputError as exc:
            raise ConfigError(f"{self.where} factory: {self.factory}: {exc}") from None
        except Exception as exc:
            if not _raised_by_user_code(exc):  # raised inside mpadrc, below the factory: a bug of ours, not input
                raise
            raise ConfigError(f"{self.where} factory: {self.factory} raised {_where(exc, None)}") from None
        return check_plant(plant, f"{self.where} factory")


def _raised_by_user_code(exc: BaseException) -> bool:
    """Whether ``exc``, raised by a call into a user's factory, comes from the user's code (their file, or a
    library it called) rather than from mpadrc code the factory called: no mpadrc frame below the factory's."""
    import traceback

    package = Path(__file__).resolve().parents[1]
    frames = traceback.extract_tb(exc.__traceback__)[1:]  # [0] is this module's call of the factory
    ours = [i for i, f in enumerate(frames) if Path(f.filename).resolve().is_relative_to(package)]
    return not ours


def _key_of(message: str, options: Mapping[str, Any]) -> str:
    """The ``[plant]`` key a plant's own error message is about (an option it names, the set, else the name)."""
    for key in options:
        if key in message:
            return key if key == "variant" else "options"
    return "params" if "param" in message else "name"


def check_plant(plant: Any, where: str) -> Any:
    """``plant`` if it offers the plant protocol (``n``, ``acceleration``, ``linearize``, ``kernel``), else a
    ConfigError labelled ``where``."""
    missing = [a for a in _PROTOCOL if not hasattr(plant, a)]
    if missing:
        raise ConfigError(
            f"{where}: returned a {type(plant).__name__}, not a plant (missing "
            f"{', '.join(missing)}; see mpadrc.plants.protocol.Plant)"
        )
    n = plant.n
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ConfigError(f"{where}: the plant's n must be an integer >= 1, got {n!r}")
    return plant


# ---------------------------------------------------------------- factories
def _where(exc: BaseException, path: Path | None) -> str:
    """``ExcType: message (FILE line N)`` for an exception raised by a user's plant file or module."""
    import traceback

    msg = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    if isinstance(exc, SyntaxError):  # the compiler's message already names the file and line (no user frame)
        return f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__
    frames = traceback.extract_tb(exc.__traceback__)
    # only the user's own frames locate the error: importlib's frozen frames say nothing to a user
    own = [f for f in frames if (path is None or Path(f.filename).resolve() == path) and not f.filename.startswith("<")]
    loc = f" ({Path(own[-1].filename).name} line {own[-1].lineno})" if own else ""
    return f"{type(exc).__name__}{': ' + msg if msg else ''}{loc}"


def _is_file(target: str) -> bool:
    """Whether the part of ``TARGET:FUNCTION`` before the colon names a file (``.py``, or a path), not a module."""
    return target.endswith(".py") or "/" in target or "\\" in target


def _load_factory(spec: PlantSpec) -> Any:
    text = spec.factory
    assert text is not None, "a factory PlantSpec carries its factory"  # parse_plant sets it
    target, _, func = text.rpartition(":")
    w = f"{spec.where} factory"
    if not target or not func or not func.isidentifier():
        raise ConfigError(f"{w}: must be 'FILE.py:FUNCTION' or 'MODULE:FUNCTION', got {text!r}")
    if _is_file(target):
        path = Path(target)
        if not path.is_absolute():
            path = Path(spec.base_dir or ".") / path
        path = path.resolve()
        if not path.is_file():
            raise ConfigError(f"{w}: file not found: {target!r} (relative to {spec.base_dir or 'the current folder'})")
        mod_name = "mpadrc_user_plant_" + hashlib.sha256(str(path).encode()).hexdigest()[:16]
        module = sys.modules.get(mod_name)
        if module is None:
            loader_spec = importlib.util.spec_from_file_location(mod_name, path)
            if loader_spec is None or loader_spec.loader is None:
                raise ConfigError(f"{w}: cannot load {target!r} as a Python module")
            module = importlib.util.module_from_spec(loader_spec)
            sys.modules[mod_name] = module
            # The file's folder is importable while (and after) it loads, as for `python FILE.py`: a plant
            # file may import the modules beside it.
            if str(path.parent) not in sys.path:
                sys.path.insert(0, str(path.parent))
            try:
                loader_spec.loader.exec_module(module)
            except (KeyboardInterrupt, SystemExit):
                sys.modules.pop(mod_name, None)
                raise
            except Exception as exc:  # the user's file failed: say where, in one line
                sys.modules.pop(mod_name, None)
                raise ConfigError(f"{w}: error while importing {target!r}: {_where(exc, path)}") from exc
    else:
        if not all(part.isidentifier() for part in target.split(".")):
            raise ConfigError(f"{w}: {target!r} is neither a .py file nor a module name")
        # A module beside the naming file (or in the current folder for a command-line --plant) is found, as
        # `python -m` would find it; it goes last on the path so it never shadows an installed module.
        here = str(Path(spec.base_dir or ".").resolve())
        if here not in sys.path:
            sys.path.append(here)
        try:
            module = importlib.import_module(target)
        except ModuleNotFoundError as exc:
            raise ConfigError(f"{w}: module not found: {exc.name!r}") from None
        except Exception as exc:
            raise ConfigError(f"{w}: error while importing {target!r}: {_where(exc, None)}") from exc
    fn = getattr(module, func, None)
    if not callable(fn):
        raise ConfigError(f"{w}: {target!r} has no function {func!r}")
    return fn


# ---------------------------------------------------------------- linear plants
def _matrix(where: str, key: str, value: Any, n: int | None) -> list[list[float]]:
    w = f"{where} {key}"
    if not isinstance(value, list) or not value or not all(isinstance(r, list) for r in value):
        raise ConfigError(f"{w}: must be a matrix (a list of rows), got {value!r}")
    rows = len(value)
    size = rows if n is None else n
    if rows != size or any(len(r) != size for r in value):
        raise ConfigError(
            f"{w}: must be a square {size} x {size} matrix, got {rows} rows of "
            f"{sorted({len(r) for r in value})} entries"
        )
    out = []
    for r in value:
        row = []
        for v in r:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(f"{w}: entries must be finite numbers, got {v!r}")
            row.append(float(v))
        out.append(row)
    return out


def _parse_linear(raw: Mapping[str, Any], where: str) -> dict[str, Any]:
    if "B" not in raw:
        raise ConfigError(f'{where} B: required for kind = "linear" (the n x n input matrix)')
    B = _matrix(where, "B", raw["B"], None)
    n = len(B)
    if abs(np.linalg.det(np.asarray(B))) == 0.0 or np.linalg.cond(np.asarray(B)) > 1e12:
        raise ConfigError(f"{where} B: must be invertible (condition number {np.linalg.cond(np.asarray(B)):.3g})")
    out: dict[str, Any] = {"B": B}
    for key in ("A1", "A0"):
        out[key] = _matrix(where, key, raw[key], n) if key in raw else [[0.0] * n for _ in range(n)]
    G = raw.get("G", [0.0] * n)
    if (
        not isinstance(G, list)
        or len(G) != n
        or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in G)
    ):
        raise ConfigError(f"{where} G: must be a list of {n} finite numbers (constant G of Eq. (21)), got {G!r}")
    out["G"] = [float(v) for v in G]
    if "axis_names" in raw:
        names = raw["axis_names"]
        if (
            not isinstance(names, list)
            or len(names) != n
            or not all(isinstance(s, str) and s for s in names)
            or len(set(names)) != n
        ):
            raise ConfigError(f"{where} axis_names: must be {n} distinct non-empty strings, got {names!r}")
        out["axis_names"] = list(names)
    return out


def _linear_plant(spec: PlantSpec) -> Any:
    from mpadrc.plants.linear import LinearPlant

    m = spec._linear_matrices()
    kwargs: dict[str, Any] = {k: np.asarray(m[k], dtype=float) for k in ("A1", "A0", "B", "G")}
    if "axis_names" in m:
        kwargs["axis_names"] = tuple(m["axis_names"])
    try:
        return LinearPlant(**kwargs)
    except InputError as exc:
        raise ConfigError(f"{spec.where} B: {exc}") from None


# ---------------------------------------------------------------- parsing
def _string(where: str, key: str, value: Any) -> str:
    if not isinstance(value, str) or not value:
        raise ConfigError(f"{where} {key}: must be a non-empty string, got {value!r}")
    return value


def parse_plant(
    raw: Mapping[str, Any] | str,
    *,
    params: str | None = None,
    base_dir: str | Path | None = None,
    where: str = "[plant]",
) -> PlantSpec:
    """Validate a ``[plant]`` table or a ``--plant`` string into a :class:`PlantSpec` (does not build it).

    Parameters
    ----------
    raw : mapping or str
        The table (module docstring), or ``NAME`` / ``FILE.py:FUNCTION`` / ``MODULE:FUNCTION``.
    params : str, optional
        A parameter set replacing the table's ``params`` (``--params``).
    base_dir : str or Path, optional
        The folder a factory file is relative to (the TOML file's folder; default the current folder).
    where : str
        The label that error messages start with.

    Raises
    ------
    ConfigError
        Unknown key, wrong type, or an impossible value; the message names the key.  Unknown built-in names
        and parameter sets are caught here too (the registry lists them).
    """
    base = None if base_dir is None else str(Path(base_dir))
    if isinstance(raw, str):
        text = _string(where, "", raw).strip() if raw else raw
        if not text:
            raise ConfigError(f"{where}: must name a plant")
        raw = {"factory": text} if ":" in text else {"name": text}
        if params is not None:
            raw["params"] = params
        params = None
    if not isinstance(raw, Mapping):
        raise ConfigError(f"{where} must be a table")
    given = [k for k in ("name", "factory", "kind") if k in raw]
    if len(given) != 1:
        raise ConfigError(
            f"{where}: give exactly one of name (a built-in plant), factory (FILE.py:FUNCTION or "
            f'MODULE:FUNCTION) or kind = "linear"; got {given or "none"}'
        )
    kind = {"name": "builtin", "factory": "factory", "kind": "linear"}[given[0]]
    if kind == "linear" and raw["kind"] != "linear":
        raise ConfigError(f'{where} kind: must be "linear" (other plants: name or factory), got {raw["kind"]!r}')
    for key in raw:
        if key not in PLANT_KEYS[kind]:
            if key in _ALL_KEYS:
                raise ConfigError(
                    f"{where} {key}: does not apply to a plant given by {given[0]}; valid: "
                    f"{', '.join(PLANT_KEYS[kind])}"
                )
            raise ConfigError(f"{where} {key}: unknown key; valid: {', '.join(PLANT_KEYS[kind])}")
    if kind == "linear":
        if params is not None:
            raise ConfigError(f"{where} params: a linear plant given by matrices has no parameter sets")
        return PlantSpec(kind="linear", matrices=MappingProxyType(_parse_linear(raw, where)), where=where)
    options = raw.get("options", {})
    if not isinstance(options, Mapping) or not all(isinstance(k, str) and k.isidentifier() for k in options):
        raise ConfigError(f"{where} options: must be a table of keyword options, got {options!r}")
    options = dict(options)
    if "variant" in raw:
        options["variant"] = _string(where, "variant", raw["variant"])
    set_name = params if params is not None else raw.get("params")
    if set_name is not None:
        set_name = _string(where, "params", set_name)
    if kind == "factory":
        return PlantSpec(
            kind="factory",
            factory=_string(where, "factory", raw["factory"]),
            params=set_name,
            options=MappingProxyType(options),
            base_dir=base,
            where=where,
        )
    name = _string(where, "name", raw["name"])
    known = builtin_plants()
    if name not in known:
        raise ConfigError(
            f"{where} name: unknown plant {name!r}; valid: {', '.join(sorted(known))} "
            '(or factory = "FILE.py:FUNCTION", or kind = "linear")'
        )
    return PlantSpec(kind="builtin", name=name, params=set_name, options=MappingProxyType(options), where=where)


def plant_from_spec(
    spec: str | Mapping[str, Any] | PlantSpec,
    params: str | None = None,
    *,
    base_dir: str | Path | None = None,
    where: str = "--plant",
    **options: Any,
) -> Any:
    """Build a plant from a name, a factory, a ``[plant]`` table or a :class:`PlantSpec`.

    Parameters
    ----------
    spec : str, mapping or PlantSpec
        ``"two-link-arm"``, ``"arm.py:make_plant"``, ``"mypkg.plants:make_plant"``, a ``[plant]``
        table, or a parsed spec.
    params : str, optional
        The parameter set (``--params``); replaces the spec's.
    base_dir : str or Path, optional
        The folder a factory file is relative to (default: the current folder).
    where : str
        The label of error messages.
    **options
        Further keyword options of the plant (:attr:`mpadrc.plants.registry.PlantEntry.options`).

    Returns
    -------
    Plant
        An object of the plant protocol (:class:`mpadrc.plants.protocol.Plant`).

    Examples
    --------
    >>> plant_from_spec("two-link-arm").n
    2
    >>> plant_from_spec({"kind": "linear", "B": [[2.0, 0.0], [0.0, 3.0]]}).n
    2
    """
    if isinstance(spec, PlantSpec):
        ps = spec if params is None else spec.with_params(params)
    else:
        ps = parse_plant(spec, params=params, base_dir=base_dir, where=where)
    return ps.build(**options)
