"""Closed-loop path following of the REMUS 100 with ``alos3d``, integrated as MSS does.

The loop of MSS ``CRAFT/AUV/SIMremus100.m`` (commit 736a3d1), control method 4, Euler-angle option:
at every sample t_i = i h the controller (:func:`auvtrack.control.alos3d_controller.alos3d_step`)
computes the command from x(t_i), the ocean current is advanced (:func:`mss_current_step`), and the
plant (:func:`auvtrack.models.remus100.remus100_rhs`) is integrated over [t_i, t_i + h] by one
classical RK4 step with the command and the current held (zero-order hold).  Everything recorded at
sample i (state, command, path errors, estimates, current) belongs to t_i, as MSS's ``simData``.

The current's small random walk uses a numpy ``Generator`` seeded by the scenario (``noise`` may
instead be given, e.g. a replay of another run's draws); the per-step draws are
``noise[i] = (n_beta, n_V)``: ``betaVc += sigma_beta n_beta``, ``Vc += sigma_V n_V``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ..control.alos3d_controller import Alos3dParams, Alos3dState, alos3d_step, initial_alos3d_state
from ..errors import SimulationError
from ..models.remus100 import Remus100Params, remus100_rhs
from ._mss_quaternion import (
    euler_from_quaternion_jit,
    quaternion_exp_step,
    quaternion_from_euler_mss,
    rotate_by_quaternion,
)

__all__ = [
    "MssCurrentParams",
    "mss_current_step",
    "mss_current_samples",
    "PathFollowingRun",
    "run_alos3d_remus",
    "path_error_metrics",
    "PATH_FOLLOWING_LOG_LABELS",
]

PATH_FOLLOWING_LOG_LABELS = ("y_e", "z_e", "alpha_c_hat", "beta_c_hat", "waypoint_index", "Vc", "betaVc")


class MssCurrentParams(NamedTuple):
    """The ocean current of SIMremus100.m, method 4 (SI, rad), built by name from the scenario."""

    speed: float  # Vc before speed_change_time [m/s]
    direction: float  # betaVc before direction_change_time [rad]
    vertical: float  # w_c [m/s]
    speed_change_time: float  # [s]
    speed_final: float  # [m/s]
    speed_filter: float  # w_V of the first-order approach [rad/s]
    direction_change_time: float  # [s]
    direction_final: float  # [rad]
    direction_filter: float  # w_beta [rad/s]
    direction_noise: float  # sigma_beta [rad per step]
    speed_noise: float  # sigma_V [m/s per step]


@register_jitable
def mss_current_step(
    Vc: float, betaVc: float, t: float, c: MssCurrentParams, h: float, n_beta: float, n_V: float
) -> tuple[float, float]:
    """Current at sample t (SIMremus100.m, method 4): the set values until the change times, then a
    first-order approach ``exp(-h w) x + (1 - exp(-h w)) x_final``; plus the per-step draws."""
    if t > c.speed_change_time:
        a = math.exp(-h * c.speed_filter)
        Vc = a * Vc + (1.0 - a) * c.speed_final
    else:
        Vc = c.speed
    if t > c.direction_change_time:
        a = math.exp(-h * c.direction_filter)
        betaVc = a * betaVc + (1.0 - a) * c.direction_final
    else:
        betaVc = c.direction
    return Vc + c.speed_noise * n_V, betaVc + c.direction_noise * n_beta


def mss_current_samples(cur: MssCurrentParams, h: float, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(Vc, betaVc) (n,) at t_i = i h, with the draws ``default_rng(seed).standard_normal((n, 2))`` of the alos3d run."""
    noise = np.random.default_rng(seed).standard_normal((n, 2))
    Vc, beta = np.empty(n), np.empty(n)
    v, b = cur.speed, cur.direction
    for i in range(n):
        v, b = mss_current_step(v, b, i * h, cur, h, noise[i, 0], noise[i, 1])
        Vc[i], beta[i] = v, b
    return Vc, beta


