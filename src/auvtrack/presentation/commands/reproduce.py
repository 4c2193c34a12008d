"""``auvtrack reproduce``: Section IV of the paper, one directory per controller variant.

Writes, for every variant ``V``: ``DIR/V/timeseries.parquet`` (or ``timeseries.csv`` with ``--format csv``;
one row per controller step, columns ``auvtrack.analysis.reproduction.TIMESERIES_COLUMNS``),
``DIR/V/summary.json`` (status, errors, saturation, the claims table and the Lyapunov check) and ``DIR/V/fig2.png`` ... ``fig7.png``;
then ``DIR/claims.md`` with the claims of all variants side by side.  A variant that fails
(diverges, surge too low) is a result, not an error: exit code 0.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import click
import numpy as np

from ...errors import ConfigError
from .._current import current_options, current_spec
from .._io import atomic_write_text
from .._options import backstepping_only, controller_option, out_dir_option, parameter_error_options, quiet_option
from .._vehicle import vehicle_option
from ..timeseries import DEFAULT_FORMAT, format_option, timeseries_csv, write_timeseries

__all__ = ["command", "timeseries_csv", "claims_markdown", "write_variant"]


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


def _clean(o):
    """Replace non-finite floats by None (strict JSON)."""
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def claims_markdown(summaries: list[dict]) -> str:
    """Markdown table: one row per claim, one measured/holds column per variant."""
    lines = ["# Section IV claims, measured", ""]
    for s in summaries:
        lines.append(
            f"- **{s['variant']}** (plant {s['plant']}, reference {s['reference']}): status "
            f"`{s['status']}`, final position error {s['final_position_error_m']:.4g} m, "
            f"max {s['max_position_error_m']:.4g} m, rudder saturated "
            f"{100 * s['rudder_saturated_fraction']:.3g} % of steps, Lyapunov bound (53)-(55) "
            f"observed: {s['lyapunov']['bound_observed']}" + (f"; stopped: {s['message']}" if s.get("message") else "")
        )
    lines += [
        "",
        "| claim | paper | " + " | ".join(s["variant"] for s in summaries) + " |",
        "|---|---|" + "---|" * len(summaries),
    ]
    for i, c in enumerate(summaries[0]["claims"]):
        cells = []
        for s in summaries:
            ci = s["claims"][i]
            cells.append(f"{ci['measured']} ({ci.get('verdict', 'holds' if ci['holds'] else 'does not hold')})")
        lines.append(f"| {c['claim']} | {c['paper']} | " + " | ".join(cells) + " |")
    lines += ["", "Rules (from `auvtrack.analysis.claims`):", ""]
    lines += [f"- {c['claim']}: {c['rule']}" for c in summaries[0]["claims"]]
    return "\n".join(lines) + "\n"


def write_variant(out: Path, ts, summary, *, figures: bool = True, series_format: str = DEFAULT_FORMAT) -> None:
    """Write one variant's directory (time series in ``series_format``, JSON, figures), every file atomically."""
    d = out / summary["variant"]
    from .._provenance import provenance

    summary.setdefault("provenance", provenance(summary))
    write_timeseries(d, ts, series_format)
    atomic_write_text(d / "summary.json", json.dumps(_clean(summary), indent=2, default=_json_default) + "\n")
    if figures:
        from ..figures import write_reproduction_figures

        write_reproduction_figures(
            ts,
            d,
            fin_limit_rad=math.radians(summary["fin_limit_deg"]),
            title=f"{summary['variant']} law, {summary['plant']} plant",
            scenario=summary.get("scenario", "paper-helix"),
        )


def _check_constrained_options(plant, names, speed, direction):
    if plant != "full":
        raise ConfigError("--controller constrained allocates to the full plant's actuators; add --plant full")
    if names != ["constrained"]:
        raise ConfigError("--controller constrained runs on its own; leave out the other --controller names")
    if not (math.isfinite(speed) and 0.0 <= speed <= 2.0 and math.isfinite(direction)):
        raise ConfigError(f"--current-speed must be in [0, 2] m/s and the direction finite, got {speed}, {direction}")


