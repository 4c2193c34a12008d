"""Batch closed-loop simulation: many vehicles at once on the compiled kernels (prange over cores)."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.paper import INPUT_LABELS, STATE_LABELS, paper_params, paper_params_array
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
from .memory import check_memory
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
    initial_states,
    *,
    controllers: Sequence,
    references: Sequence,
    duration: float,
    dt: float = 0.01,
    reference_index=None,
    vehicles: Sequence[Vehicle] | Vehicle | None = None,
    environments: Sequence[Environment] | Environment | None = None,
    save_every: int = 1,
    fin_limit_rad: float | None = None,
    fin_rate_limit_rad_s: float | None = None,
    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
    min_surge_m_s: float = DEFAULT_MIN_SURGE_M_S,
    divergence_m: float = DEFAULT_DIVERGENCE_M,
) -> BatchResult:
    """Simulate B closed-loop runs of model (6) in parallel; each keeps its own status.

    Parameters
    ----------
    initial_states : (B, 12) array
    controllers : sequence of B controllers (same variant), e.g. ``BacksteppingController``
    references : sequence of R references; ``reference_index (B,)`` picks one per run (default: all 0)
    vehicles, environments : one for all runs or one per run (plant parameters; e.g. currents)
    save_every : int
        Store every ``save_every``-th sample (metrics such as the maximum error use every step).
    """
    from ._kernels.loop import N_RUN_STATS, closed_loop_paper_batch

    X0 = np.array(initial_states, dtype=np.float64)
    if X0.ndim != 2 or X0.shape[1] != 12:
        raise ConfigError(f"initial_states must be (B, 12), got {X0.shape}")
    B = X0.shape[0]
    for b in range(B):
        check_initial_state(X0[b], closed_loop=True, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
    if len(controllers) != B:
        raise ConfigError(f"need one controller per run: {len(controllers)} controllers for {B} runs")
    if not isinstance(save_every, int) or save_every < 1:
        raise ConfigError(f"save_every must be an integer >= 1, got {save_every!r}")
    t, n = _grid(duration, dt)
    check_memory(duration=duration, dt=dt, channels=33, runs=B, decimate=save_every)  # x, u, u_cmd, V3, ref
    if isinstance(vehicles, Vehicle) or vehicles is None:
        vehicles = [vehicles or load_vehicle("nps-auv-ii-paper")] * B
    if isinstance(environments, Environment) or environments is None:
        environments = [environments or load_environment(vehicles[0].default_environment)] * B
    if len(vehicles) != B or len(environments) != B:
        raise ConfigError("vehicles and environments must be one object or one per run")
    P = paper_params_array([paper_params(v, e) for v, e in zip(vehicles, environments)])
    args = [controller_kernel_arguments(c) for c in controllers]
    laws = {type(a[2]) for a in args}
    variants = {a[3] for a in args}
    if len(variants) != 1 or len(laws) != 1:
        raise ConfigError("all controllers of one batch must use the same law and variant")
    CS = np.ascontiguousarray([a[0] for a in args], dtype=np.float64)
    C = paper_params_array([a[1] for a in args])
    G = record_array(laws.pop(), [a[2] for a in args])
    ridx = np.zeros(B, np.int64) if reference_index is None else np.asarray(reference_index, dtype=np.int64)
    if ridx.shape != (B,) or ridx.min() < 0 or ridx.max() >= len(references):
        raise ConfigError("reference_index must have one entry per run, each < len(references)")
    sampled = [sample_reference(r, t) for r in references]
    R = np.ascontiguousarray([s[0] for s in sampled])
    Rd = np.ascontiguousarray([s[1] for s in sampled])
    fin_limit = vehicles[0].actuators.fin_limit_rad if fin_limit_rad is None else float(fin_limit_rad)
    fin_rate = (
        vehicles[0].actuators.fin_rate_limit_rad_s if fin_rate_limit_rad_s is None else float(fin_rate_limit_rad_s)
    )
    M = n // save_every + 1
    ox = np.full((B, M, 12), np.nan)
    ou = np.full((B, M, 4), np.nan)
    oc = np.full((B, M, 4), np.nan)
    ov = np.full((B, M), np.nan)
    ost = np.zeros((B, N_RUN_STATS))
    status = np.zeros(B, np.int64)
    last = np.zeros(B, np.int64)
    wall0 = time.perf_counter()
    closed_loop_paper_batch(
        CS,
        X0,
        R,
        Rd,
        ridx,
        P,
        C,
        G,
        variants.pop(),
        float(dt),
        n,
        fin_limit,
        fin_rate,
        math.pi / 2 - pitch_margin_rad,
        min_surge_m_s,
        divergence_m,
        save_every,
        ox,
        ou,
        oc,
        ov,
        ost,
        status,
        last,
    )
    wall = time.perf_counter() - wall0
    ts = t[::save_every][:M]
    limits = dict(divergence_m=divergence_m, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
    statuses = tuple(Status.from_code(s) for s in status)
    messages = []
    for b in range(B):
        j = min(int(last[b]) // save_every, M - 1)
        xb = ox[b, j] if np.all(np.isfinite(ox[b, j])) else X0[b]
        messages.append(_status_message(statuses[b], float(t[last[b]]), xb, R[ridx[b], last[b]], limits))
    steps = np.maximum(last, 1).astype(float)
    return BatchResult(
        status=statuses,
        message=tuple(messages),
        t=ts,
        x=ox,
        u=ou,
        u_cmd=oc,
        lyapunov=ov,
        reference=R[ridx][:, ::save_every][:, :M],
        last_step=last,
        max_position_error_m=ost[:, 0],
        rudder_saturated_fraction=ost[:, 1] / steps,
        stern_saturated_fraction=ost[:, 2] / steps,
        stats=dict(wall_time_s=wall, runs=B, steps=n),
        metadata=dict(dt=float(dt), duration=float(duration), save_every=save_every, fin_limit_rad=fin_limit),
    )
