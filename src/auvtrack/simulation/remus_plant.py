"""Plant ``"remus100"``: the REMUS 100 of MSS ``remus100.m`` (Fossen's matrix form, 12 states), the full
plant of family ``fossen-matrix``, with its closed loops ``law`` and ``constrained``.

Registered at import (``simulation/simulate.py`` imports this module), so that
``simulate(x0, plant="full", vehicle=load_any_vehicle("remus100-mss"), controller=..., reference=...)``
flies it through the same entry point and option objects as the NPS plants: ``Actuators`` (its fin
and shaft *rate* limits; the amplitudes are the vehicle file's), ``Guards``, ``Output``.  The water
is the vehicle file's (``rho``); an ``environment`` given supplies only its constant current.
Kernels: ``simulation/_kernels/loop_fossen.py``; ``backend="numpy"`` runs their ``py_func`` (the
same source, the laws' and the plant's ``register_jitable`` functions as Python).

The result's ``x`` holds the 12 states, ``u`` the commands *sent to the plant* ``[delta_r,
delta_s, n_rpm]`` (after the amplitude and rate limits), ``u_cmd`` the same commands before the
loop's limits (for ``corrected``/``pid-los``: the law's model-(6) demand mapped through the REMUS
propeller and fin models; ``constrained`` limits its own commands).  ``stats`` has ``max_abs_shaft_cmd_rpm`` and ``max_abs_fin_cmd_deg``
(the largest commands sent) and the number of samples at which the law's demand exceeded each limit.

:func:`simulate_fossen` is the session-3 entry point with flat keywords, kept for its callers: the same
registered loop, plus a grid current (``current_ned`` (n+1, 3)).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..control.remus_allocation import RemusLimits, remus_limits, remus_rpm_for_thrust
from ..errors import ConfigError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.remus100 import REMUS_INPUT_LABELS, REMUS_STATE_LABELS, Remus100Params, remus100_params
from ..vehicles import Environment, load_any_vehicle
from ._common import (
    DEFAULT_DIVERGENCE_M,
    DEFAULT_MIN_SURGE_M_S,
    _grid,
    check_initial_state,
    controller_kernel_arguments,
    sample_reference,
)
from .batch_fossen import run_batch_fossen
from .options import Actuators, Guards, Output
from .plants import LoopRun, RunSetup, loop_kind_of, register_plant
from .result import SimulationResult, Status

__all__ = ["simulate_fossen", "FOSSEN_PLANT_FAMILY", "REMUS100"]

FOSSEN_PLANT_FAMILY = "fossen-matrix"


def _current_array(current_ned: Any, n: int) -> np.ndarray:
    """(n+1, 3) NED current per sample from None (still water), a (3,) constant or an (n+1, 3) array."""
    if current_ned is None:
        return np.zeros((n + 1, 3))
    c = np.asarray(current_ned, dtype=np.float64)
    if c.shape == (3,):
        c = np.tile(c, (n + 1, 1))
    if c.shape != (n + 1, 3) or not np.all(np.isfinite(c)):
        raise ConfigError(
            f"the current must be a finite NED velocity (3,) or one per sample ({n + 1}, 3), got {c.shape}"
        )
    return np.ascontiguousarray(c)


def _limits(s: RunSetup) -> RemusLimits:
    """The loop's actuator ranges and rates: the vehicle file's amplitudes, ``Actuators``' rates
    (fin rate 0 = none, as for every plant), else the vehicle file's, else none."""
    fr = s.actuators.fin_rate_limit_rad_s
    return remus_limits(
        s.vehicle,
        fin_rate_limit_rad_s=None if fr is None else (math.inf if fr == 0.0 else fr),
        shaft_rate_limit_rpm_s=s.actuators.shaft_rate_limit_rpm_s,
    )


