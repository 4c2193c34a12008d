"""The registries of ``auvtrack.simulation.simulate()``: plants and closed-loop kinds (issue #11 item 3).

A **plant** is registered once with ``register_plant()``: its name, model family, default vehicle,
variants, how its kernel parameters and initial state are built, its open loop and one function per
closed-loop kind it supports (and, optionally, a batch loop).  ``simulate()`` looks the plant up by
name and the loop by the controller's ``loop_kind``; there is no list of plants or controllers
anywhere else.  Built-in plants (registered by ``simulation/paper_plant.py`` and
``simulation/npsauv_plant.py``, imported by ``simulation/simulate.py``):

* ``"paper"``: model (6) of the paper (12 states), family ``paper6``;
* ``"npsauv"``: the full NPS AUV II, MSS npsauv.m (17 states), family ``npsauv``, variants
  ``"mss"`` and ``"corrected"``, with a batch loop (``simulation/batch_full.py``);
* ``"remus100"``: the REMUS 100, MSS remus100.m in Fossen's matrix form (12 states, inputs
  ``[delta_r, delta_s, n_rpm]``), family ``fossen-matrix`` (``simulation/remus_plant.py``).

``"full"`` is not a plant but an alias: the full plant registered for the vehicle's model family
(``vehicle.family``; a vehicle that names no family, and the default ``vehicle=None``, is ``npsauv``).
A new plant is its functions plus one ``register_plant(...)`` call, in a module imported by
``simulation/simulate.py``; a plant whose vehicles are not ``Vehicle`` objects (the REMUS 100) registers
how to load its default vehicle, its default water and its fin limits (``load_vehicle``,
``default_environment``, ``fin_limits``).

A **closed-loop kind** is how a controller is composed with a plant.  A controller names its kind in
``loop_kind``:

* ``"law"``: a control law compiled into the RK4 loop (``kernel_arguments()``; backstepping, PID/LOS);
* ``"constrained"``: the law commands the plant's actuators itself (``ConstrainedController``);
* ``"sampled"``: a Python-level controller sampled every ``h`` seconds (``NmpcController``).

>>> sorted(LOOP_KINDS)
['constrained', 'law', 'sampled']
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..vehicles.registry import DEFAULT_FULL_FAMILY
from ..vehicles.registry import default_vehicle as _family_default_vehicle
from .options import ACTUATOR_FIELDS, Actuators, Guards, Plant
from .result import Status

__all__ = [
    "FULL",
    "BatchSetup",
    "LOOP_KINDS",
    "PlantDefinition",
    "RunSetup",
    "LoopRun",
    "register_plant",
    "register_loop_kind",
    "registered_plants",
    "get_plant",
    "resolve_plant",
    "loop_kind_of",
]

FULL = "full"
"""Alias resolved to the full plant of the vehicle's model family."""
_DEFAULT_FAMILY = DEFAULT_FULL_FAMILY
"""Family of a vehicle that names none and of ``vehicle=None`` for ``"full"`` (``vehicles.registry``)."""

LOOP_KINDS: dict[str, str] = {
    "law": "control law compiled into the RK4 loop (kernel_arguments(); backstepping, PID/LOS)",
    "constrained": "law that commands the plant's actuators itself (ConstrainedController)",
    "sampled": "Python-level controller sampled every h seconds (start()/control(); NMPC)",
}
"""Closed-loop kinds: name -> what it composes."""


@dataclass(frozen=True, kw_only=True)
class RunSetup:
    """Everything a loop function needs, resolved and validated by ``simulate()``."""

    plant: PlantDefinition
    variant: str | None
    vehicle: Any
    environment: Any
    params: Any
    x0: np.ndarray
    t: np.ndarray
    n: int
    dt: float
    duration: float
    fin_limit: float
    fin_rate: float
    actuators: Actuators
    guards: Guards
    backend: str
    current: np.ndarray | None = None  # (n+1, 3) NED grid current; None: the environment's constant current


@dataclass(frozen=True, kw_only=True)
class BatchSetup:
    """Everything a batch loop needs, resolved and validated by ``simulate_batch()``.

    ``X0`` (B, 12) rigid-body states; ``R``, ``Rd`` (R, n+1, 12) sampled references, ``ridx`` (B,) the
    reference of each run; ``vehicles``, ``environments`` one per run; ``currents`` None (each run's
    environment current) or (B, 3) / (B, n+1, 3) NED [m/s] (plants with grid currents only)."""

    plant: PlantDefinition
    variant: str | None
    X0: np.ndarray
    controllers: list[Any]
    vehicles: list[Any]
    environments: list[Any]
    R: np.ndarray
    Rd: np.ndarray
    ridx: np.ndarray
    t: np.ndarray
    n: int
    dt: float
    fin_limit: float
    fin_rate: float
    actuators: Actuators
    guards: Guards
    save_every: int
    currents: Any = None


