"""Feasibility checks of the planner: the curve before planning, the reference and its inputs after."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import PlanningError
from ._kernels_checks import curve_check_stats
from ._modes import _curve_derivs

__all__ = ["FD_STEP_S", "FD_STRIDE", "fd_error", "fine_grid", "grid_samples"]

FD_STEP_S = 1e-3
"""Step h [s] of the finite-difference check of the reference's state_dot (``fd_error``)."""
FD_STRIDE = 3
"""The finite-difference check runs at every ``FD_STRIDE``-th grid point (3: prime to the power-of-two node spacing
of the compiled integration, so the checked points fall at every position between its nodes)."""


# ----------------------------------------------------------------------------- checks
def _where(t: Any, pos: Any) -> str:
    return f"t = {t:.6g} s (x, y, z = {pos[0]:.4g}, {pos[1]:.4g}, {pos[2]:.4g} m)"


def fine_grid(t: Any) -> np.ndarray:
    """The grid t and its midpoints, where ``_check_curve`` samples the curve."""
    return np.linspace(t[0], t[-1], 2 * (t.size - 1) + 1)


def grid_samples(t: Any, d: Any) -> np.ndarray | None:
    """The grid's part of the curve samples d of ``_check_curve`` (every other one), if their times are the grid's
    own (so the planner need not sample the grid again), else None."""
    return np.ascontiguousarray(d[:, ::2]) if np.array_equal(fine_grid(t)[::2], t) else None


def _check_curve(curve: Any, t: Any, pitch_margin_rad: Any, min_surge_m_s: Any) -> Any:
    """Sample the curve on the grid and its midpoints (``fine_grid``); raise PlanningError for unusable curves
    (the reductions in one compiled pass: ``planning._kernels_checks``)."""
    dt = t[1] - t[0]
    tf = fine_grid(t)
    d = _curve_derivs(curve, tf)
    ext, idx = curve_check_stats(d, dt)
    if idx[0] >= 0:
        raise PlanningError(f"the curve returns NaN or inf at t = {tf[idx[0]]:.6g} s; check its parameters")
    i = int(idx[1])
    if ext[1] <= min_surge_m_s:
        raise PlanningError(
            f"the curve's speed |c'(t)| = {ext[1]:.4g} m/s at {_where(tf[i], d[0, i])} is not above the minimum surge "
            f"speed {min_surge_m_s:g} m/s; model (6) and the fin feedforward need u > 0: keep the vehicle moving"
        )
    i = int(idx[2])
    if math.pi / 2 - abs(ext[2]) < pitch_margin_rad:
        raise PlanningError(
            f"the curve's flight-path angle reaches {math.degrees(ext[2]):.3f} deg at {_where(tf[i], d[0, i])}, "
            f"within {math.degrees(pitch_margin_rad):.3g} deg of +/-90 deg where the Euler kinematics (5) are "
            "singular; make the dive or climb shallower"
        )
    # jerk continuity: a jump shows as a midpoint far from the mean of the ends
    j = int(idx[3])
    if ext[4] > 0 and ext[3] > 0.02 * ext[4]:
        raise PlanningError(
            f"the curve is not smooth enough: its jerk is discontinuous (or varies faster than dt) near {_where(tf[2 * j + 1], d[0, 2 * j + 1])}: "
            f"jump {ext[3]:.3g} m/s^3; the feedforward needs a C^3 curve: smooth the curve (or reduce dt)"
        )
    # derivative consistency (Simpson on each step) for position, velocity, acceleration.  The jerk of a
    # C^3 curve may have kinks (e.g. at the end of a speed ramp), where Simpson's rule is only O(dt^2)
    # accurate: hence the looser tolerance on the last check; a jump of c'' still fails it.
    names = ("position", "velocity", "acceleration", "jerk")
    for k, rtol in enumerate((1e-5, 1e-5, 1e-2)):
        defect, scale, j = ext[5 + k], ext[8 + k], int(idx[5 + k])
        if defect > rtol * scale:
            raise PlanningError(
                f"the curve is not smooth enough or its derivatives are inconsistent: the change of the {names[k]} "
                f"over [{tf[2 * j]:.6g}, {tf[2 * j + 2]:.6g}] s differs from the integral of the {names[k + 1]} "
                f"by {defect:.3g} (tolerance {rtol * scale:.3g}); the planner needs a C^3 curve with exact "
                "derivatives (position, velocity, acceleration, jerk)"
            )
    return d


