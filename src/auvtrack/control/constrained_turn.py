"""Nested limits of the lateral chain of ``constrained`` (stages ``los+ff+turn``, 10.7, and ``los+ff+turnfb``, 10.8).

The yaw-rate command is bounded by what the rudder holds (``thrust_margin`` x the steady turn rate of the full
rudder in the controller's model (6)), and the lateral line-of-sight angle by half of that rate (nested
saturation, Teel 1992), so no loop of the chain lateral error -> heading -> yaw rate -> rudder asks the loop inside
it for more than it can give.  Single-source ``register_jitable`` functions of the kernel
(:mod:`auvtrack.control.constrained_kernel`); ``g`` is its ``ConstrainedGains`` record.

Stage ``los+ff+turnfb`` (switch ``use_turn_feedback``, docs/controller.md 10.8) keeps the reference's own yaw rate
r_R: the rudder's bound applies to the total rate only as far as r_R leaves room, and the feedback always keeps
the ``1 - thrust_margin`` share of the steady turn rate that the margin reserves; the LOS angle is bounded by
half of the feedback room; the part of the yaw-rate target the bound removes is carried by a heading
compensating signal (Farrell et al. 2009, eq. (13)) so that the unit-gain heading cross terms of (47), (48) see
only the heading error the bounded rate command can remove.

Stage ``los+ff+ilos`` (switch ``use_ilos``, docs/controller.md 10.9, the shipped default since session 7) feeds the
NED crab-angle integrator the integral-LOS input of :func:`crab_input` instead of the body-y position error.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from numba.extending import register_jitable

if TYPE_CHECKING:
    from .constrained_kernel import ConstrainedGains

__all__ = [
    "turn_rate_limit",
    "feedback_rate_floor",
    "yaw_rate_command_range",
    "los_rate_room",
    "los_cotangent",
    "heading_compensator",
    "crab_input",
    "los_distance",
    "los_integral_gain",
]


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
def feedback_rate_floor(u: float, g: ConstrainedGains) -> float:
    """Least yaw-rate feedback room of stage ``los+ff+turnfb`` [rad/s]: the share ``1 - thrust_margin`` of the
    full rudder's steady turn rate that the margin of :func:`turn_rate_limit` keeps in reserve."""
    return (1.0 - g.thrust_margin) * g.turn_rate_per_speed * u


@register_jitable
def yaw_rate_command_range(u: float, r_ref: float, g: ConstrainedGains) -> tuple[float, float]:
    """Magnitude range [lo, hi] of the yaw-rate command filter [rad/s].  Stage ``los+ff+turn``: +-L, L of
    :func:`turn_rate_limit`.  ``use_turn_feedback``: the rudder holds |r| <= L in total, so the range stays +-L
    as long as the reference's own rate r_R leaves at least the floor f of :func:`feedback_rate_floor` for
    feedback on each side, and is r_R +- f beyond: [min(-L, r_R - f), max(L, r_R + f)] (r_R is never clipped)."""
    lim = turn_rate_limit(u, g)
    if g.use_turn_feedback < 0.5 or g.use_turn_limit < 0.5 or not (g.turn_rate_per_speed > 0.0):
        return -lim, lim
    f = feedback_rate_floor(u, g)
    return min(-lim, r_ref - f), max(lim, r_ref + f)


@register_jitable
def los_rate_room(u: float, r_ref: float, g: ConstrainedGains) -> float:
    """The yaw-rate room the lateral LOS angle's rate may use (twice its bound, :func:`los_cotangent`):
    :func:`turn_rate_limit`; with ``use_turn_feedback`` the feedback room on the tighter side of r_R,
    max(L - |r_R|, f)."""
    lim = turn_rate_limit(u, g)
    if g.use_turn_feedback < 0.5:
        return lim
    return max(lim - abs(r_ref), feedback_rate_floor(u, g))


