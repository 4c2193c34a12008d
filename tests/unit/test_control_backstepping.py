"""Backstepping law (Sec. III): kernel vs numpy twin, exact alpha-dots, surge guard, cancellations."""

import math

import numpy as np
import pytest

from auvtrack.control.backstepping import (
    BacksteppingController,
    alpha_dots,
    backstepping_law,
    controller_model_rates,
    variant_code,
    virtual_controls,
)
from auvtrack.control.gains import gains_record, load_gains
from auvtrack.control.kernels import backstepping_kernel as backstepping_control
from auvtrack.errors import ConfigError, ControlError
from auvtrack.models.paper import paper_params, paper_rhs
from auvtrack.vehicles import load_environment, load_vehicle

CP = paper_params(load_vehicle(), load_environment())
G = gains_record(load_gains())
U0 = 1.431


def random_case(rng, scale=1.0):
    """A random state near a helix-like reference, a random reference and reference derivative."""
    ref = np.array([U0, -0.045, 4e-4, 4e-3, -1e-4, 0.0196, 70.0, 3.0, 9.0, -6.7e-3, -0.211, 1.6])
    ref = ref + scale * rng.normal(0, 1, 12) * np.array([0.05, 0.02, 0.02, 0.01, 0.01, 0.01, 1, 1, 1, 0.05, 0.05, 0.2])
    x = ref + scale * rng.normal(0, 1, 12) * np.array(
        [0.1, 0.05, 0.05, 0.02, 0.02, 0.02, 0.5, 0.5, 0.5, 0.05, 0.05, 0.05]
    )
    ref_dot = rng.normal(0, 1, 12) * np.array([0.01, 0.01, 0.01, 1e-3, 1e-3, 1e-3, 1.4, 1.4, 0.3, 1e-3, 1e-3, 0.02])
    return x, ref, ref_dot


@pytest.mark.parametrize("variant", [0, 1])
def test_kernel_matches_numpy_twin(variant):
    rng = np.random.default_rng(4)
    out = np.empty(4)
    for _ in range(50):
        x, ref, rd = random_case(rng)
        V3 = backstepping_control(x, ref, rd, CP, G, variant, out)
        tau, V3n = backstepping_law(x, ref, rd, CP, G, variant)
        np.testing.assert_allclose(out, tau, rtol=1e-12, atol=1e-12 * max(1.0, abs(tau[0])))
        assert V3 == pytest.approx(V3n, rel=1e-12, abs=1e-14)


@pytest.mark.parametrize("variant", [0, 1])
def test_alpha_dots_exact_vs_central_differences(variant):
    """Complex-step alpha-dots equal central finite differences along the same rates (rel 1e-6)."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        x, ref, rd = random_case(rng)
        u_dot = rng.normal(0, 0.05)
        ad = alpha_dots(x, ref, rd, CP, G, variant, u_dot=u_dot)
        xd = controller_model_rates(x, CP)
        xd[0] = u_dot
        h = 1e-6
        hi = virtual_controls(x + h * xd, ref + h * rd, CP, G, variant)
        lo = virtual_controls(x - h * xd, ref - h * rd, CP, G, variant)
        for key in ("alpha_u", "alpha_v", "alpha_w", "alpha_p", "alpha_q", "alpha_r"):
            fd = (hi[key] - lo[key]) / (2 * h)
            assert ad[key] == pytest.approx(fd, rel=1e-6, abs=1e-10), key


def test_alpha_u_independent_of_surge_rate_and_q_r_rates():
    """alpha_u does not depend on u, v, w: its derivative ignores u_dot (so tau_u can use it)."""
    rng = np.random.default_rng(2)
    x, ref, rd = random_case(rng)
    a0 = alpha_dots(x, ref, rd, CP, G, 0, u_dot=0.0)
    a1 = alpha_dots(x, ref, rd, CP, G, 0, u_dot=3.0)
    assert a0["alpha_u"] == a1["alpha_u"]
    assert a0["alpha_q"] != a1["alpha_q"]


def test_exact_parameters_realise_partial_linearisation():
    """With the controller's model equal to the plant, (13)-(15) give u_dot = tau_u, q_dot = tau_q,
    r_dot = tau_r (16a, e, f): check against model (6) itself via V3 decrease sign on a trim."""
    x = np.zeros(12)
    x[0] = U0
    ref = x.copy()
    rd = np.zeros(12)
    rd[6] = U0
    out = np.empty(4)
    V3 = backstepping_control(x, ref, rd, CP, G, 0, out)
    assert V3 == 0.0
    # on a straight-line trim: T cancels the drag, fins are zero
    assert out[0] == pytest.approx(-CP[8] * U0**2, rel=1e-14)
    np.testing.assert_allclose(out[1:], 0.0, atol=1e-15)
    xd = paper_rhs(0.0, x, out, CP)
    np.testing.assert_allclose(xd, rd, atol=1e-12)


def test_surge_rate_equals_tau_u_with_exact_model():
    """(13) cancels (6a): the plant's u_dot equals tau_u of (28) when parameters match."""
    rng = np.random.default_rng(5)
    from auvtrack.control.backstepping import virtual_controls as vcf

    for _ in range(5):
        x, ref, rd = random_case(rng)
        tau, _ = backstepping_law(x, ref, rd, CP, G, 0)
        xd = paper_rhs(0.0, x, tau, CP)
        # recompute tau_u from (28)
        vc = vcf(x, ref, CP, G, 0)
        ad = alpha_dots(x, ref, rd, CP, G, 0)
        from auvtrack.models.kinematics import J1

        b1 = (J1(x[9:12]).T @ vc["eta1e"])[0]
        a_p = CP.r4_Kp / (CP.Ix - CP.r5_Kpdot)
        tau_u = rd[0] - 3 * vc["z_u"] - vc["z_u"] ** 3 + ad["alpha_u"] - b1 - vc["z_p"] * a_p * vc["nu_e"][3]
        assert xd[0] == pytest.approx(tau_u, rel=1e-10, abs=1e-12)


