"""REMUS 100 flies: the tracking laws on the REMUS design plant and on the full REMUS plant.

One experiment, "Sec. IV style" (docs/remus.md): the law's model (6) is the REMUS design model
with +10 % on every hydrodynamic coefficient (:class:`auvtrack.control.ParameterError`, as Sec. IV);
the vehicle starts off the reference by the Sec. IV initial errors scaled to the vehicle
(:func:`section_iv_scaled_error`, the one definition of the ``section-iv`` scaling); the
reference is planned on the (nominal) design model.  Plants:

* ``design``: model (6) with the nominal design coefficients (unlimited thrust, 20 deg fins),
  ``auvtrack.simulation.simulate(plant="paper")``;
* ``full``: the REMUS 100 of MSS ``remus100.m`` with its 20 deg / 1525 rpm saturation
  (:func:`auvtrack.simulation.remus_plant.simulate_fossen`).

Pure computations (no I/O): summaries are JSON-ready dicts.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..control import BacksteppingController, ParameterError, PidLosController, perturb_vehicle
from ..errors import ConfigError
from ..models.kinematics import wrap_angle
from .reproduction import initial_error

__all__ = [
    "PAPER_SCALE",
    "section_iv_scaled_error",
    "remus_controller",
    "run_remus",
    "REMUS_CONTROLLERS",
    "REMUS_PLANTS",
]

REMUS_CONTROLLERS = ("corrected", "pid-los", "constrained")
REMUS_PLANTS = ("design", "full")


def _paper_scale() -> tuple[float, float]:
    """(length [m], speed [m/s]) of the Sec. IV experiment: the paper vehicle's length and the
    speed along the paper helix (56a-c), sqrt((R w)^2 + z_rate^2)."""
    from ..planning import builtin_scenario

    sc = builtin_scenario("paper-helix")
    c = sc.curve
    return float(sc.vehicle.rigid_body.length_m), math.hypot(c.radius_m * c.angular_rate_rad_s, c.z_rate_m_s)


PAPER_SCALE = _paper_scale()
"""(5.3 m, 1.432 m/s): the NPS AUV II's length and its speed on the Sec. IV helix."""


def section_iv_scaled_error(length_m: float, speed_m_s: float, signs: str = "+") -> np.ndarray:
    """The ``section-iv`` initial error scaled to a vehicle (STATE_LABELS order, SI, rad).

    Sec. IV's magnitudes (``analysis.reproduction.SECTION_IV_INITIAL_ERROR``: 0.1, 0.01, 1e-3 m/s;
    0.3, 0.3, 0.2 m; 2 deg each) with the positions scaled by ``length_m / 5.3 m`` (vehicle length
    over the NPS AUV II's), the velocities by ``speed_m_s / 1.432 m/s`` (reference speed over the
    Sec. IV helix speed), the angles and rates unchanged.  For the NPS AUV II on the paper helix
    this is exactly the Sec. IV error.  ``signs`` as ``analysis.reproduction.initial_error``.
    """
    if not (math.isfinite(length_m) and length_m > 0.0 and math.isfinite(speed_m_s) and speed_m_s > 0.0):
        raise ConfigError(f"vehicle length and speed must be > 0, got {length_m!r} m, {speed_m_s!r} m/s")
    L0, U0 = PAPER_SCALE
    scale = np.ones(12)
    scale[0:3] = speed_m_s / U0
    scale[6:9] = length_m / L0
    e: np.ndarray = initial_error(signs) * scale
    return e


def remus_controller(
    name: str,
    design_vehicle: Any,
    design_environment: Any,
    plant_vehicle: Any,
    *,
    stage: str | None = None,
    parameter_error: ParameterError | None = None,
) -> Any:
    """The controller ``name`` designed on ``design_vehicle`` with ``parameter_error`` (default +10 %, Sec. IV);
    ``stage`` (``constrained`` only): a key of ``control.constrained.ABLATION_STAGES`` (default the law
    ``constrained``)."""
    cv = perturb_vehicle(design_vehicle, parameter_error or ParameterError())
    if name == "corrected":
        return BacksteppingController(vehicle=cv, environment=design_environment, variant="corrected")
    if name == "pid-los":
        return PidLosController(vehicle=cv, environment=design_environment)
    if name == "constrained":
        from ..control.constrained import ConstrainedController

        return ConstrainedController(
            vehicle=cv, environment=design_environment, plant_vehicle=plant_vehicle, stage=stage
        )
    raise ConfigError(f"unknown controller {name!r}; choose one of {', '.join(REMUS_CONTROLLERS)}")


