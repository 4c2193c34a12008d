"""Pieces shared by every simulation path (paper plant, full plant, batch): defaults, run-status
messages, initial-state and reference checks, the time grid, and the Python closed loop.

``simulate.py`` (the entry point), ``full.py`` and ``batch.py`` import from here, so that no two of
them import each other.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import ConfigError, ControlError
from ..models.paper import N_STATES, STATE_LABELS
from .memory import check_memory
from .result import Status

__all__ = [
    "DEFAULT_MIN_SURGE_M_S",
    "DEFAULT_DIVERGENCE_M",
    "check_initial_state",
    "sample_reference",
    "controller_kernel_arguments",
]

DEFAULT_MIN_SURGE_M_S = 0.05
"""Closed loop stops with ``surge_too_low`` below this surge speed (the laws divide by u^2)."""
DEFAULT_DIVERGENCE_M = 1000.0
"""Closed loop stops with ``diverged`` when the position error exceeds this [m]."""

_MESSAGES = {
    Status.DIVERGED: "position error {e:.3g} m exceeded {lim:.3g} m at t = {t:.3f} s",
    Status.SINGULAR_ATTITUDE: "|theta| = {th:.2f} deg came within {mg:.2f} deg of 90 deg at t = {t:.3f} s "
    "(Euler kinematics singular)",
    Status.SURGE_TOO_LOW: "surge speed u = {u:.4g} m/s at t = {t:.3f} s is too low for the control law, which "
    "divides by u^2 (simulator limit {us:.3g} m/s, or the controller's min_surge_m_s)",
    Status.NONFINITE: "the state or the control became non-finite at t = {t:.3f} s; the run stops there",
}


def _status_message(status: Status, t: float, x: np.ndarray, ref, limits) -> str:
    if status is Status.OK:
        return ""
    e = float(np.linalg.norm(x[6:9] - ref[6:9])) if ref is not None else float("nan")
    return _MESSAGES[status].format(
        t=t,
        e=e,
        lim=limits["divergence_m"],
        th=math.degrees(abs(x[10])),
        mg=math.degrees(limits["pitch_margin_rad"]),
        u=x[0],
        us=limits["min_surge_m_s"],
    )


def check_initial_state(x0, *, closed_loop: bool, pitch_margin_rad: float, min_surge_m_s: float) -> np.ndarray:
    """Validate an initial state (12,): finite, |theta| away from 90 deg, u above the minimum (closed loop)."""
    x0 = np.array(x0, dtype=np.float64)
    if x0.shape != (N_STATES,):
        raise ConfigError(f"initial_state must have 12 entries {STATE_LABELS}, got shape {x0.shape}")
    bad = [STATE_LABELS[i] for i in range(N_STATES) if not math.isfinite(x0[i])]
    if bad:
        raise ConfigError(f"initial_state has non-finite {', '.join(bad)}; give finite numbers (SI, rad)")
    if math.pi / 2 - abs(x0[10]) < pitch_margin_rad:
        raise ConfigError(
            f"initial theta = {math.degrees(x0[10]):.3f} deg is within "
            f"{math.degrees(pitch_margin_rad):.3g} deg of +/-90 deg (Euler kinematics singular); "
            "start with a smaller pitch"
        )
    if closed_loop and x0[0] < min_surge_m_s:
        raise ConfigError(
            f"initial surge speed u = {x0[0]:.4g} m/s is below {min_surge_m_s} m/s: the "
            "tracking laws (13)-(15) divide by u^2; start the vehicle moving forward"
        )
    return x0


def sample_reference(reference, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reference state and its derivative on the grid ``t``: (N, 12), (N, 12)."""
    rt = np.asarray(reference.t)
    n = len(t)
    if len(rt) >= n and np.allclose(rt[:n], t, rtol=0.0, atol=1e-9):
        return (
            np.ascontiguousarray(reference.state[:n], dtype=np.float64),
            np.ascontiguousarray(reference.state_dot[:n], dtype=np.float64),
        )
    if t[-1] > rt[-1] + 1e-9:
        raise ConfigError(
            f"the reference ends at t = {rt[-1]:.6g} s, before the simulation end "
            f"{t[-1]:.6g} s; plan a longer reference or shorten the duration"
        )
    ref = np.empty((n, 12))
    ref_dot = np.empty((n, 12))
    for k, tk in enumerate(t):
        s, sd, _ = reference.at(float(tk))
        ref[k] = s
        ref_dot[k] = sd
    return ref, ref_dot


def _grid(duration: float, dt: float) -> tuple[np.ndarray, int]:
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ConfigError(f"duration must be a finite number of seconds > 0, got {duration!r}")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= 1.0):
        raise ConfigError(f"dt must be in (0, 1] s, got {dt!r}")
    n = int(round(duration / dt))
    if abs(n * dt - duration) > 1e-9 * max(1.0, duration):
        raise ConfigError(f"duration {duration} s is not a whole number of steps of dt = {dt} s")
    if n > 50_000_000:
        raise ConfigError(f"{n} steps is too many; increase dt or shorten the duration")
    check_memory(duration=duration, dt=dt, channels=64)
    return np.arange(n + 1) * dt, n


