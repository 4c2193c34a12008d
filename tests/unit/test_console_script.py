"""The installed ``auvtrack`` console script, run as a user runs it: a fresh process of the executable.

The executable is run under ``python -S`` with the package's import paths passed in PYTHONPATH, so no
``.pth`` file or sitecustomize of this machine can import modules on the script's behalf (a fresh install
has none: that is how ``importlib.util`` went missing from presentation/cli.py unnoticed).
"""

from __future__ import annotations

import os
import site
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

import auvtrack
from auvtrack.presentation.cli import SUBCOMMANDS


def _paths() -> str:
    src = Path(auvtrack.__file__).resolve().parents[1]
    import click
    import numpy

    deps = {str(Path(m.__file__).resolve().parents[1]) for m in (click, numpy)}
    return os.pathsep.join([str(src), *sorted(deps), *site.getsitepackages()])


@pytest.fixture
def run_script(auvtrack_script: Path) -> Callable[..., subprocess.CompletedProcess]:
    """``run_script(*args)``: the console script (the ``auvtrack_script`` fixture) under ``python -S``."""

    def run(*args: str) -> subprocess.CompletedProcess:
        env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
        env["PYTHONPATH"] = _paths()
        return subprocess.run(
            [sys.executable, "-S", str(auvtrack_script), *args],
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
            env=env,
        )

    return run


@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_installed_script_help(flag, run_script):
    r = run_script(flag)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("Usage: auvtrack"), r.stdout
    assert "Traceback" not in r.stderr
    for name in SUBCOMMANDS:
        assert name in r.stdout


def test_installed_script_no_arguments_prints_usage_and_exits_0(run_script):
    r = run_script()
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("Usage: auvtrack") and "Commands:" in r.stdout
    assert r.stdout.count("\n") > 5  # the help as --help prints it, not one squashed line
    assert r.stderr == ""


def test_installed_script_group_subcommand_without_arguments_prints_its_help(run_script):
    r = run_script("campaign")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("Usage: auvtrack campaign") and r.stderr == ""


def test_installed_script_missing_argument_is_one_line_exit_2(run_script):
    r = run_script("report")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == ["auvtrack: error: Missing argument 'RUN_DIR'."]


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_installed_script_subcommand_help(name, run_script):
    r = run_script(name, "--help")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"Usage: auvtrack {name}"), r.stdout
    assert "Traceback" not in r.stderr
