"""Self-contained interactive HTML report of a reproduction (or campaign) run directory.

A run directory holds one sub-directory per controller/plant variant::

    DIR/
      claims.md                  # optional, shown verbatim
      VARIANT/timeseries.parquet # one row per controller step (columns: TIMESERIES_COLUMNS),
                                 # or VARIANT/timeseries.csv (same columns)
      VARIANT/summary.json       # status, metrics, claims, settings and provenance

A directory that itself holds a time series and ``summary.json`` is read as
a single variant.  ``write_report()`` turns this into ``DIR/report.html``:
a rotatable 3-D view of the reference and actual paths with body-axis glyphs,
synchronised time plots (shared time axis) of the tracking errors, inputs with
their saturation limits and the Lyapunov function V3 (log scale), the claims of
every variant side by side, the controllers side by side (path and tracking errors,
settling, effort, fin activity, time at the limits: ``auvtrack.analysis.comparison``)
when there are several, and the settings/provenance of each run.

The page is the Jinja2 template ``templates/report.html.j2`` (autoescaped); this module prepares its data
(``report_data`` reads the directory, ``report_figures`` draws the plots).  The file embeds plotly.js, so
it opens without network access.  plotly, pandas and jinja2 are imported only when a report is built.
"""

from __future__ import annotations

from pathlib import Path

from .._version import __version__
from ..errors import ConfigError
from ._html import flatten, fmt, generated_at, plotly_div, render
from ._io import atomic_write_text
from .comparison_section import run_comparison
from .report_data import CLAIM_KEYS, SUMMARY_KEYS, VariantRun, load_run
from .report_figures import DEFAULT_MAX_POINTS, decimate_minmax, figure_3d, figure_time
from .timeseries import TIMESERIES_COLUMNS

# the names the tests and older scripts use
_fmt = fmt
_figure_3d = figure_3d
_figure_time = figure_time

__all__ = [
    "TIMESERIES_COLUMNS",
    "SUMMARY_KEYS",
    "CLAIM_KEYS",
    "VariantRun",
    "load_run",
    "render_report",
    "write_report",
    "decimate_minmax",
]

_METRICS = (
    ("plant", "plant"),
    ("status", "status"),
    ("final_position_error_m", "final position error [m]"),
    ("final_euler_error_deg", "final Euler error [deg]"),
    ("max_position_error_m", "max position error [m]"),
    ("rudder_saturated_fraction", "rudder saturated fraction"),
)


def _claim_key(claim: dict) -> str:
    """Claims are matched across variants by their optional ``id``, else by their text."""
    return fmt(claim["id"]) if claim.get("id") is not None else fmt(claim["claim"])


def _claim_rows(runs) -> list[dict]:
    """One row per claim (in first-seen order): its text, paper value, rule and each variant's entry or None."""
    order, first = [], {}
    for run in runs:
        for claim in run.summary["claims"]:
            key = _claim_key(claim)
            if key not in first:
                order.append(key)
                first[key] = claim
    rows = []
    for key in order:
        claim = first[key]
        matches = [next((c for c in run.summary["claims"] if _claim_key(c) == key), None) for run in runs]
        rows.append(dict(claim=claim["claim"], paper=claim["paper"], rule=claim.get("rule"), matches=matches))
    return rows


def _anchor(name: str) -> str:
    return "variant-" + "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in name)


def _variant_context(k: int, run: VariantRun, *, max_points: int, glyph_interval_s: float | None) -> dict:
    config = {"displaylogo": False, "responsive": True, "scrollZoom": "gl3d"}  # page scroll stays free
    s = run.summary
    skip = set(SUMMARY_KEYS)
    return dict(
        name=run.name,
        anchor=_anchor(run.name),
        status=s["status"],
        variant=s["variant"],
        plant=s["plant"],
        duration=float(run.t[-1] - run.t[0]),
        steps=len(run.t),
        div3d=plotly_div(
            figure_3d(run, max_points=max_points, glyph_interval_s=glyph_interval_s), f"plot3d-{k}", config
        ),
        divt=plotly_div(figure_time(run, max_points=max_points), f"plottime-{k}", config),
        settings=list(flatten({key: v for key, v in s.items() if key not in skip})),
    )


def render_report(
    runs,
    *,
    title: str = "auvtrack report",
    claims_md: str | None = None,
    max_points: int = DEFAULT_MAX_POINTS,
    glyph_interval_s: float | None = None,
) -> str:
    """Build the report HTML (a string) from loaded variants.

    Parameters
    ----------
    runs : sequence of VariantRun
        As returned by ``load_run()``.
    title : str
    claims_md : str, optional
        Text of ``claims.md``, shown verbatim.
    max_points : int
        Maximum number of samples per time-plot trace and per 3-D path.
    glyph_interval_s : float, optional
        Time between attitude glyphs [s]; default: a round number giving about 40 glyphs.

    Returns
    -------
    str
        A complete HTML document with plotly.js embedded.
    """
    runs = tuple(runs)
    if not runs:
        raise ConfigError("no variants to report")
    variants = [
        _variant_context(k, r, max_points=max_points, glyph_interval_s=glyph_interval_s) for k, r in enumerate(runs)
    ]
    metric_rows = [
        dict(label=label, status=key == "status", cells=[r.summary[key] for r in runs]) for key, label in _METRICS
    ]
    return render(
        "report.html.j2",
        title=title,
        version=__version__,
        generated=generated_at(),
        variants=variants,
        metric_rows=metric_rows,
        claims=_claim_rows(runs),
        claims_md=claims_md,
        comparison=run_comparison(runs) if len(runs) > 1 else None,
    )


def write_report(
    run_dir, *, out=None, max_points: int = DEFAULT_MAX_POINTS, glyph_interval_s: float | None = None
) -> Path:
    """Read a run directory and write its self-contained HTML report atomically.

    Parameters
    ----------
    run_dir : str or Path
        Reproduction or campaign directory (see the module docstring for its layout).
    out : str or Path, optional
        Output file; default ``run_dir / "report.html"``.
    max_points : int
        Maximum samples per plotted trace (long series are min/max decimated).
    glyph_interval_s : float, optional
        Time between attitude glyphs along the paths [s].

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ConfigError
        ``run_dir`` or one of its files is missing or malformed; nothing is written.
    """
    run_dir = Path(run_dir)
    runs = load_run(run_dir)
    claims_path = run_dir / "claims.md"
    claims_md = None
    if claims_path.is_file():
        try:
            claims_md = claims_path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError(f"{claims_path}: not a readable UTF-8 text file ({exc})") from None
    text = render_report(
        runs,
        title=f"auvtrack report: {run_dir.resolve().name}",
        claims_md=claims_md,
        max_points=max_points,
        glyph_interval_s=glyph_interval_s,
    )
    out = run_dir / "report.html" if out is None else Path(out)
    atomic_write_text(out, text)
    return out
