"""Self-contained interactive HTML report of a campaign directory.

A campaign directory (``auvtrack campaign SPEC --out DIR``, see ``docs/campaigns.md``) holds::

    DIR/manifest.json              spec hash, spec text, package version, master seed, sessions
    DIR/results/batch-*.parquet    one row per (run, controller)
    DIR/summary.json               success rates, distributions, worst runs (written at the end)

``write_campaign_report()`` turns it into ``DIR/report.html``: the controllers side by side
(success rates and status counts, from ``summary.json``; and the comparison metrics of
``auvtrack.analysis.comparison`` that the result files hold: path and tracking errors, settling,
effort, fin activity, time at the limits, compute time), box plots of the final and peak
position and attitude errors and of the settle times per controller, the success rate against
the size of the controller's parameter error, error envelopes over time (median and central
95 % band per controller, when the traces are stored), the worst runs with their seeds and the
``auvtrack campaign rerun`` command, and the manifest (provenance).

The page is the Jinja2 template ``templates/campaign_report.html.j2`` (autoescaped); this module reads the
directory and prepares the template's data, ``campaign_report_figures`` draws the plots.  The file embeds
plotly.js, so it opens without network access, and it is written atomically.  plotly, pandas, pyarrow and
jinja2 are imported only when a report is built.
"""

from __future__ import annotations

import json
import shlex
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._version import __version__
from ..errors import ConfigError
from ._html import flatten, generated_at, is_number, plotly_div, render
from ._io import atomic_write_text
from .campaign_report_figures import (
    ENVELOPE_PERCENTILES,
    N_PARAMETER_BINS,
    envelope,
    figure_distributions,
    figure_envelopes,
    figure_status,
    figure_success_vs_parameter,
    parameter_error_column,
)
from .comparison_section import campaign_comparison

if TYPE_CHECKING:
    from markupsafe import Markup
    from pandas import DataFrame

# the names the tests and older scripts use
_figure_status = figure_status
_figure_envelopes = figure_envelopes

__all__ = [
    "REQUIRED_COLUMNS",
    "ENVELOPE_PERCENTILES",
    "is_campaign_dir",
    "load_campaign",
    "envelope",
    "render_campaign_report",
    "write_campaign_report",
]

#: Columns every result file must have.
REQUIRED_COLUMNS = (
    "run_id",
    "controller",
    "seed",
    "status",
    "final_position_error_m",
    "max_position_error_m",
    "final_euler_error_deg",
)

_MANIFEST, _RESULTS, _SUMMARY = "manifest.json", "results", "summary.json"
_SUMMARY_METRICS = (
    ("final_position_error_m", "final position error [m]"),
    ("max_position_error_m", "peak position error [m]"),
    ("final_euler_error_deg", "final Euler error [deg]"),
    ("max_euler_error_deg", "peak Euler error [deg]"),
    ("settle_time_s", "settle time [s]"),
    ("rudder_saturated_fraction", "rudder saturated fraction"),
    ("stern_saturated_fraction", "stern saturated fraction"),
    ("rms_path_error_m", "path error RMS [m] (to the path given, after the first waypoint)"),
    ("max_path_error_m", "path error max [m]"),
    ("rms_polyline_error_m", "polyline error RMS [m]"),
    ("time_per_step_median_s", "compute time per control step, median [s]"),
)
_PROVENANCE = (
    ("spec_name", "campaign"),
    ("spec_hash", "spec hash"),
    ("package_version", "package version"),
    ("master_seed", "master seed"),
    ("runs", "runs"),
    ("started_at", "started at"),
    ("sessions", "sessions"),
    ("overrides", "command-line overrides"),
    ("seed_rule", "seed of run i"),
    ("spec_dir", "spec directory"),
)


# ----------------------------------------------------------------------------- loading


def is_campaign_dir(path: str | Path) -> bool:
    """True if ``path`` looks like a campaign directory (``manifest.json`` or ``results/*.parquet``)."""
    path = Path(path)
    results = path / _RESULTS
    return (path / _MANIFEST).is_file() or (results.is_dir() and any(results.glob("*.parquet")))


def _read_json_object(path: Path, what: str) -> dict[str, Any]:
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ConfigError(f"{path}: not a readable {what} ({exc})") from None
    if not isinstance(obj, dict):
        raise ConfigError(f"{path}: must hold a JSON object, not {type(obj).__name__}")
    return obj


def _read_results(results_dir: Path) -> DataFrame:
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    files = (
        sorted(p for p in results_dir.glob("batch-*.parquet") if not p.name.startswith("."))
        if results_dir.is_dir()
        else []
    )
    if not files:
        raise ConfigError(
            f"{results_dir}: no result files (batch-*.parquet); run or resume the campaign "
            "with `auvtrack campaign SPEC --out DIR`"
        )
    frames = []
    for path in files:
        try:
            frame = pq.read_table(path).to_pandas()
        except (OSError, pa.ArrowException) as exc:
            raise ConfigError(f"{path}: not a readable Parquet file ({str(exc).splitlines()[0]})") from None
        missing = [c for c in REQUIRED_COLUMNS if c not in frame.columns]
        if missing:
            raise ConfigError(
                f"{path}: missing column(s) {', '.join(missing)}; "
                f"a campaign result file needs {', '.join(REQUIRED_COLUMNS)}"
            )
        frames.append(frame)
    df = pd.concat(frames, ignore_index=True)
    return df.sort_values(["run_id"], kind="stable").reset_index(drop=True)


