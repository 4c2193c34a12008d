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
import dataclasses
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


N_SEEDS = 8
"""Independent-noise runs averaged: over 12 seeds the RMS of y_e after the first waypoint scatters by
7 % (one standard deviation; the z_e RMS by 0.15 %), so one seed may fall outside 10 % of the single
Octave run by chance; the mean of 8 seeds has a standard error of about 2.5 %, a quarter of the
tolerance."""


@pytest.fixture(scope="module")
def seeded(scenario):
    return [run_path_following_scenario(dataclasses.replace(scenario, seed=s)) for s in range(1, N_SEEDS + 1)]


@pytest.fixture(scope="module")
def replay(scenario):
    noise = np.loadtxt(DATA / "octave_randn_state1_draws.csv.gz", delimiter=",")
    return run_path_following_scenario(scenario, noise=noise, kinematics="quaternion")


def _metrics(run) -> dict[str, float]:
    return path_error_metrics(run.signal("y_e"), run.signal("z_e"), run.signal("waypoint_index"))


def test_path_error_rms_after_the_first_waypoint_within_10_percent_of_mss(seeded) -> None:
    """The issue's target, with independent noise (numpy seeds 1..8 against Octave's randn state 1)."""
    mss = _octave_metrics("quaternion")
    ours = [_metrics(r) for r in seeded]
    assert np.mean([m["rms_y_e_m"] for m in ours]) == pytest.approx(mss["rms_y_e_m"], rel=0.10)
    assert np.mean([m["rms_z_e_m"] for m in ours]) == pytest.approx(mss["rms_z_e_m"], rel=0.10)
    # z_e hardly depends on the horizontal current's noise: every single run is within 10 %
    for m in ours:
        assert m["rms_z_e_m"] == pytest.approx(mss["rms_z_e_m"], rel=0.10)
        assert m["max_abs_z_e_m"] == pytest.approx(mss["max_abs_z_e_m"], rel=0.10)
        assert m["max_abs_y_e_m"] == pytest.approx(mss["max_abs_y_e_m"], rel=0.10)


def test_all_waypoints_reached_at_the_mss_times(seeded) -> None:
    """Switch times within 1 s (about 2 m of travel) of MSS's despite the different current noise."""
    mss = _octave_metrics("quaternion")
    expected = [mss["first_switch_time_s"]] + [mss[f"switch_time_wp{j}_s"] for j in range(3, 8)]
    for run in seeded:
        k = run.signal("waypoint_index")
        times = [float(run.t[np.argmax(k >= j)]) for j in range(1, 7)]
        assert times == pytest.approx(expected, abs=1.0)


def test_replay_with_octaves_draws_is_the_mss_run(replay) -> None:
    """Same current noise, same (quaternion) integration scheme: the runs coincide.

    Measured (2026-12-15): positions within 1.2e-6 m over 1400 s, RMS of y_e within 1e-7 relative.
    Differences come from the draws rounded to 6 digits (current differs by <= 1.2e-7 per step) and
    floating-point order; the tolerances below leave a factor of about 100.
    """
    ref = _csv("mss_remus100_alos3d_demo.csv")
    idx = np.rint(ref["t"] / 0.05).astype(int)
    assert np.array_equal(replay.t[idx], ref["t"])
    assert np.array_equal(replay.signal("waypoint_index")[idx], ref["waypoint_index"])
    for j, name in enumerate(("x", "y", "z")):
        np.testing.assert_allclose(replay.x[idx, 6 + j], ref[name], rtol=0, atol=1e-4)
    for j, name in enumerate(("u", "v", "w")):
        np.testing.assert_allclose(replay.x[idx, j], ref[name], rtol=0, atol=1e-5)
    for j, name in enumerate(("phi", "theta", "psi")):
        np.testing.assert_allclose(replay.x[idx, 9 + j], ref[name], rtol=0, atol=1e-6)
    for name in ("y_e", "z_e"):
        np.testing.assert_allclose(replay.signal(name)[idx], ref[name], rtol=0, atol=1e-4)
    for name in ("alpha_c_hat", "beta_c_hat"):
        np.testing.assert_allclose(replay.signal(name)[idx], ref[name], rtol=0, atol=1e-6)
    for j, name in enumerate(("delta_r", "delta_s", "n_rpm")):
        np.testing.assert_allclose(replay.u[idx, j], ref[name], rtol=0, atol=1e-5)
    ours, mss = _metrics(replay), _octave_metrics("quaternion")
    for key in ("rms_y_e_m", "max_abs_y_e_m", "rms_z_e_m", "max_abs_z_e_m"):
        assert ours[key] == pytest.approx(mss[key], rel=1e-5)


def test_replay_of_the_first_300_s_with_euler_angles_and_rk4_is_the_mss_run(scenario) -> None:
    """MSS's other kinematics option (RK4 on the Euler angles), first 300 s (Octave is slow).

    Measured: positions within 3.5e-9 m, Euler angles within 2.2e-10 rad; tolerances leave ~1000.
    """
    short = dataclasses.replace(scenario, duration=300.0)
    noise = np.loadtxt(DATA / "octave_randn_state1_draws.csv.gz", delimiter=",")[:6001]
    run = run_path_following_scenario(short, noise=noise, kinematics="euler")
    ref = _csv("mss_remus100_alos3d_demo_euler_300s.csv")
    idx = np.rint(ref["t"] / 0.05).astype(int)
    assert idx[-1] == run.t.size - 1
    assert np.array_equal(run.signal("waypoint_index")[idx], ref["waypoint_index"])
    for j, name in enumerate(("u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi")):
        np.testing.assert_allclose(run.x[idx, j], ref[name], rtol=0, atol=1e-6, err_msg=name)
    for name in ("y_e", "z_e", "alpha_c_hat", "beta_c_hat"):
        np.testing.assert_allclose(run.signal(name)[idx], ref[name], rtol=0, atol=1e-6, err_msg=name)
