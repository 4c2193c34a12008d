"""REMUS 100 flies (docs/remus.md): corrected and pid-los on the REMUS design plant and on the full
REMUS plant, constrained on the full plant, Sec. IV style errors, on examples/remus-helix.toml and
examples/remus-spline.toml.  Prints one JSON summary per line.

    python examples/remus_flies.py [--only helix|spline] [--duration S] [--stage STAGE]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from auvtrack.analysis.remus_runs import run_remus
from auvtrack.planning import load_scenario
from auvtrack.vehicles import load_fossen_matrix_vehicle

HERE = Path(__file__).parent
RUNS = [
    ("corrected", "design"),
    ("pid-los", "design"),
    ("corrected", "full"),
    ("pid-los", "full"),
    ("constrained", "full"),
]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", choices=("helix", "spline"), default=None)
    ap.add_argument("--controller", default=None, help="run only this controller")
    ap.add_argument("--duration", type=float, default=None)
    a = ap.parse_args()
    for name in ("helix", "spline"):
        if a.only and name != a.only:
            continue
        sc = load_scenario(HERE / f"remus-{name}.toml")  # planned on its [plan] vehicle: remus100-design
        pv = load_fossen_matrix_vehicle(sc.plant_vehicle)
        dur = a.duration or sc.duration_s
        ref = sc.plan(duration=dur)
        for ctrl, plant in RUNS:
            if a.controller and ctrl != a.controller:
                continue
            t0 = time.perf_counter()
            _, s = run_remus(
                ctrl,
                plant,
                ref,
                design_vehicle=sc.vehicle,
                design_environment=sc.environment,
                plant_vehicle=pv,
                duration=dur,
                dt=sc.dt_s,
            )
            s.update(scenario=sc.name, wall_s=round(time.perf_counter() - t0, 2))
            print(json.dumps(s), flush=True)


if __name__ == "__main__":
    main()
