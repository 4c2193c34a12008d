"""Smallest signed angle, shared by the path-following guidance and autopilots."""

from __future__ import annotations

import math

from numba.extending import register_jitable

__all__ = ["ssa"]


@register_jitable
def ssa(angle: float) -> float:
    """Smallest signed angle, ``mod(angle + pi, 2 pi) - pi`` in [-pi, pi) [rad].

    Fossen (2021), *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.,
    the "smallest signed angle" operator used by the MSS guidance functions (``ssa.m``).
    """
    two_pi = 2.0 * math.pi
    return angle + math.pi - two_pi * math.floor((angle + math.pi) / two_pi) - math.pi
