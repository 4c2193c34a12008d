"""The baseline law: decoupled PID depth/heading/speed autopilots with LOS guidance.

The one source of the law: plain functions (``register_jitable``) compiled into the simulation
loops and run as Python by ``auvtrack.control.pid_los.pid_los_law()``.
Design and references: ``auvtrack.control.pid_los`` and ``docs/campaigns.md``.

Guidance (lookahead-based line of sight along the reference curve, decoupled horizontal and
vertical planes): at the current reference point p_R with tangent p_R_dot,

* horizontal path angle pi_h = atan2(y_R_dot, x_R_dot), along-track s and cross-track e errors
  of the vehicle in the path frame; course command chi_d = pi_h - atan((e + k_i,h int e) / Delta_h);
  heading command psi_d = chi_d + (psi_R - pi_h) (the reference's own crab/sideslip angle);
* vertical path angle gamma = atan2(-z_R_dot, |p_R_dot|_h) (positive climbing), vertical
  cross-track e_v = (z - z_R) cos gamma + s sin gamma; pitch command
  theta_d = theta_R + atan((e_v + k_i,v int e_v) / Delta_v), limited to +/- theta_max;
* speed command u_d = u_R + k_s s, with s limited to +/- along_limit.

Autopilots (PID pole placement on the decoupled 1-DOF models of the controller's own
parameter set; m the inertia, d the linear damping, k the restoring stiffness):
Kp = m omega_n^2 - k, Kd = 2 zeta omega_n m - d (>= 0), Ki = ki_ratio omega_n Kp.

* yaw:   m = Iz - N_rdot r5, d = -N_r r4 u; N_cmd = -N_r r4 u r_d - Kp e_psi - Kd (r - r_d) - Ki int e_psi,
         delta_r = N_cmd / (u^2 r3 N_dr), with r_d = psi_R_dot;
* pitch: m = Iy - M_qdot r5, d = -M_uq r4 u, k = -z_CB B; M_cmd = -z_CB B sin(theta_d) - M_uq r4 u q_d
         - Kp e_theta - Kd (q - q_d) - Ki int e_theta, delta_s = M_cmd / (u^2 r3 (M_ds - 2 M_db)),
         delta_b = -delta_s, with q_d = theta_R_dot;
* surge: T = -X_uu r2 u_d |u_d| + (m - X_udot r3) (k_u (u_d - u) + k_iu int (u_d - u)).

Roll is not controlled (the vehicle has no roll actuator; it is passively stable).  The
division by u^2 uses max(u, min_surge)^2.  Integrators (``cstate``) are updated once per call,
after the command is formed, by forward Euler with step dt, and clipped to +/- their limits.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numba.extending import register_jitable

from ..models.kinematics import wrap_angle
from ..models.paper import rudder_from_moment, stern_from_moment

__all__ = ["pid_los_control", "PidLosGainsRecord", "PID_GAIN_LABELS", "N_PID_STATES", "PID_STATE_LABELS"]


class PidLosGainsRecord(NamedTuple):
    """Gains and limits of the PID/LOS baseline by name (SI, rad), as the law reads them."""

    lookahead_horizontal_m: float
    lookahead_vertical_m: float
    ki_los_horizontal: float
    ki_los_vertical: float
    los_integral_limit_m: float
    omega_heading_rad_s: float
    zeta_heading: float
    ki_ratio_heading: float
    omega_pitch_rad_s: float
    zeta_pitch: float
    ki_ratio_pitch: float
    attitude_integral_limit_rad_s: float
    k_surge: float
    ki_surge: float
    k_along: float
    along_limit_m: float
    surge_integral_limit_m: float
    theta_max_rad: float
    min_surge_m_s: float


PID_GAIN_LABELS: tuple[str, ...] = PidLosGainsRecord._fields

PID_STATE_LABELS = (
    "int_cross_track_m_s",
    "int_vertical_track_m_s",
    "int_heading_rad_s",
    "int_pitch_rad_s",
    "int_surge_m",
)
N_PID_STATES = len(PID_STATE_LABELS)


@register_jitable
def _clip(a: float, lim: float) -> float:
    return min(max(a, -lim), lim)


@register_jitable
def _los_guidance(x: Any, ref: Any, ref_dot: Any, g: Any, cstate: Any) -> Any:
    """Guidance of the module docstring: cross-track errors (e_h, e_v) in the path frame at the reference
    point, LOS heading and pitch references with integral action, surge reference and reference rates.

    Returns (e_h, e_v, psi_d, theta_d, u_d, r_d, q_d)."""
    xd = ref_dot[6]
    yd = ref_dot[7]
    zd = ref_dot[8]
    Uh = math.sqrt(xd * xd + yd * yd)
    pi_h = math.atan2(yd, xd)
    gamma = math.atan2(-zd, Uh)
    dx = x[6] - ref[6]
    dy = x[7] - ref[7]
    dz = x[8] - ref[8]
    ch = math.cos(pi_h)
    sh = math.sin(pi_h)
    s_h = dx * ch + dy * sh  # along-track (horizontal), + ahead of the reference
    e_h = -dx * sh + dy * ch  # cross-track, + to starboard of the path
    cg = math.cos(gamma)
    sg = math.sin(gamma)
    e_v = dz * cg + s_h * sg  # vertical cross-track, + below the path
    s_3 = s_h * cg - dz * sg  # along-track along the 3-D tangent
    chi_d = pi_h - math.atan((e_h + g.ki_los_horizontal * cstate[0]) / g.lookahead_horizontal_m)
    psi_d = chi_d + wrap_angle(ref[11] - pi_h)
    theta_d = _clip(
        ref[10] + math.atan((e_v + g.ki_los_vertical * cstate[1]) / g.lookahead_vertical_m), g.theta_max_rad
    )
    u_d = ref[0] - g.k_along * _clip(s_3, g.along_limit_m)
    r_d = ref_dot[11]
    q_d = ref_dot[10]
    return e_h, e_v, psi_d, theta_d, u_d, r_d, q_d


@register_jitable
def pid_los_control(
    x: Any, ref: Any, ref_dot: Any, cparams: Any, gains: Any, cstate: Any, dt: Any, out_tau: Any
) -> Any:
    """Baseline PID/LOS command at one sample (module docstring); returns NaN (no Lyapunov function).

    Parameters
    ----------
    x, ref, ref_dot : (12,) float64 arrays
        Plant state, reference state and its time derivative (STATE_LABELS order).
    cparams : PaperParams
        The controller's own model (``paper_params``), used for gain scheduling and feedforward.
    gains : PidLosGainsRecord
    cstate : (N_PID_STATES,) float64
        Integrator states, updated in place (once per call).
    dt : float [s]
    out_tau : (4,) float64
        Receives the unsaturated [T, delta_r, delta_s, delta_b] [N, rad, rad, rad].
    """
    P = cparams
    g = gains
    u = x[0]
    e_h, e_v, psi_d, theta_d, u_d, r_d, q_d = _los_guidance(x, ref, ref_dot, g, cstate)
    # --- autopilots
    us = max(u, g.min_surge_m_s)
    e_psi = wrap_angle(x[11] - psi_d)
    e_th = x[10] - theta_d
    e_u = u_d - u
    # yaw
    m_psi = P.Iz - P.r5_Nrdot
    d_psi = -P.r4_Nr * us
    w = g.omega_heading_rad_s
    kp = m_psi * w * w
    kd = max(2.0 * g.zeta_heading * w * m_psi - d_psi, 0.0)
    ki = g.ki_ratio_heading * w * kp
    n_cmd = -P.r4_Nr * us * r_d - kp * e_psi - kd * (x[5] - r_d) - ki * cstate[2]
    delta_r = rudder_from_moment(P, us, n_cmd)
    # pitch
    m_th = P.Iy - P.r5_Mqdot
    d_th = -P.r4_Muq * us
    k_th = -P.zB_B
    w = g.omega_pitch_rad_s
    kp = m_th * w * w - k_th
    kd = max(2.0 * g.zeta_pitch * w * m_th - d_th, 0.0)
    ki = g.ki_ratio_pitch * w * max(kp, 0.0)
    m_cmd = -P.zB_B * math.sin(theta_d) - P.r4_Muq * us * q_d - kp * e_th - kd * (x[4] - q_d) - ki * cstate[3]
    delta_s = stern_from_moment(P, us, m_cmd)
    # surge
    m_u = P.m - P.r3_Xudot
    T = -P.r2_Xuu * u_d * abs(u_d) + m_u * (g.k_surge * e_u + g.ki_surge * cstate[4])
    out_tau[0] = T
    out_tau[1] = delta_r
    out_tau[2] = delta_s
    out_tau[3] = -delta_s
    # --- integrators (forward Euler, clipped)
    cstate[0] = _clip(cstate[0] + dt * e_h, g.los_integral_limit_m)
    cstate[1] = _clip(cstate[1] + dt * e_v, g.los_integral_limit_m)
    cstate[2] = _clip(cstate[2] + dt * e_psi, g.attitude_integral_limit_rad_s)
    cstate[3] = _clip(cstate[3] + dt * e_th, g.attitude_integral_limit_rad_s)
    cstate[4] = _clip(cstate[4] + dt * e_u, g.surge_integral_limit_m)
    return np.nan
