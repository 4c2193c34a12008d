"""Kernel of the actuator-aware tracking law ``constrained`` (single source, numba-compilable).

Every function here is a plain Python function decorated with ``register_jitable``: it runs as
ordinary (uncompiled) Python/NumPy code in tests and compiles when called from an
``@njit(cache=True)`` loop (``simulation/_kernels/loop_constrained.py``).  Parameters arrive as
``typing.NamedTuple`` records of floats (:class:`~auvtrack.models.paper.PaperParams`, :class:`Propeller`,
:class:`ConstrainedGains`), the controller state as :class:`ConstrainedState`; the Python
side (:mod:`auvtrack.control.constrained`) builds them by field name.

The law is the ``corrected`` backstepping law (docs/controller.md sections 1 and 5) turned into a
command-filtered backstepping design (Farrell, Polycarpou, Sharma, Dong, IEEE TAC 54(6), 2009):

* (21') position virtual control with per-axis gains and integral action in body axes,
  alpha_1 = -K J1^T eta1e - K_I sigma, sigma' = J1^T (eta1e - xi_1);
* (18) attitude virtual control, (19a)-(20), (23), (32)-(35) as in the corrected law;
* command filters (second order, magnitude and rate limited) on u_R + alpha_u, q_R + alpha_q,
  r_R + alpha_r give the commanded values x_c and their exact derivatives x_c' (replacing the
  complex-step alpha-dots of the unconstrained law);
* (28), (47), (48) with x_c' and with the coupling terms written with the *compensated* errors;
* inputs (13)-(15) inverted through the controller's model, then allocated to the actuators
  within their ranges: shaft speed from the propeller model (:func:`shaft_rpm_for_thrust`),
  inside the shaft limit, the propeller model's reverse-thrust domain and the shaft rate; fins
  inside the servo's range and rate;
* compensating signals xi (Farrell's eq. (13)): xi' = -c xi + (achieved - demanded), so the
  integrator and the outer coupling act on the part of the error the actuators can remove.
* option ``use_los`` (stage ``los``): line-of-sight pitch and heading references, the heading one
  with a crab-angle integrator held in NED axes (internal model of a constant current).

The derivation and the gain rule are in docs/controller.md section 10.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from numba.extending import register_jitable

from ..models.kinematics import J1_rows, wrap_angle
from ..models.paper import PaperParams
from .backstepping_law import design_inputs
from .constrained_turn import (
    _los_lateral,
    crab_input,
    heading_compensator,
    los_cotangent,
    los_distance,
    los_integral_gain,
    turn_rate_limit,
    yaw_rate_command_range,
)
from .propeller_allocation import allocate, register_allocator

__all__ = [
    "Propeller",
    "ConstrainedGains",
    "ConstrainedState",
    "STATE_SIZE",
    "propeller_thrust",
    "shaft_rpm_for_thrust",
    "shaft_rpm_range",
    "command_filter",
    "initial_state",
    "constrained_control",
    "allocate_npsauv",
    "turn_rate_limit",
]

_TWO_PI = 2.0 * math.pi
_RPM_PER_RAD_S = 60.0 / _TWO_PI


class Propeller(NamedTuple):
    """The plant's quasi-steady propeller (``models.npsauv``) and the shaft/fin ranges.

    r2 = rho L^2 / 2 [kg/m], Cd0 = -Xuu [-], k_adv = 0.012 [m/rad], n_max_rpm [rpm],
    prop_floor [-] (lowest advance ratio 0.012 n / u allowed, inside the model's domain),
    shaft_rate_rpm_s [rpm/s], fin_max_rad [rad], fin_rate_rad_s [rad/s].
    """

    r2: float
    Cd0: float
    k_adv: float
    n_max_rpm: float
    prop_floor: float
    shaft_rate_rpm_s: float
    fin_max_rad: float
    fin_rate_rad_s: float


class ConstrainedGains(NamedTuple):
    """Gains of the constrained law (docs/controller.md section 10 for the rule)."""

    k_x: float  # along-body-x position gain [1/s]
    k_yz: float  # body y, z position gain [1/s]
    ki_x: float  # integral gains [1/s^2]
    ki_yz: float
    sigma_max: float  # position integrator bound [m s]
    k23: float  # k2 + k3 of (18) [1/s]
    c_zu1: float
    c_zu3: float
    c_zq1: float
    c_zq3: float
    c_zr1: float
    c_zr3: float
    c_p: float
    c_q: float
    c_r: float
    w_u: float  # command-filter natural frequencies [rad/s] (damping 1)
    w_qr: float
    u_min: float  # surge command range [m/s]
    u_max: float
    thrust_margin: float  # fraction of the thrust range given to the surge command filter's rate
    qr_max: float  # |q_c|, |r_c| bound [rad/s]
    min_surge: float  # guard [m/s]
    cos_theta_min: float
    att_max: float  # bound of the attitude-reference offsets [rad]
    use_los: float  # 1: LOS attitude references with crab-angle integrators (switch)
    use_filter_limits: float  # 1: magnitude/rate limits in the command filters (ablation switch)
    use_compensation: float  # 1: compensating signals xi (ablation switch)
    use_integral: float  # 1: integral action (ablation switch)
    use_sway_position: float  # 1: the body y, z position error also enters alpha_v, alpha_w (23) (switch)
    use_crab: float  # 1 (without use_los): heading reference psi_R + crab angle of the NED integrator (switch)
    use_los_rate: float  # 1 (with use_los): the LOS references' rates fed forward into q, r targets (switch)
    use_turn_limit: float  # 1: nested limits of the lateral chain by the rudder's turn rate (switch; turn_rate_limit)
    use_turn_feedback: float  # 1 (with use_turn_limit): the limits bound the feedback part only (10.8 items 1, 2)
    use_heading_compensation: float  # 1: compensated heading error in the cross terms of (47), (48) (10.8 item 3)
    use_ilos: float  # 1: crab integrator fed b_y Delta^2 / (b_y^2 + Delta^2) (integral LOS input, 10.9)
    turn_rate_per_speed: float  # steady turn rate of the full rudder per surge speed [rad/s per m/s] (0: none)


class ConstrainedState(NamedTuple):
    """Controller state: integrator, compensators, command filters, last commands."""

    sx: float
    sy: float
    sz: float
    s_n: float  # crab-angle integrator, NED north component [rad]
    s_e: float  # crab-angle integrator, NED east component [rad]
    xi_x: float  # xi_1, body-x component [m]
    xi_u: float  # surge compensator [m/s]
    uc: float
    uc_d: float
    qc: float
    qc_d: float
    rc: float
    rc_d: float
    n_prev: float
    dr_prev: float
    ds_prev: float
    started: float
    xi_psi: float  # heading compensator of the yaw-rate command's limit [rad] (stage los+ff+turnfb; last: the replay
    # kernel stores the first 17 fields by position)


STATE_SIZE = len(ConstrainedState._fields)


@register_jitable
def _clip(a: float, lo: float, hi: float) -> float:
    return min(max(a, lo), hi)


@register_jitable
def propeller_thrust(n_rpm: float, u: float, pr: Propeller) -> float:
    """Net propulsion force of the plant's propeller [N] (``models.npsauv`` items 2-3, the
    thrust part of r2 u^2 Cd0 (|prop| prop - 1)): T = r2 Cd0 u^2 |prop| prop, prop = k n / u."""
    prop = pr.k_adv * n_rpm / _RPM_PER_RAD_S / (u + 1e-10)
    return pr.r2 * pr.Cd0 * u * u * abs(prop) * prop


@register_jitable
def shaft_rpm_range(u: float, n_prev: float, dt: float, pr: Propeller) -> tuple[float, float]:
    """Admissible shaft command [rpm]: inside +/- n_max, prop = k n / u >= prop_floor (reverse
    thrust inside the propeller model's domain) and within shaft_rate * dt of the last command."""
    lo = max(-pr.n_max_rpm, pr.prop_floor * u / pr.k_adv * _RPM_PER_RAD_S)
    hi = pr.n_max_rpm
    step = pr.shaft_rate_rpm_s * dt
    lo = max(lo, n_prev - step)
    hi = min(hi, n_prev + step)
    if lo > hi:  # only if the floor rose above the rate window: the floor wins
        hi = lo
    return lo, hi


@register_jitable
def shaft_rpm_for_thrust(T: float, u: float, pr: Propeller) -> float:
    """Unlimited inverse of :func:`propeller_thrust` at advance speed u > 0 [rpm]:
    |prop| prop = T / (r2 Cd0 u^2), n = prop (u + 1e-10) / k."""
    pp = T / (pr.r2 * pr.Cd0 * u * u)
    prop = math.copysign(math.sqrt(abs(pp)), pp)
    return prop * (u + 1e-10) / pr.k_adv * _RPM_PER_RAD_S


@register_jitable
def command_filter(
    xc: float,
    xc_d: float,
    target: float,
    lo: float,
    hi: float,
    rate_lo: float,
    rate_hi: float,
    w: float,
    dt: float,
    limited: bool,
) -> tuple[float, float]:
    """One step of Farrell's second-order command filter (damping 1, natural frequency w):
    x_c'' = 2 w (S_R(w/2 (S_M(target) - x_c)) - x_c'), S_M magnitude and S_R rate saturation.
    Semi-implicit Euler (velocity first), stable for w dt < 1."""
    tgt = _clip(target, lo, hi) if limited else target
    v = 0.5 * w * (tgt - xc)
    if limited:
        v = _clip(v, rate_lo, rate_hi)
    xc_d_new = xc_d + dt * 2.0 * w * (v - xc_d)
    return xc + dt * xc_d_new, xc_d_new


@register_jitable
def initial_state(u: float, q: float, r: float, n_rpm: float) -> ConstrainedState:
    """State before the first sample: filters at the measured rates, shaft at ``n_rpm``."""
    return ConstrainedState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, u, 0.0, q, 0.0, r, 0.0, n_rpm, 0.0, 0.0, 0.0, 0.0)


