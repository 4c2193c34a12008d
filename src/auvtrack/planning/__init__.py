"""Trajectory planning: curves, timing laws and the planner -> ``Reference`` (Sec. III.A).

See ``docs/planning.md`` for the theory, the (56) comparison and the scenario file format.
"""

from ._curves import Curve, Helix, Path, Sinusoid, StraightLine, TimedPath, WaypointSpline
from ._planner import FULL_RESIDUAL_EQUATIONS, MODES, PLANTS, RESIDUAL_EQUATIONS, PlanReport, Reference, plan
from ._retime import ArcLengthSpeed, Envelope, RetimeOptions, RetimeReport, retime
from ._retime import plan_scenario as plan_retimed
from ._scenario import (
    CURVE_KINDS,
    TIMING_KINDS,
    Scenario,
    builtin_scenario,
    builtin_scenarios,
    load_scenario,
    scenario_from_dict,
)
from ._timing import ConstantSpeed, SpeedProfile, TimingLaw
from ._waypoint_path import TurnedWaypointPath, polyline_distance

__all__ = [
    "Curve",
    "Path",
    "Helix",
    "Sinusoid",
    "StraightLine",
    "WaypointSpline",
    "TurnedWaypointPath",
    "polyline_distance",
    "TimedPath",
    "TimingLaw",
    "ConstantSpeed",
    "SpeedProfile",
    "MODES",
    "RESIDUAL_EQUATIONS",
    "FULL_RESIDUAL_EQUATIONS",
    "PLANTS",
    "PlanReport",
    "Reference",
    "plan",
    "plan_retimed",
    "retime",
    "RetimeOptions",
    "RetimeReport",
    "Envelope",
    "ArcLengthSpeed",
    "Scenario",
    "load_scenario",
    "scenario_from_dict",
    "builtin_scenario",
    "builtin_scenarios",
    "CURVE_KINDS",
    "TIMING_KINDS",
]
