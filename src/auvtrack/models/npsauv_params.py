"""Named parameter record of the full NPS AUV II model (MSS ``npsauv.m``) and its builder.

See ``auvtrack.models.npsauv`` for the model.  The record holds dimensional scalars by name,
the inverse mass matrix as ``Minv_ij`` and the nondimensional Healey & Lienard coefficients under
their TOML names (the model multiplies them by r2 ... r5 itself).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..errors import ConfigError
from ..vehicles import Environment, Vehicle, default_vehicle, load_environment, load_vehicle
from ..vehicles.coefficients import HYDRODYNAMIC_NAMES

__all__ = ["NpsAuvParams", "VARIANTS", "npsauv_mass_matrix", "npsauv_params"]

VARIANTS: tuple[str, ...] = ("mss", "corrected")
"""``"mss"``: reproduce npsauv.m; ``"corrected"``: Newton-Euler heave/pitch signs, consistent strip moment."""

# Signs (s_heave, s_pitch, s_cfm) of each variant.
_VARIANT_SIGNS = {"mss": (1.0, 1.0, 1.0), "corrected": (-1.0, -1.0, -1.0)}


class NpsAuvParams(NamedTuple):
    """Parameters of the full model, by name (numba compiles this record); built by ``npsauv_params()``."""

    L: float  # hull length [m]
    rho: float  # water density [kg/m^3]
    r2: float  # (rho/2) L^2
    r3: float  # (rho/2) L^3
    r4: float  # (rho/2) L^4
    r5: float  # (rho/2) L^5
    mass: float  # [kg]
    m_nd: float  # m' = mass / r3
    W: float  # weight [N]
    B: float  # buoyancy [N]
    xG: float  # CG [m]
    yG: float
    zG: float
    xB: float  # CB [m]
    yB: float
    zB: float
    Ix: float  # [kg m^2]
    Iy: float
    Iz: float
    Ixy: float  # signed products (npsauv.m) [kg m^2]
    Iyz: float
    Ixz: float
    Cd0: float  # propeller/hull drag coefficient, Cd0 = -Xuu
    k_adv: float  # advance coefficient (0.012)
    k_thrust: float  # thrust coefficient (0.008)
    n_max_rpm: float  # shaft limit [rpm]
    T_prop: float  # shaft time constant [s]
    fin_max: float  # fin limit [rad]
    T_fin: float  # fin time constant [s]
    Cdy: float  # cross-flow drag, sway
    Cdz: float  # cross-flow drag, heave
    Hx: float  # hull height [m]
    Bx: float  # hull breadth [m]
    n_strips: float  # number of strips (float)
    dx_strip: float  # strip length L / n_strips [m]
    Vc_x: float  # constant NED current [m/s]
    Vc_y: float
    Vc_z: float
    s_heave: float  # sign variant: +1 npsauv.m, -1 corrected
    s_pitch: float
    s_cfm: float
    # M^-1 of M = M_RB + M_A, element (i, j)
    Minv_00: float
    Minv_01: float
    Minv_02: float
    Minv_03: float
    Minv_04: float
    Minv_05: float
    Minv_10: float
    Minv_11: float
    Minv_12: float
    Minv_13: float
    Minv_14: float
    Minv_15: float
    Minv_20: float
    Minv_21: float
    Minv_22: float
    Minv_23: float
    Minv_24: float
    Minv_25: float
    Minv_30: float
    Minv_31: float
    Minv_32: float
    Minv_33: float
    Minv_34: float
    Minv_35: float
    Minv_40: float
    Minv_41: float
    Minv_42: float
    Minv_43: float
    Minv_44: float
    Minv_45: float
    Minv_50: float
    Minv_51: float
    Minv_52: float
    Minv_53: float
    Minv_54: float
    Minv_55: float
    # nondimensional Healey & Lienard coefficients, as in the vehicle TOML (HYDRODYNAMIC_NAMES)
    Xpp: float
    Xqq: float
    Xrr: float
    Xpr: float
    Xudot: float
    Xwq: float
    Xvp: float
    Xvr: float
    Xqds: float
    Xqdb: float
    Xrdr: float
    Xvv: float
    Xww: float
    Xvdr: float
    Xwds: float
    Xwdb: float
    Xdsds: float
    Xdrdr: float
    Xqdsn: float
    Xwdsn: float
    Xdsdsn: float
    Xuu: float
    Ypdot: float
    Yrdot: float
    Ypq: float
    Yqr: float
    Yvdot: float
    Yp: float
    Yr: float
    Yvq: float
    Ywp: float
    Ywr: float
    Yv: float
    Yvw: float
    Ydr: float
    Zqdot: float
    Zpp: float
    Zpr: float
    Zrr: float
    Zwdot: float
    Zq: float
    Zvp: float
    Zvr: float
    Zw: float
    Zvv: float
    Zds: float
    Zdb: float
    Zqn: float
    Zwn: float
    Zdsn: float
    Kpdot: float
    Krdot: float
    Kpq: float
    Kqr: float
    Kvdot: float
    Kp: float
    Kr: float
    Kvq: float
    Kwp: float
    Kwr: float
    Kv: float
    Kvw: float
    Kdb: float
    Kpn: float
    Kprop: float
    Mqdot: float
    Mpp: float
    Mpr: float
    Mrr: float
    Mwdot: float
    Muq: float
    Mvp: float
    Mvr: float
    Muw: float
    Mvv: float
    Mds: float
    Mdb: float
    Mqn: float
    Mwn: float
    Mdsn: float
    Npdot: float
    Nrdot: float
    Npq: float
    Nqr: float
    Nvdot: float
    Np: float
    Nr: float
    Nvq: float
    Nwp: float
    Nwr: float
    Nv: float
    Nvw: float
    Ndr: float
    Nprop: float


assert NpsAuvParams._fields[-len(HYDRODYNAMIC_NAMES) :] == HYDRODYNAMIC_NAMES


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


def _check_full_model_vehicle(vehicle: Vehicle) -> float:
    """The checks of ``npsauv_params()`` on the vehicle's tables; returns Cd0 = -Xuu (> 0)."""
    vehicle.require(HYDRODYNAMIC_NAMES, "full NPS AUV II (npsauv)")
    if vehicle.propulsion is None or vehicle.crossflow is None:
        raise ConfigError(
            f"vehicle '{vehicle.name}' needs [propulsion] and [crossflow] tables for the "
            "full NPS AUV II model; use 'nps-auv-ii-mss' or add them to the TOML file"
        )
    act = vehicle.actuators
    if act.fin_time_constant_s <= 0.0:
        raise ConfigError(
            f"vehicle '{vehicle.name}': actuators.fin_time_constant_s = {act.fin_time_constant_s!r}; "
            "the full model has first-order fins and needs a time constant > 0 s (npsauv.m: 0.1 s)"
        )
    if act.fin_rate_limit_rad_s != 0.0:
        raise ConfigError(
            f"vehicle '{vehicle.name}': actuators.fin_rate_limit_deg_s = "
            f"{math.degrees(act.fin_rate_limit_rad_s)!r}, but the full model (npsauv.m) has no fin "
            "rate limit; set it to 0"
        )
    Cd0 = -vehicle.hydro["Xuu"]
    if not Cd0 > 0.0:
        raise ConfigError(
            f"vehicle '{vehicle.name}': Xuu = {vehicle.hydro['Xuu']!r} must be < 0 (Xuu = -Cd0, npsauv.m Cd0 = 0.00385)"
        )
    return Cd0


