"""The reason ``plant="full"`` plans trims only: the zero dynamics of exact tracking are unstable (#12 item 4).

``planning._full_zero`` linearises the zero dynamics at the trim of a level line at 1.5 m/s with each
plant's own right-hand side.  On the NPS AUV II it gives the eigenvalues docs/planning.md recorded in
session 3 from a separate derivation (+8.16, +1.15, -0.80 +/- 0.38i, -0.42, -0.23 1/s); on the REMUS
100 two eigenvalues are positive as well (the numbers the refusal message quotes).
"""

from __future__ import annotations

import numpy as np
import pytest

from auvtrack.planning._full import NON_TRIM_REASON, full_plant_params, full_trim
from auvtrack.planning._full_zero import zero_dynamics_eigenvalues, zero_dynamics_rate
from auvtrack.vehicles import load_any_vehicle, load_environment

V0 = np.array([1.5, 0.0, 0.0])


def _trim(name):
    plant = full_plant_params(load_any_vehicle(name), load_environment("mss"))
    d0 = np.zeros((4, 1, 3))
    d0[1, 0] = V0
    trim = full_trim(d0, 0.0, plant)
    return trim, np.array([trim.ui[0], trim.ui[1], trim.ui[-1] / 1000.0])


@pytest.mark.parametrize(
    ("name", "unstable"),
    [("nps-auv-ii-mss", (8.16, 1.15)), ("remus100-mss", (4.87, 3.82))],
)
def test_line_zero_dynamics_have_two_unstable_modes(name, unstable):
    trim, yu0 = _trim(name)
    s0 = np.concatenate([trim.x0[9:12], trim.x0[3:6]])
    assert np.max(np.abs(zero_dynamics_rate(trim, V0, s0, yu0)[0])) <= 1e-12  # the trim is an equilibrium
    ev = zero_dynamics_eigenvalues(trim, V0, yu0)
    pos = np.sort(ev.real[ev.real > 0])[::-1]
    assert pos.size == 2
    np.testing.assert_allclose(pos, unstable, atol=0.005)
    assert f"+{unstable[0]:.1f} 1/s in pitch and +{unstable[1]:.1f} 1/s in yaw" in NON_TRIM_REASON


def test_nps_stable_part_matches_the_recorded_derivation():
    trim, yu0 = _trim("nps-auv-ii-mss")
    ev = zero_dynamics_eigenvalues(trim, V0, yu0)
    stable = np.sort_complex(ev[ev.real < 0])
    np.testing.assert_allclose(stable.real, [-0.80, -0.80, -0.42, -0.23], atol=0.005)
    np.testing.assert_allclose(np.abs(stable.imag), [0.38, 0.38, 0.0, 0.0], atol=0.005)
