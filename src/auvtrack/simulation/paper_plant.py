"""Plant ``"paper"``: model (6) of the paper (12 states), its open loop, its law loop and its batch loop.

Registered with :func:`auvtrack.simulation.plants.register_plant` at import (``simulation/simulate.py``
imports this module).  ``backend="numba"`` runs the compiled kernels of ``_kernels/paper.py`` and
``_kernels/loop.py``; ``backend="numpy"`` the same RK4 on ``models.paper.paper_rhs`` in Python.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ConfigError
from ..models.paper import STATE_LABELS, PaperParams, paper_params, paper_params_array, paper_rhs
from ..records import record_array
from ._common import (
    _MESSAGES,
    _closed_loop_numpy,
    _inputs_array,
    _numpy_rk4,
    _saturate_open_loop,
    check_initial_state,
    controller_kernel_arguments,
    sample_reference,
)
from .guards import OPEN_LOOP_MIN_SURGE_M_S, first_violation, open_loop_message
from .options import Guards
from .plants import BatchSetup, LoopRun, RunSetup, register_plant
from .result import Status

__all__ = ["PAPER", "run_batch"]


def _params(vehicle: Any, environment: Any, variant: str | None) -> PaperParams:
    return paper_params(vehicle, environment)


def _initial_state(x0: Any, closed_loop: bool, guards: Guards, params: Any) -> np.ndarray:
    return check_initial_state(
        x0, closed_loop=closed_loop, pitch_margin_rad=guards.pitch_margin_rad, min_surge_m_s=guards.min_surge_m_s
    )


def _open_loop_numpy(s: RunSetup, tau: np.ndarray, X: np.ndarray) -> int:
    """RK4 on ``paper_rhs`` in Python; returns the last valid step (stops at a non-finite or guarded row)."""
    X[0] = s.x0
    for k in range(s.n):
        X[k + 1] = _numpy_rk4(lambda x: paper_rhs(0.0, x, tau[k], s.params), X[k], s.dt)
        if not np.all(np.isfinite(X[k + 1])):
            return k
        guard = first_violation(
            X[k + 1 : k + 2], pitch_margin_rad=s.guards.pitch_margin_rad, min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S
        )[1]
        if guard is not Status.OK:
            return k + 1  # kept: the guard below names it
    return s.n


def _open_loop(s: RunSetup, inputs: Any) -> LoopRun:
    """Inputs (4,), (n, 4) or callable, saturated and rate limited as the closed loop's fins."""
    n = s.n
    tau = _saturate_open_loop(_inputs_array(inputs, s.t), s.fin_limit, s.fin_rate, s.dt)
    X = np.full((n + 1, 12), np.nan)
    if s.backend == "numba":
        from ._kernels.paper import open_loop_paper

        last = int(open_loop_paper(s.x0, tau, s.params, float(s.dt), n, X))
    else:
        last = _open_loop_numpy(s, tau, X)
    status = Status.OK if last == n else Status.NONFINITE
    # the same guards as the closed loop (no reference: no divergence check); model (6) holds for u >= 0
    margin = s.guards.pitch_margin_rad
    k, guard = first_violation(X[: last + 1], pitch_margin_rad=margin, min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S)
    if guard is not Status.OK:
        status, last = guard, k
    t_last = float(s.t[last])
    if status is Status.NONFINITE:
        msg = _MESSAGES[status].format(t=t_last)
    else:
        msg = open_loop_message(status, t_last, X[last], pitch_margin_rad=margin, min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S)
    return LoopRun(status=status, last=last, x=X, u=np.vstack([tau, tau[-1:]]), message=msg)