@click.command("reproduce")
@out_dir_option("Output directory (created).")
@controller_option(multiple=True, extra=("constrained",))
@click.option(
    "--plant",
    type=click.Choice(["paper", "full"]),
    default="paper",
    show_default=True,
    help="Model (6) or the vehicle's full plant (the NPS AUV II; with --vehicle remus100-mss the REMUS 100).",
)
@click.option(
    "--reference",
    "reference_mode",
    type=click.Choice(["paper", "consistent"]),
    default=None,
    help="Planner mode of the helix (56a-c) on model (6) [default: paper].  Without it, `constrained` on "
    "--plant full flies the helix planned for the full plant (its trim, plan --plant full).",
)
@vehicle_option("Default: the paper's NPS AUV II.")
@click.option("--duration", type=float, default=300.0, show_default=True, help="Run length [s].")
@click.option("--dt", type=float, default=0.01, show_default=True, help="Controller/RK4 step [s].")
@parameter_error_options
@click.option(
    "--error-signs",
    default="+",
    show_default=True,
    help="Signs of the Sec. IV initial errors: '+', '-' or 12 characters (u v w p q r x y z phi theta psi).",
)
@format_option()
@current_options(
    "with --controller constrained, or on a vehicle flown with its own full plant (there also gauss-markov); "
    "the controller is not told it."
)
@click.option("--no-figures", is_flag=True, help="Skip the PNG figures.")
@click.option("--no-report", is_flag=True, help="Skip DIR/report.html.")
@click.option("--force", is_flag=True, help="Replace what auvtrack wrote in an existing --out.")
@quiet_option()
@click.option("--json", "as_json", is_flag=True, help="Print the variants' summaries (without time series) as JSON.")
def command(
    out_dir,
    controllers,
    plant,
    reference_mode,
    vehicle,
    duration,
    dt,
    parameter_error,
    parameter_signs,
    seed,
    error_signs,
    series_format,
    no_figures,
    no_report,
    force,
    quiet,
    as_json,
    **current_kw,
):
    """Reproduce Section IV (helix, 10 % parameter errors, 30 deg fins, 300 s) for each variant.

    Writes DIR/VARIANT/{timeseries.parquet (or .csv with --format csv), summary.json, fig2.png..fig7.png},
    DIR/claims.md and
    DIR/report.html.  Exit code 0 when every variant ran and was written (a variant's divergence
    is a result, reported in claims.md); with --controller, 1 when a chosen run did not finish ok.

    \b
    With --vehicle NAME --plant full for a vehicle flown with its own full plant (remus100-mss), the
    experiment is Sec. IV's on that vehicle: its shipped helix scenario (remus-helix), the parameter errors,
    and the Sec. IV initial errors scaled to the vehicle (analysis.remus_runs.section_iv_scaled_error).

    \b
    Example:
      auvtrack reproduce --out results
      auvtrack reproduce --out results-full --plant full --controller corrected
      auvtrack reproduce --out results-remus --vehicle remus100-mss --plant full --controller pid-los
    """
    from ...control import ParameterError

    current = current_spec(current_kw)
    perr = ParameterError(hydro_fraction=parameter_error / 100.0, signs=parameter_signs, seed=seed)
    options = (parameter_error, parameter_signs, seed, error_signs)
    runs = dict(duration=duration, dt=dt, series_format=series_format)
    flags = (quiet or as_json, no_figures, no_report, force)
    routed = _by_plant_vehicle(vehicle, plant, reference_mode, current, out_dir, controllers, options, runs, flags)
    if routed is not None:
        return _finish(routed, controllers, as_json)
    variants = _variants(controllers, plant, current)
    resolved = _resolve(vehicle, plant, variants)
    from ...simulation.memory import check_memory
    from .._outdir import check_output_directory, output_directory

    check_output_directory(out_dir, force=force)
    check_memory(duration=duration, dt=dt)  # before the planner allocates anything
    from ...analysis.reproduction import initial_error, section_iv_reference

    design = {} if resolved is None else {"vehicle": resolved.design, "environment": resolved.design_environment}
    plant_reference = reference_mode is None  # constrained on the full plant: the full plant's own plan
    reference_mode = reference_mode or "paper"
    ref = section_iv_reference(reference_mode, duration=duration, dt=dt, **design)
    initial_error(error_signs)  # validate before anything is shown or written
    quiet = quiet or as_json
    run = dict(plant=plant, reference=ref, reference_mode=reference_mode, plant_reference=plant_reference)
    run.update(duration=duration, dt=dt, parameter_error=perr, error_signs=error_signs, **design)
    constant = (current.speed_m_s, current.direction_deg)
    with output_directory(out_dir, force=force, command="reproduce"):
        summaries = _run_variants(out_dir, variants, run, constant, quiet, no_figures, series_format)
        atomic_write_text(out_dir / "claims.md", claims_markdown(summaries))
        if not quiet:
            click.echo(f"claims: {out_dir / 'claims.md'}")
        if not no_report:
            from ..report import write_report

            path = write_report(out_dir)
            if not quiet:
                click.echo(f"report: {path}")
    _finish(summaries, controllers, as_json)


def _finish(summaries, controllers, as_json: bool) -> None:
    if as_json:
        click.echo(json.dumps(_clean(summaries), default=_json_default))
    if controllers and any(s["status"] != "ok" for s in summaries):
        raise click.exceptions.Exit(1)


def _by_plant_vehicle(vehicle, plant, reference_mode, current, out_dir, controllers, options, runs, flags):
    """The summaries of a vehicle flown with its own full plant (the plant registry picks it:
    ``simulate.vehicle_flight``), or None for the Sec. IV path; ``current`` a ``CurrentSpec``."""
    if vehicle is None or plant != "full":
        return None
    from .simulate import vehicle_flight

    plant_vehicle, flight = vehicle_flight(None, vehicle)
    if flight is None:
        return None
    if reference_mode is not None:
        raise ConfigError(
            f"--reference applies to the paper helix of Sec. IV; --vehicle {vehicle} --plant full flies the "
            f"shipped scenario {flight.scenario}"
        )
    runs = {**runs, "current": current}
    return _reproduce_plant_vehicle(out_dir, vehicle, plant_vehicle, flight, controllers, options, runs, *flags)


