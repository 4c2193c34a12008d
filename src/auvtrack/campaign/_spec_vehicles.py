"""Campaign spec: the vehicles of ``[scenario]`` (``vehicle``, ``design_vehicle``: shipped names or paths)
and the plant they resolve to in the simulator's registry; the loop's default fin limit."""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from typing import Any

from ..config import TableReader
from ..errors import ConfigError
from ..vehicles.registry import DESIGN_FAMILY, default_full_pair, default_vehicle

__all__ = ["vehicle_reference", "load_spec_vehicle", "plant_vehicles", "fin_default"]


def vehicle_reference(name: str, base_dir: Path | str, digests: dict[str, str] | None = None, key: str = "") -> str:
    """A shipped vehicle name as it is, else the path of a vehicle TOML relative to the campaign file
    (resolved against ``base_dir``; ConfigError when it does not exist); the file's digest goes into
    ``digests[key]`` (the spec hash covers the file)."""
    from ..vehicles.registry import SHIPPED_VEHICLES

    if name in SHIPPED_VEHICLES:
        return name
    path = (Path(base_dir) / name).resolve()
    if not path.is_file():
        from ..vehicles import shipped_vehicles

        raise ConfigError(
            f"vehicle {name!r} is neither a shipped vehicle ({', '.join(shipped_vehicles())}) nor a vehicle "
            "TOML file (paths are relative to the campaign file)"
        )
    if digests is not None:
        digests[key] = hashlib.sha256(path.read_bytes()).hexdigest()
    return str(path)


def load_spec_vehicle(name: str, base_dir: Path | str) -> Any:
    """The vehicle a spec names (``vehicle`` / ``design_vehicle``): shipped name or path, any family."""
    from ..vehicles import load_any_vehicle

    return load_any_vehicle(vehicle_reference(name, base_dir))


def _family(v: Any) -> str:
    from ..vehicles import vehicle_family_of

    return vehicle_family_of(v)


def plant_vehicles(ts: TableReader, plant: str, base_dir: Path, digests: dict[str, str]) -> dict[str, Any]:
    """``vehicle``, ``design_vehicle`` (checked: family, a registered plant with a batch loop) and
    their loaded objects."""
    given = ts.str("vehicle", None)
    # defaults are data (vehicles.registry): plant "full" flies the default full pair, else model (6)'s vehicle
    full_default, full_default_design = default_full_pair()
    vehicle = given if given is not None else (full_default if plant == "full" else default_vehicle())
    where = f"{ts.where}: key 'vehicle' = {vehicle!r}"
    try:
        pv = load_any_vehicle_ref(vehicle, base_dir, digests, "vehicle")
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    fam = _family(pv)
    if plant == "paper" and fam != DESIGN_FAMILY:
        raise ConfigError(
            f'{where} is of family {fam!r}, not a model (6) vehicle: use plant = "full" (its full plant) or '
            'plant = "design" (its model-(6) design model)'
        )
    definition = None
    if plant == "full":
        if fam == DESIGN_FAMILY:
            raise ConfigError(
                f'{where} is a model (6) vehicle (family {DESIGN_FAMILY}): it has no full plant; use plant = "paper"'
            )
        from ..simulation import plants as _plants
        from ..simulation import simulate as _registers  # noqa: F401  (registers the built-in plants)

        definition, _ = _plants.resolve_plant("full", pv)
        if definition.batch is None:
            raise ConfigError(f"{where}: its full plant {definition.name!r} has no batch loop")
    default_design = vehicle if fam == DESIGN_FAMILY else (full_default_design if given is None else None)
    design_vehicle = ts.str("design_vehicle", default_design)
    if design_vehicle is None:
        raise ConfigError(
            f"{ts.where}: key 'design_vehicle' is required for vehicle {vehicle!r} (family {fam}): the "
            "controllers' model (6); a shipped *-design vehicle, or the file written by "
            "`auvtrack design-model --vehicle VEHICLE --out FILE`"
        )
    try:
        dv = load_any_vehicle_ref(design_vehicle, base_dir, digests, "design_vehicle")
    except ConfigError as exc:
        raise ConfigError(f"{ts.where}: key 'design_vehicle' = {design_vehicle!r}: {exc}") from None
    if _family(dv) != DESIGN_FAMILY:
        raise ConfigError(
            f"{ts.where}: key 'design_vehicle' = {design_vehicle!r} is of family {_family(dv)!r}; the "
            f"controllers' model must be a model (6) vehicle (family {DESIGN_FAMILY})"
        )
    return dict(vehicle=vehicle, design_vehicle=design_vehicle, _pv=pv, _dv=dv, _plant=definition)


def load_any_vehicle_ref(name: str, base_dir: Path, digests: dict[str, str], key: str) -> Any:
    from ..vehicles import load_any_vehicle

    return load_any_vehicle(vehicle_reference(name, base_dir, digests, key))


def fin_default(plant: str, pv: Any, dv: Any, definition: Any) -> float:
    """The loop's fin limit [deg] when the spec gives none: 30 (model (6), the paper), else the plant
    vehicle's (the registered plant's ``fin_limits``)."""
    from ..simulation import Actuators

    if plant == "paper":
        return 30.0
    if plant == "design":
        return round(math.degrees(dv.actuators.fin_limit_rad), 9)
    hook = definition.fin_limits
    fin = hook(Actuators(), pv)[0] if hook else Actuators().fin_limits(pv)[0]
    return round(math.degrees(fin), 9)
