"""3-D adaptive line-of-sight (ALOS) guidance along a waypoint polyline.

T. I. Fossen and P. Aguiar (2024), "A uniform semiglobal exponential stable adaptive
line-of-sight (ALOS) guidance law for 3-D path following", *Automatica* 163, 111556
(doi:10.1016/j.automatica.2024.111556).  The straight-line, waypoint-switching form and its
parameters follow the description in MSS ``GNC/ALOS3D.m`` (commit 736a3d1); nothing is copied.

Path frame of the active segment from waypoint k to waypoint k+1: azimuth ``pi_h`` and elevation
``pi_v``, errors ``e = Ry(pi_v)^T Rz(pi_h)^T (p - p_k)`` (along-, cross- and vertical-track).
Guidance laws (Fossen & Aguiar 2024, equation numbers not
quoted because the paper is not in the repository: the MSS description is the operative source)::

    psi_ref   = pi_h - beta_hat  - atan(y_e / Delta_h)
    theta_ref = pi_v + alpha_hat + atan(z_e / Delta_v)

and the crab-angle adaptation with projection, discretised with forward Euler at the control
step h::

    beta_hat[k+1]  = beta_hat[k]  + h gamma_h Delta_h / sqrt(Delta_h^2 + y_e^2) Proj(beta_hat, y_e)
    alpha_hat[k+1] = alpha_hat[k] + h gamma_v Delta_v / sqrt(Delta_v^2 + z_e^2) Proj(alpha_hat, z_e)

All functions are pure and ``register_jitable`` (plain numpy code uncompiled, compiled when called
from a numba kernel).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba.extending import register_jitable

from ...errors import ConfigError

__all__ = [
    "Alos3dGuidanceParams",
    "WaypointPath",
    "check_waypoints",
    "segment_end",
    "path_angles",
    "path_errors",
    "alos_projection",
    "alos_adaptation",
    "alos3d_guidance",
]

CONTINUATION_DISTANCE_M = 1.0e10
"""After the last waypoint the path continues along the last bearing, at the last depth, to a point
this far away (the same convention as MSS ``ALOS3D.m``)."""


class Alos3dGuidanceParams(NamedTuple):
    """Guidance parameters (SI, rad) in the order numba sees them; built by name from the TOML."""

    lookahead_horizontal_m: float  # Delta_h
    lookahead_vertical_m: float  # Delta_v
    adaptation_gain_horizontal: float  # gamma_h [1/(m s)]
    adaptation_gain_vertical: float  # gamma_v
    estimate_limit_rad: float  # M_theta: |alpha_hat|, |beta_hat| kept near <= M_theta
    projection_margin_rad: float  # epsilon: projection band M_theta .. M_theta + epsilon
    switch_radius_m: float  # R_switch: next waypoint becomes active inside this sphere


class WaypointPath(NamedTuple):
    """Waypoints as an (n, 3) float64 array of NED positions [m]; ``check_waypoints`` validates it."""

    points: np.ndarray


def check_waypoints(points: np.ndarray, switch_radius_m: float) -> WaypointPath:
    """Validate a waypoint array (n >= 2 rows of finite NED positions, legs longer than R_switch)."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 2:
        raise ConfigError(f"waypoints must be a list of at least 2 [x, y, z] triples, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ConfigError("waypoints must be finite numbers")
    if not (math.isfinite(switch_radius_m) and switch_radius_m > 0.0):
        raise ConfigError(f"switch_radius_m must be a finite number > 0, got {switch_radius_m!r}")
    legs = np.sqrt(np.sum(np.diff(p, axis=0) ** 2, axis=1))
    if np.any(np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1])) == 0.0):
        raise ConfigError("consecutive waypoints must differ horizontally (the azimuth of a vertical leg is undefined)")
    if np.min(legs) <= switch_radius_m:
        raise ConfigError(
            f"every leg must be longer than switch_radius_m = {switch_radius_m} m; the shortest is {np.min(legs):.3g} m"
        )
    p = np.ascontiguousarray(p)
    p.flags.writeable = False
    return WaypointPath(points=p)


@register_jitable
def segment_end(points: np.ndarray, k: int) -> tuple[float, float, float]:
    """End point of the active segment starting at waypoint ``k`` (0-based).

    The next waypoint if there is one; after the last waypoint the last leg's bearing is extended by
    ``CONTINUATION_DISTANCE_M`` at the last waypoint's depth.
    """
    n = points.shape[0]
    if k < n - 1:
        return points[k + 1, 0], points[k + 1, 1], points[k + 1, 2]
    bearing = math.atan2(points[n - 1, 1] - points[n - 2, 1], points[n - 1, 0] - points[n - 2, 0])
    return (
        points[n - 1, 0] + CONTINUATION_DISTANCE_M * math.cos(bearing),
        points[n - 1, 1] + CONTINUATION_DISTANCE_M * math.sin(bearing),
        points[n - 1, 2],
    )


