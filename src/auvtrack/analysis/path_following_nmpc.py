"""``nmpc`` on a path-following scenario (``examples/remus-alos3d.toml``): the REMUS 100 in the MSS current.

Issue #14's contract for ``--controller nmpc``.  Like ``constrained``
(:mod:`auvtrack.analysis.path_following_tracker`), the NMPC tracks the 6-DOF reference planned on the
scenario's smooth waypoint path (``[tracker]`` table); its given path is that smooth path.  The
controller (:class:`auvtrack.control.nmpc.NmpcController` with
:class:`auvtrack.control.nmpc_remus.RemusDesignPrediction`) predicts with the design model
(``[tracker] design_vehicle``) with the Sec. IV +10 % coefficient errors, as ``constrained`` is
designed; the REMUS limits of ``control/data/nmpc_remus100.toml``; it does not know the current.
The plant is the REMUS 100 full model in the scenario's current with the alos3d run's seeded draws,
integrated with the scenario's scheme (:func:`auvtrack.simulation.path_following_nmpc.run_sampled_remus`);
the controller runs every 0.1 s (two 0.05 s plant steps), zero-order hold.
"""

from __future__ import annotations

import math
from importlib import resources
from typing import Any

import numpy as np

from ..control import ParameterError, perturb_vehicle
from ..errors import ConfigError
from ..models.kinematics import wrap_angle
from ..models.remus100 import remus100_params
from ..simulation.path_following_nmpc import run_sampled_remus
from ..simulation.path_following_scenario import PathFollowingScenario
from .metrics import max_fin_cmd_rate_deg_s
from .nmpc_run import step_time_summary
from .path_following_tracker import tracker_reference, tracker_settings, tracker_timeseries

__all__ = ["load_remus_nmpc_settings", "remus_nmpc_controller", "run_nmpc_path"]


def load_remus_nmpc_settings() -> Any:
    """The shipped REMUS 100 NMPC settings (``control/data/nmpc_remus100.toml``)."""
    from ..control.nmpc import load_nmpc_settings

    with resources.as_file(resources.files("auvtrack.control.data").joinpath("nmpc_remus100.toml")) as p:
        return load_nmpc_settings(p)


def remus_nmpc_controller(
    sc: PathFollowingScenario, design_vehicle: str, *, jit: bool = True, settings: Any = None
) -> Any:
    """The NMPC of the scenario: design model ``design_vehicle`` with the Sec. IV +10 % errors
    (``ParameterError()``, as ``constrained``), the plant vehicle's propeller and limits."""
    from ..control.nmpc import NmpcController
    from ..control.nmpc_remus import RemusDesignPrediction
    from ..vehicles import load_environment, load_vehicle

    dv = perturb_vehicle(load_vehicle(design_vehicle), ParameterError())
    de = load_environment(dv.default_environment)
    model = RemusDesignPrediction(dv, de, sc.vehicle, sc.initial_shaft_rpm)
    return NmpcController(dv, de, prediction_model=model, settings=settings or load_remus_nmpc_settings(), jit=jit)


def _controller_function(ctrl: Any, ref: Any, h_plant: float) -> Any:
    """control(i, x) for :func:`run_sampled_remus`: the reference at the nodes, one NMPC step."""
    offsets = ctrl.node_offsets.astype(float) * ctrl.h
    memory: list[Any] = [None]

    def control(i: int, x: np.ndarray) -> tuple[np.ndarray, dict[str, float]]:
        refs, _, ff = ref.sample(i * h_plant + offsets)
        refs = np.array(refs)
        refs[:, 11] = x[11] + wrap_angle(refs[:, 11] - x[11])  # the reference heading nearest the vehicle's
        if memory[0] is None:
            memory[0] = ctrl.start(x, refs, np.asarray(ff))
        u, memory[0], info = ctrl.solve(ctrl.measured_state(x), refs, memory[0])
        return ctrl.model.plant_commands(u), info

    return control


