"""Batch closed-loop simulation: many vehicles at once on the compiled kernels (prange over cores).

The batch loop is the plant's (``plants.register_plant(..., batch=...)``; model (6):
``paper_plant.run_batch``)."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ConfigError, SimulationError
from ..models.paper import INPUT_LABELS, STATE_LABELS
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from ._common import _grid, _status_message, check_initial_state, sample_reference
from .memory import check_memory
from .options import Actuators, Guards, Output, Plant, option
from .plants import BatchSetup, PlantDefinition, get_plant, registered_plants, resolve_plant
from .result import SimulationResult, Status

__all__ = ["simulate_batch", "BatchResult"]


@dataclass(frozen=True, slots=True, kw_only=True)
class BatchResult:
    """B closed-loop runs, stored every ``save_every`` steps.

    Attributes
    ----------
    status : tuple of Status (B,)
    message : tuple of str (B,)
    t : (M,) [s]  sample times of the stored rows
    x : (B, M, 12); u, u_cmd : (B, M, 4); lyapunov : (B, M); reference : (B, M, 12)
        Rows after a run stopped are NaN.
    last_step : (B,) int  the step at which each run stopped (n_steps when it finished)
    max_position_error_m, rudder_saturated_fraction, stern_saturated_fraction : (B,)
        Computed on every step (not only the stored ones).
    """

    status: tuple
    message: tuple
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    u_cmd: np.ndarray
    lyapunov: np.ndarray
    reference: np.ndarray
    last_step: np.ndarray
    max_position_error_m: np.ndarray
    rudder_saturated_fraction: np.ndarray
    stern_saturated_fraction: np.ndarray
    stats: Mapping[str, Any] = field(default_factory=dict)
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.status)

    def run(self, i: int) -> SimulationResult:
        """Run ``i`` as a ``SimulationResult`` (stored rows only)."""
        keep = np.isfinite(self.x[i, :, 0])
        n = int(keep.sum())
        return SimulationResult(
            status=self.status[i],
            message=self.message[i],
            t=self.t[:n],
            x=self.x[i, :n],
            u=self.u[i, :n],
            u_cmd=self.u_cmd[i, :n],
            lyapunov=self.lyapunov[i, :n],
            reference=self.reference[i, :n],
            state_labels=STATE_LABELS,
            input_labels=INPUT_LABELS,
            stats={},
            metadata=dict(self.metadata),
        )


def simulate_batch(
    initial_states: Any,
    *,
    controllers: Sequence[Any],
    references: Sequence[Any],
    reference_index: Any = None,
    duration: float,
    dt: float = 0.01,
    plant: str | Plant = "paper",
    vehicles: Sequence[Vehicle] | Vehicle | None = None,
    environments: Sequence[Environment] | Environment | None = None,
    actuators: Actuators | None = None,
    guards: Guards | None = None,
    output: Output | None = None,
    currents: Any = None,
) -> BatchResult:
    """Simulate B closed-loop runs in parallel on the plant's batch loop; each keeps its own status.

    Parameters
    ----------
    initial_states : (B, 12) array
    controllers : sequence of B controllers (same law and variant), e.g. ``BacksteppingController``
    references : sequence of R references; ``reference_index (B,)`` picks one per run (default: all 0)
    plant : a registered plant with a batch loop (``"paper"``: model (6); ``"full"``: the full plant of the
        vehicle's family -- ``"npsauv"``, the full NPS AUV II, ``simulation/batch_full.py``, or ``"remus100"``,
        ``simulation/batch_fossen.py`` -- one vehicle and one water for all runs)
    vehicles, environments : one for all runs or one per run (plant parameters; e.g. currents)
    actuators, guards : as for ``simulate()`` (the fin limits default to the first vehicle's)
    output : Output, optional
        ``save_every``: store every ``save_every``-th sample (metrics such as the maximum error use
        every step); ``raise_on_failure`` (default True): raise ``SimulationError`` carrying the
        ``BatchResult`` when any run did not end ok (``False``: read ``status`` per run).
    currents : optional
        Plants with grid currents (the full plants): (B, 3) one constant NED current per run or
        (B, n_steps + 1, 3) one per run and sample [m/s]; None: each run's environment current.
    """
    act = option(actuators, Actuators, "actuators")
    grd = option(guards, Guards, "guards")
    out = option(output, Output, "output")
    first = vehicles[0] if isinstance(vehicles, Sequence) and vehicles else vehicles
    definition, variant = resolve_plant(plant, first)
    definition.check_actuators(act)
    if definition.batch is None:
        with_batch = [n for n in registered_plants() if get_plant(n).batch is not None]
        raise ConfigError(f"plant {definition.name!r} has no batch loop; plants with one: {', '.join(with_batch)}")
    X0 = np.array(initial_states, dtype=np.float64)
    if X0.ndim != 2 or X0.shape[1] != 12:
        raise ConfigError(f"initial_states must be (B, 12), got {X0.shape}")
    B = X0.shape[0]
    for b in range(B):
        check_initial_state(
            X0[b], closed_loop=True, pitch_margin_rad=grd.pitch_margin_rad, min_surge_m_s=grd.min_surge_m_s
        )
    if len(controllers) != B:
        raise ConfigError(f"need one controller per run: {len(controllers)} controllers for {B} runs")
    t, n = _grid(duration, dt)
    check_memory(duration=duration, dt=dt, channels=33, runs=B, decimate=out.save_every)  # x, u, u_cmd, V3, ref
    vehicles, environments = _per_run(definition, vehicles, environments, B)
    ridx = np.zeros(B, np.int64) if reference_index is None else np.asarray(reference_index, dtype=np.int64)
    if ridx.shape != (B,) or ridx.min() < 0 or ridx.max() >= len(references):
        raise ConfigError("reference_index must have one entry per run, each < len(references)")
    sampled = [sample_reference(r, t) for r in references]
    R = np.ascontiguousarray([s[0] for s in sampled])
    Rd = np.ascontiguousarray([s[1] for s in sampled])
    limits = definition.fin_limits
    fin_limit, fin_rate = limits(act, vehicles[0]) if limits else act.fin_limits(vehicles[0])
    setup = BatchSetup(
        plant=definition, variant=variant, X0=X0, controllers=list(controllers), vehicles=vehicles,
        environments=environments, R=R, Rd=Rd, ridx=ridx, t=t, n=n, dt=dt, fin_limit=fin_limit, fin_rate=fin_rate,
        actuators=act, guards=grd, save_every=out.save_every, currents=currents,
    )  # fmt: skip
    wall0 = time.perf_counter()
    raw = definition.batch(setup)
    wall = time.perf_counter() - wall0
    result = _batch_result(raw, t, n, X0, R, ridx, grd, out.save_every, wall)
    metadata = _metadata(setup, raw, duration)
    result = dataclasses.replace(result, stats={**result.stats, **raw.get("extra_stats", {})}, metadata=metadata)
    if out.raise_on_failure:
        _raise_on_failure(result)
    return result


def _metadata(b: BatchSetup, raw: Mapping[str, Any], duration: float) -> dict[str, Any]:
    """The batch's metadata: plant (and variant), step, horizon, storage, fin limit, the plant's own entries."""
    metadata: dict[str, Any] = dict(plant=b.plant.name)
    if b.variant is not None:
        metadata["plant_variant"] = b.variant
    metadata.update(dt=float(b.dt), duration=float(duration), save_every=b.save_every, fin_limit_rad=b.fin_limit)
    metadata.update(raw.get("metadata", {}))
    return metadata


def _raise_on_failure(result: BatchResult) -> None:
    failed = [b for b in range(len(result)) if result.status[b] is not Status.OK]
    if failed:
        b = failed[0]
        raise SimulationError(
            f"{len(failed)} of {len(result)} runs stopped; run {b} ({result.status[b].value}): {result.message[b]} "
            "(Output(raise_on_failure=False) returns every run's status)",
            partial_result=result,
        )


def _per_run(definition: PlantDefinition, vehicles: Any, environments: Any, B: int) -> tuple[list[Any], list[Any]]:
    """One vehicle and one environment per run (a single object, or None for the plant's default, is shared)."""
    if not isinstance(vehicles, Sequence):
        vehicles = [vehicles or (definition.load_vehicle or load_vehicle)(definition.default_vehicle)] * B
    if not isinstance(environments, Sequence):
        if environments is None:
            water = definition.default_environment
            environments = water(vehicles[0]) if water else load_environment(vehicles[0].default_environment)
        environments = [environments] * B
    if len(vehicles) != B or len(environments) != B:
        raise ConfigError("vehicles and environments must be one object or one per run")
    return list(vehicles), list(environments)


def _batch_result(
    raw: dict[str, np.ndarray],
    t: np.ndarray,
    n: int,
    X0: np.ndarray,
    R: np.ndarray,
    ridx: np.ndarray,
    grd: Guards,
    save_every: int,
    wall: float,
) -> BatchResult:
    """The BatchResult of the batch loop's arrays: statuses, messages, stored rows, per-run metrics."""
    ox, last = raw["x"], raw["last"]
    B, M = ox.shape[0], ox.shape[1]
    statuses = tuple(Status.from_code(s) for s in raw["status"])
    messages = []
    for b in range(B):
        j = min(int(last[b]) // save_every, M - 1)
        xb = ox[b, j] if np.all(np.isfinite(ox[b, j])) else X0[b]
        messages.append(_status_message(statuses[b], float(t[last[b]]), xb, R[ridx[b], last[b]], grd.limits()))
    steps = np.maximum(last, 1).astype(float)
    ost = raw["stats"]
    return BatchResult(
        status=statuses,
        message=tuple(messages),
        t=t[::save_every][:M],
        x=ox,
        u=raw["u"],
        u_cmd=raw["u_cmd"],
        lyapunov=raw["lyapunov"],
        reference=R[ridx][:, ::save_every][:, :M],
        last_step=last,
        max_position_error_m=ost[:, 0],
        rudder_saturated_fraction=ost[:, 1] / steps,
        stern_saturated_fraction=ost[:, 2] / steps,
        stats=dict(wall_time_s=wall, runs=B, steps=n),
    )
