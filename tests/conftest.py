"""Shared fixtures."""

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO


# A tiny campaign (about 1 s), shared by the campaign report tests: two controllers, strong initial errors and a 2 m divergence threshold,
# so that the outcomes differ (ok, diverged, surge_too_low) and the parameter error varies.
TINY_CAMPAIGN_SPEC = """
[campaign]
name = "report-test"
runs = {runs}
master_seed = 5
[scenario]
duration_s = {duration}
dt_s = 0.01
divergence_m = 2.0
[[controller]]
name = "bs"
kind = "printed"
[[controller]]
name = "pid-los"
kind = "pid-los"
[sample.parameter_error]
fraction = {{uniform = [0.0, 0.3]}}
signs = "random"
[sample.initial_error]
signs = "random"
scale = {{uniform = [0.5, 4.0]}}
[metrics]
envelope_dt_s = 0.5
worst_runs = 3
"""


@pytest.fixture(scope="session")
def tiny_campaign_spec():
    """``write(directory, runs=8, duration=10.0) -> Path``: a tiny campaign spec with mixed outcomes."""

    def write(directory: Path, runs: int = 8, duration: float = 10.0) -> Path:
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / "tiny.toml"
        path.write_text(TINY_CAMPAIGN_SPEC.format(runs=runs, duration=duration), encoding="utf-8")
        return path

    return write
