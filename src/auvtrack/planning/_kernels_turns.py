"""``TurnedWaypointPath``'s per-sample work, compiled (issue #12 item 6).

The geometry (``planning._waypoint_path`` module docstring): pieces of the horizontal curve with the
curvature ramp kappa = kappa_a + (kappa_b - kappa_a) S(u / L), S(x) = 3 x^2 - 2 x^3, the heading
psi = psi_0 + kappa_a u + (kappa_b - kappa_a) L Sint(u / L), Sint(x) = x^3 - x^4 / 2, the position as the
24-point Gauss-Legendre integral of (cos psi, sin psi), the vertical blends
z'' = Delta g 15 / (16 b) (1 - (sigma / b)^2)^2, the 3-D arc length int sqrt(1 + z'^2) dlambda and its
inverse by Newton's method.  Each is a ``register_jitable`` function of one sample: the path's
``numba.njit`` loops run them, its construction and the tests call them uncompiled.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ._kernels_arc import NEWTON_ITERATIONS, arc_chain, interp1, interp1_at, interval, pairwise_sum

__all__ = [
    "GL24_W",
    "GL24_X",
    "TurnArrays",
    "blend_at",
    "heading_at",
    "piece_position",
    "turned_curve_at",
    "turned_arc",
    "turned_parameter",
    "fill_turned",
]

GL24_X, GL24_W = np.polynomial.legendre.leggauss(24)
"""Gauss-Legendre nodes and weights of the position and arc-length integrals."""
NEWTON_RTOL = 1e-13
"""Newton stops when its step is below this times (1 + horizontal length)."""


class TurnArrays(NamedTuple):
    """A ``TurnedWaypointPath`` as arrays: pieces (n, 6: length, kappa_a, kappa_b, psi_0, start x, start y; one
    table, so a sample's call takes one array for them), the pieces' start lambda,
    waypoints' lambda and depth, grades, grade changes and blend centres, blend half-width b [m], horizontal
    length [m], arc-length breaks (lambda), the arc length at each, and sqrt(1 + g^2) of each break interval where
    the grade g is constant there (outside the vertical blends; -1 inside one)."""

    pieces: np.ndarray
    plam: np.ndarray
    wlam: np.ndarray
    wz: np.ndarray
    grade: np.ndarray
    dgrade: np.ndarray
    centres: np.ndarray
    blend_m: float
    horizontal_m: float
    brk: np.ndarray
    s_brk: np.ndarray
    brk_slope: np.ndarray


@register_jitable(inline="always")
def heading_at(u: float, length: float, ka: float, kb: float, psi0: float) -> Any:
    """Heading, curvature and d(curvature)/du at u in a piece (S, Sint, S' of the ramp at x = u / L)."""
    x = u / length if length > 0.0 else 0.0
    x2 = x * x
    x3 = x2 * x
    s = 3.0 * x2 - 2.0 * x3
    sint = x3 - 0.5 * (x3 * x)
    ds = 6.0 * x - 6.0 * x2
    dk = kb - ka
    psi = psi0 + ka * u + dk * length * sint
    kappa = ka + dk * s
    dkappa = dk * ds / length if length > 0.0 else 0.0
    return psi, kappa, dkappa


@register_jitable
def piece_position(u: float, length: float, ka: float, kb: float, psi0: float, w: Any) -> Any:
    """int_0^u (cos psi, sin psi) du' in a piece: exact on a straight piece (u (cos psi0, sin psi0)) and on an
    arc (chord 2 sin(kappa u / 2) / kappa at the mean heading psi0 + kappa u / 2), the 24-point Gauss-Legendre
    sum on a curvature ramp; w: work of 48."""
    if ka == kb:
        if ka == 0.0:
            return u * np.cos(psi0), u * np.sin(psi0)
        a = 0.5 * ka * u
        chord = 2.0 * np.sin(a) / ka
        return chord * np.cos(psi0 + a), chord * np.sin(psi0 + a)
    half = 0.5 * u
    for i in range(24):
        psi = heading_at(half * (1.0 + GL24_X[i]), length, ka, kb, psi0)[0]
        w[i] = np.cos(psi) * GL24_W[i]
        w[24 + i] = np.sin(psi) * GL24_W[i]
    return pairwise_sum(w, 24) * half, pairwise_sum(w[24:], 24) * half


@register_jitable
def _nearest_blend(lam: float, centres: Any) -> int:
    """Index of the blend centre nearest lambda (the lower one on a tie), nondecreasing in lambda; centres non-empty."""
    nc = centres.shape[0]
    top = nc - 1 if nc > 1 else 1
    k = min(max(int(np.searchsorted(centres, lam)), 1), top) - 1
    if nc > 1 and abs(lam - centres[k + 1]) < abs(lam - centres[k]):
        k = k + 1
    return k


@register_jitable(inline="always")
def blend_at(lam: float, centres: Any, dgrade: Any, b: float) -> Any:
    """Corrections (z, z', z'', z''') of the nearest vertical blend to the piecewise-linear depth."""
    if centres.shape[0] == 0:
        return 0.0, 0.0, 0.0, 0.0
    return _blend_k(lam, _nearest_blend(lam, centres), centres, dgrade, b)


@register_jitable(inline="always")
def _blend_k(lam: float, k: int, centres: Any, dgrade: Any, b: float) -> Any:
    """``blend_at``'s corrections of the blend k."""
    sig = lam - centres[k]
    dg = dgrade[k] if abs(sig) <= b else 0.0
    x = min(max(sig / b, -1.0), 1.0)
    x2 = x * x
    one = 1.0 - x2
    w1 = 15.0 / 16.0 * (x * (1.0 + x2 * (-2.0 / 3.0 + x2 / 5.0)) + 8.0 / 15.0)
    w2 = 15.0 / 16.0 * (x2 * (0.5 + x2 * (-1.0 / 6.0 + x2 / 30.0)) + 8.0 * x / 15.0 + 1.0 / 6.0)
    c0 = dg * b * (w2 - max(x, 0.0))
    c1 = dg * (w1 - (1.0 if sig >= 0.0 else 0.0))  # the kink of the linear interpolant at sig = 0
    c2 = dg * 15.0 / (16.0 * b) * one * one
    c3 = dg * 15.0 / (16.0 * b * b) * (-4.0 * x * one)
    return c0, c1, c2, c3


@register_jitable(inline="always")
def _vertical(lam: float, wlam: Any, wz: Any, grade: Any, centres: Any, dgrade: Any, b: float) -> Any:
    """z, dz/dlambda, d2z/dlambda2, d3z/dlambda3 at lambda (one search of the waypoints for the grade's
    ``interval`` and the depth's ``interp1``)."""
    r = int(np.searchsorted(wlam, lam, side="right")) - 1
    j = min(max(r, 0), wlam.shape[0] - 2)
    c0, c1, c2, c3 = blend_at(lam, centres, dgrade, b)
    return interp1_at(lam, wlam, wz, r) + c0, grade[j] + c1, c2, c3


@register_jitable(inline="always")
def _slope_at(lam: float, wlam: Any, grade: Any, centres: Any, dgrade: Any, b: float) -> Any:
    """dz/dlambda at lambda alone (``_vertical``'s second value, the same arithmetic; the arrays one by one)."""
    return grade[interval(lam, wlam, wlam.shape[0] - 2)] + blend_at(lam, centres, dgrade, b)[1]


@register_jitable
def _curve_at(
    lam: float,
    H: float,
    plam: Any,
    pieces: Any,
    wlam: Any,
    wz: Any,
    grade: Any,
    centres: Any,
    dgrade: Any,
    b: float,
    w: Any,
) -> Any:
    """``turned_curve_at`` with the path's arrays one by one (the pieces in one table)."""
    lam = min(max(lam, 0.0), H)
    j = interval(lam, plam, plam.shape[0] - 1)
    u = lam - plam[j]
    L, ka, kb, psi0 = pieces[j, 0], pieces[j, 1], pieces[j, 2], pieces[j, 3]
    psi, kappa, dkappa = heading_at(u, L, ka, kb, psi0)
    c, s = np.cos(psi), np.sin(psi)
    if ka == 0.0 and kb == 0.0:  # straight: psi = psi0 + 0 exactly, so piece_position's u (cos psi0, sin psi0) is
        px, py = u * c, u * s  # u (c, s); not computed twice
    else:
        px, py = piece_position(u, L, ka, kb, psi0, w)
    z = _vertical(lam, wlam, wz, grade, centres, dgrade, b)
    kk = kappa * kappa
    return (
        (pieces[j, 4] + px, pieces[j, 5] + py, z[0]),
        (c, s, z[1]),
        (-kappa * s, kappa * c, z[2]),
        (-dkappa * s - kk * c, dkappa * c - kk * s, z[3]),
    )


@register_jitable(inline="always")
def turned_curve_at(T: Any, lam: float, w: Any) -> Any:
    """c, dc/dlambda, d2c/dlambda2, d3c/dlambda3 (3-tuples) at horizontal arc length lambda (clipped)."""
    return _curve_at(lam, T.horizontal_m, T.plam, T.pieces, T.wlam, T.wz, T.grade, T.centres, T.dgrade, T.blend_m, w)


@register_jitable(inline="always")
def _linear_arc(a: float, lam: float, slope: float) -> Any:
    """int_a^lambda sqrt(1 + g^2) dlambda' = (lambda - a) sqrt(1 + g^2) where the grade g is constant (slope =
    sqrt(1 + g^2), ``brk_slope``)."""
    return (lam - a) * slope


@register_jitable
def _gl_arc(a: float, lam: float, wlam: Any, grade: Any, centres: Any, dgrade: Any, b: float, w: Any) -> Any:
    """int_a^lambda sqrt(1 + z'^2) dlambda' by 24-point Gauss-Legendre (``turned_arc_from``'s quadrature; the path's
    vertical arrays passed one by one: a call with four arrays, not the path's 16-field tuple)."""
    half = 0.5 * (lam - a)
    lo, hi = (a + half) + half * GL24_X[0], (a + half) + half * GL24_X[23]  # the extreme nodes
    nw = wlam.shape[0] - 2
    jw = interval(lo, wlam, nw)
    # both look-ups are monotone in lambda: equal at the extreme nodes, they hold for all 24
    same = interval(hi, wlam, nw) == jw
    k = -1
    if centres.shape[0] > 0:
        k = _nearest_blend(lo, centres)
        kh = _nearest_blend(hi, centres)
        same = same and kh == k
    g = grade[jw]
    for i in range(24):
        li = (a + half) + half * GL24_X[i]
        if not same:
            zp = _slope_at(li, wlam, grade, centres, dgrade, b)
        elif k >= 0:
            zp = g + _blend_k(li, k, centres, dgrade, b)[1]
        else:
            zp = g + 0.0
        w[i] = np.sqrt(1.0 + zp * zp) * GL24_W[i]
    return pairwise_sum(w, 24) * half


@register_jitable(inline="always")
def turned_arc_from(T: Any, a: float, lam: float, w: Any, j: int = -1) -> Any:
    """int_a^lambda sqrt(1 + z'^2) dlambda' (a, lambda in the break interval j, or between two breaks if j < 0):
    (lambda - a) sqrt(1 + g^2) where the grade g is constant (``brk_slope`` >= 0), else 24-point Gauss-Legendre."""
    if j >= 0 and T.brk_slope[j] >= 0.0:
        return _linear_arc(a, lam, T.brk_slope[j])
    return _gl_arc(a, lam, T.wlam, T.grade, T.centres, T.dgrade, T.blend_m, w)


@register_jitable(inline="always")
def _arc_at(
    lam: float, brk: Any, s_brk: Any, brk_slope: Any, wlam: Any, grade: Any, centres: Any, dgrade: Any, b: float, w: Any
) -> Any:
    """``turned_arc`` with the path's arrays one by one."""
    j = interval(lam, brk, brk.shape[0] - 2)
    if brk_slope[j] >= 0.0:  # the constant-grade case without the quadrature
        return s_brk[j] + _linear_arc(brk[j], lam, brk_slope[j])
    return s_brk[j] + _gl_arc(brk[j], lam, wlam, grade, centres, dgrade, b, w)


@register_jitable(inline="always")
def turned_arc(T: Any, lam: float, w: Any) -> Any:
    """3-D arc length s(lambda) from the table at the breaks."""
    return _arc_at(lam, T.brk, T.s_brk, T.brk_slope, T.wlam, T.grade, T.centres, T.dgrade, T.blend_m, w)


@register_jitable
def _newton(
    s: float,
    H: float,
    brk: Any,
    s_brk: Any,
    brk_slope: Any,
    wlam: Any,
    grade: Any,
    centres: Any,
    dgrade: Any,
    b: float,
    w: Any,
) -> Any:
    """``turned_parameter`` with the path's arrays one by one (a call of a function with the path's 16-field tuple
    costs more than the whole Newton iteration on a straight leg)."""
    s = min(max(s, 0.0), s_brk[s_brk.shape[0] - 1])
    lam = interp1(s, s_brk, brk)
    for _ in range(NEWTON_ITERATIONS):
        zp = _slope_at(lam, wlam, grade, centres, dgrade, b)
        step = (_arc_at(lam, brk, s_brk, brk_slope, wlam, grade, centres, dgrade, b, w) - s) / np.sqrt(1.0 + zp * zp)
        lam = min(max(lam - step, 0.0), H)
        if abs(step) <= NEWTON_RTOL * (1.0 + H):
            break
    return lam


@register_jitable(inline="always")
def turned_parameter(T: Any, s: float, w: Any) -> Any:
    """lambda(s) by Newton's method from the interpolation of the break table, clipped to the path."""
    return _newton(s, T.horizontal_m, T.brk, T.s_brk, T.brk_slope, T.wlam, T.grade, T.centres, T.dgrade, T.blend_m, w)


@njit(cache=True)
def _fill(T: Any, x: Any, what: int, out: Any) -> None:  # pragma: no cover - compiled
    """x (N,): what 0: out (4, N, 3) = P and its s-derivatives at arc lengths x; 1: c and its lambda-derivatives at
    lambda = x; 2: out[0, :, 0] = lambda(s) at s = x; 3: out[0, :, 0] = s(lambda) at lambda = x."""
    w = np.empty(48)
    for n in range(x.shape[0]):
        if what == 3:
            out[0, n, 0] = turned_arc(T, x[n], w)
            continue
        lam = turned_parameter(T, x[n], w) if what == 0 or what == 2 else x[n]
        if what == 2:
            out[0, n, 0] = lam
            continue
        d = turned_curve_at(T, lam, w)
        if what == 0:
            p1, p2, p3 = arc_chain(d[1], d[2], d[3])
            d = (d[0], p1, p2, p3)
        for i in range(4):
            for c in range(3):
                out[i, n, c] = d[i][c]


@njit(cache=True)
def _segments(T: Any, out: Any) -> None:  # pragma: no cover - compiled
    w = np.empty(48)
    for j in range(out.shape[0]):
        out[j] = turned_arc_from(T, T.brk[j], T.brk[j + 1], w, j)


def fill_turned(T: TurnArrays, x: Any, what: str) -> np.ndarray:
    """Compiled evaluation at x (N,): ``what`` = "path" (4, N, 3) at arc lengths, "curve" (4, N, 3) at horizontal
    arc lengths, "parameter" lambda(s) (N,), "arc" s(lambda) (N,), "segments" the arc length between the breaks."""
    if what == "segments":
        seg = np.empty(T.brk.size - 1)
        _segments(T, seg)
        return seg
    xx = np.ascontiguousarray(np.atleast_1d(np.asarray(x, dtype=np.float64)))
    code = ("path", "curve", "parameter", "arc").index(what)
    out = np.empty((4, xx.size, 3)) if code < 2 else np.empty((1, xx.size, 1))
    _fill(T, xx, code, out)
    return out if code < 2 else out[0, :, 0].copy()
