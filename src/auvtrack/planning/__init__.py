"""Trajectory planning: curves, timing laws and the planner -> :class:`Reference` (Sec. III.A).

See ``docs/planning.md`` for the theory, the (56) comparison and the scenario file format.
"""

from ._curves import Curve, Helix, Path, Sinusoid, StraightLine, TimedPath, WaypointSpline
from ._planner import MODES, RESIDUAL_EQUATIONS, PlanReport, Reference, plan
from ._timing import ConstantSpeed, SpeedProfile, TimingLaw

__all__ = [
    "Curve", "Path", "Helix", "Sinusoid", "StraightLine", "WaypointSpline", "TimedPath",
    "TimingLaw", "ConstantSpeed", "SpeedProfile",
    "MODES", "RESIDUAL_EQUATIONS", "PlanReport", "Reference", "plan",
]
