"""analysis.comparison: the side-by-side metrics, on hand-computed runs and as properties
(polyline distance cross-checked against a brute-force computation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvtrack.analysis import comparison as cmp
from auvtrack.analysis.reproduction import TIMESERIES_COLUMNS


def _brute_distance(points, vertices):
    """Independent check: every point against every segment, closest point by projection."""
    out = []
    for q in points:
        best = math.inf
        for a, b in zip(vertices[:-1], vertices[1:]):
            ab = b - a
            s = 0.0 if not ab.any() else min(1.0, max(0.0, float(np.dot(q - a, ab) / np.dot(ab, ab))))
            best = min(best, float(np.linalg.norm(q - (a + s * ab))))
        out.append(best)
    return np.array(out)


def _run(n=1001, T=50.0, U=1.5, thrust=120.0, offset=(0.0, 0.0, 0.0)):
    """A straight run along x at speed U, the actual path offset from the reference by ``offset``."""
    t = np.linspace(0.0, T, n)
    ts = {c: np.zeros(n) for c in TIMESERIES_COLUMNS}
    ts["t"] = t
    ts["x_ref"] = U * t
    ts["u"] = ts["u_ref"] = np.full(n, U)
    for s, d in zip("xyz", offset):
        ts[s] = ts[f"{s}_ref"] + d
    ts["T"] = np.full(n, thrust)
    return ts


# ----------------------------------------------------------------------------- hand-computed cases


def test_straight_run_offset_by_a_known_distance_has_that_path_error():
    ts = _run(offset=(0.0, 0.3, -0.4))  # 0.5 m from the line, beside it (not along it)
    m = cmp.comparison_metrics(ts)
    assert m["rms_path_error_m"] == pytest.approx(0.5, rel=1e-12)
    assert m["max_path_error_m"] == pytest.approx(0.5, rel=1e-12)
    assert m["rms_position_error_m"] == pytest.approx(0.5, rel=1e-12)


def test_along_track_lag_is_a_tracking_error_but_not_a_path_error():
    ts = _run()
    ts["x"] = np.maximum(ts["x_ref"] - 2.0, 0.0)  # 2 m behind on the same line (not behind its start)
    m = cmp.comparison_metrics(ts)
    assert m["max_path_error_m"] == pytest.approx(0.0, abs=1e-12)
    assert m["final_position_error_m"] == pytest.approx(2.0)
    assert m["settle_time_s"] == math.inf  # 2 m never settles into the 5 cm band


def test_given_polyline_for_a_path_follower():
    ts = _run(offset=(0.0, 1.0, 0.0))
    corner = np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [100.0, 100.0, 0.0]])
    m = cmp.comparison_metrics(ts, path=corner, polyline=corner)
    assert m["rms_path_error_m"] == pytest.approx(1.0) and m["rms_polyline_error_m"] == pytest.approx(1.0)


def test_constant_thrust_at_constant_speed_gives_effort_T_U_t():
    T, U, duration = 120.0, 1.5, 50.0
    m = cmp.comparison_metrics(_run(T=duration, U=U, thrust=T))
    assert m["effort_basis"] == "thrust_speed"
    assert m["control_effort_J"] == pytest.approx(T * U * duration, rel=1e-12)


def test_shaft_power_replaces_thrust_times_speed():
    ts = _run(T=10.0, n=11)
    m = cmp.comparison_metrics(ts, shaft_power=np.full(11, -40.0))
    assert m["effort_basis"] == "shaft_power" and m["control_effort_J"] == pytest.approx(400.0)


def test_fin_at_its_limit_half_the_time_gives_one_half():
    ts = _run(T=10.0, n=11)  # samples held on [k, k+1) s
    limit = math.radians(30.0)
    ts["delta_r"][:5] = limit  # 5 of the 10 s at +limit
    ts["delta_s"][:5] = -limit  # at -limit: the magnitude counts
    ts["delta_b"][5:] = limit  # the last 5 intervals (the final sample has no weight)
    m = cmp.comparison_metrics(ts, limits={"delta_r": limit, "delta_s": limit, "delta_b": limit, "T": 200.0})
    assert m["time_at_limit_delta_r"] == pytest.approx(0.5)
    assert m["time_at_limit_delta_s"] == pytest.approx(0.5)
    assert m["time_at_limit_delta_b"] == pytest.approx(0.5)
    assert m["time_at_limit_T"] == 0.0


def test_fin_activity_is_the_total_variation():
    ts = _run(T=10.0, n=11)
    ts["delta_r"] = np.array([0, 0.1, 0.3, 0.1, 0.1, -0.2, 0, 0, 0, 0, 0.05])
    m = cmp.comparison_metrics(ts)
    assert m["fin_activity_delta_r_rad"] == pytest.approx(0.1 + 0.2 + 0.2 + 0.3 + 0.2 + 0.05)
    assert m["fin_activity_rad"] == pytest.approx(m["fin_activity_delta_r_rad"])  # the other fins stay at 0


def test_euler_error_is_wrapped_and_settling_time_found():
    ts = _run(T=10.0, n=101)
    ts["psi_ref"] = np.full(101, math.pi - 0.01)
    ts["psi"] = np.full(101, -math.pi + 0.01)  # 0.02 rad apart across the +-pi cut
    ts["y"] = np.where(ts["t"] < 4.0, 1.0, 0.0)  # 1 m off until t = 4 s
    m = cmp.comparison_metrics(ts)
    assert m["max_euler_error_rad"] == pytest.approx(0.02, rel=1e-9)
    assert m["settle_time_s"] == pytest.approx(4.0)


def test_start_time_and_nonfinite_samples():
    ts = _run(T=10.0, n=11, offset=(0.0, 2.0, 0.0))
    ts["y"][8:] = ts["y_ref"][8:]  # on the path from t = 8 s
    ts["y"][3] = np.nan
    m = cmp.comparison_metrics(ts, start_time_s=8.0)
    assert m["max_path_error_m"] == 0.0 and m["samples"] == 3 and m["nonfinite_samples"] == 0
    m = cmp.comparison_metrics(ts)
    assert m["nonfinite_samples"] == 1 and m["samples"] == 10
    with pytest.raises(ValueError, match="lacks column"):
        cmp.comparison_metrics({"t": ts["t"]})


def test_step_times_from_stats_or_given():
    times = np.r_[np.full(99, 0.01), 1.0]
    s = cmp.step_time_stats(times)
    assert s["median"] == 0.01 and s["p99"] == pytest.approx(np.percentile(times, 99))
    m = cmp.comparison_metrics(_run(), step_times_s=times)
    assert m["time_per_step_median_s"] == 0.01


def test_simulation_result_input_matches_its_table():
    from auvtrack.simulation import simulate

    res = simulate(np.r_[1.0, np.zeros(11)], duration=2.0, dt=0.1, inputs=[300.0, 0.1, 0, 0])
    a = cmp.comparison_metrics(res)
    b = cmp.comparison_metrics(res.to_dataframe())
    assert a == b
    u, T = res.signal("u"), res.signal("T")
    assert a["control_effort_J"] == pytest.approx(np.sum(np.diff(res.t) * np.abs(T[:-1] * u[:-1])))


def test_remus100_shaft_power_is_torque_times_shaft_speed():
    from auvtrack.models.remus100 import remus100_params, remus100_propeller
    from auvtrack.vehicles.fossen_matrix import load_fossen_matrix_vehicle

    p = remus100_params(load_fossen_matrix_vehicle("remus100-mss"))
    n, U = np.array([0.0, 1000.0, 1300.0]), np.array([0.0, 1.5, 2.0])
    power = cmp.remus100_shaft_power(n, U, p)
    _, K = remus100_propeller(1300.0 / 60.0, 2.0, p)
    assert power[0] == 0.0 and power[2] == pytest.approx(abs(K) * 2 * math.pi * 1300.0 / 60.0)
    assert power[2] > power[1] > 0.0


# ----------------------------------------------------------------------------- properties


@pytest.mark.parametrize("seed", range(4))
def test_polyline_distance_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    m = [2, 5, 40, 300][seed]
    vertices = np.cumsum(rng.normal(size=(m, 3)) * rng.uniform(0.1, 5.0, size=(m, 1)), axis=0)
    points = rng.normal(size=(200, 3)) * 10.0 + vertices.mean(axis=0)
    np.testing.assert_allclose(cmp.polyline_distance(points, vertices), _brute_distance(points, vertices), atol=1e-12)


def test_polyline_distance_properties():
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 60.0, 3001)
    helix = np.stack([20 * np.cos(0.1 * t), 20 * np.sin(0.1 * t), 0.3 * t], axis=1)
    assert np.max(cmp.polyline_distance(helix, helix)) == 0.0  # the vertices lie on it
    mid = 0.5 * (helix[:-1] + helix[1:])
    assert np.max(cmp.polyline_distance(mid, helix)) < 1e-12  # so do the segments' midpoints
    points = rng.normal(size=(300, 3)) * 30.0
    d = cmp.polyline_distance(points, helix)
    assert np.all(d <= np.min(np.linalg.norm(points[:, None] - helix[None], axis=2), axis=1) + 1e-12)
    np.testing.assert_allclose(d[:20], _brute_distance(points[:20], helix), atol=1e-12)
    assert cmp.polyline_distance(points[:3], helix[:1]) == pytest.approx(np.linalg.norm(points[:3] - helix[0], axis=1))
