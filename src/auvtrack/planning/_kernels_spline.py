"""``WaypointSpline``'s per-sample work, compiled (issue #12 item 6): spline values, arc length, lambda(s).

The quintic spline is built once by scipy (``make_interp_spline``); here each knot interval's polynomial
is evaluated from its Taylor coefficients at the interval's left knot, a_m = c^(m)(lambda_j) / m!
(scipy's B-spline derivatives at the knots, ``WaypointSpline``), by Horner's rule for c and its first
three derivatives (``spline_at``).  The arc length s(lambda) = s(lambda_j) + int_{lambda_j}^{lambda} |c'|
is the 16-point Gauss-Legendre sum of ``WaypointSpline``, the inverse lambda(s) Newton's method to
rounding from a cubic Hermite guess on a table of (s, lambda, dlambda/ds), the arc-length derivatives
``planning._kernels_arc.arc_chain``.  The functions are ``register_jitable``: ``path_derivatives`` runs
them in the ``numba.njit`` loops below, the tests run them uncompiled.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ._kernels_arc import NEWTON_ITERATIONS, arc_chain, interval, pairwise_sum

__all__ = [
    "GL16_W",
    "GL16_X",
    "SplineArrays",
    "spline_at",
    "spline_arc",
    "spline_arc_from",
    "spline_parameter",
    "spline_path_at",
    "fill_spline",
    "spline_segments",
    "spline_table",
]

GL16_X, GL16_W = np.polynomial.legendre.leggauss(16)
"""Gauss-Legendre nodes and weights of the arc-length quadrature of one knot interval."""
NEWTON_RTOL = 1e-14
"""Newton stops when its step is below this times (1 + lambda_end)."""
TABLE_POINTS = 16
"""Points per knot interval of the (s, lambda) table that seeds Newton's method."""


class SplineArrays(NamedTuple):
    """The spline as arrays: knots lambda_k (K,), Taylor coefficients a (K - 1, 6, 3) of each interval at its left
    knot, the arc length at the knots (K,), and the seed table: s, lambda, dlambda/ds at ``TABLE_POINTS`` points
    per interval (``WaypointSpline``; zero-length tables before it is built)."""

    knots: np.ndarray
    taylor: np.ndarray
    s_knots: np.ndarray
    table_s: np.ndarray
    table_lam: np.ndarray
    table_slope: np.ndarray


_DEGREE = 5
"""Degree of the spline (``WaypointSpline``: quintic), so 6 Taylor coefficients per interval."""
_FACTORS = np.array([[math.perm(m, nu) for m in range(_DEGREE + 1)] for nu in range(4)], dtype=np.float64)
"""m! / (m - nu)! (0 for m < nu): the factor of a_m in the nu-th derivative."""


@register_jitable(inline="always")
def _taylor(S: Any, j: int, x: float, nu: int) -> Any:
    """d^nu c / dlambda^nu (3,) at lambda = x on the polynomial of knot interval j:
    sum_{m >= nu} a_m m! / (m - nu)! (x - lambda_j)^(m - nu), by Horner's rule."""
    dx = x - S.knots[j]
    A = S.taylor
    f = _FACTORS
    o0 = o1 = o2 = 0.0
    for m in range(_DEGREE, nu - 1, -1):
        o0 = o0 * dx + f[nu, m] * A[j, m, 0]
        o1 = o1 * dx + f[nu, m] * A[j, m, 1]
        o2 = o2 * dx + f[nu, m] * A[j, m, 2]
    return o0, o1, o2


@register_jitable(inline="always")
def spline_at(S: Any, x: float, nu: int) -> Any:
    """d^nu c / dlambda^nu (3,) at lambda = x (outside [lambda_0, lambda_end] the end polynomials extrapolate,
    as scipy's B-spline does)."""
    return _taylor(S, interval(x, S.knots, S.knots.shape[0] - 2), x, nu)


@register_jitable(inline="always")
def _norm(d: Any) -> Any:
    """|d| (numpy's norm: sqrt of the sum of squares in order)."""
    return np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])


@register_jitable
def spline_arc_from(S: Any, j: int, a: float, lam: float, w: Any) -> Any:
    """int_a^lambda |c'(x)| dx by 16-point Gauss-Legendre (a and lambda in knot interval j); w: work of 16."""
    half = 0.5 * (lam - a)
    for i in range(16):
        w[i] = _norm(_taylor(S, j, (a + half) + half * GL16_X[i], 1)) * GL16_W[i]
    return pairwise_sum(w, 16) * half


