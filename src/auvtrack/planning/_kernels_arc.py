"""Shared compiled pieces of the arc-length parametrised paths (issue #12 item 6).

``WaypointSpline`` (``planning._kernels_spline``) and ``TurnedWaypointPath`` (``planning._kernels_turns``)
are curves c(lambda) in a parameter lambda, reparametrised by their arc length s; the chain rule of that
reparametrisation (``arc_chain``), the inverse lambda(s) by Newton's method and the Gauss-Legendre sums are
written here once, as ``register_jitable`` functions: they run inside the paths' ``numba.njit`` loops and,
uncompiled, on Python floats in the tests.  The sums follow numpy's pairwise order and the interpolation
numpy's ``interp`` formula, so the compiled loops repeat the arithmetic of the vectorised numpy code they
replace (the transcendental functions aside: numpy's SIMD sin / cos / pow may differ in the last bit).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numba.extending import register_jitable

__all__ = ["arc_chain", "interp1", "interp1_at", "interval", "pairwise_sum", "time_chain", "NEWTON_ITERATIONS"]

NEWTON_ITERATIONS = 30
"""Most Newton iterations of the inverse lambda(s) (they converge in 3-6)."""


@register_jitable
def pairwise_sum(a: Any, n: int) -> Any:
    """sum(a[:n]) in numpy's pairwise order (8 running sums for n >= 8), so the sum matches ``ndarray.sum``."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[i]
        return res
    r0, r1, r2, r3, r4, r5, r6, r7 = a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]
    i = 8
    while i < n - n % 8:
        r0 += a[i]
        r1 += a[i + 1]
        r2 += a[i + 2]
        r3 += a[i + 3]
        r4 += a[i + 4]
        r5 += a[i + 5]
        r6 += a[i + 6]
        r7 += a[i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[i]
        i += 1
    return res


@register_jitable(inline="always")
def interval(x: float, xp: Any, last: int) -> int:
    """The j in [0, last] with xp[j] <= x < xp[j + 1] (clipped): ``clip(searchsorted(xp, x, 'right') - 1, 0, last)``."""
    j = int(np.searchsorted(xp, x, side="right")) - 1
    return min(max(j, 0), last)


@register_jitable(inline="always")
def interp1(x: float, xp: Any, fp: Any) -> Any:
    """``numpy.interp(x, xp, fp)`` for one x (same cases, same formula)."""
    return interp1_at(x, xp, fp, int(np.searchsorted(xp, x, side="right")) - 1)


@register_jitable(inline="always")
def interp1_at(x: float, xp: Any, fp: Any, j: int) -> Any:
    """:func:`interp1` given j = searchsorted(xp, x, "right") - 1 (for a caller that searched xp already)."""
    n = xp.shape[0]
    if x < xp[0]:
        return fp[0]
    if x >= xp[n - 1]:
        return fp[n - 1]
    if xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    return slope * (x - xp[j]) + fp[j]


@register_jitable(inline="always")
def _dot(a: Any, b: Any) -> Any:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@register_jitable(inline="always")
def arc_chain(c1: Any, c2: Any, c3: Any) -> Any:
    """dP/ds, d2P/ds2, d3P/ds3 of P(s) = c(lambda(s)) from c_l, c_ll, c_lll (3-tuples); docs/planning.md.

    lambda' = 1/|c_l|, lambda'' = -(c_l . c_ll) / |c_l|^4,
    lambda''' = lambda' (-(c_ll . c_ll + c_l . c_lll) / |c_l|^4 + 4 (c_l . c_ll)^2 / |c_l|^6);
    P_s = c_l lambda', P_ss = c_ll lambda'^2 + c_l lambda'',
    P_sss = c_lll lambda'^3 + 3 c_ll lambda' lambda'' + c_l lambda'''.
    """
    n2 = _dot(c1, c1)
    l1 = 1.0 / math.sqrt(n2)
    g = _dot(c1, c2)
    n4 = n2 * n2
    l2 = -g / n4
    dg = _dot(c2, c2) + _dot(c1, c3)
    l3 = l1 * (-dg / n4 + 4.0 * g * g / (n4 * n2))
    l11, l12, l111 = l1 * l1, l1 * l2, math.pow(l1, 3.0)
    p1 = (c1[0] * l1, c1[1] * l1, c1[2] * l1)
    p2 = (c2[0] * l11 + c1[0] * l2, c2[1] * l11 + c1[1] * l2, c2[2] * l11 + c1[2] * l2)
    p3 = (
        c3[0] * l111 + 3.0 * c2[0] * l12 + c1[0] * l3,
        c3[1] * l111 + 3.0 * c2[1] * l12 + c1[1] * l3,
        c3[2] * l111 + 3.0 * c2[2] * l12 + c1[2] * l3,
    )
    return p1, p2, p3


@njit(cache=True)
def _time_chain(P: Any, sd: Any, s1sq: Any, s1cube: Any, out: Any) -> None:  # pragma: no cover - compiled
    """``time_chain``'s loop: the products and sums of its formulas, in the order numpy evaluates them."""
    for n in range(P.shape[1]):
        s1, s2, s3, q, c = sd[1, n], sd[2, n], sd[3, n], s1sq[n], s1cube[n]
        for i in range(3):
            p1, p2, p3 = P[1, n, i], P[2, n, i], P[3, n, i]
            out[0, n, i] = P[0, n, i]
            out[1, n, i] = p1 * s1
            out[2, n, i] = p2 * q + p1 * s2
            out[3, n, i] = p3 * c + 3.0 * p2 * s1 * s2 + p1 * s3


def time_chain(P: np.ndarray, sd: np.ndarray) -> np.ndarray:
    """c(t) = P(s(t)) and its time derivatives from P and its s-derivatives (4, N, 3) and s(t) and its time
    derivatives (4, N): c' = P_s s', c'' = P_ss s'^2 + P_s s'', c''' = P_sss s'^3 + 3 P_ss s' s'' + P_s s'''
    (a compiled loop; s'^2 and s'^3 by numpy's power, so the result is that of the same expressions in numpy)."""
    P = np.ascontiguousarray(P, dtype=np.float64)
    sd = np.ascontiguousarray(sd, dtype=np.float64)
    out = np.empty_like(P)
    _time_chain(P, sd, sd[1] ** 2, sd[1] ** 3, out)
    return out