def _geometry_values(vehicle: Vehicle, environment: Environment, Cd0: float) -> dict[str, float]:
    """The rigid-body, propulsion, actuator, cross-flow and current fields of ``NpsAuvParams``."""
    act, prop, cf = vehicle.actuators, vehicle.propulsion, vehicle.crossflow
    assert prop is not None and cf is not None  # checked by _check_full_model_vehicle
    rb = vehicle.rigid_body
    rho, L = environment.density_kg_m3, rb.length_m
    r2, r3, r4, r5 = (0.5 * rho * L**i for i in (2, 3, 4, 5))
    vc = environment.current_ned_m_s
    return {
        "L": L,
        "rho": rho,
        "r2": r2,
        "r3": r3,
        "r4": r4,
        "r5": r5,
        "mass": rb.mass_kg,
        "m_nd": rb.mass_kg / r3,
        "W": rb.weight_N,
        "B": rb.buoyancy_N,
        "xG": rb.r_g_m[0],
        "yG": rb.r_g_m[1],
        "zG": rb.r_g_m[2],
        "xB": rb.r_b_m[0],
        "yB": rb.r_b_m[1],
        "zB": rb.r_b_m[2],
        "Ix": rb.Ix_kg_m2,
        "Iy": rb.Iy_kg_m2,
        "Iz": rb.Iz_kg_m2,
        "Ixy": rb.Ixy_kg_m2,
        "Iyz": rb.Iyz_kg_m2,
        "Ixz": rb.Ixz_kg_m2,
        "Cd0": Cd0,
        "k_adv": prop.advance_coefficient,
        "k_thrust": prop.thrust_coefficient,
        "n_max_rpm": prop.max_speed_rpm,
        "T_prop": prop.time_constant_s,
        "fin_max": act.fin_limit_rad,
        "T_fin": act.fin_time_constant_s,
        "Cdy": cf.Cdy,
        "Cdz": cf.Cdz,
        "Hx": cf.height_m,
        "Bx": cf.breadth_m,
        "n_strips": float(cf.n_strips),
        "dx_strip": L / cf.n_strips,
        "Vc_x": vc[0],
        "Vc_y": vc[1],
        "Vc_z": vc[2],
    }


def npsauv_params(
    vehicle: Vehicle | None = None, environment: Environment | None = None, *, variant: str = "mss"
) -> NpsAuvParams:
    """Named parameter record of the full model (``NpsAuvParams``), filled by field name.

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
    NpsAuvParams

    Raises
    ------
    ConfigError
        Missing coefficients or tables, a fin rate limit (npsauv.m has none), a zero time
        constant, an unknown variant or a singular mass matrix.
    """
    vehicle = load_vehicle(default_vehicle("npsauv")) if vehicle is None else vehicle
    environment = load_environment("mss") if environment is None else environment
    if variant not in _VARIANT_SIGNS:
        raise ConfigError(f"unknown npsauv variant {variant!r}; allowed: {', '.join(VARIANTS)}")
    Cd0 = _check_full_model_vehicle(vehicle)
    M = npsauv_mass_matrix(vehicle, environment)
    cond = np.linalg.cond(M)
    if not (np.isfinite(cond) and cond < 1e10):
        raise ConfigError(
            f"vehicle '{vehicle.name}': the mass matrix M_RB + M_A has condition number {cond:.3g} "
            "(limit 1e10); check the mass, inertia and added-mass coefficients"
        )
    Minv = np.linalg.inv(M)
    s_heave, s_pitch, s_cfm = _VARIANT_SIGNS[variant]
    values = _geometry_values(vehicle, environment, Cd0)
    values.update(s_heave=s_heave, s_pitch=s_pitch, s_cfm=s_cfm)
    values.update({f"Minv_{i}{j}": Minv[i, j] for i in range(6) for j in range(6)})
    values.update({name: vehicle.hydro[name] for name in HYDRODYNAMIC_NAMES})
    return NpsAuvParams(**{name: float(values[name]) for name in NpsAuvParams._fields})