@register_jitable
def spline_arc(S: Any, lam: float, w: Any) -> Any:
    """s(lambda) = s(lambda_j) + int_{lambda_j}^{lambda} |c'(x)| dx, lambda_j <= lambda < lambda_j+1."""
    j = interval(lam, S.knots, S.knots.shape[0] - 2)
    return S.s_knots[j] + spline_arc_from(S, j, S.knots[j], lam, w)


@register_jitable(inline="always")
def _seed(S: Any, s: float) -> Any:
    """lambda near s: the cubic Hermite interpolant of the seed table."""
    i = interval(s, S.table_s, S.table_s.shape[0] - 2)
    h = S.table_s[i + 1] - S.table_s[i]
    x = (s - S.table_s[i]) / h
    y0, y1 = S.table_lam[i], S.table_lam[i + 1]
    m0, m1 = h * S.table_slope[i], h * S.table_slope[i + 1]
    x2 = x * x
    x3 = x2 * x
    return (2 * x3 - 3 * x2 + 1) * y0 + (x3 - 2 * x2 + x) * m0 + (3 * x2 - 2 * x3) * y1 + (x3 - x2) * m1


@register_jitable
def spline_parameter(S: Any, s: float, w: Any) -> Any:
    """lambda(s): the root of s(lambda) = s by Newton's method from the seed, clipped to [0, lambda_end]."""
    end = S.knots[S.knots.shape[0] - 1]
    lam = min(max(_seed(S, s), 0.0), end)
    for _ in range(NEWTON_ITERATIONS):
        step = (spline_arc(S, lam, w) - s) / _norm(spline_at(S, lam, 1))
        lam = min(max(lam - step, 0.0), end)
        if abs(step) <= NEWTON_RTOL * (1.0 + end):
            break
    return lam


@register_jitable
def spline_path_at(S: Any, s: float, w: Any) -> Any:
    """P, dP/ds, d2P/ds2, d3P/ds3 (3-tuples) at arc length s."""
    lam = spline_parameter(S, s, w)
    p1, p2, p3 = arc_chain(spline_at(S, lam, 1), spline_at(S, lam, 2), spline_at(S, lam, 3))
    return spline_at(S, lam, 0), p1, p2, p3


@njit(cache=True)
def _fill(S: Any, s: Any, out: Any, parameter: bool) -> None:  # pragma: no cover - compiled
    """out (4, N, 3) = ``spline_path_at`` at the arc lengths s (N,); ``parameter``: out[0, :, 0] = lambda(s)."""
    w = np.empty(16)
    for n in range(s.shape[0]):
        if parameter:
            out[0, n, 0] = spline_parameter(S, s[n], w)
            continue
        d = spline_path_at(S, s[n], w)
        for i in range(4):
            for c in range(3):
                out[i, n, c] = d[i][c]


@njit(cache=True)
def _segments(S: Any, out: Any) -> None:  # pragma: no cover - compiled
    """out[j] = int |c'| over the knot interval j (the arc length table's increments)."""
    w = np.empty(16)
    for j in range(out.shape[0]):
        out[j] = spline_arc_from(S, j, S.knots[j], S.knots[j + 1], w)


@njit(cache=True)
def _table(S: Any, lam: Any, s: Any, slope: Any) -> None:  # pragma: no cover - compiled
    w = np.empty(16)
    for i in range(lam.shape[0]):
        s[i] = spline_arc(S, lam[i], w)
        slope[i] = 1.0 / _norm(spline_at(S, lam[i], 1))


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


def spline_table(S: SplineArrays) -> SplineArrays:
    """S with the seed table of Newton's method: ``TABLE_POINTS`` per knot interval (needs ``s_knots``)."""
    k = S.knots
    x = np.linspace(0.0, 1.0, TABLE_POINTS + 1)[:-1]
    lam = np.concatenate([(k[:-1, None] + (k[1:] - k[:-1])[:, None] * x[None, :]).ravel(), k[-1:]])
    s, slope = np.empty_like(lam), np.empty_like(lam)
    _table(S, lam, s, slope)
    return S._replace(table_s=s, table_lam=lam, table_slope=slope)
