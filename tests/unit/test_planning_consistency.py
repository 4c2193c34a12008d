"""Consistent mode on every curve kind (seeded random parameters): residuals, exact derivatives,
open-loop simulation of model (6) with the feedforward; frame robustness; Reference interface."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auvtrack.errors import PlanningError
from auvtrack.models.paper import STATE_LABELS, paper_params, paper_rhs
from auvtrack.planning import (
    ConstantSpeed,
    Helix,
    Reference,
    Sinusoid,
    SpeedProfile,
    StraightLine,
    WaypointSpline,
    plan,
)
from auvtrack.vehicles import load_environment, load_vehicle

KINDS = ("helix", "line", "sinusoid", "spline")


def random_curve(kind: str, seed: int):
    """(curve, timing) with seeded random, flyable parameters."""
    rng = np.random.default_rng(seed)
    if kind == "helix":
        radius = rng.uniform(40, 100)
        return Helix(
            radius_m=radius,
            angular_rate_rad_s=rng.uniform(1.2, 1.8) / radius,
            z_rate_m_s=rng.uniform(-0.3, 0.3),
            start_phase_rad=rng.uniform(-math.pi, math.pi),
            sense=str(rng.choice(["starboard", "port"])),
            center_m=rng.uniform(-5, 5, 3),
        ), None
    if kind == "line":
        d = np.r_[rng.normal(size=2), rng.uniform(-0.2, 0.2)]
        return StraightLine(start_m=rng.uniform(-5, 5, 3), direction=d), ConstantSpeed(speed_m_s=rng.uniform(1, 2))
    if kind == "sinusoid":
        return Sinusoid(
            axial_speed_m_s=rng.uniform(1.2, 1.8),
            amplitude_m=rng.uniform(1, 3),
            period_s=rng.uniform(40, 60),
            plane=str(rng.choice(["horizontal", "vertical"])),
            start_m=rng.uniform(-5, 5, 3),
            direction=np.r_[rng.normal(size=2), 0.0],
            phase_rad=rng.uniform(-math.pi, math.pi),
        ), None
    x = np.cumsum(rng.uniform(25, 40, size=5))
    wp = np.c_[x, rng.uniform(-4, 4, 5), rng.uniform(0, 3, 5)]
    timing = SpeedProfile(
        initial_speed_m_s=rng.uniform(1.1, 1.4),
        change_times_s=(rng.uniform(2, 6),),
        speeds_m_s=(rng.uniform(1.5, 1.8),),
        max_acceleration_m_s2=0.05,
    )
    return WaypointSpline(wp), timing


@pytest.fixture(scope="module")
def params():
    return paper_params(load_vehicle("nps-auv-ii-paper"), load_environment("paper"))


@pytest.fixture(scope="module", params=[(k, s) for k in KINDS for s in (11, 12)], ids=lambda p: f"{p[0]}-{p[1]}")
def consistent_plan(request):
    kind, seed = request.param
    curve, timing = random_curve(kind, seed)
    return kind, plan(curve, mode="consistent", duration=20.0, dt=0.05, timing=timing)


def test_residuals_below_1e8(consistent_plan):
    _, ref = consistent_plan
    for eq, val in ref.report.residuals.items():
        assert val < 1e-8, (eq, val)


def test_state_dot_is_the_derivative_of_state(consistent_plan):
    """Exact (dual-number) derivatives vs finite differences of the continuous evaluation."""
    kind, ref = consistent_plan
    assert ref.report.state_dot_fd_error < (1e-7 if kind == "spline" else 1e-9)
    # independent check with our own central difference of Reference.at
    h = 1e-4
    for t in (3.3, 11.7):
        (_, sd, _), (sp, _, _), (sm, _, _) = ref.at(t), ref.at(t + h), ref.at(t - h)
        np.testing.assert_allclose((sp - sm) / (2 * h), sd, atol=1e-7)


def test_feedforward_is_continuous_and_consistent_with_paper_rhs(consistent_plan, params):
    _, ref = consistent_plan
    s, sd, ff = ref.at(7.77)
    np.testing.assert_allclose(paper_rhs(7.77, s, ff, params), sd, atol=1e-10)
    assert ff[3] == -ff[2]


def test_open_loop_simulation_stays_on_reference(consistent_plan, params):
    """Model (6) from the reference's initial state with the feedforward stays within 1e-6 m for 20 s."""
    _, ref = consistent_plan
    sol = solve_ivp(
        lambda t, x: paper_rhs(t, x, ref.at(t)[2], params),
        (0.0, 20.0),
        ref.state[0],
        method="DOP853",
        rtol=1e-11,
        atol=1e-12,
        dense_output=True,
    )
    assert sol.success
    tt = np.linspace(0.0, 20.0, 81)
    err_pos = np.max(np.linalg.norm(sol.sol(tt).T[:, 6:9] - ref.sample(tt)[0][:, 6:9], axis=1))
    err_att = np.max(np.abs(sol.sol(tt).T[:, 9:12] - ref.sample(tt)[0][:, 9:12]))
    assert err_pos < 1e-6, err_pos
    assert err_att < 1e-6, err_att


