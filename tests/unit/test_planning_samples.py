"""Session 7 of planning at kernel speed (issue #12 item 6): the curve samples the compiled planner saves must be
the ones it would have computed (grid samples at the DP5 nodes, chunked attempts, the compiled timing chain rule),
and the finite-difference report on its documented subsample still sees a wrong state_dot."""

from __future__ import annotations

import numpy as np
import pytest

from auvtrack.models.paper import paper_params
from auvtrack.planning import ConstantSpeed, Sinusoid, SpeedProfile, TimedPath, WaypointSpline, _kernels, plan
from auvtrack.planning._checks import FD_STEP_S, FD_STRIDE, fd_error, fine_grid, grid_samples
from auvtrack.planning._kernels_arc import time_chain
from auvtrack.planning._modes import _curve_derivs
from auvtrack.planning._planner import _grid
from auvtrack.planning._waypoint_path import TurnedWaypointPath
from auvtrack.vehicles import default_vehicle, load_environment, load_vehicle

SPLINE = WaypointSpline([[0, 0, 10], [60, 20, 12], [120, -10, 15], [180, 0, 10]])
PROFILE = SpeedProfile(initial_speed_m_s=1.2, change_times_s=(10.0,), speeds_m_s=(1.6,), max_acceleration_m_s2=0.05)
TURNS = TurnedWaypointPath(
    [[0.0, 0.0, 0.0], [-20.0, 200.0, 10.0], [-100.0, 600.0, 100.0]],
    turn_radius_m=40.0,
    transition_length_m=20.0,
    vertical_blend_m=30.0,
)


def test_time_chain_is_the_numpy_chain_rule_bit_for_bit():
    """The compiled chain rule of ``TimedPath`` repeats numpy's products and sums (a speed profile: s'', s''' != 0)."""
    t = np.linspace(0.0, 60.0, 6001)
    sd = PROFILE.arc_length(t)
    P = SPLINE.path_derivatives(sd[0])
    s1, s2, s3 = sd[1][:, None], sd[2][:, None], sd[3][:, None]
    want = np.stack([P[0], P[1] * s1, P[2] * s1**2 + P[1] * s2, P[3] * s1**3 + 3.0 * P[2] * s1 * s2 + P[1] * s3])
    assert np.any(sd[2] != 0.0) and np.any(sd[3] != 0.0)
    assert np.array_equal(time_chain(P, sd), want)


@pytest.mark.parametrize("k", [1, 4])
def test_dp5_nodes_take_the_grid_samples(k):
    """The stage samples with the grid's samples at the nodes equal the curve sampled at every stage time."""
    curve = TimedPath(TURNS, ConstantSpeed(speed_m_s=1.5))
    t = _grid("consistent", "paper", 400.0, 0.05)
    grid_d = grid_samples(t, _curve_derivs(curve, fine_grid(t)))
    ts, _ = _kernels._stage_times(t, 1, k)
    nodes = _kernels._grid_nodes(t, ts, k, grid_d)
    assert nodes is not None
    assert np.array_equal(_kernels._stage_samples(curve, ts, nodes), _curve_derivs(curve, ts))
    assert _kernels._grid_nodes(t, ts + 1e-9, k, grid_d) is None  # other times: sampled, not reused


class _Counting:
    """A curve that counts its samples."""

    def __init__(self, curve):
        self.curve, self.samples = curve, 0

    def derivatives(self, t):
        self.samples += np.size(t)
        return self.curve.derivatives(t)


def test_chunked_attempt_is_the_whole_attempt(monkeypatch):
    """An attempt integrated chunk by chunk (chunks of 7 steps) gives the nodes of the single pass bit for bit; a
    coarse attempt failing so badly that the next one takes steps of dt stops after its first chunk."""
    P = paper_params(load_vehicle(default_vehicle()), load_environment("paper"))
    curve = Sinusoid(axial_speed_m_s=1.5, amplitude_m=5.0, period_s=40.0)
    t = _grid("consistent", "paper", 61.44, 0.01)
    y0 = plan(curve, mode="consistent", duration=61.44, dt=0.01)._evaluate.Y[0]
    tol = (1e-12, 1e-13)
    whole = _kernels._attempt(curve, P, y0, t, 1, 1, tol)
    counting = _Counting(curve)
    with monkeypatch.context() as m:
        m.setattr(_kernels, "ATTEMPT_CHUNK", 7)
        chunked = _kernels._attempt(curve, P, y0, t, 1, 1, tol)
        # 2.56 s steps to a 1000 times tighter tolerance: an error norm ~1e11 in the first chunk already
        coarse = _kernels._attempt(counting, P, y0, t, 1, 256, (1e-15, 1e-16))
    assert isinstance(whole, _kernels.ConsistentSolution) and isinstance(chunked, _kernels.ConsistentSolution)
    assert np.array_equal(whole.Y, chunked.Y) and np.array_equal(whole.F, chunked.F)
    assert isinstance(coarse, float) and coarse > 1.0 and 256 >> _kernels._halvings(coarse) <= 1
    assert counting.samples == 5 * 7 + 1  # the first chunk only (of 24 steps)


