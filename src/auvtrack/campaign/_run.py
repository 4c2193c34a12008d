"""Worker side of a campaign: turn run indices into simulated runs and one metrics row per
(run, controller).  Pure computation (no files, no Dask): the engine calls it in a Dask task or
in the plain loop, with identical results.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..control.perturb import scale_vehicle
from ..errors import AuvtrackError, ConfigError
from ..models.kinematics import wrap_angle
from ..models.paper import STATE_LABELS
from ..vehicles import PAPER_MODEL_COEFFICIENTS, Environment, Vehicle
from ._plant import CampaignPlant, batch_options, campaign_plant, initial_error_scale, output
from ._sampling import RunSample, current_grid, reference_grid, sample_run
from ._spec import CampaignSpec, ControllerSpec
from ._spec_tables import BATCH_KINDS, PATH_FOLLOWING_KINDS

__all__ = [
    "SampledReference",
    "plan_references",
    "build_run",
    "load_controller_gains",
    "rerun",
    "simulate_runs",
    "run_metrics",
    "STATUS_ERROR",
    "warm_up",
]

STATUS_ERROR = "error"
"""Status of a run whose set-up or simulation raised (the message says what); not a simulator status."""


@dataclass(frozen=True, slots=True)
class SampledReference:
    """A reference sampled on the simulation grid (what the batch kernels read)."""

    t: np.ndarray
    state: np.ndarray
    state_dot: np.ndarray

    def at(self, t: float):
        raise ConfigError("a campaign reference is sampled on the simulation grid only")


def plan_references(spec: CampaignSpec) -> list[SampledReference]:
    """Plan every distinct reference of the campaign once (``reference_grid`` order)."""
    from ..planning import builtin_scenario, load_scenario

    if spec.path_following:
        return []  # each run function plans its own reference (campaign._pathrun)
    scen = (
        load_scenario(spec.trajectory_path) if spec.trajectory_path is not None else builtin_scenario(spec.trajectory)
    )
    refs = []
    for overrides in reference_grid(spec):
        s = scen
        if overrides:
            try:
                s = dataclasses.replace(scen, curve=dataclasses.replace(scen.curve, **overrides))
            except TypeError as exc:
                fields = [f.name for f in dataclasses.fields(scen.curve)]
                raise ConfigError(
                    f"[sample.trajectory]: {exc}; the {type(scen.curve).__name__} curve has "
                    f"parameters {', '.join(fields)}"
                ) from None
        r = s.plan(mode=spec.plan_mode, duration=spec.duration_s, dt=spec.dt_s)
        n = spec.n_steps + 1
        refs.append(
            SampledReference(
                np.ascontiguousarray(r.t[:n]), np.ascontiguousarray(r.state[:n]), np.ascontiguousarray(r.state_dot[:n])
            )
        )
    return refs


def _controller_vehicle(design: Vehicle, sample: RunSample) -> Vehicle:
    rigid = sample.rigid_factors if np.any(sample.rigid_factors != 1.0) else None
    return scale_vehicle(design, PAPER_MODEL_COEFFICIENTS, sample.hydro_factors, rigid)


def load_controller_gains(cs: ControllerSpec):
    """The gains object of controller ``cs`` (its file, or the built-in default); None for the baselines of a
    path-following campaign (``alos3d``, ``nmpc``: their run functions read their own parameters)."""
    if cs.kind in PATH_FOLLOWING_KINDS:
        return None
    if cs.is_constrained:
        from ..control.constrained import load_constrained_rule

        return load_constrained_rule(cs.gains_path)
    if cs.is_backstepping:
        from ..control.gains import load_gains

        return load_gains(cs.gains_path)
    from ..control.pid_los import load_pid_los_gains

    return load_pid_los_gains(cs.gains_path)


def _make_controller(
    cs: ControllerSpec, vehicle: Vehicle, environment: Environment, gains=None, *, plant=None, plant_environment=None
):
    gains = load_controller_gains(cs) if gains is None else gains
    if cs.is_constrained:
        from ..control.constrained import ConstrainedController

        return ConstrainedController(
            vehicle=vehicle,
            environment=environment,
            plant_vehicle=plant,
            plant_environment=plant_environment,
            rule=gains,
        )
    if cs.is_backstepping:
        from ..control.backstepping import BacksteppingController

        return BacksteppingController(vehicle=vehicle, environment=environment, gains=gains, variant=cs.variant)
    from ..control.pid_los import PidLosController

    return PidLosController(vehicle=vehicle, environment=environment, gains=gains)


def build_run(
    spec: CampaignSpec,
    index: int,
    references,
    controller: ControllerSpec,
    *,
    plant: CampaignPlant | None = None,
    gains=None,
):
    """(sample, x0 (12,), plant vehicle, plant environment, controller) of run ``index``.

    The controller's model (6) is the spec's ``design_vehicle`` (the plant vehicle itself for
    ``plant = "paper"``) with the run's parameter errors, in ``design_environment``; the plant
    environment carries the run's constant current (the full plants take their grid current from
    ``current_grid`` instead).  ``plant``: the spec's resolved plant (default ``campaign_plant(spec)``)."""
    cp = plant or campaign_plant(spec)
    sample = sample_run(spec, index, len(PAPER_MODEL_COEFFICIENTS))
    ref0 = references[sample.trajectory_index].state[0]
    x0 = ref0 + sample.initial_error * initial_error_scale(spec, cp, ref0)
    plant_env = dataclasses.replace(cp.environment, current_ned_m_s=sample.current_ned_m_s)
    ctrl = _make_controller(
        controller,
        _controller_vehicle(cp.design, sample),
        cp.design_environment,
        gains,
        plant=cp.vehicle,
        plant_environment=cp.environment,
    )
    return sample, x0, cp.vehicle, plant_env, ctrl


