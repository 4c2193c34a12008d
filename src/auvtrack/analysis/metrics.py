"""Time-series metrics used by the claims of Sec. IV: settling time, saturation fraction, steady value;
and the command-rate metric of the NMPC summaries (``max_fin_cmd_rate_deg_s``).

All functions are pure (numpy in, floats out) and work on the sampled signals of a run.
"""

from __future__ import annotations

import math

import numpy as np

from ..models.kinematics import wrap_angle

__all__ = [
    "settling_time",
    "saturation_fraction",
    "steady_value",
    "first_time_above",
    "max_fin_cmd_rate_deg_s",
    "tracking_errors",
]


def steady_value(t, y, *, tail_fraction: float = 0.1) -> float:
    """Median of ``y`` over the last ``tail_fraction`` of the time span (the steady-state value)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.size == 0:
        return math.nan
    t0 = t[-1] - tail_fraction * (t[-1] - t[0])
    return float(np.median(y[t >= t0]))


def settling_time(t, y, *, band: float, target: float | None = 0.0) -> float:
    """Earliest time after which ``|y - target| <= band`` holds for every later sample.

    Parameters
    ----------
    t : (N,) array [s]
    y : (N,) array
    band : float (> 0)
        Half-width of the settling band, same unit as ``y``.
    target : float or None
        Value to settle to; ``None`` uses ``steady_value()``.

    Returns
    -------
    float [s] : ``t[0]`` if ``y`` is always in the band; ``inf`` if the last sample is outside it
    (never settles) or ``y`` contains NaN.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if band <= 0 or not math.isfinite(band):
        raise ValueError(f"band must be a finite number > 0, got {band!r}")
    if t.size == 0 or not np.all(np.isfinite(y)):
        return math.inf
    c = steady_value(t, y) if target is None else float(target)
    outside = np.abs(y - c) > band
    if not outside.any():
        return float(t[0])
    last = int(np.nonzero(outside)[0][-1])
    if last == t.size - 1:
        return math.inf
    return float(t[last + 1])


def saturation_fraction(command, limit: float) -> float:
    """Fraction of samples with ``|command| > limit`` (strictly; NaN samples are not counted)."""
    c = np.asarray(command, dtype=float)
    c = c[np.isfinite(c)]
    if c.size == 0:
        return math.nan
    return float(np.mean(np.abs(c) > limit))


def first_time_above(t, y, level: float) -> float:
    """First time with ``|y| > level``; ``nan`` if never."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    idx = np.nonzero(np.abs(y) > level)[0]
    return float(t[idx[0]]) if idx.size else math.nan


def max_fin_cmd_rate_deg_s(fin_commands_rad: np.ndarray, period_s: float) -> float:
    """Largest fin command rate [deg/s]: ``max_k,i |c[k, i] - c[k-1, i]|`` in degrees, divided by ``period_s``.

    The one definition of the NMPC summaries' ``max_fin_cmd_rate_deg_s``.  ``fin_commands_rad`` (K, m):
    the fin commands [rad] the controller sent, one row per control step of ``period_s`` [s] (the
    rudder and stern columns).  Only consecutive commands are compared: the move of the first command
    from the fins' state at the start is not counted.  0.0 with fewer than two commands.  It is the
    quantity the NMPC's rate limit ``|delta_cmd,j - delta_cmd,j-1| <= rate h`` bounds (``control/nmpc.py``).
    """
    c = np.asarray(fin_commands_rad, dtype=float)
    if len(c) < 2:
        return 0.0
    return float(np.degrees(np.max(np.abs(np.diff(c, axis=0)))) / period_s)


def tracking_errors(X: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample tracking errors of states ``X`` against the reference ``R`` (both (N, >= 12), ``STATE_LABELS``
    order): the position error |eta1 - eta1_ref| [m] (N,) and the wrapped Euler-angle errors
    |wrap(eta2 - eta2_ref)| [deg] (N, 3) (``models.kinematics.wrap_angle``)."""
    epos = np.linalg.norm(X[:, 6:9] - R[:, 6:9], axis=1)
    eeul = np.degrees(np.abs(wrap_angle(X[:, 9:12] - R[:, 9:12])))
    return epos, eeul