@register_jitable
def _rk4_step(
    x: np.ndarray, ui: np.ndarray, pp: Remus100Params, Vc: float, betaVc: float, wc: float, h: float
) -> np.ndarray:
    """Classical RK4 over one step, command and current held (SIMremus100.m, Euler-angle option)."""
    k1, k2, k3, k4 = np.empty(12), np.empty(12), np.empty(12), np.empty(12)
    remus100_rhs(x, ui, pp, Vc, betaVc, wc, k1)
    remus100_rhs(x + 0.5 * h * k1, ui, pp, Vc, betaVc, wc, k2)
    remus100_rhs(x + 0.5 * h * k2, ui, pp, Vc, betaVc, wc, k3)
    remus100_rhs(x + h * k3, ui, pp, Vc, betaVc, wc, k4)
    return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


@register_jitable
def _quaternion_step(
    x: np.ndarray, q: np.ndarray, ui: np.ndarray, pp: Remus100Params, Vc: float, betaVc: float, wc: float, h: float
) -> tuple[np.ndarray, np.ndarray]:
    """SIMremus100.m's quaternion option: forward Euler for nu, backward Euler for the position with
    the old attitude, exact quaternion update with the new angular velocity (:mod:`._mss_quaternion`)."""
    xdot = np.empty(12)
    remus100_rhs(x, ui, pp, Vc, betaVc, wc, xdot)
    xn = x.copy()
    xn[0:6] = x[0:6] + h * xdot[0:6]
    xn[6:9] = x[6:9] + h * rotate_by_quaternion(q, xn[0:3])
    qn = quaternion_exp_step(q, xn[3:6], h)
    xn[9], xn[10], xn[11] = euler_from_quaternion_jit(qn)
    return xn, qn


@njit(cache=True)
def _loop(
    x0: np.ndarray,
    points: np.ndarray,
    s0: Alos3dState,
    cp: Alos3dParams,
    pp: Remus100Params,
    cur: MssCurrentParams,
    h: float,
    noise: np.ndarray,
    quaternion: bool,
    X: np.ndarray,
    U: np.ndarray,
    LOG: np.ndarray,
) -> int:
    """Fill X (N, 12), U (N, 3), LOG (N, 7); return the number of valid samples (N unless non-finite)."""
    n = int(X.shape[0])
    x = x0.copy()
    q = np.empty(4)
    if quaternion:
        quaternion_from_euler_mss(x0[9], x0[10], x0[11], q)
        x[9], x[10], x[11] = euler_from_quaternion_jit(q)
    s = s0
    Vc, betaVc = cur.speed, cur.direction
    ui = np.empty(3)
    for i in range(n):
        if not np.all(np.isfinite(x)):
            return i
        cmd, s, out = alos3d_step(x, points, s, cp, h)
        Vc, betaVc = mss_current_step(Vc, betaVc, i * h, cur, h, noise[i, 0], noise[i, 1])
        X[i] = x
        ui[0], ui[1], ui[2] = cmd[0], cmd[1], cmd[2]
        U[i] = ui
        LOG[i, 0], LOG[i, 1], LOG[i, 2], LOG[i, 3], LOG[i, 4] = out[0], out[1], out[2], out[3], out[4]
        LOG[i, 5], LOG[i, 6] = Vc, betaVc
        if quaternion:
            x, q = _quaternion_step(x, q, ui, pp, Vc, betaVc, cur.vertical, h)
        else:
            x = _rk4_step(x, ui, pp, Vc, betaVc, cur.vertical, h)
    return n


@dataclass(frozen=True)
class PathFollowingRun:
    """Samples t_i = i h of one run: state x (N, 12), plant command u (N, 3) = [delta_r, delta_s, n_rpm],
    and the log (N, 7) of :data:`PATH_FOLLOWING_LOG_LABELS` (waypoint_index 0-based, after this step's switch)."""

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    log: np.ndarray
    waypoints: np.ndarray
    seed: int | None

    def signal(self, name: str) -> np.ndarray:
        """A log column by label."""
        return self.log[:, PATH_FOLLOWING_LOG_LABELS.index(name)]


