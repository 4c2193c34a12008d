"""Closed loop of the full NPS AUV II plant with a propeller-aware shaft command (option), and the
model status of the step that stopped the run.

Twin: ``simulation.full_limits._closed_loop_full_limited_numpy``.

Same operations as ``loop_full.closed_loop_full`` (controller sampled once per step, fins
saturated to ``fin_limit`` and rate limited, both bow planes = delta_b, shaft speed from
``shaft_rpm_from_thrust``), plus one option: the shaft command is raised to at least

    n_min = prop_floor * u / 0.012   [rad/s]     (prop = 0.012 n / u >= prop_floor)

so that prop_floor = -inf reproduces ``closed_loop_full`` exactly, prop_floor = 0 forbids reverse
thrust and -2.983 < prop_floor < 0 keeps reverse thrust inside the propeller model's domain
(Ct = 0.008 L^2 |prop| prop / 2 >= -1, see ``models.npsauv``).  The RK4 step reports the status of
the *first* stage that failed (``rk4_step_full`` reports the maximum, so a propeller-domain stage
followed by NaN stages reads as "non-finite").
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...models.npsauv import F_KADV
from .full import npsauv_rhs_into
from .loop import N_RUN_STATS, ST_DIVERGED, ST_NONFINITE, ST_OK, ST_SINGULAR, ST_SURGE, _apply_fins, control_dispatch
from .loop_full import shaft_rpm_from_thrust

__all__ = ["rk4_step_full_first_status", "closed_loop_full_limited"]


@njit(cache=True)
def rk4_step_full_first_status(x, ui, P, dt, k1, k2, k3, k4, xt, out):
    """One RK4 step of the full plant, commands held.  Returns (model status, stage 1..4) of the
    first stage whose right-hand side failed, or (0, 0)."""
    n = x.shape[0]
    s = npsauv_rhs_into(x, ui, P, k1)
    if s != 0:
        return s, 1
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k1[i]
    s = npsauv_rhs_into(xt, ui, P, k2)
    if s != 0:
        return s, 2
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k2[i]
    s = npsauv_rhs_into(xt, ui, P, k3)
    if s != 0:
        return s, 3
    for i in range(n):
        xt[i] = x[i] + dt * k3[i]
    s = npsauv_rhs_into(xt, ui, P, k4)
    if s != 0:
        return s, 4
    h6 = dt / 6.0
    for i in range(n):
        out[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return 0, 0


@njit(cache=True)
def closed_loop_full_limited(kind, cstate, x0, ref, ref_dot, P, cparams, gains, variant, dt, n_steps,
                             fin_limit, fin_rate_limit, pitch_limit, min_surge, diverge_m, prop_floor,
                             out_x, out_ui, out_ucmd, out_V3, stats):
    """Closed loop of the full plant; arrays as ``loop_full.closed_loop_full``.

    Returns (status, k_last, model_status, stage): ``model_status`` is the ``npsauv_rhs_into``
    status of the step that failed (0 if none; 1 propeller domain, 2 non-finite) and ``stage``
    its RK4 stage (1..4)."""
    k1 = np.empty(17); k2 = np.empty(17); k3 = np.empty(17); k4 = np.empty(17); xt = np.empty(17)
    xa = x0.copy(); xb = np.empty(17)
    cmd = np.empty(4); tau = np.zeros(4); prev = np.zeros(4); ui = np.zeros(5)
    max_step = fin_rate_limit * dt
    rpm_per_rad_s = 60.0 / (2.0 * math.pi)
    for i in range(N_RUN_STATS):
        stats[i] = 0.0
    status = ST_OK
    model_status = 0
    stage = 0
    k = 0
    while True:
        status = ST_OK
        for i in range(17):
            if not math.isfinite(xa[i]):
                status = ST_NONFINITE
        if status == ST_OK:
            ex = xa[6] - ref[k, 6]; ey = xa[7] - ref[k, 7]; ez = xa[8] - ref[k, 8]
            e = math.sqrt(ex * ex + ey * ey + ez * ez)
            if e > stats[0]:
                stats[0] = e
            if e > diverge_m:
                status = ST_DIVERGED
            elif abs(xa[10]) > pitch_limit:
                status = ST_SINGULAR
            elif xa[0] < min_surge:
                status = ST_SURGE
        V3 = np.nan
        if status == ST_OK:
            V3 = control_dispatch(kind, xa[:12], ref[k], ref_dot[k], cparams, gains, variant, cstate, dt, cmd)
            for i in range(4):
                if not math.isfinite(cmd[i]):
                    status = ST_SURGE if xa[0] < 10.0 * min_surge else ST_NONFINITE
            if status == ST_OK:
                _apply_fins(cmd, prev, fin_limit, max_step, k == 0, tau)
                if abs(cmd[1]) > fin_limit:
                    stats[1] += 1.0
                if abs(cmd[2]) > fin_limit:
                    stats[2] += 1.0
                ui[0] = tau[1]; ui[1] = tau[2]; ui[2] = tau[3]; ui[3] = tau[3]
                rpm = shaft_rpm_from_thrust(tau[0], xa[0], P)
                rpm_min = prop_floor * xa[0] / P[F_KADV] * rpm_per_rad_s
                if rpm < rpm_min:
                    rpm = rpm_min
                ui[4] = rpm
        out_x[k, :] = xa
        if status == ST_OK:
            out_ui[k, :] = ui
            out_ucmd[k, :] = cmd
        out_V3[k] = V3
        if status != ST_OK or k == n_steps:
            break
        model_status, stage = rk4_step_full_first_status(xa, ui, P, dt, k1, k2, k3, k4, xt, xb)
        if model_status != 0:
            status = ST_NONFINITE
            break
        for i in range(4):
            prev[i] = tau[i]
        xa, xb = xb, xa
        k += 1
    return status, k, model_status, stage
