"""Frozen, typed vehicle and environment parameters, loaded from shipped TOML files.

A vehicle file has the tables ``[vehicle]``, ``[rigid_body]``, ``[hydrodynamics]``,
``[actuators]`` and, for the full NPS AUV II model, ``[propulsion]`` and
``[crossflow]``.  A second vehicle is a new data file, not new code.
Water density, gravity and current are an ``Environment``, not a vehicle property.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from ..config import TableReader, read_toml
from ..errors import ConfigError
from .coefficients import KNOWN_COEFFICIENTS

__all__ = [
    "RigidBody",
    "Actuators",
    "Propulsion",
    "CrossFlow",
    "Vehicle",
    "Environment",
    "load_vehicle",
    "load_environment",
    "builtin_vehicles",
    "vehicle_from_dict",
]

_DATA = "auvtrack.vehicles.data"
VEHICLE_FAMILIES = ("paper6", "npsauv")
"""Model families of ``Vehicle`` (``[vehicle] family``): model (6) form, Healey-Lienard/MSS NPS form."""
_BUILTIN_VEHICLES = {
    "nps-auv-ii-paper": "nps_auv_ii_paper.toml",
    "nps-auv-ii-mss": "nps_auv_ii_mss.toml",
    "nps-auv-ii-design": "nps-auv-ii-design.toml",
    "remus100-design": "remus100-design.toml",
}


def _readonly(values: Any) -> np.ndarray:
    arr = np.array(values, dtype=np.float64)
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, slots=True, kw_only=True)
class RigidBody:
    """Rigid-body data.  Body frame forward-starboard-down; vectors in metres from the body origin.

    Attributes
    ----------
    length_m, mass_kg, weight_N, buoyancy_N : float
    Ix_kg_m2, Iy_kg_m2, Iz_kg_m2 : float
        Principal moments about the body axes.
    Ixy_kg_m2, Iyz_kg_m2, Ixz_kg_m2 : float
        Signed products as in npsauv.m (the inertia matrix holds -Ixy etc.).
    r_g_m, r_b_m : (3,) array [m]
        Centre of gravity and centre of buoyancy.
    """

    length_m: float
    mass_kg: float
    weight_N: float
    buoyancy_N: float
    Ix_kg_m2: float
    Iy_kg_m2: float
    Iz_kg_m2: float
    Ixy_kg_m2: float = 0.0
    Iyz_kg_m2: float = 0.0
    Ixz_kg_m2: float = 0.0
    r_g_m: np.ndarray = field(default_factory=lambda: _readonly([0.0, 0.0, 0.0]))
    r_b_m: np.ndarray = field(default_factory=lambda: _readonly([0.0, 0.0, 0.0]))
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("length_m", "mass_kg", "weight_N", "buoyancy_N", "Ix_kg_m2", "Iy_kg_m2", "Iz_kg_m2"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"rigid_body.{name} must be a finite number > 0, got {value!r}")
        object.__setattr__(self, "r_g_m", _readonly(self.r_g_m))
        object.__setattr__(self, "r_b_m", _readonly(self.r_b_m))
        if self.r_g_m.shape != (3,) or self.r_b_m.shape != (3,):
            raise ConfigError("rigid_body.r_g_m and r_b_m must have 3 components")
        inertia = self.inertia_matrix
        if np.linalg.eigvalsh(inertia).min() <= 0.0:
            raise ConfigError("rigid_body: the inertia matrix is not positive definite; check the products of inertia")

    @property
    def inertia_matrix(self) -> np.ndarray:
        """(3, 3) inertia about the body origin's axes [kg m^2], npsauv.m convention."""
        return np.array(
            [
                [self.Ix_kg_m2, -self.Ixy_kg_m2, -self.Ixz_kg_m2],
                [-self.Ixy_kg_m2, self.Iy_kg_m2, -self.Iyz_kg_m2],
                [-self.Ixz_kg_m2, -self.Iyz_kg_m2, self.Iz_kg_m2],
            ]
        )

    @property
    def z_cb_m(self) -> float:
        """z of the centre of buoyancy relative to the centre of gravity [m] (paper's z_CB)."""
        return float(self.r_b_m[2] - self.r_g_m[2])


