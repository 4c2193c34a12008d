"""Matplotlib figures (Agg backend, imported lazily) laid out like the paper's Figs. 2-7.

Fig. 2: 3-D path (actual and reference).  Figs. 3-7: left column the whole run, right column the
first 20 s, as in the paper: Fig. 3 stern, bow, rudder, thrust; Fig. 4 linear-velocity errors;
Fig. 5 angular-velocity errors; Fig. 6 position errors; Fig. 7 Euler-angle errors.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

from ._io import atomic_write_bytes

__all__ = ["reproduction_figures", "write_reproduction_figures"]

_FIRST = 20.0


def _plt():
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    return plt


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def _grid_figure(t, rows, title, fin_limit_deg=None):
    """rows: list of (label, y, ylabel, y_cmd or None)."""
    plt = _plt()
    fig, axes = plt.subplots(len(rows), 2, figsize=(11, 2.3 * len(rows) + 0.8), squeeze=False)
    first = t <= _FIRST + 1e-9
    letters = "abcdefgh"
    for i, (label, y, ylabel, ycmd) in enumerate(rows):
        for j, sel in enumerate((slice(None), first)):
            ax = axes[i, j]
            ax.plot(t[sel], y[sel], lw=1.0, label="applied" if ycmd is not None else None)
            if ycmd is not None:
                ax.plot(t[sel], ycmd[sel], lw=0.7, ls="--", color="C3", label="command")
                if fin_limit_deg is not None:
                    for s in (-1, 1):
                        ax.axhline(s * fin_limit_deg, color="k", lw=0.6, ls=":")
            ax.set_ylabel(ylabel)
            ax.grid(True, lw=0.3)
            ax.set_title(f"({letters[2 * i + j]}) {label}{'  (first 20 s)' if j else ''}", fontsize=9)
            if i == len(rows) - 1:
                ax.set_xlabel("t [s]")
            if ycmd is not None and i == 0 and j == 0:
                ax.legend(fontsize=7, loc="best")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


def reproduction_figures(ts, *, fin_limit_rad: float, title: str = "") -> dict:
    """Figures ``fig2`` ... ``fig7`` (matplotlib Figure objects) from a timeseries table.

    Parameters
    ----------
    ts : mapping column -> array (the ``timeseries.csv`` columns)
    fin_limit_rad : float
    title : str
        Prefix of every figure title (variant, plant).
    """
    plt = _plt()
    col = {k: np.asarray(ts[k], dtype=float) for k in ts.keys()}
    t = col["t"]
    figs = {}
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    ax.plot(col["x_ref"], col["y_ref"], col["z_ref"], "k--", lw=1.0, label="reference")
    ax.plot(col["x"], col["y"], col["z"], "C0", lw=1.0, label="AUV")
    ax.set_xlabel("x (north) [m]"); ax.set_ylabel("y (east) [m]"); ax.set_zlabel("z (down) [m]")
    ax.invert_zaxis()
    ax.legend()
    ax.set_title(f"{title}: Fig. 2 actual and reference 3-D path")
    figs["fig2"] = fig
    lim = math.degrees(fin_limit_rad)
    deg = np.degrees
    figs["fig3"] = _grid_figure(t, [
        ("stern plane delta_s", deg(col["delta_s"]), "delta_s [deg]", deg(col["delta_s_cmd"])),
        ("bow plane delta_b", deg(col["delta_b"]), "delta_b [deg]", -deg(col["delta_s_cmd"])),
        ("rudder delta_r", deg(col["delta_r"]), "delta_r [deg]", deg(col["delta_r_cmd"])),
        ("control force T", col["T"], "T [N]", None),
    ], f"{title}: Fig. 3 control inputs", lim)
    figs["fig4"] = _grid_figure(t, [(f"{k}_e", col[k] - col[k + "_ref"], f"{k}_e [m/s]", None) for k in "uvw"],
                                f"{title}: Fig. 4 linear-velocity errors")
    figs["fig5"] = _grid_figure(t, [(f"{k}_e", col[k] - col[k + "_ref"], f"{k}_e [rad/s]", None) for k in "pqr"],
                                f"{title}: Fig. 5 angular-velocity errors")
    figs["fig6"] = _grid_figure(t, [(f"{k}_e", col[k] - col[k + "_ref"], f"{k}_e [m]", None) for k in "xyz"],
                                f"{title}: Fig. 6 position errors")
    figs["fig7"] = _grid_figure(t, [(f"{k}_e", deg(_wrap(col[k] - col[k + "_ref"])), f"{k}_e [deg]", None)
                                    for k in ("phi", "theta", "psi")],
                                f"{title}: Fig. 7 Euler-angle errors")
    return figs


def write_reproduction_figures(ts, out_dir, *, fin_limit_rad: float, title: str = "", dpi: int = 110) -> list[Path]:
    """Write ``fig2.png`` ... ``fig7.png`` into ``out_dir`` atomically; returns the paths."""
    plt = _plt()
    out = []
    for name, fig in reproduction_figures(ts, fin_limit_rad=fin_limit_rad, title=title).items():
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        plt.close(fig)
        path = Path(out_dir) / f"{name}.png"
        atomic_write_bytes(path, buf.getvalue())
        out.append(path)
    return out
