"""The planner: curve -> 6-DOF reference consistent with model (6), with open-loop inputs.

Two constructions (``docs/planning.md`` has the derivations):

``mode="paper"`` (Sec. III.A; docs/errata.md section 3)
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
from typing import Any

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from ..errors import ConfigError, PlanningError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from ..models.paper import paper_params, paper_rhs_into
from ..vehicles import AnyVehicle, Environment, Vehicle, default_full_vehicle, default_vehicle, load_vehicle
from . import _compiled, _kernels
from . import _dual as D
from ._checks import _check_curve, _check_feasible, grid_samples
from ._checks import fd_error as _fd_error
from ._curves import Curve, Path, TimedPath
from ._full import (
    FULL_RESIDUAL_EQUATIONS,
    PLANTS,
    check_full_actuators,
    full_default_environment,
    full_fin_limit,
    full_plant_params,
    full_residuals,
    full_trim,
    screw_rate,
)
from ._modes import (
    _cols,
    _consistent_initial,
    _consistent_kin,
    _curve_derivs,
    _dual_cols,
    _paper_initial,
    _paper_kin,
    feedforward_core,
)
from ._reference import RESIDUAL_EQUATIONS, PlanReport, Reference
from ._timing import TimingLaw

__all__ = [
    "MODES",
    "PLANTS",
    "Reference",
    "PlanReport",
    "plan",
    "RESIDUAL_EQUATIONS",
    "FULL_RESIDUAL_EQUATIONS",
    "DEFAULT_PLAN_MIN_SURGE_M_S",
]

DEFAULT_PLAN_MIN_SURGE_M_S = 0.1
"""The planner refuses a reference whose surge speed falls to this [m/s] (the one default; scenarios use it)."""

MODES = ("paper", "consistent")

_ODE_RTOL = 1e-12
_ODE_ATOL = 1e-13


# ----------------------------------------------------------------------------- evaluation
def _feedforward(P: Any, nu: Any, om: Any, R: Any, rates: Any, udot: Any, qdot: Any, rdot: Any) -> Any:
    """T (6a), delta_r (6f), delta_s (6e) with delta_b = -delta_s making the reference exact."""
    T, dr, ds = feedforward_core(P, rates, udot, qdot, rdot)
    return np.stack([T, dr, ds, -ds], axis=-1)


class _Evaluator:
    """Continuous evaluation of a plan: times (M,) -> state, state_dot (M, 12), feedforward (M, 4)."""

    def __init__(
        self, curve: Any, params: Any, mode: Any, solution: Any, t0: Any, t1: Any, chi_grid: Any = None
    ) -> None:
        self.curve, self.P, self.mode, self.sol = curve, params, mode, solution
        self.t0, self.t1 = t0, t1
        self.chi_grid = chi_grid  # (t, unwrapped chi) for the paper mode heading
        self.compiled = False  # consistent mode: planning._compiled instead of dual numbers

    def _ode_state(self, t: Any) -> Any:
        y = self.sol(t)
        return y.reshape(y.shape[0], -1)

    def __call__(self, t: Any) -> Any:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        d = _curve_derivs(self.curve, t)
        y = self._ode_state(t)
        if self.compiled:
            return _compiled.consistent_evaluate(self.P, y.T, d)[:3]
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

        def bc(x: Any) -> np.ndarray:
            return np.broadcast_to(np.asarray(x, dtype=float), (n,))

        state = np.stack([bc(x) for x in (*nu, *om, *_cols(d, 0), *eta2)], axis=1)
        state_dot = np.stack([bc(x) for x in (*nudot, *omdot, *V, *eta2dot)], axis=1)
        ff = _feedforward(P, nu, om, R, [bc(x) for x in rates], nudot[0], omdot[1], omdot[2])
        return state, state_dot, ff


# ----------------------------------------------------------------------------- plan
@njit(cache=True)
def _paper_rhs_rows(X: Any, TAU: Any, P: Any, out: Any) -> None:  # pragma: no cover - compiled
    """``paper_rhs_into()`` (the one source of model (6)) on each row: X (N, 12), TAU (N, 4) -> out (N, 12)."""
    for k in range(X.shape[0]):
        paper_rhs_into(X[k], TAU[k], P, out[k])


def _integrate(rhs: Any, y0: Any, t1: Any, mode: Any) -> Any:
    try:
        sol = solve_ivp(rhs, (0.0, t1), y0, method="DOP853", rtol=_ODE_RTOL, atol=_ODE_ATOL, dense_output=True)
    except (FloatingPointError, ZeroDivisionError) as exc:  # pragma: no cover - defensive
        raise PlanningError(f"{mode} planning ODE failed: {exc}") from None
    if sol.status != 0 or not np.all(np.isfinite(sol.y)):
        tf = sol.t[-1] if sol.t.size else 0.0
        raise PlanningError(
            f"the {mode} planning ODE (unactuated sway/heave/roll dynamics) failed at t = {tf:.6g} s: "
            f"{sol.message}; the curve is not flyable there (too tight or too fast)"
        )
    return sol.sol


def _grid(mode: str, plant: str, duration: float, dt: float) -> np.ndarray:
    """Check mode, plant, duration and dt; the grid t = 0, dt, ..., duration."""
    if mode not in MODES:
        raise ConfigError(f"mode = {mode!r} is not one of {list(MODES)}")
    if plant not in PLANTS:
        raise ConfigError(f"plant = {plant!r} is not one of {list(PLANTS)}")
    if plant == "full" and mode != "consistent":
        raise ConfigError("plant='full' plans a reference consistent with the full plant: use mode='consistent'")
    for name, val in (("duration", duration), ("dt", dt)):
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
            raise ConfigError(f"{name} must be a finite number > 0 s, got {val!r}")
    n = int(round(duration / dt))
    if n < 2 or abs(n * dt - duration) > 1e-9 * max(1.0, duration):
        raise ConfigError(
            f"duration = {duration!r} s must be a multiple (>= 2) of dt = {dt!r} s; "
            f"e.g. duration = {max(2, n) * dt:g} s"
        )
    t = np.arange(n + 1) * dt
    t[-1] = duration
    return t


def _timed_curve(curve: Any, timing: TimingLaw | None) -> Any:
    if isinstance(curve, Path) and not hasattr(curve, "derivatives"):
        if timing is None:
            raise ConfigError(
                f"{type(curve).__name__} is a path parametrised by arc length: give a timing law, "
                "e.g. timing=ConstantSpeed(speed_m_s=1.5)"
            )
        curve = TimedPath(curve, timing)
    elif timing is not None:
        raise ConfigError(f"{type(curve).__name__} has its own timing; timing= is only for arc-length paths")
    if not callable(getattr(curve, "derivatives", None)):
        raise ConfigError(
            f"curve must have a derivatives(t) method returning (4, N, 3) or be a Path; got {type(curve).__name__}"
        )
    return curve


def _solve(curve: Any, P: Any, mode: str, dfine: Any, t: np.ndarray, current: Any, compiled: bool) -> tuple[Any, str]:
    """Initial state and the planning ODE of ``mode``, integrated on the grid t: (dense solution, initial-condition
    text); compiled consistent mode: a ``planning._kernels.ConsistentSolution`` (the evaluator itself) if it
    meets the accuracy contract, else the adaptive DOP853 solution as on the Python path."""
    d0 = dfine[:, :1]
    if mode == "paper":
        y0 = _paper_initial(P, d0)
        ic = "quasi-steady sway/heave at t = 0: vdot = wdot = 0 in (6b), (6c) (the trim state on trim curves)"

        def rhs(tt: Any, y: Any) -> Any:
            d = _curve_derivs(curve, tt)
            k = _paper_kin(P, (y[0:1], y[1:2]), _cols(d, 1), _cols(d, 2))
            return np.array([k["vdot"][0], k["wdot"][0]])
    else:
        y0 = _consistent_initial(P, d0, current)
        ic = (
            "quasi-steady at t = 0: attitude stationary relative to the flight-path frame of the velocity "
            "relative to the water, and p_dot = 0 (the trim state on trim curves)"
        )

        def rhs(tt: Any, y: Any) -> Any:
            d = _curve_derivs(curve, tt)
            if compiled:
                return _compiled.consistent_rhs(P, y, d[1, 0], d[2, 0])
            k = _consistent_kin(P, tuple(y[i : i + 1] for i in range(4)), _cols(d, 1), _cols(d, 2))
            return np.array([k["eta2dot"][0][0], k["eta2dot"][1][0], k["eta2dot"][2][0], k["rates"][3][0]])

    ydot0 = rhs(0.0, y0)
    if not np.all(np.isfinite(ydot0)):
        raise PlanningError(f"the {mode} planning equations are singular at t = 0 (u = 0?); check the curve")
    if compiled:
        fast = _kernels.integrate(curve, P, y0, t, _ODE_RTOL, _ODE_ATOL, grid_samples(t, dfine))
        if fast is not None:
            return fast, ic
    return _integrate(rhs, y0, float(t[-1]), mode), ic


def _paper_residuals(state: np.ndarray, state_dot: np.ndarray, ff: np.ndarray, P: Any) -> dict[str, float]:
    """Max |state_dot - paper_rhs(state, feedforward)| per equation, against the model's own source."""
    f = np.empty_like(state)
    _paper_rhs_rows(np.ascontiguousarray(state), np.ascontiguousarray(ff), P, f)
    diff = np.abs(state_dot - f)
    groups = {
        "2": slice(6, 9),
        "4": slice(9, 12),
        "6a": slice(0, 1),
        "6b": slice(1, 2),
        "6c": slice(2, 3),
        "6d": slice(3, 4),
        "6e": slice(4, 5),
        "6f": slice(5, 6),
    }
    return {k: float(np.max(diff[:, sl])) for k, sl in groups.items()}


