"""A flyable path through waypoints: straight legs joined by smoothed turns, vertical corners blended.

``TurnedWaypointPath`` is an arc-length parametrised ``Path`` (``path_derivatives(s)``, ``length_m``;
a timing law such as ``ConstantSpeed`` turns it into a trajectory through ``TimedPath``).

Geometry, in the horizontal plane (lambda = horizontal arc length):

* straight legs between the waypoints' horizontal projections;
* at every interior waypoint a turn of signed heading change Delta psi: the curvature rises from 0
  to kappa_p over a transition of length L_t, stays at kappa_p, and falls back to 0 over L_t,
  with the C^1 cubic ramp ``kappa = kappa_p S(u / L_t)``, ``S(x) = 3 x^2 - 2 x^3``.  kappa_p = 1 / R
  (R = ``turn_radius_m``) when |Delta psi| >= L_t / R (a circular arc of radius R between the
  ramps); a smaller turn has no arc and kappa_p = |Delta psi| / L_t < 1 / R.  The radius of
  curvature is never below R; curvature and its derivative are continuous, so the position is C^3
  (tangent, curvature and jerk of a constant-speed traversal continuous);
* heading psi(u) = psi_0 + kappa_a u + (kappa_b - kappa_a) L Sint(u / L), Sint(x) = x^3 - x^4 / 2,
  exact; the position is the integral of (cos psi, sin psi), by Gauss-Legendre quadrature;
* the turn is symmetric, so it starts and ends at the tangent distance T = Y_e / sin|Delta psi|
  from the waypoint (Y_e: the turn's lateral displacement in its entry frame).

Vertically, z(lambda) is the piecewise-linear interpolant of the waypoints' depths at the turns'
mid-points lambda_k, with each grade change Delta g blended over [lambda_k - b, lambda_k + b]
(b = ``vertical_blend_m``) by z'' = Delta g w(sigma), ``w = 15 / (16 b) (1 - (sigma / b)^2)^2``
(unit integral, C^1 at the window ends), so z is C^3.  At the waypoint the blend passes
5 b |Delta g| / 32 from the corner.

The 3-D curve c(lambda) = (x_h, y_h, z) is reparametrised by its arc length s (Newton on a
Gauss-Legendre arc-length integral, chain rule for the derivatives, as ``WaypointSpline``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from ..errors import ConfigError, PlanningError

__all__ = ["TurnedWaypointPath", "polyline_distance"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)
_TURN_EPS_RAD = 1e-9  # heading changes below this are straight continuations (no turn)
_SAMPLE_STEP_M = 0.5  # spacing of the points that seed the nearest-point search

FArray = NDArray[np.float64]


def _ramp(x: FArray) -> tuple[FArray, FArray, FArray]:
    """S(x) = 3x^2 - 2x^3, its integral Sint = x^3 - x^4/2 and its derivative S' = 6x - 6x^2."""
    return 3.0 * x * x - 2.0 * x**3, x**3 - 0.5 * x**4, 6.0 * x - 6.0 * x * x


def _heading(u: FArray, length: FArray, ka: FArray, kb: FArray, psi0: FArray) -> tuple[FArray, FArray, FArray]:
    """Heading, curvature and d(curvature)/du at u in a piece of the horizontal curve."""
    x = np.where(length > 0.0, u / np.where(length > 0.0, length, 1.0), 0.0)
    s, sint, ds = _ramp(x)
    dk = kb - ka
    psi = psi0 + ka * u + dk * length * sint
    kappa = ka + dk * s
    dkappa = np.where(length > 0.0, dk * ds / np.where(length > 0.0, length, 1.0), 0.0)
    return psi, kappa, dkappa


def _turn_shape(dpsi: float, radius: float, transition: float) -> list[tuple[float, float, float]]:
    """Pieces (length, kappa_a, kappa_b) of a turn by ``dpsi`` (signed) [m, 1/m, 1/m]."""
    sign = 1.0 if dpsi > 0.0 else -1.0
    a = abs(dpsi)
    kappa = 1.0 / radius
    if a >= kappa * transition:
        arc = (a - kappa * transition) / kappa
        return [(transition, 0.0, sign * kappa), (arc, sign * kappa, sign * kappa), (transition, sign * kappa, 0.0)]
    kp = sign * a / transition
    return [(transition, 0.0, kp), (transition, kp, 0.0)]


