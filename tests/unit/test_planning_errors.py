"""Infeasible curves and bad arguments give typed errors that say where and why."""

from __future__ import annotations

import numpy as np
import pytest

from auvtrack.errors import ConfigError, PlanningError
from auvtrack.planning import ConstantSpeed, Helix, Sinusoid, StraightLine, WaypointSpline, plan


def test_tight_helix_exceeds_fin_limit():
    with pytest.raises(
        PlanningError, match=r"rudder delta_r = -?\d+\.\d+ deg .* at t = .* exceeds the fin limit 30 deg"
    ):
        plan(Helix(radius_m=5.0, angular_rate_rad_s=0.4), duration=5.0, dt=0.1)


def test_fin_limit_argument_is_used():
    hx = Helix(radius_m=70, angular_rate_rad_s=0.02, z_rate_m_s=0.3)
    plan(hx, duration=2.0, dt=0.5)  # 4.1 deg of rudder: fine
    with pytest.raises(PlanningError, match="fin limit 2 deg"):
        plan(hx, duration=2.0, dt=0.5, fin_limit_rad=np.radians(2.0))


def test_thrust_limit():
    with pytest.raises(PlanningError, match=r"thrust T = .* exceeds the limit 50 N"):
        plan(Helix(radius_m=70, angular_rate_rad_s=0.02, z_rate_m_s=0.3), duration=2.0, dt=0.5, thrust_limit_N=50.0)


def test_steep_line_too_close_to_90_deg():
    with pytest.raises(PlanningError, match=r"flight-path angle reaches .* within 5 deg of \+/-90 deg"):
        plan(StraightLine(direction=(0.05, 0.0, 1.0)), timing=ConstantSpeed(speed_m_s=1.5), duration=2.0, dt=0.5)


def test_pitch_margin_on_the_attitude():
    # flight path -80 deg is allowed by a 5 deg margin, but not by a 15 deg one
    with pytest.raises(PlanningError, match="within 15 deg"):
        plan(
            StraightLine(direction=(np.cos(np.radians(80)), 0.0, np.sin(np.radians(80)))),
            timing=ConstantSpeed(speed_m_s=1.5),
            duration=2.0,
            dt=0.5,
            pitch_margin_rad=np.radians(15),
        )


def test_speed_too_low():
    with pytest.raises(PlanningError, match=r"speed .* 0\.05 m/s .* not above the minimum surge speed 0\.1 m/s"):
        plan(StraightLine(), timing=ConstantSpeed(speed_m_s=0.05), duration=2.0, dt=0.5)


class _PiecewiseTurn:
    """A line followed by an arc, joined with continuous velocity but a jump in acceleration (C^1)."""

    def derivatives(self, t):
        t = np.atleast_1d(t)
        U, R, t1 = 1.5, 30.0, 3.0
        w = U / R
        out = np.zeros((4, t.size, 3))
        straight = t < t1
        ts = t[straight]
        out[0, straight] = np.c_[U * ts, 0 * ts, 0 * ts]
        out[1, straight] = [U, 0.0, 0.0]
        ta = t[~straight] - t1
        c, s = np.cos(w * ta), np.sin(w * ta)
        out[0, ~straight] = np.c_[U * t1 + R * s, R * (1 - c), 0 * ta]
        out[1, ~straight] = np.c_[U * c, U * s, 0 * ta]
        out[2, ~straight] = np.c_[-U * w * s, U * w * c, 0 * ta]
        out[3, ~straight] = np.c_[-U * w * w * c, -U * w * w * s, 0 * ta]
        return out


def test_curve_not_smooth_enough():
    with pytest.raises(PlanningError, match=r"not smooth enough.* near t = 2\.95 s"):
        plan(_PiecewiseTurn(), duration=6.0, dt=0.1)


class _AccelerationJump:
    """Straight line whose speed ramps linearly from t = 1: the acceleration jumps, the jerk is zero (C^1)."""

    def derivatives(self, t):
        t = np.atleast_1d(t)
        tp = np.clip(t - 1.0, 0.0, None)
        out = np.zeros((4, t.size, 3))
        out[0, :, 0] = 1.5 * t + 0.05 * tp**2
        out[1, :, 0] = 1.5 + 0.1 * tp
        out[2, :, 0] = 0.1 * (t > 1.0)
        return out


