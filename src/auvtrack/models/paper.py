"""The paper's simplified NPS AUV II model, eq. (6) (Repoulias & Papadopoulos, Sec. II.B).

State ``x = [u, v, w, p, q, r, x, y, z, phi, theta, psi]`` (``STATE_LABELS``),
input ``tau = [T, delta_r, delta_s, delta_b]`` (``INPUT_LABELS``): net propulsion
force [N], rudder, stern plane and bow-plane angles [rad].  The paper ties
delta_b = -delta_s; the model keeps the bow input separate (the controller ties it).

Corrections of the printed equations (``docs/errata.md`` section 2), each pinned by a test:

* added-mass coefficients carry their dots (X_udot, Y_vdot, Z_wdot, K_pdot, M_qdot, N_rdot);
* (6b) Y_vp -> Y_wp and Y_uv -> Y_v;  (6c) Z_uw -> Z_w;  (6e) M_vw -> M_uw (term r3 Muw u w),
  M_as, M_ab -> M_ds, M_db;  (6f) N_qp -> N_pq;
* (6d) gains the rigid-body term (I_y - I_z) q r, zero for the NPS AUV II (I_y = I_z).

Hydrodynamic terms use the velocity relative to a constant NED current ``V_c``
(nu_r = nu - [R^T V_c; 0]); rigid-body terms use the absolute velocity; the added-mass
inertia uses nu_r_dot = nu_dot + omega x nu_c (constant current).  With V_c = 0 this is (6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
from numba.extending import register_jitable

from ..errors import ConfigError
from ..records import record_array
from ..vehicles import Environment, Vehicle, default_vehicle, load_environment, load_vehicle
from ..vehicles.coefficients import PAPER_MODEL_COEFFICIENTS
from .kinematics import J1_trig, J2_apply_trig

__all__ = [
    "STATE_LABELS",
    "FILE_STATE_ORDER",
    "INPUT_LABELS",
    "N_STATES",
    "N_INPUTS",
    "PaperParams",
    "paper_params",
    "paper_params_array",
    "paper_rhs_into",
    "paper_body_rates",
    "has_current",
    "paper_rhs",
    "rudder_from_moment",
    "stern_from_moment",
    "PaperModel",
]

STATE_LABELS: tuple[str, ...] = ("u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi")
FILE_STATE_ORDER: tuple[str, ...] = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
"""The state columns of every table auvtrack writes or returns (plan CSV, run time series,
``SimulationResult.to_dataframe()``): positions and angles first; arrays keep ``STATE_LABELS`` order."""
INPUT_LABELS: tuple[str, ...] = ("T", "delta_r", "delta_s", "delta_b")
N_STATES = 12
N_INPUTS = 4


class PaperParams(NamedTuple):
    """Dimensional coefficients of model (6), by name (numba compiles this record).

    ``rK_Name`` is r_K times the nondimensional TOML coefficient ``Name``, r_K = (rho / 2) L^K
    (eq. (7)); e.g. ``r3_Ndr`` [N/rad / (m/s)^2] is the dimensional rudder coefficient, the TOML's
    ``Ndr`` is nondimensional.  ``zB_B`` = z_CB B [N m], the restoring-moment factor of (6d), (6e);
    ``Vc_x, Vc_y, Vc_z`` the constant NED current [m/s].  Built by ``paper_params()``.
    """

    m: float
    Ix: float
    Iy: float
    Iz: float
    zB_B: float
    r3_Xudot: float
    r3_Xwq: float
    r3_Xvr: float
    r2_Xuu: float
    r2_Xvv: float
    r3_Yvdot: float
    r3_Yr: float
    r3_Ywp: float
    r2_Yv: float
    r3_Zwdot: float
    r3_Zq: float
    r3_Zvp: float
    r2_Zw: float
    r5_Kpdot: float
    r5_Kqr: float
    r4_Kp: float
    r5_Mqdot: float
    r5_Mpr: float
    r4_Muq: float
    r3_Muw: float
    r3_Mds: float
    r3_Mdb: float
    r5_Nrdot: float
    r5_Npq: float
    r3_Nv: float
    r4_Nr: float
    r3_Ndr: float
    Vc_x: float
    Vc_y: float
    Vc_z: float


def paper_params(vehicle: Vehicle, environment: Environment) -> PaperParams:
    """The named dimensional coefficients of (6) for a vehicle in an environment.

    Every field ``rK_Name`` is filled by its name: r_K = (rho / 2) L^K (eq. (7)) times the
    vehicle's nondimensional ``Name``; the rigid-body and current fields from the dataclasses.
    """
    vehicle.require(PAPER_MODEL_COEFFICIENTS, "paper (6)")
    rb = vehicle.rigid_body
    if np.any(rb.r_g_m != 0.0) and np.any(rb.r_g_m[:2] != 0.0):
        raise ConfigError("model (6) assumes the CG on the body z axis (x_G = y_G = 0)")
    if abs(rb.weight_N - rb.buoyancy_N) > 1e-9 * rb.weight_N:
        raise ConfigError(
            f"model (6) assumes a neutrally buoyant vehicle (W = B); got W = {rb.weight_N} N, B = {rb.buoyancy_N} N"
        )
    rho, L = environment.density_kg_m3, rb.length_m
    r = {f"r{i}": 0.5 * rho * L**i for i in (2, 3, 4, 5)}
    vc = environment.current_ned_m_s
    direct = {
        "m": rb.mass_kg,
        "Ix": rb.Ix_kg_m2,
        "Iy": rb.Iy_kg_m2,
        "Iz": rb.Iz_kg_m2,
        "zB_B": rb.z_cb_m * rb.buoyancy_N,
        "Vc_x": float(vc[0]),
        "Vc_y": float(vc[1]),
        "Vc_z": float(vc[2]),
    }
    values: dict[str, float] = {}
    for name in PaperParams._fields:
        if name in direct:
            values[name] = float(direct[name])
        else:
            power, coefficient = name.split("_", 1)
            values[name] = float(r[power] * vehicle.hydro[coefficient])
    return PaperParams(**values)


def paper_params_array(records: Any) -> np.ndarray:
    """(B,) structured array of ``PaperParams`` rows, for batch kernels (``P[b].m`` compiles)."""
    return record_array(PaperParams, records)


@register_jitable(inline="always")
def paper_rhs_into(x: Any, tau: Any, P: Any, out: Any) -> None:
    """x_dot of model (6) with kinematics (2)-(5) written into ``out`` (12,): the one source of (6).

    Compiled into the simulation kernels (numba) and run as plain Python by ``paper_rhs()``.

    Parameters
    ----------
    x : (12,) array
        ``[u, v, w, p, q, r, x, y, z, phi, theta, psi]`` [m/s, rad/s, m, rad].
    tau : (4,) array
        ``[T, delta_r, delta_s, delta_b]`` [N, rad, rad, rad].
    P : PaperParams (or a structured record with its fields)
    out : (12,) array, written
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
    R = J1_trig(cf, sf, ct, st, math.cos(psi), math.sin(psi))  # eq. (3)
    out[0], out[1], out[2], out[3], out[4], out[5], _ = paper_body_rates(
        P, u, v, w, p, q, r, R, ct, sf, st, tau[0], tau[1], tau[2], tau[3]
    )
    R0, R1, R2 = R
    # (2)
    out[6] = R0[0] * u + R0[1] * v + R0[2] * w
    out[7] = R1[0] * u + R1[1] * v + R1[2] * w
    out[8] = R2[0] * u + R2[1] * v + R2[2] * w
    # (4)
    out[9], out[10], out[11] = J2_apply_trig(cf, sf, ct, st, p, q, r)


