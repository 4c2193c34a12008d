"""``auvtrack report DIR``: write the interactive HTML report of a run directory."""

from __future__ import annotations

from pathlib import Path

import click

__all__ = ["command"]


@click.command("report")
@click.argument("run_dir", type=click.Path(path_type=Path))
@click.option(
    "--out",
    "-o",
    type=click.Path(path_type=Path),
    default=None,
    help="Output HTML file [default: RUN_DIR/report.html].",
)
@click.option(
    "--max-points",
    type=click.IntRange(min=4),
    default=3000,
    show_default=True,
    help="Maximum samples per plotted trace (long series are min/max decimated).",
)
@click.option(
    "--glyph-interval",
    "glyph_interval_s",
    type=click.FloatRange(min=0.0, min_open=True),
    default=None,
    help="Seconds between attitude glyphs on the 3-D paths [default: ~40 glyphs].",
)
def command(run_dir: Path, out: Path | None, max_points: int, glyph_interval_s: float | None) -> None:
    """Write a self-contained interactive HTML report of RUN_DIR.

    RUN_DIR holds one sub-directory per variant with timeseries.parquet (or
    timeseries.csv) and summary.json (as written by `auvtrack reproduce`).  The report embeds
    plotly.js and opens offline: 3-D paths with attitude glyphs, synchronised
    error/input/V3 plots, the paper's claims per variant, settings and
    provenance.  A campaign directory (manifest.json and results/, as written by
    `auvtrack campaign`) gets the campaign report instead: controllers side by
    side, error distributions, envelopes, worst runs and the manifest.

    \b
    Example:
      auvtrack reproduce --out results/
      auvtrack report results/            # writes results/report.html
      auvtrack report runs/paper          # a campaign directory
    """
    from ..campaign_report import is_campaign_dir
    from ..report import write_report

    if out is not None:
        from ...errors import ConfigError

        if out.is_dir():
            raise ConfigError(f"{out}: is a directory; give the HTML file to write")
        if out.exists() and out.resolve() != (run_dir / "report.html").resolve() and out.suffix.lower() != ".html":
            raise ConfigError(f"{out}: exists and is not an HTML report (an input of the run?); choose another --out")
        if (
            run_dir.is_dir()
            and out.exists()
            and run_dir.resolve() in out.resolve().parents
            and out.name in ("timeseries.parquet", "timeseries.csv", "summary.json", "manifest.json")
        ):
            raise ConfigError(f"{out}: is an input of the report; choose another --out")
    if is_campaign_dir(run_dir):  # manifest.json / results/ of `auvtrack campaign`
        from ...campaign import CampaignStore
        from ...errors import ConfigError
        from ..campaign_report import write_campaign_report

        dup = CampaignStore(run_dir).duplicated_run()
        if dup is not None:
            raise ConfigError(
                f"{run_dir}: run {dup} is stored more than once (two campaigns wrote this directory, "
                "or its files were copied by hand); the report would count runs twice: rerun the "
                "campaign into a new --out directory"
            )
        path = write_campaign_report(run_dir, out=out)
    else:
        path = write_report(run_dir, out=out, max_points=max_points, glyph_interval_s=glyph_interval_s)
    click.echo(f"wrote {path}")
