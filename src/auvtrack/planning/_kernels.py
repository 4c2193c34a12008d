"""Consistent planning at kernel speed (issue #12 item 6): the planning ODE integrated in a compiled loop.

The planning ODE of ``mode="consistent"`` (s = (phi, theta, psi, p), s_dot = (J2 nu_2, p_dot of (6d)),
``planning._modes.consistent_core``) is integrated by the Dormand-Prince 5(4) pair (Dormand & Prince 1980,
the tableau below) with steps fixed on the plan's grid: h = k dt (k a power of two), or dt with the grid steps
that need it split into m_j = 2, 4, ... substeps.  With the steps fixed, every stage time t_j + c_i h is known
before a pass starts, so the curve (any ``Curve``, user curves and timed paths included) is sampled once,
vectorised, at all stage times of the pass, and the compiled loop never calls back into Python (a locally
refined grid step is sampled and integrated on its own, then the pass resumes).

Accuracy contract (the same numbers as the adaptive DOP853 of the Python path, ``_ODE_RTOL``,
``_ODE_ATOL`` of ``planning._planner``): every step's embedded error estimate err = h sum (b_i - b*_i) k_i
satisfies rms(err / (atol + rtol max(|y_j|, |y_j+1|))) <= 1.  Steps longer than dt (k > 1) must in addition
keep the interpolant's defect on the grid, h |y_H'(t) - f(y_H(t))|, within the same norm (``defect``).  Step
choice: the longest k up to ``MAX_STEP_S`` first; after a failed attempt with worst error norm err the next k
is k / 2^``_halvings(err)`` (the error of a 5th-order step scales as h^5, so halvings = ceil(log2(err) / 5):
attempts predicted to fail are skipped); below k = 1, steps of dt, each failing grid step split on its own
into m_j substeps (m_j from its error, doubled until every substep passes; ``_refine_step``).  More than
``MAX_LOCAL_REFINE`` such grid steps: m = 2, 4, ... substeps in every grid step instead.  Past
``MAX_SUBSTEPS`` substeps or ``MAX_REFINE`` per grid step (or if the state becomes non-finite) ``integrate``
returns None and the planner uses the adaptive Python path, whose messages say where the curve fails.

Between the nodes the state is the quintic Hermite interpolant of y, y_dot = f(y) and y_ddot (the
complex-step time derivative of f along the solution, from the same pass of ``planning._compiled`` that
gives the reference rows at the nodes), C^2 across the nodes; the
state derivative reported at any time is f at the interpolated state (as on the Python path), so the
residuals of (2), (4), (6a)-(6f) stay exact to rounding.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ._compiled import consistent_evaluate
from ._kernels_hermite import _hermite, _hermite_rate
from ._modes import _curve_derivs, consistent_core

__all__ = ["DP5_A", "DP5_B", "DP5_BSTAR", "DP5_C", "MAX_SUBSTEPS", "ConsistentSolution", "integrate"]

MAX_SUBSTEPS = 250_000
"""Substeps over the horizon beyond which the compiled integration gives way to the adaptive Python path
(the curve samples at the stage times take ~0.5 kB per substep)."""
MAX_REFINE = 64
"""Largest number m of substeps per grid step (0: the compiled integration is off)."""
MAX_STEP_S = 0.2
"""Longest step [s] tried (a power-of-two multiple of the grid step)."""
ATTEMPT_CHUNK = 1024
"""Steps per chunk of a fixed-step attempt (``_attempt``): a coarse attempt whose worst error norm so far already
sends the next attempt to steps of dt stops there, before the rest of the curve is sampled."""
MAX_LOCAL_REFINE = 512
"""Most grid steps refined one by one (each costs a call back into Python); beyond, every grid step is refined."""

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


@register_jitable
def _dp5_step(P: Any, y: Any, D: Any, base: int, h: float, tol: Any, K: Any, ys: Any, out: Any) -> Any:
    """One DP5 step from y with K[0] = f(y); stages from the curve samples base ... base + 5 of D.  Writes the
    new state to out and f there to K[6]; returns the step's error norm (module docstring)."""
    for i in range(1, 6):
        _stage_state(y, K, i, h, ys)
        _f(P, ys, D, base + i if i < 5 else base + _N_NEW, K[i])
    _stage_state(y, K, 6, h, out)
    _f(P, out, D, base + _N_NEW, K[6])
    acc = 0.0
    E = _E
    for c in range(4):
        e = 0.0
        for i in range(7):
            e += E[i] * K[i, c]
        scale = tol[1] + tol[0] * max(abs(y[c]), abs(out[c]))
        acc += (h * e / scale) ** 2
    return np.sqrt(acc / 4.0)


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
    for j in range(Y.shape[0] - 1):
        err = _dp5_step(P, Y[j], D, _N_NEW * j, h, (rtol, atol), K, ys, Y[j + 1])
        F[j + 1] = K[6]
        if not np.isfinite(err):
            return np.inf
        worst = max(worst, err)
        K[0] = K[6]
    return worst


