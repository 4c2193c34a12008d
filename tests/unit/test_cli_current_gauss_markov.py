"""Gauss-Markov ocean current on the CLI (issue #13 item 2): ``simulate`` and ``reproduce``
``--current-model gauss-markov`` with its time constant, noise intensities and seed, in the plant only.

Checked: a seeded run is reproducible and another seed gives another run; the process's draws reach the plant
(the time series differs from still water, and a zero-noise Gauss-Markov current is bit-for-bit the constant
current of the same mean speed and direction: two code paths, one current); the options and the drawn
current are recorded in summary.json; bad values are one-line errors with exit code 2 and nothing written.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

DURATION = "4"
FAST = ("--format", "csv", "--no-figures", "--no-report", "-q", "--duration", DURATION)
GM = (
    "--current-model", "gauss-markov", "--current-speed", "0.2", "--current-direction-deg", "45",
    "--current-time-constant", "20", "--current-speed-noise", "0.02", "--current-direction-noise-deg", "3",
)  # fmt: skip


def _simulate(auvtrack_cli, repo_root, out: Path, *args: str):
    scenario = str(repo_root / "examples" / "remus-helix.toml")
    return auvtrack_cli(
        ["simulate", scenario, "--vehicle", "remus100-mss", "--plant", "full", "--controller", "corrected",
         "--initial-error", "section-iv", "--out", str(out), *FAST, *args]
    )  # fmt: skip


def _series(out: Path, controller: str = "corrected") -> np.ndarray:
    return pd.read_csv(out / controller / "timeseries.csv").to_numpy()


def _summary(out: Path, controller: str = "corrected") -> dict:
    return json.loads((out / controller / "summary.json").read_text(encoding="utf-8"))


def test_seeded_gauss_markov_runs_are_reproducible_and_seeds_differ(tmp_path, repo_root, auvtrack_cli):
    runs = {}
    for name, seed in (("a", "7"), ("b", "7"), ("c", "8"), ("still", None)):
        args = () if seed is None else (*GM, "--current-seed", seed)
        r = _simulate(auvtrack_cli, repo_root, tmp_path / name, *args)
        assert r.returncode in (0, 1), r.stderr
        runs[name] = _series(tmp_path / name)
    assert np.array_equal(runs["a"], runs["b"], equal_nan=True)
    assert not np.array_equal(runs["a"], runs["c"], equal_nan=True)
    assert not np.array_equal(runs["a"], runs["still"], equal_nan=True)
    rec = _summary(tmp_path / "a")["current"]
    assert rec["model"] == "gauss-markov" and rec["seed"] == 7
    assert rec["speed_m_s"] == 0.2 and rec["direction_deg"] == 45.0
    assert rec["speed_time_constant_s"] == rec["direction_time_constant_s"] == 20.0
    assert rec["speed_noise_m_s_sqrt_s"] == 0.02 and rec["direction_noise_deg_sqrt_s"] == 3.0
    assert "current" not in _summary(tmp_path / "still")


def test_zero_noise_gauss_markov_is_the_constant_current(tmp_path, repo_root, auvtrack_cli):
    # V_c stays at its mean and beta_c at its mean when both noises are 0: the same NED current as the constant
    # one, built by another function (models.currents.current_ned_from_speed_direction): the same run, bit for bit
    gm = ("--current-model", "gauss-markov", "--current-speed", "0.3", "--current-direction-deg", "120",
          "--current-time-constant", "5", "--current-seed", "3")  # fmt: skip
    const = ("--current-speed", "0.3", "--current-direction-deg", "120")
    for name, args in (("gm", gm), ("const", const)):
        r = _simulate(auvtrack_cli, repo_root, tmp_path / name, *args)
        assert r.returncode in (0, 1), r.stderr
    assert np.array_equal(_series(tmp_path / "gm"), _series(tmp_path / "const"), equal_nan=True)
    assert _summary(tmp_path / "const")["current"]["model"] == "constant"


def test_reproduce_flies_the_seeded_current_on_the_plant_vehicle(tmp_path, auvtrack_cli):
    base = ["reproduce", "--vehicle", "remus100-mss", "--plant", "full", "--controller", "pid-los", *FAST, *GM]
    got = []
    for name, seed in (("a", "11"), ("c", "12")):  # same-seed reproducibility: the simulate test (same runner)
        r = auvtrack_cli([*base, "--current-seed", seed, "--out", str(tmp_path / name)])
        assert r.returncode in (0, 1), r.stderr
        got.append(_series(tmp_path / name, "pid-los"))
    assert not np.array_equal(got[0], got[1], equal_nan=True)
    assert _summary(tmp_path / "a", "pid-los")["current"]["seed"] == 11


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("--current-model", "gauss-markov", "--current-speed", "0.2"), "needs --current-time-constant"),
        ((*GM[:-6], "--current-time-constant", "0"), "--current-time-constant must be > 0"),
        ((*GM[:-6], "--current-time-constant", "nan"), "--current-time-constant must be > 0"),
        ((*GM[:-4], "--current-speed-noise", "-0.1"), "--current-speed-noise must be >= 0"),
        ((*GM, "--current-direction-time-constant", "-2"), "--current-direction-time-constant must be > 0"),
        ((*GM, "--current-speed-max", "0.1"), "--current-speed-max must be in"),
        (("--current-speed", "0.2", "--current-seed", "3"), "--current-seed applies to --current-model gauss-markov"),
        (("--current-speed", "0.2", "--current-time-constant", "3"), "applies to --current-model gauss-markov"),
        (("--current-speed", "-0.2"), "--current-speed must be >= 0"),
        (("--current-speed", "9"), "--current-speed must be <= 5"),
        (("--current-direction-deg", "inf", "--current-speed", "0.1"), "--current-direction-deg must be finite"),
        (("--plant", "design", *GM), "takes a constant current only"),
    ],
)
def test_bad_current_values_are_one_line_errors(tmp_path, repo_root, auvtrack_cli, args, needle):
    out = tmp_path / "out"
    r = _simulate(auvtrack_cli, repo_root, out, *args)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert r.stderr.startswith("auvtrack: error: ") and r.stderr.count("\n") == 1, r.stderr
    assert needle in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--builtin", "paper-helix", *GM],
        ["reproduce", "--controller", "corrected", *GM],
        ["reproduce", "--plant", "full", "--controller", "constrained", *GM],
    ],
)
def test_plants_without_a_grid_current_refuse_gauss_markov(tmp_path, auvtrack_cli, argv):
    out = tmp_path / "out"
    r = auvtrack_cli([*argv, "--out", str(out), *FAST])
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert r.stderr.startswith("auvtrack: error: ") and r.stderr.count("\n") == 1, r.stderr
    assert "gauss-markov" in r.stderr
    assert not out.exists()


def test_installed_command_runs_a_seeded_gauss_markov_current(tmp_path, repo_root, auvtrack_cli, auvtrack_script):
    script = auvtrack_script
    scenario = str(repo_root / "examples" / "remus-helix.toml")
    argv = ["simulate", scenario, "--vehicle", "remus100-mss", "--plant", "full", "--controller", "pid-los",
            *FAST, *GM, "--current-seed", "5"]  # fmt: skip
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [str(script), *argv, "--out", str(tmp_path / "sub")], capture_output=True, text=True, env=env, timeout=600
    )
    assert proc.returncode in (0, 1), proc.stderr
    inproc = auvtrack_cli([*argv, "--out", str(tmp_path / "in")])
    assert inproc.returncode == proc.returncode, inproc.stderr
    assert np.array_equal(_series(tmp_path / "sub", "pid-los"), _series(tmp_path / "in", "pid-los"), equal_nan=True)
    bad = subprocess.run(
        [str(script), *argv[:-2], "--current-seed", "-1", "--out", str(tmp_path / "bad")],
        capture_output=True, text=True, env=env, timeout=600,
    )  # fmt: skip
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert not (tmp_path / "bad").exists()
