"""Self-contained interactive HTML report of a campaign directory.

A campaign directory (``auvtrack campaign SPEC --out DIR``, see ``docs/campaigns.md``) holds::

    DIR/manifest.json              spec hash, spec text, package version, master seed, sessions
    DIR/results/batch-*.parquet    one row per (run, controller)
    DIR/summary.json               success rates, distributions, worst runs (written at the end)

``write_campaign_report()`` turns it into ``DIR/report.html``: the controllers side by side
(success rates and status counts, from ``summary.json``), box plots of the final and peak
position and attitude errors and of the settle times per controller, the success rate against
the size of the controller's parameter error, error envelopes over time (median and central
95 % band per controller, when the traces are stored), the worst runs with their seeds and the
``auvtrack campaign rerun`` command, and the manifest (provenance).

The file embeds plotly.js, so it opens without network access, and it is written atomically.
plotly, pandas and pyarrow are imported only when a report is built.
"""

from __future__ import annotations

import datetime as _dt
import html
import json
import shlex
import warnings
from pathlib import Path

import numpy as np

from .._version import __version__
from ..errors import ConfigError
from ._io import atomic_write_text
from .report import _CSS, _e, _f32, _flatten, _is_number, _status_class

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
#: Percentiles of the envelope plots: lower band edge, median, upper band edge (central 95 %).
ENVELOPE_PERCENTILES = (2.5, 50.0, 97.5)

_MANIFEST, _RESULTS, _SUMMARY = "manifest.json", "results", "summary.json"
_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf")
_STATUS_COLOURS = {"ok": "#2ca02c", "diverged": "#d62728", "error": "#7f7f7f"}
_DISTRIBUTIONS = (  # column, label, log axis
    ("final_position_error_m", "final position error [m]", True),
    ("max_position_error_m", "peak position error [m]", True),
    ("final_euler_error_deg", "final Euler error [deg]", True),
    ("max_euler_error_deg", "peak Euler error [deg]", True),
    ("settle_time_s", "settle time [s] (ok runs that settled)", False),
)
_SUMMARY_METRICS = (
    ("final_position_error_m", "final position error [m]"),
    ("max_position_error_m", "peak position error [m]"),
    ("final_euler_error_deg", "final Euler error [deg]"),
    ("max_euler_error_deg", "peak Euler error [deg]"),
    ("settle_time_s", "settle time [s]"),
    ("rudder_saturated_fraction", "rudder saturated fraction"),
    ("stern_saturated_fraction", "stern saturated fraction"),
)
_TRACES = (("position_error_trace_m", "position error [m]"), ("euler_error_trace_deg", "Euler error [deg]"))
_N_PARAMETER_BINS = 8


# ----------------------------------------------------------------------------- loading


def is_campaign_dir(path) -> bool:
    """True if ``path`` looks like a campaign directory (``manifest.json`` or ``results/*.parquet``)."""
    path = Path(path)
    results = path / _RESULTS
    return (path / _MANIFEST).is_file() or (results.is_dir() and any(results.glob("*.parquet")))


def _read_json_object(path: Path, what: str) -> dict:
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ConfigError(f"{path}: not a readable {what} ({exc})") from None
    if not isinstance(obj, dict):
        raise ConfigError(f"{path}: must hold a JSON object, not {type(obj).__name__}")
    return obj


def _read_results(results_dir: Path):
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


def _check_summary(path: Path, summary: dict) -> None:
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


def load_campaign(campaign_dir):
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


# ----------------------------------------------------------------------------- figures


def _colour(k: int) -> str:
    return _PALETTE[k % len(_PALETTE)]


def _status_colour(status: str, k: int) -> str:
    others = ("#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#ff7f0e")
    return _STATUS_COLOURS.get(status, others[k % len(others)])


def _figure_status(summary: dict):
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


def _figure_distributions(results, names):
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
                    marker_color=_colour(k),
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


def _parameter_error(results):
    if "parameter_error_rms" in results.columns:
        return "parameter_error_rms", "RMS parameter error of the controller's model [%]"
    return "parameter_fraction", "sampled parameter-error fraction [%]"


