"""``auvtrack design-model``: fit model (6) to a vehicle's full plant and write it as a vehicle file."""

from __future__ import annotations

import json

import click

__all__ = ["command", "format_report"]


def format_report(report: dict) -> str:
    """Text summary of ``DesignFit.report``: per equation and per DOF held-back residuals, the coefficients."""
    lines = [
        f"design model of {report['plant']} (family {report['family']}), "
        f"{report['n_fit']} samples fitted, {report['n_holdout']} held back, seed {report['seed']}",
        f"surge input: {report['thrust_input']}",
        "",
        "equation  dof    rms residual         relative  coefficients",
    ]
    for eq, e in report["equations"].items():
        coefs = ", ".join(f"{k} = {v:.5g}" for k, v in {**e["added_mass"], **e["coefficients"]}.items())
        rms = f"{e['rms_residual']:.4g} {e['unit']}"
        lines.append(f"({eq})      {e['dof']:<6} {rms:<20} {e['relative_residual']:<9.3g} {coefs}")
        if e["not_excited"]:
            lines.append(f"          not excited by this plant (set to 0): {', '.join(e['not_excited'])}")
    lines += ["", "dof  rms error of nu_dot   rms of the plant's   relative"]
    for dof, a in report["accelerations"].items():
        lines.append(f"{dof:<4} {a['rms_error']:<20.4g} {a['rms_plant']:<20.4g} {a['relative']:.3g}")
    return "\n".join(lines)


@click.command("design-model")
@click.option(
    "--vehicle",
    required=True,
    metavar="NAME|PATH",
    help="The plant's vehicle (family npsauv or fossen-matrix; paper6 fits model (6) to itself).",
)
@click.option("--out", type=click.Path(dir_okay=False), default=None, help="Vehicle TOML file to write.")
@click.option("--name", default=None, help="Name of the written vehicle [default: <vehicle>-design].")
@click.option("--samples", type=click.IntRange(min=100), default=4000, show_default=True, help="Samples drawn.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the sampling.")
@click.option(
    "--variant",
    type=click.Choice(["mss", "corrected"]),
    default="mss",
    show_default=True,
    help="NPS AUV II plant only: npsauv.m signs, or Newton-Euler heave/pitch signs.",
)
@click.option("--json", "as_json", is_flag=True, help="Print the fit report as JSON.")
@click.option("--force", is_flag=True, help="Replace an existing --out file.")
def command(vehicle, out, name, samples, seed, variant, as_json, force):
    """Fit model (6) to VEHICLE's full plant over its operating envelope; print the fit report.

    Least squares per equation (6a)-(6f) on the plant's generalized forces; added masses from the
    plant's mass matrix; residuals on held-back samples (docs/vehicles.md).

    \b
    Example:
      auvtrack design-model --vehicle remus100-mss --out remus100-design.toml
      auvtrack design-model --vehicle nps-auv-ii-mss --json
    """
    from ...analysis.design_model import DesignEnvelope, fit_design_model, write_design_vehicle
    from ...vehicles import load_any_vehicle
    from .._outdir import check_output_file

    if out is not None:
        check_output_file(out, force=force)
    plant = load_any_vehicle(vehicle)
    fit = fit_design_model(plant, envelope=DesignEnvelope(n_samples=samples), seed=seed, variant=variant)
    if out is not None:
        write_design_vehicle(fit, out, name=name)
    if as_json:
        click.echo(json.dumps(dict(fit.report, out=out), indent=2))
    else:
        click.echo(format_report(dict(fit.report)))
        if out is not None:
            click.echo(f"\nauvtrack design-model: wrote {out}")
