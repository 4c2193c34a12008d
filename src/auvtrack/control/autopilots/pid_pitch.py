"""PID pitch autopilot on the stern plane, gains by pole placement on the pitch inertia.

Successive-loop depth/pitch control of Fossen (2021), *Handbook of Marine Craft Hydrodynamics and
Motion Control*, 2nd ed. (PID pole placement: ``Kp = m w_n^2``, ``Kd = 2 zeta w_n m``,
``Ki = Kp w_n / 10``), with the structure and numbers of MSS ``CRAFT/AUV/SIMremus100.m``
(commit 736a3d1, control method 4); nothing is copied.

    delta_s = -Kp wrap_angle(theta - theta_d) - Kd q - Ki z_theta,   z_theta[k+1] = z_theta[k] + h wrap_angle(theta - theta_d)

(derivative action on the measured pitch rate q, not on q - q_d, as in MSS).
"""

from __future__ import annotations

from numba.extending import register_jitable

from ...models.kinematics import wrap_angle

__all__ = ["pid_pitch_gains", "pid_pitch", "pitch_integral_step"]


@register_jitable
def pid_pitch_gains(
    inertia: float, natural_frequency: float, damping_ratio: float, integral_ratio: float
) -> tuple[float, float, float]:
    """``(Kp, Kd, Ki)`` = ``(m w^2, 2 zeta w m, integral_ratio w Kp)`` for the pitch inertia m [kg m^2]."""
    kp = inertia * natural_frequency * natural_frequency
    kd = inertia * 2.0 * damping_ratio * natural_frequency
    return kp, kd, kp * natural_frequency * integral_ratio


@register_jitable
def pid_pitch(theta: float, q: float, theta_d: float, integral: float, kp: float, kd: float, ki: float) -> float:
    """Unsaturated stern-plane command [rad]: ``-Kp wrap_angle(theta - theta_d) - Kd q - Ki z_theta``."""
    e_theta: float = wrap_angle(theta - theta_d)
    return -kp * e_theta - kd * q - ki * integral


@register_jitable
def pitch_integral_step(integral: float, theta: float, theta_d: float, h: float) -> float:
    """Forward-Euler step of the pitch integral state ``z_theta + h wrap_angle(theta - theta_d)`` [rad s]."""
    e_theta: float = wrap_angle(theta - theta_d)
    return integral + h * e_theta
