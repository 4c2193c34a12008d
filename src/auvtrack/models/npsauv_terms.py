"""The force terms of the full NPS AUV II model (items 2-7 of :mod:`auvtrack.models.npsauv`), one source
for numba, numpy and CasADi.

Each function is a plain ``register_jitable`` expression of floats: arithmetic, the parameter record
``P`` (:class:`~auvtrack.models.npsauv_params.NpsAuvParams`) and three math helpers looked up by name in
this module's namespace, :data:`MATH_HELPERS` = ``sqrt``, ``fabs``, ``sign`` (``math.sqrt``, ``abs`` and a
three-valued sign here).  :func:`npsauv_rhs_into` (numba kernel and Python entry point) calls them
directly; :func:`with_math` returns the same functions (same code objects) with those three names bound
to other implementations, which is how the NMPC evaluates the model on CasADi symbols
(:func:`auvtrack.control.nmpc_model.npsauv_rhs_symbolic`).  No branch and no clipping happens here: the
propeller-domain checks and the actuator-state clipping stay in ``npsauv_rhs_into``.

Operation order is that of ``npsauv.m`` as first transcribed (extraction of whole sub-expressions only),
so the compiled kernels give the same bits as before the split.
"""

from __future__ import annotations

import types
from collections.abc import Callable, Mapping
from math import sqrt
from typing import Any

from numba.extending import register_jitable

__all__ = [
    "MATH_HELPERS",
    "PROP_EPS",
    "CROSSFLOW_EPS",
    "sign",
    "current_in_body",
    "propeller_advance",
    "thrust_reduction",
    "control_forces",
    "crossflow_sums",
    "restoring_forces",
    "hydro_forces",
    "hydro_moments",
    "minv_apply",
    "actuator_rates",
    "with_math",
]

PROP_EPS = 1e-10
"""npsauv.m ``eps_prop``: added to u in the advance ratio and to the eps denominator [m/s, -]."""
CROSSFLOW_EPS = 1e-6
"""npsauv.m ``epsilon_drag``: added to the local cross-flow speed [m/s]."""

fabs = abs


@register_jitable(inline="always")
def sign(a: Any) -> Any:
    """sign(a) in {-1, 0, 1} (0 for NaN)."""
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return -1.0
    return 0.0


MATH_HELPERS: tuple[str, ...] = ("sqrt", "fabs", "sign")
"""The names :func:`with_math` rebinds."""


@register_jitable(inline="always")
def current_in_body(R: Any, P: Any) -> tuple[Any, Any, Any]:
    """nu_c = R_zyx^T V_c: the constant NED current ``(P.Vc_x, P.Vc_y, P.Vc_z)`` in body axes,
    ``(uc, vc, wc)``, with ``R`` the rows of eq. (3)."""
    (R00, R01, R02), (R10, R11, R12), (R20, R21, R22) = R
    Vx = P.Vc_x
    Vy = P.Vc_y
    Vz = P.Vc_z
    uc = R00 * Vx + R10 * Vy + R20 * Vz
    vc = R01 * Vx + R11 * Vy + R21 * Vz
    wc = R02 * Vx + R12 * Vy + R22 * Vz
    return uc, vc, wc


@register_jitable(inline="always")
def propeller_advance(ue: Any, n_p: Any, P: Any) -> tuple[Any, Any]:
    """Item (2), first half: ``(Xprop, Ct)`` with prop = k_adv n / ue, X_prop = Cd0 (|prop| prop - 1),
    Ct = k_thrust L^2 |prop| prop / 2; ``ue = u_r + 1e-10`` must be nonzero (the caller checks)."""
    L = P.L
    prop = P.k_adv * n_p / ue
    Xprop = P.Cd0 * (fabs(prop) * prop - 1.0)
    Ct = P.k_thrust * L * L * fabs(prop) * prop / 2.0
    return Xprop, Ct


@register_jitable(inline="always")
def thrust_reduction(Ct: Any, n_p: Any, ue: Any, P: Any) -> Any:
    """Item (2), second half: eps = -1 + sign(n)/sign(ue) (sqrt(Ct + 1) - 1) / (sqrt(Ct1 + 1) - 1 + 1e-10),
    Ct1 = k_thrust L^2 / 2; needs Ct >= -1 (the caller checks)."""
    L = P.L
    Ct1 = P.k_thrust * L * L / 2.0
    return -1.0 + sign(n_p) / sign(ue) * (sqrt(Ct + 1.0) - 1.0) / (sqrt(Ct1 + 1.0) - 1.0 + PROP_EPS)


