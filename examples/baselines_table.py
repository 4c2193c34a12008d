"""The side-by-side table of issue #14 (docs/baselines.md): five controllers, three trajectories, full plants.

    .venv/bin/python examples/baselines_table.py [--out runs/baselines] [--nps-s 100] [--helix-s 100]
        [--waypoints-s 300] [--only nps,helix,waypoints] [--controllers corrected,constrained,...]

Every cell is a run of the shipped command (the commands are printed and written next to the table):

* ``nps``: the Sec. IV helix on the full NPS AUV II (``auvtrack simulate examples/paper-helix.toml
  --plant full --initial-error section-iv --dt 0.01``, also ``alos3d``, which flies the helix as a waypoint
  polyline (:mod:`auvtrack.analysis.path_following_helix`); ``constrained``: ``auvtrack reproduce --plant full``,
  which flies the helix planned for the full plant; ``nmpc`` through
  :func:`auvtrack.analysis.nmpc_run.run_section_iv_nmpc`, which the CLI does not wire yet);
* ``helix``: the REMUS 100 helix of ``examples/remus-helix.toml`` on the full REMUS 100
  (``auvtrack simulate ... --plant full --initial-error section-iv``; ``nmpc`` too, through
  :func:`auvtrack.analysis.nmpc_remus_helix.fly_remus_nmpc`);
* ``waypoints``: the MSS demo's waypoints in its current (``auvtrack simulate examples/remus-alos3d.toml``;
  ``corrected`` and ``pid-los`` through :func:`auvtrack.analysis.path_following_tracker.run_tracker`,
  on the same smooth path as ``constrained``).

The metrics of every cell are :func:`auvtrack.analysis.comparison.comparison_metrics` on the run's time
series (path error to the given path, tracking errors, settling, effort, fin activity, time at the
limits) plus the run's own compute time per step.  Writes OUT/baselines_table.md and .json, prints the table.
A combination that is not implemented is a row that says so (never a number).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CONTROLLERS = ("corrected", "constrained", "pid-los", "alos3d", "nmpc")
NOT_IMPLEMENTED: dict[tuple[str, str], str] = {}
"""(trajectory, controller) -> why the cell is not run (session 6: every cell runs; alos3d flies the helices as
waypoint polylines, auvtrack.analysis.path_following_helix)."""


def _cli(args: list[str]) -> tuple[int, str]:
    """Run ``auvtrack ARGS``; (exit code, last line of stderr).  Exit code 1 (a run that stopped) is a
    result; a run that wrote no time series is reported as exit code 2."""
    cmd = [sys.executable, "-m", "auvtrack", *args]
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=3600)
    last = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
    out = Path(args[args.index("--out") + 1])
    if r.returncode in (0, 1) and not list(out.glob("*/timeseries.parquet")):
        return 2, last or f"exit code {r.returncode} and no time series in {out}"
    return r.returncode, last


def _read(run_dir: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    import pandas as pd

    frame = pd.read_parquet(run_dir / "timeseries.parquet")
    summary = json.loads((run_dir / "summary.json").read_text())
    return {c: frame[c].to_numpy(dtype=float) for c in frame.columns}, summary


def _per_step(summary: dict[str, Any]) -> tuple[float, float, str]:
    """(median, p99, basis) of the compute time per control step [s] from a run's summary."""
    tp = summary.get("time_per_step_s")
    if isinstance(tp, dict) and tp.get("median") is not None:
        basis = "per call" if summary.get("controller") in ("nmpc", "alos3d") else "loop mean"
        return float(tp["median"]), float(tp["p99"]), basis
    wall, t_end, dt = summary.get("loop_wall_warm_s"), summary.get("t_end_s"), summary.get("dt_s")
    if wall and t_end and dt:  # a compiled loop timed after a warm-up call: law + plant step, a mean
        mean = float(wall) / max(float(t_end) / float(dt), 1.0)
        return mean, mean, "loop mean, law + plant"
    return math.nan, math.nan, "not timed per step (compiled loop; BENCHMARKS.md)"


