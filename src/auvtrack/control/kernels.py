"""The control laws compiled on their own (``njit(cache=True)`` of the single sources), for tools and tests.

The simulation loops do not use these: they compile the sources in through
``auvtrack.control.laws.control_step()``.
"""

from __future__ import annotations

from numba import njit

from .backstepping_law import backstepping_control
from .pid_los_law import pid_los_control

__all__ = ["backstepping_kernel", "pid_los_kernel"]

backstepping_kernel = njit(cache=True)(backstepping_control)
pid_los_kernel = njit(cache=True)(pid_los_control)
