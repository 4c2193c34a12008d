"""``nmpc`` on the REMUS 100 (issue #14): the prediction model against the numpy sources, and a few
control steps of the closed loop in the MSS demo's current (constraints hold, every QP succeeds)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from auvtrack.errors import ConfigError

ca = pytest.importorskip("casadi", reason="controller 'nmpc' needs CasADi (pip install 'auvtrack[nmpc]')")

from auvtrack.analysis.path_following_nmpc import remus_nmpc_controller, run_nmpc_path
from auvtrack.control.nmpc_remus import RemusDesignPrediction, remus_thrust_coefficients
from auvtrack.control.remus_allocation import remus_thrust
from auvtrack.models.paper import paper_params, paper_rhs
from auvtrack.models.remus100 import remus100_params
from auvtrack.simulation.path_following_scenario import load_path_following_scenario
from auvtrack.vehicles import load_environment, load_vehicle
from auvtrack.vehicles.fossen_matrix import load_fossen_matrix_vehicle

SCENARIO = Path(__file__).resolve().parents[2] / "examples" / "remus-alos3d.toml"


def test_thrust_coefficients_reproduce_the_remus_propeller() -> None:
    plant = load_fossen_matrix_vehicle("remus100-mss")
    pp = remus100_params(plant)
    c_nn, c_nU = remus_thrust_coefficients(plant)
    rng = np.random.default_rng(3)
    for n_rpm, U in zip(rng.uniform(1.0, 1525.0, 50), rng.uniform(0.0, 2.5, 50)):
        n = n_rpm / 60.0
        assert c_nn * n * n + c_nU * n * U == pytest.approx(remus_thrust(n_rpm, U, pp), rel=1e-12)


def test_prediction_model_is_model_6_with_the_remus_propeller() -> None:
    """CasADi rhs == numpy model (6) with tau = [remus_thrust(n, |nu|), delta_r, delta_s, 0], plus d."""
    dv, plant = load_vehicle("remus100-design"), load_fossen_matrix_vehicle("remus100-mss")
    de = load_environment(dv.default_environment)
    model = RemusDesignPrediction(dv, de, plant, 1000.0)
    x, u, d = ca.SX.sym("x", 12), ca.SX.sym("u", 3), ca.SX.sym("d", 6)
    f = ca.Function("f", [x, u, d], [model.rhs(ca, x, u, d)])
    P, pp = paper_params(dv, de), remus100_params(plant)
    rng = np.random.default_rng(7)
    for _ in range(20):
        xs = np.r_[rng.uniform(0.8, 2.0), rng.uniform(-0.1, 0.1, 5), rng.uniform(-50, 50, 3), rng.uniform(-0.4, 0.4, 3)]
        us = np.r_[rng.uniform(0.05, 1.0), rng.uniform(-0.3, 0.3, 2)]
        ds = rng.normal(0.0, 0.01, 6)
        T = remus_thrust(us[0] * 1525.0, float(np.linalg.norm(xs[:3])), pp)
        want = paper_rhs(0.0, xs, np.array([T, us[1], us[2], 0.0]), P)
        want[:6] += ds
        np.testing.assert_allclose(f(xs, us, ds).full().ravel(), want, rtol=1e-10, atol=1e-12)
    assert model.plant_commands(np.array([0.5, 0.1, -0.2])).tolist() == [0.1, -0.2, 762.5]


def test_initial_shaft_outside_the_limit_is_a_config_error() -> None:
    dv, plant = load_vehicle("remus100-design"), load_fossen_matrix_vehicle("remus100-mss")
    with pytest.raises(ConfigError, match="initial shaft"):
        RemusDesignPrediction(dv, load_environment(dv.default_environment), plant, 1600.0)


def test_a_few_control_steps_in_the_current_keep_the_limits_and_solve() -> None:
    """2 s (21 NMPC steps, t = 0, 0.1, ..., 2 s) of the MSS demo with the REMUS 100 plant: every QP succeeds, the commands
    stay within 20 deg, [0, 1525] rpm and 30 deg/s per step, and the vehicle stays near the reference."""
    sc = load_path_following_scenario(SCENARIO)
    sc = dataclasses.replace(sc, duration=2.0)
    ts, f = run_nmpc_path(sc, jit=False, compiled=False)
    assert f["status"] == "ok" and f["steps"] == 21 and f["qp_failures"] == 0
    fin = math.radians(20.0)
    assert np.max(np.abs(ts["delta_r"])) <= fin + 1e-12 and np.max(np.abs(ts["delta_s"])) <= fin + 1e-12
    assert np.min(ts["shaft_rpm"]) >= 0.0 and np.max(ts["shaft_rpm"]) <= 1525.0 + 1e-9
    assert f["max_fin_cmd_rate_deg_s"] <= 30.0 * (1.0 + 1e-9)
    assert set(f["time_per_step_s"]) >= {"median", "p99"} and f["time_per_step_s"]["median"] > 0.0
    # the start is the alos3d start (u = 1 m/s) and the reference starts at 1.5 m/s from the same point
    assert f["final_reference_error_m"] < 1.0
    assert np.all(np.isfinite(ts["y_e"])) and np.all(np.isfinite(ts["z_e"]))


def test_the_controller_does_not_see_the_current() -> None:
    sc = load_path_following_scenario(SCENARIO)
    ctrl = remus_nmpc_controller(sc, "remus100-design", jit=False)
    P = ctrl.model.params
    assert (P["Vc_x"], P["Vc_y"], P["Vc_z"]) == (0.0, 0.0, 0.0)
    assert ctrl.settings.shaft_min_fraction == 0.0 and ctrl.n_max_rpm == 1525.0
