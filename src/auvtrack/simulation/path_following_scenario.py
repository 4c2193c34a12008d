"""Path-following scenario files (``examples/remus-alos3d.toml``): strict loader and runner.

A scenario names the vehicle (a Fossen matrix-form vehicle, ``vehicles/data``), the plant
(``remus100``), the waypoints, the initial state, the ocean current of MSS SIMremus100.m, the step and
duration, and the controller's parameter file (``alos3d``: ``control/data/<name>.toml`` or a path).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import TableReader, read_toml
from ..control.alos3d_controller import Alos3dConfig, alos3d_config_from_dict, load_alos3d_config
from ..control.guidance import WaypointPath, check_waypoints
from ..errors import ConfigError
from ..models.remus100 import remus100_params
from ..vehicles.fossen_matrix import FossenMatrixVehicle, load_fossen_matrix_vehicle
from .path_following import MssCurrentParams, PathFollowingRun, run_alos3d_remus

__all__ = ["PathFollowingScenario", "load_path_following_scenario", "run_path_following_scenario"]


@dataclass(frozen=True)
class PathFollowingScenario:
    """A loaded path-following scenario (SI, rad)."""

    name: str
    description: str
    source: str
    vehicle: FossenMatrixVehicle
    path: WaypointPath
    initial_state: np.ndarray  # (12,) Euler-angle state
    initial_shaft_rpm: float
    current: MssCurrentParams
    seed: int
    time_step: float
    duration: float
    kinematics: str
    controller: Alos3dConfig
    tracker: dict | None = None  # raw [tracker] table: the smooth path for trajectory trackers (issue #14)


def _initial_state(t: TableReader, points: np.ndarray) -> tuple[np.ndarray, float]:
    x0 = np.zeros(12)
    x0[0] = t.float("surge_m_s", unit="m/s")
    x0[6:9] = t.vector("position_m", 3, unit="m")
    x0[9] = math.radians(t.float("roll_deg", lo=-90.0, hi=90.0, unit="deg"))
    x0[10] = math.radians(t.float("pitch_deg", lo=-80.0, hi=80.0, unit="deg"))
    if t.bool("heading_along_first_leg"):
        if t.has("yaw_deg"):
            raise ConfigError(f"{t.where}: give either yaw_deg or heading_along_first_leg = true, not both")
        x0[11] = math.atan2(points[1, 1] - points[0, 1], points[1, 0] - points[0, 0])
    else:
        x0[11] = math.radians(t.float("yaw_deg", unit="deg"))
    shaft = t.float("shaft_rpm", nonnegative=True, unit="rpm")
    t.str("source", "")
    t.finish()
    return x0, shaft


def _current(t: TableReader) -> tuple[MssCurrentParams, int]:
    c = MssCurrentParams(
        speed=t.float("speed_m_s", nonnegative=True),
        direction=math.radians(t.float("direction_deg")),
        vertical=t.float("vertical_m_s"),
        speed_change_time=t.float("speed_change_time_s", nonnegative=True),
        speed_final=t.float("speed_final_m_s", nonnegative=True),
        speed_filter=t.float("speed_filter_rad_s", positive=True),
        direction_change_time=t.float("direction_change_time_s", nonnegative=True),
        direction_final=math.radians(t.float("direction_final_deg")),
        direction_filter=t.float("direction_filter_rad_s", positive=True),
        direction_noise=t.float("direction_noise_rad", nonnegative=True),
        speed_noise=t.float("speed_noise_m_s", nonnegative=True),
    )
    seed = t.int("seed", lo=0)
    t.str("source", "")
    t.finish()
    return c, seed


def _controller(tc: TableReader, path: Path) -> Alos3dConfig:
    """``[controller]``: kind, then either ``parameters`` (a shipped name or a path relative to the
    scenario) or the parameter tables inline (``[controller.guidance]``, ``.heading``, ``.pitch``,
    ``.actuators``, the format of ``control/data/alos3d_remus100.toml``)."""
    tc.str("kind", choices=("alos3d",))
    if tc.has("parameters"):
        ref = tc.str("parameters")
        tc.finish()
        return load_alos3d_config(None if ref == "alos3d_remus100" else path.parent / ref)
    tables = {k: tc.raw(k) for k in ("guidance", "heading", "pitch", "actuators")}
    tc.finish()
    return alos3d_config_from_dict(tables, f"{path} [controller]")


def load_path_following_scenario(path: str | Path) -> PathFollowingScenario:
    """Read a path-following scenario TOML file; every problem is a :class:`ConfigError`."""
    top = TableReader(read_toml(path), str(path))
    sc = top.table("scenario")
    name, description = sc.str("name"), sc.str("description", "")
    source = sc.str("source", "")
    vehicle = load_fossen_matrix_vehicle(sc.str("vehicle"))
    sc.str("plant", choices=("remus100",))
    sc.finish()
    tp = top.table("path")
    raw = tp.raw("waypoints_m")
    if not isinstance(raw, list) or not all(
        isinstance(w, list) and len(w) == 3 and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in w)
        for w in raw
    ):
        raise ConfigError(f"{tp.where}: waypoints_m must be a list of [x, y, z] number triples in m")
    tp.str("source", "")
    tp.finish()
    config = _controller(top.table("controller"), Path(path))
    points = check_waypoints(np.array(raw, dtype=float), config.switch_radius_m)
    x0, shaft = _initial_state(top.table("initial_state"), points.points)
    current, seed = _current(top.table("current"))
    ts = top.table("simulation")
    dt, duration = ts.float("dt_s", positive=True, unit="s"), ts.float("duration_s", positive=True, unit="s")
    kinematics = ts.str("kinematics", choices=("euler", "quaternion"))
    ts.finish()
    tracker = dict(top.raw("tracker")) if top.has("tracker") else None  # read by analysis.path_following_tracker
    top.finish()
    if duration < dt:
        raise ConfigError(f"{path}: duration_s ({duration}) must be at least dt_s ({dt})")
    return PathFollowingScenario(
        name=name,
        description=description,
        source=source,
        vehicle=vehicle,
        path=points,
        initial_state=x0,
        initial_shaft_rpm=shaft,
        current=current,
        seed=seed,
        time_step=dt,
        duration=duration,
        kinematics=kinematics,
        controller=config,
        tracker=tracker,
    )


def run_path_following_scenario(
    s: PathFollowingScenario, *, noise: np.ndarray | None = None, kinematics: str | None = None
) -> PathFollowingRun:
    """Run a loaded scenario (``noise`` replaces the seeded random walk, ``kinematics`` the file's choice)."""
    return run_alos3d_remus(
        initial_state=s.initial_state,
        waypoints=s.path.points,
        controller=s.controller.kernel_params(),
        initial_shaft_rpm=s.initial_shaft_rpm,
        plant=remus100_params(s.vehicle),
        current=s.current,
        time_step=s.time_step,
        duration=s.duration,
        seed=None if noise is not None else s.seed,
        noise=noise,
        kinematics=kinematics or s.kinematics,
    )
