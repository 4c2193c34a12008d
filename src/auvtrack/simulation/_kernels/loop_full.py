"""Kernels for the full NPS AUV II plant (MSS npsauv.m, 17 states): RK4 with zero-order hold,
open loop on actuator commands, and closed loop with a controller designed on model (6).

The controller sees the first 12 states; its [T, delta_r, delta_s, delta_b] is turned into the
full plant's five commands: fins passed through after the loop's saturation/rate limit (the plant
also clips its actuator states), both bow planes = delta_b, and the shaft speed whose
quasi-steady propeller force equals T (``models.npsauv.shaft_speed_from_thrust``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...models.npsauv import F_CD0, F_KADV, F_NMAX, F_R2, PROP_EPS
from .full import npsauv_rhs_into
from .loop import N_RUN_STATS, ST_DIVERGED, ST_NONFINITE, ST_OK, ST_SINGULAR, ST_SURGE, _apply_fins, control_dispatch

__all__ = ["rk4_step_full", "open_loop_full", "closed_loop_full", "shaft_rpm_from_thrust"]


@njit(cache=True)
def rk4_step_full(x, ui, P, dt, k1, k2, k3, k4, xt, out):
    """One RK4 step of the full plant with commands held; returns the worst model status."""
    n = x.shape[0]
    s = npsauv_rhs_into(x, ui, P, k1)
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k1[i]
    s = max(s, npsauv_rhs_into(xt, ui, P, k2))
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k2[i]
    s = max(s, npsauv_rhs_into(xt, ui, P, k3))
    for i in range(n):
        xt[i] = x[i] + dt * k3[i]
    s = max(s, npsauv_rhs_into(xt, ui, P, k4))
    h6 = dt / 6.0
    for i in range(n):
        out[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return s


@njit(cache=True)
def shaft_rpm_from_thrust(T, u, P):
    """Kernel twin of ``models.npsauv.shaft_speed_from_thrust`` (u > 0 assumed by the caller)."""
    pp = T / (P[F_R2] * P[F_CD0] * u * u)
    prop = math.copysign(math.sqrt(abs(pp)), pp)
    rpm = prop * (u + PROP_EPS) / P[F_KADV] * 60.0 / (2.0 * math.pi)
    return min(max(rpm, -P[F_NMAX]), P[F_NMAX])


@njit(cache=True)
def open_loop_full(x0, ui, P, dt, n_steps, out_x):
    """Open-loop RK4 of the full plant, commands ``ui (n_steps, 5)``; returns steps done."""
    k1 = np.empty(17); k2 = np.empty(17); k3 = np.empty(17); k4 = np.empty(17); xt = np.empty(17)
    out_x[0, :] = x0
    for k in range(n_steps):
        s = rk4_step_full(out_x[k], ui[k], P, dt, k1, k2, k3, k4, xt, out_x[k + 1])
        if s != 0:
            return k
        for i in range(17):
            if not math.isfinite(out_x[k + 1, i]):
                return k
    return n_steps


@njit(cache=True)
def closed_loop_full(kind, cstate, x0, ref, ref_dot, P, cparams, gains, variant, dt, n_steps,
                     fin_limit, fin_rate_limit, pitch_limit, min_surge, diverge_m,
                     out_x, out_ui, out_ucmd, out_V3, stats):
    """Closed loop of the full plant.  out_x (n+1, 17); out_ui (n+1, 5) commands sent to the plant;
    out_ucmd (n+1, 4) the controller's unsaturated [T, delta_r, delta_s, delta_b]; stats (N_RUN_STATS,).
    Returns (status, k_last)."""
    k1 = np.empty(17); k2 = np.empty(17); k3 = np.empty(17); k4 = np.empty(17); xt = np.empty(17)
    xa = x0.copy(); xb = np.empty(17)
    cmd = np.empty(4); tau = np.zeros(4); prev = np.zeros(4); ui = np.zeros(5)
    max_step = fin_rate_limit * dt
    for i in range(N_RUN_STATS):
        stats[i] = 0.0
    status = ST_OK
    k = 0
    while True:
        status = ST_OK
        for i in range(17):
            if not math.isfinite(xa[i]):
                status = ST_NONFINITE
        e = 0.0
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
                ui[4] = shaft_rpm_from_thrust(tau[0], xa[0], P)
        out_x[k, :] = xa
        if status == ST_OK:
            out_ui[k, :] = ui
            out_ucmd[k, :] = cmd
        out_V3[k] = V3
        if status != ST_OK or k == n_steps:
            break
        s = rk4_step_full(xa, ui, P, dt, k1, k2, k3, k4, xt, xb)
        if s != 0:
            status = ST_NONFINITE
            break
        for i in range(4):
            prev[i] = tau[i]
        xa, xb = xb, xa
        k += 1
    return status, k
