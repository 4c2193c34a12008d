"""Vehicle-steps per second of RK4 on model (6) with inputs held (one step = one RK4 step).

Measures, in the same run: one vehicle (numba), a batch of 1000 vehicles (numba, prange over
the cores), and a plain numpy loop (the pure-numpy twin), and prints medians and ratios.
Also measures the first call in a fresh interpreter (import + cached-kernel load) so the
cost of compilation is visible.

    python benchmarks/step_rate.py [--json] [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time

import numpy as np

from auvtrack.models import PaperModel, paper_rhs
from auvtrack.models.paper import paper_params_array
from auvtrack.simulation._kernels.paper import open_loop_paper, open_loop_paper_batch

X0 = np.array([1.431, -0.0448, 4.4e-4, 4.19e-3, -1.3e-4, 0.0196, 70.0, 0.0, 0.0, -6.7e-3, -0.211, 1.6])
TAU = np.array([350.0, 0.02, 0.01, -0.01])

FIRST_CALL = """
import time; t0 = time.perf_counter()
import numpy as np
from auvtrack.models import PaperModel
from auvtrack.simulation._kernels.paper import open_loop_paper
t1 = time.perf_counter()
P = PaperModel().params; x0 = np.zeros(12); x0[0] = 1.4; out = np.empty((11, 12))
open_loop_paper(x0, np.zeros((10, 4)), P, 0.01, 10, out)
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def numpy_rk4_loop(x, tau, P, dt, n):
    for _ in range(n):
        k1 = paper_rhs(0.0, x, tau, P)
        k2 = paper_rhs(0.0, x + 0.5 * dt * k1, tau, P)
        k3 = paper_rhs(0.0, x + 0.5 * dt * k2, tau, P)
        k4 = paper_rhs(0.0, x + dt * k3, tau, P)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--repeats", type=int, default=9)
    args = ap.parse_args(argv)
    P = PaperModel().params
    dt = 0.01

    # warm up (compile or load from cache)
    out = np.empty((11, 12))
    open_loop_paper(X0, np.tile(TAU, (10, 1)), P, dt, 10, out)

    n_single = 1_000_000
    taus = np.tile(TAU, (n_single, 1))
    xs = np.empty((n_single + 1, 12))
    single = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        open_loop_paper(X0, taus, P, dt, n_single, xs)
        single.append(n_single / (time.perf_counter() - t0))

    B, n_batch = 1000, 3000
    x0 = np.tile(X0, (B, 1))
    tb = np.tile(TAU, (B, 1))
    Pb = paper_params_array([P] * B)
    fin = np.empty((B, 12))
    steps = np.empty(B, np.int64)
    open_loop_paper_batch(x0, tb, Pb, dt, 10, fin, steps)
    batch = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        open_loop_paper_batch(x0, tb, Pb, dt, n_batch, fin, steps)
        batch.append(B * n_batch / (time.perf_counter() - t0))

    n_np = 5000
    plain = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        numpy_rk4_loop(X0.copy(), TAU, P, dt, n_np)
        plain.append(n_np / (time.perf_counter() - t0))

    env = dict(os.environ)
    fc = subprocess.run([sys.executable, "-c", FIRST_CALL], capture_output=True, text=True, env=env, check=True)
    import_s, first_call_s = (float(v) for v in fc.stdout.split())

    res = {
        "single_steps_per_s": statistics.median(single),
        "batch_steps_per_s": statistics.median(batch),
        "numpy_steps_per_s": statistics.median(plain),
        "batch_size": B,
        "single_vs_numpy": statistics.median(single) / statistics.median(plain),
        "batch_vs_numpy": statistics.median(batch) / statistics.median(plain),
        "import_s": import_s,
        "first_call_s": first_call_s,
        "repeats": args.repeats,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} {platform.python_version()}",
    }
    if hasattr(os, "getloadavg"):
        res["load_average_1min"] = os.getloadavg()[0]
    if args.json:
        print(json.dumps(res))
    else:
        print(f"single vehicle : {res['single_steps_per_s']:>14,.0f} steps/s  ({res['single_vs_numpy']:,.0f}x numpy)")
        print(
            f"batch of {B}  : {res['batch_steps_per_s']:>14,.0f} vehicle-steps/s  ({res['batch_vs_numpy']:,.0f}x numpy)"
        )
        print(f"plain numpy    : {res['numpy_steps_per_s']:>14,.0f} steps/s")
        print(
            f"first call in a fresh process: import {import_s:.2f} s, first kernel call {first_call_s:.3f} s (cache load)"
        )
        print(f"medians of {args.repeats}; {res['machine']}")


if __name__ == "__main__":
    main()
