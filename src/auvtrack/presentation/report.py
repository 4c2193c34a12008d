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
every variant side by side, and the settings/provenance of each run.

The file embeds plotly.js, so it opens without network access.  Long series
are decimated per trace to at most ``max_points`` points, keeping each bucket's
minimum and maximum, so that saturation spikes and divergence stay visible.

plotly and pandas are imported only when a report is built.
"""

from __future__ import annotations

import datetime as _dt
import html
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._version import __version__
from ..errors import ConfigError
from ..models.kinematics import wrap_angle
from ._io import atomic_write_text
from .timeseries import TIMESERIES_COLUMNS, find_timeseries, has_timeseries, read_timeseries

# TIMESERIES_COLUMNS (re-exported): the columns a time series file must have (more are allowed and ignored);
# one definition, in ``auvtrack.analysis.reproduction``.
_STATE = TIMESERIES_COLUMNS[1:13]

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

#: Keys ``summary.json`` must have.
SUMMARY_KEYS = (
    "variant",
    "plant",
    "status",
    "final_position_error_m",
    "final_euler_error_deg",
    "max_position_error_m",
    "rudder_saturated_fraction",
    "claims",
)
#: Keys of each entry of ``summary["claims"]``.
CLAIM_KEYS = ("claim", "paper", "measured", "holds")

DEFAULT_MAX_POINTS = 3000
DEFAULT_FIN_LIMIT_DEG = 30.0  # paper Section IV: |delta| <= 30 deg
_ANGLES = ("phi", "theta", "psi")
_FIRST_SECONDS = 20.0  # "First 20 s" panels of the paper's Figs. 3-7


@dataclass(frozen=True)
class VariantRun:
    """One variant of a run directory, as read from disk.

    Attributes
    ----------
    name : str
        Directory name of the variant.
    columns : dict of str -> (N,) float64 array
        The time series columns (``TIMESERIES_COLUMNS``), SI units and radians.
    summary : dict
        The parsed ``summary.json``.
    """

    name: str
    columns: dict = field(repr=False)
    summary: dict = field(repr=False)

    @property
    def t(self) -> np.ndarray:
        return self.columns["t"]

    @property
    def fin_limit_deg(self) -> float | None:
        """Fin deflection limit from the summary (``fin_limit_deg`` or ``fin_limit_rad``, any depth)."""
        deg = _find_key(self.summary, "fin_limit_deg")
        if _is_number(deg):
            return float(deg)
        rad = _find_key(self.summary, "fin_limit_rad")
        if _is_number(rad):
            return math.degrees(float(rad))
        return None

    @property
    def thrust_limit_N(self) -> float | None:
        value = _find_key(self.summary, "thrust_limit_N")
        return float(value) if _is_number(value) else None


# ----------------------------------------------------------------------------- loading


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _find_key(obj, key):
    """Depth-first search for ``key`` in nested dicts; None if absent."""
    if isinstance(obj, dict):
        if key in obj:
            return obj[key]
        for value in obj.values():
            found = _find_key(value, key)
            if found is not None:
                return found
    return None


def _read_timeseries(path: Path) -> dict:
    return read_timeseries(path)


def _read_summary(path: Path) -> dict:
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: not a readable JSON file ({exc})") from None
    if not isinstance(summary, dict):
        raise ConfigError(f"{path}: must hold a JSON object, not {type(summary).__name__}")
    missing = [k for k in SUMMARY_KEYS if k not in summary]
    if missing:
        raise ConfigError(
            f"{path}: missing key(s) {', '.join(missing)}; a summary.json needs {', '.join(SUMMARY_KEYS)}"
        )
    claims = summary["claims"]
    if not isinstance(claims, list):
        raise ConfigError(f"{path}: 'claims' must be a list of objects with keys {', '.join(CLAIM_KEYS)}")
    for i, claim in enumerate(claims):
        if not isinstance(claim, dict) or any(k not in claim for k in CLAIM_KEYS):
            raise ConfigError(f"{path}: claims[{i}] must be an object with keys {', '.join(CLAIM_KEYS)}")
    return summary


def _read_variant(directory: Path) -> VariantRun:
    series_path, json_path = find_timeseries(directory), directory / "summary.json"
    if series_path is None:
        raise ConfigError(
            f"{directory}: missing timeseries.parquet (or timeseries.csv); each variant directory "
            "needs a time series and summary.json"
        )
    if not json_path.is_file():
        raise ConfigError(
            f"{json_path}: missing; each variant directory needs timeseries.parquet "
            "(or timeseries.csv) and summary.json"
        )
    return VariantRun(name=directory.name, columns=_read_timeseries(series_path), summary=_read_summary(json_path))


def load_run(run_dir) -> tuple[VariantRun, ...]:
    """Read every variant of a run directory.

    Parameters
    ----------
    run_dir : str or Path
        Directory with ``VARIANT/timeseries.parquet`` (or ``.csv``) and ``VARIANT/summary.json``
        (or those two files directly).

    Returns
    -------
    tuple of VariantRun
        Sorted by directory name.

    Raises
    ------
    ConfigError
        The directory does not exist, holds no variant, or a file is missing or malformed
        (the message names the file and what is wrong).
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ConfigError(f"{run_dir}: no such run directory; create one with `auvtrack reproduce --out {run_dir}`")
    if has_timeseries(run_dir) or (run_dir / "summary.json").exists():
        return (_read_variant(run_dir),)
    from ._outdir import written_files

    listed = written_files(run_dir)  # what the run that wrote the directory produced, when it says
    candidates = sorted(
        d
        for d in run_dir.iterdir()
        if d.is_dir()
        and not d.is_symlink()  # a symlinked subdirectory is not followed
        and (has_timeseries(d) or (d / "summary.json").exists())
        and (listed is None or f"{d.name}/summary.json" in listed)
    )
    if not candidates:
        raise ConfigError(
            f"{run_dir}: no variant directories with a time series and summary.json; "
            "create them with `auvtrack reproduce`"
        )
    return tuple(_read_variant(d) for d in candidates)