def _simulate(plant: str, x0: np.ndarray, **kw: Any) -> Any:
    """The one place that calls the simulators (``simulate()`` for model (6), ``simulate_fossen`` for the REMUS)."""
    if plant == "design":
        from ..simulation import Actuators, Output, simulate

        fins = Actuators(fin_limit_rad=kw.pop("fin_limit_rad"))
        return simulate(x0, plant="paper", actuators=fins, output=Output(raise_on_failure=False), **kw)
    from ..simulation.remus_plant import simulate_fossen

    kw.pop("environment")
    kw.pop("fin_limit_rad")
    return simulate_fossen(x0, **kw)


def run_remus(
    controller_name: str,
    plant: str,
    reference: Any,
    *,
    design_vehicle: Any,
    design_environment: Any,
    plant_vehicle: Any,
    duration: float,
    dt: float,
    signs: str = "+",
    stage: str | None = None,
    backend: str = "numba",
    controller: Any = None,
    initial_error_vector: np.ndarray | None = None,
) -> tuple[Any, dict[str, Any]]:
    """One run: (SimulationResult, summary).  ``reference`` planned on the nominal design model.

    ``controller``: the law ``controller_name`` already built (default :func:`remus_controller`);
    ``initial_error_vector``: the initial state minus the reference's (default the scaled Sec. IV error)."""
    if plant not in REMUS_PLANTS:
        raise ConfigError(f"unknown plant {plant!r}; choose one of {', '.join(REMUS_PLANTS)}")
    if plant == "design" and controller_name == "constrained":
        raise ConfigError("constrained allocates to a plant's own actuators: run it on plant 'full'")
    if controller is None:
        controller = remus_controller(controller_name, design_vehicle, design_environment, plant_vehicle, stage=stage)
    ctrl = controller
    ref0 = np.asarray(reference.state[0], dtype=float)
    if initial_error_vector is None:
        e0 = section_iv_scaled_error(float(plant_vehicle.length), float(np.linalg.norm(ref0[0:3])), signs)
    else:
        e0 = np.asarray(initial_error_vector, dtype=float)
        if e0.shape != (12,) or not np.all(np.isfinite(e0)):
            raise ConfigError(f"initial error must be 12 finite numbers, got {e0!r}")
    fin = float(plant_vehicle.max_fin_rad)
    res = _simulate(
        plant,
        ref0 + e0,
        duration=duration,
        dt=dt,
        vehicle=design_vehicle if plant == "design" else plant_vehicle,
        environment=design_environment,
        controller=ctrl,
        reference=reference,
        fin_limit_rad=fin,
        backend=backend,
    )
    summary = summarize_remus(res, controller_name, plant, e0)
    if controller_name == "constrained":
        summary["stage"] = getattr(controller, "stage", stage)
    return res, summary


def summarize_remus(res: Any, controller_name: str, plant: str, e0: np.ndarray) -> dict[str, Any]:
    """Final and maximum errors, the largest commands, and how the run ended."""
    X = np.asarray(res.x)[:, :12]
    R = np.asarray(res.reference)
    epos = np.linalg.norm(X[:, 6:9] - R[:, 6:9], axis=1)
    eeul = np.degrees(np.abs(wrap_angle(X[:, 9:12] - R[:, 9:12])))
    last = len(res.t) - 1
    u = np.asarray(res.u)
    summary: dict[str, Any] = dict(
        controller=controller_name,
        plant=plant,
        status=res.status.value,
        message=res.message,
        t_end_s=float(res.t[-1]),
        final_position_error_m=float(epos[last]),
        final_euler_error_deg=float(np.linalg.norm(eeul[last])),
        max_position_error_m=float(np.nanmax(epos)),
        initial_error=[float(v) for v in e0],
    )
    if plant == "full":
        summary.update(
            max_abs_shaft_cmd_rpm=float(res.stats["max_abs_shaft_cmd_rpm"]),
            max_abs_fin_cmd_deg=float(res.stats["max_abs_fin_cmd_deg"]),
            saturated_samples=dict(
                rudder=int(res.stats["rudder_saturated_steps"]),
                stern=int(res.stats["stern_saturated_steps"]),
                shaft=int(res.stats["shaft_saturated_steps"]),
            ),
        )
    else:
        summary.update(
            max_abs_thrust_N=float(np.nanmax(np.abs(u[:, 0]))),
            max_abs_fin_cmd_deg=float(np.degrees(np.nanmax(np.abs(u[:, 1:3])))),
        )
    return summary
