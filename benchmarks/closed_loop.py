"""Closed-loop steps per second: model (6) + backstepping law, RK4 with the controller held per step.

One step = one controller evaluation (kernel ``backstepping_control``, two complex-step passes)
+ fin saturation + one RK4 step of model (6).  Measured in the same run:

* ``closed_loop_steps_per_s``: :func:`auvtrack.simulation.simulate` (numba backend), 300 s at
  dt = 0.01 s (30 000 steps) on the consistent Sec. IV trim helix, corrected variant,
  10 % parameter errors, Sec. IV initial errors; median of ``--repeats`` after one warm-up call
  (compilation / cache load excluded);
* ``numpy_closed_loop_steps_per_s``: the same with ``backend="numpy"`` (numpy twins of the law
  and the model), over a shorter horizon (``--numpy-duration``);
* their ratio.

    python benchmarks/closed_loop.py [--json] [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

from auvtrack.analysis.reproduction import initial_error
from auvtrack.analysis.trim import steady_helix
from auvtrack.control import BacksteppingController, perturb_vehicle
from auvtrack.models.paper import paper_params
from auvtrack.simulation import simulate
from auvtrack.vehicles import load_environment, load_vehicle


def _run(ref, ctrl, duration, dt, backend):
    x0 = ref.state[0] + initial_error("+")
    t0 = time.perf_counter()
    res = simulate(x0, duration=duration, dt=dt, controller=ctrl, reference=ref, backend=backend)
    wall = time.perf_counter() - t0
    return (len(res.t) - 1) / wall, wall


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--numpy-duration", type=float, default=3.0, help="horizon of the numpy run [s]")
    a = ap.parse_args(argv)
    v = load_vehicle()
    env = load_environment()
    P = paper_params(v, env)
    dt, duration = 0.01, 300.0
    ref = steady_helix(P, dt=dt, duration=duration)
    ctrl = BacksteppingController(vehicle=perturb_vehicle(v), variant="corrected")
    _run(ref.with_grid(dt=dt, duration=1.0), ctrl, 1.0, dt, "numba")  # warm-up (compile / load cache)
    nb = [_run(ref, ctrl, duration, dt, "numba") for _ in range(a.repeats)]
    nref = ref.with_grid(dt=dt, duration=a.numpy_duration)
    npy = [_run(nref, ctrl, a.numpy_duration, dt, "numpy") for _ in range(max(1, a.repeats // 2))]
    rate = statistics.median(r for r, _ in nb)
    rate_np = statistics.median(r for r, _ in npy)
    out = dict(
        closed_loop_steps_per_s=rate,
        closed_loop_wall_s_300s=statistics.median(w for _, w in nb),
        numpy_closed_loop_steps_per_s=rate_np,
        ratio_numba_over_numpy=rate / rate_np,
        steps=int(round(duration / dt)),
        dt_s=dt,
        repeats=a.repeats,
        python=platform.python_version(),
        machine=platform.machine(),
        note="includes simulate() overhead (reference sampling, result assembly); compile excluded",
    )
    if a.json:
        print(json.dumps(out))
    else:
        print(
            f"numba: {rate:,.0f} closed-loop steps/s (300 s at dt = 0.01 s in {out['closed_loop_wall_s_300s']:.3f} s)"
        )
        print(f"numpy: {rate_np:,.0f} closed-loop steps/s; ratio {out['ratio_numba_over_numpy']:.0f}x")


if __name__ == "__main__":
    main()
