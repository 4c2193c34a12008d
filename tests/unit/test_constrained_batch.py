"""Batches of ``constrained`` controllers whose gains differ per run (issue #13, session 7): each controller's
``turn_rate_per_speed`` comes from its own perturbed design model, so the runs of a campaign never share the
gains.  The batch kernels take one gains record per run; each run of the batch is bit-identical to
``simulate`` of that controller alone, on both full plants (NPS AUV II, REMUS 100), and a campaign's
constrained runs go through one batch (no per-run retry)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from auvtrack.analysis.constrained import section_iv_reference
from auvtrack.analysis.remus_runs import remus_controller
from auvtrack.analysis.reproduction import initial_error
from auvtrack.control import perturb_vehicle
from auvtrack.control.constrained import ConstrainedController, load_constrained_rule
from auvtrack.control.perturb import ParameterError
from auvtrack.errors import ConfigError
from auvtrack.simulation import Output, simulate, simulate_batch
from auvtrack.vehicles import Environment, load_environment, load_vehicle

REPO = Path(__file__).resolve().parents[2]
D, DT = 1.0, 0.01
N = int(round(D / DT))
CURRENTS = np.array([[0.1, -0.05, 0.0], [0.0, 0.2, 0.0], [-0.15, 0.0, 0.0]])


def _errors() -> list[ParameterError]:
    return [ParameterError(signs="random", seed=s) for s in (1, 2, 3)]


def _distinct_turn_rates(controllers) -> None:
    rates = [c.gains.turn_rate_per_speed for c in controllers]
    assert len(set(rates)) == len(rates) and min(rates) > 0.0


def _check_runs(b, singles, cols: int) -> None:
    assert [s.value for s in b.status] == [o.status.value for o in singles] == ["ok"] * len(singles)
    for k, one in enumerate(singles):
        assert np.array_equal(b.x[k], np.asarray(one.x)[:, :cols])
        assert np.array_equal(b.u[k], np.asarray(one.u)) and np.array_equal(b.u_cmd[k], np.asarray(one.u_cmd))
        assert b.max_position_error_m[k] == one.stats["max_position_error_m"]
        assert b.stats["max_abs_shaft_cmd_rpm"][k] == one.stats["max_abs_shaft_cmd_rpm"]
        assert b.stats["max_abs_fin_cmd_deg"][k] == one.stats["max_abs_fin_cmd_deg"]
    assert not np.array_equal(b.x[0], b.x[1])


def _singles(x0, ctrls, ref, vehicle, env, output=None) -> list:
    """``simulate`` of each controller alone, with its own row of CURRENTS as a constant current."""
    kw = {} if output is None else {"output": output}
    return [
        simulate(
            x0,
            duration=D,
            dt=DT,
            plant="full",
            vehicle=vehicle,
            controller=c,
            reference=ref,
            environment=dataclasses.replace(env, current_ned_m_s=cur),
            **kw,
        )  # fmt: skip
        for c, cur in zip(ctrls, CURRENTS)
    ]


def test_nps_batch_of_per_run_gains_is_each_single_run():
    ref = section_iv_reference("paper", duration=D, dt=DT)
    design, paper = load_vehicle("nps-auv-ii-paper"), load_environment("paper")
    plant = load_vehicle("nps-auv-ii-mss")
    env = load_environment(plant.default_environment)
    ctrls = [
        ConstrainedController(
            vehicle=perturb_vehicle(design, e), environment=paper, plant_vehicle=plant, plant_environment=env
        )
        for e in _errors()
    ]
    _distinct_turn_rates(ctrls)
    x0 = ref.state[0] + initial_error("+")
    b = simulate_batch(
        np.array([x0] * 3), controllers=ctrls, references=[ref], duration=D, dt=DT, plant="full", vehicles=plant,
        environments=env, currents=CURRENTS,
    )  # fmt: skip
    _check_runs(b, _singles(x0, ctrls, ref, plant, env), 12)


def test_remus_batch_of_per_run_gains_is_each_single_run(remus_helix_case):
    dv, de, pv, ref, x0 = remus_helix_case(D, DT)
    ctrls = [remus_controller("constrained", dv, de, pv, parameter_error=e) for e in _errors()]
    _distinct_turn_rates(ctrls)
    water = Environment(density_kg_m3=pv.rho, name="test water")
    b = simulate_batch(
        np.array([x0] * 3), controllers=ctrls, references=[ref], duration=D, dt=DT, plant="full", vehicles=pv,
        environments=water, currents=CURRENTS, output=Output(raise_on_failure=False),
    )  # fmt: skip
    _check_runs(b, _singles(x0, ctrls, ref, pv, water, Output(raise_on_failure=False)), 12)


def test_a_batch_still_needs_one_propeller():
    ref = section_iv_reference("paper", duration=D, dt=DT)
    plant = load_vehicle("nps-auv-ii-mss")
    rule = load_constrained_rule()
    slow = dataclasses.replace(
        rule, limits={**rule.limits, "shaft_rate_fraction": 0.5 * rule.limits["shaft_rate_fraction"]}
    )
    a, c = ConstrainedController(plant_vehicle=plant), ConstrainedController(plant_vehicle=plant, rule=slow)
    assert a.propeller != c.propeller
    x0 = ref.state[0] + initial_error("+")
    with pytest.raises(ConfigError, match="must share the plant's propeller"):
        simulate_batch(np.array([x0, x0]), controllers=[a, c], references=[ref], duration=D, dt=DT, plant="full",
                       vehicles=plant)  # fmt: skip


@pytest.mark.parametrize("plant_lines", ["", 'vehicle = "remus100-mss"\ndesign_vehicle = "remus100-design"'])
def test_campaign_constrained_runs_are_one_batch(monkeypatch, plant_lines):
    """simulate_runs simulates the constrained runs of a task in one call (the per-run retry is not taken)."""
    import tomllib

    from auvtrack.campaign import _run
    from auvtrack.campaign._spec import spec_from_dict

    scenario = dict(plant="full", plan_mode="paper", duration_s=1.0, **tomllib.loads(plant_lines))
    spec = spec_from_dict(
        dict(
            campaign=dict(name="batch", runs=3, master_seed=7),
            scenario=scenario,
            controller=[dict(kind="constrained")],
            metrics=dict(envelope_dt_s=0.5),
        ),
        "spec.toml",
    )
    calls: list[int] = []
    real = _run._simulate

    def counted(spec_, items, *a, **k):
        calls.append(len(items))
        return real(spec_, items, *a, **k)

    monkeypatch.setattr(_run, "_simulate", counted)
    rows = _run.simulate_runs(spec, [0, 1, 2], _run.plan_references(spec))
    assert calls == [3]
    assert len(rows) == 3 and all(r["status"] != _run.STATUS_ERROR for r in rows)