@njit(cache=True)
def _dp5_until(P: Any, j0: int, D: Any, h: float, rtol: float, atol: float, Y: Any, F: Any) -> Any:  # pragma: no cover
    """``_dp5`` from node j0 (Y[j0] given) until a step fails the contract: (index of that step, its error norm),
    or (Y.shape[0] - 1, 0.0) when every step passes; nodes j0 + 1 ... up to the failing step are written."""
    K = np.empty((7, 4))
    ys = np.empty(4)
    yn = np.empty(4)
    _f(P, Y[j0], D, _N_NEW * j0, K[0])
    F[j0] = K[0]
    for j in range(j0, Y.shape[0] - 1):
        err = _dp5_step(P, Y[j], D, _N_NEW * j, h, (rtol, atol), K, ys, yn)
        if not err <= 1.0:
            return j, err
        Y[j + 1] = yn
        F[j + 1] = K[6]
        K[0] = K[6]
    return Y.shape[0] - 1, 0.0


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


class ConsistentSolution:
    """A consistent plan integrated by ``integrate``: evaluation at any times in the horizon.

    Nodes every h = dt k / m (m substeps per grid step, or one node every k grid steps), or, after a local
    refinement, at the times ``tn`` (the grid times, with m_j substeps inside the grid steps that needed
    them; the grid rows are the nodes ``grid_index``).  ``__call__(t)`` -> state (M, 12), state_dot (M, 12),
    feedforward (M, 4), as ``planning._planner``'s evaluator (on the plan's grid: rows computed once);
    ``state_only(t)`` -> state (M, 12) (no derivatives: for the finite-difference check).  ``grid_d``: the
    curve on the grid t if already sampled (``_curve_derivs(curve, t)``), else None.
    """

    def __init__(
        self,
        curve: Any,
        P: Any,
        t: np.ndarray,
        m: int,
        k: int,
        Y: np.ndarray,
        F: np.ndarray,
        D: np.ndarray,
        grid_d: np.ndarray | None = None,
        tn: np.ndarray | None = None,
        grid_index: np.ndarray | None = None,
    ) -> None:
        self.curve, self.P, self.grid = curve, P, t
        self.substeps_per_step, self.grid_steps_per_node = m, k
        self.t0, self.h = float(t[0]), float(t[1] - t[0]) * k / (1 if tn is not None else m)
        self.tn = np.empty(0) if tn is None else tn
        self.refined_steps = 0 if grid_index is None else int(np.count_nonzero(np.diff(grid_index) > 1))
        S, SD, FF, G = consistent_evaluate(P, Y, D, F)
        self.Y, self.F, self.G = Y, F, G
        if grid_index is not None:
            self._rows = (S[grid_index], SD[grid_index], FF[grid_index])
        elif k == 1:
            self._rows = (S[::m], SD[::m], FF[::m])
        else:
            d = _curve_derivs(curve, t) if grid_d is None else grid_d
            self._rows = self._coarse_rows(t, k, d, D, (S, SD, FF))

    def _coarse_rows(self, t: np.ndarray, k: int, d: np.ndarray, D: np.ndarray, node_rows: Any) -> Any:
        """Rows on the grid t when a node spans k grid steps, from the interpolant and the curve d on the grid; a
        grid point where both equal a node's (every k-th, when its time is the node's) takes the node's row (the
        same function of the same numbers), the others are evaluated."""
        y = self.ode_state(t)
        same = np.zeros(t.size, dtype=bool)
        if t[::k].size == self.Y.shape[0]:
            same[::k] = np.all(y[::k] == self.Y, axis=1) & np.all(d[:, ::k] == D, axis=(0, 2))
        if not np.any(same):
            return consistent_evaluate(self.P, y, d)[:3]
        other = ~same
        rows = tuple(np.empty((t.size, r.shape[1])) for r in node_rows)
        new = consistent_evaluate(self.P, y[other], np.ascontiguousarray(d[:, other]))
        for out, nr, nw in zip(rows, node_rows, new):
            out[same] = nr[same[::k]]
            out[other] = nw
        return rows

    def defect(self, rtol: float, atol: float) -> float:
        """Largest h |y_interp'(t) - f(y_interp(t))| / (atol + rtol |y|) (rms over the 4 states) on the grid:
        how far the interpolant is from solving the ODE, integrated over a step, in the step contract's norm
        (uniform nodes)."""
        out = np.empty((self.grid.size, 4))
        _hermite_rate(self.t0, self.h, self.Y, self.F, self.G, self.grid, out)
        S, SD, _ = self._rows
        f = np.column_stack([SD[:, 9], SD[:, 10], SD[:, 11], SD[:, 3]])
        y = np.column_stack([S[:, 9], S[:, 10], S[:, 11], S[:, 3]])
        r = self.h * (out - f) / (atol + rtol * np.abs(y))
        return float(np.max(np.sqrt(np.mean(r * r, axis=1))))

    def node_times(self) -> np.ndarray:
        """Times of the nodes Y (M,) [s]."""
        return self.tn if self.tn.size else self.t0 + self.h * np.arange(self.Y.shape[0])

    def ode_state(self, t: Any) -> np.ndarray:
        """(phi, theta, psi, p) at the times t (M,), (M, 4)."""
        tq = np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=float)))
        out = np.empty((tq.size, 4))
        _hermite(self.t0, self.h, self.tn, self.Y, self.F, self.G, tq, out)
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


