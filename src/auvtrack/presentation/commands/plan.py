"""``auvtrack plan``: plan a reference from a scenario file or a built-in scenario, write it as CSV.

CSV columns: ``t,x,y,z,phi,theta,psi,u,v,w,p,q,r,T,delta_r,delta_s,delta_b`` (SI, radians, NED), the
names and order of a run's time series (``timeseries.parquet``/``.csv``) and of ``to_dataframe()``;
``auvtrack model --plant paper`` reads it as written.
The residual and feasibility summary goes to stdout (``--json`` for JSON).
"""

from __future__ import annotations

import io
import json
import math

import click
import numpy as np

from ...errors import ConfigError
from ...models.paper import FILE_STATE_ORDER
from .._io import atomic_write_text
from .._vehicle import apply_vehicle, vehicle_option

__all__ = ["command", "CSV_COLUMNS", "reference_csv", "summary_text"]

CSV_COLUMNS = ("t", *FILE_STATE_ORDER, "T", "delta_r", "delta_s", "delta_b")
"""The names and order of a run's time series (``auvtrack.analysis.reproduction.TIMESERIES_COLUMNS``)."""


def reference_csv(ref) -> str:
    """The reference as CSV text with ``CSV_COLUMNS`` (17 significant digits)."""
    cols = {"t": ref.t}
    for name in CSV_COLUMNS[1:]:
        cols[name] = ref.signal(name)
    names = list(CSV_COLUMNS)
    if getattr(ref, "plant_inputs", None) is not None:  # --plant full: the full plant's commands too
        from ...planning._full import full_input_csv_labels

        labels = full_input_csv_labels(ref.plant_inputs.shape[1])
        for i, name in enumerate(labels):
            cols[name] = ref.plant_inputs[:, i]
        names += labels
    table = np.column_stack([cols[c] for c in names])
    buf = io.StringIO()
    buf.write(",".join(names) + "\n")
    np.savetxt(buf, table, delimiter=",", fmt="%.17g")
    return buf.getvalue()


def summary_text(name: str, report) -> str:
    """Human-readable residual and feasibility summary of a plan."""
    r = report
    deg = math.degrees
    lines = [
        f"plan '{name}': mode {r.mode}, {r.n_samples} samples, t = 0 .. {r.duration_s:g} s (dt = {r.dt_s:g} s)",
        f"  initial state: {r.initial_condition}",
        "  max residuals over the horizon:",
    ]
    units = {
        "2": "m/s",
        "4": "rad/s",
        "6a": "m/s^2",
        "6b": "m/s^2",
        "6c": "m/s^2",
        "6d": "rad/s^2",
        "6e": "rad/s^2",
        "6f": "rad/s^2",
        **dict.fromkeys(("X", "Y", "Z"), "m/s^2"),
        **dict.fromkeys(("K", "M", "N"), "rad/s^2"),
    }
    for k, v in r.residuals.items():
        lines.append(f"    ({k:>2}) {v:10.3e} {units.get(k, '')}")
    if r.actuators is not None:
        a = r.actuators
        lines.append(
            f"  shaft       max |n|       = {a['max_abs_shaft_rpm']:10.5g} rpm  at t = {a['t_max_abs_shaft_s']:g} s"
            f" (limit {a['shaft_limit_rpm']:g} rpm)"
        )
    lines += [
        f"  state_dot vs finite differences: {r.state_dot_fd_error:.3e}",
        f"  thrust      max |T|       = {r.max_abs_thrust_N:10.4g} N    at t = {r.t_max_abs_thrust_s:g} s"
        f" (limit {'none' if r.thrust_limit_N is None else f'{r.thrust_limit_N:g} N'})",
        f"  rudder      max |delta_r| = {deg(r.max_abs_delta_r_rad):10.4g} deg  at t = {r.t_max_abs_delta_r_s:g} s"
        f" (limit {deg(r.fin_limit_rad):g} deg)",
        f"  stern/bow   max |delta_s| = {deg(r.max_abs_delta_s_rad):10.4g} deg  at t = {r.t_max_abs_delta_s_s:g} s"
        f" (limit {deg(r.fin_limit_rad):g} deg)",
        f"  surge       min u         = {r.min_surge_m_s:10.4g} m/s  at t = {r.t_min_surge_s:g} s"
        f" (minimum {r.surge_limit_m_s:g} m/s)",
        f"  pitch       90 deg - max |theta| = {deg(r.min_pitch_margin_rad):.4g} deg at t = {r.t_min_pitch_margin_s:g} s"
        f" (margin {deg(r.pitch_margin_limit_rad):g} deg)",
        f"  heading offset psi(0) - course(0) = {r.heading_offset_rad:.6g} rad",
    ]
    return "\n".join(lines)


