"""The full NPS AUV II model of Healey & Lienard (1993), as in Fossen's MSS ``npsauv.m``.

This is the "full" plant: 6-DOF rigid body plus added mass, the complete Healey & Lienard
hydrodynamic coefficient set, cross-flow drag by strip theory, a quasi-steady propeller
and first-order actuator dynamics.  It reproduces ``npsauv.m`` of the MSS toolbox
(GitHub ``cybergalactic/MSS``, commit 736a3d128ccd5ecb3736eba231bbf046de7bdafa,
``CRAFT/AUV/models/npsauv.m``) to rounding: see ``tests/reference/test_mss_npsauv.py``
(100 reference evaluations, relative error <= 1e-9).

State (``FULL_STATE_LABELS``, MSS order, 17 entries)::

    x = [u, v, w, p, q, r, x, y, z, phi, theta, psi,       (same as models.paper.STATE_LABELS)
         delta_r, delta_s, delta_bp, delta_bs, n_rpm]      (actuator states)

in [m/s, rad/s, m (NED, z down), rad (zyx Euler), rad (fins), rpm (shaft)].
Input (``FULL_INPUT_LABELS``): the commands of the five actuators [rad, rpm].

Model (equation numbers refer to the list below; r_i = (rho/2) L^i, m' = mass / r3)

1. Actuators: ``a = clip(x[12:17], +/-[d_max]*4 + [n_max])`` (the *state* is clipped, not the
   command), ``a_dot = (ui - a) / T`` with the fin and shaft time constants.  Shaft speed
   n = a_5 2 pi / 60 [rad/s].
2. Propeller: prop = 0.012 n / (u_r + 1e-10),  X_prop = Cd0 (|prop| prop - 1) (Cd0 = -Xuu:
   thrust minus hull drag), Ct = 0.008 L^2 |prop| prop / 2, Ct1 = 0.008 L^2 / 2,
   eps = -1 + sign(n)/sign(u_r + 1e-10) (sqrt(Ct + 1) - 1) / (sqrt(Ct1 + 1) - 1 + 1e-10).
3. Control forces tau_c (fin lift, fin drag, propeller and thrust-reduction terms in eps).
4. Hydrodynamic plus rigid-body Coriolis forces tau_h (Healey & Lienard).
5. Cross-flow drag tau_cf: strip sum over the nodes x_k = -L/2 + k L/n_strips, k = 0..n_strips.
6. Restoring forces tau_g = -g(eta) (Fossen's ``gvect``).
7. nu_dot = nu_c_dot + M^-1 (tau_c + tau_h + tau_cf + tau_g), M = M_RB + M_A constant;
   eta_dot = diag(R_zyx, T_zyx) nu (eqs. (2)-(5) of the paper).

Ocean current: a constant NED current V_c [m/s] (``Environment.current_ned_m_s``).
nu_c = R_zyx^T V_c; all force terms use the relative velocities u_r, v_r, w_r (as
``npsauv.m``), kinematics the absolute ones, and nu_c_dot = nu_c x omega (exact for a
constant NED current).  Two deliberate differences from ``npsauv.m``, both invisible
at zero current: ``npsauv.m`` projects the current with the yaw angle only and keeps only
the r terms of nu_c_dot (exact for phi = theta = 0, p = q = 0), and it computes the
propeller advance ratio from the absolute u, where this module uses u_r (the water
relative inflow, so that thrust does not depend on the current).

Sign findings (see ``docs/models.md``; checked against the reference CSV): ``npsauv.m``
writes the heave rigid-body Coriolis term as ``+mass (v_r p - u_r q - zG (p^2 + q^2))``
and the pitch gyroscopic term as ``-(Iz - Ix) p r``; the Newton-Euler equations (Fossen)
and the paper's (6c), (6e) have the opposite signs of both.  Its cross-flow pitch moment
uses ``(w_r + x q)`` where the moment of the strip heave forces needs ``-(w_r - x q)``.
``variant="mss"`` (default) reproduces ``npsauv.m``; ``variant="corrected"`` flips those
three signs (Newton-Euler rigid body, consistent strip moment).

Propeller domain: when Ct < -1, i.e. prop = 0.012 n / u_r < -sqrt(2 / (0.008 L^2)) = -2.98
(reverse thrust, n and u_r of opposite signs), ``eps`` is complex in ``npsauv.m``; here ``npsauv_rhs()`` raises
``auvtrack.errors.ControlError`` and ``npsauv_rhs_into()`` (the kernel) returns status
``STATUS_PROPELLER_DOMAIN`` with NaN derivatives.  Never a silent NaN.

One source: ``npsauv_rhs_into()`` is a plain function (``numba.extending.register_jitable``),
compiled into the simulation kernels and by ``npsauv_rhs_kernel``, and run as Python by
``npsauv_rhs()``.  Parameters arrive as the named record ``NpsAuvParams``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ..errors import ConfigError, ControlError
from ..vehicles import Environment, Vehicle, default_vehicle, load_environment, load_vehicle
from .kinematics import J1_apply, J1_rows, J1_trig, J2_apply_trig
from .npsauv_params import VARIANTS, NpsAuvParams, npsauv_mass_matrix, npsauv_params
from .npsauv_terms import (
    CROSSFLOW_EPS,
    PROP_EPS,
    actuator_rates,
    control_forces,
    crossflow_sums,
    current_in_body,
    hydro_forces,
    hydro_moments,
    minv_apply,
    propeller_advance,
    restoring_forces,
    thrust_reduction,
)
from .paper import STATE_LABELS

__all__ = [
    "FULL_STATE_LABELS",
    "FULL_INPUT_LABELS",
    "N_FULL_STATES",
    "N_FULL_INPUTS",
    "VARIANTS",
    "STATUS_OK",
    "STATUS_PROPELLER_DOMAIN",
    "STATUS_NONFINITE",
    "PROP_EPS",
    "CROSSFLOW_EPS",
    "NpsAuvParams",
    "npsauv_mass_matrix",
    "npsauv_params",
    "npsauv_rhs_into",
    "npsauv_rhs_kernel",
    "npsauv_rhs",
    "npsauv_speed",
    "shaft_rpm_from_thrust",
    "shaft_speed_from_thrust",
    "paper_inputs_to_full_commands",
    "NpsAuvModel",
]

FULL_STATE_LABELS: tuple[str, ...] = STATE_LABELS + ("delta_r", "delta_s", "delta_bp", "delta_bs", "n_rpm")
FULL_INPUT_LABELS: tuple[str, ...] = ("delta_r_cmd", "delta_s_cmd", "delta_bp_cmd", "delta_bs_cmd", "n_cmd_rpm")
N_FULL_STATES = 17
N_FULL_INPUTS = 5

STATUS_OK = 0
STATUS_PROPELLER_DOMAIN = 1
"""Ct < -1 (reverse thrust) or u_r + 1e-10 == 0: the propeller model of npsauv.m is undefined."""
STATUS_NONFINITE = 2
"""A derivative came out NaN or inf (non-finite input, or theta at +/-90 deg)."""


@register_jitable(inline="always")
def _clip(a: Any, lim: Any) -> Any:
    return min(max(a, -lim), lim)


@register_jitable  # not inlined: numba's IR inliner warns on its strip loop (pytest turns warnings into errors)
def npsauv_rhs_into(x: Any, ui: Any, P: Any, out: Any) -> Any:
    """Full-model x_dot written into ``out`` (17,); returns a status code.  The one source of the model.

    Parameters
    ----------
    x : (17,) float64 array
        State, ``models.npsauv.FULL_STATE_LABELS``.
    ui : (5,) float64 array
        Commands, ``models.npsauv.FULL_INPUT_LABELS`` [rad, rpm].
    P : NpsAuvParams
        From ``npsauv_params()``.
    out : (17,) float64 array
        Receives x_dot.

    Returns
    -------
    int
        ``STATUS_OK`` (0); ``STATUS_PROPELLER_DOMAIN`` (1): Ct < -1 or u_r + 1e-10 == 0, the
        propeller model is undefined, ``out`` is all NaN; ``STATUS_NONFINITE`` (2): some
        derivative is NaN or inf.  (``npsauv_rhs()`` raises instead.)
    """
    u = x[0]
    v = x[1]
    w = x[2]
    p = x[3]
    q = x[4]
    r = x[5]
    phi = x[9]
    theta = x[10]
    psi = x[11]
    cf = math.cos(phi)
    sf = math.sin(phi)
    ct = math.cos(theta)
    st = math.sin(theta)
    R = J1_trig(cf, sf, ct, st, math.cos(psi), math.sin(psi))
    uc, vc, wc = current_in_body(R, P)
    u_r = u - uc
    v_r = v - vc
    w_r = w - wc

    # (1) actuators
    fmax = P.fin_max
    d_r = _clip(x[12], fmax)
    d_s = _clip(x[13], fmax)
    d_bp = _clip(x[14], fmax)
    d_bs = _clip(x[15], fmax)
    n_a = _clip(x[16], P.n_max_rpm)
    n_p = n_a / 60.0 * 2.0 * math.pi

    # (2) propeller
    ue = u_r + PROP_EPS
    if ue != ue:  # NaN surge speed: nothing below is meaningful
        return _all_nan(out, STATUS_NONFINITE)
    if ue == 0.0:
        return _all_nan(out, STATUS_PROPELLER_DOMAIN)
    Xprop, Ct = propeller_advance(ue, n_p, P)
    if Ct < -1.0:
        return _all_nan(out, STATUS_PROPELLER_DOMAIN)
    eps = thrust_reduction(Ct, n_p, ue, P)

    _body_rates_into(
        P, (u, v, w, p, q, r), (uc, vc, wc), (u_r, v_r, w_r), (cf, sf, ct, st), (d_r, d_s, d_bp, d_bs), eps, Xprop, out
    )
    # kinematics, paper eqs. (2)-(5)
    out[6], out[7], out[8] = J1_apply(R, u, v, w)
    out[9], out[10], out[11] = J2_apply_trig(cf, sf, ct, st, p, q, r)
    # actuator states
    out[12], out[13], out[14], out[15], out[16] = actuator_rates(ui, (d_r, d_s, d_bp, d_bs, n_a), P)
    for i in range(17):
        if not math.isfinite(out[i]):
            return STATUS_NONFINITE
    return STATUS_OK


@register_jitable(inline="always")
def _all_nan(out: Any, status: Any) -> Any:
    """Fill ``out`` with NaN and return ``status`` (the propeller model is undefined)."""
    for i in range(17):
        out[i] = math.nan
    return status


@register_jitable(inline="always")
def _body_rates_into(
    P: Any, nu: Any, nu_c: Any, nu_r: Any, trig: Any, fins: Any, eps: Any, Xprop: Any, out: Any
) -> None:
    """Items (3)-(7): nu_dot = nu_c_dot + M^-1 (tau_c + tau_h + tau_cf + tau_g) into ``out[0:6]``."""
    u, v, w, p, q, r = nu
    uc, vc, wc = nu_c
    u_r, v_r, w_r = nu_r
    cf, sf, ct, st = trig
    dnc0 = vc * r - wc * q
    dnc1 = wc * p - uc * r
    dnc2 = uc * q - vc * p
    tau1, tau2, tau3, tau4, tau5, tau6 = control_forces(P, u_r, v_r, w_r, p, q, r, fins, eps, Xprop)  # (3)
    Cy, Cz, Cm, Cn = crossflow_sums(P, v_r, w_r, q, r)  # (5)
    half_rho = P.rho / 2.0
    g0, g1, g2, g3, g4, g5 = restoring_forces(P, cf, sf, ct, st)  # (6)
    X_h, Y_h, Z_h = hydro_forces(P, u_r, v_r, w_r, p, q, r)  # (4)
    K_h, M_h, N_h = hydro_moments(P, u_r, v_r, w_r, p, q, r)
    # (7) nu_dot = nu_c_dot + M^-1 tau
    t0 = tau1 + X_h + 0.0 - g0
    t1 = tau2 + Y_h + half_rho * -Cy - g1
    t2 = tau3 + Z_h + half_rho * -Cz - g2
    t3 = tau4 + K_h + 0.0 - g3
    t4 = tau5 + M_h + half_rho * -Cm - g4
    t5 = tau6 + N_h + half_rho * -Cn - g5
    out[0], out[1], out[2], out[3], out[4], out[5] = minv_apply(P, t0, t1, t2, t3, t4, t5)
    out[0] += dnc0
    out[1] += dnc1
    out[2] += dnc2


npsauv_rhs_kernel = njit(cache=True)(npsauv_rhs_into)
"""``npsauv_rhs_into()`` compiled on its own (tests, tools); the simulation loops compile it in."""


def npsauv_rhs(t: float, x: Any, ui: Any, params: NpsAuvParams) -> np.ndarray:
    """State derivative of the full NPS AUV II model (MSS ``npsauv.m``): ``npsauv_rhs_into()`` run as Python.

    Parameters
    ----------
    t : float [s]
        Time (unused: the model is time invariant).
    x : (17,) array
        ``FULL_STATE_LABELS`` [m/s, rad/s, m, rad, rad (fins), rpm].
    ui : (5,) array
        ``FULL_INPUT_LABELS``: fin commands [rad] and shaft speed command [rpm].
    params : NpsAuvParams
        From ``npsauv_params()``.

    Returns
    -------
    (17,) ndarray
        x_dot [m/s^2, rad/s^2, m/s, rad/s, rad/s (fins), rpm/s].

    Raises
    ------
    ConfigError
        ``x`` or ``ui`` has the wrong length or a NaN / inf entry.
    ControlError
        The propeller model is undefined: Ct < -1 (reverse thrust, eps complex in npsauv.m)
        or u_r + 1e-10 == 0.
    """
    P = params
    if len(x) != N_FULL_STATES or len(ui) != N_FULL_INPUTS:
        raise ConfigError(f"full model expects x of length 17 and ui of length 5, got {len(x)} and {len(ui)}")
    xs = np.array([float(a) for a in x])
    us = np.array([float(a) for a in ui])
    for label, val in zip(FULL_STATE_LABELS + FULL_INPUT_LABELS, list(xs) + list(us)):
        if not math.isfinite(val):
            raise ConfigError(f"full model: {label} = {val!r} is not finite; give finite states and commands")
    out = np.empty(N_FULL_STATES)
    if npsauv_rhs_into(xs, us, P, out) == STATUS_PROPELLER_DOMAIN:
        raise ControlError(_propeller_domain_message(xs, P))
    return out


def _propeller_domain_message(x: np.ndarray, P: NpsAuvParams) -> str:
    """Why the propeller model is undefined at state x (the quantities of step (2) of the module docstring)."""
    R = np.array(J1_rows(x[9], x[10], x[11]))
    u_r = float(x[0] - R[:, 0] @ np.array([P.Vc_x, P.Vc_y, P.Vc_z]))
    if u_r + PROP_EPS == 0.0:
        return (
            "full model: u_r + 1e-10 = 0, the propeller advance ratio 0.012 n / u is undefined; "
            "avoid this exact surge speed"
        )
    n_p = _clip(x[16], P.n_max_rpm) / 60.0 * 2.0 * math.pi
    prop = P.k_adv * n_p / (u_r + PROP_EPS)
    Ct = P.k_thrust * P.L * P.L * abs(prop) * prop / 2.0
    return (
        f"full model: propeller thrust coefficient Ct = {Ct:.6g} < -1 at n = {x[16]:.6g} rpm, u_r = {u_r:.6g} m/s "
        "(reverse thrust; npsauv.m's eps = sqrt(Ct + 1) is complex); keep 0.012 n / u_r > "
        f"{-math.sqrt(2.0 / (P.k_thrust * P.L * P.L)):.4g} (n in rad/s)"
    )


def npsauv_speed(x: Any) -> float:
    """Speed U = sqrt(u^2 + v^2 + w^2) [m/s], the second output of ``npsauv.m``."""
    return math.sqrt(float(x[0]) ** 2 + float(x[1]) ** 2 + float(x[2]) ** 2)


@register_jitable(inline="always")
def shaft_rpm_from_thrust(T: Any, u: Any, P: Any) -> Any:
    """Shaft speed [rpm] whose quasi-steady propeller force is the paper's net force T (u > 0 assumed).

    |prop| prop = T / (r2 Cd0 u^2), n = prop (u + 1e-10) / k_adv, clipped to +/- n_max; see
    ``shaft_speed_from_thrust()`` (the checked Python entry point) for the derivation.
    """
    pp = T / (P.r2 * P.Cd0 * u * u)  # |prop| prop
    prop = math.copysign(math.sqrt(abs(pp)), pp)
    rpm = prop * (u + PROP_EPS) / P.k_adv * 60.0 / (2.0 * math.pi)
    return min(max(rpm, -P.n_max_rpm), P.n_max_rpm)


def shaft_speed_from_thrust(T: float, u: float, params: NpsAuvParams) -> float:
    """Shaft speed [rpm] at which the full model's propeller gives the paper's net force T.

    The full model's surge propeller term is r2 u^2 X_prop = r2 u^2 Cd0 (|prop| prop - 1),
    prop = k n / (u + 1e-10), k = 0.012, n [rad/s].  The paper's (6a) writes the hull drag as
    r2 Xuu u^2 = -r2 Cd0 u^2, so its net propulsion force is

        T = r2 Cd0 u^2 |prop| prop,

    hence |prop| prop = T / (r2 Cd0 u^2), prop = sign(T) sqrt(|T| / (r2 Cd0 u^2)),
    n = prop (u + 1e-10) / k, converted to rpm and clipped to +/- n_max.  For u >> 1e-10
    this is T = r2 Cd0 k^2 n |n|: the force does not depend on u.  The thrust-reduction
    terms of the full model (in eps) and the shaft lag (T = 0.1 s) are not part of T.

    Parameters
    ----------
    T : float [N]
        Net propulsion force of model (6).
    u : float [m/s]
        Surge speed relative to the water, > 0.
    params : NpsAuvParams
        From ``npsauv_params()``.

    Returns
    -------
    float [rpm], in [-n_max, n_max].

    Raises
    ------
    ControlError
        ``u <= 0`` or non-finite (the quasi-steady propeller model needs forward motion),
        or ``T`` non-finite.
    """
    T, u = float(T), float(u)
    if not math.isfinite(T):
        raise ControlError(f"shaft_speed_from_thrust: thrust T = {T!r} N is not finite")
    if not (math.isfinite(u) and u > 0.0):
        raise ControlError(
            f"shaft_speed_from_thrust: surge speed u = {u!r} m/s must be > 0; the npsauv.m "
            "propeller force r2 u^2 Cd0 |prop| prop with prop = 0.012 n / u needs forward motion"
        )
    return float(shaft_rpm_from_thrust(T, u, params))


def paper_inputs_to_full_commands(
    T: float, delta_r: float, delta_s: float, delta_b: float, u: float, params: NpsAuvParams
) -> np.ndarray:
    """Commands of the full plant from the inputs of model (6).

    ``[delta_r, delta_s, delta_b, delta_b, n]``: both bow planes get delta_b (the full model's
    per-plane Mdb then gives the paper's 2 Mdb delta_b of (6e)), n from
    ``shaft_speed_from_thrust()``.  Fin commands are passed through unclipped (the plant
    saturates its actuator state, as npsauv.m).

    Parameters
    ----------
    T : float [N]
    delta_r, delta_s, delta_b : float [rad]
    u : float [m/s]
        Surge speed relative to the water (> 0).
    params : NpsAuvParams

    Returns
    -------
    (5,) ndarray : ``FULL_INPUT_LABELS`` [rad, rad, rad, rad, rpm].
    """
    n_rpm = shaft_speed_from_thrust(T, u, params)
    return np.array([float(delta_r), float(delta_s), float(delta_b), float(delta_b), n_rpm])


@dataclass(frozen=True, slots=True)
class NpsAuvModel:
    """The full model bound to a vehicle and an environment: ``f(t, x, u)`` (python-control shape).

    Defaults: the MSS NPS AUV II (``nps-auv-ii-mss``), ``load_environment("mss")``
    (rho = 1025 kg/m^3) and ``variant="mss"`` (reproduces npsauv.m).
    """

    vehicle: Vehicle = field(default_factory=lambda: load_vehicle(default_vehicle("npsauv")))
    environment: Environment = field(default_factory=lambda: load_environment("mss"))
    variant: str = "mss"
    params: NpsAuvParams = field(init=False, repr=False)

    state_labels = FULL_STATE_LABELS
    input_labels = FULL_INPUT_LABELS

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", npsauv_params(self.vehicle, self.environment, variant=self.variant))

    def dynamics(self, t: float, x: Any, u: Any) -> np.ndarray:
        """x_dot (17,) of the full model; checks shapes and finiteness, see ``npsauv_rhs()``."""
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        if x.shape != (N_FULL_STATES,) or u.shape != (N_FULL_INPUTS,):
            raise ConfigError(f"full model expects x of shape (17,) and u of shape (5,), got {x.shape} and {u.shape}")
        return npsauv_rhs(t, x, u, self.params)

    def commands_from_paper_inputs(self, tau: Any, u: float) -> np.ndarray:
        """(5,) full-plant commands from ``tau = [T, delta_r, delta_s, delta_b]`` at surge speed ``u``."""
        T, dr, ds, db = (float(a) for a in tau)
        return paper_inputs_to_full_commands(T, dr, ds, db, u, self.params)
