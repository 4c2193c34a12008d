"""Eigenvalue sweeps of the backstepping law about a trim reference (``auvtrack analyze``'s computations).

Linearises model (6) + the law in the reference's co-moving frame (``auvtrack.analysis.linearize``)
over parameter-error sizes and signs (``analyse``) or random gain sets (``gain_sweep_counts``).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..control import ParameterError, gains_record, load_gains, perturb_vehicle, variant_code
from ..control.gains import GAIN_KEYS
from ..models.paper import paper_params
from ..vehicles import load_environment, load_vehicle
from .linearize import linearise
from .trim import steady_helix, straight_line

__all__ = ["analyse", "gain_sweep_counts"]


def analyse(
    *, variants: Any, reference: str, fractions: Any, signs: str, seeds: Any, vehicle: Any = None, environment: Any = None
) -> list[dict[str, Any]]:
    """Rows {variant, reference, error, max_real, eigenvalues, offset_norm} (pure computation).

    ``vehicle``, ``environment``: a model-(6) vehicle and its water (default the paper's NPS AUV II).
    """

    v = vehicle or load_vehicle()
    env = environment or load_environment()
    P = paper_params(v, env)
    G = gains_record(load_gains())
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
            rows.append(
                dict(
                    variant=name,
                    reference=ref.name,
                    error_fraction=f,
                    signs=sg,
                    seed=seed,
                    max_real=r.max_real,
                    stable=r.stable,
                    residual=r.residual,
                    steady_offset_norm=float(np.linalg.norm(r.offset)),
                    eigenvalues=[[float(e.real), float(e.imag)] for e in r.eigenvalues],
                )
            )
    return rows


def gain_sweep_counts(
    *, variants: Any, reference: str, n: int, seed: int = 0, vehicle: Any = None, environment: Any = None
) -> dict[str, Any]:
    """Linearised stability over n random gain sets (log-uniform 0.1x .. 10x the paper's), exact model."""

    P = paper_params(vehicle or load_vehicle(), environment or load_environment())
    ref = steady_helix(P) if reference == "helix" else straight_line(P)
    base = load_gains()
    rng = np.random.default_rng(seed)
    sets = [
        dataclasses.replace(base, **{k: getattr(base, k) * 10 ** rng.uniform(-1, 1) for k in GAIN_KEYS})
        for _ in range(n)
    ]
    out = {}
    for name in variants:
        mr = [linearise(ref, P, P, gains_record(g), variant_code(name), at_reference=True).max_real for g in sets]
        out[name] = dict(
            n=n, stable=int(np.sum(np.array(mr) < 0)), min_max_real=float(np.min(mr)), max_max_real=float(np.max(mr))
        )
    return out
