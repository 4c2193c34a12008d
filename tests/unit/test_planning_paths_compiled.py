"""Compiled path evaluation (issue #12 item 6): ``WaypointSpline`` and ``TurnedWaypointPath`` per sample in numba.

The same ``register_jitable`` sources run compiled (``path_derivatives``) and uncompiled (here); the spline's
Taylor evaluation is checked against scipy's B-spline (an independent implementation), its arc length against
scipy's adaptive quadrature, and the arc-length derivatives of both paths against finite differences."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from auvtrack.planning import WaypointSpline, load_scenario
from auvtrack.planning import _kernels_spline as ks
from auvtrack.planning import _kernels_turns as kt
from auvtrack.planning._kernels_arc import arc_chain
from auvtrack.planning._waypoint_path import TurnedWaypointPath

EXAMPLES = ("spline", "remus-spline", "waypoint-turns")


@pytest.fixture(scope="module")
def paths():
    return {n: load_scenario(f"examples/{n}.toml").curve for n in EXAMPLES}


def _uncompiled(path, s):
    """path_derivatives by the same sources, run as Python functions one sample at a time."""
    out = np.empty((4, s.size, 3))
    for n, x in enumerate(s):
        if isinstance(path, WaypointSpline):
            d = ks.spline_path_at(path._arrays, float(x), np.empty(16))
        else:
            T, w = path._arrays, np.empty(48)
            c = kt.turned_curve_at(T, kt.turned_parameter(T, float(x), w), w)
            d = (c[0], *arc_chain(c[1], c[2], c[3]))
        out[:, n, :] = np.array(d)
    return out


@pytest.mark.parametrize("name", EXAMPLES)
def test_compiled_path_equals_its_uncompiled_source(paths, name):
    path = paths[name]
    s = np.random.default_rng(7).uniform(0.0, path.length_m, 40)
    a, b = path.path_derivatives(s), _uncompiled(path, s)
    if isinstance(path, WaypointSpline):
        # arithmetic, sqrt and pow only: the same IEEE operations in both
        assert np.array_equal(a, b)
    else:
        # cos / sin of numpy on Python floats and of libm in numba may differ in the last bit
        for k in range(4):
            assert np.max(np.abs(a[k] - b[k])) <= 1e-13 * max(1.0, np.max(np.abs(a[k])))


@pytest.mark.parametrize("name", ["spline", "remus-spline"])
def test_spline_taylor_evaluation_matches_scipy_bspline(paths, name):
    path = paths[name]
    lam = np.random.default_rng(3).uniform(0.0, path._knots[-1], 500)
    lam = np.concatenate([lam, path._knots])  # the knots themselves (interval ends)
    S = path._arrays
    for nu, spl in enumerate([path._spl, *path._d]):
        mine = np.array([ks.spline_at(S, float(x), nu) for x in lam])
        ref = spl(lam)
        scale = np.max(np.abs(ref))
        assert np.max(np.abs(mine - ref)) <= 1e-12 * scale, nu


def test_spline_arc_length_matches_adaptive_quadrature(paths):
    path = paths["spline"]
    S, w = path._arrays, np.empty(16)

    def speed(x):
        return float(np.linalg.norm(path._d[0](x)))

    for lam in np.linspace(0.0, path._knots[-1], 9):
        ref = quad(speed, 0.0, lam, points=path._knots[1:-1], epsabs=1e-13, epsrel=1e-13, limit=200)[0]
        assert abs(ks.spline_arc(S, float(lam), w) - ref) <= 1e-9
        assert abs(path.parameter(np.array([ref]))[0] - lam) <= 1e-9


@pytest.mark.parametrize("name", EXAMPLES)
def test_path_derivatives_against_finite_differences(paths, name):
    """P_s, P_ss, P_sss against 4th-order central differences of the level below; |P_s| = 1."""
    path = paths[name]
    h = 1e-2
    s = np.random.default_rng(11).uniform(2 * h, path.length_m - 2 * h, 200)
    d = path.path_derivatives(s)
    f = {k: path.path_derivatives(s + k * h) for k in (-2, -1, 1, 2)}
    np.testing.assert_allclose(np.linalg.norm(d[1], axis=1), 1.0, rtol=0, atol=1e-13)
    for k in range(3):
        fd = (f[-2][k] - 8.0 * f[-1][k] + 8.0 * f[1][k] - f[2][k]) / (12.0 * h)
        scale = max(1e-3, float(np.max(np.abs(d[k + 1]))))
        # truncation h^4 / 30 |P^(k+5)|, rounding ~ eps |P^(k)| / h
        assert np.max(np.abs(fd - d[k + 1])) <= 2e-6 * scale + 1e-11 * np.max(np.abs(d[k])) / h, k


def test_turned_path_curve_derivatives_against_finite_differences(paths):
    """The lambda-derivatives of c (heading, curvature ramps, vertical blends) against central differences."""
    path: TurnedWaypointPath = paths["waypoint-turns"]
    h = 1e-2
    lam = np.random.default_rng(5).uniform(2 * h, path.horizontal_length_m - 2 * h, 300)
    d = path.curve_derivatives(lam)
    f = {k: path.curve_derivatives(lam + k * h) for k in (-2, -1, 1, 2)}
    for k in range(3):
        fd = (f[-2][k] - 8.0 * f[-1][k] + 8.0 * f[1][k] - f[2][k]) / (12.0 * h)
        assert np.max(np.abs(fd - d[k + 1])) <= 1e-6 * max(1e-3, float(np.max(np.abs(d[k + 1])))), k


def test_turned_path_heading_and_blend_sources_by_hand():
    """heading_at and blend_at at hand values: a full ramp turns by (kappa_b - kappa_a) L / 2; a blend's
    z'' integrates to the grade change."""
    psi, kappa, dkappa = kt.heading_at(20.0, 20.0, 0.0, 0.025, 0.3)
    assert math.isclose(psi, 0.3 + 0.025 * 20.0 / 2.0, rel_tol=0, abs_tol=1e-15)
    assert kappa == 0.025 and dkappa == 0.0
    centres, dgrade, b = np.array([100.0]), np.array([0.2]), 30.0
    z2 = [kt.blend_at(100.0 + x, centres, dgrade, b)[2] for x in kt.GL24_X * b]
    assert math.isclose(float(np.dot(z2, kt.GL24_W)) * b, 0.2, rel_tol=1e-13)
    assert kt.blend_at(200.0, centres, dgrade, b) == (0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    "piece",
    [(37.0, 50.0, 0.0, 0.0, 0.7), (30.0, 30.0, 0.025, 0.025, -1.2), (12.0, 30.0, -0.025, -0.025, 2.9)],
    ids=["straight", "arc-starboard", "arc-port"],
)
def test_straight_and_arc_pieces_in_closed_form_match_adaptive_quadrature(piece):
    """piece_position's exact straight-piece and arc formulas against scipy's adaptive quadrature of
    (cos psi, sin psi) with the heading of heading_at."""
    u, L, ka, kb, psi0 = piece
    x, y = kt.piece_position(u, L, ka, kb, psi0, np.empty(48))
    for got, fn in ((x, math.cos), (y, math.sin)):
        ref = quad(lambda v: fn(kt.heading_at(v, L, ka, kb, psi0)[0]), 0.0, u, epsabs=1e-12, epsrel=0.0)[0]
        assert abs(got - ref) <= 1e-12
