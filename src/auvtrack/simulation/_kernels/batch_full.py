"""Batch kernels of the full NPS AUV II plant (MSS npsauv.m with its shaft and fin actuators).

B runs one after the other; each run is exactly one single-run loop of this package --
``loop_constrained.closed_loop_full_constrained`` for the actuator-aware law ``constrained`` and
``loop_full.closed_loop_full`` for the laws of ``control.laws`` (``corrected``, ``printed``,
``pid-los``) -- into per-run scratch arrays, then stored every ``save_every`` steps.  No loop body
is written twice: a batch run and ``simulate_full`` of the same inputs are bit-identical.
The runs are not spread over threads: the plant record (171 floats) is above numba's tuple limit of
parallel regions (``NUMBA_PARFOR_MAX_TUPLE_SIZE``, 100), and campaigns run one single-threaded
batch per Dask worker process anyway.

Shared inputs: the plant record ``P`` (one plant for the batch), reference arrays ``ref, ref_dot``
(R, n+1, 12) chosen per run by ``ref_index`` (B,), and the per-run NED grid current ``current``
(B, C, 3) with C = n + 1 or C = 1 (constant; ``models.currents``).  Outputs, with
M = n // save_every + 1 stored samples (rows after a run stopped are left as given, NaN):
out_x (B, M, 17), out_ui (B, M, 5) commands sent to the plant, out_ucmd (B, M, 4) the law's
unlimited [T, delta_r, delta_s, delta_b], out_stats (B, N_RUN_STATS), out_status (B,), out_last (B,),
out_max_cmd (B, 2) = (max |shaft command| [rpm], max |fin command| [rad]) over every step sent.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...control.constrained_kernel import initial_state
from .loop import N_RUN_STATS
from .loop_constrained import closed_loop_full_constrained
from .loop_full import closed_loop_full

__all__ = ["batch_full_constrained", "batch_full_law"]


@njit(cache=True)
def store_run(X, UI, UC, last, save_every, shaft_col, n_fins, out_x, out_ui, out_ucmd, out_max_cmd):
    """Rows 0..last of one run every ``save_every`` steps, and its largest commands sent (shaft in column
    ``shaft_col`` of UI, fins in its first ``n_fins`` columns); used by every full-plant batch kernel."""
    for k in range(0, last + 1, save_every):
        j = k // save_every
        out_x[j, :] = X[k]
        out_ui[j, :] = UI[k]
        out_ucmd[j, :] = UC[k]
    largest_commands(UI, last, shaft_col, n_fins, out_max_cmd)


@njit(cache=True)
def largest_commands(UI, last, shaft_col, n_fins, out_max_cmd):
    """(max |shaft command| over rows 0..last of column ``shaft_col``, max |fin command| over columns
    0..n_fins-1), non-finite entries skipped, into ``out_max_cmd``."""
    shaft = 0.0
    fin = 0.0
    for k in range(last + 1):
        if math.isfinite(UI[k, shaft_col]) and abs(UI[k, shaft_col]) > shaft:
            shaft = abs(UI[k, shaft_col])
        for i in range(n_fins):
            if math.isfinite(UI[k, i]) and abs(UI[k, i]) > fin:
                fin = abs(UI[k, i])
    out_max_cmd[0] = shaft
    out_max_cmd[1] = fin


@njit(cache=True)
def batch_full_constrained(
    x0,
    ref,
    ref_dot,
    ref_index,
    P,
    md,
    pr,
    g,
    dt,
    n_steps,
    pitch_limit,
    min_surge,
    diverge_m,
    save_every,
    current,
    out_x,
    out_ui,
    out_ucmd,
    out_stats,
    out_status,
    out_last,
    out_max_cmd,
):
    """B runs of the law ``constrained``: x0 (B, 17); md, g (B,) records of each controller's model (6) and
    gains (``ConstrainedGains``: ``turn_rate_per_speed`` is its own model's); pr the plant's propeller record
    (shared).  The controller starts from ``constrained_kernel.initial_state`` at x0 (as
    ``ConstrainedController.initial_state``)."""
    B = x0.shape[0]
    for b in range(B):
        X = np.full((n_steps + 1, 17), np.nan)
        UI = np.full((n_steps + 1, 5), np.nan)
        UC = np.full((n_steps + 1, 4), np.nan)
        st = np.zeros(N_RUN_STATS)
        xb = x0[b]
        s0 = initial_state(xb[0], xb[4], xb[5], xb[16])
        r = ref_index[b]
        status, last, _ms, _stage, _s = closed_loop_full_constrained(
            xb, ref[r], ref_dot[r], P, md[b], pr, g[b], s0, dt, n_steps, pitch_limit, min_surge, diverge_m,
            X, UI, UC, st, current[b],
        )  # fmt: skip
        store_run(X, UI, UC, last, save_every, 4, 4, out_x[b], out_ui[b], out_ucmd[b], out_max_cmd[b])
        out_stats[b, :] = st
        out_status[b] = status
        out_last[b] = last


@njit(cache=True)
def batch_full_law(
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
    prop_floor,
    save_every,
    current,
    out_x,
    out_ui,
    out_ucmd,
    out_stats,
    out_status,
    out_last,
    out_max_cmd,
):
    """B runs of a law of ``control.laws`` on the full plant (``loop_full.closed_loop_full``):
    cstate (B, n_cs), cparams and gains (B,) records, the loop's fin saturation/rate limit and shaft floor."""
    B = x0.shape[0]
    for b in range(B):
        X = np.full((n_steps + 1, 17), np.nan)
        UI = np.full((n_steps + 1, 5), np.nan)
        UC = np.full((n_steps + 1, 4), np.nan)
        V3 = np.full(n_steps + 1, np.nan)
        st = np.zeros(N_RUN_STATS)
        cs = cstate[b].copy()
        r = ref_index[b]
        status, last, _ms, _stage = closed_loop_full(
            cs, x0[b], ref[r], ref_dot[r], P, cparams[b], gains[b], variant, dt, n_steps, fin_limit,
            fin_rate_limit, pitch_limit, min_surge, diverge_m, prop_floor, X, UI, UC, V3, st, current[b],
        )  # fmt: skip
        store_run(X, UI, UC, last, save_every, 4, 4, out_x[b], out_ui[b], out_ucmd[b], out_max_cmd[b])
        out_stats[b, :] = st
        out_status[b] = status
        out_last[b] = last