def _report(
    t: np.ndarray, state: np.ndarray, ff: np.ndarray, dfine: np.ndarray, fd_error: float, **fields: Any
) -> PlanReport:
    """The PlanReport: extremes of the inputs and of u and theta with their times, plus ``fields``."""

    def arg(a: Any, fn: Any) -> Any:
        i = int(fn(a))
        return float(a[i]), float(t[i])

    mT, tT = arg(np.abs(ff[:, 0]), np.argmax)
    mr, tr = arg(np.abs(ff[:, 1]), np.argmax)
    ms, ts = arg(np.abs(ff[:, 2]), np.argmax)
    mu, tu = arg(state[:, 0], np.argmin)
    mp, tp = arg(math.pi / 2 - np.abs(state[:, 10]), np.argmin)
    V0 = dfine[1, 0]
    return PlanReport(
        n_samples=int(t.size),
        state_dot_fd_error=fd_error,
        max_abs_thrust_N=mT,
        t_max_abs_thrust_s=tT,
        max_abs_delta_r_rad=mr,
        t_max_abs_delta_r_s=tr,
        max_abs_delta_s_rad=ms,
        t_max_abs_delta_s_s=ts,
        min_surge_m_s=mu,
        t_min_surge_s=tu,
        min_pitch_margin_rad=mp,
        t_min_pitch_margin_s=tp,
        heading_offset_rad=float((state[0, 11] - math.atan2(V0[1], V0[0]) + math.pi) % (2 * math.pi) - math.pi),
        **fields,
    )


