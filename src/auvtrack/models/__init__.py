"""Vehicle models as pure functions f(t, x, u, params) -> x_dot (no I/O, no state).

Each model is written once, as a plain function compiled into the simulation kernels by numba
(``numba.extending.register_jitable``) and run as Python by its numpy-facing wrapper.
"""

from ..kernel_cache import refresh_kernel_cache
from . import kinematics
from .paper import INPUT_LABELS, STATE_LABELS, PaperModel, PaperParams, paper_params, paper_rhs

__all__ = ["kinematics", "PaperModel", "PaperParams", "paper_params", "paper_rhs", "STATE_LABELS", "INPUT_LABELS"]

refresh_kernel_cache()  # kernels compile lazily: this runs before any is loaded from the numba cache
