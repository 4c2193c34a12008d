"""``auvtrack simulate``: plan a scenario and track it with the backstepping controller."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from .._options import backstepping_only, controller_option, quiet_option
from ..timeseries import format_option

__all__ = ["command"]


@click.command("simulate")
@click.argument("scenario", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--builtin", default=None, help="A built-in scenario instead of a file (e.g. paper-helix).")
@click.option(
    "--out",
    "out_dir",
    required=True,
    type=click.Path(file_okay=False, path_type=Path),
    help="Output directory (created); the run goes to OUT/CONTROLLER/.",
)
@controller_option(multiple=False, default="corrected")
@click.option(
    "--plant",
    type=click.Choice(["paper", "full"]),
    default="paper",
    show_default=True,
    help="Model (6) or the full NPS AUV II model.",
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
@click.option(
    "--parameter-error",
    type=float,
    default=10.0,
    show_default=True,
    help="Controller's hydrodynamic-coefficient error [%].",
)
@click.option("--parameter-signs", type=click.Choice(["plus", "minus", "random"]), default="plus", show_default=True)
@click.option("--seed", type=click.IntRange(min=0), default=None, help="Seed of random parameter-error signs.")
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
    """
    import json
    import math

    from ...analysis.reproduction import SECTION_IV_INITIAL_ERROR, run_section_iv
    from ...control import ParameterError
    from ...errors import ConfigError
    from ...planning import builtin_scenario, load_scenario, plan_retimed
    from .._outdir import check_output_directory, output_directory
    from .reproduce import _clean, _json_default, write_variant

    variant = backstepping_only([controller], "simulate")[0]
    if (scenario is None) == (builtin is None):
        raise ConfigError("give a scenario file or --builtin NAME (not both)")
    sc = builtin_scenario(builtin) if builtin else load_scenario(scenario)
    check_output_directory(out_dir, force=force, inputs=[scenario])
    T = sc.duration_s if duration is None else duration
    if not (math.isfinite(T) and T > 0):
        raise ConfigError(f"--duration must be > 0 s, got {T}")
    step = sc.dt_s if dt is None else dt
    if not (math.isfinite(step) and 0 < step <= 1.0):
        raise ConfigError(f"--dt must be in (0, 1] s, got {step}")
    from ...simulation.memory import check_memory

    check_memory(duration=T, dt=step)  # before the planner allocates anything
    # exactly as `auvtrack plan` does: every limit of the scenario
    ref = plan_retimed(sc, duration=T, dt=step)[0] if retime else sc.plan(duration=T, dt=step)
    perr = ParameterError(hydro_fraction=parameter_error / 100.0, signs=parameter_signs, seed=seed)
    e0 = SECTION_IV_INITIAL_ERROR if initial_error == "section-iv" else np.zeros(12)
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
    )
    summary["scenario"] = sc.name
    with output_directory(out_dir, force=force, inputs=[scenario], command="simulate"):
        write_variant(out_dir, ts, summary, figures=not no_figures, series_format=series_format)
        if not no_report:
            from ..report import write_report

            write_report(out_dir)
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
