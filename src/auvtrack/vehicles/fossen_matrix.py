"""Vehicles of the Fossen matrix-form family (MSS ``remus100.m`` structure) as frozen data.

A vehicle file names ``family = "fossen-matrix"`` in its ``[vehicle]`` table and gives the tables
``[environment]``, ``[hull]``, ``[added_mass]``, ``[damping]``, ``[propeller]``, ``[fins]`` and
``[actuators]``, each with a ``source``. The shipped ``remus100-mss`` file
(``vehicles/data/remus100-mss.toml``) is the REMUS 100 of MSS ``remus100.m`` (commit 736a3d1).

Loading is strict (:class:`~auvtrack.config.TableReader`): unknown keys, missing keys,
wrong types and non-physical values raise :class:`~auvtrack.errors.ConfigError`. There are no
defaults in code; every value comes from the file.

The numeric fields of :class:`FossenMatrixVehicle` are the one list of the model's parameters:
:data:`KERNEL_FIELDS` derives the field names of the kernel record
:class:`auvtrack.models.remus100.Remus100Params` from them (a ``_deg`` field enters as its ``_rad``
property), and :func:`auvtrack.models.remus100.remus100_params` fills it by those names.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from typing import Any

from ..config import TableReader, read_toml
from ..errors import ConfigError

__all__ = [
    "FAMILY",
    "FossenMatrixVehicle",
    "KERNEL_FIELDS",
    "builtin_fossen_matrix_vehicles",
    "fossen_matrix_vehicle_from_dict",
    "load_fossen_matrix_vehicle",
]

FAMILY = "fossen-matrix"
"""Model family named in the ``[vehicle]`` table of every file this module loads."""

_DATA = "auvtrack.vehicles.data"
_BUILTIN = {"remus100-mss": "remus100-mss.toml"}


@dataclass(frozen=True)
class FossenMatrixVehicle:
    """A torpedo-shaped AUV in Fossen's matrix form (spheroid hull, one rudder, stern planes, screw).

    SI units and radians unless the name says otherwise. ``sources`` maps each TOML table to its
    ``source`` string.
    """

    name: str
    description: str
    source: str
    sources: tuple[tuple[str, str], ...]
    # [environment]
    rho: float
    rho_rigid_body: float
    rho_cross_flow: float
    latitude_deg: float
    # [hull]
    length: float
    diameter: float
    spheroid_scale: float
    planform_fraction: float
    x_g: float
    y_g: float
    z_g: float
    x_b: float
    y_b: float
    z_b: float
    hull_drag_coefficient: float
    oswald_efficiency: float
    cross_flow_strips: int
    # [added_mass]
    roll_added_inertia_ratio: float
    # [damping]
    time_constant_surge: float
    time_constant_sway: float
    time_constant_yaw: float
    damping_ratio_roll: float
    damping_ratio_pitch: float
    surge_damping_fade: float
    # [propeller]
    prop_diameter: float
    thrust_deduction: float
    advance_speed_ratio: float
    advance_ratio_max: float
    KT_0: float
    KQ_0: float
    KT_max: float
    KQ_max: float
    prop_roll_moment_scale: float
    # [fins]
    rudder_area: float
    stern_plane_area: float
    rudder_lift_coefficient: float
    stern_plane_lift_coefficient: float
    # [actuators]
    max_fin_deg: float
    max_rpm: float
    path: str = ""

    def __post_init__(self) -> None:
        a = self.spheroid_scale * self.length / 2.0
        b = self.spheroid_scale * self.diameter / 2.0
        if not a > b:
            raise ConfigError(
                f"{self.name}: hull length_m ({self.length}) must exceed diameter_m ({self.diameter}): "
                "the spheroid needs semi-axes a > b"
            )
        if not self.z_g - self.z_b > 0.0:
            raise ConfigError(
                f"{self.name}: the CG must lie below the CB (r_g_m[2] = {self.z_g} > r_b_m[2] = {self.z_b}); "
                "the roll and pitch damping use the metacentric height z_g - z_b"
            )

    @property
    def family(self) -> str:
        """The model family, always :data:`FAMILY`."""
        return FAMILY

    @property
    def latitude_rad(self) -> float:
        """Latitude [rad]; the model computes g from it (WGS-84, MSS gravity.m)."""
        return math.radians(self.latitude_deg)

    @property
    def max_fin_rad(self) -> float:
        """Amplitude limit of the rudder and stern-plane commands [rad]."""
        return math.radians(self.max_fin_deg)


def _kernel_fields() -> tuple[str, ...]:
    """The numeric fields of :class:`FossenMatrixVehicle` in declaration order, in SI: a field ``X_deg``
    enters as the vehicle's property ``X_rad`` (which must exist); text fields (name, sources, path) are left out."""
    names = []
    for f in fields(FossenMatrixVehicle):
        if f.type not in ("float", "int", float, int):
            continue
        name = f.name[: -len("_deg")] + "_rad" if f.name.endswith("_deg") else f.name
        if not isinstance(getattr(FossenMatrixVehicle, name, None), property) and name != f.name:
            raise TypeError(f"FossenMatrixVehicle.{f.name} needs a property {name} (SI inside)")
        names.append(name)
    return tuple(names)


KERNEL_FIELDS: tuple[str, ...] = _kernel_fields()
"""Field names of the kernel record ``models.remus100.Remus100Params`` (SI, rad), from the dataclass."""


