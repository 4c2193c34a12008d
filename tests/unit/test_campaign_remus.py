"""Campaigns on the REMUS 100 (issue #12 "campaigns"): the spec names its vehicle and plant, the campaign
flies the full plant the registry resolves for the vehicle's family (``simulate_batch(plant="full")``:
``simulation/batch_fossen.py``), through the CLI, and resumes after an interruption bit-for-bit."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from auvtrack.campaign import load_campaign_spec, plan_references, run_campaign, spec_from_dict
from auvtrack.campaign._plant import campaign_plant
from auvtrack.campaign._run import build_run
from auvtrack.errors import ConfigError
from auvtrack.simulation import Output
from auvtrack.simulation.simulate import run_simulation

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _spec_text(runs=2, duration=4.0, controllers=("constrained", "corrected", "pid-los"), scenario_extra="") -> str:
    ctrl = "\n".join(f'[[controller]]\nkind = "{k}"\n' for k in controllers)
    return f"""
[campaign]
name = "remus-test"
runs = {runs}
master_seed = 7

[scenario]
trajectory = "{EXAMPLES / "remus-helix.toml"}"
plan_mode = "consistent"
plant = "full"
vehicle = "remus100-mss"
design_vehicle = "remus100-design"
duration_s = {duration}
dt_s = 0.01
{scenario_extra}

{ctrl}

[sample.initial_error]
signs = "random"
scale = {{ uniform = [0.0, 1.0] }}
scale_to_vehicle = true

[sample.current]
speed_m_s = {{ uniform = [0.0, 0.3] }}
direction_deg = {{ uniform = [0.0, 360.0] }}

