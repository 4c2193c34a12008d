"""A trajectory tracker (``constrained``) on a path-following scenario: the waypoints as a smooth path.

Issue #14: ``constrained`` flies the ALOS demo's waypoints "as a smooth path through them (straight
legs joined by turns the vehicle can fly) with a timing law", in the same currents and actuator
limits.  The scenario's ``[tracker]`` table gives the path
(:class:`auvtrack.planning.TurnedWaypointPath`: ``turn_radius_m``, ``transition_length_m``,
``vertical_blend_m``), the constant path speed ``speed_m_s`` and the design model the reference is
planned on (``design_vehicle``, model (6); the controller is built on it with the +10 % coefficient
errors of Sec. IV, as ``auvtrack.analysis.remus_runs`` does).  The plant is the REMUS 100 full model
(``auvtrack.simulation.remus_plant.simulate_fossen``, its own fin and shaft limits) in the scenario's
MSS current, sampled every scenario step with the same seeded draws as the ``alos3d`` run.  The
vehicle starts in the scenario's initial state (the ``alos3d`` start: u = 1 m/s at the first
waypoint), while the reference starts there at ``speed_m_s``.

Errors to the smooth path: the distance to its nearest point, and ``y_e``, ``z_e``: the components
of the offset along the path's horizontal normal (starboard) and the normal ``T x n_h`` (down for a
level path), the frame of ``alos3d``'s errors.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import TableReader
from ..errors import ConfigError
from ..models.paper import STATE_LABELS
from ..models.remus100 import remus100_params, remus100_thrust
from ..planning import ConstantSpeed, TurnedWaypointPath, plan, polyline_distance
from ..simulation.path_following import mss_current_samples
from ..simulation.path_following_scenario import PathFollowingScenario

__all__ = [
    "TrackerSettings",
    "mss_current_ned",
    "run_tracker",
    "smooth_path_errors",
    "tracker_reference",
    "tracker_settings",
    "tracker_timeseries",
]


@dataclass(frozen=True)
class TrackerSettings:
    """The ``[tracker]`` table of a path-following scenario (SI)."""

    design_vehicle: str
    turn_radius_m: float
    transition_length_m: float
    vertical_blend_m: float
    speed_m_s: float
    dt_s: float


def tracker_settings(sc: PathFollowingScenario) -> TrackerSettings:
    """Read the scenario's ``[tracker]`` table strictly; ConfigError when it is missing or wrong."""
    if sc.tracker is None:
        raise ConfigError(
            f"scenario {sc.name!r} has no [tracker] table: a trajectory tracker needs the smooth path's "
            "turn_radius_m, transition_length_m, vertical_blend_m, speed_m_s (see examples/remus-alos3d.toml)"
        )
    t = TableReader(sc.tracker, f"scenario {sc.name!r} [tracker]")
    out = TrackerSettings(
        design_vehicle=t.str("design_vehicle"),
        turn_radius_m=t.float("turn_radius_m", positive=True, unit="m"),
        transition_length_m=t.float("transition_length_m", positive=True, unit="m"),
        vertical_blend_m=t.float("vertical_blend_m", positive=True, unit="m"),
        speed_m_s=t.float("speed_m_s", positive=True, unit="m/s"),
        dt_s=t.float("dt_s", positive=True, unit="s"),
    )
    t.str("source", "")
    t.finish()
    return out


def mss_current_ned(sc: PathFollowingScenario, n: int) -> np.ndarray:
    """(n, 3) NED current at the scenario's samples t_i = i h, the draws of ``alos3d``'s run (same seed;
    :func:`auvtrack.simulation.path_following.mss_current_samples`, the one loop over the draws)."""
    Vc, beta = mss_current_samples(sc.current, sc.time_step, n, sc.seed)
    return np.array([(v * math.cos(b), v * math.sin(b), sc.current.vertical) for v, b in zip(Vc, beta)]).reshape(n, 3)


def smooth_path_errors(path: TurnedWaypointPath, p: np.ndarray) -> tuple[np.ndarray, ...]:
    """(s, distance, y_e, z_e) of the (N, 3) positions ``p`` relative to the smooth path (module docstring)."""
    s, d = path.nearest(p)
    der = path.path_derivatives(s)
    e = p - der[0]
    T = der[1]
    nh = np.column_stack([-T[:, 1], T[:, 0], np.zeros(len(T))])
    nh /= np.linalg.norm(nh, axis=1)[:, None]
    nv = np.cross(T, nh)
    return s, d, np.einsum("ij,ij->i", e, nh), np.einsum("ij,ij->i", e, nv)


