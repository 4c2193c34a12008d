"""The curve checks' reductions (``planning._checks._check_curve``) in one compiled pass (issue #12 item 6).

The checks sample the curve on the grid and its midpoints (d: (4, M, 3), M = 2 n + 1: position, velocity,
acceleration, jerk) and look at: finiteness, the least speed |c'|, the largest |flight-path angle|
atan2(-c'_z, |c'_xy|), the jerk's midpoint defect |J_mid - (J_lo + J_hi) / 2| against max |J|, and, for the
position, velocity and acceleration, Simpson's rule on each grid step, |d_k(hi) - d_k(lo) - dt / 6 (d_k+1(lo) +
4 d_k+1(mid) + d_k+1(hi))| against dt max |d_k+1| + 1e-12 (1 + max |d_k|).  This pass returns the index and
value of each extreme (the first one, like numpy's argmin / argmax); ``_check_curve`` raises from them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

__all__ = ["curve_check_stats"]


@njit(cache=True)
def _norm3(d: Any, k: int, i: int) -> float:  # pragma: no cover - compiled
    return math.sqrt(d[k, i, 0] * d[k, i, 0] + d[k, i, 1] * d[k, i, 1] + d[k, i, 2] * d[k, i, 2])


@njit(cache=True)
def _stats(d: Any, dt: float, ext: Any, idx: Any) -> None:  # pragma: no cover - compiled
    """ext / idx: 0 first non-finite sample (idx only, -1 if none), 1 least speed, 2 largest |flight-path angle|
    (signed value), 3 largest jerk defect, 4 max |J|, 5-7 largest Simpson defect of d_0..d_2, 8-10 their scales."""
    M = d.shape[1]
    idx[0] = -1
    for i in range(M):
        for k in range(4):
            for c in range(3):
                if idx[0] < 0 and not np.isfinite(d[k, i, c]):
                    idx[0] = i
    if idx[0] >= 0:
        return
    ext[1], ext[2], ext[4] = np.inf, 0.0, 0.0
    absmax = np.zeros(4)
    for i in range(M):
        U = _norm3(d, 1, i)
        if U < ext[1]:
            ext[1], idx[1] = U, i
        gam = math.atan2(-d[1, i, 2], math.hypot(d[1, i, 0], d[1, i, 1]))
        if abs(gam) > abs(ext[2]) or i == 0:
            ext[2], idx[2] = gam, i
        ext[4] = max(ext[4], _norm3(d, 3, i))
        for k in range(4):
            absmax[k] = max(absmax[k], abs(d[k, i, 0]), abs(d[k, i, 1]), abs(d[k, i, 2]))
    ext[3], idx[3] = -1.0, 0
    for k in range(3):
        ext[5 + k], idx[5 + k] = -1.0, 0
        top = 0.0
        for i in range(M):
            top = max(top, _norm3(d, k + 1, i))
        ext[8 + k] = dt * top + 1e-12 * (1.0 + absmax[k])
    for j in range((M - 1) // 2):
        e = 0.0
        for c in range(3):
            x = d[3, 2 * j + 1, c] - 0.5 * (d[3, 2 * j, c] + d[3, 2 * j + 2, c])
            e += x * x
        if math.sqrt(e) > ext[3]:
            ext[3], idx[3] = math.sqrt(e), j
        for k in range(3):
            e = 0.0
            for c in range(3):
                simpson = dt / 6.0 * (d[k + 1, 2 * j, c] + 4.0 * d[k + 1, 2 * j + 1, c] + d[k + 1, 2 * j + 2, c])
                x = d[k, 2 * j + 2, c] - d[k, 2 * j, c] - simpson
                e += x * x
            if math.sqrt(e) > ext[5 + k]:
                ext[5 + k], idx[5 + k] = math.sqrt(e), j


def curve_check_stats(d: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(values (11,), indices (11,)) of the checks' extremes on the curve samples d (4, 2 n + 1, 3) (``_stats``)."""
    ext, idx = np.zeros(11), np.zeros(11, dtype=np.int64)
    _stats(np.ascontiguousarray(d, dtype=np.float64), float(dt), ext, idx)
    return ext, idx
