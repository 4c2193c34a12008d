"""The full NPS AUV II (family ``npsauv``, MSS ``npsauv.m``, ``models.npsauv``) as a ``FullPlant``.

17 states: rigid body, four fin servos and the shaft (first-order lags); inputs the five commands.
Trim unknowns (phi, theta, psi_0 - chi_0, delta_r, delta_s, n [krpm]); the bow planes follow the
paper's convention delta_bp = delta_bs = -delta_s; actuator states = commands.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from ..errors import ConfigError
from ..models.kinematics import J1_rows
from ..models.npsauv import (
    FULL_INPUT_LABELS,
    FULL_STATE_LABELS,
    PROP_EPS,
    STATUS_OK,
    NpsAuvParams,
    npsauv_params,
    npsauv_rhs_into,
)
from ..vehicles import Environment, Vehicle
from ._full_base import RIGID_BODY_GROUPS, Envelope, trim_kinematics

__all__ = ["NPS_RESIDUAL_EQUATIONS", "NpsAuvFullPlant"]

_GROUPS = {
    **RIGID_BODY_GROUPS,
    "delta_r": slice(12, 13),
    "delta_s": slice(13, 14),
    "delta_bp": slice(14, 15),
    "delta_bs": slice(15, 16),
    "n": slice(16, 17),
}
NPS_RESIDUAL_EQUATIONS = tuple(_GROUPS)
"""Position (2) and attitude (4) kinematics, the six force/moment equations of npsauv.m (surge X ... yaw N),
the four fin servos and the shaft."""

_RPM_SCALE = 1000.0  # the root solve works in krpm so that all unknowns are O(1)


@njit(cache=True)
def _rhs_rows(X: Any, UI: Any, P: Any, out: Any) -> int:  # pragma: no cover - compiled
    """npsauv_rhs_into() on each row of X (N, 17), UI (N, 5) -> out (N, 17); first bad row or -1."""
    for k in range(X.shape[0]):
        if npsauv_rhs_into(X[k], UI[k], P, out[k]) != STATUS_OK:
            return k
    return -1


class NpsAuvFullPlant:
    """``FullPlant`` of a vehicle of family ``npsauv`` in its water (``NpsAuvParams``)."""

    name = "the full NPS AUV II (npsauv.m)"
    n_state = 17
    input_labels = FULL_INPUT_LABELS
    csv_input_labels = FULL_INPUT_LABELS
    residual_groups = _GROUPS

    def __init__(self, vehicle: Vehicle, environment: Environment) -> None:
        try:
            self.params: NpsAuvParams = npsauv_params(vehicle, environment)
        except ConfigError as exc:
            raise ConfigError(
                f"plant='full' plans for the full NPS AUV II model (npsauv.m) and vehicle '{vehicle.name}' "
                f"cannot be used with it: {exc}"
            ) from None
        self.vehicle = vehicle
        self._lifted = self.params._replace(fin_max=math.pi, n_max_rpm=1e9)
        self._out = np.empty(17)

    def current_ned(self) -> np.ndarray:
        P = self.params
        return np.array([P.Vc_x, P.Vc_y, P.Vc_z])

    def trim_point(
        self, y: np.ndarray, V0: np.ndarray, c0: np.ndarray, chi0: float, omega: float
    ) -> tuple[np.ndarray, np.ndarray]:
        phi, theta, dpsi, d_r, d_s, n_k = (float(a) for a in y)
        x = np.zeros(17)
        x[:12] = trim_kinematics(phi, theta, dpsi, V0, c0, chi0, omega)
        x[12:17] = (d_r, d_s, -d_s, -d_s, n_k * _RPM_SCALE)
        return x, x[12:17].copy()

    def with_inputs(self, x12: np.ndarray, yu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.zeros(17)
        x[:12] = x12
        d_r, d_s, n_k = (float(a) for a in yu)
        x[12:17] = (d_r, d_s, -d_s, -d_s, n_k * _RPM_SCALE)
        return x, x[12:17].copy()

    def trim_guess(self, U: float, gamma0: float) -> np.ndarray:
        return np.array([0.0, gamma0, 0.0, 0.0, 0.0, U / self.params.k_adv * 60.0 / (2.0 * math.pi) / _RPM_SCALE])

    def trim_forces(self, x: np.ndarray, ui: np.ndarray) -> np.ndarray:
        npsauv_rhs_into(x, ui, self._lifted, self._out)
        return self._out[:6].copy()

    def rhs_rows(self, X: np.ndarray, UI: np.ndarray) -> tuple[np.ndarray, int]:
        F = np.empty_like(X)
        bad = _rhs_rows(np.ascontiguousarray(X), np.ascontiguousarray(UI), self.params, F)
        return F, int(bad)

    def undefined_message(self, t: float, x: np.ndarray, ui: np.ndarray) -> str:
        return (
            f"plant='full': the full plant's propeller model is undefined at t = {t:.6g} s "
            f"(n = {x[16]:.6g} rpm, u = {x[0]:.6g} m/s: reverse thrust, Ct < -1); fly faster or slower"
        )

    def paper_feedforward(self, X: np.ndarray, UI: np.ndarray) -> np.ndarray:
        """Fins from the actuator states and T the propeller's net force r2 Cd0 u_r^2 |prop| prop of npsauv.m
        (``models.npsauv.shaft_speed_from_thrust`` inverts it)."""
        P = self.params
        R = J1_rows(X[:, 9], X[:, 10], X[:, 11])
        uc = R[0][0] * P.Vc_x + R[1][0] * P.Vc_y + R[2][0] * P.Vc_z
        u_r = X[:, 0] - uc
        prop = P.k_adv * (X[:, 16] * 2.0 * math.pi / 60.0) / (u_r + PROP_EPS)
        T = P.r2 * P.Cd0 * u_r * u_r * np.abs(prop) * prop
        return np.column_stack([T, X[:, 12], X[:, 13], X[:, 14]])

    def envelope(self, X: np.ndarray, Xd: np.ndarray, UI: np.ndarray) -> Envelope:
        act, prop = self.vehicle.actuators, self.vehicle.propulsion
        assert prop is not None  # npsauv_params checked it
        names = FULL_STATE_LABELS[12:16]
        return Envelope(
            fins=np.concatenate([X[:, 12:16], UI[:, 0:4]], axis=1),
            fin_names=(*names, *(f"{n} command" for n in names)),
            fin_limit=float(act.fin_limit_rad),
            rates=Xd[:, 12:16],
            rate_names=names,
            fin_rate_limit=float(act.fin_rate_limit_rad_s),
            shaft=np.maximum(np.abs(X[:, 16]), np.abs(UI[:, 4])),
            shaft_name=FULL_INPUT_LABELS[4],
            shaft_limit=float(prop.max_speed_rpm),
        )
