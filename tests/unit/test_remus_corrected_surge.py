"""Why ``auvtrack simulate examples/remus-helix.toml --vehicle remus100-mss --plant full`` (default controller
``corrected``) stops ``surge_too_low`` near 53 s, with or without a current (docs/remus.md, "Why `corrected` stops
surge_too_low"), and that the message points to the fix.

The honest behaviour recorded here: the backstepping law's pitch runs away (stern plane pinned at its 20 deg limit
for most of the run, pitch some 20 deg above the reference's); the surge only falls at the end, when the wound-up
demands bang the shaft between its limits.  A 0.1 m/s current moves the stop by about 2 s; it is not the cause.
``--controller constrained`` flies the same run.
"""

from __future__ import annotations

import json

import pytest

ARGS = ("simulate", "examples/remus-helix.toml", "--vehicle", "remus100-mss", "--plant", "full", "--duration", "60",
        "--no-figures", "--no-report", "--json", "--force")  # fmt: skip


def _run(auvtrack_cli, repo_root, out, *extra):
    r = auvtrack_cli([*ARGS, "--out", str(out), *extra], cwd=repo_root)
    return r, json.loads(r.stdout)


@pytest.mark.slow
def test_corrected_stops_after_a_pitch_runaway_and_the_message_names_the_fix(auvtrack_cli, repo_root, tmp_path):
    ends = {}
    for speed in ("0", "0.1"):
        r, s = _run(auvtrack_cli, repo_root, tmp_path / speed, "--current-speed", speed)
        assert r.returncode == 1 and s["status"] == "surge_too_low", s["status"]
        assert 45.0 < s["t_end_s"] < 60.0
        # the cause is the pitch loop, not the surge: the stern plane sits at its limit most of the run and
        # the pitch ends ~20 deg off the reference's (far beyond the 2 deg initial error)
        assert s["stern_saturated_fraction"] > 0.5
        assert s["final_euler_errors_deg"]["theta"] > 15.0
        assert "--controller constrained" in s["message"] and "pitch runaway" in s["message"]
        assert "--controller constrained" in r.stderr
        ends[speed] = s["t_end_s"]
    assert abs(ends["0.1"] - ends["0"]) < 5.0  # the current shifts the stop; it does not make it


@pytest.mark.slow
def test_the_suggested_constrained_flies_the_same_run(auvtrack_cli, repo_root, tmp_path):
    r, s = _run(auvtrack_cli, repo_root, tmp_path / "c", "--current-speed", "0.1", "--controller", "constrained")
    assert r.returncode == 0 and s["status"] == "ok", s.get("message")
    assert s["max_position_error_m"] < 0.5