def _plan_full(
    curve: Any, t: np.ndarray, dfine: np.ndarray, vehicle: Any, environment: Environment, limits: dict[str, Any]
) -> Reference:
    """``plant="full"``: the full plant's trim along a screw curve (``planning._full``)."""
    PF = full_plant_params(vehicle, environment)
    trim = full_trim(dfine[:, :1], screw_rate(dfine, np.linspace(t[0], t[-1], dfine.shape[1])), PF)

    def evaluate(tt: Any) -> Any:
        X, Xd, _ = trim.sample(lambda s: _curve_derivs(curve, s), tt)
        return X[:, :12], Xd[:, :12], trim.paper_feedforward(X)

    X, Xd, UI = trim.sample(lambda s: _curve_derivs(curve, s), t)
    state, state_dot, ff = X[:, :12], Xd[:, :12], trim.paper_feedforward(X)
    actuators = check_full_actuators(t, X, Xd, UI, vehicle)  # the plant's own envelope first
    _check_feasible(
        t, state, ff, limits["fin_limit_rad"], limits["pitch_margin_limit_rad"], limits["surge_limit_m_s"], None
    )
    report = _report(
        t,
        state,
        ff,
        dfine,
        _fd_error(evaluate, t, state_dot),
        mode="consistent",
        plant="full",
        initial_condition="the full plant's trim along the screw curve (nu_dot = 0, actuator states = commands)",
        residuals=full_residuals(X, Xd, UI, PF, t),
        actuators=actuators,
        **limits,
    )
    return Reference(
        t=t,
        state=state,
        state_dot=state_dot,
        feedforward=ff,
        mode="consistent",
        report=report,
        _evaluate=evaluate,
        plant="full",
        plant_state=X,
        plant_state_dot=Xd,
        plant_inputs=UI,
    )


