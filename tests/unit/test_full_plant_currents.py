"""Grid currents in the loops: a constant current array gives bit-identical runs to today's
(record) current; the full-plant batch is bit-identical to single runs; a Gauss-Markov current
changes the run, which still ends ok with every command inside the actuator limits."""

import dataclasses
import math

import numpy as np
import pytest

from auvtrack.analysis.constrained import current_ned, section_iv_controller, section_iv_reference
from auvtrack.analysis.reproduction import initial_error
from auvtrack.control import BacksteppingController, perturb_vehicle
from auvtrack.models.currents import GaussMarkovCurrent, constant_current_array
from auvtrack.models.npsauv_params import npsauv_params
from auvtrack.models.paper import paper_params
from auvtrack.simulation import Guards, Output, simulate
from auvtrack.simulation.batch_full import simulate_batch_full
from auvtrack.simulation.full import full_initial_state
from auvtrack.vehicles import load_environment, load_vehicle

D = 20.0
DT = 0.01
N = int(D / DT)
LIMITS = dict(pitch_margin_rad=math.radians(5.0), min_surge_m_s=0.2, divergence_m=1000.0)


@pytest.fixture(scope="module")
def setup():
    ref = section_iv_reference("paper", duration=D, dt=DT)
    ctrl, _ = section_iv_controller()
    plant = ctrl.plant_vehicle
    env = dataclasses.replace(load_environment(plant.default_environment), current_ned_m_s=current_ned(0.2, 45.0))
    x0 = ref.state[0] + initial_error("+")
    return ref, ctrl, plant, env, x0


def _constrained(setup, current):
    from auvtrack.simulation._kernels.loop_constrained import closed_loop_full_constrained

    ref, ctrl, plant, env, x0 = setup
    P = npsauv_params(plant, env)
    x17 = full_initial_state(x0, P)
    X = np.full((N + 1, 17), np.nan)
    UI = np.full((N + 1, 5), np.nan)
    UC = np.full((N + 1, 4), np.nan)
    st = np.zeros(3)
    args = (x17, ref.state, ref.state_dot, P, ctrl.model, ctrl.propeller, ctrl.gains, ctrl.initial_state(x17))
    args += (DT, N, math.pi / 2 - LIMITS["pitch_margin_rad"], 0.2, 1000.0, X, UI, UC, st)
    out = closed_loop_full_constrained(*args) if current is None else closed_loop_full_constrained(*args, current)
    return out[:4], X


def test_constant_current_array_is_bit_identical_to_the_record_current(setup):
    env = setup[3]
    base, X0 = _constrained(setup, None)
    one, X1 = _constrained(setup, constant_current_array(env.current_ned_m_s))
    grid, X2 = _constrained(setup, np.tile(env.current_ned_m_s, (N + 1, 1)))
    assert base == one == grid == (0, N, 0, 0)
    assert np.array_equal(X0, X1) and np.array_equal(X0, X2)


def test_paper_loop_takes_the_grid_current_bit_identically(setup):
    from auvtrack.simulation._kernels.loop import closed_loop_paper

    ref, _, _, _, x0 = setup
    v = load_vehicle("nps-auv-ii-paper")
    env = dataclasses.replace(load_environment("paper"), current_ned_m_s=current_ned(0.1, 30.0))
    P = paper_params(v, env)
    c = BacksteppingController(vehicle=perturb_vehicle(v), variant="corrected")
    cs, cp, g, var = c.kernel_arguments()

    def run(**cur):
        X = np.full((N + 1, 12), np.nan)
        out = [np.full((N + 1, 4), np.nan), np.full((N + 1, 4), np.nan), np.full(N + 1, np.nan), np.zeros(3)]
        code = closed_loop_paper(
            np.array(cs, dtype=float), x0, ref.state, ref.state_dot, P, cp, g, int(var), DT, N,
            math.radians(30), 0.0, 1.48, 0.05, 1000.0, X, *out, **cur,
        )  # fmt: skip
        return code, X

    a, Xa = run()
    b, Xb = run(current=np.tile(env.current_ned_m_s, (N + 1, 1)))
    assert a == b and np.array_equal(Xa, Xb, equal_nan=True)
    gm = GaussMarkovCurrent(
        speed_m_s=0.1,
        direction_deg=30.0,
        speed_time_constant_s=5.0,
        direction_time_constant_s=5.0,
        speed_noise=0.02,
        direction_noise_deg=5.0,
    ).sample(N, DT, np.random.default_rng(0))
    c_, Xc = run(current=gm)
    assert c_[1] == N and not np.array_equal(Xa[-1], Xc[-1])  # the varying current acts, the run finishes


def test_batch_full_is_bit_identical_to_single_runs_and_gauss_markov_is_tracked(setup):
    ref, ctrl, plant, env, x0 = setup
    gm = GaussMarkovCurrent(
        speed_m_s=0.2,
        direction_deg=45.0,
        speed_time_constant_s=10.0,
        direction_time_constant_s=10.0,
        speed_noise=0.02,
        direction_noise_deg=5.0,
        speed_max_m_s=0.3,
    ).sample(N, DT, np.random.default_rng(5))
    currents = np.stack([np.tile(env.current_ned_m_s, (N + 1, 1)), gm])
    br = simulate_batch_full(
        np.array([x0, x0]), controllers=[ctrl, ctrl], references=[ref], duration=D, dt=DT, vehicle=plant,
        environment=env, currents=currents, **LIMITS,
    )  # fmt: skip
    single = simulate(
        x0, duration=D, dt=DT, plant="full", vehicle=plant, environment=env, controller=ctrl, reference=ref,
        output=Output(raise_on_failure=False), guards=Guards(**LIMITS),
    )  # fmt: skip
    assert [s.value for s in br.status] == ["ok", "ok"]
    assert np.array_equal(br.x[0], np.asarray(single.x)[:, :12])
    assert br.stats["max_abs_shaft_cmd_rpm"][0] == single.stats["max_abs_shaft_cmd_rpm"] <= 1500.0
    assert br.stats["max_abs_fin_cmd_deg"][1] <= 20.0 + 1e-12
    assert not np.array_equal(br.x[0, -1], br.x[1, -1])  # the varying current acts; the run ends ok (above)
    bc = BacksteppingController(vehicle=perturb_vehicle(load_vehicle("nps-auv-ii-paper")), variant="corrected")
    bl = simulate_batch_full(
        x0[None, :], controllers=[bc], references=[ref], duration=D, dt=DT, vehicle=plant, environment=env,
        currents=currents[:1], **LIMITS,
    )  # fmt: skip
    sl = simulate(
        x0, duration=D, dt=DT, plant="full", vehicle=plant, environment=env, controller=bc, reference=ref,
        output=Output(raise_on_failure=False), guards=Guards(**LIMITS),
    )  # fmt: skip
    k = len(sl.t)
    assert bl.status[0] is sl.status and np.array_equal(bl.x[0, :k], np.asarray(sl.x)[:, :12])
