"""Figures of a campaign directory (matplotlib, Agg backend, imported lazily).

* ``envelope.png``: position and Euler-angle error envelopes over time (median, 5-95 % band, max)
  per controller, from the stored traces;
* ``histograms.png``: final and peak position errors and final Euler-angle errors;
* ``success_vs_parameter_error.png``: success rate against the size of the parameter error.
"""

from __future__ import annotations

import io
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ._io import atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from pandas import DataFrame

__all__ = ["write_campaign_figures"]


def _save(fig: Figure, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    atomic_write_bytes(path, buf.getvalue())


def _trace(df: DataFrame, col: str) -> np.ndarray:
    rows = [np.asarray(v, dtype=float) for v in df[col]]
    return np.vstack(rows) if rows else np.zeros((0, 0))


def _envelope_figure(
    df: DataFrame, names: Sequence[str], colors: Sequence[str], dt_trace_s: float, title: str
) -> Figure | None:
    """Position and Euler error envelopes over time (median, 5-95 % band, max) per controller; None without traces."""
    import matplotlib.pyplot as plt

    traces = [c for c in ("position_error_trace_m", "euler_error_trace_deg") if c in df.columns]
    if not traces:
        return None
    fig, axes = plt.subplots(len(traces), 1, figsize=(8, 3.2 * len(traces)), sharex=True, squeeze=False)
    for ax, col in zip(axes[:, 0], traces):
        for k, n in enumerate(names):
            tr = _trace(df[df["controller"] == n], col)
            if tr.size == 0:
                continue
            t = np.arange(tr.shape[1]) * dt_trace_s
            with warnings.catch_warnings():  # columns where every run has stopped are all-NaN
                warnings.simplefilter("ignore", RuntimeWarning)
                lo, med, hi = np.nanpercentile(tr, [5, 50, 95], axis=0)
                mx = np.nanmax(tr, axis=0)
            c = colors[k % len(colors)]
            ax.fill_between(t, lo, hi, color=c, alpha=0.25, lw=0)
            ax.plot(t, med, color=c, label=f"{n} median (band 5-95 %)")
            ax.plot(t, mx, color=c, ls=":", label=f"{n} max")
        ax.set_yscale("log")
        ax.set_ylabel("position error [m]" if col.endswith("_m") else "Euler error [deg]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [s] (runs that stopped leave the envelope)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _histogram_figure(df: DataFrame, names: Sequence[str], colors: Sequence[str]) -> Figure:
    """Histograms (log bins) of the final and peak position errors and of the final Euler-angle errors."""
    import matplotlib.pyplot as plt

    cols = [
        ("final_position_error_m", "final position error [m]"),
        ("max_position_error_m", "peak position error [m]"),
        ("final_euler_error_deg", "final Euler error [deg]"),
    ]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    for ax, (col, label) in zip(axes, cols):
        v_all = df[col].to_numpy(dtype=float)
        v_all = v_all[np.isfinite(v_all) & (v_all > 0)]
        if len(v_all) == 0:
            continue
        lo, hi = v_all.min(), v_all.max()
        if hi <= lo * 1.01:  # (nearly) constant quantity: a visible bin around it
            lo, hi = lo / 1.5, hi * 1.5
            ax.set_title(f"all runs ~ {v_all.min():.3g}", fontsize=8)
        bins = np.logspace(np.log10(lo), np.log10(hi), 30)
        for k, n in enumerate(names):
            v = df.loc[df["controller"] == n, col].to_numpy(dtype=float)
            v = v[np.isfinite(v) & (v > 0)]
            c = colors[k % len(colors)]
            # filled, translucent, plus an outline: one controller's bars never hide another's
            ax.hist(v, bins=bins, alpha=0.3, color=c)
            ax.hist(v, bins=bins, histtype="step", lw=1.4, ls=("-", "--", ":", "-.")[k % 4], color=c, label=n)
        ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def _parameter_error(d: DataFrame) -> np.ndarray:
    col = "parameter_error_rms" if "parameter_error_rms" in d else "parameter_fraction"
    return np.asarray(d[col].to_numpy(dtype=float))


def _success_figure(df: DataFrame, names: Sequence[str], colors: Sequence[str]) -> Figure:
    """Success rate against the parameter-error size (quantile bins), or per controller as bars when it is fixed."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.6))
    x_all = _parameter_error(df)
    edges = np.unique(np.quantile(x_all, np.linspace(0, 1, 9))) if len(x_all) else np.array([0.0])
    if len(edges) < 2 or np.ptp(x_all) <= 1e-12 * max(1.0, float(np.max(np.abs(x_all)))):
        # the parameter error is not sampled (one value): success rate per controller as bars, not a lone point
        rates = [float((df.loc[df["controller"] == n, "status"] == "ok").mean()) for n in names]
        ax.bar(range(len(names)), rates, color=[colors[k % len(colors)] for k in range(len(names))])
        for k, r in enumerate(rates):
            ax.text(k, r + 0.02, f"{100 * r:.0f} %", ha="center", fontsize=8)
        ax.set_xticks(range(len(names)), names)
        x0 = 100 * float(x_all[0]) if len(x_all) else float("nan")
        ax.set_xlabel(f"controller (parameter error not sampled: {x0:.3g} % in every run)")
        ax.set_ylabel("success rate")
        ax.set_ylim(0.0, 1.1)
        ax.grid(True, axis="y", alpha=0.3)
        fig.tight_layout()
        return fig
    for k, n in enumerate(names):
        d = df[df["controller"] == n]
        x = _parameter_error(d)
        ok = (d["status"] == "ok").to_numpy()
        idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
        centers = 0.5 * (edges[:-1] + edges[1:])
        rate = np.array([ok[idx == i].mean() if np.any(idx == i) else np.nan for i in range(len(centers))])
        ax.plot(100 * centers, rate, "o-", color=colors[k % len(colors)], label=n)
    ax.set_xlabel("RMS hydrodynamic-parameter error of the controller's model [%]")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.05, 1.05)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def write_campaign_figures(directory: str | Path) -> list[Path]:
    """Write the figures of a finished (or partial) campaign into ``directory``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..campaign import CampaignStore, spec_from_manifest

    directory = Path(directory)
    store = CampaignStore(directory)
    manifest = store.read_manifest()
    spec = spec_from_manifest(manifest, str(directory / "manifest.json"))
    df = store.read_results()
    names = [c.name for c in spec.controllers]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    title = f"Campaign {spec.name}: error envelopes over {df['run_id'].nunique()} runs"
    figures = (
        ("envelope.png", _envelope_figure(df, names, colors, spec.save_every * spec.dt_s, title)),
        ("histograms.png", _histogram_figure(df, names, colors)),
        ("success_vs_parameter_error.png", _success_figure(df, names, colors)),
    )
    written = []
    for filename, fig in figures:
        if fig is None:
            continue
        written.append(directory / filename)
        _save(fig, written[-1])
        plt.close(fig)
    return written
