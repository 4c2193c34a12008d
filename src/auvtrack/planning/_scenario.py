"""Scenario files: a curve, its timing and the planning options, in strict TOML.

The format is documented in ``docs/planning.md`` ("Scenario file reference"); one
example per curve kind is in ``examples/``.  Unknown keys are errors that name the
key and the allowed ones (``auvtrack.config.TableReader``).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from ..config import TableReader, read_toml
from ..errors import ConfigError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..vehicles import (
    DESIGN_FAMILY,
    Environment,
    Vehicle,
    default_full_vehicle,
    default_vehicle,
    full_vehicle_of_design,
    load_any_vehicle,
    load_environment,
    load_vehicle,
    vehicle_family_of,
)
from ._curves import Curve, Helix, Path, Sinusoid, StraightLine, WaypointSpline
from ._full import full_plant_vehicle
from ._planner import DEFAULT_PLAN_MIN_SURGE_M_S, MODES, PLANTS, Reference, plan
from ._timing import ConstantSpeed, SpeedProfile, TimingLaw
from ._waypoint_path import TurnedWaypointPath

__all__ = [
    "Scenario",
    "load_scenario",
    "scenario_from_dict",
    "builtin_scenario",
    "builtin_scenarios",
    "CURVE_KINDS",
    "TIMING_KINDS",
]

_DATA = "auvtrack.planning.data"
_BUILTIN = {"paper-helix": "paper-helix.toml", "remus-helix": "remus-helix.toml"}
CURVE_KINDS = ("helix", "line", "sinusoid", "spline", "waypoint-turns")
TIMING_KINDS = ("constant-speed", "speed-profile")
_PATH_KINDS = ("line", "spline", "waypoint-turns")


@dataclass(frozen=True, slots=True, kw_only=True)
class Scenario:
    """A planning scenario: curve (+ timing law for paths), vehicle, environment and plan options.

    Attributes
    ----------
    name, description, source : str
    curve : Helix | Sinusoid | StraightLine | WaypointSpline
    timing : ConstantSpeed | SpeedProfile | None
        Required for the path kinds (line, spline), None for helix and sinusoid.
    mode : {"paper", "consistent"}
    duration_s, dt_s : float [s]
    vehicle : Vehicle
    environment : Environment
    fin_limit_rad : float | None
        None: the vehicle's fin limit.
    pitch_margin_rad, min_surge_m_s : float
    thrust_limit_N : float | None
    plant : {"paper", "full"}
        The plant the reference is consistent with (``plan(plant=...)``).
    plant_vehicle : str
        ``[scenario] vehicle``: the vehicle that flies the scenario (its full plant, e.g.
        ``remus100-mss``); empty when not named.  Planning uses ``vehicle`` (model (6)).
    """

    name: str
    curve: Any
    timing: Any
    mode: str
    duration_s: float
    dt_s: float
    vehicle: Vehicle
    environment: Environment
    fin_limit_rad: float | None = None
    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD
    min_surge_m_s: float = DEFAULT_PLAN_MIN_SURGE_M_S
    thrust_limit_N: float | None = None
    description: str = ""
    source: str = ""
    plant: str = "paper"
    plant_vehicle: str = ""

    def plan(
        self,
        *,
        mode: str | None = None,
        duration: float | None = None,
        dt: float | None = None,
        plant: str | None = None,
        backend: str = "numba",
    ) -> Reference:
        """Run ``auvtrack.planning.plan()`` with this scenario, optionally overriding mode, duration, dt, plant.

        ``plant="full"`` plans for the scenario vehicle's full plant; the paper vehicle
        (``nps-auv-ii-paper``, model (6) only) is flown as ``nps-auv-ii-mss`` in its own water (rho = 1025),
        keeping the scenario's current, as ``reproduce --plant full`` does.
        """
        plant = self.plant if plant is None else plant
        vehicle, environment = self.vehicle, self.environment
        if plant == "full":
            vehicle, environment = _full_plant_vehicle(vehicle, environment, self.plant_vehicle)
        return plan(
            self.curve,
            mode=self.mode if mode is None else mode,
            duration=self.duration_s if duration is None else duration,
            dt=self.dt_s if dt is None else dt,
            vehicle=vehicle,
            environment=environment,
            plant=plant,
            backend=backend,
            timing=self.timing,
            fin_limit_rad=self.fin_limit_rad,
            pitch_margin_rad=self.pitch_margin_rad,
            min_surge_m_s=self.min_surge_m_s,
            thrust_limit_N=self.thrust_limit_N,
        )


def _full_plant_vehicle(vehicle: Vehicle, environment: Environment, plant_vehicle: str = "") -> tuple[Any, Environment]:
    """The vehicle and water of the full plant for ``plant="full"`` (``Scenario.plan``): the scenario's
    ``[scenario] vehicle`` when it has a full plant (e.g. remus100-mss), else as below."""
    if plant_vehicle and vehicle_family_of(load_any_vehicle(plant_vehicle)) != DESIGN_FAMILY:
        return full_plant_vehicle(plant_vehicle, environment.current_ned_m_s)
    if vehicle.propulsion is not None:
        return vehicle, environment
    full_name = full_vehicle_of_design(vehicle.name)  # data: vehicles.registry.DEFAULT_DESIGN_VEHICLES
    if full_name is None:
        raise ConfigError(
            f"plant='full': vehicle '{vehicle.name}' has no full plant ([propulsion] and [crossflow] tables); "
            f"plan it with plant='paper' or give a full-plant vehicle (e.g. {default_full_vehicle()})"
        )
    full = load_vehicle(full_name)
    water = load_environment(full.default_environment, current_ned_m_s=environment.current_ned_m_s)
    return full, water


def _waypoints(t: TableReader, key: str) -> np.ndarray:
    raw = t.raw(key)
    ok = (
        isinstance(raw, list)
        and len(raw) >= 3
        and all(
            isinstance(r, list)
            and len(r) == 3
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in r)
            for r in raw
        )
    )
    if not ok:
        raise ConfigError(
            f"{t.where}: key '{key}' must be a list of at least 3 points [x, y, z] in m (NED), got {raw!r}"
        )
    arr = np.array(raw, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{t.where}: key '{key}' must be finite")
    return arr


def _v3(t: TableReader, key: str, default: Any = ..., *, unit: str = "") -> tuple[float, float, float]:
    """A 3-vector key (NED, metres or a direction)."""
    v = t.vector(key, 3, default, unit=unit)
    return float(v[0]), float(v[1]), float(v[2])


def _curve(t: TableReader) -> Any:
    kind = t.str("kind", choices=CURVE_KINDS)
    c: Curve | Path
    if kind == "helix":
        c = Helix(
            radius_m=t.float("radius_m", positive=True, unit="m"),
            angular_rate_rad_s=t.float("angular_rate_rad_s", positive=True, unit="rad/s"),
            z_rate_m_s=t.float("z_rate_m_s", 0.0, unit="m/s"),
            start_phase_rad=math.radians(t.float("start_phase_deg", 0.0, unit="deg")),
            sense=t.str("sense", "starboard", choices=("starboard", "port")),
            center_m=_v3(t, "center_m", (0.0, 0.0, 0.0), unit="m"),
        )
    elif kind == "line":
        c = StraightLine(start_m=_v3(t, "start_m", (0.0, 0.0, 0.0), unit="m"), direction=_v3(t, "direction"))
    elif kind == "sinusoid":
        c = Sinusoid(
            axial_speed_m_s=t.float("axial_speed_m_s", positive=True, unit="m/s"),
            amplitude_m=t.float("amplitude_m", nonnegative=True, unit="m"),
            period_s=t.float("period_s", positive=True, unit="s"),
            plane=t.str("plane", "horizontal", choices=("horizontal", "vertical")),
            start_m=_v3(t, "start_m", (0.0, 0.0, 0.0), unit="m"),
            direction=_v3(t, "direction", (1.0, 0.0, 0.0)),
            phase_rad=math.radians(t.float("phase_deg", 0.0, unit="deg")),
        )
    elif kind == "waypoint-turns":
        c = TurnedWaypointPath(
            _waypoints(t, "waypoints_m"),
            turn_radius_m=t.float("turn_radius_m", positive=True, unit="m"),
            transition_length_m=t.float("transition_length_m", positive=True, unit="m"),
            vertical_blend_m=t.float("vertical_blend_m", positive=True, unit="m"),
        )
    else:
        c = WaypointSpline(_waypoints(t, "waypoints_m"))
    t.finish()
    return kind, c


def _timing(t: TableReader) -> Any:
    kind = t.str("kind", choices=TIMING_KINDS)
    law: TimingLaw
    if kind == "constant-speed":
        law = ConstantSpeed(
            speed_m_s=t.float("speed_m_s", positive=True, unit="m/s"),
            start_m=t.float("start_m", 0.0, nonnegative=True, unit="m"),
        )
    else:
        times = t.raw("change_times_s")
        speeds = t.raw("speeds_m_s")
        for key, val in (("change_times_s", times), ("speeds_m_s", speeds)):
            if not isinstance(val, list) or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in val):
                raise ConfigError(f"{t.where}: key '{key}' must be a list of numbers, got {val!r}")
        law = SpeedProfile(
            initial_speed_m_s=t.float("initial_speed_m_s", positive=True, unit="m/s"),
            change_times_s=tuple(times),
            speeds_m_s=tuple(speeds),
            max_acceleration_m_s2=t.float("max_acceleration_m_s2", positive=True, unit="m/s^2"),
            start_m=t.float("start_m", 0.0, nonnegative=True, unit="m"),
        )
    t.finish()
    return law


def scenario_from_dict(data: dict, where: str, *, base_dir: FsPath | None = None) -> Scenario:
    """Build a ``Scenario`` from parsed TOML (strict; see ``docs/planning.md``).

    ``base_dir`` resolves a relative vehicle file path (``vehicle = "my_auv.toml"``).
    """
    top = TableReader(data, where)
    st = top.table("scenario")
    name = st.str("name")
    description = st.str("description", "")
    source = st.str("source", "")
    plant_vehicle = st.str("vehicle", "")
    st.finish()
    kind, curve = _curve(top.table("curve"))
    timing = None
    if kind in _PATH_KINDS:
        if not top.has("timing"):
            raise ConfigError(
                f"{where}: curve kind '{kind}' is parametrised by arc length and needs a [timing] "
                f"table (kind = one of {list(TIMING_KINDS)})"
            )
        timing = _timing(top.table("timing"))
    elif top.has("timing"):
        raise ConfigError(
            f"{where}: curve kind '{kind}' has its own timing; remove the [timing] table "
            f"(it is only for {', '.join(_PATH_KINDS)})"
        )
    pt = top.table("plan")
    mode = pt.str("mode", "paper", choices=MODES)
    plant = pt.str("plant", "paper", choices=PLANTS)
    duration = pt.float("duration_s", positive=True, unit="s")
    dt = pt.float("dt_s", positive=True, unit="s")
    vname = pt.str("vehicle", default_vehicle())
    if vname.endswith(".toml") and base_dir is not None and not FsPath(vname).is_absolute():
        vname = str(base_dir / vname)
    vehicle = load_vehicle(vname)
    environment = load_environment(pt.str("environment", vehicle.default_environment))
    fin = pt.float("fin_limit_deg", None, positive=True, hi=90.0, unit="deg")
    margin = pt.float("pitch_margin_deg", math.degrees(DEFAULT_PITCH_MARGIN_RAD), nonnegative=True, hi=89.0, unit="deg")
    min_surge = pt.float("min_surge_m_s", DEFAULT_PLAN_MIN_SURGE_M_S, nonnegative=True, unit="m/s")
    thrust = pt.float("thrust_limit_N", None, positive=True, unit="N")
    pt.finish()
    top.finish()
    return Scenario(
        name=name,
        curve=curve,
        timing=timing,
        mode=mode,
        duration_s=duration,
        dt_s=dt,
        vehicle=vehicle,
        environment=environment,
        fin_limit_rad=None if fin is None else math.radians(fin),
        pitch_margin_rad=math.radians(margin),
        min_surge_m_s=min_surge,
        thrust_limit_N=thrust,
        plant=plant,
        description=description,
        source=source,
        plant_vehicle=plant_vehicle,
    )


def load_scenario(path: str | FsPath) -> Scenario:
    """Load a scenario TOML file.

    Raises
    ------
    ConfigError
        Naming the file, the table and key, and what was expected.
    """
    path = FsPath(path)
    data = read_toml(path)
    return scenario_from_dict(data, str(path), base_dir=path.parent)


def builtin_scenarios() -> tuple[str, ...]:
    """Names of the shipped scenarios."""
    return tuple(sorted(_BUILTIN))


def builtin_scenario(name: str) -> Scenario:
    """A shipped scenario by name, e.g. ``"paper-helix"`` (56a-c)."""
    if name not in _BUILTIN:
        raise ConfigError(f"unknown built-in scenario '{name}'; built-in: {', '.join(builtin_scenarios())}")
    text = resources.files(_DATA).joinpath(_BUILTIN[name]).read_text(encoding="utf-8")
    return scenario_from_dict(tomllib.loads(text), f"built-in scenario '{name}'")
