"""Every ``auvtrack`` subcommand follows the CLI conventions (presentation/cli.py):
help with an example, exit 2 and one line on stderr for a user mistake, no traceback."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest
from click.testing import CliRunner

from auvtrack.presentation.cli import SUBCOMMANDS, cli, main


def _module_exists(name: str) -> bool:
    spec = importlib.util.find_spec(f"auvtrack.presentation.commands.{name}")
    return spec is not None and spec.origin is not None


EXISTING = [n for n in SUBCOMMANDS if _module_exists(n)]


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "auvtrack", *args], capture_output=True, text=True, timeout=60, check=False
    )


def test_at_least_the_report_command_exists():
    assert "report" in EXISTING


def test_top_level_help_lists_existing_commands():
    result = CliRunner().invoke(cli, ["--help"])
    assert result.exit_code == 0, result.output
    assert "Example" in result.output
    for name in EXISTING:
        assert name in result.output


@pytest.mark.parametrize("name", EXISTING)
def test_subcommand_help_has_an_example(name):
    result = CliRunner().invoke(cli, [name, "--help"])
    assert result.exit_code == 0, result.output
    assert "Example" in result.output
    assert f"auvtrack {name}" in result.output  # the example shows this command


@pytest.mark.parametrize("name", EXISTING)
def test_subcommand_unknown_option_is_one_line_exit_2(name, capsys):
    with pytest.raises(SystemExit) as exc:
        main([name, "--no-such-option-xyz"])
    out, err = capsys.readouterr()
    assert exc.value.code == 2
    assert err.startswith("auvtrack: error: ") and len(err.strip().splitlines()) == 1, err
    assert "no-such-option-xyz" in err


def test_python_m_auvtrack_help():
    result = _run("--help")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("Usage: auvtrack")


@pytest.mark.parametrize("args", [("no-such-command",), ("--no-such-option",), ("report",)])
def test_python_m_auvtrack_user_mistake(args):
    result = _run(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("auvtrack: error: "), result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""


def test_python_m_auvtrack_bad_input_file(tmp_path):
    result = _run("report", str(tmp_path / "missing"))
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"auvtrack: error: {tmp_path / 'missing'}: no such run directory; "
        f"create one with `auvtrack reproduce --out {tmp_path / 'missing'}`"
    ]