@click.command("plan")
@click.argument("scenario_file", required=False, type=click.Path(dir_okay=False))
@click.option("--builtin", "builtin", metavar="NAME", help="A built-in scenario instead of a file (paper-helix).")
@click.option("--out", "out", required=True, type=click.Path(dir_okay=False), help="Output CSV file.")
@click.option(
    "--mode", type=click.Choice(["paper", "consistent"]), default=None, help="Override the scenario's planning mode."
)
@click.option(
    "--plant",
    type=click.Choice(["paper", "full"]),
    default=None,
    help="Plan for model (6) or for the vehicle's full plant (with --mode consistent; trim curves: a helix "
    "about a vertical axis or a line at constant speed). With --vehicle, the full plant of that vehicle "
    "(nps-auv-ii-mss, remus100-mss, or a file of family npsauv / fossen-matrix).",
)
@click.option("--duration", type=float, default=None, help="Override the horizon [s].")
@click.option("--dt", type=float, default=None, help="Override the sampling step [s].")
@vehicle_option("Default: the scenario's.")
@click.option(
    "--current-speed",
    "current_speed",
    type=float,
    default=None,
    metavar="M_S",
    help="Constant ocean current the plan is made in [m/s] (replaces the scenario's [environment] current).",
)
@click.option(
    "--current-direction-deg",
    "current_direction_deg",
    type=float,
    default=None,
    metavar="DEG",
    help="Direction the current flows towards [deg from north towards east]; default 0 (with --current-speed).",
)
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--force", is_flag=True, help="Replace an existing --out file.")
@click.option(
    "--retime",
    is_flag=True,
    help="Slow the timing law where the plan exceeds the actuator envelope (margin 0.9) instead of refusing it.",
)
def command(
    scenario_file,
    builtin,
    out,
    mode,
    plant,
    duration,
    dt,
    vehicle,
    current_speed,
    current_direction_deg,
    as_json,
    force,
    retime,
):
    """Plan a reference for SCENARIO_FILE (TOML) or --builtin NAME and write it to --out (CSV).

    \b
    Examples:
      auvtrack plan --builtin paper-helix --out ref.csv
      auvtrack plan examples/spline.toml --out spline.csv --json
      auvtrack plan --builtin paper-helix --vehicle remus100-mss --out remus.csv
      auvtrack plan examples/remus-helix.toml --vehicle remus100-mss --plant full --mode consistent \\
        --out ref.csv --json
      auvtrack plan examples/line.toml --mode consistent --current-speed 0.2 --current-direction-deg 90 \\
        --out line.csv
    """
    from ...planning import builtin_scenario, load_scenario

    if (scenario_file is None) == (builtin is None):
        raise click.UsageError("give either SCENARIO_FILE or --builtin NAME (exactly one)")
    from ...simulation.memory import check_memory
    from .._outdir import check_output_file

    scenario = builtin_scenario(builtin) if builtin is not None else load_scenario(scenario_file)
    scenario = _with_vehicle(scenario, vehicle, plant)
    scenario = _with_current(scenario, current_speed, current_direction_deg)
    check_output_file(out, inputs=[scenario_file], force=force)
    check_memory(
        duration=scenario.duration_s if duration is None else duration,
        dt=scenario.dt_s if dt is None else dt,
        channels=32,
    )
    rt = None
    if retime:
        from ...planning import plan_retimed

        if (plant or scenario.plant) == "full":
            raise ConfigError("--retime plans on model (6) only (a full-plant plan is a trim: nothing to retime)")
        ref, rt = plan_retimed(scenario, mode=mode, duration=duration, dt=dt)
    else:
        ref = scenario.plan(mode=mode, duration=duration, dt=dt, plant=plant)
    atomic_write_text(out, reference_csv(ref))
    if as_json:
        payload = {
            "scenario": scenario.name,
            "vehicle": scenario.vehicle.name,
            "plant_vehicle": _plant_vehicle_name(scenario, ref),
            "current_ned_m_s": [float(c) for c in scenario.environment.current_ned_m_s],
            "out": str(out),
            "report": ref.report.to_dict(),
        }
        if rt is not None:
            payload["retime"] = rt.to_dict()
        click.echo(json.dumps(payload, indent=2))
    else:
        click.echo(summary_text(scenario.name, ref.report))
        if rt is not None:
            click.echo(retime_text(rt))
        click.echo(f"wrote {out}")