@dataclass(kw_only=True)
class LoopRun:
    """What a loop function returns: the filled arrays (n+1 rows; rows after ``last`` are not kept)."""

    status: Status
    last: int
    x: np.ndarray
    u: np.ndarray | None = None  # None: the plant's ``applied_inputs(x, params)``
    u_cmd: np.ndarray | None = None
    lyapunov: np.ndarray | None = None
    reference: np.ndarray | None = None
    message: str | None = None  # None: the closed-loop status message of ``_common``
    stats: dict[str, Any] = field(default_factory=dict)
    metadata: dict[str, Any] = field(default_factory=dict)


LoopFn = Callable[[RunSetup, Any, Any], LoopRun]
"""loop(setup, controller, reference) -> LoopRun."""
OpenLoopFn = Callable[[RunSetup, Any], LoopRun]
"""open_loop(setup, inputs) -> LoopRun."""


@dataclass(frozen=True, kw_only=True)
class PlantDefinition:
    """One registered plant (see ``register_plant()`` for the fields)."""

    name: str
    family: str
    description: str
    default_vehicle: str
    variants: tuple[str, ...]
    state_labels: tuple[str, ...]
    params: Callable[[Any, Any, str | None], Any]
    initial_state: Callable[[Any, bool, Guards, Any], np.ndarray]
    open_loop: OpenLoopFn | None
    loops: Mapping[str, LoopFn]
    applied_inputs: Callable[[np.ndarray, Any], np.ndarray] | None = None
    message_note: Callable[[Mapping[str, Any]], str] | None = None
    batch: Callable[[BatchSetup], dict[str, Any]] | None = None
    full: bool = False
    input_labels: tuple[str, ...] | None = None
    load_vehicle: Callable[[str], Any] | None = None
    default_environment: Callable[[Any], Any] | None = None
    fin_limits: Callable[[Actuators, Any], tuple[float, float]] | None = None
    actuator_fields: tuple[str, ...] = ACTUATOR_FIELDS[:3]

    def check_actuators(self, actuators: Actuators) -> None:
        """``ConfigError`` when ``actuators`` sets a field this plant does not apply."""
        extra = [f for f in actuators.given if f not in self.actuator_fields]
        if extra:
            raise ConfigError(
                f"Actuators({', '.join(extra)}) does not apply to plant {self.name!r}; it applies: "
                f"{', '.join(self.actuator_fields) or 'none'}"
            )

    def loop(self, kind: str) -> LoopFn:
        """The loop function of ``kind``; ``ConfigError`` naming the kinds this plant supports."""
        if kind not in self.loops:
            raise ConfigError(
                f"plant {self.name!r} has no {kind!r} closed loop; it supports: {', '.join(self.loops) or 'none'}"
            )
        return self.loops[kind]


_PLANTS: dict[str, PlantDefinition] = {}


def register_plant(
    name: str,
    *,
    family: str,
    description: str,
    state_labels: tuple[str, ...],
    params: Callable[[Any, Any, str | None], Any],
    initial_state: Callable[[Any, bool, Guards, Any], np.ndarray],
    loops: Mapping[str, LoopFn],
    open_loop: OpenLoopFn | None = None,
    variants: tuple[str, ...] = (),
    applied_inputs: Callable[[np.ndarray, Any], np.ndarray] | None = None,
    message_note: Callable[[Mapping[str, Any]], str] | None = None,
    batch: Callable[[BatchSetup], dict[str, Any]] | None = None,
    full: bool = False,
    input_labels: tuple[str, ...] | None = None,
    load_vehicle: Callable[[str], Any] | None = None,
    default_environment: Callable[[Any], Any] | None = None,
    fin_limits: Callable[[Actuators, Any], tuple[float, float]] | None = None,
    actuator_fields: tuple[str, ...] = ACTUATOR_FIELDS[:3],
    default_vehicle: str | None = None,
) -> PlantDefinition:
    """Register a plant under ``name`` and return its definition.

    family : the vehicle model family it simulates (``paper6``, ``npsauv``, ``fossen-matrix``)
    default_vehicle : shipped vehicle name used when ``simulate(vehicle=None)`` (None: the family's
        ``vehicles.registry.DEFAULT_VEHICLES`` entry, the one place a default vehicle is named)
    state_labels : labels of its state vector (the first 12 are ``models.paper.STATE_LABELS``)
    params(vehicle, environment, variant) -> kernel parameter record
    initial_state(x0, closed_loop, guards, params) -> validated initial state (ConfigError if bad)
    loops : {loop kind: loop(setup, controller, reference) -> LoopRun}; kinds from ``LOOP_KINDS``
    open_loop(setup, inputs) -> LoopRun, or None if the plant has no open loop
    variants : accepted ``Plant.variant`` values, the first the default (empty: no variants)
    applied_inputs(x, params) -> (N, 4) applied [T, delta_r, delta_s, delta_b], for loops that return ``u=None``
    message_note(stats) -> text appended to a stopped run's message (e.g. the model's domain)
    batch(setup: BatchSetup) -> dict : the plant's batch loop for ``simulate_batch`` (the arrays
        ``x`` (B, M, 12), ``u``, ``u_cmd``, ``lyapunov``, ``stats`` (B, >= 3), ``status``, ``last``, optionally
        ``extra_stats`` and ``metadata`` dicts; ``paper_plant.run_batch``), or None
    full : this is the full plant of ``family`` (what ``plant="full"`` resolves to)
    input_labels : labels of the result's ``u`` columns (None: model (6)'s ``[T, delta_r, delta_s, delta_b]``)
    load_vehicle(name) -> vehicle : loads ``default_vehicle`` (None: ``auvtrack.vehicles.load_vehicle``)
    default_environment(vehicle) -> environment : the water of ``environment=None`` (None: the vehicle's
        ``default_environment`` file)
    fin_limits(actuators, vehicle) -> (fin limit [rad], fin rate limit [rad/s]) (None: ``Actuators.fin_limits``)
    actuator_fields : the ``Actuators`` fields the plant applies (others given are a ``ConfigError``)
    """
    if not name or name == FULL:
        raise ConfigError(f"a plant cannot be registered as {name!r} (reserved)")
    if name in _PLANTS:
        raise ConfigError(f"plant {name!r} is already registered")
    unknown = sorted(set(loops) - set(LOOP_KINDS))
    if unknown:
        raise ConfigError(f"unknown loop kind(s) {unknown} for plant {name!r}; registered: {', '.join(LOOP_KINDS)}")
    if full and any(p.full and p.family == family for p in _PLANTS.values()):
        raise ConfigError(f"family {family!r} already has a full plant")
    d = PlantDefinition(
        name=name,
        family=family,
        description=description,
        default_vehicle=_family_default_vehicle(family) if default_vehicle is None else default_vehicle,
        variants=tuple(variants),
        state_labels=tuple(state_labels),
        params=params,
        initial_state=initial_state,
        open_loop=open_loop,
        loops=MappingProxyType(dict(loops)),
        applied_inputs=applied_inputs,
        message_note=message_note,
        batch=batch,
        full=full,
        input_labels=None if input_labels is None else tuple(input_labels),
        load_vehicle=load_vehicle,
        default_environment=default_environment,
        fin_limits=fin_limits,
        actuator_fields=tuple(actuator_fields),
    )
    _PLANTS[name] = d
    return d


