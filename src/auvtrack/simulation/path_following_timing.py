"""Per-step compute time of the path-following controller ``alos3d``, by replaying a run.

The closed loop (:mod:`auvtrack.simulation.path_following`) is one compiled kernel, so it cannot
time its own controller calls.  :func:`time_alos3d_steps` replays a finished run instead: it calls
the compiled controller step once per sample on the recorded states, in order, from the same
initial controller state, and times every call with ``time.perf_counter_ns``.  Because the
controller is deterministic, the replay reproduces the run's commands (returned, so that the caller
can check it).  Each measured call includes numba's dispatch from Python (typing the arguments),
which is larger than the step itself; the numbers are therefore an upper bound on the step.
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from ..control.alos3d_controller import Alos3dParams, Alos3dState, alos3d_step

__all__ = ["time_alos3d_steps"]


@njit(cache=True)
def _alos3d_step_kernel(
    x: np.ndarray, points: np.ndarray, s: Alos3dState, p: Alos3dParams, h: float
) -> tuple[tuple[float, float, float], Alos3dState, tuple[float, float, float, float, int]]:
    return alos3d_step(x, points, s, p, h)


def time_alos3d_steps(
    states: np.ndarray, points: np.ndarray, controller: Alos3dParams, initial: Alos3dState, h: float
) -> tuple[np.ndarray, np.ndarray]:
    """Seconds per controller call (N,) and the replayed commands (N, 3), for the (N, 12) ``states``."""
    x_all = np.ascontiguousarray(states[:, :12], dtype=np.float64)
    pts = np.ascontiguousarray(points, dtype=np.float64)
    s = initial
    _alos3d_step_kernel(x_all[0], pts, s, controller, h)  # compile (or load) before timing
    n = x_all.shape[0]
    times = np.empty(n)
    cmds = np.empty((n, 3))
    clock = time.perf_counter_ns
    for i in range(n):
        x = x_all[i]
        t0 = clock()
        cmd, s, _ = _alos3d_step_kernel(x, pts, s, controller, h)
        times[i] = (clock() - t0) * 1e-9
        cmds[i] = cmd
    return times, cmds
