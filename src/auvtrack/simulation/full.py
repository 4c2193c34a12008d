"""Simulation of the full NPS AUV II plant (MSS npsauv.m, 17 states), open or closed loop.

Option (not a default) of the closed loop: a *propeller-aware* shaft command, ``prop_floor`` of
``simulate_full()``.  The shaft command n is raised to at least ``prop_floor * u / 0.012`` rad/s,
i.e. the advance ratio prop = 0.012 n / u stays >= prop_floor.

* ``prop_floor = None`` or ``-inf``: no floor (``reproduce --plant full``).
* ``prop_floor = 0``: no reverse thrust.
* ``prop_floor = -PROP_DOMAIN_LIMIT * margin`` with 0 < margin < 1 (``domain_prop_floor()``):
  reverse thrust allowed while Ct = 0.008 L^2 |prop| prop / 2 >= -margin^2 > -1, inside the domain of
  the npsauv.m propeller model (it is undefined for Ct < -1, ``models.npsauv``).  The floor is set
  from u at the sample; u falls during the step, so the margin must leave room (0.9 is used).

The result's ``stats`` hold ``model_status`` (``models.npsauv.STATUS_*`` of the RK4 stage that
stopped the run, 0 if none) and ``failed_stage`` (1..4), so that a ``nonfinite`` stop can be told
apart: propeller domain (1, also named in the message) or a non-finite derivative (2).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import ConfigError, ControlError, SimulationError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.npsauv import (
    FULL_STATE_LABELS,
    PROP_EPS,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_PROPELLER_DOMAIN,
    NpsAuvModel,
    npsauv_rhs,
    paper_inputs_to_full_commands,
)
from ..models.paper import INPUT_LABELS
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from ._common import (
    DEFAULT_DIVERGENCE_M,
    DEFAULT_MIN_SURGE_M_S,
    _closed_loop_numpy,
    _grid,
    _status_message,
    check_initial_state,
    controller_kernel_arguments,
    sample_reference,
)
from .guards import first_violation
from .result import SimulationResult, Status

__all__ = [
    "simulate_full",
    "simulate_full_limited",
    "full_initial_state",
    "applied_paper_inputs",
    "prop_domain_limit",
    "domain_prop_floor",
]

_PROPELLER_DOMAIN_NOTE = " (propeller model undefined: Ct < -1, reverse thrust)"


def full_initial_state(state12, params) -> np.ndarray:
    """Extend a (12,) rigid-body state with actuator states: fins at 0, shaft speed at which the
    propeller balances the hull drag at the initial surge speed (prop = 1, n = u / 0.012 rad/s)."""
    x = np.zeros(17)
    x[:12] = state12
    u = max(float(state12[0]), 0.0)
    x[16] = u / params.k_adv * 60.0 / (2.0 * math.pi)
    return x


def applied_paper_inputs(x17: np.ndarray, params) -> np.ndarray:
    """(N, 4) [T, delta_r, delta_s, delta_b] actually acting: fins from the actuator states
    (delta_b = port bow plane), T = r2 Cd0 u^2 |prop| prop from the shaft state."""
    u = x17[:, 0]
    n = x17[:, 16] * 2.0 * math.pi / 60.0
    prop = params.k_adv * n / (u + PROP_EPS)
    T = params.r2 * params.Cd0 * u * u * np.abs(prop) * prop
    return np.column_stack([T, x17[:, 12], x17[:, 13], x17[:, 14]])


def prop_domain_limit(params) -> float:
    """|prop| at which Ct = 0.008 L^2 |prop| prop / 2 reaches -1 (2.983 for L = 5.3 m)."""
    return math.sqrt(2.0 / (params.k_thrust * params.L**2))


def domain_prop_floor(params, margin: float = 0.9) -> float:
    """``-margin * prop_domain_limit``: reverse thrust kept inside the propeller model (0 < margin < 1)."""
    if not (0.0 < margin < 1.0):
        raise ConfigError(f"propeller-domain margin must be in (0, 1), got {margin!r}")
    return -margin * prop_domain_limit(params)


def simulate_full(
    initial_state,
    *,
    duration,
    dt=0.01,
    vehicle: Vehicle | None = None,
    environment: Environment | None = None,
    controller=None,
    reference=None,
    inputs=None,
    fin_limit_rad=None,
    fin_rate_limit_rad_s=None,
    pitch_margin_rad,
    min_surge_m_s,
    divergence_m,
    backend="numba",
    raise_on_failure=True,
    plant_variant: str = "mss",
    prop_floor: float | None = None,
):
    """Full-plant counterpart of ``auvtrack.simulation.simulate()`` (same options).

    ``initial_state`` is (17,) or (12,) (then ``full_initial_state()``); open-loop ``inputs`` are
    the five actuator commands (5,), (n_steps, 5) or callable.  ``u`` of the result holds the
    *applied* [T, delta_r, delta_s, delta_b] (``applied_paper_inputs()``); ``u_cmd`` the
    controller's unsaturated command.

    prop_floor : float <= 0 or -inf, optional
        Closed loop only: the shaft command is raised to at least ``prop_floor * u / 0.012`` rad/s
        (module docstring; ``domain_prop_floor()`` keeps reverse thrust in the propeller model's
        domain).  ``None`` (default): no floor, as ``-inf``; a value given is recorded in the
        metadata with the shaft limit.

    A run stopped by the propeller model leaving its domain (Ct < -1, reverse thrust) has status
    ``nonfinite``, ``stats["model_status"] == STATUS_PROPELLER_DOMAIN`` and says so in its message.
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
    floor = -math.inf
    if prop_floor is not None:
        floor = float(prop_floor)
        if math.isnan(floor) or floor > 0.0:
            raise ConfigError(f"prop_floor must be <= 0 (or -inf), got {prop_floor!r}")
        if not closed:
            raise ConfigError(
                "prop_floor acts on the closed loop's shaft command; give a controller and a "
                "reference, or leave prop_floor=None for open-loop inputs"
            )
    x0 = np.array(initial_state, dtype=np.float64)
    if x0.shape == (12,):
        x0 = full_initial_state(
            check_initial_state(x0, closed_loop=closed, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s),
            P,
        )
    elif x0.shape == (17,):
        check_initial_state(x0[:12], closed_loop=closed, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
        if not np.all(np.isfinite(x0)):
            raise ConfigError(f"initial actuator states must be finite, got {x0[12:]}")
    else:
        raise ConfigError(
            f"initial_state for the full plant must have 12 or 17 entries {FULL_STATE_LABELS}, got {x0.shape}"
        )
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
        UI = np.full((n + 1, 5), np.nan)
        u_cmd = np.full((n + 1, 4), np.nan)
        V3 = np.full(n + 1, np.nan)
        if getattr(controller, "actuator_commands", False):  # the law commands the actuators itself
            from .full_constrained import run_constrained

            status, last = run_constrained(
                controller,
                x0,
                ref,
                ref_dot,
                P,
                dt,
                n,
                pitch_limit,
                min_surge_m_s,
                divergence_m,
                X,
                UI,
                u_cmd,
                stats,
                backend,
            )
        elif backend == "numba":
            from ._kernels.loop import N_RUN_STATS
            from ._kernels.loop_full import closed_loop_full

            cs, c, g, v = controller_kernel_arguments(controller)
            st = np.zeros(N_RUN_STATS)
            code, last, mstat, stage = closed_loop_full(
                cs,
                x0,
                ref,
                ref_dot,
                P,
                c,
                g,
                v,
                float(dt),
                n,
                fin_limit,
                fin_rate,
                pitch_limit,
                min_surge_m_s,
                divergence_m,
                floor,
                X,
                UI,
                u_cmd,
                V3,
                st,
            )
            status = Status.from_code(code)
            stats.update(
                max_position_error_m=float(st[0]),
                rudder_saturated_steps=int(st[1]),
                stern_saturated_steps=int(st[2]),
                model_status=int(mstat),
                failed_stage=int(stage),
            )
        else:
            status, last = _closed_loop_full_numpy(
                x0,
                ref,
                ref_dot,
                P,
                controller,
                dt,
                n,
                fin_limit,
                fin_rate,
                pitch_limit,
                min_surge_m_s,
                divergence_m,
                floor,
                X,
                UI,
                u_cmd,
                V3,
                stats,
            )
    else:
        if callable(inputs):
            ui = np.array([np.asarray(inputs(float(tk)), dtype=float) for tk in t[:-1]])
        else:
            ui = np.asarray(inputs, dtype=float)
            if ui.shape == (5,):
                ui = np.tile(ui, (n, 1))
        if ui.shape != (n, 5) or not np.all(np.isfinite(ui)):
            raise ConfigError(
                "full-plant inputs must be finite: (5,) commands [delta_r, delta_s, delta_bp, delta_bs "
                f"(rad), n (rpm)], ({n}, 5) per step, or a callable t -> (5,)"
            )
        ui = np.ascontiguousarray(ui)
        if backend == "numba":
            from ._kernels.loop_full import open_loop_full

            last, mstat, stage = open_loop_full(x0, ui, P, float(dt), n, X)
        else:
            X[0] = x0
            last = n
            mstat = stage = 0
            for k in range(n):
                x_next, mstat, stage = _rk4_first_status_numpy(X[k], ui[k], P, dt)
                if x_next is None:
                    last = k
                    break
                X[k + 1] = x_next
                if not np.all(np.isfinite(X[k + 1])):
                    last = k
                    break
        last = int(last)
        stats.update(model_status=int(mstat), failed_stage=int(stage))
        status = Status.OK if last == n else Status.NONFINITE
        # the run guards of every path (guards.py): attitude and non-finite; model (6)'s surge floor is not
        # applied to npsauv.m, whose own domain check (the propeller model) stops a run as `nonfinite`
        k, guard = first_violation(X[: last + 1], pitch_margin_rad=pitch_margin_rad, min_surge_m_s=-math.inf)
        if guard is not Status.OK:
            status, last = guard, k
    wall = time.perf_counter() - wall0
    keep = slice(0, last + 1)
    Xk = X[keep]
    U = applied_paper_inputs(Xk, P)
    msg = _status_message(status, float(t[last]), Xk[-1], None if ref is None else ref[last], limits)
    if stats["model_status"] == STATUS_PROPELLER_DOMAIN:
        msg += _PROPELLER_DOMAIN_NOTE
    stats.update(steps=int(last), wall_time_s=wall)
    if closed:  # the largest commands sent to the plant (after every limit of the law and the loop)
        sent = UI[: last + 1]
        stats.update(
            max_abs_shaft_cmd_rpm=float(np.nanmax(np.abs(sent[:, 4]), initial=0.0)),
            max_abs_fin_cmd_deg=float(np.degrees(np.nanmax(np.abs(sent[:, :4]), initial=0.0))),
        )
    option = {} if prop_floor is None else dict(prop_floor=floor, shaft_limit_rpm=vehicle.propulsion.max_speed_rpm)
    result = SimulationResult(
        status=status,
        message=msg,
        t=t[keep],
        x=Xk,
        u=U,
        u_cmd=None if u_cmd is None else u_cmd[keep],
        lyapunov=None if V3 is None else V3[keep],
        reference=None if ref is None else ref[keep],
        state_labels=FULL_STATE_LABELS,
        input_labels=INPUT_LABELS,
        stats=stats,
        metadata=dict(
            plant="full",
            plant_variant=plant_variant,
            vehicle=vehicle.name,
            environment=environment.name,
            density_kg_m3=environment.density_kg_m3,
            dt=float(dt),
            duration=float(duration),
            fin_limit_rad=fin_limit,
            fin_rate_limit_rad_s=fin_rate,
            **option,
            backend=backend,
            controller=None if controller is None else type(controller).__name__,
            version=__version__,
        ),
    )
    if raise_on_failure and not result.ok:
        raise SimulationError(f"simulation stopped ({status.value}): {msg}", partial_result=result)
    return result


def simulate_full_limited(
    initial_state,
    *,
    duration,
    dt=0.01,
    vehicle: Vehicle | None = None,
    environment: Environment | None = None,
    controller,
    reference,
    fin_limit_rad: float | None = None,
    prop_floor: float = -math.inf,
    plant_variant: str = "mss",
    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
    min_surge_m_s: float = DEFAULT_MIN_SURGE_M_S,
    divergence_m: float = DEFAULT_DIVERGENCE_M,
    backend: str = "numba",
) -> SimulationResult:
    """Closed-loop run of the full plant with the shaft floor ``prop_floor``: ``simulate_full()``
    with a (12,) initial state, the run-status limits at the defaults of ``simulate``, the vehicle's
    fin rate limit, and ``raise_on_failure=False`` (the status says how the run ended).

    Fins are saturated to ``fin_limit_rad`` (default: the *plant vehicle's* limit, 20 deg for
    ``nps-auv-ii-mss``; ``analysis.full_plant`` gives the controller's 30 deg or the plant's 20 deg).
    ``prop_floor = -inf`` (default) is step for step ``simulate_full`` without the option; the
    metadata records ``prop_floor`` and ``shaft_limit_rpm``.
    """
    if controller is None or reference is None:
        raise ConfigError("simulate_full_limited needs a controller and a reference (closed loop only)")
    x0 = np.array(initial_state, dtype=np.float64)
    if x0.shape != (12,):
        raise ConfigError(f"initial_state must have 12 entries, got {x0.shape}")
    return simulate_full(
        x0,
        duration=duration,
        dt=dt,
        vehicle=vehicle,
        environment=environment,
        controller=controller,
        reference=reference,
        fin_limit_rad=fin_limit_rad,
        pitch_margin_rad=pitch_margin_rad,
        min_surge_m_s=min_surge_m_s,
        divergence_m=divergence_m,
        backend=backend,
        raise_on_failure=False,
        plant_variant=plant_variant,
        prop_floor=prop_floor,
    )


def _rk4_first_status_numpy(x, ui, P, dt):
    """Numpy twin of ``_kernels.loop_full.rk4_step_full_first_status``: (x_next or None, model status, stage)."""

    def f(s):
        try:
            d = npsauv_rhs(0.0, s, ui, P)
        except ControlError:  # the propeller model is undefined
            return None, STATUS_PROPELLER_DOMAIN
        except (ArithmeticError, ValueError):  # a NaN / inf state (ConfigError) or a failed operation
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


def _closed_loop_full_numpy(
    x0,
    ref,
    ref_dot,
    P,
    controller,
    dt,
    n,
    fin_limit,
    fin_rate,
    pitch_limit,
    min_surge,
    divergence_m,
    prop_floor,
    X,
    UI,
    u_cmd,
    V3,
    stats,
):
    """Pure-numpy twin of ``_kernels.loop_full.closed_loop_full``: the shared loop
    ``simulate._closed_loop_numpy`` with the full plant's command mapping (plus the shaft floor)
    and RK4 step; adds ``model_status`` and ``failed_stage`` to ``stats``."""
    failure = dict(model_status=0, failed_stage=0)

    def plant_inputs(tau, x):
        ui = paper_inputs_to_full_commands(tau[0], tau[1], tau[2], tau[3], x[0], P)
        if prop_floor > -math.inf:
            rpm_min = prop_floor * x[0] / P.k_adv * 60.0 / (2.0 * math.pi)
            if ui[4] < rpm_min:
                ui[4] = rpm_min
        return ui

    def plant_step(x, ui):
        x_next, failure["model_status"], failure["failed_stage"] = _rk4_first_status_numpy(x, ui, P, dt)
        return x_next

    status, k = _closed_loop_numpy(
        x0,
        ref,
        ref_dot,
        controller,
        n,
        fin_limit,
        fin_rate * dt,
        pitch_limit,
        min_surge,
        divergence_m,
        X,
        UI,
        u_cmd,
        V3,
        stats,
        plant_inputs=plant_inputs,
        plant_step=plant_step,
    )
    stats.update(failure)
    return status, k
