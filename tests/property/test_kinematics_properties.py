"""Rotation properties on seeded random angles (hypothesis): J1 orthonormal with det 1 (eq. (3)),
J2 J2^-1 = I (eq. (5)), quaternion <-> Euler round trips, angle wrapping."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from auvtrack.models import kinematics as K
from auvtrack.models.kinematics import wrap_angle

angle = st.floats(-math.pi, math.pi, allow_nan=False)
pitch = st.floats(-1.45, 1.45, allow_nan=False)  # |theta| < 83 deg (margin 5 deg = 1.4835 rad)

SETTINGS = settings(max_examples=200, deadline=None, derandomize=True)


@SETTINGS
@given(angle, pitch, angle)
def test_J1_is_a_rotation(phi, theta, psi):
    R = K.J1((phi, theta, psi))
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
    assert abs(np.linalg.det(R) - 1.0) < 1e-14


@SETTINGS
@given(angle, pitch, angle)
def test_J1_is_Rz_Ry_Rx(phi, theta, psi):
    cz, sz, cy, sy, cx, sx = (
        math.cos(psi),
        math.sin(psi),
        math.cos(theta),
        math.sin(theta),
        math.cos(phi),
        math.sin(phi),
    )
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    np.testing.assert_allclose(K.J1((phi, theta, psi)), Rz @ Ry @ Rx, atol=1e-14)


@SETTINGS
@given(angle, pitch, angle)
def test_J2_times_inverse_is_identity(phi, theta, psi):
    eta2 = (phi, theta, psi)
    np.testing.assert_allclose(K.J2(eta2) @ K.J2_inverse(eta2), np.eye(3), atol=1e-11)


@SETTINGS
@given(angle, pitch, angle)
def test_J2_matches_finite_difference_of_rotation(phi, theta, psi):
    """Cross-check: S(omega) = R^T R_dot with eta2_dot = J2 omega."""
    eta2 = np.array([phi, theta, psi])
    omega = np.array([0.3, -0.2, 0.1])
    h = 1e-6
    eta_dot = K.J2(eta2) @ omega
    Rdot = (K.J1(eta2 + h * eta_dot) - K.J1(eta2 - h * eta_dot)) / (2 * h)
    S = K.J1(eta2).T @ Rdot
    np.testing.assert_allclose([S[2, 1], S[0, 2], S[1, 0]], omega, atol=1e-7)


@SETTINGS
@given(angle, pitch, angle)
def test_quaternion_euler_round_trip(phi, theta, psi):
    q = K.quaternion_from_euler((phi, theta, psi))
    assert abs(np.linalg.norm(q) - 1) < 1e-14
    np.testing.assert_allclose(K.rotation_from_quaternion(q), K.J1((phi, theta, psi)), atol=1e-13)
    back = K.euler_from_quaternion(q)
    np.testing.assert_allclose(wrap_angle(back - np.array([phi, theta, psi])), 0.0, atol=1e-9)


@SETTINGS
@given(angle, pitch, angle)
def test_quaternion_rates_agree_with_euler_rates(phi, theta, psi):
    eta2 = np.array([phi, theta, psi])
    omega = np.array([0.05, 0.2, -0.1])
    q = K.quaternion_from_euler(eta2)
    h = 1e-6
    qa = K.quaternion_from_euler(eta2 + h * K.J2(eta2) @ omega)
    qb = K.quaternion_from_euler(eta2 - h * K.J2(eta2) @ omega)
    if np.dot(qa, q) < 0:
        qa = -qa
    if np.dot(qb, q) < 0:
        qb = -qb
    np.testing.assert_allclose((qa - qb) / (2 * h), K.quaternion_rates(q, omega), atol=1e-7)


def test_quaternion_integration_stays_normalised():
    """Euler-integrated q drifts off |q| = 1 without feedback and stays on it with the gain."""
    omega = np.array([0.5, -0.3, 0.8])
    q_plain = K.quaternion_from_euler((0.1, 0.2, 0.3))
    q_fb = q_plain.copy()
    for _ in range(20000):
        q_plain = q_plain + 0.01 * K.quaternion_rates(q_plain, omega)
        q_fb = q_fb + 0.01 * K.quaternion_rates(q_fb, omega, gain=10.0)
    # forward Euler inflates |q| by (1 + dt^2 |w|^2 / 4) per step: ~28 % after 20000 steps;
    # the feedback holds it at dt |w|^2 / (4 gain) ~ 2.5e-4
    assert abs(np.linalg.norm(q_plain) - 1) > 0.1
    assert abs(np.linalg.norm(q_fb) - 1) < 5e-4


@SETTINGS
@given(st.floats(-1e3, 1e3, allow_nan=False))
def test_wrap_angle_range_and_equivalence(a):
    w = float(wrap_angle(a))
    assert -math.pi <= w < math.pi
    assert abs(math.sin(w) - math.sin(a)) < 1e-9 and abs(math.cos(w) - math.cos(a)) < 1e-9
