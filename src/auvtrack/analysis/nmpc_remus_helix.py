"""``nmpc`` on a trajectory scenario flown by the REMUS 100 (``auvtrack simulate examples/remus-helix.toml
--vehicle remus100-mss --plant full --controller nmpc``; issue #14 item 4's helix cell).

The experiment is the one of the other REMUS laws (:mod:`auvtrack.analysis.remus_runs`, "Sec. IV style"):
the reference planned on the scenario's (nominal) design model, the controller's model the design model
with the parameter error (default +10 % on every coefficient), the vehicle started off the reference by
the vehicle-scaled Sec. IV error (:func:`~auvtrack.analysis.remus_runs.section_iv_scaled_error`).  The
controller is the REMUS NMPC of the ALOS demo (:func:`auvtrack.analysis.path_following_nmpc.remus_nmpc_controller`'s
settings, ``control/data/nmpc_remus100.toml``: design model (6) with the REMUS propeller, 20 deg, 0-1525 rpm,
30 deg/s fin rate, 0.1 s control period), sampled with zero-order hold.  The plant is the REMUS 100 full
model (MSS ``remus100.m``) integrated by RK4 on the Euler angles with the scenario's step, in still water
(:func:`auvtrack.simulation.path_following_nmpc.run_sampled_remus`).  The time series has the columns of
``analysis.reproduction.TIMESERIES_COLUMNS`` (``T`` the propeller thrust of the shaft speed sent, ``delta_b``
0, ``V3`` NaN: the NMPC has no Lyapunov function) plus ``n_rpm``; the summary has the usual keys plus
``time_per_step_s`` and ``cpu_time_per_step_s`` (``{median, p99, max, first, steps}``).  Pure (no I/O).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from ..control import ParameterError, perturb_vehicle
from ..errors import ConfigError
from ..models.paper import STATE_LABELS
from ..models.remus100 import remus100_params, remus100_thrust
from .metrics import max_fin_cmd_rate_deg_s, tracking_errors
from .nmpc_run import step_time_summary
from .path_following_nmpc import _controller_function, load_remus_nmpc_settings
from .remus_runs import section_iv_scaled_error

__all__ = ["fly_remus_nmpc", "remus_trajectory_nmpc"]


def remus_trajectory_nmpc(
    design_vehicle: Any,
    design_environment: Any,
    plant_vehicle: Any,
    x0: np.ndarray,
    *,
    parameter_error: ParameterError | None = None,
    jit: bool = True,
    settings: Any = None,
) -> Any:
    """The REMUS NMPC on ``design_vehicle`` with ``parameter_error`` (default +10 %), started from ``x0``:
    the shaft was last commanded at the speed balancing the controller's surge drag at u0 (as the
    compiled REMUS loops start)."""
    from ..control.nmpc import NmpcController
    from ..control.nmpc_remus import RemusDesignPrediction
    from ..control.remus_allocation import remus_rpm_for_thrust
    from ..models.paper import paper_params

    cv = perturb_vehicle(design_vehicle, parameter_error or ParameterError())
    r2_Xuu = paper_params(cv, design_environment).r2_Xuu
    pp = remus100_params(plant_vehicle)
    u0, U0 = float(x0[0]), float(np.linalg.norm(x0[:3]))
    n0 = float(np.clip(remus_rpm_for_thrust(-r2_Xuu * u0 * abs(u0), U0, pp), 0.0, float(pp.max_rpm)))
    model = RemusDesignPrediction(cv, design_environment, plant_vehicle, n0)
    return NmpcController(
        cv, design_environment, prediction_model=model, settings=settings or load_remus_nmpc_settings(), jit=jit
    )


def fly_remus_nmpc(
    sc: Any,
    plant_vehicle: Any,
    plant: str,
    T: float,
    step: float,
    e0: np.ndarray | None,
    parameter_error: float,
    parameter_signs: str,
    seed: int | None,
    retime: bool,
    *,
    jit: bool = True,
    settings: Any = None,
    compiled: bool = True,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(time series, summary) of ``nmpc`` flying scenario ``sc`` (planned on its design model) on
    ``plant_vehicle``'s full plant for ``T`` seconds, plant step ``step``; the arguments of
    ``presentation.commands.simulate.fly_plant_vehicle`` (``e0`` None: the vehicle-scaled Sec. IV error;
    ``parameter_error`` in %).  ``jit``: CasADi's C JIT for the model Jacobian; ``compiled=False``: the
    plant as Python (short runs, no numba compile)."""
    if plant != "full":
        raise ConfigError("--controller nmpc flies the REMUS 100 full plant (remus100.m): add --plant full")
    perr = ParameterError(hydro_fraction=parameter_error / 100.0, signs=parameter_signs, seed=seed)
    s = settings or load_remus_nmpc_settings()
    hold = s.control_period_s / step
    if abs(hold - round(hold)) > 1e-9 or round(hold) < 1:
        raise ConfigError(f"nmpc: the control period {s.control_period_s} s must be a multiple of --dt {step} s")
    horizon_s = (s.fine_steps + s.coarse_steps * s.coarse_step_periods) * s.control_period_s
    ref = _plan(sc, T + horizon_s + 1.0, step, retime)  # the controller looks a horizon ahead
    ref0 = np.asarray(ref.state[0], dtype=float)
    if e0 is None:
        e0 = section_iv_scaled_error(float(plant_vehicle.length), float(np.linalg.norm(ref0[0:3])))
    e0 = np.asarray(e0, dtype=float)
    x0 = ref0 + e0
    ctrl = remus_trajectory_nmpc(
        sc.vehicle, sc.environment, plant_vehicle, x0, parameter_error=perr, jit=jit, settings=s
    )
    from ..simulation.path_following_nmpc import run_sampled_remus

    wall = time.perf_counter()
    run = run_sampled_remus(
        x0,
        _controller_function(ctrl, ref, step),
        plant=remus100_params(plant_vehicle),
        current=None,
        seed=0,
        time_step=step,
        hold_steps=int(round(hold)),
        duration=T,
        kinematics="euler",
        compiled=compiled,
    )
    wall = time.perf_counter() - wall
    ts = _timeseries(run, np.asarray(ref.sample(run.t)[0]), plant_vehicle)
    summary = _summary(sc, ctrl, run, ts, e0, perr, T, step, wall, horizon_s)
    return ts, summary


