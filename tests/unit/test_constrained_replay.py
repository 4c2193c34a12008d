"""The replay of a campaign run with the controller state (``analysis.constrained_replay``; docs/controller.md 10.7):
it is the campaign's run (cross-check against the campaign's own batch kernel, an independent loop), and it
reproduces the classification of run 31 of ``examples/campaign-full.toml``, one of the session-4 failures "just over
0.1 m": with stage ``los+ff`` a late recovery from the rudder-saturated limit cycle (not a slow linear convergence),
with the turn-limited stage ``los+ff+turn`` a success."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]
RUN = 31


@pytest.fixture(scope="module")
def campaign_run():
    from auvtrack.campaign._run import build_run, plan_references
    from auvtrack.campaign._sampling import current_grid
    from auvtrack.campaign._spec import load_campaign_spec

    spec = load_campaign_spec(REPO / "examples" / "campaign-full.toml")
    spec = dataclasses.replace(spec, controllers=spec.controllers[:1])
    refs = plan_references(spec)
    item = build_run(spec, RUN, refs, spec.controllers[0])
    return spec, refs, item, current_grid(spec, item[0])


def _controller(item, stage: str):
    from auvtrack.control.constrained import ConstrainedController

    c = item[4]
    return ConstrainedController(
        vehicle=c.vehicle,
        environment=c.environment,
        plant_vehicle=c.plant_vehicle,
        plant_environment=c.plant_environment,
        rule=c.rule,
        stage=stage,
    )


def _replay(campaign_run, stage: str):
    from auvtrack.analysis.constrained_replay import replay_run
    from auvtrack.vehicles import load_environment

    spec, refs, item, cur = campaign_run
    return replay_run(
        item[1],
        _controller(item, stage),
        refs[item[0].trajectory_index],
        current=cur,
        duration=spec.duration_s,
        dt=spec.dt_s,
        divergence_m=spec.divergence_m,
        plant_vehicle=item[2],
        plant_environment=load_environment(spec.environment),
    )


def test_the_replay_is_the_campaign_run_and_run_31_is_a_late_recovery_from_the_limit_cycle(campaign_run):
    from auvtrack.analysis.constrained_replay import classify
    from auvtrack.campaign._run import _batch

    spec, refs, item, _ = campaign_run
    rep = _replay(campaign_run, "los+ff")
    br = _batch(spec, [item[:4] + (_controller(item, "los+ff"),)], refs, spec.save_every)
    stored = np.asarray(br.x[0])
    k = np.arange(stored.shape[0]) * spec.save_every
    assert np.array_equal(rep["x"][k, :12], stored)  # the campaign's batch kernel, bit for bit
    cls, num = classify(rep)
    assert cls == "late"
    assert 0.1 < num["final_position_error_m"] < 0.12  # "just over 0.1 m"
    assert num["max_position_error_m"] > 5.0 and num["max_along_track_lag_m"] > 5.0  # it fell behind along the track
    assert num["rudder_at_limit_first"] > 0.5 and num["shaft_at_limit_first"] > 0.5  # rudder in its stops, full shaft
    assert num["rudder_at_limit_last"] == 0.0  # and it is over by the end: still settling, not cycling


def test_the_turn_limited_stage_flies_run_31_without_the_limit_cycle(campaign_run):
    from auvtrack.analysis.constrained_replay import classify

    rep = _replay(campaign_run, "los+ff+turn")
    cls, num = classify(rep)
    assert cls == "ok" and num["final_position_error_m"] < 0.1
    old = classify(_replay(campaign_run, "los+ff"))[1]
    assert num["rudder_at_limit_first"] < 0.25 * old["rudder_at_limit_first"]  # out of its stops most of the time
    assert np.nanmax(np.abs(rep["cmd"][:, 4])) <= 1500.0 and np.nanmax(np.abs(rep["cmd"][:, :4])) <= np.radians(20.0)
