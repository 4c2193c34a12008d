"""RK4 plant steps in a grid current (``auvtrack.models.currents``): full NPS AUV II and model (6).

``current`` is the NED current on the simulation grid, (n + 1, 3) or one row for a constant
current, or ``None`` (then the plant record's own constant current: ``loop_full.rk4_step_full_first_status``
and ``paper.rk4_step_paper`` are these steps with ``current=None``, the one source of both RK4 steps).  Each RK4 stage evaluates the plant with the current of its time on the
straight line of step k (``current_at_stage``: t_k, t_k + dt/2, t_k + dt/2, t_k + dt) put into the
plant record by name (``with_current``, once per step and stage time), and adds J1^T V_c' for a time-varying current.  A current
array whose rows equal the record's current gives the same record, hence bit-identical steps.
"""

from __future__ import annotations

from typing import Any

from numba.extending import register_jitable

from ...models.currents import current_at_stage, npsauv_current_rate_into, paper_current_rate_into, with_current
from ...models.npsauv import npsauv_rhs_into
from ...models.paper import paper_rhs_into

__all__ = ["rk4_step_full_current", "rk4_step_paper_current"]


@register_jitable
def _step_records(P: Any, current: Any, k: Any, dt: Any) -> Any:
    """(record at t_k, at t_k + dt/2, at t_k + dt, a_x, a_y, a_z): the plant record with the grid
    current of each RK4 stage time put in by name, and the current's slope on step k.  Built once per
    step (one record when the current does not change over the step).  Not for ``current=None``:
    the steps then pass ``P`` itself (a batch's structured-array row cannot be returned)."""
    vx, vy, vz, ax, ay, az = current_at_stage(current, k, 0.0, dt)
    Q0 = with_current(P, vx, vy, vz)
    if ax == 0.0 and ay == 0.0 and az == 0.0:
        return Q0, Q0, Q0, 0.0, 0.0, 0.0
    vx, vy, vz, _, _, _ = current_at_stage(current, k, 0.5 * dt, dt)
    Qm = with_current(P, vx, vy, vz)
    vx, vy, vz, _, _, _ = current_at_stage(current, k, dt, dt)
    return Q0, Qm, with_current(P, vx, vy, vz), ax, ay, az


@register_jitable
def _full_stage(x: Any, ui: Any, Q: Any, current: Any, ax: Any, ay: Any, az: Any, out: Any) -> Any:
    s = npsauv_rhs_into(x, ui, Q, out)
    if current is not None and s == 0:  # pruned when compiled for current=None (no slope term then)
        npsauv_current_rate_into(x, ax, ay, az, out)
    return s


@register_jitable
def rk4_step_full_current(
    x: Any, ui: Any, P: Any, current: Any, k: Any, dt: Any, k1: Any, k2: Any, k3: Any, k4: Any, xt: Any, out: Any
) -> Any:
    """One RK4 step of the full plant, commands held, in the grid current of step ``k`` (None: the
    record's current).  Returns (model status, stage 1..4) of the first stage whose right-hand side
    failed (``out`` then not written), or (0, 0).

    Compiled for ``current=None`` the branches on ``current`` are pruned and every stage reads the one
    record ``P`` (no copies, no zero slope): the speed of a current-free step (issue #11, BENCHMARKS.md)."""
    if current is None:
        Q0 = P
        Qm = P
        Q1 = P
        ax = ay = az = 0.0
    else:
        Q0, Qm, Q1, ax, ay, az = _step_records(P, current, k, dt)
    n = x.shape[0]
    s = _full_stage(x, ui, Q0, current, ax, ay, az, k1)
    if s != 0:
        return s, 1
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k1[i]
    s = _full_stage(xt, ui, Qm, current, ax, ay, az, k2)
    if s != 0:
        return s, 2
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k2[i]
    s = _full_stage(xt, ui, Qm, current, ax, ay, az, k3)
    if s != 0:
        return s, 3
    for i in range(n):
        xt[i] = x[i] + dt * k3[i]
    s = _full_stage(xt, ui, Q1, current, ax, ay, az, k4)
    if s != 0:
        return s, 4
    h6 = dt / 6.0
    for i in range(n):
        out[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return 0, 0


@register_jitable
def rk4_step_paper_current(
    x: Any, tau: Any, P: Any, current: Any, k: Any, dt: Any, k1: Any, k2: Any, k3: Any, k4: Any, xt: Any, out: Any
) -> None:
    """One classical RK4 step of (6), input held, in the grid current of step ``k`` (None: the record's).

    Compiled for ``current=None`` every stage reads the one record ``P`` (see ``rk4_step_full_current``)."""
    if current is None:
        Q0 = P
        Qm = P
        Q1 = P
        ax = ay = az = 0.0
    else:
        Q0, Qm, Q1, ax, ay, az = _step_records(P, current, k, dt)
    n = x.shape[0]
    paper_rhs_into(x, tau, Q0, k1)
    if current is not None:  # pruned when compiled for current=None (no slope term then)
        paper_current_rate_into(x, ax, ay, az, Q0, k1)
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k1[i]
    paper_rhs_into(xt, tau, Qm, k2)
    if current is not None:
        paper_current_rate_into(xt, ax, ay, az, Qm, k2)
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k2[i]
    paper_rhs_into(xt, tau, Qm, k3)
    if current is not None:
        paper_current_rate_into(xt, ax, ay, az, Qm, k3)
    for i in range(n):
        xt[i] = x[i] + dt * k3[i]
    paper_rhs_into(xt, tau, Q1, k4)
    if current is not None:
        paper_current_rate_into(xt, ax, ay, az, Q1, k4)
    h6 = dt / 6.0
    for i in range(n):
        out[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
