"""Helpers of the full NPS AUV II plant (MSS npsauv.m, 17 states): initial actuator states, applied
inputs, the propeller domain, and the numpy twins of its loops.  The plant itself is registered as
``"npsauv"`` (the full plant of family ``npsauv``) by ``simulation/npsauv_plant.py``; run it with
``simulate(..., plant="full")``.

Option (not a default) of the closed loop: a *propeller-aware* shaft command,
``Actuators(prop_floor=...)`` of ``simulate()``.  The shaft command n is raised to at least
``prop_floor * u / 0.012`` rad/s, i.e. the advance ratio prop = 0.012 n / u stays >= prop_floor.

* ``prop_floor = None`` or ``-inf``: no floor (``reproduce --plant full``).
* ``prop_floor = 0``: no reverse thrust.
* ``prop_floor = -PROP_DOMAIN_LIMIT * margin`` with 0 < margin < 1 (``domain_prop_floor()``):
  reverse thrust allowed while Ct = 0.008 L^2 |prop| prop / 2 >= -margin^2 > -1, inside the domain of
  the npsauv.m propeller model (it is undefined for Ct < -1, ``models.npsauv``).  The floor is set
  from u at the sample; u falls during the step, so the margin must leave room (0.9 is used).

The result's ``stats`` hold ``model_status`` (``models.npsauv.STATUS_*`` of the RK4 stage that
stopped the run, 0 if none) and ``failed_stage`` (1..4), so that a ``nonfinite`` stop can be told
apart: propeller domain (1, also named in the message) or a non-finite derivative (2).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import ConfigError, ControlError
from ..models.npsauv import (
    PROP_EPS,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_PROPELLER_DOMAIN,
    npsauv_rhs,
    paper_inputs_to_full_commands,
)
from ._common import _closed_loop_numpy
from .result import Status

__all__ = [
    "full_initial_state",
    "applied_paper_inputs",
    "prop_domain_limit",
    "domain_prop_floor",
    "sent_command_stats",
]


def full_initial_state(state12: Any, params: Any) -> np.ndarray:
    """Extend a (12,) rigid-body state with actuator states: fins at 0, shaft speed at which the
    propeller balances the hull drag at the initial surge speed (prop = 1, n = u / 0.012 rad/s)."""
    x = np.zeros(17)
    x[:12] = state12
    u = max(float(state12[0]), 0.0)
    x[16] = u / params.k_adv * 60.0 / (2.0 * math.pi)
    return x


def applied_paper_inputs(x17: np.ndarray, params: Any) -> np.ndarray:
    """(N, 4) [T, delta_r, delta_s, delta_b] actually acting: fins from the actuator states
    (delta_b = port bow plane), T = r2 Cd0 u^2 |prop| prop from the shaft state."""
    u = x17[:, 0]
    n = x17[:, 16] * 2.0 * math.pi / 60.0
    prop = params.k_adv * n / (u + PROP_EPS)
    T = params.r2 * params.Cd0 * u * u * np.abs(prop) * prop
    return np.column_stack([T, x17[:, 12], x17[:, 13], x17[:, 14]])


def prop_domain_limit(params: Any) -> float:
    """|prop| at which Ct = 0.008 L^2 |prop| prop / 2 reaches -1 (2.983 for L = 5.3 m)."""
    return math.sqrt(2.0 / (params.k_thrust * params.L**2))


def domain_prop_floor(params: Any, margin: float = 0.9) -> float:
    """``-margin * prop_domain_limit``: reverse thrust kept inside the propeller model (0 < margin < 1)."""
    if not (0.0 < margin < 1.0):
        raise ConfigError(f"propeller-domain margin must be in (0, 1), got {margin!r}")
    return -margin * prop_domain_limit(params)


def sent_command_stats(UI: np.ndarray, last: int) -> dict[str, float]:
    """The largest commands sent to the plant, after every limit of the law and the loop (closed loops)."""
    sent = UI[: last + 1]
    return dict(
        max_abs_shaft_cmd_rpm=float(np.nanmax(np.abs(sent[:, 4]), initial=0.0)),
        max_abs_fin_cmd_deg=float(np.degrees(np.nanmax(np.abs(sent[:, :4]), initial=0.0))),
    )


def _rk4_first_status_numpy(x: np.ndarray, ui: np.ndarray, P: Any, dt: float) -> tuple[Any, int, int]:
    """Numpy twin of ``_kernels.loop_full.rk4_step_full_first_status``: (x_next or None, model status, stage)."""

    def f(s: np.ndarray) -> tuple[Any, int]:
        try:
            d = npsauv_rhs(0.0, s, ui, P)
        except ControlError:  # the propeller model is undefined
            return None, STATUS_PROPELLER_DOMAIN
        except (ArithmeticError, ValueError):  # a NaN / inf state (ConfigError) or a failed operation
            return None, STATUS_NONFINITE
        return (d, STATUS_OK) if np.all(np.isfinite(d)) else (None, STATUS_NONFINITE)

    k1, s = f(x)
    if k1 is None:
        return None, s, 1
    k2, s = f(x + 0.5 * dt * k1)
    if k2 is None:
        return None, s, 2
    k3, s = f(x + 0.5 * dt * k2)
    if k3 is None:
        return None, s, 3
    k4, s = f(x + dt * k3)
    if k4 is None:
        return None, s, 4
    return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), STATUS_OK, 0


def _closed_loop_full_numpy(
    x0: np.ndarray,
    ref: np.ndarray,
    ref_dot: np.ndarray,
    P: Any,
    controller: Any,
    dt: float,
    n: int,
    fin_limit: float,
    fin_rate: float,
    pitch_limit: float,
    min_surge: float,
    divergence_m: float,
    prop_floor: float,
    X: np.ndarray,
    UI: np.ndarray,
    u_cmd: np.ndarray,
    V3: np.ndarray,
    stats: dict[str, Any],
) -> tuple[Status, int]:
    """Pure-numpy twin of ``_kernels.loop_full.closed_loop_full``: the shared loop
    ``simulate._closed_loop_numpy`` with the full plant's command mapping (plus the shaft floor)
    and RK4 step; adds ``model_status`` and ``failed_stage`` to ``stats``."""
    failure = dict(model_status=0, failed_stage=0)

    def plant_inputs(tau: np.ndarray, x: np.ndarray) -> np.ndarray:
        ui = paper_inputs_to_full_commands(tau[0], tau[1], tau[2], tau[3], x[0], P)
        if prop_floor > -math.inf:
            rpm_min = prop_floor * x[0] / P.k_adv * 60.0 / (2.0 * math.pi)
            if ui[4] < rpm_min:
                ui[4] = rpm_min
        return ui

    def plant_step(x: np.ndarray, ui: np.ndarray) -> Any:
        x_next, failure["model_status"], failure["failed_stage"] = _rk4_first_status_numpy(x, ui, P, dt)
        return x_next

    status, k = _closed_loop_numpy(
        x0,
        ref,
        ref_dot,
        controller,
        n,
        fin_limit,
        fin_rate * dt,
        pitch_limit,
        min_surge,
        divergence_m,
        X,
        UI,
        u_cmd,
        V3,
        stats,
        plant_inputs=plant_inputs,
        plant_step=plant_step,
    )
    stats.update(failure)
    return status, k