def test_surge_below_threshold_gives_nan_and_control_error():
    x = np.zeros(12)
    x[0] = 0.1
    ref = x.copy()
    ref[0] = U0
    out = np.zeros(4)
    assert math.isnan(backstepping_control(x, ref, np.zeros(12), CP, G, 0, out))
    assert np.all(np.isnan(out))
    tau, V3 = backstepping_law(x, ref, np.zeros(12), CP, G, 0)
    assert np.all(np.isnan(tau)) and math.isnan(V3)
    ctrl = BacksteppingController()
    with pytest.raises(ControlError, match="surge speed u = 0.1 m/s is below min_surge_m_s = 0.2"):
        ctrl.control(0.0, x, ref, np.zeros(12))
    x[0] = 0.0
    with pytest.raises(ControlError):
        ctrl.control(0.0, x, ref, np.zeros(12), backend="numpy")


def test_pitch_near_ninety_gives_control_error():
    x = np.zeros(12)
    x[0] = U0
    x[10] = math.radians(87.0)
    with pytest.raises(ControlError, match="J2"):
        BacksteppingController().control(0.0, x, x, np.zeros(12))


def test_variants_and_bad_names():
    assert variant_code("printed") == 0 and variant_code("corrected") == 1 and variant_code(1) == 1
    with pytest.raises(ConfigError, match="unknown controller variant 'tuned'"):
        variant_code("tuned")
    with pytest.raises(ConfigError):
        BacksteppingController().control(
            0, np.r_[U0, np.zeros(11)], np.r_[U0, np.zeros(11)], np.zeros(12), backend="jax"
        )


def test_variants_differ_only_in_the_48_cross_term():
    """corrected = printed with + a_v u z_v in (48): delta_r differs by 2 a_v u z_v (Iz - r5 Nrdot)/(r3 u^2 Ndr)."""
    rng = np.random.default_rng(8)
    x, ref, rd = random_case(rng)
    t0, _ = backstepping_law(x, ref, rd, CP, G, 0)
    t1, _ = backstepping_law(x, ref, rd, CP, G, 1)
    vc = virtual_controls(x, ref, CP, G, 0)
    a_v = (CP[11] - CP[0]) / (CP[0] - CP[10])
    expected = 2 * a_v * x[0] * vc["z_v"] * (CP[3] - CP[27]) / (x[0] ** 2 * CP[31])
    assert t1[1] - t0[1] == pytest.approx(expected, rel=1e-9)
    np.testing.assert_array_equal(t0[[0, 2, 3]], t1[[0, 2, 3]])


def test_alpha_r2_sign_is_printed_33():
    """(33): alpha_r2 = -c_r a_v u z_v with a_v = (r3 Yr - m)/(m - r3 Yvdot) ~ -0.337."""
    a_v = (CP[11] - CP[0]) / (CP[0] - CP[10])
    assert a_v == pytest.approx(-0.3374, abs=1e-3)
    x = np.zeros(12)
    x[0] = U0
    x[1] = 0.01
    ref = x.copy()
    ref[1] = 0.0
    vc = virtual_controls(x, ref, CP, G, 0)
    assert vc["alpha_r2"] == pytest.approx(-0.05 * a_v * U0 * 0.01, rel=1e-12)
