"""REMUS 100 AUV: Fossen's matrix-form model as in MSS ``remus100.m`` (one source, compiled both ways).

Reproduces ``[xdot, U] = remus100(x, ui, Vc, betaVc, w_c)`` of the MSS toolbox (GitHub
``cybergalactic/MSS``, commit 736a3d128ccd5ecb3736eba231bbf046de7bdafa,
``CRAFT/AUV/models/remus100.m``, revision 2025-06-09) with the Euler-angle state; see
``tests/reference/test_mss_remus100.py`` (100 reference evaluations, relative error <= 1e-9).

State (:data:`REMUS_STATE_LABELS`): ``x = [u, v, w, p, q, r, x, y, z, phi, theta, psi]``
(BODY velocities, NED position, zyx Euler angles). Input (:data:`REMUS_INPUT_LABELS`):
``ui = [delta_r, delta_s, n]`` = rudder and stern-plane commands [rad] and shaft speed [rpm].
Current: horizontal speed ``Vc`` [m/s] towards ``betaVc`` [rad] in NED, vertical speed ``w_c``.

Model (MSS names; helpers in :mod:`auvtrack.models.fossen`)

1. Saturation of the commands: delta = sat(ui, 20 deg), n = sat(n, 1525 rpm)/60 [rev/s].
2. Current in BODY (yaw only): u_c = Vc cos(betaVc - psi), v_c = Vc sin(betaVc - psi), w_c;
   nu_r = nu - nu_c; its BODY derivative nu_c_dot = [r v_c, -r u_c, 0, 0, 0, 0].
3. alpha = atan2(w_r, u_r), U_r = |nu_r[0:3]|, U = |nu[0:3]|.
4. Spheroid a = s L/2, b = s D/2; M_RB about the CO (rho 1025), M_A by Imlay (rho 1026);
   C = C_RB(p, q, r) + C_A(nu_r) with C_A(5,3), (3,5), (5,1), (1,5), (6,1), (1,6), (6,2), (2,6) = 0
   (the Munk and pitch terms MSS drops). W = B = m g(latitude).
5. D = Dmtrx(T1, T2, T6, zeta4, zeta5); D(1,1) scaled by exp(-3 U_g) with
   U_g = sqrt(u + v^2) (first power of u, as MSS writes it; undefined for u < -v^2).
6. Hull lift and drag (forceLiftDrag, span D, planform S = 0.7 L D, CD_0 = Cd pi b^2/S) and
   cylinder cross-flow drag (crossFlowDrag 'cylinder', its own rho 1025).
7. Propeller (Va = 0.944 U with the *absolute* speed): for n > 0
   X = rho D^4 (KT_0 |n| n + (KT_max - KT_0)/Ja_max (Va/D) |n|), K likewise with KQ and D^5;
   for n <= 0 (braking) only the KT_0, KQ_0 terms.
8. Fins at x_r = x_s = -a: X_r = -1/2 rho U_rh^2 A_r CL_r delta_r^2, Y_r = -1/2 rho U_rh^2 A_r CL_r delta_r,
   X_s, Z_s likewise with U_rv, A_s, CL_s, delta_s; U_rh = |(u_r, v_r)|, U_rv = |(u_r, w_r)|.
   tau = [(1 - t) X + X_r + X_s, Y_r, Z_s, K/10, -x_s Z_s, x_r Y_r].
9. nu_dot = nu_c_dot + M^-1 (tau + tau_liftdrag + tau_crossflow - C nu_r - D nu_r - g(eta)),
   eta_dot = diag(R_zyx, T_zyx) nu (paper eqs. (2)-(5)).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, NamedTuple, TypeAlias, cast

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ..errors import ConfigError, ControlError
from ..vehicles.fossen_matrix import KERNEL_FIELDS, FossenMatrixVehicle
from .fossen import (
    coriolis_from_mass,
    cross_flow_drag,
    cylinder_drag_2d,
    gravity_wgs84,
    imlay_added_mass,
    lift_drag_force,
    linear_damping_submerged,
    matvec,
    restoring_forces,
    rigid_body_coriolis_co,
    rigid_body_mass_co,
    rzyx,
    solve_linear,
    spheroid_inertia,
    spheroid_mass,
)
from .kinematics import J2_apply

__all__ = [
    "remus100_thrust",
    "REMUS_INPUT_LABELS",
    "REMUS_STATE_LABELS",
    "Remus100Params",
    "remus100_control_forces",
    "remus100_coriolis",
    "remus100_dynamics",
    "remus100_dynamics_njit",
    "remus100_generalized_force",
    "remus100_mass_matrices",
    "remus100_params",
    "remus100_propeller",
    "remus100_rhs",
    "remus100_rhs_batch",
]

REMUS_STATE_LABELS = ("u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi")
REMUS_INPUT_LABELS = ("delta_r", "delta_s", "n_rpm")


_RECORD: Any = NamedTuple("Remus100Params", [(name, float) for name in KERNEL_FIELDS])  # type: ignore[misc]
_RECORD.__doc__ = """Parameters of :func:`remus100_rhs`, by name (SI, rad; built by :func:`remus100_params`).

