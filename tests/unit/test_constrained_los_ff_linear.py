"""Local stability evidence for the shipped stage of ``constrained`` (``los+ff+ilos`` since session 7, and ``los+ff``
before it; issue #13 item 1): the
Floquet exponents of the sampled-data loop linearised about its steady motion on the Sec. IV helix (full
NPS AUV II plant, limits inactive there), computed as for stages ``full`` and ``los``
(``analysis.constrained_linear.steady_helix_exponents``; docs/controller.md 10.6)."""

import numpy as np
import pytest

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("stage", ["los+ff+ilos", "los+ff"])
def test_linearised_loop_of_the_shipped_stage_is_exponentially_stable(stage):
    from auvtrack.analysis.constrained_linear import steady_helix_exponents

    lam, residual, final = steady_helix_exponents(duration=3000.0, stage=stage)
    assert residual < 1e-5 and final < 0.01  # the run reached its steady motion (a fixed point of the map)
    assert lam.size == 34 and np.max(lam.real) < 0.0
