"""Campaign spec: strict TOML, typed errors naming the key, hash covering overrides; seeded sampling."""

import numpy as np
import pytest

from auvtrack.campaign import load_campaign_spec, run_seed, sample_run, spec_from_dict
from auvtrack.errors import ConfigError
from auvtrack.vehicles import PAPER_MODEL_COEFFICIENTS

BASE = """
[campaign]
name = "t"
runs = 10
master_seed = 3
[scenario]
duration_s = 10.0
[[controller]]
kind = "printed"
[sample.parameter_error]
fraction = {uniform = [0.0, 0.2]}
signs = "random"
[sample.initial_error]
signs = "random"
[sample.current]
speed_m_s = {uniform = [0.0, 0.3]}
direction_deg = {uniform = [0.0, 360.0]}
[sample.trajectory]
radius_m = {choice = [60.0, 70.0, 80.0]}
"""


def _spec(text, tmp_path):
    p = tmp_path / "c.toml"
    p.write_text(text)
    return load_campaign_spec(p)


def test_example_paper_campaign_loads(repo_root):
    s = load_campaign_spec(repo_root / "examples" / "campaign-paper.toml")
    assert s.runs == 1000 and s.duration_s == 300.0 and s.dt_s == 0.01 and s.fin_limit_deg == 30.0
    assert [c.kind for c in s.controllers] == ["printed", "corrected", "pid-los"]
    assert [c.name for c in s.controllers] == ["printed", "corrected", "pid-los"]
    assert [c.variant for c in s.controllers[:2]] == ["printed", "corrected"]
    assert s.parameter_fraction.values == (0.10,) and s.parameter_signs == "random"
    assert s.initial_position_m == (0.3, 0.3, 0.2) and s.initial_euler_deg == (2.0, 2.0, 2.0)


@pytest.mark.parametrize(
    "old,new,match",
    [
        ("runs = 10", "runs = -5", r"\[campaign\]: key 'runs' = -5 is below the minimum 1"),
        ("runs = 10", "runs = 2.5", r"key 'runs' must be an integer"),
        ('name = "t"', 'name = "t"\nrunz = 3', r"unknown key 'runz' in|unknown key 'runz'; allowed"),
        (
            "fraction = {uniform = [0.0, 0.2]}",
            "fraction = {uniform = [0.0, 1.5]}",
            r"key 'fraction' = \[0.0, 1.5\] is outside the physically meaningful range \[0, 0.9\]",
        ),
        ("fraction = {uniform = [0.0, 0.2]}", "fraction = {normal = [0.1, 0.1]}", r"key 'fraction' must be \{uniform"),
        ("speed_m_s = {uniform = [0.0, 0.3]}", "speed_m_s = {uniform = [0.3, 0.0]}", r"lo <= hi"),
        ("speed_m_s = {uniform = [0.0, 0.3]}", "speed_m_s = 7.0", r"key 'speed_m_s' = \[7.0\] is outside"),
        ('signs = "random"\n[sample.current]', 'signs = "sideways"\n[sample.current]', r"key 'signs' = 'sideways'"),
        ('kind = "printed"', 'kind = "lqr"', r"key 'kind' = 'lqr' is not one of"),
        ('kind = "printed"', 'kind = "backstepping"', r"kind = \"backstepping\" was renamed: use kind = \"printed\""),
        ('kind = "printed"', 'kind = "printed"\nvariant = "corrected"', r"the key 'variant' is gone"),
        ("duration_s = 10.0", "duration_s = 3601.0", r"key 'duration_s' = 3601.0 is above the maximum 3600"),
        ("duration_s = 10.0", "duration_s = 10.005", r"not a whole number of steps"),
        (
            "radius_m = {choice = [60.0, 70.0, 80.0]}",
            "radius_m = {uniform = [60.0, 80.0]}",
            r"a uniform distribution is not allowed here",
        ),
        ("[sample.current]", "[sample.currents]\n[sample.current]", r"unknown key 'currents'"),
    ],
)
def test_bad_specs_are_typed_errors_naming_the_key(tmp_path, old, new, match):
    assert old in BASE
    with pytest.raises(ConfigError, match=match):
        _spec(BASE.replace(old, new, 1), tmp_path)


