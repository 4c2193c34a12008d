"""Numba kernel of the full NPS AUV II model (MSS ``npsauv.m``); twin: ``models.npsauv.npsauv_rhs``.

``npsauv_rhs_into(x, ui, P, out)`` is the hot path of full-plant simulations: scalar
locals only, no heap allocation per call, ``@njit(cache=True)`` without fastmath.  The
equations, their order of evaluation and the parameter layout (``F_*`` indices) are those
of ``auvtrack.models.npsauv``; see its docstring for the model and sources.
"""

from __future__ import annotations

import math

from numba import njit

from ...models.npsauv import (
    CROSSFLOW_EPS, PROP_EPS, STATUS_NONFINITE, STATUS_OK, STATUS_PROPELLER_DOMAIN,
    F_B, F_BX, F_CD0, F_CDY, F_CDZ, F_DX, F_FINMAX, F_HX, F_IX, F_IXY, F_IXZ, F_IY, F_IYZ,
    F_IZ, F_KADV, F_KDB, F_KP, F_KPN, F_KPQ, F_KPROP, F_KQR, F_KR, F_KTHRUST,
    F_KV, F_KVQ, F_KVW, F_KWP, F_KWR, F_L, F_MASS, F_MDB, F_MDS, F_MDSN, F_MINV, F_MND,
    F_MPP, F_MPR, F_MQN, F_MRR, F_MUQ, F_MUW, F_MVP, F_MVR, F_MVV, F_MWN, F_NDR,
    F_NMAX, F_NP, F_NPQ, F_NPROP, F_NQR, F_NR, F_NSTRIPS, F_NV, F_NVQ,
    F_NVW, F_NWP, F_NWR, F_R2, F_R3, F_R4, F_R5, F_RHO, F_SCFM, F_SHEAVE, F_SPITCH, F_TFIN, F_TPROP,
    F_VCX, F_VCY, F_VCZ, F_W, F_XB, F_XDRDR, F_XDSDS, F_XDSDSN, F_XG, F_XPP, F_XPR, F_XQDB, F_XQDS,
    F_XQDSN, F_XQQ, F_XRDR, F_XRR, F_XVDR, F_XVP, F_XVR, F_XVV, F_XWDB, F_XWDS,
    F_XWDSN, F_XWQ, F_XWW, F_YB, F_YDR, F_YG, F_YP, F_YPQ, F_YQR, F_YR, F_YV,
    F_YVQ, F_YVW, F_YWP, F_YWR, F_ZB, F_ZDB, F_ZDS, F_ZDSN, F_ZG, F_ZPP, F_ZPR, F_ZQ,
    F_ZQN, F_ZRR, F_ZVP, F_ZVR, F_ZVV, F_ZW, F_ZWN,
)

__all__ = ["npsauv_rhs_into"]


@njit(cache=True)
def _clip(a, lim):
    return min(max(a, -lim), lim)


@njit(cache=True)
def _sign(a):
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return -1.0
    return 0.0