def register_loop_kind(name: str, description: str) -> None:
    """Add a closed-loop kind (a controller names it in ``loop_kind``; plants register a loop for it)."""
    if name in LOOP_KINDS:
        raise ConfigError(f"loop kind {name!r} is already registered")
    LOOP_KINDS[name] = description


def registered_plants() -> tuple[str, ...]:
    """Names of the registered plants, in registration order."""
    return tuple(_PLANTS)


def _choices() -> str:
    return "; ".join(f"{p.name!r} ({p.description})" for p in _PLANTS.values()) + (
        f"; or {FULL!r} (the full plant of the vehicle's family)"
    )


def get_plant(name: str) -> PlantDefinition:
    """The plant registered as ``name``; ``ConfigError`` listing the registered ones."""
    if name not in _PLANTS:
        raise ConfigError(f"unknown plant {name!r}; choose {_choices()}")
    return _PLANTS[name]


def resolve_plant(plant: str | Plant, vehicle: Any) -> tuple[PlantDefinition, str | None]:
    """(definition, variant) of ``plant`` (a name or a ``Plant``) for ``vehicle`` (or None).

    ``"full"`` picks the full plant of ``vehicle.family``; the variant defaults to the plant's first.
    """
    if isinstance(plant, str):
        plant = Plant(name=plant)
    elif not isinstance(plant, Plant):
        raise ConfigError(f"plant must be a name or an auvtrack.simulation.Plant, got {type(plant).__name__}")
    if plant.name == FULL:
        family = _DEFAULT_FAMILY if vehicle is None else getattr(vehicle, "family", _DEFAULT_FAMILY)
        found = [p for p in _PLANTS.values() if p.full and p.family == family]
        if not found:
            fulls = ", ".join(f"{p.name!r} (family {p.family})" for p in _PLANTS.values() if p.full)
            raise ConfigError(
                f"no full plant is registered for the vehicle's family {family!r}; full plants: {fulls or 'none'}"
            )
        definition = found[0]
    else:
        definition = get_plant(plant.name)
    variant = plant.variant
    if definition.variants:
        variant = definition.variants[0] if variant is None else variant
        if variant not in definition.variants:
            raise ConfigError(
                f"unknown variant {variant!r} of plant {definition.name!r}; choose {', '.join(definition.variants)}"
            )
    elif variant is not None:
        raise ConfigError(f"plant {definition.name!r} has no variants; leave Plant.variant=None")
    return definition, variant


def loop_kind_of(controller: Any) -> str:
    """The closed-loop kind a controller names in ``loop_kind`` (one of ``LOOP_KINDS``)."""
    kind = getattr(controller, "loop_kind", None)
    if kind not in LOOP_KINDS:
        raise ConfigError(
            f"controller {type(controller).__name__} names no known loop_kind (got {kind!r}); a controller sets "
            f"loop_kind to one of: " + "; ".join(f"{k!r} ({v})" for k, v in LOOP_KINDS.items())
        )
    return str(kind)
