"""The NMPC's current model (issue #14): the prediction with an estimated NED current is model (6) in that
current, and the observer (control/nmpc_current.py) converges to a constant current in an open-loop replay."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

ca = pytest.importorskip("casadi", reason="controller 'nmpc' needs CasADi (pip install 'auvtrack[nmpc]')")

from auvtrack.analysis.path_following_nmpc import remus_nmpc_controller
from auvtrack.control.nmpc import NmpcMemory
from auvtrack.control.nmpc_current import current_transfer
from auvtrack.control.nmpc_remus import RemusDesignPrediction
from auvtrack.control.remus_allocation import remus_thrust
from auvtrack.models.paper import paper_params, paper_rhs
from auvtrack.models.remus100 import remus100_params
from auvtrack.simulation.path_following_scenario import load_path_following_scenario
from auvtrack.vehicles import load_environment, load_vehicle
from auvtrack.vehicles.fossen_matrix import load_fossen_matrix_vehicle

SCENARIO = Path(__file__).resolve().parents[2] / "examples" / "remus-alos3d.toml"


def test_prediction_with_a_current_estimate_is_model_6_in_that_current() -> None:
    """CasADi rhs with d = [d_acc, V_c] == numpy model (6) whose params carry V_c (models.paper's own
    water-relative velocity), plus d_acc: the symbolic current goes through the plant model's code."""
    dv, plant = load_vehicle("remus100-design"), load_fossen_matrix_vehicle("remus100-mss")
    de = load_environment(dv.default_environment)
    model = RemusDesignPrediction(dv, de, plant, 1000.0)
    x, u, d = ca.SX.sym("x", 12), ca.SX.sym("u", 3), ca.SX.sym("d", 9)
    f = ca.Function("f", [x, u, d], [model.rhs(ca, x, u, d)])
    P, pp = paper_params(dv, de), remus100_params(plant)
    rng = np.random.default_rng(11)
    for _ in range(20):
        xs = np.r_[rng.uniform(0.8, 2.0), rng.uniform(-0.1, 0.1, 5), rng.uniform(-50, 50, 3), rng.uniform(-0.4, 0.4, 3)]
        us = np.r_[rng.uniform(0.05, 1.0), rng.uniform(-0.3, 0.3, 2)]
        ds = np.r_[rng.normal(0.0, 0.01, 6), rng.uniform(-0.7, 0.7, 2), rng.uniform(-0.1, 0.1)]
        T = remus_thrust(us[0] * 1525.0, float(np.linalg.norm(xs[:3])), pp)
        Pc = P._replace(Vc_x=ds[6], Vc_y=ds[7], Vc_z=ds[8])
        want = paper_rhs(0.0, xs, np.array([T, us[1], us[2], 0.0]), Pc)
        want[:6] += ds[:6]
        np.testing.assert_allclose(f(xs, us, ds).full().ravel(), want, rtol=1e-10, atol=1e-12)
    # and with a zero current estimate it is the current-free model
    xs[:] = np.r_[1.5, np.zeros(11)]
    zero = np.r_[ds[:6], 0.0, 0.0, 0.0]
    T = remus_thrust(us[0] * 1525.0, 1.5, pp)
    want = paper_rhs(0.0, xs, np.array([T, us[1], us[2], 0.0]), P)
    want[:6] += ds[:6]
    np.testing.assert_allclose(f(xs, us, zero).full().ravel(), want, rtol=1e-12, atol=1e-14)


def test_the_transfer_keeps_the_modelled_acceleration_and_does_nothing_without_gain() -> None:
    rng = np.random.default_rng(5)
    S, d, c = rng.normal(size=(6, 3)), rng.normal(size=6), rng.normal(size=3)
    d1, c1 = current_transfer(S, d, c, 0.1)
    # first-order total acceleration f(x, c) + d is unchanged: S c + d == S c1 + d1
    np.testing.assert_allclose(S @ c1 + d1, S @ c + d, rtol=0, atol=1e-14)
    # the translational part of d shrinks by (1 - gain)
    np.testing.assert_allclose(d1[:3], 0.9 * d[:3], rtol=1e-12, atol=1e-15)
    d0, c0 = current_transfer(S, d, c, 0.0)
    assert np.array_equal(d0, d) and np.array_equal(c0, c)
    dz, cz = current_transfer(np.zeros((6, 3)), d, c, 0.1)  # vehicle at rest in the water: no information
    assert np.array_equal(dz, d) and np.array_equal(cz, c)


def test_observer_converges_to_a_constant_current_in_an_open_loop_replay() -> None:
    """The plant is the controller's own prediction model in a constant NED current V* (0.5 m/s at
    beta_c = 150 deg plus 0.1 m/s down, the MSS demo's start): replaying 60 s of its motion under constant commands, the
    estimate (starting at zero) converges with the stated time constant tau_c = 10 s: after 6 tau_c the
    error is below 1 % of |V*|, and the acceleration disturbance's translational part is back near zero."""
    sc = load_path_following_scenario(SCENARIO)
    ctrl = remus_nmpc_controller(sc, "remus100-design", jit=False)
    assert ctrl.n_d == 9 and ctrl.settings.current_time_constant_s == 10.0
    beta = np.radians(150.0)
    v_true = np.array([0.5 * np.cos(beta), 0.5 * np.sin(beta), 0.1])
    x = np.r_[1.5, np.zeros(11)]
    u = np.array([0.7, 0.05, 0.0])  # a slow starboard turn: the body axes turn through the current
    d_plant = np.r_[np.zeros(6), v_true]
    mem = NmpcMemory(
        X=np.zeros((ctrl.N + 1, 12)), U=np.zeros((ctrl.N, 3)), u_prev=u, x_prev=np.full(12, np.nan), d=np.zeros(9)
    )
    for _ in range(600):  # 60 s of 0.1 s steps
        x_next = ctrl.predict(x, u, d_plant)
        mem = replace(mem, x_prev=x)
        mem = replace(mem, d=ctrl.update_disturbance(x_next, mem))
        x = x_next
    assert abs(x[11]) > 1.0  # the heading turned by more than a radian: the current is not fixed in body axes
    assert np.linalg.norm(mem.d[6:] - v_true) < 0.01 * np.linalg.norm(v_true)
    assert np.max(np.abs(mem.d[:3])) < 2e-3
