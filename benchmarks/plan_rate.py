"""Reference samples per second of consistent planning (issue #12 item 6).

Measures, in the same run, ``plan(mode="consistent")`` with the compiled per-sample work
(``backend="numba"``: compiled curve, fixed-step DP5(4) integration of the planning ODE and complex-step
evaluation in numba, ``planning._kernels``), the previous compiled path (compiled right-hand side inside
scipy's adaptive DOP853, ``numba-dop853``: ``planning._kernels`` switched off), and the pure-Python
dual-number path (``backend="numpy"``, scipy's DOP853), on model (6) along the sinusoidal weave of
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

from auvtrack.planning import Helix, _kernels, load_scenario, plan

WEAVE = Path(__file__).resolve().parents[1] / "examples" / "sinusoid-weave.toml"
HELIX = Helix(radius_m=70.0, angular_rate_rad_s=0.02, z_rate_m_s=0.3)


def _timed(fn: Any, repeats: int) -> tuple[float, Any]:
    """Median wall time [s] of ``repeats`` calls (and the CPU time of the process, in ``_CPU``)."""
    times, cpu, out = [], [], None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    _CPU.append(statistics.median(cpu))
    return statistics.median(times), out


_CPU: list[float] = []


def _dop853(fn: Any) -> Any:
    """``fn()`` with the compiled integration switched off (the adaptive DOP853 fallback)."""
    saved = _kernels.MAX_REFINE
    _kernels.MAX_REFINE = 0
    try:
        return fn()
    finally:
        _kernels.MAX_REFINE = saved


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
    t_old, ref_old = _timed(lambda: _dop853(lambda: weave("numba")), a.repeats)
    t_np, ref_np = _timed(lambda: weave("numpy"), 1)
    t_full, ref_full = _timed(full, a.repeats)
    n = ref.t.size
    diff = float(abs(ref.state - ref_np.state).max())
    ode = slice(9, 12)
    res = {
        "machine": {
            "cpu": platform.processor() or platform.machine(),
            "cores": os.cpu_count(),
            "python": platform.python_version(),
            "load_1min": os.getloadavg()[0],
        },  # fmt: skip
        "samples": n,
        "paper_consistent_numba_samples_s": n / t_nb,
        "paper_consistent_numba_dop853_samples_s": n / t_old,
        "paper_consistent_numpy_samples_s": n / t_np,
        "ratio": t_np / t_nb,
        "ratio_to_numba_dop853": t_old / t_nb,
        "max_abs_state_difference": diff,
        "max_abs_attitude_difference_rad": float(abs(ref.state[:, ode] - ref_np.state[:, ode]).max()),
        "max_residual": max(ref.report.residuals.values()),
        "state_dot_fd_error": ref.report.state_dot_fd_error,
        "substeps_per_step": getattr(ref._evaluate, "substeps_per_step", None),
        "grid_steps_per_node": getattr(ref._evaluate, "grid_steps_per_node", None),
        "full_plant_samples_s": ref_full.t.size / t_full,
        "seconds": {"numba": t_nb, "numba_dop853": t_old, "numpy": t_np, "full": t_full},
        "cpu_seconds": dict(zip(("numba", "numba_dop853", "numpy", "full"), _CPU)),
        "cpu_samples_s": {k: n / c for k, c in zip(("numba", "numba_dop853", "numpy", "full"), _CPU)},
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
    print(f"  numba-dop853:     {res['paper_consistent_numba_dop853_samples_s']:12,.0f} samples/s  ({t_old:.3f} s)")
    print(f"  numpy (duals):    {res['paper_consistent_numpy_samples_s']:12,.0f} samples/s  ({t_np:.3f} s)")
    print(
        f"  ratio {res['ratio']:.1f}x to numpy, {res['ratio_to_numba_dop853']:.1f}x to numba-dop853; max |state difference| "
        f"{diff:.2e} (attitude {res['max_abs_attitude_difference_rad']:.2e} rad); residuals <= {res['max_residual']:.1e}"
    )
    cpu = res["cpu_samples_s"]
    print(
        f"  by CPU time: numba {cpu['numba']:,.0f}, numba-dop853 {cpu['numba_dop853']:,.0f}, numpy {cpu['numpy']:,.0f} samples/s"
    )
    print(
        f"full plant (paper helix trim): {res['full_plant_samples_s']:12,.0f} samples/s  ({t_full:.3f} s)  target >= 20,000"
    )


if __name__ == "__main__":
    main()
