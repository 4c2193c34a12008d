"""Model (6) and kinematics (2)-(5) written generically over arrays and dual numbers.

These are the planner's own twins of ``auvtrack.models.paper.paper_rhs()``
(same equations, same corrections of the printed text, same constant-current
convention), vectorised over time samples and usable with
``Dual`` so that time derivatives come out exactly.
The plan's residual report re-checks every sample against ``paper_rhs`` itself.

Tuples of components are used for vectors (``(u, v, w)``) and row tuples for
matrices, so that each component may be an array or a Dual.
"""

from __future__ import annotations

from . import _dual as D
from ..models.paper import (
    P_IX, P_IY, P_IZ, P_KA, P_KP, P_KQR, P_M, P_MA, P_MDB, P_MDS, P_MPR, P_MUQ, P_MUW,
    P_NA, P_NDR, P_NPQ, P_NR, P_NV, P_VCX, P_VCY, P_VCZ, P_XA, P_XUU, P_XVR, P_XVV, P_XWQ,
    P_YA, P_YR, P_YV, P_YWP, P_ZA, P_ZBB, P_ZQ, P_ZVP, P_ZW,
)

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
    return bool(P[P_VCX] != 0.0 or P[P_VCY] != 0.0 or P[P_VCZ] != 0.0)


def model_rates(P, nu, om, R):
    """Body accelerations of model (6) with zero input, and the relative surge speed.

    Parameters
    ----------
    P : (N_PAPER_PARAMS,) array
        ``auvtrack.models.paper.pack_paper_params()``.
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
        uc, vc, wc = rotate_T(R, (P[P_VCX], P[P_VCY], P[P_VCZ]))
    else:
        uc = vc = wc = 0.0
    ur, vr, wr = u - uc, v - vc, w - wc
    oxc_x = q * wc - r * vc
    oxc_y = r * uc - p * wc
    oxc_z = p * vc - q * uc
    m = P[P_M]
    st = -1.0 * R[2][0]                 # sin(theta)
    ct_sf = R[2][1]                     # cos(theta) sin(phi)
    # (6a)
    udot = (-m * w * q + m * v * r + P[P_XWQ] * wr * q + P[P_XVR] * vr * r
            + P[P_XUU] * ur * ur + P[P_XVV] * vr * vr + P[P_XA] * oxc_x) / (m - P[P_XA])
    # (6b) (Y_vp -> Y_wp, Y_uv -> Y_v)
    vdot = (-m * u * r + m * w * p + P[P_YR] * ur * r + P[P_YWP] * wr * p
            + P[P_YV] * ur * vr + P[P_YA] * oxc_y) / (m - P[P_YA])
    # (6c) (Z_uw -> Z_w)
    wdot = (m * u * q - m * v * p + P[P_ZQ] * ur * q + P[P_ZVP] * vr * p
            + P[P_ZW] * ur * wr + P[P_ZA] * oxc_z) / (m - P[P_ZA])
    # (6d) (+ (Iy - Iz) q r)
    pdot = ((P[P_KQR] + P[P_IY] - P[P_IZ]) * q * r + P[P_KP] * ur * p
            + P[P_ZBB] * ct_sf) / (P[P_IX] - P[P_KA])
    # (6e) without the fin term (M_vw -> M_uw)
    qdot = ((P[P_MPR] + P[P_IZ] - P[P_IX]) * p * r + P[P_MUQ] * ur * q + P[P_MUW] * ur * wr
            + P[P_ZBB] * st) / (P[P_IY] - P[P_MA])
    # (6f) without the rudder term (N_qp -> N_pq)
    rdot = ((P[P_NPQ] + P[P_IX] - P[P_IY]) * p * q + P[P_NV] * ur * vr + P[P_NR] * ur * r) / (P[P_IZ] - P[P_NA])
    return udot, vdot, wdot, pdot, qdot, rdot, ur


def input_gains(P, ur):
    """d(udot)/dT, d(qdot)/d(delta_s) with delta_b = -delta_s, d(rdot)/d(delta_r) of (6a), (6e), (6f).

    The stern/bow moment is r3 u_r^2 (Mds - 2 Mdb) delta_s (docs/errata.md section 2), the rudder moment
    r3 u_r^2 Ndr delta_r.
    """
    return (1.0 / (P[P_M] - P[P_XA]),
            ur * ur * (P[P_MDS] - 2.0 * P[P_MDB]) / (P[P_IY] - P[P_MA]),
            ur * ur * P[P_NDR] / (P[P_IZ] - P[P_NA]))
