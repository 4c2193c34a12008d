"""The full REMUS 100 (family ``fossen-matrix``, MSS ``remus100.m``, ``models.remus100``) as a ``FullPlant``.

12 states (rigid body and kinematics, ``REMUS_STATE_LABELS``); inputs the rudder and stern-plane
commands [rad] and the shaft speed [rpm] (``REMUS_INPUT_LABELS``), which act at once (remus100.m has
no actuator states): propeller with its forward (n > 0) and braking (n <= 0) branches, rudder and
stern-plane lift and drag, hull lift/drag and cylinder cross-flow drag, all inside
``models.remus100.remus100_rhs`` (the one source this module calls).  Trim unknowns
(phi, theta, psi_0 - chi_0, delta_r, delta_s, n [krpm]).

Current: the NED current ``Environment.current_ned_m_s`` enters as remus100.m's (Vc, betaVc, w_c):
Vc = |(c_N, c_E)|, betaVc = atan2(c_E, c_N), w_c = c_D (as the REMUS closed loop,
``simulation._kernels.loop_fossen``, passes it).
"""

from __future__ import annotations

import math
from typing import Any, cast

import numpy as np
from numba import njit

from ..models.remus100 import (
    REMUS_INPUT_LABELS,
    Remus100Params,
    remus100_params,
    remus100_propeller,
    remus100_rhs,
)
from ..vehicles import Environment
from ._full_base import RIGID_BODY_GROUPS, Envelope, trim_kinematics

__all__ = ["FOSSEN_RESIDUAL_EQUATIONS", "FossenMatrixFullPlant"]

_GROUPS = dict(RIGID_BODY_GROUPS)
FOSSEN_RESIDUAL_EQUATIONS = tuple(_GROUPS)
"""Position (2) and attitude (4) kinematics and the six force/moment equations of remus100.m (X ... N)."""

_RPM_SCALE = 1000.0  # the root solve works in krpm so that all unknowns are O(1)


@njit(cache=True)
def _rhs_rows(X: Any, UI: Any, P: Any, cur: Any, out: Any) -> int:  # pragma: no cover - compiled
    """remus100_rhs() on each row of X (N, 12), UI (N, 3), current (Vc, betaVc, w_c) -> out; first bad row or -1."""
    bad = -1
    for k in range(X.shape[0]):
        remus100_rhs(X[k], UI[k], P, cur[0], cur[1], cur[2], out[k])
        if bad < 0 and not np.all(np.isfinite(out[k])):
            bad = k
    return bad


def _remus_current(current_ned: np.ndarray) -> np.ndarray:
    """(Vc, betaVc, w_c) of remus100.m from a NED current [m/s]."""
    c = np.asarray(current_ned, dtype=float)
    return np.array([math.hypot(c[0], c[1]), math.atan2(c[1], c[0]), c[2]])


class FossenMatrixFullPlant:
    """``FullPlant`` of a vehicle of family ``fossen-matrix`` (``Remus100Params``) in a current."""

    n_state = 12
    input_labels: tuple[str, ...] = REMUS_INPUT_LABELS
    csv_input_labels: tuple[str, ...] = ("delta_r_cmd", "delta_s_cmd", "n_cmd_rpm")
    residual_groups = _GROUPS

    def __init__(self, vehicle: Any, environment: Environment) -> None:
        self.vehicle = vehicle
        self.name = f"the full {vehicle.name} (fossen-matrix, remus100.m)"
        self.params: Remus100Params = remus100_params(vehicle)
        self._lifted = cast(Any, self.params)._replace(max_fin_rad=math.pi, max_rpm=1e9)  # a NamedTuple at run time
        self._current = np.array(environment.current_ned_m_s, dtype=float)
        self.current = _remus_current(self._current)
        self._out = np.empty(12)

    def current_ned(self) -> np.ndarray:
        return self._current.copy()

    def trim_point(
        self, y: np.ndarray, V0: np.ndarray, c0: np.ndarray, chi0: float, omega: float
    ) -> tuple[np.ndarray, np.ndarray]:
        phi, theta, dpsi, d_r, d_s, n_k = (float(a) for a in y)
        return trim_kinematics(phi, theta, dpsi, V0, c0, chi0, omega), np.array([d_r, d_s, n_k * _RPM_SCALE])

    def with_inputs(self, x12: np.ndarray, yu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d_r, d_s, n_k = (float(a) for a in yu)
        return x12.copy(), np.array([d_r, d_s, n_k * _RPM_SCALE])

    def trim_guess(self, U: float, gamma0: float) -> np.ndarray:
        """Half the shaft limit as the start (the propeller's forward branch); the solve may leave it."""
        return np.array([0.0, gamma0, 0.0, 0.0, 0.0, 0.5 * self.params.max_rpm / _RPM_SCALE])

    def trim_forces(self, x: np.ndarray, ui: np.ndarray) -> np.ndarray:
        Vc, betaVc, w_c = (float(a) for a in self.current)
        remus100_rhs(x, ui, self._lifted, Vc, betaVc, w_c, self._out)
        return self._out[:6].copy()

    def rhs_rows(self, X: np.ndarray, UI: np.ndarray) -> tuple[np.ndarray, int]:
        F = np.empty_like(X)
        bad = _rhs_rows(np.ascontiguousarray(X), np.ascontiguousarray(UI), self.params, self.current, F)
        return F, int(bad)

    def undefined_message(self, t: float, x: np.ndarray, ui: np.ndarray) -> str:
        return (
            f"plant='full': remus100.m is undefined at t = {t:.6g} s (u = {x[0]:.6g} m/s, v = {x[1]:.6g} m/s: "
            "its surge damping fade needs u + v^2 >= 0, and |theta| < 90 deg); fly faster"
        )

    def paper_feedforward(self, X: np.ndarray, UI: np.ndarray) -> np.ndarray:
        """T = (1 - t) X_prop(n, U) (the propeller's surge force after thrust deduction, the design model's
        T, ``analysis._design_plants``), delta_r, delta_s from the commands, delta_b = 0 (no bow planes)."""
        P = self.params
        U = np.linalg.norm(X[:, 0:3], axis=1)
        n = np.clip(UI[:, 2], -P.max_rpm, P.max_rpm) / 60.0
        T = np.array([(1.0 - P.thrust_deduction) * remus100_propeller(float(a), float(b), P)[0] for a, b in zip(n, U)])
        return np.column_stack([T, UI[:, 0], UI[:, 1], np.zeros(len(X))])

    def envelope(self, X: np.ndarray, Xd: np.ndarray, UI: np.ndarray) -> Envelope:
        v = self.vehicle
        rate = float(getattr(v, "fin_rate_limit_rad_s", 0.0))
        return Envelope(
            fins=UI[:, 0:2],
            fin_names=("delta_r command", "delta_s command"),
            fin_limit=float(v.max_fin_rad),
            rates=None,
            rate_names=("delta_r command", "delta_s command"),
            fin_rate_limit=rate if math.isfinite(rate) else 0.0,
            shaft=np.abs(UI[:, 2]),
            shaft_name=REMUS_INPUT_LABELS[2],
            shaft_limit=float(v.max_rpm),
        )
