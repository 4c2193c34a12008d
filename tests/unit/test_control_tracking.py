"""Zero parameter error, zero initial error, consistent reference: the law keeps model (6) on it."""

import numpy as np
import pytest

from auvtrack.analysis.trim import steady_helix, straight_line
from auvtrack.control import BacksteppingController
from auvtrack.models.paper import paper_params
from auvtrack.simulation import simulate
from auvtrack.vehicles import load_environment, load_vehicle

P = paper_params(load_vehicle(), load_environment())


@pytest.mark.parametrize("variant", ["printed", "corrected"])
@pytest.mark.parametrize("maker", [straight_line, steady_helix])
def test_stays_on_consistent_reference_10s(variant, maker):
    ref = maker(P, duration=10.0)
    res = simulate(
        ref.state[0], duration=10.0, dt=0.01, controller=BacksteppingController(variant=variant), reference=ref
    )
    err = np.abs(res.x - res.reference).max()
    assert err < 1e-6


def test_corrected_stays_on_consistent_planned_helix_60s():
    from auvtrack.analysis.reproduction import section_iv_reference

    ref = section_iv_reference("consistent", duration=60.0, dt=0.01)
    res = simulate(
        ref.state[0], duration=60.0, dt=0.01, controller=BacksteppingController(variant="corrected"), reference=ref
    )
    assert np.abs(res.x - res.reference).max() < 1e-6
