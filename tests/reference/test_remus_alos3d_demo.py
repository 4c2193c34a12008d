"""The MSS ALOS demo (SIMremus100.m, control method 4) reproduced: auvtrack's ``alos3d`` on the REMUS 100
against MSS's own algorithm run in GNU Octave (tests/data/mss_remus100_alos3d_demo*.csv, README).

Two comparisons:

* **Statistics, independent noise** (the issue's target): our run with the scenario's numpy seed
  against the Octave run with ``randn("state", 1)``.  The current's random walk (sigma 0.001 rad and
  0.002 m/s per 0.05 s step) is drawn by different generators, so the two runs see different
  currents after 500 s and their path-error RMS can only agree statistically.  10 % is the issue's
  tolerance; it is wide compared with what the model and algorithm contribute (the replay below
  agrees far closer) and narrow compared with what a wrong controller or plant would give.
* **Replay, same noise**: our run fed with Octave's own draws (tests/data/octave_randn_state1_draws.csv.gz)
  and the same integration scheme as the Octave run: the trajectories must coincide sample by sample,
  to the tolerances stated in the test (differences: floating-point order, rounded draws).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from auvtrack.simulation.path_following import path_error_metrics
from auvtrack.simulation.path_following_scenario import load_path_following_scenario, run_path_following_scenario

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
pytestmark = pytest.mark.slow


def _csv(name: str) -> dict[str, np.ndarray]:
    with (DATA / name).open() as fh:
        rows = list(csv.reader(fh))
    body = np.array(rows[1:], dtype=float)
    return {h: body[:, i] for i, h in enumerate(rows[0])}


def _octave_metrics(kinematics: str) -> dict[str, float]:
    rows = _csv("mss_remus100_alos3d_demo_metrics.csv")
    i = int(np.flatnonzero(rows["kinematics_is_quaternion"] == (kinematics == "quaternion"))[0])
    return {k: float(v[i]) for k, v in rows.items()}


@pytest.fixture(scope="module")
def scenario():
    return load_path_following_scenario(ROOT / "examples" / "remus-alos3d.toml")
