"""The full NPS AUV II model of Healey & Lienard (1993), as in Fossen's MSS ``npsauv.m``.

This is the "full" plant: 6-DOF rigid body plus added mass, the complete Healey & Lienard
hydrodynamic coefficient set, cross-flow drag by strip theory, a quasi-steady propeller
and first-order actuator dynamics.  It reproduces ``npsauv.m`` of the MSS toolbox
(GitHub ``cybergalactic/MSS``, commit 736a3d128ccd5ecb3736eba231bbf046de7bdafa,
``CRAFT/AUV/models/npsauv.m``) to rounding: see ``tests/reference/test_mss_npsauv.py``
(100 reference evaluations, relative error <= 1e-9).

State (:data:`FULL_STATE_LABELS`, MSS order, 17 entries)::

    x = [u, v, w, p, q, r, x, y, z, phi, theta, psi,       (same as models.paper.STATE_LABELS)
         delta_r, delta_s, delta_bp, delta_bs, n_rpm]      (actuator states)

in [m/s, rad/s, m (NED, z down), rad (zyx Euler), rad (fins), rpm (shaft)].
Input (:data:`FULL_INPUT_LABELS`): the commands of the five actuators [rad, rpm].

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
(reverse thrust, n and u_r of opposite signs), ``eps`` is complex in ``npsauv.m``; here :func:`npsauv_rhs` raises
:class:`~auvtrack.errors.ControlError` and the numba twin returns status
:data:`STATUS_PROPELLER_DOMAIN` with NaN derivatives.  Never a silent NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError, ControlError
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from ..vehicles.coefficients import HYDRODYNAMIC_NAMES
from .kinematics import J1
from .paper import STATE_LABELS

__all__ = [
    "FULL_STATE_LABELS",
    "FULL_INPUT_LABELS",
    "N_FULL_STATES",
    "N_FULL_INPUTS",
    "FULL_PARAM_LABELS",
    "N_FULL_PARAMS",
    "VARIANTS",
    "STATUS_OK",
    "STATUS_PROPELLER_DOMAIN",
    "STATUS_NONFINITE",
    "PROP_EPS",
    "CROSSFLOW_EPS",
    "npsauv_mass_matrix",
    "pack_npsauv_params",
    "npsauv_rhs",
    "npsauv_speed",
    "shaft_speed_from_thrust",
    "paper_inputs_to_full_commands",
    "NpsAuvModel",
]

FULL_STATE_LABELS: tuple[str, ...] = STATE_LABELS + ("delta_r", "delta_s", "delta_bp", "delta_bs", "n_rpm")
FULL_INPUT_LABELS: tuple[str, ...] = ("delta_r_cmd", "delta_s_cmd", "delta_bp_cmd", "delta_bs_cmd", "n_cmd_rpm")
N_FULL_STATES = 17
N_FULL_INPUTS = 5

VARIANTS: tuple[str, ...] = ("mss", "corrected")
"""``"mss"``: reproduce npsauv.m; ``"corrected"``: Newton-Euler heave/pitch signs, consistent strip moment."""

STATUS_OK = 0
STATUS_PROPELLER_DOMAIN = 1
"""Ct < -1 (reverse thrust) or u_r + 1e-10 == 0: the propeller model of npsauv.m is undefined."""
STATUS_NONFINITE = 2
"""A derivative came out NaN or inf (non-finite input, or theta at +/-90 deg)."""

PROP_EPS = 1e-10
"""npsauv.m ``eps_prop``: added to u in the advance ratio and to the eps denominator [m/s, -]."""
CROSSFLOW_EPS = 1e-6
"""npsauv.m ``epsilon_drag``: added to the local cross-flow speed [m/s]."""

# ---------------------------------------------------------------------------------------------
# Packed parameter vector: scalars, then M^-1 (row major), then the 94 nondimensional
# coefficients in HYDRODYNAMIC_NAMES order.  F_* index constants are shared with the numba
# kernel simulation/_kernels/full.py.
_SCALAR_LABELS: tuple[str, ...] = (
    "L", "rho", "r2", "r3", "r4", "r5", "mass", "m_nd",    # m_nd = m' = mass / r3
    "W", "B", "xG", "yG", "zG", "xB", "yB", "zB",          # [N], [m] (r_g, r_b from the body origin)
    "Ix", "Iy", "Iz", "Ixy", "Iyz", "Ixz",                 # [kg m^2], signed products (npsauv.m)
    "Cd0", "k_adv", "k_thrust", "n_max_rpm", "T_prop",     # propeller: Cd0 = -Xuu, 0.012, 0.008, rpm, s
    "fin_max", "T_fin",                                    # [rad], [s]
    "Cdy", "Cdz", "Hx", "Bx", "n_strips", "dx_strip",      # cross-flow strip model
    "Vcx", "Vcy", "Vcz",                                   # constant NED current [m/s]
    "s_heave", "s_pitch", "s_cfm",                         # sign variant: +1 npsauv.m, -1 corrected
)
(F_L, F_RHO, F_R2, F_R3, F_R4, F_R5, F_MASS, F_MND,
 F_W, F_B, F_XG, F_YG, F_ZG, F_XB, F_YB, F_ZB,
 F_IX, F_IY, F_IZ, F_IXY, F_IYZ, F_IXZ,
 F_CD0, F_KADV, F_KTHRUST, F_NMAX, F_TPROP,
 F_FINMAX, F_TFIN,
 F_CDY, F_CDZ, F_HX, F_BX, F_NSTRIPS, F_DX,
 F_VCX, F_VCY, F_VCZ,
 F_SHEAVE, F_SPITCH, F_SCFM) = range(len(_SCALAR_LABELS))
F_MINV = len(_SCALAR_LABELS)
"""Start of M^-1 (6 x 6, row major): element (i, j) at F_MINV + 6 i + j."""
F_HYDRO = F_MINV + 36
"""Start of the nondimensional coefficients (HYDRODYNAMIC_NAMES order)."""
(F_XPP, F_XQQ, F_XRR, F_XPR, F_XUDOT, F_XWQ, F_XVP, F_XVR, F_XQDS, F_XQDB, F_XRDR, F_XVV, F_XWW,
 F_XVDR, F_XWDS, F_XWDB, F_XDSDS, F_XDRDR, F_XQDSN, F_XWDSN, F_XDSDSN, F_XUU, F_YPDOT, F_YRDOT,
 F_YPQ, F_YQR, F_YVDOT, F_YP, F_YR, F_YVQ, F_YWP, F_YWR, F_YV, F_YVW, F_YDR, F_ZQDOT, F_ZPP,
 F_ZPR, F_ZRR, F_ZWDOT, F_ZQ, F_ZVP, F_ZVR, F_ZW, F_ZVV, F_ZDS, F_ZDB, F_ZQN, F_ZWN, F_ZDSN,
 F_KPDOT, F_KRDOT, F_KPQ, F_KQR, F_KVDOT, F_KP, F_KR, F_KVQ, F_KWP, F_KWR, F_KV, F_KVW, F_KDB,
 F_KPN, F_KPROP, F_MQDOT, F_MPP, F_MPR, F_MRR, F_MWDOT, F_MUQ, F_MVP, F_MVR, F_MUW, F_MVV,
 F_MDS, F_MDB, F_MQN, F_MWN, F_MDSN, F_NPDOT, F_NRDOT, F_NPQ, F_NQR, F_NVDOT, F_NP, F_NR, F_NVQ,
 F_NWP, F_NWR, F_NV, F_NVW, F_NDR, F_NPROP) = range(F_HYDRO, F_HYDRO + len(HYDRODYNAMIC_NAMES))
FULL_PARAM_LABELS: tuple[str, ...] = (
    _SCALAR_LABELS + tuple(f"Minv{i}{j}" for i in range(6) for j in range(6)) + HYDRODYNAMIC_NAMES)
N_FULL_PARAMS = len(FULL_PARAM_LABELS)
assert F_NPROP == N_FULL_PARAMS - 1 and FULL_PARAM_LABELS[F_MUW] == "Muw"

# Signs (s_heave, s_pitch, s_cfm) of each variant.
_VARIANT_SIGNS = {"mss": (1.0, 1.0, 1.0), "corrected": (-1.0, -1.0, -1.0)}


def npsauv_mass_matrix(vehicle: Vehicle, environment: Environment) -> np.ndarray:
    """Constant mass matrix M = M_RB + M_A of ``npsauv.m`` (Fossen 2021, eqs. (3.44), (6.47)).

    M_RB = [[mass I3, -mass S(r_g)], [mass S(r_g), I_g]] with the signed products of inertia
    (I_g holds -Ixy, -Iyz, -Ixz off the diagonal); M_A = -r3 T A T, T = diag(1, 1, 1, L, L, L),
    A the added-mass derivatives Xudot; Yvdot, Ypdot, Yrdot; Zwdot, Zqdot; Kvdot, Kpdot, Krdot;
    Mwdot, Mqdot; Nvdot, Npdot, Nrdot.

    Returns
    -------
    (6, 6) ndarray [kg, kg m, kg m^2]
    """
    rb = vehicle.rigid_body
    h = vehicle.hydro
    vehicle.require(HYDRODYNAMIC_NAMES, "full NPS AUV II (npsauv)")
    L = rb.length_m
    r3 = 0.5 * environment.density_kg_m3 * L**3
    xg, yg, zg = rb.r_g_m
    S = np.array([[0.0, -zg, yg], [zg, 0.0, -xg], [-yg, xg, 0.0]])
    MRB = np.zeros((6, 6))
    MRB[:3, :3] = rb.mass_kg * np.eye(3)
    MRB[:3, 3:] = -rb.mass_kg * S
    MRB[3:, :3] = rb.mass_kg * S
    MRB[3:, 3:] = rb.inertia_matrix
    A = np.zeros((6, 6))
    A[0, 0] = h["Xudot"]
    A[1, 1], A[1, 3], A[1, 5] = h["Yvdot"], h["Ypdot"], h["Yrdot"]
    A[2, 2], A[2, 4] = h["Zwdot"], h["Zqdot"]
    A[3, 1], A[3, 3], A[3, 5] = h["Kvdot"], h["Kpdot"], h["Krdot"]
    A[4, 2], A[4, 4] = h["Mwdot"], h["Mqdot"]
    A[5, 1], A[5, 3], A[5, 5] = h["Nvdot"], h["Npdot"], h["Nrdot"]
    T = np.diag([1.0, 1.0, 1.0, L, L, L])
    MA = r3 * (T @ (-A) @ T)
    return MRB + MA


def pack_npsauv_params(vehicle: Vehicle | None = None, environment: Environment | None = None,
                       *, variant: str = "mss") -> np.ndarray:
    """Flat, read-only float64 parameter vector of the full model (see :data:`FULL_PARAM_LABELS`).

    Parameters
    ----------
    vehicle : Vehicle, optional
        Needs all of ``HYDRODYNAMIC_NAMES``, ``[propulsion]``, ``[crossflow]`` and a fin time
        constant > 0.  Default: ``load_vehicle("nps-auv-ii-mss")``.
    environment : Environment, optional
        Density, gravity (unused: W and B are given in N) and constant NED current.
        Default: ``load_environment("mss")`` (rho = 1025 kg/m^3).
    variant : {"mss", "corrected"}
        Sign variant, see the module docstring.

    Returns
    -------
    (N_FULL_PARAMS,) read-only ndarray

    Raises
    ------
    ConfigError
        Missing coefficients or tables, a fin rate limit (npsauv.m has none), a zero time
        constant, an unknown variant or a singular mass matrix.
    """
    vehicle = load_vehicle("nps-auv-ii-mss") if vehicle is None else vehicle
    environment = load_environment("mss") if environment is None else environment
    if variant not in _VARIANT_SIGNS:
        raise ConfigError(f"unknown npsauv variant {variant!r}; allowed: {', '.join(VARIANTS)}")
    vehicle.require(HYDRODYNAMIC_NAMES, "full NPS AUV II (npsauv)")
    if vehicle.propulsion is None or vehicle.crossflow is None:
        raise ConfigError(f"vehicle '{vehicle.name}' needs [propulsion] and [crossflow] tables for the "
                          "full NPS AUV II model; use 'nps-auv-ii-mss' or add them to the TOML file")
    act, prop, cf = vehicle.actuators, vehicle.propulsion, vehicle.crossflow
    if act.fin_time_constant_s <= 0.0:
        raise ConfigError(f"vehicle '{vehicle.name}': actuators.fin_time_constant_s = {act.fin_time_constant_s!r}; "
                          "the full model has first-order fins and needs a time constant > 0 s (npsauv.m: 0.1 s)")
    if act.fin_rate_limit_rad_s != 0.0:
        raise ConfigError(f"vehicle '{vehicle.name}': actuators.fin_rate_limit_deg_s = "
                          f"{math.degrees(act.fin_rate_limit_rad_s)!r}, but the full model (npsauv.m) has no fin "
                          "rate limit; set it to 0")
    Cd0 = -vehicle.hydro["Xuu"]
    if not Cd0 > 0.0:
        raise ConfigError(f"vehicle '{vehicle.name}': Xuu = {vehicle.hydro['Xuu']!r} must be < 0 "
                          "(Xuu = -Cd0, npsauv.m Cd0 = 0.00385)")
    M = npsauv_mass_matrix(vehicle, environment)
    cond = np.linalg.cond(M)
    if not (np.isfinite(cond) and cond < 1e10):
        raise ConfigError(f"vehicle '{vehicle.name}': the mass matrix M_RB + M_A has condition number {cond:.3g} "
                          "(limit 1e10); check the mass, inertia and added-mass coefficients")
    Minv = np.linalg.inv(M)
    rb = vehicle.rigid_body
    rho, L = environment.density_kg_m3, rb.length_m
    r2, r3, r4, r5 = (0.5 * rho * L**i for i in (2, 3, 4, 5))
    scalars = (
        L, rho, r2, r3, r4, r5, rb.mass_kg, rb.mass_kg / r3,
        rb.weight_N, rb.buoyancy_N, *rb.r_g_m, *rb.r_b_m,
        rb.Ix_kg_m2, rb.Iy_kg_m2, rb.Iz_kg_m2, rb.Ixy_kg_m2, rb.Iyz_kg_m2, rb.Ixz_kg_m2,
        Cd0, prop.advance_coefficient, prop.thrust_coefficient, prop.max_speed_rpm, prop.time_constant_s,
        act.fin_limit_rad, act.fin_time_constant_s,
        cf.Cdy, cf.Cdz, cf.height_m, cf.breadth_m, float(cf.n_strips), L / cf.n_strips,
        *environment.current_ned_m_s,
        *_VARIANT_SIGNS[variant],
    )
    out = np.concatenate([np.asarray(scalars, dtype=np.float64), Minv.ravel(),
                          np.array([vehicle.hydro[n] for n in HYDRODYNAMIC_NAMES], dtype=np.float64)])
    assert out.shape == (N_FULL_PARAMS,)
    out.flags.writeable = False
    return out


def _sign(a: float) -> float:
    return 1.0 if a > 0.0 else (-1.0 if a < 0.0 else 0.0)


def _clip(a: float, lim: float) -> float:
    return min(max(a, -lim), lim)


def npsauv_rhs(t, x, ui, params) -> np.ndarray:
    """State derivative of the full NPS AUV II model (MSS ``npsauv.m``): pure numpy twin.

    Parameters
    ----------
    t : float [s]
        Time (unused: the model is time invariant).
    x : (17,) array
        :data:`FULL_STATE_LABELS` [m/s, rad/s, m, rad, rad (fins), rpm].
    ui : (5,) array
        :data:`FULL_INPUT_LABELS`: fin commands [rad] and shaft speed command [rpm].
    params : (N_FULL_PARAMS,) array
        From :func:`pack_npsauv_params`.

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
    xs = [float(a) for a in x]
    us = [float(a) for a in ui]
    for label, val in zip(FULL_STATE_LABELS + FULL_INPUT_LABELS, xs + us):
        if not math.isfinite(val):
            raise ConfigError(f"full model: {label} = {val!r} is not finite; give finite states and commands")
    u, v, w, p, q, r = xs[0:6]
    phi, theta, psi = xs[9:12]
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    R = J1((phi, theta, psi))                      # Rzyx, eq. (3)
    uc, vc, wc = R.T @ np.array([P[F_VCX], P[F_VCY], P[F_VCZ]])   # current in body axes, nu_c = R^T V_c
    u_r, v_r, w_r = u - uc, v - vc, w - wc
    dnc0, dnc1, dnc2 = vc * r - wc * q, wc * p - uc * r, uc * q - vc * p

    # (1) actuators: the state is saturated, first-order dynamics towards the command
    fmax, nmax = P[F_FINMAX], P[F_NMAX]
    d_r, d_s = _clip(xs[12], fmax), _clip(xs[13], fmax)
    d_bp, d_bs = _clip(xs[14], fmax), _clip(xs[15], fmax)
    n_a = _clip(xs[16], nmax)
    Tf, Tp = P[F_TFIN], P[F_TPROP]
    act_dot = ((us[0] - d_r) / Tf, (us[1] - d_s) / Tf, (us[2] - d_bp) / Tf, (us[3] - d_bs) / Tf,
               (us[4] - n_a) / Tp)
    n_p = n_a / 60.0 * 2.0 * math.pi

    L, r2, r3, r4, r5 = P[F_L], P[F_R2], P[F_R3], P[F_R4], P[F_R5]
    mass, m = P[F_MASS], P[F_MND]
    xG, yG, zG = P[F_XG], P[F_YG], P[F_ZG]

    # (2) propeller
    ue = u_r + PROP_EPS
    if ue == 0.0:
        raise ControlError("full model: u_r + 1e-10 = 0, the propeller advance ratio 0.012 n / u is undefined; "
                           "avoid this exact surge speed")
    Cd0 = P[F_CD0]
    prop = P[F_KADV] * n_p / ue
    Xprop = Cd0 * (abs(prop) * prop - 1.0)
    Ct = P[F_KTHRUST] * L * L * abs(prop) * prop / 2.0
    Ct1 = P[F_KTHRUST] * L * L / 2.0
    if Ct < -1.0:
        raise ControlError(
            f"full model: propeller thrust coefficient Ct = {Ct:.6g} < -1 at n = {xs[16]:.6g} rpm, u_r = {u_r:.6g} m/s "
            "(reverse thrust; npsauv.m's eps = sqrt(Ct + 1) is complex); keep 0.012 n / u_r > "
            f"{-math.sqrt(2.0 / (P[F_KTHRUST] * L * L)):.4g} (n in rad/s)")
    eps = -1.0 + _sign(n_p) / _sign(ue) * (math.sqrt(Ct + 1.0) - 1.0) / (math.sqrt(Ct1 + 1.0) - 1.0 + PROP_EPS)

    h = P
    # (3) control forces
    tau1 = (r3 * (h[F_XRDR] * u_r * r * d_r + (h[F_XQDS] * d_s + h[F_XQDB] * d_bp + h[F_XQDB] * d_bs) * u_r * q)
            + r2 * (h[F_XVDR] * u_r * v_r * d_r + (h[F_XWDS] * d_s + h[F_XWDB] * d_bs + h[F_XWDB] * d_bp) * u_r * w_r
                    + (h[F_XDSDS] * d_s * d_s + h[F_XDRDR] * d_r * d_r) * u_r * u_r)
            + r3 * h[F_XQDSN] * u_r * q * d_s * eps
            + r2 * (h[F_XWDSN] * u_r * w_r * d_s + h[F_XDSDSN] * u_r * u_r * d_s * d_s) * eps
            + r2 * u_r * u_r * Xprop)
    tau2 = r2 * h[F_YDR] * u_r * u_r * d_r
    tau3 = (r2 * u_r * u_r * (h[F_ZDS] * d_s + h[F_ZDB] * d_bs + h[F_ZDB] * d_bp)
            + r3 * h[F_ZQN] * u_r * q * eps + r2 * (h[F_ZWN] * u_r * w_r + h[F_ZDSN] * u_r * u_r * d_s) * eps)
    tau4 = (r4 * h[F_KPN] * u_r * p * eps + r3 * u_r * u_r * u_r * h[F_KPROP]
            + r3 * u_r * u_r * (h[F_KDB] * d_bp + h[F_KDB] * d_bs))
    tau5 = (r4 * h[F_MQN] * u_r * q * eps + r3 * (h[F_MWN] * w_r * u_r + h[F_MDSN] * u_r * u_r * d_s) * eps
            + r3 * u_r * u_r * (h[F_MDS] * d_s + h[F_MDB] * d_bp + h[F_MDB] * d_bs))
    tau6 = r3 * u_r * u_r * h[F_NPROP] + r3 * u_r * u_r * h[F_NDR] * d_r

    # (5) cross-flow drag, strip theory over n_strips + 1 nodes
    Cdy, Cdz, Hx, Bx, dx = P[F_CDY], P[F_CDZ], P[F_HX], P[F_BX], P[F_DX]
    s_cfm = P[F_SCFM]
    Cy = Cz = Cm = Cn = 0.0
    for k in range(int(P[F_NSTRIPS]) + 1):
        xL = -L / 2.0 + k * dx
        a = v_r + xL * r
        b = w_r - xL * q
        Ucf = math.sqrt(a * a + b * b) + CROSSFLOW_EPS
        drag = Cdy * Hx * a * a + Cdz * Bx * b * b
        c = dx * drag / Ucf
        Cy += c * a
        Cz += c * b
        Cm += c * (s_cfm * w_r + xL * q) * xL
        Cn += c * a * xL
    half_rho = P[F_RHO] / 2.0

    # (6) restoring forces tau_g = -g(eta)
    W, B = P[F_W], P[F_B]
    xB, yB, zB = P[F_XB], P[F_YB], P[F_ZB]
    g0 = (W - B) * st
    g1 = -(W - B) * ct * sf
    g2 = -(W - B) * ct * cf
    g3 = -(yG * W - yB * B) * ct * cf + (zG * W - zB * B) * ct * sf
    g4 = (zG * W - zB * B) * st + (xG * W - xB * B) * ct * cf
    g5 = -(xG * W - xB * B) * ct * sf - (yG * W - yB * B) * st

    # (4) hydrodynamic and rigid-body Coriolis terms (Healey & Lienard; npsauv.m)
    Ix, Iy, Iz = P[F_IX], P[F_IY], P[F_IZ]
    Ixy, Iyz, Ixz = P[F_IXY], P[F_IYZ], P[F_IXZ]
    X_h = (r2 * (h[F_XVV] * v_r * v_r + h[F_XWW] * w_r * w_r)
           + r3 * ((m + h[F_XVR]) * v_r * r + (h[F_XWQ] - m) * w_r * q + h[F_XVP] * v_r * p)
           + r4 * ((m * xG / L + h[F_XQQ]) * q * q + (m * xG / L + h[F_XRR]) * r * r - m * yG / L * p * q
                   + (h[F_XPR] - m * zG / L) * p * r + h[F_XPP] * p * p))
    Y_h = (r2 * (h[F_YV] * u_r * v_r + h[F_YVW] * v_r * w_r)
           + r3 * (h[F_YP] * u_r * p + h[F_YR] * u_r * r + h[F_YVQ] * v_r * q + h[F_YWP] * w_r * p + h[F_YWR] * w_r * r)
           + r4 * (h[F_YPQ] * p * q + h[F_YQR] * q * r)
           - mass * (u_r * r - w_r * p + xG * p * q - yG * (p * p + r * r) + zG * q * r))
    # heave: npsauv.m has +mass(...); Newton-Euler gives -mass(...)  (s_heave)
    Z_h = (r2 * (h[F_ZW] * w_r * u_r + h[F_ZVV] * v_r * v_r)
           + r3 * (h[F_ZQ] * u_r * q + h[F_ZVP] * v_r * p + h[F_ZVR] * v_r * r)
           + r4 * (h[F_ZPP] * p * p + h[F_ZPR] * p * r + h[F_ZRR] * r * r)
           + P[F_SHEAVE] * mass * (v_r * p - u_r * q + xG * p * r + yG * q * r - zG * (p * p + q * q)))
    K_h = (r3 * (h[F_KV] * u_r * v_r + h[F_KVW] * v_r * w_r)
           + r4 * (h[F_KP] * u_r * p + h[F_KR] * u_r * r + h[F_KVQ] * v_r * q + h[F_KWP] * w_r * p + h[F_KWR] * w_r * r)
           + r5 * (h[F_KPQ] * p * q + h[F_KQR] * q * r)
           + (Iy - Iz) * q * r - Ixy * p * r - (r * r - q * q) * Iyz + Ixz * p * q
           - mass * (yG * (v_r * p - u_r * q) - zG * (u_r * r - w_r * p)))
    # pitch: npsauv.m has -(Iz - Ix) p r; Newton-Euler gives +(Iz - Ix) p r  (s_pitch)
    M_h = (r3 * (h[F_MUW] * u_r * w_r + h[F_MVV] * v_r * v_r)
           + r4 * (h[F_MUQ] * u_r * q + h[F_MVP] * v_r * p + h[F_MVR] * v_r * r)
           + r5 * (h[F_MPP] * p * p + h[F_MPR] * p * r + h[F_MRR] * r * r)
           - P[F_SPITCH] * (Iz - Ix) * p * r + Ixy * q * r - Iyz * p * q - (p * p - r * r) * Ixz
           + mass * (xG * (v_r * p - u_r * q) - zG * (w_r * q - v_r * r)))
    N_h = (r3 * (h[F_NV] * u_r * v_r + h[F_NVW] * v_r * w_r)
           + r4 * (h[F_NP] * u_r * p + h[F_NR] * u_r * r + h[F_NVQ] * v_r * q + h[F_NWP] * w_r * p + h[F_NWR] * w_r * r)
           + r5 * (h[F_NPQ] * p * q + h[F_NQR] * q * r)
           + (Ix - Iy) * p * q + (p * p - q * q) * Ixy + Iyz * p * r - Ixz * q * r
           - mass * (xG * (u_r * r - w_r * p) - yG * (w_r * q - v_r * r)))

    # (7) sum in npsauv.m order: control + hydrodynamic + cross-flow + hydrostatic
    tau = np.array([
        tau1 + X_h + 0.0 - g0,
        tau2 + Y_h + half_rho * -Cy - g1,
        tau3 + Z_h + half_rho * -Cz - g2,
        tau4 + K_h + 0.0 - g3,
        tau5 + M_h + half_rho * -Cm - g4,
        tau6 + N_h + half_rho * -Cn - g5,
    ])
    nu_dot = P[F_MINV:F_MINV + 36].reshape(6, 6) @ tau
    out = np.empty(N_FULL_STATES)
    out[0] = dnc0 + nu_dot[0]
    out[1] = dnc1 + nu_dot[1]
    out[2] = dnc2 + nu_dot[2]
    out[3:6] = nu_dot[3:6]
    # kinematics, paper eqs. (2)-(5), absolute velocities
    out[6:9] = R @ np.array([u, v, w])
    tt = st / ct
    out[9] = p + sf * tt * q + cf * tt * r
    out[10] = cf * q - sf * r
    out[11] = sf / ct * q + cf / ct * r
    out[12:17] = act_dot
    return out


