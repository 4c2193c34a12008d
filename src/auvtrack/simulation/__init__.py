"""The simulator: RK4 with zero-order hold, batches, numba kernels (in ``_kernels``)."""

from .result import SimulationResult, Status
from .simulate import integrate_adaptive, sample_reference, simulate

__all__ = ["simulate", "integrate_adaptive", "sample_reference", "SimulationResult", "Status"]