def test_fd_report_sees_a_wrong_state_dot_at_a_checked_point():
    """The report's check is a finite difference of the states: a state_dot wrong by 1e-6 at one checked grid point
    shows; the same error at a grid point off the subsample (every ``FD_STRIDE``-th point) does not (documented)."""
    ref = plan(SPLINE, timing=PROFILE, mode="consistent", duration=60.0, dt=0.01)
    inner = np.flatnonzero((ref.t - 2 * FD_STEP_S >= ref.t[0]) & (ref.t + 2 * FD_STEP_S <= ref.t[-1]))
    base = fd_error(ref._evaluate, ref.t, ref.state_dot)
    assert base == ref.report.state_dot_fd_error < 1e-7
    checked, skipped = inner[::FD_STRIDE][100], inner[::FD_STRIDE][100] + 1
    for i, seen in ((checked, True), (skipped, False)):
        wrong = ref.state_dot.copy()
        wrong[i, 4] += 1e-6
        err = fd_error(ref._evaluate, ref.t, wrong)
        assert (err >= 1e-6 - base) if seen else (err == base)


def _numpy_check_stats(d, dt):
    """The reductions of the curve checks in numpy (as ``_check_curve`` computed them before session 7)."""
    V, J = d[1], d[3]
    U = np.linalg.norm(V, axis=1)
    gam = np.arctan2(-V[:, 2], np.hypot(V[:, 0], V[:, 1]))
    jdef = np.linalg.norm(J[1::2] - 0.5 * (J[0:-1:2] + J[2::2]), axis=1)
    out = [
        (np.argmin(U), U.min()),
        (np.argmax(np.abs(gam)), gam[np.argmax(np.abs(gam))]),
        (np.argmax(jdef), jdef.max()),
    ]
    scales = []
    for k in range(3):
        lo, mid, hi = d[k + 1, 0:-1:2], d[k + 1, 1::2], d[k + 1, 2::2]
        defect = np.linalg.norm(d[k, 2::2] - d[k, 0:-2:2] - dt / 6.0 * (lo + 4.0 * mid + hi), axis=1)
        out.append((np.argmax(defect), defect.max()))
        scales.append(dt * np.max(np.linalg.norm(d[k + 1], axis=1)) + 1e-12 * (1.0 + np.max(np.abs(d[k]))))
    return out, np.max(np.linalg.norm(J, axis=1)), scales


@pytest.mark.parametrize("name", ["spline", "turns", "weave"])
def test_compiled_curve_checks_are_the_numpy_reductions(name):
    from auvtrack.planning._kernels_checks import curve_check_stats

    curve = {
        "spline": TimedPath(SPLINE, PROFILE),
        "turns": TimedPath(TURNS, ConstantSpeed(speed_m_s=1.5)),
        "weave": Sinusoid(axial_speed_m_s=1.5, amplitude_m=5.0, period_s=40.0, plane="vertical"),
    }[name]
    t = _grid("consistent", "paper", 120.0, 0.05)
    d = _curve_derivs(curve, fine_grid(t))
    ext, idx = curve_check_stats(d, 0.05)
    want, jscale, scales = _numpy_check_stats(d, 0.05)
    assert idx[0] == -1
    for (i, value), slot in zip(want, (1, 2, 3, 5, 6, 7)):
        assert idx[slot] == i and ext[slot] == pytest.approx(value, rel=1e-12, abs=1e-300)
    assert ext[4] == pytest.approx(jscale, rel=1e-14)
    assert np.allclose(ext[8:11], scales, rtol=1e-14, atol=0.0)
    d[2, 7, 1] = np.nan
    assert curve_check_stats(d, 0.05)[1][0] == 7


def test_turned_parameter_compiled_equals_its_uncompiled_source_in_blends_and_ramps():
    """lambda(s) and s(lambda) of the compiled waypoint-turns kernel (Newton and the arc quadrature given the path's
    arrays one by one) are the Python run of the same sources bit for bit (arithmetic and sqrt only), on samples
    inside the vertical blends and the curvature ramps as well as on the straight legs."""
    from auvtrack.planning import _kernels_turns as kt

    T, w = TURNS._arrays, np.empty(48)
    s = np.random.default_rng(11).uniform(0.0, TURNS.length_m, 300)
    lam = TURNS.parameter(s)
    near = np.min(np.abs(lam[:, None] - T.centres[None, :]), axis=1) <= T.blend_m
    j = np.clip(np.searchsorted(T.plam, lam, "right") - 1, 0, T.plam.size - 1)
    ramp = T.pieces[j, 1] != T.pieces[j, 2]
    assert near.sum() >= 20 and ramp.sum() >= 10 and (~near & ~ramp).sum() >= 20
    want = np.array([kt.turned_parameter(T, float(x), w) for x in s])
    assert np.array_equal(lam, want)
    arc = kt.fill_turned(T, lam, "arc")
    assert np.array_equal(arc, np.array([kt.turned_arc(T, float(x), w) for x in lam]))


def test_turned_piece_table_holds_the_pieces_columns():
    """The kernel's one piece table is the path's piece arrays side by side (length, kappa_a, kappa_b, psi_0, x, y)."""
    T = TURNS._arrays
    cols = [TURNS._pl, TURNS._pka, TURNS._pkb, TURNS._ppsi, TURNS._pxy[:, 0], TURNS._pxy[:, 1]]
    assert T.pieces.shape == (TURNS._pl.size, 6) and T.pieces.flags.c_contiguous
    for i, c in enumerate(cols):
        assert np.array_equal(T.pieces[:, i], c)
