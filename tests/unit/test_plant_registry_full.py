"""The REMUS 100 and the full-plant batch as registered plants (issue #11 item 3): simulate() and
simulate_batch() reach them through the plant registry and the option objects; the results are
bit-identical to the kernels called by hand (the assembly is checked, not only re-run)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from auvtrack.analysis.constrained import current_ned, section_iv_controller, section_iv_reference
from auvtrack.analysis.remus_runs import remus_controller
from auvtrack.analysis.reproduction import initial_error
from auvtrack.control import BacksteppingController, perturb_vehicle
from auvtrack.control.remus_allocation import remus_limits, remus_rpm_for_thrust
from auvtrack.errors import ConfigError
from auvtrack.models.remus100 import REMUS_INPUT_LABELS, remus100_params
from auvtrack.simulation import Actuators, Guards, Output, Plant, simulate, simulate_batch
from auvtrack.simulation.plants import get_plant, registered_plants, resolve_plant
from auvtrack.vehicles import Environment, load_environment, load_vehicle

REPO = Path(__file__).resolve().parents[2]
D, DT = 1.0, 0.01
N = int(round(D / DT))


@pytest.fixture(scope="module")
def remus(remus_helix_case):
    return remus_helix_case(D, DT)


def _by_hand(controller, x0, ref, pv, current, fin_rate=math.inf, shaft_rate=math.inf):
    """The REMUS kernels called directly with the arguments the loop must assemble."""
    from auvtrack.simulation._kernels import loop_fossen as kl

    P = remus100_params(pv)
    lim = remus_limits(pv, fin_rate_limit_rad_s=fin_rate, shaft_rate_limit_rpm_s=shaft_rate)
    g = Guards()
    X = np.full((N + 1, 12), np.nan)
    UI = np.full((N + 1, 3), np.nan)
    uc = np.full((N + 1, 3), np.nan)
    V3 = np.full(N + 1, np.nan)
    st = np.zeros(4)
    cur = np.ascontiguousarray(np.tile(current, (N + 1, 1)))
    args = (g.pitch_limit_rad, g.min_surge_m_s, g.divergence_m, cur)
    R, Rd = np.ascontiguousarray(ref.state[: N + 1]), np.ascontiguousarray(ref.state_dot[: N + 1])
    if controller.loop_kind == "constrained":
        s0 = controller.initial_state(x0)
        c = (controller.model, controller.propeller, controller.gains, s0)
        code, last, _ = kl.closed_loop_fossen_constrained(x0, R, Rd, P, lim, *c, DT, N, *args, X, UI, uc, st)
    else:
        cs, cp, gr, v = controller.kernel_arguments()
        cs = np.ascontiguousarray(cs, dtype=np.float64)
        n0 = remus_rpm_for_thrust(-cp.r2_Xuu * x0[0] ** 2, float(np.linalg.norm(x0[:3])), P)
        n0 = float(np.clip(n0, -lim.max_rpm, lim.max_rpm))
        code, last = kl.closed_loop_fossen(cs, x0, R, Rd, P, lim, cp, gr, int(v), DT, N, *args, n0, X, UI, uc, V3, st)
    return int(code), int(last), X, UI, uc


def test_full_resolves_to_the_registered_plant_of_the_vehicle_family(remus):
    pv = remus[2]
    assert "remus100" in registered_plants()
    d, variant = resolve_plant("full", pv)
    assert d.name == "remus100" and d.family == pv.family == "fossen-matrix" and variant is None
    assert resolve_plant("full", load_vehicle("nps-auv-ii-mss"))[0].name == "npsauv"
    assert get_plant("npsauv").batch is not None and get_plant("remus100").batch is not None


@pytest.mark.parametrize("name", ["corrected", "pid-los", "constrained"])
def test_simulate_full_on_the_remus_is_the_kernel_called_by_hand(remus, name):
    dv, de, pv, ref, x0 = remus
    current = np.array([0.05, -0.02, 0.0])
    water = Environment(density_kg_m3=pv.rho, current_ned_m_s=current, name="test water")
    res = simulate(
        x0, duration=D, dt=DT, plant="full", vehicle=pv, environment=water,
        controller=remus_controller(name, dv, de, pv), reference=ref, output=Output(raise_on_failure=False),
    )  # fmt: skip
    code, last, X, UI, uc = _by_hand(remus_controller(name, dv, de, pv), x0, ref, pv, current)
    assert res.ok and code == 0 and last == N
    assert np.array_equal(res.x, X) and np.array_equal(res.u, UI) and np.array_equal(res.u_cmd, uc)
    assert res.input_labels == REMUS_INPUT_LABELS and res.metadata["plant"] == "remus100"
    assert res.stats["max_abs_shaft_cmd_rpm"] <= pv.max_rpm
    assert res.stats["max_abs_fin_cmd_deg"] <= pv.max_fin_deg + 1e-12


def test_remus_rate_limits_come_from_the_actuators_option(remus):
    dv, de, pv, ref, x0 = remus
    act = Actuators(fin_rate_limit_rad_s=math.radians(30.0), shaft_rate_limit_rpm_s=500.0)
    res = simulate(
        x0, duration=D, dt=DT, plant="full", vehicle=pv, controller=remus_controller("pid-los", dv, de, pv),
        reference=ref, actuators=act,
    )  # fmt: skip
    _, _, X, UI, _ = _by_hand(remus_controller("pid-los", dv, de, pv), x0, ref, pv, np.zeros(3), math.radians(30), 500)
    assert np.array_equal(res.x, X) and np.array_equal(res.u, UI)
    assert np.max(np.abs(np.diff(res.u[:, 2]))) <= 500.0 * DT * (1 + 1e-12)


def test_remus_plant_refuses_what_it_does_not_do(remus):
    dv, de, pv, ref, x0 = remus
    ctrl = remus_controller("pid-los", dv, de, pv)
    with pytest.raises(ConfigError, match="does not apply to plant 'remus100'"):
        simulate(x0, duration=D, plant="full", vehicle=pv, controller=ctrl, reference=ref,
                 actuators=Actuators(fin_limit_rad=0.2))  # fmt: skip
    with pytest.raises(ConfigError, match="no open loop"):
        simulate(x0, duration=D, plant="remus100", vehicle=pv, inputs=np.zeros(3))
    with pytest.raises(ConfigError, match="not of family 'fossen-matrix'"):
        simulate(x0, duration=D, plant="remus100", vehicle=dv, controller=ctrl, reference=ref)
    with pytest.raises(ConfigError, match="shaft_rate_limit_rpm_s"):
        Actuators(shaft_rate_limit_rpm_s=0.0)
    with pytest.raises(ConfigError, match="does not apply to plant 'paper'"):
        simulate(x0, duration=D, controller=BacksteppingController(), reference=ref,
                 actuators=Actuators(shaft_rate_limit_rpm_s=10.0))  # fmt: skip


@pytest.fixture(scope="module")
def nps():
    ref = section_iv_reference("paper", duration=D, dt=DT)
    ctrl, _ = section_iv_controller()
    plant = ctrl.plant_vehicle
    env = dataclasses.replace(load_environment(plant.default_environment), current_ned_m_s=current_ned(0.2, 45.0))
    x0 = ref.state[0] + initial_error("+")
    return ref, ctrl, plant, env, x0


def test_simulate_batch_full_equals_single_runs_of_simulate(nps):
    ref, ctrl, plant, env, x0 = nps
    bc = BacksteppingController(vehicle=perturb_vehicle(load_vehicle("nps-auv-ii-paper")), variant="corrected")
    for c, act in ((ctrl, None), (bc, Actuators(fin_rate_limit_rad_s=math.radians(40.0)))):
        b = simulate_batch(
            np.array([x0, x0]), controllers=[c, c], references=[ref], duration=D, dt=DT, plant="full",
            vehicles=plant, environments=env, actuators=act, output=Output(save_every=2),
        )  # fmt: skip
        one = simulate(x0, duration=D, dt=DT, plant="full", vehicle=plant, environment=env, controller=c,
                       reference=ref, actuators=act)  # fmt: skip
        assert [s.value for s in b.status] == ["ok", "ok"] and b.metadata["plant"] == "npsauv"
        assert np.array_equal(b.x[0], np.asarray(one.x)[::2, :12]) and np.array_equal(b.x[0], b.x[1])
        assert np.array_equal(b.u[0], np.asarray(one.u)[::2])
        assert b.stats["max_abs_shaft_cmd_rpm"][0] == one.stats["max_abs_shaft_cmd_rpm"]


def test_batch_currents_per_run_from_the_environments_or_a_grid(nps):
    ref, ctrl, plant, env, x0 = nps
    still = dataclasses.replace(env, current_ned_m_s=np.zeros(3))
    kw = dict(controllers=[ctrl, ctrl], references=[ref], duration=D, dt=DT, plant="full", vehicles=plant)
    per_env = simulate_batch(np.array([x0, x0]), environments=[env, still], **kw)
    grid = np.stack([np.tile(env.current_ned_m_s, (N + 1, 1)), np.zeros((N + 1, 3))])
    per_grid = simulate_batch(np.array([x0, x0]), environments=env, currents=grid, **kw)
    assert np.array_equal(per_env.x, per_grid.x) and not np.array_equal(per_env.x[0], per_env.x[1])
    with pytest.raises(ConfigError, match="share one water"):
        simulate_batch(np.array([x0, x0]), environments=[env, dataclasses.replace(env, density_kg_m3=1000.0)], **kw)
    with pytest.raises(ConfigError, match="not a grid current"):
        simulate_batch(x0[None], controllers=[BacksteppingController()], references=[ref], duration=D, dt=DT,
                       currents=grid[:1])  # fmt: skip
    with pytest.raises(ConfigError, match="commands the actuators itself"):
        simulate_batch(x0[None], **{**kw, "controllers": [ctrl]}, actuators=Actuators(fin_limit_rad=0.3))
    with pytest.raises(ConfigError, match="unknown variant"):
        simulate_batch(x0[None], **{**kw, "controllers": [ctrl], "plant": Plant(name="full", variant="x")})