def run_metrics(
    spec: CampaignSpec,
    t,
    x,
    ref,
    *,
    status: str,
    max_position_error_m: float,
    rudder: float,
    stern: float,
    end_time_s: float,
    max_commands: tuple[float, float] = (math.nan, math.nan),
) -> dict[str, Any]:
    """Metrics of one run from its stored samples (every ``save_every`` steps) and kernel statistics."""
    keep = np.isfinite(x[:, 0])
    pos = np.linalg.norm(x[:, 6:9] - ref[:, 6:9], axis=1)
    eul = np.degrees(np.linalg.norm(wrap_angle(x[:, 9:12] - ref[:, 9:12]), axis=1))
    pos = np.where(keep, pos, np.nan)
    eul = np.where(keep, eul, np.nan)
    j = int(np.flatnonzero(keep)[-1]) if keep.any() else 0
    settle = math.nan
    if status == "ok":
        above = np.flatnonzero(pos[keep] > spec.settle_position_m)
        if len(above) == 0:
            settle = 0.0
        elif above[-1] + 1 < keep.sum():
            settle = float(t[above[-1] + 1])
    out = dict(
        final_position_error_m=float(pos[j]),
        max_position_error_m=float(max_position_error_m),
        final_euler_error_deg=float(eul[j]),
        max_euler_error_deg=float(np.nanmax(eul)) if keep.any() else math.nan,
        settle_time_s=settle,
        rudder_saturated_fraction=float(rudder),
        stern_saturated_fraction=float(stern),
        end_time_s=float(end_time_s),
        max_abs_shaft_cmd_rpm=float(max_commands[0]),
        max_abs_fin_cmd_deg=float(max_commands[1]),
        position_error_trace_m=pos.tolist(),
        euler_error_trace_deg=eul.tolist(),
    )
    return out


