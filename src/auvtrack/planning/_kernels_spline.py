"""``WaypointSpline``'s per-sample work, compiled (issue #12 item 6): B-spline values, arc length, lambda(s).

The spline and its three derivative splines are built once by scipy (``make_interp_spline``,
``BSpline.derivative``); here each is evaluated by the Cox-de Boor recursion (de Boor 1972) on its knots
and coefficients, in the order of scipy's own evaluation, so the values repeat scipy's arithmetic.  The
arc length s(lambda) = s(lambda_j) + int_{lambda_j}^{lambda} |c'| is the 16-point Gauss-Legendre sum of
``WaypointSpline``, the inverse lambda(s) Newton's method to rounding, the arc-length derivatives
``planning._kernels_arc.arc_chain``.  The functions are ``register_jitable``: ``path_derivatives`` runs
them in the ``numba.njit`` loop below, the tests run them uncompiled.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ._kernels_arc import NEWTON_ITERATIONS, arc_chain, interp1, interval, pairwise_sum

__all__ = ["GL16_W", "GL16_X", "SplineArrays", "bspline_at", "spline_arc", "spline_arc_from", "spline_parameter", "spline_segments", "spline_path_at", "fill_spline"]

GL16_X, GL16_W = np.polynomial.legendre.leggauss(16)
"""Gauss-Legendre nodes and weights of the arc-length quadrature of one knot interval."""
NEWTON_RTOL = 1e-14
"""Newton stops when its step is below this times (1 + lambda_end)."""


class SplineArrays(NamedTuple):
    """The spline as arrays: knots t_i and coefficients c_i (n, 3) of c and its derivative splines, the
    interpolation parameters lambda_k and the arc length at each of them (``WaypointSpline``)."""

    t0: np.ndarray
    c0: np.ndarray
    t1: np.ndarray
    c1: np.ndarray
    t2: np.ndarray
    c2: np.ndarray
    t3: np.ndarray
    c3: np.ndarray
    degree: int
    knots: np.ndarray
    s_knots: np.ndarray


@register_jitable
def bspline_at(t: Any, c: Any, k: int, x: float, h: Any, hh: Any) -> Any:
    """sum_i c_i B_{i,k}(x) (3,) by the Cox-de Boor recursion; h, hh: work arrays of k + 1.

    The interval l has t_l <= x < t_{l+1}, k <= l < n (n = len(t) - k - 1: outside, the end
    polynomials extrapolate); the k + 1 non-zero B_{l-k..l,k}(x) are built up degree by degree.
    """
    n = t.shape[0] - k - 1
    ell = k + interval(x, t[k : n + 1], n - k - 1)
    h[0] = 1.0
    for j in range(1, k + 1):
        for i in range(j):
            hh[i] = h[i]
        h[0] = 0.0
        for m in range(1, j + 1):
            xb = t[ell + m]
            xa = t[ell + m - j]
            if xb == xa:
                h[m] = 0.0
                continue
            w = hh[m - 1] / (xb - xa)
            h[m - 1] += w * (xb - x)
            h[m] = w * (x - xa)
    o0 = o1 = o2 = 0.0
    for a in range(k + 1):
        r = ell + a - k
        o0 = o0 + c[r, 0] * h[a]
        o1 = o1 + c[r, 1] * h[a]
        o2 = o2 + c[r, 2] * h[a]
    return o0, o1, o2


@register_jitable
def _speed(S: Any, x: float, h: Any, hh: Any) -> float:
    """|c'(x)| (numpy's norm: sqrt of the sum of squares in order)."""
    d = bspline_at(S.t1, S.c1, S.degree - 1, x, h, hh)
    return np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])


@register_jitable
def spline_arc_from(S: Any, a: float, lam: float, h: Any, hh: Any, w: Any) -> float:
    """int_a^lambda |c'(x)| dx by 16-point Gauss-Legendre (a and lambda in one knot interval); w: work of 16."""
    half = 0.5 * (lam - a)
    for i in range(16):
        w[i] = _speed(S, (a + half) + half * GL16_X[i], h, hh) * GL16_W[i]
    return pairwise_sum(w, 16) * half


