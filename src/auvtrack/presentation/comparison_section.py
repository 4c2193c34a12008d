"""The "Controllers side by side" section of the run and campaign reports (issue #14 item 4).

The numbers are :func:`auvtrack.analysis.comparison.comparison_metrics`: computed here from each variant's
time series for a run report; read from the result files' columns of the same names for a campaign (per
controller: median over the runs and the 95th percentile), where the campaign's own columns of the same
meaning (``settle_time_s``, ``final_euler_error_deg``) stand in when the comparison columns are absent.
The template (macro ``comparison_block`` in ``templates/_macros.html.j2``) prints the table and the figure.
"""

from __future__ import annotations

import html
import math
from typing import Any

import numpy as np

from ..analysis.comparison import comparison_metrics
from ._html import fmt, is_number, plotly_div
from .campaign_report_figures import colour

__all__ = ["COMPARISON_ROWS", "run_comparison", "campaign_comparison"]

_DEG = 180.0 / math.pi
#: (metric key, label, display scale); lower is better for every one of them.
COMPARISON_ROWS = (
    ("rms_path_error_m", "path error RMS [m] (to the path given)", 1.0),
    ("max_path_error_m", "path error max [m]", 1.0),
    ("rms_polyline_error_m", "polyline error RMS [m]", 1.0),
    ("rms_position_error_m", "position error RMS [m]", 1.0),
    ("final_position_error_m", "final position error [m]", 1.0),
    ("rms_euler_error_rad", "Euler error RMS [deg]", _DEG),
    ("final_euler_error_rad", "final Euler error [deg]", _DEG),
    ("settle_time_s", "settling time [s] of the position error", 1.0),
    ("control_effort_J", "control effort [J] (∫|shaft power| dt, or ∫|T u| dt)", 1.0),
    ("fin_activity_rad", "fin activity [deg] (∑ fins ∫|fin rate| dt)", _DEG),
    ("time_at_limit_delta_r", "time at limit: rudder [%]", 100.0),
    ("time_at_limit_delta_s", "time at limit: stern plane [%]", 100.0),
    ("time_at_limit_delta_b", "time at limit: bow plane [%]", 100.0),
    ("time_at_limit_T", "time at limit: thrust [%]", 100.0),
    ("time_at_limit_n_rpm", "time at limit: shaft speed [%]", 100.0),
    ("time_per_step_median_s", "compute time per control step, median [ms]", 1e3),
    ("time_per_step_p99_s", "compute time per control step, 99th percentile [ms]", 1e3),
)
# campaign columns that stand in for a comparison metric: (comparison key, column, scale to the comparison unit)
_CAMPAIGN_STAND_INS = {"final_euler_error_rad": ("final_euler_error_deg", 1.0 / _DEG)}
_FIN_LIMIT_DEG_DEFAULT = 30.0


def _best(vals: list) -> list[bool]:
    """True for the smallest finite value(s), when the values differ by more than 0.1 %."""
    finite = [float(v) for v in vals if is_number(v)]
    if len(finite) < 2:
        return [False] * len(vals)
    lo, hi = min(finite), max(finite)
    if hi - lo <= 1e-3 * max(abs(lo), 1e-12):
        return [False] * len(vals)
    return [is_number(v) and float(v) - lo <= 1e-9 * max(abs(lo), 1e-300) for v in vals]


def _rows(names: list[str], values: dict[str, list], texts: dict[str, list[str]]) -> list[dict]:
    """Table rows: the metrics any controller has, the smallest value of each row marked."""
    rows = []
    for key, label, _ in COMPARISON_ROWS:
        if key in values:
            cells = [dict(text=t, best=b) for t, b in zip(texts[key], _best(values[key]))]
            rows.append(dict(key=key, label=label, cells=cells))
    return rows


