"""Importing auvtrack (and its computational subpackages) does not pull in plotting or dask."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest

HEAVY = ("matplotlib", "plotly", "dask")
ALWAYS = ("auvtrack", "auvtrack.models", "auvtrack.vehicles")
IF_PRESENT = (
    "auvtrack.planning",
    "auvtrack.simulation",
    "auvtrack.control",
    "auvtrack.presentation.cli",
    "auvtrack.presentation.commands.report",
    "auvtrack.presentation.report",
    "auvtrack.presentation.campaign_report",
)


def _is_regular_package(name: str) -> bool:
    """True if ``name`` exists as a module or a package with __init__.py (not a bare directory)."""
    try:
        spec = importlib.util.find_spec(name)
    except ModuleNotFoundError:
        return False
    return spec is not None and spec.origin is not None


MODULES = ALWAYS + tuple(m for m in IF_PRESENT if _is_regular_package(m))


def _heavy_after_import(module: str) -> list[str]:
    code = f"import sys, {module}\nprint(' '.join(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r}))))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    return result.stdout.split()


@pytest.fixture(scope="module")
def heavy_after_each_import() -> dict[str, list[str]]:
    """One fresh interpreter imports MODULES in turn and reports the heavy packages loaded after each import
    (one process instead of one per module: the heavy packages a module pulls in alone are among those
    loaded after it here, so an empty list here means an empty list in a process of its own)."""
    code = (
        "import importlib, sys\n"
        f"for m in {MODULES!r}:\n"
        "    importlib.import_module(m)\n"
        f"    print(m, *sorted({{k.split('.')[0] for k in sys.modules}} & set({HEAVY!r})))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    rows = [line.split() for line in result.stdout.splitlines()]
    return {row[0]: row[1:] for row in rows}


@pytest.mark.parametrize("module", MODULES)
def test_import_is_light(module, heavy_after_each_import):
    assert heavy_after_each_import[module] == []


def test_the_check_detects_a_heavy_import():
    # guards against the subprocess check silently passing
    assert _heavy_after_import("plotly") == ["plotly"]
