"""Plans for the full NPS AUV II plant (``plant="full"``, MSS ``npsauv.m``, ``auvtrack.models.npsauv``).

A reference for the full plant is a 17-state trajectory x(t) with commands ui(t) such that
x_dot = npsauv_rhs(x, ui) along the curve: rigid body, fins (first-order servos) and shaft.

What is solved.  On a *screw curve* (a helix about a vertical axis or a straight line, both at
constant speed: the curves along which a trim exists) the reference is the full plant's trim:
constant body velocities nu, roll and pitch, actuator states equal to their commands, heading
psi = psi_0 + omega t.  Six unknowns (phi, theta, psi_0 - chi_0, delta_r, delta_s, n), with the
paper's bow-plane convention delta_bp = delta_bs = -delta_s, solve the six equations
nu_dot = 0 of the plant (``scipy.optimize.root``, residual < 1e-10).  The kinematics (2), (4) hold
by construction along the curve, the actuator equations because commands = states.

What is not solved.  Along a non-screw curve the full plant's tracking problem is non-minimum
phase: the stern rudder and stern planes push the hull sideways and vertically (Ydr, Zds), and the
zero dynamics of exact position tracking with inputs (delta_r, delta_s, n) have eigenvalues
+8.2 1/s (pitch) and +1.1 1/s (yaw) on a straight line at 1.5 m/s (``docs/planning.md``).  A
causal integration of them diverges from round-off within seconds; a non-causal (stable)
inversion is future work.  Such curves raise ``PlanningError``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numba import njit
from scipy.optimize import root

from ..errors import ConfigError, PlanningError
from ..models.kinematics import J1_rows, J2_inverse_apply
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

__all__ = ["FULL_RESIDUAL_EQUATIONS", "PLANTS", "FullTrim", "full_trim", "full_residuals", "screw_rate"]

PLANTS = ("paper", "full")
"""``plan(plant=...)``: ``"paper"`` = model (6); ``"full"`` = the vehicle's full plant (NPS AUV II, npsauv.m)."""

FULL_RESIDUAL_EQUATIONS = ("2", "4", "X", "Y", "Z", "K", "M", "N", "delta_r", "delta_s", "delta_bp", "delta_bs", "n")
"""Keys of ``PlanReport.residuals`` for ``plant="full"``: position (2) and attitude (4) kinematics, the six
force/moment equations of npsauv.m (surge X ... yaw N), the four fin servos and the shaft."""

_GROUPS = {
    "2": slice(6, 9),
    "4": slice(9, 12),
    "X": slice(0, 1),
    "Y": slice(1, 2),
    "Z": slice(2, 3),
    "K": slice(3, 4),
    "M": slice(4, 5),
    "N": slice(5, 6),
    "delta_r": slice(12, 13),
    "delta_s": slice(13, 14),
    "delta_bp": slice(14, 15),
    "delta_bs": slice(15, 16),
    "n": slice(16, 17),
}
_SCREW_RTOL = 1e-9
_TRIM_TOL = 1e-10
_RPM_SCALE = 1000.0  # the root solve works in krpm so that all unknowns are O(1)


@njit(cache=True)
def _rhs_rows(X: Any, UI: Any, P: Any, out: Any) -> int:  # pragma: no cover - compiled
    """npsauv_rhs_into() on each row of X (N, 17), UI (N, 5) -> out (N, 17); first bad row or -1."""
    for k in range(X.shape[0]):
        if npsauv_rhs_into(X[k], UI[k], P, out[k]) != STATUS_OK:
            return k
    return -1


def full_plant_params(vehicle: Vehicle, environment: Environment) -> NpsAuvParams:
    """``npsauv_params()`` with a message that names the planner option when the vehicle has no full plant."""
    try:
        return npsauv_params(vehicle, environment)
    except ConfigError as exc:
        raise ConfigError(
            f"plant='full' plans for the full NPS AUV II model (npsauv.m) and vehicle '{vehicle.name}' "
            f"cannot be used with it: {exc}"
        ) from None


