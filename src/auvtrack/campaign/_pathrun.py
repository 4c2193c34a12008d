"""Campaigns on a path-following scenario (``examples/remus-alos3d.toml``): every controller per run.

A spec whose ``[scenario] trajectory`` is a path-following scenario file (a ``[path]`` of waypoints;
``analysis.path_following_run.is_path_following_scenario``) is flown one run at a time, each controller
through the baselines' own public run functions (issue #14: trackers and path followers side by side,
judged by path error):

* ``alos3d``: ``simulation.path_following_scenario.run_path_following_scenario`` (ALOS guidance on the
  waypoint polyline; its compute time per step from ``simulation.path_following_timing.time_alos3d_steps``);
* ``constrained``, ``corrected``, ``pid-los``: ``analysis.path_following_tracker.run_tracker`` (the smooth
  path of the scenario's ``[tracker]`` table, the law built on its design model with the +10 %
  coefficient errors of Sec. IV);
* ``nmpc``: ``analysis.path_following_nmpc.run_nmpc_path`` (the same smooth path; CasADi).

Path errors: ``analysis.path_following_run.path_following_metrics`` (after the first waypoint switch, to
the path each controller was given -- the polyline for ``alos3d``, the smooth path for the trackers --
and to the polyline for all).  What each run samples: the initial error added to the scenario's initial
state (u, v, w, p, q, r, position, Euler angles), and the current's speed and direction (the scenario's
MSS current model held at the draw: no change times, its random walk seeded by the run's seed).  The
parameter errors are the run functions' own (+10 % on every coefficient, Sec. IV): the spec must say so.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from ..errors import AuvtrackError, ConfigError, SimulationError
from ..models.kinematics import wrap_angle
from ..models.paper import STATE_LABELS
from ..vehicles import PAPER_MODEL_COEFFICIENTS
from ._sampling import RunSample, sample_run
from ._spec import CampaignSpec, ControllerSpec

__all__ = ["PATH_METRICS", "TRACKER_KINDS", "load_path_scenario", "run_scenario", "simulate_path_runs"]

TRACKER_KINDS = ("corrected", "pid-los", "constrained")
"""Trajectory trackers a path-following campaign flies on the smooth path (``run_tracker``)."""
PATH_METRICS = (
    "rms_path_error_m",
    "max_path_error_m",
    "rms_polyline_error_m",
    "max_polyline_error_m",
    "time_per_step_median_s",
    "time_per_step_p99_s",
)
"""Columns a path-following campaign adds to every row (NaN when the run gives no statistics)."""


def load_path_scenario(spec: CampaignSpec) -> Any:
    """The spec's path-following scenario with the spec's duration."""
    from ..simulation.path_following_scenario import load_path_following_scenario

    if spec.trajectory_path is None:
        raise ConfigError(f"campaign {spec.name!r}: no path-following scenario file")
    sc = load_path_following_scenario(spec.trajectory_path)
    return dataclasses.replace(sc, duration=float(spec.duration_s))


def run_scenario(spec: CampaignSpec, sc: Any, sample: RunSample) -> Any:
    """The scenario of one run: its initial state plus the run's initial error (scaled to the vehicle with
    ``scale_to_vehicle``: positions by the vehicle length over 5.3 m, velocities by the initial speed over
    1.432 m/s), its current at the run's speed and direction, seeded by the run's seed."""
    x0 = np.asarray(sc.initial_state, dtype=float)
    scale = np.ones(12)
    if spec.initial_scale_to_vehicle:
        from ..analysis.remus_runs import PAPER_SCALE

        scale[0:3] = float(np.linalg.norm(x0[0:3])) / PAPER_SCALE[1]
        scale[6:9] = float(sc.vehicle.length) / PAPER_SCALE[0]
    speed = float(np.hypot(sample.current_ned_m_s[0], sample.current_ned_m_s[1]))
    direction = math.atan2(sample.current_ned_m_s[1], sample.current_ned_m_s[0])
    current = sc.current._replace(
        speed=speed,
        direction=direction,
        speed_final=speed,
        direction_final=direction,
        speed_change_time=math.inf,
        direction_change_time=math.inf,
    )
    return dataclasses.replace(sc, initial_state=x0 + sample.initial_error * scale, current=current, seed=sample.seed)


def _alos3d(sc: Any) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """ALOS path following on the polyline: (time series, facts) in the trackers' layout."""
    from ..analysis.path_following_run import fly_alos3d_timed, path_end_index
    from ..planning import polyline_distance

    run, step_times, wall = fly_alos3d_timed(sc)
    poly = polyline_distance(run.x[:, 6:9], sc.path.points)
    ts = dict(
        t=run.t,
        x=run.x,
        reference=np.full_like(run.x, math.nan),  # a path follower has no timed reference
        delta_r=run.u[:, 0],
        delta_s=run.u[:, 1],
        shaft_rpm=run.u[:, 2],
        path_error=poly,
        polyline_error=poly,
        y_e=run.signal("y_e"),
        z_e=run.signal("z_e"),
        waypoint_index=run.signal("waypoint_index"),
    )
    end = path_end_index(run.x[:, 6:9], sc.path.points, ts["waypoint_index"])
    bad = not np.all(np.isfinite(run.x))
    facts = dict(
        status="nonfinite" if bad else "ok",
        message="the state became non-finite" if bad else "",
        end=end,
        fin=float(sc.controller.kernel_params().fin_limit),
        time_per_step_s=dict(median=float(np.median(step_times)), p99=float(np.percentile(step_times, 99))),
        wall=wall,
    )
    return ts, facts


