"""REMUS 100 actuators for the tracking laws: model-(6) demands -> rudder, stern plane, shaft speed.

The laws (``corrected``, ``pid-los``, ``constrained``) are designed on model (6) (a design
coefficient set ``PaperParams`` fitted to the REMUS 100) and ask for a net propulsion force T and
fin angles in that model.  This module turns them into the commands of the REMUS 100 plant
(:mod:`auvtrack.models.remus100`, inputs ``[delta_r, delta_s, n_rpm]``) through the plant's own
propeller and fin models (single sources ``remus100_propeller`` and ``remus100_control_forces``):

* thrust: T is read as the propeller's surge force (1 - t) X_prop(n, U) of model step 7 (the hull
  drag and the fin drag are the design model's X_uu terms); :func:`remus_rpm_for_thrust` inverts
  X_prop = rho D^4 (K_T0 n^2 + (K_Tmax - K_T0) / J_max (V_a / D) n) (n > 0, the forward branch) and
  X_prop = -rho D^4 K_T0 n^2 (n < 0, the braking branch) at the measured speed U;
* fins: the law's fin angle is turned back into the moment it stands for in model (6)
  (N = u^2 r3 N_dr delta_r of (6f), M = u^2 r3 (M_ds - 2 M_db) delta_s of (6e), as the inverses
  ``models.paper.rudder_from_moment`` / ``stern_from_moment`` define it), and that moment is
  divided by the REMUS fin model's moment per radian at the current state
  (:func:`remus_fin_gains`: x_r Y_r and -x_s Z_s of model step 8 for a unit angle);
* limits: amplitude (MSS: 20 deg, 1525 rpm) and rate (per step), :func:`remus_limit_commands`.

:func:`allocate_remus` is the REMUS allocator of the law ``constrained``
(:mod:`auvtrack.control.propeller_allocation`), registered here under the fields of
:class:`RemusPropeller`.  The controller does not know the current (nu_r = nu).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from numba.extending import register_jitable

from ..errors import ConfigError
from ..models.paper import PaperParams, rudder_from_moment, stern_from_moment
from ..models.remus100 import Remus100Params, remus100_control_forces, remus100_propeller
from .propeller_allocation import register_allocator

__all__ = [
    "RemusLimits",
    "RemusPropeller",
    "remus_limits",
    "remus_thrust",
    "remus_rpm_for_thrust",
    "remus_fin_gains",
    "remus_commands_from_demands",
    "remus_limit_commands",
    "allocate_remus",
]


class RemusLimits(NamedTuple):
    """Actuator ranges and rates (SI, rad; rpm for the shaft); an infinite rate is no rate limit."""

    max_fin_rad: float
    max_rpm: float
    fin_rate_rad_s: float
    shaft_rate_rpm_s: float


class RemusPropeller(NamedTuple):
    """The REMUS plant's parameters and the ranges/rates the law ``constrained`` allocates within."""

    plant: Remus100Params
    limits: RemusLimits


def remus_limits(
    vehicle: Any, *, fin_rate_limit_rad_s: float | None = None, shaft_rate_limit_rpm_s: float | None = None
) -> RemusLimits:
    """The plant's actuator limits: amplitudes from the vehicle file (``max_fin_deg``, ``max_rpm``);
    rates as given, else the vehicle file's (``fin_rate_limit_rad_s``, ``shaft_rate_limit_rpm_s``
    attributes), else none (``inf``: MSS ``remus100.m`` has no rate limit)."""
    fr = getattr(vehicle, "fin_rate_limit_rad_s", math.inf) if fin_rate_limit_rad_s is None else fin_rate_limit_rad_s
    sr = (
        getattr(vehicle, "shaft_rate_limit_rpm_s", math.inf)
        if shaft_rate_limit_rpm_s is None
        else shaft_rate_limit_rpm_s
    )
    for name, value in (("fin rate limit", fr), ("shaft rate limit", sr)):
        if not (float(value) > 0.0):
            raise ConfigError(f"the {name} must be > 0 (inf: none), got {value!r}")
    return RemusLimits(
        max_fin_rad=float(vehicle.max_fin_rad),
        max_rpm=float(vehicle.max_rpm),
        fin_rate_rad_s=float(fr),
        shaft_rate_rpm_s=float(sr),
    )


@register_jitable
def _clip(a: float, lo: float, hi: float) -> float:
    return min(max(a, lo), hi)


@register_jitable
def _speed(x: Any) -> float:
    return math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])


@register_jitable
def remus_thrust(n_rpm: float, U: float, p: Remus100Params) -> float:
    """Surge force of the propeller (1 - t) X_prop [N] at shaft speed n [rpm] and speed U (model step 7)."""
    X_prop, _ = remus100_propeller(n_rpm / 60.0, U, p)
    return (1.0 - p.thrust_deduction) * X_prop