@register_jitable
def body_position_error(x: Any, ref: Any) -> tuple[float, float, float]:
    """J1^T(eta2) eta1e: the position error in body axes, J1 of (3) (``models.kinematics.J1_rows``)."""
    R0, R1, R2 = J1_rows(x[9], x[10], x[11])
    ex = x[6] - ref[6]
    ey = x[7] - ref[7]
    ez = x[8] - ref[8]
    return (
        R0[0] * ex + R1[0] * ey + R2[0] * ez,
        R0[1] * ex + R1[1] * ey + R2[1] * ez,
        R0[2] * ex + R1[2] * ey + R2[2] * ez,
    )


@register_jitable
def crab_angle(psi: float, s: ConstrainedState) -> float:
    """Heading-reference offset of the NED crab-angle integrator: -sin(psi) s_n + cos(psi) s_e."""
    return -math.sin(psi) * s.s_n + math.cos(psi) * s.s_e


@register_jitable
def attitude_error(x: Any, ref: Any, s: ConstrainedState, g: ConstrainedGains) -> tuple[float, float, float]:
    """Euler-angle errors (8), wrapped to (-pi, pi], relative to the attitude reference; with
    ``use_los`` the pitch and heading references are shifted by line-of-sight terms and
    integrators: theta_d = theta_R + atan(b_z / Delta) + k_yz^2 / (4 u) sigma_z (the body-z position
    integrator moves from alpha_w into the pitch reference),
    psi_d = psi_R - atan(b_y / Delta) + s_psi (b = J1^T eta1e), Delta = u / k_yz (the LOS pole
    u / Delta is the position bandwidth).  The crab angle s_psi = -sin(psi) s_n + cos(psi) s_e is the
    body-y projection of an integrator held in NED axes: the internal model of a constant NED current,
    whose crab angle rotates with the heading along a helix."""
    ephi = wrap_angle(x[9] - ref[9])
    if g.use_los > 0.5:
        _, by, bz = body_position_error(x, ref)
        d = los_distance(x[0], g)
        s_th = los_integral_gain(x[0], g) * s.sz
        return (
            ephi,
            wrap_angle(x[10] - ref[10] - math.atan(bz / d) - s_th),
            wrap_angle(x[11] - ref[11] + _los_lateral(by, d, los_cotangent(x[0], ref[5], g))[0] - crab_angle(x[11], s)),
        )
    if g.use_crab > 0.5:
        return ephi, wrap_angle(x[10] - ref[10]), wrap_angle(x[11] - ref[11] - crab_angle(x[11], s))
    return ephi, wrap_angle(x[10] - ref[10]), wrap_angle(x[11] - ref[11])


