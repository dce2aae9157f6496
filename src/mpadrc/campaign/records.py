"""The result of one campaign run: its plan, metrics, the exact linear verdict, and a status that explains any gap.

A :class:`RunRecord` has-a :class:`~mpadrc.campaign.plan.RunSpec` (the run as planned) and a
:class:`mpadrc.sim.result.Metrics` (the run's, the same type every simulation returns), and carries the plant's
own names: ``parameters`` maps the sample's varied parameters by the plant's
parameter names (``m1``, ``l1`` for the two-link arm), ``axes`` names the per-axis metrics by the
plant's axis names.  It never holds a silent NaN: a metric that is undefined (a diverged run's window, too few
samples for the control-noise filter) is NaN *and* named in :attr:`RunRecord.note` with the reason; a diverged run
carries its divergence time and reason; a linear verdict that the eigenvalue error bound cannot decide, or a
singular input matrix, is status ``"ill-conditioned"`` with the condition numbers.

Table columns (:meth:`RunRecord.row`, :func:`columns`; ``results.csv``): the scalar fields by name,
``gain.KEY`` per grid key, ``param.NAME`` per varied parameter, ``METRIC.AXIS`` per per-axis metric and axis
(``rms_error.q1``), the scalar metrics by name (``saturation_fraction``, ``diverged``, ``transient_s`` ...).  A dot
separates the parts because a plant's parameter and axis names may hold underscores.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from mpadrc.campaign.plan import RunSpec
from mpadrc.errors import InputError
from mpadrc.sim.result import Metrics

__all__ = [
    "RunRecord",
    "AXIS_METRICS",
    "SCALAR_METRICS",
    "STATUSES",
    "columns",
    "metric_column",
    "metric_columns",
    "axes_of",
    "parameters_of",
    "run_metrics",
    "nan_metrics",
]

#: Per-axis metrics of :class:`mpadrc.sim.result.Metrics`, flattened to ``METRIC.AXIS`` columns.
AXIS_METRICS = ("rms_error", "max_abs_error", "max_abs_torque", "control_noise", "total_variation_per_s")
#: The numeric scalar metric summarized per configuration.
SCALAR_METRICS = ("saturation_fraction",)
#: The other fields of :class:`~mpadrc.sim.result.Metrics`, one column each after the numeric metrics.
_RUN_FIELDS = ("diverged", "divergence_time", "divergence_reason", "transient_s", "noise_cutoff_hz")


def metric_column(metric: str, axis: str) -> str:
    """The column of a per-axis metric on one axis: ``METRIC.AXIS`` (``rms_error.q1``)."""
    return f"{metric}.{axis}"


def metric_columns(axes: tuple[str, ...]) -> tuple[str, ...]:
    """The numeric metric columns (summarized per configuration) for a plant with axes ``axes``."""
    return tuple(metric_column(m, a) for m in AXIS_METRICS for a in axes) + SCALAR_METRICS


def run_metrics(m: Any) -> Metrics:
    """``m`` (a run's :class:`~mpadrc.sim.result.Metrics`) with plain Python values: float tuples, bool, and an
    empty ``divergence_reason`` unless it diverged (what a record holds and the journal round-trips exactly)."""
    return Metrics(
        **{name: tuple(float(x) for x in getattr(m, name)) for name in AXIS_METRICS},
        saturation_fraction=float(m.saturation_fraction),
        diverged=bool(m.diverged),
        divergence_time=None if m.divergence_time is None else float(m.divergence_time),
        divergence_reason=str(m.divergence_reason) if m.diverged else "",
        transient_s=float(m.transient_s),
        noise_cutoff_hz=float(m.noise_cutoff_hz),
    )


def nan_metrics(n: int) -> Metrics:
    """The metrics of a run that raised before it had any (``n`` axes): NaN throughout, not diverged."""
    nan = (math.nan,) * n
    return Metrics(
        **dict.fromkeys(AXIS_METRICS, nan),
        saturation_fraction=math.nan,
        diverged=False,
        divergence_time=None,
        divergence_reason="",
        transient_s=math.nan,
        noise_cutoff_hz=math.nan,
    )


#: ``ok``: ran to the end, verdict trusted; ``diverged``: the nonlinear run stopped (see
#: ``metrics.divergence_time``); ``ill-conditioned``: the linear verdict is not decided by its error bound
#: or B is singular; ``error``: the run raised (message in ``note``).
STATUSES = ("ok", "diverged", "ill-conditioned", "error")


@dataclass(frozen=True)
class RunRecord:
    """One run: its plan, metrics, linear verdict and status.

    The plan's fields read through the record (``record.index``, ``record.parameters`` ... are
    ``record.spec.index`` ...); :attr:`configuration` is the plan's label.

    Attributes
    ----------
    spec : RunSpec
        The run as planned: ``index``, ``sample``, ``controller``, ``controller_type``, ``gains`` (the grid
        point), ``parameters`` (the sample's varied plant parameters by the plant's own names, ``((name,
        value), ...)`` in slot order, :attr:`params` the mapping; empty for a study whose samples vary only the
        seeds) and ``wind_seed``, ``noise_seed`` (``None``: the scenario's own).
    axes : tuple of str
        The plant's axis names (the order of the per-axis metrics).
    status : str
        One of :data:`STATUSES`.
    note : str
        Why a metric is NaN, when and why a run diverged, what was ill-conditioned.
    metrics : mpadrc.sim.result.Metrics
        The run's metrics, one entry per axis of ``axes`` in the per-axis ones (NaN only where ``note`` says why;
        all NaN for status ``error``, :func:`nan_metrics`).
    steps : int
        Controller periods simulated.
    linear_stable : bool or None
        Exact continuous closed loop at the scenario's hold point ``(q0, qd = 0)`` of this
        sample's plant (:func:`mpadrc.linear.closed_loop`); ``None`` if it could not be formed.
    linear_max_real_part : float or None
        Largest real part of its poles, rad/s.
    linear_error_bound : float or None
        First-order error bound of that pole (eigenvalue condition x eps x norm).
    linear_eig_condition : float or None
        Largest eigenvalue condition number of the loop matrix.
    B_condition : float or None
        2-norm condition number of ``B = M(q0)^-1``.
    linear_trusted : bool
        ``|max Re| > error bound``: the sign of the verdict is certain.
    sampled_stable : bool or None
        The same linear loop sampled at the campaign's ``Ts`` (ZOH, no saturation;
        :func:`mpadrc.linear.sampled_loop`): spectral radius < 1.
    sampled_spectral_radius : float or None
    """

    spec: RunSpec
    axes: tuple[str, ...]
    status: str
    note: str
    metrics: Metrics
    steps: int
    linear_stable: bool | None
    linear_max_real_part: float | None
    linear_error_bound: float | None
    linear_eig_condition: float | None
    B_condition: float | None
    linear_trusted: bool
    sampled_stable: bool | None
    sampled_spectral_radius: float | None

    # ---------------------------------------------------------- the plan
    @property
    def index(self) -> int:
        return self.spec.index

    @property
    def sample(self) -> int:
        return self.spec.sample

    @property
    def controller(self) -> str:
        return self.spec.controller

    @property
    def controller_type(self) -> str:
        return self.spec.controller_type

    @property
    def configuration(self) -> str:
        """The controller entry and grid point (the summary's group; :attr:`RunSpec.configuration`)."""
        return self.spec.configuration

    @property
    def gains(self) -> tuple[tuple[str, Any], ...]:
        return self.spec.gains

    @property
    def parameters(self) -> tuple[tuple[str, float], ...]:
        return self.spec.parameters

    @property
    def wind_seed(self) -> int | None:
        return self.spec.wind_seed

    @property
    def noise_seed(self) -> int | None:
        return self.spec.noise_seed

    @property
    def params(self) -> dict[str, float]:
        """:attr:`parameters` as a mapping ``{name: value}``."""
        return dict(self.parameters)

    # ---------------------------------------------------------- rows
    def metric(self, column: str) -> float:
        """The value of a :func:`metric_columns` column (``METRIC.AXIS`` or a scalar metric)."""
        if column in SCALAR_METRICS:
            return float(getattr(self.metrics, column))
        name, _, axis = column.partition(".")
        if name not in AXIS_METRICS or axis not in self.axes:
            raise InputError(f"unknown metric column {column!r}; valid: {', '.join(metric_columns(self.axes))}")
        return float(getattr(self.metrics, name)[self.axes.index(axis)])

    def row(self, grid_keys: tuple[str, ...] = ()) -> dict[str, Any]:
        """A flat table row in :func:`columns` order: scalars only, one ``gain.KEY`` per key of ``grid_keys``
        (empty when this run's controller has no such key), ``param.NAME`` per parameter, ``METRIC.AXIS`` per
        per-axis metric."""
        out: dict[str, Any] = {}
        gains = dict(self.gains)
        for name in _COLUMN_FIELDS:
            v = getattr(self, name)
            if name == "gains":
                for k in grid_keys:
                    g = gains.get(k)
                    out[f"gain.{k}"] = (
                        None
                        if g is None
                        else (",".join(repr(float(x)) for x in g) if isinstance(g, tuple) else float(g))
                    )
            elif name == "parameters":
                for k, x in v:
                    out[f"param.{k}"] = float(x)
            elif name == "metrics":
                for m in AXIS_METRICS:
                    for a, x in zip(self.axes, getattr(v, m), strict=True):
                        out[metric_column(m, a)] = float(x)
                for m in (*SCALAR_METRICS, *_RUN_FIELDS):
                    out[m] = getattr(v, m)
            else:
                out[name] = v
        return out

    # ------------------------------------------------------ journal
    def as_dict(self) -> dict[str, Any]:
        """JSON-ready (non-finite floats stay floats: the journal writes them as NaN/Infinity); ``parameters`` and
        ``metrics`` as JSON objects."""
        d: dict[str, Any] = {name: getattr(self, name) for name in _JOURNAL_KEYS}
        d["gains"] = [[k, list(v) if isinstance(v, tuple) else v] for k, v in self.gains]
        d["parameters"] = dict(self.parameters)
        d["axes"] = list(self.axes)
        d["metrics"] = {
            f.name: list(getattr(self.metrics, f.name)) if f.name in AXIS_METRICS else getattr(self.metrics, f.name)
            for f in fields(Metrics)
        }
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RunRecord:
        """Inverse of :meth:`as_dict`: the record of the mapping ``d`` (exact: floats round-trip through JSON's
        repr).

        Every field is checked for its JSON type (integers for ``index``, ``sample``, ``steps`` and the seeds,
        numbers or NaN for the metrics, one per axis, booleans, ``null`` only where the field allows it, a
        status of :data:`STATUSES`); InputError names the first field that is wrong.

        Parameters
        ----------
        d : dict
            A journal line's object.
        """
        valid = set(_JOURNAL_KEYS)
        if set(d) != valid:
            raise InputError(f"run record keys differ from {sorted(valid)}: {sorted(set(d) ^ valid)}")
        for name, kind in _FIELD_KINDS.items():
            if not _is(kind, d[name]):
                raise InputError(f"{name}: expected {_KIND_TEXT[kind]}, got {_short(d[name])}")
        axes = d["axes"]
        if not isinstance(axes, list) or not axes or not all(isinstance(a, str) for a in axes):
            raise InputError(f"axes: expected a list of axis names, got {_short(axes)}")
        if d["status"] not in STATUSES:
            raise InputError(f"status: expected one of {', '.join(STATUSES)}, got {_short(d['status'])}")
        m = d["metrics"]
        want = {f.name for f in fields(Metrics)}
        if not isinstance(m, dict) or set(m) != want:
            got = sorted(m) if isinstance(m, dict) else _short(m)
            raise InputError(f"metrics: expected an object with keys {sorted(want)}, got {got}")
        for name in AXIS_METRICS:
            v = m[name]
            if not isinstance(v, list) or len(v) != len(axes) or not all(_is("num", x) for x in v):
                raise InputError(f"metrics.{name}: expected {len(axes)} numbers (one per axis), got {_short(v)}")
        for name, kind in _METRIC_KINDS.items():
            if not _is(kind, m[name]):
                raise InputError(f"metrics.{name}: expected {_KIND_TEXT[kind]}, got {_short(m[name])}")
        prm = d["parameters"]
        if not isinstance(prm, dict) or not all(_is("num", x) for x in prm.values()):
            raise InputError(f"parameters: expected an object of numbers by parameter name, got {_short(prm)}")
        pairs = d["gains"]
        for pair in pairs if isinstance(pairs, list) else [None]:
            ok = (
                isinstance(pair, list)
                and len(pair) == 2
                and isinstance(pair[0], str)
                and (
                    _is("num", pair[1])
                    or (isinstance(pair[1], list) and pair[1] and all(_is("num", x) for x in pair[1]))
                )
            )
            if not ok:
                raise InputError(f"gains: expected a list of [name, value] pairs, got {_short(pairs)}")
        spec = RunSpec(
            index=d["index"],
            sample=d["sample"],
            controller=d["controller"],
            controller_type=d["controller_type"],
            gains=tuple((str(k), tuple(float(x) for x in v) if isinstance(v, list) else v) for k, v in pairs),
            parameters=tuple((str(k), float(x)) for k, x in prm.items()),
            wind_seed=d["wind_seed"],
            noise_seed=d["noise_seed"],
        )
        if d["configuration"] != spec.configuration:
            raise InputError(
                f"configuration: {_short(d['configuration'])} is not that of its controller and grid point "
                f"({spec.configuration!r})"
            )
        own = {f.name for f in fields(cls)}
        kw = {k: v for k, v in d.items() if k in own}
        kw["axes"] = tuple(str(a) for a in axes)
        kw["metrics"] = Metrics(**{**m, **{name: tuple(float(x) for x in m[name]) for name in AXIS_METRICS}})
        return cls(spec=spec, **kw)


def _is(kind: str, v: Any) -> bool:
    if kind.startswith("opt-") and v is None:
        return True
    kind = kind.removeprefix("opt-")
    if kind == "int":
        return isinstance(v, int) and not isinstance(v, bool) and v >= 0
    if kind == "num":
        return isinstance(v, (int, float)) and not isinstance(v, bool)
    if kind == "bool":
        return isinstance(v, bool)
    return isinstance(v, str)


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


_KIND_TEXT = {
    "int": "an integer >= 0",
    "num": "a number",
    "bool": "true or false",
    "str": "a string",
    "opt-int": "an integer >= 0 or null",
    "opt-num": "a number or null",
    "opt-bool": "true, false or null",
}
#: The JSON type of each scalar field of a journal line (axes, gains, parameters and metrics apart).
_FIELD_KINDS = {
    "index": "int",
    "sample": "int",
    "controller": "str",
    "controller_type": "str",
    "configuration": "str",
    "wind_seed": "opt-int",
    "noise_seed": "opt-int",
    "status": "str",
    "note": "str",
    "steps": "int",
    "linear_stable": "opt-bool",
    "linear_max_real_part": "opt-num",
    "linear_error_bound": "opt-num",
    "linear_eig_condition": "opt-num",
    "B_condition": "opt-num",
    "linear_trusted": "bool",
    "sampled_stable": "opt-bool",
    "sampled_spectral_radius": "opt-num",
}

#: The plan's fields, in table order (the columns before ``status``; ``configuration`` is the plan's label).
_PLAN_FIELDS = (
    "index",
    "sample",
    "controller",
    "controller_type",
    "configuration",
    "gains",
    "parameters",
    "wind_seed",
    "noise_seed",
)
#: The table's fields, in order (``gains``, ``parameters``, ``metrics`` expand to several columns).
_COLUMN_FIELDS = (
    *_PLAN_FIELDS,
    "status",
    "note",
    "metrics",
    "steps",
    "linear_stable",
    "linear_max_real_part",
    "linear_error_bound",
    "linear_eig_condition",
    "B_condition",
    "linear_trusted",
    "sampled_stable",
    "sampled_spectral_radius",
)
#: The keys of a journal line: the plan's fields flat, then the record's own.
_JOURNAL_KEYS = (*_PLAN_FIELDS, "axes", *_COLUMN_FIELDS[len(_PLAN_FIELDS) :])
#: The JSON type of each scalar field of a journal line's ``metrics``.
_METRIC_KINDS = {
    "saturation_fraction": "num",
    "diverged": "bool",
    "divergence_time": "opt-num",
    "divergence_reason": "str",
    "transient_s": "num",
    "noise_cutoff_hz": "num",
}


def axes_of(records) -> tuple[str, ...]:
    """The plant's axis names of a campaign's records (``()`` when there are none)."""
    for r in records:
        return tuple(r.axes)
    return ()


def parameters_of(records) -> tuple[str, ...]:
    """The names of the plant parameters the records carry (``()`` for none)."""
    for r in records:
        return tuple(k for k, _ in r.parameters)
    return ()


def columns(
    grid_keys: tuple[str, ...] = (), axes: tuple[str, ...] = (), parameters: tuple[str, ...] = ()
) -> tuple[str, ...]:
    """Column names of :meth:`RunRecord.row`, in order (``axes``: the plant's axis names; ``parameters``: the
    records' parameter names, :func:`parameters_of`)."""
    out: list[str] = []
    for name in _COLUMN_FIELDS:
        if name == "gains":
            out += [f"gain.{k}" for k in grid_keys]
        elif name == "parameters":
            out += [f"param.{k}" for k in parameters]
        elif name == "metrics":
            out += [metric_column(m, a) for m in AXIS_METRICS for a in axes]
            out += [*SCALAR_METRICS, *_RUN_FIELDS]
        else:
            out.append(name)
    return tuple(out)


def nan_note(values: dict[str, tuple[float, ...] | float], diverged: bool, divergence: str) -> str:
    """Name every non-finite metric and why (``""`` when all are finite)."""
    bad = []
    for name, v in values.items():
        vals = v if isinstance(v, tuple) else (v,)
        if any(not math.isfinite(x) for x in vals):
            bad.append(name)
    if not bad:
        return ""
    why = divergence if diverged else "undefined on the metrics window (too few samples or too short a run)"
    return f"{', '.join(bad)} not finite: {why}"