@register_jitable
def los_cotangent(u: float, r_ref: float, g: ConstrainedGains) -> float:
    """1 / tan(chi_max) of the bounded lateral LOS angle (0: unbounded).  Nested saturation (Teel 1992): the
    outer loop may ask at most half the rate the loop inside it holds.  The LOS angle's rate is about
    k_yz sin(chi) (b_y' = u sin chi, Delta = u / k_yz), so sin chi_max = r_max / (2 k_yz) with r_max of
    :func:`los_rate_room` (tan for sin: the small-angle form); r_ref: the reference's yaw rate r_R.  Negative with
    ``use_turn_feedback``: there the LOS angle is clipped, not smoothed (:func:`_los_lateral`), so that the law is
    exactly ``los+ff`` wherever no bound is reached."""
    if g.use_turn_limit < 0.5 or not (g.turn_rate_per_speed > 0.0):
        return 0.0
    c = 2.0 * g.k_yz / los_rate_room(u, r_ref, g)
    return -c if g.use_turn_feedback > 0.5 else c


@register_jitable
def heading_compensator(
    xi: float, r0: float, lo: float, hi: float, phi: float, theta: float, g: ConstrainedGains, dt: float
) -> float:
    """Exact zero-order-hold step of the heading compensating signal (Farrell's (13) for the attitude step):
    xi' = -k23 xi + (cos phi / cos theta) (clip(r0, lo, hi) - r0), r0 the unlimited yaw-rate target; 0 unless
    ``use_heading_compensation``.  It moves only while the bound clips r0, so the law is ``los+ff`` where it does not."""
    if g.use_heading_compensation < 0.5:
        return 0.0
    forcing = math.cos(phi) / math.cos(theta) * (min(max(r0, lo), hi) - r0)
    e = math.exp(-g.k23 * dt)
    return e * xi + (1.0 - e) / g.k23 * forcing


@register_jitable
def los_distance(u: float, g: ConstrainedGains) -> float:
    """The LOS distance Delta = u / k_yz [m] of the pitch and heading references (the LOS pole u / Delta is the
    position bandwidth k_yz; docs/controller.md 10.1)."""
    return u / g.k_yz


@register_jitable
def los_integral_gain(u: float, g: ConstrainedGains) -> float:
    """k_l = k_yz^2 / (4 u) of the LOS integrators (pitch-reference sigma_z, NED crab angle): with the LOS pole at
    k_yz the pair s^2 + k_yz s + u k_l is critically damped; 0 without integral action."""
    return g.use_integral * g.k_yz * g.k_yz / (4.0 * u)


@register_jitable
def crab_input(by: float, d: float, g: ConstrainedGains) -> float:
    """Input of the NED crab-angle integrator: the body-y position error b_y, or with ``use_ilos`` (stage
    ``los+ff+ilos``, docs/controller.md 10.9) the integral-LOS input b_y Delta^2 / (b_y^2 + Delta^2) =
    (Delta / 2) sin(2 chi), chi = atan(b_y / Delta) (Borhaug, Pavlov, Pettersen 2008; Caharija et al. 2016):
    equal to b_y to third order near the path, at most Delta / 2 far from it, so a large lateral excursion
    no longer winds the integrator at k_l b_y."""
    if g.use_ilos > 0.5:
        return by * d * d / (by * by + d * d)
    return by


@register_jitable
def _los_lateral(by: float, d: float, c: float) -> tuple[float, float]:
    """(chi, d chi / d b_y) of the lateral LOS angle.  c > 0 (stage ``los+ff+turn``): chi = atan(b_y / Delta_e),
    Delta_e = sqrt(Delta^2 + (c b_y)^2): atan(b_y / Delta) for small b_y, -> +-chi_max = atan(1 / c) for large |b_y|;
    c < 0 (stage ``los+ff+turnfb``): the plain LOS angle clipped at +-atan(1 / |c|) (exactly atan(b_y / Delta)
    inside the bound, slope 0 outside); c = 0: the plain LOS angle atan(b_y / Delta) (the other stages)."""
    if c == 0.0:
        return math.atan(by / d), (1.0 / d) / (1.0 + (by / d) ** 2)
    if c < 0.0:
        chi = math.atan(by / d)
        cm = math.atan(-1.0 / c)
        if abs(chi) < cm:
            return chi, (1.0 / d) / (1.0 + (by / d) ** 2)
        return math.copysign(cm, chi), 0.0
    de2 = d * d + (c * by) ** 2
    gg = by / math.sqrt(de2)
    dg = d * d / (de2 * math.sqrt(de2))
    return math.atan(gg), dg / (1.0 + gg * gg)
