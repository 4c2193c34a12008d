"""Integral sliding-mode (and PID) heading autopilot on a first-order Nomoto model.

Fossen (2021), *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., eq. (16.479),
as described by MSS ``GNC/integralSMCheading.m`` (commit 736a3d1); nothing is copied.

Nomoto model ``T r_dot + r = K delta``.  With ``e_psi = wrap_angle(psi - psi_d)``, ``e_r = r - r_d`` and the
integral state ``z = integral(e_psi)``::

    r_r_dot = a_d - 2 lambda e_r - lambda^2 e_psi
    r_r     = r_d - 2 lambda e_psi - lambda^2 z
    sigma   = r - r_r
    delta   = (T r_r_dot + r_r - K_d sigma - K_sigma sat(sigma / phi_b)) / K

(``sat`` the unit saturation: boundary layer of thickness phi_b; ``K_d`` PID damping, ``K_sigma``
sliding-mode gain); the integral state propagates as ``z[k+1] = z[k] + h e_psi``.
"""

from __future__ import annotations

from numba.extending import register_jitable

from ...models.kinematics import wrap_angle

__all__ = ["ismc_heading"]


@register_jitable
def ismc_heading(
    psi: float,
    r: float,
    psi_d: float,
    r_d: float,
    a_d: float,
    integral: float,
    k_d: float,
    k_sigma: float,
    lam: float,
    phi_b: float,
    k_nomoto: float,
    t_nomoto: float,
    h: float,
) -> tuple[float, float]:
    """Rudder command (unsaturated) [rad] and the next integral state [rad s] (Fossen 2021, eq. (16.479)).

    Angles in rad, rates in rad/s, ``a_d`` in rad/s^2, ``k_nomoto`` in 1/s, ``t_nomoto`` and ``h`` in s.
    """
    e_psi = wrap_angle(psi - psi_d)
    e_r = r - r_d
    r_r_dot = a_d - 2.0 * lam * e_r - lam * lam * e_psi
    r_r = r_d - 2.0 * lam * e_psi - lam * lam * integral
    sigma = r - r_r
    s = sigma / phi_b
    if s > 1.0:
        s = 1.0
    elif s < -1.0:
        s = -1.0
    delta = (t_nomoto * r_r_dot + r_r - k_d * sigma - k_sigma * s) / k_nomoto
    return delta, integral + h * e_psi