def _row(spec, sample: RunSample, cs: ControllerSpec, status: str, message: str, metrics: dict | None):
    row: dict[str, Any] = dict(
        run_id=sample.index,
        controller=cs.name,
        seed=sample.seed,
        status=status,
        message=message,
        trajectory_index=sample.trajectory_index,
        parameter_fraction=sample.parameter_fraction,
    )
    m = metrics or {}
    n_trace = spec.n_steps // spec.save_every + 1
    extra = dict(
        parameter_error_rms=sample.parameter_error_rms, current_speed_m_s=float(np.linalg.norm(sample.current_ned_m_s))
    )
    for key in spec.keep:
        if key in extra:
            row[key] = extra[key]
        elif key.endswith("_trace_m") or key.endswith("_trace_deg"):
            row[key] = m.get(key, [math.nan] * n_trace)
        else:
            row[key] = m.get(key, math.nan)
    return row


def _batch(spec: CampaignSpec, items, references, save_every: int, plant: CampaignPlant | None = None):
    """The one call into the simulator: ``simulate_batch`` on the plant the registry resolves for the spec
    (the full plants take each run's grid current)."""
    from ..simulation import simulate_batch

    cp = plant or campaign_plant(spec)
    controllers = [it[4] for it in items]
    constrained = bool(controllers) and getattr(controllers[0], "loop_kind", "") == "constrained"
    kw = batch_options(spec, cp, constrained)
    if spec.plant == "full":
        kw.update(
            vehicles=cp.vehicle,
            environments=cp.environment,
            currents=np.stack([current_grid(spec, it[0]) for it in items]),
        )
    else:
        kw.update(vehicles=[it[2] for it in items], environments=[it[3] for it in items])
    return simulate_batch(
        np.array([it[1] for it in items]),
        controllers=controllers,
        references=references,
        reference_index=[it[0].trajectory_index for it in items],
        duration=spec.duration_s,
        dt=spec.dt_s,
        output=output(save_every),
        **kw,
    )


def _metrics(spec: CampaignSpec, br, b: int, se: int = 1) -> tuple[str, dict[str, Any]]:
    status = br.status[b].value
    shaft = br.stats.get("max_abs_shaft_cmd_rpm")
    fin = br.stats.get("max_abs_fin_cmd_deg")
    m = run_metrics(
        spec,
        br.t[::se],
        br.x[b, ::se],
        br.reference[b, ::se],
        status=status,
        max_position_error_m=br.max_position_error_m[b],
        rudder=br.rudder_saturated_fraction[b],
        stern=br.stern_saturated_fraction[b],
        end_time_s=float(br.last_step[b]) * spec.dt_s,
        max_commands=(math.nan, math.nan) if shaft is None else (float(shaft[b]), float(fin[b])),
    )
    return status, m


def _simulate(spec, items, references, cs: ControllerSpec, plant: CampaignPlant | None = None):
    br = _batch(spec, items, references, spec.save_every, plant)
    rows = []
    for b, it in enumerate(items):
        status, m = _metrics(spec, br, b)
        rows.append(_row(spec, it[0], cs, status, br.message[b], m))
    return rows


def simulate_runs(spec: CampaignSpec, indices, references) -> list[dict[str, Any]]:
    """Simulate runs ``indices`` with every controller of the spec: one row per (run, controller).

    The runs of one controller go through ``auvtrack.simulation.simulate_batch()`` together; if
    the batch raises, each run is retried alone and a run that still raises is recorded with
    status ``"error"`` and the exception's message, so one bad run never stops a campaign.
    """
    if spec.path_following:
        from ._pathrun import simulate_path_runs

        return simulate_path_runs(spec, indices)
    rows: list[dict[str, Any]] = []
    cp = campaign_plant(spec)
    for cs in spec.controllers:
        items, bad = [], []
        gains = load_controller_gains(cs)
        for i in indices:
            try:
                items.append(build_run(spec, int(i), references, cs, plant=cp, gains=gains))
            except (AuvtrackError, ValueError, ArithmeticError) as exc:
                bad.append((int(i), f"{type(exc).__name__}: {exc}"))
        for i, msg in bad:
            rows.append(_row(spec, sample_run(spec, i, len(PAPER_MODEL_COEFFICIENTS)), cs, STATUS_ERROR, msg, None))
        if not items:
            continue
        try:
            rows.extend(_simulate(spec, items, references, cs, cp))
        except (AuvtrackError, ValueError, ArithmeticError):
            for it in items:
                try:
                    rows.extend(_simulate(spec, [it], references, cs, cp))
                except (AuvtrackError, ValueError, ArithmeticError) as exc:
                    rows.append(_row(spec, it[0], cs, STATUS_ERROR, f"{type(exc).__name__}: {exc}", None))
    order = {c.name: k for k, c in enumerate(spec.controllers)}
    rows.sort(key=lambda r: (r["run_id"], order[r["controller"]]))
    return rows


