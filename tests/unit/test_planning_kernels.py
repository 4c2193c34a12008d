"""Planning at kernel speed (issue #12 item 6): the compiled DP5(4) integration of the consistent planning ODE
(planning._kernels) against the adaptive DOP853 path, its tableau, and the compiled curve sources
(planning._kernels_curves) against complex-step and finite-difference derivatives."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from auvtrack.planning import Helix, Sinusoid, SpeedProfile, WaypointSpline, _kernels, plan
from auvtrack.planning import _kernels_curves as kc

ODE_STATE_TOL = 1e-8
"""The stated agreement of the compiled plan's ODE states (phi, theta, psi [rad], p [rad/s]) with DOP853's."""

CURVES = {
    "weave": (Sinusoid(axial_speed_m_s=1.5, amplitude_m=5.0, period_s=40.0, start_m=(0.0, 0.0, 10.0)), None),
    "dive": (Sinusoid(axial_speed_m_s=1.5, amplitude_m=5.0, period_s=40.0, plane="vertical"), None),
    "helix": (Helix(radius_m=70.0, angular_rate_rad_s=0.02, z_rate_m_s=0.3), None),
    "spline": (
        WaypointSpline([[0, 0, 10], [60, 20, 12], [120, -10, 15], [180, 0, 10]]),
        SpeedProfile(initial_speed_m_s=1.2, change_times_s=(10.0,), speeds_m_s=(1.6,), max_acceleration_m_s2=0.05),
    ),
}


def _adaptive(monkeypatch, **kw):
    """The same plan with the compiled integration switched off (DOP853, as before this change)."""
    with monkeypatch.context() as m:
        m.setattr(_kernels, "MAX_REFINE", 0)
        ref = plan(**kw)
    assert type(ref._evaluate).__name__ == "_Evaluator"
    return ref


@pytest.mark.parametrize("name", sorted(CURVES))
def test_compiled_integration_agrees_with_dop853(name, monkeypatch):
    curve, timing = CURVES[name]
    kw = dict(curve=curve, timing=timing, mode="consistent", duration=100.0, dt=0.05)
    a = plan(**kw)
    assert isinstance(a._evaluate, _kernels.ConsistentSolution)
    b = _adaptive(monkeypatch, **kw)
    tq = np.linspace(0.0, 100.0, 1999)  # off the grid as well
    ya, yb = a._evaluate.ode_state(tq), b._evaluate._ode_state(tq).T
    assert np.max(np.abs(ya - yb)) <= ODE_STATE_TOL
    assert np.max(np.abs(a.state[:, 9:12] - b.state[:, 9:12])) <= ODE_STATE_TOL
    assert max(a.report.residuals.values()) <= 1e-8
    assert a.report.state_dot_fd_error <= max(1e-9, 2.0 * b.report.state_dot_fd_error)


@pytest.mark.parametrize("dt", [0.01, 0.1])
def test_contract_is_met_and_refinement_converges(dt):
    """Uniform steps 8 times shorter than the shortest chosen one change the solution by far less than the stated
    tolerance (at dt = 0.1 some grid steps of the dive are refined locally, the others are not)."""
    curve, _ = CURVES["dive"]
    ref = plan(curve, mode="consistent", duration=60.0, dt=dt)
    sol = ref._evaluate
    t = ref.t
    m, k = 8 * sol.substeps_per_step, sol.grid_steps_per_node
    ts, h = _kernels._stage_times(t, m, k)
    assert h == pytest.approx(sol.h / 8 if sol.tn.size == 0 else sol.h / m, rel=1e-15)
    D = np.ascontiguousarray(curve.derivatives(ts))
    n = (t.size - 1) * m // k + 1
    Y, F = np.empty((n, 4)), np.empty((n, 4))
    worst = _kernels._dp5(sol.P, sol.Y[0], D, h, 1e-12, 1e-13, Y, F)
    assert worst <= 1.0
    fine = _kernels.ConsistentSolution(curve, sol.P, t, m, k, Y, F, np.ascontiguousarray(D[:, ::5]))
    assert np.max(np.abs(fine.ode_state(sol.node_times()) - sol.Y)) <= 1e-10
    # and the grid states between the nodes (interpolated when k > 1) against the fine nodes there
    assert np.max(np.abs(fine.ode_state(t) - sol.ode_state(t))) <= 1e-10


def test_failing_grid_steps_are_refined_alone():
    """At dt = 0.1 the dive's steps of dt fail the contract in some grid steps (178 of 600): those are split,
    every other grid step stays one DP5 step; the grid rows are the interpolant at the grid's own nodes."""
    curve, _ = CURVES["dive"]
    ref = plan(curve, mode="consistent", duration=60.0, dt=0.1)
    sol = ref._evaluate
    assert sol.tn.size > ref.t.size and 0 < sol.refined_steps < ref.t.size - 1
    assert sol.substeps_per_step >= 2
    np.testing.assert_array_equal(sol.ode_state(ref.t), ref.state[:, [9, 10, 11, 3]])
    assert max(ref.report.residuals.values()) <= 1e-8
    assert ref.report.state_dot_fd_error <= 1e-9


