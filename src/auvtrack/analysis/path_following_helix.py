"""``alos3d`` on a planned helix scenario, on the vehicle's full plant (issue #14 item 4).

``auvtrack simulate examples/paper-helix.toml --plant full --controller alos3d`` (NPS AUV II) and
``auvtrack simulate examples/remus-helix.toml --vehicle remus100-mss --plant full --controller alos3d``:

* the path ALOS is given is the waypoint polyline of :func:`auvtrack.control.guidance.helix_waypoints.helix_polyline`
  (equal helix-angle steps, legs of 2 R_switch; the rule is stated there);
* ALOS follows a path, not a timing law: the speed is set only through the shaft command, held
  constant at the full plant's trim on the helix (``planning._full.full_trim``: the helix's timing-law
  speed, turn rate and climb), the vehicle starting at that trim (plus ``--initial-error``);
* the plant and its loop come from the registry: ``"full"`` resolves to the vehicle family's plant
  (``simulation.plants``), whose ``alos3d`` loop is ``simulation.path_following_plants.ALOS3D_LOOPS[name]``
  and whose parameters are ``control/data/alos3d_<name>.toml``.

Path errors, from the first waypoint switch to the end of the run: ``rms/max_path_error_m`` and
``rms/max_polyline_error_m`` to the polyline (the given path), ``rms/max_helix_error_m`` to the true helix
(:func:`~auvtrack.control.guidance.helix_waypoints.helix_distance`), and ALOS's own y_e, z_e.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import numpy as np

from ..control.alos3d_controller import load_alos3d_config_for_plant
from ..control.guidance import check_waypoints
from ..control.guidance.helix_waypoints import HelixPolyline, helix_distance, helix_polyline
from ..errors import ConfigError
from ..planning import Helix, polyline_distance
from ..planning._full import full_plant_params, full_trim, screw_rate
from ..planning._scenario import _full_plant_vehicle
from ..simulation.path_following_plants import ALOS3D_LOOPS
from ..simulation.plants import FULL, resolve_plant
from .path_following_run import (
    alos3d_timeseries,
    path_end_index,
    path_error_statistics,
    replayed_step_times,
    step_timing,
)
from .remus_runs import plant_scale, section_iv_scaled_error

__all__ = ["check_helix_scenario", "fly_alos3d_helix", "helix_trim_start"]


def helix_trim_start(sc: Any, plant_vehicle: Any, environment: Any) -> tuple[np.ndarray, float, float, str]:
    """(trim state (n_state,), shaft command [rpm], speed [m/s], shaft label) of the full plant on the helix."""
    fp = full_plant_params(plant_vehicle, environment)
    t = np.linspace(0.0, 10.0, 11)
    omega = screw_rate(sc.curve.derivatives(t), t)
    d0 = sc.curve.derivatives(np.array([0.0]))
    trim = full_trim(d0, omega, fp)
    shaft = [i for i, name in enumerate(fp.input_labels) if name.startswith("n_")]
    if len(shaft) != 1:
        raise ConfigError(f"alos3d: the plant {fp.name} has no single shaft input among {fp.input_labels}")
    return trim.x0.copy(), float(trim.ui[shaft[0]]), float(np.linalg.norm(d0[1, 0])), fp.input_labels[shaft[0]]


def check_helix_scenario(sc: Any) -> None:
    """``ConfigError`` unless the planned scenario's curve is a helix (the only curve alos3d discretises)."""
    if not isinstance(sc.curve, Helix):
        raise ConfigError(
            f"--controller alos3d on a planned scenario flies a helix (curve kind 'helix'), got "
            f"{type(sc.curve).__name__}; give waypoints as a path-following scenario ([path] table)"
        )


def _plant(sc: Any, vehicle: str | None) -> tuple[Any, Any, Any]:
    check_helix_scenario(sc)
    pv, env = _full_plant_vehicle(sc.vehicle, sc.environment, vehicle or sc.plant_vehicle)
    definition, _ = resolve_plant(FULL, pv)
    if definition.name not in ALOS3D_LOOPS:
        raise ConfigError(f"alos3d has no closed loop for plant {definition.name!r}; it flies {sorted(ALOS3D_LOOPS)}")
    return pv, env, definition


