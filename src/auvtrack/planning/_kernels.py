"""Consistent planning at kernel speed (issue #12 item 6): the planning ODE integrated in a compiled loop.

The planning ODE of ``mode="consistent"`` (s = (phi, theta, psi, p), s_dot = (J2 nu_2, p_dot of (6d)),
``planning._modes.consistent_core``) is integrated by the Dormand-Prince 5(4) pair (Dormand & Prince 1980,
the tableau below) with a *fixed* step h = k dt / m on the plan's grid (k or m a power of two).  With the step
fixed, every stage time t_j + c_i h is known before the integration starts, so the curve (any ``Curve``,
user curves and timed paths included) is sampled once, vectorised, at all stage times, and the compiled
loop never calls back into Python.

Accuracy contract (the same numbers as the adaptive DOP853 of the Python path, ``_ODE_RTOL``,
``_ODE_ATOL`` of ``planning._planner``): every step's embedded error estimate err = h sum (b_i - b*_i) k_i
satisfies rms(err / (atol + rtol max(|y_j|, |y_j+1|))) <= 1.  Steps longer than dt (k > 1) must in addition
keep the interpolant's defect on the grid, h |y_H'(t) - f(y_H(t))|, within the same norm (``defect``); the
longest such step up to ``MAX_STEP_S`` is used, else m = 1, 2, 4, ... substeps per grid step until every step
passes; past ``MAX_SUBSTEPS`` substeps (or if the state becomes non-finite) ``integrate`` returns None and the
planner uses the adaptive Python path, whose messages say where the curve fails.

Between the nodes the state is the quintic Hermite interpolant of y, y_dot = f(y) and y_ddot (the
complex-step time derivative of f along the solution, from the same pass of ``planning._compiled`` that
gives the reference rows at the nodes), C^2 across the nodes; the
state derivative reported at any time is f at the interpolated state (as on the Python path), so the
residuals of (2), (4), (6a)-(6f) stay exact to rounding.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from ._compiled import consistent_evaluate
from ._modes import _curve_derivs, consistent_core

__all__ = ["DP5_A", "DP5_B", "DP5_BSTAR", "DP5_C", "MAX_SUBSTEPS", "ConsistentSolution", "integrate"]

MAX_SUBSTEPS = 250_000
"""Substeps over the horizon beyond which the compiled integration gives way to the adaptive Python path
(the curve samples at the stage times take ~0.5 kB per substep)."""
MAX_REFINE = 64
"""Largest number m of substeps per grid step (0: the compiled integration is off)."""
MAX_STEP_S = 0.2
"""Longest step [s] tried (a power-of-two multiple of the grid step)."""

DP5_C = (0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0)
"""Nodes c_i of the Dormand-Prince 5(4) pair."""
DP5_A = (
    (),
    (1.0 / 5.0,),
    (3.0 / 40.0, 9.0 / 40.0),
    (44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0),
    (19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0),
    (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0),
    (35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0),
)
"""Rows a_ij (j < i); the last row is the 5th-order weights (first same as last)."""
DP5_B = DP5_A[6] + (0.0,)
"""5th-order weights b_i (the solution is advanced with these: local extrapolation)."""
DP5_BSTAR = (5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0)
"""Embedded 4th-order weights b*_i."""
_A = np.array([row + (0.0,) * (7 - len(row)) for row in DP5_A])
_E = np.array([b - bs for b, bs in zip(DP5_B, DP5_BSTAR)])
_N_NEW = 5
"""New stage times per step (c = 0, 1/5, 3/10, 4/5, 8/9; c = 1 is the next node)."""


@njit(cache=True)
def _f(P: Any, y: Any, D: Any, i: int, out: Any) -> None:  # pragma: no cover - compiled
    """The planning ODE's right-hand side at state y (4,) and the curve sample i of D (4, M, 3)."""
    V = (D[1, i, 0], D[1, i, 1], D[1, i, 2])
    A = (D[2, i, 0], D[2, i, 1], D[2, i, 2])
    _, _, _, rates, e2d = consistent_core(P, y[0], y[1], y[2], y[3], V, A)
    out[0] = e2d[0]
    out[1] = e2d[1]
    out[2] = e2d[2]
    out[3] = rates[3]


@njit(cache=True)
def _stage_state(y: Any, K: Any, i: int, h: float, out: Any) -> None:  # pragma: no cover - compiled
    """out = y + h sum_j a_ij K_j (DP5_A row i)."""
    a = _A
    for c in range(4):
        acc = 0.0
        for j in range(i):
            acc += a[i, j] * K[j, c]
        out[c] = y[c] + h * acc