@register_jitable
def path_angles(xk: float, yk: float, zk: float, xn: float, yn: float, zn: float) -> tuple[float, float]:
    """Azimuth ``pi_h`` and elevation ``pi_v`` [rad] of the segment from (xk, yk, zk) to (xn, yn, zn).

    Fossen & Aguiar (2024): ``pi_h = atan2(dy, dx)``, ``pi_v = atan2(-dz, sqrt(dx^2 + dy^2))``
    (NED: positive elevation climbs).
    """
    dx, dy, dz = xn - xk, yn - yk, zn - zk
    return math.atan2(dy, dx), math.atan2(-dz, math.sqrt(dx * dx + dy * dy))


@register_jitable
def path_errors(
    x: float, y: float, z: float, xk: float, yk: float, zk: float, pi_h: float, pi_v: float
) -> tuple[float, float, float]:
    """Along-, cross- and vertical-track errors ``(x_e, y_e, z_e) = Ry(pi_v)^T Rz(pi_h)^T (p - p_k)`` [m].

    Fossen & Aguiar (2024), path-tangential frame (rotation pi_h about z, then pi_v about
    the new y axis).
    """
    dx, dy, dz = x - xk, y - yk, z - zk
    ch, sh = math.cos(pi_h), math.sin(pi_h)
    cv, sv = math.cos(pi_v), math.sin(pi_v)
    a = ch * dx + sh * dy  # along-track in the horizontal plane
    y_e = -sh * dx + ch * dy
    return cv * a - sv * dz, y_e, sv * a + cv * dz


@register_jitable
def alos_projection(estimate: float, tau: float, limit: float, margin: float) -> float:
    """Smooth parameter projection ``Proj(theta_hat, tau)`` keeping ``|theta_hat| <= limit + margin``.

    ``tau`` unchanged unless ``|theta_hat| > limit`` and ``theta_hat tau > 0``; then scaled by
    ``1 - c`` with ``c = min(1, (theta_hat^2 - M^2) / (M_hat^2 - M^2))``, ``M_hat = M + margin``
    (the standard smooth projection of Krstic, Kanellakopoulos & Kokotovic 1995, Appendix E, as the
    projection of the ALOS adaptive law; the paper's own statement was not checked here).
    MSS ``ALOS3D.m`` writes the numerator as
    ``M_hat^2 - M^2`` so its c is always 1 (a hard stop); the two differ only for
    ``limit < |theta_hat| < limit + margin`` (docs/baselines.md).
    """
    if abs(estimate) > limit and estimate * tau > 0.0:
        m_hat = limit + margin
        c = min(1.0, (estimate * estimate - limit * limit) / (m_hat * m_hat - limit * limit))
        return (1.0 - c) * tau
    return tau


@register_jitable
def alos_adaptation(
    estimate: float, error: float, gain: float, lookahead: float, limit: float, margin: float, h: float
) -> float:
    """One forward-Euler step of the crab-angle adaptation (Fossen & Aguiar 2024, adaptive law).

    ``estimate + h gain Delta / sqrt(Delta^2 + e^2) Proj(estimate, e)``.
    """
    scale = lookahead / math.sqrt(lookahead * lookahead + error * error)
    return estimate + h * gain * scale * alos_projection(estimate, error, limit, margin)


@register_jitable
def alos3d_guidance(
    x: float,
    y: float,
    z: float,
    points: np.ndarray,
    k: int,
    alpha_hat: float,
    beta_hat: float,
    p: Alos3dGuidanceParams,
    h: float,
) -> tuple[float, float, float, float, int, float, float]:
    """One step of 3-D ALOS guidance with waypoint switching.

    Errors and path angles use the segment active at entry; the guidance laws of
    Fossen & Aguiar (2024) use them with the estimates at entry (``alpha_hat``, ``beta_hat`` are the
    vertical and horizontal crab-angle estimates reported for this step).  The next waypoint
    becomes active when the vehicle is within ``switch_radius_m`` of it.

    Returns
    -------
    psi_ref, theta_ref : commanded heading and pitch [rad]
    y_e, z_e : cross- and vertical-track errors of the segment active at entry [m]
    k_next : active waypoint index (0-based) for the next step
    alpha_next, beta_next : estimates for the next step [rad]
    """
    xk, yk, zk = points[k, 0], points[k, 1], points[k, 2]
    xn, yn, zn = segment_end(points, k)
    pi_h, pi_v = path_angles(xk, yk, zk, xn, yn, zn)
    _, y_e, z_e = path_errors(x, y, z, xk, yk, zk, pi_h, pi_v)
    d = math.sqrt((xn - x) ** 2 + (yn - y) ** 2 + (zn - z) ** 2)
    k_next = k + 1 if (d < p.switch_radius_m and k < points.shape[0] - 1) else k
    psi_ref = pi_h - beta_hat - math.atan(y_e / p.lookahead_horizontal_m)
    theta_ref = pi_v + alpha_hat + math.atan(z_e / p.lookahead_vertical_m)
    alpha_next = alos_adaptation(
        alpha_hat,
        z_e,
        p.adaptation_gain_vertical,
        p.lookahead_vertical_m,
        p.estimate_limit_rad,
        p.projection_margin_rad,
        h,
    )
    beta_next = alos_adaptation(
        beta_hat,
        y_e,
        p.adaptation_gain_horizontal,
        p.lookahead_horizontal_m,
        p.estimate_limit_rad,
        p.projection_margin_rad,
        h,
    )
    return psi_ref, theta_ref, y_e, z_e, k_next, alpha_next, beta_next
