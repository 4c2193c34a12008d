"""Controller ``nmpc`` (issue #14 item 3): prediction models against the numpy models, exact RK4
derivatives, actuator constraints and a short closed loop on the full NPS AUV II."""

from __future__ import annotations

import math
import subprocess
import sys
from dataclasses import replace
from importlib import resources

import numpy as np
import pytest

from auvtrack.errors import ConfigError

ca = pytest.importorskip("casadi", reason="controller 'nmpc' needs CasADi (pip install 'auvtrack[nmpc]')")

from auvtrack.analysis.nmpc_run import nmpc_controller, run_section_iv_nmpc
from auvtrack.analysis.reproduction import SECTION_IV_INITIAL_ERROR
from auvtrack.control import ParameterError, perturb_vehicle
from auvtrack.control.nmpc import NmpcMemory, load_nmpc_settings
from auvtrack.control.nmpc_model import npsauv_rhs_symbolic, paper_rhs_symbolic
from auvtrack.models.npsauv import npsauv_rhs
from auvtrack.models.npsauv_params import npsauv_params
from auvtrack.models.paper import paper_params, paper_rhs
from auvtrack.vehicles import load_environment, load_vehicle
from auvtrack.vehicles.coefficients import HYDRODYNAMIC_NAMES


def _random_state(rng: np.random.Generator) -> np.ndarray:
    return np.r_[
        rng.uniform(0.5, 2.0),
        rng.uniform(-0.2, 0.2, 2),
        rng.uniform(-0.1, 0.1, 3),
        rng.uniform(-50, 50, 3),
        rng.uniform(-0.5, 0.5, 3),
    ]


def _rel_err(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / (1.0 + np.abs(b))))


def test_casadi_model_6_matches_numpy_model_6_at_random_states() -> None:
    """The NMPC's symbolic (6) equals models.paper.paper_rhs (controller's perturbed parameters, with a current)."""
    veh = perturb_vehicle(load_vehicle("nps-auv-ii-paper"), ParameterError())
    env = load_environment("paper")
    params = paper_params(veh, env)._replace(Vc_x=0.1, Vc_y=-0.2, Vc_z=0.05)  # exercise the current terms too
    P = params._asdict()
    x, tau = ca.SX.sym("x", 12), ca.SX.sym("tau", 4)
    f = ca.Function("f", [x, tau], [paper_rhs_symbolic(ca, x, tau, P)])
    rng = np.random.default_rng(14)
    for _ in range(200):
        xs = _random_state(rng)
        ts = np.r_[rng.uniform(-300, 300), rng.uniform(-0.5, 0.5, 3)]
        assert _rel_err(f(xs, ts).full().ravel(), paper_rhs(0.0, xs, ts, params)) < 1e-10


def test_casadi_full_model_matches_npsauv_at_random_states() -> None:
    """The NMPC's symbolic npsauv.m equals models.npsauv.npsauv_rhs (perturbed coefficients, with a current)."""
    veh = perturb_vehicle(load_vehicle("nps-auv-ii-mss"), ParameterError(coefficients=HYDRODYNAMIC_NAMES))
    params = npsauv_params(veh, load_environment("mss"))._replace(Vc_x=0.1, Vc_y=-0.2, Vc_z=0.05)
    P = params._asdict()
    x, ui = ca.SX.sym("x", 17), ca.SX.sym("ui", 5)
    f = ca.Function("f", [x, ui], [npsauv_rhs_symbolic(ca, x, ui, P)])
    rng = np.random.default_rng(13)
    for _ in range(200):
        xs = np.r_[_random_state(rng), rng.uniform(-0.3, 0.3, 4), rng.uniform(200, 1500)]
        us = np.r_[rng.uniform(-0.3, 0.3, 4), rng.uniform(0, 1500)]
        assert _rel_err(f(xs, us).full().ravel(), npsauv_rhs(0.0, xs, us, params)) < 1e-10


