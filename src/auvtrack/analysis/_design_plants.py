"""Plant adapters for the design-model fit (``analysis.design_model``): one per model family.

Each adapter evaluates its plant at sampled states and actuator settings and returns the body
accelerations nu_dot together with the design model's surge input T (the net propulsion force of
(6a)).  Actuators are held at their commands (actuator states equal to the commands, so the
first-order actuator lags of the NPS MSS plant are at rest) and the current is zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from ..errors import ConfigError
from ..models.fossen import gravity_wgs84
from ..models.npsauv import npsauv_mass_matrix, npsauv_params, npsauv_rhs_kernel
from ..models.paper import paper_params, paper_rhs
from ..models.remus100 import remus100_mass_matrices, remus100_params, remus100_propeller, remus100_rhs_batch
from ..vehicles import Environment, Vehicle, load_environment, vehicle_family_of

__all__ = ["ADAPTERS", "DesignRigidBody", "PlantAdapter", "plant_adapter", "vehicle_family"]


@dataclass(frozen=True, slots=True)
class DesignRigidBody:
    """The rigid-body data model (6) keeps: mass, principal inertia, weight = buoyancy, CG and CB [SI]."""

    length_m: float
    mass_kg: float
    Ix: float
    Iy: float
    Iz: float
    weight_N: float
    r_g_m: tuple[float, float, float]
    r_b_m: tuple[float, float, float]

    @property
    def zB_B(self) -> float:
        """z_CB B [N m], the restoring factor of (6d), (6e)."""
        return (self.r_b_m[2] - self.r_g_m[2]) * self.weight_N


class PlantAdapter(Protocol):
    """What the fit needs from a plant."""

    family: str
    name: str
    rigid_body: DesignRigidBody
    environment: Environment
    fin_limit_rad: float
    shaft_limit: float
    has_bow_planes: bool
    has_variants: bool
    thrust_note: str
    source: str

    mass_matrix: np.ndarray

    def evaluate(self, x: np.ndarray, fins: np.ndarray, shaft: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(nu_dot (N, 6), T (N,)) at states x (N, 12), fins (N, 3) [dr, ds, db] [rad], shaft (N,).

        ``mass_matrix`` (6, 6) is the plant's M: its generalized force is M nu_dot (zero current).
        """
        ...


def vehicle_family(vehicle: Any) -> str:
    """The model family of a loaded vehicle object (``auvtrack.vehicles.vehicle_family_of``)."""
    try:
        return vehicle_family_of(vehicle)
    except ConfigError:
        raise ConfigError(f"cannot tell the model family of {vehicle!r}; load it with auvtrack.vehicles") from None


def _rigid_body(vehicle: Vehicle) -> DesignRigidBody:
    """The model-(6) rigid body of a ``Vehicle`` (paper6 or npsauv): products of inertia dropped."""
    rb = vehicle.rigid_body
    r_g = (float(rb.r_g_m[0]), float(rb.r_g_m[1]), float(rb.r_g_m[2]))
    r_b = (float(rb.r_b_m[0]), float(rb.r_b_m[1]), float(rb.r_b_m[2]))
    return DesignRigidBody(rb.length_m, rb.mass_kg, rb.Ix_kg_m2, rb.Iy_kg_m2, rb.Iz_kg_m2, rb.weight_N, r_g, r_b)


def _states(x: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64)


