"""Side-by-side metrics of finished runs (issue #14 item 4): the same numbers for every controller.

For one run (a :class:`~auvtrack.simulation.result.SimulationResult`, or a run's time series table,
``auvtrack.analysis.reproduction.TIMESERIES_COLUMNS``) :func:`comparison_metrics` gives

* **path error**: distance of the actual position to the path the controller was given, the closest
  point of a polyline (:func:`polyline_distance`).  For a trajectory tracker the path is the reference
  curve (the polyline through the reference positions, dense); for a path follower the given polyline
  (e.g. the waypoints).  A second polyline (``polyline``) is measured the same way, so trackers and
  followers are also compared on the same waypoint polyline;
* **tracking errors** (when the run has a reference): position error |p - p_ref| and Euler-angle error
  |wrap(Theta - Theta_ref)| (RMS, max, final), and the settling time of the position error;
* **control effort**: the integral of |shaft power| when it is given (a plant with a shaft state, e.g.
  :func:`remus100_shaft_power`), else of |T u| (thrust times surge speed);
* **fin activity**: the total variation of each applied fin angle, sum |delta_{k+1} - delta_k| (the
  integral of |fin rate| of the sampled, piecewise-linear angle);
* **time at each actuator limit**: the fraction of the run's time with |input| at its limit;
* **compute time per control step** (median and 99th percentile) when the result's ``stats`` carry the
  per-step times (``solve_time_s``).

Time integrals and fractions treat each sample k as held on [t_k, t_{k+1}) (the inputs are applied so;
the last sample has no weight).  Metrics are taken from ``start_time_s`` on (default: the whole run), over
the samples where the signals are finite (the count of the others is reported as ``nonfinite_samples``).
SI units and radians throughout.  Pure: numpy and scipy, no I/O.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..models.kinematics import wrap_angle
from .metrics import settling_time

__all__ = [
    "FIN_NAMES",
    "DEFAULT_SETTLE_BAND_M",
    "polyline_distance",
    "hold_weights",
    "hold_integral",
    "total_variation",
    "time_at_limit_fraction",
    "step_time_stats",
    "remus100_shaft_power",
    "comparison_metrics",
]

FIN_NAMES = ("delta_r", "delta_s", "delta_b")
DEFAULT_SETTLE_BAND_M = 0.05  # as the campaign's settle_position_m default
_LIMIT_RTOL = 1e-6
_MAX_PAIRS = 2_000_000  # query points x candidate segments per block of polyline_distance


# ----------------------------------------------------------------------------- geometry


def _segment_distance(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points q to segments [a, b] (broadcasting over leading axes, last axis xyz)."""
    ab = b - a
    ll = np.einsum("...i,...i->...", ab, ab)
    s = np.einsum("...i,...i->...", q - a, ab) / np.where(ll > 0.0, ll, 1.0)
    s = np.clip(np.where(ll > 0.0, s, 0.0), 0.0, 1.0)
    return np.linalg.norm(q - (a + s[..., None] * ab), axis=-1)


