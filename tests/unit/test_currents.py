"""Ocean currents (models/currents.py): the grid samples, the Gauss-Markov statistics, the stage
interpolation the kernels integrate, and the body-frame rate against finite differences."""

import math

import numpy as np
import pytest
from numba import njit

from auvtrack.errors import ConfigError
from auvtrack.models.currents import (
    ConstantCurrent,
    GaussMarkovCurrent,
    body_current_rate,
    constant_current_array,
    current_at_stage,
    current_derivative,
    current_ned_from_speed_direction,
    with_current,
)
from auvtrack.models.kinematics import J1
from auvtrack.models.paper import paper_params
from auvtrack.vehicles import load_environment, load_vehicle


def _gm(**kw):
    base = dict(
        speed_m_s=0.2,
        direction_deg=45.0,
        speed_time_constant_s=20.0,
        direction_time_constant_s=50.0,
        speed_noise=0.01,
        direction_noise_deg=2.0,
    )
    base.update(kw)
    return GaussMarkovCurrent(**base)


def test_direction_convention_and_constant_grid():
    c = current_ned_from_speed_direction(0.2, 90.0)  # towards east
    np.testing.assert_allclose(c, [0.0, 0.2, 0.0], atol=1e-16)
    g = ConstantCurrent.from_speed_direction(0.3, 45.0).sample(10, 0.1)
    assert g.shape == (11, 3) and np.all(g == g[0])
    np.testing.assert_allclose(np.hypot(g[0, 0], g[0, 1]), 0.3, rtol=1e-15)


@pytest.mark.parametrize(
    "make",
    [
        lambda: ConstantCurrent((0.0, 9.0, 0.0)),
        lambda: ConstantCurrent((0.0, math.nan, 0.0)),
        lambda: current_ned_from_speed_direction(-0.1, 0.0),
        lambda: _gm(speed_time_constant_s=0.0),
        lambda: _gm(speed_noise=-1.0),
        lambda: _gm(speed_m_s=0.5, speed_max_m_s=0.3),
        lambda: _gm().sample(10, 0.0, np.random.default_rng(0)),
    ],
)
def test_bad_currents_are_config_errors(make):
    with pytest.raises(ConfigError):
        make()


def test_gauss_markov_is_seeded_bounded_and_has_the_stationary_spread():
    gm = _gm(speed_time_constant_s=5.0, direction_time_constant_s=5.0, speed_noise=0.02, speed_max_m_s=5.0)
    a = gm.sample(20_000, 0.1, np.random.default_rng(7))
    b = gm.sample(20_000, 0.1, np.random.default_rng(7))
    assert np.array_equal(a, b) and a.shape == (20_001, 3)
    V, beta = gm.sample_speed_direction(200_000, 0.1, np.random.default_rng(1))
    # stationary std sigma sqrt(T/2) (module docstring), estimated from 4000 time constants: ~2 % error
    np.testing.assert_allclose(np.std(V[1000:]), 0.02 * math.sqrt(5.0 / 2.0), rtol=0.05)
    np.testing.assert_allclose(np.std(beta[1000:]), math.radians(2.0) * math.sqrt(5.0 / 2.0), rtol=0.05)
    # lag-T autocorrelation exp(-1) of a first-order process
    x = V[1000:] - V[1000:].mean()
    lag = 50
    rho = np.dot(x[:-lag], x[lag:]) / np.dot(x, x)
    assert abs(rho - math.exp(-1.0)) < 0.05
    tight = _gm(speed_noise=1.0, speed_min_m_s=0.1, speed_max_m_s=0.3)
    Vt, _ = tight.sample_speed_direction(5000, 0.1, np.random.default_rng(2))
    assert Vt.min() >= 0.1 and Vt.max() <= 0.3 and Vt.min() == 0.1 and Vt.max() == 0.3
    still = _gm(speed_noise=0.0, direction_noise_deg=0.0).sample(100, 0.1, np.random.default_rng(3))
    assert np.all(still == still[0])


def test_stage_current_is_the_straight_line_and_exact_for_constant_rows():
    cur = np.array([[0.1, 0.2, 0.0], [0.3, 0.2, 0.0], [0.3, 0.2, 0.0]])
    dt = 0.5
    v = current_at_stage(cur, 0, 0.25, dt)
    np.testing.assert_allclose(v, (0.2, 0.2, 0.0, 0.4, 0.0, 0.0), rtol=1e-15)
    assert current_at_stage(cur, 1, 0.25, dt) == (0.3, 0.2, 0.0, 0.0, 0.0, 0.0)
    assert current_at_stage(cur[:1], 5, 0.25, dt) == (0.1, 0.2, 0.0, 0.0, 0.0, 0.0)
    compiled = njit(lambda c, k, h, d: current_at_stage(c, k, h, d))
    assert compiled(cur, 0, 0.25, dt) == current_at_stage(cur, 0, 0.25, dt)
    np.testing.assert_allclose(current_derivative(cur, dt), [[0.4, 0, 0], [0, 0, 0], [0, 0, 0]], atol=1e-15)
    assert np.all(current_derivative(cur[:1], dt) == 0.0)
    with pytest.raises(ConfigError):
        constant_current_array([0.0, math.inf, 0.0])


def test_with_current_replaces_the_named_fields_compiled_and_in_python():
    P = paper_params(load_vehicle("nps-auv-ii-paper"), load_environment("paper"))
    Q = with_current(P, 0.1, -0.2, 0.05)
    assert (Q.Vc_x, Q.Vc_y, Q.Vc_z) == (0.1, -0.2, 0.05)
    assert Q._replace(Vc_x=P.Vc_x, Vc_y=P.Vc_y, Vc_z=P.Vc_z) == P
    compiled = njit(lambda p, a, b, c: with_current(p, a, b, c))
    assert tuple(compiled(P, 0.1, -0.2, 0.05)) == tuple(Q)


def test_body_current_rate_plus_transport_term_is_the_derivative_of_the_body_current():
    """nu_c' = J1^T V_c' + nu_c x omega (module docstring) against a central difference of
    J1(eta2(t))^T V_c(t) along a rotating attitude and a time-varying current."""
    omega = np.array([0.05, -0.03, 0.1])  # body rates [rad/s], held

    def eta2(t):  # small-angle attitude path whose Euler rates match omega at t = 0 (checked below)
        return np.array([0.1, -0.2, 0.3]) + t * _euler_rates(np.array([0.1, -0.2, 0.3]), omega)

    def Vc(t):
        return np.array([0.2 + 0.01 * t, -0.1 + 0.02 * t * t, 0.03 * math.sin(t)])

    h = 1e-5
    numeric = (J1(eta2(h)).T @ Vc(h) - J1(eta2(-h)).T @ Vc(-h)) / (2 * h)
    x = np.zeros(12)
    x[9:12] = eta2(0.0)
    x[3:6] = omega
    a = (Vc(h) - Vc(-h)) / (2 * h)
    nu_c = J1(eta2(0.0)).T @ Vc(0.0)
    analytic = np.array(body_current_rate(x, *a)) + np.cross(nu_c, omega)
    np.testing.assert_allclose(analytic, numeric, rtol=1e-7, atol=1e-10)


def _euler_rates(eta2, omega):
    from auvtrack.models.kinematics import euler_rates

    return euler_rates(eta2, omega)
