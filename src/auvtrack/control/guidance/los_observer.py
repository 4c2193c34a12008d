"""LOS observer: a smooth desired angle and rate from a stepwise LOS command.

Design after MSS ``GNC/LOSobserver.m`` (commit 736a3d1, revision 2026-06-27) and Fossen (2021),
*Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., eqs. (B.46)-(B.47) (exact
discretisation of a filtered differentiator).  Nothing is copied.

Observer (forward Euler at step h)::

    angle[k+1] = angle[k] + h (rate[k] + K_f wrap_angle(command[k] - angle[k]))

Rate from the filtered differentiator ``rate = T_f s / (T_f s + 1) angle`` with internal state
``xi = angle - rate``, discretised exactly::

    xi[k+1]   = exp(-h/T_f) xi[k] + (1 - exp(-h/T_f)) angle[k]
    rate[k+1] = angle[k+1] - xi[k+1]

and ``T_f = 1 / (K_f + 2 sqrt(K_f) + 1)`` (pole placement: closed loop
``w_n^2 (T_f s + 1) / (s^2 + 2 w_n s + w_n^2)``, ``w_n = K_f + sqrt(K_f)``).
"""

from __future__ import annotations

import math

from numba.extending import register_jitable

from ...models.kinematics import wrap_angle

__all__ = ["los_observer_time_constant", "los_observer"]


@register_jitable
def los_observer_time_constant(gain: float) -> float:
    """Differentiator time constant ``T_f = 1 / (K_f + 2 sqrt(K_f) + 1)`` [s] for ``K_f > 0``."""
    return 1.0 / (gain + 2.0 * math.sqrt(gain) + 1.0)


@register_jitable
def los_observer(angle: float, rate: float, command: float, h: float, gain: float) -> tuple[float, float]:
    """One step of the LOS observer: returns ``(angle[k+1], rate[k+1])`` [rad, rad/s].

    ``angle``, ``rate`` are the estimates at step k, ``command`` the LOS guidance command at step k,
    ``h`` the step [s], ``gain`` = K_f [1/s].
    """
    xi = angle - rate
    angle_next = angle + h * (rate + gain * wrap_angle(command - angle))
    phi = math.exp(-h / los_observer_time_constant(gain))
    xi_next = phi * xi + (1.0 - phi) * angle
    return angle_next, angle_next - xi_next
