"""``alos3d`` on the planned helices (issue #14 item 4): the waypoint rule, the distance to the helix, the NPS
gains rule, the plant registry, and ``auvtrack simulate HELIX --plant full --controller alos3d`` from outside."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import ss2tf
from scipy.spatial import cKDTree

from auvtrack.analysis import path_following_gains as rule
from auvtrack.control.alos3d_controller import load_alos3d_config, load_alos3d_config_for_plant
from auvtrack.control.guidance.helix_waypoints import helix_distance, helix_points, helix_polyline
from auvtrack.errors import ConfigError
from auvtrack.planning import Helix
from auvtrack.simulation.path_following_plants import ALOS3D_LOOPS
from auvtrack.simulation.plants import get_plant

REPO = Path(__file__).resolve().parents[2]
PAPER = Helix(radius_m=70.0, angular_rate_rad_s=0.02, z_rate_m_s=0.3)
REMUS = Helix(radius_m=20.0, angular_rate_rad_s=0.07483, z_rate_m_s=0.1, center_m=(0.0, 0.0, 5.0))
PORT = Helix(radius_m=30.0, angular_rate_rad_s=0.05, z_rate_m_s=-0.2, start_phase_rad=1.0, sense="port")


def _dense(curve: Helix, phi_end: float) -> np.ndarray:
    """The helix sampled every 1 mm of arc (independent of helix_points: the curve's own derivatives)."""
    a, w = curve.radius_m, curve.angular_rate_rad_s
    speed = math.hypot(a * w, curve.z_rate_m_s)
    t = np.linspace(0.0, phi_end / w, int(phi_end / w * speed / 1e-3) + 1)
    return curve.derivatives(t)[0]


@pytest.mark.parametrize("curve", [PAPER, REMUS, PORT])
def test_polyline_rule(curve):
    poly = helix_polyline(curve, 5.0, 200.0)
    legs = np.linalg.norm(np.diff(poly.points, axis=0), axis=1)
    np.testing.assert_allclose(legs, 10.0, rtol=1e-10)  # 3-D chord = 2 R_switch
    t = poly.step_rad / curve.angular_rate_rad_s * np.arange(len(poly.points))
    np.testing.assert_allclose(poly.points, curve.derivatives(t)[0], atol=1e-9)  # on the curve, equal steps
    assert poly.points.shape[0] - 1 >= curve.angular_rate_rad_s * 200.0 / poly.step_rad  # covers the duration
    mid = 0.5 * (poly.points[1:] + poly.points[:-1])  # chord midpoints: no farther from the helix than the sagitta
    d = helix_distance(curve, mid)
    assert np.all(d <= poly.sagitta_m * (1 + 1e-9)) and np.all(d >= 0.9 * poly.sagitta_m)


@pytest.mark.parametrize("curve", [PAPER, PORT])
def test_helix_distance_against_dense_samples(curve):
    rng = np.random.default_rng(3)
    phi = rng.uniform(0.5, 6.0, 300)
    p = helix_points(curve, phi) + rng.normal(scale=2.0, size=(300, 3))
    dense = cKDTree(_dense(curve, 7.0)).query(p)[0]
    np.testing.assert_allclose(helix_distance(curve, p), dense, atol=2e-6)
    flat = Helix(radius_m=10.0, angular_rate_rad_s=0.1)
    q = np.array([[13.0, 0.0, 4.0], [0.0, -7.0, 0.0]])
    np.testing.assert_allclose(helix_distance(flat, q), [5.0, 3.0])


def test_too_tight_helix_is_refused():
    with pytest.raises(ConfigError, match="too tight") as e:
        helix_polyline(Helix(radius_m=3.0, angular_rate_rad_s=0.3), 5.0, 60.0)
    assert "\n" not in str(e.value)


def test_nps_gains_file_is_the_rule():
    mss = load_alos3d_config()
    nps = load_alos3d_config_for_plant("npsauv")
    for key, value in rule.scaled_alos3d_values(mss).items():
        assert getattr(nps, key) == pytest.approx(value, rel=1e-12), key
    for key in ("lookahead_horizontal_m", "switch_radius_m", "los_observer_gain", "heading_lambda", "phi_b",
                "k_sigma", "pitch_natural_frequency_rad_s", "pitch_damping_ratio", "pitch_integral_ratio"):  # fmt: skip
        assert getattr(nps, key) == getattr(mss, key), key
    assert nps.fin_limit_deg == 20.0 and nps.shaft_max_rpm == 1500.0  # nps-auv-ii-mss (npsauv.m)


@pytest.mark.parametrize("name,speed", [(rule.REMUS_DESIGN, 1.5), (rule.NPS_DESIGN, 1.432)])
def test_nomoto_against_transfer_function(name, speed):
    """K and T of the rule against scipy's transfer function of the same sway-yaw system (second computation)."""
    P = rule._params(name)
    msw, iz = P.m - P.r3_Yvdot, P.Iz - P.r5_Nrdot
    A = np.array([[P.r2_Yv * speed / msw, (P.r3_Yr - P.m) * speed / msw], [P.r3_Nv * speed / iz, P.r4_Nr * speed / iz]])
    B = np.array([[0.0], [speed**2 * P.r3_Ndr / iz]])
    num, den = ss2tf(A, B, np.array([[0.0, 1.0]]), np.zeros((1, 1)))
    num = num[0][-2:]  # b (s - a11)
    K_tf = num[-1] / den[-1]
    T1T2, T1pT2, T3 = den[0] / den[-1], den[1] / den[-1], num[0] / num[1]
    K, T = rule.nomoto_first_order(P, speed)
    assert K == pytest.approx(K_tf, rel=1e-9)
    assert T == pytest.approx(T1pT2 - T3, rel=1e-9) and T1T2 > 0
    r_ss = -np.linalg.solve(A, B[:, 0])[1]  # steady yaw rate per rad of rudder
    assert K == pytest.approx(r_ss, rel=1e-9)


def test_loops_are_registered_full_plants():
    for name in ALOS3D_LOOPS:
        assert get_plant(name).full, name
        load_alos3d_config_for_plant(name)
    with pytest.raises(ConfigError, match="no parameters"):
        load_alos3d_config_for_plant("paper")


KEYS = ("variant", "controller", "plant", "status", "t_end_s", "final_position_error_m", "rms_path_error_m",
        "max_path_error_m", "rms_polyline_error_m", "rms_helix_error_m", "time_per_step_s", "provenance")  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize(
    "args,plant,curve",
    [
        (["examples/paper-helix.toml"], "npsauv", Helix(radius_m=70.0, angular_rate_rad_s=0.02, z_rate_m_s=0.3)),
        (["examples/remus-helix.toml", "--vehicle", "remus100-mss"], "remus100", REMUS),
    ],
)
def test_simulate_alos3d_on_helix(tmp_path, auvtrack_cli, args, plant, curve):
    out = tmp_path / "run"
    argv = ["simulate", *args, "--plant", "full", "--controller", "alos3d", "--duration", "25", "--out", str(out)]
    r = auvtrack_cli([*argv, "--no-figures"], cwd=REPO)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "alos3d" / "summary.json").read_text())
    for key in KEYS:
        assert key in s, key
    assert s["plant"] == plant and s["status"] == "ok" and s["t_end_s"] == pytest.approx(25.0)
    import pandas as pd

    f = pd.read_parquet(out / "alos3d" / "timeseries.parquet")
    pos = f[["x", "y", "z"]].to_numpy()
    assert helix_distance(curve, pos[:1])[0] < 1e-9  # starts on the helix (zero initial error)
    n_pts = s["discretisation"]["waypoints"]
    poly = helix_polyline(curve, 5.0, 1.5 * 25.0).points
    assert poly.shape[0] == n_pts
    dense = np.concatenate([a + np.linspace(0, 1, 10001)[:, None] * (b - a) for a, b in zip(poly[:-1], poly[1:])])
    np.testing.assert_allclose(f["polyline_error"], cKDTree(dense).query(pos)[0], atol=2e-3)
    speed = np.linalg.norm(f[["u", "v", "w"]].to_numpy(), axis=1)
    assert np.mean(speed) == pytest.approx(s["helix_speed_m_s"], rel=0.05)  # the trim shaft gives the helix speed
    assert np.all(f["shaft_rpm"] == s["shaft_command_rpm"])  # constant shaft command (ALOS has no timing law)
    for col in ("y_e", "z_e", "waypoint_index"):
        assert col in f.columns


def test_simulate_alos3d_bad_inputs(tmp_path, auvtrack_cli):
    base = ["simulate", "--controller", "alos3d", "--out", str(tmp_path / "o"), "--no-figures"]
    r = auvtrack_cli([*base, "examples/line.toml", "--plant", "full"], cwd=REPO)
    assert r.returncode == 2 and r.stderr.startswith("auvtrack: error:") and "helix" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    r = auvtrack_cli([*base, "examples/paper-helix.toml"], cwd=REPO)
    assert r.returncode == 2 and "--plant full" in r.stderr
