"""Property: whatever the state, the reference and the controller's own state, every command of
the ``constrained`` law is inside the actuator ranges and rates (the law runs uncompiled here)."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from auvtrack.control.constrained import ConstrainedController
from auvtrack.control.constrained_kernel import ConstrainedState, constrained_control

CTRL = ConstrainedController()
F = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=300, deadline=None)
@given(
    u=st.floats(0.25, 3.0),
    vel=st.lists(st.floats(-1.0, 1.0), min_size=5, max_size=5),
    pos=st.lists(st.floats(-50.0, 50.0), min_size=3, max_size=3),
    ang=st.lists(st.floats(-1.2, 1.2), min_size=3, max_size=3),
    ref=st.lists(st.floats(-2.0, 2.0), min_size=12, max_size=12),
    cs=st.lists(st.floats(-5.0, 5.0), min_size=len(ConstrainedState._fields), max_size=len(ConstrainedState._fields)),
    n_prev=st.floats(-1500.0, 1500.0),
    fins_prev=st.lists(st.floats(-0.349, 0.349), min_size=2, max_size=2),
    dt=st.sampled_from([0.005, 0.01, 0.05]),
)
def test_commands_never_leave_the_actuator_range(u, vel, pos, ang, ref, cs, n_prev, fins_prev, dt):
    pr, g, md = CTRL.propeller, CTRL.gains, CTRL.model
    x = np.array([u, *vel, *pos, *ang])
    r = np.array(ref)
    r[0] = 1.4
    s = ConstrainedState(*cs)._replace(n_prev=n_prev, dr_prev=fins_prev[0], ds_prev=fins_prev[1], uc=1.4)
    ok, cmd, _, new = constrained_control(x, r, np.zeros(12), s, md, pr, g, dt)
    assert ok
    dr, ds, dbp, dbs, n = cmd
    fm = pr.fin_max_rad
    for d in (dr, ds, dbp, dbs):
        assert math.isfinite(d) and abs(d) <= fm + 1e-15
    step = pr.fin_rate_rad_s * dt
    assert abs(dr - fins_prev[0]) <= step + 1e-12 and abs(ds - fins_prev[1]) <= step + 1e-12
    assert math.isfinite(n) and abs(n) <= pr.n_max_rpm + 1e-9
    floor = pr.prop_floor * u / pr.k_adv * 60.0 / (2.0 * math.pi)
    assert n >= floor - 1e-9  # reverse thrust inside the propeller domain
    if n_prev >= floor:  # rate limit (unless the floor moved above it)
        assert abs(n - n_prev) <= pr.shaft_rate_rpm_s * dt + 1e-9
    assert new.n_prev == n and new.dr_prev == dr and new.ds_prev == ds
