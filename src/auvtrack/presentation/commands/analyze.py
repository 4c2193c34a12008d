"""``auvtrack analyze``: closed-loop eigenvalues of the backstepping law about a trim reference.

Linearises model (6) + the law in the reference's co-moving frame (exact for a straight line or
a steady helix: the eigenvalues are the Floquet exponents, see ``auvtrack.analysis.linearize``)
about the steady closed-loop motion, for each variant, with the controller's parameter errors.
``--sweep`` repeats it over error sizes -20 % .. +20 % and 8 random-sign draws.
"""

from __future__ import annotations

import json

import click

from ...analysis.sweeps import analyse, gain_sweep_counts
from .._options import backstepping_only, controller_option
from .._vehicle import resolve_vehicle, vehicle_option

__all__ = ["command", "analyse", "gain_sweep_counts"]  # the computations live in analysis.sweeps


@click.command("analyze")
@controller_option(multiple=True)
@click.option(
    "--reference",
    type=click.Choice(["helix", "line"]),
    default="helix",
    show_default=True,
    help="Consistent Sec. IV trim helix or a straight line at the same speed.",
)
@click.option(
    "--parameter-error",
    type=float,
    default=10.0,
    show_default=True,
    help="Controller's hydrodynamic-coefficient error [%] (negative: all minus).",
)
@click.option("--sweep", is_flag=True, help="Sweep -20..+20 % (all one sign) and 8 random-sign draws of 10 %.")
@click.option(
    "--gain-sweep",
    type=click.IntRange(min=0),
    default=0,
    help="Instead: N random gain sets (each gain x 10^U(-1, 1), seed 0), exact parameters; "
    "print how many are stable per variant.",
)
@vehicle_option("Default: the paper's NPS AUV II.")
@click.option("--json", "as_json", is_flag=True, help="Print JSON rows.")
def command(controllers, reference, parameter_error, sweep, gain_sweep, vehicle, as_json):
    """Print the linearised closed-loop eigenvalues of each variant.

    Linearisation about the steady motion (trim helix of Sec. IV or a straight line), in the
    reference's co-moving frame, where the eigenvalues are the exact Floquet exponents.

    \b
    Example:
      auvtrack analyze
      auvtrack analyze --reference line --sweep --json
    """
    from ...control import VARIANTS

    variants = backstepping_only(controllers, "analyze") if controllers else list(VARIANTS)
    design = {}
    if vehicle is not None:
        resolved = resolve_vehicle(vehicle)
        design = {"vehicle": resolved.design, "environment": resolved.design_environment}
    if gain_sweep:
        out = gain_sweep_counts(variants=variants, reference=reference, n=gain_sweep, **design)
        click.echo(
            json.dumps(out, indent=1)
            if as_json
            else "\n".join(
                f"{k}: {c['stable']} of {c['n']} random gain sets stable (max Re range "
                f"{c['min_max_real']:+.4f} .. {c['max_max_real']:+.4f} 1/s)"
                for k, c in out.items()
            )
        )
        return
    if sweep:
        rows = analyse(
            variants=variants,
            reference=reference,
            fractions=[-0.2, -0.1, 0.0, 0.1, 0.2],
            signs="plus",
            seeds=None,
            **design,
        )
        rows += analyse(
            variants=variants, reference=reference, fractions=[0.1], signs="random", seeds=range(8), **design
        )
    else:
        f = parameter_error / 100.0
        rows = analyse(variants=variants, reference=reference, fractions=[f], signs="plus", seeds=None, **design)
    if as_json:
        click.echo(json.dumps(rows, indent=1))
        return
    for r in rows:
        ev = ", ".join(f"{a:+.4f}{b:+.4f}j" if abs(b) > 1e-9 else f"{a:+.4f}" for a, b in r["eigenvalues"])
        sign = "-" if r["signs"] == "minus" else "+"
        err = f"{sign}{100 * r['error_fraction']:.0f} % ({r['signs']}{'' if r['seed'] is None else ' seed ' + str(r['seed'])})"
        click.echo(
            f"{r['variant']:>9} {r['reference']} error {err}: max Re = {r['max_real']:+.4f} 1/s "
            f"({'stable' if r['stable'] else 'UNSTABLE'}); steady offset |z*-ref| = {r['steady_offset_norm']:.3g}"
        )
        click.echo(f"          eigenvalues [1/s]: {ev}")