@register_jitable(inline="always")
def has_current(P: Any) -> Any:
    """Whether the record's constant NED current ``(P.Vc_x, P.Vc_y, P.Vc_z)`` is nonzero (model (6) skips
    nu_c = J1^T V_c without one).  A symbolic current (CasADi) cannot answer this float test: the NMPC's
    prediction model evaluates (6) with this name bound to "yes" (``control.nmpc_model``)."""
    return P.Vc_x != 0.0 or P.Vc_y != 0.0 or P.Vc_z != 0.0


@register_jitable(inline="always")
def _current_terms(P: Any, R: Any, p: Any, q: Any, r: Any) -> Any:
    """The constant NED current in body axes nu_c = J1^T V_c (zero without current) and omega x nu_c:
    (uc, vc, wc, (omega x nu_c)_x, _y, _z), the current terms of model (6)."""
    R0, R1, R2 = R
    Vx = P.Vc_x
    Vy = P.Vc_y
    Vz = P.Vc_z
    if has_current(P):  # nu_c = J1^T V_c
        uc = R0[0] * Vx + R1[0] * Vy + R2[0] * Vz
        vc = R0[1] * Vx + R1[1] * Vy + R2[1] * Vz
        wc = R0[2] * Vx + R1[2] * Vy + R2[2] * Vz
    else:
        uc = 0.0
        vc = 0.0
        wc = 0.0
    oxc_x = q * wc - r * vc  # omega x nu_c
    oxc_y = r * uc - p * wc
    oxc_z = p * vc - q * uc
    return uc, vc, wc, oxc_x, oxc_y, oxc_z