def warm_up(spec: CampaignSpec | str = "paper") -> float:
    """Load the compiled loop kernels of the spec's plant and controllers (numba cache) in this process,
    with run 0 of each controller over two steps on a straight reference; returns the time taken [s].
    A plant name (``"paper"``, ``"full"``) warms that plant's default campaign."""
    import time

    t0 = time.perf_counter()
    if isinstance(spec, str):
        from ._spec import spec_from_dict

        kinds = ["corrected", "pid-los"] + (["constrained"] if spec == "full" else [])
        data = dict(
            campaign=dict(name="warm-up", runs=1, master_seed=0),
            scenario=dict(plant=spec, duration_s=0.02),
            controller=[dict(kind=k) for k in kinds],
            metrics=dict(envelope_dt_s=0.01),
        )
        spec = spec_from_dict(data, "warm-up")
    x = np.zeros(12)
    x[0] = 1.5
    sd = np.zeros(12)
    sd[6] = 1.5
    n = 3
    ref = SampledReference(
        np.arange(n) * 0.01, np.tile(x, (n, 1)) + np.outer(np.arange(n) * 0.01, sd), np.tile(sd, (n, 1))
    )
    if spec.path_following:
        return time.perf_counter() - t0  # the run functions load their own kernels
    short = dataclasses.replace(spec, duration_s=0.02, dt_s=0.01, envelope_dt_s=0.01, current_model="constant")
    cp = campaign_plant(short)
    for cs in short.controllers:
        if cs.kind in BATCH_KINDS:
            _batch(short, [build_run(short, 0, [ref], cs, plant=cp)], [ref], 1, cp)
    assert len(STATE_LABELS) == 12
    return time.perf_counter() - t0


def rerun(spec: CampaignSpec, index: int, controller_name: str, references=None):
    """One run of a campaign again, alone, with every step stored.

    Returns ``(BatchResult of 1 run (save_every = 1), sample, row)`` where ``row`` is the metrics row
    recomputed from the full-resolution result exactly as the campaign computes it (so it can be
    compared with the stored row: the runs are bit-for-bit identical).
    """
    names = [c.name for c in spec.controllers]
    if controller_name not in names:
        raise ConfigError(f"unknown controller {controller_name!r}; this campaign has {', '.join(names)}")
    if not (0 <= index < spec.runs):
        raise ConfigError(f"run id {index} is outside this campaign's runs 0..{spec.runs - 1}")
    cs = spec.controllers[names.index(controller_name)]
    if spec.path_following:
        raise ConfigError(
            f"campaign {spec.name!r} flies a path-following scenario: `campaign rerun` replays batch campaigns "
            "only; rerun the scenario with `auvtrack simulate SCENARIO --controller NAME`"
        )
    references = plan_references(spec) if references is None else references
    cp = campaign_plant(spec)
    item = build_run(spec, index, references, cs, plant=cp)
    br = _batch(spec, [item], references, 1, cp)
    status, m = _metrics(spec, br, 0, spec.save_every)
    sample = item[0]
    return br, sample, _row(spec, sample, cs, status, br.message[0], m)
