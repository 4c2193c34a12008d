"""Third-order position/velocity/acceleration reference model with velocity saturation.

Fossen (2021), *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., Sec. 12.1.1,
eq. (12.10), as described by MSS ``GNC/refModel.m`` (commit 736a3d1); nothing is copied.

Desired jerk ``j = -w^3 e - (2 zeta + 1) w^2 v_d - (2 zeta + 1) w a_d`` with ``e = x_d - x_ref``
(``wrap_angle`` (MSS ``ssa.m``) of it for an Euler angle), forward Euler for ``(x_d, v_d, a_d)`` and ``|v_d| <= v_max``.
Not used by control method 4 (ALOS path following); kept for the heading/depth set-point modes.
"""

from __future__ import annotations

from numba.extending import register_jitable

from ...models.kinematics import wrap_angle

__all__ = ["ref_model"]


@register_jitable
def ref_model(
    x_d: float, v_d: float, a_d: float, x_ref: float, v_max: float, zeta: float, omega: float, h: float, is_angle: bool
) -> tuple[float, float, float]:
    """One step of the reference model (Fossen 2021, eq. (12.10)); returns ``(x_d, v_d, a_d)`` at k+1."""
    e = wrap_angle(x_d - x_ref) if is_angle else x_d - x_ref
    jerk = -(omega**3) * e - (2.0 * zeta + 1.0) * omega * omega * v_d - (2.0 * zeta + 1.0) * omega * a_d
    x_next = x_d + h * v_d
    v_next = v_d + h * a_d
    a_next = a_d + h * jerk
    if abs(v_next) > v_max:
        v_next = v_max if v_next > 0.0 else -v_max
    return x_next, v_next, a_next