@register_jitable
def remus_rpm_for_thrust(T: float, U: float, p: Remus100Params) -> float:
    """Unlimited inverse of :func:`remus_thrust` [rpm]: the forward branch's positive root for T >= 0,
    the braking branch for T < 0 (module docstring)."""
    D = p.prop_diameter
    Tp = T / (1.0 - p.thrust_deduction)
    a = p.rho * D**4 * p.KT_0 / 3600.0  # per rpm^2
    if Tp < 0.0:
        return -math.sqrt(-Tp / a)
    b = p.rho * D**4 * (p.KT_max - p.KT_0) / p.advance_ratio_max * (p.advance_speed_ratio * U / D) / 60.0
    return (-b + math.sqrt(b * b + 4.0 * a * Tp)) / (2.0 * a)


@register_jitable
def remus_fin_gains(x: Any, p: Remus100Params) -> tuple[float, float]:
    """(yaw moment per radian of rudder, pitch moment per radian of stern plane) [N m/rad] of the
    REMUS fin model (model step 8) at the state x, no current (the law does not know it)."""
    tau = remus100_control_forces(1.0, 1.0, 0.0, _speed(x), x[0:6], p)
    return tau[5], tau[4]


@register_jitable
def _fin_angles(dr_design: float, ds_design: float, x: Any, md: PaperParams, p: Remus100Params) -> tuple[float, float]:
    """REMUS rudder and stern-plane angles giving the moments the design model's angles stand for."""
    u = x[0]
    N = dr_design / rudder_from_moment(md, u, 1.0)  # u^2 r3 N_dr delta_r, (6f)
    M = ds_design / stern_from_moment(md, u, 1.0)  # u^2 r3 (M_ds - 2 M_db) delta_s, (6e)
    gN, gM = remus_fin_gains(x, p)
    return N / gN, M / gM


@register_jitable
def remus_commands_from_demands(tau: Any, x: Any, md: PaperParams, p: Remus100Params) -> tuple[float, float, float]:
    """Unlimited REMUS commands (delta_r, delta_s, n_rpm) for the law's model-(6) demands
    ``tau = [T, delta_r, delta_s, delta_b]`` (delta_b = -delta_s: the REMUS has no bow planes)."""
    dr, ds = _fin_angles(tau[1], tau[2], x, md, p)
    return dr, ds, remus_rpm_for_thrust(tau[0], _speed(x), p)


@register_jitable
def remus_limit_commands(
    dr: float,
    ds: float,
    n: float,
    dr_prev: float,
    ds_prev: float,
    n_prev: float,
    first: bool,
    dt: float,
    lim: RemusLimits,
) -> tuple[float, float, float]:
    """Commands inside the amplitude limits and (after the first sample) within one step's rate of the
    previous commands."""
    fm = lim.max_fin_rad
    nm = lim.max_rpm
    dr = _clip(dr, -fm, fm)
    ds = _clip(ds, -fm, fm)
    n = _clip(n, -nm, nm)
    if not first:
        sf = lim.fin_rate_rad_s * dt
        sn = lim.shaft_rate_rpm_s * dt
        dr = _clip(dr, dr_prev - sf, dr_prev + sf)
        ds = _clip(ds, ds_prev - sf, ds_prev + sf)
        n = _clip(n, n_prev - sn, n_prev + sn)
    return dr, ds, n


@register_jitable
def allocate_remus(
    T0: float,
    dr0: float,
    ds0: float,
    x: Any,
    n_prev: float,
    dr_prev: float,
    ds_prev: float,
    dt: float,
    md: PaperParams,
    pr: RemusPropeller,
) -> tuple[float, float, float, float, float, float]:
    """Allocation of the law ``constrained`` to the REMUS 100 (``propeller_allocation`` signature):
    shaft through the REMUS propeller model, fins through its fin model, all inside the ranges and
    rates of ``pr.limits``; T_achieved, T_lo, T_hi in the propeller model at the measured speed."""
    p = pr.plant
    U = _speed(x)
    dr_c, ds_c = _fin_angles(dr0, ds0, x, md, p)
    dr, ds, n = remus_limit_commands(
        dr_c, ds_c, remus_rpm_for_thrust(T0, U, p), dr_prev, ds_prev, n_prev, False, dt, pr.limits
    )
    nm = pr.limits.max_rpm
    return n, dr, ds, remus_thrust(n, U, p), remus_thrust(-nm, U, p), remus_thrust(nm, U, p)


register_allocator(tuple(RemusPropeller._fields), allocate_remus)
