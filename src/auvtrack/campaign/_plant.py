"""The plant a campaign flies, resolved through the simulator's plant registry (``simulation.plants``).

``[scenario] plant``:

* ``"paper"``: model (6) with ``vehicle`` (a paper6 vehicle), plant ``"paper"``'s batch loop;
* ``"full"``: the full plant registered for ``vehicle``'s model family (``plant="full"`` of
  ``simulate_batch``: the NPS AUV II of MSS npsauv.m, the REMUS 100 of MSS remus100.m, ...), its batch loop;
* ``"design"``: model (6) with the vehicle's design model ``design_vehicle`` as the plant.

Nothing here names a vehicle or a family: the registry picks the loop from the vehicle's family, the
actuator options a plant applies come from its registration (``actuator_fields``), its water from
``default_environment``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..vehicles import Environment, load_environment
from ._spec import CampaignSpec
from ._spec_vehicles import load_spec_vehicle

__all__ = ["CampaignPlant", "campaign_plant", "batch_options", "initial_error_scale"]


@dataclass(frozen=True)
class CampaignPlant:
    """What the runs of a campaign share: the simulator's plant name, the plant vehicle and water, the
    controllers' design model (before the run's parameter errors) and its water."""

    name: str
    definition: Any
    vehicle: Any
    environment: Environment
    design: Any
    design_environment: Environment


def campaign_plant(spec: CampaignSpec) -> CampaignPlant:
    """Load the spec's vehicles and resolve its plant in the registry (``simulation.plants.resolve_plant``)."""
    from ..simulation import plants
    from ..simulation import simulate as _registers  # noqa: F401  (imports the built-in plants)

    design = load_spec_vehicle(spec.design_vehicle, spec.base_dir)
    design_env = load_environment(spec.design_environment)
    if spec.plant == "design":
        definition, _ = plants.resolve_plant("paper", design)
        return CampaignPlant("paper", definition, design, design_env, design, design_env)
    vehicle = load_spec_vehicle(spec.vehicle, spec.base_dir)
    name = "full" if spec.plant == "full" else "paper"
    definition, _ = plants.resolve_plant(name, vehicle)
    if spec.environment:
        env = load_environment(spec.environment)
    elif definition.default_environment is not None:
        env = definition.default_environment(vehicle)
    else:
        env = load_environment(vehicle.default_environment)
    return CampaignPlant(name, definition, vehicle, env, design, design_env)


def batch_options(spec: CampaignSpec, plant: CampaignPlant, constrained: bool) -> dict[str, Any]:
    """``simulate_batch`` keywords of the spec's loop limits: only the ``Actuators`` fields the plant
    applies (a law that commands the actuators itself, ``constrained``, gets none)."""
    from ..simulation import Actuators, Guards

    fields = plant.definition.actuator_fields
    given: dict[str, float] = {}
    if not constrained:
        if "fin_limit_rad" in fields:
            given["fin_limit_rad"] = math.radians(spec.fin_limit_deg)
        if "fin_rate_limit_rad_s" in fields:
            given["fin_rate_limit_rad_s"] = math.radians(spec.fin_rate_limit_deg_s)
    return dict(
        plant=plant.name,
        actuators=Actuators(**given),
        guards=Guards(divergence_m=spec.divergence_m),
    )


def output(save_every: int) -> Any:
    from ..simulation import Output

    return Output(raise_on_failure=False, save_every=save_every)


def initial_error_scale(spec: CampaignSpec, plant: CampaignPlant, ref0: np.ndarray) -> np.ndarray:
    """(12,) factors on the sampled initial error: ones, or with ``scale_to_vehicle`` the Sec. IV scaling
    of ``analysis.remus_runs.section_iv_scaled_error`` (positions by the design vehicle's length over
    the NPS AUV II's 5.3 m, velocities by the reference's initial speed over the Sec. IV helix's 1.432 m/s)."""
    scale = np.ones(12)
    if not spec.initial_scale_to_vehicle:
        return scale
    from ..analysis.remus_runs import PAPER_SCALE

    L0, U0 = PAPER_SCALE
    scale[0:3] = float(np.linalg.norm(ref0[0:3])) / U0
    scale[6:9] = float(plant.design.rigid_body.length_m) / L0
    return scale
