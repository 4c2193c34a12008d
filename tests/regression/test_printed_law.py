"""Pins what the printed law does on Sec. IV (10 % errors, 30 deg fins, paper gains, paper-mode helix).

Measured (auvtrack reproduce): the printed law does NOT converge -- the lateral error grows
(linearised real eigenvalue ~ +0.41 1/s), the rudder saturates most of the time and the position error
passes 100 m.  As printed (Euler errors not wrapped) it keeps moving to 300 s; with the auvtrack option
``wrap_angles`` the yaw error jumps from -pi to +pi at t = 198.56 s, the law reverses its turn, the surge
speed collapses and the run stops with ``surge_too_low`` near 199 s.  The corrected variant converges.
Tolerances are loose on purpose: the pinned facts are qualitative (diverges / converges).
"""

import dataclasses

import numpy as np
import pytest

from auvtrack.analysis.reproduction import run_section_iv, section_iv_reference
from auvtrack.control import load_gains


@pytest.fixture(scope="module")
def ref():
    return section_iv_reference("paper", duration=300.0, dt=0.01)


def test_printed_law_diverges_on_section_iv(ref):
    ts, s = run_section_iv("printed", reference=ref)
    assert s["wrap_angles"] is False
    assert s["status"] == "ok" and s["t_end_s"] == 300.0  # as printed: no stop, but no convergence
    assert s["max_position_error_m"] > 100.0 and s["final_position_error_m"] > 100.0
    # the unwrapped yaw error passes -180 deg (where a wrapped law would jump to +180 deg)
    psi_e = np.degrees(ts["psi"] - ts["psi_ref"])
    assert psi_e.min() < -180.0
    assert s["rudder_saturated_fraction"] > 0.5
    assert not s["lyapunov"]["bound_observed"]
    assert not any(c["holds"] for c in s["claims"])


def test_corrected_law_converges_on_section_iv(ref):
    ts, s = run_section_iv("corrected", reference=ref)
    assert s["status"] == "ok"
    assert s["final_position_error_m"] < 5e-3
    assert max(s["final_euler_errors_deg"].values()) < 0.3
    assert s["final_euler_error_deg"] == np.linalg.norm(list(s["final_euler_errors_deg"].values()))
    assert s["rudder_saturated_fraction"] < 0.05
    assert s["lyapunov"]["bound_observed"]


def test_wrap_option_changes_printed_only_after_the_yaw_error_reaches_pi(ref):
    ts, s = run_section_iv("printed", reference=ref)
    psi_e = ts["psi"] - ts["psi_ref"]
    t_pi = ts["t"][np.argmax(psi_e <= -np.pi)]
    assert 198.0 < t_pi < 199.0
    tw, sw = run_section_iv("printed", reference=ref, gains=dataclasses.replace(load_gains(), wrap_angles=True))
    assert sw["wrap_angles"] is True
    assert sw["status"] == "surge_too_low" and t_pi < sw["t_end_s"] < t_pi + 2.0
    k = int(np.searchsorted(ts["t"], t_pi))  # identical up to the wrap
    np.testing.assert_array_equal(tw["x"][:k], ts["x"][:k])
