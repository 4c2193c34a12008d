"""The simulator: fixed-step RK4 with zero-order-hold inputs (the controller is sampled once per
step), fin saturation and rate limit, run statuses, numba or numpy backend, and batches.

An adaptive scipy integrator (``integrate_adaptive()``) is provided for cross-checks.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import ConfigError, SimulationError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.paper import INPUT_LABELS, STATE_LABELS, paper_params, paper_rhs
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from ._common import (
    _MESSAGES,
    DEFAULT_DIVERGENCE_M,
    DEFAULT_MIN_SURGE_M_S,
    _closed_loop_numpy,
    _grid,
    _inputs_array,
    _numpy_rk4,
    _saturate_open_loop,
    _status_message,
    check_initial_state,
    controller_kernel_arguments,
    sample_reference,
)
from .full import simulate_full
from .guards import OPEN_LOOP_MIN_SURGE_M_S, first_violation, open_loop_message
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


def simulate(
    initial_state,
    *,
    duration: float,
    dt: float = 0.01,
    plant: str = "paper",
    vehicle: Vehicle | None = None,
    environment: Environment | None = None,
    controller=None,
    reference=None,
    inputs=None,
    fin_limit_rad: float | None = None,
    fin_rate_limit_rad_s: float | None = None,
    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
    min_surge_m_s: float = DEFAULT_MIN_SURGE_M_S,
    divergence_m: float = DEFAULT_DIVERGENCE_M,
    backend: str = "numba",
    raise_on_failure: bool = True,
    plant_variant: str = "mss",
) -> SimulationResult:
    """Simulate one vehicle with fixed-step RK4 and zero-order-hold inputs.

    Either open loop (``inputs``) or closed loop (``controller`` and ``reference``).

    Parameters
    ----------
    initial_state : (12,) array
        ``[u, v, w, p, q, r, x, y, z, phi, theta, psi]`` [m/s, rad/s, m, rad], NED.
    duration, dt : float [s]
        Horizon (a whole number of steps) and step; the controller is sampled once per step.
    plant : {"paper", "full"}
        Model (6), or the full NPS AUV II (MSS npsauv.m, 17 states; see
        ``auvtrack.simulation.full.simulate_full()`` for its state and inputs).
    vehicle, environment
        Plant parameters; default the paper's NPS AUV II and rho = 1000 kg/m^3.
    controller
        A controller such as ``auvtrack.control.BacksteppingController`` (``kernel_arguments()``:
        its state, ``cparams`` and named gains record for the kernels; Python backend
        ``control(t, x, ref, ref_dot, backend="numpy") -> (tau_cmd (4,), V3)``).
    reference
        A ``auvtrack.planning.Reference`` (anything with ``t``, ``state``, ``state_dot``, ``at``).
    inputs
        Open loop: (4,) constant ``[T, delta_r, delta_s, delta_b]``, (n_steps, 4), or callable t -> (4,).
    fin_limit_rad, fin_rate_limit_rad_s
        Fin saturation and rate limit (default: the vehicle's ``[actuators]``; rate 0 = none).
    pitch_margin_rad, min_surge_m_s, divergence_m
        Run-status limits.
    backend : {"numba", "numpy"}
        Compiled kernels or their pure-numpy twins (identical to ~1e-12).
    raise_on_failure : bool
        Raise ``SimulationError`` (carrying the partial result) when the run does not end OK.
    plant_variant : {"mss", "corrected"}
        Full plant only: reproduce npsauv.m, or its sign-corrected variant (docs/models.md).

    Returns
    -------
    SimulationResult
    """
    if plant not in ("paper", "full"):
        _bad_plant(plant)
    if plant == "full":
        return simulate_full(
            initial_state,
            duration=duration,
            dt=dt,
            vehicle=vehicle,
            environment=environment,
            controller=controller,
            reference=reference,
            inputs=inputs,
            fin_limit_rad=fin_limit_rad,
            fin_rate_limit_rad_s=fin_rate_limit_rad_s,
            pitch_margin_rad=pitch_margin_rad,
            min_surge_m_s=min_surge_m_s,
            divergence_m=divergence_m,
            backend=backend,
            raise_on_failure=raise_on_failure,
            plant_variant=plant_variant,
        )
    if backend not in ("numba", "numpy"):
        raise ConfigError(f"backend must be 'numba' or 'numpy', got {backend!r}")
    closed = controller is not None
    if closed == (inputs is not None):
        raise ConfigError("give either inputs (open loop) or controller and reference (closed loop)")
    if closed and reference is None:
        raise ConfigError("a controller needs a reference to track (see auvtrack.planning.plan)")
    vehicle = vehicle or load_vehicle("nps-auv-ii-paper")
    environment = environment or load_environment(vehicle.default_environment)
    fin_limit = vehicle.actuators.fin_limit_rad if fin_limit_rad is None else float(fin_limit_rad)
    fin_rate = vehicle.actuators.fin_rate_limit_rad_s if fin_rate_limit_rad_s is None else float(fin_rate_limit_rad_s)
    if not (0 < fin_limit <= math.pi / 2):
        raise ConfigError(f"fin limit must be in (0, 90] deg, got {math.degrees(fin_limit):.4g} deg")
    if fin_rate < 0:
        raise ConfigError("fin rate limit must be >= 0 (0 = no limit)")
    x0 = check_initial_state(
        initial_state, closed_loop=closed, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s
    )
    t, n = _grid(duration, dt)
    P = paper_params(vehicle, environment)
    limits = dict(divergence_m=divergence_m, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
    pitch_limit = math.pi / 2 - pitch_margin_rad
    wall0 = time.perf_counter()
    ref = ref_dot = u_cmd = V3 = None
    stats: dict[str, Any] = {}
    if closed:
        ref, ref_dot = sample_reference(reference, t)
        X = np.full((n + 1, 12), np.nan)
        U = np.full((n + 1, 4), np.nan)
        u_cmd = np.full((n + 1, 4), np.nan)
        V3 = np.full(n + 1, np.nan)
        if backend == "numba":
            from ._kernels.loop import N_RUN_STATS, closed_loop_paper

            cstate, cparams, gains, variant = controller_kernel_arguments(controller)
            st = np.zeros(N_RUN_STATS)
            code, last = closed_loop_paper(
                cstate,
                x0,
                ref,
                ref_dot,
                P,
                cparams,
                gains,
                int(variant),
                float(dt),
                n,
                fin_limit,
                fin_rate,
                pitch_limit,
                min_surge_m_s,
                divergence_m,
                X,
                U,
                u_cmd,
                V3,
                st,
            )
            status = Status.from_code(code)
            stats.update(
                max_position_error_m=float(st[0]), rudder_saturated_steps=int(st[1]), stern_saturated_steps=int(st[2])
            )
        else:
            status, last = _closed_loop_numpy(
                x0,
                ref,
                ref_dot,
                controller,
                n,
                fin_limit,
                fin_rate * dt,
                pitch_limit,
                min_surge_m_s,
                divergence_m,
                X,
                U,
                u_cmd,
                V3,
                stats,
                plant_inputs=lambda tau, x: tau,
                plant_step=lambda x, tau: _numpy_rk4(lambda s: paper_rhs(0.0, s, tau, P), x, dt),
            )
    else:
        tau = _saturate_open_loop(_inputs_array(inputs, t), fin_limit, fin_rate, dt)
        X = np.full((n + 1, 12), np.nan)
        if backend == "numba":
            from ._kernels.paper import open_loop_paper

            last = int(open_loop_paper(x0, tau, P, float(dt), n, X))
        else:
            X[0] = x0
            last = n
            for k in range(n):
                X[k + 1] = _numpy_rk4(lambda x: paper_rhs(0.0, x, tau[k], P), X[k], dt)
                if not np.all(np.isfinite(X[k + 1])):
                    last = k
                    break
                if (
                    first_violation(
                        X[k + 1 : k + 2], pitch_margin_rad=pitch_margin_rad, min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S
                    )[1]
                    is not Status.OK
                ):
                    last = k + 1  # kept: the guard below names it
                    break
        status = Status.OK if last == n else Status.NONFINITE
        # the same guards as the closed loop (no reference: no divergence check); model (6) holds for u >= 0
        k, guard = first_violation(
            X[: last + 1], pitch_margin_rad=pitch_margin_rad, min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S
        )
        if guard is not Status.OK:
            status, last = guard, k
        U = np.vstack([tau, tau[-1:]])
    wall = time.perf_counter() - wall0
    keep = slice(0, last + 1)
    # drop a trailing non-finite row (the run stops *at* the step that went non-finite)
    if closed:
        msg = _status_message(status, float(t[last]), X[last], None if ref is None else ref[last], limits)
    elif status is Status.NONFINITE:
        msg = _MESSAGES[status].format(t=float(t[last]))
    else:
        msg = open_loop_message(
            status, float(t[last]), X[last], pitch_margin_rad=pitch_margin_rad, min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S
        )
    stats.update(steps=int(last), wall_time_s=wall)
    result = SimulationResult(
        status=status,
        message=msg,
        t=t[keep],
        x=X[keep],
        u=U[keep],
        u_cmd=None if u_cmd is None else u_cmd[keep],
        lyapunov=None if V3 is None else V3[keep],
        reference=None if ref is None else ref[keep],
        state_labels=STATE_LABELS,
        input_labels=INPUT_LABELS,
        stats=stats,
        metadata=dict(
            plant="paper",
            vehicle=vehicle.name,
            environment=environment.name,
            density_kg_m3=environment.density_kg_m3,
            dt=float(dt),
            duration=float(duration),
            fin_limit_rad=fin_limit,
            fin_rate_limit_rad_s=fin_rate,
            backend=backend,
            controller=None if controller is None else getattr(controller, "name", type(controller).__name__),
            version=__version__,
        ),
    )
    if raise_on_failure and not result.ok:
        raise SimulationError(f"simulation stopped ({status.value}): {msg}", partial_result=result)
    return result


def _bad_plant(plant):
    raise ConfigError(f"unknown plant {plant!r}; choose 'paper' (model (6)) or 'full' (NPS AUV II, MSS npsauv.m)")


def integrate_adaptive(
    initial_state,
    *,
    duration: float,
    inputs: Callable[[float], np.ndarray],
    vehicle: Vehicle | None = None,
    environment: Environment | None = None,
    t_eval=None,
    rtol: float = 1e-11,
    atol: float = 1e-12,
    method: str = "DOP853",
    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
    raise_on_failure: bool = True,
):
    """Reference integrator for cross-checks: scipy ``solve_ivp`` on model (6), open loop.

    ``inputs(t) -> (4,)`` is evaluated continuously (no hold).  Returns the scipy solution, with
    ``guard_status`` (a ``Status``) and ``guard_message`` added.  The open-loop run guards of
    ``auvtrack.simulation.guards`` are terminal events: singular attitude and surge below model (6)'s
    validity stop the integration; with ``raise_on_failure`` (default) a ``SimulationError`` carrying
    the solution as ``partial_result`` is raised.
    """
    from scipy.integrate import solve_ivp

    vehicle = vehicle or load_vehicle("nps-auv-ii-paper")
    environment = environment or load_environment(vehicle.default_environment)
    P = paper_params(vehicle, environment)
    x0 = check_initial_state(initial_state, closed_loop=False, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=0.0)
    pitch_limit = math.pi / 2 - pitch_margin_rad

    def pitch_event(tt, x):
        return pitch_limit - abs(x[10])

    def surge_event(tt, x):
        return x[0] - OPEN_LOOP_MIN_SURGE_M_S + (1e-300 if x[0] == OPEN_LOOP_MIN_SURGE_M_S else 0.0)

    pitch_event.terminal = True
    pitch_event.direction = -1
    surge_event.terminal = True
    surge_event.direction = -1
    sol = solve_ivp(
        lambda tt, x: paper_rhs(tt, x, np.asarray(inputs(tt), dtype=float), P),
        (0.0, duration),
        x0,
        method=method,
        rtol=rtol,
        atol=atol,
        t_eval=t_eval,
        dense_output=t_eval is None,
        events=(pitch_event, surge_event),
    )
    status = Status.OK
    t_stop, x_stop = float(duration), None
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
