"""simulate()'s option objects and its plant / closed-loop registries (issue #11 items 3 and 4)."""

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import auvtrack
from auvtrack.control import BacksteppingController
from auvtrack.errors import ConfigError, SimulationError
from auvtrack.simulation import (
    Actuators,
    Guards,
    Output,
    Plant,
    Status,
    register_plant,
    registered_plants,
    simulate,
    simulate_batch,
)
from auvtrack.simulation import plants as plant_registry

sys.path.insert(0, str(Path(__file__).parent))
from test_closed_loop_sim import line_reference, perturbed_start

X0 = np.r_[1.5, np.zeros(11)]
TAU = [300.0, 0.1, 0.05, -0.05]


@pytest.mark.parametrize(
    "make,pattern",
    [
        (lambda: Actuators(fin_limit_rad=float("nan")), r"fin_limit_rad must be a number in \(0, pi/2\] rad"),
        (lambda: Actuators(fin_limit_rad=2.0), r"\(0, pi/2\] rad \(0 to 90 deg\), got 2.0"),
        (lambda: Actuators(fin_limit_rad="30"), "fin_limit_rad must be a number"),
        (lambda: Actuators(fin_rate_limit_rad_s=-1.0), r"fin_rate_limit_rad_s must be a finite number >= 0 rad/s"),
        (lambda: Actuators(fin_rate_limit_rad_s=math.inf), "fin_rate_limit_rad_s"),
        (lambda: Actuators(prop_floor=0.1), r"prop_floor must be <= 0"),
        (lambda: Guards(pitch_margin_rad=-0.1), r"pitch_margin_rad must be in \[0, pi/2\) rad"),
        (lambda: Guards(pitch_margin_rad=math.nan), "pitch_margin_rad"),
        (lambda: Guards(min_surge_m_s=math.nan), r"min_surge_m_s must be a finite speed >= 0 m/s"),
        (lambda: Guards(divergence_m=0.0), r"divergence_m must be a distance > 0 m"),
        (lambda: Guards(divergence_m=math.nan), "divergence_m"),
        (lambda: Output(raise_on_failure=1), "raise_on_failure must be True or False"),
        (lambda: Output(save_every=0), r"save_every must be an integer >= 1"),
        (lambda: Plant(name=""), "Plant.name"),
    ],
)
def test_bad_options_are_config_errors_that_name_range_and_unit(make, pattern):
    with pytest.raises(ConfigError, match=pattern):
        make()


def test_options_are_frozen_and_keyword_only():
    with pytest.raises(TypeError):
        Guards(0.1)  # positional
    g = Guards(divergence_m=5)
    assert g.divergence_m == 5.0 and isinstance(g.divergence_m, float)  # normalised to float
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.divergence_m = 3.0  # type: ignore[misc]
    assert Guards(divergence_m=math.inf).divergence_m == math.inf  # "never"


def test_the_option_classes_are_exported_from_auvtrack():
    assert auvtrack.Actuators is Actuators and auvtrack.Guards is Guards
    assert auvtrack.Output is Output and auvtrack.Plant is Plant


def test_an_option_of_the_wrong_class_is_named():
    with pytest.raises(ConfigError, match=r"actuators must be an auvtrack.simulation.Actuators.*got Guards"):
        simulate(X0, duration=1.0, inputs=TAU, actuators=Guards())


def test_old_flat_keywords_are_gone():
    with pytest.raises(TypeError, match="raise_on_failure"):
        simulate(X0, duration=1.0, inputs=TAU, raise_on_failure=False)  # type: ignore[call-arg]


def test_save_every_is_for_batches():
    with pytest.raises(ConfigError, match="save_every applies to simulate_batch"):
        simulate(X0, duration=1.0, inputs=TAU, output=Output(save_every=2))


def test_unknown_plant_lists_the_registered_ones():
    assert {"paper", "npsauv"} <= set(registered_plants())
    with pytest.raises(ConfigError, match=r"unknown plant 'ship'; choose 'npsauv' .*'paper' .*'full'") as info:
        simulate(X0, duration=1.0, inputs=TAU, plant="ship")
    assert "model (6)" in str(info.value) and "npsauv.m" in str(info.value)


def test_unknown_variant_lists_the_plants_variants():
    with pytest.raises(ConfigError, match=r"unknown variant 'x' of plant 'npsauv'; choose mss, corrected"):
        simulate(X0, duration=1.0, inputs=[0, 0, 0, 0, 1000.0], plant=Plant(name="full", variant="x"))
    with pytest.raises(ConfigError, match="plant 'paper' has no variants"):
        simulate(X0, duration=1.0, inputs=TAU, plant=Plant(name="paper", variant="mss"))


def test_full_resolves_to_the_full_plant_of_the_vehicle_family():
    inputs = [0.05, 0.0, 0.0, 0.0, 1000.0]
    a = simulate(X0, duration=2.0, inputs=inputs, plant="full")
    b = simulate(X0, duration=2.0, inputs=inputs, plant=Plant(name="npsauv", variant="mss"))
    assert a.x.shape[1] == 17 and a.metadata["plant"] == "npsauv" and a.metadata["plant_variant"] == "mss"
    np.testing.assert_array_equal(a.x, b.x)
    c = simulate(X0, duration=2.0, inputs=inputs, plant=Plant(name="full", variant="corrected"))
    assert c.metadata["plant_variant"] == "corrected"
    assert np.max(np.abs(c.x - a.x)) > 1e-6  # the sign-corrected terms change the motion
    # a vehicle of a family with no registered full plant is refused, naming the full plants
    model6_like = dataclasses.make_dataclass("V", [("family", str)])(family="paper6")
    with pytest.raises(ConfigError, match=r"family 'paper6'; full plants: 'npsauv' \(family npsauv\), 'remus100'"):
        plant_registry.resolve_plant("full", model6_like)