def test_paper_prediction_model_propeller_balances_hull_drag() -> None:
    """npsauv.m propeller in the model-(6) prediction: at n = u / k the thrust cancels r2 X_uu u^2,
    so a straight, level run at constant u stays at constant u (u_dot = 0 from (6a))."""
    ctrl = nmpc_controller(prediction_model="paper", jit=False)
    u = 1.3
    x = np.zeros(15)
    x[0] = u
    x[14] = u / ctrl.model.advance_coefficient / (ctrl.n_max_rpm * 2 * math.pi / 60)
    xdot = ctrl.rhs(x, ctrl.model.inputs_from_state(x), np.zeros(6)).full().ravel()
    assert abs(xdot[0]) < 1e-12 * u
    assert np.all(np.abs(xdot[12:]) < 1e-12)  # servos at rest


@pytest.mark.parametrize("model", ["full", "paper"])
def test_rk4_sensitivities_equal_casadi_jacobian(model: str) -> None:
    """The condensed QP's A_j, B_j (chain rule through the RK4 stages) equal CasADi's AD of the RK4 map."""
    ctrl = nmpc_controller(prediction_model=model, jit=False)
    rng = np.random.default_rng(7)
    n = ctrl.n_x
    for fmap, T, cnt in ctrl._lin:
        X = np.array(
            [
                np.r_[_random_state(rng), rng.uniform(-0.2, 0.2, n - 13), rng.uniform(0.5, 0.9)]
                if model == "paper"
                else np.r_[_random_state(rng), rng.uniform(-0.2, 0.2, 4), rng.uniform(600, 1400)]
                for _ in range(cnt)
            ]
        )
        U = np.column_stack([rng.uniform(0.4, 0.9, cnt), rng.uniform(-0.3, 0.3, (cnt, 2))])
        d = rng.uniform(-0.01, 0.01, 6)
        xT, A, B = ctrl._rk4_sensitivities(fmap, X, U, d, T)
        xs, us = ca.SX.sym("x", n), ca.SX.sym("u", 3)
        FT = ctrl._F[T](xs, us, d)
        J = ca.Function("J", [xs, us], [FT, ca.jacobian(FT, xs), ca.jacobian(FT, us)])
        for j in range(cnt):
            Fr, Ar, Br = (a.full() for a in J(X[j], U[j]))
            assert _rel_err(xT[j], Fr.ravel()) < 1e-12
            assert np.max(np.abs(A[j] - Ar)) < 1e-10 * max(1.0, np.max(np.abs(Ar)))
            assert np.max(np.abs(B[j] - Br)) < 1e-10 * max(1.0, np.max(np.abs(Br)))


@pytest.fixture(scope="module")
def short_run() -> tuple[dict, dict]:
    """25 s of Sec. IV on the full NPS AUV II (full-model NMPC, +10 % coefficient errors)."""
    return run_section_iv_nmpc(duration=25.0, jit=False)


def test_commands_never_leave_the_actuator_limits(short_run: tuple[dict, dict]) -> None:
    _, s = short_run
    assert s["status"] == "ok", s["message"]
    assert s["max_abs_shaft_cmd_rpm"] <= 1500.0 + 1e-9
    assert s["max_abs_fin_cmd_deg"] <= 20.0 + 1e-9
    assert s["max_fin_cmd_rate_deg_s"] <= 30.0 + 1e-9


def test_short_closed_loop_reduces_the_initial_position_error_tenfold(short_run: tuple[dict, dict]) -> None:
    """Sec. IV initial position error |(0.3, 0.3, 0.2)| = 0.469 m; after 25 s it is below a tenth of it."""
    ts, s = short_run
    e0 = float(np.linalg.norm(SECTION_IV_INITIAL_ERROR[6:9]))
    e = np.hypot(np.hypot(ts["x"] - ts["x_ref"], ts["y"] - ts["y_ref"]), ts["z"] - ts["z_ref"])
    assert e[0] == pytest.approx(e0, rel=1e-12)
    assert s["final_position_error_m"] < e0 / 10
    assert s["time_per_step_s"]["steps"] == 250


def test_settings_reject_unknown_keys_and_solvers(tmp_path) -> None:
    path = tmp_path / "nmpc.toml"
    text = resources.files("auvtrack.control.data").joinpath("nmpc.toml").read_text()
    path.write_text(text.replace('qp_solver = "daqp"', 'qp_solver = "magic"'))
    with pytest.raises(ConfigError, match="qp_solver"):
        load_nmpc_settings(path)
    path.write_text(text + "\n[extra]\nkey = 1\n")
    with pytest.raises(ConfigError, match="extra"):
        load_nmpc_settings(path)