class _Paper6:
    family = "paper6"
    has_bow_planes = True
    has_variants = False
    thrust_note = "T is the model's own input"

    def __init__(self, vehicle: Vehicle, environment: Environment | None, variant: str = "mss") -> None:
        environment = environment or load_environment(vehicle.default_environment)
        self.name = vehicle.name
        self.source = vehicle.source
        self.environment = environment
        self.params = paper_params(vehicle, environment)
        self.rigid_body = _rigid_body(vehicle)
        P = self.params
        self.mass_matrix = np.diag(
            [
                P.m - P.r3_Xudot,
                P.m - P.r3_Yvdot,
                P.m - P.r3_Zwdot,
                P.Ix - P.r5_Kpdot,
                P.Iy - P.r5_Mqdot,
                P.Iz - P.r5_Nrdot,
            ]
        )
        self.fin_limit_rad = vehicle.actuators.fin_limit_rad
        self.shaft_limit = math.inf  # the input is the force T itself

    def self_propelled(self, u: np.ndarray) -> np.ndarray:
        """T balancing the surge drag in straight flight, -r2 Xuu u^2 [N]."""
        return np.asarray(-self.params.r2_Xuu * u * u)

    def evaluate(self, x: np.ndarray, fins: np.ndarray, shaft: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nudot = np.empty((len(x), 6))
        for k in range(len(x)):
            tau = np.array([shaft[k], fins[k, 0], fins[k, 1], fins[k, 2]])
            nudot[k] = paper_rhs(0.0, x[k], tau, self.params)[:6]
        return nudot, np.asarray(shaft, dtype=float).copy()


class _NpsAuv:
    family = "npsauv"
    has_bow_planes = True
    has_variants = True  # plant variants "mss" (npsauv.m signs) and "corrected"
    thrust_note = (
        "T = r2 Cd0 u^2 |prop| prop, prop = 0.012 n / u (npsauv.m propeller; shaft_rpm_from_thrust inverts it)"
    )

    def __init__(self, vehicle: Vehicle, environment: Environment | None, variant: str = "mss") -> None:
        environment = environment or load_environment(vehicle.default_environment)
        rb = vehicle.rigid_body
        if abs(rb.weight_N - rb.buoyancy_N) > 1e-9 * rb.weight_N:
            raise ConfigError(f"{vehicle.name}: model (6) needs W = B; got W = {rb.weight_N}, B = {rb.buoyancy_N}")
        self.name = vehicle.name
        self.source = vehicle.source
        self.environment = environment
        self.params = npsauv_params(vehicle, environment, variant=variant)
        self.mass_matrix = npsauv_mass_matrix(vehicle, environment)
        self.rigid_body = _rigid_body(vehicle)
        self.fin_limit_rad = self.params.fin_max
        self.shaft_limit = self.params.n_max_rpm

    def thrust(self, u: np.ndarray, n_rpm: np.ndarray) -> np.ndarray:
        """T = r2 Cd0 u^2 |prop| prop, prop = k n / (u + 1e-10): the inverse of ``shaft_rpm_from_thrust``."""
        P = self.params
        prop = P.k_adv * (n_rpm * 2.0 * math.pi / 60.0) / (u + 1e-10)
        return np.asarray(P.r2 * P.Cd0 * u * u * np.abs(prop) * prop)

    def self_propelled(self, u: np.ndarray) -> np.ndarray:
        """Shaft speed with prop = 1 (propeller force equal to the hull drag Cd0), n = u / k [rpm]."""
        return np.asarray((u + 1e-10) / self.params.k_adv * 60.0 / (2.0 * math.pi))

    def evaluate(self, x: np.ndarray, fins: np.ndarray, shaft: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nudot = np.empty((len(x), 6))
        out = np.empty(17)
        for k in range(len(x)):
            a = np.array([fins[k, 0], fins[k, 1], fins[k, 2], fins[k, 2], shaft[k]])
            x17 = np.concatenate((x[k], a))
            status = npsauv_rhs_kernel(x17, a, self.params, out)
            if status != 0:
                raise ConfigError(f"{self.name}: the full plant is undefined at sample {k} (status {status})")
            nudot[k] = out[:6]
        return nudot, self.thrust(x[:, 0], shaft)


class _FossenMatrix:
    family = "fossen-matrix"
    has_bow_planes = False
    has_variants = False
    thrust_note = "T = (1 - t) X_prop(n, U) (remus100.m propeller after thrust deduction)"

    def __init__(self, vehicle: Any, environment: Environment | None = None, variant: str = "mss") -> None:
        """``environment``, ``variant``: unused (the vehicle file holds its water; no variants)."""
        self.name = vehicle.name
        self.source = vehicle.source
        self.params = remus100_params(vehicle)
        P = self.params
        MRB, MA = remus100_mass_matrices(P)
        self.mass_matrix = MRB + MA
        g = gravity_wgs84(P.latitude_rad)
        m = float(MRB[0, 0])
        self.environment = Environment(
            density_kg_m3=P.rho, gravity_m_s2=g, name="remus100", source=f"{vehicle.name}: rho and g(latitude)"
        )
        self.rigid_body = DesignRigidBody(
            P.length,
            m,
            float(MRB[3, 3]),
            float(MRB[4, 4]),
            float(MRB[5, 5]),
            m * g,
            (P.x_g, P.y_g, P.z_g),
            (P.x_b, P.y_b, P.z_b),
        )
        self.fin_limit_rad = P.max_fin_rad
        self.shaft_limit = P.max_rpm

    def shaft_thrust(self, n_rpm: np.ndarray, U: np.ndarray) -> np.ndarray:
        """X_prop(n, U) [N] per sample: the propeller's thrust before thrust deduction (NaN where n is not finite)."""
        p = self.params
        return np.array([remus100_propeller(n / 60.0, s, p)[0] if np.isfinite(n) else np.nan for n, s in zip(n_rpm, U)])

    def thrust(self, U: np.ndarray, n_rpm: np.ndarray) -> np.ndarray:
        """T = (1 - t) X_prop(n, U): the propeller's surge force after thrust deduction [N]."""
        t = self.params.thrust_deduction
        return np.array([(1.0 - t) * remus100_propeller(n / 60.0, s, self.params)[0] for n, s in zip(n_rpm, U)])

    def self_propelled(self, u: np.ndarray) -> np.ndarray:
        """Shaft speed [rpm] with zero surge acceleration in straight, level flight (bisection)."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        lo = np.zeros_like(u)
        hi = np.full_like(u, self.shaft_limit)
        x = np.zeros((len(u), 12))
        x[:, 0] = u
        zeros = np.zeros((len(u), 3))
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            udot = self.evaluate(x, zeros, mid)[0][:, 0]
            lo = np.where(udot < 0.0, mid, lo)
            hi = np.where(udot < 0.0, hi, mid)
        return 0.5 * (lo + hi)

    def evaluate(self, x: np.ndarray, fins: np.ndarray, shaft: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = len(x)
        ui = np.ascontiguousarray(np.column_stack((fins[:, 0], fins[:, 1], shaft)), dtype=np.float64)
        xdot = np.empty((n, 12))
        speed = np.empty(n)
        zeros = np.zeros(n)
        remus100_rhs_batch(_states(x), ui, self.params, zeros, zeros, zeros, xdot, speed)
        if not np.all(np.isfinite(xdot)):
            raise ConfigError(f"{self.name}: the full plant is undefined at some sample (u + v^2 < 0?)")
        return xdot[:, :6].copy(), self.thrust(speed, shaft)


ADAPTERS: dict[str, Any] = {a.family: a for a in (_Paper6, _NpsAuv, _FossenMatrix)}
"""Model family -> its plant adapter class (``adapter(vehicle, environment or None, variant)``)."""


def plant_adapter(vehicle: Any, environment: Environment | None, variant: str = "mss") -> Any:
    """The adapter of a vehicle's own plant (:data:`ADAPTERS` of its model family; ``environment`` None: the
    vehicle's default water)."""
    family = vehicle_family(vehicle)
    if family not in ADAPTERS:
        raise ConfigError(f"no design-model fit for model family {family!r}; fits exist for: {', '.join(ADAPTERS)}")
    return ADAPTERS[family](vehicle, environment, variant)
