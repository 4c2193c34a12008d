"""Synthetic-but-realistic run directories for the report tests.

The reference is the paper's helix (56a-l); the "actual" motion is the
reference plus decaying, oscillating tracking errors, the rudder command
exceeds the 30 deg limit for the first seconds, and V3 decays exponentially.
The files follow the reproduction's formats (timeseries.csv, summary.json,
claims.md).
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


@contextlib.contextmanager
def chromium_page(path: Path):
    """Open ``path`` in Debian's headless Chromium through playwright.

    Yields ``(page, errors)``: ``errors`` collects console errors, page errors and any request
    that is not file:, data: or blob: (the reports must open offline).  Skips with a clear reason
    when Chromium or playwright is missing (``.ci/run`` installs both)."""
    in_ci = os.environ.get("CI") == "true"
    if not CHROMIUM.exists():
        # In CI the browser tests must run (.ci/run installs Chromium or fails); elsewhere a skip says why.
        if in_ci:
            pytest.fail(f"CI=true but {CHROMIUM} is not installed: the browser tests must run in CI")
        pytest.skip(f"{CHROMIUM} not installed (apt-get install chromium)")
    if in_ci:
        from playwright import sync_api  # an ImportError fails the test in CI
    else:
        sync_api = pytest.importorskip("playwright.sync_api")
    errors: list[str] = []
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.on("console", lambda m: errors.append(f"console: {m.text}") if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(f"pageerror: {e}"))
            page.on(
                "request",
                lambda r: (
                    errors.append(f"network: {r.url}") if not r.url.startswith(("file:", "data:", "blob:")) else None
                ),
            )
            page.goto(path.as_uri(), wait_until="load")
            yield page, errors
        finally:
            browser.close()


@pytest.fixture
def open_in_chromium():
    """The :func:`chromium_page` context manager, for the browser tests."""
    return chromium_page


STATE = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
COLUMNS = (
    ("t",)
    + STATE
    + tuple(f"{s}_ref" for s in STATE)
    + ("T", "delta_r", "delta_s", "delta_b", "delta_r_cmd", "delta_s_cmd", "V3")
)
FIN_LIMIT_RAD = np.deg2rad(30.0)


def helix_columns(duration_s: float, dt: float, *, error_scale: float = 1.0) -> dict:
    t = np.arange(0.0, duration_s + 0.5 * dt, dt)
    ref = {
        "x": 70.0 * np.cos(0.02 * t),
        "y": 70.0 * np.sin(0.02 * t),
        "z": 0.3 * t,
        "phi": np.full_like(t, -6.71e-3),
        "theta": np.full_like(t, -0.211),
        "psi": np.pi / 2 + 0.032 + 0.02 * t,
        "u": np.full_like(t, 1.431),
        "v": np.full_like(t, -0.0448),
        "w": np.full_like(t, 0.436e-3),
        "p": np.full_like(t, 4.19e-3),
        "q": np.full_like(t, -0.131e-3),
        "r": np.full_like(t, 0.0196),
    }
    initial = {
        "x": 0.3,
        "y": 0.3,
        "z": 0.2,
        "phi": np.deg2rad(2),
        "theta": np.deg2rad(2),
        "psi": np.deg2rad(2),
        "u": 0.1,
        "v": 0.01,
        "w": 1e-3,
        "p": 0.0,
        "q": 0.0,
        "r": 0.0,
    }
    decay = np.exp(-t / 4.0) * np.cos(0.8 * t)
    cols = {"t": t}
    for s in STATE:
        e0 = error_scale * initial[s] + (0.002 if s in ("p", "q", "r") else 0.0)
        cols[s] = ref[s] + e0 * decay + 0.002 * error_scale * np.sin(0.05 * t) * (s in ("x", "y", "z"))
        cols[f"{s}_ref"] = ref[s]
    cols["delta_r_cmd"] = -0.9 * error_scale * np.exp(-t / 3.0) + 0.013
    cols["delta_s_cmd"] = 0.2 * np.exp(-t / 2.0) * np.sin(2 * t) + 0.05
    cols["delta_r"] = np.clip(cols["delta_r_cmd"], -FIN_LIMIT_RAD, FIN_LIMIT_RAD)
    cols["delta_s"] = np.clip(cols["delta_s_cmd"], -FIN_LIMIT_RAD, FIN_LIMIT_RAD)
    cols["delta_b"] = -cols["delta_s"]
    cols["T"] = 150.0 + 400.0 * np.exp(-t / 2.0)
    cols["V3"] = 5.0 * np.exp(-t / 2.5) + 1e-6
    return cols


def write_variant(directory, name: str, cols: dict, *, holds: bool) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    data = np.column_stack([cols[c] for c in COLUMNS])
    np.savetxt(directory / "timeseries.csv", data, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.10g")
    t = cols["t"]
    pos_err = np.sqrt(sum((cols[s] - cols[f"{s}_ref"]) ** 2 for s in ("x", "y", "z")))
    summary = {
        "variant": name,
        "plant": "paper",
        "status": "ok" if holds else "diverged",
        "final_position_error_m": float(pos_err[-1]),
        "final_euler_error_deg": float(np.rad2deg(abs(cols["theta"][-1] - cols["theta_ref"][-1]))),
        "max_position_error_m": float(pos_err.max()),
        "rudder_saturated_fraction": float(np.mean(np.abs(cols["delta_r_cmd"]) > FIN_LIMIT_RAD)),
        "claims": [
            {
                "claim": "position error < 5 mm after 15 s",
                "paper": 0.005,
                "measured": float(pos_err[t >= min(15.0, t[-1])].max()),
                "holds": holds,
            },
            {"claim": "Euler error ~0.3 deg after 15 s", "paper": 0.3, "measured": 0.28, "holds": holds},
            {"claim": "rudder reaches its limit", "paper": True, "measured": True, "holds": True},
            {"claim": f"only in {name}", "paper": "-", "measured": None, "holds": None},
        ],
        "version": "0.1.0",
        "scenario": "paper-helix",
        "seed": 1,
        "settings": {"fin_limit_deg": 30.0, "dt_s": float(t[1] - t[0]), "gains": {"k1": 3.0, "k2": 2.0}},
    }
    (directory / "summary.json").write_text(json.dumps(summary, indent=2), encoding="utf-8")


def make_run_dir(root, *, duration_s: float = 200.0, dt: float = 0.02):
    root.mkdir(parents=True, exist_ok=True)
    write_variant(root / "paper", "paper", helix_columns(duration_s, dt), holds=True)
    write_variant(
        root / "consistent-roll", "consistent-roll", helix_columns(duration_s, dt, error_scale=3.0), holds=False
    )
    (root / "claims.md").write_text(
        "# Claims\n\n| claim | paper | paper variant |\n|---|---|---|\n| position error | 5 mm | 2 mm |\n",
        encoding="utf-8",
    )
    return root


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory):
    """A two-variant run directory with 10001 steps per variant (exercises decimation).

    Shared by several tests: do not modify it; use :func:`make_run_dir` for a private copy."""
    return make_run_dir(tmp_path_factory.mktemp("report") / "run")


@pytest.fixture(scope="session")
def report_path(run_dir, tmp_path_factory):
    """The report of :func:`run_dir`, rendered once."""
    from auvtrack.presentation.report import write_report

    return write_report(run_dir, out=tmp_path_factory.mktemp("rendered") / "report.html")


@pytest.fixture
def make_run():
    """The factory :func:`make_run_dir` (root, *, duration_s, dt) -> root."""
    return make_run_dir
