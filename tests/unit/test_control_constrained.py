"""The actuator-aware law ``constrained``: propeller inversion against the plant's own model,
compiled kernel == the same source uncompiled, gains by rule, and bad input."""

import numpy as np
import pytest

from auvtrack.analysis.constrained import current_ned, run_constrained_section_iv
from auvtrack.control.constrained import ConstrainedController, gains_from_rule, load_constrained_rule
from auvtrack.control.constrained_kernel import propeller_thrust, shaft_rpm_for_thrust, shaft_rpm_range
from auvtrack.errors import ConfigError
from auvtrack.models.npsauv import NpsAuvModel, npsauv_mass_matrix, npsauv_rhs, shaft_speed_from_thrust
from auvtrack.vehicles import load_environment, load_vehicle


@pytest.fixture(scope="module")
def controller():
    return ConstrainedController()


def _plant_thrust(n_rpm: float, u: float, model: NpsAuvModel) -> float:
    """Net propulsion force of the *plant* (npsauv_rhs): tau = M nu_dot at a state where only the
    propeller acts in surge (v = w = p = q = r = 0, fins 0, theta = 0), plus the hull drag r2 Cd0 u^2."""
    P = model.params
    x = np.zeros(17)
    x[0] = u
    x[16] = n_rpm
    xd = npsauv_rhs(0.0, x, np.r_[0.0, 0.0, 0.0, 0.0, n_rpm], P)
    tau = npsauv_mass_matrix(model.vehicle, model.environment) @ xd[:6]
    r2 = 0.5 * model.environment.density_kg_m3 * model.vehicle.rigid_body.length_m**2
    return float(tau[0] + r2 * -model.vehicle.hydro["Xuu"] * u * u)


def test_propeller_inversion_round_trip_against_the_plant_model(controller):
    pr = controller.propeller
    model = NpsAuvModel()
    rng = np.random.default_rng(7)
    for _ in range(40):
        u = rng.uniform(0.4, 2.2)
        lo, hi = shaft_rpm_range(u, 0.0, 1e9, pr)  # no rate limit: the whole shaft range
        T_lo, T_hi = propeller_thrust(lo, u, pr), propeller_thrust(hi, u, pr)
        T = rng.uniform(T_lo, T_hi)
        n = shaft_rpm_for_thrust(T, u, pr)
        assert lo - 1e-9 <= n <= hi + 1e-9
        assert propeller_thrust(n, u, pr) == pytest.approx(T, rel=1e-12, abs=1e-9)
        # the plant's own propeller gives that thrust at that shaft speed (independent code path)
        assert _plant_thrust(n, u, model) == pytest.approx(T, rel=1e-9, abs=1e-6)
        # and models.npsauv inverts it to the same shaft speed
        assert shaft_speed_from_thrust(T, u, model.params) == pytest.approx(n, rel=1e-12, abs=1e-9)


def test_shaft_range_keeps_reverse_thrust_inside_the_propeller_domain(controller):
    pr = controller.propeller
    model = NpsAuvModel()
    for u in (0.3, 0.6, 1.0, 1.43):
        lo, hi = shaft_rpm_range(u, 0.0, 1e9, pr)
        assert hi == pr.n_max_rpm and lo >= -pr.n_max_rpm
        x = np.zeros(17)
        x[0] = u
        x[16] = lo
        npsauv_rhs(0.0, x, np.r_[0.0, 0.0, 0.0, 0.0, lo], model.params)  # raises outside the domain
    # at low speed the domain, not the shaft limit, bounds the reverse command
    assert shaft_rpm_range(0.3, 0.0, 1e9, pr)[0] > -pr.n_max_rpm


def test_gains_follow_the_separation_rule(controller):
    g = controller.gains
    rule = load_constrained_rule()
    w_s = 1.0 / load_vehicle("nps-auv-ii-mss").actuators.fin_time_constant_s
    N = rule.separation
    assert g.c_zq1 == g.c_zr1 == g.c_zu1 == pytest.approx(w_s / N)
    assert g.k23 == pytest.approx(w_s / N**2)
    assert g.k_x == g.k_yz == pytest.approx(w_s / N**3)
    assert g.ki_x == pytest.approx(g.k_x**2 / 4.0)  # critically damped PI pair
    assert g.ki_x * g.sigma_max == pytest.approx(rule.integral_velocity_limit_m_s)


def test_kernel_matches_the_same_source_uncompiled():
    a = run_constrained_section_iv(duration=3.0)
    b = run_constrained_section_iv(duration=3.0, backend="numpy")
    xa, xb = a["result"].x, b["result"].x
    assert a["status"] == b["status"] == "ok" and xa.shape == xb.shape == (301, 17)
    assert np.max(np.abs(xa - xb) / np.maximum(1.0, np.abs(xb))) < 1e-12


def test_bad_input_is_a_config_error():
    with pytest.raises(ConfigError, match="stage"):
        ConstrainedController(stage="nonsense")
    with pytest.raises(ConfigError, match="current speed"):
        current_ned(-0.1, 0.0)
    rule = load_constrained_rule()
    with pytest.raises(ConfigError, match="time constant"):
        gains_from_rule(rule, 0.0, 1.8)
    with pytest.raises(ConfigError, match="switches"):
        gains_from_rule(rule, 0.1, 1.8, use_magic=1.0)


def test_current_convention():
    np.testing.assert_allclose(current_ned(0.2, 90.0), [0.0, 0.2, 0.0], atol=1e-15)
    assert load_environment("mss").current_ned_m_s.shape == (3,)
