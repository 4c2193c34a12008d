"""Closed-loop simulation kernels: controller sampled once per step (zero-order hold), fin
saturation and rate limit, RK4 plant step, run-status checks, optional decimated storage.

Status codes (see ``simulation.result.Status``): 0 ok, 1 diverged, 2 singular_attitude,
3 surge_too_low, 4 nonfinite.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ...control.laws import control_step
from .batch_full_steps import rk4_step_paper_current

__all__ = [
    "closed_loop_paper",
    "closed_loop_paper_batch",
    "N_RUN_STATS",
    "STAT_MAX_POS_ERR",
    "STAT_RUDDER_SAT",
    "STAT_STERN_SAT",
]

ST_OK = 0
ST_DIVERGED = 1
ST_SINGULAR = 2
ST_SURGE = 3
ST_NONFINITE = 4

# per-run statistics accumulated on every step (also when only decimated samples are stored)
STAT_MAX_POS_ERR = 0  # max |eta1 - eta1_R| [m]
STAT_RUDDER_SAT = 1  # steps with |delta_r_cmd| > limit
STAT_STERN_SAT = 2  # steps with |delta_s_cmd| > limit
N_RUN_STATS = 3


@njit(cache=True)
def _check(x, ref, pitch_limit, min_surge, diverge_m):
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return ST_NONFINITE, 0.0
    ex = x[6] - ref[6]
    ey = x[7] - ref[7]
    ez = x[8] - ref[8]
    e = math.sqrt(ex * ex + ey * ey + ez * ez)
    if e > diverge_m:
        return ST_DIVERGED, e
    if abs(x[10]) > pitch_limit:
        return ST_SINGULAR, e
    if x[0] < min_surge:
        return ST_SURGE, e
    return ST_OK, e


@njit(cache=True)
def _apply_fins(cmd, prev, fin_limit, max_step, first, out):
    """Saturate delta_r, delta_s, delta_b of ``cmd`` to +/- fin_limit and limit each change to max_step."""
    out[0] = cmd[0]
    for i in range(1, 4):
        d = min(max(cmd[i], -fin_limit), fin_limit)
        if max_step > 0.0 and not first:
            d = min(max(d, prev[i] - max_step), prev[i] + max_step)
        out[i] = d


@njit(cache=True)
def rk4_buffers(n):
    """Work arrays of one RK4 step on n states: (k1, k2, k3, k4, x_stage, x_next)."""
    return np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)


@njit(cache=True, inline="always")
def check_and_record(x, ref_k, pitch_limit, min_surge, diverge_m, stats):
    """Run-status checks of one sample (``_check``); records the largest position error in ``stats``."""
    status, e = _check(x, ref_k, pitch_limit, min_surge, diverge_m)
    if e > stats[STAT_MAX_POS_ERR]:
        stats[STAT_MAX_POS_ERR] = e
    return status


@njit(cache=True, inline="always")
def guarded_control(x, ref_k, ref_dot_k, cparams, gains, variant, cstate, dt, min_surge, fins, cmd, tau, stats):
    """The law's command ``cmd`` at one sample (``control.laws.control_step``) and its saturated,
    rate-limited version ``tau`` (``_apply_fins``); counts saturated samples in ``stats``.

    ``fins = (prev, fin_limit, max_step, first)``.  Returns (status, V3): ``ST_SURGE`` (surge below
    10 x ``min_surge``) or ``ST_NONFINITE`` when the law returned a non-finite command."""
    prev, fin_limit, max_step, first = fins
    status = ST_OK
    V3 = control_step(x, ref_k, ref_dot_k, cparams, gains, variant, cstate, dt, cmd)
    for i in range(4):
        if not math.isfinite(cmd[i]):
            status = ST_SURGE if x[0] < 10.0 * min_surge else ST_NONFINITE
    if status == ST_OK:
        _apply_fins(cmd, prev, fin_limit, max_step, first, tau)
        if abs(cmd[1]) > fin_limit:
            stats[STAT_RUDDER_SAT] += 1.0
        if abs(cmd[2]) > fin_limit:
            stats[STAT_STERN_SAT] += 1.0
    return status, V3


@njit(cache=True)
def closed_loop_paper(
    cstate,
    x0,
    ref,
    ref_dot,
    P,
    cparams,
    gains,
    variant,
    dt,
    n_steps,
    fin_limit,
    fin_rate_limit,
    pitch_limit,
    min_surge,
    diverge_m,
    out_x,
    out_u,
    out_ucmd,
    out_V3,
    stats,
    save_every=1,
    current=None,
):
    """One closed-loop run of model (6) with the law of ``gains`` (``control.laws``).

    P, cparams : PaperParams of the plant and of the controller's own model; gains : the law's record.

    cstate : (n_cs,) controller state (copied in, updated in place).
    ref, ref_dot : (n_steps + 1, 12) reference and its time derivative on the grid t_k = k dt.
    out_x (M, 12), out_u / out_ucmd (M, 4), out_V3 (M,), stats (N_RUN_STATS,), with
    M = n_steps // save_every + 1 (every ``save_every``-th sample stored; default every sample).
    current : NED current on the grid ((n_steps+1, 3) or one row, ``models.currents``); None: ``P``'s.
    Returns (status, k_last): the run stopped at sample k_last (rows 0..k_last // save_every hold data).
    """
    k1, k2, k3, k4, xt, xb = rk4_buffers(12)
    xa = x0.copy()
    cmd = np.empty(4)
    tau = np.zeros(4)
    prev = np.zeros(4)
    max_step = fin_rate_limit * dt
    for i in range(stats.shape[0]):
        stats[i] = 0.0
    status = ST_OK
    k = 0
    while True:
        status = check_and_record(xa, ref[k], pitch_limit, min_surge, diverge_m, stats)
        V3 = np.nan
        if status == ST_OK:
            fins = (prev, fin_limit, max_step, k == 0)
            status, V3 = guarded_control(
                xa, ref[k], ref_dot[k], cparams, gains, variant, cstate, dt, min_surge, fins, cmd, tau, stats
            )
        if k % save_every == 0:
            j = k // save_every
            out_x[j, :] = xa
            if status == ST_OK:
                out_u[j, :] = tau
                out_ucmd[j, :] = cmd
            else:
                out_u[j, :] = np.nan
                out_ucmd[j, :] = np.nan
            out_V3[j] = V3
        if status != ST_OK or k == n_steps:
            break
        rk4_step_paper_current(xa, tau, P, current, k, dt, k1, k2, k3, k4, xt, xb)
        for i in range(4):
            prev[i] = tau[i]
        xa, xb = xb, xa
        k += 1
    return status, k


@njit(cache=True, parallel=True)
def closed_loop_paper_batch(
    cstate,
    x0,
    ref,
    ref_dot,
    ref_index,
    P,
    cparams,
    gains,
    variant,
    dt,
    n_steps,
    fin_limit,
    fin_rate_limit,
    pitch_limit,
    min_surge,
    diverge_m,
    save_every,
    out_x,
    out_u,
    out_ucmd,
    out_V3,
    out_stats,
    out_status,
    out_last,
):
    """B closed-loop runs in parallel (prange).  x0 (B,12); ref/ref_dot (R, n_steps+1, 12) with
    ``ref_index (B,)`` choosing each run's reference; P, cparams, gains (B,) structured records; cstate (B, n_cs);
    outputs decimated by ``save_every``: out_x (B, M, 12) etc. with M = n_steps // save_every + 1."""
    B = x0.shape[0]
    for b in prange(B):
        r = ref_index[b]
        st, last = closed_loop_paper(
            cstate[b],
            x0[b],
            ref[r],
            ref_dot[r],
            P[b],
            cparams[b],
            gains[b],
            variant,
            dt,
            n_steps,
            fin_limit,
            fin_rate_limit,
            pitch_limit,
            min_surge,
            diverge_m,
            out_x[b],
            out_u[b],
            out_ucmd[b],
            out_V3[b],
            out_stats[b],
            save_every,
        )
        out_status[b] = st
        out_last[b] = last
