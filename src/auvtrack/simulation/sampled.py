"""Full NPS AUV II plant under a Python-level sampled controller (e.g. ``nmpc``), zero-order hold.

Loop kind ``sampled`` of plant ``npsauv`` (``simulate(..., plant="full", controller=<a controller
with loop_kind = "sampled">)``).  The plant is the same RK4 kernel as the other full-plant loops
(open-loop kernel ``_kernels.loop_full.open_loop_full``, step ``dt``), run between control instants
t_k = k h with the controller's command held; h (the controller's ``h``) is a whole number of plant steps.  The
controller sees the plant's 17 states (rigid body, fin and shaft states: servo and shaft speed
feedback) and returns the five plant commands.  Every controller call is timed:
wall clock (``time.perf_counter``) in ``stats["solve_time_s"]``, CPU time of the process
(``time.process_time``, what the call costs without waiting for a busy machine) in
``stats["solve_cpu_time_s"]``.

A sampled controller has ``start(x17, refs, feedforward) -> memory`` and
``control(x17, refs, memory) -> (commands (5,), memory, info)``, where ``refs (N+1, 12)`` and
``feedforward (N+1, 4)`` are the reference at the controller's nodes t_k + o_j h
(``controller.node_offsets``, integers o_0 = 0 < o_1 < ... < o_N).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..errors import ConfigError, ControlError
from ..models.npsauv_params import NpsAuvParams
from ._common import sample_reference
from .plants import LoopRun, RunSetup
from .result import Status

__all__ = ["sampled_loop"]


def _control_grid_reference(reference: Any, n_control: int, horizon: int, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Reference state and feedforward at t = j h, j = 0..n_control + horizon."""
    tc = np.arange(n_control + horizon + 1) * h
    if tc[-1] > float(reference.t[-1]) + 1e-9:
        raise ConfigError(
            f"the reference ends at t = {float(reference.t[-1]):.6g} s; the controller looks "
            f"{horizon * h:.6g} s ahead of the run's end, so plan at least {tc[-1]:.6g} s"
        )
    state, _, ff = reference.sample(tc)
    return np.ascontiguousarray(state), np.ascontiguousarray(ff)


def _run_status(x: np.ndarray, ref: np.ndarray, pitch_limit: float, min_surge: float, divergence_m: float) -> Status:
    if not np.all(np.isfinite(x)):
        return Status.NONFINITE
    if float(np.linalg.norm(x[6:9] - ref[6:9])) > divergence_m:
        return Status.DIVERGED
    if abs(x[10]) > pitch_limit:
        return Status.SINGULAR_ATTITUDE
    if x[0] < min_surge:
        return Status.SURGE_TOO_LOW
    return Status.OK


def _loop(
    controller: Any,
    X: np.ndarray,
    refs_c: np.ndarray,
    ff_c: np.ndarray,
    ref_plant: np.ndarray,
    offsets: np.ndarray,
    P: NpsAuvParams,
    dt: float,
    sub: int,
    n_control: int,
    pitch_limit: float,
    min_surge: float,
    divergence_m: float,
) -> tuple[Status, int, dict[str, Any]]:
    """The sampled closed loop; fills X (n+1, 17) and returns (status, last plant step, stats)."""
    from ._kernels.loop_full import open_loop_full

    commands = np.full((n_control, 5), np.nan)
    solve_time = np.full(n_control, np.nan)
    solve_cpu = np.full(n_control, np.nan)
    qp_fail = 0
    status, last, model_status, k = Status.OK, 0, 0, 0
    memory = None
    for k in range(n_control):
        i = k * sub
        status = _run_status(X[i], ref_plant[i], pitch_limit, min_surge, divergence_m)
        if status is not Status.OK:
            break
        window = k + offsets
        c0 = time.process_time()
        t0 = time.perf_counter()
        try:
            if memory is None:
                memory = controller.start(X[i], refs_c[window], ff_c[window])
            ui, memory, info = controller.control(X[i], refs_c[window], memory)
        except ControlError:
            status = Status.NONFINITE
            break
        solve_time[k] = time.perf_counter() - t0
        solve_cpu[k] = time.process_time() - c0
        qp_fail += int(info.get("qp_ok", 1.0) == 0.0)
        commands[k] = ui
        done, model_status, _ = open_loop_full(
            X[i], np.ascontiguousarray(np.tile(ui, (sub, 1))), P, float(dt), sub, X[i : i + sub + 1]
        )
        last = i + int(done)
        if done < sub:
            status = Status.NONFINITE
            break
    else:
        n = n_control * sub
        status = _run_status(X[n], ref_plant[n], pitch_limit, min_surge, divergence_m)
        last = n
    done_k = int(np.sum(np.isfinite(solve_time)))
    return (
        status,
        last,
        dict(
            control_steps=done_k,
            model_status=int(model_status),
            qp_failures=qp_fail,
            commands=commands[:done_k],
            solve_time_s=solve_time[:done_k],
            solve_cpu_time_s=solve_cpu[:done_k],
        ),
    )


def sampled_loop(s: RunSetup, controller: Any, reference: Any) -> LoopRun:
    """Closed loop of the full plant with a sampled controller (module docstring), loop kind ``sampled``.

    The control period is the controller's ``h``: a whole number of plant steps ``dt`` that divides
    the duration.  The result's ``u`` is the applied [T, delta_r, delta_s, delta_b]; a
    ``[T_cmd, ...]`` command is not defined for a shaft command, so ``u_cmd`` is None,
    ``stats["commands"]`` holds the (n_control, 5) plant commands and ``stats["solve_time_s"]`` the
    (n_control,) controller times [s].
    """
    if s.backend != "numba":
        raise ConfigError("the sampled loop runs the compiled plant kernel; use backend='numba'")
    if s.actuators.given:
        raise ConfigError(
            f"a sampled controller commands the actuators itself; Actuators({', '.join(s.actuators.given)}) "
            "does not apply (leave actuators=None)"
        )
    control_period_s = float(controller.h)
    n, dt, g = s.n, s.dt, s.guards
    sub = int(round(control_period_s / dt))
    if sub < 1 or abs(sub * dt - control_period_s) > 1e-9 or n % sub:
        raise ConfigError(
            f"control period {control_period_s} s must be a whole number of plant steps dt = {dt} s "
            f"and divide the duration {s.duration} s"
        )
    n_control = n // sub
    offsets = np.asarray(controller.node_offsets)
    refs_c, ff_c = _control_grid_reference(reference, n_control, int(offsets[-1]), control_period_s)
    ref_plant, _ = sample_reference(reference, s.t)
    X = np.full((n + 1, 17), np.nan)
    X[0] = s.x0
    status, last, loop_stats = _loop(
        controller, X, refs_c, ff_c, ref_plant, offsets, s.params, dt, sub, n_control,
        g.pitch_limit_rad, g.min_surge_m_s, g.divergence_m,
    )  # fmt: skip
    keep = slice(0, last + 1)
    epos = np.linalg.norm(X[keep, 6:9] - ref_plant[keep, 6:9], axis=1)
    stats: dict[str, Any] = dict(max_position_error_m=float(np.nanmax(epos)), **loop_stats)
    return LoopRun(
        status=status,
        last=last,
        x=X,
        reference=ref_plant,
        stats=stats,
        metadata=dict(control_period_s=control_period_s),
    )
