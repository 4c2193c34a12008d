"""Vehicle parameters: shipped TOML data files loaded into frozen, typed objects."""

from ._params import (
    Actuators,
    CrossFlow,
    Environment,
    Propulsion,
    RigidBody,
    Vehicle,
    builtin_vehicles,
    load_environment,
    load_vehicle,
    vehicle_from_dict,
)
from .coefficients import KNOWN_COEFFICIENTS, PAPER_MODEL_COEFFICIENTS
from .fossen_matrix import FossenMatrixVehicle, load_fossen_matrix_vehicle
from .registry import (
    FAMILIES,
    ActuatorLimits,
    AnyVehicle,
    actuator_limits,
    load_any_vehicle,
    shipped_vehicles,
    vehicle_family_of,
)

__all__ = [
    "Actuators",
    "CrossFlow",
    "Environment",
    "Propulsion",
    "RigidBody",
    "Vehicle",
    "builtin_vehicles",
    "load_environment",
    "load_vehicle",
    "vehicle_from_dict",
    "KNOWN_COEFFICIENTS",
    "PAPER_MODEL_COEFFICIENTS",
    "FossenMatrixVehicle",
    "load_fossen_matrix_vehicle",
    "FAMILIES",
    "ActuatorLimits",
    "AnyVehicle",
    "actuator_limits",
    "load_any_vehicle",
    "shipped_vehicles",
    "vehicle_family_of",
]
