"""A campaign's plant as an object: the scenario built around it, what the workers receive, its fingerprint.

A campaign runs a scenario's plant.  The plant is either named by the scenario's ``[plant]`` table (a built-in,
a factory, matrices) or given in Python as an object of the plant protocol
(:class:`mpadrc.plants.protocol.Plant`: ``MechanicalPlant.from_functions(...)``, ``LinearPlant(...)``,
``mpadrc.plant("two-link-arm")``).  Either way the workers receive the plant objects themselves, not a recipe to
build them again, except a plant a user's file builds (``[plant] factory = "FILE.py:FUNCTION"``): each worker
loads that file, which is the plant's recipe.

* :func:`scenario_with_plant` validates a scenario document around a plant object: the document's ``[plant]``
  table names :data:`GIVEN_FACTORY`, a factory that returns the object registered under a token, so that the
  scenario's checks (n-vectors, reference limits, the controllers' gains at the plant's input matrix) are those
  of any scenario file.
* :class:`PlantShipment` carries the plants a campaign's scenario uses (its own and those of the parameter sets
  its study and controllers name) to the workers, pickled once in this process (the plants' own recipes:
  :meth:`mpadrc.plants.mechanical.MechanicalPlant.__reduce__`) and unpickled once per worker process.
* :func:`plant_recipe` is what identifies a plant given as an object in the study's fingerprint (there is no
  file to hash): its type, sizes, names, parameters and a digest of its code.
"""

from __future__ import annotations

import hashlib
import importlib
import inspect
import pickle
import uuid
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mpadrc.config.plant_spec import PlantSpec
from mpadrc.errors import InputError

__all__ = [
    "GIVEN_FACTORY",
    "PlantShipment",
    "document",
    "is_given",
    "plant_label",
    "plant_recipe",
    "scenario_of",
    "scenario_with_plant",
    "shipment_for",
    "worker_document",
]

#: The ``[plant] factory`` of a scenario whose plant was given as an object (:func:`scenario_with_plant`).
GIVEN_FACTORY = "mpadrc.campaign.given:given_plant"

_REGISTRY: dict[str, PlantShipment] = {}  # token -> the plants of that scenario, in this process
_ARRIVED: dict[str, PlantShipment] = {}  # token -> the shipment as unpickled in this (worker) process


def given_plant(token: str, params: str | None = None, **options: Any) -> Any:
    """The plant registered under ``token`` with the parameter set ``params`` (the factory that
    :data:`GIVEN_FACTORY` names; ``options`` are those the plant was built with)."""
    shipment = _REGISTRY.get(token)
    if shipment is None:
        raise InputError(f"no plant registered under {token!r} in this process")
    return shipment.plant(params, options)


@dataclass(eq=False)
class PlantShipment:
    """The plants of one campaign's scenario, as the workers receive them.

    Attributes
    ----------
    token : str
        The key the scenario's ``[plant]`` table names (``options.token``).
    plants : dict
        ``{parameter set or None: plant}``: None is the scenario's own plant; the other keys are the sets the
        study and the controllers name (``[parameters] set``, ``nominal_params``, ``feedforward_params``).
    table, base_dir : optional
        The scenario's own ``[plant]`` table and its folder: a set not in ``plants`` is built from it where it is
        needed.  None for a plant given as an object (it has only its own parameters).
    """

    token: str
    plants: dict[str | None, Any]
    table: Mapping[str, Any] | None = None
    base_dir: str | None = None
    _blob: bytes | None = field(default=None, repr=False)

    def register(self) -> None:
        """Make :func:`given_plant` find these plants in this process."""
        _REGISTRY[self.token] = self

    def plant(self, params: str | None, options: Mapping[str, Any] | None = None) -> Any:
        """The plant of the parameter set ``params`` (None: the scenario's own)."""
        if params in self.plants:
            return self.plants[params]
        if self.table is None:
            own = getattr(self.plants[None], "params_name", None)
            raise InputError(
                f"params: the plant was given as an object, which has only its own parameters "
                f"(set {own!r}); it has no set {params!r}"
            )
        from mpadrc.config.plant_spec import parse_plant

        spec = parse_plant(dict(self.table), base_dir=self.base_dir).with_params(params)
        return spec.build(**dict(options or {}))

    def blob(self) -> bytes:
        """The plants pickled (once): with :mod:`pickle`, else with ``cloudpickle`` when it is installed (it
        pickles lambdas, closures and functions of an interactive session by value).

        Raises
        ------
        InputError
            The plants cannot be pickled: the message says what to do.
        """
        if self._blob is None:
            state = (self.plants, None if self.table is None else dict(self.table), self.base_dir)
            try:
                self._blob = pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)
            except Exception as exc:  # noqa: BLE001 - PicklingError, TypeError, AttributeError: any object's own
                try:  # optional (dask's): by name, so that its absence is no import error of this module
                    cloudpickle = importlib.import_module("cloudpickle")
                except ImportError:
                    raise _unpicklable(self.plants[None], exc, False) from None
                try:
                    self._blob = cloudpickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)
                except Exception as exc2:  # noqa: BLE001 - as above
                    raise _unpicklable(self.plants[None], exc2, True) from None
        return self._blob

    def __reduce__(self) -> tuple[Any, tuple[str, bytes]]:
        return (_arrived, (self.token, self.blob()))


