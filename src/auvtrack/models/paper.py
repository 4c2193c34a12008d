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

import numpy as np

from ..errors import ConfigError
from .kinematics import J1
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from ..vehicles._coefficients import PAPER_MODEL_COEFFICIENTS

__all__ = [
    "STATE_LABELS",
    "FILE_STATE_ORDER",
    "INPUT_LABELS",
    "N_STATES",
    "N_INPUTS",
    "PAPER_PARAM_LABELS",
    "pack_paper_params",
    "paper_rhs",
    "PaperModel",
]

STATE_LABELS: tuple[str, ...] = ("u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi")
FILE_STATE_ORDER: tuple[str, ...] = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
"""The state columns of every table auvtrack writes or returns (plan CSV, run time series,
``SimulationResult.to_dataframe()``): positions and angles first; arrays keep ``STATE_LABELS`` order."""
INPUT_LABELS: tuple[str, ...] = ("T", "delta_r", "delta_s", "delta_b")
N_STATES = 12
N_INPUTS = 4

# Dimensional coefficients of (6), packed as a flat float64 vector.  Index constants
# (P_*) are shared by the numpy twin below and the numba kernels.
PAPER_PARAM_LABELS: tuple[str, ...] = (
    "m", "Ix", "Iy", "Iz", "zB_B",
    "Xa", "Xwq", "Xvr", "Xuu", "Xvv",          # r3 Xudot, r3 Xwq, r3 Xvr, r2 Xuu, r2 Xvv
    "Ya", "Yr", "Ywp", "Yv",                   # r3 Yvdot, r3 Yr, r3 Ywp, r2 Yv
    "Za", "Zq", "Zvp", "Zw",                   # r3 Zwdot, r3 Zq, r3 Zvp, r2 Zw
    "Ka", "Kqr", "Kp",                         # r5 Kpdot, r5 Kqr, r4 Kp
    "Ma", "Mpr", "Muq", "Muw", "Mds", "Mdb",   # r5 Mqdot, r5 Mpr, r4 Muq, r3 Muw, r3 Mds, r3 Mdb
    "Na", "Npq", "Nv", "Nr", "Ndr",            # r5 Nrdot, r5 Npq, r3 Nv, r4 Nr, r3 Ndr
    "Vcx", "Vcy", "Vcz",                       # NED current [m/s]
)
(P_M, P_IX, P_IY, P_IZ, P_ZBB,
 P_XA, P_XWQ, P_XVR, P_XUU, P_XVV,
 P_YA, P_YR, P_YWP, P_YV,
 P_ZA, P_ZQ, P_ZVP, P_ZW,
 P_KA, P_KQR, P_KP,
 P_MA, P_MPR, P_MUQ, P_MUW, P_MDS, P_MDB,
 P_NA, P_NPQ, P_NV, P_NR, P_NDR,
 P_VCX, P_VCY, P_VCZ) = range(len(PAPER_PARAM_LABELS))
N_PAPER_PARAMS = len(PAPER_PARAM_LABELS)



def pack_paper_params(vehicle: Vehicle, environment: Environment) -> np.ndarray:
    """Flat float64 vector of the dimensional coefficients of (6), see ``PAPER_PARAM_LABELS``.

    r_i = (rho / 2) L^i, eq. (7).  ``zB_B`` is z_CB * B, the restoring-moment factor of (6d), (6e).
    """
    vehicle.require(PAPER_MODEL_COEFFICIENTS, "paper (6)")
    rb = vehicle.rigid_body
    if np.any(rb.r_g_m != 0.0) and np.any(rb.r_g_m[:2] != 0.0):
        raise ConfigError("model (6) assumes the CG on the body z axis (x_G = y_G = 0)")
    if abs(rb.weight_N - rb.buoyancy_N) > 1e-9 * rb.weight_N:
        raise ConfigError("model (6) assumes a neutrally buoyant vehicle (W = B); "
                          f"got W = {rb.weight_N} N, B = {rb.buoyancy_N} N")
    h = vehicle.hydro
    rho, L = environment.density_kg_m3, rb.length_m
    r2, r3, r4, r5 = (0.5 * rho * L**i for i in (2, 3, 4, 5))
    p = np.array([
        rb.mass_kg, rb.Ix_kg_m2, rb.Iy_kg_m2, rb.Iz_kg_m2, rb.z_cb_m * rb.buoyancy_N,
        r3 * h["Xudot"], r3 * h["Xwq"], r3 * h["Xvr"], r2 * h["Xuu"], r2 * h["Xvv"],
        r3 * h["Yvdot"], r3 * h["Yr"], r3 * h["Ywp"], r2 * h["Yv"],
        r3 * h["Zwdot"], r3 * h["Zq"], r3 * h["Zvp"], r2 * h["Zw"],
        r5 * h["Kpdot"], r5 * h["Kqr"], r4 * h["Kp"],
        r5 * h["Mqdot"], r5 * h["Mpr"], r4 * h["Muq"], r3 * h["Muw"], r3 * h["Mds"], r3 * h["Mdb"],
        r5 * h["Nrdot"], r5 * h["Npq"], r3 * h["Nv"], r4 * h["Nr"], r3 * h["Ndr"],
        *environment.current_ned_m_s,
    ], dtype=np.float64)
    p.flags.writeable = False
    return p


