"""Kernels for the full NPS AUV II plant (MSS npsauv.m, 17 states): RK4 with zero-order hold,
open loop on actuator commands, and closed loop with a controller designed on model (6).

Twins: ``simulation.full`` (``_rk4_first_status_numpy``, the numpy open loop and
``simulation.simulate._closed_loop_numpy``).

The controller sees the first 12 states; its [T, delta_r, delta_s, delta_b] is turned into the
full plant's five commands: fins passed through after the loop's saturation/rate limit (the plant
also clips its actuator states), both bow planes = delta_b, and the shaft speed whose
quasi-steady propeller force equals T (``models.npsauv.shaft_speed_from_thrust``).  Option: a
propeller-aware shaft floor ``prop_floor``, the shaft command raised to at least

    n_min = prop_floor * u / 0.012   [rad/s]     (prop = 0.012 n / u >= prop_floor)

prop_floor = -inf: no floor; 0: no reverse thrust; -2.983 < prop_floor < 0: reverse thrust kept
inside the propeller model's domain (Ct = 0.008 L^2 |prop| prop / 2 >= -1, see ``models.npsauv``).

The RK4 step reports the model status of the *first* stage that failed, so that a
propeller-domain stage followed by NaN stages is not read as "non-finite".
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...models.npsauv import shaft_rpm_from_thrust
from .batch_full_steps import rk4_step_full_current
from .loop import N_RUN_STATS, ST_NONFINITE, ST_OK, check_and_record, guarded_control, rk4_buffers

__all__ = [
    "rk4_step_full_first_status",
    "open_loop_full",
    "closed_loop_full",
    "shaft_rpm_from_thrust",
]  # re-exported from models.npsauv

_RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)


@njit(cache=True)
def rk4_step_full_first_status(x, ui, P, dt, k1, k2, k3, k4, xt, out):
    """One RK4 step of the full plant, commands held.  Returns (model status, stage 1..4) of the
    first stage whose right-hand side failed (``out`` then not written), or (0, 0).
    (``batch_full_steps.rk4_step_full_current`` without a grid current: the one source.)"""
    return rk4_step_full_current(x, ui, P, None, 0, dt, k1, k2, k3, k4, xt, out)


@njit(cache=True)
def open_loop_full(x0, ui, P, dt, n_steps, out_x):
    """Open-loop RK4 of the full plant, commands ``ui (n_steps, 5)``.

    Returns (steps done, model status, stage) with the status and RK4 stage of the step that
    failed as ``rk4_step_full_first_status`` ((0, 0) if none failed, also when the state itself
    became non-finite)."""
    k1 = np.empty(17)
    k2 = np.empty(17)
    k3 = np.empty(17)
    k4 = np.empty(17)
    xt = np.empty(17)
    out_x[0, :] = x0
    for k in range(n_steps):
        s, stage = rk4_step_full_current(out_x[k], ui[k], P, None, 0, dt, k1, k2, k3, k4, xt, out_x[k + 1])
        if s != 0:
            return k, s, stage
        for i in range(17):
            if not math.isfinite(out_x[k + 1, i]):
                return k, 0, 0
    return n_steps, 0, 0


@njit(cache=True)
def full_commands(tau, u, P, prop_floor, ui):
    """The full plant's five commands ``ui`` from the saturated [T, delta_r, delta_s, delta_b]: fins
    passed through, both bow planes = delta_b, shaft speed from the thrust (``shaft_rpm_from_thrust``)
    raised to the propeller-aware floor ``prop_floor`` (module docstring; -inf: none)."""
    ui[0] = tau[1]
    ui[1] = tau[2]
    ui[2] = tau[3]
    ui[3] = tau[3]
    rpm = shaft_rpm_from_thrust(tau[0], u, P)
    if prop_floor > -math.inf:
        rpm_min = prop_floor * u / P.k_adv * _RPM_PER_RAD_S
        if rpm < rpm_min:
            rpm = rpm_min
    ui[4] = rpm


@njit(cache=True)
def closed_loop_full(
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
    prop_floor,
    out_x,
    out_ui,
    out_ucmd,
    out_V3,
    stats,
    current=None,
):
    """Closed loop of the full plant.  out_x (n+1, 17); out_ui (n+1, 5) commands sent to the plant;
    out_ucmd (n+1, 4) the controller's unsaturated [T, delta_r, delta_s, delta_b]; stats (N_RUN_STATS,).
    Fin commands are saturated to ``fin_limit``; ``prop_floor`` is the shaft floor of the module
    docstring (-inf: none).  ``current``: the NED current on the grid ((n+1, 3) or one row,
    ``models.currents``; default None: the constant current of ``P``).

    Returns (status, k_last, model_status, stage): ``model_status`` is the ``npsauv_rhs_into``
    status of the step that failed (0 if none; 1 propeller domain, 2 non-finite) and ``stage``
    its RK4 stage (1..4)."""
    k1, k2, k3, k4, xt, xb = rk4_buffers(17)
    xa = x0.copy()
    cmd = np.empty(4)
    tau = np.zeros(4)
    prev = np.zeros(4)
    ui = np.zeros(5)
    max_step = fin_rate_limit * dt
    for i in range(N_RUN_STATS):
        stats[i] = 0.0
    status = ST_OK
    model_status = 0
    stage = 0
    k = 0
    while True:
        status = check_and_record(xa, ref[k], pitch_limit, min_surge, diverge_m, stats)
        V3 = np.nan
        if status == ST_OK:
            fins = (prev, fin_limit, max_step, k == 0)
            status, V3 = guarded_control(
                xa[:12], ref[k], ref_dot[k], cparams, gains, variant, cstate, dt, min_surge, fins, cmd, tau, stats
            )
            if status == ST_OK:
                full_commands(tau, xa[0], P, prop_floor, ui)
        out_x[k, :] = xa
        if status == ST_OK:
            out_ui[k, :] = ui
            out_ucmd[k, :] = cmd
        out_V3[k] = V3
        if status != ST_OK or k == n_steps:
            break
        model_status, stage = rk4_step_full_current(xa, ui, P, current, k, dt, k1, k2, k3, k4, xt, xb)
        if model_status != 0:
            status = ST_NONFINITE
            break
        for i in range(4):
            prev[i] = tau[i]
        xa, xb = xb, xa
        k += 1
    return status, k, model_status, stage