# ----------------------------------------------------------------------------- data preparation


def decimate_minmax(t, y, max_points: int = DEFAULT_MAX_POINTS):
    """Reduce a series to at most ``max_points`` samples, keeping each bucket's min and max.

    Parameters
    ----------
    t, y : (N,) arrays
    max_points : int
        At least 4.  The first and last samples are always kept.

    Returns
    -------
    (M,) int array
        Sorted indices into ``t``/``y``, ``M <= max(N, max_points)``.
    """
    n = len(t)
    if max_points < 4:
        raise ConfigError(f"max_points = {max_points} is too small; use at least 4")
    if n <= max_points:
        return np.arange(n)
    n_buckets = (max_points - 2) // 2
    bucket = (np.arange(n) * n_buckets) // n
    yy = np.where(np.isnan(y), np.inf, y)  # NaN (gaps) sort last, like +inf
    order = np.lexsort((yy, bucket))
    sorted_bucket = bucket[order]
    first = np.flatnonzero(np.r_[True, sorted_bucket[1:] != sorted_bucket[:-1]])
    last = np.r_[first[1:] - 1, n - 1]
    keep = np.unique(np.concatenate(([0, n - 1], order[first], order[last])))
    return keep


def _errors(cols: dict) -> dict:
    """Tracking errors actual - reference (Euler angle errors wrapped to [-pi, pi))."""
    err = {}
    for s in _STATE:
        e = cols[s] - cols[f"{s}_ref"]
        err[s] = wrap_angle(e) if s in _ANGLES else e
    return err


def _rotation_columns(phi, theta, psi):
    """Body x, y, z axes expressed in NED for arrays of Euler angles: columns of J1, eq. (3)."""
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    bx = np.stack([cp * ct, sp * ct, -st], axis=-1)
    by = np.stack([-sp * cf + cp * st * sf, cp * cf + sp * st * sf, ct * sf], axis=-1)
    bz = np.stack([sp * sf + cp * cf * st, -cp * sf + sp * cf * st, ct * cf], axis=-1)
    return bx, by, bz


