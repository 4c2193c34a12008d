"""Batch closed-loop runs on the full NPS AUV II plant (MSS npsauv.m, shaft and fin actuators).

:func:`simulate_batch_full` is the full-plant counterpart of :func:`auvtrack.simulation.simulate_batch`:
B runs on ``_kernels.batch_full`` (each run is the single-run loop of ``simulate_full``; one thread:
campaigns spread batches over processes), each with its own controller and its own NED current on the grid (``auvtrack.models.currents``;
the controllers are never told the current).  Laws: ``ConstrainedController`` (the law commands
the actuators itself) or any controller of ``control.laws`` (``corrected``, ``printed``, ``pid-los``;
fins saturated and rate limited by the loop, shaft speed from the propeller model).

For the plant registry (``auvtrack.simulation.plants``): ``register_plant("full", batch=simulate_batch_full)``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.npsauv import NpsAuvModel
from ..models.paper import paper_params_array
from ..records import record_array
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from ._common import (
    DEFAULT_DIVERGENCE_M,
    DEFAULT_MIN_SURGE_M_S,
    _grid,
    _status_message,
    check_initial_state,
    controller_kernel_arguments,
    sample_reference,
)
from .batch import BatchResult
from .full import applied_paper_inputs, full_initial_state
from .memory import check_memory
from .result import Status

__all__ = ["simulate_batch_full", "batch_currents"]


def batch_currents(currents: Any, B: int, n: int, environment: Environment) -> np.ndarray:
    """(B, C, 3) contiguous NED grid currents: None -> the environment's constant current for every
    run; (B, 3) -> one constant current per run; (B, n+1, 3) -> one grid current per run."""
    if currents is None:
        return np.ascontiguousarray(np.tile(np.asarray(environment.current_ned_m_s, float), (B, 1, 1)))
    c = np.asarray(currents, dtype=np.float64)
    if c.shape == (B, 3):
        c = c[:, None, :]
    if c.ndim != 3 or c.shape[0] != B or c.shape[2] != 3 or c.shape[1] not in (1, n + 1):
        raise ConfigError(
            f"currents must be (B, 3) or (B, n_steps + 1, 3) = ({B}, {n + 1}, 3) NED [m/s], got {c.shape}"
        )
    if not np.all(np.isfinite(c)):
        raise ConfigError("currents must be finite NED velocities [m/s]")
    return np.ascontiguousarray(c)


def simulate_batch_full(
    initial_states: Any,
    *,
    controllers: Sequence[Any],
    references: Sequence[Any],
    duration: float,
    dt: float = 0.01,
    reference_index: Any = None,
    vehicle: Vehicle | None = None,
    environment: Environment | None = None,
    currents: Any = None,
    save_every: int = 1,
    fin_limit_rad: float | None = None,
    fin_rate_limit_rad_s: float | None = None,
    prop_floor: float = -math.inf,
    plant_variant: str = "mss",
    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
    min_surge_m_s: float = DEFAULT_MIN_SURGE_M_S,
    divergence_m: float = DEFAULT_DIVERGENCE_M,
) -> BatchResult:
    """B closed-loop runs of the full plant ``vehicle`` (default ``nps-auv-ii-mss``).

    initial_states : (B, 12) rigid-body states (actuators start as ``full_initial_state``).
    controllers : B controllers of one law (all ``ConstrainedController`` or all of one law and variant).
    currents : see :func:`batch_currents` (the environment's own current is then not used).
    fin_limit_rad, fin_rate_limit_rad_s, prop_floor : the loop's limits for laws that do not command
        the actuators themselves (default: the plant vehicle's fins, no shaft floor, as ``simulate_full``).

    Returns a ``BatchResult`` whose ``x`` holds the 12 rigid-body states, ``u`` the applied
    [T, delta_r, delta_s, delta_b], ``u_cmd`` the law's unlimited demands; ``stats`` adds per-run
    ``max_abs_shaft_cmd_rpm`` and ``max_abs_fin_cmd_deg`` (B,) (largest commands sent to the plant).
    """
    vehicle = vehicle or load_vehicle("nps-auv-ii-mss")
    environment = environment or load_environment(vehicle.default_environment)
    P, X0, t, n, cur, ridx, R, Rd = _prepare(
        initial_states, controllers, references, reference_index, duration, dt, vehicle, environment, currents,
        save_every, plant_variant, pitch_margin_rad, min_surge_m_s,
    )  # fmt: skip
    wall0 = time.perf_counter()
    outs, fin_limit = _run_kernels(
        controllers, X0, R, Rd, ridx, P, vehicle, float(dt), n, save_every, cur, fin_limit_rad, fin_rate_limit_rad_s,
        prop_floor, math.pi / 2 - pitch_margin_rad, float(min_surge_m_s), float(divergence_m),
    )  # fmt: skip
    wall = time.perf_counter() - wall0
    ox, oui, oc, ost, status, last, omax = outs
    limits = dict(divergence_m=divergence_m, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
    statuses = tuple(Status.from_code(int(s)) for s in status)
    messages, U = _messages_and_inputs(statuses, ox, X0, t, R, ridx, last, save_every, P, limits)
    steps = np.maximum(last, 1).astype(float)
    return BatchResult(
        status=statuses,
        message=messages,
        t=t[::save_every][: ox.shape[1]],
        x=ox[:, :, :12],
        u=U,
        u_cmd=oc,
        lyapunov=np.full(ox.shape[:2], np.nan),
        reference=R[ridx][:, ::save_every][:, : ox.shape[1]],
        last_step=last,
        max_position_error_m=ost[:, 0],
        rudder_saturated_fraction=ost[:, 1] / steps,
        stern_saturated_fraction=ost[:, 2] / steps,
        stats=dict(
            wall_time_s=wall,
            runs=int(ox.shape[0]),
            steps=n,
            max_abs_shaft_cmd_rpm=omax[:, 0].copy(),
            max_abs_fin_cmd_deg=np.degrees(omax[:, 1]),
        ),
        metadata=dict(
            plant="full",
            plant_variant=plant_variant,
            vehicle=vehicle.name,
            environment=environment.name,
            dt=float(dt),
            duration=float(duration),
            save_every=save_every,
            fin_limit_rad=float(fin_limit),
        ),
    )


def _run_kernels(
    controllers, X0, R, Rd, ridx, P, vehicle, dt, n, save_every, cur, fin_limit_rad, fin_rate_limit_rad_s,
    prop_floor, pitch_limit, min_surge_m_s, divergence_m,
):  # fmt: skip
    """Allocate the outputs and run the batch kernel of the controllers' law; returns (outputs, fin limit)."""
    from ._kernels.batch_full import batch_full_constrained, batch_full_law
    from ._kernels.loop import N_RUN_STATS

    B = X0.shape[0]
    M = n // save_every + 1
    outs = (
        np.full((B, M, 17), np.nan),
        np.full((B, M, 5), np.nan),
        np.full((B, M, 4), np.nan),
        np.zeros((B, N_RUN_STATS)),
        np.zeros(B, np.int64),
        np.zeros(B, np.int64),
        np.zeros((B, 2)),
    )
    kinds = {getattr(c, "loop_kind", "law") == "constrained" for c in controllers}
    if len(kinds) != 1:
        raise ConfigError("all controllers of one batch must use the same law")
    limits = (pitch_limit, min_surge_m_s, divergence_m)
    if kinds.pop():
        c0 = controllers[0]
        if any(c.propeller != c0.propeller or c.gains != c0.gains for c in controllers):
            raise ConfigError("constrained controllers of one batch must share the plant's propeller and the gains")
        md = paper_params_array([c.model for c in controllers])
        batch_full_constrained(X0, R, Rd, ridx, P, md, c0.propeller, c0.gains, dt, n, *limits, save_every, cur, *outs)
        return outs, c0.fin_limit_rad
    args = [controller_kernel_arguments(c) for c in controllers]
    laws = {type(a[2]) for a in args}
    variants = {a[3] for a in args}
    if len(variants) != 1 or len(laws) != 1:
        raise ConfigError("all controllers of one batch must use the same law and variant")
    CS = np.ascontiguousarray([a[0] for a in args], dtype=np.float64)
    C = paper_params_array([a[1] for a in args])
    G = record_array(laws.pop(), [a[2] for a in args])
    fin_limit = vehicle.actuators.fin_limit_rad if fin_limit_rad is None else float(fin_limit_rad)
    fin_rate = vehicle.actuators.fin_rate_limit_rad_s if fin_rate_limit_rad_s is None else float(fin_rate_limit_rad_s)
    batch_full_law(
        CS, X0, R, Rd, ridx, P, C, G, int(variants.pop()), dt, n, float(fin_limit), float(fin_rate), *limits,
        float(prop_floor), save_every, cur, *outs,
    )  # fmt: skip
    return outs, fin_limit


def _prepare(
    initial_states, controllers, references, reference_index, duration, dt, vehicle, environment, currents,
    save_every, plant_variant, pitch_margin_rad, min_surge_m_s,
):  # fmt: skip
    """Checked inputs of ``simulate_batch_full``: (P, X0 (B, 17), t, n, currents, ref index, R, R_dot)."""
    P = NpsAuvModel(vehicle, environment, plant_variant).params
    X12 = np.array(initial_states, dtype=np.float64)
    if X12.ndim != 2 or X12.shape[1] != 12:
        raise ConfigError(f"initial_states must be (B, 12), got {X12.shape}")
    B = X12.shape[0]
    if len(controllers) != B:
        raise ConfigError(f"need one controller per run: {len(controllers)} controllers for {B} runs")
    if not isinstance(save_every, int) or save_every < 1:
        raise ConfigError(f"save_every must be an integer >= 1, got {save_every!r}")
    for b in range(B):
        check_initial_state(X12[b], closed_loop=True, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
    X0 = np.ascontiguousarray([full_initial_state(x, P) for x in X12])
    t, n = _grid(duration, dt)
    check_memory(duration=duration, dt=dt, channels=52, runs=B, decimate=save_every)
    cur = batch_currents(currents, B, n, environment)
    ridx = np.zeros(B, np.int64) if reference_index is None else np.asarray(reference_index, dtype=np.int64)
    if ridx.shape != (B,) or ridx.min() < 0 or ridx.max() >= len(references):
        raise ConfigError("reference_index must have one entry per run, each < len(references)")
    sampled = [sample_reference(r, t) for r in references]
    R = np.ascontiguousarray([s[0] for s in sampled])
    Rd = np.ascontiguousarray([s[1] for s in sampled])
    return P, X0, t, n, cur, ridx, R, Rd


def _messages_and_inputs(statuses, ox, X0, t, R, ridx, last, save_every, P, limits):
    """Per-run status messages and the applied [T, delta_r, delta_s, delta_b] (B, M, 4) of the stored rows."""
    B, M = ox.shape[:2]
    messages = []
    U = np.full((B, M, 4), np.nan)
    for b in range(B):
        j = min(int(last[b]) // save_every, M - 1)
        xb = ox[b, j] if np.all(np.isfinite(ox[b, j])) else X0[b]
        messages.append(_status_message(statuses[b], float(t[last[b]]), xb[:12], R[ridx[b], last[b]], limits))
        keep = np.isfinite(ox[b, :, 0])
        U[b, keep] = applied_paper_inputs(ox[b, keep], P)
    return tuple(messages), U
