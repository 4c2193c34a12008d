"""Unit tests of the alos3d path-following pieces: scenario loading, current, controller properties."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auvtrack.control.alos3d_controller import alos3d_step, initial_alos3d_state, load_alos3d_config
from auvtrack.control.guidance import alos_projection, check_waypoints, path_errors
from auvtrack.errors import ConfigError
from auvtrack.simulation._mss_quaternion import (
    euler_from_quaternion_jit,
    quaternion_exp_step,
    quaternion_from_euler_mss,
)
from auvtrack.simulation.path_following import mss_current_step
from auvtrack.simulation.path_following_scenario import load_path_following_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "remus-alos3d.toml"


def test_example_scenario_loads_with_the_mss_numbers() -> None:
    s = load_path_following_scenario(EXAMPLE)
    assert s.path.points.shape == (7, 3)
    assert s.initial_state[11] == pytest.approx(math.atan2(200.0, -20.0))
    assert (s.time_step, s.duration, s.initial_shaft_rpm) == (0.05, 1400.0, 1000.0)
    p = s.controller.kernel_params()
    assert p.shaft_rate_limit_rpm_s * s.time_step == pytest.approx(0.1)  # 0.1 rpm per 0.05 s step
    assert p.kp_pitch == pytest.approx(s.controller.pitch_inertia_kg_m2 * 0.8**2)


def test_pitch_inertia_in_the_gains_file_is_the_plants(tmp_path: Path) -> None:
    from auvtrack.models.remus100 import remus100_mass_matrices, remus100_params
    from auvtrack.vehicles.fossen_matrix import load_fossen_matrix_vehicle

    MRB, MA = remus100_mass_matrices(remus100_params(load_fossen_matrix_vehicle("remus100-mss")))
    assert load_alos3d_config().pitch_inertia_kg_m2 == pytest.approx(MRB[4, 4] + MA[4, 4], rel=1e-12)


@pytest.mark.parametrize(
    "edit, match",
    [
        ("waypoints_m = [[0.0, 0.0, 0.0]]", "at least 2"),
        ("waypoints_m = [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]]", "longer than switch_radius_m"),
        ('waypoints_m = "north"', "triples"),
    ],
)
def test_bad_waypoints_are_config_errors(tmp_path: Path, edit: str, match: str) -> None:
    text = EXAMPLE.read_text()
    start = text.index("waypoints_m")
    end = text.index("\n\n", start)
    bad = tmp_path / "bad.toml"
    bad.write_text(text[:start] + edit + text[end:])
    with pytest.raises(ConfigError, match=match):
        load_path_following_scenario(bad)


def test_unknown_key_is_a_config_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(EXAMPLE.read_text().replace("[simulation]", "[simulation]\nsteps = 3"))
    with pytest.raises(ConfigError, match="steps"):
        load_path_following_scenario(bad)


def test_current_follows_the_mss_schedule_without_noise() -> None:
    c = load_path_following_scenario(EXAMPLE).current._replace(direction_noise=0.0, speed_noise=0.0)
    Vc, beta, h = c.speed, c.direction, 0.05
    for i in range(28001):
        Vc, beta = mss_current_step(Vc, beta, i * h, c, h, 1.0, 1.0)
        if i * h <= 500.0:
            assert (Vc, beta) == (0.5, math.radians(150.0))
    # 600 s after the change: 1 - exp(-0.1 * 900) of the way to 160 deg; 0.65 m/s approached with w = 0.05
    assert beta == pytest.approx(math.radians(160.0), abs=1e-12)
    assert Vc == pytest.approx(0.65 - 0.15 * math.exp(-0.05 * 600.0), rel=1e-3)


def test_path_errors_are_a_rotation() -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        d = rng.normal(size=3) * 20
        pi_h, pi_v = rng.uniform(-3, 3), rng.uniform(-1.2, 1.2)
        e = np.array(path_errors(d[0], d[1], d[2], 0.0, 0.0, 0.0, pi_h, pi_v))
        assert np.linalg.norm(e) == pytest.approx(np.linalg.norm(d), rel=1e-12)
        # a point on the path line has zero cross- and vertical-track error
        t = np.array([math.cos(pi_h) * math.cos(pi_v), math.sin(pi_h) * math.cos(pi_v), -math.sin(pi_v)])
        e2 = path_errors(*(5.0 * t), 0.0, 0.0, 0.0, pi_h, pi_v)
        assert e2 == pytest.approx((5.0, 0.0, 0.0), abs=1e-12)


def test_projection_is_continuous_and_stops_outward_growth() -> None:
    M, eps = 0.3, 0.001
    assert alos_projection(M, 1.0, M, eps) == 1.0
    assert alos_projection(M + eps / 2, 1.0, M, eps) == pytest.approx(
        1.0 - ((M + eps / 2) ** 2 - M**2) / ((M + eps) ** 2 - M**2)
    )
    assert alos_projection(M + 2 * eps, 1.0, M, eps) == 0.0
    assert alos_projection(M + 2 * eps, -1.0, M, eps) == -1.0  # inward adaptation is never blocked


def test_controller_on_the_path_commands_the_path_angles() -> None:
    """On the first leg, at the path with the LOS observers converged, the commands hold still."""
    p = load_alos3d_config().kernel_params()
    w = check_waypoints(np.array([[0.0, 0.0, 0.0], [0.0, 300.0, 30.0]]), p.guidance.switch_radius_m)
    pi_v = math.atan2(-30.0, 300.0)
    s = initial_alos3d_state(math.pi / 2, 1300.0)._replace(theta_d=pi_v)
    x = np.zeros(12)
    x[0], x[7], x[8], x[10], x[11] = 1.5, 100.0, 10.0, pi_v, math.pi / 2
    cmd, s2, out = alos3d_step(x, w.points, s, p, 0.05)
    assert out[:2] == pytest.approx((0.0, 0.0), abs=1e-12)
    assert (s2.psi_d, s2.theta_d, s2.r_d, s2.q_d) == pytest.approx((math.pi / 2, pi_v, 0.0, 0.0), abs=1e-12)
    assert cmd == pytest.approx((0.0, 0.0, 1300.0), abs=1e-12)


def test_quaternion_step_matches_a_constant_rate_rotation() -> None:
    q = np.empty(4)
    quaternion_from_euler_mss(0.1, -0.2, 2.0, q)
    assert euler_from_quaternion_jit(q) == pytest.approx((0.1, -0.2, 2.0), abs=1e-12)
    w = np.array([0.0, 0.0, 0.3])  # pure yaw rate: the yaw advances by 0.3 h, the rest stays
    for _ in range(10):
        q = quaternion_exp_step(q, w, 0.05)
    # BODY yaw rate with roll and pitch: compare with the rotation composed directly
    q2 = np.empty(4)
    quaternion_from_euler_mss(0.1, -0.2, 2.0, q2)
    a = 0.5 * 0.3 * 0.5
    dq = np.array([math.cos(a), 0.0, 0.0, math.sin(a)])
    expected = np.array(
        [
            q2[0] * dq[0] - q2[3] * dq[3],
            q2[1] * dq[0] + q2[2] * dq[3],
            q2[2] * dq[0] - q2[1] * dq[3],
            q2[3] * dq[0] + q2[0] * dq[3],
        ]
    )  # q2 (x) dq
    assert q == pytest.approx(expected, abs=1e-12)


@pytest.mark.slow
def test_compiled_step_equals_the_python_step() -> None:
    """The one source runs uncompiled (tests above) and compiled (the simulation loop): same numbers."""
    import numba

    step = numba.njit(lambda x, pts, s, p, h: alos3d_step(x, pts, s, p, h))
    p = load_alos3d_config().kernel_params()
    sc = load_path_following_scenario(EXAMPLE)
    rng = np.random.default_rng(11)
    for _ in range(20):
        x = np.concatenate(
            [
                rng.normal(1.5, 0.3, 1),
                rng.normal(0, 0.1, 5),
                rng.uniform(-100, 1000, 2),
                rng.uniform(0, 100, 1),
                rng.normal(0, 0.2, 3),
            ]
        )
        s = initial_alos3d_state(float(rng.uniform(-3, 3)), 1100.0)._replace(
            waypoint_index=int(rng.integers(0, 7)),
            alpha_hat=float(rng.normal(0, 0.1)),
            beta_hat=float(rng.normal(0, 0.1)),
            heading_integral=float(rng.normal(0, 1)),
            pitch_integral=float(rng.normal(0, 1)),
        )
        c1, s1, o1 = step(x, sc.path.points, s, p, 0.05)
        c2, s2, o2 = alos3d_step(x, sc.path.points, s, p, 0.05)
        assert c1 == pytest.approx(c2, rel=1e-12, abs=1e-14)
        assert tuple(s1) == pytest.approx(tuple(s2), rel=1e-12, abs=1e-14)
        assert o1 == pytest.approx(o2, rel=1e-12, abs=1e-14)


def test_example_gains_are_the_shipped_gains(tmp_path: Path) -> None:
    """The example spells the gains out; they must stay those of control/data/alos3d_remus100.toml."""
    inline = load_path_following_scenario(EXAMPLE).controller
    assert inline == load_alos3d_config()
    text = EXAMPLE.read_text()
    by_name = tmp_path / "by-name.toml"
    by_name.write_text(
        text[: text.index("[controller.guidance]")].replace(
            'kind = "alos3d"', 'kind = "alos3d"\nparameters = "alos3d_remus100"'
        )
    )
    assert load_path_following_scenario(by_name).controller == inline
