"""``auvtrack analyze``: closed-loop eigenvalues of the backstepping law about a trim reference.

Linearises model (6) + the law in the reference's co-moving frame (exact for a straight line or
a steady helix: the eigenvalues are the Floquet exponents, see ``auvtrack.analysis.linearize``)
about the steady closed-loop motion, for each variant, with the controller's parameter errors.
``--sweep`` repeats it over error sizes -20 % .. +20 % and 8 random-sign draws.
"""

from __future__ import annotations

import json

import click
import numpy as np

from .._options import backstepping_only, controller_option

__all__ = ["command", "analyse"]


def analyse(*, variants, reference: str, fractions, signs, seeds):
    """Rows {variant, reference, error, max_real, eigenvalues, offset_norm} (pure computation)."""
    from ...analysis.linearize import linearise
    from ...analysis.trim import steady_helix, straight_line
    from ...control import ParameterError, load_gains, pack_gains, perturb_vehicle, variant_code
    from ...models.paper import paper_params
    from ...vehicles import load_environment, load_vehicle

    v = load_vehicle(); env = load_environment()
    P = paper_params(v, env)
    G = pack_gains(load_gains())
    ref = steady_helix(P) if reference == "helix" else straight_line(P)
    cases = []
    for f in fractions:
        if signs == "random":
            cases += [(f, "random", s) for s in seeds]
        else:
            cases.append((abs(f), "minus" if f < 0 or signs == "minus" else "plus", None))
    rows = []
    for name in variants:
        for f, sg, seed in cases:
            C = paper_params(perturb_vehicle(v, ParameterError(hydro_fraction=f, signs=sg, seed=seed)), env)
            r = linearise(ref, P, C, G, variant_code(name))
            rows.append(dict(variant=name, reference=ref.name, error_fraction=f, signs=sg, seed=seed,
                             max_real=r.max_real, stable=r.stable, residual=r.residual,
                             steady_offset_norm=float(np.linalg.norm(r.offset)),
                             eigenvalues=[[float(e.real), float(e.imag)] for e in r.eigenvalues]))
    return rows


def gain_sweep_counts(*, variants, reference: str, n: int, seed: int = 0):
    """Linearised stability over n random gain sets (log-uniform 0.1x .. 10x the paper's), exact model."""
    import dataclasses

    from ...analysis.linearize import linearise
    from ...analysis.trim import steady_helix, straight_line
    from ...control import load_gains, pack_gains, variant_code
    from ...control.gains import _GAIN_KEYS
    from ...models.paper import paper_params
    from ...vehicles import load_environment, load_vehicle

    P = paper_params(load_vehicle(), load_environment())
    ref = steady_helix(P) if reference == "helix" else straight_line(P)
    base = load_gains()
    rng = np.random.default_rng(seed)
    sets = [dataclasses.replace(base, **{k: getattr(base, k) * 10 ** rng.uniform(-1, 1) for k in _GAIN_KEYS})
            for _ in range(n)]
    out = {}
    for name in variants:
        mr = [linearise(ref, P, P, pack_gains(g), variant_code(name), at_reference=True).max_real for g in sets]
        out[name] = dict(n=n, stable=int(np.sum(np.array(mr) < 0)), min_max_real=float(np.min(mr)),
                         max_max_real=float(np.max(mr)))
    return out


@click.command("analyze")
@controller_option(multiple=True)
@click.option("--reference", type=click.Choice(["helix", "line"]), default="helix", show_default=True,
              help="Consistent Sec. IV trim helix or a straight line at the same speed.")
@click.option("--parameter-error", type=float, default=10.0, show_default=True,
              help="Controller's hydrodynamic-coefficient error [%] (negative: all minus).")
@click.option("--sweep", is_flag=True, help="Sweep -20..+20 % (all one sign) and 8 random-sign draws of 10 %.")
@click.option("--gain-sweep", type=click.IntRange(min=0), default=0,
              help="Instead: N random gain sets (each gain x 10^U(-1, 1), seed 0), exact parameters; "
                   "print how many are stable per variant.")
@click.option("--json", "as_json", is_flag=True, help="Print JSON rows.")
def command(controllers, reference, parameter_error, sweep, gain_sweep, as_json):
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
    if gain_sweep:
        out = gain_sweep_counts(variants=variants, reference=reference, n=gain_sweep)
        click.echo(json.dumps(out, indent=1) if as_json else
                   "\n".join(f"{k}: {c['stable']} of {c['n']} random gain sets stable (max Re range "
                             f"{c['min_max_real']:+.4f} .. {c['max_max_real']:+.4f} 1/s)" for k, c in out.items()))
        return
    if sweep:
        rows = analyse(variants=variants, reference=reference, fractions=[-0.2, -0.1, 0.0, 0.1, 0.2],
                       signs="plus", seeds=None)
        rows += analyse(variants=variants, reference=reference, fractions=[0.1], signs="random", seeds=range(8))
    else:
        f = parameter_error / 100.0
        rows = analyse(variants=variants, reference=reference, fractions=[f], signs="plus", seeds=None)
    if as_json:
        click.echo(json.dumps(rows, indent=1))
        return
    for r in rows:
        ev = ", ".join(f"{a:+.4f}{b:+.4f}j" if abs(b) > 1e-9 else f"{a:+.4f}" for a, b in r["eigenvalues"])
        sign = "-" if r["signs"] == "minus" else "+"
        err = f"{sign}{100 * r['error_fraction']:.0f} % ({r['signs']}{'' if r['seed'] is None else ' seed ' + str(r['seed'])})"
        click.echo(f"{r['variant']:>9} {r['reference']} error {err}: max Re = {r['max_real']:+.4f} 1/s "
                   f"({'stable' if r['stable'] else 'UNSTABLE'}); steady offset |z*-ref| = {r['steady_offset_norm']:.3g}")
        click.echo(f"          eigenvalues [1/s]: {ev}")