[metrics]
envelope_dt_s = 1.0
"""


def _write(tmp_path: Path, text: str, name: str = "spec.toml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_shipped_remus_spec_resolves_the_remus_plant_through_the_registry():
    spec = load_campaign_spec(EXAMPLES / "campaign-remus.toml")
    assert (spec.vehicle, spec.plant, spec.design_vehicle) == ("remus100-mss", "full", "remus100-design")
    assert spec.fin_limit_deg == 20.0  # the vehicle file's fins (the REMUS plant limits them itself)
    assert [c.kind for c in spec.controllers] == ["constrained", "corrected", "pid-los"]
    cp = campaign_plant(spec)
    assert cp.definition.name == "remus100" and cp.definition.batch is not None
    assert cp.vehicle.family == "fossen-matrix" and cp.design.family == "paper6"


def test_remus_campaign_through_the_cli_writes_the_parquet_contract(tmp_path, auvtrack_cli):
    spec = _write(tmp_path, _spec_text())
    out = tmp_path / "run"
    r = auvtrack_cli(["campaign", str(spec), "--out", str(out), "--workers", "0", "--no-figures", "--no-report", "-q"])
    assert r.returncode == 0, r.stderr
    files = sorted((out / "results").glob("batch-*.parquet"))
    for p in files:
        names = pq.read_table(p).column_names
        assert all(col in names for col in ("run_id", "controller", "status", "final_position_error_m"))
    import pandas as pd

    df = pd.concat([pq.read_table(p).to_pandas() for p in files])
    assert sorted(zip(df.run_id, df.controller)) == sorted(
        (i, c) for i in range(2) for c in ("constrained", "corrected", "pid-los")
    )
    assert set(df.status) <= {"ok", "diverged", "surge_too_low", "nonfinite", "singular_attitude"}
    # the shaft and fins sent never leave the REMUS's own range (1525 rpm, 20 deg)
    assert (df.max_abs_shaft_cmd_rpm <= 1525.0 + 1e-9).all() and (df.max_abs_fin_cmd_deg <= 20.0 + 1e-9).all()


def test_a_campaign_row_is_the_single_run_simulator_on_the_same_run(tmp_path):
    """Cross-check: run 1 of the campaign (batch loop) against simulate(plant="full") of the same x0,
    controller and constant current (the single-run REMUS loop)."""
    spec = load_campaign_spec(_write(tmp_path, _spec_text(controllers=("constrained",))))
    refs = plan_references(spec)
    from auvtrack.campaign import simulate_runs

    row = [r for r in simulate_runs(spec, [1], refs) if r["controller"] == "constrained"][0]
    cp = campaign_plant(spec)
    sample, x0, vehicle, env, ctrl = build_run(spec, 1, refs, spec.controllers[0], plant=cp)
    res = run_simulation(
        np.tile(sample.current_ned_m_s, (spec.n_steps + 1, 1)), x0, plant="full", vehicle=vehicle, controller=ctrl,
        reference=refs[0], duration=spec.duration_s, dt=spec.dt_s, output=Output(raise_on_failure=False),
    )  # fmt: skip
    final = float(np.linalg.norm(res.x[-1, 6:9] - refs[0].state[spec.n_steps, 6:9]))
    assert row["status"] == res.status.value == "ok"
    assert row["final_position_error_m"] == final
    assert row["max_position_error_m"] == res.stats["max_position_error_m"]
    # the vehicle-scaled Sec. IV error: positions scaled by 1.6 / 5.3 (at most 0.3 m * 1.6/5.3 here)
    assert np.all(np.abs(x0[6:9] - refs[0].state[0, 6:9]) <= np.array([0.3, 0.3, 0.2]) * 1.6 / 5.3 + 1e-12)


def test_vehicle_by_path_flies_the_same_runs(tmp_path):
    from importlib import resources

    src = resources.files("auvtrack.vehicles.data").joinpath("remus100-mss.toml").read_text(encoding="utf-8")
    (tmp_path / "my-remus.toml").write_text(src, encoding="utf-8")
    text = _spec_text(runs=1, duration=2.0, controllers=("corrected",))
    a = load_campaign_spec(_write(tmp_path, text, "a.toml"))
    b = load_campaign_spec(
        _write(tmp_path, text.replace('vehicle = "remus100-mss"', 'vehicle = "my-remus.toml"'), "b.toml")
    )
    assert a.hash() != b.hash() and dict(b.file_digests)["vehicle"]
    from auvtrack.campaign import simulate_runs

    ra, rb = simulate_runs(a, [0], plan_references(a)), simulate_runs(b, [0], plan_references(b))
    assert ra[0]["final_position_error_m"] == rb[0]["final_position_error_m"]


@pytest.mark.parametrize(
    ("scenario", "match"),
    [
        (
            'plant = "full"\nvehicle = "nps-auv-ii-paper"',
            "model \\(6\\) vehicle \\(family paper6\\): it has no full plant",
        ),
        ('plant = "paper"\nvehicle = "remus100-mss"', 'not a model \\(6\\) vehicle: use plant = "full"'),
        ('plant = "full"\nvehicle = "remus100-mss"', "key 'design_vehicle' is required"),
        ('plant = "full"\nvehicle = "no-such-auv"', "neither a shipped vehicle"),
        (
            'plant = "full"\nvehicle = "remus100-mss"\ndesign_vehicle = "remus100-design"\nfin_limit_deg = 25.0',
            "limits its fins itself",
        ),
        (
            'plant = "full"\nvehicle = "remus100-mss"\ndesign_vehicle = "remus100-mss"',
            "must be a model \\(6\\) vehicle",
        ),
    ],
)
def test_vehicle_and_plant_errors_name_the_key(scenario, match):
    data = dict(
        campaign=dict(name="x", runs=1, master_seed=0),
        scenario=dict(duration_s=1.0),
        controller=[dict(kind="corrected")],
    )
    import tomllib

    data["scenario"].update(tomllib.loads(scenario))
    with pytest.raises(ConfigError, match=match):
        spec_from_dict(data, "spec.toml")


def test_interrupted_remus_campaign_resumes_bit_for_bit(tmp_path):
    spec = load_campaign_spec(
        _write(tmp_path, _spec_text(runs=3, duration=2.0, controllers=("constrained", "pid-los")))
    )
    clean = run_campaign(spec, tmp_path / "clean", workers=0, batch_size=1)

    calls = []

    def stop_after_first(p):
        calls.append(p)
        if len(calls) == 1:
            raise KeyboardInterrupt

    out = tmp_path / "interrupted"
    with pytest.raises(KeyboardInterrupt):
        run_campaign(spec, out, workers=0, batch_size=1, progress=stop_after_first)
    assert len(list((out / "results").glob("batch-*.parquet"))) == 1
    resumed = run_campaign(spec, out, workers=0, batch_size=1)
    assert resumed.runs_resumed == 1 and resumed.runs_simulated == 2
    import pandas as pd

    def rows(d):
        frames = [pq.read_table(p).to_pandas() for p in sorted((d / "results").glob("*.parquet"))]
        return pd.concat(frames).sort_values(["run_id", "controller"]).reset_index(drop=True)

    pd.testing.assert_frame_equal(rows(tmp_path / "clean"), rows(out))
    assert clean.summary["controllers"].keys() == resumed.summary["controllers"].keys()
    shutil.rmtree(tmp_path / "clean")


def test_design_plant_flies_model_6_with_the_design_vehicle():
    data = dict(
        campaign=dict(name="x", runs=1, master_seed=0),
        scenario=dict(
            duration_s=1.0, plant="design", vehicle="remus100-mss", design_vehicle="remus100-design",
            trajectory=str(EXAMPLES / "remus-helix.toml"), plan_mode="consistent",
        ),
        controller=[dict(kind="corrected")],
    )  # fmt: skip
    spec = spec_from_dict(data, "spec.toml")
    cp = campaign_plant(spec)
    assert cp.name == "paper" and cp.vehicle.name == "remus100-design" and spec.fin_limit_deg == 20.0
    spec = dataclasses.replace(spec, duration_s=1.0)
    from auvtrack.campaign import simulate_runs

    (row,) = simulate_runs(spec, [0], plan_references(spec))
    assert row["status"] == "ok" and np.isfinite(row["final_position_error_m"])