def _law_loop(s: RunSetup, controller: Any, reference: Any) -> LoopRun:
    """A control law compiled into the RK4 loop (``closed_loop_paper``), or its numpy twin."""
    n, g = s.n, s.guards
    ref, ref_dot = sample_reference(reference, s.t)
    X = np.full((n + 1, 12), np.nan)
    U = np.full((n + 1, 4), np.nan)
    u_cmd = np.full((n + 1, 4), np.nan)
    V3 = np.full(n + 1, np.nan)
    stats: dict[str, Any] = {}
    if s.backend == "numba":
        from ._kernels.loop import N_RUN_STATS, closed_loop_paper

        cstate, cparams, gains, variant = controller_kernel_arguments(controller)
        st = np.zeros(N_RUN_STATS)
        code, last = closed_loop_paper(
            cstate, s.x0, ref, ref_dot, s.params, cparams, gains, int(variant), float(s.dt), n,
            s.fin_limit, s.fin_rate, g.pitch_limit_rad, g.min_surge_m_s, g.divergence_m,
            X, U, u_cmd, V3, st,
        )  # fmt: skip
        status = Status.from_code(code)
        stats.update(
            max_position_error_m=float(st[0]), rudder_saturated_steps=int(st[1]), stern_saturated_steps=int(st[2])
        )
    else:
        P, dt = s.params, s.dt
        status, last = _closed_loop_numpy(
            s.x0, ref, ref_dot, controller, n, s.fin_limit, s.fin_rate * dt,
            g.pitch_limit_rad, g.min_surge_m_s, g.divergence_m, X, U, u_cmd, V3, stats,
            plant_inputs=lambda tau, x: tau,
            plant_step=lambda x, tau: _numpy_rk4(lambda z: paper_rhs(0.0, z, tau, P), x, dt),
        )  # fmt: skip
    return LoopRun(status=status, last=int(last), x=X, u=U, u_cmd=u_cmd, lyapunov=V3, reference=ref, stats=stats)


def run_batch(b: BatchSetup) -> dict[str, np.ndarray]:
    """The batch loop of model (6) (``closed_loop_paper_batch``, prange over runs): stored rows and stats."""
    from ._kernels.loop import N_RUN_STATS, closed_loop_paper_batch

    if b.currents is not None:
        raise ConfigError(
            f"plant {b.plant.name!r} takes each run's current from its environment (environments=...), "
            "not a grid current (currents=...)"
        )
    X0, n, save_every, guards = b.X0, b.n, b.save_every, b.guards
    B = X0.shape[0]
    P = paper_params_array([paper_params(v, e) for v, e in zip(b.vehicles, b.environments)])
    args = [controller_kernel_arguments(c) for c in b.controllers]
    laws = {type(a[2]) for a in args}
    variants = {a[3] for a in args}
    if len(variants) != 1 or len(laws) != 1:
        raise ConfigError("all controllers of one batch must use the same law and variant")
    CS = np.ascontiguousarray([a[0] for a in args], dtype=np.float64)
    C = paper_params_array([a[1] for a in args])
    G = record_array(laws.pop(), [a[2] for a in args])
    M = n // save_every + 1
    out = dict(
        x=np.full((B, M, 12), np.nan),
        u=np.full((B, M, 4), np.nan),
        u_cmd=np.full((B, M, 4), np.nan),
        lyapunov=np.full((B, M), np.nan),
        stats=np.zeros((B, N_RUN_STATS)),
        status=np.zeros(B, np.int64),
        last=np.zeros(B, np.int64),
    )
    closed_loop_paper_batch(
        CS, X0, b.R, b.Rd, b.ridx, P, C, G, variants.pop(), float(b.dt), n, b.fin_limit, b.fin_rate,
        guards.pitch_limit_rad, guards.min_surge_m_s, guards.divergence_m, save_every,
        out["x"], out["u"], out["u_cmd"], out["lyapunov"], out["stats"], out["status"], out["last"],
    )  # fmt: skip
    return out


PAPER = register_plant(
    "paper",
    family="paper6",
    description="model (6) of the paper, 12 states",
    state_labels=STATE_LABELS,
    params=_params,
    initial_state=_initial_state,
    open_loop=_open_loop,
    loops={"law": _law_loop},
    batch=run_batch,
)
