"""The actuator-aware law ``constrained`` allocating to the REMUS 100 (Fossen matrix-form plant).

The controller is :class:`auvtrack.control.constrained.ConstrainedController` (one class for every
plant family); this module registers the REMUS family's setup (``fossen-matrix``).  The law is
:mod:`auvtrack.control.constrained_kernel`, unchanged; only its allocation differs
(:func:`auvtrack.control.remus_allocation.allocate_remus`, picked by the type of the propeller
record :class:`~auvtrack.control.remus_allocation.RemusPropeller`).  Its gains come from the same
rule as on the NPS AUV II (``control/data/constrained_gains.toml``, docs/controller.md section 10)
with the actuator time constant of ``control/data/constrained_remus100.toml`` (MSS remus100.m has
no actuator dynamics to read it from).  The law's model (6) is a REMUS design model
(``remus100-design`` or a perturbed copy).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..config import TableReader, read_toml
from ..errors import ConfigError
from ..models.paper import PaperParams
from ..models.remus100 import Remus100Params, remus100_params
from ..vehicles import Environment
from .constrained import ConstrainedRule, PlantAllocation, register_plant_setup
from .remus_allocation import RemusLimits, RemusPropeller, remus_rpm_for_thrust, remus_thrust

__all__ = ["load_remus_time_constant", "remus_propeller_record", "top_speed"]


def load_remus_time_constant(path: str | Path | None = None) -> float:
    """The actuator time constant [s] of ``constrained_remus100.toml`` (default: the shipped file)."""
    if path is None:
        ref = resources.files("auvtrack.control.data").joinpath("constrained_remus100.toml")
        with resources.as_file(ref) as p:
            data, where = read_toml(p), "constrained_remus100.toml"
    else:
        data, where = read_toml(path), str(path)
    top = TableReader(data, where)
    t = top.table("actuators")
    t.str("source")
    tc = t.float("time_constant_s", positive=True, unit="s")
    t.finish()
    top.finish()
    return tc


def remus_propeller_record(plant: Remus100Params, rule: ConstrainedRule, time_constant_s: float) -> RemusPropeller:
    """The plant and the law's own ranges: the plant's amplitudes, rates by the rule's fractions."""
    lim = rule.limits
    fm = plant.max_fin_rad
    nm = plant.max_rpm
    return RemusPropeller(
        plant=plant,
        limits=RemusLimits(
            max_fin_rad=fm,
            max_rpm=nm,
            fin_rate_rad_s=lim["fin_rate_fraction"] * fm / time_constant_s,
            shaft_rate_rpm_s=lim["shaft_rate_fraction"] * nm / time_constant_s,
        ),
    )


def top_speed(model: PaperParams, plant: Remus100Params) -> float:
    """Speed [m/s] at which full shaft thrust balances the design model's hull drag -r2 X_uu u^2
    (straight, level; bisection on [0.01, 20] m/s)."""
    if not model.r2_Xuu < 0.0:
        raise ConfigError(f"the design model's X_uu must be < 0 (drag), got r2 X_uu = {model.r2_Xuu!r}")

    def excess(u: float) -> float:
        return float(remus_thrust(plant.max_rpm, u, plant)) + model.r2_Xuu * u * u

    lo, hi = 0.01, 20.0
    if excess(lo) <= 0.0 or excess(hi) >= 0.0:
        raise ConfigError("no top speed in [0.01, 20] m/s: check the propeller data and the design model's X_uu")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if excess(mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _remus_setup(
    model: PaperParams,
    plant_vehicle: Any,
    plant_environment: Environment | None,
    rule: ConstrainedRule,
    time_constant_s: float | None,
) -> PlantAllocation:
    """The REMUS 100 (``models.remus100``): its propeller and fin records, the shipped time constant
    (``constrained_remus100.toml``) unless given; the first shaft command is the shaft speed whose
    thrust balances the design model's drag at the initial u (inside the shaft range)."""
    plant = remus100_params(plant_vehicle)
    tc = load_remus_time_constant() if time_constant_s is None else time_constant_s

    def initial_shaft_rpm(x: np.ndarray) -> float:
        u = float(x[0])
        U = float(np.linalg.norm(x[:3]))
        return float(np.clip(remus_rpm_for_thrust(-model.r2_Xuu * u * u, U, plant), -plant.max_rpm, plant.max_rpm))

    return PlantAllocation(
        propeller=remus_propeller_record(plant, rule, tc),
        time_constant_s=tc,
        top_speed_m_s=top_speed(model, plant),
        fin_max_rad=plant.max_fin_rad,
        initial_shaft_rpm=initial_shaft_rpm,
    )


register_plant_setup("fossen-matrix", _remus_setup)
