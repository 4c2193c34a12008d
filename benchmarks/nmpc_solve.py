"""NMPC solve time per 0.1 s control step on the full NPS AUV II, Sec. IV (issue #14 item 3).

    python benchmarks/nmpc_solve.py [--duration 300] [--prediction-model full|paper] [--out summary.json]
        [--current-speed M_S --current-direction-deg DEG] [--current-time-constant S]

``--current-speed``: a constant current in the plant (not told to the controller);
``--current-time-constant``: the NMPC's current observer (``[estimator] current_time_constant_s``; 0: none,
default the shipped nmpc.toml's).

Prints the run's status, final errors, the per-step wall-clock and CPU times (median, p99, max; the
first, cold-start step apart), the real-time factor and the machine load (os.getloadavg) before and
after, because the box may be shared: wall-clock percentiles on a loaded machine include waiting
for a core, CPU times do not.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import sys

# one BLAS thread: the condensed QP's matrices are small, and a second BLAS thread only competes
# with the solver for the two cores (set before numpy is imported)
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=300.0)
    ap.add_argument("--prediction-model", choices=("full", "paper"), default="full")
    ap.add_argument("--no-jit", action="store_true", help="evaluate the CasADi functions in the virtual machine")
    ap.add_argument("--current-speed", type=float, default=0.0, help="constant current in the plant [m/s]")
    ap.add_argument("--current-direction-deg", type=float, default=0.0, help="direction it flows towards [deg]")
    ap.add_argument(
        "--current-time-constant",
        type=float,
        default=None,
        help="the NMPC's current observer [s] (0: no current model)",
    )
    ap.add_argument("--out", default=None, help="also write the summary as JSON here")
    args = ap.parse_args(argv)
    from auvtrack._io import atomic_write_text
    from auvtrack.analysis.nmpc_run import run_section_iv_nmpc

    load0 = os.getloadavg()
    from auvtrack.control.nmpc import load_nmpc_settings
    from auvtrack.models.currents import current_ned_from_speed_direction

    settings = load_nmpc_settings()
    if args.current_time_constant is not None:
        settings = dataclasses.replace(settings, current_time_constant_s=args.current_time_constant)
    current = None
    if args.current_speed:
        current = current_ned_from_speed_direction(args.current_speed, args.current_direction_deg)
    _, summary = run_section_iv_nmpc(
        duration=args.duration,
        prediction_model=args.prediction_model,
        jit=not args.no_jit,
        current_ned_m_s=current,
        settings=settings,
    )
    load1 = os.getloadavg()
    summary["machine"] = dict(
        cpu_count=os.cpu_count(),
        load_average_1_5_15_before=list(load0),
        load_average_1_5_15_after=list(load1),
        python=platform.python_version(),
        platform=platform.platform(),
    )
    w, c = summary["time_per_step_s"], summary["cpu_time_per_step_s"]
    print(f"status {summary['status']} {summary['message']}")
    print(
        f"final position error {summary['final_position_error_m']:.4f} m, Euler {summary['final_euler_error_deg']:.3f} deg, "
        f"max position error {summary['max_position_error_m']:.3f} m"
    )
    print(
        f"commands: |n| <= {summary['max_abs_shaft_cmd_rpm']:.1f} rpm, |delta| <= {summary['max_abs_fin_cmd_deg']:.3f} deg, "
        f"fin rate <= {summary['max_fin_cmd_rate_deg_s']:.3f} deg/s; QP failures {summary['qp_failures']}"
    )
    print(
        f"wall per step: median {1e3 * w['median']:.1f} ms, p99 {1e3 * w['p99']:.1f} ms, max {1e3 * w['max']:.1f} ms, "
        f"first (cold) {1e3 * w['first']:.0f} ms over {w['steps']} steps"
    )
    print(f"CPU per step:  median {1e3 * c['median']:.1f} ms, p99 {1e3 * c['p99']:.1f} ms, max {1e3 * c['max']:.1f} ms")
    print(
        f"real-time factor {summary['real_time_factor']:.2f}; load average {load0[0]:.2f} -> {load1[0]:.2f} "
        f"on {os.cpu_count()} cores"
    )
    if args.out:
        atomic_write_text(args.out, json.dumps(summary, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
