"""The consistent planner's per-sample work, compiled: the ODE right-hand side and the evaluation.

Both run the generic sources of ``planning._modes`` (``consistent_core``, ``feedforward_core``, which
run the models' own ``register_jitable`` equations) inside ``numba.njit(cache=True)`` loops.  Time
derivatives come by the complex step: the ODE state, c' and c'' enter as x + i h x_dot, with
x_dot = (ODE right-hand side, c'', c'''), and every quantity comes out as value + i h d/dt value.
For the operations the sources use (arithmetic, sin, cos) this is forward-mode differentiation,
the same as the dual numbers of ``planning._dual`` (h = 2^-500, a power of two: scaling by it is
exact, and h^2 terms vanish below the value's rounding).  ``plan(backend="numpy")`` runs the same
sources in Python on dual numbers; the two agree to rounding (tests/unit/test_planning_compiled.py).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from ._modes import consistent_core, feedforward_core

__all__ = ["STEP", "consistent_rhs", "consistent_evaluate"]

STEP = 2.0**-500
"""Complex step h [-]; a power of two."""


@njit(cache=True)
def _rhs(P: Any, y: Any, V: Any, A: Any, out: Any) -> None:  # pragma: no cover - compiled
    _, _, _, rates, e2d = consistent_core(P, y[0], y[1], y[2], y[3], (V[0], V[1], V[2]), (A[0], A[1], A[2]))
    out[0] = e2d[0]
    out[1] = e2d[1]
    out[2] = e2d[2]
    out[3] = rates[3]


def consistent_rhs(P: Any, y: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
    """(phi_dot, theta_dot, psi_dot, p_dot) of the consistent planning ODE at one state y (4,)."""
    out = np.empty(4)
    _rhs(P, np.ascontiguousarray(y, dtype=np.float64), V, A, out)
    return out


@njit(cache=True)
def _evaluate(P: Any, Y: Any, YD: Any, D: Any, h: float, S: Any, SD: Any, FF: Any, G: Any) -> None:  # pragma: no cover
    """Reference rows k from the ODE states Y[k] and the curve D[:, k]; YD[k] = ODE right-hand side at Y[k]
    if YD has rows (else computed here); G[k] = its time derivative (the complex step's ODE part)."""
    given = YD.shape[0] == Y.shape[0]
    for k in range(Y.shape[0]):
        y = Y[k]
        V = (D[1, k, 0], D[1, k, 1], D[1, k, 2])
        A = (D[2, k, 0], D[2, k, 1], D[2, k, 2])
        if given:
            yd = (YD[k, 0], YD[k, 1], YD[k, 2], YD[k, 3])
        else:
            _, _, _, r0, e0 = consistent_core(P, y[0], y[1], y[2], y[3], V, A)
            yd = (e0[0], e0[1], e0[2], r0[3])
        Vc = (complex(V[0], h * A[0]), complex(V[1], h * A[1]), complex(V[2], h * A[2]))
        Ac = (
            complex(A[0], h * D[3, k, 0]),
            complex(A[1], h * D[3, k, 1]),
            complex(A[2], h * D[3, k, 2]),
        )
        nu, om, _, rates, e2d = consistent_core(
            P,
            complex(y[0], h * yd[0]),
            complex(y[1], h * yd[1]),
            complex(y[2], h * yd[2]),
            complex(y[3], h * yd[3]),
            Vc,
            Ac,
        )
        for i in range(3):
            S[k, i] = nu[i].real
            SD[k, i] = nu[i].imag / h
            S[k, 3 + i] = om[i].real
            SD[k, 3 + i] = om[i].imag / h
            S[k, 6 + i] = D[0, k, i]
            SD[k, 6 + i] = D[1, k, i]
            S[k, 9 + i] = y[i]
            SD[k, 9 + i] = yd[i]
            G[k, i] = e2d[i].imag / h
        G[k, 3] = rates[3].imag / h
        rv = (
            rates[0].real,
            rates[1].real,
            rates[2].real,
            rates[3].real,
            rates[4].real,
            rates[5].real,
            rates[6].real,
        )
        T, dr, ds = feedforward_core(P, rv, SD[k, 0], SD[k, 4], SD[k, 5])
        FF[k, 0] = T
        FF[k, 1] = dr
        FF[k, 2] = ds
        FF[k, 3] = -ds


def consistent_evaluate(
    P: Any, Y: np.ndarray, D: np.ndarray, YD: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """State (N, 12), state_dot (N, 12), feedforward (N, 4) and the ODE states' second derivative (N, 4)
    from the ODE states Y (N, 4), the curve D (4, N, 3) and optionally the ODE right-hand side YD (N, 4) at Y."""
    n = Y.shape[0]
    S = np.empty((n, 12))
    SD = np.empty((n, 12))
    FF = np.empty((n, 4))
    G = np.empty((n, 4))
    yd = np.empty((0, 4)) if YD is None else np.ascontiguousarray(YD, dtype=np.float64)
    Yc, Dc = np.ascontiguousarray(Y, dtype=np.float64), np.ascontiguousarray(D, dtype=np.float64)
    _evaluate(P, Yc, yd, Dc, STEP, S, SD, FF, G)
    return S, SD, FF, G
