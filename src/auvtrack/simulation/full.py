"""Simulation of the full NPS AUV II plant (MSS npsauv.m, 17 states), open or closed loop."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import ConfigError, SimulationError
from ..models.npsauv import (F_CD0, F_KADV, F_R2, FULL_STATE_LABELS, PROP_EPS, NpsAuvModel,
                             npsauv_rhs, paper_inputs_to_full_commands)
from ..models.paper import INPUT_LABELS
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from .result import SimulationResult, Status
from .simulate import (_grid, _numpy_rk4, _status_message, check_initial_state,
                       controller_kernel_arguments, sample_reference)

__all__ = ["simulate_full", "full_initial_state", "applied_paper_inputs"]


def full_initial_state(state12, params) -> np.ndarray:
    """Extend a (12,) rigid-body state with actuator states: fins at 0, shaft speed at which the
    propeller balances the hull drag at the initial surge speed (prop = 1, n = u / 0.012 rad/s)."""
    x = np.zeros(17)
    x[:12] = state12
    u = max(float(state12[0]), 0.0)
    x[16] = u / params[F_KADV] * 60.0 / (2.0 * math.pi)
    return x


def applied_paper_inputs(x17: np.ndarray, params) -> np.ndarray:
    """(N, 4) [T, delta_r, delta_s, delta_b] actually acting: fins from the actuator states
    (delta_b = port bow plane), T = r2 Cd0 u^2 |prop| prop from the shaft state."""
    u = x17[:, 0]
    n = x17[:, 16] * 2.0 * math.pi / 60.0
    prop = params[F_KADV] * n / (u + PROP_EPS)
    T = params[F_R2] * params[F_CD0] * u * u * np.abs(prop) * prop
    return np.column_stack([T, x17[:, 12], x17[:, 13], x17[:, 14]])


def simulate_full(initial_state, *, duration, dt=0.01, vehicle: Vehicle | None = None,
                  environment: Environment | None = None, controller=None, reference=None, inputs=None,
                  fin_limit_rad=None, fin_rate_limit_rad_s=None, pitch_margin_rad, min_surge_m_s,
                  divergence_m, backend="numba", raise_on_failure=True, plant_variant: str = "mss"):
    """Full-plant counterpart of :func:`auvtrack.simulation.simulate` (same options).

    ``initial_state`` is (17,) or (12,) (then :func:`full_initial_state`); open-loop ``inputs`` are
    the five actuator commands (5,), (n_steps, 5) or callable.  ``u`` of the result holds the
    *applied* [T, delta_r, delta_s, delta_b] (:func:`applied_paper_inputs`); ``u_cmd`` the
    controller's unsaturated command.
    """
    vehicle = vehicle or load_vehicle("nps-auv-ii-mss")
    environment = environment or load_environment(vehicle.default_environment)
    model = NpsAuvModel(vehicle, environment, plant_variant)
    P = model.params
    closed = controller is not None
    if closed == (inputs is not None):
        raise ConfigError("give either inputs (open loop) or controller and reference (closed loop)")
    if closed and reference is None:
        raise ConfigError("a controller needs a reference to track (see auvtrack.planning.plan)")
    if backend not in ("numba", "numpy"):
        raise ConfigError(f"backend must be 'numba' or 'numpy', got {backend!r}")
    x0 = np.array(initial_state, dtype=np.float64)
    if x0.shape == (12,):
        x0 = full_initial_state(check_initial_state(x0, closed_loop=closed, pitch_margin_rad=pitch_margin_rad,
                                                    min_surge_m_s=min_surge_m_s), P)
    elif x0.shape == (17,):
        check_initial_state(x0[:12], closed_loop=closed, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
        if not np.all(np.isfinite(x0)):
            raise ConfigError(f"initial actuator states must be finite, got {x0[12:]}")
    else:
        raise ConfigError(f"initial_state for the full plant must have 12 or 17 entries {FULL_STATE_LABELS}, got {x0.shape}")
    fin_limit = vehicle.actuators.fin_limit_rad if fin_limit_rad is None else float(fin_limit_rad)
    fin_rate = vehicle.actuators.fin_rate_limit_rad_s if fin_rate_limit_rad_s is None else float(fin_rate_limit_rad_s)
    t, n = _grid(duration, dt)
    limits = dict(divergence_m=divergence_m, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
    pitch_limit = math.pi / 2 - pitch_margin_rad
    X = np.full((n + 1, 17), np.nan)
    stats: dict[str, Any] = {}
    ref = u_cmd = V3 = None
    wall0 = time.perf_counter()
    if closed:
        ref, ref_dot = sample_reference(reference, t)
        UI = np.full((n + 1, 5), np.nan); u_cmd = np.full((n + 1, 4), np.nan); V3 = np.full(n + 1, np.nan)
        if backend == "numba":
            from ._kernels.loop import N_RUN_STATS
            from ._kernels.loop_full import closed_loop_full
            kind, cs, c, g, v = controller_kernel_arguments(controller)
            st = np.zeros(N_RUN_STATS)
            code, last = closed_loop_full(kind, cs, x0, ref, ref_dot, P, c, g, v, float(dt), n, fin_limit, fin_rate,
                                          pitch_limit, min_surge_m_s, divergence_m, X, UI, u_cmd, V3, st)
            status = Status.from_code(code)
            stats.update(max_position_error_m=float(st[0]), rudder_saturated_steps=int(st[1]),
                         stern_saturated_steps=int(st[2]))
        else:
            status, last = _closed_loop_full_numpy(x0, ref, ref_dot, P, controller, dt, n, fin_limit, fin_rate,
                                                   pitch_limit, min_surge_m_s, divergence_m, X, UI, u_cmd, V3, stats)
    else:
        if callable(inputs):
            ui = np.array([np.asarray(inputs(float(tk)), dtype=float) for tk in t[:-1]])
        else:
            ui = np.asarray(inputs, dtype=float)
            if ui.shape == (5,):
                ui = np.tile(ui, (n, 1))
        if ui.shape != (n, 5) or not np.all(np.isfinite(ui)):
            raise ConfigError("full-plant inputs must be finite: (5,) commands [delta_r, delta_s, delta_bp, delta_bs "
                              f"(rad), n (rpm)], ({n}, 5) per step, or a callable t -> (5,)")
        ui = np.ascontiguousarray(ui)
        if backend == "numba":
            from ._kernels.loop_full import open_loop_full
            last = int(open_loop_full(x0, ui, P, float(dt), n, X))
        else:
            X[0] = x0; last = n
            for k in range(n):
                try:
                    X[k + 1] = _numpy_rk4(lambda s: npsauv_rhs(0.0, s, ui[k], P), X[k], dt)
                except (ArithmeticError, ValueError):
                    last = k
                    break
                if not np.all(np.isfinite(X[k + 1])):
                    last = k
                    break
        status = Status.OK if last == n else Status.NONFINITE
    wall = time.perf_counter() - wall0
    keep = slice(0, last + 1)
    Xk = X[keep]
    U = applied_paper_inputs(Xk, P)
    msg = _status_message(status, float(t[last]), Xk[-1], None if ref is None else ref[last], limits)
    stats.update(steps=int(last), wall_time_s=wall)
    result = SimulationResult(
        status=status, message=msg, t=t[keep], x=Xk, u=U, u_cmd=None if u_cmd is None else u_cmd[keep],
        lyapunov=None if V3 is None else V3[keep], reference=None if ref is None else ref[keep],
        state_labels=FULL_STATE_LABELS, input_labels=INPUT_LABELS, stats=stats,
        metadata=dict(plant="full", plant_variant=plant_variant, vehicle=vehicle.name, environment=environment.name,
                      density_kg_m3=environment.density_kg_m3, dt=float(dt), duration=float(duration),
                      fin_limit_rad=fin_limit, fin_rate_limit_rad_s=fin_rate, backend=backend,
                      controller=None if controller is None else type(controller).__name__, version=__version__))
    if raise_on_failure and not result.ok:
        raise SimulationError(f"simulation stopped ({status.value}): {msg}", partial_result=result)
    return result


def _closed_loop_full_numpy(x0, ref, ref_dot, P, controller, dt, n, fin_limit, fin_rate, pitch_limit,
                            min_surge, divergence_m, X, UI, u_cmd, V3, stats):
    """Pure-numpy twin of ``_kernels.loop_full.closed_loop_full``."""
    from ..errors import ControlError
    x = x0.copy(); prev = np.zeros(4); step = fin_rate * dt
    max_e = 0.0; rud = 0; stern = 0
    k = 0
    while True:
        status = Status.OK if np.all(np.isfinite(x)) else Status.NONFINITE
        if status is Status.OK:
            e = float(np.linalg.norm(x[6:9] - ref[k, 6:9]))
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
                if step > 0 and k > 0:
                    tau[1:] = np.clip(tau[1:], prev[1:] - step, prev[1:] + step)
                rud += abs(cmd[1]) > fin_limit
                stern += abs(cmd[2]) > fin_limit
                ui = paper_inputs_to_full_commands(tau[0], tau[1], tau[2], tau[3], x[0], P)
                UI[k] = ui; u_cmd[k] = cmd; V3[k] = v3
        if status is not Status.OK or k == n:
            break
        try:
            x = _numpy_rk4(lambda s: npsauv_rhs(0.0, s, ui, P), x, dt)
        except (ArithmeticError, ValueError):
            status = Status.NONFINITE
            break
        prev = tau
        k += 1
    stats.update(max_position_error_m=max_e, rudder_saturated_steps=int(rud), stern_saturated_steps=int(stern))
    return status, k
