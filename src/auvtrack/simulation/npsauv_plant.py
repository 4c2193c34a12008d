"""Plant ``"npsauv"``: the full NPS AUV II (MSS npsauv.m, 17 states), the full plant of family ``npsauv``.

Registered at import (``simulation/simulate.py`` imports this module) with its open loop and three
closed loops and its batch loop (``batch_full.run_batch_full``): ``law`` (this module: ``_kernels.loop_full.closed_loop_full`` or its numpy twin in
``full.py``), ``constrained`` (``full_constrained.py``) and ``sampled`` (``sampled.py``).  The plant's
helpers (initial actuator states, applied inputs, the propeller-aware shaft floor) are in ``full.py``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..models.npsauv import FULL_STATE_LABELS, STATUS_PROPELLER_DOMAIN, VARIANTS, NpsAuvModel, NpsAuvParams
from ._common import check_initial_state, controller_kernel_arguments, sample_reference
from .batch_full import run_batch_full
from .full import (
    _closed_loop_full_numpy,
    _rk4_first_status_numpy,
    applied_paper_inputs,
    full_initial_state,
    sent_command_stats,
)
from .full_constrained import constrained_loop
from .guards import first_violation
from .options import Guards
from .plants import LoopRun, RunSetup, register_plant
from .result import Status
from .sampled import sampled_loop

__all__ = ["NPSAUV"]

_PROPELLER_DOMAIN_NOTE = " (propeller model undefined: Ct < -1, reverse thrust)"


def _params(vehicle: Any, environment: Any, variant: str | None) -> NpsAuvParams:
    return NpsAuvModel(vehicle, environment, variant or VARIANTS[0]).params


def _initial_state(x0: Any, closed_loop: bool, guards: Guards, P: NpsAuvParams) -> np.ndarray:
    """(17,) as given (rigid body checked, actuator states finite) or (12,) extended by ``full_initial_state``."""
    x = np.array(x0, dtype=np.float64)
    margin, surge = guards.pitch_margin_rad, guards.min_surge_m_s
    if x.shape == (12,):
        x12 = check_initial_state(x, closed_loop=closed_loop, pitch_margin_rad=margin, min_surge_m_s=surge)
        return full_initial_state(x12, P)
    if x.shape == (17,):
        check_initial_state(x[:12], closed_loop=closed_loop, pitch_margin_rad=margin, min_surge_m_s=surge)
        if not np.all(np.isfinite(x)):
            raise ConfigError(f"initial actuator states must be finite, got {x[12:]}")
        return x
    raise ConfigError(f"initial_state for the full plant must have 12 or 17 entries {FULL_STATE_LABELS}, got {x.shape}")


def _message_note(stats: Mapping[str, Any]) -> str:
    return _PROPELLER_DOMAIN_NOTE if stats.get("model_status") == STATUS_PROPELLER_DOMAIN else ""


def _commands(inputs: Any, t: np.ndarray, n: int) -> np.ndarray:
    if callable(inputs):
        ui = np.array([np.asarray(inputs(float(tk)), dtype=float) for tk in t[:-1]])
    else:
        ui = np.asarray(inputs, dtype=float)
        if ui.shape == (5,):
            ui = np.tile(ui, (n, 1))
    if ui.shape != (n, 5) or not np.all(np.isfinite(ui)):
        raise ConfigError(
            "full-plant inputs must be finite: (5,) commands [delta_r, delta_s, delta_bp, delta_bs "
            f"(rad), n (rpm)], ({n}, 5) per step, or a callable t -> (5,)"
        )
    return np.ascontiguousarray(ui)


def _open_loop(s: RunSetup, inputs: Any) -> LoopRun:
    """The five actuator commands held per step; the plant's actuator model limits them itself."""
    if s.actuators.given:
        raise ConfigError(
            f"Actuators({', '.join(s.actuators.given)}) act on a closed loop's commands; full-plant open-loop "
            "inputs are the actuator commands (limited by the plant's actuator model): leave actuators=None"
        )
    n, P = s.n, s.params
    ui = _commands(inputs, s.t, n)
    X = np.full((n + 1, 17), np.nan)
    if s.backend == "numba":
        from ._kernels.loop_full import open_loop_full

        last, mstat, stage = open_loop_full(s.x0, ui, P, float(s.dt), n, X)
    else:
        X[0] = s.x0
        last = n
        mstat = stage = 0
        for k in range(n):
            x_next, mstat, stage = _rk4_first_status_numpy(X[k], ui[k], P, s.dt)
            if x_next is None:
                last = k
                break
            X[k + 1] = x_next
            if not np.all(np.isfinite(X[k + 1])):
                last = k
                break
    last = int(last)
    status = Status.OK if last == n else Status.NONFINITE
    # the run guards of every path (guards.py): attitude and non-finite; model (6)'s surge floor is not
    # applied to npsauv.m, whose own domain check (the propeller model) stops a run as `nonfinite`
    k, guard = first_violation(X[: last + 1], pitch_margin_rad=s.guards.pitch_margin_rad, min_surge_m_s=-math.inf)
    if guard is not Status.OK:
        status, last = guard, k
    return LoopRun(status=status, last=last, x=X, stats=dict(model_status=int(mstat), failed_stage=int(stage)))