@register_jitable
def los_rate_offsets(x: Any, ref: Any, ref_dot: Any, s: ConstrainedState, g: ConstrainedGains) -> tuple[float, float]:
    """Body-rate offsets (dq, dr) = the J2^-1 image of the LOS attitude references' own rates
    (d theta_d', d psi_d') beyond theta_R', psi_R' (the backstepping step (18) with the shifted
    reference differentiated; u' neglected in Delta = u / k_yz and in k_yz^2 / (4 u)):
    b' = nu - J1^T eta1_R' - omega x b, d/dt atan(b/Delta) = (b'/Delta) / (1 + (b/Delta)^2),
    crab' = psi' (-cos psi s_n - sin psi s_e) - kl b_y."""
    bx, by, bz = body_position_error(x, ref)
    R0, R1, R2 = J1_rows(x[9], x[10], x[11])
    vn = ref_dot[6]
    ve = ref_dot[7]
    vd = ref_dot[8]
    p = x[3]
    q = x[4]
    r = x[5]
    dby = x[1] - (R0[1] * vn + R1[1] * ve + R2[1] * vd) - (r * bx - p * bz)
    dbz = x[2] - (R0[2] * vn + R1[2] * ve + R2[2] * vd) - (p * by - q * bx)
    d = los_distance(x[0], g)
    kl = los_integral_gain(x[0], g)
    sf = math.sin(x[9])
    cf = math.cos(x[9])
    ct = math.cos(x[10])
    psi_dot = (sf * q + cf * r) / ct
    crab_dot = psi_dot * (-math.cos(x[11]) * s.s_n - math.sin(x[11]) * s.s_e) - kl * crab_input(by, d, g)
    dth = (dbz / d) / (1.0 + (bz / d) ** 2) + kl * bz
    c_los = los_cotangent(x[0], ref[5], g)
    if c_los == 0.0:
        dps = -(dby / d) / (1.0 + (by / d) ** 2) + crab_dot
    else:
        dps = -_los_lateral(by, d, c_los)[1] * dby + crab_dot
    return cf * dth + ct * sf * dps, -sf * dth + ct * cf * dps


