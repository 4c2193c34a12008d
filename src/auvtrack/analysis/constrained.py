"""Section IV on the full NPS AUV II plant with the actuator-aware law ``constrained``.

:func:`run_constrained_section_iv` is the computation behind the issue #13 targets (one run, its
summary metrics); :func:`ablation` and :func:`sampled_region` are the evidence of
docs/controller.md section 10.  Pure computations, no I/O.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any

import numpy as np

from ..control import ParameterError, perturb_vehicle
from ..control.constrained import ABLATION_STAGES, ConstrainedController, ConstrainedRule, load_constrained_rule
from ..errors import ConfigError
from ..vehicles import default_full_pair, load_environment, load_vehicle
from .metrics import tracking_errors
from .reproduction import SECTION_IV_INITIAL_ERROR, initial_error, section_iv_reference

__all__ = [
    "current_ned",
    "section_iv_controller",
    "run_constrained_section_iv",
    "constrained_reproduction",
    "ablation",
    "sampled_region",
]


def current_ned(speed_m_s: float, direction_deg: float) -> np.ndarray:
    """Constant NED current [m/s] of the given speed flowing towards ``direction_deg`` (campaign convention)."""
    if not (math.isfinite(speed_m_s) and speed_m_s >= 0.0 and math.isfinite(direction_deg)):
        raise ConfigError(
            f"current speed must be >= 0 m/s and the direction finite, got {speed_m_s!r}, {direction_deg!r}"
        )
    a = math.radians(direction_deg)
    return np.array([speed_m_s * math.cos(a), speed_m_s * math.sin(a), 0.0])


@functools.lru_cache(maxsize=4)
def section_iv_plant_reference(duration: float = 300.0, dt: float = 0.01) -> Any:
    """The Sec. IV helix (56a-c) planned for the plant that flies it: the full NPS AUV II's trim on the
    helix (``plan(mode="consistent", plant="full")``: every npsauv.m equation holds to round-off), not
    model (6)'s attitude.  The default reference of the ``constrained`` runs on the full plant."""
    from ..planning import builtin_scenario

    return builtin_scenario("paper-helix").plan(mode="consistent", plant="full", duration=duration, dt=dt)


def section_iv_controller(*, stage: str | None = None, rule: ConstrainedRule | None = None):
    """(controller, plant parameter record) of the Sec. IV full-plant runs: the law on the paper vehicle
    with +10 % errors, allocating to ``nps-auv-ii-mss`` in its own environment (no current)."""
    from ..models.npsauv_params import npsauv_params

    full, design = default_full_pair()  # data: vehicles.registry (nps-auv-ii-mss, nps-auv-ii-paper)
    plant = load_vehicle(full)
    env = load_environment(plant.default_environment)
    ctrl = ConstrainedController(
        vehicle=perturb_vehicle(load_vehicle(design), ParameterError()),
        environment=load_environment("paper"),
        plant_vehicle=plant,
        plant_environment=env,
        stage=stage,
        rule=rule or load_constrained_rule(),
    )
    return ctrl, npsauv_params(plant, env)


def run_constrained_section_iv(
    *,
    stage: str | None = None,
    current_speed_m_s: float = 0.0,
    current_direction_deg: float = 0.0,
    initial_error_vector=None,
    duration: float = 300.0,
    dt: float = 0.01,
    reference=None,
    backend: str = "numba",
    rule: ConstrainedRule | None = None,
) -> dict:
    """Sec. IV (helix (56a-c), initial errors all +, +10 % controller errors) on the full plant
    ``nps-auv-ii-mss`` (npsauv.m, 1500 rpm, 20 deg fins, 0.1 s servos) with a constant current the
    controller is not told.  The reference defaults to the helix planned for the full plant
    (:func:`section_iv_plant_reference`); pass ``section_iv_reference("paper")`` for model (6)'s.
    Returns the result and its summary metrics."""
    from ..simulation import Guards, Output, simulate

    ref = reference if reference is not None else section_iv_plant_reference(duration, dt)
    ctrl, _ = section_iv_controller(stage=stage, rule=rule)
    plant = ctrl.plant_vehicle
    env = load_environment(plant.default_environment)
    plant_env = dataclasses.replace(env, current_ned_m_s=current_ned(current_speed_m_s, current_direction_deg))
    e0 = initial_error("+") if initial_error_vector is None else np.asarray(initial_error_vector, dtype=float)
    x0 = np.asarray(ref.state[0], dtype=float) + e0
    res = simulate(
        x0,
        duration=duration,
        dt=dt,
        plant="full",
        vehicle=plant,
        environment=plant_env,
        controller=ctrl,
        reference=ref,
        guards=Guards(pitch_margin_rad=math.radians(5.0), min_surge_m_s=0.2, divergence_m=1000.0),
        output=Output(raise_on_failure=False),
        backend=backend,
    )
    X = np.asarray(res.x)[:, :12]
    R = np.asarray(res.reference)[:, :12]
    epos, eeul = tracking_errors(X, R)
    return dict(
        result=res,
        stage=ctrl.stage,
        status=res.status.value,
        t_end_s=float(res.t[-1]),
        final_position_error_m=float(epos[-1]),
        max_position_error_m=float(np.max(epos)),
        final_euler_error_deg=float(np.linalg.norm(eeul[-1])),
        final_euler_errors_deg=tuple(float(a) for a in eeul[-1]),
        max_abs_shaft_cmd_rpm=res.stats["max_abs_shaft_cmd_rpm"],
        max_abs_fin_cmd_deg=res.stats["max_abs_fin_cmd_deg"],
    )