def _integrate_piece(u: FArray, length: FArray, ka: FArray, kb: FArray, psi0: FArray) -> FArray:
    """(N, 2) integral of (cos psi, sin psi) over [0, u] (Gauss-Legendre, ``_GL_X`` nodes)."""
    half = 0.5 * u
    nodes = half[:, None] * (1.0 + _GL_X[None, :])
    psi, _, _ = _heading(nodes, length[:, None], ka[:, None], kb[:, None], psi0[:, None])
    out = np.empty((u.size, 2))
    out[:, 0] = (np.cos(psi) * _GL_W).sum(axis=1) * half
    out[:, 1] = (np.sin(psi) * _GL_W).sum(axis=1) * half
    return out


def _blend(lam: FArray, centres: FArray, dgrade: FArray, b: float) -> tuple[FArray, FArray, FArray, FArray]:
    """Corrections (z, z', z'', z''') of the vertical blends to the piecewise-linear depth.

    The windows [centre - b, centre + b] do not overlap, so each lambda sees at most the nearest one.
    """
    if centres.size == 0:
        zero = np.zeros_like(lam)
        return zero, zero.copy(), zero.copy(), zero.copy()
    k = np.clip(np.searchsorted(centres, lam), 1, centres.size - 1 if centres.size > 1 else 1) - 1
    if centres.size > 1:
        k = np.where(np.abs(lam - centres[k + 1]) < np.abs(lam - centres[k]), k + 1, k)
    sig = lam - centres[k]
    dg = np.where(np.abs(sig) <= b, dgrade[k], 0.0)
    x = np.clip(sig / b, -1.0, 1.0)
    x2 = x * x
    one = 1.0 - x2
    w1 = 15.0 / 16.0 * (x * (1.0 + x2 * (-2.0 / 3.0 + x2 / 5.0)) + 8.0 / 15.0)
    w2 = 15.0 / 16.0 * (x2 * (0.5 + x2 * (-1.0 / 6.0 + x2 / 30.0)) + 8.0 * x / 15.0 + 1.0 / 6.0)
    c0 = dg * b * (w2 - np.maximum(x, 0.0))
    c1 = dg * (w1 - (sig >= 0.0))  # the kink of np.interp at sig = 0
    c2 = dg * 15.0 / (16.0 * b) * one * one
    c3 = dg * 15.0 / (16.0 * b * b) * (-4.0 * x * one)
    return c0, c1, c2, c3


