"""Plans for a vehicle's full plant (``plant="full"``): the trim along a screw curve, one code path for every family.

A reference for the full plant is a trajectory x(t) with inputs ui(t) such that x_dot = f(x, ui),
f the plant's own right-hand side: the NPS AUV II of MSS ``npsauv.m`` (family ``npsauv``, 17 states
with fin servos and shaft, ``planning._full_npsauv``) or the REMUS 100 of MSS ``remus100.m`` (family
``fossen-matrix``, 12 states, ``planning._full_fossen``).  A family contributes a ``FullPlant``
(``planning._full_base``); everything below is the same for both.

What is solved.  On a *screw curve* (a helix about a vertical axis or a straight line, both at
constant speed and climb rate: the curves along which a trim exists) the reference is the full
plant's trim: constant body velocities nu, roll and pitch, constant inputs (and actuator states
equal to them), heading psi = psi_0 + omega t.  Six unknowns (phi, theta, psi_0 - chi_0 and the
three inputs the family names) solve the six force/moment equations nu_dot = 0 of the plant
(``scipy.optimize.root``, residual < 1e-10), with the actuator limits lifted so that a trim beyond
them is reported by the feasibility check rather than hidden by the plant's saturation.  The
kinematics (2), (4) hold by construction along the curve.

What is not solved.  Along a non-screw curve exact tracking of a full plant with its fins and shaft
is non-minimum phase (unstable zero dynamics; ``docs/planning.md``, "Non-trim curves on the full
plants"): a causal integration diverges from round-off within seconds, and a non-causal (stable)
inversion is not implemented.  Such curves raise ``PlanningError`` saying so.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import root

from ..errors import ConfigError, PlanningError
from ..vehicles import Environment, load_any_vehicle, load_environment, vehicle_family_of
from ._full_base import FullPlant
from ._full_fossen import FOSSEN_RESIDUAL_EQUATIONS, FossenMatrixFullPlant
from ._full_npsauv import NPS_RESIDUAL_EQUATIONS, NpsAuvFullPlant

__all__ = [
    "FULL_RESIDUAL_EQUATIONS",
    "FULL_RESIDUAL_EQUATIONS_BY_FAMILY",
    "NON_TRIM_REASON",
    "PLANTS",
    "FullTrim",
    "check_full_actuators",
    "full_default_environment",
    "full_fin_limit",
    "full_input_csv_labels",
    "full_plant_params",
    "full_plant_vehicle",
    "full_residuals",
    "full_trim",
    "screw_rate",
]

PLANTS = ("paper", "full")
"""``plan(plant=...)``: ``"paper"`` = model (6); ``"full"`` = the vehicle's full plant (npsauv.m, remus100.m)."""

FULL_RESIDUAL_EQUATIONS = NPS_RESIDUAL_EQUATIONS
"""Keys of ``PlanReport.residuals`` for ``plant="full"`` on the NPS AUV II: position (2) and attitude (4)
kinematics, the six force/moment equations of npsauv.m (surge X ... yaw N), the four fin servos and the shaft."""

FULL_RESIDUAL_EQUATIONS_BY_FAMILY = {"npsauv": NPS_RESIDUAL_EQUATIONS, "fossen-matrix": FOSSEN_RESIDUAL_EQUATIONS}
"""Keys of ``PlanReport.residuals`` for ``plant="full"`` per model family (REMUS: "2", "4", "X" ... "N")."""

_FAMILIES: dict[str, Callable[[Any, Environment], FullPlant]] = {
    "npsauv": NpsAuvFullPlant,
    "fossen-matrix": FossenMatrixFullPlant,
}
_DEFAULT_ENVIRONMENT = {
    "fossen-matrix": "mss"
}  # remus100.m carries its own densities; the water only gives the current

