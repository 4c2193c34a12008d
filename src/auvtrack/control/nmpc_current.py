"""The NMPC's current observer: move the current-shaped part of the acceleration disturbance into a
constant NED current estimate (:mod:`auvtrack.control.nmpc`, ``[estimator] current_time_constant_s``).

The prediction model carries two estimates (:func:`auvtrack.control.nmpc_model.with_current`): an
acceleration disturbance d (6,) on (u, v, w, p, q, r)_dot, updated every control step from the velocity
prediction error with time constant tau_d (offset-free MPC), and a constant NED current V_c (3,), which
the model uses through the water-relative velocity nu_r = nu - J1(eta2)^T V_c, as the plants do.  A
current V_c* that the model's estimate misses by dV shows up in the measured accelerations as
S dV to first order, S = d(body accelerations)/d(V_c) (6 x 3) at the measured state; the fast d absorbs
it, d ~ S dV.  Each step the observer moves the part of d that a current explains into V_c::

    dV_k = (h / tau_c) S_t^-1 d_t,    V_c <- V_c + dV_k,    d <- d - S dV_k

with S_t, d_t the translational rows (u, v, w: one unit, m/s^2; 3 equations, 3 unknowns).  The second
line keeps the model's total acceleration f(x, V_c) + d unchanged to first order, so the split changes
and the prediction does not jump.  For a constant current and a slowly varying state V_c converges to
V_c* with time constant tau_c (>> tau_d) and d_t to zero; what d keeps is the rest of the model error.
Unlike d, fixed in body axes, V_c is fixed in NED: it stays right while the vehicle turns.  A model
error that looks like a current in steady motion (e.g. a surge-drag error) is taken as one (the two
are told apart only through turns).  The controller is never told the true current.
"""

from __future__ import annotations

import numpy as np

__all__ = ["current_transfer"]

_MAX_CONDITION = 1e8
"""Below this condition number of S_t the transfer is made (S_t -> 0 as the vehicle stops in the water)."""


def current_transfer(S: np.ndarray, d: np.ndarray, current: np.ndarray, gain: float) -> tuple[np.ndarray, np.ndarray]:
    """One observer step (module docstring): (new d (6,), new current estimate (3,)).

    ``S`` (6, 3) = d(body accelerations)/d(V_c) at the measured state, ``d`` (6,) the acceleration
    disturbance just updated, ``current`` (3,) the NED current estimate, ``gain`` = h / tau_c in [0, 1]."""
    St = np.asarray(S[:3], dtype=float)
    if gain <= 0.0 or not np.all(np.isfinite(St)) or np.linalg.cond(St) > _MAX_CONDITION:
        return np.array(d, dtype=float), np.array(current, dtype=float)
    dV = gain * np.linalg.solve(St, d[:3])
    return d - S @ dV, current + dV
