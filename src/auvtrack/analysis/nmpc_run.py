"""Section IV on the full NPS AUV II under the NMPC controller (issue #14 item 3; docs/nmpc.md).

Same experiment as :func:`auvtrack.analysis.reproduction.run_section_iv` with ``plant="full"``:
the helix (56a-c), the Sec. IV initial errors, +10 % errors on the controller's coefficients; the
controller is :class:`auvtrack.control.nmpc.NmpcController` sampled every 0.1 s with zero-order
hold (:func:`auvtrack.simulation.simulate` with ``plant="full"``: the ``sampled`` loop of
:mod:`auvtrack.simulation.sampled`).  The controller's prediction
model is the full npsauv.m model with every hydrodynamic coefficient +10 % (default) or model (6)
of the perturbed paper vehicle with servos.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any

import numpy as np

from ..control import ParameterError, perturb_vehicle
from ..control.nmpc import NmpcController, NmpcSettings, load_nmpc_settings
from ..errors import ConfigError
from ..models.paper import STATE_LABELS
from ..vehicles import default_full_pair, load_environment, load_vehicle
from ..vehicles.coefficients import HYDRODYNAMIC_NAMES
from .metrics import max_fin_cmd_rate_deg_s, tracking_errors
from .reproduction import initial_error, section_iv_reference

__all__ = ["nmpc_controller", "run_section_iv_nmpc", "step_time_summary"]


def nmpc_controller(
    *,
    prediction_model: str = "full",
    hydro_fraction: float = 0.10,
    settings: NmpcSettings | None = None,
    jit: bool = True,
) -> NmpcController:
    """The NMPC of the Sec. IV experiment: the controller's model has every hydrodynamic
    coefficient times (1 + hydro_fraction) (all 94 npsauv.m coefficients for ``"full"``, the
    27 of (6) for ``"paper"``)."""
    full, design = default_full_pair()  # data: vehicles.registry (nps-auv-ii-mss, nps-auv-ii-paper)
    if prediction_model == "full":
        vehicle = perturb_vehicle(
            load_vehicle(full),
            ParameterError(hydro_fraction=hydro_fraction, coefficients=HYDRODYNAMIC_NAMES),
        )
        return NmpcController(vehicle, load_environment("mss"), prediction_model="full", settings=settings, jit=jit)
    if prediction_model == "paper":
        vehicle = perturb_vehicle(load_vehicle(design), ParameterError(hydro_fraction=hydro_fraction))
        return NmpcController(
            vehicle,
            load_environment("paper"),
            prediction_model="paper",
            actuator_vehicle=load_vehicle(full),
            settings=settings,
            jit=jit,
        )
    raise ConfigError(f"prediction_model must be 'full' or 'paper', got {prediction_model!r}")


def step_time_summary(times_s: np.ndarray) -> dict[str, float]:
    """Median, 99th percentile and maximum of per-step times [s] (the first, cold-start step apart)."""
    t = np.asarray(times_s, dtype=float)
    steady = t[1:] if t.size > 1 else t
    return dict(
        median=float(np.median(steady)),
        p99=float(np.percentile(steady, 99)),
        max=float(np.max(steady)),
        first=float(t[0]),
        steps=int(t.size),
    )


def _command_extremes(cmd: np.ndarray, h: float) -> dict[str, float]:
    """Largest |shaft command| [rpm], |fin command| [deg] and fin command rate [deg/s] of the
    commands ``cmd`` (K, 5) sent every ``h`` seconds (NaN without commands; the rate as
    :func:`auvtrack.analysis.metrics.max_fin_cmd_rate_deg_s` defines it)."""
    if not len(cmd):
        return dict(max_abs_shaft_cmd_rpm=math.nan, max_abs_fin_cmd_deg=math.nan, max_fin_cmd_rate_deg_s=math.nan)
    return dict(
        max_abs_shaft_cmd_rpm=float(np.max(np.abs(cmd[:, 4]))),
        max_abs_fin_cmd_deg=float(np.degrees(np.max(np.abs(cmd[:, :4])))),
        max_fin_cmd_rate_deg_s=max_fin_cmd_rate_deg_s(cmd[:, :2], h),
    )


def _nmpc_timeseries(res: Any) -> tuple[dict[str, Any], np.ndarray, np.ndarray]:
    """The run's time series (states, reference, applied inputs, shaft speed) and its position and
    wrapped Euler errors [m], [deg] per sample."""
    X, R = np.asarray(res.x)[:, :12], np.asarray(res.reference)[:, :12]
    epos, eeul = tracking_errors(X, R)
    ts: dict[str, Any] = {"t": np.asarray(res.t)}
    for i, s in enumerate(STATE_LABELS):
        ts[s] = X[:, i]
        ts[f"{s}_ref"] = R[:, i]
    U = np.asarray(res.u)
    ts.update(T=U[:, 0], delta_r=U[:, 1], delta_s=U[:, 2], delta_b=U[:, 3], n_rpm=np.asarray(res.x)[:, 16])
    return ts, epos, eeul


def run_section_iv_nmpc(
    *,
    duration: float = 300.0,
    dt: float = 0.01,
    error_signs: str = "+",
    reference_mode: str = "paper",
    controller: NmpcController | None = None,
    prediction_model: str = "full",
    hydro_fraction: float = 0.10,
    jit: bool = True,
    current_ned_m_s: Any = None,
    settings: NmpcSettings | None = None,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """One Sec. IV run of ``nmpc`` on the full plant: (time series, JSON-ready summary).

    ``current_ned_m_s``: a constant NED current in the plant [m/s] (the controller is not told it; with
    ``settings.current_time_constant_s`` > 0 it estimates one); ``settings``: the controller's (default
    ``control/data/nmpc.toml``).

    The summary has the keys of ``run_section_iv`` that apply (status, final and maximum errors),
    ``max_abs_shaft_cmd_rpm``, ``max_abs_fin_cmd_deg``, ``max_fin_cmd_rate_deg_s``,
    ``time_per_step_s`` (wall clock, ``{median, p99, max, first, steps}``),
    ``cpu_time_per_step_s`` (process CPU time, same keys) and ``real_time_factor``
    (simulated time / wall time of the closed loop).  ``hydro_fraction`` is recorded as the
    controller's parameter error; it builds the controller unless ``controller`` is given.
    """
    from ..simulation import Output, simulate

    ctrl = controller or nmpc_controller(
        prediction_model=prediction_model,
        hydro_fraction=hydro_fraction,
        jit=jit,
        settings=settings or load_nmpc_settings(),
    )
    horizon_s = float(ctrl.node_offsets[-1]) * ctrl.h
    ref = section_iv_reference(reference_mode, duration=duration + horizon_s + 1.0, dt=dt)
    e0 = initial_error(error_signs)
    x0 = np.asarray(ref.state[0], dtype=float) + e0
    env = _plant_environment(current_ned_m_s)
    wall = time.perf_counter()
    res = simulate(
        x0,
        duration=duration,
        dt=dt,
        plant="full",
        environment=env,
        controller=ctrl,
        reference=ref,
        output=Output(raise_on_failure=False),
    )
    wall = time.perf_counter() - wall
    ts, epos, eeul = _nmpc_timeseries(res)
    cmd = np.asarray(res.stats["commands"])
    summary = dict(
        controller="nmpc",
        prediction_model=ctrl.model.name,
        plant="full",
        reference=reference_mode,
        status=res.status.value,
        message=res.message,
        t_end_s=float(ts["t"][-1]),
        duration_s=duration,
        dt_s=dt,
        control_period_s=ctrl.h,
        horizon_s=horizon_s,
        final_position_error_m=float(epos[-1]),
        final_euler_error_deg=float(np.linalg.norm(eeul[-1])),
        final_euler_errors_deg=dict(zip(("phi", "theta", "psi"), map(float, eeul[-1]))),
        max_position_error_m=float(np.max(epos)),
        **_command_extremes(cmd, ctrl.h),
        time_per_step_s=step_time_summary(res.stats["solve_time_s"]),
        cpu_time_per_step_s=step_time_summary(res.stats["solve_cpu_time_s"]),
        real_time_factor=float(ts["t"][-1] / wall),
        wall_time_s=wall,
        qp_failures=int(res.stats["qp_failures"]),
        initial_error=dict(zip(STATE_LABELS, map(float, e0))),
        plant_current_ned_m_s=None if current_ned_m_s is None else [float(c) for c in current_ned_m_s],
        **_controller_facts(ctrl, hydro_fraction),
    )
    return ts, summary


def _plant_environment(current_ned_m_s: Any) -> Any:
    """The full plant's water (``mss``) with the constant NED current ``current_ned_m_s`` (None: still)."""
    env = load_environment("mss")
    if current_ned_m_s is None:
        return env
    return replace(env, current_ned_m_s=np.asarray(current_ned_m_s, dtype=float))


def _controller_facts(ctrl: NmpcController, hydro_fraction: float) -> dict[str, Any]:
    """The controller's parameter error, limits and current model, for the summary."""
    return dict(
        parameter_error=dict(
            hydro_fraction=hydro_fraction,
            signs="plus",
            coefficients="all npsauv.m" if ctrl.model.name == "full" else "model (6)",
        ),
        fin_limit_deg=ctrl.settings.fin_limit_deg,
        fin_rate_limit_deg_s=ctrl.settings.fin_rate_limit_deg_s,
        shaft_limit_rpm=ctrl.n_max_rpm,
        current_model_time_constant_s=ctrl.settings.current_time_constant_s,
    )
