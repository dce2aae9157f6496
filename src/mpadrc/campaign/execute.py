"""One campaign run, as a pure function of its inputs (the same on a local process and a Dask worker).

:func:`run_one` takes a :class:`RunContext` (the scenario's file contents, the plant
objects themselves, the per-run duration and period, the parameter set, the plant's axis names) and a
:class:`~mpadrc.campaign.plan.RunSpec`, and returns a
:class:`~mpadrc.campaign.records.RunRecord`.  It reads no file and no
global state apart from a per-process cache of the validated scenario (and the registry through which that
scenario finds the context's plants, :mod:`mpadrc.campaign.given`), so
the same inputs give bit-identical records wherever they run.  It never
raises for a numerical outcome: a diverging run, an ill-conditioned
verdict, or an exception inside the run become the record's ``status``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from mpadrc.campaign import given
from mpadrc.campaign.plan import RunSpec
from mpadrc.campaign.records import AXIS_METRICS, RunRecord, nan_metrics, nan_note, run_metrics
from mpadrc.errors import InputError

__all__ = ["RunContext", "run_one", "context_for"]

_CACHE: dict[str, Any] = {}


@dataclass(frozen=True)
class RunContext:
    """What every run of a campaign shares (shipped to the workers: plain data and the plants, pickled once).

    Attributes
    ----------
    key : str
        The study fingerprint (cache key).
    scenario_json : str
        The scenario document as JSON, its ``[plant]`` table naming the plants of ``plants``
        (:func:`mpadrc.campaign.given.worker_document`).
    scenario_source : str
        For messages only.
    params_set : str
        The parameter set the samples are drawn around.
    duration, Ts : float
        Run length and controller period, s.
    axes : tuple of str
        The plant's axis names (what every record, an error's too, names its per-axis metrics by).
    transient_s : float or None
        ``[campaign] transient_s``; None: the scenario's rule (:func:`mpadrc.sim.scenario.metrics_start`).
    plants : mpadrc.campaign.given.PlantShipment or None
        The plant objects the runs use (the scenario's and those of the sets its study and controllers name):
        pickled once here, unpickled once per worker process.  None: the plant of ``scenario_json``'s own
        ``[plant]`` table, built where the runs go.
    """

    key: str
    scenario_json: str
    scenario_source: str
    params_set: str
    duration: float
    Ts: float
    axes: tuple[str, ...]
    transient_s: float | None = None
    plants: Any = None


def context_for(study: Any) -> RunContext:
    """The :class:`RunContext` of a :class:`~mpadrc.campaign.study.CampaignStudy`: the workers receive its plant
    objects (:func:`mpadrc.campaign.given.shipment_for`)."""
    from mpadrc.campaign.study import _plain

    key = study.fingerprint()
    shipment = given.shipment_for(study.scenario, study.params_set, key)
    return RunContext(
        key=key,
        scenario_json=json.dumps(_plain(given.worker_document(study.scenario, shipment)), sort_keys=True),
        scenario_source=study.scenario.source,
        params_set=study.params_set,
        duration=study.duration,
        Ts=study.Ts,
        axes=tuple(study.scenario.axis_names),
        transient_s=study.transient_s,
        plants=shipment,
    )


def _scenario(ctx: RunContext) -> Any:
    scen = _CACHE.get(ctx.key)
    if scen is None:
        from mpadrc.sim.scenario import Scenario

        if ctx.plants is not None:
            ctx.plants.register()  # the [plant] table of scenario_json names these plants
        scen = Scenario.from_dict(json.loads(ctx.scenario_json), source=ctx.scenario_source)
        _CACHE.clear()
        _CACHE[ctx.key] = scen
    return scen


def _overrides(scen: Any, spec: RunSpec) -> dict[str, Any]:
    from mpadrc.campaign.study import gain_overrides

    return gain_overrides(scen, spec.controller, spec.gains)


def _linear(plant: Any, ctrl: Any, q0: Any, Ts: float) -> dict[str, Any]:
    """Exact continuous (and sampled) verdict at the hold point ``(q0, qd = 0)`` of ``plant`` (its
    ``linearize`` with the holding torque); never raises for numerics."""
    from mpadrc.linear import as_linearization, closed_loop, sampled_loop

    lin = plant.linearize(np.asarray(q0, dtype=float))
    cond_b = float(np.linalg.cond(lin.B))
    try:
        loop = closed_loop(as_linearization(lin), ctrl)
    except ValueError as exc:
        return {
            "linear_stable": None,
            "linear_max_real_part": None,
            "linear_error_bound": None,
            "linear_eig_condition": None,
            "B_condition": cond_b,
            "linear_trusted": False,
            "sampled_stable": None,
            "sampled_spectral_radius": None,
            "_why": f"linear loop not formed (B condition number {cond_b:.3g}): {exc}",
        }
    eig = loop.eig
    mre, bound = float(eig.max_real_part), float(eig.max_real_part_error)
    cond = float(np.max(eig.condition)) if eig.condition.size else 0.0
    trusted = math.isfinite(mre) and math.isfinite(bound) and abs(mre) > bound
    why = (
        ""
        if trusted
        else (
            f"linear verdict undecided: max Re(pole) = {mre:.3g} within its error bound "
            f"{bound:.3g} (eigenvalue condition {cond:.3g})"
        )
    )
    samp = sampled_loop(as_linearization(lin), ctrl, Ts=Ts)
    return {
        "linear_stable": bool(loop.stable),
        "linear_max_real_part": mre,
        "linear_error_bound": bound,
        "linear_eig_condition": cond,
        "B_condition": cond_b,
        "linear_trusted": trusted,
        "sampled_stable": bool(samp.stable),
        "sampled_spectral_radius": float(samp.spectral_radius),
        "_why": why,
    }


def run_one(ctx: RunContext, spec: RunSpec) -> RunRecord:
    """Run one campaign case: the nonlinear simulation and the exact linear verdict.

    Parameters
    ----------
    ctx : RunContext
    spec : RunSpec

    Returns
    -------
    RunRecord
        Status ``"error"`` (message in ``note``) if anything raised; the
        campaign goes on.
    """
    base: dict[str, Any] = {"spec": spec, "axes": ctx.axes}
    try:
        return _run(ctx, spec, base)
    except Exception as exc:  # noqa: BLE001 - a failing case is a result, not a crash of the campaign
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        return RunRecord(
            **base,
            status="error",
            note=f"{type(exc).__name__}: {msg}",
            metrics=nan_metrics(len(ctx.axes)),
            steps=0,
            linear_stable=None,
            linear_max_real_part=None,
            linear_error_bound=None,
            linear_eig_condition=None,
            B_condition=None,
            linear_trusted=False,
            sampled_stable=None,
            sampled_spectral_radius=None,
        )


def with_parameters(nominal: Any, changes: Mapping[str, float]) -> Any:
    """``nominal`` rebuilt with other values of some of its numeric parameters (names of
    :func:`~mpadrc.campaign.plan.plant_parameters`).

    * ``params`` a dataclass (a parameter dataclass of the user's, like
      :class:`~mpadrc.params.TwoLinkArmParams`): ``dataclasses.replace`` of the plant
      with ``params.with_changes(...)`` (or ``dataclasses.replace`` of ``params``).
    * a plant with ``with_params`` (:meth:`mpadrc.plants.mechanical.MechanicalPlant.with_params`, the two-link arm,
      the rigid body, a factory's mechanical plant): ``nominal.with_params(changes)``; the compiled kernel takes the
      values as its ``prm`` array, so nothing is recompiled.

    Raises InputError when the plant offers neither.
    """
    import dataclasses

    if not changes:
        return nominal
    params = getattr(nominal, "params", None)
    if (
        dataclasses.is_dataclass(params)
        and dataclasses.is_dataclass(nominal)
        and not isinstance(params, type)
        and not isinstance(nominal, type)
    ):  # instances, not classes
        new = (
            params.with_changes(**changes)
            if hasattr(params, "with_changes")
            else dataclasses.replace(params, **changes)
        )
        return dataclasses.replace(nominal, params=new)
    if callable(getattr(nominal, "with_params", None)):
        return nominal.with_params(dict(changes))
    raise InputError(
        f"the plant {type(nominal).__name__} cannot be rebuilt with other parameter values (it has no "
        'with_params and is not a dataclass with dataclass params); use distribution = "nominal"'
    )


def sampled_plant(nominal: Any, spec: RunSpec) -> Any:
    """The plant of a Monte Carlo sample: ``nominal`` with the sample's parameters (``spec.parameters``), or
    ``nominal`` itself when the sample varies only the seeds."""
    return with_parameters(nominal, dict(spec.parameters))


def _run(ctx: RunContext, spec: RunSpec, base: dict[str, Any]) -> RunRecord:
    from mpadrc.campaign.study import scenario_at

    scen = _scenario(ctx)
    changes: dict[str, Any] = {}
    if spec.wind_seed is not None:
        changes["wind"] = replace(scen.wind, seed=spec.wind_seed)
    if spec.noise_seed is not None:
        changes["noise"] = replace(scen.noise, seed=spec.noise_seed)
    if changes:
        scen = replace(scen, **changes)
    scen = scenario_at(scen, spec.gains)  # the grid point's actuator and sensor keys
    plant = sampled_plant(scen.plant(ctx.params_set), spec)
    overrides = _overrides(scen, spec)
    # the PD's computed torque keeps the scenario's (nominal) model, not the sampled plant: Scenario.run
    res = scen.run(
        spec.controller, plant=plant, Ts=ctx.Ts, duration=ctx.duration, transient_s=ctx.transient_s, **overrides
    )
    m = res.metrics
    ctrl = scen.controller(spec.controller, **overrides)
    lin = _linear(plant, ctrl, scen.q0, ctx.Ts)
    why_linear = lin.pop("_why")
    coarse = ctrl.coarse_sampling(ctx.Ts, scen.method)
    coarse = f"coarse sampling: {coarse}" if coarse else ""
    metrics = run_metrics(m)
    values: dict[str, Any] = {name: getattr(metrics, name) for name in (*AXIS_METRICS, "saturation_fraction")}
    divergence = ""
    if m.diverged:
        divergence = (
            f"diverged at t = {m.divergence_time:.6g} s ({m.divergence_reason}); metrics cover the run up to then"
        )
    loop_note = ""
    if scen.actuator.has_loop_elements or (scen.sensor is not None and scen.sensor.active):
        # the linear verdicts are of the loop without these elements: another loop, so no verdict is given (the
        # pole and radius estimates stay, labelled by the note)
        lin["linear_stable"], lin["sampled_stable"] = None, None
        loop_note = (
            "no linear verdict: the run's loop has the actuator's delay, drive or quantisation (or the sensor's), "
            "which the linear analysis does not model; its estimates are of the loop without them"
        )
    notes = [
        n for n in (divergence, nan_note(values, m.diverged, "the run diverged"), why_linear, coarse, loop_note) if n
    ]
    if m.diverged:
        status = "diverged"
    elif not lin["linear_trusted"]:
        status = "ill-conditioned"
    else:
        status = "ok"
    return RunRecord(
        **base,
        status=status,
        note="; ".join(dict.fromkeys(notes)),
        metrics=metrics,
        steps=int(res.meta["steps"]),
        **lin,
    )