@register_jitable(inline="always")
def control_forces(
    P: Any, u_r: Any, v_r: Any, w_r: Any, p: Any, q: Any, r: Any, d: Any, eps: Any, Xprop: Any
) -> tuple[Any, Any, Any, Any, Any, Any]:
    """Item (3): tau_c (6,) from the fin angles ``d = (d_r, d_s, d_bp, d_bs)``, eps and X_prop (npsauv.m)."""
    d_r, d_s, d_bp, d_bs = d
    r2 = P.r2
    r3 = P.r3
    r4 = P.r4
    tau1 = (
        r3 * (P.Xrdr * u_r * r * d_r + (P.Xqds * d_s + P.Xqdb * d_bp + P.Xqdb * d_bs) * u_r * q)
        + r2
        * (
            P.Xvdr * u_r * v_r * d_r
            + (P.Xwds * d_s + P.Xwdb * d_bs + P.Xwdb * d_bp) * u_r * w_r
            + (P.Xdsds * d_s * d_s + P.Xdrdr * d_r * d_r) * u_r * u_r
        )
        + r3 * P.Xqdsn * u_r * q * d_s * eps
        + r2 * (P.Xwdsn * u_r * w_r * d_s + P.Xdsdsn * u_r * u_r * d_s * d_s) * eps
        + r2 * u_r * u_r * Xprop
    )
    tau2 = r2 * P.Ydr * u_r * u_r * d_r
    tau3 = (
        r2 * u_r * u_r * (P.Zds * d_s + P.Zdb * d_bs + P.Zdb * d_bp)
        + r3 * P.Zqn * u_r * q * eps
        + r2 * (P.Zwn * u_r * w_r + P.Zdsn * u_r * u_r * d_s) * eps
    )
    tau4 = r4 * P.Kpn * u_r * p * eps + r3 * u_r * u_r * u_r * P.Kprop + r3 * u_r * u_r * (P.Kdb * d_bp + P.Kdb * d_bs)
    tau5 = (
        r4 * P.Mqn * u_r * q * eps
        + r3 * (P.Mwn * w_r * u_r + P.Mdsn * u_r * u_r * d_s) * eps
        + r3 * u_r * u_r * (P.Mds * d_s + P.Mdb * d_bp + P.Mdb * d_bs)
    )
    tau6 = r3 * u_r * u_r * P.Nprop + r3 * u_r * u_r * P.Ndr * d_r
    return tau1, tau2, tau3, tau4, tau5, tau6


@register_jitable  # not inlined: numba's IR inliner warns on the strip loop (pytest turns warnings into errors)
def crossflow_sums(P: Any, v_r: Any, w_r: Any, q: Any, r: Any) -> tuple[Any, Any, Any, Any]:
    """Item (5): the strip sums C_y, C_z, C_m, C_n of the cross-flow drag over x_k = -L/2 + k dx,
    k = 0..n_strips (the forces are -rho/2 times them)."""
    L = P.L
    Cdy = P.Cdy
    Cdz = P.Cdz
    Hx = P.Hx
    Bx = P.Bx
    dx = P.dx_strip
    s_cfm = P.s_cfm
    Cy = 0.0
    Cz = 0.0
    Cm = 0.0
    Cn = 0.0
    for k in range(int(P.n_strips) + 1):
        xL = -L / 2.0 + k * dx
        a = v_r + xL * r
        b = w_r - xL * q
        Ucf = sqrt(a * a + b * b) + CROSSFLOW_EPS
        drag = Cdy * Hx * a * a + Cdz * Bx * b * b
        c = dx * drag / Ucf
        Cy += c * a
        Cz += c * b
        Cm += c * (s_cfm * w_r + xL * q) * xL
        Cn += c * a * xL
    return Cy, Cz, Cm, Cn


