"""plan(..., plant="full") for the REMUS 100 (family fossen-matrix, MSS remus100.m; issue #12 item 4, contract 2).

The residuals are recomputed here with the plant's checked public entry point
(``models.remus100.remus100_dynamics``, numpy path) on the planned states and inputs, and the trim is
cross-checked by integrating the plant open loop (scipy DOP853) under the planned constant inputs:
it stays on the planned trajectory.  Limits (20 deg, 1525 rpm), currents and the refusals.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auvtrack.errors import PlanningError
from auvtrack.models.remus100 import remus100_dynamics, remus100_params
from auvtrack.planning import ConstantSpeed, Helix, Sinusoid, StraightLine, load_scenario, plan
from auvtrack.planning._full import FULL_RESIDUAL_EQUATIONS_BY_FAMILY
from auvtrack.vehicles import load_any_vehicle, load_environment

ROOT = Path(__file__).resolve().parents[2]
REMUS_HELIX = Helix(radius_m=20.0, angular_rate_rad_s=0.07483, z_rate_m_s=0.1, center_m=(0.0, 0.0, 5.0))
KEYS = FULL_RESIDUAL_EQUATIONS_BY_FAMILY["fossen-matrix"]


@pytest.fixture(scope="module")
def remus():
    return load_any_vehicle("remus100-mss")


@pytest.fixture(scope="module")
def helix_ref(remus):
    return plan(REMUS_HELIX, mode="consistent", plant="full", duration=60.0, dt=0.1, vehicle=remus)


def _independent_residual(ref, P, current=(0.0, 0.0, 0.0)):
    """max |x_dot_planned - remus100(x, ui)| over every 10th sample, per state column."""
    Vc, betaVc, w_c = math.hypot(current[0], current[1]), math.atan2(current[1], current[0]), current[2]
    worst = np.zeros(12)
    for i in range(0, ref.t.size, 10):
        xdot, _ = remus100_dynamics(ref.plant_state[i], ref.plant_inputs[i], P, Vc, betaVc, w_c)
        worst = np.maximum(worst, np.abs(xdot - ref.plant_state_dot[i]))
    return worst


def test_helix_residuals_recomputed_with_the_plant(helix_ref, remus):
    ref = helix_ref
    assert (
        ref.plant == "full" and ref.plant_state.shape == (ref.t.size, 12) and ref.plant_inputs.shape == (ref.t.size, 3)
    )
    assert tuple(ref.report.residuals) == KEYS
    assert max(ref.report.residuals.values()) <= 1e-8
    worst = _independent_residual(ref, remus100_params(remus))
    assert worst.max() <= 1e-8
    # the report's per-equation figures are those of the same equations (up to round-off)
    assert ref.report.residuals["N"] == pytest.approx(worst[5], abs=1e-12)
    # the curve is the reference's: position and state_dot columns 6:9 are the curve's
    np.testing.assert_allclose(ref.state[:, 6:9], ref.plant_state[:, 6:9], rtol=0, atol=0)


def test_helix_trim_stays_on_the_trim_open_loop(helix_ref, remus):
    ref = helix_ref
    P = remus100_params(remus)
    ui = ref.plant_inputs[0]
    assert np.all(ref.plant_inputs == ui)  # a trim: constant inputs
    sol = solve_ivp(
        lambda _t, x: remus100_dynamics(x, ui, P)[0],
        (0.0, ref.t[-1]),
        ref.plant_state[0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=True,
    )
    X = sol.sol(ref.t).T
    assert np.max(np.linalg.norm(X[:, 6:9] - ref.plant_state[:, 6:9], axis=1)) <= 1e-6  # m over 60 s
    assert np.max(np.abs(X[:, 0:6] - ref.plant_state[:, 0:6])) <= 1e-6
    assert np.max(np.abs(X[:, 9:12] - ref.plant_state[:, 9:12])) <= 1e-6


def test_helix_trim_is_a_plausible_remus_turn(helix_ref, remus):
    ref = helix_ref
    x0, ui = ref.plant_state[0], ref.plant_inputs[0]
    assert np.linalg.norm(x0[0:3]) == pytest.approx(1.5, abs=1e-3)  # the curve's speed
    assert x0[5] == pytest.approx(0.07483 * math.cos(x0[9]) * math.cos(x0[10]), rel=1e-9)  # psi_dot = omega
    assert 0.0 < ui[2] < remus.max_rpm  # forward propeller branch, inside 1525 rpm
    assert abs(ui[0]) < remus.max_fin_rad and abs(ui[1]) < remus.max_fin_rad
    a = ref.report.actuators
    assert a["shaft_limit_rpm"] == remus.max_rpm == 1525.0
    assert a["max_abs_shaft_rpm"] == pytest.approx(ui[2])
    # feedforward: T = (1 - t) X_prop; the fins are the commands; no bow planes
    np.testing.assert_array_equal(ref.feedforward[:, 1:3], ref.plant_inputs[:, 0:2])
    assert np.all(ref.feedforward[:, 3] == 0.0)


def test_line_in_a_cross_current_is_a_crabbing_trim(remus):
    cur = np.array([0.0, 0.2, 0.0])
    ref = plan(
        StraightLine(start_m=(0.0, 0.0, 5.0), direction=(1.0, 0.0, 0.0)),
        timing=ConstantSpeed(speed_m_s=1.5),
        mode="consistent",
        plant="full",
        duration=20.0,
        dt=0.1,
        vehicle=remus,
        environment=load_environment("mss", current_ned_m_s=cur),
    )
    assert max(ref.report.residuals.values()) <= 1e-8
    assert _independent_residual(ref, remus100_params(remus), cur).max() <= 1e-8
    assert ref.plant_state[0, 11] < -0.05  # heads into the current (from the east: turns west of north)
    # through the water it moves along its body axis more nearly than over ground
    nu_r_v = ref.plant_state[0, 1] - 0.2 * math.sin(math.pi / 2 - ref.plant_state[0, 11])
    assert abs(nu_r_v) < abs(ref.plant_state[0, 1])


def test_limits_and_refusals(remus):
    with pytest.raises(PlanningError, match=r"delta_r command = .* deg at t = 0 s exceeds the fin limit 20 deg"):
        plan(Helix(radius_m=8.0, angular_rate_rad_s=1.5 / 8.0), mode="consistent", plant="full", duration=5.0,
             dt=0.1, vehicle=remus)  # fmt: skip
    with pytest.raises(PlanningError, match=r"shaft speed .* rpm at t = 0 s exceeds the shaft limit 1525 rpm"):
        plan(Helix(radius_m=100.0, angular_rate_rad_s=0.03), mode="consistent", plant="full", duration=5.0,
             dt=0.1, vehicle=remus)  # fmt: skip
    with pytest.raises(PlanningError, match="non-minimum phase"):
        plan(Sinusoid(axial_speed_m_s=1.5, amplitude_m=5.0, period_s=40.0), mode="consistent", plant="full",
             duration=10.0, dt=0.1, vehicle=remus)  # fmt: skip
    with pytest.raises(PlanningError, match="helix in a horizontal current"):
        plan(REMUS_HELIX, mode="consistent", plant="full", duration=5.0, dt=0.1, vehicle=remus,
             environment=load_environment("mss", current_ned_m_s=[0.1, 0.0, 0.0]))  # fmt: skip


def test_scenario_plans_for_its_scenario_vehicle():
    sc = load_scenario(ROOT / "examples" / "remus-helix.toml")
    ref = sc.plan(plant="full", mode="consistent", duration=10.0, dt=0.1)
    assert ref.plant_state.shape[1] == 12 and tuple(ref.report.residuals) == KEYS


def test_contract_2_cli_prints_the_remus_residuals(tmp_path, remus, auvtrack_run):
    out = tmp_path / "ref.csv"
    r = auvtrack_run("plan", "examples/remus-helix.toml", "--vehicle", "remus100-mss", "--plant", "full", "--mode",
             "consistent", "--out", str(out), "--json", "--duration", "30", "--dt", "0.1")  # fmt: skip
    assert r.returncode == 0, r.stderr
    payload = json.loads(r.stdout)
    assert payload["plant_vehicle"] == "remus100-mss" and payload["report"]["plant"] == "full"
    res = payload["report"]["residuals"]
    assert set(res) == {f"({k})" for k in KEYS}
    assert max(res.values()) <= 1e-8
    header = out.read_text().splitlines()[0].split(",")
    assert header[-3:] == ["delta_r_cmd", "delta_s_cmd", "n_cmd_rpm"]
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    # the CSV's state and commands satisfy remus100.m (recomputed from the file, 17 significant digits)
    P = remus100_params(remus)
    order = ["u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"]
    cols = [header.index(c) for c in order]
    for row in table[::50]:
        xdot, _ = remus100_dynamics(row[cols], row[-3:], P)
        assert np.max(np.abs(xdot[:6])) <= 1e-8  # nu_dot = 0 on the trim
