"""Replay of one campaign run of ``constrained`` with the law's internal state on every sample, and the
classification of a failed run (issue #13: why some campaign runs miss 0.1 m; docs/controller.md 10.7).

:func:`replay_run` flies one full-plant run of a ``constrained`` controller with the loop body of
``simulation/_kernels/loop_constrained.py`` (given the same initial state, controller and current as a campaign
run -- ``campaign.build_run``, ``campaign.current_grid`` -- it is that run) and stores, besides the plant state
and the commands, the controller state (integrators, compensators, command filters) of every sample, which the
campaign's batch loop does not keep.  :func:`classify` names what a run did from those series (numbers).
Pure computation, no I/O.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..control.constrained_kernel import STATE_SIZE, ConstrainedState
from ..simulation.replay_constrained import ST_OK, replay_loop

__all__ = ["STATE_FIELDS", "replay_run", "classify", "CLASSES"]

STATE_FIELDS = ConstrainedState._fields
"""Names of the columns of the replay's ``cstate`` series (the controller state after each sample)."""

CLASSES = ("ok", "late", "limit-cycle", "slow", "failed")
"""What :func:`classify` returns: met the bound; *late*: above the bound at the end, still converging, after an
episode with the rudder in its stops (at its limit more than 5 % of the first ``episode_s``); *limit-cycle*:
above the bound with the rudder still in its stops in the last ``window_s`` (more than 5 % of it: the relay
signature of 10.7); *slow*: above the bound without such an episode (a linear slow
convergence); status not ok."""


def replay_run(
    x0: Any,
    controller: Any,
    reference: Any,
    *,
    current: Any,
    duration: float,
    dt: float,
    divergence_m: float,
    plant_vehicle: Any = None,
    plant_environment: Any = None,
) -> dict[str, Any]:
    """One full-plant run of a ``constrained`` controller, every sample stored.

    x0 (12,) rigid-body state; reference with ``state``/``state_dot`` sampled on the grid (a campaign's
    ``SampledReference`` or a planned ``Reference``); current (C, 3) NED grid current (C = 1: constant, or
    n + 1); the plant is ``plant_vehicle`` (default: the controller's) in ``plant_environment`` (its current
    is not used: ``current`` is).  A campaign run: ``campaign.build_run`` gives x0 and the controller,
    ``campaign.current_grid`` the current (the campaign's guards: default pitch margin and surge floor).

    Returns t (n+1,), x (n+1, 17) plant states, ref (n+1, 12), cmd (n+1, 5) commands sent
    [delta_r, delta_s, delta_bp, delta_bs, n_rpm], demand (n+1, 4) the law's unlimited [T, delta_r,
    delta_s, delta_b], cstate (n+1, 17) (:data:`STATE_FIELDS`), status (int, ``_kernels.loop`` codes),
    last (index of the last sample), controller, fin_max_rad."""
    from ..models.npsauv import VARIANTS, NpsAuvModel
    from ..simulation.full import full_initial_state
    from ..simulation.options import Guards
    from ..vehicles import load_environment

    plant = controller.plant_vehicle if plant_vehicle is None else plant_vehicle
    env = plant_environment or load_environment(plant.default_environment)
    P = NpsAuvModel(plant, env, VARIANTS[0]).params
    n = int(round(duration / dt))
    X0 = full_initial_state(np.asarray(x0, dtype=float), P)
    s0 = controller.initial_state(X0)
    g = Guards(divergence_m=divergence_m)
    limits = np.array([g.pitch_limit_rad, g.min_surge_m_s, g.divergence_m])
    out_x = np.full((n + 1, 17), np.nan)
    out_ui = np.full((n + 1, 5), np.nan)
    out_dem = np.full((n + 1, 4), np.nan)
    out_s = np.full((n + 1, STATE_SIZE), np.nan)
    cur = np.ascontiguousarray(np.asarray(current, dtype=np.float64).reshape(-1, 3))
    R = np.ascontiguousarray(np.asarray(reference.state)[: n + 1, :12])
    Rd = np.ascontiguousarray(np.asarray(reference.state_dot)[: n + 1, :12])
    c = controller
    status, last = replay_loop(
        X0, R, Rd, P, c.model, c.propeller, c.gains, s0, dt, n, limits, cur, out_x, out_ui, out_dem, out_s
    )
    return dict(
        t=np.arange(n + 1) * dt,
        x=out_x,
        ref=R,
        cmd=out_ui,
        demand=out_dem,
        cstate=out_s,
        status=int(status),
        last=int(last),
        controller=controller,
        fin_max_rad=float(controller.fin_limit_rad),
    )


def lateral_error(rep: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(along, lateral, vertical) position error in the reference's horizontal path frame [m]:
    Rz(psi_R)^T (eta1 - eta1_R)."""
    e = rep["x"][:, 6:9] - rep["ref"][:, 6:9]
    c, s = np.cos(rep["ref"][:, 11]), np.sin(rep["ref"][:, 11])
    return c * e[:, 0] + s * e[:, 1], -s * e[:, 0] + c * e[:, 1], e[:, 2]


def classify(
    rep: dict[str, Any], *, bound_m: float = 0.1, window_s: float = 100.0, episode_s: float = 100.0
) -> tuple[str, dict[str, float]]:
    """Name what a replayed run did (:data:`CLASSES`) and the numbers behind it: the rudder's time fraction at
    its limit (|delta_r| >= 0.999 fin_max) in the first ``episode_s`` and in the last ``window_s``, the lateral
    peak-to-peak there, the largest position error and when it happened."""
    t = rep["t"]
    last = rep["last"]
    pos = np.linalg.norm(rep["x"][: last + 1, 6:9] - rep["ref"][: last + 1, 6:9], axis=1)
    along, lat, ver = lateral_error(rep)
    dt = float(t[1] - t[0])
    w = max(int(round(window_s / dt)), 4)
    sl = slice(max(last + 1 - w, 0), last + 1)
    first = slice(0, min(max(int(round(episode_s / dt)), 1), last + 1))
    at_lim = np.abs(rep["cmd"][:, 0]) >= 0.999 * rep["fin_max_rad"]
    k_max = int(np.argmax(pos))
    numbers = dict(
        final_position_error_m=float(pos[-1]),
        max_position_error_m=float(pos[k_max]),
        time_of_max_s=float(t[k_max]),
        max_along_track_lag_m=float(-np.min(along[: last + 1])),
        rudder_at_limit_first=float(np.mean(at_lim[first])),
        rudder_at_limit_last=float(np.mean(at_lim[sl])),
        lateral_peak_to_peak_last_m=float(np.ptp(lat[sl])),
        lateral_final_m=float(lat[last]),
        vertical_final_m=float(ver[last]),
        along_final_m=float(along[last]),
        shaft_at_limit_first=float(
            np.mean(np.abs(rep["cmd"][first, 4]) >= 0.999 * rep["controller"].propeller.n_max_rpm)
        ),
    )
    if rep["status"] != ST_OK:
        return "failed", numbers
    if numbers["final_position_error_m"] <= bound_m:
        return "ok", numbers
    if numbers["rudder_at_limit_last"] > 0.05:
        return "limit-cycle", numbers
    if numbers["rudder_at_limit_first"] > 0.05:
        return "late", numbers
    return "slow", numbers
