"""Public entry of the replay kernel of ``constrained`` (``_kernels/replay_constrained.py``): the full-plant loop
with the controller state stored on every sample, used by ``analysis.constrained_replay``."""

from __future__ import annotations

from ._kernels.loop import ST_OK
from ._kernels.replay_constrained import replay_loop

__all__ = ["ST_OK", "replay_loop"]
