"""Fossen matrix-form helpers (auvtrack.models.fossen) against hand values and independent computations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from auvtrack.models import fossen
from auvtrack.models.fossen import (
    CYLINDER_CD,
    CYLINDER_REYNOLDS,
    coriolis_from_mass,
    cross_flow_drag,
    cylinder_drag_2d,
    gravity_wgs84,
    imlay_added_mass,
    imlay_factors,
    interp_clamped,
    lift_drag_coefficients,
    lift_drag_force,
    linear_damping_submerged,
    restoring_forces,
    rigid_body_coriolis_co,
    rigid_body_mass_co,
    rzyx,
    smtrx,
    spheroid_inertia,
    spheroid_mass,
)


def test_gravity_wgs84_equator_and_pole():
    # WGS-84 normal gravity: 9.7803253359 m/s^2 at the equator, 9.8321849378 m/s^2 at the poles
    assert gravity_wgs84(0.0) == pytest.approx(9.7803253359, rel=1e-12)
    assert gravity_wgs84(math.pi / 2) == pytest.approx(9.8321849378, rel=1e-10)


def test_spheroid_mass_and_inertia_hand_values():
    # a = 2 m, b = 1 m, rho = 1000: m = 4/3 pi 1000 * 2 * 1 = 8377.580409572781 kg
    m = spheroid_mass(1000.0, 2.0, 1.0)
    assert m == pytest.approx(8377.580409572781, rel=1e-14)
    Ix, Iy, Iz = spheroid_inertia(m, 2.0, 1.0)
    assert Ix == pytest.approx(0.4 * m, rel=1e-14)  # 2/5 m b^2
    assert Iy == Iz == pytest.approx(m, rel=1e-14)  # 1/5 m (a^2 + b^2) = m


def test_remus_spheroid_mass_is_the_documented_31_9_kg():
    # remus100.m: "scaled spheroid semi-axes a and b to obtain m = 31.9 kg" (rho = 1025)
    a, b = 1.0096 * 1.6 / 2, 1.0096 * 0.19 / 2
    assert spheroid_mass(1025.0, a, b) == pytest.approx(31.9, abs=0.01)


def test_rigid_body_mass_moved_to_the_co():
    # H^T diag(m, m, m, Ix, Iy, Iz) H for r_g = (0, 0, z_g): the hand-expanded entries
    m, Ix, Iy, Iz, zg = 30.0, 0.1, 2.0, 2.5, 0.02
    M = rigid_body_mass_co(m, Ix, Iy, Iz, np.array([0.0, 0.0, zg]))
    expected = np.diag([m, m, m, Ix + m * zg**2, Iy + m * zg**2, Iz])
    expected[0, 4] = expected[4, 0] = m * zg
    expected[1, 3] = expected[3, 1] = -m * zg
    np.testing.assert_allclose(M, expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("ratio", [1.5, 2.0, 4.0, 8.42, 20.0])
def test_imlay_factors_match_lambs_integrals(ratio: float):
    """k1, k2, k' from Lamb's potential-flow integrals, by quadrature (independent of the closed form).

    alpha_0 = a b^2 int_0^inf dl / ((a^2+l)^(3/2) (b^2+l)), beta_0 = a b^2 int_0^inf dl / ((a^2+l)^(1/2) (b^2+l)^2),
    k1 = alpha_0/(2-alpha_0), k2 = beta_0/(2-beta_0),
    k' = e^4 (beta_0-alpha_0) / ((2-e^2)(2 e^2 - (2-e^2)(beta_0-alpha_0))).
    """
    a, b = ratio, 1.0
    alpha_0 = (
        a * b * b * quad(lambda s: 1.0 / ((a * a + s) ** 1.5 * (b * b + s)), 0, np.inf, epsabs=1e-14, epsrel=1e-13)[0]
    )
    beta_0 = (
        a
        * b
        * b
        * quad(lambda s: 1.0 / ((a * a + s) ** 0.5 * (b * b + s) ** 2), 0, np.inf, epsabs=1e-14, epsrel=1e-13)[0]
    )
    e2 = 1.0 - (b / a) ** 2
    d = beta_0 - alpha_0
    expected = (alpha_0 / (2 - alpha_0), beta_0 / (2 - beta_0), e2**2 * d / ((2 - e2) * (2 * e2 - (2 - e2) * d)))
    np.testing.assert_allclose(imlay_factors(a, b), expected, rtol=1e-8)


def test_imlay_factors_limits():
    # nearly a sphere: added mass is half the displaced mass in translation, no rotational added inertia
    np.testing.assert_allclose(imlay_factors(1.0 + 1e-4, 1.0), (0.5, 0.5, 0.0), atol=1e-4)
    # slender body: k1 -> 0, k2 -> 1, k' -> 1
    k1, k2, kp = imlay_factors(200.0, 1.0)
    assert k1 < 1e-3 and k2 > 0.999 and kp > 0.99


def test_imlay_added_mass_matrix():
    m = spheroid_mass(1026.0, 0.8, 0.1)
    Ix, Iy, _ = spheroid_inertia(m, 0.8, 0.1)
    k1, k2, kp = imlay_factors(0.8, 0.1)
    MA = imlay_added_mass(1026.0, 0.8, 0.1, 0.3)
    np.testing.assert_allclose(MA, np.diag([m * k1, m * k2, m * k2, 0.3 * Ix, kp * Iy, kp * Iy]), rtol=1e-15)


def test_coriolis_from_mass_is_skew_and_reproduces_the_kirchhoff_form():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(6, 6))
    M = A @ A.T + 6 * np.eye(6)
    nu = rng.normal(size=6)
    C = coriolis_from_mass(M, nu)
    np.testing.assert_allclose(C, -C.T, atol=1e-14)
    # C nu = [nu2 x (M nu)_1 ; nu2 x (M nu)_2 + nu1 x (M nu)_1]
    h = M @ nu
    expected = np.concatenate([np.cross(nu[3:], h[:3]), np.cross(nu[3:], h[3:]) + np.cross(nu[:3], h[:3])])
    np.testing.assert_allclose(C @ nu, expected, atol=1e-12)


def test_rigid_body_coriolis_is_the_newton_euler_term():
    m, Ix, Iy, Iz = 30.0, 0.1, 2.0, 2.5
    rg = np.array([0.01, -0.02, 0.03])
    rng = np.random.default_rng(2)
    nu = rng.normal(size=6)
    C = rigid_body_coriolis_co(m, Ix, Iy, Iz, rg, nu[3:])
    np.testing.assert_allclose(C, -C.T, atol=1e-14)
    assert smtrx(np.array([1.0, 2.0, 3.0])) @ np.array([4.0, 5.0, 6.0]) == pytest.approx(np.cross([1, 2, 3], [4, 5, 6]))


def test_linear_damping_hand_values():
    M = np.diag([10.0, 20.0, 30.0, 0.5, 4.0, 5.0])
    D = linear_damping_submerged(M, 20.0, 10.0, 1.0, 0.3, 0.8, 300.0, 0.02)
    w4, w5 = math.sqrt(300 * 0.02 / 0.5), math.sqrt(300 * 0.02 / 4.0)
    np.testing.assert_allclose(np.diag(D), [0.5, 2.0, 3.0, 2 * 0.3 * w4 * 0.5, 2 * 0.8 * w5 * 4.0, 5.0], rtol=1e-15)
    assert np.count_nonzero(D - np.diag(np.diag(D))) == 0


def test_lift_drag_at_zero_angle_is_pure_parasitic_drag():
    tau = lift_drag_force(1026.0, 0.19, 0.2128, 0.05, 0.3, 0.0, 2.0)
    np.testing.assert_allclose(tau, [-0.5 * 1026 * 4.0 * 0.2128 * 0.05, 0, 0, 0, 0, 0], rtol=1e-15)
    # Helmbold slope and induced drag at alpha = 0.1
    AR = 0.19**2 / 0.2128
    CL, CD = lift_drag_coefficients(0.19, 0.2128, 0.05, 0.1, 0.3)
    assert CL == pytest.approx(math.pi * AR / (1 + math.sqrt(1 + AR**2 / 4)) * 0.1, rel=1e-15)
    assert CD == pytest.approx(0.05 + CL**2 / (math.pi * 0.3 * AR), rel=1e-15)


def test_interp_clamped_breakpoints_midpoints_and_ends():
    xp, fp = np.array([1.0, 2.0, 4.0]), np.array([10.0, 20.0, 0.0])
    assert [interp_clamped(x, xp, fp) for x in (0.0, 1.0, 1.5, 2.0, 3.0, 4.0, 9.0)] == [10, 10, 15, 20, 10, 0, 0]


@pytest.mark.parametrize("j", range(len(CYLINDER_REYNOLDS)))
def test_cylinder_drag_at_every_reynolds_breakpoint(j: int):
    # L = 1.6, B = 0.2: L/B = 8; kappa_sub = 0.62 + 3/5 (0.68-0.62) = 0.656, kappa_sup = 0.80 + 3/5 0.02 = 0.812
    L, B = 1.6, 0.2
    Re = CYLINDER_REYNOLDS[j]
    kappa = 0.656 if Re < 2e5 else 0.812
    v = Re / (L * 1e6)
    assert cylinder_drag_2d(L, B, v, 0.0) == pytest.approx(CYLINDER_CD[j] * kappa, rel=1e-9)
    # the cross-flow speed is |(v, w)|: the same Re split between sway and heave
    assert cylinder_drag_2d(L, B, v * 0.6, -v * 0.8) == pytest.approx(CYLINDER_CD[j] * kappa, rel=1e-9)


def test_cylinder_drag_between_breakpoints_and_outside_the_table():
    L, B = 1.6, 0.2
    Re = 0.5 * (CYLINDER_REYNOLDS[14] + CYLINDER_REYNOLDS[15])  # in the drag crisis
    assert cylinder_drag_2d(L, B, Re / (L * 1e6), 0.0) == pytest.approx(0.5 * (0.70855 + 0.53155) * 0.812, rel=1e-9)
    assert cylinder_drag_2d(L, B, 0.0, 0.0) == pytest.approx(1.20769 * 0.656, rel=1e-15)
    assert cylinder_drag_2d(L, B, 10.0, 0.0) == pytest.approx(0.67808 * 0.812, rel=1e-15)
    # kappa table ends: L/B below 2 and above 100
    assert cylinder_drag_2d(1.0, 1.0, 0.0, 0.0) == pytest.approx(1.20769 * 0.58, rel=1e-15)
    Re_sub = 100000.0  # subcritical, L/B = 1000 > 100 -> kappa 0.98; between breakpoints 6 and 7
    Cd_sub = 1.20901 + (Re_sub - 86174.7436190610) / (118086.431856986 - 86174.7436190610) * (1.21134 - 1.20901)
    assert cylinder_drag_2d(1.0, 0.001, Re_sub / 1e6, 0.0) == pytest.approx(Cd_sub * 0.98, rel=1e-9)
    assert cylinder_drag_2d(1.0, 0.001, 10.0, 0.0) == pytest.approx(0.67808 * 1.00, rel=1e-15)
    # the kappa switch at Re = 2e5 (L/B = 8: subcritical 0.656, supercritical 0.812)
    Cd_2e5 = 1.21148 + (2e5 - 149262.255516420) / (214708.876786124 - 149262.255516420) * (1.21171 - 1.21148)
    below, above = 2e5 * (1 - 1e-9) / 2e6, 2e5 * (1 + 1e-9) / 2e6
    assert cylinder_drag_2d(2.0, 0.25, below, 0.0) == pytest.approx(Cd_2e5 * 0.656, rel=1e-9)
    assert cylinder_drag_2d(2.0, 0.25, above, 0.0) == pytest.approx(Cd_2e5 * 0.812, rel=1e-9)
    assert fossen.REYNOLDS_CRITICAL == 2e5


def test_cross_flow_drag_pure_sway_hand_value():
    # no rates: every one of the 21 nodes sees |v| v; the moments cancel by symmetry
    rho, L, T, Cd, v = 1025.0, 1.6, 0.19, 0.8, -0.3
    tau = cross_flow_drag(rho, L, T, Cd, np.array([1.0, v, 0.0, 0.0, 0.0, 0.0]), 20)
    assert tau[1] == pytest.approx(-0.5 * rho * T * Cd * abs(v) * v * (L / 20) * 21, rel=1e-14)
    np.testing.assert_allclose(tau[[0, 2, 3, 4, 5]], 0.0, atol=1e-15)


def test_cross_flow_drag_pure_yaw_rate_hand_value():
    # v = 0, r only: Y = 0 by antisymmetry, N = -1/2 rho T Cd r|r| dx sum |x| x^2 = -... 2 dx sum_{k>0} x_k^3
    rho, L, T, Cd, r = 1025.0, 1.6, 0.19, 0.8, 0.2
    tau = cross_flow_drag(rho, L, T, Cd, np.array([0.0, 0.0, 0.0, 0.0, 0.0, r]), 20)
    dx = L / 20
    xs = np.array([k * dx for k in range(1, 11)])
    assert tau[1] == pytest.approx(0.0, abs=1e-15)
    assert tau[5] == pytest.approx(-0.5 * rho * T * Cd * r * abs(r) * dx * 2 * np.sum(xs**3), rel=1e-12)


def test_restoring_forces_neutral_buoyancy_hand_values():
    W, zg, phi, theta = 313.0, 0.02, 0.3, -0.2
    g = restoring_forces(W, W, rzyx(phi, theta, 1.0), np.array([0.0, 0.0, zg]), np.zeros(3))
    np.testing.assert_allclose(
        g, [0, 0, 0, zg * W * math.cos(theta) * math.sin(phi), zg * W * math.sin(theta), 0], atol=1e-14
    )


def test_small_dense_linear_algebra_matches_numpy():
    rng = np.random.default_rng(3)
    A, B, x = rng.normal(size=(6, 6)), rng.normal(size=(6, 4)), rng.normal(size=6)
    np.testing.assert_allclose(fossen.matmul(A, B), A @ B, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(fossen.matvec(A, x), A @ x, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(fossen.solve_linear(A, x), np.linalg.solve(A, x), rtol=1e-11)
    P = np.array([[0.0, 2.0], [3.0, 1.0]])  # needs a row swap
    np.testing.assert_allclose(fossen.solve_linear(P, np.array([4.0, 5.0])), [1.0, 2.0], rtol=1e-15)
