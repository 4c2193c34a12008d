"""``auvtrack campaign``: robustness campaigns on Dask, resumable; ``auvtrack campaign rerun``.

``auvtrack campaign SPEC.toml --out DIR`` runs (or resumes) the campaign; ``auvtrack campaign
rerun DIR RUN_ID`` re-simulates one run alone and writes ``timeseries.parquet`` (``--format csv``:
``timeseries.csv``) and ``summary.json``
in the ``auvtrack reproduce`` format.  See ``docs/campaigns.md``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import click
import numpy as np

from .._io import atomic_write_text
from ..timeseries import format_option, write_timeseries

__all__ = ["command", "run_command", "rerun_command", "rerun_timeseries", "rerun_timeseries_csv"]

_SUB = ("run", "rerun")


class _CampaignGroup(click.Group):
    """``campaign SPEC.toml ...`` means ``campaign run SPEC.toml ...``; ``campaign rerun ...`` is the subcommand."""

    def parse_args(self, ctx, args):
        if args and args[0] not in _SUB and not args[0].startswith("-"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


@click.group(cls=_CampaignGroup, context_settings={"help_option_names": ["-h", "--help"]})
def command():
    """Robustness campaigns: many seeded runs on Dask, resumable, with a PID/LOS baseline.

    \b
    Example:
      auvtrack campaign examples/campaign-paper.toml --out runs/paper --workers 2
      auvtrack campaign examples/campaign-paper.toml --out runs/quick --runs 20 --duration 60
      auvtrack campaign rerun runs/paper 17 --controller printed

    Running the same command again after an interruption resumes: finished runs are kept,
    none is run twice.  A changed spec is refused in the same directory.
    """


@command.command("run")
@click.argument("spec", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--out",
    "out",
    required=True,
    type=click.Path(file_okay=False, path_type=Path),
    help="Campaign directory (created; an existing one of the same spec is resumed).",
)
@click.option(
    "--workers",
    type=int,
    default=2,
    show_default=True,
    help="Dask worker processes on this machine (127.0.0.1, TLS); 0 = no Dask, plain loop.",
)
@click.option(
    "--scheduler",
    default=None,
    metavar="ADDRESS",
    help="Use an existing Dask scheduler: tls://HOST:PORT with --security, or tcp://HOST:PORT (unauthenticated).",
)
@click.option(
    "--security",
    "security",
    default=None,
    type=click.Path(dir_okay=False, path_type=Path),
    help="TLS security file (TOML, [tls] ca_file, cert, key) for a tls:// --scheduler.",
)
@click.option(
    "--dashboard", is_flag=True, help="Serve the Dask dashboard of the local cluster (127.0.0.1, random port)."
)
@click.option(
    "--controller",
    "controllers",
    multiple=True,
    metavar="NAME",
    help="Run only this controller (repeatable; the first is the subject): a [[controller]] name of the "
    "spec, or printed, corrected, pid-los with default gains. Part of the spec hash.",
)
@click.option("--runs", type=int, default=None, help="Override the spec's run count (part of the spec hash).")
@click.option(
    "--duration",
    type=float,
    default=None,
    help="Override the spec's duration [s], at most 3600 (part of the spec hash).",
)
@click.option("--batch-size", type=int, default=None, help="Runs per task (results do not depend on it).")
@click.option("--figures/--no-figures", default=True, show_default=True, help="Write the PNG figures.")
@click.option("--no-report", is_flag=True, help="Skip DIR/report.html (interactive HTML report).")
@click.option("-q", "--quiet", is_flag=True, help="Print nothing but errors and warnings (no progress bar).")
def run_command(
    spec,
    out,
    workers,
    scheduler,
    security,
    dashboard,
    controllers,
    runs,
    duration,
    batch_size,
    figures,
    no_report,
    quiet,
):
    """Run or resume a campaign.

    Exit codes: 0 the campaign finished (runs that diverge or fail are results, counted in the
    summary); 2 a bad spec or option, a locked or foreign directory, not enough memory, an
    unreachable scheduler (nothing is left behind by a failed start); 130 interrupted (finished
    batches are kept; the same command resumes).

    \b
    Example:
      auvtrack campaign examples/campaign-paper.toml --out runs/paper
    """
    from ...campaign import load_campaign_spec, run_campaign

    s = load_campaign_spec(spec).with_overrides(runs=runs, duration_s=duration, controllers=list(controllers) or None)
    progress, close = _progress_bar(s.name, quiet)

    def notice(line):
        click.echo(f"auvtrack: warning: {line}" if "moved to" in line else f"auvtrack: {line}", err=True)

    try:
        outcome = run_campaign(
            s,
            out,
            workers=workers,
            scheduler=scheduler,
            security=security,
            dashboard=dashboard,
            batch_size=batch_size,
            progress=progress,
            notice=notice,
        )
    except KeyboardInterrupt:
        close()
        click.echo(
            f"auvtrack: interrupted; finished batches are kept in {out}; run the same command to resume", err=True
        )
        raise
    close()
    _finish(out, outcome, figures=figures, no_report=no_report, quiet=quiet)


def _progress_bar(name, quiet):
    """(progress callback for run_campaign, close()) drawing a tqdm bar on stderr unless quiet."""
    bar = None

    def progress(p):
        nonlocal bar
        if quiet:
            return
        if bar is None:
            from tqdm import tqdm

            bar = tqdm(
                total=p.runs_total,
                initial=p.runs_done - p.runs_this_session,
                unit="run",
                desc=name,
                dynamic_ncols=True,
                file=click.get_text_stream("stderr"),
            )
        bar.update(p.runs_done - bar.n)
        bar.set_postfix(failures=p.failures, refresh=False)

    def close():
        if bar is not None:
            bar.close()

    return progress, close


def _finish(out, outcome, *, figures, no_report, quiet):
    """Figures, the one-line summary and the HTML report of a finished campaign."""
    if figures:
        from ..campaign_figures import write_campaign_figures

        write_campaign_figures(out)
    sm = outcome.summary
    if not quiet:
        click.echo(
            f"{sm['runs_done']}/{sm['runs']} runs ({outcome.runs_resumed} resumed, {outcome.runs_simulated} "
            f"simulated in {outcome.wall_time_s:.1f} s); "
            + "; ".join(f"{n}: {c['runs_ok']} ok, {c['runs_failed']} failed" for n, c in sm["controllers"].items())
            + f"; summary in {Path(out) / 'summary.md'}"
        )
    if not no_report:
        from ..campaign_report import write_campaign_report

        path = write_campaign_report(out)
        if not quiet:
            click.echo(f"report: {path}")


def rerun_timeseries(br) -> dict:
    """Time series (``TIMESERIES_COLUMNS``, reproduce order) of a 1-run BatchResult stored at every step."""
    from ...models.paper import STATE_LABELS
    from ..timeseries import TIMESERIES_COLUMNS

    keep = np.isfinite(br.x[0, :, 0])
    x, ref = br.x[0, keep], br.reference[0, keep]
    u, uc = br.u[0, keep], br.u_cmd[0, keep]
    cols = {"t": br.t[keep]}
    idx = {name: i for i, name in enumerate(STATE_LABELS)}
    for n in TIMESERIES_COLUMNS[1:13]:
        cols[n] = x[:, idx[n]]
    for n in TIMESERIES_COLUMNS[1:13]:
        cols[f"{n}_ref"] = ref[:, idx[n]]
    for k, n in enumerate(("T", "delta_r", "delta_s", "delta_b")):
        cols[n] = u[:, k]
    cols["delta_r_cmd"] = uc[:, 1]
    cols["delta_s_cmd"] = uc[:, 2]
    cols["V3"] = br.lyapunov[0, keep]
    return cols


def rerun_timeseries_csv(br) -> str:
    """``timeseries.csv`` text of ``rerun_timeseries(br)``."""
    from ..timeseries import timeseries_csv

    return timeseries_csv(rerun_timeseries(br))


def _clean(o):
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, (np.floating, np.integer)):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


@command.command("rerun")
@click.argument("directory", type=click.Path(file_okay=False, path_type=Path))
@click.argument("run_id", type=int)
@click.option(
    "--controller",
    default=None,
    metavar="NAME",
    help="Which controller of the campaign (its name in the results; default: the campaign's first).",
)
@click.option(
    "--out",
    "out",
    default=None,
    type=click.Path(file_okay=False, path_type=Path),
    help="Output directory (default DIR/rerun/RUN_ID-CONTROLLER).",
)
@format_option()
def rerun_command(directory, run_id, controller, out, series_format):
    """Re-simulate one run of a campaign alone, at full time resolution.

    Writes ``timeseries.parquet`` (or ``timeseries.csv``) and ``summary.json`` in the ``auvtrack reproduce``
    format, and checks
    the metrics against the campaign's stored row.

    \b
    Example:
      auvtrack campaign rerun runs/paper 17 --controller pid-los
    """
    from ...campaign import CampaignStore, rerun, spec_from_manifest
    from ...errors import ConfigError

    store = CampaignStore(directory)
    manifest = store.read_manifest()
    if manifest is None:
        raise ConfigError(
            f"{directory}: no campaign here (no manifest.json); run `auvtrack campaign SPEC --out {directory}`"
        )
    spec = spec_from_manifest(manifest, str(directory / "manifest.json"))
    name = controller or spec.controllers[0].name
    br, sample, row = rerun(spec, run_id, name)
    stored = None
    if store.batch_files():
        df = store.read_results()
        hit = df[(df["run_id"] == run_id) & (df["controller"] == name)]
        if len(hit):
            stored = hit.iloc[0]
    matches = None
    if stored is not None:
        keys = ("max_position_error_m", "final_position_error_m", "final_euler_error_deg")
        matches = bool(
            stored["status"] == row["status"]
            and all((stored[k] == row[k]) or (math.isnan(stored[k]) and math.isnan(row[k])) for k in keys)
        )
    cs = spec.controllers[[c.name for c in spec.controllers].index(name)]
    summary = dict(
        variant=name if not cs.is_backstepping else f"{name} ({cs.variant})",
        plant=spec.plant,
        status=row["status"],
        message=row["message"],
        final_position_error_m=row["final_position_error_m"],
        final_euler_error_deg=row["final_euler_error_deg"],
        max_position_error_m=row["max_position_error_m"],
        max_euler_error_deg=row.get("max_euler_error_deg"),
        rudder_saturated_fraction=row.get("rudder_saturated_fraction"),
        stern_saturated_fraction=row.get("stern_saturated_fraction"),
        settle_time_s=row.get("settle_time_s"),
        claims=[],
        reference=spec.trajectory,
        controller=dict(name=name, kind=cs.kind, variant=cs.variant),
        campaign=dict(
            name=spec.name,
            spec_hash=spec.hash(),
            run_id=run_id,
            seed=sample.seed,
            parameter_fraction=sample.parameter_fraction,
            hydro_factors=sample.hydro_factors.tolist(),
            initial_error=sample.initial_error.tolist(),
            current_ned_m_s=sample.current_ned_m_s.tolist(),
            trajectory_index=sample.trajectory_index,
            matches_campaign_row=matches,
        ),
        settings=dict(
            duration_s=spec.duration_s, dt_s=spec.dt_s, fin_limit_deg=spec.fin_limit_deg, divergence_m=spec.divergence_m
        ),
        package_version=manifest.get("package_version"),
    )
    out = out or directory / "rerun" / f"{run_id}-{name}"
    write_timeseries(out, rerun_timeseries(br), series_format)
    atomic_write_text(out / "summary.json", json.dumps(_clean(summary), indent=1, allow_nan=False) + "\n")
    click.echo(
        f"run {run_id} ({name}): {row['status']}, max position error {row['max_position_error_m']:.4g} m"
        + ("" if matches is None else f"; matches the campaign row: {matches}")
        + f"; written to {out}"
    )
