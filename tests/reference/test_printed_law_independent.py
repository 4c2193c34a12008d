"""The package's ``printed`` backstepping law against an independent derivation.

``_independent_printed_law.py`` implements (13)-(15), (18)-(23), (28), (32)-(35), (45),
(47), (48) from the paper (docs/errata.md section 2 typo fixes) with alpha-dots by forward-mode dual
numbers; the package uses complex step.  See ``docs/printed-law-independent-check.md``.

Tolerance: relative 1e-8 on every command entry and on V3 (measured: ~1e-15).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
import _independent_printed_law as L

from auvtrack.control import BacksteppingController, ParameterError, perturb_vehicle
from auvtrack.models.paper import paper_params, paper_rhs
from auvtrack.planning import builtin_scenario
from auvtrack.vehicles import load_environment, load_vehicle

RTOL = 1e-8
# 1-sigma of the random state errors (u v w p q r x y z phi theta psi), around the paper's
# initial error magnitudes (Sec. IV) and somewhat beyond
SIGMA = np.array([0.1, 0.01, 0.005, 0.01, 0.01, 0.01, 0.3, 0.3, 0.2, 0.035, 0.035, 0.035])


@pytest.fixture(scope="module")
def plant():
    veh, env = load_vehicle("nps-auv-ii-paper"), load_environment("paper")
    return veh, env, paper_params(veh, env)


@pytest.fixture(scope="module")
def helix_ref():
    return builtin_scenario("paper-helix").plan(duration=100.0, dt=0.5)  # paper vehicle, rho = 1000


def straight_ref(u0=1.43, psi0=0.4, z0=10.0):
    """Straight level trim: u = u0, heading psi0, all else zero; exactly time invariant."""
    ref = np.zeros(12)
    ref[0], ref[8], ref[11] = u0, z0, psi0
    rd = np.zeros(12)
    rd[6], rd[7] = u0 * math.cos(psi0), u0 * math.sin(psi0)
    return ref, rd


def _samples(helix_ref, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        if i % 2 == 0:
            r, rd, _ = helix_ref.at(float(rng.uniform(0.0, 100.0)))
        else:
            r, rd = straight_ref(psi0=float(rng.uniform(-np.pi, np.pi)))
        out.append((r + rng.normal(size=12) * SIGMA, r, rd))
    return out


def _assert_close(a, b, what):
    a, b = np.asarray(a, float), np.asarray(b, float)
    err = np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300))
    assert err < RTOL, f"{what}: max relative difference {err:.3e}"
    return err


# ------------------------------------------------------------------ self-checks of the reference
def test_model6_matches_package_model(plant):
    _, _, P = plant
    rng = np.random.default_rng(1)
    for _ in range(10):
        x = rng.normal(size=12) * 0.3 + np.r_[1.4, np.zeros(11)]
        tau = rng.normal(size=4) * [200.0, 0.2, 0.2, 0.2]
        np.testing.assert_allclose(
            L.model6_rhs(tuple(x), tuple(tau), P), paper_rhs(0.0, x, tau, P), rtol=1e-12, atol=1e-14
        )


def test_J2_inverse():
    for phi, th in [(0.1, -0.2), (-0.7, 0.9), (2.0, 0.3)]:
        J2 = np.array(L._J2(phi, th), float)
        np.testing.assert_allclose(np.array(L._J2inv(phi, th), float) @ J2, np.eye(3), atol=1e-14)


def test_alpha_dots_against_central_differences_along_the_flow(plant, helix_ref):
    """Dual-number alpha-dots = d/dt alpha(x(t), ref(t)) along model (6) with the law applied."""
    _, _, P = plant
    h = 1e-5
    for x, r, rd in _samples(helix_ref, 6, seed=7):
        tau, _, parts = L.printed_law(x, r, rd, P, L.PAPER_GAINS, return_parts=True)
        xd = np.array(L.model6_rhs(tuple(x), tuple(tau), P))
        assert abs(xd[0] - parts["tau_u"]) < 1e-12 * max(1.0, abs(parts["tau_u"]))  # u_dot = tau_u after (13)
        ap = L.printed_law(x + h * xd, r + h * rd, rd, P, L.PAPER_GAINS, return_parts=True)[2]
        am = L.printed_law(x - h * xd, r - h * rd, rd, P, L.PAPER_GAINS, return_parts=True)[2]
        for name in ("alpha_u", "alpha_q", "alpha_r"):
            fd = (ap[name] - am[name]) / (2 * h)
            assert abs(fd - parts[name + "_dot"]) < 1e-6 * max(1e-3, abs(fd)), name


# ------------------------------------------------------------------ the package against the reference
@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_package_printed_law_agrees(plant, helix_ref, backend):
    veh, env, P = plant
    ctrl = BacksteppingController(vehicle=veh, environment=env, variant="printed")
    worst = 0.0
    for x, r, rd in _samples(helix_ref, 40, seed=2024):
        tau_ref, V_ref = L.printed_law(x, r, rd, P, L.PAPER_GAINS)
        tau_pkg, V_pkg = ctrl.control(0.0, x, r, rd, backend=backend)
        worst = max(
            worst, _assert_close(tau_pkg, tau_ref, f"tau ({backend})"), _assert_close(V_pkg, V_ref, f"V3 ({backend})")
        )
    assert worst < RTOL


def test_package_printed_law_agrees_with_perturbed_controller_parameters(plant, helix_ref):
    """Controller's own parameters (+10 % and random-sign 10 %) enter the law and its alpha-dots."""
    veh, env, _ = plant
    for err in (ParameterError(), ParameterError(signs="random", seed=3)):
        cveh = perturb_vehicle(veh, err)
        Pc = paper_params(cveh, env)
        ctrl = BacksteppingController(vehicle=cveh, environment=env, variant="printed")
        for x, r, rd in _samples(helix_ref, 10, seed=11):
            tau_ref, V_ref = L.printed_law(x, r, rd, Pc, L.PAPER_GAINS)
            for backend in ("numpy", "numba"):
                tau_pkg, V_pkg = ctrl.control(0.0, x, r, rd, backend=backend)
                _assert_close(tau_pkg, tau_ref, f"tau ({backend}, {err.signs})")
                _assert_close(V_pkg, V_ref, f"V3 ({backend}, {err.signs})")