The fields are ``vehicles.fossen_matrix.KERNEL_FIELDS``: the numeric fields of ``FossenMatrixVehicle``
(``latitude_deg`` and ``max_fin_deg`` as ``latitude_rad``, ``max_fin_rad``), all floats; one list."""

if TYPE_CHECKING:
    # for the type checker the record has the vehicle's attributes (the same names and types)
    Remus100Params: TypeAlias = FossenMatrixVehicle
else:
    Remus100Params = _RECORD


def remus100_params(vehicle: object) -> Remus100Params:
    """Build :class:`Remus100Params` from a vehicle object by field name (all values as floats).

    ``vehicle`` is normally a :class:`auvtrack.vehicles.fossen_matrix.FossenMatrixVehicle`.
    """
    try:
        values = {f: float(getattr(vehicle, f)) for f in KERNEL_FIELDS}
    except AttributeError as exc:
        raise ConfigError(
            f"vehicle {getattr(vehicle, 'name', vehicle)!r} is not a Fossen matrix-form "
            f"vehicle (family 'fossen-matrix'): {exc}"
        ) from None
    return cast(Remus100Params, _RECORD(**values))


@register_jitable
def _spheroid_axes(p: Remus100Params) -> tuple[float, float]:
    """Semi-axes a = s L/2, b = s D/2 of the hull spheroid."""
    return p.spheroid_scale * p.length / 2.0, p.spheroid_scale * p.diameter / 2.0


@register_jitable
def remus100_mass_matrices(p: Remus100Params) -> tuple[np.ndarray, np.ndarray]:
    """(M_RB, M_A): spheroid rigid body about the CO (rho_rigid_body) and Imlay added mass (rho)."""
    a, b = _spheroid_axes(p)
    m = spheroid_mass(p.rho_rigid_body, a, b)
    Ix, Iy, Iz = spheroid_inertia(m, a, b)
    MRB = rigid_body_mass_co(m, Ix, Iy, Iz, np.array([p.x_g, p.y_g, p.z_g]))
    MA = imlay_added_mass(p.rho, a, b, p.roll_added_inertia_ratio)
    return MRB, MA


@register_jitable
def remus100_coriolis(p: Remus100Params, MA: np.ndarray, nu: np.ndarray, nu_r: np.ndarray) -> np.ndarray:
    """C = C_RB(nu[3:6]) + C_A(nu_r) with the eight C_A entries MSS sets to zero (model step 4)."""
    a, b = _spheroid_axes(p)
    m = spheroid_mass(p.rho_rigid_body, a, b)
    Ix, Iy, Iz = spheroid_inertia(m, a, b)
    CRB = rigid_body_coriolis_co(m, Ix, Iy, Iz, np.array([p.x_g, p.y_g, p.z_g]), nu[3:6])
    CA = coriolis_from_mass(MA, nu_r)
    for i, j in ((4, 2), (4, 0), (5, 0), (5, 1)):
        CA[i, j] = 0.0
        CA[j, i] = 0.0
    C: np.ndarray = CRB + CA
    return C


@register_jitable
def remus100_propeller(n_rps: float, U: float, p: Remus100Params) -> tuple[float, float]:
    """Propeller thrust X_prop [N] and roll moment K_prop [N m] (model step 7; n_rps in rev/s).

    Linear KT(Ja), KQ(Ja) between Ja = 0 and Ja_max for n > 0; the bollard values for n <= 0.
    """
    D = p.prop_diameter
    Va = p.advance_speed_ratio * U
    if n_rps > 0.0:
        X_prop = (
            p.rho
            * D**4
            * (p.KT_0 * abs(n_rps) * n_rps + (p.KT_max - p.KT_0) / p.advance_ratio_max * (Va / D) * abs(n_rps))
        )
        K_prop = (
            p.rho
            * D**5
            * (p.KQ_0 * abs(n_rps) * n_rps + (p.KQ_max - p.KQ_0) / p.advance_ratio_max * (Va / D) * abs(n_rps))
        )
    else:
        X_prop = p.rho * D**4 * p.KT_0 * abs(n_rps) * n_rps
        K_prop = p.rho * D**5 * p.KQ_0 * abs(n_rps) * n_rps
    return X_prop, K_prop


def remus100_thrust(n_rpm: np.ndarray, x: np.ndarray, p: Remus100Params) -> np.ndarray:
    """Propeller thrust X_prop [N] (model step 7) of the shaft speeds ``n_rpm`` (N,) [rpm] at the speeds
    |(u, v, w)| of the states ``x`` (N, >= 3): the ``T`` column of a REMUS 100 run's time series."""
    speed = np.linalg.norm(np.asarray(x)[:, 0:3], axis=1)
    return np.array([remus100_propeller(float(n) / 60.0, float(U), p)[0] for n, U in zip(n_rpm, speed)])