def tracker_reference(
    sc: PathFollowingScenario, extra_s: float = 0.0
) -> tuple[TrackerSettings, TurnedWaypointPath, Any]:
    """The scenario's smooth path and the reference planned on it (consistent mode, the ``[tracker]``
    design model, constant speed) over ``duration + extra_s`` seconds (a predictive controller needs
    the reference beyond the run's end)."""
    cfg = tracker_settings(sc)
    path = TurnedWaypointPath(
        sc.path.points,
        turn_radius_m=cfg.turn_radius_m,
        transition_length_m=cfg.transition_length_m,
        vertical_blend_m=cfg.vertical_blend_m,
    )
    from ..vehicles import load_environment, load_vehicle

    dv = load_vehicle(cfg.design_vehicle)
    ref = plan(
        path,
        mode="consistent",
        duration=sc.duration + extra_s,
        dt=cfg.dt_s,
        vehicle=dv,
        environment=load_environment(dv.default_environment),
        timing=ConstantSpeed(speed_m_s=cfg.speed_m_s),
        fin_limit_rad=float(sc.vehicle.max_fin_rad),
    )
    return cfg, path, ref


def tracker_timeseries(
    sc: PathFollowingScenario,
    path: TurnedWaypointPath,
    t: np.ndarray,
    X: np.ndarray,
    U: np.ndarray,
    U_cmd: np.ndarray,
    R: np.ndarray,
    current: np.ndarray,
    V3: np.ndarray,
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The time series of a tracker run (states, reference, commands, errors to the smooth path and to
    the polyline, current) and the arc length s of each sample's nearest path point."""
    m = len(t)
    s, dist, ye, ze = smooth_path_errors(path, X[:, 6:9])
    wp_s = path.waypoint_arc_lengths_m()
    ts: dict[str, np.ndarray] = {"t": np.asarray(t)}
    for i, name in enumerate(STATE_LABELS):
        ts[name] = X[:, i]
        ts[f"{name}_ref"] = R[:m, i]
    pp = remus100_params(sc.vehicle)
    thrust = remus100_thrust(U[:, 2], X, pp)
    ts.update(
        T=thrust,
        delta_r=U[:, 0],
        delta_s=U[:, 1],
        delta_b=np.zeros(m),
        delta_r_cmd=U_cmd[:, 0],
        delta_s_cmd=U_cmd[:, 1],
        V3=V3,
        y_e=ye,
        z_e=ze,
        path_error=dist,
        polyline_error=polyline_distance(X[:, 6:9], sc.path.points),
        shaft_rpm=U[:, 2],
        alpha_c_hat=np.full(m, math.nan),  # no crab-angle estimates in a tracker
        beta_c_hat=np.full(m, math.nan),
        waypoint_index=np.searchsorted(wp_s, s, side="right") - 1.0,  # waypoints passed along the path
        current_speed=np.hypot(current[:m, 0], current[:m, 1]),
        current_direction=np.arctan2(current[:m, 1], current[:m, 0]),
    )
    return ts, s


def run_tracker(sc: PathFollowingScenario, controller: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Fly ``controller`` (``constrained``) on the scenario's smooth path; (time series, run facts)."""
    from ..simulation.remus_plant import simulate_fossen
    from ..vehicles import load_environment, load_vehicle
    from .remus_runs import remus_controller

    cfg, path, ref = tracker_reference(sc)
    dv = load_vehicle(cfg.design_vehicle)
    de = load_environment(dv.default_environment)
    fin = float(sc.vehicle.max_fin_rad)
    n = int(round(sc.duration / cfg.dt_s))
    cur_h = mss_current_ned(sc, int(round(sc.duration / sc.time_step)) + 1)
    idx = np.minimum((np.arange(n + 1) * cfg.dt_s / sc.time_step + 1e-9).astype(int), len(cur_h) - 1)
    current = cur_h[idx]
    ctrl = remus_controller(controller, dv, de, sc.vehicle)
    kw = dict(dt=cfg.dt_s, vehicle=sc.vehicle, controller=ctrl, reference=ref)
    simulate_fossen(sc.initial_state, duration=cfg.dt_s * 10, current_ned=current[:11], **kw)  # compile/load
    wall = time.perf_counter()
    res = simulate_fossen(sc.initial_state, duration=sc.duration, current_ned=current, **kw)
    wall = time.perf_counter() - wall
    X, U, R = np.asarray(res.x), np.asarray(res.u), np.asarray(res.reference)
    m = len(res.t)
    ts, s = tracker_timeseries(
        sc, path, np.asarray(res.t), X, U, np.asarray(res.u_cmd), R, current, np.asarray(res.lyapunov)
    )
    at_end = np.flatnonzero(s >= path.length_m - 1e-6)
    facts = dict(
        status=res.status.value,
        message=res.message,
        wall=wall,
        steps=max(int(res.stats["steps"]), 1),
        end=int(at_end[0]) if at_end.size else m,
        dt=cfg.dt_s,
        fin=fin,
        path=path,
        final_reference_error_m=float(np.linalg.norm(X[-1, 6:9] - R[m - 1, 6:9])),
        tracker=dict(cfg.__dict__, path_length_m=path.length_m, waypoint_offsets_m=path.waypoint_offsets_m().tolist()),
    )
    return ts, facts