# ------------------------------------------------------------------ independent stability check
def closed_loop_jacobian(P, ref, rd, mods=None, h=1e-6):
    A = np.zeros((12, 12))
    for j in range(12):
        e = np.zeros(12)
        e[j] = h
        A[:, j] = (
            L.closed_loop_rhs(ref + e, ref, rd, P, P, L.PAPER_GAINS, mods=mods)
            - L.closed_loop_rhs(ref - e, ref, rd, P, P, L.PAPER_GAINS, mods=mods)
        ) / (2 * h)
    return A


def lateral_determinant(P, u, gains=L.PAPER_GAINS):
    """det of the linearised (y, psi, z_v, z_r) block at straight level trim (doc, Sec. 4):
    -(k + k1) (1 + c_r c_zr1) a_v delta_v u^3, a_v = (r3 Yr - m)/(m - r3 Yvdot), delta_v = r2 Yv/(m - r3 Yvdot)."""
    m = P.m
    a_v = (P.r3_Yr - m) / (m - P.r3_Yvdot)
    d_v = P.r2_Yv / (m - P.r3_Yvdot)
    k, k1, c_zr1, c_r = gains[0], gains[1], gains[8], gains[12]
    return -(k + k1) * (1.0 + c_r * c_zr1) * a_v * d_v * u**3


def test_printed_law_linearisation_has_an_unstable_lateral_mode(plant):
    _, _, P = plant
    ref, rd = straight_ref(u0=1.43, psi0=0.0)
    assert np.max(np.abs(L.closed_loop_rhs(ref, ref, rd, P, P, L.PAPER_GAINS) - rd)) < 1e-12  # exact trim
    A = closed_loop_jacobian(P, ref, rd)
    ev, V = np.linalg.eig(A)
    i = int(np.argmax(ev.real))
    assert abs(ev[i].imag) < 1e-9 and ev[i].real == pytest.approx(0.44895, abs=1e-4)
    assert np.sum(ev.real > 0) == 1
    # the mode lives in the lateral states (v, r, y, psi): no weight on u, w, q, x, z, theta, p, phi
    vec = np.abs(V[:, i]) / np.max(np.abs(V[:, i]))
    assert np.all(vec[[0, 2, 3, 4, 6, 8, 9, 10]] < 1e-6)
    # reduced lateral block (y, psi, v, r): its determinant is negative for all positive gains
    idx = [7, 11, 1, 5]
    lat = np.linalg.eigvals(A[np.ix_(idx, idx)])
    np.testing.assert_allclose(np.sort(lat.real)[-1], ev[i].real, rtol=1e-6)
    assert lateral_determinant(P, 1.43) < 0.0
    np.testing.assert_allclose(np.prod(lat).real, lateral_determinant(P, 1.43), rtol=1e-6)


def test_reversing_the_zv_cross_term_of_48_stabilises(plant):
    _, _, P = plant
    ref, rd = straight_ref(u0=1.43, psi0=0.0)
    for mods in (dict(zv_cross_sign=-1.0), dict(alpha_v_scale=-1.0)):
        assert np.max(np.linalg.eigvals(closed_loop_jacobian(P, ref, rd, mods)).real) < -0.18
    # flipping alpha_r2 (33) alone does not
    assert np.max(np.linalg.eigvals(closed_loop_jacobian(P, ref, rd, dict(alpha_r2_sign=-1.0))).real) > 0.4
