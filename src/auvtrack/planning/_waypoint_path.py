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
from ._kernels_turns import TurnArrays, fill_turned, heading_at, piece_position

__all__ = ["TurnedWaypointPath", "polyline_distance"]

_TURN_EPS_RAD = 1e-9  # heading changes below this are straight continuations (no turn)
_SAMPLE_STEP_M = 0.5  # spacing of the points that seed the nearest-point search

FArray = NDArray[np.float64]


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
                    psi = float(heading_at(length, length, ka, kb, psi)[0])
                psi = float(bearings[k + 1])  # removes the last-bit rounding of the turn's heading
        self._pl = np.array([p[0] for p in pieces])
        self._pka = np.array([p[1] for p in pieces])
        self._pkb = np.array([p[2] for p in pieces])
        self._ppsi = np.array([p[3] for p in pieces])
        self._plam = np.concatenate([[0.0], np.cumsum(self._pl)[:-1]])
        w = np.empty(48)
        ends = np.array([piece_position(L, L, ka_, kb_, p0, w) for L, ka_, kb_, p0 in pieces])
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
        w = np.empty(48)
        for length, ka, kb in shape:
            xy = xy + np.array(piece_position(length, length, ka, kb, psi, w))
            psi = float(heading_at(length, length, ka, kb, psi)[0])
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

        def f64(a: Any) -> FArray:
            return np.ascontiguousarray(a, dtype=np.float64)

        T = TurnArrays(
            pieces=f64(np.column_stack([self._pl, self._pka, self._pkb, self._ppsi, self._pxy[:, 0], self._pxy[:, 1]])),
            plam=f64(self._plam),
            wlam=f64(self.waypoint_lambda_m),
            wz=f64(self.waypoints_m[:, 2]),
            grade=f64(self._grade),
            dgrade=f64(self._dgrade),
            centres=f64(self._centres),
            blend_m=self.vertical_blend_m,
            horizontal_m=self.horizontal_length_m,
            brk=f64(self._brk),
            s_brk=np.zeros(self._brk.size),
            brk_slope=f64(self._break_slopes()),
        )
        self._s_brk = np.concatenate([[0.0], np.cumsum(fill_turned(T, None, "segments"))])
        self._arrays = T._replace(s_brk=self._s_brk)
        self.length_m = float(self._s_brk[-1])

    def _break_slopes(self) -> FArray:
        """sqrt(1 + g^2) of each arc-length break interval outside the vertical blends (grade g constant), -1
        inside one (the breaks include every blend's ends, so each interval is wholly inside or outside)."""
        mid = 0.5 * (self._brk[:-1] + self._brk[1:])
        if self._centres.size:
            near = np.min(np.abs(mid[:, None] - self._centres[None, :]), axis=1)
        else:
            near = np.full(mid.size, np.inf)
        lam_w = self.waypoint_lambda_m
        j = np.clip(np.searchsorted(lam_w, mid, side="right") - 1, 0, lam_w.size - 2)
        g = self._grade[j]
        return np.where(near > self.vertical_blend_m, np.sqrt(1.0 + g * g), -1.0)

    def _build_search(self) -> None:
        n = max(2, int(math.ceil(self.horizontal_length_m / _SAMPLE_STEP_M)) + 1)
        self._lam_samples = np.linspace(0.0, self.horizontal_length_m, n)
        self._tree = cKDTree(self.curve_derivatives(self._lam_samples)[0])

    # --- evaluation (compiled: ``planning._kernels_turns``) ------------------------------------
    def _arc(self, lam: FArray) -> FArray:
        """3-D arc length s at horizontal arc lengths ``lam`` (``turned_arc``)."""
        return fill_turned(self._arrays, lam, "arc")

    def curve_derivatives(self, lam: Any) -> FArray:
        """(4, N, 3): c, dc/dlambda, d2c/dlambda2, d3c/dlambda3 at horizontal arc lengths ``lam`` (``turned_curve_at``)."""
        return fill_turned(self._arrays, lam, "curve")

    def parameter(self, s: Any) -> FArray:
        """lambda(s): horizontal arc length at 3-D arc length ``s`` (N,) [m], by Newton's method (``turned_parameter``)."""
        return fill_turned(self._arrays, s, "parameter")

    def path_derivatives(self, s: Any) -> FArray:
        """(4, N, 3): P, dP/ds, d2P/ds2, d3P/ds3 at arc lengths ``s`` (N,) [m], 0 <= s <= length_m (compiled)."""
        return fill_turned(self._arrays, s, "path")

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