def _nice_interval(duration: float, n_target: int = 40) -> float:
    raw = max(duration / n_target, 1e-9)
    exponent = math.floor(math.log10(raw))
    for m in (1, 2, 5, 10):
        if m * 10**exponent >= raw:
            return m * 10**exponent
    return 10 ** (exponent + 1)


def _f32(a):
    """float32 for compact embedding; non-finite values (and float32 overflow) become NaN gaps."""
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.asarray(a, dtype=np.float32)
    return np.where(np.isfinite(out), out, np.float32(np.nan))


# ----------------------------------------------------------------------------- figures

_AXIS_COLOURS = {"x": "#d62728", "y": "#2ca02c", "z": "#1f77b4"}


def _figure_3d(run: VariantRun, *, max_points: int, glyph_interval_s: float | None):
    import plotly.graph_objects as go

    c = run.columns
    t = c["t"]
    stride = max(1, math.ceil(len(t) / max_points))
    idx = np.unique(np.r_[np.arange(0, len(t), stride), len(t) - 1])
    fig = go.Figure()
    # Displayed axes: East (y) horizontal, North (x) horizontal, depth z down (reversed axis).
    for suffix, name, style in (
        ("_ref", "reference", dict(color="#7f7f7f", width=4, dash="dash")),
        ("", "actual", dict(color="#ff7f0e", width=5)),
    ):
        fig.add_trace(
            go.Scatter3d(
                x=_f32(c["y" + suffix][idx]),
                y=_f32(c["x" + suffix][idx]),
                z=_f32(c["z" + suffix][idx]),
                mode="lines",
                name=f"{name} path",
                line=style,
                customdata=_f32(t[idx]),
                hovertemplate="t = %{customdata:.1f} s<br>N %{y:.2f} m, E %{x:.2f} m, depth %{z:.2f} m"
                f"<extra>{name}</extra>",
            )
        )
    fig.add_trace(
        go.Scatter3d(
            x=[c["y"][0]],
            y=[c["x"][0]],
            z=[c["z"][0]],
            mode="markers",
            name="start",
            marker=dict(size=5, color="#2ca02c"),
            hovertemplate="start<extra></extra>",
        )
    )

    duration = float(t[-1] - t[0])
    interval = glyph_interval_s if glyph_interval_s is not None else _nice_interval(duration)
    if not interval > 0:
        raise ConfigError(f"glyph_interval_s = {interval} must be > 0")
    times = np.arange(t[0], t[-1] + 1e-9 * max(1.0, duration), interval)
    gi = np.unique(np.clip(np.searchsorted(t, times), 0, len(t) - 1))
    points = np.stack([c["x"], c["y"], c["z"]], axis=-1)
    points_ref = np.stack([c["x_ref"], c["y_ref"], c["z_ref"]], axis=-1)
    finite = np.isfinite(points).all(axis=1)
    extent = np.ptp(np.vstack([points[finite], points_ref]), axis=0).max() if finite.any() else 1.0
    length = 0.04 * extent if extent > 0 else 1.0
    for suffix, who, visible in (("", "actual", True), ("_ref", "reference", "legendonly")):
        axes = _rotation_columns(c["phi" + suffix][gi], c["theta" + suffix][gi], c["psi" + suffix][gi])
        origin = np.stack([c["x" + suffix][gi], c["y" + suffix][gi], c["z" + suffix][gi]], axis=-1)
        for label, axis in zip(("x", "y", "z"), axes):
            tip = origin + length * axis
            seg = np.full((len(gi) * 3, 3), np.nan)
            seg[0::3], seg[1::3] = origin, tip
            fig.add_trace(
                go.Scatter3d(
                    x=_f32(seg[:, 1]),
                    y=_f32(seg[:, 0]),
                    z=_f32(seg[:, 2]),
                    mode="lines",
                    line=dict(color=_AXIS_COLOURS[label], width=4 if who == "actual" else 2),
                    name=f"{who} body {label}",
                    legendgroup=f"glyph{suffix}",
                    visible=visible,
                    hoverinfo="skip",
                    connectgaps=False,
                )
            )
    fig.update_layout(
        title=f"Paths and attitude (body axes x fwd red, y stbd green, z down blue, every {interval:g} s)",
        scene=dict(
            xaxis_title="East y [m]",
            yaxis_title="North x [m]",
            zaxis_title="Depth z [m]",
            zaxis=dict(autorange="reversed"),
            aspectmode="data",
        ),
        height=620,
        margin=dict(l=0, r=0, t=50, b=0),
        legend=dict(x=0.0, y=1.0),
    )
    return fig


