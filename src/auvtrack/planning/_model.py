"""Model (6) and kinematics (2)-(5) for the planner: the models' own sources on arrays and dual numbers.

The planner evaluates ``auvtrack.models.paper.paper_body_rates()`` (eq. (6)) and
``auvtrack.models.kinematics.J1_rows()`` / ``J2_apply`` (eqs. (3)-(5)) on numpy arrays of time
samples and on ``auvtrack.planning._dual.Dual`` numbers (numpy's sin/cos dispatch to them) and, compiled, on floats
and complex numbers, so that time derivatives come out
exactly; no equation of the model is written here.  Tuples of components are used for vectors
(``(u, v, w)``) and row tuples for matrices, so that each component may be an array or a Dual.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..models.paper import PaperParams, paper_body_rates

__all__ = ["rotate_T", "model_rates"]


@register_jitable
def rotate_T(R: Any, a: Any) -> tuple[Any, Any, Any]:
    """R^T a (NED vector -> body components)."""
    return (
        R[0][0] * a[0] + R[1][0] * a[1] + R[2][0] * a[2],
        R[0][1] * a[0] + R[1][1] * a[1] + R[2][1] * a[2],
        R[0][2] * a[0] + R[1][2] * a[1] + R[2][2] * a[2],
    )


@register_jitable
def model_rates(P: PaperParams, nu: Any, om: Any, R: Any, phi: Any, theta: Any) -> Any:
    """Body accelerations of model (6) with zero input, and the relative surge speed.

    Parameters
    ----------
    P : PaperParams
        ``auvtrack.models.paper.paper_params()``.
    nu : tuple (u, v, w) [m/s]
    om : tuple (p, q, r) [rad/s]
    R : rows of J1(eta2)
    phi, theta : roll and pitch [rad]

    Returns
    -------
    tuple
        ``(udot, vdot, wdot, pdot, qdot, rdot, u_r)`` of (6a)-(6f) at tau = 0
        [m/s^2, rad/s^2], and u_r [m/s], the surge speed relative to the water.
    """
    return paper_body_rates(
        P, nu[0], nu[1], nu[2], om[0], om[1], om[2], R, np.cos(theta), np.sin(phi), np.sin(theta), 0.0, 0.0, 0.0, 0.0
    )
