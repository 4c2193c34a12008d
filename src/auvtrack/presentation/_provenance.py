"""Provenance recorded in every summary.json: what produced a result, so that it can be produced again."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from .._version import __version__

__all__ = ["provenance", "git_commit"]


def git_commit() -> str | None:
    """The git commit of the auvtrack source tree when it is a git checkout (editable install), else None."""
    here = Path(__file__).resolve().parent
    try:
        r = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return None
    out = r.stdout.strip()
    if r.returncode != 0 or len(out) != 40:
        return None
    dirty = subprocess.run(
        ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
        capture_output=True,
        text=True,
        timeout=5,
        check=False,
    ).stdout.strip()
    return out + ("-dirty" if dirty else "")


def provenance(summary: dict) -> dict:
    """auvtrack version, git commit, vehicle, environment (rho), plant, controller and gains, seed, command line."""
    perr = summary.get("parameter_error") or {}
    return dict(
        auvtrack_version=__version__,
        git_commit=git_commit(),
        vehicle=summary.get("vehicle"),
        environment=summary.get("environment"),
        density_kg_m3=summary.get("density_kg_m3"),
        plant=summary.get("plant"),
        controller=summary.get("controller", summary.get("variant")),
        gains=summary.get("gains"),
        seed=perr.get("seed"),
        command_line=["auvtrack", *sys.argv[1:]],
    )
