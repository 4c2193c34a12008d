"""The controllers side by side in a campaign (issue #14): ``alos3d`` and ``nmpc`` as per-run campaign
controllers on a path-following scenario, next to the trajectory trackers, all judged by path error;
checkpoint/resume keeps working for them."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from auvtrack.campaign import load_campaign_spec, run_campaign, spec_from_dict
from auvtrack.campaign._pathrun import PATH_METRICS, load_path_scenario, run_scenario
from auvtrack.campaign._sampling import sample_run
from auvtrack.errors import ConfigError
from auvtrack.vehicles import PAPER_MODEL_COEFFICIENTS

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TIMING = ("time_per_step_median_s", "time_per_step_p99_s")


def _data(controllers=("alos3d", "constrained"), runs=2, duration=5.0, **sample) -> dict:
    return dict(
        campaign=dict(name="bl", runs=runs, master_seed=3),
        scenario=dict(
            trajectory=str(EXAMPLES / "remus-alos3d.toml"), plant="full", vehicle="remus100-mss",
            design_vehicle="remus100-design", duration_s=duration, dt_s=0.05,
        ),
        controller=[dict(kind=k) for k in controllers],
        sample=dict(
            parameter_error=dict(fraction=0.10, signs="plus"),
            initial_error=dict(signs="random", scale_to_vehicle=True),
            current=dict(speed_m_s={"uniform": [0.0, 0.3]}, direction_deg={"uniform": [0.0, 360.0]}),
            **sample,
        ),
        metrics=dict(envelope_dt_s=1.0),
    )  # fmt: skip


def test_shipped_baselines_spec_has_all_five_controllers():
    spec = load_campaign_spec(EXAMPLES / "campaign-baselines.toml")
    assert spec.path_following and spec.dt_s == 0.05
    assert [c.kind for c in spec.controllers] == ["constrained", "corrected", "pid-los", "alos3d", "nmpc"]


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (lambda d: d["controller"].append(dict(kind="printed")), "does not fly a path-following scenario"),
        (lambda d: d["sample"]["parameter_error"].update(signs="random"), 'signs = "plus"'),
        (lambda d: d["scenario"].update(dt_s=0.01), "dt_s must be the scenario's step 0.05"),
        (lambda d: d["scenario"].update(design_vehicle="nps-auv-ii-paper"), 'design_vehicle = "remus100-design"'),
        (lambda d: d["controller"][0].update(gains="my.toml"), 'file not found|gains = "default"'),
    ],
)
def test_path_campaign_spec_errors(change, match):
    d = _data()
    change(d)
    with pytest.raises(ConfigError, match=match):
        spec_from_dict(d, "bl.toml")


def test_alos3d_and_nmpc_need_a_path_following_scenario():
    d = dict(
        campaign=dict(name="x", runs=1, master_seed=0),
        scenario=dict(duration_s=1.0, plant="full"),
        controller=[dict(kind="constrained"), dict(kind="alos3d")],
    )
    with pytest.raises(ConfigError, match="kind 'alos3d' flies a path-following scenario only"):
        spec_from_dict(d, "x.toml")


def test_each_run_samples_its_start_and_current():
    spec = spec_from_dict(_data(), "bl.toml")
    base = load_path_scenario(spec)
    a, b = (run_scenario(spec, base, sample_run(spec, i, len(PAPER_MODEL_COEFFICIENTS))) for i in (0, 1))
    assert a.duration == 5.0 and a.seed != b.seed
    assert not np.array_equal(a.initial_state, b.initial_state)
    s0 = sample_run(spec, 0, len(PAPER_MODEL_COEFFICIENTS))
    assert np.isclose(a.current.speed, np.hypot(*s0.current_ned_m_s[:2])) and a.current.speed_final == a.current.speed
    # vehicle-scaled: positions by 1.6 / 5.3 of the Sec. IV 0.3 m
    assert np.all(
        np.abs(a.initial_state[6:9] - base.initial_state[6:9]) <= np.array([0.3, 0.3, 0.2]) * 1.6 / 5.3 + 1e-12
    )


def _rows(d: Path) -> pd.DataFrame:
    frames = [pq.read_table(p).to_pandas() for p in sorted((d / "results").glob("batch-*.parquet"))]
    return pd.concat(frames).sort_values(["run_id", "controller"]).reset_index(drop=True)


def test_two_run_baselines_campaign_resumes_after_interruption(tmp_path):
    spec = spec_from_dict(_data(), "bl.toml", base_dir=tmp_path)
    calls = []

    def stop(p):
        calls.append(p)
        if len(calls) == 1:
            raise KeyboardInterrupt

    out = tmp_path / "c"
    with pytest.raises(KeyboardInterrupt):
        run_campaign(spec, out, workers=0, batch_size=1, progress=stop)
    first = _rows(out)
    assert sorted(first.controller) == ["alos3d", "constrained"] and set(first.run_id) == {0}
    outcome = run_campaign(spec, out, workers=0, batch_size=1)
    assert outcome.runs_resumed == 1 and outcome.runs_simulated == 1
    df = _rows(out)
    assert len(df) == 4 and set(df.status) == {"ok"}
    for col in ("run_id", "controller", "status", "final_position_error_m", *PATH_METRICS):
        assert col in df.columns
    assert (df[list(TIMING)].to_numpy() > 0).all()
    # a run is a pure function of (spec, index): run 0 flown again equals the stored one (timings apart)
    from auvtrack.campaign._pathrun import simulate_path_runs

    fresh = pd.DataFrame(simulate_path_runs(spec, [0])).sort_values("controller").reset_index(drop=True)
    stored = df[df.run_id == 0].reset_index(drop=True)
    assert list(fresh.status) == list(stored.status)
    for col in ("final_position_error_m", "max_position_error_m"):
        assert np.array_equal(fresh[col].to_numpy(), stored[col].to_numpy(), equal_nan=True)
    for a, b in zip(fresh.position_error_trace_m, stored.position_error_trace_m):
        assert np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_nan=True)
    assert set(outcome.summary["controllers"]) == {"alos3d", "constrained"}


@pytest.mark.skipif(importlib.util.find_spec("casadi") is None, reason="controller 'nmpc' needs CasADi")
def test_nmpc_is_a_per_run_campaign_controller(tmp_path):
    spec = spec_from_dict(_data(controllers=("nmpc",), runs=1, duration=2.0), "bl.toml", base_dir=tmp_path)
    run_campaign(spec, tmp_path / "n", workers=0)
    (row,) = _rows(tmp_path / "n").to_dict("records")
    assert row["controller"] == "nmpc" and row["status"] == "ok"
    assert row["time_per_step_median_s"] > 0 and np.isfinite(row["final_position_error_m"])


def test_path_campaign_runs_on_a_dask_worker(tmp_path):
    """A path-following spec has no shared references to scatter; on a Dask worker it must run as on
    workers=0 (session 6: ``client.scatter({})`` raised) and store the same numbers."""
    spec = spec_from_dict(_data(controllers=("alos3d",), runs=1, duration=2.0), "bl.toml", base_dir=tmp_path)
    run_campaign(spec, tmp_path / "dask", workers=1)
    run_campaign(spec, tmp_path / "local", workers=0)
    a, b = _rows(tmp_path / "dask"), _rows(tmp_path / "local")
    assert list(a.status) == list(b.status) == ["ok"]
    assert np.array_equal(a.final_position_error_m.to_numpy(), b.final_position_error_m.to_numpy())