def polyline_distance(points, vertices) -> np.ndarray:
    """Distance of each point to the closest point of a polyline (exact).

    Parameters
    ----------
    points : (N, 3) array [m]
    vertices : (M, 3) array [m], M >= 1
        The polyline's vertices in order (one vertex: the distance to that point).

    Returns
    -------
    (N,) array [m]

    Notes
    -----
    The k segments with the nearest midpoints (k-d tree) are checked exactly; a point is done when no
    other segment can be closer: every other segment is at least (k-th midpoint distance - half the
    longest segment) away.  Otherwise k is doubled, up to every segment.
    """
    from scipy.spatial import cKDTree

    P = np.asarray(points, dtype=float).reshape(-1, 3)
    V = np.asarray(vertices, dtype=float).reshape(-1, 3)
    if len(V) == 0:
        raise ValueError("the polyline needs at least one vertex")
    if len(V) == 1:
        return np.linalg.norm(P - V[0], axis=1)
    A, B = V[:-1], V[1:]
    half = 0.5 * float(np.linalg.norm(B - A, axis=1).max())
    tree = cKDTree(0.5 * (A + B))
    out = np.full(len(P), np.inf)
    todo = np.arange(len(P))
    k = min(8, len(A))
    while todo.size:
        unresolved = []
        block = max(1, _MAX_PAIRS // k)
        for i in range(0, todo.size, block):
            idx = todo[i : i + block]
            dk, jk = tree.query(P[idx], k=k)
            dk, jk = dk.reshape(len(idx), -1), jk.reshape(len(idx), -1)
            out[idx] = _segment_distance(P[idx][:, None, :], A[jk], B[jk]).min(axis=1)
            if k < len(A):
                unresolved.append(idx[out[idx] > dk[:, -1] - half])
        todo = np.concatenate(unresolved) if unresolved else np.zeros(0, dtype=int)
        k = min(2 * k, len(A))
    return out


# ----------------------------------------------------------------------------- time integrals


def hold_weights(t) -> np.ndarray:
    """Sample weights of a zero-order hold: w_k = t_{k+1} - t_k, and 0 for the last sample."""
    t = np.asarray(t, dtype=float)
    return np.r_[np.diff(t), 0.0] if t.size else t


def hold_integral(t, y) -> float:
    """Integral of y held on [t_k, t_{k+1}): sum_k y_k (t_{k+1} - t_k)."""
    return float(np.sum(hold_weights(t) * np.asarray(y, dtype=float)))


def total_variation(y) -> float:
    """sum |y_{k+1} - y_k|: the integral of |dy/dt| of the piecewise-linear signal."""
    return float(np.sum(np.abs(np.diff(np.asarray(y, dtype=float)))))


def time_at_limit_fraction(t, u, limit: float, *, rtol: float = _LIMIT_RTOL) -> float:
    """Fraction of the time with |u| >= limit (1 - rtol), each sample held on [t_k, t_{k+1})."""
    if not (math.isfinite(limit) and limit > 0):
        raise ValueError(f"limit must be a finite number > 0, got {limit!r}")
    w = hold_weights(t)
    total = float(w.sum())
    if total <= 0.0:
        return math.nan
    at = np.abs(np.asarray(u, dtype=float)) >= limit * (1.0 - rtol)
    return float(np.sum(w * at) / total)


def step_time_stats(times_s) -> dict[str, float]:
    """Median and 99th percentile of per-control-step compute times [s] (every step, the first included)."""
    times = np.asarray(times_s, dtype=float)
    times = times[np.isfinite(times)]
    if times.size == 0:
        raise ValueError("no finite step times")
    return {"median": float(np.median(times)), "p99": float(np.percentile(times, 99))}


def remus100_shaft_power(n_rpm, speed, params) -> np.ndarray:
    """Shaft power |K_prop| |omega| [W] of the REMUS 100 propeller (torque K_prop of
    :func:`auvtrack.models.remus100.remus100_propeller`, omega = 2 pi n / 60) at each sample."""
    from ..models.remus100 import remus100_propeller

    n = np.asarray(n_rpm, dtype=float)
    U = np.broadcast_to(np.asarray(speed, dtype=float), n.shape)
    torque = np.array([remus100_propeller(ni / 60.0, ui, params)[1] for ni, ui in zip(n.ravel(), U.ravel())])
    return np.abs(torque.reshape(n.shape)) * np.abs(n) * (2.0 * math.pi / 60.0)


# ----------------------------------------------------------------------------- one run


def _signals(run: Any) -> tuple[dict[str, np.ndarray], Mapping[str, Any]]:
    """Columns by name, and the stats, of a SimulationResult or a mapping of columns."""
    if hasattr(run, "signal_names") and hasattr(run, "signal"):
        return {n: np.asarray(run.signal(n), dtype=float) for n in run.signal_names()}, dict(run.stats)
    return {str(k): np.asarray(v, dtype=float) for k, v in run.items()}, {}


def _stats_triplet(prefix: str, unit: str, e: np.ndarray) -> dict[str, float]:
    return {
        f"rms_{prefix}_{unit}": float(np.sqrt(np.mean(e**2))),
        f"max_{prefix}_{unit}": float(np.max(e)),
        f"final_{prefix}_{unit}": float(e[-1]),
    }


def _tracking(c: dict, t: np.ndarray, settle_band_m: float) -> dict[str, float]:
    e_pos = np.linalg.norm(np.stack([c[s] - c[f"{s}_ref"] for s in "xyz"], axis=1), axis=1)
    e_eul = np.linalg.norm(
        np.stack([wrap_angle(c[s] - c[f"{s}_ref"]) for s in ("phi", "theta", "psi")], axis=1), axis=1
    )
    out = _stats_triplet("position_error", "m", e_pos) | _stats_triplet("euler_error", "rad", e_eul)
    out["settle_time_s"] = settling_time(t, e_pos, band=settle_band_m, target=0.0)
    return out


def _path_errors(pos: np.ndarray, c: dict, path, polyline) -> dict[str, float]:
    out: dict[str, float] = {}
    if path is None and all(f"{s}_ref" in c for s in "xyz"):
        path = np.stack([c["x_ref"], c["y_ref"], c["z_ref"]], axis=1)
        path = path[np.isfinite(path).all(axis=1)]
    for key, curve in (("path", path), ("polyline", polyline)):
        if curve is not None:
            d = polyline_distance(pos, curve)
            out[f"rms_{key}_error_m"] = float(np.sqrt(np.mean(d**2)))
            out[f"max_{key}_error_m"] = float(np.max(d))
    return out


def _actuators(c: dict, t: np.ndarray, limits: Mapping[str, float], shaft_power) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if shaft_power is not None:
        out["control_effort_J"] = hold_integral(t, np.abs(shaft_power))
        out["effort_basis"] = "shaft_power"
    elif "T" in c and "u" in c:
        out["control_effort_J"] = hold_integral(t, np.abs(c["T"] * c["u"]))
        out["effort_basis"] = "thrust_speed"
    fins = [f for f in FIN_NAMES if f in c]
    for f in fins:
        out[f"fin_activity_{f}_rad"] = total_variation(c[f])
    if fins:
        out["fin_activity_rad"] = sum(out[f"fin_activity_{f}_rad"] for f in fins)
    for name, limit in limits.items():
        if name in c:
            out[f"time_at_limit_{name}"] = time_at_limit_fraction(t, c[name], float(limit))
    return out


def comparison_metrics(
    run: Any,
    *,
    path=None,
    polyline=None,
    limits: Mapping[str, float] | None = None,
    shaft_power=None,
    step_times_s=None,
    settle_band_m: float = DEFAULT_SETTLE_BAND_M,
    start_time_s: float | None = None,
) -> dict[str, Any]:
    """The side-by-side metrics of one finished run (see the module docstring).

    Parameters
    ----------
    run : SimulationResult or mapping column -> (N,) array
        Needs ``t``, ``x``, ``y``, ``z``; uses the reference (``x_ref`` ...), ``phi`` ..., ``T``, ``u``,
        the fins and the inputs named in ``limits`` when present.
    path : (M, 3) array, optional
        The path the controller was given; default: the reference curve (a trajectory tracker).
    polyline : (K, 3) array, optional
        A second path to measure the distance to (e.g. the waypoint polyline, for every controller).
    limits : mapping input name -> limit, optional
        Magnitude limits (SI, radians for fins) for the time-at-limit fractions.
    shaft_power : (N,) array [W], optional
        Shaft power of a plant with a shaft state; the effort is then its integral, not |T u|'s.
    step_times_s : (n,) array [s], optional
        Compute time per control step; default ``run.stats["solve_time_s"]`` when present.
    settle_band_m : float
        Band of the position error's settling time [m].
    start_time_s : float, optional
        Evaluate from this time on (e.g. after the first waypoint); default: the whole run.

    Returns
    -------
    dict
        ``rms/max_path_error_m`` (and ``rms/max_polyline_error_m``); with a reference
        ``rms/max/final_position_error_m``, ``rms/max/final_euler_error_rad``, ``settle_time_s`` (inf if
        never settled); ``control_effort_J`` and ``effort_basis``; ``fin_activity_rad`` (and per fin);
        ``time_at_limit_<input>``; ``time_per_step_median_s``, ``time_per_step_p99_s``;
        ``samples``, ``nonfinite_samples``, ``duration_s``.

    Raises
    ------
    ValueError
        A needed column is missing, or no finite sample is left from ``start_time_s`` on.
    """
    c, stats = _signals(run)
    missing = [k for k in ("t", "x", "y", "z") if k not in c]
    if missing:
        raise ValueError(f"the run lacks column(s) {', '.join(missing)}")
    limits = dict(limits or {})
    shaft = None if shaft_power is None else np.asarray(shaft_power, dtype=float)
    keep = c["t"] >= (c["t"][0] if start_time_s is None else start_time_s)
    used = [k for k in c if k != "V3" and not k.endswith("_cmd")]
    finite = np.all([np.isfinite(c[k]) for k in used], axis=0) & (True if shaft is None else np.isfinite(shaft))
    sel = keep & finite
    if sel.sum() < 2:
        raise ValueError("fewer than 2 finite samples to evaluate")
    c = {k: v[sel] for k, v in c.items()}
    t = c["t"]
    out: dict[str, Any] = dict(
        samples=int(sel.sum()), nonfinite_samples=int((keep & ~finite).sum()), duration_s=float(t[-1] - t[0])
    )
    pos = np.stack([c["x"], c["y"], c["z"]], axis=1)
    out |= _path_errors(pos, c, path, polyline)
    if all(f"{s}_ref" in c for s in ("x", "y", "z", "phi", "theta", "psi")):
        out |= _tracking(c, t, settle_band_m)
    out |= _actuators(c, t, limits, None if shaft is None else shaft[sel])
    times = stats.get("solve_time_s") if step_times_s is None else step_times_s
    if times is not None and np.size(times):
        s = step_time_stats(times)
        out["time_per_step_median_s"], out["time_per_step_p99_s"] = s["median"], s["p99"]
    return out