def _run_kernel(
    s: RunSetup, controller: Any, ref: np.ndarray, ref_dot: np.ndarray, lim: RemusLimits, current: np.ndarray,
    X: np.ndarray, UI: np.ndarray, u_cmd: np.ndarray, V3: np.ndarray, st: np.ndarray,
) -> tuple[int, int, dict[str, Any]]:  # fmt: skip
    """Run the kernel of the controller's loop kind; return (status code, k_last, extra stats)."""
    from ._kernels import loop_fossen as kl

    g, x0, P, dt, n = s.guards, s.x0, s.params, float(s.dt), s.n
    args = (g.pitch_limit_rad, g.min_surge_m_s, g.divergence_m, current)
    if loop_kind_of(controller) == "constrained":
        cloop: Any = kl.closed_loop_fossen_constrained
        cloop = cloop if s.backend == "numba" else cloop.py_func
        s0 = controller.initial_state(x0)
        code, last, s_end = cloop(
            x0, ref, ref_dot, P, lim, controller.model, controller.propeller, controller.gains, s0, dt, n,
            *args, X, UI, u_cmd, st,
        )  # fmt: skip
        return int(code), int(last), dict(controller_state={k: float(v) for k, v in s_end._asdict().items()})
    cs, c, gr, v = controller_kernel_arguments(controller)
    U0 = float(np.linalg.norm(x0[:3]))
    n0 = float(np.clip(remus_rpm_for_thrust(-c.r2_Xuu * x0[0] ** 2, U0, P), -lim.max_rpm, lim.max_rpm))
    loop: Any = kl.closed_loop_fossen if s.backend == "numba" else kl.closed_loop_fossen.py_func
    code, last = loop(cs, x0, ref, ref_dot, P, lim, c, gr, v, dt, n, *args, n0, X, UI, u_cmd, V3, st)
    return int(code), int(last), {}


def _loop(s: RunSetup, controller: Any, reference: Any) -> LoopRun:
    """The closed loop (kinds ``law`` and ``constrained``) on the REMUS plant: the filled arrays and stats."""
    n = s.n
    lim = _limits(s)
    ref, ref_dot = sample_reference(reference, s.t)
    current = _current_array(s.environment.current_ned_m_s if s.current is None else s.current, n)
    X = np.full((n + 1, 12), np.nan)
    UI = np.full((n + 1, 3), np.nan)
    u_cmd = np.full((n + 1, 3), np.nan)
    V3 = np.full(n + 1, np.nan)
    st = np.zeros(4)
    code, last, extra = _run_kernel(s, controller, ref, ref_dot, lim, current, X, UI, u_cmd, V3, st)
    sent = UI[: last + 1]
    stats: dict[str, Any] = dict(
        max_position_error_m=float(st[0]),
        rudder_saturated_steps=int(st[1]),
        stern_saturated_steps=int(st[2]),
        shaft_saturated_steps=int(st[3]),
        max_abs_shaft_cmd_rpm=float(np.nanmax(np.abs(sent[:, 2]), initial=0.0)),
        max_abs_fin_cmd_deg=float(np.degrees(np.nanmax(np.abs(sent[:, :2]), initial=0.0))),
        **extra,
    )
    metadata = dict(
        plant_family=FOSSEN_PLANT_FAMILY,
        shaft_limit_rpm=lim.max_rpm,
        shaft_rate_limit_rpm_s=lim.shaft_rate_rpm_s,
    )
    return LoopRun(
        status=Status.from_code(code), last=last, x=X, u=UI, u_cmd=u_cmd, lyapunov=V3, reference=ref,
        stats=stats, metadata=metadata,
    )  # fmt: skip


def _check_family(vehicle: Any) -> None:
    if getattr(vehicle, "family", None) != FOSSEN_PLANT_FAMILY:
        raise ConfigError(f"vehicle {getattr(vehicle, 'name', vehicle)!r} is not of family '{FOSSEN_PLANT_FAMILY}'")


def _params(vehicle: Any, environment: Any, variant: str | None) -> Remus100Params:
    _check_family(vehicle)
    return remus100_params(vehicle)