NON_TRIM_REASON = (
    "plant='full' plans the full plant's trim, which exists only along a constant-speed helix about a vertical "
    "axis or a straight line at constant speed (constant climb rate); along other curves exact tracking of the "
    "full plant with its fins and shaft is non-minimum phase (unstable zero dynamics on a line at 1.5 m/s: NPS AUV "
    "II +8.2 1/s in pitch and +1.1 1/s in yaw, REMUS 100 +4.9 1/s in pitch and +3.8 1/s in yaw; docs/planning.md, "
    "'Non-trim curves on the full plants'), so a causal "
    "reference diverges and a non-causal inversion is not implemented; plan this curve with plant='paper' "
    "(model (6)), or use a helix or a line at constant speed"
)
_SCREW_RTOL = 1e-9
_TRIM_TOL = 1e-10


def _family(vehicle: Any) -> str:
    try:
        family = vehicle_family_of(vehicle)
    except Exception:  # any object without a family
        family = "?"
    if family not in _FAMILIES:
        raise ConfigError(
            f"plant='full': vehicle '{getattr(vehicle, 'name', vehicle)}' (family {family}) has no full plant the "
            f"planner knows (families {', '.join(_FAMILIES)}); plan it with plant='paper' or give a full-plant "
            "vehicle (e.g. nps-auv-ii-mss, remus100-mss)"
        )
    return family


def full_plant_params(vehicle: Any, environment: Environment) -> FullPlant:
    """The ``FullPlant`` of the vehicle's model family in ``environment`` (its current)."""
    return _FAMILIES[_family(vehicle)](vehicle, environment)


def full_input_csv_labels(n_inputs: int) -> tuple[str, ...]:
    """CSV column names of ``Reference.plant_inputs`` with ``n_inputs`` columns (the plant's commands, named
    so that they do not clash with the model-(6) feedforward columns ``delta_r``, ``delta_s``)."""
    for plant in _FAMILIES.values():
        labels: tuple[str, ...] = plant.csv_input_labels  # type: ignore[attr-defined]
        if len(labels) == n_inputs:
            return labels
    raise ConfigError(f"no full plant has {n_inputs} inputs")


def full_fin_limit(vehicle: Any) -> float:
    """The vehicle's fin limit [rad], for any family (``Vehicle.actuators``, ``FossenMatrixVehicle.max_fin_rad``)."""
    actuators = getattr(vehicle, "actuators", None)
    return float(actuators.fin_limit_rad if actuators is not None else vehicle.max_fin_rad)


def full_default_environment(vehicle: Any, plant: str) -> Environment:
    """The default water of ``plan()``: "paper" for model (6), else the vehicle's own."""
    if plant == "paper":
        return load_environment("paper")
    name = getattr(vehicle, "default_environment", None) or _DEFAULT_ENVIRONMENT.get(_family(vehicle), "mss")
    return load_environment(name)


def full_plant_vehicle(name_or_path: str, current_ned_m_s: Any) -> tuple[Any, Environment]:
    """The full-plant vehicle ``name_or_path`` (any family) and its water with the given current."""
    vehicle = load_any_vehicle(name_or_path)
    water = full_default_environment(vehicle, "full")
    return vehicle, load_environment(water.name or "mss", current_ned_m_s=current_ned_m_s)


