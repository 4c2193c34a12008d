"""Numba kernel of the baseline: decoupled PID depth/heading/speed autopilots with LOS guidance.

Numpy twin: ``auvtrack.control.pid_los.pid_los_law()`` (tests: agreement to 1e-12).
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

import numpy as np
from numba import njit

__all__ = ["pid_los_control", "PID_GAIN_LABELS", "N_PID_GAINS", "N_PID_STATES", "PID_STATE_LABELS"]

PID_GAIN_LABELS = (
    "lookahead_horizontal_m", "lookahead_vertical_m", "ki_los_horizontal", "ki_los_vertical",
    "los_integral_limit_m",
    "omega_heading_rad_s", "zeta_heading", "ki_ratio_heading",
    "omega_pitch_rad_s", "zeta_pitch", "ki_ratio_pitch",
    "attitude_integral_limit_rad_s",
    "k_surge", "ki_surge", "k_along", "along_limit_m", "surge_integral_limit_m",
    "theta_max_rad", "min_surge_m_s",
)
(_G_DH, _G_DV, _G_KIH, _G_KIV, _G_LOSLIM,
 _G_WPSI, _G_ZPSI, _G_KIPSI,
 _G_WTH, _G_ZTH, _G_KITH,
 _G_ATTLIM,
 _G_KU, _G_KIU, _G_KS, _G_SLIM, _G_ULIM,
 _G_THMAX, _G_UMIN) = range(len(PID_GAIN_LABELS))
N_PID_GAINS = len(PID_GAIN_LABELS)

PID_STATE_LABELS = ("int_cross_track_m_s", "int_vertical_track_m_s", "int_heading_rad_s",
                    "int_pitch_rad_s", "int_surge_m")
N_PID_STATES = len(PID_STATE_LABELS)

# cparams layout (models/paper.py PAPER_PARAM_LABELS); repeated as literals for numba
_M, _IY, _IZ, _ZBB = 0, 2, 3, 4
_XA, _XUU = 5, 8
_MA, _MUQ, _MDS, _MDB = 21, 23, 25, 26
_NA, _NR, _NDR = 27, 30, 31

_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _wrap(a):
    return a - _TWO_PI * math.floor((a + math.pi) / _TWO_PI)


@njit(cache=True)
def _clip(a, lim):
    return min(max(a, -lim), lim)


@njit(cache=True)
def pid_los_control(x, ref, ref_dot, cparams, gains, cstate, dt, out_tau):
    """Baseline PID/LOS command at one sample (module docstring); returns NaN (no Lyapunov function).

    Parameters
    ----------
    x, ref, ref_dot : (12,) float64 arrays
        Plant state, reference state and its time derivative (STATE_LABELS order).
    cparams : (N_PAPER_PARAMS,) float64
        The controller's own model (``paper_params``), used for gain scheduling and feedforward.
    gains : (N_PID_GAINS,) float64, ``PID_GAIN_LABELS`` layout.
    cstate : (N_PID_STATES,) float64
        Integrator states, updated in place (once per call).
    dt : float [s]
    out_tau : (4,) float64
        Receives the unsaturated [T, delta_r, delta_s, delta_b] [N, rad, rad, rad].
    """
    P = cparams
    g = gains
    u = x[0]
    # --- guidance: path frame at the reference point
    xd = ref_dot[6]; yd = ref_dot[7]; zd = ref_dot[8]
    Uh = math.sqrt(xd * xd + yd * yd)
    pi_h = math.atan2(yd, xd)
    gamma = math.atan2(-zd, Uh)
    dx = x[6] - ref[6]; dy = x[7] - ref[7]; dz = x[8] - ref[8]
    ch = math.cos(pi_h); sh = math.sin(pi_h)
    s_h = dx * ch + dy * sh                     # along-track (horizontal), + ahead of the reference
    e_h = -dx * sh + dy * ch                    # cross-track, + to starboard of the path
    cg = math.cos(gamma); sg = math.sin(gamma)
    e_v = dz * cg + s_h * sg                    # vertical cross-track, + below the path
    s_3 = s_h * cg - dz * sg                    # along-track along the 3-D tangent
    chi_d = pi_h - math.atan((e_h + g[_G_KIH] * cstate[0]) / g[_G_DH])
    psi_d = chi_d + _wrap(ref[11] - pi_h)
    theta_d = _clip(ref[10] + math.atan((e_v + g[_G_KIV] * cstate[1]) / g[_G_DV]), g[_G_THMAX])
    u_d = ref[0] - g[_G_KS] * _clip(s_3, g[_G_SLIM])
    r_d = ref_dot[11]
    q_d = ref_dot[10]
    # --- autopilots
    us = max(u, g[_G_UMIN])
    e_psi = _wrap(x[11] - psi_d)
    e_th = x[10] - theta_d
    e_u = u_d - u
    # yaw
    m_psi = P[_IZ] - P[_NA]
    d_psi = -P[_NR] * us
    w = g[_G_WPSI]
    kp = m_psi * w * w
    kd = max(2.0 * g[_G_ZPSI] * w * m_psi - d_psi, 0.0)
    ki = g[_G_KIPSI] * w * kp
    n_cmd = -P[_NR] * us * r_d - kp * e_psi - kd * (x[5] - r_d) - ki * cstate[2]
    delta_r = n_cmd / (us * us * P[_NDR])
    # pitch
    m_th = P[_IY] - P[_MA]
    d_th = -P[_MUQ] * us
    k_th = -P[_ZBB]
    w = g[_G_WTH]
    kp = m_th * w * w - k_th
    kd = max(2.0 * g[_G_ZTH] * w * m_th - d_th, 0.0)
    ki = g[_G_KITH] * w * max(kp, 0.0)
    m_cmd = -P[_ZBB] * math.sin(theta_d) - P[_MUQ] * us * q_d - kp * e_th - kd * (x[4] - q_d) - ki * cstate[3]
    delta_s = m_cmd / (us * us * (P[_MDS] - 2.0 * P[_MDB]))
    # surge
    m_u = P[_M] - P[_XA]
    T = -P[_XUU] * u_d * abs(u_d) + m_u * (g[_G_KU] * e_u + g[_G_KIU] * cstate[4])
    out_tau[0] = T
    out_tau[1] = delta_r
    out_tau[2] = delta_s
    out_tau[3] = -delta_s
    # --- integrators (forward Euler, clipped)
    cstate[0] = _clip(cstate[0] + dt * e_h, g[_G_LOSLIM])
    cstate[1] = _clip(cstate[1] + dt * e_v, g[_G_LOSLIM])
    cstate[2] = _clip(cstate[2] + dt * e_psi, g[_G_ATTLIM])
    cstate[3] = _clip(cstate[3] + dt * e_th, g[_G_ATTLIM])
    cstate[4] = _clip(cstate[4] + dt * e_u, g[_G_ULIM])
    return np.nan