@register_jitable
def _virtual_controls(
    x: Any, ref: Any, s: ConstrainedState, md: PaperParams, g: ConstrainedGains
) -> tuple[float, float, float, float, float, float, float, float]:
    """Virtual controls of the corrected law with (21'): returns the filter targets
    (u_R + alpha_u, q_R + alpha_q, r_R + alpha_r), z_p (19a), p_e, z_v, z_w (23) and the
    compensated body-x position error (eta1e - xi_1)_x."""
    phi = x[9]
    theta = x[10]
    sf = math.sin(phi)
    cf = math.cos(phi)
    st = math.sin(theta)
    ct = math.cos(theta)
    ephi, eth, epsi = attitude_error(x, ref, s, g)
    bx, by, bz = body_position_error(x, ref)
    # (18) attitude virtual controls
    alpha_p = -g.k23 * (ephi - st * epsi)
    alpha_q1 = -g.k23 * (cf * eth + ct * sf * epsi)
    alpha_r1 = -g.k23 * (-sf * eth + ct * cf * epsi)
    # (21') per-axis gains and integral action
    ki = g.use_integral
    alpha_u_eta1 = -g.k_x * bx - ki * g.ki_x * s.sx
    sw = g.use_sway_position  # 0 (with use_los): the y, z position loops close through the LOS references only
    alpha_v = -sw * g.k_yz * by - sw * ki * g.ki_yz * s.sy
    alpha_w = -sw * g.k_yz * bz - ki * (1.0 - g.use_los) * g.ki_yz * s.sz  # LOS: in the pitch reference
    pe = x[3] - ref[3]
    z_p = pe - alpha_p  # (19a)
    alpha_u = math.tanh(pe) * g.c_p * z_p + alpha_u_eta1  # (20), (22)
    z_v = (x[1] - ref[1]) - alpha_v  # (23)
    z_w = (x[2] - ref[2]) - alpha_w
    a_w = (md.r3_Zq + md.m) / (md.m - md.r3_Zwdot)
    a_v = (md.r3_Yr - md.m) / (md.m - md.r3_Yvdot)
    alpha_q = alpha_q1 - g.c_q * a_w * x[0] * z_w  # (32), (35)
    alpha_r = alpha_r1 - g.c_r * a_v * x[0] * z_v  # (33), (34)
    return (ref[0] + alpha_u, ref[4] + alpha_q, ref[5] + alpha_r, z_p, pe, z_v, z_w, bx - g.use_compensation * s.xi_x)