def test_coarse_steps_are_taken_and_checked(monkeypatch):
    """On a fine grid the step spans several grid steps; with the step limit at dt the plan changes by less
    than the stated tolerance."""
    curve, _ = CURVES["weave"]
    a = plan(curve, mode="consistent", duration=40.0, dt=0.01)
    assert a._evaluate.grid_steps_per_node > 1
    assert a._evaluate.defect(1e-12, 1e-13) <= 1.0
    monkeypatch.setattr(_kernels, "MAX_STEP_S", 0.0)
    b = plan(curve, mode="consistent", duration=40.0, dt=0.01)
    assert b._evaluate.grid_steps_per_node == 1
    assert np.max(np.abs(a.state[:, 9:12] - b.state[:, 9:12])) <= 1e-10
    assert a.report.state_dot_fd_error <= 1e-9


def test_fallback_when_the_contract_needs_too_many_substeps(monkeypatch):
    curve, _ = CURVES["weave"]
    monkeypatch.setattr(_kernels, "MAX_SUBSTEPS", 10)
    ref = plan(curve, mode="consistent", duration=20.0, dt=0.1)
    assert type(ref._evaluate).__name__ == "_Evaluator"
    assert max(ref.report.residuals.values()) <= 1e-8


def test_interpolant_reproduces_the_nodes_and_is_smooth():
    curve, _ = CURVES["weave"]
    ref = plan(curve, mode="consistent", duration=20.0, dt=0.1)
    sol = ref._evaluate
    np.testing.assert_allclose(sol.ode_state(sol.node_times()), sol.Y, rtol=0, atol=1e-14)
    # derivative of the interpolant at a midpoint against f there (the Hermite data are y, f, f')
    tm = ref.t[:-1] + 0.5 * 0.1
    e = 1e-4
    dy = (sol.ode_state(tm + e) - sol.ode_state(tm - e)) / (2 * e)
    s, sd, _ = ref.sample(tm)
    np.testing.assert_allclose(dy[:, :3], sd[:, 9:12], rtol=0, atol=1e-9)


def _order_conditions(A, b, c, order):
    """Butcher's order conditions up to order 5 (trees), as (value, exact) pairs."""
    A, b, c = (np.array(x, dtype=object) for x in (A, b, c))
    Ac = A.dot(c)
    cond = [(b.sum(), Fraction(1))]
    if order >= 2:
        cond += [(b.dot(c), Fraction(1, 2))]
    if order >= 3:
        cond += [(b.dot(c * c), Fraction(1, 3)), (b.dot(Ac), Fraction(1, 6))]
    if order >= 4:
        cond += [
            (b.dot(c**3), Fraction(1, 4)),
            (b.dot(c * Ac), Fraction(1, 8)),
            (b.dot(A.dot(c * c)), Fraction(1, 12)),
            (b.dot(A.dot(Ac)), Fraction(1, 24)),
        ]
    if order >= 5:
        cond += [
            (b.dot(c**4), Fraction(1, 5)),
            (b.dot(c * c * Ac), Fraction(1, 10)),
            (b.dot(c * A.dot(c * c)), Fraction(1, 15)),
            (b.dot(c * A.dot(Ac)), Fraction(1, 30)),
            (b.dot(Ac * Ac), Fraction(1, 20)),
            (b.dot(A.dot(c**3)), Fraction(1, 20)),
            (b.dot(A.dot(c * Ac)), Fraction(1, 40)),
            (b.dot(A.dot(A.dot(c * c))), Fraction(1, 60)),
            (b.dot(A.dot(A.dot(Ac))), Fraction(1, 120)),
        ]
    return cond


def test_dp5_tableau_has_orders_5_and_4():
    """The tableau typed into planning._kernels satisfies the order conditions (exactly, in rationals)."""
    frac = [
        ["0"],
        ["1/5"],
        ["3/40", "9/40"],
        ["44/45", "-56/15", "32/9"],
        ["19372/6561", "-25360/2187", "64448/6561", "-212/729"],
        ["9017/3168", "-355/33", "46732/5247", "49/176", "-5103/18656"],
        ["35/384", "0", "500/1113", "125/192", "-2187/6784", "11/84"],
    ]
    A = [[Fraction(x) for x in row] + [Fraction(0)] * (7 - len(row)) for row in frac]
    A[0] = [Fraction(0)] * 7
    b = A[6][:6] + [Fraction(0)]
    bs = [Fraction(x) for x in ("5179/57600", "0", "7571/16695", "393/640", "-92097/339200", "187/2100", "1/40")]
    c = [sum(row) for row in A]
    for val, exact in _order_conditions(A, b, c, 5) + _order_conditions(A, bs, c, 4):
        assert val == exact
    # the floats the kernel uses are these rationals, rounded
    np.testing.assert_array_equal(_kernels._A, np.array([[float(x) for x in row] for row in A]))
    np.testing.assert_array_equal(np.array(_kernels.DP5_C), np.array([float(x) for x in c]))
    np.testing.assert_array_equal(_kernels._E, np.array([float(x) for x in b]) - np.array([float(x) for x in bs]))