def _reproduce_plant_vehicle(
    out_dir, vehicle, plant_vehicle, flight, controllers, options, runs, quiet, no_figures, no_report, force
) -> list[dict]:
    """Sec. IV on a vehicle flown with its own full plant: each controller of ``flight`` on its scenario."""
    from ...analysis.remus_runs import section_iv_scaled_error
    from ...analysis.reproduction import initial_error
    from ...planning import builtin_scenario
    from ...simulation.memory import check_memory
    from .._outdir import check_output_directory, output_directory
    from .._vehicle import apply_vehicle
    from .simulate import flown_families

    names = list(dict.fromkeys(controllers)) or list(flight.controllers)
    unknown = [n for n in names if n not in flight.controllers]
    if unknown:
        raise ConfigError(
            f"--controller {', '.join(unknown)} is not available on --vehicle {plant_vehicle.name} --plant full; "
            f"choose from {', '.join(flight.controllers)}"
        )
    parameter_error, parameter_signs, seed, error_signs = options
    initial_error(error_signs)  # validate before anything is written
    check_output_directory(out_dir, force=force)
    check_memory(duration=runs["duration"], dt=runs["dt"])
    sc = apply_vehicle(builtin_scenario(flight.scenario), vehicle, "full", flown_families())
    ref = sc.plan(duration=runs["duration"], dt=runs["dt"])
    r0 = np.asarray(ref.state[0], dtype=float)
    e0 = section_iv_scaled_error(float(plant_vehicle.length), float(np.linalg.norm(r0[0:3])), error_signs)
    summaries = []
    with output_directory(out_dir, force=force, command="reproduce"):
        for name in names:
            ts, summary = flight.fly(
                sc, plant_vehicle, name, "full", runs["duration"], runs["dt"], e0, parameter_error, parameter_signs,
                seed, False, ref=ref, current=runs["current"],
            )  # fmt: skip
            write_variant(out_dir, ts, summary, figures=not no_figures, series_format=runs["series_format"])
            summaries.append(summary)
            if not quiet:
                click.echo(
                    f"{name}: {summary['status']}, final position error {summary['final_position_error_m']:.4g} m "
                    f"-> {out_dir / name}"
                )
        atomic_write_text(out_dir / "claims.md", claims_markdown(summaries))
        if not no_report:
            from ..report import write_report

            write_report(out_dir)
    return summaries


def _variants(controllers, plant, current) -> list[str]:
    from ...control import VARIANTS

    names = list(dict.fromkeys(controllers))
    if current.process is not None:
        raise ConfigError(
            "--current-model gauss-markov: the Sec. IV runs of the paper helix take a constant current only; a "
            "time-varying current flies on a vehicle flown with its own full plant (--vehicle NAME --plant full)"
        )
    if "constrained" in names:
        _check_constrained_options(plant, names, current.speed_m_s, current.direction_deg)
        return ["constrained"]
    if not current.is_none:
        raise ConfigError("--current-speed is implemented for --controller constrained only")
    return backstepping_only(names, "reproduce") if names else list(VARIANTS)


def _resolve(vehicle, plant, variants):
    """``--vehicle`` resolved (None without it); the constrained law runs on its own vehicle only."""
    if vehicle is None:
        return None
    if variants == ["constrained"]:
        raise ConfigError("--vehicle does not apply to --controller constrained (it flies the MSS NPS AUV II)")
    from .._vehicle import check_full_plant, resolve_vehicle

    resolved = resolve_vehicle(vehicle)
    check_full_plant(resolved, plant)
    return resolved


def _run_one(v, run, current):
    from ...analysis.reproduction import run_section_iv

    if v != "constrained":
        return run_section_iv(v, **{k: x for k, x in run.items() if k != "plant_reference"})
    from ...analysis.constrained import constrained_reproduction

    return constrained_reproduction(
        current_speed_m_s=current[0],
        current_direction_deg=current[1],
        duration=run["duration"],
        dt=run["dt"],
        reference=None if run["plant_reference"] else run["reference"],
        error_signs=run["error_signs"],
    )


def _run_variants(out_dir, variants, run, current, quiet, no_figures, series_format) -> list[dict]:
    from tqdm import tqdm

    tty = not quiet and sys.stderr.isatty()
    steps = tqdm(variants, desc="reproduce", unit="variant", disable=not tty, file=sys.stderr, leave=True)
    summaries = []
    for v in steps:
        steps.set_postfix_str(f"{v}: running {run['duration']:g} s of {run['plant']} plant (compiling on first use)")
        steps.refresh()
        ts, summary = _run_one(v, run, current)
        write_variant(out_dir, ts, summary, figures=not no_figures, series_format=series_format)
        summaries.append(summary)
        if not quiet:
            steps.write(
                f"{v}: {summary['status']}, final position error {summary['final_position_error_m']:.4g} m, "
                f"rudder saturated {100 * summary['rudder_saturated_fraction']:.3g} % -> {out_dir / v}",
                file=sys.stdout,
            )
    return summaries
