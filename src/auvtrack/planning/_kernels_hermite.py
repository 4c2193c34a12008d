"""The quintic Hermite interpolant of the compiled consistent planner's nodes (``planning._kernels``), compiled.

Between the nodes the state is the quintic Hermite interpolant of y, y_dot and y_ddot, C^2 across the nodes;
``_hermite`` evaluates it, ``_hermite_rate`` its time derivative (for the interpolant's defect check).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

__all__: list[str] = []


@njit(cache=True)
def _hermite(t0: float, h: float, TN: Any, Y: Any, F: Any, G: Any, tq: Any, out: Any) -> None:  # pragma: no cover
    """Quintic Hermite interpolant of (y, y', y'') on the nodes (``_locate``), at the times tq."""
    last = Y.shape[0] - 2
    for n in range(tq.shape[0]):
        if TN.shape[0] == 0:
            x = (tq[n] - t0) / h
            j = min(max(int(np.floor(x)), 0), last)
            s = x - j
            hj = h
        else:
            j = min(max(int(np.searchsorted(TN, tq[n], side="right")) - 1, 0), last)
            hj = TN[j + 1] - TN[j]
            s = (tq[n] - TN[j]) / hj
        s2 = s * s
        s3 = s2 * s
        s4 = s3 * s
        s5 = s4 * s
        h00 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5
        h10 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5
        h20 = 0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5)
        h01 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5
        h11 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5
        h21 = 0.5 * (s3 - 2.0 * s4 + s5)
        for c in range(4):
            out[n, c] = (
                h00 * Y[j, c]
                + hj * h10 * F[j, c]
                + hj * hj * h20 * G[j, c]
                + h01 * Y[j + 1, c]
                + hj * h11 * F[j + 1, c]
                + hj * hj * h21 * G[j + 1, c]
            )


@njit(cache=True)
def _hermite_rate(t0: float, h: float, Y: Any, F: Any, G: Any, tq: Any, out: Any) -> None:  # pragma: no cover
    """Time derivative of the ``_hermite`` interpolant at the times tq."""
    last = Y.shape[0] - 2
    for n in range(tq.shape[0]):
        x = (tq[n] - t0) / h
        j = min(max(int(np.floor(x)), 0), last)
        s = x - j
        s2 = s * s
        s3 = s2 * s
        s4 = s3 * s
        d00 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4
        d10 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4
        d20 = 0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4)
        d11 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4
        d21 = 0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4)
        for c in range(4):
            out[n, c] = (
                d00 * (Y[j, c] - Y[j + 1, c]) / h
                + d10 * F[j, c]
                + h * d20 * G[j, c]
                + d11 * F[j + 1, c]
                + h * d21 * G[j + 1, c]
            )
