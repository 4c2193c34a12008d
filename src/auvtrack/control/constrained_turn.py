"""Nested limits of the lateral chain of ``constrained`` (stage ``los+ff+turn``; docs/controller.md 10.7).

The yaw-rate command is bounded by what the rudder holds (``thrust_margin`` x the steady turn rate of the full
rudder in the controller's model (6)), and the lateral line-of-sight angle by half of that rate (nested
saturation, Teel 1992), so no loop of the chain lateral error -> heading -> yaw rate -> rudder asks the loop inside
it for more than it can give.  Single-source ``register_jitable`` functions of the kernel
(:mod:`auvtrack.control.constrained_kernel`); ``g`` is its ``ConstrainedGains`` record.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from numba.extending import register_jitable

if TYPE_CHECKING:
    from .constrained_kernel import ConstrainedGains

__all__ = ["turn_rate_limit", "los_cotangent"]


@register_jitable
def turn_rate_limit(u: float, g: ConstrainedGains) -> float:
    """Bound of the yaw-rate command |r_c| [rad/s]: ``thrust_margin`` x the steady turn rate the rudder
    range gives in the controller's model (6) at surge u (``turn_rate_per_speed`` x u, from
    ``control.constrained.steady_turn_rate_per_speed``).  A command filter must not ask for a rate its actuator
    cannot hold (docs/controller.md 10.7).  ``qr_max`` when the switch is off."""
    if g.use_turn_limit < 0.5 or not (g.turn_rate_per_speed > 0.0):
        return g.qr_max
    return min(g.qr_max, g.thrust_margin * g.turn_rate_per_speed * u)


@register_jitable
def los_cotangent(u: float, g: ConstrainedGains) -> float:
    """1 / tan(chi_max) of the bounded lateral LOS angle (0: unbounded).  Nested saturation (Teel 1992): the
    outer loop may ask at most half the rate the loop inside it holds.  The LOS angle's rate is about
    k_yz sin(chi) (b_y' = u sin chi, Delta = u / k_yz), so sin chi_max = r_max / (2 k_yz) with r_max of
    :func:`turn_rate_limit` (tan for sin: the small-angle form)."""
    if g.use_turn_limit < 0.5 or not (g.turn_rate_per_speed > 0.0):
        return 0.0
    return 2.0 * g.k_yz / turn_rate_limit(u, g)


@register_jitable
def _los_lateral(by: float, d: float, c: float) -> tuple[float, float]:
    """(chi, d chi / d b_y) of the lateral LOS angle chi = atan(b_y / Delta_e), Delta_e = sqrt(Delta^2 + (c b_y)^2):
    atan(b_y / Delta) for small b_y, -> +-chi_max = atan(1 / c) for large |b_y|; c = 0: the plain LOS angle
    atan(b_y / Delta) (the other stages, written as before)."""
    if c == 0.0:
        return math.atan(by / d), (1.0 / d) / (1.0 + (by / d) ** 2)
    de2 = d * d + (c * by) ** 2
    gg = by / math.sqrt(de2)
    dg = d * d / (de2 * math.sqrt(de2))
    return math.atan(gg), dg / (1.0 + gg * gg)
