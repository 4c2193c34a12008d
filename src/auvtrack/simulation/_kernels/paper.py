"""Numba kernels of model (6): right-hand side and fixed-step RK4 (twin: ``models.paper.paper_rhs``)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ...models.paper import (
    P_IX, P_IY, P_IZ, P_KA, P_KP, P_KQR, P_M, P_MA, P_MDB, P_MDS, P_MPR, P_MUQ, P_MUW,
    P_NA, P_NDR, P_NPQ, P_NR, P_NV, P_VCX, P_VCY, P_VCZ, P_XA, P_XUU, P_XVR, P_XVV, P_XWQ,
    P_YA, P_YR, P_YV, P_YWP, P_ZA, P_ZBB, P_ZQ, P_ZVP, P_ZW,
)

__all__ = ["paper_rhs_into", "rk4_step_paper", "open_loop_paper", "open_loop_paper_batch"]


@njit(cache=True)
def paper_rhs_into(x, tau, P, out):
    """x_dot of model (6) with (2)-(5) written into ``out`` (12,); see models.paper.paper_rhs."""
    u = x[0]; v = x[1]; w = x[2]; p = x[3]; q = x[4]; r = x[5]
    phi = x[9]; theta = x[10]; psi = x[11]
    cf = math.cos(phi); sf = math.sin(phi)
    ct = math.cos(theta); st = math.sin(theta)
    cp = math.cos(psi); sp = math.sin(psi)
    R00 = cp * ct; R01 = -sp * cf + cp * st * sf; R02 = sp * sf + cp * cf * st
    R10 = sp * ct; R11 = cp * cf + sf * st * sp; R12 = -cp * sf + st * sp * cf
    R20 = -st; R21 = ct * sf; R22 = ct * cf
    Vx = P[P_VCX]; Vy = P[P_VCY]; Vz = P[P_VCZ]
    if Vx != 0.0 or Vy != 0.0 or Vz != 0.0:
        uc = R00 * Vx + R10 * Vy + R20 * Vz
        vc = R01 * Vx + R11 * Vy + R21 * Vz
        wc = R02 * Vx + R12 * Vy + R22 * Vz
    else:
        uc = 0.0; vc = 0.0; wc = 0.0
    ur = u - uc; vr = v - vc; wr = w - wc
    oxc_x = q * wc - r * vc
    oxc_y = r * uc - p * wc
    oxc_z = p * vc - q * uc
    m = P[P_M]
    out[0] = (-m * w * q + m * v * r + P[P_XWQ] * wr * q + P[P_XVR] * vr * r
              + P[P_XUU] * ur * ur + P[P_XVV] * vr * vr + tau[0] + P[P_XA] * oxc_x) / (m - P[P_XA])
    out[1] = (-m * u * r + m * w * p + P[P_YR] * ur * r + P[P_YWP] * wr * p
              + P[P_YV] * ur * vr + P[P_YA] * oxc_y) / (m - P[P_YA])
    out[2] = (m * u * q - m * v * p + P[P_ZQ] * ur * q + P[P_ZVP] * vr * p
              + P[P_ZW] * ur * wr + P[P_ZA] * oxc_z) / (m - P[P_ZA])
    out[3] = ((P[P_KQR] + P[P_IY] - P[P_IZ]) * q * r + P[P_KP] * ur * p
              + P[P_ZBB] * ct * sf) / (P[P_IX] - P[P_KA])
    out[4] = ((P[P_MPR] + P[P_IZ] - P[P_IX]) * p * r + P[P_MUQ] * ur * q + P[P_MUW] * ur * wr
              + ur * ur * (P[P_MDS] * tau[2] + 2.0 * P[P_MDB] * tau[3]) + P[P_ZBB] * st) / (P[P_IY] - P[P_MA])
    out[5] = ((P[P_NPQ] + P[P_IX] - P[P_IY]) * p * q + P[P_NV] * ur * vr + P[P_NR] * ur * r
              + ur * ur * P[P_NDR] * tau[1]) / (P[P_IZ] - P[P_NA])
    out[6] = R00 * u + R01 * v + R02 * w
    out[7] = R10 * u + R11 * v + R12 * w
    out[8] = R20 * u + R21 * v + R22 * w
    sq_cr = sf * q + cf * r
    out[9] = p + sq_cr * st / ct
    out[10] = cf * q - sf * r
    out[11] = sq_cr / ct


@njit(cache=True)
def rk4_step_paper(x, tau, P, dt, k1, k2, k3, k4, xt, out):
    """One classical RK4 step of (6) with the input held (zero-order hold); scratch arrays (12,)."""
    n = x.shape[0]
    paper_rhs_into(x, tau, P, k1)
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k1[i]
    paper_rhs_into(xt, tau, P, k2)
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k2[i]
    paper_rhs_into(xt, tau, P, k3)
    for i in range(n):
        xt[i] = x[i] + dt * k3[i]
    paper_rhs_into(xt, tau, P, k4)
    h6 = dt / 6.0
    for i in range(n):
        out[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def open_loop_paper(x0, tau, P, dt, n_steps, out_x):
    """Open-loop RK4 of (6) with inputs ``tau (n_steps, 4)`` held over each step.

    Writes states into ``out_x (n_steps + 1, 12)``; returns the number of steps done
    (< n_steps when the state became non-finite; the non-finite row is not kept).
    """
    k1 = np.empty(12); k2 = np.empty(12); k3 = np.empty(12); k4 = np.empty(12); xt = np.empty(12)
    for i in range(12):
        out_x[0, i] = x0[i]
    for k in range(n_steps):
        rk4_step_paper(out_x[k], tau[k], P, dt, k1, k2, k3, k4, xt, out_x[k + 1])
        for i in range(12):
            if not math.isfinite(out_x[k + 1, i]):
                return k
    return n_steps


@njit(cache=True, parallel=True)
def open_loop_paper_batch(x0, tau, P, dt, n_steps, out_final, out_steps):
    """Batch of open-loop RK4 runs with constant inputs: x0 (B,12), tau (B,4), P (B,n_p).

    Keeps only the final state (B,12) and steps done (B,) (the benchmark path)."""
    B = x0.shape[0]
    for b in prange(B):
        k1 = np.empty(12); k2 = np.empty(12); k3 = np.empty(12); k4 = np.empty(12); xt = np.empty(12)
        xa = x0[b].copy(); xb = np.empty(12)
        done = n_steps
        for k in range(n_steps):
            rk4_step_paper(xa, tau[b], P[b], dt, k1, k2, k3, k4, xt, xb)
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