def test_paper_mode_open_loop_drifts_for_the_helix(params):
    """Control of the test above: the paper construction is not an exact solution, so it does drift."""
    ref = plan(Helix(radius_m=70, angular_rate_rad_s=0.02, z_rate_m_s=0.3), duration=20.0, dt=0.1)
    sol = solve_ivp(
        lambda t, x: paper_rhs(t, x, ref.at(t)[2], params),
        (0.0, 20.0),
        ref.state[0],
        method="DOP853",
        rtol=1e-10,
        atol=1e-12,
    )
    assert np.linalg.norm(sol.y[6:9, -1] - ref.state[-1, 6:9]) > 1e-3


def test_helix_flight_path_frame_is_the_frenet_frame():
    """For the paper's helix the frame used by the paper mode equals the Frenet frame (T, N, B)."""
    ref = plan(Helix(radius_m=70, angular_rate_rad_s=0.02, z_rate_m_s=0.3), duration=20.0, dt=0.5)
    d = Helix(radius_m=70, angular_rate_rad_s=0.02, z_rate_m_s=0.3).derivatives(ref.t)
    T = d[1] / np.linalg.norm(d[1], axis=1)[:, None]
    a_perp = d[2] - np.einsum("ij,ij->i", d[2], T)[:, None] * T
    N = a_perp / np.linalg.norm(a_perp, axis=1)[:, None]
    B = np.cross(T, N)
    chi = np.arctan2(d[1][:, 1], d[1][:, 0])
    gam = np.arctan2(-d[1][:, 2], np.hypot(d[1][:, 0], d[1][:, 1]))
    for i in range(0, ref.t.size, 7):
        cz, sz, cy, sy = math.cos(chi[i]), math.sin(chi[i]), math.cos(gam[i]), math.sin(gam[i])
        RF = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        np.testing.assert_allclose(RF, np.c_[T[i], N[i], B[i]], atol=1e-14)


@pytest.mark.parametrize("mode", ["paper", "consistent"])
def test_straight_line_no_nan(mode):
    """Zero curvature: no NaN, and angular rates vanish."""
    ref = plan(
        StraightLine(direction=(1.0, -0.5, 0.1)), timing=ConstantSpeed(speed_m_s=1.5), mode=mode, duration=10.0, dt=0.1
    )
    assert np.all(np.isfinite(ref.state)) and np.all(np.isfinite(ref.feedforward))
    np.testing.assert_allclose(ref.state[:, 3:6], 0.0, atol=1e-14)
    np.testing.assert_allclose(ref.state[:, 9], 0.0, atol=1e-14)  # no roll on a line
    assert ref.state[0, 10] == pytest.approx(-math.atan2(0.1, math.hypot(1, 0.5)), abs=1e-4)


@pytest.mark.parametrize("mode", ["paper", "consistent"])
@pytest.mark.parametrize("plane", ["horizontal", "vertical"])
def test_inflection_points_no_flip(mode, plane):
    """A weave/dive has inflection points (curvature zero, Frenet normal flips): attitude stays smooth."""
    curve = Sinusoid(axial_speed_m_s=1.5, amplitude_m=3.0, period_s=40.0, plane=plane)
    ref = plan(curve, mode=mode, duration=40.0, dt=0.05)
    assert np.all(np.isfinite(ref.state))
    d = curve.derivatives(ref.t)
    kappa = np.linalg.norm(np.cross(d[1], d[2]), axis=1) / np.linalg.norm(d[1], axis=1) ** 3
    assert kappa.min() < 1e-6 * kappa.max()  # inflection points are inside the horizon
    # smooth: no jumps between samples in the Euler angles or rates (a flip would be ~pi)
    assert np.max(np.abs(np.diff(ref.state[:, 9:12], axis=0))) < 0.01
    assert np.max(np.abs(np.diff(ref.state[:, 3:6], axis=0))) < 1e-3
    # body z axis keeps pointing down (no upside-down frame)
    assert np.all(np.cos(ref.state[:, 9]) * np.cos(ref.state[:, 10]) > 0.9)


