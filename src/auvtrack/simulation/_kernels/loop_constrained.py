"""Closed loop of the full NPS AUV II plant with the actuator-aware law ``constrained``.

The law (``control/constrained_kernel.py``, single-source ``register_jitable`` functions) returns
the five actuator commands itself (fins and shaft speed, already inside their ranges), so this
loop only samples it (zero-order hold), steps the plant (RK4, ``loop_full``) and checks the run
status.  Its uncompiled twin is the same loop body run as Python (``simulation.full``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ...control.constrained_kernel import constrained_control
from .batch_full_steps import rk4_step_full_current
from .loop import N_RUN_STATS, ST_NONFINITE, ST_OK, ST_SURGE, check_and_record, rk4_buffers

__all__ = ["closed_loop_full_constrained", "constrained_sample"]


@register_jitable(inline="always")
def constrained_sample(x, ref_k, ref_dot_k, s, md, pr, g, dt, limits, stats, ui, dem_k):
    """One sample of the loop: run-status checks (``check_and_record``; ``limits = (pitch_limit,
    min_surge, diverge_m)``), then the law ``constrained``: its five commands into ``ui``, its four
    demands into ``dem_k``.  Returns (status, sampled, controller state): ``sampled`` when the law ran
    and returned commands (``status`` then ST_OK, or ST_NONFINITE for a non-finite command).  The one
    body of ``closed_loop_full_constrained`` and ``replay_constrained.replay_loop`` (inlined: no call)."""
    pitch_limit, min_surge, diverge_m = limits
    status = check_and_record(x, ref_k, pitch_limit, min_surge, diverge_m, stats)
    sampled = False
    if status == ST_OK:
        ok, cmd, dem, s = constrained_control(x[:12], ref_k, ref_dot_k, s, md, pr, g, dt)
        if not ok:
            status = ST_SURGE
        else:
            sampled = True
            for i in range(5):
                ui[i] = cmd[i]
                if not math.isfinite(cmd[i]):
                    status = ST_NONFINITE
            for i in range(4):
                dem_k[i] = dem[i]
    return status, sampled, s


@njit(cache=True)
def closed_loop_full_constrained(
    x0,
    ref,
    ref_dot,
    P,
    md,
    pr,
    g,
    s0,
    dt,
    n_steps,
    pitch_limit,
    min_surge,
    diverge_m,
    out_x,
    out_ui,
    out_ucmd,
    stats,
    current=None,
):
    """out_x (n+1, 17); out_ui (n+1, 5) commands sent to the plant; out_ucmd (n+1, 4) the law's
    unlimited demands [T, delta_r, delta_s, delta_b].  Returns (status, k_last, model_status, stage,
    controller state after the last sample) with the first four as ``loop_full.closed_loop_full``;
    stats[0] max position error, stats[1:3] unused (0).  ``current``: the
    NED current on the grid (``loop_full.closed_loop_full``; None: the constant current of ``P``)."""
    k1, k2, k3, k4, xt, xb = rk4_buffers(17)
    xa = x0.copy()
    ui = np.zeros(5)
    s = s0
    for i in range(N_RUN_STATS):
        stats[i] = 0.0
    model_status = 0
    stage = 0
    k = 0
    while True:
        status, _, s = constrained_sample(
            xa, ref[k], ref_dot[k], s, md, pr, g, dt, (pitch_limit, min_surge, diverge_m), stats, ui, out_ucmd[k]
        )
        out_x[k, :] = xa
        if status == ST_OK:
            out_ui[k, :] = ui
        if status != ST_OK or k == n_steps:
            break
        model_status, stage = rk4_step_full_current(xa, ui, P, current, k, dt, k1, k2, k3, k4, xt, xb)
        if model_status != 0:
            status = ST_NONFINITE
            break
        xa, xb = xb, xa
        k += 1
    return status, k, model_status, stage, s