def _initial_state(x0: Any, closed_loop: bool, guards: Guards, params: Any) -> np.ndarray:
    if not closed_loop:
        raise ConfigError("plant 'remus100' has no open loop; give a controller and a reference")
    return check_initial_state(
        x0, closed_loop=True, pitch_margin_rad=guards.pitch_margin_rad, min_surge_m_s=guards.min_surge_m_s
    )


def _water(vehicle: Any) -> Environment:
    """Still water of the vehicle file's density (the model takes rho from the vehicle, not from here)."""
    _check_family(vehicle)
    return Environment(density_kg_m3=float(vehicle.rho), name=f"{vehicle.name} water (vehicle file)")


def _fin_limits(actuators: Actuators, vehicle: Any) -> tuple[float, float]:
    """(fin amplitude [rad], fin rate [rad/s], 0 = none) recorded in the metadata: the vehicle file's
    amplitude; the rate given, else the vehicle file's, else none."""
    rate = actuators.fin_rate_limit_rad_s
    if rate is None:
        rate = float(getattr(vehicle, "fin_rate_limit_rad_s", 0.0))
    return float(vehicle.max_fin_rad), float(rate)


REMUS100 = register_plant(
    "remus100",
    family=FOSSEN_PLANT_FAMILY,
    description="REMUS 100, MSS remus100.m (Fossen matrix form), 12 states",
    state_labels=REMUS_STATE_LABELS,
    input_labels=REMUS_INPUT_LABELS,
    params=_params,
    initial_state=_initial_state,
    loops={"law": _loop, "constrained": _loop},
    batch=run_batch_fossen,
    full=True,
    load_vehicle=load_any_vehicle,
    default_environment=_water,
    fin_limits=_fin_limits,
    actuator_fields=("fin_rate_limit_rad_s", "shaft_rate_limit_rpm_s"),
)


def simulate_fossen(
    initial_state: Any,
    *,
    duration: float,
    dt: float = 0.01,
    vehicle: Any = None,
    controller: Any,
    reference: Any,
    current_ned: Any = None,
    fin_rate_limit_rad_s: float | None = None,
    shaft_rate_limit_rpm_s: float | None = None,
    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
    min_surge_m_s: float = DEFAULT_MIN_SURGE_M_S,
    divergence_m: float = DEFAULT_DIVERGENCE_M,
    backend: str = "numba",
    raise_on_failure: bool = False,
) -> SimulationResult:
    """Closed loop of ``controller`` tracking ``reference`` on the Fossen matrix-form plant ``vehicle``
    (default ``remus100-mss``): ``simulate(plant="remus100", ...)`` with the session-3 flat keywords.

    ``initial_state`` (12,) as ``REMUS_STATE_LABELS``; ``current_ned`` None, (3,) or (n+1, 3) [m/s];
    rate limits as :func:`auvtrack.control.remus_allocation.remus_limits` (None: the vehicle file's).
    """
    from .simulate import run_simulation

    if controller is None or reference is None:
        raise ConfigError("the REMUS closed loop needs a controller and a reference (see auvtrack.planning.plan)")
    for name, value in (("fin rate limit", fin_rate_limit_rad_s), ("shaft rate limit", shaft_rate_limit_rpm_s)):
        if value is not None and not float(value) > 0.0:
            raise ConfigError(f"the {name} must be > 0 (inf: none), got {value!r}")
    _, n = _grid(duration, dt)
    return run_simulation(
        _current_array(current_ned, n), initial_state, duration=duration, dt=dt, plant="remus100",
        controller=controller, reference=reference,
        vehicle=vehicle, backend=backend,
        actuators=Actuators(fin_rate_limit_rad_s=fin_rate_limit_rad_s, shaft_rate_limit_rpm_s=shaft_rate_limit_rpm_s),
        guards=Guards(pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s, divergence_m=divergence_m),
        output=Output(raise_on_failure=raise_on_failure),
    )  # fmt: skip