def _figure(names: list[str], values: dict[str, list], upper: dict[str, list] | None = None):
    """One small bar chart per metric (display units), a bar per controller; whiskers to ``upper``."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    keys = [(k, label, s) for k, label, s in COMPARISON_ROWS if k in values]
    ncols = 3
    nrows = max(1, math.ceil(len(keys) / ncols))
    fig = make_subplots(rows=nrows, cols=ncols, subplot_titles=[label for _, label, _ in keys], vertical_spacing=0.12)
    for i, (key, label, scale) in enumerate(keys):
        row, col = divmod(i, ncols)
        y = [v * scale if is_number(v) else None for v in values[key]]
        err = None
        if upper is not None:
            up = [u * scale - v if is_number(u) and v is not None else 0.0 for u, v in zip(upper[key], y)]
            err = dict(type="data", symmetric=False, array=up, arrayminus=[0.0] * len(up), width=3)
        fig.add_trace(
            go.Bar(
                x=names,
                y=y,
                marker_color=[colour(k) for k in range(len(names))],
                error_y=err,
                showlegend=False,
                hovertemplate=f"%{{x}}: %{{y:.4g}}<extra>{html.escape(label)}</extra>",
            ),
            row=row + 1,
            col=col + 1,
        )
    fig.update_xaxes(type="category")
    fig.update_layout(height=260 * nrows + 60, margin=dict(l=60, r=20, t=50, b=40), bargap=0.35)
    return fig


def _run_limits(run) -> dict[str, float]:
    fin_deg = run.fin_limit_deg if run.fin_limit_deg is not None else _FIN_LIMIT_DEG_DEFAULT
    limits = {f: math.radians(fin_deg) for f in ("delta_r", "delta_s", "delta_b")}
    if run.thrust_limit_N is not None:
        limits["T"] = run.thrust_limit_N
    return limits


def run_comparison(runs) -> dict | None:
    """Table and figure of the comparison metrics of a run report's variants (None for fewer than 2)."""
    runs = tuple(runs)
    if len(runs) < 2:
        return None
    names = [r.name for r in runs]
    metrics = []
    for run in runs:
        try:
            metrics.append(comparison_metrics(run.columns, limits=_run_limits(run)))
        except ValueError:  # fewer than 2 finite samples: the variant's cells stay empty
            metrics.append({})
    keys = [k for k, _, _ in COMPARISON_ROWS if any(k in m for m in metrics)]
    values: dict[str, list[Any]] = {k: [m.get(k) for m in metrics] for k in keys}
    scale = {k: s for k, _, s in COMPARISON_ROWS}
    texts = {k: [fmt(v * scale[k]) if is_number(v) else fmt(v) for v in values[k]] for k in keys}
    basis = sorted({m["effort_basis"] for m in metrics if "effort_basis" in m})
    fin = sorted({fmt(r.fin_limit_deg or _FIN_LIMIT_DEG_DEFAULT) for r in runs})
    note = (
        "Each variant's whole time series (auvtrack.analysis.comparison): path error to the reference curve "
        "(closest point), tracking errors, settling, control effort (" + ", ".join(basis or ["–"]) + "), fin "
        f"activity (total variation of the applied fins), time at the fin limit ±{'/'.join(fin)}° and at the "
        "thrust limit when the summary names one. The smallest value of each row is in bold."
    )
    return dict(
        names=names,
        rows=_rows(names, values, texts),
        note=note,
        div=plotly_div(_figure(names, values), "plot-comparison"),
    )


def _column(results, key: str):
    if key in results.columns:
        return key, 1.0
    return _CAMPAIGN_STAND_INS.get(key, (None, 1.0))


def campaign_comparison(results, names: list[str]) -> dict | None:
    """Per-controller median (and 95th percentile) of the comparison columns the results hold; None when
    there are fewer than 2 controllers or no such column."""
    if len(names) < 2:
        return None
    values: dict[str, list] = {}
    upper: dict[str, list] = {}
    texts: dict[str, list[str]] = {}
    for key, _, scale in COMPARISON_ROWS:
        column, to_unit = _column(results, key)
        if column is None:
            continue
        med: list[float | None] = []
        p95: list[float | None] = []
        text: list[str] = []
        for name in names:
            v = results.loc[results["controller"] == name, column].to_numpy(dtype=float) * to_unit
            v = v[np.isfinite(v)]
            if v.size == 0:
                med.append(None)
                p95.append(None)
                text.append("–")
                continue
            m, q = float(np.median(v)), float(np.percentile(v, 95))
            med.append(m)
            p95.append(q)
            text.append(f"{fmt(m * scale)} ({fmt(q * scale)}) n = {v.size}")
        values[key], upper[key], texts[key] = med, p95, text
    if not values:
        return None
    note = (
        "Per controller over all runs with a finite value: median (95th percentile), n runs; the bars are the "
        "medians, the whiskers reach the 95th percentile. Metrics of auvtrack.analysis.comparison stored in the "
        "result files (settling: the campaign's settle_position_m band); the smallest median of each row is in bold."
    )
    div = plotly_div(_figure(names, values, upper), "plot-comparison")
    return dict(names=names, rows=_rows(names, values, texts), note=note, div=div)
