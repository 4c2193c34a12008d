"""Scenario TOML format: examples load and plan, strictness, built-in scenario."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from auvtrack.errors import ConfigError
from auvtrack.planning import (
    CURVE_KINDS,
    ConstantSpeed,
    Helix,
    Sinusoid,
    SpeedProfile,
    StraightLine,
    TurnedWaypointPath,
    WaypointSpline,
    builtin_scenario,
    builtin_scenarios,
    load_scenario,
    scenario_from_dict,
)

REPO = Path(__file__).resolve().parents[2]
# scenario files are the examples with a [curve] table (examples/ also holds other formats, e.g. campaigns)
EXAMPLES = sorted(p for p in (REPO / "examples").glob("*.toml") if "curve" in tomllib.loads(p.read_text()))
TYPES = {
    "helix": Helix,
    "line": StraightLine,
    "sinusoid": Sinusoid,
    "spline": WaypointSpline,
    "waypoint-turns": TurnedWaypointPath,
}


def test_one_example_per_curve_kind():
    assert len(EXAMPLES) >= 6
    kinds = {tomllib.loads(p.read_text())["curve"]["kind"] for p in EXAMPLES}
    assert kinds == set(CURVE_KINDS)
    assert (REPO / "examples" / "paper-helix.toml").exists()


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_examples_load_and_plan(path):
    sc = load_scenario(path)
    kind = tomllib.loads(path.read_text())["curve"]["kind"]
    assert isinstance(sc.curve, TYPES[kind])
    ref = sc.plan(duration=4.0, dt=0.1)
    if sc.mode == "consistent":
        assert max(ref.report.residuals.values()) < 1e-8


def test_example_paper_helix_equals_builtin():
    a = load_scenario(REPO / "examples" / "paper-helix.toml")
    b = builtin_scenario("paper-helix")
    assert a.curve == b.curve and a.mode == b.mode == "paper"
    assert (a.duration_s, a.dt_s, a.fin_limit_rad) == (b.duration_s, b.dt_s, b.fin_limit_rad)
    assert b.curve == Helix(radius_m=70.0, angular_rate_rad_s=0.02, z_rate_m_s=0.3)
    assert b.fin_limit_rad == pytest.approx(math.radians(30.0))
    assert b.environment.density_kg_m3 == 1000.0
    assert builtin_scenarios() == ("paper-helix", "remus-helix")


def _base():
    return {
        "scenario": {"name": "x"},
        "curve": {"kind": "line", "direction": [1.0, 0.0, 0.0]},
        "timing": {"kind": "constant-speed", "speed_m_s": 1.5},
        "plan": {"duration_s": 10.0, "dt_s": 0.5},
    }


def test_minimal_scenario_defaults():
    sc = scenario_from_dict(_base(), "t.toml")
    assert sc.mode == "paper" and sc.timing == ConstantSpeed(speed_m_s=1.5)
    assert sc.vehicle.name == "nps-auv-ii-paper" and sc.fin_limit_rad is None
    assert sc.pitch_margin_rad == pytest.approx(math.radians(5.0))


@pytest.mark.parametrize(
    "table, key", [("curve", "radius"), ("plan", "duraton_s"), ("timing", "speed"), ("scenario", "title")]
)
def test_unknown_key_names_key_and_allowed(table, key):
    data = _base()
    data[table][key] = 1.0
    with pytest.raises(ConfigError, match=rf"t\.toml \[{table}\]: unknown key '{key}'; allowed: .*"):
        scenario_from_dict(data, "t.toml")


def test_unknown_top_level_table():
    data = _base()
    data["gains"] = {}
    with pytest.raises(ConfigError, match="unknown key 'gains'; allowed: curve, plan, scenario, timing"):
        scenario_from_dict(data, "t.toml")


def test_timing_required_and_forbidden():
    data = _base()
    del data["timing"]
    with pytest.raises(ConfigError, match=r"needs a \[timing\] table"):
        scenario_from_dict(data, "t.toml")
    data = _base()
    data["curve"] = {"kind": "helix", "radius_m": 70.0, "angular_rate_rad_s": 0.02}
    with pytest.raises(ConfigError, match=r"remove the \[timing\] table"):
        scenario_from_dict(data, "t.toml")


@pytest.mark.parametrize(
    "change, match",
    [
        (("curve", "kind", "circle"), "'circle' is not one of"),
        (("plan", "mode", "exact"), "'exact' is not one of"),
        (("plan", "dt_s", -1.0), "'dt_s' must be > 0"),
        (("timing", "speed_m_s", "fast"), "'speed_m_s' must be a number"),
        (("plan", "fin_limit_deg", 120.0), "above the maximum 90"),
        (("curve", "direction", [1.0, 0.0]), "list of 3 numbers"),
    ],
)
def test_typed_value_errors(change, match):
    data = _base()
    table, key, value = change
    data[table][key] = value
    with pytest.raises(ConfigError, match=match):
        scenario_from_dict(data, "t.toml")


def test_speed_profile_and_spline_tables():
    data = _base()
    data["curve"] = {"kind": "spline", "waypoints_m": [[0, 0, 0], [30, 5, 1], [60, 0, 2]]}
    data["timing"] = {
        "kind": "speed-profile",
        "initial_speed_m_s": 1.2,
        "change_times_s": [2.0],
        "speeds_m_s": [1.6],
        "max_acceleration_m_s2": 0.05,
    }
    sc = scenario_from_dict(data, "t.toml")
    assert isinstance(sc.timing, SpeedProfile) and sc.timing.speeds_m_s == (1.6,)
    np.testing.assert_array_equal(sc.curve.waypoints_m[1], [30, 5, 1])
    data["curve"]["waypoints_m"] = [[0, 0, 0], [30, 5]]
    with pytest.raises(ConfigError, match="at least 3 points"):
        scenario_from_dict(data, "t.toml")


def test_load_scenario_file_errors(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        load_scenario(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[scenario\nname = 1\n")
    with pytest.raises(ConfigError, match="invalid TOML"):
        load_scenario(bad)
    with pytest.raises(ConfigError, match="unknown built-in scenario 'helix'; built-in: paper-helix"):
        builtin_scenario("helix")