def screw_rate(d: np.ndarray, t: np.ndarray) -> float:
    """Turn rate omega [rad/s] of a screw curve (vertical-axis helix or line at constant speed).

    A screw curve has c'(t) = Rz(omega t) c'(0): constant speed and climb, c'' = omega e_z x c',
    c''' = omega e_z x c''.  ``d`` (4, N, 3) are the curve's samples at ``t``.

    Raises
    ------
    PlanningError
        The curve is not a screw curve (the full plant's trim does not exist along it): ``NON_TRIM_REASON``.
    """
    V, A, J = d[1], d[2], d[3]
    V0 = V[0]
    omega = float((V0[0] * A[0, 1] - V0[1] * A[0, 0]) / (V0[0] ** 2 + V0[1] ** 2))
    ez = np.array([0.0, 0.0, 1.0])
    scale = float(np.max(np.linalg.norm(V, axis=1)))
    dev_V = np.abs(np.linalg.norm(V, axis=1) - np.linalg.norm(V0)) + np.abs(V[:, 2] - V0[2])
    dev_A = np.linalg.norm(A - omega * np.cross(ez, V), axis=1)
    dev_J = np.linalg.norm(J - omega * np.cross(ez, A), axis=1)
    dev = np.maximum(dev_V, np.maximum(dev_A, dev_J))
    i = int(np.argmax(dev))
    if dev[i] > _SCREW_RTOL * scale * (1.0 + abs(omega)):
        raise PlanningError(
            f"the curve departs from a screw curve by {dev[i]:.3g} at t = {t[i]:.6g} s: " + NON_TRIM_REASON
        )
    return omega


class FullTrim:
    """The full plant's trim along a screw curve: constant body velocities, attitude and inputs.

    Attributes
    ----------
    x0 : (n_state,) ndarray
        State at t = 0 (the family's state labels; position from the curve at t = 0).
    ui : ndarray
        Constant inputs (the family's ``input_labels``) = actuator states where the plant has them.
    omega : float
        psi_dot [rad/s].
    plant : FullPlant
    """

    def __init__(self, x0: np.ndarray, ui: np.ndarray, omega: float, plant: FullPlant) -> None:
        self.x0, self.ui, self.omega, self.plant = x0, ui, omega, plant

    def sample(self, curve_derivs: Callable[[np.ndarray], np.ndarray], t: np.ndarray) -> tuple[np.ndarray, ...]:
        """x (N, n_state), x_dot (N, n_state), ui (N, n_inputs) at times ``t``: the screw motion of ``x0``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        d = curve_derivs(t)
        n = t.size
        X = np.repeat(self.x0[None, :], n, axis=0)
        Xd = np.zeros((n, self.x0.size))
        X[:, 6:9] = d[0]
        X[:, 11] = self.x0[11] + self.omega * t
        Xd[:, 6:9] = d[1]
        Xd[:, 11] = self.omega
        return X, Xd, np.repeat(self.ui[None, :], n, axis=0)

    def paper_feedforward(self, X: np.ndarray) -> np.ndarray:
        """(N, 4) ``[T, delta_r, delta_s, delta_b]`` in model (6)'s inputs (``FullPlant.paper_feedforward``)."""
        return self.plant.paper_feedforward(X, np.repeat(self.ui[None, :], len(X), axis=0))


def full_trim(d0: np.ndarray, omega: float, plant: FullPlant) -> FullTrim:
    """Solve the full plant's trim along the screw curve whose samples at t = 0 are ``d0`` (4, 1, 3).

    Six equations nu_dot = 0 (``FullPlant.trim_forces``) in the six unknowns of ``FullPlant.trim_point``,
    solved with the actuator limits lifted, so that a trim beyond them is reported as such by the
    feasibility check.
    """
    V0, c0 = d0[1, 0], d0[0, 0]
    cur = plant.current_ned()
    if omega != 0.0 and math.hypot(cur[0], cur[1]) != 0.0:
        raise PlanningError(
            "plant='full': a helix in a horizontal current is not a trim of the full plant (the water-relative "
            "velocity turns with the vehicle), and non-trim references of the full plant are non-minimum phase; "
            "plan it with plant='paper', or plan a straight line"
        )
    chi0 = math.atan2(V0[1], V0[0])
    gamma0 = math.atan2(-V0[2], math.hypot(V0[0], V0[1]))

    def f(y: np.ndarray) -> np.ndarray:
        return plant.trim_forces(*plant.trim_point(y, V0, c0, chi0, omega))

    sol = root(f, plant.trim_guess(float(np.linalg.norm(V0)), gamma0), method="hybr", options={"xtol": 1e-15})
    res = f(sol.x)
    if not np.all(np.isfinite(res)) or float(np.max(np.abs(res))) > _TRIM_TOL:
        raise PlanningError(
            f"plant='full': no trim of {plant.name} along the curve (residual {float(np.max(np.abs(res))):.3g}; "
            f"{sol.message}); the curve is too tight or too fast for the vehicle"
        )
    x0, ui = plant.trim_point(sol.x, V0, c0, chi0, omega)
    return FullTrim(x0, ui, omega, plant)