def _read_body_tables(table: Callable[[str], TableReader], values: dict[str, Any]) -> None:
    """Tables ``[environment]``, ``[hull]``, ``[added_mass]`` into ``values`` (``table`` records each source)."""
    env = table("environment")
    values.update(
        rho=env.float("rho_kg_m3", positive=True, unit="kg/m^3"),
        rho_rigid_body=env.float("rho_rigid_body_kg_m3", positive=True, unit="kg/m^3"),
        rho_cross_flow=env.float("rho_cross_flow_kg_m3", positive=True, unit="kg/m^3"),
        latitude_deg=env.float("latitude_deg", lo=-90.0, hi=90.0, unit="deg"),
    )
    env.finish()

    hull = table("hull")
    r_g = hull.vector("r_g_m", 3, unit="m")
    r_b = hull.vector("r_b_m", 3, unit="m")
    values.update(
        length=hull.float("length_m", positive=True, unit="m"),
        diameter=hull.float("diameter_m", positive=True, unit="m"),
        spheroid_scale=hull.float("spheroid_scale", positive=True),
        planform_fraction=hull.float("planform_fraction", positive=True, hi=1.0),
        x_g=r_g[0],
        y_g=r_g[1],
        z_g=r_g[2],
        x_b=r_b[0],
        y_b=r_b[1],
        z_b=r_b[2],
        hull_drag_coefficient=hull.float("hull_drag_coefficient", nonnegative=True),
        oswald_efficiency=hull.float("oswald_efficiency", positive=True, hi=1.0),
        cross_flow_strips=hull.int("cross_flow_strips", lo=1, hi=1000),
    )
    hull.finish()

    am = table("added_mass")
    values["roll_added_inertia_ratio"] = am.float("roll_added_inertia_ratio", nonnegative=True)
    am.finish()


def _read_actuation_tables(table: Callable[[str], TableReader], values: dict[str, Any]) -> None:
    """Tables ``[damping]``, ``[propeller]``, ``[fins]``, ``[actuators]`` into ``values``."""
    dt = table("damping")
    values.update(
        time_constant_surge=dt.float("time_constant_surge_s", positive=True, unit="s"),
        time_constant_sway=dt.float("time_constant_sway_s", positive=True, unit="s"),
        time_constant_yaw=dt.float("time_constant_yaw_s", positive=True, unit="s"),
        damping_ratio_roll=dt.float("damping_ratio_roll", nonnegative=True),
        damping_ratio_pitch=dt.float("damping_ratio_pitch", nonnegative=True),
        surge_damping_fade=dt.float("surge_damping_fade_s_m", nonnegative=True, unit="s/m"),
    )
    dt.finish()

    pt = table("propeller")
    values.update(
        prop_diameter=pt.float("diameter_m", positive=True, unit="m"),
        thrust_deduction=pt.float("thrust_deduction", nonnegative=True, hi=1.0),
        advance_speed_ratio=pt.float("advance_speed_ratio", positive=True, hi=1.0),
        advance_ratio_max=pt.float("advance_ratio_max", positive=True),
        KT_0=pt.float("KT_0"),
        KQ_0=pt.float("KQ_0"),
        KT_max=pt.float("KT_max"),
        KQ_max=pt.float("KQ_max"),
        prop_roll_moment_scale=pt.float("roll_moment_scale", nonnegative=True),
    )
    pt.finish()

    ft = table("fins")
    values.update(
        rudder_area=ft.float("rudder_area_m2", positive=True, unit="m^2"),
        stern_plane_area=ft.float("stern_plane_area_m2", positive=True, unit="m^2"),
        rudder_lift_coefficient=ft.float("rudder_lift_coefficient"),
        stern_plane_lift_coefficient=ft.float("stern_plane_lift_coefficient"),
    )
    ft.finish()

    at = table("actuators")
    values.update(
        max_fin_deg=at.float("max_fin_deg", positive=True, hi=90.0, unit="deg"),
        max_rpm=at.float("max_rpm", positive=True, unit="rpm"),
    )
    at.finish()


def _read_tables(top: TableReader) -> tuple[dict[str, Any], list[tuple[str, str]]]:
    values: dict[str, Any] = {}
    sources: list[tuple[str, str]] = []

    def table(name: str) -> TableReader:
        t = top.table(name)
        sources.append((name, t.str("source")))
        return t

    _read_body_tables(table, values)
    _read_actuation_tables(table, values)
    return values, sources


def fossen_matrix_vehicle_from_dict(data: dict[str, Any], where: str) -> FossenMatrixVehicle:
    """Build a :class:`FossenMatrixVehicle` from parsed TOML (strict; ``where`` names the file)."""
    top = TableReader(data, where)
    vt = top.table("vehicle")
    name = vt.str("name")
    vt.str("family", choices=(FAMILY,))
    description = vt.str("description")
    source = vt.str("source")
    vt.finish()
    values, sources = _read_tables(top)
    top.finish()
    return FossenMatrixVehicle(
        name=name, description=description, source=source, sources=tuple(sources), path=where, **values
    )


def builtin_fossen_matrix_vehicles() -> tuple[str, ...]:
    """Names of the shipped vehicles of this family."""
    return tuple(sorted(_BUILTIN))


def load_fossen_matrix_vehicle(name_or_path: str | Path = "remus100-mss") -> FossenMatrixVehicle:
    """Load a vehicle of the Fossen matrix-form family by built-in name or TOML path.

    Raises
    ------
    ConfigError
        Unknown name, unreadable file, or any problem in the file (naming the table and key).
    """
    key = str(name_or_path)
    if key in _BUILTIN:
        text = resources.files(_DATA).joinpath(_BUILTIN[key]).read_text(encoding="utf-8")
        data = tomllib.loads(text)
        where = key
    else:
        path = Path(name_or_path)
        if path.suffix != ".toml" and not path.exists():
            raise ConfigError(
                f"unknown vehicle '{key}'; built-in: {', '.join(sorted(_BUILTIN))}, or give a path to a .toml file"
            )
        data = read_toml(path)
        where = str(path)
    return fossen_matrix_vehicle_from_dict(data, where)
