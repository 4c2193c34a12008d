"""Closed-loop steps per second: model (6) + backstepping law, RK4 with the controller held per step.

One step = one controller evaluation (kernel ``backstepping_control``, two complex-step passes)
+ fin saturation + one RK4 step of model (6).  Measured in the same run:

* ``closed_loop_steps_per_s``: :func:`auvtrack.simulation.simulate` (numba backend), 300 s at
  dt = 0.01 s (30 000 steps) on the consistent Sec. IV trim helix, corrected variant,
  10 % parameter errors, Sec. IV initial errors; median of ``--repeats`` after one warm-up call
  (compilation / cache load excluded);
* ``numpy_closed_loop_steps_per_s``: the same with ``backend="numpy"`` (numpy twins of the law
  and the model), over a shorter horizon (``--numpy-duration``);
* their ratio;
* ``full_constrained_steps_per_s``: the full NPS AUV II plant (MSS npsauv.m, 17 states, 1500 rpm
  shaft, 20 deg fins with 0.1 s servos) with the actuator-aware law ``constrained``: Sec. IV
  (paper-mode helix, +10 % errors, Sec. IV initial errors), 300 s at dt = 0.01 s through
  :func:`auvtrack.simulation.simulate` (``plant="full"``); median of ``--repeats``, and its ratio to the
  paper-plant loop above (same run, same machine load).  ``*_kernel_steps_per_s``: the compiled
  loop alone (``stats["wall_time_s"]``, without reference sampling and result assembly).
  Target (issue #13): >= 200 k steps/s (a 300 s run in 0.15 s).

    python benchmarks/closed_loop.py [--json] [--repeats 5] [--no-full]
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


def _run_full(ref, ctrl, duration, dt):
    import math

    from auvtrack.simulation import Guards, simulate

    x0 = ref.state[0] + initial_error("+")
    t0 = time.perf_counter()
    res = simulate(
        x0,
        duration=duration,
        dt=dt,
        plant="full",
        vehicle=ctrl.plant_vehicle,
        controller=ctrl,
        reference=ref,
        guards=Guards(pitch_margin_rad=math.radians(5.0), min_surge_m_s=0.2, divergence_m=1000.0),
    )
    wall = time.perf_counter() - t0
    steps = len(res.t) - 1
    return steps / wall, wall, steps / res.stats["wall_time_s"]


def full_plant(repeats, duration=300.0, dt=0.01):
    """Median steps/s of the full-plant constrained closed loop (and of its kernel alone)."""
    from auvtrack.analysis.constrained import section_iv_controller, section_iv_reference

    ref = section_iv_reference("paper", duration=duration, dt=dt)
    ctrl, _ = section_iv_controller()
    _run_full(section_iv_reference("paper", duration=1.0, dt=dt), ctrl, 1.0, dt)  # warm-up
    runs = [_run_full(ref, ctrl, duration, dt) for _ in range(repeats)]
    return dict(
        full_constrained_steps_per_s=statistics.median(r for r, _, _ in runs),
        full_constrained_wall_s_300s=statistics.median(w for _, w, _ in runs),
        full_constrained_kernel_steps_per_s=statistics.median(k for _, _, k in runs),
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--numpy-duration", type=float, default=3.0, help="horizon of the numpy run [s]")
    ap.add_argument("--no-full", action="store_true", help="skip the full-plant constrained measurement")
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
    if not a.no_full:
        out.update(full_plant(a.repeats))
        out["full_over_paper_ratio"] = out["full_constrained_steps_per_s"] / rate
    try:
        out["load_average_1min"] = __import__("os").getloadavg()[0]
    except OSError:
        pass
    if a.json:
        print(json.dumps(out))
    else:
        print(
            f"numba: {rate:,.0f} closed-loop steps/s (300 s at dt = 0.01 s in {out['closed_loop_wall_s_300s']:.3f} s)"
        )
        print(f"numpy: {rate_np:,.0f} closed-loop steps/s; ratio {out['ratio_numba_over_numpy']:.0f}x")
        if not a.no_full:
            print(
                f"full plant + constrained: {out['full_constrained_steps_per_s']:,.0f} steps/s "
                f"(kernel {out['full_constrained_kernel_steps_per_s']:,.0f}; 300 s in "
                f"{out['full_constrained_wall_s_300s']:.3f} s; {out['full_over_paper_ratio']:.2f} x the paper loop)"
            )


if __name__ == "__main__":
    main()
