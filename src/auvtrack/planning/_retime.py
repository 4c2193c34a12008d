"""Retiming: slow a path's timing law until the plan fits the actuator envelope (``--retime``).

When the timing law asks for more than the actuators give, the planner normally rejects the plan
(``_checks._check_feasible``).  ``retime()`` instead looks for a slower speed profile U(s) along the
same path whose plan keeps every actuator demand within ``margin`` of its limit:

1. plan with the limits relaxed (fins to 90 deg, thrust unlimited) and measure, per sample, the
   demand ratio rho_j = |demand_j| / limit_j of each limit j (thrust, rudder and stern-plane angle,
   their rates);
2. where rho_j > margin, scale the local speed by (margin' / rho_j)^(1/e_j), with e_j the speed
   exponent of the demand (e = 2 for thrust, which grows as U^2 at steady speed; e = 1 for the fins
   and their rates, whose transient parts grow with U and U^2), margin' = 0.97 margin;
3. turn the pointwise speed limit into a smooth profile that stays below it: bound the speed change
   by the acceleration limit (forward-backward pass on U^2, as in time-optimal path
   parametrisation), erode it by a running minimum over +-h and smooth it with the compact kernel
   (1 - x^2)^4 of half-width h (the kernel average of the eroded limit never exceeds the limit);
4. re-plan with the new timing law ``ArcLengthSpeed`` and repeat until max rho <= margin.

This is an iterative *time scaling* towards the envelope, not a certified time-optimal solution:
each sample ends at or below the margin, and the speed is lowered only where a limit needs it (up to
the smoothing width).  A demand that does not fall with speed (a fin angle set by the curvature of a
steady turn, which scales like the hydrodynamic moments, U^2, on both sides) cannot be fixed by
slowing down: ``retime()`` then stops at the minimum speed and raises ``PlanningError`` naming it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.interpolate import make_interp_spline

from ..errors import ConfigError, PlanningError
from ._curves import Curve, Path, TimedPath
from ._reference import Reference
from ._timing import ConstantSpeed, TimingLaw

__all__ = ["ArcLengthSpeed", "Envelope", "RetimeOptions", "RetimeReport", "retime", "demand_ratios"]

_NEWTON_TOL = 1e-13
"""Relative tolerance of the Newton inversion t -> s of ``ArcLengthSpeed``."""


class ArcLengthSpeed:
    """Timing law given by a speed profile along the arc length: ds/dt = U(s).

    The profile is stored as the slowness w(s) = 1/U(s), a quintic spline through
    ``(s_knots, 1/speeds)``; t(s) = W(s) = int_0^s w is its exact antiderivative, and s(t) is found
    by Newton's method on W(s) = t.  Then s_dot = 1/w, s_ddot = -w'/w^3 and
    s_dddot = (3 w'^2 - w w'') / w^5 hold exactly for the spline (no numerical differentiation).

    Parameters
    ----------
    s_knots_m : (K,) increasing array [m], starting at 0
    speeds_m_s : (K,) array [m/s], > 0
    """

    def __init__(self, s_knots_m: Any, speeds_m_s: Any) -> None:
        s = np.asarray(s_knots_m, dtype=float)
        u = np.asarray(speeds_m_s, dtype=float)
        if s.ndim != 1 or s.shape != u.shape or s.size < 6:
            raise ConfigError("ArcLengthSpeed: s_knots_m and speeds_m_s must be 1-D arrays of equal length >= 6")
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(u))):
            raise ConfigError("ArcLengthSpeed: knots and speeds must be finite")
        if s[0] != 0.0 or np.any(np.diff(s) <= 0.0):
            raise ConfigError("ArcLengthSpeed: s_knots_m must start at 0 and increase")
        if np.any(u <= 0.0):
            raise ConfigError(f"ArcLengthSpeed: speeds must be > 0 m/s, got min {u.min():.4g}")
        self.s_knots_m = s
        self.speeds_m_s = u
        self._w = make_interp_spline(s, 1.0 / u, k=5)
        self._W = self._w.antiderivative()
        self._dw = self._w.derivative(1)
        self._ddw = self._w.derivative(2)
        self._W0 = float(self._W(0.0))
        self.length_m = float(s[-1])
        self.duration_s = float(self._W(s[-1])) - self._W0

    def time_at(self, s: Any) -> np.ndarray:
        """t(s) [s] for arc lengths ``s`` [m] inside the profile."""
        out: np.ndarray = self._W(np.asarray(s, dtype=float)) - self._W0
        return out

    def arc_length(self, t: Any) -> np.ndarray:
        """(4, N): s, s_dot, s_ddot, s_dddot at times ``t`` (N,) [s]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if np.any(t < -1e-9) or np.any(t > self.duration_s * (1 + 1e-12) + 1e-9):
            raise PlanningError(
                f"ArcLengthSpeed: time outside [0, {self.duration_s:.6g}] s, the time this speed profile "
                f"takes over its {self.length_m:.6g} m"
            )
        s = np.interp(t, self.time_at(self.s_knots_m), self.s_knots_m)
        for _ in range(50):
            step = (self.time_at(s) - t) / self._w(s)
            s = np.clip(s - step, 0.0, self.length_m)
            if np.all(np.abs(step) <= _NEWTON_TOL * (1.0 + self.length_m)):
                break
        w, w1, w2 = self._w(s), self._dw(s), self._ddw(s)
        out = np.empty((4, t.size))
        out[0] = s
        out[1] = 1.0 / w
        out[2] = -w1 / w**3
        out[3] = (3.0 * w1 * w1 - w * w2) / w**5
        return out


@dataclass(frozen=True, slots=True, kw_only=True)
class Envelope:
    """Actuator limits a plan must respect [SI, rad]; None or 0 = not limited."""

    fin_limit_rad: float
    fin_rate_limit_rad_s: float = 0.0
    thrust_limit_N: float | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class RetimeOptions:
    """Options of ``retime()``.

    margin : fraction of each limit the plan may use (0 < margin <= 1).
    acceleration_m_s2 : bound on the path acceleration of the new profile.
    smoothing_s : half-width of the smoothing window, in seconds at the nominal speed.
    min_speed_m_s : the slowest the profile may go; below it retiming gives up.
    max_iterations : re-plans allowed.
    """

    margin: float = 0.9
    acceleration_m_s2: float = 0.05
    smoothing_s: float = 5.0
    min_speed_m_s: float = 0.3
    max_iterations: int = 8

    def __post_init__(self) -> None:
        if not (0.0 < self.margin <= 1.0):
            raise ConfigError(f"retime margin must be in (0, 1], got {self.margin!r}")
        for name in ("acceleration_m_s2", "smoothing_s", "min_speed_m_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ConfigError(f"retime {name} must be > 0, got {v!r}")
        if not (isinstance(self.max_iterations, int) and 1 <= self.max_iterations <= 50):
            raise ConfigError(f"retime max_iterations must be an integer in [1, 50], got {self.max_iterations!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class RetimeReport:
    """What ``retime()`` did: iterations, demand ratios before/after, and the speed profile.

    ``speed_profile_m_s`` is the path speed U(s) [m/s] for a path, and the time-warp rate d tau/dt
    (``profile_unit`` "1 (time warp)") for a timed curve; ``timing_law`` is the new law (None when the
    nominal plan already fitted).
    """

    iterations: int
    margin: float
    max_ratio_before: dict[str, float]
    max_ratio_after: dict[str, float]
    arc_length_before_m: float
    arc_length_after_m: float
    speed_profile_s_m: np.ndarray = field(repr=False)
    speed_profile_m_s: np.ndarray = field(repr=False)
    options: RetimeOptions
    acceleration_used_m_s2: float
    timing_law: Any = field(default=None, repr=False)
    profile_unit: str = "m/s"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (the profile subsampled to at most 200 points)."""
        k = max(1, self.speed_profile_s_m.size // 200)
        return dict(
            iterations=self.iterations,
            margin=self.margin,
            max_ratio_before=self.max_ratio_before,
            max_ratio_after=self.max_ratio_after,
            arc_length_before_m=self.arc_length_before_m,
            arc_length_after_m=self.arc_length_after_m,
            min_speed=float(np.min(self.speed_profile_m_s)),
            profile_unit=self.profile_unit,
            speed_profile=dict(
                s_m=self.speed_profile_s_m[::k].tolist(), speed_m_s=self.speed_profile_m_s[::k].tolist()
            ),
            acceleration_m_s2=self.acceleration_used_m_s2,
            smoothing_s=self.options.smoothing_s,
        )


_EXPONENTS = {"thrust": 2.0, "delta_r": 1.0, "delta_s": 1.0, "delta_r_rate": 1.0, "delta_s_rate": 1.0}


def demand_ratios(ref: Reference, envelope: Envelope) -> dict[str, np.ndarray]:
    """Per-sample |demand| / limit of each limited actuator quantity of a plan's feedforward."""
    ff = np.asarray(ref.feedforward)
    t = np.asarray(ref.t)
    out: dict[str, np.ndarray] = {}
    if envelope.thrust_limit_N is not None:
        out["thrust"] = np.abs(ff[:, 0]) / envelope.thrust_limit_N
    out["delta_r"] = np.abs(ff[:, 1]) / envelope.fin_limit_rad
    out["delta_s"] = np.abs(ff[:, 2]) / envelope.fin_limit_rad
    if envelope.fin_rate_limit_rad_s > 0.0:
        out["delta_r_rate"] = np.abs(np.gradient(ff[:, 1], t)) / envelope.fin_rate_limit_rad_s
        out["delta_s_rate"] = np.abs(np.gradient(ff[:, 2], t)) / envelope.fin_rate_limit_rad_s
    return out


def _speed_limit(ratios: dict[str, np.ndarray], target: float) -> np.ndarray:
    """Per-sample speed factor <= 1 that would bring each ratio to ``target``."""
    f = np.ones(next(iter(ratios.values())).size)
    for name, rho in ratios.items():
        with np.errstate(divide="ignore"):
            g = np.where(rho > target, (target / np.maximum(rho, 1e-300)) ** (1.0 / _EXPONENTS[name]), 1.0)
        f = np.minimum(f, g)
    return f


def _adapt_acceleration(accel: float, ratios: dict[str, np.ndarray], in_change: np.ndarray, margin: float) -> float:
    """Lower the acceleration bound (in proportion to the excess, by a factor 0.25..0.9) when a violation sits in a speed change (|s_ddot| large): there
    the demand comes from accelerating, which slowing down does not remove."""
    worst = max((float(rho[in_change].max()) for rho in ratios.values() if np.any(in_change)), default=0.0)
    if worst <= margin:
        return accel
    return accel * min(0.9, max(0.25, 0.97 * margin / worst))


def _smooth_below(s: np.ndarray, u: np.ndarray, half_width_m: float, accel: float) -> np.ndarray:
    """A smooth profile <= u on the uniform grid s: acceleration pass, erosion, (1-x^2)^4 kernel."""
    ds = s[1] - s[0]
    v2 = u * u
    for i in range(1, v2.size):  # forward: speeding up limited by accel
        v2[i] = min(v2[i], v2[i - 1] + 2.0 * accel * ds)
    for i in range(v2.size - 2, -1, -1):  # backward: slowing down limited by accel
        v2[i] = min(v2[i], v2[i + 1] + 2.0 * accel * ds)
    v = np.sqrt(v2)
    m = max(1, int(math.ceil(half_width_m / ds)))
    pad = np.concatenate([np.full(m, v[0]), v, np.full(m, v[-1])])
    windows = np.lib.stride_tricks.sliding_window_view(pad, 2 * m + 1)
    eroded = windows.min(axis=1)
    x = np.linspace(-1.0, 1.0, 2 * m + 1)
    kern = (1.0 - x * x) ** 4
    kern /= kern.sum()
    pad = np.concatenate([np.full(m, eroded[0]), eroded, np.full(m, eroded[-1])])
    out: np.ndarray = np.minimum(np.convolve(pad, kern, mode="valid"), u)
    return out


class _UniformSpeed(ConstantSpeed):
    """A profile that came out constant: ``ConstantSpeed`` (no spline round-off in its jerk)."""

    @property
    def duration_s(self) -> float:
        return math.inf


def _timing_law(grid: np.ndarray, u: np.ndarray) -> Any:
    if float(u.max() - u.min()) <= 1e-12 * float(u.max()):
        return _UniformSpeed(speed_m_s=float(u.mean()))
    return ArcLengthSpeed(grid, u)


class _CurveAsPath:
    """A timed curve seen as a path parametrised by its own time tau: retiming it is a time warp
    c(tau(t)) with d tau/dt = sigma(tau) <= 1 (``TimedPath`` applies the chain rule)."""

    length_m = math.inf

    def __init__(self, curve: Curve) -> None:
        self.curve = curve

    def path_derivatives(self, s: Any) -> np.ndarray:
        out: np.ndarray = self.curve.derivatives(s)
        return out


def retime(
    plan_fn: Callable[[Curve], Reference],
    curve: Curve | Path,
    envelope: Envelope,
    *,
    timing: TimingLaw | None = None,
    options: RetimeOptions | None = None,
) -> tuple[Reference, RetimeReport]:
    """Plan ``curve`` (a path with ``timing``, or a timed curve) slowed where needed so that the plan
    fits ``envelope`` (module docstring).

    ``plan_fn(curve) -> Reference`` plans a timed curve with the limits relaxed (the caller passes
    fin_limit pi/2 and no thrust limit) over a fixed horizon.  A path is slowed through its timing law
    (speed U(s) [m/s]); a timed curve through a time warp tau(t) (its "speed" is d tau/dt <= 1, and the
    profile in the report is in those units).  Returns the reference and a ``RetimeReport``; the
    nominal plan is returned unchanged (``iterations = 0``) when it already fits.
    """
    if timing is None:
        if not callable(getattr(curve, "derivatives", None)):
            raise ConfigError("retime: a path needs its timing law (timing=...)")
        path: Any = _CurveAsPath(curve)  # type: ignore[arg-type]
        timing = ConstantSpeed(speed_m_s=1.0)
    else:
        path = curve
    return _retime_path(plan_fn, path, timing, envelope, options)


def _retime_path(
    plan_fn: Callable[[Curve], Reference],
    path: Any,
    timing: TimingLaw,
    envelope: Envelope,
    options: RetimeOptions | None,
) -> tuple[Reference, RetimeReport]:
    opt = RetimeOptions() if options is None else options
    target = 0.97 * opt.margin
    ref = plan_fn(TimedPath(path, timing))
    horizon = float(ref.t[-1])
    s_nom = timing.arc_length(ref.t)
    ratios = demand_ratios(ref, envelope)
    before = {k: float(v.max()) for k, v in ratios.items()}
    s_end0 = float(s_nom[0, -1])
    grid = np.linspace(0.0, s_end0, 4001) if s_end0 > 0 else None
    if grid is None:
        raise PlanningError("retime: the timing law does not move along the path")
    u_nom = np.interp(grid, s_nom[0], s_nom[1])
    u_cur = u_nom.copy()
    half = opt.smoothing_s * float(np.max(u_nom))
    gain = np.linalg.norm(path.path_derivatives(grid)[1], axis=1)  # path speed per unit of U (1 for paths)
    min_speed = opt.min_speed_m_s / gain
    s_cur = s_nom
    accel = opt.acceleration_m_s2 / float(np.max(gain))
    it = 0
    while max(float(v.max()) for v in ratios.values()) > opt.margin:
        if it == opt.max_iterations:
            worst = max(ratios, key=lambda k: float(ratios[k].max()))
            raise PlanningError(
                f"retime: after {it} re-plans the {worst} demand is still {ratios[worst].max():.3g} of its limit "
                f"(margin {opt.margin:g}); raise max_iterations or the limits, or change the path"
            )
        it += 1
        in_change = np.abs(s_cur[2]) > 0.2 * accel
        accel = _adapt_acceleration(accel, ratios, in_change, opt.margin)
        # speed changes are fixed by the acceleration bound; steady stretches by slowing down
        f = np.where(in_change, 1.0, _speed_limit(ratios, target))
        factor = np.interp(grid, s_cur[0], f)
        cur_on_grid = np.interp(grid, s_cur[0], s_cur[1])
        limit = np.minimum(u_nom, cur_on_grid * factor)
        u_cur = _smooth_below(grid, limit, half, accel)
        if np.any(u_cur < min_speed):
            worst = max(ratios, key=lambda k: float(ratios[k].max()))
            i = int(np.argmax(ratios[worst]))
            raise PlanningError(
                f"retime: fitting the {worst} demand ({ratios[worst][i]:.3g} of its limit at t = {ref.t[i]:.6g} s) "
                f"needs a speed below the minimum {opt.min_speed_m_s:g} m/s; this demand does not fall enough "
                "with speed (e.g. a fin angle set by the curvature): widen the turn or raise the limit"
            )
        law: Any = _timing_law(grid, u_cur)
        if law.duration_s < horizon:
            raise PlanningError(
                f"retime: the slowed timing law covers the path's {grid[-1]:.6g} m in {law.duration_s:.6g} s, "
                f"less than the horizon {horizon:g} s"
            )
        ref = plan_fn(TimedPath(path, law))
        s_cur = law.arc_length(ref.t)
        ratios = demand_ratios(ref, envelope)
    report = RetimeReport(
        iterations=it,
        margin=opt.margin,
        max_ratio_before=before,
        max_ratio_after={k: float(v.max()) for k, v in ratios.items()},
        arc_length_before_m=s_end0,
        arc_length_after_m=float(s_cur[0, -1]),
        speed_profile_s_m=grid,
        speed_profile_m_s=u_cur,
        options=opt,
        acceleration_used_m_s2=accel * float(np.max(gain)),
        timing_law=None if it == 0 else law,
        profile_unit="1 (time warp)" if isinstance(path, _CurveAsPath) else "m/s",
    )
    return ref, report


def plan_scenario(
    scenario: Any,
    *,
    options: RetimeOptions | None = None,
    mode: str | None = None,
    duration: float | None = None,
    dt: float | None = None,
) -> tuple[Reference, RetimeReport]:
    """``Scenario.plan()`` with retiming: the scenario's curve slowed to fit its actuator envelope.

    The envelope is the scenario's fin limit (or the vehicle's), the vehicle's fin rate limit and the
    scenario's thrust limit.  The returned reference is planned once more with every limit of the
    scenario in force, so its report is the one ``auvtrack plan`` prints for any plan.
    """
    from ._planner import plan

    v = scenario.vehicle
    fin_limit = v.actuators.fin_limit_rad if scenario.fin_limit_rad is None else scenario.fin_limit_rad
    envelope = Envelope(
        fin_limit_rad=fin_limit,
        fin_rate_limit_rad_s=v.actuators.fin_rate_limit_rad_s,
        thrust_limit_N=scenario.thrust_limit_N,
    )
    common = dict(
        mode=scenario.mode if mode is None else mode,
        duration=scenario.duration_s if duration is None else duration,
        dt=scenario.dt_s if dt is None else dt,
        vehicle=v,
        environment=scenario.environment,
        pitch_margin_rad=scenario.pitch_margin_rad,
        min_surge_m_s=scenario.min_surge_m_s,
    )

    def relaxed(c: Curve) -> Reference:
        return plan(c, fin_limit_rad=math.pi / 2, thrust_limit_N=None, **common)

    _, report = retime(relaxed, scenario.curve, envelope, timing=scenario.timing, options=options)
    law = report.timing_law
    curve = scenario.curve if law is None else TimedPath(_as_path(scenario), law)
    ref = plan(curve, fin_limit_rad=fin_limit, thrust_limit_N=scenario.thrust_limit_N, **common)
    return ref, report


def _as_path(scenario: Any) -> Any:
    return _CurveAsPath(scenario.curve) if scenario.timing is None else scenario.curve