def _stage_samples(curve: Any, ts: np.ndarray, grid_nodes: Any) -> np.ndarray:
    """The curve (4, M, 3) at the stage times ts of steps with nodes at samples 5 j (``_stage_times`` with m = 1,
    the last node included).  ``grid_nodes``: the curve already sampled at those nodes (grid times), or None; then
    only the other 4 stage times per step are sampled (the same values: a sample depends only on its own time)."""
    if grid_nodes is None:
        return np.ascontiguousarray(_curve_derivs(curve, ts))
    n = grid_nodes.shape[1] - 1
    D = np.empty((4, ts.size, 3))
    D[:, ::_N_NEW] = grid_nodes
    stages = D[:, :-1].reshape(4, n, _N_NEW, 3)[:, :, 1:]  # a view: the 4 stage times after each node
    stages[...] = _curve_derivs(curve, ts[:-1].reshape(n, _N_NEW)[:, 1:].ravel()).reshape(4, n, _N_NEW - 1, 3)
    return D


def _grid_nodes(t: np.ndarray, ts: np.ndarray, k: int, grid_d: Any) -> Any:
    """grid_d (the curve on t) at the nodes of steps of k grid steps if their times are exactly the grid's, else None."""
    if grid_d is None or ts[::_N_NEW].size != t[::k].size or not np.array_equal(ts[::_N_NEW], t[::k]):
        return None
    return grid_d[:, ::k]


def _halvings(err: float) -> int:
    """Halvings of a step whose error norm is err > 1 predicted to pass (err ~ h^5): ceil(log2(err) / 5) >= 1."""
    if not np.isfinite(err):
        return 1
    return max(1, math.ceil(math.log2(err) / 5.0))