def _law_loop(s: RunSetup, controller: Any, reference: Any) -> LoopRun:
    """A control law compiled into the full plant's RK4 loop (``closed_loop_full``), or its numpy twin;
    the law's [T, delta_r, delta_s, delta_b] becomes fin and shaft commands (``Actuators.prop_floor``)."""
    n, g, P = s.n, s.guards, s.params
    floor = -math.inf if s.actuators.prop_floor is None else float(s.actuators.prop_floor)
    ref, ref_dot = sample_reference(reference, s.t)
    X = np.full((n + 1, 17), np.nan)
    UI = np.full((n + 1, 5), np.nan)
    u_cmd = np.full((n + 1, 4), np.nan)
    V3 = np.full(n + 1, np.nan)
    stats: dict[str, Any] = {}
    if s.backend == "numba":
        from ._kernels.loop import N_RUN_STATS
        from ._kernels.loop_full import closed_loop_full

        cs, c, gr, v = controller_kernel_arguments(controller)
        st = np.zeros(N_RUN_STATS)
        code, last, mstat, stage = closed_loop_full(
            cs, s.x0, ref, ref_dot, P, c, gr, v, float(s.dt), n, s.fin_limit, s.fin_rate,
            g.pitch_limit_rad, g.min_surge_m_s, g.divergence_m, floor, X, UI, u_cmd, V3, st,
        )  # fmt: skip
        status = Status.from_code(code)
        stats.update(
            max_position_error_m=float(st[0]),
            rudder_saturated_steps=int(st[1]),
            stern_saturated_steps=int(st[2]),
            model_status=int(mstat),
            failed_stage=int(stage),
        )
    else:
        status, last = _closed_loop_full_numpy(
            s.x0, ref, ref_dot, P, controller, s.dt, n, s.fin_limit, s.fin_rate,
            g.pitch_limit_rad, g.min_surge_m_s, g.divergence_m, floor, X, UI, u_cmd, V3, stats,
        )  # fmt: skip
    stats.update(sent_command_stats(UI, int(last)))
    extra = {}
    if s.actuators.prop_floor is not None:
        extra = dict(prop_floor=floor, shaft_limit_rpm=s.vehicle.propulsion.max_speed_rpm)
    return LoopRun(
        status=status, last=int(last), x=X, u_cmd=u_cmd, lyapunov=V3, reference=ref, stats=stats, metadata=extra
    )


NPSAUV = register_plant(
    "npsauv",
    family="npsauv",
    description="NPS AUV II, MSS npsauv.m, 17 states",
    variants=VARIANTS,
    state_labels=FULL_STATE_LABELS,
    params=_params,
    initial_state=_initial_state,
    open_loop=_open_loop,
    loops={"law": _law_loop, "constrained": constrained_loop, "sampled": sampled_loop},
    applied_inputs=applied_paper_inputs,
    message_note=_message_note,
    batch=run_batch_full,
    full=True,
)