@register_jitable(inline="always")
def restoring_forces(P: Any, cf: Any, sf: Any, ct: Any, st: Any) -> tuple[Any, Any, Any, Any, Any, Any]:
    """Item (6): g(eta) (6,) of Fossen's ``gvect`` (the force is -g)."""
    W = P.W
    B = P.B
    xG = P.xG
    yG = P.yG
    zG = P.zG
    xB = P.xB
    yB = P.yB
    zB = P.zB
    g0 = (W - B) * st
    g1 = -(W - B) * ct * sf
    g2 = -(W - B) * ct * cf
    g3 = -(yG * W - yB * B) * ct * cf + (zG * W - zB * B) * ct * sf
    g4 = (zG * W - zB * B) * st + (xG * W - xB * B) * ct * cf
    g5 = -(xG * W - xB * B) * ct * sf - (yG * W - yB * B) * st
    return g0, g1, g2, g3, g4, g5


@register_jitable(inline="always")
def hydro_forces(P: Any, u_r: Any, v_r: Any, w_r: Any, p: Any, q: Any, r: Any) -> tuple[Any, Any, Any]:
    """Item (4), forces: X_h, Y_h, Z_h, Healey & Lienard hydrodynamics plus rigid-body Coriolis."""
    L = P.L
    r2 = P.r2
    r3 = P.r3
    r4 = P.r4
    mass = P.mass
    m = P.m_nd
    xG = P.xG
    yG = P.yG
    zG = P.zG
    X_h = (
        r2 * (P.Xvv * v_r * v_r + P.Xww * w_r * w_r)
        + r3 * ((m + P.Xvr) * v_r * r + (P.Xwq - m) * w_r * q + P.Xvp * v_r * p)
        + r4
        * (
            (m * xG / L + P.Xqq) * q * q
            + (m * xG / L + P.Xrr) * r * r
            - m * yG / L * p * q
            + (P.Xpr - m * zG / L) * p * r
            + P.Xpp * p * p
        )
    )
    Y_h = (
        r2 * (P.Yv * u_r * v_r + P.Yvw * v_r * w_r)
        + r3 * (P.Yp * u_r * p + P.Yr * u_r * r + P.Yvq * v_r * q + P.Ywp * w_r * p + P.Ywr * w_r * r)
        + r4 * (P.Ypq * p * q + P.Yqr * q * r)
        - mass * (u_r * r - w_r * p + xG * p * q - yG * (p * p + r * r) + zG * q * r)
    )
    Z_h = (
        r2 * (P.Zw * w_r * u_r + P.Zvv * v_r * v_r)
        + r3 * (P.Zq * u_r * q + P.Zvp * v_r * p + P.Zvr * v_r * r)
        + r4 * (P.Zpp * p * p + P.Zpr * p * r + P.Zrr * r * r)
        + P.s_heave * mass * (v_r * p - u_r * q + xG * p * r + yG * q * r - zG * (p * p + q * q))
    )
    return X_h, Y_h, Z_h


@register_jitable(inline="always")
def hydro_moments(P: Any, u_r: Any, v_r: Any, w_r: Any, p: Any, q: Any, r: Any) -> tuple[Any, Any, Any]:
    """Item (4), moments: K_h, M_h, N_h, Healey & Lienard hydrodynamics plus rigid-body Coriolis."""
    r3 = P.r3
    r4 = P.r4
    r5 = P.r5
    mass = P.mass
    xG = P.xG
    yG = P.yG
    zG = P.zG
    Ix = P.Ix
    Iy = P.Iy
    Iz = P.Iz
    Ixy = P.Ixy
    Iyz = P.Iyz
    Ixz = P.Ixz
    K_h = (
        r3 * (P.Kv * u_r * v_r + P.Kvw * v_r * w_r)
        + r4 * (P.Kp * u_r * p + P.Kr * u_r * r + P.Kvq * v_r * q + P.Kwp * w_r * p + P.Kwr * w_r * r)
        + r5 * (P.Kpq * p * q + P.Kqr * q * r)
        + (Iy - Iz) * q * r
        - Ixy * p * r
        - (r * r - q * q) * Iyz
        + Ixz * p * q
        - mass * (yG * (v_r * p - u_r * q) - zG * (u_r * r - w_r * p))
    )
    M_h = (
        r3 * (P.Muw * u_r * w_r + P.Mvv * v_r * v_r)
        + r4 * (P.Muq * u_r * q + P.Mvp * v_r * p + P.Mvr * v_r * r)
        + r5 * (P.Mpp * p * p + P.Mpr * p * r + P.Mrr * r * r)
        - P.s_pitch * (Iz - Ix) * p * r
        + Ixy * q * r
        - Iyz * p * q
        - (p * p - r * r) * Ixz
        + mass * (xG * (v_r * p - u_r * q) - zG * (w_r * q - v_r * r))
    )
    N_h = (
        r3 * (P.Nv * u_r * v_r + P.Nvw * v_r * w_r)
        + r4 * (P.Np * u_r * p + P.Nr * u_r * r + P.Nvq * v_r * q + P.Nwp * w_r * p + P.Nwr * w_r * r)
        + r5 * (P.Npq * p * q + P.Nqr * q * r)
        + (Ix - Iy) * p * q
        + (p * p - q * q) * Ixy
        + Iyz * p * r
        - Ixz * q * r
        - mass * (xG * (u_r * r - w_r * p) - yG * (w_r * q - v_r * r))
    )
    return K_h, M_h, N_h


