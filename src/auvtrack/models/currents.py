"""Ocean currents on a simulation grid: constant NED, or first-order Gauss-Markov (MSS style).

A current is an irrotational NED water velocity V_c(t) [m/s], the same everywhere in space.  The
simulation loops receive it *sampled on their grid* t_k = k dt as an (n + 1, 3) array (a constant
current may also be one row), so every loop treats a constant and a time-varying current alike; the
controller is never told the current.

Between samples the current is the straight line through V_c(t_k) and V_c(t_{k+1}) (what the
kernels integrate: :func:`current_at_stage`), with time derivative on step k

    V_c'(t) = (V_c(t_{k+1}) - V_c(t_k)) / dt          (piecewise linear, exact on the grid).

Gauss-Markov current (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.
2021, Sec. 8.3; MSS ``gaussMarkov`` and ``SIMremus100``): the horizontal speed V_c and the direction
beta_c (the current flows *towards* beta_c, NED, from north to east) are first-order Gauss-Markov
processes about their mean values,

    V_c'    = -(V_c - V_mean) / T_V       + w_V,      V_min <= V_c <= V_max   (speed bounded)
    beta_c' = -(beta_c - beta_mean) / T_b + w_b,

with white noises w of intensities sigma (E[w(t) w(s)] = sigma^2 delta(t - s)), sampled exactly on
the grid (the Ornstein-Uhlenbeck transition: x_{k+1} = m + (x_k - m) a + sigma sqrt(T (1 - a^2) / 2) N(0, 1),
a = exp(-dt / T)), the speed then held inside its bounds; the stationary standard deviation is
sigma sqrt(T / 2).  The NED current is V_c [cos beta_c, sin beta_c, 0] + [0, 0, w_c].

In BODY axes nu_c = J1^T V_c (eq. (3)), and the plant's relative-velocity equations need

    nu_c' = J1^T V_c' + nu_c x omega                   (:func:`body_current_rate`);

``nu_c x omega`` is already in the plant models (exact for a constant current); the loops add the
J1^T V_c' part for a time-varying current (:func:`npsauv_current_rate_into`,
:func:`paper_current_rate_into`).  Pure module: no I/O; the randomness comes from a seeded
``numpy.random.Generator`` passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import types
from numba.cpython.unsafe.tuple import tuple_setitem
from numba.extending import overload, register_jitable

from ..errors import ConfigError
from .kinematics import J1_rows

__all__ = [
    "ConstantCurrent",
    "GaussMarkovCurrent",
    "current_ned_from_speed_direction",
    "current_derivative",
    "constant_current_array",
    "current_at_stage",
    "with_current",
    "body_current_rate",
    "npsauv_current_rate_into",
    "paper_current_rate_into",
    "MAX_CURRENT_SPEED_M_S",
]

MAX_CURRENT_SPEED_M_S = 5.0
"""Largest current speed accepted (the ``Environment`` check: beyond it, units are likely wrong)."""


def current_ned_from_speed_direction(speed_m_s: float, direction_deg: float, vertical_m_s: float = 0.0) -> np.ndarray:
    """(3,) NED current [m/s] of horizontal ``speed_m_s`` flowing towards ``direction_deg`` (0 = north, 90 = east)."""
    if not (math.isfinite(speed_m_s) and 0.0 <= speed_m_s <= MAX_CURRENT_SPEED_M_S):
        raise ConfigError(f"current speed must be in [0, {MAX_CURRENT_SPEED_M_S:g}] m/s, got {speed_m_s!r}")
    if not (math.isfinite(direction_deg) and math.isfinite(vertical_m_s)):
        raise ConfigError(
            f"current direction and vertical speed must be finite, got {direction_deg!r}, {vertical_m_s!r}"
        )
    a = math.radians(direction_deg)
    return np.array([speed_m_s * math.cos(a), speed_m_s * math.sin(a), float(vertical_m_s)])


def _check_grid(n_steps: int, dt: float) -> None:
    if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 0:
        raise ConfigError(f"n_steps must be an integer >= 0, got {n_steps!r}")
    if not (math.isfinite(dt) and dt > 0.0):
        raise ConfigError(f"dt must be > 0 s, got {dt!r}")


@dataclass(frozen=True, slots=True)
class ConstantCurrent:
    """A constant NED current ``velocity_ned_m_s`` (3,) [m/s]."""

    velocity_ned_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        v = tuple(float(a) for a in self.velocity_ned_m_s)
        if len(v) != 3 or not all(math.isfinite(a) for a in v):
            raise ConfigError(f"a constant current is 3 finite NED components [m/s], got {self.velocity_ned_m_s!r}")
        if math.hypot(*v) > MAX_CURRENT_SPEED_M_S:
            raise ConfigError(f"current speed {math.hypot(*v):.3g} m/s exceeds {MAX_CURRENT_SPEED_M_S:g} m/s")
        object.__setattr__(self, "velocity_ned_m_s", v)

    @classmethod
    def from_speed_direction(cls, speed_m_s: float, direction_deg: float) -> ConstantCurrent:
        c = current_ned_from_speed_direction(speed_m_s, direction_deg)
        return cls((float(c[0]), float(c[1]), float(c[2])))

    def sample(self, n_steps: int, dt: float, rng: np.random.Generator | None = None) -> np.ndarray:
        """(n_steps + 1, 3) NED current on t_k = k dt (every row the same); ``rng`` unused."""
        _check_grid(n_steps, dt)
        return np.tile(np.asarray(self.velocity_ned_m_s, dtype=np.float64), (int(n_steps) + 1, 1))


@dataclass(frozen=True, slots=True, kw_only=True)
class GaussMarkovCurrent:
    """First-order Gauss-Markov horizontal current (module docstring), started at its mean.

    speed_m_s, direction_deg : mean speed V_mean [m/s] and mean direction beta_mean [deg] (towards)
    speed_time_constant_s, direction_time_constant_s : T_V, T_b [s]
    speed_noise, direction_noise_deg : white-noise intensities sigma_V [m/s/sqrt(s)], sigma_b [deg/sqrt(s)]
    speed_min_m_s, speed_max_m_s : bounds of V_c [m/s]
    vertical_m_s : constant vertical component w_c [m/s] (NED, down positive)
    """

    speed_m_s: float
    direction_deg: float
    speed_time_constant_s: float
    direction_time_constant_s: float
    speed_noise: float
    direction_noise_deg: float
    speed_min_m_s: float = 0.0
    speed_max_m_s: float = MAX_CURRENT_SPEED_M_S
    vertical_m_s: float = 0.0

    def __post_init__(self) -> None:
        for name in ("speed_time_constant_s", "direction_time_constant_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ConfigError(f"Gauss-Markov current: {name} must be > 0 s, got {v!r}")
        for name in ("speed_noise", "direction_noise_deg"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ConfigError(f"Gauss-Markov current: {name} must be >= 0, got {v!r}")
        lo, hi = self.speed_min_m_s, self.speed_max_m_s
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo <= hi <= MAX_CURRENT_SPEED_M_S):
            raise ConfigError(
                f"Gauss-Markov current: need 0 <= speed_min_m_s <= speed_max_m_s <= {MAX_CURRENT_SPEED_M_S:g}, "
                f"got {lo!r}, {hi!r}"
            )
        if not (math.isfinite(self.speed_m_s) and lo <= self.speed_m_s <= hi):
            raise ConfigError(f"Gauss-Markov current: mean speed {self.speed_m_s!r} m/s outside [{lo:g}, {hi:g}]")
        if not (math.isfinite(self.direction_deg) and math.isfinite(self.vertical_m_s)):
            raise ConfigError("Gauss-Markov current: direction_deg and vertical_m_s must be finite")

    def sample_speed_direction(
        self, n_steps: int, dt: float, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """(V_c (n+1,) [m/s], beta_c (n+1,) [rad]) on t_k = k dt, exact Gauss-Markov transitions.

        Draws 2 n standard normals from ``rng`` (speed noise, then direction noise)."""
        _check_grid(n_steps, dt)
        n = int(n_steps)
        zv = rng.standard_normal(n)
        zb = rng.standard_normal(n)
        V = np.empty(n + 1)
        b = np.empty(n + 1)
        mv, mb = self.speed_m_s, math.radians(self.direction_deg)
        av = math.exp(-dt / self.speed_time_constant_s)
        ab = math.exp(-dt / self.direction_time_constant_s)
        sv = self.speed_noise * math.sqrt(self.speed_time_constant_s * (1.0 - av * av) / 2.0)
        sb = math.radians(self.direction_noise_deg) * math.sqrt(self.direction_time_constant_s * (1.0 - ab * ab) / 2.0)
        V[0], b[0] = mv, mb
        lo, hi = self.speed_min_m_s, self.speed_max_m_s
        for k in range(n):
            V[k + 1] = min(max(mv + (V[k] - mv) * av + sv * zv[k], lo), hi)
            b[k + 1] = mb + (b[k] - mb) * ab + sb * zb[k]
        return V, b

    def sample(self, n_steps: int, dt: float, rng: np.random.Generator) -> np.ndarray:
        """(n_steps + 1, 3) NED current on t_k = k dt (module docstring)."""
        V, b = self.sample_speed_direction(n_steps, dt, rng)
        return np.ascontiguousarray(
            np.column_stack([V * np.cos(b), V * np.sin(b), np.full(V.shape, self.vertical_m_s)])
        )


def constant_current_array(velocity_ned_m_s: Any) -> np.ndarray:
    """(1, 3) array of a constant NED current: the one-row form the loops accept for a constant current."""
    v = np.ascontiguousarray(np.asarray(velocity_ned_m_s, dtype=np.float64).reshape(1, 3))
    if not np.all(np.isfinite(v)):
        raise ConfigError(f"current must be 3 finite NED components [m/s], got {velocity_ned_m_s!r}")
    return v


def current_derivative(current: np.ndarray, dt: float) -> np.ndarray:
    """(rows, 3) NED V_c' [m/s^2] of a grid current: the slope of step k in row k (last row repeats
    the last slope; zero for a one-row constant current)."""
    c = np.asarray(current, dtype=np.float64)
    if c.ndim != 2 or c.shape[1] != 3 or c.shape[0] < 1:
        raise ConfigError(f"a grid current is an (n + 1, 3) NED array [m/s], got shape {c.shape}")
    if c.shape[0] == 1:
        return np.zeros_like(c)
    d = np.diff(c, axis=0) / dt
    return np.vstack([d, d[-1:]])


@register_jitable(inline="always")
def current_at_stage(current: Any, k: Any, h: Any, dt: Any) -> Any:
    """(V_x, V_y, V_z, a_x, a_y, a_z): the grid current at t_k + h (0 <= h <= dt) on the straight line
    of step k, and its slope a = (V(t_{k+1}) - V(t_k)) / dt [m/s, m/s^2].  A one-row array is constant.
    With V(t_{k+1}) == V(t_k) the value is V(t_k) exactly and the slope exactly 0."""
    if current.shape[0] == 1:
        return current[0, 0], current[0, 1], current[0, 2], 0.0, 0.0, 0.0
    d0 = current[k + 1, 0] - current[k, 0]
    d1 = current[k + 1, 1] - current[k, 1]
    d2 = current[k + 1, 2] - current[k, 2]
    if d0 == 0.0 and d1 == 0.0 and d2 == 0.0:
        return current[k, 0], current[k, 1], current[k, 2], 0.0, 0.0, 0.0
    f = h / dt
    return (
        current[k, 0] + f * d0,
        current[k, 1] + f * d1,
        current[k, 2] + f * d2,
        d0 / dt,
        d1 / dt,
        d2 / dt,
    )


def with_current(P: Any, vx: float, vy: float, vz: float) -> Any:
    """A copy of the plant record ``P`` (a NamedTuple with fields ``Vc_x, Vc_y, Vc_z``) with that NED current.

    In Python ``P._replace``; compiled, the three fields are replaced by name (their positions are
    looked up in the record's ``_fields`` when the caller compiles)."""
    return P._replace(Vc_x=vx, Vc_y=vy, Vc_z=vz)


@overload(with_current)
def _with_current_overload(P: Any, vx: Any, vy: Any, vz: Any) -> Any:
    if not isinstance(P, types.NamedUniTuple):
        return None
    names = tuple(P.instance_class._fields)
    ix, iy, iz = names.index("Vc_x"), names.index("Vc_y"), names.index("Vc_z")

    def impl(P: Any, vx: Any, vy: Any, vz: Any) -> Any:
        Q: Any = tuple_setitem(P, ix, vx)  # type: ignore[call-arg]
        Q = tuple_setitem(Q, iy, vy)
        return tuple_setitem(Q, iz, vz)

    return impl


@register_jitable(inline="always")
def body_current_rate(x: Any, ax: Any, ay: Any, az: Any) -> Any:
    """J1(eta2)^T V_c' [m/s^2]: the part of nu_c' that a time-varying NED current adds (eq. (3))."""
    R0, R1, R2 = J1_rows(x[9], x[10], x[11])
    return (
        R0[0] * ax + R1[0] * ay + R2[0] * az,
        R0[1] * ax + R1[1] * ay + R2[1] * az,
        R0[2] * ax + R1[2] * ay + R2[2] * az,
    )


@register_jitable
def npsauv_current_rate_into(x: Any, ax: Any, ay: Any, az: Any, out: Any) -> None:
    """Full NPS AUV II (``models.npsauv``): nu_dot = nu_c' + M^-1 tau(nu_r), so J1^T V_c' adds to
    the linear accelerations ``out[0:3]`` (nothing to add for a zero slope)."""
    if ax == 0.0 and ay == 0.0 and az == 0.0:
        return
    bx, by, bz = body_current_rate(x, ax, ay, az)
    out[0] += bx
    out[1] += by
    out[2] += bz


@register_jitable
def paper_current_rate_into(x: Any, ax: Any, ay: Any, az: Any, P: Any, out: Any) -> None:
    """Model (6) (``models.paper``): the added-mass inertia acts on nu_r' = nu' + omega x nu_c - J1^T V_c',
    so (6a)-(6c) gain -X_udot b_x / (m - X_udot) etc. with b = J1^T V_c' (nothing for a zero slope)."""
    if ax == 0.0 and ay == 0.0 and az == 0.0:
        return
    bx, by, bz = body_current_rate(x, ax, ay, az)
    m = P.m
    out[0] += -P.r3_Xudot * bx / (m - P.r3_Xudot)
    out[1] += -P.r3_Yvdot * by / (m - P.r3_Yvdot)
    out[2] += -P.r3_Zwdot * bz / (m - P.r3_Zwdot)
