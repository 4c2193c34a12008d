"""Batch kernels of the REMUS 100 plant (family ``fossen-matrix``, MSS ``remus100.m``).

B runs one after the other; each run is exactly one single-run loop of ``loop_fossen`` --
``closed_loop_fossen_constrained`` for the actuator-aware law ``constrained`` and ``closed_loop_fossen``
for the laws of ``control.laws`` (``corrected``, ``printed``, ``pid-los``) -- into per-run scratch
arrays, then stored every ``save_every`` steps.  No loop body is written twice: a batch run and
``simulate(plant="full", vehicle=<REMUS>)`` of the same inputs are bit-identical.  Single-threaded, as
the NPS batch (``batch_full``): campaigns spread batches over processes.

Shared inputs: the plant record ``P`` (Remus100Params), the loop's limits ``lim`` (RemusLimits),
reference arrays ``ref, ref_dot`` (R, n+1, 12) chosen per run by ``ref_index`` (B,), and the per-run
NED grid current ``current`` (B, n+1, 3).  Outputs, with M = n // save_every + 1 stored samples (rows
after a run stopped are left as given, NaN): out_x (B, M, 12), out_ui (B, M, 3) commands sent
``[delta_r, delta_s, n_rpm]``, out_ucmd (B, M, 3) the same before the loop's limits, out_V3 (B, M),
out_stats (B, N_FOSSEN_STATS), out_status (B,), out_last (B,), out_max_cmd (B, 2) = (max |shaft
command sent| [rpm], max |fin command sent| [rad]).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ...control.constrained_kernel import initial_state
from .batch_full import store_run
from .loop_fossen import N_FOSSEN_STATS, closed_loop_fossen, closed_loop_fossen_constrained

__all__ = ["batch_fossen_constrained", "batch_fossen_law"]


@njit(cache=True)
def _store(X, UI, UC, V3, last, save_every, out_x, out_ui, out_ucmd, out_V3, out_max_cmd):
    """The NPS batch's ``store_run`` (UI = [delta_r, delta_s, n_rpm]) plus the stored V3 rows."""
    store_run(X, UI, UC, last, save_every, 2, 2, out_x, out_ui, out_ucmd, out_max_cmd)
    for k in range(0, last + 1, save_every):
        out_V3[k // save_every] = V3[k]


@njit(cache=True)
def batch_fossen_constrained(
    x0,
    ref,
    ref_dot,
    ref_index,
    P,
    lim,
    md,
    pr,
    g,
    n_init,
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
    out_V3,
    out_stats,
    out_status,
    out_last,
    out_max_cmd,
):
    """B runs of the law ``constrained``: x0 (B, 12); md, g (B,) records of each controller's model (6) and
    gains (``ConstrainedGains``: ``turn_rate_per_speed`` is its own model's); pr the plant's propeller record
    (shared); n_init (B,) each controller's last shaft command before the first sample
    (``ConstrainedController.initial_state``: the shaft speed balancing its model's drag).  The controller
    starts from ``constrained_kernel.initial_state``."""
    B = x0.shape[0]
    for b in range(B):
        X = np.full((n_steps + 1, 12), np.nan)
        UI = np.full((n_steps + 1, 3), np.nan)
        UC = np.full((n_steps + 1, 3), np.nan)
        V3 = np.full(n_steps + 1, np.nan)
        st = np.zeros(N_FOSSEN_STATS)
        xb = x0[b]
        s0 = initial_state(xb[0], xb[4], xb[5], n_init[b])
        r = ref_index[b]
        status, last, _s = closed_loop_fossen_constrained(
            xb, ref[r], ref_dot[r], P, lim, md[b], pr, g[b], s0, dt, n_steps, pitch_limit, min_surge, diverge_m,
            current[b], X, UI, UC, st,
        )  # fmt: skip
        _store(X, UI, UC, V3, last, save_every, out_x[b], out_ui[b], out_ucmd[b], out_V3[b], out_max_cmd[b])
        out_stats[b, :] = st
        out_status[b] = status
        out_last[b] = last


@njit(cache=True)
def batch_fossen_law(
    cstate,
    x0,
    ref,
    ref_dot,
    ref_index,
    P,
    lim,
    cparams,
    gains,
    variant,
    dt,
    n_steps,
    pitch_limit,
    min_surge,
    diverge_m,
    n0,
    save_every,
    current,
    out_x,
    out_ui,
    out_ucmd,
    out_V3,
    out_stats,
    out_status,
    out_last,
    out_max_cmd,
):
    """B runs of a law of ``control.laws`` on the REMUS plant (``loop_fossen.closed_loop_fossen``):
    cstate (B, n_cs), cparams and gains (B,) records, n0 (B,) the shaft speed before the first sample."""
    B = x0.shape[0]
    for b in range(B):
        X = np.full((n_steps + 1, 12), np.nan)
        UI = np.full((n_steps + 1, 3), np.nan)
        UC = np.full((n_steps + 1, 3), np.nan)
        V3 = np.full(n_steps + 1, np.nan)
        st = np.zeros(N_FOSSEN_STATS)
        cs = cstate[b].copy()
        r = ref_index[b]
        status, last = closed_loop_fossen(
            cs, x0[b], ref[r], ref_dot[r], P, lim, cparams[b], gains[b], variant, dt, n_steps, pitch_limit,
            min_surge, diverge_m, current[b], n0[b], X, UI, UC, V3, st,
        )  # fmt: skip
        _store(X, UI, UC, V3, last, save_every, out_x[b], out_ui[b], out_ucmd[b], out_V3[b], out_max_cmd[b])
        out_stats[b, :] = st
        out_status[b] = status
        out_last[b] = last