def paper_rhs(t, x, tau, params) -> np.ndarray:
    """State derivative of model (6) with kinematics (2)-(5): pure numpy twin of the kernel.

    Parameters
    ----------
    t : float [s]
        Time (unused: the model is time invariant).
    x : (12,) array
        ``[u, v, w, p, q, r, x, y, z, phi, theta, psi]`` [m/s, rad/s, m, rad].
    tau : (4,) array
        ``[T, delta_r, delta_s, delta_b]`` [N, rad, rad, rad].
    params : (N_PAPER_PARAMS,) array
        From ``pack_paper_params()``.

    Returns
    -------
    (12,) ndarray : x_dot.
    """
    P = params
    u, v, w, p, q, r = x[0], x[1], x[2], x[3], x[4], x[5]
    phi, theta, psi = x[9], x[10], x[11]
    T, dr, ds, db = tau[0], tau[1], tau[2], tau[3]
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    R = J1((phi, theta, psi))                      # Rzyx, eq. (3)
    uc, vc, wc = R.T @ np.array([P[P_VCX], P[P_VCY], P[P_VCZ]])   # current in body axes, nu_c = R^T V_c
    ur, vr, wr = u - uc, v - vc, w - wc
    # omega x nu_c: added-mass inertia with nu_r_dot = nu_dot + omega x nu_c
    oxc_x = q * wc - r * vc
    oxc_y = r * uc - p * wc
    oxc_z = p * vc - q * uc
    m = P[P_M]
    # (6a)
    udot = (-m * w * q + m * v * r + P[P_XWQ] * wr * q + P[P_XVR] * vr * r
            + P[P_XUU] * ur * ur + P[P_XVV] * vr * vr + T + P[P_XA] * oxc_x) / (m - P[P_XA])
    # (6b)  (Y_vp -> Y_wp, Y_uv -> Y_v)
    vdot = (-m * u * r + m * w * p + P[P_YR] * ur * r + P[P_YWP] * wr * p
            + P[P_YV] * ur * vr + P[P_YA] * oxc_y) / (m - P[P_YA])
    # (6c)  (Z_uw -> Z_w)
    wdot = (m * u * q - m * v * p + P[P_ZQ] * ur * q + P[P_ZVP] * vr * p
            + P[P_ZW] * ur * wr + P[P_ZA] * oxc_z) / (m - P[P_ZA])
    # (6d)  (+ (Iy - Iz) q r, zero for NPS AUV II)
    pdot = ((P[P_KQR] + P[P_IY] - P[P_IZ]) * q * r + P[P_KP] * ur * p
            + P[P_ZBB] * ct * sf) / (P[P_IX] - P[P_KA])
    # (6e)  (M_vw -> M_uw; M_as, M_ab -> M_ds, M_db; two bow planes)
    qdot = ((P[P_MPR] + P[P_IZ] - P[P_IX]) * p * r + P[P_MUQ] * ur * q + P[P_MUW] * ur * wr
            + ur * ur * (P[P_MDS] * ds + 2.0 * P[P_MDB] * db) + P[P_ZBB] * st) / (P[P_IY] - P[P_MA])
    # (6f)  (N_qp -> N_pq)
    rdot = ((P[P_NPQ] + P[P_IX] - P[P_IY]) * p * q + P[P_NV] * ur * vr + P[P_NR] * ur * r
            + ur * ur * P[P_NDR] * dr) / (P[P_IZ] - P[P_NA])
    # (2), (4)
    xdot, ydot, zdot = R @ np.array([u, v, w])      # (2)
    phidot = p + (sf * q + cf * r) * st / ct
    thetadot = cf * q - sf * r
    psidot = (sf * q + cf * r) / ct
    return np.array([udot, vdot, wdot, pdot, qdot, rdot, xdot, ydot, zdot, phidot, thetadot, psidot])


@dataclass(frozen=True, slots=True)
class PaperModel:
    """Model (6) bound to a vehicle and an environment: ``f(t, x, u)`` with the python-control shape.

    Defaults: the paper's NPS AUV II constants and rho = 1000 kg/m^3.
    """

    vehicle: Vehicle = field(default_factory=lambda: load_vehicle("nps-auv-ii-paper"))
    environment: Environment = field(default_factory=lambda: load_environment("paper"))
    params: np.ndarray = field(init=False, repr=False)

    state_labels = STATE_LABELS
    input_labels = INPUT_LABELS

    def __post_init__(self):
        object.__setattr__(self, "params", pack_paper_params(self.vehicle, self.environment))

    def dynamics(self, t, x, u) -> np.ndarray:
        """x_dot of model (6).  Checks shapes and finiteness; see ``paper_rhs()``."""
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        if x.shape != (N_STATES,) or u.shape != (N_INPUTS,):
            raise ConfigError(f"model (6) expects x of shape (12,) and u of shape (4,), got {x.shape} and {u.shape}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(u))):
            raise ConfigError("model (6): state or input contains NaN or inf")
        return paper_rhs(t, x, u, self.params)