def _metrics(ts: dict[str, np.ndarray], summary: dict[str, Any], *, remus: bool, fin_deg: float) -> dict[str, Any]:
    from auvtrack.analysis.comparison import comparison_metrics, remus100_shaft_power

    cols = {k: v for k, v in ts.items() if np.any(np.isfinite(v)) and k != "waypoint_index"}
    limits = {f: math.radians(fin_deg) for f in ("delta_r", "delta_s")}
    shaft = None
    if remus:
        from auvtrack.models.remus100 import remus100_params
        from auvtrack.vehicles.fossen_matrix import load_fossen_matrix_vehicle

        limits["shaft_rpm"] = 1525.0
        rpm = ts.get("shaft_rpm")
        if rpm is not None:
            speed = np.sqrt(ts["u"] ** 2 + ts["v"] ** 2 + ts["w"] ** 2)
            shaft = remus100_shaft_power(rpm, speed, remus100_params(load_fossen_matrix_vehicle("remus100-mss")))
    elif "n_rpm" in cols:
        limits["n_rpm"] = 1500.0
    m = comparison_metrics(cols, limits=limits, shaft_power=shaft)
    med, p99, basis = _per_step(summary)
    m.update(time_per_step_median_s=med, time_per_step_p99_s=p99, time_per_step_basis=basis)
    for key in ("rms_path_error_m", "max_path_error_m", "rms_polyline_error_m", "rms_helix_error_m"):  # own windows
        if summary.get(key) is not None:
            m[key] = summary[key]
    m.update(status=summary.get("status"), message=summary.get("message", ""), t_end_s=summary.get("t_end_s"))
    return m


def run_nps(ctrl: str, out: Path, duration: float) -> tuple[str, dict[str, Any]]:
    if ctrl == "nmpc":
        from auvtrack.analysis.nmpc_run import run_section_iv_nmpc

        ts, summary = run_section_iv_nmpc(duration=duration)
        ts = {k: np.asarray(v, dtype=float) for k, v in ts.items()}
        cmd = f"python: run_section_iv_nmpc(duration={duration:g})"
        return cmd, _metrics(ts, summary, remus=False, fin_deg=20.0)
    if ctrl == "pid-los":  # the CLI runs pid-los in campaigns only
        return _nps_pid_los(duration)
    if ctrl == "constrained":  # reproduce runs the actuator-aware law on the full plant
        args = ["reproduce", "--plant", "full", "--controller", ctrl, "--duration", str(duration)]
        args += ["--out", str(out / "nps" / ctrl), "--no-figures", "--no-report", "--force"]
    else:
        args = ["simulate", "examples/paper-helix.toml", "--plant", "full", "--controller", ctrl]
        args += ["--initial-error", "section-iv", "--duration", str(duration), "--dt", "0.01"]
        args += ["--out", str(out / "nps" / ctrl), "--no-figures", "--force"]
    rc, err = _cli(args)
    if rc not in (0, 1):
        return "auvtrack " + " ".join(args), {"status": "error", "message": err}
    ts, summary = _read(out / "nps" / ctrl / ctrl)
    fin = float(summary.get("fin_limit_deg") or 30.0)
    return "auvtrack " + " ".join(args), _metrics(ts, summary, remus=False, fin_deg=fin)


def _nps_pid_los(duration: float) -> tuple[str, dict[str, Any]]:
    """pid-los on the full NPS AUV II, Sec. IV (helix, initial error, +10 % errors), simulate() defaults."""
    from auvtrack.analysis.reproduction import _plant_data, initial_error, section_iv_reference
    from auvtrack.control import ParameterError, perturb_vehicle
    from auvtrack.control.pid_los import PidLosController
    from auvtrack.simulation import Actuators, Output, simulate
    from auvtrack.vehicles import load_environment, load_vehicle

    v, env = load_vehicle("nps-auv-ii-paper"), load_environment("paper")
    law = PidLosController(vehicle=perturb_vehicle(v, ParameterError()), environment=env)
    ref = section_iv_reference("paper", duration=duration + 1.0, dt=0.01)
    x0 = np.asarray(ref.state[0], dtype=float) + initial_error("+")
    pv, pe = _plant_data("full", v, env, None)  # the full plant's own data, as run_section_iv
    kw: dict[str, Any] = dict(plant="full", controller=law, reference=ref, dt=0.01, vehicle=pv, environment=pe)
    kw["actuators"] = Actuators(fin_limit_rad=math.radians(30.0))  # Sec. IV fin limit, as run_section_iv
    simulate(x0, duration=0.1, output=Output(raise_on_failure=False), **kw)  # compile / load the kernel
    wall = time.perf_counter()
    res = simulate(x0, duration=duration, output=Output(raise_on_failure=False), **kw)
    wall = time.perf_counter() - wall
    cols = {n: np.asarray(res.signal(n), dtype=float) for n in res.signal_names()}
    summary = dict(
        controller="pid-los", status=res.status.value, message=res.message, t_end_s=float(res.t[-1]), dt_s=0.01
    )
    summary["loop_wall_warm_s"] = wall
    cmd = f"python: simulate(plant='full', controller=PidLosController(+10 %), Sec. IV helix, {duration:g} s)"
    return cmd, _metrics(cols, summary, remus=False, fin_deg=30.0)


