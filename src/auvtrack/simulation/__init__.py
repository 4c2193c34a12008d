"""The simulator: RK4 with zero-order hold, batches, numba kernels (in ``_kernels``).

One entry point, ``simulate()`` (and ``simulate_batch()`` for many runs), configured by the option
objects of ``options`` (``Plant``, ``Actuators``, ``Guards``, ``Output``); plants and closed-loop
kinds are looked up in the registries of ``plants``.
"""

from .batch import BatchResult, simulate_batch
from .options import Actuators, Guards, Output, Plant
from .plants import register_plant, registered_plants
from .result import SimulationResult, Status
from .simulate import integrate_adaptive, sample_reference, simulate

__all__ = [
    "simulate",
    "simulate_batch",
    "Plant",
    "Actuators",
    "Guards",
    "Output",
    "register_plant",
    "registered_plants",
    "BatchResult",
    "integrate_adaptive",
    "sample_reference",
    "SimulationResult",
    "Status",
]
