"""Section IV of the paper as a computation: helix, initial errors, 10 % parameter errors, 300 s.

``run_section_iv()`` returns the time series (the ``timeseries.csv`` columns) and the summary
(``summary.json``) of one variant; files are written by ``auvtrack reproduce`` (presentation).
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ..control import BacksteppingController, ParameterError, load_gains, perturb_vehicle
from ..errors import ConfigError
from ..models.paper import FILE_STATE_ORDER, STATE_LABELS
from ..vehicles import default_full_vehicle, default_vehicle, load_environment, load_vehicle
from .claims import compute_claims
from .lyapunov import check_lyapunov_bound
from .metrics import tracking_errors

__all__ = ["SECTION_IV_INITIAL_ERROR", "TIMESERIES_COLUMNS", "initial_error", "section_iv_reference", "run_section_iv"]

# Sec. IV magnitudes, in STATE_LABELS order: |u_e| 0.1 m/s, |v_e| 0.01, |w_e| 1e-3, p_e = q_e = r_e = 0,
# |x_e| = |y_e| = 0.3 m, |z_e| = 0.2 m, |phi_e| = |theta_e| = |psi_e| = 2 deg.
SECTION_IV_INITIAL_ERROR = np.array(
    [0.1, 0.01, 1e-3, 0.0, 0.0, 0.0, 0.3, 0.3, 0.2, math.radians(2), math.radians(2), math.radians(2)]
)

_CSV_STATES = FILE_STATE_ORDER
TIMESERIES_COLUMNS = (
    ("t",)
    + _CSV_STATES
    + tuple(f"{s}_ref" for s in _CSV_STATES)
    + ("T", "delta_r", "delta_s", "delta_b", "delta_r_cmd", "delta_s_cmd", "V3")
)
"""Columns of a run's time series (``timeseries.parquet`` / ``timeseries.csv``), in order: positions and
angles first (``auvtrack.models.paper.FILE_STATE_ORDER``), as in the plan CSV and ``to_dataframe()``."""


def initial_error(signs: str = "+") -> np.ndarray:
    """Sec. IV initial error with signs: ``"+"`` (all positive, default), ``"-"``, or 12 characters of +/-."""
    if signs in ("+", "-"):
        s = np.full(12, 1.0 if signs == "+" else -1.0)
    elif len(signs) == 12 and set(signs) <= {"+", "-"}:
        s = np.array([1.0 if c == "+" else -1.0 for c in signs])
    else:
        raise ConfigError(
            f"initial-error signs must be '+', '-' or 12 characters of +/- in the order "
            f"{', '.join(STATE_LABELS)}; got {signs!r}"
        )
    return s * SECTION_IV_INITIAL_ERROR


def section_iv_reference(
    mode: str = "paper", *, duration: float = 300.0, dt: float = 0.01, vehicle=None, environment=None
):
    """The helix (56a-c) planned by ``auvtrack.planning.plan()`` (``mode`` "paper" or "consistent")."""
    from ..planning import builtin_scenario, plan

    if mode not in ("paper", "consistent"):
        raise ConfigError(f"reference must be 'paper' or 'consistent', got {mode!r}")
    sc = builtin_scenario("paper-helix")
    return plan(
        sc.curve,
        mode=mode,
        duration=duration,
        dt=dt,
        vehicle=vehicle or sc.vehicle,
        environment=environment or sc.environment,
        fin_limit_rad=sc.fin_limit_rad,
    )


def run_section_iv(
    variant: str = "printed",
    *,
    plant: str = "paper",
    reference=None,
    reference_mode: str = "paper",
    duration: float = 300.0,
    dt: float = 0.01,
    parameter_error: ParameterError | None = None,
    error_signs: str = "+",
    gains=None,
    fin_limit_deg: float | None = None,
    initial_error_vector=None,
    vehicle=None,
    environment=None,
    with_claims: bool = True,
    plant_current_ned_m_s=None,
) -> tuple[dict, dict]:
    """One Section IV run.

    Parameters
    ----------
    variant : {"printed", "corrected"}
    plant : {"paper", "full"}
        Model (6) or the full NPS AUV II model (the controller is always designed on (6)).
    reference : Reference, optional
        Default: ``section_iv_reference()`` with ``reference_mode``.
    duration, dt : float [s]
    parameter_error : ParameterError
        Controller's parameter errors; default +10 % on every hydrodynamic coefficient.
    error_signs : str
        See ``initial_error()``.
    gains : BacksteppingGains, optional
        Default the paper's.
    fin_limit_deg : float, optional
        Default the gains file's (30 deg).
    initial_error_vector : (12,) array, optional
        Initial state minus reference state; overrides ``error_signs`` (used by ``auvtrack simulate``).
    vehicle, environment : optional
        Paper-plant vehicle and the controller's nominal parameters (default the paper's NPS AUV II,
        rho = 1000); the full plant always uses its own (MSS) data, rho = 1025.  ``summary["environment"]``
        records the plant's density (``rho``) and the controller's (``controller_rho``).
    with_claims : bool (evaluate the Section IV claims; only meaningful for the Sec. IV experiment)
    plant_current_ned_m_s : (3,) array, optional
        A constant NED current [m/s] in the plant's environment only (the controller is not told it).

    Returns
    -------
    (timeseries, summary) : dict column -> (N,) array, JSON-ready dict
    """
    from ..simulation import Actuators, Output, simulate

    vehicle = vehicle or load_vehicle(default_vehicle())
    env = environment or load_environment("paper")
    gains = gains or load_gains()
    fin = gains.fin_limit_rad if fin_limit_deg is None else math.radians(fin_limit_deg)
    perr = parameter_error or ParameterError()
    ref = reference if reference is not None else section_iv_reference(reference_mode, duration=duration, dt=dt)
    ctrl = BacksteppingController(vehicle=perturb_vehicle(vehicle, perr), environment=env, gains=gains, variant=variant)
    e0 = _initial_error_vector(error_signs, initial_error_vector)
    x0 = np.asarray(ref.state[0], dtype=float) + e0
    wall = time.perf_counter()
    plant_vehicle, plant_env = _plant_data(plant, vehicle, env, plant_current_ned_m_s)
    res = simulate(
        x0,
        duration=duration,
        dt=dt,
        plant=plant,
        vehicle=plant_vehicle,
        environment=plant_env,
        controller=ctrl,
        reference=ref,
        actuators=Actuators(fin_limit_rad=fin),
        output=Output(raise_on_failure=False),
    )
    wall = time.perf_counter() - wall
    ts = _timeseries(res)
    setup = (variant, plant, ref, reference_mode, duration, dt, fin, e0, perr, env, gains, wall)
    summary = _summary(res, ts, setup, with_claims=with_claims, plant_current_ned_m_s=plant_current_ned_m_s)
    return ts, summary


def _plant_data(plant: str, vehicle, env, current) -> tuple:
    """The plant's vehicle and environment: each plant uses its own data by default (the full plant
    the default full-plant vehicle, ``vehicles.default_full_vehicle()``, and its water; model (6) the
    controller's), with ``current`` [m/s, NED] if given."""
    plant_vehicle, plant_env = (None, None) if plant == "full" else (vehicle, env)
    if current is not None:
        base = plant_env or load_environment(load_vehicle(default_full_vehicle()).default_environment)
        plant_env = dataclasses.replace(base, current_ned_m_s=np.asarray(current, dtype=float))
    return plant_vehicle, plant_env


