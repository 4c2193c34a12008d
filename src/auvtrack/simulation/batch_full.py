"""Batch closed-loop runs on the full NPS AUV II plant (MSS npsauv.m, shaft and fin actuators).

:func:`run_batch_full` is the batch loop of plant ``npsauv`` (registered by ``npsauv_plant.py``), so that
``simulate_batch(..., plant="full")`` runs it with the option objects of every plant: B runs on
``_kernels.batch_full`` (each run is the single-run loop of ``simulate(plant="full")``, bit-identical; one
thread: campaigns spread batches over processes), each with its own controller and its own NED current on
the grid (``simulate_batch(currents=...)``, ``auvtrack.models.currents``; the controllers are never told
the current).  Laws: ``ConstrainedController`` (loop kind ``constrained``: the law commands the actuators
itself) or any controller of ``control.laws`` (kind ``law``: ``corrected``, ``printed``, ``pid-los``; fins
saturated and rate limited by the loop, shaft speed from the propeller model).

:func:`simulate_batch_full` is the session-3 entry point with flat keywords, kept for its callers; it
calls ``simulate_batch``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.npsauv import VARIANTS, NpsAuvModel
from ..models.paper import paper_params_array
from ..records import record_array
from ..vehicles import Environment, Vehicle
from ._common import DEFAULT_DIVERGENCE_M, DEFAULT_MIN_SURGE_M_S, controller_kernel_arguments
from .batch import BatchResult
from .full import applied_paper_inputs, full_initial_state
from .memory import check_memory
from .options import Actuators, Guards, Output, Plant
from .plants import BatchSetup, loop_kind_of

__all__ = ["simulate_batch_full", "run_batch_full", "batch_currents", "constrained_records"]


def batch_currents(currents: Any, B: int, n: int, environment: Environment) -> np.ndarray:
    """(B, C, 3) contiguous NED grid currents: None -> the environment's constant current for every
    run; (B, 3) -> one constant current per run; (B, n+1, 3) -> one grid current per run."""
    if currents is None:
        return np.ascontiguousarray(np.tile(np.asarray(environment.current_ned_m_s, float), (B, 1, 1)))
    c = np.asarray(currents, dtype=np.float64)
    if c.shape == (B, 3):
        c = c[:, None, :]
    if c.ndim != 3 or c.shape[0] != B or c.shape[2] != 3 or c.shape[1] not in (1, n + 1):
        raise ConfigError(
            f"currents must be (B, 3) or (B, n_steps + 1, 3) = ({B}, {n + 1}, 3) NED [m/s], got {c.shape}"
        )
    if not np.all(np.isfinite(c)):
        raise ConfigError("currents must be finite NED velocities [m/s]")
    return np.ascontiguousarray(c)


def _one_plant(b: BatchSetup) -> tuple[Any, Any, Any]:
    """(vehicle, environment, currents) of a batch: one plant vehicle and one water for all runs; runs whose
    environments differ only in their current get those currents (B, 3) when ``currents`` is None."""
    vehicle, environment = b.vehicles[0], b.environments[0]
    if any(v is not vehicle for v in b.vehicles):
        raise ConfigError(f"plant {b.plant.name!r}: one plant vehicle for all runs of a batch (give vehicles=VEHICLE)")
    currents = b.currents
    if any(e is not environment for e in b.environments):
        if any(
            (e.density_kg_m3, e.gravity_m_s2) != (environment.density_kg_m3, environment.gravity_m_s2)
            for e in b.environments
        ):
            raise ConfigError(
                f"plant {b.plant.name!r}: the runs of a batch share one water (density, gravity); "
                "they may differ in their currents"
            )
        if currents is None:
            currents = np.array([np.asarray(e.current_ned_m_s, float) for e in b.environments])
    return vehicle, environment, currents


def run_batch_full(b: BatchSetup) -> dict[str, Any]:
    """The batch loop of the full NPS AUV II (``_kernels.batch_full``): stored rows (12 rigid-body states),
    the applied [T, delta_r, delta_s, delta_b], the law's demands, per-run stats and the largest commands."""
    vehicle, environment, currents = _one_plant(b)
    P = NpsAuvModel(vehicle, environment, b.variant or VARIANTS[0]).params
    B, n, save_every = b.X0.shape[0], b.n, b.save_every
    X0 = np.ascontiguousarray([full_initial_state(x, P) for x in b.X0])
    check_memory(duration=n * b.dt, dt=b.dt, channels=52, runs=B, decimate=save_every)
    cur = batch_currents(currents, B, n, environment)
    g = b.guards
    prop_floor = -math.inf if b.actuators.prop_floor is None else float(b.actuators.prop_floor)
    outs, fin_limit = _run_kernels(
        b, X0, P, cur, prop_floor, (float(g.pitch_limit_rad), float(g.min_surge_m_s), float(g.divergence_m))
    )
    ox, oui, oc, ost, status, last, omax = outs
    M = ox.shape[1]
    U = np.full((B, M, 4), np.nan)
    for k in range(B):
        keep = np.isfinite(ox[k, :, 0])
        U[k, keep] = applied_paper_inputs(ox[k, keep], P)
    return dict(
        x=ox[:, :, :12],
        u=U,
        u_cmd=oc,
        lyapunov=np.full(ox.shape[:2], np.nan),
        stats=ost,
        status=status,
        last=last,
        extra_stats=dict(max_abs_shaft_cmd_rpm=omax[:, 0].copy(), max_abs_fin_cmd_deg=np.degrees(omax[:, 1])),
        metadata=dict(vehicle=vehicle.name, environment=environment.name, fin_limit_rad=float(fin_limit)),
    )