def full_residuals(X: np.ndarray, Xd: np.ndarray, UI: np.ndarray, plant: FullPlant, t: np.ndarray) -> dict[str, float]:
    """Max |x_dot - f(x, ui)| over the samples for each equation group of the plant (``residual_groups``),
    f the plant's own right-hand side with its actuator saturation."""
    F, bad = plant.rhs_rows(X, UI)
    if bad >= 0:
        raise PlanningError(plant.undefined_message(float(t[bad]), X[bad], UI[bad]))
    diff = np.abs(Xd - F)
    return {k: float(np.max(diff[:, sl])) for k, sl in plant.residual_groups.items()}


def check_full_actuators(t: np.ndarray, X: np.ndarray, Xd: np.ndarray, UI: np.ndarray, vehicle: Any) -> dict[str, Any]:
    """Check the actuator envelope of the vehicle (fins, their rates, shaft speed); return the figures.

    Fin rates are those of the fin states where the plant has them (npsauv.m's servos), else of the fin
    commands (remus100.m), by central differences over ``t``.

    Raises
    ------
    PlanningError
        A fin angle or command beyond the fin limit, a fin rate beyond the rate limit (if the vehicle
        has one), or a shaft speed or command beyond the shaft limit: the message names the time.
    """
    env = full_plant_params(vehicle, load_environment("mss")).envelope(X, Xd, UI)
    fins = np.abs(env.fins)
    i, j = np.unravel_index(int(np.argmax(fins)), fins.shape)
    if fins[i, j] > env.fin_limit * (1.0 + 1e-12):
        raise PlanningError(
            f"plant='full': {env.fin_names[j]} = {math.degrees(fins[i, j]):.3f} deg at t = {t[i]:.6g} s exceeds the "
            f"fin limit {math.degrees(env.fin_limit):.3g} deg; reduce the curvature or the speed"
        )
    rates = np.abs(env.rates if env.rates is not None else np.gradient(env.fins, t, axis=0))
    k, m = np.unravel_index(int(np.argmax(rates)), rates.shape)
    if env.fin_rate_limit > 0.0 and rates[k, m] > env.fin_rate_limit:
        raise PlanningError(
            f"plant='full': {env.rate_names[m]} rate {math.degrees(rates[k, m]):.3f} deg/s at t = {t[k]:.6g} s exceeds "
            f"the fin rate limit {math.degrees(env.fin_rate_limit):.3g} deg/s; make the curve gentler"
        )
    s = int(np.argmax(env.shaft))
    if env.shaft[s] > env.shaft_limit * (1.0 + 1e-12):
        raise PlanningError(
            f"plant='full': shaft speed {env.shaft[s]:.1f} rpm at t = {t[s]:.6g} s exceeds the shaft limit "
            f"{env.shaft_limit:g} rpm ({env.shaft_name}); fly slower"
        )
    return {
        "max_abs_shaft_rpm": float(env.shaft[s]),
        "t_max_abs_shaft_s": float(t[s]),
        "shaft_limit_rpm": float(env.shaft_limit),
        "max_abs_fin_rate_rad_s": float(rates[k, m]),
        "t_max_abs_fin_rate_s": float(t[k]),
        "fin_rate_limit_rad_s": float(env.fin_rate_limit) if env.fin_rate_limit > 0.0 else None,
    }