@register_jitable
def _control_forces(
    delta_r: float, delta_s: float, n_rps: float, U: float, nu_r: np.ndarray, p: Remus100Params
) -> np.ndarray:
    """tau of the propeller, rudder and stern planes (model steps 7 and 8)."""
    a, _ = _spheroid_axes(p)
    x_r = -a
    x_s = -a
    X_prop, K_prop = remus100_propeller(n_rps, U, p)
    U_rh = math.sqrt(nu_r[0] ** 2 + nu_r[1] ** 2)
    U_rv = math.sqrt(nu_r[0] ** 2 + nu_r[2] ** 2)
    q_r = 0.5 * p.rho * U_rh**2 * p.rudder_area * p.rudder_lift_coefficient
    q_s = 0.5 * p.rho * U_rv**2 * p.stern_plane_area * p.stern_plane_lift_coefficient
    X_r = -q_r * delta_r**2
    X_s = -q_s * delta_s**2
    Y_r = -q_r * delta_r
    Z_s = -q_s * delta_s
    tau = np.zeros(6)
    tau[0] = (1.0 - p.thrust_deduction) * X_prop + X_r + X_s
    tau[1] = Y_r
    tau[2] = Z_s
    tau[3] = K_prop * p.prop_roll_moment_scale
    tau[4] = -x_s * Z_s
    tau[5] = x_r * Y_r
    return tau


remus100_control_forces = _control_forces
"""Public name of the actuator forces tau(delta_r, delta_s, n_rps, U, nu_r, p) (model steps 7, 8), for allocation."""


