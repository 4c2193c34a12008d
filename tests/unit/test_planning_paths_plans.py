"""Consistent plans of the shipped path examples unchanged by compiling the path evaluation (issue #12 item 6).

``tests/data/planning_paths_numpy_curves.csv`` holds rows of the plans made with the vectorised numpy
evaluation of ``WaypointSpline`` / ``TurnedWaypointPath`` before it was compiled (main 79744d2); the compiled
evaluation repeats its arithmetic except for the order of Newton's last iterations and the spline's polynomial
basis (measured: states within 1e-15 relative, feedforward within 1e-14 relative, all rows).  Tolerance
stated: 1e-10 of each column's scale, far below the planner's own 1e-8 contract for the ODE states."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from auvtrack.planning import load_scenario

DATA = Path(__file__).resolve().parents[1] / "data" / "planning_paths_numpy_curves.csv"
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
RTOL = 1e-10


def _golden() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    rows = [ln.split(",") for ln in DATA.read_text().splitlines() if ln and not ln.startswith("#")][1:]
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for name in sorted({r[0] for r in rows}):
        mine = [r for r in rows if r[0] == name]
        out[name] = (np.array([int(r[1]) for r in mine]), np.array([[float(x) for x in r[2:]] for r in mine]))
    return out


GOLDEN = _golden()


@pytest.mark.parametrize("name", sorted(GOLDEN))
def test_plan_of_path_example_unchanged(name):
    idx, ref = GOLDEN[name]
    r = load_scenario(EXAMPLES / f"{name}.toml").plan()
    assert r.mode == "consistent"
    got = np.hstack([r.state, r.feedforward])[idx]
    scale = np.maximum(1.0, np.max(np.abs(ref), axis=0))
    assert np.all(np.abs(got - ref) <= RTOL * scale), np.max(np.abs(got - ref) / scale)
    assert max(r.report.residuals.values()) <= 1e-12
