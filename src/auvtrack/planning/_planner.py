"""The planner: curve -> 6-DOF reference consistent with model (6), with open-loop inputs.

Two constructions (``docs/planning.md`` has the derivations):

``mode="paper"`` (Sec. III.A, NOTES.md)
    The body frame is the flight-path frame Rz(chi) Ry(gamma) of the curve (it equals
    the Frenet frame of the paper's helix and, unlike the Frenet frame, is defined on
    straight lines and at inflection points) turned by the sideslip angle only,
    R_B = Rz(chi) Ry(gamma) Rz(-beta), beta = asin(v/U).  v, w are integrated from
    (6b), (6c); u = sqrt(U^2 - v^2 - w^2); nu_2 = Rz(beta) omega_F - (0, 0, beta_dot).
    Roll comes from the geometry alone, so (6d) and, through the attack angle, (2)
    are not satisfied; the report says by how much.

``mode="consistent"``
    The attitude and roll rate s = (phi, theta, psi, p) are integrated so that
    (2), (4), (6b), (6c), (6d) hold exactly: nu_1 = J1(eta2)^T c'(t); q, r solve the
    two equations (6b), (6c), which are affine in (q, r); eta2_dot = J2 nu_2 (4);
    p_dot from (6d).

In both modes T, delta_r, delta_s (delta_b = -delta_s) follow from (6a), (6f), (6e)
with the exact u_dot, q_dot, r_dot (dual numbers, so the curve's jerk enters).
The initial state is the quasi-steady state at t = 0 (the trim state for trim curves
such as the helix and the line); the transient that follows on non-trim curves is
part of the reference, which remains an exact solution of the equations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Callable, Mapping

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import root

from ..errors import ConfigError, PlanningError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.paper import INPUT_LABELS, STATE_LABELS, paper_params, paper_rhs, rudder_from_moment, stern_from_moment
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from . import _dual as D
from ._curves import Curve, Path, TimedPath
from ._model import euler_rates, model_rates, rotate_T, rotation
from ._timing import TimingLaw

__all__ = ["MODES", "Reference", "PlanReport", "plan", "RESIDUAL_EQUATIONS"]

MODES = ("paper", "consistent")
RESIDUAL_EQUATIONS = ("2", "4", "6a", "6b", "6c", "6d", "6e", "6f")
"""Keys of :attr:`PlanReport.residuals` (equation numbers of the paper)."""

_ODE_RTOL = 1e-12
_ODE_ATOL = 1e-13
_FD_STEP = 1e-3


# ----------------------------------------------------------------------------- geometry
def _flight_path(V, A):
    """Speed, heading and flight-path angle of the velocity, and their rates (generic).

    chi = atan2(Vy, Vx), gamma = atan2(-Vz, |V_h|) (positive climbing, NED).
    """
    Vx, Vy, Vz = V
    Ax, Ay, Az = A
    Vh2 = Vx * Vx + Vy * Vy
    Vh = D.sqrt(Vh2)
    U2 = Vh2 + Vz * Vz
    U = D.sqrt(U2)
    Udot = (Vx * Ax + Vy * Ay + Vz * Az) / U
    Vhdot = (Vx * Ax + Vy * Ay) / Vh
    chi = D.atan2(Vy, Vx)
    gamma = D.atan2(-1.0 * Vz, Vh)
    chidot = (Vx * Ay - Vy * Ax) / Vh2
    gammadot = (Vz * Vhdot - Az * Vh) / U2
    return U, Udot, chi, gamma, chidot, gammadot


def _frame_omega(gamma, chidot, gammadot):
    """Angular velocity of the flight-path frame Rz(chi) Ry(gamma) in its own axes."""
    return (-1.0 * D.sin(gamma) * chidot, gammadot, D.cos(gamma) * chidot)


# ----------------------------------------------------------------------------- paper mode
def _paper_kin(P, vw, V, A):
    """Paper construction (Sec. III.A): attitude = flight-path frame turned by the sideslip only.

    Returns a dict with nu (u, v, w), om (p, q, r), eta2 parts, the (6b) and (6c)
    accelerations vdot, wdot and the zero-input model rates.
    """
    v, w = vw
    U, Udot, chi, gam, chid, gamd = _flight_path(V, A)
    sb = v / U
    cb = D.sqrt(1.0 - sb * sb)
    u = D.sqrt(U * U - v * v - w * w)                   # |nu_1| = |c'| (Sec. III.A)
    cg, sg = D.cos(gam), D.sin(gam)
    w1, w2, w3 = _frame_omega(gam, chid, gamd)
    # nu_2 = Rz(beta) omega_F + (0, 0, -beta_dot), since R_B = R_F Rz(-beta)
    p = w1 * cb - w2 * sb
    q = w1 * sb + w2 * cb
    # r = w3 - beta_dot,  beta_dot = (vdot / U - v Udot / U^2) / cos(beta)  (affine in vdot)
    k = 1.0 / (U * cb)
    r0 = w3 + v * Udot / (U * U * cb)
    # Euler angles of Rz(chi) Ry(gamma) Rz(-beta) (zyx): psi = chi + dpsi
    phi = D.atan2(-1.0 * sg * sb, cg)
    theta = D.asin(sg * cb)
    dpsi = D.atan2(-1.0 * sb, cg * cb)
    R = rotation(phi, theta, chi + dpsi)
    nu = (u, v, w)
    # (6b) with r = r0 - k vdot: vdot = F0 + (F1 - F0) vdot
    F0 = model_rates(P, nu, (p, q, r0), R, phi, theta)[1]
    F1 = model_rates(P, nu, (p, q, r0 - k), R, phi, theta)[1]
    vdot = F0 / (1.0 - (F1 - F0))
    r = r0 - k * vdot
    rates = model_rates(P, nu, (p, q, r), R, phi, theta)
    return {"nu": nu, "om": (p, q, r), "phi": phi, "theta": theta, "dpsi": dpsi, "chi": chi,
            "vdot": vdot, "wdot": rates[2], "rates": rates, "R": R}


# ----------------------------------------------------------------------------- consistent mode
def _consistent_kin(P, s, V, A):
    """Complete construction: q, r from (6b), (6c) given s = (phi, theta, psi, p) and the curve.

    nu_1 = R^T c', nu_1_dot = R^T c'' - nu_2 x nu_1; (6b), (6c) are affine in (q, r),
    so three evaluations give the 2x2 system, solved by Cramer's rule.
    """
    phi, theta, psi, p = s
    R = rotation(phi, theta, psi)
    nu = rotate_T(R, V)
    a = rotate_T(R, A)
    u, v, w = nu

    def resid(q, r):
        rates = model_rates(P, nu, (p, q, r), R, phi, theta)
        kv = a[1] - (r * u - p * w)          # (R^T A - nu2 x nu1)_y
        kw = a[2] - (p * v - q * u)          # (R^T A - nu2 x nu1)_z
        return kv - rates[1], kw - rates[2]

    b0, c0 = resid(0.0, 0.0)
    bq, cq = resid(1.0, 0.0)
    br, cr = resid(0.0, 1.0)
    Mbq, Mcq, Mbr, Mcr = bq - b0, cq - c0, br - b0, cr - c0
    det = Mbq * Mcr - Mbr * Mcq
    q = (Mbr * c0 - Mcr * b0) / det
    r = (Mcq * b0 - Mbq * c0) / det
    om = (p, q, r)
    rates = model_rates(P, nu, om, R, phi, theta)
    return {"nu": nu, "om": om, "R": R, "rates": rates, "eta2dot": euler_rates(phi, theta, om)}


# ----------------------------------------------------------------------------- evaluation
def _curve_derivs(curve, t) -> np.ndarray:
    t = np.atleast_1d(np.asarray(t, dtype=float))
    d = np.asarray(curve.derivatives(t), dtype=float)
    if d.shape != (4, t.size, 3):
        raise PlanningError(f"curve.derivatives(t) must return shape (4, {t.size}, 3) (position, velocity, "
                            f"acceleration, jerk), got {d.shape}")
    return d


def _cols(d, k):
    return (d[k, :, 0], d[k, :, 1], d[k, :, 2])


def _dual_cols(d, k):
    return tuple(D.Dual(d[k, :, i], d[k + 1, :, i]) for i in range(3))


def _feedforward(P, nu, om, R, rates, udot, qdot, rdot):
    """T (6a), delta_r (6f), delta_s (6e) with delta_b = -delta_s making the reference exact."""
    ur = rates[6]
    T = (P.m - P.r3_Xudot) * (udot - rates[0])
    ds = stern_from_moment(P, ur, (P.Iy - P.r5_Mqdot) * (qdot - rates[4]))
    dr = rudder_from_moment(P, ur, (P.Iz - P.r5_Nrdot) * (rdot - rates[5]))
    return np.stack([T, dr, ds, -ds], axis=-1)


class _Evaluator:
    """Continuous evaluation of a plan: times (M,) -> state, state_dot (M, 12), feedforward (M, 4)."""

    def __init__(self, curve, params, mode, solution, t0, t1, chi_grid=None):
        self.curve, self.P, self.mode, self.sol = curve, params, mode, solution
        self.t0, self.t1 = t0, t1
        self.chi_grid = chi_grid  # (t, unwrapped chi) for the paper mode heading

    def _ode_state(self, t):
        y = self.sol(t)
        return y.reshape(y.shape[0], -1)

    def __call__(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        d = _curve_derivs(self.curve, t)
        y = self._ode_state(t)
        V, A = _cols(d, 1), _cols(d, 2)
        Vd, Ad = _dual_cols(d, 1), _dual_cols(d, 2)
        P = self.P
        if self.mode == "paper":
            k0 = _paper_kin(P, (y[0], y[1]), V, A)
            k = _paper_kin(P, (D.Dual(y[0], k0["vdot"]), D.Dual(y[1], k0["wdot"])), Vd, Ad)
            chi = k["chi"].v
            ref = np.interp(t, self.chi_grid[0], self.chi_grid[1]) if self.chi_grid is not None else chi
            chi = chi + 2.0 * np.pi * np.round((ref - chi) / (2.0 * np.pi))
            eta2 = (k["phi"].v, k["theta"].v, chi + k["dpsi"].v)
            eta2dot = (k["phi"].d, k["theta"].d, k["chi"].d + k["dpsi"].d)
        else:
            s = tuple(y[i] for i in range(4))
            k0 = _consistent_kin(P, s, V, A)
            sdot = (*k0["eta2dot"], k0["rates"][3])
            k = _consistent_kin(P, tuple(D.Dual(a, b) for a, b in zip(s, sdot)), Vd, Ad)
            eta2, eta2dot = s[:3], sdot[:3]
        nu = [D.value(x) for x in k["nu"]]
        nudot = [D.deriv(x) for x in k["nu"]]
        om = [D.value(x) for x in k["om"]]
        omdot = [D.deriv(x) for x in k["om"]]
        rates = [D.value(x) for x in k["rates"]]
        R = [[D.value(x) for x in row] for row in k["R"]]
        n = t.size
        bc = lambda x: np.broadcast_to(np.asarray(x, dtype=float), (n,))  # noqa: E731
        state = np.stack([bc(x) for x in (*nu, *om, *_cols(d, 0), *eta2)], axis=1)
        state_dot = np.stack([bc(x) for x in (*nudot, *omdot, *V, *eta2dot)], axis=1)
        ff = _feedforward(P, nu, om, R, [bc(x) for x in rates], nudot[0], omdot[1], omdot[2])
        return state, state_dot, ff


# ----------------------------------------------------------------------------- report and reference
@dataclass(frozen=True, slots=True, kw_only=True)
class PlanReport:
    """Feasibility and residual report of a plan over its whole horizon.

    Attributes
    ----------
    mode : str
    duration_s, dt_s : float
    n_samples : int
    initial_condition : str
        How the initial state (and hence the transient) was chosen.
    residuals : mapping str -> float
        Max over the samples of |state_dot - f(state, feedforward)| for each equation
        of :data:`RESIDUAL_EQUATIONS`, f from :func:`auvtrack.models.paper.paper_rhs`:
        (2) [m/s], (4) [rad/s], (6a)-(6c) [m/s^2], (6d)-(6f) [rad/s^2].
    state_dot_fd_error : float
        Max |state_dot - central difference of at(t)| (5-point, h = 1e-3 s) over interior samples:
        checks that state_dot is the time derivative of state.
    max_abs_thrust_N, t_max_abs_thrust_s, thrust_limit_N :
        Largest |T| [N], when, and the limit (None: not limited).
    max_abs_delta_r_rad, t_max_abs_delta_r_s, max_abs_delta_s_rad, t_max_abs_delta_s_s, fin_limit_rad :
        Rudder and stern-plane angles (|delta_b| = |delta_s|) against the fin limit.
    min_surge_m_s, t_min_surge_s, surge_limit_m_s :
        Smallest u and the required minimum.
    min_pitch_margin_rad, t_min_pitch_margin_s, pitch_margin_limit_rad :
        Closest approach of |theta| to 90 deg (pi/2 - max |theta|) and the required margin.
    heading_offset_rad : float
        psi(0) - chi(0): the heading minus the course of the curve at t = 0.
    """

    mode: str
    duration_s: float
    dt_s: float
    n_samples: int
    initial_condition: str
    residuals: Mapping[str, float]
    state_dot_fd_error: float
    max_abs_thrust_N: float
    t_max_abs_thrust_s: float
    thrust_limit_N: float | None
    max_abs_delta_r_rad: float
    t_max_abs_delta_r_s: float
    max_abs_delta_s_rad: float
    t_max_abs_delta_s_s: float
    fin_limit_rad: float
    min_surge_m_s: float
    t_min_surge_s: float
    surge_limit_m_s: float
    min_pitch_margin_rad: float
    t_min_pitch_margin_s: float
    pitch_margin_limit_rad: float
    heading_offset_rad: float

    def __post_init__(self):
        object.__setattr__(self, "residuals", MappingProxyType(dict(self.residuals)))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (floats, str, None); residuals keyed ``"(2)"``, ``"(6b)"``, ..."""
        out: dict[str, Any] = {}
        for name in self.__slots__:
            val = getattr(self, name)
            if name == "residuals":
                val = {f"({k})": float(v) for k, v in val.items()}
            elif isinstance(val, (float, np.floating)):
                val = float(val)
            out[name] = val
        return out


