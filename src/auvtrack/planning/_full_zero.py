"""Zero dynamics of exact position tracking on a full plant: why ``plant="full"`` plans trims only.

Tracking the body origin exactly along a curve c(t) fixes nu_1 = J1(eta_2)^T c' (eq. (2)), hence
nu_1_dot = -nu_2 x nu_1 + J1^T c''.  The three surge/sway/heave equations of the plant then fix the
three inputs (rudder, stern plane, shaft; ``FullPlant.with_inputs``), and what is left is a 6-state
ODE in s = (phi, theta, psi, p, q, r): eta_2_dot = J2(eta_2) nu_2 (eq. (4)) and nu_2_dot from the
roll/pitch/yaw equations.  Its Jacobian at the trim of a straight line (finite differences of the
plant's own right-hand side) has eigenvalues with positive real part on both shipped full plants
(``docs/planning.md``): the inverse is unstable forward in time (non-minimum phase), so a causal
planner diverges from round-off, and a stable inverse would have to be non-causal.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import root

from ..errors import PlanningError
from ..models.kinematics import J1_rows, J2_apply
from ._full import FullTrim

__all__ = ["zero_dynamics_eigenvalues", "zero_dynamics_rate"]

_H = 1e-6


def zero_dynamics_rate(trim: FullTrim, V0: np.ndarray, s: np.ndarray, yu0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(s_dot (6,), inputs (3,)) of the zero dynamics on the straight line c' = V0 at s = (phi, theta, psi, p, q, r)."""
    plant = trim.plant
    R = np.array(J1_rows(s[0], s[1], s[2]))
    x12 = np.zeros(12)
    x12[0:3] = R.T @ V0
    x12[3:6] = s[3:6]
    x12[6:9] = trim.x0[6:9]
    x12[9:12] = s[0:3]
    need = -np.cross(s[3:6], x12[0:3])  # nu_1_dot on a line (c'' = 0)

    def g(yu: np.ndarray) -> np.ndarray:
        return plant.trim_forces(*plant.with_inputs(x12, yu))[0:3] - need

    sol = root(g, yu0, method="hybr", options={"xtol": 1e-14})
    if not sol.success and float(np.max(np.abs(g(sol.x)))) > 1e-10:
        raise PlanningError(f"zero dynamics: no inputs give the tracked surge/sway/heave ({sol.message})")
    nu2_dot = plant.trim_forces(*plant.with_inputs(x12, sol.x))[3:6]
    eta2_dot = np.array(J2_apply(s[0], s[1], s[3], s[4], s[5]))
    return np.concatenate([eta2_dot, nu2_dot]), sol.x


def zero_dynamics_eigenvalues(trim: FullTrim, V0: np.ndarray, yu0: np.ndarray) -> np.ndarray:
    """Eigenvalues [1/s] of the zero dynamics linearised at the trim ``trim`` of the line c' = V0 (central
    differences, step 1e-6); ``yu0`` the trim's input unknowns (rad, rad, krpm)."""
    s0 = np.concatenate([trim.x0[9:12], trim.x0[3:6]])
    J = np.empty((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = _H
        J[:, j] = (zero_dynamics_rate(trim, V0, s0 + e, yu0)[0] - zero_dynamics_rate(trim, V0, s0 - e, yu0)[0]) / (
            2 * _H
        )
    return np.linalg.eigvals(J)