def _figure_time(run: VariantRun, *, max_points: int):
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    c = run.columns
    t = c["t"]
    err = _errors(c)
    deg = math.degrees(1.0)
    fin_limit = run.fin_limit_deg
    thrust_limit = run.thrust_limit_N
    fin_title = "fins [deg]" + (
        "" if fin_limit is not None else f" (limit not in summary; {DEFAULT_FIN_LIMIT_DEG:g} assumed)"
    )
    fin_limit = DEFAULT_FIN_LIMIT_DEG if fin_limit is None else fin_limit
    rows = [
        ("position error [m]", [(f"{s}_e", err[s], 1.0) for s in ("x", "y", "z")]),
        ("Euler error [deg]", [(f"{s}_e", err[s], deg) for s in ("phi", "theta", "psi")]),
        ("linear velocity error [m/s]", [(f"{s}_e", err[s], 1.0) for s in ("u", "v", "w")]),
        ("angular velocity error [deg/s]", [(f"{s}_e", err[s], deg) for s in ("p", "q", "r")]),
        (
            fin_title,
            [
                ("delta_r", c["delta_r"], deg),
                ("delta_s", c["delta_s"], deg),
                ("delta_b", c["delta_b"], deg),
                ("delta_r_cmd", c["delta_r_cmd"], deg),
                ("delta_s_cmd", c["delta_s_cmd"], deg),
            ],
        ),
        ("thrust T [N]", [("T", c["T"], 1.0)]),
        ("V3 (log)", [("V3", c["V3"], 1.0)]),
    ]
    fig = make_subplots(
        rows=len(rows), cols=1, shared_xaxes=True, vertical_spacing=0.025, subplot_titles=[r[0] for r in rows]
    )
    palette = ("#1f77b4", "#ff7f0e", "#2ca02c")
    fin_colour = {
        "delta_r": palette[0],
        "delta_s": palette[1],
        "delta_b": palette[2],
        "delta_r_cmd": palette[0],
        "delta_s_cmd": palette[1],
    }
    for row, (_, traces) in enumerate(rows, start=1):
        for k, (name, values, scale) in enumerate(traces):
            keep = decimate_minmax(t, values, max_points)
            colour = fin_colour.get(name, palette[k % 3])
            dash = "dot" if name.endswith("_cmd") else None
            fig.add_trace(
                go.Scatter(
                    x=_f32(t[keep]),
                    y=_f32(values[keep] * scale),
                    mode="lines",
                    name=name,
                    line=dict(color=colour, width=1.3, dash=dash),
                    legendgroup=f"row{row}",
                    legendgrouptitle_text=rows[row - 1][0] if k == 0 else None,
                    hovertemplate=f"{name} = %{{y:.4g}}<extra>t = %{{x:.2f}} s</extra>",
                ),
                row=row,
                col=1,
            )
    for sign in (1, -1):
        fig.add_hline(y=sign * fin_limit, row=5, col=1, line=dict(color="#d62728", dash="dash", width=1))
        if thrust_limit is not None:
            fig.add_hline(y=sign * thrust_limit, row=6, col=1, line=dict(color="#d62728", dash="dash", width=1))
    fig.update_yaxes(type="log", exponentformat="power", row=len(rows), col=1)
    fig.update_xaxes(title_text="time t [s]", row=len(rows), col=1)
    fig.update_layout(
        height=190 * len(rows),
        margin=dict(l=60, r=20, t=70, b=40),
        hovermode="x unified",
        legend=dict(groupclick="toggleitem", tracegroupgap=100),
    )
    if t[-1] - t[0] > 2 * _FIRST_SECONDS:  # the paper's figures also show the first 20 s
        fig.update_layout(
            updatemenus=[
                dict(
                    type="buttons",
                    direction="left",
                    x=0.0,
                    y=1.0,
                    xanchor="left",
                    yanchor="bottom",
                    pad=dict(b=28),
                    buttons=[
                        dict(label="whole run", method="relayout", args=[{"xaxis.autorange": True}]),
                        dict(
                            label=f"first {_FIRST_SECONDS:g} s",
                            method="relayout",
                            args=[{"xaxis.range": [float(t[0]), float(t[0]) + _FIRST_SECONDS]}],
                        ),
                    ],
                )
            ]
        )
    return fig


