"""The installed ``auvtrack`` console script, run as a user runs it: a fresh process of the executable.

The executable is run under ``python -S`` with the package's import paths passed in PYTHONPATH, so no
``.pth`` file or sitecustomize of this machine can import modules on the script's behalf (a fresh install
has none: that is how ``importlib.util`` went missing from presentation/cli.py unnoticed).
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
from pathlib import Path

import pytest

import auvtrack
from auvtrack.presentation.cli import SUBCOMMANDS

_SCRIPT = Path(sys.executable).with_name("auvtrack")
if not _SCRIPT.exists():  # pragma: no cover - e.g. a non-venv run
    _found = shutil.which("auvtrack")
    _SCRIPT = Path(_found) if _found else _SCRIPT

pytestmark = pytest.mark.skipif(not _SCRIPT.exists(), reason="no installed `auvtrack` console script")


def _paths() -> str:
    src = Path(auvtrack.__file__).resolve().parents[1]
    import click
    import numpy

    deps = {str(Path(m.__file__).resolve().parents[1]) for m in (click, numpy)}
    return os.pathsep.join([str(src), *sorted(deps), *site.getsitepackages()])


def _run(*args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env["PYTHONPATH"] = _paths()
    return subprocess.run(
        [sys.executable, "-S", str(_SCRIPT), *args], capture_output=True, text=True, timeout=120, check=False, env=env
    )


@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_installed_script_help(flag):
    r = _run(flag)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("Usage: auvtrack"), r.stdout
    assert "Traceback" not in r.stderr
    for name in SUBCOMMANDS:
        assert name in r.stdout


def test_installed_script_no_arguments_prints_usage_and_exits_0():
    r = _run()
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("Usage: auvtrack") and "Commands:" in r.stdout
    assert r.stdout.count("\n") > 5  # the help as --help prints it, not one squashed line
    assert r.stderr == ""


def test_installed_script_group_subcommand_without_arguments_prints_its_help():
    r = _run("campaign")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("Usage: auvtrack campaign") and r.stderr == ""


def test_installed_script_missing_argument_is_one_line_exit_2():
    r = _run("report")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == ["auvtrack: error: Missing argument 'RUN_DIR'."]


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_installed_script_subcommand_help(name):
    r = _run(name, "--help")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"Usage: auvtrack {name}"), r.stdout
    assert "Traceback" not in r.stderr