def _attempt(
    curve: Any, P: Any, y0: np.ndarray, t: np.ndarray, m: int, k: int, tol: tuple[float, float], grid_d: Any = None
) -> Any:
    """One fixed-step integration: a ConsistentSolution, or the worst error norm of its steps (a float; inf for a
    non-finite state or a failed defect check)."""
    ts, h = _stage_times(t, m, k)
    nodes = _grid_nodes(t, ts, k, grid_d if m == 1 else None)
    n = (t.size - 1) * m // k
    D, Y, F = np.empty((4, ts.size, 3)), np.empty((n + 1, 4)), np.empty((n + 1, 4))
    Y[0], worst = y0, 0.0
    for j0 in range(0, n, ATTEMPT_CHUNK):  # chunks of steps: the curve sampled and integrated chunk by chunk
        j1 = min(n, j0 + ATTEMPT_CHUNK)
        part = slice(_N_NEW * j0, _N_NEW * j1 + 1)
        Dc = _stage_samples(curve, ts[part], None if nodes is None else nodes[:, j0 : j1 + 1])
        worst = max(worst, _dp5(P, Y[j0], Dc, h, tol[0], tol[1], Y[j0 : j1 + 1], F[j0 : j1 + 1]))
        D[:, part] = Dc
        if not np.isfinite(worst):
            return np.inf
        if worst > 1.0 and m == 1 and k > 1 and k >> _halvings(worst) <= 1:
            return worst  # the next attempt takes steps of dt whatever the later steps' errors (they only add)
    if worst > 1.0:
        return worst
    sol = ConsistentSolution(curve, P, t, m, k, Y, F, np.ascontiguousarray(D[:, ::_N_NEW]), grid_d)
    return sol if k == 1 or sol.defect(*tol) <= 1.0 else np.inf


def _refine_step(curve: Any, P: Any, y: np.ndarray, a: float, b: float, err: float, tol: tuple[float, float]) -> Any:
    """The grid step [a, b] from y in m = 2, 4, ... substeps (the first m from err, ``_halvings``) until every
    substep passes: (m, nodes (m + 1, 4), f there, curve samples (4, 5 m + 1, 3), h); None beyond ``MAX_REFINE``
    or for a non-finite state."""
    m = 2 ** _halvings(err)
    while m <= MAX_REFINE:
        h = (b - a) / m
        ts = (a + h * np.arange(m))[:, None] + h * np.array(DP5_C[:_N_NEW])[None, :]
        D = np.ascontiguousarray(_curve_derivs(curve, np.concatenate([ts.ravel(), [b]])))
        Y, F = np.empty((m + 1, 4)), np.empty((m + 1, 4))
        worst = _dp5(P, y, D, h, tol[0], tol[1], Y, F)
        if not np.isfinite(worst):
            return None
        if worst <= 1.0:
            return m, Y, F, D, h
        m *= 2
    return None


def _locally_refined(
    curve: Any, P: Any, y0: np.ndarray, t: np.ndarray, tol: tuple[float, float], grid_d: Any = None
) -> ConsistentSolution | float | None:
    """Steps of dt, each grid step that fails the contract split into m_j = 2, 4, ... substeps on its own
    (``_refine_step``).  A ConsistentSolution; the first failing step's error norm when more than
    ``MAX_LOCAL_REFINE`` grid steps would need it (the caller then refines uniformly); None if a step cannot
    be refined (``MAX_REFINE``, ``MAX_SUBSTEPS``, non-finite state)."""
    n = t.size
    if n - 1 > MAX_SUBSTEPS:
        return None
    ts, h = _stage_times(t, 1, 1)
    D = _stage_samples(curve, ts, _grid_nodes(t, ts, 1, grid_d))
    Y, F = np.empty((n, 4)), np.empty((n, 4))
    Y[0] = y0
    inner: dict[int, Any] = {}
    j, substeps = 0, n - 1
    while True:
        j, err = _dp5_until(P, j, D, h, tol[0], tol[1], Y, F)
        if j == n - 1:
            break
        if not np.isfinite(err):
            return None
        if len(inner) >= MAX_LOCAL_REFINE:
            return float(err)
        a, b = float(ts[_N_NEW * j]), float(ts[_N_NEW * (j + 1)])
        out = _refine_step(curve, P, Y[j], a, b, err, tol)
        substeps += 0 if out is None else out[0] - 1
        if out is None or substeps > MAX_SUBSTEPS:
            return None
        inner[j] = out
        Y[j + 1] = out[1][-1]
        j += 1
    Dn = D[:, ::_N_NEW]
    if not inner:
        return ConsistentSolution(curve, P, t, 1, 1, Y, F, np.ascontiguousarray(Dn))
    return _assemble(curve, P, t, ts[::_N_NEW], Y, F, Dn, inner)