# ----------------------------------------------------------------------------- HTML

_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:0;color:#222;background:#fafafa}
header{background:#12355b;color:#fff;padding:14px 24px}
header h1{margin:0;font-size:1.4em}
nav{position:sticky;top:0;z-index:10;background:#e8eef5;padding:8px 24px;border-bottom:1px solid #ccd}
nav a{margin-right:14px;color:#12355b;font-weight:600;text-decoration:none}
main{padding:0 24px 40px}
section{background:#fff;border:1px solid #dde;border-radius:6px;margin:18px 0;padding:12px 18px}
table{border-collapse:collapse;margin:8px 0;font-size:.92em}
th,td{border:1px solid #ccd;padding:4px 8px;text-align:left;vertical-align:top}
th{background:#f0f3f8}
td.holds{background:#e3f4e1}td.fails{background:#fbe3e3}td.na{color:#888}
.status-ok{color:#2a7a2a;font-weight:700}.status-bad{color:#b02020;font-weight:700}
pre{background:#f4f4f4;padding:8px;overflow:auto;font-size:.85em}
.muted{color:#666;font-size:.9em}
"""


def _fmt(value) -> str:
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    if isinstance(value, dict):
        return json.dumps(value, sort_keys=True)
    return str(value)


def _e(value) -> str:
    return html.escape(_fmt(value))


def _holds_cell(holds) -> str:
    if holds is True:
        return '<td class="holds">✔ holds</td>'
    if holds is False:
        return '<td class="fails">✘ fails</td>'
    return '<td class="na">– not checked</td>'


def _claim_key(claim: dict) -> str:
    """Claims are matched across variants by their optional ``id``, else by their text."""
    return _fmt(claim["id"]) if claim.get("id") is not None else _fmt(claim["claim"])


def _claims_table(runs) -> str:
    order, first = [], {}
    for run in runs:
        for claim in run.summary["claims"]:
            key = _claim_key(claim)
            if key not in first:
                order.append(key)
                first[key] = claim
    if not order:
        return "<p class='muted'>No claims recorded.</p>"
    head = (
        "<tr><th rowspan=2>claim</th><th rowspan=2>paper</th>"
        + "".join(f"<th colspan=2>{html.escape(r.name)}</th>" for r in runs)
        + "</tr><tr>"
        + "".join("<th>measured</th><th>holds</th>" for _ in runs)
        + "</tr>"
    )
    body = []
    for key in order:
        claim = first[key]
        rule = f" title='{_e(claim['rule'])}'" if claim.get("rule") is not None else ""
        cells = [f"<td{rule}>{_e(claim['claim'])}</td><td>{_e(claim['paper'])}</td>"]
        for run in runs:
            match = next((c for c in run.summary["claims"] if _claim_key(c) == key), None)
            if match is None:
                cells.append('<td class="na">–</td><td class="na">not evaluated</td>')
            else:
                cells.append(f"<td>{_e(match['measured'])}</td>{_holds_cell(match['holds'])}")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table id='claims-table'>{head}{''.join(body)}</table>"


_METRICS = (
    ("plant", "plant"),
    ("status", "status"),
    ("final_position_error_m", "final position error [m]"),
    ("final_euler_error_deg", "final Euler error [deg]"),
    ("max_position_error_m", "max position error [m]"),
    ("rudder_saturated_fraction", "rudder saturated fraction"),
)


def _status_class(status) -> str:
    return "status-ok" if str(status).lower() in ("ok", "success", "converged") else "status-bad"


def _metrics_table(runs) -> str:
    head = "<tr><th>metric</th>" + "".join(f"<th>{html.escape(r.name)}</th>" for r in runs) + "</tr>"
    body = []
    for key, label in _METRICS:
        cells = []
        for r in runs:
            v = r.summary[key]
            cls = f" class='{_status_class(v)}'" if key == "status" else ""
            cells.append(f"<td{cls}>{_e(v)}</td>")
        body.append(f"<tr><th>{html.escape(label)}</th>{''.join(cells)}</tr>")
    dur = "".join(f"<td>{r.t[-1] - r.t[0]:.4g} s, {len(r.t)} steps</td>" for r in runs)
    body.append(f"<tr><th>simulated time</th>{dur}</tr>")
    return f"<table id='metrics-table'>{head}{''.join(body)}</table>"


def _flatten(obj, prefix=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _flatten(v, f"{prefix}.{k}" if prefix else str(k))
    else:
        yield prefix, obj


def _settings_table(run: VariantRun) -> str:
    skip = set(SUMMARY_KEYS)
    rows = [(k, v) for k, v in _flatten({k: v for k, v in run.summary.items() if k not in skip})]
    if not rows:
        return "<p class='muted'>summary.json records no settings or provenance.</p>"
    return (
        "<table class='settings'>"
        + "".join(f"<tr><th>{html.escape(k)}</th><td>{_e(v)}</td></tr>" for k, v in rows)
        + "</table>"
    )


def _anchor(name: str) -> str:
    return "variant-" + "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in name)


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
    import plotly.offline

    runs = tuple(runs)
    if not runs:
        raise ConfigError("no variants to report")
    config = {"displaylogo": False, "responsive": True, "scrollZoom": "gl3d"}  # page scroll stays free
    sections = []
    for k, run in enumerate(runs):
        fig3d = _figure_3d(run, max_points=max_points, glyph_interval_s=glyph_interval_s)
        figt = _figure_time(run, max_points=max_points)
        div3d = fig3d.to_html(
            full_html=False, include_plotlyjs=False, config=config, div_id=f"plot3d-{k}", default_width="100%"
        )
        divt = figt.to_html(
            full_html=False, include_plotlyjs=False, config=config, div_id=f"plottime-{k}", default_width="100%"
        )
        s = run.summary
        sections.append(
            f"<section id='{_anchor(run.name)}' class='variant'>"
            f"<h2>Variant {html.escape(run.name)} <span class='{_status_class(s['status'])}'>"
            f"[{_e(s['status'])}]</span></h2>"
            f"<p class='muted'>variant {_e(s['variant'])}, plant {_e(s['plant'])}. "
            "Errors are actual − reference; Euler errors wrapped to ±180°. "
            "Zoom a time plot and all rows follow (shared time axis); drag the 3-D view to rotate.</p>"
            f"<div class='plot3d'>{div3d}</div><div class='plottime'>{divt}</div>"
            f"<h3>Settings and provenance</h3>{_settings_table(run)}</section>"
        )
    nav = (
        "<nav><a href='#overview'>Overview</a>"
        + "".join(f"<a href='#{_anchor(r.name)}'>{html.escape(r.name)}</a>" for r in runs)
        + "</nav>"
    )
    claims_block = (
        f"<details><summary>claims.md</summary><pre>{html.escape(claims_md)}</pre></details>" if claims_md else ""
    )
    generated = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    return (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'>"
        f"<title>{html.escape(title)}</title><style>{_CSS}</style>"
        f"<script type='text/javascript'>{plotly.offline.get_plotlyjs()}</script></head><body>"
        f"<header><h1>{html.escape(title)}</h1><div>generated by auvtrack {html.escape(__version__)}"
        f" on {generated}; {len(runs)} variant(s)</div></header>{nav}<main>"
        "<section id='overview'><h2>Overview</h2>"
        f"{_metrics_table(runs)}<h3>Claims of the paper, per variant</h3>{_claims_table(runs)}"
        f"{claims_block}</section>{''.join(sections)}</main></body></html>"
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
