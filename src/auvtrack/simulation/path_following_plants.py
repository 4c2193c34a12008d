"""``alos3d`` closed loops per registered full plant (issue #14: alos3d on the helices of both vehicles).

``ALOS3D_LOOPS`` maps a plant name of the registry (:mod:`auvtrack.simulation.plants`: what ``"full"``
resolves to for the vehicle's family) to its loop.  Each loop takes the same arguments and returns a
:class:`~auvtrack.simulation.path_following.PathFollowingRun` (12 rigid-body states, the controller's
command ``[delta_r, delta_s, n_rpm]``, the log) plus the plant's full state and a note:

* ``remus100``: :func:`~auvtrack.simulation.path_following.run_alos3d_remus` (the MSS demo's loop), in still
  water (the MSS current set to zero);
* ``npsauv``: the full NPS AUV II (MSS npsauv.m, 17 states with first-order fin and shaft dynamics):
  the same controller step at every sample, its command turned into the plant's five commands
  ``[delta_r, delta_s, delta_bp, delta_bs, n] = [delta_r, delta_s, -delta_s, -delta_s, n]`` (bow planes = -stern,
  the NPS convention of the references, ``delta_b = -delta_s``), one RK4 step with the commands held
  (zero-order hold), the water's constant current of the plant parameters.

A new plant is one entry here (no vehicle-name branches).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from ..control.alos3d_controller import Alos3dParams, Alos3dState, alos3d_step, initial_alos3d_state
from ..errors import SimulationError
from ..models.remus100 import remus100_thrust
from ._kernels.loop_full import rk4_step_full_first_status
from .full import applied_paper_inputs
from .path_following import PATH_FOLLOWING_LOG_LABELS, MssCurrentParams, PathFollowingRun, run_alos3d_remus

__all__ = ["Alos3dLoopRun", "ALOS3D_LOOPS", "run_alos3d_npsauv", "run_alos3d_remus_still"]

_STILL = MssCurrentParams(
    speed=0.0,
    direction=0.0,
    vertical=0.0,
    speed_change_time=0.0,
    speed_final=0.0,
    speed_filter=1.0,
    direction_change_time=0.0,
    direction_final=0.0,
    direction_filter=1.0,
    direction_noise=0.0,
    speed_noise=0.0,
)
"""Still water in the MSS current model (no current, no random walk)."""


class Alos3dLoopRun(NamedTuple):
    """One ``alos3d`` run on a plant: the run, the plant's own state (N, n_state), the applied
    ``[T, delta_r, delta_s, delta_b]`` (N, 4) (propeller force [N], fins acting [rad]), a status text ('' = ok)."""

    run: PathFollowingRun
    plant_state: np.ndarray
    applied: np.ndarray
    stopped: str


@njit(cache=True)
def _loop_npsauv(
    x0: np.ndarray, points: np.ndarray, s0: Alos3dState, cp: Alos3dParams, P: Any, h: float,
    X: np.ndarray, U: np.ndarray, LOG: np.ndarray,
) -> tuple[int, int]:  # fmt: skip
    """Fill X (N, 17), U (N, 3), LOG (N, 7); (valid samples, model status of the failed step or 0)."""
    n = int(X.shape[0])
    x = x0.copy()
    k1, k2, k3, k4, xt, xn = np.empty(17), np.empty(17), np.empty(17), np.empty(17), np.empty(17), np.empty(17)
    ui = np.empty(5)
    s = s0
    for i in range(n):
        if not np.all(np.isfinite(x)):
            return i, 2
        cmd, s, out = alos3d_step(x, points, s, cp, h)
        X[i] = x
        U[i, 0], U[i, 1], U[i, 2] = cmd[0], cmd[1], cmd[2]
        LOG[i, 0], LOG[i, 1], LOG[i, 2], LOG[i, 3], LOG[i, 4] = out[0], out[1], out[2], out[3], out[4]
        LOG[i, 5], LOG[i, 6] = 0.0, 0.0
        ui[0], ui[1], ui[2], ui[3], ui[4] = cmd[0], cmd[1], -cmd[1], -cmd[1], cmd[2]
        status, _ = rk4_step_full_first_status(x, ui, P, h, k1, k2, k3, k4, xt, xn)
        if status != 0:
            return i + 1, status
        x[:] = xn
    return n, 0


def run_alos3d_npsauv(
    *, initial_state: np.ndarray, waypoints: np.ndarray, controller: Alos3dParams, initial_shaft_rpm: float,
    plant: Any, time_step: float, duration: float,
) -> Alos3dLoopRun:  # fmt: skip
    """``alos3d`` on the full NPS AUV II (module docstring); ``initial_state`` (17,), ``plant`` ``NpsAuvParams``."""
    n = int(round(duration / time_step)) + 1
    x0 = np.ascontiguousarray(initial_state, dtype=np.float64)
    if x0.shape != (17,):
        raise SimulationError(f"the full NPS AUV II needs a (17,) initial state, got {x0.shape}")
    s0 = initial_alos3d_state(float(x0[11]), float(initial_shaft_rpm))
    X, U, LOG = np.zeros((n, 17)), np.zeros((n, 3)), np.zeros((n, len(PATH_FOLLOWING_LOG_LABELS)))
    done, status = _loop_npsauv(x0, np.ascontiguousarray(waypoints), s0, controller, plant, float(time_step), X, U, LOG)
    stopped = ""
    if done < n:
        why = "the propeller model is undefined (reverse thrust)" if status == 1 else "the state became non-finite"
        stopped = f"{why} at t = {(done - 1 if status else done) * time_step:.2f} s"
        done = max(done, 1)
    run = PathFollowingRun(
        t=np.arange(done) * time_step, x=X[:done, :12], u=U[:done], log=LOG[:done], waypoints=waypoints, seed=None
    )
    return Alos3dLoopRun(run=run, plant_state=X[:done], applied=applied_paper_inputs(X[:done], plant), stopped=stopped)


def run_alos3d_remus_still(
    *, initial_state: np.ndarray, waypoints: np.ndarray, controller: Alos3dParams, initial_shaft_rpm: float,
    plant: Any, time_step: float, duration: float,
) -> Alos3dLoopRun:  # fmt: skip
    """``alos3d`` on the REMUS 100 (the MSS demo's loop, RK4 on the Euler-angle states) in still water."""
    n = int(round(duration / time_step)) + 1
    try:
        run = run_alos3d_remus(
            initial_state=np.asarray(initial_state[:12], dtype=float),
            waypoints=waypoints,
            controller=controller,
            initial_shaft_rpm=initial_shaft_rpm,
            plant=plant,
            current=_STILL,
            time_step=time_step,
            duration=duration,
            noise=np.zeros((n, 2)),
        )
    except SimulationError as exc:
        raise SimulationError(f"alos3d on the REMUS 100: {exc}") from exc
    thrust = remus100_thrust(run.u[:, 2], run.x, plant)
    applied = np.column_stack([thrust, run.u[:, 0], run.u[:, 1], np.zeros(run.t.size)])  # no bow planes
    return Alos3dLoopRun(run=run, plant_state=run.x, applied=applied, stopped="")


ALOS3D_LOOPS: dict[str, Callable[..., Alos3dLoopRun]] = {
    "remus100": run_alos3d_remus_still,
    "npsauv": run_alos3d_npsauv,
}
"""Registered full plant name -> its ``alos3d`` loop (keyword arguments as :func:`run_alos3d_npsauv`)."""
