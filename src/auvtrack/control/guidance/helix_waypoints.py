"""A helix as the waypoint polyline ``alos3d`` follows, and the distance to the true helix.

ALOS guidance (:mod:`.alos3d`) follows straight legs between waypoints; a helix (``planning.Helix``:
``x = x_c + a cos(phi0 + sigma w t)``, ``y = y_c + a sin(phi0 + sigma w t)``, ``z = z_c + zdot t``) has none.
The rule (fixed before any run was measured, docs/baselines.md): waypoints at equal steps ``dphi`` of
the helix angle ``phi = w t``, starting at the helix's point at t = 0, with ``dphi`` the smallest step
whose 3-D chord is ``2 R_switch``::

    chord(dphi)^2 = (2 a sin(dphi / 2))^2 + (c dphi)^2 = (2 R_switch)^2,   c = zdot / w [m/rad].

Legs of 2 R_switch are the shortest at which the vehicle, entering one waypoint's switching sphere
(radius R_switch), is never already inside the next one's (which would skip a waypoint); among those
legs they have the smallest chord error (sagitta ``a (1 - cos(dphi / 2))``).  A helix that needs more
than ``MAX_STEP_RAD`` (a quarter turn) per leg is refused: its polyline would no longer describe it.

Pure functions, SI and radians.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from scipy.optimize import brentq

from ...errors import ConfigError

__all__ = ["HelixPolyline", "MAX_STEP_RAD", "helix_polyline", "helix_points", "helix_distance"]

MAX_STEP_RAD = 0.5 * math.pi
"""Largest helix-angle step per leg (a quarter turn)."""


class HelixPolyline(NamedTuple):
    """Waypoints (n, 3) [m] and the rule's numbers."""

    points: np.ndarray
    step_rad: float  # dphi
    leg_m: float  # 3-D chord = 2 R_switch
    sagitta_m: float  # horizontal chord error a (1 - cos(dphi / 2))


def _geometry(curve: Any) -> tuple[float, float, float, float, np.ndarray]:
    """(a, sigma w, c = zdot / w, phi0, centre) of a ``planning.Helix`` (duck-typed: its ``kernel()`` fields)."""
    k = curve.kernel()
    a, w, zdot, phi0 = float(k[0]), float(k[1]), float(k[2]), float(k[3])
    return a, w, zdot / abs(w), phi0, np.array([float(k[4]), float(k[5]), float(k[6])])


def helix_points(curve: Any, phi: np.ndarray) -> np.ndarray:
    """(N, 3) points of the helix at the angles ``phi = |w| t`` (N,) [rad] (the curve's own parametrisation)."""
    a, w, c, phi0, centre = _geometry(curve)
    s = math.copysign(1.0, w)
    ang = phi0 + s * np.asarray(phi, dtype=float)
    return np.column_stack([centre[0] + a * np.cos(ang), centre[1] + a * np.sin(ang), centre[2] + c * np.asarray(phi)])


def helix_polyline(curve: Any, switch_radius_m: float, duration_s: float) -> HelixPolyline:
    """The waypoints of the module rule covering the helix from t = 0 to ``duration_s`` (one leg beyond).

    Raises
    ------
    ConfigError
        The helix is too tight for the switching radius (a leg of 2 R_switch needs more than a quarter turn).
    """
    a, w, c, _, _ = _geometry(curve)
    leg = 2.0 * switch_radius_m

    def chord_excess(dphi: float) -> float:
        return math.hypot(2.0 * a * math.sin(0.5 * dphi), c * dphi) - leg

    if chord_excess(MAX_STEP_RAD) < 0.0:
        raise ConfigError(
            f"alos3d: the helix (radius {a:g} m, {c * 2 * math.pi:g} m per turn) is too tight for waypoint legs of "
            f"2 x switch_radius_m = {leg:g} m (more than a quarter turn per leg); use a larger radius or a smaller "
            "switch_radius_m"
        )
    dphi = float(brentq(chord_excess, 1e-12, MAX_STEP_RAD, xtol=1e-14, rtol=1e-15))
    n_legs = int(math.ceil(abs(w) * duration_s / dphi)) + 1
    pts = np.ascontiguousarray(helix_points(curve, dphi * np.arange(n_legs + 1)))
    return HelixPolyline(points=pts, step_rad=dphi, leg_m=leg, sagitta_m=a * (1.0 - math.cos(0.5 * dphi)))


def helix_distance(curve: Any, positions: np.ndarray, iterations: int = 12) -> np.ndarray:
    """Distance [m] from each of the (N, 3) ``positions`` to the (infinitely extended) helix.

    For each point: the helix angles whose horizontal direction is the point's, on the three turns
    nearest its depth, each refined by Newton's method on d/dphi |h(phi) - p|^2 / 2 = 0; the smallest
    distance wins.  A horizontal circle (zdot = 0) is the closed form sqrt((rho - a)^2 + (z - z_c)^2).
    """
    p = np.atleast_2d(np.asarray(positions, dtype=float))
    a, w, c, phi0, centre = _geometry(curve)
    dx, dy, dz = p[:, 0] - centre[0], p[:, 1] - centre[1], p[:, 2] - centre[2]
    if c == 0.0:
        return np.asarray(np.hypot(np.hypot(dx, dy) - a, dz))
    s = math.copysign(1.0, w)
    base = s * (np.arctan2(dy, dx) - phi0)
    k0 = np.round((dz / c - base) / (2.0 * math.pi))
    best = np.full(p.shape[0], np.inf)
    for dk in (-1.0, 0.0, 1.0):
        phi = base + 2.0 * math.pi * (k0 + dk)
        for _ in range(iterations):
            ang = phi0 + s * phi
            ex, ey, ez = a * np.cos(ang) - dx, a * np.sin(ang) - dy, c * phi - dz
            hx, hy = -s * a * np.sin(ang), s * a * np.cos(ang)  # h'(phi); h'' = (-a cos, -a sin, 0)
            g = hx * ex + hy * ey + c * ez
            gp = a * a + c * c - a * (np.cos(ang) * ex + np.sin(ang) * ey)
            phi = phi - g / np.where(gp > 0.0, gp, a * a + c * c)
        ang = phi0 + s * phi
        d = np.sqrt((a * np.cos(ang) - dx) ** 2 + (a * np.sin(ang) - dy) ** 2 + (c * phi - dz) ** 2)
        best = np.minimum(best, d)
    return best
