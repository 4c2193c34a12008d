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
from ..errors import ConfigError, ControlError, SimulationError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.paper import INPUT_LABELS, N_STATES, STATE_LABELS, paper_params, paper_rhs
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from .memory import check_memory
from .guards import OPEN_LOOP_MIN_SURGE_M_S, first_violation, open_loop_message
from .result import SimulationResult, Status

__all__ = ["simulate", "integrate_adaptive", "sample_reference", "check_initial_state", "controller_kernel_arguments",
           "DEFAULT_MIN_SURGE_M_S", "DEFAULT_DIVERGENCE_M"]

DEFAULT_MIN_SURGE_M_S = 0.05
"""Closed loop stops with ``surge_too_low`` below this surge speed (the laws divide by u^2)."""
DEFAULT_DIVERGENCE_M = 1000.0
"""Closed loop stops with ``diverged`` when the position error exceeds this [m]."""

_MESSAGES = {
    Status.DIVERGED: "position error {e:.3g} m exceeded {lim:.3g} m at t = {t:.3f} s",
    Status.SINGULAR_ATTITUDE: "|theta| = {th:.2f} deg came within {mg:.2f} deg of 90 deg at t = {t:.3f} s "
                              "(Euler kinematics singular)",
    Status.SURGE_TOO_LOW: "surge speed u = {u:.4g} m/s at t = {t:.3f} s is too low for the control law, which "
                          "divides by u^2 (simulator limit {us:.3g} m/s, or the controller's min_surge_m_s)",
    Status.NONFINITE: "the state or the control became non-finite at t = {t:.3f} s; the run stops there",
}


def _status_message(status: Status, t: float, x: np.ndarray, ref, limits) -> str:
    if status is Status.OK:
        return ""
    e = float(np.linalg.norm(x[6:9] - ref[6:9])) if ref is not None else float("nan")
    return _MESSAGES[status].format(t=t, e=e, lim=limits["divergence_m"], th=math.degrees(abs(x[10])),
                                    mg=math.degrees(limits["pitch_margin_rad"]), u=x[0],
                                    us=limits["min_surge_m_s"])


def check_initial_state(x0, *, closed_loop: bool, pitch_margin_rad: float, min_surge_m_s: float) -> np.ndarray:
    """Validate an initial state (12,): finite, |theta| away from 90 deg, u above the minimum (closed loop)."""
    x0 = np.array(x0, dtype=np.float64)
    if x0.shape != (N_STATES,):
        raise ConfigError(f"initial_state must have 12 entries {STATE_LABELS}, got shape {x0.shape}")
    bad = [STATE_LABELS[i] for i in range(N_STATES) if not math.isfinite(x0[i])]
    if bad:
        raise ConfigError(f"initial_state has non-finite {', '.join(bad)}; give finite numbers (SI, rad)")
    if math.pi / 2 - abs(x0[10]) < pitch_margin_rad:
        raise ConfigError(f"initial theta = {math.degrees(x0[10]):.3f} deg is within "
                          f"{math.degrees(pitch_margin_rad):.3g} deg of +/-90 deg (Euler kinematics singular); "
                          "start with a smaller pitch")
    if closed_loop and x0[0] < min_surge_m_s:
        raise ConfigError(f"initial surge speed u = {x0[0]:.4g} m/s is below {min_surge_m_s} m/s: the "
                          "tracking laws (13)-(15) divide by u^2; start the vehicle moving forward")
    return x0