def _unpicklable(plant: Any, exc: BaseException, cloudpickled: bool) -> InputError:
    msg = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    hint = "" if cloudpickled else "; `pip install cloudpickle` sends those by value"
    return InputError(
        f"plant: {plant_label(plant)} cannot be sent to worker processes, it does not pickle "
        f"({type(exc).__name__}{': ' + msg if msg else ''}); build it from functions defined at the top level of "
        f"an importable module, holding no open resource (not lambdas, closures or functions of an interactive "
        f"session{hint}), or run the campaign in this process (workers=0 or backend=InlineBackend())"
    )


class _Arrived(PlantShipment):
    """A shipment as a worker received it: unpickled at its first use (inside a run, which reports a failure as
    the run's error instead of killing the worker)."""

    def __init__(self, token: str, blob: bytes) -> None:
        super().__init__(token=token, plants={}, _blob=blob)
        self._loaded = False

    def load(self) -> None:
        if not self._loaded:
            plants, table, base_dir = pickle.loads(self.blob())
            self.plants, self.table, self.base_dir, self._loaded = plants, table, base_dir, True

    def register(self) -> None:
        self.load()
        super().register()

    def plant(self, params: str | None, options: Mapping[str, Any] | None = None) -> Any:
        self.load()
        return super().plant(params, options)


def _arrived(token: str, blob: bytes) -> PlantShipment:
    got = _ARRIVED.get(token)
    if got is None or got.blob() != blob:
        got = _Arrived(token, blob)
        _ARRIVED.clear()  # one campaign at a time per worker: the last one's plants
        _ARRIVED[token] = got
    return got


def probe(shipment: PlantShipment) -> str:
    """Unpickle ``shipment`` here (a worker process): ``""``, or why it cannot be."""
    try:
        shipment.plant(None)
    except Exception as exc:  # noqa: BLE001 - whatever the plant's recipe raises where it lands
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        return f"{type(exc).__name__}{': ' + msg if msg else ''}"
    return ""


def unloadable(plant: Any, why: str) -> InputError:
    """The InputError of a plant that pickles here but cannot be rebuilt in a worker (``why``)."""
    return InputError(
        f"plant: {plant_label(plant)} cannot be rebuilt in a worker process ({why}); build it from functions "
        "defined at the top level of an importable module (not in an interactive session or a script's "
        "__main__ that the workers cannot import), or run the campaign in this process (workers=0 or "
        "backend=InlineBackend())"
    )