def run_alos3d_remus(
    *,
    initial_state: np.ndarray,
    waypoints: np.ndarray,
    controller: Alos3dParams,
    initial_shaft_rpm: float,
    plant: Remus100Params,
    current: MssCurrentParams,
    time_step: float,
    duration: float,
    seed: int | None = None,
    noise: np.ndarray | None = None,
    kinematics: str = "euler",
) -> PathFollowingRun:
    """Fly the waypoint path with ``alos3d`` on the REMUS 100 (see the module docstring).

    ``waypoints`` must come from :func:`auvtrack.control.guidance.check_waypoints`. Exactly one of
    ``seed`` (numpy ``default_rng(seed).standard_normal((N, 2))``) and ``noise`` (N, 2) is given.
    ``kinematics``: ``"euler"`` (RK4 on the 12 Euler-angle states, MSS's Euler option) or
    ``"quaternion"`` (MSS's default unit-quaternion scheme, :func:`_quaternion_step`).

    Raises
    ------
    SimulationError
        The state became non-finite (the message gives the time).
    """
    n = int(round(duration / time_step)) + 1
    if kinematics not in ("euler", "quaternion"):
        raise SimulationError(f"kinematics must be 'euler' or 'quaternion', got {kinematics!r}")
    if (seed is None) == (noise is None):
        raise SimulationError("give exactly one of seed and noise for the current's random walk")
    if noise is None:
        noise = np.random.default_rng(seed).standard_normal((n, 2))
    noise = np.ascontiguousarray(noise, dtype=np.float64)
    if noise.shape != (n, 2):
        raise SimulationError(f"noise must have shape ({n}, 2) for {n} samples, got {noise.shape}")
    x0 = np.ascontiguousarray(initial_state, dtype=np.float64)
    s0 = initial_alos3d_state(float(x0[11]), float(initial_shaft_rpm))
    X, U, LOG = np.zeros((n, 12)), np.zeros((n, 3)), np.zeros((n, len(PATH_FOLLOWING_LOG_LABELS)))
    done = _loop(
        x0, waypoints, s0, controller, plant, current, float(time_step), noise, kinematics == "quaternion", X, U, LOG
    )
    if done < n:
        raise SimulationError(f"the state became non-finite at t = {done * time_step:.2f} s")
    return PathFollowingRun(t=np.arange(n) * time_step, x=X, u=U, log=LOG, waypoints=np.asarray(waypoints), seed=seed)


def path_error_metrics(y_e: np.ndarray, z_e: np.ndarray, waypoint_index: np.ndarray) -> dict[str, float]:
    """RMS and max of |y_e|, |z_e| and of the path distance sqrt(y_e^2 + z_e^2) after the first waypoint
    switch (samples from the first one whose waypoint_index, after the step's switch, is >= 1)."""
    after = np.flatnonzero(np.asarray(waypoint_index) >= 1)
    if after.size == 0:
        raise SimulationError("the first waypoint was never reached; no path-error statistics")
    sl = slice(int(after[0]), None)
    ye, ze = np.asarray(y_e)[sl], np.asarray(z_e)[sl]
    d = np.hypot(ye, ze)
    return {
        "rms_y_e_m": float(np.sqrt(np.mean(ye**2))),
        "max_abs_y_e_m": float(np.max(np.abs(ye))),
        "rms_z_e_m": float(np.sqrt(np.mean(ze**2))),
        "max_abs_z_e_m": float(np.max(np.abs(ze))),
        "rms_path_error_m": float(np.sqrt(np.mean(d**2))),
        "max_path_error_m": float(np.max(d)),
        "first_switch_time_index": float(after[0]),
    }
