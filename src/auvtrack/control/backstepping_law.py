"""The backstepping tracking law of Repoulias & Papadopoulos, Sec. III: the one source, compiled by numba.

Inputs (13)-(15), auxiliary controls (28), (47), (48), virtual controls (18)-(23), (32)-(35),
Lyapunov function V3 (45).  Plain functions marked ``numba.extending.register_jitable``: the
simulation loops compile them in, ``auvtrack.control.backstepping`` runs them as Python.  The
truly independent check is ``tests/reference/_independent_printed_law.py``.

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
  tau_r = ... + a_v u z_v ... instead of - a_v u z_v (see ``docs/controller.md``).

The controller ignores any water current (model (6) with V_c = 0).  The Euler-angle errors enter
as they are (the law as printed) unless the gains' ``wrap_angles`` flag is set; then each is
wrapped into [-pi, pi) first (an auvtrack option of every variant).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..models.kinematics import J1_trig, J2_apply_trig, J2_inverse_apply_trig, wrap_angle
from ..models.paper import rudder_from_moment, stern_from_moment

__all__ = [
    "backstepping_control",
    "design_inputs",
    "lyapunov_v3",
    "virtual_controls",
    "design_model_rates",
    "VARIANT_PRINTED",
    "VARIANT_CORRECTED",
    "N_VARIANTS",
    "COMPLEX_STEP",
]

VARIANT_PRINTED = 0
VARIANT_CORRECTED = 1
N_VARIANTS = 2
COMPLEX_STEP = 1e-30


@register_jitable
def _angle_error(a: Any, on: Any) -> Any:
    """a wrapped into [-pi, pi) when ``on`` > 0.5 (complex-step safe, ``wrap_angle()``), else a."""
    if on > 0.5:
        return wrap_angle(a)
    return a


@register_jitable
def _kinematic_virtual_controls(trig: Any, ex: Any, ey: Any, ez: Any, ephi: Any, eth: Any, epsi: Any, g: Any) -> Any:
    """(18) alpha_v2 = -J2^-1(eta2) (K2 + K3) eta2e and (21) alpha_1 = -J1^T(eta2) (K + K1) eta1e, J1 of (3).

    ``trig = (cos phi, sin phi, cos theta, sin theta, cos psi, sin psi)``.  Returns
    (alpha_p, alpha_q1, alpha_r1, alpha_u_eta1, alpha_v, alpha_w)."""
    cf, sf, ct, st, cps, sp = trig
    # (18): alpha_v2 = -J2^-1(eta2) (K2 + K3) eta2e
    k23 = g.k2 + g.k3
    j0, j1, j2 = J2_inverse_apply_trig(cf, sf, ct, st, ephi, eth, epsi)
    alpha_p = -k23 * j0
    alpha_q1 = -k23 * j1
    alpha_r1 = -k23 * j2
    # (21): alpha_1 = -J1^T(eta2) (K + K1) eta1e, J1 of (3)
    kk1 = g.k + g.k1
    (R00, R01, R02), (R10, R11, R12), (R20, R21, R22) = J1_trig(cf, sf, ct, st, cps, sp)
    alpha_u_eta1 = -kk1 * (R00 * ex + R10 * ey + R20 * ez)
    alpha_v = -kk1 * (R01 * ex + R11 * ey + R21 * ez)
    alpha_w = -kk1 * (R02 * ex + R12 * ey + R22 * ez)
    return alpha_p, alpha_q1, alpha_r1, alpha_u_eta1, alpha_v, alpha_w


@register_jitable
def virtual_controls(
    u: Any,
    v: Any,
    w: Any,
    p: Any,
    x: Any,
    y: Any,
    z: Any,
    phi: Any,
    theta: Any,
    psi: Any,
    uR: Any,
    vR: Any,
    wR: Any,
    pR: Any,
    xR: Any,
    yR: Any,
    zR: Any,
    phiR: Any,
    thetaR: Any,
    psiR: Any,
    cp: Any,
    g: Any,
    variant: Any,
) -> Any:
    """Virtual controls (18)-(23), (32)-(35); generic in float64 / complex128 scalars.

    Returns
    -------
    (alpha_u, alpha_v, alpha_w, alpha_p, alpha_q, alpha_r, z_p, alpha_q1, alpha_r1, alpha_q2, alpha_r2,
     e_phi, e_theta, e_psi) :
        alpha_u (22) = alpha_u,p (20) + alpha_u,eta1 (21) [m/s]; alpha_v, alpha_w (21) [m/s];
        alpha_p (18), alpha_q = alpha_q1 (18) + alpha_q2 (32) (35), alpha_r = alpha_r1 + alpha_r2
        (33) (34) [rad/s]; z_p = p_e - alpha_p (19a); the parts of alpha_q, alpha_r; and the Euler-angle
        errors as the law uses them (wrapped only with the ``wrap_angles`` option).  ``variant``: for symmetry (unused).
    """
    sf = np.sin(phi)
    cf = np.cos(phi)
    st = np.sin(theta)
    ct = np.cos(theta)
    sp = np.sin(psi)
    cps = np.cos(psi)
    ex = x - xR
    ey = y - yR
    ez = z - zR
    wr = g.wrap_angles
    ephi = _angle_error(phi - phiR, wr)
    eth = _angle_error(theta - thetaR, wr)
    epsi = _angle_error(psi - psiR, wr)
    alpha_p, alpha_q1, alpha_r1, alpha_u_eta1, alpha_v, alpha_w = _kinematic_virtual_controls(
        (cf, sf, ct, st, cps, sp), ex, ey, ez, ephi, eth, epsi, g
    )
    # (19a) z_p, (20) alpha_u,p = tanh(p_e) c_p z_p, (22)
    pe = p - pR
    z_p = pe - alpha_p
    alpha_u = np.tanh(pe) * g.c_p * z_p + alpha_u_eta1
    # (23) z_v, z_w
    z_v = (v - vR) - alpha_v
    z_w = (w - wR) - alpha_w
    # (32), (33): a_w = (r3 Zq + m)/(m - r3 Zwdot), a_v = (r3 Yr - m)/(m - r3 Yvdot)
    a_w = (cp.r3_Zq + cp.m) / (cp.m - cp.r3_Zwdot)
    a_v = (cp.r3_Yr - cp.m) / (cp.m - cp.r3_Yvdot)
    alpha_q2 = -g.c_q * a_w * u * z_w  # (32)
    alpha_r2 = -g.c_r * a_v * u * z_v  # (33)
    return (
        alpha_u,
        alpha_v,
        alpha_w,
        alpha_p,
        alpha_q1 + alpha_q2,
        alpha_r1 + alpha_r2,
        z_p,
        alpha_q1,
        alpha_r1,
        alpha_q2,
        alpha_r2,
        ephi,
        eth,
        epsi,
    )


@register_jitable
def design_model_rates(x: Any, cp: Any) -> Any:
    """Controller-model derivatives needed by the alpha-dots: (6b), (6c), (6d), (2), (4)."""
    u = x[0]
    v = x[1]
    w = x[2]
    p = x[3]
    q = x[4]
    r = x[5]
    phi = x[9]
    theta = x[10]
    psi = x[11]
    m = cp.m
    sf = math.sin(phi)
    cf = math.cos(phi)
    st = math.sin(theta)
    ct = math.cos(theta)
    sp = math.sin(psi)
    cps = math.cos(psi)
    (R00, R01, R02), (R10, R11, R12), (R20, R21, R22) = J1_trig(cf, sf, ct, st, cps, sp)
    vdot = ((cp.r3_Yr - m) * u * r + (cp.r3_Ywp + m) * w * p + cp.r2_Yv * u * v) / (m - cp.r3_Yvdot)  # (6b)
    wdot = ((cp.r3_Zq + m) * u * q + (cp.r3_Zvp - m) * v * p + cp.r2_Zw * u * w) / (m - cp.r3_Zwdot)  # (6c)
    pdot = ((cp.r5_Kqr + cp.Iy - cp.Iz) * q * r + cp.r4_Kp * u * p + cp.zB_B * ct * sf) / (cp.Ix - cp.r5_Kpdot)  # (6d)
    xdot = R00 * u + R01 * v + R02 * w  # (2)
    ydot = R10 * u + R11 * v + R12 * w
    zdot = R20 * u + R21 * v + R22 * w
    phidot, thetadot, psidot = J2_apply_trig(cf, sf, ct, st, p, q, r)  # (4)
    return vdot, wdot, pdot, xdot, ydot, zdot, phidot, thetadot, psidot


@register_jitable
def _alpha_dots(
    x: Any,
    ref: Any,
    ref_dot: Any,
    udot: Any,
    vdot: Any,
    wdot: Any,
    pdot: Any,
    xdot: Any,
    ydot: Any,
    zdot: Any,
    phidot: Any,
    thetadot: Any,
    psidot: Any,
    cp: Any,
    g: Any,
    variant: Any,
) -> Any:
    """Complex-step time derivatives (alpha_u_dot, alpha_q_dot, alpha_r_dot) along the given rates."""
    h = COMPLEX_STEP
    res = virtual_controls(
        complex(x[0], h * udot),
        complex(x[1], h * vdot),
        complex(x[2], h * wdot),
        complex(x[3], h * pdot),
        complex(x[6], h * xdot),
        complex(x[7], h * ydot),
        complex(x[8], h * zdot),
        complex(x[9], h * phidot),
        complex(x[10], h * thetadot),
        complex(x[11], h * psidot),
        complex(ref[0], h * ref_dot[0]),
        complex(ref[1], h * ref_dot[1]),
        complex(ref[2], h * ref_dot[2]),
        complex(ref[3], h * ref_dot[3]),
        complex(ref[6], h * ref_dot[6]),
        complex(ref[7], h * ref_dot[7]),
        complex(ref[8], h * ref_dot[8]),
        complex(ref[9], h * ref_dot[9]),
        complex(ref[10], h * ref_dot[10]),
        complex(ref[11], h * ref_dot[11]),
        cp,
        g,
        variant,
    )
    return res[0].imag / h, res[4].imag / h, res[5].imag / h


@register_jitable
def _virtual_controls_at(x: Any, ref: Any, cp: Any, g: Any, variant: Any) -> Any:
    """``virtual_controls()`` of the state ``x`` and reference ``ref`` (12,) arrays (float64)."""
    return virtual_controls(
        x[0],
        x[1],
        x[2],
        x[3],
        x[6],
        x[7],
        x[8],
        x[9],
        x[10],
        x[11],
        ref[0],
        ref[1],
        ref[2],
        ref[3],
        ref[6],
        ref[7],
        ref[8],
        ref[9],
        ref[10],
        ref[11],
        cp,
        g,
        variant,
    )


@register_jitable
def backstepping_control(x: Any, ref: Any, ref_dot: Any, cparams: Any, gains: Any, variant: Any, out_tau: Any) -> Any:
    """Backstepping law (13)-(15) with (28), (47), (48); returns V3 of (45).

    Parameters
    ----------
    x : (12,) float64
        Plant state ``[u, v, w, p, q, r, x, y, z, phi, theta, psi]`` [m/s, rad/s, m, rad].
    ref, ref_dot : (12,) float64
        Reference state (same order) and its exact time derivative.
    cparams : PaperParams
        ``paper_params(controller's own vehicle, env)`` (current ignored).
    gains : BacksteppingGainsRecord
        ``gains_record(...)`` (control/gains.py).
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
    u, v, w, p, q, r = x[0], x[1], x[2], x[3], x[4], x[5]
    phi = x[9]
    theta = x[10]
    ct = math.cos(theta)
    if not (abs(u) >= g.min_surge_m_s) or not (abs(ct) >= g.cos_theta_min):
        for i in range(4):
            out_tau[i] = np.nan
        return np.nan
    st = math.sin(theta)
    sf = math.sin(phi)
    cf = math.cos(phi)
    tt = st / ct
    psi = x[11]
    sp = math.sin(psi)
    cps = math.cos(psi)

    # virtual controls and error variables (18)-(23), (32)-(35)
    alpha_u, alpha_v, alpha_w, alpha_p, alpha_q, alpha_r, z_p, _, _, _, _, ephi, eth, epsi = _virtual_controls_at(
        x, ref, cp, g, variant
    )
    ex = x[6] - ref[6]
    ey = x[7] - ref[7]
    ez = x[8] - ref[8]
    pe = p - ref[3]
    z_u = (u - ref[0]) - alpha_u  # (23)
    z_v = (v - ref[1]) - alpha_v
    z_w = (w - ref[2]) - alpha_w
    z_q = (q - ref[4]) - alpha_q  # Step 3
    z_r = (r - ref[5]) - alpha_r

    # controller-model rates (6b)-(6d), (2), (4)
    vdot, wdot, pdot, xdot, ydot, zdot, phidot, thetadot, psidot = design_model_rates(x, cp)

    # alpha_u_dot (alpha_u depends on eta1e, eta2, p_e only), then tau_u (28)
    alpha_u_dot, _, _ = _alpha_dots(
        x, ref, ref_dot, 0.0, vdot, wdot, pdot, xdot, ydot, zdot, phidot, thetadot, psidot, cp, g, variant
    )
    tau_u = _surge_acceleration(cp, g, ref_dot[0], alpha_u_dot, z_u, z_p, pe, (ex, ey, ez), (ct, st, cps, sp))  # (28)

    # alpha_q_dot, alpha_r_dot with u_dot = tau_u (16a)
    _, alpha_q_dot, alpha_r_dot = _alpha_dots(
        x, ref, ref_dot, tau_u, vdot, wdot, pdot, xdot, ydot, zdot, phidot, thetadot, psidot, cp, g, variant
    )
    tau_q, tau_r = _attitude_accelerations(
        cp, g, variant, u, z_v, z_w, z_q, z_r, (ephi, eth, epsi), (cf, sf, ct, tt), ref_dot, alpha_q_dot, alpha_r_dot
    )  # (47), (48)
    T, delta_r, delta_s = design_inputs(cp, u, v, w, p, q, r, st, tau_u, tau_q, tau_r)  # (13)-(15)
    out_tau[0] = T
    out_tau[1] = delta_r
    out_tau[2] = delta_s
    out_tau[3] = -delta_s

    return lyapunov_v3(ex, ey, ez, ephi, eth, epsi, z_p, z_u, z_v, z_w, z_q, z_r)  # (45)


@register_jitable
def _surge_acceleration(
    cp: Any, g: Any, uR_dot: Any, alpha_u_dot: Any, z_u: Any, z_p: Any, pe: Any, eta1e: Any, trig: Any
) -> Any:
    """Auxiliary control tau_u of (28); ``eta1e = (x_e, y_e, z_e)``, ``trig = (cos theta, sin theta,
    cos psi, sin psi)``."""
    ex, ey, ez = eta1e
    ct, st, cps, sp = trig
    a_p = cp.r4_Kp / (cp.Ix - cp.r5_Kpdot)  # r4 Kp / (Ix - r5 Kpdot)
    return (
        uR_dot
        - g.c_zu1 * z_u
        - g.c_zu3 * z_u * z_u * z_u
        + alpha_u_dot
        - ex * cps * ct
        - ey * ct * sp
        + ez * st
        - z_p * a_p * pe
    )


@register_jitable
def _attitude_accelerations(
    cp: Any,
    g: Any,
    variant: Any,
    u: Any,
    z_v: Any,
    z_w: Any,
    z_q: Any,
    z_r: Any,
    errors: Any,
    trig: Any,
    ref_dot: Any,
    alpha_q_dot: Any,
    alpha_r_dot: Any,
) -> Any:
    """Auxiliary controls tau_q (47) and tau_r (48) (``variant`` 1: the z_v cross term of (48) reversed).

    ``errors = (e_phi, e_theta, e_psi)``, ``trig = (cos phi, sin phi, cos theta, tan theta)``."""
    ephi, eth, epsi = errors
    cf, sf, ct, tt = trig
    m = cp.m
    a_w = (cp.r3_Zq + m) / (m - cp.r3_Zwdot)
    a_v = (cp.r3_Yr - m) / (m - cp.r3_Yvdot)
    tau_q = (
        ref_dot[4]
        + alpha_q_dot
        - a_w * u * z_w
        - eth * cf
        - epsi * sf / ct
        - ephi * sf * tt
        - g.c_zq1 * z_q
        - g.c_zq3 * z_q * z_q * z_q
    )  # (47)
    s48 = 1.0 if variant == 1 else -1.0  # corrected: + a_v u z_v
    tau_r = (
        ref_dot[5]
        + alpha_r_dot
        + s48 * a_v * u * z_v
        - epsi * cf / ct
        + eth * sf
        - ephi * cf * tt
        - g.c_zr1 * z_r
        - g.c_zr3 * z_r * z_r * z_r
    )  # (48)

    return tau_q, tau_r


@register_jitable
def design_inputs(
    cp: Any, u: Any, v: Any, w: Any, p: Any, q: Any, r: Any, st: Any, tau_u: Any, tau_q: Any, tau_r: Any
) -> Any:
    """Inputs (13)-(15) that give the accelerations (tau_u, tau_q, tau_r) in the controller's model (6):
    (T [N], delta_r [rad], delta_s [rad]); the fin moments inverted by ``models.paper``'s
    ``stern_from_moment`` and ``rudder_from_moment``.  ``st = sin theta``."""
    m = cp.m
    T = (
        -((cp.r3_Xwq - m) * w * q + (cp.r3_Xvr + m) * v * r + cp.r2_Xuu * u * u + cp.r2_Xvv * v * v)
        + (m - cp.r3_Xudot) * tau_u
    )  # (13)
    delta_s = stern_from_moment(
        cp,
        u,
        (cp.Ix - cp.r5_Mpr - cp.Iz) * p * r
        - cp.r4_Muq * u * q
        - cp.r3_Muw * u * w
        - cp.zB_B * st
        + (cp.Iy - cp.r5_Mqdot) * tau_q,
    )  # (14)
    delta_r = rudder_from_moment(
        cp, u, (cp.Iy - cp.r5_Npq - cp.Ix) * p * q - cp.r3_Nv * u * v - cp.r4_Nr * u * r + (cp.Iz - cp.r5_Nrdot) * tau_r
    )  # (15)
    return T, delta_r, delta_s


@register_jitable
def lyapunov_v3(
    ex: Any,
    ey: Any,
    ez: Any,
    ephi: Any,
    eth: Any,
    epsi: Any,
    z_p: Any,
    z_u: Any,
    z_v: Any,
    z_w: Any,
    z_q: Any,
    z_r: Any,
) -> Any:
    """V3 of (45): half the sum of the squared tracking errors and error variables [mixed SI]."""
    return 0.5 * (
        ex * ex
        + ey * ey
        + ez * ez
        + ephi * ephi
        + eth * eth
        + epsi * epsi
        + z_p * z_p
        + z_u * z_u
        + z_v * z_v
        + z_w * z_w
        + z_q * z_q
        + z_r * z_r
    )
