"""Matplotlib figures (Agg backend, imported lazily) laid out like the paper's Figs. 2-7.

Fig. 2: 3-D path (actual and reference, start markers, equal scale).  Figs. 3-7: left column the
whole run, right column the first 20 s, as in the paper: Fig. 3 stern, bow, rudder (applied angle,
labelled limit lines, command clipped to 1.5 x the limit with the excursions marked), thrust (range
set by t > 5 s with the initial spike annotated; symlog for the first 20 s); Fig. 4 linear-velocity
errors; Fig. 5 angular-velocity errors; Fig. 6 position errors; Fig. 7 Euler-angle errors.  On the
paper's scenario the paper's claimed settling times (dotted) and tolerances (shaded) are drawn and
the figures carry the paper's numbers; on any other scenario they do not.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

from ..models.kinematics import wrap_angle
from ._io import atomic_write_bytes

__all__ = ["reproduction_figures", "write_reproduction_figures"]

_FIRST = 20.0

# The paper's Sec. IV claims drawn on the figures: settling time [s] (vertical line) and tolerance band
# (shaded, in the plotted unit) per signal; "None" = no band.
_CLAIMS = {
    "delta_s": (5.0, None),
    "delta_b": (5.0, None),
    "u_e": (10.0, None),
    "v_e": (20.0, None),
    "w_e": (20.0, None),
    "p_e": (20.0, None),
    "q_e": (20.0, None),
    "r_e": (20.0, None),
    "x_e": (15.0, 5e-3),
    "y_e": (15.0, 5e-3),
    "z_e": (15.0, 5e-3),
    "phi_e": (15.0, 0.3),
    "theta_e": (15.0, 0.3),
    "psi_e": (15.0, 0.3),
}
_TEX = {
    "u": "u",
    "v": "v",
    "w": "w",
    "p": "p",
    "q": "q",
    "r": "r",
    "x": "x",
    "y": "y",
    "z": "z",
    "phi": r"\phi",
    "theta": r"\theta",
    "psi": r"\psi",
}
_CLIP = 1.5  # commands drawn within +/- 1.5 x the fin limit; beyond it, marked at the edge


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _claim_marks(ax, key, *, paper: bool):
    """The paper's claimed settling time (dotted line) and tolerance band (shaded) of signal ``key``."""
    if not paper or key not in _CLAIMS:
        return
    ts, band = _CLAIMS[key]
    ax.axvline(ts, color="C2", lw=0.8, ls=":", label=f"paper: settled by {ts:g} s")
    if band is not None:
        ax.axhspan(-band, band, color="C2", alpha=0.15, lw=0, label=f"paper: |error| ~ {band:g}")


def _fin_panel(ax, t, applied, cmd, lim):
    """Applied fin angle, labelled limit lines, and the command clipped to +/- _CLIP lim with excursions marked."""
    ax.plot(t, applied, lw=1.0, label="applied")
    c = np.clip(cmd, -_CLIP * lim, _CLIP * lim)
    ax.plot(t, c, lw=0.7, ls="--", color="C3", label="command")
    out = np.abs(cmd) > _CLIP * lim
    if out.any():
        ax.plot(
            t[out],
            c[out],
            ls="none",
            marker="|",
            ms=4,
            color="C3",
            label=f"command beyond $\\pm${_CLIP * lim:g}$^\\circ$ (max {np.nanmax(np.abs(cmd)):.3g}$^\\circ$)",
        )
    for sg in (-1, 1):
        ax.axhline(sg * lim, color="k", lw=0.7, ls="-.", label=f"limit $\\pm${lim:g}$^\\circ$" if sg > 0 else None)
    ax.set_ylim(-1.1 * _CLIP * lim, 1.1 * _CLIP * lim)


def _thrust_panel(ax, t, T, first: bool):
    """Thrust: whole run on a range set by t > 5 s with the early spike marked; first seconds on symlog."""
    ax.plot(t, T, lw=1.0, label="applied T")
    if first:
        ax.set_yscale("symlog", linthresh=200.0)
        return
    late = t > 5.0
    if late.any() and np.isfinite(T[late]).any():
        lo, hi = np.nanmin(T[late]), np.nanmax(T[late])
        pad = max(0.2 * (hi - lo), 0.1 * max(abs(hi), abs(lo)), 1.0)
        ax.set_ylim(lo - pad, hi + pad)
        k = int(np.nanargmax(np.abs(T)))
        if not (lo - pad <= T[k] <= hi + pad):
            y = lo - 0.5 * pad if T[k] < lo else hi + 0.5 * pad
            ax.annotate(
                f"T({t[k]:.3g} s) = {T[k]:.4g} N (off scale)",
                xy=(t[k], y),
                fontsize=7,
                xytext=(t[k] + 0.05 * (t[-1] - t[0]), y),
                arrowprops=dict(arrowstyle="->", lw=0.6),
            )


def _grid_figure(t, rows, title, *, paper: bool, fin_limit_deg=None):
    """rows: list of (key, label, y, ylabel, y_cmd or None); left column the run, right the first 20 s."""
    plt = _plt()
    fig, axes = plt.subplots(len(rows), 2, figsize=(11, 2.3 * len(rows) + 0.8), squeeze=False)
    first = t <= _FIRST + 1e-9
    letters = "abcdefgh"
    for i, (key, label, y, ylabel, ycmd) in enumerate(rows):
        for j, sel in enumerate((slice(None), first)):
            ax = axes[i, j]
            if ycmd is not None and fin_limit_deg is not None:
                _fin_panel(ax, t[sel], y[sel], ycmd[sel], fin_limit_deg)
            elif key == "T":
                _thrust_panel(ax, t[sel], y[sel], first=bool(j))
            else:
                ax.plot(t[sel], y[sel], lw=1.0)
            _claim_marks(ax, key, paper=paper)
            ax.set_ylabel(ylabel)
            ax.grid(True, lw=0.3)
            ax.set_title(f"({letters[2 * i + j]}) {label}{'  (first 20 s)' if j else ''}", fontsize=9)
            if i == len(rows) - 1:
                ax.set_xlabel("$t$ [s]")
            if j == 0 and ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=6, loc="upper right")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


