"""Stage ``los+ff+turnfb`` of ``constrained`` (docs/controller.md 10.8): the rudder's turn-rate bound on the feedback
part of the yaw-rate command only (the reference's own rate is never clipped), the lateral LOS angle clipped at half
of the feedback room, and Farrell's heading compensating signal in the cross terms of (47), (48).

Checked: the exact reduction to ``los+ff`` wherever no bound is reached (sample by sample, against the ``los+ff``
law itself, and over a closed-loop run); the range keeps the reference's rate on a turn faster than the rudder's
bound; the compensator against the closed-form solution of its linear ODE; and a replayed campaign run in which the
bounds are reached and never passed."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from auvtrack.control.constrained import ABLATION_STAGES, ConstrainedController
from auvtrack.control.constrained_kernel import ConstrainedState, constrained_control, initial_state
from auvtrack.control.constrained_turn import (
    _los_lateral,
    feedback_rate_floor,
    heading_compensator,
    los_cotangent,
    los_rate_room,
    turn_rate_limit,
    yaw_rate_command_range,
)

REPO = Path(__file__).resolve().parents[2]
FB = ConstrainedController(stage="los+ff+turnfb")
FF = ConstrainedController(stage="los+ff")


def test_the_stage_is_the_turn_limited_stage_with_the_feedback_switch():
    on = {k for k, v in ABLATION_STAGES["los+ff+turnfb"].items() if v != ABLATION_STAGES["los+ff+turn"][k]}
    assert on == {"use_turn_feedback", "use_heading_compensation"}
    assert all(ABLATION_STAGES[s]["use_turn_feedback"] == 0.0 for s in ABLATION_STAGES if s != "los+ff+turnfb")
    assert FB.gains.turn_rate_per_speed > 0.0 and FB.gains.use_turn_feedback == 1.0


@pytest.mark.parametrize("u", [0.9, 1.43])
def test_the_reference_rate_is_kept_and_the_feedback_keeps_its_floor(u):
    g = FB.gains
    lim = turn_rate_limit(u, g)
    f = feedback_rate_floor(u, g)
    r_ss = g.turn_rate_per_speed * u
    assert lim == pytest.approx(g.thrust_margin * r_ss) and f == pytest.approx((1.0 - g.thrust_margin) * r_ss)
    # a slow reference (the Sec. IV helix: 1.1 deg/s): the range is the rudder's +-L, as in stage los+ff+turn
    assert yaw_rate_command_range(u, 0.2 * lim, g) == (-lim, lim)
    assert yaw_rate_command_range(u, 0.2 * lim, FF.gains) == (-FF.gains.qr_max, FF.gains.qr_max)
    for r_ref in (0.9 * lim, 1.0 * lim, 1.5 * lim, 3.0 * lim, -2.0 * lim):
        lo, hi = yaw_rate_command_range(u, r_ref, g)
        # the reference's own rate is inside, with at least the floor for feedback on both sides
        assert lo <= r_ref - f + 1e-15 and hi >= r_ref + f - 1e-15
        # and the range is never wider than the rudder's bound or the reference plus the floor
        assert lo == pytest.approx(min(-lim, r_ref - f)) and hi == pytest.approx(max(lim, r_ref + f))
    # the LOS angle's bound: half of the feedback room on the tighter side of r_R, never below half the floor
    for r_ref in (0.0, 0.5 * lim, 2.0 * lim):
        room = los_rate_room(u, r_ref, g)
        assert room == pytest.approx(max(lim - abs(r_ref), f))
        chi_max = math.atan(-1.0 / los_cotangent(u, r_ref, g))
        assert g.k_yz * math.tan(chi_max) == pytest.approx(0.5 * room, rel=1e-14)


def test_the_lateral_los_angle_is_clipped_not_smoothed():
    d, c = 3.0, -8.0
    cm = math.atan(1.0 / 8.0)
    for b in (-50.0, -0.5, -0.01, 0.0, 0.2, 0.37, 10.0):
        chi, dchi = _los_lateral(b, d, c)
        plain, dplain = _los_lateral(b, d, 0.0)
        if abs(plain) < cm:
            assert (chi, dchi) == (plain, dplain)  # bit for bit: the reduction to los+ff
        else:
            assert chi == math.copysign(cm, b) and dchi == 0.0


def test_the_heading_compensator_is_the_exact_step_of_its_ode_and_silent_inside_the_bound():
    g = FB.gains
    dt, phi, theta = 0.01, 0.1, -0.05
    # inside the range: no forcing, the signal decays (and stays exactly 0 from 0)
    assert heading_compensator(0.0, 0.02, -0.07, 0.07, phi, theta, g, dt) == 0.0
    assert heading_compensator(0.3, 0.02, -0.07, 0.07, phi, theta, g, dt) == pytest.approx(0.3 * math.exp(-g.k23 * dt))
    # clipped target: xi' = -k23 xi + (cos phi / cos theta)(hi - r0), constant forcing, closed form after n steps
    r0, hi = 0.2, 0.07
    a = math.cos(phi) / math.cos(theta) * (hi - r0)
    xi = 0.0
    for _ in range(250):
        xi = heading_compensator(xi, r0, -hi, hi, phi, theta, g, dt)
    t = 250 * dt
    assert xi == pytest.approx(a / g.k23 * (1.0 - math.exp(-g.k23 * t)), rel=1e-12)
    assert heading_compensator(0.5, r0, -hi, hi, phi, theta, FF.gains, dt) == 0.0  # switched off in los+ff


def _sample(rng: np.random.Generator, scale: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A state near the reference of a straight level run north at 1.43 m/s (errors x ``scale``)."""
    x = np.zeros(12)
    x[0] = 1.43 + 0.05 * scale * rng.uniform(-1, 1)
    x[1:6] = scale * rng.uniform(-1, 1, 5) * np.array([0.02, 0.01, 0.005, 0.005, 0.005])
    x[6:9] = scale * rng.uniform(-1, 1, 3) * 0.1
    x[9:12] = scale * rng.uniform(-1, 1, 3) * 0.02
    ref = np.zeros(12)
    ref[0] = 1.43
    ref[5] = 0.01 * rng.uniform(-1, 1)
    ref_dot = np.zeros(12)
    ref_dot[6] = 1.43
    return x, ref, ref_dot


