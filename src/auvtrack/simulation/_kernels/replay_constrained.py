"""The loop of ``closed_loop_full_constrained`` (``loop_constrained.py``, the same per-sample body
``constrained_sample``) with the controller state stored on every sample: the kernel of
``analysis.constrained_replay`` (issue #13, docs/controller.md 10.7).  Its equality with the campaign's
batch kernel is tested (tests/unit/test_constrained_replay.py)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from .batch_full_steps import rk4_step_full_current
from .loop import N_RUN_STATS, ST_NONFINITE, ST_OK, rk4_buffers
from .loop_constrained import constrained_sample

__all__ = ["replay_loop"]


@njit(cache=True)
def _state_row(s: Any, out: Any) -> None:
    out[0], out[1], out[2], out[3], out[4], out[5] = s.sx, s.sy, s.sz, s.s_n, s.s_e, s.xi_x
    out[6], out[7], out[8], out[9], out[10], out[11] = s.xi_u, s.uc, s.uc_d, s.qc, s.qc_d, s.rc
    out[12], out[13], out[14], out[15], out[16] = s.rc_d, s.n_prev, s.dr_prev, s.ds_prev, s.started


@njit(cache=True)
def replay_loop(x0, ref, ref_dot, P, md, pr, g, s0, dt, n_steps, limits, current, out_x, out_ui, out_dem, out_s):
    """The loop of ``closed_loop_full_constrained`` with the controller state stored (row k: after sample k)."""
    k1, k2, k3, k4, xt, xb = rk4_buffers(17)
    xa = x0.copy()
    ui = np.zeros(5)
    stats = np.zeros(N_RUN_STATS)
    s = s0
    k = 0
    while True:
        lim = (limits[0], limits[1], limits[2])
        status, sampled, s = constrained_sample(xa, ref[k], ref_dot[k], s, md, pr, g, dt, lim, stats, ui, out_dem[k])
        if sampled:
            out_ui[k, :] = ui
            _state_row(s, out_s[k])
        out_x[k, :] = xa
        if status != ST_OK or k == n_steps:
            break
        model_status, _ = rk4_step_full_current(xa, ui, P, current, k, dt, k1, k2, k3, k4, xt, xb)
        if model_status != 0:
            status = ST_NONFINITE
            break
        xa, xb = xb, xa
        k += 1
    return status, k
