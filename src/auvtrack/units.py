"""Unit conversions at the interface.  Inside auvtrack everything is SI and radians."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["deg2rad", "rad2deg", "rpm2rad_s", "rad_s2rpm"]


def deg2rad(angle_deg):
    """Degrees to radians (scalar or array)."""
    return np.deg2rad(angle_deg) if isinstance(angle_deg, np.ndarray) else math.radians(angle_deg)


def rad2deg(angle_rad):
    """Radians to degrees (scalar or array)."""
    return np.rad2deg(angle_rad) if isinstance(angle_rad, np.ndarray) else math.degrees(angle_rad)


def rpm2rad_s(speed_rpm):
    """Revolutions per minute to rad/s."""
    return speed_rpm * (2.0 * math.pi / 60.0)


def rad_s2rpm(speed_rad_s):
    """rad/s to revolutions per minute."""
    return speed_rad_s * (60.0 / (2.0 * math.pi))