def _figure_success_vs_parameter(results, names):
    """Success rate in quantile bins of the parameter-error size (one point if it is fixed)."""
    import plotly.graph_objects as go

    col, label = _parameter_error(results)
    x_all = results[col].to_numpy(dtype=float)
    x_all = x_all[np.isfinite(x_all)]
    spread = len(x_all) > 0 and np.ptp(x_all) > 1e-9 * max(1e-12, float(np.abs(x_all).max()))
    edges = np.unique(np.quantile(x_all, np.linspace(0.0, 1.0, _N_PARAMETER_BINS + 1))) if spread else np.zeros(1)
    fig = go.Figure()
    for k, name in enumerate(names):
        d = results[results["controller"] == name]
        x = d[col].to_numpy(dtype=float)
        ok = (d["status"] == "ok").to_numpy()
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
                line=dict(color=_colour(k)),
                marker=dict(size=7 if len(centres) > 1 else 12, color=_colour(k)),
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


def _figure_envelopes(results, names, dt_trace_s: float):
    import plotly.graph_objects as go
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
    lo_p, _, hi_p = ENVELOPE_PERCENTILES
    for row, (col, label) in enumerate(rows, start=1):
        for k, name in enumerate(names):
            tr = _trace_matrix(results.loc[results["controller"] == name, col])
            if tr.size == 0:
                continue
            t = np.arange(tr.shape[1]) * dt_trace_s
            low, med, high, flying = envelope(tr)
            colour = _colour(k)
            fig.add_trace(
                go.Scatter(
                    x=_f32(t),
                    y=_f32(high),
                    mode="lines",
                    line=dict(width=0, color=colour),
                    legendgroup=name,
                    showlegend=False,
                    hoverinfo="skip",
                ),
                row=row,
                col=1,
            )
            fig.add_trace(
                go.Scatter(
                    x=_f32(t),
                    y=_f32(low),
                    mode="lines",
                    line=dict(width=0, color=colour),
                    fill="tonexty",
                    fillcolor=_rgba(colour, 0.22),
                    legendgroup=name,
                    showlegend=False,
                    name=f"{name} {lo_p:g}-{hi_p:g} %",
                    hoverinfo="skip",
                ),
                row=row,
                col=1,
            )
            fig.add_trace(
                go.Scatter(
                    x=_f32(t),
                    y=_f32(med),
                    mode="lines",
                    line=dict(width=2, color=colour),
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
            if row == 1:
                fig.add_trace(
                    go.Scatter(
                        x=_f32(t),
                        y=flying,
                        mode="lines",
                        line=dict(width=1.5, color=colour, shape="hv"),
                        name=name,
                        legendgroup=name,
                        showlegend=False,
                        hovertemplate=f"%{{y}} runs flying<extra>{html.escape(name)}</extra>",
                    ),
                    row=len(rows) + 1,
                    col=1,
                )
        fig.update_yaxes(type="log", exponentformat="power", title_text=label, row=row, col=1)
    fig.update_yaxes(title_text="runs", rangemode="tozero", row=len(rows) + 1, col=1)
    fig.update_xaxes(title_text="time t [s] (runs that stop leave the envelope)", row=len(rows) + 1, col=1)
    fig.update_layout(height=330 * len(rows) + 220, margin=dict(l=70, r=20, t=50, b=40), hovermode="x")
    return fig


def _rgba(hex_colour: str, alpha: float) -> str:
    r, g, b = (int(hex_colour[i : i + 2], 16) for i in (1, 3, 5))
    return f"rgba({r},{g},{b},{alpha})"


# ----------------------------------------------------------------------------- tables


def _rate(rate) -> str:
    return "–" if not _is_number(rate) else f"{100 * rate:.1f} %"


def _controllers_table(summary: dict) -> str:
    head = "<tr><th>controller</th><th>runs</th><th>ok</th><th>failed</th><th>success rate</th><th>statuses</th></tr>"
    body = []
    for name, c in summary["controllers"].items():
        statuses = ", ".join(
            f"<span class='{_status_class(s)}'>{html.escape(str(s))}</span> {_e(n)}"
            for s, n in c["status_counts"].items()
        )
        body.append(
            f"<tr data-controller='{html.escape(name, quote=True)}'><th>{html.escape(name)}</th>"
            f"<td>{_e(c['runs_total'])}</td><td>{_e(c['runs_ok'])}</td><td>{_e(c['runs_failed'])}</td>"
            f"<td>{_rate(c['success_rate'])}</td><td>{statuses}</td></tr>"
        )
    return f"<table id='controllers-table'>{head}{''.join(body)}</table>"


def _stats_cell(stats) -> str:
    if not isinstance(stats, dict) or not stats.get("n"):
        return "<td class='na'>–</td>"
    return (
        f"<td>{_e(stats['median'])} / {_e(stats['p95'])} / {_e(stats['max'])}"
        f" <span class='muted'>(n = {_e(stats['n'])})</span></td>"
    )


def _distributions_table(summary: dict) -> str:
    names = list(summary["controllers"])
    head = (
        "<tr><th rowspan=2>metric</th>"
        + "".join(f"<th colspan=2>{html.escape(n)}</th>" for n in names)
        + "</tr><tr>"
        + "".join("<th>ok runs</th><th>all runs</th>" for _ in names)
        + "</tr>"
    )
    body = []
    for key, label in _SUMMARY_METRICS:
        dists = [summary["controllers"][n]["distributions"].get(key) for n in names]
        if not any(dists):
            continue
        cells = "".join(_stats_cell((d or {}).get("ok_runs")) + _stats_cell((d or {}).get("all_runs")) for d in dists)
        body.append(f"<tr data-metric='{key}'><th>{html.escape(label)}</th>{cells}</tr>")
    return f"<table id='distributions-table'>{head}{''.join(body)}</table>"


def _paired_table(summary: dict) -> str:
    paired = summary.get("paired") or {}
    if not paired:
        return ""
    rows = []
    for key, v in paired.items():
        a, _, b = key.partition("|")
        only = {k: n for d in v.get("only_ok", []) for k, n in d.items()}
        rows.append(
            f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td><td>{_e(v.get('both_ok'))}</td>"
            f"<td>{_e(only.get(a))}</td><td>{_e(only.get(b))}</td></tr>"
        )
    return (
        "<h3>Paired outcomes (same runs)</h3><table id='paired-table'><tr><th>A</th><th>B</th>"
        "<th>both ok</th><th>only A ok</th><th>only B ok</th></tr>" + "".join(rows) + "</table>"
    )


def _rerun_command(campaign_dir: Path, run_id, controller: str) -> str:
    return (
        f"auvtrack campaign rerun {shlex.quote(str(campaign_dir))} {int(run_id)} --controller {shlex.quote(controller)}"
    )


def _worst_table(summary: dict, campaign_dir: Path) -> str:
    body = []
    for name, c in summary["controllers"].items():
        for w in c["worst_runs"]:
            body.append(
                f"<tr data-controller='{html.escape(name, quote=True)}'><td>{html.escape(name)}</td>"
                f"<td>{_e(w.get('run_id'))}</td><td>{_e(w.get('seed'))}</td>"
                f"<td class='{_status_class(w.get('status'))}'>{_e(w.get('status'))}</td>"
                f"<td>{_e(w.get('max_position_error_m'))}</td><td>{_e(w.get('final_position_error_m'))}</td>"
                f"<td class='muted'>{_e(w.get('message') or '')}</td>"
                f"<td><code>{html.escape(_rerun_command(campaign_dir, w.get('run_id'), name))}</code></td></tr>"
            )
    if not body:
        return "<p class='muted'>No worst runs recorded ([metrics] worst_runs = 0).</p>"
    return (
        "<table id='worst-table'><tr><th>controller</th><th>run</th><th>seed</th><th>status</th>"
        "<th>peak position error [m]</th><th>final position error [m]</th><th>message</th>"
        "<th>rerun (full resolution, reproduce format)</th></tr>" + "".join(body) + "</table>"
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


def _provenance_table(manifest: dict, summary: dict) -> str:
    rows = [(label, manifest.get(key)) for key, label in _PROVENANCE if key in manifest]
    spec = manifest.get("spec")
    if isinstance(spec, dict) and spec.get("description"):
        rows.insert(1, ("description", spec["description"]))
    rows += [(f"scenario.{k}", v) for k, v in _flatten(summary.get("scenario") or {})]
    rows += [(f"sampling.{k}", v) for k, v in _flatten(summary.get("sampling") or {})]
    table = (
        "<table id='provenance-table'>"
        + "".join(f"<tr><th>{html.escape(k)}</th><td>{_e(v)}</td></tr>" for k, v in rows)
        + "</table>"
    )
    text = manifest.get("spec_text")
    if isinstance(text, str) and text:
        table += f"<details><summary>campaign spec (TOML, as started)</summary><pre>{html.escape(text)}</pre></details>"
    return table


# ----------------------------------------------------------------------------- HTML


def _trace_interval_s(manifest: dict) -> float | None:
    spec = manifest.get("spec") if isinstance(manifest.get("spec"), dict) else {}
    dt, env = spec.get("dt_s"), spec.get("envelope_dt_s")
    if _is_number(dt) and _is_number(env) and dt > 0:
        return max(1, round(env / dt)) * dt
    return None


def render_campaign_report(manifest: dict, summary: dict, results, *, campaign_dir, title: str | None = None) -> str:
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
    import plotly.offline

    campaign_dir = Path(campaign_dir)
    title = title or f"auvtrack campaign report: {manifest.get('spec_name', campaign_dir.name)}"
    names = list(summary["controllers"])
    config = {"displaylogo": False, "responsive": True}

    def div(fig, div_id):
        return fig.to_html(full_html=False, include_plotlyjs=False, config=config, div_id=div_id, default_width="100%")

    dt_trace = _trace_interval_s(manifest)
    env_fig = _figure_envelopes(results, names, dt_trace if dt_trace is not None else 1.0)
    if env_fig is None:
        envelopes = (
            "<p class='muted'>The error traces are not stored in this campaign "
            "(add position_error_trace_m / euler_error_trace_deg to [metrics] keep).</p>"
        )
    else:
        note = "" if dt_trace is not None else " (trace interval not in the manifest: 1 s assumed)"
        envelopes = (
            f"<p class='muted'>Median and {ENVELOPE_PERCENTILES[0]:g}–{ENVELOPE_PERCENTILES[2]:g} "
            f"percentile band over the runs still flying, per controller{note}. Runs that stop "
            "(diverged or otherwise failed) leave the envelope; the bottom row counts those left.</p>"
            + div(env_fig, "plot-envelopes")
        )
    partial = (
        "<p class='status-bad'>The campaign has not finished: summary.json is not written yet; the "
        "numbers below are computed from the result files stored so far.</p>"
        if summary.get("partial")
        else ""
    )
    runs_done, runs = summary.get("runs_done"), summary.get("runs")
    param_col, _ = _parameter_error(results)
    sections = [
        (
            "overview",
            "Controllers",
            f"{partial}<p>{_e(runs_done)} of {_e(runs)} sampled runs done; every controller flies the same "
            f"sampled runs. Primary controller: {_e(summary.get('primary_controller'))}.</p>"
            f"{_controllers_table(summary)}{div(_figure_status(summary), 'plot-status')}{_paired_table(summary)}",
        ),
        (
            "distributions",
            "Distributions",
            "<p class='muted'>Median / 95th percentile / max (from summary.json). Runs that ended ok, and all "
            "runs (failed runs stop at the divergence threshold).</p>"
            f"{_distributions_table(summary)}"
            "<p class='muted'>Box plots over all runs, every run shown as a point (hover for its id and status); "
            "error axes are logarithmic (zeros are not shown).</p>"
            f"{div(_figure_distributions(results, names), 'plot-distributions')}",
        ),
        (
            "parameter-error",
            "Success vs parameter error",
            f"<p class='muted'>Runs binned by <code>{param_col}</code> into up to {_N_PARAMETER_BINS} quantile "
            "bins; a fixed parameter error gives a single point.</p>"
            f"{div(_figure_success_vs_parameter(results, names), 'plot-parameter')}",
        ),
        ("envelopes", "Error envelopes", envelopes),
        (
            "worst",
            "Worst runs",
            "<p class='muted'>By peak position error, per controller. The rerun command re-simulates one run "
            "alone at full time resolution and writes it in the <code>auvtrack reproduce</code> format "
            "(then <code>auvtrack report</code> it).</p>" + _worst_table(summary, campaign_dir),
        ),
        ("provenance", "Manifest and provenance", _provenance_table(manifest, summary)),
    ]
    nav = "<nav>" + "".join(f"<a href='#{sid}'>{html.escape(h)}</a>" for sid, h, _ in sections) + "</nav>"
    body = "".join(f"<section id='{sid}'><h2>{html.escape(h)}</h2>{content}</section>" for sid, h, content in sections)
    generated = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    return (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'>"
        f"<title>{html.escape(title)}</title><style>{_CSS}</style>"
        f"<script type='text/javascript'>{plotly.offline.get_plotlyjs()}</script></head><body>"
        f"<header><h1>{html.escape(title)}</h1><div>generated by auvtrack {html.escape(__version__)} on "
        f"{generated}; campaign run with auvtrack {_e(manifest.get('package_version'))}, spec hash "
        f"{html.escape(str(manifest.get('spec_hash'))[:12])}, {len(names)} controller(s)</div></header>"
        f"{nav}<main>{body}</main></body></html>"
    )


def write_campaign_report(campaign_dir, *, out=None) -> Path:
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