@dataclass(frozen=True, slots=True)
class Reference:
    """A planned 6-DOF reference sampled on a time grid, with continuous evaluation.

    Attributes
    ----------
    t : (N,) array [s]
    state : (N, 12) array
        ``STATE_LABELS`` order (u, v, w, p, q, r, x, y, z, phi, theta, psi) [m/s, rad/s, m, rad];
        psi is continuous (unwrapped).
    state_dot : (N, 12) array
        Exact time derivative of ``state``.
    feedforward : (N, 4) array
        ``[T, delta_r, delta_s, delta_b]`` [N, rad, rad, rad], delta_b = -delta_s: the open-loop
        inputs that make the reference a solution of model (6).
    mode : str
        ``"paper"`` or ``"consistent"``.
    report : PlanReport
    """

    t: np.ndarray
    state: np.ndarray
    state_dot: np.ndarray
    feedforward: np.ndarray
    mode: str
    report: PlanReport
    _evaluate: Callable = field(repr=False, compare=False)

    state_labels = STATE_LABELS
    input_labels = INPUT_LABELS

    def __post_init__(self):
        for name in ("t", "state", "state_dot", "feedforward"):
            arr = np.array(getattr(self, name), dtype=np.float64)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    def _check_times(self, t: np.ndarray) -> None:
        lo, hi = self.t[0], self.t[-1]
        tol = 1e-9 * max(1.0, hi - lo)
        bad = (t < lo - tol) | (t > hi + tol) | ~np.isfinite(t)
        if np.any(bad):
            raise PlanningError(f"t = {t[bad][0]!r} s is outside the planned horizon [{lo:g}, {hi:g}] s; "
                                "plan a longer duration")

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """State (12,), state_dot (12,), feedforward (4,) at any time ``t`` [s] in the horizon."""
        tt = np.array([float(t)])
        self._check_times(tt)
        # fast path on the grid (e.g. a zero-order-hold controller sampling at the plan's dt):
        # the stored rows are the same evaluation
        dt = self.report.dt_s
        i = int(round((tt[0] - self.t[0]) / dt))
        if 0 <= i < self.t.size and abs(tt[0] - self.t[i]) <= 1e-9 * dt:
            return self.state[i].copy(), self.state_dot[i].copy(), self.feedforward[i].copy()
        s, sd, ff = self._evaluate(np.clip(tt, self.t[0], self.t[-1]))
        return s[0], sd[0], ff[0]

    def sample(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised :meth:`at`: times (M,) -> state (M, 12), state_dot (M, 12), feedforward (M, 4)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        self._check_times(tt)
        return self._evaluate(np.clip(tt, self.t[0], self.t[-1]))

    def signal(self, name: str) -> np.ndarray:
        """A column of ``state`` or ``feedforward`` by label, (N,)."""
        if name in STATE_LABELS:
            return self.state[:, STATE_LABELS.index(name)]
        if name in INPUT_LABELS:
            return self.feedforward[:, INPUT_LABELS.index(name)]
        raise KeyError(f"unknown signal {name!r}; known: {', '.join(STATE_LABELS + INPUT_LABELS)}")


# ----------------------------------------------------------------------------- checks
def _where(t, pos) -> str:
    return f"t = {t:.6g} s (x, y, z = {pos[0]:.4g}, {pos[1]:.4g}, {pos[2]:.4g} m)"


def _check_curve(curve, t, pitch_margin_rad, min_surge_m_s):
    """Sample the curve on the grid and its midpoints; raise PlanningError for unusable curves."""
    dt = t[1] - t[0]
    tf = np.linspace(t[0], t[-1], 2 * (t.size - 1) + 1)
    d = _curve_derivs(curve, tf)
    finite = np.all(np.isfinite(d), axis=(0, 2))
    if not np.all(finite):
        i = int(np.argmin(finite))
        raise PlanningError(f"the curve returns NaN or inf at t = {tf[i]:.6g} s; check its parameters")
    V = d[1]
    U = np.linalg.norm(V, axis=1)
    i = int(np.argmin(U))
    if U[i] <= min_surge_m_s:
        raise PlanningError(
            f"the curve's speed |c'(t)| = {U[i]:.4g} m/s at {_where(tf[i], d[0, i])} is not above the minimum surge "
            f"speed {min_surge_m_s:g} m/s; model (6) and the fin feedforward need u > 0: keep the vehicle moving")
    gam = np.arctan2(-V[:, 2], np.hypot(V[:, 0], V[:, 1]))
    i = int(np.argmax(np.abs(gam)))
    if math.pi / 2 - abs(gam[i]) < pitch_margin_rad:
        raise PlanningError(
            f"the curve's flight-path angle reaches {math.degrees(gam[i]):.3f} deg at {_where(tf[i], d[0, i])}, "
            f"within {math.degrees(pitch_margin_rad):.3g} deg of +/-90 deg where the Euler kinematics (5) are "
            "singular; make the dive or climb shallower")
    # jerk continuity: a jump shows as a midpoint far from the mean of the ends
    J = d[3]
    jdef = np.linalg.norm(J[1::2] - 0.5 * (J[0:-1:2] + J[2::2]), axis=1)
    jscale = np.max(np.linalg.norm(J, axis=1))
    j = int(np.argmax(jdef))
    if jscale > 0 and jdef[j] > 0.02 * jscale:
        raise PlanningError(
            f"the curve is not smooth enough: its jerk is discontinuous (or varies faster than dt) near {_where(tf[2 * j + 1], d[0, 2 * j + 1])}: "
            f"jump {jdef[j]:.3g} m/s^3; the feedforward needs a C^3 curve: smooth the curve (or reduce dt)")
    # derivative consistency (Simpson on each step) for position, velocity, acceleration.  The jerk of a
    # C^3 curve may have kinks (e.g. at the end of a speed ramp), where Simpson's rule is only O(dt^2)
    # accurate: hence the looser tolerance on the last check; a jump of c'' still fails it.
    names = ("position", "velocity", "acceleration", "jerk")
    for k, rtol in enumerate((1e-5, 1e-5, 1e-2)):
        lo, mid, hi = d[k + 1, 0:-1:2], d[k + 1, 1::2], d[k + 1, 2::2]
        simpson = dt / 6.0 * (lo + 4.0 * mid + hi)
        defect = np.linalg.norm(d[k, 2::2] - d[k, 0:-2:2] - simpson, axis=1)
        scale = dt * np.max(np.linalg.norm(d[k + 1], axis=1)) + 1e-12 * (1.0 + np.max(np.abs(d[k])))
        j = int(np.argmax(defect))
        if defect[j] > rtol * scale:
            raise PlanningError(
                f"the curve is not smooth enough or its derivatives are inconsistent: the change of the {names[k]} "
                f"over [{tf[2 * j]:.6g}, {tf[2 * j + 2]:.6g}] s differs from the integral of the {names[k + 1]} "
                f"by {defect[j]:.3g} (tolerance {rtol * scale:.3g}); the planner needs a C^3 curve with exact "
                "derivatives (position, velocity, acceleration, jerk)")
    return d


def _check_feasible(ref_t, state, ff, fin_limit, pitch_margin, min_surge, thrust_limit):
    pos = state[:, 6:9]
    bad = ~np.all(np.isfinite(state), axis=1) | ~np.all(np.isfinite(ff), axis=1)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise PlanningError(f"the reference becomes NaN or inf at t = {ref_t[i]:.6g} s; the curve is not flyable there")
    u = state[:, 0]
    i = int(np.argmin(u))
    if u[i] <= min_surge:
        raise PlanningError(f"surge speed u = {u[i]:.4g} m/s at {_where(ref_t[i], pos[i])} is not above the minimum "
                            f"{min_surge:g} m/s (the paper assumes u != 0); fly faster or with less sideslip")
    th = state[:, 10]
    i = int(np.argmax(np.abs(th)))
    if math.pi / 2 - abs(th[i]) < pitch_margin:
        raise PlanningError(f"pitch theta = {math.degrees(th[i]):.3f} deg at {_where(ref_t[i], pos[i])} is within "
                            f"{math.degrees(pitch_margin):.3g} deg of +/-90 deg (J2 (5) singular); make the curve shallower")
    for col, name, eq in ((1, "rudder delta_r", "(6f)"), (2, "stern plane delta_s", "(6e)")):
        i = int(np.argmax(np.abs(ff[:, col])))
        if abs(ff[i, col]) > fin_limit:
            raise PlanningError(
                f"{name} = {math.degrees(ff[i, col]):.2f} deg needed by {eq} at {_where(ref_t[i], pos[i])} exceeds "
                f"the fin limit {math.degrees(fin_limit):.3g} deg; reduce the curvature or the rate of change of "
                "curvature there, change the speed, or raise fin_limit_rad")
    if thrust_limit is not None:
        i = int(np.argmax(np.abs(ff[:, 0])))
        if abs(ff[i, 0]) > thrust_limit:
            raise PlanningError(f"thrust T = {ff[i, 0]:.4g} N needed by (6a) at {_where(ref_t[i], pos[i])} exceeds the "
                                f"limit {thrust_limit:g} N; reduce the speed or the acceleration, or raise thrust_limit_N")


# ----------------------------------------------------------------------------- initial conditions
def _paper_initial(P, d0):
    V, A = _cols(d0, 1), _cols(d0, 2)

    def f(x):
        k = _paper_kin(P, (np.array([x[0]]), np.array([x[1]])), V, A)
        return np.array([k["vdot"][0], k["wdot"][0]])

    sol = root(f, np.zeros(2), method="hybr", options={"xtol": 1e-15})
    res = f(sol.x)
    if not np.all(np.isfinite(res)) or np.max(np.abs(res)) > 1e-11:
        raise PlanningError(f"no quasi-steady sway/heave state (6b), (6c) at t = 0 (residual {np.max(np.abs(res)):.3g}; "
                            f"{sol.message}); start the curve on a gentler segment")
    return sol.x


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _consistent_initial(P, d0):
    """(phi, theta, psi, p) at t = 0 with the attitude stationary relative to the flight-path frame.

    Equations: nu_2 = R_rel^T omega_F (3), p_dot = 0 from (6d) (1); R_rel = R_F^T R_B.
    For a trim curve (helix, line) this is the trim state.
    """
    V, A = _cols(d0, 1), _cols(d0, 2)
    _, _, chi, gam, chid, gamd = (float(np.asarray(x).ravel()[0]) for x in _flight_path(V, A))
    RF = _rz(chi) @ _ry(gam)
    wF = np.array([-math.sin(gam) * chid, gamd, math.cos(gam) * chid])

    def f(x):
        s = (np.array([x[0]]), np.array([x[1]]), np.array([chi + x[2]]), np.array([x[3]]))
        k = _consistent_kin(P, s, V, A)
        RB = np.array([[float(e[0]) for e in row] for row in k["R"]])
        target = (RF.T @ RB).T @ wF
        om = np.array([float(e[0]) for e in k["om"]])
        return np.concatenate([om - target, [float(k["rates"][3][0])]])

    x0 = np.array([0.0, gam, 0.0, wF[0]])
    sol = root(f, x0, method="hybr", options={"xtol": 1e-15})
    res = f(sol.x)
    if not np.all(np.isfinite(res)) or np.max(np.abs(res)) > 1e-11:
        raise PlanningError(f"no quasi-steady attitude (6b)-(6d) at t = 0 (residual {np.max(np.abs(res)):.3g}; "
                            f"{sol.message}); start the curve on a gentler segment")
    return np.array([sol.x[0], sol.x[1], chi + sol.x[2], sol.x[3]])


# ----------------------------------------------------------------------------- plan
def _integrate(rhs, y0, t1, mode):
    try:
        sol = solve_ivp(rhs, (0.0, t1), y0, method="DOP853", rtol=_ODE_RTOL, atol=_ODE_ATOL, dense_output=True)
    except (FloatingPointError, ZeroDivisionError) as exc:  # pragma: no cover - defensive
        raise PlanningError(f"{mode} planning ODE failed: {exc}") from None
    if sol.status != 0 or not np.all(np.isfinite(sol.y)):
        tf = sol.t[-1] if sol.t.size else 0.0
        raise PlanningError(f"the {mode} planning ODE (unactuated sway/heave/roll dynamics) failed at t = {tf:.6g} s: "
                            f"{sol.message}; the curve is not flyable there (too tight or too fast)")
    return sol.sol


def _fd_error(evaluate, t, state_dot):
    h = _FD_STEP
    inner = np.flatnonzero((t - 2 * h >= t[0]) & (t + 2 * h <= t[-1]))
    if inner.size == 0:
        return 0.0
    ti = t[inner]
    f = {k: evaluate(ti + k * h)[0] for k in (-2, -1, 1, 2)}
    fd = (f[-2] - 8.0 * f[-1] + 8.0 * f[1] - f[2]) / (12.0 * h)
    return float(np.max(np.abs(fd - state_dot[inner])))


def plan(curve: Curve | Path, *, mode: str = "paper", duration: float, dt: float,
         vehicle: Vehicle | None = None, environment: Environment | None = None,
         timing: TimingLaw | None = None, fin_limit_rad: float | None = None,
         pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD, min_surge_m_s: float = 0.1,
         thrust_limit_N: float | None = None) -> Reference:
    """Plan a 6-DOF reference for model (6) along a curve (Sec. III.A).

    Parameters
    ----------
    curve : Curve or Path
        A timed curve (``derivatives(t) -> (4, N, 3)``) or an arc-length path
        (``path_derivatives(s)``, ``length_m``) together with ``timing``.
    mode : {"paper", "consistent"}
        The paper's construction or the complete one (module docstring).
    duration : float
        Horizon [s], a multiple of ``dt``; the grid is t = 0, dt, ..., duration.
    dt : float
        Sampling step [s] of the stored grid (the reference is continuous, see ``Reference.at``).
    vehicle, environment : optional
        Defaults ``load_vehicle("nps-auv-ii-paper")``, ``load_environment("paper")`` (rho = 1000).
    timing : TimingLaw, optional
        Required for a Path, forbidden for a timed Curve.
    fin_limit_rad : float, optional
        Fin limit [rad]; default the vehicle's (30 deg for the paper vehicle).
    pitch_margin_rad : float
        Required closest approach of |theta| to 90 deg [rad].
    min_surge_m_s : float
        Required minimum surge speed u [m/s].
    thrust_limit_N : float, optional
        Limit on |T| [N]; None = not limited.

    Returns
    -------
    Reference

    Raises
    ------
    PlanningError
        The curve cannot be flown (fins beyond limits, u too small, theta near 90 deg,
        not C^3): the message says where and why.
    ConfigError
        Bad arguments.
    """
    if mode not in MODES:
        raise ConfigError(f"mode = {mode!r} is not one of {list(MODES)}")
    for name, val in (("duration", duration), ("dt", dt)):
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
            raise ConfigError(f"{name} must be a finite number > 0 s, got {val!r}")
    n = int(round(duration / dt))
    if n < 2 or abs(n * dt - duration) > 1e-9 * max(1.0, duration):
        raise ConfigError(f"duration = {duration!r} s must be a multiple (>= 2) of dt = {dt!r} s; "
                          f"e.g. duration = {max(2, n) * dt:g} s")
    if isinstance(curve, Path) and not hasattr(curve, "derivatives"):
        if timing is None:
            raise ConfigError(f"{type(curve).__name__} is a path parametrised by arc length: give a timing law, "
                              "e.g. timing=ConstantSpeed(speed_m_s=1.5)")
        curve = TimedPath(curve, timing)
    elif timing is not None:
        raise ConfigError(f"{type(curve).__name__} has its own timing; timing= is only for arc-length paths")
    if not callable(getattr(curve, "derivatives", None)):
        raise ConfigError(f"curve must have a derivatives(t) method returning (4, N, 3) or be a Path; "
                          f"got {type(curve).__name__}")
    vehicle = load_vehicle("nps-auv-ii-paper") if vehicle is None else vehicle
    environment = load_environment("paper") if environment is None else environment
    P = paper_params(vehicle, environment)
    fin_limit = vehicle.actuators.fin_limit_rad if fin_limit_rad is None else float(fin_limit_rad)
    if not (0 < fin_limit <= math.pi / 2):
        raise ConfigError(f"fin_limit_rad must be in (0, pi/2], got {fin_limit!r}")
    if not (0 <= pitch_margin_rad < math.pi / 2):
        raise ConfigError(f"pitch_margin_rad must be in [0, pi/2), got {pitch_margin_rad!r}")

    t = np.arange(n + 1) * dt
    t[-1] = duration
    dfine = _check_curve(curve, t, pitch_margin_rad, min_surge_m_s)
    d0 = dfine[:, :1]

    if mode == "paper":
        y0 = _paper_initial(P, d0)
        ic = "quasi-steady sway/heave at t = 0: vdot = wdot = 0 in (6b), (6c) (the trim state on trim curves)"

        def rhs(tt, y):
            d = _curve_derivs(curve, tt)
            k = _paper_kin(P, (y[0:1], y[1:2]), _cols(d, 1), _cols(d, 2))
            return np.array([k["vdot"][0], k["wdot"][0]])
    else:
        y0 = _consistent_initial(P, d0)
        ic = ("quasi-steady at t = 0: attitude stationary relative to the flight-path frame and p_dot = 0 "
              "(the trim state on trim curves)")

        def rhs(tt, y):
            d = _curve_derivs(curve, tt)
            k = _consistent_kin(P, tuple(y[i:i + 1] for i in range(4)), _cols(d, 1), _cols(d, 2))
            return np.array([k["eta2dot"][0][0], k["eta2dot"][1][0], k["eta2dot"][2][0], k["rates"][3][0]])

    ydot0 = rhs(0.0, y0)
    if not np.all(np.isfinite(ydot0)):
        raise PlanningError(f"the {mode} planning equations are singular at t = 0 (u = 0?); check the curve")
    sol = _integrate(rhs, y0, duration, mode)
    chi_grid = None
    if mode == "paper":
        Vg = dfine[1, ::2]
        chi_grid = (t, np.unwrap(np.arctan2(Vg[:, 1], Vg[:, 0])))
    evaluate = _Evaluator(curve, P, mode, sol, 0.0, duration, chi_grid)
    state, state_dot, ff = evaluate(t)
    _check_feasible(t, state, ff, fin_limit, pitch_margin_rad, min_surge_m_s, thrust_limit_N)

    # residuals against the model's own implementation, paper_rhs
    f = np.array([paper_rhs(ti, si, ui, P) for ti, si, ui in zip(t, state, ff)])
    diff = np.abs(state_dot - f)
    groups = {"2": slice(6, 9), "4": slice(9, 12), "6a": slice(0, 1), "6b": slice(1, 2), "6c": slice(2, 3),
              "6d": slice(3, 4), "6e": slice(4, 5), "6f": slice(5, 6)}
    residuals = {k: float(np.max(diff[:, sl])) for k, sl in groups.items()}

    def arg(a, fn):
        i = int(fn(a))
        return float(a[i]), float(t[i])

    mT, tT = arg(np.abs(ff[:, 0]), np.argmax)
    mr, tr = arg(np.abs(ff[:, 1]), np.argmax)
    ms, ts = arg(np.abs(ff[:, 2]), np.argmax)
    mu, tu = arg(state[:, 0], np.argmin)
    mp, tp = arg(math.pi / 2 - np.abs(state[:, 10]), np.argmin)
    V0 = dfine[1, 0]
    report = PlanReport(
        mode=mode, duration_s=float(duration), dt_s=float(dt), n_samples=int(t.size), initial_condition=ic,
        residuals=residuals, state_dot_fd_error=_fd_error(evaluate, t, state_dot),
        max_abs_thrust_N=mT, t_max_abs_thrust_s=tT, thrust_limit_N=thrust_limit_N,
        max_abs_delta_r_rad=mr, t_max_abs_delta_r_s=tr, max_abs_delta_s_rad=ms, t_max_abs_delta_s_s=ts,
        fin_limit_rad=fin_limit, min_surge_m_s=mu, t_min_surge_s=tu, surge_limit_m_s=float(min_surge_m_s),
        min_pitch_margin_rad=mp, t_min_pitch_margin_s=tp, pitch_margin_limit_rad=float(pitch_margin_rad),
        heading_offset_rad=float((state[0, 11] - math.atan2(V0[1], V0[0]) + math.pi) % (2 * math.pi) - math.pi),
    )
    return Reference(t=t, state=state, state_dot=state_dot, feedforward=ff, mode=mode, report=report,
                     _evaluate=evaluate)
