"""Files of a path-following run (``auvtrack simulate examples/remus-alos3d.toml --controller alos3d``).

``OUT/<controller>/timeseries.parquet`` (or ``.csv``): ``TIMESERIES_COLUMNS`` then
``auvtrack.analysis.path_following_run.PATH_FOLLOWING_COLUMNS`` (``y_e``, ``z_e``, ...);
``OUT/<controller>/summary.json``; with figures, ``path_errors.png`` (y_e and z_e over time) and
``path_xy.png`` (North-East track against the waypoints).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.path_following_run import PATH_FOLLOWING_COLUMNS
from ._io import atomic_write, atomic_write_text
from .timeseries import DEFAULT_FORMAT, write_timeseries

__all__ = ["write_path_following_run"]


def _json_default(o: Any) -> Any:
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(type(o).__name__)


def _figures(d: Path, ts: dict[str, np.ndarray], waypoints: np.ndarray | None, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
    for a, name, label in ((ax[0], "y_e", "cross-track y_e [m]"), (ax[1], "z_e", "vertical-track z_e [m]")):
        a.plot(ts["t"], ts[name], lw=0.8)
        a.set_ylabel(label)
        a.grid(True, alpha=0.3)
    ax[1].set_xlabel("t [s]")
    ax[0].set_title(title)
    with atomic_write(d / "path_errors.png", "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    plt.close(fig)
    fig, a = plt.subplots(figsize=(6, 6))
    a.plot(ts["y"], ts["x"], lw=0.8, label="vehicle")
    if waypoints is not None:
        a.plot(waypoints[:, 1], waypoints[:, 0], "o--", ms=4, lw=0.6, label="waypoints")
    a.set_xlabel("East [m]")
    a.set_ylabel("North [m]")
    a.set_aspect("equal")
    a.legend()
    a.set_title(title)
    with atomic_write(d / "path_xy.png", "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    plt.close(fig)


def write_path_following_run(
    out: Path,
    ts: dict[str, np.ndarray],
    summary: dict[str, Any],
    *,
    waypoints: np.ndarray | None = None,
    figures: bool = True,
    series_format: str = DEFAULT_FORMAT,
) -> Path:
    """Write ``out/<controller>/`` (time series, summary.json, figures), every file atomically; return it."""
    from ._provenance import provenance

    d = Path(out) / summary["controller"]
    summary.setdefault("provenance", provenance(summary))
    write_timeseries(d, ts, series_format, extra_columns=PATH_FOLLOWING_COLUMNS)
    atomic_write_text(d / "summary.json", json.dumps(summary, indent=2, default=_json_default) + "\n")
    if figures:
        _figures(d, ts, waypoints, f"{summary['controller']} on {summary['plant']}: {summary['scenario']}")
    return d


def simulate_path_following(
    scenario: Path,
    *,
    controller: str,
    out_dir: Path,
    duration: float | None,
    series_format: str,
    figures: bool,
    force: bool,
    quiet: bool,
    as_json: bool,
) -> None:
    """``auvtrack simulate`` on a path-following scenario (``[path]`` table): run, write, print.

    The scenario names its vehicle and plant; ``--plant``, ``--dt`` and the parameter-error options
    of the backstepping runs do not apply.  No ``report.html`` is written for these runs yet.
    """
    import click

    from ..analysis.path_following_run import run_path_following
    from ..simulation.path_following_scenario import load_path_following_scenario
    from ._outdir import check_output_directory, output_directory

    check_output_directory(out_dir, force=force, inputs=[scenario])
    ts, summary = run_path_following(scenario, controller, duration=duration)
    waypoints = load_path_following_scenario(scenario).path.points
    with output_directory(out_dir, force=force, inputs=[scenario], command="simulate"):
        d = write_path_following_run(
            out_dir, ts, summary, waypoints=waypoints, figures=figures, series_format=series_format
        )
    if as_json:
        click.echo(json.dumps(summary, default=_json_default))
    elif not quiet:
        rms, worst = summary["rms_path_error_m"], summary["max_path_error_m"]
        errors = (
            f"RMS path error {rms:.4g} m (max {worst:.4g} m) after the first waypoint"
            if rms is not None and worst is not None
            else f"no path error statistics ({summary.get('metrics_note', 'the run stopped too early')})"
        )
        click.echo(
            f"{summary['scenario']} / {controller} on the {summary['plant']} plant: {summary['status']}, {errors} -> {d}"
        )
