"""The simulator: RK4 with zero-order hold, batches, numba kernels (in ``_kernels``)."""

from .batch import BatchResult, simulate_batch
from .result import SimulationResult, Status
from .simulate import integrate_adaptive, sample_reference, simulate

__all__ = [
    "simulate",
    "simulate_batch",
    "BatchResult",
    "integrate_adaptive",
    "sample_reference",
    "SimulationResult",
    "Status",
]
