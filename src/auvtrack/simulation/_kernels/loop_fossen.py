"""Closed loops of the REMUS 100 plant (Fossen matrix form, MSS ``remus100.m``) with the tracking laws.

Every step (zero-order hold, sample period dt): the law is evaluated on the 12 rigid-body states,
its commands are limited (amplitude: MSS's 20 deg and 1525 rpm; rate: per step, from the vehicle
file or none) and held while the plant is integrated by one classical RK4 step
(``simulation.path_following._rk4_step``: the same step as the ALOS3D baseline, the plant's
single-source right-hand side ``models.remus100.remus100_rhs``).

* :func:`closed_loop_fossen`: a law of the registry (``control.laws.control_step``: ``corrected``,
  ``printed``, ``pid-los``) designed on model (6); its [T, delta_r, delta_s, delta_b] demand is mapped
  to REMUS commands by ``control.remus_allocation.remus_commands_from_demands``.
* :func:`closed_loop_fossen_constrained`: the law ``constrained`` allocating to the REMUS itself
  (``control.remus_allocation.allocate_remus`` through ``control.propeller_allocation``).

The current is a precomputed NED velocity per sample, ``current (n+1, 3)``; the plant receives it
as remus100.m's (Vc, betaVc, w_c), held over the step.  The controller is not told the current.
Uncompiled twins: the same functions' ``py_func``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ...control.constrained_kernel import constrained_control
from ...control.laws import control_step
from ...control.remus_allocation import remus_commands_from_demands, remus_limit_commands
from ..path_following import _rk4_step
from .loop import ST_NONFINITE, ST_OK, ST_SURGE, _check

__all__ = ["closed_loop_fossen", "closed_loop_fossen_constrained", "N_FOSSEN_STATS"]

N_FOSSEN_STATS = 4
"""stats: [max position error (m), rudder demands beyond the limit, stern demands beyond, shaft beyond]."""


@register_jitable
def _step_plant(xa, ui, P, current_k, dt):
    """One RK4 step with the commands and the current held: (Vc, betaVc, w_c) from the NED current."""
    Vc = math.sqrt(current_k[0] * current_k[0] + current_k[1] * current_k[1])
    betaVc = math.atan2(current_k[1], current_k[0])
    return _rk4_step(xa, ui, P, Vc, betaVc, current_k[2], dt)


@register_jitable
def _count_beyond(dr, ds, n, lim, stats):
    if abs(dr) > lim.max_fin_rad:
        stats[1] += 1.0
    if abs(ds) > lim.max_fin_rad:
        stats[2] += 1.0
    if abs(n) > lim.max_rpm:
        stats[3] += 1.0


@njit(cache=True)
def closed_loop_fossen(
    cstate,
    x0,
    ref,
    ref_dot,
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
    current,
    n0,
    out_x,
    out_ui,
    out_ucmd,
    out_V3,
    stats,
):
    """Closed loop of a registered law on the REMUS plant ``P`` (Remus100Params) with limits ``lim``.

    out_x (n+1, 12); out_ui (n+1, 3) commands sent [delta_r, delta_s, n_rpm]; out_ucmd (n+1, 3) the
    REMUS commands of the law's demand before the limits; out_V3 (n+1,); stats (N_FOSSEN_STATS,).  ``n0`` is the shaft
    speed before the first sample (the rate limit's starting point).  Returns (status, k_last)."""
    xa = x0.copy()
    cmd = np.empty(4)
    ui = np.zeros(3)
    prev_r = 0.0
    prev_s = 0.0
    prev_n = n0
    for i in range(stats.shape[0]):
        stats[i] = 0.0
    k = 0
    while True:
        status, e = _check(xa, ref[k], pitch_limit, min_surge, diverge_m)
        if e > stats[0]:
            stats[0] = e
        V3 = np.nan
        if status == ST_OK:
            V3 = control_step(xa, ref[k], ref_dot[k], cparams, gains, variant, cstate, dt, cmd)
            dr, ds, n = remus_commands_from_demands(cmd, xa, cparams, P)
            if not (math.isfinite(dr) and math.isfinite(ds) and math.isfinite(n)):
                status = ST_SURGE if xa[0] < 10.0 * min_surge else ST_NONFINITE
            else:
                _count_beyond(dr, ds, n, lim, stats)
                ui[0], ui[1], ui[2] = remus_limit_commands(dr, ds, n, prev_r, prev_s, prev_n, k == 0, dt, lim)
                out_ui[k, :] = ui
                out_ucmd[k, 0], out_ucmd[k, 1], out_ucmd[k, 2] = dr, ds, n
        out_x[k, :] = xa
        out_V3[k] = V3
        if status != ST_OK or k == n_steps:
            break
        xa = _step_plant(xa, ui, P, current[k], dt)
        prev_r, prev_s, prev_n = ui[0], ui[1], ui[2]
        k += 1
    return status, k


@njit(cache=True)
def closed_loop_fossen_constrained(
    x0,
    ref,
    ref_dot,
    P,
    lim,
    md,
    pr,
    g,
    s0,
    dt,
    n_steps,
    pitch_limit,
    min_surge,
    diverge_m,
    current,
    out_x,
    out_ui,
    out_ucmd,
    stats,
):
    """Closed loop of ``constrained`` on the REMUS plant: as :func:`closed_loop_fossen`, the law's own
    allocation (``pr``: RemusPropeller) inside ``pr.limits``; the loop still applies the plant's
    limits ``lim``.  Returns (status, k_last, controller state after the last sample)."""
    xa = x0.copy()
    ui = np.zeros(3)
    s = s0
    prev_r = s0.dr_prev
    prev_s = s0.ds_prev
    prev_n = s0.n_prev
    for i in range(stats.shape[0]):
        stats[i] = 0.0
    k = 0
    while True:
        status, e = _check(xa, ref[k], pitch_limit, min_surge, diverge_m)
        if e > stats[0]:
            stats[0] = e
        if status == ST_OK:
            ok, c5, dem, s = constrained_control(xa, ref[k], ref_dot[k], s, md, pr, g, dt)
            if not ok:
                status = ST_SURGE
            elif not (math.isfinite(c5[0]) and math.isfinite(c5[1]) and math.isfinite(c5[4])):
                status = ST_NONFINITE
            else:
                _count_beyond(c5[0], c5[1], c5[4], lim, stats)
                ui[0], ui[1], ui[2] = remus_limit_commands(c5[0], c5[1], c5[4], prev_r, prev_s, prev_n, k == 0, dt, lim)
                out_ui[k, :] = ui
                out_ucmd[k, 0], out_ucmd[k, 1], out_ucmd[k, 2] = c5[0], c5[1], c5[4]
        out_x[k, :] = xa
        if status != ST_OK or k == n_steps:
            break
        xa = _step_plant(xa, ui, P, current[k], dt)
        prev_r, prev_s, prev_n = ui[0], ui[1], ui[2]
        k += 1
    return status, k, s