def _plan_paper(
    curve: Any,
    t: np.ndarray,
    dfine: np.ndarray,
    mode: str,
    vehicle: Vehicle,
    environment: Environment,
    limits: dict[str, Any],
    thrust_limit_N: float | None,
    numba: bool,
) -> Reference:
    """``plant="paper"``: integrate the planning ODE of ``mode`` and evaluate the reference on the grid."""
    duration = float(t[-1])
    fin_limit, pitch_margin_rad, min_surge_m_s = (
        limits["fin_limit_rad"],
        limits["pitch_margin_limit_rad"],
        limits["surge_limit_m_s"],
    )
    P = paper_params(vehicle, environment)
    compiled = numba and mode == "consistent"
    sol, ic = _solve(curve, P, mode, dfine, t, environment.current_ned_m_s, compiled)
    chi_grid = None
    if mode == "paper":
        Vg = dfine[1, ::2]
        chi_grid = (t, np.unwrap(np.arctan2(Vg[:, 1], Vg[:, 0])))
    if isinstance(sol, _kernels.ConsistentSolution):
        evaluate: Any = sol
    else:
        evaluate = _Evaluator(curve, P, mode, sol, 0.0, duration, chi_grid)
        evaluate.compiled = compiled
    state, state_dot, ff = evaluate(t)
    _check_feasible(t, state, ff, fin_limit, pitch_margin_rad, min_surge_m_s, thrust_limit_N)
    report = _report(
        t,
        state,
        ff,
        dfine,
        _fd_error(evaluate, t, state_dot),
        mode=mode,
        initial_condition=ic,
        residuals=_paper_residuals(state, state_dot, ff, P),
        thrust_limit_N=thrust_limit_N,
        **limits,
    )
    return Reference(
        t=t, state=state, state_dot=state_dot, feedforward=ff, mode=mode, report=report, _evaluate=evaluate
    )