def run_helix(ctrl: str, out: Path, duration: float) -> tuple[str, dict[str, Any]]:
    args = ["simulate", "examples/remus-helix.toml", "--vehicle", "remus100-mss", "--plant", "full"]
    args += ["--controller", ctrl, "--initial-error", "section-iv", "--duration", str(duration)]
    args += ["--out", str(out / "helix" / ctrl), "--no-figures", "--force"]
    rc, err = _cli(args)
    if rc not in (0, 1):
        return "auvtrack " + " ".join(args), {"status": "error", "message": err}
    ts, summary = _read(out / "helix" / ctrl / ctrl)
    return "auvtrack " + " ".join(args), _metrics(ts, summary, remus=True, fin_deg=20.0)


def run_waypoints(ctrl: str, out: Path, duration: float) -> tuple[str, dict[str, Any]]:
    if ctrl in ("corrected", "pid-los"):
        import dataclasses

        from auvtrack.analysis.path_following_run import path_following_metrics
        from auvtrack.analysis.path_following_tracker import run_tracker
        from auvtrack.simulation.path_following_scenario import load_path_following_scenario

        sc = load_path_following_scenario(REPO / "examples" / "remus-alos3d.toml")
        ts, f = run_tracker(dataclasses.replace(sc, duration=duration), ctrl)
        summary: dict[str, Any] = dict(
            controller=ctrl, status=f["status"], message=f["message"], t_end_s=float(ts["t"][-1])
        )
        summary["time_per_step_s"] = {"median": f["wall"] / f["steps"], "p99": f["wall"] / f["steps"]}
        try:
            summary |= path_following_metrics(
                ts["path_error"], ts["polyline_error"], ts["y_e"], ts["z_e"], ts["waypoint_index"], f["end"]
            )
        except Exception as exc:  # stopped before the second waypoint
            summary["message"] = (summary["message"] + "; " + str(exc)).strip("; ")
        cmd = f"python: run_tracker(remus-alos3d.toml, {ctrl!r}) with duration {duration:g} s"
        return cmd, _metrics(ts, summary, remus=True, fin_deg=20.0)
    args = ["simulate", "examples/remus-alos3d.toml", "--controller", ctrl, "--duration", str(duration)]
    args += ["--out", str(out / "waypoints" / ctrl), "--no-figures", "--force"]
    rc, err = _cli(args)
    if rc not in (0, 1):
        return "auvtrack " + " ".join(args), {"status": "error", "message": err}
    ts, summary = _read(out / "waypoints" / ctrl / ctrl)
    return "auvtrack " + " ".join(args), _metrics(ts, summary, remus=True, fin_deg=20.0)


