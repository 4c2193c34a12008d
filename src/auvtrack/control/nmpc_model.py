"""Prediction model of the NMPC controller: model (6) with shaft and fin servos, as CasADi expressions.

Symbolic (CasADi) form of :func:`auvtrack.models.paper.paper_rhs`, needed for the derivatives of the
multiple-shooting constraints: the model's own generic source evaluated on CasADi symbols;
``tests/unit/test_nmpc.py`` checks it against the numpy model (6) to 1e-10 at random states.  CasADi is imported by the caller (:mod:`auvtrack.control.nmpc`) and passed in
as ``ca``, so importing this module never needs CasADi.

Augmented state (:data:`NMPC_STATE_LABELS`, 15 entries): the 12 states of (6), then the fin and shaft
actuator states ``delta_r, delta_s`` [rad] and ``n_rel = n / n_max`` [-] (shaft speed scaled by its
limit).  Input (:data:`NMPC_INPUT_LABELS`): the commands ``n_rel_cmd, delta_r_cmd, delta_s_cmd``.
The bow planes are tied as in the paper (delta_b = -delta_s).

* Servos: first-order, ``delta_dot = (delta_cmd - delta) / T_fin``, ``n_dot = (n_cmd - n) / T_n``
  (npsauv.m, item 1 of ``models.npsauv``).
* Thrust: T = r2 Cd0 k^2 n |n| (npsauv.m propeller, ``models.npsauv.shaft_speed_from_thrust``:
  T = r2 Cd0 u^2 |prop| prop with prop = k n / u), n [rad/s].  With Cd0 = -X_uu of the model, the
  propeller balances the hull drag r2 X_uu u^2 at n = u / k for any Cd0.
* Disturbance: a constant acceleration ``d`` (6,) added to (u, v, w, p, q, r)_dot, estimated by the
  controller (offset-free MPC, Pannocchia & Rawlings, AIChE J. 49(2), 2003).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

from ..models.kinematics import J1_trig, J2_apply_trig
from ..models.paper import PaperParams, paper_body_rates

__all__ = [
    "NMPC_INPUT_LABELS",
    "NMPC_STATE_LABELS",
    "N_D",
    "N_U",
    "N_X",
    "ActuatorModel",
    "augmented_rhs_symbolic",
    "paper_rhs_symbolic",
    "thrust_from_shaft",
]

NMPC_STATE_LABELS: tuple[str, ...] = (
    "u",
    "v",
    "w",
    "p",
    "q",
    "r",
    "x",
    "y",
    "z",
    "phi",
    "theta",
    "psi",
    "delta_r",
    "delta_s",
    "n_rel",
)
NMPC_INPUT_LABELS: tuple[str, ...] = ("n_rel_cmd", "delta_r_cmd", "delta_s_cmd")
N_X = len(NMPC_STATE_LABELS)
N_U = len(NMPC_INPUT_LABELS)
N_D = 6


class ActuatorModel(NamedTuple):
    """Servo and propeller data of the prediction model (SI, rad/s for the shaft)."""

    fin_time_constant_s: float
    shaft_time_constant_s: float
    shaft_max_rad_s: float  # n_max [rad/s]
    thrust_per_rad2_s2: float  # r2 Cd0 k^2 [N s^2]: T = thrust_per_rad2_s2 n |n|


def thrust_from_shaft(n_rad_s: Any, act: ActuatorModel, fabs: Any = abs) -> Any:
    """Net propulsion force of (6a) from the shaft speed: T = r2 Cd0 k^2 n |n| (npsauv.m propeller)."""
    return act.thrust_per_rad2_s2 * n_rad_s * fabs(n_rad_s)


def paper_rhs_symbolic(ca: Any, x: Any, tau: Any, P: Mapping[str, float]) -> Any:
    """x_dot of model (6) with kinematics (2)-(5), eqs. (6a)-(6f), as a CasADi expression.

    Not a transcription: the one source of (6), :func:`auvtrack.models.paper.paper_body_rates`, and of
    (3)-(5), :mod:`auvtrack.models.kinematics`, evaluated on CasADi symbols (they are generic, arithmetic
    only).  ``P`` maps the fields of :class:`~auvtrack.models.paper.PaperParams` to values
    (``PaperParams._asdict()``).
    """
    rec = PaperParams(**P)
    u, v, w, p, q, r = (x[i] for i in range(6))
    phi, theta, psi = x[9], x[10], x[11]
    cf, sf, ct, st = ca.cos(phi), ca.sin(phi), ca.cos(theta), ca.sin(theta)
    R = J1_trig(cf, sf, ct, st, ca.cos(psi), ca.sin(psi))  # eq. (3)
    body = paper_body_rates(rec, u, v, w, p, q, r, R, ct, sf, st, tau[0], tau[1], tau[2], tau[3])[:6]  # (6a)-(6f)
    pos_dot = [row[0] * u + row[1] * v + row[2] * w for row in R]  # (2)
    eul_dot = J2_apply_trig(cf, sf, ct, st, p, q, r)  # (4), (5)
    return ca.vertcat(*body, *pos_dot, *eul_dot)


def augmented_rhs_symbolic(ca: Any, xa: Any, ua: Any, d: Any, P: dict[str, float], act: ActuatorModel) -> Any:
    """x_dot (15,) of the prediction model: (6) driven by the servo states, plus the servos and ``d``."""
    n = xa[14] * act.shaft_max_rad_s
    tau = ca.vertcat(thrust_from_shaft(n, act, ca.fabs), xa[12], xa[13], -xa[13])
    f12 = paper_rhs_symbolic(ca, xa[:12], tau, P)
    servo = ca.vertcat(
        (ua[1] - xa[12]) / act.fin_time_constant_s,
        (ua[2] - xa[13]) / act.fin_time_constant_s,
        (ua[0] - xa[14]) / act.shaft_time_constant_s,
    )
    return ca.vertcat(f12[:6] + d, f12[6:], servo)


def shaft_rad_s(rpm: float) -> float:
    """rpm -> rad/s."""
    return rpm * 2.0 * math.pi / 60.0


def npsauv_rhs_symbolic(ca: Any, x: Any, ui: Any, P: dict[str, float]) -> Any:
    """x_dot (17,) of the full NPS AUV II (MSS npsauv.m) as a CasADi expression.

    Same equations (items 1-7 of :mod:`auvtrack.models.npsauv`), sign variant and current handling
    as :func:`auvtrack.models.npsauv.npsauv_rhs`; ``P`` maps
    the fields of :class:`~auvtrack.models.npsauv_params.NpsAuvParams` to values (``NpsAuvParams._asdict()``).  Two differences, both inactive
    while the commands stay within the actuator limits (which the NMPC enforces): the actuator
    states are not clipped (npsauv.m clips them to the limits), and the propeller-domain check
    (Ct < -1) is not made.
    """
    h = P
    u, v, w, p, q, r = (x[i] for i in range(6))
    phi, theta, psi = x[9], x[10], x[11]
    cf, sf, ct, st = ca.cos(phi), ca.sin(phi), ca.cos(theta), ca.sin(theta)
    R = _rzyx(ca, phi, theta, psi)
    nu_c = R.T @ ca.vertcat(P["Vc_x"], P["Vc_y"], P["Vc_z"])
    uc, vc, wc = nu_c[0], nu_c[1], nu_c[2]
    u_r, v_r, w_r = u - uc, v - vc, w - wc
    d_r, d_s, d_bp, d_bs, n_a = x[12], x[13], x[14], x[15], x[16]
    act_dot = ca.vertcat(
        (ui[0] - d_r) / P["T_fin"],
        (ui[1] - d_s) / P["T_fin"],
        (ui[2] - d_bp) / P["T_fin"],
        (ui[3] - d_bs) / P["T_fin"],
        (ui[4] - n_a) / P["T_prop"],
    )  # (1)
    n_p = n_a / 60.0 * 2.0 * math.pi
    L, r2, r3, r4, r5 = P["L"], P["r2"], P["r3"], P["r4"], P["r5"]
    mass, m = P["mass"], P["m_nd"]
    xG, yG, zG = P["xG"], P["yG"], P["zG"]
    ue = u_r + 1e-10  # PROP_EPS
    prop = P["k_adv"] * n_p / ue  # (2)
    Xprop = P["Cd0"] * (ca.fabs(prop) * prop - 1.0)
    Ct = P["k_thrust"] * L * L * ca.fabs(prop) * prop / 2.0
    Ct1 = P["k_thrust"] * L * L / 2.0
    eps = -1.0 + ca.sign(n_p) / ca.sign(ue) * (ca.sqrt(Ct + 1.0) - 1.0) / (math.sqrt(Ct1 + 1.0) - 1.0 + 1e-10)
    tau1 = (
        r3 * (h["Xrdr"] * u_r * r * d_r + (h["Xqds"] * d_s + h["Xqdb"] * d_bp + h["Xqdb"] * d_bs) * u_r * q)
        + r2
        * (
            h["Xvdr"] * u_r * v_r * d_r
            + (h["Xwds"] * d_s + h["Xwdb"] * d_bs + h["Xwdb"] * d_bp) * u_r * w_r
            + (h["Xdsds"] * d_s * d_s + h["Xdrdr"] * d_r * d_r) * u_r * u_r
        )
        + r3 * h["Xqdsn"] * u_r * q * d_s * eps
        + r2 * (h["Xwdsn"] * u_r * w_r * d_s + h["Xdsdsn"] * u_r * u_r * d_s * d_s) * eps
        + r2 * u_r * u_r * Xprop
    )  # (3)
    tau2 = r2 * h["Ydr"] * u_r * u_r * d_r
    tau3 = (
        r2 * u_r * u_r * (h["Zds"] * d_s + h["Zdb"] * d_bs + h["Zdb"] * d_bp)
        + r3 * h["Zqn"] * u_r * q * eps
        + r2 * (h["Zwn"] * u_r * w_r + h["Zdsn"] * u_r * u_r * d_s) * eps
    )
    tau4 = (
        r4 * h["Kpn"] * u_r * p * eps
        + r3 * u_r * u_r * u_r * h["Kprop"]
        + r3 * u_r * u_r * (h["Kdb"] * d_bp + h["Kdb"] * d_bs)
    )
    tau5 = (
        r4 * h["Mqn"] * u_r * q * eps
        + r3 * (h["Mwn"] * w_r * u_r + h["Mdsn"] * u_r * u_r * d_s) * eps
        + r3 * u_r * u_r * (h["Mds"] * d_s + h["Mdb"] * d_bp + h["Mdb"] * d_bs)
    )
    tau6 = r3 * u_r * u_r * h["Nprop"] + r3 * u_r * u_r * h["Ndr"] * d_r
    (Cy, Cz, Cm, Cn), g = _crossflow_and_restoring(ca, P, v_r, w_r, q, r, cf, sf, ct, st)  # (5), (6)
    Ix, Iy, Iz, Ixy, Iyz, Ixz = P["Ix"], P["Iy"], P["Iz"], P["Ixy"], P["Iyz"], P["Ixz"]
    X_h = (
        r2 * (h["Xvv"] * v_r * v_r + h["Xww"] * w_r * w_r)  # (4)
        + r3 * ((m + h["Xvr"]) * v_r * r + (h["Xwq"] - m) * w_r * q + h["Xvp"] * v_r * p)
        + r4
        * (
            (m * xG / L + h["Xqq"]) * q * q
            + (m * xG / L + h["Xrr"]) * r * r
            - m * yG / L * p * q
            + (h["Xpr"] - m * zG / L) * p * r
            + h["Xpp"] * p * p
        )
    )
    Y_h = (
        r2 * (h["Yv"] * u_r * v_r + h["Yvw"] * v_r * w_r)
        + r3 * (h["Yp"] * u_r * p + h["Yr"] * u_r * r + h["Yvq"] * v_r * q + h["Ywp"] * w_r * p + h["Ywr"] * w_r * r)
        + r4 * (h["Ypq"] * p * q + h["Yqr"] * q * r)
        - mass * (u_r * r - w_r * p + xG * p * q - yG * (p * p + r * r) + zG * q * r)
    )
    Z_h = (
        r2 * (h["Zw"] * w_r * u_r + h["Zvv"] * v_r * v_r)
        + r3 * (h["Zq"] * u_r * q + h["Zvp"] * v_r * p + h["Zvr"] * v_r * r)
        + r4 * (h["Zpp"] * p * p + h["Zpr"] * p * r + h["Zrr"] * r * r)
        + P["s_heave"] * mass * (v_r * p - u_r * q + xG * p * r + yG * q * r - zG * (p * p + q * q))
    )
    K_h = (
        r3 * (h["Kv"] * u_r * v_r + h["Kvw"] * v_r * w_r)
        + r4 * (h["Kp"] * u_r * p + h["Kr"] * u_r * r + h["Kvq"] * v_r * q + h["Kwp"] * w_r * p + h["Kwr"] * w_r * r)
        + r5 * (h["Kpq"] * p * q + h["Kqr"] * q * r)
        + (Iy - Iz) * q * r
        - Ixy * p * r
        - (r * r - q * q) * Iyz
        + Ixz * p * q
        - mass * (yG * (v_r * p - u_r * q) - zG * (u_r * r - w_r * p))
    )
    M_h = (
        r3 * (h["Muw"] * u_r * w_r + h["Mvv"] * v_r * v_r)
        + r4 * (h["Muq"] * u_r * q + h["Mvp"] * v_r * p + h["Mvr"] * v_r * r)
        + r5 * (h["Mpp"] * p * p + h["Mpr"] * p * r + h["Mrr"] * r * r)
        - P["s_pitch"] * (Iz - Ix) * p * r
        + Ixy * q * r
        - Iyz * p * q
        - (p * p - r * r) * Ixz
        + mass * (xG * (v_r * p - u_r * q) - zG * (w_r * q - v_r * r))
    )
    N_h = (
        r3 * (h["Nv"] * u_r * v_r + h["Nvw"] * v_r * w_r)
        + r4 * (h["Np"] * u_r * p + h["Nr"] * u_r * r + h["Nvq"] * v_r * q + h["Nwp"] * w_r * p + h["Nwr"] * w_r * r)
        + r5 * (h["Npq"] * p * q + h["Nqr"] * q * r)
        + (Ix - Iy) * p * q
        + (p * p - q * q) * Ixy
        + Iyz * p * r
        - Ixz * q * r
        - mass * (xG * (u_r * r - w_r * p) - yG * (w_r * q - v_r * r))
    )
    tau = ca.vertcat(
        tau1 + X_h - g[0],
        tau2 + Y_h - Cy - g[1],
        tau3 + Z_h - Cz - g[2],
        tau4 + K_h - g[3],
        tau5 + M_h - Cm - g[4],
        tau6 + N_h - Cn - g[5],
    )
    Minv = ca.DM([[P[f"Minv_{i}{j}"] for j in range(6)] for i in range(6)])
    nu_dot = Minv @ tau  # (7)
    dnc = ca.vertcat(vc * r - wc * q, wc * p - uc * r, uc * q - vc * p)
    tt = st / ct
    eta_dot = ca.vertcat(
        R @ ca.vertcat(u, v, w), p + sf * tt * q + cf * tt * r, cf * q - sf * r, sf / ct * q + cf / ct * r
    )
    return ca.vertcat(nu_dot[:3] + dnc, nu_dot[3:], eta_dot, act_dot)


def _crossflow_and_restoring(
    ca: Any, P: dict[str, float], v_r: Any, w_r: Any, q: Any, r: Any, cf: Any, sf: Any, ct: Any, st: Any
) -> tuple[list[Any], list[Any]]:
    """Items (5) and (6) of ``models.npsauv``: strip-theory cross-flow terms (-rho/2 C_y, C_z, C_m, C_n
    as forces on Y, Z, M, N) and the restoring forces g(eta) (6,)."""
    L = P["L"]
    Cy = Cz = Cm = Cn = 0.0
    for k in range(int(P["n_strips"]) + 1):
        xL = -L / 2.0 + k * P["dx_strip"]
        a = v_r + xL * r
        b = w_r - xL * q
        c = P["dx_strip"] * (P["Cdy"] * P["Hx"] * a * a + P["Cdz"] * P["Bx"] * b * b) / (ca.sqrt(a * a + b * b) + 1e-6)
        Cy += c * a
        Cz += c * b
        Cm += c * (P["s_cfm"] * w_r + xL * q) * xL
        Cn += c * a * xL
    half_rho = P["rho"] / 2.0
    W, B, xG, yG, zG = P["W"], P["B"], P["xG"], P["yG"], P["zG"]
    xB, yB, zB = P["xB"], P["yB"], P["zB"]
    g = [
        (W - B) * st,
        -(W - B) * ct * sf,
        -(W - B) * ct * cf,
        -(yG * W - yB * B) * ct * cf + (zG * W - zB * B) * ct * sf,
        (zG * W - zB * B) * st + (xG * W - xB * B) * ct * cf,
        -(xG * W - xB * B) * ct * sf - (yG * W - yB * B) * st,
    ]
    return [half_rho * Cy, half_rho * Cz, half_rho * Cm, half_rho * Cn], g


def _rzyx(ca: Any, phi: Any, theta: Any, psi: Any) -> Any:
    """Rzyx(phi, theta, psi), eq. (3), as a CasADi matrix (rows from :func:`auvtrack.models.kinematics.J1_trig`)."""
    rows = J1_trig(ca.cos(phi), ca.sin(phi), ca.cos(theta), ca.sin(theta), ca.cos(psi), ca.sin(psi))
    return ca.vertcat(*(ca.horzcat(*row) for row in rows))
