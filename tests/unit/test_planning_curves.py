"""Curves and timing laws: exact derivatives vs finite differences, arc length, continuity."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvtrack.errors import ConfigError, PlanningError
from auvtrack.planning import ConstantSpeed, Helix, Sinusoid, SpeedProfile, StraightLine, TimedPath, WaypointSpline

H = 1e-4


def _fd_check(fn, x, order_from=0, rtol=1e-6):
    """Each derivative row k+1 of fn(x) equals the central difference of row k."""
    d = fn(x)
    dp, dm = fn(x + H), fn(x - H)
    for k in range(order_from, d.shape[0] - 1):
        fd = (dp[k] - dm[k]) / (2 * H)
        scale = np.max(np.abs(d[k + 1])) + 1e-12
        np.testing.assert_allclose(fd, d[k + 1], atol=rtol * scale + 1e-9, err_msg=f"derivative {k + 1}")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_helix_and_sinusoid_derivatives(seed):
    rng = np.random.default_rng(seed)
    hx = Helix(
        radius_m=rng.uniform(20, 100),
        angular_rate_rad_s=rng.uniform(0.01, 0.05),
        z_rate_m_s=rng.uniform(-0.3, 0.3),
        start_phase_rad=rng.uniform(-3, 3),
        sense=str(rng.choice(["starboard", "port"])),
        center_m=rng.normal(size=3),
    )
    sn = Sinusoid(
        axial_speed_m_s=rng.uniform(1, 2),
        amplitude_m=rng.uniform(1, 5),
        period_s=rng.uniform(20, 60),
        plane=str(rng.choice(["horizontal", "vertical"])),
        start_m=rng.normal(size=3),
        direction=rng.normal(size=3) * [1, 1, 0.2],
        phase_rad=rng.uniform(-3, 3),
    )
    t = np.linspace(0, 50, 37)
    _fd_check(hx.derivatives, t)
    _fd_check(sn.derivatives, t)


def test_helix_56abc_and_sense():
    t = np.linspace(0, 100, 11)
    d = Helix(radius_m=70, angular_rate_rad_s=0.02, z_rate_m_s=0.3).derivatives(t)
    np.testing.assert_allclose(d[0], np.c_[70 * np.cos(0.02 * t), 70 * np.sin(0.02 * t), 0.3 * t], atol=1e-12)
    port = Helix(radius_m=70, angular_rate_rad_s=0.02, sense="port").derivatives(t)
    assert np.all(np.cross(port[1], port[2])[:, 2] < 0)  # counter-clockwise seen from above (NED)
    assert np.all(np.cross(d[1], d[2])[:, 2] > 0)


def test_sinusoid_normals():
    w = Sinusoid(axial_speed_m_s=1, amplitude_m=2, period_s=10, direction=(1, 1, 0))
    dv = Sinusoid(axial_speed_m_s=1, amplitude_m=2, period_s=10, direction=(1, 0, 0.2), plane="vertical")
    assert w.normal[2] == 0 and abs(w.normal @ w.direction) < 1e-15
    assert dv.normal[2] > 0.9 and abs(dv.normal @ dv.direction) < 1e-15


def _spline(seed):
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.uniform(20, 40, size=6))
    return WaypointSpline(np.c_[x, rng.uniform(-8, 8, 6), rng.uniform(0, 5, 6)])


@pytest.mark.parametrize("seed", [0, 1])
def test_spline_arc_length_and_derivatives(seed):
    sp = _spline(seed)
    s = np.linspace(0.5, sp.length_m - 0.5, 41)
    d = sp.path_derivatives(s)
    np.testing.assert_allclose(np.linalg.norm(d[1], axis=1), 1.0, atol=1e-12)  # unit speed in s
    _fd_check(sp.path_derivatives, s, rtol=1e-5)
    # passes through the waypoints, in order, at increasing arc length
    lam = sp._knots
    s_k = sp._s_knots
    np.testing.assert_allclose(sp.path_derivatives(s_k)[0], sp.waypoints_m, atol=1e-9)
    assert np.all(np.diff(s_k) > np.linalg.norm(np.diff(sp.waypoints_m, axis=0), axis=1) - 1e-9)
    assert lam[-1] > 0
    # zero curvature at both ends (c'' = c''' = 0 there)
    ends = sp.path_derivatives(np.array([0.0, sp.length_m]))
    np.testing.assert_allclose(ends[2], 0.0, atol=1e-12)


def test_spline_is_c3_across_knots():
    sp = _spline(3)
    for sk in sp._s_knots[1:-1]:
        left = sp.path_derivatives(np.array([sk - 1e-7]))
        right = sp.path_derivatives(np.array([sk + 1e-7]))
        np.testing.assert_allclose(left[1:], right[1:], atol=1e-6)


def test_spline_rejects_duplicates_and_bad_shapes():
    with pytest.raises(PlanningError, match="coincide"):
        WaypointSpline([[0, 0, 0], [10, 0, 0], [10, 0, 0], [20, 5, 0]])
    with pytest.raises(ConfigError, match=r"\(K, 3\)"):
        WaypointSpline([[0, 0], [1, 1], [2, 2]])


def test_constant_speed_and_speed_profile():
    cs = ConstantSpeed(speed_m_s=1.5, start_m=2.0)
    np.testing.assert_allclose(cs.arc_length(np.array([0.0, 2.0])), [[2, 5], [1.5, 1.5], [0, 0], [0, 0]])
    sp = SpeedProfile(
        initial_speed_m_s=1.0, change_times_s=(5.0, 30.0), speeds_m_s=(2.0, 1.2), max_acceleration_m_s2=0.1
    )
    t = np.linspace(0, 60, 6001)
    d = sp.arc_length(t)
    assert np.max(np.abs(d[2])) == pytest.approx(0.1, rel=1e-6)  # the bound is reached, not exceeded
    assert d[1][0] == 1.0 and d[1][-1] == pytest.approx(1.2, abs=1e-15)
    tm = np.linspace(0.31, 59.71, 97)  # avoid the ramp ends, where the 4th derivative jumps
    dd, dp, dm = sp.arc_length(tm), sp.arc_length(tm + H), sp.arc_length(tm - H)
    for k in range(3):
        np.testing.assert_allclose((dp[k] - dm[k]) / (2 * H), dd[k + 1], atol=1e-7)
    # continuity of s, speed, acceleration and jerk at the ramp ends (tau = 15/8 * 1 / 0.1 = 18.75 s)
    for te in (5.0, 23.75, 30.0, 30.0 + 15 / 8 * 0.8 / 0.1):
        a, b = sp.arc_length(np.array([te - 1e-9])), sp.arc_length(np.array([te + 1e-9]))
        np.testing.assert_allclose(a, b, atol=1e-6)
    with pytest.raises(ConfigError, match="before the previous change ends"):
        SpeedProfile(initial_speed_m_s=1.0, change_times_s=(5.0, 6.0), speeds_m_s=(2.0, 1.0), max_acceleration_m_s2=0.1)


def test_timed_path_chain_rule_and_end():
    sp = _spline(4)
    tp = TimedPath(
        sp, SpeedProfile(initial_speed_m_s=1.0, change_times_s=(2.0,), speeds_m_s=(1.6,), max_acceleration_m_s2=0.08)
    )
    t = np.linspace(0.2, 40, 53)
    _fd_check(tp.derivatives, t, rtol=1e-5)
    line = TimedPath(StraightLine(direction=(1, 2, 0.3), length_m=10.0), ConstantSpeed(speed_m_s=2.0))
    d = line.derivatives(np.array([1.0]))
    assert np.linalg.norm(d[1]) == pytest.approx(2.0)
    with pytest.raises(PlanningError, match=r"outside the path"):
        line.derivatives(np.array([6.0]))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"radius_m": -1, "angular_rate_rad_s": 0.1}, "radius_m"),
        ({"radius_m": 10, "angular_rate_rad_s": 0.0}, "angular_rate"),
        ({"radius_m": 10, "angular_rate_rad_s": 0.1, "sense": "left"}, "sense"),
    ],
)
def test_helix_bad_parameters(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        Helix(**kwargs)


def test_bad_line_and_sinusoid():
    with pytest.raises(ConfigError, match="non-zero direction"):
        StraightLine(direction=(0, 0, 0))
    with pytest.raises(ConfigError, match="vertical"):
        Sinusoid(axial_speed_m_s=1, amplitude_m=1, period_s=10, direction=(0, 0, 1))
    assert math.isinf(StraightLine().length_m)