def test_inside_every_bound_the_sample_is_that_of_los_ff():
    """Exact reduction (10.8 item 4), and the bounds do act outside (the comparison can fail)."""
    rng = np.random.default_rng(7)
    differ = 0
    for scale in [0.5] * 20 + [40.0] * 20:
        x, ref, ref_dot = _sample(rng, scale)
        s = initial_state(x[0], x[4], x[5], 1100.0)._replace(sy=rng.uniform(-2, 2), s_n=0.02, started=1.0)
        a = constrained_control(x, ref, ref_dot, s, FF.model, FF.propeller, FF.gains, 0.01)
        b = constrained_control(x, ref, ref_dot, s, FB.model, FB.propeller, FB.gains, 0.01)
        if scale < 1.0:
            assert b[3].xi_psi == 0.0
            np.testing.assert_allclose(b[1], a[1], rtol=1e-13, atol=1e-13)
            np.testing.assert_allclose(np.array(b[3]), np.array(a[3]), rtol=1e-13, atol=1e-13)
        else:
            differ += int(not np.allclose(np.array(b[3]), np.array(a[3]), rtol=1e-9, atol=1e-12))
    assert differ >= 15


def test_a_short_closed_loop_run_inside_the_bounds_is_the_los_ff_run():
    """30 s of the Sec. IV helix on the full plant from small initial errors: no bound of the stage is reached, so
    the closed loop flies the ``los+ff`` run to round-off."""
    from auvtrack.analysis.constrained_replay import replay_run
    from auvtrack.analysis.reproduction import section_iv_reference

    ref = section_iv_reference("paper", duration=30.0)
    x0 = np.asarray(ref.state[0], dtype=float).copy()
    x0[6:9] += (0.02, -0.02, 0.01)
    runs = [
        replay_run(x0, c, ref, current=np.zeros((1, 3)), duration=30.0, dt=0.01, divergence_m=100.0) for c in (FF, FB)
    ]
    a, b = runs
    assert a["status"] == b["status"] == 0
    np.testing.assert_allclose(b["x"], a["x"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(b["cstate"][:, :17], a["cstate"][:, :17], rtol=1e-9, atol=1e-9)


@pytest.mark.slow
def test_a_campaign_run_reaches_the_bounds_and_never_passes_them():
    """Run 31 of examples/campaign-full.toml (a session-4 failure), first 60 s: the yaw-rate command filter's output
    reaches the stage's range and stays inside it (plus the filter's small lag when the range itself moves), and
    every command stays inside the actuator ranges."""
    from auvtrack.analysis.constrained_replay import replay_run
    from auvtrack.campaign._run import build_run, plan_references
    from auvtrack.campaign._sampling import current_grid
    from auvtrack.campaign._spec import load_campaign_spec

    spec = load_campaign_spec(REPO / "examples" / "campaign-full.toml")
    spec = dataclasses.replace(spec, controllers=spec.controllers[:1])
    refs = plan_references(spec)
    item = build_run(spec, 31, refs, spec.controllers[0])
    c0 = item[4]
    c = ConstrainedController(
        vehicle=c0.vehicle, environment=c0.environment, plant_vehicle=c0.plant_vehicle,
        plant_environment=c0.plant_environment, rule=c0.rule, stage="los+ff+turnfb",
    )  # fmt: skip
    r = replay_run(
        item[1], c, refs[item[0].trajectory_index], current=current_grid(spec, item[0]),
        duration=60.0, dt=spec.dt_s, divergence_m=spec.divergence_m,
    )  # fmt: skip
    assert r["status"] == 0
    last = r["last"]
    f = list(ConstrainedState._fields)
    rc = r["cstate"][1 : last + 1, f.index("rc")]
    rng = np.array([yaw_rate_command_range(u, rr, c.gains) for u, rr in zip(r["x"][:last, 0], r["ref"][:last, 5])])
    lim = turn_rate_limit(1.43, c.gains)
    assert np.max(np.maximum(rc - rng[:, 1], rng[:, 0] - rc)) > -0.05 * lim  # the bound was reached
    assert np.all(rc >= rng[:, 0] - 0.02 * lim) and np.all(rc <= rng[:, 1] + 0.02 * lim)
    assert np.max(np.abs(r["cmd"][: last + 1, :4])) <= c.fin_limit_rad + 1e-12
    assert np.max(np.abs(r["cmd"][: last + 1, 4])) <= c.propeller.n_max_rpm + 1e-9
