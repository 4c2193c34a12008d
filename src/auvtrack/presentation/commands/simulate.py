"""``auvtrack simulate``: plan a scenario and track it with the backstepping controller."""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import click
import numpy as np

from ...errors import ConfigError
from .._current import current_options, current_spec
from .._options import backstepping_only, controller_option, out_dir_option, parameter_error_options, quiet_option
from .._vehicle import vehicle_option
from ..timeseries import format_option

__all__ = ["command"]


@click.command("simulate")
@click.argument("scenario", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--builtin", default=None, help="A built-in scenario instead of a file (e.g. paper-helix).")
@out_dir_option("Output directory (created); the run goes to OUT/CONTROLLER/.")
@controller_option(multiple=False, default="corrected", extra=("alos3d", "constrained", "nmpc"))
@vehicle_option()
@click.option(
    "--plant",
    type=click.Choice(["paper", "design", "full"]),
    default="paper",
    show_default=True,
    help="Model (6) (paper; design: with the vehicle's design coefficients, for a model-(6) vehicle the same) "
    "or the vehicle's full plant (the NPS AUV II's, or a fossen-matrix vehicle's: remus100-mss).",
)
@click.option("--duration", type=float, default=None, help="Override the scenario's duration [s].")
@click.option("--dt", type=float, default=None, help="Override the scenario's step [s] (controller sample and RK4).")
@click.option(
    "--initial-error",
    type=click.Choice(["zero", "section-iv"]),
    default="zero",
    show_default=True,
    help="Initial state = reference + this error (Sec. IV magnitudes, all signs +).",
)
@parameter_error_options
@current_options("the controller is not told it.  gauss-markov runs on a vehicle flown with its own full plant.")
@format_option()
@click.option("--no-figures", is_flag=True, help="Skip the PNG figures.")
@click.option("--no-report", is_flag=True, help="Skip OUT/report.html.")
@click.option("--force", is_flag=True, help="Replace what auvtrack wrote in an existing --out.")
@quiet_option()
@click.option("--json", "as_json", is_flag=True, help="Print the run summary as JSON.")
@click.option("--retime", is_flag=True, help="Slow the scenario's timing law to fit the actuator envelope (see plan).")
def command(
    scenario,
    builtin,
    out_dir,
    controller,
    plant,
    vehicle,
    duration,
    dt,
    initial_error,
    parameter_error,
    parameter_signs,
    seed,
    series_format,
    no_figures,
    no_report,
    force,
    quiet,
    as_json,
    retime,
    **current_kw,
):
    """Plan SCENARIO (a scenario TOML, see docs/planning.md) and track it in closed loop.

    Writes OUT/CONTROLLER/{timeseries.parquet (or .csv with --format csv), summary.json, figures}
    in the reproduce format and
    OUT/report.html.  Exit code 0 when the run finished ok, 1 when it failed or diverged,
    2 on bad input.

    \b
    Example:
      auvtrack simulate examples/spline.toml --out runs/spline
      auvtrack simulate --builtin paper-helix --out runs/helix --controller printed
      auvtrack simulate --builtin paper-helix --vehicle remus100-mss --out runs/remus
      auvtrack simulate examples/remus-helix.toml --plant full --controller constrained --out runs/rc
      auvtrack simulate examples/remus-helix.toml --plant full --out runs/gm --current-model gauss-markov \\
          --current-speed 0.2 --current-time-constant 60 --current-speed-noise 0.01 --current-seed 1
    """
    current = current_spec(current_kw)
    if scenario is not None and builtin is None and _path_following_hook(scenario):
        from ..path_following_output import simulate_path_following  # issue #14: [path] scenarios

        if current.model != "none":
            raise ConfigError("--current-* options do not apply to a path-following scenario (a [path] table)")

        return simulate_path_following(
            scenario,
            controller=controller,
            out_dir=out_dir,
            duration=duration,
            series_format=series_format,
            figures=not no_figures,
            force=force,
            quiet=quiet,
            as_json=as_json,
        )
    sc = scenario_with_vehicle(scenario, builtin, vehicle, plant)
    if controller == "alos3d":  # issue #14: a planned helix flown by ALOS on the vehicle's full plant
        return _fly_alos3d(sc, scenario, current, click.get_current_context().params)
    plant_vehicle, flight = vehicle_flight(sc, vehicle, scenario)
    variant = controller if flight is not None else _backstepping_variant(controller)
    from .._outdir import check_output_directory, output_directory

    check_output_directory(out_dir, force=force, inputs=[scenario])
    T, step = _horizon(sc, duration, dt)
    from ...analysis.reproduction import SECTION_IV_INITIAL_ERROR

    e0 = SECTION_IV_INITIAL_ERROR if initial_error == "section-iv" else np.zeros(12)
    perr = (parameter_error, parameter_signs, seed)
    if flight is not None:
        plant = FLIGHT_PLANTS[plant]
        e0 = None if initial_error == "section-iv" else e0  # None: the vehicle-scaled Sec. IV error
        ts, summary = flight.fly(sc, plant_vehicle, variant, plant, T, step, e0, *perr, retime, current=current)
    else:
        plant = SECTION_IV_PLANTS[plant]
        ts, summary = _run(sc, variant, plant, T, step, e0, *perr, constant_current(current, plant), retime)
    with output_directory(out_dir, force=force, inputs=[scenario], command="simulate"):
        _write(out_dir, ts, summary, figures=not no_figures, series_format=series_format, report=not no_report)
    _finish(sc, variant, plant, summary, out_dir, quiet=quiet, as_json=as_json)


def _fly_alos3d(sc, scenario, current, p) -> None:
    """``--controller alos3d`` on a planned scenario (``p``: the command's parameters): its helix as a waypoint
    polyline on the full plant (``analysis.path_following_helix``); files as a path-following run."""
    from ...analysis.path_following_helix import check_helix_scenario, fly_alos3d_helix
    from .._outdir import check_output_directory, output_directory
    from ..path_following_output import write_path_following_run

    check_helix_scenario(sc)
    if p["plant"] != "full":
        raise ConfigError("--controller alos3d flies the vehicle's full plant; add --plant full")
    if current.model != "none":
        raise ConfigError("--controller alos3d on a helix flies in still water here; drop the --current-* options")
    out = p["out_dir"]
    check_output_directory(out, force=p["force"], inputs=[scenario])
    T, step = _horizon(sc, p["duration"], p["dt"])
    ts, summary, poly = fly_alos3d_helix(sc, p["vehicle"], T, step, p["initial_error"])
    with output_directory(out, force=p["force"], inputs=[scenario], command="simulate"):
        write_path_following_run(
            out, ts, summary, waypoints=poly.points, figures=not p["no_figures"], series_format=p["series_format"]
        )
    _finish(sc, "alos3d", summary["plant"], summary, out, quiet=p["quiet"], as_json=p["as_json"])


def _write(out_dir, ts, summary, *, figures: bool, series_format: str, report: bool) -> None:
    """The run's files: OUT/VARIANT/{time series, summary.json, figures} and OUT/report.html."""
    from .reproduce import write_variant

    write_variant(out_dir, ts, summary, figures=figures, series_format=series_format)
    if report:
        from ..report import write_report

        write_report(out_dir)


def _finish(sc, variant, plant, summary, out_dir, *, quiet: bool, as_json: bool) -> None:
    """Print the summary (JSON or one line); exit 1 when the run did not end ok."""
    import json

    from .reproduce import _clean, _json_default

    if as_json:
        click.echo(json.dumps(_clean(summary), default=_json_default))
    elif not quiet:
        click.echo(
            f"{sc.name} / {variant} on the {plant} plant: {summary['status']}, final position error "
            f"{summary['final_position_error_m']:.4g} m, max {summary['max_position_error_m']:.4g} m "
            f"-> {out_dir / variant}"
        )
    if summary["status"] != "ok":
        if not quiet and summary.get("message"):
            click.echo(f"auvtrack: run stopped: {summary['message']}", err=True)
        raise click.exceptions.Exit(1)


def scenario_with_vehicle(scenario, builtin, vehicle, plant):
    """The scenario (file or built-in), with ``--vehicle``'s design model and water when given."""
    from ...errors import ConfigError
    from ...planning import builtin_scenario, load_scenario
    from .._vehicle import apply_vehicle

    if (scenario is None) == (builtin is None):
        raise ConfigError("give a scenario file or --builtin NAME (not both)")
    sc = builtin_scenario(builtin) if builtin else load_scenario(scenario)
    return apply_vehicle(sc, vehicle, plant, flown_families=flown_families())


def _horizon(sc, duration, dt) -> tuple[float, float]:
    import math

    from ...errors import ConfigError
    from ...simulation.memory import check_memory

    T = sc.duration_s if duration is None else duration
    if not (math.isfinite(T) and T > 0):
        raise ConfigError(f"--duration must be > 0 s, got {T}")
    step = sc.dt_s if dt is None else dt
    if not (math.isfinite(step) and 0 < step <= 1.0):
        raise ConfigError(f"--dt must be in (0, 1] s, got {step}")
    check_memory(duration=T, dt=step)  # before the planner allocates anything
    return T, step


def _reference(sc, T, step, retime):
    """Plan exactly as `auvtrack plan` does (every limit of the scenario)."""
    if retime:
        from ...planning import plan_retimed

        return plan_retimed(sc, duration=T, dt=step)[0]
    return sc.plan(duration=T, dt=step)


def _run(sc, variant, plant, T, step, e0, parameter_error, parameter_signs, seed, current=None, retime=False):
    """Plan exactly as `auvtrack plan` does (every limit of the scenario) and fly it."""
    import math

    from ...analysis.reproduction import run_section_iv
    from ...control import ParameterError

    ref = _reference(sc, T, step, retime)
    perr = ParameterError(hydro_fraction=parameter_error / 100.0, signs=parameter_signs, seed=seed)
    ts, summary = run_section_iv(
        variant,
        plant=plant,
        reference=ref,
        duration=T,
        dt=step,
        parameter_error=perr,
        initial_error_vector=e0,
        vehicle=sc.vehicle,
        environment=sc.environment,
        fin_limit_deg=None if sc.fin_limit_rad is None else math.degrees(sc.fin_limit_rad),
        with_claims=False,
        plant_current_ned_m_s=current,
    )
    summary["scenario"] = sc.name
    summary["controller_vehicle"] = sc.vehicle.name
    return ts, summary


FLIGHT_PLANTS = {"paper": "design", "design": "design", "full": "full"}
"""``--plant`` -> the plant of a vehicle flown with its own full plant (``analysis.remus_runs.EXPERIMENT_PLANTS``):
model (6) means its design model."""
SECTION_IV_PLANTS = {"paper": "paper", "design": "paper", "full": "full"}
"""``--plant`` -> the plant of the Sec. IV path (``analysis.reproduction.run_section_iv``): model (6) with the
vehicle's own (design) coefficients, or the full plant."""


def constant_current(current, plant: str):
    """The (3,) NED current of a constant ``--current-*`` (None: still water); a Gauss-Markov current is refused
    (the Sec. IV path's loops take the environment's constant current)."""
    from ...errors import ConfigError

    if current.process is not None:
        raise ConfigError(
            f"--current-model gauss-markov: the {plant} plant's closed loop here takes a constant current only; a "
            "time-varying current flies on a vehicle flown with its own full plant (--vehicle NAME --plant full)"
        )
    return None if current.is_none else np.asarray(current.mean_ned_m_s, dtype=float)


def fly_plant_vehicle(
    sc, plant_vehicle, controller, plant, T, step, e0, parameter_error, parameter_signs, seed, retime, ref=None,
    current=None,
):  # fmt: skip
    """A vehicle flown with its own full plant (``VEHICLE_FLIGHTS``): the scenario's design model plans and
    designs the law, the plant is model (6) with those coefficients (``design``) or the vehicle's own
    (``full``); ``current`` a ``presentation._current.CurrentSpec`` (None: still water)."""
    from ...errors import ConfigError

    if controller == "nmpc":  # a sampled controller: its own loop (issue #14, analysis/nmpc_remus_helix.py)
        from ...analysis.nmpc_remus_helix import fly_remus_nmpc

        if current is not None and not current.is_none:
            raise ConfigError("--controller nmpc on a helix flies in still water here; drop the --current-* options")
        return fly_remus_nmpc(sc, plant_vehicle, plant, T, step, e0, parameter_error, parameter_signs, seed, retime)
    from ...analysis.remus_runs import EXPERIMENT_PLANTS
    from ...analysis.remus_section_iv import plant_vehicle_section_iv
    from ...control import ParameterError

    if current is not None and current.process is not None and not EXPERIMENT_PLANTS[plant].grid_current:
        raise ConfigError(
            f"--current-model gauss-markov: plant {plant!r} takes a constant current only; a time-varying current "
            "needs --plant full"
        )
    ref = _reference(sc, T, step, retime) if ref is None else ref
    perr = ParameterError(hydro_fraction=parameter_error / 100.0, signs=parameter_signs, seed=seed)
    still = current is None or current.is_none
    ts, summary = plant_vehicle_section_iv(
        controller,
        plant,
        ref,
        design_vehicle=sc.vehicle,
        design_environment=sc.environment,
        plant_vehicle=plant_vehicle,
        duration=T,
        dt=step,
        initial_error_vector=e0,
        parameter_error=perr,
        current=None if still else current.grid(int(round(T / step)), step),
        current_record=None if still else current.record(),
    )
    summary["scenario"] = sc.name
    summary["controller_vehicle"] = sc.vehicle.name
    summary["message"] = _backstepping_hint(summary, controller, plant)
    return ts, summary


def _backstepping_hint(summary, controller: str, plant: str) -> str:
    """The run's message, with the fix appended when a backstepping law stopped on a vehicle flown with its own
    plant: its pitch runs away with the stern plane pinned at the limit (docs/remus.md, "Why `corrected` stops
    surge_too_low"), long before the surge falls; ``constrained`` flies the vehicle."""
    message = summary.get("message") or ""
    if summary.get("status") != "surge_too_low" or controller not in ("corrected", "printed"):
        return message
    stern = summary.get("stern_saturated_fraction", float("nan"))
    return (
        f"{message}; the surge fell at the end of a pitch runaway (stern plane at its limit in {100 * stern:.0f} % "
        "of the steps, docs/remus.md): fly this vehicle with --controller constrained"
        + ("" if plant == "full" else " --plant full")
    )


class VehicleFlight(NamedTuple):
    """How the CLI flies a vehicle with its own full plant: the runner, its controllers, the scenario of
    ``auvtrack reproduce --vehicle``."""

    fly: Any
    controllers: tuple[str, ...]
    scenario: str


def _fossen_matrix_flight() -> VehicleFlight:
    from ...analysis.remus_runs import CONTROLLERS

    return VehicleFlight(fly=fly_plant_vehicle, controllers=CONTROLLERS, scenario="remus-helix")


VEHICLE_FLIGHTS: dict[str, Any] = {"remus100": _fossen_matrix_flight}
"""Registered full plant (``auvtrack.simulation.plants``) -> its ``VehicleFlight`` (built on first use): how the
CLI flies a vehicle of it with the plant vehicle itself (design model planned and controlled, the plant the
vehicle's own).  A plant not listed (the NPS AUV II, model (6)) flies the Sec. IV path
(``analysis.reproduction.run_section_iv``)."""


def flown_families() -> tuple[str, ...]:
    """Model families whose full plant the CLI flies with the vehicle itself (the plants of ``VEHICLE_FLIGHTS``)."""
    from ...simulation.plants import get_plant

    return tuple(get_plant(name).family for name in VEHICLE_FLIGHTS)


def vehicle_flight(sc, vehicle, scenario_path=None):
    """(plant vehicle, runner) of the run: the vehicle of ``--vehicle``, else the scenario's
    ``[scenario] vehicle`` (a relative file path from the scenario's folder), and the runner
    ``VehicleFlight`` of ``VEHICLE_FLIGHTS`` for its full plant (the plant registry resolves ``full`` for the
    vehicle's family); (None, None) for the Sec. IV path."""
    from ...errors import ConfigError
    from ...simulation.plants import FULL, resolve_plant
    from ...vehicles import load_any_vehicle

    name = vehicle or getattr(sc, "plant_vehicle", "")
    if not name:
        return None, None
    if vehicle is None and scenario_path is not None and name.endswith(".toml") and not Path(name).is_absolute():
        name = str(Path(scenario_path).parent / name)
    pv = load_any_vehicle(name)
    try:
        definition, _ = resolve_plant(FULL, pv)
    except ConfigError:  # no full plant registered for its family (model (6) vehicles): the Sec. IV path
        return None, None
    flight = VEHICLE_FLIGHTS.get(definition.name)
    return (pv, flight()) if flight is not None else (None, None)


def _backstepping_variant(controller: str) -> str:
    """The backstepping law ``controller`` (the other laws fly path-following scenarios or a fossen-matrix vehicle)."""
    from ...errors import ConfigError

    if controller in ("alos3d", "nmpc", "constrained"):
        raise ConfigError(
            f"--controller {controller}: `auvtrack simulate` flies it on a path-following scenario "
            "(a [path] table, e.g. examples/remus-alos3d.toml) or, for constrained, on a fossen-matrix vehicle "
            "with --plant full (e.g. examples/remus-helix.toml); `auvtrack reproduce` runs constrained and nmpc"
        )
    return backstepping_only([controller], "simulate")[0]


def _path_following_hook(scenario) -> bool:
    """True for a path-following scenario file ([path] table: examples/remus-alos3d.toml)."""
    from ...analysis.path_following_run import is_path_following_scenario

    return bool(is_path_following_scenario(scenario))