@register_jitable(inline="always")
def minv_apply(P: Any, t0: Any, t1: Any, t2: Any, t3: Any, t4: Any, t5: Any) -> tuple[Any, Any, Any, Any, Any, Any]:
    """Item (7): M^-1 tau (6,) with the constant inverse mass matrix ``P.Minv_ij``."""
    a0 = P.Minv_00 * t0 + P.Minv_01 * t1 + P.Minv_02 * t2 + P.Minv_03 * t3 + P.Minv_04 * t4 + P.Minv_05 * t5
    a1 = P.Minv_10 * t0 + P.Minv_11 * t1 + P.Minv_12 * t2 + P.Minv_13 * t3 + P.Minv_14 * t4 + P.Minv_15 * t5
    a2 = P.Minv_20 * t0 + P.Minv_21 * t1 + P.Minv_22 * t2 + P.Minv_23 * t3 + P.Minv_24 * t4 + P.Minv_25 * t5
    a3 = P.Minv_30 * t0 + P.Minv_31 * t1 + P.Minv_32 * t2 + P.Minv_33 * t3 + P.Minv_34 * t4 + P.Minv_35 * t5
    a4 = P.Minv_40 * t0 + P.Minv_41 * t1 + P.Minv_42 * t2 + P.Minv_43 * t3 + P.Minv_44 * t4 + P.Minv_45 * t5
    a5 = P.Minv_50 * t0 + P.Minv_51 * t1 + P.Minv_52 * t2 + P.Minv_53 * t3 + P.Minv_54 * t4 + P.Minv_55 * t5
    return a0, a1, a2, a3, a4, a5


@register_jitable(inline="always")
def actuator_rates(ui: Any, a: Any, P: Any) -> tuple[Any, Any, Any, Any, Any]:
    """Item (1): a_dot = (ui - a) / T for the four fins (T_fin) and the shaft (T_prop)."""
    d_r, d_s, d_bp, d_bs, n_a = a
    Tf = P.T_fin
    return (
        (ui[0] - d_r) / Tf,
        (ui[1] - d_s) / Tf,
        (ui[2] - d_bp) / Tf,
        (ui[3] - d_bs) / Tf,
        (ui[4] - n_a) / P.T_prop,
    )


_TERMS = tuple(
    name for name in __all__ if name not in ("MATH_HELPERS", "PROP_EPS", "CROSSFLOW_EPS", "sign", "with_math")
)


def with_math(sqrt: Callable[[Any], Any], fabs: Callable[[Any], Any], sign: Callable[[Any], Any]) -> Mapping[str, Any]:
    """This module's term functions with ``sqrt``, ``fabs``, ``sign`` bound to the given implementations.

    The functions share the code objects of the ones above (one source); only the three helper
    names resolve differently.  E.g. ``with_math(ca.sqrt, ca.fabs, ca.sign)["control_forces"]``
    evaluates item (3) on CasADi symbols.  Returns a mapping name -> function for the names in
    ``__all__`` that are term functions.
    """
    namespace = dict(globals())
    namespace.update(sqrt=sqrt, fabs=fabs, sign=sign)
    out: dict[str, Any] = {}
    for name in _TERMS:
        f = namespace[name]
        out[name] = types.FunctionType(f.__code__, namespace, f.__name__, f.__defaults__, f.__closure__)
    return types.MappingProxyType(out)
