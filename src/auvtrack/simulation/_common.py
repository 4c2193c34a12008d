"""Pieces shared by every simulation path (paper plant, full plant, batch): run-status messages,
initial-state and reference checks, the time grid, the Python closed loop, and the one function that
turns a loop's arrays into a ``SimulationResult`` (:func:`finish_run`, with :func:`result_metadata`).

``simulate.py`` (the entry point), the plant modules (``paper_plant.py``, ``npsauv_plant.py``) and
``batch.py`` import from here, so that no two of them import each other.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import ConfigError, ControlError, SimulationError
from ..models.paper import INPUT_LABELS, N_STATES, STATE_LABELS
from .memory import check_memory
from .options import DEFAULT_DIVERGENCE_M, DEFAULT_MIN_SURGE_M_S, Output
from .plants import LoopRun, RunSetup
from .result import SimulationResult, Status

__all__ = [
    "DEFAULT_MIN_SURGE_M_S",
    "DEFAULT_DIVERGENCE_M",
    "check_initial_state",
    "sample_reference",
    "controller_kernel_arguments",
    "result_metadata",
    "finish_run",
]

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


def _check_numpy(x: np.ndarray, ref_k: np.ndarray, divergence_m: float, pitch_limit: float, min_surge: float):
    """Run-status check of one sample, in the order of the kernels' ``_check``: (status, position error)."""
    if not np.all(np.isfinite(x)):
        return Status.NONFINITE, 0.0
    e = float(np.sqrt(np.sum((x[6:9] - ref_k[6:9]) ** 2)))
    if e > divergence_m:
        return Status.DIVERGED, e
    if abs(x[10]) > pitch_limit:
        return Status.SINGULAR_ATTITUDE, e
    if x[0] < min_surge:
        return Status.SURGE_TOO_LOW, e
    return Status.OK, e


def _closed_loop_numpy(
    x0: np.ndarray,
    ref: np.ndarray,
    ref_dot: np.ndarray,
    controller: Any,
    n: int,
    fin_limit: float,
    fin_step: float,
    pitch_limit: float,
    min_surge: float,
    divergence_m: float,
    X: np.ndarray,
    U: np.ndarray,
    u_cmd: np.ndarray,
    V3: np.ndarray,
    stats: dict[str, Any],
    *,
    plant_inputs: Callable[[np.ndarray, np.ndarray], np.ndarray],
    plant_step: Callable[[np.ndarray, np.ndarray], Any],
) -> tuple[Status, int]:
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
        status, e = _check_numpy(x, ref[k], divergence_m, pitch_limit, min_surge)
        max_e = max(max_e, e)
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


def controller_name(controller: Any) -> str | None:
    """The controller's ``name``, else its class name; None for an open-loop run."""
    if controller is None:
        return None
    return str(getattr(controller, "name", type(controller).__name__))


def result_metadata(setup: RunSetup, controller: Any, extra: dict[str, Any]) -> dict[str, Any]:
    """The one metadata record of a run: plant (and variant), vehicle, environment, step, horizon, fin
    limits, the loop's ``extra`` entries, backend, controller, auvtrack version."""
    md: dict[str, Any] = dict(plant=setup.plant.name)
    if setup.variant is not None:
        md["plant_variant"] = setup.variant
    md.update(
        vehicle=setup.vehicle.name,
        environment=setup.environment.name,
        density_kg_m3=setup.environment.density_kg_m3,
        dt=float(setup.dt),
        duration=float(setup.duration),
        fin_limit_rad=setup.fin_limit,
        fin_rate_limit_rad_s=setup.fin_rate,
        **extra,
        backend=setup.backend,
        controller=controller_name(controller),
        version=__version__,
    )
    return md


def finish_run(
    setup: RunSetup, run: LoopRun, *, controller: Any, wall_time_s: float, output: Output
) -> SimulationResult:
    """Keep the rows up to the stop, build the message, stats and metadata, and raise if asked to.

    The run stops *at* ``run.last`` (a trailing non-finite row is dropped).  ``SimulationError`` with
    the result as ``partial_result`` when ``output.raise_on_failure`` and the run did not end ok."""
    last = int(run.last)
    keep = slice(0, last + 1)
    Xk = run.x[keep]
    status = run.status
    if run.message is None:
        ref_last = None if run.reference is None else run.reference[last]
        msg = _status_message(status, float(setup.t[last]), Xk[-1], ref_last, setup.guards.limits())
    else:
        msg = run.message
    if setup.plant.message_note is not None:
        msg += setup.plant.message_note(run.stats)
    if run.u is not None:
        U = run.u[keep]
    else:
        assert setup.plant.applied_inputs is not None, f"plant {setup.plant.name} registers no applied_inputs"
        U = setup.plant.applied_inputs(Xk, setup.params)
    stats = dict(run.stats)
    stats.update(steps=last, wall_time_s=wall_time_s)
    result = SimulationResult(
        status=status,
        message=msg,
        t=setup.t[keep],
        x=Xk,
        u=U,
        u_cmd=None if run.u_cmd is None else run.u_cmd[keep],
        lyapunov=None if run.lyapunov is None else run.lyapunov[keep],
        reference=None if run.reference is None else run.reference[keep],
        state_labels=setup.plant.state_labels,
        input_labels=setup.plant.input_labels or INPUT_LABELS,
        stats=stats,
        metadata=result_metadata(setup, controller, run.metadata),
    )
    if output.raise_on_failure and not result.ok:
        raise SimulationError(f"simulation stopped ({status.value}): {msg}", partial_result=result)
    return result