def _check_summary(path: Path, summary: dict[str, Any]) -> None:
    controllers = summary.get("controllers")
    if not isinstance(controllers, dict) or not controllers:
        raise ConfigError(
            f"{path}: missing or empty 'controllers'; rewrite it by resuming the campaign "
            "(`auvtrack campaign SPEC --out DIR`)"
        )
    keys = ("runs_total", "runs_ok", "runs_failed", "success_rate", "status_counts", "distributions", "worst_runs")
    for name, c in controllers.items():
        if not isinstance(c, dict) or any(k not in c for k in keys):
            raise ConfigError(f"{path}: controllers.{name} must be an object with keys {', '.join(keys)}")


def load_campaign(campaign_dir: str | Path) -> tuple[dict[str, Any], dict[str, Any], DataFrame]:
    """Read a campaign directory.

    Parameters
    ----------
    campaign_dir : str or Path

    Returns
    -------
    manifest : dict
        The parsed ``manifest.json``.
    summary : dict
        The parsed ``summary.json``; for a campaign that has not finished (no ``summary.json``
        yet) the same content computed from the result files, with ``"partial": True``.
    results : pandas.DataFrame
        Every result row, sorted by ``run_id``.

    Raises
    ------
    ConfigError
        The directory, ``manifest.json`` or the result files are missing or malformed
        (the message names the file).
    """
    root = Path(campaign_dir)
    if not root.is_dir():
        raise ConfigError(f"{root}: no such campaign directory; create one with `auvtrack campaign SPEC --out {root}`")
    manifest_path = root / _MANIFEST
    if not manifest_path.is_file():
        raise ConfigError(
            f"{manifest_path}: missing; a campaign directory needs manifest.json and results/ "
            "(written by `auvtrack campaign`)"
        )
    manifest = _read_json_object(manifest_path, "campaign manifest")
    missing = [k for k in ("spec_hash", "spec_name", "package_version", "master_seed") if k not in manifest]
    if missing:
        raise ConfigError(f"{manifest_path}: missing key(s) {', '.join(missing)}; not a campaign manifest")
    results = _read_results(root / _RESULTS)
    summary_path = root / _SUMMARY
    if summary_path.exists():
        summary = _read_json_object(summary_path, "campaign summary")
    else:
        from ..campaign import spec_from_manifest, summarize

        spec = spec_from_manifest(manifest, str(manifest_path))
        summary = dict(summarize(spec, results, manifest=manifest), partial=True)
    _check_summary(summary_path, summary)
    return manifest, summary, results


# ----------------------------------------------------------------------------- data of the tables


def _controller_rows(summary: dict[str, Any]) -> list[dict[str, Any]]:
    return [
        dict(
            name=name,
            runs_total=c["runs_total"],
            runs_ok=c["runs_ok"],
            runs_failed=c["runs_failed"],
            success_rate=c["success_rate"],
            status_counts=[(str(s), n) for s, n in c["status_counts"].items()],
        )
        for name, c in summary["controllers"].items()
    ]


def _stats(stats: object) -> dict[str, Any] | None:
    """A distribution's (median, p95, max, n), or None when there is none (no runs)."""
    return stats if isinstance(stats, dict) and stats.get("n") else None


def _distribution_rows(summary: dict[str, Any]) -> list[dict[str, Any]]:
    names = list(summary["controllers"])
    rows = []
    for key, label in _SUMMARY_METRICS:
        dists = [summary["controllers"][n]["distributions"].get(key) for n in names]
        if not any(dists):
            continue
        stats = [_stats((d or {}).get(which)) for d in dists for which in ("ok_runs", "all_runs")]
        rows.append(dict(key=key, label=label, stats=stats))
    return rows


