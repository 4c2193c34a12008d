"""Exception hierarchy of auvtrack.

Every error a user can cause derives from ``AuvtrackError`` and also from
the matching builtin, so ``except ValueError`` keeps working.  Messages state
the value, the limit and the fix.  The CLI prints ``auvtrack: error: <msg>``
as one line and exits with code 2.
"""

from __future__ import annotations

__all__ = [
    "AuvtrackError",
    "ConfigError",
    "PlanningError",
    "ControlError",
    "SimulationError",
]


class AuvtrackError(Exception):
    """Root of all auvtrack errors."""


class ConfigError(AuvtrackError, ValueError):
    """A configuration or data file (or argument) is malformed or non-physical."""


class PlanningError(AuvtrackError, ValueError):
    """A curve or timing law cannot be turned into a feasible 6-DOF reference."""


class ControlError(AuvtrackError, ArithmeticError):
    """The control law cannot be evaluated (e.g. surge speed near zero, theta near 90 deg)."""


class SimulationError(AuvtrackError, RuntimeError):
    """A simulation stopped early.  ``partial_result`` holds what was computed."""

    def __init__(self, message: str, partial_result=None):
        super().__init__(message)
        self.partial_result = partial_result
