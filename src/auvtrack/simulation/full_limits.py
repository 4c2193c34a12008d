"""Option (not a default): the full NPS AUV II plant driven through a *propeller-aware* shaft command.

:func:`simulate_full_limited` is :func:`auvtrack.simulation.full.simulate_full` (closed loop only)
with one extra argument, ``prop_floor``: the shaft command n is raised to at least
``prop_floor * u / 0.012`` rad/s, i.e. the advance ratio prop = 0.012 n / u stays >= prop_floor.

* ``prop_floor = -inf`` (default): identical to ``simulate_full`` (tested step by step).
* ``prop_floor = 0``: no reverse thrust.
* ``prop_floor = -PROP_DOMAIN_LIMIT * margin`` with 0 < margin < 1 (:func:`domain_prop_floor`):
  reverse thrust allowed while Ct = 0.008 L^2 |prop| prop / 2 >= -margin^2 > -1, inside the domain of
  the npsauv.m propeller model (it is undefined for Ct < -1, ``models.npsauv``).  The floor is set
  from u at the sample; u falls during the step, so the margin must leave room (0.9 is used).

The result's ``stats`` also hold ``model_status`` (``models.npsauv.STATUS_*`` of the RK4 stage that
stopped the run, 0 if none) and ``failed_stage`` (1..4), so that a ``nonfinite`` stop can be told
apart: propeller domain (1) or a non-finite derivative (2).  Fins are saturated to ``fin_limit_rad``
(default: the *plant vehicle's* limit, 20 deg for ``nps-auv-ii-mss``; ``simulate_full`` is given the
controller's 30 deg by ``run_section_iv``).
"""

from __future__ import annotations

import math
import time

import numpy as np

from .._version import __version__
from ..errors import ConfigError, ControlError
from ..models.npsauv import (F_KADV, F_KTHRUST, F_L, FULL_STATE_LABELS, STATUS_NONFINITE, STATUS_OK,
                             STATUS_PROPELLER_DOMAIN, NpsAuvModel, npsauv_rhs, paper_inputs_to_full_commands)
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.paper import INPUT_LABELS
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from .full import applied_paper_inputs, full_initial_state
from .result import SimulationResult, Status
from .simulate import (DEFAULT_DIVERGENCE_M, DEFAULT_MIN_SURGE_M_S, _grid, _status_message, check_initial_state,
                       controller_kernel_arguments, sample_reference)

__all__ = ["simulate_full_limited", "prop_domain_limit", "domain_prop_floor"]


def prop_domain_limit(params) -> float:
    """|prop| at which Ct = 0.008 L^2 |prop| prop / 2 reaches -1 (2.983 for L = 5.3 m)."""
    return math.sqrt(2.0 / (params[F_KTHRUST] * params[F_L] ** 2))


def domain_prop_floor(params, margin: float = 0.9) -> float:
    """``-margin * prop_domain_limit``: reverse thrust kept inside the propeller model (0 < margin < 1)."""
    if not (0.0 < margin < 1.0):
        raise ConfigError(f"propeller-domain margin must be in (0, 1), got {margin!r}")
    return -margin * prop_domain_limit(params)