@register_jitable
def _demands(
    x: Any,
    ref: Any,
    s: ConstrainedState,
    md: PaperParams,
    g: ConstrainedGains,
    z_p: float,
    pe: float,
    z_v: float,
    z_w: float,
    cbx: float,
) -> tuple[float, float, float]:
    """(28), (47), (48) with the filtered commands and their derivatives, then the inputs
    (13)-(15) of the controller's model: unlimited demands (T, delta_r, delta_s)."""
    u = x[0]
    v = x[1]
    w = x[2]
    p = x[3]
    q = x[4]
    r = x[5]
    phi = x[9]
    theta = x[10]
    sf = math.sin(phi)
    cf = math.cos(phi)
    st = math.sin(theta)
    ct = math.cos(theta)
    tt = st / ct
    ephi, eth, epsi = attitude_error(x, ref, s, g)
    epsi -= g.use_heading_compensation * s.xi_psi  # Farrell's compensated error in the cross terms J2^T v (10.8)
    m = md.m
    z_u = u - s.uc
    z_q = q - s.qc
    z_r = r - s.rc
    a_p = md.r4_Kp / (md.Ix - md.r5_Kpdot)
    a_w = (md.r3_Zq + m) / (m - md.r3_Zwdot)
    a_v = (md.r3_Yr - m) / (m - md.r3_Yvdot)
    tau_u = s.uc_d - g.c_zu1 * z_u - g.c_zu3 * z_u * z_u * z_u - cbx - z_p * a_p * pe  # (28)
    tau_q = (
        s.qc_d - a_w * u * z_w - eth * cf - epsi * sf / ct - ephi * sf * tt - g.c_zq1 * z_q - g.c_zq3 * z_q * z_q * z_q
    )  # (47)
    tau_r = (
        s.rc_d + a_v * u * z_v - epsi * cf / ct + eth * sf - ephi * cf * tt - g.c_zr1 * z_r - g.c_zr3 * z_r * z_r * z_r
    )  # (48), corrected
    T, delta_r, delta_s = design_inputs(md, u, v, w, p, q, r, st, tau_u, tau_q, tau_r)  # (13)-(15)
    return T, delta_r, delta_s


@register_jitable
def _surge_rate_range(x: Any, T_lo: float, T_hi: float, md: PaperParams, g: ConstrainedGains) -> tuple[float, float]:
    """Surge accelerations the thrust range allows in the controller's model, from (13):
    u' = (T - f_T(x)) / (m - Xa), scaled by ``thrust_margin``."""
    u = x[0]
    v = x[1]
    w = x[2]
    q = x[4]
    r = x[5]
    m = md.m
    f_T = -((md.r3_Xwq - m) * w * q + (md.r3_Xvr + m) * v * r + md.r2_Xuu * u * u + md.r2_Xvv * v * v)
    a_lo = g.thrust_margin * (T_lo - f_T) / (m - md.r3_Xudot)
    a_hi = g.thrust_margin * (T_hi - f_T) / (m - md.r3_Xudot)
    return min(a_lo, 0.0), max(a_hi, 0.0)


@register_jitable
def _decay(xi: float, c: float, forcing: float, dt: float) -> float:
    """Exact zero-order-hold step of xi' = -c xi + forcing (c > 0)."""
    e = math.exp(-c * dt)
    return e * xi + (1.0 - e) / c * forcing


@register_jitable
def allocate_npsauv(
    T0: float,
    dr0: float,
    ds0: float,
    x: Any,
    n_prev: float,
    dr_prev: float,
    ds_prev: float,
    dt: float,
    md: PaperParams,
    pr: Propeller,
) -> tuple[float, float, float, float, float, float]:
    """Allocation to the NPS AUV II (``models.npsauv``; ``propeller_allocation`` signature): shaft
    through the propeller model inside its range and rate, fins inside range and rate (the law's
    model (6) has the plant's fin coefficients, so the fin demands are the plant's angles)."""
    u = x[0]
    n_lo, n_hi = shaft_rpm_range(u, n_prev, dt, pr)
    n = _clip(shaft_rpm_for_thrust(T0, u, pr), n_lo, n_hi)
    T_a = propeller_thrust(n, u, pr)
    fm = pr.fin_max_rad
    step = pr.fin_rate_rad_s * dt
    dr = _clip(dr0, max(-fm, dr_prev - step), min(fm, dr_prev + step))
    ds = _clip(ds0, max(-fm, ds_prev - step), min(fm, ds_prev + step))
    T_lo = propeller_thrust(max(-pr.n_max_rpm, pr.prop_floor * u / pr.k_adv * _RPM_PER_RAD_S), u, pr)
    T_hi = propeller_thrust(pr.n_max_rpm, u, pr)
    return n, dr, ds, T_a, T_lo, T_hi


