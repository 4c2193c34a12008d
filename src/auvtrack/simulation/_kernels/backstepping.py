"""Numba kernel of the backstepping tracking law of Repoulias & Papadopoulos, Sec. III.

Inputs (13)-(15), auxiliary controls (28), (47), (48), virtual controls (18)-(23), (32)-(35),
Lyapunov function V3 (45).  Numpy twin: ``auvtrack.control.backstepping`` (tests: 1e-12).

Typos corrected as listed in ``docs/errata.md`` section 0: dots on added-mass coefficients,
(14) M_uv -> M_uw, fin moment with delta_b = -delta_s: r3 u^2 (M_ds - 2 M_db) delta_s,
(15) N_qp -> N_pq.

The time derivatives alpha_u_dot, alpha_q_dot, alpha_r_dot are exact: complex-step
differentiation of the virtual-control map along the controller's own model (6)
(x_dot from (2), (4), (6b)-(6d) with the controller's parameters, u_dot = tau_u from (16a)),
i.e. ``alpha_dot = Im alpha(x + i h x_dot, ref + i h ref_dot) / h`` with h = 1e-30, exact to
round-off.  None of the alphas depends on q_dot or r_dot; alpha_u does not depend on u, v, w,
so alpha_u_dot is computed first, then tau_u, then alpha_q_dot and alpha_r_dot.

Variants (``variant`` argument):

* ``VARIANT_PRINTED = 0``: the law as printed.
* ``VARIANT_CORRECTED = 1``: the sign of the z_v cross term of the yaw law (48) reversed,
  tau_r = ... + a_v u z_v ... instead of - a_v u z_v (see ``docs/controller.md``: with the
  printed sign the lateral closed loop has a real eigenvalue near +0.45 1/s on the paper's
  helix; the sway response a_v u r_e to yaw rate is opposite in sign to, and much weaker than,
  the lateral motion u psi_e that the same yaw rate produces).  Everything else is unchanged.

The controller ignores any water current (model (6) with V_c = 0).  The Euler-angle errors enter
as they are (the law as printed) unless the gains' ``wrap_angles`` flag (packed entry 16) is set;
then each is wrapped into [-pi, pi) first (an auvtrack option of every variant).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["backstepping_control", "virtual_controls", "VARIANT_PRINTED", "VARIANT_CORRECTED",
           "N_VARIANTS", "COMPLEX_STEP"]

VARIANT_PRINTED = 0
VARIANT_CORRECTED = 1
N_VARIANTS = 2
COMPLEX_STEP = 1e-30

# cparams layout (models/paper.py PAPER_PARAM_LABELS); repeated as literals for numba
_M, _IX, _IY, _IZ, _ZBB = 0, 1, 2, 3, 4
_XA, _XWQ, _XVR, _XUU, _XVV = 5, 6, 7, 8, 9
_YA, _YR, _YWP, _YV = 10, 11, 12, 13
_ZA, _ZQ, _ZVP, _ZW = 14, 15, 16, 17
_KA, _KQR, _KP = 18, 19, 20
_MA, _MPR, _MUQ, _MUW, _MDS, _MDB = 21, 22, 23, 24, 25, 26
_NA, _NPQ, _NV, _NR, _NDR = 27, 28, 29, 30, 31
# gains layout (control/gains.py GAIN_LABELS)
_GK, _GK1, _GK2, _GK3, _GCZU1, _GCZU3, _GCZQ1, _GCZQ3, _GCZR1, _GCZR3 = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9
_GCP, _GCQ, _GCR, _GUMIN, _GCTHMIN = 10, 11, 12, 13, 14
_GWRAP = 16

_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _wrap(a, on):
    """a wrapped into [-pi, pi) when ``on`` > 0.5 (n chosen on the real part: complex-step safe), else a."""
    if on > 0.5:
        return a - _TWO_PI * np.floor((a.real + math.pi) / _TWO_PI)
    return a


@njit(cache=True)
def virtual_controls(u, v, w, p, x, y, z, phi, theta, psi,
                     uR, vR, wR, pR, xR, yR, zR, phiR, thetaR, psiR,
                     cp, g, variant):
    """Virtual controls (18)-(23), (32)-(35); generic in float64 / complex128 scalars.

    Returns
    -------
    (alpha_u, alpha_v, alpha_w, alpha_p, alpha_q, alpha_r, z_p) :
        alpha_u (22) = alpha_u,p (20) + alpha_u,eta1 (21) [m/s]; alpha_v, alpha_w (21) [m/s];
        alpha_p (18), alpha_q = alpha_q1 (18) + alpha_q2 (32) (35), alpha_r = alpha_r1 + alpha_r2
        (33) (34) [rad/s]; z_p = p_e - alpha_p (19a).  ``variant`` is accepted for symmetry (the
        virtual controls are the same in every variant).
    """
    sf = np.sin(phi); cf = np.cos(phi)
    st = np.sin(theta); ct = np.cos(theta)
    sp = np.sin(psi); cps = np.cos(psi)
    ex = x - xR; ey = y - yR; ez = z - zR
    wr = g[_GWRAP]
    ephi = _wrap(phi - phiR, wr); eth = _wrap(theta - thetaR, wr); epsi = _wrap(psi - psiR, wr)
    # (18): alpha_v2 = -J2^-1(eta2) (K2 + K3) eta2e, J2^-1 = [[1,0,-st],[0,cf,ct sf],[0,-sf,ct cf]]
    k23 = g[_GK2] + g[_GK3]
    alpha_p = -k23 * (ephi - st * epsi)
    alpha_q1 = -k23 * (cf * eth + ct * sf * epsi)
    alpha_r1 = -k23 * (-sf * eth + ct * cf * epsi)
    # (21): alpha_1 = -J1^T(eta2) (K + K1) eta1e, J1 of (3)
    kk1 = g[_GK] + g[_GK1]
    R00 = cps * ct; R01 = -sp * cf + cps * st * sf; R02 = sp * sf + cps * cf * st
    R10 = sp * ct; R11 = cps * cf + sf * st * sp; R12 = -cps * sf + st * sp * cf
    R20 = -st; R21 = ct * sf; R22 = ct * cf
    alpha_u_eta1 = -kk1 * (R00 * ex + R10 * ey + R20 * ez)
    alpha_v = -kk1 * (R01 * ex + R11 * ey + R21 * ez)
    alpha_w = -kk1 * (R02 * ex + R12 * ey + R22 * ez)
    # (19a) z_p, (20) alpha_u,p = tanh(p_e) c_p z_p, (22)
    pe = p - pR
    z_p = pe - alpha_p
    alpha_u = np.tanh(pe) * g[_GCP] * z_p + alpha_u_eta1
    # (23) z_v, z_w
    z_v = (v - vR) - alpha_v
    z_w = (w - wR) - alpha_w
    # (32), (33): a_w = (r3 Zq + m)/(m - r3 Zwdot), a_v = (r3 Yr - m)/(m - r3 Yvdot)
    a_w = (cp[_ZQ] + cp[_M]) / (cp[_M] - cp[_ZA])
    a_v = (cp[_YR] - cp[_M]) / (cp[_M] - cp[_YA])
    alpha_q2 = -g[_GCQ] * a_w * u * z_w                                    # (32)
    alpha_r2 = -g[_GCR] * a_v * u * z_v                                    # (33)
    return alpha_u, alpha_v, alpha_w, alpha_p, alpha_q1 + alpha_q2, alpha_r1 + alpha_r2, z_p


@njit(cache=True)
def _model_rates(x, cp):
    """Controller-model derivatives needed by the alpha-dots: (6b), (6c), (6d), (2), (4)."""
    u = x[0]; v = x[1]; w = x[2]; p = x[3]; q = x[4]; r = x[5]
    phi = x[9]; theta = x[10]; psi = x[11]
    m = cp[_M]
    sf = math.sin(phi); cf = math.cos(phi)
    st = math.sin(theta); ct = math.cos(theta)
    sp = math.sin(psi); cps = math.cos(psi)
    vdot = ((cp[_YR] - m) * u * r + (cp[_YWP] + m) * w * p + cp[_YV] * u * v) / (m - cp[_YA])    # (6b)
    wdot = ((cp[_ZQ] + m) * u * q + (cp[_ZVP] - m) * v * p + cp[_ZW] * u * w) / (m - cp[_ZA])    # (6c)
    pdot = ((cp[_KQR] + cp[_IY] - cp[_IZ]) * q * r + cp[_KP] * u * p
            + cp[_ZBB] * ct * sf) / (cp[_IX] - cp[_KA])                                          # (6d)
    xdot = cps * ct * u + (-sp * cf + cps * st * sf) * v + (sp * sf + cps * cf * st) * w         # (2)
    ydot = sp * ct * u + (cps * cf + sf * st * sp) * v + (-cps * sf + st * sp * cf) * w
    zdot = -st * u + ct * sf * v + ct * cf * w
    phidot = p + (sf * q + cf * r) * st / ct                                                     # (4)
    thetadot = cf * q - sf * r
    psidot = (sf * q + cf * r) / ct
    return vdot, wdot, pdot, xdot, ydot, zdot, phidot, thetadot, psidot


@njit(cache=True)
def _alpha_dots(x, ref, ref_dot, udot, vdot, wdot, pdot, xdot, ydot, zdot, phidot, thetadot, psidot,
                cp, g, variant):
    """Complex-step time derivatives (alpha_u_dot, alpha_q_dot, alpha_r_dot) along the given rates."""
    h = COMPLEX_STEP
    res = virtual_controls(
        complex(x[0], h * udot), complex(x[1], h * vdot), complex(x[2], h * wdot), complex(x[3], h * pdot),
        complex(x[6], h * xdot), complex(x[7], h * ydot), complex(x[8], h * zdot),
        complex(x[9], h * phidot), complex(x[10], h * thetadot), complex(x[11], h * psidot),
        complex(ref[0], h * ref_dot[0]), complex(ref[1], h * ref_dot[1]), complex(ref[2], h * ref_dot[2]),
        complex(ref[3], h * ref_dot[3]), complex(ref[6], h * ref_dot[6]), complex(ref[7], h * ref_dot[7]),
        complex(ref[8], h * ref_dot[8]), complex(ref[9], h * ref_dot[9]), complex(ref[10], h * ref_dot[10]),
        complex(ref[11], h * ref_dot[11]), cp, g, variant)
    return res[0].imag / h, res[4].imag / h, res[5].imag / h


@njit(cache=True)
def backstepping_control(x, ref, ref_dot, cparams, gains, variant, out_tau):
    """Backstepping law (13)-(15) with (28), (47), (48); returns V3 of (45).

    Parameters
    ----------
    x : (12,) float64
        Plant state ``[u, v, w, p, q, r, x, y, z, phi, theta, psi]`` [m/s, rad/s, m, rad].
    ref, ref_dot : (12,) float64
        Reference state (same order) and its exact time derivative.
    cparams : (35,) float64
        ``paper_params(controller's own vehicle, env)`` (current ignored).
    gains : (17,) float64
        ``pack_gains(...)`` layout (control/gains.py).
    variant : int
        0 printed, 1 corrected.
    out_tau : (4,) float64, written
        Unsaturated ``[T, delta_r, delta_s, delta_b]`` [N, rad, rad, rad], delta_b = -delta_s.

    Returns
    -------
    float : V3 (45) [mixed SI].  NaN (and NaN commands) when |u| < min_surge_m_s (status
    surge_too_low) or |cos theta| < cos(90 deg - pitch margin) (J2 singular).
    """
    cp = cparams
    g = gains
    u = x[0]; v = x[1]; w = x[2]; p = x[3]; q = x[4]; r = x[5]
    phi = x[9]; theta = x[10]
    ct = math.cos(theta)
    if not (abs(u) >= g[_GUMIN]) or not (abs(ct) >= g[_GCTHMIN]):
        for i in range(4):
            out_tau[i] = np.nan
        return np.nan
    st = math.sin(theta); sf = math.sin(phi); cf = math.cos(phi)
    tt = st / ct
    psi = x[11]
    sp = math.sin(psi); cps = math.cos(psi)
    m = cp[_M]

    # virtual controls and error variables (18)-(23), (32)-(35)
    alpha_u, alpha_v, alpha_w, alpha_p, alpha_q, alpha_r, z_p = virtual_controls(
        u, v, w, p, x[6], x[7], x[8], phi, theta, psi,
        ref[0], ref[1], ref[2], ref[3], ref[6], ref[7], ref[8], ref[9], ref[10], ref[11], cp, g, variant)
    ex = x[6] - ref[6]; ey = x[7] - ref[7]; ez = x[8] - ref[8]
    wr = g[_GWRAP]
    ephi = _wrap(phi - ref[9], wr); eth = _wrap(theta - ref[10], wr); epsi = _wrap(psi - ref[11], wr)
    pe = p - ref[3]
    z_u = (u - ref[0]) - alpha_u                                           # (23)
    z_v = (v - ref[1]) - alpha_v
    z_w = (w - ref[2]) - alpha_w
    z_q = (q - ref[4]) - alpha_q                                           # Step 3
    z_r = (r - ref[5]) - alpha_r

    # controller-model rates (6b)-(6d), (2), (4)
    vdot, wdot, pdot, xdot, ydot, zdot, phidot, thetadot, psidot = _model_rates(x, cp)

    # alpha_u_dot (alpha_u depends on eta1e, eta2, p_e only), then tau_u (28)
    alpha_u_dot, _, _ = _alpha_dots(x, ref, ref_dot, 0.0, vdot, wdot, pdot, xdot, ydot, zdot,
                                    phidot, thetadot, psidot, cp, g, variant)
    a_p = cp[_KP] / (cp[_IX] - cp[_KA])                                     # r4 Kp / (Ix - r5 Kpdot)
    tau_u = (ref_dot[0] - g[_GCZU1] * z_u - g[_GCZU3] * z_u * z_u * z_u + alpha_u_dot
             - ex * cps * ct - ey * ct * sp + ez * st - z_p * a_p * pe)     # (28)

    # alpha_q_dot, alpha_r_dot with u_dot = tau_u (16a)
    _, alpha_q_dot, alpha_r_dot = _alpha_dots(x, ref, ref_dot, tau_u, vdot, wdot, pdot, xdot, ydot, zdot,
                                              phidot, thetadot, psidot, cp, g, variant)
    a_w = (cp[_ZQ] + m) / (m - cp[_ZA])
    a_v = (cp[_YR] - m) / (m - cp[_YA])
    tau_q = (ref_dot[4] + alpha_q_dot - a_w * u * z_w - eth * cf - epsi * sf / ct - ephi * sf * tt
             - g[_GCZQ1] * z_q - g[_GCZQ3] * z_q * z_q * z_q)               # (47)
    s48 = 1.0 if variant == 1 else -1.0                                     # corrected: + a_v u z_v
    tau_r = (ref_dot[5] + alpha_r_dot + s48 * a_v * u * z_v - epsi * cf / ct + eth * sf - ephi * cf * tt
             - g[_GCZR1] * z_r - g[_GCZR3] * z_r * z_r * z_r)               # (48)

    # inputs (13)-(15)
    T = (-((cp[_XWQ] - m) * w * q + (cp[_XVR] + m) * v * r + cp[_XUU] * u * u + cp[_XVV] * v * v)
         + (m - cp[_XA]) * tau_u)                                           # (13)
    delta_s = (((cp[_IX] - cp[_MPR] - cp[_IZ]) * p * r - cp[_MUQ] * u * q - cp[_MUW] * u * w
                - cp[_ZBB] * st + (cp[_IY] - cp[_MA]) * tau_q)
               / (u * u * (cp[_MDS] - 2.0 * cp[_MDB])))                     # (14)
    delta_r = (((cp[_IY] - cp[_NPQ] - cp[_IX]) * p * q - cp[_NV] * u * v - cp[_NR] * u * r
                + (cp[_IZ] - cp[_NA]) * tau_r) / (u * u * cp[_NDR]))        # (15)
    out_tau[0] = T
    out_tau[1] = delta_r
    out_tau[2] = delta_s
    out_tau[3] = -delta_s

    # V3 (45)
    return 0.5 * (ex * ex + ey * ey + ez * ez + ephi * ephi + eth * eth + epsi * epsi
                  + z_p * z_p + z_u * z_u + z_v * z_v + z_w * z_w + z_q * z_q + z_r * z_r)
