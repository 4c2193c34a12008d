"""auvtrack: 3-D trajectory planning and nonlinear tracking control of underactuated AUVs.

The main jobs in a few lines::

    import auvtrack
    ref = auvtrack.plan(auvtrack.planning.builtin_scenario("paper-helix").curve, duration=300.0, dt=0.01)
    ctrl = auvtrack.control.BacksteppingController(variant="corrected")
    res = auvtrack.simulate(ref.state[0], duration=300.0, controller=ctrl, reference=ref)
    res.to_dataframe(); res.plot()

Importing auvtrack is light: subpackages (and numba, matplotlib, plotly, dask) load on first use.
"""

from __future__ import annotations

import importlib

from ._version import __version__
from .errors import AuvtrackError, ConfigError, ControlError, PlanningError, SimulationError

__all__ = [
    "__version__",
    "AuvtrackError",
    "ConfigError",
    "ControlError",
    "PlanningError",
    "SimulationError",
    "plan",
    "simulate",
    "simulate_batch",
    "Plant",
    "Actuators",
    "Guards",
    "Output",
    "vehicles",
    "models",
    "planning",
    "control",
    "simulation",
    "analysis",
    "campaign",
]

_SUBPACKAGES = {"vehicles", "models", "planning", "control", "simulation", "analysis", "campaign", "presentation"}
_FUNCTIONS = {
    "plan": "planning",
    "simulate": "simulation",
    "simulate_batch": "simulation",
    "Plant": "simulation",
    "Actuators": "simulation",
    "Guards": "simulation",
    "Output": "simulation",
}


def __getattr__(name: str):
    if name in _SUBPACKAGES:
        return importlib.import_module(f".{name}", __name__)
    if name in _FUNCTIONS:
        return getattr(importlib.import_module(f".{_FUNCTIONS[name]}", __name__), name)
    raise AttributeError(f"module 'auvtrack' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | _SUBPACKAGES | set(_FUNCTIONS))