@njit(cache=True)
def npsauv_rhs_into(x, ui, P, out):
    """Full-model x_dot written into ``out`` (17,); returns a status code.

    Parameters
    ----------
    x : (17,) float64 array
        State, ``models.npsauv.FULL_STATE_LABELS``.
    ui : (5,) float64 array
        Commands, ``models.npsauv.FULL_INPUT_LABELS`` [rad, rpm].
    P : (N_FULL_PARAMS,) float64 array
        From ``models.npsauv.pack_npsauv_params``.
    out : (17,) float64 array
        Receives x_dot.

    Returns
    -------
    int
        ``STATUS_OK`` (0); ``STATUS_PROPELLER_DOMAIN`` (1): Ct < -1 or u_r + 1e-10 == 0, the
        propeller model is undefined, ``out`` is all NaN; ``STATUS_NONFINITE`` (2): some
        derivative is NaN or inf.  (The numpy twin raises instead.)
    """
    u = x[0]; v = x[1]; w = x[2]; p = x[3]; q = x[4]; r = x[5]
    phi = x[9]; theta = x[10]; psi = x[11]
    cf = math.cos(phi); sf = math.sin(phi)
    ct = math.cos(theta); st = math.sin(theta)
    cp = math.cos(psi); sp = math.sin(psi)
    R00 = cp * ct; R01 = -sp * cf + cp * st * sf; R02 = sp * sf + cp * cf * st
    R10 = sp * ct; R11 = cp * cf + sf * st * sp; R12 = -cp * sf + st * sp * cf
    R20 = -st; R21 = ct * sf; R22 = ct * cf
    Vx = P[F_VCX]; Vy = P[F_VCY]; Vz = P[F_VCZ]
    uc = R00 * Vx + R10 * Vy + R20 * Vz
    vc = R01 * Vx + R11 * Vy + R21 * Vz
    wc = R02 * Vx + R12 * Vy + R22 * Vz
    u_r = u - uc; v_r = v - vc; w_r = w - wc
    dnc0 = vc * r - wc * q; dnc1 = wc * p - uc * r; dnc2 = uc * q - vc * p

    # (1) actuators
    fmax = P[F_FINMAX]
    d_r = _clip(x[12], fmax); d_s = _clip(x[13], fmax)
    d_bp = _clip(x[14], fmax); d_bs = _clip(x[15], fmax)
    n_a = _clip(x[16], P[F_NMAX])
    Tf = P[F_TFIN]
    n_p = n_a / 60.0 * 2.0 * math.pi

    L = P[F_L]; r2 = P[F_R2]; r3 = P[F_R3]; r4 = P[F_R4]; r5 = P[F_R5]
    mass = P[F_MASS]; m = P[F_MND]
    xG = P[F_XG]; yG = P[F_YG]; zG = P[F_ZG]

    # (2) propeller
    ue = u_r + PROP_EPS
    Ct1 = P[F_KTHRUST] * L * L / 2.0
    if ue != ue:                      # NaN surge speed: nothing below is meaningful
        for i in range(17):
            out[i] = math.nan
        return STATUS_NONFINITE
    if ue == 0.0:
        for i in range(17):
            out[i] = math.nan
        return STATUS_PROPELLER_DOMAIN
    prop = P[F_KADV] * n_p / ue
    Xprop = P[F_CD0] * (abs(prop) * prop - 1.0)
    Ct = P[F_KTHRUST] * L * L * abs(prop) * prop / 2.0
    if Ct < -1.0:
        for i in range(17):
            out[i] = math.nan
        return STATUS_PROPELLER_DOMAIN
    eps = -1.0 + _sign(n_p) / _sign(ue) * (math.sqrt(Ct + 1.0) - 1.0) / (math.sqrt(Ct1 + 1.0) - 1.0 + PROP_EPS)

    # (3) control forces
    tau1 = (r3 * (P[F_XRDR] * u_r * r * d_r + (P[F_XQDS] * d_s + P[F_XQDB] * d_bp + P[F_XQDB] * d_bs) * u_r * q)
            + r2 * (P[F_XVDR] * u_r * v_r * d_r + (P[F_XWDS] * d_s + P[F_XWDB] * d_bs + P[F_XWDB] * d_bp) * u_r * w_r
                    + (P[F_XDSDS] * d_s * d_s + P[F_XDRDR] * d_r * d_r) * u_r * u_r)
            + r3 * P[F_XQDSN] * u_r * q * d_s * eps
            + r2 * (P[F_XWDSN] * u_r * w_r * d_s + P[F_XDSDSN] * u_r * u_r * d_s * d_s) * eps
            + r2 * u_r * u_r * Xprop)
    tau2 = r2 * P[F_YDR] * u_r * u_r * d_r
    tau3 = (r2 * u_r * u_r * (P[F_ZDS] * d_s + P[F_ZDB] * d_bs + P[F_ZDB] * d_bp)
            + r3 * P[F_ZQN] * u_r * q * eps + r2 * (P[F_ZWN] * u_r * w_r + P[F_ZDSN] * u_r * u_r * d_s) * eps)
    tau4 = (r4 * P[F_KPN] * u_r * p * eps + r3 * u_r * u_r * u_r * P[F_KPROP]
            + r3 * u_r * u_r * (P[F_KDB] * d_bp + P[F_KDB] * d_bs))
    tau5 = (r4 * P[F_MQN] * u_r * q * eps + r3 * (P[F_MWN] * w_r * u_r + P[F_MDSN] * u_r * u_r * d_s) * eps
            + r3 * u_r * u_r * (P[F_MDS] * d_s + P[F_MDB] * d_bp + P[F_MDB] * d_bs))
    tau6 = r3 * u_r * u_r * P[F_NPROP] + r3 * u_r * u_r * P[F_NDR] * d_r

    # (5) cross-flow drag
    Cdy = P[F_CDY]; Cdz = P[F_CDZ]; Hx = P[F_HX]; Bx = P[F_BX]; dx = P[F_DX]
    s_cfm = P[F_SCFM]
    Cy = 0.0; Cz = 0.0; Cm = 0.0; Cn = 0.0
    for k in range(int(P[F_NSTRIPS]) + 1):
        xL = -L / 2.0 + k * dx
        a = v_r + xL * r
        b = w_r - xL * q
        Ucf = math.sqrt(a * a + b * b) + CROSSFLOW_EPS
        drag = Cdy * Hx * a * a + Cdz * Bx * b * b
        c = dx * drag / Ucf
        Cy += c * a
        Cz += c * b
        Cm += c * (s_cfm * w_r + xL * q) * xL
        Cn += c * a * xL
    half_rho = P[F_RHO] / 2.0

    # (6) restoring
    W = P[F_W]; B = P[F_B]
    xB = P[F_XB]; yB = P[F_YB]; zB = P[F_ZB]
    g0 = (W - B) * st
    g1 = -(W - B) * ct * sf
    g2 = -(W - B) * ct * cf
    g3 = -(yG * W - yB * B) * ct * cf + (zG * W - zB * B) * ct * sf
    g4 = (zG * W - zB * B) * st + (xG * W - xB * B) * ct * cf
    g5 = -(xG * W - xB * B) * ct * sf - (yG * W - yB * B) * st

    # (4) hydrodynamic and rigid-body Coriolis terms
    Ix = P[F_IX]; Iy = P[F_IY]; Iz = P[F_IZ]
    Ixy = P[F_IXY]; Iyz = P[F_IYZ]; Ixz = P[F_IXZ]
    X_h = (r2 * (P[F_XVV] * v_r * v_r + P[F_XWW] * w_r * w_r)
           + r3 * ((m + P[F_XVR]) * v_r * r + (P[F_XWQ] - m) * w_r * q + P[F_XVP] * v_r * p)
           + r4 * ((m * xG / L + P[F_XQQ]) * q * q + (m * xG / L + P[F_XRR]) * r * r - m * yG / L * p * q
                   + (P[F_XPR] - m * zG / L) * p * r + P[F_XPP] * p * p))
    Y_h = (r2 * (P[F_YV] * u_r * v_r + P[F_YVW] * v_r * w_r)
           + r3 * (P[F_YP] * u_r * p + P[F_YR] * u_r * r + P[F_YVQ] * v_r * q + P[F_YWP] * w_r * p
                   + P[F_YWR] * w_r * r)
           + r4 * (P[F_YPQ] * p * q + P[F_YQR] * q * r)
           - mass * (u_r * r - w_r * p + xG * p * q - yG * (p * p + r * r) + zG * q * r))
    Z_h = (r2 * (P[F_ZW] * w_r * u_r + P[F_ZVV] * v_r * v_r)
           + r3 * (P[F_ZQ] * u_r * q + P[F_ZVP] * v_r * p + P[F_ZVR] * v_r * r)
           + r4 * (P[F_ZPP] * p * p + P[F_ZPR] * p * r + P[F_ZRR] * r * r)
           + P[F_SHEAVE] * mass * (v_r * p - u_r * q + xG * p * r + yG * q * r - zG * (p * p + q * q)))
    K_h = (r3 * (P[F_KV] * u_r * v_r + P[F_KVW] * v_r * w_r)
           + r4 * (P[F_KP] * u_r * p + P[F_KR] * u_r * r + P[F_KVQ] * v_r * q + P[F_KWP] * w_r * p
                   + P[F_KWR] * w_r * r)
           + r5 * (P[F_KPQ] * p * q + P[F_KQR] * q * r)
           + (Iy - Iz) * q * r - Ixy * p * r - (r * r - q * q) * Iyz + Ixz * p * q
           - mass * (yG * (v_r * p - u_r * q) - zG * (u_r * r - w_r * p)))
    M_h = (r3 * (P[F_MUW] * u_r * w_r + P[F_MVV] * v_r * v_r)
           + r4 * (P[F_MUQ] * u_r * q + P[F_MVP] * v_r * p + P[F_MVR] * v_r * r)
           + r5 * (P[F_MPP] * p * p + P[F_MPR] * p * r + P[F_MRR] * r * r)
           - P[F_SPITCH] * (Iz - Ix) * p * r + Ixy * q * r - Iyz * p * q - (p * p - r * r) * Ixz
           + mass * (xG * (v_r * p - u_r * q) - zG * (w_r * q - v_r * r)))
    N_h = (r3 * (P[F_NV] * u_r * v_r + P[F_NVW] * v_r * w_r)
           + r4 * (P[F_NP] * u_r * p + P[F_NR] * u_r * r + P[F_NVQ] * v_r * q + P[F_NWP] * w_r * p
                   + P[F_NWR] * w_r * r)
           + r5 * (P[F_NPQ] * p * q + P[F_NQR] * q * r)
           + (Ix - Iy) * p * q + (p * p - q * q) * Ixy + Iyz * p * r - Ixz * q * r
           - mass * (xG * (u_r * r - w_r * p) - yG * (w_r * q - v_r * r)))

    # (7) nu_dot = nu_c_dot + M^-1 tau
    t0 = tau1 + X_h + 0.0 - g0
    t1 = tau2 + Y_h + half_rho * -Cy - g1
    t2 = tau3 + Z_h + half_rho * -Cz - g2
    t3 = tau4 + K_h + 0.0 - g3
    t4 = tau5 + M_h + half_rho * -Cm - g4
    t5 = tau6 + N_h + half_rho * -Cn - g5
    for i in range(6):
        j = F_MINV + 6 * i
        out[i] = (P[j] * t0 + P[j + 1] * t1 + P[j + 2] * t2 + P[j + 3] * t3
                  + P[j + 4] * t4 + P[j + 5] * t5)
    out[0] += dnc0
    out[1] += dnc1
    out[2] += dnc2
    # kinematics, paper eqs. (2)-(5)
    out[6] = R00 * u + R01 * v + R02 * w
    out[7] = R10 * u + R11 * v + R12 * w
    out[8] = R20 * u + R21 * v + R22 * w
    tt = st / ct
    out[9] = p + sf * tt * q + cf * tt * r
    out[10] = cf * q - sf * r
    out[11] = sf / ct * q + cf / ct * r
    # actuator states
    out[12] = (ui[0] - d_r) / Tf
    out[13] = (ui[1] - d_s) / Tf
    out[14] = (ui[2] - d_bp) / Tf
    out[15] = (ui[3] - d_bs) / Tf
    out[16] = (ui[4] - n_a) / P[F_TPROP]
    for i in range(17):
        if not math.isfinite(out[i]):
            return STATUS_NONFINITE
    return STATUS_OK
