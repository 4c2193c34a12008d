"""The unit-quaternion integration scheme of MSS SIMremus100.m (its default kinematics option).

Per step (MSS ``SIMremus100.m``, commit 736a3d1, ``KinematicsFlag = 2``): forward Euler for the BODY
velocities, backward Euler for the NED position with the updated linear velocity and the old
attitude, and the exact quaternion update ``q+ = expm(T_w(omega+) h) q`` with the updated angular
velocity, then normalisation.  ``T_w(w) = 1/2 [[0, -w^T], [w, -S(w)]]`` satisfies
``T_w^2 = -(|w|/2)^2 I``, so ``expm(T_w h) = cos(a) I + sin(a)/a T_w h`` with ``a = |w| h / 2``
(Fossen 2021, Sec. 2.2.2, quaternion kinematics; the closed form replaces MATLAB's ``expm``).

Jitable counterparts of ``auvtrack.models.kinematics.rotation_from_quaternion`` and
``euler_from_quaternion`` (which are numpy-only and raise on bad input).
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

__all__ = ["quaternion_from_euler_mss", "euler_from_quaternion_jit", "rotate_by_quaternion", "quaternion_exp_step"]


@register_jitable
def quaternion_from_euler_mss(phi: float, theta: float, psi: float, q: np.ndarray) -> None:
    """Write the unit quaternion [eta, eps1, eps2, eps3] of Rzyx(phi, theta, psi) into ``q`` (MSS euler2q)."""
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    q[0] = cy * cp * cr + sy * sp * sr
    q[1] = cy * cp * sr - sy * sp * cr
    q[2] = sy * cp * sr + cy * sp * cr
    q[3] = sy * cp * cr - cy * sp * sr


@register_jitable
def _rotation(q: np.ndarray) -> np.ndarray:
    e0, e1, e2, e3 = q[0], q[1], q[2], q[3]
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = 1 - 2 * (e2 * e2 + e3 * e3), 2 * (e1 * e2 - e3 * e0), 2 * (e1 * e3 + e2 * e0)
    R[1, 0], R[1, 1], R[1, 2] = 2 * (e1 * e2 + e3 * e0), 1 - 2 * (e1 * e1 + e3 * e3), 2 * (e2 * e3 - e1 * e0)
    R[2, 0], R[2, 1], R[2, 2] = 2 * (e1 * e3 - e2 * e0), 2 * (e2 * e3 + e1 * e0), 1 - 2 * (e1 * e1 + e2 * e2)
    return R


@register_jitable
def euler_from_quaternion_jit(q: np.ndarray) -> tuple[float, float, float]:
    """(phi, theta, psi) [rad] of a unit quaternion, zyx convention (MSS q2euler)."""
    R = _rotation(q)
    s = min(1.0, max(-1.0, R[2, 0]))
    return math.atan2(R[2, 1], R[2, 2]), -math.asin(s), math.atan2(R[1, 0], R[0, 0])


@register_jitable
def rotate_by_quaternion(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R(q) v: BODY vector ``v`` (3,) expressed in NED."""
    R = _rotation(q)
    out = np.empty(3)
    for i in range(3):
        out[i] = R[i, 0] * v[0] + R[i, 1] * v[1] + R[i, 2] * v[2]
    return out


@register_jitable
def quaternion_exp_step(q: np.ndarray, w: np.ndarray, h: float) -> np.ndarray:
    """``expm(T_w(w) h) q``, normalised (exact discretisation of q_dot = T_w(w) q for constant w)."""
    wn = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    a = 0.5 * wn * h
    c = math.cos(a)
    s = 0.5 * h * (math.sin(a) / a if a > 1e-12 else 1.0)
    e0, e1, e2, e3 = q[0], q[1], q[2], q[3]
    out = np.empty(4)
    # T_w(w) q = 1/2 [-w.eps, eta w - w x eps]
    out[0] = c * e0 + s * (-w[0] * e1 - w[1] * e2 - w[2] * e3)
    out[1] = c * e1 + s * (w[0] * e0 - (w[1] * e3 - w[2] * e2))
    out[2] = c * e2 + s * (w[1] * e0 - (w[2] * e1 - w[0] * e3))
    out[3] = c * e3 + s * (w[2] * e0 - (w[0] * e2 - w[1] * e1))
    n = math.sqrt(out[0] ** 2 + out[1] ** 2 + out[2] ** 2 + out[3] ** 2)
    return out / n