@register_jitable
def _hydro_forces(
    nu: np.ndarray, nu_r: np.ndarray, MRB: np.ndarray, MA: np.ndarray, W: float, p: Remus100Params
) -> np.ndarray:
    """tau_liftdrag + tau_crossflow - C nu_r - D nu_r (model steps 4 to 6)."""
    _, b = _spheroid_axes(p)
    S = p.planform_fraction * p.length * p.diameter
    CD_0 = p.hull_drag_coefficient * math.pi * b**2 / S
    alpha = math.atan2(nu_r[2], nu_r[0])
    U_r = math.sqrt(nu_r[0] ** 2 + nu_r[1] ** 2 + nu_r[2] ** 2)
    C = remus100_coriolis(p, MA, nu, nu_r)
    D = linear_damping_submerged(
        MRB + MA,
        p.time_constant_surge,
        p.time_constant_sway,
        p.time_constant_yaw,
        p.damping_ratio_roll,
        p.damping_ratio_pitch,
        W,
        p.z_g - p.z_b,
    )
    U_g2 = nu[0] + nu[1] ** 2  # sic: u^1 + v^2 (remus100.m)
    U_g = math.sqrt(U_g2) if U_g2 >= 0.0 else math.nan
    D[0, 0] = D[0, 0] * math.exp(-p.surge_damping_fade * U_g)
    tau_liftdrag = lift_drag_force(p.rho, p.diameter, S, CD_0, p.oswald_efficiency, alpha, U_r)
    Cd_2D = cylinder_drag_2d(p.length, p.diameter, nu_r[1], nu_r[2])
    tau_crossflow = cross_flow_drag(p.rho_cross_flow, p.length, p.diameter, Cd_2D, nu_r, int(p.cross_flow_strips))
    tau: np.ndarray = tau_liftdrag + tau_crossflow - matvec(C, nu_r) - matvec(D, nu_r)
    return tau


@register_jitable
def remus100_generalized_force(
    x: np.ndarray,
    ui: np.ndarray,
    p: Remus100Params,
    Vc: float,
    betaVc: float,
    w_c: float,
    MRB: np.ndarray,
    MA: np.ndarray,
) -> np.ndarray:
    """Generalized force F (6,) of the REMUS 100, with M (nu_dot - nu_c_dot) = F, M = M_RB + M_A.

    F = tau + tau_liftdrag + tau_crossflow - C nu_r - D nu_r - g(eta) (model steps 1 to 8);
    ``MRB``, ``MA`` from :func:`remus100_mass_matrices`. NaN outside the domain (u + v^2 < 0).
    """
    nu = x[0:6].copy()
    psi = x[11]
    delta_r = min(max(ui[0], -p.max_fin_rad), p.max_fin_rad)
    delta_s = min(max(ui[1], -p.max_fin_rad), p.max_fin_rad)
    n_rps = min(max(ui[2], -p.max_rpm), p.max_rpm) / 60.0
    nu_r = nu.copy()
    nu_r[0] -= Vc * math.cos(betaVc - psi)
    nu_r[1] -= Vc * math.sin(betaVc - psi)
    nu_r[2] -= w_c
    U = math.sqrt(nu[0] ** 2 + nu[1] ** 2 + nu[2] ** 2)
    W = MRB[0, 0] * gravity_wgs84(p.latitude_rad)
    R = rzyx(x[9], x[10], psi)
    g = restoring_forces(W, W, R, np.array([p.x_g, p.y_g, p.z_g]), np.array([p.x_b, p.y_b, p.z_b]))
    tau = _control_forces(delta_r, delta_s, n_rps, U, nu_r, p)
    F: np.ndarray = tau + _hydro_forces(nu, nu_r, MRB, MA, W, p) - g
    return F


@register_jitable
def remus100_rhs(
    x: np.ndarray, ui: np.ndarray, p: Remus100Params, Vc: float, betaVc: float, w_c: float, xdot: np.ndarray
) -> float:
    """Write the state derivative of the REMUS 100 into ``xdot`` (12,) and return the speed U.

    The whole model (steps 1 to 9 of the module docstring); no checks (hot path).
    """
    phi = x[9]
    theta = x[10]
    psi = x[11]
    U = math.sqrt(x[0] ** 2 + x[1] ** 2 + x[2] ** 2)
    MRB, MA = remus100_mass_matrices(p)
    F = remus100_generalized_force(x, ui, p, Vc, betaVc, w_c, MRB, MA)
    if not np.all(np.isfinite(F)):  # outside the domain (u + v^2 < 0): NaN, checked by callers
        xdot[:] = math.nan
        return U
    nu_dot = solve_linear(MRB + MA, F)

    u_c = Vc * math.cos(betaVc - psi)
    v_c = Vc * math.sin(betaVc - psi)
    xdot[0] = x[5] * v_c + nu_dot[0]
    xdot[1] = -x[5] * u_c + nu_dot[1]
    for i in range(2, 6):
        xdot[i] = nu_dot[i]
    pos_dot = matvec(rzyx(phi, theta, psi), x[0:3])  # eq. (2)
    xdot[6], xdot[7], xdot[8] = pos_dot[0], pos_dot[1], pos_dot[2]
    xdot[9], xdot[10], xdot[11] = J2_apply(phi, theta, x[3], x[4], x[5])  # eqs. (4), (5)
    return U


