"""REMUS 100 closed loop (simulation/_kernels/loop_fossen.py): twins, actuator limits, allocation."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auvtrack.analysis.remus_runs import PAPER_SCALE, remus_controller, section_iv_scaled_error
from auvtrack.analysis.reproduction import SECTION_IV_INITIAL_ERROR, initial_error
from auvtrack.control.remus_allocation import (
    remus_commands_from_demands,
    remus_fin_gains,
    remus_rpm_for_thrust,
    remus_thrust,
)
from auvtrack.errors import ConfigError
from auvtrack.models.paper import paper_params
from auvtrack.models.remus100 import remus100_generalized_force, remus100_mass_matrices, remus100_params
from auvtrack.planning import load_scenario, plan
from auvtrack.simulation.remus_plant import simulate_fossen
from auvtrack.vehicles import load_environment, load_fossen_matrix_vehicle, load_vehicle

REPO = Path(__file__).resolve().parents[2]


def design_model():
    """The shipped REMUS design model (model (6) fitted to remus100-mss) and its water."""
    v = load_vehicle("remus100-design")
    return v, load_environment(v.default_environment)


@pytest.fixture(scope="module")
def setup():
    dv, de = design_model()
    pv = load_fossen_matrix_vehicle("remus100-mss")
    sc = load_scenario(REPO / "examples" / "remus-helix.toml")
    ref = plan(sc.curve, mode=sc.mode, duration=3.0, dt=0.01, vehicle=dv, environment=de, fin_limit_rad=sc.fin_limit_rad)
    return dv, de, pv, ref


def _x0(ref, pv, signs="+"):
    r0 = np.asarray(ref.state[0])
    return r0 + section_iv_scaled_error(pv.length, float(np.linalg.norm(r0[:3])), signs)


@pytest.mark.parametrize("name", ["corrected", "pid-los", "constrained"])
def test_compiled_and_python_twins_agree(setup, name):
    dv, de, pv, ref = setup
    ctrl = remus_controller(name, dv, de, pv)
    runs = [
        simulate_fossen(_x0(ref, pv), duration=1.0, dt=0.01, vehicle=pv, controller=ctrl, reference=ref, backend=b)
        for b in ("numba", "numpy")
    ]
    assert all(r.ok for r in runs)
    assert len(runs[0].t) == len(runs[1].t) == 101
    np.testing.assert_allclose(runs[0].x, runs[1].x, rtol=0.0, atol=1e-10)
    np.testing.assert_allclose(runs[0].u, runs[1].u, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("name", ["corrected", "pid-los", "constrained"])
@pytest.mark.parametrize("signs", ["+", "-", "+-+-+-+-+-+-"])
def test_commands_never_exceed_the_actuator_limits(setup, name, signs):
    dv, de, pv, ref = setup
    fin_rate = math.radians(30.0)
    shaft_rate = 500.0
    res = simulate_fossen(
        _x0(ref, pv, signs),
        duration=3.0,
        dt=0.01,
        vehicle=pv,
        controller=remus_controller(name, dv, de, pv),
        reference=ref,
        fin_rate_limit_rad_s=fin_rate,
        shaft_rate_limit_rpm_s=shaft_rate,
    )
    u = np.asarray(res.u)[:-1]
    assert np.all(np.isfinite(u))
    assert np.max(np.abs(u[:, :2])) <= pv.max_fin_rad + 1e-15
    assert np.max(np.abs(u[:, 2])) <= pv.max_rpm + 1e-12
    du = np.abs(np.diff(u, axis=0))
    assert np.max(du[:, :2]) <= fin_rate * 0.01 * (1 + 1e-12)
    assert np.max(du[:, 2]) <= shaft_rate * 0.01 * (1 + 1e-12)
    assert res.stats["max_abs_fin_cmd_deg"] <= math.degrees(pv.max_fin_rad) + 1e-12
    assert res.stats["max_abs_shaft_cmd_rpm"] <= pv.max_rpm


def test_thrust_inverse_recovers_the_demand():
    p = remus100_params(load_fossen_matrix_vehicle("remus100-mss"))
    rng = np.random.default_rng(3)
    for T, U in zip(rng.uniform(-40.0, 60.0, 200), rng.uniform(0.3, 2.5, 200)):
        n = remus_rpm_for_thrust(T, U, p)
        assert (n > 0) == (T >= 0)
        assert remus_thrust(n, U, p) == pytest.approx(T, rel=1e-10, abs=1e-10)


def test_fin_commands_give_the_design_moments_in_the_full_plant(setup):
    """The mapped angles produce, in the plant's own generalized force, the moments the design model's
    angles stand for (u^2 r3 N_dr delta_r, u^2 r3 (M_ds - 2 M_db) delta_s)."""
    dv, de, pv, _ = setup
    p = remus100_params(pv)
    md = paper_params(dv, de)
    MRB, MA = remus100_mass_matrices(p)
    x = np.array([1.4, 0.05, -0.02, 0.01, 0.02, 0.07, 0.0, 0.0, 5.0, 0.02, -0.05, 0.3])
    dr_d, ds_d = math.radians(3.0), math.radians(-2.0)
    dr, ds, _ = remus_commands_from_demands(np.array([0.0, dr_d, ds_d, -ds_d]), x, md, p)
    F = remus100_generalized_force(x, np.array([dr, ds, 0.0]), p, 0.0, 0.0, 0.0, MRB, MA)
    F0 = remus100_generalized_force(x, np.array([0.0, 0.0, 0.0]), p, 0.0, 0.0, 0.0, MRB, MA)
    u = x[0]
    assert F[5] - F0[5] == pytest.approx(u * u * md.r3_Ndr * dr_d, rel=1e-12)
    assert F[4] - F0[4] == pytest.approx(u * u * (md.r3_Mds - 2.0 * md.r3_Mdb) * ds_d, rel=1e-12)
    gN, gM = remus_fin_gains(x, p)
    assert gN > 0.0 and gM < 0.0  # rudder aft: +delta_r gives +N; stern planes: +delta_s gives -M (MSS signs)


def test_section_iv_scaling_is_the_paper_error_for_the_paper_vehicle():
    L0, U0 = PAPER_SCALE
    np.testing.assert_array_equal(section_iv_scaled_error(L0, U0), SECTION_IV_INITIAL_ERROR)
    np.testing.assert_array_equal(section_iv_scaled_error(L0, U0, "-"), initial_error("-"))
    e = section_iv_scaled_error(1.6, 1.5)
    np.testing.assert_allclose(e[6:9], SECTION_IV_INITIAL_ERROR[6:9] * 1.6 / L0, rtol=1e-15)
    np.testing.assert_allclose(e[0:3], SECTION_IV_INITIAL_ERROR[0:3] * 1.5 / U0, rtol=1e-15)
    np.testing.assert_array_equal(e[3:6], 0.0)
    np.testing.assert_array_equal(e[9:12], SECTION_IV_INITIAL_ERROR[9:12])
    with pytest.raises(ConfigError, match="length and speed"):
        section_iv_scaled_error(0.0, 1.5)


def test_remus_examples_name_their_vehicle():
    for name in ("remus-helix", "remus-spline"):
        sc = load_scenario(REPO / "examples" / f"{name}.toml")
        assert sc.plant_vehicle == "remus100-mss"
        assert load_fossen_matrix_vehicle(sc.plant_vehicle).family == "fossen-matrix"


def test_wrong_family_and_missing_reference_are_config_errors(setup):
    dv, de, pv, ref = setup
    with pytest.raises(ConfigError, match="fossen-matrix"):
        simulate_fossen(
            _x0(ref, pv), duration=0.1, vehicle=dv, controller=remus_controller("pid-los", dv, de, pv), reference=ref
        )
    with pytest.raises(ConfigError, match="reference"):
        simulate_fossen(_x0(ref, pv), duration=0.1, controller=remus_controller("pid-los", dv, de, pv), reference=None)
