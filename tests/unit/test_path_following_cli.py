"""Issue #14's contract, from outside: ``auvtrack simulate examples/remus-alos3d.toml --controller NAME``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from auvtrack.presentation.timeseries import read_timeseries

REPO = Path(__file__).resolve().parents[2]
SCENARIO = str(REPO / "examples" / "remus-alos3d.toml")
WAYPOINTS = np.array(
    [[0.0, 0.0, 0.0], [-20.0, 200.0, 10.0], [-100.0, 600.0, 100.0], [0.0, 950.0, 100.0],
     [200.0, 1300.0, 50.0], [200.0, 1800.0, 50.0], [400.0, 2200.0, 50.0]]
)  # fmt: skip
USUAL = ("variant", "controller", "plant", "status", "t_end_s", "duration_s", "dt_s", "final_position_error_m",
         "max_position_error_m", "rudder_saturated_fraction", "stern_saturated_fraction", "fin_limit_deg",
         "wall_time_s", "provenance")  # fmt: skip


@pytest.fixture
def _run(auvtrack_cli):
    """``auvtrack ARGS`` through ``presentation.cli.main`` in this process (the console script's code; the installed
    script runs as a subprocess in tests/unit/test_console_script.py): the compiled kernels are loaded once."""
    return lambda *args: auvtrack_cli(args)


def _segment_distance(p: np.ndarray) -> np.ndarray:
    """Distance to the polyline, by a second computation (dense samples of each leg, 1 mm apart)."""
    best = np.full(len(p), np.inf)
    for a, b in zip(WAYPOINTS[:-1], WAYPOINTS[1:]):
        n = int(np.linalg.norm(b - a) / 1e-3)
        pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        from scipy.spatial import cKDTree

        best = np.minimum(best, cKDTree(pts).query(p)[0])
    return best


@pytest.mark.slow
def test_alos3d_contract(tmp_path, _run):
    out = tmp_path / "run"
    r = _run("simulate", SCENARIO, "--controller", "alos3d", "--out", str(out), "--duration", "110", "--no-figures")
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "alos3d" / "summary.json").read_text())
    for key in USUAL + ("rms_path_error_m", "max_path_error_m", "rms_polyline_error_m", "time_per_step_s"):
        assert key in s, key
    assert s["status"] == "ok" and s["plant"] == "remus100" and s["t_end_s"] == pytest.approx(110.0)
    tps = s["time_per_step_s"]
    assert 0.0 < tps["median"] <= tps["p99"] < 0.05
    ts = read_timeseries(out / "alos3d")
    import pandas as pd

    frame = pd.read_parquet(out / "alos3d" / "timeseries.parquet")
    for col in ("y_e", "z_e", "waypoint_index", "polyline_error"):
        assert col in frame.columns
    after = frame["waypoint_index"].to_numpy() >= 1
    assert after.any() and not after[0]  # the first switch (MSS: t = 100.55 s) lies in the run
    p = np.column_stack([ts["x"], ts["y"], ts["z"]])[after]
    d = _segment_distance(p)
    assert s["rms_path_error_m"] == pytest.approx(math.sqrt(np.mean(d**2)), abs=1e-6)
    assert s["max_path_error_m"] == pytest.approx(np.max(d), abs=1e-6)
    assert s["rms_polyline_error_m"] == s["rms_path_error_m"]  # alos3d was given the polyline
    ye, ze = frame["y_e"].to_numpy()[after], frame["z_e"].to_numpy()[after]
    assert s["rms_y_e_m"] == pytest.approx(math.sqrt(np.mean(ye**2)), rel=1e-12)
    assert s["rms_z_e_m"] == pytest.approx(math.sqrt(np.mean(ze**2)), rel=1e-12)
    # on the first leg (before the switch) y_e is the signed horizontal distance to the leg's line
    a, b = WAYPOINTS[0], WAYPOINTS[1]
    pi_h = math.atan2(b[1] - a[1], b[0] - a[0])
    before = ~after & (frame["t"].to_numpy() > 1.0)
    ye_geo = -math.sin(pi_h) * (ts["x"][before] - a[0]) + math.cos(pi_h) * (ts["y"][before] - a[1])
    np.testing.assert_allclose(frame["y_e"].to_numpy()[before], ye_geo, atol=1e-9)


@pytest.mark.parametrize(
    "controller,scenario,needle",
    [
        ("corrected", SCENARIO, "path-following scenario"),
        ("alos3d", str(REPO / "examples" / "spline.toml"), "path-following scenario"),
    ],
)
def test_unavailable_combinations_are_one_line_errors(tmp_path, controller, scenario, needle, _run):
    r = _run("simulate", scenario, "--controller", controller, "--out", str(tmp_path / "x"))
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("auvtrack: error: ") and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert needle in r.stderr
    assert not (tmp_path / "x").exists()


def test_constrained_needs_the_tracker_table(tmp_path, _run):
    text = Path(SCENARIO).read_text()
    bare = tmp_path / "no-tracker.toml"
    bare.write_text(text[: text.index("[tracker]")])
    r = _run("simulate", str(bare), "--controller", "constrained", "--out", str(tmp_path / "x"))
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("auvtrack: error: ") and "[tracker]" in r.stderr


@pytest.mark.slow
def test_constrained_contract(tmp_path, _run):
    out = tmp_path / "run"
    r = _run(
        "simulate", SCENARIO, "--controller", "constrained", "--out", str(out), "--duration", "150", "--no-figures"
    )
    assert r.returncode in (0, 1), r.stderr  # 1: the run stopped (a result, reported in the summary)
    s = json.loads((out / "constrained" / "summary.json").read_text())
    for key in USUAL + ("rms_path_error_m", "max_path_error_m", "rms_polyline_error_m", "time_per_step_s"):
        assert key in s, key
    assert s["time_per_step_s"]["median"] > 0.0
    import pandas as pd

    from auvtrack.planning import TurnedWaypointPath

    frame = pd.read_parquet(out / "constrained" / "timeseries.parquet")
    assert {"y_e", "z_e", "path_error", "polyline_error"} <= set(frame.columns)
    t = s["tracker"]
    path = TurnedWaypointPath(
        WAYPOINTS,
        turn_radius_m=t["turn_radius_m"],
        transition_length_m=t["transition_length_m"],
        vertical_blend_m=t["vertical_blend_m"],
    )
    p = frame[["x", "y", "z"]].to_numpy()[::50]
    dense = path.curve_derivatives(np.linspace(0.0, path.horizontal_length_m, 100001))[0]
    from scipy.spatial import cKDTree

    brute = cKDTree(dense).query(p)[0]
    d = frame["path_error"].to_numpy()[::50]
    # the distance to the smooth path: never above the nearest of the dense samples, and above it by at most
    # what a grid of spacing h allows (the foot point is within h/2 of a sample along the curve; the
    # curvature <= 1/R stretches that offset by at most 1 + d/R)
    h = float(np.max(np.linalg.norm(np.diff(dense, axis=0), axis=1)))
    grid = np.sqrt(d**2 + (1.0 + d / t["turn_radius_m"]) * (h / 2) ** 2) - d
    assert np.all(d <= brute + 1e-9) and np.all(brute - d <= grid + 1e-6)
    np.testing.assert_allclose(np.hypot(frame["y_e"], frame["z_e"]), frame["path_error"], rtol=1e-6, atol=1e-6)
    # the distance to the polyline against its samples 1 mm apart, with the same grid bound as above
    dp, brute_p = frame["polyline_error"].to_numpy()[::50], _segment_distance(p)
    assert np.all(dp <= brute_p + 1e-9) and np.all(brute_p - dp <= np.sqrt(dp**2 + 0.5e-3**2) - dp + 1e-9)