def _defaults(
    plant: str, vehicle: AnyVehicle | None, environment: Environment | None, fin_limit_rad: Any, pitch_margin_rad: Any
) -> tuple[Any, Environment, float]:
    """Default vehicle and water of the plant; the fin limit; range checks of the limits."""
    if vehicle is None:  # the defaults are data: auvtrack.vehicles.registry.DEFAULT_VEHICLES
        vehicle = load_vehicle(default_vehicle() if plant == "paper" else default_full_vehicle())
    environment = full_default_environment(vehicle, plant) if environment is None else environment
    fin_limit = full_fin_limit(vehicle) if fin_limit_rad is None else float(fin_limit_rad)
    if not (0 < fin_limit <= math.pi / 2):
        raise ConfigError(f"fin_limit_rad must be in (0, pi/2], got {fin_limit!r}")
    if not (0 <= pitch_margin_rad < math.pi / 2):
        raise ConfigError(f"pitch_margin_rad must be in [0, pi/2), got {pitch_margin_rad!r}")
    return vehicle, environment, fin_limit


def plan(
    curve: Curve | Path,
    *,
    mode: str = "paper",
    duration: float,
    dt: float,
    vehicle: AnyVehicle | None = None,
    environment: Environment | None = None,
    timing: TimingLaw | None = None,
    fin_limit_rad: float | None = None,
    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD,
    min_surge_m_s: float = DEFAULT_PLAN_MIN_SURGE_M_S,
    thrust_limit_N: float | None = None,
    plant: str = "paper",
    backend: str = "numba",
) -> Reference:
    """Plan a 6-DOF reference for model (6) (or the full plant) along a curve (Sec. III.A).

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
        Defaults ``vehicles.default_vehicle()`` (nps-auv-ii-paper), ``load_environment("paper")`` (rho = 1000);
        for ``plant="full"`` ``vehicles.default_full_vehicle()`` (nps-auv-ii-mss) and its water (rho = 1025).
    timing : TimingLaw, optional
        Required for a Path, forbidden for a timed Curve.
    fin_limit_rad : float, optional
        Fin limit [rad]; default the vehicle's (30 deg for the paper vehicle).
    pitch_margin_rad : float
        Required closest approach of |theta| to 90 deg [rad].
    min_surge_m_s : float
        Required minimum surge speed u [m/s].
    thrust_limit_N : float, optional
        Limit on |T| [N]; None = not limited (model (6) only: the full plant has its shaft limit).
    plant : {"paper", "full"}
        Model (6), or the vehicle's full plant (npsauv.m, or remus100.m for a ``FossenMatrixVehicle``;
        ``mode="consistent"`` only, trim curves only: ``planning._full``).
    backend : {"numba", "numpy"}
        Consistent mode: per-sample work compiled (``planning._compiled``) or on dual numbers (same sources).

    Returns
    -------
    Reference

    Raises
    ------
    PlanningError
        The curve cannot be flown (fins beyond limits, u too small, theta near 90 deg, not C^3; for the
        full plant: shaft or fin limits, or a curve without a trim): the message says where and why.
    ConfigError
        Bad arguments.
    """
    t = _grid(mode, plant, duration, dt)
    if backend not in ("numba", "numpy"):
        raise ConfigError(f"backend must be 'numba' or 'numpy', got {backend!r}")
    curve = _timed_curve(curve, timing)
    vehicle, environment, fin_limit = _defaults(plant, vehicle, environment, fin_limit_rad, pitch_margin_rad)
    dfine = _check_curve(curve, t, pitch_margin_rad, min_surge_m_s)
    limits = {
        "duration_s": float(duration),
        "dt_s": float(dt),
        "fin_limit_rad": fin_limit,
        "surge_limit_m_s": float(min_surge_m_s),
        "pitch_margin_limit_rad": float(pitch_margin_rad),
    }
    if plant == "full":
        if thrust_limit_N is not None:
            raise ConfigError("thrust_limit_N is for model (6); the full plant is limited by its shaft speed")
        return _plan_full(curve, t, dfine, vehicle, environment, limits | {"thrust_limit_N": None})
    if not isinstance(vehicle, Vehicle):
        raise ConfigError(f"plant='paper' needs model (6) coefficients; vehicle '{vehicle.name}' has none")
    return _plan_paper(curve, t, dfine, mode, vehicle, environment, limits, thrust_limit_N, backend == "numba")
