"""The two reference constructions of the planner (module docstring of ``_planner``): the kinematics
of ``mode="paper"`` (flight-path frame turned by the sideslip) and ``mode="consistent"`` ((2), (4),
(6b)-(6d) exact), their initial conditions, and the curve-sampling helpers.  Generic over numpy
arrays and dual numbers."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba.extending import register_jitable
from scipy.optimize import root

from ..errors import PlanningError
from ..models.kinematics import J1_rows, J1_trig, J2_apply_trig
from ..models.paper import paper_body_rates, rudder_from_moment, stern_from_moment
from . import _dual as D
from ._model import model_rates, rotate_T

__all__: list[str] = []


# ----------------------------------------------------------------------------- sampling
def _curve_derivs(curve: Any, t: Any) -> np.ndarray:
    t = np.atleast_1d(np.asarray(t, dtype=float))
    d = np.asarray(curve.derivatives(t), dtype=float)
    if d.shape != (4, t.size, 3):
        raise PlanningError(
            f"curve.derivatives(t) must return shape (4, {t.size}, 3) (position, velocity, "
            f"acceleration, jerk), got {d.shape}"
        )
    return d


def _cols(d: Any, k: Any) -> Any:
    return (d[k, :, 0], d[k, :, 1], d[k, :, 2])


def _dual_cols(d: Any, k: Any) -> Any:
    return tuple(D.Dual(d[k, :, i], d[k + 1, :, i]) for i in range(3))


# ----------------------------------------------------------------------------- geometry
def _flight_path(V: Any, A: Any) -> Any:
    """Speed, heading and flight-path angle of the velocity, and their rates (generic).

    chi = atan2(Vy, Vx), gamma = atan2(-Vz, |V_h|) (positive climbing, NED).
    """
    Vx, Vy, Vz = V
    Ax, Ay, Az = A
    Vh2 = Vx * Vx + Vy * Vy
    Vh = D.sqrt(Vh2)
    U2 = Vh2 + Vz * Vz
    U = D.sqrt(U2)
    Udot = (Vx * Ax + Vy * Ay + Vz * Az) / U
    Vhdot = (Vx * Ax + Vy * Ay) / Vh
    chi = D.atan2(Vy, Vx)
    gamma = D.atan2(-1.0 * Vz, Vh)
    chidot = (Vx * Ay - Vy * Ax) / Vh2
    gammadot = (Vz * Vhdot - Az * Vh) / U2
    return U, Udot, chi, gamma, chidot, gammadot


def _frame_omega(gamma: Any, chidot: Any, gammadot: Any) -> Any:
    """Angular velocity of the flight-path frame Rz(chi) Ry(gamma) in its own axes."""
    return (-1.0 * D.sin(gamma) * chidot, gammadot, D.cos(gamma) * chidot)


# ----------------------------------------------------------------------------- paper mode
def _paper_kin(P: Any, vw: Any, V: Any, A: Any) -> Any:
    """Paper construction (Sec. III.A): attitude = flight-path frame turned by the sideslip only.

    Returns a dict with nu (u, v, w), om (p, q, r), eta2 parts, the (6b) and (6c)
    accelerations vdot, wdot and the zero-input model rates.
    """
    v, w = vw
    U, Udot, chi, gam, chid, gamd = _flight_path(V, A)
    sb = v / U
    cb = D.sqrt(1.0 - sb * sb)
    u = D.sqrt(U * U - v * v - w * w)  # |nu_1| = |c'| (Sec. III.A)
    cg, sg = D.cos(gam), D.sin(gam)
    w1, w2, w3 = _frame_omega(gam, chid, gamd)
    # nu_2 = Rz(beta) omega_F + (0, 0, -beta_dot), since R_B = R_F Rz(-beta)
    p = w1 * cb - w2 * sb
    q = w1 * sb + w2 * cb
    # r = w3 - beta_dot,  beta_dot = (vdot / U - v Udot / U^2) / cos(beta)  (affine in vdot)
    k = 1.0 / (U * cb)
    r0 = w3 + v * Udot / (U * U * cb)
    # Euler angles of Rz(chi) Ry(gamma) Rz(-beta) (zyx): psi = chi + dpsi
    phi = D.atan2(-1.0 * sg * sb, cg)
    theta = D.asin(sg * cb)
    dpsi = D.atan2(-1.0 * sb, cg * cb)
    R = J1_rows(phi, theta, chi + dpsi)
    nu = (u, v, w)
    # (6b) with r = r0 - k vdot: vdot = F0 + (F1 - F0) vdot
    F0 = model_rates(P, nu, (p, q, r0), R, phi, theta)[1]
    F1 = model_rates(P, nu, (p, q, r0 - k), R, phi, theta)[1]
    vdot = F0 / (1.0 - (F1 - F0))
    r = r0 - k * vdot
    rates = model_rates(P, nu, (p, q, r), R, phi, theta)
    return {
        "nu": nu,
        "om": (p, q, r),
        "phi": phi,
        "theta": theta,
        "dpsi": dpsi,
        "chi": chi,
        "vdot": vdot,
        "wdot": rates[2],
        "rates": rates,
        "R": R,
    }


# ----------------------------------------------------------------------------- consistent mode
@register_jitable
def _zero_input_rates(P: Any, nu: Any, om: Any, R: Any, trig: Any) -> Any:
    """``model_rates()`` with the cosines and sines of the attitude computed once per state (``trig``)."""
    cf, sf, ct, st = trig
    return paper_body_rates(P, nu[0], nu[1], nu[2], om[0], om[1], om[2], R, ct, sf, st, 0.0, 0.0, 0.0, 0.0)


@register_jitable
def _qr_residual(P: Any, nu: Any, a: Any, R: Any, trig: Any, p: Any, q: Any, r: Any) -> Any:
    """(6b), (6c) residuals at (q, r): (R^T A - nu2 x nu1)_{y,z} minus the model's vdot, wdot."""
    u, v, w = nu
    rates = _zero_input_rates(P, nu, (p, q, r), R, trig)
    kv = a[1] - (r * u - p * w)  # (R^T A - nu2 x nu1)_y
    kw = a[2] - (p * v - q * u)  # (R^T A - nu2 x nu1)_z
    return kv - rates[1], kw - rates[2]