@register_jitable(inline="always")
def paper_body_rates(
    P: Any,
    u: Any,
    v: Any,
    w: Any,
    p: Any,
    q: Any,
    r: Any,
    R: Any,
    ct: Any,
    sf: Any,
    st: Any,
    T: Any,
    dr: Any,
    ds: Any,
    db: Any,
) -> Any:
    """Body accelerations (6a)-(6f) and the relative surge speed: the one source of model (6).

    Generic: floats in the kernels, numpy arrays and the planner's dual numbers (arithmetic only).

    Parameters
    ----------
    P : PaperParams
    u, v, w, p, q, r : body velocities [m/s, rad/s]
    R : rows of J1(eta2), eq. (3) (``auvtrack.models.kinematics.J1_rows()``)
    ct, sf, st : cos(theta), sin(phi), sin(theta)
    T, dr, ds, db : inputs [N, rad, rad, rad]

    Returns
    -------
    (udot, vdot, wdot, pdot, qdot, rdot, u_r) [m/s^2, rad/s^2, m/s]
    """
    uc, vc, wc, oxc_x, oxc_y, oxc_z = _current_terms(P, R, p, q, r)
    ur = u - uc
    vr = v - vc
    wr = w - wc
    m = P.m
    # (6a)
    udot = (
        -m * w * q
        + m * v * r
        + P.r3_Xwq * wr * q
        + P.r3_Xvr * vr * r
        + P.r2_Xuu * ur * ur
        + P.r2_Xvv * vr * vr
        + T
        + P.r3_Xudot * oxc_x
    ) / (m - P.r3_Xudot)
    # (6b)  (Y_vp -> Y_wp, Y_uv -> Y_v)
    vdot = (-m * u * r + m * w * p + P.r3_Yr * ur * r + P.r3_Ywp * wr * p + P.r2_Yv * ur * vr + P.r3_Yvdot * oxc_y) / (
        m - P.r3_Yvdot
    )
    # (6c)  (Z_uw -> Z_w)
    wdot = (m * u * q - m * v * p + P.r3_Zq * ur * q + P.r3_Zvp * vr * p + P.r2_Zw * ur * wr + P.r3_Zwdot * oxc_z) / (
        m - P.r3_Zwdot
    )
    # (6d)  (+ (Iy - Iz) q r, zero for NPS AUV II)
    pdot = ((P.r5_Kqr + P.Iy - P.Iz) * q * r + P.r4_Kp * ur * p + P.zB_B * ct * sf) / (P.Ix - P.r5_Kpdot)
    # (6e)  (M_vw -> M_uw; M_as, M_ab -> M_ds, M_db; two bow planes)
    qdot = (
        (P.r5_Mpr + P.Iz - P.Ix) * p * r
        + P.r4_Muq * ur * q
        + P.r3_Muw * ur * wr
        + ur * ur * (P.r3_Mds * ds + 2.0 * P.r3_Mdb * db)
        + P.zB_B * st
    ) / (P.Iy - P.r5_Mqdot)
    # (6f)  (N_qp -> N_pq)
    rdot = ((P.r5_Npq + P.Ix - P.Iy) * p * q + P.r3_Nv * ur * vr + P.r4_Nr * ur * r + ur * ur * P.r3_Ndr * dr) / (
        P.Iz - P.r5_Nrdot
    )
    return udot, vdot, wdot, pdot, qdot, rdot, ur


def paper_rhs(t: float, x: Any, tau: Any, params: PaperParams) -> np.ndarray:
    """State derivative of model (6) with kinematics (2)-(5): ``paper_rhs_into()`` run as Python.

    Parameters
    ----------
    t : float [s]
        Time (unused: the model is time invariant).
    x : (12,) array
        ``[u, v, w, p, q, r, x, y, z, phi, theta, psi]`` [m/s, rad/s, m, rad].
    tau : (4,) array
        ``[T, delta_r, delta_s, delta_b]`` [N, rad, rad, rad].
    params : PaperParams
        From ``paper_params()``.

    Returns
    -------
    (12,) ndarray : x_dot.
    """
    out = np.empty(N_STATES)
    paper_rhs_into(x, tau, params, out)
    return out


@register_jitable(inline="always")
def rudder_from_moment(P: Any, u: Any, N: Any) -> Any:
    """delta_r = N / (u^2 r3 N_dr): the rudder angle whose term u^2 r3_Ndr delta_r of (6f) is N [N m].

    The inverse of the rudder term, used by every law and trim solution that asks for a yaw moment.
    """
    return N / (u * u * P.r3_Ndr)


@register_jitable(inline="always")
def stern_from_moment(P: Any, u: Any, M: Any) -> Any:
    """delta_s with delta_b = -delta_s whose fin term u^2 (r3_Mds - 2 r3_Mdb) delta_s of (6e) is M [N m]."""
    return M / (u * u * (P.r3_Mds - 2.0 * P.r3_Mdb))


@dataclass(frozen=True, slots=True)
class PaperModel:
    """Model (6) bound to a vehicle and an environment: ``f(t, x, u)`` with the python-control shape.

    Defaults: the paper's NPS AUV II constants and rho = 1000 kg/m^3.
    """

    vehicle: Vehicle = field(default_factory=lambda: load_vehicle(default_vehicle()))
    environment: Environment = field(default_factory=lambda: load_environment("paper"))
    params: PaperParams = field(init=False, repr=False)

    state_labels = STATE_LABELS
    input_labels = INPUT_LABELS

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", paper_params(self.vehicle, self.environment))

    def dynamics(self, t: float, x: Any, u: Any) -> np.ndarray:
        """x_dot of model (6).  Checks shapes and finiteness; see ``paper_rhs()``."""
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        if x.shape != (N_STATES,) or u.shape != (N_INPUTS,):
            raise ConfigError(f"model (6) expects x of shape (12,) and u of shape (4,), got {x.shape} and {u.shape}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(u))):
            raise ConfigError("model (6): state or input contains NaN or inf")
        return paper_rhs(t, x, u, self.params)