def test_a_controller_names_its_loop_kind():
    ref = line_reference(2.0)

    class NoKind:
        pass

    with pytest.raises(ConfigError, match=r"NoKind names no known loop_kind .*'law' .*'constrained' .*'sampled'"):
        simulate(perturbed_start(ref), duration=1.0, controller=NoKind(), reference=ref)
    assert BacksteppingController.loop_kind == "law"


def test_a_loop_the_plant_does_not_have_is_named():
    from auvtrack.control.constrained import ConstrainedController

    ref = line_reference(2.0)
    with pytest.raises(ConfigError, match=r"plant 'paper' has no 'constrained' closed loop; it supports: law"):
        simulate(perturbed_start(ref), duration=1.0, controller=ConstrainedController(), reference=ref)


def test_actuator_options_are_refused_where_the_controller_commands_the_actuators():
    from auvtrack.control.constrained import ConstrainedController

    ref = line_reference(2.0)
    with pytest.raises(ConfigError, match=r"constrained law commands the actuators itself; Actuators\(fin_limit_rad\)"):
        simulate(
            perturbed_start(ref),
            duration=1.0,
            plant="full",
            controller=ConstrainedController(),
            reference=ref,
            actuators=Actuators(fin_limit_rad=0.3),
        )


def test_registering_a_plant_is_one_call():
    """A plant registered with the paper plant's functions runs step for step as "paper"."""
    p = plant_registry.get_plant("paper")
    try:
        register_plant(
            "paper-copy",
            family="test",
            description="model (6) again",
            default_vehicle=p.default_vehicle,
            state_labels=p.state_labels,
            params=p.params,
            initial_state=p.initial_state,
            open_loop=p.open_loop,
            loops=p.loops,
        )
        with pytest.raises(ConfigError, match="already registered"):
            register_plant("paper-copy", **{k: getattr(p, k) for k in ("family", "description", "default_vehicle",
                           "state_labels", "params", "initial_state", "loops")})  # fmt: skip
        ref = line_reference(5.0)
        c = BacksteppingController(variant="corrected")
        a = simulate(perturbed_start(ref), duration=5.0, plant="paper-copy", controller=c, reference=ref)
        b = simulate(perturbed_start(ref), duration=5.0, controller=c, reference=ref)
        np.testing.assert_array_equal(a.x, b.x)
        assert a.metadata["plant"] == "paper-copy"
    finally:
        plant_registry._PLANTS.pop("paper-copy", None)
    with pytest.raises(ConfigError, match="unknown loop kind"):
        register_plant("bad", **{k: getattr(p, k) for k in ("family", "description", "default_vehicle",
                       "state_labels", "params", "initial_state")}, loops={"magic": p.loops["law"]})  # fmt: skip
    assert "bad" not in registered_plants()


def test_guards_stop_a_run_and_the_message_uses_them():
    ref = line_reference(20.0)
    r = simulate(
        perturbed_start(ref),
        duration=20.0,
        controller=BacksteppingController(),
        reference=ref,
        guards=Guards(divergence_m=0.1),
        output=Output(raise_on_failure=False),
    )
    assert r.status is Status.DIVERGED and "exceeded 0.1 m" in r.message
    with pytest.raises(SimulationError, match="diverged") as info:
        simulate(perturbed_start(ref), duration=20.0, controller=BacksteppingController(), reference=ref,
                 guards=Guards(divergence_m=0.1))  # fmt: skip
    np.testing.assert_array_equal(info.value.partial_result.x, r.x)


def test_batch_output_raise_on_failure():
    ref = line_reference(10.0)
    X = np.tile(perturbed_start(ref), (2, 1))
    X[1] = ref.state[0]  # starts on the reference: stays within 0.1 m
    cs = [BacksteppingController(variant="corrected")] * 2
    kw = dict(controllers=cs, references=[ref], duration=10.0, guards=Guards(divergence_m=0.1))
    br = simulate_batch(X, **kw, output=Output(raise_on_failure=False))
    assert br.status == (Status.DIVERGED, Status.OK)
    with pytest.raises(SimulationError, match=r"1 of 2 runs stopped; run 0 \(diverged\)") as info:
        simulate_batch(X, **kw)
    np.testing.assert_array_equal(info.value.partial_result.x, br.x)


def test_batch_refuses_a_plant_without_a_batch_loop(monkeypatch):
    """Every shipped plant has a batch loop (the REMUS since session 5); a registered plant without one is
    refused with the plants that have one."""
    import dataclasses

    from auvtrack.simulation import plants

    ref = line_reference(10.0)
    X = perturbed_start(ref)[None]
    cs = [BacksteppingController(variant="corrected")]
    monkeypatch.setitem(plants._PLANTS, "remus100", dataclasses.replace(plants.get_plant("remus100"), batch=None))
    with pytest.raises(ConfigError, match="plant 'remus100' has no batch loop; plants with one: npsauv, paper"):
        simulate_batch(X, controllers=cs, references=[ref], duration=10.0, plant="remus100")
