"""NMPC on the REMUS 100: the prediction model is the REMUS design model (6) with the REMUS propeller.

Issue #14 item 3 on the REMUS 100.  The controller :class:`auvtrack.control.nmpc.NmpcController`
(real-time iteration, condensed Gauss-Newton QP, DAQP) predicts with :class:`RemusDesignPrediction`:

* body dynamics and kinematics: model (6), eqs. (6a)-(6f) and (2)-(5), with the coefficients of a
  design vehicle (``remus100-design``, fitted to the REMUS 100 plant by ``auvtrack design-model``,
  whose fin inputs are the plant's rudder and stern-plane angles and whose surge input is the
  propeller's surge force), evaluated on CasADi symbols through the one source
  :func:`auvtrack.control.nmpc_model.paper_rhs_symbolic`; no bow planes (delta_b = 0);
* thrust: T = (1 - t) X_prop(n, U) of the REMUS propeller (``models.remus100`` step 7) with the
  absolute speed U = |(u, v, w)|.  For n >= 0 (the NMPC keeps ``shaft_min_fraction`` = 0) the
  propeller is ``T = c_nn n |n| + c_nU |n| U`` (n in rev/s): its two coefficients are read off the
  one source :func:`auvtrack.control.remus_allocation.remus_thrust` (at n = 1 rev/s, U = 0 and
  U = 1 m/s), and the form is checked against it at construction (:func:`remus_thrust_coefficients`);
* inputs ``[n_rel, delta_r, delta_s]`` are the plant's commands (n = n_rel n_max): the REMUS 100
  plant (MSS ``remus100.m``) has no servo dynamics, so the model has no actuator states (12 states);
* the current is unknown to the controller; with ``[estimator] current_time_constant_s`` > 0 (the
  shipped REMUS setting) the model carries the controller's estimate of a constant NED current
  (:func:`auvtrack.control.nmpc_model.with_current`: model (6)'s water-relative velocity), estimated by
  :mod:`auvtrack.control.nmpc_current`; the rest is left to the acceleration-disturbance estimate.

The REMUS limits (1525 rpm, 20 deg, fin rate) are in ``control/data/nmpc_remus100.toml``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..models.paper import paper_params
from ..models.remus100 import remus100_params
from ..vehicles import Environment, Vehicle
from ..vehicles.fossen_matrix import FossenMatrixVehicle
from .nmpc_model import N_D, current_estimate, paper_rhs_symbolic
from .remus_allocation import remus_rpm_for_thrust, remus_thrust

__all__ = ["RemusDesignPrediction", "remus_thrust_coefficients"]


def remus_thrust_coefficients(plant_vehicle: FossenMatrixVehicle) -> tuple[float, float]:
    """(c_nn [N s^2], c_nU [N s^2/m]) with (1 - t) X_prop = c_nn n^2 + c_nU n U for n >= 0 [rev/s]
    (REMUS propeller, forward branch), read off :func:`~auvtrack.control.remus_allocation.remus_thrust`.

    Raises ConfigError when the plant's propeller is not of that form (checked at two more points)."""
    pp = remus100_params(plant_vehicle)
    c_nn = remus_thrust(60.0, 0.0, pp)
    c_nU = remus_thrust(60.0, 1.0, pp) - c_nn
    for n_rps, U in ((7.3, 1.4), (21.0, 0.3)):
        ref = remus_thrust(60.0 * n_rps, U, pp)
        if not math.isclose(c_nn * n_rps**2 + c_nU * n_rps * U, ref, rel_tol=1e-12, abs_tol=1e-12):
            raise ConfigError("nmpc: the REMUS propeller is not bilinear in n^2 and n U for n > 0")
    return c_nn, c_nU


class RemusDesignPrediction:
    """Model (6) of ``design_vehicle`` with the REMUS propeller of ``plant_vehicle`` (module docstring).

    The interface of :class:`auvtrack.control.nmpc.PredictionModel`; ``initial_inputs``
    ``[n_rel, delta_r, delta_s]`` is what the plant was last commanded before the controller starts
    (the model has no actuator states to read it from)."""

    name = "remus-design"
    n_x = 12

    def __init__(
        self,
        design_vehicle: Vehicle,
        design_environment: Environment,
        plant_vehicle: FossenMatrixVehicle,
        initial_shaft_rpm: float,
    ) -> None:
        self.params = paper_params(design_vehicle, design_environment)._asdict()
        self._plant = remus100_params(plant_vehicle)
        self.n_max_rpm = float(self._plant.max_rpm)
        if not (math.isfinite(initial_shaft_rpm) and 0.0 <= initial_shaft_rpm <= self.n_max_rpm):
            raise ConfigError(
                f"nmpc: the initial shaft speed must be in [0, {self.n_max_rpm}] rpm, got {initial_shaft_rpm}"
            )
        self.c_nn, self.c_nU = remus_thrust_coefficients(plant_vehicle)
        self.initial_inputs = np.array([initial_shaft_rpm / self.n_max_rpm, 0.0, 0.0])
        self.actuators = None

    def thrust(self, ca: Any, n_rel: Any, x: Any) -> Any:
        """(1 - t) X_prop [N] at n = n_rel n_max (forward branch; module docstring)."""
        n = n_rel * (self.n_max_rpm / 60.0)
        U = ca.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
        return self.c_nn * n * ca.fabs(n) + self.c_nU * ca.fabs(n) * U

    def rhs(self, ca: Any, x: Any, u: Any, d: Any) -> Any:
        """x_dot (12,) of model (6) with tau = [T(n, U), delta_r, delta_s, 0], plus d on the accelerations
        (and the estimated current d[6:9] in the water-relative velocity, if d carries one)."""
        tau = ca.vertcat(self.thrust(ca, u[0], x), u[1], u[2], 0.0)
        f = paper_rhs_symbolic(ca, x, tau, self.params, current_estimate(d))
        return ca.vertcat(f[:N_D] + d[:N_D], f[N_D:])

    def measured_state(self, x12: np.ndarray) -> np.ndarray:
        """The plant's 12 states are the model's."""
        return np.array(x12, dtype=float)

    def inputs_from_state(self, x: np.ndarray) -> np.ndarray:
        """The command before the first step (:attr:`initial_inputs`)."""
        return self.initial_inputs.copy()

    def cold_start_shaft(self, refs: np.ndarray) -> np.ndarray:
        """n_rel balancing the design model's surge drag -r2 X_uu u^2 at the reference speeds."""
        P = self.params
        out = [
            remus_rpm_for_thrust(-P["r2_Xuu"] * u * abs(u), abs(u), self._plant) / self.n_max_rpm for u in refs[:, 0]
        ]
        clipped: np.ndarray = np.clip(np.array(out), 0.0, 1.0)
        return clipped

    def plant_commands(self, u: np.ndarray) -> np.ndarray:
        """REMUS plant commands ``[delta_r, delta_s, n_rpm]`` of an NMPC input ``[n_rel, delta_r, delta_s]``."""
        return np.array([u[1], u[2], u[0] * self.n_max_rpm])
