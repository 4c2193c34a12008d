"""``auvtrack plan --current-speed M_S --current-direction-deg DEG`` (issue #13 item 2), run as the console script.

The CSV written under a current is compared with ``Scenario.plan`` of the same scenario in the same
NED current (the Python API), and with the plan without current (the heading crabs into the current).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from auvtrack.planning import load_scenario

ROOT = Path(__file__).resolve().parents[2]
LINE = ROOT / "examples" / "line.toml"


def test_plan_in_a_current_matches_the_api(tmp_path, auvtrack_run):
    out = tmp_path / "line.csv"
    r = auvtrack_run("plan", str(LINE), "--mode", "consistent", "--current-speed", "0.2", "--current-direction-deg", "90",
             "--duration", "10", "--dt", "0.1", "--out", str(out), "--json")  # fmt: skip
    assert r.returncode == 0, r.stderr
    payload = json.loads(r.stdout)
    np.testing.assert_allclose(payload["current_ned_m_s"], [0.0, 0.2, 0.0], atol=1e-15)
    assert max(payload["report"]["residuals"].values()) <= 1e-8
    header = out.read_text().splitlines()[0].split(",")
    table = np.loadtxt(out, delimiter=",", skiprows=1)

    sc = load_scenario(LINE)
    env = dataclasses.replace(sc.environment, current_ned_m_s=np.array([0.0, 0.2, 0.0]))
    api = dataclasses.replace(sc, environment=env).plan(mode="consistent", duration=10.0, dt=0.1)
    still = sc.plan(mode="consistent", duration=10.0, dt=0.1)
    psi = table[:, header.index("psi")]
    np.testing.assert_allclose(psi, api.state[:, 11], rtol=0, atol=1e-12)
    np.testing.assert_allclose(table[:, header.index("x")], api.state[:, 6], rtol=0, atol=1e-12)
    # the line heads north-east; a current towards the east turns the heading north of the course
    assert np.all(psi < still.state[:, 11] - 0.01)


def test_current_option_errors_are_one_line(tmp_path, auvtrack_run):
    r = auvtrack_run("plan", str(LINE), "--current-direction-deg", "90", "--out", str(tmp_path / "a.csv"))
    assert r.returncode == 2 and r.stderr.startswith("auvtrack: error:") and "--current-speed" in r.stderr
    assert "Traceback" not in r.stderr
    r = auvtrack_run("plan", "examples/remus-helix.toml", "--vehicle", "remus100-mss", "--plant", "full", "--mode",
             "consistent", "--current-speed", "0.1", "--duration", "5", "--dt", "0.1", "--out",
             str(tmp_path / "b.csv"))  # fmt: skip
    assert r.returncode == 2 and "helix in a horizontal current" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
