"""Reference curves: smooth maps t -> NED position with three time derivatives.

Two kinds of objects:

* a *trajectory* (``Curve`` protocol) has a native timing:
  ``derivatives(t) -> (4, N, 3)`` = position, velocity, acceleration, jerk
  [m, m/s, m/s^2, m/s^3] in NED (z down).  ``Helix`` (56a-c) and
  ``Sinusoid`` are trajectories; so is a ``TimedPath``.
* a *path* (``Path`` protocol) is parametrised by arc length s:
  ``path_derivatives(s) -> (4, N, 3)`` with |dP/ds| = 1, and ``length_m``
  (``math.inf`` for unbounded paths).  ``StraightLine`` and
  ``WaypointSpline`` are paths; a timing law turns them into trajectories.

Users may pass their own object with a ``derivatives(t)`` method of that shape.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from scipy.interpolate import make_interp_spline

from ..errors import ConfigError, PlanningError
from ._kernels_arc import time_chain
from ._kernels_curves import HelixKernel, SinusoidKernel, fill_helix, fill_sinusoid
from ._kernels_spline import SplineArrays, fill_spline, spline_segments, spline_table
from ._timing import TimingLaw

__all__ = ["Curve", "Path", "Helix", "Sinusoid", "StraightLine", "WaypointSpline", "TimedPath"]


@runtime_checkable
class Curve(Protocol):
    """A timed reference curve: ``derivatives(t)`` (N,) [s] -> (4, N, 3) [m, m/s, m/s^2, m/s^3]."""

    def derivatives(self, t: np.ndarray) -> np.ndarray: ...


@runtime_checkable
class Path(Protocol):
    """An arc-length parametrised path: ``path_derivatives(s)`` (N,) [m] -> (4, N, 3); ``length_m``."""

    @property
    def length_m(self) -> float: ...

    def path_derivatives(self, s: np.ndarray) -> np.ndarray: ...


def _vec3(name: str, value: Any) -> tuple[float, float, float]:
    """3 finite floats as a tuple (hashable and comparable, so curves compare by value)."""
    arr = np.array(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name} must be 3 finite numbers (NED), got {value!r}")
    return float(arr[0]), float(arr[1]), float(arr[2])


def _unit(name: str, value: Any) -> tuple[float, float, float]:
    arr = np.array(_vec3(name, value))
    n = float(np.linalg.norm(arr))
    if n < 1e-12:
        raise ConfigError(f"{name} must be a non-zero direction, got {value!r}")
    return float(arr[0] / n), float(arr[1] / n), float(arr[2] / n)


_SENSES = {"starboard": 1.0, "port": -1.0}


@dataclass(frozen=True, slots=True, kw_only=True)
class Helix:
    """Helix about a vertical axis, eq. (56a-c) for the paper's parameters.

    x = x_c + a cos(phi0 + sigma w t), y = y_c + a sin(phi0 + sigma w t), z = z_c + zdot t  (NED).

    Parameters
    ----------
    radius_m : float
        a > 0 [m].
    angular_rate_rad_s : float
        w > 0 [rad/s], rate of the phase.
    z_rate_m_s : float
        Climb rate as dz/dt [m/s]; NED, so positive = descending (the paper's 0.3).
    start_phase_rad : float
        phi0 [rad]; the start point is (x_c + a cos phi0, y_c + a sin phi0, z_c).
    sense : {"starboard", "port"}
        "starboard": clockwise seen from above (sigma = +1, heading increases), the paper's;
        "port": counter-clockwise (sigma = -1).
    center_m : (3,) tuple [m]
        (x_c, y_c, z_c): the axis and the depth at t = 0.
    """

    radius_m: float
    angular_rate_rad_s: float
    z_rate_m_s: float = 0.0
    start_phase_rad: float = 0.0
    sense: str = "starboard"
    center_m: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.radius_m) and self.radius_m > 0):
            raise ConfigError(f"Helix: radius_m must be > 0 m, got {self.radius_m!r}")
        if not (math.isfinite(self.angular_rate_rad_s) and self.angular_rate_rad_s > 0):
            raise ConfigError(
                f"Helix: angular_rate_rad_s must be > 0 rad/s, got {self.angular_rate_rad_s!r}"
                " (choose the turn direction with sense = 'starboard' or 'port')"
            )
        for name in ("z_rate_m_s", "start_phase_rad"):
            if not math.isfinite(getattr(self, name)):
                raise ConfigError(f"Helix: {name} must be finite")
        if self.sense not in _SENSES:
            raise ConfigError(f"Helix: sense = {self.sense!r} is not one of {sorted(_SENSES)}")
        object.__setattr__(self, "center_m", _vec3("Helix center_m", self.center_m))

    def kernel(self) -> HelixKernel:
        """The helix as the compiled kernels take it (``planning._kernels_curves.helix_at``)."""
        c = self.center_m
        w = _SENSES[self.sense] * self.angular_rate_rad_s
        return HelixKernel(*(float(x) for x in (self.radius_m, w, self.z_rate_m_s, self.start_phase_rad, *c)))

    def derivatives(self, t: Any) -> np.ndarray:
        """(4, N, 3): position, velocity, acceleration, jerk at times ``t`` (N,) [s] (``helix_at``, compiled)."""
        return fill_helix(self.kernel(), t)


_PLANES = ("horizontal", "vertical")


@dataclass(frozen=True, slots=True, kw_only=True)
class Sinusoid:
    """Sinusoidal weave (horizontal plane) or dive (vertical plane) about a straight axis.

    c(t) = c0 + U_a t e_a + A sin(2 pi t / T_p + phase) e_n, with e_a the unit axis direction
    and e_n the unit normal: horizontal (starboard of the axis) for ``plane="horizontal"``,
    in the vertical plane through the axis (pointing down) for ``plane="vertical"``.
    The path speed is time varying (|c'| oscillates), the paper's future work.

    Parameters
    ----------
    start_m : (3,) tuple [m]
        c0, the point on the axis at t = 0.
    direction : (3,) tuple
        Axis direction (NED); normalised.  Must not be vertical.
    axial_speed_m_s : float
        U_a > 0 [m/s].
    amplitude_m : float
        A >= 0 [m].
    period_s : float
        T_p > 0 [s].
    phase_rad : float
        [rad].
    plane : {"horizontal", "vertical"}
    """

    axial_speed_m_s: float
    amplitude_m: float
    period_s: float
    plane: str = "horizontal"
    start_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    direction: tuple[float, float, float] = (1.0, 0.0, 0.0)
    phase_rad: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.axial_speed_m_s) and self.axial_speed_m_s > 0):
            raise ConfigError(f"Sinusoid: axial_speed_m_s must be > 0 m/s, got {self.axial_speed_m_s!r}")
        if not (math.isfinite(self.amplitude_m) and self.amplitude_m >= 0):
            raise ConfigError(f"Sinusoid: amplitude_m must be >= 0 m, got {self.amplitude_m!r}")
        if not (math.isfinite(self.period_s) and self.period_s > 0):
            raise ConfigError(f"Sinusoid: period_s must be > 0 s, got {self.period_s!r}")
        if not math.isfinite(self.phase_rad):
            raise ConfigError("Sinusoid: phase_rad must be finite")
        if self.plane not in _PLANES:
            raise ConfigError(f"Sinusoid: plane = {self.plane!r} is not one of {list(_PLANES)}")
        object.__setattr__(self, "start_m", _vec3("Sinusoid start_m", self.start_m))
        e_a = _unit("Sinusoid direction", self.direction)
        if math.hypot(e_a[0], e_a[1]) < 1e-6:
            raise ConfigError("Sinusoid: direction must not be vertical")
        object.__setattr__(self, "direction", e_a)

    @property
    def normal(self) -> np.ndarray:
        """(3,) unit normal e_n of the oscillation (NED)."""
        e_a = np.array(self.direction)
        e_h = np.array([-e_a[1], e_a[0], 0.0]) / math.hypot(e_a[0], e_a[1])  # horizontal, starboard
        return e_h if self.plane == "horizontal" else np.cross(e_a, e_h)  # e_a x e_h: down-ish

    def kernel(self) -> SinusoidKernel:
        """The weave as the compiled kernels take it (``planning._kernels_curves.sinusoid_at``)."""
        p, e_a, e_n = self.start_m, self.direction, self.normal
        w = 2.0 * math.pi / self.period_s
        fields = (*p, self.axial_speed_m_s, *e_a, *e_n, self.amplitude_m, w, self.phase_rad)
        return SinusoidKernel(*(float(x) for x in fields))  # floats: one compiled signature

    def derivatives(self, t: Any) -> np.ndarray:
        """(4, N, 3): position, velocity, acceleration, jerk at times ``t`` (N,) [s] (``sinusoid_at``, compiled)."""
        return fill_sinusoid(self.kernel(), t)


@dataclass(frozen=True, slots=True, kw_only=True)
class StraightLine:
    """Straight path P(s) = start + s e (arc length s [m]); needs a timing law.

    Parameters
    ----------
    start_m : (3,) tuple [m]
        Start point (NED).
    direction : (3,) tuple
        Direction (NED, z down: a positive z component descends); normalised.
    """

    start_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    direction: tuple[float, float, float] = (1.0, 0.0, 0.0)
    length_m: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "start_m", _vec3("StraightLine start_m", self.start_m))
        object.__setattr__(self, "direction", _unit("StraightLine direction", self.direction))
        if not self.length_m > 0:
            raise ConfigError(f"StraightLine: length_m must be > 0, got {self.length_m!r}")

    def path_derivatives(self, s: Any) -> np.ndarray:
        """(4, N, 3): P, dP/ds, d2P/ds2, d3P/ds3 at arc lengths ``s`` (N,) [m]."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        out = np.zeros((4, s.size, 3))
        out[0] = np.array(self.start_m) + np.outer(s, self.direction)
        out[1] = self.direction
        return out


class WaypointSpline:
    """Quintic (C^4) interpolating spline through waypoints, reparametrised by arc length.

    The spline c(lam) interpolates the waypoints at chord-length parameters lam_k
    (``scipy.interpolate.make_interp_spline``, degree 5) with zero second and third
    derivatives at both ends (the path starts and ends straight: zero curvature).
    Arc length s(lam) = int |c'(lam)| dlam by 16-point Gauss-Legendre per interval; the
    inverse lam(s) by Newton's method to rounding.  With lam' = 1/|c_lam|, the
    arc-length derivatives follow by the chain rule (see ``docs/planning.md``):

        P_s = c_l lam',  P_ss = c_ll lam'^2 + c_l lam'',
        P_sss = c_lll lam'^3 + 3 c_ll lam' lam'' + c_l lam'''.

    Parameters
    ----------
    waypoints_m : (K, 3) array [m]
        K >= 3 NED waypoints; consecutive ones must differ.

    Raises
    ------
    PlanningError
        Duplicate consecutive waypoints, or a cusp (c'(lam) = 0) of the interpolant.
    """

    def __init__(self, waypoints_m: Any) -> None:
        P = np.array(waypoints_m, dtype=float)
        if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] < 3 or not np.all(np.isfinite(P)):
            raise ConfigError(
                f"WaypointSpline: waypoints_m must be a (K, 3) array of finite numbers with K >= 3, got shape {P.shape}"
            )
        chords = np.linalg.norm(np.diff(P, axis=0), axis=1)
        k = int(np.argmin(chords))
        if chords[k] < 1e-6:
            raise PlanningError(
                f"WaypointSpline: waypoints {k} and {k + 1} coincide ({P[k].tolist()}); remove the duplicate"
            )
        lam = np.concatenate([[0.0], np.cumsum(chords)])
        bc = ([(2, np.zeros(3)), (3, np.zeros(3))], [(2, np.zeros(3)), (3, np.zeros(3))])
        self._spl = make_interp_spline(lam, P, k=5, bc_type=bc)
        self._d = [self._spl.derivative(i) for i in (1, 2, 3)]
        self.waypoints_m = P
        self._knots = lam
        # Taylor coefficients of each knot interval at its left knot: a_m = c^(m)(lambda_j) / m!
        taylor = np.stack([self._spl(lam[:-1], nu=m) / math.factorial(m) for m in range(6)], axis=1)
        empty = np.empty(0)
        S = SplineArrays(lam, np.ascontiguousarray(taylor), np.zeros_like(lam), empty, empty, empty)
        # arc length at each knot (16-point Gauss-Legendre per interval, ``spline_arc_from``)
        self._s_knots = np.concatenate([[0.0], np.cumsum(spline_segments(S))])
        self._arrays = spline_table(S._replace(s_knots=self._s_knots))
        self.length_m = float(self._s_knots[-1])
        # cusp check on a fine grid
        fine = np.linspace(0.0, lam[-1], 64 * len(lam))
        sp = np.linalg.norm(self._d[0](fine), axis=1)
        i = int(np.argmin(sp))
        if sp[i] < 1e-3:
            raise PlanningError(
                f"WaypointSpline: the interpolating spline has a cusp near {self._spl(fine[i]).tolist()} "
                f"(|dc/dlambda| = {sp[i]:.3g}); the waypoints turn back on themselves: spread them out"
            )

    def __repr__(self) -> Any:
        return f"WaypointSpline(waypoints_m={self.waypoints_m.tolist()!r})"

    def parameter(self, s: Any) -> np.ndarray:
        """lam(s): the spline parameter at arc length ``s`` (N,) [m], by Newton's method (``spline_parameter``)."""
        return fill_spline(self._arrays, s, parameter=True)

    def path_derivatives(self, s: Any) -> np.ndarray:
        """(4, N, 3): P, dP/ds, d2P/ds2, d3P/ds3 at arc lengths ``s`` (N,) [m], 0 <= s <= length_m.

        Compiled (``planning._kernels_spline.spline_path_at``): lambda(s), the B-spline values, the chain rule.
        """
        return fill_spline(self._arrays, s)


@dataclass(frozen=True, slots=True)
class TimedPath:
    """A path traversed with a timing law: c(t) = P(s(t)) (a ``Curve``).

    c' = P_s s', c'' = P_ss s'^2 + P_s s'', c''' = P_sss s'^3 + 3 P_ss s' s'' + P_s s'''.

    Raises
    ------
    PlanningError
        If s(t) leaves [0, length_m] (the timing law runs off the end of the path).
    """

    path: Path
    timing: TimingLaw

    def derivatives(self, t: Any) -> np.ndarray:
        """(4, N, 3): position, velocity, acceleration, jerk at times ``t`` (N,) [s]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        sd = self.timing.arc_length(t)
        s = sd[0]
        L = self.path.length_m
        bad = np.flatnonzero((s < -1e-9) | (s > L + 1e-9 * max(1.0, L)))
        if bad.size:
            i = bad[0]
            raise PlanningError(
                f"the timing law reaches arc length s = {s[i]:.6g} m at t = {t[i]:.6g} s, outside the path "
                f"[0, {L:.6g}] m; shorten the duration (the path ends at s = {L:.6g} m) or slow down"
            )
        return time_chain(self.path.path_derivatives(np.clip(s, 0.0, L)), sd)