class TurnedWaypointPath:
    """Straight legs joined by turns of radius >= ``turn_radius_m``, depth corners blended (module docstring).

    Parameters
    ----------
    waypoints_m : (K, 3) array [m]
        K >= 2 NED waypoints; consecutive ones must differ horizontally.
    turn_radius_m : float
        R > 0 [m], the smallest radius of curvature of the horizontal turns (choose it >= the
        vehicle's feasible turn radius).
    transition_length_m : float
        L_t > 0 [m], length of each curvature ramp.
    vertical_blend_m : float
        b > 0 [m], half-width (horizontal arc length) of each vertical blend.

    Raises
    ------
    ConfigError
        Malformed waypoints or non-positive lengths.
    PlanningError
        Two waypoints on one vertical, a reversal (turn of 180 deg), or turns / blends that do not
        fit on a leg (the message names the leg and what to shrink).
    """

    def __init__(
        self, waypoints_m: Any, *, turn_radius_m: float, transition_length_m: float, vertical_blend_m: float
    ) -> None:
        P = np.array(waypoints_m, dtype=float)
        if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] < 2 or not np.all(np.isfinite(P)):
            raise ConfigError(
                f"TurnedWaypointPath: waypoints_m must be a (K, 3) array of finite numbers, K >= 2; got shape {P.shape}"
            )
        for name, v in (
            ("turn_radius_m", turn_radius_m),
            ("transition_length_m", transition_length_m),
            ("vertical_blend_m", vertical_blend_m),
        ):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise ConfigError(f"TurnedWaypointPath: {name} must be > 0 m, got {v!r}")
        self.waypoints_m = P
        self.turn_radius_m = float(turn_radius_m)
        self.transition_length_m = float(transition_length_m)
        self.vertical_blend_m = float(vertical_blend_m)
        self._build_horizontal()
        self._build_vertical()
        self._build_arc_length()
        self._build_search()

    def __repr__(self) -> str:
        return (
            f"TurnedWaypointPath(waypoints_m={self.waypoints_m.tolist()!r}, turn_radius_m={self.turn_radius_m!r}, "
            f"transition_length_m={self.transition_length_m!r}, vertical_blend_m={self.vertical_blend_m!r})"
        )

    # --- construction -------------------------------------------------------------------------
    def _build_horizontal(self) -> None:
        P = self.waypoints_m
        d = np.diff(P[:, :2], axis=0)
        legs = np.hypot(d[:, 0], d[:, 1])
        if np.min(legs) < 1e-6:
            k = int(np.argmin(legs))
            raise PlanningError(
                f"TurnedWaypointPath: waypoints {k} and {k + 1} lie on one vertical ({P[k].tolist()}, "
                f"{P[k + 1].tolist()}); a turning path needs horizontal legs: move one of them"
            )
        bearings = np.arctan2(d[:, 1], d[:, 0])
        dpsi = np.angle(np.exp(1j * np.diff(bearings)))
        if np.any(np.abs(dpsi) > math.pi - 1e-6):
            k = int(np.argmax(np.abs(dpsi))) + 1
            raise PlanningError(f"TurnedWaypointPath: the path reverses at waypoint {k}; add a waypoint beside it")
        shapes: list[list[tuple[float, float, float]]] = []
        tangent = np.zeros(len(P))
        for k, a in enumerate(dpsi, start=1):
            if abs(a) < _TURN_EPS_RAD:
                shapes.append([])
                continue
            sh = _turn_shape(float(a), self.turn_radius_m, self.transition_length_m)
            end = self._piece_chain(sh, 0.0, np.zeros(2))[-1]
            tangent[k] = abs(end[1]) / math.sin(abs(a))
            shapes.append(sh)
        for k, leg in enumerate(legs):
            if tangent[k] + tangent[k + 1] > leg:
                raise PlanningError(
                    f"TurnedWaypointPath: the turns at waypoints {k} and {k + 1} need {tangent[k] + tangent[k + 1]:.4g} m"
                    f" of the {leg:.4g} m leg between them; reduce turn_radius_m or transition_length_m"
                )
        self.tangent_distances_m = tangent
        self.turn_angles_rad = np.concatenate([[0.0], dpsi, [0.0]])
        pieces: list[tuple[float, float, float, float]] = []  # (length, kappa_a, kappa_b, psi0)
        psi = float(bearings[0])
        for k in range(len(legs)):
            pieces.append((legs[k] - tangent[k] - tangent[k + 1], 0.0, 0.0, psi))
            if k + 1 < len(legs):
                for length, ka, kb in shapes[k]:
                    pieces.append((length, ka, kb, psi))
                    psi = float(
                        _heading(np.array(length), np.array(length), np.array(ka), np.array(kb), np.array(psi))[0]
                    )
                psi = float(bearings[k + 1])  # removes the last-bit rounding of the turn's heading
        self._pl = np.array([p[0] for p in pieces])
        self._pka = np.array([p[1] for p in pieces])
        self._pkb = np.array([p[2] for p in pieces])
        self._ppsi = np.array([p[3] for p in pieces])
        self._plam = np.concatenate([[0.0], np.cumsum(self._pl)[:-1]])
        ends = _integrate_piece(self._pl, self._pl, self._pka, self._pkb, self._ppsi)
        self._pxy = P[0, :2] + np.concatenate([np.zeros((1, 2)), np.cumsum(ends, axis=0)[:-1]])
        self.horizontal_length_m = float(self._pl.sum())
        # horizontal arc length of each waypoint: the turns' mid-points, the ends
        lam_w = np.zeros(len(P))
        acc = 0.0
        for k in range(len(legs)):
            acc += legs[k] - tangent[k] - tangent[k + 1]
            if k + 1 < len(legs):
                turn = sum(length for length, _, _ in shapes[k])
                lam_w[k + 1] = acc + 0.5 * turn
                acc += turn
        lam_w[-1] = self.horizontal_length_m
        self.waypoint_lambda_m = lam_w

    def _piece_chain(self, shape: list[tuple[float, float, float]], psi0: float, xy0: FArray) -> list[FArray]:
        """End points of a chain of pieces starting at ``xy0`` with heading ``psi0``."""
        out, psi, xy = [], psi0, xy0.copy()
        for length, ka, kb in shape:
            L = np.array([length])
            xy = xy + _integrate_piece(L, L, np.array([ka]), np.array([kb]), np.array([psi]))[0]
            psi = float(_heading(L, L, np.array([ka]), np.array([kb]), np.array([psi]))[0][0])
            out.append(xy)
        return out

    def _build_vertical(self) -> None:
        lam, z, b = self.waypoint_lambda_m, self.waypoints_m[:, 2], self.vertical_blend_m
        gaps = np.diff(lam)
        grade = np.diff(z) / gaps
        self._grade = grade
        self._dgrade = np.diff(grade)
        self._centres = lam[1:-1]
        need = np.full(gaps.size, 2.0 * b)
        need[0] -= b
        need[-1] -= b
        if gaps.size == 1:
            need[0] = 0.0
        bad = np.flatnonzero(need > gaps)
        if bad.size:
            k = int(bad[0])
            raise PlanningError(
                f"TurnedWaypointPath: the vertical blends of {b:.4g} m each do not fit between waypoints {k} and "
                f"{k + 1} ({gaps[k]:.4g} m of horizontal path); reduce vertical_blend_m"
            )

    def _build_arc_length(self) -> None:
        b = self.vertical_blend_m
        brk = np.unique(
            np.concatenate([[0.0, self.horizontal_length_m], self._centres - b, self._centres, self._centres + b])
        )
        self._brk = brk[(brk >= 0.0) & (brk <= self.horizontal_length_m)]
        seg = self._arc_from_breaks(self._brk[1:], np.arange(self._brk.size - 1))
        self._s_brk = np.concatenate([[0.0], np.cumsum(seg)])
        self.length_m = float(self._s_brk[-1])

    def _build_search(self) -> None:
        n = max(2, int(math.ceil(self.horizontal_length_m / _SAMPLE_STEP_M)) + 1)
        self._lam_samples = np.linspace(0.0, self.horizontal_length_m, n)
        self._tree = cKDTree(self.curve_derivatives(self._lam_samples)[0])

    # --- evaluation in the horizontal arc length lambda ----------------------------------------
    def _vertical(self, lam: FArray) -> tuple[FArray, FArray, FArray, FArray]:
        w = self.waypoint_lambda_m
        j = np.clip(np.searchsorted(w, lam, side="right") - 1, 0, w.size - 2)
        c0, c1, c2, c3 = _blend(lam, self._centres, self._dgrade, self.vertical_blend_m)
        z = np.interp(lam, w, self.waypoints_m[:, 2]) + c0
        return z, self._grade[j] + c1, c2, c3

    def _arc_from_breaks(self, lam: FArray, j: NDArray[np.intp]) -> FArray:
        """Arc length from break ``j`` to ``lam`` (Gauss-Legendre on sqrt(1 + z'^2))."""
        a = self._brk[j]
        half = 0.5 * (lam - a)
        nodes = (a + half)[:, None] + half[:, None] * _GL_X[None, :]
        zp = self._vertical(nodes.ravel())[1].reshape(nodes.shape)
        out: FArray = (np.sqrt(1.0 + zp * zp) * _GL_W).sum(axis=1) * half
        return out

    def _arc(self, lam: FArray) -> FArray:
        j = np.clip(np.searchsorted(self._brk, lam, side="right") - 1, 0, self._brk.size - 2)
        out: FArray = self._s_brk[j] + self._arc_from_breaks(lam, j)
        return out

    def curve_derivatives(self, lam: Any) -> FArray:
        """(4, N, 3): c, dc/dlambda, d2c/dlambda2, d3c/dlambda3 at horizontal arc lengths ``lam``."""
        lam = np.clip(np.atleast_1d(np.asarray(lam, dtype=float)), 0.0, self.horizontal_length_m)
        j = np.clip(np.searchsorted(self._plam, lam, side="right") - 1, 0, self._plam.size - 1)
        u = lam - self._plam[j]
        L, ka, kb, psi0 = self._pl[j], self._pka[j], self._pkb[j], self._ppsi[j]
        psi, kappa, dkappa = _heading(u, L, ka, kb, psi0)
        c, s = np.cos(psi), np.sin(psi)
        out = np.empty((4, lam.size, 3))
        out[0, :, :2] = self._pxy[j] + _integrate_piece(u, L, ka, kb, psi0)
        out[1, :, 0], out[1, :, 1] = c, s
        out[2, :, 0], out[2, :, 1] = -kappa * s, kappa * c
        out[3, :, 0] = -dkappa * s - kappa * kappa * c
        out[3, :, 1] = dkappa * c - kappa * kappa * s
        out[0, :, 2], out[1, :, 2], out[2, :, 2], out[3, :, 2] = self._vertical(lam)
        return out

    def parameter(self, s: Any) -> FArray:
        """lambda(s): horizontal arc length at 3-D arc length ``s`` (N,) [m], by Newton's method."""
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length_m)
        lam = np.interp(s, self._s_brk, self._brk)
        for _ in range(30):
            zp = self._vertical(lam)[1]
            step = (self._arc(lam) - s) / np.sqrt(1.0 + zp * zp)
            lam = np.clip(lam - step, 0.0, self.horizontal_length_m)
            if np.all(np.abs(step) <= 1e-13 * (1.0 + self.horizontal_length_m)):
                break
        out: FArray = lam
        return out

    def path_derivatives(self, s: Any) -> FArray:
        """(4, N, 3): P, dP/ds, d2P/ds2, d3P/ds3 at arc lengths ``s`` (N,) [m], 0 <= s <= length_m."""
        cd = self.curve_derivatives(self.parameter(s))
        c1, c2, c3 = cd[1], cd[2], cd[3]
        n2 = np.einsum("ij,ij->i", c1, c1)
        l1 = 1.0 / np.sqrt(n2)
        g = np.einsum("ij,ij->i", c1, c2)
        l2 = -g / (n2 * n2)
        dg = np.einsum("ij,ij->i", c2, c2) + np.einsum("ij,ij->i", c1, c3)
        l3 = l1 * (-dg / (n2 * n2) + 4.0 * g * g / (n2 * n2 * n2))
        out = np.empty_like(cd)
        out[0] = cd[0]
        out[1] = c1 * l1[:, None]
        out[2] = c2 * (l1 * l1)[:, None] + c1 * l2[:, None]
        out[3] = c3 * (l1**3)[:, None] + 3.0 * c2 * (l1 * l2)[:, None] + c1 * l3[:, None]
        return out

    # --- geometry queries ----------------------------------------------------------------------
    def waypoint_arc_lengths_m(self) -> FArray:
        """Arc length s of the path point nearest each waypoint by construction (turn mid-points, ends)."""
        return self._arc(self.waypoint_lambda_m)

    def waypoint_offsets_m(self) -> FArray:
        """Distance from each waypoint to the path point at its turn's mid-point (0 at the ends)."""
        p = self.curve_derivatives(self.waypoint_lambda_m)[0]
        out: FArray = np.linalg.norm(p - self.waypoints_m, axis=1)
        return out

    def nearest(self, points: Any) -> tuple[FArray, FArray]:
        """Arc length s of the nearest path point and the distance to it, for (N, 3) points [m].

        Seeded by the nearest of samples every 0.5 m of lambda (k-d tree), refined by Newton's method
        on (c(lambda) - p) . c'(lambda) = 0, clipped to the path's ends.
        """
        p = np.atleast_2d(np.asarray(points, dtype=float))
        if p.ndim != 2 or p.shape[1] != 3 or not np.all(np.isfinite(p)):
            raise ConfigError(f"nearest: points must be a finite (N, 3) array, got shape {p.shape}")
        _, idx = self._tree.query(p)
        lam = self._lam_samples[idx]
        for _ in range(8):
            d = self.curve_derivatives(lam)
            e = d[0] - p
            f = np.einsum("ij,ij->i", e, d[1])
            fp = np.einsum("ij,ij->i", d[1], d[1]) + np.einsum("ij,ij->i", e, d[2])
            lam = np.clip(lam - f / np.where(fp > 0.1, fp, 0.1), 0.0, self.horizontal_length_m)
        dist: FArray = np.linalg.norm(self.curve_derivatives(lam)[0] - p, axis=1)
        return self._arc(lam), dist


def polyline_distance(points: Any, waypoints: Any) -> FArray:
    """Distance from each of the (N, 3) ``points`` to the polyline through the (K, 3) ``waypoints`` [m]."""
    p = np.atleast_2d(np.asarray(points, dtype=float))
    w = np.asarray(waypoints, dtype=float)
    best = np.full(p.shape[0], np.inf)
    for a, b in zip(w[:-1], w[1:]):
        ab = b - a
        t = np.clip((p - a) @ ab / float(ab @ ab), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(p - (a + t[:, None] * ab), axis=1))
    return best
