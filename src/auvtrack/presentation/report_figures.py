"""Plotly figures of the run report (``report.py``): the 3-D paths with attitude glyphs and the time plots.

Long series are decimated per trace to at most ``max_points`` points, keeping each bucket's minimum and
maximum, so that saturation spikes and divergence stay visible.  plotly is imported only when a figure is built.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis.reproduction import TIMESERIES_COLUMNS
from ..errors import ConfigError
from ..models.kinematics import wrap_angle
from .report_data import VariantRun

__all__ = ["DEFAULT_MAX_POINTS", "DEFAULT_FIN_LIMIT_DEG", "decimate_minmax", "figure_3d", "figure_time", "f32"]

DEFAULT_MAX_POINTS = 3000
DEFAULT_FIN_LIMIT_DEG = 30.0  # paper Section IV: |delta| <= 30 deg
_STATE = TIMESERIES_COLUMNS[1:13]
_ANGLES = ("phi", "theta", "psi")
_FIRST_SECONDS = 20.0  # "First 20 s" panels of the paper's Figs. 3-7
_AXIS_COLOURS = {"x": "#d62728", "y": "#2ca02c", "z": "#1f77b4"}
_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c")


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


def f32(a):
    """float32 for compact embedding; non-finite values (and float32 overflow) become NaN gaps."""
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.asarray(a, dtype=np.float32)
    return np.where(np.isfinite(out), out, np.float32(np.nan))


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


# ----------------------------------------------------------------------------- 3-D view


def _path_traces(fig, c: dict, max_points: int) -> None:
    """Reference and actual paths (East, North, depth display axes) and the start marker."""
    import plotly.graph_objects as go

    t = c["t"]
    stride = max(1, math.ceil(len(t) / max_points))
    idx = np.unique(np.r_[np.arange(0, len(t), stride), len(t) - 1])
    for suffix, name, style in (
        ("_ref", "reference", dict(color="#7f7f7f", width=4, dash="dash")),
        ("", "actual", dict(color="#ff7f0e", width=5)),
    ):
        fig.add_trace(
            go.Scatter3d(
                x=f32(c["y" + suffix][idx]),
                y=f32(c["x" + suffix][idx]),
                z=f32(c["z" + suffix][idx]),
                mode="lines",
                name=f"{name} path",
                line=style,
                customdata=f32(t[idx]),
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


def _glyph_traces(fig, c: dict, glyph_interval_s: float | None) -> float:
    """Body-axis glyphs along the actual (shown) and reference (legend only) paths; returns the interval [s]."""
    import plotly.graph_objects as go

    t = c["t"]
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
                    x=f32(seg[:, 1]),
                    y=f32(seg[:, 0]),
                    z=f32(seg[:, 2]),
                    mode="lines",
                    line=dict(color=_AXIS_COLOURS[label], width=4 if who == "actual" else 2),
                    name=f"{who} body {label}",
                    legendgroup=f"glyph{suffix}",
                    visible=visible,
                    hoverinfo="skip",
                    connectgaps=False,
                )
            )
    return interval


def figure_3d(run: VariantRun, *, max_points: int, glyph_interval_s: float | None):
    """Rotatable 3-D view of the reference and actual paths with body-axis glyphs (depth drawn downwards)."""
    import plotly.graph_objects as go

    fig = go.Figure()
    _path_traces(fig, run.columns, max_points)
    interval = _glyph_traces(fig, run.columns, glyph_interval_s)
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


# ----------------------------------------------------------------------------- time plots


def _time_rows(run: VariantRun) -> list:
    """(row title, [(trace name, values, scale)]) of the time plots, top to bottom."""
    c = run.columns
    err = _errors(c)
    deg = math.degrees(1.0)
    fin_title = "fins [deg]" + (
        "" if run.fin_limit_deg is not None else f" (limit not in summary; {DEFAULT_FIN_LIMIT_DEG:g} assumed)"
    )
    fins = ("delta_r", "delta_s", "delta_b", "delta_r_cmd", "delta_s_cmd")
    return [
        ("position error [m]", [(f"{s}_e", err[s], 1.0) for s in ("x", "y", "z")]),
        ("Euler error [deg]", [(f"{s}_e", err[s], deg) for s in ("phi", "theta", "psi")]),
        ("linear velocity error [m/s]", [(f"{s}_e", err[s], 1.0) for s in ("u", "v", "w")]),
        ("angular velocity error [deg/s]", [(f"{s}_e", err[s], deg) for s in ("p", "q", "r")]),
        (fin_title, [(f, c[f], deg) for f in fins]),
        ("thrust T [N]", [("T", c["T"], 1.0)]),
        ("V3 (log)", [("V3", c["V3"], 1.0)]),
    ]


def _first_seconds_menu(t) -> list:
    """'whole run' / 'first 20 s' buttons, as the paper's figures also show the first 20 s."""
    return [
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


def figure_time(run: VariantRun, *, max_points: int):
    """Synchronised time plots (shared time axis): errors, fins and thrust with their limits, V3 (log)."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    t = run.t
    rows = _time_rows(run)
    fin_limit = DEFAULT_FIN_LIMIT_DEG if run.fin_limit_deg is None else run.fin_limit_deg
    thrust_limit = run.thrust_limit_N
    fig = make_subplots(
        rows=len(rows), cols=1, shared_xaxes=True, vertical_spacing=0.025, subplot_titles=[r[0] for r in rows]
    )
    fin_colour = dict(zip(("delta_r", "delta_s", "delta_b", "delta_r_cmd", "delta_s_cmd"), _PALETTE + _PALETTE[:2]))
    for row, (title, traces) in enumerate(rows, start=1):
        for k, (name, values, scale) in enumerate(traces):
            keep = decimate_minmax(t, values, max_points)
            fig.add_trace(
                go.Scatter(
                    x=f32(t[keep]),
                    y=f32(values[keep] * scale),
                    mode="lines",
                    name=name,
                    line=dict(
                        color=fin_colour.get(name, _PALETTE[k % 3]),
                        width=1.3,
                        dash="dot" if name.endswith("_cmd") else None,
                    ),
                    legendgroup=f"row{row}",
                    legendgrouptitle_text=title if k == 0 else None,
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
    if t[-1] - t[0] > 2 * _FIRST_SECONDS:
        fig.update_layout(updatemenus=_first_seconds_menu(t))
    return fig
