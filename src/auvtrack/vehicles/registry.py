"""Vehicles as files: one registry from model family to loader, and the shipped vehicles by name.

Every vehicle TOML names its model family in ``[vehicle] family``:

* ``"paper6"``: the paper's model (6) form (``Vehicle``, ``models.paper``);
* ``"npsauv"``: the Healey-Lienard / MSS ``npsauv.m`` form (``Vehicle`` with ``[propulsion]`` and
  ``[crossflow]``, ``models.npsauv``);
* ``"fossen-matrix"``: Fossen's matrix form of MSS ``remus100.m`` (``FossenMatrixVehicle``,
  ``models.remus100``).

``load_any_vehicle(name_or_path)`` reads the family and hands the file to that family's loader, so
a user's own vehicle is a TOML file given by path.  Every table of a file carries a ``source``.

The defaults are data here, in one place (no module names a shipped vehicle or a family to pick one):
``DESIGN_FAMILY`` (model (6), the planner's and the backstepping law's model), ``DEFAULT_FULL_FAMILY`` (the
family of ``plant="full"`` when no vehicle is given), ``DEFAULT_VEHICLES`` (family -> the shipped vehicle its
plant flies by default; the plant registry ``simulation.plants`` reads it) and ``DEFAULT_DESIGN_VEHICLES``
(shipped full-plant vehicle -> the shipped model-(6) vehicle its controllers use by default).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

from ..config import TableReader, read_toml
from ..errors import ConfigError
from ._params import Vehicle, vehicle_from_dict
from .fossen_matrix import FossenMatrixVehicle, fossen_matrix_vehicle_from_dict

__all__ = [
    "FAMILIES",
    "SHIPPED_VEHICLES",
    "ActuatorLimits",
    "DEFAULT_DESIGN_VEHICLES",
    "DEFAULT_FULL_FAMILY",
    "DEFAULT_VEHICLES",
    "DESIGN_FAMILY",
    "AnyVehicle",
    "actuator_limits",
    "default_design_vehicle",
    "default_full_pair",
    "default_full_vehicle",
    "default_vehicle",
    "full_vehicle_of_design",
    "load_any_vehicle",
    "shipped_vehicles",
    "vehicle_family_of",
]

AnyVehicle = Vehicle | FossenMatrixVehicle

_DATA = "auvtrack.vehicles.data"

FAMILIES: Mapping[str, Callable[[dict[str, Any], str], Any]] = MappingProxyType(
    {
        "paper6": vehicle_from_dict,
        "npsauv": vehicle_from_dict,
        "fossen-matrix": fossen_matrix_vehicle_from_dict,
    }
)
"""Model family -> loader of its parsed TOML (``loader(data, where)``)."""

SHIPPED_VEHICLES: Mapping[str, str] = MappingProxyType(
    {
        "nps-auv-ii-paper": "nps_auv_ii_paper.toml",
        "nps-auv-ii-mss": "nps_auv_ii_mss.toml",
        "nps-auv-ii-design": "nps-auv-ii-design.toml",
        "remus100-mss": "remus100-mss.toml",
        "remus100-design": "remus100-design.toml",
    }
)
"""Shipped vehicle name -> data file in ``auvtrack/vehicles/data``."""

DESIGN_FAMILY = "paper6"
"""The family of model (6): the design model of the planner and the backstepping law (registered plant ``paper``)."""

DEFAULT_FULL_FAMILY = "npsauv"
"""The family of ``plant="full"`` when no vehicle is given, and of a vehicle object that names none."""

DEFAULT_VEHICLES: Mapping[str, str] = MappingProxyType(
    {
        "paper6": "nps-auv-ii-paper",
        "npsauv": "nps-auv-ii-mss",
        "fossen-matrix": "remus100-mss",
    }
)
"""Model family -> the shipped vehicle its plant flies when none is given (``simulation.plants`` registers
each plant's ``default_vehicle`` from here; the planner and the controllers default to the same)."""

DEFAULT_DESIGN_VEHICLES: Mapping[str, str] = MappingProxyType({"nps-auv-ii-mss": "nps-auv-ii-paper"})
"""Shipped full-plant vehicle -> the shipped model-(6) vehicle its planner and controllers use when none is
given (the NPS AUV II of npsauv.m is controlled with the paper's coefficients, Sec. IV).  A vehicle not
listed has no default design model: give one (``[plan] vehicle``, ``design_vehicle``) or fit it
(``auvtrack design-model``)."""


def default_vehicle(family: str = DESIGN_FAMILY) -> str:
    """The shipped vehicle a plant of ``family`` flies when none is given (default: model (6)'s)."""
    if family not in DEFAULT_VEHICLES:
        raise ConfigError(f"model family {family!r} has no default vehicle; families: {', '.join(DEFAULT_VEHICLES)}")
    return DEFAULT_VEHICLES[family]


def default_full_vehicle() -> str:
    """The shipped vehicle of ``plant="full"`` when none is given (the default full family's)."""
    return default_vehicle(DEFAULT_FULL_FAMILY)


def default_full_pair() -> tuple[str, str]:
    """(default full-plant vehicle, its default design model): the Sec. IV pair of ``plant="full"``."""
    full = default_full_vehicle()
    design = DEFAULT_DESIGN_VEHICLES.get(full)
    if design is None:
        raise ConfigError(f"the default full-plant vehicle {full!r} has no entry in DEFAULT_DESIGN_VEHICLES")
    return full, design


def default_design_vehicle(full_vehicle: str) -> str | None:
    """The shipped model-(6) vehicle the controllers of ``full_vehicle`` use by default (None: none)."""
    return DEFAULT_DESIGN_VEHICLES.get(full_vehicle)


def full_vehicle_of_design(design_vehicle: str) -> str | None:
    """The shipped full-plant vehicle whose default design model is ``design_vehicle`` (None: none)."""
    return next((full for full, design in DEFAULT_DESIGN_VEHICLES.items() if design == design_vehicle), None)


def shipped_vehicles() -> tuple[str, ...]:
    """Names of the shipped vehicles, sorted."""
    return tuple(sorted(SHIPPED_VEHICLES))


def _read(name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    key = str(name_or_path)
    if key in SHIPPED_VEHICLES:
        text = resources.files(_DATA).joinpath(SHIPPED_VEHICLES[key]).read_text(encoding="utf-8")
        return tomllib.loads(text), key
    path = Path(key)
    if path.suffix != ".toml" and not path.exists():
        raise ConfigError(
            f"unknown vehicle '{key}'; shipped: {', '.join(shipped_vehicles())}, or give the path of a vehicle .toml file"
        )
    if not path.exists():
        raise ConfigError(f"vehicle file {key} does not exist; shipped vehicles: {', '.join(shipped_vehicles())}")
    return read_toml(path), str(path)


def _family(data: dict[str, Any], where: str) -> str:
    vt = TableReader(data, where).table("vehicle")
    family = vt.str("family", choices=tuple(FAMILIES))
    return family


def load_any_vehicle(name_or_path: str | Path) -> AnyVehicle:
    """Load a vehicle of any family by shipped name or TOML path (``[vehicle] family`` picks the loader).

    Raises
    ------
    ConfigError
        Unknown name (listing the shipped ones), missing file, no or unknown family, or any problem
        the family's loader finds (naming the file, table and key).
    """
    data, where = _read(name_or_path)
    family = _family(data, where)
    try:
        vehicle = FAMILIES[family](data, where)
    except ConfigError as exc:
        msg = str(exc)
        raise ConfigError(msg if msg.startswith(where) else f"{where}: {msg}") from None
    if vehicle_family_of(vehicle) != family:
        raise ConfigError(
            f"{where}: [vehicle] family = '{family}' but the tables are those of family '{vehicle_family_of(vehicle)}'"
        )
    return vehicle  # type: ignore[no-any-return]


def vehicle_family_of(vehicle: Any) -> str:
    """The model family of a loaded vehicle."""
    family = getattr(vehicle, "family", None)
    if not isinstance(family, str):
        raise ConfigError(f"{vehicle!r} is not a loaded auvtrack vehicle")
    return family


@dataclass(frozen=True, slots=True)
class ActuatorLimits:
    """A vehicle's actuator envelope as ``auvtrack vehicles`` lists it (``None``: not modelled)."""

    name: str
    family: str
    description: str
    fin_limit_deg: float
    fin_rate_limit_deg_s: float | None
    shaft_limit_rpm: float | None
    surge_input: str

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {f: getattr(self, f) for f in self.__slots__}


def actuator_limits(vehicle: AnyVehicle) -> ActuatorLimits:
    """The actuator limits of a loaded vehicle of any family."""
    if isinstance(vehicle, FossenMatrixVehicle):
        return ActuatorLimits(
            vehicle.name, vehicle.family, vehicle.description, vehicle.max_fin_deg, None, vehicle.max_rpm, "shaft rpm"
        )
    rate = vehicle.actuators.fin_rate_limit_rad_s
    shaft = vehicle.propulsion.max_speed_rpm if vehicle.propulsion is not None else None
    return ActuatorLimits(
        vehicle.name,
        vehicle.family,
        vehicle.description,
        math.degrees(vehicle.actuators.fin_limit_rad),
        math.degrees(rate) if rate > 0.0 else None,
        shaft,
        "shaft rpm" if shaft is not None else "thrust T [N]",
    )
