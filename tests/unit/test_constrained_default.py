"""The law ``constrained`` as shipped (stage ``los+ff+ilos`` since session 7, named in control/data/constrained_gains.toml):
issue #13's REMUS target for two more sign patterns (the current target and the "+" REMUS run are in
test_constrained_section_iv.py and test_remus_flies.py), the one controller class for both plant families, and the LOS
reference-rate feed-forward checked against a finite difference of the LOS references themselves."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auvtrack.control.constrained import (
    ABLATION_STAGES,
    ConstrainedController,
    gains_from_rule,
    load_constrained_rule,
)
from auvtrack.control.constrained_kernel import (
    ConstrainedState,
    Propeller,
    attitude_error,
    los_rate_offsets,
)

REPO = Path(__file__).resolve().parents[2]


def test_the_shipped_rule_names_the_default_stage_and_the_controller_uses_it():
    rule = load_constrained_rule()
    assert rule.stage == "los+ff+ilos" and rule.stage in ABLATION_STAGES
    c = ConstrainedController()
    assert c.stage == "los+ff+ilos" and c.gains.use_los == 1.0 and c.gains.use_los_rate == 1.0
    assert c.gains.use_ilos == 1.0 and c.gains.use_turn_limit == 0.0  # los+ff with the integral-LOS crab input
    assert {k: v for k, v in ABLATION_STAGES["los+ff+ilos"].items() if k != "use_ilos"} == {
        k: v for k, v in ABLATION_STAGES["los+ff"].items() if k != "use_ilos"
    }
    assert isinstance(c.propeller, Propeller)


def test_one_controller_class_allocates_to_the_remus_through_its_own_records():
    from auvtrack.control.remus_allocation import RemusPropeller
    from auvtrack.vehicles import load_environment, load_fossen_matrix_vehicle, load_vehicle

    pv = load_fossen_matrix_vehicle("remus100-mss")
    c = ConstrainedController(
        vehicle=load_vehicle("remus100-design"), environment=load_environment("paper"), plant_vehicle=pv
    )
    assert isinstance(c.propeller, RemusPropeller)
    assert c.allocation.time_constant_s == pytest.approx(0.1)  # constrained_remus100.toml
    assert c.fin_limit_rad == pytest.approx(pv.max_fin_rad)


def _finite_difference_case(seed: int, stage: str = "los+ff"):
    """A state moving with constant body velocities along straight kinematics (eta1' = J1 nu,
    eta2' = J2 omega at the current attitude, integrators by their own laws), u fixed."""
    from auvtrack.models.kinematics import J1_rows

    rng = np.random.default_rng(seed)
    x = np.zeros(12)
    x[0] = 1.4
    x[1:3] = rng.uniform(-0.1, 0.1, 2)
    x[3:6] = rng.uniform(-0.05, 0.05, 3)
    x[6:9] = rng.uniform(-2.0, 2.0, 3)
    x[9:12] = rng.uniform(-0.3, 0.3, 3)
    ref = np.zeros(12)
    ref[6:9] = x[6:9] + rng.uniform(-1.0, 1.0, 3)
    ref[9:12] = x[9:12] + rng.uniform(-0.1, 0.1, 3)
    ref_dot = np.zeros(12)
    ref_dot[6:9] = rng.uniform(-1.5, 1.5, 3)
    s = ConstrainedState(*([0.0] * len(ConstrainedState._fields)))._replace(
        sz=rng.uniform(-1, 1), s_n=0.05, s_e=-0.03, uc=1.4, n_prev=1000.0
    )
    g = gains_from_rule(load_constrained_rule(), 0.1, 1.8, **ABLATION_STAGES[stage])

    def moved(h: float):
        phi, th, psi = x[9:12]
        R = np.array(J1_rows(phi, th, psi))
        J2 = np.array(
            [
                [1.0, math.sin(phi) * math.tan(th), math.cos(phi) * math.tan(th)],
                [0.0, math.cos(phi), -math.sin(phi)],
                [0.0, math.sin(phi) / math.cos(th), math.cos(phi) / math.cos(th)],
            ]
        )
        xh = x.copy()
        xh[6:9] += h * R @ x[0:3]
        xh[9:12] += h * J2 @ x[3:6]
        rh = ref.copy()
        rh[6:9] += h * ref_dot[6:9]
        # integrators: sz' = b_z, (s_n, s_e)' = kl c(b_y) (sin psi, -cos psi), kl = k^2 / (4 u), c(b_y) = b_y
        # (los+ff) or the integral-LOS input (Delta / 2) sin(2 atan(b_y / Delta)) (los+ff+ilos), written here
        # in that trigonometric form, not the kernel's rational one
        from auvtrack.control.constrained_kernel import body_position_error

        _, by, bz = body_position_error(x, ref)
        kl = g.k_yz**2 / (4.0 * x[0])
        if g.use_ilos:
            d = x[0] / g.k_yz
            by = 0.5 * d * math.sin(2.0 * math.atan(by / d))
        sh = s._replace(
            sz=s.sz + h * bz, s_n=s.s_n + h * kl * by * math.sin(x[11]), s_e=s.s_e - h * kl * by * math.cos(x[11])
        )
        return xh, rh, sh

    return x, ref, ref_dot, s, g, moved


@pytest.mark.parametrize("stage", ["los+ff", "los+ff+ilos"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_los_rate_feed_forward_is_the_derivative_of_the_los_references(seed, stage):
    x, ref, ref_dot, s, g, moved = _finite_difference_case(seed, stage)
    h = 1e-6

    def offsets(h_):
        xh, rh, sh = moved(h_)
        _, eth, epsi = attitude_error(xh, rh, sh, g)
        # LOS offsets of the references: theta_d - theta_R = theta - theta_R - e_theta (no wrap near 0)
        return xh[10] - rh[10] - eth, xh[11] - rh[11] - epsi

    (t1, p1), (t0, p0) = offsets(h), offsets(-h)
    dth, dps = (t1 - t0) / (2 * h), (p1 - p0) / (2 * h)
    phi, th = x[9], x[10]
    expected = (
        math.cos(phi) * dth + math.cos(th) * math.sin(phi) * dps,
        -math.sin(phi) * dth + math.cos(th) * math.cos(phi) * dps,
    )
    got = los_rate_offsets(x, ref, ref_dot, s, g)
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("signs", ["-", "+-+-+-+-+-+-"])  # "+": tests/unit/test_remus_flies.py
def test_default_law_flies_the_remus_helix_to_2_cm(signs):
    """Issue #13: REMUS 100 full plant, examples/remus-helix.toml, Sec. IV style errors: <= 0.02 m."""
    from auvtrack.analysis.remus_runs import run_remus
    from auvtrack.planning import load_scenario
    from auvtrack.vehicles import load_fossen_matrix_vehicle

    sc = load_scenario(REPO / "examples" / "remus-helix.toml")
    pv = load_fossen_matrix_vehicle(sc.plant_vehicle)
    _, s = run_remus(
        "constrained",
        "full",
        sc.plan(),
        design_vehicle=sc.vehicle,
        design_environment=sc.environment,
        plant_vehicle=pv,
        duration=sc.duration_s,
        dt=sc.dt_s,
        signs=signs,
    )
    assert s["stage"] == "los+ff+ilos" and s["status"] == "ok" and s["t_end_s"] == pytest.approx(300.0)
    assert s["final_position_error_m"] <= 0.02
    assert s["max_abs_fin_cmd_deg"] <= 20.0 + 1e-12 and s["max_abs_shaft_cmd_rpm"] <= 1525.0