# ---------------------------------------------------------------- the scenario around a plant object
def document(value: Any) -> Any:
    """Python values as a parsed TOML document holds them (tuples and arrays as lists, numpy scalars as numbers,
    paths as strings), for the schemas of the file formats."""
    import numpy as np

    if isinstance(value, Mapping):
        return {k: document(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [document(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    return value


def is_given(scenario: Any) -> bool:
    """Whether ``scenario``'s plant was given as an object (:func:`scenario_with_plant`)."""
    spec = getattr(scenario, "plant_spec", None)
    return spec is not None and spec.kind == "factory" and spec.factory == GIVEN_FACTORY


def plant_name(plant: Any) -> str:
    """A plant object's name and parameter set as a ``[plant]`` spec's label reads (``"pendulum-pair"``,
    ``"two-link-arm kelly2005-pelican"``); its type's name when it has no ``name``."""
    name = getattr(plant, "name", None)
    head = name if isinstance(name, str) and name else type(plant).__name__
    pset = getattr(plant, "params_name", None)
    return f"{head} {pset}" if isinstance(pset, str) and pset else head


def plant_label(plant: Any) -> str:
    """:func:`plant_name` quoted, for messages."""
    return repr(plant_name(plant))


@dataclass(frozen=True)
class GivenPlantSpec(PlantSpec):
    """The ``[plant]`` spec of a plant given as an object: :data:`GIVEN_FACTORY`, labelled by the plant's own name
    (what the report's plant table, messages and a run's ``meta["plant"]`` show)."""

    plant_name: str = ""

    @property
    def label(self) -> str:
        """The plant's name (:func:`plant_name`)."""
        return self.plant_name or super().label


def _hooked(doc: Mapping[str, Any], token: str) -> dict[str, Any]:
    """``doc`` with its ``[plant]`` table naming the plant registered under ``token``."""
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in doc.items()}
    out["plant"] = {"factory": GIVEN_FACTORY, "options": {"token": token}}
    return out


def scenario_with_plant(doc: Mapping[str, Any], plant: Any, source: str = "") -> Any:
    """The scenario of the document ``doc`` (a scenario file's tables) with ``plant`` as its plant.

    ``doc``'s own ``[plant]`` table, if any, is replaced; every other table is validated against ``plant`` as
    :meth:`mpadrc.sim.scenario.Scenario.from_dict` validates a file.
    """
    from mpadrc.config.plant_spec import check_plant
    from mpadrc.sim.scenario import Scenario

    check_plant(plant, "plant")
    import dataclasses

    shipment = PlantShipment(token=uuid.uuid4().hex, plants={None: plant})
    shipment.register()
    scen = Scenario.from_dict(_hooked(doc, shipment.token), source=source)
    spec = scen.plant_spec
    fields = {f.name: getattr(spec, f.name) for f in dataclasses.fields(spec)}
    return dataclasses.replace(scen, plant_spec=GivenPlantSpec(**fields, plant_name=plant_name(plant)))


def scenario_of(doc: Mapping[str, Any], plant: Any, params: str | None, source: str = "") -> Any:
    """The scenario of the document ``doc`` with its plant replaced by ``plant`` (an object of the plant protocol:
    :func:`scenario_with_plant`; a ``[plant]`` table or ``--plant`` string: :func:`mpadrc.sim.scenario.with_plant`)
    and/or its parameter set by ``params`` (not with a plant object, which has its own)."""
    from mpadrc.sim.scenario import Scenario, with_plant

    if plant is not None and not isinstance(plant, (str, Mapping)):
        if params is not None:
            raise InputError("params: a plant given as an object has its own parameters; build it with the set")
        return scenario_with_plant(doc, plant, source=source)
    if plant is not None or params is not None:
        doc = with_plant(doc, plant, params)
    return Scenario.from_dict(doc, source=source)


def user_document(scenario: Any) -> dict[str, Any]:
    """The scenario's document as the user gave it: without the ``[plant]`` table of a plant given as an object."""
    raw = dict(scenario.raw)
    if is_given(scenario):
        raw.pop("plant", None)
    return raw


def _sets_used(scenario: Any, extra: tuple[str | None, ...]) -> list[str | None]:
    """The parameter sets a scenario's runs build a plant of: its own (None), ``extra``, and every controller
    entry's ``*_params`` gains (``nominal_params``, ``feedforward_params``)."""
    keys: list[str | None] = [None, *extra]
    for cfg in scenario.controllers.values():
        keys.extend(v for k, v in cfg.items() if k.endswith("_params") and isinstance(v, str))
    return list(dict.fromkeys(keys))


def shipment_for(scenario: Any, params_set: str | None, key: str) -> PlantShipment | None:
    """What the workers receive of ``scenario``'s plants: its own plant and those of ``params_set`` and of the sets
    its controllers name, built here (registered in this process under a token derived from ``key``, the study's
    fingerprint).

    None for a plant a user's file builds (``[plant] factory = "FILE.py:FUNCTION"``): the file is its recipe, and
    each worker loads it (the plant's functions live in a module loaded from that file, which pickling would name
    but a worker could not import).
    """
    if is_given(scenario):
        token = scenario.plant_spec.options["token"]
        shipment = _REGISTRY[token]
        return shipment
    spec = scenario.plant_spec
    if spec.factory_file:
        return None
    plants = {s: scenario.plant(s) for s in _sets_used(scenario, (params_set, spec.params))}
    shipment = PlantShipment(token=f"study-{key[:32]}", plants=plants, table=spec.as_dict(), base_dir=spec.base_dir)
    shipment.register()
    return shipment


def worker_document(scenario: Any, shipment: PlantShipment | None) -> dict[str, Any]:
    """The scenario document the workers validate: ``scenario``'s, with its ``[plant]`` naming ``shipment`` (as
    it is without one)."""
    if is_given(scenario) or shipment is None:
        return dict(scenario.raw)
    doc = _hooked(scenario.raw, shipment.token)
    if scenario.plant_spec.params is not None and scenario.plant_spec.kind != "linear":
        doc["plant"]["params"] = scenario.plant_spec.params
    return doc


# ---------------------------------------------------------------- identity
def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _code_digest(plant: Any) -> str | None:
    """A digest of what computes the plant: its generated module (a ``MechanicalPlant``), its matrices and the
    source of its disturbance (a ``LinearPlant``), the source of the functions it was built from, else its
    pickle; None when none of these can be read."""
    import numpy as np

    parts: list[str] = []
    path = getattr(plant, "module_path", None)
    if path is not None:
        try:
            parts.append(_sha(path.read_bytes()))
        except OSError:
            pass
    for key in ("A1", "A0", "B", "G"):
        value = getattr(plant, key, None)
        if isinstance(value, np.ndarray):
            parts.append(f"{key}:{_sha(np.ascontiguousarray(value, dtype=float).tobytes())}")
        elif callable(value):
            parts.append(f"{key}:{_source(value)}")
    recipe = getattr(plant, "_recipe", ())
    if isinstance(recipe, tuple) and len(recipe) > 2 and recipe[0] == "functions" and isinstance(recipe[2], Mapping):
        parts.extend(f"{k}:{_source(f)}" for k, f in recipe[2].items() if f is not None)
    if not parts:
        try:
            parts.append(_sha(pickle.dumps(plant, protocol=4)))
        except Exception:  # noqa: BLE001 - a plant that does not pickle: no digest of its code
            return None
    return _sha("\n".join(parts).encode())


def _source(fn: Any) -> str:
    try:
        return _sha(inspect.getsource(fn).encode())
    except (OSError, TypeError):
        return f"{getattr(fn, '__module__', '')}.{getattr(fn, '__qualname__', repr(fn))}"


def plant_recipe(plant: Any) -> dict[str, Any]:
    """What identifies a plant given as an object (JSON-ready): its type, name, sizes, axes, parameter set, numeric
    parameters (:func:`~mpadrc.campaign.plan.plant_parameters`), working range and a digest of its code
    (:func:`_code_digest`: the generated module, the matrices, the functions' source).  A resumed campaign whose
    plant's recipe differs is another campaign."""
    from mpadrc.campaign.plan import plant_parameters

    def names(value: Any) -> list[str] | None:
        return None if value is None else [str(v) for v in value]

    wr = getattr(plant, "working_range", None)
    return {
        "type": f"{type(plant).__module__}.{type(plant).__qualname__}",
        "name": str(getattr(plant, "name", "")),
        "n": int(plant.n),
        "axis_names": names(getattr(plant, "axis_names", None)),
        "axis_units": names(getattr(plant, "axis_units", None)),
        "params_name": getattr(plant, "params_name", None),
        "parameters": plant_parameters(plant),
        "working_range": None if wr is None else repr(wr),
        "code": _code_digest(plant),
    }