def _shared_propeller(controllers: Sequence[Any]) -> Any:
    """The first of the batch's ``constrained`` controllers, after checking that every one allocates to the
    same plant propeller and actuator ranges (the batch kernels take one propeller record)."""
    c0 = controllers[0]
    if any(c.propeller != c0.propeller for c in controllers):
        raise ConfigError("constrained controllers of one batch must share the plant's propeller and actuator ranges")
    return c0


def constrained_records(controllers: Sequence[Any]) -> tuple[np.ndarray, np.ndarray]:
    """(B,) records of each ``constrained`` controller's model (6) and of its own gains: the gains of the runs
    of a campaign differ (``turn_rate_per_speed`` comes from each run's perturbed design model)."""
    from ..control.constrained_kernel import ConstrainedGains

    return paper_params_array([c.model for c in controllers]), record_array(
        ConstrainedGains, [c.gains for c in controllers]
    )


def _run_kernels(
    b: BatchSetup, X0: np.ndarray, P: Any, cur: np.ndarray, prop_floor: float, limits: tuple[float, float, float]
) -> tuple[tuple[np.ndarray, ...], float]:
    """Allocate the outputs and run the batch kernel of the controllers' loop kind; returns (outputs, fin limit)."""
    from ._kernels.batch_full import batch_full_constrained, batch_full_law
    from ._kernels.loop import N_RUN_STATS

    controllers = b.controllers
    B, n, save_every, dt = X0.shape[0], b.n, b.save_every, float(b.dt)
    M = n // save_every + 1
    outs = (
        np.full((B, M, 17), np.nan),
        np.full((B, M, 5), np.nan),
        np.full((B, M, 4), np.nan),
        np.zeros((B, N_RUN_STATS)),
        np.zeros(B, np.int64),
        np.zeros(B, np.int64),
        np.zeros((B, 2)),
    )
    kinds = {loop_kind_of(c) for c in controllers}
    if len(kinds) != 1:
        raise ConfigError("all controllers of one batch must use the same law")
    kind = kinds.pop()
    R, Rd, ridx = b.R, b.Rd, b.ridx
    if kind == "constrained":
        if b.actuators.given:
            raise ConfigError(
                f"the constrained law commands the actuators itself; Actuators({', '.join(b.actuators.given)}) "
                "does not apply (leave actuators=None; its limits are the plant vehicle's)"
            )
        c0 = _shared_propeller(controllers)
        md, G = constrained_records(controllers)
        batch_full_constrained(X0, R, Rd, ridx, P, md, c0.propeller, G, dt, n, *limits, save_every, cur, *outs)
        return outs, float(c0.fin_limit_rad)
    if kind != "law":
        raise ConfigError(
            f"plant {b.plant.name!r} has no {kind!r} batch loop; it batches the kinds 'law', 'constrained'"
        )
    args = [controller_kernel_arguments(c) for c in controllers]
    laws = {type(a[2]) for a in args}
    variants = {a[3] for a in args}
    if len(variants) != 1 or len(laws) != 1:
        raise ConfigError("all controllers of one batch must use the same law and variant")
    CS = np.ascontiguousarray([a[0] for a in args], dtype=np.float64)
    C = paper_params_array([a[1] for a in args])
    G = record_array(laws.pop(), [a[2] for a in args])
    batch_full_law(
        CS, X0, R, Rd, ridx, P, C, G, int(variants.pop()), dt, n, float(b.fin_limit), float(b.fin_rate), *limits,
        float(prop_floor), save_every, cur, *outs,
    )  # fmt: skip
    return outs, float(b.fin_limit)


