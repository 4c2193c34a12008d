"""Reference samples per second of consistent planning (issue #12 item 6).

Measures, in the same run, ``plan(mode="consistent")`` with the compiled per-sample work
(``backend="numba"``: ODE right-hand side and complex-step evaluation in numba) and with the pure-Python
dual-number path (``backend="numpy"``), on model (6) along the sinusoidal weave of
``examples/sinusoid-weave.toml`` (a non-trim curve: the planning ODE does real work), and
``plan(plant="full")`` on the paper helix (the full NPS AUV II trim).  Whole ``plan()`` calls, curve
checks, residual and finite-difference reports included; the kernels are loaded from the numba cache
by a warm-up call first.

    python benchmarks/plan_rate.py [--json] [--repeats 3] [--duration 300] [--dt 0.01]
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

from auvtrack.planning import Helix, load_scenario, plan

WEAVE = Path(__file__).resolve().parents[1] / "examples" / "sinusoid-weave.toml"
HELIX = Helix(radius_m=70.0, angular_rate_rad_s=0.02, z_rate_m_s=0.3)


def _timed(fn: Any, repeats: int) -> tuple[float, Any]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--duration", type=float, default=300.0)
    ap.add_argument("--dt", type=float, default=0.01)
    a = ap.parse_args()
    sc = load_scenario(WEAVE)

    def weave(backend: str) -> Any:
        return plan(sc.curve, mode="consistent", duration=a.duration, dt=a.dt, backend=backend)

    def full() -> Any:
        return plan(HELIX, mode="consistent", plant="full", duration=a.duration, dt=a.dt)

    plan(sc.curve, mode="consistent", duration=1.0, dt=0.1)  # load the cached kernels
    plan(HELIX, mode="consistent", plant="full", duration=1.0, dt=0.1)
    t_nb, ref = _timed(lambda: weave("numba"), a.repeats)
    t_np, ref_np = _timed(lambda: weave("numpy"), 1)
    t_full, ref_full = _timed(full, a.repeats)
    n = ref.t.size
    diff = float(abs(ref.state - ref_np.state).max())
    res = {
        "machine": {
            "cpu": platform.processor() or platform.machine(),
            "cores": os.cpu_count(),
            "python": platform.python_version(),
            "load_1min": os.getloadavg()[0],
        },  # fmt: skip
        "samples": n,
        "paper_consistent_numba_samples_s": n / t_nb,
        "paper_consistent_numpy_samples_s": n / t_np,
        "ratio": t_np / t_nb,
        "max_abs_state_difference": diff,
        "full_plant_samples_s": ref_full.t.size / t_full,
        "seconds": {"numba": t_nb, "numpy": t_np, "full": t_full},
        "target": {"paper_samples_s": 100_000, "full_samples_s": 20_000},
    }
    if a.json:
        print(json.dumps(res, indent=2))
        return
    print(
        f"consistent planning, weave, {n} samples ({a.duration:g} s at dt = {a.dt:g} s), load {res['machine']['load_1min']:.1f}"
    )
    print(
        f"  numba (compiled): {res['paper_consistent_numba_samples_s']:12,.0f} samples/s  ({t_nb:.3f} s)  target >= 100,000"
    )
    print(f"  numpy (duals):    {res['paper_consistent_numpy_samples_s']:12,.0f} samples/s  ({t_np:.3f} s)")
    print(f"  ratio {res['ratio']:.1f}x, max |state difference| {diff:.2e}")
    print(
        f"full plant (paper helix trim): {res['full_plant_samples_s']:12,.0f} samples/s  ({t_full:.3f} s)  target >= 20,000"
    )


if __name__ == "__main__":
    main()