def npsauv_speed(x) -> float:
    """Speed U = sqrt(u^2 + v^2 + w^2) [m/s], the second output of ``npsauv.m``."""
    return math.sqrt(float(x[0]) ** 2 + float(x[1]) ** 2 + float(x[2]) ** 2)


def shaft_speed_from_thrust(T, u, params) -> float:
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
    params : (N_FULL_PARAMS,) array
        From :func:`pack_npsauv_params`.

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
        raise ControlError(f"shaft_speed_from_thrust: surge speed u = {u!r} m/s must be > 0; the npsauv.m "
                           "propeller force r2 u^2 Cd0 |prop| prop with prop = 0.012 n / u needs forward motion")
    P = params
    pp = T / (P[F_R2] * P[F_CD0] * u * u)            # |prop| prop
    prop = math.copysign(math.sqrt(abs(pp)), pp)
    n_rad_s = prop * (u + PROP_EPS) / P[F_KADV]
    return _clip(n_rad_s * 60.0 / (2.0 * math.pi), P[F_NMAX])


def paper_inputs_to_full_commands(T, delta_r, delta_s, delta_b, u, params) -> np.ndarray:
    """Commands of the full plant from the inputs of model (6).

    ``[delta_r, delta_s, delta_b, delta_b, n]``: both bow planes get delta_b (the full model's
    per-plane Mdb then gives the paper's 2 Mdb delta_b of (6e)), n from
    :func:`shaft_speed_from_thrust`.  Fin commands are passed through unclipped (the plant
    saturates its actuator state, as npsauv.m).

    Parameters
    ----------
    T : float [N]
    delta_r, delta_s, delta_b : float [rad]
    u : float [m/s]
        Surge speed relative to the water (> 0).
    params : (N_FULL_PARAMS,) array

    Returns
    -------
    (5,) ndarray : :data:`FULL_INPUT_LABELS` [rad, rad, rad, rad, rpm].
    """
    n_rpm = shaft_speed_from_thrust(T, u, params)
    return np.array([float(delta_r), float(delta_s), float(delta_b), float(delta_b), n_rpm])


