"""The actuator-aware tracking law ``constrained``: gains by rule, parameter records, controller.

The equations are in :mod:`auvtrack.control.constrained_kernel` (single source, compiled by the
full-plant loop ``simulation/_kernels/loop_constrained.py``); this module turns vehicles and the
gains file ``control/data/constrained_gains.toml`` into the NamedTuple records the kernel reads,
always by field name.  Design and results: docs/controller.md section 10.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from ..config import TableReader, read_toml
from ..errors import ConfigError
from ..models.npsauv_params import npsauv_params
from ..models.paper import PaperParams, paper_params, rudder_from_moment
from ..vehicles import Environment, Vehicle, default_full_pair, load_environment, load_vehicle
from .constrained_kernel import ConstrainedGains, ConstrainedState, Propeller, initial_state

__all__ = [
    "ConstrainedRule",
    "load_constrained_rule",
    "design_model",
    "propeller_record",
    "gains_from_rule",
    "ConstrainedController",
    "PlantAllocation",
    "register_plant_setup",
    "plant_setup",
    "ABLATION_STAGES",
    "steady_turn_rate_per_speed",
]

_SWITCHES = (
    "use_filter_limits",
    "use_compensation",
    "use_integral",
    "use_los",
    "use_sway_position",
    "use_crab",
    "use_los_rate",
    "use_turn_limit",
    "use_turn_feedback",
    "use_heading_compensation",
    "use_ilos",
)


def _stage(*on: float) -> dict[str, float]:
    return dict(zip(_SWITCHES, on, strict=True))


ABLATION_STAGES = {
    "allocation": _stage(0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    "allocation+filter": _stage(1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    "full": _stage(1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    "crab": _stage(1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    "los": _stage(1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    "los-yz": _stage(1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    "los+ff": _stage(1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
    "los+ff+turn": _stage(1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0),
    "los+ff+turnfb": _stage(1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0),
    "los+ff+ilos": _stage(1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
}
"""Ingredients switched on (docs/controller.md sections 10.4, 10.6): propeller/fin allocation only (linear
command filters as differentiators); plus magnitude/rate-limited command filters with compensating signals;
plus body-frame integral action (``full``, the session-3 default); ``crab``: ``full`` with the NED crab-angle
integrator in the heading reference but no LOS term; ``los``: line-of-sight attitude references with the NED
crab integrator; ``los-yz``: ``los`` with the y, z position errors only in the LOS references (not in
alpha_v, alpha_w); ``los+ff``: ``los`` with the LOS references' rates fed forward (the default, named in
``constrained_gains.toml`` in session 4); ``los+ff+turn``: ``los+ff`` with the yaw-rate command bounded by the
rudder's steady turn rate (``constrained_kernel.turn_rate_limit``; section 10.7); ``los+ff+turnfb``: the same
limits on the feedback part only (the reference's yaw rate kept), with the heading compensating signal
(``constrained_turn``; section 10.8); ``los+ff+ilos``: ``los+ff`` with the NED crab integrator fed the
integral-LOS input b_y Delta^2 / (b_y^2 + Delta^2) instead of b_y (``constrained_turn.crab_input``; section 10.9)."""

_PAPER_KEYS = ("c_zu3", "c_zq3", "c_zr3", "c_p", "c_q", "c_r")
_LIMIT_KEYS = (
    "surge_min_m_s",
    "surge_max_fraction",
    "thrust_margin",
    "rate_max_deg_s",
    "fin_rate_fraction",
    "shaft_rate_fraction",
    "propeller_domain_margin",
    "min_surge_m_s",
    "pitch_margin_deg",
)


@dataclass(frozen=True, slots=True, kw_only=True)
class ConstrainedRule:
    """The gains file: separation factor N, integrator bound, kept paper gains and limits."""

    separation: float
    integral_velocity_limit_m_s: float
    paper: dict[str, float]
    limits: dict[str, float]
    stage: str = "full"

    def __post_init__(self) -> None:
        if self.stage not in ABLATION_STAGES:
            raise ConfigError(f"unknown stage {self.stage!r}; choose one of {', '.join(ABLATION_STAGES)}")
        if not (math.isfinite(self.separation) and self.separation > 1.0):
            raise ConfigError(f"separation must be > 1 (each loop slower than the one inside), got {self.separation!r}")
        m = self.limits["propeller_domain_margin"]
        if not 0.0 < m < 1.0:
            raise ConfigError(f"propeller_domain_margin must be in (0, 1), got {m!r}")
        for k in ("surge_max_fraction", "thrust_margin", "fin_rate_fraction", "shaft_rate_fraction"):
            if not 0.0 < self.limits[k] <= 1.0:
                raise ConfigError(f"{k} must be in (0, 1], got {self.limits[k]!r}")


def load_constrained_rule(path: str | Path | None = None) -> ConstrainedRule:
    """Read ``constrained_gains.toml`` (default: the shipped file); unknown keys are rejected."""
    if path is None:
        ref = resources.files("auvtrack.control.data").joinpath("constrained_gains.toml")
        with resources.as_file(ref) as p:
            data, where = read_toml(p), "constrained_gains.toml"
    else:
        data, where = read_toml(path), str(path)
    top = TableReader(data, where)
    tr = top.table("rule")
    sep = tr.float("separation", positive=True)
    ivl = tr.float("integral_velocity_limit_m_s", positive=True, unit="m/s")
    stage = tr.str("stage", choices=tuple(ABLATION_STAGES))
    tr.str("source", "")
    tr.finish()
    tp = top.table("paper")
    paper = {k: tp.float(k, positive=True) for k in _PAPER_KEYS}
    tp.str("source", "")
    tp.finish()
    tl = top.table("limits")
    limits = {k: tl.float(k, positive=True) for k in _LIMIT_KEYS}
    tl.str("source", "")
    tl.finish()
    top.finish()
    return ConstrainedRule(separation=sep, integral_velocity_limit_m_s=ivl, paper=paper, limits=limits, stage=stage)


def design_model(vehicle: Vehicle, environment: Environment) -> PaperParams:
    """The controller's model (6): its named dimensional coefficients (:func:`auvtrack.models.paper.paper_params`)."""
    return paper_params(vehicle, environment)


def propeller_record(plant_vehicle: Vehicle, plant_environment: Environment, rule: ConstrainedRule) -> Propeller:
    """The plant's propeller and actuator ranges (``npsauv_params`` by name) with the rule's rates."""
    v = npsauv_params(plant_vehicle, plant_environment)._asdict()
    lim = rule.limits
    domain = math.sqrt(2.0 / (v["k_thrust"] * v["L"] ** 2))  # |prop| where Ct = -1
    return Propeller(
        r2=v["r2"],
        Cd0=v["Cd0"],
        k_adv=v["k_adv"],
        n_max_rpm=v["n_max_rpm"],
        prop_floor=-lim["propeller_domain_margin"] * domain,
        shaft_rate_rpm_s=lim["shaft_rate_fraction"] * v["n_max_rpm"] / v["T_prop"],
        fin_max_rad=v["fin_max"],
        fin_rate_rad_s=lim["fin_rate_fraction"] * v["fin_max"] / v["T_fin"],
    )


def gains_from_rule(
    rule: ConstrainedRule,
    servo_time_constant_s: float,
    top_speed_m_s: float,
    *,
    turn_rate_per_speed: float = 0.0,
    **switches: float,
) -> ConstrainedGains:
    """Gains by bandwidth separation (docs/controller.md section 10): w_s = 1 / T, N = separation;
    ``turn_rate_per_speed``: :func:`steady_turn_rate_per_speed` of the controller's model and rudder range (the
    nested limits of stage ``los+ff+turn``; 0: none)."""
    if not servo_time_constant_s > 0.0:
        raise ConfigError(f"the actuator time constant must be > 0 s, got {servo_time_constant_s!r}")
    w_s = 1.0 / servo_time_constant_s
    N = rule.separation
    c = w_s / N
    k = w_s / N**3
    ki = k * k / 4.0
    lim = rule.limits
    values = dict(
        k_x=k,
        k_yz=k,
        ki_x=ki,
        ki_yz=ki,
        sigma_max=rule.integral_velocity_limit_m_s / ki,
        k23=w_s / N**2,
        c_zu1=c,
        c_zq1=c,
        c_zr1=c,
        **rule.paper,
        w_u=w_s,
        w_qr=w_s,
        u_min=lim["surge_min_m_s"],
        u_max=lim["surge_max_fraction"] * top_speed_m_s,
        thrust_margin=lim["thrust_margin"],
        qr_max=math.radians(lim["rate_max_deg_s"]),
        att_max=math.radians(20.0),
        min_surge=lim["min_surge_m_s"],
        cos_theta_min=math.cos(math.radians(90.0 - lim["pitch_margin_deg"])),
        turn_rate_per_speed=float(turn_rate_per_speed),
        **ABLATION_STAGES["full"],
    )
    unknown = set(switches) - set(ABLATION_STAGES["full"])  # every stage has the same switch names
    if unknown:
        raise ConfigError(f"unknown switches {sorted(unknown)}; allowed: {sorted(ABLATION_STAGES['full'])}")
    values.update(switches)
    return ConstrainedGains(**values)


def steady_turn_rate_per_speed(model: PaperParams, fin_max_rad: float) -> float:
    """|r_ss| / u [rad/s per m/s]: the steady turn rate of the full rudder in the controller's model (6) per unit
    surge, from the linear sway and yaw balances of (6b), (6f) at constant v, r (coupling and roll terms dropped):
    0 = r2_Yv u v + (r3_Yr - m) u r and 0 = r3_Nv u v + r4_Nr u r + r3_Ndr u^2 delta_r, so
    r_ss = -r3_Ndr u delta_r / (r4_Nr - r3_Nv (r3_Yr - m) / r2_Yv)."""
    den = model.r4_Nr - model.r3_Nv * (model.r3_Yr - model.m) / model.r2_Yv
    if not (math.isfinite(den) and den != 0.0):
        raise ConfigError("the controller's model has no steady turn (r4_Nr - r3_Nv (r3_Yr - m) / r2_Yv = 0)")
    rudder_moment_per_rad = 1.0 / float(rudder_from_moment(model, 1.0, 1.0))  # u^2 r3_Ndr at u = 1 m/s: (6f)
    return abs(rudder_moment_per_rad * fin_max_rad / den)


@dataclass(frozen=True, slots=True, kw_only=True)
class PlantAllocation:
    """What the law takes from a plant family: the propeller record its allocator reads (the record's
    field names pick the allocator, ``control.propeller_allocation``), the actuator time constant of
    the gain rule, the top speed of the surge command's range, and the shaft command at the start."""

    propeller: Any
    time_constant_s: float
    top_speed_m_s: float
    fin_max_rad: float
    initial_shaft_rpm: Callable[[np.ndarray], float]


PlantSetup = Callable[..., PlantAllocation]
"""``setup(model, plant_vehicle, plant_environment, rule, time_constant_s) -> PlantAllocation``."""

_PLANT_SETUPS: dict[str, PlantSetup] = {}
_SETUP_MODULES = {"fossen-matrix": "auvtrack.control.constrained_remus"}
"""Families whose setup lives in another module (imported on first use: no import cycle)."""


def register_plant_setup(family: str, setup: PlantSetup) -> None:
    """Register the allocation setup of a plant model family (``plant_vehicle.family``)."""
    _PLANT_SETUPS[family] = setup


def plant_setup(family: str) -> PlantSetup:
    """The registered setup of ``family`` (importing its module on first use)."""
    if family not in _PLANT_SETUPS and family in _SETUP_MODULES:
        importlib.import_module(_SETUP_MODULES[family])
    if family not in _PLANT_SETUPS:
        raise ConfigError(
            f"the law constrained has no allocation for plant family {family!r}; known: {sorted(_PLANT_SETUPS)}"
        )
    return _PLANT_SETUPS[family]


def _npsauv_setup(
    model: PaperParams,
    plant_vehicle: Vehicle,
    plant_environment: Environment | None,
    rule: ConstrainedRule,
    time_constant_s: float | None,
) -> PlantAllocation:
    """The NPS AUV II (``models.npsauv``): its propeller, its fin servo's time constant; top speed
    where T(n_max) equals the hull drag r2 Cd0 u^2, i.e. k_adv n_max; start at the shaft state x[16]."""
    penv = plant_environment or load_environment(plant_vehicle.default_environment)
    pr = propeller_record(plant_vehicle, penv, rule)
    tc = plant_vehicle.actuators.fin_time_constant_s if time_constant_s is None else time_constant_s
    return PlantAllocation(
        propeller=pr,
        time_constant_s=tc,
        top_speed_m_s=pr.k_adv * pr.n_max_rpm * 2.0 * math.pi / 60.0,
        fin_max_rad=pr.fin_max_rad,
        initial_shaft_rpm=lambda x: float(x[16]),
    )


register_plant_setup("npsauv", _npsauv_setup)


@dataclass(frozen=True, slots=True, kw_only=True)
class ConstrainedController:
    """The constrained law bound to its model, the plant's actuators and its gains; one class for every
    plant family, the allocation picked by ``plant_vehicle.family`` (:func:`register_plant_setup`).

    Parameters
    ----------
    vehicle, environment : the controller's own model (6) (e.g. ``perturb_vehicle``: +10 %).
    plant_vehicle, plant_environment : the vehicle whose propeller and actuator ranges the law
        allocates to (default ``vehicles.default_full_pair()``: nps-auv-ii-mss and its environment;
        the *current* of that environment is not used); a ``fossen-matrix`` vehicle (REMUS 100) allocates through
        ``control.remus_allocation``.
    stage : key of :data:`ABLATION_STAGES` (default ``None``: the rule file's ``[rule] stage``).
    time_constant_s : actuator time constant of the gain rule (default: the plant family's own).
    """

    vehicle: Vehicle = field(default_factory=lambda: load_vehicle(default_full_pair()[1]))
    environment: Environment = field(default_factory=lambda: load_environment("paper"))
    plant_vehicle: Any = field(default_factory=lambda: load_vehicle(default_full_pair()[0]))
    plant_environment: Environment | None = None
    rule: ConstrainedRule = field(default_factory=load_constrained_rule)
    stage: str | None = None
    time_constant_s: float | None = None
    model: PaperParams = field(init=False, repr=False)
    propeller: Any = field(init=False, repr=False)
    gains: ConstrainedGains = field(init=False, repr=False)
    allocation: PlantAllocation = field(init=False, repr=False)

    loop_kind: ClassVar[str] = "constrained"
    """Closed-loop kind of ``simulation.plants``: the law returns the plant's five actuator commands itself."""

    def __post_init__(self) -> None:
        if self.stage is None:
            object.__setattr__(self, "stage", self.rule.stage)
        if self.stage not in ABLATION_STAGES:
            raise ConfigError(f"unknown stage {self.stage!r}; choose one of {', '.join(ABLATION_STAGES)}")
        model = design_model(self.vehicle, self.environment)
        setup = plant_setup(str(getattr(self.plant_vehicle, "family", "")))
        alloc = setup(model, self.plant_vehicle, self.plant_environment, self.rule, self.time_constant_s)
        object.__setattr__(self, "model", model)
        object.__setattr__(self, "allocation", alloc)
        object.__setattr__(self, "propeller", alloc.propeller)
        stage = ABLATION_STAGES[str(self.stage)]
        gains = gains_from_rule(
            self.rule,
            alloc.time_constant_s,
            alloc.top_speed_m_s,
            turn_rate_per_speed=steady_turn_rate_per_speed(model, alloc.fin_max_rad),
            **stage,
        )
        object.__setattr__(self, "gains", gains)

    @property
    def fin_limit_rad(self) -> float:
        return self.allocation.fin_max_rad

    def initial_state(self, x: np.ndarray) -> ConstrainedState:
        """Controller state at the start: filters at the measured u, q, r; last shaft command from the
        plant family (NPS: the shaft state; REMUS: the shaft speed balancing the model's drag)."""
        return initial_state(float(x[0]), float(x[4]), float(x[5]), self.allocation.initial_shaft_rpm(x))