@dataclass(frozen=True, slots=True, kw_only=True)
class Actuators:
    """Fin limits.  ``fin_rate_limit_rad_s = 0`` means no rate limit; ``fin_time_constant_s = 0`` ideal fins."""

    fin_limit_rad: float
    fin_rate_limit_rad_s: float = 0.0
    fin_time_constant_s: float = 0.0
    source: str = ""

    def __post_init__(self) -> None:
        if not (0.0 < self.fin_limit_rad <= math.pi / 2):
            raise ConfigError(
                f"actuators.fin_limit_deg must be in (0, 90] deg, got {math.degrees(self.fin_limit_rad)!r}"
            )
        if self.fin_rate_limit_rad_s < 0.0 or not math.isfinite(self.fin_rate_limit_rad_s):
            raise ConfigError("actuators.fin_rate_limit_deg_s must be >= 0 (0 = no limit)")
        if self.fin_time_constant_s < 0.0:
            raise ConfigError("actuators.fin_time_constant_s must be >= 0")


@dataclass(frozen=True, slots=True, kw_only=True)
class Propulsion:
    """Propeller model of npsauv.m: prop = advance_coefficient * n / u (n in rad/s)."""

    advance_coefficient: float
    thrust_coefficient: float
    max_speed_rpm: float
    time_constant_s: float
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("advance_coefficient", "thrust_coefficient", "max_speed_rpm", "time_constant_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"propulsion.{name} must be a finite number > 0, got {value!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class CrossFlow:
    """Cross-flow drag strip model of npsauv.m (n_strips + 1 nodes, each weighted L / n_strips)."""

    Cdy: float
    Cdz: float
    height_m: float
    breadth_m: float
    n_strips: int
    source: str = ""

    def __post_init__(self) -> None:
        if self.n_strips < 1:
            raise ConfigError(f"crossflow.n_strips must be >= 1, got {self.n_strips}")
        for name in ("Cdy", "Cdz", "height_m", "breadth_m"):
            if getattr(self, name) < 0.0:
                raise ConfigError(f"crossflow.{name} must be >= 0")


@dataclass(frozen=True, slots=True, kw_only=True)
class Vehicle:
    """One vehicle: rigid body, nondimensional hydrodynamic coefficients, actuators.

    ``hydro`` maps coefficient names (MSS npsauv.m spelling, see
    ``auvtrack.vehicles.coefficients``) to nondimensional values.
    Variants are made with ``dataclasses.replace()`` or ``with_hydro()``.
    """

    name: str
    rigid_body: RigidBody
    hydro: Mapping[str, float]
    actuators: Actuators
    propulsion: Propulsion | None = None
    crossflow: CrossFlow | None = None
    default_environment: str = "paper"
    description: str = ""
    source: str = ""
    path: str = ""
    family: str = "paper6"

    def __post_init__(self) -> None:
        if self.family not in VEHICLE_FAMILIES:
            raise ConfigError(f"vehicle.family must be one of {', '.join(VEHICLE_FAMILIES)}, got {self.family!r}")
        if self.family == "npsauv" and (self.propulsion is None or self.crossflow is None):
            raise ConfigError("family 'npsauv' needs the [propulsion] and [crossflow] tables")
        unknown = sorted(set(self.hydro) - KNOWN_COEFFICIENTS)
        if unknown:
            raise ConfigError(
                f"unknown hydrodynamic coefficient '{unknown[0]}'; allowed: {', '.join(sorted(KNOWN_COEFFICIENTS))}"
            )
        for k, v in self.hydro.items():
            if not math.isfinite(v):
                raise ConfigError(f"hydrodynamic coefficient '{k}' must be finite, got {v!r}")
        object.__setattr__(self, "hydro", MappingProxyType(dict(self.hydro)))

    def require(self, names: Iterable[str], model: str) -> None:
        """Raise ``ConfigError`` unless every coefficient in ``names`` is present."""
        missing = [n for n in names if n not in self.hydro]
        if missing:
            raise ConfigError(
                f"vehicle '{self.name}' lacks coefficient(s) {', '.join(missing)} needed by the {model} model"
            )

    def with_hydro(self, **changes: float) -> Vehicle:
        """A copy with some hydrodynamic coefficients replaced."""
        new = dict(self.hydro)
        new.update(changes)
        return dataclasses.replace(self, hydro=new)


@dataclass(frozen=True, slots=True, kw_only=True)
class Environment:
    """Water density [kg/m^3], gravity [m/s^2] and a constant ocean current in NED [m/s]."""

    density_kg_m3: float
    gravity_m_s2: float = 9.81
    current_ned_m_s: np.ndarray = field(default_factory=lambda: _readonly([0.0, 0.0, 0.0]))
    name: str = ""
    source: str = ""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.density_kg_m3) and 500.0 <= self.density_kg_m3 <= 1500.0):
            raise ConfigError(f"environment density_kg_m3 must be in [500, 1500] kg/m^3, got {self.density_kg_m3!r}")
        if not (math.isfinite(self.gravity_m_s2) and self.gravity_m_s2 > 0):
            raise ConfigError(f"environment gravity_m_s2 must be > 0, got {self.gravity_m_s2!r}")
        cur = _readonly(self.current_ned_m_s)
        if cur.shape != (3,) or not np.all(np.isfinite(cur)):
            raise ConfigError("environment current_ned_m_s must be 3 finite numbers [m/s]")
        if np.linalg.norm(cur) > 5.0:
            raise ConfigError(
                f"environment current speed {np.linalg.norm(cur):.3g} m/s exceeds 5 m/s; check units (m/s, NED)"
            )
        object.__setattr__(self, "current_ned_m_s", cur)


