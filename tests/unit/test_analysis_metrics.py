"""Metrics and claims code (Sec. IV) on signals with known answers."""

import math

import numpy as np
import pytest

from auvtrack.analysis.claims import CLAIM_IDS, compute_claims, signal_settling
from auvtrack.analysis.lyapunov import check_lyapunov_bound
from auvtrack.analysis.metrics import saturation_fraction, settling_time, steady_value


def test_settling_time_of_exponential_is_log_ratio():
    t = np.linspace(0, 50, 50001)
    y = 0.3 * np.exp(-t / 4.0)
    # |y| <= 0.003 from t = 4 ln(100) = 18.42 s
    assert settling_time(t, y, band=0.003) == pytest.approx(4 * math.log(100), abs=1e-3)


def test_settling_time_oscillating_and_never():
    t = np.linspace(0, 10, 10001)
    y = np.where(t < 6.0, np.sin(5 * t), 0.0)
    assert settling_time(t, y, band=0.5) == pytest.approx(6.0, abs=2e-3) or settling_time(t, y, band=0.5) < 6.0
    assert settling_time(t, np.sin(t), band=0.1) == math.inf
    assert settling_time(t, np.zeros_like(t), band=0.1) == 0.0
    assert settling_time(t, np.full_like(t, 2.0), band=0.1, target=None) == 0.0
    with pytest.raises(ValueError):
        settling_time(t, t, band=0.0)


def test_settling_exact_last_excursion():
    t = np.arange(11.0)
    y = np.array([5, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0.0])
    assert settling_time(t, y, band=1.0) == 4.0


def test_saturation_fraction_counts_strictly_beyond_limit():
    lim = math.radians(30)
    c = np.array([0.0, lim, lim + 1e-9, -lim - 1.0, np.nan])
    assert saturation_fraction(c, lim) == pytest.approx(2 / 4)


def test_steady_value_uses_tail():
    t = np.linspace(0, 100, 1001)
    assert steady_value(t, np.where(t > 80, 2.0, 0.0), tail_fraction=0.1) == 2.0


def test_signal_settling_relative_band():
    t = np.linspace(0, 40, 40001)
    y = 1.0 + 2.0 * np.exp(-t)
    # band 2 % of the peak excursion (2.0) = 0.04 -> exp(-t) <= 0.02 -> t = ln 50
    assert signal_settling(t, y, abs_tol=1e-6, target=None) == pytest.approx(math.log(50), abs=2e-3)


def _synthetic_ts(decay=3.0, n=30001, T_end=300.0):
    t = np.linspace(0, T_end, n)
    ts = {"t": t}
    e0 = dict(u=0.1, v=0.01, w=1e-3, p=0, q=0, r=0, x=0.3, y=0.3, z=0.2, phi=0.035, theta=0.035, psi=0.035)
    for k, a in e0.items():
        ts[k + "_ref"] = np.full_like(t, 1.0)
        ts[k] = 1.0 + a * np.exp(-t / decay)
    lim = math.radians(30)
    ts["T"] = np.full_like(t, 115.0)
    ts["delta_s"] = 0.1 + 0.05 * np.exp(-t)
    ts["delta_b"] = -ts["delta_s"]
    ts["delta_s_cmd"] = ts["delta_s"]
    cmd_r = np.where(t < 2.0, 2 * lim, 0.01 + 0.0 * t)
    ts["delta_r_cmd"] = cmd_r
    ts["delta_r"] = np.clip(cmd_r, -lim, lim)
    ts["V3"] = np.exp(-t)
    return ts


def test_claims_on_synthetic_run():
    ts = _synthetic_ts()
    claims = compute_claims(ts, fin_limit_rad=math.radians(30))
    by = {c["id"]: c for c in claims}
    assert tuple(by) == CLAIM_IDS
    for c in claims:
        assert set(c) >= {"claim", "paper", "measured", "holds"}
    # u_e: 0.1 exp(-t/3) <= 2e-3 at t = 3 ln 50 = 11.7 s <= 12 s
    assert by["u_e_10s"]["value"] == pytest.approx(3 * math.log(50), abs=0.02)
    assert by["u_e_10s"]["holds"]
    # x_e: 0.3 exp(-t/3) <= 5 mm at 3 ln 60 = 12.3 s
    assert by["position_errors_15s"]["value"] == pytest.approx(3 * math.log(60), abs=0.02)
    assert by["rudder_limit_then_converges"]["holds"]
    assert by["stern_bow_settle_5s"]["holds"]
    slow = {c["id"]: c for c in compute_claims(_synthetic_ts(decay=10.0), fin_limit_rad=math.radians(30))}
    assert not slow["u_e_10s"]["holds"] and not slow["position_errors_15s"]["holds"]
    failed = compute_claims(ts, fin_limit_rad=math.radians(30), status="diverged")
    assert not any(c["holds"] for c in failed)


def test_lyapunov_bound_check():
    t = np.linspace(0, 100, 10001)
    good = check_lyapunov_bound(t, 4.0 * np.exp(-0.2 * t) + 1e-4)
    assert good.bound_observed and good.xi_estimate == pytest.approx(0.1, rel=0.05)
    bad = check_lyapunov_bound(t, 4.0 * np.exp(0.05 * t))
    assert not bad.bound_observed
    bump = check_lyapunov_bound(t, 4.0 * np.exp(-0.2 * t) + 10.0 * np.exp(-((t - 20) ** 2)))
    assert not bump.bound_observed  # V3 rose above V3(0)
    assert not check_lyapunov_bound(t, np.exp(-t), completed=False).bound_observed


def test_max_fin_cmd_rate_is_the_largest_consecutive_move_per_second():
    from auvtrack.analysis.metrics import max_fin_cmd_rate_deg_s

    h = 0.1
    # rudder ramps at 20 deg/s, stern holds then jumps 2.5 deg in one period (25 deg/s); the first command
    # (-3 deg, far from the fins' zero start) is not a move between commands and does not count
    rudder = np.radians(-3.0 + 20.0 * h * np.arange(6))
    stern = np.radians([-3.0, -3.0, -3.0, -0.5, -0.5, -0.5])
    rate = max_fin_cmd_rate_deg_s(np.column_stack([rudder, stern]), h)
    assert rate == pytest.approx(25.0, rel=1e-12)
    assert max_fin_cmd_rate_deg_s(np.column_stack([rudder, rudder]), h) == pytest.approx(20.0, rel=1e-12)
    assert max_fin_cmd_rate_deg_s(np.radians([[7.0, -7.0]]), h) == 0.0
