"""Stage ``los+ff+ilos`` of ``constrained`` (the shipped default since session 7; docs/controller.md 10.9): the NED
crab-angle integrator is fed the integral-LOS input b_y Delta^2 / (b_y^2 + Delta^2) instead of b_y (Borhaug,
Pavlov, Pettersen 2008), so a lateral excursion of many LOS distances Delta no longer winds it at k_l b_y.

Checked: the kernel's rational form against the trigonometric one, (Delta / 2) sin(2 atan(b_y / Delta)); agreement
with b_y to third order (so the loop linearised about the steady motion is that of ``los+ff``), the bound Delta / 2
and where it is reached; the switch (every other stage feeds b_y itself); and, from outside, issue #13's campaign
target: ``auvtrack campaign run examples/campaign-full.toml --controller constrained`` succeeds (status ok and final
position error <= 0.1 m) in at least 95 % of its 1000 runs, every command inside the actuator ranges."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from auvtrack.control.constrained import ABLATION_STAGES, ConstrainedController
from auvtrack.control.constrained_turn import crab_input

REPO = Path(__file__).resolve().parents[2]
ILOS = ConstrainedController(stage="los+ff+ilos").gains
PLAIN = ConstrainedController(stage="los+ff").gains


@pytest.mark.parametrize("d", [0.5, 3.87, 12.0])
def test_the_integral_los_input_is_half_delta_times_sin_of_twice_the_los_angle(d):
    for by in np.linspace(-40.0, 40.0, 801):
        trig = 0.5 * d * math.sin(2.0 * math.atan(by / d))
        assert crab_input(by, d, ILOS) == pytest.approx(trig, rel=1e-13, abs=1e-15)


@pytest.mark.parametrize("d", [0.5, 3.87, 12.0])
def test_near_the_path_it_is_b_y_to_third_order_and_it_never_exceeds_half_delta(d):
    by = np.concatenate([-np.logspace(-8, 2, 300), np.logspace(-8, 2, 300)])
    c = np.array([crab_input(b, d, ILOS) for b in by])
    # b Delta^2 / (b^2 + Delta^2) = b - b^3 / (b^2 + Delta^2): the difference is below |b|^3 / Delta^2
    assert np.all(np.abs(c - by) <= np.abs(by) ** 3 / d**2 * (1 + 1e-12) + 4e-16 * np.abs(by))  # + round-off of b
    assert np.all(np.sign(c) == np.sign(by))
    assert np.max(np.abs(c)) <= 0.5 * d * (1 + 1e-15)
    assert crab_input(d, d, ILOS) == pytest.approx(0.5 * d, rel=1e-15)  # the largest input, at b_y = Delta
    assert abs(crab_input(10.0 * d, d, ILOS)) < 0.1 * d  # far from the path the input fades like Delta^2 / b_y


def test_only_the_ilos_stage_switches_it_on():
    assert ILOS.use_ilos == 1.0 and PLAIN.use_ilos == 0.0
    assert [s for s, sw in ABLATION_STAGES.items() if sw["use_ilos"] == 1.0] == ["los+ff+ilos"]
    for by in (-7.0, -0.3, 0.0, 2.5, 31.0):
        assert crab_input(by, 3.87, PLAIN) == by  # bit for bit: every other stage integrates b_y


@pytest.mark.slow
def test_the_full_plant_campaign_meets_the_95_percent_target(tmp_path, auvtrack_run):
    """Issue #13's target, by the user's command: 1000 runs (2x Sec. IV initial errors, 10 % random-sign parameter
    errors, constant currents 0-0.3 m/s from random directions), the shipped ``constrained``; one process."""
    out = tmp_path / "c"
    r = auvtrack_run(
        "campaign", "run", str(REPO / "examples" / "campaign-full.toml"), "--out", str(out),
        "--controller", "constrained", "--workers", "0", "--no-figures", "--no-report", "-q",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    df = pd.concat([pd.read_parquet(f) for f in sorted((out / "results").glob("*.parquet"))])
    assert len(df) == 1000 and set(df.controller) == {"constrained"} and df.run_id.nunique() == 1000
    assert (df.status == "ok").all()
    ok = (df.status == "ok") & (df.final_position_error_m <= 0.1)
    assert ok.mean() >= 0.95, f"{ok.sum()} / 1000 within 0.1 m"
    assert (df.max_abs_shaft_cmd_rpm <= 1500.0).all() and (df.max_abs_fin_cmd_deg <= 20.0 + 1e-9).all()
