"""auvtrack: 3-D trajectory planning and nonlinear tracking control of underactuated AUVs.

Importing auvtrack is light: matplotlib, plotly and dask are imported only where used.
"""

from ._version import __version__
from .errors import AuvtrackError, ConfigError, ControlError, PlanningError, SimulationError

__all__ = [
    "__version__",
    "AuvtrackError", "ConfigError", "ControlError", "PlanningError", "SimulationError",
]