def test_unknown_key_lists_allowed(tmp_path):
    with pytest.raises(ConfigError, match=r"\[scenario\]: unknown key 'dt'; allowed: .*dt_s"):
        _spec(BASE.replace("duration_s = 10.0", "duration_s = 10.0\ndt = 0.01"), tmp_path)


def test_hash_covers_values_and_overrides(tmp_path):
    a = _spec(BASE, tmp_path)
    assert a.hash() == _spec(BASE + "\n# a comment\n", tmp_path).hash()  # values, not text
    assert a.hash() != _spec(BASE.replace("master_seed = 3", "master_seed = 4"), tmp_path).hash()
    b = a.with_overrides(runs=5)
    assert b.runs == 5 and b.hash() != a.hash() and b.hash() == a.with_overrides(runs=5).hash()
    assert a.with_overrides(duration_s=5.0).hash() not in (a.hash(), b.hash())
    with pytest.raises(ConfigError, match="--runs"):
        a.with_overrides(runs=0)


def test_sampling_is_a_pure_function_of_master_seed_and_index(tmp_path):
    a = _spec(BASE, tmp_path)
    big = a.with_overrides(runs=1000)
    n = len(PAPER_MODEL_COEFFICIENTS)
    children = np.random.SeedSequence(3).spawn(10)
    for i in range(10):
        s1, s2 = sample_run(a, i, n), sample_run(big, i, n)
        assert s1.seed == s2.seed == run_seed(3, i)
        assert s1.seed == int(children[i].generate_state(1, np.uint64)[0] >> np.uint64(1))
        for f in ("hydro_factors", "rigid_factors", "initial_error", "current_ned_m_s"):
            np.testing.assert_array_equal(getattr(s1, f), getattr(s2, f))
        assert s1.parameter_fraction == s2.parameter_fraction and s1.trajectory_index == s2.trajectory_index
    # draws differ between runs and between master seeds, and follow the spec
    s = [sample_run(a, i, n) for i in range(10)]
    assert len({x.seed for x in s}) == 10
    assert run_seed(4, 0) != run_seed(3, 0)
    for x in s:
        f = x.parameter_fraction
        assert 0.0 <= f <= 0.2
        np.testing.assert_allclose(np.abs(x.hydro_factors - 1.0), f, rtol=1e-12)  # random sign, size f
        np.testing.assert_allclose(np.abs(x.initial_error[6:9]), [0.3, 0.3, 0.2])
        assert np.linalg.norm(x.current_ned_m_s) <= 0.3 and x.current_ned_m_s[2] == 0.0
        assert x.trajectory_index in (0, 1, 2)
    signs = np.sign(np.array([x.hydro_factors for x in s]) - 1.0)
    assert (signs > 0).any() and (signs < 0).any()


def test_streams_are_independent(tmp_path):
    """Changing the current distribution does not change the parameter or initial-error draws."""
    a = _spec(BASE, tmp_path)
    b = _spec(BASE.replace("speed_m_s = {uniform = [0.0, 0.3]}", "speed_m_s = 0.1"), tmp_path)
    n = len(PAPER_MODEL_COEFFICIENTS)
    for i in range(5):
        x, y = sample_run(a, i, n), sample_run(b, i, n)
        np.testing.assert_array_equal(x.hydro_factors, y.hydro_factors)
        np.testing.assert_array_equal(x.initial_error, y.initial_error)
        assert np.linalg.norm(y.current_ned_m_s) == pytest.approx(0.1)


def test_spec_from_dict_requires_a_controller():
    with pytest.raises(ConfigError, match="missing key 'controller'"):
        spec_from_dict({"campaign": {"name": "x", "runs": 1, "master_seed": 1}, "scenario": {"duration_s": 1.0}}, "x")