def ablation(
    *, current_speed_m_s: float = 0.0, current_direction_deg: float = 0.0, duration: float = 300.0
) -> list[dict]:
    """One row per ingredient stage of :data:`ABLATION_STAGES` (metrics without the result object)."""
    rows = []
    for stage in ABLATION_STAGES:
        r = run_constrained_section_iv(
            stage=stage,
            current_speed_m_s=current_speed_m_s,
            current_direction_deg=current_direction_deg,
            duration=duration,
        )
        rows.append(dict({k: v for k, v in r.items() if k != "result"}, stage=stage))
    return rows


def sampled_region(
    scales, n_per_scale: int, *, seed: int = 0, duration: float = 300.0, success_m: float = 0.1
) -> list[dict]:
    """Sampled region of attraction with every limit active: initial errors = scale x the Sec. IV
    magnitudes with seeded random signs; success = status ok and final position error <= success_m."""
    rng = np.random.default_rng(seed)
    ref = section_iv_reference("paper", duration=duration)
    rows = []
    for scale in scales:
        ok = 0
        finals = []
        for _ in range(n_per_scale):
            e0 = float(scale) * rng.choice([-1.0, 1.0], size=12) * SECTION_IV_INITIAL_ERROR
            r = run_constrained_section_iv(initial_error_vector=e0, duration=duration, reference=ref)
            good = r["status"] == "ok" and r["final_position_error_m"] <= success_m
            ok += int(good)
            finals.append(r["final_position_error_m"])
        rows.append(dict(scale=float(scale), runs=n_per_scale, successes=ok, worst_final_m=float(np.max(finals))))
    return rows


def constrained_reproduction(
    *,
    current_speed_m_s: float = 0.0,
    current_direction_deg: float = 0.0,
    stage: str | None = None,
    duration: float = 300.0,
    dt: float = 0.01,
    reference=None,
    error_signs: str = "+",
) -> tuple[dict, dict]:
    """(timeseries, summary) of :func:`run_constrained_section_iv` in the layout of
    ``reproduction.run_section_iv`` (``auvtrack reproduce --controller constrained``).

    ``delta_r_cmd``, ``delta_s_cmd`` hold the law's *unlimited* demands of (14), (15) (as the unsaturated
    commands of the other variants); what the plant received is in ``max_abs_shaft_cmd_rpm`` and
    ``max_abs_fin_cmd_deg``.  The law has no V3: that column is NaN and the Lyapunov check is void."""
    from ..models.paper import STATE_LABELS
    from .claims import compute_claims
    from .lyapunov import check_lyapunov_bound
    from .reproduction import TIMESERIES_COLUMNS

    ref = reference if reference is not None else section_iv_plant_reference(duration, dt)
    run = run_constrained_section_iv(
        stage=stage,
        current_speed_m_s=current_speed_m_s,
        current_direction_deg=current_direction_deg,
        initial_error_vector=initial_error(error_signs),
        duration=duration,
        dt=dt,
        reference=ref,
    )
    res = run["result"]
    X, R, U, Uc = (np.asarray(a) for a in (res.x[:, :12], res.reference[:, :12], res.u, res.u_cmd))
    ts = {"t": np.asarray(res.t)}
    ts.update({s: X[:, i] for i, s in enumerate(STATE_LABELS)})
    ts.update({f"{s}_ref": R[:, i] for i, s in enumerate(STATE_LABELS)})
    ts.update(
        T=U[:, 0],
        delta_r=U[:, 1],
        delta_s=U[:, 2],
        delta_b=U[:, 3],
        delta_r_cmd=Uc[:, 1],
        delta_s_cmd=Uc[:, 2],
        V3=np.full(len(res.t), np.nan),
    )
    assert set(ts) == set(TIMESERIES_COLUMNS)
    fin = float(run["result"].metadata["fin_limit_rad"])
    status = run["status"]
    summary = dict(
        variant="constrained",
        stage=run["stage"],
        plant="full",
        reference="full-plant trim" if reference is None else getattr(ref, "mode", "paper"),
        status=status,
        message=res.message,
        t_end_s=run["t_end_s"],
        duration_s=duration,
        dt_s=dt,
        final_position_error_m=run["final_position_error_m"],
        final_euler_error_deg=run["final_euler_error_deg"],
        final_euler_errors_deg=dict(zip(("phi", "theta", "psi"), run["final_euler_errors_deg"])),
        max_position_error_m=run["max_position_error_m"],
        rudder_saturated_fraction=float(np.mean(np.abs(Uc[:, 1]) > fin)),  # demand beyond the range
        stern_saturated_fraction=float(np.mean(np.abs(Uc[:, 2]) > fin)),
        max_abs_shaft_cmd_rpm=run["max_abs_shaft_cmd_rpm"],
        max_abs_fin_cmd_deg=run["max_abs_fin_cmd_deg"],
        current=dict(speed_m_s=current_speed_m_s, direction_deg=current_direction_deg),
        claims=compute_claims(ts, fin_limit_rad=fin, status=status),
        lyapunov=dict(
            check_lyapunov_bound(ts["t"], ts["V3"], completed=(status == "ok")).as_dict(),
            equation="none: the constrained law has no V3",
        ),
        initial_error=dict(zip(STATE_LABELS, map(float, initial_error(error_signs)))),
        parameter_error=dict(hydro_fraction=0.10, signs="plus", seed=None, rigid_body_fraction=0.0),
        fin_limit_deg=math.degrees(fin),
        wall_time_s=float(res.stats["wall_time_s"]),
    )
    return ts, summary
