"""The run guards, one set for every simulation path (closed loop, open loop, batch, adaptive).

A run stops at the first sample where one of these holds, checked in this order, and its status
names the guard and the message the time:

``nonfinite``
    the state (or the control) is not finite;
``diverged``
    closed loop only: the position error exceeds ``divergence_m``;
``singular_attitude``
    ``|theta|`` is within ``pitch_margin_rad`` of 90 deg (the Euler kinematics J2 of eq. (5) are singular);
``surge_too_low``
    the surge speed ``u`` is below the floor: closed loop, the control laws (13)-(15) divide by ``u^2``
    (``min_surge_m_s``, default 0.05 m/s); open loop, model (6) has ``u^2`` drag and lift terms that hold
    only for forward motion (``OPEN_LOOP_MIN_SURGE_M_S`` = 0).

The compiled loop kernels (``_kernels/loop.py``, ``loop_full.py``) apply the closed-loop checks in the
same order; ``first_violation`` is the vectorised form used for open-loop and adaptive runs.

>>> import numpy as np
>>> x = np.zeros((3, 12)); x[:, 0] = [1.0, 0.5, -0.1]
>>> first_violation(x, pitch_margin_rad=0.01, min_surge_m_s=0.0)
(2, <Status.SURGE_TOO_LOW: 'surge_too_low'>)
"""

from __future__ import annotations

import math

import numpy as np

from .result import Status

__all__ = ["OPEN_LOOP_MIN_SURGE_M_S", "first_violation", "open_loop_message"]

OPEN_LOOP_MIN_SURGE_M_S = 0.0
"""Open-loop surge floor [m/s]: model (6)'s ``u^2`` terms describe forward motion only (u >= 0)."""


def first_violation(x: np.ndarray, *, pitch_margin_rad: float, min_surge_m_s: float) -> tuple[int, Status]:
    """First row of the states ``x (N, >=12)`` that trips a guard, and which; ``(N - 1, OK)`` when none.

    Open-loop form (no reference, so no divergence check): non-finite, singular attitude, surge floor.
    """
    x = np.asarray(x)
    bad_finite = ~np.all(np.isfinite(x[:, :12]), axis=1)
    with np.errstate(invalid="ignore"):
        bad_pitch = np.abs(x[:, 10]) > math.pi / 2 - pitch_margin_rad
        bad_surge = x[:, 0] < min_surge_m_s
    anyb = bad_finite | bad_pitch | bad_surge
    if not anyb.any():
        return len(x) - 1, Status.OK
    k = int(np.argmax(anyb))
    if bad_finite[k]:
        return k, Status.NONFINITE
    if bad_pitch[k]:
        return k, Status.SINGULAR_ATTITUDE
    return k, Status.SURGE_TOO_LOW


def open_loop_message(status: Status, t: float, x: np.ndarray, *, pitch_margin_rad: float, min_surge_m_s: float) -> str:
    """What an open-loop guard saw, and when."""
    if status is Status.OK:
        return ""
    if status is Status.SINGULAR_ATTITUDE:
        return (
            f"|theta| = {math.degrees(abs(x[10])):.2f} deg came within "
            f"{math.degrees(pitch_margin_rad):.2f} deg of 90 deg at t = {t:.3f} s (Euler kinematics singular)"
        )
    if status is Status.SURGE_TOO_LOW:
        return (
            f"surge speed u = {x[0]:.4g} m/s at t = {t:.3f} s is below {min_surge_m_s:.3g} m/s, "
            "outside model (6) (its u^2 drag and lift terms hold for forward motion only)"
        )
    return f"the state became non-finite at t = {t:.3f} s; the run stops there"