def screw_rate(d: np.ndarray, t: np.ndarray) -> float:
    """Turn rate omega [rad/s] of a screw curve (vertical-axis helix or line at constant speed).

    A screw curve has c'(t) = Rz(omega t) c'(0): constant speed and climb, c'' = omega e_z x c',
    c''' = omega e_z x c''.  ``d`` (4, N, 3) are the curve's samples at ``t``.

    Raises
    ------
    PlanningError
        The curve is not a screw curve (the full plant's trim does not exist along it).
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
            f"plant='full': the curve is not a constant-speed helix about a vertical axis or a straight line "
            f"(it departs from one by {dev[i]:.3g} at t = {t[i]:.6g} s), and along such curves exact "
            "tracking of the full NPS AUV II is non-minimum phase (its zero dynamics have eigenvalues "
            "+8.2 1/s in pitch and +1.1 1/s in yaw, docs/planning.md): a causal reference diverges; plan it "
            "with plant='paper' (model (6)), or use a helix or a line at constant speed"
        )
    return omega


class FullTrim:
    """The full plant's trim along a screw curve: constant body velocities, attitude and actuators.

    Attributes
    ----------
    x0 : (17,) ndarray
        State at t = 0 (``FULL_STATE_LABELS``; position from the curve at t = 0).
    ui : (5,) ndarray
        Constant commands (``FULL_INPUT_LABELS``) = actuator states.
    omega : float
        psi_dot [rad/s].
    params : NpsAuvParams
    """

    def __init__(self, x0: np.ndarray, ui: np.ndarray, omega: float, params: NpsAuvParams) -> None:
        self.x0, self.ui, self.omega, self.params = x0, ui, omega, params

    def sample(self, curve_derivs: Callable[[np.ndarray], np.ndarray], t: np.ndarray) -> tuple[np.ndarray, ...]:
        """x (N, 17), x_dot (N, 17), ui (N, 5) at times ``t``: the screw motion of ``x0``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        d = curve_derivs(t)
        n = t.size
        X = np.repeat(self.x0[None, :], n, axis=0)
        Xd = np.zeros((n, 17))
        X[:, 6:9] = d[0]
        X[:, 11] = self.x0[11] + self.omega * t
        Xd[:, 6:9] = d[1]
        Xd[:, 11] = self.omega
        return X, Xd, np.repeat(self.ui[None, :], n, axis=0)

    def paper_feedforward(self, X: np.ndarray) -> np.ndarray:
        """(N, 4) ``[T, delta_r, delta_s, delta_b]``: fins from the actuator states and T the propeller's
        net force r2 Cd0 u_r^2 |prop| prop of npsauv.m (``models.npsauv.shaft_speed_from_thrust`` inverts it)."""
        P = self.params
        R = J1_rows(X[:, 9], X[:, 10], X[:, 11])
        uc = R[0][0] * P.Vc_x + R[1][0] * P.Vc_y + R[2][0] * P.Vc_z
        u_r = X[:, 0] - uc
        prop = P.k_adv * (X[:, 16] * 2.0 * math.pi / 60.0) / (u_r + PROP_EPS)
        T = P.r2 * P.Cd0 * u_r * u_r * np.abs(prop) * prop
        return np.column_stack([T, X[:, 12], X[:, 13], X[:, 14]])


def _trim_state(y: np.ndarray, V0: np.ndarray, c0: np.ndarray, chi0: float, omega: float) -> np.ndarray:
    phi, theta, dpsi, d_r, d_s, n_k = (float(a) for a in y)
    psi = chi0 + dpsi
    R = np.array(J1_rows(phi, theta, psi))
    x = np.zeros(17)
    x[0:3] = R.T @ V0
    x[3:6] = J2_inverse_apply(phi, theta, 0.0, 0.0, omega)
    x[6:9] = c0
    x[9:12] = (phi, theta, psi)
    x[12:17] = (d_r, d_s, -d_s, -d_s, n_k * _RPM_SCALE)
    return x


def full_trim(d0: np.ndarray, omega: float, params: NpsAuvParams) -> FullTrim:
    """Solve the full plant's trim along the screw curve whose samples at t = 0 are ``d0`` (4, 1, 3).

    Six equations nu_dot = 0 (``npsauv_rhs_into``, rows X ... N) in six unknowns (phi, theta,
    psi_0 - chi_0, delta_r, delta_s, n), delta_bp = delta_bs = -delta_s.  Solved with the actuator
    limits lifted, so that a trim beyond them is reported as such by the feasibility check.
    """
    V0, c0 = d0[1, 0], d0[0, 0]
    if omega != 0.0 and np.any(np.array([params.Vc_x, params.Vc_y, params.Vc_z]) != 0.0):
        raise PlanningError(
            "plant='full': a helix in a current is not a trim of the full plant (the water-relative velocity "
            "turns with the vehicle), and non-trim references of the full plant are non-minimum phase; "
            "plan it with plant='paper', or plan a straight line"
        )
    P = params._replace(fin_max=math.pi, n_max_rpm=1e9)
    chi0 = math.atan2(V0[1], V0[0])
    gamma0 = math.atan2(-V0[2], math.hypot(V0[0], V0[1]))
    out = np.empty(17)

    def f(y: np.ndarray) -> np.ndarray:
        x = _trim_state(y, V0, c0, chi0, omega)
        npsauv_rhs_into(x, x[12:17], P, out)
        return out[:6].copy()

    U = float(np.linalg.norm(V0))
    y0 = np.array([0.0, gamma0, 0.0, 0.0, 0.0, U / P.k_adv * 60.0 / (2.0 * math.pi) / _RPM_SCALE])
    sol = root(f, y0, method="hybr", options={"xtol": 1e-15})
    res = f(sol.x)
    if not np.all(np.isfinite(res)) or float(np.max(np.abs(res))) > _TRIM_TOL:
        raise PlanningError(
            f"plant='full': no trim of the full plant along the curve (residual {float(np.max(np.abs(res))):.3g}; "
            f"{sol.message}); the curve is too tight or too fast for the vehicle"
        )
    return FullTrim(
        _trim_state(sol.x, V0, c0, chi0, omega), _trim_state(sol.x, V0, c0, chi0, omega)[12:17], omega, params
    )


