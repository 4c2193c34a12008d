"""Closed-loop simulation of the REMUS 100 full plant (family ``fossen-matrix``) with a tracking law.

:func:`simulate_fossen` is the plant's one entry point, with the keywords of
``simulation.full.simulate_full`` that apply, so that registering the plant in the plant registry
is one call (``register_plant("full-fossen", simulate_fossen)``, family ``fossen-matrix``).
Kernels: ``simulation/_kernels/loop_fossen.py``; ``backend="numpy"`` runs their ``py_func`` (the
same source, the laws' and the plant's ``register_jitable`` functions as Python).

The result's ``x`` holds the 12 states, ``u`` the commands *sent to the plant* ``[delta_r,
delta_s, n_rpm]`` (after the amplitude and rate limits), ``u_cmd`` the same commands before the
loop's limits (for ``corrected``/``pid-los``: the law's model-(6) demand mapped through the REMUS
propeller and fin models; ``constrained`` limits its own commands).  ``stats`` has ``max_abs_shaft_cmd_rpm`` and ``max_abs_fin_cmd_deg``
(the largest commands sent) and the number of samples at which the law's demand exceeded each limit.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .._version import __version__
from ..control.remus_allocation import RemusLimits, remus_limits, remus_rpm_for_thrust
from ..errors import ConfigError, SimulationError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.remus100 import REMUS_INPUT_LABELS, REMUS_STATE_LABELS, remus100_params
from ._common import (
    DEFAULT_DIVERGENCE_M,
    DEFAULT_MIN_SURGE_M_S,
    _grid,
    _status_message,
    check_initial_state,
    controller_kernel_arguments,
    sample_reference,
)
from .result import SimulationResult, Status

__all__ = ["simulate_fossen", "FOSSEN_PLANT_FAMILY"]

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


def _run_kernel(
    controller: Any, x0, ref, ref_dot, P, lim: RemusLimits, dt, n, limits, current, X, UI, u_cmd, V3, st, backend
):
    """Pick the kernel (law registry or ``constrained``), run it; return (status code, k_last, extra stats)."""
    from ._kernels import loop_fossen as kl

    pitch_limit = math.pi / 2 - limits["pitch_margin_rad"]
    args = (pitch_limit, limits["min_surge_m_s"], limits["divergence_m"], current)
    if getattr(controller, "loop_kind", "law") == "constrained":
        cloop: Any = kl.closed_loop_fossen_constrained
        cloop = cloop if backend == "numba" else cloop.py_func
        s0 = controller.initial_state(x0)
        code, last, s_end = cloop(
            x0,
            ref,
            ref_dot,
            P,
            lim,
            controller.model,
            controller.propeller,
            controller.gains,
            s0,
            float(dt),
            n,
            *args,
            X,
            UI,
            u_cmd,
            st,
        )
        return code, last, dict(controller_state={k: float(v) for k, v in s_end._asdict().items()})
    cs, c, g, v = controller_kernel_arguments(controller)
    U0 = float(np.linalg.norm(x0[:3]))
    n0 = float(np.clip(remus_rpm_for_thrust(-c.r2_Xuu * x0[0] ** 2, U0, P), -lim.max_rpm, lim.max_rpm))
    loop: Any = kl.closed_loop_fossen if backend == "numba" else kl.closed_loop_fossen.py_func
    code, last = loop(cs, x0, ref, ref_dot, P, lim, c, g, v, float(dt), n, *args, n0, X, UI, u_cmd, V3, st)
    return code, last, {}


def _result(
    status, last, t, X, UI, u_cmd, V3, ref, st, extra, wall, limits, lim, vehicle, controller, dt, duration, backend
):
    """The SimulationResult of a run that stopped at sample ``last`` (module docstring for the fields)."""
    keep = slice(0, last + 1)
    sent = UI[keep]
    stats: dict[str, Any] = dict(
        max_position_error_m=float(st[0]),
        rudder_saturated_steps=int(st[1]),
        stern_saturated_steps=int(st[2]),
        shaft_saturated_steps=int(st[3]),
        max_abs_shaft_cmd_rpm=float(np.nanmax(np.abs(sent[:, 2]), initial=0.0)),
        max_abs_fin_cmd_deg=float(np.degrees(np.nanmax(np.abs(sent[:, :2]), initial=0.0))),
        steps=last,
        wall_time_s=wall,
        **extra,
    )
    msg = _status_message(status, float(t[last]), X[last], ref[last], limits)
    result = SimulationResult(
        status=status,
        message=msg,
        t=t[keep],
        x=X[keep],
        u=sent,
        u_cmd=u_cmd[keep],
        lyapunov=V3[keep],
        reference=ref[keep],
        state_labels=REMUS_STATE_LABELS,
        input_labels=REMUS_INPUT_LABELS,
        stats=stats,
        metadata=dict(
            plant="full",
            plant_family=FOSSEN_PLANT_FAMILY,
            vehicle=vehicle.name,
            dt=float(dt),
            duration=float(duration),
            fin_limit_rad=lim.max_fin_rad,
            shaft_limit_rpm=lim.max_rpm,
            fin_rate_limit_rad_s=lim.fin_rate_rad_s,
            shaft_rate_limit_rpm_s=lim.shaft_rate_rpm_s,
            backend=backend,
            controller=type(controller).__name__,
            version=__version__,
        ),
    )
    return result


def simulate_fossen(
    initial_state,
    *,
    duration: float,
    dt: float = 0.01,
    vehicle=None,
    controller,
    reference,
    current_ned=None,
    fin_rate_limit_rad_s: float | None = None,
    shaft_rate_limit_rpm_s: float | None = None,
    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
    min_surge_m_s: float = DEFAULT_MIN_SURGE_M_S,
    divergence_m: float = DEFAULT_DIVERGENCE_M,
    backend: str = "numba",
    raise_on_failure: bool = False,
) -> SimulationResult:
    """Closed loop of ``controller`` tracking ``reference`` on the Fossen matrix-form plant ``vehicle``
    (default ``remus100-mss``), RK4 with zero-order hold (module docstring).

    ``initial_state`` (12,) as ``REMUS_STATE_LABELS``; ``current_ned`` None, (3,) or (n+1, 3) [m/s];
    rate limits as :func:`auvtrack.control.remus_allocation.remus_limits`.
    """
    from ..vehicles.fossen_matrix import load_fossen_matrix_vehicle

    vehicle = vehicle or load_fossen_matrix_vehicle("remus100-mss")
    if getattr(vehicle, "family", None) != FOSSEN_PLANT_FAMILY:
        raise ConfigError(f"vehicle {getattr(vehicle, 'name', vehicle)!r} is not of family '{FOSSEN_PLANT_FAMILY}'")
    if backend not in ("numba", "numpy"):
        raise ConfigError(f"backend must be 'numba' or 'numpy', got {backend!r}")
    if controller is None or reference is None:
        raise ConfigError("the REMUS closed loop needs a controller and a reference (see auvtrack.planning.plan)")
    P = remus100_params(vehicle)
    lim = remus_limits(
        vehicle, fin_rate_limit_rad_s=fin_rate_limit_rad_s, shaft_rate_limit_rpm_s=shaft_rate_limit_rpm_s
    )
    x0 = check_initial_state(
        initial_state, closed_loop=True, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s
    )
    t, n = _grid(duration, dt)
    limits = dict(divergence_m=divergence_m, pitch_margin_rad=pitch_margin_rad, min_surge_m_s=min_surge_m_s)
    ref, ref_dot = sample_reference(reference, t)
    current = _current_array(current_ned, n)
    X = np.full((n + 1, 12), np.nan)
    UI = np.full((n + 1, 3), np.nan)
    u_cmd = np.full((n + 1, 3), np.nan)
    V3 = np.full(n + 1, np.nan)
    st = np.zeros(4)
    wall0 = time.perf_counter()
    code, last, extra = _run_kernel(
        controller, x0, ref, ref_dot, P, lim, dt, n, limits, current, X, UI, u_cmd, V3, st, backend
    )
    wall = time.perf_counter() - wall0
    status, last = Status.from_code(int(code)), int(last)
    result = _result(
        status, last, t, X, UI, u_cmd, V3, ref, st, extra, wall, limits, lim, vehicle, controller, dt, duration, backend
    )
    if raise_on_failure and not result.ok:
        raise SimulationError(f"simulation stopped ({status.value}): {result.message}", partial_result=result)
    return result
