"""The REMUS 100 in the MSS demo's current under a sampled controller (``nmpc``), zero-order hold.

The plant, its integration scheme (``"quaternion"``: MSS's default; ``"euler"``: RK4) and the
current (:func:`auvtrack.simulation.path_following.mss_current_step`, the same seeded draws as the
``alos3d`` run) are those of :mod:`auvtrack.simulation.path_following`; the controller is called
from Python every ``hold_steps`` plant steps and its command is held in between.  The controller
does not see the current.  The per-call wall-clock and process CPU times are recorded.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import SimulationError
from ..models.remus100 import Remus100Params
from ._mss_quaternion import euler_from_quaternion_jit, quaternion_from_euler_mss
from .path_following import MssCurrentParams, _quaternion_step, _rk4_step, mss_current_samples

__all__ = ["SampledRemusRun", "run_sampled_remus"]


@njit(cache=True)
def _hold(
    x: np.ndarray,
    q: np.ndarray,
    ui: np.ndarray,
    pp: Remus100Params,
    Vc: np.ndarray,
    beta: np.ndarray,
    wc: float,
    h: float,
    i0: int,
    m: int,
    quaternion: bool,
    X: np.ndarray,
) -> int:
    """Advance x (and q) in place over samples i0 .. i0 + m - 1 with ui held; X[i] = state at t_i.
    Returns the first sample with a non-finite state, or i0 + m."""
    for i in range(i0, i0 + m):
        if not np.all(np.isfinite(x)):
            return i
        X[i] = x
        if quaternion:
            xn, qn = _quaternion_step(x, q, ui, pp, Vc[i], beta[i], wc, h)
            q[:] = qn
        else:
            xn = _rk4_step(x, ui, pp, Vc[i], beta[i], wc, h)
        x[:] = xn
    return i0 + m


@dataclass(frozen=True)
class SampledRemusRun:
    """Samples t_i = i h: state x (n, 12), held plant command u (n, 3) = [delta_r, delta_s, n_rpm],
    current (Vc, betaVc) (n,), per controller call its wall and CPU time [s] and info dict, and the loop's wall time."""

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    Vc: np.ndarray
    betaVc: np.ndarray
    step_wall_s: np.ndarray
    step_cpu_s: np.ndarray
    infos: list[dict[str, float]]
    status: str
    message: str
    wall_s: float  # wall time of the closed loop (controller + plant), compilation excluded


def run_sampled_remus(
    x0: np.ndarray,
    control: Callable[[int, np.ndarray], tuple[np.ndarray, dict[str, float]]],
    *,
    plant: Remus100Params,
    current: MssCurrentParams | None,
    seed: int,
    time_step: float,
    hold_steps: int,
    duration: float,
    kinematics: str = "quaternion",
    compiled: bool = True,
) -> SampledRemusRun:
    """Fly ``control(i, x) -> (ui [delta_r, delta_s, n_rpm], info)`` called at samples i = 0, m, 2m, ...
    (m = ``hold_steps``) in the MSS ``current`` (None: still water); the run stops early (status ``"diverged"``) if the state becomes non-finite.
    ``compiled=False`` runs the plant uncompiled (the same source as Python: for short runs, no compile)."""
    if kinematics not in ("euler", "quaternion"):
        raise SimulationError(f"kinematics must be 'euler' or 'quaternion', got {kinematics!r}")
    n = int(round(duration / time_step)) + 1
    if current is None:  # still water
        Vc, beta, wc = np.zeros(n), np.zeros(n), 0.0
    else:
        Vc, beta = mss_current_samples(current, time_step, n, seed)
        wc = float(current.vertical)
    x = np.ascontiguousarray(x0, dtype=np.float64).copy()
    q = np.empty(4)
    quat = kinematics == "quaternion"
    if quat:
        quaternion_from_euler_mss(x[9], x[10], x[11], q)
        x[9], x[10], x[11] = euler_from_quaternion_jit(q)
    X, U = np.zeros((n, 12)), np.zeros((n, 3))
    hold = _hold if compiled else _hold.py_func
    hold(x.copy(), q.copy(), np.zeros(3), plant, Vc, beta, wc, float(time_step), 0, 0, quat, X)  # compile
    wall = time.perf_counter()
    walls: list[float] = []
    cpus: list[float] = []
    infos: list[dict[str, float]] = []
    status, message, i = "ok", "", 0
    while i < n:
        w0, c0 = time.perf_counter(), time.process_time()
        ui, info = control(i, x.copy())
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
        infos.append(info)
        ui = np.ascontiguousarray(ui, dtype=np.float64)
        m = min(hold_steps, n - i)
        U[i : i + m] = ui
        done = hold(x, q, ui, plant, Vc, beta, wc, float(time_step), i, m, quat, X)
        if done < i + m:
            status, message, n = "diverged", f"the state became non-finite at t = {done * time_step:.2f} s", done
            break
        i += m
    wall = time.perf_counter() - wall
    return SampledRemusRun(
        t=np.arange(n) * time_step,
        x=X[:n],
        u=U[:n],
        Vc=Vc[:n],
        betaVc=beta[:n],
        step_wall_s=np.array(walls),
        step_cpu_s=np.array(cpus),
        infos=infos,
        status=status,
        message=message,
        wall_s=wall,
    )