register_allocator(tuple(Propeller._fields), allocate_npsauv)


@register_jitable
def constrained_control(
    x: Any, ref: Any, ref_dot: Any, s: ConstrainedState, md: PaperParams, pr: Any, g: ConstrainedGains, dt: float
) -> tuple[bool, tuple[float, float, float, float, float], tuple[float, float, float, float], ConstrainedState]:
    """One sample of the constrained law.

    Parameters: x (12,) rigid-body state, ref (12,) reference, ref_dot (12,) (the reference's NED velocity,
    for the LOS rate feed-forward only: the command filters supply the other derivatives), s the controller state, dt the sample period [s].

    Returns (ok, commands, demands, new_state): commands = (delta_r, delta_s, delta_bp, delta_bs,
    n_rpm) for the full plant, all inside the actuator ranges; demands = the unlimited
    (T, delta_r, delta_s, delta_b) of (13)-(15).  ok is False (and everything NaN) when
    u < min_surge or |cos theta| < cos_theta_min.
    """
    u = x[0]
    nan = math.nan
    if not (u >= g.min_surge) or not (abs(math.cos(x[10])) >= g.cos_theta_min):
        return False, (nan, nan, nan, nan, nan), (nan, nan, nan, nan), s
    u0, q0, r0, z_p, pe, z_v, z_w, cbx = _virtual_controls(x, ref, s, md, g)
    if g.use_los > 0.5 and g.use_los_rate > 0.5:
        dq, dr_ff = los_rate_offsets(x, ref, ref_dot, s, g)
        q0 += dq
        r0 += dr_ff
    T0, dr0, ds0 = _demands(x, ref, s, md, g, z_p, pe, z_v, z_w, cbx)
    # allocation through the plant's propeller and fin models (per model family: propeller_allocation)
    n, dr, ds, T_a, T_lo, T_hi = allocate(T0, dr0, ds0, x, s.n_prev, s.dr_prev, s.ds_prev, dt, md, pr)
    # compensating signals (Farrell eq. (13)): surge, then the body-x position error
    d_u = (T_a - T0) / (md.m - md.r3_Xudot)
    xi_u = _decay(s.xi_u, g.c_zu1, d_u, dt)
    xi_x = _decay(s.xi_x, g.k_x, (s.uc - u0) + s.xi_u, dt)
    # integrator of the compensated position error (body axes), bounded
    sm = g.sigma_max
    _, by, bz = body_position_error(x, ref)
    sx = _clip(s.sx + dt * cbx, -sm, sm)
    sy = _clip(s.sy + dt * by, -sm, sm)
    sz = _clip(s.sz + dt * bz, -sm, sm)
    # command filters
    a_lo, a_hi = _surge_rate_range(x, T_lo, T_hi, md, g)
    lim = g.use_filter_limits > 0.5
    uc, uc_d = command_filter(s.uc, s.uc_d, u0, g.u_min, g.u_max, a_lo, a_hi, g.w_u, dt, lim)
    big = 1e300
    qc, qc_d = command_filter(s.qc, s.qc_d, q0, -g.qr_max, g.qr_max, -big, big, g.w_qr, dt, lim)
    r_lo, r_hi = yaw_rate_command_range(u, ref[5], g)
    rc, rc_d = command_filter(s.rc, s.rc_d, r0, r_lo, r_hi, -big, big, g.w_qr, dt, lim)
    xi_psi = heading_compensator(s.xi_psi, r0, r_lo, r_hi, x[9], x[10], g, dt) if lim else 0.0
    am = g.att_max
    kl = max(g.use_los, g.use_crab) * los_integral_gain(u, g)  # critically damped: s^2 + k s + u kl
    sps = math.sin(x[11])
    cps = math.cos(x[11])
    byc = crab_input(by, los_distance(u, g), g)
    s_n = _clip(s.s_n + dt * kl * byc * sps, -am, am)  # s_psi' = -kl b_y projected on (-sin, cos)
    s_e = _clip(s.s_e - dt * kl * byc * cps, -am, am)
    new = ConstrainedState(sx, sy, sz, s_n, s_e, xi_x, xi_u, uc, uc_d, qc, qc_d, rc, rc_d, n, dr, ds, 1.0, xi_psi)
    return True, (dr, ds, -ds, -ds, n), (T0, dr0, ds0, -ds0), new
