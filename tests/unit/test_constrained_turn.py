"""Stage ``los+ff+turn`` of ``constrained`` (a labelled stage since session 5, not the default; docs/controller.md 10.7): the yaw-rate
command bounded by the rudder's steady turn rate in the controller's model (6), and the lateral LOS angle bounded
so that its rate stays below half of that (nested saturation).  Checked against model (6) itself (the steady turn
is an equilibrium of its sway and yaw equations), against finite differences, and against the unbounded LOS
(the bound leaves the linearisation, hence the Floquet exponents of 10.6, unchanged)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvtrack.control.constrained import (
    ABLATION_STAGES,
    ConstrainedController,
    gains_from_rule,
    load_constrained_rule,
    steady_turn_rate_per_speed,
)
from auvtrack.control.constrained_kernel import ConstrainedState, attitude_error, los_rate_offsets
from auvtrack.control.constrained_turn import _los_lateral, los_cotangent, turn_rate_limit
from auvtrack.models.paper import paper_rhs


def test_the_turn_limited_stage_switches_on_only_the_turn_limit():
    """Stage ``los+ff+turn`` is ``los+ff`` plus the nested limits (not the shipped default: it costs the REMUS
    waypoint path its 5x margin over ALOS3D, docs/controller.md 10.7)."""
    c = ConstrainedController(stage="los+ff+turn")
    assert load_constrained_rule().stage == "los+ff+ilos" != c.stage
    assert c.gains.use_turn_limit == 1.0 and c.gains.use_los_rate == 1.0 and c.gains.turn_rate_per_speed > 0.0
    # every earlier stage keeps its law: no turn limit there
    assert all(ABLATION_STAGES[s]["use_turn_limit"] == 0.0 for s in ABLATION_STAGES if not s.startswith("los+ff+turn"))


@pytest.mark.parametrize("u", [0.8, 1.43, 1.8])
def test_the_turn_rate_is_a_steady_turn_of_model_6_with_the_rudder_at_its_limit(u):
    """Independent check: at (v, r) of the steady turn and delta_r = fin_max, model (6)'s own v' and r' vanish."""
    c = ConstrainedController(stage="los+ff+turn")
    md, dmax = c.model, c.fin_limit_rad
    den = md.r4_Nr - md.r3_Nv * (md.r3_Yr - md.m) / md.r2_Yv
    r = -md.r3_Ndr * u * dmax / den
    assert abs(r) == pytest.approx(steady_turn_rate_per_speed(md, dmax) * u, rel=1e-14)
    v = -(md.r3_Yr - md.m) * r / md.r2_Yv
    x = np.zeros(12)
    x[0], x[1], x[5] = u, v, r
    xd = paper_rhs(0.0, x, np.array([0.0, dmax, 0.0, 0.0]), md)
    assert abs(xd[1]) < 1e-12 and abs(xd[5]) < 1e-12
    # the yaw-rate command bound is the rule's margin of it, and below the old fixed 30 deg/s
    g = c.gains
    assert turn_rate_limit(u, g) == pytest.approx(g.thrust_margin * abs(r), rel=1e-14)
    assert turn_rate_limit(u, g) < g.qr_max


def test_the_lateral_los_angle_is_bounded_by_half_the_turn_rate():
    g = ConstrainedController(stage="los+ff+turn").gains
    u = 1.43
    c = los_cotangent(u, 0.0, g)
    chi_max = math.atan(1.0 / c)
    d = u / g.k_yz
    # the rule: the LOS angle's rate k sin(chi) at chi_max is half the yaw-rate bound (small-angle tan for sin)
    assert g.k_yz * math.tan(chi_max) == pytest.approx(0.5 * turn_rate_limit(u, g), rel=1e-14)
    chis = [_los_lateral(b, d, c)[0] for b in (-1e4, -10.0, -1.0, 0.0, 1.0, 10.0, 1e4)]
    assert all(abs(a) < chi_max for a in chis) and np.all(np.diff(chis) > 0.0)
    assert _los_lateral(1e6, d, c)[0] == pytest.approx(chi_max, rel=1e-6)
    # its derivative against a central difference
    for b in (-3.0, -0.2, 0.0, 0.5, 4.0):
        h = 1e-6
        fd = (_los_lateral(b + h, d, c)[0] - _los_lateral(b - h, d, c)[0]) / (2 * h)
        assert _los_lateral(b, d, c)[1] == pytest.approx(fd, rel=1e-7, abs=1e-12)
    # near the path it is the plain LOS angle to third order: the linearised loop is that of stage los+ff
    for b in (1e-3, 1e-2):
        assert abs(_los_lateral(b, d, c)[0] - math.atan(b / d)) < 0.6 * (c * b) ** 2 * b / d + 1e-18
    assert _los_lateral(0.3, d, 0.0) == (math.atan(0.3 / d), (1.0 / d) / (1.0 + (0.3 / d) ** 2))


def test_the_feed_forward_is_the_rate_of_the_bounded_heading_reference():
    """los_rate_offsets (dq, dr) = J2^-1 (theta_d', psi_d') beyond the reference's: the psi part is checked along
    a level straight motion against a central difference of attitude_error's heading reference."""
    g = gains_from_rule(load_constrained_rule(), 0.1, 1.8, turn_rate_per_speed=0.0669, **ABLATION_STAGES["los+ff+turn"])
    x = np.zeros(12)
    x[0], x[1] = 1.4, 0.08
    x[7] = 2.5  # 2.5 m off to the side: the LOS angle is near its bound
    x[11] = 0.1
    ref = np.zeros(12)
    ref_dot = np.zeros(12)
    ref_dot[6] = 1.4  # the reference moves north at 1.4 m/s, heading 0
    s = ConstrainedState(*([0.0] * len(ConstrainedState._fields)))._replace(uc=1.4, n_prev=1000.0)

    def psi_d(h: float) -> float:
        xs = x.copy()
        xs[6] += h * (math.cos(x[11]) * x[0] - math.sin(x[11]) * x[1])
        xs[7] += h * (math.sin(x[11]) * x[0] + math.cos(x[11]) * x[1])
        rs = ref.copy()
        rs[6] += h * ref_dot[6]
        return x[11] - attitude_error(xs, rs, s, g)[2]  # psi_d - psi_R with psi_R = 0, psi fixed

    h = 1e-5
    fd = (psi_d(h) - psi_d(-h)) / (2 * h)
    dq, dr = los_rate_offsets(x, ref, ref_dot, s, g)
    by = -math.sin(x[11]) * (x[6] - ref[6]) + math.cos(x[11]) * (x[7] - ref[7])
    crab_rate = -(g.k_yz**2) / (4.0 * x[0]) * by  # the NED crab integrator's own rate (s fixed in psi_d above)
    assert dq == pytest.approx(0.0, abs=1e-12) and dr - crab_rate == pytest.approx(fd, rel=1e-6)
    assert abs(fd) > 1e-4  # a real rate (2e-4 rad/s here), not a zero that passes trivially
