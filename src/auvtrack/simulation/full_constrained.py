"""Full-plant closed loop with a law that commands the actuators itself (loop kind ``constrained``).

Registered as the ``constrained`` loop of plant ``npsauv`` (``npsauv_plant.py``); a controller selects it
with ``loop_kind = "constrained"`` (``auvtrack.control.ConstrainedController``).  ``backend="numba"``
runs the compiled loop ``_kernels.loop_constrained.closed_loop_full_constrained``; ``backend="numpy"``
runs the *same source* uncompiled (its ``py_func``, with the law's ``register_jitable`` functions as
plain Python).  ``rk4_step_full_first_status`` (the plant's RK4 step of ``_kernels.loop_full``) is
re-exported for the linearisation in :mod:`auvtrack.analysis.constrained_linear`, so that no private
module is imported across packages.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ConfigError
from ._common import sample_reference
from ._kernels.loop_full import rk4_step_full_first_status
from .full import sent_command_stats
from .plants import LoopRun, RunSetup
from .result import Status

__all__ = ["constrained_loop", "rk4_step_full_first_status"]


def constrained_loop(s: RunSetup, controller: Any, reference: Any) -> LoopRun:
    """Fill the state, the five plant commands and the law's demands; ``stats`` with the controller's end state."""
    from ._kernels.loop import N_RUN_STATS
    from ._kernels.loop_constrained import closed_loop_full_constrained

    if s.actuators.given:
        raise ConfigError(
            f"the constrained law commands the actuators itself; Actuators({', '.join(s.actuators.given)}) "
            "does not apply (leave actuators=None; its limits are the plant vehicle's)"
        )
    n, g = s.n, s.guards
    ref, ref_dot = sample_reference(reference, s.t)
    X = np.full((n + 1, 17), np.nan)
    UI = np.full((n + 1, 5), np.nan)
    u_cmd = np.full((n + 1, 4), np.nan)
    loop = closed_loop_full_constrained if s.backend == "numba" else closed_loop_full_constrained.py_func
    st = np.zeros(N_RUN_STATS)
    s0 = controller.initial_state(s.x0)
    code, last, mstat, stage, s_end = loop(
        s.x0, ref, ref_dot, s.params, controller.model, controller.propeller, controller.gains, s0,
        float(s.dt), int(n), float(g.pitch_limit_rad), float(g.min_surge_m_s), float(g.divergence_m),
        X, UI, u_cmd, st,
    )  # fmt: skip
    stats: dict[str, Any] = dict(
        max_position_error_m=float(st[0]),
        rudder_saturated_steps=0,
        stern_saturated_steps=0,
        model_status=int(mstat),
        failed_stage=int(stage),
        controller_state={k: float(v) for k, v in s_end._asdict().items()},
    )
    stats.update(sent_command_stats(UI, int(last)))
    return LoopRun(
        status=Status.from_code(int(code)),
        last=int(last),
        x=X,
        u_cmd=u_cmd,
        lyapunov=np.full(n + 1, np.nan),
        reference=ref,
        stats=stats,
    )