def test_acceleration_jump_is_found_by_the_integral_check():
    with pytest.raises(PlanningError, match=r"not smooth enough .* velocity over \[1, 1\.1\] s"):
        plan(_AccelerationJump(), duration=3.0, dt=0.1)


class _WrongJerk:
    """A weave whose jerk is (wrongly) given as zero."""

    def __init__(self):
        self.base = Sinusoid(axial_speed_m_s=1.5, amplitude_m=2.0, period_s=30.0)

    def derivatives(self, t):
        d = self.base.derivatives(t)
        d[3] = 0.0
        return d


def test_inconsistent_derivatives():
    with pytest.raises(PlanningError, match="acceleration .* integral of the jerk"):
        plan(_WrongJerk(), duration=6.0, dt=0.1)


class _JerkJump:
    """Cubic in time along y glued to a line: c'' continuous, jerk jumps at t = 2 (C^2, not C^3)."""

    def derivatives(self, t):
        t = np.atleast_1d(t)
        out = np.zeros((4, t.size, 3))
        k = 0.002
        tp = np.clip(t - 2.0, 0.0, None)
        on = (t > 2.0).astype(float)
        out[0] = np.c_[1.5 * t, k * tp**3, 0 * t]
        out[1] = np.c_[1.5 + 0 * t, 3 * k * tp**2, 0 * t]
        out[2] = np.c_[0 * t, 6 * k * tp, 0 * t]
        out[3] = np.c_[0 * t, 6 * k * on, 0 * t]
        return out


def test_jerk_discontinuity():
    with pytest.raises(PlanningError, match=r"not smooth enough: its jerk is discontinuous .* near t = 2\.05 s"):
        plan(_JerkJump(), duration=4.0, dt=0.1)


def test_nan_curve_and_bad_shape():
    class NaNCurve:
        def derivatives(self, t):
            d = Sinusoid(axial_speed_m_s=1.5, amplitude_m=2.0, period_s=30.0).derivatives(t)
            d[0, np.atleast_1d(t) > 1.0] = np.nan
            return d

    class BadShape:
        def derivatives(self, t):
            return np.zeros((3, np.size(t), 3))

    with pytest.raises(PlanningError, match=r"NaN or inf at t = 1\.25 s"):
        plan(NaNCurve(), duration=2.0, dt=0.5)
    with pytest.raises(PlanningError, match=r"shape \(4, "):
        plan(BadShape(), duration=2.0, dt=0.5)


def test_path_runs_off_the_end():
    spline = WaypointSpline([[0, 0, 0], [20, 5, 0], [40, 0, 0]])
    with pytest.raises(PlanningError, match="outside the path"):
        plan(spline, timing=ConstantSpeed(speed_m_s=1.5), duration=60.0, dt=0.5)


def test_argument_errors():
    hx = Helix(radius_m=70, angular_rate_rad_s=0.02)
    with pytest.raises(ConfigError, match="mode"):
        plan(hx, mode="exact", duration=2.0, dt=0.5)
    with pytest.raises(ConfigError, match="multiple"):
        plan(hx, duration=2.0, dt=0.3)
    with pytest.raises(ConfigError, match="timing law"):
        plan(StraightLine(), duration=2.0, dt=0.5)
    with pytest.raises(ConfigError, match="own timing"):
        plan(hx, timing=ConstantSpeed(speed_m_s=1.0), duration=2.0, dt=0.5)
    with pytest.raises(ConfigError, match="derivatives"):
        plan(object(), duration=2.0, dt=0.5)
    with pytest.raises(TypeError):
        plan(hx, 2.0, 0.5)  # keyword-only options


def test_errors_are_valueerrors():
    with pytest.raises(ValueError):
        plan(Helix(radius_m=5.0, angular_rate_rad_s=0.4), duration=5.0, dt=0.1)
