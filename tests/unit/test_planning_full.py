"""plan(plant="full"): references consistent with the full NPS AUV II (MSS npsauv.m), checked with the
plant's own right-hand side; the trim against an independent root solve; currents; limits; CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.optimize import root

from auvtrack.errors import ConfigError, PlanningError
from auvtrack.models.kinematics import J1, J2_inverse_apply
from auvtrack.models.npsauv import npsauv_params, npsauv_rhs
from auvtrack.planning import (
    FULL_RESIDUAL_EQUATIONS,
    ConstantSpeed,
    Helix,
    Sinusoid,
    StraightLine,
    builtin_scenario,
    plan,
)
from auvtrack.presentation.cli import main
from auvtrack.vehicles import load_environment, load_vehicle

PAPER_HELIX = Helix(radius_m=70.0, angular_rate_rad_s=0.02, z_rate_m_s=0.3)


@pytest.fixture(scope="module")
def helix_ref():
    return plan(PAPER_HELIX, mode="consistent", plant="full", duration=300.0, dt=0.05)


def test_full_residuals_with_the_plants_own_rhs(helix_ref):
    ref = helix_ref
    P = npsauv_params(load_vehicle("nps-auv-ii-mss"), load_environment("mss"))
    idx = np.linspace(0, ref.t.size - 1, 97).astype(int)
    worst = 0.0
    for i in idx:
        f = npsauv_rhs(ref.t[i], ref.plant_state[i], ref.plant_inputs[i], P)
        worst = max(worst, float(np.max(np.abs(f - ref.plant_state_dot[i]))))
    assert worst <= 1e-8
    assert set(ref.report.residuals) == set(FULL_RESIDUAL_EQUATIONS)
    assert max(ref.report.residuals.values()) <= 1e-8
    # the plant's state is the 12-state reference plus actuators; the reference is on the curve
    np.testing.assert_array_equal(ref.plant_state[:, :12], ref.state)
    np.testing.assert_allclose(ref.state[:, 6:9], PAPER_HELIX.derivatives(ref.t)[0], atol=1e-12)
    assert ref.plant == ref.report.plant == "full"


def _independent_trim(U: float, zdot: float, omega: float):
    """Trim by a root solve on npsauv_rhs in other unknowns: (u, v, w, phi, theta, d_r, d_s, n) at psi = 0
    with |nu1| = U and the NED climb rate zdot as extra equations."""
    P = npsauv_params(load_vehicle("nps-auv-ii-mss"), load_environment("mss"))

    def state(z):
        u, v, w, phi, theta, dr, ds, nk = z
        x = np.zeros(17)
        x[0:3] = u, v, w
        x[3:6] = J2_inverse_apply(phi, theta, 0.0, 0.0, omega)
        x[9:11] = phi, theta
        x[12:17] = dr, ds, -ds, -ds, 1000.0 * nk
        return x

    def f(z):
        x = state(z)
        xd = npsauv_rhs(0.0, x, x[12:17], P)
        vel = J1(x[9:12]) @ x[0:3]
        return np.concatenate([xd[:6], [np.linalg.norm(x[:3]) - U, vel[2] - zdot]])

    sol = root(f, np.array([U, 0, 0, 0, 0, 0, 0, 1.0]), method="lm", options={"xtol": 1e-15, "ftol": 1e-15})
    assert np.max(np.abs(f(sol.x))) < 1e-10
    return state(sol.x)


def test_helix_trim_equals_an_independent_trim(helix_ref):
    U = math.hypot(70.0 * 0.02, 0.3)
    x = _independent_trim(U, 0.3, 0.02)
    got = helix_ref.plant_state[0]
    np.testing.assert_allclose(got[:6], x[:6], atol=1e-9)
    np.testing.assert_allclose(got[9:11], x[9:11], atol=1e-9)
    np.testing.assert_allclose(got[12:16], x[12:16], atol=1e-9)
    assert got[16] == pytest.approx(x[16], rel=1e-9)
    # within the real envelope: 1500 rpm shaft, 20 deg fins
    assert 0 < got[16] < 1500 and np.all(np.abs(got[12:16]) < math.radians(20))
    assert helix_ref.report.actuators["shaft_limit_rpm"] == 1500.0


def test_line_in_a_current_is_a_crabbing_trim():
    env = load_environment("mss", current_ned_m_s=[0.0, 0.2, 0.0])
    ref = plan(
        StraightLine(direction=(1.0, 0.0, 0.05)),
        timing=ConstantSpeed(speed_m_s=1.5),
        mode="consistent",
        plant="full",
        duration=60.0,
        dt=0.1,
        environment=env,
    )
    assert max(ref.report.residuals.values()) <= 1e-8
    P = npsauv_params(load_vehicle("nps-auv-ii-mss"), env)
    for i in (0, 300, 600):
        f = npsauv_rhs(ref.t[i], ref.plant_state[i], ref.plant_inputs[i], P)
        assert np.max(np.abs(f - ref.plant_state_dot[i])) <= 1e-8
    # the heading turns into the current (crab) and the water-relative sway is small
    assert ref.state[0, 11] < -0.05


def test_non_trim_curve_is_refused_with_the_reason():
    with pytest.raises(PlanningError, match="non-minimum phase"):
        plan(
            Sinusoid(axial_speed_m_s=1.5, amplitude_m=5.0, period_s=40.0),
            mode="consistent",
            plant="full",
            duration=10.0,
            dt=0.1,
        )


def test_shaft_limit_is_named_with_its_time():
    with pytest.raises(PlanningError, match=r"shaft speed .* rpm at t = 0 s exceeds the shaft limit 1500 rpm"):
        plan(Helix(radius_m=70.0, angular_rate_rad_s=0.03), mode="consistent", plant="full", duration=10.0, dt=0.1)


def test_bad_combinations():
    with pytest.raises(ConfigError, match="mode='consistent'"):
        plan(PAPER_HELIX, mode="paper", plant="full", duration=10.0, dt=0.1)
    with pytest.raises(ConfigError, match="plant"):
        plan(PAPER_HELIX, mode="consistent", plant="remus", duration=10.0, dt=0.1)
    with pytest.raises(ConfigError, match="full"):
        plan(
            PAPER_HELIX,
            mode="consistent",
            plant="full",
            duration=10.0,
            dt=0.1,
            vehicle=load_vehicle("nps-auv-ii-paper"),
        )


def test_cli_plan_full_json(tmp_path, capsys):
    out = tmp_path / "ref.csv"
    with pytest.raises(SystemExit) as exc:
        main(["plan", "--builtin", "paper-helix", "--plant", "full", "--mode", "consistent", "--out", str(out),
              "--duration", "20", "--dt", "0.5", "--json"])  # fmt: skip
    captured = capsys.readouterr()
    assert exc.value.code == 0, captured.err
    payload = json.loads(captured.out)
    res = payload["report"]["residuals"]
    assert set(res) == {f"({k})" for k in FULL_RESIDUAL_EQUATIONS}
    assert max(res.values()) <= 1e-8
    assert payload["report"]["plant"] == "full"
    header = out.read_text().splitlines()[0].split(",")
    assert header[-1] == "n_cmd_rpm"


def test_scenario_plant_full_uses_the_mss_vehicle():
    ref = builtin_scenario("paper-helix").plan(mode="consistent", plant="full", duration=10.0)
    assert ref.plant == "full" and ref.plant_inputs.shape == (ref.t.size, 5)