@dataclass(frozen=True, slots=True)
class NpsAuvModel:
    """The full model bound to a vehicle and an environment: ``f(t, x, u)`` (python-control shape).

    Defaults: the MSS NPS AUV II (``nps-auv-ii-mss``), ``load_environment("mss")``
    (rho = 1025 kg/m^3) and ``variant="mss"`` (reproduces npsauv.m).
    """

    vehicle: Vehicle = field(default_factory=lambda: load_vehicle("nps-auv-ii-mss"))
    environment: Environment = field(default_factory=lambda: load_environment("mss"))
    variant: str = "mss"
    params: np.ndarray = field(init=False, repr=False)

    state_labels = FULL_STATE_LABELS
    input_labels = FULL_INPUT_LABELS

    def __post_init__(self):
        object.__setattr__(self, "params", pack_npsauv_params(self.vehicle, self.environment, variant=self.variant))

    def dynamics(self, t, x, u) -> np.ndarray:
        """x_dot (17,) of the full model; checks shapes and finiteness, see :func:`npsauv_rhs`."""
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        if x.shape != (N_FULL_STATES,) or u.shape != (N_FULL_INPUTS,):
            raise ConfigError(f"full model expects x of shape (17,) and u of shape (5,), got {x.shape} and {u.shape}")
        return npsauv_rhs(t, x, u, self.params)

    def commands_from_paper_inputs(self, tau, u) -> np.ndarray:
        """(5,) full-plant commands from ``tau = [T, delta_r, delta_s, delta_b]`` at surge speed ``u``."""
        T, dr, ds, db = (float(a) for a in tau)
        return paper_inputs_to_full_commands(T, dr, ds, db, u, self.params)