def _initial_error_vector(error_signs: str, initial_error_vector) -> np.ndarray:
    """The run's initial error: ``initial_error(error_signs)`` unless a (12,) vector is given (checked)."""
    e0 = initial_error(error_signs) if initial_error_vector is None else np.asarray(initial_error_vector, dtype=float)
    if e0.shape != (12,) or not np.all(np.isfinite(e0)):
        raise ConfigError(f"initial error must be 12 finite numbers {STATE_LABELS}, got {e0!r}")
    return e0


def _timeseries(res) -> dict:
    """The ``TIMESERIES_COLUMNS`` of one run (first 12 states, reference, applied and commanded inputs, V3)."""
    X = np.asarray(res.x)[:, :12]
    R = np.asarray(res.reference)[:, :12]
    U = np.asarray(res.u)[:, :4]
    Uc = np.asarray(res.u_cmd)[:, :4]
    ts = {"t": np.asarray(res.t)}
    for i, s in enumerate(STATE_LABELS):
        ts[s] = X[:, i]
    for i, s in enumerate(STATE_LABELS):
        ts[f"{s}_ref"] = R[:, i]
    ts.update(
        T=U[:, 0],
        delta_r=U[:, 1],
        delta_s=U[:, 2],
        delta_b=U[:, 3],
        delta_r_cmd=Uc[:, 1],
        delta_s_cmd=Uc[:, 2],
        V3=np.asarray(res.lyapunov),
    )
    return ts