def test_reference_interface():
    ref = plan(Helix(radius_m=50, angular_rate_rad_s=0.03, sense="port"), duration=4.0, dt=0.5, mode="consistent")
    assert isinstance(ref, Reference) and ref.mode == "consistent"
    assert ref.state.shape == (9, 12) and ref.state_dot.shape == (9, 12) and ref.feedforward.shape == (9, 4)
    assert ref.state_labels == STATE_LABELS
    s, sd, ff = ref.at(1.0)
    np.testing.assert_array_equal(s, ref.state[2])
    np.testing.assert_array_equal(ff, ref.feedforward[2])
    assert not ref.state.flags.writeable
    with pytest.raises(PlanningError, match="outside the planned horizon"):
        ref.at(4.5)
    d = ref.report.to_dict()
    assert set(d["residuals"]) == {"(2)", "(4)", "(6a)", "(6b)", "(6c)", "(6d)", "(6e)", "(6f)"}
    assert d["mode"] == "consistent" and isinstance(d["max_abs_delta_r_rad"], float)


def test_psi_is_unwrapped_over_several_turns():
    ref = plan(Helix(radius_m=20, angular_rate_rad_s=0.07), duration=200.0, dt=0.5)  # > 2 turns
    psi = ref.signal("psi")
    assert psi[-1] - psi[0] == pytest.approx(0.07 * 200.0, rel=1e-9)
    assert np.all(np.diff(psi) > 0)
    s, _, _ = ref.at(199.75)
    assert s[11] == pytest.approx(np.interp(199.75, ref.t, psi), abs=1e-9)


def test_user_curve_object(params):
    """A user-defined curve (any object with derivatives(t)) is planned like the built-ins."""

    class Spiral:
        """Descending spiral with slowly growing radius (not a trim curve)."""

        def derivatives(self, t):
            t = np.atleast_1d(t)
            a0, k, w = 50.0, 0.1, 0.025
            a = a0 + k * t
            c, s = np.cos(w * t), np.sin(w * t)
            out = np.zeros((4, t.size, 3))
            out[0] = np.c_[a * c, a * s, 0.1 * t]
            out[1] = np.c_[k * c - a * w * s, k * s + a * w * c, 0.1 + 0 * t]
            out[2] = np.c_[-2 * k * w * s - a * w * w * c, 2 * k * w * c - a * w * w * s, 0 * t]
            out[3] = np.c_[-3 * k * w * w * c + a * w**3 * s, -3 * k * w * w * s - a * w**3 * c, 0 * t]
            return out

    ref = plan(Spiral(), mode="consistent", duration=10.0, dt=0.1)
    assert max(ref.report.residuals.values()) < 1e-8
    assert ref.report.state_dot_fd_error < 1e-9


def test_perturbed_vehicle_changes_the_feedforward():
    """The planner uses the vehicle it is given (e.g. the controller's 10 % perturbed model)."""
    veh = load_vehicle("nps-auv-ii-paper")
    pert = veh.with_hydro(**{k: 1.1 * v for k, v in veh.hydro.items()})
    hx = Helix(radius_m=70, angular_rate_rad_s=0.02, z_rate_m_s=0.3)
    a = plan(hx, mode="consistent", duration=2.0, dt=0.5)
    b = plan(hx, mode="consistent", duration=2.0, dt=0.5, vehicle=pert)
    assert max(b.report.residuals.values()) < 1e-8
    assert abs(a.feedforward[0, 1] - b.feedforward[0, 1]) > 1e-4


@pytest.mark.parametrize("kind", ["sinusoid", "spline"])
def test_paper_mode_satisfies_4_6b_6c_on_non_trim_curves(kind):
    """The paper construction integrates (6b), (6c) along the whole curve (not only at trim)."""
    curve, timing = random_curve(kind, 5)
    ref = plan(curve, mode="paper", duration=20.0, dt=0.05, timing=timing)
    res = ref.report.residuals
    for eq in ("4", "6a", "6b", "6c", "6e", "6f"):
        assert res[eq] < 1e-8, (eq, res[eq])
    assert ref.report.state_dot_fd_error < 1e-7
    assert max(np.ptp(ref.signal("v")), np.ptp(ref.signal("w"))) > 1e-4  # v or w really varies
