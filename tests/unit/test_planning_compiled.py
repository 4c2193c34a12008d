"""The compiled consistent planner (planning._compiled) against the dual-number Python path, and the
flight-path frame of the water-relative velocity in a current (issue #13 item 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvtrack.models.kinematics import J1
from auvtrack.planning import ConstantSpeed, Helix, Sinusoid, SpeedProfile, WaypointSpline, _kernels, plan
from auvtrack.vehicles import load_environment

CASES = {
    "sinusoid": (Sinusoid(axial_speed_m_s=1.5, amplitude_m=5.0, period_s=40.0, plane="vertical"), None),
    "spline": (
        WaypointSpline([[0, 0, 10], [60, 20, 12], [120, -10, 15], [180, 0, 10]]),
        SpeedProfile(initial_speed_m_s=1.2, change_times_s=(10.0,), speeds_m_s=(1.6,), max_acceleration_m_s2=0.05),
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_compiled_equals_dual_numbers(name, monkeypatch):
    monkeypatch.setattr(_kernels, "MAX_REFINE", 0)  # same DOP853 on both: compare the sources to rounding
    curve, timing = CASES[name]
    a = plan(curve, timing=timing, mode="consistent", duration=30.0, dt=0.1, backend="numpy")
    b = plan(curve, timing=timing, mode="consistent", duration=30.0, dt=0.1, backend="numba")
    np.testing.assert_allclose(b.state, a.state, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.state_dot, a.state_dot, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.feedforward, a.feedforward, rtol=1e-12, atol=1e-12)
    ta = np.array([0.123, 7.77, 29.9])
    for x, y in zip(a.sample(ta), b.sample(ta)):
        np.testing.assert_allclose(y, x, rtol=1e-12, atol=1e-12)
    assert max(b.report.residuals.values()) <= 1e-8


def _frame(V, A):
    Vh = math.hypot(V[0], V[1])
    chi, gam = math.atan2(V[1], V[0]), math.atan2(-V[2], Vh)
    chid = (V[0] * A[1] - V[1] * A[0]) / Vh**2
    Vhd = (V[0] * A[0] + V[1] * A[1]) / Vh
    gamd = (V[2] * Vhd - A[2] * Vh) / (Vh**2 + V[2] ** 2)
    c, s = math.cos(chi), math.sin(chi)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    cg, sg = math.cos(gam), math.sin(gam)
    Ry = np.array([[cg, 0, sg], [0, 1, 0], [-sg, 0, cg]])
    return Rz @ Ry, np.array([-sg * chid, gamd, cg * chid])


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_current_flight_path_frame_is_water_relative(backend):
    current = np.array([0.15, -0.1, 0.0])
    env = load_environment("paper", current_ned_m_s=current)
    helix = Helix(radius_m=70.0, angular_rate_rad_s=0.02, z_rate_m_s=0.3)
    ref = plan(helix, mode="consistent", duration=100.0, dt=0.1, environment=env, backend=backend)
    assert max(ref.report.residuals.values()) <= 1e-8
    d = helix.derivatives(np.array([0.0]))
    RF, wF = _frame(d[1, 0] - current, d[2, 0])
    RB = J1(ref.state[0, 9:12])
    np.testing.assert_allclose(ref.state[0, 3:6], (RF.T @ RB).T @ wF, atol=1e-10)
    assert abs(ref.state_dot[0, 3]) < 1e-10  # p_dot = 0 at t = 0
    # the ground-velocity frame gives a different start (the change is real)
    RFg, wFg = _frame(d[1, 0], d[2, 0])
    assert np.max(np.abs(ref.state[0, 3:6] - (RFg.T @ RB).T @ wFg)) > 1e-6


def test_line_in_a_crosscurrent_is_a_trim():
    env = load_environment("paper", current_ned_m_s=[0.0, 0.2, 0.0])
    from auvtrack.planning import StraightLine

    ref = plan(
        StraightLine(), timing=ConstantSpeed(speed_m_s=1.5), mode="consistent", duration=60.0, dt=0.1, environment=env
    )
    assert max(ref.report.residuals.values()) <= 1e-8
    body = np.r_[ref.state[:, 0:6], ref.state[:, 9:12]] if False else np.hstack([ref.state[:, 0:6], ref.state[:, 9:12]])
    assert np.max(np.abs(body - body[0])) < 1e-9