def _plant_vehicle_name(scenario, ref):
    """The vehicle whose plant the reference satisfies: the scenario's (model (6)) or its full-plant vehicle."""
    if ref.plant != "full":
        return scenario.vehicle.name
    from ...planning._scenario import _full_plant_vehicle

    return _full_plant_vehicle(scenario.vehicle, scenario.environment, scenario.plant_vehicle)[0].name


def _with_vehicle(scenario, vehicle, plant):
    """``--vehicle``: with ``--plant full`` the vehicle whose full plant the plan is for (the scenario's
    ``[scenario] vehicle`` slot), else its model-(6) design model (``apply_vehicle``)."""
    import dataclasses

    if vehicle is not None and (plant or scenario.plant) == "full":
        return dataclasses.replace(scenario, plant_vehicle=vehicle)
    out = apply_vehicle(scenario, vehicle)  # the design model's water: keep the scenario's current in it
    environment = dataclasses.replace(out.environment, current_ned_m_s=scenario.environment.current_ned_m_s)
    return dataclasses.replace(out, environment=environment)


def _with_current(scenario, speed_m_s, direction_deg):
    """``--current-speed`` / ``--current-direction-deg``: the scenario with that constant NED current."""
    import dataclasses

    from ...models.currents import current_ned_from_speed_direction

    if speed_m_s is None:
        if direction_deg is not None:
            raise ConfigError("--current-direction-deg needs --current-speed M_S (the current's speed)")
        return scenario
    current = current_ned_from_speed_direction(speed_m_s, 0.0 if direction_deg is None else direction_deg)
    environment = dataclasses.replace(scenario.environment, current_ned_m_s=current)
    return dataclasses.replace(scenario, environment=environment)


def retime_text(rt) -> str:
    """One paragraph on what ``--retime`` did."""
    d = rt.to_dict()
    if d["iterations"] == 0:
        return "  retime: the nominal timing law already fits the actuator envelope (unchanged)"
    worst = ", ".join(
        f"{k} {d['max_ratio_before'][k]:.3g} -> {d['max_ratio_after'][k]:.3g}" for k in d["max_ratio_after"]
    )
    return (
        f"  retime: {d['iterations']} re-plans, demand/limit {worst} (margin {d['margin']:g}); "
        f"slowest {d['min_speed']:.4g} {d['profile_unit']}; path covered {d['arc_length_before_m']:.6g} -> "
        f"{d['arc_length_after_m']:.6g} (curve units)"
    )
