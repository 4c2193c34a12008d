"""Issue #13 targets for ``constrained`` on the full NPS AUV II (MSS plant, 1500 rpm, 20 deg fins,
0.1 s servos, +10 % controller errors, Sec. IV initial errors).  The thresholds are the issue's;
the targets a stage does not meet are strict xfails with the measured value in the reason
(docs/controller.md section 10), so they turn into failures if they start to hold unnoticed.
The reference is the helix planned for the full plant (``section_iv_plant_reference``)."""

import numpy as np
import pytest

from auvtrack.analysis.constrained import run_constrained_section_iv

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def still_water():
    return run_constrained_section_iv()


@pytest.fixture(scope="module")
def with_current():
    return run_constrained_section_iv(current_speed_m_s=0.2, current_direction_deg=45.0)


@pytest.fixture(scope="module")
def with_current_los():
    return run_constrained_section_iv(current_speed_m_s=0.2, current_direction_deg=45.0, stage="los")


def _commands_inside_the_actuator_ranges(run):
    res = run["result"]
    assert run["max_abs_shaft_cmd_rpm"] <= 1500.0 + 1e-9
    assert run["max_abs_fin_cmd_deg"] <= 20.0 + 1e-9
    # the same from the applied actuator states (the plant never saw a command outside its range)
    assert np.all(np.abs(res.x[:, 12:16]) <= np.radians(20.0) + 1e-12)
    assert np.all(np.abs(res.x[:, 16]) <= 1500.0 + 1e-9)


def test_section_iv_full_plant_runs_300_s_and_tracks_to_2_cm(still_water):
    r = still_water
    assert r["status"] == "ok" and r["t_end_s"] == pytest.approx(300.0)
    assert r["final_position_error_m"] <= 0.02
    _commands_inside_the_actuator_ranges(r)


def test_section_iv_full_plant_final_euler_error_within_half_a_degree(still_water):
    # on the helix planned for the full plant (its trim attitude); on model (6)'s paper-mode
    # reference the same run ends at 1.37 deg (test below)
    assert still_water["final_euler_error_deg"] <= 0.5


def test_on_model_6s_reference_the_attitude_keeps_the_trim_mismatch():
    from auvtrack.analysis.reproduction import section_iv_reference

    r = run_constrained_section_iv(reference=section_iv_reference("paper"))
    assert r["status"] == "ok" and r["final_position_error_m"] <= 0.02
    assert r["final_euler_error_deg"] > 0.5  # model (6)'s trim attitude is not the full plant's


def test_with_current_the_run_completes_inside_the_actuator_ranges(with_current):
    assert with_current["status"] == "ok"
    _commands_inside_the_actuator_ranges(with_current)


def test_with_current_final_position_error_within_5_cm(with_current):
    # the default stage los+ff (stage full: 1.93 m, docs/controller.md section 10)
    assert with_current["final_position_error_m"] <= 0.05


def test_los_stage_meets_the_current_target(with_current_los):
    r = with_current_los
    assert r["status"] == "ok" and r["final_position_error_m"] <= 0.05
    _commands_inside_the_actuator_ranges(r)


def test_linearised_loop_on_the_helix_is_exponentially_stable():
    """Limits inactive at the steady motion: every Floquet exponent of the sampled-data loop has
    negative real part (analysis/constrained_linear.py); the fixed point is a fixed point."""
    from auvtrack.analysis.constrained_linear import steady_helix_exponents

    lam, residual, final = steady_helix_exponents(duration=600.0, stage="full")
    assert residual < 1e-6 and final < 0.01
    # the switched-off crab-angle integrator is a constant NED vector: seen from the co-moving frame it
    # turns at the helix's heading rate psi_R', exponents exactly +/- i psi_R'
    from auvtrack.analysis.reproduction import section_iv_reference

    r_R = abs(section_iv_reference("paper", duration=1.0).state_dot[0][11])  # psi_R rate
    inert = np.abs(lam.real) < 1e-9
    assert lam.size == 34 and inert.sum() == 2
    np.testing.assert_allclose(np.abs(lam[inert].imag), r_R, rtol=1e-6)
    assert np.max(lam[~inert].real) < 0.0


def test_linearised_loop_of_the_los_stage_is_exponentially_stable():
    from auvtrack.analysis.constrained_linear import steady_helix_exponents

    lam, residual, final = steady_helix_exponents(duration=3000.0, stage="los")
    assert residual < 1e-5 and final < 0.01
    assert lam.size == 34 and np.max(lam.real) < 0.0
