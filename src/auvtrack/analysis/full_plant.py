"""Why the controller designed on model (6) fails on the full NPS AUV II plant: an ablation study.

Starting from ``auvtrack reproduce --plant full`` (Sec. IV helix, +10 % controller parameter
errors, the paper's gains, fins commanded up to 30 deg), each ``FullPlantCase`` removes (or
adds) differences between the two plants and between the controller's assumptions and the
vehicle; ``ablation_table()`` runs them and returns one row of metrics per case.
``stop_diagnosis()`` describes the sample at which a run stopped.  Pure computations (no I/O);
the findings are in ``docs/controller.md`` section 6.

Every case runs through ``auvtrack.simulation.simulate(..., plant="full")`` with the case's
``Actuators(fin_limit_rad=..., prop_floor=...)``; with ``reverse="unlimited"`` (``prop_floor=-inf``) it
is step-for-step the run without the option; both report the model
status of the RK4 stage that stopped the run (propeller domain vs non-finite).

Options of the controller-to-plant interface studied here (none is a default anywhere):

* ``command_fin_limit_deg``: the fin commands are saturated by the loop at this value.
  ``reproduce`` uses the controller's 30 deg, while the MSS actuator model clips its *state* at
  20 deg and integrates ``(command - clip(state)) / 0.1 s``: a 30 deg command winds the state up
  at 100 deg/s, and after a sign change the fin stays at the limit until the state has unwound.
  ``20`` (the plant's limit) removes that windup.
* ``reverse``: ``"unlimited"`` (``shaft_speed_from_thrust`` as is), ``"none"`` (shaft >= 0) or
  ``"domain"`` (reverse shaft speed limited so that prop = 0.012 n / u >= -0.9 x 2.983, i.e.
  Ct >= -0.81: inside the propeller model, see ``simulation.full``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..control import BacksteppingController, ParameterError, load_gains, perturb_vehicle
from ..errors import ConfigError
from ..models.kinematics import wrap_angle
from ..models.npsauv import STATUS_NONFINITE, STATUS_OK, STATUS_PROPELLER_DOMAIN, npsauv_params
from ..vehicles import CrossFlow, default_full_pair, load_environment, load_vehicle
from ..vehicles.coefficients import HYDRODYNAMIC_NAMES, PAPER_MODEL_COEFFICIENTS
from .reproduction import SECTION_IV_INITIAL_ERROR, section_iv_reference

__all__ = [
    "FullPlantCase",
    "ABLATION_CASES",
    "REVERSE_MODES",
    "DOMAIN_MARGIN",
    "plant_vehicle",
    "plant_environment",
    "controller_for",
    "prop_floor_for",
    "run_case",
    "case_metrics",
    "stop_diagnosis",
    "ablation_table",
    "max_net_thrust_N",
]

REVERSE_MODES = ("unlimited", "none", "domain")
DOMAIN_MARGIN = 0.9
"""``reverse="domain"``: prop >= -DOMAIN_MARGIN x 2.983 (Ct >= -0.81)."""

_MODEL_STATUS = {STATUS_OK: "ok", STATUS_PROPELLER_DOMAIN: "propeller_domain", STATUS_NONFINITE: "nonfinite"}


@dataclass(frozen=True)
class FullPlantCase:
    """One configuration of the Sec. IV run on the full plant.

    Defaults are exactly ``auvtrack reproduce --plant full`` (corrected variant): plant
    ``nps-auv-ii-mss`` with npsauv.m signs, its own MSS water (rho = 1025 kg/m^3: that is
    what ``run_section_iv`` gives the full plant, recorded as ``summary["environment"]["rho"]``), mass W/g,
    fins 20 deg / 0.1 s, shaft
    1500 rpm / 0.1 s; controller on the paper vehicle with +10 % errors; fin commands saturated at
    30 deg; reverse thrust as ``shaft_speed_from_thrust`` gives it.

    Attributes
    ----------
    name : str
    variant : {"printed", "corrected"}
    plant_variant : {"mss", "corrected"}
        npsauv.m signs, or the three sign corrections (docs/models.md).
    hydro : {"full", "paper"}
        ``"paper"``: the full model reduced to the terms of (6) (other coefficients 0, no
        cross-flow, the paper's rigid body), with ``plant_variant="corrected"`` this is model (6)
        plus the actuator models (tests/unit/test_paper_model.py).
    plant_density_kg_m3 : float
    mass_matched : bool
        Plant mass 5454.54 kg (the paper's) instead of W/g.
    plant_fin_limit_deg : float or None
        The plant's actuator limit (None: the vehicle's 20 deg).
    command_fin_limit_deg : float
        Saturation of the fin commands in the loop (30 = the paper's / reproduce's).
    shaft_limit_rpm : float or None
        None: the vehicle's 1500 rpm.
    actuator_time_constant_s : float or None
        Fin and shaft time constant (None: 0.1 s).
    reverse : {"unlimited", "none", "domain"}
    controller_from_mss : bool
        Controller parameters from the MSS vehicle and the plant's environment.
    parameter_error : float
        Controller's hydrodynamic-coefficient error (0.10 = +10 %).
    initial_error_scale : float
        Factor on the Sec. IV initial errors.
    """

    name: str
    variant: str = "corrected"
    plant_variant: str = "mss"
    hydro: str = "full"
    plant_density_kg_m3: float = 1025.0
    mass_matched: bool = False
    plant_fin_limit_deg: float | None = None
    command_fin_limit_deg: float = 30.0
    shaft_limit_rpm: float | None = None
    actuator_time_constant_s: float | None = None
    reverse: str = "unlimited"
    controller_from_mss: bool = False
    parameter_error: float = 0.10
    initial_error_scale: float = 1.0

    def __post_init__(self):
        if self.reverse not in REVERSE_MODES:
            raise ConfigError(f"reverse must be one of {REVERSE_MODES}, got {self.reverse!r}")
        if self.hydro not in ("full", "paper"):
            raise ConfigError(f"hydro must be 'full' or 'paper', got {self.hydro!r}")


_C = FullPlantCase
_FAST = 0.02  # s: fin and shaft lags 5 x shorter (shorter ones make the RK4 stages at dt = 0.01 s overshoot)
_MODEL_FREE: dict[str, Any] = dict(
    plant_variant="corrected",
    mass_matched=True,
    actuator_time_constant_s=_FAST,
    controller_from_mss=True,
    parameter_error=0.0,
    plant_density_kg_m3=1000.0,
)
_OPTION: dict[str, Any] = dict(command_fin_limit_deg=20.0, reverse="domain")
_PAPER_PLANT: dict[str, Any] = dict(
    hydro="paper",
    plant_variant="corrected",
    actuator_time_constant_s=_FAST,
    plant_density_kg_m3=1000.0,
    plant_fin_limit_deg=30.0,
    reverse="domain",
)

ABLATION_CASES: tuple[FullPlantCase, ...] = (
    _C("baseline (reproduce --plant full)"),
    # model differences, one at a time
    _C("plant signs corrected", plant_variant="corrected"),
    _C("plant mass 5454.54 kg", mass_matched=True),
    _C("plant rho 1000 (paper water)", plant_density_kg_m3=1000.0),
    _C("controller from MSS vehicle", controller_from_mss=True),
    _C("controller parameters exact", parameter_error=0.0),
    _C("actuator lags 0.02 s", actuator_time_constant_s=_FAST),
    _C("all model differences removed", **_MODEL_FREE),
    # actuator limits and the controller-plant interface, one at a time
    _C("plant fins 30 deg", plant_fin_limit_deg=30.0),
    _C("fin commands at 20 deg", command_fin_limit_deg=20.0),
    _C("shaft 1e5 rpm", shaft_limit_rpm=1e5),
    _C("no reverse thrust", reverse="none"),
    _C("reverse thrust in propeller domain", reverse="domain"),
    # combinations
    _C("fins 20 cmd + no reverse", command_fin_limit_deg=20.0, reverse="none"),
    _C("fins 20 cmd + domain (option)", **_OPTION),
    _C("option + all model differences removed", **_OPTION, **_MODEL_FREE),
    _C("option + shaft 1800 rpm", **_OPTION, shaft_limit_rpm=1800.0),
    _C("option + shaft 2000 rpm", **_OPTION, shaft_limit_rpm=2000.0),
    _C("option + shaft 3000 rpm", **_OPTION, shaft_limit_rpm=3000.0),
    _C("option + shaft 1e5 rpm", **_OPTION, shaft_limit_rpm=1e5),
    _C("plant fins 30 + shaft 1e5 + no reverse", plant_fin_limit_deg=30.0, shaft_limit_rpm=1e5, reverse="none"),
    _C("fins 20 cmd + shaft 1e5 + no reverse", command_fin_limit_deg=20.0, shaft_limit_rpm=1e5, reverse="none"),
    _C("option, initial errors x 0.5", **_OPTION, initial_error_scale=0.5),
    _C("option, initial errors x 0.6", **_OPTION, initial_error_scale=0.6),
    _C("model (6) + shaft 1500 rpm", **_PAPER_PLANT),
    _C("model (6) + shaft 1e7 rpm", **_PAPER_PLANT, shaft_limit_rpm=1e7),
    _C("printed: baseline", variant="printed"),
    _C("printed: option + shaft 1e5 rpm", variant="printed", **_OPTION, shaft_limit_rpm=1e5),
)
"""The cases of the table in docs/controller.md section 6 (corrected variant unless named)."""


def plant_vehicle(case: FullPlantCase):
    """The full-plant vehicle of ``case`` (``vehicles.default_full_pair()``: nps-auv-ii-mss, with the case's
    changes; the model (6) of ``hydro="paper"`` and ``mass_matched`` is the pair's design model)."""
    full, design = default_full_pair()
    veh = load_vehicle(full)
    act, prop, rb = veh.actuators, veh.propulsion, veh.rigid_body
    if prop is None or veh.crossflow is None:
        raise ConfigError(f"vehicle '{veh.name}' has no [propulsion] or [crossflow] table; the full plant needs both")
    if case.hydro == "paper":
        paper = load_vehicle(design)
        hydro = {n: 0.0 for n in HYDRODYNAMIC_NAMES}
        hydro.update({n: paper.hydro[n] for n in PAPER_MODEL_COEFFICIENTS})
        cf = veh.crossflow
        assert cf is not None  # checked above
        veh = dataclasses.replace(
            veh,
            hydro=hydro,
            crossflow=CrossFlow(Cdy=0.0, Cdz=0.0, height_m=cf.height_m, breadth_m=cf.breadth_m, n_strips=cf.n_strips),
        )
        rb = paper.rigid_body
    if case.mass_matched:
        rb = dataclasses.replace(rb, mass_kg=load_vehicle(design).rigid_body.mass_kg)
    if case.plant_fin_limit_deg is not None:
        act = dataclasses.replace(act, fin_limit_rad=math.radians(case.plant_fin_limit_deg))
    if case.actuator_time_constant_s is not None:
        act = dataclasses.replace(act, fin_time_constant_s=case.actuator_time_constant_s)
        prop = dataclasses.replace(prop, time_constant_s=case.actuator_time_constant_s)
    if case.shaft_limit_rpm is not None:
        prop = dataclasses.replace(prop, max_speed_rpm=case.shaft_limit_rpm)
    return dataclasses.replace(veh, rigid_body=rb, actuators=act, propulsion=prop)


def plant_environment(case: FullPlantCase):
    """The plant's water (the paper environment with the case's density)."""
    return dataclasses.replace(load_environment("paper"), density_kg_m3=case.plant_density_kg_m3)


def controller_for(case: FullPlantCase) -> BacksteppingController:
    """The controller (designed on model (6)) of ``case``."""
    full, design = default_full_pair()
    if case.controller_from_mss:
        veh, env = load_vehicle(full), plant_environment(case)
    else:
        veh, env = load_vehicle(design), load_environment("paper")
    err = ParameterError(hydro_fraction=case.parameter_error)
    return BacksteppingController(
        vehicle=perturb_vehicle(veh, err), environment=env, gains=load_gains(), variant=case.variant
    )


def prop_floor_for(case: FullPlantCase, params) -> float:
    """``Actuators.prop_floor`` of the case's run for ``case.reverse``."""
    from ..simulation.full import domain_prop_floor

    if case.reverse == "domain":
        return domain_prop_floor(params, DOMAIN_MARGIN)
    return 0.0 if case.reverse == "none" else -math.inf


def run_case(case: FullPlantCase, reference=None, *, duration: float = 300.0, dt: float = 0.01, backend: str = "numba"):
    """Simulate ``case`` (default reference: the paper-mode Sec. IV helix); returns the SimulationResult.

    The closed loop of the full plant with the case's fin limit (default: the *plant vehicle's*, 20 deg
    for ``nps-auv-ii-mss``) and shaft floor, the vehicle's fin rate limit, the default run-status
    limits, and ``raise_on_failure=False`` (the status says how the run ended); the metadata records
    ``prop_floor`` and ``shaft_limit_rpm``."""
    from ..simulation import Actuators, Output, Plant, simulate

    ref = reference if reference is not None else section_iv_reference("paper", duration=duration, dt=dt)
    veh, env = plant_vehicle(case), plant_environment(case)
    P = npsauv_params(veh, env, variant=case.plant_variant)
    x0 = np.asarray(ref.state[0], dtype=float) + case.initial_error_scale * SECTION_IV_INITIAL_ERROR
    return simulate(
        x0,
        duration=duration,
        dt=dt,
        plant=Plant(name="full", variant=case.plant_variant),
        vehicle=veh,
        environment=env,
        controller=controller_for(case),
        reference=ref,
        actuators=Actuators(fin_limit_rad=math.radians(case.command_fin_limit_deg), prop_floor=prop_floor_for(case, P)),
        output=Output(raise_on_failure=False),
        backend=backend,
    )


def max_net_thrust_N(params) -> float:
    """Largest net propeller force of the full plant's quasi-steady model, r2 Cd0 (0.012 n_max)^2 [N]
    (the T of model (6) at full shaft speed; independent of u)."""
    n = params.n_max_rpm * 2.0 * math.pi / 60.0
    return float(params.r2 * params.Cd0 * (params.k_adv * n) ** 2)


def case_metrics(case: FullPlantCase, result) -> dict:
    """One table row: status, stop cause, time, position errors, saturation, actuator extremes."""
    X = np.asarray(result.x)
    R = np.asarray(result.reference)
    Uc = np.asarray(result.u_cmd)
    e = np.linalg.norm(X[:, 6:9] - R[:, 6:9], axis=1)
    eul = np.degrees(np.abs(wrap_angle(X[-1, 9:12] - R[-1, 9:12])))
    lim = math.radians(case.command_fin_limit_deg)
    ok = np.all(np.isfinite(Uc), axis=1)
    plant_fin = (
        case.plant_fin_limit_deg
        if case.plant_fin_limit_deg is not None
        else math.degrees(plant_vehicle(case).actuators.fin_limit_rad)
    )
    return dict(
        case=case.name,
        variant=case.variant,
        status=result.status.value,
        stop_cause=_MODEL_STATUS.get(int(result.stats.get("model_status", 0)), "?")
        if result.status.value == "nonfinite"
        else result.status.value,
        t_end_s=float(result.t[-1]),
        max_position_error_m=float(e.max()),
        final_position_error_m=float(e[-1]),
        final_euler_error_deg=[float(v) for v in eul],
        rudder_saturated_fraction=float(np.mean(np.abs(Uc[ok, 1]) > lim)),
        stern_saturated_fraction=float(np.mean(np.abs(Uc[ok, 2]) > lim)),
        max_fin_state_deg=float(np.degrees(np.abs(X[:, 12:16]).max())),
        plant_fin_limit_deg=float(plant_fin),
        shaft_min_rpm=float(X[:, 16].min()),
        shaft_max_rpm=float(X[:, 16].max()),
        min_surge_m_s=float(X[:, 0].min()),
        max_abs_thrust_command_N=float(np.abs(Uc[ok, 0]).max()),
    )


def stop_diagnosis(case: FullPlantCase, result) -> dict:
    """The last stored sample of a run and how long the shaft had been reversed.

    ``prop`` = 0.012 n / u and ``Ct`` = 0.008 L^2 |prop| prop / 2 at that sample (Ct < -1 is outside
    the propeller model); ``shaft_reversed_since_s`` is the start of the last interval with n < 0.
    """
    P = npsauv_params(plant_vehicle(case), plant_environment(case), variant=case.plant_variant)
    X = np.asarray(result.x)
    t = np.asarray(result.t)
    Uc = np.asarray(result.u_cmd)
    x = X[-1]
    n = x[16] * 2.0 * math.pi / 60.0
    prop = P.k_adv * n / x[0]
    k = len(X) - 1
    while k > 0 and X[k - 1, 16] < 0.0:
        k -= 1
    rev = float(t[k]) if x[16] < 0.0 else math.nan
    return dict(
        t_s=float(t[-1]),
        status=result.status.value,
        model_status=_MODEL_STATUS.get(int(result.stats.get("model_status", 0)), "?"),
        failed_stage=int(result.stats.get("failed_stage", 0)),
        u_m_s=float(x[0]),
        shaft_rpm=float(x[16]),
        shaft_limit_rpm=float(P.n_max_rpm),
        prop=float(prop),
        Ct=float(P.k_thrust * P.L**2 * abs(prop) * prop / 2.0),
        prop_domain_limit=float(math.sqrt(2.0 / (P.k_thrust * P.L**2))),
        u_at_which_full_reverse_leaves_domain_m_s=float(
            P.k_adv * P.n_max_rpm * 2.0 * math.pi / 60.0 / math.sqrt(2.0 / (P.k_thrust * P.L**2))
        ),
        shaft_reversed_since_s=rev,
        thrust_command_N=float(Uc[-1, 0]) if np.isfinite(Uc[-1, 0]) else math.nan,
        fin_states_deg=[float(v) for v in np.degrees(x[12:16])],
        plant_fin_limit_deg=math.degrees(P.fin_max),
        max_net_thrust_N=max_net_thrust_N(P),
    )


def ablation_table(cases=ABLATION_CASES, reference=None, *, duration: float = 300.0, dt: float = 0.01) -> list[dict]:
    """Run every case on the same reference; one ``case_metrics()`` row per case, in order."""
    ref = reference if reference is not None else section_iv_reference("paper", duration=duration, dt=dt)
    return [case_metrics(c, run_case(c, ref, duration=duration, dt=dt)) for c in cases]