def _fmt(v: Any, scale: float = 1.0, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "inf" if isinstance(v, float) and v == math.inf else "–"
    return f"{float(v) * scale:.{digits}g}"


HEADER = (
    "| trajectory | controller | status (t_end) | RMS path error to given path [m] | RMS to polyline [m] "
    "| RMS / final position error [m] | final Euler error [deg] | settling (5 cm) [s] | effort [kJ] "
    "| fin activity [rad] | time at fin limit (r / s) | time at shaft limit | compute per step median / p99 [ms] |"
)


def _row(traj: str, ctrl: str, m: dict[str, Any]) -> str:
    if "not_implemented" in m:
        return f"| {traj} | {ctrl} | not implemented: {m['not_implemented']} |" + " |" * 10
    if m.get("status") == "error":
        return f"| {traj} | {ctrl} | error: {m.get('message', '')} |" + " |" * 10
    shaft = m.get("time_at_limit_shaft_rpm", m.get("time_at_limit_n_rpm"))
    status = f"{m.get('status')} ({_fmt(m.get('t_end_s'), digits=4)} s)"
    if m.get("status") != "ok" and m.get("message"):
        status += f": {m['message']}"
    return (
        f"| {traj} | {ctrl} | {status} | {_fmt(m.get('rms_path_error_m'))} | {_fmt(m.get('rms_polyline_error_m'))}"
        + (f" (to the helix: {_fmt(m['rms_helix_error_m'])})" if m.get("rms_helix_error_m") is not None else "")
        + " "
        f"| {_fmt(m.get('rms_position_error_m'))} / {_fmt(m.get('final_position_error_m'))} "
        f"| {_fmt(m.get('final_euler_error_rad'), 180 / math.pi)} | {_fmt(m.get('settle_time_s'), digits=4)} "
        f"| {_fmt(m.get('control_effort_J'), 1e-3)} ({m.get('effort_basis', '')}) | {_fmt(m.get('fin_activity_rad'))} "
        f"| {_fmt(m.get('time_at_limit_delta_r'), digits=2)} / {_fmt(m.get('time_at_limit_delta_s'), digits=2)} "
        f"| {_fmt(shaft, digits=2)} | {_fmt(m.get('time_per_step_median_s'), 1e3)} / "
        f"{_fmt(m.get('time_per_step_p99_s'), 1e3)} ({m.get('time_per_step_basis', '')}) |"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/baselines")
    ap.add_argument("--nps-s", type=float, default=100.0, help="length of the NPS AUV II Sec. IV runs [s]")
    ap.add_argument("--helix-s", type=float, default=100.0, help="length of the REMUS helix runs [s]")
    ap.add_argument("--waypoints-s", type=float, default=300.0, help="length of the waypoint runs [s] (MSS: 1400)")
    ap.add_argument("--only", default="nps,helix,waypoints")
    ap.add_argument("--controllers", default=",".join(CONTROLLERS))
    ap.add_argument("--render", nargs="*", default=None, help="only re-render the table from these JSON files")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.render is not None:
        rows = [r for f in args.render for r in json.loads(Path(f).read_text())]
        for r in rows:  # tables written before the per-step basis was fixed: CLI wall / steps is not a step time
            if str(r.get("time_per_step_basis", "")).startswith("loop wall / steps"):
                r.update(time_per_step_median_s=None, time_per_step_p99_s=None)
                r["time_per_step_basis"] = "not timed per step (compiled loop; BENCHMARKS.md)"
        print("\n".join([HEADER, "|" + "---|" * 13] + [_row(r["trajectory"], r["controller"], r) for r in rows]))
        return 0
    runners = {
        "nps": (run_nps, args.nps_s),
        "helix": (run_helix, args.helix_s),
        "waypoints": (run_waypoints, args.waypoints_s),
    }
    results: list[dict[str, Any]] = []
    load0 = os.getloadavg()
    for traj in args.only.split(","):
        fn, duration = runners[traj]
        for ctrl in args.controllers.split(","):
            t0 = time.perf_counter()
            if (traj, ctrl) in NOT_IMPLEMENTED:
                cmd, m = "", {"not_implemented": NOT_IMPLEMENTED[(traj, ctrl)]}
            else:
                cmd, m = fn(ctrl, out, duration)
            m["command"], m["trajectory"], m["controller"] = cmd, traj, ctrl
            m["run_wall_s"] = time.perf_counter() - t0
            results.append(m)
            print(_row(traj, ctrl, m), flush=True)
    load1 = os.getloadavg()
    lines = [HEADER, "|" + "---|" * 13] + [_row(r["trajectory"], r["controller"], r) for r in results]
    lines += ["", f"Load average (1, 5, 15 min) before {list(load0)}, after {list(load1)}; {os.cpu_count()} cores.", ""]
    lines += ["Commands:", ""] + [
        f"- {r['trajectory']}/{r['controller']}: `{r['command']}`" for r in results if r["command"]
    ]
    from auvtrack._io import atomic_write_text

    atomic_write_text(out / "baselines_table.md", "\n".join(lines) + "\n")
    atomic_write_text(out / "baselines_table.json", json.dumps(results, indent=1, default=str) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
