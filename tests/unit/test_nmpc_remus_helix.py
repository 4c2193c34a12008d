"""``nmpc`` on the REMUS 100 helix (examples/remus-helix.toml, issue #14 item 4): a short run of the
experiment of ``auvtrack simulate ... --vehicle remus100-mss --plant full --controller nmpc --initial-error
section-iv`` (analysis/nmpc_remus_helix.py) keeps the limits, solves every QP and closes the initial error."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auvtrack.errors import ConfigError

ca = pytest.importorskip("casadi", reason="controller 'nmpc' needs CasADi (pip install 'auvtrack[nmpc]')")

from auvtrack.analysis.nmpc_remus_helix import fly_remus_nmpc
from auvtrack.analysis.reproduction import TIMESERIES_COLUMNS
from auvtrack.planning import load_scenario
from auvtrack.presentation._vehicle import apply_vehicle
from auvtrack.vehicles import load_any_vehicle

SCENARIO = Path(__file__).resolve().parents[2] / "examples" / "remus-helix.toml"


def _scenario() -> object:
    return apply_vehicle(load_scenario(SCENARIO), "remus100-mss", "full", flown_families=("fossen-matrix",))


def test_short_helix_run_closes_the_section_iv_error_within_the_limits() -> None:
    """4 s (41 NMPC steps at 0.1 s, plant RK4 at the scenario's 0.01 s): status ok, no QP failure, fins within
    20 deg and 30 deg/s, shaft within [0, 1525] rpm; the position error falls from the vehicle-scaled
    Sec. IV error (0.141 m) to below 0.05 m (measured 5 s run of the CLI: 0.025 m)."""
    pv = load_any_vehicle("remus100-mss")
    ts, s = fly_remus_nmpc(
        _scenario(), pv, "full", 4.0, 0.01, None, 10.0, "plus", None, False, jit=False, compiled=False
    )
    assert s["status"] == "ok" and s["qp_failures"] == 0 and s["time_per_step_s"]["steps"] == 41
    assert set(TIMESERIES_COLUMNS) <= set(ts) and len(ts["t"]) == 401
    e0 = math.dist([ts["x"][0], ts["y"][0], ts["z"][0]], [ts["x_ref"][0], ts["y_ref"][0], ts["z_ref"][0]])
    assert e0 == pytest.approx(s["max_position_error_m"], rel=1e-9) and 0.1 < e0 < 0.2
    assert s["final_position_error_m"] < 0.05
    fin = math.radians(20.0)
    assert np.max(np.abs(ts["delta_r"])) <= fin + 1e-12 and np.max(np.abs(ts["delta_s"])) <= fin + 1e-12
    assert 0.0 <= np.min(ts["n_rpm"]) and np.max(ts["n_rpm"]) <= 1525.0 + 1e-9
    assert s["max_fin_cmd_rate_deg_s"] <= 30.0 * (1 + 1e-9)
    assert {"median", "p99"} <= set(s["time_per_step_s"]) and s["claims"] == []


def test_nmpc_on_the_design_plant_is_refused() -> None:
    with pytest.raises(ConfigError, match="--plant full"):
        fly_remus_nmpc(
            _scenario(), load_any_vehicle("remus100-mss"), "design", 1.0, 0.01, None, 10.0, "plus", None, False
        )