@register_jitable
def consistent_core(P: Any, phi: Any, theta: Any, psi: Any, p: Any, V: Any, A: Any) -> Any:
    """Complete construction: q, r from (6b), (6c) given s = (phi, theta, psi, p) and the curve (V, A) = (c', c'').

    nu_1 = R^T c', nu_1_dot = R^T c'' - nu_2 x nu_1; (6b), (6c) are affine in (q, r),
    so three evaluations give the 2x2 system, solved by Cramer's rule.  Generic: numpy arrays and dual
    numbers (``_consistent_kin``), floats and complex numbers (complex-step derivatives) in the compiled
    planner (``planning._compiled``, ``planning._kernels``).  The attitude's cosines and sines are taken
    once and passed to (3), (5) and model (6) (``J1_trig``, ``J2_apply_trig``, ``paper_body_rates``).

    Returns
    -------
    (nu, om, R, rates, eta2dot) : nu_1 (3), nu_2 (3), rows of J1, the zero-input model rates (7) and J2 nu_2 (4).
    """
    cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    trig = (cf, sf, ct, st)
    R = J1_trig(cf, sf, ct, st, np.cos(psi), np.sin(psi))
    nu = rotate_T(R, V)
    a = rotate_T(R, A)
    b0, c0 = _qr_residual(P, nu, a, R, trig, p, 0.0, 0.0)
    bq, cq = _qr_residual(P, nu, a, R, trig, p, 1.0, 0.0)
    br, cr = _qr_residual(P, nu, a, R, trig, p, 0.0, 1.0)
    Mbq, Mcq, Mbr, Mcr = bq - b0, cq - c0, br - b0, cr - c0
    det = Mbq * Mcr - Mbr * Mcq
    q = (Mbr * c0 - Mcr * b0) / det
    r = (Mcq * b0 - Mbq * c0) / det
    om = (p, q, r)
    rates = _zero_input_rates(P, nu, om, R, trig)
    return nu, om, R, rates, J2_apply_trig(cf, sf, ct, st, p, q, r)


