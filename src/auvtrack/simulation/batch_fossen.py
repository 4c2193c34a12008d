"""Batch closed-loop runs on the REMUS 100 plant (family ``fossen-matrix``, MSS ``remus100.m``).

:func:`run_batch_fossen` is the batch loop of plant ``remus100`` (registered by ``remus_plant.py``), so that
``simulate_batch(..., plant="full", vehicles=<REMUS vehicle>, currents=...)`` runs it with the option
objects of every plant: B runs on ``_kernels.batch_fossen``, each the single-run loop of
``simulate(plant="full", vehicle=<REMUS>)`` (bit-identical), each with its own controller and its own
NED current on the grid (the controllers are never told the current).  Laws: ``ConstrainedController``
(loop kind ``constrained``) or any controller of ``control.laws`` (kind ``law``: ``corrected``,
``printed``, ``pid-los``; its model-(6) demand mapped to REMUS commands and limited by the loop).

The result's ``u`` and ``u_cmd`` are the REMUS commands ``[delta_r, delta_s, n_rpm]`` sent to the plant
and before the loop's limits (``REMUS_INPUT_LABELS``); ``extra_stats`` has per-run
``max_abs_shaft_cmd_rpm``, ``max_abs_fin_cmd_deg`` and ``shaft_saturated_fraction``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..models.paper import paper_params_array
from ..records import record_array
from .batch_full import _one_plant, _shared_propeller, batch_currents, constrained_records
from .memory import check_memory
from .plants import BatchSetup, loop_kind_of

__all__ = ["run_batch_fossen"]


def _limits(b: BatchSetup, vehicle: Any) -> Any:
    """The loop's actuator ranges and rates, as the single-run REMUS loop takes them (``remus_plant``)."""
    from ..control.remus_allocation import remus_limits

    fr = b.actuators.fin_rate_limit_rad_s
    return remus_limits(
        vehicle,
        fin_rate_limit_rad_s=None if fr is None else (math.inf if fr == 0.0 else fr),
        shaft_rate_limit_rpm_s=b.actuators.shaft_rate_limit_rpm_s,
    )


def _outputs(B: int, M: int) -> tuple[np.ndarray, ...]:
    from ._kernels.loop_fossen import N_FOSSEN_STATS

    return (
        np.full((B, M, 12), np.nan),
        np.full((B, M, 3), np.nan),
        np.full((B, M, 3), np.nan),
        np.full((B, M), np.nan),
        np.zeros((B, N_FOSSEN_STATS)),
        np.zeros(B, np.int64),
        np.zeros(B, np.int64),
        np.zeros((B, 2)),
    )


def run_batch_fossen(b: BatchSetup) -> dict[str, Any]:
    """The batch loop of the REMUS plant: stored rows (12 states), the commands sent and demanded
    ``[delta_r, delta_s, n_rpm]``, V3 (laws that have one), per-run stats and the largest commands."""
    from ._kernels import batch_fossen as kb

    vehicle, environment, currents = _one_plant(b)
    P = b.plant.params(vehicle, environment, b.variant)
    lim = _limits(b, vehicle)
    B, n, save_every, dt = b.X0.shape[0], b.n, b.save_every, float(b.dt)
    M = n // save_every + 1
    check_memory(duration=n * dt, dt=dt, channels=40, runs=B, decimate=save_every)
    cur = batch_currents(currents, B, n, environment)
    cur = np.ascontiguousarray(np.broadcast_to(cur, (B, n + 1, 3)))
    g = b.guards
    guards = (float(g.pitch_limit_rad), float(g.min_surge_m_s), float(g.divergence_m))
    X0 = np.ascontiguousarray(b.X0)
    outs = _outputs(B, M)
    kind = _one_kind(b.controllers)
    if kind == "constrained":
        if b.actuators.fin_limit_rad is not None or b.actuators.prop_floor is not None:
            raise ConfigError("the constrained law commands the actuators itself; give only rate limits")
        c0 = _shared_propeller(b.controllers)
        md, G = constrained_records(b.controllers)
        n_init = np.array([c.initial_state(x).n_prev for c, x in zip(b.controllers, X0)], dtype=np.float64)
        kb.batch_fossen_constrained(
            X0, b.R, b.Rd, b.ridx, P, lim, md, c0.propeller, G, n_init, dt, n, *guards, save_every, cur, *outs
        )
    else:
        _run_law(b, X0, P, lim, cur, guards, outs)
    ox, oui, oc, ov3, ost, status, last, omax = outs
    steps = np.maximum(last, 1).astype(float)
    return dict(
        x=ox,
        u=oui,
        u_cmd=oc,
        lyapunov=ov3,
        stats=ost,
        status=status,
        last=last,
        extra_stats=dict(
            max_abs_shaft_cmd_rpm=omax[:, 0].copy(),
            max_abs_fin_cmd_deg=np.degrees(omax[:, 1]),
            shaft_saturated_fraction=ost[:, 3] / steps,
        ),
        metadata=dict(
            vehicle=vehicle.name,
            plant_family=b.plant.family,
            fin_limit_rad=float(lim.max_fin_rad),
            shaft_limit_rpm=float(lim.max_rpm),
            shaft_rate_limit_rpm_s=float(lim.shaft_rate_rpm_s),
        ),
    )


def _one_kind(controllers: list[Any]) -> str:
    kinds = {loop_kind_of(c) for c in controllers}
    if len(kinds) != 1:
        raise ConfigError("all controllers of one batch must use the same law")
    kind = kinds.pop()
    if kind not in ("law", "constrained"):
        raise ConfigError(f"plant 'remus100' has no {kind!r} batch loop; it batches the kinds 'law', 'constrained'")
    return kind


def _run_law(
    b: BatchSetup, X0: np.ndarray, P: Any, lim: Any, cur: np.ndarray, guards: tuple[float, ...], outs: tuple
) -> None:
    """Run the ``law`` batch kernel (the laws of ``control.laws``), the shaft starting as the single-run loop's."""
    from ..control.remus_allocation import remus_rpm_for_thrust
    from ._common import controller_kernel_arguments
    from ._kernels import batch_fossen as kb

    args = [controller_kernel_arguments(c) for c in b.controllers]
    laws = {type(a[2]) for a in args}
    variants = {a[3] for a in args}
    if len(variants) != 1 or len(laws) != 1:
        raise ConfigError("all controllers of one batch must use the same law and variant")
    n0 = np.array(
        [
            np.clip(
                remus_rpm_for_thrust(-a[1].r2_Xuu * x[0] ** 2, float(np.linalg.norm(x[:3])), P),
                -lim.max_rpm,
                lim.max_rpm,
            )
            for a, x in zip(args, X0)
        ],
        dtype=np.float64,
    )
    CS = np.ascontiguousarray([a[0] for a in args], dtype=np.float64)
    C = paper_params_array([a[1] for a in args])
    G = record_array(laws.pop(), [a[2] for a in args])
    law: Any = kb.batch_fossen_law  # a numba dispatcher: mypy cannot see the compiled signature
    law(
        CS, X0, b.R, b.Rd, b.ridx, P, lim, C, G, int(variants.pop()), float(b.dt), b.n, *guards, n0, b.save_every,
        cur, *outs,
    )  # fmt: skip