def _tracker(sc: Any, kind: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """A trajectory tracker (``run_tracker``) or ``nmpc`` (``run_nmpc_path``) on the smooth path."""
    if kind == "nmpc":
        from ..analysis.path_following_nmpc import run_nmpc_path

        ts, f = run_nmpc_path(sc)
    else:
        from ..analysis.path_following_tracker import run_tracker

        ts, f = run_tracker(sc, kind)
        step = f["wall"] / f["steps"]
        f = dict(f, time_per_step_s=dict(median=step, p99=step))  # one compiled loop: the mean per step
    ts = dict(ts)
    ts["x"] = np.column_stack([ts[n] for n in STATE_LABELS])
    ts["reference"] = np.column_stack([ts[f"{n}_ref"] for n in STATE_LABELS])
    return ts, f


def _metrics(spec: CampaignSpec, ts: dict[str, np.ndarray], f: dict[str, Any]) -> dict[str, Any]:
    """The campaign's metrics of one path-following run (position error = distance to the given path)."""
    from ..analysis.path_following_run import path_following_metrics

    se = spec.save_every
    d = np.asarray(ts["path_error"], dtype=float)
    x, r = np.asarray(ts["x"]), np.asarray(ts["reference"])
    eul = np.degrees(np.linalg.norm(wrap_angle(x[:, 9:12] - r[:, 9:12]), axis=1))
    n_trace = spec.n_steps // se + 1
    trace = np.full(n_trace, math.nan)
    kept = d[::se][:n_trace]
    trace[: len(kept)] = kept
    etrace = np.full(n_trace, math.nan)
    ek = eul[::se][:n_trace]
    etrace[: len(ek)] = ek
    fin = float(f["fin"])
    above = np.flatnonzero(d > spec.settle_position_m)
    settle = 0.0 if len(above) == 0 else (float(ts["t"][above[-1] + 1]) if above[-1] + 1 < len(d) else math.nan)
    out: dict[str, Any] = dict(
        final_position_error_m=float(d[-1]),
        max_position_error_m=float(np.nanmax(d)),
        final_euler_error_deg=float(eul[-1]),
        max_euler_error_deg=float(np.nanmax(eul)) if np.isfinite(eul).any() else math.nan,
        settle_time_s=settle if f["status"] == "ok" else math.nan,
        rudder_saturated_fraction=float(np.mean(np.abs(ts["delta_r"]) >= fin * (1.0 - 1e-12))),
        stern_saturated_fraction=float(np.mean(np.abs(ts["delta_s"]) >= fin * (1.0 - 1e-12))),
        end_time_s=float(ts["t"][-1]),
        max_abs_shaft_cmd_rpm=float(np.nanmax(np.abs(ts["shaft_rpm"]))),
        max_abs_fin_cmd_deg=float(np.degrees(np.nanmax(np.abs(np.column_stack([ts["delta_r"], ts["delta_s"]]))))),
        position_error_trace_m=trace.tolist(),
        euler_error_trace_deg=etrace.tolist(),
        time_per_step_median_s=float(f["time_per_step_s"]["median"]),
        time_per_step_p99_s=float(f["time_per_step_s"]["p99"]),
    )
    try:
        m = path_following_metrics(
            ts["path_error"], ts["polyline_error"], ts["y_e"], ts["z_e"], ts["waypoint_index"], f["end"]
        )
        out.update({k: float(m[k]) for k in PATH_METRICS[:4]})
    except SimulationError as exc:  # stopped before the second waypoint: no statistics after it
        out.update({k: math.nan for k in PATH_METRICS[:4]})
        out["path_metrics_note"] = str(exc)
    return out


def fly(spec: CampaignSpec, sc: Any, cs: ControllerSpec) -> tuple[str, str, dict[str, Any]]:
    """(status, message, metrics) of one controller on one run's scenario."""
    ts, f = _alos3d(sc) if cs.kind == "alos3d" else _tracker(sc, cs.kind)
    return str(f["status"]), str(f["message"]), _metrics(spec, ts, f)


def simulate_path_runs(spec: CampaignSpec, indices) -> list[dict[str, Any]]:
    """Runs ``indices`` with every controller of the spec, one run at a time: one row per (run, controller).

    A run that raises (AuvtrackError, ValueError, ArithmeticError) is stored with status ``"error"`` and
    the exception's message, as in the batch campaigns."""
    from ._run import STATUS_ERROR, _row

    base = load_path_scenario(spec)
    rows: list[dict[str, Any]] = []
    for i in indices:
        sample = sample_run(spec, int(i), len(PAPER_MODEL_COEFFICIENTS))
        sc = run_scenario(spec, base, sample)
        for cs in spec.controllers:
            try:
                status, message, m = fly(spec, sc, cs)
            except (AuvtrackError, ValueError, ArithmeticError) as exc:
                status, message, m = STATUS_ERROR, f"{type(exc).__name__}: {exc}", {}
            row = _row(spec, sample, cs, status, message, m)
            row.update({k: float(m.get(k, math.nan)) for k in PATH_METRICS})
            rows.append(row)
    return rows
