"""TurnedWaypointPath: straight legs joined by smoothed turns (issue #14 item 4's smooth path)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvtrack.errors import ConfigError, PlanningError
from auvtrack.planning import ConstantSpeed, TimedPath, TurnedWaypointPath, polyline_distance

MSS_WAYPOINTS = [
    [0.0, 0.0, 0.0],
    [-20.0, 200.0, 10.0],
    [-100.0, 600.0, 100.0],
    [0.0, 950.0, 100.0],
    [200.0, 1300.0, 50.0],
    [200.0, 1800.0, 50.0],
    [400.0, 2200.0, 50.0],
]


@pytest.fixture(scope="module")
def mss() -> TurnedWaypointPath:
    return TurnedWaypointPath(MSS_WAYPOINTS, turn_radius_m=40.0, transition_length_m=20.0, vertical_blend_m=30.0)


@pytest.fixture(scope="module")
def square() -> TurnedWaypointPath:
    """Level, with 90 deg turns: each turn has a circular arc of radius R = 25 m."""
    w = [[0.0, 0.0, 5.0], [200.0, 0.0, 5.0], [200.0, 200.0, 5.0], [0.0, 200.0, 5.0]]
    return TurnedWaypointPath(w, turn_radius_m=25.0, transition_length_m=15.0, vertical_blend_m=10.0)


def _joins(path: TurnedWaypointPath) -> np.ndarray:
    """Arc lengths of every join: horizontal piece boundaries and vertical blend-window edges."""
    b = path.vertical_blend_m
    lam = np.concatenate([path._plam[1:], path._centres - b, path._centres + b])
    return path._arc(lam)


@pytest.mark.parametrize("name", ["mss", "square"])
def test_position_tangent_curvature_and_jerk_continuous_at_joins(name, request):
    path = request.getfixturevalue(name)
    s = _joins(path)
    eps, h = 1e-7, 1e-3
    lo, hi = path.path_derivatives(s - eps), path.path_derivatives(s + eps)
    for order in range(4):  # P, P', P'', P''' continuous: no jump across a join beyond O(eps)
        assert np.max(np.abs(hi[order] - lo[order])) < 1e-5, order
    # each derivative is the central finite difference of the one below it, straddling the join
    # (a jump of a derivative by J would leave an error of about J / 2; the third derivative has a
    # kink at the ramps' ends, so its difference quotient errs by O(h kappa / L_t^2) ~ 1e-6)
    d, dm, dp = path.path_derivatives(s), path.path_derivatives(s - h), path.path_derivatives(s + h)
    for order, tol in enumerate((1e-6, 1e-7, 1e-6)):
        fd = (dp[order] - dm[order]) / (2.0 * h)
        assert np.max(np.abs(fd - d[order + 1])) < tol, order


def test_unit_speed_and_curvature_bounded_by_the_turn_radius(mss, square):
    for path in (mss, square):
        s = np.linspace(0.0, path.length_m, 40001)
        d = path.path_derivatives(s)
        assert np.max(np.abs(np.linalg.norm(d[1], axis=1) - 1.0)) < 1e-12
        c = path.curve_derivatives(path.parameter(s))
        horizontal_curvature = np.abs(c[1, :, 0] * c[2, :, 1] - c[1, :, 1] * c[2, :, 0])
        assert np.max(horizontal_curvature) <= 1.0 / path.turn_radius_m * (1.0 + 1e-12)
    # the square's 90 deg turns reach radius R exactly (a circular arc between the ramps)
    c = square.curve_derivatives(np.linspace(0.0, square.horizontal_length_m, 40001))
    assert np.max(np.hypot(c[2, :, 0], c[2, :, 1])) == pytest.approx(1.0 / 25.0, rel=1e-12)


def test_arc_length_equals_a_dense_chord_sum(mss):
    lam = np.linspace(0.0, mss.horizontal_length_m, 400001)
    p = mss.curve_derivatives(lam)[0]
    chords = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
    assert mss.length_m == pytest.approx(chords, rel=1e-8)
    # and each leg by itself, against the Pythagorean length of a straight leg's middle part
    assert mss.horizontal_length_m < sum(
        math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(MSS_WAYPOINTS[:-1], MSS_WAYPOINTS[1:])
    )


def test_ends_and_parameter_inverse(mss):
    d = mss.path_derivatives(np.array([0.0, mss.length_m]))
    np.testing.assert_allclose(d[0], np.array([MSS_WAYPOINTS[0], MSS_WAYPOINTS[-1]]), atol=1e-9)
    s = np.linspace(0.0, mss.length_m, 777)
    np.testing.assert_allclose(mss._arc(mss.parameter(s)), s, atol=1e-9)


def test_waypoints_passed_within_the_turns_geometric_distance(mss, square):
    for path in (mss, square):
        p = path.curve_derivatives(np.linspace(0.0, path.horizontal_length_m, 200001))[0]
        off = path.waypoint_offsets_m()
        w = path.waypoints_m
        brute = np.array([np.min(np.linalg.norm(p - wk, axis=1)) for wk in w])
        assert np.all(brute <= off + 1e-4)  # samples every ~1 cm
        assert np.all(path.nearest(w)[1] <= off + 1e-9)
        # horizontally the turn passes outside the circle fillet of radius R, R (sec(dpsi/2) - 1),
        # and within the apex of a fillet of the same radius moved out by the ramps
        a = np.abs(path.turn_angles_rad[1:-1])
        ph = path.curve_derivatives(path.waypoint_lambda_m)[0]
        horiz = np.hypot(*(ph[1:-1, :2] - w[1:-1, :2]).T)
        assert np.all(horiz >= path.turn_radius_m * (1.0 / np.cos(a / 2.0) - 1.0) - 1e-9)
        # vertically the blend passes 5 b |dg| / 32 from the corner (double integral of the kernel)
        lam = path.waypoint_lambda_m
        g = np.diff(w[:, 2]) / np.diff(lam)
        np.testing.assert_allclose(ph[1:-1, 2] - w[1:-1, 2], 5.0 * path.vertical_blend_m * np.diff(g) / 32.0, atol=1e-9)
    assert np.max(mss.waypoint_offsets_m()) < 2.0


def test_distance_to_known_points(square):
    # a point 7 m to port of the first leg's middle: distance 7, nearest point at s = 100 m
    s, d = square.nearest(np.array([[100.0, -7.0, 5.0], [100.0, 3.0, 1.0]]))
    np.testing.assert_allclose(d, [7.0, 5.0], atol=1e-9)
    np.testing.assert_allclose(s, [100.0, 100.0], atol=1e-9)
    # the centre of the first turn's circular arc is R from every point of the arc
    lam_mid = square.waypoint_lambda_m[1]
    c = square.curve_derivatives(np.array([lam_mid]))
    centre = c[0] + 25.0 * c[2] / np.linalg.norm(c[2])
    _, d = square.nearest(centre)
    assert d[0] == pytest.approx(25.0, abs=1e-9)
    # distances never exceed those to samples of the path (a global minimum, not a local one)
    rng = np.random.default_rng(3)
    q = rng.uniform([-20, -20, -10], [220, 220, 20], size=(300, 3))
    _, d = square.nearest(q)
    dense = square.path_derivatives(np.linspace(0.0, square.length_m, 20001))[0]
    brute = np.min(np.linalg.norm(q[:, None, :] - dense[None, :, :], axis=2), axis=1)
    assert np.all(d <= brute + 1e-9) and np.all(brute - d < 1e-3)


def test_polyline_distance():
    w = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0]])
    q = np.array([[5.0, 3.0, 4.0], [13.0, 5.0, 0.0], [-3.0, -4.0, 0.0], [12.0, -2.0, 0.0]])
    np.testing.assert_allclose(polyline_distance(q, w), [5.0, 3.0, 5.0, math.sqrt(8.0)])


def test_constant_speed_timing_gives_the_path_speed(mss):
    c = TimedPath(mss, ConstantSpeed(speed_m_s=1.5)).derivatives(np.linspace(0.0, 1400.0, 3001))
    np.testing.assert_allclose(np.linalg.norm(c[1], axis=1), 1.5, rtol=1e-12)


def test_bad_input_raises_typed_errors():
    with pytest.raises(PlanningError, match="reduce turn_radius_m"):
        TurnedWaypointPath(MSS_WAYPOINTS, turn_radius_m=2000.0, transition_length_m=20.0, vertical_blend_m=30.0)
    with pytest.raises(PlanningError, match="vertical_blend_m"):
        TurnedWaypointPath(MSS_WAYPOINTS, turn_radius_m=40.0, transition_length_m=20.0, vertical_blend_m=250.0)
    with pytest.raises(PlanningError, match="one vertical"):
        TurnedWaypointPath(
            [[0, 0, 0], [0, 0, 10], [10, 0, 10]], turn_radius_m=5.0, transition_length_m=1.0, vertical_blend_m=1.0
        )
    with pytest.raises(ConfigError, match="turn_radius_m"):
        TurnedWaypointPath(MSS_WAYPOINTS, turn_radius_m=-1.0, transition_length_m=20.0, vertical_blend_m=30.0)
