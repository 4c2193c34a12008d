"""One set of run guards for every path: open loop (numba, numpy), adaptive, closed loop.

The cases are the issue's measured ones: full-stern open loop loops the pitch through 90 deg
(model (6) integrates through the Euler singularity), full reverse thrust runs backwards where the
u^2 drag of (6) accelerates instead of braking."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvtrack.errors import SimulationError
from auvtrack.models.kinematics import DEFAULT_PITCH_MARGIN_RAD
from auvtrack.simulation import Output, Status, integrate_adaptive, simulate
from auvtrack.simulation.guards import first_violation

X0 = np.r_[1.0, np.zeros(11)]
PITCH_LOOP = [200.0, 0.0, 0.52, -0.52]
REVERSE = [-200.0, 0.0, 0.0, 0.0]


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_open_loop_pitch_loop_stops_on_singular_attitude(backend):
    r = simulate(X0, duration=120.0, dt=0.01, inputs=PITCH_LOOP, backend=backend, output=Output(raise_on_failure=False))
    assert r.status is Status.SINGULAR_ATTITUDE
    # it stops at the first sample past the limit, and says when
    limit = math.pi / 2 - DEFAULT_PITCH_MARGIN_RAD
    assert abs(r.x[-1, 10]) > limit and np.all(np.abs(r.x[:-1, 10]) <= limit)
    assert f"t = {r.t[-1]:.3f} s" in r.message and r.t[-1] < 120.0
    with pytest.raises(SimulationError, match=r"singular_attitude"):
        simulate(X0, duration=120.0, dt=0.01, inputs=PITCH_LOOP, backend=backend)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_open_loop_reverse_thrust_stops_on_surge_guard(backend):
    r = simulate(X0, duration=120.0, dt=0.01, inputs=REVERSE, backend=backend, output=Output(raise_on_failure=False))
    assert r.status is Status.SURGE_TOO_LOW
    assert r.x[-1, 0] < 0 <= r.x[-2, 0]
    assert "model (6)" in r.message and f"t = {r.t[-1]:.3f} s" in r.message


def test_adaptive_integration_has_the_same_guards():
    for inputs, status in ((PITCH_LOOP, Status.SINGULAR_ATTITUDE), (REVERSE, Status.SURGE_TOO_LOW)):
        sol = integrate_adaptive(
            X0,
            duration=120.0,
            inputs=lambda t, u=inputs: np.asarray(u),
            output=Output(raise_on_failure=False),
            rtol=1e-8,
            atol=1e-9,
        )
        assert sol.guard_status is status, sol.guard_message
        assert sol.t[-1] < 120.0
        # the adaptive stop time agrees with the fixed-step one to within a step
        r = simulate(X0, duration=120.0, dt=0.01, inputs=inputs, output=Output(raise_on_failure=False))
        assert abs(sol.t[-1] - r.t[-1]) <= 0.011, (sol.t[-1], r.t[-1])
        with pytest.raises(SimulationError, match=status.value):
            integrate_adaptive(X0, duration=120.0, inputs=lambda t, u=inputs: np.asarray(u), rtol=1e-8, atol=1e-9)


def test_a_valid_open_loop_run_is_still_ok():
    r = simulate(X0, duration=20.0, dt=0.01, inputs=[300.0, 0.1, 0.02, -0.02])
    assert r.ok and r.message == ""


def test_first_violation_order_and_rows():
    x = np.zeros((5, 12))
    x[:, 0] = 1.0
    assert first_violation(x, pitch_margin_rad=0.01, min_surge_m_s=0.0) == (4, Status.OK)
    x[3, 10] = 1.57
    x[3, 0] = -1.0  # both at row 3: singular attitude is checked first
    assert first_violation(x, pitch_margin_rad=0.01, min_surge_m_s=0.0) == (3, Status.SINGULAR_ATTITUDE)
    x[2, 5] = np.nan
    assert first_violation(x, pitch_margin_rad=0.01, min_surge_m_s=0.0) == (2, Status.NONFINITE)