@register_jitable
def spline_arc(S: Any, lam: float, h: Any, hh: Any, w: Any) -> float:
    """s(lambda) = s(lambda_j) + int_{lambda_j}^{lambda} |c'(x)| dx, lambda_j <= lambda < lambda_j+1."""
    j = interval(lam, S.knots, S.knots.shape[0] - 2)
    return S.s_knots[j] + spline_arc_from(S, S.knots[j], lam, h, hh, w)


@register_jitable
def spline_parameter(S: Any, s: float, h: Any, hh: Any, w: Any) -> float:
    """lambda(s) by Newton's method from the chord interpolation, clipped to [0, lambda_end]."""
    end = S.knots[S.knots.shape[0] - 1]
    lam = interp1(s, S.s_knots, S.knots)
    for _ in range(NEWTON_ITERATIONS):
        step = (spline_arc(S, lam, h, hh, w) - s) / _speed(S, lam, h, hh)
        lam = min(max(lam - step, 0.0), end)
        if abs(step) <= NEWTON_RTOL * (1.0 + end):
            break
    return lam


@register_jitable
def spline_path_at(S: Any, s: float, h: Any, hh: Any, w: Any) -> Any:
    """P, dP/ds, d2P/ds2, d3P/ds3 (3-tuples) at arc length s."""
    lam = spline_parameter(S, s, h, hh, w)
    k = S.degree
    c0 = bspline_at(S.t0, S.c0, k, lam, h, hh)
    c1 = bspline_at(S.t1, S.c1, k - 1, lam, h, hh)
    c2 = bspline_at(S.t2, S.c2, k - 2, lam, h, hh)
    c3 = bspline_at(S.t3, S.c3, k - 3, lam, h, hh)
    p1, p2, p3 = arc_chain(c1, c2, c3)
    return c0, p1, p2, p3


@njit(cache=True)
def _fill(S: Any, s: Any, out: Any, parameter: bool) -> None:  # pragma: no cover - compiled
    """out (4, N, 3) = ``spline_path_at`` at the arc lengths s (N,); ``parameter``: out[0, :, 0] = lambda(s)."""
    h = np.empty(S.degree + 1)
    hh = np.empty(S.degree + 1)
    w = np.empty(16)
    for n in range(s.shape[0]):
        if parameter:
            out[0, n, 0] = spline_parameter(S, s[n], h, hh, w)
            continue
        d = spline_path_at(S, s[n], h, hh, w)
        for i in range(4):
            for c in range(3):
                out[i, n, c] = d[i][c]


@njit(cache=True)
def _segments(S: Any, out: Any) -> None:  # pragma: no cover - compiled
    """out[j] = int |c'| over the knot interval j (the arc length table's increments)."""
    h = np.empty(S.degree + 1)
    hh = np.empty(S.degree + 1)
    w = np.empty(16)
    for j in range(out.shape[0]):
        out[j] = spline_arc_from(S, S.knots[j], S.knots[j + 1], h, hh, w)


def fill_spline(S: SplineArrays, s: Any, parameter: bool = False) -> np.ndarray:
    """(4, N, 3) P, dP/ds, d2P/ds2, d3P/ds3 at arc lengths s (N,), compiled; ``parameter``: lambda(s) (N,)."""
    ss = np.ascontiguousarray(np.atleast_1d(np.asarray(s, dtype=np.float64)))
    out = np.empty((4, ss.size, 3)) if not parameter else np.empty((1, ss.size, 1))
    _fill(S, ss, out, parameter)
    return out if not parameter else out[0, :, 0].copy()


def spline_segments(S: SplineArrays) -> np.ndarray:
    """Arc length of each knot interval (K - 1,), compiled (``s_knots`` of S is not read)."""
    out = np.empty(S.knots.size - 1)
    _segments(S, out)
    return out