def _resolve(name_or_path: str | Path, builtin: dict[str, str]) -> Path | resources.abc.Traversable:
    key = str(name_or_path)
    if key in builtin:
        return resources.files(_DATA).joinpath(builtin[key])
    path = Path(name_or_path)
    if path.suffix != ".toml" and not path.exists():
        raise ConfigError(
            f"unknown vehicle '{key}'; built-in: {', '.join(sorted(builtin))}, or give a path to a .toml file"
        )
    return path


def _rigid_body(rb: TableReader) -> RigidBody:
    """The ``[rigid_body]`` table."""
    rigid = RigidBody(
        length_m=rb.float("length_m", positive=True, unit="m"),
        mass_kg=rb.float("mass_kg", positive=True, unit="kg"),
        weight_N=rb.float("weight_N", positive=True, unit="N"),
        buoyancy_N=rb.float("buoyancy_N", positive=True, unit="N"),
        Ix_kg_m2=rb.float("Ix_kg_m2", positive=True, unit="kg m^2"),
        Iy_kg_m2=rb.float("Iy_kg_m2", positive=True, unit="kg m^2"),
        Iz_kg_m2=rb.float("Iz_kg_m2", positive=True, unit="kg m^2"),
        Ixy_kg_m2=rb.float("Ixy_kg_m2", 0.0),
        Iyz_kg_m2=rb.float("Iyz_kg_m2", 0.0),
        Ixz_kg_m2=rb.float("Ixz_kg_m2", 0.0),
        r_g_m=_readonly(rb.vector("r_g_m", 3, unit="m")),
        r_b_m=_readonly(rb.vector("r_b_m", 3, unit="m")),
        source=rb.str("source"),
    )
    rb.finish()

    return rigid


def _hydrodynamics(ht: TableReader) -> dict[str, float]:
    """The ``[hydrodynamics]`` table: coefficients by name (``KNOWN_COEFFICIENTS`` only)."""
    ht.str("source")
    ht.str("units", "")
    hydro = {}
    for key in list(ht.data):
        if key in ("source", "units"):
            continue
        if key not in KNOWN_COEFFICIENTS:
            raise ConfigError(
                f"{ht.where}: unknown key '{key}'; allowed: source, units, {', '.join(sorted(KNOWN_COEFFICIENTS))}"
            )
        hydro[key] = ht.float(key)
    ht.finish()

    return hydro


def _actuators(at: TableReader) -> Actuators:
    """The ``[actuators]`` table."""
    actuators = Actuators(
        fin_limit_rad=math.radians(at.float("fin_limit_deg", positive=True, hi=90.0, unit="deg")),
        fin_rate_limit_rad_s=math.radians(at.float("fin_rate_limit_deg_s", 0.0, nonnegative=True)),
        fin_time_constant_s=at.float("fin_time_constant_s", 0.0, nonnegative=True),
        source=at.str("source"),
    )
    at.finish()

    return actuators