def _paired_rows(summary: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for key, v in (summary.get("paired") or {}).items():
        a, _, b = key.partition("|")
        only = {k: n for d in v.get("only_ok", []) for k, n in d.items()}
        rows.append(dict(a=a, b=b, both_ok=v.get("both_ok"), only_a=only.get(a), only_b=only.get(b)))
    return rows


def _rerun_command(campaign_dir: Path, run_id: Any, controller: str) -> str:
    return (
        f"auvtrack campaign rerun {shlex.quote(str(campaign_dir))} {int(run_id)} --controller {shlex.quote(controller)}"
    )


def _worst_rows(summary: dict[str, Any], campaign_dir: Path) -> list[dict[str, Any]]:
    return [
        dict(
            controller=name,
            run_id=w.get("run_id"),
            seed=w.get("seed"),
            status=w.get("status"),
            max_position_error_m=w.get("max_position_error_m"),
            final_position_error_m=w.get("final_position_error_m"),
            message=w.get("message") or "",
            rerun=_rerun_command(campaign_dir, w.get("run_id"), name),
        )
        for name, c in summary["controllers"].items()
        for w in c["worst_runs"]
    ]


def _provenance_rows(manifest: dict[str, Any], summary: dict[str, Any]) -> list[tuple[str, Any]]:
    rows = [(label, manifest.get(key)) for key, label in _PROVENANCE if key in manifest]
    spec = manifest.get("spec")
    if isinstance(spec, dict) and spec.get("description"):
        rows.insert(1, ("description", spec["description"]))
    rows += [(f"scenario.{k}", v) for k, v in flatten(summary.get("scenario") or {})]
    rows += [(f"sampling.{k}", v) for k, v in flatten(summary.get("sampling") or {})]
    return rows


# ----------------------------------------------------------------------------- HTML


def _trace_interval_s(manifest: dict[str, Any]) -> float | None:
    spec = manifest.get("spec")
    if not isinstance(spec, dict):
        return None
    dt, env = spec.get("dt_s"), spec.get("envelope_dt_s")
    if is_number(dt) and is_number(env) and dt > 0:
        interval: float = max(1, round(env / dt)) * dt
        return interval
    return None


def _figure_divs(
    manifest: dict[str, Any], summary: dict[str, Any], results: DataFrame, names: list[str]
) -> dict[str, Markup | bool | None]:
    """The plotly divs of the report's figures (the envelopes' is None when no traces are stored)."""
    dt_trace = _trace_interval_s(manifest)
    env_fig = figure_envelopes(results, names, dt_trace if dt_trace is not None else 1.0)
    return dict(
        status_div=plotly_div(figure_status(summary), "plot-status"),
        distributions_div=plotly_div(figure_distributions(results, names), "plot-distributions"),
        parameter_div=plotly_div(figure_success_vs_parameter(results, names), "plot-parameter"),
        envelopes_div=None if env_fig is None else plotly_div(env_fig, "plot-envelopes"),
        trace_interval_known=dt_trace is not None,
    )


def render_campaign_report(
    manifest: dict[str, Any],
    summary: dict[str, Any],
    results: DataFrame,
    *,
    campaign_dir: str | Path,
    title: str | None = None,
) -> str:
    """Build the campaign report HTML (a string) from a loaded campaign.

    Parameters
    ----------
    manifest, summary, results
        As returned by ``load_campaign()``.
    campaign_dir : str or Path
        The directory (shown in the ``rerun`` commands).
    title : str, optional

    Returns
    -------
    str
        A complete HTML document with plotly.js embedded.
    """
    campaign_dir = Path(campaign_dir)
    title = title or f"auvtrack campaign report: {manifest.get('spec_name', campaign_dir.name)}"
    names = list(summary["controllers"])
    comparison = campaign_comparison(results, names)
    sections = [("overview", "Controllers")]
    sections += [("comparison", "Side by side")] if comparison else []
    sections += [
        ("distributions", "Distributions"),
        ("parameter-error", "Success vs parameter error"),
        ("envelopes", "Error envelopes"),
        ("worst", "Worst runs"),
        ("provenance", "Manifest and provenance"),
    ]
    spec_text = manifest.get("spec_text")
    return render(
        "campaign_report.html.j2",
        title=title,
        version=__version__,
        generated=generated_at(),
        package_version=manifest.get("package_version"),
        spec_hash=str(manifest.get("spec_hash"))[:12],
        names=names,
        sections=sections,
        partial=bool(summary.get("partial")),
        runs_done=summary.get("runs_done"),
        runs=summary.get("runs"),
        primary=summary.get("primary_controller"),
        controllers=_controller_rows(summary),
        paired=_paired_rows(summary),
        comparison=comparison,
        distributions=_distribution_rows(summary),
        param_col=parameter_error_column(results)[0],
        n_bins=N_PARAMETER_BINS,
        band=(ENVELOPE_PERCENTILES[0], ENVELOPE_PERCENTILES[2]),
        worst=_worst_rows(summary, campaign_dir),
        provenance=_provenance_rows(manifest, summary),
        spec_text=spec_text if isinstance(spec_text, str) and spec_text else None,
        **_figure_divs(manifest, summary, results, names),
    )


def write_campaign_report(campaign_dir: str | Path, *, out: str | Path | None = None) -> Path:
    """Read a campaign directory and write its self-contained HTML report atomically.

    Parameters
    ----------
    campaign_dir : str or Path
        Directory written by ``auvtrack campaign`` (``manifest.json``, ``results/``, ``summary.json``).
    out : str or Path, optional
        Output file; default ``campaign_dir / "report.html"``.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ConfigError
        The directory or one of its files is missing or malformed (the message names the file);
        nothing is written.
    """
    campaign_dir = Path(campaign_dir)
    manifest, summary, results = load_campaign(campaign_dir)
    text = render_campaign_report(manifest, summary, results, campaign_dir=campaign_dir)
    out = campaign_dir / "report.html" if out is None else Path(out)
    atomic_write_text(out, text)
    return out