@register_jitable
def feedforward_core(P: Any, rates: Any, udot: Any, qdot: Any, rdot: Any) -> Any:
    """T (6a), delta_r (6f), delta_s (6e) (delta_b = -delta_s) that make the reference exact.

    ``rates`` are the zero-input model rates (``model_rates``), ``udot, qdot, rdot`` the reference's.
    """
    ur = rates[6]
    T = (P.m - P.r3_Xudot) * (udot - rates[0])
    ds = stern_from_moment(P, ur, (P.Iy - P.r5_Mqdot) * (qdot - rates[4]))
    dr = rudder_from_moment(P, ur, (P.Iz - P.r5_Nrdot) * (rdot - rates[5]))
    return T, dr, ds


def _consistent_kin(P: Any, s: Any, V: Any, A: Any) -> Any:
    """``consistent_core()`` on arrays or dual numbers, as a dict (nu, om, R, rates, eta2dot)."""
    nu, om, R, rates, eta2dot = consistent_core(P, s[0], s[1], s[2], s[3], V, A)
    return {"nu": nu, "om": om, "R": R, "rates": rates, "eta2dot": eta2dot}


# ----------------------------------------------------------------------------- initial conditions
def _paper_initial(P: Any, d0: Any) -> Any:
    V, A = _cols(d0, 1), _cols(d0, 2)

    def f(x: Any) -> Any:
        k = _paper_kin(P, (np.array([x[0]]), np.array([x[1]])), V, A)
        return np.array([k["vdot"][0], k["wdot"][0]])

    sol = root(f, np.zeros(2), method="hybr", options={"xtol": 1e-15})
    res = f(sol.x)
    if not np.all(np.isfinite(res)) or np.max(np.abs(res)) > 1e-11:
        raise PlanningError(
            f"no quasi-steady sway/heave state (6b), (6c) at t = 0 (residual {np.max(np.abs(res)):.3g}; "
            f"{sol.message}); start the curve on a gentler segment"
        )
    return sol.x


def _rz(a: Any) -> Any:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a: Any) -> Any:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _consistent_initial(P: Any, d0: Any, current: Any = (0.0, 0.0, 0.0)) -> Any:
    """(phi, theta, psi, p) at t = 0 with the attitude stationary relative to the flight-path frame.

    Equations: nu_2 = R_rel^T omega_F (3), p_dot = 0 from (6d) (1); R_rel = R_F^T R_B.
    The flight-path frame is that of the velocity relative to the water, c' - V_c (V_c the constant
    NED ``current``; c'' is unchanged), the velocity the hydrodynamics see.
    For a trim curve (helix, line) without current this is the trim state.
    """
    V, A = _cols(d0, 1), _cols(d0, 2)
    Vr = tuple(V[i] - float(current[i]) for i in range(3))
    _, _, chi, gam, chid, gamd = (float(np.asarray(x).ravel()[0]) for x in _flight_path(Vr, A))
    RF = _rz(chi) @ _ry(gam)
    wF = np.array([-math.sin(gam) * chid, gamd, math.cos(gam) * chid])

    def f(x: Any) -> Any:
        s = (np.array([x[0]]), np.array([x[1]]), np.array([chi + x[2]]), np.array([x[3]]))
        k = _consistent_kin(P, s, V, A)
        RB = np.array([[float(e[0]) for e in row] for row in k["R"]])
        target = (RF.T @ RB).T @ wF
        om = np.array([float(e[0]) for e in k["om"]])
        return np.concatenate([om - target, [float(k["rates"][3][0])]])

    x0 = np.array([0.0, gam, 0.0, wF[0]])
    sol = root(f, x0, method="hybr", options={"xtol": 1e-15})
    res = f(sol.x)
    if not np.all(np.isfinite(res)) or np.max(np.abs(res)) > 1e-11:
        raise PlanningError(
            f"no quasi-steady attitude (6b)-(6d) at t = 0 (residual {np.max(np.abs(res)):.3g}; "
            f"{sol.message}); start the curve on a gentler segment"
        )
    return np.array([sol.x[0], sol.x[1], chi + sol.x[2], sol.x[3]])