def _plan(sc: Any, duration: float, dt: float, retime: bool) -> Any:
    """The reference, planned as ``auvtrack plan`` plans the scenario (``--retime``: slowed to the envelope)."""
    if retime:
        from ..planning import plan_retimed

        return plan_retimed(sc, duration=duration, dt=dt)[0]
    return sc.plan(duration=duration, dt=dt)


def _timeseries(run: Any, R: np.ndarray, plant_vehicle: Any) -> dict[str, Any]:
    """The reproduce columns (module docstring) of the sampled run."""
    p = remus100_params(plant_vehicle)
    thrust = remus100_thrust(run.u[:, 2], run.x, p)
    ts: dict[str, Any] = {"t": run.t}
    for i, name in enumerate(STATE_LABELS):
        ts[name] = run.x[:, i]
    for i, name in enumerate(STATE_LABELS):
        ts[f"{name}_ref"] = R[:, i]
    zero = np.zeros(len(run.t))
    ts.update(T=thrust, delta_r=run.u[:, 0], delta_s=run.u[:, 1], delta_b=zero)
    ts.update(delta_r_cmd=run.u[:, 0], delta_s_cmd=run.u[:, 1], V3=np.full(len(run.t), math.nan), n_rpm=run.u[:, 2])
    return ts


def _summary(
    sc: Any, ctrl: Any, run: Any, ts: dict[str, Any], e0: np.ndarray, perr: ParameterError,
    T: float, step: float, wall: float, horizon_s: float,
) -> dict[str, Any]:  # fmt: skip
    X = run.x
    R = np.column_stack([ts[f"{s}_ref"] for s in STATE_LABELS])
    epos, eeul = tracking_errors(X, R)
    fin = math.radians(ctrl.settings.fin_limit_deg)
    rate = max_fin_cmd_rate_deg_s(run.u[:: max(1, int(round(ctrl.h / step))), :2], ctrl.h)
    return dict(
        variant="nmpc",
        controller="nmpc",
        plant="full",
        scenario=sc.name,
        controller_vehicle=sc.vehicle.name,
        prediction_model=ctrl.model.name,
        reference="consistent",
        status=run.status,
        message=run.message,
        t_end_s=float(run.t[-1]),
        duration_s=T,
        dt_s=step,
        control_period_s=ctrl.h,
        horizon_s=horizon_s,
        final_position_error_m=float(epos[-1]),
        final_euler_error_deg=float(np.linalg.norm(eeul[-1])),
        final_euler_errors_deg=dict(zip(("phi", "theta", "psi"), map(float, eeul[-1]))),
        max_position_error_m=float(np.max(epos)),
        rudder_saturated_fraction=float(np.mean(np.abs(run.u[:, 0]) >= fin - 1e-12)),  # at the limit (never beyond)
        stern_saturated_fraction=float(np.mean(np.abs(run.u[:, 1]) >= fin - 1e-12)),
        max_abs_shaft_cmd_rpm=float(np.max(np.abs(run.u[:, 2]))),
        max_abs_fin_cmd_deg=float(np.degrees(np.max(np.abs(run.u[:, :2])))),
        max_fin_cmd_rate_deg_s=float(rate),
        time_per_step_s=step_time_summary(run.step_wall_s),
        cpu_time_per_step_s=step_time_summary(run.step_cpu_s),
        real_time_factor=float(run.t[-1] / wall) if wall > 0 else math.nan,
        wall_time_s=wall,
        qp_failures=sum(int(i.get("qp_ok", 1.0) == 0.0) for i in run.infos),
        claims=[],  # the paper's claims are about the backstepping laws
        initial_error=dict(zip(STATE_LABELS, map(float, e0))),
        parameter_error=dict(hydro_fraction=perr.hydro_fraction, signs=perr.signs, seed=perr.seed),
        fin_limit_deg=ctrl.settings.fin_limit_deg,
        fin_rate_limit_deg_s=ctrl.settings.fin_rate_limit_deg_s,
        shaft_limit_rpm=ctrl.n_max_rpm,
        current_model_time_constant_s=ctrl.settings.current_time_constant_s,
        plant_integration="RK4 on the Euler angles, still water",
    )
