"""Campaigns on the full NPS AUV II plant: the spec (plant = "full", constrained, Gauss-Markov
currents), the Parquet contract of examples/campaign-full.toml, and a stored row reproduced by
``rerun`` from the run's seed alone (the full-plant batch is the single-run loop)."""

import math

import numpy as np
import pytest

from auvtrack.campaign import CampaignStore, load_campaign_spec, run_campaign, sample_run
from auvtrack.campaign._run import rerun
from auvtrack.campaign._sampling import current_grid
from auvtrack.errors import ConfigError
from auvtrack.vehicles import PAPER_MODEL_COEFFICIENTS


def _write(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_example_full_campaign_is_the_issue_13_spec(repo_root):
    s = load_campaign_spec(repo_root / "examples" / "campaign-full.toml")
    assert s.runs == 1000 and s.plant == "full" and s.vehicle == "nps-auv-ii-mss"
    assert s.design_vehicle == "nps-auv-ii-paper" and s.design_environment == "paper"
    assert [c.kind for c in s.controllers] == ["constrained", "corrected", "pid-los"]
    assert s.parameter_fraction.values == (0.10,) and s.parameter_signs == "random"
    assert s.initial_signs == "random" and s.initial_scale.kind == "uniform" and s.initial_scale.values == (0.0, 2.0)
    assert s.initial_position_m == (0.3, 0.3, 0.2) and s.initial_euler_deg == (2.0, 2.0, 2.0)
    assert s.current_speed_m_s.values == (0.0, 0.3) and s.current_direction_deg.values == (0.0, 360.0)
    assert s.current_model == "constant"


def _full_spec(extra_current="", plant="full", kind="constrained", runs=2, duration=5.0):
    return f"""
[campaign]
name = "full-test"
runs = {runs}
master_seed = 5
[scenario]
plant = "{plant}"
plan_mode = "paper"
duration_s = {duration}
[[controller]]
kind = "{kind}"
[[controller]]
kind = "pid-los"
[sample.initial_error]
signs = "random"
[sample.current]
speed_m_s = {{uniform = [0.0, 0.3]}}
direction_deg = {{uniform = [0.0, 360.0]}}
{extra_current}
[metrics]
envelope_dt_s = 0.5
"""


GM = """model = "gauss-markov"
speed_time_constant_s = 20.0
direction_time_constant_s = 30.0
speed_noise = 0.01
direction_noise_deg = 2.0"""


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(plant="paper"), r'kind = "constrained" allocates to the full plant'),
        (dict(plant="paper", kind="corrected", extra_current=GM), r'"gauss-markov" needs \[scenario\] plant = "full"'),
        (dict(extra_current='model = "gauss-markov"'), r"speed_time_constant_s"),
        (dict(extra_current='model = "tidal"'), r"model"),
    ],
)
def test_full_plant_spec_errors_name_the_key(tmp_path, kw, match):
    with pytest.raises(ConfigError, match=match):
        load_campaign_spec(_write(tmp_path, _full_spec(**kw)))


def test_gauss_markov_current_grid_is_seeded_per_run_and_bounded(tmp_path):
    s = load_campaign_spec(_write(tmp_path, _full_spec(GM, runs=3)))
    a = sample_run(s, 1, len(PAPER_MODEL_COEFFICIENTS))
    g1, g2 = current_grid(s, a), current_grid(s, a)
    assert g1.shape == (s.n_steps + 1, 3) and np.array_equal(g1, g2)
    np.testing.assert_allclose(g1[0], a.current_ned_m_s, atol=1e-15)
    speed = np.hypot(g1[:, 0], g1[:, 1])
    assert speed.max() <= 0.3 + 1e-12 and not np.all(speed == speed[0])
    b = current_grid(s, sample_run(s, 2, len(PAPER_MODEL_COEFFICIENTS)))
    assert not np.array_equal(g1, b)


@pytest.mark.slow
def test_full_campaign_writes_the_contract_rows_and_rerun_reproduces_them(tmp_path):
    spec = load_campaign_spec(_write(tmp_path, _full_spec(GM)))
    out = tmp_path / "camp"
    run_campaign(spec, out, workers=0)
    df = CampaignStore(out).read_results().sort_values(["run_id", "controller"])
    assert {"run_id", "controller", "status", "final_position_error_m"} <= set(df.columns)
    assert len(df) == 4 and set(df.controller) == {"constrained", "pid-los"}
    c = df[df.controller == "constrained"]
    assert (c.max_abs_shaft_cmd_rpm <= 1500.0).all() and (c.max_abs_fin_cmd_deg <= 20.0 + 1e-9).all()
    row = c.iloc[0]
    br, sample, again = rerun(spec, int(row.run_id), "constrained")
    assert again["status"] == row.status
    assert again["final_position_error_m"] == row.final_position_error_m
    assert again["max_abs_shaft_cmd_rpm"] == row.max_abs_shaft_cmd_rpm
    assert math.isfinite(row.final_position_error_m)