def run_nmpc_path(
    sc: PathFollowingScenario, *, jit: bool = True, settings: Any = None, compiled: bool = True
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Fly ``nmpc`` on the scenario's smooth path; (time series, run facts as ``run_tracker``'s).
    ``jit``: CasADi's C JIT for the model Jacobian; ``compiled=False``: the plant as Python (short runs)."""
    ctrl = remus_nmpc_controller(sc, tracker_settings(sc).design_vehicle, jit=jit, settings=settings)
    hold = ctrl.h / sc.time_step
    if abs(hold - round(hold)) > 1e-9 or round(hold) < 1:
        raise ConfigError(
            f"nmpc: the control period {ctrl.h} s must be a multiple of the scenario step {sc.time_step} s"
        )
    horizon_s = float(ctrl.node_offsets[-1]) * ctrl.h
    cfg, path, ref = tracker_reference(sc, extra_s=horizon_s + 1.0)
    run = run_sampled_remus(
        sc.initial_state,
        _controller_function(ctrl, ref, sc.time_step),
        plant=remus100_params(sc.vehicle),
        current=sc.current,
        seed=int(sc.seed if sc.seed is not None else 0),
        time_step=sc.time_step,
        hold_steps=int(round(hold)),
        duration=sc.duration,
        kinematics=sc.kinematics,
        compiled=compiled,
    )
    wall = run.wall_s
    R, _, _ = ref.sample(run.t)
    current = np.column_stack(
        [run.Vc * np.cos(run.betaVc), run.Vc * np.sin(run.betaVc), np.full(len(run.t), sc.current.vertical)]
    )
    ts, s = tracker_timeseries(
        sc, path, run.t, run.x, run.u, run.u, np.asarray(R), current, np.full(len(run.t), math.nan)
    )
    ts.update(_current_estimates(run.infos, int(round(hold)), len(run.t)))
    at_end = np.flatnonzero(s >= path.length_m - 1e-6)
    m = len(run.t)
    fin = float(sc.vehicle.max_fin_rad)
    qp_fail = sum(int(i.get("qp_ok", 1.0) == 0.0) for i in run.infos)
    facts = dict(
        status=run.status,
        message=run.message,
        wall=wall,
        steps=len(run.step_wall_s),
        end=int(at_end[0]) if at_end.size else m,
        dt=sc.time_step,
        fin=fin,
        path=path,
        final_reference_error_m=float(np.linalg.norm(run.x[-1, 6:9] - np.asarray(R)[-1, 6:9])),
        tracker=dict(cfg.__dict__, path_length_m=path.length_m, waypoint_offsets_m=path.waypoint_offsets_m().tolist()),
        time_per_step_s=step_time_summary(run.step_wall_s),
        cpu_time_per_step_s=step_time_summary(run.step_cpu_s),
        real_time_factor=float(run.t[-1] / wall) if wall > 0 else math.nan,
        qp_failures=qp_fail,
        nmpc=dict(
            prediction_model=ctrl.model.name,
            control_period_s=ctrl.h,
            horizon_s=horizon_s,
            fin_limit_deg=ctrl.settings.fin_limit_deg,
            fin_rate_limit_deg_s=ctrl.settings.fin_rate_limit_deg_s,
            shaft_limit_rpm=ctrl.n_max_rpm,
            shaft_min_fraction=ctrl.settings.shaft_min_fraction,
            parameter_error="Sec. IV: +10 % on every coefficient of the design model",
            current=(
                "unknown to the controller; estimated as a constant NED current in the prediction model, "
                f"observer time constant {ctrl.settings.current_time_constant_s:g} s (control/nmpc_current.py)"
                if ctrl.n_d > 6
                else "unknown to the controller (acceleration-disturbance estimate only)"
            ),
        ),
        max_fin_cmd_rate_deg_s=max_fin_cmd_rate_deg_s(run.u[:: int(round(hold)), :2], ctrl.h),
    )
    return ts, facts


def _current_estimates(infos: list[dict[str, float]], hold: int, m: int) -> dict[str, np.ndarray]:
    """The NMPC's NED current estimate per sample (held between control steps), columns
    ``current_hat_n``, ``current_hat_e``, ``current_hat_d`` [m/s]; none without a current model."""
    if not infos or "current_n" not in infos[0]:
        return {}
    out: dict[str, np.ndarray] = {}
    for axis in ("n", "e", "d"):
        per_call = np.array([i.get(f"current_{axis}", math.nan) for i in infos])
        out[f"current_hat_{axis}"] = np.repeat(per_call, hold)[:m]
    return out
