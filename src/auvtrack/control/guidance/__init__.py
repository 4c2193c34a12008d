"""Path-following guidance laws (3-D adaptive line of sight) and LOS observers."""

from .alos3d import (
    Alos3dGuidanceParams,
    WaypointPath,
    alos3d_guidance,
    alos_adaptation,
    alos_projection,
    check_waypoints,
    path_angles,
    path_errors,
    segment_end,
)
from .los_observer import los_observer, los_observer_time_constant

__all__ = [
    "Alos3dGuidanceParams",
    "WaypointPath",
    "alos3d_guidance",
    "alos_adaptation",
    "alos_projection",
    "check_waypoints",
    "path_angles",
    "path_errors",
    "segment_end",
    "los_observer",
    "los_observer_time_constant",
]