def simulate_full_limited(initial_state, *, duration, dt=0.01, vehicle: Vehicle | None = None,
                          environment: Environment | None = None, controller, reference,
                          fin_limit_rad: float | None = None, prop_floor: float = -math.inf,
                          plant_variant: str = "mss", pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
                          min_surge_m_s: float = DEFAULT_MIN_SURGE_M_S,
                          divergence_m: float = DEFAULT_DIVERGENCE_M, backend: str = "numba") -> SimulationResult:
    """Closed-loop run of the full plant with the shaft floor ``prop_floor`` (module docstring).

    Never raises on a failed run: the status says how it ended (as ``raise_on_failure=False``).
    """
    vehicle = vehicle or load_vehicle("nps-auv-ii-mss")
    environment = environment or load_environment(vehicle.default_environment)
    if backend not in ("numba", "numpy"):
        raise ConfigError(f"backend must be 'numba' or 'numpy', got {backend!r}")
    if controller is None or reference is None:
        raise ConfigError("simulate_full_limited needs a controller and a reference (closed loop only)")
    prop_floor = float(prop_floor)
    if math.isnan(prop_floor) or prop_floor > 0.0:
        raise ConfigError(f"prop_floor must be <= 0 (or -inf), got {prop_floor!r}")
    P = NpsAuvModel(vehicle, environment, plant_variant).params
    x0 = np.array(initial_state, dtype=np.float64)
    if x0.shape != (12,):
        raise ConfigError(f"initial_state must have 12 entries, got {x0.shape}")
    x0 = full_initial_state(check_initial_state(x0, closed_loop=True, pitch_margin_rad=pitch_margin_rad,
                                                min_surge_m_s=min_surge_m_s), P)
    fin_limit = vehicle.actuators.fin_limit_rad if fin_limit_rad is None else float(fin_limit_rad)
    fin_rate = vehicle.actuators.fin_rate_limit_rad_s
    t, n = _grid(duration, dt)
    pitch_limit = math.pi / 2 - pitch_margin_rad
    ref, ref_dot = sample_reference(reference, t)
    X = np.full((n + 1, 17), np.nan); UI = np.full((n + 1, 5), np.nan)
    u_cmd = np.full((n + 1, 4), np.nan); V3 = np.full(n + 1, np.nan)
    wall0 = time.perf_counter()
    if backend == "numba":
        from ._kernels.loop import N_RUN_STATS
        from ._kernels.loop_full_limits import closed_loop_full_limited
        kind, cs, c, g, v = controller_kernel_arguments(controller)
        st = np.zeros(N_RUN_STATS)
        code, last, mstat, stage = closed_loop_full_limited(
            kind, cs, x0, ref, ref_dot, P, c, g, v, float(dt), n, fin_limit, fin_rate, pitch_limit,
            min_surge_m_s, divergence_m, prop_floor, X, UI, u_cmd, V3, st)
        status = Status.from_code(code)
        stats = dict(max_position_error_m=float(st[0]), rudder_saturated_steps=int(st[1]),
                     stern_saturated_steps=int(st[2]), model_status=int(mstat), failed_stage=int(stage))
    else:
        status, last, stats = _closed_loop_full_limited_numpy(x0, ref, ref_dot, P, controller, float(dt), n,
                                                              fin_limit, fin_rate, pitch_limit, min_surge_m_s,
                                                              divergence_m, prop_floor, X, UI, u_cmd, V3)
    wall = time.perf_counter() - wall0
    keep = slice(0, last + 1)
    Xk = X[keep]
    limits = dict(divergence_m=divergence_m, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
    msg = _status_message(status, float(t[last]), Xk[-1], ref[last], limits)
    if stats["model_status"] == STATUS_PROPELLER_DOMAIN:
        msg += " (propeller model undefined: Ct < -1, reverse thrust)"
    stats.update(steps=int(last), wall_time_s=wall)
    return SimulationResult(
        status=status, message=msg, t=t[keep], x=Xk, u=applied_paper_inputs(Xk, P), u_cmd=u_cmd[keep],
        lyapunov=V3[keep], reference=ref[keep], state_labels=FULL_STATE_LABELS, input_labels=INPUT_LABELS,
        stats=stats,
        metadata=dict(plant="full", plant_variant=plant_variant, vehicle=vehicle.name, environment=environment.name,
                      density_kg_m3=environment.density_kg_m3, dt=float(dt), duration=float(duration),
                      fin_limit_rad=fin_limit, fin_rate_limit_rad_s=fin_rate, prop_floor=prop_floor,
                      shaft_limit_rpm=vehicle.propulsion.max_speed_rpm, backend=backend,
                      controller=type(controller).__name__, version=__version__))


def _rk4_first_status_numpy(x, ui, P, dt):
    """Numpy twin of ``rk4_step_full_first_status``: (x_next or None, model status, stage)."""
    def f(s):
        try:
            d = npsauv_rhs(0.0, s, ui, P)
        except ControlError:
            return None, STATUS_PROPELLER_DOMAIN
        except ConfigError:          # a NaN / inf state
            return None, STATUS_NONFINITE
        return (d, STATUS_OK) if np.all(np.isfinite(d)) else (None, STATUS_NONFINITE)
    k1, s = f(x)
    if k1 is None:
        return None, s, 1
    k2, s = f(x + 0.5 * dt * k1)
    if k2 is None:
        return None, s, 2
    k3, s = f(x + 0.5 * dt * k2)
    if k3 is None:
        return None, s, 3
    k4, s = f(x + dt * k3)
    if k4 is None:
        return None, s, 4
    return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), STATUS_OK, 0


def _closed_loop_full_limited_numpy(x0, ref, ref_dot, P, controller, dt, n, fin_limit, fin_rate, pitch_limit,
                                    min_surge, divergence_m, prop_floor, X, UI, u_cmd, V3):
    """Pure-numpy twin of ``_kernels.loop_full_limits.closed_loop_full_limited``."""
    x = x0.copy(); prev = np.zeros(4); step = fin_rate * dt
    max_e = 0.0; rud = 0; stern = 0; mstat = 0; stage = 0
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
                cmd = np.full(4, np.nan); v3 = np.nan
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
                rpm_min = prop_floor * x[0] / P[F_KADV] * 60.0 / (2.0 * math.pi)
                if ui[4] < rpm_min:
                    ui[4] = rpm_min
                UI[k] = ui; u_cmd[k] = cmd; V3[k] = v3
        if status is not Status.OK or k == n:
            break
        x_next, mstat, stage = _rk4_first_status_numpy(x, ui, P, dt)
        if x_next is None:
            status = Status.NONFINITE
            break
        x = x_next
        prev = tau
        k += 1
    stats = dict(max_position_error_m=max_e, rudder_saturated_steps=int(rud), stern_saturated_steps=int(stern),
                 model_status=int(mstat), failed_stage=int(stage))
    return status, k, stats
