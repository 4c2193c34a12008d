"""Gauss-Markov current sampling in campaign specs (issue #13 item 2): strict validation with typed
errors (unknown keys, ranges, units), and the per-run grid current it produces (seeded per run, bounded)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvtrack.campaign import sample_run, spec_from_dict
from auvtrack.campaign._sampling import current_grid
from auvtrack.errors import AuvtrackError, ConfigError
from auvtrack.vehicles import PAPER_MODEL_COEFFICIENTS

GM = dict(
    model="gauss-markov",
    speed_m_s={"uniform": [0.1, 0.3]},
    direction_deg={"uniform": [0.0, 360.0]},
    speed_time_constant_s=50.0,
    direction_time_constant_s=80.0,
    speed_noise=0.01,
    direction_noise_deg=2.0,
)


def _data(current: dict, plant: str = "full", runs: int = 4) -> dict:
    return dict(
        campaign=dict(name="gm", runs=runs, master_seed=11),
        scenario=dict(plant=plant, duration_s=20.0),
        controller=[dict(kind="corrected")],
        sample=dict(current=current),
    )


def _with(**kw):
    c = dict(GM)
    for k, v in kw.items():
        if v is None:
            c.pop(k)
        else:
            c[k] = v
    return c


@pytest.mark.parametrize(
    ("current", "match"),
    [
        (_with(speed_time_constant_s=None), r"speed_time_constant_s"),
        (_with(speed_time_constant_s=0.0), r"speed_time_constant_s"),
        (_with(direction_time_constant_s=2.0e6), r"direction_time_constant_s"),
        (_with(speed_noise=-0.1), r"speed_noise"),
        (_with(speed_noise=5.0), r"speed_noise"),
        (_with(direction_noise_deg=400.0), r"direction_noise_deg"),
        (_with(speed_noise_m_s=0.01), r"speed_noise_m_s"),  # a misspelt key (unit in the name) is unknown
        (_with(speed_min_m_s=0.2), r"must contain the sampled mean speeds"),
        (_with(speed_max_m_s=0.25), r"must contain the sampled mean speeds"),
        (_with(speed_max_m_s=3.0), r"speed_max_m_s"),
        (_with(speed_m_s={"uniform": [0.1, 2.5]}), r"speed_m_s.*outside"),
        (_with(model="ornstein"), r"model"),
        (_with(speed_time_constant_s="100 s"), r"speed_time_constant_s"),
        (dict(speed_m_s=0.2, speed_noise=0.01), r"'speed_noise' applies to model = \"gauss-markov\" only"),
    ],
)
def test_gauss_markov_spec_errors_are_typed_and_name_the_key(current, match):
    with pytest.raises(ConfigError, match=match) as info:
        spec_from_dict(_data(current), "gm.toml")
    assert isinstance(info.value, AuvtrackError)
    assert "gm.toml" in str(info.value)


def test_gauss_markov_needs_a_plant_with_grid_currents():
    with pytest.raises(ConfigError, match='needs \\[scenario\\] plant = "full"'):
        spec_from_dict(_data(GM, plant="paper"), "gm.toml")


def test_gauss_markov_grid_is_seeded_per_run_and_bounded():
    spec = spec_from_dict(_data(_with(speed_min_m_s=0.05, speed_max_m_s=0.4)), "gm.toml")
    assert spec.current_speed_bounds_m_s == (0.05, 0.4)
    n = len(PAPER_MODEL_COEFFICIENTS)
    grids = [current_grid(spec, sample_run(spec, i, n)) for i in range(spec.runs)]
    again = current_grid(spec, sample_run(spec, 2, n))
    assert np.array_equal(grids[2], again)  # a pure function of (spec, run index)
    assert not np.array_equal(grids[0][1:], grids[1][1:])
    for i, g in enumerate(grids):
        assert g.shape == (spec.n_steps + 1, 3)
        s = sample_run(spec, i, n)
        assert np.allclose(g[0], s.current_ned_m_s)  # started at the run's draw (the process mean)
        speed = np.hypot(g[:, 0], g[:, 1])
        assert speed.min() >= 0.05 - 1e-12 and speed.max() <= 0.4 + 1e-12
        assert np.all(g[:, 2] == 0.0)
    # it does vary: the speed's spread over the run is nonzero (noise 0.01 m/s/sqrt(s))
    assert max(float(np.ptp(np.hypot(g[:, 0], g[:, 1]))) for g in grids) > 1e-3


def test_default_bounds_are_the_speed_range_and_the_constant_model_has_none():
    spec = spec_from_dict(_data(GM), "gm.toml")
    assert spec.current_speed_bounds_m_s == (0.1, 0.3)
    const = spec_from_dict(_data(dict(speed_m_s=0.2, direction_deg=45.0)), "gm.toml")
    assert const.current_model == "constant" and const.current_speed_bounds_m_s is None
    g = current_grid(const, sample_run(const, 0, len(PAPER_MODEL_COEFFICIENTS)))
    assert g.shape == (1, 3) and math.isclose(float(np.hypot(g[0, 0], g[0, 1])), 0.2)
