"""REMUS 100 flies (docs/remus.md): issue #13's REMUS target as a property of 300 s runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from auvtrack.analysis.remus_runs import run_remus
from auvtrack.planning import load_scenario
from auvtrack.vehicles import load_fossen_matrix_vehicle

REPO = Path(__file__).resolve().parents[2]
TARGET_M = 0.02  # issue #13: REMUS 100 full plant, remus-helix, Sec. IV style errors


@pytest.fixture(scope="module")
def helix():
    sc = load_scenario(REPO / "examples" / "remus-helix.toml")
    return sc, sc.plan(), load_fossen_matrix_vehicle(sc.plant_vehicle)


def _run(helix, stage):
    sc, ref, pv = helix
    _, s = run_remus(
        "constrained",
        "full",
        ref,
        design_vehicle=sc.vehicle,
        design_environment=sc.environment,
        plant_vehicle=pv,
        duration=sc.duration_s,
        dt=sc.dt_s,
        stage=stage,
    )
    return s


@pytest.mark.slow
def test_constrained_los_stage_meets_the_remus_target_inside_the_actuator_range(helix):
    s = _run(helix, "los")
    assert s["status"] == "ok" and s["t_end_s"] == pytest.approx(300.0)
    assert s["final_position_error_m"] <= TARGET_M
    assert s["max_abs_fin_cmd_deg"] <= 20.0 + 1e-12 and s["max_abs_shaft_cmd_rpm"] <= 1525.0


@pytest.mark.slow
def test_constrained_default_stage_meets_the_remus_target(helix):
    s = _run(
        helix, None
    )  # the default stage los+ff+ilos since session 7 (stage full stops surge_too_low at 99.4 s: docs/remus.md)
    assert s["status"] == "ok" and s["final_position_error_m"] <= TARGET_M
