"""A vehicle flown with its own full plant (the REMUS 100 today): the tracking laws on its design plant and on
its full plant, one experiment for every such vehicle.

One experiment, "Sec. IV style" (docs/remus.md): the law's model (6) is the vehicle's design model
with +10 % on every hydrodynamic coefficient (:class:`auvtrack.control.ParameterError`, as Sec. IV);
the vehicle starts off the reference by the Sec. IV initial errors scaled to the vehicle
(:func:`section_iv_scaled_error`, the one definition of the ``section-iv`` scaling); the
reference is planned on the (nominal) design model.  Plants (:data:`EXPERIMENT_PLANTS`):

* ``design``: model (6) with the nominal design coefficients (unlimited thrust, the plant's fin limit),
  registered plant ``paper``;
* ``full``: the full plant the plant registry holds for the vehicle's model family
  (``auvtrack.simulation.plants``; for the REMUS 100 the MSS ``remus100.m`` with its 20 deg / 1525 rpm saturation).

Nothing here names a vehicle or a family: the plant is looked up in the registry, the vehicle's length and fin
limit in its design-model plant adapter (``analysis._design_plants``), the controllers in
:data:`CONTROLLER_BUILDERS`.  Pure computations (no I/O): summaries are JSON-ready dicts.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from ..control import BacksteppingController, ParameterError, PidLosController, perturb_vehicle
from ..errors import ConfigError
from .metrics import tracking_errors
from .reproduction import initial_error

__all__ = [
    "PAPER_SCALE",
    "section_iv_scaled_error",
    "plant_vehicle_controller",
    "run_plant_vehicle",
    "summarize_run",
    "CONTROLLERS",
    "CONTROLLER_BUILDERS",
    "EXPERIMENT_PLANTS",
    "ExperimentPlant",
    "remus_controller",
    "run_remus",
    "summarize_remus",
    "REMUS_CONTROLLERS",
    "REMUS_PLANTS",
]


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


def plant_scale(plant_vehicle: Any) -> tuple[float, float]:
    """(length [m], fin amplitude limit [rad]) of a plant vehicle of any family (its plant adapter's)."""
    from ._design_plants import plant_adapter

    adapter = plant_adapter(plant_vehicle, None)
    return float(adapter.rigid_body.length_m), float(adapter.fin_limit_rad)


def _corrected(cv: Any, env: Any, plant_vehicle: Any, stage: str | None) -> Any:
    return BacksteppingController(vehicle=cv, environment=env, variant="corrected")


def _pid_los(cv: Any, env: Any, plant_vehicle: Any, stage: str | None) -> Any:
    return PidLosController(vehicle=cv, environment=env)


def _constrained(cv: Any, env: Any, plant_vehicle: Any, stage: str | None) -> Any:
    from ..control.constrained import ConstrainedController

    return ConstrainedController(vehicle=cv, environment=env, plant_vehicle=plant_vehicle, stage=stage)


CONTROLLER_BUILDERS: dict[str, Callable[[Any, Any, Any, str | None], Any]] = {
    "corrected": _corrected,
    "pid-los": _pid_los,
    "constrained": _constrained,
}
"""Controller name -> builder(perturbed design vehicle, design environment, plant vehicle, stage)."""
CONTROLLERS = tuple(CONTROLLER_BUILDERS)


def plant_vehicle_controller(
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
    if name not in CONTROLLER_BUILDERS:
        raise ConfigError(f"unknown controller {name!r}; choose one of {', '.join(CONTROLLERS)}")
    cv = perturb_vehicle(design_vehicle, parameter_error or ParameterError())
    return CONTROLLER_BUILDERS[name](cv, design_environment, plant_vehicle, stage)


class ExperimentPlant(NamedTuple):
    """One plant of the experiment: the registered plant it runs (``"full"``: the full plant of the plant
    vehicle's family), whether it flies the design vehicle (else the plant vehicle), and whether its loop takes
    the fin limit as ``Actuators(fin_limit_rad=...)`` (else the vehicle file's) and a grid current."""

    registered: str
    flies_design: bool
    fin_actuator: bool
    grid_current: bool


EXPERIMENT_PLANTS: dict[str, ExperimentPlant] = {
    "design": ExperimentPlant("paper", flies_design=True, fin_actuator=True, grid_current=False),
    "full": ExperimentPlant("full", flies_design=False, fin_actuator=False, grid_current=True),
}
"""Experiment plant name -> what it runs (``auvtrack simulate --plant design|full``)."""
PLANTS = tuple(EXPERIMENT_PLANTS)


def _simulate(ep: ExperimentPlant, x0: np.ndarray, current: Any, **kw: Any) -> Any:
    """The one place that calls the simulator: ``run_simulation`` of the registered plant ``ep`` (a grid
    ``current`` (n+1, 3) to the plants that take one; a constant one goes into the environment)."""
    import dataclasses

    from ..simulation import Actuators, Output
    from ..simulation.simulate import run_simulation

    fin = kw.pop("fin_limit_rad")
    env = kw.pop("environment")
    actuators = Actuators(fin_limit_rad=fin) if ep.fin_actuator else None
    if not ep.flies_design:
        env = None  # the plant vehicle's own water
    grid = None
    if current is not None:
        if ep.grid_current:
            grid = current
        else:
            env = dataclasses.replace(env, current_ned_m_s=np.asarray(current[0], dtype=float))
    return run_simulation(
        grid, x0, plant=ep.registered, environment=env, actuators=actuators, output=Output(raise_on_failure=False),
        **kw,
    )  # fmt: skip


def _experiment_plant(plant: str, controller_name: str, current: Any) -> ExperimentPlant:
    if plant not in EXPERIMENT_PLANTS:
        raise ConfigError(f"unknown plant {plant!r}; choose one of {', '.join(PLANTS)}")
    ep = EXPERIMENT_PLANTS[plant]
    if ep.flies_design and controller_name == "constrained":
        raise ConfigError("constrained allocates to a plant's own actuators: run it on plant 'full'")
    if current is not None and not ep.grid_current and np.any(current != current[0]):
        raise ConfigError(
            f"plant {plant!r} ({ep.registered}) takes a constant current only; a time-varying (Gauss-Markov) "
            "current needs plant 'full'"
        )
    return ep


def run_plant_vehicle(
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
    current: np.ndarray | None = None,
) -> tuple[Any, dict[str, Any]]:
    """One run: (SimulationResult, summary).  ``reference`` planned on the nominal design model.

    ``controller``: the law ``controller_name`` already built (default :func:`plant_vehicle_controller`);
    ``initial_error_vector``: the initial state minus the reference's (default the scaled Sec. IV error);
    ``current``: None (still water) or the plant's (n+1, 3) NED current [m/s] on the run's grid (a time-varying
    one on plant ``full`` only)."""
    ep = _experiment_plant(plant, controller_name, current)
    if controller is None:
        controller = plant_vehicle_controller(
            controller_name, design_vehicle, design_environment, plant_vehicle, stage=stage
        )
    ref0 = np.asarray(reference.state[0], dtype=float)
    length, fin = plant_scale(plant_vehicle)
    if initial_error_vector is None:
        e0 = section_iv_scaled_error(length, float(np.linalg.norm(ref0[0:3])), signs)
    else:
        e0 = np.asarray(initial_error_vector, dtype=float)
        if e0.shape != (12,) or not np.all(np.isfinite(e0)):
            raise ConfigError(f"initial error must be 12 finite numbers, got {e0!r}")
    res = _simulate(
        ep,
        ref0 + e0,
        current,
        duration=duration,
        dt=dt,
        vehicle=design_vehicle if ep.flies_design else plant_vehicle,
        environment=design_environment,
        controller=controller,
        reference=reference,
        fin_limit_rad=fin,
        backend=backend,
    )
    summary = summarize_run(res, controller_name, plant, e0)
    if controller_name == "constrained":
        summary["stage"] = getattr(controller, "stage", stage)
    return res, summary


def summarize_run(res: Any, controller_name: str, plant: str, e0: np.ndarray) -> dict[str, Any]:
    """Final and maximum errors, the largest commands, and how the run ended (a plant that reports its shaft
    commands in ``stats``: those and the saturated samples; model (6): the thrust)."""
    X = np.asarray(res.x)[:, :12]
    R = np.asarray(res.reference)
    epos, eeul = tracking_errors(X, R)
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
    if "max_abs_shaft_cmd_rpm" in res.stats:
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


# Session-4 names, kept for their callers (tests, analysis.path_following_tracker, examples/remus_flies.py).
remus_controller = plant_vehicle_controller
run_remus = run_plant_vehicle
summarize_remus = summarize_run
REMUS_CONTROLLERS = CONTROLLERS
REMUS_PLANTS = PLANTS
