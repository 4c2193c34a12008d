"""Rigid-body kinematics: Euler angles (zyx) and unit quaternions.

NED world frame, body frame forward-starboard-down.  The paper's text says "xyz",
but its J1 in eq. (3) is Fossen's usual zyx (roll-pitch-yaw) rotation, used here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..errors import ControlError

__all__ = [
    "DEFAULT_PITCH_MARGIN_RAD",
    "J1",
    "J1_apply",
    "J1_rows",
    "J1_trig",
    "J2",
    "J2_apply",
    "J2_apply_trig",
    "J2_inverse",
    "J2_inverse_apply",
    "J2_inverse_apply_trig",
    "wrap_angle",
    "check_pitch",
    "euler_rates",
    "quaternion_from_euler",
    "euler_from_quaternion",
    "rotation_from_quaternion",
    "quaternion_rates",
    "normalize_quaternion",
    "skew",
]

DEFAULT_PITCH_MARGIN_RAD = math.radians(5.0)
"""Default closest approach of |theta| to 90 deg before J2 is declared singular."""


def skew(a: Any) -> np.ndarray:
    """Cross-product matrix S(a), S(a) b = a x b."""
    a = np.asarray(a, dtype=float)
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


_TWO_PI = 2.0 * math.pi


@register_jitable(inline="always")
def wrap_angle(a: Any) -> Any:
    """Angle wrapped to [-pi, pi): ``a - 2 pi n`` with n = floor((Re a + pi) / 2 pi).

    The one angle wrap of auvtrack.  Generic: float, complex (the integer n is chosen on the real
    part, so complex-step derivatives pass through unchanged) and numpy arrays; compiled when
    called from a numba kernel.  Returns ``a`` itself (bit for bit) when -pi <= a < pi.
    """
    return a - _TWO_PI * np.floor((np.real(a) + math.pi) / _TWO_PI)


@register_jitable(inline="always")
def J1_trig(cf: Any, sf: Any, ct: Any, st: Any, cp: Any, sp: Any) -> Any:
    """Body-to-NED rotation J1(eta2) = Rzyx(phi, theta, psi), eq. (3), from the angles' cosines and sines.

    The one source of eq. (3), as a tuple of three rows; generic in float, complex and numpy-array
    entries and compiled into the numba kernels (no allocation there).  eta1_dot = J1 nu1, eq. (2).
    ``cf, sf = cos, sin(phi)``, ``ct, st`` of theta, ``cp, sp`` of psi.
    """
    return (
        (cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st),
        (sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf),
        (-st, ct * sf, ct * cf),
    )


@register_jitable(inline="always")
def J1_apply(R: Any, u: Any, v: Any, w: Any) -> Any:
    """eta1_dot = J1 nu1, eq. (2), with ``R`` the rows of ``J1_trig()``: a tuple (x_dot, y_dot, z_dot)."""
    (R00, R01, R02), (R10, R11, R12), (R20, R21, R22) = R
    return R00 * u + R01 * v + R02 * w, R10 * u + R11 * v + R12 * w, R20 * u + R21 * v + R22 * w


@register_jitable(inline="always")
def J1_rows(phi: Any, theta: Any, psi: Any) -> Any:
    """J1(eta2) of eq. (3) as a tuple of rows (``J1_trig()`` of the angles)."""
    return J1_trig(np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi))


@register_jitable(inline="always")
def J2_apply_trig(cf: Any, sf: Any, ct: Any, st: Any, p: Any, q: Any, r: Any) -> Any:
    """eta2_dot = J2(eta2) nu2, eqs. (4), (5): the one source of J2, as (phi_dot, theta_dot, psi_dot).

    Written in the factored form (sin phi q + cos phi r) tan theta of eq. (5), from the cosines and
    sines of phi and theta; generic like ``J1_trig()``.  Singular at cos(theta) = 0 (no check: see
    ``J2()``).  The matrix J2 is this map applied to the unit vectors.
    """
    sq_cr = sf * q + cf * r
    return p + sq_cr * st / ct, cf * q - sf * r, sq_cr / ct


@register_jitable(inline="always")
def J2_apply(phi: Any, theta: Any, p: Any, q: Any, r: Any) -> Any:
    """eta2_dot = J2(eta2) nu2 (``J2_apply_trig()`` of the angles)."""
    return J2_apply_trig(np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), p, q, r)


@register_jitable(inline="always")
def J2_inverse_apply_trig(cf: Any, sf: Any, ct: Any, st: Any, a: Any, b: Any, c: Any) -> Any:
    """nu2 = J2^-1(eta2) eta2_dot for eta2_dot = (a, b, c), inverse of eq. (5) (used in (18)); a tuple."""
    return a - st * c, cf * b + ct * sf * c, -sf * b + ct * cf * c


@register_jitable(inline="always")
def J2_inverse_apply(phi: Any, theta: Any, a: Any, b: Any, c: Any) -> Any:
    """nu2 = J2^-1(eta2) eta2_dot (``J2_inverse_apply_trig()`` of the angles)."""
    return J2_inverse_apply_trig(np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), a, b, c)


def _matrix_of(apply: Any, phi: Any, theta: Any) -> np.ndarray:
    cols = [apply(phi, theta, *e) for e in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))]
    return np.array(cols).T


def J1(eta2: Any) -> np.ndarray:
    """Body-to-NED rotation J1(eta2) = Rzyx(phi, theta, psi), eq. (3), as a (3, 3) array.

    Parameters
    ----------
    eta2 : (3,) array [rad]
        Euler angles (phi, theta, psi).

    Returns
    -------
    (3, 3) ndarray, eta1_dot = J1 nu1 (eq. (2)); see ``J1_rows()``.
    """
    return np.array(J1_rows(eta2[0], eta2[1], eta2[2]))


def check_pitch(theta: float, margin_rad: float = DEFAULT_PITCH_MARGIN_RAD) -> None:
    """Raise ``ControlError`` when |theta| is within ``margin_rad`` of 90 deg (J2 singular)."""
    if not math.isfinite(theta) or math.pi / 2 - abs(theta) < margin_rad:
        raise ControlError(
            f"pitch theta = {math.degrees(theta):.3f} deg is within {math.degrees(margin_rad):.3g} deg of +/-90 deg, "
            "where the Euler-angle kinematics J2 (eq. (5)) are singular; keep |theta| smaller or use quaternions"
        )


def J2(eta2: Any, margin_rad: float = DEFAULT_PITCH_MARGIN_RAD) -> np.ndarray:
    """Euler-angle rate matrix J2(eta2), eq. (5), as a (3, 3) array: eta2_dot = J2 nu2 (eq. (4)).

    Raises ``ControlError`` near theta = +/-90 deg (see ``check_pitch()``).
    """
    check_pitch(float(np.real(eta2[1])), margin_rad)
    return _matrix_of(J2_apply, eta2[0], eta2[1])


def J2_inverse(eta2: Any, margin_rad: float = DEFAULT_PITCH_MARGIN_RAD) -> np.ndarray:
    """Inverse of J2 (eq. (5)) as a (3, 3) array: nu2 = J2^-1 eta2_dot.  Used in (18)."""
    check_pitch(float(np.real(eta2[1])), margin_rad)
    return _matrix_of(J2_inverse_apply, eta2[0], eta2[1])


def euler_rates(eta2: Any, nu2: Any, margin_rad: float = DEFAULT_PITCH_MARGIN_RAD) -> np.ndarray:
    """eta2_dot = J2(eta2) nu2, eq. (4), with the pitch check of ``J2()``."""
    check_pitch(float(np.real(eta2[1])), margin_rad)
    return np.array(J2_apply(eta2[0], eta2[1], nu2[0], nu2[1], nu2[2]))


def quaternion_from_euler(eta2: Any) -> np.ndarray:
    """Unit quaternion q = [eta, eps1, eps2, eps3] (scalar first) of Rzyx(phi, theta, psi)."""
    phi, theta, psi = eta2
    cf, sf = math.cos(phi / 2), math.sin(phi / 2)
    ct, st = math.cos(theta / 2), math.sin(theta / 2)
    cp, sp = math.cos(psi / 2), math.sin(psi / 2)
    q = np.array(
        [
            cf * ct * cp + sf * st * sp,
            sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp,
            cf * ct * sp - sf * st * cp,
        ]
    )
    return q if q[0] >= 0 else -q


def rotation_from_quaternion(q: Any) -> np.ndarray:
    """Rotation matrix R(q) (body to NED) of a unit quaternion [eta, eps1, eps2, eps3]."""
    q = normalize_quaternion(q)
    e0, e1, e2, e3 = q
    return np.array(
        [
            [1 - 2 * (e2 * e2 + e3 * e3), 2 * (e1 * e2 - e3 * e0), 2 * (e1 * e3 + e2 * e0)],
            [2 * (e1 * e2 + e3 * e0), 1 - 2 * (e1 * e1 + e3 * e3), 2 * (e2 * e3 - e1 * e0)],
            [2 * (e1 * e3 - e2 * e0), 2 * (e2 * e3 + e1 * e0), 1 - 2 * (e1 * e1 + e2 * e2)],
        ]
    )


def euler_from_quaternion(q: Any) -> np.ndarray:
    """Euler angles (phi, theta, psi) [rad] of a unit quaternion (zyx convention)."""
    R = rotation_from_quaternion(q)
    phi = math.atan2(R[2, 1], R[2, 2])
    theta = -math.asin(max(-1.0, min(1.0, R[2, 0])))
    psi = math.atan2(R[1, 0], R[0, 0])
    return np.array([phi, theta, psi])


def normalize_quaternion(q: Any) -> np.ndarray:
    """Return q / |q|; raise ``ValueError`` for a zero or non-finite quaternion."""
    q = np.asarray(q, dtype=float)
    n = float(np.linalg.norm(q))
    if not math.isfinite(n) or n < 1e-12:
        raise ValueError(f"quaternion {q!r} cannot be normalised")
    out: np.ndarray = q / n
    return out


def quaternion_rates(q: Any, nu2: Any, *, gain: float = 0.0) -> np.ndarray:
    """Unit-quaternion kinematics q_dot = T_q(q) nu2 (Fossen 2011, eq. (2.61)).

    With ``gain > 0`` the term ``gain/2 (1 - q.q) q`` is added, which keeps |q| = 1
    under numerical integration (Fossen's normalisation feedback).  No singularity.
    """
    q = np.asarray(q, dtype=float)
    e0, e1, e2, e3 = q
    T = 0.5 * np.array(
        [
            [-e1, -e2, -e3],
            [e0, -e3, e2],
            [e3, e0, -e1],
            [-e2, e1, e0],
        ]
    )
    qd = T @ np.asarray(nu2, dtype=float)
    if gain:
        qd = qd + 0.5 * gain * (1.0 - q @ q) * q
    out: np.ndarray = qd
    return out