def _inputs_array(inputs, t: np.ndarray) -> np.ndarray:
    n = len(t) - 1
    if callable(inputs):
        arr = np.array([np.asarray(inputs(float(tk)), dtype=float) for tk in t[:-1]])
    else:
        arr = np.asarray(inputs, dtype=float)
        if arr.shape == (4,):
            arr = np.tile(arr, (n, 1))
    if arr.shape != (n, 4):
        raise ConfigError(
            f"inputs must be (4,) constant [T, delta_r, delta_s, delta_b], ({n}, 4) per step, "
            f"or a callable t -> (4,); got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ConfigError("inputs contain NaN or inf")
    return np.ascontiguousarray(arr)


def _saturate_open_loop(arr: np.ndarray, fin_limit: float, fin_rate: float, dt: float) -> np.ndarray:
    out = arr.copy()
    out[:, 1:] = np.clip(out[:, 1:], -fin_limit, fin_limit)
    if fin_rate > 0:
        step = fin_rate * dt
        for k in range(1, len(out)):
            out[k, 1:] = np.clip(out[k, 1:], out[k - 1, 1:] - step, out[k - 1, 1:] + step)
    return out


def _numpy_rk4(f, x, dt):
    k1 = f(x)
    k2 = f(x + 0.5 * dt * k1)
    k3 = f(x + 0.5 * dt * k2)
    k4 = f(x + dt * k3)
    return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def controller_kernel_arguments(controller: Any) -> tuple[np.ndarray, Any, Any, int]:
    """(initial controller state, cparams, gains record, variant) of a controller for the loop kernels.

    Every controller defines ``kernel_arguments()``; the loop picks the law from the type of the gains
    record (``auvtrack.control.laws``), so the simulator needs no list of controller kinds."""
    if not hasattr(controller, "kernel_arguments"):
        raise ConfigError(
            f"controller {controller!r} has no kernel_arguments(); use a controller from "
            "auvtrack.control (BacksteppingController, PidLosController)"
        )
    cs, c, g, v = controller.kernel_arguments()
    return np.ascontiguousarray(cs, dtype=np.float64), c, g, int(v)


def _closed_loop_numpy(
    x0,
    ref,
    ref_dot,
    controller,
    n,
    fin_limit,
    fin_step,
    pitch_limit,
    min_surge,
    divergence_m,
    X,
    U,
    u_cmd,
    V3,
    stats,
    *,
    plant_inputs,
    plant_step,
):
    """Pure-numpy twin of the closed-loop kernels ``_kernels.loop.closed_loop_paper`` and
    ``_kernels.loop_full.closed_loop_full`` (same order of operations): run-status checks, the
    controller (it sees ``x[:12]``), fin saturation to ``fin_limit`` and rate limit ``fin_step``
    [rad per step], saturation counts, storage of every sample.

    plant_inputs(tau, x) -> ui
        What the plant receives for the saturated [T, delta_r, delta_s, delta_b] ``tau`` (stored in ``U``).
    plant_step(x, ui) -> x_next or None
        One RK4 step with ``ui`` held; None when the plant's right-hand side failed (the run stops
        ``nonfinite``).

    Returns (status, k_last); writes ``max_position_error_m`` and the saturation counts into ``stats``.
    """
    x = x0.copy()
    prev = np.zeros(4)
    max_e = 0.0
    rud = 0
    stern = 0
    k = 0
    while True:
        status = Status.OK if np.all(np.isfinite(x)) else Status.NONFINITE
        if status is Status.OK:
            e = float(np.sqrt(np.sum((x[6:9] - ref[k, 6:9]) ** 2)))
            max_e = max(max_e, e)
            if e > divergence_m:
                status = Status.DIVERGED
            elif abs(x[10]) > pitch_limit:
                status = Status.SINGULAR_ATTITUDE
            elif x[0] < min_surge:
                status = Status.SURGE_TOO_LOW
        X[k] = x
        if status is Status.OK:
            try:
                cmd, v3 = controller.control(0.0, x[:12], ref[k], ref_dot[k], backend="numpy")
                cmd = np.asarray(cmd, dtype=float)
            except ControlError:
                cmd = np.full(4, np.nan)
            if not np.all(np.isfinite(cmd)):
                status = Status.SURGE_TOO_LOW if x[0] < 10 * min_surge else Status.NONFINITE
            else:
                tau = cmd.copy()
                tau[1:] = np.clip(cmd[1:], -fin_limit, fin_limit)
                if fin_step > 0 and k > 0:
                    tau[1:] = np.clip(tau[1:], prev[1:] - fin_step, prev[1:] + fin_step)
                rud += abs(cmd[1]) > fin_limit
                stern += abs(cmd[2]) > fin_limit
                ui = plant_inputs(tau, x)
                U[k] = ui
                u_cmd[k] = cmd
                V3[k] = v3
        if status is not Status.OK or k == n:
            break
        x_next = plant_step(x, ui)
        if x_next is None:
            status = Status.NONFINITE
            break
        x = x_next
        prev = tau
        k += 1
    stats.update(max_position_error_m=max_e, rudder_saturated_steps=int(rud), stern_saturated_steps=int(stern))
    return status, k
