"""Why the paper-designed controller fails on the full NPS AUV II plant (docs/controller.md section 6).

Pins the findings of ``auvtrack.analysis.full_plant``:
* the ``nonfinite`` stop of ``reproduce --plant full`` (MSS water, rho = 1025) is the propeller model's
  domain (Ct < -1): the shaft has been at -1500 rpm for 8 s and the surge speed falls below 0.632 m/s;
* before that, the fin *states* have wound up far beyond the 20 deg actuator limit (commands at 30 deg);
* removing every model difference (signs, mass, lags, controller parameters) changes nothing;
* the shaft limit alone (max net thrust 197 N at rho = 1025) makes the corrected law fail on model (6) itself;
* with fin commands at the plant's 20 deg and reverse thrust kept in the propeller domain (the
  option), it completes 300 s; it tracks when the shaft may turn >= 2000 rpm or the initial errors
  are halved, and it fails with 1800 rpm.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auvtrack.analysis.full_plant import (
    ABLATION_CASES,
    FullPlantCase,
    ablation_table,
    controller_for,
    max_net_thrust_N,
    plant_environment,
    plant_vehicle,
    run_case,
    stop_diagnosis,
)
from auvtrack.analysis.reproduction import SECTION_IV_INITIAL_ERROR, section_iv_reference
from auvtrack.models.npsauv import STATUS_PROPELLER_DOMAIN, npsauv_params
from auvtrack.simulation import Actuators, Output, simulate
from auvtrack.simulation.full import _rk4_first_status_numpy, domain_prop_floor

CASES = {c.name: c for c in ABLATION_CASES}


@pytest.fixture(scope="module")
def ref():
    return section_iv_reference("paper", duration=300.0, dt=0.01)


@pytest.fixture(scope="module")
def rows(ref):
    names = [
        "baseline (reproduce --plant full)",
        "all model differences removed",
        "fin commands at 20 deg",
        "fins 20 cmd + domain (option)",
        "option + shaft 1800 rpm",
        "option + shaft 2000 rpm",
        "option, initial errors x 0.5",
        "model (6) + shaft 1500 rpm",
        "model (6) + shaft 1e7 rpm",
        "printed: baseline",
    ]
    return {r["case"]: r for r in ablation_table([CASES[n] for n in names], ref)}


def test_unlimited_interface_is_step_for_step_simulate_full(ref):
    case = CASES["baseline (reproduce --plant full)"]
    mine = run_case(case, ref, duration=60.0)
    x0 = np.asarray(ref.state[0]) + SECTION_IV_INITIAL_ERROR
    theirs = simulate(
        x0,
        duration=60.0,
        plant="full",
        environment=plant_environment(case),
        controller=controller_for(case),
        reference=ref,
        actuators=Actuators(fin_limit_rad=math.radians(30.0)),
        output=Output(raise_on_failure=False),
    )
    assert mine.status is theirs.status and mine.status.value == "nonfinite"
    np.testing.assert_array_equal(mine.x, theirs.x)
    np.testing.assert_array_equal(mine.u_cmd, theirs.u_cmd)


def test_baseline_stops_in_the_propeller_domain_after_fin_windup(ref, rows):
    case = CASES["baseline (reproduce --plant full)"]
    d = stop_diagnosis(case, run_case(case, ref))
    assert d["model_status"] == "propeller_domain" and d["failed_stage"] in (2, 3, 4)
    assert 57.5 < d["t_s"] < 58.5
    assert d["shaft_rpm"] == pytest.approx(-1500.0)  # full reverse, at the limit
    assert d["u_m_s"] < 0.633 and d["u_at_which_full_reverse_leaves_domain_m_s"] == pytest.approx(0.6318, abs=1e-4)
    assert d["Ct"] == pytest.approx(-1.0, abs=1e-3)  # at the edge at the last sample
    assert d["t_s"] - d["shaft_reversed_since_s"] > 5.0  # reversed for seconds, not a glitch
    assert abs(d["thrust_command_N"]) > 1e6 > 100 * d["max_net_thrust_N"]
    assert min(abs(v) for v in d["fin_states_deg"]) > 100.0 + d["plant_fin_limit_deg"]  # windup
    assert rows["printed: baseline"]["stop_cause"] == "propeller_domain"
    assert 36.5 < rows["printed: baseline"]["t_end_s"] < 37.5


def test_model_differences_do_not_cause_the_failure(rows):
    r = rows["all model differences removed"]
    assert r["stop_cause"] == "propeller_domain" and r["t_end_s"] < 65.0


def test_thrust_authority_alone_breaks_the_law_on_model_6(rows):
    free, limited = rows["model (6) + shaft 1e7 rpm"], rows["model (6) + shaft 1500 rpm"]
    assert free["status"] == "ok" and free["final_position_error_m"] < 2e-3 and free["max_position_error_m"] < 0.5
    assert limited["status"] == "ok" and limited["final_position_error_m"] > 100.0


def test_option_completes_and_tracks_with_enough_shaft_speed(rows):
    for name in ("fin commands at 20 deg", "fins 20 cmd + domain (option)"):
        r = rows[name]
        assert r["status"] == "ok" and r["t_end_s"] == 300.0 and r["max_position_error_m"] > 10.0
        assert r["max_fin_state_deg"] == pytest.approx(20.0)  # no windup
    assert rows["option + shaft 1800 rpm"]["final_position_error_m"] > 100.0
    for name in ("option + shaft 2000 rpm", "option, initial errors x 0.5"):
        r = rows[name]
        assert r["status"] == "ok" and r["max_position_error_m"] < 1.0 and r["final_position_error_m"] < 0.06


def test_numpy_twin_of_the_limited_loop(ref):
    case = CASES["option + shaft 2000 rpm"]
    a = run_case(case, ref, duration=1.0)
    b = run_case(case, ref, duration=1.0, backend="numpy")
    assert a.status is b.status
    np.testing.assert_allclose(a.x, b.x, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(a.u_cmd, b.u_cmd, rtol=1e-12, atol=1e-9)


def test_first_failing_stage_is_reported_by_both_backends():
    from auvtrack.simulation._kernels.loop_full import rk4_step_full_first_status

    case = FullPlantCase("x")
    P = npsauv_params(plant_vehicle(case), plant_environment(case))
    x = np.zeros(17)
    x[0] = 0.6319
    x[16] = -1500.0  # prop = -2.9830: inside (limit 2.9833), but u falls
    ui = np.array([0.0, 0.0, 0.0, 0.0, -1500.0])
    work = [np.empty(17) for _ in range(6)]
    s_nb = rk4_step_full_first_status(x, ui, P, 0.01, *work)
    _, s_np, stage_np = _rk4_first_status_numpy(x, ui, P, 0.01)
    assert s_nb == (s_np, stage_np) and s_np == STATUS_PROPELLER_DOMAIN and stage_np >= 2
    assert domain_prop_floor(P, 0.9) == pytest.approx(-0.9 * 2.98328, rel=1e-5)
    assert max_net_thrust_N(P) == pytest.approx(192.1 * 1025.0 / 1000.0, abs=0.1)  # r2 Cd0 (0.012 n_max)^2


def test_case_changes_reach_the_plant():
    v = plant_vehicle(dataclasses.replace(CASES["model (6) + shaft 1e7 rpm"]))
    assert v.propulsion.max_speed_rpm == 1e7 and math.degrees(v.actuators.fin_limit_rad) == pytest.approx(30.0)
    assert v.hydro["Ydr"] == 0.0 and v.crossflow.Cdy == 0.0 and v.rigid_body.mass_kg == 5454.54
    assert plant_vehicle(CASES["baseline (reproduce --plant full)"]).hydro["Ydr"] != 0.0


def test_baseline_is_reproduce_plant_full_at_mss_density(ref, rows):
    from auvtrack.analysis.reproduction import run_section_iv

    ts, s = run_section_iv("corrected", plant="full", reference=ref)
    assert s["environment"]["rho"] == 1025.0 and s["environment"]["controller_rho"] == 1000.0
    b = rows["baseline (reproduce --plant full)"]
    assert s["status"] == b["status"] and s["t_end_s"] == b["t_end_s"]
    assert s["max_position_error_m"] == b["max_position_error_m"]
    _, p = run_section_iv("corrected", reference=ref, duration=1.0)
    assert p["environment"]["rho"] == 1000.0
