"""Vehicle models as pure functions f(t, x, u, params) -> x_dot (no I/O, no state)."""

from . import kinematics
from .paper import INPUT_LABELS, STATE_LABELS, PaperModel, pack_paper_params, paper_rhs

__all__ = ["kinematics", "PaperModel", "pack_paper_params", "paper_rhs", "STATE_LABELS", "INPUT_LABELS"]