def full_residuals(X: np.ndarray, Xd: np.ndarray, UI: np.ndarray, P: NpsAuvParams, t: np.ndarray) -> dict[str, float]:
    """Max |x_dot - npsauv_rhs(x, ui)| over the samples for each of ``FULL_RESIDUAL_EQUATIONS``."""
    F = np.empty_like(X)
    bad = _rhs_rows(np.ascontiguousarray(X), np.ascontiguousarray(UI), P, F)
    if bad >= 0:
        raise PlanningError(
            f"plant='full': the full plant's propeller model is undefined at t = {t[bad]:.6g} s "
            f"(n = {X[bad, 16]:.6g} rpm, u = {X[bad, 0]:.6g} m/s: reverse thrust, Ct < -1); fly faster or slower"
        )
    diff = np.abs(Xd - F)
    return {k: float(np.max(diff[:, sl])) for k, sl in _GROUPS.items()}


def check_full_actuators(
    t: np.ndarray, X: np.ndarray, Xd: np.ndarray, UI: np.ndarray, vehicle: Vehicle
) -> dict[str, Any]:
    """Check the actuator envelope of the vehicle (fins, their rates, shaft speed); return the figures.

    Raises
    ------
    PlanningError
        A fin angle or command beyond the fin limit, a fin rate beyond the rate limit (if the vehicle
        has one), or a shaft speed or command beyond the shaft limit: the message names the time.
    """
    act, prop = vehicle.actuators, vehicle.propulsion
    assert prop is not None  # full_plant_params checked it
    fin_names = FULL_STATE_LABELS[12:16]
    fins = np.concatenate([np.abs(X[:, 12:16]), np.abs(UI[:, 0:4])], axis=1)
    i, j = np.unravel_index(int(np.argmax(fins)), fins.shape)
    if fins[i, j] > act.fin_limit_rad * (1.0 + 1e-12):
        name = fin_names[j % 4] + ("" if j < 4 else " command")
        raise PlanningError(
            f"plant='full': {name} = {math.degrees(fins[i, j]):.3f} deg at t = {t[i]:.6g} s exceeds the fin limit "
            f"{math.degrees(act.fin_limit_rad):.3g} deg; reduce the curvature or the speed"
        )
    rates = np.abs(Xd[:, 12:16])
    k, m = np.unravel_index(int(np.argmax(rates)), rates.shape)
    if act.fin_rate_limit_rad_s > 0.0 and rates[k, m] > act.fin_rate_limit_rad_s:
        raise PlanningError(
            f"plant='full': {fin_names[m]} rate {math.degrees(rates[k, m]):.3f} deg/s at t = {t[k]:.6g} s exceeds the "
            f"fin rate limit {math.degrees(act.fin_rate_limit_rad_s):.3g} deg/s; make the curve gentler"
        )
    shaft = np.maximum(np.abs(X[:, 16]), np.abs(UI[:, 4]))
    s = int(np.argmax(shaft))
    if shaft[s] > prop.max_speed_rpm * (1.0 + 1e-12):
        raise PlanningError(
            f"plant='full': shaft speed {shaft[s]:.1f} rpm at t = {t[s]:.6g} s exceeds the shaft limit "
            f"{prop.max_speed_rpm:g} rpm ({FULL_INPUT_LABELS[4]}); fly slower"
        )
    return {
        "max_abs_shaft_rpm": float(shaft[s]),
        "t_max_abs_shaft_s": float(t[s]),
        "shaft_limit_rpm": float(prop.max_speed_rpm),
        "max_abs_fin_rate_rad_s": float(rates[k, m]),
        "t_max_abs_fin_rate_s": float(t[k]),
        "fin_rate_limit_rad_s": float(act.fin_rate_limit_rad_s) if act.fin_rate_limit_rad_s > 0.0 else None,
    }
