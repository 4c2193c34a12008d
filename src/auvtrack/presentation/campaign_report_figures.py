"""Plotly figures of the campaign report (``campaign_report.py``): outcomes per controller, error
distributions, success rate against the parameter error, and error envelopes over time.

plotly is imported only when a figure is built.
"""

from __future__ import annotations

import html
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from .report_figures import f32 as _f32

if TYPE_CHECKING:
    from pandas import DataFrame
    from plotly.graph_objects import Figure

__all__ = [
    "ENVELOPE_PERCENTILES",
    "N_PARAMETER_BINS",
    "colour",
    "envelope",
    "figure_status",
    "figure_distributions",
    "figure_success_vs_parameter",
    "figure_envelopes",
    "parameter_error_column",
]

#: Percentiles of the envelope plots: lower band edge, median, upper band edge (central 95 %).
ENVELOPE_PERCENTILES = (2.5, 50.0, 97.5)
N_PARAMETER_BINS = 8
_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf")
_STATUS_COLOURS = {"ok": "#2ca02c", "diverged": "#d62728", "error": "#7f7f7f"}
_DISTRIBUTIONS = (  # column, label, log axis
    ("final_position_error_m", "final position error [m]", True),
    ("max_position_error_m", "peak position error [m]", True),
    ("final_euler_error_deg", "final Euler error [deg]", True),
    ("max_euler_error_deg", "peak Euler error [deg]", True),
    ("settle_time_s", "settle time [s] (ok runs that settled)", False),
)
_TRACES = (("position_error_trace_m", "position error [m]"), ("euler_error_trace_deg", "Euler error [deg]"))


def colour(k: int) -> str:
    return _PALETTE[k % len(_PALETTE)]


def _status_colour(status: str, k: int) -> str:
    others = ("#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#ff7f0e")
    return _STATUS_COLOURS.get(status, others[k % len(others)])


def figure_status(summary: dict):
    """Stacked bars: runs of each status per controller, success rate in the hover."""
    import plotly.graph_objects as go

    names = list(summary["controllers"])
    statuses = sorted(
        {s for c in summary["controllers"].values() for s in c["status_counts"]}, key=lambda s: (s != "ok", s)
    )
    fig = go.Figure()
    for k, status in enumerate(statuses):
        counts = [int(summary["controllers"][n]["status_counts"].get(status, 0)) for n in names]
        fig.add_trace(
            go.Bar(
                x=names,
                y=counts,
                name=status,
                marker_color=_status_colour(status, k),
                hovertemplate=f"%{{x}}: %{{y}} runs {html.escape(status)}<extra></extra>",
            )
        )
    rates = [summary["controllers"][n]["success_rate"] for n in names]
    totals = [summary["controllers"][n]["runs_total"] for n in names]
    fig.add_trace(
        go.Scatter(
            x=names,
            y=totals,
            mode="text",
            showlegend=False,
            hoverinfo="skip",
            text=["–" if r is None else f"{100 * r:.1f} % ok" for r in rates],
            textposition="top center",
        )
    )
    fig.update_layout(
        barmode="stack",
        title="Outcome of every run, per controller (same sampled runs)",
        yaxis_title="runs",
        height=380,
        margin=dict(l=60, r=20, t=50, b=40),
        yaxis=dict(range=[0, 1.15 * max(totals + [1])]),
    )
    return fig


