"""Simulation of the full NPS AUV II plant: compiled == numpy twin, thrust mapping round trip."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from auvtrack.control.backstepping import BacksteppingController
from auvtrack.errors import ConfigError
from auvtrack.models.npsauv import NpsAuvModel, paper_inputs_to_full_commands
from auvtrack.simulation import Actuators, Output, Status, simulate
from auvtrack.simulation.full import applied_paper_inputs, full_initial_state

sys.path.insert(0, str(Path(__file__).parent))
from test_closed_loop_sim import line_reference, perturbed_start


def test_open_loop_numba_matches_numpy_over_1000_steps():
    x0 = full_initial_state(np.r_[1.5, np.zeros(11)], NpsAuvModel().params)
    cmds = [math.radians(5), math.radians(-3), math.radians(3), math.radians(3), 1200.0]
    a = simulate(x0, duration=10.0, dt=0.01, inputs=cmds, plant="full")
    b = simulate(x0, duration=10.0, dt=0.01, inputs=cmds, plant="full", backend="numpy")
    assert a.ok and b.ok and a.x.shape == (1001, 17)
    assert np.max(np.abs(a.x - b.x) / np.maximum(1.0, np.abs(b.x))) < 1e-12
    # the actuators follow their first-order lag towards the command (tau = 0.1 s)
    np.testing.assert_allclose(a.x[-1, 12:16], cmds[:4], rtol=1e-12)


def test_closed_loop_numba_matches_numpy():
    ref = line_reference(5.0)
    c = BacksteppingController(variant="printed")
    x0 = perturbed_start(ref)
    a = simulate(x0, duration=5.0, controller=c, reference=ref, plant="full", output=Output(raise_on_failure=False))
    b = simulate(
        x0,
        duration=5.0,
        controller=c,
        reference=ref,
        plant="full",
        output=Output(raise_on_failure=False),
        backend="numpy",
    )
    assert a.status == b.status == Status.OK
    assert np.max(np.abs(a.x - b.x) / np.maximum(1.0, np.abs(b.x))) < 1e-10


def test_applied_thrust_inverts_the_shaft_speed_mapping():
    P = NpsAuvModel().params
    for T, u in [(150.0, 1.4), (190.0, 2.0), (20.0, 0.8)]:
        ui = paper_inputs_to_full_commands(T, 0.0, 0.0, 0.0, u, P)
        x = np.zeros((1, 17))
        x[0, 0] = u
        x[0, 16] = ui[4]
        assert applied_paper_inputs(x, P)[0, 0] == pytest.approx(T, rel=1e-9)
    # beyond 1500 rpm the shaft saturates: r2 Cd0 (0.012 * 1500 * 2 pi / 60)^2 = 196.9 N at rho = 1025
    ui = paper_inputs_to_full_commands(900.0, 0.0, 0.0, 0.0, 2.0, P)
    assert ui[4] == 1500.0


def test_full_initial_state_balances_drag():
    """At the initial shaft speed the propeller force equals the hull drag: u_dot ~ 0 in straight flight."""
    m = NpsAuvModel()
    x = full_initial_state(np.r_[1.5, np.zeros(11)], m.params)
    xdot = m.dynamics(0.0, x, np.r_[0.0, 0.0, 0.0, 0.0, x[16]])
    assert abs(xdot[0]) < 1e-9


def test_bad_full_initial_state():
    with pytest.raises(ConfigError, match="12 or 17 entries"):
        simulate(np.zeros(5), duration=1.0, inputs=np.zeros(5), plant="full")


def test_propeller_domain_stop_is_named_in_the_message():
    """Full reverse at low forward speed: prop = 0.012 n / u < -2.98 (Ct < -1), outside npsauv.m's model."""
    x0 = full_initial_state(np.r_[0.5, np.zeros(11)], NpsAuvModel().params)
    x0[16] = -1500.0
    for backend in ("numba", "numpy"):
        r = simulate(
            x0,
            duration=5.0,
            dt=0.01,
            inputs=[0.0, 0.0, 0.0, 0.0, -1500.0],
            plant="full",
            backend=backend,
            output=Output(raise_on_failure=False),
        )
        assert r.status is Status.NONFINITE
        assert "propeller model undefined" in r.message and np.all(np.isfinite(r.x))


def test_prop_floor_is_validated():
    for bad in (float("nan"), 0.5):
        with pytest.raises(ConfigError, match="prop_floor"):
            Actuators(prop_floor=bad)
    # the floor acts on a closed loop's shaft command: full-plant open-loop inputs reject it
    x0 = full_initial_state(np.r_[1.5, np.zeros(11)], NpsAuvModel().params)
    with pytest.raises(ConfigError, match=r"Actuators\(prop_floor\).*open-loop"):
        simulate(x0, duration=1.0, inputs=[0, 0, 0, 0, 1000.0], plant="full", actuators=Actuators(prop_floor=0.0))