@njit(cache=True)
def remus100_dynamics_njit(
    x: np.ndarray, ui: np.ndarray, p: Remus100Params, Vc: float, betaVc: float, w_c: float
) -> tuple[np.ndarray, float]:
    """Compiled ``(xdot, U)`` of :func:`remus100_rhs` (no input checks; see :func:`remus100_dynamics`)."""
    xdot = np.empty(12)
    U = remus100_rhs(x, ui, p, Vc, betaVc, w_c, xdot)
    return xdot, U


@njit(cache=True)
def remus100_rhs_batch(
    X: np.ndarray,
    UI: np.ndarray,
    p: Remus100Params,
    Vc: np.ndarray,
    betaVc: np.ndarray,
    w_c: np.ndarray,
    XDOT: np.ndarray,
    U: np.ndarray,
) -> None:
    """Many vehicles at once: row k of ``XDOT`` (N, 12) and ``U`` (N,) from row k of X, UI, currents."""
    for k in range(X.shape[0]):
        U[k] = remus100_rhs(X[k], UI[k], p, Vc[k], betaVc[k], w_c[k], XDOT[k])


def _vector(name: str, value: object, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n,):
        raise ConfigError(f"{name} must have shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name} must be finite, got {arr.tolist()}")
    return np.ascontiguousarray(arr)


def remus100_dynamics(
    x: object,
    ui: object,
    params: Remus100Params,
    Vc: float = 0.0,
    betaVc: float = 0.0,
    w_c: float = 0.0,
    *,
    compiled: bool = False,
) -> tuple[np.ndarray, float]:
    """``[xdot, U] = remus100(x, ui, Vc, betaVc, w_c)`` of MSS (Euler-angle state), checked.

    Parameters
    ----------
    x : (12,) array
        State [u, v, w, p, q, r, x, y, z, phi, theta, psi] (m/s, rad/s, m, rad).
    ui : (3,) array
        Commands [delta_r (rad), delta_s (rad), n (rpm)]; saturated inside (20 deg, 1525 rpm).
    params : Remus100Params
        From :func:`remus100_params`.
    Vc, betaVc, w_c : float
        Ocean current: horizontal speed [m/s], direction [rad] (NED), vertical speed [m/s].
    compiled : bool
        Run the numba-compiled kernel instead of the same source as numpy code.

    Raises
    ------
    ConfigError
        Wrong shapes or non-finite inputs.
    ControlError
        The state is outside the model's domain (u + v^2 < 0 in MSS's surge fade, or theta at
        +/-90 deg), so the derivative is not finite.
    """
    xv = _vector("x", x, 12)
    uv = _vector("ui", ui, 3)
    cur = _vector("current (Vc, betaVc, w_c)", (Vc, betaVc, w_c), 3)
    if compiled:
        xdot, U = remus100_dynamics_njit(xv, uv, params, cur[0], cur[1], cur[2])
    else:
        xdot = np.empty(12)
        U = remus100_rhs(xv, uv, params, float(cur[0]), float(cur[1]), float(cur[2]), xdot)
    if not np.all(np.isfinite(xdot)):
        raise ControlError(
            f"REMUS 100 derivative not finite at u = {xv[0]:.4g} m/s, v = {xv[1]:.4g} m/s, "
            f"theta = {xv[10]:.4g} rad: remus100.m's surge damping fade needs u + v^2 >= 0 "
            "and the Euler kinematics need |theta| < 90 deg"
        )
    return xdot, float(U)
