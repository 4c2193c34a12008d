"""The simulator: fixed-step RK4 with zero-order-hold inputs (the controller is sampled once per
step), fin saturation and rate limit, run statuses, numba or numpy backend, and batches.

An adaptive scipy integrator (``integrate_adaptive()``) is provided for cross-checks.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import time
from collections.abc import Callable
from typing import Any, Concatenate, ParamSpec

import numpy as np

from ..errors import ConfigError, SimulationError
from ..models.paper import paper_params, paper_rhs
from ..vehicles import AnyVehicle, Environment, Vehicle, default_vehicle, load_environment, load_vehicle
from . import npsauv_plant as _npsauv_plant  # noqa: F401  (registers plant "npsauv")
from . import paper_plant as _paper_plant  # noqa: F401  (registers plant "paper")
from . import remus_plant as _remus_plant  # noqa: F401  (registers plant "remus100")
from ._common import (
    _MESSAGES,
    DEFAULT_DIVERGENCE_M,
    DEFAULT_MIN_SURGE_M_S,
    _grid,
    check_initial_state,
    controller_kernel_arguments,
    finish_run,
    sample_reference,
)
from .guards import OPEN_LOOP_MIN_SURGE_M_S, open_loop_message
from .options import Actuators, Guards, Output, Plant, option
from .plants import PlantDefinition, RunSetup, loop_kind_of, resolve_plant
from .result import SimulationResult, Status

__all__ = [
    "simulate",
    "integrate_adaptive",
    "sample_reference",
    "check_initial_state",
    "controller_kernel_arguments",
    "DEFAULT_MIN_SURGE_M_S",
    "DEFAULT_DIVERGENCE_M",
]

_BACKENDS = ("numba", "numpy")
_P = ParamSpec("_P")


def run_simulation(
    current: np.ndarray | None,
    initial_state: Any,
    *,
    duration: float,
    dt: float = 0.01,
    plant: str | Plant = "paper",
    controller: Any = None,
    reference: Any = None,
    inputs: Any = None,
    vehicle: AnyVehicle | None = None,
    environment: Environment | None = None,
    actuators: Actuators | None = None,
    guards: Guards | None = None,
    output: Output | None = None,
    backend: str = "numba",
) -> SimulationResult:
    """Simulate one vehicle with fixed-step RK4 and zero-order-hold inputs.

    Either open loop (``inputs``) or closed loop (``controller`` and ``reference``).  The plant and
    the closed loop are looked up in the registries of ``auvtrack.simulation.plants``: the plant by
    name, the loop by the controller's ``loop_kind`` (``"law"``, ``"constrained"``, ``"sampled"``).

    Parameters
    ----------
    initial_state : (12,) array
        ``[u, v, w, p, q, r, x, y, z, phi, theta, psi]`` [m/s, rad/s, m, rad], NED; the full NPS
        AUV II also takes (17,) (fin and shaft states appended; (12,) starts them at trim).
    duration, dt : float [s]
        Horizon (a whole number of steps) and step; the controller is sampled once per step
        (a ``sampled`` controller every ``h``, a whole number of steps).
    plant : str or Plant
        ``"paper"`` (model (6)), ``"full"`` (the full plant of the vehicle's family: the NPS AUV II,
        MSS npsauv.m, 17 states, for ``npsauv`` vehicles and ``vehicle=None``; the REMUS 100, MSS
        remus100.m, 12 states, inputs ``[delta_r, delta_s, n_rpm]``, for ``fossen-matrix`` vehicles such as
        ``load_any_vehicle("remus100-mss")``), a registered name, or ``Plant(name=..., variant=...)``
        (``variant="corrected"``: the sign-corrected npsauv.m, docs/models.md).
    controller
        A controller of ``auvtrack.control`` (``BacksteppingController``, ``PidLosController``,
        ``ConstrainedController``, the NMPC), naming its ``loop_kind``.
    reference
        A ``auvtrack.planning.Reference`` (anything with ``t``, ``state``, ``state_dot``, ``at``).
    inputs
        Open loop: paper plant (4,) constant ``[T, delta_r, delta_s, delta_b]``, (n_steps, 4), or callable
        t -> (4,); full plant the five actuator commands ``[delta_r, delta_s, delta_bp, delta_bs, n_rpm]``.
    vehicle, environment
        Plant parameters; default the plant's shipped vehicle and that vehicle's environment.
    actuators : Actuators, optional
        Fin saturation and rate limit (default: the vehicle's ``[actuators]``), full-plant shaft floor.
    guards : Guards, optional
        Run-status limits (pitch margin, minimum surge speed, divergence distance).
    output : Output, optional
        ``raise_on_failure`` (default True): raise ``SimulationError`` carrying the partial result
        when the run does not end OK.
    backend : {"numba", "numpy"}
        Compiled kernels or the same sources run as Python (identical to ~1e-12).

    Returns
    -------
    SimulationResult (``run_simulation(current, ...)``: first an (n+1, 3) NED grid current or None, ``RunSetup.current``)
    """
    act = option(actuators, Actuators, "actuators")
    grd = option(guards, Guards, "guards")
    out = option(output, Output, "output")
    if out.save_every != 1:
        raise ConfigError("Output.save_every applies to simulate_batch; simulate() stores every step (save_every=1)")
    definition, variant = resolve_plant(plant, vehicle)
    if backend not in _BACKENDS:
        raise ConfigError(f"backend must be 'numba' or 'numpy', got {backend!r}")
    definition.check_actuators(act)
    run_loop = _pick_loop(definition, controller, reference, inputs)
    closed = controller is not None
    setup = _setup(definition, variant, initial_state, closed, duration, dt, vehicle, environment, act, grd, backend)
    if current is not None:
        setup = dataclasses.replace(setup, current=current)
    wall0 = time.perf_counter()
    run = run_loop(setup)
    wall = time.perf_counter() - wall0
    return finish_run(setup, run, controller=controller, wall_time_s=wall, output=out)


def _without_grid_current(
    run: Callable[Concatenate[np.ndarray | None, _P], SimulationResult],
) -> Callable[_P, SimulationResult]:
    """``run`` with its first argument (the grid current) bound to None: the public ``simulate`` (its keywords are
    ``run_simulation``'s, written once; the signature shown by ``help`` and ``inspect`` is the same list)."""

    @functools.wraps(run)
    def simulate(*args: _P.args, **kwargs: _P.kwargs) -> SimulationResult:
        return run(None, *args, **kwargs)

    signature = inspect.signature(run)
    simulate.__signature__ = signature.replace(parameters=list(signature.parameters.values())[1:])  # type: ignore[attr-defined]
    simulate.__name__ = simulate.__qualname__ = "simulate"
    return simulate


simulate = _without_grid_current(run_simulation)


def _setup(
    definition: PlantDefinition,
    variant: str | None,
    initial_state: Any,
    closed: bool,
    duration: float,
    dt: float,
    vehicle: Any,
    environment: Any,
    actuators: Actuators,
    guards: Guards,
    backend: str,
) -> RunSetup:
    """Load the plant's defaults, build its parameters, check the initial state, the grid, the fin limits."""
    vehicle = vehicle or (definition.load_vehicle or load_vehicle)(definition.default_vehicle)
    if environment is None:
        default_water = definition.default_environment
        environment = default_water(vehicle) if default_water else load_environment(vehicle.default_environment)
    params = definition.params(vehicle, environment, variant)
    x0 = definition.initial_state(initial_state, closed, guards, params)
    t, n = _grid(duration, dt)
    limits = definition.fin_limits
    fin_limit, fin_rate = limits(actuators, vehicle) if limits else actuators.fin_limits(vehicle)
    return RunSetup(
        plant=definition,
        variant=variant,
        vehicle=vehicle,
        environment=environment,
        params=params,
        x0=x0,
        t=t,
        n=n,
        dt=dt,
        duration=duration,
        fin_limit=fin_limit,
        fin_rate=fin_rate,
        actuators=actuators,
        guards=guards,
        backend=backend,
    )


def _pick_loop(definition: PlantDefinition, controller: Any, reference: Any, inputs: Any) -> Callable[[RunSetup], Any]:
    """The registered loop of this run: the plant's open loop, or its closed loop of the controller's kind."""
    closed = controller is not None
    if closed == (inputs is not None):
        raise ConfigError("give either inputs (open loop) or controller and reference (closed loop)")
    if closed and reference is None:
        raise ConfigError("a controller needs a reference to track (see auvtrack.planning.plan)")
    if not closed:
        open_loop = definition.open_loop
        if open_loop is None:
            raise ConfigError(f"plant {definition.name!r} has no open loop; give a controller and a reference")
        return lambda s: open_loop(s, inputs)
    loop = definition.loop(loop_kind_of(controller))
    return lambda s: loop(s, controller, reference)


def integrate_adaptive(
    initial_state: Any,
    *,
    duration: float,
    inputs: Callable[[float], np.ndarray],
    vehicle: Vehicle | None = None,
    environment: Environment | None = None,
    t_eval: Any = None,
    rtol: float = 1e-11,
    atol: float = 1e-12,
    method: str = "DOP853",
    guards: Guards | None = None,
    output: Output | None = None,
) -> Any:
    """Reference integrator for cross-checks: scipy ``solve_ivp`` on model (6), open loop.

    ``inputs(t) -> (4,)`` is evaluated continuously (no hold).  Returns the scipy solution, with
    ``guard_status`` (a ``Status``) and ``guard_message`` added.  The open-loop run guards of
    ``auvtrack.simulation.guards`` are terminal events: singular attitude (``guards.pitch_margin_rad``)
    and surge below model (6)'s validity stop the integration; with ``output.raise_on_failure``
    (default) a ``SimulationError`` carrying the solution as ``partial_result`` is raised.
    """
    from scipy.integrate import solve_ivp

    pitch_margin_rad = option(guards, Guards, "guards").pitch_margin_rad
    raise_on_failure = option(output, Output, "output").raise_on_failure

    vehicle = vehicle or load_vehicle(default_vehicle())
    environment = environment or load_environment(vehicle.default_environment)
    P = paper_params(vehicle, environment)
    x0 = check_initial_state(initial_state, closed_loop=False, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=0.0)
    pitch_limit = math.pi / 2 - pitch_margin_rad

    def pitch_event(tt: float, x: np.ndarray) -> float:
        return float(pitch_limit - abs(x[10]))

    def surge_event(tt: float, x: np.ndarray) -> float:
        return float(x[0] - OPEN_LOOP_MIN_SURGE_M_S + (1e-300 if x[0] == OPEN_LOOP_MIN_SURGE_M_S else 0.0))

    events: tuple[Any, ...] = (pitch_event, surge_event)
    for ev in events:  # solve_ivp's terminal-event attributes
        ev.terminal = True
        ev.direction = -1
    sol = solve_ivp(
        lambda tt, x: paper_rhs(tt, x, np.asarray(inputs(tt), dtype=float), P),
        (0.0, duration),
        x0,
        method=method,
        rtol=rtol,
        atol=atol,
        t_eval=t_eval,
        dense_output=t_eval is None,
        events=events,
    )
    status = Status.OK
    t_stop, x_stop = float(duration), x0  # x_stop: the state a guard saw (unused when ok)
    if x0[0] < OPEN_LOOP_MIN_SURGE_M_S:  # already outside the model: no crossing to detect
        status, t_stop, x_stop = Status.SURGE_TOO_LOW, 0.0, x0
    elif sol.status == 1:  # a terminal event
        for ev, st in ((0, Status.SINGULAR_ATTITUDE), (1, Status.SURGE_TOO_LOW)):
            if len(sol.t_events[ev]):
                status, t_stop, x_stop = st, float(sol.t_events[ev][0]), sol.y_events[ev][0]
    elif not sol.success or not np.all(np.isfinite(sol.y)):
        status = Status.NONFINITE
        t_stop = float(sol.t[-1]) if len(sol.t) else 0.0
    if status is Status.NONFINITE:
        msg = _MESSAGES[status].format(t=t_stop) + (f" ({sol.message})" if not sol.success else "")
    else:
        msg = open_loop_message(
            status, t_stop, x_stop, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S
        )
    sol.guard_status = status
    sol.guard_message = msg
    if raise_on_failure and status is not Status.OK:
        raise SimulationError(f"adaptive integration stopped ({status.value}): {msg}", partial_result=sol)
    return sol
