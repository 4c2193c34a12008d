"""``SimulationResult.plot()``: one matplotlib figure of a run (position, attitude, velocities, inputs).

>>> import numpy as np
>>> from auvtrack.simulation import simulate
>>> fig = simulate(np.r_[1.0, np.zeros(11)], duration=1.0, dt=0.1, inputs=[300.0, 0, 0, 0]).plot()
>>> [ax.get_title() for ax in fig.axes][:2]
['position [m]', 'attitude [deg]']
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_result"]

_PANELS = (
    ("position [m]", ("x", "y", "z"), 1.0),
    ("attitude [deg]", ("phi", "theta", "psi"), 180.0 / np.pi),
    ("linear velocity [m/s]", ("u", "v", "w"), 1.0),
    ("angular velocity [deg/s]", ("p", "q", "r"), 180.0 / np.pi),
)


def plot_result(result, *, title: str | None = None):
    """A 3 x 2 grid: position, attitude, velocities (with the reference, dashed, when there is one), thrust
    and fins (applied, and commanded when recorded).  Returns the matplotlib Figure (Agg backend)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 8), layout="constrained")
    axes = fig.subplots(3, 2).ravel()
    t = np.asarray(result.t)
    for ax, (name, labels, scale) in zip(axes, _PANELS):
        for i, lab in enumerate(labels):
            ax.plot(t, scale * result.signal(lab), color=f"C{i}", lw=1.0, label=lab)
            if result.reference is not None:
                ax.plot(t, scale * result.signal(f"{lab}_ref"), color=f"C{i}", lw=0.8, ls="--")
        ax.set_title(name)
        ax.legend(fontsize=7, loc="best")
    ax = axes[4]
    ax.plot(t, result.signal("T"), lw=1.0, label="T")
    ax.set_title("thrust [N]")
    ax = axes[5]
    for i, lab in enumerate(result.input_labels[1:4]):
        ax.plot(t, np.degrees(result.signal(lab)), color=f"C{i}", lw=1.0, label=lab)
        if result.u_cmd is not None:
            ax.plot(t, np.degrees(result.signal(f"{lab}_cmd")), color=f"C{i}", lw=0.7, ls=":")
    ax.set_title("fins [deg]")
    ax.legend(fontsize=7, loc="best")
    for ax in axes[4:]:
        ax.set_xlabel("t [s]")
    fig.suptitle(title or f"{result.metadata.get('controller') or 'open loop'}: {result.status.value}")
    return fig
