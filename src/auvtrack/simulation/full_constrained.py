"""Full-plant closed loop with a law that commands the actuators itself (``constrained``).

Called by :func:`auvtrack.simulation.full.simulate_full` when the controller has
``actuator_commands = True``.  ``backend="numba"`` runs the compiled loop
``_kernels.loop_constrained.closed_loop_full_constrained``; ``backend="numpy"`` runs the *same
source* uncompiled (its ``py_func``, with the law's ``register_jitable`` functions as plain Python).
``rk4_step_full_first_status`` (the plant's RK4 step of ``_kernels.loop_full``) is re-exported for the
linearisation in :mod:`auvtrack.analysis.constrained_linear`, so that no private module is imported
across packages.
"""

from __future__ import annotations

import numpy as np

from ._kernels.loop_full import rk4_step_full_first_status
from .result import Status

__all__ = ["run_constrained", "rk4_step_full_first_status"]


def run_constrained(
    controller, x0, ref, ref_dot, P, dt, n, pitch_limit, min_surge, divergence_m, X, UI, u_cmd, stats, backend
) -> tuple[Status, int]:
    """Fill X (n+1, 17), UI (n+1, 5), u_cmd (n+1, 4) and ``stats``; return (status, k_last)."""
    from ._kernels.loop import N_RUN_STATS
    from ._kernels.loop_constrained import closed_loop_full_constrained

    loop = closed_loop_full_constrained if backend == "numba" else closed_loop_full_constrained.py_func
    st = np.zeros(N_RUN_STATS)
    s0 = controller.initial_state(x0)
    code, last, mstat, stage, s_end = loop(
        x0,
        ref,
        ref_dot,
        P,
        controller.model,
        controller.propeller,
        controller.gains,
        s0,
        float(dt),
        int(n),
        float(pitch_limit),
        float(min_surge),
        float(divergence_m),
        X,
        UI,
        u_cmd,
        st,
    )
    stats.update(
        max_position_error_m=float(st[0]),
        rudder_saturated_steps=0,
        stern_saturated_steps=0,
        model_status=int(mstat),
        failed_stage=int(stage),
        controller_state={k: float(v) for k, v in s_end._asdict().items()},
    )
    return Status.from_code(int(code)), int(last)