def _err(k, unit):
    return f"${_TEX[k]}_e$ [{unit}]"


def _path_figure(col, title: str):
    """Fig. 2: actual and reference 3-D paths with their starts, equal scale on the three axes, depth down."""
    plt = _plt()
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    ax.plot(col["x_ref"], col["y_ref"], col["z_ref"], "k--", lw=1.0, label="reference")
    ax.plot(col["x"], col["y"], col["z"], "C0", lw=1.0, label="AUV")
    ax.plot([col["x_ref"][0]], [col["y_ref"][0]], [col["z_ref"][0]], "ko", ms=5, label="reference start")
    ax.plot([col["x"][0]], [col["y"][0]], [col["z"][0]], "C0^", ms=6, label="AUV start")
    ok = np.isfinite(col["x"])
    span = [max(np.ptp(np.r_[col[k][ok], col[k + "_ref"]]), 1e-6) for k in ("x", "y", "z")]
    ax.set_box_aspect(span)  # equal scale on the three axes
    ax.set_xlabel("$x$ (north) [m]")
    ax.set_ylabel("$y$ (east) [m]")
    ax.set_zlabel("$z$ (down) [m]")
    ax.invert_zaxis()
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    return fig


def reproduction_figures(
    ts, *, fin_limit_rad: float, title: str = "", scenario: str = "paper-helix", paper: bool | None = None
) -> dict:
    """Figures ``fig2`` ... ``fig7`` (matplotlib Figure objects) from a timeseries table.

    Parameters
    ----------
    ts : mapping column -> array (the time series columns, ``TIMESERIES_COLUMNS``)
    fin_limit_rad : float
    title : str
        Prefix of every figure title (variant, plant).
    scenario : str
        Scenario name, shown in every title.
    paper : bool, optional
        Name the figures after the paper's (Fig. 2 ... Fig. 7) and draw the paper's claimed settling
        times and tolerances; default: only for the ``paper-helix`` scenario.
    """
    paper = (scenario == "paper-helix") if paper is None else paper
    col = {k: np.asarray(ts[k], dtype=float) for k in ts.keys()}
    t = col["t"]

    def name(n, what):
        head = f"{title}, {scenario}" if title else scenario
        return f"{head}: Fig. {n} {what}" if paper else f"{head}: {what}"

    figs = {"fig2": _path_figure(col, name(2, "actual and reference 3-D path"))}
    lim = math.degrees(fin_limit_rad)
    deg = np.degrees
    figs["fig3"] = _grid_figure(
        t,
        [
            ("delta_s", r"stern plane $\delta_s$", deg(col["delta_s"]), r"$\delta_s$ [deg]", deg(col["delta_s_cmd"])),
            ("delta_b", r"bow plane $\delta_b$", deg(col["delta_b"]), r"$\delta_b$ [deg]", -deg(col["delta_s_cmd"])),
            ("delta_r", r"rudder $\delta_r$", deg(col["delta_r"]), r"$\delta_r$ [deg]", deg(col["delta_r_cmd"])),
            ("T", "control force $T$", col["T"], "$T$ [N]", None),
        ],
        name(3, "control inputs"),
        paper=paper,
        fin_limit_deg=lim,
    )
    figs["fig4"] = _grid_figure(
        t,
        [(f"{k}_e", f"${k}_e$", col[k] - col[k + "_ref"], _err(k, "m/s"), None) for k in "uvw"],
        name(4, "linear-velocity errors"),
        paper=paper,
    )
    figs["fig5"] = _grid_figure(
        t,
        [(f"{k}_e", f"${k}_e$", col[k] - col[k + "_ref"], _err(k, "rad/s"), None) for k in "pqr"],
        name(5, "angular-velocity errors"),
        paper=paper,
    )
    figs["fig6"] = _grid_figure(
        t,
        [(f"{k}_e", f"${k}_e$", col[k] - col[k + "_ref"], _err(k, "m"), None) for k in "xyz"],
        name(6, "position errors"),
        paper=paper,
    )
    figs["fig7"] = _grid_figure(
        t,
        [
            (f"{k}_e", f"${_TEX[k]}_e$", deg(wrap_angle(col[k] - col[k + "_ref"])), _err(k, "deg") + " (wrapped)", None)
            for k in ("phi", "theta", "psi")
        ],
        name(7, "Euler-angle errors"),
        paper=paper,
    )
    return figs


def write_reproduction_figures(
    ts,
    out_dir,
    *,
    fin_limit_rad: float,
    title: str = "",
    scenario: str = "paper-helix",
    paper: bool | None = None,
    dpi: int = 110,
) -> list[Path]:
    """Write ``fig2.png`` ... ``fig7.png`` into ``out_dir`` atomically; returns the paths."""
    plt = _plt()
    out = []
    figs = reproduction_figures(ts, fin_limit_rad=fin_limit_rad, title=title, scenario=scenario, paper=paper)
    for name, fig in figs.items():
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        plt.close(fig)
        path = Path(out_dir) / f"{name}.png"
        atomic_write_bytes(path, buf.getvalue())
        out.append(path)
    return out