@njit(cache=True)
def _dp5(P: Any, y0: Any, D: Any, h: float, rtol: float, atol: float, Y: Any, F: Any) -> float:  # pragma: no cover
    """Fixed-step DP5 from y0 over Y.shape[0] - 1 steps; D holds the curve at the stage times.

    Sample ``5 j + i`` of D is the curve at t_j + c_i h (i < 5), so node j is sample 5 j.  Writes the
    nodes Y and f at the nodes F; returns the largest error norm of a step (inf if the state became
    non-finite).
    """
    K = np.empty((7, 4))
    ys = np.empty(4)
    Y[0] = y0
    _f(P, Y[0], D, 0, K[0])
    F[0] = K[0]
    worst = 0.0
    E = _E
    for j in range(Y.shape[0] - 1):
        base = _N_NEW * j
        for i in range(1, 6):
            _stage_state(Y[j], K, i, h, ys)
            _f(P, ys, D, base + i if i < 5 else base + _N_NEW, K[i])
        _stage_state(Y[j], K, 6, h, Y[j + 1])
        _f(P, Y[j + 1], D, base + _N_NEW, K[6])
        F[j + 1] = K[6]
        acc = 0.0
        for c in range(4):
            e = 0.0
            for i in range(7):
                e += E[i] * K[i, c]
            scale = atol + rtol * max(abs(Y[j, c]), abs(Y[j + 1, c]))
            acc += (h * e / scale) ** 2
        err = np.sqrt(acc / 4.0)
        if not np.isfinite(err):
            return np.inf
        worst = max(worst, err)
        K[0] = K[6]
    return worst


@njit(cache=True)
def _hermite(t0: float, h: float, Y: Any, F: Any, G: Any, tq: Any, out: Any) -> None:  # pragma: no cover - compiled
    """Quintic Hermite interpolant of (y, y', y'') on the uniform nodes t0 + j h, at the times tq."""
    last = Y.shape[0] - 2
    for n in range(tq.shape[0]):
        x = (tq[n] - t0) / h
        j = min(max(int(np.floor(x)), 0), last)
        s = x - j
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
                + h * h10 * F[j, c]
                + h * h * h20 * G[j, c]
                + h01 * Y[j + 1, c]
                + h * h11 * F[j + 1, c]
                + h * h * h21 * G[j + 1, c]
            )


@njit(cache=True)
def _states(P: Any, Y: Any, D: Any, S: Any) -> None:  # pragma: no cover - compiled
    """The 12 reference states alone (``planning._compiled`` without the complex step) from Y (N, 4), D (4, N, 3)."""
    for k in range(Y.shape[0]):
        y = Y[k]
        V = (D[1, k, 0], D[1, k, 1], D[1, k, 2])
        A = (D[2, k, 0], D[2, k, 1], D[2, k, 2])
        nu, om, _, _, _ = consistent_core(P, y[0], y[1], y[2], y[3], V, A)
        for i in range(3):
            S[k, i] = nu[i]
            S[k, 3 + i] = om[i]
            S[k, 6 + i] = D[0, k, i]
            S[k, 9 + i] = y[i]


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


