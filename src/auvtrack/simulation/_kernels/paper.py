"""Numba kernels of model (6): fixed-step RK4 and open loops (the model itself: ``models.paper.paper_rhs_into``)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .batch_full_steps import rk4_step_paper_current

__all__ = ["rk4_step_paper", "open_loop_paper", "open_loop_paper_batch"]


@njit(cache=True)
def rk4_step_paper(x, tau, P, dt, k1, k2, k3, k4, xt, out):
    """One classical RK4 step of (6) with the input held (zero-order hold); scratch arrays (12,).
    (``batch_full_steps.rk4_step_paper_current`` without a grid current: the one source.)

    The loops below call ``rk4_step_paper_current`` themselves: through this wrapper a step is two
    calls deep, and the outer call (8 arrays and the record as arguments, reference counts) cost
    ~20 % of the step rate (issue #11, BENCHMARKS.md)."""
    rk4_step_paper_current(x, tau, P, None, 0, dt, k1, k2, k3, k4, xt, out)


@njit(cache=True)
def open_loop_paper(x0, tau, P, dt, n_steps, out_x):
    """Open-loop RK4 of (6) with inputs ``tau (n_steps, 4)`` held over each step.

    Writes states into ``out_x (n_steps + 1, 12)``; returns the number of steps done
    (< n_steps when the state became non-finite; the non-finite row is not kept).
    """
    k1 = np.empty(12)
    k2 = np.empty(12)
    k3 = np.empty(12)
    k4 = np.empty(12)
    xt = np.empty(12)
    for i in range(12):
        out_x[0, i] = x0[i]
    for k in range(n_steps):
        rk4_step_paper_current(out_x[k], tau[k], P, None, 0, dt, k1, k2, k3, k4, xt, out_x[k + 1])
        for i in range(12):
            if not math.isfinite(out_x[k + 1, i]):
                return k
    return n_steps


@njit(cache=True, parallel=True)
def open_loop_paper_batch(x0, tau, P, dt, n_steps, out_final, out_steps):
    """Batch of open-loop RK4 runs with constant inputs: x0 (B,12), tau (B,4), P (B,) PaperParams records.

    Keeps only the final state (B,12) and steps done (B,) (the benchmark path)."""
    B = x0.shape[0]
    for b in prange(B):
        k1 = np.empty(12)
        k2 = np.empty(12)
        k3 = np.empty(12)
        k4 = np.empty(12)
        xt = np.empty(12)
        xa = x0[b].copy()
        xb = np.empty(12)
        done = n_steps
        for k in range(n_steps):
            rk4_step_paper_current(xa, tau[b], P[b], None, 0, dt, k1, k2, k3, k4, xt, xb)
            finite = True
            for i in range(12):
                if not math.isfinite(xb[i]):
                    finite = False
            if not finite:
                done = k
                break
            xa, xb = xb, xa
        out_final[b, :] = xa
        out_steps[b] = done
