"""The planner's products: ``PlanReport`` (feasibility and residuals) and ``Reference``."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from ..errors import PlanningError
from ..models.paper import INPUT_LABELS, STATE_LABELS

__all__ = ["PlanReport", "Reference"]

RESIDUAL_EQUATIONS = ("2", "4", "6a", "6b", "6c", "6d", "6e", "6f")
"""Keys of ``PlanReport.residuals`` (equation numbers of the paper)."""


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
        of ``RESIDUAL_EQUATIONS``, f from ``auvtrack.models.paper.paper_rhs()``:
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
    plant : str
        ``"paper"`` (model (6)) or ``"full"`` (the vehicle's full plant: ``models.npsauv``, ``models.remus100``);
        for ``"full"`` the residuals are keyed by ``FULL_RESIDUAL_EQUATIONS_BY_FAMILY`` and evaluated with the
        plant's own right-hand side.
    actuators : mapping or None
        ``plant="full"``: shaft speed, fin rates and their limits (``max_abs_shaft_rpm``, ``t_max_abs_shaft_s``,
        ``shaft_limit_rpm``, ``max_abs_fin_rate_rad_s``, ``t_max_abs_fin_rate_s``, ``fin_rate_limit_rad_s``).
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
    plant: str = "paper"
    actuators: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "residuals", MappingProxyType(dict(self.residuals)))
        if self.actuators is not None:
            object.__setattr__(self, "actuators", MappingProxyType(dict(self.actuators)))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (floats, str, None); residuals keyed ``"(2)"``, ``"(6b)"``, ..."""
        out: dict[str, Any] = {}
        for name in self.__slots__:
            val = getattr(self, name)
            if name == "residuals":
                val = {f"({k})": float(v) for k, v in val.items()}
            elif name == "actuators" and val is not None:
                val = dict(val)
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
    plant : str
        ``"paper"`` or ``"full"``.
    plant_state, plant_state_dot : (N, 17) or (N, 12) array or None
        ``plant="full"``: the full plant's state (NPS ``models.npsauv.FULL_STATE_LABELS``: the 12 above plus
        fin and shaft states; REMUS ``REMUS_STATE_LABELS``) and its exact time derivative.
    plant_inputs : (N, 5) or (N, 3) array or None
        ``plant="full"``: the commands (``FULL_INPUT_LABELS``, ``REMUS_INPUT_LABELS``; rad and rpm) under
        which ``plant_state`` is a solution of the full plant; ``feedforward`` then holds the fins and the
        propeller's net force.
    """

    t: np.ndarray
    state: np.ndarray
    state_dot: np.ndarray
    feedforward: np.ndarray
    mode: str
    report: PlanReport
    _evaluate: Callable = field(repr=False, compare=False)
    plant: str = "paper"
    plant_state: np.ndarray | None = None
    plant_state_dot: np.ndarray | None = None
    plant_inputs: np.ndarray | None = None

    state_labels = STATE_LABELS
    input_labels = INPUT_LABELS

    def __post_init__(self) -> None:
        for name in ("t", "state", "state_dot", "feedforward", "plant_state", "plant_state_dot", "plant_inputs"):
            if getattr(self, name) is None:
                continue
            arr = np.array(getattr(self, name), dtype=np.float64)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    def _check_times(self, t: np.ndarray) -> None:
        lo, hi = self.t[0], self.t[-1]
        tol = 1e-9 * max(1.0, hi - lo)
        bad = (t < lo - tol) | (t > hi + tol) | ~np.isfinite(t)
        if np.any(bad):
            raise PlanningError(
                f"t = {t[bad][0]!r} s is outside the planned horizon [{lo:g}, {hi:g}] s; plan a longer duration"
            )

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

    def sample(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised ``at()``: times (M,) -> state (M, 12), state_dot (M, 12), feedforward (M, 4)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        self._check_times(tt)
        out: tuple[np.ndarray, np.ndarray, np.ndarray] = self._evaluate(np.clip(tt, self.t[0], self.t[-1]))
        return out

    def signal(self, name: str) -> np.ndarray:
        """A column of ``state`` or ``feedforward`` by label, (N,)."""
        if name in STATE_LABELS:
            return self.state[:, STATE_LABELS.index(name)]
        if name in INPUT_LABELS:
            return self.feedforward[:, INPUT_LABELS.index(name)]
        raise KeyError(f"unknown signal {name!r}; known: {', '.join(STATE_LABELS + INPUT_LABELS)}")
