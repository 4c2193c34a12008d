"""REMUS 100 model (auvtrack.models.remus100): compiled = uncompiled, saturation, propeller, errors, RK4 run."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from auvtrack.errors import ConfigError, ControlError
from auvtrack.models.fossen import gravity_wgs84
from auvtrack.models.remus100 import (
    remus100_dynamics,
    remus100_dynamics_njit,
    remus100_generalized_force,
    remus100_mass_matrices,
    remus100_params,
    remus100_propeller,
    remus100_rhs_batch,
)
from auvtrack.vehicles.fossen_matrix import load_fossen_matrix_vehicle

P = remus100_params(load_fossen_matrix_vehicle())


def _samples(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    lo = np.array([0.2, -0.5, -0.5, -1, -1, -1, -100, -100, 0, -1.2, -1.2, -math.pi])
    X = lo + rng.random((n, 12)) * (-2 * lo + np.array([2.8, 0, 0, 0, 0, 0, 0, 0, 100, 0, 0, 0]))
    X[:, 0] = 0.2 + 2.8 * rng.random(n)
    UI = np.column_stack([rng.uniform(-0.6, 0.6, n), rng.uniform(-0.6, 0.6, n), rng.uniform(-2000, 2000, n)])
    CUR = np.column_stack([rng.uniform(0, 1, n), rng.uniform(-math.pi, math.pi, n), rng.uniform(-0.2, 0.2, n)])
    return X, UI, CUR


def test_compiled_equals_uncompiled():
    X, UI, CUR = _samples(300, 7)
    for k in range(len(X)):
        a, Ua = remus100_dynamics(X[k], UI[k], P, *CUR[k])
        b, Ub = remus100_dynamics(X[k], UI[k], P, *CUR[k], compiled=True)
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * max(1.0, float(np.max(np.abs(a)))))
        assert Ub == pytest.approx(Ua, rel=1e-15)


def test_batch_equals_single_calls():
    X, UI, CUR = _samples(50, 8)
    XD, U = np.empty((50, 12)), np.empty(50)
    remus100_rhs_batch(X, UI, P, CUR[:, 0].copy(), CUR[:, 1].copy(), CUR[:, 2].copy(), XD, U)
    for k in range(50):
        xd, u = remus100_dynamics_njit(X[k], UI[k], P, CUR[k, 0], CUR[k, 1], CUR[k, 2])
        np.testing.assert_array_equal(XD[k], xd)
        assert U[k] == u


def test_generalized_force_is_what_the_mass_matrix_accelerates():
    X, UI, CUR = _samples(40, 9)
    MRB, MA = remus100_mass_matrices(P)
    for k in range(40):
        xdot, _ = remus100_dynamics(X[k], UI[k], P, *CUR[k])
        F = remus100_generalized_force(X[k], UI[k], P, *CUR[k], MRB, MA)
        Vc, beta, psi, r = CUR[k, 0], CUR[k, 1], X[k, 11], X[k, 5]
        nu_c_dot = np.array([r * Vc * math.sin(beta - psi), -r * Vc * math.cos(beta - psi), 0, 0, 0, 0])
        np.testing.assert_allclose((MRB + MA) @ (xdot[:6] - nu_c_dot), F, rtol=1e-11, atol=1e-11 * np.max(np.abs(F)))


def test_without_dissipation_the_remaining_forces_conserve_energy():
    """Power balance of the assembled model once drag, damping, thrust and fins are switched off.

    What remains is lift (normal to the flow), Coriolis (skew) and the restoring forces, which derive
    from V = W z_g (1 - cos(phi) cos(theta)): nu . F = -dV/dt, with dV/dt from the model's own
    Euler-angle rates.
    """
    lossless = P._replace(
        rho_cross_flow=0.0,
        hull_drag_coefficient=0.0,
        oswald_efficiency=1e300,
        time_constant_surge=1e300,
        time_constant_sway=1e300,
        time_constant_yaw=1e300,
        damping_ratio_roll=0.0,
        damping_ratio_pitch=0.0,
    )
    MRB, MA = remus100_mass_matrices(lossless)
    W = MRB[0, 0] * gravity_wgs84(lossless.latitude_rad)
    X, _, _ = _samples(60, 10)
    for x in X:
        F = remus100_generalized_force(x, np.zeros(3), lossless, 0.0, 0.0, 0.0, MRB, MA)
        xdot, _ = remus100_dynamics(x, np.zeros(3), lossless)
        phi, theta = x[9], x[10]
        dV = W * lossless.z_g * (math.sin(phi) * math.cos(theta) * xdot[9] + math.cos(phi) * math.sin(theta) * xdot[10])
        assert x[:6] @ F == pytest.approx(-dV, abs=1e-11 * (1 + np.max(np.abs(F))))
        assert abs(dV) > 1e-6 or abs(x[9]) + abs(x[10]) < 1e-3  # not vacuous


def test_commands_saturate_at_20_deg_and_1525_rpm():
    x = np.array([1.5, 0.05, -0.02, 0.01, -0.02, 0.03, 0, 0, 10, 0.1, -0.1, 0.5])
    lim = math.radians(20.0)
    beyond, _ = remus100_dynamics(x, [0.6, -0.9, 2500.0], P, 0.3, 1.0, 0.05)
    at, _ = remus100_dynamics(x, [lim, -lim, 1525.0], P, 0.3, 1.0, 0.05)
    inside, _ = remus100_dynamics(x, [0.9 * lim, -lim, 1525.0], P, 0.3, 1.0, 0.05)
    np.testing.assert_array_equal(beyond, at)
    assert not np.array_equal(inside, at)
    reverse, _ = remus100_dynamics(x, [0.0, 0.0, -3000.0], P)
    reverse_at, _ = remus100_dynamics(x, [0.0, 0.0, -1525.0], P)
    np.testing.assert_array_equal(reverse, reverse_at)


def test_propeller_branches():
    rho, D = P.rho, P.prop_diameter
    # braking: bollard coefficients only, whatever the speed; zero at n = 0
    X, K = remus100_propeller(-10.0, 2.0, P)
    assert X == pytest.approx(-rho * D**4 * P.KT_0 * 100.0, rel=1e-15)
    assert K == pytest.approx(-rho * D**5 * P.KQ_0 * 100.0, rel=1e-15)
    assert remus100_propeller(0.0, 2.0, P) == (0.0, 0.0)
    # forward: KT falls linearly with Ja = Va/(n D) and reaches KT_max at Ja_max
    n = 1525.0 / 60.0
    U_max = P.advance_ratio_max * n * D / P.advance_speed_ratio
    X, K = remus100_propeller(n, U_max, P)
    assert X == pytest.approx(rho * D**4 * P.KT_max * n * n, rel=1e-12)
    assert K == pytest.approx(rho * D**5 * P.KQ_max * n * n, rel=1e-12)
    assert remus100_propeller(n, 0.0, P)[0] == pytest.approx(rho * D**4 * P.KT_0 * n * n, rel=1e-15)


def test_current_enters_as_relative_velocity():
    """A vehicle drifting with a uniform current feels no hydrodynamic force but the restoring ones."""
    Vc, beta, w_c, psi = 0.4, 0.7, 0.0, 0.2
    x = np.zeros(12)
    x[11] = psi
    x[0], x[1] = Vc * math.cos(beta - psi), Vc * math.sin(beta - psi)
    xdot, U = remus100_dynamics(x, [0.0, 0.0, 0.0], P, Vc, beta, w_c)
    # nu_r = 0: nu_dot = nu_c_dot = [r v_c, -r u_c, 0, ...] = 0 at r = 0, and the vehicle moves with the water
    np.testing.assert_allclose(xdot[:6], 0.0, atol=1e-14)
    np.testing.assert_allclose(xdot[6:8], [Vc * math.cos(beta), Vc * math.sin(beta)], rtol=1e-14)
    assert U == pytest.approx(Vc, rel=1e-14)


def test_bad_inputs_raise_typed_errors():
    x = np.array([1.5, 0, 0, 0, 0, 0, 0, 0, 10, 0, 0, 0])
    with pytest.raises(ConfigError, match=r"x must have shape \(12,\)"):
        remus100_dynamics(x[:11], [0, 0, 1000], P)
    with pytest.raises(ConfigError, match="ui must be finite"):
        remus100_dynamics(x, [0, math.nan, 1000], P)
    with pytest.raises(ConfigError, match="current"):
        remus100_dynamics(x, [0, 0, 1000], P, Vc=math.inf)
    backwards = x.copy()
    backwards[0] = -0.5  # u + v^2 < 0: MSS's U_g = sqrt(u + v^2) is undefined
    for compiled in (False, True):
        with pytest.raises(ControlError, match=r"u \+ v\^2 >= 0"):
            remus100_dynamics(backwards, [0, 0, 1000], P, compiled=compiled)


def _rk4(x: np.ndarray, ui: np.ndarray, dt: float, n: int) -> np.ndarray:
    def f(y: np.ndarray) -> np.ndarray:
        return remus100_dynamics_njit(y, ui, P, 0.0, 0.0, 0.0)[0]

    for _ in range(n):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def test_open_loop_full_throttle_reaches_the_force_balance_speed():
    """RK4 at 1525 rpm, fins at zero, from 1 m/s: the steady state equals the hand-written balances.

    Straight and level (v = w = p = q = r = 0) the C terms vanish, and remus100.m reduces to
    surge:  (1 - t) X_prop(n, u) = (M11/T1) exp(-3 sqrt(u)) u + 1/2 rho u^2 S CD_0,
    roll:   K_prop(n, u)/10 = z_g W sin(phi)   (the propeller torque heels the vehicle).
    """
    ui = np.array([0.0, 0.0, 1525.0])
    x = np.zeros(12)
    x[0] = 1.0
    x = _rk4(x, ui, 0.05, 4000)  # 200 s
    xdot = remus100_dynamics(x, ui, P)[0]
    assert np.max(np.abs(xdot[:6])) < 1e-8  # steady

    MRB, MA = remus100_mass_matrices(P)
    M11 = MRB[0, 0] + MA[0, 0]
    n, D, rho = 1525.0 / 60.0, 0.14, 1026.0
    b = 1.0096 * 0.19 / 2
    S = 0.7 * 1.6 * 0.19
    CD_0 = 0.42 * math.pi * b * b / S

    def thrust(u: float) -> float:
        return rho * D**4 * (0.4566 * n * n + (0.1798 - 0.4566) / 0.6632 * (0.944 * u / D) * n)

    def surge(u: float) -> float:
        return (1 - 0.1) * thrust(u) - M11 / 20.0 * math.exp(-3 * math.sqrt(u)) * u - 0.5 * rho * u * u * S * CD_0

    u_star = brentq(surge, 1.0, 4.0, xtol=1e-14)
    assert x[0] == pytest.approx(u_star, abs=1e-7)
    assert u_star == pytest.approx(2.5, rel=0.03)  # remus100.m: "maximum speed of 2.5 m/s at 1525 rpm"

    K = rho * D**5 * (0.0700 * n * n + (0.0312 - 0.0700) / 0.6632 * (0.944 * u_star / D) * n)
    W = MRB[0, 0] * gravity_wgs84(math.radians(63.446827))
    assert x[9] == pytest.approx(math.asin(K / 10 / (0.02 * W)), abs=1e-7)
    np.testing.assert_allclose(x[[1, 2, 3, 4, 5, 10]], 0.0, atol=1e-7)