def simulate_batch_full(
    initial_states: Any,
    *,
    controllers: Sequence[Any],
    references: Sequence[Any],
    duration: float,
    dt: float = 0.01,
    reference_index: Any = None,
    vehicle: Vehicle | None = None,
    environment: Environment | None = None,
    currents: Any = None,
    save_every: int = 1,
    fin_limit_rad: float | None = None,
    fin_rate_limit_rad_s: float | None = None,
    prop_floor: float = -math.inf,
    plant_variant: str = "mss",
    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
    min_surge_m_s: float = DEFAULT_MIN_SURGE_M_S,
    divergence_m: float = DEFAULT_DIVERGENCE_M,
) -> BatchResult:
    """B closed-loop runs of the full plant ``vehicle`` (default ``nps-auv-ii-mss``):
    ``simulate_batch(plant=Plant(name="npsauv", variant=plant_variant), ...)`` with the session-3 flat keywords.

    initial_states : (B, 12) rigid-body states (actuators start as ``full_initial_state``).
    controllers : B controllers of one law (all ``ConstrainedController`` or all of one law and variant).
    currents : see :func:`batch_currents` (the environment's own current is then not used).
    fin_limit_rad, fin_rate_limit_rad_s, prop_floor : the loop's limits for laws that do not command
        the actuators themselves (default: the plant vehicle's fins, no shaft floor); not used by
        ``constrained`` controllers.

    Returns a ``BatchResult`` whose ``x`` holds the 12 rigid-body states, ``u`` the applied
    [T, delta_r, delta_s, delta_b], ``u_cmd`` the law's unlimited demands; ``stats`` adds per-run
    ``max_abs_shaft_cmd_rpm`` and ``max_abs_fin_cmd_deg`` (B,) (largest commands sent to the plant).
    """
    from .batch import simulate_batch

    actuators = None
    if not controllers or loop_kind_of(controllers[0]) != "constrained":
        floor = None if prop_floor == -math.inf else prop_floor
        actuators = Actuators(fin_limit_rad=fin_limit_rad, fin_rate_limit_rad_s=fin_rate_limit_rad_s, prop_floor=floor)
    if not isinstance(save_every, int) or isinstance(save_every, bool) or save_every < 1:
        raise ConfigError(f"save_every must be an integer >= 1, got {save_every!r}")
    return simulate_batch(
        initial_states, controllers=controllers, references=references, reference_index=reference_index,
        duration=duration, dt=dt, plant=Plant(name="npsauv", variant=plant_variant), vehicles=vehicle,
        environments=environment, actuators=actuators,
        guards=Guards(pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s, divergence_m=divergence_m),
        output=Output(save_every=save_every, raise_on_failure=False), currents=currents,
    )  # fmt: skip
