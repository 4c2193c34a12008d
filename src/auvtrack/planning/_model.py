"""Model (6) and kinematics (2)-(5) written generically over arrays and dual numbers.

These are the planner's own twins of :func:`auvtrack.models.paper.paper_rhs`
(same equations, same corrections of the printed text, same constant-current
convention), vectorised over time samples and usable with
:class:`~auvtrack.planning._dual.Dual` so that time derivatives come out exactly.
The plan's residual report re-checks every sample against ``paper_rhs`` itself.

Tuples of components are used for vectors (``(u, v, w)``) and row tuples for
matrices, so that each component may be an array or a Dual.
"""

from __future__ import annotations

from . import _dual as D

__all__ = ["rotation", "rotate_T", "euler_rates", "model_rates", "input_gains"]


def rotation(phi, theta, psi):
    """J1(eta2) = Rzyx, eq. (3), as a tuple of rows (body -> NED)."""
    cf, sf = D.cos(phi), D.sin(phi)
    ct, st = D.cos(theta), D.sin(theta)
    cp, sp = D.cos(psi), D.sin(psi)
    return ((cp * ct, -1.0 * sp * cf + cp * st * sf, sp * sf + cp * cf * st),
            (sp * ct, cp * cf + sf * st * sp, -1.0 * cp * sf + st * sp * cf),
            (-1.0 * st, ct * sf, ct * cf))


def rotate_T(R, a):
    """R^T a (NED vector -> body components)."""
    return (R[0][0] * a[0] + R[1][0] * a[1] + R[2][0] * a[2],
            R[0][1] * a[0] + R[1][1] * a[1] + R[2][1] * a[2],
            R[0][2] * a[0] + R[1][2] * a[1] + R[2][2] * a[2])


def euler_rates(phi, theta, om):
    """eta2_dot = J2(eta2) nu2, eqs. (4), (5)."""
    p, q, r = om
    cf, sf = D.cos(phi), D.sin(phi)
    ct, st = D.cos(theta), D.sin(theta)
    a = sf * q + cf * r
    return (p + a * st / ct, cf * q - sf * r, a / ct)


def _has_current(P) -> bool:
    return bool(P.Vc_x != 0.0 or P.Vc_y != 0.0 or P.Vc_z != 0.0)


def model_rates(P, nu, om, R):
    """Body accelerations of model (6) with zero input, and the relative surge speed.

    Parameters
    ----------
    P : PaperParams
        :func:`auvtrack.models.paper.paper_params`.
    nu : tuple (u, v, w) [m/s]
    om : tuple (p, q, r) [rad/s]
    R : rows of J1(eta2)

    Returns
    -------
    tuple
        ``(udot, vdot, wdot, pdot, qdot, rdot, u_r)`` of (6a)-(6f) at tau = 0
        [m/s^2, rad/s^2], and u_r [m/s], the surge speed relative to the water.
    """
    u, v, w = nu
    p, q, r = om
    if _has_current(P):
        uc, vc, wc = rotate_T(R, (P.Vc_x, P.Vc_y, P.Vc_z))
    else:
        uc = vc = wc = 0.0
    ur, vr, wr = u - uc, v - vc, w - wc
    oxc_x = q * wc - r * vc
    oxc_y = r * uc - p * wc
    oxc_z = p * vc - q * uc
    m = P.m
    st = -1.0 * R[2][0]                 # sin(theta)
    ct_sf = R[2][1]                     # cos(theta) sin(phi)
    # (6a)
    udot = (-m * w * q + m * v * r + P.r3_Xwq * wr * q + P.r3_Xvr * vr * r
            + P.r2_Xuu * ur * ur + P.r2_Xvv * vr * vr + P.r3_Xudot * oxc_x) / (m - P.r3_Xudot)
    # (6b) (Y_vp -> Y_wp, Y_uv -> Y_v)
    vdot = (-m * u * r + m * w * p + P.r3_Yr * ur * r + P.r3_Ywp * wr * p
            + P.r2_Yv * ur * vr + P.r3_Yvdot * oxc_y) / (m - P.r3_Yvdot)
    # (6c) (Z_uw -> Z_w)
    wdot = (m * u * q - m * v * p + P.r3_Zq * ur * q + P.r3_Zvp * vr * p
            + P.r2_Zw * ur * wr + P.r3_Zwdot * oxc_z) / (m - P.r3_Zwdot)
    # (6d) (+ (Iy - Iz) q r)
    pdot = ((P.r5_Kqr + P.Iy - P.Iz) * q * r + P.r4_Kp * ur * p
            + P.zB_B * ct_sf) / (P.Ix - P.r5_Kpdot)
    # (6e) without the fin term (M_vw -> M_uw)
    qdot = ((P.r5_Mpr + P.Iz - P.Ix) * p * r + P.r4_Muq * ur * q + P.r3_Muw * ur * wr
            + P.zB_B * st) / (P.Iy - P.r5_Mqdot)
    # (6f) without the rudder term (N_qp -> N_pq)
    rdot = ((P.r5_Npq + P.Ix - P.Iy) * p * q + P.r3_Nv * ur * vr + P.r4_Nr * ur * r) / (P.Iz - P.r5_Nrdot)
    return udot, vdot, wdot, pdot, qdot, rdot, ur


def input_gains(P, ur):
    """d(udot)/dT, d(qdot)/d(delta_s) with delta_b = -delta_s, d(rdot)/d(delta_r) of (6a), (6e), (6f).

    The stern/bow moment is r3 u_r^2 (Mds - 2 Mdb) delta_s (NOTES.md), the rudder moment r3 u_r^2 Ndr delta_r.
    """
    return (1.0 / (P.m - P.r3_Xudot),
            ur * ur * (P.r3_Mds - 2.0 * P.r3_Mdb) / (P.Iy - P.r5_Mqdot),
            ur * ur * P.r3_Ndr / (P.Iz - P.r5_Nrdot))
