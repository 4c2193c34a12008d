"""``--vehicle NAME|PATH``: one option, one resolution, for plan, simulate, reproduce and analyze.

A vehicle of family ``paper6`` is its own design model.  A vehicle with another family (a full
plant: ``npsauv``, ``fossen-matrix``) gets the model-(6) design model fitted to its plant
(``auvtrack.analysis.design_model``, default envelope and seed: the same numbers as the shipped
``*-design`` files); the planner and the backstepping law use that, ``--plant full`` flies the
vehicle's own plant where the simulator has it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import click

from ..errors import ConfigError
from ..vehicles import Environment, Vehicle

__all__ = ["ResolvedVehicle", "vehicle_option", "resolve_vehicle", "check_full_plant", "apply_vehicle"]

_FULL_PLANT_VEHICLE = "nps-auv-ii-mss"  # the full plant the closed-loop simulator flies today


def vehicle_option(help_extra: str = ""):
    """``--vehicle NAME|PATH`` (a shipped name, see ``auvtrack vehicles``, or a vehicle TOML file)."""
    return click.option(
        "--vehicle",
        "vehicle",
        default=None,
        metavar="NAME|PATH",
        help="Vehicle: a shipped name (auvtrack vehicles) or a vehicle TOML file. "
        "A full-plant vehicle (npsauv, fossen-matrix) is planned and controlled with the model-(6) design "
        "model fitted to its plant." + (" " + help_extra if help_extra else ""),
    )


@dataclass(frozen=True)
class ResolvedVehicle:
    """The vehicle named by ``--vehicle``: its own object, family, and its model-(6) design model."""

    plant: Any
    family: str
    design: Vehicle
    design_environment: Environment


def resolve_vehicle(name_or_path: str) -> ResolvedVehicle:
    """Load ``--vehicle`` and derive its design model (fitted when the family is not paper6)."""
    from ..vehicles import load_any_vehicle, load_environment, vehicle_family_of

    plant = load_any_vehicle(name_or_path)
    family = vehicle_family_of(plant)
    if isinstance(plant, Vehicle) and family == "paper6":
        return ResolvedVehicle(plant, family, plant, load_environment(plant.default_environment))
    from ..analysis.design_model import fit_design_model

    fit = fit_design_model(plant)
    return ResolvedVehicle(plant, family, fit.vehicle, fit.environment)


def check_full_plant(resolved: ResolvedVehicle | None, plant: str, flown_families: tuple[str, ...] = ()) -> None:
    """Refuse ``--plant full`` for a vehicle whose full plant the closed-loop simulator does not fly yet
    (``flown_families``: the families the calling command flies besides the NPS AUV II, e.g. simulate's
    ``fossen-matrix``)."""
    if plant != "full" or resolved is None:
        return
    if resolved.family == "paper6":
        raise ConfigError(
            f"--vehicle {resolved.plant.name} is a model (6) vehicle (family paper6): it has no full plant; "
            "use --plant paper, or give the full-plant vehicle (e.g. remus100-mss)"
        )
    if resolved.family not in flown_families and getattr(resolved.plant, "path", "") != _FULL_PLANT_VEHICLE:
        raise ConfigError(
            f"--plant full with --vehicle {resolved.plant.name} (family {resolved.family}): the closed loop on this "
            f"full plant is not wired into the simulator yet (it flies {_FULL_PLANT_VEHICLE}); use --plant paper "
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
