"""Pins what the printed law does on Sec. IV (10 % errors, 30 deg fins, paper gains, paper-mode helix).

Measured (auvtrack reproduce): the printed law does NOT converge -- the lateral error grows
(linearised real eigenvalue ~ +0.45 1/s), the rudder saturates most of the time and the run stops
with ``surge_too_low`` before 300 s after errors above 100 m.  The corrected variant converges.
Tolerances are loose on purpose: the pinned facts are qualitative (diverges / converges).
"""

import numpy as np
import pytest

from auvtrack.analysis.reproduction import run_section_iv, section_iv_reference


@pytest.fixture(scope="module")
def ref():
    return section_iv_reference("paper", duration=300.0, dt=0.01)


def test_printed_law_diverges_on_section_iv(ref):
    ts, s = run_section_iv("printed", reference=ref)
    assert s["status"] != "ok"
    assert s["max_position_error_m"] > 100.0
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