class ConsistentSolution:
    """A consistent plan integrated by ``integrate``: evaluation at any times in the horizon.

    Nodes every h = dt k / m (m substeps per grid step, or one node every k grid steps).
    ``__call__(t)`` -> state (M, 12), state_dot (M, 12), feedforward (M, 4), as ``planning._planner``'s
    evaluator (on the plan's grid: rows computed once); ``state_only(t)`` -> state (M, 12)
    (no derivatives: for the finite-difference check).
    """

    def __init__(
        self, curve: Any, P: Any, t: np.ndarray, m: int, k: int, Y: np.ndarray, F: np.ndarray, D: np.ndarray
    ) -> None:
        self.curve, self.P, self.grid = curve, P, t
        self.substeps_per_step, self.grid_steps_per_node = m, k
        self.t0, self.h = float(t[0]), float(t[1] - t[0]) * k / m
        S, SD, FF, G = consistent_evaluate(P, Y, D, F)
        self.Y, self.F, self.G = Y, F, G
        if k == 1:
            self._rows = (S[::m], SD[::m], FF[::m])
        else:
            S, SD, FF, _ = consistent_evaluate(P, self.ode_state(t), _curve_derivs(curve, t))
            self._rows = (S, SD, FF)

    def defect(self, rtol: float, atol: float) -> float:
        """Largest h |y_interp'(t) - f(y_interp(t))| / (atol + rtol |y|) (rms over the 4 states) on the grid:
        how far the interpolant is from solving the ODE, integrated over a step, in the step contract's norm."""
        out = np.empty((self.grid.size, 4))
        _hermite_rate(self.t0, self.h, self.Y, self.F, self.G, self.grid, out)
        S, SD, _ = self._rows
        f = np.column_stack([SD[:, 9], SD[:, 10], SD[:, 11], SD[:, 3]])
        y = np.column_stack([S[:, 9], S[:, 10], S[:, 11], S[:, 3]])
        r = self.h * (out - f) / (atol + rtol * np.abs(y))
        return float(np.max(np.sqrt(np.mean(r * r, axis=1))))

    def ode_state(self, t: Any) -> np.ndarray:
        """(phi, theta, psi, p) at the times t (M,), (M, 4)."""
        tq = np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=float)))
        out = np.empty((tq.size, 4))
        _hermite(self.t0, self.h, self.Y, self.F, self.G, tq, out)
        return out

    def __call__(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.shape == self.grid.shape and np.array_equal(t, self.grid):
            S, SD, FF = self._rows
            return S.copy(), SD.copy(), FF.copy()
        S, SD, FF, _ = consistent_evaluate(self.P, self.ode_state(t), _curve_derivs(self.curve, t))
        return S, SD, FF

    def state_only(self, t: Any) -> np.ndarray:
        """The reference state (M, 12) at the times t (M,), without its derivatives."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        S = np.empty((t.size, 12))
        _states(self.P, self.ode_state(t), np.ascontiguousarray(_curve_derivs(self.curve, t)), S)
        return S


def _stage_times(t: np.ndarray, m: int, k: int = 1) -> tuple[np.ndarray, float]:
    """Stage times of steps h = dt k / m over the grid t (5 per step, then the last node) and h."""
    h = float(t[1] - t[0]) * k / m
    n = (t.size - 1) * m // k
    nodes = t[0] + h * np.arange(n)
    ts = nodes[:, None] + h * np.array(DP5_C[:_N_NEW])[None, :]
    return np.concatenate([ts.ravel(), t[-1:]]), h


def _attempt(curve: Any, P: Any, y0: np.ndarray, t: np.ndarray, m: int, k: int, tol: tuple[float, float]) -> Any:
    """One fixed-step integration: a ConsistentSolution, or the worst error norm of its steps (a float)."""
    ts, h = _stage_times(t, m, k)
    D = np.ascontiguousarray(_curve_derivs(curve, ts))
    n = (t.size - 1) * m // k + 1
    Y, F = np.empty((n, 4)), np.empty((n, 4))
    worst = _dp5(P, y0, D, h, tol[0], tol[1], Y, F)
    if worst > 1.0:
        return worst
    sol = ConsistentSolution(curve, P, t, m, k, Y, F, np.ascontiguousarray(D[:, ::_N_NEW]))
    return sol if k == 1 or sol.defect(*tol) <= 1.0 else np.inf


def integrate(curve: Any, P: Any, y0: np.ndarray, t: np.ndarray, rtol: float, atol: float) -> ConsistentSolution | None:
    """The consistent planning ODE from y0 over the uniform grid t, to the accuracy contract (module docstring).

    Tries steps of k grid steps first (k = the largest power of two dividing the grid with k dt <= ``MAX_STEP_S``,
    then k / 2, ...; a coarse step must also pass the interpolant's defect check on the grid), then m = 1, 2,
    4, ... substeps per grid step.  Returns None when the contract needs more than ``MAX_SUBSTEPS`` substeps
    (or ``MAX_REFINE`` per grid step) or the state becomes non-finite: the caller then integrates adaptively.
    """
    try:
        return _integrate(curve, P, np.ascontiguousarray(y0, dtype=np.float64), t, (rtol, atol))
    except (ZeroDivisionError, FloatingPointError):  # a singular state (u_r = 0): the adaptive path reports it
        return None


def _integrate(
    curve: Any, P: Any, y0: np.ndarray, t: np.ndarray, tol: tuple[float, float]
) -> ConsistentSolution | None:
    """``integrate`` without the guard against a singular state."""
    dt, steps = float(t[1] - t[0]), t.size - 1
    k = 1
    while 2 * k * dt <= MAX_STEP_S and steps % (2 * k) == 0 and MAX_REFINE > 0:
        k *= 2
    while k > 1:
        out = _attempt(curve, P, y0, t, 1, k, tol)
        if isinstance(out, ConsistentSolution):
            return out
        k //= 2
    m = 1
    while m <= MAX_REFINE and steps * m <= MAX_SUBSTEPS:
        out = _attempt(curve, P, y0, t, m, 1, tol)
        if isinstance(out, ConsistentSolution):
            return out
        if not np.isfinite(out):
            return None
        m *= 2
    return None
