"""Timing laws s(t) along an arc-length parametrised path.

A timing law returns the arc length and its first three time derivatives,
``(s, s_dot, s_ddot, s_dddot)``.  Three derivatives are needed because the
feedforward rudder and stern-plane angles (6e), (6f) contain q_dot and r_dot,
which contain the jerk of the position (see ``docs/planning.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ..errors import ConfigError

__all__ = ["TimingLaw", "ConstantSpeed", "SpeedProfile"]


@runtime_checkable
class TimingLaw(Protocol):
    """Protocol of a timing law: ``arc_length(t) -> (4, N)`` [m, m/s, m/s^2, m/s^3]."""

    def arc_length(self, t: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True, slots=True, kw_only=True)
class ConstantSpeed:
    """s(t) = s0 + U t.

    Parameters
    ----------
    speed_m_s : float
        Path speed U > 0 [m/s].
    start_m : float
        Arc length at t = 0 [m].
    """

    speed_m_s: float
    start_m: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.speed_m_s) and self.speed_m_s > 0.0):
            raise ConfigError(f"ConstantSpeed: speed_m_s must be > 0 m/s, got {self.speed_m_s!r}")
        if not (math.isfinite(self.start_m) and self.start_m >= 0.0):
            raise ConfigError(f"ConstantSpeed: start_m must be >= 0 m, got {self.start_m!r}")

    def arc_length(self, t: Any) -> np.ndarray:
        """(4, N) array: s, s_dot, s_ddot, s_dddot at times ``t`` (N,) [s]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.zeros((4, t.size))
        out[0] = self.start_m + self.speed_m_s * t
        out[1] = self.speed_m_s
        return out


def _smoothstep(x: Any) -> Any:
    """Quintic smoothstep S(x) = 6x^5 - 15x^4 + 10x^3 on [0, 1], its integral and derivatives.

    S', S'' vanish at both ends, so a speed change built on it has continuous
    acceleration and continuous jerk (the path position is C^3 in time).
    Peak |S'| = 15/8 at x = 1/2.
    """
    x2 = x * x
    x3 = x2 * x
    integ = x3 * x3 - 3.0 * x3 * x2 + 2.5 * x2 * x2
    s = 6.0 * x3 * x2 - 15.0 * x2 * x2 + 10.0 * x3
    s1 = 30.0 * x2 * x2 - 60.0 * x3 + 30.0 * x2
    s2 = 120.0 * x3 - 180.0 * x2 + 60.0 * x
    return integ, s, s1, s2


@dataclass(frozen=True, slots=True, kw_only=True)
class SpeedProfile:
    """Piecewise-constant path speed with smooth, acceleration-bounded changes.

    The speed starts at ``initial_speed_m_s``; at ``change_times_s[i]`` it begins a
    quintic-smoothstep transition to ``speeds_m_s[i]`` whose duration is chosen so
    that the path acceleration peaks exactly at ``max_acceleration_m_s2``:
    ``tau_i = (15/8) |Delta U_i| / a_max``.  Acceleration and jerk are continuous.

    Parameters
    ----------
    initial_speed_m_s : float
        Speed [m/s] on the interval from 0 to change_times_s[0], > 0.
    change_times_s : tuple of float
        Start times of the changes [s], increasing; a change must end before the next starts.
    speeds_m_s : tuple of float
        Speeds after each change [m/s], > 0.
    max_acceleration_m_s2 : float
        Bound on |s_ddot| [m/s^2], > 0.
    start_m : float
        Arc length at t = 0 [m].
    """

    initial_speed_m_s: float
    change_times_s: tuple[float, ...]
    speeds_m_s: tuple[float, ...]
    max_acceleration_m_s2: float
    start_m: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "change_times_s", tuple(float(x) for x in self.change_times_s))
        object.__setattr__(self, "speeds_m_s", tuple(float(x) for x in self.speeds_m_s))
        if len(self.change_times_s) != len(self.speeds_m_s):
            raise ConfigError(
                f"SpeedProfile: {len(self.change_times_s)} change times but "
                f"{len(self.speeds_m_s)} speeds; give one speed per change time"
            )
        for name, val in (
            ("initial_speed_m_s", self.initial_speed_m_s),
            ("max_acceleration_m_s2", self.max_acceleration_m_s2),
        ):
            if not (math.isfinite(val) and val > 0.0):
                raise ConfigError(f"SpeedProfile: {name} must be > 0, got {val!r}")
        for i, v in enumerate(self.speeds_m_s):
            if not (math.isfinite(v) and v > 0.0):
                raise ConfigError(f"SpeedProfile: speeds_m_s[{i}] = {v!r} must be > 0 m/s")
        prev_end, prev_speed = 0.0, self.initial_speed_m_s
        for i, (tc, v) in enumerate(zip(self.change_times_s, self.speeds_m_s)):
            if not math.isfinite(tc) or tc < prev_end:
                raise ConfigError(
                    f"SpeedProfile: change {i} starts at t = {tc!r} s, before the previous change ends "
                    f"(t = {prev_end:.6g} s, ramps last 15/8 |dU| / a_max); space the changes or raise "
                    "max_acceleration_m_s2"
                )
            prev_end = tc + self._duration(prev_speed, v)
            prev_speed = v

    def _duration(self, u0: float, u1: float) -> float:
        return 15.0 / 8.0 * abs(u1 - u0) / self.max_acceleration_m_s2

    def arc_length(self, t: Any) -> np.ndarray:
        """(4, N) array: s, s_dot, s_ddot, s_dddot at times ``t`` (N,) [s]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.zeros((4, t.size))
        # segment boundaries: constant, ramp, constant, ramp, ...
        s_at, t_at, u_at = self.start_m, 0.0, self.initial_speed_m_s
        out[0] = s_at + u_at * t
        out[1] = u_at
        for tc, u1 in zip(self.change_times_s, self.speeds_m_s):
            tau = self._duration(u_at, u1)
            s_c = s_at + u_at * (tc - t_at)  # arc length when the ramp starts
            du = u1 - u_at
            if tau > 0.0:
                m = t >= tc
                x = np.clip((t[m] - tc) / tau, 0.0, 1.0)
                integ, sm, s1, s2 = _smoothstep(x)
                inside = (t[m] - tc) <= tau
                out[0, m] = np.where(
                    inside,
                    s_c + u_at * (t[m] - tc) + du * tau * integ,
                    s_c + u_at * tau + du * tau * 0.5 + u1 * (t[m] - tc - tau),
                )
                out[1, m] = np.where(inside, u_at + du * sm, u1)
                out[2, m] = np.where(inside, du * s1 / tau, 0.0)
                out[3, m] = np.where(inside, du * s2 / tau**2, 0.0)
            s_at = s_c + u_at * tau + 0.5 * du * tau
            t_at, u_at = tc + tau, u1
        return out