def fly_alos3d_helix(
    sc: Any, vehicle: str | None, duration: float, dt: float, initial_error: str
) -> tuple[dict[str, np.ndarray], dict[str, Any], HelixPolyline]:
    """(time series, summary, polyline) of ``alos3d`` on the helix of scenario ``sc`` (module docstring).

    Raises
    ------
    ConfigError
        Not a helix, a helix too tight for the waypoint rule, or a plant without an alos3d loop or parameters.
    SimulationError
        The timing replay did not reproduce the run's commands.
    """
    pv, env, definition = _plant(sc, vehicle)
    config = load_alos3d_config_for_plant(definition.name)
    x0, shaft, speed, _ = helix_trim_start(sc, pv, env)
    config = dataclasses.replace(config, shaft_command_rpm=shaft)
    poly = helix_polyline(sc.curve, config.switch_radius_m, 1.5 * duration)
    points = check_waypoints(poly.points, config.switch_radius_m).points
    if initial_error == "section-iv":
        x0[:12] += section_iv_scaled_error(plant_scale(pv)[0], speed)
    cp = config.kernel_params()
    variant = definition.variants[0] if definition.variants else None
    wall = time.perf_counter()
    lr = ALOS3D_LOOPS[definition.name](
        initial_state=x0,
        waypoints=points,
        controller=cp,
        initial_shaft_rpm=shaft,
        plant=definition.params(pv, env, variant),
        time_step=dt,
        duration=duration,
    )
    wall = time.perf_counter() - wall
    run = lr.run
    times = replayed_step_times(run, points, cp, float(x0[11]), shaft, dt)
    pos = run.x[:, 6:9]
    polyline, helix = polyline_distance(pos, points), helix_distance(sc.curve, pos)
    still = np.zeros(run.t.size)
    ts = alos3d_timeseries(run, lr.applied, polyline, still, still.copy())
    summary = _summary(sc, definition.name, pv, ts, lr.stopped, config, dt, duration, wall)
    summary |= _metrics(ts, points, helix)
    summary.update(
        **step_timing(times),
        discretisation=dict(
            rule="equal helix-angle steps, 3-D chord = 2 switch_radius_m (control.guidance.helix_waypoints)",
            step_deg=math.degrees(poly.step_rad),
            leg_m=poly.leg_m,
            sagitta_m=poly.sagitta_m,
            waypoints=int(points.shape[0]),
        ),
        shaft_command_rpm=shaft,
        helix_speed_m_s=speed,
        speed_note=(
            "ALOS follows a path, not a timing law: constant shaft command = the full plant's trim on the helix "
            "at its timing-law speed; the vehicle starts at that trim"
        ),
        initial_error=initial_error,
        gains_source=config.source,
    )
    return ts, summary, poly


def _metrics(ts: dict[str, np.ndarray], points: np.ndarray, helix: np.ndarray) -> dict[str, Any]:
    end = path_end_index(np.column_stack([ts["x"], ts["y"], ts["z"]]), points, ts["waypoint_index"])
    m = path_error_statistics(ts, end)
    if "metrics_note" in m:  # stopped before the second waypoint
        return m
    h = helix[int(m["first_switch_time_index"]) : end]
    m.update(
        rms_helix_error_m=float(np.sqrt(np.mean(h**2))),
        max_helix_error_m=float(np.max(h)),
        final_helix_error_m=float(helix[-1]),
    )
    m["path_error_window_s"] = m.pop("path_error_window_s")  # last, as before
    return m


def _summary(
    sc: Any, plant: str, pv: Any, ts: dict[str, np.ndarray], stopped: str, config: Any, dt: float,
    duration: float, wall: float,
) -> dict[str, Any]:  # fmt: skip
    fin = math.radians(config.fin_limit_deg)
    d = ts["path_error"]
    return dict(
        variant="alos3d",
        controller="alos3d",
        plant=plant,
        scenario=sc.name,
        status="ok" if not stopped else "nonfinite",
        message=stopped,
        vehicle=pv.name,
        reference="waypoint polyline of the helix (ALOS path following)",
        t_end_s=float(ts["t"][-1]),
        duration_s=float(duration),
        dt_s=float(dt),
        final_position_error_m=float(d[-1]),  # distance to the given path (no timed reference)
        max_position_error_m=float(np.max(d)),
        rudder_saturated_fraction=float(np.mean(np.abs(ts["delta_r_cmd"]) >= fin * (1.0 - 1e-12))),
        stern_saturated_fraction=float(np.mean(np.abs(ts["delta_s_cmd"]) >= fin * (1.0 - 1e-12))),
        fin_limit_deg=config.fin_limit_deg,
        waypoints_reached=int(np.max(ts["waypoint_index"])) + 1,
        final_estimates_rad={"alpha_c_hat": float(ts["alpha_c_hat"][-1]), "beta_c_hat": float(ts["beta_c_hat"][-1])},
        wall_time_s=wall,
    )
