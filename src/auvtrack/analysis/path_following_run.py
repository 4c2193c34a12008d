"""One run of a path-following scenario (``examples/remus-alos3d.toml``) as a time series and a summary.

``run_path_following(path, controller)`` is what ``auvtrack simulate SCENARIO --controller NAME``
does for a scenario with a ``[path]`` table (issue #14's contract): it flies the scenario, measures
the path errors and the controller's compute time per step, and returns the time series (the
``TIMESERIES_COLUMNS`` plus :data:`PATH_FOLLOWING_COLUMNS`) and ``summary.json``'s content.

Path errors (after the first waypoint: from the first sample at which ``alos3d`` has switched to
the second waypoint, until the vehicle has passed the last waypoint, where the polyline ends; MSS's
``alos3d`` then holds the last bearing; ``path_error_window_s`` gives the window):

* ``rms_path_error_m``, ``max_path_error_m``: distance from the vehicle to the path the controller
  was given; for ``alos3d`` that is the polyline through the waypoints;
* ``rms_polyline_error_m``, ``max_polyline_error_m``: distance to the polyline, for every controller;
* ``y_e``, ``z_e``: ``alos3d``'s own cross- and vertical-track errors to its active segment
  (Fossen & Aguiar 2024), with their RMS and maxima as MSS reports them (``path_error_metrics``).

Controllers: ``alos3d`` (the MSS demo); ``constrained`` flies the waypoints as the smooth path of
the scenario's ``[tracker]`` table (:mod:`auvtrack.analysis.path_following_tracker`; its given path
is that smooth path, and "after the first waypoint" means after its nearest point passes the
second waypoint's turn); ``nmpc`` tracks the same reference (:mod:`auvtrack.analysis.path_following_nmpc`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..config import read_toml
from ..control.alos3d_controller import initial_alos3d_state
from ..errors import ConfigError, SimulationError
from ..models.paper import STATE_LABELS
from ..models.remus100 import remus100_params, remus100_thrust
from ..planning import polyline_distance
from ..simulation.path_following import PathFollowingRun, path_error_metrics
from ..simulation.path_following_scenario import (
    PathFollowingScenario,
    load_path_following_scenario,
    run_path_following_scenario,
)
from ..simulation.path_following_timing import time_alos3d_steps
from ..simulation.plants import FULL, resolve_plant

__all__ = [
    "PATH_FOLLOWING_CONTROLLERS",
    "PATH_FOLLOWING_COLUMNS",
    "is_path_following_scenario",
    "run_path_following",
    "fly_alos3d_timed",
    "path_following_metrics",
    "path_end_index",
    "path_error_statistics",
    "alos3d_timeseries",
    "replayed_step_times",
    "step_timing",
    "ALOS3D_STEP_TIMING_NOTE",
]

PATH_FOLLOWING_CONTROLLERS = ("alos3d", "constrained", "nmpc")
"""Controller names ``auvtrack simulate`` accepts on a path-following scenario."""

PATH_FOLLOWING_COLUMNS = (
    "y_e",
    "z_e",
    "path_error",
    "polyline_error",
    "shaft_rpm",
    "alpha_c_hat",
    "beta_c_hat",
    "waypoint_index",
    "current_speed",
    "current_direction",
)
"""Columns written after ``TIMESERIES_COLUMNS`` for a path-following run (SI, rad; index 0-based)."""


def is_path_following_scenario(path: str | Path) -> bool:
    """True when the TOML file at ``path`` is a path-following scenario (a ``[path]`` table, no ``[curve]``)."""
    data = read_toml(path)
    return "path" in data and "curve" not in data


def _check_controller(controller: str) -> None:
    if controller not in PATH_FOLLOWING_CONTROLLERS:
        raise ConfigError(
            f"--controller {controller}: a path-following scenario (a [path] table) is flown by "
            f"{', '.join(PATH_FOLLOWING_CONTROLLERS)}; the backstepping laws need a planned scenario ([curve])"
        )


def path_end_index(positions: np.ndarray, waypoints: np.ndarray, waypoint_index: np.ndarray) -> int:
    """First sample at which the vehicle, on the last leg, has passed the last waypoint (along the leg);
    the number of samples if it never does."""
    a, b = waypoints[-2], waypoints[-1]
    leg = b - a
    along = (positions - a) @ leg / float(leg @ leg)
    done = np.flatnonzero((np.asarray(waypoint_index) >= len(waypoints) - 1) & (along >= 1.0))
    return int(done[0]) if done.size else int(len(positions))


def path_following_metrics(
    path_error: np.ndarray,
    polyline_error: np.ndarray,
    y_e: np.ndarray,
    z_e: np.ndarray,
    waypoint_index: np.ndarray,
    end: int,
) -> dict[str, float]:
    """RMS and max of the distances to the given path and to the polyline over [first waypoint switch,
    ``end``) (the path's end, where the polyline stops), and of y_e, z_e after the first switch as
    MSS reports them (module docstring)."""
    m = path_error_metrics(y_e, z_e, waypoint_index)  # raises if the first waypoint is never reached
    first = int(m.pop("first_switch_time_index"))
    m["rms_track_error_m"] = m.pop("rms_path_error_m")  # sqrt(y_e^2 + z_e^2), to the active segment
    m["max_track_error_m"] = m.pop("max_path_error_m")
    if end <= first:
        raise SimulationError("the run reached the end of the path before the first waypoint switch")
    d, dp = np.asarray(path_error)[first:end], np.asarray(polyline_error)[first:end]
    m.update(
        rms_path_error_m=float(np.sqrt(np.mean(d**2))),
        max_path_error_m=float(np.max(d)),
        rms_polyline_error_m=float(np.sqrt(np.mean(dp**2))),
        max_polyline_error_m=float(np.max(dp)),
        first_switch_time_index=float(first),
        path_end_time_index=float(end),
    )
    return m


def path_error_statistics(ts: dict[str, np.ndarray], end: int) -> dict[str, Any]:
    """:func:`path_following_metrics` of a run's time series up to sample ``end``, with the window it covers
    (``path_error_window_s``); a run that stopped before the second waypoint has no statistics after it: the
    error keys are None and ``metrics_note`` says why."""
    try:
        metrics: dict[str, Any] = path_following_metrics(
            ts["path_error"], ts["polyline_error"], ts["y_e"], ts["z_e"], ts["waypoint_index"], end
        )
    except SimulationError as exc:
        return {k: None for k in ("rms_path_error_m", "max_path_error_m", "rms_polyline_error_m")} | {
            "metrics_note": str(exc)
        }
    first = int(metrics["first_switch_time_index"])
    metrics["path_error_window_s"] = [float(ts["t"][first]), float(ts["t"][end - 1])]
    return metrics


def _thrust(sc: PathFollowingScenario, x: np.ndarray, rpm: np.ndarray) -> np.ndarray:
    """Propeller thrust [N] of the REMUS 100 model for the shaft speeds ``rpm`` (model step 7)."""
    return remus100_thrust(rpm, x, remus100_params(sc.vehicle))


def _timeseries(sc: PathFollowingScenario, run: PathFollowingRun, polyline: np.ndarray) -> dict[str, np.ndarray]:
    u, n = run.u, run.t.size
    applied = np.column_stack([_thrust(sc, run.x, u[:, 2]), u[:, 0], u[:, 1], np.zeros(n)])  # no bow planes
    return alos3d_timeseries(run, applied, polyline, run.signal("Vc"), run.signal("betaVc"))


def alos3d_timeseries(
    run: PathFollowingRun, applied: np.ndarray, polyline: np.ndarray, current_speed: np.ndarray,
    current_direction: np.ndarray,
) -> dict[str, np.ndarray]:  # fmt: skip
    """The time series of an ``alos3d`` run: states (no timed reference: ``*_ref`` NaN), the applied
    ``[T, delta_r, delta_s, delta_b]`` (N, 4), the commands, ALOS's y_e, z_e and estimates, the distance to the
    polyline (the given path) and the current."""
    x, u, n = run.x, run.u, run.t.size
    ts: dict[str, np.ndarray] = {"t": run.t}
    for i, name in enumerate(STATE_LABELS):
        ts[name] = x[:, i]
        ts[f"{name}_ref"] = np.full(n, math.nan)  # a path follower has no timed reference
    ts.update(
        T=applied[:, 0],
        delta_r=applied[:, 1],
        delta_s=applied[:, 2],
        delta_b=applied[:, 3],
        delta_r_cmd=u[:, 0],
        delta_s_cmd=u[:, 1],
        V3=np.full(n, math.nan),  # no Lyapunov function of (45) for this controller
        y_e=run.signal("y_e"),
        z_e=run.signal("z_e"),
        path_error=polyline,
        polyline_error=polyline,
        shaft_rpm=u[:, 2],
        alpha_c_hat=run.signal("alpha_c_hat"),
        beta_c_hat=run.signal("beta_c_hat"),
        waypoint_index=run.signal("waypoint_index"),
        current_speed=current_speed,
        current_direction=current_direction,
    )
    return ts


def fly_alos3d_timed(sc: PathFollowingScenario) -> tuple[Any, np.ndarray, float]:
    """(run, per-step compute times [s], wall time [s]) of ``alos3d`` on a path-following scenario: the run,
    then its compiled step replayed once per control step on the run's states (the timing; the replay must
    reproduce the run's commands).

    Raises
    ------
    SimulationError
        The timing replay did not reproduce the run's commands.
    """
    wall = time.perf_counter()
    run = run_path_following_scenario(sc)
    wall = time.perf_counter() - wall
    step_times = replayed_step_times(
        run,
        sc.path.points,
        sc.controller.kernel_params(),
        float(sc.initial_state[11]),
        sc.initial_shaft_rpm,
        sc.time_step,
    )
    return run, step_times, wall


ALOS3D_STEP_TIMING_NOTE = (
    "alos3d's compiled step called from Python once per control step on the run's states "
    "(replay; includes numba's dispatch from Python, so an upper bound on the step itself)"
)


def replayed_step_times(
    run: PathFollowingRun, points: np.ndarray, params: Any, psi0: float, shaft_rpm: float, dt: float
) -> np.ndarray:
    """Per-step compute times [s] of ``alos3d``: its compiled step replayed once per control step on the run's
    states from the initial controller state (heading ``psi0``, shaft ``shaft_rpm``); the replay must reproduce
    the run's commands (``SimulationError`` otherwise)."""
    times, replay = time_alos3d_steps(run.x, points, params, initial_alos3d_state(psi0, shaft_rpm), dt)
    if not np.array_equal(replay, run.u):
        raise SimulationError("the timing replay of alos3d did not reproduce the run's commands")
    return times


def step_timing(times: np.ndarray) -> dict[str, Any]:
    """The summary's ``time_per_step_s`` (median, p99) and its note, of replayed ``alos3d`` step times."""
    return dict(
        time_per_step_s={"median": float(np.median(times)), "p99": float(np.percentile(times, 99))},
        time_per_step_note=ALOS3D_STEP_TIMING_NOTE,
    )


def run_path_following(
    scenario: str | Path, controller: str, *, duration: float | None = None
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Fly a path-following scenario file with ``controller``; (time series, summary).

    Raises
    ------
    ConfigError
        Unknown or unavailable controller, bad scenario file, or a duration shorter than a step.
    SimulationError
        The state became non-finite, or the first waypoint was never reached (no statistics).
    """
    _check_controller(controller)
    sc = load_path_following_scenario(scenario)
    if duration is not None:
        if not (math.isfinite(duration) and duration >= sc.time_step):
            raise ConfigError(f"--duration must be at least the scenario's step {sc.time_step} s, got {duration}")
        sc = dataclasses.replace(sc, duration=float(duration))
    if controller in ("constrained", "nmpc"):
        return _run_tracker(sc, controller)
    run, step_times, wall = fly_alos3d_timed(sc)
    polyline = polyline_distance(run.x[:, 6:9], sc.path.points)
    ts = _timeseries(sc, run, polyline)
    end = path_end_index(run.x[:, 6:9], sc.path.points, ts["waypoint_index"])
    metrics = path_following_metrics(polyline, polyline, ts["y_e"], ts["z_e"], ts["waypoint_index"], end)
    summary = _summary(sc, controller, ts, metrics, sc.controller.kernel_params().fin_limit, wall)
    summary.update(
        reference="waypoint polyline (ALOS path following)",
        **step_timing(step_times),
        waypoints_reached=int(np.max(run.signal("waypoint_index"))) + 1,
        final_estimates_rad={"alpha_c_hat": float(ts["alpha_c_hat"][-1]), "beta_c_hat": float(ts["beta_c_hat"][-1])},
    )
    return ts, summary


def _summary(
    sc: PathFollowingScenario,
    controller: str,
    ts: dict[str, np.ndarray],
    metrics: dict[str, Any],
    fin: float,
    wall: float,
) -> dict[str, Any]:
    """The keys every path-following summary has (the usual keys of ``auvtrack simulate`` that apply)."""
    path_error = ts["path_error"]
    return dict(
        variant=controller,
        controller=controller,
        plant=resolve_plant(FULL, sc.vehicle)[0].name,  # the vehicle's registered full plant
        scenario=sc.name,
        status="ok",
        message="",
        vehicle=sc.vehicle.name,
        t_end_s=float(ts["t"][-1]),
        duration_s=sc.duration,
        dt_s=float(ts["t"][1] - ts["t"][0]),
        final_position_error_m=float(path_error[-1]),  # distance to the given path (no timed reference)
        max_position_error_m=float(np.max(path_error)),
        rudder_saturated_fraction=float(np.mean(np.abs(ts["delta_r"]) >= fin * (1.0 - 1e-12))),
        stern_saturated_fraction=float(np.mean(np.abs(ts["delta_s"]) >= fin * (1.0 - 1e-12))),
        fin_limit_deg=math.degrees(fin),
        **metrics,
        current={"seed": sc.seed, "kinematics": sc.kinematics},
        wall_time_s=wall,
    )


def _run_tracker(sc: PathFollowingScenario, controller: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """``constrained`` or ``nmpc`` on the scenario's smooth path (module docstring)."""
    if controller == "nmpc":
        from .path_following_nmpc import run_nmpc_path

        ts, f = run_nmpc_path(sc)
    else:
        from .path_following_tracker import run_tracker

        ts, f = run_tracker(sc, "constrained")
    metrics = path_error_statistics(ts, f["end"])
    summary = _summary(sc, controller, ts, metrics, f["fin"], f["wall"])
    summary.update(
        status=f["status"],
        message=f["message"],
        reference="smooth waypoint path (TurnedWaypointPath), constant speed",
        final_reference_error_m=f["final_reference_error_m"],
        tracker=f["tracker"],
    )
    if controller == "nmpc":
        summary.update(
            time_per_step_s=f["time_per_step_s"],
            cpu_time_per_step_s=f["cpu_time_per_step_s"],
            time_per_step_note=(
                "wall clock of each NMPC call (one real-time iteration) in the closed loop; the first, "
                "cold-start call apart (its time is 'first'); cpu_time_per_step_s: process CPU time"
            ),
            real_time_factor=f["real_time_factor"],
            qp_failures=f["qp_failures"],
            max_fin_cmd_rate_deg_s=f["max_fin_cmd_rate_deg_s"],
            nmpc=f["nmpc"],
        )
        return ts, summary
    step = f["wall"] / f["steps"]
    summary.update(
        time_per_step_s={"median": step, "p99": step},
        time_per_step_note=(
            "the REMUS closed loop is one compiled kernel: wall time of the whole loop (law + RK4 plant) "
            "over its steps, after a warm-up call; a mean, not a per-step distribution (median = p99 = mean)"
        ),
    )
    return ts, summary