def figure_distributions(results: DataFrame, names: Sequence[str]) -> Figure:
    """Box plots (all points shown) of the error metrics and settle times per controller."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    rows = [d for d in _DISTRIBUTIONS if d[0] in results.columns]
    fig = make_subplots(rows=len(rows), cols=1, subplot_titles=[d[1] for d in rows], vertical_spacing=0.06)
    for row, (col, label, log) in enumerate(rows, start=1):
        for k, name in enumerate(names):
            d = results[results["controller"] == name]
            v = d[col].to_numpy(dtype=float)
            keep = np.isfinite(v) & ((v > 0) if log else True)
            text = [f"run {int(r)}, {s}" for r, s in zip(d["run_id"].to_numpy()[keep], d["status"].to_numpy()[keep])]
            fig.add_trace(
                go.Box(
                    y=_f32(v[keep]),
                    x=[name] * int(keep.sum()),
                    name=name,
                    text=text,
                    marker_color=colour(k),
                    boxpoints="all",
                    jitter=0.4,
                    pointpos=0,
                    marker=dict(size=3, opacity=0.6),
                    line=dict(width=1.5),
                    legendgroup=name,
                    showlegend=row == 1,
                    hovertemplate=f"{label}: %{{y:.4g}}<br>%{{text}}<extra>{html.escape(name)}</extra>",
                ),
                row=row,
                col=1,
            )
        if log:
            fig.update_yaxes(type="log", exponentformat="power", row=row, col=1)
    # the same controller at the same place in every row, even where it has no values
    fig.update_xaxes(type="category", categoryorder="array", categoryarray=names, range=[-0.5, len(names) - 0.5])
    fig.update_layout(height=300 * len(rows), margin=dict(l=70, r=20, t=50, b=40))
    return fig


def parameter_error_column(results: DataFrame) -> tuple[str, str]:
    if "parameter_error_rms" in results.columns:
        return "parameter_error_rms", "RMS parameter error of the controller's model [%]"
    return "parameter_fraction", "sampled parameter-error fraction [%]"


def figure_success_vs_parameter(results: DataFrame, names: Sequence[str]) -> Figure:
    """Success rate in quantile bins of the parameter-error size (one point if it is fixed)."""
    import plotly.graph_objects as go

    col, label = parameter_error_column(results)
    x_all = results[col].to_numpy(dtype=float)
    x_all = x_all[np.isfinite(x_all)]
    spread = len(x_all) > 0 and np.ptp(x_all) > 1e-9 * max(1e-12, float(np.abs(x_all).max()))
    edges = np.unique(np.quantile(x_all, np.linspace(0.0, 1.0, N_PARAMETER_BINS + 1))) if spread else np.zeros(1)
    fig = go.Figure()
    for k, name in enumerate(names):
        d = results[results["controller"] == name]
        x = d[col].to_numpy(dtype=float)
        ok = (d["status"] == "ok").to_numpy()
        centres: list[float] | np.ndarray
        if len(edges) < 2:  # the parameter error is fixed: a single bin
            centres, count = [float(np.nanmean(x)) if len(x) else 0.0], [len(ok)]
            rate = [float(ok.mean()) if len(ok) else None]
        else:
            idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
            centres = 0.5 * (edges[:-1] + edges[1:])
            count = [int(np.sum(idx == i)) for i in range(len(centres))]
            rate = [float(ok[idx == i].mean()) if count[i] else None for i in range(len(centres))]
        fig.add_trace(
            go.Scatter(
                x=100.0 * np.asarray(centres, dtype=float),
                y=rate,
                customdata=count,
                name=name,
                mode="lines+markers" if len(centres) > 1 else "markers",
                line=dict(color=colour(k)),
                marker=dict(size=7 if len(centres) > 1 else 12, color=colour(k)),
                hovertemplate="parameter error %{x:.3g} %: success %{y:.0%} of %{customdata} runs"
                f"<extra>{html.escape(name)}</extra>",
            )
        )
    fig.update_layout(
        title="Success rate against the size of the parameter error (quantile bins)",
        xaxis_title=label,
        yaxis=dict(title="success rate", range=[-0.05, 1.05], tickformat=".0%"),
        height=380,
        margin=dict(l=60, r=20, t=50, b=50),
    )
    return fig


def _trace_matrix(series) -> np.ndarray:
    rows = [np.asarray(v, dtype=float) for v in series]
    if not rows:
        return np.zeros((0, 0))
    n = max(len(r) for r in rows)
    out = np.full((len(rows), n), np.nan)
    for i, r in enumerate(rows):
        out[i, : len(r)] = r
    return out


def envelope(traces):
    """Envelope of error traces over time.

    Parameters
    ----------
    traces : (n_runs, n_samples) array
        NaN where a run has stopped.

    Returns
    -------
    low, median, high : (n_samples,) arrays
        The ``ENVELOPE_PERCENTILES`` over the runs still flying (NaN where none is).
    flying : (n_samples,) int array
        Number of runs with a finite value.
    """
    traces = np.asarray(traces, dtype=float)
    with warnings.catch_warnings():  # columns where every run has stopped are all-NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        low, med, high = np.nanpercentile(traces, ENVELOPE_PERCENTILES, axis=0)
    return low, med, high, np.isfinite(traces).sum(axis=0)


def _envelope_traces(fig, t, tr, name: str, colour_: str, *, row: int, flying_row: int | None) -> None:
    """Band (upper edge, then lower edge filled to it), median, and (on ``flying_row``) the runs still flying."""
    import plotly.graph_objects as go

    lo_p, _, hi_p = ENVELOPE_PERCENTILES
    low, med, high, flying = envelope(tr)
    band = dict(mode="lines", line=dict(width=0, color=colour_), legendgroup=name, showlegend=False, hoverinfo="skip")
    fig.add_trace(go.Scatter(x=_f32(t), y=_f32(high), **band), row=row, col=1)
    fig.add_trace(
        go.Scatter(
            x=_f32(t),
            y=_f32(low),
            fill="tonexty",
            fillcolor=_rgba(colour_, 0.22),
            name=f"{name} {lo_p:g}-{hi_p:g} %",
            **band,
        ),
        row=row,
        col=1,
    )
    fig.add_trace(
        go.Scatter(
            x=_f32(t),
            y=_f32(med),
            mode="lines",
            line=dict(width=2, color=colour_),
            name=name,
            legendgroup=name,
            showlegend=row == 1,
            customdata=np.stack([_f32(low), _f32(high)], axis=-1),
            hovertemplate=f"median %{{y:.3g}} ({lo_p:g}-{hi_p:g} %: %{{customdata[0]:.3g}}"
            f"-%{{customdata[1]:.3g}})<extra>{html.escape(name)}</extra>",
        ),
        row=row,
        col=1,
    )
    if flying_row is not None:
        fig.add_trace(
            go.Scatter(
                x=_f32(t),
                y=flying,
                mode="lines",
                line=dict(width=1.5, color=colour_, shape="hv"),
                name=name,
                legendgroup=name,
                showlegend=False,
                hovertemplate=f"%{{y}} runs flying<extra>{html.escape(name)}</extra>",
            ),
            row=flying_row,
            col=1,
        )


def figure_envelopes(results, names, dt_trace_s: float):
    """Median and central 95 % band of the stored error traces per controller, and the runs still flying;
    None if the campaign stores no traces."""
    from plotly.subplots import make_subplots

    rows = [(c, label) for c, label in _TRACES if c in results.columns]
    if not rows:
        return None
    titles = [f"{label}: median and central 95 % band" for _, label in rows] + ["runs still flying"]
    fig = make_subplots(
        rows=len(rows) + 1,
        cols=1,
        shared_xaxes=True,
        vertical_spacing=0.05,
        subplot_titles=titles,
        row_heights=[1.0] * len(rows) + [0.5],
    )
    for row, (col, label) in enumerate(rows, start=1):
        for k, name in enumerate(names):
            tr = _trace_matrix(results.loc[results["controller"] == name, col])
            if tr.size == 0:
                continue
            t = np.arange(tr.shape[1]) * dt_trace_s
            _envelope_traces(fig, t, tr, name, colour(k), row=row, flying_row=len(rows) + 1 if row == 1 else None)
        fig.update_yaxes(type="log", exponentformat="power", title_text=label, row=row, col=1)
    fig.update_yaxes(title_text="runs", rangemode="tozero", row=len(rows) + 1, col=1)
    fig.update_xaxes(title_text="time t [s] (runs that stop leave the envelope)", row=len(rows) + 1, col=1)
    fig.update_layout(height=330 * len(rows) + 220, margin=dict(l=70, r=20, t=50, b=40), hovermode="x")
    return fig


def _rgba(hex_colour: str, alpha: float) -> str:
    r, g, b = (int(hex_colour[i : i + 2], 16) for i in (1, 3, 5))
    return f"rgba({r},{g},{b},{alpha})"
