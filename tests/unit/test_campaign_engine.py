"""Campaign engine: identical results whatever the workers (Dask) or the batch size; interrupted
campaigns resume with no run lost or repeated; a changed spec is refused; failures are results."""

import json
import os
import signal
import subprocess

import pandas as pd
import pytest
from click.testing import CliRunner

from auvtrack.campaign import CampaignStore, load_campaign_spec, run_campaign
from auvtrack.errors import ConfigError

SPEC = """
[campaign]
name = "engine-test"
runs = {runs}
master_seed = 11
[scenario]
duration_s = {duration}
dt_s = 0.01
divergence_m = 5.0
[[controller]]
name = "bs"
kind = "printed"
[[controller]]
name = "pid"
kind = "pid-los"
[sample.parameter_error]
fraction = {{uniform = [0.0, 0.2]}}
signs = "random"
[sample.initial_error]
signs = "random"
scale = {{uniform = [0.5, 3.0]}}
[sample.current]
speed_m_s = {{uniform = [0.0, 0.2]}}
direction_deg = {{uniform = [0.0, 360.0]}}
[metrics]
envelope_dt_s = 0.5
"""


def _spec(tmp_path, runs=6, duration=8.0, name="c.toml"):
    p = tmp_path / name
    p.write_text(SPEC.format(runs=runs, duration=duration))
    return load_campaign_spec(p), p


def _summary(d):
    s = json.loads((d / "summary.json").read_text())
    s.pop("started_at")
    return s


def test_same_results_with_1_and_2_workers_and_two_batch_sizes(tmp_path, campaign_table):
    spec, _ = _spec(tmp_path)
    run_campaign(spec, tmp_path / "w1", workers=1, batch_size=4)
    run_campaign(spec, tmp_path / "w2", workers=2, batch_size=2)
    run_campaign(spec, tmp_path / "loop", workers=0, batch_size=5)
    a, b, c = (campaign_table(tmp_path / d) for d in ("w1", "w2", "loop"))
    assert len(a) == 2 * spec.runs and sorted(set(a["run_id"])) == list(range(spec.runs))
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    pd.testing.assert_frame_equal(a, c, check_exact=True)
    assert len(list((tmp_path / "w2" / "results").glob("*.parquet"))) == 3
    assert _summary(tmp_path / "w1") == _summary(tmp_path / "w2") == _summary(tmp_path / "loop")
    # every run has a simulator status and a message when not ok (failures are results, not errors)
    s = _summary(tmp_path / "w1")
    assert s["runs_total"] == spec.runs and s["runs_ok"] + s["runs_failed"] == spec.runs
    assert set(a["status"]) <= {"ok", "diverged", "surge_too_low", "singular_attitude", "nonfinite"}
    assert (a["message"] != "").sum() == (a["status"] != "ok").sum()


class _Stop(Exception):
    pass


def test_injected_interrupt_then_resume_gives_the_uninterrupted_result(tmp_path, campaign_table):
    spec, _ = _spec(tmp_path, runs=8)
    run_campaign(spec, tmp_path / "full", workers=0, batch_size=2)
    seen = []

    def stop_after_two(p):
        seen.append(p.runs_done)
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_campaign(spec, tmp_path / "cut", workers=1, batch_size=2, progress=stop_after_two)
    store = CampaignStore(tmp_path / "cut")
    assert len(store.batch_files()) == 2 and len(store.done_run_ids()) == 4
    assert not (tmp_path / "cut" / "summary.json").exists()
    out = run_campaign(spec, tmp_path / "cut", workers=0, batch_size=3)
    assert out.runs_resumed == 4 and out.runs_simulated == 4
    pd.testing.assert_frame_equal(campaign_table(tmp_path / "cut"), campaign_table(tmp_path / "full"), check_exact=True)
    assert _summary(tmp_path / "cut") == _summary(tmp_path / "full")
    assert len(json.loads((tmp_path / "cut" / "manifest.json").read_text())["sessions"]) == 2
    again = run_campaign(spec, tmp_path / "cut", workers=0)  # nothing left: nothing run twice
    assert again.runs_simulated == 0 and len(campaign_table(tmp_path / "cut")) == 2 * spec.runs


def test_sigkill_mid_campaign_then_resume(tmp_path, campaign_process, campaign_table):
    spec, path = _spec(tmp_path, runs=60, duration=100.0)
    out = tmp_path / "killed"
    proc = campaign_process(path, out, 3)
    try:
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    n_before = len(CampaignStore(out).done_run_ids())
    assert 3 <= n_before < spec.runs, n_before
    res = subprocess.run(proc.args, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    run_campaign(spec, tmp_path / "whole", workers=0, batch_size=7)
    pd.testing.assert_frame_equal(campaign_table(out), campaign_table(tmp_path / "whole"), check_exact=True)
    assert _summary(out) == _summary(tmp_path / "whole")
    assert not list((out / "results").glob(".*.tmp"))


def test_changed_spec_in_same_directory_is_refused(tmp_path):
    spec, _ = _spec(tmp_path, runs=2, duration=2.0)
    run_campaign(spec, tmp_path / "d", workers=0)
    with pytest.raises(ConfigError, match=r"a changed spec cannot resume there"):
        run_campaign(spec.with_overrides(runs=3), tmp_path / "d", workers=0)
    other, _ = _spec(tmp_path, runs=2, duration=3.0, name="other.toml")
    with pytest.raises(ConfigError, match=r"holds campaign 'engine-test' with spec hash"):
        run_campaign(other, tmp_path / "d", workers=0)


def test_cli_run_rerun_and_one_line_errors(tmp_path, campaign_table):
    from auvtrack.presentation.cli import cli, main

    _, path = _spec(tmp_path, runs=3, duration=4.0)
    r = CliRunner().invoke(cli, ["campaign", str(path), "--out", str(tmp_path / "o"), "--workers", "0", "-q"])
    assert r.exit_code == 0, r.output
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["runs_total"] == 3 and s["runs_ok"] + s["runs_failed"] == 3
    assert set(s["controllers"]) == {"bs", "pid"}
    for f in ("summary.md", "envelope.png", "histograms.png", "success_vs_parameter_error.png"):
        assert (tmp_path / "o" / f).stat().st_size > 100
    df = campaign_table(tmp_path / "o")
    for col in ("run_id", "seed", "status", "final_position_error_m", "max_position_error_m", "final_euler_error_deg"):
        assert col in df.columns
    r = CliRunner().invoke(cli, ["campaign", "rerun", str(tmp_path / "o"), "2", "--controller", "pid"])
    assert r.exit_code == 0, r.output
    assert "matches the campaign row: True" in r.output
    d = tmp_path / "o" / "rerun" / "2-pid"
    ts = pd.read_parquet(d / "timeseries.parquet")  # Parquet by default, as simulate/reproduce
    from auvtrack.analysis.reproduction import TIMESERIES_COLUMNS

    assert tuple(ts.columns) == TIMESERIES_COLUMNS and len(ts) == 401
    rs = json.loads((d / "summary.json").read_text())
    row = df[(df.run_id == 2) & (df.controller == "pid")].iloc[0]
    assert rs["max_position_error_m"] == row["max_position_error_m"] and rs["campaign"]["seed"] == row["seed"]
    with pytest.raises(SystemExit) as exc:
        main(["campaign", str(path), "--out", str(tmp_path / "o"), "--runs", "4", "--workers", "0", "-q"])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["campaign", "rerun", str(tmp_path / "o"), "99"])
    assert exc.value.code == 2
