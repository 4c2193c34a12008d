"""What a controller designed on a derived model-(6) set does on the paper plant (issue #12 item 3).

The Sec. IV experiment (helix (56a-c), Sec. IV initial errors, 300 s) with the backstepping law
designed on a given coefficient set (``analysis.design_model``) instead of the paper's set with
10 % errors, flown on model (6) with the paper's NPS AUV II.  The derived set's differences from
the paper's coefficients are then the controller's parameter errors.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..control import BacksteppingController, load_gains
from ..vehicles import Environment, Vehicle, default_vehicle, load_environment, load_vehicle
from .metrics import tracking_errors
from .reproduction import initial_error, section_iv_reference

__all__ = ["run_design_on_paper_plant"]


def _simulate(x0: np.ndarray, ctrl: Any, ref: Any, plant: Vehicle, env: Environment, duration: float, dt: float) -> Any:
    """The one simulate() call of this module (its signature is changing; keep it here)."""
    from ..simulation import Actuators, Output, simulate

    return simulate(
        x0,
        duration=duration,
        dt=dt,
        plant="paper",
        vehicle=plant,
        environment=env,
        controller=ctrl,
        reference=ref,
        actuators=Actuators(fin_limit_rad=load_gains().fin_limit_rad),
        output=Output(raise_on_failure=False),
    )


def run_design_on_paper_plant(
    design: Vehicle,
    *,
    variant: str = "corrected",
    duration: float = 300.0,
    dt: float = 0.01,
    reference_mode: str = "paper",
) -> dict[str, Any]:
    """Sec. IV run: law ``variant`` designed on ``design`` (paper water), plant the paper's model (6).

    Returns a JSON-ready summary: status, final and maximum position error [m], final Euler error
    [deg], fin saturation fractions, and the controller's vehicle.
    """
    plant = load_vehicle(default_vehicle())
    env = load_environment("paper")
    ref = section_iv_reference(reference_mode, duration=duration, dt=dt)
    ctrl = BacksteppingController(vehicle=design, environment=env, gains=load_gains(), variant=variant)
    x0 = np.asarray(ref.state[0], dtype=float) + initial_error("+")
    res = _simulate(x0, ctrl, ref, plant, env, duration, dt)
    X = np.asarray(res.x)[:, :12]
    R = np.asarray(res.reference)[:, :12]
    Uc = np.asarray(res.u_cmd)[:, :4]
    epos, eeul = tracking_errors(X, R)
    finite = np.isfinite(epos)
    last = int(np.nonzero(finite)[0][-1]) if finite.any() else 0
    fin = load_gains().fin_limit_rad
    return {
        "controller_vehicle": design.name,
        "variant": variant,
        "plant": "paper (model (6), nps-auv-ii-paper, rho = 1000)",
        "status": res.status.value,
        "t_end_s": float(np.asarray(res.t)[last]),
        "final_position_error_m": float(epos[last]),
        "max_position_error_m": float(np.nanmax(epos)),
        "final_euler_error_deg": float(np.linalg.norm(eeul[last])),
        "rudder_saturated_fraction": float(np.mean(np.abs(Uc[: last + 1, 1]) > fin)),
        "stern_saturated_fraction": float(np.mean(np.abs(Uc[: last + 1, 2]) > fin)),
        "fin_limit_deg": math.degrees(fin),
    }
