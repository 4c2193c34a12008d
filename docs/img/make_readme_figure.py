"""Regenerate docs/img/reproduction.png from an `auvtrack reproduce --out DIR` directory.

    python docs/img/make_readme_figure.py DIR
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from auvtrack.presentation.timeseries import read_timeseries  # noqa: E402

run = Path(sys.argv[1])
fig = plt.figure(figsize=(11, 4.2))
ax3 = fig.add_subplot(1, 2, 1, projection="3d")
ax = fig.add_subplot(1, 2, 2)
for name, color in (("printed", "tab:red"), ("corrected", "tab:blue")):
    ts = pd.DataFrame(read_timeseries(run / name))   # timeseries.parquet or timeseries.csv
    if name == "corrected":
        ax3.plot(ts.x_ref, ts.y_ref, ts.z_ref, "k--", lw=1, label="reference (56a-c)")
    ax3.plot(ts.x, ts.y, ts.z, color=color, lw=1.2, label=f"{name} law")
    e = np.sqrt((ts.x - ts.x_ref) ** 2 + (ts.y - ts.y_ref) ** 2 + (ts.z - ts.z_ref) ** 2)
    ax.semilogy(ts.t, e, color=color, label=f"{name} law")
ax3.invert_zaxis()
ax3.set_xlabel("x north [m]"); ax3.set_ylabel("y east [m]"); ax3.set_zlabel("z down [m]")
ax3.legend(loc="upper left", fontsize=8)
ax.set_xlabel("t [s]"); ax.set_ylabel("position error |eta1 - eta1_R| [m]")
ax.grid(True, which="both", alpha=0.3); ax.legend()
ax.set_title("Sec. IV: 10 % parameter errors, 30 deg fins", fontsize=10)
fig.tight_layout()
fig.savefig(Path(__file__).with_name("reproduction.png"), dpi=90)