def fd_error(evaluate: Any, t: Any, state_dot: Any) -> float:
    """max |FD - state_dot| of the reference, FD the fourth-order central difference of the reference's *state*
    (f(t - 2h) - 8 f(t - h) + 8 f(t + h) - f(t + 2h)) / (12 h), h = ``FD_STEP_S``, evaluated at the shifted times (an
    independent check: differences of states, not the derivative code), at every ``FD_STRIDE``-th grid point whose
    stencil lies in the horizon (the first such point, then every third; docs/planning.md, "The report")."""
    h = FD_STEP_S
    inner = np.flatnonzero((t - 2 * h >= t[0]) & (t + 2 * h <= t[-1]))[::FD_STRIDE]
    if inner.size == 0:
        return 0.0
    ti = t[inner]
    state_of = getattr(evaluate, "state_only", None) or (lambda tt: evaluate(tt)[0])
    f = {k: state_of(ti + k * h) for k in (-2, -1, 1, 2)}
    fd = (f[-2] - 8.0 * f[-1] + 8.0 * f[1] - f[2]) / (12.0 * h)
    return float(np.max(np.abs(fd - state_dot[inner])))


def _check_feasible(
    ref_t: Any, state: Any, ff: Any, fin_limit: Any, pitch_margin: Any, min_surge: Any, thrust_limit: Any
) -> Any:
    pos = state[:, 6:9]
    bad = ~np.all(np.isfinite(state), axis=1) | ~np.all(np.isfinite(ff), axis=1)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise PlanningError(f"the reference becomes NaN or inf at t = {ref_t[i]:.6g} s; the curve is not flyable there")
    u = state[:, 0]
    i = int(np.argmin(u))
    if u[i] <= min_surge:
        raise PlanningError(
            f"surge speed u = {u[i]:.4g} m/s at {_where(ref_t[i], pos[i])} is not above the minimum "
            f"{min_surge:g} m/s (the paper assumes u != 0); fly faster or with less sideslip"
        )
    th = state[:, 10]
    i = int(np.argmax(np.abs(th)))
    if math.pi / 2 - abs(th[i]) < pitch_margin:
        raise PlanningError(
            f"pitch theta = {math.degrees(th[i]):.3f} deg at {_where(ref_t[i], pos[i])} is within "
            f"{math.degrees(pitch_margin):.3g} deg of +/-90 deg (J2 (5) singular); make the curve shallower"
        )
    for col, name, eq in ((1, "rudder delta_r", "(6f)"), (2, "stern plane delta_s", "(6e)")):
        i = int(np.argmax(np.abs(ff[:, col])))
        if abs(ff[i, col]) > fin_limit:
            raise PlanningError(
                f"{name} = {math.degrees(ff[i, col]):.2f} deg needed by {eq} at {_where(ref_t[i], pos[i])} exceeds "
                f"the fin limit {math.degrees(fin_limit):.3g} deg; reduce the curvature or the rate of change of "
                "curvature there, change the speed (plan --retime slows it where needed), or raise fin_limit_rad"
            )
    if thrust_limit is not None:
        i = int(np.argmax(np.abs(ff[:, 0])))
        if abs(ff[i, 0]) > thrust_limit:
            raise PlanningError(
                f"thrust T = {ff[i, 0]:.4g} N needed by (6a) at {_where(ref_t[i], pos[i])} exceeds the "
                f"limit {thrust_limit:g} N; reduce the speed or the acceleration (plan --retime slows the timing "
                "law where needed), or raise thrust_limit_N"
            )
