"""Shared fixtures."""

import contextlib
import io
import os
import subprocess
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


def _auvtrack_in_process(argv, cwd=None) -> subprocess.CompletedProcess:
    """``auvtrack ARGV`` run in this process (``presentation.cli.main``, the code ``python -m auvtrack`` and the
    console script run), with its exit code and its stdout/stderr text.  Running it here shares the compiled
    kernels and the imports between tests; the installed script itself runs as a subprocess in
    tests/unit/test_console_script.py."""
    from auvtrack.presentation.cli import main

    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main(list(argv))
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        os.chdir(old)
    return subprocess.CompletedProcess(list(argv), code, out.getvalue(), err.getvalue())


@pytest.fixture(scope="session")
def auvtrack_cli():
    """``auvtrack_cli(argv, cwd=None)`` -> CompletedProcess (returncode, stdout, stderr) of an in-process run."""
    return _auvtrack_in_process
