"""``--vehicle NAME|PATH``: one option, one resolution, for plan, simulate, reproduce and analyze.

A vehicle of the design plant's family (model (6), registered plant ``paper``) is its own design model.
A vehicle of another family (one with a full plant in ``auvtrack.simulation.plants``) gets the model-(6)
design model fitted to its plant (``auvtrack.analysis.design_model``, default envelope and seed: the same
numbers as the shipped ``*-design`` files); the planner and the backstepping law use that, ``--plant full``
flies the vehicle's own plant where the simulator has it.  No vehicle or family is named here: the plant
registry says which family has which plant and which vehicle a full plant flies by default.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import click

from ..errors import ConfigError
from ..vehicles import Environment, Vehicle

__all__ = ["ResolvedVehicle", "vehicle_option", "resolve_vehicle", "check_full_plant", "apply_vehicle"]


def vehicle_option(help_extra: str = ""):
    """``--vehicle NAME|PATH`` (a shipped name, see ``auvtrack vehicles``, or a vehicle TOML file)."""
    return click.option(
        "--vehicle",
        "vehicle",
        default=None,
        metavar="NAME|PATH",
        help="Vehicle: a shipped name (auvtrack vehicles) or a vehicle TOML file. "
        "A full-plant vehicle is planned and controlled with the model-(6) design "
        "model fitted to its plant." + (" " + help_extra if help_extra else ""),
    )


DESIGN_PLANT = "paper"
"""The registered plant of the design model (model (6)): a vehicle of its family is its own design model."""


@dataclass(frozen=True)
class ResolvedVehicle:
    """The vehicle named by ``--vehicle``: its own object, family, and its model-(6) design model."""

    plant: Any
    family: str
    design: Vehicle
    design_environment: Environment


def resolve_vehicle(name_or_path: str) -> ResolvedVehicle:
    """Load ``--vehicle`` and derive its design model (fitted unless the vehicle is of the design plant's family)."""
    from ..simulation.plants import get_plant  # the package registers the built-in plants
    from ..vehicles import load_any_vehicle, load_environment, vehicle_family_of

    plant = load_any_vehicle(name_or_path)
    family = vehicle_family_of(plant)
    if isinstance(plant, Vehicle) and family == get_plant(DESIGN_PLANT).family:
        return ResolvedVehicle(plant, family, plant, load_environment(plant.default_environment))
    from ..analysis.design_model import fit_design_model

    fit = fit_design_model(plant)
    return ResolvedVehicle(plant, family, fit.vehicle, fit.environment)


def check_full_plant(resolved: ResolvedVehicle | None, plant: str, flown_families: tuple[str, ...] = ()) -> None:
    """Refuse ``--plant full`` for a vehicle whose full plant the closed-loop simulator does not fly: no full plant
    registered for its family, or (a family not in ``flown_families``, the families the calling command flies
    with the vehicle itself, e.g. simulate's ``VEHICLE_FLIGHTS``) not the full plant's own default vehicle,
    which is the one the Sec. IV path flies."""
    if plant != "full" or resolved is None:
        return
    from ..simulation.plants import FULL, resolve_plant  # the package registers the built-in plants

    try:
        definition = resolve_plant(FULL, resolved.plant)[0]
    except ConfigError as exc:
        raise ConfigError(
            f"--vehicle {resolved.plant.name} (family {resolved.family}): {exc}; use --plant paper, or give a "
            "full-plant vehicle (auvtrack vehicles)"
        ) from None
    flies = definition.default_vehicle
    if resolved.family not in flown_families and getattr(resolved.plant, "path", "") != flies:
        raise ConfigError(
            f"--plant full with --vehicle {resolved.plant.name} (family {resolved.family}): the closed loop on this "
            f"full plant is not wired into the simulator yet (it flies {flies}); use --plant paper "
            "(its design model)"
        )


def apply_vehicle(
    scenario: Any, vehicle: str | None, plant: str = "paper", flown_families: tuple[str, ...] = ()
) -> Any:
    """The scenario with ``--vehicle``'s design model and water (unchanged without ``--vehicle``).

    The fin limit becomes the smaller of the scenario's and the vehicle's; ``flown_families`` as
    :func:`check_full_plant`.
    """
    import dataclasses

    if vehicle is None:
        return scenario
    resolved = resolve_vehicle(vehicle)
    check_full_plant(resolved, plant, flown_families)
    fin = resolved.design.actuators.fin_limit_rad
    if scenario.fin_limit_rad is not None:
        fin = min(fin, scenario.fin_limit_rad)
    return dataclasses.replace(
        scenario, vehicle=resolved.design, environment=resolved.design_environment, fin_limit_rad=fin
    )