def sample_reference(reference, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reference state and its derivative on the grid ``t``: (N, 12), (N, 12)."""
    rt = np.asarray(reference.t)
    n = len(t)
    if len(rt) >= n and np.allclose(rt[:n], t, rtol=0.0, atol=1e-9):
        return (np.ascontiguousarray(reference.state[:n], dtype=np.float64),
                np.ascontiguousarray(reference.state_dot[:n], dtype=np.float64))
    if t[-1] > rt[-1] + 1e-9:
        raise ConfigError(f"the reference ends at t = {rt[-1]:.6g} s, before the simulation end "
                          f"{t[-1]:.6g} s; plan a longer reference or shorten the duration")
    ref = np.empty((n, 12)); ref_dot = np.empty((n, 12))
    for k, tk in enumerate(t):
        s, sd, _ = reference.at(float(tk))
        ref[k] = s; ref_dot[k] = sd
    return ref, ref_dot


def _grid(duration: float, dt: float) -> tuple[np.ndarray, int]:
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ConfigError(f"duration must be a finite number of seconds > 0, got {duration!r}")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= 1.0):
        raise ConfigError(f"dt must be in (0, 1] s, got {dt!r}")
    n = int(round(duration / dt))
    if abs(n * dt - duration) > 1e-9 * max(1.0, duration):
        raise ConfigError(f"duration {duration} s is not a whole number of steps of dt = {dt} s")
    if n > 50_000_000:
        raise ConfigError(f"{n} steps is too many; increase dt or shorten the duration")
    check_memory(duration=duration, dt=dt, channels=64)
    return np.arange(n + 1) * dt, n


def _inputs_array(inputs, t: np.ndarray) -> np.ndarray:
    n = len(t) - 1
    if callable(inputs):
        arr = np.array([np.asarray(inputs(float(tk)), dtype=float) for tk in t[:-1]])
    else:
        arr = np.asarray(inputs, dtype=float)
        if arr.shape == (4,):
            arr = np.tile(arr, (n, 1))
    if arr.shape != (n, 4):
        raise ConfigError(f"inputs must be (4,) constant [T, delta_r, delta_s, delta_b], ({n}, 4) per step, "
                          f"or a callable t -> (4,); got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError("inputs contain NaN or inf")
    return np.ascontiguousarray(arr)


def _saturate_open_loop(arr: np.ndarray, fin_limit: float, fin_rate: float, dt: float) -> np.ndarray:
    out = arr.copy()
    out[:, 1:] = np.clip(out[:, 1:], -fin_limit, fin_limit)
    if fin_rate > 0:
        step = fin_rate * dt
        for k in range(1, len(out)):
            out[k, 1:] = np.clip(out[k, 1:], out[k - 1, 1:] - step, out[k - 1, 1:] + step)
    return out


def _numpy_rk4(f, x, dt):
    k1 = f(x)
    k2 = f(x + 0.5 * dt * k1)
    k3 = f(x + 0.5 * dt * k2)
    k4 = f(x + dt * k3)
    return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def simulate(initial_state, *, duration: float, dt: float = 0.01, plant: str = "paper",
             vehicle: Vehicle | None = None, environment: Environment | None = None,
             controller=None, reference=None, inputs=None,
             fin_limit_rad: float | None = None, fin_rate_limit_rad_s: float | None = None,
             pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
             min_surge_m_s: float = DEFAULT_MIN_SURGE_M_S, divergence_m: float = DEFAULT_DIVERGENCE_M,
             backend: str = "numba", raise_on_failure: bool = True, plant_variant: str = "mss") -> SimulationResult:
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
        from .full import simulate_full  # the full NPS AUV II plant lives in its own module
        return simulate_full(initial_state, duration=duration, dt=dt, vehicle=vehicle,
                             environment=environment, controller=controller, reference=reference,
                             inputs=inputs, fin_limit_rad=fin_limit_rad,
                             fin_rate_limit_rad_s=fin_rate_limit_rad_s, pitch_margin_rad=pitch_margin_rad,
                             min_surge_m_s=min_surge_m_s, divergence_m=divergence_m, backend=backend,
                             raise_on_failure=raise_on_failure, plant_variant=plant_variant)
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
    x0 = check_initial_state(initial_state, closed_loop=closed, pitch_margin_rad=pitch_margin_rad,
                             min_surge_m_s=min_surge_m_s)
    t, n = _grid(duration, dt)
    P = paper_params(vehicle, environment)
    limits = dict(divergence_m=divergence_m, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
    pitch_limit = math.pi / 2 - pitch_margin_rad
    wall0 = time.perf_counter()
    ref = ref_dot = u_cmd = V3 = None
    stats: dict[str, Any] = {}
    if closed:
        ref, ref_dot = sample_reference(reference, t)
        X = np.full((n + 1, 12), np.nan); U = np.full((n + 1, 4), np.nan)
        u_cmd = np.full((n + 1, 4), np.nan); V3 = np.full(n + 1, np.nan)
        if backend == "numba":
            from ._kernels.loop import N_RUN_STATS, closed_loop_paper
            cstate, cparams, gains, variant = controller_kernel_arguments(controller)
            st = np.zeros(N_RUN_STATS)
            code, last = closed_loop_paper(cstate, x0, ref, ref_dot, P, cparams, gains, int(variant), float(dt), n,
                                           fin_limit, fin_rate, pitch_limit, min_surge_m_s, divergence_m,
                                           X, U, u_cmd, V3, st)
            status = Status.from_code(code)
            stats.update(max_position_error_m=float(st[0]), rudder_saturated_steps=int(st[1]),
                         stern_saturated_steps=int(st[2]))
        else:
            status, last = _closed_loop_numpy(
                x0, ref, ref_dot, controller, n, fin_limit, fin_rate * dt, pitch_limit, min_surge_m_s, divergence_m,
                X, U, u_cmd, V3, stats, plant_inputs=lambda tau, x: tau,
                plant_step=lambda x, tau: _numpy_rk4(lambda s: paper_rhs(0.0, s, tau, P), x, dt))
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
                if first_violation(X[k + 1:k + 2], pitch_margin_rad=pitch_margin_rad,
                                   min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S)[1] is not Status.OK:
                    last = k + 1                       # kept: the guard below names it
                    break
        status = Status.OK if last == n else Status.NONFINITE
        # the same guards as the closed loop (no reference: no divergence check); model (6) holds for u >= 0
        k, guard = first_violation(X[:last + 1], pitch_margin_rad=pitch_margin_rad,
                                   min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S)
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
        msg = open_loop_message(status, float(t[last]), X[last], pitch_margin_rad=pitch_margin_rad,
                                min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S)
    stats.update(steps=int(last), wall_time_s=wall)
    result = SimulationResult(
        status=status, message=msg, t=t[keep], x=X[keep], u=U[keep],
        u_cmd=None if u_cmd is None else u_cmd[keep], lyapunov=None if V3 is None else V3[keep],
        reference=None if ref is None else ref[keep], state_labels=STATE_LABELS, input_labels=INPUT_LABELS,
        stats=stats,
        metadata=dict(plant="paper", vehicle=vehicle.name, environment=environment.name,
                      density_kg_m3=environment.density_kg_m3, dt=float(dt), duration=float(duration),
                      fin_limit_rad=fin_limit, fin_rate_limit_rad_s=fin_rate, backend=backend,
                      controller=None if controller is None else getattr(controller, "name", type(controller).__name__),
                      version=__version__),
    )
    if raise_on_failure and not result.ok:
        raise SimulationError(f"simulation stopped ({status.value}): {msg}", partial_result=result)
    return result


def controller_kernel_arguments(controller: Any) -> tuple[np.ndarray, Any, Any, int]:
    """(initial controller state, cparams, gains record, variant) of a controller for the loop kernels.

    Every controller defines ``kernel_arguments()``; the loop picks the law from the type of the gains
    record (``auvtrack.control.laws``), so the simulator needs no list of controller kinds."""
    if not hasattr(controller, "kernel_arguments"):
        raise ConfigError(f"controller {controller!r} has no kernel_arguments(); use a controller from "
                          "auvtrack.control (BacksteppingController, PidLosController)")
    cs, c, g, v = controller.kernel_arguments()
    return np.ascontiguousarray(cs, dtype=np.float64), c, g, int(v)


def _bad_plant(plant):
    raise ConfigError(f"unknown plant {plant!r}; choose 'paper' (model (6)) or 'full' (NPS AUV II, MSS npsauv.m)")


def _closed_loop_numpy(x0, ref, ref_dot, controller, n, fin_limit, fin_step, pitch_limit, min_surge, divergence_m,
                       X, U, u_cmd, V3, stats, *, plant_inputs, plant_step):
    """Pure-numpy twin of the closed-loop kernels ``_kernels.loop.closed_loop_paper`` and
    ``_kernels.loop_full.closed_loop_full`` (same order of operations): run-status checks, the
    controller (it sees ``x[:12]``), fin saturation to ``fin_limit`` and rate limit ``fin_step``
    [rad per step], saturation counts, storage of every sample.

    plant_inputs(tau, x) -> ui
        What the plant receives for the saturated [T, delta_r, delta_s, delta_b] ``tau`` (stored in ``U``).
    plant_step(x, ui) -> x_next or None
        One RK4 step with ``ui`` held; None when the plant's right-hand side failed (the run stops
        ``nonfinite``).

    Returns (status, k_last); writes ``max_position_error_m`` and the saturation counts into ``stats``.
    """
    x = x0.copy()
    prev = np.zeros(4)
    max_e = 0.0; rud = 0; stern = 0
    k = 0
    while True:
        status = Status.OK if np.all(np.isfinite(x)) else Status.NONFINITE
        if status is Status.OK:
            e = float(np.sqrt(np.sum((x[6:9] - ref[k, 6:9]) ** 2)))
            max_e = max(max_e, e)
            if e > divergence_m:
                status = Status.DIVERGED
            elif abs(x[10]) > pitch_limit:
                status = Status.SINGULAR_ATTITUDE
            elif x[0] < min_surge:
                status = Status.SURGE_TOO_LOW
        X[k] = x
        if status is Status.OK:
            try:
                cmd, v3 = controller.control(0.0, x[:12], ref[k], ref_dot[k], backend="numpy")
                cmd = np.asarray(cmd, dtype=float)
            except ControlError:
                cmd = np.full(4, np.nan)
            if not np.all(np.isfinite(cmd)):
                status = Status.SURGE_TOO_LOW if x[0] < 10 * min_surge else Status.NONFINITE
            else:
                tau = cmd.copy()
                tau[1:] = np.clip(cmd[1:], -fin_limit, fin_limit)
                if fin_step > 0 and k > 0:
                    tau[1:] = np.clip(tau[1:], prev[1:] - fin_step, prev[1:] + fin_step)
                rud += abs(cmd[1]) > fin_limit
                stern += abs(cmd[2]) > fin_limit
                ui = plant_inputs(tau, x)
                U[k] = ui; u_cmd[k] = cmd; V3[k] = v3
        if status is not Status.OK or k == n:
            break
        x_next = plant_step(x, ui)
        if x_next is None:
            status = Status.NONFINITE
            break
        x = x_next
        prev = tau
        k += 1
    stats.update(max_position_error_m=max_e, rudder_saturated_steps=int(rud), stern_saturated_steps=int(stern))
    return status, k


def integrate_adaptive(initial_state, *, duration: float, inputs: Callable[[float], np.ndarray],
                       vehicle: Vehicle | None = None, environment: Environment | None = None,
                       t_eval=None, rtol: float = 1e-11, atol: float = 1e-12, method: str = "DOP853",
                       pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD, raise_on_failure: bool = True):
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
    x0 = check_initial_state(initial_state, closed_loop=False, pitch_margin_rad=pitch_margin_rad,
                             min_surge_m_s=0.0)
    pitch_limit = math.pi / 2 - pitch_margin_rad

    def pitch_event(tt, x):
        return pitch_limit - abs(x[10])

    def surge_event(tt, x):
        return x[0] - OPEN_LOOP_MIN_SURGE_M_S + (1e-300 if x[0] == OPEN_LOOP_MIN_SURGE_M_S else 0.0)

    pitch_event.terminal = True; pitch_event.direction = -1
    surge_event.terminal = True; surge_event.direction = -1
    sol = solve_ivp(lambda tt, x: paper_rhs(tt, x, np.asarray(inputs(tt), dtype=float), P), (0.0, duration),
                    x0, method=method, rtol=rtol, atol=atol, t_eval=t_eval, dense_output=t_eval is None,
                    events=(pitch_event, surge_event))
    status = Status.OK
    t_stop, x_stop = float(duration), None
    if x0[0] < OPEN_LOOP_MIN_SURGE_M_S:        # already outside the model: no crossing to detect
        status, t_stop, x_stop = Status.SURGE_TOO_LOW, 0.0, x0
    elif sol.status == 1:                     # a terminal event
        for ev, st in ((0, Status.SINGULAR_ATTITUDE), (1, Status.SURGE_TOO_LOW)):
            if len(sol.t_events[ev]):
                status, t_stop, x_stop = st, float(sol.t_events[ev][0]), sol.y_events[ev][0]
    elif not sol.success or not np.all(np.isfinite(sol.y)):
        status = Status.NONFINITE
        t_stop = float(sol.t[-1]) if len(sol.t) else 0.0
    if status is Status.NONFINITE:
        msg = _MESSAGES[status].format(t=t_stop) + (f" ({sol.message})" if not sol.success else "")
    else:
        msg = open_loop_message(status, t_stop, x_stop, pitch_margin_rad=pitch_margin_rad,
                                min_surge_m_s=OPEN_LOOP_MIN_SURGE_M_S)
    sol.guard_status = status
    sol.guard_message = msg
    if raise_on_failure and status is not Status.OK:
        raise SimulationError(f"adaptive integration stopped ({status.value}): {msg}", partial_result=sol)
    return sol