def _summary(res, ts, setup: tuple, *, with_claims: bool, plant_current_ned_m_s=None) -> dict:
    """The JSON-ready summary of one Section IV run (final and maximum errors, saturation, claims, setup).

    ``setup = (variant, plant, reference, reference_mode, duration, dt, fin_limit_rad, e0,
    parameter_error, controller environment, gains, wall time)`` as in ``run_section_iv``; the plant's
    constant current, if any, is recorded with the environment."""
    variant, plant, ref, reference_mode, duration, dt, fin, e0, perr, env, gains, wall = setup
    X = np.asarray(res.x)[:, :12]
    R = np.asarray(res.reference)[:, :12]
    Uc = np.asarray(res.u_cmd)[:, :4]
    status = res.status.value
    epos, eeul = tracking_errors(X, R)
    finite = np.isfinite(epos)
    last = int(np.nonzero(finite)[0][-1]) if finite.any() else 0
    claims = compute_claims(ts, fin_limit_rad=fin, status=status) if with_claims else []
    lyap = check_lyapunov_bound(ts["t"], ts["V3"], completed=(status == "ok"))
    summary = dict(
        variant=variant,
        controller=variant,
        plant=plant,
        reference=getattr(ref, "mode", reference_mode),
        status=status,
        vehicle=res.metadata.get("vehicle"),
        density_kg_m3=res.metadata.get("density_kg_m3"),
        message=res.message,
        t_end_s=float(ts["t"][last]),
        duration_s=duration,
        dt_s=dt,
        final_position_error_m=float(epos[last]),
        final_euler_error_deg=float(np.linalg.norm(eeul[last])),  # |(phi_e, theta_e, psi_e)|, as campaigns
        final_euler_errors_deg=dict(zip(("phi", "theta", "psi"), map(float, eeul[last]))),
        max_position_error_m=float(np.nanmax(epos)),
        rudder_saturated_fraction=float(np.mean(np.abs(Uc[: last + 1, 1]) > fin)),
        stern_saturated_fraction=float(np.mean(np.abs(Uc[: last + 1, 2]) > fin)),
        claims=claims,
        lyapunov=dict(lyap.as_dict(), equation="(53)-(55) with V3 of (45)"),
        initial_error=dict(zip(STATE_LABELS, map(float, e0))),
        parameter_error=dict(
            hydro_fraction=perr.hydro_fraction,
            signs=perr.signs,
            seed=perr.seed,
            rigid_body_fraction=perr.rigid_body_fraction,
        ),
        fin_limit_deg=math.degrees(fin),
        # the plant's water: model (6) the paper's rho = 1000, the full plant its MSS data (rho = 1025);
        # the controller's own model always uses ``env`` (default rho = 1000)
        environment=dict(
            rho=float(res.metadata["density_kg_m3"]),
            name=str(res.metadata["environment"]),
            controller_rho=float(env.density_kg_m3),
            **({} if plant_current_ned_m_s is None else {"current_ned_m_s": [float(c) for c in plant_current_ned_m_s]}),
        ),
        wrap_angles=_wraps_angles(gains),
        gains=_gains_dict(gains),
        wall_time_s=wall,
    )
    return summary


def _wraps_angles(gains) -> bool:
    """Whether the law wraps its Euler errors: the backstepping gains' ``wrap_angles``; the constrained
    law's gains (``ConstrainedGains``) have no such switch, its Euler errors (8) are always wrapped."""
    return bool(getattr(gains, "wrap_angles", True))


def _gains_dict(gains) -> dict:
    """The summary's ``gains``: the backstepping law's gains, or every field of a NamedTuple of gains."""
    if hasattr(gains, "_asdict"):
        return {k: float(v) for k, v in gains._asdict().items()}
    if not hasattr(gains, "k") and dataclasses.is_dataclass(gains):  # another law's gains (PidLosGains)
        return {f.name: getattr(gains, f.name) for f in dataclasses.fields(gains)}
    return {
        k: getattr(gains, k)
        for k in ("k", "k1", "k2", "k3", "c_zu1", "c_zu3", "c_zq1", "c_zq3", "c_zr1", "c_zr3", "c_p", "c_q", "c_r")
    }