def _propulsion(pt: TableReader) -> Propulsion:
    """The optional ``[propulsion]`` table (full models)."""
    propulsion = Propulsion(
        advance_coefficient=pt.float("advance_coefficient", positive=True),
        thrust_coefficient=pt.float("thrust_coefficient", positive=True),
        max_speed_rpm=pt.float("max_speed_rpm", positive=True, unit="rpm"),
        time_constant_s=pt.float("time_constant_s", positive=True, unit="s"),
        source=pt.str("source"),
    )
    pt.finish()
    return propulsion


def _crossflow(ct: TableReader) -> CrossFlow:
    """The optional ``[crossflow]`` table (full NPS AUV II)."""
    crossflow = CrossFlow(
        Cdy=ct.float("Cdy", nonnegative=True),
        Cdz=ct.float("Cdz", nonnegative=True),
        height_m=ct.float("height_m", positive=True, unit="m"),
        breadth_m=ct.float("breadth_m", positive=True, unit="m"),
        n_strips=ct.int("n_strips", lo=1, hi=1000),
        source=ct.str("source"),
    )
    ct.finish()
    return crossflow


def vehicle_from_dict(data: dict, where: str) -> Vehicle:
    """Build a ``Vehicle`` from parsed TOML (strict)."""
    top = TableReader(data, where)
    vt = top.table("vehicle")
    name = vt.str("name")
    description = vt.str("description", "")
    source = vt.str("source")
    default_env = vt.str("default_environment", "paper")
    family = vt.str("family", "npsauv" if top.has("propulsion") else "paper6", choices=VEHICLE_FAMILIES)
    vt.finish()

    rigid = _rigid_body(top.table("rigid_body"))
    hydro = _hydrodynamics(top.table("hydrodynamics"))
    actuators = _actuators(top.table("actuators"))
    propulsion = _propulsion(top.table("propulsion")) if top.has("propulsion") else None
    crossflow = _crossflow(top.table("crossflow")) if top.has("crossflow") else None
    top.finish()
    return Vehicle(
        name=name,
        rigid_body=rigid,
        hydro=hydro,
        actuators=actuators,
        propulsion=propulsion,
        crossflow=crossflow,
        default_environment=default_env,
        description=description,
        source=source,
        path=where,
        family=family,
    )


def load_vehicle(name_or_path: str | Path = "nps-auv-ii-paper") -> Vehicle:
    """Load a vehicle by built-in name (see ``builtin_vehicles()``) or TOML path.

    Raises
    ------
    ConfigError
        Naming the file, the table and key, and what was expected.
    """
    src = _resolve(name_or_path, _BUILTIN_VEHICLES)
    where = str(name_or_path) if str(name_or_path) in _BUILTIN_VEHICLES else str(src)
    if isinstance(src, Path):
        data = read_toml(src)
    else:
        import tomllib

        data = tomllib.loads(src.read_text(encoding="utf-8"))
    try:
        return vehicle_from_dict(data, where)
    except ConfigError as exc:
        msg = str(exc)
        if not msg.startswith(where):
            msg = f"{where}: {msg}"
        raise ConfigError(msg) from None


def builtin_vehicles() -> tuple[str, ...]:
    """Names of the shipped vehicle data files."""
    return tuple(sorted(_BUILTIN_VEHICLES))


def load_environment(name: str = "paper", *, current_ned_m_s: Any = None) -> Environment:
    """Load a shipped environment (``"paper"``: rho = 1000; ``"mss"``: rho = 1025).

    ``current_ned_m_s`` optionally overrides the constant current [m/s, NED].
    """
    import tomllib

    text = resources.files(_DATA).joinpath("environments.toml").read_text(encoding="utf-8")
    data = tomllib.loads(text)
    if name not in data:
        raise ConfigError(f"unknown environment '{name}'; built-in: {', '.join(sorted(data))}")
    t = TableReader(data[name], f"environments.toml [{name}]")
    env = Environment(
        density_kg_m3=t.float("density_kg_m3", positive=True),
        gravity_m_s2=t.float("gravity_m_s2", positive=True),
        current_ned_m_s=_readonly(t.vector("current_ned_m_s", 3)),
        name=name,
        source=t.str("source"),
    )
    t.finish()
    if current_ned_m_s is not None:
        env = dataclasses.replace(env, current_ned_m_s=np.asarray(current_ned_m_s, dtype=float))
    return env
