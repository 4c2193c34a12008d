"""Reference samples per second of consistent planning, per curve and per plant (issue #12 item 6).

Whole ``plan(mode="consistent")`` calls (curve checks, ODE, evaluation on the grid, residual and
finite-difference reports) on the shipped examples: the compiled path (``backend="numba"``: compiled curve,
DP5(4) on steps fixed on the grid, failing grid steps refined locally, and complex-step evaluation,
``planning._kernels*``) and, in the same run, the pure-Python
path (``backend="numpy"``: dual numbers in scipy's DOP853; the curves themselves are compiled on both), plus
``plant="full"`` on the NPS AUV II (paper helix) and the REMUS 100 (``remus-helix``).  Wall time
(``perf_counter``) and CPU time of the process (``process_time``), medians of ``--repeats`` (numpy: one run);
the kernels are loaded from the numba cache by a warm-up plan of the same case first.  The box is shared:
the 1-minute load average is printed with the figures.

    python benchmarks/plan_rate.py [--json] [--repeats 3] [--numpy all|none|NAME,...] [--only NAME,...]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path
from typing import Any

from auvtrack.planning import load_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CASES: dict[str, tuple[str, float, float, str]] = {
    # name: (example, duration [s], dt [s], plant)
    "weave": ("sinusoid-weave", 300.0, 0.01, "paper"),
    "vertical-weave": ("sinusoid-dive", 300.0, 0.01, "paper"),
    "paper-helix": ("paper-helix", 300.0, 0.01, "paper"),
    "line": ("line", 300.0, 0.01, "paper"),
    "spline": ("spline", 60.0, 0.01, "paper"),
    "remus-spline": ("remus-spline", 200.0, 0.01, "paper"),
    "waypoint-turns": ("waypoint-turns", 1400.0, 0.05, "paper"),
    "full-nps-helix": ("paper-helix", 300.0, 0.01, "full"),
    "full-remus-helix": ("remus-helix", 300.0, 0.01, "full"),
}
TARGET = {"paper": 100_000, "full": 20_000}


def _timed(fn: Any, repeats: int) -> tuple[float, float, Any]:
    """Median wall and CPU time [s] of ``repeats`` calls, and the last result."""
    wall, cpu, out = [], [], None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu), out


def _case(name: str, repeats: int, numpy: bool) -> dict[str, Any]:
    example, duration, dt, plant = CASES[name]
    sc = load_scenario(EXAMPLES / f"{example}.toml")

    def run(backend: str, d: float = duration) -> Any:
        return sc.plan(mode="consistent", duration=d, dt=dt, plant=plant, backend=backend)

    run("numba", 20 * dt)  # load the cached kernels
    load0 = os.getloadavg()[0]
    wall, cpu, ref = _timed(lambda: run("numba"), repeats)
    n = int(ref.t.size)
    res: dict[str, Any] = {
        "example": example,
        "plant": plant,
        "samples": n,
        "duration_s": duration,
        "dt_s": dt,
        "wall_s": wall,
        "cpu_s": cpu,
        "wall_samples_s": n / wall,
        "cpu_samples_s": n / cpu,
        "target_samples_s": TARGET[plant],
        "max_residual": max(ref.report.residuals.values()),
        "state_dot_fd_error": ref.report.state_dot_fd_error,
        "grid_steps_per_node": getattr(ref._evaluate, "grid_steps_per_node", None),
        "substeps_per_step": getattr(ref._evaluate, "substeps_per_step", None),
        "refined_grid_steps": getattr(ref._evaluate, "refined_steps", None),
    }
    if numpy and plant == "paper":
        w_np, c_np, ref_np = _timed(lambda: run("numpy"), 1)
        res |= {
            "numpy_wall_s": w_np,
            "numpy_cpu_s": c_np,
            "ratio_wall": w_np / wall,
            "ratio_cpu": c_np / cpu,
            "max_abs_state_difference": float(abs(ref.state - ref_np.state).max()),
            "max_abs_feedforward_difference": float(abs(ref.feedforward - ref_np.feedforward).max()),
        }
    res["load_1min"] = [load0, os.getloadavg()[0]]
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--numpy", default="all", help="cases also planned on the pure-Python path: all, none or names")
    ap.add_argument("--only", default="", help="comma-separated case names (default: all)")
    a = ap.parse_args()
    names = [x for x in a.only.split(",") if x] or list(CASES)
    with_numpy = set(CASES) if a.numpy == "all" else set() if a.numpy == "none" else set(a.numpy.split(","))
    cases = {}
    for name in names:
        cases[name] = _case(name, a.repeats, name in with_numpy)
        if not a.json:
            c = cases[name]
            line = (
                f"{name:17s} {c['samples']:6d} samples  wall {c['wall_samples_s']:9,.0f}/s ({c['wall_s']:.3f} s)  "
                f"CPU {c['cpu_samples_s']:9,.0f}/s ({c['cpu_s']:.3f} s)  target {c['target_samples_s']:,}"
            )
            if "ratio_cpu" in c:
                line += (
                    f"  numpy {c['numpy_cpu_s']:.2f} s CPU: x{c['ratio_cpu']:.1f} CPU, x{c['ratio_wall']:.1f} wall,"
                    f" |state diff| {c['max_abs_state_difference']:.1e}"
                )
            print(line + f"  load {c['load_1min'][0]:.1f}-{c['load_1min'][1]:.1f}", flush=True)
    res = {
        "machine": {
            "cpu": platform.processor() or platform.machine(),
            "cores": os.cpu_count(),
            "python": platform.python_version(),
        },
        "repeats": a.repeats,
        "cases": cases,
    }
    if a.json:
        print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