KERNELS = {
    "helix-starboard": (
        Helix(radius_m=70.0, angular_rate_rad_s=0.02, z_rate_m_s=0.3, start_phase_rad=0.4),
        kc.helix_at,
    ),
    "helix-port": (
        Helix(radius_m=30.0, angular_rate_rad_s=0.05, z_rate_m_s=-0.1, sense="port", center_m=(1.0, -2.0, 3.0)),
        kc.helix_at,
    ),
    "weave": (Sinusoid(axial_speed_m_s=1.5, amplitude_m=5.0, period_s=40.0, direction=(1.0, 1.0, 0.1)), kc.sinusoid_at),
    "dive": (
        Sinusoid(axial_speed_m_s=1.2, amplitude_m=3.0, period_s=30.0, plane="vertical", phase_rad=0.3),
        kc.sinusoid_at,
    ),
}


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_curve_source_compiled_and_uncompiled_agree(name):
    curve, at = KERNELS[name]
    t = np.linspace(0.0, 200.0, 401)
    compiled = curve.derivatives(t)
    plain = np.array([[at(curve.kernel(), float(tk))[k] for tk in t] for k in range(4)])  # uncompiled Python
    np.testing.assert_allclose(compiled, plain, rtol=1e-15, atol=1e-13)


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_curve_derivatives_are_the_complex_step_and_finite_differences(name):
    """velocity, acceleration, jerk = d/dt of position, velocity, acceleration: complex step (exact to
    rounding) and a 4th-order central difference (independent of complex arithmetic)."""
    curve, at = KERNELS[name]
    C = curve.kernel()
    h = 1e-30
    scale = np.max(np.abs(curve.derivatives(np.linspace(0.0, 200.0, 801))[1:]), axis=(1, 2))[:, None]
    for tk in (0.0, 3.7, 51.2, 180.0):
        d = np.array(at(C, tk))
        cs = np.array(at(C, complex(tk, h))).imag / h
        np.testing.assert_allclose(cs[:3] / scale, d[1:] / scale, rtol=0, atol=1e-14)
        e = 1e-2
        f = [np.array(at(C, tk + k * e)) for k in (-2, -1, 1, 2)]
        fd = (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * e)
        np.testing.assert_allclose(fd[:3] / scale, d[1:] / scale, rtol=0, atol=1e-7)


def test_curve_kernel_is_the_documented_helix():
    """(56a-c) by hand at one time: x = x_c + a cos(phi0 + w t), y = y_c + a sin(...), z = z_c + zdot t."""
    helix = Helix(radius_m=70.0, angular_rate_rad_s=0.02, z_rate_m_s=0.3, start_phase_rad=0.5, center_m=(1, 2, 3))
    d = helix.derivatives(np.array([10.0]))[:, 0]
    ph = 0.5 + 0.2
    np.testing.assert_allclose(d[0], [1 + 70 * math.cos(ph), 2 + 70 * math.sin(ph), 3 + 3.0], rtol=1e-15)
    np.testing.assert_allclose(d[1], [-1.4 * math.sin(ph), 1.4 * math.cos(ph), 0.3], rtol=1e-14)


def test_waypoint_turns_plan_on_the_compiled_path_agrees_with_dual_numbers():
    """A curve without compiled derivatives (waypoint-turns, numpy) is sampled once per plan and integrated
    compiled; the dual-number path (DOP853) gives the same reference to the stated tolerance."""
    from auvtrack.planning import ConstantSpeed, TurnedWaypointPath

    path = TurnedWaypointPath(
        [[0, 0, 10], [50, 0, 10], [50, 60, 12]], turn_radius_m=30.0, transition_length_m=20.0, vertical_blend_m=20.0
    )
    kw = dict(curve=path, timing=ConstantSpeed(speed_m_s=1.5), mode="consistent", duration=60.0, dt=0.05)
    a = plan(**kw)
    assert isinstance(a._evaluate, _kernels.ConsistentSolution)
    b = plan(**kw, backend="numpy")
    assert np.max(np.abs(a.state[:, 9:12] - b.state[:, 9:12])) <= ODE_STATE_TOL
    assert max(a.report.residuals.values()) <= 1e-8
