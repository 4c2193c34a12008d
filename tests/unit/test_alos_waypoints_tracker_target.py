"""Issue #14's third target, from outside: the trajectory tracker ``constrained`` flies the ALOS demo's waypoints
(``examples/remus-alos3d.toml``: full REMUS 100 plant, MSS current, 1400 s) as a smooth path with an RMS path error
to that path at least 5 times smaller than the same algorithm in MSS (ALOS3D on the polyline) gives.

The reference is external: MSS's own run of ``SIMremus100.m`` (``tests/data/mss_remus100_alos3d_demo_metrics.csv``,
quaternion kinematics, Octave seed 1), whose path error is the distance to the polyline, sqrt(y_e^2 + z_e^2);
our ``alos3d`` reproduces it within 10 % (tests/reference/test_remus_alos3d_demo.py)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow


def _mss_rms_path_error_m() -> float:
    with open(REPO / "tests" / "data" / "mss_remus100_alos3d_demo_metrics.csv", newline="") as f:
        row = next(r for r in csv.DictReader(f) if r["kinematics_is_quaternion"] == "1")
    return math.hypot(float(row["rms_y_e_m"]), float(row["rms_z_e_m"]))


def test_constrained_on_the_smooth_waypoint_path_is_5_times_closer_than_mss_alos3d(tmp_path, auvtrack_cli):
    out = tmp_path / "run"
    r = auvtrack_cli(["simulate", str(REPO / "examples" / "remus-alos3d.toml"), "--controller", "constrained",
                      "--out", str(out), "--no-figures"])  # fmt: skip
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "constrained" / "summary.json").read_text())
    assert s["status"] == "ok" and s["t_end_s"] == pytest.approx(1400.0)
    mss = _mss_rms_path_error_m()
    assert 0.3 < mss < 0.4  # the reference row itself (MSS: y_e 0.320 m, z_e 0.113 m RMS)
    assert 5.0 * s["rms_path_error_m"] <= mss
