"""Independent second derivation of the printed backstepping law (Repoulias & Papadopoulos, Sec. III).

Written from the paper and the readings of ``docs/errata.md`` section 2 only, without reading the package's
``control/backstepping.py`` or the numba kernel.  Plain scalar python/numpy.

Method (differs from the package, which uses complex step): the alpha-dots are computed by
**forward-mode dual numbers with a single tangent equal to the time derivative**.  Every
state and reference entry is seeded with its own time derivative:

* reference entries with ``ref_dot``;
* v, w, p with model (6b), (6c), (6d) evaluated with the *controller's* parameters (no input
  enters these three equations);
* u with u_dot = tau_u (what (13) achieves on the controller's model), but only after
  tau_u is known: alpha_u is evaluated first with u_dot = NaN, and the NaN must not reach
  its derivative (checked: alpha_u does not depend on u);
* q and r with NaN: q_dot and r_dot depend on the fins, and no alpha depends on q or r
  (checked the same way: a NaN in alpha_q_dot or alpha_r_dot raises);
* x, y, z, phi, theta, psi with the kinematics (2)-(5).

Propagating the duals through alpha(x, ref) gives d alpha / dt exactly (to rounding).

Equations implemented (dimensional coefficients ``P[P_*]`` of ``paper_params``):

* (18) alpha_v2 = [alpha_p, alpha_q1, alpha_r1] = -J2^-1(eta2) (K2 + K3) eta2e;  z_p = p_e - alpha_p
* (20) alpha_up = tanh(p_e) c_p z_p
* (21) alpha_1 = [alpha_ueta1, alpha_v, alpha_w] = -J1^T(eta2) (K + K1) eta1e;  (22) alpha_u = alpha_up + alpha_ueta1
* (23) z_u, z_v, z_w
* (32) alpha_q2 = -c_q a_w u z_w,  (33) alpha_r2 = -c_r a_v u z_v,  (34), (35) alpha_q, alpha_r;  z_q, z_r
  with a_v = (r3 Yr - m) / (m - r3 Yvdot),  a_w = (r3 Zq + m) / (m - r3 Zwdot),  a_p = r4 Kp / (Ix - r5 Kpdot)
* (28) tau_u, (47) tau_q, (48) tau_r
* (13) T, (14) delta_s with delta_b = -delta_s (fin moment r3 u^2 (Mds - 2 Mdb) delta_s, M_uv -> M_uw),
  (15) delta_r (N_qp -> N_pq)
* (45) V3

Options (keyword ``mods``, all off = the printed law) exist only for the stability study in
``docs/printed-law-independent-check.md``; they are NOT proposals of the paper.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["Dual", "printed_law", "model6_rhs", "closed_loop_rhs", "GAIN_ORDER", "PAPER_GAINS"]

GAIN_ORDER = ("k", "k1", "k2", "k3", "c_zu1", "c_zu3", "c_zq1", "c_zq3", "c_zr1", "c_zr3", "c_p", "c_q", "c_r")
# Sec. IV: k = k1 = c_zu1 = 3, k2 = k3 = c_zq1 = 2, c_zu3 = c_zr1 = c_zr3 = c_zq3 = 1, c_p = c_r = 0.05, c_q = 0.1
PAPER_GAINS = np.array([3.0, 3.0, 2.0, 2.0, 3.0, 1.0, 2.0, 1.0, 1.0, 1.0, 0.05, 0.1, 0.05])


# ----------------------------------------------------------------------------- dual numbers
class Dual:
    """a + b eps, eps^2 = 0: value ``a`` and one tangent ``b`` (here: the time derivative)."""

    __slots__ = ("a", "b")

    def __init__(self, a, b=0.0):
        self.a = float(a)
        self.b = float(b)

    def __add__(self, o):
        return Dual(self.a + o.a, self.b + o.b) if isinstance(o, Dual) else Dual(self.a + o, self.b)

    __radd__ = __add__

    def __sub__(self, o):
        return Dual(self.a - o.a, self.b - o.b) if isinstance(o, Dual) else Dual(self.a - o, self.b)

    def __rsub__(self, o):
        return Dual(o - self.a, -self.b)

    def __neg__(self):
        return Dual(-self.a, -self.b)

    def __mul__(self, o):
        if isinstance(o, Dual):
            return Dual(self.a * o.a, self.a * o.b + self.b * o.a)
        return Dual(self.a * o, self.b * o)

    __rmul__ = __mul__

    def __truediv__(self, o):
        if isinstance(o, Dual):
            return Dual(self.a / o.a, (self.b * o.a - self.a * o.b) / (o.a * o.a))
        return Dual(self.a / o, self.b / o)

    def __rtruediv__(self, o):
        return Dual(o / self.a, -o * self.b / (self.a * self.a))

    def __pow__(self, n):
        assert isinstance(n, int)
        return Dual(self.a**n, n * self.a ** (n - 1) * self.b)


def _sin(x):
    return Dual(math.sin(x.a), math.cos(x.a) * x.b) if isinstance(x, Dual) else math.sin(x)


def _cos(x):
    return Dual(math.cos(x.a), -math.sin(x.a) * x.b) if isinstance(x, Dual) else math.cos(x)


def _tan(x):
    if isinstance(x, Dual):
        t = math.tan(x.a)
        return Dual(t, (1.0 + t * t) * x.b)
    return math.tan(x)


def _tanh(x):
    if isinstance(x, Dual):
        t = math.tanh(x.a)
        return Dual(t, (1.0 - t * t) * x.b)
    return math.tanh(x)


def _val(x):
    return x.a if isinstance(x, Dual) else float(x)


def _der(x):
    return x.b if isinstance(x, Dual) else 0.0


# ----------------------------------------------------------------------------- kinematics
def _J1(phi, th, psi):
    """Eq. (3): zyx rotation body -> NED (docs/errata.md section 2: the text's 'xyz' is the usual zyx)."""
    cf, sf, ct, st, cp, sp = _cos(phi), _sin(phi), _cos(th), _sin(th), _cos(psi), _sin(psi)
    return (
        (cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st),
        (sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf),
        (-st, ct * sf, ct * cf),
    )


def _J2(phi, th):
    """Eq. (5)."""
    cf, sf, ct, tt = _cos(phi), _sin(phi), _cos(th), _tan(th)
    return ((1.0, sf * tt, cf * tt), (0.0, cf, -sf), (0.0, sf / ct, cf / ct))


def _J2inv(phi, th):
    """Inverse of (5): omega = J2^-1 eta2_dot (standard Euler-rate -> body-rate map)."""
    cf, sf, ct, st = _cos(phi), _sin(phi), _cos(th), _sin(th)
    return ((1.0, 0.0, -st), (0.0, cf, ct * sf), (0.0, -sf, ct * cf))


def _mv(M, v):
    return tuple(M[i][0] * v[0] + M[i][1] * v[1] + M[i][2] * v[2] for i in range(3))


def _mtv(M, v):
    return tuple(M[0][i] * v[0] + M[1][i] * v[1] + M[2][i] * v[2] for i in range(3))


# ----------------------------------------------------------------------------- model (6)
def model6_rhs(x, tau, P):
    """Model (6) + kinematics (2)-(5), no current, docs/errata.md section 2 corrections; x may hold Duals.

    tau = (T, delta_r, delta_s, delta_b).  Returns a 12-tuple.
    """
    u, v, w, p, q, r, _, _, _, phi, th, psi = x
    T, dr, ds, db = tau
    m = P.m
    udot = ((P.r3_Xwq - m) * w * q + (P.r3_Xvr + m) * v * r + P.r2_Xuu * u * u + P.r2_Xvv * v * v + T) / (
        m - P.r3_Xudot
    )
    vdot = ((P.r3_Yr - m) * u * r + (P.r3_Ywp + m) * w * p + P.r2_Yv * u * v) / (m - P.r3_Yvdot)
    wdot = ((P.r3_Zq + m) * u * q + (P.r3_Zvp - m) * v * p + P.r2_Zw * u * w) / (m - P.r3_Zwdot)
    pdot = ((P.r5_Kqr + P.Iy - P.Iz) * q * r + P.r4_Kp * u * p + P.zB_B * _cos(th) * _sin(phi)) / (P.Ix - P.r5_Kpdot)
    qdot = (
        (P.r5_Mpr + P.Iz - P.Ix) * p * r
        + P.r4_Muq * u * q
        + P.r3_Muw * u * w
        + u * u * (P.r3_Mds * ds + 2.0 * P.r3_Mdb * db)
        + P.zB_B * _sin(th)
    ) / (P.Iy - P.r5_Mqdot)
    rdot = ((P.r5_Npq + P.Ix - P.Iy) * p * q + P.r3_Nv * u * v + P.r4_Nr * u * r + u * u * P.r3_Ndr * dr) / (
        P.Iz - P.r5_Nrdot
    )
    eta1dot = _mv(_J1(phi, th, psi), (u, v, w))
    eta2dot = _mv(_J2(phi, th), (p, q, r))
    return (udot, vdot, wdot, pdot, qdot, rdot) + eta1dot + eta2dot


# ----------------------------------------------------------------------------- the law
def _coeffs(P):
    m = P.m
    a_v = (P.r3_Yr - m) / (m - P.r3_Yvdot)
    a_w = (P.r3_Zq + m) / (m - P.r3_Zwdot)
    a_p = P.r4_Kp / (P.Ix - P.r5_Kpdot)
    return a_v, a_w, a_p


def _stage1(s, rf, P, G, mods):
    """alpha_u and everything it needs: (18), (20)-(23).  s, rf: 12 entries (floats or Duals)."""
    k, k1, k2, k3 = G[0], G[1], G[2], G[3]
    c_p = G[10]
    u, v, w, p, q, r, x, y, z, phi, th, psi = s
    e = [s[i] - rf[i] for i in range(12)]
    eta1e, eta2e = e[6:9], e[9:12]
    # (18)
    a_v2 = _mv(_J2inv(phi, th), [-(k2 + k3) * c for c in eta2e])
    alpha_p, alpha_q1, alpha_r1 = a_v2
    pe = e[3]
    z_p = pe - alpha_p
    # (20)
    alpha_up = _tanh(pe) * c_p * z_p
    # (21): alpha_1 = -J1^T (K + K1) eta1e
    J1 = _J1(phi, th, psi)
    kk = k + k1
    a1 = _mtv(J1, [-kk * c for c in eta1e])
    alpha_ueta1, alpha_v, alpha_w = a1
    if mods.get("alpha_v_scale") is not None:
        alpha_v = mods["alpha_v_scale"] * alpha_v
    # (22), (23)
    alpha_u = alpha_up + alpha_ueta1
    z_u = e[0] - alpha_u
    z_v = e[1] - alpha_v
    z_w = e[2] - alpha_w
    return dict(
        e=e,
        pe=pe,
        z_p=z_p,
        alpha_p=alpha_p,
        alpha_q1=alpha_q1,
        alpha_r1=alpha_r1,
        alpha_u=alpha_u,
        alpha_v=alpha_v,
        alpha_w=alpha_w,
        z_u=z_u,
        z_v=z_v,
        z_w=z_w,
        J1=J1,
    )


def _stage2(st, s, P, G, mods):
    """(32)-(35): alpha_q, alpha_r."""
    c_q, c_r = G[11], G[12]
    a_v, a_w, _ = _coeffs(P)
    u = s[0]
    alpha_q2 = -c_q * a_w * u * st["z_w"] * mods.get("alpha_q2_sign", 1.0)  # (32)
    alpha_r2 = -c_r * a_v * u * st["z_v"] * mods.get("alpha_r2_sign", 1.0)  # (33)
    alpha_q = st["alpha_q1"] + alpha_q2  # (35)
    alpha_r = st["alpha_r1"] + alpha_r2  # (34)
    return alpha_q, alpha_r


def _seeded(x, ref, ref_dot, P, udot):
    """State and reference as Duals whose tangent is the time derivative along model (6)."""
    xd = model6_rhs(tuple(float(c) for c in x), (0.0, 0.0, 0.0, 0.0), P)  # inputs do not enter v,w,p,eta
    tang = list(xd)
    tang[0] = udot
    tang[4] = math.nan  # q_dot depends on delta_s: nothing may depend on q
    tang[5] = math.nan  # r_dot depends on delta_r: nothing may depend on r
    s = [Dual(x[i], tang[i]) for i in range(12)]
    rf = [Dual(ref[i], ref_dot[i]) for i in range(12)]
    return s, rf


def printed_law(x, ref, ref_dot, P, gains, *, mods=None, return_parts=False):
    """Unsaturated (T, delta_r, delta_s, delta_b) and V3 of the printed law, eqs. (13)-(15), (28), (47), (48), (45).

    Parameters
    ----------
    x, ref, ref_dot : (12,) arrays  (u, v, w, p, q, r, x, y, z, phi, theta, psi)
    P : packed parameters (``paper_params`` of the controller's vehicle)
    gains : (13,) in :data:`GAIN_ORDER`
    mods : dict, optional (stability study only): ``alpha_r2_sign``, ``alpha_q2_sign`` (+-1),
        ``zv_cross_sign`` (+1 printed: the "- a_v u z_v" of (48); -1 reverses it),
        ``zw_cross_sign`` (same for (47)), ``alpha_v_scale`` (multiplies alpha_v of (21)).
    """
    mods = {} if mods is None else mods
    x = np.asarray(x, float)
    ref = np.asarray(ref, float)
    ref_dot = np.asarray(ref_dot, float)
    G = np.asarray(gains, float)
    c_zu1, c_zu3, c_zq1, c_zq3, c_zr1, c_zr3 = G[4], G[5], G[6], G[7], G[8], G[9]
    a_v, a_w, a_p = _coeffs(P)
    m = P.m
    u, v, w, p, q, r = x[:6]
    phi, th = x[9], x[10]
    cf, sf, ct, tt = math.cos(phi), math.sin(phi), math.cos(th), math.tan(th)

    # ---- alpha_u and its time derivative (u_dot unknown yet: seeded NaN, must not propagate)
    s, rf = _seeded(x, ref, ref_dot, P, math.nan)
    st = _stage1(s, rf, P, G, mods)
    alpha_u_dot = _der(st["alpha_u"])
    if not math.isfinite(alpha_u_dot):
        raise AssertionError("alpha_u depends on u, q or r")
    e = [_val(c) for c in st["e"]]
    xe, ye, ze, phe, the, pse = e[6:12]
    cps, sps = math.cos(x[11]), math.sin(x[11])
    st_ = math.sin(th)
    z_u, z_p, pe = _val(st["z_u"]), _val(st["z_p"]), _val(st["pe"])

    # ---- (28)
    tau_u = (
        ref_dot[0]
        - c_zu1 * z_u
        - c_zu3 * z_u**3
        + alpha_u_dot
        - xe * cps * ct
        - ye * ct * sps
        + ze * st_
        - z_p * a_p * pe
    )

    # ---- alpha_q, alpha_r and their derivatives, now with u_dot = tau_u
    s, rf = _seeded(x, ref, ref_dot, P, tau_u)
    st2 = _stage1(s, rf, P, G, mods)
    alpha_q, alpha_r = _stage2(st2, s, P, G, mods)
    alpha_q_dot, alpha_r_dot = _der(alpha_q), _der(alpha_r)
    if not (math.isfinite(alpha_q_dot) and math.isfinite(alpha_r_dot)):
        raise AssertionError("alpha_q or alpha_r depends on q or r")
    z_v, z_w = _val(st2["z_v"]), _val(st2["z_w"])
    z_q = (q - ref[4]) - _val(alpha_q)
    z_r = (r - ref[5]) - _val(alpha_r)

    # ---- (47), (48)
    tau_q = (
        ref_dot[4]
        + alpha_q_dot
        - mods.get("zw_cross_sign", 1.0) * a_w * u * z_w
        - the * cf
        - pse * sf / ct
        - phe * sf * tt
        - c_zq1 * z_q
        - c_zq3 * z_q**3
    )
    tau_r = (
        ref_dot[5]
        + alpha_r_dot
        - mods.get("zv_cross_sign", 1.0) * a_v * u * z_v
        - pse * cf / ct
        + the * sf
        - phe * cf * tt
        - c_zr1 * z_r
        - c_zr3 * z_r**3
    )

    # ---- (13)-(15)
    T = (
        -((P.r3_Xwq - m) * w * q + (P.r3_Xvr + m) * v * r + P.r2_Xuu * u * u + P.r2_Xvv * v * v)
        + (m - P.r3_Xudot) * tau_u
    )
    ds = (
        ((P.Ix - P.r5_Mpr - P.Iz) * p * r - P.r4_Muq * u * q - P.r3_Muw * u * w - P.zB_B * st_)
        + (P.Iy - P.r5_Mqdot) * tau_q
    ) / (u * u * (P.r3_Mds - 2.0 * P.r3_Mdb))
    dr = (((P.Iy - P.r5_Npq - P.Ix) * p * q - P.r3_Nv * u * v - P.r4_Nr * u * r) + (P.Iz - P.r5_Nrdot) * tau_r) / (
        u * u * P.r3_Ndr
    )
    tau = np.array([T, dr, ds, -ds])

    # ---- (45)
    V3 = 0.5 * (
        xe * xe
        + ye * ye
        + ze * ze
        + phe * phe
        + the * the
        + pse * pse
        + z_p**2
        + z_u**2
        + z_v**2
        + z_w**2
        + z_q**2
        + z_r**2
    )
    if return_parts:
        parts = dict(
            tau_u=tau_u,
            tau_q=tau_q,
            tau_r=tau_r,
            z_u=z_u,
            z_v=z_v,
            z_w=z_w,
            z_p=z_p,
            z_q=z_q,
            z_r=z_r,
            alpha_u=_val(st["alpha_u"]),
            alpha_q=_val(alpha_q),
            alpha_r=_val(alpha_r),
            alpha_u_dot=alpha_u_dot,
            alpha_q_dot=alpha_q_dot,
            alpha_r_dot=alpha_r_dot,
            a_v=a_v,
            a_w=a_w,
            a_p=a_p,
        )
        return tau, V3, parts
    return tau, V3


def closed_loop_rhs(x, ref, ref_dot, P_plant, P_ctrl, gains, *, mods=None):
    """Model (6) (plant parameters) driven by the unsaturated law (controller parameters)."""
    tau, _ = printed_law(x, ref, ref_dot, P_ctrl, gains, mods=mods)
    return np.array(model6_rhs(tuple(float(c) for c in x), tuple(tau), P_plant))