def _assemble(
    curve: Any, P: Any, t: np.ndarray, tg: np.ndarray, Y: Any, F: Any, Dn: Any, inner: Any
) -> ConsistentSolution:
    """The locally refined solution: the grid nodes (times tg) with the substeps' nodes inserted."""
    parts_t, parts_y, parts_f, parts_d, grid_index = [], [], [], [], np.empty(tg.size, dtype=np.int64)
    start, pos = 0, 0
    for j in sorted(inner):
        m, Ys, Fs, Ds, h = inner[j]
        seg = slice(start, j + 1)
        parts_t += [tg[seg], tg[j] + h * np.arange(1, m)]
        parts_y += [Y[seg], Ys[1:-1]]
        parts_f += [F[seg], Fs[1:-1]]
        parts_d += [Dn[:, seg], Ds[:, _N_NEW:-1:_N_NEW]]
        grid_index[seg] = pos + np.arange(j + 1 - start)
        pos += j + 1 - start + m - 1
        start = j + 1
    seg = slice(start, tg.size)
    parts_t.append(tg[seg])
    parts_y.append(Y[seg])
    parts_f.append(F[seg])
    parts_d.append(Dn[:, seg])
    grid_index[seg] = pos + np.arange(tg.size - start)
    Yn, Fn = np.concatenate(parts_y), np.concatenate(parts_f)
    Dn2 = np.ascontiguousarray(np.concatenate(parts_d, axis=1))
    m_max = max(v[0] for v in inner.values())
    return ConsistentSolution(curve, P, t, m_max, 1, Yn, Fn, Dn2, tn=np.concatenate(parts_t), grid_index=grid_index)


def integrate(
    curve: Any, P: Any, y0: np.ndarray, t: np.ndarray, rtol: float, atol: float, grid_d: Any = None
) -> ConsistentSolution | None:
    """The consistent planning ODE from y0 over the uniform grid t, to the accuracy contract (module docstring).

    Tries steps of k grid steps first (k = the largest power of two dividing the grid with k dt <= ``MAX_STEP_S``;
    after a failed attempt with error norm err, k / 2^``_halvings(err)``; a coarse step must also pass the
    interpolant's defect check on the grid), then steps of dt with the failing ones refined locally, else
    m = 2, 4, ... substeps in every grid step.  Returns None when the contract needs more than ``MAX_SUBSTEPS``
    substeps (or ``MAX_REFINE`` per grid step) or the state becomes non-finite: the caller then integrates
    adaptively.  ``grid_d``: the curve sampled on t, if the caller has it.
    """
    try:
        return _integrate(curve, P, np.ascontiguousarray(y0, dtype=np.float64), t, (rtol, atol), grid_d)
    except (ZeroDivisionError, FloatingPointError):  # a singular state (u_r = 0): the adaptive path reports it
        return None


def _integrate(
    curve: Any, P: Any, y0: np.ndarray, t: np.ndarray, tol: tuple[float, float], grid_d: Any
) -> ConsistentSolution | None:
    """``integrate`` without the guard against a singular state."""
    dt, steps = float(t[1] - t[0]), t.size - 1
    k = 1
    while 2 * k * dt <= MAX_STEP_S and steps % (2 * k) == 0 and MAX_REFINE > 0:
        k *= 2
    while k > 1:
        out = _attempt(curve, P, y0, t, 1, k, tol, grid_d)
        if isinstance(out, ConsistentSolution):
            return out
        k = max(1, k >> _halvings(out))
    if MAX_REFINE == 0:
        return None
    local = _locally_refined(curve, P, y0, t, tol, grid_d)
    if not isinstance(local, float):
        return local
    m = 2 ** _halvings(local)
    while m <= MAX_REFINE and steps * m <= MAX_SUBSTEPS:
        out = _attempt(curve, P, y0, t, m, 1, tol)
        if isinstance(out, ConsistentSolution):
            return out
        if not np.isfinite(out):
            return None
        m *= 2 ** _halvings(out)
    return None