def test_auvtrack_works_without_casadi() -> None:
    """With CasADi unavailable, auvtrack and the other controllers import and run; nmpc says how to install it."""
    code = """
import sys
sys.modules["casadi"] = None          # import casadi -> ImportError
import auvtrack, auvtrack.control, auvtrack.control.nmpc, auvtrack.analysis.nmpc_run, auvtrack.simulation.sampled
from auvtrack.control import BacksteppingController
from auvtrack.analysis.nmpc_run import nmpc_controller
from auvtrack.errors import ConfigError
try:
    nmpc_controller(jit=False)
except ConfigError as exc:
    assert "pip install" in str(exc), exc
    print("ok")
"""
    out = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith("ok")


@pytest.mark.slow
def test_section_iv_300_s_on_the_full_plant_meets_the_issue_target() -> None:
    """Issue #14 target: nmpc tracks the Sec. IV helix on the full NPS AUV II (1500 rpm, 20 deg fins with
    0.1 s servos, +10 % coefficient errors, Sec. IV initial errors) to a final position error <= 0.02 m.
    About 40 s on a quiet 2-core machine with the compiled Jacobian (3.5 min at load 13)."""
    import shutil

    _, s = run_section_iv_nmpc(duration=300.0, jit=shutil.which("gcc") is not None)
    assert s["status"] == "ok", s["message"]
    assert s["final_position_error_m"] <= 0.02
    assert s["max_abs_shaft_cmd_rpm"] <= 1500.0 + 1e-9
    assert s["max_abs_fin_cmd_deg"] <= 20.0 + 1e-9
    assert s["qp_failures"] == 0


def test_warm_start_shift_moves_the_fine_nodes_by_one_period() -> None:
    """On the fine grid (one control period per interval) the shifted guess is the old solution one
    node later; the last node is interpolated on the first coarse interval."""
    ctrl = nmpc_controller(prediction_model="paper", jit=False)
    rng = np.random.default_rng(3)
    X = rng.normal(size=(ctrl.N + 1, ctrl.n_x))
    U = rng.normal(size=(ctrl.N, 3))
    Xs, Us = ctrl._shift(X, U, np.zeros(6))
    f = ctrl.settings.fine_steps
    np.testing.assert_array_equal(Xs[:f], X[1 : f + 1])
    np.testing.assert_array_equal(Us[:f], U[1 : f + 1])
    w = 1.0 / ctrl.settings.coarse_step_periods  # 0.1 s into the first 1 s interval
    np.testing.assert_allclose(Xs[f], (1 - w) * X[f] + w * X[f + 1], rtol=1e-13, atol=1e-13)


def test_disturbance_estimate_converges_to_a_constant_acceleration_offset() -> None:
    """Offset-free MPC: if the plant is the prediction model plus a constant acceleration d*, the
    estimate d_k converges to d* geometrically (gain h / tau_d per step)."""
    ctrl = nmpc_controller(prediction_model="paper", jit=False)
    d_true = np.array([0.01, -0.005, 0.002, 0.001, -0.002, 0.003])
    x = np.zeros(15)
    x[0] = 1.4
    x[13] = 0.05
    x[14] = 0.75
    u = ctrl.model.inputs_from_state(x)
    mem = NmpcMemory(
        X=np.zeros((ctrl.N + 1, 15)), U=np.zeros((ctrl.N, 3)), u_prev=u, x_prev=np.full(15, np.nan), d=np.zeros(6)
    )
    steps = 100
    for _ in range(steps):
        x_next = ctrl.predict(x, u, d_true)
        mem = replace(mem, x_prev=x)
        mem = replace(mem, d=ctrl.update_disturbance(x_next, mem))
        x = x_next
    # the error shrinks by (1 - gain) per step up to the coupling through the 0.1 s RK4 step
    assert np.max(np.abs(mem.d - d_true)) < 5 * (1 - ctrl.gain_d) ** steps * np.max(np.abs(d_true)) + 1e-9
